//! Compaction (`finalize --compact`): the run's many chunk files rewritten as few large files,
//! Hive-partitioned by fault kind, so that readers of a large dataset open few files and skip
//! the fault kinds a query does not ask for:
//!
//! ```text
//! OUT/NAME/data/cases/fault_kind=pitch_link/part-00000.parquet
//! OUT/NAME/data/harmonics/fault_kind=pitch_link/part-00000.parquet
//! ```
//!
//! As Hive and Spark write them, the files leave the partition column out (Spark refuses a
//! column both in the files and in the path); DuckDB, Polars, pyarrow, pandas and Spark put it
//! back from the directory name, and so does [`super::io::read_columns`]. Within a partition
//! the `cases` rows are sorted by `speed_kt` (nulls first), then `case_id`, and the other
//! tables' rows by `case_id` (a case's rows in their written order); each file declares its
//! order as Parquet `sorting_columns`. A file holds at most as many rows as make about
//! `target_bytes` at the input's bytes per row.
//!
//! Finalize calls this after its checks, with the chunk files as input: every compacted file
//! is written (staging file, fsync, rename), then the manifest, then the chunk files go. A
//! compaction killed before its manifest leaves every chunk file (finalize removes the half
//! compaction and starts again); one killed after it is completed from the manifest.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::arrow::array::{Array, RecordBatch, StringArray};
use crate::arrow::compute::{concat_batches, take_record_batch};
use parquet::file::metadata::KeyValue;

use super::io::{self, DatasetError};
use super::{Layout, Table};

/// The partition column.
pub const PARTITION_BY: &str = "fault_kind";

/// The default size of a compacted file.
pub const DEFAULT_TARGET_BYTES: u64 = 128 << 20;

/// One file compaction wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// Relative to the table directory: `fault_kind=KIND/part-NNNNN.parquet`.
    pub name: String,
    pub path: PathBuf,
    pub rows: usize,
    pub bytes: u64,
    /// SHA-256 of the bytes written.
    pub sha256: String,
}

fn mismatch(path: &Path, message: String) -> DatasetError {
    DatasetError::Mismatch {
        path: path.to_path_buf(),
        message,
    }
}

fn strings(b: &RecordBatch, name: &str, path: &Path) -> Result<StringArray, DatasetError> {
    super::tables::strings(b, name).map_err(|e| mismatch(path, e))
}

/// Each case's fault kind and speed (what places and orders its rows).
pub type CaseFacts = HashMap<String, (String, Option<f64>)>;

/// The [`CaseFacts`] of the `cases` files, read once for every table compacted.
pub fn case_facts(files: &[PathBuf]) -> Result<CaseFacts, DatasetError> {
    let mut out = HashMap::new();
    for p in files {
        for b in io::read_columns(
            p,
            Table::Cases,
            Some(&["case_id", "fault_kind", "speed_kt"]),
        )? {
            let (ids, kinds) = (strings(&b, "case_id", p)?, strings(&b, "fault_kind", p)?);
            let speed = super::tables::float64s(&b, "speed_kt").map_err(|e| mismatch(p, e))?;
            for i in 0..b.num_rows() {
                let v = (!speed.is_null(i)).then(|| speed.value(i));
                out.insert(ids.value(i).to_string(), (kinds.value(i).to_string(), v));
            }
        }
    }
    Ok(out)
}

/// Rewrites table `t` of `layout` from its chunk files `files` into compacted files, with the
/// footer keys `meta` (the run's, without the chunk's); returns what it wrote. The chunk files
/// are left in place.
pub fn compact_table(
    layout: &Layout,
    t: Table,
    files: &[PathBuf],
    facts: &CaseFacts,
    meta: &[KeyValue],
    target_bytes: u64,
) -> Result<Vec<Written>, DatasetError> {
    let dir = layout.table_dir(t);
    let mut batches = Vec::new();
    let mut in_bytes = 0u64;
    for p in files {
        in_bytes += std::fs::metadata(p)
            .map_err(|e| DatasetError::io(p, e))?
            .len();
        batches.extend(io::read(p, t)?);
    }
    let schema = super::tables::schema(t);
    let all = concat_batches(&schema, &batches).map_err(|e| mismatch(&dir, e.to_string()))?;
    drop(batches);
    let n = all.num_rows();
    let ids = strings(&all, "case_id", &dir)?;
    // Per row: its case's kind and speed; then the order.
    let mut keyed = Vec::with_capacity(n);
    for i in 0..n {
        let id = ids.value(i);
        let Some((kind, speed)) = facts.get(id) else {
            return Err(mismatch(
                &dir,
                format!("rows of case {id}, which no cases file holds"),
            ));
        };
        let speed = if t == Table::Cases { *speed } else { None };
        keyed.push((kind.as_str(), speed, id, i));
    }
    keyed.sort_by(|a, b| {
        a.0.cmp(b.0)
            .then_with(|| match (a.1, b.1) {
                (None, None) => std::cmp::Ordering::Equal,
                (None, Some(_)) => std::cmp::Ordering::Less,
                (Some(_), None) => std::cmp::Ordering::Greater,
                (Some(x), Some(y)) => x.total_cmp(&y),
            })
            .then_with(|| a.2.cmp(b.2))
            .then_with(|| a.3.cmp(&b.3))
    });
    let order: crate::arrow::array::UInt32Array = keyed.iter().map(|k| k.3 as u32).collect();
    let kinds: Vec<String> = keyed.iter().map(|k| k.0.to_string()).collect();
    drop(keyed);
    let sorted = take_record_batch(&all, &order).map_err(|e| mismatch(&dir, e.to_string()))?;
    drop(all);
    // The partition column leaves the files; the declared order is in the files' columns.
    let keep: Vec<usize> = (0..schema.fields().len())
        .filter(|&i| schema.field(i).name() != PARTITION_BY)
        .collect();
    let sorted = sorted
        .project(&keep)
        .map_err(|e| mismatch(&dir, e.to_string()))?;
    let file_schema = sorted.schema();
    let index = |c: &str| file_schema.index_of(c).ok();
    let sorted_by: Vec<usize> = match t {
        Table::Cases => [index("speed_kt"), index("case_id")]
            .into_iter()
            .flatten()
            .collect(),
        _ => index("case_id").into_iter().collect(),
    };
    let per_row = in_bytes as f64 / n.max(1) as f64;
    let rows_per_file = ((target_bytes as f64 / per_row.max(1.0)) as usize).max(1);
    let mut out = Vec::new();
    let mut start = 0;
    while start < n {
        let kind = &kinds[start];
        let end = start + kinds[start..].iter().take_while(|k| *k == kind).count();
        if (end - start).div_ceil(rows_per_file) > 99_999 {
            return Err(mismatch(
                &dir,
                format!(
                    "{kind}: more than 99,999 files of about {target_bytes} bytes: give a larger --target-size-mb"
                ),
            ));
        }
        let part_dir = dir.join(format!("{PARTITION_BY}={}", io::percent_encode(kind)));
        std::fs::create_dir_all(&part_dir).map_err(|e| DatasetError::io(&part_dir, e))?;
        for (k, at) in (start..end).step_by(rows_per_file).enumerate() {
            let len = rows_per_file.min(end - at);
            let name = format!("part-{k:05}.parquet");
            let mut meta = meta.to_vec();
            meta.push(io::kv(io::keys::PARTITION_BY, PARTITION_BY));
            meta.push(io::columns_key(&file_schema));
            let bytes = io::encode_batches(
                t.name(),
                file_schema.clone(),
                [Ok::<_, DatasetError>(sorted.slice(at, len))],
                meta,
                sorted_by.clone(),
            )?;
            let path = part_dir.join(&name);
            crate::atomic::write_atomic_via(&path, &layout.staging(), &bytes)
                .map_err(|e| DatasetError::io(&path, e))?;
            out.push(Written {
                name: format!(
                    "{}/{name}",
                    part_dir.file_name().unwrap_or_default().to_string_lossy()
                ),
                path,
                rows: len,
                bytes: bytes.len() as u64,
                sha256: super::finalize::sha256_bytes(&bytes),
            });
        }
        start = end;
    }
    Ok(out)
}

/// Removes a table directory's compacted files and their partition directories (an earlier
/// compaction that did not finish: the chunk files beside them are the data).
pub fn remove_compacted(dir: &Path) -> Result<(), DatasetError> {
    let l = io::list(dir)?;
    for p in &l.compacted {
        std::fs::remove_file(p).map_err(|e| DatasetError::io(p, e))?;
    }
    let mut dirs: Vec<PathBuf> = l
        .compacted
        .iter()
        .filter_map(|p| p.parent().map(Path::to_path_buf))
        .collect();
    dirs.sort();
    dirs.dedup();
    // Deepest first; a directory holding anything else stays (and is reported as a stray).
    for d in dirs.iter().rev() {
        let mut d = d.as_path();
        while d != dir && std::fs::remove_dir(d).is_ok() {
            d = match d.parent() {
                Some(p) => p,
                None => break,
            };
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_values_round_trip_through_directory_names() {
        for v in ["pitch_link", "mass_imbalance+tab", "a b/c=d%e", "défaut"] {
            let dir = format!("{PARTITION_BY}={}", io::percent_encode(v));
            assert!(
                !dir[PARTITION_BY.len() + 1..].contains(['/', '=', ' ']),
                "{dir}"
            );
            let p = Path::new("/x/data/cases")
                .join(&dir)
                .join("part-00000.parquet");
            assert_eq!(
                io::partition_values(&p),
                [(PARTITION_BY.to_string(), v.to_string())],
                "{dir}"
            );
        }
        // A malformed escape is an empty value (which a read refuses), not an outer one.
        assert_eq!(
            io::partition_values(Path::new(
                "/d/fault_kind=x/fault_kind=%zz/part-00000.parquet"
            )),
            [(PARTITION_BY.to_string(), String::new())]
        );
        // The nearest directory is the file's partition.
        let p = Path::new("/lake/fault_kind=all/run/data/cases/fault_kind=tab/part-00000.parquet");
        assert_eq!(
            io::partition_values(p),
            [("fault_kind".to_string(), "tab".to_string())]
        );
        assert!(io::is_compacted_name("part-00042.parquet"));
        for bad in [
            "part-0042.parquet",
            "part-00042.parquet.tmp",
            "part-s0000-of-0001-c00000.parquet",
        ] {
            assert!(!io::is_compacted_name(bad), "{bad}");
        }
    }

    #[test]
    fn an_unfinished_compaction_is_removed_and_other_files_stay() {
        let d = tempfile::tempdir().unwrap();
        let t = d.path().join("cases");
        let a = t.join("fault_kind=tab");
        let b = t.join("fault_kind=none");
        for dir in [&a, &b] {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("part-00000.parquet"), b"x").unwrap();
        }
        std::fs::write(b.join("notes.txt"), b"mine").unwrap();
        let chunk = t.join("part-s0000-of-0001-c00000.parquet");
        std::fs::write(&chunk, b"y").unwrap();
        let l = io::list(&t).unwrap();
        assert_eq!(
            (l.parts.len(), l.compacted.len(), l.strays.len()),
            (1, 2, 1)
        );
        assert!(io::table_files(&t).is_err(), "both layouts at once");
        remove_compacted(&t).unwrap();
        assert!(!a.exists() && chunk.exists());
        assert!(
            b.join("notes.txt").exists(),
            "a directory with other files stays"
        );
        let l = io::list(&t).unwrap();
        assert_eq!(
            (l.parts.len(), l.compacted.len(), l.strays.len()),
            (1, 0, 1)
        );
    }
}
