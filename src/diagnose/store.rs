//! The signature index of a dataset on disk: `DIR/signatures.rfidx` beside `data/`, built from
//! the dataset's Parquet files on first use and reused while the dataset's fingerprint (names,
//! sizes and modification times of its files) and the code version are unchanged. Written
//! atomically; a dataset directory that cannot be written to still works, only without the
//! cache.

use std::path::{Path, PathBuf};

use super::index::SignatureIndex;
use super::signatures::signatures;
use crate::classify::Thresholds;
use crate::dataset::io::DatasetError;
use crate::dataset::read;
use crate::fault::KindSet;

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

/// The signature index of the dataset at `dir` (a run directory `OUT/NAME`). The index file
/// is used when it is a regular file (read with the signature-index size cap), decodes with a
/// valid checksum and fields ([`SignatureIndex::validate`]), carries the dataset's fingerprint
/// and the code version, and agrees with the dataset ([`agrees_with_dataset`]); otherwise it is
/// rebuilt (a FIFO or anything else in its place is replaced).
pub fn load_index(dir: &Path) -> Result<(SignatureIndex, Provenance), DatasetError> {
    load_index_trusting(dir, None)
}

/// [`load_index`], skipping the check against the dataset for an index this user has already
/// checked: `verified` is a directory of the user's own (the CLI's is
/// [`super::database::verified_dir`]) holding one small file per index that passed
/// [`agrees_with_dataset`] or was built here, named by the SHA-256 of the index file's bytes.
/// An index anyone else wrote or changed has other bytes, so it is checked as
/// [`load_index`] checks it; the record is kept only when the check passes. A `verified`
/// directory that cannot be created or written to costs only the speed.
///
/// Why: the check decodes the whole `cases` table, one file per 64 cases (122 ms of a
/// 10,000-case diagnosis), while hashing the index costs a few milliseconds.
pub fn load_index_trusting(
    dir: &Path,
    verified: Option<&Path>,
) -> Result<(SignatureIndex, Provenance), DatasetError> {
    let fingerprint = read::fingerprint(dir)?;
    let version = code_version();
    let file = dir.join(INDEX_FILE);
    let record = |bytes: &[u8]| {
        verified.map(|d| {
            use sha2::Digest as _;
            d.join(format!("{:x}", sha2::Sha256::digest(bytes)))
        })
    };
    let remember = |r: Option<PathBuf>| {
        if let Some(r) = r
            && r.parent()
                .is_some_and(|d| std::fs::create_dir_all(d).is_ok())
        {
            // Best effort: without the record the next load checks again.
            let _ = crate::atomic::write_atomic(&r, dir.display().to_string().as_bytes());
        }
    };
    if let Ok(bytes) = crate::input::read_file(&file, crate::input::FileKind::SignatureIndex)
        // Hashed while it decodes.
        && let (Ok((ix, fp, v)), r) =
            rayon::join(|| SignatureIndex::from_bytes(&bytes), || record(&bytes))
        && fp == fingerprint
        && v == version
    {
        if r.as_ref().is_some_and(|r| r.is_file()) {
            return Ok((ix, Provenance::Cached(file)));
        }
        if agrees_with_dataset(dir, &ix)?.is_ok() {
            remember(r);
            return Ok((ix, Provenance::Cached(file)));
        }
    }
    let ix = build(dir)?;
    let bytes = ix.to_bytes(fingerprint, &version);
    let provenance = match crate::atomic::write_atomic(&file, &bytes) {
        Ok(()) => {
            remember(record(&bytes));
            Provenance::Built(file)
        }
        Err(e) => Provenance::NotCached(format!("{}: {e}", file.display())),
    };
    Ok((ix, provenance))
}

/// The index built from the dataset's Parquet files (seat velocity and track rows only); an
/// index whose fields no dataset of this code can give ([`SignatureIndex::validate`]) means the
/// dataset's files are not what they claim, an error.
pub fn build(dir: &Path) -> Result<SignatureIndex, DatasetError> {
    let cases = read::cases(dir)?;
    // A signature is placed by its speed: cases without one would silently drop out.
    if let Some(c) = cases
        .iter()
        .find(|c| c.speed_kt.is_none() && c.status == "converged")
    {
        return Err(DatasetError::Mismatch {
            path: read::data_dir(dir),
            message: format!(
                "case {} has no speed_kt: a dataset given in advance ratio by an earlier build; run its campaign again to use it as a signature database",
                c.case_id
            ),
        });
    }
    let harm = read::harmonics_where(dir, |source, _, unit| {
        source == "track" || (source == "station" && unit == "in/s")
    })?;
    // The classes of the deltas are not used by the index: any thresholds do.
    let ix = SignatureIndex::from_signatures(&signatures(&cases, &harm, Thresholds::table4()));
    ix.validate().map_err(|message| DatasetError::Mismatch {
        path: read::data_dir(dir),
        message,
    })?;
    Ok(ix)
}

/// Whether a decoded index describes the dataset at `dir`, checked against the dataset's
/// `cases` table and its first `harmonics` file with track rows (a fraction of what a rebuild
/// reads): the entries are the dataset's converged faulted cases (with a converged baseline, a
/// severity and a speed), one each, with their fault names, kinds, blades, severities, units,
/// speeds and draws; the blade count is the largest track blade of the dataset and the
/// vibration keys are seat-velocity readings it has. The changes themselves are not recomputed
/// (that is a rebuild): the checksum guards them against damage. Ok(Err(why)) when it does not
/// agree; Err for a dataset that cannot be read.
pub fn agrees_with_dataset(
    dir: &Path,
    ix: &SignatureIndex,
) -> Result<Result<(), String>, DatasetError> {
    use std::collections::HashMap;
    type Key = (String, Vec<u32>, u64, u64, Option<u32>);
    let cases = read::cases(dir)?;
    let converged_base: std::collections::HashSet<&str> = cases
        .iter()
        .filter(|c| c.fault_kind.is_none() && c.status == "converged")
        .map(|c| c.condition_id.as_str())
        .collect();
    // Per case key: (kind, unit) and how many cases have it.
    let mut want: HashMap<Key, (&KindSet, &str, usize)> = HashMap::new();
    for c in &cases {
        if c.fault_kind.is_none()
            || c.status != "converged"
            || !converged_base.contains(c.condition_id.as_str())
        {
            continue;
        }
        let (Some(sev), Some(kt)) = (c.severity, c.speed_kt) else {
            continue;
        };
        let blades = c
            .fault_blades
            .split(',')
            .filter_map(|b| b.trim().parse().ok())
            .collect();
        let unit = c.severity_unit.as_deref().unwrap_or_default();
        let k = (
            c.fault_name.clone(),
            blades,
            sev.to_bits(),
            kt.to_bits(),
            c.draw,
        );
        want.entry(k).or_insert((&c.fault_kind, unit, 0)).2 += 1;
    }
    for (i, e) in ix.entries.iter().enumerate() {
        let k = (
            e.fault_name.clone(),
            e.blades.clone(),
            e.severity.to_bits(),
            e.speed_kt.to_bits(),
            e.draw,
        );
        let Some(w) = want.get_mut(&k) else {
            return Ok(Err(format!(
                "entry {i} ({} on blades {:?} at {} kt) is no case of the dataset",
                e.fault_name, e.blades, e.speed_kt
            )));
        };
        if *w.0 != e.fault_kind || w.1 != e.unit {
            return Ok(Err(format!(
                "entry {i} ({}) is {} in {}, the dataset's is {} in {}",
                e.fault_name, e.fault_kind, e.unit, w.0, w.1
            )));
        }
        if w.2 == 0 {
            return Ok(Err(format!("entry {i} ({}) repeats a case", e.fault_name)));
        }
        w.2 -= 1;
    }
    // None left out (a converged case always has readings, so it always has an entry).
    if let Some((k, _)) = want.iter().find(|(_, w)| w.2 > 0) {
        return Ok(Err(format!(
            "the dataset's case {} on blades {:?} at {} kt is not in it",
            k.0,
            k.1,
            f64::from_bits(k.3)
        )));
    }
    // The rotor and the sensors, from the first harmonics file that has track rows.
    for p in crate::dataset::io::table_files(
        &read::data_dir(dir).join(crate::dataset::Table::Harmonics.name()),
    )? {
        let mut nb = 0u32;
        let mut keys = std::collections::BTreeSet::new();
        for b in crate::dataset::io::read(&p, crate::dataset::Table::Harmonics)? {
            use crate::arrow::array::Array;
            use crate::dataset::tables::{int32s, strings};
            let (Ok(src), Ok(comp), Ok(unit), Ok(blade), Ok(n)) = (
                strings(&b, "source"),
                strings(&b, "component"),
                strings(&b, "unit"),
                int32s(&b, "blade"),
                int32s(&b, "harmonic"),
            ) else {
                return Ok(Err(format!("{}: not a harmonics file", p.display())));
            };
            for r in 0..b.num_rows() {
                let count = |v: i32| u32::try_from(v).unwrap_or(0);
                match (src.value(r), unit.value(r)) {
                    ("track", _) if !blade.is_null(r) => nb = nb.max(count(blade.value(r))),
                    ("station", "in/s") => {
                        keys.insert((comp.value(r).to_string(), count(n.value(r))));
                    }
                    _ => {}
                }
            }
        }
        if nb == 0 {
            continue;
        }
        if ix.nb != nb {
            return Ok(Err(format!(
                "{} blades, the dataset's rotor has {nb}",
                ix.nb
            )));
        }
        if let Some(k) = ix.vib_keys.iter().find(|k| !keys.contains(*k)) {
            return Ok(Err(format!(
                "vibration key {k:?} is not a reading of the dataset"
            )));
        }
        return Ok(Ok(()));
    }
    // No track anywhere: the index must say so.
    Ok(if ix.nb == 0 {
        Ok(())
    } else {
        Err(format!("{} blades, the dataset has no track", ix.nb))
    })
}
