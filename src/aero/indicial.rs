//! Indicial (Wagner) lift deficiency with the recursive update of seed 002 Eq. (6).
//!
//! Wagner's function phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s), s in semichords travelled.
//! The circulatory lift is C_Lc = C_LQS - X1 - X2 with, at discrete times,
//! X_i(s + ds) = exp(-b_i beta^2 ds) X_i(s) + A_i dC_LQS exp(-b_i beta^2 ds / 2)
//! (beta^2 = 1 - M^2 for the compressible coefficients). In a periodic solution the states are
//! periodic too; since the update is linear, the periodic states follow in closed form from one
//! pass over the revolution: X_0 = (sum of the pass started at zero) / (1 - product of the
//! decays). That is the periodicity criterion of seed 002 satisfied exactly rather than by
//! iteration.

/// Two-term exponential approximation of Wagner's function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Indicial {
    pub a1: f64,
    pub b1: f64,
    pub a2: f64,
    pub b2: f64,
    /// Scale the exponents by beta^2 = 1 - M^2 (Leishman's compressible form).
    pub compressible: bool,
}

/// R.T. Jones incompressible approximation.
pub const JONES: Indicial = Indicial {
    a1: 0.165,
    b1: 0.0455,
    a2: 0.335,
    b2: 0.3,
    compressible: false,
};

/// Leishman (Beddoes-Leishman) compressible coefficients, exponents times beta^2.
pub const LEISHMAN: Indicial = Indicial {
    a1: 0.3,
    b1: 0.14,
    a2: 0.7,
    b2: 0.53,
    compressible: true,
};

impl Indicial {
    /// The frequency response of the approximation, C(k) = 1 - sum A_i i k / (i k + b_i),
    /// for incompressible flow: (real, imaginary).
    pub fn c_of_k(&self, k: f64) -> (f64, f64) {
        let mut re = 1.0 - self.a1 - self.a2;
        let mut im = 0.0;
        for (a, b) in [(self.a1, self.b1), (self.a2, self.b2)] {
            // a b / (b + i k) = a b (b - i k) / (b^2 + k^2)
            let d = b * b + k * k;
            re += a * b * b / d;
            im -= a * b * k / d;
        }
        (re, im)
    }

    /// Periodic deficiency states for one section over one revolution sampled at N points.
    /// `cl_qs[k]` is the quasi-steady lift coefficient at step k, `ds[k]` the semichords
    /// travelled from step k to k+1, `beta2[k]` = 1 - M^2 at step k. Returns X1 + X2 at each
    /// step (subtract from `cl_qs` to get the circulatory lift).
    pub fn periodic_deficiency(&self, cl_qs: &[f64], ds: &[f64], beta2: &[f64]) -> Vec<f64> {
        let n = cl_qs.len();
        let d_cl = |k: usize| cl_qs[(k + 1) % n] - cl_qs[k];
        // One pass from X_0 = 0 gives X_N = P X_0 + S per term; periodic X_0 = S / (1 - P).
        let half: Vec<(f64, f64)> = (0..n).map(|k| self.half_decays(ds[k], beta2[k])).collect();
        let (mut x, mut prod) = ((0.0, 0.0), (1.0, 1.0));
        for k in 0..n {
            x = self.advance(x, d_cl(k), half[k]);
            prod = (
                prod.0 * half[k].0 * half[k].0,
                prod.1 * half[k].1 * half[k].1,
            );
        }
        let periodic = |s: f64, p: f64| if p < 1.0 { s / (1.0 - p) } else { 0.0 };
        let mut x = (periodic(x.0, prod.0), periodic(x.1, prod.1));
        let mut total = vec![0.0; n];
        for k in 0..n {
            total[k] = x.0 + x.1;
            x = self.advance(x, d_cl(k), half[k]);
        }
        total
    }

    /// Square roots of the decay factors exp(-b_i beta^2 ds) of the two terms over `ds`
    /// semichords: the recursion needs both the decay and its root, and one exponential gives
    /// them.
    fn half_decays(&self, ds: f64, beta2: f64) -> (f64, f64) {
        let b2 = if self.compressible { beta2 } else { 1.0 };
        let h = -0.5 * b2 * ds.max(0.0);
        (exp_small(self.b1 * h), exp_small(self.b2 * h))
    }

    /// One step of seed 002 Eq. (6): the states (X1, X2) after `ds` semichords with a
    /// quasi-steady lift change `d_cl`.
    pub fn step(&self, x: (f64, f64), d_cl: f64, ds: f64, beta2: f64) -> (f64, f64) {
        self.advance(x, d_cl, self.half_decays(ds, beta2))
    }

    /// Eq. (6) with the square roots (e1, e2) of the decay factors already known:
    /// X_i <- e_i^2 X_i + A_i dCl e_i.
    fn advance(&self, x: (f64, f64), d_cl: f64, (e1, e2): (f64, f64)) -> (f64, f64) {
        (
            e1 * e1 * x.0 + self.a1 * d_cl * e1,
            e2 * e2 * x.1 + self.a2 * d_cl * e2,
        )
    }
}

/// e^x, for the decay factors of the recursion: arguments in [-1/4, 1/4] (all of them on the
/// SH-60, where a fine step is at most about 0.9 semichords, so b_i beta^2 ds / 2 <= 0.24) by
/// the Taylor polynomial of degree 12 (truncation below 3e-18 relative there, so the result is
/// e^x to the rounding of its evaluation: 2 ulp at worst, measured), evaluated by Estrin's scheme
/// for a short dependency chain; others by `f64::exp`. Measured: an unsteady comparison at
/// mu = 0.3 4.5 % faster than with the library's exp (whose calls were 13 % of it).
pub fn exp_small(x: f64) -> f64 {
    if !(-0.25..=0.25).contains(&x) {
        return x.exp();
    }
    // Coefficients 1/k!, k = 0..=12.
    const C: [f64; 13] = [
        1.0,
        1.0,
        0.5,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
    ];
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let p01 = C[0] + C[1] * x;
    let p23 = C[2] + C[3] * x;
    let p45 = C[4] + C[5] * x;
    let p67 = C[6] + C[7] * x;
    let p89 = C[8] + C[9] * x;
    let p1011 = C[10] + C[11] * x;
    let p0_3 = p01 + p23 * x2;
    let p4_7 = p45 + p67 * x2;
    let p8_11 = p89 + p1011 * x2;
    let p8_12 = p8_11 + C[12] * x4;
    (p0_3 + p4_7 * x4) + p8_12 * x8
}

/// Semichords travelled by a section of `chord_m` at flow speed `u_m_s` over `dt_s`, and
/// beta^2 = 1 - M^2 (Mach capped at 0.9).
pub fn step_semichords(u_m_s: f64, chord_m: f64, dt_s: f64, speed_of_sound_m_s: f64) -> (f64, f64) {
    let u = u_m_s.abs();
    let mach = (u / speed_of_sound_m_s).min(0.9);
    (2.0 * u * dt_s / chord_m, 1.0 - mach * mach)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jones_frequency_response_matches_references() {
        // docs/references.md section 2: C(0.1) = 0.8298 - 0.1627i, C(0.5) = 0.5900 - 0.1627i.
        let (re, im) = JONES.c_of_k(0.1);
        assert!(
            (re - 0.8298).abs() < 5e-5 && (im + 0.1627).abs() < 5e-5,
            "{re} {im}"
        );
        let (re, im) = JONES.c_of_k(0.5);
        assert!(
            (re - 0.5900).abs() < 5e-5 && (im + 0.1627).abs() < 5e-5,
            "{re} {im}"
        );
    }

    #[test]
    fn exp_small_is_exp_to_a_few_ulp() {
        let ulp = |v: f64| f64::from_bits(v.to_bits() + 1) - v;
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -0.3 + 0.6 * i as f64 / 200_000.0;
            let (a, b) = (exp_small(x), x.exp());
            worst = worst.max((a - b).abs() / ulp(b));
        }
        // Rounding in the five-deep evaluation: about 2.5 ulp at most (2 measured).
        assert!(worst <= 3.0, "{worst} ulp");
        assert_eq!(exp_small(-3.0), (-3.0f64).exp());
        assert_eq!(exp_small(0.0), 1.0);
    }

    #[test]
    fn steady_input_has_no_deficiency() {
        let x = LEISHMAN.periodic_deficiency(&[0.5; 16], &[3.0; 16], &[0.8; 16]);
        assert!(x.iter().all(|v| v.abs() < 1e-15));
    }
}
