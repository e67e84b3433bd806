//! Seed 000 Table 4 as configuration: the shipped `table4.toml`, or a user's file with the same
//! keys. Every classified quantity names the [`Measure`] whose thresholds applied.

use std::path::Path;
use std::sync::OnceLock;

use serde::Deserialize;

use super::{Class, Measure};
use crate::input::{Checker, InputError, KeyPath, TomlSource};

/// The shipped thresholds (seed 000 Table 4).
pub const TABLE4_TOML: &str = include_str!("table4.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPair {
    moderate: f64,
    significant: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    tip_displacement_in: RawPair,
    tip_torsion_deg: RawPair,
    force_lb: RawPair,
    moment_lb_in: RawPair,
    phase_deg: RawPair,
    station_velocity_in_s: RawPair,
}

/// Threshold pairs (moderate from, significant above) per measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    pairs: [(f64, f64); 6],
}

fn slot(m: Measure) -> usize {
    match m {
        Measure::TipDisplacementIn => 0,
        Measure::TipTorsionDeg => 1,
        Measure::ForceLb => 2,
        Measure::MomentLbIn => 3,
        Measure::PhaseDeg => 4,
        Measure::StationVelocityInS => 5,
    }
}

impl Thresholds {
    /// The shipped Table 4 (parsed once).
    pub fn table4() -> &'static Thresholds {
        static T: OnceLock<Thresholds> = OnceLock::new();
        T.get_or_init(|| {
            parse(&TomlSource::from_text(
                Path::new("<table4.toml>"),
                TABLE4_TOML.to_string(),
            ))
            .expect("the shipped table4.toml is valid (tested)")
        })
    }

    /// Reads a user's thresholds file.
    pub fn load(path: &Path) -> Result<Thresholds, InputError> {
        parse(&TomlSource::read(path)?)
    }

    /// Validates thresholds text; `file` names it in errors.
    pub fn parse_str(file: &Path, text: &str) -> Result<Thresholds, InputError> {
        parse(&TomlSource::from_text(file, text.to_string()))
    }

    /// (moderate from, significant above) for a measure.
    pub fn pair(&self, m: Measure) -> (f64, f64) {
        self.pairs[slot(m)]
    }

    /// The class of a change of size `value` (its absolute value counts).
    pub fn classify(&self, m: Measure, value: f64) -> Class {
        let (lo, hi) = self.pair(m);
        let v = value.abs();
        if v > hi || (m == Measure::PhaseDeg && v >= hi) {
            Class::Significant
        } else if v >= lo {
            Class::Moderate
        } else {
            Class::Negligible
        }
    }
}

/// Smallest and largest threshold accepted, in each measure's unit (in, deg, lb, lb in, in/s):
/// a millionth of an inch or a degree is below what any instrument resolves, and a million is
/// beyond any change a rotor shows; outside them the scaled features lose their precision or
/// overflow (a threshold of 1e-300 made every distance infinite).
const MIN: f64 = 1e-6;
const MAX: f64 = 1e6;

fn parse(src: &TomlSource) -> Result<Thresholds, InputError> {
    let raw: RawFile = src.deserialize()?;
    let c = Checker { src };
    let mut pairs = [(0.0, 0.0); 6];
    let items = [
        ("tip_displacement_in", &raw.tip_displacement_in),
        ("tip_torsion_deg", &raw.tip_torsion_deg),
        ("force_lb", &raw.force_lb),
        ("moment_lb_in", &raw.moment_lb_in),
        ("phase_deg", &raw.phase_deg),
        ("station_velocity_in_s", &raw.station_velocity_in_s),
    ];
    for (i, (key, p)) in items.iter().enumerate() {
        let k = KeyPath::root().key(key);
        let lo = c.in_range(&k.key("moderate"), p.moderate, MIN, MAX)?;
        let hi = c.in_range(&k.key("significant"), p.significant, MIN, MAX)?;
        if hi < lo {
            return Err(src.error(
                &k.key("significant"),
                format!("must not be below moderate ({lo}), got {hi}"),
            ));
        }
        pairs[i] = (lo, hi);
    }
    Ok(Thresholds { pairs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_file_is_table4() {
        let t = Thresholds::table4();
        assert_eq!(t.pair(Measure::ForceLb), (170.0, 340.0));
        assert_eq!(t.pair(Measure::MomentLbIn), (2500.0, 5000.0));
        assert_eq!(t.pair(Measure::TipDisplacementIn), (0.25, 0.5));
        assert_eq!(t.classify(Measure::ForceLb, 169.9), Class::Negligible);
        assert_eq!(t.classify(Measure::ForceLb, -341.0), Class::Significant);
    }

    #[test]
    fn a_user_file_overrides_and_is_checked() {
        let bad = TABLE4_TOML.replace("significant = 340.0", "significant = 100.0");
        let e = parse(&TomlSource::from_text(Path::new("t.toml"), bad)).unwrap_err();
        assert!(e.to_string().contains("force_lb.significant"), "{e}");
        let other = TABLE4_TOML.replace("moderate = 170.0", "moderate = 100.0");
        let t = parse(&TomlSource::from_text(Path::new("t.toml"), other)).unwrap();
        assert_eq!(t.classify(Measure::ForceLb, 150.0), Class::Moderate);
    }
}
