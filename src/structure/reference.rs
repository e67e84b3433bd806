//! Independent reference cases for the beam model, as data with their sources
//! (`docs/references.md` section 1), on the uniform blades of [`crate::rotor::Blade::uniform`].
//!
//! Every case is a uniform beam of unit length, unit mass per length and unit (or stated)
//! bending stiffness, so frequencies in rad/s are the non-dimensional omega sqrt(m L^4/EI) and
//! the rotation speed is W sqrt(m L^4/EI). The integration tests and the validation report
//! (`cargo run --release --example validation`) both read these tables.

/// Non-rotating clamped-free beam: beta_n L (Thomson, Theory of Vibration, App. D).
pub const CANTILEVER_BETA_L: [f64; 3] = [1.8751, 4.6941, 7.8548];

/// Uniform rotating cantilever, frequencies against rotation (Wright, Smith, Thresher & Wang
/// 1982, J. Appl. Mech. 49, as tabulated in Bir 2009, AIAA 2009-1035, Table 3a; mode 4
/// derived).
pub const WRIGHT_1982: [(f64, [f64; 4]); 3] = [
    (0.0, [3.5160, 22.0345, 61.6972, 120.902]),
    (6.0, [7.3604, 26.8091, 66.6839, 126.141]),
    (12.0, [13.1702, 37.6031, 79.6145, 140.534]),
];

/// Spinning cable pinned at the root (EI -> 0): omega_k / W = sqrt(k (2k - 1)) (Bir 2009).
pub fn cable_per_rev(k: usize) -> f64 {
    ((k * (2 * k - 1)) as f64).sqrt()
}

/// Rigid uniform articulated blade: nu_flap^2 = 1 + 1.5 e/(1-e), nu_lag^2 = 1.5 e/(1-e).
pub fn rigid_uniform_per_rev(e_over_r: f64) -> (f64, f64) {
    let x = 1.5 * e_over_r / (1.0 - e_over_r);
    ((1.0 + x).sqrt(), x.sqrt())
}

/// Uniform hinged rotating beam, flap per rev against S = EI/(m W^2 R^4): (e/R, S, nu1..nu4)
/// (derived; FE-verified against the cable limit and the rigid formulas).
pub const HINGED_FLAP: [(f64, f64, [f64; 4]); 6] = [
    (0.0, 1e-3, [1.0000, 2.5186, 4.3587, 6.6734]),
    (0.0, 5e-3, [1.0000, 2.7249, 5.4653, 9.4712]),
    (0.0, 1e-2, [1.0000, 2.9444, 6.5255, 12.0146]),
    (0.05, 1e-3, [1.0386, 2.6152, 4.5679, 7.0541]),
    (0.05, 5e-3, [1.0386, 2.8572, 5.8392, 10.2424]),
    (0.05, 1e-2, [1.0387, 3.1124, 7.0470, 13.1121]),
];

/// Uniform hinged beam, lag per rev, e/R = 0.05, no spring: (S, nu1..nu3).
pub const HINGED_LAG: [(f64, [f64; 3]); 2] = [
    (5e-3, [0.2807, 2.6765, 5.7529]),
    (1e-2, [0.2807, 2.9473, 6.9757]),
];

/// Torsion of a uniform rotating blade with a root spring k: w^2 = W^2 + (GJ/(Ip L^2)) x^2,
/// x tan x = kL/GJ: (kL/GJ, x1..x3) (derived).
pub const TORSION_SPRING: [(f64, [f64; 3]); 2] = [
    (1.0, [0.86033, 3.42562, 6.43730]),
    (10.0, [1.42887, 4.30580, 7.22811]),
];
