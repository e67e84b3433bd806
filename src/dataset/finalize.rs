//! Finalizing a run directory: check every shard and table, then write `manifest.json` and
//! `_SUCCESS` beside the data directory.
//!
//! The expected files follow from any file's footer (plan size, shard count, cases per file,
//! tables), so finalizing needs neither the campaign file nor the rotor file: it can run on
//! the machine that gathers the shards.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use arrow::array::{Array, StringArray};
use serde_json::json;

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

    let mut table_json = serde_json::Map::new();
    for &t in &tables {
        let files: Vec<serde_json::Value> = expected
            .iter()
            .filter_map(|(c, _)| facts.get(&(t.name(), *c)))
            .map(|f| {
                json!({
                    "path": format!("data/{}/{}", t.name(), f.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()),
                    "rows": f.rows,
                    "bytes": f.bytes,
                })
            })
            .collect();
        let rows: usize = expected
            .iter()
            .filter_map(|(c, _)| facts.get(&(t.name(), *c)))
            .map(|f| f.rows)
            .sum();
        table_json.insert(
            t.name().into(),
            json!({ "rows": rows, "files": files, "glob": format!("data/{}/*.parquet", t.name()) }),
        );
    }
    let manifest = json!({
        "schema_version": SCHEMA_VERSION,
        "campaign_name": get(keys::CAMPAIGN_NAME),
        "campaign_hash": hash,
        "crate_version": get(keys::CRATE_VERSION),
        "git_commit": first.get(keys::GIT_COMMIT),
        "plan_cases": plan_cases,
        "shard_count": shard_count,
        "cases_per_file": per_file,
        "status_counts": status_counts,
        "tables": table_json,
    });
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
