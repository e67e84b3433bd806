//! Fitting a few documented scale factors of a blade so that its rotating frequencies meet
//! published targets (the provenance of the SH-60 and S-76 presets).
//!
//! The model is the blade itself with multiplicative factors on mass, flap and lag bending
//! stiffness, torsional stiffness and the control-system (pitch-link) stiffness. The fit is
//! Levenberg-Marquardt on the logarithms of the factors (so they stay positive) with residuals
//! relative to each target frequency, and a finite-difference Jacobian.

use super::{BladeModes, ModeKind, ModeOptions, StructureError, blade_modes};
use crate::rotor::Blade;

/// Multiplicative factors applied to a blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Factors {
    pub mass: f64,
    pub ei_flap: f64,
    pub ei_lag: f64,
    pub gj: f64,
    pub pitch_link: f64,
    /// Extra factor on mass and polar inertia of the stations inboard of [`INBOARD_TO_R`].
    pub mass_inboard: f64,
}

/// Stations at or inboard of this fraction of the tip radius take `mass_inboard`.
pub const INBOARD_TO_R: f64 = 0.5;

impl Default for Factors {
    fn default() -> Self {
        Factors {
            mass: 1.0,
            ei_flap: 1.0,
            ei_lag: 1.0,
            gj: 1.0,
            pitch_link: 1.0,
            mass_inboard: 1.0,
        }
    }
}

/// Which factors a fit may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    Mass,
    EiFlap,
    EiLag,
    Gj,
    PitchLink,
    MassInboard,
}

impl Factors {
    fn get(&self, p: Param) -> f64 {
        match p {
            Param::Mass => self.mass,
            Param::EiFlap => self.ei_flap,
            Param::EiLag => self.ei_lag,
            Param::Gj => self.gj,
            Param::PitchLink => self.pitch_link,
            Param::MassInboard => self.mass_inboard,
        }
    }
    fn set(&mut self, p: Param, v: f64) {
        match p {
            Param::Mass => self.mass = v,
            Param::EiFlap => self.ei_flap = v,
            Param::EiLag => self.ei_lag = v,
            Param::Gj => self.gj = v,
            Param::PitchLink => self.pitch_link = v,
            Param::MassInboard => self.mass_inboard = v,
        }
    }

    /// The blade with these factors applied (mass factors also scale the polar inertia and
    /// the point masses).
    pub fn apply(&self, blade: &Blade) -> Blade {
        let mut b = blade.clone();
        let split = INBOARD_TO_R * blade.tip_m();
        for s in &mut b.sections {
            if s.r_m <= split {
                s.mass_kg_per_m *= self.mass_inboard;
                s.polar_inertia_kg_m *= self.mass_inboard;
            }
            s.mass_kg_per_m *= self.mass;
            s.polar_inertia_kg_m *= self.mass;
            s.ei_flap_n_m2 *= self.ei_flap;
            s.ei_lag_n_m2 *= self.ei_lag;
            s.gj_n_m2 *= self.gj;
        }
        for p in &mut b.point_masses {
            p.mass_kg *= self.mass;
        }
        b.root.pitch_link_stiffness_n_per_m *= self.pitch_link;
        b
    }
}

/// A target frequency: the `nth` (0-based) mode of a kind, in per rev.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub kind: ModeKind,
    pub nth: usize,
    pub per_rev: f64,
    /// Relative tolerance the preset promises; residuals are weighted by its inverse.
    pub tolerance: f64,
}

/// The per-rev frequency of the `nth` mode of `kind`, if present.
pub fn frequency_of(modes: &BladeModes, kind: ModeKind, nth: usize) -> Option<f64> {
    modes
        .modes
        .iter()
        .filter(|m| m.kind == kind)
        .nth(nth)
        .map(|m| m.omega_rad_s / modes.omega_rad_s)
}

/// Result of a fit.
#[derive(Clone, Debug)]
pub struct Fit {
    pub factors: Factors,
    /// Model frequency per target (per rev), NaN where the mode was not found.
    pub achieved: Vec<f64>,
    pub iterations: usize,
    /// Root-mean-square relative residual.
    /// Root-mean-square of the residuals in units of each target's tolerance.
    pub rms: f64,
}

fn residuals(
    blade: &Blade,
    f: &Factors,
    opts: &ModeOptions,
    targets: &[Target],
) -> Result<(Vec<f64>, Vec<f64>), StructureError> {
    let m = blade_modes(&f.apply(blade), opts)?;
    let achieved: Vec<f64> = targets
        .iter()
        .map(|t| frequency_of(&m, t.kind, t.nth).unwrap_or(f64::NAN))
        .collect();
    let r = targets
        .iter()
        .zip(&achieved)
        .map(|(t, a)| {
            if a.is_finite() {
                (a / t.per_rev - 1.0) / t.tolerance
            } else {
                1.0 / t.tolerance
            }
        })
        .collect();
    Ok((r, achieved))
}

/// Fits `params` (starting from `start`) to `targets`.
pub fn fit(
    blade: &Blade,
    start: Factors,
    params: &[Param],
    targets: &[Target],
    opts: &ModeOptions,
    max_iterations: usize,
) -> Result<Fit, StructureError> {
    let np = params.len();
    let mut f = start;
    let (mut r, _) = residuals(blade, &f, opts, targets)?;
    let cost = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let mut it = 0;
    while it < max_iterations {
        it += 1;
        // Jacobian by forward differences in log space.
        let h: f64 = 1e-4;
        let mut jac = vec![vec![0.0; np]; targets.len()];
        for (j, &p) in params.iter().enumerate() {
            let mut fp = f;
            fp.set(p, f.get(p) * h.exp());
            let (rp, _) = residuals(blade, &fp, opts, targets)?;
            for i in 0..targets.len() {
                jac[i][j] = (rp[i] - r[i]) / h;
            }
        }
        // Normal equations (J^T J + lambda diag) dx = -J^T r.
        let mut improved = false;
        for _ in 0..10 {
            let mut a = vec![0.0; np * np];
            let mut g = vec![0.0; np];
            for i in 0..targets.len() {
                for p in 0..np {
                    g[p] -= jac[i][p] * r[i];
                    for q in 0..np {
                        a[p * np + q] += jac[i][p] * jac[i][q];
                    }
                }
            }
            for p in 0..np {
                a[p * np + p] = a[p * np + p] * (1.0 + lambda) + 1e-12;
            }
            // A singular step (a target insensitive to every factor) raises the damping.
            let Some(lu) = crate::linalg::Lu::new(&a, np) else {
                lambda *= 10.0;
                continue;
            };
            let dx = lu.solve(&g);
            let mut trial = f;
            for (j, &p) in params.iter().enumerate() {
                trial.set(p, f.get(p) * dx[j].clamp(-0.5, 0.5).exp());
            }
            let (rt, _) = residuals(blade, &trial, opts, targets)?;
            let ct = cost(&rt);
            if ct < c {
                f = trial;
                r = rt;
                let gain = c - ct;
                c = ct;
                lambda = (lambda * 0.3).max(1e-9);
                improved = gain > 1e-14;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let (r, achieved) = residuals(blade, &f, opts, targets)?;
    Ok(Fit {
        factors: f,
        achieved,
        iterations: it,
        rms: (cost(&r) / targets.len() as f64).sqrt(),
    })
}

/// Seed 000 Table 3 (and Table 5's fifth flap and third lag): the SH-60 targets.
pub const SH60_TARGETS: [Target; 9] = [
    Target {
        kind: ModeKind::Lag,
        nth: 0,
        per_rev: 0.271,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 0,
        per_rev: 1.036,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 1,
        per_rev: 2.75,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Torsion,
        nth: 0,
        per_rev: 4.29,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Lag,
        nth: 1,
        per_rev: 4.51,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 2,
        per_rev: 5.08,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 3,
        per_rev: 7.84,
        tolerance: 0.03,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 4,
        per_rev: 11.61,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Lag,
        nth: 2,
        per_rev: 12.04,
        tolerance: 0.05,
    },
];

/// Seed 002 Table 1: the S-76 targets.
pub const S76_TARGETS: [Target; 6] = [
    Target {
        kind: ModeKind::Lag,
        nth: 0,
        per_rev: 0.24,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 0,
        per_rev: 1.03,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 1,
        per_rev: 2.7,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Lag,
        nth: 1,
        per_rev: 4.4,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Flap,
        nth: 2,
        per_rev: 4.6,
        tolerance: 0.05,
    },
    Target {
        kind: ModeKind::Torsion,
        nth: 0,
        per_rev: 5.7,
        tolerance: 0.05,
    },
];
