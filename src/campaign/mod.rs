//! Campaigns: a file that enumerates rotor x flight condition x fault x severity x blade (and
//! dissimilarity draws), and the planner that expands it into cases with stable ids.
//!
//! Plan order (which fixes case indices, shards and file contents): for each dissimilarity
//! draw (or once, without), for each flight condition, the baseline first, then every
//! `[[fault]]` entry in file order (severities outer, blades inner), then every
//! `[[combined]]` entry. Case `i` of `n` belongs to shard `i mod shard_count`. Any case can be
//! built from its index alone ([`Campaign::case`]), so nothing needs the whole plan in memory.
//!
//! A case id is the FNV-1a 64 hash ([`crate::hash`]) of the canonical case: the rotor file's
//! text, the fuselage file's text, the condition, the model options, the seeded faults and the dissimilarity faults, as
//! one JSON document. The same case in another campaign, shard or run has the same id. The
//! condition id hashes the same document without the seeded faults, so a faulted case and its
//! baseline share it.
//!
//! The campaign hash folds every case id in plan order. It is computed once per process and
//! without building the cases: the document's constant parts, each condition's and each fault
//! set's are serialized once and a case id is FNV-1a over their concatenation (a few hundred
//! nanoseconds a case, so a 5-million-case plan costs about a second, not a minute). Loading a
//! campaign finds a case listed twice from its conditions, fault sets and draws, not by
//! building every case.
//!
//! Dissimilarity draw `d` is one rotor instance: small mass, pitch and tab differences on every
//! blade drawn from SplitMix64 seeded by the hash of (campaign seed, draw index), so that every
//! condition and fault of draw `d` flies the same rotor and the baseline of draw `d` is its
//! fault-free reference. Nothing depends on time, thread or shard.

pub mod file;

use std::path::PathBuf;

use serde_json::json;

use crate::aero::AeroKind;
use crate::aero::flap::{FlapHarmonic, FlapSchedule};
use crate::aero::inflow::InflowKind;
use crate::case::{CaseSpec, Condition, ModelOptions, Speed};
use crate::fault::Fault;
use crate::hash::{Fnv64, SplitMix64};
use crate::rotor::Rotor;
use crate::trim::TrimMode;
use crate::units::N_PER_LBF;

pub use file::{load, parse_str};

/// Which trim, as the command line (`--trim`) and campaign files (`trim = ...`) name it; the
/// wind-tunnel shaft angle is given beside it.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum TrimKind {
    // Free flight. (Plain comments: a doc comment here would change `--help`.)
    Propulsive,
    // CT/sigma and zero 1/rev flapping at a given shaft angle.
    Windtunnel,
}

impl TrimKind {
    /// The kind of a trim mode.
    pub fn of(mode: TrimMode) -> TrimKind {
        match mode {
            TrimMode::Propulsive => TrimKind::Propulsive,
            TrimMode::WindTunnel { .. } => TrimKind::Windtunnel,
        }
    }

    /// The trim mode, with the shaft angle (rad) for wind-tunnel trim.
    pub fn mode(self, shaft_rad: f64) -> TrimMode {
        match self {
            TrimKind::Propulsive => TrimMode::Propulsive,
            TrimKind::Windtunnel => TrimMode::WindTunnel { shaft_rad },
        }
    }

    /// Its name in files, tables and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TrimKind::Propulsive => "propulsive",
            TrimKind::Windtunnel => "windtunnel",
        }
    }
}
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
    /// The campaign's flap input (`[flap_inputs]`): one harmonic that replaces the same
    /// harmonic of the rotor's own flap schedule. None: the rotor's schedule as its file gives it.
    pub flap: Option<FlapInput>,
}

/// One point of a campaign's flap-input grid: `harmonic`/rev with cosine and sine amplitudes in
/// degrees as the file wrote them (the case id hashes these, not their radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlapInput {
    pub harmonic: u32,
    pub cos_deg: f64,
    pub sin_deg: f64,
}

impl FlapInput {
    /// The schedule harmonic.
    pub fn harmonic(&self) -> FlapHarmonic {
        FlapHarmonic {
            n: self.harmonic,
            cos_rad: self.cos_deg.to_radians(),
            sin_rad: self.sin_deg.to_radians(),
        }
    }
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
        TrimKind::of(self.trim).name()
    }
    pub fn shaft_deg(&self) -> Option<f64> {
        match self.trim {
            TrimMode::Propulsive => None,
            TrimMode::WindTunnel { shaft_rad } => Some(shaft_rad.to_degrees()),
        }
    }

    fn canonical(&self) -> serde_json::Value {
        let mut doc = json!({
            "speed_kt": self.speed_kt(),
            "mu": self.mu(),
            "weight_lb": self.weight_lb,
            "ct_over_sigma": self.ct_over_sigma,
            "density_kg_m3": self.density_kg_m3,
            "trim": self.trim_name(),
            "shaft_deg": self.shaft_deg(),
        });
        // Only when there is one, so that the ids of campaigns without flap inputs stay.
        if let Some(f) = self.flap {
            doc["flap"] = json!({
                "harmonic": f.harmonic,
                "cos_deg": f.cos_deg,
                "sin_deg": f.sin_deg,
            });
        }
        doc
    }
}

/// Model options chosen by a campaign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelChoice {
    pub aero: AeroKind,
    pub inflow: InflowKind,
    /// The free wake's options (`[model.wake]`; used by `inflow = "free-wake"` only).
    pub wake: crate::aero::free_wake::WakeOptions,
    pub modes: usize,
    pub azimuths: usize,
    pub hub_harmonics: usize,
    pub tip_harmonics: usize,
    /// Fixed-frame azimuth of the blade tracker, deg.
    pub tracker_azimuth_deg: f64,
    pub coupling: crate::case::Coupling,
    /// Whether the rotor's hub absorbers act (`[model] absorbers = false` runs it without them).
    pub absorbers: bool,
}

impl ModelChoice {
    pub fn aero_name(&self) -> &'static str {
        self.aero.name()
    }
    pub fn inflow_name(&self) -> &'static str {
        self.inflow.name()
    }
    /// The solver's options.
    pub fn options(&self) -> ModelOptions {
        let mut o = ModelOptions::for_aero(self.aero);
        o.inflow = self.inflow;
        o.wake = self.wake;
        o.modes = self.modes;
        o.periodic.n_azimuth = self.azimuths;
        o.hub_harmonics = self.hub_harmonics;
        o.tip_harmonics = self.tip_harmonics;
        o.tracker_azimuth_deg = self.tracker_azimuth_deg;
        o.coupling = self.coupling;
        o.absorbers = self.absorbers;
        o
    }
    fn canonical(&self) -> serde_json::Value {
        let mut doc = json!({
            "aero": self.aero_name(),
            "inflow": self.inflow_name(),
            "modes": self.modes,
            "azimuths": self.azimuths,
            "hub_harmonics": self.hub_harmonics,
            "tip_harmonics": self.tip_harmonics,
            "tracker_azimuth_deg": self.tracker_azimuth_deg,
        });
        // Only when two-way, so that the ids of one-way campaigns stay.
        if self.coupling != crate::case::Coupling::OneWay {
            doc["coupling"] = json!(self.coupling.name());
        }
        if !self.absorbers {
            doc["absorbers"] = json!(false);
        }
        // Only with the free wake, so that the ids of other campaigns stay.
        if self.inflow == InflowKind::FreeWake {
            doc["wake"] = json!(self.wake);
        }
        doc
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
    /// The `fuselage` entry ("none" without one).
    pub fuselage_spec: String,
    pub fuselage: Option<std::sync::Arc<crate::fuselage::Fuselage>>,
    /// Hash of the fuselage file's text (empty without one).
    pub fuselage_hash: String,
    pub conditions: Vec<ConditionPoint>,
    pub model: ModelChoice,
    pub faults: Vec<FaultSet>,
    pub dissimilarity: Option<Dissimilarity>,
    pub output: OutputOptions,
    /// The campaign hash, once computed ([`Campaign::hash`]).
    pub(crate) hash_cache: std::sync::OnceLock<String>,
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
        let mut rotor = campaign.rotor.clone();
        if let (Some(flap), Some(schedule)) = (rotor.flap.as_mut(), self.flap_schedule(campaign)) {
            flap.schedule = schedule;
        }
        CaseSpec {
            rotor,
            condition: self.condition.condition(),
            faults,
            options: campaign.model.options(),
            fuselage: campaign.fuselage.clone(),
        }
    }
    /// The flap schedule the case runs: the rotor's own with the campaign's flap input in place
    /// of the same harmonic (None for a rotor without a flap).
    pub fn flap_schedule(&self, campaign: &Campaign) -> Option<FlapSchedule> {
        let own = &campaign.rotor.flap.as_ref()?.schedule;
        Some(match self.condition.flap {
            Some(input) => own.driven(&[input.harmonic()]),
            None => own.clone(),
        })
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
        let mut out = Vec::with_capacity(self.case_count());
        self.for_each_case(|c| out.push(c));
        out
    }

    /// Calls `f` with every case in plan order, without holding them all.
    pub fn for_each_case(&self, mut f: impl FnMut(PlannedCase)) {
        let per_draw = self.conditions.len() * (1 + self.faults.len());
        let mut draw = None;
        let mut dissimilarity = Vec::new();
        for i in 0..self.case_count() {
            let d = self.dissimilarity.map(|_| i / per_draw);
            if d != draw || i == 0 {
                draw = d;
                dissimilarity = d.map_or_else(Vec::new, |d| self.draw_faults(d));
            }
            f(self.case_with(i, &dissimilarity));
        }
    }

    /// Case `index` of the plan (random access: a shard builds only its own cases).
    pub fn case(&self, index: usize) -> PlannedCase {
        let per_draw = self.conditions.len() * (1 + self.faults.len());
        let dissimilarity = self
            .dissimilarity
            .map_or_else(Vec::new, |_| self.draw_faults(index / per_draw));
        self.case_with(index, &dissimilarity)
    }

    /// Index of the baseline of case `index`: the case of its condition (and dissimilarity
    /// draw) without seeded faults.
    pub fn baseline_index(&self, index: usize) -> usize {
        index - index % (1 + self.faults.len())
    }

    /// The fault entry's name of case `index` (without building the case).
    pub fn fault_name_of(&self, index: usize) -> &str {
        match index % (1 + self.faults.len()) {
            0 => "baseline",
            k => &self.faults[k - 1].name,
        }
    }

    /// The canonical document of a case (its id hashes it); without `faults`, its condition's.
    fn id_document(
        &self,
        condition: serde_json::Value,
        dissimilarity: &str,
        faults: Option<&str>,
    ) -> serde_json::Value {
        let mut doc = json!({
            "rotor": self.rotor_hash,
            "fuselage": self.fuselage_hash,
            "condition": condition,
            "model": self.model.canonical(),
            "dissimilarity": dissimilarity,
        });
        if let Some(f) = faults {
            doc["faults"] = json!(f);
        }
        doc
    }

    fn case_with(&self, index: usize, dissimilarity: &[(Fault, usize)]) -> PlannedCase {
        let sets = 1 + self.faults.len();
        let per_draw = self.conditions.len() * sets;
        let draw = self.dissimilarity.map(|_| index / per_draw);
        let cond = &self.conditions[(index % per_draw) / sets];
        let faults = match index % sets {
            0 => Vec::new(),
            k => self.faults[k - 1].faults.clone(),
        };
        let dis = faults_text(dissimilarity);
        let base = self.id_document(cond.canonical(), &dis, None);
        let doc = self.id_document(cond.canonical(), &dis, Some(&faults_text(&faults)));
        PlannedCase {
            index,
            id: crate::hash::hex_of(&doc.to_string()),
            condition_id: crate::hash::hex_of(&base.to_string()),
            fault_name: self.fault_name_of(index).to_string(),
            draw,
            condition: cond.clone(),
            faults,
            dissimilarity: dissimilarity.to_vec(),
        }
    }

    /// Calls `f` with the FNV-1a hash of every case id's document in plan order, without
    /// building the cases: the same numbers as `u64::from_str_radix(&case.id, 16)`.
    pub fn for_each_case_hash(&self, mut f: impl FnMut(u64)) {
        // The serialized document with markers where the varying parts go.
        const C: &str = "\u{1}condition";
        const D: &str = "\u{1}dissimilarity";
        const F: &str = "\u{1}faults";
        let text = self.id_document(json!(C), D, Some(F)).to_string();
        enum Part {
            Fixed(String),
            Condition,
            Draw,
            Faults,
        }
        let markers = [C, D, F].map(|m| (serde_json::Value::from(m).to_string(), m));
        let mut parts = Vec::new();
        let mut rest = text.as_str();
        while let Some((at, len, m)) = markers
            .iter()
            .filter_map(|(q, m)| rest.find(q.as_str()).map(|at| (at, q.len(), *m)))
            .min_by_key(|x| x.0)
        {
            parts.push(Part::Fixed(rest[..at].to_string()));
            parts.push(match m {
                C => Part::Condition,
                D => Part::Draw,
                _ => Part::Faults,
            });
            rest = &rest[at + len..];
        }
        parts.push(Part::Fixed(rest.to_string()));
        let conditions: Vec<String> = self
            .conditions
            .iter()
            .map(|c| c.canonical().to_string())
            .collect();
        let sets: Vec<String> = std::iter::once(String::new())
            .chain(self.faults.iter().map(|s| faults_text(&s.faults)))
            .map(|t| serde_json::Value::from(t).to_string())
            .collect();
        let draws = self.dissimilarity.map_or(1, |d| d.draws);
        for d in 0..draws {
            let dis = self
                .dissimilarity
                .map_or_else(String::new, |_| faults_text(&self.draw_faults(d)));
            let dis = serde_json::Value::from(dis).to_string();
            for cond in &conditions {
                for set in &sets {
                    let mut h = Fnv64::new();
                    for p in &parts {
                        h.write(match p {
                            Part::Fixed(s) => s.as_bytes(),
                            Part::Condition => cond.as_bytes(),
                            Part::Draw => dis.as_bytes(),
                            Part::Faults => set.as_bytes(),
                        });
                    }
                    f(h.finish());
                }
            }
        }
    }

    /// Cases per fault entry name, in file order (the baseline first).
    pub fn cases_per_fault_name(&self) -> Vec<(String, usize)> {
        let reps = self.dissimilarity.map_or(1, |d| d.draws) * self.conditions.len();
        let mut v: Vec<(String, usize)> = vec![("baseline".into(), reps)];
        for set in &self.faults {
            match v.iter_mut().find(|(n, _)| *n == set.name) {
                Some(e) => e.1 += reps,
                None => v.push((set.name.clone(), reps)),
            }
        }
        v
    }

    /// The campaign hash: name, every case id in plan order and the output layout. Two runs
    /// with the same hash write the same files; comments and formatting do not change it.
    /// Computed once, then kept.
    pub fn hash(&self) -> String {
        self.hash_cache
            .get_or_init(|| {
                let mut h = Fnv64::new();
                h.field(&self.name)
                    .field(&self.output.cases_per_file.to_string())
                    .field(&self.output.histories.to_string());
                let mut hex = [0u8; 17];
                hex[16] = 0x1f;
                const DIGITS: &[u8; 16] = b"0123456789abcdef";
                self.for_each_case_hash(|id| {
                    for (i, b) in hex[..16].iter_mut().enumerate() {
                        *b = DIGITS[((id >> (60 - 4 * i)) & 0xf) as usize];
                    }
                    // The same bytes as `field(&case.id)`.
                    h.write(&hex);
                });
                h.hex()
            })
            .clone()
    }
}

/// The first case whose id an earlier case already has (the campaign lists one case twice),
/// with the earlier one: (earlier, later).
///
/// Two cases have the same id when their condition, draw and fault set serialize alike, so
/// this compares those (a few thousand strings) rather than every case; only when it finds a
/// repeat does it build cases, to name the first pair.
pub fn first_duplicate(campaign: &Campaign) -> Option<(PlannedCase, PlannedCase)> {
    use std::collections::HashMap;
    fn first_repeat<T: std::hash::Hash + Eq>(
        items: impl Iterator<Item = T>,
    ) -> Option<(usize, usize)> {
        let mut seen = HashMap::new();
        for (i, x) in items.enumerate() {
            if let Some(&j) = seen.get(&x) {
                return Some((j, i));
            }
            seen.insert(x, i);
        }
        None
    }
    let sets = 1 + campaign.faults.len();
    let per_draw = campaign.conditions.len() * sets;
    let cond = first_repeat(
        campaign
            .conditions
            .iter()
            .map(|c| c.canonical().to_string()),
    );
    let set = first_repeat(
        std::iter::once(String::new())
            .chain(campaign.faults.iter().map(|s| faults_text(&s.faults))),
    );
    let draw = campaign
        .dissimilarity
        .and_then(|d| first_repeat((0..d.draws).map(|k| faults_text(&campaign.draw_faults(k)))));
    // The earliest later case of each kind of repeat, with its twin.
    let mut pairs = Vec::new();
    if let Some((j, k)) = set {
        pairs.push((j, k));
    }
    if let Some((a, b)) = cond {
        pairs.push((a * sets, b * sets));
    }
    if let Some((a, b)) = draw {
        pairs.push((a * per_draw, b * per_draw));
    }
    let (j, k) = pairs.into_iter().min_by_key(|p| p.1)?;
    Some((campaign.case(j), campaign.case(k)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"name = "ids"
seed = 4
rotor = "sh60"
[conditions]
speed_kt = [0, 80]
weight_lb = [15000, 16000]
altitude_ft = [0, 2000]
[[fault]]
kind = "moisture"
severity = [1, 2]
blades = [1, 3]
[[fault]]
name = "link"
kind = "pitch_link"
unit = "deg"
severity = [-0.5]
[[combined]]
name = "two"
faults = [{ kind = "tab", severity = 0.01, unit = "in", blade = 2 }, { kind = "moisture", severity = 1, blade = 4 }]
[dissimilarity]
draws = 3
mass_sd_lb = 0.2
pitch_sd_deg = 0.05
"#;

    #[test]
    fn fast_case_hashes_are_the_case_ids() {
        let c = file::parse_str(std::path::Path::new("ids.toml"), TEXT).unwrap();
        let mut fast = Vec::new();
        c.for_each_case_hash(|h| fast.push(format!("{h:016x}")));
        let slow: Vec<String> = c.plan().into_iter().map(|p| p.id).collect();
        assert_eq!(fast.len(), c.case_count());
        assert_eq!(fast, slow);
        // The hash as the fold of the ids it always was.
        let mut h = Fnv64::new();
        h.field(&c.name)
            .field(&c.output.cases_per_file.to_string())
            .field(&c.output.histories.to_string());
        for id in &slow {
            h.field(id);
        }
        assert_eq!(c.hash(), h.hex());
    }

    #[test]
    fn duplicates_are_found_from_conditions_sets_and_draws() {
        let dup = |from: &str, to: &str| {
            let text = TEXT.replacen(from, to, 1);
            file::parse_str(std::path::Path::new("d.toml"), &text)
                .err()
                .map(|e| e.to_string())
        };
        assert!(dup("", "").is_none());
        let e = dup("weight_lb = [15000, 16000]", "weight_lb = [16000, 16000]").unwrap();
        assert!(e.contains("same case"), "{e}");
        let e = dup("blades = [1, 3]", "blades = [1, 1]").unwrap();
        assert!(e.contains("same case") && e.contains("\"moisture\""), "{e}");
    }
}
