//! Evaluation of the classifier on a hold-out campaign: every faulted case of every draw becomes
//! a measured record over the campaign's conditions (seat 1/rev and track, with sensor noise),
//! is diagnosed against a database, and the answer is scored against the truth.
//!
//! A record is what a test flight over the campaign's speeds would give for one rotor instance
//! (dissimilarity draw) and one fault: the absolute seat vibration and track, so the draw's
//! inherent blade differences are part of it, as on a real aircraft. Noise: normal, with the
//! given standard deviations on each vibration component (cos and sin, in/s) and each track
//! reading (in), seeded by (seed, case id).

use std::collections::BTreeMap;

use rayon::prelude::*;

use std::path::Path;

use super::classifier::{Verdict, diagnose_with};
use super::index::SignatureIndex;
use super::raw::{reduce, synthesize};
use super::record::{Record, Regime};
use crate::campaign::{Campaign, PlannedCase};
use crate::case::{Components, WarmStart, run_case_warm};
use crate::classify::Thresholds;
use crate::fault::{FaultKind, KindSet};
use crate::harmonics::Harmonic;
use crate::hash::{Fnv64, SplitMix64};
use crate::units::G_M_PER_S2;

/// Noise and sensors of the synthetic records.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalOptions {
    pub noise_in_s: f64,
    pub noise_track_in: f64,
    pub seed: u64,
    pub sensors: Vec<String>,
    /// Records through the raw path: the seats' acceleration (harmonics 1..8) synthesized as
    /// time series with tach jitter and noise (this noise replaces `noise_in_s`), then reduced
    /// by synchronous averaging as a measured raw record would be.
    pub raw: Option<super::raw::Synthesis>,
    /// Diagnose each record's change since the same rotor's baseline record (the same draw at
    /// the same conditions, with noise of its own), as `diagnose --baseline` does (give
    /// `diagnosis` the nuisance [`super::classifier::Nuisance::CHANGE`] then).
    pub baseline: bool,
    /// The records state their gross weight (a HUMS knows it); false: they do not, and are
    /// compared at the database's middle weight.
    pub state_weight: bool,
    /// The classifier's options (nuisance, resolution, temperature).
    pub diagnosis: super::classifier::Options,
}

/// How a hold-out campaign is moved away from the database, for robustness studies
/// ([`mismatched`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mismatch {
    /// Added to every speed, kt (clamped at 0).
    pub speed_offset_kt: f64,
    /// Every gross weight times 1 + this.
    pub weight_offset: f64,
    /// Every dissimilarity standard deviation times this (0 or 1: unchanged).
    pub dissimilarity_scale: f64,
}

/// The hold-out campaign `c` moved by `m`: its speeds, weights and dissimilarity changed, its
/// faults and seeds kept (so the case ids, and with them the noise, are new ones).
pub fn mismatched(c: &Campaign, m: &Mismatch) -> Campaign {
    let mut out = c.clone();
    for p in &mut out.conditions {
        if let crate::case::Speed::Knots(v) = &mut p.speed {
            *v = (*v + m.speed_offset_kt).max(0.0);
        }
        if let Some(w) = &mut p.weight_lb {
            *w *= 1.0 + m.weight_offset;
        }
    }
    if let Some(d) = &mut out.dissimilarity
        && m.dissimilarity_scale > 0.0
    {
        d.mass_sd_lb *= m.dissimilarity_scale;
        d.pitch_sd_deg *= m.dissimilarity_scale;
        d.tab_sd_in *= m.dissimilarity_scale;
    }
    out.hash_cache = Default::default();
    out
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            noise_in_s: 0.02,
            noise_track_in: 0.03,
            seed: 1,
            sensors: vec!["copilot_vertical".into(), "pilot_vertical".into()],
            raw: None,
            baseline: false,
            state_weight: true,
            diagnosis: super::classifier::Options::default(),
        }
    }
}

/// The classifier's answer to a record, as scored.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Answer {
    NoFault,
    /// No fault, the rotor out of track and balance (blade-to-blade differences).
    TrackAndBalance,
    UnlikeAnything,
    /// Combined faults (the parts are [`Outcome::predicted_parts`]).
    Combined,
    /// The record could not be diagnosed (the reason).
    Error(String),
    /// One fault of these kinds (one kind, or a stored combined entry's kinds).
    Fault(KindSet),
}

impl Answer {
    /// The predicted kinds of a single-fault answer.
    pub fn kind(&self) -> Option<&KindSet> {
        match self {
            Answer::Fault(k) => Some(k),
            _ => None,
        }
    }
}

impl std::fmt::Display for Answer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Answer::NoFault => f.write_str("no fault"),
            Answer::TrackAndBalance => f.write_str("track and balance"),
            Answer::UnlikeAnything => f.write_str("unlike anything"),
            Answer::Combined => f.write_str("combined"),
            Answer::Error(e) => write!(f, "error: {e}"),
            Answer::Fault(k) => write!(f, "{k}"),
        }
    }
}

impl serde::Serialize for Answer {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One scored record.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub fault_name: String,
    /// The kind of the first seeded fault.
    pub fault_kind: KindSet,
    pub blades: Vec<u32>,
    pub severity: f64,
    /// The fault is of moderate or larger severity: its change from the same rotor's baseline
    /// (noise-free) is at least moderate at some reading.
    pub moderate: bool,
    /// "no fault", "unlike anything", "combined", or the predicted fault kind.
    pub predicted_kind: Answer,
    pub predicted_blades: Vec<u32>,
    pub predicted_severity: f64,
    /// Every seeded fault: (kind, blade, severity); more than one for a `[[combined]]` entry.
    pub truth: Vec<(FaultKind, u32, f64)>,
    /// The parts of a combined-faults answer: (kind, blade, severity).
    pub predicted_parts: Vec<(KindSet, u32, f64)>,
    /// Every single-fault hypothesis: (scaled distance, whether it is the seeded fault on its
    /// blade).
    pub ranked: Vec<(f64, bool)>,
    /// The distance of "no fault" (the diagnosis's, after the rotor's own blade differences).
    pub no_fault_distance: f64,
}

impl Outcome {
    /// Several seeded faults.
    pub fn is_combined(&self) -> bool {
        self.truth.len() > 1
    }

    /// A combined answer that names every seeded fault on its blade with the right sign. A
    /// mass effect on blade k may be named as the opposite one on blade k + Nb/2 (the same
    /// first-moment change; both are valid balance corrections).
    pub fn combination_found(&self, nb: u32) -> bool {
        matches!(
            self.predicted_kind,
            Answer::Combined | Answer::Fault(_) | Answer::TrackAndBalance
        ) && self.truth.iter().all(|t| {
            let kind = KindSet::from(t.0);
            self.predicted_parts
                .iter()
                .any(|p| equivalent((&kind, t.1, t.2), (&p.0, p.1, p.2), nb))
        })
    }

    /// A single-fault answer that is right up to the imbalance equivalence (see
    /// [`equivalent`]).
    pub fn equivalent_found(&self, nb: u32) -> bool {
        let Some(predicted) = self.predicted_kind.kind() else {
            return false;
        };
        match (self.blades.as_slice(), self.predicted_blades.as_slice()) {
            ([b], [p]) => equivalent(
                (&self.fault_kind, *b, self.severity),
                (predicted, *p, self.predicted_severity),
                nb,
            ),
            _ => self.fault_kind == *predicted && self.blades == self.predicted_blades,
        }
    }
}

/// Whether answer `p` (kind, blade, severity) corrects truth `t`: the same kind on the same
/// blade with the same sign, or, within the imbalance family, a first-moment change of the
/// same sign on the same blade or of the opposite sign on the opposite blade (blade
/// k + Nb/2, even Nb): all are corrected by the same balance weight.
pub fn equivalent(t: (&KindSet, u32, f64), p: (&KindSet, u32, f64), nb: u32) -> bool {
    let sign = |k: &KindSet, sev| k.single().and_then(|k| super::imbalance_sign(k, sev));
    if let (Some(st), Some(sp)) = (sign(t.0, t.2), sign(p.0, p.2)) {
        let opposite = nb.is_multiple_of(2) && (t.1 - 1 + nb / 2) % nb + 1 == p.1;
        return (t.1 == p.1 && st == sp) || (opposite && st == -sp);
    }
    t.0 == p.0 && t.1 == p.1 && t.2 * p.2 > 0.0
}

/// Scores of an evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Scores {
    pub records: usize,
    pub moderate: usize,
    pub kind_accuracy: f64,
    /// Fault-type accuracy counting point mass, moisture and trim-mass loss as one kind (the
    /// centrifugal-imbalance family, one 1/rev signature up to its radial distribution).
    pub family_accuracy: f64,
    /// Answers that point at the right correction: kind and blade right, up to the imbalance
    /// equivalence ([`equivalent`]).
    pub equivalent_accuracy: f64,
    pub blade_accuracy: f64,
    /// Median of |predicted - true| / |true| where the kind is right, moderate records.
    pub median_severity_error: f64,
    /// (true kind, predicted kind) -> count, moderate single-fault records.
    pub confusion: BTreeMap<(String, String), usize>,
    /// Records with several seeded faults (moderate), and the share whose combined answer
    /// names every one of them on its blade.
    pub combined: usize,
    pub combined_found: f64,
    /// Share of the moderate single-fault records answered "combined faults".
    pub single_called_combined: f64,
    /// Moderate free-play records, and the share answered free play.
    pub freeplay: usize,
    pub freeplay_found: f64,
}

fn noisy(mut g: Regime, rng: &mut SplitMix64, o: &EvalOptions) -> Regime {
    for v in &mut g.vibration {
        let p = v.phase_deg.to_radians();
        let c = v.magnitude_in_s * p.cos() + o.noise_in_s * rng.normal();
        let s = v.magnitude_in_s * p.sin() + o.noise_in_s * rng.normal();
        v.magnitude_in_s = c.hypot(s);
        v.phase_deg = s.atan2(c).to_degrees();
    }
    for t in &mut g.track {
        t.flap_in += o.noise_track_in * rng.normal();
        t.lag_in += o.noise_track_in * rng.normal();
    }
    g
}

/// One hold-out case as run: its noise-free reading at every station (1/rev velocity) and
/// blade, and the stations' acceleration harmonics (for the raw path). None if it did not
/// converge.
#[derive(Clone, Debug)]
pub struct RunCase {
    id: String,
    speed_kt: f64,
    weight_lb: Option<f64>,
    omega_rad_s: f64,
    clean: Regime,
    /// (station, acceleration harmonics 1.., g).
    acceleration_g: Vec<(String, Vec<Harmonic>)>,
}

/// Runs every case of a hold-out campaign (the expensive part of [`evaluate`]): one entry per
/// planned case, in plan order. The records are made from them by [`evaluate_runs`], so one
/// run serves several noise seeds or the raw path.
pub fn run_holdout(holdout: &Campaign) -> Vec<Option<RunCase>> {
    run_holdout_with(holdout, &|_| {})
}

/// [`run_holdout`], telling `on_case` of every case as it finishes (true: it converged), from
/// whichever thread ran it. Each faulted case starts from its baseline's solution (the same
/// draw and condition), as a campaign run solves it ([`crate::runner`]): the records are the
/// hold-out campaign's dataset rows, to the solver's tolerances, in about half the time of
/// cold starts (sh60_speeds: 6.6 s against 14.3 s on 2 cores). A baseline that fails leaves its faulted cases to start cold.
pub fn run_holdout_with(
    holdout: &Campaign,
    on_case: &(dyn Fn(bool) + Sync),
) -> Vec<Option<RunCase>> {
    let plan = holdout.plan();
    let one = |p: &PlannedCase, warm: Option<&WarmStart>| {
        let spec = p.spec(holdout);
        let r = run_case_warm(&spec, Components::registered(&spec), warm);
        on_case(r.is_ok());
        let Ok((r, next)) = r else {
            return (None, None);
        };
        let kt = p.condition.speed_kt().unwrap_or(0.0);
        let all: Vec<&str> = r.stations.iter().map(|s| s.name.as_str()).collect();
        let record = RunCase {
            id: p.id.clone(),
            speed_kt: kt,
            weight_lb: p.condition.weight_lb,
            omega_rad_s: spec.rotor.omega_rad_s,
            clean: Regime::from_case(&r, kt, &all),
            acceleration_g: r
                .stations
                .iter()
                .map(|s| {
                    let g = s
                        .acceleration_m_s2
                        .iter()
                        .map(|h| h.scaled(1.0 / G_M_PER_S2));
                    (s.name.clone(), g.collect())
                })
                .collect(),
        };
        (Some(record), Some(next))
    };
    let mut runs: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for p in &plan {
        runs.entry(holdout.baseline_index(p.index))
            .or_default()
            .push(p.index);
    }
    let solved: Vec<Vec<(usize, Option<RunCase>)>> = runs
        .into_par_iter()
        .map(|(base, members)| {
            let (record, warm) = one(&plan[base], None);
            let mut out = vec![(base, record)];
            out.par_extend(
                members
                    .par_iter()
                    .filter(|&&i| i != base)
                    .map(|&i| (i, one(&plan[i], warm.as_ref()).0)),
            );
            out
        })
        .collect();
    let mut records: Vec<Option<RunCase>> = (0..plan.len()).map(|_| None).collect();
    for (i, r) in solved.into_iter().flatten() {
        records[i] = r;
    }
    records
}

/// Runs the hold-out campaign and scores the classifier on it. Cases that fail to converge are
/// left out of their record (said in the returned notes).
pub fn evaluate(
    holdout: &Campaign,
    db: &SignatureIndex,
    t: &Thresholds,
    o: &EvalOptions,
) -> (Vec<Outcome>, Vec<String>) {
    evaluate_with(holdout, db, t, o, &|_| {})
}

/// [`evaluate`], telling `on_case` of every hold-out case as it finishes (see
/// [`run_holdout_with`]).
pub fn evaluate_with(
    holdout: &Campaign,
    db: &SignatureIndex,
    t: &Thresholds,
    o: &EvalOptions,
    on_case: &(dyn Fn(bool) + Sync),
) -> (Vec<Outcome>, Vec<String>) {
    evaluate_runs(holdout, &run_holdout_with(holdout, on_case), db, t, o)
}

/// [`evaluate`] on cases already run by [`run_holdout`] for the same campaign.
pub fn evaluate_runs(
    holdout: &Campaign,
    runs: &[Option<RunCase>],
    db: &SignatureIndex,
    t: &Thresholds,
    o: &EvalOptions,
) -> (Vec<Outcome>, Vec<String>) {
    let plan = holdout.plan();
    assert_eq!(plan.len(), runs.len(), "runs of another campaign");
    let sensors: Vec<&str> = o.sensors.iter().map(String::as_str).collect();
    let results: Vec<Option<(Regime, Regime)>> = runs
        .par_iter()
        .map(|run| {
            let run = run.as_ref()?;
            let mut clean = run.clean.clone();
            clean
                .vibration
                .retain(|v| sensors.contains(&v.sensor.as_str()));
            clean.weight_lb = run.weight_lb.filter(|_| o.state_weight);
            let mut rng = SplitMix64::new(
                Fnv64::new()
                    .field(&o.seed.to_string())
                    .field(&run.id)
                    .finish(),
            );
            let mut noisy = noisy(clean.clone(), &mut rng, o);
            if let Some(syn) = &o.raw {
                let channels: Vec<(String, Vec<Harmonic>)> = run
                    .acceleration_g
                    .iter()
                    .filter(|s| sensors.contains(&s.0.as_str()))
                    .cloned()
                    .collect();
                let raw = synthesize(&channels, run.omega_rad_s, syn, &mut rng);
                noisy.vibration = reduce(Path::new("<synthetic>"), &raw, run.speed_kt, 0.0, 8)
                    .ok()?
                    .vibration;
            }
            Some((clean, noisy))
        })
        .collect();
    let mut notes = Vec::new();
    // Group the faulted cases by (draw, fault set, weight): one record over the speeds (one
    // flight at one weight).
    let mut groups: BTreeMap<(Option<usize>, usize, Option<u64>), Vec<usize>> = BTreeMap::new();
    let sets = 1 + holdout.faults.len();
    for p in &plan {
        if !p.is_baseline() {
            groups
                .entry((
                    p.draw,
                    p.index % sets,
                    p.condition.weight_lb.map(f64::to_bits),
                ))
                .or_default()
                .push(p.index);
        }
    }
    let sv = t.pair(crate::classify::Measure::StationVelocityInS).0;
    let st = t.pair(crate::classify::Measure::TipDisplacementIn).0;
    let outcomes: Vec<Outcome> = groups
        .into_par_iter()
        .filter_map(|(_, idx)| {
            let p0 = &plan[idx[0]];
            let regimes: Vec<(Regime, Regime)> =
                idx.iter().filter_map(|&i| results[i].clone()).collect();
            if regimes.is_empty() {
                return None;
            }
            // The fault's own size: its change from the same rotor's baseline (same draw and
            // condition, noise-free) at some reading at least moderate (Table 4). The absolute
            // readings would count the rotor's inherent dissimilarity as the fault's.
            let moderate = idx.iter().any(|&i| {
                let base = i - i % sets;
                let (Some((c, _)), Some((b, _))) = (&results[i], &results[base]) else {
                    return false;
                };
                let Ok(d) = super::baseline::change(c, b) else {
                    return false;
                };
                d.vibration.iter().any(|v| v.magnitude_in_s >= sv)
                    || d.track
                        .iter()
                        .any(|t| t.flap_in.abs() >= st || t.lag_in.abs() >= st)
            });
            let mut record = Record {
                regimes: regimes.into_iter().map(|(_, n)| n).collect(),
                ..Record::default()
            };
            if o.baseline {
                let base = Record {
                    regimes: idx
                        .iter()
                        .filter_map(|&i| results[i - i % sets].as_ref().map(|r| r.1.clone()))
                        .collect(),
                    ..Record::default()
                };
                record = super::baseline::change_since(&record, &base).ok()?;
            }
            let mut parts = Vec::new();
            let (mut ranked, mut no_fault_distance) = (Vec::new(), f64::NAN);
            let truth0 = p0
                .faults
                .first()
                .map(|f| (KindSet::from(f.0.kind), f.1 as u32, f.0.severity.value));
            let answer = diagnose_with(&record, db, t, &o.diagnosis);
            if let Ok(d) = &answer {
                // The distance the classifier gives "no fault" (after the rotor's own blade
                // differences), so that the temperature fitted here is the one it applies.
                no_fault_distance = d.no_fault_distance;
                // The faults the RT&B solution's adjustments correct.
                for a in d.adjustments.iter().flat_map(|s| &s.adjustments) {
                    parts.push((KindSet::from(a.kind), a.blade, a.corrects));
                }
                ranked = d
                    .hypotheses
                    .iter()
                    .map(|h| {
                        // The exact fault on its blade: the confidence is to say how sure the
                        // answer is of this fault, not only of its correction.
                        let right = match (&truth0, h.blades.as_slice()) {
                            (Some(t), [b]) if p0.faults.len() == 1 => {
                                t.0 == h.fault_kind && t.1 == *b
                            }
                            _ => false,
                        };
                        (h.distance, right)
                    })
                    .collect();
            }
            let (kind, blades, sev) = match answer {
                Ok(d) => match (d.verdict, d.primary.as_ref()) {
                    (Verdict::Fault, Some(h)) => {
                        // The primary fault (and, below, the faults its adjustments correct).
                        for &b in &h.blades {
                            parts.push((h.fault_kind.clone(), b, h.severity));
                        }
                        (
                            Answer::Fault(h.fault_kind.clone()),
                            h.blades.clone(),
                            h.severity,
                        )
                    }
                    (Verdict::NoFault, _) => (Answer::NoFault, vec![], 0.0),
                    (Verdict::TrackAndBalance, _) => (Answer::TrackAndBalance, vec![], 0.0),
                    (Verdict::Combined, _) => {
                        for p in d.combination.iter().flat_map(|c| &c.parts) {
                            for &b in &p.blades {
                                parts.push((p.fault_kind.clone(), b, p.severity));
                            }
                        }
                        (Answer::Combined, vec![], 0.0)
                    }
                    _ => (Answer::UnlikeAnything, vec![], 0.0),
                },
                Err(e) => (Answer::Error(e.to_string()), vec![], 0.0),
            };
            Some(Outcome {
                fault_name: p0.fault_name.clone(),
                fault_kind: p0
                    .faults
                    .first()
                    .map(|f| KindSet::from(f.0.kind))
                    .unwrap_or_default(),
                blades: p0.faults.iter().map(|f| f.1 as u32).collect(),
                severity: p0.faults.first().map_or(0.0, |f| f.0.severity.value),
                moderate,
                predicted_kind: kind,
                predicted_blades: blades,
                predicted_severity: sev,
                truth: p0
                    .faults
                    .iter()
                    .map(|f| (f.0.kind, f.1 as u32, f.0.severity.value))
                    .collect(),
                predicted_parts: parts,
                ranked,
                no_fault_distance,
            })
        })
        .collect();
    let failed = results.iter().filter(|r| r.is_none()).count();
    if failed > 0 {
        notes.push(format!(
            "{failed} hold-out case(s) did not converge and were left out"
        ));
    }
    (outcomes, notes)
}

/// Accuracy, severity error and confusion over the moderate single-fault records, and the
/// share of moderate combined records found (on an `nb`-bladed rotor).
pub fn score(outcomes: &[Outcome], nb: u32) -> Scores {
    let both: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.moderate && o.is_combined())
        .collect();
    let combined_found =
        both.iter().filter(|o| o.combination_found(nb)).count() as f64 / both.len().max(1) as f64;
    let m: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.moderate && !o.is_combined())
        .collect();
    let n = m.len().max(1) as f64;
    let kind_ok = m
        .iter()
        .filter(|o| o.predicted_kind.kind() == Some(&o.fault_kind))
        .count();
    // The imbalance family as one kind; other answers by their names.
    let family = |k: Option<&KindSet>, name: String| {
        if k.is_some_and(super::is_imbalance) {
            "imbalance".to_string()
        } else {
            name
        }
    };
    let family_ok = m
        .iter()
        .filter(|o| {
            family(o.predicted_kind.kind(), o.predicted_kind.to_string())
                == family(Some(&o.fault_kind), o.fault_kind.to_string())
        })
        .count();
    let blade_ok = m.iter().filter(|o| o.predicted_blades == o.blades).count();
    let mut err: Vec<f64> = m
        .iter()
        .filter(|o| o.predicted_kind.kind() == Some(&o.fault_kind) && o.severity != 0.0)
        .map(|o| ((o.predicted_severity - o.severity) / o.severity).abs())
        .collect();
    err.sort_by(f64::total_cmp);
    let median = if err.is_empty() {
        f64::NAN
    } else {
        err[err.len() / 2]
    };
    let called_combined = m
        .iter()
        .filter(|o| o.predicted_kind == Answer::Combined)
        .count();
    let fp: Vec<&&Outcome> = m
        .iter()
        .filter(|o| o.fault_kind.single() == Some(FaultKind::Freeplay))
        .collect();
    let fp_found = fp
        .iter()
        .filter(|o| o.predicted_kind.kind() == Some(&o.fault_kind))
        .count();
    let mut confusion = BTreeMap::new();
    for o in &m {
        *confusion
            .entry((o.fault_kind.to_string(), o.predicted_kind.to_string()))
            .or_insert(0) += 1;
    }
    Scores {
        records: outcomes.len(),
        moderate: m.len(),
        kind_accuracy: kind_ok as f64 / n,
        family_accuracy: family_ok as f64 / n,
        equivalent_accuracy: m.iter().filter(|o| o.equivalent_found(nb)).count() as f64 / n,
        blade_accuracy: blade_ok as f64 / n,
        median_severity_error: median,
        confusion,
        combined: both.len(),
        combined_found,
        single_called_combined: called_combined as f64 / n,
        freeplay: fp.len(),
        freeplay_found: fp_found as f64 / fp.len().max(1) as f64,
    }
}

/// The confusion matrix as SVG (rows true, columns predicted, shaded by row share).
pub fn to_svg(s: &Scores) -> String {
    let (rows, cols) = labels(s);
    crate::plot::CountMatrix {
        title: format!(
            "fault type: {:.1} % right, blade {:.1} % ({} records)",
            100.0 * s.kind_accuracy,
            100.0 * s.blade_accuracy,
            s.moderate
        ),
        row_title: "true fault".into(),
        col_title: "diagnosed".into(),
        counts: rows
            .iter()
            .map(|r| {
                cols.iter()
                    .map(|c| {
                        s.confusion
                            .get(&(r.clone(), c.clone()))
                            .copied()
                            .unwrap_or(0)
                    })
                    .collect()
            })
            .collect(),
        rows,
        cols,
    }
    .to_svg()
}

/// Row (true) and column (predicted) labels of the confusion matrix, sorted; every true kind
/// is also a column, so the diagonal is complete.
fn labels(s: &Scores) -> (Vec<String>, Vec<String>) {
    let mut rows: Vec<String> = s.confusion.keys().map(|k| k.0.clone()).collect();
    rows.sort();
    rows.dedup();
    let mut cols: Vec<String> = s
        .confusion
        .keys()
        .map(|k| k.1.clone())
        .chain(rows.iter().cloned())
        .collect();
    cols.sort();
    cols.dedup();
    (rows, cols)
}

/// The scores of the cases `runs` of `holdout` (from [`run_holdout`]) under each noise seed of
/// `seeds` (options `o` otherwise): the cases are solved once, each seed costs its diagnoses.
pub fn scores_at_seeds(
    holdout: &Campaign,
    runs: &[Option<RunCase>],
    db: &SignatureIndex,
    t: &Thresholds,
    o: &EvalOptions,
    seeds: &[u64],
) -> Vec<Scores> {
    seeds
        .iter()
        .map(|&seed| {
            let o = EvalOptions { seed, ..o.clone() };
            score(&evaluate_runs(holdout, runs, db, t, &o).0, db.nb)
        })
        .collect()
}

/// One metric of [`Scores`] over several noise realizations of the same hold-out.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    pub metric: &'static str,
    /// The metric's value (a fraction) for each realization, in seed order.
    pub values: Vec<f64>,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
}

/// The headline metrics of `scores` (one per noise realization): fault type, family, blade,
/// right correction, free play found and single faults called combined, each with its mean and
/// range; a metric with no record to score in any realization (free play on a hold-out without
/// free play) is left out rather than reported as 0 %. A score that moves by a record or more
/// between realizations is noise, not a change of the classifier.
pub fn spread(scores: &[Scores]) -> Vec<Spread> {
    // (name, value, how many records it is a share of)
    type Metric = (&'static str, fn(&Scores) -> f64, fn(&Scores) -> usize);
    let metrics: [Metric; 6] = [
        ("fault type", |s| s.kind_accuracy, |s| s.moderate),
        ("family", |s| s.family_accuracy, |s| s.moderate),
        ("blade", |s| s.blade_accuracy, |s| s.moderate),
        (
            "right correction",
            |s| s.equivalent_accuracy,
            |s| s.moderate,
        ),
        ("free play found", |s| s.freeplay_found, |s| s.freeplay),
        (
            "single faults called combined",
            |s| s.single_called_combined,
            |s| s.moderate,
        ),
    ];
    metrics
        .iter()
        .filter(|&&(_, _, count)| scores.iter().any(|s| count(s) > 0))
        .map(|&(metric, get, _)| {
            let values: Vec<f64> = scores.iter().map(get).collect();
            let n = values.len().max(1) as f64;
            Spread {
                metric,
                mean: values.iter().sum::<f64>() / n,
                min: values.iter().copied().fold(f64::INFINITY, f64::min),
                max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                values,
            }
        })
        .collect()
}

/// [`spread`] over the noise seeds `seeds` as a Markdown table.
pub fn spread_markdown(spread: &[Spread], seeds: &[u64]) -> String {
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let mut out = format!(
        "over {} noise realizations (seeds {}), the same solved hold-out:\n\n| metric | mean | min | max |\n|---|---:|---:|---:|\n",
        seeds.len(),
        list.join(", ")
    );
    for m in spread {
        out.push_str(&format!(
            "| {} | {:.1} % | {:.1} % | {:.1} % |\n",
            m.metric,
            100.0 * m.mean,
            100.0 * m.min,
            100.0 * m.max
        ));
    }
    out
}

/// The scores as Markdown: summary and confusion matrix (rows true, columns predicted).
pub fn to_markdown(s: &Scores, notes: &[String]) -> String {
    let mut out = format!(
        "records: {} ({} single-fault records whose fault is of moderate or larger severity: its change from the rotor's own baseline is at least moderate at some reading)\n\nfault-type accuracy {:.1} % ({:.1} % with the imbalance family as one), blade accuracy {:.1} %, right correction (kind and blade up to the imbalance equivalence) {:.1} %, median severity error {:.1} % (those records)\n\n",
        s.records,
        s.moderate,
        100.0 * s.kind_accuracy,
        100.0 * s.family_accuracy,
        100.0 * s.blade_accuracy,
        100.0 * s.equivalent_accuracy,
        100.0 * s.median_severity_error
    );
    out.push_str(&format!(
        "single faults answered \"combined faults\": {:.1} %; free play found: {:.1} % of {}\n\n",
        100.0 * s.single_called_combined,
        100.0 * s.freeplay_found,
        s.freeplay
    ));
    if s.combined > 0 {
        out.push_str(&format!(
            "combined faults: {} moderate records, {:.1} % answered with every seeded fault on its blade (as combined faults, or a primary fault and the adjustments that correct the others)\n\n",
            s.combined,
            100.0 * s.combined_found
        ));
    }
    let (rows, cols) = labels(s);
    out.push_str("| true \\ predicted |");
    for c in &cols {
        out.push_str(&format!(" {c} |"));
    }
    out.push_str("\n|---|");
    out.push_str(&"---:|".repeat(cols.len()));
    out.push('\n');
    for r in &rows {
        out.push_str(&format!("| {r} |"));
        for c in &cols {
            let k = s
                .confusion
                .get(&((*r).clone(), (*c).clone()))
                .copied()
                .unwrap_or(0);
            out.push_str(&format!(
                " {} |",
                if k == 0 {
                    String::from(".")
                } else {
                    k.to_string()
                }
            ));
        }
        out.push('\n');
    }
    for n in notes {
        out.push_str(&format!("\nnote: {n}\n"));
    }
    out
}

/// A calibration of the classifier's likelihoods on a hold-out evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The temperature T of exp(-d^2 / (2 T^2)) that makes the seeded faults most probable
    /// over the records (maximum likelihood).
    pub temperature: f64,
    /// Records it was fitted on.
    pub records: usize,
    /// Reliability at that temperature: (lower, upper) bound of the top hypothesis' likelihood,
    /// records in the bin, share of them whose top hypothesis is right.
    pub reliability: Vec<(f64, f64, usize, f64)>,
}

/// Fits the likelihood temperature on the scored single-fault records (`moderate`, with
/// hypotheses): the T in [0.02, 50] maximizing the sum of log(likelihood of the seeded fault
/// on its blade), by golden-section search on log T. None without records.
pub fn calibrate(outcomes: &[Outcome]) -> Option<Calibration> {
    use super::classifier::likelihoods;
    let m: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.moderate && !o.is_combined() && !o.ranked.is_empty())
        .collect();
    if m.is_empty() {
        return None;
    }
    let nll = |t: f64| -> f64 {
        m.iter()
            .map(|o| {
                let d: Vec<f64> = o.ranked.iter().map(|r| r.0).collect();
                let (l, _) = likelihoods(&d, o.no_fault_distance, t);
                let right: f64 = l.iter().zip(&o.ranked).filter(|p| p.1.1).map(|p| p.0).sum();
                -right.max(1e-300).ln()
            })
            .sum()
    };
    let (mut a, mut b) = (0.02f64.ln(), 50f64.ln());
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if nll(c.exp()) < nll(d.exp()) {
            b = d;
        } else {
            a = c;
        }
    }
    Some(reliability_at(outcomes, (0.5 * (a + b)).exp()))
}

/// The reliability of the likelihoods at a given temperature on the scored single-fault
/// records: for a calibration fitted on other records (a development set), its check on these.
pub fn reliability_at(outcomes: &[Outcome], temperature: f64) -> Calibration {
    use super::classifier::likelihoods;
    let m: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.moderate && !o.is_combined() && !o.ranked.is_empty())
        .collect();
    let bins = [(0.0, 0.5), (0.5, 0.8), (0.8, 0.95), (0.95, 1.0 + 1e-12)];
    let mut counts = vec![(0usize, 0usize); bins.len()];
    for o in &m {
        let d: Vec<f64> = o.ranked.iter().map(|r| r.0).collect();
        let (l, _) = likelihoods(&d, o.no_fault_distance, temperature);
        let top = l[0];
        if let Some(i) = bins.iter().position(|&(lo, hi)| top >= lo && top < hi) {
            counts[i].0 += 1;
            counts[i].1 += usize::from(o.ranked[0].1);
        }
    }
    Calibration {
        temperature,
        records: m.len(),
        reliability: bins
            .iter()
            .zip(counts)
            .map(|(&(lo, hi), (n, ok))| {
                (
                    lo,
                    hi.min(1.0),
                    n,
                    if n == 0 {
                        f64::NAN
                    } else {
                        ok as f64 / n as f64
                    },
                )
            })
            .collect(),
    }
}

impl Calibration {
    /// As Markdown.
    pub fn to_markdown(&self) -> String {
        format!(
            "calibration: temperature {:.3} (likelihood exp(-d^2 / (2 T^2)), fitted on {} records)\n\n{}",
            self.temperature,
            self.records,
            self.reliability_table()
        )
    }

    /// The reliability table alone, as Markdown.
    pub fn reliability_table(&self) -> String {
        let mut s =
            String::from("| top likelihood | records | top hypothesis right |\n|---|---:|---:|\n");
        for (lo, hi, n, acc) in &self.reliability {
            let acc = if n == &0 {
                "-".to_string()
            } else {
                format!("{:.0} %", 100.0 * acc)
            };
            s.push_str(&format!("| {lo:.2}-{hi:.2} | {n} | {acc} |\n"));
        }
        s
    }

    /// The calibration file diagnose reads (`DB/calibration.toml`).
    pub fn to_toml(&self, holdout: &str) -> String {
        format!(
            "# Likelihood calibration of this signature database, written by `rotorfault evaluate --calibrate`.\n# diagnose reads it: likelihoods exp(-d^2 / (2 T^2)) with T = temperature.\ntemperature = {}\nholdout = {:?}\nrecords = {}\n",
            self.temperature, holdout, self.records
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_of_a_metric_is_its_mean_and_range_and_an_empty_one_is_left_out() {
        let mut wrong = outcome(true);
        wrong.predicted_blades = vec![2];
        let right = score(&[outcome(true), outcome(true)], 4);
        let half = score(&[outcome(true), wrong], 4);
        assert_eq!((right.freeplay, right.equivalent_accuracy), (0, 1.0));
        let s = spread(&[right, half.clone(), half]);
        let names: Vec<&str> = s.iter().map(|m| m.metric).collect();
        assert!(!names.contains(&"free play found"), "{names:?}");
        let rc = s.iter().find(|m| m.metric == "right correction").unwrap();
        assert_eq!(rc.values, vec![1.0, 0.5, 0.5]);
        assert!((rc.mean - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!((rc.min, rc.max), (0.5, 1.0));
        assert!(spread(&[]).is_empty());
    }

    fn outcome(right_first: bool) -> Outcome {
        // Two hypotheses at distances 0 and 1: the nearer is the seeded fault or not.
        Outcome {
            fault_name: "f".into(),
            fault_kind: FaultKind::Tab.into(),
            blades: vec![1],
            severity: 1.0,
            moderate: true,
            predicted_kind: Answer::Fault(FaultKind::Tab.into()),
            predicted_blades: vec![1],
            predicted_severity: 1.0,
            truth: vec![(FaultKind::Tab, 1, 1.0)],
            predicted_parts: vec![],
            ranked: vec![(0.0, right_first), (1.0, !right_first)],
            no_fault_distance: 100.0,
        }
    }

    /// With the seeded fault nearest in a share 1 - f of the records, the likelihood of the
    /// nearer of two hypotheses 1 apart is sigma(1 / (2 T^2)); maximum likelihood sets it to
    /// 1 - f, so T = (2 logit(1 - f))^-1/2: 0.6746 for f = 0.25.
    #[test]
    fn the_temperature_is_the_maximum_likelihood_one() {
        let outs: Vec<Outcome> = (0..8).map(|i| outcome(i >= 2)).collect();
        let c = calibrate(&outs).unwrap();
        let want = (1.0 / (2.0 * 3f64.ln())).sqrt();
        assert!((c.temperature - want).abs() < 1e-4, "{}", c.temperature);
        assert_eq!(c.records, 8);
        // Reliability: all eight have a top likelihood of 0.75 (bin 0.50-0.80), 6 right:
        // calibrated, the stated confidence is the observed accuracy.
        let bin = c.reliability.iter().find(|b| b.2 > 0).unwrap();
        assert_eq!((bin.0, bin.2), (0.5, 8));
        assert!((bin.3 - 0.75).abs() < 1e-12);
        assert!(c.to_toml("h").contains("temperature = 0.674"));
        // Nothing to fit on: None.
        assert!(calibrate(&[]).is_none());
    }
}
