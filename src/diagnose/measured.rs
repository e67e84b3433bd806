//! A measured record as a diagnosis takes it from a file: raw samples (CSV, Parquet or UFF58
//! with a tach or an azimuth channel, [`super::raw`]) reduced to one regime by synchronous averaging,
//! or a reduced record ([`super::record`]); then fitted to the database it is compared with.
//!
//! A raw record's regime, tach azimuth, rotation, channel map, tail number, date and regime
//! values come from its own `# key: value` lines before the CSV header (or its Parquet
//! key-value metadata), with the keys and checks of a reduced record's level
//! ([`record::SETTING_KEYS`]), and from the command line ([`RawRegime`]): a value given both
//! ways must agree. Its channels are renamed through the map after the reduction (`A_g` is
//! channel `A`, the sh60's copilot_vertical unless the record maps it otherwise).

use std::path::{Path, PathBuf};

use super::index::SignatureIndex;
use super::limits::{MAX_PHASE_DEG, MAX_SPEED_KT};
use super::raw::{self, Reduction, Reference};
use super::record::{self, Overrides, Record, RecordError};
use crate::input::{FileKind, read_file};

/// Harmonics a raw record is reduced to (1..=8 of every channel).
pub const RAW_HARMONICS: usize = 8;

/// What the command line says of a record: a raw record's flight regime (a raw record is
/// one), and where blade 1 is when the tach fires (any record that does not state it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RawRegime {
    /// Flight speed, kt, of a raw record (unless its own `# regime:` or `# speed_kt:` gives it).
    pub speed_kt: Option<f64>,
    /// Azimuth of blade 1 when the tach fires, deg (0: over the tail); None: the record's, or
    /// its rotor's default.
    pub tach_azimuth_deg: Option<f64>,
}

/// Why a measured record cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum MeasuredError {
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A raw record without its flight speed.
    #[error("{}: a raw record needs its flight regime (a `# regime: hover` or `# speed_kt: 80` line before its header)", file.display())]
    NoSpeed { file: PathBuf },
    /// A flight speed outside 0..=[`MAX_SPEED_KT`].
    #[error("speed {speed_kt} kt: must lie in [0, {MAX_SPEED_KT}] kt")]
    Speed { speed_kt: f64 },
    /// A tach azimuth beyond +/-[`MAX_PHASE_DEG`].
    #[error("tach azimuth {deg} deg: must lie in [-{MAX_PHASE_DEG}, {MAX_PHASE_DEG}] deg")]
    TachAzimuth { deg: f64 },
    /// A tach azimuth given for a record that has blade 1's azimuth itself.
    #[error("{}: the record has an azimuth channel (blade 1's azimuth); a tach azimuth applies to tach records only", file.display())]
    TachAzimuthWithAzimuth { file: PathBuf },
}

/// A measured record as read from its file.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The file it was read from (named in the errors of [`Measured::fit_to`]).
    pub file: PathBuf,
    pub record: Record,
    /// Reduced from raw samples here (to harmonics 1..=[`RAW_HARMONICS`] of every channel).
    pub raw: bool,
    /// What the reduction of a raw record found (every channel's harmonics 1..=8 and
    /// synchronous fraction), its channels named as in the record; None for a reduced record.
    pub reduction: Option<Reduction>,
}

/// Reads the record at `path`: raw samples (recognized by their content) reduced to one regime
/// with `regime`, or a reduced record. Every reading is checked as [`super::record`] says.
pub fn read(path: &Path, regime: &RawRegime) -> Result<Measured, MeasuredError> {
    let bytes = read_file(path, FileKind::Record).map_err(|error| RecordError::Io {
        file: path.to_path_buf(),
        error,
    })?;
    parse(path, &bytes, regime)
}

/// [`read`] of bytes already read (a UTF-8 byte-order mark, as spreadsheet programs write one,
/// skipped).
pub fn parse(path: &Path, bytes: &[u8], regime: &RawRegime) -> Result<Measured, MeasuredError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if let Some(deg) = regime.tach_azimuth_deg
        && !(deg.is_finite() && deg.abs() <= MAX_PHASE_DEG)
    {
        return Err(MeasuredError::TachAzimuth { deg });
    }
    let overrides = Overrides {
        tach_azimuth_deg: regime.tach_azimuth_deg,
    };
    if !raw::is_raw(bytes) {
        return Ok(Measured {
            file: path.to_path_buf(),
            record: record::parse_with(path, bytes, &overrides)?,
            raw: false,
            reduction: None,
        });
    }
    if let Some(speed_kt) = regime.speed_kt
        && !(speed_kt.is_finite() && (0.0..=MAX_SPEED_KT).contains(&speed_kt))
    {
        return Err(MeasuredError::Speed { speed_kt });
    }
    let settings = if bytes.starts_with(b"PAR1") {
        record::kv_settings(path, &raw::parquet_metadata(bytes))?
    } else {
        record::csv_settings(path, bytes)?
    };
    let samples = raw::parse(path, bytes)?;
    let tach = matches!(samples.reference, Reference::Tach(_));
    if !tach && (regime.tach_azimuth_deg.is_some() || settings.states_tach()) {
        return Err(MeasuredError::TachAzimuthWithAzimuth {
            file: path.to_path_buf(),
        });
    }
    let mut resolved = settings.resolve(path, &overrides, tach)?;
    let head = settings
        .raw_regime(path, &mut resolved, regime.speed_kt)?
        .ok_or_else(|| MeasuredError::NoSpeed {
            file: path.to_path_buf(),
        })?;
    let mut reduction = raw::reduce_in_full(
        path,
        &samples,
        head.speed_kt,
        resolved.conventions.tach_azimuth_deg,
        RAW_HARMONICS,
    )?;
    // The channels renamed to their stations, and the regime's own values.
    let mut renamed: Vec<(String, String)> = Vec::new();
    for v in &mut reduction.regime.vibration {
        let station = resolved.conventions.station(&v.sensor).to_string();
        if station != v.sensor {
            if !renamed.iter().any(|(k, _)| *k == v.sensor) {
                renamed.push((v.sensor.clone(), station.clone()));
            }
            v.sensor = station;
        }
    }
    let regime = record::Regime {
        vibration: std::mem::take(&mut reduction.regime.vibration),
        ..head
    };
    reduction.regime = regime.clone();
    Ok(Measured {
        file: path.to_path_buf(),
        record: resolved.into_record(vec![regime], &renamed),
        raw: true,
        reduction: Some(reduction),
    })
}

impl Measured {
    /// The record fitted to the database `ix`: every sensor name the database spells
    /// otherwise in case only (`Copilot_Vertical`) takes its spelling; of a raw record, the
    /// harmonics the database has of each channel it knows (the others are left out; a channel
    /// it does not know is kept and refused below); each regime then checked again (a raw
    /// one's readings for the first time); and every reading one the database can compare
    /// ([`Record::check_against`]): a reading it lacks is an error, not silently compared with
    /// zero.
    pub fn fit_to(self, ix: &SignatureIndex) -> Result<Record, RecordError> {
        let Measured {
            file,
            mut record,
            raw,
            ..
        } = self;
        for g in &mut record.regimes {
            for v in &mut g.vibration {
                if !ix.vib_keys.iter().any(|k| k.0 == v.sensor)
                    && let Some(k) = ix
                        .vib_keys
                        .iter()
                        .find(|k| k.0.eq_ignore_ascii_case(&v.sensor))
                {
                    v.sensor = k.0.clone();
                }
            }
        }
        for g in &mut record.regimes {
            if raw {
                g.vibration.retain(|v| {
                    let known = ix.vib_keys.iter().any(|k| k.0 == v.sensor);
                    !known
                        || ix
                            .vib_keys
                            .iter()
                            .any(|k| k.0 == v.sensor && k.1 == v.harmonic)
                });
            }
            // Also catches two readings that are one after the renaming.
            record::check_regime(&file, g)?;
        }
        record
            .check_against(ix)
            .map_err(|message| RecordError::Invalid {
                file,
                line: None,
                message,
            })?;
        Ok(record)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::raw::{Synthesis, synthesize};
    use crate::harmonics::Harmonic;

    /// A raw CSV of channels A and B (0.02 g at 1/rev, phase 40 deg in theta), a tach or an
    /// azimuth channel, after the preamble `pre`.
    fn raw_csv(pre: &str, azimuth: bool) -> Vec<u8> {
        let h = Harmonic {
            n: 1,
            cos: 0.02 * 40f64.to_radians().cos(),
            sin: 0.02 * 40f64.to_radians().sin(),
        };
        let s = Synthesis {
            revolutions: 8,
            azimuth,
            ..Synthesis::default()
        };
        let raw = synthesize(
            &[("A".into(), vec![h]), ("B".into(), vec![h])],
            27.0,
            &s,
            &mut crate::hash::SplitMix64::new(5),
        );
        format!("{pre}{}", raw.to_csv()).into_bytes()
    }

    fn read_raw(pre: &str, azimuth: bool, r: RawRegime) -> Result<Measured, MeasuredError> {
        parse(Path::new("raw.csv"), &raw_csv(pre, azimuth), &r)
    }

    #[test]
    fn a_raw_record_says_its_regime_tach_and_channels_itself() {
        let m = read_raw(
            "# Regime: Hover\n# tach_azimuth_deg: 30\n# weight_lb: 17000\n# tail_number: 99-26001\n",
            false,
            RawRegime::default(),
        )
        .unwrap();
        let g = &m.record.regimes[0];
        assert_eq!(g.name.as_deref(), Some("hover"));
        assert_eq!((g.speed_kt, g.weight_lb), (0.0, Some(17000.0)));
        assert_eq!(m.record.aircraft.as_deref(), Some("99-26001"));
        // A and B are the sh60's seats, noted; the 1/rev velocity phase is 40 + 90 from the
        // tach and 30 more in blade 1's azimuth.
        assert_eq!(g.vibration[0].sensor, "copilot_vertical");
        assert_eq!(g.vibration[8].sensor, "pilot_vertical");
        assert!(
            (g.vibration[0].phase_deg - 160.0).abs() < 0.5,
            "{:?}",
            g.vibration[0]
        );
        assert!(
            m.record
                .notes
                .iter()
                .any(|n| n.contains("A = copilot_vertical, B = pilot_vertical"))
        );
        let x = m.reduction.as_ref().unwrap();
        assert_eq!(x.channels[0].name, "A");
        assert_eq!(x.regime.vibration[0].sensor, "copilot_vertical");
        assert!((x.channels[0].harmonics[0].tach_phase_deg - 130.0).abs() < 0.5);
        // The command line agrees, or it is a conflict.
        let same = RawRegime {
            speed_kt: Some(0.0),
            tach_azimuth_deg: Some(30.0),
        };
        assert!(read_raw("# regime: hover\n# tach_azimuth_deg: 30\n", false, same).is_ok());
        for (pre, r, why) in [
            (
                "# speed_kt: 80\n",
                RawRegime {
                    speed_kt: Some(40.0),
                    ..RawRegime::default()
                },
                "the record states speed_kt 80, --speed-kt 40",
            ),
            (
                "# regime: hover\n",
                RawRegime {
                    speed_kt: Some(40.0),
                    ..RawRegime::default()
                },
                "40 kt is more than 10 kt from the hover regime",
            ),
            (
                "# speed_kt: 80\n# tach_azimuth_deg: 30\n",
                RawRegime {
                    tach_azimuth_deg: Some(0.0),
                    ..RawRegime::default()
                },
                "the record states the tach at blade 1 azimuth 30 deg, --tach-azimuth-deg 0",
            ),
            (
                "# tach_azimuth_deg: 30\n",
                RawRegime::default(),
                "needs its flight regime",
            ),
            (
                "# regime: cruise\n",
                RawRegime::default(),
                "raw.csv:1: regime: \"cruise\"",
            ),
        ] {
            let e = read_raw(pre, false, r).unwrap_err().to_string();
            assert!(e.contains(why), "{pre}: {e}");
        }
    }

    #[test]
    fn an_azimuth_channel_takes_no_tach_azimuth_and_is_not_noted_for_one() {
        let m = read_raw("# speed_kt: 80\n", true, RawRegime::default()).unwrap();
        assert!(
            !m.record.notes.iter().any(|n| n.contains("tach")),
            "{:?}",
            m.record.notes
        );
        assert!(!m.reduction.unwrap().tach);
        let e = read_raw(
            "# speed_kt: 80\n# tach_clock: 6:00\n",
            true,
            RawRegime::default(),
        )
        .unwrap_err();
        assert!(
            matches!(e, MeasuredError::TachAzimuthWithAzimuth { .. }),
            "{e}"
        );
        let e = read_raw(
            "# speed_kt: 80\n",
            false,
            RawRegime {
                tach_azimuth_deg: Some(f64::NAN),
                ..RawRegime::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, MeasuredError::TachAzimuth { .. }), "{e}");
        // Without a stated tach, a tach record is read at the sh60 default, noted.
        let m = read_raw("# speed_kt: 80\n", false, RawRegime::default()).unwrap();
        assert!(
            m.record
                .notes
                .iter()
                .any(|n| n.contains("the sh60 default"))
        );
    }

    #[test]
    fn a_reduced_record_takes_the_command_lines_tach() {
        let text =
            b"speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg\n80,vibration,A,1,0.2,10\n";
        let m = parse(
            Path::new("r.csv"),
            text,
            &RawRegime {
                tach_azimuth_deg: Some(-20.0),
                ..RawRegime::default()
            },
        )
        .unwrap();
        assert!(!m.raw && m.reduction.is_none());
        assert!((m.record.regimes[0].vibration[0].phase_deg + 10.0).abs() < 1e-9);
        assert!(m.record.conventions.tach_stated);
    }

    #[test]
    fn a_raw_parquet_record_says_its_regime_and_tach_in_its_metadata() {
        use crate::arrow::array::Float64Array;
        use crate::arrow::datatypes::{DataType, Field, Schema};
        use parquet::file::metadata::KeyValue;
        use parquet::file::properties::WriterProperties;
        let text = String::from_utf8(raw_csv("", false)).unwrap();
        let raw = raw::parse_csv(Path::new("r.csv"), text.as_bytes()).unwrap();
        let Reference::Tach(tach) = &raw.reference else {
            unreachable!()
        };
        let schema = std::sync::Arc::new(Schema::new(vec![
            Field::new("Time_S", DataType::Float64, false),
            Field::new("A_g", DataType::Float64, false),
            Field::new("TACH", DataType::Float64, false),
        ]));
        let col = |v: &Vec<f64>| -> crate::arrow::array::ArrayRef {
            std::sync::Arc::new(Float64Array::from(v.clone()))
        };
        let batch = crate::arrow::array::RecordBatch::try_new(
            schema.clone(),
            vec![col(&raw.time_s), col(&raw.channels[0].1), col(tach)],
        )
        .unwrap();
        let props = WriterProperties::builder()
            .set_key_value_metadata(Some(vec![
                KeyValue::new("Regime".into(), "80 kt".to_string()),
                KeyValue::new("tach_azimuth_deg".into(), "30".to_string()),
                KeyValue::new("pandas".into(), "{}".to_string()),
            ]))
            .build();
        let mut bytes = Vec::new();
        let mut w = parquet::arrow::ArrowWriter::try_new(&mut bytes, schema, Some(props)).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        let m = parse(Path::new("r.parquet"), &bytes, &RawRegime::default()).unwrap();
        let g = &m.record.regimes[0];
        assert_eq!((g.name.as_deref(), g.speed_kt), (Some("80kt"), 80.0));
        assert!(m.record.conventions.tach_stated);
        assert_eq!(g.vibration[0].sensor, "copilot_vertical");
        assert!(
            (g.vibration[0].phase_deg - 160.0).abs() < 0.5,
            "{:?}",
            g.vibration[0]
        );
    }
}
