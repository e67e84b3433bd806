//! Finalizing a run directory: check every shard and table, then write `manifest.json` and
//! `_SUCCESS` beside the data directory.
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

use arrow::array::{Array, StringArray};

use super::io::{self, DatasetError, FileFacts, keys};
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
    schema_version: &'static str,
    campaign_name: String,
    campaign_hash: String,
    crate_version: String,
    git_commit: Option<String>,
    plan_cases: usize,
    shard_count: usize,
    cases_per_file: usize,
    status_counts: BTreeMap<String, usize>,
    tables: BTreeMap<String, ManifestTable>,
}

/// One table of the manifest: its rows, files and a glob for readers.
#[derive(Clone, Debug, serde::Serialize)]
struct ManifestTable {
    rows: usize,
    files: Vec<ManifestFile>,
    glob: String,
}

/// One Parquet file of the manifest, with its size and SHA-256.
#[derive(Clone, Debug, serde::Serialize)]
struct ManifestFile {
    path: String,
    rows: usize,
    bytes: u64,
    sha256: String,
}

/// Removes `p` if it is there; a directory in its place is an error, not removed.
fn remove_if_present(p: &Path) -> Result<(), DatasetError> {
    match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(DatasetError::io(p, e)),
    }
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
    for b in io::read(path, t)? {
        let col = b
            .column_by_name(column)
            .and_then(|c| c.as_any().downcast_ref::<StringArray>())
            .ok_or_else(|| DatasetError::Mismatch {
                path: path.to_path_buf(),
                message: format!("no Utf8 column {column}"),
            })?;
        out.extend((0..col.len()).map(|i| col.value(i).to_string()));
    }
    Ok(out)
}

/// Checks the run directory `root` (`OUT/NAME`) and writes its manifest and `_SUCCESS`.
pub fn finalize(root: &Path) -> Result<Manifest, FinalizeError> {
    let layout = Layout {
        root: root.to_path_buf(),
    };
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
    // A finalize that fails leaves no success behind: remove the old marker first.
    for p in [layout.success(), layout.manifest()] {
        remove_if_present(&p)?;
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
            if !Table::ALL.iter().any(|t| t.name() == name) {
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
            },
        );
    }
    let doc = ManifestDoc {
        schema_version: SCHEMA_VERSION,
        campaign_name: get(keys::CAMPAIGN_NAME),
        campaign_hash: hash.clone(),
        crate_version: get(keys::CRATE_VERSION),
        git_commit: first.get(keys::GIT_COMMIT).map(str::to_string),
        plan_cases,
        shard_count,
        cases_per_file: per_file,
        status_counts: status_counts.clone(),
        tables: table_docs,
    };
    // Through a value, whose map orders the keys (the file's layout since schema version 1).
    let manifest = serde_json::to_value(&doc).unwrap_or_default();
    let mut text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
    text.push('\n');
    let w =
        |p: &Path, b: &[u8]| crate::atomic::write_atomic(p, b).map_err(|e| DatasetError::io(p, e));
    w(&layout.manifest(), text.as_bytes())?;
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
    let layout = Layout {
        root: root.to_path_buf(),
    };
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
    for t in Table::ALL {
        let listed: Vec<&serde_json::Value> = match tables.get(t.name()) {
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
                .strip_prefix(&format!("data/{}/", t.name()))
                .filter(|n| ChunkId::parse(n).is_some());
            let Some(name) = name else {
                problems.push(format!("manifest.json: {rel:?} is not a {} file", t.name()));
                continue;
            };
            names.insert(name.to_string());
            let p = layout.table_dir(t).join(name);
            let size = match std::fs::metadata(&p) {
                Ok(md) => md.len(),
                Err(e) => {
                    problems.push(format!("{}: {e}", p.display()));
                    continue;
                }
            };
            if Some(size) != f["bytes"].as_u64() {
                problems.push(format!(
                    "{}: {size} bytes, the manifest says {}",
                    p.display(),
                    f["bytes"]
                ));
                continue;
            }
            let want = f["sha256"].as_str().unwrap_or_default();
            if want.is_empty() {
                problems.push(format!(
                    "{}: the manifest has no SHA-256 for it",
                    p.display()
                ));
                continue;
            }
            let got = sha256_file(&p)?;
            if got != want {
                problems.push(format!(
                    "{}: SHA-256 {got}, the manifest says {want}: the file changed since finalize",
                    p.display()
                ));
                continue;
            }
            files += 1;
            bytes += size;
        }
        let listing = io::list(&layout.table_dir(t))?;
        for (_, p) in listing.parts {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            if !name.is_some_and(|n| names.contains(&n)) {
                problems.push(format!("{}: not in the manifest", p.display()));
            }
        }
        for p in listing.strays {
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
