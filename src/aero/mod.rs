//! Blade-element aerodynamics: section loads (quasi-steady, with the indicial lift deficiency
//! as an option) and inflow models. Pure numerics, SI units, angles in radians.
//!
//! Section velocities (per unit span, rotating blade frame, air relative to the blade):
//! U_T toward the trailing edge (positive in normal flow), U_P down through the disk, U_R
//! outboard. With inflow angle phi = atan2(U_P, U_T) and geometric pitch theta (control +
//! twist + elastic twist + fault offset), the angle of attack is alpha = theta - phi. Lift is
//! perpendicular and drag parallel to the resultant; resolved into the blade frame they give
//! F_z = L cos phi - D sin phi (up) and F_t = -(L sin phi + D cos phi) (toward the leading edge).

pub mod indicial;
pub mod inflow;

use crate::rotor::Airfoil;

/// Quasi-steady or indicial unsteady lift.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AeroKind {
    QuasiSteady,
    Unsteady,
}

/// Aerodynamic model options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroOptions {
    pub kind: AeroKind,
    /// Indicial coefficients for the unsteady option.
    pub indicial: indicial::Indicial,
    /// Prandtl-Glauert lift-slope correction 1/sqrt(1 - M^2) (M capped at 0.9).
    pub compressibility: bool,
    /// Clip the lift coefficient to [cl_min, cl_max].
    pub stall: bool,
    /// Tip-loss factor B: no lift outboard of B R (1.0 = none).
    pub tip_loss_b: f64,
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
            compressibility: true,
            stall: true,
            tip_loss_b: 0.97,
            root_cutout_r: 0.15,
            small_angle: false,
            pitch_rate: true,
            density_kg_m3: crate::units::RHO_SEA_LEVEL_KG_PER_M3,
            speed_of_sound_m_s: 340.29,
        }
    }
}

/// Aerodynamic fault increments of one blade.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AeroIncrements {
    /// Rigid pitch offset of the whole blade, rad (misadjusted pitch link).
    pub pitch_offset_rad: f64,
    /// Span-limited increments (tab, damaged flap).
    pub spans: Vec<SpanIncrement>,
}

/// Increments over r1 <= r <= r2 (m): zero-lift angle (rad, positive raises the zero-lift
/// angle and so lowers lift), lift at zero angle, and pitching moment coefficient (nose up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpanIncrement {
    pub r1_m: f64,
    pub r2_m: f64,
    pub d_alpha0_rad: f64,
    pub d_cl0: f64,
    pub d_cm: f64,
}

impl AeroIncrements {
    /// Sum of the increments at radius r: (d_alpha0, d_cl0, d_cm).
    pub fn at(&self, r: f64) -> (f64, f64, f64) {
        let mut out = (0.0, 0.0, 0.0);
        for s in &self.spans {
            if r >= s.r1_m && r <= s.r2_m {
                out.0 += s.d_alpha0_rad;
                out.1 += s.d_cl0;
                out.2 += s.d_cm;
            }
        }
        out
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
/// d_alpha0) + cl0 + d_cl0, with compressibility, and the reverse-flow handling (flow from the
/// trailing edge: angle re-wrapped to (-pi/2, pi/2], camber reversed).
pub fn cl_quasi_steady(
    flow: &SectionFlow,
    airfoil: &Airfoil,
    inc: (f64, f64, f64),
    opts: &AeroOptions,
) -> (f64, f64) {
    let alpha = angle_of_attack(flow, opts);
    let (alpha, camber) = if opts.small_angle {
        (alpha, 1.0)
    } else if alpha.abs() > std::f64::consts::FRAC_PI_2 {
        (wrap_half(alpha - std::f64::consts::PI), -1.0)
    } else {
        (alpha, 1.0)
    };
    let a = lift_slope(flow, airfoil, opts);
    let cl = camber * (airfoil.cl0 + inc.1) + a * (alpha - inc.0);
    (cl, alpha)
}

/// Wraps an angle into (-pi, pi]; non-finite input passes through (and is caught by the
/// solvers' divergence checks).
fn wrap_half(a: f64) -> f64 {
    use std::f64::consts::PI;
    if !a.is_finite() {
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

fn lift_slope(flow: &SectionFlow, airfoil: &Airfoil, opts: &AeroOptions) -> f64 {
    if opts.compressibility && !opts.small_angle {
        let m = (flow.u_t.hypot(flow.u_p) / opts.speed_of_sound_m_s).min(0.9);
        airfoil.lift_slope_per_rad / (1.0 - m * m).sqrt()
    } else {
        airfoil.lift_slope_per_rad
    }
}

/// Section loads from a lift coefficient `cl_c` (quasi-steady, or circulatory after the
/// deficiency) at angle `alpha`.
pub fn section_loads(
    flow: &SectionFlow,
    airfoil: &Airfoil,
    inc: (f64, f64, f64),
    cl_c: f64,
    alpha: f64,
    opts: &AeroOptions,
) -> SectionLoads {
    let cl = if opts.stall && !opts.small_angle {
        cl_c.clamp(airfoil.cl_min, airfoil.cl_max)
    } else {
        cl_c
    };
    let cd = airfoil.cd0 + airfoil.cd1_per_rad * alpha + airfoil.cd2_per_rad2 * alpha * alpha;
    let q = 0.5 * opts.density_kg_m3 * flow.chord_m;
    let cm = airfoil.cm0 + inc.2;
    if opts.small_angle {
        let l = q * flow.u_t * flow.u_t * cl;
        return SectionLoads {
            f_z: l,
            f_t: -q * (flow.u_t * flow.u_p * cl + flow.u_t * flow.u_t * cd),
            m_ea: q * flow.u_t * flow.u_t * (flow.chord_m * cm) + l * flow.ac_offset_m,
            alpha,
            cl,
        };
    }
    let u2 = flow.u_t * flow.u_t + flow.u_p * flow.u_p;
    let u = u2.sqrt();
    let (l, d) = (q * u2 * cl, q * u2 * cd);
    let cm = if opts.pitch_rate && flow.u_t > 0.0 && u > 0.0 {
        cm - std::f64::consts::FRAC_PI_4 * flow.chord_m * flow.theta_dot / u
    } else {
        cm
    };
    // cos phi = U_T/U, sin phi = U_P/U.
    let (c, s) = if u > 0.0 {
        (flow.u_t / u, flow.u_p / u)
    } else {
        (1.0, 0.0)
    };
    SectionLoads {
        f_z: l * c - d * s,
        f_t: -(l * s + d * c),
        m_ea: q * u2 * flow.chord_m * cm + (l * c - d * s) * flow.ac_offset_m,
        alpha,
        cl,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        }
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
        };
        let (cl, a) = cl_quasi_steady(&f, &foil(), (0.0, 0.0, 0.0), &o);
        assert!((cl - 5.73 * 0.05).abs() < 1e-12 && (a - 0.05).abs() < 1e-15);
        let l = section_loads(&f, &foil(), (0.0, 0.0, 0.0), cl, a, &o);
        let q = 0.5 * 1.225 * 0.5 * 200.0 * 200.0;
        assert!((l.f_z - q * cl).abs() < 1e-9 * q);
        assert!((l.f_t + q * 0.01).abs() < 1e-9 * q);
        // Stall clips, a zero-lift increment lowers lift, a pitch-rate raises alpha.
        let (cl, _) = cl_quasi_steady(
            &SectionFlow { theta: 0.5, ..f },
            &foil(),
            (0.0, 0.0, 0.0),
            &o,
        );
        let l = section_loads(&f, &foil(), (0.0, 0.0, 0.0), cl, 0.5, &o);
        assert_eq!(l.cl, 1.4);
        let (cl2, _) = cl_quasi_steady(&f, &foil(), (0.01, 0.0, 0.0), &o);
        assert!((cl2 - 5.73 * 0.04).abs() < 1e-12);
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
        };
        let (cl, a) = cl_quasi_steady(&f, &foil(), (0.0, 0.0, 0.0), &o);
        // Flow from the trailing edge at nose-up pitch pushes the section down.
        let l = section_loads(&f, &foil(), (0.0, 0.0, 0.0), cl, a, &o);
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
        };
        let (cl, a) = cl_quasi_steady(&f, &foil, (0.0, 0.0, 0.0), &o);
        let l = section_loads(&f, &foil, (0.0, 0.0, 0.0), cl, a, &o);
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
}
