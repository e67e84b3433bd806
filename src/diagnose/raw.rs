//! Raw vibration records: accelerometer time series with a once-per-rev tach pulse or a rotor
//! azimuth channel, reduced to harmonics by synchronous averaging.
//!
//! CSV with a header, or Parquet (Float64 or Float32 columns), the columns in any order and
//! their names compared without regard to case (a Universal File of datasets 58, ASCII or binary,
//! one per channel, is recognized by its content and mapped to the same record by
//! [`super::uff58`]): `time_s`; one column per accelerometer named
//! `SENSOR_g` (acceleration in g) or `SENSOR_m_s2` (in m/s^2), e.g. `copilot_vertical_g`, or an
//! RT&B channel `A_g` that the record's `channels` map names ([`super::record`]); and the
//! reference, either `tach` (a pulse channel: a rising edge through half its range marks each
//! revolution) or `azimuth_deg` (the azimuth of blade 1, deg, wrapping at 360). What a raw
//! record says of itself (its regime, tach azimuth, rotation, channels, tail number, date) is
//! in `# key: value` lines before a CSV's header or in a Parquet file's key-value metadata
//! ([`parquet_metadata`]), read by [`super::measured`]. Steps:
//!
//! 1. Revolution edges: rising edges of the tach, or the times blade 1's unwrapped azimuth
//!    passes a multiple of 360 deg, interpolated between samples; revolution k spans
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
//!    harmonic's phase in psi is its phase in theta plus n psi_t. With an azimuth channel
//!    theta is psi itself (psi_t = 0).
//! 6. Velocity from acceleration at n Omega (Omega from the mean revolution time):
//!    v^ = a^ / (i n Omega), reported in in/s.
//! 7. Quality: per channel the synchronous fraction ([`SyncAverage::sync_fraction`]), how
//!    much of the channel's variance over the revolutions its synchronous average keeps.
//!
//! Every sample is checked on reading, and an error names the CSV line (or the Parquet row,
//! counted from one) and the column: each value finite; `time_s` increasing and within +/-[`MAX_TIME_S`];
//! accelerations within +/-[`MAX_ACCEL_G`] g; `tach` within +/-[`MAX_TACH`]; `azimuth_deg`
//! within +/-[`MAX_AZIMUTH_DEG`]; the mean sample rate between [`MIN_SAMPLE_HZ`] and
//! [`MAX_SAMPLE_HZ`]; at most [`MAX_ROWS`] rows. The revolutions found must turn between
//! [`MIN_REV_HZ`] and [`MAX_REV_HZ`]. Parquet is read whatever its codec (Snappy, the pandas
//! and pyarrow default; gzip, LZ4, Brotli, Zstd or none).

use std::path::Path;

use super::record::{RecordError, Regime, Vibration};
use crate::harmonics::Harmonic;
use crate::units::{G_M_PER_S2, M_PER_IN};

/// Equal-angle samples per revolution for the synchronous average.
pub const SAMPLES_PER_REV: usize = 128;

/// Largest acceleration sample, g: above the full-scale range of the accelerometers RT&B and
/// HUMS systems use (10 to 50 g; 100 g for the hardest-wearing piezoelectric ones), and far
/// above any seat vibration (a tenth of a g is severe). A larger value is a bit flip or a unit
/// slip.
pub const MAX_ACCEL_G: f64 = 100.0;
/// Largest tach sample, any unit (volts, counts): a pulse channel is volts or ADC counts (a
/// 16-bit converter reads up to 65,536); a million leaves room and keeps the mid-level of the
/// edge detection exact.
pub const MAX_TACH: f64 = 1e6;
/// Largest azimuth sample, deg: a wrapping channel stays within one turn, and an unwrapped one
/// reaches 1e7 deg after 27,000 revolutions (nearly two hours of a main rotor).
pub const MAX_AZIMUTH_DEG: f64 = 1e7;
/// Largest sample time, s: 1e10 s holds a Unix time stamp (1.7e9 s now) with room; f64 still
/// resolves a microsecond there.
pub const MAX_TIME_S: f64 = 1e10;
/// Slowest mean sample rate, Hz: below it even the 4/rev of a 4.3 rev/s rotor (17 Hz) has fewer
/// than 6 samples per cycle; RT&B systems sample at hundreds of Hz or more. A record timed in
/// milliseconds where seconds are due reads as about 1 Hz.
pub const MIN_SAMPLE_HZ: f64 = 100.0;
/// Fastest mean sample rate, Hz: above any HUMS acquisition (gearbox channels reach 100 kHz).
pub const MAX_SAMPLE_HZ: f64 = 1e6;
/// Most rows of a raw record: 80 minutes at 10 kHz (a Parquet file can encode a constant column
/// of billions of rows in a few bytes).
pub const MAX_ROWS: usize = 50_000_000;
/// Slowest and fastest revolution, rev/s (30 and 3,000 rpm): main rotors turn at 180 to 420
/// rpm and tail rotors at 1,000 to 2,000.
pub const MIN_REV_HZ: f64 = 0.5;
pub const MAX_REV_HZ: f64 = 50.0;

/// What marks the revolutions.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// A once-per-rev pulse channel (any units).
    Tach(Vec<f64>),
    /// The azimuth of blade 1, deg (0 over the tail, wrapping at 360).
    AzimuthDeg(Vec<f64>),
}

/// A raw record: sample times, channels (name without the unit suffix, values in g), and the
/// revolution reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Raw {
    pub time_s: Vec<f64>,
    pub channels: Vec<(String, Vec<f64>)>,
    pub reference: Reference,
}

fn bad(file: &Path, line: Option<u64>, m: impl Into<String>) -> RecordError {
    RecordError::Invalid {
        file: file.to_path_buf(),
        line,
        message: m.into(),
    }
}

/// Whether a record's bytes are a raw record: a Parquet file, a Universal File
/// ([`super::uff58::is_uff`]), or a CSV whose header (read by the CSV reader, so quoted names
/// count) has a `time_s` column.
pub fn is_raw(bytes: &[u8]) -> bool {
    if is_parquet(bytes) || super::uff58::is_uff(bytes) {
        return true;
    }
    let json = bytes
        .iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_some_and(|&b| b == b'{' || b == b'[');
    !json
        && super::record::csv_reader(bytes)
            .headers()
            .is_ok_and(|h| h.iter().any(|c| c.trim().eq_ignore_ascii_case("time_s")))
}

fn is_parquet(bytes: &[u8]) -> bool {
    bytes.starts_with(b"PAR1")
}

/// Parses a raw record, CSV, Parquet or UFF58.
pub fn parse(file: &Path, bytes: &[u8]) -> Result<Raw, RecordError> {
    if is_parquet(bytes) {
        parse_parquet(file, bytes)
    } else if super::uff58::is_uff(bytes) {
        super::uff58::parse(file, bytes)
    } else {
        parse_csv(file, bytes)
    }
}

/// The roles of a raw record's columns, from their names.
struct Layout {
    time: usize,
    reference: (usize, bool),
    /// (column, channel name, factor to g).
    channels: Vec<(usize, String, f64)>,
}

impl Layout {
    /// The range of column `j`'s values in its own unit, and the unit.
    fn range(&self, j: usize) -> (f64, &'static str) {
        if j == self.time {
            (MAX_TIME_S, "s")
        } else if j == self.reference.0 {
            if self.reference.1 {
                (MAX_TACH, "")
            } else {
                (MAX_AZIMUTH_DEG, "deg")
            }
        } else {
            match self.channels.iter().find(|c| c.0 == j) {
                Some(c) if c.2 != 1.0 => (MAX_ACCEL_G / c.2, "m/s^2"),
                _ => (MAX_ACCEL_G, "g"),
            }
        }
    }
}

/// `name` without the unit suffix `suffix`, compared without regard to case (`A_G` is `A` in
/// g).
fn strip_unit<'a>(name: &'a str, suffix: &str) -> Option<&'a str> {
    let cut = name.len().checked_sub(suffix.len())?;
    (name.is_char_boundary(cut) && name[cut..].eq_ignore_ascii_case(suffix)).then(|| &name[..cut])
}

/// The roles of the columns `cols` (names compared without regard to case or surrounding
/// spaces, in any order).
fn layout(file: &Path, line: Option<u64>, cols: &[String]) -> Result<Layout, RecordError> {
    let find = |n: &str| {
        let mut at = cols
            .iter()
            .enumerate()
            .filter(|(_, c)| c.trim().eq_ignore_ascii_case(n))
            .map(|(j, _)| j);
        match (at.next(), at.next()) {
            (Some(j), None) => Ok(Some(j)),
            (None, _) => Ok(None),
            (Some(_), Some(_)) => Err(bad(
                file,
                line,
                format!("two {n} columns (names are compared without regard to case)"),
            )),
        }
    };
    let (tach, azimuth) = (find("tach")?, find("azimuth_deg")?);
    let time = find("time_s")?.ok_or_else(|| bad(file, line, "no time_s column"))?;
    let reference = match (tach, azimuth) {
        (Some(t), None) => (t, true),
        (None, Some(a)) => (a, false),
        (Some(_), Some(_)) => {
            return Err(bad(
                file,
                line,
                "both tach and azimuth_deg: give one revolution reference",
            ));
        }
        (None, None) => {
            return Err(bad(
                file,
                line,
                "no tach column: a once-per-rev pulse channel `tach` (or a blade 1 azimuth channel `azimuth_deg`) is required",
            ));
        }
    };
    let mut channels = Vec::new();
    for (j, c) in cols.iter().enumerate() {
        if j == time || j == reference.0 {
            continue;
        }
        let c = c.trim();
        let (name, factor) = if let Some(n) = strip_unit(c, "_m_s2") {
            (n, 1.0 / G_M_PER_S2)
        } else if let Some(n) = strip_unit(c, "_g") {
            (n, 1.0)
        } else {
            return Err(bad(
                file,
                line,
                format!(
                    "column {c:?}: accelerometer columns are SENSOR_g (g) or SENSOR_m_s2 (m/s^2), e.g. copilot_vertical_g or an RT&B channel A_g; other units are not accepted"
                ),
            ));
        };
        if name.is_empty() {
            return Err(bad(file, line, format!("column {c:?}: no sensor name")));
        }
        if let Some(first) = channels
            .iter()
            .find(|(_, n, _): &&(usize, String, f64)| n.eq_ignore_ascii_case(name))
        {
            return Err(bad(
                file,
                line,
                format!(
                    "columns {:?} and {c:?} are both channel {name} (names are compared without regard to case)",
                    cols[first.0].trim()
                ),
            ));
        }
        channels.push((j, name.to_string(), factor));
    }
    if channels.is_empty() {
        return Err(bad(
            file,
            line,
            "no accelerometer column (SENSOR_g or SENSOR_m_s2)",
        ));
    }
    Ok(Layout {
        time,
        reference,
        channels,
    })
}

/// Where a row is: a CSV line, or a Parquet row index (from 1).
#[derive(Clone, Copy)]
enum Place {
    Line(Option<u64>),
    Row(u64),
}

fn bad_at(file: &Path, at: Place, m: impl Into<String>) -> RecordError {
    match at {
        Place::Line(line) => bad(file, line, m),
        Place::Row(r) => bad(file, None, format!("row {r}: {}", m.into())),
    }
}

/// Builds the record from rows of numbers, checking each.
fn assemble(
    file: &Path,
    l: &Layout,
    cols: &[String],
    rows: impl Iterator<Item = Result<(Place, Vec<f64>), RecordError>>,
) -> Result<Raw, RecordError> {
    let mut time_s = Vec::new();
    let mut refv = Vec::new();
    let mut ch: Vec<Vec<f64>> = vec![Vec::new(); l.channels.len()];
    for row in rows {
        let (at, v) = row?;
        if let Some(j) = (0..v.len()).find(|&j| !v[j].is_finite()) {
            return Err(bad_at(
                file,
                at,
                format!("{}: {} is not a finite number", cols[j], v[j]),
            ));
        }
        for (j, &x) in v.iter().enumerate() {
            let (max, unit) = l.range(j);
            if x.abs() > max {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                return Err(bad_at(
                    file,
                    at,
                    format!(
                        "{}: {}{unit} is outside the physical range [-{max}, {max}]{unit}",
                        cols[j],
                        crate::input::show_number(x)
                    ),
                ));
            }
        }
        if time_s.len() >= MAX_ROWS {
            return Err(bad_at(
                file,
                at,
                format!("more than {MAX_ROWS} rows: split the record"),
            ));
        }
        let t = v[l.time];
        if time_s.last().is_some_and(|&p| t <= p) {
            return Err(bad_at(file, at, "time_s must increase"));
        }
        time_s.push(t);
        refv.push(v[l.reference.0]);
        for (k, (j, _, f)) in l.channels.iter().enumerate() {
            ch[k].push(v[*j] * f);
        }
    }
    if let Some(why) = sample_rate_problem(&time_s) {
        return Err(bad(
            file,
            None,
            format!("time_s: {why} (is time_s in seconds?)"),
        ));
    }
    Ok(Raw {
        time_s,
        channels: l.channels.iter().map(|c| c.1.clone()).zip(ch).collect(),
        reference: if l.reference.1 {
            Reference::Tach(refv)
        } else {
            Reference::AzimuthDeg(refv)
        },
    })
}

/// Why the mean sample rate of increasing sample times is not one a raw record may have
/// (between [`MIN_SAMPLE_HZ`] and [`MAX_SAMPLE_HZ`]), None when it is (or there are fewer
/// than two samples).
pub(crate) fn sample_rate_problem(time_s: &[f64]) -> Option<String> {
    let (&t0, &t1) = (time_s.first()?, time_s.last()?);
    if time_s.len() < 2 {
        return None;
    }
    let rate = (time_s.len() - 1) as f64 / (t1 - t0);
    (!(MIN_SAMPLE_HZ..=MAX_SAMPLE_HZ).contains(&rate)).then(|| {
        format!(
            "a mean sample rate of {} Hz is outside [{MIN_SAMPLE_HZ}, {MAX_SAMPLE_HZ}] Hz",
            if rate.abs() < 1e15 {
                format!("{rate:.4}")
            } else {
                crate::input::show_number(rate)
            }
        )
    })
}

/// Parses a raw CSV record.
pub fn parse_csv(file: &Path, bytes: &[u8]) -> Result<Raw, RecordError> {
    let mut rdr = super::record::csv_reader(bytes);
    let header = rdr
        .headers()
        .map_err(|e| bad(file, Some(1), e.to_string()))?
        .clone();
    let cols: Vec<String> = header.iter().map(String::from).collect();
    let l = layout(file, Some(1), &cols)?;
    let rows = rdr.records().map(|rec| {
        let rec = rec.map_err(|e| bad(file, e.position().map(|p| p.line()), e.to_string()))?;
        let line = rec.position().map(|p| p.line());
        let v = (0..cols.len())
            .map(|j| {
                let s = rec.get(j).unwrap_or("");
                s.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(file, line, format!("{}: {s:?} is not a number", cols[j])))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        Ok((Place::Line(line), v))
    });
    assemble(file, &l, &cols, rows)
}

/// Parses a raw Parquet record (rows are named by their index, from 1, in errors). The
/// decoder's own panics on malformed files (which fuzzing finds in the `parquet` crate) are
/// caught and reported as an unreadable file; the footer's column ranges are checked before
/// any is read.
pub fn parse_parquet(file: &Path, bytes: &[u8]) -> Result<Raw, RecordError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parquet_rows(file, bytes))) {
        Ok(r) => r,
        Err(p) => {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "the decoder failed".into());
            Err(bad(
                file,
                None,
                format!("not a readable Parquet file: {why}"),
            ))
        }
    }
}

fn parquet_rows(file: &Path, bytes: &[u8]) -> Result<Raw, RecordError> {
    use crate::arrow::array::{Array, Float32Array, Float64Array};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let pq =
        |e: &dyn std::fmt::Display| bad(file, None, format!("not a readable Parquet file: {e}"));
    let builder = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::copy_from_slice(bytes))
        .map_err(|e| pq(&e))?;
    // Every column chunk within the file (the decoder asserts rather than errs on some).
    for rg in builder.metadata().row_groups() {
        for c in rg.columns() {
            let start = c.dictionary_page_offset().unwrap_or(c.data_page_offset());
            let len = c.compressed_size();
            if start < 0 || len < 0 || start.saturating_add(len) > bytes.len() as i64 {
                return Err(pq(&format!(
                    "column {} spans bytes {start}..{} of a {}-byte file",
                    c.column_path(),
                    start.saturating_add(len),
                    bytes.len()
                )));
            }
        }
    }
    let cols: Vec<String> = builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let l = layout(file, None, &cols)?;
    let n_rows = builder.metadata().file_metadata().num_rows();
    if !(0..=MAX_ROWS as i64).contains(&n_rows) {
        return Err(bad(
            file,
            None,
            format!("{n_rows} rows: a raw record has at most {MAX_ROWS}; split the record"),
        ));
    }
    let reader = builder.build().map_err(|e| pq(&e))?;
    let mut rows = Vec::new();
    let mut n = 0u64;
    for batch in reader {
        let batch = batch.map_err(|e| pq(&e))?;
        let mut columns = Vec::with_capacity(cols.len());
        for (j, c) in batch.columns().iter().enumerate() {
            let v: Vec<Option<f64>> = if let Some(a) = c.as_any().downcast_ref::<Float64Array>() {
                (0..a.len())
                    .map(|i| a.is_valid(i).then(|| a.value(i)))
                    .collect()
            } else if let Some(a) = c.as_any().downcast_ref::<Float32Array>() {
                (0..a.len())
                    .map(|i| a.is_valid(i).then(|| f64::from(a.value(i))))
                    .collect()
            } else {
                return Err(bad(
                    file,
                    None,
                    format!(
                        "column {}: type {} (Float64 or Float32 expected)",
                        cols[j],
                        c.data_type()
                    ),
                ));
            };
            columns.push(v);
        }
        for i in 0..batch.num_rows() {
            n += 1;
            let mut v = Vec::with_capacity(cols.len());
            for (j, c) in columns.iter().enumerate() {
                match c[i] {
                    Some(x) => v.push(x),
                    None => {
                        return Err(bad(file, None, format!("row {n}: {} is null", cols[j])));
                    }
                }
            }
            rows.push(Ok((Place::Row(n), v)));
        }
    }
    assemble(file, &l, &cols, rows.into_iter())
}

/// The key-value metadata of a Parquet file's footer (where a writer such as pyarrow's
/// `schema.with_metadata` puts a record's tach azimuth, regime, channels, ...), read without
/// decoding any column; empty when the footer cannot be read (its columns' reader then says
/// why) or a decoder panic is met (caught).
pub fn parquet_metadata(bytes: &[u8]) -> Vec<(String, String)> {
    let footer = || -> Option<Vec<(String, String)>> {
        let n = bytes.len();
        if n < 12 || !bytes.ends_with(b"PAR1") {
            return None;
        }
        let len = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().ok()?) as usize;
        let start = (n - 8).checked_sub(len)?;
        let md =
            parquet::file::metadata::ParquetMetaDataReader::decode_metadata(&bytes[start..n - 8])
                .ok()?;
        Some(
            md.file_metadata()
                .key_value_metadata()
                .map(|kv| {
                    kv.iter()
                        .filter_map(|k| Some((k.key.clone(), k.value.clone()?)))
                        .collect()
                })
                .unwrap_or_default(),
        )
    };
    std::panic::catch_unwind(footer)
        .ok()
        .flatten()
        .unwrap_or_default()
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

/// The times blade 1's azimuth passes 0 (mod 360), interpolated on the unwrapped azimuth.
pub fn azimuth_edges(time_s: &[f64], azimuth_deg: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    let mut prev = match azimuth_deg.first() {
        Some(&a) => a,
        None => return out,
    };
    for i in 1..azimuth_deg.len() {
        let step = (azimuth_deg[i] - azimuth_deg[i - 1] + 180.0).rem_euclid(360.0) - 180.0;
        let next = prev + step;
        let (k0, k1) = ((prev / 360.0).floor(), (next / 360.0).floor());
        if k1 > k0 && step > 0.0 {
            let at = 360.0 * k1;
            let f = (at - prev) / step;
            out.push(time_s[i - 1] + f * (time_s[i] - time_s[i - 1]));
        }
        prev = next;
    }
    out
}

/// The revolution edges of a record.
pub fn edges(raw: &Raw) -> Vec<f64> {
    match &raw.reference {
        Reference::Tach(p) => tach_edges(&raw.time_s, p),
        Reference::AzimuthDeg(a) => azimuth_edges(&raw.time_s, a),
    }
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

/// A record's synchronous average: per channel its harmonics and how synchronous it is.
#[derive(Clone, Debug, PartialEq)]
pub struct SyncAverage {
    /// Per channel: its name and acceleration harmonics 1..=n (g, in the shaft angle theta,
    /// 0 at the tach).
    pub harmonics: ChannelHarmonics,
    /// Per channel, in the order of `harmonics`: the synchronous fraction, sqrt(var_sync /
    /// var_total), where var_total is the variance of the channel's equal-angle samples over
    /// all the revolutions and var_sync that of their synchronous average (the mean over the
    /// revolutions at each angle). The total variance is the synchronous one plus the mean
    /// variance across revolutions at each angle, so the fraction lies in [0, 1]: 1 when every
    /// revolution is the same (all the vibration is a rotor harmonic), near 0 when what the
    /// channel carries is not synchronous with the rotor (noise, other shafts' orders), about
    /// 1 / sqrt(revolutions) for white noise alone. A constant channel has nothing to average
    /// and is given 1.
    pub sync_fraction: Vec<f64>,
    /// Whole revolutions averaged.
    pub revolutions: usize,
    /// Mean rotor speed, rad/s (from the mean revolution time).
    pub omega_rad_s: f64,
}

/// Harmonics 1..=`n_max` of each channel by tach-synchronous averaging, in the shaft angle
/// theta (0 at the tach), and the mean rotor speed (rad/s).
pub fn synchronous_harmonics(raw: &Raw, n_max: usize) -> Result<(ChannelHarmonics, f64), String> {
    synchronous_average(raw, n_max).map(|a| (a.harmonics, a.omega_rad_s))
}

/// The synchronous average of every channel ([`SyncAverage`]): harmonics 1..=`n_max` in the
/// shaft angle theta (0 at the tach), the synchronous fraction, the revolutions and the mean
/// rotor speed.
pub fn synchronous_average(raw: &Raw, n_max: usize) -> Result<SyncAverage, String> {
    let edges = edges(raw);
    if edges.len() < 5 {
        return Err(format!(
            "the {} shows {} whole revolution(s); at least 4 are needed",
            match raw.reference {
                Reference::Tach(_) => "tach",
                Reference::AzimuthDeg(_) => "azimuth channel",
            },
            edges.len().saturating_sub(1)
        ));
    }
    let revs = edges.len() - 1;
    let period = (edges[revs] - edges[0]) / revs as f64;
    let omega = 2.0 * std::f64::consts::PI / period;
    if !(period.is_finite() && (MIN_REV_HZ..=MAX_REV_HZ).contains(&(1.0 / period))) {
        return Err(format!(
            "the revolutions take {} s on average ({} rev/s), outside [{MIN_REV_HZ}, {MAX_REV_HZ}] rev/s: not a rotor (is time_s in seconds, the reference a once-per-rev signal?)",
            crate::input::show_number(period),
            crate::input::show_number(1.0 / period)
        ));
    }
    let m = SAMPLES_PER_REV;
    let mut out = Vec::new();
    let mut fraction = Vec::new();
    for (name, x) in &raw.channels {
        let mut avg = vec![0.0; m];
        let mut hint = 0;
        // Sums of the samples less the first one (a shift that keeps a large steady part, a
        // 1 g offset, from swamping the variance in rounding).
        let shift = x.first().copied().unwrap_or(0.0);
        let (mut sum, mut sum2) = (0.0, 0.0);
        for k in 0..revs {
            let (a, b) = (edges[k], edges[k + 1]);
            for (j, v) in avg.iter_mut().enumerate() {
                let t = a + (b - a) * j as f64 / m as f64;
                let y = interp(&raw.time_s, x, t, &mut hint) - shift;
                *v += y;
                sum += y;
                sum2 += y * y;
            }
        }
        for v in &mut avg {
            *v /= revs as f64;
        }
        let count = (revs * m) as f64;
        let total = sum2 / count - (sum / count).powi(2);
        let mean = avg.iter().sum::<f64>() / m as f64;
        let sync = avg.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m as f64;
        fraction.push(if total > 0.0 {
            (sync / total).sqrt().clamp(0.0, 1.0)
        } else {
            1.0
        });
        out.push((
            name.clone(),
            crate::harmonics::analyze(&avg, n_max)[1..].to_vec(),
        ));
    }
    Ok(SyncAverage {
        harmonics: out,
        sync_fraction: fraction,
        revolutions: revs,
        omega_rad_s: omega,
    })
}

/// One harmonic of a channel as the raw path reduced it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedHarmonic {
    /// n/rev.
    pub n: u32,
    /// Acceleration magnitude, g.
    pub accel_g: f64,
    /// Velocity magnitude, in/s.
    pub velocity_in_s: f64,
    /// Velocity phase in the simulation's convention (the azimuth of blade 1), deg.
    pub phase_deg: f64,
    /// Velocity phase from the tach (the shaft angle theta; the azimuth of blade 1 for an
    /// azimuth channel), deg, as an RT&B system reads it.
    pub tach_phase_deg: f64,
}

/// One channel as the raw path reduced it.
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedChannel {
    /// The channel's name as in the record (the column name without its unit).
    pub name: String,
    pub harmonics: Vec<ReducedHarmonic>,
    /// See [`SyncAverage::sync_fraction`].
    pub sync_fraction: f64,
}

/// A raw record reduced: the regime the classifier gets and what the reduction found.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction {
    pub regime: Regime,
    pub channels: Vec<ReducedChannel>,
    pub revolutions: usize,
    /// Mean rotor speed, rad/s.
    pub omega_rad_s: f64,
    /// Mean sample rate, Hz.
    pub sample_hz: f64,
    /// Azimuth of blade 1 at the tach applied, deg (0 for an azimuth channel).
    pub tach_azimuth_deg: f64,
    /// The reference was a tach (true) or blade 1's azimuth (false).
    pub tach: bool,
}

/// A raw record reduced to a regime: velocity harmonics 1..=`n_max` per channel in the
/// simulation's phase convention (`tach_azimuth_deg` applies to a tach reference only).
pub fn reduce(
    file: &Path,
    raw: &Raw,
    speed_kt: f64,
    tach_azimuth_deg: f64,
    n_max: usize,
) -> Result<Regime, RecordError> {
    reduce_in_full(file, raw, speed_kt, tach_azimuth_deg, n_max).map(|r| r.regime)
}

/// [`reduce`], with what the reduction found ([`Reduction`]).
pub fn reduce_in_full(
    file: &Path,
    raw: &Raw,
    speed_kt: f64,
    tach_azimuth_deg: f64,
    n_max: usize,
) -> Result<Reduction, RecordError> {
    let avg = synchronous_average(raw, n_max).map_err(|m| bad(file, None, m))?;
    let omega = avg.omega_rad_s;
    // An azimuth channel is the azimuth of blade 1 itself.
    let tach = matches!(raw.reference, Reference::Tach(_));
    let tach_azimuth_deg = if tach { tach_azimuth_deg } else { 0.0 };
    let mut vibration = Vec::new();
    let mut channels = Vec::new();
    for ((name, hs), sync_fraction) in avg.harmonics.into_iter().zip(avg.sync_fraction) {
        let mut harmonics = Vec::new();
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
            let phase_deg = crate::units::wrap_deg(v.phase_deg() + n * tach_azimuth_deg);
            vibration.push(Vibration {
                sensor: name.clone(),
                harmonic: a.n as u32,
                magnitude_in_s: v.magnitude(),
                phase_deg,
            });
            harmonics.push(ReducedHarmonic {
                n: a.n as u32,
                accel_g: a.magnitude(),
                velocity_in_s: v.magnitude(),
                phase_deg,
                tach_phase_deg: v.phase_deg(),
            });
        }
        channels.push(ReducedChannel {
            name,
            harmonics,
            sync_fraction,
        });
    }
    let sample_hz = match (raw.time_s.first(), raw.time_s.last()) {
        (Some(&t0), Some(&t1)) if t1 > t0 => (raw.time_s.len() - 1) as f64 / (t1 - t0),
        _ => f64::NAN,
    };
    Ok(Reduction {
        regime: Regime {
            speed_kt,
            vibration,
            ..Regime::default()
        },
        channels,
        revolutions: avg.revolutions,
        omega_rad_s: omega,
        sample_hz,
        tach_azimuth_deg,
        tach,
    })
}

/// How to synthesize a raw record (for evaluation and tests).
#[derive(Clone, Debug, PartialEq)]
pub struct Synthesis {
    pub sample_hz: f64,
    pub revolutions: usize,
    /// Each revolution's speed is Omega (1 + jitter u), u uniform in [-1, 1].
    pub speed_jitter: f64,
    /// White noise on every sample, g (standard deviation).
    pub noise_g: f64,
    /// An azimuth channel rather than a tach pulse.
    pub azimuth: bool,
}

impl Default for Synthesis {
    fn default() -> Self {
        Synthesis {
            sample_hz: 1024.0,
            revolutions: 24,
            speed_jitter: 0.005,
            noise_g: 0.002,
            azimuth: false,
        }
    }
}

/// A raw record of channels given as acceleration harmonics (g, in the azimuth of blade 1) at a
/// mean rotor speed `omega_rad_s`; the tach fires (5 V for 0.2 rad) as blade 1 passes over the
/// tail, so `tach_azimuth_deg` = 0 reduces it.
pub fn synthesize(
    channels: &[(String, Vec<Harmonic>)],
    omega_rad_s: f64,
    s: &Synthesis,
    rng: &mut crate::hash::SplitMix64,
) -> Raw {
    use std::f64::consts::TAU;
    let mut edges = vec![0.0];
    for k in 0..s.revolutions {
        let u = 2.0 * rng.next_f64() - 1.0;
        edges.push(edges[k] + TAU / (omega_rad_s * (1.0 + s.speed_jitter * u)));
    }
    let mut time_s = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); channels.len()];
    let mut refv = Vec::new();
    let (mut i, mut k) = (0u64, 0);
    loop {
        let t = i as f64 / s.sample_hz;
        if t >= edges[s.revolutions] {
            break;
        }
        while t >= edges[k + 1] {
            k += 1;
        }
        let psi = TAU * (t - edges[k]) / (edges[k + 1] - edges[k]);
        time_s.push(t);
        for (v, (_, h)) in values.iter_mut().zip(channels) {
            v.push(crate::harmonics::synthesize(h, psi) + s.noise_g * rng.normal());
        }
        refv.push(if s.azimuth {
            psi.to_degrees()
        } else if psi < 0.2 {
            5.0
        } else {
            0.0
        });
        i += 1;
    }
    Raw {
        time_s,
        channels: channels.iter().map(|c| c.0.clone()).zip(values).collect(),
        reference: if s.azimuth {
            Reference::AzimuthDeg(refv)
        } else {
            Reference::Tach(refv)
        },
    }
}

impl Raw {
    /// The record as CSV in the format [`parse_csv`] reads (channels in g): times exact,
    /// accelerations to 1e-7 g, the reference to 1e-4.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let (name, r) = match &self.reference {
            Reference::Tach(v) => ("tach", v),
            Reference::AzimuthDeg(v) => ("azimuth_deg", v),
        };
        let mut s = String::from("time_s");
        for (c, _) in &self.channels {
            let _ = write!(s, ",{c}_g");
        }
        let _ = writeln!(s, ",{name}");
        for (i, t) in self.time_s.iter().enumerate() {
            // Shortest text that reads back to the same number: a time axis is kept exactly
            // (at 1,024 Hz, six decimals moved samples by up to 0.5 us).
            let _ = write!(s, "{t}");
            for (_, v) in &self.channels {
                let _ = write!(s, ",{:.7}", v[i]);
            }
            let _ = writeln!(s, ",{:.4}", r[i]);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic record: a cos(n theta - phi) in g on one channel, rotor speed varying by
    /// up to +/-0.5 % from one revolution to the next, sampled at 1024 Hz, no noise.
    fn synthetic(amp: f64, phase_deg: f64, n: usize, revs: usize, azimuth: bool) -> Raw {
        let p = phase_deg.to_radians();
        let h = Harmonic {
            n,
            cos: amp * p.cos(),
            sin: amp * p.sin(),
        };
        let s = Synthesis {
            revolutions: revs,
            noise_g: 0.0,
            azimuth,
            ..Synthesis::default()
        };
        synthesize(
            &[("s".into(), vec![h])],
            27.0,
            &s,
            &mut crate::hash::SplitMix64::new(7),
        )
    }

    #[test]
    fn a_known_harmonic_round_trips_through_the_tach_average() {
        for azimuth in [false, true] {
            let raw = synthetic(0.05, 40.0, 1, 20, azimuth);
            let (h, omega) = synchronous_harmonics(&raw, 4).unwrap();
            let a = h[0].1[0];
            // Magnitude and phase to 0.5 % and 0.5 deg (linear interpolation at 1024 Hz, 38
            // samples per revolution, and the edge interpolation of a pulse or an azimuth wrap).
            assert!((a.magnitude() - 0.05).abs() < 0.005 * 0.05, "{a:?}");
            assert!((a.phase_deg() - 40.0).abs() < 0.5, "{a:?}");
            assert!(h[0].1[1].magnitude() < 1e-3 * 0.05);
            assert!((omega - 27.0).abs() < 0.1, "{omega}");
        }
    }

    #[test]
    fn csv_and_parquet_read_the_same_record_and_units_convert() {
        let raw = synthetic(0.05, 40.0, 2, 6, true);
        let csv = raw.to_csv();
        let back = parse_csv(Path::new("r.csv"), csv.as_bytes()).unwrap();
        assert_eq!(back.time_s.len(), raw.time_s.len());
        assert!(matches!(back.reference, Reference::AzimuthDeg(_)));
        // The same record as Parquet, the channel in m/s^2 and Float32 time.
        use crate::arrow::array::{Float32Array, Float64Array};
        use crate::arrow::datatypes::{DataType, Field, Schema};
        let schema = std::sync::Arc::new(Schema::new(vec![
            Field::new("s_m_s2", DataType::Float64, false),
            Field::new("time_s", DataType::Float64, false),
            Field::new("azimuth_deg", DataType::Float32, false),
        ]));
        let Reference::AzimuthDeg(az) = &raw.reference else {
            unreachable!()
        };
        let batch = crate::arrow::array::RecordBatch::try_new(
            schema.clone(),
            vec![
                std::sync::Arc::new(Float64Array::from(
                    raw.channels[0]
                        .1
                        .iter()
                        .map(|g| g * G_M_PER_S2)
                        .collect::<Vec<_>>(),
                )),
                std::sync::Arc::new(Float64Array::from(raw.time_s.clone())),
                std::sync::Arc::new(Float32Array::from(
                    az.iter().map(|&a| a as f32).collect::<Vec<_>>(),
                )),
            ],
        )
        .unwrap();
        let mut bytes = Vec::new();
        let mut w = parquet::arrow::ArrowWriter::try_new(&mut bytes, schema, None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        assert!(is_raw(&bytes));
        let pq = parse(Path::new("r.parquet"), &bytes).unwrap();
        let (a, _) = synchronous_harmonics(&pq, 3).unwrap();
        let (b, _) = synchronous_harmonics(&back, 3).unwrap();
        assert_eq!(a[0].0, "s");
        // Float32 azimuth: 1e-7 relative of 360 deg; the harmonic agrees to 1e-4 of itself.
        assert!((a[0].1[1].cos - b[0].1[1].cos).abs() < 1e-4 * 0.05);
        assert!((a[0].1[1].magnitude() - 0.05).abs() < 0.005 * 0.05);
        // Bad columns: a unit we do not know, two references, none.
        for (header, why) in [
            ("time_s,s_mV,tach", "other units are not accepted"),
            ("time_s,s_g,tach,azimuth_deg", "both tach and azimuth_deg"),
            ("time_s,s_g", "no tach column"),
        ] {
            let text = format!("{header}\n0,0,0,0\n");
            let e = parse(Path::new("r.csv"), text.as_bytes()).unwrap_err();
            assert!(e.to_string().contains(why), "{e}");
        }
        let e = parse(Path::new("r.parquet"), b"PAR1 not really").unwrap_err();
        assert!(e.to_string().contains("Parquet"), "{e}");
    }

    #[test]
    fn too_few_revolutions_is_an_error() {
        let raw = synthetic(0.05, 0.0, 1, 3, false);
        assert!(
            synchronous_harmonics(&raw, 2)
                .unwrap_err()
                .contains("at least 4")
        );
    }

    #[test]
    fn column_names_are_compared_without_regard_to_case_in_any_order() {
        let raw = synthetic(0.05, 40.0, 1, 6, false);
        let csv = raw.to_csv();
        let (header, body) = csv.split_once('\n').unwrap();
        assert_eq!(header, "time_s,s_g,tach");
        // The same columns renamed and reordered: TACH, S_G, Time_S.
        let mut shuffled = String::from("TACH, S_G ,Time_S\n");
        for line in body.lines() {
            let f: Vec<&str> = line.split(',').collect();
            shuffled.push_str(&format!("{},{},{}\n", f[2], f[1], f[0]));
        }
        assert!(is_raw(shuffled.as_bytes()));
        let a = parse_csv(Path::new("a.csv"), csv.as_bytes()).unwrap();
        let b = parse_csv(Path::new("b.csv"), shuffled.as_bytes()).unwrap();
        assert_eq!(a.time_s, b.time_s);
        assert_eq!(a.reference, b.reference);
        assert_eq!(b.channels[0].0, "S");
        assert_eq!(a.channels[0].1, b.channels[0].1);
        for (header, why) in [
            (
                "time_s,A_g,a_M_S2,tach",
                "columns \"A_g\" and \"a_M_S2\" are both channel a",
            ),
            ("time_s,TIME_S,A_g,tach", "two time_s columns"),
            ("time_s,A_g,Tach,TACH", "two tach columns"),
        ] {
            let e = parse_csv(
                Path::new("r.csv"),
                format!("{header}\n0,0,0,0\n").as_bytes(),
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains(why), "{header}: {e}");
        }
    }

    #[test]
    fn the_synchronous_fraction_tells_synchronous_from_noise() {
        use crate::hash::SplitMix64;
        let h = |amp: f64| Harmonic {
            n: 1,
            cos: amp,
            sin: 0.0,
        };
        let run = |amp: f64, noise: f64| {
            let s = Synthesis {
                revolutions: 16,
                noise_g: noise,
                ..Synthesis::default()
            };
            let raw = synthesize(
                &[("s".into(), vec![h(amp)])],
                27.0,
                &s,
                &mut SplitMix64::new(3),
            );
            synchronous_average(&raw, 4).unwrap()
        };
        // Noise-free: every revolution alike (to the interpolation).
        let a = run(0.05, 0.0);
        assert!(a.sync_fraction[0] > 0.999, "{:?}", a.sync_fraction);
        // 16 synthesized, the first and last cut by the tach's edges.
        assert_eq!(a.revolutions, 14);
        // Noise alone: about 1 / sqrt(revolutions) of it survives the average.
        let b = run(0.0, 0.01);
        let expect = 1.0 / (b.revolutions as f64).sqrt();
        assert!(
            (b.sync_fraction[0] - expect).abs() < 0.3 * expect,
            "{} against {expect}",
            b.sync_fraction[0]
        );
        // A 1/rev of 0.05 g amplitude (0.035 g RMS) under 0.035 g RMS of white noise: the
        // equal-angle grid interpolates between samples, which leaves 2/3 of the noise's
        // variance on it, so var_sync = s^2 + (2/3) s^2 / 14 and var_total = s^2 + (2/3) s^2.
        let c = run(0.05, 0.05 / 2f64.sqrt());
        let want = ((1.0 + 2.0 / 3.0 / 14.0) / (1.0 + 2.0 / 3.0f64)).sqrt();
        assert!(
            (c.sync_fraction[0] - want).abs() < 0.05,
            "{}",
            c.sync_fraction[0]
        );
        // A constant channel has nothing to average.
        let base = synthetic(0.05, 0.0, 1, 6, false);
        let raw = Raw {
            channels: vec![("k".into(), vec![1.0; base.time_s.len()])],
            ..base
        };
        let d = synchronous_average(&raw, 2).unwrap();
        assert_eq!(d.sync_fraction, vec![1.0]);
    }

    #[test]
    fn the_reduction_reports_every_harmonic_in_both_references() {
        // 0.05 g at 1/rev, phase 40 deg in theta; the tach at blade 1 azimuth 30 deg.
        let raw = synthetic(0.05, 40.0, 1, 12, false);
        let r = reduce_in_full(Path::new("r.csv"), &raw, 80.0, 30.0, 8).unwrap();
        assert_eq!(r.channels.len(), 1);
        assert_eq!(r.channels[0].harmonics.len(), 8);
        let h = &r.channels[0].harmonics[0];
        assert!((h.accel_g - 0.05).abs() < 0.005 * 0.05, "{h:?}");
        // Velocity lags acceleration by 90 deg: 40 + 90 = 130 from the tach, 160 in psi.
        assert!((h.tach_phase_deg - 130.0).abs() < 0.5, "{h:?}");
        assert!((h.phase_deg - 160.0).abs() < 0.5, "{h:?}");
        let omega = r.omega_rad_s;
        let v = 0.05 * crate::units::G_M_PER_S2 / omega / crate::units::M_PER_IN;
        assert!((h.velocity_in_s - v).abs() < 0.01 * v, "{h:?} against {v}");
        assert_eq!(r.regime.vibration[0].phase_deg, h.phase_deg);
        assert!(r.tach && r.tach_azimuth_deg == 30.0);
        assert!((r.sample_hz - 1024.0).abs() < 1.0, "{}", r.sample_hz);
    }

    #[test]
    fn parquet_key_value_metadata_is_read_from_the_footer() {
        use crate::arrow::array::Float64Array;
        use crate::arrow::datatypes::{DataType, Field, Schema};
        use parquet::file::metadata::KeyValue;
        use parquet::file::properties::WriterProperties;
        // As pyarrow writes a table's schema metadata: key-value pairs of the footer.
        let props = WriterProperties::builder()
            .set_key_value_metadata(Some(vec![
                KeyValue::new("regime".into(), "hover".to_string()),
                KeyValue::new("tach_azimuth_deg".into(), "90".to_string()),
                KeyValue {
                    key: "empty".into(),
                    value: None,
                },
            ]))
            .build();
        let schema = std::sync::Arc::new(Schema::new(vec![Field::new(
            "time_s",
            DataType::Float64,
            false,
        )]));
        let batch = crate::arrow::array::RecordBatch::try_new(
            schema.clone(),
            vec![std::sync::Arc::new(Float64Array::from(vec![0.0, 0.01]))],
        )
        .unwrap();
        let mut bytes = Vec::new();
        let mut w = parquet::arrow::ArrowWriter::try_new(&mut bytes, schema, Some(props)).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        let kv = parquet_metadata(&bytes);
        assert!(!kv.iter().any(|(k, _)| k == "empty"), "{kv:?}");
        assert!(kv.contains(&("regime".into(), "hover".into())), "{kv:?}");
        assert!(
            kv.contains(&("tach_azimuth_deg".into(), "90".into())),
            "{kv:?}"
        );
        // Not Parquet, truncated, a length past the start: nothing, and no panic.
        assert!(parquet_metadata(b"time_s,x\n").is_empty());
        assert!(parquet_metadata(&bytes[..bytes.len() / 2]).is_empty());
        let mut bad = bytes.clone();
        let n = bad.len();
        bad[n - 8..n - 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parquet_metadata(&bad).is_empty());
    }
}
