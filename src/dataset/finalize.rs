//! Finalizing a run directory: check every shard and table, derive the `deltas` and
//! `features` tables ([`super::derived`]), optionally compact the run's tables into Hive
//! partitions ([`super::compact`]), then write the dataset card ([`super::card`]),
//! `manifest.json` and `_SUCCESS` beside the data directory.
//!
//! Finalize holds the directory's lock ([`super::lock`]) throughout, and first removes any
//! `_SUCCESS` and `manifest.json` of an earlier finalize: one that fails leaves neither, so a
//! `_SUCCESS` never vouches for files that no longer pass. Every page of every file is read
//! (and its CRC verified) and each file's SHA-256 goes into the manifest, which [`verify`]
//! checks later without writing anything.
//!
//! The expected files follow from any file's footer (plan size, shard count, cases per file,
//! tables), so finalizing needs neither the campaign file nor the rotor file: it can run on
//! the machine that gathers the shards.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use crate::arrow::array::Array;

use super::derived::{self, Builder, Derived};
use super::io::{self, DatasetError, FileFacts, keys, remove_if_present};
use super::{ChunkId, Layout, SCHEMA_VERSION, Table};

/// Why a directory could not be finalized.
#[derive(Debug, thiserror::Error)]
pub enum FinalizeError {
    /// Not a run directory at all (exit 2).
    #[error("{}: {message}", dir.display())]
    NotADataset {
        dir: std::path::PathBuf,
        message: String,
    },
    /// Shards or files missing or inconsistent (exit 1: run the missing shards, then again).
    #[error("{} is incomplete or inconsistent:\n  {}", dir.display(), problems.join("\n  "))]
    Incomplete {
        dir: std::path::PathBuf,
        problems: Vec<String>,
    },
    /// Another process holds the directory, or its lock file is not ours (exit 2).
    #[error(transparent)]
    Lock(#[from] super::lock::LockError),
    #[error(transparent)]
    Dataset(#[from] DatasetError),
}

/// What finalize found.
#[derive(Clone, Debug, PartialEq)]
pub struct Manifest {
    pub campaign_name: String,
    pub campaign_hash: String,
    pub plan_cases: usize,
    pub shard_count: usize,
    pub status_counts: BTreeMap<String, usize>,
    pub json: serde_json::Value,
}

/// `manifest.json`: what a finalized dataset holds (schema version [`SCHEMA_VERSION`]).
#[derive(Clone, Debug, serde::Serialize)]
struct ManifestDoc {
    /// The run tables' files' version (derived tables are always [`SCHEMA_VERSION`]).
    schema_version: String,
    campaign_name: String,
    campaign_hash: String,
    crate_version: String,
    git_commit: Option<String>,
    plan_cases: usize,
    shard_count: usize,
    cases_per_file: usize,
    status_counts: BTreeMap<String, usize>,
    /// When finalize wrote the manifest, UTC.
    created_at: String,
    /// When the newest chunk's rows were computed (its files' `rotorfault.created_at`).
    data_created_at: Option<String>,
    /// The Hive partition column of a compacted dataset (null: the run's chunk files).
    partition_by: Option<&'static str>,
    tables: BTreeMap<String, ManifestTable>,
}

/// One table of the manifest: its rows, files and a glob for readers.
#[derive(Clone, Debug, serde::Serialize)]
struct ManifestTable {
    rows: usize,
    files: Vec<ManifestFile>,
    glob: String,
    /// The tables a derived table is computed from (absent for a table the run writes).
    #[serde(skip_serializing_if = "Option::is_none")]
    derived_from: Option<&'static str>,
    /// The schema version of the table's files.
    schema_version: String,
}

/// One Parquet file of the manifest, with its size and SHA-256.
#[derive(Clone, Debug, serde::Serialize)]
struct ManifestFile {
    path: String,
    rows: usize,
    bytes: u64,
    sha256: String,
}

/// The SHA-256 of bytes, as 64 lower-case hex digits.
pub fn sha256_bytes(b: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(b)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The SHA-256 of a file, as 64 lower-case hex digits.
pub fn sha256_file(path: &Path) -> Result<String, DatasetError> {
    use sha2::Digest;
    use std::io::Read;
    let mut f = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let mut h = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf).map_err(|e| DatasetError::io(path, e))?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// Every chunk a complete run has, with its case count.
fn expected_chunks(total: usize, n: usize, per_file: usize) -> Vec<(ChunkId, usize)> {
    (0..n)
        .flat_map(|s| super::shard_chunks(total, s, n, per_file))
        .map(|c| (c.id, c.len))
        .collect()
}

fn strings(path: &Path, t: Table, column: &str) -> Result<Vec<String>, DatasetError> {
    let mut out = Vec::new();
    for b in io::read_columns(path, t, Some(&[column]))? {
        let col = super::tables::strings(&b, column).map_err(|message| DatasetError::Mismatch {
            path: path.to_path_buf(),
            message,
        })?;
        out.extend((0..col.len()).map(|i| col.value(i).to_string()));
    }
    Ok(out)
}

/// What finalize writes besides the manifest and `_SUCCESS`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// The `deltas` and `features` tables ([`super::derived`]), from `cases` and `harmonics`.
    pub derived: bool,
    /// Compact the run's tables ([`super::compact`]) into files of about this many bytes.
    pub compact: Option<u64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            derived: true,
            compact: None,
        }
    }
}

/// [`finalize_with`] the default options: the derived tables and the dataset card too.
pub fn finalize(root: &Path) -> Result<Manifest, FinalizeError> {
    finalize_with(root, Options::default())
}

/// Checks the run directory `root` (`OUT/NAME`), derives the `deltas` and `features` tables
/// (unless `options` say not to), and writes the dataset card, the manifest and `_SUCCESS`.
pub fn finalize_with(root: &Path, options: Options) -> Result<Manifest, FinalizeError> {
    let layout = Layout::at(root);
    let not = |m: &str| FinalizeError::NotADataset {
        dir: root.to_path_buf(),
        message: m.to_string(),
    };
    if !layout.data().is_dir() {
        return Err(not(
            "no data/ directory: is this OUT/CAMPAIGN of a rotorfault run?",
        ));
    }
    let _lock = super::lock::exclusive(root, "rotorfault finalize")?;
    // A compaction's manifest: the compaction is done or was killed while removing the chunk
    // files; either way its files are checked against the manifest and it is completed.
    if let Some(m) = compaction_manifest(&layout)? {
        return roll_forward(&layout, m);
    }
    // Compacted files without one: left by a compaction killed while writing them, beside the
    // chunk files, which are the data: the compacted files go.
    for t in Table::ALL {
        let l = io::list(&layout.table_dir(t))?;
        if !l.compacted.is_empty() && l.parts.is_empty() {
            return Err(not(
                "compacted, but its manifest.json is gone: there is nothing left to check its files against",
            ));
        }
        if !l.compacted.is_empty() {
            super::compact::remove_compacted(&layout.table_dir(t))?;
        }
    }
    // A finalize that fails leaves no success behind: remove the old marker first.
    for p in [layout.success(), layout.manifest()] {
        remove_if_present(&p)?;
    }
    if super::card::ours(&layout.card()) {
        remove_if_present(&layout.card())?;
    }
    // The derived tables are rewritten from the checked data (or not at all).
    for d in Derived::ALL {
        let dir = layout.derived_dir(d);
        remove_if_present(&dir.join(Derived::FILE))?;
        let _ = std::fs::remove_dir(&dir);
    }
    let mut problems = Vec::new();
    let mut facts: BTreeMap<(&'static str, ChunkId), FileFacts> = BTreeMap::new();
    for t in Table::ALL {
        let listing = io::list(&layout.table_dir(t))?;
        for s in listing.strays {
            problems.push(format!(
                "{}: not a data file of this layout (readers of data/ would trip over it)",
                s.display()
            ));
        }
        for (id, p) in listing.parts {
            match io::facts(&p, t) {
                Ok(f) => {
                    facts.insert((t.name(), id), f);
                }
                Err(e) => problems.push(e.to_string()),
            }
        }
    }
    if let Ok(rd) = std::fs::read_dir(layout.data()) {
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if Derived::ALL.iter().any(|d| d.name() == name) {
                problems.push(format!(
                    "{}: holds files finalize did not write (data/{name}/ is rewritten by finalize)",
                    e.path().display()
                ));
            } else if !Table::ALL.iter().any(|t| t.name() == name) {
                problems.push(format!("{}: unexpected entry in data/", e.path().display()));
            }
        }
    }
    let Some(first) = facts.values().next().cloned() else {
        return Err(not("data/ holds no readable data file"));
    };
    let get = |k: &str| first.get(k).unwrap_or_default().to_string();
    let hash = get(keys::CAMPAIGN_HASH);
    let num = |k: &str| -> Result<usize, FinalizeError> {
        first
            .get(k)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| not(&format!("{}: metadata {k} missing", first.path.display())))
    };
    let plan_cases = num(keys::PLAN_CASES)?;
    let shard_count = num(keys::SHARD_COUNT)?;
    let per_file = num(keys::CASES_PER_FILE)?.max(1);
    let tables: Vec<Table> = get(keys::TABLES)
        .split(',')
        .filter_map(|n| Table::ALL.into_iter().find(|t| t.name() == n))
        .collect();
    if !tables.contains(&Table::Cases) {
        return Err(not(
            "metadata rotorfault.tables does not list the cases table",
        ));
    }
    for f in facts.values() {
        for k in [
            keys::CAMPAIGN_HASH,
            keys::SHARD_COUNT,
            keys::PLAN_CASES,
            keys::SCHEMA_VERSION,
        ] {
            if f.get(k) != first.get(k) {
                problems.push(format!(
                    "{}: {k} = {:?}, but {} has {:?} (files of different runs are mixed)",
                    f.path.display(),
                    f.get(k).unwrap_or(""),
                    first.path.display(),
                    first.get(k).unwrap_or("")
                ));
            }
        }
        if f.campaign_text_hash != first.campaign_text_hash {
            problems.push(format!(
                "{}: written from another campaign text than {} (the same cases; the description or comments differ): rerun its shard from the text the others were written with",
                f.path.display(),
                first.path.display()
            ));
        }
    }
    let expected = expected_chunks(plan_cases, shard_count, per_file);
    let want: HashSet<ChunkId> = expected.iter().map(|(c, _)| *c).collect();
    let mut missing_shards = std::collections::BTreeSet::new();
    for &t in &tables {
        for (c, n) in &expected {
            match facts.get(&(t.name(), *c)) {
                None => {
                    missing_shards.insert(c.shard);
                    problems.push(format!("{}/{}: missing", t.name(), c.file_name()));
                }
                Some(f) => match f.chunk_cases() {
                    Ok(k) if k == *n => {}
                    _ => problems.push(format!(
                        "{}: holds a chunk of the wrong size (expected {n} cases)",
                        f.path.display()
                    )),
                },
            }
        }
    }
    for ((tname, id), f) in &facts {
        if !want.contains(id) {
            problems.push(format!(
                "{}: not a chunk of this run ({tname}, shard count {shard_count})",
                f.path.display()
            ));
        }
    }
    if !missing_shards.is_empty() {
        problems.push(format!(
            "shards with missing files: {} (rerun them with --resume)",
            missing_shards
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if !problems.is_empty() {
        return Err(FinalizeError::Incomplete {
            dir: root.to_path_buf(),
            problems,
        });
    }

    // Row-level checks: unique case ids, every harmonic row belongs to a case.
    let mut ids = HashSet::with_capacity(plan_cases);
    let mut status_counts = BTreeMap::new();
    for (c, _) in &expected {
        let p = layout.part(Table::Cases, *c);
        for id in strings(&p, Table::Cases, "case_id")? {
            if !ids.insert(id.clone()) {
                problems.push(format!("{}: case {id} appears twice", p.display()));
            }
        }
        for s in strings(&p, Table::Cases, "status")? {
            *status_counts.entry(s).or_insert(0) += 1;
        }
    }
    if ids.len() != plan_cases && problems.is_empty() {
        problems.push(format!(
            "{} distinct cases, the plan has {plan_cases}",
            ids.len()
        ));
    }
    for &t in tables.iter().filter(|&&t| t != Table::Cases) {
        for (c, _) in &expected {
            let p = layout.part(t, *c);
            let stray = strings(&p, t, "case_id")?
                .into_iter()
                .find(|id| !ids.contains(id));
            if let Some(id) = stray {
                problems.push(format!(
                    "{}: rows of case {id}, which no cases file holds",
                    p.display()
                ));
            }
        }
    }
    if !problems.is_empty() {
        return Err(FinalizeError::Incomplete {
            dir: root.to_path_buf(),
            problems,
        });
    }

    // One version for the run's files (checked above with the other run keys).
    let run_version = get(keys::SCHEMA_VERSION);
    let mut table_docs = BTreeMap::new();
    for &t in &tables {
        let mut files = Vec::new();
        for f in expected
            .iter()
            .filter_map(|(c, _)| facts.get(&(t.name(), *c)))
        {
            let name = f
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            files.push(ManifestFile {
                path: format!("data/{}/{name}", t.name()),
                rows: f.rows,
                bytes: f.bytes,
                sha256: sha256_file(&f.path)?,
            });
        }
        let rows: usize = files.iter().map(|f| f.rows).sum();
        table_docs.insert(
            t.name().to_string(),
            ManifestTable {
                rows,
                files,
                glob: format!("data/{}/*.parquet", t.name()),
                derived_from: None,
                schema_version: run_version.clone(),
            },
        );
    }
    // Timestamps in one fixed format: the greatest is the newest.
    let data_created: Option<String> = facts
        .values()
        .filter_map(|f| f.get(keys::CREATED_AT))
        .max()
        .map(str::to_string);
    if options.derived && tables.contains(&Table::Harmonics) {
        let cases: Vec<_> = expected
            .iter()
            .map(|(c, _)| layout.part(Table::Cases, *c))
            .collect();
        let harmonics: Vec<_> = expected
            .iter()
            .map(|(c, _)| layout.part(Table::Harmonics, *c))
            .collect();
        let run = (get(keys::CAMPAIGN_NAME), hash.clone());
        for (d, t) in write_derived(&layout, &cases, &harmonics, &run, data_created.as_deref())? {
            table_docs.insert(d.name().to_string(), t);
        }
    }
    // From a chunk file's footer, before compaction removes them.
    let description = io::campaign_text(&first.path)?
        .and_then(|t| super::card::description_of(&t))
        .unwrap_or_default();
    if let Some(target) = options.compact {
        let chunk_files = |t: Table| -> Vec<std::path::PathBuf> {
            expected.iter().map(|(c, _)| layout.part(t, *c)).collect()
        };
        let cases = chunk_files(Table::Cases);
        let text = io::campaign_text(&cases[0])?.unwrap_or_default();
        let staging = layout.staging();
        std::fs::create_dir_all(&staging).map_err(|e| DatasetError::io(&staging, e))?;
        let case_facts = super::compact::case_facts(&cases)?;
        let mut written = Vec::new();
        for &t in &tables {
            let files = chunk_files(t);
            let Some(f) = facts.get(&(t.name(), expected[0].0)) else {
                continue;
            };
            // The run's footer keys, without the chunk's.
            let mut meta: Vec<_> = f
                .metadata
                .iter()
                .filter(|(k, _)| {
                    ![
                        keys::SHARD,
                        keys::CHUNK,
                        keys::CHUNK_CASES,
                        keys::CREATED_AT,
                        keys::SCHEMA_VERSION,
                        keys::UNITS,
                        keys::COLUMNS,
                        keys::REWRITTEN_BY,
                    ]
                    .contains(&k.as_str())
                })
                .map(|(k, v)| io::kv(k, v.clone()))
                .collect();
            meta.push(io::kv(keys::CAMPAIGN, text.clone()));
            // A version-1 dataset is rewritten in the current version, as it is read.
            meta.push(io::kv(keys::SCHEMA_VERSION, SCHEMA_VERSION));
            let (version, commit) = super::code_version();
            meta.push(io::kv(
                keys::REWRITTEN_BY,
                match commit {
                    Some(c) => format!("{version} ({c})"),
                    None => version.to_string(),
                },
            ));
            if let Some(c) = &data_created {
                meta.push(io::kv(keys::CREATED_AT, c.clone()));
            }
            match super::compact::compact_table(&layout, t, &files, &case_facts, &meta, target) {
                Ok(w) => written.push((t, w)),
                Err(e) => {
                    // No half compaction beside the chunk files (a glob would read both).
                    for &t in &tables {
                        let _ = super::compact::remove_compacted(&layout.table_dir(t));
                    }
                    return Err(e.into());
                }
            }
        }
        for (t, files) in written {
            let mut entries = Vec::new();
            for w in files {
                entries.push(ManifestFile {
                    path: format!("data/{}/{}", t.name(), w.name),
                    rows: w.rows,
                    bytes: w.bytes,
                    sha256: w.sha256,
                });
            }
            table_docs.insert(
                t.name().to_string(),
                ManifestTable {
                    rows: entries.iter().map(|f| f.rows).sum(),
                    files: entries,
                    glob: format!("data/{}/**/*.parquet", t.name()),
                    derived_from: None,
                    schema_version: SCHEMA_VERSION.to_string(),
                },
            );
        }
    }
    let doc = ManifestDoc {
        partition_by: options.compact.map(|_| super::compact::PARTITION_BY),
        // Compaction rewrites the run's tables in the current version.
        schema_version: if options.compact.is_some() {
            SCHEMA_VERSION.to_string()
        } else {
            run_version
        },
        campaign_name: get(keys::CAMPAIGN_NAME),
        campaign_hash: hash.clone(),
        crate_version: get(keys::CRATE_VERSION),
        git_commit: first.get(keys::GIT_COMMIT).map(str::to_string),
        plan_cases,
        shard_count,
        cases_per_file: per_file,
        status_counts: status_counts.clone(),
        created_at: super::lock::utc_now(),
        data_created_at: data_created,
        tables: table_docs,
    };
    // Through a value, whose map orders the keys (the file's layout since schema version 1).
    let manifest = serde_json::to_value(&doc).unwrap_or_default();
    let mut text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
    text.push('\n');
    let w =
        |p: &Path, b: &[u8]| crate::atomic::write_atomic(p, b).map_err(|e| DatasetError::io(p, e));
    let card = super::card::card(&super::card::CardInput {
        campaign_name: &get(keys::CAMPAIGN_NAME),
        description: &description,
        crate_version: &get(keys::CRATE_VERSION),
        git_commit: first.get(keys::GIT_COMMIT),
        status_counts: &status_counts,
        tables: &doc
            .tables
            .iter()
            .map(|(k, v)| (k.clone(), v.rows, v.files.len(), v.glob.clone()))
            .collect::<Vec<_>>(),
        partition_by: doc.partition_by,
        schema_version: &doc.schema_version,
    });
    // A README.md of the user's own stays as it is (and the dataset goes without a card).
    if !layout.card().exists() {
        w(&layout.card(), card.as_bytes())?;
    }
    // The manifest of a compaction is its journal: written once every compacted file is in
    // place, and before any chunk file goes, so that a finalize after a kill completes the
    // compaction from it ([`roll_forward`]) instead of undoing it.
    w(&layout.manifest(), text.as_bytes())?;
    if options.compact.is_some() {
        remove_chunk_files(&layout)?;
    }
    w(&layout.success(), format!("{hash}\n").as_bytes())?;
    // Staging files left by killed processes are of no use once every chunk is in place.
    let _ = std::fs::remove_dir_all(layout.staging());
    Ok(Manifest {
        campaign_name: get(keys::CAMPAIGN_NAME),
        campaign_hash: hash,
        plan_cases,
        shard_count,
        status_counts,
        json: manifest,
    })
}

/// Checks the file `p` against its manifest entry `f` (size, then SHA-256): its size, or the
/// problem found.
fn check_listed(p: &Path, f: &serde_json::Value) -> Result<Result<u64, String>, DatasetError> {
    let size = match std::fs::metadata(p) {
        Ok(md) => md.len(),
        Err(e) => return Ok(Err(format!("{}: {e}", p.display()))),
    };
    if Some(size) != f["bytes"].as_u64() {
        return Ok(Err(format!(
            "{}: {size} bytes, the manifest says {}",
            p.display(),
            f["bytes"]
        )));
    }
    let want = f["sha256"].as_str().unwrap_or_default();
    if want.is_empty() {
        return Ok(Err(format!(
            "{}: the manifest has no SHA-256 for it",
            p.display()
        )));
    }
    let got = sha256_file(p)?;
    if got != want {
        return Ok(Err(format!(
            "{}: SHA-256 {got}, the manifest says {want}: the file changed since finalize",
            p.display()
        )));
    }
    Ok(Ok(size))
}

/// The manifest of a compaction (`partition_by` set), if `layout` has one.
fn compaction_manifest(layout: &Layout) -> Result<Option<serde_json::Value>, FinalizeError> {
    let text = match std::fs::read_to_string(layout.manifest()) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(DatasetError::io(&layout.manifest(), e).into()),
    };
    match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(m) => Ok(m["partition_by"].is_string().then_some(m)),
        // Unreadable beside compacted files, it may be the only record of a compaction whose
        // chunk files are gone: nothing is removed on a guess.
        Err(e) => {
            for t in Table::ALL {
                if !io::list(&layout.table_dir(t))?.compacted.is_empty() {
                    return Err(FinalizeError::NotADataset {
                        dir: layout.root.clone(),
                        message: format!(
                            "manifest.json is not JSON ({e}) and the dataset holds compacted files: restore it, or remove the compacted files if the chunk files are all there"
                        ),
                    });
                }
            }
            Ok(None)
        }
    }
}

/// Removes the chunk files of the run's tables (compaction has replaced them).
fn remove_chunk_files(layout: &Layout) -> Result<(), FinalizeError> {
    for t in Table::ALL {
        for (_, p) in io::list(&layout.table_dir(t))?.parts {
            std::fs::remove_file(&p).map_err(|e| DatasetError::io(&p, e))?;
        }
    }
    Ok(())
}

/// Completes a compaction from its manifest `m`: every file it lists must have its size and
/// SHA-256 (else nothing is removed and the mismatches are the error); then the chunk files
/// left are removed and `_SUCCESS` written. On a finished compaction this is a re-check.
fn roll_forward(layout: &Layout, m: serde_json::Value) -> Result<Manifest, FinalizeError> {
    let mut problems = Vec::new();
    let derived = |t: &str| Derived::ALL.iter().any(|d| d.name() == t);
    let run_table = |t: &str| Table::ALL.iter().any(|x| x.name() == t);
    for (t, entry) in m["tables"].as_object().into_iter().flatten() {
        if !derived(t) && !run_table(t) {
            problems.push(format!("manifest.json: {t:?} is not a table of a dataset"));
            continue;
        }
        for f in entry["files"].as_array().into_iter().flatten() {
            let rel = f["path"].as_str().unwrap_or_default();
            let name = rel.strip_prefix(&format!("data/{t}/")).unwrap_or_default();
            let ours = if derived(t) {
                name == Derived::FILE
            } else {
                is_compacted_path(name)
            };
            if !ours {
                problems.push(format!(
                    "manifest.json: {rel:?} is not a compacted {t} file"
                ));
                continue;
            }
            let p = layout.data().join(t).join(name);
            if let Err(problem) = check_listed(&p, f)? {
                problems.push(problem);
            }
        }
    }
    if !problems.is_empty() {
        problems.push(
            "the compaction's files do not match its manifest.json: nothing was removed".into(),
        );
        return Err(FinalizeError::Incomplete {
            dir: layout.root.clone(),
            problems,
        });
    }
    // Only chunk files of the compacted run go, and only from tables it compacted.
    for t in Table::ALL {
        let listed = m["tables"][t.name()]["files"]
            .as_array()
            .is_some_and(|f| !f.is_empty());
        for (_, p) in io::list(&layout.table_dir(t))?.parts {
            let same = io::facts(&p, t).is_ok_and(|f| {
                f.get(keys::CAMPAIGN_HASH) == m["campaign_hash"].as_str()
                    && f.get(keys::PLAN_CASES).and_then(|v| v.parse::<u64>().ok())
                        == m["plan_cases"].as_u64()
                    && f.get(keys::SHARD_COUNT).and_then(|v| v.parse::<u64>().ok())
                        == m["shard_count"].as_u64()
            });
            if !listed || !same {
                problems.push(format!(
                    "{}: not a chunk file of the run this compaction replaced (left alone)",
                    p.display()
                ));
            }
        }
    }
    if !problems.is_empty() {
        problems.push("move those files away (they are another run's) and finalize again".into());
        return Err(FinalizeError::Incomplete {
            dir: layout.root.clone(),
            problems,
        });
    }
    remove_chunk_files(layout)?;
    let hash = m["campaign_hash"].as_str().unwrap_or_default().to_string();
    crate::atomic::write_atomic(&layout.success(), format!("{hash}\n").as_bytes())
        .map_err(|e| DatasetError::io(&layout.success(), e))?;
    let _ = std::fs::remove_dir_all(layout.staging());
    let status_counts = m["status_counts"]
        .as_object()
        .into_iter()
        .flatten()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap_or(0) as usize))
        .collect();
    Ok(Manifest {
        campaign_name: m["campaign_name"].as_str().unwrap_or_default().to_string(),
        campaign_hash: hash,
        plan_cases: m["plan_cases"].as_u64().unwrap_or(0) as usize,
        shard_count: m["shard_count"].as_u64().unwrap_or(0) as usize,
        status_counts,
        json: m,
    })
}

/// Whether `rel` (relative to a table directory) is a compacted file's place,
/// `KEY=VALUE/.../part-NNNNN.parquet`.
fn is_compacted_path(rel: &str) -> bool {
    let parts: Vec<&str> = rel.split('/').collect();
    parts.len() >= 2
        && io::is_compacted_name(parts[parts.len() - 1])
        && parts[..parts.len() - 1]
            .iter()
            .all(|p| p.contains('=') && !p.contains("..") && !p.starts_with('.'))
}

/// The `harmonics` columns the derived tables read.
const HARMONIC_COLUMNS: [&str; 10] = [
    "case_id",
    "source",
    "component",
    "blade",
    "harmonic",
    "cos",
    "sin",
    "magnitude",
    "phase_deg",
    "unit",
];

/// Derives the `deltas` and `features` tables from the (checked) `cases` and `harmonics`
/// files, installs each as one file, and returns their manifest entries.
fn write_derived(
    layout: &Layout,
    cases: &[std::path::PathBuf],
    harmonics: &[std::path::PathBuf],
    (campaign_name, campaign_hash): &(String, String),
    created_at: Option<&str>,
) -> Result<Vec<(Derived, ManifestTable)>, FinalizeError> {
    let mismatch = |p: &Path, e: derived::DeriveError| DatasetError::Mismatch {
        path: p.to_path_buf(),
        message: e.to_string(),
    };
    let mut batches = Vec::new();
    for p in cases {
        batches.extend(io::read_columns(
            p,
            Table::Cases,
            Some(derived::FEATURE_LABELS),
        )?);
    }
    let dir = layout.data();
    let mut b = Builder::new(&batches).map_err(|e| mismatch(&dir, e))?;
    drop(batches);
    for p in harmonics {
        for h in io::read_columns(p, Table::Harmonics, Some(&HARMONIC_COLUMNS))? {
            b.add_harmonics(&h).map_err(|e| mismatch(p, e))?;
        }
    }
    let b = b.finish().map_err(|e| mismatch(&dir, e))?;
    let mut out = Vec::new();
    for d in Derived::ALL {
        let mut rows = 0;
        let (schema, batches, sorted_by): (_, Box<dyn Iterator<Item = _>>, _) = match d {
            // Faulted cases in plan order, each quantity in the features' order.
            Derived::Deltas => (
                super::tables::schema_of(derived::DELTAS),
                Box::new(b.deltas(65_536).map_err(|e| mismatch(&dir, e))?),
                Vec::new(),
            ),
            Derived::Features => {
                let f = b.features().map_err(|e| mismatch(&dir, e))?;
                // case_index, the second column.
                (f.schema(), Box::new(std::iter::once(Ok(f))), vec![1])
            }
        };
        let batches = batches.inspect(|b| rows += b.as_ref().map_or(0, |b| b.num_rows()));
        let mut meta = io::common_metadata(d.name(), campaign_name, campaign_hash);
        meta.push(io::kv(keys::DERIVED_FROM, "cases,harmonics"));
        if let Some(c) = created_at {
            meta.push(io::kv(keys::CREATED_AT, c));
        }
        meta.push(io::columns_key(&schema));
        let bytes = io::encode_batches(d.name(), schema.clone(), batches, meta, sorted_by)?;
        let dir = layout.derived_dir(d);
        for dir in [&dir, &layout.staging()] {
            std::fs::create_dir_all(dir).map_err(|e| DatasetError::io(dir, e))?;
        }
        let path = dir.join(Derived::FILE);
        crate::atomic::write_atomic_via(&path, &layout.staging(), &bytes)
            .map_err(|e| DatasetError::io(&path, e))?;
        out.push((
            d,
            ManifestTable {
                rows,
                files: vec![ManifestFile {
                    path: format!("data/{}/{}", d.name(), Derived::FILE),
                    rows,
                    bytes: bytes.len() as u64,
                    sha256: sha256_bytes(&bytes),
                }],
                glob: format!("data/{}/*.parquet", d.name()),
                derived_from: Some("cases,harmonics"),
                schema_version: SCHEMA_VERSION.to_string(),
            },
        ));
    }
    Ok(out)
}

/// What [`verify`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Verified {
    pub campaign_name: String,
    pub campaign_hash: String,
    /// Files whose size and SHA-256 match the manifest.
    pub files: usize,
    pub bytes: u64,
}

/// Checks a finalized run directory against its `manifest.json` without writing anything:
/// `_SUCCESS` is there and names the manifest's campaign hash, every listed file has its size
/// and SHA-256, and `data/` holds no file the manifest does not list. Catches any change to a
/// file since finalize, footers included (which no page checksum covers).
pub fn verify(root: &Path) -> Result<Verified, FinalizeError> {
    let layout = Layout::at(root);
    let not = |m: String| FinalizeError::NotADataset {
        dir: root.to_path_buf(),
        message: m,
    };
    let text = match std::fs::read_to_string(layout.manifest()) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(not(
                "no manifest.json: run `rotorfault finalize` on it first".into(),
            ));
        }
        Err(e) => return Err(DatasetError::io(&layout.manifest(), e).into()),
    };
    let m: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| not(format!("manifest.json is not JSON: {e}")))?;
    let hash = m["campaign_hash"].as_str().unwrap_or_default().to_string();
    let mut problems = Vec::new();
    match std::fs::read_to_string(layout.success()) {
        Ok(s) if s.trim() == hash => {}
        Ok(_) => problems.push("_SUCCESS does not name the manifest's campaign hash".to_string()),
        Err(e) => problems.push(format!("{}: {e}", layout.success().display())),
    }
    let tables = m["tables"]
        .as_object()
        .ok_or_else(|| not("manifest.json has no tables".into()))?;
    let (mut files, mut bytes) = (0, 0);
    // The run's tables hold chunk files; a derived table, its one file.
    let dirs = Table::ALL
        .map(|t| (t.name(), false))
        .into_iter()
        .chain(Derived::ALL.map(|d| (d.name(), true)));
    for (tname, derived) in dirs {
        let table_dir = layout.data().join(tname);
        let ours = |n: &str| {
            if derived {
                n == Derived::FILE
            } else {
                ChunkId::parse(n).is_some() || is_compacted_path(n)
            }
        };
        let listed: Vec<&serde_json::Value> = match tables.get(tname) {
            None => Vec::new(),
            Some(e) => e["files"]
                .as_array()
                .map(|a| a.iter().collect())
                .unwrap_or_default(),
        };
        let mut names = HashSet::new();
        for f in listed {
            // Only DATA/TABLE/part-....parquet: a manifest names nothing outside data/.
            let rel = f["path"].as_str().unwrap_or_default();
            let name = rel
                .strip_prefix(&format!("data/{tname}/"))
                .filter(|n| ours(n));
            let Some(name) = name else {
                problems.push(format!("manifest.json: {rel:?} is not a {tname} file"));
                continue;
            };
            names.insert(name.to_string());
            let p = table_dir.join(name);
            let size = match check_listed(&p, f)? {
                Ok(size) => size,
                Err(problem) => {
                    problems.push(problem);
                    continue;
                }
            };
            files += 1;
            bytes += size;
        }
        let listing = io::list(&table_dir)?;
        let parts = listing.parts.into_iter().map(|(_, p)| p);
        let (more, strays): (Vec<_>, Vec<_>) = listing.strays.into_iter().partition(|p| {
            derived
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy() == Derived::FILE)
        });
        for p in parts.chain(listing.compacted).chain(more) {
            let name = p
                .strip_prefix(&table_dir)
                .ok()
                .map(|n| n.to_string_lossy().into_owned());
            if !name.is_some_and(|n| names.contains(&n)) {
                problems.push(format!("{}: not in the manifest", p.display()));
            }
        }
        for p in strays {
            problems.push(format!("{}: not a data file of this layout", p.display()));
        }
    }
    if !problems.is_empty() {
        return Err(FinalizeError::Incomplete {
            dir: root.to_path_buf(),
            problems,
        });
    }
    Ok(Verified {
        campaign_name: m["campaign_name"].as_str().unwrap_or_default().to_string(),
        campaign_hash: hash,
        files,
        bytes,
    })
}
