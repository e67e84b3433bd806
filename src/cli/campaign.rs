//! `rotorfault plan`, `run` and `finalize`: campaigns from the command line.

use std::fmt::Write as _;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::CliError;
use crate::campaign::{self, Campaign};
use crate::dataset::Layout;
use crate::dataset::finalize::{FinalizeError, Options, finalize_with};
use crate::runner::{self, Existing, Progress, RunError, Shard};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressArg {
    /// A bar on a terminal, log lines otherwise.
    Auto,
    /// A bar; off a terminal (where a bar cannot be drawn) log lines, said once.
    Bar,
    /// A line at most every 10 s, and at the end.
    Log,
    /// Nothing until the summary.
    None,
}

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Prints the number of cases per fault entry and per shard, the campaign hash (which changes
whenever a case or the output layout changes, not with comments) and a run-time estimate from
a few calibration cases run here, on one thread each.

Example:
  rotorfault plan campaigns/ganguli1995_forward.toml --shard-count 4")]
pub struct PlanArgs {
    /// The campaign file (TOML; see campaigns/README.md and schemas/campaign.schema.json; `-`:
    /// standard input).
    pub campaign: PathBuf,
    /// Shards to split the campaign into.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub shard_count: u32,
    /// Worker threads per shard assumed for the estimate (default: this machine's cores).
    #[arg(short, long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Calibration cases to run for the estimate (0: no estimate).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(0..=50))]
    pub calibrate: u32,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

#[derive(Debug, clap::Args)]
#[command(after_help = RUN_HELP)]
pub struct RunArgs {
    /// The campaign file (TOML; `-`: standard input).
    pub campaign: PathBuf,
    /// Output directory; the dataset goes to OUT/NAME/data/{cases,harmonics}/*.parquet. A local
    /// path or an object-store URL (s3://BUCKET/PREFIX, gs://, az://; see below).
    #[arg(short, long, default_value = "out", value_parser = super::output_place)]
    pub out: super::Place,
    /// Worker threads (default: this machine's cores).
    #[arg(short, long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// This process's shard (0-based; default from the batch scheduler's environment).
    #[arg(long, requires = "shard_count")]
    pub shard_index: Option<u32>,
    /// Number of shards.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub shard_count: Option<u32>,
    /// Keep the complete files of a previous run of this shard and run the rest.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Delete this shard's files from a previous run and run everything.
    #[arg(long)]
    pub force: bool,
    /// Progress display on stderr.
    #[arg(long, value_enum, default_value_t = ProgressArg::Auto)]
    pub progress: ProgressArg,
    /// No progress display (--progress none).
    #[arg(short, long, conflicts_with = "progress")]
    pub quiet: bool,
    /// When the run finalizes itself (unsharded), skip the derived deltas and features tables.
    #[arg(long)]
    pub no_derived: bool,
    /// A line per finished case on stderr: plan index, case id, fault, condition, status (and
    /// why, when it did not converge) and wall time.
    #[arg(short, long)]
    pub verbose: bool,
}

const RUN_HELP: &str = "Runs the campaign's cases on a thread pool (one case per task) and writes a Parquet dataset:
OUT/NAME/data/cases/*.parquet (one row per case) and OUT/NAME/data/harmonics/*.parquet (hub,
blade-tip and pitch-link harmonics, long format); schemas/ documents every column. Files are
written whole (staging file, fsync, rename), so a killed run leaves only complete files and
--resume finishes it without losing or repeating a case. A case that does not converge is a
row with its status and message. An unsharded run finalizes itself (see `rotorfault finalize
--help`: the derived deltas and features tables, the dataset card README.md, manifest.json
and _SUCCESS).

Sharding: case i of the plan belongs to shard i mod N. Without --shard-index the index comes
from SLURM_ARRAY_TASK_ID (as it is: the task id is the shard), JOB_COMPLETION_INDEX
(Kubernetes Indexed Jobs) or AWS_BATCH_JOB_ARRAY_INDEX, in that order; without --shard-count
the count comes from SLURM_ARRAY_TASK_COUNT, but only for a whole array 0..N-1 in steps of one:
a resubmission of some tasks (sbatch --array=3,7 of an 8-shard run) needs --shard-count 8. Shards write disjoint,
deterministically named files into the same OUT/NAME/data, so a retried or duplicated task
rewrites the same files. Run `rotorfault finalize OUT/NAME` when all shards are done.

A run holds its directory (a sharded run, its shard) under an advisory lock: a second run into
it exits 2 and names the holder (pid, host, start time). --resume refuses files written from
another text of the campaign file (an edited description or comment).

Object storage (--out s3://BUCKET/PREFIX, gs://, az://; also every dataset argument of finalize,
featuremap, report, diagnose --db and evaluate --db): the run works in a local copy of the
dataset under $ROTORFAULT_CACHE_DIR (default ~/.cache/rotorfault/SCHEME/BUCKET/PREFIX/NAME),
first brought up to date from the store (so --resume keeps what the store holds, whichever
machine wrote it), and uploads each file as one PUT as soon as it is complete, a chunk's cases
file last; finalize then uploads its files with manifest.json after the data and _SUCCESS last.
Credentials and endpoint from the store's usual variables (AWS_ACCESS_KEY_ID, AWS_REGION,
AWS_ENDPOINT_URL, AWS_ALLOW_HTTP=true for http; GOOGLE_SERVICE_ACCOUNT; AZURE_STORAGE_*). The
store has no lock: run one task per shard index.

Exit codes: 0 every case converged; 1 some cases did not converge or failed (the dataset is
still complete and valid); 2 usage or configuration error, output directory in use or not
writable (do not retry); 3 I/O error (retry).

Examples:
  rotorfault run campaigns/smoke.toml
  rotorfault run campaigns/training_grid.toml --out /scratch/rf --shard-count 16   # in a Slurm array
  rotorfault run campaigns/ganguli1995_forward.toml --resume
  rotorfault run campaigns/smoke.toml --out s3://my-bucket/rotorfault   # then s3://my-bucket/rotorfault/smoke";

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Checks that every shard's files are present, readable (every page's CRC-32), of one campaign,
campaign text and schema, and hold every planned case exactly once; then derives two tables
from cases and harmonics (unless --no-derived): data/deltas (each faulted case minus its
baseline, per quantity and harmonic, long) and data/features (one row per case, one column per
quantity, harmonic and part, units in the names and in the field metadata); then writes the
dataset card OUT/NAME/README.md (Hugging Face `datasets` loads each table by name from it),
OUT/NAME/manifest.json (with each file's SHA-256) and OUT/NAME/_SUCCESS. It first removes any
earlier card, manifest.json, _SUCCESS and derived tables, so a failed finalize leaves none.

With --compact it then rewrites the run's tables as few files of about --target-size-mb each,
Hive-partitioned by fault kind (data/TABLE/fault_kind=KIND/part-NNNNN.parquet, the partition
column in the path only, as Spark writes it), cases sorted by speed_kt then case_id, the other
tables by case_id, with the order in each file's sorting_columns; every compacted file is in
place before the manifest is written, and the manifest before the chunk files go: a finalize
after a kill removes a half-written compaction, or completes one from its manifest (checking
every compacted file first). Read a compacted table as a directory or with
data/TABLE/**/*.parquet. A compacted dataset cannot be resumed; finalize on it re-checks it.

With --verify it only reads: every file's size and SHA-256 against manifest.json, and no file
beside them.
Exit 1 when shards are missing or files disagree or changed (the message lists them), 2 when
DIR is not a run directory, is in use by a run, or cannot be written; 3 on an I/O error.")]
pub struct FinalizeArgs {
    /// The run directory OUT/NAME, local or in an object store (s3://, gs://, az://: checked
    /// and finalized in a local copy, the results uploaded, _SUCCESS last).
    #[arg(value_parser = super::place)]
    pub dir: super::Place,
    /// Check the files against manifest.json (sizes and SHA-256) without writing anything.
    #[arg(long)]
    pub verify: bool,
    /// Skip the derived deltas and features tables (data/deltas, data/features).
    #[arg(long, conflicts_with = "verify")]
    pub no_derived: bool,
    /// After the checks, rewrite the run's chunk files as few large files, Hive-partitioned by
    /// fault kind (data/TABLE/fault_kind=KIND/part-NNNNN.parquet); the chunk files go.
    #[arg(long, conflicts_with = "verify")]
    pub compact: bool,
    /// The size of a compacted file, MB (10^6 bytes).
    #[arg(long, value_name = "MB", default_value_t = 128.0, requires = "compact",
          value_parser = positive_mb)]
    pub target_size_mb: f64,
}

fn positive_mb(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1e6 => Ok(v),
        _ => Err(format!(
            "{s:?} is not a size in MB above 0 (at most 1000000)"
        )),
    }
}

fn load(path: &Path) -> Result<Campaign, CliError> {
    campaign::load(path).map_err(CliError::config)
}

fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The version of the `plan --format json` layout; a change of its keys or their meaning
/// raises it.
pub const SCHEMA_VERSION: u32 = 1;

#[derive(serde::Serialize)]
struct ByFault {
    fault_name: String,
    cases: usize,
}

#[derive(serde::Serialize)]
struct ShardJson {
    shard: usize,
    cases: usize,
    files: usize,
}

#[derive(serde::Serialize)]
struct CalibrationJson {
    cases: usize,
    mean_case_s: Option<f64>,
    jobs: usize,
    estimated_shard_s: Option<f64>,
}

/// `plan --format json`.
#[derive(serde::Serialize)]
struct PlanJson<'a> {
    schema_version: u32,
    campaign: &'a str,
    file: String,
    hash: &'a str,
    rotor: &'a str,
    cases: usize,
    conditions: usize,
    draws: usize,
    cases_per_file: usize,
    by_fault: Vec<ByFault>,
    shards: Vec<ShardJson>,
    calibration: CalibrationJson,
}

pub(super) fn plan(args: &PlanArgs) -> Result<String, CliError> {
    let c = load(&args.campaign)?;
    let total = c.case_count();
    let n = args.shard_count as usize;
    let jobs = args.jobs.map_or_else(default_jobs, |j| j as usize);
    let hash = c.hash();
    let per_shard: Vec<(usize, usize, usize)> = (0..n)
        .map(|s| {
            let ch = runner::chunks(&c, Shard { index: s, count: n });
            (s, ch.iter().map(|x| x.len).sum(), ch.len())
        })
        .collect();
    // Calibration: evenly spaced cases, one thread each.
    let k = (args.calibrate as usize).min(total);
    let mut secs = Vec::new();
    for i in 0..k {
        let case = c.case(i * total / k);
        let rows = runner::run_one(&c, &case);
        secs.push(rows.case[0].wall_time_s);
    }
    let mean = (!secs.is_empty()).then(|| secs.iter().sum::<f64>() / secs.len() as f64);
    let largest_shard = per_shard.iter().map(|x| x.1).max().unwrap_or(0);
    // A pool of `jobs` threads keeps about 95 % of them busy (measured, README).
    let estimate = mean.map(|m| m * largest_shard as f64 / (jobs as f64 * 0.95));
    let draws = c.dissimilarity.map_or(1, |d| d.draws);
    match args.format {
        Format::Json => {
            let v = PlanJson {
                schema_version: SCHEMA_VERSION,
                campaign: &c.name,
                file: c.source.display().to_string(),
                hash: &hash,
                rotor: &c.rotor_spec,
                cases: total,
                conditions: c.conditions.len(),
                draws,
                cases_per_file: c.output.cases_per_file,
                by_fault: c
                    .cases_per_fault_name()
                    .into_iter()
                    .map(|(fault_name, cases)| ByFault { fault_name, cases })
                    .collect(),
                shards: per_shard
                    .iter()
                    .map(|&(shard, cases, files)| ShardJson {
                        shard,
                        cases,
                        files,
                    })
                    .collect(),
                calibration: CalibrationJson {
                    cases: secs.len(),
                    mean_case_s: mean,
                    jobs,
                    estimated_shard_s: estimate,
                },
            };
            Ok(format!(
                "{}\n",
                serde_json::to_string_pretty(&v).map_err(CliError::io)?
            ))
        }
        Format::Table => {
            let mut s = String::new();
            let _ = writeln!(
                s,
                "campaign {} ({}), hash {hash}",
                c.name,
                c.source.display()
            );
            let _ = writeln!(
                s,
                "rotor {}: {} conditions x {} case(s) each (1 baseline + {} faulted) x {draws} draw(s) = {} cases",
                c.rotor_spec,
                c.conditions.len(),
                1 + c.faults.len(),
                c.faults.len(),
                total
            );
            let _ = writeln!(s, "\nfault_name                       cases");
            for (name, k) in c.cases_per_fault_name() {
                let _ = writeln!(s, "{name:<30} {k:>7}");
            }
            let _ = writeln!(
                s,
                "\nshard    cases   files ({} cases per file)",
                c.output.cases_per_file
            );
            for (sh, k, f) in &per_shard {
                let _ = writeln!(s, "{sh:>5} {k:>8} {f:>7}");
            }
            match (mean, estimate) {
                (Some(m), Some(e)) => {
                    let _ = writeln!(
                        s,
                        "\nestimate: {:.3} s per case (mean of {} calibration cases); about {} per shard on {jobs} thread(s)",
                        m,
                        secs.len(),
                        human(e)
                    );
                }
                _ => {
                    let _ = writeln!(s, "\nestimate: none (--calibrate 0)");
                }
            }
            Ok(s)
        }
    }
}

fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The shard from the flags, else from a batch scheduler's environment.
fn shard_from(
    index: Option<u32>,
    count: Option<u32>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Shard, CliError> {
    let num = |k: &str| -> Result<Option<i64>, CliError> {
        match env(k) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<i64>()
                .map(Some)
                .map_err(|_| CliError::config(anyhow::anyhow!("{k}={v:?} is not an integer"))),
        }
    };
    // Slurm: the task id is the shard index as it is. An array's own MIN, STEP and COUNT
    // describe the tasks submitted, not the shards: a resubmission of failed tasks
    // (`sbatch --array=3,7` of an 8-shard run) has MIN 3 and COUNT 2, and must still run shards
    // 3 and 7 of 8. So COUNT is the shard count only for a whole array 0..COUNT-1 in steps of
    // one; any other array needs --shard-count.
    let slurm = num("SLURM_ARRAY_TASK_ID")?.map(|id| (id, "SLURM_ARRAY_TASK_ID"));
    let count = match count {
        Some(c) => Some(c as usize),
        None if slurm.is_some() => {
            let (min, max, step) = (
                num("SLURM_ARRAY_TASK_MIN")?,
                num("SLURM_ARRAY_TASK_MAX")?,
                num("SLURM_ARRAY_TASK_STEP")?,
            );
            match num("SLURM_ARRAY_TASK_COUNT")? {
                Some(c)
                    if c > 0
                        && min.unwrap_or(0) == 0
                        && max.is_none_or(|m| m == c - 1)
                        && step.unwrap_or(1) == 1 =>
                {
                    Some(c as usize)
                }
                Some(c) => {
                    let shown = |v: Option<i64>| v.map_or("unset".to_string(), |v| v.to_string());
                    return Err(CliError::config(anyhow::anyhow!(
                        "SLURM_ARRAY_TASK_ID is the shard index, but this array is not the whole \
                         0..N-1 (SLURM_ARRAY_TASK_MIN {}, MAX {}, STEP {}, COUNT {c}: a \
                         resubmission of some tasks?): give --shard-count N, the run's shard count",
                        shown(min),
                        shown(max),
                        shown(step)
                    )));
                }
                None => None,
            }
        }
        None => None,
    };
    let Some(count) = count else {
        return Ok(Shard::WHOLE);
    };
    let (idx, from) = match index {
        Some(i) => (i as i64, "--shard-index"),
        None => match slurm {
            Some(s) => s,
            None => match num("JOB_COMPLETION_INDEX")? {
                Some(i) => (i, "JOB_COMPLETION_INDEX"),
                None => match num("AWS_BATCH_JOB_ARRAY_INDEX")? {
                    Some(i) => (i, "AWS_BATCH_JOB_ARRAY_INDEX"),
                    None => {
                        return Err(CliError::config(anyhow::anyhow!(
                            "--shard-count {count} needs --shard-index or a scheduler index (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, AWS_BATCH_JOB_ARRAY_INDEX)"
                        )));
                    }
                },
            },
        },
    };
    if idx < 0 || idx as usize >= count {
        return Err(CliError::config(anyhow::anyhow!(
            "shard index {idx} (from {from}) is outside 0..{count}"
        )));
    }
    Ok(Shard {
        index: idx as usize,
        count,
    })
}

/// Draws progress: an indicatif bar, or a log line at most every 10 s (and at the end).
pub(super) struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    log: bool,
    /// A line per finished case (`run -v`).
    cases: bool,
    start: Instant,
    last: Mutex<Option<Instant>>,
}

/// The line `run -v` prints for a finished case.
fn case_line(c: &runner::CaseNote) -> String {
    let why = match &c.message {
        Some(m) if c.status != "converged" => format!(" ({m})"),
        _ => String::new(),
    };
    format!(
        "case {} {} {}: {}{why}, {:.3} s",
        c.case_index, c.case_id, c.label, c.status, c.wall_time_s
    )
}

/// The bar's rate, rounded (one decimal, or none from 100 cases/s): "-" until a case is done
/// (the bar's own rate read "0/s" then).
fn rate_text(done: u64, elapsed_s: f64) -> String {
    if done == 0 || elapsed_s <= 0.0 {
        return "- cases/s".into();
    }
    let r = done as f64 / elapsed_s;
    if r >= 100.0 {
        format!("{r:.0} cases/s")
    } else {
        format!("{r:.1} cases/s")
    }
}

/// Time left at the rate so far, in whole seconds or minutes, or hours to a tenth: "-" until a
/// case is done
/// (the bar's own ETA read "0s" then).
fn eta_text(done: u64, total: u64, elapsed_s: f64) -> String {
    if done == 0 || elapsed_s <= 0.0 {
        return "-".into();
    }
    let left = total.saturating_sub(done) as f64 * elapsed_s / done as f64;
    match left {
        l if l < 90.0 => format!("{l:.0} s"),
        l if l < 5400.0 => format!("{:.0} min", l / 60.0),
        l => format!("{:.1} h", l / 3600.0),
    }
}

impl Reporter {
    pub(super) fn new(mode: ProgressArg, total: usize) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let (bar, log) = match mode {
            ProgressArg::Auto if terminal => (true, false),
            ProgressArg::Auto => (false, true),
            ProgressArg::Bar if terminal => (true, false),
            ProgressArg::Bar => {
                let _ = writeln!(
                    std::io::stderr(),
                    "progress: stderr is not a terminal, so log lines instead of a bar"
                );
                (false, true)
            }
            ProgressArg::Log => (false, true),
            ProgressArg::None => (false, false),
        };
        let bar = bar.then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} cases, {rate}, ETA {left} {msg}",
            ) {
                let style = style
                    .with_key(
                        "rate",
                        |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                            let _ = w.write_str(&rate_text(s.pos(), s.elapsed().as_secs_f64()));
                        },
                    )
                    .with_key(
                        "left",
                        |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                            let (pos, len) = (s.pos(), s.len().unwrap_or(0));
                            let _ = w.write_str(&eta_text(pos, len, s.elapsed().as_secs_f64()));
                        },
                    );
                b.set_style(style.progress_chars("=> "));
            }
            b
        });
        Reporter {
            bar,
            log,
            cases: false,
            start: Instant::now(),
            last: Mutex::new(None),
        }
    }

    /// Also a line per finished case, above the bar or among the log lines.
    pub(super) fn with_case_lines(mut self, on: bool) -> Self {
        self.cases = on;
        self
    }

    pub(super) fn update(&self, p: Progress) {
        if let Some(c) = p.case.as_ref().filter(|_| self.cases) {
            match &self.bar {
                Some(b) => b.println(case_line(c)),
                None => {
                    let _ = writeln!(std::io::stderr(), "{}", case_line(c));
                }
            }
        }
        if let Some(b) = &self.bar {
            // The cases of this run: kept ones (--resume) are neither counted in its rate nor
            // left for its time.
            b.set_length(p.total.saturating_sub(p.kept) as u64);
            b.set_position(p.done.saturating_sub(p.kept) as u64);
            let mut msg = Vec::new();
            if p.kept > 0 {
                msg.push(format!("{} kept from before", p.kept));
            }
            if p.failed > 0 {
                msg.push(format!("{} not converged/failed", p.failed));
            }
            if !msg.is_empty() {
                b.set_message(format!("({})", msg.join(", ")));
            }
        }
        if self.log {
            let now = Instant::now();
            let Ok(mut last) = self.last.lock() else {
                return;
            };
            let due = last.is_none_or(|t| now - t >= Duration::from_secs(10));
            if due || p.done == p.total {
                *last = Some(now);
                let el = self.start.elapsed().as_secs_f64();
                let ran = p.done - p.kept;
                let rate = if el > 0.0 { ran as f64 / el } else { 0.0 };
                let eta = if rate > 0.0 {
                    format!("{:.0} s", (p.total - p.done) as f64 / rate)
                } else {
                    "-".into()
                };
                let _ = writeln!(
                    std::io::stderr(),
                    "progress: {}/{} cases ({:.0} %), {rate:.1} cases/s, ETA {eta}, {} not converged/failed{}",
                    p.done,
                    p.total,
                    100.0 * p.done as f64 / p.total.max(1) as f64,
                    p.failed,
                    if p.kept > 0 {
                        format!(", {} kept from before", p.kept)
                    } else {
                        String::new()
                    }
                );
            }
        }
    }

    pub(super) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

pub(super) fn run(args: &RunArgs) -> Result<String, CliError> {
    let c = load(&args.campaign)?;
    let shard = shard_from(args.shard_index, args.shard_count, &|k| {
        std::env::var(k).ok()
    })?;
    let jobs = args.jobs.map_or_else(default_jobs, |j| j as usize);
    let existing = match (args.resume, args.force) {
        (true, _) => Existing::Resume,
        (_, true) => Existing::Force,
        _ => Existing::Refuse,
    };
    let place = args.out.join(&c.name);
    let remote = place.remote()?;
    let mut _copy_lock = None;
    let layout = match (&remote, &place) {
        (None, super::Place::Local(root)) => Layout::at(root),
        (None, super::Place::Store(_)) => unreachable!("a store place has a remote"),
        (Some(r), _) => {
            // Held to the last upload; shared by the shards of one copy.
            _copy_lock = Some(
                crate::dataset::lock::mirror(
                    r.root(),
                    shard.count > 1,
                    &format!("rotorfault run {} into {place}", c.name),
                )
                .map_err(CliError::config)?,
            );
            // This shard's chunk files and the dataset's other files (a stale manifest or
            // _SUCCESS the run removes); other shards' chunks stay in the store only.
            let (index, count) = (shard.index, shard.count);
            super::pull(r, |rel| crate::dataset::remote::of_shard(rel, index, count))?;
            Layout::mirrored(std::sync::Arc::clone(r))
        }
    };
    let total = runner::chunks(&c, shard).iter().map(|x| x.len).sum();
    let progress = if args.quiet {
        ProgressArg::None
    } else {
        args.progress
    };
    let reporter = Reporter::new(progress, total).with_case_lines(args.verbose);
    let t0 = Instant::now();
    let result = runner::run_shard(&c, &layout, shard, jobs, existing, &|p| reporter.update(p));
    reporter.finish();
    let saved = remote.as_ref().map_or(Ok(()), |r| r.save_state());
    let s = result.map_err(|e| match e {
        RunError::Config(m) => CliError::config(anyhow::anyhow!(m)),
        RunError::Lock(l) => CliError::config(l),
        RunError::Dataset(d) => CliError::dataset(d),
    })?;
    saved.map_err(CliError::dataset)?;
    let elapsed = t0.elapsed().as_secs_f64();

    let mut out = String::new();
    let _ = writeln!(
        out,
        "campaign {} (hash {}), shard {}/{}: {} cases",
        c.name,
        c.hash(),
        shard.index,
        shard.count,
        s.shard_cases
    );
    let _ = writeln!(
        out,
        "ran {} ({} kept from a previous run): {} converged, {} not converged, {} failed",
        s.ran, s.kept, s.converged, s.not_converged, s.failed
    );
    if s.ran > 0 {
        let _ = writeln!(
            out,
            "{:.1} s elapsed on {jobs} thread(s): {:.1} cases/s, {:.3} s per case",
            elapsed,
            s.ran as f64 / elapsed.max(1e-9),
            s.case_seconds / s.ran as f64
        );
    }
    let _ = writeln!(
        out,
        "\nfault_name                       cases  not converged/failed"
    );
    for (name, k, bad) in &s.by_fault {
        let _ = writeln!(out, "{name:<30} {k:>7} {bad:>7}");
    }
    let data = place.join("data");
    let _ = writeln!(out, "\ndataset: {data}");
    if shard.count == 1 {
        let options = Options {
            derived: !args.no_derived,
            compact: None,
        };
        let finalized = finalize_with(&layout.root, options);
        if let Some(r) = &remote
            && !matches!(finalized, Err(FinalizeError::Lock(_)))
        {
            r.sync().map_err(CliError::dataset)?;
        }
        let m = finalized.map_err(|e| match e {
            FinalizeError::Dataset(d) => CliError::dataset(d),
            FinalizeError::Lock(l) => CliError::config(l),
            other => CliError::io(anyhow::anyhow!("{other}")),
        })?;
        let _ = writeln!(out, "manifest: {}", place.join("manifest.json"));
        let _ = writeln!(
            out,
            "query:   duckdb -c \"SELECT fault_kind, count(*) FROM '{data}/cases/*.parquet' GROUP BY ALL\"{}",
            if remote.is_some() {
                "   (DuckDB's httpfs extension, and a secret for the store)"
            } else {
                ""
            }
        );
        debug_assert_eq!(m.plan_cases, c.case_count());
    } else {
        let _ = writeln!(out, "when every shard is done: rotorfault finalize {place}");
    }
    let bad = s.not_converged + s.failed;
    if bad > 0 {
        return Err(CliError::SomeFailed {
            output: out,
            error: anyhow::anyhow!(
                "{bad} of {} cases did not converge or failed (status and message in the cases table)",
                s.ran
            ),
        });
    }
    Ok(out)
}

fn finalize_error(e: FinalizeError) -> CliError {
    match e {
        FinalizeError::NotADataset { .. } | FinalizeError::Lock(_) => CliError::config(e),
        FinalizeError::Incomplete { .. } => CliError::Failed(e.into()),
        FinalizeError::Dataset(d) => CliError::dataset(d),
    }
}

pub(super) fn finalize_cmd(args: &FinalizeArgs) -> Result<String, CliError> {
    let opened = args
        .dir
        .open_locked(&format!("rotorfault finalize {}", args.dir))?;
    let (dir, remote) = (opened.dir.clone(), opened.remote.clone());
    if args.verify {
        // Of the store's dataset: the copy was just made its bytes.
        let v = crate::dataset::finalize::verify(&dir).map_err(finalize_error)?;
        return Ok(format!(
            "{}: campaign {} (hash {}): {} files, {} bytes, match manifest.json (sizes and SHA-256)\n",
            args.dir, v.campaign_name, v.campaign_hash, v.files, v.bytes
        ));
    }
    let options = Options {
        derived: !args.no_derived,
        compact: args
            .compact
            .then(|| (args.target_size_mb * 1e6).round().max(1.0) as u64),
    };
    let finalized = finalize_with(&dir, options);
    // A failed finalize leaves no manifest or _SUCCESS, nor an unfinished compaction: the store
    // follows it too (only a copy another process holds is left alone).
    if let Some(r) = &remote
        && !matches!(finalized, Err(FinalizeError::Lock(_)))
    {
        r.sync().map_err(CliError::dataset)?;
    }
    let m = finalized.map_err(finalize_error)?;
    let counts: Vec<String> = m
        .status_counts
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    let mut out = format!(
        "{}: campaign {} (hash {}), {} cases in {} shard(s): {}\n",
        args.dir,
        m.campaign_name,
        m.campaign_hash,
        m.plan_cases,
        m.shard_count,
        counts.join(", "),
    );
    for d in crate::dataset::derived::Derived::ALL {
        if let Some(rows) = m.json["tables"][d.name()]["rows"].as_u64() {
            let _ = writeln!(
                out,
                "wrote {} ({rows} rows)",
                args.dir.join("data").join(d.name())
            );
        }
    }
    if let Some(p) = m.json["partition_by"].as_str() {
        for t in crate::dataset::Table::ALL {
            let files = m.json["tables"][t.name()]["files"]
                .as_array()
                .map_or(0, Vec::len);
            if files > 0 {
                let _ = writeln!(
                    out,
                    "compacted {} into {files} file(s) partitioned by {p}: {}",
                    t.name(),
                    args.dir.join("data").join(t.name()).join("**/*.parquet")
                );
            }
        }
    }
    let _ = writeln!(
        out,
        "wrote {}, {} and {}",
        args.dir.join("README.md"),
        args.dir.join("manifest.json"),
        args.dir.join("_SUCCESS")
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bar's rate and time left say "-" before the first case (they read "0/s" and "0s"),
    /// then round: a decimal below 100 cases/s, whole seconds, minutes, hours.
    #[test]
    fn a_case_line_says_which_case_how_it_ended_and_why() {
        let mut c = runner::CaseNote {
            case_index: 7,
            case_id: "c1cd1be69e28f439".into(),
            label: "pitch_link -1 deg blade 1, 80 kt, 16000 lb".into(),
            status: "converged",
            message: Some("ignored when converged".into()),
            wall_time_s: 0.03125,
        };
        assert_eq!(
            case_line(&c),
            "case 7 c1cd1be69e28f439 pitch_link -1 deg blade 1, 80 kt, 16000 lb: converged, 0.031 s"
        );
        c.status = "failed";
        c.message = Some("CT/sigma 0.19 beyond stall".into());
        assert!(case_line(&c).ends_with(": failed (CT/sigma 0.19 beyond stall), 0.031 s"));
    }

    #[test]
    fn the_bars_rate_and_time_left_before_and_after_the_first_case() {
        assert_eq!(rate_text(0, 3.0), "- cases/s");
        assert_eq!(eta_text(0, 100, 3.0), "-");
        assert_eq!(rate_text(5, 0.0), "- cases/s");
        assert_eq!(rate_text(7, 3.0), "2.3 cases/s");
        assert_eq!(rate_text(1000, 3.0), "333 cases/s");
        assert_eq!(eta_text(10, 30, 20.0), "40 s");
        assert_eq!(eta_text(10, 100, 20.0), "3 min");
        assert_eq!(eta_text(1, 10_000, 2.0), "5.6 h");
        assert_eq!(eta_text(30, 30, 20.0), "0 s");
    }

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(a, _)| *a == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn shard_index_comes_from_the_scheduler() {
        let s = shard_from(None, None, &env(&[])).ok().unwrap();
        assert_eq!(s, Shard::WHOLE);
        // A whole Slurm array 0-3 (`sbatch --array=0-3`): task 3 is shard 3 of 4.
        let v = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        let s = shard_from(None, None, &env(&v)).ok().unwrap();
        assert_eq!(s, Shard { index: 3, count: 4 });
        // Failed tasks 3 and 7 of an 8-shard run resubmitted (`sbatch --array=3,7`): what Slurm
        // sets for the second; the task id is the shard, the count must be given.
        let v = [
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_STEP", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        let s = shard_from(None, Some(8), &env(&v)).ok().unwrap();
        assert_eq!(s, Shard { index: 7, count: 8 });
        let e = match shard_from(None, None, &env(&v)) {
            Err(CliError::Config(e)) => e.to_string(),
            other => panic!("{other:?}"),
        };
        assert!(e.contains("--shard-count") && e.contains("MIN 3"), "{e}");
        // An array 1-4 is not shards 0-3: refused without the count, and with it task 4 of 4
        // is outside the run.
        let v = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert!(shard_from(None, None, &env(&v)).is_err());
        assert!(shard_from(None, Some(4), &env(&v)).is_err());
        let s = shard_from(None, Some(8), &env(&[("JOB_COMPLETION_INDEX", "7")]))
            .ok()
            .unwrap();
        assert_eq!(s, Shard { index: 7, count: 8 });
        let s = shard_from(None, Some(3), &env(&[("AWS_BATCH_JOB_ARRAY_INDEX", "0")]))
            .ok()
            .unwrap();
        assert_eq!(s, Shard { index: 0, count: 3 });
        // The flag wins over the environment.
        let s = shard_from(Some(1), Some(3), &env(&[("JOB_COMPLETION_INDEX", "2")]))
            .ok()
            .unwrap();
        assert_eq!(s, Shard { index: 1, count: 3 });
        assert!(shard_from(None, Some(3), &env(&[("JOB_COMPLETION_INDEX", "3")])).is_err());
        assert!(shard_from(None, Some(3), &env(&[])).is_err());
        assert!(shard_from(None, Some(3), &env(&[("JOB_COMPLETION_INDEX", "x")])).is_err());
    }
}
