//! Rotating natural modes: K phi = omega^2 M phi, the lowest ones by [`super::lanczos`]
//! (shift-invert Lanczos, with the dense Cholesky reduction as its fallback). The modes come out
//! M-orthonormal (phi_i^T M phi_j = delta_ij) with eigenvalues ascending. Each mode is labelled
//! flap, lag or torsion by the largest share of its kinetic energy in the w, v and phi dofs.

use super::StructureError;
use super::beam::{BeamMatrices, BeamOptions, DofKind, assemble};
use crate::rotor::Blade;

/// What a mode mostly is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    Flap,
    Lag,
    Torsion,
}

impl ModeKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ModeKind::Flap => "flap",
            ModeKind::Lag => "lag",
            ModeKind::Torsion => "torsion",
        }
    }
}

/// Kinetic-energy fractions of a mode (cross terms from CG offset are not attributed).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct EnergyShare {
    pub flap: f64,
    pub lag: f64,
    pub torsion: f64,
}

/// One rotating natural mode.
#[derive(Clone, Debug)]
pub struct Mode {
    pub kind: ModeKind,
    pub omega_rad_s: f64,
    pub energy: EnergyShare,
    /// Shape in the reduced (free) dofs, M-orthonormal.
    pub shape: Vec<f64>,
}

impl Mode {
    pub fn hz(&self) -> f64 {
        self.omega_rad_s / (2.0 * std::f64::consts::PI)
    }
}

/// Modes of one blade at one rotor speed.
#[derive(Clone, Debug)]
pub struct BladeModes {
    pub omega_rad_s: f64,
    pub matrices: BeamMatrices,
    pub modes: Vec<Mode>,
}

impl BladeModes {
    /// Frequency of mode i per rev.
    pub fn per_rev(&self, i: usize) -> f64 {
        self.modes[i].omega_rad_s / self.omega_rad_s
    }
}

/// Options for a modal solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeOptions {
    pub beam: BeamOptions,
    /// How many modes to keep (lowest first).
    pub count: usize,
}

/// Default number of modes reported (seed 000 Table 5 lists nine).
pub const DEFAULT_MODE_COUNT: usize = 9;

impl ModeOptions {
    /// Default mesh, zero collective, [`DEFAULT_MODE_COUNT`] modes at `omega_rad_s`.
    pub fn at(omega_rad_s: f64) -> Self {
        ModeOptions {
            beam: BeamOptions {
                elements: super::DEFAULT_ELEMENTS,
                omega_rad_s,
                collective_rad: 0.0,
            },
            count: DEFAULT_MODE_COUNT,
        }
    }
    /// With `n` beam elements.
    pub fn elements(mut self, n: usize) -> Self {
        self.beam.elements = n;
        self
    }
    /// Keeping the lowest `n` modes.
    pub fn count(mut self, n: usize) -> Self {
        self.count = n;
        self
    }
}

/// Assembles and solves the rotating natural modes of `blade`.
pub fn blade_modes(blade: &Blade, opts: &ModeOptions) -> Result<BladeModes, StructureError> {
    modes_of(assemble(blade, &opts.beam), opts.count)
}

/// The lowest `count` modes of assembled matrices (at their own rotor speed).
pub fn modes_of(matrices: BeamMatrices, count: usize) -> Result<BladeModes, StructureError> {
    let n = matrices.n();
    let count = count.min(n);
    let (values, shapes) =
        super::lanczos::lowest_eigenpairs(&matrices.stiffness, &matrices.mass, n, count)?;
    let mut modes = Vec::with_capacity(count);
    for j in 0..count {
        let shape: Vec<f64> = (0..n).map(|i| shapes[(i, j)]).collect();
        let energy = energy_share(&matrices, &shape);
        let kind = if energy.torsion >= energy.flap && energy.torsion >= energy.lag {
            ModeKind::Torsion
        } else if energy.lag >= energy.flap {
            ModeKind::Lag
        } else {
            ModeKind::Flap
        };
        modes.push(Mode {
            kind,
            omega_rad_s: values[j].max(0.0).sqrt(),
            energy,
            shape,
        });
    }
    Ok(BladeModes {
        omega_rad_s: matrices.omega_rad_s,
        matrices,
        modes,
    })
}

fn energy_share(m: &BeamMatrices, shape: &[f64]) -> EnergyShare {
    let n = m.n();
    let (mut f, mut l, mut t) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let ki = m.dofs.kind[m.dofs.free[i]];
        for j in 0..n {
            if m.dofs.kind[m.dofs.free[j]] != ki {
                continue;
            }
            let e = shape[i] * m.mass[i * n + j] * shape[j];
            match ki {
                DofKind::Flap => f += e,
                DofKind::Lag => l += e,
                DofKind::Torsion => t += e,
            }
        }
    }
    let s = (f + l + t).max(f64::MIN_POSITIVE);
    EnergyShare {
        flap: f / s,
        lag: l / s,
        torsion: t / s,
    }
}

/// One curve of a fan plot: a mode followed across rotor speeds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FanCurve {
    /// Kind at the nominal speed.
    pub kind: ModeKind,
    /// (rotor speed / nominal, frequency / nominal rotor speed) pairs.
    pub points: Vec<(f64, f64)>,
}

/// Frequencies of the lowest `opts.count` modes over `speeds` (fractions of `nominal_rad_s`),
/// each followed by the modal assurance criterion between neighbouring speeds so that curves
/// that cross are not swapped.
pub fn fan_plot(
    blade: &Blade,
    nominal_rad_s: f64,
    speeds: &[f64],
    opts: &ModeOptions,
) -> Result<Vec<FanCurve>, StructureError> {
    // Solve a few extra modes so that a curve leaving the window can still be matched.
    let extra = ModeOptions {
        count: opts.count + 4,
        ..*opts
    };
    // K is linear in Omega^2: assemble once, re-solve per speed.
    let base = assemble(blade, &extra.beam);
    let mut solved = Vec::with_capacity(speeds.len());
    for &s in speeds {
        let mut m = base.clone();
        m.omega_rad_s = s * nominal_rad_s;
        m.stiffness = base.stiffness_at(m.omega_rad_s);
        solved.push(modes_of(m, extra.count)?);
    }
    // Anchor curves at the speed closest to nominal.
    let anchor = speeds
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - 1.0).abs().total_cmp(&(b.1 - 1.0).abs()))
        .map_or(0, |(i, _)| i);
    let count = opts.count.min(solved[anchor].modes.len());
    let mut track: Vec<Vec<usize>> = vec![vec![0; count]; speeds.len()];
    track[anchor] = (0..count).collect();
    let mac = |a: &BladeModes, i: usize, b: &BladeModes, j: usize| {
        // Both sets share the mesh, so plain (unweighted) MAC on shapes is adequate.
        let (x, y) = (&a.modes[i].shape, &b.modes[j].shape);
        let d: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
        let nx: f64 = x.iter().map(|p| p * p).sum();
        let ny: f64 = y.iter().map(|q| q * q).sum();
        d * d / (nx * ny)
    };
    let assign = |from: usize, to: usize, track: &mut Vec<Vec<usize>>| {
        let mut used = vec![false; solved[to].modes.len()];
        for c in 0..count {
            let i = track[from][c];
            let best = (0..solved[to].modes.len())
                .filter(|&j| !used[j])
                .max_by(|&p, &q| {
                    mac(&solved[from], i, &solved[to], p).total_cmp(&mac(
                        &solved[from],
                        i,
                        &solved[to],
                        q,
                    ))
                })
                .unwrap_or(i);
            used[best] = true;
            track[to][c] = best;
        }
    };
    for s in (anchor + 1)..speeds.len() {
        assign(s - 1, s, &mut track);
    }
    for s in (0..anchor).rev() {
        assign(s + 1, s, &mut track);
    }
    Ok((0..count)
        .map(|c| FanCurve {
            kind: solved[anchor].modes[c].kind,
            points: speeds
                .iter()
                .enumerate()
                .map(|(s, &x)| (x, solved[s].modes[track[s][c]].omega_rad_s / nominal_rad_s))
                .collect(),
        })
        .collect())
}

/// Values of a mode shape at one radius: displacements and slopes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShapeAt {
    pub w: f64,
    pub wp: f64,
    pub v: f64,
    pub vp: f64,
    pub phi: f64,
    pub phip: f64,
}

impl BladeModes {
    /// Mode `j` evaluated at radius `r` (m) through the element shape functions.
    pub fn shape_at(&self, j: usize, r: f64) -> ShapeAt {
        let mats = &self.matrices;
        let nodes = &mats.mesh.nodes_m;
        let e = match nodes.binary_search_by(|x| x.total_cmp(&r)) {
            Ok(i) => i.min(nodes.len() - 2),
            Err(0) => 0,
            Err(i) => (i - 1).min(nodes.len() - 2),
        };
        let (xa, xb) = (nodes[e], nodes[e + 1]);
        let h = xb - xa;
        let xi = ((r - xa) / h).clamp(0.0, 1.0);
        let hb = super::shape::Hermite::at(xi, h);
        let lt = super::shape::Lagrange::at(xi, h);
        let idx = mats.dofs.element(e);
        let shape = &self.modes[j].shape;
        let q = |d: usize| mats.dofs.reduced[d].map_or(0.0, |i| shape[i]);
        let mut s = ShapeAt::default();
        for a in 0..4 {
            s.w += hb.n[a] * q(idx[a]);
            s.wp += hb.d1[a] * q(idx[a]);
            s.v += hb.n[a] * q(idx[4 + a]);
            s.vp += hb.d1[a] * q(idx[4 + a]);
        }
        for a in 0..3 {
            s.phi += lt.n[a] * q(idx[8 + a]);
            s.phip += lt.d1[a] * q(idx[8 + a]);
        }
        s
    }
}
