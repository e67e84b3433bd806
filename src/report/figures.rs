//! The report's sections, each from the indexed records.

use std::collections::{BTreeMap, BTreeSet};

use super::evaluation::Evaluation;
use super::{
    Data, Datum, Figure, Options, Quantity, Regime, Section, fault_label, first_blade, most_severe,
    slug,
};
use crate::classify::quantity;
use crate::dataset::read::{CaseRecord, HarmonicRecord, Provenance};
use crate::plot::bars::{BarChart, BarPanel, BarSeries};
use crate::plot::esc;
use crate::plot::heatmap::Carpet;
use crate::plot::polar::{ClockChart, ClockSeries, ClockVector};
use crate::plot::{LinePlot, PALETTE, Series, Style, okabe_ito};

/// Fault entries drawn at most per section (a campaign of more is summarised by its feature
/// maps; the rest are named in a note).
const MAX_FAULTS: usize = 40;
/// Series of one trend plot at most (two rounds of the palette).
const MAX_SERIES: usize = 14;
/// Feature-map rows at most (the rest of the regimes are named in a note).
const MAX_MAP_ROWS: usize = 1500;
/// Non-converged cases listed at most.
const MAX_LISTED: usize = 200;

fn magnitude(h: &HarmonicRecord) -> f64 {
    h.cos.hypot(h.sin)
}

fn phase_deg(h: &HarmonicRecord) -> f64 {
    h.sin.atan2(h.cos).to_degrees()
}

/// The value of `q` from a case's row and, for a change, its baseline's; None when it is not
/// a finite number.
fn value_of(q: Quantity, h: &HarmonicRecord, base: Option<&HarmonicRecord>) -> Option<f64> {
    let v = match (q, base) {
        (Quantity::Magnitude, _) => magnitude(h),
        (Quantity::PhaseDeg, _) => phase_deg(h),
        (Quantity::Cos, _) => h.cos,
        (Quantity::ChangeMagnitude, Some(b)) => (h.cos - b.cos).hypot(h.sin - b.sin),
        (Quantity::ChangePhaseDeg, Some(b)) => (h.sin - b.sin).atan2(h.cos - b.cos).to_degrees(),
        (Quantity::MagnitudeChangePct, Some(b)) => 100.0 * (magnitude(h) / magnitude(b) - 1.0),
        _ => return None,
    };
    v.is_finite().then_some(v)
}

/// The datum of `q` for a case's row (and its baseline's), divided by `scale`.
fn datum(
    label: String,
    case: &CaseRecord,
    baseline: Option<&CaseRecord>,
    h: &HarmonicRecord,
    base: Option<&HarmonicRecord>,
    q: Quantity,
    scale: f64,
) -> Option<Datum> {
    let value = value_of(q, h, base)? / scale;
    value.is_finite().then(|| Datum {
        label,
        case_id: Some(case.case_id.clone()),
        baseline_case_id: baseline.map(|b| b.case_id.clone()),
        source: h.source.clone(),
        component: h.component.clone(),
        blade: h.blade,
        harmonic: h.harmonic,
        unit: h.unit.clone(),
        quantity: q,
        scale,
        value,
    })
}

/// (lo, hi) of a plot axis around `values` (and zero when `with_zero`), padded.
fn axis(values: impl Iterator<Item = f64>, with_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if with_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.08 * span
    } else {
        0.5 * hi.abs().max(1.0)
    };
    (
        if with_zero && lo == 0.0 {
            0.0
        } else {
            lo - pad
        },
        hi + pad,
    )
}

/// A table of text; `head` empty: no header row (a list of facts).
fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table class=\"facts\">\n");
    if !head.is_empty() {
        s.push_str("<tr>");
        for h in head {
            s.push_str(&format!("<th>{}</th>", esc(h)));
        }
        s.push_str("</tr>\n");
    }
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            s.push_str(&format!("<td>{}</td>", esc(c)));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    s
}

/// The campaign's `description`, when its text has one.
fn description(campaign: &str) -> Option<String> {
    let t: toml::Table = campaign.parse().ok()?;
    t.get("description")?.as_str().map(str::to_string)
}

pub(super) fn provenance(name: &str, p: &Provenance, data: &Data) -> Section {
    let mut sec = Section::new("provenance", "Provenance");
    let cases = data.cases;
    let mut status: BTreeMap<&str, usize> = BTreeMap::new();
    for c in cases {
        *status.entry(c.status.as_str()).or_default() += 1;
    }
    let converged = status.get("converged").copied().unwrap_or(0);
    if let Some(d) = p.campaign_text.as_deref().and_then(description) {
        sec.paragraphs.push(d);
    }
    let show = |v: &Option<String>| v.clone().unwrap_or_else(|| "not recorded".into());
    let mut facts = vec![
        vec!["dataset".into(), name.to_string()],
        vec!["campaign".into(), show(&p.campaign_name)],
        vec!["campaign hash".into(), show(&p.campaign_hash)],
        vec![
            "written by".into(),
            match (&p.crate_version, &p.git_commit) {
                (Some(v), Some(c)) => format!("rotorfault {v} (commit {c})"),
                (Some(v), None) => format!("rotorfault {v}"),
                _ => "not recorded".into(),
            },
        ],
        vec![
            "files written (newest modification time)".into(),
            p.written_unix_s
                .map(crate::dataset::lock::utc)
                .unwrap_or_else(|| "not recorded".into()),
        ],
        vec![
            "cases".into(),
            match p.plan_cases {
                Some(n) => format!("{} of {n} planned", cases.len()),
                None => cases.len().to_string(),
            },
        ],
        vec![
            "status".into(),
            status
                .iter()
                .map(|(s, n)| format!("{s} {n}"))
                .collect::<Vec<_>>()
                .join(", "),
        ],
        vec![
            "files".into(),
            format!(
                "{} (cases and harmonics){}",
                p.files,
                p.shard_count
                    .map(|n| format!(", {n} shard(s)"))
                    .unwrap_or_default()
            ),
        ],
        vec![
            "finalized".into(),
            if p.finalized {
                "yes: every file checked, _SUCCESS written".into()
            } else {
                "no (run `rotorfault finalize`)".into()
            },
        ],
    ];
    let rotors: BTreeSet<&str> = cases.iter().map(|c| c.rotor.as_str()).collect();
    facts.push(vec![
        "rotor".into(),
        rotors.into_iter().collect::<Vec<_>>().join(", "),
    ]);
    let regimes: BTreeSet<Regime> = cases.iter().map(Regime::of).collect();
    let speeds: BTreeSet<i64> = regimes.iter().filter_map(|r| r.speed).collect();
    facts.push(vec![
        "speeds, kt".into(),
        speeds
            .iter()
            .map(|s| crate::input::show_number(*s as f64 / 100.0))
            .collect::<Vec<_>>()
            .join(", "),
    ]);
    facts.push(vec!["flight conditions".into(), regimes.len().to_string()]);
    sec.html.push(table(&[], &facts));
    if !p.finalized {
        sec.notes.push(
            "The dataset was not finalized: its files may be partial, or may have changed since finalize checked them."
                .into(),
        );
    }
    if let (Some(plan), n) = (p.plan_cases, cases.len())
        && n < plan
    {
        sec.notes.push(format!(
            "{} of the {plan} planned cases are missing.",
            plan - n
        ));
    }
    // The fault entries.
    let mut entries: Vec<Vec<String>> = Vec::new();
    for fname in &data.fault_names {
        let of: Vec<&CaseRecord> = cases.iter().filter(|c| c.fault_name == *fname).collect();
        let sev: BTreeSet<String> = of
            .iter()
            .filter_map(|c| c.severity)
            .map(crate::input::show_number)
            .collect();
        let blades: BTreeSet<&str> = of.iter().map(|c| c.fault_blades.as_str()).collect();
        entries.push(vec![
            fname.to_string(),
            of[0].fault_kind.to_string(),
            of.len().to_string(),
            format!(
                "{} {}",
                sev.into_iter().collect::<Vec<_>>().join(", "),
                of[0].severity_unit.clone().unwrap_or_default()
            ),
            blades.into_iter().collect::<Vec<_>>().join("; "),
            of.iter()
                .filter(|c| c.status == "converged")
                .count()
                .to_string(),
        ]);
    }
    if !entries.is_empty() {
        sec.html.push(table(
            &[
                "fault",
                "kind",
                "cases",
                "severities",
                "blades",
                "converged",
            ],
            &entries,
        ));
    }
    // What did not converge, and why.
    let failed: Vec<&CaseRecord> = cases.iter().filter(|c| c.status != "converged").collect();
    if !failed.is_empty() {
        sec.notes.push(format!(
            "{} of {} cases did not converge or failed ({} converged); they are listed below and left out of every figure.",
            failed.len(),
            cases.len(),
            converged
        ));
        let rows: Vec<Vec<String>> = failed
            .iter()
            .take(MAX_LISTED)
            .map(|c| {
                vec![
                    c.case_id.clone(),
                    fault_label(c),
                    data.label(&Regime::of(c)),
                    c.status.clone(),
                    c.message.clone().unwrap_or_default(),
                ]
            })
            .collect();
        let mut t = table(&["case", "fault", "condition", "status", "why"], &rows);
        if failed.len() > MAX_LISTED {
            t.push_str(&format!(
                "<p>{}</p>\n",
                esc(&format!(
                    "and {} more (`SELECT * FROM cases WHERE status <> 'converged'`)",
                    failed.len() - MAX_LISTED
                ))
            ));
        }
        sec.html.push(format!(
            "<details class=\"failed\"><summary>cases that did not converge ({})</summary>\n{t}</details>\n",
            failed.len()
        ));
    }
    // Faulted cases without a baseline to compare with.
    let orphans: Vec<&CaseRecord> = cases
        .iter()
        .filter(|c| !c.fault_kind.is_none() && c.status == "converged")
        .filter(|c| !data.baseline.contains_key(c.condition_id.as_str()))
        .collect();
    if !orphans.is_empty() {
        let conds: BTreeSet<String> = orphans.iter().map(|c| data.label(&Regime::of(c))).collect();
        sec.notes.push(format!(
            "{} converged faulted case(s) have no converged baseline (the fault-free case of their condition), so no signature: {}. They are left out of the feature maps and figures.",
            orphans.len(),
            conds.into_iter().collect::<Vec<_>>().join("; ")
        ));
    }
    if let Some(c) = &p.conventions {
        sec.paragraphs.push(format!("Conventions: {c}"));
    }
    if let Some(t) = &p.campaign_text {
        sec.html.push(format!(
            "<details><summary>the campaign file</summary>\n<pre>{}</pre>\n</details>\n",
            esc(t)
        ));
    }
    sec
}

pub(super) fn featuremaps(data: &Data, o: &Options) -> Section {
    use crate::diagnose::featuremap;
    let mut sec = Section::new("featuremaps", "Feature maps (seed 000 Tables 6-9)");
    let sigs = crate::diagnose::signatures::signatures(data.cases, data.harmonics, &o.thresholds);
    let sigs: Vec<_> = sigs
        .into_iter()
        .filter(|s| s.case.flap_harmonic.is_none())
        .collect();
    if sigs.is_empty() {
        sec.notes.push(nothing_to_compare(data));
        return sec;
    }
    sec.paragraphs.push(
        "Each row is a faulted case against the baseline of its condition; each cell lists the harmonics whose change is not negligible under the thresholds (seed 000 Table 4 unless the report was given others): n-o moderate, n-● significant, nφ-● significant phase change only, - none. Cells are shaded by their strongest class: pale yellow moderate, orange significant."
            .into(),
    );
    // Grouped by regime without copying a signature: sorted, then contiguous runs.
    let mut sigs = sigs;
    sigs.sort_by_key(|s| Regime::of(&s.case));
    let mut by_regime: Vec<(Regime, &[crate::diagnose::signatures::Signature])> = Vec::new();
    let mut start = 0;
    for i in 1..=sigs.len() {
        if i == sigs.len() || Regime::of(&sigs[i].case) != Regime::of(&sigs[start].case) {
            by_regime.push((Regime::of(&sigs[start].case), &sigs[start..i]));
            start = i;
        }
    }
    let mut shown = 0;
    let mut left = Vec::new();
    for &(r, group) in &by_regime {
        if shown + group.len() > MAX_MAP_ROWS && shown > 0 {
            left.push(data.label(&r));
            continue;
        }
        shown += group.len();
        let rows = featuremap::build(group, &featuremap::Filter::default());
        sec.html.push(format!(
            "<h3>{}</h3>\n{}",
            esc(&format!(
                "{} ({} faulted cases)",
                data.label(&r),
                group.len()
            )),
            featuremap::to_html_fragment(&rows)
        ));
    }
    if !left.is_empty() {
        sec.notes.push(format!(
            "{} more flight condition(s) not mapped here, to keep the page readable: {} (`rotorfault featuremap DATASET --speed-kt V`).",
            left.len(),
            left.join("; ")
        ));
    }
    if o.compare_seed000 {
        let rows = featuremap::build(&sigs, &featuremap::Filter::default());
        let cells = featuremap::compare_seed000(&rows);
        if cells.is_empty() {
            sec.notes.push(
                "--compare seed000: the dataset has none of seed 000's rows (hover or mu = 0.3 at the seed's severities)."
                    .into(),
            );
        } else {
            sec.html.push(format!(
                "<h3>Against seed 000</h3>\n{}",
                featuremap::comparison_to_html_fragment(&cells)
            ));
        }
    }
    sec
}

/// Why a dataset has no signature: no faulted case (flap inputs aside), none converged, or
/// no converged baseline for those that did.
fn nothing_to_compare(data: &Data) -> String {
    let faulted: Vec<&CaseRecord> = data
        .cases
        .iter()
        .filter(|c| !c.fault_kind.is_none() && c.flap_harmonic.is_none())
        .collect();
    if faulted.is_empty() {
        "The dataset has no faulted case (flap inputs aside): there is no signature to draw.".into()
    } else if !faulted.iter().any(|c| c.status == "converged") {
        format!(
            "None of the dataset's {} faulted cases converged: there is no signature to draw.",
            faulted.len()
        )
    } else {
        "No converged faulted case has a converged baseline (the fault-free case of its condition): there is no signature to draw."
            .into()
    }
}

/// The reference regime of a per-fault section, or the section with a note saying there is
/// none.
fn reference(data: &Data, o: &Options, sec: &mut Section) -> Option<Regime> {
    match data.reference_regime(o.speed_kt) {
        Some((r, note)) => {
            if let Some(n) = note {
                sec.notes.push(n);
            }
            Some(r)
        }
        None => {
            sec.notes.push(nothing_to_compare(data));
            None
        }
    }
}

/// The fault entries a section draws, with a note naming those it leaves out.
fn drawn_faults<'a>(data: &Data<'a>, sec: &mut Section) -> Vec<&'a str> {
    if data.fault_names.len() > MAX_FAULTS {
        sec.notes.push(format!(
            "{} fault entries: the first {MAX_FAULTS} are drawn; the feature maps list every one.",
            data.fault_names.len()
        ));
    }
    data.fault_names.iter().take(MAX_FAULTS).copied().collect()
}

pub(super) fn harmonics(data: &Data, o: &Options) -> Section {
    let mut sec = Section::new(
        "harmonics",
        "Harmonics of every fault, baseline beside damaged (seed 000 Figs. 5-27)",
    );
    let Some(r) = reference(data, o, &mut sec) else {
        return sec;
    };
    sec.paragraphs.push(format!(
        "At {}: for each fault entry its most severe case, the faulty blade's tip response and the fixed-frame hub loads at harmonics 1 to {}, magnitude and phase (the harmonic is magnitude cos(n psi - phase), psi the faulty blade's own azimuth for the tip and blade 1's for the hub), the baseline (blue) beside the damaged rotor (vermilion). Another speed: `rotorfault report DATASET --speed-kt V`.",
        data.label(&r),
        o.max_harmonic
    ));
    for name in drawn_faults(data, &mut sec) {
        let cases = data.fault_cases(name, r);
        let Some((c, b)) = most_severe(&cases) else {
            sec.notes.push(format!(
                "{name}: no converged case with a converged baseline at {}: not drawn.",
                data.label(&r)
            ));
            continue;
        };
        let blade = first_blade(c);
        let tip_what = match blade {
            Some(k) => format!("tip response of blade {k}"),
            None => "tip response".into(),
        };
        for (source, what, blade) in [
            ("tip", tip_what.as_str(), blade),
            ("hub", "hub loads", None),
        ] {
            for q in [Quantity::Magnitude, Quantity::PhaseDeg] {
                if let Some(f) = bar_figure(data, (c, b), source, blade, q, o.max_harmonic, what) {
                    sec.figures.push(f);
                }
            }
        }
    }
    sec
}

/// A bar chart of a source's components (panels) at harmonics 1..=max (categories), the
/// baseline beside the damaged case.
fn bar_figure(
    data: &Data,
    (c, b): (&CaseRecord, &CaseRecord),
    source: &str,
    blade: Option<u32>,
    q: Quantity,
    max: u32,
    what: &str,
) -> Option<Figure> {
    let comps = data.components(source);
    let top = comps
        .iter()
        .flat_map(|(comp, unit)| {
            (1..=max).filter(|&n| data.row(&c.case_id, source, comp, unit, blade, n).is_some())
        })
        .max()?;
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let phase = q == Quantity::PhaseDeg;
    for (comp, unit) in &comps {
        // A phase is drawn only where its harmonic is above rounding: 1e-6 of the panel's
        // largest magnitude (an axisymmetric baseline's non-Nb harmonics are rounding, and
        // their phases are noise).
        let largest = [b, c]
            .iter()
            .flat_map(|case| {
                (1..=top).filter_map(|n| data.row(&case.case_id, source, comp, unit, blade, n))
            })
            .map(magnitude)
            .fold(0.0, f64::max);
        let mut series = Vec::new();
        for (who, case, color) in [
            ("baseline", b, okabe_ito::BLUE),
            ("damaged", c, okabe_ito::VERMILION),
        ] {
            let values = (1..=top)
                .map(|n| {
                    let h = data.row(&case.case_id, source, comp, unit, blade, n)?;
                    if phase && magnitude(h) <= 1e-6 * largest {
                        return None;
                    }
                    let d = datum(format!("{comp} {n}/rev {who}"), case, None, h, None, q, 1.0)?;
                    let v = d.value;
                    rows.push(d);
                    Some(v)
                })
                .collect();
            series.push(BarSeries {
                name: who.into(),
                color: color.into(),
                values,
            });
        }
        panels.push(BarPanel {
            title: format!("{comp}, {}", if phase { "deg" } else { unit }),
            categories: (1..=top).map(|n| format!("{n}/rev")).collect(),
            series,
            limit: None,
        });
    }
    if rows.is_empty() {
        return None;
    }
    let label = fault_label(c);
    let chart = BarChart {
        title: format!(
            "{label}: {what}, {}",
            if phase { "phase" } else { "magnitude" }
        ),
        y_label: if phase {
            "phase, deg".into()
        } else {
            "magnitude (unit in the panel title)".into()
        },
        limit_label: String::new(),
        panels,
        notes: Vec::new(),
        from_zero: !phase,
        value_labels: false,
    };
    Some(Figure {
        wide: false,
        id: format!(
            "harmonics-{}-{}-{source}-{}",
            slug(&c.fault_name),
            slug(&c.case_id),
            if phase { "phase" } else { "magnitude" }
        ),
        caption: format!(
            "{label} ({}), {what}: {} of harmonics 1-{top}, baseline case {} beside case {}.{}",
            data.label(&Regime::of(c)),
            if phase { "phase" } else { "magnitude" },
            b.case_id,
            c.case_id,
            if phase {
                " A harmonic below 1e-6 of its panel's largest has no phase bar (rounding)."
            } else {
                ""
            }
        ),
        svg: chart.to_svg(),
        data: rows,
    })
}

/// The station components with velocity rows (in/s: the RT&B measure, which the thresholds
/// are in).
fn velocity_stations<'a>(data: &Data<'a>) -> Vec<(&'a str, &'a str)> {
    let mut v = data.components("station");
    v.retain(|(_, u)| *u == "in/s");
    v
}

/// [`velocity_stations`], else the stations' acceleration rows.
fn stations<'a>(data: &Data<'a>) -> Vec<(&'a str, &'a str)> {
    let v = velocity_stations(data);
    if v.is_empty() {
        data.components("station")
    } else {
        v
    }
}

pub(super) fn trends(data: &Data, o: &Options) -> Section {
    let mut sec = Section::new(
        "trends",
        "Seat vibration and track against speed (seed 001 style)",
    );
    let Some(r) = reference(data, o, &mut sec) else {
        return sec;
    };
    let base = r.without_speed();
    let same = |c: &CaseRecord| Regime::of(c).without_speed() == base;
    let speeds: BTreeSet<i64> = data
        .signature_cases()
        .filter(|(c, _)| same(c))
        .filter_map(|(c, _)| Regime::of(c).speed)
        .collect();
    let cond = {
        let l = data.label(&base);
        l.strip_prefix("speed not recorded, ")
            .or(l.strip_prefix("speed not recorded"))
            .unwrap_or(&l)
            .to_string()
    };
    if speeds.len() < 2 {
        sec.paragraphs.push(format!(
            "The dataset's faulted cases{} are at one speed: there is no trend against speed to draw.",
            if cond.is_empty() {
                String::new()
            } else {
                format!(" ({cond})")
            }
        ));
        return sec;
    }
    let faults = drawn_faults(data, &mut sec);
    // Per fault entry the severity and blades drawn: its most severe over every speed.
    let mut drawn: Vec<(String, Option<f64>, String)> = Vec::new();
    for name in &faults {
        let all: Vec<_> = data
            .signature_cases()
            .filter(|(c, _)| c.fault_name == *name && same(c))
            .collect();
        if let Some((c, _)) = most_severe(&all) {
            drawn.push((name.to_string(), c.severity, c.fault_blades.clone()));
        }
    }
    if drawn.len() > MAX_SERIES {
        sec.notes.push(format!(
            "{} fault entries: the first {MAX_SERIES} are drawn against speed.",
            drawn.len()
        ));
        drawn.truncate(MAX_SERIES);
    }
    sec.paragraphs.push(format!(
        "{}: for each fault entry its most severe case at every speed (the same severity and blades throughout), beside the baseline. Seat vibration is the station's velocity harmonic; track is the faulty blade's deviation from the rotor's mean at the tracker (signed: flap up, lag toward the leading edge).",
        if cond.is_empty() { "Every condition".to_string() } else { cond.clone() }
    ));
    let speed_list: Vec<i64> = speeds.into_iter().collect();
    let case_at = |name: &str, sev: Option<f64>, blades: &str, s: i64| -> Option<&CaseRecord> {
        data.signature_cases().map(|(c, _)| c).find(|c| {
            c.fault_name == name
                && c.severity == sev
                && c.fault_blades == blades
                && same(c)
                && Regime::of(c).speed == Some(s)
        })
    };
    let baseline_at = |s: i64| -> Option<&CaseRecord> {
        data.cases.iter().find(|c| {
            c.fault_kind.is_none()
                && c.status == "converged"
                && c.flap_harmonic.is_none()
                && same(c)
                && Regime::of(c).speed == Some(s)
        })
    };
    let nb = data.blades;
    let mut harmonics_drawn = vec![1];
    if nb > 1 {
        harmonics_drawn.push(nb);
    }
    for (comp, unit) in stations(data) {
        for &n in &harmonics_drawn {
            let mut rows = Vec::new();
            let mut series = Vec::new();
            let mut line = |name: String, cases: Vec<(i64, Option<&CaseRecord>)>| {
                let mut pts = Vec::new();
                for (s, c) in cases {
                    let Some(c) = c else { continue };
                    let Some(h) = data.row(&c.case_id, "station", comp, unit, None, n) else {
                        continue;
                    };
                    if let Some(d) = datum(
                        format!(
                            "{name} at {} kt",
                            crate::input::show_number(s as f64 / 100.0)
                        ),
                        c,
                        None,
                        h,
                        None,
                        Quantity::Magnitude,
                        1.0,
                    ) {
                        pts.push((s as f64 / 100.0, d.value));
                        rows.push(d);
                    }
                }
                series.push(Series {
                    name,
                    points: pts,
                    style: Style::LineMarkers,
                    color: None,
                });
            };
            line(
                "baseline".into(),
                speed_list.iter().map(|&s| (s, baseline_at(s))).collect(),
            );
            for (name, sev, blades) in &drawn {
                line(
                    short_label(name, *sev, blades),
                    speed_list
                        .iter()
                        .map(|&s| (s, case_at(name, *sev, blades, s)))
                        .collect(),
                );
            }
            if rows.is_empty() {
                continue;
            }
            let x = axis(speed_list.iter().map(|&s| s as f64 / 100.0), true);
            let y = axis(rows.iter().map(|d| d.value), true);
            let id = format!("trend-station-{}-{n}", slug(comp));
            sec.figures.push(line_figure(
                id,
                format!(
                    "{n}/rev vibration at station {comp} against speed ({}).",
                    if cond.is_empty() {
                        "all conditions"
                    } else {
                        &cond
                    }
                ),
                LinePlot {
                    title: format!("{n}/rev vibration at {comp}"),
                    x_label: "speed, kt".into(),
                    y_label: format!("{n}/rev magnitude, {unit}"),
                    x_range: x,
                    y_range: y,
                    series,
                    annotations: Vec::new(),
                },
                rows,
            ));
        }
    }
    // Track of the faulty blade.
    for (comp, unit) in data.components("track") {
        let mut rows = Vec::new();
        let mut series = Vec::new();
        for (name, sev, blades) in &drawn {
            let blade = super::first_of(blades);
            let mut pts = Vec::new();
            for &s in &speed_list {
                let Some(c) = case_at(name, *sev, blades, s) else {
                    continue;
                };
                let Some(h) = data.row(&c.case_id, "track", comp, unit, blade, 0) else {
                    continue;
                };
                if let Some(d) = datum(
                    format!(
                        "{} at {} kt",
                        short_label(name, *sev, blades),
                        crate::input::show_number(s as f64 / 100.0)
                    ),
                    c,
                    None,
                    h,
                    None,
                    Quantity::Cos,
                    1.0,
                ) {
                    pts.push((s as f64 / 100.0, d.value));
                    rows.push(d);
                }
            }
            series.push(Series {
                name: short_label(name, *sev, blades),
                points: pts,
                style: Style::LineMarkers,
                color: None,
            });
        }
        if rows.is_empty() {
            continue;
        }
        let x = axis(speed_list.iter().map(|&s| s as f64 / 100.0), true);
        let m = rows.iter().map(|d| d.value.abs()).fold(0.0, f64::max);
        let y = axis([-m, m].into_iter(), true);
        let id = format!("trend-track-{}", slug(comp));
        sec.figures.push(line_figure(
id,
format!(
                "{comp} track of each fault's (first) faulty blade against speed: its deviation from the rotor's mean."
            ),
LinePlot {
                title: format!("{comp} track of the faulty blade"),
                x_label: "speed, kt".into(),
                y_label: format!("{comp} track deviation, {unit}"),
                x_range: x,
                y_range: y,
                series,
                annotations: Vec::new(),
},
rows,
));
    }
    sec
}

/// A line plot as a figure: its clip path named after the figure, so that every plot of the
/// page has its own.
fn line_figure(id: String, caption: String, plot: LinePlot, data: Vec<Datum>) -> Figure {
    Figure {
        svg: plot.to_svg_with_id(&format!("clip-{id}")),
        id,
        caption,
        data,
        wide: false,
    }
}

/// "pitch_link -11 clicks (blade 1)".
fn short_label(name: &str, sev: Option<f64>, blades: &str) -> String {
    match sev {
        Some(v) => format!("{name} {} ({blades})", crate::input::show_number(v)),
        None => format!("{name} ({blades})"),
    }
}

pub(super) fn clock(data: &Data, o: &Options) -> Section {
    let mut sec = Section::new(
        "clock",
        "1/rev vibration change per blade position (RT&B clock charts)",
    );
    let Some(r) = reference(data, o, &mut sec) else {
        return sec;
    };
    let st = velocity_stations(data);
    if st.is_empty() {
        sec.paragraphs.push(
            "The dataset has no station velocity (a campaign with a fuselage writes it): no clock chart."
                .into(),
        );
        return sec;
    }
    let (moderate, _) = o
        .thresholds
        .pair(crate::classify::Measure::StationVelocityInS);
    let rotor = data
        .signature_cases()
        .find(|(c, _)| Regime::of(c) == r)
        .map_or("", |(c, _)| c.rotor.as_str());
    let aircraft = crate::diagnose::record::aircraft(rotor);
    let conventions = aircraft.map(crate::diagnose::record::Conventions::of);
    let hours = |phase: f64| match &conventions {
        Some(c) => c.clock_hours(phase, 1),
        None => phase.rem_euclid(360.0) / 30.0,
    };
    sec.paragraphs.push(format!(
        "At {}: for each fault entry at its largest severity, the change of each station's 1/rev velocity from the baseline, one vector per faulty blade (or blade set), as an RT&B phase meter shows it: the clock angle {}, the length the change's magnitude. The dashed circle is the moderate threshold ({} in/s). A fault that moves with the blade turns its vector by 12/Nb hours from one blade to the next.",
        data.label(&r),
        match &conventions {
            Some(c) => format!(
                "from the {}'s tach (blade 1 at azimuth {} deg when it fires), running with the rotor",
                c.rotor,
                crate::input::show_number(c.tach_azimuth_deg)
            ),
            None => format!(
                "is the phase in blade 1's azimuth over 30 deg (no phase-meter conventions on file for rotor {rotor:?})"
            ),
        },
        crate::input::show_number(moderate)
    ));
    for name in drawn_faults(data, &mut sec) {
        let cases = data.fault_cases(name, r);
        let Some((top, _)) = most_severe(&cases) else {
            continue;
        };
        // Every blade (set) at that severity, in blade order.
        let mut at: Vec<_> = cases
            .iter()
            .filter(|(c, _)| c.severity == top.severity)
            .copied()
            .collect();
        at.sort_by(|a, b| a.0.fault_blades.cmp(&b.0.fault_blades));
        let mut rows = Vec::new();
        let mut series = Vec::new();
        for (k, (comp, unit)) in st.iter().enumerate() {
            let mut vectors = Vec::new();
            for (c, b) in &at {
                let (Some(h), Some(bh)) = (
                    data.row(&c.case_id, "station", comp, unit, None, 1),
                    data.row(&b.case_id, "station", comp, unit, None, 1),
                ) else {
                    continue;
                };
                let label = format!("blade {}", c.fault_blades);
                let (Some(m), Some(p)) = (
                    datum(
                        format!("{comp} {label}: change magnitude"),
                        c,
                        Some(b),
                        h,
                        Some(bh),
                        Quantity::ChangeMagnitude,
                        1.0,
                    ),
                    datum(
                        format!("{comp} {label}: change phase"),
                        c,
                        Some(b),
                        h,
                        Some(bh),
                        Quantity::ChangePhaseDeg,
                        1.0,
                    ),
                ) else {
                    continue;
                };
                vectors.push(ClockVector {
                    label: format!("b{}", c.fault_blades),
                    hours: hours(p.value),
                    magnitude: m.value,
                });
                rows.push(m);
                rows.push(p);
            }
            if !vectors.is_empty() {
                series.push(ClockSeries {
                    name: comp.to_string(),
                    color: PALETTE[k % PALETTE.len()].into(),
                    filled: k % 2 == 0,
                    vectors,
                });
            }
        }
        if series.is_empty() {
            continue;
        }
        let label = match top.severity {
            Some(v) => format!(
                "{name} {} {}",
                crate::input::show_number(v),
                top.severity_unit.clone().unwrap_or_default()
            ),
            None => name.to_string(),
        };
        let id = format!("clock-{}", slug(name));
        sec.figures.push(Figure {
            wide: false,
            caption: format!(
                "{label}: change of the 1/rev vibration at each station, per faulty blade ({}).",
                data.label(&r)
            ),
            svg: ClockChart {
                title: format!("{label}: 1/rev change per faulty blade"),
                unit: "in/s".into(),
                limit: Some((moderate, "moderate".into())),
                series,
                notes: Vec::new(),
            }
            .to_svg(),
            id,
            data: rows,
        });
    }
    sec
}

/// A quantity a severity sweep may draw: source, component, unit, blade, harmonic, and its
/// change over the moderate threshold at the most severe case.
type Candidate<'a> = (&'a str, &'a str, &'a str, Option<u32>, u32, f64);

pub(super) fn severity(data: &Data, o: &Options) -> Section {
    let mut sec = Section::new(
        "severity",
        "Signatures against severity (linearity and the thresholds)",
    );
    let Some(r) = reference(data, o, &mut sec) else {
        return sec;
    };
    sec.paragraphs.push(format!(
        "At {}: for each fault entry with two or more severities, the vector change from the baseline of the (at most four) quantities that change most, over the moderate threshold of their measure: 1 is moderate, the upper dashed line significant. A linear signature is a straight line through the origin on either side of it (a V when the severities have both signs: the change's magnitude grows with |severity|).",
        data.label(&r)
    ));
    let nb = data.blades;
    for name in drawn_faults(data, &mut sec) {
        let cases = data.fault_cases(name, r);
        // The blade (set) with the most severities.
        let mut by_blades: BTreeMap<&str, Vec<(&CaseRecord, &CaseRecord)>> = BTreeMap::new();
        for (c, b) in &cases {
            by_blades
                .entry(c.fault_blades.as_str())
                .or_default()
                .push((c, b));
        }
        let Some((blades, mut group)) = by_blades
            .into_iter()
            .max_by(|a, b| a.1.len().cmp(&b.1.len()).then(b.0.cmp(a.0)))
        else {
            continue;
        };
        let sevs: BTreeSet<String> = group
            .iter()
            .filter_map(|(c, _)| c.severity.map(crate::input::show_number))
            .collect();
        if sevs.len() < 2 {
            continue;
        }
        group.sort_by(|a, b| {
            a.0.severity
                .unwrap_or(0.0)
                .total_cmp(&b.0.severity.unwrap_or(0.0))
        });
        let blade = super::first_of(blades);
        let Some((top, top_base)) = most_severe(&group) else {
            continue;
        };
        // Candidate quantities: the faulty blade's tip, the hub and the stations, 1..=max.
        let mut keys: Vec<Candidate> = Vec::new();
        let max = o.max_harmonic.max(nb);
        for (source, blade) in [("tip", blade), ("hub", None), ("station", None)] {
            for (comp, unit) in data.components(source) {
                let Some(measure) = quantity::lookup(source, comp, unit).and_then(|q| q.measure)
                else {
                    continue;
                };
                let (moderate, _) = o.thresholds.pair(measure);
                for n in 1..=max {
                    let (Some(h), Some(bh)) = (
                        data.row(&top.case_id, source, comp, unit, blade, n),
                        data.row(&top_base.case_id, source, comp, unit, blade, n),
                    ) else {
                        continue;
                    };
                    if let Some(v) = value_of(Quantity::ChangeMagnitude, h, Some(bh)) {
                        keys.push((source, comp, unit, blade, n, v / moderate));
                    }
                }
            }
        }
        keys.sort_by(|a, b| b.5.total_cmp(&a.5));
        keys.truncate(4);
        if keys.is_empty() {
            continue;
        }
        let mut rows = Vec::new();
        let mut series = Vec::new();
        let mut ratios = BTreeSet::new();
        for &(source, comp, unit, blade, n, _) in &keys {
            let Some(measure) = quantity::lookup(source, comp, unit).and_then(|q| q.measure) else {
                continue;
            };
            let (moderate, significant) = o.thresholds.pair(measure);
            ratios.insert((1e6 * significant / moderate).round() as i64);
            let what = match (source, blade) {
                ("tip", Some(k)) => format!("tip {comp} (blade {k}) {n}/rev"),
                ("station", _) => format!("{comp} {n}/rev"),
                _ => format!("hub {comp} {n}/rev"),
            };
            let mut pts = Vec::new();
            for (c, b) in &group {
                let (Some(h), Some(bh)) = (
                    data.row(&c.case_id, source, comp, unit, blade, n),
                    data.row(&b.case_id, source, comp, unit, blade, n),
                ) else {
                    continue;
                };
                let Some(sev) = c.severity else { continue };
                if let Some(d) = datum(
                    format!("{what} at {}", crate::input::show_number(sev)),
                    c,
                    Some(b),
                    h,
                    Some(bh),
                    Quantity::ChangeMagnitude,
                    moderate,
                ) {
                    pts.push((sev, d.value));
                    rows.push(d);
                }
            }
            series.push(Series {
                name: what,
                points: pts,
                style: Style::LineMarkers,
                color: None,
            });
        }
        let x = axis(group.iter().filter_map(|(c, _)| c.severity), true);
        let mut lines: Vec<f64> = vec![1.0];
        lines.extend(ratios.iter().map(|&r| r as f64 / 1e6));
        let y = axis(
            rows.iter()
                .map(|d| d.value)
                .chain(lines.iter().map(|l| l * 1.05)),
            true,
        );
        let mut annotations = vec![(x.0, 1.0, "moderate".to_string())];
        for (i, &l) in lines.iter().enumerate().skip(1) {
            series.push(Series {
                name: format!("significant {i}"),
                points: vec![(x.0, l), (x.1, l)],
                style: Style::Reference,
                color: None,
            });
            annotations.push((x.0, l, "significant".into()));
        }
        series.push(Series {
            name: "moderate".into(),
            points: vec![(x.0, 1.0), (x.1, 1.0)],
            style: Style::Reference,
            color: None,
        });
        let unit = top.severity_unit.clone().unwrap_or_default();
        let id = format!("severity-{}", slug(name));
        sec.figures.push(line_figure(
id,
format!(
                "{name} on blade(s) {blades}: change over the moderate threshold against severity ({}).",
                data.label(&r)
            ),
LinePlot {
                title: format!("{name}: signature against severity"),
                x_label: format!("severity, {unit}"),
                y_label: "change / moderate threshold".into(),
                x_range: x,
                y_range: y,
                series,
                annotations,
},
rows,
));
    }
    if sec.figures.is_empty() {
        sec.paragraphs.push(
            "No fault entry has two or more severities at this condition: no sweep to draw.".into(),
        );
    }
    sec
}

pub(super) fn carpets(data: &Data) -> Section {
    let mut sec = Section::new("carpets", "Carpet maps of the flap inputs (seed 002 style)");
    let flap: Vec<&CaseRecord> = data
        .cases
        .iter()
        .filter(|c| c.flap_harmonic.is_some())
        .collect();
    // A carpet is of the fault-free rotor on a grid of inputs; faulted cases with inputs are
    // another study (left out, and said).
    let faulted = flap.iter().filter(|c| !c.fault_kind.is_none()).count();
    let flap: Vec<&CaseRecord> = flap
        .into_iter()
        .filter(|c| c.fault_kind.is_none() && c.flap_cos_deg.is_some() && c.flap_sin_deg.is_some())
        .collect();
    if faulted > 0 {
        sec.notes.push(format!(
            "{faulted} faulted case(s) with flap inputs are not drawn: the carpets are of the fault-free rotor."
        ));
    }
    if flap.is_empty() {
        sec.paragraphs.push(
            "The dataset has no flap-input axes (a campaign's [flap_inputs]): no carpet map."
                .into(),
        );
        return sec;
    }
    let nb = data.blades;
    sec.paragraphs.push(format!(
        "Change of the {nb}/rev hub forces' magnitudes from the flap at rest, percent (blue a reduction, vermilion a rise, saturating at 100 %), on the campaign's grid of cosine and sine inputs; the ring marks the grid's smallest vertical force. A grey cell has no value (the case did not converge)."
    ));
    let mut groups: BTreeMap<(u32, Regime), Vec<&CaseRecord>> = BTreeMap::new();
    for c in &flap {
        groups
            .entry((c.flap_harmonic.unwrap_or(0), Regime::of(c)))
            .or_default()
            .push(c);
    }
    for ((n, r), cases) in groups {
        // The flap at rest: the grid's zero input, else the regime's case without an input.
        let rest = cases
            .iter()
            .copied()
            .find(|c| {
                c.status == "converged"
                    && c.flap_cos_deg == Some(0.0)
                    && c.flap_sin_deg == Some(0.0)
            })
            .or_else(|| {
                data.cases.iter().find(|c| {
                    c.flap_harmonic.is_none()
                        && c.fault_kind.is_none()
                        && c.status == "converged"
                        && Regime::of(c) == r
                })
            });
        let Some(rest) = rest else {
            sec.notes.push(format!(
                "{n}/rev flap input at {}: no converged case with the flap at rest to compare with: not drawn.",
                data.label(&r)
            ));
            continue;
        };
        // Inputs to a millionth of a degree (both are present: filtered above).
        let key = |v: Option<f64>| (v.unwrap_or(0.0) * 1e6).round() as i64;
        let xs: BTreeSet<i64> = cases.iter().map(|c| key(c.flap_cos_deg)).collect();
        let ys: BTreeSet<i64> = cases.iter().map(|c| key(c.flap_sin_deg)).collect();
        let (xs, ys): (Vec<i64>, Vec<i64>) = (xs.into_iter().collect(), ys.into_iter().collect());
        let mut panels = Vec::new();
        let mut rows = Vec::new();
        for comp in ["fx", "fy", "fz"] {
            let Some(rh) = data.row(&rest.case_id, "hub", comp, "lb", None, nb) else {
                continue;
            };
            let mut values = vec![vec![f64::NAN; xs.len()]; ys.len()];
            let mut best: Option<(f64, f64, f64)> = None;
            for c in cases.iter().filter(|c| c.status == "converged") {
                let (Some(i), Some(j)) = (
                    xs.iter().position(|&x| x == key(c.flap_cos_deg)),
                    ys.iter().position(|&y| y == key(c.flap_sin_deg)),
                ) else {
                    continue;
                };
                let Some(h) = data.row(&c.case_id, "hub", comp, "lb", None, nb) else {
                    continue;
                };
                let label = format!(
                    "{comp} at cos {} sin {}",
                    crate::input::show_number(xs[i] as f64 / 1e6),
                    crate::input::show_number(ys[j] as f64 / 1e6)
                );
                let Some(d) = datum(
                    label,
                    c,
                    Some(rest),
                    h,
                    Some(rh),
                    Quantity::MagnitudeChangePct,
                    1.0,
                ) else {
                    continue;
                };
                values[j][i] = d.value;
                if comp == "fz" && best.is_none_or(|b| d.value < b.2) {
                    best = Some((xs[i] as f64 / 1e6, ys[j] as f64 / 1e6, d.value));
                }
                rows.push(d);
            }
            panels.push(
                Carpet {
                    title: format!("{nb}/rev {comp} change, %"),
                    x_label: format!("{n}/rev flap cosine, deg"),
                    y_label: format!("{n}/rev flap sine, deg"),
                    xs: xs.iter().map(|&x| x as f64 / 1e6).collect(),
                    ys: ys.iter().map(|&y| y as f64 / 1e6).collect(),
                    values,
                    saturation: 100.0,
                    marks: best
                        .map(|(x, y, _)| vec![(x, y, "min".to_string())])
                        .unwrap_or_default(),
                }
                .to_svg(),
            );
        }
        if panels.is_empty() {
            continue;
        }
        let id = format!("carpet-{n}rev-{}", slug(&data.label(&r)));
        sec.figures.push(Figure {
            wide: true,
            caption: format!(
                "{nb}/rev hub forces against a {n}/rev flap input ({}), change from the flap at rest (case {}).",
                data.label(&r),
                rest.case_id
            ),
            svg: crate::plot::grid(
                &format!("{nb}/rev hub forces against a {n}/rev flap input"),
                &panels,
                3,
            ),
            id,
            data: rows,
        });
    }
    sec
}

pub(super) fn evaluations(evals: &[Evaluation]) -> Section {
    let mut sec = Section::new("evaluation", "The classifier's evaluation");
    if evals.is_empty() {
        sec.paragraphs.push(
            "No evaluation given: `rotorfault evaluate HOLDOUT --format json > eval.json`, then `rotorfault report DATASET --evaluation eval.json` (a robustness sweep's JSON too)."
                .into(),
        );
        return sec;
    }
    for (k, e) in evals.iter().enumerate() {
        let datum = |label: String, value: f64| Datum {
            label,
            case_id: None,
            baseline_case_id: None,
            source: String::new(),
            component: String::new(),
            blade: None,
            harmonic: 0,
            unit: String::new(),
            quantity: Quantity::Evaluation,
            scale: 1.0,
            value,
        };
        match e {
            Evaluation::Scores { name, scores: s } if s.confusion.is_empty() => {
                sec.notes.push(format!(
                    "{name}: no record of moderate or larger severity was scored: no confusion matrix."
                ));
            }
            Evaluation::Scores { name, scores: s } => {
                sec.paragraphs.push(format!(
                    "{name}: {} records ({} single faults of moderate or larger severity): fault type {:.1} % right, blade {:.1} %, right correction {:.1} %.",
                    s.records,
                    s.moderate_records,
                    100.0 * s.kind_accuracy,
                    100.0 * s.blade_accuracy,
                    100.0 * s.equivalent_accuracy
                ));
                let mut rows: Vec<String> = s.confusion.iter().map(|c| c.truth.clone()).collect();
                rows.sort();
                rows.dedup();
                let mut cols: Vec<String> = s
                    .confusion
                    .iter()
                    .map(|c| c.predicted.clone())
                    .chain(rows.iter().cloned())
                    .collect();
                cols.sort();
                cols.dedup();
                let mut counts = vec![vec![0; cols.len()]; rows.len()];
                let mut data = Vec::new();
                for c in &s.confusion {
                    let (Some(i), Some(j)) = (
                        rows.iter().position(|r| *r == c.truth),
                        cols.iter().position(|x| *x == c.predicted),
                    ) else {
                        continue;
                    };
                    counts[i][j] += c.count;
                    data.push(datum(
                        format!("{} diagnosed {}", c.truth, c.predicted),
                        c.count as f64,
                    ));
                }
                sec.figures.push(Figure {
            wide: false,
                    id: format!("evaluation-{k}-confusion"),
                    caption: format!("{name}: confusion matrix (rows the true fault, columns the diagnosis; shading the share of the row)."),
                    svg: crate::plot::CountMatrix {
                        title: format!(
                            "fault type {:.1} % right, blade {:.1} % ({} records)",
                            100.0 * s.kind_accuracy,
                            100.0 * s.blade_accuracy,
                            s.moderate_records
                        ),
                        row_title: "true fault".into(),
                        col_title: "diagnosed".into(),
                        rows,
                        cols,
                        counts,
                    }
                    .to_svg(),
                    data,
                });
            }
            Evaluation::Sweep { name, sweep } => {
                sec.paragraphs.push(format!(
                    "{name}: robustness of the diagnosis of hold-out {} against each mismatch.",
                    sweep.holdout
                ));
                for (a, curve) in sweep.axes.iter().enumerate() {
                    if curve.points.is_empty() {
                        sec.notes
                            .push(format!("{name}: {} has no point.", curve.label));
                        continue;
                    }
                    let mut data = Vec::new();
                    let mut series = Vec::new();
                    for (what, get) in [
                        (
                            "fault type",
                            (|p: &super::evaluation::PointJson| p.kind_accuracy) as fn(&_) -> f64,
                        ),
                        ("blade", |p| p.blade_accuracy),
                        ("right correction", |p| p.right_correction),
                    ] {
                        let pts: Vec<(f64, f64)> = curve
                            .points
                            .iter()
                            .map(|p| (p.value, 100.0 * get(p)))
                            .collect();
                        for &(x, y) in &pts {
                            data.push(datum(
                                format!("{what} at {}", crate::input::show_number(x)),
                                y,
                            ));
                        }
                        series.push(Series {
                            name: what.into(),
                            points: pts,
                            style: Style::LineMarkers,
                            color: None,
                        });
                    }
                    let id = format!("evaluation-{k}-sweep-{a}");
                    sec.figures.push(line_figure(
                        id,
                        format!("{name}: accuracy against {}.", curve.label),
                        LinePlot {
                            title: format!("accuracy against {}", curve.label),
                            x_label: curve.label.clone(),
                            y_label: "accuracy, %".into(),
                            x_range: axis(curve.points.iter().map(|p| p.value), false),
                            y_range: (0.0, 100.0),
                            series,
                            annotations: Vec::new(),
                        },
                        data,
                    ));
                }
            }
        }
    }
    sec
}
