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
//! is farther than the larger of 1 and half the record's own size.

use std::collections::BTreeMap;

use super::record::{Record, Regime};
use super::signatures::Signature;
use super::thresholds::Thresholds;
use crate::classify::Measure;
use crate::fault::DEG_PER_CLICK;

/// One hypothesis.
#[derive(Clone, Debug, PartialEq)]
pub struct Hypothesis {
    pub fault_name: String,
    pub fault_kind: String,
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
    Fault,
    UnlikeAnything,
}

/// A diagnosis.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    pub verdict: Verdict,
    /// Size of the record in thresholds (root of the sum of squared scaled readings).
    pub record_size: f64,
    pub no_fault_likelihood: f64,
    pub hypotheses: Vec<Hypothesis>,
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

#[derive(Clone, Copy, Debug, PartialEq)]
struct Z {
    re: f64,
    im: f64,
}

/// A signature's features at one regime: (sensor, n) -> complex scaled change; blade -> (flap,
/// lag) scaled deviation.
#[derive(Clone, Debug, Default)]
struct Features {
    vib: BTreeMap<(String, u32), Z>,
    track: BTreeMap<u32, (f64, f64)>,
}

fn features(s: &Signature, t: &Thresholds) -> Features {
    let sv = t.pair(Measure::StationVelocityInS).0;
    let st = t.pair(Measure::TipDisplacementIn).0;
    let mut f = Features::default();
    let mut flap = BTreeMap::new();
    let mut lag = BTreeMap::new();
    for d in &s.deltas {
        match (d.key.source.as_str(), d.key.unit.as_str()) {
            ("station", "in/s") => {
                f.vib.insert(
                    (d.key.component.clone(), d.key.harmonic),
                    Z {
                        re: d.change.cos / sv,
                        im: -d.change.sin / sv,
                    },
                );
            }
            ("track", _) => {
                let b = d.key.blade.unwrap_or(0);
                let v = d.change.cos / st;
                if d.key.component == "flap" {
                    flap.insert(b, v);
                } else {
                    lag.insert(b, v);
                }
            }
            _ => {}
        }
    }
    for (b, fl) in flap {
        f.track.insert(b, (fl, lag.get(&b).copied().unwrap_or(0.0)));
    }
    f
}

impl Features {
    /// The features of the same fault moved by `shift` blades on an `nb`-bladed rotor.
    fn shifted(&self, shift: u32, nb: u32) -> Features {
        let d = 2.0 * std::f64::consts::PI * shift as f64 / nb as f64;
        let vib = self
            .vib
            .iter()
            .map(|(k, z)| {
                let a = k.1 as f64 * d;
                let (c, s) = (a.cos(), a.sin());
                (
                    k.clone(),
                    Z {
                        re: z.re * c - z.im * s,
                        im: z.re * s + z.im * c,
                    },
                )
            })
            .collect();
        let track = self
            .track
            .iter()
            .map(|(&b, &v)| (((b - 1 + shift) % nb) + 1, v))
            .collect();
        Features { vib, track }
    }
    fn lerp(a: &Features, b: &Features, x: f64) -> Features {
        let mut out = Features::default();
        for (k, za) in &a.vib {
            let zb = b.vib.get(k).copied().unwrap_or(Z { re: 0.0, im: 0.0 });
            out.vib.insert(
                k.clone(),
                Z {
                    re: za.re + x * (zb.re - za.re),
                    im: za.im + x * (zb.im - za.im),
                },
            );
        }
        for (k, zb) in &b.vib {
            out.vib.entry(k.clone()).or_insert(Z {
                re: x * zb.re,
                im: x * zb.im,
            });
        }
        for (k, ta) in &a.track {
            let tb = b.track.get(k).copied().unwrap_or((0.0, 0.0));
            out.track
                .insert(*k, (ta.0 + x * (tb.0 - ta.0), ta.1 + x * (tb.1 - ta.1)));
        }
        for (k, tb) in &b.track {
            out.track.entry(*k).or_insert((x * tb.0, x * tb.1));
        }
        out
    }
}

/// A regime's readings as features.
fn record_features(g: &Regime, t: &Thresholds) -> Features {
    let sv = t.pair(Measure::StationVelocityInS).0;
    let st = t.pair(Measure::TipDisplacementIn).0;
    let mut f = Features::default();
    for v in &g.vibration {
        let p = v.phase_deg.to_radians();
        // v(psi) = A cos(n psi - phase): cos = A cos(phase), sin = A sin(phase); Z = cos - i sin.
        f.vib.insert(
            (v.sensor.clone(), v.harmonic),
            Z {
                re: v.magnitude_in_s * p.cos() / sv,
                im: -v.magnitude_in_s * p.sin() / sv,
            },
        );
    }
    for tr in &g.track {
        f.track.insert(tr.blade, (tr.flap_in / st, tr.lag_in / st));
    }
    f
}

/// Squared distance between a record's features and a model's, over the record's readings.
fn dist2(r: &Features, m: &Features) -> f64 {
    let mut d = 0.0;
    for (k, z) in &r.vib {
        let w = m.vib.get(k).copied().unwrap_or(Z { re: 0.0, im: 0.0 });
        d += (z.re - w.re).powi(2) + (z.im - w.im).powi(2);
    }
    for (k, v) in &r.track {
        let w = m.track.get(k).copied().unwrap_or((0.0, 0.0));
        d += (v.0 - w.0).powi(2) + (v.1 - w.1).powi(2);
    }
    d
}

fn size2(r: &Features) -> f64 {
    dist2(r, &Features::default())
}

fn advice(kind: &str, unit: &str, severity: f64, blades: &[u32]) -> String {
    let on = blades
        .iter()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    match kind {
        "mass_imbalance" => format!(
            "balance: {} {:.2} {unit} at the balance station of blade {on}",
            if severity > 0.0 { "remove" } else { "add" },
            severity.abs()
        ),
        "pitch_link" => {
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
        "tab" if unit == "in" => format!(
            "bend the trim tab of blade {on} {:.3} in {}",
            severity.abs(),
            if severity > 0.0 { "down" } else { "up" }
        ),
        other => format!("inspect / replace: {other} on blade {on} (not an adjustment)"),
    }
}

/// Diagnoses `record` against `signatures` (one fault entry per fault name; any stored blade)
/// on an `nb`-bladed rotor.
pub fn diagnose(
    record: &Record,
    signatures: &[Signature],
    nb: u32,
    t: &Thresholds,
) -> Result<Diagnosis, DiagnoseError> {
    let usable: Vec<&Signature> = signatures
        .iter()
        .filter(|s| {
            s.deltas
                .iter()
                .any(|d| d.key.source == "station" || d.key.source == "track")
        })
        .collect();
    if usable.is_empty() {
        return Err(DiagnoseError::EmptyDatabase);
    }
    if nb == 0 {
        return Err(DiagnoseError::Unusable("no blades".into()));
    }
    let mut speeds: Vec<f64> = usable.iter().filter_map(|s| s.case.speed_kt).collect();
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
    let rec: Vec<Features> = record
        .regimes
        .iter()
        .map(|g| record_features(g, t))
        .collect();
    // Readings the database cannot explain.
    if let Some(s) = usable.first() {
        let f = features(s, t);
        for r in &rec {
            for k in r.vib.keys() {
                if !f.vib.contains_key(k) {
                    notes.push(format!(
                        "sensor {} at {}/rev: not in the database (compared with zero)",
                        k.0, k.1
                    ));
                }
            }
        }
    }
    notes.sort();
    notes.dedup();
    let record_size = rec.iter().map(size2).sum::<f64>().sqrt();

    // Grids: (fault name, blades) -> severity -> features per matched speed.
    type Grid = BTreeMap<(String, String), Vec<(f64, String, String, Vec<Features>)>>;
    let mut grids: Grid = BTreeMap::new();
    for s in &usable {
        let (Some(sev), Some(kt)) = (s.case.severity, s.case.speed_kt) else {
            continue;
        };
        if !matched.contains(&kt) {
            continue;
        }
        let key = (s.case.fault_name.clone(), s.case.fault_blades.clone());
        let entry = grids.entry(key).or_default();
        let pos = match entry.iter().position(|e| e.0 == sev) {
            Some(p) => p,
            None => {
                entry.push((
                    sev,
                    s.case.fault_kind.clone(),
                    s.case.severity_unit.clone().unwrap_or_default(),
                    vec![Features::default(); matched.len()],
                ));
                entry.len() - 1
            }
        };
        for (i, &m) in matched.iter().enumerate() {
            if m == kt {
                entry[pos].3[i] = features(s, t);
            }
        }
    }

    let mut hyps = Vec::new();
    for ((name, blades), mut grid) in grids {
        grid.sort_by(|a, b| a.0.total_cmp(&b.0));
        let stored: Vec<u32> = blades
            .split(',')
            .filter_map(|b| b.trim().parse().ok())
            .collect();
        let Some(first) = stored.first().copied() else {
            continue;
        };
        let (kind, unit) = (grid[0].1.clone(), grid[0].2.clone());
        // Grid points including zero (the baseline).
        let mut pts: Vec<(f64, Vec<Features>)> = grid.iter().map(|g| (g.0, g.3.clone())).collect();
        if !pts.iter().any(|p| p.0 == 0.0) {
            pts.push((0.0, vec![Features::default(); matched.len()]));
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        for target in 1..=nb {
            let shift = (target + nb - first) % nb;
            let moved: Vec<(f64, Vec<Features>)> = pts
                .iter()
                .map(|(s, f)| (*s, f.iter().map(|x| x.shifted(shift, nb)).collect()))
                .collect();
            // Best point on any segment between neighbouring severities.
            let mut best: Option<(f64, f64)> = None;
            for w in moved.windows(2) {
                let ((sa, fa), (sb, fb)) = (&w[0], &w[1]);
                // The squared distance is quadratic in x, d = A x^2 + B x + C: three samples fix
                // it, and its minimum on [0, 1] is the projection.
                let at = |x: f64| -> f64 {
                    (0..matched.len())
                        .map(|i| dist2(&rec[i], &Features::lerp(&fa[i], &fb[i], x)))
                        .sum()
                };
                let (d0, d1, dh) = (at(0.0), at(1.0), at(0.5));
                let a = 2.0 * (d0 + d1 - 2.0 * dh);
                let b = d1 - d0 - a;
                let x = if a > 1e-300 {
                    (-b / (2.0 * a)).clamp(0.0, 1.0)
                } else if d1 < d0 {
                    1.0
                } else {
                    0.0
                };
                let d = at(x);
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, sa + x * (sb - sa)));
                }
            }
            let Some((d2, sev)) = best else {
                continue;
            };
            if sev == 0.0 {
                continue; // the baseline itself is the no-fault hypothesis
            }
            let blades: Vec<u32> = stored.iter().map(|b| ((b - 1 + shift) % nb) + 1).collect();
            hyps.push(Hypothesis {
                advice: advice(&kind, &unit, sev, &blades),
                fault_name: name.clone(),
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
    let no_fault_d2 = record_size * record_size;
    // Likelihoods relative to the best, with "no fault" as a hypothesis at distance |record|.
    let dmin2 = hyps
        .first()
        .map_or(no_fault_d2, |h| (h.distance * h.distance).min(no_fault_d2));
    let w = |d2: f64| (-0.5 * (d2 - dmin2)).exp();
    let total = hyps.iter().map(|h| w(h.distance * h.distance)).sum::<f64>() + w(no_fault_d2);
    for h in &mut hyps {
        h.likelihood = w(h.distance * h.distance) / total;
    }
    let no_fault_likelihood = w(no_fault_d2) / total;
    if let Some(h) = hyps.first()
        && matches!(
            h.fault_kind.as_str(),
            "mass_imbalance" | "moisture" | "trim_mass_loss"
        )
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
    let verdict = if record_size < 1.0 {
        Verdict::NoFault
    } else if hyps
        .first()
        .is_none_or(|h| h.distance > 1.0f64.max(0.5 * record_size))
    {
        Verdict::UnlikeAnything
    } else {
        Verdict::Fault
    };
    Ok(Diagnosis {
        verdict,
        record_size,
        no_fault_likelihood,
        hypotheses: hyps,
        notes,
    })
}
