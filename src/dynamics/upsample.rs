//! Trigonometric interpolation of a periodic series onto a grid `sub` times finer, by FFT: the
//! series' harmonics 0..=n/2-1 (the Nyquist term dropped, as the harmonic balance does) summed
//! at the fine points. Used by the indicial option, whose lift-deficiency recursion steps on the
//! fine grid. O(n log n) per series where the equivalent dense interpolation matrix costs
//! n^2 sub multiplications.

use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// An FFT interpolator for one (sample count, refinement).
#[derive(Clone)]
pub struct Upsampler {
    n: usize,
    sub: usize,
    forward: Arc<dyn RealToComplex<f64>>,
    inverse: Arc<dyn ComplexToReal<f64>>,
}

impl std::fmt::Debug for Upsampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Upsampler")
            .field("n", &self.n)
            .field("sub", &self.sub)
            .finish()
    }
}

impl Upsampler {
    /// An interpolator from `n` samples (even) to `n * sub`.
    pub fn new(n: usize, sub: usize) -> Upsampler {
        let mut planner = RealFftPlanner::<f64>::new();
        Upsampler {
            n,
            sub,
            forward: planner.plan_fft_forward(n),
            inverse: planner.plan_fft_inverse(n * sub),
        }
    }

    /// The sample count this interpolator takes.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The series `x` (n samples over one period) at the n * sub fine points.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let (n, nf) = (self.n, self.n * self.sub);
        let mut input = x.to_vec();
        let mut spectrum = self.forward.make_output_vec();
        // Lengths are the planner's own, so the transforms cannot fail.
        let _ = self.forward.process(&mut input, &mut spectrum);
        let mut fine = self.inverse.make_input_vec();
        let scale = 1.0 / n as f64;
        // Harmonics 0..n/2-1; the Nyquist term (index n/2) and everything above stays zero.
        for (k, c) in spectrum.iter().enumerate().take(n / 2) {
            fine[k] = c * scale;
        }
        fine[0].im = 0.0;
        let mut out = self.inverse.make_output_vec();
        let _ = self.inverse.process(&mut fine, &mut out);
        debug_assert_eq!(out.len(), nf);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense interpolation matrix (nf x n): entry (j, i) is the Dirichlet-type kernel
    /// w(t_j - t_i) with harmonics 0..=n/2-1.
    fn dense(n: usize, sub: usize) -> Vec<f64> {
        let h = n / 2 - 1;
        let nf = n * sub;
        let mut u = vec![0.0; nf * n];
        for j in 0..nf {
            for i in 0..n {
                let t = 2.0 * std::f64::consts::PI * (j as f64 / nf as f64 - i as f64 / n as f64);
                u[j * n + i] = (1..=h).fold(1.0 / n as f64, |w, k| {
                    w + 2.0 / n as f64 * (k as f64 * t).cos()
                });
            }
        }
        u
    }

    #[test]
    fn fft_interpolation_equals_the_dense_kernel() {
        for (n, sub) in [(72, 4), (48, 4), (96, 3), (8, 2)] {
            let x: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect();
            let u = dense(n, sub);
            let want: Vec<f64> = u
                .chunks_exact(n)
                .map(|row| row.iter().zip(&x).map(|(a, b)| a * b).sum())
                .collect();
            let got = Upsampler::new(n, sub).apply(&x);
            assert_eq!(got.len(), n * sub);
            let err = got
                .iter()
                .zip(&want)
                .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            assert!(err < 1e-12, "n {n} sub {sub}: {err}");
        }
    }

    #[test]
    fn a_harmonic_below_nyquist_is_interpolated_exactly() {
        let n = 72;
        let x: Vec<f64> = (0..n)
            .map(|i| (5.0 * 2.0 * std::f64::consts::PI * i as f64 / n as f64 - 0.3).cos())
            .collect();
        let got = Upsampler::new(n, 4).apply(&x);
        for (j, v) in got.iter().enumerate() {
            let t = 2.0 * std::f64::consts::PI * j as f64 / (4 * n) as f64;
            assert!((v - (5.0 * t - 0.3).cos()).abs() < 1e-12);
        }
    }
}
