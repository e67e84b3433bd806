//! The seam between the physics and everything that drives it: [`run_case`].
//!
//! A case is a rotor, a flight condition, faults on blades and model options; the result is
//! the trimmed periodic response with hub and blade loads. `run_case` is pure (no I/O, no
//! printing, no global state) and safe to call from many threads at once.

use std::sync::Arc;

use crate::aero::inflow::{Inflow, InflowField, InflowKind, InflowModel, WakeLoads};
use crate::aero::{AeroIncrements, AeroOptions, SectionDevice};
use crate::dynamics::DynamicsError;
use crate::dynamics::base::{BaseHarmonic, BaseMotion};
use crate::dynamics::periodic::PeriodicOptions;
use crate::fault::{Fault, FaultError};
use crate::fuselage::{Fuselage, StationResponse};
use crate::harmonics::{Harmonic, analyze};
use crate::loads::{BladeHistory, HubHistory};
use crate::rotor::{RootKind, Rotor};
use crate::structure::StructureError;
use crate::trim::problem::{Propulsive, TrimProblem, TrimSetup, WindTunnel};
use crate::trim::rotor::{Discretization, RotorModel, RotorModelError};
use crate::trim::{self, SolveOptions, TrimMode};
use crate::units::M_PER_S_PER_KT;

/// Flight speed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Speed {
    Knots(f64),
    /// Advance ratio in the shaft plane.
    AdvanceRatio(f64),
}

/// The flight condition of a case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Condition {
    pub speed: Speed,
    /// Gross weight, N; defaults to the rotor file's helicopter.
    pub weight_n: Option<f64>,
    /// Thrust target for wind-tunnel trim; defaults to weight / (rho A (Omega R)^2) / sigma.
    pub ct_over_sigma: Option<f64>,
    pub density_kg_m3: f64,
    pub trim: TrimMode,
}

impl Condition {
    /// Free flight at sea-level standard density with propulsive trim.
    pub fn propulsive(speed: Speed, weight_n: f64) -> Self {
        Condition {
            speed,
            weight_n: Some(weight_n),
            ct_over_sigma: None,
            density_kg_m3: crate::units::RHO_SEA_LEVEL_KG_PER_M3,
            trim: TrimMode::Propulsive,
        }
    }

    /// A wind-tunnel trim at sea-level standard density: thrust `ct_over_sigma`, zero
    /// first-harmonic flapping, shaft at `shaft_rad` (positive forward tilt).
    pub fn wind_tunnel(speed: Speed, ct_over_sigma: f64, shaft_rad: f64) -> Self {
        Condition {
            speed,
            weight_n: None,
            ct_over_sigma: Some(ct_over_sigma),
            density_kg_m3: crate::units::RHO_SEA_LEVEL_KG_PER_M3,
            trim: TrimMode::WindTunnel { shaft_rad },
        }
    }
}

/// Model options of a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelOptions {
    pub aero: AeroOptions,
    pub inflow: InflowKind,
    /// Rotating modes per blade.
    pub modes: usize,
    pub elements: usize,
    pub aero_stations: usize,
    pub periodic: PeriodicOptions,
    /// Highest hub harmonic reported.
    pub hub_harmonics: usize,
    /// Highest blade-tip harmonic reported.
    pub tip_harmonics: usize,
    /// Trim tolerance on the scaled residual (forces / W, moments / (W R), flapping in rad).
    pub trim_tol: f64,
    pub trim_max_iterations: usize,
    /// Azimuth of the blade tracker in the fixed frame, deg (180: the nose).
    pub tracker_azimuth_deg: f64,
    /// How the rotor and the case's airframe interact (without an airframe: no effect).
    pub coupling: Coupling,
    /// Whether the rotor's hub absorbers (its `[[bifilar]]` sets) act; off runs the same rotor
    /// without them (a rotor without absorbers: no effect).
    pub absorbers: bool,
    /// The free wake's resolution (used by `inflow = free-wake` only).
    pub wake: crate::aero::free_wake::WakeOptions,
}

/// How the rotor and the airframe of a case ([`CaseSpec::fuselage`]) interact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// The airframe (and the rotor's hub absorbers) respond to the hub loads of a rotor on a
    /// hub that stands still.
    #[default]
    OneWay,
    /// The hub's motion enters every blade's equations (base-motion inertial and aerodynamic
    /// loads in the rotating frame, [`crate::dynamics::base`]) and the rotor's hub loads, with
    /// the absorbers', drive the airframe: one periodic solution of rotor, airframe and
    /// absorbers together, inside the trim.
    TwoWay,
}

impl Coupling {
    pub fn name(self) -> &'static str {
        match self {
            Coupling::OneWay => "one-way",
            Coupling::TwoWay => "two-way",
        }
    }

    /// The coupling a name gives (`one-way`, `two-way`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "one-way" => Some(Coupling::OneWay),
            "two-way" => Some(Coupling::TwoWay),
            _ => None,
        }
    }
}

/// Relative change of the hub's motion (its largest harmonic component, rotations times the
/// radius) at which the two-way coupling's iteration stops. The periodic solve resolves the
/// modal coordinates to 1e-8 of the largest, the steady coning, which is about 1e-5 of the
/// vibratory loads the hub's motion comes from (measured on the SH-60 at 120 kt: the change
/// stalls between 1e-5 and 5e-6 after six iterations): 1e-4 is what the iteration can resolve
/// with a margin, far below the model's own accuracy for vibration.
pub const COUPLING_TOL: f64 = 1e-4;

/// Hub motions below this (m; rotations times the radius) count as zero in the two-way test of
/// convergence: an axisymmetric rotor's hub motion is rounding (about 1e-15 m) whose relative
/// change never settles, and a nanometre is far below any vibration.
pub const COUPLING_FLOOR_M: f64 = 1e-9;

/// Iterations of the two-way coupling before a case is recorded as not converged.
pub const COUPLING_MAX_ITERATIONS: usize = 40;

/// Wake relaxations (each followed by a trim) before a case is recorded as not converged.
pub const WAKE_MAX_PASSES: usize = 30;

/// The differences the two-way iteration's Anderson mixing keeps.
const COUPLING_ANDERSON_DEPTH: usize = 5;

impl ModelOptions {
    /// Defaults for an aerodynamic model: the unsteady and dynamic-stall options sample 72
    /// azimuths per revolution (the indicial states alias the quasi-steady lift at 48, moving hub moments
    /// by about 1 %), the quasi-steady one 48.
    pub fn for_aero(kind: crate::aero::AeroKind) -> Self {
        let mut o = ModelOptions::default();
        o.aero.kind = kind;
        if kind.has_deficiency() {
            o.periodic.n_azimuth = 72;
        }
        o
    }
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            aero: AeroOptions::default(),
            inflow: InflowKind::Uniform,
            modes: 8,
            elements: crate::structure::DEFAULT_ELEMENTS,
            aero_stations: 16,
            periodic: PeriodicOptions::default(),
            hub_harmonics: 10,
            tip_harmonics: 5,
            trim_tol: 1e-7,
            trim_max_iterations: 30,
            tracker_azimuth_deg: 180.0,
            coupling: Coupling::OneWay,
            absorbers: true,
            wake: crate::aero::free_wake::WakeOptions::default(),
        }
    }
}

/// Everything a case needs.
#[derive(Clone, Debug)]
pub struct CaseSpec {
    pub rotor: Rotor,
    pub condition: Condition,
    /// Faults with 1-based blade numbers.
    pub faults: Vec<(Fault, usize)>,
    pub options: ModelOptions,
    /// The airframe whose stations' vibration is computed from the hub loads (none: no
    /// station output).
    pub fuselage: Option<std::sync::Arc<Fuselage>>,
}

/// Why a case failed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CaseError {
    #[error("{field}: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
    #[error(transparent)]
    Fault(#[from] FaultError),
    #[error("blade structure: {0}")]
    Structure(#[from] StructureError),
    #[error("blade response: {0}")]
    Response(#[from] DynamicsError),
    #[error("trim did not converge: {iterations} iterations, residual {residual:.3e}")]
    TrimNotConverged { iterations: usize, residual: f64 },
    #[error(
        "the rotor and the airframe did not converge together: {iterations} iterations, last relative change of the hub's motion {residual:.3e}"
    )]
    CouplingNotConverged { iterations: usize, residual: f64 },
    #[error(
        "the wake and the trim did not converge together: {passes} relaxations, last change of the inflow {change:.3e} of its mean"
    )]
    WakeNotConverged { passes: usize, change: f64 },
}

impl From<RotorModelError> for CaseError {
    fn from(e: RotorModelError) -> Self {
        match e {
            RotorModelError::Structure(e) => CaseError::Structure(e),
            RotorModelError::Response(e) => CaseError::Response(e),
            RotorModelError::MissingResponse => CaseError::Invalid {
                field: "solution",
                message: "missing response".into(),
            },
        }
    }
}

/// Trimmed controls and rotor state.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrimState {
    pub theta0_deg: f64,
    pub theta1c_deg: f64,
    pub theta1s_deg: f64,
    pub alpha_s_deg: f64,
    pub phi_s_deg: f64,
    pub mu: f64,
    pub lambda: f64,
    /// The inflow's first harmonics at the tip, cosine (positive: more inflow over the rear
    /// of the disk) and sine (advancing side): the projection of lambda(R, psi) on cos(psi)
    /// and sin(psi) (Drees: lambda_i0 kx and lambda_i0 ky; zero for uniform inflow).
    pub lambda_1c: f64,
    pub lambda_1s: f64,
    pub ct: f64,
    pub ct_over_sigma: f64,
    pub thrust_n: f64,
    /// Main-rotor shaft power -Mz Omega, W.
    pub main_rotor_power_w: f64,
    /// Fuselage pitch attitude, nose up, deg (the shaft tilt on the airframe minus alpha_s;
    /// with an airframe only: without one the shaft's installation is unknown).
    pub pitch_attitude_deg: Option<f64>,
    /// The airframe's loads at trim (with an airframe in propulsive trim).
    pub airframe: Option<crate::airframe::AirframeLoads>,
}

/// The first harmonic of an inflow field at the tip in `trig` (cos or sin): (1/pi) times the
/// integral of lambda(1, psi) trig(psi) over the revolution, on 72 azimuths (exact for a
/// field with harmonics below 71/rev).
fn tip_harmonic(field: &InflowField, trig: fn(f64) -> f64) -> f64 {
    let n = 72;
    let h = (0..n)
        .map(|k| {
            let psi = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            field.ratio(1.0, psi) * trig(psi)
        })
        .sum::<f64>()
        * 2.0
        / n as f64;
    // A uniform field's sum is rounding of the mean (1e-18): report it as the zero it is.
    if h.abs() < 1e-12 * field.ratio(1.0, 0.0).abs() {
        0.0
    } else {
        h
    }
}

/// Convergence record of a case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Convergence {
    pub trim_iterations: usize,
    pub trim_residual: f64,
    /// Periodic-solver iterations of the final evaluation, summed over distinct blades.
    pub response_iterations: usize,
    /// Largest relative residual of the periodic modal equations.
    pub response_residual: f64,
    /// Iterations of the two-way coupling (0 without it) and the last relative change of the
    /// hub's motion.
    pub coupling_iterations: usize,
    pub coupling_residual: f64,
    /// Wake relaxations (0 without a wake) and the last change of the inflow over its mean.
    pub wake_passes: usize,
    pub wake_change: f64,
}

/// Per-blade results: tip harmonics (flap and lag in m, torsion in rad) and histories.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeResult {
    pub tip_flap: Vec<Harmonic>,
    pub tip_lag: Vec<Harmonic>,
    pub tip_torsion: Vec<Harmonic>,
    pub pitch_link: Vec<Harmonic>,
    pub history: BladeHistory,
}

/// The result of a case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    pub trim: TrimState,
    /// Hub harmonics per component (Fx, Fy, Fz in N; Mx, My, Mz in N m).
    pub hub: [Vec<Harmonic>; 6],
    pub hub_history: HubHistory,
    pub blades: Vec<BladeResult>,
    /// Vibration at the fuselage's stations and combinations, harmonics 1..=2 Nb (empty
    /// without a fuselage).
    pub stations: Vec<StationResponse>,
    /// Tip track at the tracker azimuth: per blade, flap and lag deviations from the blade
    /// mean, m (seed 001 Eq. (7)).
    pub track: Vec<TrackDeviation>,
    pub convergence: Convergence,
    /// The wake of a wake model (none without one): its last relaxation, from the loads of the
    /// last trim, whose field it moved by less than the model's tolerance (the loads above were
    /// computed in the field before it).
    pub wake: Option<crate::aero::free_wake::WakeSummary>,
}

/// One blade's track deviation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TrackDeviation {
    /// 1-based.
    pub blade: usize,
    /// Flap (up) deviation from the mean, m.
    pub flap_m: f64,
    /// Lead-lag (lead) deviation from the mean, m.
    pub lag_m: f64,
}

/// Names of the hub components, in order.
pub const HUB_COMPONENTS: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// The models a case is built from beyond what its spec names: the inflow model, and section
/// devices added to blades on top of those the faults bring. [`run_case`] uses the registered
/// ones; [`run_case_with`] takes any (a wake or dynamic inflow under development, a flap
/// schedule, a test's own).
pub struct Components {
    pub inflow: Box<dyn InflowModel>,
    /// (1-based blade, device), summed after the blade's fault devices.
    pub devices: Vec<(usize, Arc<dyn SectionDevice>)>,
}

impl Components {
    /// The registered models the case's options name (the inflow with its rotor's
    /// induced-power factor), no extra devices.
    pub fn registered(spec: &CaseSpec) -> Self {
        Components::with_inflow(
            (spec.options.inflow).model_with(spec.rotor.induced_power_factor, &spec.options.wake),
        )
    }

    /// This inflow model, no extra devices.
    pub fn with_inflow(inflow: Box<dyn InflowModel>) -> Self {
        Components {
            inflow,
            devices: Vec::new(),
        }
    }

    /// Adds a device on (1-based) `blade`.
    pub fn device(mut self, blade: usize, device: Arc<dyn SectionDevice>) -> Self {
        self.devices.push((blade, device));
        self
    }
}

/// What a solved case leaves for a neighbouring one (the same condition with a fault, the next
/// severity or speed of a sweep): the trim's unknowns and Jacobian, and the rotor's distinct
/// blades with their periodic solutions and load Jacobians. A start only: a case run from it
/// converges to the same tolerances as one run cold, and its result agrees with the cold one
/// to those tolerances (tests/contracts.rs holds that).
#[derive(Clone, Debug)]
pub struct WarmStart {
    trim: trim::TrimStart,
    rotor: crate::trim::rotor::RotorWarm,
    /// The hub's motion of a two-way coupled case.
    hub: Option<BaseMotion>,
    /// The inflow model as the case left it (a wake's relaxed geometry), for a model that
    /// starts from it ([`InflowModel::start_from`]).
    inflow: Option<Arc<dyn InflowModel>>,
}

/// Runs one case: applies the faults, trims the rotor as a whole and returns the periodic
/// response and loads, with the inflow model `spec.options.inflow` names.
pub fn run_case(spec: &CaseSpec) -> Result<CaseResult, CaseError> {
    run_case_with(spec, Components::registered(spec))
}

/// [`run_case`] with the given components; `spec.options.inflow` is then ignored.
pub fn run_case_with(spec: &CaseSpec, components: Components) -> Result<CaseResult, CaseError> {
    run_case_warm(spec, components, None).map(|(r, _)| r)
}

/// A damaged rotor beside its baseline at one condition: the baseline (the spec without its
/// faults, its flap at rest) is trimmed first and the damaged rotor starts from it (trim unknowns and
/// Jacobian, the healthy blades' modal models and solutions, the faulty blades' starting
/// response). Returns (baseline, damaged).
pub fn run_comparison(spec: &CaseSpec) -> Result<(CaseResult, CaseResult), CaseError> {
    let mut baseline = CaseSpec {
        faults: Vec::new(),
        ..spec.clone()
    };
    if let Some(f) = baseline.rotor.flap.as_mut() {
        f.schedule = Default::default();
        f.blade_harmonics.clear();
    }
    let (base, warm) = run_case_warm(&baseline, Components::registered(spec), None)?;
    let (damaged, _) = run_case_warm(spec, Components::registered(spec), Some(&warm))?;
    Ok((base, damaged))
}

/// [`run_case_with`] from a neighbour's [`WarmStart`] (or cold), returning the warm start this
/// case leaves.
pub fn run_case_warm(
    spec: &CaseSpec,
    components: Components,
    warm: Option<&WarmStart>,
) -> Result<(CaseResult, WarmStart), CaseError> {
    let rotor = &spec.rotor;
    let opts = &spec.options;
    let absorbers: &[crate::fuselage::Bifilar] = if opts.absorbers { &rotor.bifilars } else { &[] };
    let cond = &spec.condition;
    validate(spec)?;
    let damaged = crate::fault::apply(rotor, &spec.faults)?;
    let nb = rotor.num_blades();
    let mut increments = vec![AeroIncrements::default(); nb];
    for (f, k) in &spec.faults {
        increments[k - 1].extend(f.aero_increments(rotor.radius_m));
    }
    let Components {
        mut inflow,
        devices,
    } = components;
    if let Some(w) = warm.and_then(|w| w.inflow.as_deref()) {
        inflow.start_from(w);
    }
    for (k, d) in devices {
        if k < 1 || k > nb {
            return Err(CaseError::Invalid {
                field: "device",
                message: format!("{} on blade {k}: the rotor has blades 1..={nb}", d.name()),
            });
        }
        let (r1, r2) = d.span_m();
        if !(r1.is_finite() && r2.is_finite() && r1 < r2 && r1 >= 0.0 && r2 <= rotor.radius_m) {
            return Err(CaseError::Invalid {
                field: "device",
                message: format!(
                    "{} on blade {k}: span {r1}..{r2} m is not within the radius {} m",
                    d.name(),
                    rotor.radius_m
                ),
            });
        }
        increments[k - 1].devices.push(d);
    }
    if let Some((k, _)) = (rotor.flap.iter())
        .flat_map(|f| &f.blade_harmonics)
        .find(|(k, _)| *k < 1 || *k > nb)
    {
        return Err(CaseError::Invalid {
            field: "flap",
            message: format!("a flap input on blade {k}: the rotor has blades 1..={nb}"),
        });
    }
    // The rotor's flap on every blade, after the faults' and the caller's devices, with the
    // blade's flap faults (`fault::apply` refused them on a rotor without a flap).
    if let Some(f) = &rotor.flap {
        for (k, inc) in increments.iter_mut().enumerate() {
            let mut dev = f.device(k + 1, opts.aero.speed_of_sound_m_s);
            for (fault, _) in spec.faults.iter().filter(|(_, b)| *b == k + 1) {
                fault.apply_to_flap(&mut dev);
            }
            inc.devices.push(Arc::new(dev));
        }
    }
    let aero = AeroOptions {
        density_kg_m3: cond.density_kg_m3,
        ..opts.aero
    };
    let omega = rotor.omega_rad_s;
    let radius = rotor.radius_m;
    let vtip = omega * radius;
    let area = std::f64::consts::PI * radius * radius;
    let norm_force = cond.density_kg_m3 * area * vtip * vtip;
    let sigma = rotor.solidity();
    let a = rotor.airfoils[rotor.blades[0].at(0.75 * radius).airfoil].lift_slope_per_rad;
    let weight = cond
        .weight_n
        .or_else(|| rotor.helicopter.as_ref().map(|h| h.gross_weight_n));
    let ct_target = match (cond.trim, cond.ct_over_sigma, weight) {
        (TrimMode::WindTunnel { .. }, Some(x), _) => x * sigma,
        (_, _, Some(w)) => w / norm_force,
        _ => {
            return Err(CaseError::Invalid {
                field: "weight",
                message: "propulsive trim needs a weight (condition or rotor file helicopter)"
                    .into(),
            });
        }
    };
    let ct_sigma = ct_target / sigma;
    if !(ct_sigma > 0.0 && ct_sigma <= 0.16) {
        return Err(CaseError::Invalid {
            field: "ct_over_sigma",
            message: format!(
                "CT/sigma = {ct_sigma:.4} is outside (0, 0.16]: beyond rotor stall for any real rotor"
            ),
        });
    }

    let setup = TrimSetup {
        radius_m: radius,
        tip_speed_m_s: vtip,
        norm_force_n: norm_force,
        solidity: sigma,
        lift_slope: a,
        lock_number: rotor.lock_number(0),
        num_blades: nb,
        ct_target,
        density_kg_m3: cond.density_kg_m3,
        speed_m_s: match cond.speed {
            Speed::Knots(kt) => kt * M_PER_S_PER_KT,
            Speed::AdvanceRatio(mu) => mu * vtip,
        },
        given_mu: match cond.speed {
            Speed::Knots(_) => None,
            Speed::AdvanceRatio(mu) => Some(mu),
        },
    };
    if let Err(message) = inflow.check(setup.mu_guess()) {
        return Err(CaseError::Invalid {
            field: "inflow",
            message,
        });
    }
    let mut problem: Box<dyn TrimProblem> = match cond.trim {
        TrimMode::WindTunnel { shaft_rad } => Box::new(WindTunnel {
            setup,
            inflow,
            shaft_rad,
            hingeless: damaged.blades[0].root.kind == RootKind::Hingeless,
        }),
        TrimMode::Propulsive => {
            let heli = rotor.helicopter.as_ref();
            Box::new(Propulsive {
                setup,
                inflow,
                weight_n: weight.unwrap_or(0.0),
                flat_plate_area_m2: heli.map_or(0.0, |h| h.flat_plate_area_m2),
                cg_m: heli.map_or([0.0; 3], |h| h.cg_m),
                airframe: heli.and_then(|h| h.airframe.clone()),
                hingeless: damaged.blades[0].root.kind == RootKind::Hingeless,
            })
        }
    };
    let x0 = problem.initial_guess();
    let coupled = opts.coupling == Coupling::TwoWay && spec.fuselage.is_some();
    // Modes at the initial collective (the pitch at 0.75 R).
    let mut model = RotorModel::new(
        &damaged,
        &increments,
        &aero,
        Discretization {
            modes: opts.modes,
            elements: opts.elements,
            aero_stations: opts.aero_stations,
        },
        x0[0],
        warm.map(|w| &w.rotor),
    )?;
    if coupled {
        model.set_hub_motion(warm.and_then(|w| w.hub.clone()));
    }

    // Hover with the CG on the shaft (or any wind-tunnel hover) is axisymmetric: the trim has no
    // cyclic and no shaft tilt, every blade's response is constant in its own azimuth, and the
    // periodic solve needs only a few samples. The outputs are then expanded to the full grid.
    let propulsive = matches!(cond.trim, TrimMode::Propulsive);
    // An airframe (a tail rotor's side force, a fuselage's download off the CG) breaks it too.
    let cg_on_axis = rotor
        .helicopter
        .as_ref()
        .is_none_or(|h| h.cg_m[0] == 0.0 && h.cg_m[1] == 0.0 && h.airframe.is_none());
    // A device whose input varies with azimuth (a flap schedule) breaks the symmetry.
    // So does a hub that moves with the airframe.
    let axisymmetric = setup.mu_guess() == 0.0
        && !coupled
        && (!propulsive || cg_on_axis)
        && increments.iter().all(AeroIncrements::is_steady);
    let n_sym = {
        let mut n = nb;
        while n < 8 || !n.is_multiple_of(2) {
            n += nb;
        }
        n
    };
    let trim_periodic = if axisymmetric {
        PeriodicOptions {
            n_azimuth: n_sym,
            ..opts.periodic
        }
    } else {
        opts.periodic
    };
    let column_periodic = PeriodicOptions {
        tol: trim::COLUMN_ACCURACY,
        ..trim_periodic
    };
    let solve_options = SolveOptions {
        tol: opts.trim_tol,
        max_iterations: opts.trim_max_iterations,
        periodic: trim_periodic,
        column_periodic,
        axisymmetric,
    };
    let solved = trim::solve(
        problem.as_mut(),
        &mut model,
        &solve_options,
        warm.map(|w| &w.trim),
    )?;
    let mut outcome = trimmed(solved.outcome)?;
    let mut x = solved.x;
    let mut op = problem.operating(&x);
    let mut e = model.evaluate(&op, &trim_periodic, false)?;
    // A wake relaxed to the trimmed loads, and the rotor trimmed again in the new field, until
    // the field stands still.
    let mut wake = (0, 0.0);
    loop {
        let loads = WakeLoads {
            circulation_m2_s: (e.histories.iter())
                .map(|h| h.bound_circulation_m2_s.as_slice())
                .collect(),
            tip_flap_m: (e.histories.iter())
                .map(|h| h.tip_flap_m.as_slice())
                .collect(),
            radius_m: radius,
            omega_rad_s: omega,
            tip_chord_m: damaged.blades[0].at(radius).chord_m,
            root_cutout: aero.root_cutout_r,
        };
        let Some(change) = problem.relax_inflow(&x, &e, &loads) else {
            break;
        };
        wake = (wake.0 + 1, change);
        // Only a relaxation after a trim flown in this case's own wake can end the loop: a case
        // started from a neighbour's wake (a damaged rotor from its baseline's) has flown the
        // neighbour's field in its first trim, and a fault's own wake is part of its signature.
        if wake.0 > 1 && change <= problem.inflow().relax_tolerance() {
            break;
        }
        if wake.0 >= WAKE_MAX_PASSES {
            return Err(CaseError::WakeNotConverged {
                passes: wake.0,
                change,
            });
        }
        (x, outcome) = retrim(problem.as_mut(), &mut model, &solve_options, (&x, &outcome))?;
        op = problem.operating(&x);
        e = model.evaluate(&op, &trim_periodic, false)?;
    }
    let mut coupling = (0, 0.0);
    if let (true, Some(fus)) = (coupled, &spec.fuselage) {
        // The hub's motion as a vector: harmonics 1..=2 Nb, cosines then sines of the six
        // displacements, rotations times the radius (metres throughout).
        let nh = 2 * nb;
        // Identical blades put only multiples of Nb/rev on the hub, and a linear airframe
        // answers each harmonic alone: the other harmonics of the motion are zero by symmetry
        // (in the hub sum they are rounding), and dropping them keeps one shared solution.
        let alike = model.blades_alike();
        let harmonic_kept = |n: usize| !alike || n.is_multiple_of(nb);
        let scale = |i: usize| if i < 3 { 1.0 } else { radius };
        let pack = |m: &BaseMotion| -> Vec<f64> {
            let mut v = vec![0.0; 12 * nh];
            for h in (m.harmonics.iter()).filter(|h| (1..=nh).contains(&h.n) && harmonic_kept(h.n))
            {
                for i in 0..6 {
                    v[12 * (h.n - 1) + i] = h.cos[i] * scale(i);
                    v[12 * (h.n - 1) + 6 + i] = h.sin[i] * scale(i);
                }
            }
            v
        };
        let unpack = |v: &[f64]| BaseMotion {
            harmonics: (1..=nh)
                .filter(|&n| harmonic_kept(n))
                .map(|n| BaseHarmonic {
                    n,
                    cos: std::array::from_fn(|i| v[12 * (n - 1) + i] / scale(i)),
                    sin: std::array::from_fn(|i| v[12 * (n - 1) + 6 + i] / scale(i)),
                })
                .collect(),
        };
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let mut xs = model.hub_motion().map_or_else(|| vec![0.0; 12 * nh], pack);
        let mut mixer = crate::linalg::Anderson::new(COUPLING_ANDERSON_DEPTH);
        let mut converged = false;
        for it in 1..=COUPLING_MAX_ITERATIONS {
            let hub = e.hub.harmonics(nh);
            let g = pack(&fus.hub_motion(&hub, omega, nh, absorbers));
            let change = max_abs(&g.iter().zip(&xs).map(|(a, b)| a - b).collect::<Vec<_>>());
            let size = max_abs(&g);
            coupling = (it, if size > 0.0 { change / size } else { 0.0 });
            if change <= COUPLING_TOL * size.max(COUPLING_FLOOR_M) {
                // The hub's motion is vibratory and barely moves the mean loads: re-trim once
                // the two have converged at the current controls, and only when the mean loads
                // moved past the trim's tolerance; the next pass checks the coupling again.
                if max_abs(&problem.residuals(&x, &e, false)) < opts.trim_tol {
                    converged = true;
                    break;
                }
                (x, outcome) =
                    retrim(problem.as_mut(), &mut model, &solve_options, (&x, &outcome))?;
                op = problem.operating(&x);
                e = model.evaluate(&op, &trim_periodic, false)?;
                mixer = crate::linalg::Anderson::new(COUPLING_ANDERSON_DEPTH);
                continue;
            }
            xs = mixer.next(&xs, &g);
            model.set_hub_motion(Some(unpack(&xs)));
            e = model.evaluate(&op, &trim_periodic, false)?;
        }
        if !converged {
            return Err(CaseError::CouplingNotConverged {
                iterations: coupling.0,
                residual: coupling.1,
            });
        }
    }
    let next = WarmStart {
        trim: trim::TrimStart {
            x: x.clone(),
            jacobian: outcome.jacobian.clone(),
            axisymmetric,
        },
        rotor: model.warm(),
        hub: model.hub_motion().cloned(),
        inflow: (problem.inflow().wake_summary().is_some())
            .then(|| Arc::from(problem.inflow().boxed_clone())),
    };
    if axisymmetric {
        // Expand the constant responses to the full azimuth grid for the outputs.
        (e.histories, e.hub) = model.expand_axisymmetric(&op, opts.periodic.n_azimuth)?;
    }
    let (alpha_s, phi_s) = problem.shaft_angles(&x);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let fz = mean(&e.hub.loads[2]);
    let airframe = problem.airframe_loads(&x, &e);
    let tilt = rotor
        .helicopter
        .as_ref()
        .and_then(|h| h.airframe.as_ref())
        .map(|a| a.shaft_tilt_rad);
    let trim = TrimState {
        theta0_deg: x[0].to_degrees(),
        theta1c_deg: x[1].to_degrees(),
        theta1s_deg: x[2].to_degrees(),
        alpha_s_deg: alpha_s.to_degrees(),
        phi_s_deg: phi_s.to_degrees(),
        mu: op.mu,
        lambda: op.inflow_mean(),
        lambda_1c: tip_harmonic(&op.inflow, f64::cos),
        lambda_1s: tip_harmonic(&op.inflow, f64::sin),
        ct: fz / norm_force,
        ct_over_sigma: fz / norm_force / sigma,
        thrust_n: fz,
        main_rotor_power_w: -mean(&e.hub.loads[5]) * omega,
        pitch_attitude_deg: tilt
            .filter(|_| propulsive)
            .map(|t| (t - alpha_s).to_degrees()),
        airframe,
    };
    let psi_t = opts.tracker_azimuth_deg.to_radians();
    let flaps: Vec<&[f64]> = e
        .histories
        .iter()
        .map(|h| h.tip_flap_m.as_slice())
        .collect();
    let lags: Vec<&[f64]> = e.histories.iter().map(|h| h.tip_lag_m.as_slice()).collect();
    let track = crate::track::deviations(&flaps, psi_t)
        .into_iter()
        .zip(crate::track::deviations(&lags, psi_t))
        .enumerate()
        .map(|(k, (flap_m, lag_m))| TrackDeviation {
            blade: k + 1,
            flap_m,
            lag_m,
        })
        .collect();
    // Hub harmonics once, as many as the report and the stations (1..=2 Nb) need.
    let mut hub = e.hub.harmonics(opts.hub_harmonics.max(2 * nb));
    let stations = match &spec.fuselage {
        // The rotor's hub absorbers act with the airframe's motion.
        Some(f) => f.response_with(&hub, omega, 2 * nb, absorbers),
        None => Vec::new(),
    };
    for h in &mut hub {
        h.truncate(opts.hub_harmonics + 1);
    }
    let blades = e
        .histories
        .iter()
        .map(|h| BladeResult {
            tip_flap: analyze(&h.tip_flap_m, opts.tip_harmonics),
            tip_lag: analyze(&h.tip_lag_m, opts.tip_harmonics),
            tip_torsion: analyze(&h.tip_torsion_rad, opts.tip_harmonics),
            pitch_link: analyze(&h.pitch_link_n, opts.tip_harmonics),
            history: h.clone(),
        })
        .collect();
    let result = CaseResult {
        trim,
        hub,
        hub_history: e.hub,
        blades,
        stations,
        track,
        convergence: Convergence {
            trim_iterations: outcome.iterations,
            trim_residual: outcome.norm,
            response_iterations: e.iterations,
            response_residual: e.residual,
            coupling_iterations: coupling.0,
            coupling_residual: coupling.1,
            wake_passes: wake.0,
            wake_change: wake.1,
        },
        wake: problem.inflow().wake_summary(),
    };
    Ok((result, next))
}

/// The result of a trim as the case takes it: converged, or the case's error.
fn trimmed(outcome: trim::TrimOutcome) -> Result<trim::TrimOutcome, CaseError> {
    if outcome.converged {
        Ok(outcome)
    } else {
        Err(CaseError::TrimNotConverged {
            iterations: outcome.iterations,
            residual: outcome.norm,
        })
    }
}

/// Trims `problem` again from the last trim's unknowns and Jacobian (`last`) after a model it
/// depends on moved (a wake, the airframe's motion). The case reports the trim that stands (the
/// last one's residual) and every trim iteration it took.
fn retrim(
    problem: &mut dyn TrimProblem,
    model: &mut RotorModel,
    options: &SolveOptions,
    (x, outcome): (&[f64], &trim::TrimOutcome),
) -> Result<(Vec<f64>, trim::TrimOutcome), CaseError> {
    let again = trim::solve(
        problem,
        model,
        options,
        Some(&trim::TrimStart {
            x: x.to_vec(),
            jacobian: outcome.jacobian.clone(),
            axisymmetric: options.axisymmetric,
        }),
    )?;
    let mut stands = trimmed(again.outcome)?;
    stands.iterations += outcome.iterations;
    Ok((again.x, stands))
}

fn validate(spec: &CaseSpec) -> Result<(), CaseError> {
    let c = &spec.condition;
    let bad = |field: &'static str, message: String| Err(CaseError::Invalid { field, message });
    match c.speed {
        Speed::Knots(v) if !(v.is_finite() && (0.0..=250.0).contains(&v)) => {
            return bad("speed_kt", format!("{v} kt: must lie in [0, 250]"));
        }
        Speed::AdvanceRatio(m) if !(m.is_finite() && (0.0..=0.5).contains(&m)) => {
            return bad("mu", format!("{m}: must lie in [0, 0.5]"));
        }
        _ => {}
    }
    if let Some(w) = c.weight_n.filter(|w| !(w.is_finite() && *w > 0.0)) {
        return bad("weight", format!("{w} N: must be positive"));
    }
    if let Some(x) = c
        .ct_over_sigma
        .filter(|x| !(x.is_finite() && *x > 0.0 && *x <= 0.16))
    {
        return bad(
            "ct_over_sigma",
            format!("{x}: must lie in (0, 0.16] (rotor stall beyond)"),
        );
    }
    if !(c.density_kg_m3.is_finite() && c.density_kg_m3 > 0.1 && c.density_kg_m3 < 2.0) {
        return bad("density", format!("{} kg/m^3", c.density_kg_m3));
    }
    if let TrimMode::WindTunnel { shaft_rad } = c.trim
        && !(shaft_rad.is_finite() && shaft_rad.abs() <= 20f64.to_radians())
    {
        {
            return bad(
                "shaft_deg",
                format!("{}: must lie in [-20, 20]", shaft_rad.to_degrees()),
            );
        }
    }
    let nb = spec.rotor.num_blades();
    let o = &spec.options;
    if !o.periodic.n_azimuth.is_multiple_of(nb) || !o.periodic.n_azimuth.is_multiple_of(2) {
        return bad(
            "n_azimuth",
            format!(
                "{} must be an even multiple of the blade count {nb}",
                o.periodic.n_azimuth
            ),
        );
    }
    if o.modes == 0 || o.modes > 30 {
        return bad("modes", format!("{}: must lie in 1..=30", o.modes));
    }
    for (f, k) in &spec.faults {
        if *k < 1 || *k > nb {
            return Err(FaultError::NoSuchBlade {
                fault: f.to_string(),
                blade: *k,
                blades: nb,
            }
            .into());
        }
    }
    Ok(())
}
