//! Reduced measured records, as RT&B systems report them: per flight regime, the vibration at
//! each sensor and harmonic (magnitude in in/s, phase) and the tracker's per-blade height and
//! lead-lag. JSON or CSV; every error names the file, the line (CSV) and the field.
//!
//! Phase convention: the simulation's, phase = atan2(sin, cos) of the velocity harmonic in the
//! azimuth psi of blade 1 (psi = 0 with blade 1 over the tail), so v(psi) = A cos(n psi -
//! phase). An RT&B system's tach-referenced phase differs by a fixed offset per aircraft (the
//! tach's azimuth and the sensor's sign): convert before diagnosing. A clock angle (hours, 12 =
//! 0 deg, 3 = 90 deg) is accepted instead of degrees.
//!
//! JSON:
//! ```json
//! {"regimes": [{"speed_kt": 80,
//!   "vibration": [{"sensor": "copilot_vertical", "harmonic": 1, "magnitude_in_s": 0.42, "phase_deg": 35}],
//!   "track": [{"blade": 1, "flap_in": -1.2, "lag_in": 0.9}]}]}
//! ```
//! CSV (header required; `type` is `vibration` or `track`; unused fields empty):
//! ```text
//! speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in
//! 80,vibration,copilot_vertical,1,0.42,35,,,,
//! 80,track,,,,,,1,-1.2,0.9
//! ```

use std::path::{Path, PathBuf};

/// One vibration reading.
#[derive(Clone, Debug, PartialEq)]
pub struct Vibration {
    pub sensor: String,
    pub harmonic: u32,
    pub magnitude_in_s: f64,
    pub phase_deg: f64,
}

/// One blade's track reading: deviation from the blade mean, in (flap up, lag lead).
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub blade: u32,
    pub flap_in: f64,
    pub lag_in: f64,
}

/// One flight regime of a record.
#[derive(Clone, Debug, PartialEq)]
pub struct Regime {
    pub speed_kt: f64,
    pub vibration: Vec<Vibration>,
    pub track: Vec<Track>,
}

/// A reduced record.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub regimes: Vec<Regime>,
}

impl Regime {
    /// The regime a simulated case would report: 1/rev seat velocity at `sensors` and every
    /// blade's track (what an RT&B system measures), without noise.
    pub fn from_case(r: &crate::case::CaseResult, speed_kt: f64, sensors: &[&str]) -> Regime {
        use crate::units::M_PER_IN;
        let vibration = r
            .stations
            .iter()
            .filter(|s| sensors.contains(&s.name.as_str()))
            .map(|s| {
                let h = s.velocity_m_s[0].scaled(1.0 / M_PER_IN);
                Vibration {
                    sensor: s.name.clone(),
                    harmonic: 1,
                    magnitude_in_s: h.magnitude(),
                    phase_deg: h.phase_deg(),
                }
            })
            .collect();
        let track = r
            .track
            .iter()
            .map(|t| Track {
                blade: t.blade as u32,
                flap_in: t.flap_m / M_PER_IN,
                lag_in: t.lag_m / M_PER_IN,
            })
            .collect();
        Regime {
            speed_kt,
            vibration,
            track,
        }
    }
}

/// Why a record could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{}: cannot read: {error}", file.display())]
    Io {
        file: PathBuf,
        error: std::io::Error,
    },
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        file: PathBuf,
        line: Option<u64>,
        message: String,
    },
}

fn invalid(file: &Path, line: Option<u64>, message: impl Into<String>) -> RecordError {
    RecordError::Invalid {
        file: file.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Reads a record, JSON (`.json`) or CSV (anything else).
pub fn load(path: &Path) -> Result<Record, RecordError> {
    let bytes = std::fs::read(path).map_err(|error| RecordError::Io {
        file: path.to_path_buf(),
        error,
    })?;
    parse(path, &bytes)
}

/// A record already read: JSON when `path` ends in `.json`, CSV otherwise.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Record, RecordError> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        parse_json(path, bytes)
    } else {
        parse_csv(path, bytes)
    }
}

fn finite(file: &Path, line: Option<u64>, what: &str, v: f64) -> Result<f64, RecordError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(
            file,
            line,
            format!("{what}: must be a finite number, got {v}"),
        ))
    }
}

fn clock_to_deg(file: &Path, line: Option<u64>, h: f64) -> Result<f64, RecordError> {
    if !(h.is_finite() && (0.0..=12.0).contains(&h)) {
        return Err(invalid(
            file,
            line,
            format!("phase_clock: hours must lie in [0, 12], got {h}"),
        ));
    }
    Ok(30.0 * (h % 12.0))
}

fn check(file: &Path, r: Record) -> Result<Record, RecordError> {
    if r.regimes.is_empty() {
        return Err(invalid(file, None, "the record has no regime"));
    }
    for g in &r.regimes {
        if !(g.speed_kt.is_finite() && (0.0..=250.0).contains(&g.speed_kt)) {
            return Err(invalid(
                file,
                None,
                format!("speed_kt {} outside [0, 250]", g.speed_kt),
            ));
        }
        if g.vibration.is_empty() && g.track.is_empty() {
            return Err(invalid(
                file,
                None,
                format!("the regime at {} kt has no readings", g.speed_kt),
            ));
        }
    }
    Ok(r)
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JRecord {
    regimes: Vec<JRegime>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JRegime {
    speed_kt: f64,
    #[serde(default)]
    vibration: Vec<JVibration>,
    #[serde(default)]
    track: Vec<JTrack>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JVibration {
    sensor: String,
    harmonic: u32,
    magnitude_in_s: f64,
    phase_deg: Option<f64>,
    phase_clock: Option<f64>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JTrack {
    blade: u32,
    flap_in: f64,
    lag_in: f64,
}

/// Parses a JSON record.
pub fn parse_json(file: &Path, bytes: &[u8]) -> Result<Record, RecordError> {
    let j: JRecord = serde_json::from_slice(bytes)
        .map_err(|e| invalid(file, Some(e.line() as u64), e.to_string()))?;
    let mut regimes = Vec::new();
    for g in j.regimes {
        let mut vibration = Vec::new();
        for v in g.vibration {
            let phase_deg = match (v.phase_deg, v.phase_clock) {
                (Some(p), None) => finite(file, None, "phase_deg", p)?,
                (None, Some(h)) => clock_to_deg(file, None, h)?,
                _ => {
                    return Err(invalid(
                        file,
                        None,
                        format!("{}: give phase_deg or phase_clock (one of them)", v.sensor),
                    ));
                }
            };
            vibration.push(Vibration {
                sensor: v.sensor,
                harmonic: v.harmonic,
                magnitude_in_s: finite(file, None, "magnitude_in_s", v.magnitude_in_s)?.abs(),
                phase_deg,
            });
        }
        let mut track = Vec::new();
        for t in g.track {
            track.push(Track {
                blade: t.blade,
                flap_in: finite(file, None, "flap_in", t.flap_in)?,
                lag_in: finite(file, None, "lag_in", t.lag_in)?,
            });
        }
        regimes.push(Regime {
            speed_kt: finite(file, None, "speed_kt", g.speed_kt)?,
            vibration,
            track,
        });
    }
    check(file, Record { regimes })
}

const CSV_HEADER: [&str; 10] = [
    "speed_kt",
    "type",
    "sensor",
    "harmonic",
    "magnitude_in_s",
    "phase_deg",
    "phase_clock",
    "blade",
    "flap_in",
    "lag_in",
];

/// The CSV reader of records: fields trimmed, `#` lines comments.
pub(crate) fn csv_reader(bytes: &[u8]) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes)
}

/// Parses a CSV record.
pub fn parse_csv(file: &Path, bytes: &[u8]) -> Result<Record, RecordError> {
    let mut rdr = csv_reader(bytes);
    let header = rdr
        .headers()
        .map_err(|e| invalid(file, Some(1), e.to_string()))?
        .clone();
    let cols: Vec<&str> = header.iter().collect();
    if cols != CSV_HEADER {
        return Err(invalid(
            file,
            Some(1),
            format!("the header must be {}", CSV_HEADER.join(",")),
        ));
    }
    let mut regimes: Vec<Regime> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line());
            invalid(file, line, e.to_string())
        })?;
        let line = rec.position().map(|p| p.line());
        let get = |i: usize| rec.get(i).unwrap_or("");
        let num = |i: usize| -> Result<f64, RecordError> {
            let s = get(i);
            let v: f64 = s.parse().map_err(|_| {
                invalid(
                    file,
                    line,
                    format!("{}: {s:?} is not a number", CSV_HEADER[i]),
                )
            })?;
            finite(file, line, CSV_HEADER[i], v)
        };
        let speed = num(0)?;
        let idx = match regimes.iter().position(|g| g.speed_kt == speed) {
            Some(i) => i,
            None => {
                regimes.push(Regime {
                    speed_kt: speed,
                    vibration: Vec::new(),
                    track: Vec::new(),
                });
                regimes.len() - 1
            }
        };
        match get(1) {
            "vibration" => {
                let sensor = get(2).to_string();
                if sensor.is_empty() {
                    return Err(invalid(file, line, "sensor: empty"));
                }
                let harmonic = get(3).parse::<u32>().map_err(|_| {
                    invalid(
                        file,
                        line,
                        format!("harmonic: {:?} is not a whole number", get(3)),
                    )
                })?;
                let phase_deg = match (get(5).is_empty(), get(6).is_empty()) {
                    (false, true) => num(5)?,
                    (true, false) => clock_to_deg(file, line, num(6)?)?,
                    _ => {
                        return Err(invalid(
                            file,
                            line,
                            "give phase_deg or phase_clock (one of them)",
                        ));
                    }
                };
                regimes[idx].vibration.push(Vibration {
                    sensor,
                    harmonic,
                    magnitude_in_s: num(4)?.abs(),
                    phase_deg,
                });
            }
            "track" => {
                let blade = get(7).parse::<u32>().map_err(|_| {
                    invalid(
                        file,
                        line,
                        format!("blade: {:?} is not a blade number", get(7)),
                    )
                })?;
                regimes[idx].track.push(Track {
                    blade,
                    flap_in: num(8)?,
                    lag_in: num(9)?,
                });
            }
            other => {
                return Err(invalid(
                    file,
                    line,
                    format!("type: {other:?} is neither vibration nor track"),
                ));
            }
        }
    }
    check(file, Record { regimes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_json_agree() {
        let csv = "speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n\
                   80,vibration,copilot_vertical,1,0.42,,3,,,\n80,track,,,,,,1,-1.2,0.9\n";
        let a = parse_csv(Path::new("r.csv"), csv.as_bytes()).unwrap();
        let json = r#"{"regimes":[{"speed_kt":80,"vibration":[{"sensor":"copilot_vertical","harmonic":1,"magnitude_in_s":0.42,"phase_deg":90}],"track":[{"blade":1,"flap_in":-1.2,"lag_in":0.9}]}]}"#;
        let b = parse_json(Path::new("r.json"), json.as_bytes()).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn errors_name_the_line() {
        let csv = "speed_kt,type,sensor,harmonic,magnitude_in_s,phase_deg,phase_clock,blade,flap_in,lag_in\n\
                   80,vibration,copilot_vertical,1,NaN,30,,,,\n";
        let e = parse_csv(Path::new("r.csv"), csv.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.csv:2: magnitude_in_s"), "{e}");
    }
}
