//! The seed 000 study: six faults on blade 1 of the SH-60 preset, hover and mu = 0.3,
//! W = 16,000 lb, propulsive trim. The expectations held here are physical ones (centrifugal
//! estimates, symmetry), not the seed's numbers; docs/validation.md puts every seed cell
//! beside ours.

use rotorfault::case::{CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::fault::SEED000_PITCH_CONTROL_PCT;
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;

pub fn seed000_faults() -> Vec<String> {
    vec![
        "moisture:2.74%".into(),
        "trim_mass_loss:25%".into(),
        "pitch_link:-1deg".into(),
        "tab:5deg".into(),
        format!("pitch_control:{SEED000_PITCH_CONTROL_PCT}%"),
        "lag_damper:100%".into(),
    ]
}

fn case(mu: f64, fault: Option<&str>) -> CaseResult {
    case_of(presets::load("sh60").unwrap().unwrap(), mu, fault)
}

fn case_of(rotor: rotorfault::rotor::Rotor, mu: f64, fault: Option<&str>) -> CaseResult {
    let spec = CaseSpec {
        fuselage: None,
        rotor,
        condition: Condition::propulsive(Speed::AdvanceRatio(mu), 16_000.0 * N_PER_LBF),
        faults: fault
            .map(|f| vec![(f.parse().unwrap(), 1)])
            .unwrap_or_default(),
        options: ModelOptions::default(),
    };
    run_case(&spec).unwrap()
}

fn fx1_lb(d: &CaseResult, b: &CaseResult) -> f64 {
    d.hub[0][1].minus(&b.hub[0][1]).magnitude() / N_PER_LBF
}

/// The rotor's mean force and moment at the hub (shaft frame, N and N m), summed here from
/// each blade's rotating-frame root loads by their harmonics, independently of the hub
/// summation the trim uses: a blade at azimuth psi_k puts F_r e_r + F_t e_t + F_z e_z on the
/// hub, so its mean fixed-frame force is ((F_r,1c - F_t,1s) / 2, (F_r,1s + F_t,1c) / 2,
/// F_z,0) in its own azimuth, whatever its phase; the flap moment m_t = -(e F_z + M_flap)
/// about e_t gives mean (-m_t,1s / 2, m_t,1c / 2).
fn mean_hub_loads(c: &CaseResult, rotor: &rotorfault::rotor::Rotor) -> ([f64; 3], [f64; 2]) {
    use rotorfault::harmonics::analyze;
    let (mut f, mut m) = ([0.0; 3], [0.0; 2]);
    for (b, blade) in c.blades.iter().zip(&rotor.blades) {
        let h = &b.history;
        let (fr, ft, fz) = (
            analyze(&h.f_r_n, 1),
            analyze(&h.f_t_n, 1),
            analyze(&h.f_z_n, 1),
        );
        let e = blade.root.flap_hinge_m;
        let mt: Vec<f64> = h
            .f_z_n
            .iter()
            .zip(&h.m_flap_n_m)
            .map(|(z, mf)| -(e * z + mf))
            .collect();
        let mt = analyze(&mt, 1);
        f[0] += (fr[1].cos - ft[1].sin) / 2.0;
        f[1] += (fr[1].sin + ft[1].cos) / 2.0;
        f[2] += fz[0].cos;
        m[0] += -mt[1].sin / 2.0;
        m[1] += mt[1].cos / 2.0;
    }
    (f, m)
}

#[test]
fn every_seed000_case_trims_in_equilibrium() {
    let w = 16_000.0 * N_PER_LBF;
    let rotor = presets::load("sh60").unwrap().unwrap();
    let heli = rotor.helicopter.clone().unwrap();
    for mu in [0.0, 0.3] {
        let base = case(mu, None);
        for f in std::iter::once(None).chain(seed000_faults().iter().map(|s| Some(s.as_str()))) {
            let c = if f.is_none() {
                base.clone()
            } else {
                case(mu, f)
            };
            // Trim residual (forces / W, moments / (W R)) below the stated 1e-7.
            assert!(c.convergence.trim_residual < 1e-7, "{f:?} mu {mu}");
            // Equilibrium, checked in the earth frame with this test's own kinematics: the
            // shaft frame is the earth frame (x aft, y starboard, z up) pitched nose down by
            // alpha_s about y, then rolled starboard down by phi_s about the new x. Weight
            // (0, 0, -W) and the fuselage drag D = rho V^2 f / 2 along the free stream (earth
            // +x) act at the CG (the preset has no flat plate beyond its airframe: D = 0), the
            // airframe's loads as the trim states them; the rotor's force at the hub. Everything sums to zero to the
            // trim tolerance (1e-7 of W, of W R for moments) plus the summation's round-off:
            // held to 1e-6.
            let (mut fs, mut ms) = mean_hub_loads(&c, &rotor);
            // The airframe's loads (fuselage, stabilator, tail rotor; shaft frame, moments
            // about the CG), as the trim reports them: added to the rotor's, the hub term of
            // the moments below then moves them back to the hub.
            let af = c.trim.airframe.unwrap_or_default();
            let fa = af.force_n;
            let r = heli.cg_m.map(|x| -x);
            for i in 0..3 {
                fs[i] += fa[i];
            }
            ms[0] += af.moment_n_m[0] - (r[1] * fa[2] - r[2] * fa[1]);
            ms[1] += af.moment_n_m[1] - (r[2] * fa[0] - r[0] * fa[2]);
            let (al, ph) = (
                c.trim.alpha_s_deg.to_radians(),
                c.trim.phi_s_deg.to_radians(),
            );
            // Shaft-frame axes in earth coordinates: rows of R^T with R = R_x(phi) R_y(alpha).
            let ex = [al.cos(), 0.0, al.sin()];
            let ey = [al.sin() * ph.sin(), ph.cos(), -ph.sin() * al.cos()];
            let ez = [-ph.cos() * al.sin(), ph.sin(), ph.cos() * al.cos()];
            let earth: Vec<f64> = (0..3)
                .map(|i| fs[0] * ex[i] + fs[1] * ey[i] + fs[2] * ez[i])
                .collect();
            let v = c.trim.mu * rotor.omega_rad_s * rotor.radius_m;
            let drag =
                0.5 * rotorfault::units::RHO_SEA_LEVEL_KG_PER_M3 * v * v * heli.flat_plate_area_m2;
            let balance = [earth[0] + drag, earth[1], earth[2] - w];
            assert!(
                balance.iter().all(|b| b.abs() < 1e-6 * w),
                "{f:?} mu {mu}: force balance / W {:?}",
                balance.map(|b| b / w)
            );
            // Moments about the CG: the hub's plus (hub - CG) x F, shaft frame.
            let r = heli.cg_m.map(|x| -x);
            let mcg = [
                ms[0] + r[1] * fs[2] - r[2] * fs[1],
                ms[1] + r[2] * fs[0] - r[0] * fs[2],
            ];
            assert!(
                mcg.iter().all(|m| m.abs() < 1e-6 * w * rotor.radius_m),
                "{f:?} mu {mu}: moments about the CG / (W R) {:?}",
                mcg.map(|m| m / (w * rotor.radius_m))
            );
            // The summation above agrees with the hub sum's own mean thrust.
            assert!(((fs[2] - fa[2]) / c.trim.thrust_n - 1.0).abs() < 1e-9);
            // Controls of damaged and baseline rotors differ little (seed 000: "very negligible").
            assert!(
                (c.trim.theta0_deg - base.trim.theta0_deg).abs() < 0.5,
                "{f:?}"
            );
        }
    }
}

#[test]
fn hover_signatures_follow_physics() {
    let base = case(0.0, None);
    let rotor = presets::load("sh60").unwrap().unwrap();
    let (root, tip, r) = (
        rotor.blades[0].sections[0].r_m,
        rotor.blades[0].tip_m(),
        rotor.radius_m,
    );
    // The centrifugal estimates (tests/util.rs): a mass change's first moment times Omega^2,
    // a radial force turning with the blade. In hover nothing else of first order makes a
    // 1/rev in-plane hub force, so the model must reproduce them up to what the estimate
    // leaves out: the blade's lag and flap response to the changed load, and the second-order
    // terms of the radial shear a faulty blade's own coning changes (the lift's tilt with the
    // coning and the foreshortening's centrifugal force; before they were in the shear the
    // estimate held to 0.07 %). Measured: moisture 2105.0 lb against 2084.1 (1.0 %),
    // trim-mass loss 442.2 against 433.3 (2.1 %, the lighter tip cones more): held to 3 %.
    // Moisture: 2.74 % of the distributed mass (2,000-odd lb; seed 000: about 2,400 lb).
    let m = fx1_lb(&case(0.0, Some("moisture:2.74%")), &base);
    let want = crate::util::centrifugal_lb(&rotor, 0.0274, root, tip);
    assert!(
        (m / want - 1.0).abs() < 0.03,
        "moisture Fx1 {m:.1} lb vs {want:.1}"
    );
    // Loss of trim mass: 25 % of the 1 %R element at 0.94 R (seed 000: about 300 lb, for its
    // lighter tip).
    let t = fx1_lb(&case(0.0, Some("trim_mass_loss:25%")), &base);
    let want = crate::util::centrifugal_lb(&rotor, 0.25, 0.935 * r, 0.945 * r);
    assert!(
        (t / want - 1.0).abs() < 0.03,
        "trim mass Fx1 {t:.1} lb vs {want:.1}"
    );
    // Lag damper: the rotor alone hovers without cyclic, so without lag velocity, and nothing
    // changes (to solver round-off). On the airframe the tail rotor's side force and the
    // fuselage's moments ask for about a degree of cyclic, the blades lag at 1/rev and the
    // lost damper shows, but barely.
    let alone = || presets::sh60_rotor_alone().unwrap();
    let (d, b) = (
        case_of(alone(), 0.0, Some("lag_damper:100%")),
        case_of(alone(), 0.0, None),
    );
    assert!(fx1_lb(&d, &b) < 1e-6);
    let dl = d.blades[0].tip_lag[0].cos - b.blades[0].tip_lag[0].cos;
    assert!(dl.abs() < 1e-9, "{dl}");
    let d = case(0.0, Some("lag_damper:100%"));
    let cyclic = base.trim.theta1c_deg.hypot(base.trim.theta1s_deg);
    assert!(cyclic > 0.5, "hover cyclic on the airframe {cyclic} deg");
    assert!(fx1_lb(&d, &base) < 10.0, "{} lb", fx1_lb(&d, &base));
}

#[test]
fn a_dissimilar_rotor_transmits_1_per_rev() {
    // Identical blades transmit only multiples of Nb/rev (checked with blades solved
    // separately in core_solvers.rs); a pitch-link fault on one blade gives a 1/rev hub force.
    let base = case(0.3, None);
    let d = case(0.3, Some("pitch_link:-1deg"));
    assert!(fx1_lb(&d, &base) > 100.0);
}

#[test]
fn unsteady_forward_flight_cases_trim_at_72_azimuths() {
    // Regressions. Lag damper 100 %: a quasi-steady pre-trim borrowed its Jacobian into this
    // case and left it at a residual floor of 5e-5 for 30 iterations (found regenerating
    // docs/validation.md). Lag damper 80 % and the 2 deg flap: the lift of reversed flow
    // jumped as the flow passed broadside (clipped linear lift, camber reversed at the
    // re-wrap), which gave the periodic equations two solutions at the trim point and left
    // the trim at 3.5e-5 and 3.8e-5; the flat-plate lift past stall removed the jump.
    for fault in ["lag_damper:100%", "lag_damper:80%", "tab:2deg"] {
        let spec = CaseSpec {
            fuselage: None,
            rotor: presets::load("sh60").unwrap().unwrap(),
            condition: Condition::propulsive(Speed::AdvanceRatio(0.3), 16_000.0 * N_PER_LBF),
            faults: vec![(fault.parse().unwrap(), 1)],
            options: ModelOptions {
                inflow: rotorfault::aero::inflow::InflowKind::Linear,
                ..ModelOptions::for_aero(rotorfault::aero::AeroKind::Unsteady)
            },
        };
        assert_eq!(spec.options.periodic.n_azimuth, 72);
        let c = run_case(&spec).unwrap_or_else(|e| panic!("{fault}: {e}"));
        assert!(c.convergence.trim_residual < 1e-7, "{fault}");
    }
}
