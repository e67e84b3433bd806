//! Periodic response by harmonic balance: Fourier collocation in azimuth, forces evaluated in
//! the time domain (alternating frequency/time), and chord steps that turn into Newton-Krylov
//! steps when they stop contracting.
//!
//! Why harmonic balance and not finite elements in time: for a blade the forcing is smooth
//! and the response is dominated by a few harmonics, so a Fourier basis on N = 48 azimuth
//! points converges spectrally (FET converges algebraically with the element order); the
//! linear part q'' + C q' + Lambda q is block-diagonal in the harmonics (an M x M complex
//! block per harmonic), so the Newton matrix factors cheaply where the aerodynamic Jacobian
//! is replaced by its azimuthal mean.
//!
//! The iteration matrix P (the preconditioner): the aerodynamic Jacobian at each azimuth,
//! taken by finite differences once per blade and trim (2 M + 1 load evaluations, quasi-steady
//! loads), couples harmonics 0..=[`COUPLED_HARMONICS`] exactly (in closed form from the
//! harmonics of its entries; one LU of (2 K + 1) M unknowns), and its mean enters the block of
//! each higher harmonic, where k^2 and Lambda dominate. With the indicial option the aerodynamic part of it (the Jacobian less its
//! Coriolis part, which is known in closed form) is filtered at each harmonic k by the lift
//! deficiency's C(k) at the three-quarter-radius reduced frequency, so that P sees the lag
//! and attenuation of the circulatory lift. P is factored once and shared by every solve of
//! the trim. Each iteration first takes the chord step d = -P^-1 r (one load evaluation);
//! when a step leaves more than [`CHORD_CONTRACTION`] of the residual (P gone stale, or what
//! it leaves out), the rest of the solve takes inexact Newton steps: (P^-1 J) d = -P^-1 r by
//! GMRES with J v from finite differences, with backtracking. Measured per trimmed case on the
//! SH-60 at mu = 0.3 against a block-diagonal mean P with Newton-GMRES throughout (together
//! with the convergence measure below and the loads of the last iterate kept for the blade
//! loads): 428 -> 178 load evaluations quasi-steady, 38 -> 20 ms; unsteady 124 -> 55 ms
//! (without the C(k) filter 66 ms, with its phase reversed 93 ms, both measured with the
//! coupled block built column by column, which cost 3 ms more).
//!
//! Convergence is declared when the step's largest change of any modal coordinate at any
//! azimuth falls below `tol` (relative to the largest coordinate); the result carries the
//! load evaluations and the final residual of the modal equations.
//!
//! What the solver assumes about the inflow: the operating point's field
//! ([`crate::aero::inflow::InflowField`], any [`crate::aero::inflow::Inflow`]) is fixed for
//! the whole solve. The residual, the Jacobian behind P and the GMRES products all
//! differentiate the blade loads with the inflow held, so an inflow that responds to the
//! blade's own loads (dynamic inflow, a wake) is not part of this Jacobian: its coupling is
//! closed outside, by the trim problem updating its [`crate::aero::inflow::InflowModel`]
//! between periodic solves (src/trim/problem.rs).
//!
//! And about section devices ([`crate::aero::device::SectionDevice`]): their increments may
//! vary with azimuth and the instantaneous section flow, and the residual and the Jacobians see
//! them like any other part of the section loads; they may not carry a state of their own over
//! the revolution (a device with its own dynamics would need its states among the unknowns).

use super::DynamicsError;
use super::model::{AzimuthLoads, ModalBlade, Operating};
use crate::aero::AeroKind;
use crate::linalg::Lu;

/// Options of the periodic solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicOptions {
    /// Azimuth points per revolution (a multiple of the blade count).
    pub n_azimuth: usize,
    pub tol: f64,
    pub max_iterations: usize,
}

impl Default for PeriodicOptions {
    fn default() -> Self {
        PeriodicOptions {
            n_azimuth: 48,
            tol: 1e-8,
            max_iterations: 300,
        }
    }
}

/// A periodic modal response: N x M row-major histories of q, q', q''.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicSolution {
    pub n_azimuth: usize,
    pub modes: usize,
    pub q: Vec<f64>,
    pub qp: Vec<f64>,
    pub qpp: Vec<f64>,
    pub iterations: usize,
    /// Max-norm residual of the modal equations, relative to the max-norm generalized force.
    pub residual: f64,
    /// The loads at each azimuth of this response when the solver has them (the harmonic
    /// balance evaluates them at its last iterate), so that the blade loads need not evaluate
    /// them again; `None` from other sources.
    pub forces: Option<Vec<AzimuthLoads>>,
}

/// Stiffness and damping of the generalized forces Q that the loads evaluation returns
/// (aerodynamic, Coriolis, free play), d Q / d q and d Q / d q' (M x M, row-major): their
/// azimuthal means, and the blocks at each of the N azimuths they were taken on.
#[derive(Clone, Debug)]
pub struct ForceJacobian {
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    /// Azimuths of the per-azimuth blocks (row i at psi = 2 pi i / N).
    pub n_azimuth: usize,
    /// N x M x M: block i is d Q(psi_i) / d q(psi_i).
    pub stiffness_at: Vec<f64>,
    /// N x M x M: block i is d Q(psi_i) / d q'(psi_i).
    pub damping_at: Vec<f64>,
    /// With the indicial option, the Coriolis parts of `stiffness_at` and `damping_at` (same
    /// layout; empty otherwise): the rest (aerodynamic, and the pitch-link free play's, which
    /// the preconditioner lumps with it) is filtered through the lift deficiency.
    pub coriolis_stiffness_at: Vec<f64>,
    pub coriolis_damping_at: Vec<f64>,
    /// The factored preconditioner for solves on `n_azimuth` points, built on first use and
    /// shared by every solve (and clone) that uses this Jacobian.
    preconditioner: std::sync::OnceLock<std::sync::Arc<Preconditioner>>,
}

/// The harmonic-balance preconditioner: harmonics 0..=K coupled through the periodic
/// aerodynamic Jacobian (one LU), the higher harmonics in M x M / 2M x 2M blocks with its
/// mean.
#[derive(Debug)]
struct Preconditioner {
    modes: usize,
    coupled: usize,
    low: Option<Lu>,
    /// Harmonic blocks (index k; those up to `coupled` unused when `low` is present).
    blocks: Vec<Lu>,
}

impl Preconditioner {
    fn new(blade: &ModalBlade, jac: &ForceJacobian, n: usize) -> Result<Self, DynamicsError> {
        let m = blade.modes;
        let h = n / 2 - 1;
        let coupled = if jac.n_azimuth == n {
            COUPLED_HARMONICS.min(h / 2)
        } else {
            0
        };
        let low = if coupled > 0 {
            let d = m * (2 * coupled + 1);
            let a = coupled_block(blade, jac, coupled);
            Some(Lu::new(a, d).ok_or(DynamicsError::Singular { harmonic: 0 })?)
        } else {
            None
        };
        let coriolis = coriolis_means(jac);
        let mut blocks = Vec::with_capacity(h + 1);
        for k in 0..=h {
            if low.is_some() && k <= coupled {
                continue;
            }
            blocks.push(harmonic_block(blade, jac, &coriolis, k)?);
        }
        Ok(Preconditioner {
            modes: m,
            coupled,
            low,
            blocks,
        })
    }

    /// P^-1 r for a flat harmonic vector r.
    fn apply(&self, r: &[f64]) -> Vec<f64> {
        let m = self.modes;
        let mut out = vec![0.0; r.len()];
        let first = match &self.low {
            Some(lu) => {
                let d = m * (2 * self.coupled + 1);
                out[..d].copy_from_slice(&lu.solve(&r[..d]));
                self.coupled + 1
            }
            None => 0,
        };
        for (b, k) in self.blocks.iter().zip(first..) {
            if k == 0 {
                out[..m].copy_from_slice(&b.solve(&r[..m]));
            } else {
                let lo = m * (2 * k - 1);
                out[lo..lo + 2 * m].copy_from_slice(&b.solve(&r[lo..lo + 2 * m]));
            }
        }
        out
    }
}

/// The chord matrix of harmonic k with the mean force Jacobian: M x M for k = 0, and for
/// k > 0 the 2M x 2M real form acting on (a_k, b_k).
fn harmonic_block(
    blade: &ModalBlade,
    jac: &ForceJacobian,
    coriolis: &(Vec<f64>, Vec<f64>),
    k: usize,
) -> Result<Lu, DynamicsError> {
    let size = if k == 0 { blade.modes } else { 2 * blade.modes };
    Lu::new(harmonic_matrix(blade, jac, coriolis, k), size)
        .ok_or(DynamicsError::Singular { harmonic: k })
}

/// The mean Coriolis stiffness and damping of `jac` (what of its mean is not filtered by the
/// lift deficiency): the whole mean when it carries no Coriolis split.
fn coriolis_means(jac: &ForceJacobian) -> (Vec<f64>, Vec<f64>) {
    if jac.coriolis_stiffness_at.is_empty() {
        return (jac.stiffness.clone(), jac.damping.clone());
    }
    let mm = jac.stiffness.len();
    (
        azimuth_mean(&jac.coriolis_stiffness_at, mm),
        azimuth_mean(&jac.coriolis_damping_at, mm),
    )
}

/// The mean over azimuth of N stacked blocks of `mm` entries each.
fn azimuth_mean(at: &[f64], mm: usize) -> Vec<f64> {
    let n = at.len() / mm;
    (0..mm)
        .map(|e| (0..n).map(|i| at[i * mm + e]).sum::<f64>() / n as f64)
        .collect()
}

/// The matrix that [`harmonic_block`] factors.
fn harmonic_matrix(
    blade: &ModalBlade,
    jac: &ForceJacobian,
    (ck, cd): &(Vec<f64>, Vec<f64>),
    k: usize,
) -> Vec<f64> {
    let m = blade.modes;
    let kf = k as f64;
    if k == 0 {
        let mut a = vec![0.0; m * m];
        for r in 0..m {
            for c in 0..m {
                a[r * m + c] = -jac.stiffness[r * m + c];
            }
            a[r * m + r] += blade.lambda[r];
        }
        return a;
    }
    let (fr, fi) = deficiency_filter(blade, k);
    let s = 2 * m;
    let mut a = vec![0.0; s * s];
    for r in 0..m {
        for c in 0..m {
            let e = r * m + c;
            // Generalized force of a cos + b sin: (K a + k D b) cos + (K b - k D a) sin, the
            // aerodynamic part (K_a, D_a) filtered by C = fr + i fi.
            let (ka, da) = (jac.stiffness[e] - ck[e], jac.damping[e] - cd[e]);
            // Unfiltered aerodynamic force per unit a: (ka, -k da); per unit b: (k da, ka).
            let (aa_a, ab_a) = (ka, -kf * da);
            let (aa_b, ab_b) = (kf * da, ka);
            let filt = |x: f64, y: f64| (fr * x + fi * y, fr * y - fi * x);
            let (fa_a, fb_a) = filt(aa_a, ab_a);
            let (fa_b, fb_b) = filt(aa_b, ab_b);
            // Rows (cos, sin) of q'' + C q' + Lambda q - Q for columns (a, b); q' of
            // a cos + b sin is k b cos - k a sin.
            a[r * s + c] = -ck[e] - fa_a;
            a[(m + r) * s + c] = -kf * (blade.damping[e] - cd[e]) - fb_a;
            a[r * s + m + c] = kf * (blade.damping[e] - cd[e]) - fa_b;
            a[(m + r) * s + m + c] = -ck[e] - fb_b;
        }
    }
    for r in 0..m {
        let d = blade.lambda[r] - kf * kf;
        a[r * s + r] += d;
        a[(m + r) * s + m + r] += d;
    }
    a
}

impl ForceJacobian {
    /// The preconditioner for `n` azimuths: cached when `n` is the Jacobian's own.
    fn preconditioner(
        &self,
        blade: &ModalBlade,
        n: usize,
    ) -> Result<std::sync::Arc<Preconditioner>, DynamicsError> {
        if n != self.n_azimuth {
            return Preconditioner::new(blade, self, n).map(std::sync::Arc::new);
        }
        if let Some(p) = self.preconditioner.get() {
            return Ok(p.clone());
        }
        let p = std::sync::Arc::new(Preconditioner::new(blade, self, n)?);
        let _ = self.preconditioner.set(p.clone());
        Ok(p)
    }
}

/// Harmonics 0..=K whose coupling through the periodic aerodynamic Jacobian the
/// preconditioner keeps (higher harmonics see only its mean, where the structural k^2 and
/// Lambda terms dominate it). Measured on the SH-60 at mu = 0.3, quasi-steady, with the block
/// built column by column and Newton-GMRES steps throughout: K = 3, 6, 9, 11 took 30.0, 29.2, 31.5, 36.4 ms (fewer Newton
/// products against a larger LU).
pub const COUPLED_HARMONICS: usize = 6;

/// A chord step that leaves more than this fraction of the preconditioned residual hands the
/// rest of the solve to Newton-Krylov steps.
pub const CHORD_CONTRACTION: f64 = 0.5;

/// Fourier machinery on N points with harmonics 0..=H, H = N/2 - 1 (the Nyquist term is
/// dropped to keep the solution real), by real FFTs, one per mode and series.
struct Fourier {
    n: usize,
    h: usize,
    forward: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inverse: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl Fourier {
    fn new(n: usize) -> Self {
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
    fn analyze(&self, x: &[f64], m: usize) -> Vec<Vec<(f64, f64)>> {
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
    fn synthesize(&self, c: &[Vec<(f64, f64)>], m: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.n;
        let (mut x, mut xp, mut xpp) = (vec![0.0; n * m], vec![0.0; n * m], vec![0.0; n * m]);
        self.synthesize_into(c, m, &mut [(0, &mut x), (1, &mut xp), (2, &mut xpp)]);
        (x, xp, xpp)
    }

    /// The series alone (no derivatives).
    fn values(&self, c: &[Vec<(f64, f64)>], m: usize) -> Vec<f64> {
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

/// Force Jacobian about `q0`, `qp0` (N x M histories): each azimuth's block of the
/// quasi-steady loads by the chain rule through the section flow
/// ([`ModalBlade::load_jacobian`]). The quasi-steady loads at an azimuth depend only on the
/// state there, so this gives each azimuth's block; with the indicial option the blocks are the
/// quasi-steady ones (a preconditioner, not the exact Jacobian, which the Newton-Krylov
/// products supply).
pub fn force_jacobian(
    blade: &ModalBlade,
    op: &Operating,
    q0: &[f64],
    qp0: &[f64],
) -> ForceJacobian {
    let m = blade.modes;
    let n = q0.len() / m;
    let (stiffness_at, damping_at) = blade.load_jacobian(q0, qp0, op);
    // Coriolis forces G_jab q_a q'_b: d/dq_a = G_jab q'_b, d/dq'_b = G_jab q_a.
    let (mut coriolis_stiffness_at, mut coriolis_damping_at) = (Vec::new(), Vec::new());
    if blade.aero.kind == AeroKind::Unsteady {
        coriolis_stiffness_at = vec![0.0; n * m * m];
        coriolis_damping_at = vec![0.0; n * m * m];
        let g = |j: usize, a: usize, b: usize| blade.coriolis[(j * m + a) * m + b];
        for i in 0..n {
            let (q, qp) = (&q0[i * m..(i + 1) * m], &qp0[i * m..(i + 1) * m]);
            for j in 0..m {
                for a in 0..m {
                    let e = (i * m + j) * m + a;
                    coriolis_stiffness_at[e] = (0..m).map(|b| g(j, a, b) * qp[b]).sum();
                    coriolis_damping_at[e] = (0..m).map(|b| g(j, b, a) * q[b]).sum();
                }
            }
        }
    }
    ForceJacobian {
        stiffness: azimuth_mean(&stiffness_at, m * m),
        damping: azimuth_mean(&damping_at, m * m),
        n_azimuth: n,
        stiffness_at,
        damping_at,
        coriolis_stiffness_at,
        coriolis_damping_at,
        preconditioner: std::sync::OnceLock::new(),
    }
}

/// The linearized modal equations restricted to harmonics 0..=K (flat layout [a_0 | a_1 b_1
/// | ...], M each): q'' + C q' + Lambda q - A(psi) q - B(psi) q' for one harmonic of one mode
/// per column, in closed form from the harmonics of each entry of A and B (a product
/// cos p psi cos l psi is half of cos (p - l) psi plus half of cos (p + l) psi, and likewise),
/// which is exact for the collocation equations as long as 2 K stays below N / 2 (no
/// aliasing). With the indicial option the aerodynamic part (A, B less their Coriolis part)
/// is filtered at each output harmonic by [`deficiency_filter`].
fn coupled_block(blade: &ModalBlade, jac: &ForceJacobian, k_max: usize) -> Vec<f64> {
    type Harmonics = Vec<Vec<(f64, f64)>>;
    let m = blade.modes;
    let d = m * (2 * k_max + 1);
    let fourier = Fourier::new(jac.n_azimuth);
    // Harmonics [p][entry] of each entry's series (blocks are N x M^2 row-major).
    let harmonics = |at: &[f64]| fourier.analyze(at, m * m);
    let (hk, hd) = (harmonics(&jac.stiffness_at), harmonics(&jac.damping_at));
    let coriolis: Option<(Harmonics, Harmonics)> =
        (!jac.coriolis_stiffness_at.is_empty()).then(|| {
            (
                harmonics(&jac.coriolis_stiffness_at),
                harmonics(&jac.coriolis_damping_at),
            )
        });
    // Harmonic k (cos, sin) of entry e's series times cos l psi, or sin l psi.
    let product = |h: &Harmonics, e: usize, l: usize, sine: bool, k: usize| -> (f64, f64) {
        let c = |p: usize| h.get(p).map_or((0.0, 0.0), |hp| hp[e]);
        if k == 0 {
            let mean = match (sine, l) {
                (true, _) => 0.5 * c(l).1,
                (false, 0) => c(0).0,
                (false, _) => 0.5 * c(l).0,
            };
            return (mean, 0.0);
        }
        // The three products that land on harmonic k: p = k - l, k + l and l - k.
        let zero = (0.0, 0.0);
        let below = if k >= l { c(k - l) } else { zero };
        let above = c(k + l);
        let mirror = if l >= k { c(l - k) } else { zero };
        if sine {
            (
                0.5 * (above.1 + mirror.1 - below.1),
                0.5 * (below.0 - above.0 + mirror.0),
            )
        } else {
            (
                0.5 * (below.0 + above.0 + mirror.0),
                0.5 * (below.1 + above.1 - mirror.1),
            )
        }
    };
    // Generalized force A x + B x' of x = cos l psi (x' = -l sin l psi) or sin l psi
    // (x' = l cos l psi), at harmonic k.
    let force = |(hs, hdm): (&Harmonics, &Harmonics), e: usize, l: usize, sine: bool, k: usize| {
        let lf = l as f64;
        let (sa, sb) = product(hs, e, l, sine, k);
        let (da, db) = product(hdm, e, l, !sine, k);
        let sign = if sine { lf } else { -lf };
        (sa + sign * da, sb + sign * db)
    };
    let filters: Vec<(f64, f64)> = (0..=k_max).map(|k| deficiency_filter(blade, k)).collect();
    let mut out = vec![0.0; d * d];
    for col in 0..d {
        // Input: harmonic l, cosine or sine, of mode j.
        let (l, sine, j) = if col < m {
            (0, false, col)
        } else {
            let w = col - m;
            (w / (2 * m) + 1, w % (2 * m) >= m, w % m)
        };
        let lf = l as f64;
        for (k, &(fr, fi)) in filters.iter().enumerate() {
            for a in 0..m {
                let e = a * m + j;
                let total = force((&hk, &hd), e, l, sine, k);
                let cor = match &coriolis {
                    Some((cs, cd)) => force((cs, cd), e, l, sine, k),
                    None => total,
                };
                // The aerodynamic rest, filtered by C = fr + i fi: a cos + b sin is
                // Re[(a - i b) e^{i k psi}].
                let (aa, ab) = (total.0 - cor.0, total.1 - cor.1);
                let (mut ya, mut yb) = (-cor.0 - (fr * aa + fi * ab), -cor.1 - (fr * ab - fi * aa));
                if k == l {
                    // Structure: (Lambda - l^2) x on the input's own row, C x' across.
                    let diag = if a == j {
                        blade.lambda[j] - lf * lf
                    } else {
                        0.0
                    };
                    let damp = lf * blade.damping[e];
                    if sine {
                        ya += damp;
                        yb += diag;
                    } else {
                        ya += diag;
                        yb -= damp;
                    }
                }
                if k == 0 {
                    out[a * d + col] = ya;
                } else {
                    let lo = m * (2 * k - 1);
                    out[(lo + a) * d + col] = ya;
                    out[(lo + m + a) * d + col] = yb;
                }
            }
        }
    }
    out
}

/// The lift deficiency's frequency response C(k) = F + i G at harmonic `k` of the rotor
/// speed, for the preconditioner: the indicial coefficients' C at the reduced frequency of the
/// three-quarter-radius section (k c / (1.5 R)); (1, 0) without the indicial option.
fn deficiency_filter(blade: &ModalBlade, k: usize) -> (f64, f64) {
    if blade.aero.kind != AeroKind::Unsteady || k == 0 {
        return (1.0, 0.0);
    }
    let r75 = 0.75 * blade.radius_m;
    let chord = blade
        .stations
        .iter()
        .min_by(|a, b| (a.r_m - r75).abs().total_cmp(&(b.r_m - r75).abs()))
        .map_or(0.0, |s| s.chord_m);
    blade.aero.indicial.c_of_k(k as f64 * chord / (2.0 * r75))
}

/// One iterate of the harmonic balance: its residual (flat harmonics) and the histories and
/// loads it was evaluated from.
struct Iterate {
    r: Vec<f64>,
    q: Vec<f64>,
    qp: Vec<f64>,
    qpp: Vec<f64>,
    forces: Vec<AzimuthLoads>,
}

/// Solves for the periodic response of `blade` at `op`, from `start` when given.
pub fn solve(
    blade: &ModalBlade,
    op: &Operating,
    opts: &PeriodicOptions,
    start: Option<&PeriodicSolution>,
    jac: Option<&ForceJacobian>,
) -> Result<(PeriodicSolution, ForceJacobian), DynamicsError> {
    let m = blade.modes;
    let n = opts.n_azimuth;
    if n < 8 || !n.is_multiple_of(2) {
        return Err(DynamicsError::Model(format!(
            "n_azimuth must be even and at least 8, got {n}"
        )));
    }
    let fourier = Fourier::new(n);
    let (q, qp) = match start {
        Some(s) if s.n_azimuth == n && s.modes == m => (s.q.clone(), s.qp.clone()),
        _ => (vec![0.0; n * m], vec![0.0; n * m]),
    };
    let jac = match jac {
        Some(j) => j.clone(),
        None => force_jacobian(blade, op, &q, &qp),
    };
    let pre = jac.preconditioner(blade, n)?;

    // Harmonic coefficients as one flat vector: [a_0 | a_1 b_1 | ... | a_H b_H], M each.
    let h = fourier.h;
    let dim = m * (2 * h + 1);
    let to_flat = |c: &[Vec<(f64, f64)>]| -> Vec<f64> {
        let mut v = vec![0.0; dim];
        for (k, ck) in c.iter().enumerate() {
            for (j, &(a, b)) in ck.iter().enumerate() {
                if k == 0 {
                    v[j] = a;
                } else {
                    v[m * (2 * k - 1) + j] = a;
                    v[m * (2 * k) + j] = b;
                }
            }
        }
        v
    };
    let from_flat = |v: &[f64]| -> Vec<Vec<(f64, f64)>> {
        (0..=h)
            .map(|k| {
                (0..m)
                    .map(|j| {
                        if k == 0 {
                            (v[j], 0.0)
                        } else {
                            (v[m * (2 * k - 1) + j], v[m * (2 * k) + j])
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let precondition = |r: &[f64]| pre.apply(r);
    // Residual of the modal equations in harmonic space, with the histories and loads it was
    // built from (kept for the convergence measure and the solution).
    let residual_flat = |c: &[f64]| -> Option<Iterate> {
        let (q, qp, qpp) = fourier.synthesize(&from_flat(c), m);
        if q.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let forces = blade.forces_periodic(&q, &qp, op);
        let r = to_flat(&fourier.analyze(&modal_residual(blade, &q, &qp, &qpp, &forces), m));
        r.iter().all(|x| x.is_finite()).then_some(Iterate {
            r,
            q,
            qp,
            qpp,
            forces,
        })
    };
    let inf = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));

    let mut c = to_flat(&fourier.analyze(&q, m));
    let mut at = residual_flat(&c).ok_or(DynamicsError::NotConverged {
        iterations: 0,
        residual: f64::INFINITY,
    })?;
    let mut z = precondition(&at.r);
    let mut evaluations = 1;
    let mut newton = false;
    for it in 1..=opts.max_iterations {
        // Size of the chord step in the time domain (largest change of any modal coordinate
        // at any azimuth), relative to the largest modal coordinate: the convergence measure
        // (what a chord iteration would still change).
        let scale = inf(&at.q).max(1e-12);
        let change = inf(&fourier.values(&from_flat(&z), m)) / scale;
        if change < opts.tol {
            let res = residual_of(blade, &at.q, &at.qp, &at.qpp, &at.forces);
            return Ok((
                PeriodicSolution {
                    n_azimuth: n,
                    modes: m,
                    q: at.q,
                    qp: at.qp,
                    qpp: at.qpp,
                    iterations: evaluations,
                    residual: res,
                    forces: Some(at.forces),
                },
                jac,
            ));
        }
        // Chord step d = -P^-1 r while P (the periodic Jacobian of the quasi-steady loads,
        // factored once) contracts the residual well; otherwise a Newton step: solve
        // (P^-1 J) d = -P^-1 r by GMRES with J v from finite differences.
        let rhs: Vec<f64> = z.iter().map(|x| -x).collect();
        let d = if newton {
            let eps = 1e-7 * (1.0 + inf(&c));
            let matvec = |v: &[f64], evals: &mut usize| -> Option<Vec<f64>> {
                let nv = inf(v).max(1e-300);
                let cp: Vec<f64> = c.iter().zip(v).map(|(a, b)| a + eps * b / nv).collect();
                let rp = residual_flat(&cp)?.r;
                *evals += 1;
                let jv: Vec<f64> = rp
                    .iter()
                    .zip(&at.r)
                    .map(|(a, b)| (a - b) * nv / eps)
                    .collect();
                Some(precondition(&jv))
            };
            // Inexact Newton: 1e-3 relative (tighter forcing costs more GMRES iterations than
            // the Newton steps it saves, measured on the SH-60 at mu = 0.3).
            gmres(&rhs, 30, 1e-3, |v| matvec(v, &mut evaluations)).unwrap_or_else(|| rhs.clone())
        } else {
            rhs
        };
        // Backtracking on the preconditioned residual (a chord step gets one trial).
        let mut step = 1.0;
        let mut accepted = false;
        for _ in 0..if newton { 8 } else { 1 } {
            let ct: Vec<f64> = c.iter().zip(&d).map(|(a, b)| a + step * b).collect();
            if let Some(trial) = residual_flat(&ct) {
                evaluations += 1;
                let zt = precondition(&trial.r);
                if inf(&zt) < inf(&z) {
                    if !newton && inf(&zt) > CHORD_CONTRACTION * inf(&z) {
                        newton = true;
                    }
                    c = ct;
                    at = trial;
                    z = zt;
                    accepted = true;
                    break;
                }
            }
            step *= 0.5;
        }
        if !accepted {
            if !newton {
                newton = true;
                continue;
            }
            return Err(DynamicsError::NotConverged {
                iterations: it,
                residual: change,
            });
        }
    }
    Err(DynamicsError::NotConverged {
        iterations: opts.max_iterations,
        residual: inf(&z),
    })
}

/// Restarted-free GMRES(m) for A x = b with A given as a closure; x0 = 0. Returns None when
/// the operator fails (a non-finite state).
fn gmres(
    b: &[f64],
    max_iter: usize,
    rel_tol: f64,
    mut apply: impl FnMut(&[f64]) -> Option<Vec<f64>>,
) -> Option<Vec<f64>> {
    let n = b.len();
    let beta = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    if beta == 0.0 {
        return Some(vec![0.0; n]);
    }
    let mut v: Vec<Vec<f64>> = vec![b.iter().map(|x| x / beta).collect()];
    let mut hm = vec![vec![0.0; max_iter]; max_iter + 1];
    let (mut cs, mut sn) = (vec![0.0; max_iter], vec![0.0; max_iter]);
    let mut g = vec![0.0; max_iter + 1];
    g[0] = beta;
    let mut k_used = 0;
    for k in 0..max_iter {
        let mut w = apply(&v[k])?;
        for i in 0..=k {
            let hik: f64 = w.iter().zip(&v[i]).map(|(a, b)| a * b).sum();
            hm[i][k] = hik;
            w.iter_mut().zip(&v[i]).for_each(|(a, b)| *a -= hik * b);
        }
        let hn = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        hm[k + 1][k] = hn;
        for i in 0..k {
            let t = cs[i] * hm[i][k] + sn[i] * hm[i + 1][k];
            hm[i + 1][k] = -sn[i] * hm[i][k] + cs[i] * hm[i + 1][k];
            hm[i][k] = t;
        }
        let d = hm[k][k].hypot(hm[k + 1][k]);
        if d == 0.0 {
            k_used = k;
            break;
        }
        cs[k] = hm[k][k] / d;
        sn[k] = hm[k + 1][k] / d;
        hm[k][k] = d;
        hm[k + 1][k] = 0.0;
        g[k + 1] = -sn[k] * g[k];
        g[k] *= cs[k];
        k_used = k + 1;
        if g[k + 1].abs() <= rel_tol * beta || hn == 0.0 {
            break;
        }
        v.push(w.iter().map(|x| x / hn).collect());
    }
    // Back substitution for y, x = V y.
    let mut y = vec![0.0; k_used];
    for i in (0..k_used).rev() {
        let s: f64 = ((i + 1)..k_used).map(|j| hm[i][j] * y[j]).sum();
        y[i] = (g[i] - s) / hm[i][i];
    }
    let mut x = vec![0.0; n];
    for (i, yi) in y.iter().enumerate() {
        x.iter_mut().zip(&v[i]).for_each(|(a, b)| *a += yi * b);
    }
    Some(x)
}

/// Max-norm residual of q'' + C q' + Lambda q - Q, relative to max |Q| (and 1e-12).
pub fn residual(blade: &ModalBlade, op: &Operating, q: &[f64], qp: &[f64], qpp: &[f64]) -> f64 {
    residual_of(blade, q, qp, qpp, &blade.forces_periodic(q, qp, op))
}

/// [`residual`] with the loads `f` at the histories already evaluated.
fn residual_of(blade: &ModalBlade, q: &[f64], qp: &[f64], qpp: &[f64], f: &[AzimuthLoads]) -> f64 {
    let rmax = modal_residual(blade, q, qp, qpp, f)
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    let fmax = f
        .iter()
        .flat_map(|l| &l.q)
        .fold(1e-12f64, |a, b| a.max(b.abs()));
    rmax / fmax
}

/// q'' + C q' + Lambda q - Q at each azimuth (N x M row-major), with the loads `f` there.
fn modal_residual(
    blade: &ModalBlade,
    q: &[f64],
    qp: &[f64],
    qpp: &[f64],
    f: &[AzimuthLoads],
) -> Vec<f64> {
    let m = blade.modes;
    let mut r = vec![0.0; q.len()];
    for (i, fi) in f.iter().enumerate().take(q.len() / m) {
        for a in 0..m {
            let mut v = qpp[i * m + a] + blade.lambda[a] * q[i * m + a] - fi.q[a];
            for b in 0..m {
                v += blade.damping[a * m + b] * qp[i * m + b];
            }
            r[i * m + a] = v;
        }
    }
    r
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

    /// The coupled low-harmonic block of the preconditioner is the linearization of the
    /// collocation residual: against finite differences of the residual itself (quasi-steady
    /// loads, SH-60 at mu = 0.3 with its periodic response), on a vector of harmonics 0..=K.
    #[test]
    fn coupled_block_is_the_linearized_residual_on_low_harmonics() {
        use crate::aero::AeroOptions;
        use crate::aero::inflow::{InflowField, InflowKind};
        use crate::structure::modes::{ModeOptions, blade_modes};
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let op = Operating {
            mu: 0.3,
            theta0_rad: 10f64.to_radians(),
            theta1c_rad: (-0.3f64).to_radians(),
            theta1s_rad: (-6.6f64).to_radians(),
            inflow: InflowField::momentum(InflowKind::Linear, 0.0057, 0.3, 8f64.to_radians()),
        };
        let mut mo = ModeOptions::at(rotor.omega_rad_s).count(6);
        mo.beam.collective_rad = op.theta0_rad;
        let modes = blade_modes(&rotor.blades[0], &mo).unwrap();
        let blade = ModalBlade::new(
            &rotor.blades[0],
            &modes,
            rotor.radius_m,
            &rotor.airfoils,
            &AeroOptions::default(),
            &Default::default(),
            16,
        )
        .unwrap();
        let n = 48;
        let popts = PeriodicOptions {
            n_azimuth: n,
            ..PeriodicOptions::default()
        };
        let (sol, _) = solve(&blade, &op, &popts, None, None).unwrap();
        let jac = force_jacobian(&blade, &op, &sol.q, &sol.qp);
        let (m, k_max) = (blade.modes, 4);
        let d = m * (2 * k_max + 1);
        let block = coupled_block(&blade, &jac, k_max);
        let fourier = Fourier::new(n);
        // A vector on harmonics 0..=K, scaled to the response.
        let scale = sol.q.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let v: Vec<f64> = (0..d)
            .map(|i| ((i * 37 % 17) as f64 / 17.0 - 0.5) * scale)
            .collect();
        let coeffs = |flat: &[f64]| -> Vec<Vec<(f64, f64)>> {
            (0..=fourier.h)
                .map(|k| {
                    (0..m)
                        .map(|j| match k {
                            0 => (flat[j], 0.0),
                            k if k <= k_max => (flat[m * (2 * k - 1) + j], flat[m * (2 * k) + j]),
                            _ => (0.0, 0.0),
                        })
                        .collect()
                })
                .collect()
        };
        let residual = |q: &[f64], qp: &[f64], qpp: &[f64]| -> Vec<Vec<(f64, f64)>> {
            let f = blade.forces_periodic(q, qp, &op);
            fourier.analyze(&modal_residual(&blade, q, qp, qpp, &f), m)
        };
        let (dq, dqp, dqpp) = fourier.synthesize(&coeffs(&v), m);
        let eps = 1e-6;
        let shift = |x: &[f64], dx: &[f64]| -> Vec<f64> {
            x.iter().zip(dx).map(|(a, b)| a + eps * b).collect()
        };
        let r0 = residual(&sol.q, &sol.qp, &sol.qpp);
        let r1 = residual(
            &shift(&sol.q, &dq),
            &shift(&sol.qp, &dqp),
            &shift(&sol.qpp, &dqpp),
        );
        let mut worst = 0.0f64;
        let mut largest = 0.0f64;
        for row in 0..d {
            let (k, j, sine) = if row < m {
                (0, row, false)
            } else {
                let w = row - m;
                (w / (2 * m) + 1, w % m, w % (2 * m) >= m)
            };
            let pick = |r: &Vec<Vec<(f64, f64)>>| if sine { r[k][j].1 } else { r[k][j].0 };
            let fd = (pick(&r1) - pick(&r0)) / eps;
            let lin: f64 = (0..d).map(|c| block[row * d + c] * v[c]).sum();
            worst = worst.max((fd - lin).abs());
            largest = largest.max(fd.abs());
        }
        // Finite differences of 1e-6 on loads of O(1): agreement to about 1e-5 of the largest.
        assert!(worst < 1e-5 * largest, "worst {worst:e} of {largest:e}");
    }

    /// With a Jacobian constant in azimuth the coupled block has no coupling between
    /// harmonics, and its diagonal blocks are the mean harmonic blocks: the two constructions
    /// (column by column in the time domain, and in closed form) agree, the lift-deficiency
    /// filter of the indicial option included.
    #[test]
    fn coupled_and_harmonic_blocks_agree_for_a_constant_jacobian() {
        use crate::aero::{AeroKind, AeroOptions};
        use crate::structure::modes::{ModeOptions, blade_modes};
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let modes = blade_modes(
            &rotor.blades[0],
            &ModeOptions::at(rotor.omega_rad_s).count(4),
        )
        .unwrap();
        let aero = AeroOptions {
            kind: AeroKind::Unsteady,
            ..AeroOptions::default()
        };
        let blade = ModalBlade::new(
            &rotor.blades[0],
            &modes,
            rotor.radius_m,
            &rotor.airfoils,
            &aero,
            &Default::default(),
            16,
        )
        .unwrap();
        let (m, n, k_max) = (blade.modes, 24, 3);
        let fill = |seed: usize| -> Vec<f64> {
            (0..m * m)
                .map(|e| (((e + 3) * (seed + 7) * 31) % 23) as f64 / 23.0 - 0.5)
                .collect()
        };
        let rep = |v: &[f64]| -> Vec<f64> { (0..n).flat_map(|_| v.to_vec()).collect() };
        let (ks, ds, kc, dc) = (fill(1), fill(2), fill(3), fill(4));
        let jac = ForceJacobian {
            stiffness: ks.clone(),
            damping: ds.clone(),
            n_azimuth: n,
            stiffness_at: rep(&ks),
            damping_at: rep(&ds),
            coriolis_stiffness_at: rep(&kc),
            coriolis_damping_at: rep(&dc),
            preconditioner: std::sync::OnceLock::new(),
        };
        assert!(deficiency_filter(&blade, 2).1 < 0.0, "the filter lags");
        let d = m * (2 * k_max + 1);
        let block = coupled_block(&blade, &jac, k_max);
        let range = |k: usize| {
            if k == 0 {
                0..m
            } else {
                m * (2 * k - 1)..m * (2 * k + 1)
            }
        };
        for k in 0..=k_max {
            let h = harmonic_matrix(&blade, &jac, &coriolis_means(&jac), k);
            let size = range(k).len();
            for (i, row) in range(k).enumerate() {
                for (j, col) in range(k).enumerate() {
                    let (x, y) = (block[row * d + col], h[i * size + j]);
                    assert!((x - y).abs() < 1e-12 * (1.0 + y.abs()), "k {k}: {x} {y}");
                }
                for other in (0..=k_max).filter(|&o| o != k) {
                    for col in range(other) {
                        assert!(block[row * d + col].abs() < 1e-12, "k {k} from {other}");
                    }
                }
            }
        }
    }

    /// The chain-rule load Jacobian against differencing the whole blade in each modal
    /// coordinate and rate (the method it replaced, 2 M + 1 load evaluations): SH-60 at
    /// mu = 0.3 about its periodic response, with a tab (a section device) and free play in the
    /// pitch link (inside its band at some azimuths). Both are forward differences with
    /// relative steps near 1e-6 to 1e-7, so they agree to their truncation error: measured
    /// 2.3e-7 of the largest entry, held to 2e-6.
    #[test]
    fn chain_rule_load_jacobian_matches_differencing_the_whole_blade() {
        use crate::aero::AeroOptions;
        use crate::aero::inflow::{InflowField, InflowKind};
        use crate::structure::modes::{ModeOptions, blade_modes};
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let op = Operating {
            mu: 0.3,
            theta0_rad: 10f64.to_radians(),
            theta1c_rad: (-0.3f64).to_radians(),
            theta1s_rad: (-6.6f64).to_radians(),
            inflow: InflowField::momentum(InflowKind::Linear, 0.0057, 0.3, 8f64.to_radians()),
        };
        let mut mo = ModeOptions::at(rotor.omega_rad_s).count(6);
        mo.beam.collective_rad = op.theta0_rad;
        let tab: crate::fault::Fault = "tab:0.02in".parse().unwrap();
        let play: crate::fault::Fault = "freeplay:0.01in".parse().unwrap();
        let blade = play.apply(&rotor.blades[0], rotor.radius_m).unwrap();
        let modes = blade_modes(&blade, &mo).unwrap();
        let mb = ModalBlade::new(
            &blade,
            &modes,
            rotor.radius_m,
            &rotor.airfoils,
            &AeroOptions::default(),
            &tab.aero_increments(rotor.radius_m),
            16,
        )
        .unwrap();
        assert!(mb.root.freeplay_rad > 0.0 && mb.devices.len() == 1);
        let (sol, _) = solve(&mb, &op, &PeriodicOptions::default(), None, None).unwrap();
        let (m, n) = (mb.modes, sol.n_azimuth);
        let (ks, kd) = mb.load_jacobian(&sol.q, &sol.qp, &op);
        let base = mb.forces_periodic_quasi_steady(&sol.q, &sol.qp, &op);
        let scale = sol.q.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        let eps = 1e-6 * scale;
        let (mut worst, mut largest) = (0.0f64, 0.0f64);
        let mut inside = 0;
        for i in 0..n {
            let th = mb.root.pitch_link_rotation(&sol.q[i * m..(i + 1) * m]);
            inside += usize::from(th.abs() < mb.root.freeplay_rad - 1e-6);
        }
        for j in 0..m {
            for (target, which) in [(&ks, 0), (&kd, 1)] {
                let (mut q, mut qp) = (sol.q.clone(), sol.qp.clone());
                for i in 0..n {
                    if which == 0 {
                        q[i * m + j] += eps;
                    } else {
                        qp[i * m + j] += eps;
                    }
                }
                let f = mb.forces_periodic_quasi_steady(&q, &qp, &op);
                for i in 0..n {
                    // Skip azimuths at the edge of the free-play band, where a difference
                    // straddles the kink.
                    let th = mb.root.pitch_link_rotation(&sol.q[i * m..(i + 1) * m]);
                    if (th.abs() - mb.root.freeplay_rad).abs() < 1e-4 {
                        continue;
                    }
                    for r in 0..m {
                        let fd = (f[i].q[r] - base[i].q[r]) / eps;
                        let cr = target[(i * m + r) * m + j];
                        worst = worst.max((fd - cr).abs());
                        largest = largest.max(fd.abs());
                    }
                }
            }
        }
        assert!(inside > 0, "no azimuth inside the free-play band");
        assert!(worst < 2e-6 * largest, "worst {worst:.3e} of {largest:.3e}");
    }
}
