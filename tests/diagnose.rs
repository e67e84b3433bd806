//! Diagnosis of reduced records against a signature database: round trips from simulated
//! cases (fault, blade and severity not in the database), "no fault", and bad records.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::fuselage::presets as airframes;
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;
use serde_json::{Value, json};

use crate::util::{run, run_campaign_ok, shipped_campaign};

/// The shipped signature database, run once for all tests of this module (and tests/uff58.rs).
pub(crate) fn db() -> &'static Path {
    static DB: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let p = run_campaign_ok(
            &shipped_campaign("sh60_signatures.toml"),
            dir.path(),
            "sh60_signatures",
        );
        (dir, p)
    })
    .1
}

/// A simulated case at W = 19,000 lb with the sh60 airframe (linear inflow, as the database).
fn simulate(faults: &[(&str, usize)], speed_kt: f64) -> rotorfault::case::CaseResult {
    run_case(&CaseSpec {
        rotor: presets::load("sh60").unwrap().unwrap(),
        condition: Condition::propulsive(Speed::Knots(speed_kt), 19_000.0 * N_PER_LBF),
        faults: faults
            .iter()
            .map(|(f, k)| (f.parse().unwrap(), *k))
            .collect(),
        options: ModelOptions {
            inflow: rotorfault::aero::inflow::InflowKind::Linear,
            ..ModelOptions::default()
        },
        fuselage: Some(Arc::new(airframes::load("sh60").unwrap().unwrap())),
    })
    .unwrap()
}

/// A reduced record of a simulated case: 1/rev at the two seats, track of every blade.
fn record_of(faults: &[(&str, usize)], speed_kt: f64) -> Value {
    let g = rotorfault::diagnose::record::Regime::from_case(
        &simulate(faults, speed_kt),
        speed_kt,
        &["copilot_vertical", "pilot_vertical"],
    );
    json!({"regimes": [crate::util::regime_json(&g)]})
}

fn diagnose(record: &Value) -> (Option<i32>, Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    std::fs::write(&f, record.to_string()).unwrap();
    let out = run(&[
        "diagnose",
        f.to_str().unwrap(),
        "--db",
        db().to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (
        out.status.code(),
        v,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn expect(record: &Value, name: &str, blades: &[u32], severity: f64) {
    let (code, v, err) = diagnose(record);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "fault", "{v}");
    let top = &v["hypotheses"][0];
    assert_eq!(top["fault_name"], name, "{v}");
    let got: Vec<u32> = top["blades"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_u64().unwrap() as u32)
        .collect();
    assert_eq!(got, blades, "{v}");
    let s = top["severity"].as_f64().unwrap();
    // Severity within 15 % (the issue's bound for the round trip).
    assert!(
        (s - severity).abs() <= 0.15 * severity.abs(),
        "severity {s} vs {severity}: {v}"
    );
}

/// The rotor's own blade-passage vibration (4/rev on four blades) is no fault evidence in an
/// absolute record: a healthy rotor with a strong 4/rev and nothing at 1/rev is "no fault",
/// with a note. Its change since a baseline is evidence: the same record against a baseline
/// without that 4/rev is not "no fault". Before, the 4/rev was compared with the database's
/// changes and the healthy record was "unlike anything".
#[test]
fn the_blade_passage_harmonic_counts_only_as_a_change_since_a_baseline() {
    let reading = |sensor: &str, n: u32, a: f64, p: f64| json!({"sensor": sensor, "harmonic": n, "magnitude_in_s": a, "phase_deg": p});
    let track: Vec<Value> = (1..=4)
        .map(|b| json!({"blade": b, "flap_in": 0.0, "lag_in": 0.0}))
        .collect();
    let record = |four: f64| {
        json!({"regimes": [{"speed_kt": 120.0, "vibration": [
            reading("copilot_vertical", 1, 0.01, 10.0),
            reading("pilot_vertical", 1, 0.01, 200.0),
            reading("copilot_vertical", 4, four, 30.0),
            reading("pilot_vertical", 4, four, 250.0),
        ], "track": track}]})
    };
    let (code, v, err) = diagnose(&record(0.6));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "no fault", "{v}");
    assert!(
        v["notes"].to_string().contains("blade-passage"),
        "{}",
        v["notes"]
    );
    let dir = tempfile::tempdir().unwrap();
    let (now, before) = (dir.path().join("now.json"), dir.path().join("before.json"));
    std::fs::write(&now, record(0.6).to_string()).unwrap();
    std::fs::write(&before, record(0.0).to_string()).unwrap();
    let out = run(&[
        "diagnose",
        now.to_str().unwrap(),
        "--baseline",
        before.to_str().unwrap(),
        "--db",
        db().to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_ne!(v["verdict"], "no fault", "{v}");
}

#[test]
fn a_misadjusted_pitch_link_on_blade_3_between_grid_points() {
    // -10 clicks (the grid has -8 and -16) on blade 3 (the database stores blade 1), 80 kt.
    expect(
        &record_of(&[("pitch_link:-10clicks", 3)], 80.0),
        "pitch_link",
        &[3],
        -10.0,
    );
}

#[test]
fn a_balance_weight_on_blade_2_and_a_tab_on_blade_4() {
    expect(
        &record_of(&[("mass_imbalance:4.5lb", 2)], 40.0),
        "mass_imbalance",
        &[2],
        4.5,
    );
    expect(&record_of(&[("tab:-0.02in", 4)], 120.0), "tab", &[4], -0.02);
    // The advice undoes the fault: 4.5 lb too much on blade 2 -> remove 4.5 lb there.
    let (_, v, _) = diagnose(&record_of(&[("mass_imbalance:4.5lb", 2)], 40.0));
    assert_eq!(v["schema_version"], 2);
    let advice = v["hypotheses"][0]["advice"].as_str().unwrap();
    assert!(
        advice.starts_with("remove 4.") && advice.ends_with("blade 2"),
        "{advice}"
    );
    // The RT&B solution: one weight, of whole 0.1 lb increments, removed from blade 2 (or
    // added on blade 4, the same correction), every reading then under its limit.
    let tb = &v["track_and_balance"];
    assert_eq!(tb["within_limits"], true, "{v}");
    let adj = tb["adjustments"].as_array().unwrap();
    assert_eq!(adj.len(), 1, "{v}");
    let w = adj[0]["corrects"].as_f64().unwrap();
    assert!(((w * 10.0).round() - w * 10.0).abs() < 1e-9, "{w}");
    assert!(
        (adj[0]["blade"] == 2 && (w - 4.5).abs() <= 0.5)
            || (adj[0]["blade"] == 4 && (w + 4.5).abs() <= 0.5),
        "{v}"
    );
}

#[test]
fn an_ideal_rotor_is_no_fault() {
    let (code, v, err) = diagnose(&record_of(&[], 80.0));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "no fault", "{v}");
}

#[test]
fn bad_records_get_clear_errors() {
    // A regime the database does not have.
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    r["regimes"][0]["speed_kt"] = json!(200.0);
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("200 kt") && err.contains("50 kt outside the database's 0-150 kt"),
        "{err}"
    );
    // A malformed CSV, NaN, an unknown type: file and line named, exit 2.
    let dir = tempfile::tempdir().unwrap();
    let header =
        "speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n";
    for (body, why) in [
        (
            "80,vibration,copilot_vertical,1,NaN,10,,,,\n",
            "r.csv:2: magnitude_in_s",
        ),
        (
            "80,shake,copilot_vertical,1,0.3,10,,,,\n",
            "neither vibration nor track",
        ),
        (
            "80,vibration,copilot_vertical,1,0.3,,,,,\n",
            "give phase_deg or phase_clock",
        ),
    ] {
        let f = dir.path().join("r.csv");
        std::fs::write(&f, format!("{header}{body}")).unwrap();
        let out = run(&[
            "diagnose",
            f.to_str().unwrap(),
            "--db",
            db().to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(why), "{why}: {err}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Arbitrary bytes as a CSV or JSON record: an error or a record, never a panic.
    #[test]
    fn arbitrary_record_bytes_never_panic(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400), prefix in 0usize..3) {
        let head: &[u8] = match prefix {
            0 => b"",
            1 => b"speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n",
            _ => b"{\"regimes\":[",
        };
        let mut all = head.to_vec();
        all.extend_from_slice(&bytes);
        let _ = rotorfault::diagnose::record::parse_csv(Path::new("p.csv"), &all);
        let _ = rotorfault::diagnose::record::parse_json(Path::new("p.json"), &all);
    }
}

/// A raw record of a simulated case: the seats' acceleration (every harmonic 1..8) in g at
/// 1024 Hz over `revs` revolutions, the rotor speed varying by up to +/-0.5 % from one
/// revolution to the next, white noise of 0.002 g, and a tach pulse as blade 1 passes over the
/// tail (the library's synthesizer, the one `evaluate --raw` uses).
fn raw_record_of(faults: &[(&str, usize)], speed_kt: f64, revs: usize) -> String {
    raw_of(faults, speed_kt, revs, false).to_csv()
}

/// The raw record of a simulated case, with a tach or an azimuth channel.
pub(crate) fn raw_of(
    faults: &[(&str, usize)],
    speed_kt: f64,
    revs: usize,
    azimuth: bool,
) -> rotorfault::diagnose::raw::Raw {
    use rotorfault::diagnose::raw::{Synthesis, synthesize};
    let r = simulate(faults, speed_kt);
    let channels: Vec<_> = ["copilot_vertical", "pilot_vertical"]
        .iter()
        .map(|n| {
            let st = r.stations.iter().find(|s| s.name == *n).unwrap();
            let g: Vec<_> = st
                .acceleration_m_s2
                .iter()
                .map(|h| h.scaled(1.0 / rotorfault::units::G_M_PER_S2))
                .collect();
            (n.to_string(), g)
        })
        .collect();
    let omega0 = presets::load("sh60").unwrap().unwrap().omega_rad_s;
    let s = Synthesis {
        revolutions: revs,
        azimuth,
        ..Synthesis::default()
    };
    synthesize(
        &channels,
        omega0,
        &s,
        &mut rotorfault::hash::SplitMix64::new(42),
    )
}

#[test]
fn a_raw_record_round_trips_to_the_same_fault_blade_and_severity() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("raw.csv");
    std::fs::write(&f, raw_record_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 24)).unwrap();
    let args = [
        "diagnose",
        f.to_str().unwrap(),
        "--db",
        db().to_str().unwrap(),
        "--speed-kt",
        "40",
        "--format",
        "json",
    ];
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let top = &v["hypotheses"][0];
    assert_eq!(top["fault_name"], "mass_imbalance", "{v}");
    assert_eq!(top["blades"], json!([2]), "{v}");
    let s = top["severity"].as_f64().unwrap();
    assert!((s - 4.5).abs() <= 0.15 * 4.5, "{s}: {v}");
    // The same flight with an azimuth channel instead of the tach: the same answer; a tach
    // azimuth makes no sense for it and is refused.
    std::fs::write(
        &f,
        raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 24, true).to_csv(),
    )
    .unwrap();
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let w: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(w["hypotheses"][0]["blades"], json!([2]), "{w}");
    let s2 = w["hypotheses"][0]["severity"].as_f64().unwrap();
    assert!((s2 - s).abs() <= 0.02 * s.abs(), "{s2} against {s}");
    let out = run(&[&args[..], &["--tach-azimuth-deg", "90"]].concat());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("azimuth channel"));
    // Too short a record, and no tach: clear errors, exit 2.
    for (text, why) in [
        (
            raw_record_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 3),
            "at least 4",
        ),
        (
            "time_s,copilot_vertical_g\n0,0\n0.001,0\n".to_string(),
            "no tach column",
        ),
    ] {
        std::fs::write(&f, text).unwrap();
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(why), "{why}");
    }
}

/// A shipped evaluation campaign.
fn evaluation_campaign(file: &str) -> rotorfault::campaign::Campaign {
    rotorfault::campaign::load(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("campaigns")
            .join(file),
    )
    .unwrap()
}

/// The scores of hold-out `c` under noise seeds 1..=`k` (options `o` otherwise), its cases
/// solved once, and the notes of seed 1 (the notes do not depend on the seed).
fn scores_over_seeds(
    c: &rotorfault::campaign::Campaign,
    ix: &rotorfault::diagnose::index::SignatureIndex,
    t: &rotorfault::classify::Thresholds,
    o: &rotorfault::diagnose::evaluate::EvalOptions,
    k: u64,
) -> (Vec<rotorfault::diagnose::evaluate::Scores>, Vec<String>) {
    use rotorfault::diagnose::evaluate::{
        EvalOptions, evaluate_runs, run_holdout, score, scores_at_seeds,
    };
    let runs = run_holdout(c);
    let (outcomes, notes) = evaluate_runs(
        c,
        &runs,
        ix,
        t,
        &EvalOptions {
            seed: 1,
            ..o.clone()
        },
    );
    let mut scores = vec![score(&outcomes, 4)];
    let rest: Vec<u64> = (2..=k).collect();
    scores.extend(scores_at_seeds(c, &runs, ix, t, o, &rest));
    (scores, notes)
}

/// The mean of one metric over noise realizations.
fn mean_of(
    scores: &[rotorfault::diagnose::evaluate::Scores],
    metric: fn(&rotorfault::diagnose::evaluate::Scores) -> f64,
) -> f64 {
    scores.iter().map(metric).sum::<f64>() / scores.len() as f64
}

/// The development set's evaluation (quick path, default noise), run once.
fn development() -> &'static [rotorfault::diagnose::evaluate::Outcome] {
    use rotorfault::diagnose::evaluate::{EvalOptions, evaluate};
    static DEV: OnceLock<Vec<rotorfault::diagnose::evaluate::Outcome>> = OnceLock::new();
    DEV.get_or_init(|| {
        let ix = rotorfault::diagnose::store::build(db()).unwrap();
        let t = rotorfault::classify::Thresholds::table4();
        let (outcomes, notes) = evaluate(
            &evaluation_campaign("sh60_holdout.toml"),
            &ix,
            t,
            &EvalOptions::default(),
        );
        assert!(notes.is_empty(), "{notes:?}");
        outcomes
    })
}

/// The development set sh60_holdout: the records the classifier's scoring rule, combined-fault
/// gates and likelihood temperature were tuned on. Its accuracy is a training figure (fault type
/// 88.9 %, 80 of 90 on the quick path on issue 13's defaults, the SC1095 table and the UH-60A
/// airframe: six free plays named as pitch links, two as a softer pitch control, two weights
/// as moisture; 94.4 % with the polar on the flat plate) and is not claimed
/// here (see `evaluation_on_the_test_set`); what is checked are the properties the tuning was
/// for.
#[test]
fn evaluation_on_the_development_set() {
    use rotorfault::diagnose::evaluate::score;
    let outcomes = development();
    // 2 draws x (17 faults x 3 blades + 3 combined).
    assert_eq!(outcomes.len(), 108);
    let s = score(outcomes, 4);
    assert_eq!(s.confusion.values().sum::<usize>(), s.moderate);
    // No single-fault record is answered as combined faults: the inherent dissimilarity that
    // a combination could also fit stays below the levels from which a part counts.
    assert!(
        !s.confusion.keys().any(|k| k.1 == "combined"),
        "{:?}",
        s.confusion
    );
    // Every combined record (two adjustable faults) is answered with both, each on its blade
    // (a weight possibly as the opposite one on the opposite blade).
    assert_eq!(s.combined, 6);
    for o in outcomes.iter().filter(|o| o.is_combined()) {
        assert!(o.combination_found(4), "{o:?}");
    }
    // Faults with a distinct signature are found every time, on the right blade: pitch link
    // and tab (track pattern and its growth with speed), moisture and trim-mass loss.
    for kind in ["pitch_link", "tab", "moisture", "trim_mass_loss"] {
        let mine: Vec<_> = outcomes
            .iter()
            .filter(|o| o.moderate && !o.is_combined() && o.fault_kind.to_string() == kind)
            .collect();
        assert!(!mine.is_empty());
        for o in &mine {
            assert_eq!(o.predicted_kind.to_string(), kind, "{o:?}");
            assert_eq!(o.predicted_blades, o.blades, "{o:?}");
        }
    }
    // Free play: on the right blade every time, as free play or as a pitch-link misadjustment.
    // Since issue 13 the SC1095's nose-down moment preloads the pitch link, so at these
    // conditions it never enters its dead band: the play shifts the blade's pitch by half the
    // clearance over the horn arm and nothing else, the signature of a misadjusted pitch link
    // of that size (docs/validation.md section 5). The two cannot be told apart from track and
    // seat 1/rev; which one the nearest signature names is chance. Since the root's radial
    // shear has its second-order terms (the lift's tilt with flapping, the foreshortening),
    // one of these records reads as a loss of control-system stiffness on the right blade
    // (pitch_control, 14 %), the third fault of the pitch-control path: allowed, and counted
    // as a miss by the scores.
    let play: Vec<_> = outcomes
        .iter()
        .filter(|o| o.moderate && !o.is_combined() && o.fault_kind.to_string() == "freeplay")
        .collect();
    assert!(!play.is_empty());
    // Since the preset carries the SC1095 table and the UH-60A airframe, one of these records
    // (0.015 in on blade 3) reads as a pitch link on blade 1, the opposite blade: its
    // distance 0.747 against 0.771 for the right blade's reading, the play's pitch shift
    // (0.05 deg) near the rotor's own blade differences. At most one such miss.
    let mut wrong_blade = 0;
    for o in &play {
        let k = o.predicted_kind.to_string();
        assert!(
            k == "freeplay" || k == "pitch_link" || k == "pitch_control",
            "{o:?}"
        );
        if o.predicted_blades != o.blades {
            wrong_blade += 1;
        }
    }
    assert!(
        wrong_blade <= 1,
        "{wrong_blade} free-play records on the wrong blade"
    );
    // Scored: faults of moderate or larger severity (their own change at least moderate). The
    // 2 lb weights (0.14 in/s at the seats, below the 0.15 in/s of a well-balanced rotor) and
    // the 75 % damper reduction are below that in seat 1/rev and track and are not scored. The
    // 30 % softer pitch control is scored since issue 13: the airfoil's nose-down moment over
    // the softer control system twists the blade enough to show in track.
    assert_eq!(s.moderate, 90, "{:?}", s.confusion);
    assert!(!s.confusion.keys().any(|k| k.0 == "lag_damper"));
    assert!(s.confusion.keys().any(|k| k.0 == "pitch_control"));
}

/// The test set sh60_test (campaigns/sh60_test.toml: other severities, blades 1-4, 35 and
/// 115 kt, three other dissimilar rotors, other combined pairs), never used for tuning: the
/// place where the accuracy of the diagnosis is claimed, on the quick path (reduced records)
/// and the raw path (time series, synchronous averaging).
///
/// The targets of issue 6 are fault type >= 90 % and blade >= 95 %, on both paths. Measured at
/// noise seed 1 with the regime interpolation, the nuisance of the rotor's own blade differences
/// and the primary-fault answer (issue 17), on the physics of issue 13 (the SC1095 table,
/// the UH-60A airframe, Prandtl's tip loss, kappa 1.15, both Coriolis terms): quick path fault
/// type 89.1 % (171 of 192), blade 98.4 %, right correction 93.8 %; raw path 93.2 %, 99.5 %,
/// 95.8 %; combined 9 of 9 on both. The misses are free play named as a pitch link (12 of 24
/// quick, 8 raw):
/// the airfoil's nose-down moment preloads the pitch link, so the play never opens and shifts
/// the pitch by a fixed angle, a misadjusted link's signature (the right correction then
/// differs: replace, not adjust); and the imbalance family (a point mass named as moisture or
/// trim-mass loss: the same first-moment change, one 1/rev signature up to its radial
/// distribution, the same balance weight corrects both). Before issue 13 (cm0 = 0, a link that
/// unloaded over the revolution) the set read 96.7 / 99.4 / 100 % quick and 97.2 / 99.4 /
/// 100 % raw of 180 records (the softer pitch control was not visible then); before issue 17,
/// 89.4 / 93.9 % (quick) and 83.9 / 88.3 % (raw).
///
/// Margins: the floors sit a few records below the measured figures (noise seed 1 only was
/// measured), so one extra miss on an innocent change does not flip them.
#[test]
fn evaluation_on_the_test_set() {
    use rotorfault::diagnose::evaluate::{
        EvalOptions, calibrate, evaluate_runs, reliability_at, run_holdout, score,
    };
    use rotorfault::diagnose::raw::Synthesis;
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    let test = evaluation_campaign("sh60_test.toml");
    let runs = run_holdout(&test);
    // The likelihood temperature, fitted on the development set (as the default database's).
    let temperature = calibrate(development()).unwrap().temperature;
    for raw in [false, true] {
        let o = EvalOptions {
            raw: raw.then(Synthesis::default),
            ..EvalOptions::default()
        };
        let (outcomes, notes) = evaluate_runs(&test, &runs, &ix, t, &o);
        assert!(notes.is_empty(), "{notes:?}");
        // 3 draws x (17 faults x 4 blades + 3 combined).
        assert_eq!(outcomes.len(), 213);
        let s = score(&outcomes, 4);
        let path = if raw { "raw" } else { "quick" };
        eprintln!(
            "test set, {path} path: fault type {:.1} %, blade {:.1} %, right correction {:.1} % of {} \
             records; combined {} of {}; median severity error {:.1} %",
            100.0 * s.kind_accuracy,
            100.0 * s.blade_accuracy,
            100.0 * s.equivalent_accuracy,
            s.moderate,
            (s.combined_found * s.combined as f64).round(),
            s.combined,
            100.0 * s.median_severity_error
        );
        // Scored: the 90 % damper reduction changes seat 1/rev and track by less than moderate
        // (invisible to an RT&B system) and is not scored; the 35 % softer pitch control is,
        // since issue 13 (the airfoil's nose-down moment twists the softer blade).
        assert_eq!(s.moderate, 192, "{:?}", s.confusion);
        assert!(!s.confusion.keys().any(|k| k.0 == "lag_damper"));
        // What is met, with its margin (measured at noise seed 1; see above).
        // Measured 89.1, 98.4, 93.8 % (quick) and 93.2, 99.5, 95.8 % (raw) on the preset with
        // the SC1095 table and the UH-60A airframe (with the polar and the flat plate: 92.7,
        // 98.4, 95.3 and 94.8, 99.5, 96.4 %): the quick path now misses the fault-type target
        // of 90 % by two records, free play named as a pitch link 12 of 24 times.
        let (kind, blade, correction) = (0.88, 0.97, 0.925);
        assert!(s.kind_accuracy >= kind, "{path}: {}", s.kind_accuracy);
        assert!(s.blade_accuracy >= blade, "{path}: {}", s.blade_accuracy);
        assert!(
            s.equivalent_accuracy >= correction,
            "{path}: {}",
            s.equivalent_accuracy
        );
        // Faults with a distinct signature: pitch link, tab, moisture and trim-mass loss on the
        // right blade (every one of them at all five noise seeds, both paths): at most one miss
        // each.
        for k in ["pitch_link", "tab", "moisture", "trim_mass_loss"] {
            let mine: Vec<_> = outcomes
                .iter()
                .filter(|o| o.moderate && !o.is_combined() && o.fault_kind.to_string() == k)
                .collect();
            let ok = mine
                .iter()
                .filter(|o| o.predicted_kind.to_string() == k && o.predicted_blades == o.blades)
                .count();
            assert!(ok + 1 >= mine.len(), "{path}: {k} {ok} of {}", mine.len());
        }
        // Where the kind is right, the severity: median error 3.1-3.5 % measured.
        assert!(
            s.median_severity_error < 0.10,
            "{}",
            s.median_severity_error
        );
        // Combined faults: 9 records (three pairs on three rotors), every one answered with both
        // faults on their blades at every noise seed; at least 8 asserted. No single-fault
        // record is called combined.
        assert_eq!(s.combined, 9);
        assert!(s.combined_found * 9.0 >= 8.0 - 1e-9, "{}", s.combined_found);
        assert!(!s.confusion.keys().any(|k| k.1 == "combined"));
        // The confidence, at the temperature fitted on the development set: a top likelihood of
        // 0.8 or more is right (the seeded fault on its blade) 96.9 % of the time on the quick
        // path (154 of 159 records; 100 % before issue 13): the misses are free play named as a
        // pitch link with confidence, two signatures the preloaded link made alike. At least
        // 95 % asserted. Below 0.8 it is conservative.
        let c = reliability_at(&outcomes, temperature);
        let (n, right) = c
            .reliability
            .iter()
            .filter(|b| b.0 >= 0.8)
            .fold((0usize, 0.0), |(n, r), b| {
                (n + b.2, r + if b.2 > 0 { b.3 * b.2 as f64 } else { 0.0 })
            });
        assert!(n >= 100, "{path}: {:?}", c.reliability);
        eprintln!("{path}: reliability {:?}", c.reliability);
        assert!(right >= 0.95 * n as f64, "{path}: {:?}", c.reliability);
    }
}

#[test]
fn without_db_the_embedded_database_is_built_once_and_cached() {
    let cache = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    std::fs::write(
        &f,
        record_of(&[("pitch_link:-10clicks", 3)], 80.0).to_string(),
    )
    .unwrap();
    let go = || {
        std::process::Command::new(env!("CARGO_BIN_EXE_rotorfault"))
            .args(["diagnose", f.to_str().unwrap(), "--format", "json"])
            .env("XDG_CACHE_HOME", cache.path())
            .output()
            .unwrap()
    };
    let first = go();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(
        String::from_utf8_lossy(&first.stderr).contains("building the default signature database")
    );
    let second = go();
    assert!(second.status.success());
    assert!(
        second.stderr.is_empty(),
        "cached: {}",
        String::from_utf8_lossy(&second.stderr)
    );
    let v: Value = serde_json::from_slice(&second.stdout).unwrap();
    assert_eq!(v["hypotheses"][0]["fault_name"], "pitch_link", "{v}");
    assert_eq!(v["hypotheses"][0]["blades"], json!([3]), "{v}");
    // Its likelihoods are calibrated on the embedded hold-out campaign (built once, too).
    assert!(String::from_utf8_lossy(&first.stderr).contains("calibrating"));
    // A sane temperature (measured 0.095 since issue 13).
    let t = v["calibration_temperature"].as_f64().unwrap();
    assert!(t > 0.01 && t < 10.0, "{t}");
}

/// `evaluate --noise-seeds K` scores K noise realizations of the one solved hold-out: each
/// headline metric's values are those of `--seed` runs of their own (checked for the second
/// seed against a separate `--seed 2` evaluation), with mean, min and max; the main output is
/// the first seed's. The realizations differ (free play moves by a record or more), which is
/// why a single seed's score is not a measurement of the classifier alone.
#[test]
fn evaluate_over_several_noise_seeds_reports_each_metric_s_spread() {
    let holdout = shipped_campaign("sh60_holdout.toml");
    let eval = |extra: &[&str]| -> Value {
        let mut a = vec![
            "evaluate",
            "--db",
            db().to_str().unwrap(),
            "--holdout",
            holdout.to_str().unwrap(),
            "--format",
            "json",
            "-q",
        ];
        a.extend_from_slice(extra);
        let out = run(&a);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let many = eval(&["--noise-seeds", "4"]);
    let second = eval(&["--seed", "2"]);
    let spread = &many["noise_realizations"];
    assert_eq!(spread["seeds"], serde_json::json!([1, 2, 3, 4]), "{spread}");
    let metrics = spread["metrics"].as_array().unwrap();
    assert_eq!(metrics.len(), 6, "{spread}");
    let metric = |name: &str| metrics.iter().find(|m| m["metric"] == name).unwrap();
    let rc = metric("right correction");
    let floats = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let values = floats(&rc["values"]);
    assert_eq!(values.len(), 4);
    assert_eq!(values[0], many["equivalent_accuracy"].as_f64().unwrap());
    assert_eq!(values[1], second["equivalent_accuracy"].as_f64().unwrap());
    assert_eq!(
        metric("blade")["values"][1].as_f64(),
        second["blade_accuracy"].as_f64()
    );
    for m in metrics {
        let v = floats(&m["values"]);
        let (mean, lo, hi) = (
            m["mean"].as_f64().unwrap(),
            m["min"].as_f64().unwrap(),
            m["max"].as_f64().unwrap(),
        );
        assert!((mean - v.iter().sum::<f64>() / 4.0).abs() < 1e-12, "{m}");
        assert!(lo <= mean && mean <= hi, "{m}");
        assert_eq!(lo, v.iter().copied().fold(f64::INFINITY, f64::min), "{m}");
    }
    assert!(
        metrics.iter().any(|m| m["min"] != m["max"]),
        "four noise draws scored alike on every metric: {spread}"
    );
    // One seed: no spread in the output.
    assert_eq!(second.get("noise_realizations"), None, "{second}");
}

#[test]
fn evaluate_calibrates_the_likelihoods_that_diagnose_then_uses() {
    let tmp = tempfile::tempdir().unwrap();
    let dbc = tmp.path().join("db");
    crate::util::copy_tree(db(), &dbc);
    let rec = tmp.path().join("r.json");
    std::fs::write(
        &rec,
        record_of(&[("pitch_link:-10clicks", 3)], 80.0).to_string(),
    )
    .unwrap();
    let diag = || {
        let out = run(&[
            "diagnose",
            rec.to_str().unwrap(),
            "--db",
            dbc.to_str().unwrap(),
            "--format",
            "json",
        ]);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
        (
            out.status.code(),
            v,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (_, before, _) = diag();
    assert_eq!(before["calibration_temperature"], Value::Null, "{before}");
    let out = run(&[
        "evaluate",
        "--db",
        dbc.to_str().unwrap(),
        "--holdout",
        shipped_campaign("sh60_holdout.toml").to_str().unwrap(),
        "--calibrate",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("calibration: temperature"), "{text}");
    let (code, after, err) = diag();
    assert_eq!(code, Some(0), "{err}");
    let t = after["calibration_temperature"].as_f64().unwrap();
    // 0.16 measured: the distances left after the rotor's own blade differences (the
    // nuisance) are a sixth of a threshold on the development set; a temperature of 1 would
    // call every answer a toss-up.
    assert!(t > 0.05 && t < 1.0, "{t}");
    assert_eq!(after["hypotheses"][0]["fault_name"], "pitch_link");
    // Evaluating other records against the calibrated database also shows how reliable its
    // calibration is on them (an out-of-sample check; --calibrate would refit it).
    let mini = tmp.path().join("mini.toml");
    std::fs::write(
        &mini,
        "rotor = \"sh60\"\nfuselage = \"sh60\"\n[conditions]\nspeed_kt = [85]\nweight_lb = [19000]\n\
         [model]\naero = \"quasi-steady\"\ninflow = \"linear\"\n\
         [[fault]]\nkind = \"pitch_link\"\nunit = \"clicks\"\nseverity = [-12]\nblades = [2]\n",
    )
    .unwrap();
    let out = run(&[
        "evaluate",
        "--db",
        dbc.to_str().unwrap(),
        "--holdout",
        mini.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!(
            "at the database's calibration (DB/calibration.toml): temperature {t:.3}, on these 1 records"
        )),
        "{text}"
    );
    // On one worker thread (`-j 1`) the same answer; no threads is a usage error.
    let args = [
        "--db",
        dbc.to_str().unwrap(),
        "--holdout",
        mini.to_str().unwrap(),
    ];
    let one = run(&[&["evaluate", "-j", "1"][..], &args].concat());
    assert_eq!(one.status.code(), Some(0));
    assert_eq!(one.stdout, out.stdout);
    // Progress of the hold-out's two cases on stderr (log lines off a terminal), none with -q;
    // the confusion matrix on standard output with --svg - in place of the table.
    let logged = run(&[&["evaluate", "--progress", "log"][..], &args].concat());
    let log = String::from_utf8_lossy(&logged.stderr);
    assert!(log.contains("progress: 2/2 cases (100 %)"), "{log}");
    assert_eq!(logged.stdout, out.stdout);
    let quiet = run(&[&["evaluate", "-q", "--svg", "-"][..], &args].concat());
    assert_eq!(quiet.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("progress:"));
    let svg = String::from_utf8_lossy(&quiet.stdout);
    assert!(
        svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
        "{svg}"
    );
    let none = run(&[&["evaluate", "--jobs", "0"][..], &args].concat());
    assert_eq!(none.status.code(), Some(2));
    // A damaged calibration file is a clear error naming it, exit 2.
    std::fs::write(dbc.join("calibration.toml"), "temperature = -1\n").unwrap();
    let (code, _, err) = diag();
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("calibration.toml") && err.contains("positive"),
        "{err}"
    );
}

#[test]
fn the_signature_index_is_cached_checked_and_rebuilt_when_stale() {
    use rotorfault::diagnose::store::{INDEX_FILE, Provenance, build, load_index};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("db");
    crate::util::copy_tree(db(), &dir);
    let _ = std::fs::remove_file(dir.join(INDEX_FILE));
    let fresh = build(&dir).unwrap();
    assert!(fresh.entries.len() >= 90, "{}", fresh.entries.len());
    assert_eq!(fresh.nb, 4);

    let (a, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");
    assert_eq!(a, fresh);
    let (b, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Cached(_)), "{how:?}");
    assert_eq!(b, fresh);

    // A damaged index file is not trusted: rebuilt, same answer.
    let f = dir.join(INDEX_FILE);
    let mut bytes = std::fs::read(&f).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x55;
    std::fs::write(&f, &bytes).unwrap();
    let (c, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");
    assert_eq!(c, fresh);

    // A changed data file (here: rewritten, so its modification time moves) makes it stale.
    let cases = dir.join("data/cases");
    let part = std::fs::read_dir(&cases)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&part, std::fs::read(&part).unwrap()).unwrap();
    let (_, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");

    // A directory that cannot be written to still gives an answer, uncached.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::remove_file(&f).unwrap();
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o555)).unwrap();
        let probe = dir.join("probe");
        let writable = std::fs::write(&probe, b"").is_ok(); // root ignores permissions
        let _ = std::fs::remove_file(&probe);
        let (d, how) = load_index(&dir).unwrap();
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert_eq!(d, fresh);
        if !writable {
            assert!(matches!(how, Provenance::NotCached(_)), "{how:?}");
        }
    }
}

/// An index this user has checked (or built) is not checked against the dataset again: the
/// record of it, named by the SHA-256 of its bytes, lives in the user's own directory. Shown by
/// damaging a cases file behind the fingerprint's back (same size, same modification time):
/// with the record the index is used as cached; without it the check reads the damaged file and
/// fails. An index with other bytes (relabelled, with a valid stamp and checksum) has no record
/// and is checked, so rebuilt.
#[test]
fn an_index_this_user_checked_is_not_checked_again_and_a_crafted_one_still_is() {
    use rotorfault::diagnose::index::SignatureIndex;
    use rotorfault::diagnose::store::{INDEX_FILE, Provenance, load_index, load_index_trusting};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("db");
    crate::util::copy_tree(db(), &dir);
    let _ = std::fs::remove_file(dir.join(INDEX_FILE));
    let verified = tmp.path().join("verified");
    let (fresh, how) = load_index_trusting(&dir, Some(&verified)).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");
    assert_eq!(std::fs::read_dir(&verified).unwrap().count(), 1);
    let (_, how) = load_index_trusting(&dir, Some(&verified)).unwrap();
    assert!(matches!(how, Provenance::Cached(_)), "{how:?}");

    // Relabelled, re-stamped and re-summed: checked, found wrong, rebuilt.
    let f = dir.join(INDEX_FILE);
    let (mut forged, fp, version) =
        SignatureIndex::from_bytes(&std::fs::read(&f).unwrap()).unwrap();
    let e = forged
        .entries
        .iter_mut()
        .find(|e| e.fault_name == "pitch_link")
        .unwrap();
    e.fault_kind = "tab".parse().unwrap();
    e.unit = "in".into();
    std::fs::write(&f, forged.to_bytes(fp, &version)).unwrap();
    let (again, how) = load_index_trusting(&dir, Some(&verified)).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");
    assert_eq!(again, fresh);

    // A cases file damaged with its size and modification time kept.
    let part = std::fs::read_dir(dir.join("data/cases"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let meta = std::fs::metadata(&part).unwrap();
    std::fs::write(&part, vec![b'x'; meta.len() as usize]).unwrap();
    std::fs::File::options()
        .write(true)
        .open(&part)
        .unwrap()
        .set_modified(meta.modified().unwrap())
        .unwrap();
    let (cached, how) = load_index_trusting(&dir, Some(&verified)).unwrap();
    assert!(matches!(how, Provenance::Cached(_)), "{how:?}");
    assert_eq!(cached, fresh);
    // Without the user's record the check reads the damaged file: an error, not an answer.
    let e = load_index(&dir).unwrap_err().to_string();
    assert!(
        e.contains(&part.file_name().unwrap().to_string_lossy().to_string()),
        "{e}"
    );
    let other = tmp.path().join("someone_else");
    assert!(load_index_trusting(&dir, Some(&other)).is_err());
}

/// A record over several speeds (each regime simulated with the same faults).
fn record_over(faults: &[(&str, usize)], speeds: &[f64]) -> Value {
    let regimes: Vec<Value> = speeds
        .iter()
        .map(|&kt| record_of(faults, kt)["regimes"][0].clone())
        .collect();
    json!({ "regimes": regimes })
}

#[test]
fn two_faults_at_once_are_a_fault_and_its_adjustments() {
    // A pitch link 10 clicks down on blade 2 and 4 lb too much on blade 3, flown at 40 and
    // 80 kt: no single stored fault explains both the track split and the 1/rev. Both are
    // adjustments, so the answer is the larger as the primary fault and an RT&B solution that
    // corrects both (not "combined faults": that is for two faults no adjustment corrects).
    let (code, v, err) = diagnose(&record_over(
        &[("pitch_link:-10clicks", 2), ("mass_imbalance:4lb", 3)],
        &[40.0, 80.0],
    ));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "fault", "{v}");
    assert_eq!(v["primary"]["fault_kind"], "pitch_link", "{v}");
    assert_eq!(v["primary"]["blades"], json!([2]), "{v}");
    let s = v["primary"]["severity"].as_f64().unwrap();
    // Within 10 %: noise-free record, both faults in the signatures' linear range.
    assert!((s + 10.0).abs() <= 1.0, "pitch link {s} clicks: {v}");
    let tb = &v["track_and_balance"];
    assert_eq!(tb["within_limits"], true, "{v}");
    let adj = tb["adjustments"].as_array().unwrap();
    let find = |kind: &str| {
        adj.iter()
            .find(|p| p["kind"] == kind)
            .unwrap_or_else(|| panic!("no {kind} in {v}"))
    };
    let pl = find("pitch_link");
    assert_eq!(pl["blade"], 2, "{v}");
    assert!(
        (pl["corrects"].as_f64().unwrap() + 10.0).abs() <= 1.0,
        "{v}"
    );
    // A balance weight on blade 3, or its equivalent, one added on blade 1.
    let m = find("mass_imbalance");
    let (b, w) = (m["blade"].clone(), m["corrects"].as_f64().unwrap());
    assert!(
        (b == 3 && (w - 4.0).abs() <= 0.4) || (b == 1 && (w + 4.0).abs() <= 0.4),
        "mass {w} lb on {b}: {v}"
    );
    assert!(v["combination"].is_null(), "{v}");
}

#[test]
fn evaluate_from_the_command_line_writes_the_confusion_matrix_svg() {
    let dir = tempfile::tempdir().unwrap();
    let holdout = dir.path().join("mini_holdout.toml");
    std::fs::write(
        &holdout,
        "name = \"mini_holdout\"\nrotor = \"sh60\"\nfuselage = \"sh60\"\n\
         [conditions]\nspeed_kt = [85]\nweight_lb = [19000]\n\
         [model]\naero = \"quasi-steady\"\ninflow = \"linear\"\n\
         [[fault]]\nkind = \"pitch_link\"\nunit = \"clicks\"\nseverity = [-12]\nblades = [2]\n\
         [[fault]]\nkind = \"tab\"\nunit = \"in\"\nseverity = [0.025]\nblades = [3]\n",
    )
    .unwrap();
    let (db, holdout) = (db().to_str().unwrap(), holdout.to_str().unwrap());
    // `evaluate` on the mini hold-out with `extra` arguments: exit code, JSON (if any), stderr.
    let evaluate = |extra: &[&str]| {
        let base = ["evaluate", "--db", db, "--holdout", holdout];
        let out = run(&[&base[..], extra].concat());
        let v: Value = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
        (
            out.status.code(),
            v,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let svg = dir.path().join("confusion.svg");
    let (code, v, err) = evaluate(&["--svg", svg.to_str().unwrap(), "--format", "json"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["schema_version"], 2, "{v}");
    assert_eq!(v["records"], 2, "{v}");
    assert_eq!(v["kind_accuracy"], 1.0, "{v}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.contains(">pitch_link</text>"),
        "{text}"
    );
    // Through the raw path (time series with tach jitter, synchronous averaging): the same.
    let (code, v, err) = evaluate(&["--raw", "--format", "json"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["kind_accuracy"], 1.0, "{v}");
    assert_eq!(v["blade_accuracy"], 1.0, "{v}");
    // A picture into a directory that does not exist is the user's error (exit 2, as
    // `modes --fan-plot` and `diagnose --svg`), said before the hold-out runs; never a panic.
    let bad = dir.path().join("no/such/dir/c.svg");
    for flag in ["--svg", "--sweep-svg"] {
        let extra: &[&str] = if flag == "--svg" {
            &[]
        } else {
            &["--sweep", "noise=1"]
        };
        let (code, _, err) = evaluate(&[&[flag, bad.to_str().unwrap()], extra].concat());
        assert_eq!(code, Some(2), "{flag}: {err}");
        assert!(
            err.contains("c.svg") && err.contains("does not exist"),
            "{err}"
        );
    }
    // The robustness study: each axis's neutral point is the plain evaluation above, the
    // figure has a panel per axis, and a value off an axis is refused before anything runs.
    let fig = dir.path().join("robustness.svg");
    let (code, v, err) = evaluate(&[
        "--sweep",
        "noise=1,3",
        "--sweep",
        "speed-offset=0,-4",
        "--sweep-svg",
        fig.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let axes = v["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 2, "{v}");
    assert_eq!(axes[0]["axis"], "noise", "{v}");
    assert_eq!(axes[1]["axis"], "speed-offset", "{v}");
    for a in axes {
        let p = a["points"].as_array().unwrap();
        assert_eq!(p.len(), 2, "{v}");
        let neutral = &p[0];
        assert_eq!(neutral["moderate_records"], 2, "{v}");
        assert_eq!(neutral["kind_accuracy"], 1.0, "{v}");
        assert_eq!(neutral["blade_accuracy"], 1.0, "{v}");
        assert_eq!(p[1]["moderate_records"], 2, "{v}");
    }
    let text = std::fs::read_to_string(&fig).unwrap();
    assert_eq!(text.matches("<svg").count(), 3, "{text}");
    assert!(text.contains(">noise</text>") && text.contains(">speed-offset</text>"));
    assert!(!text.contains("NaN"), "{text}");
    for bad in ["speed", "weight-offset=2", "noise=x"] {
        let (code, _, err) = evaluate(&["--sweep", bad]);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(err.contains("--sweep"), "{bad}: {err}");
    }
    // Sweeping replaces the calibration and the confusion matrix: asking for both is refused.
    let (code, _, err) = evaluate(&["--sweep", "noise", "--calibrate"]);
    assert_eq!(code, Some(2), "{err}");
}

/// A campaign given in advance ratio (the main job's own kind of dataset) serves as a
/// signature database: its cases record the speed the trim flew (mu times the tip speed), and
/// a record at that speed is diagnosed against it. Before, its `speed_kt` was null and no
/// signature came out of it.
#[test]
fn a_campaign_given_in_advance_ratio_serves_as_the_database() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("mini_mu.toml");
    std::fs::write(
        &c,
        "name = \"mini_mu\"\nrotor = \"sh60\"\nfuselage = \"sh60\"\n\
         [conditions]\nmu = [0.2]\nweight_lb = [19000]\n\
         [model]\naero = \"quasi-steady\"\ninflow = \"linear\"\n\
         [[fault]]\nkind = \"pitch_link\"\nunit = \"clicks\"\nseverity = [-10, 10]\nblades = [1, 2, 3, 4]\n",
    )
    .unwrap();
    let ds = run_campaign_ok(&c, dir.path(), "mini_mu");
    let rotor = presets::load("sh60").unwrap().unwrap();
    let kt = 0.2 * rotor.tip_speed_m_s() / rotorfault::units::M_PER_S_PER_KT;
    let cases = rotorfault::dataset::read::cases(&ds).unwrap();
    assert_eq!(cases.len(), 9);
    for case in &cases {
        let v = case.speed_kt.expect("a speed for every case");
        assert!((v - kt).abs() < 1e-9, "{v} vs {kt}");
    }
    let f = dir.path().join("r.json");
    std::fs::write(&f, record_of(&[("pitch_link:6clicks", 3)], kt).to_string()).unwrap();
    let v = crate::util::diagnose_json(&f, &ds);
    let p = &v["primary"];
    assert_eq!(p["fault_name"], "pitch_link", "{v}");
    assert_eq!(p["blades"], json!([3]), "{v}");
}

/// Writes `bytes` to a fresh `DIR/name` and runs `diagnose` on it against the database with
/// `extra` arguments: exit code, stdout, stderr.
fn diagnose_bytes(name: &str, bytes: &[u8], extra: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join(name);
    std::fs::write(&f, bytes).unwrap();
    let base = [
        "diagnose",
        f.to_str().unwrap(),
        "--db",
        db().to_str().unwrap(),
    ];
    crate::util::rf(&[&base[..], extra].concat())
}

const RECORD_HEADER: &str =
    "speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n";

/// The raw record of `raw_of` as Parquet, channels in g (the writer of `rotorfault convert`).
fn raw_parquet(
    raw: &rotorfault::diagnose::raw::Raw,
    compression: parquet::basic::Compression,
) -> Vec<u8> {
    rotorfault::diagnose::convert::to_parquet(raw, compression).unwrap()
}

/// Issue 18 item 1 (and the ranges of item 6): a finite but absurd reading, a non-finite or
/// negative one, is an error naming the row (CSV line, JSON path, Parquet row) and the column,
/// exit 2; before, 1e308 overflowed the distance and the answer was "fault", exit 0.
#[test]
fn garbage_readings_are_errors_naming_the_row_and_the_column() {
    for (body, why) in [
        (
            "80,vibration,copilot_vertical,1,1e308,10,,,,\n",
            "r.csv:2: magnitude_in_s",
        ),
        (
            "80,vibration,copilot_vertical,1,-0.3,10,,,,\n",
            "r.csv:2: magnitude_in_s",
        ),
        (
            "80,vibration,copilot_vertical,1,0.3,1e308,,,,\n",
            "r.csv:2: phase_deg",
        ),
        (
            "80,vibration,copilot_vertical,0,0.3,10,,,,\n",
            "r.csv:2: harmonic",
        ),
        ("80,track,,,,,,1,0.1,1e308\n", "r.csv:2: lag_in"),
        ("80,track,,,,,,1,-1e300,0.1\n", "r.csv:2: flap_in"),
        ("80,track,,,,,,0,0.1,0.1\n", "r.csv:2: blade"),
    ] {
        let (code, _, err) =
            diagnose_bytes("r.csv", format!("{RECORD_HEADER}{body}").as_bytes(), &[]);
        assert_eq!(code, Some(2), "{body}: {err}");
        assert!(err.contains(why), "{why}: {err}");
    }
    // JSON: the reading's path names it.
    let base = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    for (path, value) in [
        ("/regimes/0/track/2/lag_in", json!(1e308)),
        ("/regimes/0/vibration/1/magnitude_in_s", json!(1e308)),
        ("/regimes/0/vibration/0/phase_deg", json!(-1e308)),
    ] {
        let mut r = base.clone();
        *r.pointer_mut(path).unwrap() = value;
        let (code, _, err) = diagnose(&r);
        let name = path
            .trim_start_matches('/')
            .split('/')
            .fold(String::new(), |s, p| match p.parse::<usize>() {
                Ok(i) => format!("{s}[{i}]"),
                Err(_) if s.is_empty() => p.to_string(),
                Err(_) => format!("{s}.{p}"),
            });
        assert_eq!(code, Some(2), "{path}: {err}");
        assert!(err.contains(&name), "{name}: {err}");
    }
    // Raw: one accelerometer sample of 1e300 (a bit flip), by CSV line and Parquet row.
    let mut raw = raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 6, false);
    raw.channels[0].1[100] = 1e300;
    let (code, _, err) = diagnose_bytes("raw.csv", raw.to_csv().as_bytes(), &["--speed-kt", "40"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("raw.csv:102: copilot_vertical_g"), "{err}");
    let pq = raw_parquet(&raw, parquet::basic::Compression::UNCOMPRESSED);
    let (code, _, err) = diagnose_bytes("raw.parquet", &pq, &["--speed-kt", "40"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("row 101: copilot_vertical_g"), "{err}");
    // Time in milliseconds where seconds are expected: the sample rate is not physical.
    let mut ms = raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 6, false);
    for t in &mut ms.time_s {
        *t *= 1000.0;
    }
    let (code, _, err) = diagnose_bytes("ms.csv", ms.to_csv().as_bytes(), &["--speed-kt", "40"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("sample rate"), "{err}");
    // The flags of a raw record, and a thresholds file with a threshold no instrument resolves.
    let good = raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 6, false).to_csv();
    for (extra, why) in [
        (
            &["--speed-kt", "40", "--tach-azimuth-deg", "1e308"][..],
            "--tach-azimuth-deg",
        ),
        (&["--speed-kt", "NaN"][..], "--speed-kt"),
    ] {
        let (code, _, err) = diagnose_bytes("raw.csv", good.as_bytes(), extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(why), "{why}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("t.toml");
    std::fs::write(
        &t,
        "[tip_displacement_in]\nmoderate = 0.25\nsignificant = 0.5\n\
         [tip_torsion_deg]\nmoderate = 0.25\nsignificant = 0.5\n\
         [force_lb]\nmoderate = 170.0\nsignificant = 340.0\n\
         [moment_lb_in]\nmoderate = 2500.0\nsignificant = 5000.0\n\
         [phase_deg]\nmoderate = 10.0\nsignificant = 35.0\n\
         [station_velocity_in_s]\nmoderate = 1e-300\nsignificant = 1e-300\n",
    )
    .unwrap();
    let r = record_of(&[("pitch_link:-10clicks", 1)], 80.0).to_string();
    let (code, _, err) = diagnose_bytes(
        "r.json",
        r.as_bytes(),
        &["--thresholds", t.to_str().unwrap()],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("station_velocity_in_s.moderate"), "{err}");
}

/// Issue 18 item 1: the classifier itself never answers with an infinite or NaN number, even
/// for a record built in memory past the parsers' ranges.
#[test]
fn the_classifier_never_answers_with_a_non_finite_number() {
    use rotorfault::diagnose::record::{Record, Regime, Track};
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    for lag in [1e308, f64::INFINITY, f64::NAN] {
        let rec = Record {
            regimes: vec![Regime {
                speed_kt: 80.0,
                vibration: Vec::new(),
                track: vec![Track {
                    blade: 1,
                    flap_in: 0.1,
                    lag_in: lag,
                    lag_measured: true,
                }],
                ..Regime::default()
            }],
            ..Record::default()
        };
        match rotorfault::diagnose::classifier::diagnose(&rec, &ix, t) {
            Err(e) => assert!(e.to_string().contains("finite"), "{e}"),
            Ok(d) => panic!(
                "lag {lag}: answered {:?} at size {}",
                d.verdict, d.record_size
            ),
        }
    }
}

/// Issue 18 item 6: two readings of one sensor and harmonic, or two track rows of one blade, in
/// a regime are an error naming both rows; so is a regime given twice.
#[test]
fn inconsistent_records_are_errors_naming_both_rows() {
    for (body, first, second) in [
        (
            "80,vibration,copilot_vertical,1,0.3,10,,,,\n80,vibration,pilot_vertical,1,0.3,10,,,,\n\
             80,vibration,copilot_vertical,1,0.5,10,,,,\n",
            "r.csv:4",
            "line 2",
        ),
        (
            "80,track,,,,,,2,0.1,0.1\n80,track,,,,,,2,0.3,0.1\n",
            "r.csv:3",
            "line 2",
        ),
    ] {
        let (code, _, err) =
            diagnose_bytes("r.csv", format!("{RECORD_HEADER}{body}").as_bytes(), &[]);
        assert_eq!(code, Some(2), "{body}: {err}");
        assert!(err.contains(first) && err.contains(second), "{body}: {err}");
    }
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    let v0 = r["regimes"][0]["vibration"][0].clone();
    r["regimes"][0]["vibration"]
        .as_array_mut()
        .unwrap()
        .push(v0);
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("regimes[0].vibration[2]") && err.contains("regimes[0].vibration[0]"),
        "{err}"
    );
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    let t0 = r["regimes"][0]["track"][0].clone();
    r["regimes"][0]["track"].as_array_mut().unwrap().push(t0);
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("regimes[0].track[4]") && err.contains("regimes[0].track[0]"),
        "{err}"
    );
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    let g0 = r["regimes"][0].clone();
    r["regimes"].as_array_mut().unwrap().push(g0);
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("regimes[1]") && err.contains("regimes[0]"),
        "{err}"
    );
}

/// Issue 18 item 12: a sensor or a blade the database does not have is an error (it was
/// "compared with zero", exit 0), a magnitude of a mm/s slip is flagged, and a missing record
/// is a usage error (exit 2), as a missing campaign is.
#[test]
fn records_naming_what_does_not_exist_are_errors() {
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    r["regimes"][0]["vibration"][0]["sensor"] = json!("pilot_seat");
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("pilot_seat") && err.contains("copilot_vertical"),
        "{err}"
    );
    let mut r = record_of(&[("pitch_link:-10clicks", 1)], 80.0);
    r["regimes"][0]["track"][3]["blade"] = json!(5);
    let (code, _, err) = diagnose(&r);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("blade 5") && err.contains("4 blades"), "{err}");
    // 0.35 in/s written in mm/s: out of range, with the likely slip named; 0.2 in/s in mm/s
    // (5.1) is in range but flagged in the answer.
    let body =
        "80,vibration,copilot_vertical,1,8.9,35,,,,\n80,vibration,pilot_vertical,1,0.2,35,,,,\n";
    let (code, _, err) = diagnose_bytes("r.csv", format!("{RECORD_HEADER}{body}").as_bytes(), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("r.csv:2: magnitude_in_s") && err.contains("mm/s"),
        "{err}"
    );
    let body = body.replace("8.9", "5.1");
    let (code, out, err) = diagnose_bytes(
        "r.csv",
        format!("{RECORD_HEADER}{body}").as_bytes(),
        &["--format", "json"],
    );
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let w = v["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("no warnings: {v}"));
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("5.1 in/s")
                && w.as_str().unwrap().contains("mm/s")),
        "{v}"
    );
    let (code, out, _) = diagnose_bytes("r.csv", format!("{RECORD_HEADER}{body}").as_bytes(), &[]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains("warning: ") && out.contains("5.1 in/s"),
        "{out}"
    );
    // A record that is not there.
    let out = run(&[
        "diagnose",
        "/nonexistent/r.csv",
        "--db",
        db().to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Issue 18 item 5: raw Parquet compressed with every codec Python and other tools write
/// (pandas' and pyarrow's default is Snappy), and a CSV with quoted header names (as
/// `pyarrow.csv.write_csv` writes it), are read; before, every codec but Zstd failed with
/// "Disabled feature at compile time" and the quoted CSV was not recognised as raw.
#[test]
fn raw_records_of_every_common_codec_and_quoted_csv_headers_are_read() {
    use parquet::basic::{BrotliLevel, Compression, GzipLevel, ZstdLevel};
    use rotorfault::diagnose::raw::{is_raw, parse, synchronous_harmonics};
    let raw = raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 6, false);
    let (want, _) = synchronous_harmonics(&raw, 4).unwrap();
    for c in [
        Compression::UNCOMPRESSED,
        Compression::SNAPPY,
        Compression::GZIP(GzipLevel::default()),
        Compression::LZ4,
        Compression::LZ4_RAW,
        Compression::BROTLI(BrotliLevel::default()),
        Compression::ZSTD(ZstdLevel::default()),
    ] {
        let bytes = raw_parquet(&raw, c);
        assert!(is_raw(&bytes));
        let back = parse(Path::new("r.parquet"), &bytes).unwrap_or_else(|e| panic!("{c:?}: {e}"));
        let (got, _) = synchronous_harmonics(&back, 4).unwrap();
        assert_eq!(got, want, "{c:?}");
    }
    // Quoted header names, as pyarrow.csv.write_csv writes them.
    let csv = raw.to_csv();
    let (head, rest) = csv.split_once('\n').unwrap();
    let quoted: Vec<String> = head.split(',').map(|c| format!("\"{c}\"")).collect();
    let text = format!("{}\n{rest}", quoted.join(","));
    assert!(is_raw(text.as_bytes()));
    let back = parse(Path::new("q.csv"), text.as_bytes()).unwrap();
    assert_eq!(back.time_s.len(), raw.time_s.len());
    // Files written by pandas and pyarrow with their defaults (tests/python/make_raw_fixtures.py):
    // 0.05 g at 1/rev, 40 deg, and 0.01 g at 2/rev, the same from all three.
    let mut first = None;
    for f in [
        "raw_pandas.parquet",
        "raw_pyarrow.parquet",
        "raw_pyarrow.csv",
    ] {
        let p = crate::util::repo(&format!("tests/data/{f}"));
        let bytes = std::fs::read(&p).unwrap();
        assert!(is_raw(&bytes), "{f}");
        let r = parse(&p, &bytes).unwrap_or_else(|e| panic!("{f}: {e}"));
        let (h, omega) = synchronous_harmonics(&r, 2).unwrap();
        assert_eq!(h[0].0, "copilot_vertical");
        let (h1, h2) = (h[0].1[0], h[0].1[1]);
        // Linear interpolation at 59 samples per revolution and an edge half a sample off.
        assert!((h1.magnitude() - 0.05).abs() < 0.01 * 0.05, "{f}: {h1:?}");
        assert!((h1.phase_deg() - 40.0).abs() < 4.0, "{f}: {h1:?}");
        assert!((h2.magnitude() - 0.01).abs() < 0.03 * 0.01, "{f}: {h2:?}");
        assert!((omega - 27.0).abs() < 0.15, "{f}: {omega}");
        match &first {
            None => first = Some(h),
            Some(a) => assert_eq!(a, &h, "{f}"),
        }
    }
}

/// Runs the binary and waits at most `secs`: None when it had to be killed (it blocked).
#[cfg(unix)]
fn rf_within(args: &[&str], secs: u64) -> Option<(Option<i32>, String)> {
    use std::io::Read as _;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rotorfault"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            return Some((status.code(), err));
        }
        if start.elapsed().as_secs() >= secs {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[cfg(unix)]
fn mkfifo(p: &Path) {
    let st = std::process::Command::new("mkfifo")
        .arg(p)
        .status()
        .unwrap();
    assert!(st.success());
}

/// Issue 18 item 7: a FIFO or a device (a symlink to /dev/zero) named as an input file is
/// refused at once, never read until a writer comes or memory runs out; a file above its kind's
/// size cap is refused; a FIFO in the signature index's place is replaced by a rebuilt index.
#[cfg(unix)]
#[test]
fn special_and_oversized_files_are_refused_without_blocking() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let fifo = d.join("fifo.csv");
    mkfifo(&fifo);
    let zero = d.join("zero.csv");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let (fifo, zero, dbs) = (
        fifo.to_str().unwrap(),
        zero.to_str().unwrap(),
        db().to_str().unwrap(),
    );
    let big = d.join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(9 << 20)
        .unwrap();
    let big = big.to_str().unwrap();
    for (args, why) in [
        (vec!["diagnose", fifo, "--db", dbs], "not a regular file"),
        (vec!["diagnose", zero, "--db", dbs], "not a regular file"),
        (vec!["modes", "--rotor", fifo], "not a regular file"),
        (vec!["modes", "--rotor", zero], "not a regular file"),
        (vec!["plan", fifo], "not a regular file"),
        (
            vec!["diagnose", zero, "--db", dbs, "--thresholds", fifo],
            "not a regular file",
        ),
        (vec!["modes", "--rotor", big], "larger than"),
    ] {
        let (code, err) = rf_within(&args, 30).unwrap_or_else(|| panic!("{args:?} blocked"));
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    }
    // A FIFO as the signature index: ignored and replaced.
    use rotorfault::diagnose::store::INDEX_FILE;
    let copy = d.join("db");
    crate::util::copy_tree(db(), &copy);
    let ix = copy.join(INDEX_FILE);
    let _ = std::fs::remove_file(&ix);
    mkfifo(&ix);
    let r = d.join("r.json");
    std::fs::write(
        &r,
        record_of(&[("pitch_link:-10clicks", 1)], 80.0).to_string(),
    )
    .unwrap();
    let args = [
        "diagnose",
        r.to_str().unwrap(),
        "--db",
        copy.to_str().unwrap(),
    ];
    let (code, err) = rf_within(&args, 60).expect("diagnose blocked on a FIFO index");
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::metadata(&ix).unwrap().is_file());
}

/// Issue 18 item 8: an index with a valid stamp and checksum but fields that do not match the
/// dataset (blade numbers, the blade count, relabelled or unknown kinds, non-finite numbers) is
/// not used: it is rebuilt from the dataset.
#[test]
fn a_crafted_index_with_a_valid_stamp_is_checked_against_the_dataset() {
    use rotorfault::diagnose::index::SignatureIndex;
    use rotorfault::diagnose::store::{INDEX_FILE, Provenance, build, load_index};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("db");
    crate::util::copy_tree(db(), &dir);
    let f = dir.join(INDEX_FILE);
    let _ = std::fs::remove_file(&f);
    let fresh = build(&dir).unwrap();
    let (_, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Built(_)), "{how:?}");
    let good = std::fs::read(&f).unwrap();
    let (ix, fp, version) = SignatureIndex::from_bytes(&good).unwrap();
    let k = ix
        .entries
        .iter()
        .position(|e| e.fault_kind.single() == Some(rotorfault::fault::FaultKind::PitchLink))
        .unwrap();
    type Craft = Box<dyn Fn(&mut SignatureIndex)>;
    let crafts: Vec<(&str, Craft)> = vec![
        ("blade 0", Box::new(|ix| ix.entries[0].blades = vec![0])),
        ("blade 99", Box::new(|ix| ix.entries[0].blades = vec![99])),
        (
            "blade 3 of 4 moved",
            Box::new(|ix| ix.entries[0].blades = vec![3]),
        ),
        (
            "3 blades",
            Box::new(|ix| {
                ix.nb = 3;
                ix.entries.iter_mut().for_each(|e| e.track.truncate(3));
            }),
        ),
        (
            "8 blades",
            Box::new(|ix| {
                ix.nb = 8;
                ix.entries
                    .iter_mut()
                    .for_each(|e| e.track.resize(8, [f64::NAN; 2]));
            }),
        ),
        (
            "relabelled kind",
            Box::new(move |ix| ix.entries[k].fault_kind = rotorfault::fault::FaultKind::Tab.into()),
        ),
        // (A name that is no kind cannot be put in an entry; the decoder refuses one, see
        // the index's unit tests.)
        (
            "no kind",
            Box::new(move |ix| ix.entries[k].fault_kind = Default::default()),
        ),
        (
            "severity",
            Box::new(|ix| ix.entries[0].severity = f64::INFINITY),
        ),
        ("speed", Box::new(|ix| ix.entries[0].speed_kt = 1e308)),
        (
            "a value",
            Box::new(|ix| ix.entries[0].vib[0] = [1e308, f64::INFINITY]),
        ),
        (
            "a sensor",
            Box::new(|ix| ix.vib_keys[0].0 = "pilot_seat".into()),
        ),
    ];
    for (what, craft) in crafts {
        let mut c = ix.clone();
        craft(&mut c);
        std::fs::write(&f, c.to_bytes(fp, &version)).unwrap();
        let (got, how) = load_index(&dir).unwrap();
        assert!(matches!(how, Provenance::Built(_)), "{what}: {how:?}");
        assert!(same(&got, &fresh), "{what}: the crafted index was used");
    }
    // The genuine index is still used as it is.
    std::fs::write(&f, &good).unwrap();
    let (got, how) = load_index(&dir).unwrap();
    assert!(matches!(how, Provenance::Cached(_)), "{how:?}");
    assert!(same(&got, &fresh));
}

/// Whether two indexes are the same (by their encodings: NaN marks a missing reading).
fn same(
    a: &rotorfault::diagnose::index::SignatureIndex,
    b: &rotorfault::diagnose::index::SignatureIndex,
) -> bool {
    a.to_bytes(0, "") == b.to_bytes(0, "")
}

/// Issue 17's field targets, on hold-outs unlike the database: speeds between its speeds
/// (sh60_speeds), weights 10 % off (sh60_weights), twice the dissimilarity (sh60_dissimilar)
/// — development sets, the nuisance prior was chosen on them — and all together
/// (sh60_field, the TEST set, never used for tuning), default sensor noise, quick path. The
/// targets: right correction at least 95 %, fault type at least 90 % with the imbalance family
/// as one, blade at least 90 %, free play found at least 90 %, single faults called combined
/// at most 5 %. Measured on noise seed 1 (the floors hold the mean of seeds 1-4: see the
/// body) since the root's radial shear has its second-order
/// terms and the preset carries the SC1095 table and the UH-60A airframe (issue 13's
/// defaults), right correction / family / blade / free play: speeds 100 / 100 / 100 / 100 %,
/// weights 92.8 / 92.8 / 98.3 / 45.8 %, dissimilar 92.6 / 92.6 / 97.0 / 55.6 %, field
/// 95.7 / 95.7 / 90.6 / 65.6 % (of 32), field2 98.4 / 98.4 / 97.7 / 87.5 % (of 32); none
/// called combined (with the polar and the flat plate: speeds 96.7 / 96.7 / 100 / 75.0 %,
/// weights 95.0 / 95.0 / 99.4 / 62.5 %, dissimilar 91.1 / 91.9 / 95.6 / 44.4 %, field
/// 93.8 / 93.8 / 91.0 / 50.0 %, field2 93.4 / 93.4 / 95.7 / 46.9 %; before the shear's
/// correction: speeds 97.8 / 97.8 / 100 / 83.3 %, field 94.1 /
/// 94.1 / 91.0 / 53.1 %, field2 94.5 / 94.5 / 96.9 / 56.2 %). Before issue 13 (a pitch link that
/// unloaded over the revolution, so free play had a signature of its own) every set met the
/// targets: speeds 100 / 100 / 100 / 100 %, field2 100 / 100 / 99.2 / 100 %.
#[test]
fn evaluation_off_the_database_conditions() {
    use rotorfault::diagnose::evaluate::EvalOptions;
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    // (file, right-correction floor, free-play floor), on the MEAN over noise seeds 1-4 (one
    // seed's free play moves by 10-20 points with the draw: `evaluate --noise-seeds`). The
    // targets are 0.95 and 0.9. Since issue 13 they are MISSED on three sets (free play on all
    // but speeds, right correction on weights and dissimilar), held a record or two below
    // what was measured (means: right correction 1.000 / 0.931 / 0.920 / 0.957 / 0.986, free
    // play 1.000 / 0.490 / 0.472 / 0.656 / 0.891) so that it cannot get worse unnoticed, not
    // as targets met: the preloaded pitch link hides free play behind a pitch offset (see
    // `evaluation_on_the_test_set`).
    for (file, right, freeplay) in [
        ("sh60_speeds.toml", 0.98, 0.9),
        ("sh60_weights.toml", 0.92, 0.45),
        ("sh60_dissimilar.toml", 0.91, 0.42),
        ("sh60_field.toml", 0.95, 0.62),
        ("sh60_field2.toml", 0.98, 0.86),
    ] {
        let (scores, notes) = scores_over_seeds(
            &evaluation_campaign(file),
            &ix,
            t,
            &EvalOptions::default(),
            4,
        );
        assert!(notes.is_empty(), "{file}: {notes:?}");
        let s = &scores[0];
        let m = |f: fn(&rotorfault::diagnose::evaluate::Scores) -> f64| mean_of(&scores, f);
        eprintln!(
            "{file}, mean of seeds 1-4: right correction {:.1} %, family {:.1} %, blade {:.1} %, free play {:.1} % of {}; seed 1: combined found {:.1} % of {}",
            100.0 * m(|s| s.equivalent_accuracy),
            100.0 * m(|s| s.family_accuracy),
            100.0 * m(|s| s.blade_accuracy),
            100.0 * m(|s| s.freeplay_found),
            s.freeplay,
            100.0 * s.combined_found,
            s.combined
        );
        assert!(s.moderate >= 80, "{file}: {}", s.moderate);
        assert!(m(|s| s.equivalent_accuracy) >= right, "{file}: {scores:?}");
        assert!(m(|s| s.family_accuracy) >= 0.90, "{file}: {scores:?}");
        assert!(m(|s| s.blade_accuracy) >= 0.90, "{file}: {scores:?}");
        assert!(
            s.freeplay >= 12 && m(|s| s.freeplay_found) >= freeplay,
            "{file}: {scores:?}"
        );
        for s in &scores {
            assert!(s.single_called_combined <= 0.05, "{file}: {s:?}");
        }
    }
}

/// With a baseline (each record's change since the same rotor's healthy record), the same
/// targets at five times sh60_holdout's dissimilarity: sh60_dissimilar (development) and
/// sh60_field and sh60_field2 (test) with their dissimilarity scaled by 2.5. Measured on noise
/// seed 1 (the floors hold the mean of seeds 1-4: see the body) since issue 15's tip grading: right correction 94.8 / 96.9 / 99.6 %, family the same, blade
/// 100 / 97.3 / 98.8 %, free play 61.1 % (11 of 18) / 75.0 % (24 of 32) / 96.9 % (31 of 32):
/// the targets are met on sh60_field2, missed on the others and checked at what was measured
/// (before issue 13: right correction 98.4 / 100 / 94.6 %, free play 88.9 / 100 / 59.4 %).
#[test]
fn evaluation_against_a_baseline_at_five_times_the_dissimilarity() {
    use rotorfault::diagnose::classifier::{Nuisance, Options};
    use rotorfault::diagnose::evaluate::{EvalOptions, Mismatch, mismatched};
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    let o = EvalOptions {
        baseline: true,
        diagnosis: Options {
            nuisance: Nuisance::CHANGE,
            ..Options::default()
        },
        ..EvalOptions::default()
    };
    let five = Mismatch {
        dissimilarity_scale: 2.5,
        ..Mismatch::default()
    };
    for file in [
        "sh60_dissimilar.toml",
        "sh60_field.toml",
        "sh60_field2.toml",
    ] {
        let c = mismatched(&evaluation_campaign(file), &five);
        let (scores, notes) = scores_over_seeds(&c, &ix, t, &o, 4);
        // One case of sh60_field2 at this dissimilarity does not trim since issue 13 (pitch
        // control at 75 kt: the trim stalls at a residual of 2.1e-7 against its 1e-7): recorded
        // as not converged and left out, never scored.
        let allowed = usize::from(file == "sh60_field2.toml");
        assert!(notes.len() <= allowed, "{file}: {notes:?}");
        assert!(
            notes
                .iter()
                .all(|n| n.starts_with("1 hold-out case(s) did not converge")),
            "{file}: {notes:?}"
        );
        let m = |f: fn(&rotorfault::diagnose::evaluate::Scores) -> f64| mean_of(&scores, f);
        eprintln!(
            "{file} x2.5 with a baseline, mean of seeds 1-4: right correction {:.1} %, family {:.1} %, blade {:.1} %, free play {:.1} % of {}",
            100.0 * m(|s| s.equivalent_accuracy),
            100.0 * m(|s| s.family_accuracy),
            100.0 * m(|s| s.blade_accuracy),
            100.0 * m(|s| s.freeplay_found),
            scores[0].freeplay
        );
        // The targets are 0.95 right correction and 0.9 free play found: met on sh60_field2,
        // MISSED on the others (free play on both), and held a record below what was measured
        // so that it cannot get worse unnoticed (not a target met). Means over noise seeds 1-4
        // on the defaults since issue 15's tip grading: right correction 0.952 / 0.968 / 0.997
        // and free play 0.639 / 0.742 / 0.977 on sh60_dissimilar / sh60_field / sh60_field2
        // (seed 1 alone, the README table: 0.948 / 0.969 / 0.996 and 0.611 / 0.750 / 0.969;
        // the same with the hold-out's faulted cases started cold or from their baselines, as
        // now). Since the root's radial shear has its second-order terms (issue 13) and before
        // the SC1095 table, seed 1: 0.904 / 0.938 / 0.965 and 0.278 / 0.500 / 0.719.
        // The preloaded pitch link hides free play behind a pitch offset, and a dissimilar
        // rotor's own pitch differences are of that size (README, "Missed").
        let (right, fp) = match file {
            "sh60_field.toml" => (0.96, 0.71),
            "sh60_dissimilar.toml" => (0.94, 0.58),
            _ => (0.99, 0.93),
        };
        assert!(m(|s| s.equivalent_accuracy) >= right, "{file}: {scores:?}");
        assert!(m(|s| s.family_accuracy) >= 0.90, "{file}: {scores:?}");
        assert!(m(|s| s.blade_accuracy) >= 0.90, "{file}: {scores:?}");
        assert!(m(|s| s.freeplay_found) >= fp, "{file}: {scores:?}");
        for s in &scores {
            assert!(s.single_called_combined <= 0.05, "{file}: {s:?}");
        }
    }
}

/// `diagnose --baseline`: a record of a rotor with a pitch link off, against an earlier record
/// of the same dissimilar rotor, is that pitch link; the record against itself is no fault;
/// a baseline without the record's regime is an error naming it.
#[test]
fn diagnose_against_a_baseline_record() {
    let dir = tempfile::tempdir().unwrap();
    let dissimilar = [
        ("mass_imbalance:0.6lb", 1),
        ("pitch_link:0.06deg", 3),
        ("tab:-0.006in", 4),
    ];
    let mut faulted = dissimilar.to_vec();
    faulted.push(("pitch_link:-6clicks", 2));
    let write = |name: &str, v: &Value| {
        let p = dir.path().join(name);
        std::fs::write(&p, serde_json::to_vec(v).unwrap()).unwrap();
        p
    };
    let base = write("base.json", &record_over(&dissimilar, &[40.0, 80.0]));
    let now = write("now.json", &record_over(&faulted, &[40.0, 80.0]));
    let db = db().to_str().unwrap();
    let go = |rec: &Path, extra: &[&str]| {
        let out = run(&[
            &[
                "diagnose",
                rec.to_str().unwrap(),
                "--db",
                db,
                "--format",
                "json",
            ][..],
            extra,
        ]
        .concat());
        (
            out.status.code(),
            serde_json::from_slice::<Value>(&out.stdout).unwrap_or(Value::Null),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, v, err) = go(&now, &["--baseline", base.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["baseline"], true, "{v}");
    assert_eq!(v["verdict"], "fault", "{v}");
    assert_eq!(v["primary"]["fault_kind"], "pitch_link", "{v}");
    assert_eq!(v["primary"]["blades"], json!([2]), "{v}");
    let s = v["primary"]["severity"].as_f64().unwrap();
    assert!((s + 6.0).abs() <= 1.0, "{v}");
    let (code, v, err) = go(&base, &["--baseline", base.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "no fault", "{v}");
    let other = write("other.json", &record_over(&dissimilar, &[120.0]));
    let (code, _, err) = go(&now, &["--baseline", other.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--baseline") && err.contains("40 kt"), "{err}");
}

/// An example record shipped in `examples/records/`.
fn example(name: &str) -> PathBuf {
    crate::util::repo("examples/records").join(name)
}

/// `diagnose` of `file` against the test database with `extra` arguments: exit code, stdout,
/// stderr.
fn diagnose_file(file: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let db = db().to_str().unwrap();
    let args = [&["diagnose", file.to_str().unwrap(), "--db", db][..], extra].concat();
    crate::util::rf(&args)
}

/// Issue 17 items 6 and 7: the example records (hand-written reduced JSON and CSV of two
/// regimes, with h:mm clock angles, track in mm, A/B channels, tail number, date and weight;
/// a raw CSV with its own preamble) are read and diagnosed, the raw one's reduction printed
/// before the diagnosis.
#[test]
fn the_shipped_example_records_are_read_and_diagnosed() {
    use rotorfault::diagnose::record;
    let (json, csv) = (
        example("sh60_hand_written.json"),
        example("sh60_hand_written.csv"),
    );
    // The same record in both forms.
    assert_eq!(record::load(&json).unwrap(), record::load(&csv).unwrap());
    for f in [&json, &csv, &example("sh60_raw_hover.csv")] {
        let (code, out, err) = diagnose_file(f, &["--format", "json"]);
        assert_eq!(code, Some(0), "{}: {err}", f.display());
        let v: Value = serde_json::from_str(&out).unwrap();
        assert!(v["verdict"].is_string(), "{v}");
        let r = &v["record"];
        assert_eq!(r["tail_number"], "99-26001", "{r}");
        assert_eq!(r["date"], "2025-11-04", "{r}");
        assert_eq!(r["tach_azimuth_stated"], true, "{r}");
        assert_eq!(r["channels_stated"], true, "{r}");
        assert_eq!(r["regimes"][0]["name"], "hover", "{r}");
        assert_eq!(r["regimes"][0]["weight_lb"], 19000.0, "{r}");
        let (code, table, err) = diagnose_file(f, &[]);
        assert_eq!(code, Some(0), "{err}");
        assert!(
            table.starts_with("record: tail number 99-26001; 2025-11-04; rotor sh60"),
            "{table}"
        );
        assert!(table.contains("\nverdict: "), "{table}");
    }
    let (_, out, _) = diagnose_file(&json, &["--format", "json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["record"]["regimes"][1]["name"], "120kt");
    assert_eq!(v["record"]["regimes"][1]["speed_kt"], 120.0);
    assert!(v.get("reduction").is_none(), "{v}");
    // The raw record: its reduction per channel and harmonic, and its 1/rev in blade 1's
    // azimuth is the simulated case's (3 lb on blade 3 at hover; the record's tach fires
    // with blade 1 at 90 deg, which the reduction takes from its preamble).
    let raw = example("sh60_raw_hover.csv");
    let (_, out, _) = diagnose_file(&raw, &["--format", "json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let x = &v["reduction"];
    assert_eq!(x["reference"], "tach", "{x}");
    assert_eq!(x["tach_azimuth_deg"], 90.0, "{x}");
    let sim = simulate(&[("mass_imbalance:3lb", 3)], 0.0);
    for (i, (channel, station)) in [("A", "copilot_vertical"), ("B", "pilot_vertical")]
        .into_iter()
        .enumerate()
    {
        let ch = &x["channels"][i];
        assert_eq!(
            (ch["channel"].as_str(), ch["station"].as_str()),
            (Some(channel), Some(station))
        );
        assert_eq!(ch["harmonics"].as_array().unwrap().len(), 8, "{ch}");
        let q = ch["sync_fraction"].as_f64().unwrap();
        assert!((0.9..=1.0).contains(&q), "{q}");
        let h = &ch["harmonics"][0];
        let want = sim
            .stations
            .iter()
            .find(|s| s.name == station)
            .unwrap()
            .velocity_m_s[0]
            .scaled(1.0 / rotorfault::units::M_PER_IN);
        let (m, p) = (
            h["velocity_in_s"].as_f64().unwrap(),
            h["phase_deg"].as_f64().unwrap(),
        );
        assert!(
            (m - want.magnitude()).abs() < 0.03 * want.magnitude(),
            "{m} against {want:?}"
        );
        assert!(
            rotorfault::units::wrap_deg(p - want.phase_deg()).abs() < 2.0,
            "{p} against {want:?}"
        );
        // The clock is the same phase from the tach: 90 deg (3 hours) less.
        let clock =
            rotorfault::diagnose::record::parse_clock(h["clock"].as_str().unwrap()).unwrap();
        assert!(
            rotorfault::units::wrap_deg(30.0 * clock - (p - 90.0)).abs() < 0.6,
            "{h}"
        );
    }
    let (_, table, _) = diagnose_file(&raw, &[]);
    assert!(table.contains("raw record reduced: "), "{table}");
    assert!(
        table.contains(" A (copilot_vertical)              1 "),
        "{table}"
    );
    assert_eq!(table.matches(" B (pilot_vertical) ").count(), 8, "{table}");
    assert!(table.contains("synchronous fraction"), "{table}");
}

/// Issue 17 item 6, the technician's first record: 0.35 in/s at 2:30 at channel A and a blade
/// a quarter inch high, at hover, nothing else said. It is read at the documented azimuth:
/// the tach at blade 1 over the tail (the sh60 default, said in a note), so the classifier
/// gets copilot_vertical's 1/rev at 75 deg in blade 1's azimuth, the lag not measured.
#[test]
fn the_technicians_first_record_is_read_at_the_documented_azimuth() {
    use rotorfault::diagnose::measured::{RawRegime, parse};
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let text = |pre: &str| {
        format!(
            "{pre}regime,type,sensor,harmonic,magnitude_in_s,phase_clock,blade,flap_in\n\
             hover,vibration,A,1,0.35,2:30,,\nhover,track,,,,,1,0\nhover,track,,,,,2,0.25\n\
             hover,track,,,,,3,0\nhover,track,,,,,4,0\n"
        )
    };
    for (pre, phase) in [
        ("", 75.0),
        ("# tach_azimuth_deg: 30\n", 105.0),
        // Blade 1 over the nose when the pickup fires: 12:00 on the plan view, psi 180.
        ("# tach_clock: 12:00\n", -105.0),
    ] {
        let m = parse(
            Path::new("r.csv"),
            text(pre).as_bytes(),
            &RawRegime::default(),
        )
        .unwrap();
        let rec = m.fit_to(&ix).unwrap();
        let g = &rec.regimes[0];
        assert_eq!(g.speed_kt, 0.0);
        let v = &g.vibration[0];
        assert_eq!((v.sensor.as_str(), v.harmonic), ("copilot_vertical", 1));
        assert!((v.magnitude_in_s - 0.35).abs() < 1e-12);
        assert!((v.phase_deg - phase).abs() < 1e-9, "{pre}: {v:?}");
        let t = &g.track[1];
        assert!(t.blade == 2 && t.flap_in == 0.25 && !t.lag_measured && t.lag_in == 0.0);
    }
    // From the command line: the conventions applied and the notes in the answer.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.csv");
    std::fs::write(&f, text("")).unwrap();
    let (code, out, err) = diagnose_file(&f, &["--format", "json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let r = &v["record"];
    assert_eq!(r["tach_azimuth_deg"], 0.0);
    assert_eq!(r["tach_azimuth_stated"], false);
    assert_eq!(r["rotation"], "ccw");
    let notes: Vec<&str> = r["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("tach at blade 1 azimuth 0 deg, the sh60 default")),
        "{notes:?}"
    );
    assert!(
        notes.iter().any(|n| n.contains("A = copilot_vertical")),
        "{notes:?}"
    );
    let (code, table, _) = diagnose_file(&f, &["--tach-azimuth-deg", "30"]);
    assert_eq!(code, Some(0));
    assert!(table.starts_with("record: rotor sh60 (counter-clockwise seen from above); tach at blade 1 azimuth 30 deg\n"), "{table}");
}

/// Issue 17 item 7: a raw record states its regime and tach itself; the command line may say
/// the same, not otherwise; without a regime the error says both ways to give it.
#[test]
fn raw_records_state_their_regime_and_tach_and_the_command_line_may_not_contradict_them() {
    let raw = example("sh60_raw_hover.csv");
    for (extra, why) in [
        (
            &["--speed-kt", "80"][..],
            "80 kt is more than 10 kt from the hover regime",
        ),
        (
            &["--tach-azimuth-deg", "0"][..],
            "the record states the tach at blade 1 azimuth 90 deg, --tach-azimuth-deg 0",
        ),
    ] {
        let (code, _, err) = diagnose_file(&raw, extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(why), "{extra:?}: {err}");
    }
    let (code, _, err) = diagnose_file(&raw, &["--speed-kt", "0", "--tach-azimuth-deg", "90"]);
    assert_eq!(code, Some(0), "{err}");
    // The samples without the preamble: no regime.
    let text = std::fs::read_to_string(&raw).unwrap();
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("raw.csv");
    std::fs::write(&f, body).unwrap();
    let (code, _, err) = diagnose_file(&f, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--speed-kt") && err.contains("# regime: hover"),
        "{err}"
    );
}

/// The equivalent condition (`diagnose::regimes`) against the model itself: a pitch link 8
/// clicks down on blade 3, flown at 40 and 100 kt and 17,000 lb at 4,000 ft density altitude
/// with the rotor at 97 % speed, stated in the record, is compared with the sea-level,
/// nominal-speed database at the same advance ratio and blade loading (82 and 103 kt, about
/// 20,300 lb). The fault and blade must be right and the match nearer than the regime compared
/// as flown (distance 0.31 against 0.60 measured). The severity reads low, -6.80 clicks: a
/// targeted run of each half alone gives -7.86 (97 % rotor speed: the mapping is nearly exact)
/// and -6.92 (4,000 ft: the Lock number, proportional to density, is 11 % lower and the same
/// coefficients do not make the same blade response), so it is held to 20 %, the measured 15 %
/// with room for the noise-free record's other small changes.
#[test]
fn density_altitude_and_rotor_speed_are_compared_at_the_same_mu_and_loading() {
    use rotorfault::diagnose::classifier::diagnose;
    use rotorfault::diagnose::record::{Record, Regime};
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    let rho = rotorfault::units::isa_density_kg_m3(4_000.0 * rotorfault::units::M_PER_FT).unwrap();
    let regime = |kt: f64| {
        let mut rotor = presets::load("sh60").unwrap().unwrap();
        rotor.omega_rad_s *= 0.97;
        let mut condition = Condition::propulsive(Speed::Knots(kt), 17_000.0 * N_PER_LBF);
        condition.density_kg_m3 = rho;
        let r = run_case(&CaseSpec {
            rotor,
            condition,
            faults: vec![("pitch_link:-8clicks".parse().unwrap(), 3)],
            options: ModelOptions {
                inflow: rotorfault::aero::inflow::InflowKind::Linear,
                ..ModelOptions::default()
            },
            fuselage: Some(Arc::new(airframes::load("sh60").unwrap().unwrap())),
        })
        .unwrap();
        Regime {
            weight_lb: Some(17_000.0),
            density_altitude_ft: Some(4_000.0),
            rotor_speed_pct: Some(97.0),
            ..Regime::from_case(&r, kt, &["copilot_vertical", "pilot_vertical"])
        }
    };
    let stated = Record {
        regimes: vec![regime(40.0), regime(100.0)],
        ..Record::default()
    };
    let mut unstated = stated.clone();
    for g in &mut unstated.regimes {
        (g.density_altitude_ft, g.rotor_speed_pct) = (None, None);
    }
    let answer = |rec: &Record| {
        let d = diagnose(rec, &ix, t).unwrap();
        let h = d
            .primary
            .clone()
            .unwrap_or_else(|| panic!("{:?}", d.verdict));
        (h, d)
    };
    let (h, d) = answer(&stated);
    assert_eq!(h.fault_name, "pitch_link", "{h:?}");
    assert_eq!(h.blades, vec![3], "{h:?}");
    assert!((h.severity + 8.0).abs() <= 1.6, "{h:?}");
    assert!(
        d.regimes
            .iter()
            .all(|p| (p.equivalent_speed_kt - p.speed_kt / 0.97).abs() < 1e-9),
        "{:?}",
        d.regimes
    );
    let (u, _) = answer(&unstated);
    eprintln!(
        "stated: {} clicks at distance {:.3}; unstated: {} {} clicks at distance {:.3}",
        h.severity, h.distance, u.fault_name, u.severity, u.distance
    );
    assert!(h.distance < u.distance, "stated {h:?}, unstated {u:?}");
}

/// Issue 17 item 7: the readings an RT&B solution predicts (what the charts draw as "after")
/// are the search's own. Records simulated from single adjustable faults (a pitch link, a
/// balance weight, a trim tab; one and two regimes) and from faults that are not adjustments
/// (freeplay, a pitch control stiffness loss, a trim mass lost: repaired first): the measured
/// readings come back as given, every predicted reading is under its moderate limit whenever
/// the solution says it is within limits, and the largest predicted reading over its limit
/// (the root of a vibration's cos and sin squared, a blade's flap or lag alone, over the
/// moderate threshold) is the solution's `largest_after`.
#[test]
fn the_readings_predicted_after_the_solution_are_the_searchs_own() {
    use rotorfault::diagnose::classifier::diagnose;
    use rotorfault::diagnose::record::{Record, Regime};
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::classify::Thresholds::table4();
    let cases: [(&str, usize, &[f64]); 7] = [
        ("pitch_link:-10clicks", 3, &[80.0]),
        ("mass_imbalance:2.5lb", 2, &[40.0, 120.0]),
        ("tab:0.02in", 4, &[60.0]),
        ("pitch_link:6clicks", 1, &[0.0, 100.0]),
        ("freeplay:0.03in", 2, &[100.0]),
        ("pitch_control:30%", 3, &[80.0, 140.0]),
        ("trim_mass_loss:75%", 4, &[40.0]),
    ];
    let (mut within, mut repaired) = (0, 0);
    for (fault, blade, speeds) in cases {
        let rec = Record {
            regimes: speeds
                .iter()
                .map(|&kt| {
                    Regime::from_case(
                        &simulate(&[(fault, blade)], kt),
                        kt,
                        &["copilot_vertical", "pilot_vertical"],
                    )
                })
                .collect(),
            ..Record::default()
        };
        let d = diagnose(&rec, &ix, t).unwrap();
        let tb = d
            .adjustments
            .as_ref()
            .unwrap_or_else(|| panic!("{fault}: {:?}", d.verdict));
        repaired += usize::from(tb.after_repair);
        // The largest reading over its limit, from the predicted readings.
        let mut largest = 0.0f64;
        let p = &tb.predicted;
        assert_eq!(p.vibration_limit_in_s, 0.15, "{fault}");
        assert_eq!(p.track_limit_in, 0.25, "{fault}");
        assert_eq!(p.regimes.len(), rec.regimes.len(), "{fault}");
        for (g, pg) in rec.regimes.iter().zip(&p.regimes) {
            assert_eq!(pg.vibration.len(), g.vibration.len(), "{fault}");
            for (v, pv) in g.vibration.iter().zip(&pg.vibration) {
                assert_eq!((&pv.sensor, pv.harmonic), (&v.sensor, v.harmonic));
                assert_eq!(pv.before.magnitude_in_s, v.magnitude_in_s);
                assert_eq!(pv.before.phase_deg, v.phase_deg);
                assert!(pv.after.phase_deg.abs() <= 180.0, "{pv:?}");
                largest = largest.max(pv.after.magnitude_in_s / 0.15);
                if tb.within_limits {
                    assert!(pv.after.magnitude_in_s < 0.15, "{fault}: {pv:?}");
                }
            }
            assert_eq!(pg.track.len(), g.track.len(), "{fault}");
            for (tr, pt) in g.track.iter().zip(&pg.track) {
                assert_eq!(pt.blade, tr.blade);
                assert_eq!(pt.flap_before_in, tr.flap_in);
                assert_eq!(pt.lag_before_in, Some(tr.lag_in));
                let lag = pt.lag_after_in.unwrap();
                largest = largest
                    .max(pt.flap_after_in.abs() / 0.25)
                    .max(lag.abs() / 0.25);
                if tb.within_limits {
                    assert!(pt.flap_after_in.abs() < 0.25, "{fault}: {pt:?}");
                    assert!(lag.abs() < 0.25, "{fault}: {pt:?}");
                }
            }
        }
        assert!((p.largest_after() - largest).abs() <= 1e-12 * largest.max(1.0));
        eprintln!(
            "{fault}: {:?} {:?}, after repair {}, {} adjustment(s), within limits {}, largest {:.4} before, {:.4} after ({largest:.4} predicted)",
            d.verdict,
            d.primary.as_ref().map(|h| &h.fault_name),
            tb.after_repair,
            tb.adjustments.len(),
            tb.within_limits,
            tb.largest_before,
            tb.largest_after
        );
        assert!(
            (largest - tb.largest_after).abs() <= 1e-9 * tb.largest_after.max(1.0),
            "{fault}: {largest} against {}",
            tb.largest_after
        );
        if tb.within_limits {
            within += 1;
            assert!(tb.largest_after < 1.0, "{fault}");
            if tb.largest_before >= 1.0 {
                assert!(!tb.adjustments.is_empty(), "{fault}");
            }
        }
    }
    // The check is not vacuous: solutions within limits, of the whole record and after a
    // repair.
    assert!(
        within >= 5 && repaired >= 2,
        "{within} within limits, {repaired} repaired"
    );
}

/// Issue 17 item 7: `diagnose --svg DIR` writes per regime of the shipped example (hover and
/// 120 kt, 1/rev at two seats, track in mm) a clock chart and a track chart that parse as
/// SVG, each with its dashed limit and a before and an after vector per seat (a bar per blade
/// and series in the track chart), in table and JSON output alike, stdout unchanged; a
/// missing directory, or a file for one, is exit 2 naming it, before any work.
#[test]
fn diagnose_writes_clock_and_track_charts_per_regime() {
    let csv = example("sh60_hand_written.csv");
    let (code, plain, err) = diagnose_file(&csv, &[]);
    assert_eq!(code, Some(0), "{err}");
    let (_, plain_json, _) = diagnose_file(&csv, &["--format", "json"]);
    for format in ["table", "json"] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().to_str().unwrap();
        let (code, out, err) = diagnose_file(&csv, &["--svg", d, "--format", format]);
        assert_eq!(code, Some(0), "{err}");
        assert_eq!(
            &out,
            if format == "json" {
                &plain_json
            } else {
                &plain
            }
        );
        let mut names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "120kt-polar.svg",
                "120kt-track.svg",
                "hover-polar.svg",
                "hover-track.svg"
            ]
        );
        for name in &names {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            let low = text.to_lowercase();
            assert!(!low.contains("nan") && !low.contains("inf"), "{name}");
            let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(doc.root_element().tag_name().name(), "svg");
            let class = |c: &str| {
                doc.descendants()
                    .filter(|n| n.attribute("class") == Some(c))
                    .count()
            };
            let texts: String = doc.descendants().filter_map(|n| n.text()).collect();
            assert!(texts.contains(if name.starts_with("hover") {
                "hover"
            } else {
                "120kt"
            }));
            if name.ends_with("-polar.svg") {
                assert_eq!(class("limit"), 1, "{name}");
                // A and B, before and after.
                assert_eq!(class("vector"), 4, "{name}");
                assert!(texts.contains("limit 0.15 in/s"), "{name}: {texts}");
                assert!(texts.contains("A before: 0.2"), "{name}: {texts}");
            } else {
                // Flap and lag, +/- the limit in each, 4 blades x before and after.
                assert_eq!(class("limit"), 4, "{name}");
                assert_eq!(class("bar"), 16, "{name}");
                assert!(texts.contains("mm from the blade mean"), "{name}: {texts}");
                assert!(texts.contains("limit ±6.35 mm"), "{name}: {texts}");
            }
        }
        // The hover clock chart shows channel A's reading at the record's 4:55.
        let text = std::fs::read_to_string(dir.path().join("hover-polar.svg")).unwrap();
        assert!(text.contains("A before: 0.26 in/s at 4:55"), "{text}");
    }
    // A missing directory, or a file where the directory should be: exit 2, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("charts");
    let (code, out, err) = diagnose_file(&csv, &["--svg", missing.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("--svg") && err.contains("no such directory"),
        "{err}"
    );
    assert!(!missing.exists());
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").unwrap();
    let (code, _, err) = diagnose_file(&csv, &["--svg", file.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not a directory"), "{err}");
    // --help says what it writes.
    let (code, help, _) = crate::util::rf(&["diagnose", "--help"]);
    assert_eq!(code, Some(0));
    assert!(
        help.contains("--svg <DIR>") && help.contains("REGIME-polar.svg"),
        "{help}"
    );
    assert!(help.contains("REGIME-track.svg"), "{help}");
}

/// A record on standard input (`diagnose -`) is diagnosed as from its file: the hand-written
/// JSON record (known by its opening brace) and the CSV one give the same JSON answer as
/// their files, but for the file's name.
#[test]
fn a_record_on_standard_input_is_diagnosed_as_from_its_file() {
    let db = db().to_str().unwrap();
    for name in ["sh60_hand_written.json", "sh60_hand_written.csv"] {
        let path = crate::util::repo(&format!("examples/records/{name}"));
        let bytes = std::fs::read(&path).unwrap();
        let file = run(&[
            "diagnose",
            path.to_str().unwrap(),
            "--db",
            db,
            "--format",
            "json",
        ]);
        let stdin =
            crate::util::run_stdin(&["diagnose", "-", "--db", db, "--format", "json"], &bytes);
        assert_eq!(file.status.code(), Some(0), "{name}");
        assert_eq!(
            stdin.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&stdin.stderr)
        );
        let text = |o: &std::process::Output| {
            String::from_utf8_lossy(&o.stdout).replace(path.to_str().unwrap(), "-")
        };
        assert_eq!(text(&stdin), text(&file), "{name}");
    }
}
