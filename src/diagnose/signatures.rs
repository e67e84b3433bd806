//! Fault signatures: for every faulted case of a dataset, the change from its baseline (the
//! case with the same `condition_id` and no seeded fault): vector differences of harmonics,
//! wrapped phase changes, and the class of each under the thresholds, with the measure that
//! applied. Pure: works on records read by [`crate::dataset::read`].

use std::collections::HashMap;

use crate::classify::{Class, Measure, Thresholds, quantity};
use crate::dataset::read::{CaseRecord, HarmonicRecord};
use crate::harmonics::Harmonic;

/// Which quantity a harmonic row is.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    pub source: String,
    pub component: String,
    pub blade: Option<u32>,
    pub harmonic: u32,
    pub unit: String,
}

/// One quantity's change.
#[derive(Clone, Debug, PartialEq)]
pub struct Delta {
    pub key: Key,
    pub damaged: Harmonic,
    pub baseline: Harmonic,
    /// damaged - baseline (vector difference).
    pub change: Harmonic,
    /// The measure whose thresholds classify it (None: not classified, e.g. pitch-link load).
    pub measure: Option<Measure>,
    pub class: Class,
    /// Wrapped phase change, deg (harmonics above 0 only).
    pub phase_change_deg: f64,
    /// Class of the phase change: negligible unless both damaged and baseline are not.
    pub phase_class: Class,
}

/// The signature of one faulted case.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    pub case: CaseRecord,
    pub baseline_case_id: String,
    pub deltas: Vec<Delta>,
}

/// Signatures of every converged faulted case that has a converged baseline.
pub fn signatures(
    cases: &[CaseRecord],
    harmonics: &[HarmonicRecord],
    t: &Thresholds,
) -> Vec<Signature> {
    let mut rows: HashMap<&str, Vec<&HarmonicRecord>> = HashMap::new();
    for h in harmonics {
        rows.entry(h.case_id.as_str()).or_default().push(h);
    }
    let baseline: HashMap<&str, &CaseRecord> = cases
        .iter()
        .filter(|c| c.fault_kind.is_none() && c.status == "converged")
        .map(|c| (c.condition_id.as_str(), c))
        .collect();
    let key_of = |h: &HarmonicRecord| Key {
        source: h.source.clone(),
        component: h.component.clone(),
        blade: h.blade,
        harmonic: h.harmonic,
        unit: h.unit.clone(),
    };
    let mut out = Vec::new();
    for c in cases
        .iter()
        .filter(|c| !c.fault_kind.is_none() && c.status == "converged")
    {
        let Some(b) = baseline.get(c.condition_id.as_str()) else {
            continue;
        };
        let base: HashMap<Key, Harmonic> = rows
            .get(b.case_id.as_str())
            .into_iter()
            .flatten()
            .map(|h| (key_of(h), harm(h)))
            .collect();
        let mut deltas: Vec<Delta> = rows
            .get(c.case_id.as_str())
            .into_iter()
            .flatten()
            .filter_map(|h| {
                let key = key_of(h);
                let bh = *base.get(&key)?;
                Some(delta(key, harm(h), bh, t))
            })
            .collect();
        deltas.sort_by(|a, b| a.key.cmp(&b.key));
        out.push(Signature {
            case: c.clone(),
            baseline_case_id: b.case_id.clone(),
            deltas,
        });
    }
    out
}

fn harm(h: &HarmonicRecord) -> Harmonic {
    Harmonic {
        n: h.harmonic as usize,
        cos: h.cos,
        sin: h.sin,
    }
}

fn delta(key: Key, d: Harmonic, b: Harmonic, t: &Thresholds) -> Delta {
    let q = quantity::lookup(&key.source, &key.component, &key.unit);
    let measure = q.and_then(|q| q.measure);
    let c = t.classify_change(measure, q.is_some_and(|q| q.steady), &d, &b, 1.0);
    Delta {
        key,
        damaged: d,
        baseline: b,
        change: c.change,
        measure,
        class: c.class,
        phase_change_deg: c.phase_change_deg,
        phase_class: c.phase_class,
    }
}
