//! The hub's motion as one blade sees it (two-way rotor-fuselage coupling): fixed-frame
//! harmonics of the hub's six displacements, in the blade's own azimuth, and what they do to
//! the blade in its rotating frame, which moves and tilts with the hub. Linear in the motion
//! (small hub displacements and rotations). Pure numerics.
//!
//! Hub frame of the crate: x aft, y starboard, z up; the hub displaces by (x, y, z) and turns
//! by (roll a_x, pitch a_y, yaw a_z) about those axes; blade k at azimuth psi has e_r = (cos,
//! sin, 0) and e_t = (-sin, cos, 0). A point of the undeflected blade at radius r sits at
//! h + r e_r + a x r e_r; in the frame that turns and tilts with the hub (where the blade's
//! equations are written, the centrifugal force following the tilted disk) its acceleration is
//!
//! - normal: z'' + r (a_x'' sin psi - a_y'' cos psi) + 2 Omega r (a_x' cos psi + a_y' sin psi)
//!   (the hub's heave, the tilt's angular acceleration, and the gyroscopic term of a tilting
//!   rotor);
//! - in-plane (lead): -x'' sin psi + y'' cos psi + r a_z'';
//! - radial: x'' cos psi + y'' sin psi - 2 Omega r a_z' (the Coriolis term of yaw rate);
//!
//! and the air it meets changes by the same point's velocity, h' . e + (a' x r e_r) . e, and by
//! the free stream V (aft) resolved in the tilted frame: U_T gains -x' sin + y' cos + r a_z' +
//! V a_z cos psi, U_R (outboard) gains -(x' cos + y' sin) - V a_z sin psi, U_P (down through
//! the disk) gains z' + r (a_x' sin psi - a_y' cos psi) - V a_y. The loads the blades put on
//! the hub are resolved back to the airframe through the same tilt, F + a x F
//! (`RotorModel`'s hub sum).

use super::model::Azimuth;

/// The hub's six displacements [x, y, z (m), a_x, a_y, a_z (rad)] over a revolution of one
/// blade's azimuth psi = Omega t: d(psi) = sum over harmonics of c_n cos n psi + s_n sin n psi.
/// Empty: the hub does not move.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BaseMotion {
    pub harmonics: Vec<BaseHarmonic>,
}

/// One harmonic of the hub's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseHarmonic {
    pub n: usize,
    pub cos: [f64; 6],
    pub sin: [f64; 6],
}

/// The hub's displacement, velocity and acceleration (time derivatives) at one azimuth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseState {
    pub d: [f64; 6],
    pub v: [f64; 6],
    pub a: [f64; 6],
}

/// The base motion at one azimuth in a blade's rotating frame, as coefficients of the radius r:
/// the section flow's changes (m/s) and the undeflected blade's acceleration (m/s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeBase {
    /// U_T gains ut0 + r ut1, U_R gains ur0, U_P gains up0 + r up1.
    pub ut0: f64,
    pub ut1: f64,
    pub ur0: f64,
    pub up0: f64,
    pub up1: f64,
    /// Acceleration normal (az), in-plane toward the leading edge (at) and radial (ar):
    /// x0 + r x1.
    pub az0: f64,
    pub az1: f64,
    pub at0: f64,
    pub at1: f64,
    pub ar0: f64,
    pub ar1: f64,
}

impl BaseMotion {
    /// Whether the hub stands still.
    pub fn is_zero(&self) -> bool {
        (self.harmonics.iter()).all(|h| h.cos.iter().chain(&h.sin).all(|&v| v == 0.0))
    }

    /// The motion at azimuth `psi` of a rotor turning at `omega_rad_s`.
    pub fn state(&self, psi: f64, omega_rad_s: f64) -> BaseState {
        let mut s = BaseState::default();
        for h in &self.harmonics {
            let w = h.n as f64 * omega_rad_s;
            let (sn, cn) = (h.n as f64 * psi).sin_cos();
            for i in 0..6 {
                let (c, si) = (h.cos[i], h.sin[i]);
                s.d[i] += c * cn + si * sn;
                s.v[i] += w * (si * cn - c * sn);
                s.a[i] -= w * w * (c * cn + si * sn);
            }
        }
        s
    }

    /// The same motion in the azimuth of blade `k` (0-based) of `nb` evenly spaced blades,
    /// the motion being given in blade 0's: psi_0 = psi_k - 2 pi k / nb. A harmonic whose
    /// phase shift is a whole number of turns is copied exactly.
    pub fn seen_by(&self, k: usize, nb: usize) -> BaseMotion {
        BaseMotion {
            harmonics: (self.harmonics.iter())
                .map(|h| {
                    let turns = (h.n * k) % nb;
                    if turns == 0 {
                        return *h;
                    }
                    // c cos n(psi - D) + s sin n(psi - D) in cos n psi and sin n psi.
                    let (sd, cd) =
                        (2.0 * std::f64::consts::PI * turns as f64 / nb as f64).sin_cos();
                    BaseHarmonic {
                        n: h.n,
                        cos: std::array::from_fn(|i| h.cos[i] * cd - h.sin[i] * sd),
                        sin: std::array::from_fn(|i| h.cos[i] * sd + h.sin[i] * cd),
                    }
                })
                .collect(),
        }
    }

    /// Whether every blade of `nb` sees the same motion in its own azimuth (only harmonics
    /// that are multiples of nb move).
    pub fn same_for_every_blade(&self, nb: usize) -> bool {
        (self.harmonics.iter())
            .all(|h| h.n.is_multiple_of(nb) || h.cos.iter().chain(&h.sin).all(|&v| v == 0.0))
    }

    /// The motion at azimuth `az` resolved in the blade's rotating frame, for a rotor turning
    /// at `omega_rad_s` in a free stream of `v_inf_m_s` (aft, in the hub plane).
    pub fn blade(&self, az: &Azimuth, omega_rad_s: f64, v_inf_m_s: f64) -> BladeBase {
        let BaseState { d, v, a } = self.state(az.psi, omega_rad_s);
        let (s, c) = (az.sin, az.cos);
        let om = omega_rad_s;
        BladeBase {
            ut0: -v[0] * s + v[1] * c + v_inf_m_s * d[5] * c,
            ut1: v[5],
            ur0: -(v[0] * c + v[1] * s) - v_inf_m_s * d[5] * s,
            up0: v[2] - v_inf_m_s * d[4],
            up1: v[3] * s - v[4] * c,
            az0: a[2],
            az1: a[3] * s - a[4] * c + 2.0 * om * (v[3] * c + v[4] * s),
            at0: -a[0] * s + a[1] * c,
            at1: a[5],
            ar0: a[0] * c + a[1] * s,
            ar1: -2.0 * om * v[5],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion() -> BaseMotion {
        BaseMotion {
            harmonics: vec![
                BaseHarmonic {
                    n: 1,
                    cos: [1e-3, -2e-3, 3e-4, 1e-4, -2e-4, 5e-5],
                    sin: [-4e-4, 1e-3, 2e-3, -3e-4, 1e-4, -1e-5],
                },
                BaseHarmonic {
                    n: 4,
                    cos: [2e-4, 1e-4, -3e-4, 2e-5, 1e-5, -3e-5],
                    sin: [1e-4, -5e-4, 4e-4, -1e-5, 3e-5, 2e-5],
                },
            ],
        }
    }

    /// The velocity and acceleration are the time derivatives of the displacement (central
    /// differences in psi, step 1e-4 rad: truncation ~1e-8 relative).
    #[test]
    fn the_state_is_the_displacement_and_its_derivatives() {
        let (m, om) = (motion(), 27.0);
        let h = 1e-4;
        for psi in [0.0, 0.7, 2.9, 5.1] {
            let (s, p, q) = (m.state(psi, om), m.state(psi + h, om), m.state(psi - h, om));
            for i in 0..6 {
                let v = om * (p.d[i] - q.d[i]) / (2.0 * h);
                let a = om * om * (p.d[i] - 2.0 * s.d[i] + q.d[i]) / (h * h);
                assert!(
                    (v - s.v[i]).abs() < 1e-7 * (1.0 + s.v[i].abs()),
                    "{v} {}",
                    s.v[i]
                );
                assert!(
                    (a - s.a[i]).abs() < 1e-4 * (1.0 + s.a[i].abs()),
                    "{a} {}",
                    s.a[i]
                );
            }
        }
    }

    /// Blade k's motion at its own azimuth psi_k is blade 0's at psi_k - 2 pi k / nb.
    #[test]
    fn another_blade_sees_the_motion_a_blade_spacing_later() {
        let m = motion();
        for k in 0..4 {
            let mk = m.seen_by(k, 4);
            for psi in [0.3, 1.9, 4.4] {
                let a = mk.state(psi, 1.0).d;
                let b = m.state(psi - std::f64::consts::FRAC_PI_2 * k as f64, 1.0).d;
                for i in 0..6 {
                    assert!((a[i] - b[i]).abs() < 1e-15, "blade {k}: {} {}", a[i], b[i]);
                }
            }
            // The 4/rev harmonic is the same for every blade, bit for bit.
            assert_eq!(mk.harmonics[1], m.harmonics[1]);
        }
        assert!(!m.same_for_every_blade(4));
        let nb_only = BaseMotion {
            harmonics: vec![m.harmonics[1]],
        };
        assert!(nb_only.same_for_every_blade(4));
        assert!(BaseMotion::default().is_zero() && !m.is_zero());
    }

    /// The rotating-frame acceleration of a point of the undeflected blade against the second
    /// derivative of its position, h + r e_r + a x r e_r, seen from the frame that turns with
    /// the hub: the inertial acceleration less the frame's own (the centripetal acceleration
    /// of the point along the tilted e_r), by finite differences in time.
    #[test]
    fn the_blade_acceleration_is_that_of_a_point_on_the_moving_hub() {
        let (m, om, r) = (motion(), 27.0, 6.5);
        let pos = |t: f64| -> [f64; 3] {
            let psi = om * t;
            let d = m.state(psi, om).d;
            let p = [r * psi.cos(), r * psi.sin(), 0.0];
            let al = [d[3], d[4], d[5]];
            let axp = [
                al[1] * p[2] - al[2] * p[1],
                al[2] * p[0] - al[0] * p[2],
                al[0] * p[1] - al[1] * p[0],
            ];
            [0, 1, 2].map(|i| d[i] + p[i] + axp[i])
        };
        let dt = 1e-5;
        for t in [0.01, 0.05, 0.13] {
            let psi = om * t;
            let (a0, ap, am) = (pos(t), pos(t + dt), pos(t - dt));
            let acc: [f64; 3] = std::array::from_fn(|i| (ap[i] - 2.0 * a0[i] + am[i]) / (dt * dt));
            // The frame's centripetal acceleration of the point: -Omega^2 r along the tilted
            // e_r (the displacement's own terms are of second order).
            let d = m.state(psi, om).d;
            let er = [psi.cos(), psi.sin(), 0.0];
            let al = [d[3], d[4], d[5]];
            let axer = [
                al[1] * er[2] - al[2] * er[1],
                al[2] * er[0] - al[0] * er[2],
                al[0] * er[1] - al[1] * er[0],
            ];
            let cent: [f64; 3] = std::array::from_fn(|i| -om * om * r * (er[i] + axer[i]));
            let rel: [f64; 3] = std::array::from_fn(|i| acc[i] - cent[i]);
            // Resolve along e_z, e_t, e_r (the tilt's effect on the axes is second order).
            let et = [-psi.sin(), psi.cos(), 0.0];
            let along = |e: [f64; 3]| (0..3).map(|i| rel[i] * e[i]).sum::<f64>();
            let b = m.blade(&Azimuth::new(psi), om, 0.0);
            let az = b.az0 + r * b.az1;
            let at = b.at0 + r * b.at1;
            let ar = b.ar0 + r * b.ar1;
            let scale = om * om * 1e-3 * r;
            assert!((along([0.0, 0.0, 1.0]) - az).abs() < 1e-3 * scale, "az");
            assert!((along(et) - at).abs() < 1e-3 * scale, "at");
            assert!((along(er) - ar).abs() < 1e-3 * scale, "ar");
        }
    }
}
