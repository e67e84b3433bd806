//! The tables [`super::finalize`] derives from `cases` and `harmonics`, for users who want a
//! change from the baseline or a feature matrix rather than a self-join and a pivot:
//!
//! - `deltas` (long): each faulted case's harmonics minus its baseline's, per source,
//!   component, blade, harmonic and unit: the vector difference (cos, sin), its magnitude and
//!   phase. The baseline is the case of the same `condition_id` with fault kind `none` (the
//!   lowest `case_index` if a campaign has several); a faulted case without a converged
//!   baseline has no rows, and neither has a quantity the baseline lacks.
//! - `features` (wide): one row per case in plan order (`case_index`), the case's labels and
//!   regime, then one column per quantity, harmonic and part, named
//!   `SOURCE_COMPONENT[_bBLADE]_Np_PART_UNIT` (`hub_fz_4p_mag_lb`, `tip_flap_b2_1p_phase_deg`;
//!   harmonic 0 has one column, the mean, `hub_fz_0p_lb`), with the unit and the quantity's
//!   coordinates in the field's metadata. A case without harmonics (not converged) has nulls.
//!
//! Pure: record batches in, record batches out; no file is read or written here.

use std::collections::HashMap;
use std::sync::Arc;

use crate::arrow::array::{
    Array, ArrayRef, Float64Array, Float64Builder, Int32Array, Int32Builder, RecordBatch,
    StringArray, StringBuilder, StringDictionaryBuilder,
};
use crate::arrow::compute::{concat_batches, sort_to_indices, take_record_batch};
use crate::arrow::datatypes::Int32Type;
use crate::arrow::datatypes::{DataType, Field, Schema, SchemaRef};

use super::Table;
use super::tables::{self, ColumnDoc, Kind, field_metadata, float64s, int32s, strings};

/// A derived table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derived {
    Deltas,
    Features,
}

impl Derived {
    pub const ALL: [Derived; 2] = [Derived::Deltas, Derived::Features];
    pub fn name(self) -> &'static str {
        match self {
            Derived::Deltas => "deltas",
            Derived::Features => "features",
        }
    }
    /// The table's one file in `data/NAME/`.
    pub const FILE: &'static str = "part-00000.parquet";
}

/// Why the tables could not be derived (the input is not what finalize checked).
#[derive(Debug, thiserror::Error)]
pub enum DeriveError {
    #[error("cases table: {0}")]
    Cases(String),
    #[error("harmonics table: {0}")]
    Harmonics(String),
    #[error("{0}")]
    Arrow(#[from] crate::arrow::error::ArrowError),
}

const fn doc(
    name: &'static str,
    kind: Kind,
    nullable: bool,
    unit: &'static str,
    meaning: &'static str,
) -> ColumnDoc {
    ColumnDoc {
        name,
        kind,
        nullable,
        unit,
        meaning,
    }
}

/// Columns of the `deltas` table (`schemas/deltas.md`, checked by a test).
pub const DELTAS: &[ColumnDoc] = &[
    doc(
        "case_id",
        Kind::Utf8,
        false,
        "",
        "the faulted case (joins cases.case_id)",
    ),
    doc(
        "baseline_case_id",
        Kind::Utf8,
        false,
        "",
        "its baseline: same condition_id, fault kind none",
    ),
    doc(
        "fault_name",
        Kind::Dict,
        false,
        "",
        "the campaign's name for the fault entry",
    ),
    doc("fault_kind", Kind::Dict, false, "", "as cases.fault_kind"),
    doc("fault_blade", Kind::Int32, true, "", "as cases.fault_blade"),
    doc(
        "severity",
        Kind::Float64,
        true,
        "severity_unit",
        "as cases.severity",
    ),
    doc("source", Kind::Dict, false, "", "as harmonics.source"),
    doc("component", Kind::Dict, false, "", "as harmonics.component"),
    doc("blade", Kind::Int32, true, "", "as harmonics.blade"),
    doc(
        "harmonic",
        Kind::Int32,
        false,
        "1/rev",
        "as harmonics.harmonic",
    ),
    doc(
        "cos",
        Kind::Float64,
        false,
        "unit",
        "faulted cos minus baseline cos",
    ),
    doc(
        "sin",
        Kind::Float64,
        false,
        "unit",
        "faulted sin minus baseline sin",
    ),
    doc(
        "magnitude",
        Kind::Float64,
        false,
        "unit",
        "hypot(cos, sin): the size of the vector change",
    ),
    doc(
        "phase_deg",
        Kind::Float64,
        false,
        "deg",
        "atan2(sin, cos) in (-180, 180]: the change's phase",
    ),
    doc(
        "unit",
        Kind::Dict,
        false,
        "",
        "unit of cos, sin and magnitude (as harmonics.unit)",
    ),
];

/// The `cases` columns the `features` table starts with (then `baseline_case_id` after
/// `condition_id`), in this order.
pub const FEATURE_LABELS: &[&str] = &[
    "case_id",
    "case_index",
    "condition_id",
    "fault_name",
    "fault_kind",
    "fault_blade",
    "fault_blades",
    "fault_count",
    "severity",
    "severity_unit",
    "draw",
    "rotor",
    "speed_kt",
    "mu",
    "weight_lb",
    "ct_over_sigma",
    "altitude_ft",
    "density_kg_m3",
    "status",
];

/// One quantity: source, component, blade, harmonic, unit (station rows have two units per
/// harmonic, velocity and acceleration, so the unit is part of the key).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Key {
    rank: u8,
    source: String,
    component: String,
    blade: Option<i32>,
    unit: String,
    harmonic: i32,
}

/// The order of sources in the `features` table; others follow, alphabetically.
fn source_rank(s: &str) -> u8 {
    match s {
        "hub" => 0,
        "tip" => 1,
        "pitch_link" => 2,
        "track" => 3,
        "station" => 4,
        _ => 5,
    }
}

/// A name's text as a column-name part: lower-case letters, digits and `_` (`lb-in` -> `lb_in`,
/// `in/s` -> `in_s`).
fn ident(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

impl Key {
    fn prefix(&self) -> String {
        let blade = self.blade.map(|b| format!("_b{b}")).unwrap_or_default();
        format!(
            "{}_{}{blade}_{}p",
            ident(&self.source),
            ident(&self.component),
            self.harmonic
        )
    }
    /// The feature columns of this quantity: (name, part, unit). `shared`: another quantity
    /// has this one's prefix in another unit (station velocity and acceleration), so the phase
    /// column names the unit too.
    fn columns(&self, shared: bool) -> Vec<(String, &'static str, String)> {
        let (p, u) = (self.prefix(), ident(&self.unit));
        let phase = if shared {
            format!("{p}_phase_deg_{u}")
        } else {
            format!("{p}_phase_deg")
        };
        if self.harmonic == 0 {
            return vec![(format!("{p}_{u}"), "mean", self.unit.clone())];
        }
        vec![
            (format!("{p}_cos_{u}"), "cos", self.unit.clone()),
            (format!("{p}_sin_{u}"), "sin", self.unit.clone()),
            (format!("{p}_mag_{u}"), "magnitude", self.unit.clone()),
            (phase, "phase_deg", "deg".to_string()),
        ]
    }
}

/// A harmonic's four values as the harmonics table holds them.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Value {
    cos: f64,
    sin: f64,
    magnitude: f64,
    phase_deg: f64,
}

/// Collects the harmonics of a dataset's cases, then writes the derived tables.
pub struct Builder {
    /// The cases' label columns, sorted by `case_index`.
    labels: RecordBatch,
    row_of: HashMap<String, usize>,
    /// Row of each row's baseline.
    baseline: Vec<Option<usize>>,
    keys: HashMap<Key, u32>,
    values: Vec<(u32, u32, Value)>,
}

impl Builder {
    /// The cases, every column of [`FEATURE_LABELS`] in each batch (any order of rows).
    pub fn new(cases: &[RecordBatch]) -> Result<Self, DeriveError> {
        let err = DeriveError::Cases;
        let mut projected = Vec::with_capacity(cases.len());
        for b in cases {
            let idx = FEATURE_LABELS
                .iter()
                .map(|n| b.schema().index_of(n).map_err(|e| err(e.to_string())))
                .collect::<Result<Vec<_>, _>>()?;
            projected.push(b.project(&idx)?);
        }
        let schema = match projected.first() {
            Some(b) => b.schema(),
            None => return Err(err("no rows".into())),
        };
        let all = concat_batches(&schema, &projected)?;
        let order = sort_to_indices(all.column(1))?;
        let labels = take_record_batch(&all, &order)?;
        let ids = strings(&labels, "case_id").map_err(err)?;
        let conditions = strings(&labels, "condition_id").map_err(err)?;
        let kinds = strings(&labels, "fault_kind").map_err(err)?;
        let mut row_of = HashMap::with_capacity(labels.num_rows());
        let mut base_of: HashMap<&str, usize> = HashMap::new();
        for i in 0..labels.num_rows() {
            if row_of.insert(ids.value(i).to_string(), i).is_some() {
                return Err(err(format!("case {} appears twice", ids.value(i))));
            }
            // Rows are in case_index order, so the first baseline of a condition is kept.
            if kinds.value(i) == "none" {
                base_of.entry(conditions.value(i)).or_insert(i);
            }
        }
        let baseline = (0..labels.num_rows())
            .map(|i| {
                (kinds.value(i) != "none")
                    .then(|| base_of.get(conditions.value(i)).copied())
                    .flatten()
            })
            .collect();
        Ok(Builder {
            labels,
            row_of,
            baseline,
            keys: HashMap::new(),
            values: Vec::new(),
        })
    }

    /// Adds one batch of the harmonics table.
    pub fn add_harmonics(&mut self, b: &RecordBatch) -> Result<(), DeriveError> {
        let err = DeriveError::Harmonics;
        let ids = strings(b, "case_id").map_err(err)?;
        let source = strings(b, "source").map_err(err)?;
        let component = strings(b, "component").map_err(err)?;
        let blade = int32s(b, "blade").map_err(err)?;
        let harmonic = int32s(b, "harmonic").map_err(err)?;
        let unit = strings(b, "unit").map_err(err)?;
        let [cos, sin, magnitude, phase] =
            ["cos", "sin", "magnitude", "phase_deg"].map(|n| float64s(b, n).map_err(err));
        let (cos, sin, magnitude, phase) = (cos?, sin?, magnitude?, phase?);
        self.values.reserve(b.num_rows());
        for i in 0..b.num_rows() {
            let Some(&row) = self.row_of.get(ids.value(i)) else {
                return Err(err(format!(
                    "rows of case {}, which the cases table does not hold",
                    ids.value(i)
                )));
            };
            let key = Key {
                rank: source_rank(source.value(i)),
                source: source.value(i).to_string(),
                component: component.value(i).to_string(),
                blade: (!blade.is_null(i)).then(|| blade.value(i)),
                unit: unit.value(i).to_string(),
                harmonic: harmonic.value(i),
            };
            let n = self.keys.len() as u32;
            let k = *self.keys.entry(key).or_insert(n);
            let v = Value {
                cos: cos.value(i),
                sin: sin.value(i),
                magnitude: magnitude.value(i),
                phase_deg: phase.value(i),
            };
            self.values.push((row as u32, k, v));
        }
        Ok(())
    }

    /// Sorts the quantities into table order and lays the values out densely: the builder's
    /// end, and the tables' start.
    pub fn finish(self) -> Result<Derivation, DeriveError> {
        let mut keys: Vec<(Key, u32)> = self.keys.iter().map(|(k, &i)| (k.clone(), i)).collect();
        keys.sort();
        let mut slot = vec![0u32; keys.len()];
        for (pos, (_, id)) in keys.iter().enumerate() {
            slot[*id as usize] = pos as u32;
        }
        let nk = keys.len();
        let mut m = vec![None; self.labels.num_rows() * nk];
        for &(row, k, v) in &self.values {
            let at = row as usize * nk + slot[k as usize] as usize;
            if m[at].is_some() {
                let key = &keys[slot[k as usize] as usize].0;
                return Err(DeriveError::Harmonics(format!(
                    "case {} has two rows of {} {} blade {:?} harmonic {} ({})",
                    case_id(&self.labels, row as usize),
                    key.source,
                    key.component,
                    key.blade,
                    key.harmonic,
                    key.unit
                )));
            }
            m[at] = Some(v);
        }
        Ok(Derivation {
            labels: self.labels,
            baseline: self.baseline,
            keys: keys.into_iter().map(|(k, _)| k).collect(),
            m,
        })
    }
}

fn case_id(labels: &RecordBatch, row: usize) -> String {
    strings(labels, "case_id")
        .map(|a| a.value(row).to_string())
        .unwrap_or_default()
}

/// The collected harmonics, from which the tables are written.
pub struct Derivation {
    labels: RecordBatch,
    baseline: Vec<Option<usize>>,
    /// The quantities in table order.
    keys: Vec<Key>,
    /// Row-major, one slot per case and quantity.
    m: Vec<Option<Value>>,
}

/// A delta row: faulted case, its baseline, quantity, and the change (cos, sin).
type DeltaRow = (usize, usize, usize, f64, f64);

/// The column of `rows` that `g` reads from each.
fn str_col<'s>(rows: &[DeltaRow], g: impl Fn(&DeltaRow) -> &'s str) -> ArrayRef {
    let mut b = StringBuilder::with_capacity(rows.len(), rows.len() * 8);
    rows.iter().for_each(|r| b.append_value(g(r)));
    Arc::new(b.finish())
}

/// A dictionary-encoded column ([`Kind::Dict`]) of `rows`.
fn dict_col<'s>(rows: &[DeltaRow], g: impl Fn(&DeltaRow) -> &'s str) -> ArrayRef {
    let mut b = StringDictionaryBuilder::<Int32Type>::new();
    rows.iter().for_each(|r| b.append_value(g(r)));
    Arc::new(b.finish())
}

fn i32_col(rows: &[DeltaRow], g: impl Fn(&DeltaRow) -> Option<i32>) -> ArrayRef {
    let mut b = Int32Builder::with_capacity(rows.len());
    rows.iter().for_each(|r| b.append_option(g(r)));
    Arc::new(b.finish())
}

fn f64_col(rows: &[DeltaRow], g: impl Fn(&DeltaRow) -> Option<f64>) -> ArrayRef {
    let mut b = Float64Builder::with_capacity(rows.len());
    rows.iter().for_each(|r| b.append_option(g(r)));
    Arc::new(b.finish())
}

/// The `deltas` table's batches, built as they are read (the whole table is never in memory).
pub struct Deltas<'a> {
    d: &'a Derivation,
    batch_rows: usize,
    schema: SchemaRef,
    ids: StringArray,
    names: StringArray,
    kinds: StringArray,
    blades: Int32Array,
    severity: Float64Array,
    /// The next (faulted case, quantity) to look at.
    at: (usize, usize),
}

impl Deltas<'_> {
    fn batch(&self, rows: &[DeltaRow]) -> Result<RecordBatch, DeriveError> {
        let keys = &self.d.keys;
        let cols: Vec<ArrayRef> = vec![
            str_col(rows, |r| self.ids.value(r.0)),
            str_col(rows, |r| self.ids.value(r.1)),
            dict_col(rows, |r| self.names.value(r.0)),
            dict_col(rows, |r| self.kinds.value(r.0)),
            i32_col(rows, |r| {
                (!self.blades.is_null(r.0)).then(|| self.blades.value(r.0))
            }),
            f64_col(rows, |r| {
                (!self.severity.is_null(r.0)).then(|| self.severity.value(r.0))
            }),
            dict_col(rows, |r| keys[r.2].source.as_str()),
            dict_col(rows, |r| keys[r.2].component.as_str()),
            i32_col(rows, |r| keys[r.2].blade),
            i32_col(rows, |r| Some(keys[r.2].harmonic)),
            f64_col(rows, |r| Some(r.3)),
            f64_col(rows, |r| Some(r.4)),
            f64_col(rows, |r| Some(r.3.hypot(r.4))),
            f64_col(rows, |r| {
                Some(crate::units::wrap_deg(r.4.atan2(r.3).to_degrees()))
            }),
            dict_col(rows, |r| keys[r.2].unit.as_str()),
        ];
        Ok(RecordBatch::try_new(self.schema.clone(), cols)?)
    }
}

impl Iterator for Deltas<'_> {
    type Item = Result<RecordBatch, DeriveError>;
    fn next(&mut self) -> Option<Self::Item> {
        let (nk, m) = (self.d.keys.len(), &self.d.m);
        let mut rows = Vec::with_capacity(self.batch_rows.min(1 << 16));
        let (mut r, mut k) = self.at;
        while r < self.d.baseline.len() && rows.len() < self.batch_rows {
            if let Some(b) = self.d.baseline[r] {
                while k < nk && rows.len() < self.batch_rows {
                    if let (Some(x), Some(y)) = (m[r * nk + k], m[b * nk + k]) {
                        rows.push((r, b, k, x.cos - y.cos, x.sin - y.sin));
                    }
                    k += 1;
                }
                if k < nk {
                    break;
                }
            }
            (r, k) = (r + 1, 0);
        }
        self.at = (r, k);
        (!rows.is_empty()).then(|| self.batch(&rows))
    }
}

impl Derivation {
    /// The `deltas` table: faulted cases in plan order, each quantity in table order, in
    /// batches of at most `batch_rows` rows (none when no faulted case has a baseline).
    pub fn deltas(&self, batch_rows: usize) -> Result<Deltas<'_>, DeriveError> {
        let l = &self.labels;
        let err = DeriveError::Cases;
        Ok(Deltas {
            d: self,
            batch_rows: batch_rows.max(1),
            schema: tables::schema_of(DELTAS),
            ids: strings(l, "case_id").map_err(err)?,
            names: strings(l, "fault_name").map_err(err)?,
            kinds: strings(l, "fault_kind").map_err(err)?,
            blades: int32s(l, "fault_blade").map_err(err)?,
            severity: float64s(l, "severity").map_err(err)?,
            at: (0, 0),
        })
    }

    /// The `features` table: one batch, a row per case in plan order.
    pub fn features(&self) -> Result<RecordBatch, DeriveError> {
        let (keys, m) = (&self.keys, &self.m);
        let nk = keys.len();
        let n = self.labels.num_rows();
        let case_docs = tables::columns(Table::Cases);
        let label_meta = |name: &str| {
            case_docs
                .iter()
                .find(|c| c.name == name)
                .map(|c| field_metadata(c.unit, c.meaning))
                .unwrap_or_default()
        };
        let mut fields: Vec<Field> = Vec::new();
        let mut arrays: Vec<ArrayRef> = Vec::new();
        let ids = strings(&self.labels, "case_id").map_err(DeriveError::Cases)?;
        for (i, f) in self.labels.schema().fields().iter().enumerate() {
            fields.push(f.as_ref().clone().with_metadata(label_meta(f.name())));
            arrays.push(self.labels.column(i).clone());
            if f.name() == "condition_id" {
                let b: StringArray = self
                    .baseline
                    .iter()
                    .map(|b| b.map(|b| ids.value(b)))
                    .collect();
                fields.push(
                    Field::new("baseline_case_id", DataType::Utf8, true).with_metadata(
                        field_metadata("", "the baseline of a faulted case: same condition_id, fault kind none (null for a baseline, and for a faulted case whose condition has none)"),
                    ),
                );
                arrays.push(Arc::new(b));
            }
        }
        let mut prefixes: HashMap<String, usize> = HashMap::new();
        for key in keys {
            *prefixes.entry(key.prefix()).or_default() += 1;
        }
        let mut seen = std::collections::HashSet::new();
        for (k, key) in keys.iter().enumerate() {
            for (name, part, unit) in key.columns(prefixes[&key.prefix()] > 1) {
                if !seen.insert(name.clone()) || self.labels.schema().index_of(&name).is_ok() {
                    return Err(DeriveError::Harmonics(format!(
                        "two quantities make the feature column {name} (component names that differ only in case or punctuation?); `finalize --no-derived` finalizes without the derived tables"
                    )));
                }
                let values: Float64Array = (0..n)
                    .map(|r| {
                        m[r * nk + k].map(|v| match part {
                            "sin" => v.sin,
                            "magnitude" => v.magnitude,
                            "phase_deg" => v.phase_deg,
                            _ => v.cos,
                        })
                    })
                    .collect();
                let md: HashMap<String, String> = [
                    ("unit", unit),
                    ("source", key.source.clone()),
                    ("component", key.component.clone()),
                    (
                        "blade",
                        key.blade.map(|b| b.to_string()).unwrap_or_default(),
                    ),
                    ("harmonic", key.harmonic.to_string()),
                    ("part", part.to_string()),
                    ("quantity_unit", key.unit.clone()),
                ]
                .into_iter()
                .map(|(a, b)| (a.to_string(), b))
                .collect();
                fields.push(Field::new(name, DataType::Float64, true).with_metadata(md));
                arrays.push(Arc::new(values));
            }
        }
        Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?)
    }

    /// Cases in the table.
    pub fn cases(&self) -> usize {
        self.labels.num_rows()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arrow::array::{Int64Array, new_null_array};

    /// (case_id, case_index, condition_id, fault_kind, fault_blade, severity, status)
    type CaseSpec<'a> = (
        &'a str,
        u64,
        &'a str,
        &'a str,
        Option<u32>,
        Option<f64>,
        &'a str,
    );

    /// A cases batch with the label columns (nulls where the test does not care).
    fn cases(rows: &[CaseSpec]) -> RecordBatch {
        let schema = tables::schema(Table::Cases);
        let mut fields = Vec::new();
        let mut arrays: Vec<ArrayRef> = Vec::new();
        for name in FEATURE_LABELS {
            let f = schema.field_with_name(name).unwrap();
            let strings = |g: &dyn Fn(&CaseSpec) -> String| -> ArrayRef {
                let a: StringArray = rows.iter().map(|r| Some(g(r))).collect();
                crate::arrow::compute::cast(&a, f.data_type()).unwrap()
            };
            let a: ArrayRef = match *name {
                "case_id" => strings(&|r| r.0.to_string()),
                "case_index" => Arc::new(
                    rows.iter()
                        .map(|r| r.1)
                        .map(|i| i as i64)
                        .collect::<Int64Array>(),
                ),
                "condition_id" => strings(&|r| r.2.to_string()),
                "fault_kind" => strings(&|r| r.3.to_string()),
                "fault_name" => strings(&|r| format!("{}_entry", r.3)),
                "fault_blade" => Arc::new(
                    rows.iter()
                        .map(|r| r.4.map(|b| b as i32))
                        .collect::<Int32Array>(),
                ),
                "severity" => Arc::new(rows.iter().map(|r| r.5).collect::<Float64Array>()),
                "status" => strings(&|r| r.6.to_string()),
                _ => new_null_array(f.data_type(), rows.len()),
            };
            fields.push(Field::new(*name, f.data_type().clone(), true));
            arrays.push(a);
        }
        RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).unwrap()
    }

    /// (case_id, source, component, blade, harmonic, unit, cos, sin)
    type HarmSpec = (
        &'static str,
        &'static str,
        &'static str,
        Option<i32>,
        i32,
        &'static str,
        f64,
        f64,
    );

    fn harmonics(rows: &[HarmSpec]) -> RecordBatch {
        let schema = tables::schema(Table::Harmonics);
        let s = |g: fn(&HarmSpec) -> &'static str, name: &str| -> ArrayRef {
            let a: StringArray = rows.iter().map(|r| Some(g(r))).collect();
            let t = schema.field_with_name(name).unwrap().data_type();
            crate::arrow::compute::cast(&a, t).unwrap()
        };
        let f = |g: fn(&HarmSpec) -> f64| -> ArrayRef {
            Arc::new(rows.iter().map(|r| Some(g(r))).collect::<Float64Array>())
        };
        let cols: Vec<ArrayRef> = vec![
            s(|r| r.0, "case_id"),
            s(|r| r.1, "source"),
            s(|r| r.2, "component"),
            Arc::new(rows.iter().map(|r| r.3).collect::<Int32Array>()),
            Arc::new(rows.iter().map(|r| Some(r.4)).collect::<Int32Array>()),
            f(|r| r.6),
            f(|r| r.7),
            f(|r| r.6.hypot(r.7)),
            f(|r| r.7.atan2(r.6).to_degrees()),
            s(|r| r.5, "unit"),
        ];
        RecordBatch::try_new(schema, cols).unwrap()
    }

    fn strings(b: &RecordBatch, name: &str) -> Vec<Option<String>> {
        let a = tables::strings(b, name).unwrap();
        (0..a.len())
            .map(|i| (!a.is_null(i)).then(|| a.value(i).to_string()))
            .collect()
    }

    fn floats(b: &RecordBatch, name: &str) -> Vec<Option<f64>> {
        let a = tables::float64s(b, name).unwrap();
        (0..a.len())
            .map(|i| (!a.is_null(i)).then(|| a.value(i)))
            .collect()
    }

    /// Two conditions; in the second the baseline comes after a faulted case in the file and
    /// a second baseline follows (the first by case_index is used); a faulted case of a third
    /// condition has no baseline; one case failed (no harmonics).
    fn builder() -> Builder {
        let c = cases(&[
            ("f2", 3, "B", "tab", Some(2), Some(0.01), "converged"),
            ("b1", 0, "A", "none", None, None, "converged"),
            ("f1", 1, "A", "pitch_link", Some(1), Some(-1.0), "converged"),
            ("b2", 2, "B", "none", None, None, "converged"),
            ("b2x", 5, "B", "none", None, None, "converged"),
            ("orphan", 4, "C", "tab", Some(1), Some(0.02), "converged"),
            ("dead", 6, "A", "moisture", Some(3), Some(2.0), "failed"),
        ]);
        let mut b = Builder::new(&[c.slice(0, 3), c.slice(3, 4)]).unwrap();
        let h = harmonics(&[
            ("b1", "hub", "fz", None, 1, "lb", 1.0, 2.0),
            ("b1", "hub", "fz", None, 0, "lb", 100.0, 0.0),
            ("b1", "station", "pilot", None, 1, "in/s", 0.5, 0.0),
            ("b1", "station", "pilot", None, 1, "g", 0.0, 0.1),
            ("f1", "hub", "fz", None, 1, "lb", 4.0, -2.0),
            ("f1", "hub", "fz", None, 0, "lb", 90.0, 0.0),
            ("f1", "station", "pilot", None, 1, "in/s", 0.5, 0.25),
            ("f1", "station", "pilot", None, 1, "g", 0.0, 0.3),
            // Only the faulted case has this one: no delta row.
            ("f1", "tip", "flap", Some(1), 1, "in", 3.0, 0.0),
        ]);
        b.add_harmonics(&h).unwrap();
        let h = harmonics(&[
            ("b2", "hub", "fz", None, 1, "lb", 0.0, 1.0),
            ("b2x", "hub", "fz", None, 1, "lb", 50.0, 50.0),
            ("f2", "hub", "fz", None, 1, "lb", 0.0, -1.0),
            ("orphan", "hub", "fz", None, 1, "lb", 7.0, 7.0),
        ]);
        b.add_harmonics(&h).unwrap();
        b
    }

    #[test]
    fn deltas_are_the_vector_change_from_the_conditions_first_baseline() {
        let b = builder().finish().unwrap();
        let d: Vec<_> = b.deltas(2).unwrap().collect::<Result<_, _>>().unwrap();
        assert_eq!(
            d.iter().map(|x| x.num_rows()).collect::<Vec<_>>(),
            [2, 2, 1]
        );
        let all = concat_batches(&d[0].schema(), &d).unwrap();
        assert_eq!(all.schema(), tables::schema_of(DELTAS));
        // f1 (index 1): hub fz 0p, 1p; station g, in/s; not the tip (no baseline row). Then f2.
        assert_eq!(
            strings(&all, "case_id"),
            ["f1", "f1", "f1", "f1", "f2"].map(|s| Some(s.to_string()))
        );
        assert_eq!(
            strings(&all, "baseline_case_id"),
            ["b1", "b1", "b1", "b1", "b2"].map(|s| Some(s.to_string()))
        );
        let cos = floats(&all, "cos");
        let sin = floats(&all, "sin");
        let mag = floats(&all, "magnitude");
        let phase = floats(&all, "phase_deg");
        // hub fz 0p: 90 - 100.
        assert_eq!(
            (cos[0], sin[0], mag[0]),
            (Some(-10.0), Some(0.0), Some(10.0))
        );
        assert_eq!(phase[0], Some(180.0));
        // hub fz 1p: (4, -2) - (1, 2) = (3, -4): magnitude 5, phase atan2(-4, 3).
        assert_eq!((cos[1], sin[1], mag[1]), (Some(3.0), Some(-4.0), Some(5.0)));
        assert!((phase[1].unwrap() - (-4f64).atan2(3.0).to_degrees()).abs() < 1e-12);
        // Station: g before in/s, each against its own unit.
        assert_eq!(strings(&all, "unit")[2].as_deref(), Some("g"));
        assert!((sin[2].unwrap() - 0.2).abs() < 1e-15);
        assert_eq!((cos[3], sin[3]), (Some(0.0), Some(0.25)));
        // f2 against b2 (index 2), not b2x (index 5): (0, -1) - (0, 1).
        assert_eq!(
            (cos[4], sin[4], phase[4]),
            (Some(0.0), Some(-2.0), Some(-90.0))
        );
        let blades = tables::int32s(&all, "fault_blade").unwrap();
        assert_eq!((blades.value(0), blades.value(4)), (1, 2));
        assert_eq!(floats(&all, "severity")[4], Some(0.01));
    }

    #[test]
    fn features_have_a_row_per_case_in_plan_order_and_a_column_per_part() {
        let f = builder().finish().unwrap().features().unwrap();
        assert_eq!(f.num_rows(), 7);
        let ids = strings(&f, "case_id");
        let want = ["b1", "f1", "b2", "f2", "orphan", "b2x", "dead"];
        assert_eq!(ids, want.map(|s| Some(s.to_string())));
        assert_eq!(
            strings(&f, "baseline_case_id"),
            [None, Some("b1"), None, Some("b2"), None, None, Some("b1")]
                .map(|s| s.map(str::to_string))
        );
        let names: Vec<String> = f
            .schema()
            .fields()
            .iter()
            .map(|x| x.name().clone())
            .collect();
        let labels = FEATURE_LABELS.len() + 1;
        assert_eq!(names[3], "baseline_case_id");
        assert_eq!(
            names[labels..],
            [
                "hub_fz_0p_lb",
                "hub_fz_1p_cos_lb",
                "hub_fz_1p_sin_lb",
                "hub_fz_1p_mag_lb",
                "hub_fz_1p_phase_deg",
                "tip_flap_b1_1p_cos_in",
                "tip_flap_b1_1p_sin_in",
                "tip_flap_b1_1p_mag_in",
                "tip_flap_b1_1p_phase_deg",
                "station_pilot_1p_cos_g",
                "station_pilot_1p_sin_g",
                "station_pilot_1p_mag_g",
                "station_pilot_1p_phase_deg_g",
                "station_pilot_1p_cos_in_s",
                "station_pilot_1p_sin_in_s",
                "station_pilot_1p_mag_in_s",
                "station_pilot_1p_phase_deg_in_s",
            ]
        );
        let mag = floats(&f, "hub_fz_1p_mag_lb");
        assert_eq!(mag[1], Some(20f64.sqrt()));
        assert_eq!(mag[5], Some(50f64.hypot(50.0)));
        // The failed case, and a quantity only one case has: nulls.
        assert_eq!(mag[6], None);
        assert_eq!(
            floats(&f, "tip_flap_b1_1p_cos_in"),
            [None, Some(3.0), None, None, None, None, None]
        );
        let md = f
            .schema()
            .field_with_name("hub_fz_1p_phase_deg")
            .unwrap()
            .metadata()
            .clone();
        assert_eq!(md["unit"], "deg");
        assert_eq!(md["quantity_unit"], "lb");
        assert_eq!(md["part"], "phase_deg");
        assert_eq!(md["harmonic"], "1");
        let md = f
            .schema()
            .field_with_name("severity")
            .unwrap()
            .metadata()
            .clone();
        assert_eq!(md["unit"], "severity_unit");
    }

    #[test]
    fn bad_input_is_an_error_naming_the_case() {
        let c = cases(&[("a", 0, "A", "none", None, None, "converged")]);
        let twice = Builder::new(&[c.clone(), c.clone()]).err().unwrap();
        assert!(
            twice.to_string().contains("case a appears twice"),
            "{twice}"
        );
        let mut b = Builder::new(&[c]).unwrap();
        let stray = b
            .add_harmonics(&harmonics(&[("zz", "hub", "fz", None, 1, "lb", 1.0, 0.0)]))
            .err()
            .unwrap();
        assert!(stray.to_string().contains("case zz"), "{stray}");
        let row = ("a", "hub", "fz", None, 1, "lb", 1.0, 0.0);
        b.add_harmonics(&harmonics(&[row, row])).unwrap();
        let dup = b.finish().err().unwrap();
        assert!(
            dup.to_string().contains("case a has two rows of hub fz"),
            "{dup}"
        );
        // Components that differ only in punctuation would make one column.
        let c = cases(&[("a", 0, "A", "none", None, None, "converged")]);
        let mut b = Builder::new(&[c]).unwrap();
        b.add_harmonics(&harmonics(&[
            ("a", "station", "pilot-v", None, 1, "g", 1.0, 0.0),
            ("a", "station", "pilot_v", None, 1, "g", 1.0, 0.0),
        ]))
        .unwrap();
        let clash = b.finish().unwrap().features().err().unwrap();
        assert!(
            clash.to_string().contains("station_pilot_v_1p_cos_g"),
            "{clash}"
        );
        assert!(Builder::new(&[]).is_err());
        // No faulted case with a baseline: no batch at all (the file has the schema only).
        let c = cases(&[("a", 0, "A", "tab", Some(1), Some(0.01), "converged")]);
        let mut b = Builder::new(&[c]).unwrap();
        b.add_harmonics(&harmonics(&[("a", "hub", "fz", None, 1, "lb", 1.0, 0.0)]))
            .unwrap();
        assert_eq!(b.finish().unwrap().deltas(10).unwrap().count(), 0);
    }
}
