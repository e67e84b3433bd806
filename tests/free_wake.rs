//! The free-vortex wake (`inflow = "free-wake"`) through the case: where it flies and where it
//! refuses, the coupled loop's convergence, what a fault does to the wake, and the low-speed
//! rise of the 4/rev vertical hub load that blade-vortex interaction makes (a trend every
//! free-wake analysis shows and no linear inflow can).

use rotorfault::aero::AeroKind;
use rotorfault::aero::free_wake::{MIN_ADVANCE_RATIO, WakeOptions};
use rotorfault::aero::inflow::{InflowKind, glauert};
use rotorfault::case::{CaseError, CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;

const WEIGHT_LB: f64 = 16_000.0;

fn spec(mu: f64, inflow: InflowKind, fault: Option<&str>) -> CaseSpec {
    let mut options = ModelOptions::for_aero(AeroKind::QuasiSteady);
    options.inflow = inflow;
    CaseSpec {
        fuselage: None,
        rotor: presets::load("sh60").unwrap().unwrap(),
        condition: Condition::propulsive(Speed::AdvanceRatio(mu), WEIGHT_LB * N_PER_LBF),
        faults: fault
            .map(|f| vec![(f.parse().unwrap(), 2)])
            .unwrap_or_default(),
        options,
    }
}

fn run(mu: f64, inflow: InflowKind, fault: Option<&str>) -> CaseResult {
    run_case(&spec(mu, inflow, fault)).unwrap()
}

/// The hub's 4/rev vertical force, N.
fn fz4(r: &CaseResult) -> f64 {
    r.hub[2][4].magnitude()
}

/// Below the advance ratio the wake flies, the case is refused with the reason (the tip
/// vortices do not descend from a hovering rotor in this wake: docs/validation.md section 7),
/// not answered.
#[test]
fn hover_and_low_speed_are_refused_with_the_reason() {
    for mu in [0.0, 0.05, MIN_ADVANCE_RATIO - 1e-3] {
        match run_case(&spec(mu, InflowKind::FreeWake, None)) {
            Err(CaseError::Invalid { field, message }) => {
                assert_eq!(field, "inflow");
                assert!(message.contains("at least 0.1"), "{message}");
            }
            other => panic!("mu {mu}: {:?}", other.map(|r| r.trim)),
        }
    }
}

/// At mu = 0.1-0.4 the wake and the trim converge together within the stated tolerance in a
/// few relaxations; the trim's mean inflow is the wake's (Glauert's with the induced-power
/// factor the wake measures), and that factor lies within a plausible band of momentum
/// theory's (a trend, not a verification: measured 1.16 at mu = 0.1 falling to 0.84 at 0.4;
/// docs/validation.md section 7 gives the table).
#[test]
fn the_wake_and_the_trim_converge_together() {
    let tol = WakeOptions::default().tolerance;
    for mu in [0.1, 0.2, 0.4] {
        let r = run(mu, InflowKind::FreeWake, None);
        let c = &r.convergence;
        assert!((2..=10).contains(&c.wake_passes), "mu {mu}: {c:?}");
        assert!(c.wake_change <= tol, "mu {mu}: {c:?}");
        let w = r.wake.as_ref().expect("a wake summary");
        assert_eq!(w.passes, c.wake_passes);
        assert!((0.8..1.25).contains(&w.kappa), "mu {mu}: kappa {}", w.kappa);
        // The trimmed mean is Glauert's with the wake's factor, to the loop's tolerance.
        let t = &r.trim;
        let alpha = t.alpha_s_deg.to_radians();
        let momentum = glauert(w.kappa * t.ct, t.mu, alpha);
        let lambda_i = momentum - t.mu * alpha.tan();
        assert!(
            (t.lambda - momentum).abs() <= 2.0 * tol * lambda_i,
            "mu {mu}: {} {momentum}",
            t.lambda
        );
        // More inflow over the rear of the disk, as every skewed-wake model has it.
        assert!(w.lambda_1c > 0.0 && t.lambda_1c > 0.0, "mu {mu}: {w:?}");
    }
}

/// Blade-vortex interaction: the previous blades' tip vortices pass close to the disk at low
/// speed and the 4/rev vertical hub load rises there (the transition-flight vibration every
/// free-wake code shows); the linear inflow, whose field is smooth, has the opposite trend.
/// Measured (SH-60, 16,000 lb, quasi-steady, the rotor alone): free wake 786 lb at mu = 0.1,
/// 511 at 0.2; linear 2 and 32 lb.
#[test]
fn the_4_per_rev_vertical_load_rises_at_low_speed_with_the_wake_only() {
    let (w1, w2) = (
        fz4(&run(0.1, InflowKind::FreeWake, None)),
        fz4(&run(0.2, InflowKind::FreeWake, None)),
    );
    let (l1, l2) = (
        fz4(&run(0.1, InflowKind::Linear, None)),
        fz4(&run(0.2, InflowKind::Linear, None)),
    );
    assert!(w1 > 1.3 * w2, "free wake: {w1} {w2}");
    assert!(l1 < l2, "linear: {l1} {l2}");
    assert!(w1 > 20.0 * l1, "{w1} {l1}");
}

/// A faulted blade sheds its own wake: the dissimilar rotor's wake is solved blade by blade
/// (four geometries where the identical rotor has one), converges as the healthy one does, and
/// its 1/rev hub loads (the fault's signature) stay within a factor of the linear inflow's.
#[test]
fn a_faulted_blade_sheds_its_own_wake() {
    let healthy = run(0.3, InflowKind::FreeWake, None);
    let faulted = run(0.3, InflowKind::FreeWake, Some("pitch_link:-5clicks"));
    let linear = run(0.3, InflowKind::Linear, Some("pitch_link:-5clicks"));
    assert!(faulted.convergence.wake_change <= WakeOptions::default().tolerance);
    let (h, f) = (
        healthy.wake.as_ref().unwrap(),
        faulted.wake.as_ref().unwrap(),
    );
    assert_eq!((h.blades, f.blades), (1, 4));
    // The healthy rotor has no 1/rev in the hub; the faulted one does, with either inflow.
    let one = |r: &CaseResult| r.hub[2][1].magnitude();
    assert!(one(&healthy) < 1e-6 * fz4(&healthy));
    let ratio = one(&faulted) / one(&linear);
    assert!((0.5..2.0).contains(&ratio), "{ratio}");
}

/// A damaged rotor started from its baseline's wake (a dataset row, `rotorfault case`) flies
/// its own wake before it stops: at least two relaxations, the first against the baseline's
/// field; and its fault signature agrees with the damaged rotor run cold, to the loop's
/// tolerance (the 1/rev vertical hub force, the fault's, within 3 %).
#[test]
fn a_damaged_rotor_from_its_baselines_wake_flies_its_own() {
    let s = spec(0.3, InflowKind::FreeWake, Some("pitch_link:-5clicks"));
    let (base, warm) = rotorfault::case::run_comparison(&s).unwrap();
    let cold = run_case(&s).unwrap();
    assert!(warm.convergence.wake_passes >= 2, "{:?}", warm.convergence);
    assert_eq!(warm.wake.as_ref().unwrap().blades, 4);
    assert_eq!(base.wake.as_ref().unwrap().blades, 1);
    let one = |r: &CaseResult| r.hub[2][1].magnitude();
    let ratio = one(&warm) / one(&cold);
    assert!((ratio - 1.0).abs() < 0.03, "{} {}", one(&warm), one(&cold));
}
