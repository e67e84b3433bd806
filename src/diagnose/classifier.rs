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

use std::collections::BTreeMap;

use super::index::{IndexEntry, SignatureIndex};
use super::record::{Record, Regime};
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
    NoFault,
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
    pub no_fault_likelihood: f64,
    pub hypotheses: Vec<Hypothesis>,
    /// Combined faults, when they explain the record and no single fault does.
    pub combination: Option<Combination>,
    /// Readings the database has no counterpart for (ignored), and other notes.
    pub notes: Vec<String>,
}

/// Why a record cannot be diagnosed against a database.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DiagnoseError {
    #[error("regime {speed_kt} kt: the database has no condition within 10 kt (it has {have})")]
    RegimeNotInDatabase { speed_kt: f64, have: String },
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
        extra: &mut f64,
        unknown: &mut Vec<String>,
    ) -> (Vec<f64>, Vec<bool>) {
        let mut r = vec![0.0; self.len()];
        let mut m = vec![false; self.len()];
        for v in &g.vibration {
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
                r[j + 1] = lg;
                m[j] = true;
                m[j + 1] = true;
            } else {
                *extra += fl * fl + lg * lg;
                unknown.push(format!(
                    "track of blade {}: the database's rotor has {} blades (compared with zero)",
                    t.blade, self.ix.nb
                ));
            }
        }
        (r, m)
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
    /// Sums over the masked components of (r - a) . (r - a), (r - a) . (b - a), (b - a) . (b - a).
    fn segment(&self, active: &[usize], a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64, f64) {
        let (mut uu, mut uv, mut vv) = (0.0, 0.0, 0.0);
        for g in 0..self.r.len() {
            for &j in active {
                if self.m[g][j] {
                    let u = self.r[g][j] - a[g][j];
                    let v = b[g][j] - a[g][j];
                    uu += u * u;
                    uv += u * v;
                    vv += v * v;
                }
            }
        }
        (uu, uv, vv)
    }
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
        .map(|k| {
            let mut sq: std::collections::BTreeMap<usize, (f64, f64)> = Default::default();
            for (v, &(reading, level)) in columns[chosen[k]].values.iter().zip(readings) {
                sq.entry(reading).or_insert((0.0, level)).0 += (x[k] * v).powi(2);
            }
            sq.values().any(|(s2, level)| s2.sqrt() >= *level)
        })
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
            "balance: {} {:.2} {unit} at the balance station of blade {on}",
            if severity > 0.0 { "remove" } else { "add" },
            severity.abs()
        ),
        FaultKind::PitchLink => {
            let clicks = if unit == "clicks" {
                severity
            } else {
                severity / DEG_PER_CLICK
            };
            format!(
                "adjust the pitch link of blade {on} {:.0} clicks {}",
                clicks.abs(),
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
    }
}

/// Diagnoses `record` against the signature index `db` (any stored blade; every
/// dissimilarity draw of a fault entry is a grid of its own).
pub fn diagnose(
    record: &Record,
    db: &SignatureIndex,
    t: &Thresholds,
) -> Result<Diagnosis, DiagnoseError> {
    diagnose_calibrated(record, db, t, 1.0)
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
    if db.entries.is_empty() {
        return Err(DiagnoseError::EmptyDatabase);
    }
    let nb = db.nb;
    if nb == 0 {
        return Err(DiagnoseError::Unusable(
            "the database has no blade track (no blades)".into(),
        ));
    }
    let mut speeds: Vec<f64> = db.entries.iter().map(|e| e.speed_kt).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut notes = Vec::new();
    // Per regime: the database speed it is matched to.
    let mut matched = Vec::new();
    for g in &record.regimes {
        let near = speeds
            .iter()
            .copied()
            .min_by(|a, b| (a - g.speed_kt).abs().total_cmp(&(b - g.speed_kt).abs()));
        match near {
            Some(v) if (v - g.speed_kt).abs() <= 10.0 => {
                if v != g.speed_kt {
                    notes.push(format!(
                        "regime {} kt compared with the database's {v} kt",
                        g.speed_kt
                    ));
                }
                matched.push(v);
            }
            _ => {
                return Err(DiagnoseError::RegimeNotInDatabase {
                    speed_kt: g.speed_kt,
                    have: speeds
                        .iter()
                        .map(|s| format!("{s} kt"))
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
    }
    let mut space = Space::new(db, t);
    let mut extra = 0.0;
    let mut unknown = Vec::new();
    let (r, m): (Vec<_>, Vec<_>) = record
        .regimes
        .iter()
        .map(|g| space.record(g, &mut extra, &mut unknown))
        .unzip();
    space.activate(&m);
    let rec = Masked { r, m };
    notes.extend(unknown);
    notes.sort();
    notes.dedup();
    let zero = vec![vec![0.0; space.len()]; matched.len()];
    let record_size = (rec.segment(&space.active, &zero, &zero).0 + extra).sqrt();

    // Grids: (fault name, blades, draw) -> severity -> entry per matched regime.
    type Grid<'a> =
        BTreeMap<(&'a str, &'a [u32], Option<u32>), Vec<(f64, Vec<Option<&'a IndexEntry>>)>>;
    let mut grids: Grid = BTreeMap::new();
    for e in &db.entries {
        if e.blades.is_empty() || !matched.contains(&e.speed_kt) {
            continue;
        }
        let grid = grids
            .entry((e.fault_name.as_str(), e.blades.as_slice(), e.draw))
            .or_default();
        let pos = match grid.iter().position(|p| p.0 == e.severity) {
            Some(p) => p,
            None => {
                grid.push((e.severity, vec![None; matched.len()]));
                grid.len() - 1
            }
        };
        for (i, &kt) in matched.iter().enumerate() {
            if kt == e.speed_kt {
                grid[pos].1[i] = Some(e);
            }
        }
    }

    let mut hyps: Vec<Hypothesis> = Vec::new();
    let mut columns: Vec<Column> = Vec::new();
    let has_weights = db
        .entries
        .iter()
        .any(|e| e.fault_kind.single() == Some(FaultKind::MassImbalance));
    for ((name, stored, _), mut grid) in grids {
        grid.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(e0) = grid.iter().flat_map(|p| p.1.iter().flatten()).next() else {
            continue;
        };
        let (kind, unit) = (e0.fault_kind.clone(), e0.unit.clone());
        let first = stored[0];
        let has_zero = grid.iter().any(|p| p.0 == 0.0);
        for target in 1..=nb {
            let shift = (target + nb - first) % nb;
            // Grid points including zero (the baseline), as vectors per regime.
            let mut pts: Vec<(f64, Vec<Vec<f64>>)> = grid
                .iter()
                .map(|(sev, es)| {
                    let v = es
                        .iter()
                        .map(|e| {
                            let mut out = vec![0.0; space.len()];
                            if let Some(e) = e {
                                space.entry(e, shift, &mut out);
                            }
                            out
                        })
                        .collect();
                    (*sev, v)
                })
                .collect();
            if !has_zero {
                pts.push((0.0, zero.clone()));
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            // Best point on any segment between neighbouring severities: along a segment the
            // squared distance is |u|^2 - 2 x u.v + x^2 |v|^2, least at x = u.v / |v|^2.
            let mut best: Option<(f64, f64)> = None;
            for w in pts.windows(2) {
                let ((sa, fa), (sb, fb)) = (&w[0], &w[1]);
                let (uu, uv, vv) = rec.segment(&space.active, fa, fb);
                let x = if vv > 1e-300 {
                    (uv / vv).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = (uu - 2.0 * x * uv + x * x * vv).max(0.0) + extra;
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, sa + x * (sb - sa)));
                }
            }
            let blades: Vec<u32> = stored.iter().map(|b| ((b - 1 + shift) % nb) + 1).collect();
            // Influence columns for combined faults: per sign, the secant from zero to the
            // grid's largest severity of that sign, per unit severity (first draw only). The
            // centrifugal-imbalance family enters as balance weights only: moisture and a
            // trim-mass loss are first-moment changes a weight corrects (and the single
            // hypotheses still name them).
            let weight_stands_in = super::is_imbalance(&kind)
                && kind.single() != Some(FaultKind::MassImbalance)
                && has_weights;
            for sign in [1.0, -1.0] {
                if weight_stands_in {
                    break;
                }
                let far = pts
                    .iter()
                    .filter(|p| p.0 * sign > 0.0)
                    .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
                let Some((sev, v)) = far else { continue };
                if columns
                    .iter()
                    .any(|c: &Column| c.fault_name == name && c.blades == blades && c.sign == sign)
                {
                    continue;
                }
                columns.push(Column {
                    fault_name: name.to_string(),
                    fault_kind: kind.clone(),
                    unit: unit.clone(),
                    blades: blades.clone(),
                    sign,
                    values: rec.flatten(&space.active, v, 1.0 / sev.abs()),
                });
            }
            let Some((d2, sev)) = best else {
                continue;
            };
            if sev == 0.0 {
                continue; // the baseline itself is the no-fault hypothesis
            }
            // One hypothesis per (fault, blades): the nearest dissimilarity draw.
            if let Some(h) = hyps
                .iter_mut()
                .find(|h| h.fault_name == name && h.blades == blades)
            {
                if d2.sqrt() < h.distance {
                    h.distance = d2.sqrt();
                    h.severity = sev;
                    h.advice = advice(&kind, &unit, sev, &blades);
                }
                continue;
            }
            hyps.push(Hypothesis {
                advice: advice(&kind, &unit, sev, &blades),
                fault_name: name.to_string(),
                fault_kind: kind.clone(),
                blades,
                severity: sev,
                unit: unit.clone(),
                distance: d2.sqrt(),
                likelihood: 0.0,
            });
        }
    }
    hyps.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    // Likelihoods relative to the best, with "no fault" as a hypothesis at distance |record|.
    let distances: Vec<f64> = hyps.iter().map(|h| h.distance).collect();
    let (l, no_fault_likelihood) = likelihoods(&distances, record_size, temperature);
    for (h, l) in hyps.iter_mut().zip(l) {
        h.likelihood = l;
    }
    if let Some(h) = hyps.first()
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
    // Near enough to be an answer: within one threshold, or within half the record's size.
    let near = 1.0f64.max(0.5 * record_size);
    let single = hyps.first().map_or(f64::INFINITY, |h| h.distance);
    // Combined faults, when no single fault explains the record to within one threshold.
    let combination = if record_size >= 1.0 && single > 1.0 {
        let readings = rec.readings(&space, t);
        combine(&rec, &space.active, &readings, &columns, extra)
            .filter(|c| c.distance <= near && c.distance < 0.5 * single)
    } else {
        None
    };
    let verdict = if record_size < 1.0 {
        Verdict::NoFault
    } else if combination.is_some() {
        Verdict::Combined
    } else if single > near {
        Verdict::UnlikeAnything
    } else {
        Verdict::Fault
    };
    let d = Diagnosis {
        verdict,
        record_size,
        no_fault_likelihood,
        hypotheses: hyps,
        combination,
        notes,
    };
    all_finite(&d)?;
    Ok(d)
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
