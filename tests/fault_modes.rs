//! Faults that change structure or inertia, against seed 000 Table 5.

use rotorfault::fault::{Fault, SEED000_PITCH_CONTROL_PCT};
use rotorfault::rotor::{Rotor, presets};
use rotorfault::structure::{BladeModes, ModeKind, ModeOptions, blade_modes};

fn sh60() -> Rotor {
    presets::load("sh60").unwrap().unwrap()
}

fn modes_with(r: &Rotor, fault: Option<&str>) -> BladeModes {
    let blade = match fault {
        Some(f) => f
            .parse::<Fault>()
            .unwrap()
            .apply(&r.blades[0], r.radius_m)
            .unwrap(),
        None => r.blades[0].clone(),
    };
    blade_modes(&blade, &ModeOptions::at(r.omega_rad_s)).unwrap()
}

fn first_of(m: &BladeModes, kind: ModeKind) -> f64 {
    m.modes.iter().find(|x| x.kind == kind).unwrap().omega_rad_s / m.omega_rad_s
}

#[test]
fn moisture_lowers_higher_modes_slightly() {
    // Table 5: +2.74 % mass leaves the first flap and lag unchanged and lowers the higher modes
    // by 0.4-1.3 %. Ours must show the same: first modes within 0.05 %, higher modes lower by
    // more than 0.05 % and less than 2 %.
    let r = sh60();
    let base = modes_with(&r, None);
    let wet = modes_with(&r, Some("moisture:2.74%"));
    for i in 0..9 {
        let (a, b) = (base.per_rev(i), wet.per_rev(i));
        assert_eq!(base.modes[i].kind, wet.modes[i].kind);
        let change = b / a - 1.0;
        if i < 2 {
            assert!(change.abs() < 5e-4, "mode {} changed {change}", i + 1);
        } else {
            assert!(
                change < -5e-4 && change > -0.02,
                "mode {} change {change}",
                i + 1
            );
        }
    }
}

#[test]
fn stated_pitch_control_reduction_gives_4_00_per_rev() {
    let r = sh60();
    let base = modes_with(&r, None);
    let f = format!("pitch_control:{SEED000_PITCH_CONTROL_PCT}%");
    let dam = modes_with(&r, Some(&f));
    let t = first_of(&dam, ModeKind::Torsion);
    assert!((t - 4.00).abs() < 0.02, "torsion {t}");
    assert!((first_of(&base, ModeKind::Torsion) - 4.29).abs() < 0.03);
    // Flap and lag move far less than torsion.
    for kind in [ModeKind::Flap, ModeKind::Lag] {
        let c = first_of(&dam, kind) / first_of(&base, kind) - 1.0;
        assert!(c.abs() < 1e-3, "{kind:?} {c}");
    }
}

#[test]
fn lag_damper_and_aerodynamic_faults_change_no_undamped_frequency() {
    let r = sh60();
    let base = modes_with(&r, None);
    for f in [
        "lag_damper:100%",
        "pitch_link:-1deg",
        "tab:0.015in",
        "freeplay:0.015in",
    ] {
        let m = modes_with(&r, Some(f));
        for i in 0..9 {
            assert_eq!(m.modes[i].omega_rad_s, base.modes[i].omega_rad_s, "{f}");
        }
    }
    // ... but the damper fault does change the damping matrix.
    let f: Fault = "lag_damper:100%".parse().unwrap();
    let b = f.apply(&r.blades[0], r.radius_m).unwrap();
    assert_eq!(b.root.lag_damper_n_s_per_m, 0.0);
}

#[test]
fn trim_mass_loss_removes_a_quarter_of_one_percent_element() {
    // 25 % of a 1 %R element at 0.94 R: about 1 % of the blade mass in seed 000; here the
    // element mass follows from the preset's distribution.
    let r = sh60();
    let f: Fault = "trim_mass_loss:25%".parse().unwrap();
    let b = f.apply(&r.blades[0], r.radius_m).unwrap();
    let (lo, hi) = (0.935 * r.radius_m, 0.945 * r.radius_m);
    let element = r.blades[0].mass_moment(lo, hi, 0);
    let lost = r.blades[0].mass_kg() - b.mass_kg();
    assert!(
        (lost / (0.25 * element) - 1.0).abs() < 1e-9,
        "{lost} vs {element}"
    );
    // Outside the element nothing changes.
    for x in [0.5, 0.93, 0.95, 0.99] {
        let rr = x * r.radius_m;
        assert_eq!(
            b.at(rr).mass_kg_per_m,
            r.blades[0].at(rr).mass_kg_per_m,
            "at {x} R"
        );
    }
    // First flap unchanged (Table 5), higher modes move by well under 1 %.
    let base = modes_with(&r, None);
    let dam = modes_with(&r, Some("trim_mass_loss:25%"));
    assert!((dam.per_rev(1) / base.per_rev(1) - 1.0).abs() < 5e-4);
    for i in 0..9 {
        assert!((dam.per_rev(i) / base.per_rev(i) - 1.0).abs() < 0.01);
    }
}

#[test]
fn mass_imbalance_and_cg_shift_and_stiffness_loss_act_where_stated() {
    let r = sh60();
    let b0 = &r.blades[0];
    let f: Fault = "mass_imbalance:5lb".parse().unwrap();
    let b = f.apply(b0, r.radius_m).unwrap();
    let added = b.mass_kg() - b0.mass_kg();
    assert!((added - 5.0 * rotorfault::units::KG_PER_LB).abs() < 1e-9);
    let f: Fault = "cg_shift:0.5in".parse().unwrap();
    let b = f.apply(b0, r.radius_m).unwrap();
    let d = b.at(4.0).cg_offset_m - b0.at(4.0).cg_offset_m;
    assert!((d - 0.0127).abs() < 1e-12);
    let f: Fault = "stiffness_loss:50%@0.5R".parse().unwrap();
    let b = f.apply(b0, r.radius_m).unwrap();
    let x = 0.5 * r.radius_m;
    assert!((b.at(x).ei_flap_n_m2 / b0.at(x).ei_flap_n_m2 - 0.5).abs() < 1e-12);
    assert_eq!(b.at(0.6 * r.radius_m), b0.at(0.6 * r.radius_m));
}

#[test]
fn a_negative_mass_larger_than_the_local_blade_is_an_error_not_a_panic() {
    // -20 kg at 0.99 R outweighs the ~5 kg of blade in the tip element: the mass matrix is no
    // longer positive definite and the solver says so.
    let r = sh60();
    let f: Fault = "mass_imbalance:-20kg@0.99R".parse().unwrap();
    let b = f.apply(&r.blades[0], r.radius_m).unwrap();
    let e = blade_modes(&b, &ModeOptions::at(r.omega_rad_s));
    assert!(matches!(
        e,
        Err(rotorfault::structure::StructureError::MassNotPositiveDefinite)
    ));
}

/// A point mass is the limit of a narrow band of distributed mass in the whole periodic
/// response: every term of the blade's equations that a distributed mass has (centrifugal,
/// inertial, the Coriolis forces between flap and lag and at the root) a point mass has. A 5 lb
/// mass on blade 1 at 0.94 R of the SH-60 at 120 kt (the mass-imbalance fault), against the
/// same mass spread over +/-1 cm at the elastic axis (the section's centre of gravity moved to
/// keep the added mass there): blade 1's tip flap and lag and the hub forces, harmonics 0-3,
/// agree to 2e-5 of each quantity's largest harmonic (measured 1.5e-6 to 2.3e-6; without the
/// point mass's Coriolis terms 1.5e-3 in lag and 4e-3 in the hub's in-plane forces).
#[test]
fn a_point_mass_is_the_limit_of_a_narrow_band_in_the_response() {
    use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
    use rotorfault::harmonics::Harmonic;
    use rotorfault::rotor::PointMass;
    use rotorfault::units::N_PER_LBF;
    let base = presets::sh60_rotor_alone().unwrap();
    let (m, r) = (5.0 * 0.45359237, 0.94 * base.radius_m);
    let spec = |rotor: Rotor| CaseSpec {
        fuselage: None,
        rotor,
        condition: Condition::propulsive(Speed::Knots(120.0), 16_000.0 * N_PER_LBF),
        faults: Vec::new(),
        options: ModelOptions::default(),
    };
    let mut point = base.clone();
    point.blades[0].point_masses.push(PointMass {
        r_m: r,
        mass_kg: m,
        cg_offset_m: 0.0,
    });
    let mut band = base.clone();
    let h = 0.01;
    rotorfault::fault::modify_span(&mut band.blades[0], r - h, r + h, |s| {
        let m0 = s.mass_kg_per_m;
        s.mass_kg_per_m += m / (2.0 * h);
        s.cg_offset_m *= m0 / s.mass_kg_per_m;
    });
    let (a, b) = (
        run_case(&spec(point)).unwrap(),
        run_case(&spec(band)).unwrap(),
    );
    let same = |name: &str, x: &[Harmonic], y: &[Harmonic]| {
        let scale = x.iter().map(|h| h.magnitude()).fold(0.0, f64::max);
        for k in 0..4 {
            let d = (x[k].cos - y[k].cos).hypot(x[k].sin - y[k].sin);
            assert!(d < 2e-5 * scale, "{name} harmonic {k}: {d} of {scale}");
        }
    };
    same("tip flap", &a.blades[0].tip_flap, &b.blades[0].tip_flap);
    same("tip lag", &a.blades[0].tip_lag, &b.blades[0].tip_lag);
    for c in 0..3 {
        same(&format!("hub force {c}"), &a.hub[c], &b.hub[c]);
    }
}
