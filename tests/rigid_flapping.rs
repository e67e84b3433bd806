//! The aeroelastic core in the rigid-blade limit against two independent references: the
//! classical closed forms of docs/references.md section 3 (blade-element theory, uniform
//! inflow, zero offset) and, written in this file, the full rigid-blade flap equation of the
//! same idealisation integrated in time (`full_flap`), which keeps the higher flapping
//! harmonics the closed forms drop.
//!
//! The model is the full elastic one with a very stiff blade (S = EI/(m W^2 R^4) = 1000, stiff
//! lag spring and control system), zero hinge offset, the small-angle quasi-steady option
//! (linear lift, no stall, no compressibility, no pitch-rate term), no drag, no tip loss and
//! no root cutout: the assumptions of both references. Tolerances: against the full equation
//! the model's own discretization (2e-4 deg, 0.1 % of CT); against the closed forms their
//! neglected terms (0.05 deg or 1 %), measured by the full equation where they matter.

use rotorfault::aero::inflow::{InflowField, Uniform};
use rotorfault::aero::{AeroIncrements, AeroOptions, Airfoil, TipLoss};
use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::dynamics::model::{ModalBlade, Operating};
use rotorfault::dynamics::periodic::{PeriodicOptions, solve};
use rotorfault::harmonics::analyze;
use rotorfault::loads::{blade_history, hub_history};
use rotorfault::rotor::{Blade, RootKind, Rotor};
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
/// `twist_deg` (zero at the root). S = EI/(m W^2 R^4) = 1000: the elastic bending under the
/// lift then moves the hinge flapping by about 1e-6 of the coning (at S = 10 it was 2.6e-4,
/// 5e-4 deg, measured against the full flap equation below).
fn rigid_rotor(twist_deg: f64) -> Rotor {
    let c = chord();
    // gamma = rho a c R^4 / I, I = m R^3 / 3.
    let m = 3.0 * RHO * A * c * R / GAMMA;
    let s = 1000.0 * m * OMEGA * OMEGA * R.powi(4);
    let mut b = Blade::uniform(RootKind::Articulated, 0.0, R, m, s, s, 1e9);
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
            table: None,
        }],
        helicopter: None,
        induced_power_factor: 1.0,
        flap: None,
        bifilars: Vec::new(),
    }
}

fn classical() -> AeroOptions {
    AeroOptions {
        small_angle: true,
        compressibility: false,
        stall: false,
        pitch_rate: false,
        tip_loss: TipLoss::NONE,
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

/// Blade 1 of the rigid rotor (twist -8 deg) as the periodic solver sees it: 4 modes, 24
/// aerodynamic stations, the classical options.
fn rigid_modal_blade() -> ModalBlade {
    let rotor = rigid_rotor(-8.0);
    let blade = &rotor.blades[0];
    let modes = blade_modes(blade, &ModeOptions::at(OMEGA).count(4)).unwrap();
    ModalBlade::new(
        blade,
        &modes,
        R,
        4,
        &rotor.airfoils,
        &classical(),
        &AeroIncrements::default(),
        24,
    )
    .unwrap()
}

/// The model's steady flapping and thrust for one control set (uniform inflow `lambda`).
fn model_response(mb: &ModalBlade, mu: f64, lambda: f64, c: (f64, f64, f64)) -> [f64; 4] {
    let op = Operating {
        mu,
        theta0_rad: c.0,
        theta1c_rad: c.1,
        theta1s_rad: c.2,
        inflow: InflowField::Uniform(Uniform {
            lambda,
            lambda_i: lambda,
        }),
        hub: None,
    };
    let (sol, _) = solve(mb, &op, &PeriodicOptions::default(), None, None).unwrap();
    let h = blade_history(mb, &sol, &op);
    let beta = analyze(&h.beta_rad, 1);
    let hub = hub_history(&[&h, &h, &h, &h], &[(0.0, 0.0); 4]);
    let fz = hub.loads[2].iter().sum::<f64>() / hub.loads[2].len() as f64;
    let vt = OMEGA * R;
    let ct = fz / (RHO * std::f64::consts::PI * R * R * vt * vt);
    [beta[0].cos, beta[1].cos, beta[1].sin, ct / (SIGMA * A)]
}

#[test]
fn flapping_and_thrust_match_the_full_flap_equation_and_the_closed_forms() {
    let tw = -8f64.to_radians();
    let mb = rigid_modal_blade();
    let d = f64::to_radians;
    // (mu, lambda, theta0, theta1c, theta1s): the check point of docs/references.md section 3
    // at every advance ratio (at mu = 0.3 it nearly cancels the thrust: CT/(sigma a) = 0.00023
    // out of a collective share of 0.04), and the worked trims' controls, whose thrust does not
    // cancel.
    let mut sets = Vec::new();
    for mu in [0.0, 0.1, 0.2, 0.3] {
        sets.push((mu, 0.05, d(12.0), d(1.0), d(-6.0)));
    }
    sets.push((0.1, 0.03206, d(13.3501), d(0.58), d(-1.5691)));
    sets.push((0.2, 0.02883, d(13.3379), d(1.1078), d(-3.0687)));
    sets.push((0.3, 0.04144, d(14.8359), d(1.5833), d(-4.9729)));
    for (mu, lambda, th0, th1c, th1s) in sets {
        let got = model_response(&mb, mu, lambda, (th0, th1c, th1s));
        // 1. Against the full flap equation of the same idealisation (integrated below, to
        //    1e-8): what separates the model from it is its own discretization (48 azimuths of
        //    harmonic balance, 4 modes, an elastic blade with S = 1000), measured at 1.0e-4
        //    deg of flapping and 1.4e-4 of CT at most: held to 2e-4 deg and 5e-4 of CT itself.
        let full = full_flap::solve(
            &full_flap::Controls {
                mu,
                lambda,
                theta0: th0,
                twist: tw,
                theta1c: th1c,
                theta1s: th1s,
                ..Default::default()
            },
            GAMMA,
        );
        for (i, name) in ["beta0", "beta1c", "beta1s"].iter().enumerate() {
            let (g, w) = (got[i].to_degrees(), full[i].to_degrees());
            assert!(
                (g - w).abs() < 2e-4,
                "mu {mu} {name}: {g:.5} deg vs full equation {w:.5}"
            );
        }
        assert!(
            (got[3] / full[3] - 1.0).abs() < 5e-4,
            "mu {mu} CT/(sigma a): {:.7} vs full equation {:.7}",
            got[3],
            full[3]
        );
        // 2. The reference against the classical closed forms, which drop the flapping's
        //    higher harmonics: exact in hover (1e-6 deg, 1e-9 of CT); in forward flight within
        //    0.05 deg or 1 % for flapping and 1 % of CT itself, except where the dropped
        //    terms are larger, as the full equation measures them: at the mu = 0.3 trim
        //    controls beta1s is -0.056 deg where the closed form says 0 (the 0.056 deg of
        //    lateral cyclic of the next test), and at the check-point controls at mu = 0.3,
        //    where the thrust nearly cancels, CT is 3.1 % below the closed form's (0.000234
        //    against 0.000241). With (1), the model meets the closed forms as closely.
        let want = closed_form(mu, lambda, th0, tw, th1c, th1s);
        let trim_row = mu == 0.3 && lambda != 0.05;
        let cancels = mu == 0.3 && lambda == 0.05;
        for (i, name) in ["beta0", "beta1c", "beta1s"].iter().enumerate() {
            let (f, w) = (full[i].to_degrees(), want[i].to_degrees());
            if mu == 0.0 {
                assert!((f - w).abs() < 1e-6, "hover {name}: {f} vs {w}");
            } else if trim_row && i == 2 {
                assert!((f - w + 0.056).abs() < 0.002, "{name}: {f:.4} vs {w:.4}");
            } else {
                assert!(
                    (f - w).abs() < 0.05 || (f / w - 1.0).abs() < 0.01,
                    "mu {mu} {name}: full equation {f:.4} deg vs closed form {w:.4}"
                );
            }
        }
        let ct = want[3] / full[3] - 1.0;
        if mu == 0.0 {
            assert!(ct.abs() < 1e-9, "{ct}");
        } else if cancels {
            assert!((ct - 0.031).abs() < 0.002, "{ct}");
        } else {
            assert!(
                ct.abs() < 0.01,
                "mu {mu} CT/(sigma a): closed form off by {ct}"
            );
        }
    }
    // The closed forms at the check point of docs/references.md: -0.0197, 3.9046, 1.0075 deg.
    let w = closed_form(0.3, 0.05, d(12.0), tw, d(1.0), d(-6.0));
    assert!((w[0].to_degrees() + 0.0197).abs() < 1e-3);
    assert!((w[1].to_degrees() - 3.9046).abs() < 1e-3);
    assert!((w[2].to_degrees() - 1.0075).abs() < 1e-3);
}

#[test]
fn linear_inflow_reaches_the_blade_as_the_full_flap_equation_says() {
    // The solver's use of a non-uniform inflow field, checked against the full flap equation
    // with the same field lambda + lambda_x r cos psi + lambda_y r sin psi. In hover the 1/rev
    // flapping has a closed form (the 1/rev forcing balances the aerodynamic damping):
    // beta1s = theta1c - lambda_x, beta1c = lambda_y - theta1s, which holds the reference
    // itself. Then Drees' gradients at mu = 0.2 (the field the model uses in forward flight).
    use rotorfault::aero::inflow::{Drees, drees_gradients};
    let tw = -8f64.to_radians();
    let mb = rigid_modal_blade();
    let (th0, th1c, th1s) = (10f64.to_radians(), 1f64.to_radians(), -3f64.to_radians());
    let lambda_i = 0.04;
    let (kx, ky) = drees_gradients(0.2, 0.05);
    for (mu, kx, ky) in [(0.0, 0.5, -0.3), (0.2, kx, ky)] {
        let op = Operating {
            mu,
            theta0_rad: th0,
            theta1c_rad: th1c,
            theta1s_rad: th1s,
            inflow: InflowField::Linear(Drees {
                lambda_c: 0.01,
                lambda_i0: lambda_i,
                kx,
                ky,
            }),
            hub: None,
        };
        let (sol, _) = solve(&mb, &op, &PeriodicOptions::default(), None, None).unwrap();
        let beta = analyze(&blade_history(&mb, &sol, &op).beta_rad, 1);
        let full = full_flap::solve(
            &full_flap::Controls {
                mu,
                lambda: 0.01 + lambda_i,
                lambda_x: lambda_i * kx,
                lambda_y: lambda_i * ky,
                theta0: th0,
                twist: tw,
                theta1c: th1c,
                theta1s: th1s,
            },
            GAMMA,
        );
        let got = [beta[0].cos, beta[1].cos, beta[1].sin];
        for (i, name) in ["beta0", "beta1c", "beta1s"].iter().enumerate() {
            let (g, w) = (got[i].to_degrees(), full[i].to_degrees());
            assert!(
                (g - w).abs() < 2e-4,
                "mu {mu} {name}: {g:.5} deg vs full equation {w:.5}"
            );
        }
        if mu == 0.0 {
            assert!((full[2] - (th1c - lambda_i * kx)).abs() < 1e-9, "{full:?}");
            assert!((full[1] - (lambda_i * ky - th1s)).abs() < 1e-9, "{full:?}");
        } else {
            // The gradient matters: it moves the lateral flapping by far more than the check.
            let uniform = full_flap::solve(
                &full_flap::Controls {
                    mu,
                    lambda: 0.01 + lambda_i,
                    theta0: th0,
                    twist: tw,
                    theta1c: th1c,
                    theta1s: th1s,
                    ..Default::default()
                },
                GAMMA,
            );
            assert!((uniform[2] - full[2]).abs().to_degrees() > 0.5);
        }
    }
}

#[test]
fn worked_wind_tunnel_trims_are_reproduced() {
    // docs/references.md section 3: gamma 8, sigma 0.08, a 5.73, twist -8 deg, CT = 0.006,
    // Glauert inflow, zero first-harmonic flapping: (mu, shaft tilt, lambda, theta0, theta1c,
    // theta1s, beta0). The table is built from the closed forms.
    let rows = [
        (0.0, 0.0f64, 0.054772, 15.2070f64, 0.0f64, 0.0f64, 4.6227f64),
        (0.1, 2.0, 0.03206, 13.3501, 0.5800, -1.5691, 4.3719),
        (0.2, 4.0, 0.02883, 13.3379, 1.1078, -3.0687, 4.2372),
        (0.3, 6.0, 0.04144, 14.8359, 1.5833, -4.9729, 4.1364),
    ];
    let rotor = rigid_rotor(-8.0);
    let ct_sa = 0.006 / (SIGMA * A);
    for (mu, tilt, lambda, th0, th1c, th1s, b0) in rows {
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
        assert!(
            (t.lambda - lambda).abs() < 1e-5,
            "mu {mu} lambda {}",
            t.lambda
        );
        // The same trim of the full flap equation (the reference below, with every flapping
        // harmonic). Measured: the model's controls agree with it to 5e-5 deg (its own
        // discretization, as in the previous test): held to 1e-4 deg, beta0 to 2e-4 deg.
        let full = full_flap::trim(
            mu,
            t.lambda,
            -8f64.to_radians(),
            ct_sa,
            GAMMA,
            [th0.to_radians(), th1c.to_radians(), th1s.to_radians()],
        );
        let beta0 = analyze(&c.blades[0].history.beta_rad, 0)[0]
            .cos
            .to_degrees();
        let full_beta0 = full_flap::solve(
            &full_flap::Controls {
                mu,
                lambda: t.lambda,
                theta0: full[0],
                twist: -8f64.to_radians(),
                theta1c: full[1],
                theta1s: full[2],
                ..Default::default()
            },
            GAMMA,
        )[0]
        .to_degrees();
        for (name, g, w) in [
            ("theta0", t.theta0_deg, full[0].to_degrees()),
            ("theta1c", t.theta1c_deg, full[1].to_degrees()),
            ("theta1s", t.theta1s_deg, full[2].to_degrees()),
        ] {
            assert!(
                (g - w).abs() < 1e-4,
                "mu {mu} {name}: {g:.6} vs full-equation trim {w:.6}"
            );
        }
        assert!(
            (beta0 - full_beta0).abs() < 2e-4,
            "mu {mu} beta0 {beta0:.5} vs {full_beta0:.5}"
        );
        assert!((t.ct - 0.006).abs() < 0.006 * 1e-3, "CT {}", t.ct);
        // The table (closed forms) against the full-equation trim, a check of the table: the
        // closed forms drop the higher flapping harmonics, whose effect on the controls is
        // below 0.02 deg up to mu = 0.2 (0.018 deg of theta1c at 0.2, measured) and reaches
        // 0.06 deg at mu = 0.3 (theta0 +0.019, theta1c +0.059, theta1s -0.032 deg: the exact
        // solution needs more lateral cyclic than the closed forms say). So the table is a
        // reference to 0.02 deg below mu = 0.3 and to 0.07 deg at 0.3; the model is held to
        // the full-equation trim above.
        let tol = if mu <= 0.2 { 0.02 } else { 0.07 };
        for (name, g, w) in [
            ("theta0", full[0].to_degrees(), th0),
            ("theta1c", full[1].to_degrees(), th1c),
            ("theta1s", full[2].to_degrees(), th1s),
            ("beta0", full_beta0, b0),
        ] {
            assert!(
                (g - w).abs() < tol,
                "mu {mu} {name}: full-equation trim {g:.4} vs table {w}"
            );
        }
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
    let b = Blade::uniform(RootKind::Articulated, e, R, m, s, s, 1e9);
    let modes = blade_modes(&b, &ModeOptions::at(OMEGA).count(4)).unwrap();
    let mb = ModalBlade::new(
        &b,
        &modes,
        R,
        4,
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

/// An independent reference written for this test: the full rigid-blade flap equation of the
/// same idealisation as the closed forms (zero offset, nu = 1, linear lift, uniform inflow,
/// the linearized kinematics U_T = r + mu sin psi, U_P = lambda(r, psi) + r beta' + mu beta cos psi,
/// lift a (U_T^2 theta - U_T U_P) / 2 across the whole span, reversed flow included as the
/// linear law gives it), integrated in azimuth by fourth-order Runge-Kutta until periodic. It
/// keeps every harmonic of the flapping the closed forms drop. Nondimensional (Omega = R = 1).
mod full_flap {
    use std::f64::consts::PI;

    #[derive(Default)]
    pub struct Controls {
        pub mu: f64,
        /// Inflow lambda + lambda_x r cos psi + lambda_y r sin psi (a linear inflow field).
        pub lambda: f64,
        pub lambda_x: f64,
        pub lambda_y: f64,
        pub theta0: f64,
        pub twist: f64,
        pub theta1c: f64,
        pub theta1s: f64,
    }

    /// Steady response: (beta0, beta1c, beta1s) in rad and CT / (sigma a), the revolution mean
    /// of the section lift integrated over the span.
    pub fn solve(c: &Controls, gamma: f64) -> [f64; 4] {
        // Spanwise integrals in closed form (polynomials in r).
        let pitch = |psi: f64| c.theta0 + c.theta1c * psi.cos() + c.theta1s * psi.sin();
        // Flap moment per unit flap inertia: (gamma / 2) int_0^1 r (U_T^2 theta - U_T U_P) dr.
        let rhs = |psi: f64, b: f64, bd: f64| -> f64 {
            let (s, co) = (psi.sin(), psi.cos());
            let mu = c.mu;
            let i1 = 0.25 + 2.0 * mu * s / 3.0 + mu * mu * s * s / 2.0; // int r U_T^2
            let i2 = 0.2 + mu * s / 2.0 + mu * mu * s * s / 3.0; // int r^2 U_T^2
            let a0 = c.lambda + mu * b * co;
            let lin = bd + c.lambda_x * co + c.lambda_y * s;
            let j = a0 * (1.0 / 3.0 + mu * s / 2.0) + lin * (0.25 + mu * s / 3.0);
            gamma / 2.0 * (pitch(psi) * i1 + c.twist * i2 - j) - b
        };
        // Thrust per (sigma a): (1/2) int_0^1 (U_T^2 theta - U_T U_P) dr.
        let thrust = |psi: f64, b: f64, bd: f64| -> f64 {
            let (s, co) = (psi.sin(), psi.cos());
            let mu = c.mu;
            let k0 = 1.0 / 3.0 + mu * s + mu * mu * s * s;
            let i1 = 0.25 + 2.0 * mu * s / 3.0 + mu * mu * s * s / 2.0;
            let a0 = c.lambda + mu * b * co;
            let lin = bd + c.lambda_x * co + c.lambda_y * s;
            let j = a0 * (0.5 + mu * s) + lin * (1.0 / 3.0 + mu * s / 2.0);
            0.5 * (pitch(psi) * k0 + c.twist * i1 - j)
        };
        let n = 720;
        let h = 2.0 * PI / n as f64;
        let (mut b, mut bd) = (0.0, 0.0);
        let mut out = [0.0; 4];
        // The free motion decays as exp(-gamma psi / 16): 10 revolutions leave e^-31.
        for rev in 0..11 {
            let last = rev == 10;
            for k in 0..n {
                let psi = k as f64 * h;
                if last {
                    out[0] += b / n as f64;
                    out[1] += 2.0 * b * psi.cos() / n as f64;
                    out[2] += 2.0 * b * psi.sin() / n as f64;
                    out[3] += thrust(psi, b, bd) / n as f64;
                }
                let f = |p: f64, y: (f64, f64)| (y.1, rhs(p, y.0, y.1));
                let k1 = f(psi, (b, bd));
                let k2 = f(psi + h / 2.0, (b + h / 2.0 * k1.0, bd + h / 2.0 * k1.1));
                let k3 = f(psi + h / 2.0, (b + h / 2.0 * k2.0, bd + h / 2.0 * k2.1));
                let k4 = f(psi + h, (b + h * k3.0, bd + h * k3.1));
                b += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                bd += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            }
        }
        out
    }

    /// Wind-tunnel trim of the full equation: the controls (theta0, theta1c, theta1s) that give
    /// CT / (sigma a) = `ct_sa` and zero first-harmonic flapping at inflow `lambda`, by Newton
    /// with central differences.
    pub fn trim(
        mu: f64,
        lambda: f64,
        twist: f64,
        ct_sa: f64,
        gamma: f64,
        x0: [f64; 3],
    ) -> [f64; 3] {
        let res = |x: [f64; 3]| {
            let r = solve(
                &Controls {
                    mu,
                    lambda,
                    theta0: x[0],
                    twist,
                    theta1c: x[1],
                    theta1s: x[2],
                    ..Default::default()
                },
                gamma,
            );
            [r[3] - ct_sa, r[1], r[2]]
        };
        let mut x = x0;
        for _ in 0..20 {
            let r = res(x);
            if r.iter().all(|v| v.abs() < 1e-12) {
                break;
            }
            let mut j = [[0.0; 3]; 3];
            for c in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp[c] += 1e-6;
                xm[c] -= 1e-6;
                let (rp, rm) = (res(xp), res(xm));
                for i in 0..3 {
                    j[i][c] = (rp[i] - rm[i]) / 2e-6;
                }
            }
            let d = solve3(j, r);
            for i in 0..3 {
                x[i] -= d[i];
            }
        }
        x
    }

    /// Cramer's rule for a 3 x 3 system.
    fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(a);
        std::array::from_fn(|c| {
            let mut m = a;
            for i in 0..3 {
                m[i][c] = b[i];
            }
            det(m) / d
        })
    }

    #[test]
    fn reproduces_the_time_integration_of_the_reference_check_point() {
        // docs/references.md section 3: the full flap equation at the check
        // point gives -0.021, 3.897, 0.998 deg (3 decimals).
        let r = solve(
            &Controls {
                mu: 0.3,
                lambda: 0.05,
                theta0: 12f64.to_radians(),
                twist: -8f64.to_radians(),
                theta1c: 1f64.to_radians(),
                theta1s: -6f64.to_radians(),
                ..Default::default()
            },
            8.0,
        );
        for (g, w) in r[..3].iter().zip([-0.021, 3.897, 0.998]) {
            assert!(
                (g.to_degrees() - w).abs() < 6e-4,
                "{} vs {w}",
                g.to_degrees()
            );
        }
    }
}
