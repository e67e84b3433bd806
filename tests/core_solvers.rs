//! The fast periodic solver against the time-marching reference, and rotor symmetry.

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
    let op = Operating {
        mu: 0.3,
        theta0_rad: 10f64.to_radians(),
        theta1c_rad: (-0.3f64).to_radians(),
        theta1s_rad: (-6.6f64).to_radians(),
        inflow: InflowField::momentum(InflowKind::Linear, 0.0057, 0.3, 8f64.to_radians()),
    };
    let mut mo = ModeOptions::at(rotor.omega_rad_s).count(8);
    mo.beam.collective_rad = op.theta0_rad;
    let modes = blade_modes(&rotor.blades[0], &mo).unwrap();
    let damaged_modes = blade_modes(&damaged, &mo).unwrap();
    let build = |blade, modes, inc| {
        ModalBlade::new(
            blade,
            modes,
            rotor.radius_m,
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
    // Seed 001's worn bearing, 0.015 in of clearance (0.107 deg on the preset's 8 in horn). At
    // these mu = 0.3 controls the pitch-link rotation enters the dead band over part of the
    // revolution, so the load is piecewise linear there, the nonlinear case. Both solvers
    // converge and agree to 0.5 % with 96 azimuths; at 48 the kinks of the dead band alias
    // into the hub harmonics (Fx differs by 0.7 %, against 0.16 % for the smooth pitch-link
    // fault), and the difference falls with the azimuth count (0.29 % at 96), not with the
    // marching step: it is the harmonic balance's sampling, not the reference's.
    let (theta, s) = compare_solvers_with(AeroKind::QuasiSteady, 96, "freeplay:0.015in");
    assert!((s - 0.015 * 0.0254 / 0.2032).abs() < 1e-15);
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
