//! Fuzzing of every input parser (issue 18): proptest over bytes, mutating a corpus seeded from
//! the shipped files (rotor and fuselage presets, campaigns, Table 4, C81 airfoil tables),
//! records synthesized here (reduced CSV and JSON, raw CSV, Parquet and UFF58 ASCII and binary)
//! and the signature index of the smoke dataset; and arbitrary bytes behind valid UFF58 headers.
//!
//! Mutations: bit flips, byte overwrites, insertions, deletions, duplicated spans, truncation,
//! and a number of the text replaced by an extreme one (1e308, NaN, -0, 1e-300, ...), which
//! reaches the range checks that random bytes rarely do. Each case runs under a watchdog (a
//! case that takes longer than [`HANG_S`] fails as a hang), and must not panic; what parses is
//! carried on as far as it goes (a record is diagnosed against the smoke index, a raw record
//! reduced first), and every answer must be finite. A bounded number of cases per target
//! (about 30,000 in all), so that the module runs in the normal suite (about 12 s on 2 idle
//! cores); `FUZZ_SCALE=N` multiplies them for a longer search, and `--nocapture` shows how far
//! the cases of each target got (refused by the parser, parsed, answered).

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use proptest::prelude::*;
use proptest::sample::Index;
use rotorfault::classify::Thresholds;
use rotorfault::diagnose::classifier::{Diagnosis, diagnose_calibrated};
use rotorfault::diagnose::index::SignatureIndex;
use rotorfault::diagnose::record::{self, Record};
use rotorfault::diagnose::uff58::Encoding;

use crate::util::{repo, run_campaign_ok, shipped_campaign};

/// Longest a single case may take, s.
const HANG_S: u64 = 20;

/// How far a case got: refused by the parser, parsed (or decoded) but refused later, or
/// carried through to an answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Depth {
    Refused,
    Parsed,
    Answered,
}

/// Runs `n` cases (times `FUZZ_SCALE`, default 1) of `strategy` through `case`, each under the
/// watchdog; fails on a panic or a hang (proptest shrinks the input and reports it). Returns
/// how many cases were refused, parsed and answered, and prints them (`--nocapture`).
fn fuzz<S>(
    name: &str,
    n: u32,
    strategy: S,
    case: impl Fn(S::Value) -> Depth + Send + Sync + 'static,
) -> [usize; 3]
where
    S: Strategy,
    S::Value: Send + 'static,
{
    let scale = std::env::var("FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse::<u32>().ok())
        .unwrap_or(1)
        .max(1);
    let config = ProptestConfig {
        cases: n * scale,
        ..ProptestConfig::default()
    };
    let case = Arc::new(case);
    let counts = Arc::new(std::sync::Mutex::new([0usize; 3]));
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let (c2, k2) = (case.clone(), counts.clone());
    let start = std::time::Instant::now();
    let result = runner.run(&strategy, move |v| {
        let case = c2.clone();
        let d = within(move || case(v));
        k2.lock().unwrap()[d as usize] += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("fuzz {name}: {e}");
    }
    // Shrinking reruns cases; the counts are of the whole run.
    let c = *counts.lock().unwrap();
    eprintln!(
        "fuzz {name}: {} cases in {:.1} s: {} refused, {} parsed, {} answered",
        c.iter().sum::<usize>(),
        start.elapsed().as_secs_f64(),
        c[0],
        c[1],
        c[2]
    );
    c
}

/// Runs `f` on another thread; a panic there is this test's panic, and not finishing within
/// [`HANG_S`] is a failure (a hang).
fn within<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    let h = std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(std::time::Duration::from_secs(HANG_S)) {
        Ok(v) => v,
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("hang: the case took more than {HANG_S} s")
        }
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => match h.join() {
            Err(p) => std::panic::resume_unwind(p),
            Ok(()) => unreachable!("the case ended without an answer"),
        },
    }
}

/// One change to a file's bytes.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(Index, u8),
    Set(Index, u8),
    Insert(Index, u8),
    Delete(Index, usize),
    Duplicate(Index, usize),
    Truncate(Index),
    /// Replace the k-th number of the text with an extreme token.
    Number(Index, &'static str),
}

/// Tokens that reach range checks and overflow paths, and plausible ones that get past them
/// and change the answer.
const EXTREMES: [&str; 24] = [
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "NaN",
    "inf",
    "-inf",
    "0",
    "-0",
    "1e-300",
    "-1",
    "99",
    "4294967296",
    "8.9",
    "1e300",
    "\"x\"",
    "",
    "0.5",
    "1",
    "2",
    "-2.5",
    "0.01",
    "359",
    "12",
    "4",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        (any::<Index>(), 1usize..16).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        any::<Index>().prop_map(Mutation::Truncate),
        (any::<Index>(), prop::sample::select(&EXTREMES[..]))
            .prop_map(|(i, t)| Mutation::Number(i, t)),
        (any::<Index>(), prop::sample::select(&EXTREMES[..]))
            .prop_map(|(i, t)| Mutation::Number(i, t)),
    ]
}

/// Spans of the numbers in `b` (a digit, with the sign, dot and exponent around it).
fn numbers(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let mut s = i;
            while s > 0 && matches!(b[s - 1], b'-' | b'+' | b'.') {
                s -= 1;
            }
            let mut e = i;
            while e < b.len()
                && (b[e].is_ascii_alphanumeric() || matches!(b[e], b'.' | b'-' | b'+'))
            {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(seed: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for m in ms {
        let n = b.len();
        match m {
            Mutation::Flip(i, bit) if n > 0 => b[i.index(n)] ^= 1 << bit,
            Mutation::Set(i, v) if n > 0 => b[i.index(n)] = *v,
            Mutation::Insert(i, v) => {
                let at = i.index(n + 1);
                b.insert(at, *v);
            }
            Mutation::Delete(i, k) if n > 0 => {
                let at = i.index(n);
                b.drain(at..(at + k).min(n));
            }
            Mutation::Duplicate(i, k) if n > 0 => {
                let at = i.index(n);
                let span: Vec<u8> = b[at..(at + k).min(n)].to_vec();
                b.splice(at..at, span);
            }
            Mutation::Truncate(i) => b.truncate(i.index(n + 1)),
            Mutation::Number(i, t) => {
                let spans = numbers(&b);
                if !spans.is_empty() {
                    let (s, e) = spans[i.index(spans.len())];
                    b.splice(s..e, t.bytes());
                }
            }
            _ => {}
        }
    }
    b
}

/// Mutations: one in most cases (so that a case gets past the first check more often than
/// not), up to five in the others.
fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop_oneof![
        3 => prop::collection::vec(mutation(), 1..2),
        1 => prop::collection::vec(mutation(), 2..6),
    ]
}

/// A seed chosen from `count`, and its mutations.
fn mutated(count: usize) -> impl Strategy<Value = (usize, Vec<Mutation>)> {
    (0..count, mutations())
}

/// The smoke campaign's dataset (10 cases, 4 blades, 0 and 80 kt), run once.
fn smoke() -> &'static Path {
    static DB: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let p = run_campaign_ok(&shipped_campaign("smoke.toml"), dir.path(), "smoke");
        (dir, p)
    })
    .1
}

/// The smoke dataset's index and its encoding.
fn index() -> &'static (Arc<SignatureIndex>, Vec<u8>) {
    static IX: OnceLock<(Arc<SignatureIndex>, Vec<u8>)> = OnceLock::new();
    IX.get_or_init(|| {
        let ix = rotorfault::diagnose::store::build(smoke()).unwrap();
        let bytes = ix.to_bytes(0x1234_5678, "fuzz");
        (Arc::new(ix), bytes)
    })
}

/// Every number of a diagnosis is finite.
fn assert_finite(d: &Diagnosis) {
    let mut v = vec![d.record_size, d.no_fault_likelihood];
    for h in &d.hypotheses {
        v.extend([h.distance, h.likelihood, h.severity]);
    }
    if let Some(c) = &d.combination {
        v.push(c.distance);
        v.extend(c.parts.iter().flat_map(|p| [p.severity, p.size]));
    }
    assert!(v.iter().all(|x| x.is_finite()), "non-finite answer: {d:?}");
}

/// A record that parsed, carried on: checked against the index, diagnosed, the answer finite.
fn carry_on(rec: &Record, ix: &SignatureIndex, t: &Thresholds) -> Depth {
    if rec.check_against(ix).is_ok()
        && let Ok(d) = diagnose_calibrated(rec, ix, t, 1.0)
    {
        assert_finite(&d);
        Depth::Answered
    } else {
        Depth::Parsed
    }
}

const REDUCED_CSV: &str = "\
speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in
# a comment
80,vibration,copilot_vertical,1,0.42,35,,,,
80,vibration,pilot_vertical,1,0.31,,3,,,
80,vibration,vertical_a_plus_b,4,0.05,-20,,,,
0,vibration,copilot_vertical,1,0.2,170,,,,
80,track,,,,,,1,-1.2,0.9
80,track,,,,,,2,0.4,-0.3
80,track,,,,,,3,0.4,-0.3
80,track,,,,,,4,0.4,-0.3
0,track,,,,,,2,0.1,0.05
";

const REDUCED_JSON: &str = r#"{"regimes": [
 {"speed_kt": 80,
  "vibration": [{"sensor": "copilot_vertical", "harmonic": 1, "magnitude_in_s": 0.42, "phase_deg": 35},
                {"sensor": "pilot_vertical", "harmonic": 1, "magnitude_in_s": 0.31, "phase_clock": 3},
                {"sensor": "roll_a_minus_b", "harmonic": 2, "magnitude_in_s": 0.02, "phase_deg": -120.5}],
  "track": [{"blade": 1, "flap_in": -1.2, "lag_in": 0.9}, {"blade": 3, "flap_in": 0.2, "lag_in": -0.1}]},
 {"speed_kt": 0, "vibration": [{"sensor": "copilot_vertical", "harmonic": 1, "magnitude_in_s": 0.1, "phase_deg": 10}]}
]}"#;

/// A raw record synthesized here: two seats at 1, 2 and 4/rev, a tach or an azimuth channel,
/// 6 revolutions at 256 Hz (about 350 rows).
fn raw_seed(azimuth: bool) -> rotorfault::diagnose::raw::Raw {
    use rotorfault::diagnose::raw::{Synthesis, synthesize};
    use rotorfault::harmonics::Harmonic;
    let h = |n, c, s| Harmonic { n, cos: c, sin: s };
    let channels = vec![
        (
            "copilot_vertical".to_string(),
            vec![h(1, 0.02, 0.01), h(2, 0.0, 0.003), h(4, 0.05, -0.02)],
        ),
        (
            "pilot_vertical".to_string(),
            vec![h(1, -0.01, 0.02), h(4, 0.04, 0.01)],
        ),
    ];
    let s = Synthesis {
        sample_hz: 256.0,
        revolutions: 6,
        azimuth,
        ..Synthesis::default()
    };
    synthesize(
        &channels,
        27.0,
        &s,
        &mut rotorfault::hash::SplitMix64::new(3),
    )
}

fn raw_parquet(raw: &rotorfault::diagnose::raw::Raw, c: parquet::basic::Compression) -> Vec<u8> {
    use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use rotorfault::diagnose::raw::Reference;
    let (name, r) = match &raw.reference {
        Reference::Tach(v) => ("tach", v),
        Reference::AzimuthDeg(v) => ("azimuth_deg", v),
    };
    let mut fields = vec![Field::new("time_s", DataType::Float64, false)];
    let mut cols: Vec<ArrayRef> = vec![Arc::new(Float64Array::from(raw.time_s.clone()))];
    for (n, v) in &raw.channels {
        fields.push(Field::new(format!("{n}_g"), DataType::Float64, true));
        cols.push(Arc::new(Float64Array::from(v.clone())));
    }
    fields.push(Field::new(name, DataType::Float32, false));
    cols.push(Arc::new(Float32Array::from(
        r.iter().map(|&x| x as f32).collect::<Vec<_>>(),
    )));
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema.clone(), cols).unwrap();
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(c)
        .build();
    let mut out = Vec::new();
    let mut w = parquet::arrow::ArrowWriter::try_new(&mut out, schema, Some(props)).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    out
}

fn raw_seeds() -> &'static Vec<(String, Vec<u8>)> {
    static S: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    S.get_or_init(|| {
        use parquet::basic::{Compression, GzipLevel, ZstdLevel};
        let (tach, az) = (raw_seed(false), raw_seed(true));
        vec![
            ("raw.csv".into(), tach.to_csv().into_bytes()),
            ("az.csv".into(), az.to_csv().into_bytes()),
            (
                "snappy.parquet".into(),
                raw_parquet(&tach, Compression::SNAPPY),
            ),
            (
                "plain.parquet".into(),
                raw_parquet(&az, Compression::UNCOMPRESSED),
            ),
            (
                "zstd.parquet".into(),
                raw_parquet(&tach, Compression::ZSTD(ZstdLevel::default())),
            ),
            (
                "gzip.parquet".into(),
                raw_parquet(&az, Compression::GZIP(GzipLevel::default())),
            ),
            (
                "lz4.parquet".into(),
                raw_parquet(&tach, Compression::LZ4_RAW),
            ),
            ("raw.uff".into(), uff(&tach, Encoding::Ascii)),
            ("az.uff".into(), uff(&az, Encoding::Ascii)),
            ("raw_b.uff".into(), uff(&tach, Encoding::Binary)),
            ("az_b.unv".into(), uff(&az, Encoding::Binary)),
        ]
    })
}

fn uff(raw: &rotorfault::diagnose::raw::Raw, e: Encoding) -> Vec<u8> {
    rotorfault::diagnose::uff58::write(raw, e).unwrap()
}

fn read(p: &str) -> Vec<u8> {
    std::fs::read(repo(p)).unwrap()
}

/// The shipped TOML files of each kind.
fn tomls(kind: &str) -> &'static Vec<(PathBuf, Vec<u8>)> {
    static ROTOR: OnceLock<Vec<(PathBuf, Vec<u8>)>> = OnceLock::new();
    static FUSELAGE: OnceLock<Vec<(PathBuf, Vec<u8>)>> = OnceLock::new();
    static CAMPAIGN: OnceLock<Vec<(PathBuf, Vec<u8>)>> = OnceLock::new();
    let of = |dir: &str| -> Vec<(PathBuf, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(repo(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| {
                let b = std::fs::read(&p).unwrap();
                (p, b)
            })
            .collect();
        v.sort();
        assert!(!v.is_empty(), "{dir}");
        v
    };
    match kind {
        "rotor" => ROTOR.get_or_init(|| of("src/rotor/presets")),
        "fuselage" => FUSELAGE.get_or_init(|| of("src/fuselage/presets")),
        _ => CAMPAIGN.get_or_init(|| of("campaigns")),
    }
}

#[test]
fn rotor_files() {
    // An error or a rotor, never a panic or a hang.
    let c = fuzz("rotor", 1500, mutated(2), |(k, m)| {
        let (path, seed) = &tomls("rotor")[k];
        let text = String::from_utf8_lossy(&apply(seed, &m)).into_owned();
        match rotorfault::rotor::file::parse_str(path, &text) {
            Ok(r) => {
                assert!(r.num_blades() >= 1);
                Depth::Answered
            }
            Err(_) => Depth::Refused,
        }
    });
    assert!(
        c[2] > 0,
        "no mutated rotor file parsed: the mutations are too coarse"
    );
}

#[test]
fn c81_airfoil_tables() {
    // The shipped C81 tables mutated: an error naming the origin and a line, or a table whose
    // coefficients are finite over angles beyond +-180 deg and Mach numbers beyond its range.
    use rotorfault::aero::c81::{C81Table, SHIPPED};
    let seeds: Vec<String> = SHIPPED
        .iter()
        .map(|n| String::from_utf8(read(&format!("src/aero/tables/{n}.c81"))).unwrap())
        .collect();
    let seeds = Arc::new(seeds);
    let n = seeds.len();
    let c = fuzz("c81 tables", 800, mutated(n), move |(k, m)| {
        let text = String::from_utf8_lossy(&apply(seeds[k].as_bytes(), &m)).into_owned();
        match C81Table::parse(&text, "t.c81") {
            Ok(t) => {
                for i in 0..=40 {
                    let a = (-200.0 + 10.0 * i as f64).to_radians();
                    for j in 0..=7 {
                        let mach = -0.1 + 0.2 * j as f64;
                        let (cl, cd, cm) = t.coefficients(a, mach);
                        assert!(
                            cl.is_finite() && cd.is_finite() && cm.is_finite(),
                            "{a} {mach}: {cl} {cd} {cm}"
                        );
                    }
                }
                Depth::Answered
            }
            Err(e) => {
                assert!(e.to_string().starts_with("t.c81:"), "{e}");
                assert!(e.line().is_some_and(|l| l >= 1));
                Depth::Refused
            }
        }
    });
    assert!(c[0] > 0 && c[2] > 0, "{c:?}");
}

#[test]
fn nastran_punch_files() {
    // A punch file of two modes at three grid points, mutated: an error naming the file and a
    // line, or modes whose values are all finite.
    use rotorfault::fuselage::punch::{PunchMode, parse, write};
    let modes: Vec<PunchMode> = (1..=2)
        .map(|mode| PunchMode {
            mode,
            eigenvalue: 1.5e3 * mode as f64,
            grids: [(100u64, 0.3), (201, -0.7), (9001, 1e-4)]
                .into_iter()
                .map(|(id, v)| (id, [v, -v, 2.0 * v, 0.1 * v, 0.0, -1e-3]))
                .collect(),
        })
        .collect();
    let seed = Arc::new(write(&modes, "fuzz"));
    let c = fuzz("punch", 800, mutated(1), move |(_, m)| {
        let text = String::from_utf8_lossy(&apply(seed.as_bytes(), &m)).into_owned();
        match parse(&text, Path::new("f.pch")) {
            Ok(ms) => {
                for md in &ms {
                    assert!(md.eigenvalue.is_finite() && md.frequency_hz().is_finite());
                    assert!(md.grids.values().flatten().all(|v| v.is_finite()));
                }
                Depth::Answered
            }
            Err(e) => {
                assert!(e.to_string().starts_with("f.pch:"), "{e}");
                assert!(e.line().is_some_and(|l| l >= 1));
                Depth::Refused
            }
        }
    });
    assert!(c[0] > 0 && c[2] > 0, "{c:?}");
}

#[test]
fn fuselage_files() {
    // A mode table a mutation names is looked up beside the file: the temporary directory
    // holds nothing.
    let c = fuzz("fuselage", 1500, mutated(1), |(_, m)| {
        let text = String::from_utf8_lossy(&apply(&tomls("fuselage")[0].1, &m)).into_owned();
        let dir = tempfile::tempdir().unwrap();
        match rotorfault::fuselage::file::parse_str(&dir.path().join("f.toml"), &text) {
            Ok(_) => Depth::Answered,
            Err(_) => Depth::Refused,
        }
    });
    assert!(c[2] > 0);
}

#[test]
fn campaign_files() {
    // An error or a campaign within the planner's case limit; a rotor or fuselage file a
    // mutation names is looked up beside the campaign (in an empty directory).
    let n = tomls("campaign").len();
    let c = fuzz("campaign", 600, mutated(n), |(k, m)| {
        let (path, seed) = &tomls("campaign")[k];
        let text = String::from_utf8_lossy(&apply(seed, &m)).into_owned();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join(path.file_name().unwrap());
        match rotorfault::campaign::parse_str(&file, &text) {
            Ok(c) => {
                assert!(c.case_count() <= rotorfault::campaign::file::MAX_CASES);
                Depth::Answered
            }
            Err(_) => Depth::Refused,
        }
    });
    assert!(c[2] > 0);
}

#[test]
fn thresholds_files() {
    // An error, or thresholds with which a record's answer is finite.
    let seed = read("src/classify/table4.toml");
    let c = fuzz("thresholds", 2000, mutated(1), move |(_, m)| {
        let text = String::from_utf8_lossy(&apply(&seed, &m)).into_owned();
        let Ok(t) = Thresholds::parse_str(Path::new("t.toml"), &text) else {
            return Depth::Refused;
        };
        let rec = record::parse_json(Path::new("r.json"), REDUCED_JSON.as_bytes()).unwrap();
        carry_on(&rec, &index().0, &t)
    });
    assert!(c[2] > 0);
}

#[test]
fn reduced_records() {
    // CSV and JSON: parsed, checked against the smoke index and diagnosed; never a non-finite
    // answer.
    let c = fuzz("reduced records", 10000, mutated(2), |(k, m)| {
        let (name, seed) = [("r.csv", REDUCED_CSV), ("r.json", REDUCED_JSON)][k];
        let bytes = apply(seed.as_bytes(), &m);
        match record::parse(Path::new(name), &bytes) {
            Ok(rec) => carry_on(&rec, &index().0, Thresholds::table4()),
            Err(_) => Depth::Refused,
        }
    });
    assert!(c[2] > 0);
}

/// Clock-angle text: digits, colons, dots, signs, spaces and a letter or two, around the
/// `h:mm` and decimal forms.
fn clock_text() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..40, 0u32..120, 1usize..4).prop_map(|(h, m, w)| format!("{h}:{m:0w$}")),
        "[0-9:. +\\-eEa-z]{0,8}",
        any::<String>(),
        (0.0f64..13.0).prop_map(|h| format!("{h}")),
    ]
}

#[test]
fn clock_angles_never_panic_and_read_what_they_say() {
    // Any text: an error or hours in [0, 12); h:mm and hours round-trip to the minute.
    fuzz(
        "clock angles",
        4000,
        clock_text(),
        |s| match record::parse_clock(&s) {
            Ok(h) => {
                assert!((0.0..12.0).contains(&h), "{s:?}: {h}");
                let back = record::parse_clock(&record::show_clock(h)).unwrap();
                let d = (back - h).rem_euclid(12.0);
                assert!(
                    d.min(12.0 - d) <= 0.5 / 60.0 + 1e-12,
                    "{s:?}: {h} -> {back}"
                );
                Depth::Answered
            }
            Err(e) => {
                assert!(e.contains(&format!("{s:?}")), "{s:?}: {e}");
                Depth::Refused
            }
        },
    );
}

/// A preamble line: a record key (or another word), `:` or `=`, and a value of the kinds the
/// keys take (numbers, clock angles, dates, channel maps, regimes) or any text.
fn preamble_line() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        4 => prop::sample::select(&record::SETTING_KEYS[..]).prop_map(str::to_string),
        1 => "[A-Za-z_ ]{1,12}",
    ];
    let value = prop_oneof![
        prop::sample::select(&EXTREMES[..]).prop_map(str::to_string),
        clock_text(),
        "(19|20|29)[0-9]{2}-[0-1][0-9]-[0-3][0-9]([T ][0-2][0-9]:[0-5][0-9])?",
        "[A-Ba-b+\\-]{1,3}=[a-z_]{1,16}(, ?[AB]=[a-z_]{0,16}){0,3}",
        prop::sample::select(
            &[
                "hover", "ground", "80 kt", "vh", "ccw", "CW", "sh60", "s76", "x"
            ][..]
        )
        .prop_map(str::to_string),
        any::<String>().prop_map(|s| s.replace(['\n', '\r'], " ")),
    ];
    (key, prop::sample::select(&[":", "=", " : "][..]), value)
        .prop_map(|(k, sep, v)| format!("# {k}{sep}{v}"))
}

const PREAMBLE_BODY: &str = "\
regime,type,sensor,harmonic,magnitude_in_s,phase_clock,blade,flap_mm,lag_in
hover,vibration,A,1,0.35,2:30,,,
hover,vibration,B,1,0.3,3:15,,,
hover,track,,,,,2,6.4,
80kt,track,,,,,1,-3,0.1
";

#[test]
fn preamble_lines_never_panic_and_their_errors_name_the_line_and_key() {
    // Up to six preamble lines before a valid body: a record, or an error naming the file and
    // a line of the record.
    let c = fuzz(
        "preamble lines",
        3000,
        prop::collection::vec(preamble_line(), 0..6),
        |lines| {
            let text = format!("{}\n{PREAMBLE_BODY}", lines.join("\n"));
            match record::parse(Path::new("p.csv"), text.as_bytes()) {
                Ok(rec) => carry_on(&rec, &index().0, Thresholds::table4()),
                Err(e) => {
                    let e = e.to_string();
                    assert!(e.starts_with("p.csv"), "{e}");
                    Depth::Refused
                }
            }
        },
    );
    assert!(c[0] > 0 && c[1] + c[2] > 0, "{c:?}");
    // A known key with a value none of them takes (but a tail number): an error at its line,
    // naming the key.
    let keys: Vec<&str> = record::SETTING_KEYS
        .iter()
        .copied()
        .filter(|k| *k != "tail_number")
        .collect();
    fuzz(
        "a bad preamble value",
        1000,
        (prop::sample::select(keys), 0usize..4, "[^\n\r]{0,6}"),
        |(key, comments, junk)| {
            let pre: String = (0..comments).map(|i| format!("# comment {i}\n")).collect();
            let text = format!("{pre}# {key}: \u{a7}{junk}\n{PREAMBLE_BODY}");
            let e = record::parse(Path::new("p.csv"), text.as_bytes())
                .unwrap_err()
                .to_string();
            let at = format!("p.csv:{}: {key}", comments + 1);
            assert!(e.starts_with(&at), "{text}: {e}");
            Depth::Refused
        },
    );
}

#[test]
fn the_example_records_mutated() {
    // The shipped hand-written records (JSON and CSV with a preamble) and the raw one (with
    // its preamble, through the reading a diagnosis does): parsed, fitted, diagnosed; never a
    // panic or a non-finite answer.
    let seeds: Vec<(&str, Vec<u8>)> = [
        ("r.json", "sh60_hand_written.json"),
        ("r.csv", "sh60_hand_written.csv"),
        ("raw.csv", "sh60_raw_hover.csv"),
    ]
    .iter()
    .map(|(n, f)| (*n, read(&format!("examples/records/{f}"))))
    .collect();
    let seeds = Arc::new(seeds);
    let n = seeds.len();
    let c = fuzz("example records", 1500, mutated(n), move |(k, m)| {
        let (name, seed) = &seeds[k];
        let bytes = apply(seed, &m);
        let regime = rotorfault::diagnose::measured::RawRegime::default();
        match rotorfault::diagnose::measured::parse(Path::new(name), &bytes, &regime) {
            Ok(measured) => {
                if let Some(x) = &measured.reduction {
                    for ch in &x.channels {
                        assert!((0.0..=1.0).contains(&ch.sync_fraction), "{ch:?}");
                    }
                }
                match measured.fit_to(&index().0) {
                    Ok(rec) => carry_on(&rec, &index().0, Thresholds::table4()),
                    Err(_) => Depth::Parsed,
                }
            }
            Err(_) => Depth::Refused,
        }
    });
    assert!(c[1] + c[2] > 0, "{c:?}");
}

/// Single bytes of the Parquet seeds' footers that the `parquet` crate met with a panic (an
/// assertion on a negative column length, an `expect` on a dictionary decoder), found by
/// setting every footer byte to every value: errors now, as any unreadable file.
#[test]
fn parquet_footers_the_decoder_panicked_on_are_errors() {
    for (seed, from_end, value, why) in [
        // A negative column length: refused by the footer check before the decoder asserts.
        ("lz4.parquet", 794, 233, "spans bytes"),
        // A dictionary page the footer does not announce: the decoder's panic, caught.
        (
            "snappy.parquet",
            895,
            147,
            "Decoder for dict should have been set",
        ),
    ] {
        let mut b = raw_seeds().iter().find(|s| s.0 == seed).unwrap().1.clone();
        let at = b.len() - from_end;
        b[at] = value;
        let e = rotorfault::diagnose::raw::parse(Path::new(seed), &b).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("not a readable Parquet file") && e.contains(why),
            "{e}"
        );
    }
}

/// A raw record's bytes parsed, reduced, checked and diagnosed against the smoke index.
fn raw_case(file: &Path, bytes: &[u8]) -> Depth {
    let Ok(raw) = rotorfault::diagnose::raw::parse(file, bytes) else {
        return Depth::Refused;
    };
    let Ok(mut g) = rotorfault::diagnose::raw::reduce(file, &raw, 80.0, 0.0, 8) else {
        return Depth::Parsed;
    };
    for v in &g.vibration {
        assert!(
            v.magnitude_in_s.is_finite() && v.phase_deg.is_finite(),
            "{v:?}"
        );
    }
    let ix = &index().0;
    g.vibration.retain(|v| {
        ix.vib_keys
            .iter()
            .any(|k| k.0 == v.sensor && k.1 == v.harmonic)
    });
    if record::check_regime(file, &g).is_err() {
        return Depth::Parsed;
    }
    carry_on(
        &Record {
            regimes: vec![g],
            ..Record::default()
        },
        ix,
        Thresholds::table4(),
    )
}

#[test]
fn raw_records() {
    // CSV, Parquet of several codecs and UFF58 ASCII and binary: parsed, reduced, checked and
    // diagnosed; never a non-finite answer.
    let c = fuzz("raw records", 7500, mutated(raw_seeds().len()), |(k, m)| {
        let (name, seed) = &raw_seeds()[k];
        raw_case(Path::new(name), &apply(seed, &m))
    });
    assert!(c[2] > 0);
}

/// The first `lines` lines of `b` (with their ends).
fn head(b: &[u8], lines: usize) -> Vec<u8> {
    let end = b
        .iter()
        .enumerate()
        .filter(|c| *c.1 == b'\n')
        .nth(lines - 1)
        .map_or(b.len(), |(i, _)| i + 1);
    b[..end].to_vec()
}

#[test]
fn uff58_headers_followed_by_arbitrary_bytes() {
    // Valid UFF58 headers (ASCII and 58b, a whole first dataset or only its 13 header lines)
    // followed by arbitrary bytes, or by text made of what numbers are made of: never a panic
    // or a hang, whatever the counts say.
    let seeds: Vec<Vec<u8>> = ["raw.uff", "raw_b.uff"]
        .iter()
        .flat_map(|n| {
            let b = &raw_seeds().iter().find(|s| s.0 == *n).unwrap().1;
            let text = String::from_utf8_lossy(b);
            let first = text.find("    -1\n    -1\n").map_or(b.len(), |i| i + 7);
            [head(b, 13), head(b, 2), b[..first].to_vec()]
        })
        .collect();
    let tail = prop_oneof![
        prop::collection::vec(any::<u8>(), 0..2000),
        "[0-9eEdD+. \n-]{0,2000}".prop_map(String::into_bytes),
        "( *-?[0-9]\\.[0-9]{11}E[-+][0-9]{2}){0,40}\n( *-1\n)?".prop_map(String::into_bytes),
    ];
    let n = seeds.len();
    let c = fuzz("uff58 tails", 3000, (0..n, tail), move |(k, t)| {
        let mut bytes = seeds[k].clone();
        bytes.extend_from_slice(&t);
        raw_case(Path::new("tail.uff"), &bytes)
    });
    assert!(c.iter().sum::<usize>() > 0);
}

/// The index checksum (word-wise FNV-1a, as `diagnose::index` computes it), to re-stamp a
/// mutated index so that the decoder and the field checks behind the checksum are reached.
fn restamp(b: &mut Vec<u8>) {
    if b.len() < 8 {
        return;
    }
    let n = b.len() - 8;
    let body = &b[..n];
    let p = 0x0000_0100_0000_01b3u64;
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut chunks = body.chunks_exact(8);
    for c in &mut chunks {
        h = (h ^ u64::from_le_bytes(c.try_into().unwrap())).wrapping_mul(p);
    }
    let mut a = [0u8; 8];
    a[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
    h = (h ^ u64::from_le_bytes(a)).wrapping_mul(p);
    h = (h ^ n as u64).wrapping_mul(p);
    b.truncate(n);
    b.extend_from_slice(&h.to_le_bytes());
}

#[test]
fn the_restamped_seed_index_decodes() {
    // The test's checksum is the library's: re-stamping the genuine index changes nothing.
    let mut b = index().1.clone();
    restamp(&mut b);
    assert_eq!(b, index().1);
    assert!(SignatureIndex::from_bytes(&b).is_ok());
}

#[test]
fn signature_indexes() {
    // Damaged bytes are refused; damaged and re-stamped ones (a valid checksum) decode only to
    // an index whose fields pass the checks, and a record's answer against it is finite.
    let c = fuzz("signature index", 8000, mutated(2), |(k, m)| {
        let mut bytes = apply(&index().1, &m);
        if k == 1 {
            restamp(&mut bytes);
        }
        let Ok((ix, _, _)) = SignatureIndex::from_bytes(&bytes) else {
            return Depth::Refused;
        };
        assert!(ix.validate().is_ok());
        let rec = record::parse_json(Path::new("r.json"), REDUCED_JSON.as_bytes()).unwrap();
        carry_on(&rec, &ix, Thresholds::table4())
    });
    assert!(c[2] > 0);
}

/// The metadata of an index's entries (what the dataset checks; the changes are not).
fn described(ix: &SignatureIndex) -> String {
    let e: Vec<_> = ix
        .entries
        .iter()
        .map(|e| {
            (
                &e.fault_name,
                &e.fault_kind,
                &e.blades,
                e.severity.to_bits(),
                &e.unit,
                e.speed_kt.to_bits(),
                e.draw,
            )
        })
        .collect();
    format!("{} {:?} {e:?}", ix.nb, ix.vib_keys)
}

#[test]
fn crafted_index_files() {
    // A crafted index file (mutated, re-stamped with the dataset's fingerprint and a valid
    // checksum) in a dataset: what `load_index` answers describes the dataset (its entries,
    // blades, kinds and sensors are the dataset's; only the stored changes are not re-derived).
    use rotorfault::diagnose::store::{INDEX_FILE, load_index};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("smoke");
    crate::util::copy_tree(smoke(), &dir);
    let _ = std::fs::remove_file(dir.join(INDEX_FILE));
    let (ix, _) = load_index(&dir).unwrap();
    let good = std::fs::read(dir.join(INDEX_FILE)).unwrap();
    let want = described(&ix);
    let strategy = mutations();
    fuzz("crafted index file", 200, strategy, move |m| {
        let mut bytes = apply(&good, &m);
        restamp(&mut bytes);
        std::fs::write(dir.join(INDEX_FILE), &bytes).unwrap();
        let (ix, how) = load_index(&dir).unwrap();
        assert_eq!(described(&ix), want);
        match how {
            rotorfault::diagnose::store::Provenance::Cached(_) => Depth::Answered,
            _ => Depth::Refused,
        }
    });
}

/// Every number in a JSON answer is a number (serde writes NaN and infinities as null).
fn json_numbers_finite(v: &serde_json::Value, path: &str) {
    use serde_json::Value;
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                // calibration_temperature is null when the database is not calibrated.
                if x.is_null()
                    && !matches!(
                        k.as_str(),
                        "calibration_temperature"
                            | "combination"
                            | "primary"
                            | "track_and_balance"
                            | "weight_lb"
                    )
                {
                    panic!("{path}.{k} is null (a NaN or infinity?)");
                }
                json_numbers_finite(x, &format!("{path}.{k}"));
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                json_numbers_finite(x, &format!("{path}[{i}]"));
            }
        }
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{path}"),
        _ => {}
    }
}

#[test]
fn diagnose_on_mutated_records() {
    // The command line on mutated records (reduced and raw): exit 0 with finite numbers only,
    // or exit 2 with a message; never a panic (101) or an I/O code.
    let n = 2 + raw_seeds().len();
    let c = fuzz("diagnose command", 40, mutated(n), |(k, m)| {
        let (name, seed): (String, Vec<u8>) = match k {
            0 => ("r.csv".into(), REDUCED_CSV.as_bytes().to_vec()),
            1 => ("r.json".into(), REDUCED_JSON.as_bytes().to_vec()),
            k => raw_seeds()[k - 2].clone(),
        };
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join(name);
        std::fs::write(&f, apply(&seed, &m)).unwrap();
        let (code, out, err) = crate::util::rf(&[
            "diagnose",
            f.to_str().unwrap(),
            "--db",
            smoke().to_str().unwrap(),
            "--speed-kt",
            "80",
            "--format",
            "json",
        ]);
        match code {
            Some(0) => {
                let v: serde_json::Value = serde_json::from_str(&out).unwrap();
                json_numbers_finite(&v, "");
                Depth::Answered
            }
            Some(2) => {
                assert!(err.starts_with("error: "), "{err}");
                Depth::Refused
            }
            c => panic!("exit {c:?}: {err}"),
        }
    });
    assert!(c.iter().sum::<usize>() > 0);
}
