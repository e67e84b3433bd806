//! Loads by force summation: blade root shears (aerodynamic minus inertial loads integrated
//! over the span), hinge moments, pitch-link load, tip response, and the six hub loads in the
//! fixed frame with their harmonics.
//!
//! Rotating frame at blade k: e_r outboard, e_t toward the leading edge, e_z up; in the hub
//! frame (x aft, y starboard, z up) e_r = (cos psi_k, sin psi_k, 0), e_t = (-sin psi_k,
//! cos psi_k, 0). The root force a blade puts on the hub is
//! F = F_r e_r + F_t e_t + F_z e_z with
//! - F_r = Omega^2 int m x dx + 2 Omega int m v_dot dx (centrifugal, radial Coriolis);
//! - F_t = int f_t dx - int m (v_ddot - e_g sin(th) phi_ddot) dx + Omega^2 int m v dx
//!   + Omega^2 int m e_g cos(th) dx + the Coriolis force of flapping;
//! - F_z = int f_z dx - int m (w_ddot + e_g cos(th) phi_ddot) dx.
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
    /// Moment carried by the flap hinge spring, N m (positive flap up).
    pub m_flap_n_m: Vec<f64>,
    /// Moment carried by the lag spring and damper, N m (positive lead).
    pub m_lag_n_m: Vec<f64>,
    /// Pitch-link load, N (positive when it holds the blade against nose-up twist).
    pub pitch_link_n: Vec<f64>,
    /// Flap angle at the hinge, lag angle, rad.
    pub beta_rad: Vec<f64>,
    pub zeta_rad: Vec<f64>,
    /// Tip flap (up) and lag (lead) displacement, m; elastic tip twist, rad (nose up).
    pub tip_flap_m: Vec<f64>,
    pub tip_lag_m: Vec<f64>,
    pub tip_torsion_rad: Vec<f64>,
    /// Hinge moment of each section device of the blade (order of
    /// [`ModalBlade::devices`]), N m, per azimuth; empty without devices.
    pub device_hinge_n_m: Vec<Vec<f64>>,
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
        let (th_c, _) = op.pitch(psi);
        let th = th_c + blade.pitch_offset_rad;
        let mut cor = 0.0;
        for a in 0..m {
            for b in 0..m {
                cor += rr.coriolis[a * m + b] * q[a] * qp[b];
            }
        }
        let f_r = rr.centrifugal_n + 2.0 * om2 * dot(&rr.rv, qp);
        let f_t =
            f[k].aero_ft_n - om2 * dot(&rr.rt, qpp) + om2 * dot(&rr.rv, q) + th.cos() * rr.cg_cos_n
                - th.sin() * rr.cg_sin_n
                + om2 * cor;
        let f_z = f[k].aero_fz_n - om2 * dot(&rr.rz, qpp);
        let beta = dot(&rr.flap_slope, q);
        let zeta = dot(&rr.lag_slope, q);
        let zeta_dot = om * dot(&rr.lag_slope, qp);
        let m_pl = rr.pitch_link_moment(rr.pitch_link_rotation(q));
        h.f_r_n.push(f_r);
        h.f_t_n.push(f_t);
        h.f_z_n.push(f_z);
        h.m_flap_n_m.push(rr.flap_spring_n_m_per_rad * beta);
        h.m_lag_n_m
            .push(rr.lag_spring_n_m_per_rad * zeta + rr.lag_damper_n_m_s_per_rad * zeta_dot);
        h.pitch_link_n.push(if rr.pitch_horn_arm_m > 0.0 {
            m_pl / rr.pitch_horn_arm_m
        } else {
            0.0
        });
        h.beta_rad.push(beta);
        h.zeta_rad.push(zeta);
        let tip = &blade.tip.shapes;
        h.tip_flap_m
            .push((0..m).map(|j| tip[j].w * q[j]).sum::<f64>());
        h.tip_lag_m
            .push((0..m).map(|j| tip[j].v * q[j]).sum::<f64>());
        h.tip_torsion_rad
            .push((0..m).map(|j| tip[j].phi * q[j]).sum::<f64>());
        for (d, hd) in h.device_hinge_n_m.iter_mut().enumerate() {
            hd.push(f[k].device_hinge_n_m.get(d).copied().unwrap_or(0.0));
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

impl HubHistory {
    /// Harmonics 0..=max_n of each component.
    pub fn harmonics(&self, max_n: usize) -> [Vec<Harmonic>; 6] {
        std::array::from_fn(|c| analyze(&self.loads[c], max_n))
    }
}
