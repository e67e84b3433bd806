//! The nearest-signature classifier: a reduced record (seat vibration harmonics and blade track
//! per regime) against the signatures of a dataset.
//!
//! Features: each vibration reading as the complex velocity change (cos, sin) in in/s divided by
//! the station threshold (Table 4 style, `station_velocity_in_s.moderate`), each blade's track
//! flap and lag deviation divided by the tip threshold (`tip_displacement_in.moderate`); a
//! record is compared with a signature on the readings it has. Blade index: a fault on blade k
//! is the stored fault on blade b turned by s = k - b blade spacings, so its n/rev hub-frame
//! harmonics are the stored ones times e^{i n 2 pi s / Nb} and its track pattern is the stored
//! one permuted by s (both checked against direct runs by the tests). Severity: along the
//! dataset's severity grid of the fault entry, with the baseline (zero change) as the zero of
//! the grid, by projecting the record on each segment between neighbouring severities.
//!
//! Answers: hypotheses ranked by distance (the root of the sum of squared scaled differences
//! over all readings and regimes) with a relative likelihood exp(-d^2/2), normalised over the
//! hypotheses and "no fault" (not calibrated on flight data); "no fault" when every reading is
//! below its moderate threshold; "unlike anything in the database" when the nearest hypothesis
//! is farther than the larger of 1 and half the record's own size; "combined faults" when no
//! single hypothesis comes within one threshold and a non-negative combination of unit
//! signatures does at most half as far (forward selection over NNLS fits, `combine`).

use std::collections::{BTreeMap, HashMap};

use super::index::{IndexEntry, SignatureIndex};
use super::record::{Record, Regime};
use super::regimes::{ConditionKey, Coverage, Placement};
use crate::classify::Measure;
use crate::classify::Thresholds;
use crate::fault::{DEG_PER_CLICK, FaultKind, KindSet};

/// One hypothesis.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Hypothesis {
    pub fault_name: String,
    pub fault_kind: KindSet,
    /// Blades of the hypothesis (the stored fault's blades moved to these).
    pub blades: Vec<u32>,
    pub severity: f64,
    pub unit: String,
    /// Scaled distance (1 = one moderate threshold).
    pub distance: f64,
    pub likelihood: f64,
    /// What to do.
    pub advice: String,
}

/// The verdict.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Every reading under its limit.
    NoFault,
    /// No fault: the rotor's own blade-to-blade differences explain the record (it is out of
    /// track and balance); the answer is an RT&B solution.
    TrackAndBalance,
    /// One fault explains the record: the first hypothesis.
    Fault,
    /// Several faults together explain it and no single one does: the combination.
    Combined,
    UnlikeAnything,
}

/// One fault of a combination.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Part {
    pub fault_name: String,
    pub fault_kind: KindSet,
    pub blades: Vec<u32>,
    pub severity: f64,
    pub unit: String,
    /// Its share of the record: the scaled size of its contribution (thresholds).
    pub size: f64,
    pub advice: String,
}

/// Combined faults: the record as a non-negative combination of unit signatures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Combination {
    /// Largest contribution first.
    pub parts: Vec<Part>,
    /// Scaled distance of the combination from the record.
    pub distance: f64,
}

/// A diagnosis.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    pub verdict: Verdict,
    /// Size of the record in thresholds (root of the sum of squared scaled readings).
    pub record_size: f64,
    /// Distance of "no fault": the record after the rotor's expected blade-to-blade
    /// differences ([`Nuisance`]).
    pub no_fault_distance: f64,
    pub no_fault_likelihood: f64,
    /// Single-fault hypotheses, nearest first.
    pub hypotheses: Vec<Hypothesis>,
    /// The fault a [`Verdict::Fault`] names: a hypothesis, its severity and distance refitted
    /// beside fault-size adjustments when the record needed them.
    pub primary: Option<Hypothesis>,
    /// The RT&B solution of a fault (after it is repaired) or of track and balance.
    pub adjustments: Option<TrackAndBalance>,
    /// Combined faults, when they explain the record and no single fault does.
    pub combination: Option<Combination>,
    /// Where each regime lies in the database's coverage.
    pub regimes: Vec<Placement>,
    /// Readings the database has no counterpart for (ignored), and other notes.
    pub notes: Vec<String>,
}

/// Why a record cannot be diagnosed against a database.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DiagnoseError {
    /// A regime outside what the database covers.
    #[error(transparent)]
    Coverage(#[from] super::regimes::CoverageError),
    #[error("the database has no faulted case with seat vibration or track")]
    EmptyDatabase,
    #[error("{0}")]
    Unusable(String),
}

/// The scaled feature space of an index: per vibration key (re, im) = (cos, -sin) / the
/// station threshold, then per blade (flap, lag) / the tip threshold. A vector over one regime.
/// Only the components some regime of the record has (`active`) are ever computed.
struct Space<'a> {
    ix: &'a SignatureIndex,
    sv: f64,
    st: f64,
    /// Per shift, per vibration key: (cos, sin) of n 2 pi shift / Nb.
    rot: Vec<Vec<(f64, f64)>>,
    active_vib: Vec<usize>,
    active_blades: Vec<usize>,
    active: Vec<usize>,
}

impl<'a> Space<'a> {
    fn new(ix: &'a SignatureIndex, t: &Thresholds) -> Space<'a> {
        let nb = ix.nb.max(1);
        let rot = (0..nb)
            .map(|shift| {
                let d = 2.0 * std::f64::consts::PI * shift as f64 / nb as f64;
                ix.vib_keys
                    .iter()
                    .map(|(_, n)| {
                        let (s, c) = (*n as f64 * d).sin_cos();
                        (c, s)
                    })
                    .collect()
            })
            .collect();
        Space {
            ix,
            sv: t.pair(Measure::StationVelocityInS).0,
            st: t.pair(Measure::TipDisplacementIn).0,
            rot,
            active_vib: Vec::new(),
            active_blades: Vec::new(),
            active: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        2 * (self.ix.vib_keys.len() + self.ix.nb as usize)
    }

    /// Restricts the space to the components some mask has.
    fn activate(&mut self, masks: &[Vec<bool>]) {
        let nv = self.ix.vib_keys.len();
        self.active = (0..self.len())
            .filter(|&j| masks.iter().any(|m| m[j]))
            .collect();
        self.active_vib = (0..nv)
            .filter(|&i| self.active.contains(&(2 * i)))
            .collect();
        self.active_blades = (0..self.ix.nb as usize)
            .filter(|&b| self.active.contains(&(2 * nv + 2 * b)))
            .collect();
    }

    /// An entry's scaled vector on the active components, its fault moved by `shift` blades
    /// (n/rev phases turned by n 2 pi shift / Nb, track permuted); readings the case lacks
    /// are zero.
    fn entry(&self, e: &IndexEntry, shift: u32, out: &mut [f64]) {
        let nb = self.ix.nb as usize;
        for &i in &self.active_vib {
            let v = e.vib[i];
            let (re, im) = (zero_nan(v[0]) / self.sv, -zero_nan(v[1]) / self.sv);
            let (c, s) = self.rot[shift as usize][i];
            out[2 * i] = re * c - im * s;
            out[2 * i + 1] = re * s + im * c;
        }
        let o = 2 * self.ix.vib_keys.len();
        for &to in &self.active_blades {
            let from = (to + nb - shift as usize) % nb;
            out[o + 2 * to] = zero_nan(e.track[from][0]) / self.st;
            out[o + 2 * to + 1] = zero_nan(e.track[from][1]) / self.st;
        }
    }

    /// A regime's readings as a vector and a mask of the components it has; readings outside
    /// the index go to `extra` (their squared size) and `unknown` (names).
    fn record(
        &self,
        g: &Regime,
        since_baseline: bool,
        extra: &mut f64,
        unknown: &mut Vec<String>,
    ) -> (Vec<f64>, Vec<bool>) {
        let mut r = vec![0.0; self.len()];
        let mut m = vec![false; self.len()];
        for v in &g.vibration {
            // The rotor's own blade-passage harmonics (k Nb/rev) are what every healthy
            // rotor of identical blades transmits, at a level the database's model does not
            // claim to know: an absolute reading of them is no fault evidence. Their change
            // since a baseline is.
            if !since_baseline && self.ix.nb > 0 && v.harmonic.is_multiple_of(self.ix.nb) {
                unknown.push(format!(
                    "sensor {} at {}/rev: the rotor's own blade-passage vibration, not compared without a baseline (--baseline compares its change)",
                    v.sensor, v.harmonic
                ));
                continue;
            }
            let p = v.phase_deg.to_radians();
            // v(psi) = A cos(n psi - phase): cos = A cos(phase), sin = A sin(phase).
            let (re, im) = (
                v.magnitude_in_s * p.cos() / self.sv,
                -v.magnitude_in_s * p.sin() / self.sv,
            );
            match self
                .ix
                .vib_keys
                .iter()
                .position(|k| k.0 == v.sensor && k.1 == v.harmonic)
            {
                Some(i) => {
                    r[2 * i] = re;
                    r[2 * i + 1] = im;
                    m[2 * i] = true;
                    m[2 * i + 1] = true;
                }
                None => {
                    *extra += re * re + im * im;
                    unknown.push(format!(
                        "sensor {} at {}/rev: not in the database (compared with zero)",
                        v.sensor, v.harmonic
                    ));
                }
            }
        }
        let o = 2 * self.ix.vib_keys.len();
        for t in &g.track {
            let (fl, lg) = (t.flap_in / self.st, t.lag_in / self.st);
            if (1..=self.ix.nb).contains(&t.blade) {
                let j = o + 2 * (t.blade as usize - 1);
                r[j] = fl;
                m[j] = true;
                // A lag not measured is left out, not compared as zero.
                if t.lag_measured {
                    r[j + 1] = lg;
                    m[j + 1] = true;
                }
            } else {
                *extra += fl * fl + if t.lag_measured { lg * lg } else { 0.0 };
                unknown.push(format!(
                    "track of blade {}: the database's rotor has {} blades (compared with zero)",
                    t.blade, self.ix.nb
                ));
            }
        }
        (r, m)
    }
}

impl Space<'_> {
    /// The record's readings, measured and as `after` (flattened over the record's masked
    /// components, as [`Masked::rhs`], scaled) gives them, unscaled.
    fn predict(&self, rec: &Masked, record: &Record, after: &[f64]) -> Prediction {
        let nv = self.ix.vib_keys.len();
        let mut next = after.iter().copied();
        let regimes = record
            .regimes
            .iter()
            .zip(rec.m.iter())
            .map(|(g, m)| {
                // This regime's components, in the order of `flatten`.
                let mut u = vec![f64::NAN; self.len()];
                for &j in &self.active {
                    if m[j] {
                        u[j] = next.next().unwrap_or(f64::NAN);
                    }
                }
                let vibration = g
                    .vibration
                    .iter()
                    .filter_map(|v| {
                        let i = self
                            .ix
                            .vib_keys
                            .iter()
                            .position(|k| k.0 == v.sensor && k.1 == v.harmonic)
                            // Only what was compared (not a blade-passage harmonic left out).
                            .filter(|&i| m[2 * i])?;
                        let (re, im) = (u[2 * i] * self.sv, u[2 * i + 1] * self.sv);
                        Some(VibrationPrediction {
                            sensor: v.sensor.clone(),
                            harmonic: v.harmonic,
                            before: Phasor {
                                magnitude_in_s: v.magnitude_in_s,
                                phase_deg: v.phase_deg,
                            },
                            // (re, im) = (A cos phase, -A sin phase).
                            after: Phasor {
                                magnitude_in_s: re.hypot(im),
                                phase_deg: (-im).atan2(re).to_degrees(),
                            },
                        })
                    })
                    .collect();
                let track = g
                    .track
                    .iter()
                    .filter(|t| (1..=self.ix.nb).contains(&t.blade))
                    .map(|t| {
                        let j = 2 * nv + 2 * (t.blade as usize - 1);
                        TrackPrediction {
                            blade: t.blade,
                            flap_before_in: t.flap_in,
                            flap_after_in: u[j] * self.st,
                            lag_before_in: t.lag_measured.then_some(t.lag_in),
                            lag_after_in: t.lag_measured.then_some(u[j + 1] * self.st),
                        }
                    })
                    .collect();
                RegimePrediction { vibration, track }
            })
            .collect();
        Prediction {
            vibration_limit_in_s: self.sv,
            track_limit_in: self.st,
            regimes,
        }
    }
}

fn zero_nan(x: f64) -> f64 {
    if x.is_nan() { 0.0 } else { x }
}

/// The record's masked vectors, one per regime, against models (one vector per regime).
struct Masked {
    r: Vec<Vec<f64>>,
    m: Vec<Vec<bool>>,
}

impl Masked {
    /// The masked components of model vectors (one per regime), times `scale`, in the order
    /// of [`Masked::rhs`].
    fn flatten(&self, active: &[usize], v: &[Vec<f64>], scale: f64) -> Vec<f64> {
        let mut out = Vec::new();
        for g in 0..self.r.len() {
            for &j in active {
                if self.m[g][j] {
                    out.push(v[g][j] * scale);
                }
            }
        }
        out
    }
    fn rhs(&self, active: &[usize]) -> Vec<f64> {
        self.flatten(active, &self.r, 1.0)
    }

    /// Per flattened component: which reading it belongs to (a vibration harmonic's cos and
    /// sin are one reading, a blade's flap and its lag two) and the level, in moderate units,
    /// from which a part of a combination counts as a fault there (see [`combine`]): the
    /// moderate level for seat vibration, the significant one for track (Table 4:
    /// significant / moderate).
    fn readings(&self, space: &Space, t: &Thresholds) -> Vec<(usize, f64)> {
        let (moderate, significant) = t.pair(Measure::TipDisplacementIn);
        let (vib, tip) = (1.0, significant / moderate);
        let nv = 2 * space.ix.vib_keys.len();
        let mut out = Vec::new();
        for g in 0..self.r.len() {
            for &j in &space.active {
                if self.m[g][j] {
                    let (reading, level) = if j < nv { (j / 2, vib) } else { (j, tip) };
                    out.push((g * space.len() + reading, level));
                }
            }
        }
        out
    }
}

/// A unit signature: one fault kind, on given blades, per unit severity of one sign.
struct Column {
    fault_name: String,
    fault_kind: KindSet,
    unit: String,
    blades: Vec<u32>,
    sign: f64,
    /// Masked, flattened components per unit |severity|.
    values: Vec<f64>,
}

/// Whether a change (flattened components, in the order of `readings`) makes some reading at
/// least its level (see [`Masked::readings`]): what makes a part of an answer a fault.
fn reaches_a_level(change: impl Iterator<Item = f64>, readings: &[(usize, f64)]) -> bool {
    let mut sq: BTreeMap<usize, (f64, f64)> = BTreeMap::new();
    for (x, &(reading, level)) in change.zip(readings) {
        sq.entry(reading).or_insert((0.0, level)).0 += x * x;
    }
    sq.values().any(|(s2, level)| s2.sqrt() >= *level)
}

/// Most faults a combination reports.
const MAX_PARTS: usize = 3;

/// Combined faults by non-negative least squares over the unit signatures, chosen greedily
/// (forward selection): NNLS over all of them at once overfits, because nearly opposite
/// signatures (a mass effect on blade k and on blade k + Nb/2) cancel in the 1/rev and leave
/// their track. So: start from nothing; at each step add the signature whose NNLS refit with
/// those chosen leaves the least residual, while that halves the squared residual and removes
/// at least one threshold squared, up to [`MAX_PARTS`]; then swap chosen parts for others
/// while the residual falls. A part counts as a fault only if it makes some seat vibration at
/// least moderate or some blade's track significant (Table 4): a rotor's inherent
/// dissimilarity looks like small faults (a click of pitch link, a few tenths of a pound) that
/// make the fit better but are not what is wrong with it. It shows mostly in the track ("most
/// real rotors display some degree of variation in tip displacements between blades even when
/// the rotor is considered to be in a 'tracked' condition", seed 000), hence the significant
/// level there; a seat 1/rev of 0.15 in/s is what a well-balanced rotor has (seed 000), so a
/// part that adds that much is more than a well-balanced rotor's residue. (Tuned on the
/// development set sh60_holdout: with a significant level for both, the 3.5-4 lb weights of
/// its combined records, 0.24-0.28 in/s at the seats, were dropped; with a moderate level for
/// both, the track of a dissimilar rotor became a second fault.) None unless two or more parts
/// count.
fn combine(
    rec: &Masked,
    active: &[usize],
    readings: &[(usize, f64)],
    columns: &[Column],
    extra: f64,
) -> Option<Combination> {
    use nalgebra::{DMatrix, DVector};
    let b = DVector::from_vec(rec.rhs(active));
    let m = b.len();
    if m == 0 || columns.is_empty() {
        return None;
    }
    let matrix =
        |cols: &[usize]| DMatrix::from_fn(m, cols.len(), |i, j| columns[cols[j]].values[i]);
    let mut chosen: Vec<usize> = Vec::new();
    let mut x = DVector::zeros(0);
    let mut r2 = b.norm_squared();
    while chosen.len() < MAX_PARTS {
        let step = (0..columns.len())
            .filter(|j| {
                // One part per fault and blade set.
                !chosen.iter().any(|&c| {
                    columns[c].fault_name == columns[*j].fault_name
                        && columns[c].blades == columns[*j].blades
                })
            })
            .map(|j| {
                let mut cols = chosen.clone();
                cols.push(j);
                let (x, r) = super::nnls::nnls(&matrix(&cols), &b);
                (cols, x, r)
            })
            .min_by(|p, q| p.2.total_cmp(&q.2));
        let Some((cols, xs, r)) = step else { break };
        if !(r <= 0.5 * r2 && r2 - r >= 1.0) || xs.iter().any(|&v| v <= 0.0) {
            break;
        }
        (chosen, x, r2) = (cols, xs, r);
    }
    // Swaps: a greedy first pick can be a stand-in for two faults at once (a pitch link for a
    // tab and part of a weight); replace any chosen part by any other signature while that
    // lowers the residual.
    let mut improved = chosen.len() >= 2;
    let mut rounds = 0;
    while improved && rounds < 4 {
        improved = false;
        rounds += 1;
        for k in 0..chosen.len() {
            for j in 0..columns.len() {
                let clash = chosen.iter().enumerate().any(|(i, &c)| {
                    i != k
                        && columns[c].fault_name == columns[j].fault_name
                        && columns[c].blades == columns[j].blades
                });
                if clash || chosen[k] == j {
                    continue;
                }
                let mut cols = chosen.clone();
                cols[k] = j;
                let (xs, r) = super::nnls::nnls(&matrix(&cols), &b);
                if r < r2 * (1.0 - 1e-9) && xs.iter().all(|&v| v > 0.0) {
                    (chosen, x, r2) = (cols, xs, r);
                    improved = true;
                }
            }
        }
    }
    // Does part k count (some reading at its level)?
    let counts: Vec<bool> = (0..chosen.len())
        .map(|k| reaches_a_level(columns[chosen[k]].values.iter().map(|v| x[k] * v), readings))
        .collect();
    if counts.iter().filter(|&&s| s).count() < 2 {
        return None;
    }
    let mut parts: Vec<Part> = chosen
        .iter()
        .enumerate()
        .filter(|&(k, _)| counts[k])
        .map(|(k, &j)| {
            let c = &columns[j];
            let severity = c.sign * x[k];
            Part {
                advice: advice(&c.fault_kind, &c.unit, severity, &c.blades),
                fault_name: c.fault_name.clone(),
                fault_kind: c.fault_kind.clone(),
                blades: c.blades.clone(),
                severity,
                unit: c.unit.clone(),
                size: x[k] * c.values.iter().map(|v| v * v).sum::<f64>().sqrt(),
            }
        })
        .collect();
    parts.sort_by(|a, b| b.size.total_cmp(&a.size));
    Some(Combination {
        parts,
        distance: (r2 + extra).sqrt(),
    })
}

/// The blade-to-blade differences a rotor is expected to have without any fault (the nuisance
/// of a diagnosis): standard deviations of the balance-weight, pitch and trim-tab differences
/// between blades. The diagnosis marginalises over them (see [`diagnose_with`]), so that a
/// rotor's own dissimilarity is not read as a second fault.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Nuisance {
    pub mass_lb: f64,
    pub pitch_deg: f64,
    pub tab_in: f64,
}

impl Nuisance {
    /// Without a baseline: a rotor in service, 0.8 lb, 0.08 deg (two clicks) and 0.008 in,
    /// four times the dissimilarity of the development set `sh60_dissimilar` (and eight times
    /// `sh60_holdout`'s): a healthy rotor's 1/rev of 0.15 in/s (seed 000) takes blade
    /// differences of that order. Chosen on the development sets (sh60_holdout, sh60_speeds,
    /// sh60_weights, sh60_dissimilar; a prior of 1, 2, 3, 4 and 6 times 0.2 lb, 0.02 deg,
    /// 0.002 in gave right corrections of 91, 95, 98, 98 and 98 % on sh60_dissimilar and
    /// 100 % on the others from twice up), never on the test sets.
    pub const ABSOLUTE: Nuisance = Nuisance {
        mass_lb: 0.8,
        pitch_deg: 0.08,
        tab_in: 0.008,
    };
    /// With a baseline (the record is the change since a healthy record of the same
    /// aircraft): what is left of the dissimilarity is its interaction with the fault and the
    /// noise of two records, 0.05 lb, 0.005 deg, 0.0005 in (chosen on sh60_dissimilar at five
    /// times sh60_holdout's dissimilarity: 0.02, 0.05 and 0.1 lb gave 97.6, 98.4 and 98.4 %).
    pub const CHANGE: Nuisance = Nuisance {
        mass_lb: 0.05,
        pitch_deg: 0.005,
        tab_in: 0.0005,
    };

    /// The default: [`Self::CHANGE`] for the change since a baseline, else [`Self::ABSOLUTE`].
    pub fn default_for(baseline: bool) -> Nuisance {
        if baseline {
            Nuisance::CHANGE
        } else {
            Nuisance::ABSOLUTE
        }
    }
}

/// The resolution of the adjustments an RT&B solution names.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Resolution {
    /// Balance-weight increment, lb (a washer of the blade's balance pocket).
    pub weight_lb: f64,
    /// Pitch-link adjustment, clicks (whole clicks).
    pub clicks: f64,
    /// Trim-tab bend step, in (what a tab-bending tool sets and a tab gauge reads).
    pub tab_in: f64,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            weight_lb: 0.1,
            clicks: 1.0,
            tab_in: 0.005,
        }
    }
}

/// Options of a diagnosis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Likelihood temperature (see [`likelihoods`]; 1: uncalibrated).
    pub temperature: f64,
    pub nuisance: Nuisance,
    pub resolution: Resolution,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            temperature: 1.0,
            nuisance: Nuisance::ABSOLUTE,
            resolution: Resolution::default(),
        }
    }
}

/// One adjustment of an RT&B solution.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Adjustment {
    pub kind: FaultKind,
    pub blade: u32,
    pub unit: String,
    /// The fault it corrects, in `unit` (the adjustment is its opposite): a whole number of
    /// resolution steps.
    pub corrects: f64,
    pub advice: String,
}

/// The RT&B solution of a diagnosis (see [`super::rtb`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrackAndBalance {
    /// The fewest adjustments that bring every reading under its limit.
    pub adjustments: Vec<Adjustment>,
    /// Solved after the primary fault is repaired (a fault no adjustment corrects); false when
    /// it is of the whole record (track and balance, or a fault that is itself an adjustment,
    /// whose correction is then one of the adjustments).
    pub after_repair: bool,
    /// Every reading under its limit after them (false: the best that adjustments can do).
    pub within_limits: bool,
    /// Largest reading over its limit (the moderate threshold) before and after, where
    /// "before" is after the primary fault is repaired.
    pub largest_before: f64,
    pub largest_after: f64,
    /// The record's readings as measured and as predicted after the repair (when
    /// `after_repair`) and the adjustments, for charts; not part of the JSON answer.
    #[serde(skip)]
    pub predicted: Prediction,
}

/// A harmonic reading as a magnitude and a phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Phasor {
    /// Velocity amplitude, in/s.
    pub magnitude_in_s: f64,
    /// Phase in blade 1's azimuth, deg, (-180, 180]: the convention a record is converted to
    /// when read ([`super::record::Vibration::phase_deg`]; v(psi) = A cos(n psi - phase)).
    pub phase_deg: f64,
}

/// One seat-vibration reading of a regime, measured and predicted.
#[derive(Clone, Debug, PartialEq)]
pub struct VibrationPrediction {
    /// The station, as the record's reading names it.
    pub sensor: String,
    /// The harmonic, n/rev.
    pub harmonic: u32,
    /// As the record gives it.
    pub before: Phasor,
    /// Predicted after the advised repair and adjustments.
    pub after: Phasor,
}

/// One blade's track, measured and predicted, in (as [`super::record::Track`]: flap up, lag
/// lead).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackPrediction {
    /// Blade number, 1 to the rotor's blade count.
    pub blade: u32,
    /// The flap as the record gives it.
    pub flap_before_in: f64,
    /// The flap predicted after the advised repair and adjustments.
    pub flap_after_in: f64,
    /// The lag as the record gives it, when it measures it.
    pub lag_before_in: Option<f64>,
    /// The lag predicted after, when the record measures it.
    pub lag_after_in: Option<f64>,
}

/// A regime's readings, measured and predicted: those the RT&B search compares (a reading the
/// database has no counterpart for is in neither list).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RegimePrediction {
    /// Its seat-vibration readings, in the order of the record's regime.
    pub vibration: Vec<VibrationPrediction>,
    /// Its blades' track, in the order of the record's regime.
    pub track: Vec<TrackPrediction>,
}

/// The readings of a record, as measured and as predicted after an RT&B solution, in physical
/// units: the RT&B search's own readings after it (the record's scaled readings less the
/// repaired fault's signature, less each adjustment's size times its influence), unscaled.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prediction {
    /// The limit of a vibration reading (the moderate station velocity of the thresholds),
    /// in/s: the RT&B search's.
    pub vibration_limit_in_s: f64,
    /// The limit of a blade's flap or lag (the moderate tip displacement), in.
    pub track_limit_in: f64,
    /// One per regime of the record, in its order.
    pub regimes: Vec<RegimePrediction>,
}

impl Prediction {
    /// The largest predicted reading over its limit (a vibration's magnitude, a blade's flap
    /// or lag alone), as [`TrackAndBalance::largest_after`] measures it; 0 without readings.
    pub fn largest_after(&self) -> f64 {
        let mut m = 0.0f64;
        for g in &self.regimes {
            for v in &g.vibration {
                m = m.max(v.after.magnitude_in_s / self.vibration_limit_in_s);
            }
            for t in &g.track {
                m = m.max(t.flap_after_in.abs() / self.track_limit_in);
                if let Some(l) = t.lag_after_in {
                    m = m.max(l.abs() / self.track_limit_in);
                }
            }
        }
        m
    }
}

/// Whether faults of this kind and unit are corrected by an adjustment, and its resolution
/// step in that unit.
fn adjustment_step(kind: FaultKind, unit: &str, r: &Resolution) -> Option<f64> {
    match (kind, unit) {
        (FaultKind::MassImbalance, "lb") => Some(r.weight_lb),
        (FaultKind::MassImbalance, "kg") => Some(r.weight_lb * crate::units::KG_PER_LB),
        (FaultKind::MassImbalance, "g") => Some(r.weight_lb * crate::units::KG_PER_LB * 1e3),
        (FaultKind::PitchLink, "clicks") => Some(r.clicks),
        (FaultKind::PitchLink, "deg") => Some(r.clicks * DEG_PER_CLICK),
        (FaultKind::Tab, "in") => Some(r.tab_in),
        _ => None,
    }
}

/// The nuisance standard deviation of an adjustable kind in its unit.
fn nuisance_sd(kind: FaultKind, unit: &str, n: &Nuisance) -> f64 {
    match (kind, unit) {
        (FaultKind::MassImbalance, "kg") => n.mass_lb * crate::units::KG_PER_LB,
        (FaultKind::MassImbalance, "g") => n.mass_lb * crate::units::KG_PER_LB * 1e3,
        (FaultKind::MassImbalance, _) => n.mass_lb,
        (FaultKind::PitchLink, "clicks") => n.pitch_deg / DEG_PER_CLICK,
        (FaultKind::PitchLink, _) => n.pitch_deg,
        _ => n.tab_in,
    }
}

/// Said with every pitch-link answer: a link the blade's moment keeps loaded to one side never
/// opens its bearing's play, which then shifts the pitch like a misadjustment of half the play
/// (docs/validation.md section 5), so the two have one signature in steady flight.
const PLAY_FIRST: &str = "; first check its rod-end bearings for play (in a loaded link, play \
                          shifts the pitch as a misadjustment does)";

/// What to do about a fault: an adjustment where the fault is one (balance weight, pitch
/// link, trim tab in inches), otherwise an inspection. Exhaustive over the kinds, so a new kind
/// without advice does not compile.
fn advice(kinds: &KindSet, unit: &str, severity: f64, blades: &[u32]) -> String {
    let on = blades
        .iter()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let inspect = || format!("inspect / replace: {kinds} on blade {on} (not an adjustment)");
    let Some(kind) = kinds.single() else {
        return inspect();
    };
    match kind {
        FaultKind::MassImbalance => format!(
            "{} {:.2} {unit} at the balance station of blade {on}",
            if severity > 0.0 { "remove" } else { "add" },
            severity.abs()
        ),
        FaultKind::PitchLink => {
            let clicks = if unit == "clicks" {
                severity
            } else {
                severity / DEG_PER_CLICK
            };
            let n = clicks.abs().round();
            if n == 0.0 {
                return format!(
                    "pitch link of blade {on}: less than half a click ({:.2} deg); no adjustment{}",
                    (clicks * DEG_PER_CLICK).abs(),
                    PLAY_FIRST
                );
            }
            format!(
                "adjust the pitch link of blade {on} {n:.0} click{} {}{PLAY_FIRST}",
                if n == 1.0 { "" } else { "s" },
                if clicks < 0.0 { "up" } else { "down" }
            )
        }
        FaultKind::Tab if unit == "in" => format!(
            "bend the trim tab of blade {on} {:.3} in {}",
            severity.abs(),
            if severity > 0.0 { "down" } else { "up" }
        ),
        // A damaged flap (a tab angle in degrees) is no bend to set.
        FaultKind::Tab
        | FaultKind::Moisture
        | FaultKind::TrimMassLoss
        | FaultKind::PitchControl
        | FaultKind::LagDamper
        | FaultKind::Freeplay
        | FaultKind::CgShift
        | FaultKind::StiffnessLoss => inspect(),
        FaultKind::FlapStuck => format!(
            "the trailing-edge flap of blade {on} is stuck at {severity:.1} deg: inspect its \
             actuator and hinge (not an adjustment)"
        ),
        FaultKind::FlapGain => format!(
            "the flap actuator of blade {on} has lost {severity:.0} % of its authority: inspect \
             the actuator (not an adjustment)"
        ),
        FaultKind::FlapFreeplay => format!(
            "the flap drive of blade {on} has {severity:.1} deg of play: inspect the actuator's \
             linkage and hinge bearings (not an adjustment)"
        ),
    }
}

/// Diagnoses `record` against the signature index `db` (any stored blade; every
/// dissimilarity draw of a fault entry is a grid of its own), uncalibrated, without a baseline.
pub fn diagnose(
    record: &Record,
    db: &SignatureIndex,
    t: &Thresholds,
) -> Result<Diagnosis, DiagnoseError> {
    diagnose_with(record, db, t, &Options::default())
}

/// Relative likelihoods of hypotheses at scaled `distances` and of "no fault" at
/// `no_fault_distance`: exp(-d^2 / (2 T^2)) normalised over all of them, T the calibration
/// `temperature` (1: the moderate threshold as one standard deviation, uncalibrated).
pub fn likelihoods(distances: &[f64], no_fault_distance: f64, temperature: f64) -> (Vec<f64>, f64) {
    let t2 = temperature * temperature;
    let nf2 = no_fault_distance * no_fault_distance;
    let dmin2 = distances.iter().map(|d| d * d).fold(nf2, f64::min);
    let w = |d2: f64| (-0.5 * (d2 - dmin2) / t2).exp();
    let total = distances.iter().map(|d| w(d * d)).sum::<f64>() + w(nf2);
    (
        distances.iter().map(|d| w(d * d) / total).collect(),
        w(nf2) / total,
    )
}

/// [`diagnose`] with likelihoods at a calibration temperature (see [`likelihoods`]).
pub fn diagnose_calibrated(
    record: &Record,
    db: &SignatureIndex,
    t: &Thresholds,
    temperature: f64,
) -> Result<Diagnosis, DiagnoseError> {
    let o = Options {
        temperature,
        ..Options::default()
    };
    diagnose_with(record, db, t, &o)
}

/// The nuisance metric: Q(u, v) = u . v - (S'u)' (S'S + D)^-1 (S'v), the squared distance left
/// after the best blade-to-blade differences (columns S, unit changes of the adjustable
/// kinds) with a Gaussian prior of standard deviations sd (D = diag(1/sd^2)): the
/// minimum over a of |u - S a|^2 + |a / sd|^2 is Q(u, u).
struct Metric<'a> {
    s: Vec<&'a [f64]>,
    kinv: Vec<f64>,
}

impl<'a> Metric<'a> {
    fn new(cols: &'a [AdjColumn]) -> Metric<'a> {
        let n = cols.len();
        let mut k = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                k[i * n + j] = crate::linalg::dot(&cols[i].c.values, &cols[j].c.values);
            }
            k[i * n + i] += 1.0 / (cols[i].sd * cols[i].sd);
        }
        // Without adjustable columns (or a singular K, which the ridge rules out) the metric is
        // the plain one.
        match crate::linalg::Lu::new(&k, n) {
            Some(lu) if n > 0 => Metric {
                s: cols.iter().map(|c| c.c.values.as_slice()).collect(),
                kinv: lu.inverse(),
            },
            _ => Metric {
                s: Vec::new(),
                kinv: Vec::new(),
            },
        }
    }

    fn project(&self, u: &[f64]) -> Vec<f64> {
        self.s.iter().map(|c| crate::linalg::dot(c, u)).collect()
    }

    /// `u` with its projection S u and K^-1 S u, so that Q of two of them is two dot products.
    fn proj(&self, u: Vec<f64>) -> Proj {
        let su = self.project(&u);
        let n = su.len();
        let ks = (0..n)
            .map(|i| crate::linalg::dot(&self.kinv[i * n..(i + 1) * n], &su))
            .collect();
        Proj { x: u, s: su, ks }
    }

    /// min over z of Q(u - F z), F the columns `free`: the residual and z.
    fn fit(&self, u: &Proj, free: &[&Proj]) -> Option<(f64, Vec<f64>)> {
        let k = free.len();
        let mut a = vec![0.0; k * k];
        let mut b = vec![0.0; k];
        for i in 0..k {
            b[i] = free[i].q(u);
            for j in 0..k {
                a[i * k + j] = free[i].q(free[j]);
            }
            a[i * k + i] += 1e-12;
        }
        let z = crate::linalg::solve_small(&a, &b, k)?;
        let r = u.q(u) - crate::linalg::dot(&z, &b);
        z.iter().all(|v| v.is_finite()).then_some((r.max(0.0), z))
    }
}

/// A vector in the nuisance metric with what Q needs of it: S x and K^-1 S x.
#[derive(Clone)]
struct Proj {
    x: Vec<f64>,
    s: Vec<f64>,
    ks: Vec<f64>,
}

impl Proj {
    /// Q(self, other) = x . y - (S x) . K^-1 (S y).
    fn q(&self, o: &Proj) -> f64 {
        crate::linalg::dot(&self.x, &o.x) - crate::linalg::dot(&self.s, &o.ks)
    }

    /// self + c o (every part is linear in x).
    fn plus(&self, c: f64, o: &Proj) -> Proj {
        let f = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a + c * b).collect();
        Proj {
            x: f(&self.x, &o.x),
            s: f(&self.s, &o.s),
            ks: f(&self.ks, &o.ks),
        }
    }
}

/// A unit change of an adjustable kind on one blade (a weight, a pitch link, a tab), from the
/// database's smallest severities of that kind: the mean of the secants from zero to the
/// smallest positive and the smallest negative severity (a central difference): the RT&B
/// candidate, the fault entry it comes from and its nuisance standard deviation.
struct AdjColumn {
    c: super::rtb::Candidate,
    fault_name: String,
    sd: f64,
}

/// A single-fault hypothesis as found: the public part, its best point and its grid points
/// (flattened) for refitting beside adjustments.
struct Found {
    h: Hypothesis,
    point: Vec<f64>,
    pts: Vec<(f64, Vec<f64>)>,
}

/// The kind of a single-kind set that is an adjustment (its correction is an RT&B
/// adjustment), with the step in its unit.
fn adjustable(kinds: &KindSet, unit: &str, r: &Resolution) -> Option<(FaultKind, f64)> {
    let k = kinds.single()?;
    adjustment_step(k, unit, r).map(|s| (k, s))
}

/// Diagnoses `record` against the signature index `db` with options `o`.
///
/// 1. Each regime is placed among the database's conditions (speed and weight, see
///    [`super::regimes`]) and every stored signature interpolated to it.
/// 2. Hypotheses: every fault entry moved to every blade, its severity along the grid with
///    the baseline as zero, at the distance left after the rotor's expected blade-to-blade
///    differences ([`Nuisance`]; `Metric`): the minimum over small weight, pitch and tab
///    differences a of |record - signature - S a|^2 + |a / sd|^2, in moderate thresholds.
///    "No fault" is the record at that distance from zero.
/// 3. Verdict: "no fault" when the record is below one threshold (every reading under its
///    limit); "track and balance" when blade-to-blade differences alone explain it; a fault
///    when the nearest hypothesis is within the larger of one threshold and half the record's
///    size; otherwise a fault beside one or two fault-size adjustments (a pitch link beside a
///    weight: the primary fault refitted with them), when that comes within it and halves the
///    distance; otherwise combined faults when a non-negative combination of signatures does
///    and two of its faults are not adjustments (`combine`; one fault beside adjustments is a
///    fault with its adjustments); otherwise "unlike anything in the database".
/// 4. The answer to a fault or to track and balance is an RT&B solution ([`super::rtb`]): the
///    fewest weights, clicks and tab bends of the resolution `o.resolution` that bring every
///    reading under its limit, after the primary fault is repaired (or of the whole record when
///    the primary fault is itself an adjustment: its correction is one of them).
pub fn diagnose_with(
    record: &Record,
    db: &SignatureIndex,
    t: &Thresholds,
    o: &Options,
) -> Result<Diagnosis, DiagnoseError> {
    if db.entries.is_empty() {
        return Err(DiagnoseError::EmptyDatabase);
    }
    let nb = db.nb;
    if nb == 0 {
        return Err(DiagnoseError::Unusable(
            "the database has no blade track (no blades)".into(),
        ));
    }
    let cov = Coverage::of(db);
    let placements: Vec<Placement> = record
        .regimes
        .iter()
        .map(|g| cov.place(g))
        .collect::<Result<_, _>>()
        .map_err(DiagnoseError::Coverage)?;
    let mut notes: Vec<String> = placements.iter().flat_map(|p| p.notes(&cov)).collect();
    let mut space = Space::new(db, t);
    let mut extra = 0.0;
    let mut unknown = Vec::new();
    let (r, m): (Vec<_>, Vec<_>) = record
        .regimes
        .iter()
        .map(|g| space.record(g, record.since_baseline, &mut extra, &mut unknown))
        .unzip();
    space.activate(&m);
    let rec = Masked { r, m };
    notes.extend(unknown);
    notes.sort();
    notes.dedup();
    let rf = rec.rhs(&space.active);
    let dim = rf.len();
    let record_size = (crate::linalg::dot(&rf, &rf) + extra).sqrt();

    // Grids: (fault name, blades, draw) -> severity -> condition -> entry.
    type Grid<'a> = BTreeMap<
        (&'a str, &'a [u32], Option<u32>),
        Vec<(f64, HashMap<ConditionKey, &'a IndexEntry>)>,
    >;
    let mut grids: Grid = BTreeMap::new();
    for e in &db.entries {
        if e.blades.is_empty() {
            continue;
        }
        let grid = grids
            .entry((e.fault_name.as_str(), e.blades.as_slice(), e.draw))
            .or_default();
        let pos = match grid.iter().position(|p| p.0 == e.severity) {
            Some(p) => p,
            None => {
                grid.push((e.severity, HashMap::new()));
                grid.len() - 1
            }
        };
        grid[pos].1.insert(regime_key(e), e);
    }
    // A grid point interpolated to every regime, flattened; None if some regime has none of
    // its corners.
    let mut buf = vec![0.0; space.len()];
    let mut interpolated = |by: &HashMap<ConditionKey, &IndexEntry>, shift: u32| {
        let mut per: Vec<Vec<f64>> = Vec::with_capacity(placements.len());
        for p in &placements {
            let mut v = vec![0.0; space.len()];
            let mut total = 0.0;
            for (c, w) in &p.corners {
                if let Some(e) = by.get(c) {
                    space.entry(e, shift, &mut buf);
                    for &j in &space.active {
                        v[j] += w * buf[j];
                    }
                    total += w;
                }
            }
            if total < 1e-9 {
                return None;
            }
            for &j in &space.active {
                v[j] /= total;
            }
            per.push(v);
        }
        Some(rec.flatten(&space.active, &per, 1.0))
    };

    // Per grid and target blade: the severities' points (zero included).
    struct Target<'a> {
        name: &'a str,
        kind: KindSet,
        unit: String,
        blades: Vec<u32>,
        pts: Vec<(f64, Vec<f64>)>,
    }
    let mut targets: Vec<Target> = Vec::new();
    for ((name, stored, _), mut grid) in grids {
        grid.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(e0) = grid.iter().flat_map(|p| p.1.values()).next() else {
            continue;
        };
        let (kind, unit) = (e0.fault_kind.clone(), e0.unit.clone());
        let first = stored[0];
        for target in 1..=nb {
            let shift = (target + nb - first) % nb;
            let mut pts: Vec<(f64, Vec<f64>)> = grid
                .iter()
                .filter_map(|(sev, by)| Some((*sev, interpolated(by, shift)?)))
                .collect();
            if !pts.iter().any(|p| p.0 == 0.0) {
                pts.push((0.0, vec![0.0; dim]));
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            targets.push(Target {
                name,
                kind: kind.clone(),
                unit: unit.clone(),
                blades: stored.iter().map(|b| ((b - 1 + shift) % nb) + 1).collect(),
                pts,
            });
        }
    }

    // Adjustable unit columns (first draw of each fault entry).
    let mut adj: Vec<AdjColumn> = Vec::new();
    for tg in &targets {
        let (Some((kind, step)), [blade]) = (
            adjustable(&tg.kind, &tg.unit, &o.resolution),
            tg.blades.as_slice(),
        ) else {
            continue;
        };
        if adj.iter().any(|a| a.c.kind == kind && a.c.blade == *blade) {
            continue;
        }
        let secant = |sign: f64| {
            tg.pts
                .iter()
                .filter(|p| p.0 * sign > 0.0)
                .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
                .map(|(s, v)| v.iter().map(|x| x / s).collect::<Vec<f64>>())
        };
        let values = match (secant(1.0), secant(-1.0)) {
            (Some(a), Some(b)) => a.iter().zip(&b).map(|(x, y)| 0.5 * (x + y)).collect(),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => continue,
        };
        let half = nb / 2;
        let group = match kind {
            FaultKind::MassImbalance if nb.is_multiple_of(2) => (blade - 1) % half,
            _ => blade - 1,
        } as usize
            + 16 * kind as usize;
        adj.push(AdjColumn {
            c: super::rtb::Candidate {
                kind,
                blade: *blade,
                unit: tg.unit.clone(),
                step,
                group,
                values,
            },
            fault_name: tg.name.to_string(),
            sd: nuisance_sd(kind, &tg.unit, &o.nuisance),
        });
    }
    let metric = Metric::new(&adj);
    let r = metric.proj(rf.clone());
    let no_fault_distance = (r.q(&r).max(0.0) + extra).sqrt();

    // Single hypotheses: best point on any segment between neighbouring severities, in the
    // nuisance metric; one per (fault, blades), the nearest draw.
    let mut found: Vec<Found> = Vec::new();
    let mut columns: Vec<Column> = Vec::new();
    let has_weights = db
        .entries
        .iter()
        .any(|e| e.fault_kind.single() == Some(FaultKind::MassImbalance));
    for tg in &targets {
        let mut best: Option<(f64, f64, Vec<f64>)> = None;
        for w in tg.pts.windows(2) {
            let ((sa, fa), (sb, fb)) = (&w[0], &w[1]);
            let u = metric.proj(rf.iter().zip(fa).map(|(r, a)| r - a).collect());
            let v = metric.proj(fb.iter().zip(fa).map(|(b, a)| b - a).collect());
            let (uu, uv, vv) = (u.q(&u), u.q(&v), v.q(&v));
            let x = if vv > 1e-300 {
                (uv / vv).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (uu - 2.0 * x * uv + x * x * vv).max(0.0) + extra;
            if best.as_ref().is_none_or(|b| d < b.0) {
                let point = fa.iter().zip(&v.x).map(|(a, v)| a + x * v).collect();
                best = Some((d, sa + x * (sb - sa), point));
            }
        }
        // Influence columns for combined faults: per sign, the secant from zero to the grid's
        // largest severity of that sign, per unit severity (first draw only). The
        // centrifugal-imbalance family enters as balance weights only: moisture and a
        // trim-mass loss are first-moment changes a weight corrects (and the single
        // hypotheses still name them).
        let weight_stands_in = super::is_imbalance(&tg.kind)
            && tg.kind.single() != Some(FaultKind::MassImbalance)
            && has_weights;
        for sign in [1.0, -1.0] {
            if weight_stands_in {
                break;
            }
            let far = tg
                .pts
                .iter()
                .filter(|p| p.0 * sign > 0.0)
                .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
            let Some((sev, v)) = far else { continue };
            if columns.iter().any(|c: &Column| {
                c.fault_name == tg.name && c.blades == tg.blades && c.sign == sign
            }) {
                continue;
            }
            columns.push(Column {
                fault_name: tg.name.to_string(),
                fault_kind: tg.kind.clone(),
                unit: tg.unit.clone(),
                blades: tg.blades.clone(),
                sign,
                values: v.iter().map(|x| x / sev.abs()).collect(),
            });
        }
        let Some((d2, sev, point)) = best else {
            continue;
        };
        if sev == 0.0 {
            continue; // the baseline itself is the no-fault hypothesis
        }
        if let Some(f) = found
            .iter_mut()
            .find(|f| f.h.fault_name == tg.name && f.h.blades == tg.blades)
        {
            if d2.sqrt() < f.h.distance {
                f.h.distance = d2.sqrt();
                f.h.severity = sev;
                f.h.advice = advice(&tg.kind, &tg.unit, sev, &tg.blades);
                f.point = point;
                f.pts = tg.pts.clone();
            }
            continue;
        }
        found.push(Found {
            h: Hypothesis {
                advice: advice(&tg.kind, &tg.unit, sev, &tg.blades),
                fault_name: tg.name.to_string(),
                fault_kind: tg.kind.clone(),
                blades: tg.blades.clone(),
                severity: sev,
                unit: tg.unit.clone(),
                distance: d2.sqrt(),
                likelihood: 0.0,
            },
            point,
            pts: tg.pts.clone(),
        });
    }
    found.sort_by(|a, b| a.h.distance.total_cmp(&b.h.distance));
    let distances: Vec<f64> = found.iter().map(|f| f.h.distance).collect();
    let (l, no_fault_likelihood) = likelihoods(&distances, no_fault_distance, o.temperature);
    for (f, l) in found.iter_mut().zip(l) {
        f.h.likelihood = l;
    }

    let readings = rec.readings(&space, t);
    let reading_ids: Vec<usize> = readings.iter().map(|r| r.0).collect();
    // Does a change (flattened) make some reading at its level (Table 4, see `combine`)?
    let counts = |v: &[f64]| reaches_a_level(v.iter().copied(), &readings);

    let near = 1.0f64.max(0.5 * record_size);
    let single = found.first().map_or(f64::INFINITY, |f| f.h.distance);
    // (index into found, refitted severity, distance, primary point).
    let mut primary: Option<(usize, f64, f64, Vec<f64>)> = None;
    let mut combination = None;
    let verdict = if record_size < 1.0 {
        Verdict::NoFault
    } else if no_fault_distance <= 1.0 && no_fault_distance <= single {
        Verdict::TrackAndBalance
    } else if single <= near {
        let f = &found[0];
        primary = Some((0, f.h.severity, f.h.distance, f.point.clone()));
        Verdict::Fault
    } else if let Some(p) = beside_adjustments(&found, &adj, &metric, &rf, extra, &counts)
        .filter(|p| p.2 <= near && p.2 < 0.5 * single)
    {
        primary = Some(p);
        Verdict::Fault
    } else if let Some(c) = combine(&rec, &space.active, &readings, &columns, extra)
        .filter(|c| c.distance <= near && c.distance < 0.5 * single)
    {
        let faults: Vec<&Part> = c
            .parts
            .iter()
            .filter(|p| adjustable(&p.fault_kind, &p.unit, &o.resolution).is_none())
            .collect();
        if faults.len() >= 2 {
            combination = Some(c);
            Verdict::Combined
        } else {
            // One fault (or none) beside adjustments: that fault, or the largest part.
            let lead = faults.first().copied().unwrap_or(&c.parts[0]);
            match found
                .iter()
                .position(|f| f.h.fault_name == lead.fault_name && f.h.blades == lead.blades)
            {
                Some(i) => {
                    let f = &found[i];
                    primary = Some((i, lead.severity, c.distance, f.point.clone()));
                    Verdict::Fault
                }
                None => Verdict::UnlikeAnything,
            }
        }
    } else {
        Verdict::UnlikeAnything
    };

    // The RT&B solution.
    let candidates: Vec<&super::rtb::Candidate> = adj.iter().map(|a| &a.c).collect();
    let solve = |residual: &[f64], after_repair: bool| {
        let s = super::rtb::solve(residual, &reading_ids, &candidates);
        TrackAndBalance {
            predicted: space.predict(&rec, record, &s.after),
            after_repair,
            adjustments: s
                .adjustments
                .iter()
                .map(|&(j, size)| {
                    let a = &adj[j].c;
                    Adjustment {
                        kind: a.kind,
                        blade: a.blade,
                        unit: a.unit.clone(),
                        corrects: size,
                        advice: advice(&KindSet::from(a.kind), &a.unit, size, &[a.blade]),
                    }
                })
                .collect(),
            within_limits: s.within_limits,
            largest_before: s.largest_before,
            largest_after: s.largest_after,
        }
    };
    let (primary, adjustments) = match (&verdict, primary) {
        (Verdict::Fault, Some((i, sev, d, point))) => {
            let f = &found[i];
            let mut h = f.h.clone();
            h.severity = sev;
            h.distance = d;
            h.advice = advice(&h.fault_kind, &h.unit, sev, &h.blades);
            let repair = adjustable(&h.fault_kind, &h.unit, &o.resolution).is_none();
            let residual: Vec<f64> = if !repair {
                rf.clone()
            } else {
                rf.iter().zip(&point).map(|(r, p)| r - p).collect()
            };
            (Some(h), Some(solve(&residual, repair)))
        }
        (Verdict::TrackAndBalance, _) => (None, Some(solve(&rf, false))),
        _ => (None, None),
    };
    let hypotheses: Vec<Hypothesis> = found.into_iter().map(|f| f.h).collect();
    if let Some(h) = primary.as_ref().or(hypotheses.first())
        && super::is_imbalance(&h.fault_kind)
    {
        let opposite = if nb.is_multiple_of(2) {
            format!(
                "; a mass removed from blade k looks like one added on blade k + {}",
                nb / 2
            )
        } else {
            String::new()
        };
        notes.push(format!(
            "point mass, moisture and trim-mass loss all change a blade's first mass moment and share one 1/rev signature up to its radial distribution{opposite}: confirm with the track or a trial weight"
        ));
    }
    let d = Diagnosis {
        verdict,
        record_size,
        no_fault_distance,
        no_fault_likelihood,
        hypotheses,
        primary,
        adjustments,
        combination,
        regimes: placements,
        notes,
    };
    all_finite(&d)?;
    Ok(d)
}

/// The condition key of an index entry.
fn regime_key(e: &IndexEntry) -> ConditionKey {
    super::regimes::key(e.speed_kt, e.weight_lb)
}

/// Most hypotheses refitted beside adjustments.
const BESIDE_TOP: usize = 6;

/// The best of the nearest hypotheses refitted beside one or two fault-size adjustments
/// (other than its own kind on its own blade), each of which must count (some reading at its
/// level), in the nuisance metric: (index, severity, distance, primary point).
fn beside_adjustments(
    found: &[Found],
    adj: &[AdjColumn],
    metric: &Metric,
    rf: &[f64],
    extra: f64,
    counts: &dyn Fn(&[f64]) -> bool,
) -> Option<(usize, f64, f64, Vec<f64>)> {
    let mut best: Option<(usize, f64, f64, Vec<f64>)> = None;
    // Every adjustable column projected once.
    let cols: Vec<Proj> = adj
        .iter()
        .map(|a| metric.proj(a.c.values.clone()))
        .collect();
    for (i, f) in found.iter().enumerate().take(BESIDE_TOP) {
        let own = |a: &AdjColumn| {
            f.h.blades == [a.c.blade]
                && f.h.fault_kind.single() == Some(a.c.kind)
                && f.h.fault_name == a.fault_name
        };
        for w in f.pts.windows(2) {
            let ((sa, fa), (sb, fb)) = (&w[0], &w[1]);
            let u = metric.proj(rf.iter().zip(fa).map(|(r, a)| r - a).collect());
            let v = metric.proj(fb.iter().zip(fa).map(|(b, a)| b - a).collect());
            // Greedy: the best first adjustment, then the best second one.
            let mut chosen: Vec<usize> = Vec::new();
            let mut current: Option<(f64, f64, Vec<f64>)> = None; // (residual, x, z)
            for _ in 0..2 {
                let mut step: Option<(usize, f64, f64, Vec<f64>)> = None;
                for (j, a) in adj.iter().enumerate() {
                    if own(a)
                        || chosen.contains(&j)
                        || chosen.iter().any(|&c| adj[c].c.group == a.c.group)
                    {
                        continue;
                    }
                    let mut free: Vec<&Proj> = vec![&v];
                    free.extend(chosen.iter().map(|&c| &cols[c]));
                    free.push(&cols[j]);
                    let Some((mut res, mut z)) = metric.fit(&u, &free) else {
                        continue;
                    };
                    let mut x = z[0];
                    if !(0.0..=1.0).contains(&x) {
                        x = x.clamp(0.0, 1.0);
                        let Some((r2, z2)) = metric.fit(&u.plus(-x, &v), &free[1..]) else {
                            continue;
                        };
                        res = r2;
                        z = std::iter::once(x).chain(z2).collect();
                    }
                    if step.as_ref().is_none_or(|s| res < s.1) {
                        step = Some((j, res, x, z));
                    }
                }
                let Some((j, res, x, z)) = step else { break };
                if let Some(c) = &current
                    && !(res <= 0.5 * c.0 && c.0 - res >= 1.0)
                {
                    break;
                }
                chosen.push(j);
                current = Some((res, x, z));
            }
            let Some((res, x, z)) = current else { continue };
            // Every adjustment must be fault-size.
            let sizes_count = chosen.iter().enumerate().all(|(k, &j)| {
                let c: Vec<f64> = adj[j].c.values.iter().map(|v| v * z[k + 1]).collect();
                counts(&c)
            });
            if !sizes_count {
                continue;
            }
            let d = (res + extra).sqrt();
            if best.as_ref().is_none_or(|b| d < b.2) {
                let point = fa.iter().zip(&v.x).map(|(a, v)| a + x * v).collect();
                best = Some((i, sa + x * (sb - sa), d, point));
            }
        }
    }
    best
}

/// The final guard: no answer carries an infinite or NaN number (a record or database beyond
/// the ranges their readers check would give one); it is an error instead.
fn all_finite(d: &Diagnosis) -> Result<(), DiagnoseError> {
    let mut bad = vec![("record size", d.record_size)];
    bad.push(("no-fault likelihood", d.no_fault_likelihood));
    for h in &d.hypotheses {
        bad.extend([
            ("distance", h.distance),
            ("likelihood", h.likelihood),
            ("severity", h.severity),
        ]);
    }
    if let Some(tb) = &d.adjustments {
        bad.extend([
            ("largest reading before", tb.largest_before),
            ("largest reading after", tb.largest_after),
        ]);
        for g in &tb.predicted.regimes {
            for v in &g.vibration {
                bad.extend([
                    ("predicted vibration", v.after.magnitude_in_s),
                    ("predicted phase", v.after.phase_deg),
                ]);
            }
            for t in &g.track {
                bad.push(("predicted flap", t.flap_after_in));
                bad.extend(t.lag_after_in.map(|l| ("predicted lag", l)));
            }
        }
    }
    if let Some(c) = &d.combination {
        bad.push(("combination distance", c.distance));
        for p in &c.parts {
            bad.extend([("severity", p.severity), ("size", p.size)]);
        }
    }
    match bad.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((what, v)) => Err(DiagnoseError::Unusable(format!(
            "the {what} came out as {v}, not a finite number: the record or the database holds values out of range"
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::index::IndexEntry;
    use crate::diagnose::record::{Track, Vibration};

    /// A pitch-link answer says to look for bearing play first (a preloaded link's play and a
    /// misadjustment have one signature); free play is an inspection, never an adjustment.
    #[test]
    fn pitch_link_advice_asks_for_the_bearing_first() {
        let pl = KindSet::from(FaultKind::PitchLink);
        let a = advice(&pl, "clicks", -3.2, &[2]);
        assert!(
            a.starts_with("adjust the pitch link of blade 2 3 clicks up"),
            "{a}"
        );
        assert!(a.contains("rod-end bearings for play"), "{a}");
        let small = advice(&pl, "deg", 0.01, &[1]);
        assert!(
            small.contains("no adjustment") && small.contains("for play"),
            "{small}"
        );
        let play = advice(&KindSet::from(FaultKind::Freeplay), "in", 0.015, &[3]);
        assert!(play.starts_with("inspect / replace"), "{play}");
    }

    /// Per click of pitch link on blade 1: (cos, sin) at the two seats, in/s, and each blade's
    /// (flap, lag), in.
    const VIB: [[f64; 2]; 2] = [[0.03, 0.04], [-0.02, 0.01]];
    const TRACK: [[f64; 2]; 4] = [
        [0.03, -0.012],
        [-0.01, 0.004],
        [-0.01, 0.004],
        [-0.01, 0.004],
    ];

    /// A database of one fault, a pitch link on blade 1, exactly linear in its severity, at two
    /// speeds.
    fn linear_index() -> SignatureIndex {
        let mut entries = Vec::new();
        for speed_kt in [0.0, 100.0] {
            for sev in [-16.0, -8.0, 8.0, 16.0] {
                entries.push(IndexEntry {
                    fault_name: "pitch_link".into(),
                    fault_kind: KindSet::from(FaultKind::PitchLink),
                    blades: vec![1],
                    severity: sev,
                    unit: "clicks".into(),
                    speed_kt,
                    weight_lb: None,
                    draw: None,
                    vib: VIB.iter().map(|v| [sev * v[0], sev * v[1]]).collect(),
                    track: TRACK.iter().map(|t| [sev * t[0], sev * t[1]]).collect(),
                });
            }
        }
        SignatureIndex {
            nb: 4,
            vib_keys: vec![("copilot_vertical".into(), 1), ("pilot_vertical".into(), 1)],
            entries,
        }
    }

    /// The record of `clicks` of pitch link on blade 1 at 50 kt, as a record is read: each
    /// seat's 1/rev as a magnitude and the phase atan2(sin, cos).
    fn record(clicks: f64) -> Record {
        let sensors = ["copilot_vertical", "pilot_vertical"];
        Record {
            regimes: vec![Regime {
                speed_kt: 50.0,
                vibration: VIB
                    .iter()
                    .zip(sensors)
                    .map(|(v, sensor)| Vibration {
                        sensor: sensor.into(),
                        harmonic: 1,
                        magnitude_in_s: clicks * v[0].hypot(v[1]),
                        phase_deg: v[1].atan2(v[0]).to_degrees(),
                    })
                    .collect(),
                track: TRACK
                    .iter()
                    .enumerate()
                    .map(|(b, t)| Track {
                        blade: b as u32 + 1,
                        flap_in: clicks * t[0],
                        lag_in: clicks * t[1],
                        lag_measured: true,
                    })
                    .collect(),
                ..Regime::default()
            }],
            ..Record::default()
        }
    }

    /// 4.3 clicks of pitch link, whose signature is exactly linear: the RT&B solution corrects
    /// 4 whole clicks, and the readings it predicts are the 0.3 click left, each in the phase
    /// of the reading measured (the convention a record is read in, back again), each blade's
    /// track 0.3 clicks' worth; the largest of them over its limit is `largest_after`.
    #[test]
    fn the_predicted_readings_are_what_the_adjustments_leave() {
        let t = Thresholds::table4();
        let rec = record(4.3);
        let d = diagnose(&rec, &linear_index(), t).unwrap();
        let tb = d.adjustments.as_ref().expect("an RT&B solution");
        assert!(tb.within_limits && !tb.after_repair, "{tb:?}");
        assert_eq!(tb.adjustments.len(), 1, "{tb:?}");
        let a = &tb.adjustments[0];
        assert_eq!((a.kind, a.blade), (FaultKind::PitchLink, 1));
        assert!((a.corrects - 4.0).abs() < 1e-9, "{a:?}");
        let p = &tb.predicted;
        assert_eq!(
            (p.vibration_limit_in_s, p.track_limit_in),
            (
                t.pair(Measure::StationVelocityInS).0,
                t.pair(Measure::TipDisplacementIn).0
            )
        );
        let g = &p.regimes[0];
        assert_eq!(g.vibration.len(), 2);
        for (v, measured) in g.vibration.iter().zip(&rec.regimes[0].vibration) {
            assert_eq!(v.sensor, measured.sensor);
            assert_eq!(v.before.magnitude_in_s, measured.magnitude_in_s);
            let want = measured.magnitude_in_s * 0.3 / 4.3;
            assert!((v.after.magnitude_in_s - want).abs() < 1e-9, "{v:?}");
            assert!(
                crate::units::wrap_deg(v.after.phase_deg - measured.phase_deg).abs() < 1e-6,
                "{v:?}"
            );
        }
        assert_eq!(g.track.len(), 4);
        for (tr, want) in g.track.iter().zip(TRACK) {
            assert!((tr.flap_before_in - 4.3 * want[0]).abs() < 1e-12);
            assert!((tr.flap_after_in - 0.3 * want[0]).abs() < 1e-9, "{tr:?}");
            assert!(
                (tr.lag_after_in.unwrap() - 0.3 * want[1]).abs() < 1e-9,
                "{tr:?}"
            );
        }
        // The copilot seat's 0.015 in/s is the largest: a tenth of its limit.
        assert!(
            (tb.largest_after - 0.1).abs() < 1e-9,
            "{}",
            tb.largest_after
        );
        assert!((p.largest_after() - tb.largest_after).abs() < 1e-12);
        // A lag not measured is not predicted either.
        let mut rec = record(4.3);
        for t in &mut rec.regimes[0].track {
            (t.lag_in, t.lag_measured) = (0.0, false);
        }
        let d = diagnose(&rec, &linear_index(), t).unwrap();
        let tb = d.adjustments.expect("an RT&B solution");
        assert!(
            tb.predicted.regimes[0]
                .track
                .iter()
                .all(|t| t.lag_before_in.is_none() && t.lag_after_in.is_none())
        );
    }
}
