//! Files of schema version 1, as builds before version 2 wrote them: their schema, and the
//! upgrade of their record batches to version 2 as they are read, so that every reader in this
//! crate sees the current types whatever a file's version. A run never adds files to a table
//! of another version ([`crate::runner`]); `finalize --compact` rewrites a version-1 dataset in
//! version 2.
//!
//! Version 1 differs from version 2 in:
//!
//! - unsigned integers (`uint32`, `uint64`) where version 2 has signed ones (`speed_dkt` and
//!   `severity_micro` were already signed);
//! - plain strings where version 2 has dictionaries;
//! - `cases.fault_blades` as text (`"2,4"`), and `cases.faults` and `cases.dissimilarity` as
//!   `"blade K: KIND:VALUEUNIT[@STATION]"` joined by `"; "`, where version 2 has lists;
//! - `histories` with one row per azimuth sample, where version 2 has one row per series and
//!   the samples in list columns;
//! - no field metadata, and a `rotorfault.units` footer key where version 2 has
//!   `rotorfault.columns`.

use std::sync::Arc;

use crate::arrow::array::{Array, ArrayRef, Int32Builder, ListBuilder, RecordBatch, StringArray};
use crate::arrow::compute::{cast, concat_batches};
use crate::arrow::datatypes::{DataType, Field, Schema, SchemaRef};

use super::Table;
use super::rows::{HistoryRow, SeededFault};
use super::tables::{self, ColumnDoc, Kind};

/// The version this module reads.
pub const VERSION: &str = "1";

/// The columns version 1 already wrote as signed integers.
const SIGNED: [&str; 2] = ["speed_dkt", "severity_micro"];

/// A column's type in version 1.
fn v1_type(c: &ColumnDoc) -> DataType {
    match c.kind {
        Kind::Utf8 | Kind::Dict | Kind::Int32List | Kind::Faults => DataType::Utf8,
        Kind::Float64 | Kind::Float64List => DataType::Float64,
        Kind::Int32 if SIGNED.contains(&c.name) => DataType::Int32,
        Kind::Int64 if SIGNED.contains(&c.name) => DataType::Int64,
        Kind::Int32 => DataType::UInt32,
        Kind::Int64 => DataType::UInt64,
    }
}

/// The Arrow schema of table `t` in version 1 (no field metadata).
pub fn schema(t: Table) -> SchemaRef {
    Arc::new(Schema::new(
        tables::columns(t)
            .iter()
            .map(|c| Field::new(c.name, v1_type(c), c.nullable))
            .collect::<Vec<_>>(),
    ))
}

/// The batches of one version-1 file of table `t` (all of them, in order; the columns the
/// reader asked for), in version 2's types: the same rows, except `histories`, whose samples
/// are gathered into one row per series (which needs its key columns).
pub fn upgrade(t: Table, batches: Vec<RecordBatch>) -> Result<Vec<RecordBatch>, String> {
    if t == Table::Histories {
        return histories(batches).map(|b| vec![b]);
    }
    let v2 = tables::schema(t);
    batches
        .into_iter()
        .map(|b| {
            let mut fields = Vec::new();
            let mut arrays = Vec::new();
            for (f, a) in b.schema().fields().iter().zip(b.columns()) {
                let want = v2
                    .field_with_name(f.name())
                    .map_err(|_| format!("column {} is not in version 2", f.name()))?;
                arrays.push(column(f.name(), a, want.data_type())?);
                fields.push(want.clone());
            }
            RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(|e| e.to_string())
        })
        .collect()
}

/// One column of a version-1 batch in its version-2 type.
fn column(name: &str, a: &ArrayRef, want: &DataType) -> Result<ArrayRef, String> {
    if a.data_type() == want {
        return Ok(a.clone());
    }
    let text = || {
        a.as_any()
            .downcast_ref::<StringArray>()
            .ok_or_else(|| format!("column {name}: expected the text of version 1"))
    };
    match (name, want) {
        ("fault_blades", _) => blades(text()?),
        ("faults" | "dissimilarity", _) => faults(name, text()?),
        _ => {
            // Unsigned to signed (checked: a value out of range is an error, not a null),
            // strings to dictionaries.
            cast(a, want).map_err(|e| format!("column {name}: {e}"))
        }
    }
}

/// `fault_blades` from `"2,4"` to `[2, 4]` (`""`: `[]`).
fn blades(a: &StringArray) -> Result<ArrayRef, String> {
    let mut b = ListBuilder::new(Int32Builder::new()).with_field(Arc::new(Field::new(
        "item",
        DataType::Int32,
        false,
    )));
    for v in a.iter() {
        for k in v.unwrap_or_default().split(',').filter(|k| !k.is_empty()) {
            let k: i32 = k
                .trim()
                .parse()
                .map_err(|_| format!("fault_blades: {v:?} is not a list of blades"))?;
            b.values().append_value(k);
        }
        b.append(true);
    }
    Ok(Arc::new(b.finish()))
}

/// `faults` or `dissimilarity` from their text to the list of structs.
fn faults(name: &str, a: &StringArray) -> Result<ArrayRef, String> {
    let mut b = tables::faults_builder();
    for v in a.iter() {
        let text = v.unwrap_or_default();
        let mut row = Vec::new();
        for part in text.split("; ").filter(|p| !p.is_empty()) {
            let bad = || format!("{name}: {part:?} is not \"blade K: KIND:VALUEUNIT[@STATION]\"");
            let (k, fault) = part
                .strip_prefix("blade ")
                .and_then(|p| p.split_once(": "))
                .ok_or_else(bad)?;
            let k: u32 = k.parse().map_err(|_| bad())?;
            let f: crate::fault::Fault = fault.parse().map_err(|e| format!("{name}: {e}"))?;
            row.push(SeededFault::of(&f, k as usize));
        }
        tables::append_faults(&mut b, &row);
    }
    Ok(Arc::new(b.finish()))
}

/// The long `histories` rows of a version-1 file gathered into one row per series: the
/// consecutive samples of one case, source, component, blade and unit, as they were written.
fn histories(batches: Vec<RecordBatch>) -> Result<RecordBatch, String> {
    let v1 = schema(Table::Histories);
    let all = concat_batches(&v1, &batches).map_err(|e| e.to_string())?;
    let s = |n: &str| tables::strings(&all, n);
    let f = |n: &str| tables::float64s(&all, n);
    let (id, source, component, unit) = (s("case_id")?, s("source")?, s("component")?, s("unit")?);
    let (azimuth, value) = (f("azimuth_deg")?, f("value")?);
    let blade = all
        .column_by_name("blade")
        .and_then(|c| {
            c.as_any()
                .downcast_ref::<crate::arrow::array::UInt32Array>()
        })
        .ok_or("column blade is missing or of another type")?;
    let mut rows: Vec<HistoryRow> = Vec::new();
    for i in 0..all.num_rows() {
        let b = (!blade.is_null(i)).then(|| blade.value(i));
        let same = rows.last().is_some_and(|r| {
            r.case_id == id.value(i)
                && r.source == source.value(i)
                && r.component == component.value(i)
                && r.blade == b
                && r.unit == unit.value(i)
        });
        if !same {
            rows.push(HistoryRow {
                case_id: id.value(i).to_string(),
                source: source.value(i).to_string(),
                component: component.value(i).to_string(),
                blade: b,
                azimuth_deg: Vec::new(),
                value: Vec::new(),
                unit: unit.value(i).to_string(),
            });
        }
        if let Some(r) = rows.last_mut() {
            r.azimuth_deg.push(azimuth.value(i));
            r.value.push(value.value(i));
        }
    }
    tables::batch(tables::HISTORIES, tables::schema(Table::Histories), &rows)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_columns_become_lists() {
        let a = StringArray::from(vec!["2,4", "", "1"]);
        let b = blades(&a).unwrap();
        let l = b
            .as_any()
            .downcast_ref::<crate::arrow::array::ListArray>()
            .unwrap();
        assert_eq!(l.value_length(0), 2);
        assert_eq!(l.value_length(1), 0);
        let v = l
            .values()
            .as_any()
            .downcast_ref::<crate::arrow::array::Int32Array>()
            .unwrap();
        assert_eq!(v.values(), &[2, 4, 1]);
        assert!(blades(&StringArray::from(vec!["2;4"])).is_err());

        let a = StringArray::from(vec![
            "blade 2: mass_imbalance:5lb; blade 4: mass_imbalance:-3lb",
            "",
            "blade 1: stiffness_loss:30%@0.5R",
        ]);
        let f = faults("faults", &a).unwrap();
        let l = f
            .as_any()
            .downcast_ref::<crate::arrow::array::ListArray>()
            .unwrap();
        assert_eq!(
            (l.value_length(0), l.value_length(1), l.value_length(2)),
            (2, 0, 1)
        );
        let s = l
            .values()
            .as_any()
            .downcast_ref::<crate::arrow::array::StructArray>()
            .unwrap();
        let sev = s
            .column_by_name("severity")
            .unwrap()
            .as_any()
            .downcast_ref::<crate::arrow::array::Float64Array>()
            .unwrap();
        assert_eq!(sev.values(), &[5.0, -3.0, 30.0]);
        let st = s
            .column_by_name("station_unit")
            .unwrap()
            .as_any()
            .downcast_ref::<StringArray>()
            .unwrap();
        assert!(st.is_null(0) && st.value(2) == "R");
        assert!(faults("faults", &StringArray::from(vec!["2: tab:1in"])).is_err());
    }

    #[test]
    fn an_unsigned_value_beyond_the_signed_range_is_an_error() {
        let a: ArrayRef = Arc::new(crate::arrow::array::UInt32Array::from(vec![1, u32::MAX]));
        assert!(column("draw", &a, &DataType::Int32).is_err());
    }
}
