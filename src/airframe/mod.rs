//! Airframe aerodynamics for free-flight trim: the fuselage's drag, lift and pitching moment
//! against its angle of attack, a horizontal stabilator with its incidence schedule, and a
//! tail rotor whose thrust balances the yaw and whose power follows from momentum theory.
//! The structural airframe (modes, seat vibration) is [`crate::fuselage`]; this module is
//! what the airframe's air loads add to the trim's force and moment balance
//! ([`crate::trim::problem::Propulsive`]).
//!
//! Frames. The shaft frame is the trim's (x aft, y starboard, z up, origin at the hub). The
//! airframe frame has the same origin and y axis, x aft along the fuselage reference line:
//! the shaft is tilted forward on the airframe by `shaft_tilt_rad`, so a vector v in the
//! airframe frame is R_y(tilt) v in the shaft frame (R_y as the trim's earth-to-shaft pitch:
//! the shaft's z axis leans forward, towards -x of the airframe). The fuselage's nose-up
//! pitch attitude is `shaft_tilt - alpha_s`. Positions are relative to the hub in the
//! airframe frame, m.
//!
//! Component models (GenHel's, Howlett 1981, NASA CR-166309, sections 5.2-5.4; the shipped
//! UH-60A data are its tables, `presets/uh60a.toml`):
//! - the air at a component is the free stream plus the main rotor's wash, `kx v0` aft and
//!   `kz v0` down in the airframe frame, with `v0` the rotor's mean induced velocity and the
//!   factors interpolated against the wake skew angle and the longitudinal flapping
//!   ([`RotorWash`]; none: no wash);
//! - fuselage: D/q, L/q and M/q (wind axes, nose-up moment) against the angle of attack of
//!   its washed air, at its reference point; sideslip is not modelled (the trim flies with
//!   none); tables run over +/-90 deg, and air from behind (the wash turned forward near
//!   hover) is read at the angle +/-180 (an assumption for a fuselage, which is not the same
//!   from behind);
//! - stabilator: the local free stream scaled by the square root of a dynamic-pressure ratio
//!   and turned down by the fuselage's downwash (both against the fuselage's angle of
//!   attack), plus the rotor wash; lift and drag coefficients against its own angle of attack
//!   (local flow angle plus incidence, trailing edge down positive); its incidence scheduled
//!   against airspeed;
//! - tail rotor: its thrust is whatever closes the yaw balance about the CG (the trim's yaw
//!   row is solved in closed form, no new unknown), along its shaft (starboard, canted up by
//!   `cant`); its power is kappa T v + T V_axial + the profile power
//!   sigma cd0 / 8 (1 + 4.65 mu^2) rho A (Omega R)^3, v from Glauert's momentum balance
//!   T = 2 rho A v sqrt(V_inplane^2 + (V_axial + v)^2) (Leishman, *Principles of Helicopter
//!   Aerodynamics*, 2nd ed., chapters 2 and 5). No fin blockage, no wash on the tail rotor.
//!
//! The fin, the main rotor's swirl on the empennage and the fuselage's sideslip tables are
//! not modelled (zero sideslip: their mean effect on the longitudinal trim is small; their
//! drag belongs in the helicopter's extra flat-plate area).

pub mod file;

use crate::linalg::cross;

/// A table y(x), linear between its points and held at its end values beyond them.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Curve {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl Curve {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Curve {
            x: vec![0.0],
            y: vec![v],
        }
    }

    /// y at `x` (`self.x` strictly increasing, same length as `self.y`, at least one point:
    /// the file parser's checks).
    pub fn at(&self, x: f64) -> f64 {
        let n = self.x.len();
        if n == 1 || x <= self.x[0] {
            return self.y[0];
        }
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        let i = self.x.partition_point(|&v| v <= x).clamp(1, n - 1);
        let (x0, x1) = (self.x[i - 1], self.x[i]);
        let t = (x - x0) / (x1 - x0);
        self.y[i - 1] + t * (self.y[i] - self.y[i - 1])
    }
}

/// The main rotor's wash at a component: velocity factors on the rotor's mean induced
/// velocity, aft (`kx`) and down (`kz`) in the airframe frame, against the wake skew angle
/// (rows' columns) and the longitudinal flapping a1, disc aft positive (one row per
/// flapping value). Bilinear, held at the table's edges.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RotorWash {
    pub skew_deg: Vec<f64>,
    pub flapping_deg: Vec<f64>,
    pub kx: Vec<Vec<f64>>,
    pub kz: Vec<Vec<f64>>,
}

impl RotorWash {
    /// (kx, kz) at wake skew `chi_deg` and flapping `a1_deg`.
    pub fn at(&self, chi_deg: f64, a1_deg: f64) -> (f64, f64) {
        let row = |t: &[Vec<f64>], j: usize| {
            Curve {
                x: self.skew_deg.clone(),
                y: t[j].clone(),
            }
            .at(chi_deg)
        };
        let across = |t: &[Vec<f64>]| {
            let ys: Vec<f64> = (0..self.flapping_deg.len()).map(|j| row(t, j)).collect();
            Curve {
                x: self.flapping_deg.clone(),
                y: ys,
            }
            .at(a1_deg)
        };
        (across(&self.kx), across(&self.kz))
    }
}

/// The fuselage's aerodynamics at its reference point (GenHel's wind-tunnel mounting point).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Fuselage {
    pub reference_m: [f64; 3],
    /// D/q, L/q (m^2) and M/q (m^3, nose up) against the angle of attack, deg.
    pub drag_m2: Curve,
    pub lift_m2: Curve,
    pub pitch_m3: Curve,
    pub wash: Option<RotorWash>,
}

/// A horizontal stabilator.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Stabilator {
    pub position_m: [f64; 3],
    pub area_m2: f64,
    /// Lift and drag coefficients against the stabilator's angle of attack, deg.
    pub cl: Curve,
    pub cd: Curve,
    /// Incidence (trailing edge down positive), deg, against airspeed, m/s.
    pub incidence_deg: Curve,
    /// Dynamic-pressure ratio and the fuselage's downwash (deg) against the fuselage's angle
    /// of attack, deg.
    pub q_ratio: Curve,
    pub downwash_deg: Curve,
    pub wash: Option<RotorWash>,
}

/// A tail rotor.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TailRotor {
    /// Hub position, m.
    pub position_m: [f64; 3],
    pub radius_m: f64,
    pub solidity: f64,
    pub omega_rad_s: f64,
    /// Thrust to starboard, tilted up by the cant angle, rad.
    pub cant_rad: f64,
    pub cd0: f64,
    pub induced_power_factor: f64,
}

/// The airframe's aerodynamic components.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Airframe {
    pub name: String,
    /// Forward tilt of the shaft on the airframe, rad.
    pub shaft_tilt_rad: f64,
    pub fuselage: Option<Fuselage>,
    pub stabilator: Option<Stabilator>,
    pub tail_rotor: Option<TailRotor>,
}

/// What the airframe sees at a trim point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirframeState {
    pub density_kg_m3: f64,
    /// Airspeed, m/s (the stabilator schedule's argument).
    pub airspeed_m_s: f64,
    /// The free stream (air relative to the aircraft) in the shaft frame, m/s.
    pub air_shaft_m_s: [f64; 3],
    /// The main rotor's mean induced velocity, m/s, down through the disc.
    pub induced_m_s: f64,
    /// Wake skew angle atan(mu / lambda), rad.
    pub skew_rad: f64,
    /// Longitudinal flapping a1 (disc aft positive), rad.
    pub flapping_a1_rad: f64,
    /// Centre of gravity relative to the hub, shaft frame, m.
    pub cg_m: [f64; 3],
    /// Yaw moment about the CG (shaft z) of everything but the airframe (the main rotor's
    /// torque and its hub forces' moment), N m: the tail rotor's thrust cancels it with the
    /// airframe's own.
    pub yaw_to_balance_n_m: f64,
}

/// The airframe's loads at a trim point.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct AirframeLoads {
    /// Force on the aircraft, shaft frame, N.
    pub force_n: [f64; 3],
    /// Moment about the CG, shaft frame, N m.
    pub moment_n_m: [f64; 3],
    pub fuselage_alpha_deg: f64,
    pub stabilator_incidence_deg: f64,
    pub stabilator_alpha_deg: f64,
    pub tail_rotor_thrust_n: f64,
    pub tail_rotor_power_w: f64,
}

fn add(a: &mut [f64; 3], b: [f64; 3]) {
    for i in 0..3 {
        a[i] += b[i];
    }
}

/// Forces and their moments about the CG, summed over components.
struct Sum {
    cg: [f64; 3],
    force: [f64; 3],
    moment: [f64; 3],
}

impl Sum {
    /// Adds force `f` at point `p` and couple `m`.
    fn at(&mut self, p: [f64; 3], f: [f64; 3], m: [f64; 3]) {
        let r = [p[0] - self.cg[0], p[1] - self.cg[1], p[2] - self.cg[2]];
        add(&mut self.force, f);
        add(&mut self.moment, cross(r, f));
        add(&mut self.moment, m);
    }
}

/// The trim's pitch rotation R_y(a): earth (or airframe) to shaft.
pub fn pitch(a: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]]
}

/// The flow angle of `air` (airframe frame), deg, air from below positive, as the tables read
/// it: within +/-90 deg. Air from behind (the rotor's wash turned forward at low speed) is read
/// at the angle its chord line makes with the flow from the other edge (the angle +/-180), as
/// for a section that is the same seen from either edge; the force's directions follow the
/// air itself ([`drag_and_lift`]), which makes that reading consistent (a section's force in
/// reversed flow is its force at the wrapped angle, turned with the flow).
fn table_angle_deg(flow_deg: f64) -> f64 {
    if flow_deg > 90.0 {
        flow_deg - 180.0
    } else if flow_deg < -90.0 {
        flow_deg + 180.0
    } else {
        flow_deg
    }
}

/// Air loads in the x-z plane of a component: drag along the air's direction, lift normal
/// to it (the drag's direction turned 90 deg towards +z for air from the front), from the air
/// velocity `air` (airframe frame) and the coefficients as areas (D/q, L/q).
fn drag_and_lift(rho: f64, air: [f64; 3], d_m2: f64, l_m2: f64) -> [f64; 3] {
    let q = 0.5 * rho * (air[0] * air[0] + air[1] * air[1] + air[2] * air[2]);
    let a = air[2].atan2(air[0]);
    let (s, c) = a.sin_cos();
    // Drag along (cos a, 0, sin a), lift along (-sin a, 0, cos a).
    [q * (d_m2 * c - l_m2 * s), 0.0, q * (d_m2 * s + l_m2 * c)]
}

impl Airframe {
    /// A vector of the airframe frame in the shaft frame.
    pub fn to_shaft(&self, v: [f64; 3]) -> [f64; 3] {
        pitch(self.shaft_tilt_rad, v)
    }

    /// A vector of the shaft frame in the airframe frame.
    pub fn to_airframe(&self, v: [f64; 3]) -> [f64; 3] {
        pitch(-self.shaft_tilt_rad, v)
    }

    /// The air `air` (airframe frame) at a component with the main rotor's wash added.
    fn washed(wash: Option<&RotorWash>, air: [f64; 3], s: &AirframeState) -> [f64; 3] {
        match wash {
            None => air,
            Some(w) => {
                let (kx, kz) = w.at(s.skew_rad.to_degrees(), s.flapping_a1_rad.to_degrees());
                [
                    air[0] + kx * s.induced_m_s,
                    air[1],
                    air[2] - kz * s.induced_m_s,
                ]
            }
        }
    }

    /// The loads at `s`.
    pub fn loads(&self, s: &AirframeState) -> AirframeLoads {
        let rho = s.density_kg_m3;
        let air = self.to_airframe(s.air_shaft_m_s);
        let cg_af = self.to_airframe(s.cg_m);
        let mut out = AirframeLoads::default();
        // Force and moment about the CG, airframe frame.
        let mut sum = Sum {
            cg: cg_af,
            force: [0.0; 3],
            moment: [0.0; 3],
        };
        // The fuselage's angle of attack (with its own wash) also sets the stabilator's
        // interference; without a fuselage, the free stream's.
        let mut alpha_wf_deg = table_angle_deg(air[2].atan2(air[0]).to_degrees());
        if let Some(f) = &self.fuselage {
            let a = Self::washed(f.wash.as_ref(), air, s);
            let q = 0.5 * rho * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
            alpha_wf_deg = table_angle_deg(a[2].atan2(a[0]).to_degrees());
            let force = drag_and_lift(
                rho,
                a,
                f.drag_m2.at(alpha_wf_deg),
                f.lift_m2.at(alpha_wf_deg),
            );
            // Nose up is positive rotation about +y (z towards x: the nose, at -x, rises).
            let m = [0.0, q * f.pitch_m3.at(alpha_wf_deg), 0.0];
            sum.at(f.reference_m, force, m);
        }
        out.fuselage_alpha_deg = alpha_wf_deg;
        if let Some(h) = &self.stabilator {
            let kq = h.q_ratio.at(alpha_wf_deg).max(0.0).sqrt();
            let eps = h.downwash_deg.at(alpha_wf_deg).to_radians();
            // The local stream: scaled, then turned down by the fuselage's downwash.
            let local = [kq * air[0], kq * air[1], kq * (air[2] - eps * air[0])];
            let a = Self::washed(h.wash.as_ref(), local, s);
            let incidence = h.incidence_deg.at(s.airspeed_m_s);
            let alpha = table_angle_deg(a[2].atan2(a[0]).to_degrees() + incidence);
            let force = drag_and_lift(
                rho,
                a,
                h.area_m2 * h.cd.at(alpha),
                h.area_m2 * h.cl.at(alpha),
            );
            sum.at(h.position_m, force, [0.0; 3]);
            out.stabilator_incidence_deg = incidence;
            out.stabilator_alpha_deg = alpha;
        }
        if let Some(t) = &self.tail_rotor {
            // Yaw about the shaft axis: what is left after the rotor and the other
            // components, cancelled by the thrust along d.
            let d = [0.0, t.cant_rad.cos(), t.cant_rad.sin()];
            let yaw_shaft = |m: [f64; 3]| self.to_shaft(m)[2];
            let r = [
                t.position_m[0] - cg_af[0],
                t.position_m[1] - cg_af[1],
                t.position_m[2] - cg_af[2],
            ];
            let per_newton = yaw_shaft(cross(r, d));
            let thrust = if per_newton.abs() > 0.0 {
                -(s.yaw_to_balance_n_m + yaw_shaft(sum.moment)) / per_newton
            } else {
                0.0
            };
            sum.at(
                t.position_m,
                [d[0] * thrust, d[1] * thrust, d[2] * thrust],
                [0.0; 3],
            );
            // Flow through the disc: the axial component against the thrust's direction
            // (inflow), the in-plane rest.
            let v_ax = -(air[0] * d[0] + air[1] * d[1] + air[2] * d[2]) * thrust.signum();
            let v2 = air[0] * air[0] + air[1] * air[1] + air[2] * air[2];
            let v_ip = (v2 - v_ax * v_ax).max(0.0).sqrt();
            out.tail_rotor_thrust_n = thrust;
            out.tail_rotor_power_w = t.power_w(rho, thrust.abs(), v_ip, v_ax);
        }
        out.force_n = self.to_shaft(sum.force);
        out.moment_n_m = self.to_shaft(sum.moment);
        out
    }
}

impl TailRotor {
    /// Disc area, m^2.
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.radius_m * self.radius_m
    }

    /// Glauert's induced velocity (m/s) at thrust `thrust` (N, >= 0) with in-plane and
    /// axial (into the disc, with the induced flow) free-stream components: the root of
    /// T = 2 rho A v sqrt(V_ip^2 + (V_ax + v)^2), by Newton from the hover value (the
    /// residual is monotone in v for V_ax >= 0; a descent beyond the windmill state is
    /// outside the model).
    pub fn induced_m_s(&self, rho: f64, thrust: f64, v_ip: f64, v_ax: f64) -> f64 {
        let a = self.area_m2();
        let vh2 = thrust / (2.0 * rho * a);
        if vh2 <= 0.0 {
            return 0.0;
        }
        let mut v = vh2.sqrt();
        for _ in 0..50 {
            let w = v_ax + v;
            let s = (v_ip * v_ip + w * w).sqrt();
            let f = v * s - vh2;
            let df = s + v * w / s;
            let dv = f / df;
            v = (v - dv).max(1e-9);
            if dv.abs() < 1e-12 * (1.0 + v) {
                break;
            }
        }
        v
    }

    /// Shaft power, W: induced (kappa T v), climb (T V_ax) and profile.
    pub fn power_w(&self, rho: f64, thrust: f64, v_ip: f64, v_ax: f64) -> f64 {
        let v = self.induced_m_s(rho, thrust, v_ip, v_ax);
        let vt = self.omega_rad_s * self.radius_m;
        let mu = v_ip / vt;
        let profile = self.solidity * self.cd0 / 8.0
            * (1.0 + 4.65 * mu * mu)
            * rho
            * self.area_m2()
            * vt.powi(3);
        self.induced_power_factor * thrust * v + thrust * v_ax + profile
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(x: &[f64], y: &[f64]) -> Curve {
        Curve {
            x: x.to_vec(),
            y: y.to_vec(),
        }
    }

    fn state(v: f64) -> AirframeState {
        AirframeState {
            density_kg_m3: 1.225,
            airspeed_m_s: v,
            air_shaft_m_s: [v, 0.0, 0.0],
            induced_m_s: 0.0,
            skew_rad: std::f64::consts::FRAC_PI_2,
            flapping_a1_rad: 0.0,
            cg_m: [0.0, 0.0, 0.0],
            yaw_to_balance_n_m: 0.0,
        }
    }

    #[test]
    fn curves_are_linear_and_held_at_their_ends() {
        let c = curve(&[-10.0, 0.0, 10.0], &[2.0, 1.0, 3.0]);
        assert_eq!(c.at(-20.0), 2.0);
        assert_eq!(c.at(20.0), 3.0);
        assert!((c.at(5.0) - 2.0).abs() < 1e-15);
        assert!((c.at(-2.5) - 1.25).abs() < 1e-15);
        assert_eq!(Curve::constant(4.0).at(1e9), 4.0);
    }

    #[test]
    fn a_flat_plate_fuselage_is_drag_along_the_stream_at_any_attitude() {
        // D/q = f, no lift or moment, at the CG: D = q f along the free stream, whatever the
        // shaft tilt on the airframe (it only changes the frame the angle is read in).
        for tilt in [0.0f64, 3.0, -5.0] {
            let af = Airframe {
                name: "plate".into(),
                shaft_tilt_rad: tilt.to_radians(),
                fuselage: Some(Fuselage {
                    reference_m: [0.0, 0.0, 0.0],
                    drag_m2: Curve::constant(2.0),
                    lift_m2: Curve::constant(0.0),
                    pitch_m3: Curve::constant(0.0),
                    wash: None,
                }),
                stabilator: None,
                tail_rotor: None,
            };
            let mut s = state(50.0);
            let a = 0.1f64;
            s.air_shaft_m_s = pitch(a, [50.0, 0.0, 0.0]);
            let l = af.loads(&s);
            let d = 0.5 * 1.225 * 2500.0 * 2.0;
            let expect = pitch(a, [d, 0.0, 0.0]);
            for i in 0..3 {
                assert!((l.force_n[i] - expect[i]).abs() < 1e-9 * d, "{tilt} {i}");
                assert!(l.moment_n_m[i].abs() < 1e-9 * d);
            }
            // The fuselage's angle of attack is the stream's in the airframe frame.
            let alpha = -(a - tilt.to_radians()).to_degrees();
            assert!((l.fuselage_alpha_deg - alpha).abs() < 1e-9);
        }
    }

    #[test]
    fn a_stabilator_aft_of_the_cg_pitches_the_nose_down_with_lift() {
        // Thin-airfoil slope, 5 m aft of the CG, 4 deg incidence in a stream along x: lift
        // up L = q S a alpha, moment about y = r x F = -x_aft L (nose down is negative).
        let af = Airframe {
            name: "tail".into(),
            shaft_tilt_rad: 0.0,
            fuselage: None,
            stabilator: Some(Stabilator {
                position_m: [5.0, 0.0, 0.0],
                area_m2: 3.0,
                cl: curve(&[-10.0, 10.0], &[-1.0, 1.0]),
                cd: Curve::constant(0.0),
                incidence_deg: Curve::constant(4.0),
                q_ratio: Curve::constant(1.0),
                downwash_deg: Curve::constant(0.0),
                wash: None,
            }),
            tail_rotor: None,
        };
        let l = af.loads(&state(60.0));
        let lift = 0.5 * 1.225 * 3600.0 * 3.0 * 0.4;
        assert!((l.force_n[2] - lift).abs() < 1e-9 * lift);
        assert!((l.moment_n_m[1] + 5.0 * lift).abs() < 1e-9 * lift);
        assert!((l.stabilator_alpha_deg - 4.0).abs() < 1e-12);
    }

    #[test]
    fn the_tail_rotor_closes_the_yaw_and_hovers_at_momentum_theory_power() {
        let t = TailRotor {
            position_m: [9.9, 0.0, 0.0],
            radius_m: 1.68,
            solidity: 0.19,
            omega_rad_s: 124.6,
            cant_rad: 0.0,
            cd0: 0.0,
            induced_power_factor: 1.0,
        };
        let af = Airframe {
            name: "tr".into(),
            shaft_tilt_rad: 0.0,
            fuselage: None,
            stabilator: None,
            tail_rotor: Some(t.clone()),
        };
        let mut s = state(0.0);
        s.yaw_to_balance_n_m = -50_000.0; // the rotor's torque reaction (Mz < 0)
        let l = af.loads(&s);
        let thrust = 50_000.0 / 9.9;
        assert!((l.tail_rotor_thrust_n - thrust).abs() < 1e-9 * thrust);
        assert!((l.moment_n_m[2] - 50_000.0).abs() < 1e-6);
        assert!((l.force_n[1] - thrust).abs() < 1e-9 * thrust);
        // Hover: P = T sqrt(T / (2 rho A)) exactly.
        let p = thrust * (thrust / (2.0 * 1.225 * t.area_m2())).sqrt();
        assert!((l.tail_rotor_power_w - p).abs() < 1e-9 * p);
        // Edgewise flight far above the induced velocity: v -> T / (2 rho A V).
        let v = t.induced_m_s(1.225, thrust, 80.0, 0.0);
        let glauert = thrust / (2.0 * 1.225 * t.area_m2() * 80.0);
        assert!((v - glauert).abs() < 0.01 * glauert);
    }

    #[test]
    fn rotor_wash_interpolates_bilinearly() {
        let w = RotorWash {
            skew_deg: vec![0.0, 90.0],
            flapping_deg: vec![-6.0, 6.0],
            kx: vec![vec![0.0, 1.0], vec![2.0, 3.0]],
            kz: vec![vec![1.0, 1.0], vec![1.0, 1.0]],
        };
        let (kx, kz) = w.at(45.0, 0.0);
        assert!((kx - 1.5).abs() < 1e-12 && (kz - 1.0).abs() < 1e-12);
        assert_eq!(w.at(200.0, 20.0).0, 3.0);
    }

    #[test]
    fn air_from_behind_is_read_from_the_other_edge() {
        assert_eq!(table_angle_deg(-135.0), 45.0);
        assert_eq!(table_angle_deg(100.0), -80.0);
        assert_eq!(table_angle_deg(30.0), 30.0);
        // A stabilator (cl 0.1 per deg, no drag) in air from behind, 5 deg from below: read at
        // -5 deg, its lift turned with the flow, it carries the force of its mirror image in
        // air from the front, 5 deg from below: the same lift up, the x share mirrored.
        let plate = |air: [f64; 3]| {
            let af = Airframe {
                name: "p".into(),
                shaft_tilt_rad: 0.0,
                fuselage: None,
                stabilator: Some(Stabilator {
                    position_m: [0.0, 0.0, 0.0],
                    area_m2: 1.0,
                    cl: curve(&[-10.0, 10.0], &[-1.0, 1.0]),
                    cd: Curve::constant(0.0),
                    incidence_deg: Curve::constant(0.0),
                    q_ratio: Curve::constant(1.0),
                    downwash_deg: Curve::constant(0.0),
                    wash: None,
                }),
                tail_rotor: None,
            };
            let mut s = state(30.0);
            s.air_shaft_m_s = air;
            af.loads(&s).force_n
        };
        let a = 5f64.to_radians();
        let front = plate([30.0 * a.cos(), 0.0, 30.0 * a.sin()]);
        let behind = plate([-30.0 * a.cos(), 0.0, 30.0 * a.sin()]);
        // Mirror x: the force's x flips, its z stays.
        assert!((front[0] + behind[0]).abs() < 1e-9 && (front[2] - behind[2]).abs() < 1e-9);
        assert!(front[2] > 0.0);
    }
}
