//! The signature databases a diagnosis reads: a run directory written by `rotorfault run`, its
//! signature index ([`super::store`]) and, once it has been calibrated, its likelihood
//! calibration ([`CALIBRATION_FILE`]); and the default database, built from the embedded SH-60
//! campaign on first use, finalized, calibrated on the embedded hold-out campaign and cached
//! in the user's cache directory, keyed by the code version. Nothing here prints: what takes
//! long is reported to the caller ([`DefaultStep`]).

use std::path::{Path, PathBuf};

use super::evaluate::{Calibration, EvalOptions, calibrate, evaluate};
use super::store::load_index;
use crate::campaign::Campaign;
use crate::classify::Thresholds;
use crate::dataset::Layout;
use crate::dataset::finalize::{FinalizeError, finalize};
use crate::dataset::io::DatasetError;
use crate::input::{FileKind, InputError, is_permanent, read_text};
use crate::runner::{Existing, RunError, Shard, run_shard};

/// The likelihood calibration file in a database directory (written by
/// [`write_calibration`], read by [`read_calibration`]).
pub const CALIBRATION_FILE: &str = "calibration.toml";

/// The default database's campaign, embedded.
pub const DEFAULT_CAMPAIGN: &str = include_str!("../../campaigns/sh60_signatures.toml");
/// The hold-out campaign its likelihoods are calibrated on, embedded.
pub const DEFAULT_HOLDOUT_CAMPAIGN: &str = include_str!("../../campaigns/sh60_holdout.toml");

/// Why a database could not be built, read or written.
#[derive(Debug, thiserror::Error)]
pub enum DatabaseError {
    /// Neither XDG_CACHE_HOME nor HOME is set: the default database has no place.
    #[error("no cache directory for the default signature database (set XDG_CACHE_HOME or HOME)")]
    NoCacheDirectory,
    /// An embedded campaign does not parse (a defect of the build).
    #[error(transparent)]
    Campaign(#[from] InputError),
    /// Running the default database's campaign failed.
    #[error(transparent)]
    Build(#[from] RunError),
    /// Finalizing it failed.
    #[error(transparent)]
    Finalize(#[from] FinalizeError),
    /// The database's dataset cannot be read, or its signature index not built.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// The calibration file cannot be read.
    #[error("{}: {error}", path.display())]
    CalibrationRead {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The calibration file cannot be written.
    #[error("{}: {error}", path.display())]
    CalibrationWrite {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The calibration file is not one [`write_calibration`] writes.
    #[error("{}: {message}", path.display())]
    CalibrationInvalid { path: PathBuf, message: String },
}

/// What [`default_database`] is doing that takes a while (each happens once per cache).
#[derive(Clone, Debug, PartialEq)]
pub enum DefaultStep {
    /// Running the campaign's `cases` into the run directory `dir`, then finalizing it.
    Building { cases: usize, dir: PathBuf },
    /// Calibrating its likelihoods on the hold-out campaign's `cases`.
    Calibrating { cases: usize },
}

/// `$XDG_CACHE_HOME`, or `~/.cache`.
fn cache_home() -> Option<PathBuf> {
    std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
}

/// The user's record of signature indexes checked against their datasets
/// ([`super::store::load_index_trusting`]): `$XDG_CACHE_HOME/rotorfault/verified-indexes`, or
/// `~/.cache/...`; None without either variable (every index is then checked).
pub fn verified_dir() -> Option<PathBuf> {
    cache_home().map(|b| b.join("rotorfault").join("verified-indexes"))
}

/// The cache directory of the default database: `$XDG_CACHE_HOME/rotorfault/KEY`, or
/// `~/.cache/rotorfault/KEY`, where KEY is the crate version and the first 12 characters of
/// the git commit (`unknown` without one).
pub fn default_location() -> Result<PathBuf, DatabaseError> {
    let base = cache_home().ok_or(DatabaseError::NoCacheDirectory)?;
    let (version, commit) = crate::dataset::code_version();
    let key = format!(
        "{version}-{}",
        commit.map_or("unknown", |c| &c[..c.len().min(12)])
    );
    Ok(base.join("rotorfault").join(key))
}

/// The default signature database's run directory: built from [`DEFAULT_CAMPAIGN`] into
/// [`default_location`] on first use (the whole campaign on every core, then finalized),
/// calibrated on [`DEFAULT_HOLDOUT_CAMPAIGN`] when it has no calibration yet, and reused as it
/// is once finalized. `step` hears of the building and the calibrating before each starts.
pub fn default_database(step: &mut dyn FnMut(DefaultStep)) -> Result<PathBuf, DatabaseError> {
    let out = default_location()?;
    let c = embedded("sh60_signatures.toml", DEFAULT_CAMPAIGN)?;
    let layout = Layout::new(&out, &c.name);
    if !layout.success().exists() {
        step(DefaultStep::Building {
            cases: c.case_count(),
            dir: layout.root.clone(),
        });
        let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
        run_shard(&c, &layout, Shard::WHOLE, jobs, Existing::Force, &|_| {})?;
        finalize(&layout.root)?;
    }
    if !layout.root.join(CALIBRATION_FILE).exists() {
        let h = embedded("sh60_holdout.toml", DEFAULT_HOLDOUT_CAMPAIGN)?;
        step(DefaultStep::Calibrating {
            cases: h.case_count(),
        });
        let (ix, _) = load_index(&layout.root)?;
        let (outcomes, _) = evaluate(&h, &ix, Thresholds::table4(), &EvalOptions::default());
        if let Some(c) = calibrate(&outcomes) {
            write_calibration(&layout.root, &c, &h.name)?;
        }
    }
    Ok(layout.root)
}

/// An embedded campaign.
fn embedded(name: &str, text: &str) -> Result<Campaign, DatabaseError> {
    Ok(crate::campaign::parse_str(
        Path::new(&format!("<embedded {name}>")),
        text,
    )?)
}

/// The likelihood temperature of the database at `db`, None when it has not been calibrated
/// (no [`CALIBRATION_FILE`]). The file must hold a positive, finite `temperature`.
pub fn read_calibration(db: &Path) -> Result<Option<f64>, DatabaseError> {
    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct File {
        temperature: f64,
        holdout: Option<String>,
        records: Option<usize>,
    }
    let path = db.join(CALIBRATION_FILE);
    let text = match read_text(&path, FileKind::Toml) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(error) => return Err(DatabaseError::CalibrationRead { path, error }),
    };
    let f: File = toml::from_str(&text).map_err(|e| DatabaseError::CalibrationInvalid {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if !(f.temperature.is_finite() && f.temperature > 0.0) {
        return Err(DatabaseError::CalibrationInvalid {
            path,
            message: format!("temperature {} must be a positive number", f.temperature),
        });
    }
    Ok(Some(f.temperature))
}

/// Writes `calibration`, fitted on the hold-out campaign `holdout`, as the calibration of the
/// database at `db` (atomically).
pub fn write_calibration(
    db: &Path,
    calibration: &Calibration,
    holdout: &str,
) -> Result<(), DatabaseError> {
    let path = db.join(CALIBRATION_FILE);
    crate::atomic::write_atomic(&path, calibration.to_toml(holdout).as_bytes())
        .map_err(|error| DatabaseError::CalibrationWrite { path, error })
}

impl DatabaseError {
    /// Whether the error is the user's to fix, so that trying again cannot help: no cache
    /// directory, a dataset that is not one, a calibration file that is missing its rights,
    /// special or invalid; as opposed to building, finalizing or writing, which may succeed
    /// when tried again.
    pub fn is_permanent(&self) -> bool {
        match self {
            DatabaseError::NoCacheDirectory
            | DatabaseError::Campaign(_)
            | DatabaseError::Dataset(_)
            | DatabaseError::CalibrationInvalid { .. } => true,
            DatabaseError::CalibrationRead { error, .. } => is_permanent(error),
            DatabaseError::Build(_)
            | DatabaseError::Finalize(_)
            | DatabaseError::CalibrationWrite { .. } => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A calibration written is the one read back; none is None; a file with a temperature that
    /// is no temperature is refused, as the user's to mend.
    #[test]
    fn a_calibration_round_trips_and_a_bad_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read_calibration(dir.path()).unwrap().is_none());
        let c = Calibration {
            temperature: 0.57,
            records: 3,
            reliability: Vec::new(),
        };
        write_calibration(dir.path(), &c, "sh60_holdout").unwrap();
        assert_eq!(read_calibration(dir.path()).unwrap(), Some(0.57));
        for bad in ["temperature = -1\n", "temperature = nan\n", "holdout = 1\n"] {
            std::fs::write(dir.path().join(CALIBRATION_FILE), bad).unwrap();
            let e = read_calibration(dir.path()).unwrap_err();
            assert!(
                matches!(e, DatabaseError::CalibrationInvalid { .. }) && e.is_permanent(),
                "{bad}: {e}"
            );
        }
    }
}
