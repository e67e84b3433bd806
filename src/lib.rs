//! # rotorfault
//!
//! A seeded-fault aeroelastic rotor model and fault classifier for helicopter health and usage
//! monitoring (HUMS). Each blade is an elastic beam with its own properties, so one blade can
//! carry a fault; the model says what the fault does to the blade's modes, response, hub loads,
//! seat vibration and track.
//!
//! ```
//! use rotorfault::fault::{self, Fault};
//! use rotorfault::rotor::presets;
//! use rotorfault::structure::{ModeKind, ModeOptions, blade_modes};
//!
//! // The SH-60 preset with 2.74 % moisture absorbed by blade 1 (seed 000).
//! let rotor = presets::load("sh60").expect("a preset").expect("valid");
//! let fault: Fault = "moisture:2.74%".parse().expect("fault syntax");
//! let wet = fault::apply(&rotor, &[(fault, 1)]).expect("fault applies");
//! let dry = blade_modes(&rotor.blades[0], &ModeOptions::at(rotor.omega_rad_s)).unwrap();
//! let damp = blade_modes(&wet.blades[0], &ModeOptions::at(rotor.omega_rad_s)).unwrap();
//! assert_eq!(dry.modes[0].kind, ModeKind::Lag); // first lag, 0.271 /rev
//! assert!(damp.per_rev(2) < dry.per_rev(2)); // the heavier blade's second flap is lower
//! ```
//!
//! ## Conventions (documented once, used everywhere)
//!
//! - Rotation counter-clockwise seen from above. Azimuth psi = 0 with blade 1 over the tail;
//!   blade k (1-based) sits at psi_k = psi + 2 pi (k-1)/Nb.
//! - Hub fixed frame: x aft, y starboard, z up. Rotating blade frame: x outboard, y toward the
//!   leading edge (direction of rotation), z up. Lag displacement v is positive toward the
//!   leading edge (lead), flap w positive up, elastic twist phi positive nose up.
//! - Harmonics: X(psi) = X0 + sum_n (Xnc cos n psi + Xns sin n psi); magnitude =
//!   hypot(Xnc, Xns); phase = atan2(Xns, Xnc) in degrees, so X = A cos(n psi - phase).
//! - Units: SI inside the solver ([`units`]); names at every boundary carry their unit.
//!
//! ## Layout
//!
//! - [`rotor`]: blade sections, root hardware, rotor and helicopter; rotor files and presets.
//! - [`structure`]: rotating-beam finite elements and rotating modes; the presets' calibration.
//! - [`fault`]: the fault catalogue, parsed from `KIND:VALUE[UNIT]`, applied to a blade or a
//!   rotor.
//! - [`aero`]: airfoils, section loads (quasi-steady, indicial), inflow models, section devices.
//! - [`dynamics`]: the modal blade model, the harmonic-balance periodic solver, the
//!   time-marching reference.
//! - [`trim`], [`loads`]: trim iteration; force summation and hub loads.
//! - [`airframe`]: the airframe's aerodynamics in free-flight trim (fuselage, stabilator,
//!   tail rotor); airframe files and the shipped UH-60A.
//! - [`case`]: `run_case`, the one seam between the physics and what drives it.
//! - [`control`]: higher-harmonic control of the trailing-edge flap (the T-matrix
//!   minimum-vibration controller on trimmed cases).
//! - [`harmonics`], [`classify`]: harmonic analysis in the project's convention; Table 4.
//! - [`plot`]: small SVG plots (line plots, bar charts, clock charts, carpet maps, count
//!   matrices).
//! - [`report`]: the dataset report, one self-contained HTML page of figures and tables.
//! - [`input`]: TOML reading with file, line and key in every error.
//! - [`campaign`]: campaign files and the planner (cases with stable ids, shards).
//! - [`runner`]: the parallel campaign runner (rayon), resumable by whole files.
//! - [`dataset`]: the Parquet tables, their columns, layout, metadata and finalization.
//! - [`hash`]: stable hashes and seeded random draws.
//! - [`atomic`]: atomic file writes.
//! - [`cli`]: the command line, the only layer that prints.

// Index loops read like the formulas they implement in the numerical kernels.
#![allow(clippy::needless_range_loop)]

pub mod aero;
pub mod airframe;
pub(crate) mod arrow;
pub mod atomic;
pub mod campaign;
pub mod case;
pub mod classify;
pub mod cli;
pub mod control;
pub mod dataset;
pub mod diagnose;
pub mod dynamics;
pub mod fault;
pub mod fuselage;
pub mod harmonics;
pub mod hash;
pub mod input;
pub mod linalg;
pub mod loads;
pub mod plot;
pub mod report;
pub mod rotor;
pub mod runner;
pub mod structure;
pub mod track;
pub mod trim;
pub mod units;
