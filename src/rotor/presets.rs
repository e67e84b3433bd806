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

/// The SH-60 preset's text with its SC1095 polar replaced by the shipped SC1095 C81 table
/// (`[[airfoil]] c81 = "sc1095"`): the preset with the table's drag rise and stall.
pub fn sh60_text_with_c81() -> String {
    let a = SH60_TOML
        .find("\n[[airfoil]]")
        .expect("the preset has an airfoil")
        + 1;
    let b = SH60_TOML
        .find("\n[[blade]]")
        .expect("the preset has a blade")
        + 1;
    format!(
        "{}[[airfoil]]\nname = \"SC1095\"\nc81 = \"sc1095\"\n\n{}",
        &SH60_TOML[..a],
        &SH60_TOML[b..]
    )
}

/// [`sh60_text_with_c81`] parsed.
pub fn sh60_with_c81() -> Result<Rotor, InputError> {
    parse_str(
        Path::new("<preset sh60 with c81 = \"sc1095\">"),
        &sh60_text_with_c81(),
    )
}

/// The SH-60 rotor with the SC1095 table ([`sh60_with_c81`]) on GenHel's UH-60A airframe
/// (`crate::airframe`, shipped `uh60a`) with the CG at fuselage station `cg_fs_in` and
/// waterline `cg_wl_in` (inches, the UH-60A's stations: hub at FS 341.2, WL 315.0) and, if
/// given, the stabilator held at `stabilator_deg` instead of its schedule; no flat-plate area
/// beyond the airframe's components.
pub fn sh60_on_uh60a_airframe(
    cg_fs_in: f64,
    cg_wl_in: f64,
    stabilator_deg: Option<f64>,
) -> Result<Rotor, InputError> {
    use crate::units::M_PER_IN;
    let mut rotor = sh60_with_c81()?;
    let mut af = crate::airframe::file::load_shipped("uh60a").expect("shipped")?;
    let cg = af.to_shaft([
        (cg_fs_in - 341.2) * M_PER_IN,
        0.0,
        (cg_wl_in - 315.0) * M_PER_IN,
    ]);
    if let (Some(d), Some(h)) = (stabilator_deg, af.stabilator.as_mut()) {
        h.incidence_deg = crate::airframe::Curve::constant(d);
    }
    if let Some(h) = rotor.helicopter.as_mut() {
        h.cg_m = cg;
        h.flat_plate_area_m2 = 0.0;
        h.airframe = Some(af);
    }
    Ok(rotor)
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
