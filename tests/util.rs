//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::PathBuf;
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

/// A fresh temporary directory.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

/// Path of a file inside the repository.
pub fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Runs `rotorfault run CAMPAIGN --out OUT --progress none` with the real binary and panics
/// with its stderr if it fails; returns OUT/NAME.
pub fn run_campaign_ok(campaign: &std::path::Path, out: &std::path::Path, name: &str) -> PathBuf {
    let o = run(&[
        "run",
        campaign.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--progress",
        "none",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join(name)
}

/// A shipped campaign file.
pub fn shipped_campaign(file: &str) -> PathBuf {
    repo(&format!("campaigns/{file}"))
}
