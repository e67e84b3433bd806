//! Unsteady aerodynamics against Theodorsen (REFERENCES.md section 2).

use rotorfault::aero::indicial::{JONES, LEISHMAN};

/// Circulatory lift of the discrete indicial recursion for harmonic input cl_qs = cos(k s),
/// as a complex ratio to the input, from one periodic cycle sampled at n points.
fn recursion_response(k: f64, n: usize) -> (f64, f64) {
    let period = 2.0 * std::f64::consts::PI / k;
    let ds = vec![period / n as f64; n];
    let cl: Vec<f64> = (0..n)
        .map(|i| (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let x = JONES.periodic_deficiency(&cl, &ds, &vec![1.0; n]);
    // First harmonic of C_Lc = cl - x: C_Lc = Re[C e^{iks}] = C_re cos - C_im sin.
    let (mut a, mut b) = (0.0, 0.0);
    for i in 0..n {
        let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        a += (cl[i] - x[i]) * t.cos();
        b += (cl[i] - x[i]) * t.sin();
    }
    (2.0 * a / n as f64, -2.0 * b / n as f64)
}

#[test]
fn indicial_lift_matches_the_jones_approximation_of_theodorsen() {
    // The recursion of seed 002 Eq. (6) is second order in ds; at 360 steps per cycle it must
    // reproduce C(k) of the two-term Jones approximation within 0.5 % (complex difference over
    // |C|). Exact Theodorsen differs from Jones itself: F 0.831924 vs 0.8298, G -0.172302 vs
    // -0.1627 at k = 0.1 (about 1 % in |C|, 6 % in the phase); at k = 0.5, F 0.597936 vs
    // 0.5900, G -0.150710 vs -0.1627 (about 2 %).
    for (k, theodorsen) in [(0.1, (0.831924, -0.172302)), (0.5, (0.597936, -0.150710))] {
        let (re, im) = recursion_response(k, 360);
        let (jr, ji) = JONES.c_of_k(k);
        let err = (re - jr).hypot(im - ji) / jr.hypot(ji);
        assert!(
            err < 0.005,
            "k = {k}: recursion {re:.5}{im:+.5}i vs Jones {jr:.5}{ji:+.5}i"
        );
        let to_theo =
            (jr - theodorsen.0).hypot(ji - theodorsen.1) / theodorsen.0.hypot(theodorsen.1);
        assert!(to_theo < 0.03, "Jones vs Theodorsen at k = {k}: {to_theo}");
    }
}

#[test]
fn compressible_coefficients_slow_the_deficiency_with_beta_squared() {
    // The exponents scale with beta^2 = 1 - M^2: at higher Mach number the circulation builds
    // up more slowly (in semichords), so the same input leaves a larger lift deficiency.
    let n = 200;
    let ds = vec![0.2; n];
    let cl: Vec<f64> = (0..n)
        .map(|i| (2.0 * std::f64::consts::PI * i as f64 / n as f64).sin())
        .collect();
    let amp = |b2: f64| {
        LEISHMAN
            .periodic_deficiency(&cl, &ds, &vec![b2; n])
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()))
    };
    assert!(amp(0.5) > amp(1.0), "{} vs {}", amp(0.5), amp(1.0));
}
