//! Rows of the dataset's tables, made from a planned case and its outcome. Pure: no I/O.

use crate::campaign::{Campaign, PlannedCase};
use crate::case::{CaseError, CaseResult};
use crate::classify::quantity::{self, IN_PER_M, LB_PER_N, Quantity};
use crate::dynamics::DynamicsError;
use crate::fault::{Fault, KindSet, Station};
use crate::harmonics::Harmonic;

/// Status of a case in the `cases` table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Status {
    /// Trim and periodic response converged.
    Converged,
    /// An iteration stopped at its limit (trim or periodic response).
    NotConverged,
    /// The case could not be set up or solved (a singular system, invalid input).
    Failed,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::NotConverged => "not_converged",
            Status::Failed => "failed",
        }
    }
    pub fn of(e: &CaseError) -> Self {
        match e {
            CaseError::TrimNotConverged { .. }
            | CaseError::CouplingNotConverged { .. }
            | CaseError::WakeNotConverged { .. }
            | CaseError::Response(DynamicsError::NotConverged { .. }) => Status::NotConverged,
            _ => Status::Failed,
        }
    }
}

/// One seeded fault of a case (an item of `cases.faults` and `cases.dissimilarity`).
#[derive(Clone, Debug, PartialEq)]
pub struct SeededFault {
    /// Blade, 1-based.
    pub blade: u32,
    pub kind: String,
    pub severity: f64,
    /// Unit of `severity` (`%`, `lb`, ...).
    pub unit: &'static str,
    /// The radial station and its unit (`m` or `R`), when the fault names one.
    pub station: Option<(f64, &'static str)>,
}

impl SeededFault {
    pub fn of(f: &Fault, blade: usize) -> Self {
        SeededFault {
            blade: blade as u32,
            kind: f.kind.to_string(),
            severity: f.severity.value,
            unit: f.severity.unit.suffix(),
            station: f.station.map(|s| match s {
                Station::M(m) => (m, "m"),
                Station::R(r) => (r, "R"),
            }),
        }
    }
    /// The faults of a plan, in order.
    pub fn all(faults: &[(Fault, usize)]) -> Vec<Self> {
        faults.iter().map(|(f, k)| SeededFault::of(f, *k)).collect()
    }
}

/// One row of the `cases` table.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    pub case_id: String,
    pub case_index: u64,
    pub campaign: String,
    pub condition_id: String,
    pub fault_name: String,
    pub fault_kind: String,
    pub fault_blade: Option<u32>,
    pub severity: Option<f64>,
    pub severity_unit: Option<String>,
    pub fault_count: u32,
    /// Every seeded fault in order (`cases.faults`; their blades are `cases.fault_blades`).
    pub faults: Vec<SeededFault>,
    pub draw: Option<u32>,
    pub dissimilarity: Vec<SeededFault>,
    pub rotor: String,
    pub fuselage: String,
    pub tracker_azimuth_deg: f64,
    pub speed_kt: Option<f64>,
    pub mu_input: Option<f64>,
    pub weight_lb: Option<f64>,
    pub ct_over_sigma_target: Option<f64>,
    pub altitude_ft: Option<f64>,
    pub density_kg_m3: f64,
    pub trim_mode: String,
    pub shaft_deg: Option<f64>,
    pub flap_schedule: Option<String>,
    pub flap_harmonic: Option<u32>,
    pub flap_cos_deg: Option<f64>,
    pub flap_sin_deg: Option<f64>,
    pub aero: String,
    pub coupling: &'static str,
    pub absorber_sets: u32,
    pub inflow: String,
    pub modes: u32,
    pub status: Status,
    pub message: Option<String>,
    pub theta0_deg: Option<f64>,
    pub theta1c_deg: Option<f64>,
    pub theta1s_deg: Option<f64>,
    pub alpha_s_deg: Option<f64>,
    pub phi_s_deg: Option<f64>,
    pub mu: Option<f64>,
    pub lambda: Option<f64>,
    pub ct_over_sigma: Option<f64>,
    pub thrust_lb: Option<f64>,
    pub trim_iterations: Option<u32>,
    pub trim_residual: Option<f64>,
    pub response_iterations: Option<u32>,
    pub response_residual: Option<f64>,
    pub coupling_iterations: Option<u32>,
    pub coupling_residual: Option<f64>,
    pub wall_time_s: f64,
}

/// One row of the `harmonics` table.
#[derive(Clone, Debug, PartialEq)]
pub struct HarmonicRow {
    pub case_id: String,
    pub source: &'static str,
    /// A hub or tip component, or a station name.
    pub component: String,
    pub blade: Option<u32>,
    pub harmonic: u32,
    pub cos: f64,
    pub sin: f64,
    pub magnitude: f64,
    pub phase_deg: f64,
    pub unit: &'static str,
}

/// One row of the `histories` table.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryRow {
    pub case_id: String,
    pub source: String,
    pub component: String,
    pub blade: Option<u32>,
    /// The samples' azimuths, evenly spaced from 0.
    pub azimuth_deg: Vec<f64>,
    pub value: Vec<f64>,
    pub unit: String,
}

/// All rows of one case.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CaseRows {
    pub case: Vec<CaseRow>,
    pub harmonics: Vec<HarmonicRow>,
    pub histories: Vec<HistoryRow>,
}

/// The rows of one case from its plan and outcome.
pub fn case_rows(
    campaign: &Campaign,
    case: &PlannedCase,
    outcome: &Result<CaseResult, CaseError>,
    wall_time_s: f64,
) -> CaseRows {
    let cond = &case.condition;
    let single = (case.faults.len() == 1).then(|| case.faults[0]);
    // The weight the trim used: the rotor file's helicopter unless wind-tunnel CT/sigma.
    let weight_lb = cond
        .weight_lb
        .or(match (cond.ct_over_sigma, &campaign.rotor.helicopter) {
            (None, Some(h)) => Some(h.gross_weight_n * LB_PER_N),
            _ => None,
        });
    let first = case.faults.first().map(|x| x.0);
    let mut row = CaseRow {
        case_id: case.id.clone(),
        case_index: case.index as u64,
        campaign: campaign.name.clone(),
        condition_id: case.condition_id.clone(),
        fault_name: case.fault_name.clone(),
        fault_kind: KindSet::of(case.faults.iter().map(|(f, _)| f.kind)).to_string(),
        fault_blade: single.map(|(_, k)| k as u32),
        severity: first.map(|f| f.severity.value),
        severity_unit: first.map(|f| f.severity.unit.suffix().to_string()),
        fault_count: case.faults.len() as u32,
        faults: SeededFault::all(&case.faults),
        draw: case.draw.map(|d| d as u32),
        dissimilarity: SeededFault::all(&case.dissimilarity),
        rotor: campaign.rotor_spec.clone(),
        fuselage: campaign.fuselage_spec.clone(),
        tracker_azimuth_deg: campaign.model.tracker_azimuth_deg,
        // The speed the trim flew: given, or the advance ratio times the rotor's tip speed.
        speed_kt: cond.speed_kt().or_else(|| {
            cond.mu()
                .map(|mu| mu * campaign.rotor.tip_speed_m_s() / crate::units::M_PER_S_PER_KT)
        }),
        mu_input: cond.mu(),
        weight_lb,
        ct_over_sigma_target: cond.ct_over_sigma,
        altitude_ft: cond.altitude_ft,
        density_kg_m3: cond.density_kg_m3,
        trim_mode: cond.trim_name().into(),
        shaft_deg: cond.shaft_deg(),
        flap_schedule: case.flap_schedule(campaign).map(|s| s.to_string()),
        flap_harmonic: cond.flap.map(|f| f.harmonic),
        flap_cos_deg: cond.flap.map(|f| f.cos_deg),
        flap_sin_deg: cond.flap.map(|f| f.sin_deg),
        aero: campaign.model.aero_name().into(),
        inflow: campaign.model.inflow_name().into(),
        coupling: campaign.model.coupling.name(),
        absorber_sets: if campaign.model.absorbers {
            campaign.rotor.bifilars.len() as u32
        } else {
            0
        },
        modes: campaign.model.modes as u32,
        status: Status::Converged,
        message: None,
        theta0_deg: None,
        theta1c_deg: None,
        theta1s_deg: None,
        alpha_s_deg: None,
        phi_s_deg: None,
        mu: None,
        lambda: None,
        ct_over_sigma: None,
        thrust_lb: None,
        trim_iterations: None,
        trim_residual: None,
        response_iterations: None,
        response_residual: None,
        coupling_iterations: None,
        coupling_residual: None,
        wall_time_s,
    };
    let r = match outcome {
        Err(e) => {
            row.status = Status::of(e);
            row.message = Some(e.to_string());
            match e {
                CaseError::TrimNotConverged {
                    iterations,
                    residual,
                } => {
                    row.trim_iterations = Some(*iterations as u32);
                    row.trim_residual = Some(*residual);
                }
                CaseError::CouplingNotConverged {
                    iterations,
                    residual,
                } => {
                    row.coupling_iterations = Some(*iterations as u32);
                    row.coupling_residual = Some(*residual);
                }
                _ => {}
            }
            return CaseRows {
                case: vec![row],
                ..CaseRows::default()
            };
        }
        Ok(r) => r,
    };
    let t = &r.trim;
    row.theta0_deg = Some(t.theta0_deg);
    row.theta1c_deg = Some(t.theta1c_deg);
    row.theta1s_deg = Some(t.theta1s_deg);
    row.alpha_s_deg = Some(t.alpha_s_deg);
    row.phi_s_deg = Some(t.phi_s_deg);
    row.mu = Some(t.mu);
    row.lambda = Some(t.lambda);
    row.ct_over_sigma = Some(t.ct_over_sigma);
    row.thrust_lb = Some(t.thrust_n * LB_PER_N);
    row.trim_iterations = Some(r.convergence.trim_iterations as u32);
    row.trim_residual = Some(r.convergence.trim_residual);
    row.response_iterations = Some(r.convergence.response_iterations as u32);
    row.response_residual = Some(r.convergence.response_residual);
    row.coupling_iterations = Some(r.convergence.coupling_iterations as u32);
    row.coupling_residual = Some(r.convergence.coupling_residual);

    let mut harmonics = Vec::new();
    let mut push = |q: &Quantity, component: &str, blade: Option<u32>, hs: &[Harmonic]| {
        for h in hs {
            let s = h.scaled(q.scale);
            harmonics.push(HarmonicRow {
                case_id: case.id.clone(),
                source: q.source,
                component: component.to_string(),
                blade,
                harmonic: h.n as u32,
                cos: s.cos,
                sin: s.sin,
                magnitude: s.magnitude(),
                phase_deg: s.phase_deg(),
                unit: q.unit,
            });
        }
    };
    for (q, hs) in quantity::HUB.iter().zip(&r.hub) {
        push(q, q.name(), None, hs);
    }
    for (b, br) in r.blades.iter().enumerate() {
        let blade = Some(b as u32 + 1);
        for (q, hs) in quantity::TIP
            .iter()
            .zip([&br.tip_flap, &br.tip_lag, &br.tip_torsion])
        {
            push(q, q.name(), blade, hs);
        }
        let q = &quantity::PITCH_LINK;
        push(q, q.name(), blade, &br.pitch_link);
    }
    for st in &r.stations {
        push(
            &quantity::STATION_VELOCITY,
            &st.name,
            None,
            &st.velocity_m_s,
        );
        push(
            &quantity::STATION_ACCELERATION,
            &st.name,
            None,
            &st.acceleration_m_s2,
        );
    }
    // Track: the signed deviation at the tracker in `cos` (harmonic 0, a steady reading).
    for t in &r.track {
        for (q, v) in quantity::TRACK.iter().zip([t.flap_m, t.lag_m]) {
            let x = v * IN_PER_M;
            harmonics.push(HarmonicRow {
                case_id: case.id.clone(),
                source: q.source,
                component: q.name().to_string(),
                blade: Some(t.blade as u32),
                harmonic: 0,
                cos: x,
                sin: 0.0,
                magnitude: x.abs(),
                phase_deg: if x < 0.0 { 180.0 } else { 0.0 },
                unit: q.unit,
            });
        }
    }

    let mut histories = Vec::new();
    if campaign.output.histories {
        let mut push = |q: &Quantity, blade: Option<u32>, xs: &[f64]| {
            let n = xs.len();
            histories.push(HistoryRow {
                case_id: case.id.clone(),
                source: q.source.to_string(),
                component: q.name().to_string(),
                blade,
                azimuth_deg: (0..n).map(|i| 360.0 * i as f64 / n as f64).collect(),
                value: xs.iter().map(|x| x * q.scale).collect(),
                unit: q.unit.to_string(),
            });
        };
        for (q, xs) in quantity::HUB.iter().zip(&r.hub_history.loads) {
            push(q, None, xs);
        }
        for (b, br) in r.blades.iter().enumerate() {
            let blade = Some(b as u32 + 1);
            let h = &br.history;
            for (q, xs) in
                quantity::TIP
                    .iter()
                    .zip([&h.tip_flap_m, &h.tip_lag_m, &h.tip_torsion_rad])
            {
                push(q, blade, xs);
            }
        }
    }
    CaseRows {
        case: vec![row],
        harmonics,
        histories,
    }
}
