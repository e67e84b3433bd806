//! Trim as a problem: its unknowns, the rigid-blade initial guess, the operating point the
//! unknowns define, and the residuals of the rotor's loads there. A new trim (a coupled
//! fuselage, a flap controller, a wake iteration) is one new implementation of
//! [`TrimProblem`]; the Newton iteration ([`super::newton`]) and the rotor model
//! ([`super::rotor::RotorModel`]) do not change.
//!
//! The two shipped problems:
//! - [`WindTunnel`] (seed 002): theta0, theta1c, theta1s for a target CT and zero
//!   first-harmonic flapping at a given shaft angle; the inflow follows from the target thrust.
//! - [`Propulsive`] (seeds 000/001): theta0, theta1c, theta1s, shaft pitch alpha_s, shaft roll
//!   phi_s and the total inflow ratio lambda, from force equilibrium with weight and drag,
//!   zero pitching and rolling moment about the CG, and Glauert's momentum inflow for the
//!   rotor's own thrust (the inflow is an unknown, so the coupling of the inflow to the loads
//!   lives in the residual). With an airframe ([`crate::airframe`]) its fuselage, stabilator
//!   and tail-rotor loads join the balance, the tail rotor's thrust closing the yaw about the
//!   CG in closed form.

use crate::aero::inflow::{InflowField, InflowModel, InflowPoint, RotorAeroLoads, WakeLoads};
use crate::airframe::{Airframe, AirframeLoads, AirframeState};
use crate::dynamics::model::Operating;
use crate::harmonics::analyze;

use super::rotor::Evaluation;

/// A trim problem: unknowns x, the operating point at x, and residuals r(x) = 0 at trim.
pub trait TrimProblem {
    /// The unknowns' rigid-blade initial guess.
    fn initial_guess(&self) -> Vec<f64>;
    /// Finite-difference steps of the trim Jacobian, one per unknown.
    fn steps(&self) -> Vec<f64>;
    /// The operating point (advance ratio, controls, inflow) at unknowns `x`.
    fn operating(&self, x: &[f64]) -> Operating;
    /// The scaled residuals at `x`, given the rotor's loads `e` there. Models that learn from
    /// the loads (the inflow) are updated here, except for a finite-difference `column`.
    fn residuals(&mut self, x: &[f64], e: &Evaluation, column: bool) -> Vec<f64>;
    /// The unknowns iterated and the residual rows kept when the case is axisymmetric (no
    /// cyclic, no shaft tilt: only collective and inflow are free).
    fn axisymmetric_reduction(&self) -> (Vec<usize>, Vec<usize>);
    /// Shaft pitch (forward tilt) and roll (starboard down) at `x`, rad.
    fn shaft_angles(&self, x: &[f64]) -> (f64, f64);
    /// The airframe's loads at `x` with the rotor's loads `e`, for the report (none: the
    /// problem has no airframe).
    fn airframe_loads(&self, _x: &[f64], _e: &Evaluation) -> Option<AirframeLoads> {
        None
    }
    /// The problem's inflow model.
    fn inflow(&self) -> &dyn InflowModel;
    /// Relaxes the inflow model's wake to the rotor's loads `e` at trimmed unknowns `x`
    /// ([`InflowModel::relax`]; `loads` are the blades' circulation and tip motion of `e`).
    fn relax_inflow(&mut self, x: &[f64], e: &Evaluation, loads: &WakeLoads) -> Option<f64>;
}

/// What the trim knows of the rotor and the flight condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimSetup {
    pub radius_m: f64,
    /// Tip speed Omega R, m/s.
    pub tip_speed_m_s: f64,
    /// rho A (Omega R)^2, N: CT = T / norm_force.
    pub norm_force_n: f64,
    pub solidity: f64,
    /// Lift slope at 0.75 R, 1/rad.
    pub lift_slope: f64,
    pub lock_number: f64,
    pub num_blades: usize,
    pub ct_target: f64,
    pub density_kg_m3: f64,
    /// Flight speed, m/s (a given advance ratio times the tip speed).
    pub speed_m_s: f64,
    /// The advance ratio when it is given rather than derived from the speed.
    pub given_mu: Option<f64>,
}

impl TrimSetup {
    /// In-plane advance ratio at shaft angle `alpha` (a given mu stays as given).
    pub fn mu_at(&self, alpha: f64) -> f64 {
        self.given_mu
            .unwrap_or(self.speed_m_s * alpha.cos() / self.tip_speed_m_s)
    }

    /// Advance ratio of the initial guess (untilted shaft).
    pub fn mu_guess(&self) -> f64 {
        self.given_mu.unwrap_or(self.speed_m_s / self.tip_speed_m_s)
    }

    /// Rigid-blade initial guess (docs/references.md section 3) of collective at 0.75 R,
    /// theta1c and theta1s from the inflow `lambda0`.
    pub fn rigid_blade_controls(&self, lambda0: f64) -> [f64; 3] {
        let mu_guess = self.mu_guess();
        let ct_sigma = self.ct_target / self.solidity;
        let a = self.lift_slope;
        let th75 = (6.0 * ct_sigma / a + 1.5 * lambda0) / (1.0 + 1.5 * mu_guess * mu_guess);
        let theta1s0 =
            -(8.0 / 3.0) * mu_guess * (th75 - 0.75 * lambda0) / (1.0 + 1.5 * mu_guess * mu_guess);
        let gamma = self.lock_number;
        let beta0 = gamma * (th75 / 8.0 - lambda0 / 6.0);
        let theta1c0 = (4.0 / 3.0) * mu_guess * beta0 / (1.0 + 0.5 * mu_guess * mu_guess);
        [th75, theta1c0, theta1s0]
    }

    fn controls(x: &[f64], mu: f64, inflow: InflowField) -> Operating {
        Operating {
            mu,
            theta0_rad: x[0],
            theta1c_rad: x[1],
            theta1s_rad: x[2],
            inflow,
            hub: None,
        }
    }
}

/// Mean of a history.
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Finite-difference step of an inflow model's states (inflow ratios, as the propulsive
/// trim's mean inflow).
const STATE_STEP: f64 = 1e-5;

/// The rotor's aerodynamic loads of `e` as the coefficients an inflow model answers.
fn aero_loads(e: &Evaluation, s: &TrimSetup) -> RotorAeroLoads {
    let [ms, mc] = e.lift_moments();
    let m = s.norm_force_n * s.radius_m;
    RotorAeroLoads {
        ct: mean(&e.hub.loads[2]) / s.norm_force_n,
        cs: ms / m,
        cc: mc / m,
    }
}

/// The unknowns' steps with the inflow model's states' appended.
fn with_state_steps(mut v: Vec<f64>, model: &dyn InflowModel) -> Vec<f64> {
    v.extend(std::iter::repeat_n(STATE_STEP, model.states()));
    v
}

/// The unknowns' initial guess with the inflow model's initial states appended, at thrust
/// `ct`, advance ratio `mu`, shaft angle `alpha_s` and mean inflow `lambda`.
fn with_initial_states(
    mut v: Vec<f64>,
    model: &dyn InflowModel,
    (ct, mu, alpha_s, lambda): (f64, f64, f64, f64),
) -> Vec<f64> {
    v.extend(model.initial_states(&InflowPoint {
        ct,
        mu,
        alpha_s,
        lambda,
        states: &[],
    }));
    v
}

/// Unknowns of the wind-tunnel trim before the inflow model's states.
const WIND_TUNNEL_UNKNOWNS: usize = 3;
/// Unknowns of the propulsive trim before the inflow model's states.
const PROPULSIVE_UNKNOWNS: usize = 6;

/// Wind-tunnel trim: a target thrust and zero first-harmonic flapping at a fixed shaft angle.
#[derive(Debug)]
pub struct WindTunnel {
    pub setup: TrimSetup,
    pub inflow: Box<dyn InflowModel>,
    /// Shaft angle, rad, positive forward tilt.
    pub shaft_rad: f64,
    /// Cantilevered blades: first-harmonic flapping is tip flap over R.
    pub hingeless: bool,
}

impl TrimProblem for WindTunnel {
    fn initial_guess(&self) -> Vec<f64> {
        let s = &self.setup;
        let lambda0 = self
            .inflow
            .mean_inflow(s.ct_target, s.mu_guess(), self.shaft_rad);
        with_initial_states(
            s.rigid_blade_controls(lambda0).to_vec(),
            self.inflow.as_ref(),
            (s.ct_target, s.mu_guess(), self.shaft_rad, lambda0),
        )
    }
    fn steps(&self) -> Vec<f64> {
        with_state_steps(vec![1e-4, 1e-4, 1e-4], self.inflow.as_ref())
    }
    fn operating(&self, x: &[f64]) -> Operating {
        let s = &self.setup;
        let mu = s.mu_at(self.shaft_rad);
        let at = InflowPoint {
            ct: s.ct_target,
            mu,
            alpha_s: self.shaft_rad,
            lambda: self.inflow.mean_inflow(s.ct_target, mu, self.shaft_rad),
            states: &x[WIND_TUNNEL_UNKNOWNS..],
        };
        TrimSetup::controls(x, mu, self.inflow.field(&at))
    }
    fn residuals(&mut self, x: &[f64], e: &Evaluation, column: bool) -> Vec<f64> {
        let s = self.setup;
        let fz = mean(&e.hub.loads[2]);
        let mu = s.mu_at(self.shaft_rad);
        let at = InflowPoint {
            ct: fz / s.norm_force_n,
            mu,
            alpha_s: self.shaft_rad,
            lambda: self.inflow.mean_inflow(s.ct_target, mu, self.shaft_rad),
            states: &x[WIND_TUNNEL_UNKNOWNS..],
        };
        if !column {
            self.inflow.update(&at);
        }
        // Blade-average 1/rev flapping (hinge angle; tip flap / R for hingeless).
        let (b1c, b1s) = first_harmonic_flapping(e, self.hingeless, s.radius_m);
        let mut r = vec![fz / (s.ct_target * s.norm_force_n) - 1.0, b1c, b1s];
        // The rotor's moments of lift only when a model has states to answer them.
        if self.inflow.states() > 0 {
            r.extend(self.inflow.state_residuals(&at, &aero_loads(e, &s)));
        }
        r
    }
    fn axisymmetric_reduction(&self) -> (Vec<usize>, Vec<usize>) {
        (vec![0], vec![0])
    }
    fn shaft_angles(&self, _x: &[f64]) -> (f64, f64) {
        (self.shaft_rad, 0.0)
    }
    fn inflow(&self) -> &dyn InflowModel {
        self.inflow.as_ref()
    }
    fn relax_inflow(&mut self, x: &[f64], e: &Evaluation, loads: &WakeLoads) -> Option<f64> {
        let s = self.setup;
        let mu = s.mu_at(self.shaft_rad);
        let at = InflowPoint {
            ct: mean(&e.hub.loads[2]) / s.norm_force_n,
            mu,
            alpha_s: self.shaft_rad,
            lambda: self.inflow.mean_inflow(s.ct_target, mu, self.shaft_rad),
            states: &x[WIND_TUNNEL_UNKNOWNS..],
        };
        self.inflow.relax(&at, loads)
    }
}

/// Blade-average first-harmonic flapping (cosine, sine), rad: the hinge angle, or tip flap
/// over R for cantilevered blades.
fn first_harmonic_flapping(e: &Evaluation, hingeless: bool, radius_m: f64) -> (f64, f64) {
    let nb = e.histories.len() as f64;
    let (mut b1c, mut b1s) = (0.0, 0.0);
    for h in &e.histories {
        let series: Vec<f64> = if hingeless {
            h.tip_flap_m.iter().map(|w| w / radius_m).collect()
        } else {
            h.beta_rad.clone()
        };
        let hh = analyze(&series, 1);
        b1c += hh[1].cos / nb;
        b1s += hh[1].sin / nb;
    }
    (b1c, b1s)
}

/// Propulsive (free-flight) trim.
#[derive(Debug)]
pub struct Propulsive {
    pub setup: TrimSetup,
    pub inflow: Box<dyn InflowModel>,
    pub weight_n: f64,
    /// Equivalent flat-plate area, m^2 (beyond the airframe's components, if any).
    pub flat_plate_area_m2: f64,
    /// Centre of gravity relative to the hub, shaft frame, m.
    pub cg_m: [f64; 3],
    /// The airframe's aerodynamics (fuselage, stabilator, tail rotor), if modelled.
    pub airframe: Option<Airframe>,
    /// Cantilevered blades: first-harmonic flapping is tip flap over R (the rotor wash's
    /// flapping argument).
    pub hingeless: bool,
}

impl Propulsive {
    /// Flat-plate drag D = rho V^2 f / 2, N.
    fn drag_n(&self) -> f64 {
        let s = &self.setup;
        0.5 * s.density_kg_m3 * s.speed_m_s * s.speed_m_s * self.flat_plate_area_m2
    }

    /// The free stream (air relative to the aircraft) in the shaft frame at shaft pitch `al`
    /// and roll `ph`, per unit speed: earth x (aft) through the shaft rotation.
    fn stream(al: f64, ph: f64) -> [f64; 3] {
        [al.cos(), ph.sin() * al.sin(), -ph.cos() * al.sin()]
    }

    /// The airframe's loads at unknowns `x` with the rotor's loads `e` (none without an
    /// airframe): its angle of attack from the attitude, the rotor's wash from the inflow and
    /// flapping, the tail rotor's thrust from the yaw balance about the CG.
    fn airframe_at(&self, x: &[f64], e: Option<&Evaluation>) -> Option<AirframeLoads> {
        let af = self.airframe.as_ref()?;
        let s = &self.setup;
        let (al, ph, lam) = (x[3], x[4], x[5]);
        let mu = s.mu_at(al);
        let u = Self::stream(al, ph);
        let (a1, yaw) = match e {
            Some(e) => {
                let (b1c, _) = first_harmonic_flapping(e, self.hingeless, s.radius_m);
                let (fx, fy) = (mean(&e.hub.loads[0]), mean(&e.hub.loads[1]));
                let r = [-self.cg_m[0], -self.cg_m[1]];
                // beta = beta0 - a1 cos psi - b1 sin psi: a1 = -beta1c (disc aft).
                (-b1c, mean(&e.hub.loads[5]) + r[0] * fy - r[1] * fx)
            }
            None => (0.0, 0.0),
        };
        let lambda_i = lam - mu * al.tan();
        Some(af.loads(&AirframeState {
            density_kg_m3: s.density_kg_m3,
            airspeed_m_s: s.speed_m_s,
            air_shaft_m_s: [s.speed_m_s * u[0], s.speed_m_s * u[1], s.speed_m_s * u[2]],
            induced_m_s: lambda_i * s.tip_speed_m_s,
            skew_rad: mu.atan2(lam),
            flapping_a1_rad: a1,
            cg_m: self.cg_m,
            yaw_to_balance_n_m: yaw,
        }))
    }
}

impl TrimProblem for Propulsive {
    fn initial_guess(&self) -> Vec<f64> {
        let s = &self.setup;
        let lambda_h = self.inflow.mean_inflow(s.ct_target, 0.0, 0.0);
        // The airframe's drag at a level attitude, with the hover inflow.
        let airframe_drag = self
            .airframe_at(&[0.0, 0.0, 0.0, 0.0, 0.0, lambda_h], None)
            .map_or(0.0, |l| l.force_n[0]);
        let alpha0 = ((self.drag_n() + airframe_drag) / self.weight_n).atan();
        let phi0 = 0.0;
        let lambda0 = self.inflow.mean_inflow(s.ct_target, s.mu_guess(), alpha0);
        let [th75, theta1c0, theta1s0] = s.rigid_blade_controls(lambda0);
        with_initial_states(
            vec![th75, theta1c0, theta1s0, alpha0, phi0, lambda0],
            self.inflow.as_ref(),
            (s.ct_target, s.mu_guess(), alpha0, lambda0),
        )
    }
    fn steps(&self) -> Vec<f64> {
        with_state_steps(
            vec![1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-5],
            self.inflow.as_ref(),
        )
    }
    fn operating(&self, x: &[f64]) -> Operating {
        let s = &self.setup;
        let (alpha, lam) = (x[3], x[5]);
        let mu = s.mu_at(alpha);
        // The unknown total inflow sets the mean; the model makes the field about it.
        let at = InflowPoint {
            ct: s.ct_target,
            mu,
            alpha_s: alpha,
            lambda: lam,
            states: &x[PROPULSIVE_UNKNOWNS..],
        };
        TrimSetup::controls(x, mu, self.inflow.field(&at))
    }
    fn residuals(&mut self, x: &[f64], e: &Evaluation, column: bool) -> Vec<f64> {
        let s = self.setup;
        let fz = mean(&e.hub.loads[2]);
        let (al, ph, lam) = (x[3], x[4], x[5]);
        let w = self.weight_n;
        let mu = s.mu_at(al);
        let drag = self.drag_n();
        let r = [-self.cg_m[0], -self.cg_m[1], -self.cg_m[2]];
        let (fx, fy) = (mean(&e.hub.loads[0]), mean(&e.hub.loads[1]));
        let (mx, my) = (mean(&e.hub.loads[3]), mean(&e.hub.loads[4]));
        // Weight and drag in the shaft frame, which is the earth frame (x aft, y starboard,
        // z up) pitched nose down by alpha about y, then rolled starboard down by phi about
        // the new x: shaft = R_x(phi) R_y(alpha) earth. Weight is -W times earth z, the drag
        // D times earth x (the free stream, aft), both through that rotation (the drag's
        // lateral share D sin(phi) sin(alpha) was missing before: a lateral imbalance of
        // 2e-4 W at mu = 0.3, found by the earth-frame equilibrium test in tests/seed000.rs).
        let gx = -w * al.sin();
        let gy = w * ph.sin() * al.cos();
        let gz = -w * al.cos() * ph.cos();
        let u = Self::stream(al, ph);
        let (dx, dy, dz) = (drag * u[0], drag * u[1], drag * u[2]);
        let rxf = [r[1] * fz - r[2] * fy, r[2] * fx - r[0] * fz];
        let af = self.airframe_at(x, Some(e)).unwrap_or_default();
        let ct = fz / s.norm_force_n;
        let at = InflowPoint {
            ct,
            mu,
            alpha_s: al,
            lambda: lam,
            states: &x[PROPULSIVE_UNKNOWNS..],
        };
        if !column {
            self.inflow.update(&at);
        }
        let mut r = vec![
            (fx + gx + dx + af.force_n[0]) / w,
            (fy + gy + dy + af.force_n[1]) / w,
            (fz + gz + dz + af.force_n[2]) / w,
            (mx + rxf[0] + af.moment_n_m[0]) / (w * s.radius_m),
            (my + rxf[1] + af.moment_n_m[1]) / (w * s.radius_m),
            lam - self.inflow.mean_inflow(ct, mu, al),
        ];
        // The rotor's moments of lift only when a model has states to answer them.
        if self.inflow.states() > 0 {
            r.extend(self.inflow.state_residuals(&at, &aero_loads(e, &s)));
        }
        r
    }
    fn axisymmetric_reduction(&self) -> (Vec<usize>, Vec<usize>) {
        (vec![0, 5], vec![2, 5])
    }
    fn shaft_angles(&self, x: &[f64]) -> (f64, f64) {
        (x[3], x[4])
    }
    fn airframe_loads(&self, x: &[f64], e: &Evaluation) -> Option<AirframeLoads> {
        self.airframe_at(x, Some(e))
    }
    fn inflow(&self) -> &dyn InflowModel {
        self.inflow.as_ref()
    }
    fn relax_inflow(&mut self, x: &[f64], e: &Evaluation, loads: &WakeLoads) -> Option<f64> {
        let s = self.setup;
        let at = InflowPoint {
            ct: mean(&e.hub.loads[2]) / s.norm_force_n,
            mu: s.mu_at(x[3]),
            alpha_s: x[3],
            lambda: x[5],
            states: &x[PROPULSIVE_UNKNOWNS..],
        };
        self.inflow.relax(&at, loads)
    }
}
