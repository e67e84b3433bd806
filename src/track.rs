//! Blade track: each blade's tip flap and lead-lag at the tracker azimuth, as deviations from
//! the mean of all blades (seed 001 Eq. (7)): dw_k = w_k(psi_t) - (1/Nb) sum_i w_i(psi_t).
//!
//! A tracker fixed to the airframe at azimuth psi_t (180 deg: the nose) sees every blade as it
//! passes, so blade k is read at its own azimuth psi_k = psi_t. Histories are sampled on the
//! solver's azimuth grid and read between samples by trigonometric interpolation (harmonics
//! below the Nyquist one), exact for the band-limited periodic response.

use crate::harmonics::{analyze, synthesize};

/// The value of a periodic history (N samples over one revolution of its own azimuth) at
/// azimuth `psi_rad`.
pub fn at_azimuth(samples: &[f64], psi_rad: f64) -> f64 {
    let n = samples.len();
    if n == 0 {
        return 0.0;
    }
    synthesize(&analyze(samples, (n.saturating_sub(1)) / 2), psi_rad)
}

/// Deviations from the blade mean of each blade's value at `psi_rad`; they sum to zero.
pub fn deviations(histories: &[&[f64]], psi_rad: f64) -> Vec<f64> {
    let v: Vec<f64> = histories.iter().map(|h| at_azimuth(h, psi_rad)).collect();
    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
    v.iter().map(|x| x - mean).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_exact_for_band_limited_histories() {
        let n = 48;
        let f = |p: f64| 0.3 + 1.2 * p.cos() - 0.4 * (3.0 * p).sin() + 0.05 * (7.0 * p).cos();
        let s: Vec<f64> = (0..n)
            .map(|k| f(2.0 * std::f64::consts::PI * k as f64 / n as f64))
            .collect();
        for psi in [0.0, 1.0, std::f64::consts::PI, 4.321] {
            assert!((at_azimuth(&s, psi) - f(psi)).abs() < 1e-12, "{psi}");
        }
    }

    #[test]
    fn deviations_sum_to_zero() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.0, 2.0, 2.0, 2.0];
        let c = [0.0, -1.0, 0.5, 0.0];
        let d = deviations(&[&a, &b, &c], 0.7);
        assert!(d.iter().sum::<f64>().abs() < 1e-14);
    }
}
