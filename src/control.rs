//! Higher-harmonic control with the trailing-edge flap: the classic minimum-vibration
//! controller of the HHC literature (Johnson, NASA TP-1996 1982; the "T-matrix" method), on the
//! trimmed rotor.
//!
//! The fixed-frame Nb/rev hub loads z (cosine and sine of each controlled component) depend on
//! the flap's harmonic inputs u (cosine and sine of each controlled harmonic, in each blade's
//! own azimuth). About the current input u_k the controller identifies the transfer matrix
//! T = dz/du by forward differences of trimmed cases, then minimises the quadratic cost
//!
//!   J(u) = (z_k + T (u - u_k))' W (z_k + T (u - u_k)) + u' R u,
//!
//! W the load weights over the baseline's weighted norm (so J = 1 is the baseline's vibration)
//! and R = r I per deg^2 of input (r = 1e-4: a degree of input costs as much as 1 % of the
//! baseline's vibration left): u_(k+1) = u_k - (T'WT + R)^-1 (T'W z_k + R u_k). Each harmonic's
//! amplitude is then held within the actuator's limit (scaled back along its phase), the rotor is
//! re-trimmed at u_(k+1), T identified again there, and the iteration stops when an update moves
//! no input by more than the tolerance. Every point is a fully trimmed case (the wind-tunnel or
//! propulsive trim of the spec), so the trim's answer to the flap is inside T.

use crate::aero::flap::{FlapHarmonic, FlapSchedule};
use crate::case::{CaseError, CaseResult, CaseSpec, Components, WarmStart, run_case_warm};

/// What the controller controls and with what.
#[derive(Clone, Debug, PartialEq)]
pub struct HhcOptions {
    /// Flap input harmonics, per rev (2-5 for a four-bladed rotor's Nb/rev loads).
    pub harmonics: Vec<u32>,
    /// Hub components (0-5: Fx, Fy, Fz, Mx, My, Mz) at Nb/rev and their weights; a moment's
    /// weight applies to the moment over the radius (a force), so weights compare.
    pub targets: Vec<(usize, f64)>,
    /// r of the input weighting R = r I, per deg^2 (J is the vibration over the baseline's).
    pub effort_weight_per_deg2: f64,
    /// Largest amplitude of each input harmonic, deg.
    pub limit_deg: f64,
    /// Finite-difference step of the identification, deg.
    pub step_deg: f64,
    /// Stop when no input component moves by more than this, deg.
    pub tolerance_deg: f64,
    pub max_iterations: usize,
}

impl Default for HhcOptions {
    fn default() -> Self {
        HhcOptions {
            harmonics: vec![2, 3, 4, 5],
            targets: vec![(2, 1.0)],
            effort_weight_per_deg2: 1e-4,
            limit_deg: 3.0,
            step_deg: 0.25,
            tolerance_deg: 0.002,
            max_iterations: 10,
        }
    }
}

/// One controller iteration: the input applied and what it gave.
#[derive(Clone, Debug, PartialEq)]
pub struct HhcStep {
    /// [cos, sin] per harmonic, deg.
    pub input_deg: Vec<[f64; 2]>,
    /// The weighted vibration over the baseline's (J without the effort term).
    pub vibration: f64,
}

/// The flap actuator's loads under an input, the worst blade's.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Actuation {
    /// Largest hinge moment over the revolution, N m.
    pub hinge_peak_n_m: f64,
    /// Mean and largest power the actuator delivers (hinge moment times deflection rate), W.
    pub power_mean_w: f64,
    pub power_peak_w: f64,
}

/// The controller's answer.
#[derive(Clone, Debug)]
pub struct HhcResult {
    pub options: HhcOptions,
    /// Nb/rev amplitude of every hub component (N, N m) without control and with it.
    pub baseline_nb: [f64; 6],
    pub controlled_nb: [f64; 6],
    pub steps: Vec<HhcStep>,
    /// The converged input (the spec's fixed harmonics kept beside the controlled ones).
    pub schedule: FlapSchedule,
    pub result: CaseResult,
    pub actuation: Actuation,
    /// Whether the last update moved no input by more than the tolerance.
    pub converged: bool,
    /// Trimmed cases run.
    pub cases: usize,
}

impl HhcResult {
    /// The fractional reduction of component `c`'s Nb/rev amplitude (1: removed).
    pub fn reduction(&self, c: usize) -> f64 {
        1.0 - self.controlled_nb[c] / self.baseline_nb[c]
    }
}

/// The Nb/rev cosine and sine of every hub component.
fn nb_loads(r: &CaseResult, nb: usize) -> [[f64; 2]; 6] {
    std::array::from_fn(|c| r.hub[c].get(nb).map_or([0.0, 0.0], |h| [h.cos, h.sin]))
}

/// The Nb/rev amplitude of every hub component (N, N m).
fn nb_amplitudes(r: &CaseResult, nb: usize) -> [f64; 6] {
    nb_loads(r, nb).map(|[c, s]| c.hypot(s))
}

/// The flap's actuation under `schedule` in result `r`: the flap is the last device of every
/// blade (crate::case adds the rotor's flap after the faults' devices).
pub fn actuation(r: &CaseResult, schedule: &FlapSchedule, omega_rad_s: f64) -> Actuation {
    let mut a = Actuation::default();
    for b in &r.blades {
        let Some(h) = b.history.device_hinge_n_m.last() else {
            continue;
        };
        let n = h.len();
        let mut mean = 0.0;
        for (k, &m) in h.iter().enumerate() {
            let psi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            // The aerodynamic hinge moment m is positive trailing edge up; the actuator holds
            // it, its torque m in the deflection's (trailing edge down) sense.
            let p = m * schedule.at(psi, omega_rad_s).rate_rad_s;
            mean += p / n as f64;
            a.hinge_peak_n_m = a.hinge_peak_n_m.max(m.abs());
            a.power_peak_w = a.power_peak_w.max(p.abs());
        }
        if mean.abs() > a.power_mean_w.abs() {
            a.power_mean_w = mean;
        }
    }
    a
}

/// The minimum-vibration controller on `spec` (its rotor must have a flap).
pub fn control(spec: &CaseSpec, opts: &HhcOptions) -> Result<HhcResult, CaseError> {
    let invalid = |message: String| CaseError::Invalid {
        field: "hhc",
        message,
    };
    let Some(flap) = spec.rotor.flap.as_ref() else {
        return Err(invalid(format!(
            "rotor {} has no trailing-edge flap to control",
            spec.rotor.name
        )));
    };
    if opts.harmonics.is_empty() || opts.targets.is_empty() {
        return Err(invalid(
            "give at least one input harmonic and one target".into(),
        ));
    }
    if let Some(&(c, _)) = opts
        .targets
        .iter()
        .find(|(c, w)| *c > 5 || w.is_nan() || *w <= 0.0)
    {
        return Err(invalid(format!(
            "target component {c}: components are 0-5 with positive weights"
        )));
    }
    if !(opts.step_deg > 0.0 && opts.limit_deg > 0.0 && opts.effort_weight_per_deg2 >= 0.0) {
        return Err(invalid(
            "step and limit must be positive, the effort weight non-negative".into(),
        ));
    }
    let nb = spec.rotor.num_blades();
    let radius = spec.rotor.radius_m;
    // The spec's own harmonics that the controller does not drive stay as they are.
    let schedule_of = |u: &[f64]| {
        let driven: Vec<FlapHarmonic> = (opts.harmonics.iter().enumerate())
            .map(|(i, &n)| FlapHarmonic {
                n,
                cos_rad: u[2 * i].to_radians(),
                sin_rad: u[2 * i + 1].to_radians(),
            })
            .collect();
        flap.schedule.driven(&driven)
    };
    let mut cases = 0usize;
    let mut run = |u: &[f64], warm: Option<&WarmStart>| {
        let mut s = spec.clone();
        if let Some(f) = s.rotor.flap.as_mut() {
            f.schedule = schedule_of(u);
        }
        cases += 1;
        run_case_warm(&s, Components::registered(&s), warm)
    };
    // The weighted load vector z (moments over the radius).
    let weigh = |r: &CaseResult| -> Vec<f64> {
        let l = nb_loads(r, nb);
        (opts.targets.iter())
            .flat_map(|&(c, w)| {
                let s = w.sqrt() * if c >= 3 { 1.0 / radius } else { 1.0 };
                [s * l[c][0], s * l[c][1]]
            })
            .collect()
    };
    let nu = 2 * opts.harmonics.len();
    let mut u = vec![0.0; nu];
    let (base, warm) = run(&u, None)?;
    let z0 = weigh(&base);
    let norm0: f64 = z0.iter().map(|v| v * v).sum::<f64>();
    if norm0.is_nan() || norm0 <= 0.0 {
        return Err(invalid("the baseline has no Nb/rev load to reduce".into()));
    }
    let baseline_nb = nb_amplitudes(&base, nb);
    let (mut cur, mut z) = (base, z0.clone());
    let mut steps = vec![HhcStep {
        input_deg: u.chunks(2).map(|c| [c[0], c[1]]).collect(),
        vibration: 1.0,
    }];
    let mut converged = false;
    let r_eff = opts.effort_weight_per_deg2 * norm0;
    for _ in 0..opts.max_iterations {
        // Identification about u: T column j = (z(u + h e_j) - z(u)) / h.
        let nz = z.len();
        let mut t = vec![0.0; nz * nu];
        for j in 0..nu {
            let mut up = u.clone();
            up[j] += opts.step_deg;
            let (r, _) = run(&up, Some(&warm))?;
            let zp = weigh(&r);
            for i in 0..nz {
                t[i * nu + j] = (zp[i] - z[i]) / opts.step_deg;
            }
        }
        // (T'T + R) du = -(T'z + R u).
        let mut a = vec![0.0; nu * nu];
        let mut b = vec![0.0; nu];
        for p in 0..nu {
            for q in 0..nu {
                a[p * nu + q] = (0..nz).map(|i| t[i * nu + p] * t[i * nu + q]).sum::<f64>();
            }
            a[p * nu + p] += r_eff;
            b[p] = -(0..nz).map(|i| t[i * nu + p] * z[i]).sum::<f64>() - r_eff * u[p];
        }
        let du = crate::linalg::solve_small(&a, &b, nu).ok_or_else(|| {
            invalid("the identified transfer matrix is singular (the flap moves no target)".into())
        })?;
        let mut next: Vec<f64> = u.iter().zip(&du).map(|(a, b)| a + b).collect();
        for c in next.chunks_mut(2) {
            let amp = c[0].hypot(c[1]);
            if amp > opts.limit_deg {
                c[0] *= opts.limit_deg / amp;
                c[1] *= opts.limit_deg / amp;
            }
        }
        let moved = next
            .iter()
            .zip(&u)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        u = next;
        let (r, _) = run(&u, Some(&warm))?;
        z = weigh(&r);
        cur = r;
        steps.push(HhcStep {
            input_deg: u.chunks(2).map(|c| [c[0], c[1]]).collect(),
            vibration: z.iter().map(|v| v * v).sum::<f64>() / norm0,
        });
        if moved <= opts.tolerance_deg {
            converged = true;
            break;
        }
    }
    let schedule = schedule_of(&u);
    Ok(HhcResult {
        options: opts.clone(),
        baseline_nb,
        controlled_nb: nb_amplitudes(&cur, nb),
        actuation: actuation(&cur, &schedule, spec.rotor.omega_rad_s),
        steps,
        schedule,
        result: cur,
        converged,
        cases,
    })
}

/// An open-loop carpet's loads: the Nb/rev amplitude of every hub component (N, N m) with the
/// flap at rest, and at each input (`cells[j][i]`; `None`: the case did not converge).
#[derive(Clone, Debug, PartialEq)]
pub struct CarpetLoads {
    pub rest: [f64; 6],
    pub cells: Vec<Vec<Option<[f64; 6]>>>,
}

/// An open-loop carpet: the Nb/rev hub load amplitudes (N, N m) of every hub component with
/// the flap driven at harmonic `n` by each (cosine, sine) pair of `cos_deg` x `sin_deg`
/// (`[j][i]`: `sin_deg[j]`, `cos_deg[i]`), each a trimmed case started from the flap at rest,
/// in parallel on the current rayon pool.
pub fn carpet(
    spec: &CaseSpec,
    n: u32,
    cos_deg: &[f64],
    sin_deg: &[f64],
) -> Result<CarpetLoads, CaseError> {
    use rayon::prelude::*;
    let Some(flap) = spec.rotor.flap.as_ref() else {
        return Err(CaseError::Invalid {
            field: "carpet",
            message: format!("rotor {} has no trailing-edge flap", spec.rotor.name),
        });
    };
    let nb = spec.rotor.num_blades();
    let at = |c: f64, s: f64| {
        let mut sp = spec.clone();
        sp.rotor.flap.as_mut().expect("checked above").schedule =
            flap.schedule.driven(&[FlapHarmonic {
                n,
                cos_rad: c.to_radians(),
                sin_rad: s.to_radians(),
            }]);
        sp
    };
    let rest = at(0.0, 0.0);
    let (base, warm) = run_case_warm(&rest, Components::registered(&rest), None)?;
    let cells: Vec<(usize, usize)> = (0..sin_deg.len())
        .flat_map(|j| (0..cos_deg.len()).map(move |i| (i, j)))
        .collect();
    let values: Vec<Option<[f64; 6]>> = cells
        .par_iter()
        .map(|&(i, j)| {
            let s = at(cos_deg[i], sin_deg[j]);
            run_case_warm(&s, Components::registered(&s), Some(&warm))
                .ok()
                .map(|(r, _)| nb_amplitudes(&r, nb))
        })
        .collect();
    Ok(CarpetLoads {
        rest: nb_amplitudes(&base, nb),
        cells: values.chunks(cos_deg.len()).map(<[_]>::to_vec).collect(),
    })
}
