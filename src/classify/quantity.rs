//! The one table of quantities: every harmonic quantity the dataset's `harmonics` rows, the
//! `case` output and the signatures hold, with its source, component, unit, scale from SI and
//! the Table 4 measure that classifies its change.

use super::Measure;
use crate::units::{G_M_PER_S2, M_PER_IN, N_PER_LBF};

/// lb per N.
pub const LB_PER_N: f64 = 1.0 / N_PER_LBF;
/// lb in per N m.
pub const LB_IN_PER_N_M: f64 = 1.0 / (N_PER_LBF * M_PER_IN);
/// in per m.
pub const IN_PER_M: f64 = 1.0 / M_PER_IN;
/// deg per rad.
pub const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;
/// g per m/s^2.
pub const G_PER_M_S2: f64 = 1.0 / G_M_PER_S2;

/// One quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// The `source` column: hub, tip, pitch_link, station, track.
    pub source: &'static str,
    /// The `component` column; None for a station, whose component is its name.
    pub component: Option<&'static str>,
    /// The `unit` column.
    pub unit: &'static str,
    /// From the solver's SI value to `unit`.
    pub scale: f64,
    /// The Table 4 measure of a change (None: not classified).
    pub measure: Option<Measure>,
    /// A steady reading with no phase (the track at the tracker).
    pub steady: bool,
}

impl Quantity {
    /// The component name (empty for a station).
    pub fn name(&self) -> &'static str {
        self.component.unwrap_or_default()
    }

    /// Whether a harmonic row (source, component, unit) is this quantity. Hub, tip, pitch-link
    /// and track rows are told apart by source and component; station rows (any component)
    /// by unit.
    pub fn matches(&self, source: &str, component: &str, unit: &str) -> bool {
        self.source == source
            && match self.component {
                Some(c) => c == component,
                None => self.unit == unit,
            }
    }
}

const fn q(
    source: &'static str,
    component: Option<&'static str>,
    unit: &'static str,
    scale: f64,
    measure: Option<Measure>,
) -> Quantity {
    Quantity {
        source,
        component,
        unit,
        scale,
        measure,
        steady: false,
    }
}

/// Hub loads in the order of [`crate::case::HUB_COMPONENTS`]: forces lb, moments lb in.
pub const HUB: [Quantity; 6] = [
    q("hub", Some("fx"), "lb", LB_PER_N, Some(Measure::ForceLb)),
    q("hub", Some("fy"), "lb", LB_PER_N, Some(Measure::ForceLb)),
    q("hub", Some("fz"), "lb", LB_PER_N, Some(Measure::ForceLb)),
    q(
        "hub",
        Some("mx"),
        "lb-in",
        LB_IN_PER_N_M,
        Some(Measure::MomentLbIn),
    ),
    q(
        "hub",
        Some("my"),
        "lb-in",
        LB_IN_PER_N_M,
        Some(Measure::MomentLbIn),
    ),
    q(
        "hub",
        Some("mz"),
        "lb-in",
        LB_IN_PER_N_M,
        Some(Measure::MomentLbIn),
    ),
];

/// Blade-tip response: flap, lag (in), elastic torsion (deg).
pub const TIP: [Quantity; 3] = [
    q(
        "tip",
        Some("flap"),
        "in",
        IN_PER_M,
        Some(Measure::TipDisplacementIn),
    ),
    q(
        "tip",
        Some("lag"),
        "in",
        IN_PER_M,
        Some(Measure::TipDisplacementIn),
    ),
    q(
        "tip",
        Some("torsion"),
        "deg",
        DEG_PER_RAD,
        Some(Measure::TipTorsionDeg),
    ),
];

/// Pitch-link load, lb (no Table 4 row).
pub const PITCH_LINK: Quantity = q("pitch_link", Some("load"), "lb", LB_PER_N, None);

/// Seat (station) vibration velocity, in/s.
pub const STATION_VELOCITY: Quantity = q(
    "station",
    None,
    "in/s",
    IN_PER_M,
    Some(Measure::StationVelocityInS),
);

/// Seat (station) vibration acceleration, g (no Table 4 row).
pub const STATION_ACCELERATION: Quantity = q("station", None, "g", G_PER_M_S2, None);

/// Track deviation at the tracker: flap, lag (in), a steady reading.
pub const TRACK: [Quantity; 2] = [
    Quantity {
        steady: true,
        ..q(
            "track",
            Some("flap"),
            "in",
            IN_PER_M,
            Some(Measure::TipDisplacementIn),
        )
    },
    Quantity {
        steady: true,
        ..q(
            "track",
            Some("lag"),
            "in",
            IN_PER_M,
            Some(Measure::TipDisplacementIn),
        )
    },
];

/// Every quantity.
pub const ALL: [&Quantity; 14] = [
    &HUB[0],
    &HUB[1],
    &HUB[2],
    &HUB[3],
    &HUB[4],
    &HUB[5],
    &TIP[0],
    &TIP[1],
    &TIP[2],
    &PITCH_LINK,
    &STATION_VELOCITY,
    &STATION_ACCELERATION,
    &TRACK[0],
    &TRACK[1],
];

/// The quantity of a harmonic row, if it is one of [`ALL`].
pub fn lookup(source: &str, component: &str, unit: &str) -> Option<&'static Quantity> {
    ALL.into_iter().find(|q| q.matches(source, component, unit))
}

/// The Table 4 measure of a harmonic row (None: not classified, or not a known quantity).
pub fn measure_of(source: &str, component: &str, unit: &str) -> Option<Measure> {
    lookup(source, component, unit).and_then(|q| q.measure)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hub_order_is_the_solvers() {
        let names: Vec<&str> = HUB.iter().map(Quantity::name).collect();
        assert_eq!(names, crate::case::HUB_COMPONENTS);
    }

    #[test]
    fn measures_by_row() {
        assert_eq!(measure_of("hub", "fy", "lb"), Some(Measure::ForceLb));
        assert_eq!(measure_of("hub", "mz", "lb-in"), Some(Measure::MomentLbIn));
        assert_eq!(
            measure_of("tip", "torsion", "deg"),
            Some(Measure::TipTorsionDeg)
        );
        assert_eq!(
            measure_of("track", "lag", "in"),
            Some(Measure::TipDisplacementIn)
        );
        assert_eq!(
            measure_of("station", "pilot_vertical", "in/s"),
            Some(Measure::StationVelocityInS)
        );
        assert_eq!(measure_of("station", "pilot_vertical", "g"), None);
        assert_eq!(measure_of("pitch_link", "load", "lb"), None);
        assert_eq!(measure_of("rotor", "x", "lb"), None);
        assert!(lookup("track", "flap", "in").unwrap().steady);
    }
}
