//! Unsteady aerodynamics against Theodorsen (docs/references.md section 2).

use rotorfault::aero::indicial::{Indicial, JONES, LEISHMAN};

/// Circulatory lift of the discrete indicial recursion for harmonic input cl_qs = cos(k s),
/// as a complex ratio to the input, from one periodic cycle sampled at n points.
fn recursion_response(k: f64, n: usize) -> (f64, f64) {
    response_of(&JONES, k, n, 1.0)
}

/// The same for coefficients `ind` at beta^2 = 1 - M^2 = `beta2`.
fn response_of(ind: &Indicial, k: f64, n: usize, beta2: f64) -> (f64, f64) {
    let period = 2.0 * std::f64::consts::PI / k;
    let ds = vec![period / n as f64; n];
    let cl: Vec<f64> = (0..n)
        .map(|i| (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let x = ind.periodic_deficiency(&cl, &ds, &vec![beta2; n]);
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

/// The frequency response of a two-term indicial function phi(s) = 1 - A1 exp(-b1 s) - A2
/// exp(-b2 s) (Duhamel: C(k) = 1 - sum A_i i k / (i k + b_i)), written out here.
fn two_term_c(ind: &Indicial, k: f64) -> (f64, f64) {
    let mut re = 1.0;
    let mut im = 0.0;
    for (a, b) in [(ind.a1, ind.b1), (ind.a2, ind.b2)] {
        // a i k / (i k + b) = a (k^2 + i k b) / (b^2 + k^2)
        let d = b * b + k * k;
        re -= a * k * k / d;
        im -= a * k * b / d;
    }
    (re, im)
}

#[test]
fn compressible_coefficients_scale_the_reduced_frequency_by_beta_squared() {
    // Leishman's compressible indicial function phi(s) = 1 - A1 exp(-b1 beta^2 s) - A2
    // exp(-b2 beta^2 s) is the incompressible one at the scaled distance beta^2 s, so its
    // frequency response at reduced frequency k is the two-term closed form C(k / beta^2)
    // (exactly; Leishman 2006, ch. 8). The recursion must reproduce that at every Mach number
    // to its discretization error (0.5 % at 360 steps per cycle, as for Jones above), and
    // differ from the unscaled C(k) by far more, so the check tells the scaling apart.
    for (mach, k) in [(0.0f64, 0.1), (0.5, 0.1), (0.7, 0.2), (0.8, 0.05)] {
        let beta2 = 1.0 - mach * mach;
        let (re, im) = response_of(&LEISHMAN, k, 360, beta2);
        let (cr, ci) = two_term_c(&LEISHMAN, k / beta2);
        let err = (re - cr).hypot(im - ci) / cr.hypot(ci);
        assert!(
            err < 0.005,
            "M {mach} k {k}: recursion {re:.5}{im:+.5}i vs C(k/beta^2) {cr:.5}{ci:+.5}i"
        );
        if mach > 0.0 {
            let (ur, ui) = two_term_c(&LEISHMAN, k);
            assert!((re - ur).hypot(im - ui) / ur.hypot(ui) > 0.02, "M {mach}");
        }
    }
}
