//! Element shape functions: Hermite cubics for bending, quadratic Lagrange for torsion.
//!
//! On an element from `x_a` to `x_b` (length h, xi = (x - x_a)/h in [0, 1]):
//! - bending dofs (u_a, u'_a, u_b, u'_b): H1 = 1 - 3xi^2 + 2xi^3, H2 = h (xi - 2xi^2 + xi^3),
//!   H3 = 3xi^2 - 2xi^3, H4 = h (xi^3 - xi^2);
//! - torsion dofs (phi_a, phi_mid, phi_b): L1 = (1-xi)(1-2xi), L2 = 4 xi (1-xi), L3 = xi (2xi-1).
//!
//! Derivatives are with respect to x (not xi).

/// Hermite values, first and second x-derivatives at `xi` for element length `h`.
#[derive(Clone, Copy, Debug)]
pub struct Hermite {
    pub n: [f64; 4],
    pub d1: [f64; 4],
    pub d2: [f64; 4],
}

impl Hermite {
    pub fn at(xi: f64, h: f64) -> Self {
        let (x2, x3) = (xi * xi, xi * xi * xi);
        Hermite {
            n: [
                1.0 - 3.0 * x2 + 2.0 * x3,
                h * (xi - 2.0 * x2 + x3),
                3.0 * x2 - 2.0 * x3,
                h * (x3 - x2),
            ],
            d1: [
                (-6.0 * xi + 6.0 * x2) / h,
                1.0 - 4.0 * xi + 3.0 * x2,
                (6.0 * xi - 6.0 * x2) / h,
                3.0 * x2 - 2.0 * xi,
            ],
            d2: [
                (-6.0 + 12.0 * xi) / (h * h),
                (-4.0 + 6.0 * xi) / h,
                (6.0 - 12.0 * xi) / (h * h),
                (6.0 * xi - 2.0) / h,
            ],
        }
    }
}

/// Quadratic Lagrange values and first x-derivatives.
#[derive(Clone, Copy, Debug)]
pub struct Lagrange {
    pub n: [f64; 3],
    pub d1: [f64; 3],
}

impl Lagrange {
    pub fn at(xi: f64, h: f64) -> Self {
        Lagrange {
            n: [
                (1.0 - xi) * (1.0 - 2.0 * xi),
                4.0 * xi * (1.0 - xi),
                xi * (2.0 * xi - 1.0),
            ],
            d1: [
                (4.0 * xi - 3.0) / h,
                (4.0 - 8.0 * xi) / h,
                (4.0 * xi - 1.0) / h,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_interpolates_nodal_values_and_slopes() {
        let h = 0.7;
        let a = Hermite::at(0.0, h);
        let b = Hermite::at(1.0, h);
        assert_eq!(a.n, [1.0, 0.0, 0.0, 0.0]);
        assert!(
            b.n.iter()
                .zip([0.0, 0.0, 1.0, 0.0])
                .all(|(x, y)| (x - y).abs() < 1e-15)
        );
        assert!((a.d1[1] - 1.0).abs() < 1e-15 && (b.d1[3] - 1.0).abs() < 1e-15);
        // Reproduces a cubic exactly: u = x^3 on [0, h].
        let xi = 0.3;
        let s = Hermite::at(xi, h);
        let nodal = [0.0, 0.0, h * h * h, 3.0 * h * h];
        let u: f64 = s.n.iter().zip(nodal).map(|(n, q)| n * q).sum();
        let u2: f64 = s.d2.iter().zip(nodal).map(|(n, q)| n * q).sum();
        assert!((u - (xi * h).powi(3)).abs() < 1e-14);
        assert!((u2 - 6.0 * xi * h).abs() < 1e-12);
    }

    #[test]
    fn lagrange_is_a_partition_of_unity() {
        for xi in [0.0, 0.2, 0.5, 0.9] {
            let l = Lagrange::at(xi, 2.0);
            assert!((l.n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(l.d1.iter().sum::<f64>().abs() < 1e-15);
        }
    }
}
