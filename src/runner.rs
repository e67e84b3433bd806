//! Running a campaign shard: a rayon pool runs one case per task through
//! [`crate::case::run_case`] and every finished chunk of `cases_per_file` cases becomes one
//! Parquet file per table, so memory stays bounded however many cases there are and a killed
//! run loses at most the chunks in flight.
//!
//! Resumption works on whole chunks: a chunk is done when its `cases` file (written last) and
//! its other tables are present, read whole with every page checksum right, carry this
//! campaign's hash and hold exactly the chunk's case ids; anything else is run again and
//! overwritten. Files of the same cases written from another text of the campaign file (an
//! edited description or comment) are refused, so that a dataset carries one campaign text.
//!
//! A run holds the directory's lock ([`crate::dataset::lock`]) from before it looks at any file
//! until it returns: exclusively when unsharded, its shard's when sharded. The library reports
//! progress through a callback and never prints.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::campaign::{Campaign, PlannedCase};
use crate::case::{Components, WarmStart, run_case_warm};
use crate::dataset::io::{self, DatasetError, RunInfo, keys};
use crate::dataset::lock::{self, LockError};
use crate::dataset::rows::{CaseRows, Status, case_rows};
use crate::dataset::tables;
use crate::dataset::{ChunkSpan, Layout, SCHEMA_VERSION, Table, shard_chunks};

/// What to do with files a previous run left for this shard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Existing {
    /// Refuse to run if any are there.
    Refuse,
    /// Keep the complete chunks, run the rest.
    Resume,
    /// Delete them and run everything.
    Force,
}

/// Which part of the campaign this process runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };
}

/// Why a run could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A configuration problem: retrying will not help (exit 2).
    #[error("{0}")]
    Config(String),
    /// Another process holds the run directory, or its lock file is not ours (exit 2).
    #[error(transparent)]
    Lock(#[from] LockError),
    /// Reading or writing files failed (exit 3, or 2 when retrying cannot help).
    #[error(transparent)]
    Dataset(#[from] DatasetError),
}

/// Progress of a run, reported after every case.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Cases of this shard finished, including those kept from a previous run.
    pub done: usize,
    pub total: usize,
    /// Cases kept from a previous run.
    pub kept: usize,
    /// Cases that did not converge or failed.
    pub failed: usize,
    /// The case just finished (none in the first report, before any case runs).
    pub case: Option<CaseNote>,
}

/// What a progress report says of the case it follows (`run -v` prints it).
#[derive(Clone, Debug, PartialEq)]
pub struct CaseNote {
    pub case_index: u64,
    pub case_id: String,
    /// Fault name, severity, blades and condition: `pitch_link -1 deg blade 1, 80 kt`.
    pub label: String,
    pub status: &'static str,
    pub message: Option<String>,
    pub wall_time_s: f64,
}

impl CaseNote {
    fn of(r: &crate::dataset::rows::CaseRow) -> Self {
        let mut label = r.fault_name.clone();
        if let Some(s) = r.severity {
            label.push_str(&format!(" {s}"));
            if let Some(u) = &r.severity_unit {
                label.push_str(&format!(" {u}"));
            }
        }
        if !r.faults.is_empty() {
            let blades: Vec<String> = r.faults.iter().map(|f| f.blade.to_string()).collect();
            label.push_str(&format!(" blade {}", blades.join(",")));
        }
        match (r.speed_kt, r.mu_input) {
            (Some(v), _) => label.push_str(&format!(", {v} kt")),
            (None, Some(mu)) => label.push_str(&format!(", mu {mu}")),
            _ => {}
        }
        if let Some(w) = r.weight_lb {
            label.push_str(&format!(", {w} lb"));
        }
        CaseNote {
            case_index: r.case_index,
            case_id: r.case_id.clone(),
            label,
            status: r.status.as_str(),
            message: r.message.clone(),
            wall_time_s: r.wall_time_s,
        }
    }
}

/// Counts of a finished shard.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub shard_cases: usize,
    pub kept: usize,
    pub ran: usize,
    pub converged: usize,
    pub not_converged: usize,
    pub failed: usize,
    pub chunks_written: usize,
    /// Sum of the cases' wall times, s (the work, not the elapsed time).
    pub case_seconds: f64,
    /// Cases and failures per fault name, in plan order of first appearance.
    pub by_fault: Vec<(String, usize, usize)>,
}

/// The chunks of shard `shard` of a campaign.
pub fn chunks(campaign: &Campaign, shard: Shard) -> Vec<ChunkSpan> {
    shard_chunks(
        campaign.case_count(),
        shard.index,
        shard.count,
        campaign.output.cases_per_file,
    )
}

/// The tables a campaign writes.
pub fn tables_of(campaign: &Campaign) -> Vec<Table> {
    if campaign.output.histories {
        vec![Table::Harmonics, Table::Histories, Table::Cases]
    } else {
        vec![Table::Harmonics, Table::Cases]
    }
}

/// Runs one case as a campaign does, turning a panic (a bug) into a failed row rather than a
/// crashed run: a faulted case from its baseline's warm start (the baseline run first).
pub fn run_one(campaign: &Campaign, case: &PlannedCase) -> CaseRows {
    let warm = if case.is_baseline() {
        None
    } else {
        let base = campaign.case(campaign.baseline_index(case.index));
        run_one_warm(campaign, &base, None).1
    };
    run_one_warm(campaign, case, warm.as_ref()).0
}

/// [`run_one`] from a neighbour's warm start (its baseline), returning the warm start this
/// case leaves when it converged.
pub fn run_one_warm(
    campaign: &Campaign,
    case: &PlannedCase,
    warm: Option<&WarmStart>,
) -> (CaseRows, Option<WarmStart>) {
    let spec = case.spec(campaign);
    let t0 = Instant::now();
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_case_warm(&spec, Components::registered(&spec), warm)
    }));
    let wall = t0.elapsed().as_secs_f64();
    match outcome {
        Ok(Ok((r, next))) => (case_rows(campaign, case, &Ok(r), wall), Some(next)),
        Ok(Err(e)) => (case_rows(campaign, case, &Err(e), wall), None),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            let mut rows = case_rows(
                campaign,
                case,
                &Err(crate::case::CaseError::Invalid {
                    field: "internal",
                    message: String::new(),
                }),
                wall,
            );
            rows.case[0].message = Some(format!("internal error (please report): {what}"));
            (rows, None)
        }
    }
}

/// The cases of a chunk in runs of one condition (consecutive in plan order: a baseline, then
/// the fault sets at its condition and dissimilarity draw), as index ranges.
fn condition_runs(cases: &[PlannedCase]) -> Vec<std::ops::Range<usize>> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for (i, c) in cases.iter().enumerate() {
        match runs.last_mut() {
            Some(r) if cases[r.start].condition_id == c.condition_id => r.end = i + 1,
            _ => runs.push(i..i + 1),
        }
    }
    runs
}

/// Why `d` could not be created: a symlink to nothing on its way says so (the system says
/// only "File exists").
fn mkdir_failure(d: &Path, e: &std::io::Error) -> String {
    let mut ancestors: Vec<&Path> = d.ancestors().collect();
    ancestors.reverse();
    for a in ancestors {
        if std::fs::symlink_metadata(a).is_ok_and(|m| m.file_type().is_symlink())
            && std::fs::metadata(a).is_err()
        {
            let target =
                std::fs::read_link(a).map_or_else(|_| "?".into(), |t| t.display().to_string());
            return format!(
                "{}: is a symlink to {target}, which does not exist: create its target or choose another --out",
                a.display()
            );
        }
    }
    format!("{}: cannot create the output directory: {e}", d.display())
}

/// Checks that `dir` can hold the run's files: creates the layout and a probe file.
fn prepare_dirs(layout: &Layout, tables: &[Table]) -> Result<(), RunError> {
    let mk =
        |d: &Path| std::fs::create_dir_all(d).map_err(|e| RunError::Config(mkdir_failure(d, &e)));
    mk(&layout.root)?;
    let staging = layout.staging();
    if std::fs::symlink_metadata(&staging).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(RunError::Config(format!(
            "{}: is a symlink; staging files must stay in the run directory, on its file system (remove the symlink)",
            staging.display()
        )));
    }
    mk(&staging)?;
    for t in tables {
        mk(&layout.table_dir(*t))?;
    }
    // Created exclusively under a random name, removed when dropped.
    crate::atomic::staging_file(&staging, "probe").map_err(|e| {
        RunError::Config(format!(
            "{}: the output directory is not writable: {e}",
            layout.root.display()
        ))
    })?;
    Ok(())
}

/// Whether chunk `chunk` (holding `cases`) is complete on disk for this campaign.
fn chunk_complete(
    layout: &Layout,
    tables: &[Table],
    hash: &str,
    chunk: &ChunkSpan,
    cases: &[PlannedCase],
) -> bool {
    let ok = |t: Table| -> Result<bool, DatasetError> {
        let path = layout.part(t, chunk.id);
        if !path.exists() {
            return Ok(false);
        }
        let f = io::facts(&path, t)?;
        if f.get(keys::CAMPAIGN_HASH) != Some(hash) || f.chunk_cases()? != cases.len() {
            return Ok(false);
        }
        // Every page, so that a flipped bit fails its checksum here rather than pass.
        io::read(&path, t)?;
        Ok(true)
    };
    let all = tables.iter().all(|&t| ok(t).unwrap_or(false));
    all && io::case_ids(&layout.part(Table::Cases, chunk.id))
        .is_ok_and(|ids| ids.len() == cases.len() && ids.iter().zip(cases).all(|(a, c)| *a == c.id))
}

/// Files of this run's data directory that belong to another campaign (by hash).
fn foreign_files(layout: &Layout, tables: &[Table], hash: &str) -> Result<Vec<String>, RunError> {
    let mut out = Vec::new();
    for &t in tables {
        for (_, p) in io::list(&layout.table_dir(t))?.parts {
            if let Ok(f) = io::facts(&p, t)
                && f.get(keys::CAMPAIGN_HASH) != Some(hash)
            {
                out.push(p.display().to_string());
            }
        }
    }
    Ok(out)
}

/// The first of `files` (this campaign's, by hash) written from another text of the campaign
/// file than `text`, with the first line where the texts differ.
fn other_text(
    files: &[(Table, std::path::PathBuf)],
    hash: &str,
    text: &str,
) -> Option<(std::path::PathBuf, String)> {
    let want = crate::hash::hex_of(text);
    for (t, p) in files {
        let Ok(f) = io::facts(p, *t) else { continue };
        if f.get(keys::CAMPAIGN_HASH) != Some(hash)
            || f.campaign_text_hash.is_none()
            || f.campaign_text_hash.as_deref() == Some(want.as_str())
        {
            continue;
        }
        let old = io::campaign_text(p).ok().flatten().unwrap_or_default();
        let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), text.lines().collect());
        let n = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
        let line = |v: &[&str]| {
            v.get(n)
                .map_or_else(|| "(end of file)".to_string(), |l| format!("{l:?}"))
        };
        return Some((
            p.clone(),
            format!("line {}: {} there, {} now", n + 1, line(&a), line(&b)),
        ));
    }
    None
}

/// Runs shard `shard` of `campaign` into `layout` with `jobs` threads. Only the chunks in
/// flight are in memory: cases are built from their plan index when their chunk starts.
pub fn run_shard(
    campaign: &Campaign,
    layout: &Layout,
    shard: Shard,
    jobs: usize,
    existing: Existing,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Summary, RunError> {
    if shard.count == 0 || shard.index >= shard.count {
        return Err(RunError::Config(format!(
            "shard index {} is not below the shard count {}",
            shard.index, shard.count
        )));
    }
    let tables = tables_of(campaign);
    let hash = campaign.hash();
    let run = Arc::new(RunInfo {
        campaign_name: campaign.name.clone(),
        campaign_hash: hash.clone(),
        campaign_text: campaign.text.clone(),
        plan_cases: campaign.case_count(),
        cases_per_file: campaign.output.cases_per_file,
        tables: tables.clone(),
    });
    let all = chunks(campaign, shard);
    let shard_cases: usize = all.iter().map(|c| c.len).sum();

    // The directories first: an output directory that cannot be made is a configuration
    // error (exit 2), found before any case runs. Then the lock; then decide what exists.
    prepare_dirs(layout, &tables)?;
    let what = format!(
        "rotorfault run {} (shard {}/{})",
        campaign.name, shard.index, shard.count
    );
    let _lock = if shard.count == 1 {
        lock::exclusive(&layout.root, &what)?
    } else {
        lock::shard(&layout.root, shard.index, shard.count, &what)?
    };
    // This shard's files; an unsharded run owns every data file of the directory (including
    // those of an earlier sharded layout, which --force must clear too).
    let mine = |t: Table| -> Result<Vec<std::path::PathBuf>, RunError> {
        Ok(io::list(&layout.table_dir(t))?
            .parts
            .into_iter()
            .filter(|(id, _)| id.owned_by(shard.index, shard.count))
            .map(|(_, p)| p)
            .collect())
    };
    // A compacted dataset has no chunk files left to resume or replace, only its partitions.
    for t in Table::ALL {
        if !io::list(&layout.table_dir(t))?.compacted.is_empty() {
            return Err(RunError::Config(format!(
                "{} holds compacted files (finalize --compact): a run cannot resume or replace a compacted dataset; run into another --out (after a compaction that did not finish, `rotorfault finalize` completes or undoes it)",
                layout.root.display()
            )));
        }
    }
    let mut present = Vec::new();
    let mut kept_files = Vec::new();
    for &t in &Table::ALL {
        let m = mine(t)?;
        // The files that stay: all of them, but those --force is about to delete.
        for (_, p) in io::list(&layout.table_dir(t))?.parts {
            if existing != Existing::Force || !m.contains(&p) {
                kept_files.push((t, p));
            }
        }
        present.extend(m);
    }
    match existing {
        Existing::Refuse if !present.is_empty() => {
            return Err(RunError::Config(format!(
                "{} already holds {} file(s) of shard {}/{}: pass --resume to complete the run or --force to start again",
                layout.data().display(),
                present.len(),
                shard.index,
                shard.count
            )));
        }
        Existing::Resume => {
            let foreign = foreign_files(layout, &Table::ALL, &hash)?;
            if let Some(first) = foreign.first() {
                return Err(RunError::Config(format!(
                    "{first} (and {} more) belong to another version of campaign {:?} (a different campaign hash); --resume cannot mix them: use --force or another --out",
                    foreign.len() - 1,
                    campaign.name
                )));
            }
        }
        _ => {}
    }
    // One table keeps one schema version: readers of a glob see one set of types.
    if let Some((p, version)) = kept_files.iter().find_map(|(t, p)| {
        let v = io::facts(p, *t)
            .ok()?
            .get(keys::SCHEMA_VERSION)?
            .to_string();
        (v != SCHEMA_VERSION).then_some((p, v))
    }) {
        return Err(RunError::Config(format!(
            "{} was written in schema version {version}, and this build writes version {SCHEMA_VERSION}: a run does not mix them in one table; run into another --out, or pass --force (unsharded) to start again (a finished dataset stays readable as it is, and `rotorfault finalize --compact` rewrites a chunked one in version {SCHEMA_VERSION})",
            p.display()
        )));
    }
    if let Some((p, diff)) = other_text(&kept_files, &hash, &campaign.text) {
        return Err(RunError::Config(format!(
            "{} was written from another campaign text of {:?} (the same cases: the description or comments differ; {diff}); one dataset keeps one campaign text: restore the text it was written from, or pass --force (unsharded) to start again",
            p.display(),
            campaign.name
        )));
    }
    for p in [layout.success(), layout.manifest()]
        .into_iter()
        .chain(crate::dataset::card::ours(&layout.card()).then(|| layout.card()))
        .chain(crate::dataset::derived::Derived::ALL.map(|d| {
            layout
                .derived_dir(d)
                .join(crate::dataset::derived::Derived::FILE)
        }))
    {
        layout.remove(&p)?;
    }
    if existing == Existing::Force {
        for p in &present {
            layout.remove(p)?;
        }
    }

    let cases_of =
        |c: &ChunkSpan| -> Vec<PlannedCase> { c.indices().map(|i| campaign.case(i)).collect() };
    let (kept_chunks, todo): (Vec<&ChunkSpan>, Vec<&ChunkSpan>) = all.iter().partition(|c| {
        existing == Existing::Resume && chunk_complete(layout, &tables, &hash, c, &cases_of(c))
    });
    let kept: usize = kept_chunks.iter().map(|c| c.len).sum();
    let done = AtomicUsize::new(kept);
    let failed = AtomicUsize::new(0);
    progress(Progress {
        done: kept,
        total: shard_cases,
        kept,
        failed: 0,
        case: None,
    });

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| RunError::Config(format!("cannot start {jobs} worker threads: {e}")))?;
    let chunk_stats: Vec<ChunkStats> = pool.install(|| {
        todo.par_iter()
            .map(|chunk| -> Result<ChunkStats, RunError> {
                let cases = cases_of(chunk);
                let run_counted = |c: &PlannedCase, warm: Option<&WarmStart>| {
                    let (r, next) = run_one_warm(campaign, c, warm);
                    if r.case[0].status != Status::Converged {
                        failed.fetch_add(1, Ordering::Relaxed);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(Progress {
                        done: d,
                        total: shard_cases,
                        kept,
                        failed: failed.load(Ordering::Relaxed),
                        case: Some(CaseNote::of(&r.case[0])),
                    });
                    (r, next)
                };
                // A faulted case starts from its baseline, always (so that its answer is the
                // same whatever the shard, the chunk or the order: agreeing with a cold run to
                // the solver tolerances, and with itself bit for bit): from the chunk's
                // baseline row when the chunk holds it, else from the baseline run here for the
                // purpose and not written. Runs of conditions, and the fault sets of one, run in
                // parallel.
                let runs = condition_runs(&cases);
                let rows: Vec<CaseRows> = runs
                    .par_iter()
                    .map(|range| {
                        let run = &cases[range.clone()];
                        let (mut out, warm, rest) = if run[0].is_baseline() {
                            let (r0, warm) = run_counted(&run[0], None);
                            (vec![r0], warm, &run[1..])
                        } else {
                            let base = campaign.case(campaign.baseline_index(run[0].index));
                            (Vec::new(), run_one_warm(campaign, &base, None).1, run)
                        };
                        out.par_extend(rest.par_iter().map(|c| run_counted(c, warm.as_ref()).0));
                        out
                    })
                    .collect::<Vec<_>>()
                    .into_iter()
                    .flatten()
                    .collect();
                write_chunk(layout, &tables, &run, chunk, &rows)?;
                Ok(ChunkStats::of(&rows))
            })
            .collect::<Result<Vec<_>, _>>()
    })?;

    let mut s = Summary {
        shard_cases,
        kept,
        chunks_written: chunk_stats.len(),
        ..Summary::default()
    };
    for c in &chunk_stats {
        s.ran += c.cases;
        s.converged += c.converged;
        s.not_converged += c.not_converged;
        s.failed += c.failed;
        s.case_seconds += c.seconds;
    }
    // Per fault name, in plan order, over the whole shard (failures of the cases run now).
    let failed_names: Vec<&str> = chunk_stats
        .iter()
        .flat_map(|c| c.failed_names.iter().map(String::as_str))
        .collect();
    for chunk in &all {
        for i in chunk.indices() {
            let name = campaign.fault_name_of(i);
            match s.by_fault.iter_mut().find(|(n, _, _)| n == name) {
                Some(e) => e.1 += 1,
                None => s.by_fault.push((name.to_string(), 1, 0)),
            }
        }
    }
    for name in failed_names {
        if let Some(e) = s.by_fault.iter_mut().find(|(n, _, _)| n == name) {
            e.2 += 1;
        }
    }
    Ok(s)
}

struct ChunkStats {
    cases: usize,
    converged: usize,
    not_converged: usize,
    failed: usize,
    seconds: f64,
    failed_names: Vec<String>,
}

impl ChunkStats {
    fn of(rows: &[CaseRows]) -> Self {
        let mut s = ChunkStats {
            cases: rows.len(),
            converged: 0,
            not_converged: 0,
            failed: 0,
            seconds: 0.0,
            failed_names: Vec::new(),
        };
        for r in rows {
            let row = &r.case[0];
            s.seconds += row.wall_time_s;
            match row.status {
                Status::Converged => s.converged += 1,
                Status::NotConverged => s.not_converged += 1,
                Status::Failed => s.failed += 1,
            }
            if row.status != Status::Converged {
                s.failed_names.push(row.fault_name.clone());
            }
        }
        s
    }
}

/// Encodes and installs a chunk's files: the other tables first, `cases` last, so a present
/// cases file means the chunk is complete.
fn write_chunk(
    layout: &Layout,
    tables: &[Table],
    run: &RunInfo,
    chunk: &ChunkSpan,
    rows: &[CaseRows],
) -> Result<(), RunError> {
    let n = chunk.len;
    for &t in tables {
        let bytes = match t {
            Table::Cases => {
                let r: Vec<_> = rows.iter().flat_map(|r| r.case.iter().cloned()).collect();
                io::encode(t, tables::CASES, &r, run, chunk.id, n)?
            }
            Table::Harmonics => {
                let r: Vec<_> = rows
                    .iter()
                    .flat_map(|r| r.harmonics.iter().cloned())
                    .collect();
                io::encode(t, tables::HARMONICS, &r, run, chunk.id, n)?
            }
            Table::Histories => {
                let r: Vec<_> = rows
                    .iter()
                    .flat_map(|r| r.histories.iter().cloned())
                    .collect();
                io::encode(t, tables::HISTORIES, &r, run, chunk.id, n)?
            }
        };
        io::install(layout, t, chunk.id, &bytes)?;
    }
    Ok(())
}
