//! The lowest eigenpairs of K x = lambda M x by shift-invert Lanczos, checked by a Sturm count.
//!
//! A blade model has about 120 degrees of freedom but the response needs only its lowest 8-13
//! modes. The dense solver ([`generalized_eigen`]) computes all of them
//! (1.6 ms for the SH-60 blade); this path factors K + s M once (Cholesky, s a small positive
//! shift so that zero-frequency rigid modes are allowed), runs Lanczos on the operator
//! (K + s M)^-1 M with full M-orthogonalization, and keeps the Ritz pairs whose residual bound
//! beta_m |y_m| is below 1e-10 of theta (eigenvalue error of order its square). A Sturm-sequence count (the inertia of K - mu M by
//! Bunch-Kaufman, Sylvester's law) then proves that no eigenvalue below the last one kept was
//! missed: single-vector Lanczos can miss one of a repeated pair. Anything short of that, or a
//! shifted matrix that is not positive definite, falls back to the dense solver, so the answer
//! is always the dense one to round-off.

use faer::{Mat, Side};

use super::StructureError;
use crate::linalg::{dot, sub_scaled};

/// Relative Ritz residual accepted as converged.
const RITZ_TOL: f64 = 1e-10;

/// Half-bandwidth of a row-major n x n matrix: the largest |i - j| of a nonzero entry.
pub fn bandwidth(a: &[f64], n: usize) -> usize {
    let mut b = 0;
    for i in 0..n {
        let row = &a[i * n..(i + 1) * n];
        if let Some(j) = row.iter().rposition(|&x| x != 0.0) {
            b = b.max(j.saturating_sub(i));
        }
        if let Some(j) = row.iter().position(|&x| x != 0.0) {
            b = b.max(i.saturating_sub(j));
        }
    }
    b
}

/// y = A x for a row-major matrix of half-bandwidth `b`.
fn mat_vec(a: &[f64], n: usize, b: usize, x: &[f64], out: &mut [f64]) {
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(b), (i + b + 1).min(n));
        out[i] = dot(&a[i * n + lo..i * n + hi], &x[lo..hi]);
    }
}

/// Cholesky factor L (row-major, lower) of a symmetric positive-definite band matrix.
struct BandCholesky {
    l: Vec<f64>,
    n: usize,
    b: usize,
}

impl BandCholesky {
    fn new(a: &[f64], n: usize, b: usize) -> Option<Self> {
        let mut l = vec![0.0; n * n];
        for j in 0..n {
            let lo = j.saturating_sub(b);
            let d = a[j * n + j] - dot(&l[j * n + lo..j * n + j], &l[j * n + lo..j * n + j]);
            if d.is_nan() || d <= 0.0 {
                return None;
            }
            let ljj = d.sqrt();
            l[j * n + j] = ljj;
            for i in (j + 1)..(j + b + 1).min(n) {
                let lo = i.saturating_sub(b);
                let s = if lo < j {
                    dot(&l[i * n + lo..i * n + j], &l[j * n + lo..j * n + j])
                } else {
                    0.0
                };
                l[i * n + j] = (0.5 * (a[i * n + j] + a[j * n + i]) - s) / ljj;
            }
        }
        Some(BandCholesky { l, n, b })
    }

    /// Solves (L L^T) x = rhs, writing x.
    fn solve(&self, rhs: &[f64], x: &mut Vec<f64>) {
        let (n, b, l) = (self.n, self.b, &self.l);
        x.clear();
        x.extend_from_slice(rhs);
        for i in 0..n {
            let lo = i.saturating_sub(b);
            let acc = dot(&l[i * n + lo..i * n + i], &x[lo..i]);
            x[i] = (x[i] - acc) / l[i * n + i];
        }
        for i in (0..n).rev() {
            let xi = x[i] / l[i * n + i];
            x[i] = xi;
            let lo = i.saturating_sub(b);
            sub_scaled(&mut x[lo..i], xi, &l[i * n + lo..i * n + i]);
        }
    }
}

/// Number of eigenvalues of (K, M) strictly below `mu` (M positive definite): the number of
/// negative eigenvalues of K - mu M.
pub fn count_below(k: &[f64], m: &[f64], n: usize, mu: f64) -> usize {
    // Unpivoted band LDL^T is the classical Sturm check of finite-element eigensolvers; where
    // a pivot is too small to trust, dense Bunch-Kaufman (block pivots) decides.
    let b = bandwidth(k, n).max(bandwidth(m, n));
    let a: Vec<f64> = k.iter().zip(m).map(|(p, q)| p - mu * q).collect();
    let scale = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    let mut l = vec![0.0; n * n];
    let mut d = vec![0.0; n];
    let mut ok = true;
    let mut tmp = vec![0.0; b + 1];
    for j in 0..n {
        let lo = j.saturating_sub(b);
        // tmp[k - lo] = L_jk d_k
        for (t, kk) in tmp.iter_mut().zip(lo..j) {
            *t = l[j * n + kk] * d[kk];
        }
        let dj = a[j * n + j] - dot(&l[j * n + lo..j * n + j], &tmp[..j - lo]);
        if dj.is_nan() || dj.abs() <= 1e-12 * scale {
            ok = false;
            break;
        }
        d[j] = dj;
        for i in (j + 1)..(j + b + 1).min(n) {
            let lo_i = i.saturating_sub(b).max(lo);
            let s = dot(&l[i * n + lo_i..i * n + j], &tmp[lo_i - lo..j - lo]);
            l[i * n + j] = (0.5 * (a[i * n + j] + a[j * n + i]) - s) / dj;
        }
    }
    if ok {
        return d.iter().filter(|&&x| x < 0.0).count();
    }
    let a = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[i * n + j] + a[j * n + i]));
    let f = a.lblt(Side::Lower);
    let (d, s) = (f.B_diag(), f.B_subdiag());
    let mut neg = 0;
    let mut i = 0;
    while i < n {
        if i + 1 < n && s[i] != 0.0 {
            let (a, b, c) = (d[i], s[i], d[i + 1]);
            let det = a * c - b * b;
            if det < 0.0 {
                neg += 1;
            } else if a < 0.0 {
                neg += 2;
            }
            i += 2;
        } else {
            if d[i] < 0.0 {
                neg += 1;
            }
            i += 1;
        }
    }
    neg
}

/// The `want` lowest eigenvalues (ascending) and M-orthonormal eigenvectors (columns) of
/// K x = lambda M x, for symmetric K and symmetric positive-definite M (row-major n x n).
pub fn lowest_eigenpairs(
    k: &[f64],
    m: &[f64],
    n: usize,
    want: usize,
) -> Result<(Vec<f64>, Mat<f64>), StructureError> {
    let want = want.min(n);
    if let Some(r) = lanczos(k, m, n, want) {
        return Ok(r);
    }
    let (vals, vecs) = generalized_eigen(k, m, n)?;
    let cols = Mat::<f64>::from_fn(n, want, |i, j| vecs[(i, j)]);
    Ok((vals[..want].to_vec(), cols))
}

/// Solves K x = lambda M x for symmetric K and symmetric positive-definite M (row-major
/// n x n), densely with faer: M = L L^T, C = L^-1 K L^-T (symmetric), C y = lambda y,
/// x = L^-T y. Returns the eigenvalues ascending and the M-orthonormal eigenvectors as columns.
pub fn generalized_eigen(
    k: &[f64],
    m: &[f64],
    n: usize,
) -> Result<(Vec<f64>, Mat<f64>), StructureError> {
    let mm = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (m[i * n + j] + m[j * n + i]));
    let llt = mm
        .llt(Side::Lower)
        .map_err(|_| StructureError::MassNotPositiveDefinite)?;
    let l = llt.L();
    // X = L^-1 K, then C = L^-1 X^T = L^-1 K L^-T.
    let mut x = Mat::<f64>::from_fn(n, n, |i, j| k[i * n + j]);
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, x.as_mut(), faer::Par::Seq);
    let mut c = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), faer::Par::Seq);
    let cs = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = cs
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| StructureError::Eigen(format!("{e:?}")))?;
    let values: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
    let mut vecs = evd.U().to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        vecs.as_mut(),
        faer::Par::Seq,
    );
    if values.iter().any(|v| !v.is_finite()) {
        return Err(StructureError::Eigen("non-finite eigenvalue".into()));
    }
    Ok((values, vecs))
}

fn lanczos(k: &[f64], m: &[f64], n: usize, want: usize) -> Option<(Vec<f64>, Mat<f64>)> {
    let steps = n.min(2 * want + 30);
    if steps < want + 8 || n < 40 {
        return None; // small problems: the dense solver is as fast and simpler
    }
    // Shift: small against the system's largest stiffness-to-mass ratio, so that K + s M is
    // positive definite for any stable blade, zero-frequency modes included.
    let ratio = (0..n)
        .map(|i| k[i * n + i] / m[i * n + i])
        .fold(0.0f64, |a, b| a.max(b.abs()));
    let s = (1e-9 * ratio).max(f64::MIN_POSITIVE);
    let b = bandwidth(k, n).max(bandwidth(m, n));
    let shifted: Vec<f64> = k.iter().zip(m).map(|(p, q)| p + s * q).collect();
    let chol = BandCholesky::new(&shifted, n, b)?;
    let solve = |rhs: &[f64], x: &mut Vec<f64>| chol.solve(rhs, x);

    // Deterministic start vector with no special structure.
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut q: Vec<f64> = (0..n)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut mq = vec![0.0; n];
    mat_vec(m, n, b, &q, &mut mq);
    let nrm = dot(&q, &mq).sqrt();
    q.iter_mut().for_each(|x| *x /= nrm);
    mq.iter_mut().for_each(|x| *x /= nrm);

    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(steps + 1);
    let mut mbasis: Vec<Vec<f64>> = Vec::with_capacity(steps + 1);
    let mut alpha = Vec::with_capacity(steps);
    let mut beta: Vec<f64> = Vec::with_capacity(steps);
    basis.push(q);
    mbasis.push(mq);
    let mut mw = vec![0.0; n];
    let mut w = Vec::with_capacity(n);
    let first_check = (want + 8).min(steps);
    let mut result = None;
    for j in 0..steps {
        solve(&mbasis[j], &mut w);
        let a = dot(&mbasis[j], &w);
        alpha.push(a);
        // Full M-orthogonalization against the basis, twice.
        for _ in 0..2 {
            for (qi, mqi) in basis.iter().zip(&mbasis) {
                let c = dot(mqi, &w);
                sub_scaled(&mut w, c, qi);
            }
        }
        mat_vec(m, n, b, &w, &mut mw);
        let bj = dot(&w, &mw).max(0.0).sqrt();
        beta.push(bj);
        let size = j + 1;
        let check =
            size >= first_check && ((size - first_check).is_multiple_of(4) || size == steps);
        if let Some(r) = check
            .then(|| ritz(&alpha, &beta, &basis, n, want, s))
            .flatten()
        {
            result = Some(r);
            break;
        }
        let breakdown = bj.is_nan() || bj <= 1e-14 * a.abs();
        if breakdown || size == steps {
            break; // invariant subspace or out of steps: let the dense solver answer
        }
        basis.push(w.iter().map(|x| x / bj).collect());
        mbasis.push(mw.iter().map(|x| x / bj).collect());
    }
    let (vals, vecs) = result?;
    // Sturm check: exactly `want` eigenvalues below a point just above the last one kept (a
    // missed copy of a repeated eigenvalue would make the count larger).
    let top = vals[want - 1];
    let gap_hi = top + 1e-7 * top.abs().max(s);
    if count_below(k, m, n, gap_hi) != want {
        return None;
    }
    Some((vals, vecs))
}

/// Ritz pairs of the Lanczos tridiagonal, if the `want` lowest have converged.
fn ritz(
    alpha: &[f64],
    beta: &[f64],
    basis: &[Vec<f64>],
    n: usize,
    want: usize,
    s: f64,
) -> Option<(Vec<f64>, Mat<f64>)> {
    let mm = alpha.len();
    if mm < want {
        return None;
    }
    let t = Mat::<f64>::from_fn(mm, mm, |i, j| {
        if i == j {
            alpha[i]
        } else if i + 1 == j {
            beta[i]
        } else if j + 1 == i {
            beta[j]
        } else {
            0.0
        }
    });
    let evd = t.self_adjoint_eigen(Side::Lower).ok()?;
    let (theta, y) = (evd.S(), evd.U());
    let last_beta = beta[mm - 1];
    // Largest theta first = smallest lambda first.
    for c in 0..want {
        let col = mm - 1 - c;
        let th = theta[col];
        if th.is_nan() || th <= 0.0 || last_beta * y[(mm - 1, col)].abs() > RITZ_TOL * th {
            return None;
        }
    }
    let mut vals = Vec::with_capacity(want);
    let mut vecs = Mat::<f64>::zeros(n, want);
    for c in 0..want {
        let col = mm - 1 - c;
        vals.push(1.0 / theta[col] - s);
        for (jj, qj) in basis.iter().enumerate().take(mm) {
            let yc = y[(jj, col)];
            for i in 0..n {
                vecs[(i, c)] += yc * qj[i];
            }
        }
    }
    Some((vals, vecs))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A generalized problem with known eigenvalues: K = M^(1/2) diag(lambda) M^(1/2) is hard
    /// to build in general, so use K = diag(lambda_i * m_i) and M = diag(m_i), then rotate both
    /// by the same orthogonal matrix (eigenvalues unchanged).
    fn problem(n: usize, lambdas: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut kd = vec![0.0; n * n];
        let mut md = vec![0.0; n * n];
        for i in 0..n {
            let mi = 1.0 + (i % 5) as f64;
            md[i * n + i] = mi;
            kd[i * n + i] = lambdas[i] * mi;
        }
        // Givens rotations on neighbouring pairs mix every coordinate.
        let rot = |a: &mut Vec<f64>| {
            for p in 0..n - 1 {
                let (c, s) = (0.8f64, 0.6f64);
                for j in 0..n {
                    let (x, y) = (a[p * n + j], a[(p + 1) * n + j]);
                    a[p * n + j] = c * x - s * y;
                    a[(p + 1) * n + j] = s * x + c * y;
                }
                for i in 0..n {
                    let (x, y) = (a[i * n + p], a[i * n + p + 1]);
                    a[i * n + p] = c * x - s * y;
                    a[i * n + p + 1] = s * x + c * y;
                }
            }
        };
        rot(&mut kd);
        rot(&mut md);
        (kd, md)
    }

    #[test]
    fn finds_the_lowest_pairs_including_a_double_and_a_zero() {
        let n = 60;
        let mut lambdas: Vec<f64> = (0..n).map(|i| ((i + 1) * (i + 1)) as f64).collect();
        lambdas[0] = 0.0; // a rigid mode
        lambdas[3] = lambdas[2]; // a repeated pair
        let (k, m) = problem(n, &lambdas);
        let (vals, vecs) = lowest_eigenpairs(&k, &m, n, 8).unwrap();
        let mut sorted = lambdas.clone();
        sorted.sort_by(f64::total_cmp);
        for i in 0..8 {
            assert!(
                (vals[i] - sorted[i]).abs() < 1e-8 * sorted[i].max(1.0),
                "{i}: {} vs {}",
                vals[i],
                sorted[i]
            );
        }
        // M-orthonormal.
        for a in 0..8 {
            for b in 0..8 {
                let mut s = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        s += vecs[(i, a)] * m[i * n + j] * vecs[(j, b)];
                    }
                }
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-9, "({a},{b}) {s}");
            }
        }
    }

    #[test]
    fn sturm_count_counts() {
        let n = 50;
        let lambdas: Vec<f64> = (0..n).map(|i| (i + 1) as f64).collect();
        let (k, m) = problem(n, &lambdas);
        assert_eq!(count_below(&k, &m, n, 0.5), 0);
        assert_eq!(count_below(&k, &m, n, 10.5), 10);
        assert_eq!(count_below(&k, &m, n, 100.0), 50);
    }
}
