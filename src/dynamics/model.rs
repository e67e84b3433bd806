//! One blade reduced to its rotating modes, with everything the response and the loads need
//! precomputed: modal frequencies and damping, mode shapes at the aerodynamic stations, the
//! pitch-dependent centrifugal loads and the Coriolis tensor as modal integrals, and the
//! coefficients that recover root shears by force summation.
//!
//! Equations (nondimensional time psi = Omega t, ' = d/dpsi, modes M-orthonormal):
//! q'' + C q' + Lambda q = Q(q, q', psi) / Omega^2 with Lambda = diag(omega_j^2 / Omega^2),
//! C = Phi^T C_damper Phi / Omega and
//! Q_j = int (f_z W_j + f_t V_j + m_ea Phi_j) dx (aerodynamics)
//!     + int [m Omega^2 e_g cos(th) V_j - 0.5 Omega^2 I_p sin(2 th) Phi_j
//!            - m Omega^2 x e_g (sin(th) W'_j + cos(th) V'_j) - m Omega^2 x beta_p W_j] dx
//!     + Omega^2 (G_jab q_a q'_b - G_ajb q'_a q_b)   (sums over a, b)
//! where th = control pitch + twist and G_jab = 2 int m V_j int_e^x (W'_a W'_b + V'_a V'_b) ds dx.
//! The first gyroscopic term is the in-plane Coriolis force of the radial foreshortening
//! velocity (flapping and lagging shorten the blade), the nonlinear structural term that matters
//! most for lag response; the second is its counterpart, the radial Coriolis force 2 m Omega
//! v_dot of the in-plane velocity working through the foreshortening (for a rigid articulated
//! blade, the -2 Omega beta zeta_dot of the flap equation against the +2 Omega beta beta_dot of
//! the lag equation). The pair does no work (sum_j q'_j Q_j = 0). Other moderate-deflection
//! terms are not modelled.

use super::DynamicsError;
use crate::aero::device::{DeviceInput, SectionDevice};
use crate::aero::dynamic_stall::{LbStatic, LeishmanBeddoes, Revolution, periodic_increments};
use crate::aero::inflow::{Inflow, InflowField};
use crate::aero::{
    AeroIncrements, AeroKind, AeroOptions, Airfoil, SectionFlow, SectionIncrement, TipLoss,
    cl_quasi_steady, section_loads,
};
use crate::rotor::Blade;
use crate::structure::modes::{BladeModes, ShapeAt};

/// Fine steps per harmonic-balance sample for the indicial recursion (and the marching
/// reference's substeps).
pub const UNSTEADY_SUBSTEPS: usize = 4;

/// Fine steps per harmonic-balance sample for the dynamic-stall option's states (its lags are
/// discretized exactly for a piecewise-linear input, so it needs a finer grid less than the
/// indicial recursion's trigonometric interpolation does): against 4, the SH-60 with the
/// SC1095 table at 150 kt and 19,000 lb (stalled) trims 0.002 deg of collective and 0.004 deg
/// of longitudinal cyclic away, at 70 % of the cost.
pub const DYNAMIC_STALL_SUBSTEPS: usize = 2;

/// Revolutions the dynamic-stall states are marched after a quarter revolution of warm-up,
/// always (`periodic_increments`): a count that depends on the inputs would put steps in the
/// loads where it changes, which the Newton solvers' difference quotients see.
pub const DYNAMIC_STALL_REVOLUTIONS: usize = 2;

/// What the dynamic-stall option adds to the indicial option's lift, drag and moment
/// coefficients at one periodic history, per sample and station (sample-major), from
/// [`ModalBlade::stall_correction`]; held fixed by [`ModalBlade::forces_periodic_held`].
#[derive(Clone, Debug, PartialEq)]
pub struct StallCorrection(Vec<[f64; 3]>);

/// Linear interpolation of a periodic series onto a grid `sub` times finer.
fn linear_upsample(x: &[f64], sub: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = Vec::with_capacity(n * sub);
    for i in 0..n {
        let (a, b) = (x[i], x[if i + 1 == n { 0 } else { i + 1 }]);
        out.extend((0..sub).map(|s| a + (s as f64 / sub as f64) * (b - a)));
    }
    out
}

/// Mode shapes of all modes at one radius.
#[derive(Clone, Debug)]
pub struct StationShapes {
    pub r_m: f64,
    pub shapes: Vec<ShapeAt>,
}

/// An aerodynamic station: radius, quadrature weight (m) and section data.
#[derive(Clone, Debug)]
pub struct AeroStation {
    pub r_m: f64,
    pub weight_m: f64,
    pub chord_m: f64,
    pub twist_rad: f64,
    pub ac_offset_m: f64,
    pub airfoil: usize,
    /// The blade's devices that cover this station (indices into [`ModalBlade::devices`]).
    pub devices: Vec<usize>,
    pub shapes: Vec<ShapeAt>,
}

/// The operating point a blade sees.
#[derive(Clone, Debug, PartialEq)]
pub struct Operating {
    /// In-plane advance ratio (air moving aft in the shaft plane).
    pub mu: f64,
    pub theta0_rad: f64,
    pub theta1c_rad: f64,
    pub theta1s_rad: f64,
    pub inflow: InflowField,
    /// The hub's motion in this blade's azimuth (two-way coupling with the airframe); `None`:
    /// a hub that stands still.
    pub hub: Option<std::sync::Arc<super::base::BaseMotion>>,
}

impl Operating {
    /// Disk-average total inflow ratio ([`crate::aero::inflow::Inflow::mean`]).
    pub fn inflow_mean(&self) -> f64 {
        self.inflow.mean()
    }

    /// Control pitch (without twist and fault offset) and its psi-derivative at psi.
    pub fn pitch(&self, psi: f64) -> (f64, f64) {
        self.pitch_at(&Azimuth::new(psi))
    }

    /// [`Self::pitch`] at an azimuth whose sine and cosine are known.
    pub fn pitch_at(&self, az: &Azimuth) -> (f64, f64) {
        let (c, s) = (az.cos, az.sin);
        (
            self.theta0_rad + self.theta1c_rad * c + self.theta1s_rad * s,
            -self.theta1c_rad * s + self.theta1s_rad * c,
        )
    }
}

/// An azimuth with its sine and cosine (evaluated once per sample and kept).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Azimuth {
    pub psi: f64,
    pub sin: f64,
    pub cos: f64,
}

impl Azimuth {
    pub fn new(psi: f64) -> Self {
        Azimuth {
            psi,
            sin: psi.sin(),
            cos: psi.cos(),
        }
    }

    /// The N samples psi_k = 2 pi k / N of a revolution.
    pub fn grid(n: usize) -> Vec<Azimuth> {
        (0..n)
            .map(|k| Azimuth::new(2.0 * std::f64::consts::PI * k as f64 / n as f64))
            .collect()
    }
}

/// A blade in modal form.
#[derive(Clone, Debug)]
pub struct ModalBlade {
    pub modes: usize,
    /// What each mode is (by its kinetic energy), for reports of the modal response.
    pub kinds: Vec<crate::structure::ModeKind>,
    pub omega_rad_s: f64,
    pub radius_m: f64,
    /// Blades of the rotor (for the tip loss).
    pub blades: usize,
    /// omega_j^2 / Omega^2.
    pub lambda: Vec<f64>,
    /// Modal damping per psi, row-major M x M.
    pub damping: Vec<f64>,
    pub stations: Vec<AeroStation>,
    pub airfoils: Vec<Airfoil>,
    pub aero: AeroOptions,
    pub pitch_offset_rad: f64,
    /// Section devices over the span (faults, flaps), in summation order.
    pub devices: Vec<std::sync::Arc<dyn SectionDevice>>,
    /// Coefficients of the pitch-dependent centrifugal generalized forces (already / Omega^2):
    /// Q_j = cos(th_c) a_j + sin(th_c) b_j + sin(2 th_c) c_j + cos(2 th_c) d_j + e_j.
    pub steady: [Vec<f64>; 5],
    /// Coriolis tensor G_jab (index (j * M + a) * M + b), symmetric in (a, b).
    pub coriolis: Vec<f64>,
    /// G_jab for a <= b only (row j: M (M + 1) / 2 entries, a-major), for the force sum
    /// sum_ab G_jab q_a q'_b = sum_(a <= b) G_jab (q_a q'_b + q_b q'_a) (diagonal once).
    coriolis_packed: Vec<f64>,
    pub root: RootRecovery,
    /// Mode shapes at the tip.
    pub tip: StationShapes,
    /// Cached FFT interpolator of the indicial substeps, for one sample count.
    upsample: std::sync::OnceLock<super::upsample::Upsampler>,
    /// Cached azimuth grid, for one sample count.
    grid: std::sync::OnceLock<Vec<Azimuth>>,
    /// Cached static data of the dynamic-stall option, per airfoil, with the options they
    /// were built for.
    lb_static: std::sync::OnceLock<(LbKey, std::sync::Arc<Vec<LbStatic>>)>,
    /// Cached tip-loss factors of the last operating point ([`ModalBlade::tip_factors`]).
    tip_cache: TipCache,
}

/// What the dynamic-stall static data depend on besides the airfoils.
type LbKey = (bool, bool, crate::aero::dynamic_stall::LbConstants);

/// The cache of [`TipFactors`]; a clone starts empty (its fields may be changed).
#[derive(Debug, Default)]
struct TipCache(std::sync::Mutex<Option<TipFactors>>);

impl Clone for TipCache {
    fn clone(&self) -> Self {
        TipCache::default()
    }
}

/// The tip-loss factor at every azimuth of an N-sample grid (row k) and station (column i)
/// for one operating point: it depends on the inflow field and the advance ratio only, which a
/// periodic solve holds fixed, so it is computed once per operating point, not per load
/// evaluation.
#[derive(Debug)]
struct TipFactors {
    tip_loss: TipLoss,
    stations: usize,
    mu: f64,
    inflow: InflowField,
    n: usize,
    f: std::sync::Arc<Vec<f64>>,
}

/// Force-summation coefficients for the root shears (rotating frame, at the hinges).
#[derive(Clone, Debug)]
pub struct RootRecovery {
    pub flap_hinge_m: f64,
    pub lag_hinge_m: f64,
    /// Omega^2 int m x dx, N (centrifugal force).
    pub centrifugal_n: f64,
    /// int m V_j dx (in-plane centrifugal of lag deflection, radial Coriolis).
    pub rv: Vec<f64>,
    /// int m (V_j - e_g sin(th) Phi_j) dx (in-plane inertia).
    pub rt: Vec<f64>,
    /// int m (W_j + e_g cos(th) Phi_j) dx (vertical inertia).
    pub rz: Vec<f64>,
    /// int m x (V_j - e_g sin(th) Phi_j) dx and int m x (W_j + e_g cos(th) Phi_j) dx: the
    /// generalized forces of a base acceleration growing with the radius (hub yaw and tilt).
    pub rt1: Vec<f64>,
    pub rz1: Vec<f64>,
    /// The blade's mass (point masses included), kg.
    pub mass_kg: f64,
    /// Omega^2 int m e_g cos(tw), Omega^2 int m e_g sin(tw): steady in-plane CG force, N.
    pub cg_cos_n: f64,
    pub cg_sin_n: f64,
    /// In-plane Coriolis at the root, H_ab = 2 int m int (W'_a W'_b + V'_a V'_b).
    pub coriolis: Vec<f64>,
    /// Flap slope at the flap hinge, lag slope at the lag hinge, torsion at the root, per mode.
    pub flap_slope: Vec<f64>,
    pub lag_slope: Vec<f64>,
    pub root_twist: Vec<f64>,
    pub flap_spring_n_m_per_rad: f64,
    pub lag_spring_n_m_per_rad: f64,
    pub lag_damper_n_m_s_per_rad: f64,
    pub control_stiffness_n_m_per_rad: f64,
    pub pitch_horn_arm_m: f64,
    pub tan_delta3: f64,
    /// Dead band of the pitch link at the pitch bearing, rad (0: none).
    pub freeplay_rad: f64,
    /// Precone of the blade's undeformed axis above the hub plane, rad: the modes' flap slope
    /// is relative to it; the flow, the centrifugal and Coriolis forces and the root loads
    /// see the total slope.
    pub precone_rad: f64,
    /// In-plane Coriolis at the root from flap velocity through the precone,
    /// 2 beta_p int m W_b per mode.
    pub coriolis_precone: Vec<f64>,
    /// Height of the undeformed tip above the hub plane from the precone, m.
    pub precone_tip_rise_m: f64,
    /// beta_p int m W_j dx: a flap deflection normal to the preconed axis moves the mass
    /// inward by beta_p w, and its centrifugal force with it.
    pub precone_inward: Vec<f64>,
}

impl RootRecovery {
    /// Rotation of the pitch link at the bearing: root twist plus the delta-3 share of flap.
    pub fn pitch_link_rotation(&self, q: &[f64]) -> f64 {
        crate::linalg::dot(&self.root_twist, q)
            + self.tan_delta3 * crate::linalg::dot(&self.flap_slope, q)
    }

    /// Moment the pitch link carries at rotation `theta`, N m: K theta, or with free play the
    /// dead band of seed 001 Eq. (6), K (theta - theta_s) beyond +theta_s, K (theta + theta_s)
    /// beyond -theta_s, zero between.
    pub fn pitch_link_moment(&self, theta: f64) -> f64 {
        let s = self.freeplay_rad;
        self.control_stiffness_n_m_per_rad * (theta - theta.clamp(-s, s))
    }
}

/// Radial bins of a blade's bound circulation ([`AzimuthLoads::bound_circulation_m2_s`]).
pub const CIRCULATION_BINS: usize = 5;

/// The bin of r/R `r` between the root cutout `root` and the tip.
pub fn circulation_bin(r: f64, root: f64) -> usize {
    let x = (r - root) / (1.0 - root).max(1e-9) * CIRCULATION_BINS as f64;
    (x.max(0.0) as usize).min(CIRCULATION_BINS - 1)
}

/// What the force evaluation returns for one azimuth.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AzimuthLoads {
    /// Generalized forces / Omega^2.
    pub q: Vec<f64>,
    /// Integrated aerodynamic forces on the blade (normal up, in-plane lead), N.
    pub aero_fz_n: f64,
    pub aero_ft_n: f64,
    /// The radial (outboard) share of the aerodynamic forces on the deflected blade, N: the
    /// section's normal and in-plane forces act normal to the deflected elastic axis, so its
    /// slopes w', v' tilt them by -f_z w' - f_t v' (the tilt of the lift with the flapping
    /// that makes the rotor's thrust follow its tip-path plane).
    pub aero_fr_n: f64,
    /// The first moment of the aerodynamic normal force about the shaft axis, sum of f_z r,
    /// N m (what a dynamic inflow model's moment coefficients are made of).
    pub aero_lift_moment_n_m: f64,
    /// The blade's bound circulation, m^2/s, in [`CIRCULATION_BINS`] equal radial bins from
    /// the root cutout to the tip (root first): the bins' span-weighted mean of the normal force
    /// per span over rho U (Kutta-Joukowski), what a wake model trails.
    pub bound_circulation_m2_s: [f64; CIRCULATION_BINS],
    /// Hinge moment of each device (order of [`ModalBlade::devices`]), N m.
    pub device_hinge_n_m: Vec<f64>,
}

impl ModalBlade {
    /// Builds the modal model of `blade` from its modes (the lowest `modes.modes.len()` are
    /// used), for a rotor of `blades` blades and radius `radius_m` (the tip loss depends on
    /// both). `increments` are the blade's aerodynamic faults.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        blade: &Blade,
        modes: &BladeModes,
        radius_m: f64,
        blades: usize,
        airfoils: &[Airfoil],
        aero: &AeroOptions,
        increments: &AeroIncrements,
        n_aero_stations: usize,
    ) -> Result<Self, DynamicsError> {
        let nm = modes.modes.len();
        let omega = modes.omega_rad_s;
        if omega <= 0.0 {
            return Err(DynamicsError::Model("rotor speed must be positive".into()));
        }
        let lambda: Vec<f64> = modes
            .modes
            .iter()
            .map(|m| (m.omega_rad_s / omega).powi(2))
            .collect();
        // Modal damping Phi^T C Phi / Omega.
        let n = modes.matrices.n();
        let c = &modes.matrices.damping;
        // The damping matrix is nearly empty (the lag damper at the root): sum over its nonzero
        // entries only, in the dense order.
        let nonzero: Vec<(usize, usize, f64)> = (0..n * n)
            .filter(|&e| c[e] != 0.0)
            .map(|e| (e / n, e % n, c[e]))
            .collect();
        let mut damping = vec![0.0; nm * nm];
        for a in 0..nm {
            for b in 0..nm {
                let (x, y) = (&modes.modes[a].shape, &modes.modes[b].shape);
                let mut s = 0.0;
                for &(i, j, cij) in &nonzero {
                    s += x[i] * cij * y[j];
                }
                damping[a * nm + b] = s / omega;
            }
        }

        // Fine quadrature (exact for the piecewise-linear properties) for modal integrals.
        let nodes = &modes.matrices.mesh.nodes_m;
        let quad: Vec<(f64, f64)> = nodes
            .windows(2)
            .flat_map(|w| blade.quadrature(w[0], w[1]))
            .collect();
        let om2 = omega * omega;
        let th_mode = modes.matrices.collective_rad;
        let beta_p = blade.root.precone_rad;
        let mut steady: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; nm]);
        let (mut rv, mut rt, mut rz) = (vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]);
        let (mut rt1, mut rz1, mut mass) = (vec![0.0; nm], vec![0.0; nm], 0.0);
        let mut rw = vec![0.0; nm];
        let (mut cg_cos, mut cg_sin, mut cent) = (0.0, 0.0, 0.0);
        // Inner Coriolis integral I_ab(x) = int_e^x (W'_a W'_b + V'_a V'_b), accumulated in x.
        let mut inner = vec![0.0; nm * nm];
        let mut coriolis = vec![0.0; nm * nm * nm];
        let mut root_cor = vec![0.0; nm * nm];
        let (mut here, mut midpoint) = (vec![0.0; nm * nm], vec![0.0; nm * nm]);
        // With precone the foreshortening is -1/2 int ((beta_p + w')^2 - beta_p^2): its cross
        // term beta_p int W'_b gives a Coriolis force linear in the flap velocity, P_jb =
        // 2 beta_p int m V_j int_e^x W'_b (the same midpoint rule), with its gyroscopic
        // partner -P_bj on the flap modes; and at the root 2 beta_p int m int_e^x W'_b.
        let mut inner1 = vec![0.0; nm];
        let mut pre_cor = vec![0.0; nm * nm];
        let mut root_pre = vec![0.0; nm];
        for &(x, wq) in &quad {
            let s = blade.at(x);
            let sh: Vec<ShapeAt> = (0..nm).map(|j| modes.shape_at(j, x)).collect();
            let (ct, st) = (s.twist_rad.cos(), s.twist_rad.sin());
            let (c2t, s2t) = ((2.0 * s.twist_rad).cos(), (2.0 * s.twist_rad).sin());
            let (m, eg, ip) = (s.mass_kg_per_m, s.cg_offset_m, s.polar_inertia_kg_m);
            let th = th_mode + s.twist_rad;
            cent += wq * m * x;
            mass += wq * m;
            cg_cos += wq * m * eg * ct;
            cg_sin += wq * m * eg * st;
            // Half of this point's own contribution to the inner integral (midpoint rule).
            for a in 0..nm {
                for b in 0..nm {
                    here[a * nm + b] = wq * (sh[a].wp * sh[b].wp + sh[a].vp * sh[b].vp);
                }
            }
            for ab in 0..nm * nm {
                midpoint[ab] = inner[ab] + 0.5 * here[ab];
            }
            let mid1: Vec<f64> = (0..nm).map(|b| inner1[b] + 0.5 * wq * sh[b].wp).collect();
            for b in 0..nm {
                root_pre[b] += 2.0 * wq * m * beta_p * mid1[b];
                for j in 0..nm {
                    pre_cor[j * nm + b] += 2.0 * wq * m * beta_p * sh[j].v * mid1[b];
                }
                inner1[b] += wq * sh[b].wp;
            }
            for j in 0..nm {
                let y = &sh[j];
                steady[0][j] += wq * (m * eg * ct * y.v - m * x * eg * (st * y.wp + ct * y.vp));
                steady[1][j] += wq * (-m * eg * st * y.v - m * x * eg * (ct * y.wp - st * y.vp));
                steady[2][j] += wq * (-0.5 * ip * c2t * y.phi);
                steady[3][j] += wq * (-0.5 * ip * s2t * y.phi);
                // The centrifugal force's component normal to the preconed axis, acting at the
                // mass centre: on the flap, and through the chordwise offset on the torsion
                // (the beam's 2 m Omega^2 x e_g cos(theta) w' phi with the slope beta_p + w';
                // cos(theta) = cos(th_c) cos(tw) - sin(th_c) sin(tw)).
                steady[4][j] += wq * (-m * x * beta_p * y.w);
                steady[0][j] += wq * (-m * x * eg * beta_p * ct * y.phi);
                steady[1][j] += wq * (m * x * eg * beta_p * st * y.phi);
                rv[j] += wq * m * y.v;
                rt[j] += wq * m * (y.v - eg * th.sin() * y.phi);
                rz[j] += wq * m * (y.w + eg * th.cos() * y.phi);
                rt1[j] += wq * m * x * (y.v - eg * th.sin() * y.phi);
                rz1[j] += wq * m * x * (y.w + eg * th.cos() * y.phi);
                rw[j] += wq * m * y.w;
                let k = 2.0 * wq * m * y.v;
                let row = &mut coriolis[j * nm * nm..(j + 1) * nm * nm];
                for (c, &inn) in row.iter_mut().zip(&midpoint) {
                    *c += k * inn;
                }
            }
            for ab in 0..nm * nm {
                root_cor[ab] += 2.0 * wq * m * midpoint[ab];
                inner[ab] += here[ab];
            }
        }
        // The inner integrals at radius r, I_ab(r) and int_e^r W'_b, by the blade's quadrature
        // on the mesh's elements (exact for the cubic shapes' quartic products).
        let inner_at = |r: f64| -> (Vec<f64>, Vec<f64>) {
            let (mut i2, mut i1) = (vec![0.0; nm * nm], vec![0.0; nm]);
            for w in nodes.windows(2) {
                if w[0] >= r {
                    break;
                }
                for (x, wq) in blade.quadrature(w[0], w[1].min(r)) {
                    let sh: Vec<ShapeAt> = (0..nm).map(|j| modes.shape_at(j, x)).collect();
                    for a in 0..nm {
                        for b in 0..nm {
                            i2[a * nm + b] += wq * (sh[a].wp * sh[b].wp + sh[a].vp * sh[b].vp);
                        }
                    }
                    for b in 0..nm {
                        i1[b] += wq * sh[b].wp;
                    }
                }
            }
            (i2, i1)
        };
        for p in &blade.point_masses {
            let sh: Vec<ShapeAt> = (0..nm).map(|j| modes.shape_at(j, p.r_m)).collect();
            // A point mass's Coriolis forces, as a distributed mass's: the in-plane force of
            // its radial foreshortening velocity and the radial force of its in-plane velocity
            // (and the precone's cross term), with the inner integrals at its radius.
            let (i2, i1) = inner_at(p.r_m);
            for j in 0..nm {
                let k = 2.0 * p.mass_kg * sh[j].v;
                let row = &mut coriolis[j * nm * nm..(j + 1) * nm * nm];
                for (c, &inn) in row.iter_mut().zip(&i2) {
                    *c += k * inn;
                }
                for b in 0..nm {
                    pre_cor[j * nm + b] += k * beta_p * i1[b];
                }
            }
            for ab in 0..nm * nm {
                root_cor[ab] += 2.0 * p.mass_kg * i2[ab];
            }
            for b in 0..nm {
                root_pre[b] += 2.0 * p.mass_kg * beta_p * i1[b];
            }
            cent += p.mass_kg * p.r_m;
            mass += p.mass_kg;
            for j in 0..nm {
                rv[j] += p.mass_kg * sh[j].v;
                rt[j] += p.mass_kg * sh[j].v;
                rz[j] += p.mass_kg * sh[j].w;
                rt1[j] += p.mass_kg * p.r_m * sh[j].v;
                rz1[j] += p.mass_kg * p.r_m * sh[j].w;
                rw[j] += p.mass_kg * sh[j].w;
                steady[4][j] += -p.mass_kg * p.r_m * beta_p * sh[j].w;
                let tw = blade.at(p.r_m).twist_rad;
                let k = -p.mass_kg * p.r_m * p.cg_offset_m * beta_p * sh[j].phi;
                steady[0][j] += k * tw.cos();
                steady[1][j] -= k * tw.sin();
            }
        }

        // Aerodynamic stations: composite 2-point Gauss on segments graded toward the tip
        // (`span_segments`), with the root cutout, the tip, a lift cutoff and every device's
        // edges as segment ends, n_aero_stations points in all. They reach the tip whatever the
        // tip loss, which only scales the lift (`TipLoss`).
        if blades == 0 {
            return Err(DynamicsError::Model(
                "a rotor needs at least one blade".into(),
            ));
        }
        let r0 = aero.root_cutout_r * radius_m;
        let r1 = blade.tip_m().min(radius_m);
        let start = r0.max(blade.root.beam_start_m());
        let mut edges = Vec::new();
        if let TipLoss::Cutoff { b } = aero.tip_loss {
            edges.push(b * radius_m);
        }
        for d in &increments.devices {
            let (a, b) = d.span_m();
            edges.extend([a, b]);
        }
        if (r1 - start).is_nan() || r1 <= start + 1e-9 {
            return Err(DynamicsError::Model(format!(
                "no lifting span: the aerodynamic stations would start at {start:.4} m, at or \
                 beyond the tip {r1:.4} m (root cutout, hinge or beam start)"
            )));
        }
        let breaks = span_segments(start, r1, &edges, (n_aero_stations / 2).max(1));
        let g2 = 1.0 / 3f64.sqrt();
        let mut stations = Vec::new();
        for w in breaks.windows(2) {
            let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            for g in [-g2, g2] {
                let r = mid + half * g;
                let s = blade.at(r);
                stations.push(AeroStation {
                    r_m: r,
                    weight_m: half,
                    chord_m: s.chord_m,
                    twist_rad: s.twist_rad,
                    ac_offset_m: s.ac_offset_m,
                    airfoil: s.airfoil,
                    devices: (increments.devices.iter().enumerate())
                        .filter(|(_, d)| {
                            let (a, b) = d.span_m();
                            r >= a && r <= b
                        })
                        .map(|(i, _)| i)
                        .collect(),
                    shapes: (0..nm).map(|j| modes.shape_at(j, r)).collect(),
                });
            }
        }

        let root = &blade.root;
        let start_r = root.beam_start_m();
        let root_rec = RootRecovery {
            flap_hinge_m: root.flap_hinge_m,
            lag_hinge_m: root.lag_hinge_m,
            centrifugal_n: om2 * cent,
            rv,
            rt,
            rz,
            rt1,
            rz1,
            mass_kg: mass,
            cg_cos_n: om2 * cg_cos,
            cg_sin_n: om2 * cg_sin,
            coriolis: root_cor,
            flap_slope: (0..nm)
                .map(|j| modes.shape_at(j, root.flap_hinge_m).wp)
                .collect(),
            lag_slope: (0..nm)
                .map(|j| modes.shape_at(j, root.lag_hinge_m).vp)
                .collect(),
            root_twist: (0..nm).map(|j| modes.shape_at(j, start_r).phi).collect(),
            flap_spring_n_m_per_rad: root.flap_spring_n_m_per_rad,
            lag_spring_n_m_per_rad: root.lag_spring_n_m_per_rad,
            lag_damper_n_m_s_per_rad: root.lag_damper_n_m_s_per_rad(),
            control_stiffness_n_m_per_rad: root.control_torsion_stiffness_n_m_per_rad(),
            pitch_horn_arm_m: root.pitch_horn_arm_m,
            tan_delta3: root.delta3_rad.tan(),
            freeplay_rad: root.pitch_link_freeplay_rad(),
            precone_rad: beta_p,
            coriolis_precone: root_pre,
            precone_tip_rise_m: beta_p.sin() * (blade.tip_m() - start_r),
            precone_inward: rw.iter().map(|v| beta_p * v).collect(),
        };
        // The precone's Coriolis pair joins the modal damping (per psi, like it): Q = (P - P^T)
        // q' on the right is -(P - P^T) q' on the left.
        for a in 0..nm {
            for b in 0..nm {
                damping[a * nm + b] -= pre_cor[a * nm + b] - pre_cor[b * nm + a];
            }
        }
        let tip_r = blade.tip_m();
        Ok(ModalBlade {
            modes: nm,
            kinds: modes.modes.iter().map(|m| m.kind).collect(),
            omega_rad_s: omega,
            radius_m,
            blades,
            lambda,
            damping,
            stations,
            airfoils: airfoils.to_vec(),
            aero: *aero,
            pitch_offset_rad: increments.pitch_offset_rad,
            devices: increments.devices.clone(),
            steady,
            coriolis_packed: (0..nm)
                .flat_map(|j| {
                    let g = &coriolis[j * nm * nm..(j + 1) * nm * nm];
                    (0..nm).flat_map(move |a| (a..nm).map(move |b| g[a * nm + b]))
                })
                .collect(),
            coriolis,
            root: root_rec,
            tip: StationShapes {
                r_m: tip_r,
                shapes: (0..nm).map(|j| modes.shape_at(j, tip_r)).collect(),
            },
            upsample: std::sync::OnceLock::new(),
            lb_static: std::sync::OnceLock::new(),
            grid: std::sync::OnceLock::new(),
            tip_cache: Default::default(),
        })
    }

    /// Every device's input at azimuth `psi` (empty without devices): once per azimuth, for
    /// all the stations a device covers.
    fn device_inputs(&self, psi: f64) -> Vec<DeviceInput> {
        (self.devices.iter())
            .map(|d| d.input(psi, self.omega_rad_s))
            .collect()
    }

    /// The summed increments of the devices over station `i` in `flow`, with their `inputs`
    /// ([`Self::device_inputs`]).
    fn increment(&self, i: usize, inputs: &[DeviceInput], flow: &SectionFlow) -> SectionIncrement {
        let mut inc = SectionIncrement::default();
        for &d in &self.stations[i].devices {
            inc = inc.plus(self.devices[d].increments(inputs[d], flow));
        }
        inc
    }

    /// The azimuth grid of `n` samples (cached for the first count asked; others computed).
    fn grid(&self, n: usize) -> std::borrow::Cow<'_, [Azimuth]> {
        match self.grid.get() {
            Some(g) if g.len() == n => std::borrow::Cow::Borrowed(g),
            _ => {
                let g = Azimuth::grid(n);
                let _ = self.grid.set(g.clone());
                std::borrow::Cow::Owned(g)
            }
        }
    }

    /// The tip-loss factor of station `i` at azimuth `psi` (sine `sp`) of operating point `op`.
    fn tip_factor(&self, i: usize, psi: f64, sp: f64, op: &Operating) -> f64 {
        let r = self.stations[i].r_m / self.radius_m;
        let lambda = op.inflow.ratio(r, psi);
        self.aero
            .tip_loss
            .lift_factor(self.blades, r, lambda, r + op.mu * sp)
    }

    /// The tip-loss factors of `op` on the N-sample grid, row k at psi = 2 pi k / N, from the
    /// cache when it holds this operating point.
    fn tip_factors(&self, op: &Operating, n: usize) -> std::sync::Arc<Vec<f64>> {
        let ns = self.stations.len();
        let mut c = self.tip_cache.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = c.as_ref()
            && t.n == n
            && t.stations == ns
            && t.tip_loss == self.aero.tip_loss
            && t.mu.to_bits() == op.mu.to_bits()
            && t.inflow == op.inflow
        {
            return t.f.clone();
        }
        let grid = self.grid(n);
        let f: Vec<f64> = (grid.iter())
            .flat_map(|az| (0..ns).map(|i| self.tip_factor(i, az.psi, az.sin, op)))
            .collect();
        let f = std::sync::Arc::new(f);
        *c = Some(TipFactors {
            tip_loss: self.aero.tip_loss,
            stations: ns,
            mu: op.mu,
            inflow: op.inflow.clone(),
            n,
            f: f.clone(),
        });
        f
    }

    /// Section flow at every aerodynamic station for modal state (q, q') at azimuth psi, and the
    /// devices' increments there; `tips` are the stations' tip-loss factors at this azimuth
    /// when the caller has them ([`Self::tip_factors`]).
    fn flows(
        &self,
        az: &Azimuth,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        tips: Option<&[f64]>,
        out: &mut Vec<(SectionFlow, SectionIncrement)>,
    ) {
        out.clear();
        let om = self.omega_rad_s;
        let vr = om * self.radius_m;
        let (th_c, th_c_dot) = op.pitch_at(az);
        let (psi, sp, cp) = (az.psi, az.sin, az.cos);
        let inputs = self.device_inputs(psi);
        // The hub's motion: the section's velocity with the hub and the free stream in the
        // tilted frame ([`super::base`]).
        let base = (op.hub.as_ref()).map(|b| b.blade(az, om, vr * op.mu));
        for (i, st) in self.stations.iter().enumerate() {
            let (mut wp, mut wd, mut vd, mut phi, mut phid) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (j, sh) in st.shapes.iter().enumerate() {
                wp += sh.wp * q[j];
                wd += sh.w * qp[j];
                vd += sh.v * qp[j];
                phi += sh.phi * q[j];
                phid += sh.phi * qp[j];
            }
            let mut u_r = vr * op.mu * cp;
            let mut u_t = om * st.r_m + vr * op.mu * sp + om * vd;
            let mut u_p = vr * op.inflow.ratio(st.r_m / self.radius_m, psi) + om * wd;
            if let Some(b) = &base {
                u_r += b.ur0;
                u_t += b.ut0 + st.r_m * b.ut1;
                u_p += b.up0 + st.r_m * b.up1;
            }
            // The radial flow through the blade's total slope (precone plus elastic).
            u_p += u_r * (wp + self.root.precone_rad);
            let lift_factor = match tips {
                Some(t) => t[i],
                None => self.tip_factor(i, psi, sp, op),
            };
            let flow = SectionFlow {
                u_t,
                u_p,
                theta: th_c + st.twist_rad + self.pitch_offset_rad + phi,
                theta_dot: om * (th_c_dot + phid),
                chord_m: st.chord_m,
                ac_offset_m: st.ac_offset_m,
                lift_factor,
            };
            let inc = if st.devices.is_empty() {
                SectionIncrement::default()
            } else {
                self.increment(out.len(), &inputs, &flow)
            };
            out.push((flow, inc));
        }
    }

    /// Generalized forces (/ Omega^2) and integrated aerodynamic loads at every azimuth of a
    /// periodic history: q and q' are N x M row-major (row k at psi = 2 pi k / N).
    pub fn forces_periodic(&self, q: &[f64], qp: &[f64], op: &Operating) -> Vec<AzimuthLoads> {
        self.forces_periodic_with(q, qp, op, self.aero.kind)
    }

    /// [`Self::forces_periodic`] with the quasi-steady lift whatever the model's option: for
    /// Jacobians by constant perturbations, which leave the lift deficiency unchanged anyway.
    pub fn forces_periodic_quasi_steady(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
    ) -> Vec<AzimuthLoads> {
        self.forces_periodic_with(q, qp, op, AeroKind::QuasiSteady)
    }

    fn forces_periodic_with(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        kind: AeroKind,
    ) -> Vec<AzimuthLoads> {
        self.forces_periodic_inner(q, qp, op, kind, None).0
    }

    /// The loads of [`Self::forces_periodic`] with the dynamic-stall option's nonlinear part
    /// held at `held` (from [`Self::stall_correction`] at another history): the indicial
    /// option's lift deficiency plus the held increments. At the history `held` was taken at,
    /// these are the dynamic-stall loads; nearby, they change as the attached-flow model does.
    /// For the Newton-Krylov products of the periodic solver, where the option's march would
    /// otherwise run at every product: an inexact Jacobian, the converged answer unchanged.
    pub fn forces_periodic_held(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        held: &StallCorrection,
    ) -> Vec<AzimuthLoads> {
        self.forces_periodic_inner(q, qp, op, AeroKind::Unsteady, Some(held))
            .0
    }

    /// What the dynamic-stall option adds at the history (q, q') to the indicial option's
    /// lift, drag and moment coefficients, per sample and station; `None` for the other
    /// options.
    pub fn stall_correction(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
    ) -> Option<StallCorrection> {
        if self.aero.kind != AeroKind::DynamicStall {
            return None;
        }
        let n = q.len() / self.modes;
        let (_, flows, cl, _) = self.quasi_steady_sections(q, qp, op);
        let inc = self.dynamic_stall_increments(n, &flows);
        Some(self.correction_of(n, &flows, cl, &inc))
    }

    /// [`Self::stall_correction`] from the option's increments at that history (from
    /// [`Self::forces_periodic_keeping_stall`]), without marching its states again.
    pub(crate) fn stall_correction_from(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        inc: &[[f64; 3]],
    ) -> StallCorrection {
        let n = q.len() / self.modes;
        let (_, flows, cl, _) = self.quasi_steady_sections(q, qp, op);
        self.correction_of(n, &flows, cl, inc)
    }

    /// The correction from the static lift `cl` of the sections `flows` and the option's
    /// increments `inc` there.
    fn correction_of(
        &self,
        n: usize,
        flows: &[(SectionFlow, SectionIncrement)],
        cl: Vec<f64>,
        inc: &[[f64; 3]],
    ) -> StallCorrection {
        // The option's lift is the static lift plus its increment (which carries the Wagner
        // deficiency); the indicial option's is the static lift less the deficiency.
        let mut cu = cl.clone();
        self.subtract_deficiency(n, flows, &mut cu);
        StallCorrection(
            (inc.iter().zip(cl.iter().zip(&cu)))
                .map(|(d, (c, u))| [c + d[0] - u, d[1], d[2]])
                .collect(),
        )
    }

    /// [`Self::forces_periodic`], and with the dynamic-stall option its increments over the
    /// static coefficients (per sample and station, sample-major), for
    /// [`Self::stall_correction_from`].
    #[allow(clippy::type_complexity)]
    pub(crate) fn forces_periodic_keeping_stall(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
    ) -> (Vec<AzimuthLoads>, Option<Vec<[f64; 3]>>) {
        self.forces_periodic_inner(q, qp, op, self.aero.kind, None)
    }

    /// The flows and quasi-steady lift of every station at every sample of a periodic
    /// history: (azimuths, flows with their device increments, cl, alpha), station-minor.
    #[allow(clippy::type_complexity)]
    fn quasi_steady_sections(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
    ) -> (
        std::borrow::Cow<'_, [Azimuth]>,
        Vec<(SectionFlow, SectionIncrement)>,
        Vec<f64>,
        Vec<f64>,
    ) {
        let nm = self.modes;
        let n = q.len() / nm;
        let ns = self.stations.len();
        let mut flows: Vec<(SectionFlow, SectionIncrement)> = Vec::with_capacity(n * ns);
        let mut buf = Vec::with_capacity(ns);
        let mut cl = vec![0.0; n * ns];
        let mut alpha = vec![0.0; n * ns];
        let grid = self.grid(n);
        let tips = self.tip_factors(op, n);
        for k in 0..n {
            self.flows(
                &grid[k],
                &q[k * nm..(k + 1) * nm],
                &qp[k * nm..(k + 1) * nm],
                op,
                Some(&tips[k * ns..(k + 1) * ns]),
                &mut buf,
            );
            for (i, (f, inc)) in buf.iter().enumerate() {
                let st = &self.stations[i];
                let (c, a) = cl_quasi_steady(f, &self.airfoils[st.airfoil], inc, &self.aero);
                cl[k * ns + i] = c;
                alpha[k * ns + i] = a;
            }
            flows.extend_from_slice(&buf);
        }
        (grid, flows, cl, alpha)
    }

    fn forces_periodic_inner(
        &self,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        kind: AeroKind,
        held: Option<&StallCorrection>,
    ) -> (Vec<AzimuthLoads>, Option<Vec<[f64; 3]>>) {
        let nm = self.modes;
        let n = q.len() / nm;
        let ns = self.stations.len();
        let (grid, mut flows, mut cl, alpha) = self.quasi_steady_sections(q, qp, op);
        let mut stall = None;
        match kind {
            AeroKind::Unsteady => self.subtract_deficiency(n, &flows, &mut cl),
            AeroKind::DynamicStall => stall = Some(self.dynamic_stall_increments(n, &flows)),
            AeroKind::QuasiSteady => {}
        }
        // The option's own increments, or the held correction, on (cl, cd, cm).
        if let Some(inc) = stall.as_deref().or(held.map(|h| h.0.as_slice())) {
            for ((c, (_, f)), d) in cl.iter_mut().zip(flows.iter_mut()).zip(inc) {
                *c += d[0];
                f.d_cd += d[1];
                f.d_cm += d[2];
            }
        }
        let loads = (0..n)
            .map(|k| {
                self.assemble_forces(
                    &grid[k],
                    &q[k * nm..(k + 1) * nm],
                    &qp[k * nm..(k + 1) * nm],
                    op,
                    &flows[k * ns..(k + 1) * ns],
                    &cl[k * ns..(k + 1) * ns],
                    &alpha[k * ns..(k + 1) * ns],
                )
            })
            .collect();
        (loads, stall)
    }

    /// The indicial option's periodic lift deficiency, subtracted from the quasi-steady `cl`.
    fn subtract_deficiency(
        &self,
        n: usize,
        flows: &[(SectionFlow, SectionIncrement)],
        cl: &mut [f64],
    ) {
        let ns = self.stations.len();
        // Periodic lift deficiency per station by the recursion of seed 002 Eq. (6) on a
        // grid UNSTEADY_SUBSTEPS times finer than the harmonic-balance samples (the
        // quasi-steady lift and the flow speed trigonometrically interpolated), so that the
        // step in semichords stays small (0.7 at the SH-60 tip with 72 samples) as the recursion
        // requires; the marching reference takes the same fine step.
        let sub = UNSTEADY_SUBSTEPS;
        let nf = n * sub;
        let dpsi = 2.0 * std::f64::consts::PI / nf as f64;
        let cached;
        let u = match self.upsample.get() {
            Some(u) if u.samples() == n => u,
            _ => {
                cached = super::upsample::Upsampler::new(n, sub);
                let _ = self.upsample.set(cached.clone());
                &cached
            }
        };
        let mut series = vec![0.0; n];
        let mut speed = vec![0.0; n];
        let mut ds = vec![0.0; nf];
        let mut b2 = vec![0.0; nf];
        for i in 0..ns {
            for k in 0..n {
                let f = &flows[k * ns + i].0;
                series[k] = cl[k * ns + i];
                speed[k] = (f.u_t * f.u_t + f.u_p * f.u_p).sqrt();
            }
            let fine_cl = u.apply(&series);
            // The flow speed is smooth: linear interpolation is enough for the steps.
            let fine_u = linear_upsample(&speed, sub);
            let chord = self.stations[i].chord_m;
            for j in 0..nf {
                (ds[j], b2[j]) = crate::aero::indicial::step_semichords(
                    fine_u[j],
                    chord,
                    dpsi / self.omega_rad_s,
                    self.aero.speed_of_sound_m_s,
                );
            }
            let x = self.aero.indicial.periodic_deficiency(&fine_cl, &ds, &b2);
            for k in 0..n {
                cl[k * ns + i] -= x[k * sub];
            }
        }
    }

    /// The static data of the dynamic-stall option for each airfoil (cached).
    fn lb_static(&self) -> std::sync::Arc<Vec<LbStatic>> {
        let key = (
            self.aero.compressibility,
            self.aero.stall,
            self.aero.dynamic_stall,
        );
        let build = || {
            let v: Vec<LbStatic> = (self.airfoils.iter())
                .map(|a| LbStatic::for_airfoil(a, &self.aero))
                .collect();
            std::sync::Arc::new(v)
        };
        match self.lb_static.get() {
            Some((k, v)) if *k == key => v.clone(),
            Some(_) => build(),
            None => {
                let v = build();
                let _ = self.lb_static.set((key, v.clone()));
                v
            }
        }
    }

    /// The Leishman-Beddoes increments [dcl, dcd, dcm] of the dynamic-stall option over the
    /// static coefficients, per sample and station (sample-major), periodic per station: the
    /// lift's carries the indicial deficiency (not the unsteady option's subtraction). The
    /// model runs on a grid DYNAMIC_STALL_SUBSTEPS times finer than the `n` samples (the angle, the
    /// flow speed and the Mach number interpolated linearly), the Wagner deficiency of the angle
    /// in closed periodic form and the nonlinear states marched over DYNAMIC_STALL_REVOLUTIONS.
    /// Its input is the device-shifted angle of attack of the flow itself (not the re-wrapped
    /// angle a polar reads in reversed flow), and it applies in normal flow within 45 deg only:
    /// elsewhere (reversed flow, the passage through +/-90 deg) its states are held settled and
    /// it adds nothing.
    fn dynamic_stall_increments(
        &self,
        n: usize,
        flows: &[(SectionFlow, SectionIncrement)],
    ) -> Vec<[f64; 3]> {
        let ns = self.stations.len();
        let mut out = vec![[0.0; 3]; n * ns];
        let sub = DYNAMIC_STALL_SUBSTEPS;
        let nf = n * sub;
        let dt = 2.0 * std::f64::consts::PI / nf as f64 / self.omega_rad_s;
        let statics = self.lb_static();
        let (lim, valid) = (
            50f64.to_radians(),
            crate::aero::dynamic_stall::DS_FADE_RAD.1,
        );
        let (mut a, mut speed, mut on) = (vec![0.0; n], vec![0.0; n], vec![false; n]);
        let (mut ds, mut b2, mut mach, mut active) =
            (vec![0.0; nf], vec![0.0; nf], vec![0.0; nf], vec![false; nf]);
        let sound = self.aero.speed_of_sound_m_s;
        for i in 0..ns {
            for k in 0..n {
                let (f, inc) = &flows[k * ns + i];
                let alpha = crate::aero::angle_of_attack(f, &self.aero) - inc.d_alpha0_rad;
                on[k] = f.u_t > 0.0 && alpha.abs() < valid;
                a[k] = alpha.clamp(-lim, lim);
                speed[k] = (f.u_t * f.u_t + f.u_p * f.u_p).sqrt();
            }
            let fine_a = linear_upsample(&a, sub);
            let fine_u = linear_upsample(&speed, sub);
            let chord = self.stations[i].chord_m;
            for j in 0..nf {
                // The step into j, from j - 1.
                let u = fine_u[(j + nf - 1) % nf];
                (ds[j], b2[j]) = crate::aero::indicial::step_semichords(u, chord, dt, sound);
                mach[j] = if self.aero.compressibility {
                    fine_u[j] / sound
                } else {
                    0.0
                };
                // Within sample k's interval, where both its ends apply.
                let k = j / sub;
                active[j] = on[k] && on[(k + 1) % n];
            }
            let model = LeishmanBeddoes {
                data: &statics[self.stations[i].airfoil],
                constants: self.aero.dynamic_stall,
            };
            let rev = Revolution {
                alpha: &fine_a,
                ds: &ds,
                beta2: &b2,
                mach: &mach,
                active: &active,
            };
            let revs = (DYNAMIC_STALL_REVOLUTIONS, DYNAMIC_STALL_REVOLUTIONS);
            let inc = periodic_increments(&model, &self.aero.indicial, &rev, sub, revs);
            for k in 0..n {
                let (dcl, dcd, dcm) = inc[k];
                out[k * ns + i] = [dcl, dcd, dcm];
            }
        }
        out
    }

    /// Generalized forces at one instant with quasi-steady lift, or with the circulatory lift
    /// `cl_override` given by the caller (time marching with its own deficiency states).
    /// Returns the loads and the quasi-steady lift coefficients per station.
    pub fn forces_at(
        &self,
        psi: f64,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        deficiency: Option<&[f64]>,
    ) -> (AzimuthLoads, Vec<f64>, Vec<SectionFlow>) {
        let mut flows = Vec::with_capacity(self.stations.len());
        let az = Azimuth::new(psi);
        self.flows(&az, q, qp, op, None, &mut flows);
        let mut cl_qs = Vec::with_capacity(flows.len());
        let mut alpha = Vec::with_capacity(flows.len());
        for (i, (f, inc)) in flows.iter().enumerate() {
            let st = &self.stations[i];
            let (c, a) = cl_quasi_steady(f, &self.airfoils[st.airfoil], inc, &self.aero);
            cl_qs.push(c);
            alpha.push(a);
        }
        let cl: Vec<f64> = match deficiency {
            Some(x) => cl_qs.iter().zip(x).map(|(c, d)| c - d).collect(),
            None => cl_qs.clone(),
        };
        let loads = self.assemble_forces(&az, q, qp, op, &flows, &cl, &alpha);
        (loads, cl_qs, flows.into_iter().map(|(f, _)| f).collect())
    }

    /// The quasi-steady section loads (f_z, f_t, m_ea) at station `i` in `flow`, the devices'
    /// increments taken in that flow with their `inputs` ([`Self::device_inputs`]).
    fn section_quasi_steady(
        &self,
        i: usize,
        inputs: &[DeviceInput],
        flow: &SectionFlow,
    ) -> [f64; 3] {
        let st = &self.stations[i];
        let inc = if st.devices.is_empty() {
            SectionIncrement::default()
        } else {
            self.increment(i, inputs, flow)
        };
        let foil = &self.airfoils[st.airfoil];
        let (cl, a) = cl_quasi_steady(flow, foil, &inc, &self.aero);
        let l = section_loads(flow, foil, &inc, cl, a, &self.aero);
        [l.f_z, l.f_t, l.m_ea]
    }

    /// d Q / d q and d Q / d q' (generalized forces / Omega^2, quasi-steady lift) at each
    /// azimuth of the periodic history (q, q'): N x M x M each, block k row j column a. By
    /// the chain rule through the section flow: the flow is linear in (q, q') through the mode
    /// shapes (U_T through the lag rate, U_P through the flap rate and the radial flow over the
    /// flap slope, the pitch through the twist, the pitch rate through the twist rate), the
    /// section loads are differenced in the four flow variables at each station (forward
    /// differences, steps 1e-7 of the variable's scale), and the Coriolis and free-play terms
    /// are differentiated in closed form. Costs about five load evaluations (five section
    /// evaluations per station, measured by profile on the SH-60 at mu = 0.3) where differencing
    /// the whole blade in each modal coordinate and rate costs 2 M + 1 (17 with 8 modes).
    pub fn load_jacobian(&self, q: &[f64], qp: &[f64], op: &Operating) -> (Vec<f64>, Vec<f64>) {
        let nm = self.modes;
        let n = q.len() / nm;
        let om = self.omega_rad_s;
        let om2 = om * om;
        let vr = om * self.radius_m;
        let mut stiff = vec![0.0; n * nm * nm];
        let mut damp = vec![0.0; n * nm * nm];
        let mut flows = Vec::with_capacity(self.stations.len());
        // d(f_z, f_t, m_ea) / d(q_a) and / d(q'_a) at one station.
        let mut gq = vec![[0.0; 3]; nm];
        let mut gqp = vec![[0.0; 3]; nm];
        let grid = self.grid(n);
        let ns = self.stations.len();
        let tips = self.tip_factors(op, n);
        for k in 0..n {
            let az = &grid[k];
            let inputs = self.device_inputs(az.psi);
            let (qk, qpk) = (&q[k * nm..(k + 1) * nm], &qp[k * nm..(k + 1) * nm]);
            self.flows(
                az,
                qk,
                qpk,
                op,
                Some(&tips[k * ns..(k + 1) * ns]),
                &mut flows,
            );
            let u_r = vr * op.mu * az.cos;
            let ks = &mut stiff[k * nm * nm..(k + 1) * nm * nm];
            let kd = &mut damp[k * nm * nm..(k + 1) * nm * nm];
            for (i, st) in self.stations.iter().enumerate() {
                let f0 = flows[i].0;
                let s0 = self.section_quasi_steady(i, &inputs, &f0);
                let speed = (f0.u_t * f0.u_t + f0.u_p * f0.u_p).sqrt().max(1e-3 * vr);
                let steps = [1e-7 * speed, 1e-7 * speed, 1e-7, 1e-7 * om];
                let mut ds = [[0.0; 3]; 4];
                for (v, &h) in steps.iter().enumerate() {
                    let mut f = f0;
                    match v {
                        0 => f.u_t += h,
                        1 => f.u_p += h,
                        2 => f.theta += h,
                        _ => f.theta_dot += h,
                    }
                    let s1 = self.section_quasi_steady(i, &inputs, &f);
                    for c in 0..3 {
                        ds[v][c] = (s1[c] - s0[c]) / h;
                    }
                }
                for (a, sh) in st.shapes.iter().enumerate() {
                    for c in 0..3 {
                        gq[a][c] = ds[1][c] * u_r * sh.wp + ds[2][c] * sh.phi;
                        gqp[a][c] = om * (ds[0][c] * sh.v + ds[1][c] * sh.w + ds[3][c] * sh.phi);
                    }
                }
                let w = st.weight_m / om2;
                for (j, sj) in st.shapes.iter().enumerate() {
                    let (wj, vj, pj) = (w * sj.w, w * sj.v, w * sj.phi);
                    for a in 0..nm {
                        ks[j * nm + a] += wj * gq[a][0] + vj * gq[a][1] + pj * gq[a][2];
                        kd[j * nm + a] += wj * gqp[a][0] + vj * gqp[a][1] + pj * gqp[a][2];
                    }
                }
            }
            self.add_coriolis_jacobian(qk, qpk, ks, kd);
            // Free play: K clamp(theta) through the pitch-link shape, slope K inside the band.
            let rr = &self.root;
            if rr.freeplay_rad > 0.0 && rr.pitch_link_rotation(qk).abs() < rr.freeplay_rad {
                let kf = rr.control_stiffness_n_m_per_rad / om2;
                let shape = |j: usize| rr.root_twist[j] + rr.tan_delta3 * rr.flap_slope[j];
                for j in 0..nm {
                    for a in 0..nm {
                        ks[j * nm + a] += kf * shape(j) * shape(a);
                    }
                }
            }
        }
        (stiff, damp)
    }

    /// Adds the derivatives of the gyroscopic forces ([`Self::add_coriolis_forces`]) at one
    /// azimuth to `stiff` (d Q / d q) and `damp` (d Q / d q'), M x M row-major: from
    /// G_jab q_a q'_b, d Q_j / d q_a = G_jab q'_b and d Q_j / d q'_b = G_jab q_a; from
    /// -G_jab q'_j q_b in row a, d Q_a / d q_b = -G_jab q'_j and d Q_a / d q'_j = -G_jab q_b.
    pub fn add_coriolis_jacobian(
        &self,
        q: &[f64],
        qp: &[f64],
        stiff: &mut [f64],
        damp: &mut [f64],
    ) {
        let nm = self.modes;
        for j in 0..nm {
            let g = &self.coriolis[j * nm * nm..(j + 1) * nm * nm];
            for a in 0..nm {
                let (mut gqp, mut gq) = (0.0, 0.0);
                for b in 0..nm {
                    gqp += g[a * nm + b] * qp[b];
                    gq += g[a * nm + b] * q[b];
                }
                // In-plane force of the radial velocity, on mode j.
                stiff[j * nm + a] += gqp;
                damp[j * nm + a] += gq;
                // Its counterpart, the radial force of the lag velocity working through the
                // foreshortening, on mode a.
                damp[a * nm + j] -= gq;
                for b in 0..nm {
                    stiff[a * nm + b] -= g[a * nm + b] * qp[j];
                }
            }
        }
    }

    /// Adds the gyroscopic (Coriolis) generalized forces / Omega^2 at one azimuth to `out`:
    /// the in-plane force of the radial foreshortening velocity, G_jab q_a q'_b on mode j, and
    /// the radial force 2 m Omega v_dot of the in-plane velocity working through the
    /// foreshortening, -G_jab q'_j q_b on mode a (the term -2 Omega beta zeta_dot of a rigid
    /// blade's flap equation). Together they do no work: sum_j q'_j Q_j = 0 for every state.
    fn add_coriolis_forces(&self, q: &[f64], qp: &[f64], out: &mut [f64]) {
        let nm = self.modes;
        // G_jab q_a q'_b as one dot product per mode with the symmetrized outer product over
        // a <= b (G is symmetric in a, b).
        let np = nm * (nm + 1) / 2;
        let mut outer_stack = [0.0f64; 16 * 17 / 2];
        let mut outer_heap = Vec::new();
        let t: &mut [f64] = if nm <= 16 {
            &mut outer_stack[..np]
        } else {
            outer_heap.resize(np, 0.0);
            &mut outer_heap
        };
        let mut e = 0;
        for a in 0..nm {
            t[e] = q[a] * qp[a];
            e += 1;
            for b in a + 1..nm {
                t[e] = q[a] * qp[b] + q[b] * qp[a];
                e += 1;
            }
        }
        for j in 0..nm {
            out[j] += crate::linalg::dot(&self.coriolis_packed[j * np..(j + 1) * np], t);
            // -q'_j (G_j q)_a on every mode a.
            if qp[j] != 0.0 {
                let g = &self.coriolis[j * nm * nm..(j + 1) * nm * nm];
                for a in 0..nm {
                    out[a] -= qp[j] * crate::linalg::dot(&g[a * nm..(a + 1) * nm], q);
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble_forces(
        &self,
        az: &Azimuth,
        q: &[f64],
        qp: &[f64],
        op: &Operating,
        flows: &[(SectionFlow, SectionIncrement)],
        cl: &[f64],
        alpha: &[f64],
    ) -> AzimuthLoads {
        let nm = self.modes;
        let om2 = self.omega_rad_s * self.omega_rad_s;
        let mut out = AzimuthLoads {
            q: vec![0.0; nm],
            device_hinge_n_m: vec![0.0; self.devices.len()],
            ..Default::default()
        };
        let inputs = self.device_inputs(az.psi);
        let mut bin_span = [0.0; CIRCULATION_BINS];
        for (i, st) in self.stations.iter().enumerate() {
            let (flow, inc) = &flows[i];
            let l = section_loads(
                flow,
                &self.airfoils[st.airfoil],
                inc,
                cl[i],
                alpha[i],
                &self.aero,
            );
            let w = st.weight_m;
            if !st.devices.is_empty() {
                // Each covering device's own hinge moment, 1/2 rho U^2 c^2 c_h per unit span,
                // and the torque its actuator adds for its inertia.
                let q_dyn = 0.5 * self.aero.density_kg_m3 * (flow.u_t.powi(2) + flow.u_p.powi(2));
                for &d in &st.devices {
                    let h = self.devices[d].hinge(inputs[d], flow);
                    out.device_hinge_n_m[d] +=
                        w * (q_dyn * flow.chord_m.powi(2) * h.c_h + h.actuator_n);
                }
            }
            out.aero_fz_n += w * l.f_z;
            out.aero_lift_moment_n_m += w * l.f_z * st.r_m;
            let u = (flow.u_t * flow.u_t + flow.u_p * flow.u_p).sqrt();
            let bin = circulation_bin(st.r_m / self.radius_m, self.aero.root_cutout_r);
            out.bound_circulation_m2_s[bin] += w * l.f_z / (self.aero.density_kg_m3 * u.max(1e-9));
            bin_span[bin] += w;
            out.aero_ft_n += w * l.f_t;
            let (mut wp, mut vp) = (0.0, 0.0);
            for (j, sh) in st.shapes.iter().enumerate() {
                wp += sh.wp * q[j];
                vp += sh.vp * q[j];
            }
            out.aero_fr_n -= w * (l.f_z * wp + l.f_t * vp);
            let (fz, ft, m) = (l.f_z * w / om2, l.f_t * w / om2, l.m_ea * w / om2);
            for (j, sh) in st.shapes.iter().enumerate() {
                out.q[j] += fz * sh.w + ft * sh.v + m * sh.phi;
            }
        }
        for (g, w) in out.bound_circulation_m2_s.iter_mut().zip(bin_span) {
            if w > 0.0 {
                *g /= w;
            }
        }
        let (th_c, _) = op.pitch_at(az);
        let th = th_c + self.pitch_offset_rad;
        let (c1, s1, c2, s2) = (th.cos(), th.sin(), (2.0 * th).cos(), (2.0 * th).sin());
        for j in 0..nm {
            out.q[j] += c1 * self.steady[0][j]
                + s1 * self.steady[1][j]
                + s2 * self.steady[2][j]
                + c2 * self.steady[3][j]
                + self.steady[4][j];
        }
        self.add_coriolis_forces(q, qp, &mut out.q);
        // The hub's motion: the inertial load of the base acceleration, -m a per span.
        if let Some(b) = &op.hub {
            let vr = self.omega_rad_s * self.radius_m;
            let a = b.blade(az, self.omega_rad_s, vr * op.mu);
            let rr = &self.root;
            for j in 0..nm {
                out.q[j] -=
                    (a.az0 * rr.rz[j] + a.az1 * rr.rz1[j] + a.at0 * rr.rt[j] + a.at1 * rr.rt1[j])
                        / om2;
            }
        }
        // Pitch-link free play: the modes carry the linear control spring K theta; the dead
        // band carries K (theta - clamp(theta)), so the difference K clamp(theta) acts as an
        // applied moment through the pitch-link rotation's modal shape.
        let rr = &self.root;
        if rr.freeplay_rad > 0.0 {
            let theta = rr.pitch_link_rotation(q);
            let m =
                rr.control_stiffness_n_m_per_rad * theta.clamp(-rr.freeplay_rad, rr.freeplay_rad);
            for j in 0..nm {
                out.q[j] += m * (rr.root_twist[j] + rr.tan_delta3 * rr.flap_slope[j]) / om2;
            }
        }
        out
    }
}

/// The segment ends of the blade's aerodynamic quadrature on [start, tip]: `segments` segments
/// (more only when the required ends need them, one segment between each pair), even in a
/// parameter t that is uniform over the inner two thirds of the span and quadratic toward the
/// tip, 1 - r ~ (1 - t)^2. Prandtl's tip loss goes as sqrt(1 - r) at the tip, which a uniform
/// composite Gauss rule integrates to O(h^1.5) only; segments shortening as (1 - t)^2 make it
/// third order there (the Gauss points stay in r; in t with dr/dt weights it would be fourth).
/// Measured on seed 002's S-76 at mu = 0.38, 16 stations against 128: the 4/rev vertical
/// shear 0.25 % off (1.3 % on uniform segments), the sine cyclic 0.005 deg (0.06), the
/// 3/rev-flap case's 4/rev shear 1.4 % (6 %). A grading over the whole span
/// (r = sin(pi t / 2), 1.57 times the uniform spacing at the root) was as accurate but cost
/// the dynamic-stall cases of the main job 1.5 times the periodic evaluations (the retreating
/// side's stall on fewer inboard stations); this one costs what uniform segments did.
/// `required` ends inside (start, tip) (device edges, a lift cutoff) are kept exactly, and the
/// segments are shared among the intervals between them in proportion to their length in t
/// (largest remainder), so a device moves the stations without adding any.
pub fn span_segments(start: f64, tip: f64, required: &[f64], segments: usize) -> Vec<f64> {
    let span = tip - start;
    // No span (or not a number): no segments.
    if span.is_nan() || span <= 1e-9 {
        return Vec::new();
    }
    // Uniform in the inner part (spacing 4/3 of an even division), quadratic toward the tip:
    // r = start + span a t for t <= 1/2, start + span (1 - b (1 - t)^2) beyond, a = 4/3 and
    // b = 4/3 (continuous with its slope at t = 1/2).
    const T0: f64 = 0.5;
    let (a, b) = (2.0 / (1.0 + T0), 1.0 / (1.0 - T0 * T0));
    let to_t = |r: f64| {
        let x = ((r - start) / span).clamp(0.0, 1.0);
        if x <= a * T0 {
            x / a
        } else {
            1.0 - ((1.0 - x) / b).sqrt()
        }
    };
    let to_r = |t: f64| {
        start
            + span
                * if t <= T0 {
                    a * t
                } else {
                    1.0 - b * (1.0 - t) * (1.0 - t)
                }
    };
    // The ends as (t, r): r exact for the required ones.
    let mut ends: Vec<(f64, f64)> = (required.iter())
        .filter(|&&r| r > start + 1e-9 && r < tip - 1e-9)
        .map(|&r| (to_t(r), r))
        .collect();
    ends.extend([(0.0, start), (1.0, tip)]);
    ends.sort_by(|a, b| a.1.total_cmp(&b.1));
    ends.dedup_by(|a, b| (a.1 - b.1).abs() < 1e-9);
    let intervals = ends.len() - 1;
    let total = segments.max(intervals);
    // Each interval one segment, the rest by largest remainder of its share of t.
    let share: Vec<f64> = (ends.windows(2))
        .map(|w| (w[1].0 - w[0].0) * total as f64)
        .collect();
    let mut count: Vec<usize> = share.iter().map(|s| (s.floor() as usize).max(1)).collect();
    // Floors of at least one can overshoot: take from the interval with most to spare (never
    // below one); short, add to the one with the largest remainder.
    loop {
        let sum: usize = count.iter().sum();
        let spare = |i: usize| count[i] as f64 - share[i];
        let pick = |over: bool| {
            (0..intervals)
                .filter(|&i| !over || count[i] > 1)
                .max_by(|&a, &b| {
                    let (x, y) = (spare(a), spare(b));
                    if over {
                        x.total_cmp(&y)
                    } else {
                        y.total_cmp(&x)
                    }
                })
                .expect("an interval to adjust")
        };
        match sum.cmp(&total) {
            std::cmp::Ordering::Greater => {
                let i = pick(true);
                count[i] -= 1;
            }
            std::cmp::Ordering::Less => {
                let i = pick(false);
                count[i] += 1;
            }
            std::cmp::Ordering::Equal => break,
        }
    }
    let mut r = vec![start];
    for (w, &n) in ends.windows(2).zip(&count) {
        let ((t0, _), (t1, r1)) = (w[0], w[1]);
        r.extend((1..n).map(|j| to_r(t0 + (t1 - t0) * j as f64 / n as f64)));
        r.push(r1);
    }
    r
}

/// Blade 1 of the SH-60 preset in its modes of `mo`, 16 aerodynamic stations, no faults: the
/// blade the unit tests of the dynamics share.
#[cfg(test)]
pub(crate) fn sh60_modal_blade(
    aero: &AeroOptions,
    mo: &crate::structure::modes::ModeOptions,
) -> ModalBlade {
    let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
    let modes = crate::structure::modes::blade_modes(&rotor.blades[0], mo).unwrap();
    ModalBlade::new(
        &rotor.blades[0],
        &modes,
        rotor.radius_m,
        rotor.num_blades(),
        &rotor.airfoils,
        aero,
        &Default::default(),
        16,
    )
    .unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::inflow::{InflowField, InflowKind};
    use crate::structure::modes::{ModeOptions, blade_modes};

    /// The gyroscopic forces do no work (issue 13, defect 5): with the air removed (density 0)
    /// the forces that depend on the rates are the Coriolis pair alone, and their power
    /// sum_j q'_j Q_j vanishes for any state, to rounding (measured 1e-16 of the largest
    /// single-term power). With the in-plane term alone (the model before its lag-to-flap
    /// counterpart) the power is of the order of the terms themselves.
    #[test]
    fn coriolis_forces_do_no_work() {
        let mut mo = ModeOptions::at(27.0).count(6);
        mo.beam.collective_rad = 8f64.to_radians();
        let aero = AeroOptions {
            density_kg_m3: 0.0,
            ..AeroOptions::default()
        };
        let blade = sh60_modal_blade(&aero, &mo);
        assert_eq!(blade.omega_rad_s, 27.0, "the preset's rotor speed");
        let op = Operating {
            mu: 0.2,
            theta0_rad: 8f64.to_radians(),
            theta1c_rad: 0.0,
            theta1s_rad: 0.0,
            inflow: InflowField::momentum(InflowKind::Uniform, 0.006, 0.2, 0.0),
            hub: None,
        };
        let m = blade.modes;
        let mut checked = 0;
        for seed in 0..20u64 {
            // Deterministic pseudo-random states of the size of a blade's response.
            let r = |i: u64| {
                let x = (seed * 7919 + i * 104_729) % 1000;
                (x as f64 / 1000.0 - 0.5) * 0.2
            };
            let q: Vec<f64> = (0..m as u64).map(r).collect();
            let qp: Vec<f64> = (0..m as u64).map(|i| r(i + 31)).collect();
            let psi = seed as f64 * 0.37;
            let (with, _, _) = blade.forces_at(psi, &q, &qp, &op, None);
            let (without, _, _) = blade.forces_at(psi, &q, &vec![0.0; m], &op, None);
            let power: f64 = (0..m).map(|j| qp[j] * (with.q[j] - without.q[j])).sum();
            // The scale of the in-plane term's power, which is not zero alone.
            let mut one_sided = 0.0f64;
            for j in 0..m {
                for a in 0..m {
                    for b in 0..m {
                        one_sided += qp[j] * blade.coriolis[(j * m + a) * m + b] * q[a] * qp[b];
                    }
                }
            }
            assert!(
                one_sided.abs() > 1e-8,
                "the test state must excite the term"
            );
            assert!(
                power.abs() < 1e-12 * one_sided.abs().max(1e-6),
                "seed {seed}: power {power:e} against {one_sided:e}"
            );
            checked += 1;
        }
        assert_eq!(checked, 20);
    }

    /// The graded segments integrate a tip-loss-like integrand, r^2 sqrt(1 - r) on [0, 1]
    /// (exact: B(3, 3/2) = 16/105), at third order, where uniform segments manage 1.5
    /// (composite 2-point Gauss; measured relative errors on 8, 16, 32 segments: graded 2.5e-4,
    /// 3.2e-5, 4.1e-6; uniform 2.2e-3, 7.6e-4, 2.7e-4).
    #[test]
    fn graded_segments_integrate_a_square_root_tip_at_third_order() {
        let gauss = |b: &[f64]| -> f64 {
            let g = 1.0 / 3f64.sqrt();
            (b.windows(2))
                .map(|w| {
                    let (m, h) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
                    [-g, g]
                        .iter()
                        .map(|x| {
                            let r: f64 = m + h * x;
                            h * r * r * (1.0 - r).sqrt()
                        })
                        .sum::<f64>()
                })
                .sum()
        };
        let exact = 16.0 / 105.0;
        let err = |n: usize| (gauss(&span_segments(0.0, 1.0, &[], n)) / exact - 1.0).abs();
        let (e8, e16, e32) = (err(8), err(16), err(32));
        assert!(e8 < 3e-4, "{e8:e}");
        assert!(e8 / e16 > 6.0 && e16 / e32 > 6.0, "{e8:e} {e16:e} {e32:e}");
        let uniform: Vec<f64> = (0..=8).map(|i| i as f64 / 8.0).collect();
        assert!((gauss(&uniform) / exact - 1.0).abs() > 5.0 * e8);
    }

    /// Required ends (device edges, a lift cutoff) are segment ends exactly, and the segments
    /// are shared among the intervals: as many as asked while the ends allow, one between each
    /// pair of ends otherwise; always increasing from `start` to the tip.
    #[test]
    fn required_ends_move_the_segments_without_adding_any() {
        let (a, b) = (1.0, 7.0);
        let plain = span_segments(a, b, &[], 8);
        assert_eq!(plain.len(), 9);
        assert!(plain[0] == a && plain[8] == b);
        // Even over the inner two thirds, then shorter toward the tip.
        let w: Vec<f64> = plain.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(w.windows(2).all(|p| p[1] < p[0] + 1e-12), "{w:?}");
        assert!((w[0] - w[3]).abs() < 1e-12 && w[7] < 0.25 * w[0], "{w:?}");
        let edges = [5.69976, 6.37032, 0.5, 7.5, 6.37032];
        let s = span_segments(a, b, &edges, 8);
        assert_eq!(s.len(), 9, "{s:?}");
        for e in &edges[..2] {
            assert!(s.contains(e), "{e} in {s:?}");
        }
        assert!(s.windows(2).all(|w| w[1] > w[0]), "{s:?}");
        let many: Vec<f64> = (1..12).map(|i| a + 0.5 * i as f64).collect();
        let s = span_segments(a, b, &many, 8);
        assert_eq!(s.len(), 13, "{s:?}");
        assert!(s.windows(2).all(|w| w[1] > w[0]), "{s:?}");
        assert_eq!(span_segments(a, b, &[], 1), vec![a, b]);
        // No span, a reversed one, or not a number: no segments.
        assert!(span_segments(b, b, &[], 8).is_empty());
        assert!(span_segments(b, a, &[3.0], 8).is_empty());
        assert!(span_segments(a, f64::NAN, &[], 8).is_empty());
    }

    /// A device over the tip element keeps all of its span (issue 13, defect 1): the 5 deg
    /// damaged flap of seed 000 on 0.94-1.0 R. Before, the stations stopped at the tip-loss
    /// radius 0.97 R, which kept 48 % of its r^2-weighted span. The stations that carry it
    /// integrate r^2 over its span exactly (two-point Gauss is exact for cubics; to 1e-12).
    #[test]
    fn a_device_at_the_tip_keeps_its_whole_span() {
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let r = rotor.radius_m;
        let tab: crate::fault::Fault = "tab:5deg".parse().unwrap();
        let inc = tab.aero_increments(r);
        let (a, b) = inc.devices[0].span_m();
        assert!((a / r - 0.94).abs() < 1e-9 && (b / r - 1.0).abs() < 1e-9);
        let modes = blade_modes(
            &rotor.blades[0],
            &ModeOptions::at(rotor.omega_rad_s).count(4),
        )
        .unwrap();
        for tip_loss in [TipLoss::Prandtl, TipLoss::Cutoff { b: 0.97 }] {
            let aero = AeroOptions {
                tip_loss,
                ..AeroOptions::default()
            };
            let blade = ModalBlade::new(
                &rotor.blades[0],
                &modes,
                r,
                rotor.num_blades(),
                &rotor.airfoils,
                &aero,
                &inc,
                16,
            )
            .unwrap();
            let carried: f64 = (blade.stations.iter())
                .filter(|s| !s.devices.is_empty())
                .map(|s| s.weight_m * s.r_m * s.r_m)
                .sum();
            let whole = (b.powi(3) - a.powi(3)) / 3.0;
            assert!(
                (carried / whole - 1.0).abs() < 1e-12,
                "{tip_loss:?}: {carried} of {whole}"
            );
        }
    }

    /// Prandtl's factor in hover removes the lift of a cutoff at B = 1 - (2 ln 2 / N_b) lambda
    /// (the integral of 1 - F over the span with r sin phi = lambda, which is ln 2 times
    /// 2 lambda / N_b): for four blades at lambda = 0.08, 0.9723. The exact factor (with
    /// r sin phi = r lambda / sqrt(lambda^2 + r^2)) integrated by the midpoint rule on 200,000
    /// strips differs from that by the r / sqrt(lambda^2 + r^2) factor near the tip: measured
    /// 0.9725, held to 5e-4.
    #[test]
    fn prandtl_tip_loss_in_hover_is_the_classical_b() {
        let (nb, lambda) = (4, 0.08);
        let n = 200_000;
        let lost: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) / n as f64;
                1.0 - TipLoss::Prandtl.lift_factor(nb, r, lambda, r)
            })
            .sum::<f64>()
            / n as f64;
        let b = 1.0 - lost;
        let expected = 1.0 - 2.0 * std::f64::consts::LN_2 * lambda / nb as f64;
        assert!((b - expected).abs() < 5e-4, "B {b} against {expected}");
        // Full lift inboard (at mid-span 1 - (2 / pi) exp(-12.6) = 1 - 2e-6), none at the tip,
        // and no NaN without through-flow.
        assert!((TipLoss::Prandtl.lift_factor(nb, 0.5, lambda, 0.5) - 1.0).abs() < 1e-5);
        assert_eq!(TipLoss::Prandtl.lift_factor(nb, 1.0, lambda, 1.0), 0.0);
        assert_eq!(TipLoss::Prandtl.lift_factor(nb, 0.99, 0.0, 0.99), 1.0);
        assert_eq!(
            TipLoss::Cutoff { b: 0.97 }.lift_factor(nb, 0.98, lambda, 0.98),
            0.0
        );
    }
}
