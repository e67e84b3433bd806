//! Non-negative least squares: min |A x - b| subject to x >= 0, by the active-set method of
//! Lawson and Hanson (Solving Least Squares Problems, 1974, ch. 23, algorithm NNLS). Used for
//! combined faults: the record as a non-negative combination of unit fault signatures (the
//! influence-coefficient model of rotor track and balance systems).

use nalgebra::{DMatrix, DVector};

/// The solution and the squared residual |A x - b|^2. `a` is m x n (columns: signatures),
/// `b` has m rows. Terminates when no inactive column has a positive gradient above `tol`
/// relative to the largest column norm times |b|, or after 3n outer steps.
pub fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, f64) {
    let (m, n) = a.shape();
    let mut x = DVector::zeros(n);
    if m == 0 || n == 0 {
        return (x, b.norm_squared());
    }
    let scale = (0..n).map(|j| a.column(j).norm()).fold(0.0, f64::max) * b.norm();
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    let mut passive = vec![false; n];
    for _ in 0..3 * n {
        let w = a.transpose() * (b - a * &x);
        let Some((j, wj)) = (0..n)
            .filter(|&j| !passive[j])
            .map(|j| (j, w[j]))
            .max_by(|p, q| p.1.total_cmp(&q.1))
        else {
            break;
        };
        if wj <= tol {
            break;
        }
        passive[j] = true;
        // Inner loop: least squares on the passive set, stepping back to keep x >= 0.
        loop {
            let s = passive_solve(a, b, &passive);
            if (0..n).all(|i| !passive[i] || s[i] > 0.0) {
                x = s;
                break;
            }
            let alpha = (0..n)
                .filter(|&i| passive[i] && s[i] <= 0.0)
                .map(|i| x[i] / (x[i] - s[i]))
                .fold(f64::INFINITY, f64::min);
            x += alpha * (&s - &x);
            for i in 0..n {
                if passive[i] && x[i] <= tol {
                    passive[i] = false;
                    x[i] = 0.0;
                }
            }
            if !passive.iter().any(|&p| p) {
                break;
            }
        }
    }
    let r = (a * &x - b).norm_squared();
    (x, r)
}

/// The least-squares solution on the passive columns (zero elsewhere), by SVD so that
/// (nearly) collinear signatures do not blow it up.
fn passive_solve(a: &DMatrix<f64>, b: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let cols: Vec<usize> = (0..passive.len()).filter(|&i| passive[i]).collect();
    let mut out = DVector::zeros(passive.len());
    if cols.is_empty() {
        return out;
    }
    let sub = a.select_columns(&cols);
    let svd = sub.svd(true, true);
    let eps = 1e-12 * svd.singular_values.max();
    if let Ok(s) = svd.solve(b, eps) {
        for (k, &c) in cols.iter().enumerate() {
            out[c] = s[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn recovers_a_non_negative_combination_exactly() {
        let a = DMatrix::from_row_slice(
            5,
            3,
            &[
                1.0, 0.2, 0.0, 0.3, 1.0, 0.1, 0.0, 0.4, 1.0, 0.5, 0.0, 0.3, 0.1, 0.2, 0.7,
            ],
        );
        let truth = DVector::from_vec(vec![2.0, 0.0, 1.5]);
        let (x, r) = nnls(&a, &(&a * &truth));
        assert!((x - truth).amax() < 1e-12);
        assert!(r < 1e-20);
    }

    #[test]
    fn a_negative_unconstrained_answer_is_clipped_to_the_boundary() {
        // b = e1 - e2 in the columns' span, but only x >= 0 is allowed: x = (1, 0).
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let b = DVector::from_vec(vec![1.0, -1.0]);
        let (x, r) = nnls(&a, &b);
        assert_eq!(x.as_slice(), &[1.0, 0.0]);
        assert!((r - 1.0).abs() < 1e-15);
    }

    proptest! {
        /// Karush-Kuhn-Tucker conditions: x >= 0; the gradient A'(b - A x) is zero where
        /// x > 0 and not positive where x = 0.
        #[test]
        fn the_solution_satisfies_kkt(
            vals in prop::collection::vec(-1.0f64..1.0, 8 * 5),
            rhs in prop::collection::vec(-1.0f64..1.0, 8),
        ) {
            let a = DMatrix::from_row_slice(8, 5, &vals);
            let b = DVector::from_vec(rhs);
            let (x, r) = nnls(&a, &b);
            let w = a.transpose() * (&b - &a * &x);
            for j in 0..5 {
                prop_assert!(x[j] >= 0.0);
                if x[j] > 0.0 {
                    prop_assert!(w[j].abs() < 1e-9, "w[{}] = {}", j, w[j]);
                } else {
                    prop_assert!(w[j] < 1e-9, "w[{}] = {}", j, w[j]);
                }
            }
            prop_assert!((r - (&a * &x - &b).norm_squared()).abs() < 1e-12);
            prop_assert!(r <= b.norm_squared() + 1e-12);
        }
    }
}
