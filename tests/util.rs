//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

use rotorfault::rotor::{Blade, Root, RootKind, Section};
use rotorfault::structure::{BeamOptions, BladeModes, ModeOptions, blade_modes};

/// A uniform blade from `start` to `tip` with unit chord and the given properties.
/// `ei_lag` defaults to `ei` when None.
pub fn uniform_blade(
    kind: RootKind,
    start: f64,
    tip: f64,
    m: f64,
    ei: f64,
    ei_lag: Option<f64>,
    gj: f64,
) -> Blade {
    let sec = |r: f64| Section {
        r_m: r,
        mass_kg_per_m: m,
        ei_flap_n_m2: ei,
        ei_lag_n_m2: ei_lag.unwrap_or(ei),
        gj_n_m2: gj,
        polar_inertia_kg_m: 1.0,
        cg_offset_m: 0.0,
        ac_offset_m: 0.0,
        chord_m: 0.1,
        twist_rad: 0.0,
        airfoil: 0,
    };
    Blade {
        sections: vec![sec(start), sec(tip)],
        point_masses: vec![],
        root: Root {
            kind,
            flap_hinge_m: start,
            lag_hinge_m: start,
            flap_spring_n_m_per_rad: 0.0,
            lag_spring_n_m_per_rad: 0.0,
            precone_rad: 0.0,
            lag_damper_n_s_per_m: 0.0,
            lag_damper_arm_m: 0.0,
            pitch_link_stiffness_n_per_m: 0.0,
            pitch_horn_arm_m: 0.0,
            delta3_rad: 0.0,
        },
    }
}

/// Modes with `elements` elements at `omega`, zero collective.
pub fn modes(blade: &Blade, omega: f64, elements: usize, count: usize) -> BladeModes {
    blade_modes(
        blade,
        &ModeOptions {
            beam: BeamOptions {
                elements,
                omega_rad_s: omega,
                collective_rad: 0.0,
            },
            count,
        },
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
