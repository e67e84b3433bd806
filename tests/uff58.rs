//! UFF58 records (issue 17 item 6): a simulated flight's raw record written as UFF58, ASCII and
//! binary, is diagnosed as its CSV is; `rotorfault convert` round-trips between CSV, Parquet
//! and UFF58; bad files and impossible conversions are clear errors (exit 2) that write nothing.

use std::path::Path;

use rotorfault::diagnose::raw::{self, Raw, Reference, Synthesis, synthesize};
use rotorfault::diagnose::uff58::{self, Encoding};
use rotorfault::harmonics::Harmonic;
use serde_json::Value;

use crate::util::rf;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `diagnose PATH` against the shipped database at 40 kt, as JSON.
fn diagnosis(path: &Path) -> Value {
    let (code, out, err) = rf(&[
        "diagnose",
        s(path),
        "--db",
        s(crate::diagnose::db()),
        "--speed-kt",
        "40",
        "--format",
        "json",
    ]);
    assert_eq!(code, Some(0), "{}: {err}", path.display());
    serde_json::from_str(&out).unwrap()
}

#[test]
fn a_uff58_record_is_diagnosed_as_its_csv() {
    let raw = crate::diagnose::raw_of(&[("mass_imbalance:4.5lb", 2)], 40.0, 24, false);
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("flight.csv");
    let ascii = dir.path().join("flight.uff");
    let binary = dir.path().join("flight_b.unv");
    std::fs::write(&csv, raw.to_csv()).unwrap();
    std::fs::write(&ascii, uff58::write(&raw, Encoding::Ascii).unwrap()).unwrap();
    std::fs::write(&binary, uff58::write(&raw, Encoding::Binary).unwrap()).unwrap();
    let want = diagnosis(&csv);
    assert_eq!(want["hypotheses"][0]["fault_name"], "mass_imbalance");
    assert_eq!(want["hypotheses"][0]["blades"], serde_json::json!([2]));
    for f in [&ascii, &binary] {
        let got = diagnosis(f);
        assert_eq!(got["verdict"], want["verdict"], "{}", f.display());
        let (a, b) = (
            got["hypotheses"].as_array().unwrap(),
            want["hypotheses"].as_array().unwrap(),
        );
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x["fault_name"], y["fault_name"], "{got}");
            assert_eq!(x["blades"], y["blades"], "{got}");
            // The CSV prints accelerations to 1e-7 g (about 1e-5 of these signals), UFF58 ASCII
            // to 12 significant digits and 58b exactly: the same answer to 1e-4.
            for k in ["severity", "distance", "likelihood"] {
                let (p, q) = (x[k].as_f64().unwrap(), y[k].as_f64().unwrap());
                assert!((p - q).abs() <= 1e-4 * q.abs().max(1e-3), "{k}: {p} vs {q}");
            }
        }
    }
}

/// A record of two seats and a tach (or an azimuth channel) at 1,024 Hz, 6 revolutions.
fn record(azimuth: bool) -> Raw {
    let h = |n, c, s| Harmonic { n, cos: c, sin: s };
    synthesize(
        &[
            (
                "copilot_vertical".into(),
                vec![h(1, 0.02, 0.01), h(4, 0.05, -0.02)],
            ),
            ("pilot_vertical".into(), vec![h(1, -0.01, 0.02)]),
        ],
        27.0,
        &Synthesis {
            revolutions: 6,
            azimuth,
            ..Synthesis::default()
        },
        &mut rotorfault::hash::SplitMix64::new(11),
    )
}

/// `convert IN OUT EXTRA...`, which must succeed; returns its stdout.
fn convert(from: &Path, to: &Path, extra: &[&str]) -> String {
    let (code, out, err) = rf(&[&["convert", s(from), s(to)][..], extra].concat());
    assert_eq!(code, Some(0), "{err}");
    out
}

fn read(p: &Path) -> Raw {
    raw::parse(p, &std::fs::read(p).unwrap()).unwrap()
}

/// `a` and `b` within `tol` sample for sample (time, channels, reference).
fn close(a: &Raw, b: &Raw, time_tol: f64, tol: f64) {
    assert_eq!(a.time_s.len(), b.time_s.len());
    for (x, y) in a.time_s.iter().zip(&b.time_s) {
        assert!((x - y).abs() <= time_tol, "time {x} vs {y}");
    }
    assert_eq!(a.channels.len(), b.channels.len());
    let refs = |r: &Raw| match &r.reference {
        Reference::Tach(v) | Reference::AzimuthDeg(v) => v.clone(),
    };
    let series = a
        .channels
        .iter()
        .zip(&b.channels)
        .map(|((n, x), (m, y))| {
            assert_eq!(n, m);
            (x.clone(), y.clone())
        })
        .chain(std::iter::once((refs(a), refs(b))));
    for (x, y) in series {
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() <= tol * p.abs().max(1.0), "{p} vs {q}");
        }
    }
}

#[test]
fn convert_round_trips_between_csv_parquet_and_uff58() {
    for azimuth in [false, true] {
        let raw = record(azimuth);
        let dir = tempfile::tempdir().unwrap();
        let p = |n: &str| dir.path().join(n);
        std::fs::write(p("in.csv"), raw.to_csv()).unwrap();
        let csv = read(&p("in.csv"));
        // CSV -> UFF58 ASCII -> 58b -> Parquet -> 58b -> CSV.
        let out = convert(&p("in.csv"), &p("a.uff"), &[]);
        assert!(
            out.contains("a.uff: UFF58 ASCII, 2 channels (copilot_vertical, pilot_vertical)"),
            "{out}"
        );
        convert(&p("a.uff"), &p("b.uff"), &["--binary"]);
        convert(&p("b.uff"), &p("c.parquet"), &[]);
        convert(&p("c.parquet"), &p("d.UFF58"), &["--binary"]);
        convert(&p("d.UFF58"), &p("e.csv"), &[]);
        // 58b and Parquet are exact: the two binary files are the same bytes.
        let (b, d) = (
            std::fs::read(p("b.uff")).unwrap(),
            std::fs::read(p("d.UFF58")).unwrap(),
        );
        assert!(b == d, "58b -> Parquet -> 58b changed the file");
        assert_eq!(read(&p("b.uff")), read(&p("c.parquet")));
        // ASCII to 12 digits of the CSV's values; time from record 7 (the CSV's
        // times put on an even grid).
        close(&csv, &read(&p("a.uff")), 2e-6, 1e-11);
        assert_eq!(read(&p("a.uff")).channels, read(&p("b.uff")).channels);
        // Back to CSV: what the CSV printed, to its last digit.
        close(&csv, &read(&p("e.csv")), 2e-6, 1e-7);
        assert!(matches!(
            (read(&p("e.csv")).reference, azimuth),
            (Reference::AzimuthDeg(_), true) | (Reference::Tach(_), false)
        ));
        // Straight from the synthesized record: 58b holds every bit.
        std::fs::write(p("r.uff"), uff58::write(&raw, Encoding::Binary).unwrap()).unwrap();
        assert_eq!(read(&p("r.uff")), raw);
        // No staging file left beside the outputs.
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }
}

#[test]
fn bad_files_and_impossible_conversions_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let raw = record(false);
    std::fs::write(p("in.csv"), raw.to_csv()).unwrap();
    let fails = |args: &[&str], why: &str| {
        let (code, _, err) = rf(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(why), "{args:?}: {err}");
    };
    let (i, o) = (p("in.csv"), p("out.txt"));
    fails(&["convert", s(&i), s(&o)], "unknown output format");
    fails(
        &["convert", s(&i), s(&p("out.csv")), "--binary"],
        "--binary writes UFF58's binary form",
    );
    fails(
        &["convert", s(&i), s(&p("no/such/dir/out.uff"))],
        "cannot write",
    );
    std::fs::write(
        p("reduced.csv"),
        "speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n",
    )
    .unwrap();
    fails(
        &["convert", s(&p("reduced.csv")), s(&p("out.uff"))],
        "not a raw record",
    );
    // Uneven times cannot go to UFF58: refused, nothing written.
    let mut uneven = raw.clone();
    uneven.time_s[100] += 1e-4;
    std::fs::write(p("uneven.csv"), uneven.to_csv()).unwrap();
    fails(
        &["convert", s(&p("uneven.csv")), s(&p("out.uff"))],
        "time_s is not evenly spaced: sample 101",
    );
    assert!(!p("out.uff").exists());
    // A bad sample in a UFF58 file: the line, the channel and the sample, for convert and
    // diagnose alike; a truncated binary file: the byte offset.
    let ascii = String::from_utf8(uff58::write(&raw, Encoding::Ascii).unwrap()).unwrap();
    let mut lines: Vec<String> = ascii.lines().map(String::from).collect();
    lines[15] = format!("{:>20}{}", "NaN", &lines[15][20..]);
    std::fs::write(p("bad.uff"), lines.join("\n")).unwrap();
    let why = "bad.uff:16: copilot_vertical (dataset 58 no. 1), sample 9: value NaN is not a finite number";
    fails(&["convert", s(&p("bad.uff")), s(&p("out.csv"))], why);
    fails(
        &[
            "diagnose",
            s(&p("bad.uff")),
            "--db",
            s(crate::diagnose::db()),
            "--speed-kt",
            "40",
        ],
        why,
    );
    let binary = uff58::write(&raw, Encoding::Binary).unwrap();
    std::fs::write(p("cut.uff"), &binary[..binary.len() / 2]).unwrap();
    fails(
        &["convert", s(&p("cut.uff")), s(&p("out.csv"))],
        "truncated: the 58b header announces",
    );
    assert!(!p("out.csv").exists());
    // --help explains the formats and the naming.
    let (code, out, _) = rf(&["convert", "--help"]);
    assert_eq!(code, Some(0));
    for what in [
        "ID line 1",
        "tachometer",
        "m/s^2",
        "--binary",
        "12 significant digits",
    ] {
        assert!(out.contains(what), "{what}: {out}");
    }
}
