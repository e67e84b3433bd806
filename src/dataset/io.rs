//! Writing and reading the dataset's Parquet files.
//!
//! A file is encoded in memory (Zstd level 3, one row group per 65,536 rows, a CRC-32 in every
//! page header, column-chunk statistics and no page index), written to a staging file in
//! `.staging/`, fsynced and renamed into `data/TABLE/`: a killed run leaves either the finished
//! file or nothing under the final name. Every read verifies the page checksums, so a flipped
//! bit in a data page is an error ([`DatasetError::Corrupt`]), never a changed value. Footer key-value metadata (which
//! DuckDB, Polars and pyarrow all show) carries the schema version, the campaign text and hash,
//! the shard and chunk, the code version and the conventions.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::arrow::array::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::{KeyValue, SortingColumn};
use parquet::file::properties::{EnabledStatistics, WriterProperties};

use super::tables::{self, Column};
use super::{CONVENTIONS, ChunkId, Layout, SCHEMA_VERSION, Table, code_version};

/// Errors of dataset files.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        /// Shown in the message (not as a separate cause, which would repeat it).
        error: std::io::Error,
    },
    #[error("{}: not a readable Parquet file: {message}", path.display())]
    Corrupt { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Mismatch { path: PathBuf, message: String },
    /// An object store refused or failed a request, or its URL cannot name a dataset.
    #[error("{url}: {message}")]
    Remote { url: String, message: String },
    #[error("encoding {table}: {message}")]
    Encode {
        table: &'static str,
        message: String,
    },
}

impl DatasetError {
    pub fn io(path: &Path, error: std::io::Error) -> Self {
        DatasetError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}

/// Metadata keys.
pub mod keys {
    pub const SCHEMA_VERSION: &str = "rotorfault.schema_version";
    pub const TABLE: &str = "rotorfault.table";
    pub const CAMPAIGN_NAME: &str = "rotorfault.campaign_name";
    pub const CAMPAIGN_HASH: &str = "rotorfault.campaign_hash";
    pub const CAMPAIGN: &str = "rotorfault.campaign";
    pub const PLAN_CASES: &str = "rotorfault.plan_cases";
    pub const SHARD: &str = "rotorfault.shard";
    pub const SHARD_COUNT: &str = "rotorfault.shard_count";
    pub const CHUNK: &str = "rotorfault.chunk";
    pub const CHUNK_CASES: &str = "rotorfault.chunk_cases";
    pub const CASES_PER_FILE: &str = "rotorfault.cases_per_file";
    pub const CRATE_VERSION: &str = "rotorfault.crate_version";
    pub const GIT_COMMIT: &str = "rotorfault.git_commit";
    pub const CONVENTIONS: &str = "rotorfault.conventions";
    /// Version 1 only: a JSON object of column name to unit (version 2 has [`COLUMNS`]).
    pub const UNITS: &str = "rotorfault.units";
    /// The file's columns, versioned: JSON `{"schema_version": "2", "columns": [{"name",
    /// "type", "nullable", "unit", "description"}, ...]}`, what each field's metadata holds.
    pub const COLUMNS: &str = "rotorfault.columns";
    /// The tables the run writes, comma-separated.
    pub const TABLES: &str = "rotorfault.tables";
    /// The tables a derived table (`deltas`, `features`) is computed from.
    pub const DERIVED_FROM: &str = "rotorfault.derived_from";
    /// A compacted file ([`super::super::compact`]): the columns its directory path holds as
    /// Hive partitions (`fault_kind=tab/`), comma-separated, which the file itself leaves out.
    pub const PARTITION_BY: &str = "rotorfault.partition_by";
    /// When the file's rows were computed, UTC (`YYYY-MM-DDTHH:MM:SSZ`): a chunk file's
    /// encoding; a derived or compacted file's newest input chunk.
    pub const CREATED_AT: &str = "rotorfault.created_at";
    /// A compacted file: the build that rewrote it (`VERSION` or `VERSION (COMMIT)`), where
    /// [`CRATE_VERSION`] and [`GIT_COMMIT`] name the build that computed its rows.
    pub const REWRITTEN_BY: &str = "rotorfault.rewritten_by";
}

/// What a file says about the run that wrote it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    pub campaign_name: String,
    pub campaign_hash: String,
    pub campaign_text: String,
    pub plan_cases: usize,
    pub cases_per_file: usize,
    /// The tables the run writes.
    pub tables: Vec<Table>,
}

pub fn kv(k: &str, v: impl Into<String>) -> KeyValue {
    KeyValue::new(k.to_string(), v.into())
}

/// Encodes `rows` of table `t` as a Parquet file.
pub fn encode<R>(
    t: Table,
    cols: &[Column<R>],
    rows: &[R],
    run: &RunInfo,
    chunk: ChunkId,
    chunk_cases: usize,
) -> Result<Vec<u8>, DatasetError> {
    let enc = |e: &dyn std::fmt::Display| DatasetError::Encode {
        table: t.name(),
        message: e.to_string(),
    };
    let schema = tables::schema(t);
    let batch = tables::batch(cols, schema.clone(), rows).map_err(|e| enc(&e))?;
    let mut meta = common_metadata(t.name(), &run.campaign_name, &run.campaign_hash);
    meta.extend([
        kv(keys::CAMPAIGN, run.campaign_text.clone()),
        kv(keys::PLAN_CASES, run.plan_cases.to_string()),
        kv(keys::SHARD, chunk.shard.to_string()),
        kv(keys::SHARD_COUNT, chunk.shard_count.to_string()),
        kv(keys::CHUNK, chunk.chunk.to_string()),
        kv(keys::CHUNK_CASES, chunk_cases.to_string()),
        kv(keys::CASES_PER_FILE, run.cases_per_file.to_string()),
        columns_key(&schema),
        kv(keys::CREATED_AT, super::lock::utc_now()),
        kv(
            keys::TABLES,
            run.tables
                .iter()
                .map(|t| t.name())
                .collect::<Vec<_>>()
                .join(","),
        ),
    ]);
    encode_batches(
        t.name(),
        schema,
        [Ok::<_, DatasetError>(batch)],
        meta,
        Vec::new(),
    )
}

/// The [`keys::COLUMNS`] footer key of a file of `schema`: every field's name, type,
/// nullability, unit and description (from its metadata).
pub fn columns_key(schema: &crate::arrow::datatypes::Schema) -> KeyValue {
    let columns: Vec<serde_json::Value> = schema
        .fields()
        .iter()
        .map(|f| {
            let md = |k: &str| f.metadata().get(k).cloned().unwrap_or_default();
            serde_json::json!({
                "name": f.name(),
                "type": tables::type_text(f.data_type()),
                "nullable": f.is_nullable(),
                "unit": md("unit"),
                "description": md("description"),
            })
        })
        .collect();
    let doc = serde_json::json!({ "schema_version": SCHEMA_VERSION, "columns": columns });
    kv(keys::COLUMNS, doc.to_string())
}

/// Encodes record batches (taken one at a time) as one Parquet file, with the dataset's writer settings (Zstd level
/// 3, row groups of at most 65,536 rows, chunk statistics, page CRCs, no page index), footer
/// metadata `meta` and the rows' declared sort order `sorted_by` (column indices, ascending).
pub fn encode_batches<E: std::fmt::Display>(
    table: &'static str,
    schema: crate::arrow::datatypes::SchemaRef,
    batches: impl IntoIterator<Item = Result<RecordBatch, E>>,
    meta: Vec<KeyValue>,
    sorted_by: Vec<usize>,
) -> Result<Vec<u8>, DatasetError> {
    let enc = |e: &dyn std::fmt::Display| DatasetError::Encode {
        table,
        message: e.to_string(),
    };
    let (version, _) = code_version();
    let level = ZstdLevel::try_new(3).map_err(|e| enc(&e))?;
    let sorting: Vec<SortingColumn> = sorted_by
        .iter()
        .map(|&c| SortingColumn {
            column_idx: c as i32,
            descending: false,
            nulls_first: true,
        })
        .collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(level))
        .set_max_row_group_row_count(Some(65_536))
        .set_created_by(format!("rotorfault {version}"))
        .set_key_value_metadata(Some(meta))
        .set_sorting_columns((!sorting.is_empty()).then_some(sorting))
        // No page index: its offsets would move when the page checksums go in.
        .set_statistics_enabled(EnabledStatistics::Chunk)
        .set_offset_index_disabled(true)
        .build();
    let mut buf = Vec::new();
    let mut w = ArrowWriter::try_new(&mut buf, schema, Some(props)).map_err(|e| enc(&e))?;
    // Batch by batch, as the iterator builds them.
    for b in batches {
        w.write(&b.map_err(|e| enc(&e))?).map_err(|e| enc(&e))?;
    }
    w.close().map_err(|e| enc(&e))?;
    super::checksum::add_page_crcs(buf).map_err(|e| enc(&e))
}

/// The footer keys every file of the run `campaign_name` (hash `campaign_hash`) carries:
/// schema version, table, campaign, code version and conventions.
pub fn common_metadata(table: &str, campaign_name: &str, campaign_hash: &str) -> Vec<KeyValue> {
    let (version, commit) = code_version();
    let mut meta = vec![
        kv(keys::SCHEMA_VERSION, SCHEMA_VERSION),
        kv(keys::TABLE, table),
        kv(keys::CAMPAIGN_NAME, campaign_name),
        kv(keys::CAMPAIGN_HASH, campaign_hash),
        kv(keys::CRATE_VERSION, version),
        kv(keys::CONVENTIONS, CONVENTIONS),
    ];
    if let Some(c) = commit {
        meta.push(kv(keys::GIT_COMMIT, c));
    }
    meta
}

/// Removes `p` if it is there; a directory in its place is an error, not removed.
pub fn remove_if_present(p: &Path) -> Result<(), DatasetError> {
    match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(DatasetError::io(p, e)),
    }
}

/// Writes an encoded file into its place in the layout, atomically (and, when the layout
/// mirrors an object store, as one PUT there once it is in place).
pub fn install(
    layout: &Layout,
    t: Table,
    chunk: ChunkId,
    bytes: &[u8],
) -> Result<(), DatasetError> {
    let path = layout.part(t, chunk);
    crate::atomic::write_atomic_via(&path, &layout.staging(), bytes)
        .map_err(|e| DatasetError::io(&path, e))?;
    match &layout.remote {
        Some(r) => r.put(&path, bytes),
        None => Ok(()),
    }
}

/// Footer facts of one file, read without its data.
#[derive(Clone, Debug)]
pub struct FileFacts {
    pub path: PathBuf,
    pub rows: usize,
    pub bytes: u64,
    /// The `rotorfault.*` footer keys, except the campaign text.
    pub metadata: std::collections::BTreeMap<String, String>,
    /// FNV-1a hash of the campaign text in the footer (which `metadata` leaves out), so that
    /// files written from different texts of one campaign can be told apart.
    pub campaign_text_hash: Option<String>,
    /// A compacted file's partition columns and their values, from its path.
    pub partition: Vec<(String, String)>,
}

impl FileFacts {
    pub fn get(&self, key: &str) -> Option<&str> {
        self.metadata.get(key).map(String::as_str)
    }
    fn number(&self, key: &str) -> Result<usize, DatasetError> {
        self.get(key)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| DatasetError::Mismatch {
                path: self.path.clone(),
                message: format!("metadata key {key} is missing or not a number"),
            })
    }
    pub fn chunk_cases(&self) -> Result<usize, DatasetError> {
        self.number(keys::CHUNK_CASES)
    }
}

/// Reads a file's footer and checks that its schema is table `t`'s.
pub fn facts(path: &Path, t: Table) -> Result<FileFacts, DatasetError> {
    let f = File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let bytes = f.metadata().map_err(|e| DatasetError::io(path, e))?.len();
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| DatasetError::Corrupt {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let md = b.metadata().file_metadata();
    let partition_by: Vec<String> = md
        .key_value_metadata()
        .and_then(|kvs| kvs.iter().find(|kv| kv.key == keys::PARTITION_BY))
        .and_then(|kv| kv.value.as_deref())
        .map(|v| {
            v.split(',')
                .filter(|c| !c.is_empty())
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default();
    let in_path = partition_values(path);
    let mut partition = Vec::new();
    for c in &partition_by {
        match in_path.iter().find(|(k, _)| k == c) {
            Some(kv) if !kv.1.is_empty() => partition.push(kv.clone()),
            Some(_) => {
                return Err(DatasetError::Mismatch {
                    path: path.to_path_buf(),
                    message: format!("a compacted file whose {c}= directory holds no valid value"),
                });
            }
            None => {
                return Err(DatasetError::Mismatch {
                    path: path.to_path_buf(),
                    message: format!(
                        "a compacted file outside its {c}=VALUE directory (its footer says the path holds {c})"
                    ),
                });
            }
        }
    }
    let version = md
        .key_value_metadata()
        .and_then(|kvs| kvs.iter().find(|kv| kv.key == keys::SCHEMA_VERSION))
        .and_then(|kv| kv.value.clone())
        .unwrap_or_default();
    let want = match version.as_str() {
        SCHEMA_VERSION => tables::schema(t),
        super::schema1::VERSION => super::schema1::schema(t),
        v => {
            return Err(DatasetError::Mismatch {
                path: path.to_path_buf(),
                message: format!(
                    "schema version {v:?}: this build reads versions {} and {SCHEMA_VERSION}",
                    super::schema1::VERSION
                ),
            });
        }
    };
    let want: Vec<_> = want
        .fields()
        .iter()
        .filter(|f| !partition_by.contains(f.name()))
        .collect();
    let got = b.schema();
    let got = got.fields();
    // Metadata aside: a reworded description does not make a file another version's.
    if got.len() != want.len()
        || got
            .iter()
            .zip(&want)
            .any(|(g, w)| !tables::same_shape(g, w))
    {
        return Err(DatasetError::Mismatch {
            path: path.to_path_buf(),
            message: format!(
                "schema differs from the {} table of schema version {version}",
                t.name()
            ),
        });
    }
    let campaign_text_hash = md
        .key_value_metadata()
        .and_then(|kvs| kvs.iter().find(|kv| kv.key == keys::CAMPAIGN))
        .and_then(|kv| kv.value.as_deref())
        .map(crate::hash::hex_of);
    let metadata = md
        .key_value_metadata()
        .map(|kvs| {
            kvs.iter()
                // Only this project's keys, without the campaign text: a run directory holds
                // thousands of files and finalize keeps the facts of all of them.
                .filter(|kv| kv.key.starts_with("rotorfault.") && kv.key != keys::CAMPAIGN)
                .filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v)))
                .collect()
        })
        .unwrap_or_default();
    Ok(FileFacts {
        path: path.to_path_buf(),
        rows: md.num_rows().max(0) as usize,
        bytes,
        metadata,
        campaign_text_hash,
        partition,
    })
}

/// The Hive partition values of a path: its `KEY=VALUE` components, percent-decoded, the
/// nearest to the file first (a directory above the dataset named like a partition, say
/// `/lake/fault_kind=all/`, does not override the file's own).
pub fn partition_values(path: &Path) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for c in path.components().rev() {
        let Some((k, v)) = c.as_os_str().to_str().and_then(|c| c.split_once('=')) else {
            continue;
        };
        if out.iter().any(|(x, _)| x == k) {
            continue;
        }
        // The nearest directory of a key is its value, malformed or not (then none).
        out.push((k.to_string(), percent_decode(v).unwrap_or_default()));
    }
    out
}

/// A partition value as a directory name's part: ASCII letters, digits and `_.+-` as they
/// are, every other byte as `%XX` (the escaping Hive, Spark, pyarrow and DuckDB undo).
pub fn percent_encode(v: &str) -> String {
    let mut o = String::with_capacity(v.len());
    for b in v.bytes() {
        if b.is_ascii_alphanumeric() || b"_.+-".contains(&b) {
            o.push(b as char);
        } else {
            o.push_str(&format!("%{b:02X}"));
        }
    }
    o
}

fn percent_decode(v: &str) -> Option<String> {
    let mut out = Vec::with_capacity(v.len());
    let b = v.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The campaign text in a file's footer.
pub fn campaign_text(path: &Path) -> Result<Option<String>, DatasetError> {
    let f = File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| DatasetError::Corrupt {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(b.metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kvs| kvs.iter().find(|kv| kv.key == keys::CAMPAIGN))
        .and_then(|kv| kv.value.clone()))
}

/// Reads every record batch of a file (checking the schema first, and every page's CRC).
pub fn read(path: &Path, t: Table) -> Result<Vec<RecordBatch>, DatasetError> {
    read_columns(path, t, None)
}

/// [`read`] of the named columns only (all with None): a reader that needs a few of the
/// `cases` table's columns decodes (and decompresses) only those.
pub fn read_columns(
    path: &Path,
    t: Table,
    columns: Option<&[&str]>,
) -> Result<Vec<RecordBatch>, DatasetError> {
    let facts = facts(path, t)?;
    let f = File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let corrupt = |e: &dyn std::fmt::Display| DatasetError::Corrupt {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| corrupt(&e))?;
    let v1 = facts.get(keys::SCHEMA_VERSION) == Some(super::schema1::VERSION);
    // Version-1 histories are regrouped by their key columns: read whole, projected after.
    let project_after = v1 && t == Table::Histories;
    if project_after && !facts.partition.is_empty() {
        // Version-1 compaction cut its files by row count, through a series.
        return Err(DatasetError::Mismatch {
            path: path.to_path_buf(),
            message: "a compacted histories file of schema version 1 (its files may split a series, so it is not read as version 2; pyarrow or DuckDB read it as it is)".into(),
        });
    }
    if let Some(names) = columns.filter(|_| !project_after) {
        let mask = parquet::arrow::ProjectionMask::columns(
            builder.parquet_schema(),
            names.iter().copied(),
        );
        builder = builder.with_projection(mask);
    }
    let reader = builder.build().map_err(|e| corrupt(&e))?;
    let mut batches = reader
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| corrupt(&e))?;
    if v1 {
        batches =
            super::schema1::upgrade(t, batches).map_err(|message| DatasetError::Mismatch {
                path: path.to_path_buf(),
                message: format!("reading schema version 1: {message}"),
            })?;
    } else {
        // The current metadata on the file's columns (the types are the same, `facts` checked).
        let schema = tables::schema(t);
        batches = batches
            .into_iter()
            .map(|b| tables::conform(b, &schema))
            .collect::<Result<_, _>>()
            .map_err(|e| corrupt(&e))?;
    }
    if let Some(names) = columns.filter(|_| project_after) {
        // The asked columns in the file's order, as a projection mask gives them.
        batches = batches
            .iter()
            .map(|b| {
                let idx: Vec<usize> = (0..b.num_columns())
                    .filter(|&i| names.contains(&b.schema().field(i).name().as_str()))
                    .collect();
                b.project(&idx)
            })
            .collect::<Result<_, _>>()
            .map_err(|e| corrupt(&e))?;
    }
    if facts.partition.is_empty() {
        return Ok(batches);
    }
    // A compacted file: its partition columns come back from the path, in the table's order.
    let schema = tables::schema(t);
    batches
        .into_iter()
        .map(|b| with_partition_columns(&b, &schema, &facts.partition, columns))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| corrupt(&e))
}

/// `b` with the constant columns of `partition` (string columns of `schema`) put back where
/// `schema` has them, among the columns the reader asked for (`columns`; all with None).
fn with_partition_columns(
    b: &RecordBatch,
    schema: &crate::arrow::datatypes::Schema,
    partition: &[(String, String)],
    columns: Option<&[&str]>,
) -> Result<RecordBatch, crate::arrow::error::ArrowError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<crate::arrow::array::ArrayRef> = Vec::new();
    for f in schema.fields() {
        if columns.is_some_and(|c| !c.contains(&f.name().as_str())) {
            continue;
        }
        if let Some((_, v)) = partition.iter().find(|(k, _)| k == f.name()) {
            let a = crate::arrow::array::StringArray::from(vec![v.as_str(); b.num_rows()]);
            fields.push(f.clone());
            arrays.push(crate::arrow::compute::cast(&a, f.data_type())?);
        } else if let Some(c) = b.column_by_name(f.name()) {
            fields.push(f.clone());
            arrays.push(c.clone());
        }
    }
    RecordBatch::try_new(
        std::sync::Arc::new(crate::arrow::datatypes::Schema::new(fields)),
        arrays,
    )
}

/// The `case_id` column of a cases file, in row order.
pub fn case_ids(path: &Path) -> Result<Vec<String>, DatasetError> {
    let mut out = Vec::new();
    for b in read(path, Table::Cases)? {
        let col = b
            .column_by_name("case_id")
            .and_then(|c| {
                c.as_any()
                    .downcast_ref::<crate::arrow::array::StringArray>()
            })
            .ok_or_else(|| DatasetError::Mismatch {
                path: path.to_path_buf(),
                message: "no Utf8 case_id column".into(),
            })?;
        out.extend(col.iter().map(|v| v.unwrap_or_default().to_string()));
    }
    Ok(out)
}

/// The files of a table directory.
#[derive(Clone, Debug, Default)]
pub struct Listing {
    /// Data files with their chunk ids, sorted.
    pub parts: Vec<(ChunkId, PathBuf)>,
    /// Files of a compacted table (`KEY=VALUE/part-NNNNN.parquet`), sorted.
    pub compacted: Vec<PathBuf>,
    /// Anything else (which readers of the directory would trip over).
    pub strays: Vec<PathBuf>,
}

/// Whether `name` is a compacted file's name, `part-NNNNN.parquet`.
pub fn is_compacted_name(name: &str) -> bool {
    name.strip_prefix("part-")
        .and_then(|n| n.strip_suffix(".parquet"))
        .is_some_and(|n| n.len() >= 5 && n.bytes().all(|b| b.is_ascii_digit()))
}

/// The `.parquet` files of a table directory with their chunk ids, and the files of its
/// `KEY=VALUE` partition directories; other names are strays.
pub fn list(dir: &Path) -> Result<Listing, DatasetError> {
    let mut l = Listing::default();
    let rd = match std::fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(l),
        Err(e) => return Err(DatasetError::io(dir, e)),
    };
    for entry in rd {
        let entry = entry.map_err(|e| DatasetError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        match ChunkId::parse(&name) {
            Some(id) if !is_dir => l.parts.push((id, entry.path())),
            _ if is_dir && name.contains('=') => list_partition(&entry.path(), &mut l)?,
            _ => l.strays.push(entry.path()),
        }
    }
    l.parts.sort();
    l.compacted.sort();
    l.strays.sort();
    Ok(l)
}

fn list_partition(dir: &Path, l: &mut Listing) -> Result<(), DatasetError> {
    for entry in std::fs::read_dir(dir).map_err(|e| DatasetError::io(dir, e))? {
        let entry = entry.map_err(|e| DatasetError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && name.contains('=') {
            list_partition(&entry.path(), l)?;
        } else if !is_dir && is_compacted_name(&name) {
            l.compacted.push(entry.path());
        } else {
            l.strays.push(entry.path());
        }
    }
    Ok(())
}

/// The data files of a table directory: its chunk files, or, once compacted, its partitions'
/// files. Both at once is an error (a compaction that did not finish: finalize again).
pub fn table_files(dir: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    let l = list(dir)?;
    match (l.parts.is_empty(), l.compacted.is_empty()) {
        (false, false) => Err(DatasetError::Mismatch {
            path: dir.to_path_buf(),
            message: "holds both chunk files and compacted files (a compaction that did not finish): `rotorfault finalize` on it completes or undoes it".into(),
        }),
        (true, _) => Ok(l.compacted),
        (false, true) => Ok(l.parts.into_iter().map(|(_, p)| p).collect()),
    }
}
