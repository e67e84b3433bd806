//! Free-vortex wake: every blade trails one tip vortex whose geometry is relaxed in the rotor's
//! periodic frame, and the velocity the wake induces at the blades is the inflow field.
//!
//! Geometry (Leishman, Bhagwat & Bagai 2002, J. Aircraft 39(5), the review of free-vortex
//! filament methods; docs/references.md section 8). Lengths over R, velocities over Omega R,
//! time as azimuth. In the hub frame (x downstream, the blade's psi = 0; y to the advancing
//! side; z up) the marker of blade b's tip vortex at wake age zeta, when the blade stands at
//! azimuth psi, moves as
//!
//!   d r / d psi + d r / d zeta = V_inf + v(r),   r(psi, 0) = the blade's tip at psi,
//!
//! with V_inf = (mu, 0, -mu tan alpha_s) and v the velocity every vortex induces there. The
//! scheme is the relaxation one (Scully 1975, the free wake of seed 000's code): the velocities
//! of the current geometry, integrated along each characteristic (psi and zeta advancing
//! together) by the trapezoidal rule from the blade's tip, give a new geometry, and the
//! geometry moves a fraction `relaxation` of the way to it; periodicity in psi holds by
//! construction (every index is modulo the revolution). Markers older than `free_turns` move
//! with the last free one (the far wake). Each blade has its own geometry and its own
//! circulation, so a dissimilar blade changes the wake; with identical blades the geometry of
//! one blade is every blade's and only its markers are computed, and a dissimilar rotor from
//! cold relaxes the blades' mean wake first.
//!
//! Vortices. Each blade's horseshoe of its peak bound circulation (the largest of the radial
//! bins' means the force evaluation reports): the free tip vortex from the tip, the bound
//! vortex along the blade, and a root vortex of the opposite circulation from the root cutout,
//! undistorted (convected by the free stream and the trim point's mean induced inflow). Straight
//! segments between markers, the Biot-Savart law desingularised with Vatistas' n = 2 core
//! (Vatistas, Kozel & Mih 1991: v_theta = Gamma r / (2 pi sqrt(r_c^4 + r^4))), whose radius
//! grows with age after Squire (r_c^2 = r_0^2 + 4 alpha_L delta nu zeta / Omega,
//! alpha_L = 1.25643, delta = 1 + a_1 Gamma / nu; Bhagwat & Leishman 2000). A segment's
//! circulation is the blade's when it was trailed. The wake ends at `turns` revolutions of age.
//!
//! The field. At every azimuth step and for every blade the induced velocity is summed at its
//! radial stations; the blade's own tip and root vortices younger than [`NEAR_WAKE_DEG`] are
//! left out there (the near wake's effect at the blade is the tip loss the blade elements
//! already apply). The field the blades see is the blades' mean at each azimuth (one field for
//! all blades: the [`super::inflow::Inflow`] contract has no blade index), interpolated
//! periodically (Catmull-Rom) in azimuth and linearly in radius.
//!
//! Coupling with the trim. The trim closes the mean inflow with momentum theory through its own
//! unknown; this model supplies the field's shape about that mean and, through the induced-power
//! factor it measures (the factor that makes Glauert's inflow equal the wake's mean), the mean
//! itself. [`InflowModel::relax`] is called by the case after each converged trim: the wake is
//! relaxed with the trimmed blades' circulation and tip motion, and the trim is repeated until
//! the field changes by less than the stated tolerance. The first trim flies Drees' field (or
//! the field of the wake a neighbouring case left, [`InflowModel::start_from`]).
//!
//! Where it holds: advance ratios of [`MIN_ADVANCE_RATIO`] and above. Not modelled: the
//! vorticity trailed inboard of the peak (lumped into the root vortex), without which a
//! hovering rotor's tip vortex does not descend and the wake's inflow runs away at low speed
//! (docs/validation.md section 7, the targeted run; hence the refusal); the shed wake (the tip
//! vortex's varying strength is not balanced by shed vorticity); each blade's own field (the
//! blades' mean is applied); a far wake beyond `turns`.

use std::f64::consts::PI;
use std::sync::Arc;

use rayon::prelude::*;

use super::inflow::{Drees, Inflow, InflowField, InflowModel, InflowPoint, WakeLoads, glauert};

/// Lamb's constant of the Lamb-Oseen vortex (core radius growth).
const LAMB_ALPHA: f64 = 1.25643;

/// Kinematic viscosity of air, m^2/s (ISA sea level).
const NU_AIR_M2_S: f64 = 1.46e-5;

/// The age below which a blade's own tip vortex is left out of the field at that blade, deg
/// (at least one step; the root vortex's first segment, two steps, likewise).
pub const NEAR_WAKE_DEG: f64 = 15.0;

/// The lowest advance ratio the wake flies (module docs, and docs/validation.md section 7).
pub const MIN_ADVANCE_RATIO: f64 = 0.1;

/// Radial stations of the field.
const FIELD_RADII: usize = 24;

/// The wake's resolution and vortex model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WakeOptions {
    /// Azimuth and wake-age step, deg (rounded so that a revolution holds a whole number of
    /// steps, a multiple of the blade count).
    pub step_deg: f64,
    /// Wake age at which the tip vortices end, revolutions.
    pub turns: f64,
    /// Wake age up to which the markers are free, revolutions; older ones move with the last
    /// free marker (the far wake).
    pub free_turns: f64,
    /// Core radius at the vortex's birth, in tip chords.
    pub core_chords: f64,
    /// Squire's eddy-viscosity coefficient a_1 (delta = 1 + a_1 Gamma / nu).
    pub squire: f64,
    /// Fraction of the way to the new geometry each relaxation sweep moves.
    pub relaxation: f64,
    /// The coupled loop stops when the field moves by less than this fraction of the mean
    /// induced inflow between two trims.
    pub tolerance: f64,
}

impl Default for WakeOptions {
    fn default() -> Self {
        WakeOptions {
            step_deg: 15.0,
            turns: 4.0,
            free_turns: 1.0,
            core_chords: 2.0,
            squire: 6.5e-5,
            relaxation: 0.5,
            tolerance: 5e-3,
        }
    }
}

impl WakeOptions {
    /// Why these options cannot make a wake, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        // Each key with its range, as the message prints it; the relaxation's excludes zero.
        let ranges = [
            ("wake step", "deg", self.step_deg, 1.0, 45.0, "[1, 45]"),
            ("wake turns", "", self.turns, 0.5, 40.0, "[0.5, 40]"),
            (
                "wake free turns",
                "",
                self.free_turns,
                0.25,
                40.0,
                "[0.25, 40]",
            ),
            (
                "wake core",
                "chords",
                self.core_chords,
                1e-3,
                5.0,
                "[0.001, 5]",
            ),
            ("Squire's a1", "", self.squire, 0.0, 1e-2, "[0, 0.01]"),
            (
                "wake relaxation",
                "",
                self.relaxation,
                f64::MIN_POSITIVE,
                1.0,
                "(0, 1]",
            ),
            (
                "wake tolerance",
                "",
                self.tolerance,
                1e-6,
                0.5,
                "[1e-6, 0.5]",
            ),
        ];
        for (name, unit, v, lo, hi, range) in ranges {
            if !(v.is_finite() && v >= lo && v <= hi) {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                return Err(format!("{name} {v}{unit}: must be in {range}"));
            }
        }
        Ok(())
    }

    /// Azimuth steps per revolution for `nb` blades: 360 / step rounded to a multiple of nb.
    pub fn steps_per_rev(&self, nb: usize) -> usize {
        let n = (360.0 / self.step_deg).round().max(1.0) as usize;
        n.div_ceil(nb.max(1)) * nb.max(1)
    }
}

/// Velocity induced at `p` by straight vortex segments from `a` to `b` with circulation
/// `gamma` and squared core radius `rc2` (Vatistas n = 2), in the units of the inputs
/// (circulation over length gives velocity), summed over the segments.
pub fn segments_velocity(p: [f64; 3], segs: &Segments, range: std::ops::Range<usize>) -> [f64; 3] {
    let (mut u, mut v, mut w) = (0.0, 0.0, 0.0);
    for s in range {
        let (r1x, r1y, r1z) = (p[0] - segs.ax[s], p[1] - segs.ay[s], p[2] - segs.az[s]);
        let (r2x, r2y, r2z) = (p[0] - segs.bx[s], p[1] - segs.by[s], p[2] - segs.bz[s]);
        let (r0x, r0y, r0z) = (r1x - r2x, r1y - r2y, r1z - r2z);
        let cx = r1y * r2z - r1z * r2y;
        let cy = r1z * r2x - r1x * r2z;
        let cz = r1x * r2y - r1y * r2x;
        let c2 = cx * cx + cy * cy + cz * cz;
        let l2 = r0x * r0x + r0y * r0y + r0z * r0z;
        let n1 = (r1x * r1x + r1y * r1y + r1z * r1z).sqrt();
        let n2 = (r2x * r2x + r2y * r2y + r2z * r2z).sqrt();
        if n1 < 1e-12 || n2 < 1e-12 || l2 < 1e-24 {
            continue;
        }
        let k = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2;
        // h^2 = |r1 x r2|^2 / l^2; v = G/(4 pi) (r1 x r2) k / (l^2 sqrt(rc^4 + h^4)).
        let h2 = c2 / l2;
        let f = segs.gamma[s] * k / (4.0 * PI * l2 * (segs.rc2[s] * segs.rc2[s] + h2 * h2).sqrt());
        u += f * cx;
        v += f * cy;
        w += f * cz;
    }
    [u, v, w]
}

/// Vortex segments, structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct Segments {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub az: Vec<f64>,
    pub bx: Vec<f64>,
    pub by: Vec<f64>,
    pub bz: Vec<f64>,
    pub gamma: Vec<f64>,
    pub rc2: Vec<f64>,
}

impl Segments {
    pub fn push(&mut self, a: [f64; 3], b: [f64; 3], gamma: f64, rc2: f64) {
        self.ax.push(a[0]);
        self.ay.push(a[1]);
        self.az.push(a[2]);
        self.bx.push(b[0]);
        self.by.push(b[1]);
        self.bz.push(b[2]);
        self.gamma.push(gamma);
        self.rc2.push(rc2);
    }
    fn clear(&mut self) {
        for v in [
            &mut self.ax,
            &mut self.ay,
            &mut self.az,
            &mut self.bx,
            &mut self.by,
            &mut self.bz,
            &mut self.gamma,
            &mut self.rc2,
        ] {
            v.clear();
        }
    }
    pub fn len(&self) -> usize {
        self.ax.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ax.is_empty()
    }
}

/// What the wake is made of at one relaxation: the rotor and its blades' loads, nondimensional.
#[derive(Clone, Debug)]
struct Drive {
    nb: usize,
    /// Steps per revolution, and wake ages (segments per filament).
    n: usize,
    nz: usize,
    /// Per blade and azimuth step: peak bound circulation over Omega R^2 (the largest of the
    /// radial bins' means), tip height over R.
    gamma: Vec<Vec<f64>>,
    tip_z: Vec<Vec<f64>>,
    /// Squared core radius per segment age, over R^2.
    rc2: Vec<f64>,
    /// Free stream over Omega R in the hub frame.
    v_inf: [f64; 3],
    /// Whether every blade has the same loads (one geometry serves all).
    alike: bool,
    root: f64,
    /// The trim point's mean induced inflow (the root vortices' descent).
    lambda_i: f64,
    /// The markers whose velocity is computed (ages 0..=nfree); older ones move with the last.
    nfree: usize,
}

/// A relaxed wake: marker positions per blade, azimuth and age.
#[derive(Clone, Debug)]
pub struct WakeGeometry {
    pub blades: usize,
    /// Azimuth steps per revolution.
    pub steps: usize,
    /// Markers per filament (ages 0..=segments).
    pub markers: usize,
    /// Positions over R, hub frame, index ((b * steps + a) * markers + j).
    pub pos: Vec<[f64; 3]>,
}

impl WakeGeometry {
    fn at(&self, b: usize, a: usize, j: usize) -> [f64; 3] {
        self.pos[(b * self.steps + a) * self.markers + j]
    }
    /// Blade `b`'s tip vortex (markers by age) when the blade is at azimuth step `a`.
    pub fn filament(&self, b: usize, a: usize) -> &[[f64; 3]] {
        let i = (b * self.steps + a) * self.markers;
        &self.pos[i..i + self.markers]
    }
}

/// The shape of the field about its mean on the azimuth-radius grid.
#[derive(Debug)]
pub struct WakeTable {
    /// Steps per revolution.
    n: usize,
    root: f64,
    /// Radial spacing of the stations (midpoints of equal strips from the root to the tip).
    h: f64,
    /// Values, row per azimuth step, FIELD_RADII columns.
    values: Vec<f64>,
}

impl WakeTable {
    fn radius(root: f64, k: usize) -> f64 {
        root + (k as f64 + 0.5) * (1.0 - root) / FIELD_RADII as f64
    }

    /// The value at r/R, psi: periodic Catmull-Rom in azimuth, linear in radius (held beyond
    /// the outermost stations).
    pub fn value(&self, r: f64, psi: f64) -> f64 {
        let u = (psi / (2.0 * PI)).rem_euclid(1.0) * self.n as f64;
        let i = (u.floor() as usize).min(self.n - 1);
        let t = u - i as f64;
        let x = ((r - self.root) / self.h - 0.5).clamp(0.0, (FIELD_RADII - 1) as f64);
        let k = (x.floor() as usize).min(FIELD_RADII - 2);
        let s = x - k as f64;
        let at = |a: usize| {
            let row = &self.values[(a % self.n) * FIELD_RADII..];
            row[k] * (1.0 - s) + row[k + 1] * s
        };
        let (p0, p1, p2, p3) = (at(i + self.n - 1), at(i), at(i + 1), at(i + 2));
        let t2 = t * t;
        let t3 = t2 * t;
        0.5 * (2.0 * p1
            + (p2 - p0) * t
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
            + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3)
    }
}

/// The field a trim point flies: its mean total inflow plus the wake's shape.
#[derive(Debug)]
struct ShapedField {
    lambda: f64,
    lambda_i: f64,
    shape: Arc<WakeTable>,
}

impl Inflow for ShapedField {
    fn ratio(&self, r: f64, psi: f64) -> f64 {
        self.lambda + self.shape.value(r, psi)
    }
    fn induced_mean(&self) -> f64 {
        self.lambda_i
    }
    fn mean(&self) -> f64 {
        self.lambda
    }
}

/// What a relaxation leaves: the geometry, the field's shape, the induced-power factor.
#[derive(Clone, Debug)]
struct Relaxed {
    geometry: WakeGeometry,
    shape: Arc<WakeTable>,
    /// The field itself (total inflow) on the grid, to measure the next change.
    field: Vec<f64>,
    kappa: f64,
    /// The field's least-squares fit lambda_0 + r (lambda_1c cos psi + lambda_1s sin psi) and
    /// the RMS of what the fit leaves.
    fit: [f64; 4],
    sweeps: usize,
    passes: usize,
}

/// The free-vortex wake as an inflow model (module docs).
#[derive(Clone, Debug)]
pub struct FreeWake {
    /// The rotor's induced-power factor, for the trims before the first relaxation.
    pub kappa: f64,
    pub options: WakeOptions,
    state: Option<Relaxed>,
}

/// What a case reports of its wake.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WakeSummary {
    /// Relaxations (one after every trim of the case) and geometry sweeps in all.
    pub passes: usize,
    pub sweeps: usize,
    /// The induced-power factor the wake's mean inflow gives.
    pub kappa: f64,
    /// The field's least-squares fit by a linear field, lambda_0 + r (lambda_1c cos psi +
    /// lambda_1s sin psi) over the disk (area-weighted), and the RMS of what that fit leaves
    /// (the higher harmonics, the radial shape) over the mean induced inflow.
    pub lambda_0: f64,
    pub lambda_1c: f64,
    pub lambda_1s: f64,
    pub nonlinear_rms: f64,
    /// Distinct wake geometries relaxed: 1 when the blades are identical (one serves all),
    /// else one per blade.
    pub blades: usize,
    /// Blade 1's tip vortex at the blade's azimuth 0 (downstream): markers by age, over R.
    pub tip_vortex: Vec<[f64; 3]>,
    /// Age step of the markers, deg.
    pub step_deg: f64,
}

impl FreeWake {
    pub fn new(kappa: f64, options: WakeOptions) -> Self {
        FreeWake {
            kappa,
            options,
            state: None,
        }
    }

    /// The relaxed geometry (none before the first relaxation).
    pub fn geometry(&self) -> Option<&WakeGeometry> {
        self.state.as_ref().map(|s| &s.geometry)
    }

    fn kappa_now(&self) -> f64 {
        self.state.as_ref().map_or(self.kappa, |s| s.kappa)
    }

    fn drive(&self, at: &InflowPoint, loads: &WakeLoads) -> Drive {
        let nb = loads.circulation_m2_s.len();
        let n = self.options.steps_per_rev(nb);
        let nz = ((self.options.turns * n as f64).round() as usize).max(1);
        let r = loads.radius_m;
        let om = loads.omega_rad_s;
        // Linear interpolation of a periodic history of m samples to the n steps.
        fn resample<T: Copy>(v: &[T], n: usize, lerp: impl Fn(T, T, f64) -> T) -> Vec<T> {
            let m = v.len();
            (0..n)
                .map(|a| {
                    let u = a as f64 * m as f64 / n as f64;
                    let i = u.floor() as usize % m;
                    lerp(v[i], v[(i + 1) % m], u - u.floor())
                })
                .collect()
        }
        let scale = 1.0 / (om * r * r);
        let peak = |g: &[f64; crate::dynamics::model::CIRCULATION_BINS]| {
            g.iter().copied().fold(f64::MIN, f64::max)
        };
        let gamma: Vec<Vec<f64>> = (loads.circulation_m2_s.iter())
            .map(|g| {
                let p: Vec<f64> = g.iter().map(peak).collect();
                resample(&p, n, |p, q, t| (p * (1.0 - t) + q * t) * scale)
            })
            .collect();
        let tip_z: Vec<Vec<f64>> = (loads.tip_flap_m.iter())
            .map(|z| resample(z, n, |p, q, t| (p * (1.0 - t) + q * t) / r))
            .collect();
        let alike =
            gamma.windows(2).all(|w| w[0] == w[1]) && tip_z.windows(2).all(|w| w[0] == w[1]);
        // Squire's core growth with the blades' mean tip-vortex circulation.
        let samples = (loads
            .circulation_m2_s
            .iter()
            .map(|g| g.len())
            .sum::<usize>())
        .max(1);
        let g_mean = (loads.circulation_m2_s.iter())
            .flat_map(|g| g.iter())
            .map(|x| peak(x).abs())
            .sum::<f64>()
            / samples as f64;
        let delta = 1.0 + self.options.squire * g_mean / NU_AIR_M2_S;
        let rc0 = self.options.core_chords * loads.tip_chord_m / r;
        let dz = 2.0 * PI / n as f64;
        let rc2 = (0..nz)
            .map(|j| {
                let zeta = (j as f64 + 0.5) * dz;
                rc0 * rc0 + 4.0 * LAMB_ALPHA * delta * NU_AIR_M2_S * zeta / (om * r * r)
            })
            .collect();
        Drive {
            nb,
            n,
            nz,
            gamma,
            tip_z,
            rc2,
            v_inf: [at.mu, 0.0, -at.mu * at.alpha_s.tan()],
            alike,
            root: loads.root_cutout,
            lambda_i: at.lambda - at.mu * at.alpha_s.tan(),
            nfree: ((self.options.free_turns.min(self.options.turns) * n as f64).round() as usize)
                .max(1),
        }
    }
}

impl Drive {
    /// The same rotor with every blade at the blades' mean circulation and tip height.
    fn blade_mean(&self) -> Drive {
        let nb = self.nb as f64;
        let mean = |v: &[Vec<f64>]| -> Vec<f64> {
            (0..self.n)
                .map(|a| v.iter().map(|b| b[a]).sum::<f64>() / nb)
                .collect()
        };
        Drive {
            gamma: vec![mean(&self.gamma); self.nb],
            tip_z: vec![mean(&self.tip_z); self.nb],
            alike: true,
            ..self.clone()
        }
    }
}

/// Blade b's azimuth step at time step i (blade 1 at step i).
fn blade_step(d: &Drive, b: usize, i: usize) -> usize {
    (i + b * d.n / d.nb) % d.n
}

/// The tip of blade b at azimuth step a, over R.
fn tip(d: &Drive, b: usize, a: usize) -> [f64; 3] {
    let psi = 2.0 * PI * a as f64 / d.n as f64;
    [psi.cos(), psi.sin(), d.tip_z[b][a]]
}

/// The segments of every vortex at time step i. Layout: the tip vortices (blade by blade,
/// `nz` segments each, young to old), then the bound vortices (one segment per blade, root to
/// tip), then the root vortices (blade by blade, [`root_segments`] each, young to old, the
/// opposite circulation): each blade's horseshoe of its peak bound circulation.
fn segments_at(d: &Drive, g: &WakeGeometry, i: usize, out: &mut Segments) {
    out.clear();
    let shed = |b: usize, a: usize, k: usize| d.gamma[b][(a + d.n - k % d.n) % d.n];
    for b in 0..d.nb {
        let a = blade_step(d, b, i);
        let gb = if d.alike { 0 } else { b };
        for j in 0..d.nz {
            // Trailed half a step before the marker of age j + 1/2 left the tip.
            let gamma = 0.5 * (shed(b, a, j) + shed(b, a, j + 1));
            out.push(g.at(gb, a, j), g.at(gb, a, j + 1), gamma, d.rc2[j]);
        }
    }
    for b in 0..d.nb {
        let a = blade_step(d, b, i);
        let t = tip(d, b, a);
        out.push(t.map(|c| c * d.root), t, d.gamma[b][a], d.rc2[0]);
    }
    for b in 0..d.nb {
        let a = blade_step(d, b, i);
        for j in (0..d.nz).step_by(ROOT_STRIDE) {
            let j1 = (j + ROOT_STRIDE).min(d.nz);
            let gamma = 0.5 * (shed(b, a, j) + shed(b, a, j1));
            out.push(
                root_marker(d, b, a, j),
                root_marker(d, b, a, j1),
                -gamma,
                d.rc2[j],
            );
        }
    }
}

/// Ages per segment of the root vortices.
const ROOT_STRIDE: usize = 2;

/// Segments of one root vortex.
fn root_segments(d: &Drive) -> usize {
    d.nz.div_ceil(ROOT_STRIDE)
}

/// Index of blade b's root vortex's first segment in [`segments_at`]'s layout.
fn root_start(d: &Drive, b: usize) -> usize {
    d.nb * (d.nz + 1) + b * root_segments(d)
}

/// Blade b's root vortex at age step j when the blade is at azimuth step a: trailed from the
/// root and convected, undistorted, by the free stream and the mean induced inflow.
fn root_marker(d: &Drive, b: usize, a: usize, j: usize) -> [f64; 3] {
    let t = tip(d, b, (a + d.n - j % d.n) % d.n);
    let zeta = 2.0 * PI * j as f64 / d.n as f64;
    [
        d.root * t[0] + d.v_inf[0] * zeta,
        d.root * t[1] + d.v_inf[1] * zeta,
        d.root * t[2] + (d.v_inf[2] - d.lambda_i) * zeta,
    ]
}

/// The undistorted (rigid) wake: each marker convected from its release by the free stream and
/// the momentum induced velocity `lambda_i` (down).
fn rigid(d: &Drive, lambda_i: f64) -> WakeGeometry {
    let nbg = if d.alike { 1 } else { d.nb };
    let m = d.nz + 1;
    let mut pos = Vec::with_capacity(nbg * d.n * m);
    for b in 0..nbg {
        for a in 0..d.n {
            for j in 0..m {
                let zeta = 2.0 * PI * j as f64 / d.n as f64;
                let t = tip(d, b, (a + d.n - j % d.n) % d.n);
                pos.push([
                    t[0] + d.v_inf[0] * zeta,
                    t[1] + d.v_inf[1] * zeta,
                    t[2] + (d.v_inf[2] - lambda_i) * zeta,
                ]);
            }
        }
    }
    WakeGeometry {
        blades: nbg,
        steps: d.n,
        markers: m,
        pos,
    }
}

/// One relaxation sweep: velocities at every marker of the current geometry, integrated along
/// the characteristics; returns the RMS move (over R) the relaxation made.
fn sweep(d: &Drive, g: &mut WakeGeometry, omega_relax: f64) -> f64 {
    let nbg = g.blades;
    let m = g.markers;
    // Velocities, per (blade, azimuth) filament: computed at the time step blade b is at a.
    let vel: Vec<Vec<[f64; 3]>> = (0..nbg * d.n)
        .into_par_iter()
        .map_init(Segments::default, |segs, ba| {
            let (b, a) = (ba / d.n, ba % d.n);
            let i = (a + d.n - b * d.n / d.nb) % d.n;
            segments_at(d, g, i, segs);
            let all = 0..segs.len();
            let mut v: Vec<[f64; 3]> = (0..=d.nfree.min(m - 1))
                .map(|j| {
                    let v = segments_velocity(g.at(b, a, j), segs, all.clone());
                    [v[0] + d.v_inf[0], v[1] + d.v_inf[1], v[2] + d.v_inf[2]]
                })
                .collect();
            // The far wake moves with its last free marker.
            let last = v[v.len() - 1];
            v.resize(m, last);
            v
        })
        .collect();
    let dz = 2.0 * PI / d.n as f64;
    let mut fresh = vec![[0.0; 3]; g.pos.len()];
    for b in 0..nbg {
        for a in 0..d.n {
            fresh[(b * d.n + a) * m] = tip(d, b, a);
        }
    }
    for j in 1..m {
        for b in 0..nbg {
            for a in 0..d.n {
                let ap = (a + d.n - 1) % d.n;
                let prev = fresh[(b * d.n + ap) * m + j - 1];
                let (v0, v1) = (vel[b * d.n + ap][j - 1], vel[b * d.n + a][j]);
                fresh[(b * d.n + a) * m + j] =
                    std::array::from_fn(|c| prev[c] + 0.5 * dz * (v0[c] + v1[c]));
            }
        }
    }
    let mut sum = 0.0;
    for (p, f) in g.pos.iter_mut().zip(&fresh) {
        for c in 0..3 {
            let step = omega_relax * (f[c] - p[c]);
            sum += step * step;
            p[c] += step;
        }
    }
    // The release markers sit on the tips exactly.
    for b in 0..nbg {
        for a in 0..d.n {
            g.pos[(b * d.n + a) * m] = tip(d, b, a);
        }
    }
    (sum / g.pos.len() as f64).sqrt()
}

/// The total inflow (free stream's normal part plus induced, down positive) at every blade's
/// stations, averaged over the blades at each azimuth step: row per step, FIELD_RADII columns.
fn blade_field(d: &Drive, g: &WakeGeometry) -> Vec<f64> {
    // At least the first segment, whatever the step (the root vortex's first segment spans
    // ROOT_STRIDE steps).
    let near = ((NEAR_WAKE_DEG / 360.0 * d.n as f64).round() as usize).clamp(1, d.nz);
    let near_root = near.div_ceil(ROOT_STRIDE).min(root_segments(d));
    let lambda_c = -d.v_inf[2];
    let per_time: Vec<Vec<(usize, [f64; FIELD_RADII])>> = (0..d.n)
        .into_par_iter()
        .map_init(Segments::default, |segs, i| {
            segments_at(d, g, i, segs);
            let blades = if d.alike { 1 } else { d.nb };
            (0..blades)
                .map(|b| {
                    let a = blade_step(d, b, i);
                    let psi = 2.0 * PI * a as f64 / d.n as f64;
                    let (s, c) = psi.sin_cos();
                    let row = std::array::from_fn(|k| {
                        let r = WakeTable::radius(d.root, k);
                        let p = [r * c, r * s, d.tip_z[b][a] * r];
                        // Every vortex but the blade's own near wake (its tip and root
                        // vortices' youngest segments).
                        let mut w = segments_velocity(p, segs, 0..segs.len())[2];
                        w -= segments_velocity(p, segs, b * d.nz..b * d.nz + near)[2];
                        let r0 = root_start(d, b);
                        w -= segments_velocity(p, segs, r0..r0 + near_root)[2];
                        lambda_c - w
                    });
                    (a, row)
                })
                .collect()
        })
        .collect();
    let mut field = vec![0.0; d.n * FIELD_RADII];
    let mut count = vec![0usize; d.n];
    for rows in per_time {
        for (a, row) in rows {
            count[a] += 1;
            for (k, v) in row.iter().enumerate() {
                field[a * FIELD_RADII + k] += v;
            }
        }
    }
    for a in 0..d.n {
        for k in 0..FIELD_RADII {
            field[a * FIELD_RADII + k] /= count[a].max(1) as f64;
        }
    }
    field
}

/// The area-weighted least-squares fit of a field on the grid by
/// lambda_0 + r (lambda_1c cos psi + lambda_1s sin psi) (the three are orthogonal over whole
/// revolutions, so each is its own projection; lambda_0 is the field's area-weighted mean over
/// the strips' r dr), and the RMS of the remainder.
fn linear_fit(field: &[f64], root: f64, n: usize) -> [f64; 4] {
    let (mut m, mut c, mut s, mut w, mut w2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for a in 0..n {
        let (sp, cp) = (2.0 * PI * a as f64 / n as f64).sin_cos();
        for k in 0..FIELD_RADII {
            let r = WakeTable::radius(root, k);
            let f = field[a * FIELD_RADII + k];
            m += f * r;
            c += f * r * r * cp;
            s += f * r * r * sp;
            w += r;
            w2 += r * r * r * cp * cp;
        }
    }
    let (l0, l1c, l1s) = (m / w, c / w2, s / w2);
    let mut rest = 0.0;
    for a in 0..n {
        let (sp, cp) = (2.0 * PI * a as f64 / n as f64).sin_cos();
        for k in 0..FIELD_RADII {
            let r = WakeTable::radius(root, k);
            let e = field[a * FIELD_RADII + k] - l0 - r * (l1c * cp + l1s * sp);
            rest += e * e * r;
        }
    }
    [l0, l1c, l1s, (rest / w).sqrt()]
}

/// Geometry sweeps of the first relaxation and of every later one, at most.
const FIRST_SWEEPS: usize = 60;
const LATER_SWEEPS: usize = 20;

/// RMS marker move (over R) at which a relaxation's sweeps stop.
const SWEEP_TOL: f64 = 2e-4;

impl InflowModel for FreeWake {
    fn name(&self) -> &str {
        "free-wake"
    }
    fn field(&self, at: &InflowPoint) -> InflowField {
        let lambda_c = at.mu * at.alpha_s.tan();
        match &self.state {
            Some(s) => InflowField::Custom(Arc::new(ShapedField {
                lambda: at.lambda,
                lambda_i: at.lambda - lambda_c,
                shape: s.shape.clone(),
            })),
            None => InflowField::Linear(Drees::about(at)),
        }
    }
    fn mean_inflow(&self, ct: f64, mu: f64, alpha_s: f64) -> f64 {
        glauert(self.kappa_now() * ct, mu, alpha_s)
    }
    fn relax(&mut self, at: &InflowPoint, loads: &WakeLoads) -> Option<f64> {
        let d = self.drive(at, loads);
        let (mut geometry, old_field, mut sweeps, passes) = match self.state.take() {
            Some(s)
                if s.geometry.steps == d.n
                    && s.geometry.markers == d.nz + 1
                    && s.geometry.blades == if d.alike { 1 } else { d.nb } =>
            {
                (s.geometry, Some(s.field), s.sweeps, s.passes)
            }
            Some(s) => {
                // A change of shape (a dissimilar rotor after a healthy one): every blade
                // starts from the old first blade's wake.
                let mut g = rigid(&d, at.lambda - at.mu * at.alpha_s.tan());
                let per = s.geometry.steps * s.geometry.markers;
                if s.geometry.steps == d.n && s.geometry.markers == d.nz + 1 {
                    for b in 0..g.blades {
                        g.pos[b * per..(b + 1) * per].copy_from_slice(&s.geometry.pos[..per]);
                    }
                }
                (g, Some(s.field), s.sweeps, s.passes)
            }
            None if d.alike => (rigid(&d, at.lambda - at.mu * at.alpha_s.tan()), None, 0, 0),
            None => {
                // A dissimilar rotor from cold: the blades' mean wake first (one geometry, a
                // quarter of the cost for four blades), then every blade from it.
                let mean = d.blade_mean();
                let mut g = rigid(&mean, at.lambda - at.mu * at.alpha_s.tan());
                let mut sweeps = 0;
                for _ in 0..FIRST_SWEEPS {
                    sweeps += 1;
                    if sweep(&mean, &mut g, self.options.relaxation) < SWEEP_TOL {
                        break;
                    }
                }
                let per = g.pos.len();
                let mut all = rigid(&d, at.lambda - at.mu * at.alpha_s.tan());
                for b in 0..all.blades {
                    all.pos[b * per..(b + 1) * per].copy_from_slice(&g.pos);
                }
                (all, None, sweeps, 0)
            }
        };
        let limit = if old_field.is_none() && d.alike {
            FIRST_SWEEPS
        } else {
            LATER_SWEEPS
        };
        for _ in 0..limit {
            sweeps += 1;
            if sweep(&d, &mut geometry, self.options.relaxation) < SWEEP_TOL {
                break;
            }
        }
        let field = blade_field(&d, &geometry);
        let mut fit = linear_fit(&field, d.root, d.n);
        let mean = fit[0];
        let lambda_c = -d.v_inf[2];
        let lambda_i = mean - lambda_c;
        // Glauert with kappa: lambda_i = kappa C_T / (2 sqrt(mu^2 + lambda^2)).
        let kappa = if at.ct > 0.0 && lambda_i > 0.0 {
            2.0 * lambda_i * (at.mu * at.mu + mean * mean).sqrt() / at.ct
        } else {
            self.kappa_now()
        };
        let change = match &old_field {
            Some(old) => (field.iter().zip(old))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
            // The first relaxation replaces Drees' field: measured against it.
            None => {
                let drees = Drees::about(at);
                (0..d.n * FIELD_RADII)
                    .map(|q| {
                        let (a, k) = (q / FIELD_RADII, q % FIELD_RADII);
                        let psi = 2.0 * PI * a as f64 / d.n as f64;
                        (field[q] - drees.ratio(WakeTable::radius(d.root, k), psi)).abs()
                    })
                    .fold(0.0, f64::max)
            }
        } / lambda_i.abs().max(1e-6);
        let shape = WakeTable {
            n: d.n,
            root: d.root,
            h: (1.0 - d.root) / FIELD_RADII as f64,
            values: field.iter().map(|v| v - mean).collect(),
        };
        fit[3] /= lambda_i.abs().max(1e-12);
        self.state = Some(Relaxed {
            geometry,
            shape: Arc::new(shape),
            field,
            kappa,
            fit,
            sweeps,
            passes: passes + 1,
        });
        Some(change)
    }
    fn check(&self, mu: f64) -> Result<(), String> {
        if mu < MIN_ADVANCE_RATIO {
            return Err(format!(
                "the free wake needs an advance ratio of at least {MIN_ADVANCE_RATIO} (this \
                 case: {mu:.3}): below it the tip vortices of this wake (no inboard sheet) do not \
                 descend from the rotor and the wake's inflow runs away (docs/validation.md \
                 section 7); use dynamic or linear inflow"
            ));
        }
        Ok(())
    }
    fn relax_tolerance(&self) -> f64 {
        self.options.tolerance
    }
    fn wake_summary(&self) -> Option<WakeSummary> {
        let s = self.state.as_ref()?;
        Some(WakeSummary {
            passes: s.passes,
            sweeps: s.sweeps,
            kappa: s.kappa,
            lambda_0: s.fit[0],
            lambda_1c: s.fit[1],
            lambda_1s: s.fit[2],
            nonlinear_rms: s.fit[3],
            blades: s.geometry.blades,
            tip_vortex: s.geometry.filament(0, 0).to_vec(),
            step_deg: 360.0 / s.geometry.steps as f64,
        })
    }
    fn start_from(&mut self, warm: &dyn InflowModel) {
        let other = warm.as_any().and_then(|a| a.downcast_ref::<FreeWake>());
        if let Some(w) = other.filter(|w| w.options == self.options) {
            // The relaxations counted are this case's own.
            self.state = w.state.clone().map(|s| Relaxed {
                sweeps: 0,
                passes: 0,
                ..s
            });
        }
    }
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }
    fn boxed_clone(&self) -> Box<dyn InflowModel> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(a: [f64; 3], b: [f64; 3], gamma: f64, rc2: f64) -> Segments {
        let mut s = Segments::default();
        s.push(a, b, gamma, rc2);
        s
    }

    /// A long straight segment is the infinite line vortex, Gamma / (2 pi h), with the right
    /// hand's sense; a finite one is the closed form Gamma / (4 pi h) (cos a1 - cos a2).
    #[test]
    fn a_segment_is_the_biot_savart_closed_form() {
        let s = one([0.0, 0.0, -1e6], [0.0, 0.0, 1e6], 2.0, 0.0);
        let v = segments_velocity([0.5, 0.0, 0.0], &s, 0..1);
        // Along +z, at +x: the velocity is +y.
        assert!((v[1] - 2.0 / (2.0 * PI * 0.5)).abs() < 1e-9, "{v:?}");
        assert!(v[0].abs() < 1e-15 && v[2].abs() < 1e-15);
        // From z = 0 to z = 1 seen at h = 1 beside z = 0: cos 90 - cos 135 = 1/sqrt 2.
        let s = one([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 0.0);
        let v = segments_velocity([1.0, 0.0, 0.0], &s, 0..1);
        assert!((v[1] - (0.5f64).sqrt() / (4.0 * PI)).abs() < 1e-14, "{v:?}");
    }

    /// Vatistas' n = 2 profile across a long line: Gamma r / (2 pi sqrt(rc^4 + r^4)), zero on
    /// the axis, the peak at r = rc, 1/sqrt 2 of the potential vortex's there.
    #[test]
    fn the_core_is_vatistas_n2() {
        let rc = 0.1f64;
        let s = one([0.0, 0.0, -1e5], [0.0, 0.0, 1e5], 1.0, rc * rc);
        for r in [0.0, 0.03, 0.1, 0.3, 1.0] {
            let v = segments_velocity([r, 0.0, 0.0], &s, 0..1)[1];
            let want = r / (2.0 * PI * (rc.powi(4) + r.powi(4)).sqrt());
            assert!((v - want).abs() < 1e-9 * want.max(1.0), "{r}: {v} {want}");
        }
    }

    /// A ring of many segments: Gamma / (2 a) at its centre.
    #[test]
    fn a_polygon_ring_induces_gamma_over_two_a_at_its_centre() {
        let (n, a) = (720, 0.8);
        let mut s = Segments::default();
        for k in 0..n {
            let p = |k: usize| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [a * t.cos(), a * t.sin(), 0.0]
            };
            s.push(p(k), p(k + 1), 1.0, 0.0);
        }
        let v = segments_velocity([0.0; 3], &s, 0..n);
        // The inscribed polygon: (n / (2 pi)) tan(pi / n) times the ring's.
        let want = 1.0 / (2.0 * a) * (n as f64 / PI) * (PI / n as f64).tan();
        assert!((v[2] - want).abs() < 1e-12, "{} {want}", v[2]);
    }

    /// The field of a rigid helical wake in hover against the semi-infinite vortex cylinder it
    /// approximates: four tip vortices of circulation Gamma descending at v (pitch h = 2 pi v),
    /// 40 turns long, induce at the disk gamma / 2 = Nb Gamma / (2 h) inside the cylinder
    /// (the half of an infinite cylinder's uniform gamma; the finite length L = 12.6 R takes
    /// L / sqrt(L^2 + R^2) = 0.3 % off). The root vortices on the axis and the bound vortices
    /// in the disk plane add nothing to the axial inflow there by symmetry. What the
    /// comparison leaves: the blade's own near wake left out (its first 15 deg, about 1 % at
    /// mid-span), the straight 5 deg segments (0.1 %), the discrete helices' ripple.
    #[test]
    fn a_rigid_hover_wake_induces_the_vortex_cylinders_half_inflow() {
        let (nb, n, turns, gamma, v) = (4, 72, 40, 0.01, 0.05);
        let nz = turns * n;
        let d = Drive {
            nb,
            n,
            nz,
            gamma: vec![vec![gamma; n]; nb],
            tip_z: vec![vec![0.0; n]; nb],
            rc2: vec![1e-6; nz],
            v_inf: [0.0; 3],
            alike: true,
            root: 0.0,
            lambda_i: v,
            nfree: 1,
        };
        let g = rigid(&d, v);
        let field = blade_field(&d, &g);
        // The near wake the field leaves out, put back: blade 1's own first segments.
        let near = (NEAR_WAKE_DEG / 360.0 * n as f64).round() as usize;
        let mut segs = Segments::default();
        let want = nb as f64 * gamma / (2.0 * 2.0 * PI * v);
        let length = turns as f64 * 2.0 * PI * v;
        let finite = length / (length * length + 1.0).sqrt();
        for k in [2, 8, 12, 16, 20] {
            let r = WakeTable::radius(0.0, k);
            let (mut mean, mut without) = (0.0, 0.0);
            for a in 0..n {
                segments_at(&d, &g, a, &mut segs);
                let psi = 2.0 * PI * a as f64 / n as f64;
                let p = [r * psi.cos(), r * psi.sin(), 0.0];
                let own = segments_velocity(p, &segs, 0..near)[2];
                mean += (field[a * FIELD_RADII + k] - own) / n as f64;
                without += field[a * FIELD_RADII + k] / n as f64;
            }
            assert!(
                (mean / (want * finite) - 1.0).abs() < 3e-3,
                "r {r:.3}: {mean} {}",
                want * finite
            );
            // What leaving the near wake out costs: about 1 % at mid-span, 3 % at 0.7 R and
            // more toward the tip.
            assert!(without < mean && without > 0.9 * mean, "r {r:.3}");
        }
    }

    /// The table's interpolation is exact on its grid and periodic.
    #[test]
    fn the_table_is_exact_on_its_grid_and_periodic() {
        let n = 24;
        let root = 0.2;
        let values: Vec<f64> = (0..n * FIELD_RADII)
            .map(|q| ((q / FIELD_RADII) as f64).sin() + (q % FIELD_RADII) as f64 * 0.01)
            .collect();
        let t = WakeTable {
            n,
            root,
            h: (1.0 - root) / FIELD_RADII as f64,
            values: values.clone(),
        };
        for a in [0, 5, 23] {
            for k in [0, 7, FIELD_RADII - 1] {
                let psi = 2.0 * PI * a as f64 / n as f64;
                let r = WakeTable::radius(root, k);
                let v = t.value(r, psi);
                assert!((v - values[a * FIELD_RADII + k]).abs() < 1e-12);
                assert!((t.value(r, psi + 2.0 * PI) - v).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn options_are_checked() {
        assert!(WakeOptions::default().check().is_ok());
        let bad = WakeOptions {
            step_deg: 0.0,
            ..Default::default()
        };
        assert!(bad.check().unwrap_err().contains("step"));
        assert_eq!(WakeOptions::default().steps_per_rev(4), 24);
        let odd = WakeOptions {
            step_deg: 10.0,
            ..Default::default()
        };
        assert_eq!(odd.steps_per_rev(5), 40);
    }
}
