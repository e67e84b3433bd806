//! The aeroelastic core in the rigid-blade limit against the closed forms of REFERENCES.md
//! section 3 (classical blade-element theory, uniform inflow, zero offset).
//!
//! The model is the full elastic one with a very stiff blade (S = EI/(m W^2 R^4) = 10, stiff
//! lag spring and control system), zero hinge offset, the small-angle quasi-steady option
//! (linear lift, no stall, no compressibility, no pitch-rate term), no drag, no tip loss and
//! no root cutout: the assumptions of the closed forms. Tolerance: 1 % or 0.05 deg, as the
//! closed forms themselves neglect the 2/rev flapping feedback (time integration of the same
//! equation differs from them by up to 0.01 deg).

use rotorfault::aero::inflow::{InflowField, Uniform};
use rotorfault::aero::{AeroIncrements, AeroOptions};
use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::dynamics::model::{ModalBlade, Operating};
use rotorfault::dynamics::periodic::{PeriodicOptions, solve};
use rotorfault::harmonics::analyze;
use rotorfault::loads::{blade_history, hub_history};
use rotorfault::rotor::{Airfoil, RootKind, Rotor};
use rotorfault::structure::reference::uniform_blade;
use rotorfault::structure::{ModeOptions, blade_modes};
use rotorfault::trim::TrimMode;

const R: f64 = 8.0;
const OMEGA: f64 = 27.0;
const RHO: f64 = 1.225;
const A: f64 = 5.73;
const SIGMA: f64 = 0.08;
const GAMMA: f64 = 8.0;

fn chord() -> f64 {
    SIGMA * std::f64::consts::PI * R / 4.0
}

/// Four identical stiff, uniform, zero-offset blades with Lock number 8 and linear twist
/// `twist_deg` (zero at the root).
fn rigid_rotor(twist_deg: f64) -> Rotor {
    let c = chord();
    // gamma = rho a c R^4 / I, I = m R^3 / 3.
    let m = 3.0 * RHO * A * c * R / GAMMA;
    let s = 10.0 * m * OMEGA * OMEGA * R.powi(4);
    let mut b = uniform_blade(RootKind::Articulated, 0.0, R, m, s, s, 1e9);
    for sec in &mut b.sections {
        sec.chord_m = c;
        sec.twist_rad = twist_deg.to_radians() * sec.r_m / R;
        sec.polar_inertia_kg_m = 1e-3;
    }
    b.root.lag_spring_n_m_per_rad = 1e9;
    b.root.pitch_link_stiffness_n_per_m = 1e10;
    b.root.pitch_horn_arm_m = 1.0;
    Rotor {
        name: "rigid".into(),
        radius_m: R,
        omega_rad_s: OMEGA,
        blades: vec![b; 4],
        airfoils: vec![Airfoil {
            name: "flat".into(),
            lift_slope_per_rad: A,
            cl0: 0.0,
            cd0: 0.0,
            cd1_per_rad: 0.0,
            cd2_per_rad2: 0.0,
            cm0: 0.0,
            cl_max: 10.0,
            cl_min: -10.0,
        }],
        helicopter: None,
    }
}

fn classical() -> AeroOptions {
    AeroOptions {
        small_angle: true,
        compressibility: false,
        stall: false,
        pitch_rate: false,
        tip_loss_b: 1.0,
        root_cutout_r: 0.0,
        density_kg_m3: RHO,
        ..AeroOptions::default()
    }
}

/// Closed forms: (beta0, beta1c, beta1s, CT/(sigma a)).
fn closed_form(mu: f64, lambda: f64, th0: f64, tw: f64, th1c: f64, th1s: f64) -> [f64; 4] {
    let g = GAMMA;
    let b0 = g
        * (th0 * (1.0 + mu * mu) / 8.0 + tw * (0.1 + mu * mu / 12.0) + mu * th1s / 6.0
            - lambda / 6.0);
    let b1c = -((8.0 / 3.0) * mu * (th0 + 0.75 * tw - 0.75 * lambda)
        + (1.0 + 1.5 * mu * mu) * th1s)
        / (1.0 - mu * mu / 2.0);
    let b1s = th1c - (4.0 / 3.0) * mu * b0 / (1.0 + mu * mu / 2.0);
    let ct = th0 * (1.0 / 6.0 + mu * mu / 4.0) + tw * (1.0 + mu * mu) / 8.0 + mu * th1s / 4.0
        - lambda / 4.0;
    [b0, b1c, b1s, ct]
}

#[test]
fn flapping_and_thrust_match_blade_element_theory() {
    let (th0, tw, th1c, th1s, lambda) = (
        12f64.to_radians(),
        -8f64.to_radians(),
        1f64.to_radians(),
        -6f64.to_radians(),
        0.05,
    );
    let rotor = rigid_rotor(-8.0);
    let blade = &rotor.blades[0];
    let modes = blade_modes(blade, &ModeOptions::at(OMEGA).count(4)).unwrap();
    let aero = classical();
    let mb = ModalBlade::new(
        blade,
        &modes,
        R,
        &rotor.airfoils,
        &aero,
        &AeroIncrements::default(),
        24,
    )
    .unwrap();
    for mu in [0.0, 0.1, 0.2, 0.3] {
        let op = Operating {
            mu,
            theta0_rad: th0,
            theta1c_rad: th1c,
            theta1s_rad: th1s,
            inflow: InflowField::Uniform(Uniform {
                lambda,
                lambda_i: lambda,
            }),
        };
        let (sol, _) = solve(&mb, &op, &PeriodicOptions::default(), None, None).unwrap();
        let h = blade_history(&mb, &sol, &op);
        let beta = analyze(&h.beta_rad, 1);
        let hub = hub_history(&[&h, &h, &h, &h], &[(0.0, 0.0); 4]);
        let fz = hub.loads[2].iter().sum::<f64>() / hub.loads[2].len() as f64;
        let vt = OMEGA * R;
        let ct = fz / (RHO * std::f64::consts::PI * R * R * vt * vt);
        let want = closed_form(mu, lambda, th0, tw, th1c, th1s);
        let got = [beta[0].cos, beta[1].cos, beta[1].sin, ct / (SIGMA * A)];
        for (i, name) in ["beta0", "beta1c", "beta1s"].iter().enumerate() {
            let (g, w) = (got[i].to_degrees(), want[i].to_degrees());
            assert!(
                (g - w).abs() < 0.05 || (g / w - 1.0).abs() < 0.01,
                "mu {mu} {name}: {g:.4} deg vs closed form {w:.4}"
            );
        }
        // This control set nearly cancels the thrust at mu = 0.3 (CT/(sigma a) = 0.00024 out of
        // a collective share of 0.04), so the 1 % is of the collective share theta0 (1/6 +
        // mu^2/4): the closed form drops the 2/rev flapping whose effect is that small.
        let scale = th0 * (1.0 / 6.0 + mu * mu / 4.0);
        assert!(
            (got[3] - want[3]).abs() < 0.01 * scale,
            "mu {mu} CT/(sigma a): {:.6} vs {:.6}",
            got[3],
            want[3]
        );
        if mu == 0.3 {
            // Time integration of the full flap equation (REFERENCES.md): -0.021, 3.897, 0.998
            // deg, given to 3 decimals.
            for (g, w) in got[..3].iter().zip([-0.021, 3.897, 0.998]) {
                assert!(
                    (g.to_degrees() - w).abs() < 2e-3,
                    "{} vs {w}",
                    g.to_degrees()
                );
            }
        }
    }
    // The reference check point of REFERENCES.md: mu 0.3 gives -0.0197, 3.9046, 1.0075 deg.
    let w = closed_form(0.3, 0.05, th0, tw, th1c, th1s);
    assert!((w[0].to_degrees() + 0.0197).abs() < 1e-3);
    assert!((w[1].to_degrees() - 3.9046).abs() < 1e-3);
    assert!((w[2].to_degrees() - 1.0075).abs() < 1e-3);
}

#[test]
fn worked_wind_tunnel_trims_are_reproduced() {
    // REFERENCES.md section 3: gamma 8, sigma 0.08, a 5.73, twist -8 deg, CT = 0.006, Glauert
    // inflow, zero first-harmonic flapping: (mu, shaft tilt, theta0, theta1c, theta1s, beta0).
    let rows = [
        (0.0, 0.0f64, 15.2070, 0.0, 0.0, 4.6227f64),
        (0.1, 2.0, 13.3501, 0.5800, -1.5691, 4.3719),
        (0.2, 4.0, 13.3379, 1.1078, -3.0687, 4.2372),
        (0.3, 6.0, 14.8359, 1.5833, -4.9729, 4.1364),
    ];
    let rotor = rigid_rotor(-8.0);
    for (mu, tilt, th0, th1c, th1s, b0) in rows {
        let spec = CaseSpec {
            fuselage: None,
            rotor: rotor.clone(),
            condition: Condition {
                speed: Speed::AdvanceRatio(mu),
                weight_n: None,
                ct_over_sigma: Some(0.006 / SIGMA),
                density_kg_m3: RHO,
                trim: TrimMode::WindTunnel {
                    shaft_rad: tilt.to_radians(),
                },
            },
            faults: vec![],
            options: ModelOptions {
                aero: classical(),
                modes: 4,
                aero_stations: 24,
                ..ModelOptions::default()
            },
        };
        let c = run_case(&spec).unwrap();
        let t = &c.trim;
        // The table is built from the closed forms, which drop the 2/rev flapping feedback;
        // at mu = 0.3 the exact periodic solution needs 0.057 deg more lateral cyclic than they
        // say (our flapping at the check point matches the full-equation time integration to
        // 0.001 deg, see the test above), so that one entry is held to 0.08 deg.
        for (name, g, w) in [
            ("theta0", t.theta0_deg, th0),
            ("theta1c", t.theta1c_deg, th1c),
            ("theta1s", t.theta1s_deg, th1s),
        ] {
            let tol = if mu > 0.25 && name == "theta1c" {
                0.08
            } else {
                0.05
            };
            assert!((g - w).abs() < tol, "mu {mu} {name}: {g:.4} vs {w}");
        }
        let beta0 = analyze(&c.blades[0].history.beta_rad, 0)[0]
            .cos
            .to_degrees();
        assert!(
            (beta0 - b0).abs() < 0.05,
            "mu {mu} beta0 {beta0:.4} vs {b0}"
        );
        assert!((t.ct - 0.006).abs() < 0.006 * 1e-3, "CT {}", t.ct);
    }
}

#[test]
fn coriolis_coupling_is_the_rigid_blade_two_beta_beta_dot() {
    // Rigid flap-lag blade (Johnson, Helicopter Theory, 9.x): zeta'' + nu^2 zeta = 2 beta
    // beta' + ..., per unit flap inertia I. With M-orthonormal rigid modes W = V = (x - e)/sqrt(I)
    // the modal tensor entry G_(lag, flap, flap) must be 2 / sqrt(I) (sign of the lag mode's
    // normalization aside). A stiff uniform blade (S = 10) is rigid to about 1e-5.
    let e = 0.05 * R;
    let c = chord();
    let m = 3.0 * RHO * A * c * R / GAMMA;
    let s = 10.0 * m * OMEGA * OMEGA * R.powi(4);
    let b = uniform_blade(RootKind::Articulated, e, R, m, s, s, 1e9);
    let modes = blade_modes(&b, &ModeOptions::at(OMEGA).count(4)).unwrap();
    let mb = ModalBlade::new(
        &b,
        &modes,
        R,
        &[rigid_rotor(0.0).airfoils[0].clone()],
        &classical(),
        &AeroIncrements::default(),
        8,
    )
    .unwrap();
    let kinds: Vec<_> = modes.modes.iter().map(|x| x.kind).collect();
    let lag = kinds
        .iter()
        .position(|k| *k == rotorfault::structure::ModeKind::Lag)
        .unwrap();
    let flap = kinds
        .iter()
        .position(|k| *k == rotorfault::structure::ModeKind::Flap)
        .unwrap();
    let nm = mb.modes;
    let g = mb.coriolis[(lag * nm + flap) * nm + flap];
    let inertia = b.flap_inertia_kg_m2();
    let want = 2.0 / inertia.sqrt();
    assert!((g.abs() / want - 1.0).abs() < 1e-4, "{g} vs {want}");
}
