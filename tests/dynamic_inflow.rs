//! Pitt-Peters' finite-state inflow (`inflow = "dynamic"`) through the trim: momentum theory
//! in hover, its own gain equations at every trimmed point (recomputed here from the case's
//! blade histories, not from the trim's residuals), and the first-harmonic gradients in
//! forward flight beside Coleman's and Drees' models.

use rotorfault::aero::AeroKind;
use rotorfault::aero::inflow::{InflowKind, RotorAeroLoads, drees_gradients, glauert};
use rotorfault::aero::pitt_peters::gain_matrix;
use rotorfault::case::{CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::rotor::{Rotor, presets};
use rotorfault::units::N_PER_LBF;

const WEIGHT_LB: f64 = 16_000.0;

fn spec(rotor: Rotor, knots: f64, inflow: InflowKind, fault: Option<&str>) -> CaseSpec {
    let mut options = ModelOptions::for_aero(AeroKind::QuasiSteady);
    options.inflow = inflow;
    CaseSpec {
        fuselage: None,
        rotor,
        condition: Condition::propulsive(Speed::Knots(knots), WEIGHT_LB * N_PER_LBF),
        faults: fault
            .map(|f| vec![(f.parse().unwrap(), 2)])
            .unwrap_or_default(),
        options,
    }
}

fn sh60() -> Rotor {
    presets::load("sh60").unwrap().unwrap()
}

/// The rotor's thrust and first moments of lift at trim, from the case's blade histories.
fn aero_loads(r: &CaseResult, rotor: &Rotor) -> RotorAeroLoads {
    let hist: Vec<_> = r.blades.iter().map(|b| &b.history).collect();
    let [ms, mc] = rotorfault::loads::lift_moments(&hist);
    let t = &r.trim;
    let norm = t.thrust_n / t.ct;
    RotorAeroLoads {
        ct: t.ct,
        cs: ms / (norm * rotor.radius_m),
        cc: mc / (norm * rotor.radius_m),
    }
}

/// The trimmed field's mean induced inflow and Pitt-Peters' gains there.
fn induced(r: &CaseResult) -> f64 {
    let t = &r.trim;
    t.lambda - t.mu * t.alpha_s_deg.to_radians().tan()
}

/// Hover: the mean is momentum theory, lambda = sqrt(kappa CT / 2), to the trim's own
/// residual (the thrust row of the gain matrix is Glauert's equation); an axisymmetric rotor
/// (no airframe, no fault) has no moments and trims to the uniform model's answer bit for bit.
#[test]
fn in_hover_the_mean_is_momentum_theory() {
    let alone = presets::sh60_rotor_alone().unwrap();
    let kappa = alone.induced_power_factor;
    let uniform = run_case(&spec(alone.clone(), 0.0, InflowKind::Uniform, None)).unwrap();
    let dynamic = run_case(&spec(alone.clone(), 0.0, InflowKind::Dynamic, None)).unwrap();
    assert_eq!(dynamic.trim, uniform.trim);
    assert_eq!(dynamic.hub, uniform.hub);
    assert_eq!((dynamic.trim.lambda_1c, dynamic.trim.lambda_1s), (0.0, 0.0));
    // A pitch-link fault on the rotor alone: the odd blade's extra lift turns with it, a
    // 1/rev moment in the airframe's frame whose revolution mean is zero, so the steady
    // states are zero (the trim takes its axisymmetric path, which does not iterate them:
    // this row checks the mean, not the states). The SH-60's airframe (tail rotor, CG offset) asks for cyclic:
    // mean moments and first-harmonic inflow. In both the mean stays momentum theory (the
    // thrust-moment coupling goes with tan(chi / 2) = 0).
    for (rotor, fault, moments) in [
        (alone, Some("pitch_link:-5clicks"), false),
        (sh60(), None, true),
        (sh60(), Some("pitch_link:-5clicks"), true),
    ] {
        let r = run_case(&spec(rotor, 0.0, InflowKind::Dynamic, fault)).unwrap();
        let t = &r.trim;
        let want = (kappa * t.ct / 2.0).sqrt();
        let tol = r.convergence.trim_residual.max(1e-13) * 1.01;
        assert!(
            (t.lambda - want).abs() <= tol,
            "{fault:?}: {} {want}",
            t.lambda
        );
        let first = t.lambda_1c.hypot(t.lambda_1s);
        assert_eq!(first > 1e-4 * t.lambda, moments, "{fault:?}: {first}");
    }
}

/// Checks that the trimmed field of `r` solves Pitt-Peters' gain equations with the loads of
/// the case's own blades, to the trim's residual.
fn assert_gain_equations(r: &CaseResult, rotor: &Rotor, what: &str) {
    let kappa = rotor.induced_power_factor;
    let t = &r.trim;
    let c = aero_loads(r, rotor);
    let alpha = t.alpha_s_deg.to_radians();
    // The trim's momentum mean, from which the model takes its mass-flow parameters.
    let lam_m = glauert(kappa * t.ct, t.mu, alpha);
    let l = gain_matrix(t.mu, lam_m, lam_m - t.mu * alpha.tan());
    let want_1s = l[1][1] * c.cs;
    let want_1c = l[2][0] * kappa * c.ct + l[2][2] * c.cc;
    let want_mean = lam_m + l[0][2] * c.cc;
    // The trim's residual bounds each state's equation; the loads' thrust is the trimmed
    // thrust to the same order.
    let tol = 2.0 * r.convergence.trim_residual.max(1e-12) + 1e-9 * want_1c.abs();
    assert!(
        (t.lambda_1s - want_1s).abs() <= tol,
        "{what}: 1s {} {want_1s}",
        t.lambda_1s
    );
    assert!(
        (t.lambda_1c - want_1c).abs() <= tol,
        "{what}: 1c {} {want_1c}",
        t.lambda_1c
    );
    assert!(
        (t.lambda - want_mean).abs() <= tol,
        "{what}: mean {} {want_mean}",
        t.lambda
    );
}

/// At every trimmed point the first-harmonic inflow solves the gain equations with the loads
/// of the rotor's own blades: lambda_1s = L11 C_s, lambda_1c = L20 kappa C_T + L22 C_c, and
/// the mean carries L02 C_c beyond Glauert's (recomputed from the case's blade histories, to
/// the trim's residual). Hover and three speeds, with and without a fault.
#[test]
fn the_trimmed_inflow_solves_the_gain_equations_with_the_blades_loads() {
    let rotor = sh60();
    for knots in [0.0, 60.0, 120.0, 150.0] {
        for fault in [None, Some("pitch_link:-5clicks")] {
            let r = run_case(&spec(rotor.clone(), knots, InflowKind::Dynamic, fault)).unwrap();
            assert_gain_equations(&r, &rotor, &format!("{knots} kt {fault:?}"));
        }
    }
}

/// Forward flight, trimmed SH-60 (articulated: its blades carry little aerodynamic moment
/// through the hinges, so the gradient is mostly the thrust's): the longitudinal gradient kx =
/// lambda_1c / lambda_i0 follows Pitt-Peters' (15 pi/32) tan(chi/2) within 8 % (measured: -2 %
/// at 40 kt to +5 % at 150 kt, the moment part growing with speed), lies above
/// Coleman's tan(chi/2) by about that factor 1.47 and, like Drees', grows from low speed; the
/// lateral gradient stays small (Pitt-Peters has no lateral term from thrust; Drees' -2 mu
/// comes from his vortex model). The larger longitudinal gradient asks for more positive
/// lateral cyclic theta1c than Drees' (the lateral gradients barely move it: zeroing Drees'
/// ky moves theta1c by 0.02-0.03 deg, theta1s by 0.3 deg; measured by an audit), as the
/// chain uniform, Drees, Pitt-Peters does in docs/validation.md section 7.
#[test]
fn forward_flight_gradients_follow_the_skew_trend_of_coleman_and_drees() {
    let rotor = sh60();
    let mut last_kx = 0.0;
    for knots in [40.0, 80.0, 120.0, 150.0] {
        let r = run_case(&spec(rotor.clone(), knots, InflowKind::Dynamic, None)).unwrap();
        let lin = run_case(&spec(rotor.clone(), knots, InflowKind::Linear, None)).unwrap();
        let t = &r.trim;
        let li = induced(&r);
        let chi = t.mu.atan2(t.lambda);
        let kx = t.lambda_1c / li;
        let pp = 15.0 * std::f64::consts::PI / 32.0 * (chi / 2.0).tan();
        let coleman = (chi / 2.0).tan();
        let (drees, _) = drees_gradients(t.mu, t.lambda);
        assert!(
            (kx / pp - 1.0).abs() < 0.08,
            "{knots} kt: kx {kx}, no-moment {pp}"
        );
        assert!(
            kx > 1.3 * coleman && kx < 1.6 * coleman,
            "{knots}: {kx} {coleman}"
        );
        assert!(kx > 0.8 * drees, "{knots}: {kx} Drees {drees}");
        assert!(kx > last_kx, "{knots}: kx {kx} after {last_kx}");
        last_kx = kx;
        let ky = t.lambda_1s / li;
        assert!(ky.abs() < 0.1 * 2.0 * t.mu, "{knots}: ky {ky}");
        // The longitudinal gradient (larger here) is answered by lateral cyclic theta1c.
        assert!(
            lin.trim.theta1c_deg < t.theta1c_deg,
            "{knots}: theta1c linear {} dynamic {}",
            lin.trim.theta1c_deg,
            t.theta1c_deg
        );
        // Same thrust and close mean inflow (the mean is Glauert's in both, with a small
        // moment part here).
        assert!((t.lambda / lin.trim.lambda - 1.0).abs() < 0.02, "{knots}");
    }
}

/// Wind-tunnel trim (seed 002's S-76 at mu = 0.38): the states join the three controls, the
/// trim converges with them to the thrust target, and the field solves the gain equations.
/// The shaft's 5 deg aft tilt makes the total inflow negative (upflow, lambda = -0.024): the
/// skew angle is taken from |lambda| (chi = 86 deg, not 94), and with it the gradient is the
/// no-moment value within 2 % (the moments' part is 0.1 % here).
#[test]
fn the_wind_tunnel_trim_carries_the_states() {
    let rotor = presets::load("s76").unwrap().unwrap();
    let mut options = ModelOptions::for_aero(AeroKind::QuasiSteady);
    options.inflow = InflowKind::Dynamic;
    let spec = CaseSpec {
        fuselage: None,
        rotor,
        condition: Condition::wind_tunnel(Speed::AdvanceRatio(0.38), 0.0801, -5f64.to_radians()),
        faults: vec![],
        options,
    };
    let r = run_case(&spec).unwrap();
    assert!((r.trim.ct_over_sigma / 0.0801 - 1.0).abs() < 1e-6);
    assert_gain_equations(&r, &spec.rotor, "s76 mu 0.38");
    assert!(r.trim.lambda < 0.0, "upflow: {}", r.trim.lambda);
    let chi = r.trim.mu.atan2(r.trim.lambda.abs());
    let kx = r.trim.lambda_1c / induced(&r);
    let pp = 15.0 * std::f64::consts::PI / 32.0 * (chi / 2.0).tan();
    assert!((kx / pp - 1.0).abs() < 0.02, "kx {kx} no-moment {pp}");
}

/// The binary: `case --inflow dynamic` reports the field's first harmonics, and a campaign
/// with `[model] inflow = "dynamic"` runs and records the model in its cases table.
#[test]
fn the_binary_takes_dynamic_inflow_in_case_and_campaigns() {
    use crate::util::{rf, run_campaign_ok, tempdir};
    let (code, out, err) = rf(&[
        "case",
        "--mu",
        "0.25",
        "--inflow",
        "dynamic",
        "--aero",
        "quasi-steady",
        "--format",
        "json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t = &v["baseline"]["trim"];
    let (l1c, lam) = (
        t["lambda_1c"].as_f64().unwrap(),
        t["lambda"].as_f64().unwrap(),
    );
    assert!(l1c > 0.2 * lam && l1c < lam, "{t}");
    let dir = tempdir();
    let campaign = dir.path().join("pp.toml");
    std::fs::write(
        &campaign,
        "name = \"pp\"\nseed = 1\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [100]\n\
         weight_lb = [16000]\n[model]\naero = \"quasi-steady\"\ninflow = \"dynamic\"\n\
         [[fault]]\nkind = \"pitch_link\"\nunit = \"deg\"\nseverity = [0.5]\nblades = [2]\n",
    )
    .unwrap();
    let ds = run_campaign_ok(&campaign, &dir.path().join("out"), "pp");
    use arrow_array::Array;
    use rotorfault::dataset::{Table, io, read};
    let listing = io::list(&read::data_dir(&ds).join(Table::Cases.name())).unwrap();
    let mut inflows = Vec::new();
    for (_, p) in listing.parts {
        for b in io::read_columns(&p, Table::Cases, Some(&["inflow"])).unwrap() {
            let c = rotorfault::dataset::tables::strings(&b, "inflow").unwrap();
            inflows.extend((0..c.len()).map(|i| c.value(i).to_string()));
        }
    }
    assert_eq!(inflows, ["dynamic", "dynamic"]);
}
