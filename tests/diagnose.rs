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

/// The shipped signature database, run once for all tests of this module.
fn db() -> &'static Path {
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
    let vibration: Vec<Value> = g
        .vibration
        .iter()
        .map(|v| json!({"sensor": v.sensor, "harmonic": v.harmonic, "magnitude_in_s": v.magnitude_in_s, "phase_deg": v.phase_deg}))
        .collect();
    let track: Vec<Value> = g
        .track
        .iter()
        .map(|t| json!({"blade": t.blade, "flap_in": t.flap_in, "lag_in": t.lag_in}))
        .collect();
    json!({"regimes": [{"speed_kt": speed_kt, "vibration": vibration, "track": track}]})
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
    // Severity within 15 % (the bound for the round trip).
    assert!(
        (s - severity).abs() <= 0.15 * severity.abs(),
        "severity {s} vs {severity}: {v}"
    );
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
    let advice = v["hypotheses"][0]["advice"].as_str().unwrap();
    assert!(
        advice.starts_with("balance: remove 4.") && advice.ends_with("blade 2"),
        "{advice}"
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
        err.contains("200 kt") && err.contains("no condition within 10 kt"),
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
fn raw_of(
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

/// The development set's evaluation (quick path, default noise), run once.
fn development() -> &'static [rotorfault::diagnose::evaluate::Outcome] {
    use rotorfault::diagnose::evaluate::{EvalOptions, evaluate};
    static DEV: OnceLock<Vec<rotorfault::diagnose::evaluate::Outcome>> = OnceLock::new();
    DEV.get_or_init(|| {
        let ix = rotorfault::diagnose::store::build(db()).unwrap();
        let t = rotorfault::diagnose::thresholds::Thresholds::table4();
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
/// 95.2 %, blade 95.2 %, right correction 100 %, quick and raw path alike) and is not claimed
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
    // Faults with a distinct signature are found every time, on the right blade: pitch link,
    // tab and free play (track pattern and its growth with speed), moisture and trim-mass loss.
    for kind in [
        "pitch_link",
        "tab",
        "freeplay",
        "moisture",
        "trim_mass_loss",
    ] {
        let mine: Vec<_> = outcomes
            .iter()
            .filter(|o| o.moderate && !o.is_combined() && o.fault_kind == kind)
            .collect();
        assert!(!mine.is_empty());
        for o in &mine {
            assert_eq!(o.predicted_kind, kind, "{o:?}");
            assert_eq!(o.predicted_blades, o.blades, "{o:?}");
        }
    }
    // Scored: faults of moderate or larger severity (their own change at least moderate). The
    // 2 lb weights (0.14 in/s at the seats, below the 0.15 in/s of a well-balanced rotor), the
    // 75 % damper reduction and the 30 % softer pitch control are below that in seat 1/rev and
    // track and are not scored.
    assert_eq!(s.moderate, 84, "{:?}", s.confusion);
    assert!(
        !s.confusion
            .keys()
            .any(|k| k.0 == "lag_damper" || k.0 == "pitch_control")
    );
}

/// The test set sh60_test (campaigns/sh60_test.toml: other severities, blades 1-4, 35 and
/// 115 kt, three other dissimilar rotors, other combined pairs), never used for tuning: the
/// place where the accuracy of the diagnosis is claimed, on the quick path (reduced records)
/// and the raw path (time series, synchronous averaging).
///
/// The targets of the issue are fault type >= 90 % and blade >= 95 %, on both paths. They are
/// MISSED on this set, and these assertions do not claim them:
/// - quick path: fault type 89.4 % (161 of 180; one record short of 90 %), blade 93.9 % (169);
/// - raw path: fault type 83.9 % (151), blade 88.3 % (159).
///
/// Why. (1) Every quick-path miss is a point mass (the imbalance family): a balance weight, a
/// moisture uptake and a trim-mass loss all change the blade's first mass moment and have one
/// 1/rev signature up to its radial distribution, a weight removed from blade k looks like one
/// added on blade k + 2, and the 2.5 lb weights are only just moderate (0.17 in/s at the seats,
/// against the 0.15 in/s of a well-balanced rotor), so the noise (0.02 in/s) and the rotor's
/// dissimilarity decide which member is named: 17 of the 36 point masses are named as point
/// masses, the rest as moisture or trim-mass loss (or, twice, as nothing in the database),
/// while every moisture and trim-mass loss record is right. Counted as the correction they call
/// for (kind and blade up to that equivalence) the quick path is right 98.9 % of the time.
/// (2) The raw path's extra misses (weak weights and free play called "unlike anything") are a
/// defect this set found: a raw record carries every harmonic 1-8 of the seats, including the
/// healthy rotor's own 4/rev, which at 115 kt is about one moderate threshold and which no
/// signature (a change from the baseline) contains, so it counts against every hypothesis.
/// The development set, at 5 and 85 kt, has too little 4/rev to show it. The fix belongs on the
/// development set (with a high-speed regime), checked on a freshly drawn test set: not tuned
/// here.
///
/// Margins: the records are deterministic (fixed seeds), but the floors asserted below sit about
/// one noise spread below the worst of five noise seeds (seeds 1-5, measured once: quick fault
/// type 157-161, blade 163-169, right correction 176-178 of 180; raw 148-153, 155-159, 164-166;
/// combined 9 of 9 every time), so one extra miss on an innocent change does not flip them.
#[test]
fn evaluation_on_the_test_set() {
    use rotorfault::diagnose::evaluate::{
        EvalOptions, calibrate, evaluate_runs, reliability_at, run_holdout, score,
    };
    use rotorfault::diagnose::raw::Synthesis;
    let ix = rotorfault::diagnose::store::build(db()).unwrap();
    let t = rotorfault::diagnose::thresholds::Thresholds::table4();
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
        // Scored: the 90 % damper reduction and the 35 % softer pitch control change seat 1/rev
        // and track by less than moderate (invisible to an RT&B system) and are not scored.
        assert_eq!(s.moderate, 180, "{:?}", s.confusion);
        assert!(
            !s.confusion
                .keys()
                .any(|k| k.0 == "lag_damper" || k.0 == "pitch_control")
        );
        // What is met, with its margin (measured at noise seed 1; see above).
        let (kind, blade, correction) = if raw {
            (0.80, 0.83, 0.88) // measured 83.9, 88.3, 92.2 %
        } else {
            (0.85, 0.88, 0.95) // measured 89.4, 93.9, 98.9 %
        };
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
                .filter(|o| o.moderate && !o.is_combined() && o.fault_kind == k)
                .collect();
            let ok = mine
                .iter()
                .filter(|o| o.predicted_kind == k && o.predicted_blades == o.blades)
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
        // 0.8 or more is right (the seeded fault on its blade) 100 % of the time measured
        // (138 records quick, 141 raw); at least 97 % asserted. Below 0.8 it is conservative.
        let c = reliability_at(&outcomes, temperature);
        let (n, right) = c
            .reliability
            .iter()
            .filter(|b| b.0 >= 0.8)
            .fold((0usize, 0.0), |(n, r), b| {
                (n + b.2, r + if b.2 > 0 { b.3 * b.2 as f64 } else { 0.0 })
            });
        assert!(n >= 100, "{path}: {:?}", c.reliability);
        assert!(right >= 0.97 * n as f64, "{path}: {:?}", c.reliability);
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
    let t = v["calibration_temperature"].as_f64().unwrap();
    assert!(t > 0.1 && t < 10.0, "{t}");
}

#[test]
fn evaluate_calibrates_the_likelihoods_that_diagnose_then_uses() {
    let tmp = tempfile::tempdir().unwrap();
    let dbc = tmp.path().join("db");
    copy_tree(db(), &dbc);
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
    // 0.57 measured: the moderate threshold is worth 1 / 0.57 standard deviations of the
    // development set's noise and dissimilarity.
    assert!(t > 0.3 && t < 2.0, "{t}");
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
    // A damaged calibration file is a clear error naming it, exit 2.
    std::fs::write(dbc.join("calibration.toml"), "temperature = -1\n").unwrap();
    let (code, _, err) = diag();
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("calibration.toml") && err.contains("positive"),
        "{err}"
    );
}

/// Copies a run directory (data files keep their bytes; modification times are new).
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

#[test]
fn the_signature_index_is_cached_checked_and_rebuilt_when_stale() {
    use rotorfault::diagnose::store::{INDEX_FILE, Provenance, build, load_index};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("db");
    copy_tree(db(), &dir);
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

/// A record over several speeds (each regime simulated with the same faults).
fn record_over(faults: &[(&str, usize)], speeds: &[f64]) -> Value {
    let regimes: Vec<Value> = speeds
        .iter()
        .map(|&kt| record_of(faults, kt)["regimes"][0].clone())
        .collect();
    json!({ "regimes": regimes })
}

#[test]
fn two_faults_at_once_are_found_by_nnls_over_the_signatures() {
    // A pitch link 10 clicks down on blade 2 and 4 lb too much on blade 3, flown at 40 and
    // 80 kt: no single stored fault explains both the track split and the 1/rev.
    let (code, v, err) = diagnose(&record_over(
        &[("pitch_link:-10clicks", 2), ("mass_imbalance:4lb", 3)],
        &[40.0, 80.0],
    ));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["verdict"], "combined faults", "{v}");
    let parts = v["combination"]["parts"].as_array().unwrap();
    let find = |kind: &str| {
        parts
            .iter()
            .find(|p| p["fault_kind"] == kind)
            .unwrap_or_else(|| panic!("no {kind} in {v}"))
    };
    let pl = find("pitch_link");
    assert_eq!(pl["blades"], json!([2]), "{v}");
    let s = pl["severity"].as_f64().unwrap();
    // Within 10 %: the influence columns are secants of the stored grids and both faults are in
    // their linear range; the record is noise-free (the answer is -10.0 clicks, 4.0 lb).
    assert!((s + 10.0).abs() <= 1.0, "pitch link {s} clicks: {v}");
    // A balance weight on blade 3, or its equivalent, one removed from blade 1.
    let m = find("mass_imbalance");
    let (b, w) = (m["blades"].clone(), m["severity"].as_f64().unwrap());
    assert!(
        (b == json!([3]) && (w - 4.0).abs() <= 0.4) || (b == json!([1]) && (w + 4.0).abs() <= 0.4),
        "mass {w} lb on {b}: {v}"
    );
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
    // An unwritable picture path is an I/O error (exit 3), never a panic.
    let bad = dir.path().join("no/such/dir/c.svg");
    let (code, _, err) = evaluate(&["--svg", bad.to_str().unwrap()]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("c.svg"), "{err}");
}
