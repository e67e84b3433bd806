//! Shipped rotor presets. Each is a rotor file (see [`super::file`]) compiled into the binary,
//! with comments that give every number's source and the calibration's provenance.

use std::path::Path;

use super::Rotor;
use super::file::parse_str;
use crate::input::InputError;

/// SH-60-like rotor (seed 000 Table 3 calibration of the UH-60A property set).
pub const SH60_TOML: &str = include_str!("presets/sh60.toml");
/// S-76-like rotor (seed 002 Table 1).
pub const S76_TOML: &str = include_str!("presets/s76.toml");

/// Names of the shipped presets.
pub const NAMES: [&str; 2] = ["sh60", "s76"];

/// The text of a preset by name.
pub fn text(name: &str) -> Option<&'static str> {
    match name {
        "sh60" => Some(SH60_TOML),
        "s76" => Some(S76_TOML),
        _ => None,
    }
}

/// Loads a preset by name.
pub fn load(name: &str) -> Option<Result<Rotor, InputError>> {
    text(name).map(|t| parse_str(Path::new(&format!("<preset {name}>")), t))
}

/// A preset name or a rotor file path.
pub fn load_spec(spec: &str) -> Result<Rotor, InputError> {
    match load(spec) {
        Some(r) => r,
        None => super::file::load(Path::new(spec)),
    }
}
