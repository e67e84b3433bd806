//! Loads by force summation: blade root shears (aerodynamic minus inertial loads integrated
//! over the span), hinge moments, pitch-link load, tip response, and the six hub loads in the
//! fixed frame with their harmonics.
//!
//! Rotating frame at blade k: e_r outboard, e_t toward the leading edge, e_z up; in the hub
//! frame (x aft, y starboard, z up) e_r = (cos psi_k, sin psi_k, 0), e_t = (-sin psi_k,
//! cos psi_k, 0). The root force a blade puts on the hub is
//! F = F_r e_r + F_t e_t + F_z e_z with
//! - F_r = Omega^2 int m (x + u) dx + 2 Omega int m v_dot dx - int m u_ddot dx -
//!   int (f_z w' + f_t v') dx (centrifugal with the foreshortening
//!   u = -1/2 int (w'^2 + v'^2), radial Coriolis, the foreshortening's inertia, the
//!   aerodynamic forces' tilt on the deflected blade);
//! - F_t = int f_t dx - int m (v_ddot - e_g sin(th) phi_ddot) dx + Omega^2 int m v dx
//!   + Omega^2 int m e_g cos(th) dx (1 + th'^2) + Omega^2 int m e_g sin(th) dx th''
//!   + the Coriolis force of flapping;
//! - F_z = int f_z dx - int m (w_ddot + e_g cos(th) phi_ddot) dx
//!   + Omega^2 int m e_g (sin(th) th'^2 - cos(th) th'') dx;
//!
//! with th the pitch (control plus twist) and th', th'' the control pitch's azimuthal
//! derivatives: the chordwise CG at e_g moves with the cyclic pitch. Complete to second order,
//! these make the mean hub force of any periodic motion the mean aerodynamic force (the
//! inertia of a periodic motion averages to nothing in the fixed frame; test
//! `the_mean_hub_force_is_the_mean_aerodynamic_force`).
//!
//! The moment about the hub centre is e_flap e_r x F_z e_z + e_lag e_r x F_t e_t plus the
//! moments the hinge springs and the lag damper carry: M = -(e F_z + k_flap beta) e_t +
//! (e F_t + k_lag zeta + c_lag zeta_dot) e_z.

use crate::dynamics::model::{ModalBlade, Operating};
use crate::dynamics::periodic::PeriodicSolution;
use crate::harmonics::{Harmonic, analyze};

/// Histories of one blade over a revolution of its own azimuth (N samples).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BladeHistory {
    pub f_r_n: Vec<f64>,
    pub f_t_n: Vec<f64>,
    pub f_z_n: Vec<f64>,
    /// First moment of the aerodynamic normal force about the shaft axis, sum of f_z r, N m
    /// (the lift's lever about the hub, inertia excluded).
    pub lift_moment_n_m: Vec<f64>,
    /// Bound circulation in radial bins, m^2/s ([`crate::dynamics::model::AzimuthLoads`]).
    pub bound_circulation_m2_s: Vec<[f64; crate::dynamics::model::CIRCULATION_BINS]>,
    /// Moment carried by the flap hinge spring, N m (positive flap up).
    pub m_flap_n_m: Vec<f64>,
    /// Moment carried by the lag spring and damper, N m (positive lead).
    pub m_lag_n_m: Vec<f64>,
    /// Pitch-link load, N (positive when it holds the blade against nose-up twist).
    pub pitch_link_n: Vec<f64>,
    /// Flap angle at the hinge above the hub plane (precone included), lag angle, rad.
    pub beta_rad: Vec<f64>,
    pub zeta_rad: Vec<f64>,
    /// Tip flap (up, above the hub plane: the precone's rise included) and lag (lead)
    /// displacement, m; elastic tip twist, rad (nose up).
    pub tip_flap_m: Vec<f64>,
    pub tip_lag_m: Vec<f64>,
    pub tip_torsion_rad: Vec<f64>,
    /// Hinge moment of each section device of the blade (order of
    /// [`ModalBlade::devices`]), N m, per azimuth; empty without devices.
    pub device_hinge_n_m: Vec<Vec<f64>>,
    /// The modal response, mode by mode (the rotating modes of the blade's model).
    pub modes: Vec<ModalResponse>,
}

/// One rotating mode's response over the revolution.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalResponse {
    /// What the mode is (by its kinetic energy).
    pub kind: crate::structure::ModeKind,
    /// Its rotating frequency over the rotor speed.
    pub per_rev: f64,
    /// Its nondimensional amplitude per azimuth: the tip deflection it contributes in its own
    /// kind (flap and lag over the radius, torsion in rad).
    pub amplitude: Vec<f64>,
}

/// Root loads, hinge moments and tip motion of a blade from its periodic solution.
pub fn blade_history(blade: &ModalBlade, sol: &PeriodicSolution, op: &Operating) -> BladeHistory {
    let m = blade.modes;
    let n = sol.n_azimuth;
    let om = blade.omega_rad_s;
    let om2 = om * om;
    // The solver's own loads at this response when it kept them (same histories, same op).
    let computed;
    let f = match &sol.forces {
        Some(f) if f.len() == n => f,
        _ => {
            computed = blade.forces_periodic(&sol.q, &sol.qp, op);
            &computed
        }
    };
    let rr = &blade.root;
    let mut h = BladeHistory {
        device_hinge_n_m: vec![Vec::with_capacity(n); blade.devices.len()],
        modes: (blade.kinds.iter().zip(&blade.lambda))
            .map(|(&kind, &l)| ModalResponse {
                kind,
                per_rev: l.sqrt(),
                amplitude: Vec::with_capacity(n),
            })
            .collect(),
        ..Default::default()
    };
    for k in 0..n {
        let psi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let (q, qp, qpp) = (
            &sol.q[k * m..(k + 1) * m],
            &sol.qp[k * m..(k + 1) * m],
            &sol.qpp[k * m..(k + 1) * m],
        );
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (th_c, th_c_dot) = op.pitch(psi);
        let th = th_c + blade.pitch_offset_rad;
        let mut cor = 0.0;
        for a in 0..m {
            for b in 0..m {
                cor += rr.coriolis[a * m + b] * q[a] * qp[b];
            }
        }
        // The chordwise CG offset turns with the control pitch: Omega^2 int m e_g cos and sin
        // of (pitch + twist) are its centrifugal force (in-plane) and its vertical lever, and
        // the cyclic pitch moves it (theta' and theta'' per radian of azimuth), with the
        // inertia and radial Coriolis force of that motion.
        let (th_dot, th_ddot) = (th_c_dot, op.theta0_rad - th_c);
        let cg_c = th.cos() * rr.cg_cos_n - th.sin() * rr.cg_sin_n;
        let cg_s = th.sin() * rr.cg_cos_n + th.cos() * rr.cg_sin_n;
        // The hub's motion: the inertial load of the base acceleration on the whole blade,
        // -int m (a0 + x a1) = -(M a0 + S a1), S = int m x.
        let base = (op.hub.as_ref()).map(|b| {
            let az = crate::dynamics::model::Azimuth::new(psi);
            let a = b.blade(&az, om, om * blade.radius_m * op.mu);
            let s1 = rr.centrifugal_n / om2;
            [
                -(rr.mass_kg * a.ar0 + s1 * a.ar1),
                -(rr.mass_kg * a.at0 + s1 * a.at1),
                -(rr.mass_kg * a.az0 + s1 * a.az1),
            ]
        });
        let [base_r, base_t, base_z] = base.unwrap_or_default();
        let f_t = f[k].aero_ft_n - om2 * dot(&rr.rt, qpp)
            + om2 * dot(&rr.rv, q)
            + cg_c * (1.0 + th_dot * th_dot)
            + cg_s * th_ddot
            + om2 * (cor + dot(&rr.coriolis_precone, qp))
            + base_t;
        let f_z = f[k].aero_fz_n - om2 * dot(&rr.rz, qpp) + cg_s * th_dot * th_dot - cg_c * th_ddot
            + base_z;
        // The radial foreshortening u = -1/2 int (w'^2 + v'^2) of the deflected blade: its
        // centrifugal force Omega^2 int m u = -Omega^2 q.G.q / 2 and its inertia
        // -int m u_ddot = Omega^2 (q''.G.q + q'.G.q'), with G = coriolis / 2.
        let (mut qgq, mut accel) = (0.0, 0.0);
        for a in 0..m {
            for b in 0..m {
                let g = 0.5 * rr.coriolis[a * m + b];
                qgq += g * q[a] * q[b];
                accel += g * (qpp[a] * q[b] + qp[a] * qp[b]);
            }
        }
        // The normal shear of a preconed blade leans inward by the precone: the radial force
        // in the hub plane loses beta_p f_z (the centrifugal force is radial already), and a
        // flap deflection w normal to the preconed axis moves the mass inward by beta_p w, with
        // its centrifugal force.
        let f_r = rr.centrifugal_n + 2.0 * om2 * dot(&rr.rv, qp) + f[k].aero_fr_n - 0.5 * om2 * qgq
            + om2 * accel
            - 2.0 * cg_s * th_dot
            - rr.precone_rad * f_z
            - om2 * dot(&rr.precone_inward, q)
            + base_r;
        let beta = dot(&rr.flap_slope, q);
        let zeta = dot(&rr.lag_slope, q);
        let zeta_dot = om * dot(&rr.lag_slope, qp);
        let m_pl = rr.pitch_link_moment(rr.pitch_link_rotation(q));
        h.f_r_n.push(f_r);
        h.f_t_n.push(f_t);
        h.f_z_n.push(f_z);
        h.lift_moment_n_m.push(f[k].aero_lift_moment_n_m);
        h.bound_circulation_m2_s.push(f[k].bound_circulation_m2_s);
        h.m_flap_n_m.push(rr.flap_spring_n_m_per_rad * beta);
        h.m_lag_n_m
            .push(rr.lag_spring_n_m_per_rad * zeta + rr.lag_damper_n_m_s_per_rad * zeta_dot);
        h.pitch_link_n.push(if rr.pitch_horn_arm_m > 0.0 {
            m_pl / rr.pitch_horn_arm_m
        } else {
            0.0
        });
        h.beta_rad.push(rr.precone_rad + beta);
        h.zeta_rad.push(zeta);
        let tip = &blade.tip.shapes;
        h.tip_flap_m
            .push(rr.precone_tip_rise_m + (0..m).map(|j| tip[j].w * q[j]).sum::<f64>());
        h.tip_lag_m
            .push((0..m).map(|j| tip[j].v * q[j]).sum::<f64>());
        h.tip_torsion_rad
            .push((0..m).map(|j| tip[j].phi * q[j]).sum::<f64>());
        for (d, hd) in h.device_hinge_n_m.iter_mut().enumerate() {
            hd.push(f[k].device_hinge_n_m.get(d).copied().unwrap_or(0.0));
        }
        for (j, mr) in h.modes.iter_mut().enumerate() {
            use crate::structure::ModeKind;
            mr.amplitude.push(
                match mr.kind {
                    ModeKind::Flap => tip[j].w / blade.radius_m,
                    ModeKind::Lag => tip[j].v / blade.radius_m,
                    ModeKind::Torsion => tip[j].phi,
                } * q[j],
            );
        }
    }
    h
}

/// The six hub loads over a revolution of blade 1's azimuth, shaft frame: forces N, moments
/// N m (index 0..6 = Fx, Fy, Fz, Mx, My, Mz).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HubHistory {
    pub loads: [Vec<f64>; 6],
}

/// Sums the blades into the hub. `histories[k]` is blade k's history in its own azimuth and
/// `hinges[k]` its (flap, lag) hinge radii; N must be a multiple of the blade count.
pub fn hub_history(histories: &[&BladeHistory], hinges: &[(f64, f64)]) -> HubHistory {
    let nb = histories.len();
    let n = histories[0].f_r_n.len();
    let shift = n / nb;
    let mut out = HubHistory {
        loads: std::array::from_fn(|_| vec![0.0; n]),
    };
    for i in 0..n {
        let psi1 = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        for (k, h) in histories.iter().enumerate() {
            let idx = (i + k * shift) % n;
            let psi = psi1 + 2.0 * std::f64::consts::PI * k as f64 / nb as f64;
            let (c, s) = (psi.cos(), psi.sin());
            let (fr, ft, fz) = (h.f_r_n[idx], h.f_t_n[idx], h.f_z_n[idx]);
            let (ef, el) = hinges[k];
            // e_r = (c, s, 0), e_t = (-s, c, 0)
            out.loads[0][i] += fr * c - ft * s;
            out.loads[1][i] += fr * s + ft * c;
            out.loads[2][i] += fz;
            // M = -(e F_z + M_flap) e_t + (e F_t + M_lag) e_z
            let mt = -(ef * fz + h.m_flap_n_m[idx]);
            out.loads[3][i] += mt * -s;
            out.loads[4][i] += mt * c;
            out.loads[5][i] += el * ft + h.m_lag_n_m[idx];
        }
    }
    out
}

/// The rotor's aerodynamic first moments of lift in the shaft frame, averaged over the
/// revolution: the mean over blade 1's azimuth of the sum over blades of M_k sin(psi_k) and
/// M_k cos(psi_k), N m, with M_k blade k's [`BladeHistory::lift_moment_n_m`] and psi_k its
/// azimuth (`histories[k]` in its own azimuth, blade k a k/Nb revolution ahead, as
/// [`hub_history`]). The sine one is positive with more lift on the advancing side, the cosine
/// one with more lift over the rear of the disk.
pub fn lift_moments(histories: &[&BladeHistory]) -> [f64; 2] {
    let nb = histories.len();
    let n = histories.first().map_or(0, |h| h.lift_moment_n_m.len());
    if n == 0 {
        return [0.0; 2];
    }
    let shift = n / nb;
    let (mut s, mut c) = (0.0, 0.0);
    for i in 0..n {
        let psi1 = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        for (k, h) in histories.iter().enumerate() {
            let m = h.lift_moment_n_m[(i + k * shift) % n];
            let psi = psi1 + 2.0 * std::f64::consts::PI * k as f64 / nb as f64;
            s += m * psi.sin();
            c += m * psi.cos();
        }
    }
    [s / n as f64, c / n as f64]
}

/// Resolves hub loads summed in the frame that turns and tilts with a moving hub (`motion`,
/// in blade 1's azimuth) into the airframe's: F + a x F and M + a x M with a the hub's rotation
/// at each sample (the thrust tilting with the hub's pitch and roll is an in-plane force on the
/// airframe).
pub fn tilt_with_hub(hub: &mut HubHistory, motion: &crate::dynamics::base::BaseMotion, omega: f64) {
    let n = hub.loads[0].len();
    for i in 0..n {
        let psi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        let d = motion.state(psi, omega).d;
        let a = [d[3], d[4], d[5]];
        for o in [0, 3] {
            let axf = crate::linalg::cross(a, [0, 1, 2].map(|c| hub.loads[o + c][i]));
            for c in 0..3 {
                hub.loads[o + c][i] += axf[c];
            }
        }
    }
}

impl HubHistory {
    /// Harmonics 0..=max_n of each component.
    pub fn harmonics(&self, max_n: usize) -> [Vec<Harmonic>; 6] {
        std::array::from_fn(|c| analyze(&self.loads[c], max_n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::AeroOptions;
    use crate::aero::inflow::{InflowField, InflowKind};
    use crate::dynamics::periodic::{PeriodicOptions, solve};
    use crate::structure::ModeOptions;

    /// The first moments of lift read the blades' azimuths as the hub sum does: four blades
    /// whose normal force is F (1 + a cos psi_k + b sin psi_k) at a lever e (the lift moment e
    /// F_z, a flap hinge at e carrying no moment) give the hub roll moment Mx = e Nb F b / 2 and
    /// pitch moment My = -e Nb F a / 2 through [`hub_history`], and the moments of lift
    /// (sine, cosine) = (Mx, -My). Each blade's history is in its own azimuth, so a blade that
    /// is a quarter revolution ahead carries the same history shifted by a quarter.
    #[test]
    fn the_moments_of_lift_follow_the_hub_sums_azimuths() {
        let (n, nb, e, f, a, b) = (64, 4, 0.4, 1000.0, 0.3, -0.2);
        let hist = |_: usize| {
            let mut h = BladeHistory::default();
            for i in 0..n {
                // Blade k's own azimuth psi_k at its sample i.
                let psi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                let fz = f * (1.0 + a * psi.cos() + b * psi.sin());
                h.f_r_n.push(0.0);
                h.f_t_n.push(0.0);
                h.f_z_n.push(fz);
                h.m_flap_n_m.push(0.0);
                h.m_lag_n_m.push(0.0);
                h.lift_moment_n_m.push(e * fz);
            }
            h
        };
        let hs: Vec<BladeHistory> = (0..nb).map(hist).collect();
        let refs: Vec<&BladeHistory> = hs.iter().collect();
        let hub = hub_history(&refs, &[(e, 0.0); 4]);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mx, my) = (mean(&hub.loads[3]), mean(&hub.loads[4]));
        assert!((mx - e * nb as f64 * f * b / 2.0).abs() < 1e-9, "{mx}");
        assert!((my + e * nb as f64 * f * a / 2.0).abs() < 1e-9, "{my}");
        let [ms, mc] = lift_moments(&refs);
        assert!(
            (ms - mx).abs() < 1e-9 && (mc + my).abs() < 1e-9,
            "{ms} {mc}"
        );
        // Only the second blade lifts, e f (1 + cos psi_2) in its own azimuth: the moments
        // are (0, e f / 2); reading its history a quarter revolution off would give -e f / 2
        // or a sine moment.
        let mut one: Vec<BladeHistory> = hs.clone();
        for (k, h) in one.iter_mut().enumerate() {
            for (i, m) in h.lift_moment_n_m.iter_mut().enumerate() {
                let psi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                *m = if k == 1 {
                    e * f * (1.0 + psi.cos())
                } else {
                    0.0
                };
            }
        }
        let [ms1, mc1] = lift_moments(&one.iter().collect::<Vec<_>>());
        assert!(
            ms1.abs() < 1e-9 && (mc1 - e * f / 2.0).abs() < 1e-9,
            "{ms1} {mc1}"
        );
    }

    /// The periodic response of `blade` at `op` (64 azimuths, tight tolerance), its history
    /// and the hub sum of four such blades with hinges `hinge`.
    fn four_identical(
        blade: &ModalBlade,
        op: &Operating,
        hinge: (f64, f64),
    ) -> (PeriodicSolution, BladeHistory, HubHistory) {
        let popts = PeriodicOptions {
            n_azimuth: 64,
            tol: 1e-10,
            ..PeriodicOptions::default()
        };
        let (sol, _) = solve(blade, op, &popts, None, None).unwrap();
        let h = blade_history(blade, &sol, op);
        let hub = hub_history(&[&h, &h, &h, &h], &[hinge; 4]);
        (sol, h, hub)
    }

    /// In the fixed frame the inertia of a periodic motion averages to nothing (every point
    /// of the rotor returns to where it was, with the velocity it had), so the mean hub force
    /// is the mean of the blades' aerodynamic forces, exactly, whatever the motion. SH-60 at
    /// mu = 0.3 with 6.6 deg of cyclic (a tilted, coned, elastic rotor): the hub sum of the
    /// root shears against the hub sum of the aerodynamic forces alone, rotated the same way.
    /// Before the radial foreshortening terms, the tilt of the aerodynamic forces and the
    /// kinematics of the pitching chordwise CG were in the shears, the in-plane means differed
    /// by 3,051 N (7 % of the thrust; a trimmed SH-60's power then varied by 60 % with
    /// 0.25 m of CG travel). With the blade's chordwise CG offsets removed the kinematics are
    /// complete to second order and the means agree to rounding (1e-9 of the thrust); with the
    /// preset's (up to 1.5 cm) they agree to 3.5 N, 8e-5 of the thrust: the coupling of the
    /// offset with the elastic twist is linearized about the modes' collective (bound 2e-4).
    #[test]
    fn the_mean_hub_force_is_the_mean_aerodynamic_force() {
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let op = Operating {
            mu: 0.3,
            theta0_rad: 10f64.to_radians(),
            theta1c_rad: (-0.3f64).to_radians(),
            theta1s_rad: (-6.6f64).to_radians(),
            inflow: InflowField::momentum(InflowKind::Linear, 0.0057, 0.3, 8f64.to_radians()),
            hub: None,
        };
        let mut mo = ModeOptions::at(rotor.omega_rad_s).count(6);
        mo.beam.collective_rad = op.theta0_rad;
        for (offsets, bound) in [(false, 1e-9), (true, 2e-4)] {
            let mut b = rotor.blades[0].clone();
            if !offsets {
                for s in b.sections.iter_mut() {
                    s.cg_offset_m = 0.0;
                }
            }
            let modes = crate::structure::modes::blade_modes(&b, &mo).unwrap();
            let blade = crate::dynamics::model::ModalBlade::new(
                &b,
                &modes,
                rotor.radius_m,
                4,
                &rotor.airfoils,
                &AeroOptions::default(),
                &Default::default(),
                16,
            )
            .unwrap();
            let hinge = (b.root.flap_hinge_m, b.root.lag_hinge_m);
            let (sol, _, hub) = four_identical(&blade, &op, hinge);
            // The aerodynamic forces alone as root "shears".
            let f = blade.forces_periodic(&sol.q, &sol.qp, &op);
            let aero = BladeHistory {
                f_r_n: f.iter().map(|a| a.aero_fr_n).collect(),
                f_t_n: f.iter().map(|a| a.aero_ft_n).collect(),
                f_z_n: f.iter().map(|a| a.aero_fz_n).collect(),
                m_flap_n_m: vec![0.0; 64],
                m_lag_n_m: vec![0.0; 64],
                ..Default::default()
            };
            let air = hub_history(&[&aero, &aero, &aero, &aero], &[hinge; 4]);
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let thrust = mean(&hub.loads[2]);
            assert!(thrust > 3.0e4, "{thrust}");
            for c in 0..3 {
                let (a, b) = (mean(&hub.loads[c]), mean(&air.loads[c]));
                assert!(
                    (a - b).abs() < bound * thrust,
                    "offsets {offsets}, component {c}: hub {a} N, aero {b} N"
                );
            }
        }
    }

    /// The thrust follows the tip-path plane: in hover with cyclic pitch (no free stream, so
    /// no profile-drag H-force to speak of), the mean in-plane hub force is the thrust times
    /// the disc's tilt, F_x = -T beta_1c and F_y = -T beta_1s to first order in the tilt (the
    /// hinge angle's first harmonics, blade average; SH-60, 10 deg collective, 2 deg of each
    /// cyclic). Half of it is the lift's tilt with the flapping blade (-f_z w' in the radial
    /// shear), half the lift's turn into the plane of rotation by the flapping velocity (in
    /// f_t). Measured 1.057 and 1.062 of T times the tilt in x and y (first order in e/R,
    /// 4.7 % here, and the blade's bending, which tilt the lift a little more than the hinge
    /// angle): held to 10 %. Without the first half the in-plane force was 0.46 and 0.55 of
    /// it.
    #[test]
    fn in_hover_the_thrust_tilts_with_the_tip_path_plane() {
        let rotor = crate::rotor::presets::load("sh60").unwrap().unwrap();
        let op = Operating {
            mu: 0.0,
            theta0_rad: 10f64.to_radians(),
            theta1c_rad: 2f64.to_radians(),
            theta1s_rad: (-2f64).to_radians(),
            inflow: InflowField::momentum(InflowKind::Uniform, 0.0065, 0.0, 0.0),
            hub: None,
        };
        let mut mo = ModeOptions::at(rotor.omega_rad_s).count(6);
        mo.beam.collective_rad = op.theta0_rad;
        let blade = crate::dynamics::model::sh60_modal_blade(&AeroOptions::default(), &mo);
        let b = &rotor.blades[0];
        let (_, h, hub) = four_identical(&blade, &op, (b.root.flap_hinge_m, b.root.lag_hinge_m));
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let t = mean(&hub.loads[2]);
        let beta = crate::harmonics::analyze(&h.beta_rad, 1);
        let (fx, fy) = (mean(&hub.loads[0]), mean(&hub.loads[1]));
        let (ex, ey) = (-t * beta[1].cos, -t * beta[1].sin);
        let tilt = (ex * ex + ey * ey).sqrt();
        assert!(tilt > 0.02 * t, "{tilt} {t}");
        let off = ((fx - ex).powi(2) + (fy - ey).powi(2)).sqrt();
        assert!(
            off < 0.10 * tilt,
            "F ({fx}, {fy}) N against T tilt ({ex}, {ey}) N"
        );
    }
}
