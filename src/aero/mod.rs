//! Blade-element aerodynamics: section loads (quasi-steady, with the indicial lift deficiency
//! as an option) and inflow models. Pure numerics, SI units, angles in radians.
//!
//! Section velocities (per unit span, rotating blade frame, air relative to the blade):
//! U_T toward the trailing edge (positive in normal flow), U_P down through the disk, U_R
//! outboard. With inflow angle phi = atan2(U_P, U_T) and geometric pitch theta (control +
//! twist + elastic twist + fault offset), the angle of attack is alpha = theta - phi. Lift is
//! perpendicular and drag parallel to the resultant; resolved into the blade frame they give
//! F_z = L cos phi - D sin phi (up) and F_t = -(L sin phi + D cos phi) (toward the leading edge).

pub mod airfoil;
pub mod c81;
pub mod device;
pub mod dynamic_stall;
pub mod flap;
pub mod free_wake;
pub mod indicial;
pub mod inflow;
pub mod pitt_peters;

pub use airfoil::Airfoil;
pub use device::{SectionDevice, SectionIncrement};

/// The section aerodynamics' time dependence.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum AeroKind {
    /// The static coefficients at the instantaneous (three-quarter-chord) angle.
    QuasiSteady,
    /// Attached-flow indicial lift deficiency (Wagner) on the quasi-steady lift.
    Unsteady,
    /// Leishman-Beddoes dynamic stall: the indicial deficiency, the
    /// pressure and boundary-layer lags of trailing-edge separation and the leading-edge
    /// vortex, as increments over the airfoil's static coefficients.
    DynamicStall,
}

impl AeroKind {
    /// Whether the lift carries the indicial (Wagner) deficiency.
    pub fn has_deficiency(self) -> bool {
        matches!(self, AeroKind::Unsteady | AeroKind::DynamicStall)
    }

    /// The name used in campaign files and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            AeroKind::QuasiSteady => "quasi-steady",
            AeroKind::Unsteady => "unsteady",
            AeroKind::DynamicStall => "dynamic-stall",
        }
    }
}

/// Aerodynamic model options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroOptions {
    pub kind: AeroKind,
    /// Indicial coefficients for the unsteady and dynamic-stall options.
    pub indicial: indicial::Indicial,
    /// Leishman-Beddoes constants for the dynamic-stall option.
    pub dynamic_stall: dynamic_stall::LbConstants,
    /// Prandtl-Glauert lift-slope correction 1/sqrt(1 - M^2) (M capped at 0.9).
    pub compressibility: bool,
    /// Limit the lift coefficient to [cl_min, cl_max] by a smooth saturation ([`stall_limit`]).
    pub stall: bool,
    /// How lift falls toward the tip ([`TipLoss`]). The aerodynamic stations always reach the
    /// tip, so that a device or fault there keeps its increments.
    pub tip_loss: TipLoss,
    /// Aerodynamics start at this fraction of the radius (root cutout).
    pub root_cutout_r: f64,
    /// Classical small-angle theory for reference cases: alpha = theta - U_P/U_T,
    /// F_z = (rho c / 2) U_T^2 Cl, F_t = -(rho c / 2) (U_T U_P Cl + U_T^2 Cd), no stall, no
    /// compressibility.
    pub small_angle: bool,
    /// Pitch-rate terms: the three-quarter-chord angle of attack and the noncirculatory pitch
    /// damping Cm_c/4 = -(pi/4) c theta_dot / U of thin-airfoil theory (Theodorsen with the
    /// axis at the quarter chord), both in normal flow only.
    pub pitch_rate: bool,
    pub density_kg_m3: f64,
    pub speed_of_sound_m_s: f64,
}

impl Default for AeroOptions {
    fn default() -> Self {
        AeroOptions {
            kind: AeroKind::QuasiSteady,
            indicial: indicial::LEISHMAN,
            dynamic_stall: dynamic_stall::LEISHMAN_BEDDOES_1989,
            compressibility: true,
            stall: true,
            tip_loss: TipLoss::Prandtl,
            root_cutout_r: 0.15,
            small_angle: false,
            pitch_rate: true,
            density_kg_m3: crate::units::RHO_SEA_LEVEL_KG_PER_M3,
            speed_of_sound_m_s: 340.29,
        }
    }
}

/// Tip loss: how the lift of the blade elements falls toward the tip, where the trailed
/// vorticity rolls up. Either way the stations reach the tip and keep their drag, pitching
/// moment and device increments other than lift; only the lift coefficient (the section's
/// circulation) is reduced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TipLoss {
    /// Prandtl's tip-loss factor on the lift, F = (2 / pi) acos(exp(-f)) with
    /// f = (N_b / 2) (1 - r) / (r sin phi), r = radius / R and phi the inflow angle of the
    /// through-flow at the section, sin phi = |lambda| / sqrt(lambda^2 + (r + mu sin psi)^2)
    /// (Prandtl's factor as used in blade-element momentum theory: Leishman, *Principles of
    /// Helicopter Aerodynamics*, 2nd ed., chapter 3; docs/references.md section 7). It depends on
    /// the inflow field, not on the blade's motion, so it is fixed within a periodic solve.
    /// In hover with uniform inflow the lift it removes equals a lift cutoff at
    /// B = 1 - (2 ln 2 / N_b) lambda (0.972 for four blades at lambda = 0.08), close to the
    /// classical B = 0.97.
    Prandtl,
    /// No lift outboard of `b` R (the classical tip-loss factor B; `b` = 1 is no tip loss).
    Cutoff { b: f64 },
}

impl TipLoss {
    /// No tip loss.
    pub const NONE: TipLoss = TipLoss::Cutoff { b: 1.0 };

    /// The factor on the lift at `r` (fraction of the radius) for `blades` blades, with
    /// total inflow ratio `lambda` and tangential velocity ratio `u_t` (r + mu sin psi) of the
    /// rigid blade there: 1 is full lift, 0 none (always 0 at and beyond the tip).
    pub fn lift_factor(self, blades: usize, r: f64, lambda: f64, u_t: f64) -> f64 {
        match self {
            TipLoss::Cutoff { b } => f64::from(u8::from(r <= b)),
            TipLoss::Prandtl => {
                // At and beyond the tip, or a NaN radius: no lift.
                if r >= 1.0 || r.is_nan() {
                    return 0.0;
                }
                let sin_phi = lambda.abs() / lambda.hypot(u_t);
                let f = 0.5 * blades as f64 * (1.0 - r) / (r * sin_phi);
                // exp(-30) = 1e-13: full lift to rounding, and no NaN from 0 / 0 when the
                // section sees no through-flow (sin phi = 0: f = infinity, F = 1).
                if f > 30.0 || f.is_nan() {
                    1.0
                } else {
                    std::f64::consts::FRAC_2_PI * (-f).exp().acos()
                }
            }
        }
    }
}

/// Aerodynamic changes of one blade: a rigid pitch offset and the section devices over its
/// span (faults such as a bent tab, or a trailing-edge flap).
#[derive(Clone, Debug, Default)]
pub struct AeroIncrements {
    /// Rigid pitch offset of the whole blade, rad (misadjusted pitch link).
    pub pitch_offset_rad: f64,
    /// Spanwise devices, in the order their increments are summed.
    pub devices: Vec<std::sync::Arc<dyn SectionDevice>>,
}

impl PartialEq for AeroIncrements {
    /// Same pitch offset and, pairwise, the same devices ([`SectionDevice::same_as`]).
    fn eq(&self, o: &Self) -> bool {
        self.pitch_offset_rad == o.pitch_offset_rad
            && self.devices.len() == o.devices.len()
            && self
                .devices
                .iter()
                .zip(&o.devices)
                .all(|(a, b)| a.same_as(b.as_ref()))
    }
}

impl AeroIncrements {
    /// Adds another blade change (several faults on one blade).
    pub fn extend(&mut self, o: AeroIncrements) {
        self.pitch_offset_rad += o.pitch_offset_rad;
        self.devices.extend(o.devices);
    }
    /// Whether every device's input is the same at every azimuth.
    pub fn is_steady(&self) -> bool {
        self.devices.iter().all(|d| d.is_steady())
    }
}

/// Kinematics of one section at one instant.
#[derive(Clone, Copy, Debug)]
pub struct SectionFlow {
    pub u_t: f64,
    pub u_p: f64,
    /// Geometric pitch, rad.
    pub theta: f64,
    /// Pitch rate d(theta)/dt, rad/s (for the three-quarter-chord term).
    pub theta_dot: f64,
    pub chord_m: f64,
    /// Aerodynamic centre ahead of the elastic axis, m.
    pub ac_offset_m: f64,
    /// Factor on the lift coefficient (tip loss, [`TipLoss::lift_factor`]): 1 is full lift.
    pub lift_factor: f64,
}

/// Section loads per unit span.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionLoads {
    /// Normal to the disk plane, up, N/m.
    pub f_z: f64,
    /// In plane, toward the leading edge, N/m.
    pub f_t: f64,
    /// Pitching moment about the elastic axis, nose up, N m/m.
    pub m_ea: f64,
    /// Angle of attack used, rad.
    pub alpha: f64,
    pub cl: f64,
}

/// The quasi-steady lift coefficient before any deficiency: the linear part a (alpha -
/// d_alpha0) + cl0 + d_cl with the devices' increments `inc`, with compressibility, and the
/// reverse-flow handling (flow from the trailing edge: angle re-wrapped to (-pi/2, pi/2],
/// camber reversed).
pub fn cl_quasi_steady(
    flow: &SectionFlow,
    airfoil: &Airfoil,
    inc: &SectionIncrement,
    opts: &AeroOptions,
) -> (f64, f64) {
    let alpha = angle_of_attack(flow, opts);
    if let (Some(t), false) = (&airfoil.table, opts.small_angle) {
        // The table covers every angle (reversed flow included) and its own compressibility.
        let cl = t.lift_at(alpha - inc.d_alpha0_rad, section_mach(flow, opts));
        return (cl + inc.d_cl, alpha);
    }
    let (alpha, camber) = if opts.small_angle {
        (alpha, 1.0)
    } else if alpha.abs() > std::f64::consts::FRAC_PI_2 {
        (wrap_half(alpha - std::f64::consts::PI), -1.0)
    } else {
        (alpha, 1.0)
    };
    let a = lift_slope(flow, airfoil, opts);
    let cl = camber * (airfoil.cl0 + inc.d_cl) + a * (alpha - inc.d_alpha0_rad);
    if opts.stall && !opts.small_angle {
        let cl = post_stall(cl, alpha);
        if opts.kind == AeroKind::DynamicStall {
            // The static lift the dynamic-stall increments build on: limited here, and not
            // again by the section loads (which would clip the dynamic overshoot).
            (stall_limit(cl, airfoil.cl_min, airfoil.cl_max), alpha)
        } else {
            (cl, alpha)
        }
    } else {
        (cl, alpha)
    }
}

/// An airfoil's static coefficients (cl, cd, cm) at angle `alpha` (rad, within +/-90 deg) and
/// Mach number `mach`, as the section model reads them in steady flow without devices: the
/// table's, or the polar's (the lift slope with the Prandtl-Glauert factor when
/// compressibility is on, the post-stall blend and the stall limit when stall is on, the drag
/// polar, cm0).
pub fn static_coefficients(
    airfoil: &Airfoil,
    alpha: f64,
    mach: f64,
    opts: &AeroOptions,
) -> (f64, f64, f64) {
    let mach = if opts.compressibility { mach } else { 0.0 };
    if let Some(t) = &airfoil.table {
        return t.coefficients(alpha, mach);
    }
    let a = if opts.compressibility {
        let m = mach.min(0.9);
        airfoil.lift_slope_per_rad / (1.0 - m * m).sqrt()
    } else {
        airfoil.lift_slope_per_rad
    };
    let mut cl = airfoil.cl0 + a * alpha;
    if opts.stall {
        cl = stall_limit(post_stall(cl, alpha), airfoil.cl_min, airfoil.cl_max);
    }
    (
        cl,
        airfoil.cd0 + airfoil.cd1_per_rad * alpha + airfoil.cd2_per_rad2 * alpha * alpha,
        airfoil.cm0,
    )
}

/// Angles of attack (magnitude, rad) between which the linear lift hands over to the flat
/// plate's: 30 and 60 deg.
pub const POST_STALL_BLEND_RAD: (f64, f64) =
    (std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_3);

/// Lift far past stall: the linear lift `cl` blended, by a raised cosine in |alpha| between
/// the angles of [`POST_STALL_BLEND_RAD`], into the flat plate's `(C_D90 / 2) sin 2 alpha`
/// with C_D90 = 2 (normal-force model of Hoerner's flat-plate data, as in the Viterna-Corrigan
/// post-stall extrapolation). Below 30 deg nothing changes (the stall limit still caps it);
/// at 90 deg, where reversed flow passes broadside and the angle is re-wrapped with the camber
/// reversed, lift is zero on both sides. The linear lift jumps there from about -a pi/2 to
/// +a pi/2 (clipped: from cl_min to cl_max), and that jump, crossing an azimuth sample as the
/// solution moves, gave the harmonic-balance equations two periodic solutions at one trim point
/// (the trim of two seed 000 cases at mu = 0.3 and 72 azimuths stalled on it).
pub fn post_stall(cl: f64, alpha: f64) -> f64 {
    let (a1, a2) = POST_STALL_BLEND_RAD;
    let x = alpha.abs();
    if x <= a1 {
        return cl;
    }
    let flat = (2.0 * alpha).sin();
    if x >= a2 {
        return flat;
    }
    let s = 0.5 * (1.0 - (std::f64::consts::PI * (x - a1) / (a2 - a1)).cos());
    (1.0 - s) * cl + s * flat
}

/// Wraps an angle into (-pi, pi]; non-finite input passes through (and is caught by the
/// solvers' divergence checks).
fn wrap_half(a: f64) -> f64 {
    use std::f64::consts::PI;
    // Already in (-pi, pi] (nearly always): as it is, without the rounding of the shift.
    if !a.is_finite() || (a > -PI && a <= PI) {
        return a;
    }
    let x = (a + PI).rem_euclid(2.0 * PI) - PI;
    if x <= -PI { x + 2.0 * PI } else { x }
}

/// Angle of attack (three-quarter chord when pitch rate is on), rad.
pub fn angle_of_attack(flow: &SectionFlow, opts: &AeroOptions) -> f64 {
    // The 3/4-chord point lies half a chord behind the elastic axis at the 1/4 chord (less the
    // aerodynamic-centre offset): nose-up pitch rate moves it down, adding to alpha.
    let arm = 0.5 * flow.chord_m + flow.ac_offset_m;
    // In reversed flow the three-quarter-chord point is not behind the axis: no rate term.
    let up = if opts.pitch_rate && flow.u_t > 0.0 {
        flow.u_p - arm * flow.theta_dot
    } else {
        flow.u_p
    };
    if opts.small_angle {
        flow.theta - up / flow.u_t
    } else {
        wrap_half(flow.theta - up.atan2(flow.u_t))
    }
}

/// The section's Mach number for a table's lookup (0, the table's lowest, without the
/// compressibility option).
fn section_mach(flow: &SectionFlow, opts: &AeroOptions) -> f64 {
    if opts.compressibility {
        (flow.u_t * flow.u_t + flow.u_p * flow.u_p).sqrt() / opts.speed_of_sound_m_s
    } else {
        0.0
    }
}

fn lift_slope(flow: &SectionFlow, airfoil: &Airfoil, opts: &AeroOptions) -> f64 {
    if opts.compressibility && !opts.small_angle {
        let m =
            ((flow.u_t * flow.u_t + flow.u_p * flow.u_p).sqrt() / opts.speed_of_sound_m_s).min(0.9);
        airfoil.lift_slope_per_rad / (1.0 - m * m).sqrt()
    } else {
        airfoil.lift_slope_per_rad
    }
}

/// Width in Cl of the knee over which [`stall_limit`] rounds the corner of the limit.
pub const STALL_KNEE_CL: f64 = 0.1;

/// The stall limit on the lift coefficient: the identity on [cl_min + w, cl_max - w], and
/// beyond each knee `knee + w tanh((cl - knee) / w)` (w = [`STALL_KNEE_CL`], or a quarter of
/// the range if that is narrower), which meets the line with equal slope and curvature and
/// tends to the limit without reaching it. The loads stay a smooth function of the motion and
/// the controls, which the Newton solvers of the periodic response and of trim need: a hard clip
/// puts a kink in both residuals wherever a section touches the limit, and at coarse azimuthal
/// sampling the trim stalled on it (two of 37 seed 000 cases at mu = 0.3). At the limit itself
/// the rounded value is 0.024 below the hard clip (w (1 - tanh 1)); well past it the two agree.
pub fn stall_limit(cl: f64, cl_min: f64, cl_max: f64) -> f64 {
    let w = STALL_KNEE_CL.min(0.25 * (cl_max - cl_min));
    let (hi, lo) = (cl_max - w, cl_min + w);
    if cl > hi {
        hi + w * ((cl - hi) / w).tanh()
    } else if cl < lo {
        lo + w * ((cl - lo) / w).tanh()
    } else {
        cl
    }
}

/// Section loads from a lift coefficient `cl_c` (quasi-steady, or circulatory after the
/// deficiency) at angle `alpha`, with the devices' noncirculatory lift `inc.cl_nc` added.
pub fn section_loads(
    flow: &SectionFlow,
    airfoil: &Airfoil,
    inc: &SectionIncrement,
    cl_c: f64,
    alpha: f64,
    opts: &AeroOptions,
) -> SectionLoads {
    let table = airfoil.table.as_deref().filter(|_| !opts.small_angle);
    // The circulation's lift (stall-limited, tip-lossed) and a moving device's apparent mass.
    let cl = flow.lift_factor
        * if opts.stall
            && !opts.small_angle
            && table.is_none()
            && opts.kind != AeroKind::DynamicStall
        {
            stall_limit(cl_c, airfoil.cl_min, airfoil.cl_max)
        } else {
            cl_c
        }
        + inc.cl_nc;
    let (cd, cm) = match table {
        // The table's drag and moment at the device-shifted angle (its lift came that way).
        Some(t) => {
            let (cd, cm) = t.drag_moment_at(alpha - inc.d_alpha0_rad, section_mach(flow, opts));
            (cd + inc.d_cd, cm + inc.d_cm)
        }
        None => (
            airfoil.cd0
                + airfoil.cd1_per_rad * alpha
                + airfoil.cd2_per_rad2 * alpha * alpha
                + inc.d_cd,
            airfoil.cm0 + inc.d_cm,
        ),
    };
    let q = 0.5 * opts.density_kg_m3 * flow.chord_m;
    // A moving device's inertial loads: the normal force resolved by the section's pitch (the
    // chord's normal leans aft by theta), the moment as it is.
    let with_inertia = |l: SectionLoads| {
        let i = &inc.inertial;
        if i.normal_n_per_m == 0.0 && i.moment_n == 0.0 {
            return l;
        }
        let (s, c) = flow.theta.sin_cos();
        SectionLoads {
            f_z: l.f_z + i.normal_n_per_m * c,
            f_t: l.f_t - i.normal_n_per_m * s,
            m_ea: l.m_ea + i.moment_n,
            ..l
        }
    };
    if opts.small_angle {
        let l = q * flow.u_t * flow.u_t * cl;
        return with_inertia(SectionLoads {
            f_z: l,
            f_t: -q * (flow.u_t * flow.u_p * cl + flow.u_t * flow.u_t * cd),
            m_ea: q * flow.u_t * flow.u_t * (flow.chord_m * cm) + l * flow.ac_offset_m,
            alpha,
            cl,
        });
    }
    let u2 = flow.u_t * flow.u_t + flow.u_p * flow.u_p;
    let u = u2.sqrt();
    let cm = if opts.pitch_rate && flow.u_t > 0.0 && u > 0.0 {
        cm - std::f64::consts::FRAC_PI_4 * flow.chord_m * flow.theta_dot / u
    } else {
        cm
    };
    // Lift L = q U^2 cl and drag D = q U^2 cd rotated by the inflow angle (cos phi = U_T / U,
    // sin phi = U_P / U): L cos phi - D sin phi = q U (cl U_T - cd U_P), and so on.
    let qu = q * u;
    let f_z = qu * (cl * flow.u_t - cd * flow.u_p);
    with_inertia(SectionLoads {
        f_z,
        f_t: -qu * (cl * flow.u_p + cd * flow.u_t),
        m_ea: q * u2 * flow.chord_m * cm + f_z * flow.ac_offset_m,
        alpha,
        cl,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The test polar, for the table tests.
    pub(super) fn foil_for_tables() -> Airfoil {
        foil()
    }

    fn foil() -> Airfoil {
        Airfoil {
            name: "t".into(),
            lift_slope_per_rad: 5.73,
            cl0: 0.0,
            cd0: 0.01,
            cd1_per_rad: 0.0,
            cd2_per_rad2: 0.0,
            cm0: 0.0,
            cl_max: 1.4,
            cl_min: -1.2,
            table: None,
        }
    }

    #[test]
    fn wrap_half_maps_into_minus_pi_to_pi_by_whole_turns() {
        use std::f64::consts::PI;
        // Inside the interval the angle comes back as it is, bit for bit.
        for a in [0.0, 0.3, -0.3, PI, -PI + 1e-12, 3.0, -3.1] {
            assert_eq!(wrap_half(a).to_bits(), a.to_bits());
        }
        for a in [-PI, 3.5, -3.5, 7.0, -7.0, 20.0 * PI + 0.1, -101.0] {
            let w = wrap_half(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / (2.0 * PI);
            assert!((turns - turns.round()).abs() < 1e-12, "{a} -> {w}");
        }
        assert!(wrap_half(f64::NAN).is_nan());
    }

    #[test]
    fn lift_is_a_alpha_at_small_angles() {
        let o = AeroOptions {
            compressibility: false,
            pitch_rate: false,
            ..AeroOptions::default()
        };
        let f = SectionFlow {
            u_t: 200.0,
            u_p: 0.0,
            theta: 0.05,
            theta_dot: 0.0,
            chord_m: 0.5,
            ac_offset_m: 0.0,
            lift_factor: 1.0,
        };
        let (cl, a) = cl_quasi_steady(&f, &foil(), &SectionIncrement::default(), &o);
        assert!((cl - 5.73 * 0.05).abs() < 1e-12 && (a - 0.05).abs() < 1e-15);
        let l = section_loads(&f, &foil(), &SectionIncrement::default(), cl, a, &o);
        let q = 0.5 * 1.225 * 0.5 * 200.0 * 200.0;
        assert!((l.f_z - q * cl).abs() < 1e-9 * q);
        assert!((l.f_t + q * 0.01).abs() < 1e-9 * q);
        // Stall limits, a zero-lift increment lowers lift, a pitch-rate raises alpha.
        let (cl, _) = cl_quasi_steady(
            &SectionFlow { theta: 0.5, ..f },
            &foil(),
            &SectionIncrement::default(),
            &o,
        );
        let l = section_loads(&f, &foil(), &SectionIncrement::default(), cl, 0.5, &o);
        assert!((l.cl - 1.4).abs() < 1e-12, "{}", l.cl);
        let (cl2, _) = cl_quasi_steady(
            &f,
            &foil(),
            &SectionIncrement {
                d_alpha0_rad: 0.01,
                ..Default::default()
            },
            &o,
        );
        assert!((cl2 - 5.73 * 0.04).abs() < 1e-12);
    }

    #[test]
    fn stall_limit_is_smooth_bounded_and_the_identity_inside_its_knees() {
        let (lo, hi) = (-1.2, 1.4);
        let w = STALL_KNEE_CL;
        for i in 0..=200 {
            let x = -1.1 + 2.4 * i as f64 / 200.0;
            assert_eq!(stall_limit(x, lo, hi), x);
        }
        let f = |x: f64| stall_limit(x, lo, hi);
        let h = 1e-5;
        for &knee in &[hi - w, lo + w] {
            // Value, slope and curvature continuous through the knee (one-sided differences).
            assert!((f(knee + 1e-12) - f(knee - 1e-12)).abs() < 1e-11);
            let d_out = (f(knee + 2.0 * h) - f(knee + h)) / h;
            let d_in = (f(knee - h) - f(knee - 2.0 * h)) / h;
            assert!((d_out - d_in).abs() < 1e-4, "{d_out} {d_in}");
        }
        // Monotone, bounded, tending to the limits; 0.024 below the hard clip at the limit.
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=4000 {
            let x = -5.0 + 10.0 * i as f64 / 4000.0;
            let y = f(x);
            assert!(y >= prev && y <= hi && y >= lo);
            // Strictly inside while tanh is distinguishable from 1 in floating point.
            assert!(x.abs() > 2.5 || (y < hi && y > lo));
            prev = y;
        }
        assert!((f(50.0) - hi).abs() < 1e-12 && (f(-50.0) - lo).abs() < 1e-12);
        assert!((hi - f(hi) - w * (1.0 - 1f64.tanh())).abs() < 1e-15);
        // A narrow range rounds over a quarter of it.
        assert!(stall_limit(0.0, -0.1, 0.1) == 0.0 && stall_limit(0.08, -0.1, 0.1) < 0.08);
    }

    #[test]
    fn post_stall_lift_is_continuous_through_broadside_reversed_flow() {
        let o = AeroOptions {
            compressibility: false,
            pitch_rate: false,
            ..AeroOptions::default()
        };
        // Reversed flow with upwash: the inflow angle sweeps through 90 deg as U_T changes
        // sign (zero pitch: broadside exactly at U_T = 0). With the camber reversal at the
        // re-wrap the linear lift would jump there.
        let cl_at = |u_t: f64| {
            let f = SectionFlow {
                u_t,
                u_p: 5.0,
                theta: 0.0,
                theta_dot: 0.0,
                chord_m: 0.5,
                ac_offset_m: 0.0,
                lift_factor: 1.0,
            };
            let (cl, a) = cl_quasi_steady(&f, &foil(), &SectionIncrement::default(), &o);
            section_loads(&f, &foil(), &SectionIncrement::default(), cl, a, &o)
        };
        let (m, p) = (cl_at(-1e-9), cl_at(1e-9));
        assert!(m.cl.abs() < 1e-6 && p.cl.abs() < 1e-6, "{} {}", m.cl, p.cl);
        assert!((m.f_z - p.f_z).abs() < 1e-6 && (m.f_t - p.f_t).abs() < 1e-6);
        // Unchanged at 30 deg and below, the flat plate's sin 2 alpha from 60 deg, between
        // them a blend that stays between the two.
        let (a1, a2) = POST_STALL_BLEND_RAD;
        assert_eq!(post_stall(0.7, a1), 0.7);
        assert_eq!(post_stall(0.7, -a2 - 0.1), (-2.0 * (a2 + 0.1)).sin());
        let mid = post_stall(1.4, 0.5 * (a1 + a2));
        assert!((mid - 0.5 * (1.4 + (a1 + a2).sin())).abs() < 1e-12);
    }

    #[test]
    fn reverse_flow_keeps_lift_perpendicular_and_drag_along_the_flow() {
        let o = AeroOptions {
            compressibility: false,
            pitch_rate: false,
            stall: false,
            ..AeroOptions::default()
        };
        let f = SectionFlow {
            u_t: -20.0,
            u_p: 0.0,
            theta: 0.05,
            theta_dot: 0.0,
            chord_m: 0.5,
            ac_offset_m: 0.0,
            lift_factor: 1.0,
        };
        let (cl, a) = cl_quasi_steady(&f, &foil(), &SectionIncrement::default(), &o);
        // Flow from the trailing edge at nose-up pitch pushes the section down.
        let l = section_loads(&f, &foil(), &SectionIncrement::default(), cl, a, &o);
        assert!(l.f_z < 0.0, "{l:?}");
        // Drag acts along the relative flow, here toward the leading edge.
        assert!(l.f_t > 0.0);
    }
}

#[cfg(test)]
mod pitch_rate_tests {
    use super::*;

    #[test]
    fn pitch_rate_terms_are_theodorsens_quasi_steady_ones() {
        // Thin airfoil pitching about the quarter chord (Theodorsen, a = -1/2, C(k) = 1):
        // circulatory lift 2 pi rho U b^2 theta_dot and noncirculatory moment about the axis
        // -pi rho b^3 U theta_dot, b the semichord. With a = 2 pi, zero angle and no flow
        // through the disk, the section model must give both exactly.
        let foil = Airfoil {
            name: "thin".into(),
            lift_slope_per_rad: 2.0 * std::f64::consts::PI,
            cl0: 0.0,
            cd0: 0.0,
            cd1_per_rad: 0.0,
            cd2_per_rad2: 0.0,
            cm0: 0.0,
            cl_max: 10.0,
            cl_min: -10.0,
            table: None,
        };
        let o = AeroOptions {
            compressibility: false,
            stall: false,
            ..AeroOptions::default()
        };
        let (u, c, rate) = (150.0, 0.6, 0.8);
        let f = SectionFlow {
            u_t: u,
            u_p: 0.0,
            theta: 0.0,
            theta_dot: rate,
            chord_m: c,
            ac_offset_m: 0.0,
            lift_factor: 1.0,
        };
        let (cl, a) = cl_quasi_steady(&f, &foil, &SectionIncrement::default(), &o);
        let l = section_loads(&f, &foil, &SectionIncrement::default(), cl, a, &o);
        let (rho, b) = (o.density_kg_m3, 0.5 * c);
        let lift = 2.0 * std::f64::consts::PI * rho * u * b * b * rate;
        let moment = -std::f64::consts::PI * rho * b.powi(3) * u * rate;
        // cos(phi) = 1 here, and alpha = arctan(b theta_dot / U) differs from the linear
        // b theta_dot / U by (b theta_dot/U)^2 / 3 = 7e-6 relative.
        assert!((l.f_z / lift - 1.0).abs() < 1e-5, "{} vs {lift}", l.f_z);
        assert!(
            (l.m_ea / moment - 1.0).abs() < 1e-12,
            "{} vs {moment}",
            l.m_ea
        );
    }

    /// The analytic section model sampled into a C81 table (every 0.1 deg over -180..180,
    /// Mach 0 to 0.9 by 0.01): what the model computes from its final cl (stall limit
    /// included), cd and cm at each angle and Mach number.
    pub(crate) fn sampled_table(foil: &Airfoil, opts: &AeroOptions) -> c81::C81Table {
        let alpha_deg: Vec<f64> = (-1800..=1800).map(|i| f64::from(i) * 0.1).collect();
        let mach: Vec<f64> = (0..=90).map(|i| f64::from(i) * 0.01).collect();
        let (mut cl, mut cd, mut cm) = (vec![], vec![], vec![]);
        for &a in &alpha_deg {
            for &m in &mach {
                let flow = SectionFlow {
                    u_t: (m * opts.speed_of_sound_m_s).max(1e-9),
                    u_p: 0.0,
                    theta: a.to_radians(),
                    theta_dot: 0.0,
                    chord_m: 0.5,
                    ac_offset_m: 0.0,
                    lift_factor: 1.0,
                };
                let (c, alpha) = cl_quasi_steady(&flow, foil, &SectionIncrement::default(), opts);
                cl.push(stall_limit(c, foil.cl_min, foil.cl_max));
                cd.push(foil.cd0 + foil.cd1_per_rad * alpha + foil.cd2_per_rad2 * alpha * alpha);
                cm.push(foil.cm0);
            }
        }
        let t = |values| c81::Table2::new(mach.clone(), alpha_deg.clone(), values);
        c81::C81Table {
            title: "sampled".into(),
            lift: t(cl),
            drag: t(cd),
            moment: t(cm),
        }
    }

    /// A C81 table plugs into the section model with the polar's conventions (issue 13, build
    /// item 1): the analytic model sampled into a table gives the same section loads as the
    /// analytic model at random flows (angles about -20..20 deg and reversed flow, Mach
    /// 0.1-0.85, pitch rate), to the bilinear interpolation's error, and with a device's
    /// zero-lift shift too (on a polar with constant drag: the table shifts its drag with the
    /// lift, the polar does not; and in attached flow only, as the polar blends into the flat
    /// plate at the unshifted angle). Measured 2.7e-4 of the dynamic pressure's scale, held to
    /// 1e-3: the rounded stall knee, interpolated linearly.
    /// The summary polar read off the table recovers the polar's slope, cl0 and cm0.
    #[test]
    fn a_table_sampled_from_the_polar_reproduces_the_polar() {
        let opts = AeroOptions::default();
        let shift = SectionIncrement {
            d_alpha0_rad: 0.2f64.to_radians(),
            ..SectionIncrement::default()
        };
        let mut worst = 0.0f64;
        for (cd2, inc) in [(0.5, SectionIncrement::default()), (0.0, shift)] {
            let mut foil = super::tests::foil_for_tables();
            foil.cl0 = 0.072;
            foil.cm0 = -0.014;
            foil.cd2_per_rad2 = cd2;
            let table = Airfoil::from_table("sampled", sampled_table(&foil, &opts));
            assert!((table.lift_slope_per_rad / foil.lift_slope_per_rad - 1.0).abs() < 1e-3);
            assert!((table.cl0 - foil.cl0).abs() < 1e-9);
            assert!((table.cm0 - foil.cm0).abs() < 1e-12);
            for k in 0..400u32 {
                let f = |j: u32| ((k * 7919 + j * 104_729) % 1000) as f64 / 1000.0;
                let speed = 34.0 + 255.0 * f(1);
                let phi = (f(2) - 0.5) * 0.6;
                // Reversed flow without the shift only: past 30 deg the polar blends into the
                // flat plate at the geometric angle, the table at the shifted one.
                let reverse = k % 10 == 0 && inc.d_alpha0_rad == 0.0;
                let flow = SectionFlow {
                    u_t: if reverse { -0.3 } else { 1.0 } * speed * phi.cos(),
                    u_p: speed * phi.sin(),
                    theta: phi + (f(3) - 0.5) * 0.6,
                    theta_dot: (f(4) - 0.5) * 2.0,
                    chord_m: 0.5,
                    ac_offset_m: 0.0,
                    lift_factor: 1.0,
                };
                let load = |a: &Airfoil| {
                    let (cl, al) = cl_quasi_steady(&flow, a, &inc, &opts);
                    section_loads(&flow, a, &inc, cl, al, &opts)
                };
                let (x, y) = (load(&foil), load(&table));
                let scale = 0.5 * opts.density_kg_m3 * flow.chord_m * speed * speed;
                let c = flow.chord_m;
                for (p, q) in [(x.f_z, y.f_z), (x.f_t, y.f_t), (x.m_ea / c, y.m_ea / c)] {
                    worst = worst.max((p - q).abs() / scale);
                }
            }
        }
        assert!(worst < 1e-3, "worst {worst:e}");
    }
}
