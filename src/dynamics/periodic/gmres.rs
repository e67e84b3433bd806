//! GMRES for the Newton steps of the harmonic balance, on a matrix-free operator.

/// Restarted-free GMRES(m) for A x = b with A given as a closure; x0 = 0. Returns None when
/// the operator fails (a non-finite state).
pub(super) fn gmres(
    b: &[f64],
    max_iter: usize,
    rel_tol: f64,
    mut apply: impl FnMut(&[f64]) -> Option<Vec<f64>>,
) -> Option<Vec<f64>> {
    let n = b.len();
    let beta = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    if beta == 0.0 {
        return Some(vec![0.0; n]);
    }
    let mut v: Vec<Vec<f64>> = vec![b.iter().map(|x| x / beta).collect()];
    let mut hm = vec![vec![0.0; max_iter]; max_iter + 1];
    let (mut cs, mut sn) = (vec![0.0; max_iter], vec![0.0; max_iter]);
    let mut g = vec![0.0; max_iter + 1];
    g[0] = beta;
    let mut k_used = 0;
    for k in 0..max_iter {
        let mut w = apply(&v[k])?;
        for i in 0..=k {
            let hik: f64 = w.iter().zip(&v[i]).map(|(a, b)| a * b).sum();
            hm[i][k] = hik;
            w.iter_mut().zip(&v[i]).for_each(|(a, b)| *a -= hik * b);
        }
        let hn = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        hm[k + 1][k] = hn;
        for i in 0..k {
            let t = cs[i] * hm[i][k] + sn[i] * hm[i + 1][k];
            hm[i + 1][k] = -sn[i] * hm[i][k] + cs[i] * hm[i + 1][k];
            hm[i][k] = t;
        }
        let d = hm[k][k].hypot(hm[k + 1][k]);
        if d == 0.0 {
            k_used = k;
            break;
        }
        cs[k] = hm[k][k] / d;
        sn[k] = hm[k + 1][k] / d;
        hm[k][k] = d;
        hm[k + 1][k] = 0.0;
        g[k + 1] = -sn[k] * g[k];
        g[k] *= cs[k];
        k_used = k + 1;
        if g[k + 1].abs() <= rel_tol * beta || hn == 0.0 {
            break;
        }
        v.push(w.iter().map(|x| x / hn).collect());
    }
    // Back substitution for y, x = V y.
    let mut y = vec![0.0; k_used];
    for i in (0..k_used).rev() {
        let s: f64 = ((i + 1)..k_used).map(|j| hm[i][j] * y[j]).sum();
        y[i] = (g[i] - s) / hm[i][i];
    }
    let mut x = vec![0.0; n];
    for (i, yi) in y.iter().enumerate() {
        x.iter_mut().zip(&v[i]).for_each(|(a, b)| *a += yi * b);
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nonsymmetric system solved to its tolerance, an exact solve when the Krylov space is
    /// the whole space, and a failing operator handed back as None.
    #[test]
    fn gmres_solves_a_nonsymmetric_system() {
        let n = 6;
        let a = |i: usize, j: usize| -> f64 {
            if i == j {
                4.0 + i as f64
            } else {
                ((3 * i + 5 * j) % 7) as f64 / 7.0 - 0.4
            }
        };
        let apply = |x: &[f64]| -> Option<Vec<f64>> {
            Some(
                (0..n)
                    .map(|i| (0..n).map(|j| a(i, j) * x[j]).sum())
                    .collect(),
            )
        };
        let x_true: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
        let b = apply(&x_true).unwrap();
        let x = gmres(&b, n, 1e-14, apply).unwrap();
        for (u, v) in x.iter().zip(&x_true) {
            assert!((u - v).abs() < 1e-12, "{x:?}");
        }
        let r: Vec<f64> = apply(&gmres(&b, n, 1e-3, apply).unwrap())
            .unwrap()
            .iter()
            .zip(&b)
            .map(|(p, q)| p - q)
            .collect();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(norm(&r) <= 1e-3 * norm(&b) * (1.0 + 1e-9));
        let zero = vec![0.0; n];
        assert_eq!(gmres(&zero, n, 1e-6, apply), Some(zero.clone()));
        assert!(gmres(&b, n, 1e-6, |_| None).is_none());
    }
}
