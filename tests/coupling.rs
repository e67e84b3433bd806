//! Two-way rotor-fuselage coupling (issue 16): the limits with closed forms.

use std::ops::{Add, Div};
use std::sync::Arc;

use rotorfault::case::{CaseResult, CaseSpec, Condition, Coupling, ModelOptions, Speed, run_case};
use rotorfault::fuselage::{C, Fuselage, Mode, Station, presets};
use rotorfault::rotor::{RootKind, Rotor, presets as rotors};
use rotorfault::units::N_PER_LBF;

fn run(spec: &CaseSpec, coupling: Coupling) -> CaseResult {
    let mut s = spec.clone();
    s.options.coupling = coupling;
    run_case(&s).unwrap()
}

fn quasi_steady() -> ModelOptions {
    ModelOptions::for_aero(rotorfault::aero::AeroKind::QuasiSteady)
}

/// An airframe a trillion times heavier than the shipped one hardly moves, so the two-way
/// case is the one-way case: the same hub loads and trim to the solvers' tolerances (periodic
/// responses 1e-8 of the largest load, trim 1e-7 of the weight; the coupled rotor is also
/// solved blade by blade where the one-way case shares the healthy blades' solution), and its
/// seat response the one-way response of that airframe.
#[test]
fn an_infinitely_heavy_airframe_gives_the_uncoupled_answer() {
    let mut heavy = presets::load("sh60").unwrap().unwrap();
    let k = 1e12;
    heavy.mass_kg *= k;
    heavy.inertia_kg_m2 = heavy.inertia_kg_m2.map(|r| r.map(|v| v * k));
    for m in &mut heavy.modes {
        m.generalized_mass_kg *= k;
    }
    let spec = CaseSpec {
        rotor: rotors::load("sh60-bifilar").unwrap().unwrap(),
        condition: Condition::propulsive(Speed::Knots(120.0), 16_500.0 * N_PER_LBF),
        faults: vec![("pitch_link:0.5deg".parse().unwrap(), 1)],
        options: quasi_steady(),
        fuselage: Some(Arc::new(heavy)),
    };
    let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
    assert_eq!(one.convergence.coupling_iterations, 0);
    assert!(two.convergence.coupling_iterations >= 1);
    let largest = (one.hub.iter().flatten())
        .map(|h| h.magnitude())
        .fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for c in 0..6 {
        for (a, b) in one.hub[c].iter().zip(&two.hub[c]) {
            worst = worst.max(a.minus(b).magnitude());
        }
    }
    // Measured: 1.1e-9 N of 7.6e4 N (1.4e-14): the airframe moves 1e-12 of the shipped one's.
    assert!(
        worst < 1e-11 * largest,
        "hub loads differ by {worst:.3e} N (largest {largest:.3e})"
    );
    assert!((one.trim.theta0_deg - two.trim.theta0_deg).abs() < 1e-5);
    for (a, b) in one.stations.iter().zip(&two.stations) {
        for (x, y) in a.velocity_m_s.iter().zip(&b.velocity_m_s) {
            let scale = x.magnitude().max(1e-30);
            assert!(
                x.minus(y).magnitude() < 1e-5 * scale,
                "{}: {x:?} {y:?}",
                a.name
            );
        }
    }
}

/// The SH-60 rotor made rigid: cantilevered blades 10,000 times stiffer in flap, lag and
/// torsion (the first lag mode far above 2/rev), at low density (0.11 kg/m^3: aerodynamic
/// in-plane damping a twelfth of sea level's).
fn rigid_rotor() -> Rotor {
    let mut rotor = rotors::load("sh60").unwrap().unwrap();
    rotor.helicopter = None;
    for b in &mut rotor.blades {
        b.root.kind = RootKind::Hingeless;
        b.root.pitch_link_stiffness_n_per_m *= 1e4;
        for s in &mut b.sections {
            s.ei_flap_n_m2 *= 1e4;
            s.ei_lag_n_m2 *= 1e4;
            s.gj_n_m2 *= 1e4;
        }
    }
    rotor
}

/// A single-mode airframe coupled to a rigid rotor against the closed-form coupled frequency
/// response. A 4 lb mass imbalance on a rigid rotor in hover whirls a 1/rev force F around the
/// hub. The airframe is an immovable rigid body with one lateral mode (hub shape 1 in y,
/// generalized mass m, frequency 1.3/rev, damping 2 %). A still hub (one-way) passes F to the
/// mode: eta = F_y / (m D), D = w_j^2 - W^2 + 2 i z w_j W at W = Omega. On a moving hub the
/// rotor's whole mass M_r moves with it and adds its inertia: eta = F_y / (m D - M_r W^2).
/// With m = 2 M_r the mode's response grows 3.5-fold; the model's ratio of the two hub
/// motions must be the closed form's.
///
/// Measured: 1.4e-3 relative at 0.11 kg/m^3 and 2.8e-3 at 0.22 kg/m^3. The residual grows
/// with density, so it is the in-plane aerodynamic damping of the whirling rotor that the
/// closed form leaves out (the structural part, extrapolated to zero density, is about 5e-5).
/// Tolerance 2.5e-3: twice the density-proportional term at this density, far below the 250 %
/// a missing coupling term would make.
#[test]
fn a_rigid_rotor_on_a_one_mode_airframe_is_the_closed_form() {
    let rotor = rigid_rotor();
    let omega = rotor.omega_rad_s;
    let faults = vec![("mass_imbalance:4lb".parse().unwrap(), 1)];
    let damaged = rotorfault::fault::apply(&rotor, &faults).unwrap();
    let m_r: f64 = damaged.blades.iter().map(|b| b.mass_kg()).sum();
    let (wj, zeta, m) = (1.3 * omega, 0.02, 2.0 * m_r);
    let airframe = Fuselage {
        name: "one lateral mode".into(),
        mass_kg: 1e15,
        inertia_kg_m2: [[1e15, 0.0, 0.0], [0.0, 1e15, 0.0], [0.0, 0.0, 1e15]],
        cg_m: [0.0; 3],
        stations: vec![Station {
            name: "hub_y".into(),
            position_m: [0.0; 3],
            direction: [0.0, 1.0, 0.0],
        }],
        combinations: vec![],
        modes: vec![Mode {
            name: "lateral".into(),
            frequency_hz: wj / (2.0 * std::f64::consts::PI),
            damping_ratio: zeta,
            generalized_mass_kg: m,
            hub: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            stations: vec![1.0],
        }],
    };
    let mut condition = Condition::wind_tunnel(Speed::AdvanceRatio(0.0), 0.07, 0.0);
    condition.density_kg_m3 = 0.11;
    let spec = CaseSpec {
        rotor,
        condition,
        faults,
        options: quasi_steady(),
        fuselage: Some(Arc::new(airframe)),
    };
    let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
    let v = |r: &CaseResult| C::of(&r.stations[0].velocity_m_s[0]);
    let got = v(&two).div(v(&one));
    let d = C::new(wj * wj - omega * omega, 2.0 * zeta * wj * omega).scale(m);
    let want = d.div(d.add(C::new(-m_r * omega * omega, 0.0)));
    let err = got.add(want.scale(-1.0)).abs() / want.abs();
    assert!(
        err < 2.5e-3,
        "coupled / uncoupled {got:?}, closed form {want:?} (|want| {:.3}): {err:.2e}",
        want.abs()
    );
}
