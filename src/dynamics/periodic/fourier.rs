//! Fourier analysis and synthesis of N x M azimuth histories (the collocation of the
//! harmonic balance) by real FFTs. Coefficients are `c[k][j] = (a_k, b_k)` of mode j, with
//! x = a_0 + sum a_k cos k psi + b_k sin k psi.

/// Fourier machinery on N points with harmonics 0..=H, H = N/2 - 1 (the Nyquist term is
/// dropped to keep the solution real), by real FFTs, one per mode and series.
pub(super) struct Fourier {
    pub n: usize,
    pub h: usize,
    forward: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inverse: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl Fourier {
    pub fn new(n: usize) -> Self {
        let mut planner = realfft::RealFftPlanner::<f64>::new();
        Fourier {
            n,
            h: n / 2 - 1,
            forward: planner.plan_fft_forward(n),
            inverse: planner.plan_fft_inverse(n),
        }
    }

    /// Coefficients (a_k, b_k) of column series x (N x M row-major): out[k][j] = (a, b), with
    /// x = a_0 + sum a_k cos k psi + b_k sin k psi.
    pub fn analyze(&self, x: &[f64], m: usize) -> Vec<Vec<(f64, f64)>> {
        let n = self.n;
        let mut out = vec![vec![(0.0, 0.0); m]; self.h + 1];
        let mut input = self.forward.make_input_vec();
        let mut spectrum = self.forward.make_output_vec();
        for j in 0..m {
            for (i, v) in input.iter_mut().enumerate() {
                *v = x[i * m + j];
            }
            // Lengths are the plan's own: the transform cannot fail.
            let _ = self.forward.process(&mut input, &mut spectrum);
            // X_k = sum x_i e^{-i k psi_i}: a_k = 2 Re X_k / N, b_k = -2 Im X_k / N.
            out[0][j] = (spectrum[0].re / n as f64, 0.0);
            for k in 1..=self.h {
                let c = spectrum[k];
                out[k][j] = (2.0 * c.re / n as f64, -2.0 * c.im / n as f64);
            }
        }
        out
    }

    /// Series and its first two psi-derivatives from coefficients.
    pub fn synthesize(&self, c: &[Vec<(f64, f64)>], m: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.n;
        let (mut x, mut xp, mut xpp) = (vec![0.0; n * m], vec![0.0; n * m], vec![0.0; n * m]);
        self.synthesize_into(c, m, &mut [(0, &mut x), (1, &mut xp), (2, &mut xpp)]);
        (x, xp, xpp)
    }

    /// The series alone (no derivatives).
    pub fn values(&self, c: &[Vec<(f64, f64)>], m: usize) -> Vec<f64> {
        let mut x = vec![0.0; self.n * m];
        self.synthesize_into(c, m, &mut [(0, &mut x)]);
        x
    }

    /// Fills each (derivative order, N x M target) from coefficients.
    fn synthesize_into(
        &self,
        c: &[Vec<(f64, f64)>],
        m: usize,
        targets: &mut [(u8, &mut Vec<f64>)],
    ) {
        let mut spectrum = self.inverse.make_input_vec();
        let mut series = self.inverse.make_output_vec();
        for j in 0..m {
            // d/dpsi (a cos k psi + b sin k psi) = k b cos - k a sin; twice: -k^2 (a, b).
            for (order, target) in targets.iter_mut() {
                let order = *order;
                for v in spectrum.iter_mut() {
                    *v = realfft::num_complex::Complex::new(0.0, 0.0);
                }
                if order == 0 {
                    spectrum[0].re = c[0][j].0;
                }
                for (k, ck) in c.iter().enumerate().skip(1) {
                    let (a, b) = ck[j];
                    let kf = k as f64;
                    let (a, b) = match order {
                        0 => (a, b),
                        1 => (kf * b, -kf * a),
                        _ => (-kf * kf * a, -kf * kf * b),
                    };
                    // Y_k = (a - i b) / 2: the inverse sums Y_k e^{i k psi} over the full,
                    // Hermitian spectrum, giving a cos + b sin.
                    spectrum[k] = realfft::num_complex::Complex::new(0.5 * a, -0.5 * b);
                }
                let _ = self.inverse.process(&mut spectrum, &mut series);
                for (i, v) in series.iter().enumerate() {
                    target[i * m + j] = *v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT analysis and synthesis against the direct sums, with the derivatives.
    #[test]
    fn fourier_by_fft_matches_the_direct_sums() {
        for n in [8, 48, 72] {
            let (m, f) = (3, Fourier::new(n));
            let h = f.h;
            // Coefficients up to harmonic h for three modes.
            let c: Vec<Vec<(f64, f64)>> = (0..=h)
                .map(|k| {
                    (0..m)
                        .map(|j| {
                            let a = ((k * 31 + j * 7) % 13) as f64 / 13.0 - 0.5;
                            let b = if k == 0 {
                                0.0
                            } else {
                                ((k * 17 + j * 5) % 11) as f64 / 11.0 - 0.5
                            };
                            (a, b)
                        })
                        .collect()
                })
                .collect();
            let (x, xp, xpp) = f.synthesize(&c, m);
            for i in 0..n {
                let psi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                for j in 0..m {
                    let (mut v, mut vp, mut vpp) = (0.0, 0.0, 0.0);
                    for (k, ck) in c.iter().enumerate() {
                        let (a, b) = ck[j];
                        let (s, co) = (k as f64 * psi).sin_cos();
                        let kf = k as f64;
                        v += a * co + b * s;
                        vp += kf * (b * co - a * s);
                        vpp -= kf * kf * (a * co + b * s);
                    }
                    assert!((x[i * m + j] - v).abs() < 1e-12, "n {n}");
                    assert!((xp[i * m + j] - vp).abs() < 1e-11, "n {n}");
                    assert!((xpp[i * m + j] - vpp).abs() < 1e-10, "n {n}");
                }
            }
            // Analysis inverts synthesis (harmonics 0..h, no Nyquist term).
            let back = f.analyze(&x, m);
            for (k, ck) in c.iter().enumerate() {
                for j in 0..m {
                    assert!((back[k][j].0 - ck[j].0).abs() < 1e-12);
                    assert!((back[k][j].1 - ck[j].1).abs() < 1e-12);
                }
            }
        }
    }
}
