//! The change since a baseline: a record of the same aircraft when it was healthy (after its
//! last track and balance), subtracted reading by reading, as a HUMS trend does. The rotor's
//! own blade-to-blade differences are in both records and cancel, up to their interaction with
//! the fault and the noise of two readings, so the change is diagnosed with the small nuisance
//! of [`super::classifier::Nuisance::CHANGE`].
//!
//! Regimes are paired by speed (within [`SPEED_MATCH_KT`]) and, when both state one, gross
//! weight (within [`WEIGHT_MATCH`]); vibration readings by sensor and harmonic (the complex
//! difference: cos and sin subtracted); track by blade (flap and lag subtracted). A regime or
//! reading of the record that the baseline lacks is an error: it cannot be compared, and
//! leaving it out would hide a change.

use super::record::{Record, Regime, Track, Vibration};

/// Largest speed difference of paired regimes, kt: RT&B regimes are flown to a few knots.
pub const SPEED_MATCH_KT: f64 = 5.0;
/// Largest weight difference of paired regimes, as a fraction: a tenth of the weight moves
/// the 1/rev of a fault by a few percent (the database interpolates between its weights), but
/// more makes the baseline another regime.
pub const WEIGHT_MATCH: f64 = 0.10;

/// Why a record cannot be compared with its baseline.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BaselineError {
    #[error(
        "regime {speed_kt} kt has no regime in the baseline within {SPEED_MATCH_KT} kt{weight}"
    )]
    NoRegime { speed_kt: f64, weight: String },
    #[error("regime {speed_kt} kt: {what} has no reading in the baseline")]
    NoReading { speed_kt: f64, what: String },
}

/// The record's change since `baseline` (module doc); the regimes keep the record's
/// conditions.
pub fn change_since(record: &Record, baseline: &Record) -> Result<Record, BaselineError> {
    let mut regimes = Vec::with_capacity(record.regimes.len());
    for g in &record.regimes {
        let pair = baseline
            .regimes
            .iter()
            .filter(|b| (b.speed_kt - g.speed_kt).abs() <= SPEED_MATCH_KT)
            .filter(|b| match (b.weight_lb, g.weight_lb) {
                (Some(x), Some(y)) => (x - y).abs() <= WEIGHT_MATCH * y,
                _ => true,
            })
            .min_by(|a, b| {
                (a.speed_kt - g.speed_kt)
                    .abs()
                    .total_cmp(&(b.speed_kt - g.speed_kt).abs())
            })
            .ok_or_else(|| BaselineError::NoRegime {
                speed_kt: g.speed_kt,
                weight: g
                    .weight_lb
                    .map(|w| format!(" and {:.0} % of {w} lb", 100.0 * WEIGHT_MATCH))
                    .unwrap_or_default(),
            })?;
        regimes.push(change(g, pair)?);
    }
    Ok(Record {
        regimes,
        since_baseline: true,
        ..record.clone()
    })
}

/// One regime's change since its baseline regime (readings paired as in [`change_since`]).
pub fn change(g: &Regime, b: &Regime) -> Result<Regime, BaselineError> {
    let missing = |what: String| BaselineError::NoReading {
        speed_kt: g.speed_kt,
        what,
    };
    let vibration = g
        .vibration
        .iter()
        .map(|v| {
            let w = b
                .vibration
                .iter()
                .find(|w| w.sensor == v.sensor && w.harmonic == v.harmonic)
                .ok_or_else(|| missing(format!("sensor {} at {}/rev", v.sensor, v.harmonic)))?;
            let (p, q) = (v.phase_deg.to_radians(), w.phase_deg.to_radians());
            let c = v.magnitude_in_s * p.cos() - w.magnitude_in_s * q.cos();
            let s = v.magnitude_in_s * p.sin() - w.magnitude_in_s * q.sin();
            Ok(Vibration {
                sensor: v.sensor.clone(),
                harmonic: v.harmonic,
                magnitude_in_s: c.hypot(s),
                phase_deg: s.atan2(c).to_degrees(),
            })
        })
        .collect::<Result<_, _>>()?;
    let track = g
        .track
        .iter()
        .map(|t| {
            let u = b
                .track
                .iter()
                .find(|u| u.blade == t.blade)
                .ok_or_else(|| missing(format!("the track of blade {}", t.blade)))?;
            Ok(Track {
                blade: t.blade,
                flap_in: t.flap_in - u.flap_in,
                lag_in: t.lag_in - u.lag_in,
                lag_measured: t.lag_measured && u.lag_measured,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(Regime {
        vibration,
        track,
        ..g.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn regime(kt: f64, mag: f64, phase: f64, flap: f64) -> Regime {
        Regime {
            speed_kt: kt,
            weight_lb: Some(19_000.0),
            vibration: vec![Vibration {
                sensor: "copilot_vertical".into(),
                harmonic: 1,
                magnitude_in_s: mag,
                phase_deg: phase,
            }],
            track: vec![Track {
                blade: 2,
                flap_in: flap,
                lag_in: 0.1,
                lag_measured: true,
            }],
            ..Regime::default()
        }
    }

    /// The change is the vector difference: 0.3 at 0 deg minus 0.3 at 90 deg is 0.3 sqrt 2 at
    /// -45 deg; a record equal to its baseline changes by nothing.
    #[test]
    fn the_change_is_the_vector_difference() {
        let rec = Record {
            regimes: vec![regime(80.0, 0.3, 0.0, 0.4)],
            ..Record::default()
        };
        let base = Record {
            regimes: vec![regime(0.0, 9.0, 9.0, 9.0), regime(78.0, 0.3, 90.0, 0.1)],
            ..Record::default()
        };
        let c = change_since(&rec, &base).unwrap();
        let v = &c.regimes[0].vibration[0];
        assert!((v.magnitude_in_s - 0.3 * 2f64.sqrt()).abs() < 1e-12);
        assert!((v.phase_deg + 45.0).abs() < 1e-9);
        assert!((c.regimes[0].track[0].flap_in - 0.3).abs() < 1e-12);
        assert_eq!(c.regimes[0].track[0].lag_in, 0.0);
        assert_eq!(c.regimes[0].speed_kt, 80.0);
        let same = change_since(&rec, &rec).unwrap();
        assert_eq!(same.regimes[0].vibration[0].magnitude_in_s, 0.0);
    }

    /// What the baseline lacks is an error naming it.
    #[test]
    fn what_the_baseline_lacks_is_an_error() {
        let rec = Record {
            regimes: vec![regime(120.0, 0.3, 0.0, 0.4)],
            ..Record::default()
        };
        let base = Record {
            regimes: vec![regime(80.0, 0.3, 0.0, 0.4)],
            ..Record::default()
        };
        let e = change_since(&rec, &base).unwrap_err();
        assert!(e.to_string().contains("120 kt"), "{e}");
        let mut b = regime(120.0, 0.3, 0.0, 0.4);
        b.track[0].blade = 3;
        let e = change_since(
            &rec,
            &Record {
                regimes: vec![b],
                ..Record::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("blade 2"), "{e}");
        let mut heavy = regime(120.0, 0.3, 0.0, 0.4);
        heavy.weight_lb = Some(22_000.0);
        let e = change_since(
            &rec,
            &Record {
                regimes: vec![heavy],
                ..Record::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("19000 lb"), "{e}");
    }
}
