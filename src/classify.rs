//! Seed 000 Table 4: negligible / moderate / significant changes (US customary units).
//!
//! Tip flap and lag: < 0.25 / 0.25-0.5 / > 0.5 in; tip torsion: < 0.25 / 0.25-0.5 / > 0.5 deg;
//! hub forces: < 170 / 170-340 / > 340 lb; hub moments: < 2500 / 2500-5000 / > 5000 lb-in;
//! phase changes: < 10 deg negligible; the table's upper phase bounds are garbled in the text,
//! its prose calls about 30 deg moderate and 35-40 deg and more significant, so 10 / 35 here.
//! A phase change only counts where the quantity itself is not negligible (the seed: "if the
//! magnitude of a response quantity is negligible, then the phasing has no practical
//! importance"). The numbers live in `src/diagnose/table4.toml` (overridable: see
//! [`crate::diagnose::thresholds`]); [`Measure::classify`] uses the shipped file.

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
        crate::diagnose::thresholds::Thresholds::table4().pair(self)
    }
    /// The class under the shipped Table 4.
    pub fn classify(self, value: f64) -> Class {
        crate::diagnose::thresholds::Thresholds::table4().classify(self, value)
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
}
