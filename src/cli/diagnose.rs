//! `rotorfault diagnose`: a reduced measured record against a signature database.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::CliError;
use crate::classify::Thresholds;
use crate::diagnose::classifier::Verdict;
use crate::diagnose::database::{self, DatabaseError, DefaultStep};
use crate::diagnose::limits;
use crate::diagnose::measured::{self, MeasuredError, RawRegime};
use crate::diagnose::raw::Reduction;
use crate::diagnose::record::{Conventions, RecordError, show_clock};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

/// The version of the `diagnose` and `evaluate` `--format json` layouts; a change of their
/// keys or their meaning raises it (2: `diagnose` gained `record` and, for a raw record,
/// `reduction`).
pub const SCHEMA_VERSION: u32 = 2;

/// `diagnose --format json`.
#[derive(serde::Serialize)]
struct DiagnoseJson<'a> {
    schema_version: u32,
    verdict: &'static str,
    record_size: f64,
    no_fault_distance: f64,
    no_fault_likelihood: f64,
    calibration_temperature: Option<f64>,
    baseline: bool,
    nuisance: crate::diagnose::classifier::Nuisance,
    warnings: &'a [String],
    primary: Option<&'a crate::diagnose::classifier::Hypothesis>,
    track_and_balance: Option<&'a crate::diagnose::classifier::TrackAndBalance>,
    hypotheses: &'a [&'a crate::diagnose::classifier::Hypothesis],
    combination: Option<&'a crate::diagnose::classifier::Combination>,
    regimes: &'a [crate::diagnose::regimes::Placement],
    notes: &'a [String],
    /// The record as read: what it says of itself and the conventions applied.
    record: RecordJson<'a>,
    /// A raw record's reduction.
    #[serde(skip_serializing_if = "Option::is_none")]
    reduction: Option<ReductionJson<'a>>,
}

/// A channel of a record's map.
#[derive(serde::Serialize)]
struct ChannelJson<'a> {
    channel: &'a str,
    station: &'a str,
}

/// A regime as read.
#[derive(serde::Serialize)]
struct RegimeJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    speed_kt: f64,
    on_ground: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    weight_lb: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    density_altitude_ft: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotor_speed_pct: Option<f64>,
}

/// `diagnose --format json`'s `record`.
#[derive(serde::Serialize)]
struct RecordJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    tail_number: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    date: Option<&'a str>,
    rotor: &'a str,
    rotation: crate::diagnose::record::Rotation,
    tach_azimuth_deg: f64,
    /// Whether the record or the command line states it (false: the rotor's default).
    tach_azimuth_stated: bool,
    channels: Vec<ChannelJson<'a>>,
    channels_stated: bool,
    regimes: Vec<RegimeJson<'a>>,
    notes: &'a [String],
}

impl<'a> RecordJson<'a> {
    fn of(r: &'a crate::diagnose::record::Record) -> Self {
        let c = &r.conventions;
        RecordJson {
            tail_number: r.aircraft.as_deref(),
            date: r.date.as_deref(),
            rotor: &c.rotor,
            rotation: c.rotation,
            tach_azimuth_deg: c.tach_azimuth_deg,
            tach_azimuth_stated: c.tach_stated,
            channels: c
                .channels
                .iter()
                .map(|(channel, station)| ChannelJson { channel, station })
                .collect(),
            channels_stated: c.channels_stated,
            regimes: r
                .regimes
                .iter()
                .map(|g| RegimeJson {
                    name: g.name.as_deref(),
                    speed_kt: g.speed_kt,
                    on_ground: g.on_ground,
                    weight_lb: g.weight_lb,
                    density_altitude_ft: g.density_altitude_ft,
                    rotor_speed_pct: g.rotor_speed_pct,
                })
                .collect(),
            notes: &r.notes,
        }
    }
}

/// A harmonic of a raw record's channel.
#[derive(serde::Serialize)]
struct HarmonicJson {
    n: u32,
    accel_g: f64,
    velocity_in_s: f64,
    /// In blade 1's azimuth (what the classifier compares).
    phase_deg: f64,
    /// From the tach, deg and as a clock angle.
    tach_phase_deg: f64,
    clock: String,
}

/// A raw record's channel reduced.
#[derive(serde::Serialize)]
struct ReducedChannelJson<'a> {
    channel: &'a str,
    station: &'a str,
    sync_fraction: f64,
    harmonics: Vec<HarmonicJson>,
}

/// `diagnose --format json`'s `reduction`.
#[derive(serde::Serialize)]
struct ReductionJson<'a> {
    reference: &'static str,
    revolutions: usize,
    rotor_speed_rpm: f64,
    sample_hz: f64,
    tach_azimuth_deg: f64,
    channels: Vec<ReducedChannelJson<'a>>,
}

impl<'a> ReductionJson<'a> {
    fn of(x: &'a Reduction, c: &'a Conventions) -> Self {
        ReductionJson {
            reference: if x.tach { "tach" } else { "azimuth_deg" },
            revolutions: x.revolutions,
            rotor_speed_rpm: x.omega_rad_s * 60.0 / std::f64::consts::TAU,
            sample_hz: x.sample_hz,
            tach_azimuth_deg: x.tach_azimuth_deg,
            channels: x
                .channels
                .iter()
                .map(|ch| ReducedChannelJson {
                    channel: &ch.name,
                    station: c.station(&ch.name),
                    sync_fraction: ch.sync_fraction,
                    harmonics: ch
                        .harmonics
                        .iter()
                        .map(|h| HarmonicJson {
                            n: h.n,
                            accel_g: h.accel_g,
                            velocity_in_s: h.velocity_in_s,
                            phase_deg: h.phase_deg,
                            tach_phase_deg: h.tach_phase_deg,
                            clock: show_clock(h.tach_phase_deg / 30.0),
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

/// The record as read, for the table: what it says of itself, the conventions applied, its
/// regimes and the reading's notes; then a raw record's reduction (per channel, harmonics
/// 1-8: acceleration in g, velocity in in/s, phase in blade 1's azimuth and from the tach as
/// a clock angle, and the synchronous fraction).
fn record_table(r: &crate::diagnose::record::Record, x: Option<&Reduction>) -> String {
    let c = &r.conventions;
    let mut s = String::new();
    let mut about = Vec::new();
    if let Some(t) = &r.aircraft {
        about.push(format!("tail number {t}"));
    }
    if let Some(d) = &r.date {
        about.push(d.clone());
    }
    about.push(format!(
        "rotor {} ({} seen from above)",
        c.rotor,
        match c.rotation {
            crate::diagnose::record::Rotation::Ccw => "counter-clockwise",
            crate::diagnose::record::Rotation::Cw => "clockwise",
        }
    ));
    if x.is_none_or(|x| x.tach) {
        about.push(format!(
            "tach at blade 1 azimuth {} deg{}",
            crate::input::show_number(c.tach_azimuth_deg),
            if c.tach_stated {
                String::new()
            } else {
                format!(" (the {} default)", c.rotor)
            }
        ));
    }
    let _ = writeln!(s, "record: {}", about.join("; "));
    let regimes: Vec<String> = r
        .regimes
        .iter()
        .map(|g| {
            let mut v = vec![format!("{} kt", crate::input::show_number(g.speed_kt))];
            if let Some(w) = g.weight_lb {
                v.push(format!("{w:.0} lb"));
            }
            if let Some(a) = g.density_altitude_ft {
                v.push(format!("density altitude {a:.0} ft"));
            }
            if let Some(p) = g.rotor_speed_pct {
                v.push(format!("rotor {p:.1} %"));
            }
            match &g.name {
                Some(n) => format!("{n} ({})", v.join(", ")),
                None => v.join(", "),
            }
        })
        .collect();
    let _ = writeln!(s, "regimes: {}", regimes.join("; "));
    for n in &r.notes {
        let _ = writeln!(s, "note: {n}");
    }
    if let Some(x) = x {
        let _ = writeln!(
            s,
            "\nraw record reduced: {} revolutions at {:.1} rpm, sampled at {:.0} Hz, by {}; phase in blade 1's azimuth (deg) and from the tach (clock)",
            x.revolutions,
            x.omega_rad_s * 60.0 / std::f64::consts::TAU,
            x.sample_hz,
            if x.tach {
                "the tach"
            } else {
                "blade 1's azimuth channel"
            }
        );
        let _ = writeln!(
            s,
            " {:<28}  {:>5}  {:>9}  {:>9}  {:>9}  {:>6}",
            "channel", "n/rev", "accel g", "vel in/s", "phase deg", "clock"
        );
        for ch in &x.channels {
            let station = c.station(&ch.name);
            let name = if station == ch.name {
                ch.name.clone()
            } else {
                format!("{} ({station})", ch.name)
            };
            for h in &ch.harmonics {
                let _ = writeln!(
                    s,
                    " {:<28}  {:>5}  {:>9.5}  {:>9.4}  {:>9.1}  {:>6}",
                    name,
                    h.n,
                    h.accel_g,
                    h.velocity_in_s,
                    h.phase_deg,
                    show_clock(h.tach_phase_deg / 30.0)
                );
            }
        }
        let _ = writeln!(
            s,
            "synchronous fraction (the synchronous average's RMS over the channel's, from 0, nothing synchronous with the rotor, to 1, every revolution alike):"
        );
        for ch in &x.channels {
            let _ = writeln!(s, " {:<28}  {:.3}", ch.name, ch.sync_fraction);
        }
    }
    s.push('\n');
    s
}

/// A likelihood in words, for a technician.
fn in_words(p: f64) -> &'static str {
    match p {
        p if p >= 0.95 => "almost certain",
        p if p >= 0.75 => "likely",
        p if p >= 0.4 => "possible",
        p if p >= 0.1 => "unlikely",
        _ => "very unlikely",
    }
}

/// A bin of a reliability table.
#[derive(serde::Serialize)]
struct ReliabilityJson {
    from: f64,
    to: f64,
    records: usize,
    top_right: Option<f64>,
}

/// A likelihood calibration.
#[derive(serde::Serialize)]
struct CalibrationJson {
    temperature: f64,
    records: usize,
    reliability: Vec<ReliabilityJson>,
}

impl CalibrationJson {
    fn of(c: &crate::diagnose::evaluate::Calibration) -> Self {
        CalibrationJson {
            temperature: c.temperature,
            records: c.records,
            reliability: c
                .reliability
                .iter()
                .map(|&(from, to, records, acc)| ReliabilityJson {
                    from,
                    to,
                    records,
                    top_right: (!acc.is_nan()).then_some(acc),
                })
                .collect(),
        }
    }
}

/// A cell of the confusion matrix.
#[derive(serde::Serialize)]
struct ConfusionJson<'a> {
    #[serde(rename = "true")]
    truth: &'a str,
    predicted: &'a str,
    count: usize,
}

/// A seeded or predicted fault.
#[derive(serde::Serialize)]
struct FaultJson<K: serde::Serialize> {
    kind: K,
    blade: u32,
    severity: f64,
}

/// One scored record.
#[derive(serde::Serialize)]
struct OutcomeJson<'a> {
    fault_name: &'a str,
    fault_kind: &'a crate::fault::KindSet,
    blades: &'a [u32],
    severity: f64,
    moderate: bool,
    predicted_kind: &'a crate::diagnose::evaluate::Answer,
    predicted_blades: &'a [u32],
    predicted_severity: f64,
    truth: Vec<FaultJson<crate::fault::FaultKind>>,
    predicted_parts: Vec<FaultJson<&'a crate::fault::KindSet>>,
}

impl<'a> OutcomeJson<'a> {
    fn of(o: &'a crate::diagnose::evaluate::Outcome) -> Self {
        OutcomeJson {
            fault_name: &o.fault_name,
            fault_kind: &o.fault_kind,
            blades: &o.blades,
            severity: o.severity,
            moderate: o.moderate,
            predicted_kind: &o.predicted_kind,
            predicted_blades: &o.predicted_blades,
            predicted_severity: o.predicted_severity,
            truth: o
                .truth
                .iter()
                .map(|&(kind, blade, severity)| FaultJson {
                    kind,
                    blade,
                    severity,
                })
                .collect(),
            predicted_parts: o
                .predicted_parts
                .iter()
                .map(|(kind, blade, severity)| FaultJson {
                    kind,
                    blade: *blade,
                    severity: *severity,
                })
                .collect(),
        }
    }
}

/// `evaluate --format json`.
#[derive(serde::Serialize)]
struct EvaluateJson<'a> {
    schema_version: u32,
    records: usize,
    moderate_records: usize,
    kind_accuracy: f64,
    family_accuracy: f64,
    equivalent_accuracy: f64,
    combined_records: usize,
    combined_found: f64,
    /// With --noise-seeds K > 1: every headline metric over the K realizations.
    #[serde(skip_serializing_if = "Option::is_none")]
    noise_realizations: Option<SpreadJson<'a>>,
    calibration: Option<CalibrationJson>,
    database_calibration: Option<CalibrationJson>,
    blade_accuracy: f64,
    median_severity_error: f64,
    confusion: Vec<ConfusionJson<'a>>,
    outcomes: Vec<OutcomeJson<'a>>,
    notes: &'a [String],
}

#[derive(serde::Serialize)]
struct SpreadJson<'a> {
    seeds: &'a [u64],
    metrics: &'a [crate::diagnose::evaluate::Spread],
}

#[derive(Debug, clap::Args)]
#[command(after_help = "\
RECORD is a reduced record (.json, or CSV: a header of named columns such as
regime,type,sensor,harmonic,magnitude_in_s,phase_clock,blade,flap_mm, in any order and case):
per regime (ground, hover, 80kt, 120kt, vh, or speed_kt), the vibration at each sensor or RT&B
channel (A, B) and harmonic in in/s with its phase from the tach (phase_deg, or phase_clock as
2:30 or 2.5 hours, 12:00 the tach, the clock running with the rotor), and each blade's track
(flap_in or flap_mm; lag_in or lag_mm, optional). Or a raw record (CSV, Parquet or UFF58 (ASCII or binary 58b, one dataset 58 per channel
named by its ID line 1; see `rotorfault convert --help`): time_s,
accelerometer columns SENSOR_g or SENSOR_m_s2, e.g. A_g, and a once-per-rev `tach` or blade
1's `azimuth_deg`; reduced by synchronous averaging, the harmonics it found printed first).
What a record says of itself is in JSON keys beside `regimes`, or `# key: value` lines before
a CSV header: tail_number, date, rotor (sh60), tach_azimuth_deg or tach_clock, rotation (ccw),
channels (A=copilot_vertical, B=pilot_vertical), weight_lb or weight_kg, density_altitude_ft,
rotor_speed_pct or rotor_speed_rpm, and for a raw record its regime or speed_kt (or
--speed-kt). Phases are converted to blade 1's azimuth with the tach azimuth (the record's,
--tach-azimuth-deg, or the sh60 default 0: the tach fires with blade 1 over the tail; said in
a note). Sensors are the fuselage model's station names (copilot_vertical, pilot_vertical,
vertical_a_plus_b, roll_a_minus_b for the sh60 airframe). The format, its fields and examples:
README (`rotorfault diagnose`) and examples/records/.

Every reading is checked, and a bad one is an error naming the CSV line or JSON path (or the
Parquet row) and the field, exit 2: numbers finite; magnitude 0 to 8 in/s (not negative;
from 5 in/s it is flagged as extreme, a likely mm/s value, with the answer); phase within
+/-360 deg; harmonic 1 to 32; blade 1 to 8; track within +/-12 in; speed 0 to 250 kt; gross
weight 500 to 125,000 lb; density altitude -10,000 to 30,000 ft; rotor speed 50 to 130 %; a
date a calendar day from 1939 to today; one reading per sensor and harmonic and one track row
per blade in a regime; a sensor, harmonic or blade the database does not have. Raw samples: accelerations within +/-100 g, tach within
+/-1e6, azimuth within +/-1e7 deg, time_s increasing, a mean sample rate of 100 Hz to 1 MHz,
revolutions of 0.5 to 50 rev/s; harmonics the database lacks are left out. Parquet of any
codec (Snappy, gzip, LZ4, Brotli, Zstd, none). Only regular files are read (symbolic links
followed; a FIFO or a device is refused), records of at most 1 GiB.

The database is a dataset written by `rotorfault run` (its faulted cases against their
baselines). Answers: hypotheses ranked by distance (in units of the moderate thresholds) with a
relative likelihood, estimated severity and blade, and what to adjust or inspect; \"no fault\"
when every reading is below its moderate threshold; \"unlike anything in the database\" when the
nearest hypothesis is far; \"combined faults\" when no single fault comes within one threshold
and a non-negative combination of signatures (at most three faults, each making some seat
vibration at least moderate or some track significant) explains the record. Exit 0 with an answer, 2 for a bad record or database.

With --svg DIR (an existing directory), also writes per regime REGIME-polar.svg, each seat's
1/rev on a clock chart (12:00 the tach, at the top; the limit a dashed circle), measured and
predicted after the advised repair and adjustments, and REGIME-track.svg, each blade's track
before and after with the limit (a missing directory is exit 2).

Examples:
  rotorfault diagnose record.csv            # the embedded SH-60 database (built once, cached)
  rotorfault diagnose record.csv --svg charts  # and its charts, in charts/
  rotorfault run campaigns/yang_sh60_speed_sweep.toml
  rotorfault diagnose record.csv --db out/yang_sh60_speed_sweep")]
pub struct DiagnoseArgs {
    /// The measured record (reduced: JSON or CSV; raw: CSV, Parquet or UFF58; `-`: standard
    /// input, JSON when it starts with `{`).
    pub record: PathBuf,
    /// The signature database: a run directory OUT/NAME (default: the embedded SH-60 database
    /// of campaigns/sh60_signatures.toml, built on first use, its likelihoods calibrated on
    /// campaigns/sh60_holdout.toml, and cached under $XDG_CACHE_HOME/rotorfault or
    /// ~/.cache/rotorfault, keyed by the code version). A DB/calibration.toml written by
    /// `evaluate --calibrate` sets the likelihood temperature.
    /// Local or in an object store (s3://, gs://, az://: read through a local copy).
    #[arg(long, value_parser = super::place)]
    pub db: Option<super::Place>,
    /// Thresholds file (default: the shipped seed 000 Table 4).
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Flight speed of a raw record, kt (a raw record is one regime).
    #[arg(long)]
    pub speed_kt: Option<f64>,
    /// Azimuth of blade 1 when the tach fires, deg (0: blade 1 over the tail, counted in the
    /// direction of rotation), for a record that does not state it (`tach_azimuth_deg`);
    /// default: its rotor's (0 for the sh60).
    #[arg(long, allow_negative_numbers = true)]
    pub tach_azimuth_deg: Option<f64>,
    /// A healthy record of the same aircraft (same regimes, e.g. after its last track and
    /// balance): diagnose the change since it, as a HUMS trend does; the rotor's own
    /// blade-to-blade differences cancel.
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// The rotor's expected blade-to-blade differences, standard deviations
    /// MASS_LB,PITCH_DEG,TAB_IN: what the diagnosis treats as the rotor's own, not a fault
    /// (default 0.8,0.08,0.008; with --baseline 0.05,0.005,0.0005).
    #[arg(long, value_parser = parse_nuisance)]
    pub nuisance: Option<crate::diagnose::classifier::Nuisance>,
    /// How many hypotheses to print.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also write SVG charts into this directory (which must exist), per regime REGIME
    /// (its name, spaces and other characters a file name should not have left out):
    /// REGIME-polar.svg, the 1/rev seat vibration on a clock chart as the phase meter shows it
    /// (12:00 the tach at the top, in/s from the centre), measured and predicted after the
    /// advised repair and adjustments, with the limit circle; REGIME-track.svg, each blade's
    /// flap and lag from the blade mean (in the record's mm or in), before and after, with the
    /// limit. A regime without 1/rev vibration has no polar chart, one without track no track
    /// chart. With --format table or json alike; the output is unchanged.
    #[arg(long, value_name = "DIR", value_parser = super::local_path)]
    pub svg: Option<PathBuf>,
}

/// The default signature database, built, finalized and calibrated on first use (saying so on
/// stderr).
fn default_db() -> Result<PathBuf, CliError> {
    use std::io::Write as _;
    database::default_database(&mut |step| {
        let line = match step {
            DefaultStep::Building { cases, dir } => format!(
                "building the default signature database ({cases} cases, once) in {}",
                dir.display()
            ),
            DefaultStep::Calibrating { cases } => format!(
                "calibrating its likelihoods on the hold-out campaign ({cases} cases, once)"
            ),
        };
        let _ = writeln!(std::io::stderr(), "{line}");
    })
    .map_err(|e| match e {
        DatabaseError::NoCacheDirectory => CliError::config(anyhow::anyhow!(
            "no --db and no cache directory (set XDG_CACHE_HOME or HOME)"
        )),
        e => database_error(e),
    })
}

/// A database error: exit 2 when it is the user's to fix, 3 when a retry may help.
fn database_error(e: DatabaseError) -> CliError {
    if e.is_permanent() {
        CliError::config(e)
    } else {
        CliError::io(e)
    }
}

/// A record that is missing, unreadable, special or too large is the user's to fix (exit 2);
/// another read failure may pass (exit 3).
pub(super) fn record_error(e: RecordError) -> CliError {
    match e {
        RecordError::Io { ref error, .. } if !crate::input::is_permanent(error) => CliError::io(e),
        other => CliError::config(other),
    }
}

/// A measured record that cannot be read, in the words of the flags that describe it.
fn measured_error(e: MeasuredError) -> CliError {
    let flags = match e {
        MeasuredError::Record(e) => return record_error(e),
        MeasuredError::NoSpeed { file } => format!(
            "{}: a raw record needs --speed-kt, or a `# regime: hover` or `# speed_kt: 80` line before its header (its flight regime)",
            file.display()
        ),
        MeasuredError::Speed { speed_kt } => format!(
            "--speed-kt {speed_kt}: must lie in [0, {}] kt",
            limits::MAX_SPEED_KT
        ),
        MeasuredError::TachAzimuth { deg } => format!(
            "--tach-azimuth-deg {deg}: must lie in [-{m}, {m}] deg",
            m = limits::MAX_PHASE_DEG
        ),
        MeasuredError::TachAzimuthWithAzimuth { file } => format!(
            "{}: the record has an azimuth channel (blade 1's azimuth); --tach-azimuth-deg applies to tach records only",
            file.display()
        ),
    };
    CliError::config(anyhow::anyhow!(flags))
}

/// The thresholds file, or the shipped Table 4.
fn thresholds(path: Option<&Path>) -> Result<Thresholds, CliError> {
    match path {
        Some(p) => Thresholds::load(p).map_err(CliError::config),
        None => Ok(*Thresholds::table4()),
    }
}

/// The signature index of a database (built once from its Parquet files and cached beside
/// them as `signatures.rfidx`), with a warning for a dataset that was not finalized and a note
/// when the cache cannot be written.
/// `shown` names the database as the user gave it.
fn load_db(
    db: &Path,
    shown: &dyn std::fmt::Display,
) -> Result<crate::diagnose::index::SignatureIndex, CliError> {
    use crate::diagnose::store::{Provenance, load_index_trusting};
    use std::io::Write as _;
    super::warn_if_incomplete(db, shown);
    let verified = crate::diagnose::database::verified_dir();
    let (ix, how) = load_index_trusting(db, verified.as_deref()).map_err(CliError::config)?;
    if let Provenance::NotCached(why) = how {
        let _ = writeln!(
            std::io::stderr(),
            "note: signature index not cached ({why}); the next run reads the dataset again"
        );
    }
    Ok(ix)
}

/// Blades as "1,3".
fn blade_list(blades: &[u32]) -> String {
    blades
        .iter()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

pub(super) fn run(args: &DiagnoseArgs) -> Result<String, CliError> {
    // The charts go into an existing directory: none is created (a typo would otherwise leave
    // one), and it is checked before any work.
    if let Some(dir) = &args.svg
        && !dir.is_dir()
    {
        return Err(CliError::config(anyhow::anyhow!(
            "--svg {}: {} (the charts go into an existing directory)",
            dir.display(),
            if dir.exists() {
                "not a directory"
            } else {
                "no such directory"
            }
        )));
    }
    super::one_stdin(&[
        ("RECORD", Some(args.record.as_path())),
        ("--baseline", args.baseline.as_deref()),
        ("--thresholds", args.thresholds.as_deref()),
    ])?;
    let t = thresholds(args.thresholds.as_deref())?;
    let regime = RawRegime {
        speed_kt: args.speed_kt,
        tach_azimuth_deg: args.tach_azimuth_deg,
    };
    let measured = measured::read(&args.record, &regime).map_err(measured_error)?;
    let reduction = measured.reduction.clone();
    let (db, shown) = match &args.db {
        Some(p) => (p.fetch()?, p.to_string()),
        None => {
            let d = default_db()?;
            let shown = d.display().to_string();
            (d, shown)
        }
    };
    // Left to the process's exit to free: dropping 10,000 entries one by one costs
    // milliseconds of a diagnosis that takes a few tens.
    let ix = std::mem::ManuallyDrop::new(load_db(&db, &shown)?);
    let mut rec = measured.fit_to(&ix).map_err(CliError::config)?;
    let mut warnings = rec.warnings();
    if let Some(b) = &args.baseline {
        let base = measured::read(b, &regime)
            .map_err(measured_error)?
            .fit_to(&ix)
            .map_err(CliError::config)?;
        warnings.extend(
            base.warnings()
                .into_iter()
                .map(|w| format!("baseline: {w}")),
        );
        rec = crate::diagnose::baseline::change_since(&rec, &base)
            .map_err(|e| CliError::config(anyhow::anyhow!("--baseline {}: {e}", b.display())))?;
    }
    let temperature = database::read_calibration(&db).map_err(database_error)?;
    let options = crate::diagnose::classifier::Options {
        temperature: temperature.unwrap_or(1.0),
        nuisance: args
            .nuisance
            .unwrap_or(crate::diagnose::classifier::Nuisance::default_for(
                args.baseline.is_some(),
            )),
        ..Default::default()
    };
    let d = crate::diagnose::classifier::diagnose_with(&rec, &ix, &t, &options)
        .map_err(CliError::config)?;
    let verdict = match d.verdict {
        Verdict::NoFault => "no fault",
        Verdict::TrackAndBalance => "track and balance",
        Verdict::Fault => "fault",
        Verdict::Combined => "combined faults",
        Verdict::UnlikeAnything => "unlike anything in the database",
    };
    if let Some(dir) = &args.svg {
        for (name, svg) in charts(&rec, &d, verdict, &t, args.baseline.is_some()) {
            let p = dir.join(name);
            crate::atomic::write_atomic(&p, svg.as_bytes())
                .map_err(|e| CliError::io(anyhow::anyhow!("writing {}: {e}", p.display())))?;
        }
    }
    let top: Vec<_> = d.hypotheses.iter().take(args.top).collect();
    Ok(match args.format {
        Format::Json => format!(
            "{}\n",
            serde_json::to_string_pretty(&DiagnoseJson {
                schema_version: SCHEMA_VERSION,
                verdict,
                record_size: d.record_size,
                no_fault_distance: d.no_fault_distance,
                no_fault_likelihood: d.no_fault_likelihood,
                calibration_temperature: temperature,
                baseline: args.baseline.is_some(),
                nuisance: options.nuisance,
                warnings: &warnings,
                primary: d.primary.as_ref(),
                track_and_balance: d.adjustments.as_ref(),
                hypotheses: &top,
                combination: d.combination.as_ref(),
                regimes: &d.regimes,
                notes: &d.notes,
                record: RecordJson::of(&rec),
                reduction: reduction
                    .as_ref()
                    .map(|x| ReductionJson::of(x, &rec.conventions)),
            })
            .map_err(CliError::io)?
        ),
        Format::Table => {
            record_table(&rec, reduction.as_ref())
                + &table(
                    &d,
                    verdict,
                    temperature,
                    &warnings,
                    &top,
                    args.baseline.is_some(),
                )
        }
    })
}

/// A regime's name as a file name's stem: letters, digits, `-`, `_` and `.` kept, white space
/// left out, anything else `_`; no leading `.`; at most 64 characters; `regime` if nothing is
/// left. So it never names a path outside the directory it is joined to.
fn file_stem(label: &str) -> String {
    let s: String = label
        .chars()
        .filter(|c| !c.is_whitespace())
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s: String = s.trim_start_matches('.').chars().take(64).collect();
    if s.is_empty() { "regime".into() } else { s }
}

/// The SVG charts of a diagnosis, (file name, text), per regime of the record: its 1/rev clock
/// chart and its track bar chart, measured and as the RT&B solution predicts (the library's
/// [`crate::diagnose::classifier::Prediction`]), converted to the record's own conventions:
/// phases to the phase meter's clock (from the tach), track to the record's unit and to the
/// blade mean. With a baseline the record is the change since it, and the titles say so.
fn charts(
    rec: &crate::diagnose::record::Record,
    d: &crate::diagnose::classifier::Diagnosis,
    verdict: &str,
    t: &Thresholds,
    baseline: bool,
) -> Vec<(String, String)> {
    use crate::classify::Measure;
    use crate::plot::bars::{BarChart, BarPanel, BarSeries};
    use crate::plot::okabe_ito;
    use crate::plot::polar::{ClockChart, ClockSeries, ClockVector};
    let c = &rec.conventions;
    let tb = d.adjustments.as_ref();
    let (vib_limit, track_limit) = match tb {
        Some(tb) => (
            tb.predicted.vibration_limit_in_s,
            tb.predicted.track_limit_in,
        ),
        None => (
            t.pair(Measure::StationVelocityInS).0,
            t.pair(Measure::TipDisplacementIn).0,
        ),
    };
    let after_name = match tb {
        Some(tb) if tb.after_repair => "after repair and adjustments",
        Some(_) => "after the adjustments",
        None => "after",
    };
    // What "after" is: the repair and the adjustments, as the table lists them.
    let mut about = Vec::new();
    match tb {
        Some(tb) => {
            if tb.after_repair
                && let Some(h) = &d.primary
            {
                about.push(format!("repair: {}", h.advice));
            }
            if tb.adjustments.is_empty() {
                about.push("no adjustment needed".into());
            }
            for (k, a) in tb.adjustments.iter().enumerate() {
                about.push(format!("{}. {}", k + 1, a.advice));
            }
            if !tb.within_limits {
                about.push("adjustments alone cannot bring every reading under its limit".into());
            }
        }
        None => about.push(format!("verdict: {verdict}; no RT&B solution")),
    }
    let of = |aircraft: &Option<String>| {
        let mut s = String::new();
        if baseline {
            s.push_str(", change since the baseline");
        }
        if let Some(a) = aircraft {
            s.push_str(&format!(", {a}"));
        }
        s
    };
    let mut used: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for (i, g) in rec.regimes.iter().enumerate() {
        let label = g.label();
        let mut stem = file_stem(&label);
        if used.contains(&stem) {
            let mut k = 2;
            while used.contains(&format!("{stem}-{k}")) {
                k += 1;
            }
            stem = format!("{stem}-{k}");
        }
        used.push(stem.clone());
        let predicted = tb.and_then(|tb| tb.predicted.regimes.get(i));
        // The 1/rev clock chart.
        let name_of = |sensor: &str| c.channel_of(sensor).unwrap_or(sensor).to_string();
        let mut before = Vec::new();
        let mut after = Vec::new();
        let mut notes = Vec::new();
        for v in g.vibration.iter().filter(|v| v.harmonic == 1) {
            let hours = c.clock_hours(v.phase_deg, 1);
            before.push(ClockVector {
                label: name_of(&v.sensor),
                hours,
                magnitude: v.magnitude_in_s,
            });
            if let Some(ch) = c.channel_of(&v.sensor) {
                notes.push(format!("{ch} = {}", v.sensor));
            }
            notes.push(format!(
                "{} before: {:.2} in/s at {}",
                name_of(&v.sensor),
                v.magnitude_in_s,
                show_clock(hours)
            ));
            if let Some(p) = predicted.and_then(|p| {
                p.vibration
                    .iter()
                    .find(|p| p.sensor == v.sensor && p.harmonic == 1)
            }) {
                let hours = c.clock_hours(p.after.phase_deg, 1);
                after.push(ClockVector {
                    label: name_of(&v.sensor),
                    hours,
                    magnitude: p.after.magnitude_in_s,
                });
                notes.push(format!(
                    "{} after: {:.2} in/s at {}",
                    name_of(&v.sensor),
                    p.after.magnitude_in_s,
                    show_clock(hours)
                ));
            }
        }
        if !before.is_empty() {
            notes.extend(about.iter().cloned());
            notes.push("clock: from the tach, with the rotor".into());
            notes.push(format!(
                "tach at blade 1 azimuth {} deg",
                crate::input::show_number(c.tach_azimuth_deg)
            ));
            let mut series = vec![ClockSeries {
                name: "before (measured)".into(),
                color: okabe_ito::VERMILION.into(),
                filled: true,
                vectors: before,
            }];
            if tb.is_some() {
                series.push(ClockSeries {
                    name: after_name.into(),
                    color: okabe_ito::BLUE.into(),
                    filled: false,
                    vectors: after,
                });
            }
            let chart = ClockChart {
                title: format!("{label}: 1/rev seat vibration{}", of(&rec.aircraft)),
                unit: "in/s".into(),
                limit: Some((
                    vib_limit,
                    format!(
                        "limit {} in/s (moderate)",
                        crate::input::show_number(vib_limit)
                    ),
                )),
                series,
                notes,
            };
            out.push((format!("{stem}-polar.svg"), chart.to_svg()));
        }
        // The track bar chart.
        if g.track.is_empty() {
            continue;
        }
        let unit = rec.track_unit;
        let per = unit.in_per_unit();
        // Per blade, in: flap and lag, before and after (None: not measured, or no solution).
        struct Row {
            blade: u32,
            flap: (Option<f64>, Option<f64>),
            lag: (Option<f64>, Option<f64>),
        }
        let rows: Vec<Row> = match predicted {
            Some(p) => p
                .track
                .iter()
                .map(|t| Row {
                    blade: t.blade,
                    flap: (Some(t.flap_before_in), Some(t.flap_after_in)),
                    lag: (t.lag_before_in, t.lag_after_in),
                })
                .collect(),
            None => g
                .track
                .iter()
                .map(|t| Row {
                    blade: t.blade,
                    flap: (Some(t.flap_in), None),
                    lag: (t.lag_measured.then_some(t.lag_in), None),
                })
                .collect(),
        };
        // Relative to the mean of the blades shown, in the record's unit.
        let centred = |v: Vec<Option<f64>>| -> Vec<Option<f64>> {
            let given: Vec<f64> = v.iter().flatten().copied().collect();
            let mean = given.iter().sum::<f64>() / given.len().max(1) as f64;
            v.into_iter().map(|x| x.map(|x| (x - mean) / per)).collect()
        };
        let series = |b: Vec<Option<f64>>, a: Vec<Option<f64>>| {
            let mut s = vec![BarSeries {
                name: "before (measured)".into(),
                color: okabe_ito::VERMILION.into(),
                values: centred(b),
            }];
            if tb.is_some() {
                s.push(BarSeries {
                    name: after_name.into(),
                    color: okabe_ito::BLUE.into(),
                    values: centred(a),
                });
            }
            s
        };
        let categories: Vec<String> = rows.iter().map(|r| format!("blade {}", r.blade)).collect();
        let limit = track_limit / per;
        let mut panels = vec![BarPanel {
            title: "flap (blade height, up +)".into(),
            categories: categories.clone(),
            series: series(
                rows.iter().map(|r| r.flap.0).collect(),
                rows.iter().map(|r| r.flap.1).collect(),
            ),
            limit: Some(limit),
        }];
        if rows.iter().any(|r| r.lag.0.is_some()) {
            panels.push(BarPanel {
                title: "lag (lead +)".into(),
                categories,
                series: series(
                    rows.iter().map(|r| r.lag.0).collect(),
                    rows.iter().map(|r| r.lag.1).collect(),
                ),
                limit: Some(limit),
            });
        }
        let chart = BarChart {
            title: format!("{label}: blade track{}", of(&rec.aircraft)),
            y_label: format!("{} from the blade mean", unit.symbol()),
            limit_label: format!(
                "limit ±{} {} (moderate)",
                crate::input::show_number((limit * 100.0).round() / 100.0),
                unit.symbol()
            ),
            panels,
            notes: about.clone(),
            from_zero: false,
            value_labels: true,
        };
        out.push((format!("{stem}-track.svg"), chart.to_svg()));
    }
    out
}

/// The answer as a technician reads it: the verdict in words, what to do, then the evidence.
fn table(
    d: &crate::diagnose::classifier::Diagnosis,
    verdict: &str,
    temperature: Option<f64>,
    warnings: &[String],
    top: &[&crate::diagnose::classifier::Hypothesis],
    baseline: bool,
) -> String {
    let mut s = String::new();
    let calibrated = match temperature {
        Some(t) => format!("likelihoods calibrated on a hold-out set, T = {t:.3}"),
        None => "likelihoods uncalibrated: run evaluate --calibrate".into(),
    };
    match (&d.verdict, &d.primary) {
        (Verdict::Fault, Some(h)) => {
            let _ = writeln!(
                s,
                "verdict: fault: {} on blade {}, {} {} ({}, likelihood {:.2})",
                h.fault_kind,
                blade_list(&h.blades),
                show_severity(h.severity),
                h.unit,
                in_words(h.likelihood),
                h.likelihood
            );
            let _ = writeln!(s, "  {}", h.advice);
        }
        (Verdict::NoFault, _) => {
            let _ = writeln!(s, "verdict: no fault: every reading is under its limit");
        }
        (Verdict::TrackAndBalance, _) => {
            let _ = writeln!(
                s,
                "verdict: no fault; the rotor is out of track and balance (its blade-to-blade differences explain the record)"
            );
        }
        _ => {
            let _ = writeln!(s, "verdict: {verdict}");
        }
    }
    let _ = writeln!(
        s,
        "record: {} regime(s){}, size {:.2} thresholds; {:.2} after the rotor's own blade differences; no fault is {} ({:.2}); {calibrated}",
        d.regimes.len(),
        if baseline {
            ", the change since the baseline"
        } else {
            ""
        },
        d.record_size,
        d.no_fault_distance,
        in_words(d.no_fault_likelihood),
        d.no_fault_likelihood,
    );
    for w in warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    if let Some(tb) = &d.adjustments {
        let _ = writeln!(
            s,
            "\ntrack and balance{}: largest reading {:.2} of its limit before, {:.2} after{}",
            match (&d.verdict, tb.after_repair) {
                (_, true) => " after the repair",
                (Verdict::Fault, false) => " (the fault's own correction included)",
                _ => "",
            },
            tb.largest_before,
            tb.largest_after,
            if tb.within_limits {
                ""
            } else {
                "; adjustments alone cannot bring every reading under its limit"
            }
        );
        if tb.adjustments.is_empty() {
            let _ = writeln!(s, "  no adjustment needed");
        }
        for (i, a) in tb.adjustments.iter().enumerate() {
            let _ = writeln!(s, "  {}. {}", i + 1, a.advice);
        }
    }
    if let Some(c) = &d.combination {
        let _ = writeln!(
            s,
            "\ncombined faults (distance {:.3}; no single fault comes within one threshold):",
            c.distance
        );
        for p in &c.parts {
            let _ = writeln!(
                s,
                "       {:<20}  {:<8}  {:>8.3} {:<6} {:>8.3}  {:>10}  {}",
                p.fault_name,
                blade_list(&p.blades),
                p.severity,
                p.unit,
                p.size,
                "",
                p.advice
            );
        }
    }
    let _ = writeln!(
        s,
        "\n rank  fault                 blade(s)  severity        distance  likelihood      advice"
    );
    for (i, h) in top.iter().enumerate() {
        let _ = writeln!(
            s,
            " {:>4}  {:<20}  {:<8}  {:>8.3} {:<6} {:>8.3}  {:>4.2} {:<14} {}",
            i + 1,
            h.fault_name,
            blade_list(&h.blades),
            h.severity,
            h.unit,
            h.distance,
            h.likelihood,
            in_words(h.likelihood),
            h.advice
        );
    }
    for n in &d.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

/// A severity with three significant decimals at most.
fn show_severity(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Runs the hold-out campaign (its own severities, speeds, blades and dissimilarity draws), turns
each (draw, fault) into a measured record over the campaign's speeds (seat 1/rev at the copilot
and pilot stations and every blade's track, with normal sensor noise), diagnoses it against the
database and reports fault-type and blade accuracy, severity error and the confusion matrix
over the records whose fault is of moderate or larger severity (its change from the same
rotor's baseline is at least moderate, Table 4, at some reading; weaker faults are counted but
not scored). It also fits the likelihood temperature on these records (written with
--calibrate) and, when the database already has a calibration, shows how reliable that one is
on them. Tune and calibrate on a development set, claim accuracy on a test set that was never
used for tuning (the shipped pair: campaigns/sh60_holdout.toml and campaigns/sh60_test.toml).

Example:
  rotorfault run campaigns/sh60_signatures.toml
  rotorfault evaluate --db out/sh60_signatures --holdout campaigns/sh60_holdout.toml --calibrate
  rotorfault evaluate --db out/sh60_signatures --holdout campaigns/sh60_test.toml \\
      --svg confusion.svg
  rotorfault evaluate --db out/sh60_signatures --holdout campaigns/sh60_test.toml \\
      --sweep all --sweep-svg robustness.svg      # accuracy against each mismatch")]
pub struct EvaluateArgs {
    /// The signature database: a run directory OUT/NAME, local or in an object store (s3://,
    /// gs://, az://: read through a local copy; --calibrate's file is uploaded there).
    #[arg(long, value_parser = super::place)]
    pub db: super::Place,
    /// Worker threads for the hold-out's cases and the diagnoses (default: this machine's
    /// cores).
    #[arg(short, long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// The hold-out campaign file.
    #[arg(long)]
    pub holdout: PathBuf,
    /// Progress of the hold-out's cases on stderr (with --sweep, one display over every
    /// campaign the sweep runs).
    #[arg(long, value_enum, default_value_t = super::campaign::ProgressArg::Auto)]
    pub progress: super::campaign::ProgressArg,
    /// No progress display (--progress none).
    #[arg(short, long, conflicts_with = "progress")]
    pub quiet: bool,
    /// Noise on each vibration component (cos, sin), in/s (standard deviation).
    #[arg(long, default_value_t = 0.02)]
    pub noise_in_s: f64,
    /// Noise on each track reading, in (standard deviation).
    #[arg(long, default_value_t = 0.03)]
    pub noise_track_in: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also score K noise realizations (seeds SEED..SEED+K-1) of the same solved hold-out and
    /// report each headline metric's mean and range: how much of a score is the noise draw.
    /// The main output stays that of SEED; the cases are solved once.
    #[arg(long, value_name = "K", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=1000), conflicts_with = "sweep")]
    pub noise_seeds: u32,
    /// Thresholds file (default: the shipped seed 000 Table 4).
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also write the confusion matrix as an SVG picture to this file (`-`: on standard
    /// output, in place of the table).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Build the seat readings through the raw path: acceleration time series at 1,024 Hz over
    /// 24 revolutions with tach jitter and noise, reduced by synchronous averaging.
    #[arg(long)]
    pub raw: bool,
    /// With --raw: each revolution's rotor speed varies by up to this fraction.
    #[arg(long, default_value_t = 0.005, requires = "raw")]
    pub tach_jitter: f64,
    /// With --raw: white noise on every accelerometer sample, g (standard deviation).
    #[arg(long, default_value_t = 0.002, requires = "raw")]
    pub noise_g: f64,
    /// Write the fitted likelihood calibration to DB/calibration.toml, which diagnose then uses.
    #[arg(long)]
    pub calibrate: bool,
    /// Diagnose each record's change since the same rotor's healthy record (its baseline cases,
    /// noise of their own), as `diagnose --baseline` does.
    #[arg(long)]
    pub baseline: bool,
    /// Move the hold-out's speeds by this many knots (robustness study).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub speed_offset_kt: f64,
    /// Scale the hold-out's gross weights by 1 + this (e.g. 0.05; robustness study).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub weight_offset: f64,
    /// Scale the hold-out's blade-to-blade dissimilarity by this factor (robustness study).
    #[arg(long, default_value_t = 1.0)]
    pub dissimilarity_scale: f64,
    /// The records do not state their gross weight (compared at the database's middle weight).
    #[arg(long)]
    pub no_weight: bool,
    /// The rotor's expected blade-to-blade differences, standard deviations
    /// MASS_LB,PITCH_DEG,TAB_IN (default 0.8,0.08,0.008 without --baseline, 0.05,0.005,0.0005
    /// with it).
    #[arg(long, value_parser = parse_nuisance)]
    pub nuisance: Option<crate::diagnose::classifier::Nuisance>,
    /// Robustness study: evaluate again with the records moved along an axis, one value at a
    /// time: AXIS=V1,V2,... or AXIS alone for its default values, or `all` for every axis at
    /// its defaults; repeatable. Axes: speed-offset (kt), weight-offset (fraction),
    /// dissimilarity (factor), noise (factor on every sensor noise), tach-jitter (fraction,
    /// always through the raw path). Replaces the single evaluation's output by one table per
    /// axis.
    #[arg(long, value_parser = parse_sweep, conflicts_with_all = ["calibrate", "svg"])]
    pub sweep: Vec<Vec<crate::diagnose::robustness::Sweep>>,
    /// With --sweep: also write the accuracy against every swept axis as an SVG figure to this
    /// file (`-`: on standard output, in place of the table).
    #[arg(long, requires = "sweep")]
    pub sweep_svg: Option<PathBuf>,
}

/// `--sweep AXIS=V1,V2,...`, `--sweep AXIS` (its default values) or `--sweep all`.
fn parse_sweep(s: &str) -> Result<Vec<crate::diagnose::robustness::Sweep>, String> {
    use crate::diagnose::robustness::{Axis, Sweep};
    let s = s.trim();
    if s == "all" {
        return Ok(Axis::ALL
            .iter()
            .map(|&axis| Sweep {
                axis,
                values: axis.default_values(),
            })
            .collect());
    }
    let (name, values) = s.split_once('=').unwrap_or((s, ""));
    let axis: Axis = name.trim().parse()?;
    let values = if values.trim().is_empty() {
        axis.default_values()
    } else {
        values
            .split(',')
            .map(|x| {
                let v: f64 = x
                    .trim()
                    .parse()
                    .map_err(|_| format!("{x:?} is not a number"))?;
                axis.check(v).map(|()| v)
            })
            .collect::<Result<Vec<_>, _>>()?
    };
    if values.len() > 50 {
        return Err(format!("{}: at most 50 values", axis.name()));
    }
    Ok(vec![Sweep { axis, values }])
}

/// `--nuisance MASS_LB,PITCH_DEG,TAB_IN`: three positive numbers.
fn parse_nuisance(s: &str) -> Result<crate::diagnose::classifier::Nuisance, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| format!("{x:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v.as_slice() {
        [m, p, t] if v.iter().all(|x| x.is_finite() && *x > 0.0 && *x < 100.0) => {
            Ok(crate::diagnose::classifier::Nuisance {
                mass_lb: *m,
                pitch_deg: *p,
                tab_in: *t,
            })
        }
        _ => Err("give three positive numbers below 100: MASS_LB,PITCH_DEG,TAB_IN".into()),
    }
}

pub(super) fn evaluate(args: &EvaluateArgs) -> Result<String, CliError> {
    match args.jobs {
        None => evaluate_on_pool(args),
        Some(j) => rayon::ThreadPoolBuilder::new()
            .num_threads(j as usize)
            .build()
            .map_err(|e| CliError::Failed(anyhow::anyhow!("a pool of {j} threads: {e}")))?
            .install(|| evaluate_on_pool(args)),
    }
}

/// [`evaluate`] on the current rayon pool.
fn evaluate_on_pool(args: &EvaluateArgs) -> Result<String, CliError> {
    use crate::diagnose::evaluate::{EvalOptions, evaluate_runs, score, to_markdown};
    super::one_stdin(&[
        ("--holdout", Some(args.holdout.as_path())),
        ("--thresholds", args.thresholds.as_deref()),
    ])?;
    let t = thresholds(args.thresholds.as_deref())?;
    for (name, v) in [
        ("--noise-in-s", args.noise_in_s),
        ("--noise-track-in", args.noise_track_in),
        ("--tach-jitter", args.tach_jitter),
        ("--noise-g", args.noise_g),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(CliError::config(anyhow::anyhow!(
                "{name} {v}: must be a non-negative number"
            )));
        }
    }
    for (name, v) in [
        ("--speed-offset-kt", args.speed_offset_kt),
        ("--weight-offset", args.weight_offset),
        ("--dissimilarity-scale", args.dissimilarity_scale),
    ] {
        if !v.is_finite() {
            return Err(CliError::config(anyhow::anyhow!(
                "{name} {v}: not a number"
            )));
        }
    }
    if !(-0.5..=1.0).contains(&args.weight_offset)
        || !(0.0..=100.0).contains(&args.dissimilarity_scale)
        || args.speed_offset_kt.abs() > limits::MAX_SPEED_KT
    {
        return Err(CliError::config(anyhow::anyhow!(
            "--weight-offset must lie in [-0.5, 1], --dissimilarity-scale in [0, 100], --speed-offset-kt within +/-{} kt",
            limits::MAX_SPEED_KT
        )));
    }
    for (flag, p) in [("--svg", &args.svg), ("--sweep-svg", &args.sweep_svg)] {
        if let Some(p) = p {
            super::existing_parent(flag, p)?;
        }
    }
    let holdout = crate::campaign::load(&args.holdout).map_err(CliError::config)?;
    let holdout = crate::diagnose::evaluate::mismatched(
        &holdout,
        &crate::diagnose::evaluate::Mismatch {
            speed_offset_kt: args.speed_offset_kt,
            weight_offset: args.weight_offset,
            dissimilarity_scale: args.dissimilarity_scale,
        },
    );
    let opened = if args.calibrate {
        // Held to the upload of the calibration.
        args.db
            // The whole copy: its sync checks the store holds exactly the copy's files.
            .open_locked(&format!("rotorfault evaluate --calibrate on {}", args.db))?
    } else {
        args.db.open()?
    };
    let (db, db_store) = (opened.dir.clone(), opened.remote.clone());
    let ix = load_db(&db, &args.db)?;
    let opts =
        EvalOptions {
            noise_in_s: args.noise_in_s,
            noise_track_in: args.noise_track_in,
            seed: args.seed,
            raw: args.raw.then(|| crate::diagnose::raw::Synthesis {
                speed_jitter: args.tach_jitter,
                noise_g: args.noise_g,
                ..Default::default()
            }),
            baseline: args.baseline,
            state_weight: !args.no_weight,
            diagnosis: crate::diagnose::classifier::Options {
                nuisance: args.nuisance.unwrap_or(
                    crate::diagnose::classifier::Nuisance::default_for(args.baseline),
                ),
                ..Default::default()
            },
            ..EvalOptions::default()
        };
    if !args.sweep.is_empty() {
        return sweep(args, &db, &holdout, &ix, &t, &opts);
    }
    // The database's own calibration (fitted on another hold-out set), read before any
    // --calibrate replaces it: its reliability on these records is an out-of-sample check.
    let db_temperature = database::read_calibration(&db).map_err(database_error)?;
    let runs = with_progress(args, holdout.plan().len(), |on_case| {
        crate::diagnose::evaluate::run_holdout_with(&holdout, on_case)
    });
    let (outcomes, notes) = evaluate_runs(&holdout, &runs, &ix, &t, &opts);
    let s = score(&outcomes, ix.nb);
    // The other noise realizations of the same solved cases.
    let seeds: Vec<u64> = (0..u64::from(args.noise_seeds))
        .map(|k| args.seed.wrapping_add(k))
        .collect();
    let spread = (seeds.len() > 1).then(|| {
        let mut all = vec![s.clone()];
        all.extend(crate::diagnose::evaluate::scores_at_seeds(
            &holdout,
            &runs,
            &ix,
            &t,
            &opts,
            &seeds[1..],
        ));
        crate::diagnose::evaluate::spread(&all)
    });
    let cal = crate::diagnose::evaluate::calibrate(&outcomes);
    let check = db_temperature.map(|t| crate::diagnose::evaluate::reliability_at(&outcomes, t));
    if args.calibrate {
        let c = cal.as_ref().ok_or_else(|| {
            CliError::config(anyhow::anyhow!(
                "--calibrate: no scored record to calibrate on"
            ))
        })?;
        database::write_calibration(&db, c, &holdout.name).map_err(database_error)?;
        if let Some(r) = &db_store {
            r.sync().map_err(CliError::dataset)?;
        }
    }
    if let Some(p) = &args.svg {
        let svg = crate::diagnose::evaluate::to_svg(&s);
        if super::is_stdout(p) {
            return Ok(svg);
        }
        crate::atomic::write_atomic(p, svg.as_bytes())
            .map_err(|e| CliError::io(anyhow::anyhow!("{}: {e}", p.display())))?;
    }
    Ok(match args.format {
        Format::Table => {
            let mut out = to_markdown(&s, &notes);
            if let Some(m) = &spread {
                out.push('\n');
                out.push_str(&crate::diagnose::evaluate::spread_markdown(m, &seeds));
            }
            if let Some(c) = &cal {
                out.push('\n');
                out.push_str(&c.to_markdown());
            }
            if let Some(c) = &check {
                out.push_str(&format!(
                    "\nat the database's calibration (DB/calibration.toml): temperature {:.3}, on these {} records\n\n{}",
                    c.temperature,
                    c.records,
                    c.reliability_table()
                ));
            }
            out
        }
        Format::Json => format!(
            "{}\n",
            serde_json::to_string_pretty(&EvaluateJson {
                schema_version: SCHEMA_VERSION,
                records: s.records,
                moderate_records: s.moderate,
                kind_accuracy: s.kind_accuracy,
                family_accuracy: s.family_accuracy,
                equivalent_accuracy: s.equivalent_accuracy,
                combined_records: s.combined,
                combined_found: s.combined_found,
                noise_realizations: spread.as_ref().map(|m| SpreadJson {
                    seeds: &seeds,
                    metrics: m,
                }),
                calibration: cal.as_ref().map(CalibrationJson::of),
                database_calibration: check.as_ref().map(CalibrationJson::of),
                blade_accuracy: s.blade_accuracy,
                median_severity_error: s.median_severity_error,
                confusion: s
                    .confusion
                    .iter()
                    .map(|((t, p), &count)| ConfusionJson {
                        truth: t,
                        predicted: p,
                        count,
                    })
                    .collect(),
                outcomes: outcomes.iter().map(OutcomeJson::of).collect(),
                notes: &notes,
            })
            .map_err(CliError::io)?
        ),
    })
}

/// Runs `work` with a progress display of `total` hold-out cases (`--progress`, `-q`), told of
/// each case by the callback `work` is given.
fn with_progress<T>(
    args: &EvaluateArgs,
    total: usize,
    work: impl FnOnce(&(dyn Fn(bool) + Sync)) -> T,
) -> T {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let mode = if args.quiet {
        super::campaign::ProgressArg::None
    } else {
        args.progress
    };
    let reporter = super::campaign::Reporter::new(mode, total);
    let (done, failed) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let on_case = |ok: bool| {
        let failed = failed.fetch_add(usize::from(!ok), Ordering::Relaxed) + usize::from(!ok);
        let done = done.fetch_add(1, Ordering::Relaxed) + 1;
        reporter.update(crate::runner::Progress {
            done,
            total: total.max(done),
            kept: 0,
            failed,
            case: None,
        });
    };
    let out = work(&on_case);
    reporter.finish();
    out
}

/// `evaluate --sweep`: the robustness study's tables (or JSON) and figure.
fn sweep(
    args: &EvaluateArgs,
    db: &std::path::Path,
    holdout: &crate::campaign::Campaign,
    ix: &crate::diagnose::index::SignatureIndex,
    t: &crate::classify::Thresholds,
    opts: &crate::diagnose::evaluate::EvalOptions,
) -> Result<String, CliError> {
    use crate::diagnose::robustness;
    let sweeps: Vec<robustness::Sweep> = args.sweep.iter().flatten().cloned().collect();
    let total = holdout.plan().len() * robustness::campaign_runs(&sweeps);
    let curves = with_progress(args, total, |on_case| {
        robustness::sweep(holdout, ix, t, opts, &sweeps, on_case)
    });
    if let Some(p) = &args.sweep_svg {
        let db = db
            .file_name()
            .map_or_else(|| args.db.to_string(), |n| n.to_string_lossy().into_owned());
        let title = format!(
            "Diagnosis of {} against {db}, one mismatch at a time",
            holdout.name
        );
        let svg = robustness::to_svg(&curves, &title);
        if super::is_stdout(p) {
            return Ok(svg);
        }
        crate::atomic::write_atomic(p, svg.as_bytes())
            .map_err(|e| CliError::io(anyhow::anyhow!("{}: {e}", p.display())))?;
    }
    Ok(match args.format {
        Format::Table => robustness::to_markdown(&curves),
        Format::Json => {
            #[derive(serde::Serialize)]
            struct PointJson {
                value: f64,
                moderate_records: usize,
                right_correction: f64,
                kind_accuracy: f64,
                family_accuracy: f64,
                blade_accuracy: f64,
                freeplay_records: usize,
                freeplay_found: f64,
                single_called_combined: f64,
                failed_cases: usize,
            }
            #[derive(serde::Serialize)]
            struct CurveJson {
                axis: robustness::Axis,
                label: &'static str,
                points: Vec<PointJson>,
            }
            #[derive(serde::Serialize)]
            struct SweepJson {
                schema_version: u32,
                holdout: String,
                axes: Vec<CurveJson>,
            }
            let j = SweepJson {
                schema_version: SCHEMA_VERSION,
                holdout: holdout.name.clone(),
                axes: curves
                    .iter()
                    .map(|c| CurveJson {
                        axis: c.axis,
                        label: c.axis.label(),
                        points: c
                            .points
                            .iter()
                            .map(|p| PointJson {
                                value: p.value,
                                moderate_records: p.scores.moderate,
                                right_correction: p.scores.equivalent_accuracy,
                                kind_accuracy: p.scores.kind_accuracy,
                                family_accuracy: p.scores.family_accuracy,
                                blade_accuracy: p.scores.blade_accuracy,
                                freeplay_records: p.scores.freeplay,
                                freeplay_found: p.scores.freeplay_found,
                                single_called_combined: p.scores.single_called_combined,
                                failed_cases: p.failed_cases,
                            })
                            .collect(),
                    })
                    .collect(),
            };
            format!(
                "{}\n",
                serde_json::to_string_pretty(&j).map_err(CliError::io)?
            )
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regime names become file names that stay inside the directory: no separator, no
    /// leading dot, white space left out, nothing empty.
    #[test]
    fn regime_names_are_safe_file_stems() {
        assert_eq!(file_stem("120 kt"), "120kt");
        assert_eq!(file_stem("hover"), "hover");
        assert_eq!(file_stem("80.5 kt"), "80.5kt");
        assert_eq!(file_stem("../../etc/passwd"), "_.._etc_passwd");
        assert_eq!(file_stem(".."), "regime");
        assert_eq!(file_stem("a/b\\c:d"), "a_b_c_d");
        assert_eq!(file_stem("   "), "regime");
        assert_eq!(file_stem("vitesse été"), "vitesse_t_");
        assert_eq!(file_stem(&"x".repeat(300)).len(), 64);
        for s in ["../x", "/abs", "..", ".hidden", "a/../../b"] {
            let p = Path::new("/dir").join(format!("{}-polar.svg", file_stem(s)));
            assert_eq!(p.parent(), Some(Path::new("/dir")), "{s}");
        }
    }

    /// Without an RT&B solution the charts show what was measured only; a regime without 1/rev
    /// vibration has no clock chart, one without track no track chart; two regimes of one file
    /// name get distinct ones; track in the record's mm, from the blade mean.
    #[test]
    fn charts_per_regime_as_the_record_has_them() {
        use crate::diagnose::classifier::Diagnosis;
        use crate::diagnose::record::{Record, Regime, Track, TrackUnit, Vibration};
        let vib = |harmonic| Vibration {
            sensor: "copilot_vertical".into(),
            harmonic,
            magnitude_in_s: 0.3,
            phase_deg: 90.0,
        };
        let track: Vec<Track> = (1..=4)
            .map(|b| Track {
                blade: b,
                flap_in: if b == 2 { 0.4 } else { 0.0 },
                lag_in: 0.0,
                lag_measured: false,
            })
            .collect();
        let rec = Record {
            regimes: vec![
                Regime {
                    speed_kt: 80.0,
                    name: Some("80 kt".into()),
                    vibration: vec![vib(1)],
                    ..Regime::default()
                },
                Regime {
                    speed_kt: 80.0,
                    vibration: vec![vib(1)],
                    track: track.clone(),
                    ..Regime::default()
                },
                Regime {
                    speed_kt: 0.0,
                    name: Some("hover".into()),
                    vibration: vec![vib(2)],
                    track,
                    ..Regime::default()
                },
            ],
            track_unit: TrackUnit::Mm,
            ..Record::default()
        };
        let d = Diagnosis {
            verdict: Verdict::NoFault,
            record_size: 0.5,
            no_fault_distance: 0.5,
            no_fault_likelihood: 1.0,
            hypotheses: Vec::new(),
            primary: None,
            adjustments: None,
            combination: None,
            regimes: Vec::new(),
            notes: Vec::new(),
        };
        let out = charts(&rec, &d, "no fault", Thresholds::table4(), false);
        let changed = charts(&rec, &d, "no fault", Thresholds::table4(), true);
        assert!(
            changed[0]
                .1
                .contains("80 kt: 1/rev seat vibration, change since the baseline")
        );
        let names: Vec<&str> = out.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "80kt-polar.svg",
                "80kt-2-polar.svg",
                "80kt-2-track.svg",
                "hover-track.svg"
            ]
        );
        let polar = &out[0].1;
        assert_eq!(polar.matches("class=\"vector\"").count(), 1, "{polar}");
        assert!(!polar.contains("after"), "{polar}");
        assert!(polar.contains("no RT&amp;B solution"), "{polar}");
        // The tach at blade 1 over the tail: 90 deg is 3:00; the station by its sh60 channel.
        assert!(polar.contains("A before: 0.30 in/s at 3:00"), "{polar}");
        assert!(polar.contains("A = copilot_vertical"), "{polar}");
        let track = &out[2].1;
        assert_eq!(track.matches("class=\"bar\"").count(), 4, "{track}");
        assert!(track.contains("mm from the blade mean") && track.contains("±6.35 mm"));
        // Blade 2 is 0.4 in high, 0.3 in above the mean: 7.6 mm.
        assert!(track.contains(">7.6<"), "{track}");
    }
}
