//! The columns of each table, defined once: name, type, nullability, unit and meaning, with the
//! accessor that reads the value from a row. The Arrow schema and the record batches are both
//! built from these lists, and `schemas/*.md` documents them (checked by a test).

use std::collections::HashMap;
use std::sync::Arc;

use crate::arrow::array::{
    ArrayRef, Float64Array, Float64Builder, Int32Array, Int32Builder, Int64Array, Int64Builder,
    ListBuilder, RecordBatch, StringArray, StringBuilder, StringDictionaryBuilder, StructBuilder,
};
use crate::arrow::datatypes::{DataType, Field, FieldRef, Fields, Int32Type, Schema, SchemaRef};

use super::Table;
use super::rows::{CaseRow, HarmonicRow, HistoryRow, SeededFault};

/// A column's type. Integers are signed (Spark and Trino have no unsigned types); strings of
/// few distinct values are dictionary-encoded in Arrow as well as in Parquet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Utf8,
    /// A string column of few distinct values: `dictionary<int32, utf8>`.
    Dict,
    Float64,
    Int32,
    Int64,
    /// `list<int32>`, no null items.
    Int32List,
    /// `list<float64>`, no null items.
    Float64List,
    /// `list<struct<blade, kind, severity, unit, station, station_unit>>`: seeded faults
    /// ([`fault_fields`]).
    Faults,
}

impl Kind {
    pub fn data_type(self) -> DataType {
        match self {
            Kind::Utf8 => DataType::Utf8,
            Kind::Dict => DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8)),
            Kind::Float64 => DataType::Float64,
            Kind::Int32 => DataType::Int32,
            Kind::Int64 => DataType::Int64,
            Kind::Int32List => DataType::List(item(DataType::Int32)),
            Kind::Float64List => DataType::List(item(DataType::Float64)),
            Kind::Faults => DataType::List(item(DataType::Struct(fault_fields()))),
        }
    }
    /// The type in words, as the dataset card gives it.
    pub fn text(self) -> &'static str {
        match self {
            Kind::Utf8 => "string",
            Kind::Dict => "string (dictionary)",
            Kind::Float64 => "float64",
            Kind::Int32 => "int32",
            Kind::Int64 => "int64",
            Kind::Int32List => "list<int32>",
            Kind::Float64List => "list<float64>",
            Kind::Faults => "list<struct>",
        }
    }
}

/// An Arrow type as `schemas/*.md` writes it: the type's name, with list items and struct
/// fields spelled out (`List<Int32>`, `Struct<blade: Int32, station: Float64?>`; `?` marks a
/// nullable item or field) and without their metadata.
pub fn type_text(t: &DataType) -> String {
    let field = |f: &Field| {
        format!(
            "{}{}",
            type_text(f.data_type()),
            if f.is_nullable() { "?" } else { "" }
        )
    };
    match t {
        DataType::List(f) => format!("List<{}>", field(f)),
        DataType::Struct(fs) => format!(
            "Struct<{}>",
            fs.iter()
                .map(|f| format!("{}: {}", f.name(), field(f)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        t => t.to_string(),
    }
}

/// Whether two fields have the same name, nullability and type, nested fields included, whatever
/// their metadata (a column's description may be reworded without its files changing version).
pub fn same_shape(a: &Field, b: &Field) -> bool {
    a.name() == b.name()
        && a.is_nullable() == b.is_nullable()
        && type_text(a.data_type()) == type_text(b.data_type())
}

/// `b` with the fields of `schema` (by name): the same arrays, labelled with the current
/// metadata where the file's differs (its nested fields' too). Every column must be
/// [`same_shape`] as its field in `schema`.
pub fn conform(
    b: RecordBatch,
    schema: &Schema,
) -> Result<RecordBatch, crate::arrow::error::ArrowError> {
    if b.schema().fields().iter().all(|f| {
        schema
            .field_with_name(f.name())
            .is_ok_and(|w| w == f.as_ref())
    }) {
        return Ok(b);
    }
    let mut fields = Vec::with_capacity(b.num_columns());
    let mut arrays = Vec::with_capacity(b.num_columns());
    for (f, a) in b.schema().fields().iter().zip(b.columns()) {
        let want = schema.field_with_name(f.name())?;
        let a = if a.data_type() == want.data_type() {
            a.clone()
        } else {
            crate::arrow::array::make_array(relabel(a.to_data(), want.data_type())?)
        };
        fields.push(want.clone());
        arrays.push(a);
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
}

/// `data` with the type `want`, which differs from its own in field metadata only (lists'
/// items and structs' fields relabelled all the way down).
fn relabel(
    data: crate::arrow::array::ArrayData,
    want: &DataType,
) -> Result<crate::arrow::array::ArrayData, crate::arrow::error::ArrowError> {
    let children: Vec<DataType> = match want {
        DataType::List(f) => vec![f.data_type().clone()],
        DataType::Struct(fs) => fs.iter().map(|f| f.data_type().clone()).collect(),
        _ => Vec::new(),
    };
    let mut b = data.clone().into_builder().data_type(want.clone());
    if !children.is_empty() {
        let kids = data
            .child_data()
            .iter()
            .zip(&children)
            .map(|(c, t)| relabel(c.clone(), t))
            .collect::<Result<Vec<_>, _>>()?;
        b = b.child_data(kids);
    }
    b.build()
}

/// The item field of a list column (`item`, not null).
fn item(t: DataType) -> FieldRef {
    Arc::new(Field::new("item", t, false))
}

/// The fields of one seeded fault in a [`Kind::Faults`] column, each with its meaning.
pub fn fault_fields() -> Fields {
    let f = |name, t, null, unit, meaning| {
        Field::new(name, t, null).with_metadata(field_metadata(unit, meaning))
    };
    Fields::from(vec![
        f("blade", DataType::Int32, false, "", "blade (1-based)"),
        f("kind", DataType::Utf8, false, "", "fault kind"),
        f(
            "severity",
            DataType::Float64,
            false,
            "unit",
            "severity in the fault's unit",
        ),
        f(
            "unit",
            DataType::Utf8,
            false,
            "",
            "unit of severity (%, lb, kg, g, deg, clicks, in, mm, m)",
        ),
        f(
            "station",
            DataType::Float64,
            true,
            "station_unit",
            "radial station of the fault; null at the kind's own station",
        ),
        f(
            "station_unit",
            DataType::Utf8,
            true,
            "",
            "m (from the shaft) or R (fraction of the radius); null without a station",
        ),
    ])
}

/// The field metadata of a documented column: its unit (when it has one) and meaning, under
/// the keys `unit` and `description`.
pub fn field_metadata(unit: &str, meaning: &str) -> HashMap<String, String> {
    let mut md = HashMap::from([("description".to_string(), meaning.to_string())]);
    if !unit.is_empty() {
        md.insert("unit".to_string(), unit.to_string());
    }
    md
}

/// A value of a signed 32-bit column from a count or an index (which never reach 2^31).
pub fn i32_of(v: u32) -> i32 {
    i32::try_from(v).unwrap_or(i32::MAX)
}

/// A value of a signed 64-bit column from an index.
pub fn i64_of(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

/// One value read from a row.
pub enum Cell<'a> {
    Str(Option<&'a str>),
    F64(Option<f64>),
    I32(Option<i32>),
    I64(Option<i64>),
    I32List(Vec<i32>),
    F64List(&'a [f64]),
    Faults(&'a [SeededFault]),
}

/// A column of a table whose rows are `R`.
pub struct Column<R> {
    pub name: &'static str,
    pub kind: Kind,
    pub nullable: bool,
    /// Unit of the values ("" when dimensionless or not a number).
    pub unit: &'static str,
    pub meaning: &'static str,
    pub get: for<'a> fn(&'a R) -> Cell<'a>,
}

/// The description of a column, independent of its row type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnDoc {
    pub name: &'static str,
    pub kind: Kind,
    pub nullable: bool,
    pub unit: &'static str,
    pub meaning: &'static str,
}

macro_rules! col {
    ($name:literal, $kind:ident, $null:literal, $unit:literal, $meaning:literal, $get:expr) => {
        Column {
            name: $name,
            kind: Kind::$kind,
            nullable: $null,
            unit: $unit,
            meaning: $meaning,
            get: $get,
        }
    };
}

/// Columns of the `cases` table.
pub static CASES: &[Column<CaseRow>] = &[
    col!(
        "case_id",
        Utf8,
        false,
        "",
        "stable hash of the canonical case (16 hex digits)",
        |r| Cell::Str(Some(&r.case_id))
    ),
    col!(
        "case_index",
        Int64,
        false,
        "",
        "position in the campaign plan (0-based)",
        |r| Cell::I64(Some(i64_of(r.case_index)))
    ),
    col!("campaign", Dict, false, "", "campaign name", |r| Cell::Str(
        Some(&r.campaign)
    )),
    col!(
        "condition_id",
        Utf8,
        false,
        "",
        "hash of rotor, condition, model and dissimilarity draw: a faulted case and its baseline share it",
        |r| Cell::Str(Some(&r.condition_id))
    ),
    col!(
        "fault_name",
        Dict,
        false,
        "",
        "the campaign's name for the fault entry; \"baseline\" for the fault-free case",
        |r| Cell::Str(Some(&r.fault_name))
    ),
    col!(
        "fault_kind",
        Dict,
        false,
        "",
        "fault kind (sorted kinds joined by '+' for a combination); \"none\" for a baseline",
        |r| Cell::Str(Some(&r.fault_kind))
    ),
    col!(
        "fault_blade",
        Int32,
        true,
        "",
        "blade of a single fault (1-based); null for a baseline or a combination",
        |r| Cell::I32(r.fault_blade.map(i32_of))
    ),
    col!(
        "fault_blades",
        Int32List,
        false,
        "",
        "blades of the faults in order ([2, 4]); empty for a baseline",
        |r| Cell::I32List(r.faults.iter().map(|f| i32_of(f.blade)).collect())
    ),
    col!(
        "severity",
        Float64,
        true,
        "severity_unit",
        "severity of the (first) fault in severity_unit; null for a baseline",
        |r| Cell::F64(r.severity)
    ),
    col!(
        "severity_micro",
        Int64,
        true,
        "1e-6 severity_unit",
        "severity in millionths of severity_unit, rounded (0.015 in: 15000): an integer copy that every reader prunes on, as pyarrow does not on doubles (WHERE severity_micro BETWEEN 10000 AND 20000); null with severity",
        |r| Cell::I64(r.severity.and_then(|v| integer_grid(v, 1e6)))
    ),
    col!(
        "severity_unit",
        Dict,
        true,
        "",
        "unit of severity (%, lb, kg, g, deg, clicks, in, mm, m)",
        |r| Cell::Str(r.severity_unit.as_deref())
    ),
    col!(
        "fault_count",
        Int32,
        false,
        "",
        "number of seeded faults (0 for a baseline)",
        |r| Cell::I32(Some(i32_of(r.fault_count)))
    ),
    col!(
        "faults",
        Faults,
        false,
        "",
        "every seeded fault in order: blade, kind, severity, unit, station and station_unit; empty for a baseline",
        |r| Cell::Faults(&r.faults)
    ),
    col!(
        "draw",
        Int32,
        true,
        "",
        "dissimilarity draw (rotor instance); null without dissimilarity",
        |r| Cell::I32(r.draw.map(i32_of))
    ),
    col!(
        "dissimilarity",
        Faults,
        false,
        "",
        "the draw's inherent blade differences, as faults (mass, pitch and tab of every blade); empty without",
        |r| Cell::Faults(&r.dissimilarity)
    ),
    col!(
        "rotor",
        Dict,
        false,
        "",
        "rotor preset or file as written in the campaign",
        |r| Cell::Str(Some(&r.rotor))
    ),
    col!(
        "fuselage",
        Dict,
        false,
        "",
        "fuselage model of the station vibration (preset or file), or none",
        |r| Cell::Str(Some(&r.fuselage))
    ),
    col!(
        "tracker_azimuth_deg",
        Float64,
        false,
        "deg",
        "fixed-frame azimuth of the blade tracker (180: the nose)",
        |r| Cell::F64(Some(r.tracker_azimuth_deg))
    ),
    col!(
        "speed_kt",
        Float64,
        true,
        "kt",
        "flight speed: as given in knots, or the advance ratio times the rotor's tip speed when given as one (`mu_input`); null only in datasets written by earlier builds, which cannot serve as a signature database until run again",
        |r| Cell::F64(r.speed_kt)
    ),
    col!(
        "speed_dkt",
        Int32,
        true,
        "0.1 kt",
        "speed_kt in tenths of a knot, rounded (80 kt: 800): an integer copy that every reader prunes on, as pyarrow does not on doubles (WHERE speed_dkt = 800); null with speed_kt",
        |r| Cell::I32(
            r.speed_kt
                .and_then(|v| integer_grid(v, 10.0))
                .and_then(|v| i32::try_from(v).ok())
        )
    ),
    col!(
        "mu_input",
        Float64,
        true,
        "",
        "advance ratio when the speed was given as one",
        |r| Cell::F64(r.mu_input)
    ),
    col!(
        "weight_lb",
        Float64,
        true,
        "lb",
        "gross weight the trim used; null for wind-tunnel trim to a CT/sigma",
        |r| Cell::F64(r.weight_lb)
    ),
    col!(
        "ct_over_sigma_target",
        Float64,
        true,
        "",
        "wind-tunnel thrust target CT/sigma",
        |r| Cell::F64(r.ct_over_sigma_target)
    ),
    col!(
        "altitude_ft",
        Float64,
        true,
        "ft",
        "pressure altitude (ISA density) when given",
        |r| Cell::F64(r.altitude_ft)
    ),
    col!(
        "density_kg_m3",
        Float64,
        false,
        "kg/m^3",
        "air density",
        |r| Cell::F64(Some(r.density_kg_m3))
    ),
    col!(
        "trim_mode",
        Dict,
        false,
        "",
        "propulsive or windtunnel",
        |r| Cell::Str(Some(&r.trim_mode))
    ),
    col!(
        "shaft_deg",
        Float64,
        true,
        "deg",
        "shaft angle of wind-tunnel trim, positive forward tilt",
        |r| Cell::F64(r.shaft_deg)
    ),
    col!(
        "flap_schedule",
        Utf8,
        true,
        "deg",
        "the trailing-edge flap's deflection schedule the case ran, harmonics N:COS,SIN in deg (0:D a fixed deflection) joined by spaces, \"0:0\" at rest; null for a rotor without a flap",
        |r| Cell::Str(r.flap_schedule.as_deref())
    ),
    col!(
        "flap_harmonic",
        Int32,
        true,
        "",
        "harmonic (n/rev) of the campaign's flap input (`[flap_inputs]`); null without one",
        |r| Cell::I32(r.flap_harmonic.map(i32_of))
    ),
    col!(
        "flap_cos_deg",
        Float64,
        true,
        "deg",
        "cosine amplitude of the campaign's flap input, in the blade's azimuth",
        |r| Cell::F64(r.flap_cos_deg)
    ),
    col!(
        "flap_sin_deg",
        Float64,
        true,
        "deg",
        "sine amplitude of the campaign's flap input",
        |r| Cell::F64(r.flap_sin_deg)
    ),
    col!(
        "aero",
        Dict,
        false,
        "",
        "aerodynamic model: quasi-steady, unsteady or dynamic-stall",
        |r| Cell::Str(Some(&r.aero))
    ),
    col!(
        "inflow",
        Dict,
        false,
        "",
        "inflow model: uniform, linear or dynamic",
        |r| Cell::Str(Some(&r.inflow))
    ),
    col!(
        "coupling",
        Dict,
        false,
        "",
        "rotor-airframe coupling: one-way, or two-way (the hub's motion in the blades' equations)",
        |r| Cell::Str(Some(r.coupling))
    ),
    col!(
        "absorber_sets",
        Int32,
        false,
        "",
        "hub absorber sets acting (the rotor's [[bifilar]] entries; 0 without or with them off)",
        |r| Cell::I32(Some(i32_of(r.absorber_sets)))
    ),
    col!("modes", Int32, false, "", "rotating modes per blade", |r| {
        Cell::I32(Some(i32_of(r.modes)))
    }),
    col!(
        "status",
        Dict,
        false,
        "",
        "converged, not_converged or failed",
        |r| Cell::Str(Some(r.status.as_str()))
    ),
    col!(
        "message",
        Utf8,
        true,
        "",
        "why the case did not converge or failed; null when converged",
        |r| Cell::Str(r.message.as_deref())
    ),
    col!(
        "theta0_deg",
        Float64,
        true,
        "deg",
        "trimmed collective (control pitch at the root)",
        |r| Cell::F64(r.theta0_deg)
    ),
    col!(
        "theta1c_deg",
        Float64,
        true,
        "deg",
        "trimmed lateral cyclic",
        |r| Cell::F64(r.theta1c_deg)
    ),
    col!(
        "theta1s_deg",
        Float64,
        true,
        "deg",
        "trimmed longitudinal cyclic",
        |r| Cell::F64(r.theta1s_deg)
    ),
    col!(
        "alpha_s_deg",
        Float64,
        true,
        "deg",
        "shaft angle, positive forward tilt",
        |r| Cell::F64(r.alpha_s_deg)
    ),
    col!("phi_s_deg", Float64, true, "deg", "shaft roll angle", |r| {
        Cell::F64(r.phi_s_deg)
    }),
    col!(
        "mu",
        Float64,
        true,
        "",
        "advance ratio in the shaft plane at trim",
        |r| Cell::F64(r.mu)
    ),
    col!(
        "lambda",
        Float64,
        true,
        "",
        "total inflow ratio at trim",
        |r| Cell::F64(r.lambda)
    ),
    col!(
        "ct_over_sigma",
        Float64,
        true,
        "",
        "thrust coefficient over solidity at trim",
        |r| Cell::F64(r.ct_over_sigma)
    ),
    col!(
        "thrust_lb",
        Float64,
        true,
        "lb",
        "rotor thrust at trim",
        |r| Cell::F64(r.thrust_lb)
    ),
    col!(
        "trim_iterations",
        Int32,
        true,
        "",
        "trim Newton iterations",
        |r| Cell::I32(r.trim_iterations.map(i32_of))
    ),
    col!(
        "trim_residual",
        Float64,
        true,
        "",
        "final scaled trim residual",
        |r| Cell::F64(r.trim_residual)
    ),
    col!(
        "response_iterations",
        Int32,
        true,
        "",
        "periodic-solver iterations of the final evaluation",
        |r| Cell::I32(r.response_iterations.map(i32_of))
    ),
    col!(
        "response_residual",
        Float64,
        true,
        "",
        "largest relative residual of the periodic equations (with dynamic stall a solve may end at the stall events' resolution, README)",
        |r| Cell::F64(r.response_residual)
    ),
    col!(
        "coupling_iterations",
        Int32,
        true,
        "",
        "rotor-airframe iterations of a two-way case (0 one-way)",
        |r| Cell::I32(r.coupling_iterations.map(i32_of))
    ),
    col!(
        "coupling_residual",
        Float64,
        true,
        "",
        "last relative change of the hub motion in the two-way iteration",
        |r| Cell::F64(r.coupling_residual)
    ),
    col!(
        "wall_time_s",
        Float64,
        false,
        "s",
        "wall time of the case on one thread",
        |r| Cell::F64(Some(r.wall_time_s))
    ),
];

/// Columns of the `harmonics` table.
pub static HARMONICS: &[Column<HarmonicRow>] = &[
    col!(
        "case_id",
        Utf8,
        false,
        "",
        "the case (joins cases.case_id)",
        |r| Cell::Str(Some(&r.case_id))
    ),
    col!(
        "source",
        Dict,
        false,
        "",
        "hub (fixed-frame hub loads), tip (blade tip response), pitch_link (pitch-link load), station (airframe vibration) or track (tip track at the tracker)",
        |r| Cell::Str(Some(r.source))
    ),
    col!(
        "component",
        Dict,
        false,
        "",
        "hub: fx fy fz mx my mz; tip: flap lag torsion; pitch_link: load; station: the station or combination name; track: flap lag",
        |r| Cell::Str(Some(&r.component))
    ),
    col!(
        "blade",
        Int32,
        true,
        "",
        "blade (1-based) for tip, pitch_link and track; null for hub and station",
        |r| Cell::I32(r.blade.map(i32_of))
    ),
    col!(
        "harmonic",
        Int32,
        false,
        "1/rev",
        "harmonic number n (0 = mean; track rows are 0: a steady reading)",
        |r| Cell::I32(Some(i32_of(r.harmonic)))
    ),
    col!(
        "cos",
        Float64,
        false,
        "unit",
        "coefficient of cos(n psi); track rows: the signed deviation",
        |r| Cell::F64(Some(r.cos))
    ),
    col!(
        "sin",
        Float64,
        false,
        "unit",
        "coefficient of sin(n psi)",
        |r| Cell::F64(Some(r.sin))
    ),
    col!(
        "magnitude",
        Float64,
        false,
        "unit",
        "hypot(cos, sin); for n = 0 the absolute mean (track: the absolute deviation)",
        |r| Cell::F64(Some(r.magnitude))
    ),
    col!(
        "phase_deg",
        Float64,
        false,
        "deg",
        "atan2(sin, cos), so the harmonic is magnitude cos(n psi - phase)",
        |r| Cell::F64(Some(r.phase_deg))
    ),
    col!(
        "unit",
        Dict,
        false,
        "",
        "unit of cos, sin and magnitude: lb, lb-in, in, deg; station: in/s (velocity) or g (acceleration)",
        |r| Cell::Str(Some(r.unit))
    ),
];

/// Columns of the `histories` table (written only with `[output] histories = true`).
pub static HISTORIES: &[Column<HistoryRow>] = &[
    col!(
        "case_id",
        Utf8,
        false,
        "",
        "the case (joins cases.case_id)",
        |r| Cell::Str(Some(&r.case_id))
    ),
    col!("source", Dict, false, "", "hub or tip", |r| Cell::Str(
        Some(&r.source)
    )),
    col!(
        "component",
        Dict,
        false,
        "",
        "hub: fx fy fz mx my mz; tip: flap lag torsion",
        |r| Cell::Str(Some(&r.component))
    ),
    col!(
        "blade",
        Int32,
        true,
        "",
        "blade (1-based) for tip; null for hub",
        |r| Cell::I32(r.blade.map(i32_of))
    ),
    col!(
        "azimuth_deg",
        Float64List,
        false,
        "deg",
        "the azimuths of the samples, evenly spaced from 0 (hub: psi of blade 1; tip: the blade's own psi_k)",
        |r| Cell::F64List(&r.azimuth_deg)
    ),
    col!(
        "value",
        Float64List,
        false,
        "unit",
        "the quantity at each azimuth of azimuth_deg (UNNEST both for one row per sample)",
        |r| Cell::F64List(&r.value)
    ),
    col!(
        "unit",
        Dict,
        false,
        "",
        "unit of value: lb, lb-in, in or deg",
        |r| Cell::Str(Some(&r.unit))
    ),
];

fn docs<R>(cols: &[Column<R>]) -> Vec<ColumnDoc> {
    cols.iter()
        .map(|c| ColumnDoc {
            name: c.name,
            kind: c.kind,
            nullable: c.nullable,
            unit: c.unit,
            meaning: c.meaning,
        })
        .collect()
}

/// The documented columns of a table.
pub fn columns(t: Table) -> Vec<ColumnDoc> {
    match t {
        Table::Cases => docs(CASES),
        Table::Harmonics => docs(HARMONICS),
        Table::Histories => docs(HISTORIES),
    }
}

/// The Arrow schema of a table, each field with its unit and meaning in its metadata.
pub fn schema(t: Table) -> SchemaRef {
    schema_of(&columns(t))
}

/// The schema of documented columns, each field with its unit and meaning in its metadata.
pub fn schema_of(cols: &[ColumnDoc]) -> SchemaRef {
    Arc::new(Schema::new(
        cols.iter()
            .map(|c| {
                Field::new(c.name, c.kind.data_type(), c.nullable)
                    .with_metadata(field_metadata(c.unit, c.meaning))
            })
            .collect::<Vec<_>>(),
    ))
}

/// Column `name` of `b`, as the array type `A` (a cheap clone of its buffers).
fn typed<A: crate::arrow::array::Array + Clone + 'static>(
    b: &RecordBatch,
    name: &str,
) -> Result<A, String> {
    b.column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<A>().cloned())
        .ok_or_else(|| format!("column {name} is missing or of another type"))
}

/// String column `name` of `b` as plain Utf8: a dictionary column ([`Kind::Dict`]) decoded.
pub fn strings(b: &RecordBatch, name: &str) -> Result<StringArray, String> {
    let c = b
        .column_by_name(name)
        .ok_or_else(|| format!("column {name} is missing"))?;
    match c.data_type() {
        DataType::Utf8 => typed(b, name),
        DataType::Dictionary(_, v) if **v == DataType::Utf8 => {
            let plain =
                crate::arrow::compute::cast(c, &DataType::Utf8).map_err(|e| e.to_string())?;
            plain
                .as_any()
                .downcast_ref::<StringArray>()
                .cloned()
                .ok_or_else(|| format!("column {name} did not decode to strings"))
        }
        t => Err(format!("column {name} is {t}, not a string column")),
    }
}

/// Int32 column `name` of `b`.
pub fn int32s(b: &RecordBatch, name: &str) -> Result<Int32Array, String> {
    typed(b, name)
}

/// Int64 column `name` of `b`.
pub fn int64s(b: &RecordBatch, name: &str) -> Result<Int64Array, String> {
    typed(b, name)
}

/// Float64 column `name` of `b`.
pub fn float64s(b: &RecordBatch, name: &str) -> Result<Float64Array, String> {
    typed(b, name)
}

/// `v * per_unit` rounded to an integer, for the integer copies of `speed_kt` and `severity`
/// (parquet-rs writes the IEEE-754 total-order flag on the statistics of doubles, which
/// pyarrow 26 ignores, so it prunes on integers only); None when not finite or out of range.
pub fn integer_grid(v: f64, per_unit: f64) -> Option<i64> {
    let x = (v * per_unit).round();
    (x.is_finite() && x.abs() < 2f64.powi(53)).then_some(x as i64)
}

/// A builder of a [`Kind::Faults`] column.
pub fn faults_builder() -> ListBuilder<StructBuilder> {
    let fields = fault_fields();
    let inner = StructBuilder::from_fields(fields.clone(), 4);
    ListBuilder::new(inner).with_field(item(DataType::Struct(fields)))
}

/// Appends one row (one list of faults) to a [`Kind::Faults`] column.
pub fn append_faults(b: &mut ListBuilder<StructBuilder>, faults: &[SeededFault]) {
    let s = b.values();
    for f in faults {
        s.field_builder::<Int32Builder>(0)
            .expect("blade")
            .append_value(i32_of(f.blade));
        s.field_builder::<StringBuilder>(1)
            .expect("kind")
            .append_value(&f.kind);
        s.field_builder::<Float64Builder>(2)
            .expect("severity")
            .append_value(f.severity);
        s.field_builder::<StringBuilder>(3)
            .expect("unit")
            .append_value(f.unit);
        s.field_builder::<Float64Builder>(4)
            .expect("station")
            .append_option(f.station.map(|x| x.0));
        s.field_builder::<StringBuilder>(5)
            .expect("station_unit")
            .append_option(f.station.map(|x| x.1));
        s.append(true);
    }
    b.append(true);
}

/// A record batch of `rows` in the columns `cols`.
pub fn batch<R>(
    cols: &[Column<R>],
    schema: SchemaRef,
    rows: &[R],
) -> Result<RecordBatch, crate::arrow::error::ArrowError> {
    // One arm per kind: a builder filled from the accessor, which must return that kind.
    macro_rules! build {
        ($builder:expr, $cell:ident, $c:expr) => {{
            let mut b = $builder;
            for r in rows {
                match ($c.get)(r) {
                    Cell::$cell(v) => b.append_option(v),
                    _ => unreachable!("column {} is not {}", $c.name, stringify!($cell)),
                }
            }
            Arc::new(b.finish()) as ArrayRef
        }};
    }
    let n = rows.len();
    let arrays: Vec<ArrayRef> = cols
        .iter()
        .map(|c| match c.kind {
            Kind::Utf8 => build!(StringBuilder::with_capacity(n, n * 16), Str, c),
            Kind::Dict => build!(StringDictionaryBuilder::<Int32Type>::new(), Str, c),
            Kind::Float64 => build!(Float64Builder::with_capacity(n), F64, c),
            Kind::Int32 => build!(Int32Builder::with_capacity(n), I32, c),
            Kind::Int64 => build!(Int64Builder::with_capacity(n), I64, c),
            Kind::Int32List => {
                let mut b = ListBuilder::new(Int32Builder::new()).with_field(item(DataType::Int32));
                for r in rows {
                    let Cell::I32List(v) = (c.get)(r) else {
                        unreachable!("column {} is not I32List", c.name)
                    };
                    b.values().append_slice(&v);
                    b.append(true);
                }
                Arc::new(b.finish()) as ArrayRef
            }
            Kind::Float64List => {
                let mut b =
                    ListBuilder::new(Float64Builder::new()).with_field(item(DataType::Float64));
                for r in rows {
                    let Cell::F64List(v) = (c.get)(r) else {
                        unreachable!("column {} is not F64List", c.name)
                    };
                    b.values().append_slice(v);
                    b.append(true);
                }
                Arc::new(b.finish()) as ArrayRef
            }
            Kind::Faults => {
                let mut b = faults_builder();
                for r in rows {
                    let Cell::Faults(v) = (c.get)(r) else {
                        unreachable!("column {} is not Faults", c.name)
                    };
                    append_faults(&mut b, v);
                }
                Arc::new(b.finish()) as ArrayRef
            }
        })
        .collect();
    RecordBatch::try_new(schema, arrays)
}
