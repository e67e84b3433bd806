//! A raw record ([`Raw`]) in another of the formats the tool reads: CSV ([`Raw::to_csv`]),
//! Parquet, or a Universal File of datasets 58, ASCII or binary ([`super::uff58::write()`]).
//!
//! What is encoded is read back by the reader every command uses ([`super::raw::parse`]) and
//! compared with the record, sample for sample, within the format's precision
//! ([`Format::precision`]) before it is returned: a record the format cannot hold (a channel
//! name that is not a valid CSV column, a time axis UFF58 cannot store) is an error rather than
//! a file that reads back as something else.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::raw::{self, Raw, Reference};
use super::record::RecordError;
use super::uff58::{self, Encoding, WriteError};

/// An output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
    Uff(Encoding),
}

/// How closely a format keeps a record: the largest difference of a read-back value, absolute
/// plus relative to the value; time, relative to the start and to the increment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Precision {
    /// Accelerations, g.
    pub accel: (f64, f64),
    /// The tach or azimuth.
    pub reference: (f64, f64),
    /// Time: absolute s, relative to the time since the start, and a fraction of the increment.
    pub time: (f64, f64, f64),
}

impl Format {
    /// The format an output's extension names (`.csv`, `.parquet`, `.uff`, `.unv`, `.uff58`,
    /// any case); `binary` asks for 58b and is for UFF only.
    pub fn of_path(path: &Path, binary: bool) -> Result<Format, ConvertError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let f = match ext.as_str() {
            "csv" => Format::Csv,
            "parquet" | "pq" => Format::Parquet,
            "uff" | "unv" | "uff58" => Format::Uff(if binary {
                Encoding::Binary
            } else {
                Encoding::Ascii
            }),
            _ => {
                return Err(ConvertError::Extension {
                    path: path.to_path_buf(),
                });
            }
        };
        if binary && !matches!(f, Format::Uff(_)) {
            return Err(ConvertError::BinaryNotUff {
                path: path.to_path_buf(),
                format: f.name(),
            });
        }
        Ok(f)
    }

    /// What the format is, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "CSV",
            Format::Parquet => "Parquet",
            Format::Uff(Encoding::Ascii) => "UFF58 ASCII",
            Format::Uff(Encoding::Binary) => "UFF58 binary (58b)",
        }
    }

    /// How closely the format keeps a record: CSV keeps times exactly (the shortest text that
    /// reads back to the same number) and prints accelerations to 1e-7 g and the reference to
    /// 1e-4 ([`Raw::to_csv`]); Parquet's Float64 columns and 58b's
    /// doubles are exact; UFF58 ASCII has 12 significant digits (E20.12); both UFF forms give
    /// time as record 7's start and increment (7 significant digits: a start within 0.1 % of an
    /// increment, a time scale within 1e-6) over a time axis even to 0.1 % of an increment.
    pub fn precision(self) -> Precision {
        let uff_time = (0.0, 1e-6, 2e-3);
        match self {
            Format::Csv => Precision {
                accel: (0.5e-7, 1e-15),
                reference: (0.5e-4, 1e-15),
                time: (0.0, 0.0, 0.0),
            },
            Format::Parquet => Precision {
                accel: (0.0, 0.0),
                reference: (0.0, 0.0),
                time: (0.0, 0.0, 0.0),
            },
            Format::Uff(Encoding::Ascii) => Precision {
                accel: (0.0, 5e-12),
                reference: (0.0, 5e-12),
                time: uff_time,
            },
            Format::Uff(Encoding::Binary) => Precision {
                accel: (0.0, 0.0),
                reference: (0.0, 0.0),
                time: uff_time,
            },
        }
    }
}

/// Why a record cannot be converted.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    #[error(
        "{}: unknown output format: give it the extension .csv, .parquet, or .uff, .unv or .uff58 (UFF58)",
        path.display()
    )]
    Extension { path: PathBuf },
    #[error(
        "--binary writes UFF58's binary form (58b), but {} is {format}: give it the extension .uff, .unv or .uff58",
        path.display()
    )]
    BinaryNotUff { path: PathBuf, format: &'static str },
    #[error("cannot write the record as UFF58: {0}")]
    Uff(#[from] WriteError),
    #[error("cannot write the record as Parquet: {0}")]
    Parquet(String),
    #[error("the record written as {format} would not read back: {error}")]
    ReadBack {
        format: &'static str,
        error: RecordError,
    },
    #[error("the record written as {format} would not read back the same: {what}")]
    Mismatch { format: &'static str, what: String },
}

/// The record as Parquet: `time_s`, `SENSOR_g` per channel and `tach` or `azimuth_deg`, Float64,
/// compressed with `compression` (`convert` writes Snappy, the codec pandas and pyarrow write).
pub fn to_parquet(
    raw: &Raw,
    compression: parquet::basic::Compression,
) -> Result<Vec<u8>, ConvertError> {
    use crate::arrow::array::{ArrayRef, Float64Array, RecordBatch};
    use crate::arrow::datatypes::{DataType, Field, Schema};
    let (name, r) = match &raw.reference {
        Reference::Tach(v) => ("tach", v),
        Reference::AzimuthDeg(v) => ("azimuth_deg", v),
    };
    let mut fields = vec![Field::new("time_s", DataType::Float64, false)];
    let mut cols: Vec<ArrayRef> = vec![Arc::new(Float64Array::from(raw.time_s.clone()))];
    for (c, v) in &raw.channels {
        fields.push(Field::new(format!("{c}_g"), DataType::Float64, false));
        cols.push(Arc::new(Float64Array::from(v.clone())));
    }
    fields.push(Field::new(name, DataType::Float64, false));
    cols.push(Arc::new(Float64Array::from(r.clone())));
    let pq = |e: &dyn std::fmt::Display| ConvertError::Parquet(e.to_string());
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema.clone(), cols).map_err(|e| pq(&e))?;
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(compression)
        .build();
    let mut out = Vec::new();
    let mut w =
        parquet::arrow::ArrowWriter::try_new(&mut out, schema, Some(props)).map_err(|e| pq(&e))?;
    w.write(&batch).map_err(|e| pq(&e))?;
    w.close().map_err(|e| pq(&e))?;
    Ok(out)
}

/// The record in `format`, read back and compared with it (see the module doc). `out` names
/// the output in a read-back error.
pub fn encode(raw: &Raw, format: Format, out: &Path) -> Result<Vec<u8>, ConvertError> {
    let bytes = match format {
        Format::Csv => raw.to_csv().into_bytes(),
        Format::Parquet => to_parquet(raw, parquet::basic::Compression::SNAPPY)?,
        Format::Uff(e) => uff58::write(raw, e)?,
    };
    let back = raw::parse(out, &bytes).map_err(|error| ConvertError::ReadBack {
        format: format.name(),
        error,
    })?;
    compare(raw, &back, format.precision()).map_err(|what| ConvertError::Mismatch {
        format: format.name(),
        what,
    })?;
    Ok(bytes)
}

/// Whether `back` is `raw` within `p`; else the first difference.
pub fn compare(raw: &Raw, back: &Raw, p: Precision) -> Result<(), String> {
    let n = raw.time_s.len();
    if back.time_s.len() != n {
        return Err(format!("{} samples, not {n}", back.time_s.len()));
    }
    let names = |r: &Raw| r.channels.iter().map(|c| c.0.clone()).collect::<Vec<_>>();
    if names(raw) != names(back) {
        return Err(format!("channels {:?}, not {:?}", names(back), names(raw)));
    }
    let (want_ref, got_ref, ref_name) = match (&raw.reference, &back.reference) {
        (Reference::Tach(a), Reference::Tach(b)) => (a, b, "tach"),
        (Reference::AzimuthDeg(a), Reference::AzimuthDeg(b)) => (a, b, "azimuth_deg"),
        _ => return Err("the revolution reference changed kind".into()),
    };
    let t0 = raw.time_s.first().copied().unwrap_or(0.0);
    let dt = match (raw.time_s.first(), raw.time_s.last()) {
        (Some(a), Some(b)) if n >= 2 => (b - a) / (n - 1) as f64,
        _ => 0.0,
    };
    let close = |a: f64, b: f64, (abs, rel): (f64, f64)| (a - b).abs() <= abs + rel * a.abs();
    for i in 0..n {
        let (a, b) = (raw.time_s[i], back.time_s[i]);
        let tol = p.time.0 + p.time.1 * (a - t0).abs() + p.time.2 * dt + 1e-15 * a.abs();
        if (a - b).abs() > tol {
            return Err(format!("time_s, sample {}: {b} s, not {a} s", i + 1));
        }
    }
    let series = raw
        .channels
        .iter()
        .zip(&back.channels)
        .map(|((name, a), (_, b))| (name.as_str(), a, b, p.accel))
        .chain(std::iter::once((ref_name, want_ref, got_ref, p.reference)));
    for (name, a, b, tol) in series {
        if a.len() != b.len() {
            return Err(format!("{name}: {} samples, not {}", b.len(), a.len()));
        }
        if let Some(i) = (0..a.len()).find(|&i| !close(a[i], b[i], tol)) {
            return Err(format!("{name}, sample {}: {}, not {}", i + 1, b[i], a[i]));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harmonics::Harmonic;

    fn record(azimuth: bool) -> Raw {
        let s = raw::Synthesis {
            revolutions: 6,
            azimuth,
            ..raw::Synthesis::default()
        };
        raw::synthesize(
            &[
                (
                    "copilot_vertical".into(),
                    vec![Harmonic {
                        n: 1,
                        cos: 0.02,
                        sin: 0.01,
                    }],
                ),
                (
                    "pilot_vertical".into(),
                    vec![Harmonic {
                        n: 4,
                        cos: 0.05,
                        sin: -0.02,
                    }],
                ),
            ],
            27.0,
            &s,
            &mut crate::hash::SplitMix64::new(5),
        )
    }

    #[test]
    fn every_format_reads_back_within_its_precision() {
        for azimuth in [false, true] {
            let raw = record(azimuth);
            for (ext, binary) in [
                ("csv", false),
                ("parquet", false),
                ("uff", false),
                ("unv", true),
                ("UFF58", false),
            ] {
                let out = PathBuf::from(format!("r.{ext}"));
                let f = Format::of_path(&out, binary).unwrap();
                let bytes = encode(&raw, f, &out).unwrap();
                let back = raw::parse(&out, &bytes).unwrap();
                compare(&raw, &back, f.precision()).unwrap();
                if matches!(f, Format::Parquet | Format::Uff(Encoding::Binary)) {
                    assert_eq!(back.channels, raw.channels, "{ext}");
                }
            }
        }
    }

    #[test]
    fn what_a_format_cannot_hold_is_an_error() {
        for (name, binary, why) in [
            ("r.txt", false, "unknown output format"),
            ("r", false, "unknown output format"),
            ("r.csv", true, "--binary"),
        ] {
            let e = Format::of_path(Path::new(name), binary).unwrap_err();
            assert!(e.to_string().contains(why), "{e}");
        }
        // 800 kHz: within every format's precision.
        let n = 4000;
        let raw = Raw {
            time_s: (0..n).map(|i| i as f64 / 8e5).collect(),
            channels: vec![("a".into(), vec![0.0; n])],
            reference: Reference::Tach(vec![0.0; n]),
        };
        encode(&raw, Format::Csv, Path::new("r.csv")).unwrap();
        encode(&raw, Format::Parquet, Path::new("r.parquet")).unwrap();
        encode(&raw, Format::Uff(Encoding::Binary), Path::new("r.uff")).unwrap();
        // A name CSV cannot carry.
        let mut bad = raw.clone();
        bad.channels[0].0 = "a,b".into();
        let e = encode(&bad, Format::Csv, Path::new("r.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("would not read back") && e.contains("other units are not accepted"),
            "{e}"
        );
        assert!(matches!(
            encode(&bad, Format::Uff(Encoding::Ascii), Path::new("r.uff")),
            Err(ConvertError::Uff(_))
        ));
        let mut other = raw.clone();
        other.channels[0].1[7] = 1e-6;
        let e = compare(&raw, &other, Format::Parquet.precision()).unwrap_err();
        assert_eq!(e, "a, sample 8: 0.000001, not 0");
    }
}
