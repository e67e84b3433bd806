//! The rotor track and balance (RT&B) solution: the fewest adjustments, each a whole number of
//! its resolution (balance-weight increments, pitch-link clicks, trim-tab bend steps), that
//! bring every reading under its limit; among those of that count, the one that leaves the
//! least (sum of squared scaled readings). This is the minimum-adjustment solution RT&B systems
//! give, on the linear influence model they use: each adjustment changes every reading by its
//! influence coefficient times its size.
//!
//! Pure numerics on flattened readings: `residual` holds the readings now, scaled by their
//! limits (so a reading is under its limit when the root of the sum of its squared components
//! is below 1: a vibration harmonic's cos and sin together, a blade's flap or lag alone, as
//! `reading` groups them); each candidate holds the change of every component per unit of the
//! fault it corrects. Correcting a fault of size s applies -s.
//!
//! Search: by increasing count k (0, 1, ... [`MAX_ADJUSTMENTS`]), every set of k candidates of
//! distinct groups (a weight on blade k and on blade k + Nb/2 are one group: the same 1/rev
//! correction) and, for each set, every whole-step size vector inside the box around its
//! least-squares solution that can hold a feasible one: if every reading is under its limit,
//! the sum of squares of all of them is below their number n, so a feasible s lies in the
//! ellipsoid (s - s*)' A'A (s - s*) < n - |r - A s*|^2, whose bounding box is enumerated
//! (exact; when that box holds more than [`MAX_POINTS`] step vectors, only the +/-2 steps
//! around the rounded solution are tried, and the answer may then miss a feasible set).

use crate::fault::FaultKind;

/// Most adjustments a solution names.
pub const MAX_ADJUSTMENTS: usize = 4;
/// Most step vectors tried exactly for one set of candidates.
pub const MAX_POINTS: usize = 20_000;

/// One adjustment that can be made.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub kind: FaultKind,
    pub blade: u32,
    /// The unit of `step` and of the fault it corrects (lb, clicks, in).
    pub unit: String,
    /// The resolution: one weight increment, one click, one tab bend step.
    pub step: f64,
    /// Candidates of one group are interchangeable; a solution takes at most one of them.
    pub group: usize,
    /// Change of each flattened component per unit of the fault (scaled by the limits).
    pub values: Vec<f64>,
}

/// A solution: the adjustments as the faults they correct.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// (candidate, size of the fault it corrects in its unit, a whole number of steps).
    pub adjustments: Vec<(usize, f64)>,
    /// Largest reading over its limit before and after.
    pub largest_before: f64,
    pub largest_after: f64,
    /// Every reading under its limit after the adjustments.
    pub within_limits: bool,
    /// The readings after the adjustments ([`apply`]: `residual` less each adjustment's size
    /// times its candidate's values), flattened and scaled as `residual` is; the largest of
    /// them is `largest_after`.
    pub after: Vec<f64>,
}

/// The readings `residual` after `adjustments` (candidate, size of the fault it corrects):
/// `residual` less each size times its candidate's values, in the order given.
pub fn apply(
    residual: &[f64],
    candidates: &[&Candidate],
    adjustments: &[(usize, f64)],
) -> Vec<f64> {
    let mut after = residual.to_vec();
    for &(j, size) in adjustments {
        for (a, v) in after.iter_mut().zip(&candidates[j].values) {
            *a -= size * v;
        }
    }
    after
}

/// Largest reading over its limit: the root of the sum of its components' squares.
pub fn largest(x: &[f64], reading: &[usize]) -> f64 {
    let r = Readings::new(reading);
    r.largest(x, &mut vec![0.0; r.count])
}

/// The readings of the components, numbered 0..count (the search evaluates the largest reading
/// for every step vector it tries, so without a map per evaluation).
struct Readings {
    of: Vec<usize>,
    count: usize,
}

impl Readings {
    fn new(reading: &[usize]) -> Readings {
        let mut ids = reading.to_vec();
        ids.sort_unstable();
        ids.dedup();
        Readings {
            of: reading
                .iter()
                .map(|r| ids.binary_search(r).unwrap_or(0))
                .collect(),
            count: ids.len(),
        }
    }

    /// The largest reading of `x`, with `sq` (`count` long) as scratch.
    fn largest(&self, x: &[f64], sq: &mut [f64]) -> f64 {
        sq.iter_mut().for_each(|v| *v = 0.0);
        for (v, &r) in x.iter().zip(&self.of) {
            sq[r] += v * v;
        }
        sq.iter().fold(0.0f64, |m, s| m.max(*s)).sqrt()
    }
}

/// The minimum-adjustment solution (module doc).
pub fn solve(residual: &[f64], reading: &[usize], candidates: &[&Candidate]) -> Solution {
    let readings = Readings::new(reading);
    let mut sq = vec![0.0; readings.count];
    let before = readings.largest(residual, &mut sq);
    let n_readings = readings.count as f64;
    let ss = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
    // Without a set under the limits, the one that leaves the least largest reading.
    let mut best_fallback = (before, Vec::new());
    if before < 1.0 {
        return Solution {
            adjustments: Vec::new(),
            largest_before: before,
            largest_after: before,
            within_limits: true,
            after: residual.to_vec(),
        };
    }
    let mut after = residual.to_vec();
    for k in 1..=MAX_ADJUSTMENTS.min(candidates.len()) {
        // Best feasible set of this count: (sum of squares, largest after, adjustments).
        let mut found: Option<Feasible> = None;
        for set in subsets(candidates.len(), k) {
            if (0..k)
                .any(|i| (i + 1..k).any(|j| candidates[set[i]].group == candidates[set[j]].group))
            {
                continue;
            }
            let cols: Vec<&[f64]> = set
                .iter()
                .map(|&j| candidates[j].values.as_slice())
                .collect();
            let steps: Vec<f64> = set.iter().map(|&j| candidates[j].step).collect();
            // Least squares in steps: A = cols * step.
            let Some((s_star, ata_inv, ss_min)) = least_squares(residual, &cols, &steps) else {
                continue;
            };
            // A set that needs a million steps of something is no adjustment.
            if s_star.iter().any(|s| s.abs() > 1e6) {
                continue;
            }
            let room = n_readings - ss_min;
            let exact = room > 0.0;
            let half: Vec<f64> = (0..k)
                .map(|i| {
                    if exact {
                        (room * ata_inv[i * k + i]).max(0.0).sqrt()
                    } else {
                        0.0
                    }
                })
                .collect();
            let mut ranges: Vec<(i64, i64)> = (0..k)
                .map(|i| {
                    (
                        (s_star[i] - half[i]).floor() as i64,
                        (s_star[i] + half[i]).ceil() as i64,
                    )
                })
                .collect();
            let points: f64 = ranges.iter().map(|r| (r.1 - r.0 + 1) as f64).product();
            if !exact || !points.is_finite() || points > MAX_POINTS as f64 {
                ranges = s_star
                    .iter()
                    .map(|s| (s.round() as i64 - 2, s.round() as i64 + 2))
                    .collect();
            }
            let mut n: Vec<i64> = ranges.iter().map(|r| r.0).collect();
            'points: loop {
                if n.iter().all(|&v| v != 0) {
                    after.copy_from_slice(residual);
                    for (i, col) in cols.iter().enumerate() {
                        let size = n[i] as f64 * steps[i];
                        for (a, v) in after.iter_mut().zip(col.iter()) {
                            *a -= size * v;
                        }
                    }
                    let l = readings.largest(&after, &mut sq);
                    let sizes = || -> Vec<(usize, f64)> {
                        set.iter()
                            .zip(&n)
                            .zip(&steps)
                            .map(|((&j, &m), &st)| (j, m as f64 * st))
                            .collect()
                    };
                    if l < 1.0 {
                        let s2 = ss(&after);
                        if found.as_ref().is_none_or(|f| s2 < f.0) {
                            found = Some((s2, l, sizes()));
                        }
                    } else if found.is_none() && l < best_fallback.0 {
                        best_fallback = (l, sizes());
                    }
                }
                // Next step vector in the box.
                for i in 0..k {
                    if n[i] < ranges[i].1 {
                        n[i] += 1;
                        continue 'points;
                    }
                    n[i] = ranges[i].0;
                }
                break;
            }
        }
        if let Some((_, l, adjustments)) = found {
            return Solution {
                after: apply(residual, candidates, &adjustments),
                adjustments,
                largest_before: before,
                largest_after: l,
                within_limits: true,
            };
        }
    }
    Solution {
        after: apply(residual, candidates, &best_fallback.1),
        adjustments: best_fallback.1,
        largest_before: before,
        largest_after: best_fallback.0,
        within_limits: false,
    }
}

/// A feasible set: (sum of squares, largest reading after, adjustments).
type Feasible = (f64, f64, Vec<(usize, f64)>);

/// Every k-subset of 0..n, in lexicographic order.
fn subsets(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut c: Vec<usize> = (0..k).collect();
    if k > n {
        return out;
    }
    loop {
        out.push(c.clone());
        let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
            return out;
        };
        c[i] += 1;
        for j in i + 1..k {
            c[j] = c[j - 1] + 1;
        }
    }
}

/// Least squares of `r` on the columns `cols` times `steps` (sizes in steps): the solution, the
/// inverse of A'A (row-major) and the residual sum of squares. None when A'A is singular.
fn least_squares(r: &[f64], cols: &[&[f64]], steps: &[f64]) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let k = cols.len();
    let mut ata = vec![0.0; k * k];
    let mut atr = vec![0.0; k];
    for i in 0..k {
        atr[i] = steps[i] * crate::linalg::dot(cols[i], r);
        for j in 0..k {
            ata[i * k + j] = steps[i] * steps[j] * crate::linalg::dot(cols[i], cols[j]);
        }
    }
    let lu = crate::linalg::Lu::new(&ata, k)?;
    let s = lu.solve(&atr);
    let inv = lu.inverse();
    let mut res = r.to_vec();
    for i in 0..k {
        for (a, v) in res.iter_mut().zip(cols[i]) {
            *a -= s[i] * steps[i] * v;
        }
    }
    let ss = res.iter().map(|v| v * v).sum();
    s.iter().all(|v| v.is_finite()).then_some((s, inv, ss))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hash::SplitMix64;

    fn refs(c: &[Candidate]) -> Vec<&Candidate> {
        c.iter().collect()
    }

    fn candidate(
        kind: FaultKind,
        blade: u32,
        step: f64,
        group: usize,
        values: Vec<f64>,
    ) -> Candidate {
        Candidate {
            kind,
            blade,
            unit: "u".into(),
            step,
            group,
            values,
        }
    }

    /// Readings under their limits need nothing; one exact fault on a whole step is undone by
    /// one adjustment of that size.
    #[test]
    fn nothing_to_do_and_one_exact_adjustment() {
        let reading = [0, 0, 1, 2];
        let c = vec![
            candidate(FaultKind::PitchLink, 1, 1.0, 0, vec![0.3, 0.1, 0.5, -0.2]),
            candidate(
                FaultKind::MassImbalance,
                2,
                0.1,
                1,
                vec![1.0, -0.5, 0.0, 0.05],
            ),
        ];
        let s = solve(&[0.5, 0.2, 0.3, 0.1], &reading, &refs(&c));
        assert!(s.within_limits && s.adjustments.is_empty());
        assert_eq!(s.after, vec![0.5, 0.2, 0.3, 0.1]);
        // Pitch link fault of 4 clicks.
        let r: Vec<f64> = c[0].values.iter().map(|v| 4.0 * v).collect();
        let s = solve(&r, &reading, &refs(&c));
        assert_eq!(s.adjustments.len(), 1);
        assert_eq!(s.adjustments[0].0, 0);
        assert!(s.within_limits && s.largest_after < 1.0);
        assert!(s.largest_before > 1.0);
    }

    /// Against exhaustive search on small random problems (three candidates, up to +/-8 steps
    /// each): the same least count and, where one exists, a solution under the limits; the
    /// solution found is under the limits whenever the search says so.
    #[test]
    fn the_least_count_matches_exhaustive_search() {
        let mut rng = SplitMix64::new(7);
        let (m, reading) = (6, [0usize, 0, 1, 1, 2, 3]);
        for case in 0..300 {
            let c: Vec<Candidate> = (0..3)
                .map(|j| {
                    let v = (0..m).map(|_| 0.4 * rng.normal()).collect();
                    candidate(FaultKind::Tab, j as u32 + 1, 0.5, j, v)
                })
                .collect();
            let mut r = vec![0.0; m];
            for cand in &c {
                let n = (rng.normal() * 4.0).round();
                for (a, v) in r.iter_mut().zip(&cand.values) {
                    *a += n * cand.step * v;
                }
            }
            for a in &mut r {
                *a += 0.2 * rng.normal();
            }
            let s = solve(&r, &reading, &refs(&c));
            // Exhaustive: every step vector in [-8, 8]^3.
            let mut least = None::<usize>;
            for a in -8i64..=8 {
                for b in -8i64..=8 {
                    for d in -8i64..=8 {
                        let n = [a, b, d];
                        let mut x = r.clone();
                        for (j, cand) in c.iter().enumerate() {
                            for (xi, v) in x.iter_mut().zip(&cand.values) {
                                *xi -= n[j] as f64 * cand.step * v;
                            }
                        }
                        if largest(&x, &reading) < 1.0 {
                            let count = n.iter().filter(|&&v| v != 0).count();
                            least = Some(least.map_or(count, |l: usize| l.min(count)));
                        }
                    }
                }
            }
            match least {
                Some(l) => {
                    assert!(
                        s.within_limits,
                        "case {case}: exhaustive finds {l}, solve none"
                    );
                    let beyond = s.adjustments.iter().any(|a| (a.1 / 0.5).abs() > 8.5);
                    assert!(
                        s.adjustments.len() == l || (s.adjustments.len() < l && beyond),
                        "case {case}: {} against {l}",
                        s.adjustments.len()
                    );
                }
                None => assert!(
                    !s.within_limits || s.adjustments.iter().any(|a| (a.1 / 0.5).abs() > 8.5),
                    "case {case}"
                ),
            }
            // The readings after are the search's own: their largest is largest_after.
            assert_eq!(largest(&s.after, &reading), s.largest_after, "case {case}");
            assert_eq!(s.after, apply(&r, &refs(&c), &s.adjustments), "case {case}");
            if s.within_limits {
                let mut x = r.clone();
                for &(j, size) in &s.adjustments {
                    assert!(((size / c[j].step).round() - size / c[j].step).abs() < 1e-9);
                    for (xi, v) in x.iter_mut().zip(&c[j].values) {
                        *xi -= size * v;
                    }
                }
                assert!(largest(&x, &reading) < 1.0);
            }
        }
    }

    /// Interchangeable candidates (one group) are never taken together.
    #[test]
    fn one_candidate_per_group() {
        let reading = [0, 1];
        let c = vec![
            candidate(FaultKind::MassImbalance, 1, 0.1, 0, vec![1.0, 0.0]),
            candidate(FaultKind::MassImbalance, 3, 0.1, 0, vec![-1.0, 0.1]),
        ];
        let s = solve(&[3.0, 0.0], &reading, &refs(&c));
        assert_eq!(s.adjustments.len(), 1);
        assert_eq!(subsets(4, 2).len(), 6);
        assert_eq!(subsets(3, 3), vec![vec![0, 1, 2]]);
    }
}
