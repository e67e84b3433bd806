//! Feature maps in the style of seed 000 Tables 6-9: rows are faulted cases (fault, severity,
//! blade, condition), columns are quantities (the faulty blade's tip lag, flap and torsion; the
//! six hub components; seat vibration at 1/rev), and each cell lists the harmonics whose change
//! is not negligible, in the seed's notation: `1-o` moderate, `4-●` significant, and `4φ-●` for
//! a significant phase change of a harmonic whose magnitude change is negligible. Rendered as
//! Markdown, CSV or JSON; `--compare seed000` sets the hover map beside Table 6.

use super::signatures::{Delta, Signature};
use crate::classify::Class;
use crate::classify::quantity::{self, Quantity};

/// The columns: (title, quantity, blade-specific). The seat column is every station's 1/rev
/// velocity.
pub const COLUMNS: [(&str, &Quantity, bool); 10] = [
    ("tip lag", &quantity::TIP[1], true),
    ("tip flap", &quantity::TIP[0], true),
    ("tip torsion", &quantity::TIP[2], true),
    ("Fx", &quantity::HUB[0], false),
    ("Fy", &quantity::HUB[1], false),
    ("Fz", &quantity::HUB[2], false),
    ("Mx", &quantity::HUB[3], false),
    ("My", &quantity::HUB[4], false),
    ("Mz", &quantity::HUB[5], false),
    ("seat 1/rev", &quantity::STATION_VELOCITY, false),
];

/// One row of a feature map.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub fault_name: String,
    pub fault_kind: crate::fault::KindSet,
    pub severity: Option<f64>,
    pub unit: Option<String>,
    pub blades: String,
    pub speed_kt: Option<f64>,
    pub mu: Option<f64>,
    /// Per column: the entries that count (harmonic, class, phase class, change magnitude).
    pub cells: Vec<Vec<Entry>>,
}

/// One harmonic in a cell.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Entry {
    pub harmonic: u32,
    /// For seat vibration: the station.
    pub station: Option<String>,
    pub class: Class,
    pub phase_class: Class,
    pub magnitude: f64,
    /// The signed change of a steady (harmonic 0) value; `None` for harmonics above 0, whose
    /// change is a vector with a magnitude and no sign.
    pub steady_change: Option<f64>,
    pub phase_change_deg: f64,
    pub unit: String,
}

impl Entry {
    /// The seed's notation.
    pub fn notation(&self) -> String {
        let at = self
            .station
            .as_ref()
            .map(|s| format!(" {s}"))
            .unwrap_or_default();
        if self.class != Class::Negligible {
            format!("{}-{}{at}", self.harmonic, self.class.symbol())
        } else {
            format!("{}φ-{}{at}", self.harmonic, self.phase_class.symbol())
        }
    }
}

/// Which rows to keep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Filter {
    pub speed_kt: Option<f64>,
    pub mu: Option<f64>,
    pub fault_name: Option<String>,
    pub severity: Option<f64>,
}

impl Filter {
    fn keeps(&self, s: &Signature) -> bool {
        let near = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (None, _) => true,
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(1.0),
            (Some(_), None) => false,
        };
        near(self.speed_kt, s.case.speed_kt)
            && near(self.mu, s.case.mu_input)
            && near(self.severity, s.case.severity)
            && self
                .fault_name
                .as_ref()
                .is_none_or(|n| *n == s.case.fault_name)
    }
}

/// The first faulty blade of a case (its tip columns).
fn faulty_blade(s: &Signature) -> Option<u32> {
    s.case.fault_blades.split(',').next()?.trim().parse().ok()
}

fn counts(d: &Delta) -> bool {
    d.class != Class::Negligible || d.phase_class != Class::Negligible
}

/// The feature map of `signatures` under `filter`.
pub fn build(signatures: &[Signature], filter: &Filter) -> Vec<Row> {
    signatures
        .iter()
        .filter(|s| filter.keeps(s))
        .map(|s| {
            let blade = faulty_blade(s);
            let cells = COLUMNS
                .iter()
                .map(|&(_, q, per_blade)| {
                    // A station column: every station's 1/rev of the quantity's unit.
                    let station = q.component.is_none();
                    s.deltas
                        .iter()
                        .filter(|d| q.matches(&d.key.source, &d.key.component, &d.key.unit))
                        .filter(|d| !per_blade || d.key.blade == blade)
                        .filter(|d| !station || d.key.harmonic == 1)
                        .filter(|d| counts(d))
                        .map(|d| Entry {
                            harmonic: d.key.harmonic,
                            station: station.then(|| d.key.component.clone()),
                            class: d.class,
                            phase_class: d.phase_class,
                            magnitude: d.change.magnitude(),
                            steady_change: (d.key.harmonic == 0).then_some(d.change.cos),
                            phase_change_deg: d.phase_change_deg,
                            unit: d.key.unit.clone(),
                        })
                        .collect()
                })
                .collect();
            Row {
                fault_name: s.case.fault_name.clone(),
                fault_kind: s.case.fault_kind.clone(),
                severity: s.case.severity,
                unit: s.case.severity_unit.clone(),
                blades: s.case.fault_blades.clone(),
                speed_kt: s.case.speed_kt,
                mu: s.case.mu_input,
                cells,
            }
        })
        .collect()
}

fn label(r: &Row) -> String {
    let sev = match (r.severity, &r.unit) {
        (Some(v), Some(u)) => format!(" {v}{u}"),
        _ => String::new(),
    };
    // As the campaign gave it: the advance ratio when given (its speed is derived from it).
    let cond = match (r.mu, r.speed_kt) {
        (Some(m), _) => format!(", mu {m}"),
        (_, Some(v)) => format!(", {v} kt"),
        _ => String::new(),
    };
    format!("{}{sev} (blade {}{cond})", r.fault_name, r.blades)
}

fn cell_text(c: &[Entry]) -> String {
    if c.is_empty() {
        "-".into()
    } else {
        c.iter().map(Entry::notation).collect::<Vec<_>>().join(", ")
    }
}

/// Markdown table.
pub fn to_markdown(rows: &[Row]) -> String {
    let mut s = String::from("| fault |");
    for (t, ..) in COLUMNS {
        s.push_str(&format!(" {t} |"));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(COLUMNS.len()));
    s.push('\n');
    for r in rows {
        s.push_str(&format!("| {} |", label(r)));
        for c in &r.cells {
            s.push_str(&format!(" {} |", cell_text(c)));
        }
        s.push('\n');
    }
    s.push_str(
        "\nn-o: moderate change of the n/rev harmonic; n-●: significant; nφ-●: significant \
         phase change only; -: nothing above negligible (seed 000 Table 4 thresholds).\n",
    );
    s
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A self-contained HTML page: the table, with cells shaded by their strongest class.
pub fn to_html(rows: &[Row]) -> String {
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>rotorfault feature map</title>\n\
         <style>body{{font-family:sans-serif}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #999;padding:3px 6px;font-size:13px}}\
         .o{{background:#fff2b3}}.s{{background:#f4a582}}</style></head><body>\n{}</body></html>\n",
        to_html_fragment(rows)
    )
}

/// The feature map's table and its legend as an HTML fragment (cells of class `o` moderate,
/// `s` significant), for a page that brings its own style ([`to_html`], the dataset report).
pub fn to_html_fragment(rows: &[Row]) -> String {
    let mut s = String::from("<table class=\"featuremap\">\n<tr><th>fault</th>");
    for (t, ..) in COLUMNS {
        s.push_str(&format!("<th>{}</th>", html_escape(t)));
    }
    s.push_str("</tr>\n");
    for r in rows {
        s.push_str(&format!("<tr><td>{}</td>", html_escape(&label(r))));
        for c in &r.cells {
            let top = c
                .iter()
                .map(|e| e.class.max(e.phase_class))
                .max()
                .unwrap_or(Class::Negligible);
            let class = match top {
                Class::Significant => " class=\"s\"",
                Class::Moderate => " class=\"o\"",
                Class::Negligible => "",
            };
            s.push_str(&format!("<td{class}>{}</td>", html_escape(&cell_text(c))));
        }
        s.push_str("</tr>\n");
    }
    s.push_str(
        "</table>\n<p>n-o: moderate change of the n/rev harmonic; n-&#9679;: significant; \
         nφ-&#9679;: significant phase change only; -: nothing above negligible.</p>\n",
    );
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// CSV: one line per row, one column per quantity (cells in the seed's notation).
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("fault_name,severity,severity_unit,blades,speed_kt,mu");
    for (t, ..) in COLUMNS {
        s.push(',');
        s.push_str(&csv_field(t));
    }
    s.push('\n');
    for r in rows {
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        s.push_str(&format!(
            "{},{},{},{},{},{}",
            csv_field(&r.fault_name),
            opt(r.severity),
            csv_field(r.unit.as_deref().unwrap_or("")),
            csv_field(&r.blades),
            opt(r.speed_kt),
            opt(r.mu)
        ));
        for c in &r.cells {
            s.push(',');
            s.push_str(&csv_field(&cell_text(c)));
        }
        s.push('\n');
    }
    s
}

/// The version of the `--format json` layouts (the map and `--compare`); a change of their
/// keys or their meaning raises it.
pub const SCHEMA_VERSION: u32 = 1;

/// The map as JSON: rows with every entry's numbers.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MapJson<'a> {
    pub schema_version: u32,
    pub rows: Vec<RowJson<'a>>,
}

/// A row of [`MapJson`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct RowJson<'a> {
    pub fault_name: &'a str,
    pub fault_kind: &'a crate::fault::KindSet,
    pub severity: Option<f64>,
    pub severity_unit: Option<&'a str>,
    pub blades: &'a str,
    pub speed_kt: Option<f64>,
    pub mu: Option<f64>,
    pub cells: Vec<CellJson<'a>>,
}

/// A cell of [`RowJson`]: its column's title, the seed's notation and the entries.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CellJson<'a> {
    pub quantity: &'static str,
    pub text: String,
    pub entries: &'a [Entry],
}

/// JSON: rows with every entry's numbers.
pub fn to_json(rows: &[Row]) -> MapJson<'_> {
    MapJson {
        schema_version: SCHEMA_VERSION,
        rows: rows
            .iter()
            .map(|r| RowJson {
                fault_name: &r.fault_name,
                fault_kind: &r.fault_kind,
                severity: r.severity,
                severity_unit: r.unit.as_deref(),
                blades: &r.blades,
                speed_kt: r.speed_kt,
                mu: r.mu,
                cells: COLUMNS
                    .iter()
                    .zip(&r.cells)
                    .map(|((t, ..), c)| CellJson {
                        quantity: t,
                        text: cell_text(c),
                        entries: c,
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// `--compare` as JSON: the agreement and every compared cell.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CompareJson<'a> {
    pub schema_version: u32,
    pub agreement_percent: f64,
    pub agreement: Agreement,
    pub cells: &'a [Compared],
}

/// Seed 000 Table 6 (hover), as docs/seed_results.md reads it back from the seed's prose: per
/// fault (the `ganguli1995_hover` fault names and the seed severities), the classes of the
/// change in steady tip lag, steady tip flap, steady tip torsion, 1/rev Fx and 1/rev Mx ("o|●"
/// where the seed says "mod/sig"), and the sign the prose gives each steady change (-1, +1; 0
/// where it gives none or the change is negligible). Harmonic changes are vectors: no sign.
pub const SEED000_TABLE6: [(&str, f64, [&str; 5], [i8; 5]); 6] = [
    (
        "moisture",
        2.74,
        ["●", "●", "-", "●", "-"],
        [-1, -1, 0, 0, 0],
    ),
    ("trim_mass_loss", 25.0, ["o", "o", "-", "o", "-"], [0; 5]),
    (
        "pitch_link",
        -1.0,
        ["●", "●", "-", "o", "o"],
        [-1, -1, 0, 0, 0],
    ),
    (
        "damaged_flap",
        5.0,
        ["o", "o|●", "-", "-", "-"],
        [-1, -1, 0, 0, 0],
    ),
    (
        "pitch_control",
        38.0,
        ["●", "●", "-", "●", "o"],
        [-1, -1, 0, 0, 0],
    ),
    ("lag_damper", 100.0, ["-", "-", "-", "-", "-"], [0; 5]),
];

/// The quantities of Table 6: (title, column index, harmonic).
pub const TABLE6_QUANTITIES: [(&str, usize, u32); 5] = [
    ("steady tip lag", 0, 0),
    ("steady tip flap", 1, 0),
    ("steady tip torsion", 2, 0),
    ("1/rev Fx", 3, 1),
    ("1/rev Mx", 6, 1),
];

/// One seed cell: (quantity, column index, harmonic, phase change?, class symbol, the sign the
/// prose gives a steady change: -1, +1, or 0 for none).
pub type SeedCell = (&'static str, usize, u32, bool, &'static str, i8);

/// Seed 000 Tables 7-9 (mu = 0.3) as docs/seed_results.md reads them back from the seed's prose:
/// per fault (the `ganguli1995_forward` names at the seed severities), every cell the prose
/// names with a class: (quantity, column index, harmonic, phase change?, class, sign of a
/// steady change). Cells the prose calls negligible are "-"; a phase change counts the phase
/// class.
pub const SEED000_FORWARD: [(&str, f64, &[SeedCell]); 6] = [
    (
        "moisture",
        2.74,
        &[
            ("steady tip lag", 0, 0, false, "●", 1),
            ("steady tip flap", 1, 0, false, "●", -1),
            ("1/rev tip flap", 1, 1, false, "o", 0),
            ("1/rev Fx", 3, 1, false, "●", 0),
            ("1/rev Fy", 4, 1, false, "●", 0),
            ("1/rev Fz", 5, 1, false, "o", 0),
            ("5/rev Mz", 8, 5, false, "o", 0),
            ("10/rev Mz", 8, 10, false, "o", 0),
        ],
    ),
    (
        "trim_mass_loss",
        25.0,
        &[
            ("steady tip lag", 0, 0, false, "-", 0),
            ("steady tip flap", 1, 0, false, "-", 0),
            ("1/rev Fx", 3, 1, false, "●", 0),
            ("1/rev Fy", 4, 1, false, "●", 0),
            ("1/rev Mx", 6, 1, false, "-", 0),
        ],
    ),
    (
        "pitch_link",
        -1.0,
        &[
            ("steady tip lag", 0, 0, false, "o", 1),
            ("steady tip flap", 1, 0, false, "●", -1),
            ("1/rev tip flap", 1, 1, false, "o", 0),
            ("4/rev Fx", 3, 4, false, "o", 0),
            ("4/rev Fx phase", 3, 4, true, "●", 0),
            ("1/rev Mx", 6, 1, false, "o", 0),
            ("1/rev My", 7, 1, false, "o", 0),
            ("4/rev My", 7, 4, false, "●", 0),
            ("4/rev Mz", 8, 4, false, "●", 0),
        ],
    ),
    (
        "damaged_flap",
        5.0,
        &[
            ("steady tip flap", 1, 0, false, "●", -1),
            ("1/rev tip flap", 1, 1, false, "●", 0),
            ("4/rev Fx phase", 3, 4, true, "●", 0),
            ("1/rev Fz", 5, 1, false, "o", 0),
            ("4/rev Mx phase", 6, 4, true, "●", 0),
            ("4/rev My", 7, 4, false, "●", 0),
            ("4/rev Mz", 8, 4, false, "●", 0),
        ],
    ),
    (
        "pitch_control",
        38.0,
        &[
            ("steady tip lag", 0, 0, false, "o", 1),
            ("steady tip flap", 1, 0, false, "●", -1),
            ("1/rev tip flap", 1, 1, false, "o", 0),
            ("3/rev tip flap", 1, 3, false, "o", 0),
            ("3/rev tip torsion", 2, 3, false, "o", 0),
            ("1/rev Fx", 3, 1, false, "●", 0),
            ("1/rev Fy", 4, 1, false, "●", 0),
            ("1/rev Fz", 5, 1, false, "●", 0),
            ("1/rev Mx", 6, 1, false, "●", 0),
            ("1/rev My", 7, 1, false, "●", 0),
            ("5/rev Mz", 8, 5, false, "●", 0),
            ("10/rev Mz", 8, 10, false, "●", 0),
        ],
    ),
    (
        "lag_damper",
        100.0,
        &[
            ("steady tip flap", 1, 0, false, "o", -1),
            ("1/rev tip flap", 1, 1, false, "o", 0),
            ("3/rev tip flap", 1, 3, false, "o", 0),
            ("3/rev tip torsion", 2, 3, false, "o", 0),
            ("1/rev Fx", 3, 1, false, "●", 0),
            ("1/rev Fy", 4, 1, false, "●", 0),
            ("1/rev Fz", 5, 1, false, "o", 0),
            ("4/rev Mx", 6, 4, false, "o", 0),
            ("5/rev Mz", 8, 5, false, "●", 0),
            ("10/rev Mz", 8, 10, false, "●", 0),
        ],
    ),
];

/// One compared cell.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Compared {
    /// "Table 6" (hover) or "Tables 7-9" (mu = 0.3).
    pub table: &'static str,
    pub fault_name: String,
    pub quantity: &'static str,
    pub ours: Class,
    pub seed: &'static str,
    /// The classes agree.
    pub agrees: bool,
    /// Our signed steady change where the quantity is steady and not negligible.
    pub ours_change: Option<f64>,
    /// The sign the seed's prose gives (-1, +1), if any.
    pub seed_sign: Option<i8>,
    /// Whether the signs agree, where both exist.
    pub sign_agrees: Option<bool>,
}

impl Compared {
    /// A class agreement that is only "negligible = negligible".
    pub fn negligible_both(&self) -> bool {
        self.agrees && self.ours == Class::Negligible
    }
}

/// The counts of a comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Agreement {
    pub cells: usize,
    /// Cells whose classes agree, and of those the ones where both are negligible.
    pub class: usize,
    pub negligible_both: usize,
    /// Cells where both give a sign, and of those the ones that agree.
    pub signed: usize,
    pub sign: usize,
    /// Cells that agree in class and, where both give one, in sign.
    pub class_and_sign: usize,
}

impl Agreement {
    pub fn of(cells: &[Compared]) -> Self {
        let count = |f: &dyn Fn(&Compared) -> bool| cells.iter().filter(|c| f(c)).count();
        Agreement {
            cells: cells.len(),
            class: count(&|c| c.agrees),
            negligible_both: count(&|c| c.negligible_both()),
            signed: count(&|c| c.sign_agrees.is_some()),
            sign: count(&|c| c.sign_agrees == Some(true)),
            class_and_sign: count(&|c| c.agrees && c.sign_agrees != Some(false)),
        }
    }
}

/// The row of `name` at severity `sev` among `rows` that `regime` accepts.
fn seed_row<'a>(
    rows: &'a [Row],
    name: &str,
    sev: f64,
    regime: impl Fn(&Row) -> bool,
) -> Option<&'a Row> {
    rows.iter().find(|r| {
        r.fault_name == name && r.severity.is_some_and(|s| (s - sev).abs() < 1e-9) && regime(r)
    })
}

/// Our class of the cell (column, harmonic), of the magnitude change or of the phase change,
/// and the signed steady change where the cell is a steady value that is not negligible.
fn our_cell(r: &Row, col: usize, n: u32, phase: bool) -> (Class, Option<f64>) {
    r.cells[col]
        .iter()
        .find(|e| e.harmonic == n)
        .map_or((Class::Negligible, None), |e| {
            if phase {
                (e.phase_class, None)
            } else {
                (
                    e.class,
                    e.steady_change.filter(|_| e.class != Class::Negligible),
                )
            }
        })
}

/// The comparison's columns, as every text form shows them.
const COMPARISON_COLUMNS: [&str; 7] = [
    "seed 000",
    "fault",
    "quantity",
    "ours",
    "seed",
    "class agrees",
    "sign (ours / seed)",
];

/// One comparison cell's columns ([`COMPARISON_COLUMNS`]).
fn comparison_row(c: &Compared) -> [String; 7] {
    let sign = |s: Option<i8>| match s {
        Some(1) => "+",
        Some(_) => "-",
        None => "",
    };
    let signs = match (c.ours_change, c.seed_sign) {
        (Some(x), Some(_)) => format!(
            "{} / {} ({})",
            if x >= 0.0 { "+" } else { "-" },
            sign(c.seed_sign),
            if c.sign_agrees == Some(true) {
                "agrees"
            } else {
                "opposite"
            }
        ),
        _ => String::new(),
    };
    [
        c.table.to_string(),
        c.fault_name.clone(),
        c.quantity.to_string(),
        c.ours.symbol().to_string(),
        format!("{}{}", sign(c.seed_sign), c.seed),
        if c.agrees { "yes" } else { "no" }.to_string(),
        signs,
    ]
}

/// The agreement as three sentences.
fn agreement_text(a: &Agreement) -> [String; 3] {
    let pct = |k: usize, n: usize| {
        if n == 0 {
            0.0
        } else {
            100.0 * k as f64 / n as f64
        }
    };
    [
        format!(
            "class agreement: {} of {} cells ({:.0} %), {} of them negligible in both",
            a.class,
            a.cells,
            pct(a.class, a.cells),
            a.negligible_both
        ),
        format!(
            "sign agreement: {} of the {} cells where both give a sign",
            a.sign, a.signed
        ),
        format!(
            "class and sign agree: {} of {} cells ({:.0} %)",
            a.class_and_sign,
            a.cells,
            pct(a.class_and_sign, a.cells)
        ),
    ]
}

/// The comparison with seed 000 as a Markdown table and the agreement under it.
pub fn comparison_to_markdown(cells: &[Compared]) -> String {
    let mut s = format!(
        "| {} |\n|{}\n",
        COMPARISON_COLUMNS.join(" | "),
        "---|".repeat(COMPARISON_COLUMNS.len())
    );
    for c in cells {
        s.push_str(&format!("| {} |\n", comparison_row(c).join(" | ")));
    }
    s.push('\n');
    for line in agreement_text(&Agreement::of(cells)) {
        s.push_str(&line);
        s.push('\n');
    }
    s
}

/// The comparison with seed 000 as CSV, a row per cell (the agreement is the share of
/// `class agrees` = yes, for whoever reads it).
pub fn comparison_to_csv(cells: &[Compared]) -> String {
    let line = |f: &[String]| f.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(",");
    let mut s = line(&COMPARISON_COLUMNS.map(String::from));
    s.push('\n');
    for c in cells {
        s.push_str(&line(&comparison_row(c)));
        s.push('\n');
    }
    s
}

/// The comparison with seed 000 as a self-contained HTML page titled with `dataset`: the
/// agreement, then the table, cells that disagree shaded.
pub fn comparison_to_html(cells: &[Compared], dataset: &str) -> String {
    let title = format!("{dataset}: feature map against seed 000");
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #999;padding:3px 6px;font-size:13px}}\
         .no{{background:#f4a582}}</style></head><body>\n<h1>{t}</h1>\n{}</body></html>\n",
        comparison_to_html_fragment(cells),
        t = html_escape(&title)
    )
}

/// The comparison's agreement, table and legend as an HTML fragment (rows that disagree of
/// class `no`).
pub fn comparison_to_html_fragment(cells: &[Compared]) -> String {
    let mut s = String::new();
    for line in agreement_text(&Agreement::of(cells)) {
        s.push_str(&format!("<p>{}</p>\n", html_escape(&line)));
    }
    s.push_str("<table class=\"comparison\">\n<tr>");
    for h in COMPARISON_COLUMNS {
        s.push_str(&format!("<th>{}</th>", html_escape(h)));
    }
    s.push_str("</tr>\n");
    for c in cells {
        s.push_str(if c.agrees {
            "<tr>"
        } else {
            "<tr class=\"no\">"
        });
        for f in comparison_row(c) {
            s.push_str(&format!("<td>{}</td>", html_escape(&f)));
        }
        s.push_str("</tr>\n");
    }
    s.push_str(
        "</table>\n<p>Classes: - negligible, o moderate, &#9679; significant (seed 000 Table 4); \
         shaded rows disagree in class.</p>\n",
    );
    s
}

/// Our maps beside seed 000: hover rows (speed 0 or mu 0) against Table 6, mu = 0.3 rows
/// against the cells of Tables 7-9 the seed's prose names; every cell, in class and, where
/// the seed gives a sign to a steady change, in sign. Rows of the seed severities only; a
/// fault missing from `rows` is skipped.
pub fn compare_seed000(rows: &[Row]) -> Vec<Compared> {
    let hover = |r: &Row| r.speed_kt == Some(0.0) || r.mu == Some(0.0);
    let forward = |r: &Row| r.mu.is_some_and(|m| (m - 0.3).abs() < 1e-6);
    let mut out = Vec::new();
    let mut push = |table,
                    name: &str,
                    q,
                    (ours, change): (Class, Option<f64>),
                    want: &'static str,
                    sign: i8| {
        let seed_sign = (sign != 0).then_some(sign);
        out.push(Compared {
            table,
            fault_name: name.to_string(),
            quantity: q,
            ours,
            seed: want,
            agrees: want.split('|').any(|w| w == ours.symbol()),
            ours_change: change,
            seed_sign,
            sign_agrees: change
                .zip(seed_sign)
                .map(|(c, s)| c.signum() == f64::from(s)),
        });
    };
    for (name, sev, seed, signs) in SEED000_TABLE6 {
        if let Some(r) = seed_row(rows, name, sev, hover) {
            for (((q, col, n), want), sign) in TABLE6_QUANTITIES.iter().zip(seed).zip(signs) {
                push(
                    "Table 6",
                    name,
                    *q,
                    our_cell(r, *col, *n, false),
                    want,
                    sign,
                );
            }
        }
    }
    for (name, sev, cells) in SEED000_FORWARD {
        if let Some(r) = seed_row(rows, name, sev, forward) {
            for &(q, col, n, phase, want, sign) in cells {
                push(
                    "Tables 7-9",
                    name,
                    q,
                    our_cell(r, col, n, phase),
                    want,
                    sign,
                );
            }
        }
    }
    out
}
