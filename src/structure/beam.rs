//! Rotating-beam finite elements: mesh, degrees of freedom and assembly of M, K and C.
//!
//! Each blade is an Euler-Bernoulli beam from its root (the innermost hinge, or the cantilever
//! root) to the tip, bending out of plane (flap w) and in plane (lag v, positive toward the
//! leading edge) and twisting (elastic torsion phi, positive nose up) about its elastic axis.
//! Axial extension is condensed into the centrifugal tension T(x) = Omega^2 (int_x^R m s ds +
//! sum of point masses outboard of x).
//!
//! The quadratic forms assembled here (per unit length, theta the local pitch = collective +
//! twist, c = cos theta, s = sin theta, e_g the chordwise CG offset, I_p the polar mass moment
//! about the elastic axis):
//!
//! ```text
//! 2U = (EI_f c^2 + EI_l s^2) w''^2 + (EI_f s^2 + EI_l c^2) v''^2 + 2 (EI_l - EI_f) s c v'' w''
//!      + GJ phi'^2 + T (w'^2 + v'^2) - m Omega^2 v^2
//!      + Omega^2 I_p cos(2 theta) phi^2                       (torsional propeller moment)
//!      + 2 m Omega^2 x e_g (c w' - s v') phi + 2 m Omega^2 e_g s v phi
//!                                    (centrifugal force acting at the offset mass centre)
//! 2T = m (w_dot^2 + v_dot^2) + 2 m e_g (c w_dot - s v_dot) phi_dot + I_p phi_dot^2
//! ```
//!
//! At the root: flap and lag hinge springs on the slopes at the hinges, and the control-system
//! torsion spring (pitch-link stiffness times horn arm squared) on phi_root + tan(delta3)
//! w'_hinge; the lag damper is a viscous term on the lag slope at the lag hinge (damping
//! matrix only).
//!
//! Coriolis (gyroscopic) coupling is not part of the rotating natural modes (it is added in the
//! response equations). Integration is 4-point Gauss on every sub-interval between property
//! stations, so piecewise-linear properties are integrated without error from the kinks.

use super::shape::{Hermite, Lagrange};
use crate::rotor::{Blade, RootKind};

/// Spanwise mesh of one blade: node radii from the beam root to the tip.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub nodes_m: Vec<f64>,
}

/// Default number of beam elements per blade.
pub const DEFAULT_ELEMENTS: usize = 20;

impl Mesh {
    /// `n` equal elements from the beam root to the tip, with a node added at the other hinge
    /// when flap and lag hinges differ.
    pub fn uniform(blade: &Blade, n: usize) -> Self {
        let (a, b) = (blade.root.beam_start_m(), blade.tip_m());
        let n = n.max(1);
        let mut nodes: Vec<f64> = (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
        for h in [blade.root.flap_hinge_m, blade.root.lag_hinge_m] {
            if nodes.iter().all(|&x| (x - h).abs() > 1e-9 * b) {
                nodes.push(h);
            }
        }
        nodes.sort_by(f64::total_cmp);
        Mesh { nodes_m: nodes }
    }

    pub fn elements(&self) -> usize {
        self.nodes_m.len() - 1
    }
}

/// The kind of a degree of freedom.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofKind {
    Flap,
    Lag,
    Torsion,
}

/// Global numbering of the full (unconstrained) degrees of freedom.
///
/// Node-interleaved, so that the matrices are banded (half-bandwidth 10): node i has
/// w = 6i, w' = 6i+1, v = 6i+2, v' = 6i+3, phi = 6i+4, and the torsion midpoint of element e
/// (between nodes e and e+1) is 6e+5.
#[derive(Clone, Debug)]
pub struct Dofs {
    pub n_nodes: usize,
    pub n_full: usize,
    /// Full index of each free dof (the order of the reduced matrices).
    pub free: Vec<usize>,
    /// Reduced index of each full dof, or None when constrained.
    pub reduced: Vec<Option<usize>>,
    pub kind: Vec<DofKind>,
}

impl Dofs {
    pub fn w(i: usize) -> usize {
        6 * i
    }
    pub fn wp(i: usize) -> usize {
        6 * i + 1
    }
    pub fn v(i: usize) -> usize {
        6 * i + 2
    }
    pub fn vp(i: usize) -> usize {
        6 * i + 3
    }
    /// Torsion node `j`: element ends at even j (node j/2), midpoints at odd j.
    pub fn phi(&self, j: usize) -> usize {
        6 * (j / 2) + if j.is_multiple_of(2) { 4 } else { 5 }
    }

    fn new(mesh: &Mesh, blade: &Blade) -> Self {
        let n_nodes = mesh.nodes_m.len();
        let n_full = 6 * n_nodes - 1;
        let tol = 1e-9 * blade.tip_m();
        let mut fixed = vec![false; n_full];
        let root = &blade.root;
        for (i, &x) in mesh.nodes_m.iter().enumerate() {
            match root.kind {
                RootKind::Articulated => {
                    // Inboard of a hinge the field is rigidly zero; at the hinge only the
                    // displacement is zero and the slope is free.
                    if x < root.flap_hinge_m - tol {
                        fixed[Self::w(i)] = true;
                        fixed[Self::wp(i)] = true;
                    } else if (x - root.flap_hinge_m).abs() <= tol {
                        fixed[Self::w(i)] = true;
                    }
                    if x < root.lag_hinge_m - tol {
                        fixed[Self::v(i)] = true;
                        fixed[Self::vp(i)] = true;
                    } else if (x - root.lag_hinge_m).abs() <= tol {
                        fixed[Self::v(i)] = true;
                    }
                }
                RootKind::Hingeless => {
                    if x <= root.beam_start_m() + tol {
                        for d in [Self::w(i), Self::wp(i), Self::v(i), Self::vp(i)] {
                            fixed[d] = true;
                        }
                    }
                }
            }
        }
        let mut kind = vec![DofKind::Torsion; n_full];
        for i in 0..n_nodes {
            kind[Self::w(i)] = DofKind::Flap;
            kind[Self::wp(i)] = DofKind::Flap;
            kind[Self::v(i)] = DofKind::Lag;
            kind[Self::vp(i)] = DofKind::Lag;
        }
        let mut reduced = vec![None; n_full];
        let mut free = Vec::new();
        for (d, &f) in fixed.iter().enumerate() {
            if !f {
                reduced[d] = Some(free.len());
                free.push(d);
            }
        }
        Dofs {
            n_nodes,
            n_full,
            free,
            reduced,
            kind,
        }
    }

    /// Full dof indices of element `e`: w (4), v (4), phi (3).
    pub fn element(&self, e: usize) -> [usize; 11] {
        let (a, b) = (e, e + 1);
        [
            Self::w(a),
            Self::wp(a),
            Self::w(b),
            Self::wp(b),
            Self::v(a),
            Self::vp(a),
            Self::v(b),
            Self::vp(b),
            self.phi(2 * e),
            self.phi(2 * e + 1),
            self.phi(2 * e + 2),
        ]
    }

    /// Number of free dofs.
    pub fn len(&self) -> usize {
        self.free.len()
    }

    pub fn is_empty(&self) -> bool {
        self.free.is_empty()
    }
}

/// Centrifugal tension of one blade, exact for piecewise-linear mass and point masses.
pub struct Tension<'a> {
    blade: &'a Blade,
    /// Station radii and int_{r_k}^{tip} m s ds (distributed part only).
    stations: Vec<(f64, f64)>,
    omega2: f64,
}

impl<'a> Tension<'a> {
    pub fn new(blade: &'a Blade, omega: f64) -> Self {
        let s = &blade.sections;
        let mut acc = vec![(s[s.len() - 1].r_m, 0.0)];
        for k in (0..s.len() - 1).rev() {
            let (a, b) = (s[k].r_m, s[k + 1].r_m);
            let seg = crate::rotor::gauss_integrate(a, b, |r| blade.at(r).mass_kg_per_m * r);
            let prev = acc[acc.len() - 1].1;
            acc.push((a, prev + seg));
        }
        acc.reverse();
        Tension {
            blade,
            stations: acc,
            omega2: omega * omega,
        }
    }

    /// T(x), N.
    pub fn at(&self, x: f64) -> f64 {
        let st = &self.stations;
        let k = match st.binary_search_by(|p| p.0.total_cmp(&x)) {
            Ok(k) => k,
            Err(k) => k,
        };
        let distributed = if k >= st.len() {
            0.0
        } else {
            let (rk, ck) = st[k];
            ck + if rk > x {
                crate::rotor::gauss_integrate(x, rk, |r| self.blade.at(r).mass_kg_per_m * r)
            } else {
                0.0
            }
        };
        let points: f64 = self
            .blade
            .point_masses
            .iter()
            .filter(|p| p.r_m > x)
            .map(|p| p.mass_kg * p.r_m)
            .sum();
        self.omega2 * (distributed + points)
    }
}

/// Assembled structural matrices of one blade in its reduced (free) dofs, dense row-major.
///
/// The stiffness is linear in Omega^2: K(Omega) = `stiffness_structural` + Omega^2
/// `stiffness_rotational` (bending, torsion and root springs; centrifugal tension, in-plane
/// softening, propeller moment and CG-offset terms), so a fan plot assembles once.
#[derive(Clone, Debug)]
pub struct BeamMatrices {
    pub mesh: Mesh,
    pub dofs: Dofs,
    pub mass: Vec<f64>,
    /// K at the assembly's rotor speed.
    pub stiffness: Vec<f64>,
    pub stiffness_structural: Vec<f64>,
    /// Per unit Omega^2, (rad/s)^-2.
    pub stiffness_rotational: Vec<f64>,
    /// Viscous damping from the lag damper.
    pub damping: Vec<f64>,
    /// Rotor speed of `stiffness`, rad/s.
    pub omega_rad_s: f64,
    /// Collective at which the bending stiffness was rotated, rad.
    pub collective_rad: f64,
}

impl BeamMatrices {
    pub fn n(&self) -> usize {
        self.dofs.len()
    }

    /// K at another rotor speed.
    pub fn stiffness_at(&self, omega_rad_s: f64) -> Vec<f64> {
        let w2 = omega_rad_s * omega_rad_s;
        self.stiffness_structural
            .iter()
            .zip(&self.stiffness_rotational)
            .map(|(a, b)| a + w2 * b)
            .collect()
    }
}

/// Options that shape the structural model (not the blade itself).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamOptions {
    pub elements: usize,
    /// Rotor speed, rad/s.
    pub omega_rad_s: f64,
    /// Collective pitch at which the bending stiffnesses are rotated, rad.
    pub collective_rad: f64,
}

/// Local contributions at one point with integration weight `wq`.
struct PointTerms {
    m: f64,
    eg: f64,
    ip: f64,
    eif: f64,
    eil: f64,
    gj: f64,
    tension: f64,
    theta: f64,
    x: f64,
}

/// Assembles M, K and C for a blade.
pub fn assemble(blade: &Blade, opts: &BeamOptions) -> BeamMatrices {
    let mesh = Mesh::uniform(blade, opts.elements);
    let dofs = Dofs::new(&mesh, blade);
    let nf = dofs.n_full;
    let mut mf = vec![0.0; nf * nf];
    let mut kf = vec![0.0; nf * nf];
    let mut kr = vec![0.0; nf * nf];
    let mut cf = vec![0.0; nf * nf];
    // Rotational terms per unit Omega^2.
    let tension = Tension::new(blade, 1.0);

    for e in 0..mesh.elements() {
        let (xa, xb) = (mesh.nodes_m[e], mesh.nodes_m[e + 1]);
        let h = xb - xa;
        let idx = dofs.element(e);
        let mut me = [[0.0; 11]; 11];
        let mut ke = [[0.0; 11]; 11];
        let mut kre = [[0.0; 11]; 11];
        // Quadrature between property stations (exact for piecewise-linear properties).
        for (x, wq) in blade.quadrature(xa, xb) {
            let s = blade.at(x);
            let pt = PointTerms {
                m: s.mass_kg_per_m,
                eg: s.cg_offset_m,
                ip: s.polar_inertia_kg_m,
                eif: s.ei_flap_n_m2,
                eil: s.ei_lag_n_m2,
                gj: s.gj_n_m2,
                tension: tension.at(x),
                theta: opts.collective_rad + s.twist_rad,
                x,
            };
            add_point(&mut me, &mut ke, &mut kre, (x - xa) / h, h, &pt, wq);
        }
        // Point masses inside this element (a mass on a node goes to the element on its left,
        // or the first element).
        for p in &blade.point_masses {
            let inside = (p.r_m > xa && p.r_m <= xb) || (e == 0 && p.r_m <= xa);
            if inside {
                let s = blade.at(p.r_m);
                let pt = PointTerms {
                    m: p.mass_kg,
                    eg: p.cg_offset_m,
                    ip: p.mass_kg * p.cg_offset_m * p.cg_offset_m,
                    eif: 0.0,
                    eil: 0.0,
                    gj: 0.0,
                    tension: 0.0,
                    theta: opts.collective_rad + s.twist_rad,
                    x: p.r_m,
                };
                add_point(&mut me, &mut ke, &mut kre, (p.r_m - xa) / h, h, &pt, 1.0);
            }
        }
        for a in 0..11 {
            for b in 0..11 {
                mf[idx[a] * nf + idx[b]] += me[a][b];
                kf[idx[a] * nf + idx[b]] += ke[a][b];
                kr[idx[a] * nf + idx[b]] += kre[a][b];
            }
        }
    }

    // Root hardware.
    let root = &blade.root;
    let node_at = |r: f64| {
        mesh.nodes_m
            .iter()
            .position(|&x| (x - r).abs() <= 1e-9 * blade.tip_m())
            .unwrap_or(0)
    };
    if root.kind == RootKind::Articulated {
        let (nf_h, nl_h) = (node_at(root.flap_hinge_m), node_at(root.lag_hinge_m));
        kf[Dofs::wp(nf_h) * nf + Dofs::wp(nf_h)] += root.flap_spring_n_m_per_rad;
        kf[Dofs::vp(nl_h) * nf + Dofs::vp(nl_h)] += root.lag_spring_n_m_per_rad;
        cf[Dofs::vp(nl_h) * nf + Dofs::vp(nl_h)] += root.lag_damper_n_m_s_per_rad();
        // Control system spring on phi_root + tan(delta3) * flap slope at the hinge.
        let k = root.control_torsion_stiffness_n_m_per_rad();
        let t = root.delta3_rad.tan();
        let (p0, wh) = (dofs.phi(0), Dofs::wp(nf_h));
        kf[p0 * nf + p0] += k;
        kf[p0 * nf + wh] += k * t;
        kf[wh * nf + p0] += k * t;
        kf[wh * nf + wh] += k * t * t;
    } else {
        let p0 = dofs.phi(0);
        kf[p0 * nf + p0] += root.control_torsion_stiffness_n_m_per_rad();
    }

    let n = dofs.len();
    let reduce = |full: &[f64]| {
        let mut out = vec![0.0; n * n];
        for (i, &fi) in dofs.free.iter().enumerate() {
            for (j, &fj) in dofs.free.iter().enumerate() {
                out[i * n + j] = full[fi * nf + fj];
            }
        }
        out
    };
    let stiffness_structural = reduce(&kf);
    let stiffness_rotational = reduce(&kr);
    let w2 = opts.omega_rad_s * opts.omega_rad_s;
    let stiffness = stiffness_structural
        .iter()
        .zip(&stiffness_rotational)
        .map(|(a, b)| a + w2 * b)
        .collect();
    BeamMatrices {
        mass: reduce(&mf),
        stiffness,
        stiffness_structural,
        stiffness_rotational,
        damping: reduce(&cf),
        mesh,
        dofs,
        omega_rad_s: opts.omega_rad_s,
        collective_rad: opts.collective_rad,
    }
}

/// Adds the integrand at local coordinate `xi` with weight `wq` to the element matrices: mass
/// `me`, structural stiffness `ke` and rotational stiffness per unit Omega^2 `kre` (with
/// `p.tension` the tension per unit Omega^2).
fn add_point(
    me: &mut [[f64; 11]; 11],
    ke: &mut [[f64; 11]; 11],
    kre: &mut [[f64; 11]; 11],
    xi: f64,
    h: f64,
    p: &PointTerms,
    wq: f64,
) {
    let hb = Hermite::at(xi, h);
    let lt = Lagrange::at(xi, h);
    let (c, s) = (p.theta.cos(), p.theta.sin());
    let eiww = p.eif * c * c + p.eil * s * s;
    let eivv = p.eif * s * s + p.eil * c * c;
    let eivw = (p.eil - p.eif) * s * c;
    // Local indices: w 0..4, v 4..8, phi 8..11.
    for a in 0..4 {
        for b in 0..4 {
            let nn = hb.n[a] * hb.n[b];
            let d1 = hb.d1[a] * hb.d1[b];
            let d2 = hb.d2[a] * hb.d2[b];
            me[a][b] += wq * p.m * nn;
            me[4 + a][4 + b] += wq * p.m * nn;
            ke[a][b] += wq * eiww * d2;
            ke[4 + a][4 + b] += wq * eivv * d2;
            kre[a][b] += wq * p.tension * d1;
            kre[4 + a][4 + b] += wq * (p.tension * d1 - p.m * nn);
            ke[a][4 + b] += wq * eivw * d2;
            ke[4 + b][a] += wq * eivw * d2;
        }
        for b in 0..3 {
            let mw = wq * p.m * p.eg * c * hb.n[a] * lt.n[b];
            let mv = -wq * p.m * p.eg * s * hb.n[a] * lt.n[b];
            me[a][8 + b] += mw;
            me[8 + b][a] += mw;
            me[4 + a][8 + b] += mv;
            me[8 + b][4 + a] += mv;
            let kw = wq * p.m * p.x * p.eg * c * hb.d1[a] * lt.n[b];
            let kv = wq * p.m * p.eg * (s * hb.n[a] * lt.n[b] - p.x * s * hb.d1[a] * lt.n[b]);
            kre[a][8 + b] += kw;
            kre[8 + b][a] += kw;
            kre[4 + a][8 + b] += kv;
            kre[8 + b][4 + a] += kv;
        }
    }
    let prop = p.ip * (2.0 * p.theta).cos();
    for a in 0..3 {
        for b in 0..3 {
            let nn = lt.n[a] * lt.n[b];
            me[8 + a][8 + b] += wq * p.ip * nn;
            ke[8 + a][8 + b] += wq * p.gj * lt.d1[a] * lt.d1[b];
            kre[8 + a][8 + b] += wq * prop * nn;
        }
    }
}
