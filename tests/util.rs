//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rotorfault::rotor::Blade;
use rotorfault::structure::{BladeModes, ModeOptions, blade_modes};

/// Modes with `elements` elements at `omega`, zero collective.
pub fn modes(blade: &Blade, omega: f64, elements: usize, count: usize) -> BladeModes {
    blade_modes(
        blade,
        &ModeOptions::at(omega).elements(elements).count(count),
    )
    .expect("modes")
}

/// Frequencies (rad/s) of the modes of one kind, lowest first.
pub fn of_kind(m: &BladeModes, kind: rotorfault::structure::ModeKind) -> Vec<f64> {
    m.modes
        .iter()
        .filter(|x| x.kind == kind)
        .map(|x| x.omega_rad_s)
        .collect()
}

/// Relative error.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Runs the real binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotorfault"))
        .args(args)
        .output()
        .expect("run rotorfault")
}

/// `rotorfault ARGS` with `input` on its standard input.
pub fn run_stdin(args: &[&str], input: &[u8]) -> Output {
    use std::io::Write as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_rotorfault"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run rotorfault");
    // A command that fails before reading its input closes the pipe: not the test's error.
    let _ = child.stdin.take().expect("stdin").write_all(input);
    child.wait_with_output().expect("rotorfault's output")
}

/// A fresh temporary directory.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

/// Copies the directory `from` into `to`, subdirectories too (files keep their bytes;
/// modification times are new).
pub fn copy_tree(from: &Path, to: &Path) {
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

/// Path of a file inside the repository.
pub fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The real binary's exit code, stdout and stderr.
pub fn rf(args: &[&str]) -> (Option<i32>, String, String) {
    let out = run(args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `rotorfault run CAMPAIGN --out OUT --progress none EXTRA...`.
pub fn run_campaign(
    campaign: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> (Option<i32>, String, String) {
    let mut args = vec![
        "run",
        campaign.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--progress",
        "none",
    ];
    args.extend_from_slice(extra);
    rf(&args)
}

/// [`run_campaign`] that must succeed; returns OUT/NAME.
pub fn run_campaign_ok(campaign: &std::path::Path, out: &std::path::Path, name: &str) -> PathBuf {
    let (code, _, err) = run_campaign(campaign, out, &[]);
    assert_eq!(code, Some(0), "{err}");
    out.join(name)
}

/// A shipped campaign file.
pub fn shipped_campaign(file: &str) -> PathBuf {
    repo(&format!("campaigns/{file}"))
}

/// First mass moment int m r dr (kg m) of `blade`'s distributed mass between radii r1 and r2
/// (m), by the trapezoidal rule on its own interpolation of the section table (10,000 panels:
/// exact to 1e-8 for the piecewise-linear table).
pub fn first_mass_moment(blade: &Blade, r1: f64, r2: f64) -> f64 {
    let n = 10_000;
    let h = (r2 - r1) / n as f64;
    (0..=n)
        .map(|i| {
            let r = r1 + h * i as f64;
            let w = if i == 0 || i == n { 0.5 } else { 1.0 };
            w * blade.at(r).mass_kg_per_m * r
        })
        .sum::<f64>()
        * h
}

/// The centrifugal estimate of a mass fault's 1/rev in-plane hub force, lb: the change of
/// the blade's first mass moment times Omega^2 (a radial force turning with the blade).
pub fn centrifugal_lb(rotor: &rotorfault::rotor::Rotor, fraction: f64, r1: f64, r2: f64) -> f64 {
    fraction * first_mass_moment(&rotor.blades[0], r1, r2) * rotor.omega_rad_s.powi(2)
        / rotorfault::units::N_PER_LBF
}

/// A simulated regime as a reduced record's JSON regime: 1/rev at the seats, every blade's track.
pub fn regime_json(g: &rotorfault::diagnose::record::Regime) -> serde_json::Value {
    use serde_json::json;
    let vibration: Vec<serde_json::Value> = (g.vibration.iter())
        .map(|v| json!({"sensor": v.sensor, "harmonic": v.harmonic, "magnitude_in_s": v.magnitude_in_s, "phase_deg": v.phase_deg}))
        .collect();
    let track: Vec<serde_json::Value> = (g.track.iter())
        .map(|t| json!({"blade": t.blade, "flap_in": t.flap_in, "lag_in": t.lag_in}))
        .collect();
    json!({"speed_kt": g.speed_kt, "vibration": vibration, "track": track})
}

/// `diagnose RECORD --db DB --format json`, which must succeed: its JSON.
pub fn diagnose_json(record: &Path, db: &Path) -> serde_json::Value {
    let out = run(&[
        "diagnose",
        record.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    serde_json::from_slice(&out.stdout).unwrap()
}
