//! Seed 000 Table 4: negligible / moderate / significant changes (US customary units).
//!
//! Tip flap and lag: < 0.25 / 0.25-0.5 / > 0.5 in; tip torsion: < 0.25 / 0.25-0.5 / > 0.5 deg;
//! hub forces: < 170 / 170-340 / > 340 lb; hub moments: < 2500 / 2500-5000 / > 5000 lb-in;
//! phase changes: < 10 deg negligible; the table's upper phase bounds are garbled in the text,
//! its prose calls about 30 deg moderate and 35-40 deg and more significant, so 10 / 35 here.
//! A phase change only counts where the quantity itself is not negligible (the seed: "if the
//! magnitude of a response quantity is negligible, then the phasing has no practical
//! importance"). The numbers live in `src/classify/table4.toml` (overridable: see
//! [`thresholds`]); [`Measure::classify`] uses the shipped file.
//!
//! One vocabulary for every layer that classifies: the [`quantity`] table (source, component,
//! unit, scale from SI, Table 4 measure) names what the dataset rows, `case` output and
//! signatures hold, and [`Thresholds::classify_change`] is the one classification of a
//! baseline-to-damaged change (magnitude and phase) that `case`, signatures and feature maps
//! use, under whatever thresholds are in force. Low in the dependency graph: it imports
//! nothing above [`crate::harmonics`] and [`crate::input`].

pub mod quantity;
pub mod thresholds;

pub use quantity::Quantity;
pub use thresholds::{TABLE4_TOML, Thresholds};

use crate::harmonics::Harmonic;
use crate::units::wrap_deg;

/// A Table 4 class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    Negligible,
    Moderate,
    Significant,
}

impl Class {
    pub fn as_str(self) -> &'static str {
        match self {
            Class::Negligible => "negligible",
            Class::Moderate => "moderate",
            Class::Significant => "significant",
        }
    }
    /// The seed's table notation: "o" moderate, "●" significant, "-" negligible.
    pub fn symbol(self) -> &'static str {
        match self {
            Class::Negligible => "-",
            Class::Moderate => "o",
            Class::Significant => "●",
        }
    }
}

/// Which threshold pair applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    TipDisplacementIn,
    TipTorsionDeg,
    ForceLb,
    MomentLbIn,
    PhaseDeg,
    /// Seat vibration velocity (no Table 4 entry; RT&B practice).
    StationVelocityInS,
}

impl Measure {
    /// (moderate from, significant above) of the shipped Table 4.
    pub fn thresholds(self) -> (f64, f64) {
        Thresholds::table4().pair(self)
    }
    /// The class under the shipped Table 4.
    pub fn classify(self, value: f64) -> Class {
        Thresholds::table4().classify(self, value)
    }
    /// The measure's name, as stated beside every classified quantity.
    pub fn name(self) -> &'static str {
        match self {
            Measure::TipDisplacementIn => "tip_displacement_in",
            Measure::TipTorsionDeg => "tip_torsion_deg",
            Measure::ForceLb => "force_lb",
            Measure::MomentLbIn => "moment_lb_in",
            Measure::PhaseDeg => "phase_deg",
            Measure::StationVelocityInS => "station_velocity_in_s",
        }
    }
}

/// The classes of one quantity's baseline-to-damaged change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Change {
    /// damaged - baseline (vector difference), scaled to the quantity's unit.
    pub change: Harmonic,
    /// Class of the magnitude of `change` (negligible where no measure applies).
    pub class: Class,
    /// Wrapped phase change, deg (0 for a steady value).
    pub phase_change_deg: f64,
    /// Class of the phase change: negligible unless the damaged and the baseline quantity are
    /// both not negligible (the phase of a vanishing harmonic means nothing).
    pub phase_class: Class,
}

impl Thresholds {
    /// The one classification of a change (seed 000 Table 4): `damaged` and `baseline` are the
    /// same harmonic of a quantity, `scale` takes them to the unit of `measure` (1 for values
    /// already in it), `measure` None for a quantity Table 4 does not classify, `steady` for a
    /// reading with no phase (the track). The vector difference is classified by its
    /// magnitude; the phase change only for harmonics above 0 of periodic quantities, and only
    /// where both the damaged and the baseline magnitude are not negligible.
    pub fn classify_change(
        &self,
        measure: Option<Measure>,
        steady: bool,
        damaged: &Harmonic,
        baseline: &Harmonic,
        scale: f64,
    ) -> Change {
        let change = damaged.minus(baseline).scaled(scale);
        let class = measure.map_or(Class::Negligible, |m| self.classify(m, change.magnitude()));
        let periodic = damaged.n > 0 && !steady;
        let phase_change_deg = if periodic {
            wrap_deg(damaged.phase_deg() - baseline.phase_deg())
        } else {
            0.0
        };
        let small = |h: &Harmonic| {
            measure
                .is_none_or(|m| self.classify(m, h.scaled(scale).magnitude()) == Class::Negligible)
        };
        let phase_class = if !periodic || small(damaged) || small(baseline) {
            Class::Negligible
        } else {
            self.classify(Measure::PhaseDeg, phase_change_deg)
        };
        Change {
            change,
            class,
            phase_change_deg,
            phase_class,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table4_bounds() {
        assert_eq!(Measure::ForceLb.classify(169.9), Class::Negligible);
        assert_eq!(Measure::ForceLb.classify(170.0), Class::Moderate);
        assert_eq!(Measure::ForceLb.classify(-341.0), Class::Significant);
        assert_eq!(Measure::MomentLbIn.classify(3000.0), Class::Moderate);
        assert_eq!(
            Measure::TipDisplacementIn.classify(0.51),
            Class::Significant
        );
        assert_eq!(Measure::PhaseDeg.classify(40.0), Class::Significant);
        assert_eq!(Measure::PhaseDeg.classify(9.0), Class::Negligible);
    }

    #[test]
    fn a_change_is_classified_in_magnitude_and_phase() {
        let h = |n, cos: f64, sin: f64| Harmonic { n, cos, sin };
        let t = Thresholds::table4();
        // 200 lb at 0 deg to 200 lb at 90 deg: a 283 lb vector change (moderate), 90 deg of
        // phase (significant).
        let c = t.classify_change(
            Some(Measure::ForceLb),
            false,
            &h(1, 0.0, 200.0),
            &h(1, 200.0, 0.0),
            1.0,
        );
        assert_eq!(c.class, Class::Moderate);
        assert!((c.phase_change_deg - 90.0).abs() < 1e-12);
        assert_eq!(c.phase_class, Class::Significant);
        // The same change of a negligible baseline: no phase class.
        let c = t.classify_change(
            Some(Measure::ForceLb),
            false,
            &h(1, 0.0, 200.0),
            &h(1, 10.0, 0.0),
            1.0,
        );
        assert_eq!(c.phase_class, Class::Negligible);
        // A steady reading or harmonic 0 has no phase; no measure, no class.
        let c = t.classify_change(
            Some(Measure::ForceLb),
            true,
            &h(1, 0.0, 400.0),
            &h(1, 400.0, 0.0),
            1.0,
        );
        assert_eq!(
            (c.class, c.phase_change_deg, c.phase_class),
            (Class::Significant, 0.0, Class::Negligible)
        );
        let c = t.classify_change(None, false, &h(1, 0.0, 400.0), &h(1, 400.0, 0.0), 1.0);
        assert_eq!(
            (c.class, c.phase_class),
            (Class::Negligible, Class::Negligible)
        );
        // Scaling: SI in, the measure's unit out.
        let c = t.classify_change(
            Some(Measure::ForceLb),
            false,
            &h(0, 1000.0, 0.0),
            &h(0, 0.0, 0.0),
            0.5,
        );
        assert_eq!((c.change.cos, c.class), (500.0, Class::Significant));
    }
}
