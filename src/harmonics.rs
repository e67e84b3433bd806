//! Harmonic analysis on a uniform azimuth grid, in the project's convention:
//! X(psi) = X0 + sum_n (Xnc cos n psi + Xns sin n psi), magnitude = hypot(Xnc, Xns),
//! phase = atan2(Xns, Xnc) in degrees, so X = A cos(n psi - phase).

use std::f64::consts::PI;

/// One harmonic: cosine and sine coefficients (for n = 0, `cos` is the mean and `sin` is 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Harmonic {
    pub n: usize,
    pub cos: f64,
    pub sin: f64,
}

impl Harmonic {
    pub fn magnitude(&self) -> f64 {
        if self.n == 0 {
            self.cos.abs()
        } else {
            self.cos.hypot(self.sin)
        }
    }
    /// Phase in degrees, (-180, 180]; for n = 0 it is 0 (positive mean) or 180.
    pub fn phase_deg(&self) -> f64 {
        if self.n == 0 {
            return if self.cos < 0.0 { 180.0 } else { 0.0 };
        }
        crate::units::wrap_deg(self.sin.atan2(self.cos).to_degrees())
    }
    /// Vector (complex) difference self - other.
    pub fn minus(&self, other: &Harmonic) -> Harmonic {
        Harmonic {
            n: self.n,
            cos: self.cos - other.cos,
            sin: self.sin - other.sin,
        }
    }
    /// Scaled copy.
    pub fn scaled(&self, k: f64) -> Harmonic {
        Harmonic {
            n: self.n,
            cos: self.cos * k,
            sin: self.sin * k,
        }
    }
}

/// Harmonics 0..=max_n of samples x_k = X(2 pi k / N), k = 0..N-1 (a DFT bin per harmonic).
pub fn analyze(samples: &[f64], max_n: usize) -> Vec<Harmonic> {
    let n_s = samples.len();
    // cos and sin of 2 pi m / N, m = n k mod N: one table instead of a pair per term.
    let table: Vec<(f64, f64)> = (0..n_s)
        .map(|m| {
            let a = 2.0 * PI * m as f64 / n_s as f64;
            (a.cos(), a.sin())
        })
        .collect();
    let mut out = Vec::with_capacity(max_n + 1);
    for n in 0..=max_n {
        let (mut c, mut s) = (0.0, 0.0);
        let mut m = 0;
        for &x in samples {
            let (cm, sm) = table[m];
            c += x * cm;
            s += x * sm;
            m += n;
            if m >= n_s {
                m %= n_s;
            }
        }
        let scale = if n == 0 || 2 * n == n_s { 1.0 } else { 2.0 } / n_s as f64;
        out.push(Harmonic {
            n,
            cos: c * scale,
            sin: if n == 0 { 0.0 } else { s * scale },
        });
    }
    out
}

/// Evaluates a harmonic series at psi.
pub fn synthesize(h: &[Harmonic], psi: f64) -> f64 {
    h.iter()
        .map(|x| {
            let a = x.n as f64 * psi;
            x.cos * a.cos() + x.sin * a.sin()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_series_and_its_phase() {
        let n = 48;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let p = 2.0 * PI * k as f64 / n as f64;
                1.5 + 2.0 * (p - 30f64.to_radians()).cos() + 0.5 * (4.0 * p).sin()
            })
            .collect();
        let h = analyze(&x, 6);
        assert!((h[0].cos - 1.5).abs() < 1e-12);
        assert!((h[1].magnitude() - 2.0).abs() < 1e-12);
        assert!((h[1].phase_deg() - 30.0).abs() < 1e-9);
        assert!((h[4].sin - 0.5).abs() < 1e-12 && h[4].cos.abs() < 1e-12);
        assert!((h[4].phase_deg() - 90.0).abs() < 1e-9);
        let p = 0.3;
        let direct = 1.5 + 2.0 * (p - 30f64.to_radians()).cos() + 0.5 * (4.0 * p).sin();
        assert!((synthesize(&h, p) - direct).abs() < 1e-12);
    }

    #[test]
    fn the_trig_table_agrees_with_direct_sums_at_every_order() {
        // Orders past N/2 and past N alias through the table's index n k mod N exactly as the
        // direct sum's angles do.
        let n = 12;
        let x: Vec<f64> = (0..n).map(|k| ((k * 7 + 3) % 11) as f64 - 4.5).collect();
        let h = analyze(&x, n + 3);
        for (order, hk) in h.iter().enumerate() {
            let (mut c, mut s) = (0.0, 0.0);
            for (k, &v) in x.iter().enumerate() {
                let a = 2.0 * PI * (order * k) as f64 / n as f64;
                c += v * a.cos();
                s += v * a.sin();
            }
            let scale = if order == 0 || 2 * order == n {
                1.0
            } else {
                2.0
            } / n as f64;
            assert!((hk.cos - c * scale).abs() < 1e-12, "order {order}");
            let s = if order == 0 { 0.0 } else { s * scale };
            assert!((hk.sin - s).abs() < 1e-12, "order {order}");
        }
    }
}
