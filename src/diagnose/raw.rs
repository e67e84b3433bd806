//! Raw vibration records: accelerometer time series with a once-per-rev tach pulse, reduced to
//! harmonics by tach-synchronous averaging.
//!
//! CSV with a header: `time_s`, then one column per accelerometer named `SENSOR_g` (vertical
//! acceleration in g, e.g. `copilot_vertical_g`), then `tach` (a pulse channel: a rising edge
//! through half its range marks each revolution). Steps:
//!
//! 1. Rising edges of the tach, interpolated between samples: revolution k spans
//!    [t_k, t_{k+1}); at least 4 whole revolutions are required.
//! 2. Shaft angle within revolution k: theta = 2 pi (t - t_k) / (t_{k+1} - t_k), so a rotor speed
//!    that varies from one revolution to the next (tach jitter) is followed.
//! 3. Each channel resampled at `SAMPLES_PER_REV` equal angles per revolution (linear in time)
//!    and averaged over the revolutions (synchronous averaging: what is not a rotor harmonic
//!    averages out).
//! 4. Single-bin DFT per harmonic n: c_n = (2/N) sum_m x_m e^{-i n theta_m}, so x = a cos n theta
//!    + b sin n theta gives c_n = a - i b: cos = Re c_n, sin = -Im c_n (the crate's convention).
//! 5. Phase reference: theta = 0 at the tach pulse; with the tach firing when blade 1 is at
//!    azimuth psi_t (`tach_azimuth_deg`; 0: blade 1 over the tail), psi = theta + psi_t and a
//!    harmonic's phase in psi is its phase in theta plus n psi_t.
//! 6. Velocity from acceleration at n Omega (Omega from the mean revolution time):
//!    v^ = a^ / (i n Omega), reported in in/s.

use std::path::Path;

use super::record::{RecordError, Regime, Vibration};
use crate::harmonics::Harmonic;
use crate::units::{G_M_PER_S2, M_PER_IN};

/// Equal-angle samples per revolution for the synchronous average.
pub const SAMPLES_PER_REV: usize = 128;

/// A raw record: sample times, channels (name without `_g`, values in g), tach.
#[derive(Clone, Debug, PartialEq)]
pub struct Raw {
    pub time_s: Vec<f64>,
    pub channels: Vec<(String, Vec<f64>)>,
    pub tach: Vec<f64>,
}

fn bad(file: &Path, line: Option<u64>, m: impl Into<String>) -> RecordError {
    RecordError::Invalid {
        file: file.to_path_buf(),
        line,
        message: m.into(),
    }
}

/// Whether a CSV header is a raw record's (it starts with `time_s`).
pub fn is_raw(bytes: &[u8]) -> bool {
    bytes.starts_with(b"time_s")
}

/// Parses a raw CSV record.
pub fn parse_csv(file: &Path, bytes: &[u8]) -> Result<Raw, RecordError> {
    let mut rdr = super::record::csv_reader(bytes);
    let header = rdr
        .headers()
        .map_err(|e| bad(file, Some(1), e.to_string()))?
        .clone();
    let cols: Vec<String> = header.iter().map(String::from).collect();
    if cols.first().map(String::as_str) != Some("time_s") {
        return Err(bad(file, Some(1), "the first column must be time_s"));
    }
    let tach_col = cols.iter().position(|c| c == "tach").ok_or_else(|| {
        bad(
            file,
            Some(1),
            "no tach column: a once-per-rev pulse channel `tach` is required",
        )
    })?;
    let mut channel_cols = Vec::new();
    for (j, c) in cols.iter().enumerate().skip(1) {
        if j == tach_col {
            continue;
        }
        let name = c.strip_suffix("_g").ok_or_else(|| {
            bad(
                file,
                Some(1),
                format!("column {c:?}: accelerometer columns are SENSOR_g (acceleration in g)"),
            )
        })?;
        channel_cols.push((j, name.to_string()));
    }
    if channel_cols.is_empty() {
        return Err(bad(file, Some(1), "no accelerometer column (SENSOR_g)"));
    }
    let mut raw = Raw {
        time_s: Vec::new(),
        channels: channel_cols
            .iter()
            .map(|(_, n)| (n.clone(), Vec::new()))
            .collect(),
        tach: Vec::new(),
    };
    for rec in rdr.records() {
        let rec = rec.map_err(|e| bad(file, e.position().map(|p| p.line()), e.to_string()))?;
        let line = rec.position().map(|p| p.line());
        let num = |j: usize| -> Result<f64, RecordError> {
            let s = rec.get(j).unwrap_or("");
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(
                    file,
                    line,
                    format!("{}: {s:?} is not a finite number", cols[j]),
                )),
            }
        };
        let t = num(0)?;
        if raw.time_s.last().is_some_and(|&p| t <= p) {
            return Err(bad(file, line, "time_s must increase"));
        }
        raw.time_s.push(t);
        raw.tach.push(num(tach_col)?);
        for (k, (j, _)) in channel_cols.iter().enumerate() {
            let v = num(*j)?;
            raw.channels[k].1.push(v);
        }
    }
    Ok(raw)
}

/// Rising edges of the tach through half its range, interpolated in time.
pub fn tach_edges(time_s: &[f64], tach: &[f64]) -> Vec<f64> {
    let (lo, hi) = tach
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Vec::new();
    }
    let mid = 0.5 * (lo + hi);
    let mut out = Vec::new();
    for i in 1..tach.len() {
        if tach[i - 1] < mid && tach[i] >= mid {
            let f = (mid - tach[i - 1]) / (tach[i] - tach[i - 1]);
            out.push(time_s[i - 1] + f * (time_s[i] - time_s[i - 1]));
        }
    }
    out
}

fn interp(time_s: &[f64], x: &[f64], t: f64, hint: &mut usize) -> f64 {
    while *hint + 1 < time_s.len() && time_s[*hint + 1] < t {
        *hint += 1;
    }
    let i = (*hint).min(time_s.len().saturating_sub(2));
    let (t0, t1) = (time_s[i], time_s[i + 1]);
    let f = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    x[i] + f * (x[i + 1] - x[i])
}

/// Per channel: its name and harmonics 1..=n.
pub type ChannelHarmonics = Vec<(String, Vec<Harmonic>)>;

/// Harmonics 1..=`n_max` of each channel by tach-synchronous averaging, in the shaft angle
/// theta (0 at the tach), and the mean rotor speed (rad/s).
pub fn synchronous_harmonics(raw: &Raw, n_max: usize) -> Result<(ChannelHarmonics, f64), String> {
    let edges = tach_edges(&raw.time_s, &raw.tach);
    if edges.len() < 5 {
        return Err(format!(
            "the tach shows {} whole revolution(s); at least 4 are needed",
            edges.len().saturating_sub(1)
        ));
    }
    let revs = edges.len() - 1;
    let period = (edges[revs] - edges[0]) / revs as f64;
    let omega = 2.0 * std::f64::consts::PI / period;
    let m = SAMPLES_PER_REV;
    let mut out = Vec::new();
    for (name, x) in &raw.channels {
        let mut avg = vec![0.0; m];
        let mut hint = 0;
        for k in 0..revs {
            let (a, b) = (edges[k], edges[k + 1]);
            for (j, v) in avg.iter_mut().enumerate() {
                let t = a + (b - a) * j as f64 / m as f64;
                *v += interp(&raw.time_s, x, t, &mut hint);
            }
        }
        for v in &mut avg {
            *v /= revs as f64;
        }
        out.push((
            name.clone(),
            crate::harmonics::analyze(&avg, n_max)[1..].to_vec(),
        ));
    }
    Ok((out, omega))
}

/// A raw record reduced to a regime: velocity harmonics 1..=`n_max` per channel in the
/// simulation's phase convention.
pub fn reduce(
    file: &Path,
    raw: &Raw,
    speed_kt: f64,
    tach_azimuth_deg: f64,
    n_max: usize,
) -> Result<Regime, RecordError> {
    let (h, omega) = synchronous_harmonics(raw, n_max).map_err(|m| bad(file, None, m))?;
    let mut vibration = Vec::new();
    for (name, hs) in h {
        for a in hs {
            let n = a.n as f64;
            // Acceleration in g -> m/s^2, velocity = a / (i n Omega), then in/s.
            let (re, im) = (a.cos * G_M_PER_S2, -a.sin * G_M_PER_S2);
            let w = n * omega;
            let (vre, vim) = (im / w, -re / w);
            let v = Harmonic {
                n: a.n,
                cos: vre / M_PER_IN,
                sin: -vim / M_PER_IN,
            };
            vibration.push(Vibration {
                sensor: name.clone(),
                harmonic: a.n as u32,
                magnitude_in_s: v.magnitude(),
                phase_deg: crate::units::wrap_deg(v.phase_deg() + n * tach_azimuth_deg),
            });
        }
    }
    Ok(Regime {
        speed_kt,
        vibration,
        track: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic record: a cos(n theta - phi) in g on one channel, rotor speed varying by
    /// +/-0.5 % from one revolution to the next, sampled at 1024 Hz.
    fn synthetic(amp: f64, phase_deg: f64, n: f64, revs: usize) -> Raw {
        let omega0 = 27.0;
        let mut edges = vec![0.0];
        for k in 0..revs + 1 {
            let jitter = 1.0 + 0.005 * ((k as f64 * 2.3).sin());
            edges.push(edges[k] + 2.0 * std::f64::consts::PI / (omega0 * jitter));
        }
        let fs = 1024.0;
        let mut raw = Raw {
            time_s: vec![],
            channels: vec![("s".into(), vec![])],
            tach: vec![],
        };
        let mut t = 0.0;
        let mut k = 0;
        while t < edges[revs + 1] {
            while t >= edges[k + 1] {
                k += 1;
            }
            let theta = 2.0 * std::f64::consts::PI * (t - edges[k]) / (edges[k + 1] - edges[k]);
            raw.time_s.push(t);
            raw.channels[0]
                .1
                .push(amp * (n * theta - phase_deg.to_radians()).cos());
            raw.tach.push(if theta < 0.3 { 5.0 } else { 0.0 });
            t += 1.0 / fs;
        }
        raw
    }

    #[test]
    fn a_known_harmonic_round_trips_through_the_tach_average() {
        let raw = synthetic(0.05, 40.0, 1.0, 20);
        let (h, omega) = synchronous_harmonics(&raw, 4).unwrap();
        let a = h[0].1[0];
        // Magnitude and phase to 0.5 % and 0.5 deg (linear interpolation at 1024 Hz, 38 samples
        // per revolution, and the edge interpolation of a pulse).
        assert!((a.magnitude() - 0.05).abs() < 0.005 * 0.05, "{a:?}");
        assert!((a.phase_deg() - 40.0).abs() < 0.5, "{a:?}");
        assert!(h[0].1[1].magnitude() < 1e-3 * 0.05);
        assert!((omega - 27.0).abs() < 0.1, "{omega}");
    }

    #[test]
    fn too_few_revolutions_is_an_error() {
        let raw = synthetic(0.05, 0.0, 1.0, 3);
        assert!(
            synchronous_harmonics(&raw, 2)
                .unwrap_err()
                .contains("at least 4")
        );
    }
}
