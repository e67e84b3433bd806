//! The fast periodic solver against the time-marching reference, and rotor symmetry.
//!
//! What the marching comparison verifies: the harmonic-balance solver (collocation, its
//! preconditioner and Newton-GMRES iteration, the closed-form periodic indicial states)
//! against an independent integrator of the same equations. Both share the force model
//! (section aerodynamics, pitch-link dead band, inflow), so it says nothing about those:
//! they are verified against closed forms and the full flap equation elsewhere
//! (rigid_flapping.rs, aero_reference.rs).

use rotorfault::aero::inflow::{InflowField, InflowKind};
use rotorfault::aero::{AeroKind, AeroOptions};
use rotorfault::dynamics::march::{MarchOptions, march};
use rotorfault::dynamics::model::{ModalBlade, Operating, UNSTEADY_SUBSTEPS};
use rotorfault::dynamics::periodic::{PeriodicOptions, PeriodicSolution, solve};
use rotorfault::fault::Fault;
use rotorfault::harmonics::{Harmonic, analyze};
use rotorfault::loads::{BladeHistory, blade_history, hub_history};
use rotorfault::rotor::presets;
use rotorfault::structure::{ModeOptions, blade_modes};

/// Largest complex difference between two harmonic sets, relative to the largest magnitude.
fn rel_diff(a: &[Harmonic], b: &[Harmonic]) -> f64 {
    let big = a.iter().map(|h| h.magnitude()).fold(1e-30f64, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| x.minus(y).magnitude())
        .fold(0.0f64, f64::max)
        / big
}

/// The SH-60 operating point at mu = 0.3 of these tests (controls near its trim, linear
/// inflow) and the mode options at its collective.
fn mu03_point(rotor: &rotorfault::rotor::Rotor) -> (Operating, ModeOptions) {
    let op = Operating {
        mu: 0.3,
        theta0_rad: 10f64.to_radians(),
        theta1c_rad: (-0.3f64).to_radians(),
        theta1s_rad: (-6.6f64).to_radians(),
        inflow: InflowField::momentum(InflowKind::Linear, 0.0057, 0.3, 8f64.to_radians()),
        hub: None,
    };
    let mut mo = ModeOptions::at(rotor.omega_rad_s).count(8);
    mo.beam.collective_rad = op.theta0_rad;
    (op, mo)
}

/// `n` azimuth samples: 48 (the default) for quasi-steady, 72 for unsteady, where the
/// indicial recursion needs the finer sampling to keep aliasing of the quasi-steady lift out of
/// the deficiency (with 48, hub moments differ by 0.9 %).
fn compare_solvers(kind: AeroKind, n: usize) {
    compare_solvers_with(kind, n, "pitch_link:-1deg");
}

/// Returns the faulty blade's pitch-link rotation over the revolution (periodic solution) and
/// its free-play angle.
fn compare_solvers_with(kind: AeroKind, n: usize, fault: &str) -> (Vec<f64>, f64) {
    let rotor = presets::load("sh60").unwrap().unwrap();
    let fault: Fault = fault.parse().unwrap();
    let damaged = fault.apply(&rotor.blades[0], rotor.radius_m).unwrap();
    let aero = AeroOptions {
        kind,
        ..AeroOptions::default()
    };
    let (op, mo) = mu03_point(&rotor);
    let modes = blade_modes(&rotor.blades[0], &mo).unwrap();
    let damaged_modes = blade_modes(&damaged, &mo).unwrap();
    let build = |blade, modes, inc| {
        ModalBlade::new(
            blade,
            modes,
            rotor.radius_m,
            rotor.num_blades(),
            &rotor.airfoils,
            &aero,
            &inc,
            16,
        )
        .unwrap()
    };
    let healthy = build(&rotor.blades[0], &modes, Default::default());
    let faulty = build(
        &damaged,
        &damaged_modes,
        fault.aero_increments(rotor.radius_m),
    );
    let popts = PeriodicOptions {
        n_azimuth: n,
        ..PeriodicOptions::default()
    };
    let mopts = MarchOptions {
        n_azimuth: n,
        substeps: UNSTEADY_SUBSTEPS,
        tol: 1e-9,
        ..MarchOptions::default()
    };
    let run = |b: &ModalBlade| -> (PeriodicSolution, PeriodicSolution) {
        let (p, jac) = solve(b, &op, &popts, None, None).unwrap();
        let m = march(b, &op, &jac, &mopts, Some(&p)).unwrap();
        (p, m)
    };
    let (hp, hm) = run(&healthy);
    let (fp, fm) = run(&faulty);
    let hist = |b: &ModalBlade, s: &PeriodicSolution| blade_history(b, s, &op);
    let (hhp, hhm, fhp, fhm) = (
        hist(&healthy, &hp),
        hist(&healthy, &hm),
        hist(&faulty, &fp),
        hist(&faulty, &fm),
    );
    // Tip responses of the faulty blade, harmonics 0-5: 0.5 % of the largest magnitude.
    let tips = |h: &BladeHistory| {
        [
            analyze(&h.tip_flap_m, 5),
            analyze(&h.tip_lag_m, 5),
            analyze(&h.tip_torsion_rad, 5),
        ]
    };
    for (c, (a, b)) in tips(&fhp).iter().zip(tips(&fhm).iter()).enumerate() {
        let d = rel_diff(a, b);
        assert!(d < 5e-3, "{kind:?} tip component {c}: {d:.2e}");
    }
    // Hub loads with blade 1 faulty, harmonics 0-8.
    let hinges = [(
        rotor.blades[0].root.flap_hinge_m,
        rotor.blades[0].root.lag_hinge_m,
    ); 4];
    let hub_p = hub_history(&[&fhp, &hhp, &hhp, &hhp], &hinges).harmonics(8);
    let hub_m = hub_history(&[&fhm, &hhm, &hhm, &hhm], &hinges).harmonics(8);
    for c in 0..6 {
        let d = rel_diff(&hub_p[c], &hub_m[c]);
        assert!(d < 5e-3, "{kind:?} hub component {c}: {d:.2e}");
    }
    // The fault does show: 1/rev hub force from the faulty blade.
    assert!(hub_p[0][1].magnitude() > 20.0, "{:?}", hub_p[0][1]);
    let theta: Vec<f64> = (0..n)
        .map(|k| {
            faulty
                .root
                .pitch_link_rotation(&fp.q[k * fp.modes..(k + 1) * fp.modes])
        })
        .collect();
    (theta, faulty.root.freeplay_rad)
}

#[test]
fn periodic_solver_agrees_with_time_marching_quasi_steady() {
    compare_solvers(AeroKind::QuasiSteady, 48);
}

#[test]
fn periodic_solver_with_pitch_link_free_play_agrees_with_time_marching() {
    // A worn bearing with 0.08 in of total play (+/- 0.0050 rad on the preset's 8 in horn). At
    // these mu = 0.3 controls the airfoil's nose-down moment (cm0 = -0.014) and the propeller
    // moment preload the link: its rotation runs from -0.0180 to -0.0031 rad (measured), so seed
    // 001's 0.015 in (+/- 0.0009 rad) never opens and acts as a fixed pitch offset; 0.08 in
    // enters the dead band over part of the revolution, the nonlinear case. Both solvers
    // converge and agree to 0.5 % with 96 azimuths; at 48 the kinks of the dead band alias into
    // the hub harmonics, and the difference falls with the azimuth count, not with the marching
    // step: it is the harmonic balance's sampling, not the reference's.
    let (theta, s) = compare_solvers_with(AeroKind::QuasiSteady, 96, "freeplay:0.08in");
    assert!((s - 0.5 * 0.08 * 0.0254 / 0.2032).abs() < 1e-15);
    let inside = theta.iter().filter(|t| t.abs() < s).count();
    assert!(
        inside > 0 && inside < theta.len(),
        "{inside} of {} samples in the band",
        theta.len()
    );
}

#[test]
fn periodic_solver_agrees_with_time_marching_unsteady() {
    compare_solvers(AeroKind::Unsteady, 72);
}

#[test]
fn identical_blades_solved_separately_transmit_only_nb_per_rev() {
    // Four identical SH-60 blades at mu = 0.3, each solved on its own from a different
    // starting state (rest, and the converged response scaled by 0.5, 1.5 and turned by a
    // quarter revolution), so the blades share nothing but the equations. The solver stops
    // when a step changes no modal coordinate by more than 1e-8 of the largest, so the four
    // solutions agree to 2e-8 of it (measured 4.5e-9), and their hub sum holds only
    // multiples of Nb = 4: every other harmonic below 1e-7 of the largest hub harmonic
    // (measured 1.5e-8; the blade root loads, dominated by the centrifugal force, are a few
    // times the hub's). A pitch offset of 1e-4 rad on one blade gives 5e-4, so the check can
    // tell a real dissimilarity from the solver's tolerance.
    let rotor = presets::load("sh60").unwrap().unwrap();
    let (op, mo) = mu03_point(&rotor);
    let modes = blade_modes(&rotor.blades[0], &mo).unwrap();
    let build = |inc: rotorfault::aero::AeroIncrements| {
        ModalBlade::new(
            &rotor.blades[0],
            &modes,
            rotor.radius_m,
            rotor.num_blades(),
            &rotor.airfoils,
            &AeroOptions::default(),
            &inc,
            16,
        )
        .unwrap()
    };
    let blade = build(Default::default());
    let popts = PeriodicOptions::default();
    let (first, _) = solve(&blade, &op, &popts, None, None).unwrap();
    let (n, m) = (first.n_azimuth, first.modes);
    let scaled = |s: f64| PeriodicSolution {
        q: first.q.iter().map(|x| x * s).collect(),
        qp: first.qp.iter().map(|x| x * s).collect(),
        ..first.clone()
    };
    let turned = {
        let shift = |v: &[f64]| -> Vec<f64> {
            (0..n * m)
                .map(|i| v[((i / m + n / 4) % n) * m + i % m])
                .collect()
        };
        PeriodicSolution {
            q: shift(&first.q),
            qp: shift(&first.qp),
            ..first.clone()
        }
    };
    let starts = [None, Some(scaled(0.5)), Some(scaled(1.5)), Some(turned)];
    let mut solutions = Vec::new();
    for s in &starts {
        let (sol, _) = solve(&blade, &op, &popts, s.as_ref(), None).unwrap();
        solutions.push(sol);
    }
    let qmax = first.q.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for s in &solutions[1..] {
        let d =
            s.q.iter()
                .zip(&solutions[0].q)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        assert!(d < 2e-8 * qmax, "solutions differ by {d:.3e} of {qmax:.3e}");
    }
    let histories: Vec<BladeHistory> = solutions
        .iter()
        .map(|s| blade_history(&blade, s, &op))
        .collect();
    let hinges = [(
        rotor.blades[0].root.flap_hinge_m,
        rotor.blades[0].root.lag_hinge_m,
    ); 4];
    let off_nb = |hs: &[&BladeHistory]| -> f64 {
        let hub = hub_history(hs, &hinges).harmonics(8);
        let scale = hub
            .iter()
            .flat_map(|c| c.iter().map(|h| h.magnitude()))
            .fold(0.0f64, f64::max);
        hub.iter()
            .flat_map(|c| c.iter().filter(|h| h.n % 4 != 0).map(|h| h.magnitude()))
            .fold(0.0f64, f64::max)
            / scale
    };
    let separate = off_nb(&histories.iter().collect::<Vec<_>>());
    assert!(
        separate < 1e-7,
        "non-Nb hub harmonics {separate:.3e} of the largest"
    );
    let nudged = build(rotorfault::aero::AeroIncrements {
        pitch_offset_rad: 1e-4,
        ..Default::default()
    });
    let (ns, _) = solve(&nudged, &op, &popts, Some(&first), None).unwrap();
    let nh = blade_history(&nudged, &ns, &op);
    let dissimilar = off_nb(&[&nh, &histories[1], &histories[2], &histories[3]]);
    assert!(dissimilar > 100.0 * separate.max(1e-9), "{dissimilar:.3e}");
}

/// An articulated blade takes its precone up in its flapping: the physics depends on the
/// total slope (precone plus the hinge's), so the trimmed SH-60 (hinged) must not depend on
/// the precone beyond the second-order terms the model leaves out (beta_p^2 = 0.27 % at 3 deg:
/// 0.015 deg of the 5.5 deg cyclic at 120 kt). Measured with 0 and 3 deg on every blade,
/// quasi-steady on the UH-60A airframe, a 2-click pitch link on blade 2: controls within
/// 0.0015 deg in hover and 0.0066 deg at 120 kt, thrust within 3e-6 and power within 4e-5,
/// the damaged blade's 1/rev tip flap within 0.03 % and its mean lag within 0.01 %; held to
/// 0.02 deg, 5e-4 and 0.5 % (beta_p^2 is 0.27 %). Before the precone entered the mass centre's centrifugal torsion, the radial flow,
/// the hub-plane radial shear (the normal shear's lean and the inward shift of a deflected
/// mass) and the Coriolis forces, the collective moved by 0.25 deg in hover and the lateral
/// cyclic by 0.64 deg at 120 kt; with all but the inward shift, the hover cyclic by 0.2 deg;
/// without the Coriolis terms, the hover 1/rev tip flap by 0.75 %.
#[test]
fn an_articulated_rotors_trim_does_not_depend_on_its_precone() {
    use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
    use rotorfault::units::N_PER_LBF;
    let base = presets::load("sh60").unwrap().unwrap();
    let mut coned = base.clone();
    for b in &mut coned.blades {
        b.root.precone_rad = 3f64.to_radians();
    }
    for kt in [0.0, 120.0] {
        let run = |rotor: &rotorfault::rotor::Rotor| {
            run_case(&CaseSpec {
                fuselage: None,
                rotor: rotor.clone(),
                condition: Condition::propulsive(Speed::Knots(kt), 16_000.0 * N_PER_LBF),
                faults: vec![("pitch_link:2clicks".parse().unwrap(), 2)],
                options: ModelOptions::for_aero(AeroKind::QuasiSteady),
            })
            .unwrap()
        };
        let (a, b) = (run(&base), run(&coned));
        let (ta, tb) = (&a.trim, &b.trim);
        for (name, x, y) in [
            ("theta0", ta.theta0_deg, tb.theta0_deg),
            ("theta1c", ta.theta1c_deg, tb.theta1c_deg),
            ("theta1s", ta.theta1s_deg, tb.theta1s_deg),
            ("alpha_s", ta.alpha_s_deg, tb.alpha_s_deg),
            ("phi_s", ta.phi_s_deg, tb.phi_s_deg),
        ] {
            assert!((x - y).abs() < 0.02, "{kt} kt {name}: {x} against {y} deg");
        }
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs();
        assert!(rel(ta.thrust_n, tb.thrust_n) < 5e-4, "{kt} kt thrust");
        let power = rel(ta.main_rotor_power_w, tb.main_rotor_power_w);
        assert!(power < 5e-4, "{kt} kt power {power}");
        let flap = rel_diff(&a.blades[1].tip_flap[1..2], &b.blades[1].tip_flap[1..2]);
        assert!(flap < 5e-3, "{kt} kt 1/rev tip flap {flap}");
        let lag = rel(a.blades[1].tip_lag[0].cos, b.blades[1].tip_lag[0].cos);
        assert!(lag < 5e-3, "{kt} kt mean lag {lag}");
        // The 1/rev lag: the Coriolis force of the flapping through the coning.
        let lag1 = rel_diff(&a.blades[1].tip_lag[1..2], &b.blades[1].tip_lag[1..2]);
        assert!(lag1 < 5e-3, "{kt} kt 1/rev lag {lag1}");
    }
}
