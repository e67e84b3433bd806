//! The signature index of a dataset on disk: `DIR/signatures.rfidx` beside `data/`, built from
//! the dataset's Parquet files on first use and reused while the dataset's fingerprint (names,
//! sizes and modification times of its files) and the code version are unchanged. Written
//! atomically; a dataset directory that cannot be written to still works, only without the
//! cache.

use std::path::{Path, PathBuf};

use super::index::SignatureIndex;
use super::signatures::signatures;
use super::thresholds::Thresholds;
use crate::dataset::io::DatasetError;
use crate::dataset::read;

/// The index file's name in a run directory.
pub const INDEX_FILE: &str = "signatures.rfidx";

/// How the index was obtained.
#[derive(Clone, Debug, PartialEq)]
pub enum Provenance {
    /// Read from the index file.
    Cached(PathBuf),
    /// Built from the Parquet files and written to the index file.
    Built(PathBuf),
    /// Built, but the index file could not be written (the reason); nothing is cached.
    NotCached(String),
}

/// The code version an index is stamped with.
fn code_version() -> String {
    let (v, c) = crate::dataset::code_version();
    format!("{v}-{}", c.unwrap_or("unknown"))
}

/// The signature index of the dataset at `dir` (a run directory `OUT/NAME`).
pub fn load_index(dir: &Path) -> Result<(SignatureIndex, Provenance), DatasetError> {
    let fingerprint = read::fingerprint(dir)?;
    let version = code_version();
    let file = dir.join(INDEX_FILE);
    if let Ok(bytes) = std::fs::read(&file)
        && let Ok((ix, fp, v)) = SignatureIndex::from_bytes(&bytes)
        && fp == fingerprint
        && v == version
    {
        return Ok((ix, Provenance::Cached(file)));
    }
    let ix = build(dir)?;
    let provenance = match crate::atomic::write_atomic(&file, &ix.to_bytes(fingerprint, &version)) {
        Ok(()) => Provenance::Built(file),
        Err(e) => Provenance::NotCached(format!("{}: {e}", file.display())),
    };
    Ok((ix, provenance))
}

/// The index built from the dataset's Parquet files (seat velocity and track rows only).
pub fn build(dir: &Path) -> Result<SignatureIndex, DatasetError> {
    let cases = read::cases(dir)?;
    let harm = read::harmonics_where(dir, |source, _, unit| {
        source == "track" || (source == "station" && unit == "in/s")
    })?;
    // The classes of the deltas are not used by the index: any thresholds do.
    Ok(SignatureIndex::from_signatures(&signatures(
        &cases,
        &harm,
        Thresholds::table4(),
    )))
}
