//! Campaigns: a file that enumerates rotor x flight condition x fault x severity x blade (and
//! dissimilarity draws), and the planner that expands it into cases with stable ids.
//!
//! Plan order (which fixes case indices, shards and file contents): for each dissimilarity
//! draw (or once, without), for each flight condition, the baseline first, then every
//! `[[fault]]` entry in file order (severities outer, blades inner), then every
//! `[[combined]]` entry. Case `i` of `n` belongs to shard `i mod shard_count`.
//!
//! A case id is the FNV-1a 64 hash ([`crate::hash`]) of the canonical case: the rotor file's
//! text, the condition, the model options, the seeded faults and the dissimilarity faults, as
//! one JSON document. The same case in another campaign, shard or run has the same id. The
//! condition id hashes the same document without the seeded faults, so a faulted case and its
//! baseline share it.
//!
//! Dissimilarity draw `d` is one rotor instance: small mass, pitch and tab differences on every
//! blade drawn from SplitMix64 seeded by the hash of (campaign seed, draw index), so that every
//! condition and fault of draw `d` flies the same rotor and the baseline of draw `d` is its
//! fault-free reference. Nothing depends on time, thread or shard.

pub mod file;

use std::path::PathBuf;

use serde_json::json;

use crate::aero::AeroKind;
use crate::aero::inflow::InflowKind;
use crate::case::{CaseSpec, Condition, ModelOptions, Speed};
use crate::fault::Fault;
use crate::hash::{Fnv64, SplitMix64};
use crate::rotor::Rotor;
use crate::trim::TrimMode;
use crate::units::N_PER_LBF;

pub use file::{load, parse_str};

/// One point of the flight-condition grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionPoint {
    pub speed: Speed,
    /// Gross weight, lb (None: the rotor file's helicopter).
    pub weight_lb: Option<f64>,
    /// Thrust target of wind-tunnel trim (None: from the weight).
    pub ct_over_sigma: Option<f64>,
    /// Pressure altitude when the density came from the ISA, ft.
    pub altitude_ft: Option<f64>,
    pub density_kg_m3: f64,
    pub trim: TrimMode,
}

impl ConditionPoint {
    /// The solver's condition.
    pub fn condition(&self) -> Condition {
        Condition {
            speed: self.speed,
            weight_n: self.weight_lb.map(|w| w * N_PER_LBF),
            ct_over_sigma: self.ct_over_sigma,
            density_kg_m3: self.density_kg_m3,
            trim: self.trim,
        }
    }

    pub fn speed_kt(&self) -> Option<f64> {
        match self.speed {
            Speed::Knots(v) => Some(v),
            Speed::AdvanceRatio(_) => None,
        }
    }
    pub fn mu(&self) -> Option<f64> {
        match self.speed {
            Speed::Knots(_) => None,
            Speed::AdvanceRatio(m) => Some(m),
        }
    }
    pub fn trim_name(&self) -> &'static str {
        match self.trim {
            TrimMode::Propulsive => "propulsive",
            TrimMode::WindTunnel { .. } => "windtunnel",
        }
    }
    pub fn shaft_deg(&self) -> Option<f64> {
        match self.trim {
            TrimMode::Propulsive => None,
            TrimMode::WindTunnel { shaft_rad } => Some(shaft_rad.to_degrees()),
        }
    }

    fn canonical(&self) -> serde_json::Value {
        json!({
            "speed_kt": self.speed_kt(),
            "mu": self.mu(),
            "weight_lb": self.weight_lb,
            "ct_over_sigma": self.ct_over_sigma,
            "density_kg_m3": self.density_kg_m3,
            "trim": self.trim_name(),
            "shaft_deg": self.shaft_deg(),
        })
    }
}

/// Model options chosen by a campaign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelChoice {
    pub aero: AeroKind,
    pub inflow: InflowKind,
    pub modes: usize,
    pub azimuths: usize,
    pub hub_harmonics: usize,
    pub tip_harmonics: usize,
}

impl ModelChoice {
    pub fn aero_name(&self) -> &'static str {
        match self.aero {
            AeroKind::QuasiSteady => "quasi-steady",
            AeroKind::Unsteady => "unsteady",
        }
    }
    pub fn inflow_name(&self) -> &'static str {
        match self.inflow {
            InflowKind::Uniform => "uniform",
            InflowKind::Linear => "linear",
        }
    }
    /// The solver's options.
    pub fn options(&self) -> ModelOptions {
        let mut o = ModelOptions::for_aero(self.aero);
        o.inflow = self.inflow;
        o.modes = self.modes;
        o.periodic.n_azimuth = self.azimuths;
        o.hub_harmonics = self.hub_harmonics;
        o.tip_harmonics = self.tip_harmonics;
        o
    }
    fn canonical(&self) -> serde_json::Value {
        json!({
            "aero": self.aero_name(),
            "inflow": self.inflow_name(),
            "modes": self.modes,
            "azimuths": self.azimuths,
            "hub_harmonics": self.hub_harmonics,
            "tip_harmonics": self.tip_harmonics,
        })
    }
}

/// The faults of one case (one fault on one blade, or a combination), with a label.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultSet {
    /// The `name` of the campaign entry (default: the fault kind).
    pub name: String,
    /// Faults with 1-based blades.
    pub faults: Vec<(Fault, usize)>,
}

/// Inherent blade-to-blade dissimilarity: standard deviations of normal draws per blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dissimilarity {
    pub draws: usize,
    /// Point mass at the balance station, lb.
    pub mass_sd_lb: f64,
    /// Pitch-link offset, deg.
    pub pitch_sd_deg: f64,
    /// Trim-tab bend, in.
    pub tab_sd_in: f64,
}

/// Output layout options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputOptions {
    /// Cases per Parquet file (the unit of resumption).
    pub cases_per_file: usize,
    /// Also write azimuth histories (hub loads and blade tips).
    pub histories: bool,
}

/// A validated campaign.
#[derive(Clone, Debug)]
pub struct Campaign {
    pub name: String,
    pub description: String,
    pub source: PathBuf,
    /// The file's text, stored in the dataset's metadata.
    pub text: String,
    pub seed: u64,
    /// The `rotor` entry as written (preset name or path).
    pub rotor_spec: String,
    /// Hash of the rotor file's text.
    pub rotor_hash: String,
    pub rotor: Rotor,
    pub conditions: Vec<ConditionPoint>,
    pub model: ModelChoice,
    pub faults: Vec<FaultSet>,
    pub dissimilarity: Option<Dissimilarity>,
    pub output: OutputOptions,
}

/// One planned case.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedCase {
    /// Position in the plan.
    pub index: usize,
    pub id: String,
    /// Shared by a faulted case and its baseline.
    pub condition_id: String,
    /// The fault entry's name, or "baseline".
    pub fault_name: String,
    pub draw: Option<usize>,
    pub condition: ConditionPoint,
    /// The seeded faults (empty for a baseline).
    pub faults: Vec<(Fault, usize)>,
    /// The draw's dissimilarity faults (empty without dissimilarity).
    pub dissimilarity: Vec<(Fault, usize)>,
}

impl PlannedCase {
    pub fn is_baseline(&self) -> bool {
        self.faults.is_empty()
    }
    /// The case for [`crate::case::run_case`]: dissimilarity first, then the seeded faults.
    pub fn spec(&self, campaign: &Campaign) -> CaseSpec {
        let mut faults = self.dissimilarity.clone();
        faults.extend(self.faults.iter().cloned());
        CaseSpec {
            rotor: campaign.rotor.clone(),
            condition: self.condition.condition(),
            faults,
            options: campaign.model.options(),
        }
    }
    /// The shard (0-based) of this case among `count`.
    pub fn shard(&self, count: usize) -> usize {
        self.index % count.max(1)
    }
}

/// Text of a fault list, "blade K: KIND:VALUE; ...", in order.
pub fn faults_text(faults: &[(Fault, usize)]) -> String {
    faults
        .iter()
        .map(|(f, k)| format!("blade {k}: {f}"))
        .collect::<Vec<_>>()
        .join("; ")
}

impl Campaign {
    /// Number of planned cases, without building them.
    pub fn case_count(&self) -> usize {
        let draws = self.dissimilarity.map_or(1, |d| d.draws);
        draws
            .saturating_mul(self.conditions.len())
            .saturating_mul(1 + self.faults.len())
    }

    /// The dissimilarity faults of draw `d`: mass, pitch and tab on every blade.
    pub fn draw_faults(&self, d: usize) -> Vec<(Fault, usize)> {
        let Some(dis) = self.dissimilarity else {
            return Vec::new();
        };
        let seed = Fnv64::new()
            .field("rotorfault dissimilarity")
            .field(&self.seed.to_string())
            .field(&d.to_string())
            .finish();
        let mut rng = SplitMix64::new(seed);
        let mut out = Vec::new();
        // Rounded so that the fault text (and so the case id) is short and exact.
        let round = |x: f64, q: f64| (x / q).round() * q;
        for k in 1..=self.rotor.num_blades() {
            let m = round(dis.mass_sd_lb * rng.normal(), 1e-4);
            let p = round(dis.pitch_sd_deg * rng.normal(), 1e-5);
            let t = round(dis.tab_sd_in * rng.normal(), 1e-6);
            for (sd, text) in [
                (dis.mass_sd_lb, format!("mass_imbalance:{m}lb")),
                (dis.pitch_sd_deg, format!("pitch_link:{p}deg")),
                (dis.tab_sd_in, format!("tab:{t}in")),
            ] {
                if sd > 0.0 {
                    // The draws are far inside every range (sd limits in the file checks).
                    if let Ok(f) = text.parse::<Fault>() {
                        out.push((f, k));
                    }
                }
            }
        }
        out
    }

    /// Every case of the campaign, in plan order.
    pub fn plan(&self) -> Vec<PlannedCase> {
        let draws: Vec<Option<usize>> = match self.dissimilarity {
            None => vec![None],
            Some(d) => (0..d.draws).map(Some).collect(),
        };
        let baseline = FaultSet {
            name: "baseline".into(),
            faults: Vec::new(),
        };
        let mut out = Vec::with_capacity(self.case_count());
        for draw in draws {
            let dissimilarity = draw.map_or_else(Vec::new, |d| self.draw_faults(d));
            for cond in &self.conditions {
                let base = json!({
                    "rotor": self.rotor_hash,
                    "condition": cond.canonical(),
                    "model": self.model.canonical(),
                    "dissimilarity": faults_text(&dissimilarity),
                });
                let condition_id = crate::hash::hex_of(&base.to_string());
                for set in std::iter::once(&baseline).chain(&self.faults) {
                    let mut doc = base.clone();
                    doc["faults"] = json!(faults_text(&set.faults));
                    out.push(PlannedCase {
                        index: out.len(),
                        id: crate::hash::hex_of(&doc.to_string()),
                        condition_id: condition_id.clone(),
                        fault_name: set.name.clone(),
                        draw,
                        condition: cond.clone(),
                        faults: set.faults.clone(),
                        dissimilarity: dissimilarity.clone(),
                    });
                }
            }
        }
        out
    }

    /// The campaign hash: name, every case id in plan order and the output layout. Two runs
    /// with the same hash write the same files; comments and formatting do not change it.
    pub fn hash(&self, plan: &[PlannedCase]) -> String {
        let mut h = Fnv64::new();
        h.field(&self.name)
            .field(&self.output.cases_per_file.to_string())
            .field(&self.output.histories.to_string());
        for c in plan {
            h.field(&c.id);
        }
        h.hex()
    }
}

/// Two planned cases with the same id: the campaign lists one case twice.
pub fn first_duplicate(plan: &[PlannedCase]) -> Option<(&PlannedCase, &PlannedCase)> {
    let mut seen = std::collections::HashMap::with_capacity(plan.len());
    for c in plan {
        if let Some(&j) = seen.get(c.id.as_str()) {
            return Some((&plan[j], c));
        }
        seen.insert(c.id.as_str(), c.index);
    }
    None
}
