//! The dataset report: one self-contained HTML page of a dataset (`rotorfault report`), with
//! its provenance, feature maps (seed 000 Tables 6-9), harmonic bar charts of every fault
//! baseline beside damaged (seed 000 Figs. 5-27), seat vibration and track against speed (seed
//! 001), 1/rev clock charts per blade, severity sweeps against the thresholds, carpet maps of
//! flap inputs (seed 002) and, when given, an evaluation's confusion matrix and robustness
//! curves.
//!
//! Every figure carries the values it shows twice: in its SVG (`data-*` attributes of the bars,
//! points, vectors and cells) and in a table under it whose rows name the dataset rows they come
//! from (case, baseline case, source, component, blade, harmonic, quantity), so that a reader
//! (or a test) can check each number against the dataset with any Parquet reader.
//!
//! Pure: [`build`] works on records read by [`crate::dataset::read`] and evaluation JSON text
//! handed in; reading the dataset and writing the page belong to the caller.

mod evaluation;
mod figures;
mod html;
pub mod sample;

use std::collections::{BTreeMap, BTreeSet, HashMap};

pub use evaluation::{Evaluation, EvaluationError};

use crate::classify::Thresholds;
use crate::dataset::read::{CaseRecord, HarmonicRecord, Provenance};

/// What [`build`] is asked for.
#[derive(Clone, Debug)]
pub struct Options {
    /// Thresholds of the feature maps, the clock charts' limit and the severity sweeps.
    pub thresholds: Thresholds,
    /// The flight speed of the per-fault figures (the nearest the dataset has); None: the
    /// speed with the most faulted cases (the fastest of a tie).
    pub speed_kt: Option<f64>,
    /// Put the feature maps beside seed 000's Tables 6-9.
    pub compare_seed000: bool,
    /// Highest harmonic of the bar charts.
    pub max_harmonic: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            thresholds: *Thresholds::table4(),
            speed_kt: None,
            compare_seed000: false,
            max_harmonic: 8,
        }
    }
}

/// Which number of a dataset row a figure shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// hypot(cos, sin) of the row.
    Magnitude,
    /// atan2(sin, cos) of the row, deg.
    PhaseDeg,
    /// The row's `cos` (a track row's signed deviation).
    Cos,
    /// hypot of the vector change from the baseline case's row.
    ChangeMagnitude,
    /// atan2 of the vector change from the baseline case's row, deg.
    ChangePhaseDeg,
    /// 100 (magnitude / the baseline case's magnitude - 1): percent change of a magnitude.
    MagnitudeChangePct,
    /// A number of the evaluation (not a dataset row).
    Evaluation,
}

impl Quantity {
    /// The name in the figures' data tables.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Magnitude => "magnitude",
            Quantity::PhaseDeg => "phase_deg",
            Quantity::Cos => "cos",
            Quantity::ChangeMagnitude => "change_magnitude",
            Quantity::ChangePhaseDeg => "change_phase_deg",
            Quantity::MagnitudeChangePct => "magnitude_change_pct",
            Quantity::Evaluation => "evaluation",
        }
    }
}

/// One value a figure shows and the dataset row it comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Datum {
    /// The series and category (or point) it is drawn as.
    pub label: String,
    /// The case (None: a number of the evaluation).
    pub case_id: Option<String>,
    /// The case a change is taken from: the fault-free case of the same condition, or for a
    /// carpet map the flap at rest.
    pub baseline_case_id: Option<String>,
    pub source: String,
    pub component: String,
    pub blade: Option<u32>,
    pub harmonic: u32,
    /// The row's unit (a station has rows in two: in/s and g).
    pub unit: String,
    pub quantity: Quantity,
    /// What the quantity is divided by to give `value` (1, or a threshold the figure scales
    /// by).
    pub scale: f64,
    pub value: f64,
}

/// One figure: an SVG document and the values it shows.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Unique within the report: the page's anchor and the standalone file's name.
    pub id: String,
    pub caption: String,
    pub svg: String,
    pub data: Vec<Datum>,
    /// Drawn across the page's width (a grid of panels too dense for half of it).
    pub wide: bool,
}

/// One section of the page.
#[derive(Clone, Debug)]
pub struct Section {
    /// The anchor (`provenance`, `featuremaps`, `harmonics`, `trends`, `clock`, `severity`,
    /// `carpets`, `evaluation`): every report has all of them.
    pub id: &'static str,
    pub title: String,
    /// Paragraphs of plain text.
    pub paragraphs: Vec<String>,
    /// Warnings (what is missing or left out, and why), plain text.
    pub notes: Vec<String>,
    /// HTML fragments written by this crate (tables), in order, before the figures.
    pub html: Vec<String>,
    pub figures: Vec<Figure>,
}

impl Section {
    fn new(id: &'static str, title: &str) -> Self {
        Section {
            id,
            title: title.to_string(),
            paragraphs: Vec::new(),
            notes: Vec::new(),
            html: Vec::new(),
            figures: Vec::new(),
        }
    }
}

/// The report.
#[derive(Clone, Debug)]
pub struct Report {
    /// The dataset's name as the page shows it.
    pub dataset: String,
    pub sections: Vec<Section>,
}

impl Report {
    /// Every figure, in page order.
    pub fn figures(&self) -> impl Iterator<Item = &Figure> {
        self.sections.iter().flat_map(|s| &s.figures)
    }

    /// The self-contained HTML page.
    pub fn to_html(&self) -> String {
        html::page(self)
    }
}

/// The report of a dataset: `name` (as the page shows it), its provenance, its records, and
/// the evaluations to show.
pub fn build(
    name: &str,
    provenance: &Provenance,
    cases: &[CaseRecord],
    harmonics: &[HarmonicRecord],
    evaluations: &[Evaluation],
    options: &Options,
) -> Report {
    let data = Data::new(cases, harmonics);
    let sections = vec![
        figures::provenance(name, provenance, &data),
        figures::featuremaps(&data, options),
        figures::harmonics(&data, options),
        figures::trends(&data, options),
        figures::clock(&data, options),
        figures::severity(&data, options),
        figures::carpets(&data),
        figures::evaluations(evaluations),
    ];
    let mut r = Report {
        dataset: name.to_string(),
        sections,
    };
    unique_ids(&mut r);
    r
}

/// Figure ids made unique (two fault names may slug alike: "Pitch link" and "pitch_link"), by
/// a suffix `-2`, `-3`, ... on the later ones.
fn unique_ids(r: &mut Report) {
    let mut seen: std::collections::HashSet<String> = std::collections::HashSet::new();
    for f in r.sections.iter_mut().flat_map(|s| s.figures.iter_mut()) {
        let mut id = f.id.clone();
        let mut k = 2;
        while seen.contains(&id) {
            id = format!("{}-{k}", f.id);
            k += 1;
        }
        seen.insert(id.clone());
        f.id = id;
    }
}

/// The flight condition of a case, without its fault: the cases of one regime differ only in
/// what is seeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Regime {
    /// Speed, hundredths of a knot.
    speed: Option<i64>,
    /// Advance ratio when the campaign gave the speed as one, 1e-4.
    mu: Option<i64>,
    /// Gross weight, lb.
    weight: Option<i64>,
    /// CT/sigma target, 1e-5.
    ct: Option<i64>,
    /// Pressure altitude, ft.
    altitude: Option<i64>,
    /// Shaft angle of a wind-tunnel trim, 1e-3 deg.
    shaft: Option<i64>,
    draw: Option<u32>,
    /// Hash of the rotor and the model (fuselage, trim mode, aerodynamics, inflow, coupling,
    /// absorbers, modes): [`Data::label`] names it when a dataset has more than one.
    model: u64,
}

impl Regime {
    fn of(c: &CaseRecord) -> Self {
        Regime {
            speed: c.speed_kt.map(|v| (v * 100.0).round() as i64),
            mu: c.mu_input.map(|v| (v * 1e4).round() as i64),
            weight: c.weight_lb.map(|v| v.round() as i64),
            ct: c.ct_over_sigma_target.map(|v| (v * 1e5).round() as i64),
            altitude: c.altitude_ft.map(|v| v.round() as i64),
            shaft: c.shaft_deg.map(|v| (v * 1e3).round() as i64),
            draw: c.draw,
            model: crate::hash::Fnv64::new()
                .field(&c.rotor)
                .field(&c.model)
                .finish(),
        }
    }

    fn speed_kt(&self) -> Option<f64> {
        self.speed.map(|s| s as f64 / 100.0)
    }

    /// The regime without its speed: what a trend against speed holds fixed.
    fn without_speed(mut self) -> Self {
        self.speed = None;
        self.mu = None;
        self
    }

    fn label(&self) -> String {
        let mut parts = Vec::new();
        match (self.mu, self.speed_kt()) {
            (Some(mu), Some(v)) => parts.push(format!(
                "mu {} ({} kt)",
                crate::input::show_number(mu as f64 / 1e4),
                crate::input::show_number(round2(v))
            )),
            (None, Some(v)) => parts.push(format!("{} kt", crate::input::show_number(round2(v)))),
            (_, None) => parts.push("speed not recorded".into()),
        }
        if let Some(w) = self.weight {
            parts.push(format!("{w} lb"));
        }
        if let Some(ct) = self.ct {
            parts.push(format!(
                "CT/sigma {}",
                crate::input::show_number(ct as f64 / 1e5)
            ));
        }
        if let Some(a) = self.altitude {
            parts.push(format!("{a} ft"));
        }
        if let Some(sh) = self.shaft {
            parts.push(format!(
                "shaft {} deg",
                crate::input::show_number(sh as f64 / 1e3)
            ));
        }
        if let Some(d) = self.draw {
            parts.push(format!("rotor instance {d}"));
        }
        parts.join(", ")
    }
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// The records, indexed.
struct Data<'a> {
    cases: &'a [CaseRecord],
    harmonics: &'a [HarmonicRecord],
    rows: HashMap<&'a str, HashMap<RowKey<'a>, &'a HarmonicRecord>>,
    /// condition_id -> its converged baseline.
    baseline: HashMap<&'a str, &'a CaseRecord>,
    /// Blades of the rotor (the largest blade number of any row; 4 without any).
    blades: u32,
    /// Fault entries in the order the campaign lists them (first appearance).
    fault_names: Vec<&'a str>,
    /// Per source, its (component, unit) pairs ([`Data::components`]).
    components: HashMap<&'a str, Vec<(&'a str, &'a str)>>,
    /// [`Regime::model`] to the rotor and model it hashes.
    models: BTreeMap<u64, String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct RowKey<'a> {
    source: &'a str,
    component: &'a str,
    unit: &'a str,
    blade: Option<u32>,
    harmonic: u32,
}

impl<'a> Data<'a> {
    fn new(cases: &'a [CaseRecord], harmonics: &'a [HarmonicRecord]) -> Self {
        let mut rows: HashMap<&str, HashMap<RowKey, &HarmonicRecord>> = HashMap::new();
        let mut blades = 0;
        let mut seen: BTreeSet<(&str, &str, &str)> = BTreeSet::new();
        for h in harmonics {
            blades = blades.max(h.blade.unwrap_or(0));
            seen.insert((&h.source, &h.component, &h.unit));
            rows.entry(h.case_id.as_str()).or_default().insert(
                RowKey {
                    source: &h.source,
                    component: &h.component,
                    unit: &h.unit,
                    blade: h.blade,
                    harmonic: h.harmonic,
                },
                h,
            );
        }
        let baseline = cases
            .iter()
            .filter(|c| c.fault_kind.is_none() && c.status == "converged")
            .map(|c| (c.condition_id.as_str(), c))
            .collect();
        let mut fault_names: Vec<&str> = Vec::new();
        for c in cases.iter().filter(|c| !c.fault_kind.is_none()) {
            if !fault_names.contains(&c.fault_name.as_str()) {
                fault_names.push(&c.fault_name);
            }
        }
        let order = |c: &str| -> usize {
            ["flap", "lag", "torsion", "fx", "fy", "fz", "mx", "my", "mz"]
                .iter()
                .position(|x| *x == c)
                .unwrap_or(usize::MAX)
        };
        let mut components: HashMap<&str, Vec<(&str, &str)>> = HashMap::new();
        for (source, comp, unit) in seen {
            components.entry(source).or_default().push((comp, unit));
        }
        for v in components.values_mut() {
            v.sort_by_key(|&(c, u)| (order(c), c, u));
        }
        let models = cases
            .iter()
            .map(|c| (Regime::of(c).model, format!("{} {}", c.rotor, c.model)))
            .collect();
        Data {
            models,
            cases,
            harmonics,
            rows,
            baseline,
            blades: if blades == 0 { 4 } else { blades },
            fault_names,
            components,
        }
    }

    /// A regime as the page names it: its condition, and its rotor and model when the
    /// dataset has more than one.
    fn label(&self, r: &Regime) -> String {
        let l = r.label();
        match self.models.get(&r.model) {
            Some(m) if self.models.len() > 1 => format!("{l}, {m}"),
            _ => l,
        }
    }

    fn row(
        &self,
        case: &str,
        source: &str,
        component: &str,
        unit: &str,
        blade: Option<u32>,
        harmonic: u32,
    ) -> Option<&'a HarmonicRecord> {
        self.rows
            .get(case)?
            .get(&RowKey {
                source,
                component,
                unit,
                blade,
                harmonic,
            })
            .copied()
    }

    /// The components a source has rows of, with their units (a component may have rows in
    /// two: a station's velocity and acceleration), in a stable order: the documented one
    /// where it is known.
    fn components(&self, source: &str) -> Vec<(&'a str, &'a str)> {
        self.components.get(source).cloned().unwrap_or_default()
    }

    /// The converged faulted cases (no flap input) that have a converged baseline.
    fn signature_cases(&self) -> impl Iterator<Item = (&'a CaseRecord, &'a CaseRecord)> + '_ {
        self.cases
            .iter()
            .filter(|c| {
                !c.fault_kind.is_none() && c.status == "converged" && c.flap_harmonic.is_none()
            })
            .filter_map(|c| Some((c, *self.baseline.get(c.condition_id.as_str())?)))
    }

    /// The regime of the per-fault figures: at the requested speed (the nearest the dataset
    /// has), the one with the most faulted cases; ties go to the faster, then the earlier.
    /// With the note to show when the request was not met exactly.
    fn reference_regime(&self, speed_kt: Option<f64>) -> Option<(Regime, Option<String>)> {
        let mut count: BTreeMap<Regime, usize> = BTreeMap::new();
        for (c, _) in self.signature_cases() {
            *count.entry(Regime::of(c)).or_default() += 1;
        }
        let mut note = None;
        let candidates: Vec<(Regime, usize)> = match speed_kt {
            Some(want) => {
                let nearest = count
                    .keys()
                    .filter_map(|r| r.speed_kt())
                    .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))?;
                if (nearest - want).abs() > 0.005 {
                    note = Some(format!(
                        "no faulted case at {} kt: the figures show the nearest speed the dataset has, {} kt",
                        crate::input::show_number(want),
                        crate::input::show_number(round2(nearest))
                    ));
                }
                count
                    .into_iter()
                    .filter(|(r, _)| r.speed_kt() == Some(nearest))
                    .collect()
            }
            None => count.into_iter().collect(),
        };
        candidates
            .into_iter()
            .max_by(|(ra, na), (rb, nb)| na.cmp(nb).then(ra.speed.cmp(&rb.speed)).then(rb.cmp(ra)))
            .map(|(r, _)| (r, note))
    }

    /// A fault entry's cases of a regime with their baselines.
    fn fault_cases(&self, name: &str, regime: Regime) -> Vec<(&'a CaseRecord, &'a CaseRecord)> {
        self.signature_cases()
            .filter(|(c, _)| c.fault_name == name && Regime::of(c) == regime)
            .collect()
    }
}

/// The first blade of a case's faults (the one its tip response is shown of).
fn first_blade(c: &CaseRecord) -> Option<u32> {
    first_of(&c.fault_blades)
}

/// The first blade of a `fault_blades` list ("2,4": 2).
fn first_of(blades: &str) -> Option<u32> {
    blades.split(',').next()?.trim().parse().ok()
}

/// The most severe of `cases` (largest |severity|; then the lowest blade, then the first).
fn most_severe<'a>(
    cases: &[(&'a CaseRecord, &'a CaseRecord)],
) -> Option<(&'a CaseRecord, &'a CaseRecord)> {
    cases.iter().copied().reduce(|best, x| {
        let key = |c: &CaseRecord| {
            (
                c.severity.map_or(0.0, f64::abs),
                std::cmp::Reverse(first_blade(c).unwrap_or(u32::MAX)),
            )
        };
        let (kb, kx) = (key(best.0), key(x.0));
        if kx.0 > kb.0 || (kx.0 == kb.0 && kx.1 > kb.1) {
            x
        } else {
            best
        }
    })
}

/// "pitch_link -1.5 deg on blade 1" for a case.
fn fault_label(c: &CaseRecord) -> String {
    let sev = match (c.severity, &c.severity_unit) {
        (Some(v), Some(u)) => format!(" {} {u}", crate::input::show_number(v)),
        (Some(v), None) => format!(" {}", crate::input::show_number(v)),
        _ => String::new(),
    };
    let blades = if c.fault_blades.contains(',') {
        format!(" on blades {}", c.fault_blades)
    } else if c.fault_blades.is_empty() {
        String::new()
    } else {
        format!(" on blade {}", c.fault_blades)
    };
    format!("{}{sev}{blades}", c.fault_name)
}

/// A name made safe as an HTML id and a file name: lowercase letters, digits and '-'.
fn slug(s: &str) -> String {
    let mut out = String::new();
    for ch in s.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let t = out.trim_matches('-');
    if t.is_empty() {
        "x".into()
    } else {
        t.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sample::Sample;

    fn small() -> Sample {
        Sample {
            speeds: vec![0.0, 80.0, 120.0],
            severities: vec![-1.0, 0.5, 1.0],
            faults: vec!["pitch_link", "tab"],
            draws: 0,
            blades: 4,
        }
    }

    fn evaluations() -> Vec<Evaluation> {
        let scores = r#"{"records": 10, "moderate_records": 8, "kind_accuracy": 0.75,
            "blade_accuracy": 0.875, "equivalent_accuracy": 0.75, "confusion": [
            {"true": "tab", "predicted": "tab", "count": 3},
            {"true": "tab", "predicted": "pitch_link", "count": 1},
            {"true": "pitch_link", "predicted": "pitch_link", "count": 4}]}"#;
        let sweep = r#"{"holdout": "h", "axes": [{"label": "sensor noise, in/s", "points": [
            {"value": 0, "kind_accuracy": 1, "blade_accuracy": 1, "right_correction": 1},
            {"value": 0.05, "kind_accuracy": 0.5, "blade_accuracy": 0.75, "right_correction": 0.5}]}]}"#;
        vec![
            Evaluation::parse("scores.json", scores).unwrap(),
            Evaluation::parse("sweep.json", sweep).unwrap(),
        ]
    }

    fn report_of(cases: &[CaseRecord], rows: &[HarmonicRecord]) -> Report {
        build(
            "sample",
            &Provenance::default(),
            cases,
            rows,
            &evaluations(),
            &Options::default(),
        )
    }

    /// The attribute values of `attr` in an SVG text.
    fn attrs(svg: &str, attr: &str) -> Vec<String> {
        let doc = roxmltree::Document::parse(svg).expect("the SVG parses");
        doc.descendants()
            .filter_map(|n| n.attribute(attr).map(str::to_string))
            .collect()
    }

    /// The page is well-formed XML with every section; every figure's SVG parses, has data,
    /// and every value its marks carry is one of its table's; no NaN or inf anywhere.
    #[test]
    fn the_page_has_every_section_and_every_figure_shows_its_table() {
        let (cases, rows) = small().records();
        let r = report_of(&cases, &rows);
        let page = r.to_html();
        let doc = roxmltree::Document::parse_with_options(
            &page,
            roxmltree::ParsingOptions {
                allow_dtd: true,
                ..Default::default()
            },
        )
        .expect("the page is well-formed XML");
        let ids: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("section"))
            .filter_map(|n| n.attribute("id"))
            .collect();
        assert_eq!(
            ids,
            [
                "provenance",
                "featuremaps",
                "harmonics",
                "trends",
                "clock",
                "severity",
                "carpets",
                "evaluation"
            ]
        );
        for s in &r.sections {
            if !["provenance", "featuremaps", "carpets"].contains(&s.id) {
                assert!(!s.figures.is_empty(), "section {} has figures", s.id);
            }
        }
        let mut seen = std::collections::HashSet::new();
        for f in r.figures() {
            assert!(seen.insert(f.id.clone()), "figure id {} is unique", f.id);
            assert!(!f.data.is_empty(), "{} shows something", f.id);
            let table: std::collections::HashSet<String> =
                f.data.iter().map(|d| d.value.to_string()).collect();
            for attr in ["data-value", "data-y", "data-magnitude"] {
                for v in attrs(&f.svg, attr) {
                    assert!(table.contains(&v), "{}: {attr} {v} is in its table", f.id);
                }
            }
            for d in &f.data {
                assert!(d.value.is_finite() && d.scale.is_finite() && d.scale > 0.0);
            }
        }
        for bad in ["NaN", "inf\"", ">inf<", "-inf"] {
            assert!(!page.contains(bad), "the page has no {bad}");
        }
    }

    /// Every change is taken from the baseline of the faulted case's own condition, and every
    /// value is the quantity of the dataset rows it names.
    #[test]
    fn every_value_is_its_rows_quantity_against_its_own_baseline() {
        let (cases, rows) = small().records();
        let r = report_of(&cases, &rows);
        let case = |id: &str| cases.iter().find(|c| c.case_id == id).unwrap();
        let row = |id: &str, d: &Datum| {
            rows.iter()
                .filter(|h| {
                    h.case_id == id
                        && h.source == d.source
                        && h.component == d.component
                        && h.blade == d.blade
                        && h.harmonic == d.harmonic
                })
                .collect::<Vec<_>>()
        };
        let mut checked = 0;
        for d in r.figures().flat_map(|f| &f.data) {
            let Some(id) = &d.case_id else { continue };
            if let Some(b) = &d.baseline_case_id {
                let (c, b) = (case(id), case(b));
                assert!(b.fault_kind.is_none() && b.condition_id == c.condition_id);
            }
            // The row of that key and unit gives the value.
            let ok = row(id, d).iter().filter(|h| h.unit == d.unit).any(|h| {
                let base = d.baseline_case_id.as_ref().map(|b| row(b, d));
                let bh = base
                    .as_ref()
                    .and_then(|v| v.iter().find(|x| x.unit == h.unit).copied());
                figures_value(d.quantity, h, bh).is_some_and(|v| {
                    (v / d.scale - d.value).abs() <= 1e-12 * d.value.abs().max(1.0)
                })
            });
            assert!(ok, "{d:?} is its rows' value");
            checked += 1;
        }
        assert!(checked > 400, "{checked} values checked");
    }

    fn figures_value(q: Quantity, h: &HarmonicRecord, b: Option<&HarmonicRecord>) -> Option<f64> {
        // Written again here, from the schema's definitions, not taken from figures.rs.
        let m = |h: &HarmonicRecord| (h.cos * h.cos + h.sin * h.sin).sqrt();
        Some(match q {
            Quantity::Magnitude => m(h),
            Quantity::PhaseDeg => h.sin.atan2(h.cos) * 180.0 / std::f64::consts::PI,
            Quantity::Cos => h.cos,
            Quantity::ChangeMagnitude => {
                let b = b?;
                ((h.cos - b.cos).powi(2) + (h.sin - b.sin).powi(2)).sqrt()
            }
            Quantity::ChangePhaseDeg => {
                let b = b?;
                (h.sin - b.sin).atan2(h.cos - b.cos) * 180.0 / std::f64::consts::PI
            }
            Quantity::MagnitudeChangePct => 100.0 * (m(h) / m(b?) - 1.0),
            Quantity::Evaluation => return None,
        })
    }

    /// A case that did not converge and a condition whose baseline failed are said, listed
    /// and left out; no figure is empty or draws them.
    #[test]
    fn failed_cases_and_missing_baselines_are_said_and_left_out() {
        let (mut cases, rows) = small().records();
        let failed = cases
            .iter()
            .position(|c| c.fault_name == "tab" && c.speed_kt == Some(80.0))
            .unwrap();
        cases[failed].status = "not_converged".into();
        cases[failed].message = Some("trim did not converge in 30 iterations".into());
        let base120 = cases
            .iter()
            .position(|c| c.fault_kind.is_none() && c.speed_kt == Some(120.0))
            .unwrap();
        cases[base120].status = "failed".into();
        let r = report_of(&cases, &rows);
        let prov = &r.sections[0];
        assert!(
            prov.notes.iter().any(|n| n.contains("did not converge")),
            "{:?}",
            prov.notes
        );
        assert!(
            prov.notes
                .iter()
                .any(|n| n.contains("no converged baseline") && n.contains("120 kt")),
            "{:?}",
            prov.notes
        );
        let page = r.to_html();
        assert!(page.contains("trim did not converge in 30 iterations"));
        let left: Vec<&str> = cases
            .iter()
            .filter(|c| c.status != "converged" || c.speed_kt == Some(120.0))
            .map(|c| c.case_id.as_str())
            .collect();
        for f in r.figures() {
            assert!(!f.data.is_empty(), "{} is not empty", f.id);
            for d in &f.data {
                assert!(
                    !d.case_id.as_deref().is_some_and(|id| left.contains(&id)),
                    "{} draws {:?}, which has no signature",
                    f.id,
                    d.case_id
                );
            }
        }
        // Nothing converged with a baseline: every per-fault section says so.
        let mut none = cases.clone();
        for c in none.iter_mut().filter(|c| c.fault_kind.is_none()) {
            c.status = "failed".into();
        }
        let r = report_of(&none, &rows);
        for s in &r.sections[1..6] {
            assert!(s.figures.is_empty() && !s.notes.is_empty(), "{}", s.id);
        }
    }

    /// Two conditions at the same speeds (sea level and 5,000 ft) are two regimes: no figure
    /// mixes them (each value's label is drawn once) and every change is against the
    /// baseline of its own condition.
    #[test]
    fn conditions_at_one_speed_are_not_mixed() {
        let (mut cases, mut rows) = small().records();
        let n = cases.len();
        for i in 0..n {
            let mut c = cases[i].clone();
            let old = c.case_id.clone();
            c.case_id = format!("{old}-alt");
            c.condition_id = format!("{}-alt", c.condition_id);
            c.altitude_ft = Some(5000.0);
            let more: Vec<HarmonicRecord> = rows
                .iter()
                .filter(|h| h.case_id == old)
                .map(|h| HarmonicRecord {
                    case_id: c.case_id.clone(),
                    cos: 2.0 * h.cos + 0.01,
                    sin: 0.5 * h.sin,
                    ..h.clone()
                })
                .collect();
            rows.extend(more);
            cases.push(c);
        }
        let r = report_of(&cases, &rows);
        let case = |id: &str| cases.iter().find(|c| c.case_id == id).unwrap();
        for f in r.figures() {
            let mut labels = std::collections::HashSet::new();
            let mut altitudes = std::collections::HashSet::new();
            for d in &f.data {
                assert!(labels.insert(&d.label), "{}: {} drawn twice", f.id, d.label);
                if let Some(id) = &d.case_id {
                    altitudes.insert(case(id).altitude_ft.map(|a| a as i64));
                    if let Some(b) = &d.baseline_case_id {
                        assert_eq!(case(b).condition_id, case(id).condition_id, "{}", f.id);
                    }
                }
            }
            assert!(altitudes.len() <= 1, "{} mixes altitudes", f.id);
        }
        // The feature maps have a table per condition: six.
        let maps = &r.sections[1];
        assert_eq!(
            maps.html.iter().filter(|h| h.starts_with("<h3>")).count(),
            6
        );
        assert!(maps.html.iter().any(|h| h.contains("5000 ft")));
    }

    /// Flap inputs on a grid draw one carpet per harmonic, zero at the flap at rest.
    #[test]
    fn flap_inputs_draw_carpets_against_the_flap_at_rest() {
        let s = Sample {
            speeds: vec![100.0],
            severities: vec![],
            faults: vec![],
            draws: 0,
            blades: 4,
        };
        let (proto, proto_rows) = s.records();
        let mut cases = Vec::new();
        let mut rows = Vec::new();
        let mut k = 0;
        for &c in &[-1.0, 0.0, 1.0] {
            for &sn in &[-1.0, 0.0, 1.0] {
                let mut case = proto[0].clone();
                case.case_id = format!("flap{k}");
                case.condition_id = format!("cond{k}");
                case.flap_harmonic = Some(4);
                (case.flap_cos_deg, case.flap_sin_deg) = (Some(c), Some(sn));
                for h in &proto_rows {
                    let mut h = h.clone();
                    h.case_id = case.case_id.clone();
                    if h.source == "hub" && h.harmonic == 4 {
                        h.cos *= 1.0 + 0.2 * c + 0.1 * sn;
                        h.sin *= 1.0 + 0.2 * c + 0.1 * sn;
                    }
                    rows.push(h);
                }
                cases.push(case);
                k += 1;
            }
        }
        let r = report_of(&cases, &rows);
        let carpets = r.sections.iter().find(|s| s.id == "carpets").unwrap();
        assert_eq!(carpets.figures.len(), 1);
        let f = &carpets.figures[0];
        assert_eq!(f.data.len(), 27, "3 forces x 9 cells");
        let at = |label: &str| f.data.iter().find(|d| d.label == label).unwrap().value;
        assert_eq!(at("fz at cos 0 sin 0"), 0.0);
        assert!((at("fz at cos 1 sin 0") - 20.0).abs() < 1e-9);
        assert!((at("fx at cos -1 sin -1") + 30.0).abs() < 1e-9);
        assert_eq!(attrs(&f.svg, "data-value").len(), 27);
        let table: std::collections::HashSet<String> =
            f.data.iter().map(|d| d.value.to_string()).collect();
        for attr in ["data-value", "data-y", "data-magnitude"] {
            for v in attrs(&f.svg, attr) {
                assert!(table.contains(&v), "{attr} {v} is in the carpet's table");
            }
        }
    }

    #[test]
    fn slugs_are_ids_and_file_names() {
        assert_eq!(slug("Pitch link / -1.5 deg"), "pitch-link-1-5-deg");
        assert_eq!(slug("../.."), "x");
        assert_eq!(slug("trim_tab"), "trim-tab");
    }
}
