//! The trailing-edge flap of seed 002 on the rotor: a flap at rest changes nothing but the
//! quadrature, the open-loop inputs and the higher-harmonic controller against the seed's
//! numbers (mu = 0.38, CT/sigma = 0.0801, shaft -5 deg, wind-tunnel trim, the unsteady
//! aerodynamics the seed used).

use std::sync::Arc;

use rotorfault::aero::device::{SectionIncrement, StaticIncrement};
use rotorfault::aero::flap::{FlapHarmonic, FlapSchedule};
use rotorfault::case::{CaseSpec, Components, run_case, run_case_with};
use rotorfault::control::{HhcOptions, control};
use rotorfault::rotor::presets;

/// Seed 002's condition on a preset.
fn seed002(preset: &str) -> CaseSpec {
    presets::seed002_spec(preset).expect("a preset")
}

fn with_input(mut s: CaseSpec, harmonics: &[&str]) -> CaseSpec {
    s.rotor.flap.as_mut().unwrap().schedule = FlapSchedule {
        harmonics: harmonics
            .iter()
            .map(|h| h.parse::<FlapHarmonic>().unwrap())
            .collect(),
    };
    s
}

fn fz4(r: &rotorfault::case::CaseResult) -> f64 {
    r.hub[2][4].magnitude()
}

#[test]
fn a_flap_at_rest_is_the_rotor_without_it_to_the_quadrature() {
    let flapped = seed002("s76-flap");
    let at_rest = run_case(&flapped).unwrap();
    // The same rotor without the flap, carrying instead a device of zero increments over the
    // flap's span (the same quadrature breakpoints): identical to the last bit, except the
    // flap's own hinge moment, which a flap at rest still reports.
    let mut plain = flapped.clone();
    let flap = plain.rotor.flap.take().unwrap();
    let zero = StaticIncrement {
        name: "zero",
        r1_m: flap.r1_m,
        r2_m: flap.r2_m,
        setting_rad: 0.0,
        increment: SectionIncrement::default(),
    };
    let mut c = Components::registered(&plain);
    for k in 1..=4 {
        c = c.device(k, Arc::new(zero.clone()));
    }
    let same = run_case_with(&plain, c).unwrap();
    assert_eq!(same.trim, at_rest.trim);
    assert_eq!(same.hub, at_rest.hub);
    assert_eq!(same.track, at_rest.track);
    let h = &at_rest.blades[0].history.device_hinge_n_m;
    assert_eq!(h.len(), 1);
    assert!(
        h[0].iter().any(|v| *v != 0.0),
        "the hinge moment of the blade's angle of attack"
    );
    // Without any device the 16 stations are laid out without the flap's edges as segment
    // ends (`span_segments`): the spanwise quadrature moves the answer by a little (measured:
    // collective 0.0009 deg, sine cyclic 0.0017 deg, 4/rev Fz 0.03 %, within the 16 stations'
    // own error: 0.25 % and 0.30 % from the 128-station values; held to 0.01 deg and 1 %).
    let none = run_case(&plain).unwrap();
    assert!((none.trim.theta0_deg - at_rest.trim.theta0_deg).abs() < 0.01);
    assert!((none.trim.theta1s_deg - at_rest.trim.theta1s_deg).abs() < 0.01);
    let d4 = (fz4(&none) / fz4(&at_rest) - 1.0).abs();
    assert!(d4 < 0.01, "4/rev Fz {} vs {}", fz4(&none), fz4(&at_rest));
    // A rotor without a flap cannot be controlled.
    let e = control(&plain, &HhcOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no trailing-edge flap"), "{e}");
}

/// Seed 002 Fig. 4: "open loop inputs introduce a 3/rev torsional response not readily observed
/// in the baseline case". The 3/rev input (0, -1.5 deg) drives the blade's 3/rev tip torsion
/// (measured 3.9 times the flap at rest; its 3/rev hinge moment 5.6 times) and the flap's hinge moment follows the
/// input at 3/rev; the actuator works (a non-zero peak power).
#[test]
fn a_3_per_rev_flap_input_drives_the_blades_3_per_rev_torsion() {
    let base = run_case(&seed002("s76-flap")).unwrap();
    let s = with_input(seed002("s76-flap"), &["3:0,-1.5"]);
    let driven = run_case(&s).unwrap();
    let t = |r: &rotorfault::case::CaseResult| r.blades[0].tip_torsion[3].magnitude();
    assert!(
        t(&driven) > 3.0 * t(&base),
        "{} -> {} rad",
        t(&base),
        t(&driven)
    );
    // The same in the modal response (seed Fig. 4: "open loop inputs introduce a 3/rev
    // torsional response"): the first torsion mode's 3/rev amplitude, measured 2.2e-3 -> 11.3e-3
    // rad at the tip, and the torsion mode is the one the input moves most.
    let modal3 = |r: &rotorfault::case::CaseResult, kind| {
        let m = (r.blades[0].history.modes.iter())
            .find(|m| m.kind == kind)
            .unwrap();
        rotorfault::harmonics::analyze(&m.amplitude, 3)[3].magnitude()
    };
    use rotorfault::structure::ModeKind;
    let torsion = (
        modal3(&base, ModeKind::Torsion),
        modal3(&driven, ModeKind::Torsion),
    );
    assert!(torsion.1 > 3.0 * torsion.0, "{torsion:?}");
    let lag = (modal3(&base, ModeKind::Lag), modal3(&driven, ModeKind::Lag));
    assert!(
        (lag.1 - lag.0).abs() < 0.1 * (torsion.1 - torsion.0),
        "{lag:?}"
    );
    let hinge = |r: &rotorfault::case::CaseResult| {
        rotorfault::harmonics::analyze(&r.blades[0].history.device_hinge_n_m[0], 3)[3].magnitude()
    };
    assert!(
        hinge(&driven) > 4.0 * hinge(&base),
        "{} vs {}",
        hinge(&driven),
        hinge(&base)
    );
    // The steady hinge moment per unit deflection, (F5 - F4 F10 + F10 F12) / (2 pi) = 0.0369
    // per rad for E = 0.2, on 1/2 rho U^2 c^2 over the span at U ~ 0.9 Omega R: about 2.1 N m
    // for 1.5 deg, the order of the 3/rev hinge moment (measured 1.9 N m).
    assert!((1.0..4.0).contains(&hinge(&driven)), "{}", hinge(&driven));
    let flap = s.rotor.flap.as_ref().unwrap();
    let a = rotorfault::control::actuation(&driven, flap, s.rotor.omega_rad_s);
    assert!(a.power_peak_w > 0.0 && a.hinge_peak_n_m >= hinge(&driven));
}

/// The optimum single-harmonic inputs (the controller on one harmonic, the 4/rev vertical shear
/// alone) against seed 002's carpet-map optima (docs/validation.md section 10): the seed finds
/// about 80 % (3/rev) and 90 % (4/rev) reductions on its +/-3 deg maps; here each optimum lies
/// inside that range and removes the shear (measured 99.9 % and 100.0 %). The 3/rev optimum's
/// phase is the seed's within 6 deg (measured -95 against -90); its amplitude 1.7 times the
/// seed's (2.53 deg against 1.5), the 4/rev one 1.25 times (1.40 against 1.12) and 31 deg away
/// in phase. Halving the torsion stiffness moves the 4/rev optimum by 59 deg (60 on the
/// uniform stations before the tip grading; the seed says "nearly 90", its own two optima
/// differ by 72): held to 45-100 deg, which
/// brackets both; just outside issue 15's 90 +/- 30 for the presets' split of the torsional
/// flexibility (mostly at the pitch link), inside it for a blade whose twist is elastic
/// (`the_torsion_halved_phase_shift_of_a_blade_with_elastic_twist_is_the_seeds`).
#[test]
fn seed002_single_harmonic_optima_and_the_torsion_halved_phase_shift() {
    let one = |preset: &str, n: u32| {
        let o = HhcOptions {
            harmonics: vec![n],
            ..HhcOptions::default()
        };
        let r = control(&seed002(preset), &o).unwrap();
        assert!(r.converged, "{preset} {n}/rev");
        let u = r.steps.last().unwrap().input_deg[0];
        (r, u[0].hypot(u[1]), u[1].atan2(u[0]).to_degrees())
    };
    let (r3, a3, p3) = one("s76-flap", 3);
    assert!(
        r3.reduction(2) > 0.80 && a3 <= 3.0,
        "3/rev: {} at {a3} deg",
        r3.reduction(2)
    );
    assert!((p3 + 90.0).abs() < 15.0, "3/rev optimum phase {p3}");
    let (r4, a4, p4) = one("s76-flap", 4);
    assert!(
        r4.reduction(2) > 0.90 && a4 <= 3.0,
        "4/rev: {} at {a4} deg",
        r4.reduction(2)
    );
    let (rs, as_, ps) = one("s76-flap-soft", 4);
    assert!(
        rs.reduction(2) > 0.85 && as_ <= 3.0,
        "soft 4/rev: {}",
        rs.reduction(2)
    );
    // The soft blade needs more input (the seed: "slightly higher amplitude").
    assert!(as_ > a4, "{as_} vs {a4}");
    let shift = p4 - ps;
    assert!((45.0..100.0).contains(&shift), "phase shift {shift} deg");
    // The actuator: hinge moments of a few N m for this 0.67 m flap of 7.9 cm chord.
    assert!(r3.actuation.hinge_peak_n_m > 0.1 && r3.actuation.hinge_peak_n_m < 100.0);
}

/// Issue 15's closed-loop target: the 4/rev vertical shear at least 95 % below baseline within
/// the actuator limits (flap harmonics 2-5, 3 deg each). Measured 99.99 % in 3 steps (28
/// trimmed cases). Weighting every shear and hub moment instead trades them against each other:
/// the weighted sum must still fall.
#[test]
fn the_controller_removes_the_4_per_rev_vertical_shear_within_the_actuator_limits() {
    let r = control(&seed002("s76-flap"), &HhcOptions::default()).unwrap();
    assert!(r.converged);
    assert!(
        r.reduction(2) > 0.95,
        "Fz {} -> {}",
        r.baseline_nb[2],
        r.controlled_nb[2]
    );
    for c in &r.steps.last().unwrap().input_deg {
        assert!(c[0].hypot(c[1]) <= 3.0 + 1e-12, "{c:?}");
    }
    let o = HhcOptions {
        targets: (0..5).map(|c| (c, 1.0)).collect(),
        ..HhcOptions::default()
    };
    let all = control(&seed002("s76-flap"), &o).unwrap();
    let v = &all.steps;
    assert!(v.last().unwrap().vibration < 0.5 * v[0].vibration, "{v:?}");
}

/// A rotor file's `[flap]` is checked like every other table (file, line, key), and `--flap`
/// on a rotor without one, or with a malformed input, is a clear error.
#[test]
fn bad_flaps_and_flap_inputs_are_clear_errors() {
    use rotorfault::rotor::file::parse_str;
    let text = presets::text("s76").unwrap();
    let good = format!("{text}\n[flap]\nr1_m = 5.7\nr2_m = 6.37\nchord_ratio = 0.2\n");
    let r = parse_str(std::path::Path::new("f.toml"), &good).unwrap();
    assert_eq!(r.flap.unwrap().chord_ratio, 0.2);
    let massy = format!("{good}mass_kg_per_m = 2\ncg_aft_of_hinge_m = 0.02\ninertia_kg_m = 1e-3\n");
    let r = parse_str(std::path::Path::new("f.toml"), &massy).unwrap();
    assert_eq!(r.flap.unwrap().inertia.cg_aft_of_hinge_m, 0.02);
    for (table, key) in [
        ("r1_m = 6.0\nr2_m = 5.9\nchord_ratio = 0.2", "flap.r2_m"),
        ("r1_m = 5.7\nr2_m = 7.0\nchord_ratio = 0.2", "flap.r2_m"),
        (
            "r1_m = 5.7\nr2_m = 6.3\nchord_ratio = 0.9",
            "flap.chord_ratio",
        ),
        ("r1_m = 5.7\nr2_m = 6.3", "chord_ratio"),
        (
            "r1_m = 5.7\nr2_m = 6.3\nchord_ratio = 0.2\nhinge = 1",
            "hinge",
        ),
        (
            "r1_m = 5.7\nr2_m = 6.3\nchord_ratio = 0.2\nmass_kg_per_m = 2\ncg_aft_of_hinge_m = 0.05\ninertia_kg_m = 1e-3",
            "flap.inertia_kg_m",
        ),
        (
            "r1_m = 5.7\nr2_m = 6.3\nchord_ratio = 0.2\ncg_aft_of_hinge_m = 0.05",
            "flap.cg_aft_of_hinge_m",
        ),
        (
            "r1_m = 5.7\nr2_m = 6.3\nchord_ratio = 0.2\nmass_kg_per_m = -1",
            "flap.mass_kg_per_m",
        ),
    ] {
        let e = parse_str(
            std::path::Path::new("f.toml"),
            &format!("{text}\n[flap]\n{table}\n"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("f.toml") && e.contains(key), "{table}: {e}");
    }
    let base = [
        "case",
        "--rotor",
        "s76",
        "--mu",
        "0.38",
        "--trim",
        "windtunnel",
        "--ct-sigma",
        "0.08",
    ];
    let (code, _, err) = crate::util::rf(&[&base[..], &["--flap", "3:0,-1.5"]].concat());
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no trailing-edge flap"), "{err}");
    let mut with_flap = base.to_vec();
    with_flap[2] = "s76-flap";
    for bad in ["3:0", "3:0,-45", "x:1,1", "3:0,1@x", "3:0,1@9"] {
        let (code, _, err) = crate::util::rf(&[&with_flap[..], &["--flap", bad]].concat());
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(
            err.contains("flap input") || err.contains("blade"),
            "{bad}: {err}"
        );
    }
}

/// The flap faults (issue 15 item 6). In forward flight on the S-76 with its flap (propulsive
/// trim, 120 kt):
/// - a flap stuck 2 deg trailing edge down on blade 1 makes a 1/rev vertical hub force
///   (measured 1340 N, from 1e-11) and splits the track, the faulty blade low (blade 1 against
///   blade 3, -0.087 m): at this speed the flap's nose-down moment twists the torsionally soft
///   blade (5.7 /rev) down by more than the flap's own lift raises it, as a servo flap acts;
/// - an actuator that lost all its authority is a flap stuck at rest, to the bit;
/// - a drive with 2 deg of play on a flap at rest: the blade's hinge moment holds the trailing
///   edge up by 1 deg over most of the revolution and reverses on the advancing side (at 63 of 72
///   azimuths positive), so the flap crosses its play there: a smaller 1/rev than a flap stuck
///   at -1 deg (measured 59 against 671 N), and not nothing.
#[test]
fn flap_faults_give_one_per_rev_signatures() {
    use rotorfault::case::run_comparison;
    let mut s = presets::seed002_spec("s76-flap").unwrap();
    s.condition = rotorfault::case::Condition::propulsive(
        rotorfault::case::Speed::Knots(120.0),
        10_500.0 * rotorfault::units::N_PER_LBF,
    );
    let with = |faults: &[(&str, usize)]| {
        let mut f = s.clone();
        f.faults = faults
            .iter()
            .map(|(t, k)| (t.parse().unwrap(), *k))
            .collect();
        f
    };
    let fz1 = |r: &rotorfault::case::CaseResult| r.hub[2][1].magnitude();
    let (base, stuck) = run_comparison(&with(&[("flap_stuck:2deg", 1)])).unwrap();
    assert!(
        fz1(&base) < 1e-6 && fz1(&stuck) > 500.0,
        "{} -> {}",
        fz1(&base),
        fz1(&stuck)
    );
    let split = stuck.track[0].flap_m - stuck.track[2].flap_m;
    assert!(split < -0.02, "track split {split} m");
    // All authority lost: the flap at rest, as stuck at 0 deg.
    let driven = |fault: &str| {
        let mut d = with(&[(fault, 2)]);
        d.rotor.flap.as_mut().unwrap().schedule.harmonics = vec!["3:0,-1.5".parse().unwrap()];
        run_case(&d).unwrap()
    };
    let (lost, stuck0) = (driven("flap_gain:100%"), driven("flap_stuck:0deg"));
    assert_eq!(lost.hub, stuck0.hub);
    assert_eq!(lost.trim, stuck0.trim);
    // Half the authority: between the healthy rotor and the lost actuator.
    let half_gain = driven("flap_gain:50%");
    let fz3 = |r: &rotorfault::case::CaseResult| r.hub[2][1].magnitude();
    assert!(fz3(&half_gain) > 1.0 && fz3(&half_gain) < fz3(&lost));
    // Play in the drive.
    let (_, play) = run_comparison(&with(&[("flap_freeplay:2deg", 1)])).unwrap();
    let (_, at_side) = run_comparison(&with(&[("flap_stuck:-1deg", 1)])).unwrap();
    assert!(
        fz1(&play) > 20.0 && fz1(&play) < 0.5 * fz1(&at_side),
        "{} vs {}",
        fz1(&play),
        fz1(&at_side)
    );
    // No flap, no flap fault.
    let mut sh = s.clone();
    sh.rotor.flap = None;
    sh.faults = vec![("flap_stuck:1deg".parse().unwrap(), 1)];
    let e = run_case(&sh).unwrap_err().to_string();
    assert!(e.contains("no trailing-edge flap"), "{e}");
}

/// A stuck flap on a rotor with flaps is found by `diagnose` (issue 15 item 6): a signature
/// database of the S-76 with its flap (the representative sh60 airframe for the seats; 80 and
/// 120 kt, 10,500 lb; stuck flaps, bent tabs, pitch links and balance weights on blade 1), and
/// a record of the flap stuck 1.5 deg down on blade 3 at both speeds (a severity between the
/// database's): the answer names the kind, the blade and the severity.
#[test]
fn a_stuck_flap_is_found_by_diagnose() {
    use serde_json::{Value, json};
    let dir = crate::util::tempdir();
    let c = dir.path().join("s76_flap_mini.toml");
    std::fs::write(
        &c,
        "name = \"s76_flap_mini\"\nrotor = \"s76-flap\"\nfuselage = \"sh60\"\n\
         [conditions]\nspeed_kt = [80, 120]\nweight_lb = [10500]\n\
         [model]\naero = \"quasi-steady\"\ninflow = \"linear\"\n\
         [[fault]]\nkind = \"flap_stuck\"\nunit = \"deg\"\nseverity = [-2, -1, 1, 2]\nblades = [1]\n\
         [[fault]]\nkind = \"tab\"\nunit = \"in\"\nseverity = [-0.03, -0.015, 0.015, 0.03]\nblades = [1]\n\
         [[fault]]\nkind = \"pitch_link\"\nunit = \"clicks\"\nseverity = [-16, -8, 8, 16]\nblades = [1]\n\
         [[fault]]\nkind = \"mass_imbalance\"\nunit = \"lb\"\nseverity = [-3, -1.5, 1.5, 3]\nblades = [1]\n",
    )
    .unwrap();
    let ds = crate::util::run_campaign_ok(&c, dir.path(), "s76_flap_mini");
    let fuselage = std::sync::Arc::new(
        rotorfault::fuselage::presets::load("sh60")
            .unwrap()
            .unwrap(),
    );
    let regime = |kt: f64| -> Value {
        let mut s = presets::seed002_spec("s76-flap").unwrap();
        s.condition = rotorfault::case::Condition::propulsive(
            rotorfault::case::Speed::Knots(kt),
            10_500.0 * rotorfault::units::N_PER_LBF,
        );
        s.options = rotorfault::case::ModelOptions {
            inflow: rotorfault::aero::inflow::InflowKind::Linear,
            ..rotorfault::case::ModelOptions::default()
        };
        s.fuselage = Some(fuselage.clone());
        s.faults = vec![("flap_stuck:1.5deg".parse().unwrap(), 3)];
        crate::util::regime_json(&rotorfault::diagnose::record::Regime::from_case(
            &run_case(&s).unwrap(),
            kt,
            &["copilot_vertical", "pilot_vertical"],
        ))
    };
    let record = json!({"rotor": "s76-flap", "regimes": [regime(80.0), regime(120.0)]});
    let f = dir.path().join("r.json");
    std::fs::write(&f, record.to_string()).unwrap();
    let v = crate::util::diagnose_json(&f, &ds);
    let p = &v["primary"];
    assert_eq!(p["fault_kind"], "flap_stuck", "{v}");
    assert_eq!(p["blades"], json!([3]), "{v}");
    let sev = p["severity"].as_f64().unwrap();
    // Noise-free record, between grid severities: measured 1.501 deg.
    assert!((sev - 1.5).abs() < 0.15, "{sev}: {v}");
    let advice = p["advice"].as_str().unwrap();
    assert!(advice.contains("stuck at 1.5 deg"), "{advice}");
}

/// Individual blade control: a harmonic on one blade alone makes the rotor dissimilar (a 1/rev
/// hub force the collective input cannot make), and only that blade's flap moves.
#[test]
fn a_flap_input_on_one_blade_alone_is_individual_blade_control() {
    let mut s = seed002("s76-flap");
    let h: FlapHarmonic = "1:0.5,0".parse().unwrap();
    s.rotor.flap.as_mut().unwrap().blade_harmonics = vec![(2, h)];
    let r = run_case(&s).unwrap();
    let base = run_case(&seed002("s76-flap")).unwrap();
    assert!(base.hub[2][1].magnitude() < 1e-6);
    assert!(
        r.hub[2][1].magnitude() > 10.0,
        "{}",
        r.hub[2][1].magnitude()
    );
    // The change of each blade's 1/rev hinge moment from the flap at rest (vector difference):
    // blade 2's flap moves, the others only feel the rotor's new trim.
    let change = |k: usize| {
        let a = rotorfault::harmonics::analyze(&r.blades[k].history.device_hinge_n_m[0], 1)[1];
        let b = rotorfault::harmonics::analyze(&base.blades[k].history.device_hinge_n_m[0], 1)[1];
        a.minus(&b).magnitude()
    };
    assert!(
        change(1) > 3.0 * change(0),
        "{} vs {}",
        change(1),
        change(0)
    );
    s.rotor.flap.as_mut().unwrap().blade_harmonics = vec![(5, h)];
    let e = run_case(&s).unwrap_err().to_string();
    assert!(e.contains("blade 5"), "{e}");
}

/// `rotorfault hhc` drives the controller from the command line: JSON with every step, the
/// converged schedule and the Nb/rev loads; a rotor without a flap or an unknown target exits 2.
#[test]
fn the_hhc_command_reports_the_converged_controller() {
    let base = [
        "hhc",
        "--rotor",
        "s76-flap",
        "--mu",
        "0.38",
        "--trim",
        "windtunnel",
        "--shaft-deg",
        "-5",
        "--ct-sigma",
        "0.0801",
        "--aero",
        "unsteady",
    ];
    let (code, out, err) =
        crate::util::rf(&[&base[..], &["--harmonics", "4", "--format", "json"]].concat());
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["converged"], true, "{v}");
    let fz = &v["hub"][2];
    assert_eq!(fz["component"], "fz");
    let (b, c) = (
        fz["baseline"].as_f64().unwrap(),
        fz["controlled"].as_f64().unwrap(),
    );
    assert!(c < 0.05 * b, "{b} -> {c} lb");
    let sched = v["schedule"].as_array().unwrap();
    assert_eq!(sched.len(), 1);
    assert!(sched[0].as_str().unwrap().starts_with("4:"), "{v}");
    let mut plain = base.to_vec();
    plain[2] = "s76";
    let (code, _, err) = crate::util::rf(&plain);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no trailing-edge flap"), "{err}");
    let (code, _, err) = crate::util::rf(&[&base[..], &["--targets", "fq"]].concat());
    assert_eq!(code, Some(2), "{err}");
}

/// Flap inputs as a campaign axis (issue 15 item 2): a `[flap_inputs]` grid runs every
/// condition at every input, the dataset names the input in `flap_harmonic`, `flap_cos_deg`,
/// `flap_sin_deg` and the schedule the case ran in `flap_schedule`, and each case's 4/rev hub
/// loads are those of `run_case` on the same schedule: to the bit for a baseline (the campaign
/// builds the same spec), to 1e-6 for a faulted case (the runner starts its trim from the
/// baseline's, `run_case` from cold: they stop at different points inside the trim tolerance;
/// measured up to 1.6e-7 of the amplitude). Flap inputs on a rotor without a flap, a flap
/// fault on one, and a harmonic outside 1..=20 are load-time errors naming file, line and key.
#[test]
fn flap_inputs_are_a_campaign_axis_with_their_own_columns() {
    use arrow_array::{Array, Float64Array, Int32Array, ListArray};
    use rotorfault::dataset::{Table, io, read};
    let dir = crate::util::tempdir();
    let text = r#"name = "flaps"
rotor = "s76-flap"
[conditions]
mu = [0.38]
trim = "windtunnel"
ct_over_sigma = [0.0801]
shaft_deg = [-5]
[model]
aero = "unsteady"
inflow = "linear"
[flap_inputs]
harmonic = [4]
cos_deg = [0, 1.0]
sin_deg = [0.5]
[[fault]]
kind = "flap_stuck"
severity = [1.5]
blades = [2]
"#;
    let file = dir.path().join("flaps.toml");
    std::fs::write(&file, text).unwrap();
    let out = crate::util::run_campaign_ok(&file, &dir.path().join("out"), "flaps");
    let data = read::data_dir(&out);
    let mut seen = Vec::new();
    let listing = io::list(&data.join(Table::Cases.name())).unwrap();
    let harmonics = read::harmonics(&out).unwrap();
    for (_, p) in listing.parts {
        for b in io::read(&p, Table::Cases).unwrap() {
            let s = |n: &str| rotorfault::dataset::tables::strings(&b, n).unwrap();
            let f = |n: &str| {
                b.column_by_name(n)
                    .unwrap()
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .unwrap()
                    .clone()
            };
            let (ids, schedule) = (s("case_id"), s("flap_schedule"));
            let faults = b
                .column_by_name("faults")
                .unwrap()
                .as_any()
                .downcast_ref::<ListArray>()
                .unwrap()
                .clone();
            let (cos, sin) = (f("flap_cos_deg"), f("flap_sin_deg"));
            let n = b
                .column_by_name("flap_harmonic")
                .unwrap()
                .as_any()
                .downcast_ref::<Int32Array>()
                .unwrap()
                .clone();
            // The faults list as the campaign notation: "blade 2: flap_stuck:1.5deg".
            let fault_text = |i: usize| {
                let v = faults.value(i);
                let st = v
                    .as_any()
                    .downcast_ref::<arrow_array::StructArray>()
                    .unwrap();
                let col = |n: &str| st.column_by_name(n).unwrap().clone();
                let (blade, kind, sev, unit) =
                    (col("blade"), col("kind"), col("severity"), col("unit"));
                let blade = blade.as_any().downcast_ref::<Int32Array>().unwrap();
                let kind = kind
                    .as_any()
                    .downcast_ref::<arrow_array::StringArray>()
                    .unwrap();
                let sev = sev.as_any().downcast_ref::<Float64Array>().unwrap();
                let unit = unit
                    .as_any()
                    .downcast_ref::<arrow_array::StringArray>()
                    .unwrap();
                (0..st.len())
                    .map(|j| {
                        format!(
                            "blade {}: {}:{}{}",
                            blade.value(j),
                            kind.value(j),
                            sev.value(j),
                            unit.value(j)
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            };
            for i in 0..b.num_rows() {
                assert!(!n.is_null(i) && !cos.is_null(i) && !sin.is_null(i));
                let input = format!("{}:{},{}", n.value(i), cos.value(i), sin.value(i));
                assert_eq!(schedule.value(i), input);
                let mut spec = with_input(seed002("s76-flap"), &[&input]);
                if faults.value_length(i) > 0 {
                    spec.faults = vec![("flap_stuck:1.5deg".parse().unwrap(), 2)];
                }
                let r = run_case(&spec).unwrap();
                let fz = harmonics
                    .iter()
                    .find(|h| {
                        h.case_id == ids.value(i)
                            && h.source == "hub"
                            && h.component == "fz"
                            && h.harmonic == 4
                    })
                    .unwrap();
                let lb = rotorfault::classify::quantity::LB_PER_N;
                assert_eq!(fz.unit, "lb");
                let (c, s4) = (r.hub[2][4].cos * lb, r.hub[2][4].sin * lb);
                let tol = if faults.value_length(i) == 0 {
                    0.0
                } else {
                    1e-6
                };
                let amp = c.hypot(s4);
                assert!(
                    (fz.cos - c).abs() <= tol * amp && (fz.sin - s4).abs() <= tol * amp,
                    "{input} {}: dataset {} {}, run_case {c} {s4}",
                    fault_text(i),
                    fz.cos,
                    fz.sin
                );
                seen.push((input, fault_text(i)));
            }
        }
    }
    seen.sort();
    assert_eq!(
        seen,
        [
            ("4:0,0.5", ""),
            ("4:0,0.5", "blade 2: flap_stuck:1.5deg"),
            ("4:1,0.5", ""),
            ("4:1,0.5", "blade 2: flap_stuck:1.5deg"),
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );

    // Load-time errors.
    let plan_err = |t: &str| {
        let f = dir.path().join("bad.toml");
        std::fs::write(&f, t).unwrap();
        let (code, _, err) = crate::util::rf(&["plan", f.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{t}\n{err}");
        err
    };
    let e = plan_err(&text.replace("s76-flap", "s76"));
    assert!(
        e.contains("bad.toml") && e.contains("flap_inputs") && e.contains("no trailing-edge flap"),
        "{e}"
    );
    let e = plan_err(&text.replace("s76-flap", "s76").replace(
        "[flap_inputs]\nharmonic = [4]\ncos_deg = [0, 1.0]\nsin_deg = [0.5]\n",
        "",
    ));
    assert!(
        e.contains("fault[0].kind") && e.contains("no trailing-edge flap"),
        "{e}"
    );
    let e = plan_err(&text.replace("harmonic = [4]", "harmonic = [0]"));
    assert!(
        e.contains("flap_inputs.harmonic[0]") && e.contains("1..=20"),
        "{e}"
    );
    let e = plan_err(&text.replace("sin_deg = [0.5]", "sin_deg = [45]"));
    assert!(e.contains("flap_inputs.sin_deg[0]"), "{e}");
    let e = plan_err(&text.replace("sin_deg = [0.5]\n", ""));
    assert!(e.contains("sin_deg"), "{e}");
}

/// Individual blade control (issue 15 item 5, "each blade or collective"). On identical blades
/// each blade's own 3/rev and 4/rev inputs converge to the collective optimum (the blades'
/// inputs differ from it and from each other by under 0.01 deg; measured 0.002): the
/// non-collective combinations move no Nb/rev load, so the effort weight keeps them at zero.
/// On a rotor with a 0.3 deg pitch-link error on blade 2 each blade's fixed and 1/rev
/// deflections remove the 1/rev hub forces the dissimilarity makes (measured 99.7 % of Fx and
/// Fy, 99.9 % of Fz, with 0.4 deg of flap at most) without touching the 4/rev loads: in-flight
/// track and balance by the flap.
#[test]
fn individual_blade_control_matches_the_collective_and_removes_a_dissimilarity() {
    let o = HhcOptions {
        harmonics: vec![3, 4],
        ..HhcOptions::default()
    };
    let collective = control(&seed002("s76-flap"), &o).unwrap();
    let ibc = control(
        &seed002("s76-flap"),
        &HhcOptions {
            individual: true,
            ..o.clone()
        },
    )
    .unwrap();
    assert!(collective.converged && ibc.converged);
    assert!(ibc.reduction(2) > 0.95, "{}", ibc.reduction(2));
    assert_eq!(ibc.blade_harmonics.len(), 4 * 2);
    for (k, h) in &ibc.blade_harmonics {
        let c = collective
            .schedule
            .harmonics
            .iter()
            .find(|c| c.n == h.n)
            .unwrap();
        let d = (h.cos_rad - c.cos_rad)
            .hypot(h.sin_rad - c.sin_rad)
            .to_degrees();
        assert!(d < 0.01, "blade {k} {h} against {c}: {d} deg");
    }

    let mut faulted = seed002("s76-flap");
    faulted.faults = vec![("pitch_link:0.3deg".parse().unwrap(), 2)];
    let r = control(
        &faulted,
        &HhcOptions {
            harmonics: vec![0, 1],
            targets: vec![(0, 1.0), (1, 1.0), (2, 1.0)],
            target_harmonics: vec![1],
            individual: true,
            ..HhcOptions::default()
        },
    )
    .unwrap();
    assert!(r.converged);
    let one = r.loads.iter().find(|l| l.harmonic == 1).unwrap();
    for c in 0..3 {
        let red = 1.0 - one.controlled[c] / one.baseline[c];
        assert!(
            red > 0.95,
            "1/rev component {c}: {} -> {} N",
            one.baseline[c],
            one.controlled[c]
        );
    }
    assert!(
        one.baseline[2] > 500.0,
        "the fault's 1/rev Fz {} N",
        one.baseline[2]
    );
    for c in 0..3 {
        let change = (r.controlled_nb[c] / r.baseline_nb[c] - 1.0).abs();
        assert!(change < 0.02, "4/rev component {c} moved {change}");
    }
    for (_, h) in &r.blade_harmonics {
        assert!(h.cos_rad.hypot(h.sin_rad).to_degrees() < 1.0, "{h}");
    }
    // The fixed deflection has no sine: the controller never moves it.
    assert!(
        r.blade_harmonics
            .iter()
            .all(|(_, h)| h.n != 0 || h.sin_rad == 0.0)
    );
}

/// A flap with mass (issue 15 item 1: "keep the inertial coupling to torsion for a flap that
/// is not" mass balanced), driven 2 deg at 4/rev at seed 002's condition, against the massless
/// flap:
/// - a mass-balanced flap (centre of gravity on the hinge, I_h = 2e-4 kg m) adds the closed
///   form's hinge torque, integral of I_h (delta'' + Omega^2 delta) = -15 I_h Omega^2 delta over
///   the span: measured -0.0652 against -0.0661 N m (1.4 %, the rest the aerodynamic hinge
///   moment of the slightly changed twist): held to 3 %;
/// - with the centre of gravity 0.02 m aft of and ahead of the hinge the hinge torques differ
///   by the blade's twist answering the flap, but their mean is the closed form's for the
///   part even in the offset (I_h + m x e terms cancel): measured 1.4 %, held to 3 %;
/// - the blade's 4/rev tip twist moves in proportion to the flap's inertial moment about the
///   elastic axis, I_g + m x d (d = e + x its arm): the change per unit of it agrees between
///   the aft and forward centres of gravity (measured 0.0722 against 0.0730 rad per kg m), held
///   to 10 %, and an aft centre of gravity twists the other way from a forward one.
#[test]
fn a_flap_with_mass_loads_its_actuator_and_twists_the_blade() {
    use rotorfault::aero::flap::FlapInertia;
    use rotorfault::harmonics::{Harmonic, analyze};
    let s = with_input(seed002("s76-flap"), &["4:2,0"]);
    let massless = run_case(&s).unwrap();
    let run = |m: f64, x: f64, ig: f64| {
        let mut sm = s.clone();
        sm.rotor.flap.as_mut().unwrap().inertia = FlapInertia {
            mass_kg_per_m: m,
            cg_aft_of_hinge_m: x,
            inertia_kg_m: ig + m * x * x,
        };
        run_case(&sm).unwrap()
    };
    let hinge4 = |r: &rotorfault::case::CaseResult| -> Harmonic {
        analyze(&r.blades[0].history.device_hinge_n_m[0], 5)[4]
    };
    let twist4 = |r: &rotorfault::case::CaseResult| r.blades[0].tip_torsion[4];
    let flap = s.rotor.flap.as_ref().unwrap();
    let span = flap.r2_m - flap.r1_m;
    let om2 = s.rotor.omega_rad_s.powi(2);
    let delta = 2f64.to_radians();
    // Hinge aft of the elastic axis: (0.75 - E) c less the aerodynamic centre's offset ahead
    // of it (the preset's section is the same over the flap's span).
    let sec = s.rotor.blades[0].at(0.5 * (flap.r1_m + flap.r2_m));
    let e = (0.75 - flap.chord_ratio) * sec.chord_m - sec.ac_offset_m;
    let (m, ig, x) = (2.0, 2e-4, 0.02);

    let balanced = run(m, 0.0, ig);
    let want = -15.0 * ig * om2 * delta * span;
    let got = hinge4(&balanced).cos - hinge4(&massless).cos;
    assert!(
        (got / want - 1.0).abs() < 0.03,
        "balanced: {got} vs {want} N m"
    );

    let (aft, fwd) = (run(m, x, ig), run(m, -x, ig));
    let ih = ig + m * x * x;
    let want_even = -15.0 * ih * om2 * delta * span;
    let got_even = 0.5 * (hinge4(&aft).cos + hinge4(&fwd).cos) - hinge4(&massless).cos;
    assert!(
        (got_even / want_even - 1.0).abs() < 0.03,
        "mean of aft and forward: {got_even} vs {want_even} N m"
    );

    let change = |r: &rotorfault::case::CaseResult| {
        let (a, b) = (twist4(r), twist4(&massless));
        (a.cos - b.cos, a.sin - b.sin)
    };
    let k = |x: f64| ig + m * x * (e + x);
    let (ca, cf) = (change(&aft), change(&fwd));
    let (pa, pf) = (ca.0.hypot(ca.1) / k(x), cf.0.hypot(cf.1) / k(-x).abs());
    assert!(
        (pa / pf - 1.0).abs() < 0.1,
        "twist per kg m: aft {pa}, forward {pf}"
    );
    assert!(
        ca.0 * cf.0 + ca.1 * cf.1 < 0.0,
        "aft {ca:?}, forward {cf:?}"
    );
}

/// Issue 15's torsion-halved phase shift (90 +/- 30 deg) on a blade whose torsional
/// flexibility is in its span, as the seed's "blade torsional stiffness reduced by 50 %" reads:
/// the S-76 with its pitch link 20 times stiffer and its GJ fitted to the seed's 5.70 /rev,
/// then halved (to 4.10 /rev): the optimum 4/rev input moves by 71 deg (the seed's own two
/// optima differ by 72), where the presets' pair, whose blade twists mostly at the pitch link,
/// moves by 59 (docs/validation.md section 10, the targeted run).
#[test]
fn the_torsion_halved_phase_shift_of_a_blade_with_elastic_twist_is_the_seeds() {
    use rotorfault::structure::{ModeKind, ModeOptions, blade_modes};
    let torsion = |s: &CaseSpec| {
        let m = blade_modes(&s.rotor.blades[0], &ModeOptions::at(s.rotor.omega_rad_s)).unwrap();
        (0..m.modes.len())
            .find(|&i| m.modes[i].kind == ModeKind::Torsion)
            .map(|i| m.per_rev(i))
            .unwrap()
    };
    let scaled = |gj: f64| {
        let mut s = seed002("s76-flap");
        for b in &mut s.rotor.blades {
            b.root.pitch_link_stiffness_n_per_m *= 20.0;
            for sec in &mut b.sections {
                sec.gj_n_m2 *= gj;
            }
        }
        s
    };
    // GJ factors by bisection on the frequency (it rises with GJ).
    let fit = |target: f64| {
        let (mut lo, mut hi) = (0.01f64, 20.0f64);
        for _ in 0..40 {
            let mid = (lo * hi).sqrt();
            if torsion(&scaled(mid)) > target {
                hi = mid
            } else {
                lo = mid
            }
        }
        (lo * hi).sqrt()
    };
    let (g, g_soft) = (fit(5.70), fit(4.10));
    // Halving the blade's stiffness is what takes it there (the propeller stiffness does not
    // halve): 0.496 measured.
    assert!((g_soft / g - 0.5).abs() < 0.02, "{g_soft} / {g}");
    let phase = |gj: f64| {
        let o = HhcOptions {
            harmonics: vec![4],
            ..HhcOptions::default()
        };
        let r = control(&scaled(gj), &o).unwrap();
        assert!(r.reduction(2) > 0.95);
        let u = r.steps.last().unwrap().input_deg[0];
        u[1].atan2(u[0]).to_degrees()
    };
    let shift = phase(g) - phase(g_soft);
    assert!((60.0..=120.0).contains(&shift), "phase shift {shift} deg");
}

/// The actuator limit as a constraint of the controller's step, not a scale-back after it: with
/// the three 4/rev shears weighted on a rotor with a 0.5 deg pitch-link error on blade 2, the
/// 3-5/rev inputs the shears want exceed 3 deg, and the step that holds each harmonic to its
/// limit by a multiplier converges (22 trimmed cases) to an input with harmonics at the limit
/// that cuts Fx, Fy and Fz by 71, 75 and 93 % (measured; the scaled-back step stopped at -69,
/// +1 and -13 %): held to 60, 60 and 85 %.
#[test]
fn the_controller_holds_its_actuator_limit_as_a_constraint() {
    let mut s = seed002("s76-flap");
    s.faults = vec![("pitch_link:0.5deg".parse().unwrap(), 2)];
    let o = HhcOptions {
        harmonics: vec![3, 4, 5],
        targets: vec![(0, 1.0), (1, 1.0), (2, 1.0)],
        ..HhcOptions::default()
    };
    let r = control(&s, &o).unwrap();
    assert!(r.converged, "{:?}", r.steps.last());
    for (c, want) in [(0, 0.6), (1, 0.6), (2, 0.85)] {
        assert!(r.reduction(c) > want, "component {c}: {}", r.reduction(c));
    }
    let amps: Vec<f64> = (r.steps.last().unwrap().input_deg.iter())
        .map(|c| c[0].hypot(c[1]))
        .collect();
    assert!(amps.iter().all(|&a| a <= 3.0 + 1e-9), "{amps:?}");
    assert!(
        amps.iter().any(|&a| a > 3.0 - 1e-6),
        "no harmonic at the limit: {amps:?}"
    );
}

/// The spanwise quadrature's convergence at seed 002's condition (the figures README and
/// `span_segments` quote): the 4/rev vertical shear on the default 16 stations against 128,
/// measured 0.25 % (no flap), 0.30 % (flap at rest) and 1.4 % (3/rev input: a residual of
/// 80 % cancellation, so its relative error is the larger); held to 0.5, 0.5 and 2 %.
#[test]
fn sixteen_graded_stations_are_within_a_few_tenths_of_a_percent_of_128() {
    let at = |mut s: CaseSpec, n: usize| {
        s.options.aero_stations = n;
        fz4(&run_case(&s).unwrap())
    };
    for (s, tol) in [
        (seed002("s76"), 0.005),
        (seed002("s76-flap"), 0.005),
        (with_input(seed002("s76-flap"), &["3:0,-1.5"]), 0.02),
    ] {
        let (coarse, fine) = (at(s.clone(), 16), at(s, 128));
        assert!((coarse / fine - 1.0).abs() < tol, "{coarse} vs {fine}");
    }
}
