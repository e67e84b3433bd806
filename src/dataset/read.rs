//! Reading a dataset back into typed records (for diagnostics): every `cases` and `harmonics`
//! file of a run directory, checked against the documented schema on the way.

use std::path::{Path, PathBuf};

use crate::arrow::array::{Array, Float64Array, Int32Array, ListArray, RecordBatch, StringArray};

use super::io::{self, DatasetError};
use super::{Table, tables};
use crate::fault::KindSet;

/// The `cases` columns diagnostics use.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRecord {
    pub case_id: String,
    pub condition_id: String,
    pub fault_name: String,
    /// Parsed from the `fault_kind` column (`none`, a kind, or `a+b`).
    pub fault_kind: KindSet,
    /// The blades of the faults in order, as text: `"2,4"` (`""` for a baseline).
    pub fault_blades: String,
    pub severity: Option<f64>,
    pub severity_unit: Option<String>,
    pub speed_kt: Option<f64>,
    pub mu_input: Option<f64>,
    /// Gross weight of a propulsive trim, lb (None for a wind-tunnel trim).
    pub weight_lb: Option<f64>,
    /// Dissimilarity draw (rotor instance), None without dissimilarity.
    pub draw: Option<u32>,
    pub status: String,
    /// Why the case did not converge or failed (None when converged).
    pub message: Option<String>,
    /// Rotor preset or file as the campaign wrote it.
    pub rotor: String,
    /// Wind-tunnel thrust target CT/sigma (None for a propulsive trim).
    pub ct_over_sigma_target: Option<f64>,
    /// The campaign's flap input: harmonic, cosine and sine amplitudes, deg (None without).
    pub flap_harmonic: Option<u32>,
    pub flap_cos_deg: Option<f64>,
    pub flap_sin_deg: Option<f64>,
    /// Pressure altitude, ft (None when the campaign gave a density).
    pub altitude_ft: Option<f64>,
    /// Shaft angle of a wind-tunnel trim, deg.
    pub shaft_deg: Option<f64>,
    /// The model the case ran, as the `cases` columns name it: fuselage, trim mode, aero,
    /// inflow, coupling, absorber sets and modes per blade joined by spaces (cases of one
    /// condition at one speed share it).
    pub model: String,
}

/// One `harmonics` row.
#[derive(Clone, Debug, PartialEq)]
pub struct HarmonicRecord {
    pub case_id: String,
    pub source: String,
    pub component: String,
    pub blade: Option<u32>,
    pub harmonic: u32,
    pub cos: f64,
    pub sin: f64,
    pub unit: String,
}

/// The data directory of a run: `DIR/data` when it exists, else `DIR` itself (so both
/// `OUT/NAME` and `OUT/NAME/data` work).
pub fn data_dir(dir: &Path) -> PathBuf {
    let d = dir.join("data");
    if d.is_dir() { d } else { dir.to_path_buf() }
}

/// A column read through `get` ([`super::tables::strings`] and the like), its error naming
/// the file.
fn col<T>(
    get: fn(&RecordBatch, &str) -> Result<T, String>,
    b: &RecordBatch,
    name: &str,
    path: &Path,
) -> Result<T, DatasetError> {
    get(b, name).map_err(|message| DatasetError::Mismatch {
        path: path.to_path_buf(),
        message,
    })
}

/// `fault_blades` of row `i` as text, `"2,4"` (`""` for a baseline).
fn blade_list(a: &ListArray, i: usize) -> String {
    let v = a.value(i);
    v.as_any()
        .downcast_ref::<Int32Array>()
        .map(|b| {
            b.iter()
                .flatten()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(",")
        })
        .unwrap_or_default()
}

/// Row `i` of a signed count or index column (`name`) as the unsigned number it is (None when
/// null); a negative value is the file's error.
fn unsigned(
    a: &Int32Array,
    i: usize,
    name: &str,
    path: &Path,
) -> Result<Option<u32>, DatasetError> {
    if a.is_null(i) {
        return Ok(None);
    }
    u32::try_from(a.value(i))
        .map(Some)
        .map_err(|_| DatasetError::Mismatch {
            path: path.to_path_buf(),
            message: format!("row {i}: {name} {} is negative", a.value(i)),
        })
}

fn opt_str(a: &StringArray, i: usize) -> Option<String> {
    (!a.is_null(i)).then(|| a.value(i).to_string())
}

fn opt_f64(a: &Float64Array, i: usize) -> Option<f64> {
    (!a.is_null(i)).then(|| a.value(i))
}

fn files(dir: &Path, t: Table) -> Result<Vec<PathBuf>, DatasetError> {
    let files = io::table_files(&data_dir(dir).join(t.name()))?;
    if files.is_empty() {
        return Err(DatasetError::Mismatch {
            path: data_dir(dir).join(t.name()),
            message: format!("no {} files: is this a rotorfault dataset?", t.name()),
        });
    }
    Ok(files)
}

/// A fingerprint of the dataset at `dir`: the names, sizes and modification times of its
/// `cases` and `harmonics` files, so that anything derived from them (a signature index) can
/// tell whether it is still current. Reads no file contents.
pub fn fingerprint(dir: &Path) -> Result<u64, DatasetError> {
    let mut h = crate::hash::Fnv64::new();
    for t in [Table::Cases, Table::Harmonics] {
        for p in files(dir, t)? {
            let m = std::fs::metadata(&p).map_err(|e| DatasetError::io(&p, e))?;
            let mtime = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            h.field(t.name())
                .field(&p.file_name().unwrap_or_default().to_string_lossy())
                .field(&m.len().to_string())
                .field(&mtime.to_string());
        }
    }
    Ok(h.finish())
}

/// The `cases` columns [`cases`] reads.
const CASE_COLUMNS: [&str; 28] = [
    "case_id",
    "case_index",
    "condition_id",
    "fault_name",
    "fault_kind",
    "fault_blades",
    "severity_unit",
    "status",
    "severity",
    "speed_kt",
    "mu_input",
    "weight_lb",
    "draw",
    "message",
    "rotor",
    "ct_over_sigma_target",
    "flap_harmonic",
    "flap_cos_deg",
    "flap_sin_deg",
    "altitude_ft",
    "shaft_deg",
    "fuselage",
    "trim_mode",
    "aero",
    "inflow",
    "coupling",
    "absorber_sets",
    "modes",
];

/// Every case of the dataset at `dir`, in plan order (`case_index`), whatever the layout of
/// its files (chunked or compacted).
pub fn cases(dir: &Path) -> Result<Vec<CaseRecord>, DatasetError> {
    let mut out = Vec::new();
    let mut order = Vec::new();
    for p in files(dir, Table::Cases)? {
        for b in io::read_columns(&p, Table::Cases, Some(&CASE_COLUMNS))? {
            let s = |n| col(tables::strings, &b, n, &p);
            let f = |n| col(tables::float64s, &b, n, &p);
            let i32s = |n| col(tables::int32s, &b, n, &p);
            let (id, cond, name, kind, unit, status) = (
                s("case_id")?,
                s("condition_id")?,
                s("fault_name")?,
                s("fault_kind")?,
                s("severity_unit")?,
                s("status")?,
            );
            let blades = b
                .column_by_name("fault_blades")
                .and_then(|c| c.as_any().downcast_ref::<ListArray>())
                .ok_or_else(|| DatasetError::Mismatch {
                    path: p.clone(),
                    message: "column fault_blades is missing or not a list".into(),
                })?;
            let (sev, kt, mu) = (f("severity")?, f("speed_kt")?, f("mu_input")?);
            let weight = f("weight_lb")?;
            let draw = i32s("draw")?;
            let (message, rotor) = (s("message")?, s("rotor")?);
            let (ct, fc, fs) = (
                f("ct_over_sigma_target")?,
                f("flap_cos_deg")?,
                f("flap_sin_deg")?,
            );
            let fh = i32s("flap_harmonic")?;
            let (alt, shaft) = (f("altitude_ft")?, f("shaft_deg")?);
            let model = [
                s("fuselage")?,
                s("trim_mode")?,
                s("aero")?,
                s("inflow")?,
                s("coupling")?,
            ];
            let (absorbers, modes) = (i32s("absorber_sets")?, i32s("modes")?);
            let index = col(tables::int64s, &b, "case_index", &p)?;
            for i in 0..b.num_rows() {
                order.push(index.value(i));
                out.push(CaseRecord {
                    case_id: id.value(i).to_string(),
                    condition_id: cond.value(i).to_string(),
                    fault_name: name.value(i).to_string(),
                    fault_kind: kind.value(i).parse().map_err(|e| DatasetError::Mismatch {
                        path: p.clone(),
                        message: format!("row {i}: fault_kind: {e}"),
                    })?,
                    fault_blades: blade_list(blades, i),
                    severity: opt_f64(&sev, i),
                    severity_unit: opt_str(&unit, i),
                    speed_kt: opt_f64(&kt, i),
                    mu_input: opt_f64(&mu, i),
                    weight_lb: opt_f64(&weight, i),
                    draw: unsigned(&draw, i, "draw", &p)?,
                    status: status.value(i).to_string(),
                    message: opt_str(&message, i),
                    rotor: rotor.value(i).to_string(),
                    ct_over_sigma_target: opt_f64(&ct, i),
                    flap_harmonic: unsigned(&fh, i, "flap_harmonic", &p)?,
                    flap_cos_deg: opt_f64(&fc, i),
                    flap_sin_deg: opt_f64(&fs, i),
                    altitude_ft: opt_f64(&alt, i),
                    shaft_deg: opt_f64(&shaft, i),
                    model: format!(
                        "{} {} {} {} {} {} absorber set(s) {} modes",
                        model[0].value(i),
                        model[1].value(i),
                        model[2].value(i),
                        model[3].value(i),
                        model[4].value(i),
                        absorbers.value(i),
                        modes.value(i)
                    ),
                });
            }
        }
    }
    let mut both: Vec<(i64, CaseRecord)> = order.into_iter().zip(out).collect();
    both.sort_by_key(|(i, _)| *i);
    Ok(both.into_iter().map(|(_, c)| c).collect())
}

/// Every harmonic row of the dataset at `dir`.
pub fn harmonics(dir: &Path) -> Result<Vec<HarmonicRecord>, DatasetError> {
    harmonics_where(dir, |_, _, _| true)
}

/// The harmonic rows for which `keep(source, harmonic, unit)` holds; the others are skipped
/// before anything is allocated for them (a diagnosis needs a few rows of each case).
pub fn harmonics_where(
    dir: &Path,
    keep: impl Fn(&str, u32, &str) -> bool,
) -> Result<Vec<HarmonicRecord>, DatasetError> {
    let mut out = Vec::new();
    for p in files(dir, Table::Harmonics)? {
        for b in io::read(&p, Table::Harmonics)? {
            let s = |n| col(tables::strings, &b, n, &p);
            let f = |n| col(tables::float64s, &b, n, &p);
            let (id, source, comp, unit) =
                (s("case_id")?, s("source")?, s("component")?, s("unit")?);
            let blade = col(tables::int32s, &b, "blade", &p)?;
            let n = col(tables::int32s, &b, "harmonic", &p)?;
            let (c, sn) = (f("cos")?, f("sin")?);
            for i in 0..b.num_rows() {
                let Some(h) = unsigned(&n, i, "harmonic", &p)? else {
                    return Err(DatasetError::Mismatch {
                        path: p.clone(),
                        message: format!("row {i}: harmonic is null"),
                    });
                };
                if !keep(source.value(i), h, unit.value(i)) {
                    continue;
                }
                out.push(HarmonicRecord {
                    case_id: id.value(i).to_string(),
                    source: source.value(i).to_string(),
                    component: comp.value(i).to_string(),
                    blade: unsigned(&blade, i, "blade", &p)?,
                    harmonic: h,
                    cos: c.value(i),
                    sin: sn.value(i),
                    unit: unit.value(i).to_string(),
                });
            }
        }
    }
    Ok(out)
}

/// Where a dataset came from, as its files say: the footer of its first `cases` file, its
/// `_SUCCESS` marker and its files' times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Provenance {
    pub campaign_name: Option<String>,
    pub campaign_hash: Option<String>,
    /// The campaign file's full text, as the run read it.
    pub campaign_text: Option<String>,
    pub plan_cases: Option<usize>,
    pub shard_count: Option<usize>,
    pub crate_version: Option<String>,
    pub git_commit: Option<String>,
    pub conventions: Option<String>,
    /// `finalize` checked every file and wrote `_SUCCESS`.
    pub finalized: bool,
    /// The newest data file's modification time, seconds since 1970 (UTC).
    pub written_unix_s: Option<u64>,
    /// Data files of the `cases` and `harmonics` tables.
    pub files: usize,
}

/// The [`Provenance`] of the dataset at `dir` (its run directory or its `data/`).
pub fn provenance(dir: &Path) -> Result<Provenance, DatasetError> {
    use super::io::keys;
    let cases = files(dir, Table::Cases)?;
    let harmonics = files(dir, Table::Harmonics)?;
    let first = io::facts(&cases[0], Table::Cases)?;
    let text = |k: &str| first.get(k).map(str::to_string);
    let number = |k: &str| first.get(k).and_then(|v| v.parse().ok());
    let mut newest = None;
    for p in cases.iter().chain(&harmonics) {
        let m = std::fs::metadata(p).map_err(|e| DatasetError::io(p, e))?;
        let t = m
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_secs());
        newest = newest.max(t);
    }
    Ok(Provenance {
        campaign_name: text(keys::CAMPAIGN_NAME),
        campaign_hash: text(keys::CAMPAIGN_HASH),
        campaign_text: io::campaign_text(&cases[0])?,
        plan_cases: number(keys::PLAN_CASES),
        shard_count: number(keys::SHARD_COUNT),
        crate_version: text(keys::CRATE_VERSION),
        git_commit: text(keys::GIT_COMMIT).filter(|c| !c.is_empty()),
        conventions: text(keys::CONVENTIONS),
        finalized: super::is_complete(dir),
        written_unix_s: newest,
        files: cases.len() + harmonics.len(),
    })
}
