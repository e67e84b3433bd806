//! The modal fuselage: a rigid body plus elastic modes, driven by the fixed-frame hub loads,
//! and the vibration it gives at named response stations. Pure numerics; the file format is in
//! [`file`](self::file), shipped models in [`presets`].
//!
//! Coordinates: the hub frame of the crate (origin at the hub centre, x aft, y starboard, z
//! up). The hub loads are the force the rotor puts on the airframe at the hub and the moment
//! about the hub centre. Hub absorbers ([`bifilar`]) act with the airframe's motion
//! ([`Fuselage::response_with`]). By itself the response is one-way; a case with two-way
//! coupling (`ModelOptions::coupling`) puts the rotor on the hub's motion
//! ([`Fuselage::hub_motion`]) and solves the two together.
//!
//! - Rigid body (mass m, inertia tensor I about the CG at c): m a_cg = F,
//!   I alpha = M + (0 - c) x F; a station at p in direction d accelerates
//!   d . (a_cg + alpha x (p - c)). Gyroscopic and gravity terms are second order and dropped.
//! - Elastic mode j (frequency w_j, damping ratio z_j, generalized mass m_j, shape h_j at the
//!   hub's six degrees of freedom and s_jk at station k along its direction):
//!   m_j (eta'' + 2 z_j w_j eta' + w_j^2 eta) = h_j . [F; M], station displacement
//!   sum_j s_jk eta_j.
//!
//! At rotor harmonic n (frequency w = n Omega) a hub load F(psi) = Fc cos n psi + Fs sin n psi is
//! the complex amplitude F^ = Fc - i Fs (F = Re F^ e^{i n psi}); the station acceleration is
//! a^ = rigid + sum_j -w^2 s_jk h_j . F^ / (m_j (w_j^2 - w^2 + 2 i z_j w_j w)), the velocity
//! a^ / (i w), and back in the crate's harmonic convention cos = Re, sin = -Im. Phases are
//! therefore atan2(sin, cos) in the azimuth psi of blade 1 (psi = 0 with blade 1 over the tail),
//! not the tach-referenced clock angle of an RT&B system.

pub mod bifilar;
pub mod file;
pub mod presets;
pub mod punch;

use std::ops::{Add, Div, Mul};

use crate::harmonics::Harmonic;
pub use bifilar::Bifilar;

/// A response station: a point of the airframe and a direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    pub name: String,
    /// Position relative to the hub centre, m.
    pub position_m: [f64; 3],
    /// Unit vector of the measured direction.
    pub direction: [f64; 3],
}

/// A weighted combination of stations (the RT&B A+B vertical and A-B roll).
#[derive(Clone, Debug, PartialEq)]
pub struct Combination {
    pub name: String,
    /// (station index, weight).
    pub terms: Vec<(usize, f64)>,
}

/// An elastic mode of the airframe.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub name: String,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub generalized_mass_kg: f64,
    /// Shape at the hub: x, y, z translations (m) and rotations (rad) per unit modal coordinate.
    pub hub: [f64; 6],
    /// Shape at each station along its direction (m per unit modal coordinate), in station
    /// order.
    pub stations: Vec<f64>,
}

/// A modal fuselage.
#[derive(Clone, Debug, PartialEq)]
pub struct Fuselage {
    pub name: String,
    pub mass_kg: f64,
    /// Inertia tensor about the CG in the hub frame, kg m^2 (symmetric, positive definite).
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// CG relative to the hub centre, m.
    pub cg_m: [f64; 3],
    pub stations: Vec<Station>,
    pub combinations: Vec<Combination>,
    pub modes: Vec<Mode>,
}

/// Complex numbers, just what the frequency response needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct C {
    pub re: f64,
    pub im: f64,
}

impl C {
    pub const ZERO: C = C { re: 0.0, im: 0.0 };
    pub fn new(re: f64, im: f64) -> Self {
        C { re, im }
    }
    pub fn scale(self, k: f64) -> C {
        C::new(self.re * k, self.im * k)
    }
    /// The modulus.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// The complex amplitude of a harmonic (X = Re X^ e^{i n psi}).
    pub fn of(h: &Harmonic) -> C {
        C::new(h.cos, -h.sin)
    }
    /// Back to a harmonic.
    pub fn harmonic(self, n: usize) -> Harmonic {
        Harmonic {
            n,
            cos: self.re,
            sin: -self.im,
        }
    }
}

/// a x b for a complex vector a and a real vector b.
impl Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}

impl Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for C {
    type Output = C;
    fn div(self, o: C) -> C {
        let d = o.re * o.re + o.im * o.im;
        C::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

fn cross(a: [C; 3], b: [f64; 3]) -> [C; 3] {
    [
        a[1].scale(b[2]).add(a[2].scale(-b[1])),
        a[2].scale(b[0]).add(a[0].scale(-b[2])),
        a[0].scale(b[1]).add(a[1].scale(-b[0])),
    ]
}

/// Solves the 3 x 3 symmetric positive-definite system I x = b (Cramer's rule on a small,
/// well-conditioned matrix), for complex b.
fn solve3(i: &[[f64; 3]; 3], b: [C; 3]) -> [C; 3] {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(i);
    let part = |col: usize, re: bool| {
        let mut m = *i;
        for r in 0..3 {
            m[r][col] = if re { b[r].re } else { b[r].im };
        }
        det(&m) / d
    };
    [0, 1, 2].map(|c| C::new(part(c, true), part(c, false)))
}

/// Vibration of one station (or combination) at the rotor harmonics.
#[derive(Clone, Debug, PartialEq)]
pub struct StationResponse {
    pub name: String,
    /// Velocity harmonics 1..=n_max, m/s.
    pub velocity_m_s: Vec<Harmonic>,
    /// Acceleration harmonics 1..=n_max, m/s^2.
    pub acceleration_m_s2: Vec<Harmonic>,
}

/// The airframe's motion at one frequency: the CG's acceleration, the angular acceleration
/// and each elastic mode's modal acceleration (complex amplitudes).
struct Motion {
    a_cg: [C; 3],
    alpha: [C; 3],
    eta_acc: Vec<C>,
}

impl Motion {
    /// The acceleration of the point at `position_m` (from the hub centre) along `direction`,
    /// the elastic modes' shapes there given by `shape(mode)`.
    fn at(
        &self,
        fus: &Fuselage,
        position_m: [f64; 3],
        direction: [f64; 3],
        shape: impl Fn(&Mode) -> f64,
    ) -> C {
        let r = [0, 1, 2].map(|i| position_m[i] - fus.cg_m[i]);
        let axr = cross(self.alpha, r);
        let rigid = (0..3).fold(C::ZERO, |acc, i| {
            acc.add(self.a_cg[i].add(axr[i]).scale(direction[i]))
        });
        (fus.modes.iter())
            .zip(&self.eta_acc)
            .fold(rigid, |acc, (md, e)| acc.add(e.scale(shape(md))))
    }
}

impl Fuselage {
    /// The airframe's motion at angular frequency `w` (rad/s) under hub loads `loads`.
    fn motion(&self, w: f64, loads: [C; 6]) -> Motion {
        let f = [loads[0], loads[1], loads[2]];
        let m = [loads[3], loads[4], loads[5]];
        // Rigid body.
        let a_cg = f.map(|x| x.scale(1.0 / self.mass_kg));
        // Moment about the CG: M + (hub - cg) x F = M - cg x F = M + F x cg.
        let f_x_cg = cross(f, self.cg_m);
        let m_cg = [0, 1, 2].map(|k| m[k].add(f_x_cg[k]));
        let alpha = solve3(&self.inertia_kg_m2, m_cg);
        // Modal coordinates (accelerations): -w^2 eta^.
        let eta_acc: Vec<C> = self
            .modes
            .iter()
            .map(|md| {
                let wj = 2.0 * std::f64::consts::PI * md.frequency_hz;
                let q = (0..6).fold(C::ZERO, |acc, k| acc.add(loads[k].scale(md.hub[k])));
                let den = C::new(wj * wj - w * w, 2.0 * md.damping_ratio * wj * w)
                    .scale(md.generalized_mass_kg);
                q.div(den).scale(-w * w)
            })
            .collect();
        Motion {
            a_cg,
            alpha,
            eta_acc,
        }
    }

    /// Complex acceleration of every station at angular frequency `w` (rad/s) under hub loads
    /// `loads` = [Fx, Fy, Fz, Mx, My, Mz] (complex amplitudes, N and N m).
    pub fn station_accelerations(&self, w: f64, loads: [C; 6]) -> Vec<C> {
        let motion = self.motion(w, loads);
        (self.stations.iter())
            .enumerate()
            .map(|(k, s)| motion.at(self, s.position_m, s.direction, |md| md.stations[k]))
            .collect()
    }

    /// The hub centre's in-plane acceleration (x, y) at frequency `w` under hub loads `loads`.
    pub fn hub_acceleration(&self, w: f64, loads: [C; 6]) -> [C; 2] {
        let a = self.hub_accelerations(w, loads);
        [a[0], a[1]]
    }

    /// The hub centre's six accelerations (translations along x, y, z; angular about them) at
    /// frequency `w` under hub loads `loads`: the rigid body's and the elastic modes' at the
    /// hub, whose translations are those of a station there.
    fn hub_accelerations(&self, w: f64, loads: [C; 6]) -> [C; 6] {
        let motion = self.motion(w, loads);
        std::array::from_fn(|i| {
            if i < 3 {
                let mut d = [0.0; 3];
                d[i] = 1.0;
                motion.at(self, [0.0; 3], d, |md| md.hub[i])
            } else {
                (self.modes.iter())
                    .zip(&motion.eta_acc)
                    .fold(motion.alpha[i - 3], |acc, (md, e)| {
                        acc.add(e.scale(md.hub[i]))
                    })
            }
        })
    }

    /// The hub centre's six displacements (x, y, z in m, rotations about them in rad) at
    /// angular frequency `w` > 0 under hub loads `loads`: its accelerations over -w^2.
    pub fn hub_displacement(&self, w: f64, loads: [C; 6]) -> [C; 6] {
        self.hub_accelerations(w, loads)
            .map(|a| a.scale(-1.0 / (w * w)))
    }

    /// The hub's motion under the rotor's hub harmonics (`hub[c]` holds harmonics 0.. of
    /// component c) and the absorbers, harmonics 1..=`n_max` in blade 1's azimuth: what the
    /// rotor sits on in the two-way coupling. The mean deflection is left out (the airframe
    /// carries the mean loads in trim).
    pub fn hub_motion(
        &self,
        hub: &[Vec<Harmonic>; 6],
        omega_rad_s: f64,
        n_max: usize,
        absorbers: &[Bifilar],
    ) -> crate::dynamics::base::BaseMotion {
        let harmonics = (1..=n_max)
            .map(|n| {
                let loads: [C; 6] = std::array::from_fn(|c| hub[c].get(n).map_or(C::ZERO, C::of));
                let w = n as f64 * omega_rad_s;
                let loads = self.loads_with_absorbers(w, omega_rad_s, loads, absorbers);
                let x = self.hub_displacement(w, loads);
                crate::dynamics::base::BaseHarmonic {
                    n,
                    cos: x.map(|v| v.re),
                    sin: x.map(|v| -v.im),
                }
            })
            .collect();
        crate::dynamics::base::BaseMotion { harmonics }
    }

    /// The hub loads on the airframe at frequency `w` with hub absorbers: the rotor's `loads`
    /// plus the force the absorbers put on the hub as it moves, solved together (the hub's
    /// in-plane motion is linear in the total load; the absorbers' force is their stiffness
    /// on that motion, [`Bifilar::hub_stiffness`]).
    pub fn loads_with_absorbers(
        &self,
        w: f64,
        omega_rad_s: f64,
        loads: [C; 6],
        absorbers: &[Bifilar],
    ) -> [C; 6] {
        if w == 0.0 || absorbers.is_empty() {
            return loads;
        }
        // Sets of absorbers (tuned to different harmonics) add their stiffnesses.
        let k = absorbers.iter().fold([[C::ZERO; 2]; 2], |acc, b| {
            let kb = b.hub_stiffness(w, omega_rad_s);
            [0, 1].map(|r| [0, 1].map(|c| acc[r][c].add(kb[r][c])))
        });
        // Hub displacement X = -a / w^2 with a = a_rotor + A F_a (A: the hub's acceleration
        // per unit Fx, Fy); F_a = K X gives (I + K A / w^2) F_a = -K a_rotor / w^2.
        let a_rotor = self.hub_acceleration(w, loads);
        let unit = |i: usize| {
            let mut l = [C::ZERO; 6];
            l[i] = C::new(1.0, 0.0);
            self.hub_acceleration(w, l)
        };
        let (ax, ay) = (unit(0), unit(1));
        let a = [[ax[0], ay[0]], [ax[1], ay[1]]];
        let s = -1.0 / (w * w);
        let ka = |r: usize, c: usize| k[r][0].mul(a[0][c]).add(k[r][1].mul(a[1][c]));
        let one = |r: usize, c: usize| C::new(f64::from(u8::from(r == c)), 0.0);
        let m = [0, 1].map(|r| [0, 1].map(|c| one(r, c).add(ka(r, c).scale(-s))));
        let rhs = [0, 1].map(|r| {
            k[r][0]
                .mul(a_rotor[0])
                .add(k[r][1].mul(a_rotor[1]))
                .scale(s)
        });
        let det = m[0][0].mul(m[1][1]).add(m[0][1].mul(m[1][0]).scale(-1.0));
        let fx = rhs[0]
            .mul(m[1][1])
            .add(m[0][1].mul(rhs[1]).scale(-1.0))
            .div(det);
        let fy = m[0][0]
            .mul(rhs[1])
            .add(rhs[0].mul(m[1][0]).scale(-1.0))
            .div(det);
        let mut out = loads;
        out[0] = out[0].add(fx);
        out[1] = out[1].add(fy);
        out
    }

    /// Velocity and acceleration harmonics 1..=`n_max` at every station and combination from
    /// the hub harmonics (`hub[c]` holds harmonics 0.. of component c) at rotor speed `omega`.
    pub fn response(
        &self,
        hub: &[Vec<Harmonic>; 6],
        omega_rad_s: f64,
        n_max: usize,
    ) -> Vec<StationResponse> {
        self.response_with(hub, omega_rad_s, n_max, &[])
    }

    /// [`Self::response`] with hub absorbers (none, one set or several) acting with the
    /// airframe ([`Self::loads_with_absorbers`]).
    pub fn response_with(
        &self,
        hub: &[Vec<Harmonic>; 6],
        omega_rad_s: f64,
        n_max: usize,
        absorbers: &[Bifilar],
    ) -> Vec<StationResponse> {
        let ns = self.stations.len();
        let mut acc: Vec<Vec<C>> = vec![Vec::with_capacity(n_max); ns];
        for n in 1..=n_max {
            let loads: [C; 6] = std::array::from_fn(|c| hub[c].get(n).map_or(C::ZERO, C::of));
            let w = n as f64 * omega_rad_s;
            let loads = self.loads_with_absorbers(w, omega_rad_s, loads, absorbers);
            for (k, a) in self.station_accelerations(w, loads).into_iter().enumerate() {
                acc[k].push(a);
            }
        }
        let make = |name: &str, a: &[C]| StationResponse {
            name: name.to_string(),
            acceleration_m_s2: a
                .iter()
                .enumerate()
                .map(|(i, x)| x.harmonic(i + 1))
                .collect(),
            velocity_m_s: a
                .iter()
                .enumerate()
                .map(|(i, x)| {
                    let w = (i + 1) as f64 * omega_rad_s;
                    // v^ = a^ / (i w).
                    x.div(C::new(0.0, w)).harmonic(i + 1)
                })
                .collect(),
        };
        let mut out: Vec<StationResponse> = self
            .stations
            .iter()
            .zip(&acc)
            .map(|(s, a)| make(&s.name, a))
            .collect();
        for cmb in &self.combinations {
            let a: Vec<C> = (0..n_max)
                .map(|i| {
                    cmb.terms
                        .iter()
                        .fold(C::ZERO, |s, &(k, wgt)| s.add(acc[k][i].scale(wgt)))
                })
                .collect();
            out.push(make(&cmb.name, &a));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_arithmetic() {
        let a = C::new(1.0, 2.0);
        let b = C::new(-3.0, 0.5);
        let p = a.mul(b);
        assert_eq!(p, C::new(-4.0, -5.5));
        let q = p.div(b);
        assert!((q.re - 1.0).abs() < 1e-15 && (q.im - 2.0).abs() < 1e-15);
        let h = Harmonic {
            n: 2,
            cos: 0.3,
            sin: -0.7,
        };
        assert_eq!(C::of(&h).harmonic(2), h);
    }

    #[test]
    fn solve3_inverts_a_tensor_with_products() {
        let i = [[4.0, 0.0, -1.0], [0.0, 9.0, 0.0], [-1.0, 0.0, 8.0]];
        let x = [C::new(1.0, -1.0), C::new(2.0, 0.5), C::new(-0.5, 3.0)];
        let b = [0, 1, 2].map(|r| (0..3).fold(C::ZERO, |acc, c| acc.add(x[c].scale(i[r][c]))));
        let y = solve3(&i, b);
        for k in 0..3 {
            assert!((y[k].re - x[k].re).abs() < 1e-14 && (y[k].im - x[k].im).abs() < 1e-14);
        }
    }
}
