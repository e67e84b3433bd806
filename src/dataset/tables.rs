//! The columns of each table, defined once: name, type, nullability, unit and meaning, with the
//! accessor that reads the value from a row. The Arrow schema and the record batches are both
//! built from these lists, and `schemas/*.md` documents them (checked by a test).

use std::sync::Arc;

use arrow::array::{
    ArrayRef, Float64Builder, Int32Builder, Int64Builder, RecordBatch, StringBuilder,
    UInt32Builder, UInt64Builder,
};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};

use super::Table;
use super::rows::{CaseRow, HarmonicRow, HistoryRow};

/// A column's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Utf8,
    Float64,
    Int32,
    Int64,
    UInt32,
    UInt64,
}

impl Kind {
    pub fn data_type(self) -> DataType {
        match self {
            Kind::Utf8 => DataType::Utf8,
            Kind::Float64 => DataType::Float64,
            Kind::Int32 => DataType::Int32,
            Kind::Int64 => DataType::Int64,
            Kind::UInt32 => DataType::UInt32,
            Kind::UInt64 => DataType::UInt64,
        }
    }
}

/// One value read from a row.
pub enum Cell<'a> {
    Str(Option<&'a str>),
    F64(Option<f64>),
    I32(Option<i32>),
    I64(Option<i64>),
    U32(Option<u32>),
    U64(Option<u64>),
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
        UInt64,
        false,
        "",
        "position in the campaign plan (0-based)",
        |r| Cell::U64(Some(r.case_index))
    ),
    col!("campaign", Utf8, false, "", "campaign name", |r| Cell::Str(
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
        Utf8,
        false,
        "",
        "the campaign's name for the fault entry; \"baseline\" for the fault-free case",
        |r| Cell::Str(Some(&r.fault_name))
    ),
    col!(
        "fault_kind",
        Utf8,
        false,
        "",
        "fault kind (sorted kinds joined by '+' for a combination); \"none\" for a baseline",
        |r| Cell::Str(Some(&r.fault_kind))
    ),
    col!(
        "fault_blade",
        UInt32,
        true,
        "",
        "blade of a single fault (1-based); null for a baseline or a combination",
        |r| Cell::U32(r.fault_blade)
    ),
    col!(
        "fault_blades",
        Utf8,
        false,
        "",
        "blades of the faults in order, comma-separated; empty for a baseline",
        |r| Cell::Str(Some(&r.fault_blades))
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
        Utf8,
        true,
        "",
        "unit of severity (%, lb, kg, g, deg, clicks, in, mm, m)",
        |r| Cell::Str(r.severity_unit.as_deref())
    ),
    col!(
        "fault_count",
        UInt32,
        false,
        "",
        "number of seeded faults (0 for a baseline)",
        |r| Cell::U32(Some(r.fault_count))
    ),
    col!(
        "faults",
        Utf8,
        false,
        "",
        "every seeded fault, \"blade K: KIND:VALUEUNIT[@STATION]\" joined by \"; \"",
        |r| Cell::Str(Some(&r.faults))
    ),
    col!(
        "draw",
        UInt32,
        true,
        "",
        "dissimilarity draw (rotor instance); null without dissimilarity",
        |r| Cell::U32(r.draw)
    ),
    col!(
        "dissimilarity",
        Utf8,
        false,
        "",
        "the draw's inherent blade differences in the faults notation; empty without",
        |r| Cell::Str(Some(&r.dissimilarity))
    ),
    col!(
        "rotor",
        Utf8,
        false,
        "",
        "rotor preset or file as written in the campaign",
        |r| Cell::Str(Some(&r.rotor))
    ),
    col!(
        "fuselage",
        Utf8,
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
        Utf8,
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
        UInt32,
        true,
        "",
        "harmonic (n/rev) of the campaign's flap input (`[flap_inputs]`); null without one",
        |r| Cell::U32(r.flap_harmonic)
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
        Utf8,
        false,
        "",
        "aerodynamic model: quasi-steady, unsteady or dynamic-stall",
        |r| Cell::Str(Some(&r.aero))
    ),
    col!(
        "inflow",
        Utf8,
        false,
        "",
        "inflow model: uniform, linear or dynamic",
        |r| Cell::Str(Some(&r.inflow))
    ),
    col!(
        "coupling",
        Utf8,
        false,
        "",
        "rotor-airframe coupling: one-way, or two-way (the hub's motion in the blades' equations)",
        |r| Cell::Str(Some(r.coupling))
    ),
    col!(
        "absorber_sets",
        UInt32,
        false,
        "",
        "hub absorber sets acting (the rotor's [[bifilar]] entries; 0 without or with them off)",
        |r| Cell::U32(Some(r.absorber_sets))
    ),
    col!(
        "modes",
        UInt32,
        false,
        "",
        "rotating modes per blade",
        |r| Cell::U32(Some(r.modes))
    ),
    col!(
        "status",
        Utf8,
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
        UInt32,
        true,
        "",
        "trim Newton iterations",
        |r| Cell::U32(r.trim_iterations)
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
        UInt32,
        true,
        "",
        "periodic-solver iterations of the final evaluation",
        |r| Cell::U32(r.response_iterations)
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
        UInt32,
        true,
        "",
        "rotor-airframe iterations of a two-way case (0 one-way)",
        |r| Cell::U32(r.coupling_iterations)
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
        Utf8,
        false,
        "",
        "hub (fixed-frame hub loads), tip (blade tip response), pitch_link (pitch-link load), station (airframe vibration) or track (tip track at the tracker)",
        |r| Cell::Str(Some(r.source))
    ),
    col!(
        "component",
        Utf8,
        false,
        "",
        "hub: fx fy fz mx my mz; tip: flap lag torsion; pitch_link: load; station: the station or combination name; track: flap lag",
        |r| Cell::Str(Some(&r.component))
    ),
    col!(
        "blade",
        UInt32,
        true,
        "",
        "blade (1-based) for tip, pitch_link and track; null for hub and station",
        |r| Cell::U32(r.blade)
    ),
    col!(
        "harmonic",
        UInt32,
        false,
        "1/rev",
        "harmonic number n (0 = mean; track rows are 0: a steady reading)",
        |r| Cell::U32(Some(r.harmonic))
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
        Utf8,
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
    col!("source", Utf8, false, "", "hub or tip", |r| Cell::Str(
        Some(r.source)
    )),
    col!(
        "component",
        Utf8,
        false,
        "",
        "hub: fx fy fz mx my mz; tip: flap lag torsion",
        |r| Cell::Str(Some(r.component))
    ),
    col!(
        "blade",
        UInt32,
        true,
        "",
        "blade (1-based) for tip; null for hub",
        |r| Cell::U32(r.blade)
    ),
    col!(
        "azimuth_deg",
        Float64,
        false,
        "deg",
        "hub: azimuth psi of blade 1; tip: the blade's own azimuth psi_k",
        |r| Cell::F64(Some(r.azimuth_deg))
    ),
    col!(
        "value",
        Float64,
        false,
        "unit",
        "the quantity at that azimuth",
        |r| Cell::F64(Some(r.value))
    ),
    col!(
        "unit",
        Utf8,
        false,
        "",
        "unit of value: lb, lb-in, in or deg",
        |r| Cell::Str(Some(r.unit))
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

/// The Arrow schema of a table.
pub fn schema(t: Table) -> SchemaRef {
    let fields: Vec<Field> = columns(t)
        .iter()
        .map(|c| Field::new(c.name, c.kind.data_type(), c.nullable))
        .collect();
    Arc::new(Schema::new(fields))
}

/// `v * per_unit` rounded to an integer, for the integer copies of `speed_kt` and `severity`
/// (parquet-rs writes the IEEE-754 total-order flag on the statistics of doubles, which
/// pyarrow 26 ignores, so it prunes on integers only); None when not finite or out of range.
pub fn integer_grid(v: f64, per_unit: f64) -> Option<i64> {
    let x = (v * per_unit).round();
    (x.is_finite() && x.abs() < 2f64.powi(53)).then_some(x as i64)
}

/// A record batch of `rows` in the columns `cols`.
pub fn batch<R>(
    cols: &[Column<R>],
    schema: SchemaRef,
    rows: &[R],
) -> Result<RecordBatch, arrow::error::ArrowError> {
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
            Kind::Float64 => build!(Float64Builder::with_capacity(n), F64, c),
            Kind::Int32 => build!(Int32Builder::with_capacity(n), I32, c),
            Kind::Int64 => build!(Int64Builder::with_capacity(n), I64, c),
            Kind::UInt32 => build!(UInt32Builder::with_capacity(n), U32, c),
            Kind::UInt64 => build!(UInt64Builder::with_capacity(n), U64, c),
        })
        .collect();
    RecordBatch::try_new(schema, arrays)
}
