//! The campaign file: raw TOML structs (unknown keys are errors) and their validation into a
//! [`Campaign`], with file, line and key in every error.
//!
//! The format is documented by `schemas/campaign.schema.json` and `campaigns/README.md`; a test
//! checks that the structs here and the schema know the same keys.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{
    Campaign, ConditionPoint, Dissimilarity, FaultSet, FlapInput, ModelChoice, OutputOptions,
};
use crate::aero::AeroKind;
use crate::aero::inflow::InflowKind;
use crate::case::Speed;
use crate::fault::{Fault, FaultKind};
use crate::input::{Checker, InputError, KeyPath, TomlSource, read_text};
use crate::rotor::presets;
use crate::trim::TrimMode;

use super::TrimKind;
use crate::units::{M_PER_FT, isa_density_kg_m3};

/// The raw file structs, public so that tests can compare their keys with the JSON Schema.
pub mod raw {
    use super::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Campaign {
        pub name: Option<String>,
        pub description: Option<String>,
        pub seed: Option<u64>,
        pub rotor: String,
        pub fuselage: Option<String>,
        pub conditions: Conditions,
        #[serde(default)]
        pub model: Model,
        #[serde(default)]
        pub fault: Vec<FaultGrid>,
        #[serde(default)]
        pub combined: Vec<Combined>,
        pub dissimilarity: Option<Dissimilarity>,
        pub flap_inputs: Option<FlapInputs>,
        #[serde(default)]
        pub output: Output,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct FlapInputs {
        pub harmonic: Vec<u32>,
        pub cos_deg: Option<Vec<f64>>,
        pub cos_deg_range: Option<Range>,
        pub sin_deg: Option<Vec<f64>>,
        pub sin_deg_range: Option<Range>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Range {
        pub start: f64,
        pub stop: f64,
        pub count: usize,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Conditions {
        pub speed_kt: Option<Vec<f64>>,
        pub speed_kt_range: Option<Range>,
        pub mu: Option<Vec<f64>>,
        pub mu_range: Option<Range>,
        pub weight_lb: Option<Vec<f64>>,
        pub ct_over_sigma: Option<Vec<f64>>,
        pub altitude_ft: Option<Vec<f64>>,
        pub density_kg_m3: Option<Vec<f64>>,
        pub trim: Option<super::TrimKind>,
        pub shaft_deg: Option<Vec<f64>>,
    }

    #[derive(Debug, Default, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Model {
        pub aero: Option<super::AeroKind>,
        pub inflow: Option<super::InflowKind>,
        pub modes: Option<usize>,
        pub azimuths: Option<usize>,
        pub hub_harmonics: Option<usize>,
        pub tip_harmonics: Option<usize>,
        pub tracker_azimuth_deg: Option<f64>,
        pub coupling: Option<String>,
        pub absorbers: Option<bool>,
        pub wake: Option<crate::aero::free_wake::WakeOptions>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct FaultGrid {
        pub name: Option<String>,
        pub kind: String,
        pub unit: Option<String>,
        pub severity: Option<Vec<f64>>,
        pub severity_range: Option<Range>,
        pub blades: Option<Vec<usize>>,
        pub station: Option<String>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Combined {
        pub name: String,
        pub faults: Vec<Component>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Component {
        pub kind: String,
        pub severity: f64,
        pub unit: Option<String>,
        pub blade: usize,
        pub station: Option<String>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Dissimilarity {
        pub draws: usize,
        pub mass_sd_lb: Option<f64>,
        pub pitch_sd_deg: Option<f64>,
        pub tab_sd_in: Option<f64>,
    }

    #[derive(Debug, Default, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Output {
        pub cases_per_file: Option<usize>,
        pub histories: Option<bool>,
    }
}

/// Most cases a campaign may plan (a guard against a typo in a range count).
pub const MAX_CASES: usize = 5_000_000;
/// Default number of cases per Parquet file.
pub const DEFAULT_CASES_PER_FILE: usize = 64;

/// Reads and validates a campaign file.
pub fn load(path: &Path) -> Result<Campaign, InputError> {
    let src = TomlSource::read(path)?;
    parse(src)
}

/// Validates a campaign from its text (`file` names it in errors and anchors a relative rotor
/// file path).
pub fn parse_str(file: &Path, text: &str) -> Result<Campaign, InputError> {
    parse(TomlSource::from_text(file, text.to_string()))
}

fn parse(src: TomlSource) -> Result<Campaign, InputError> {
    let raw: raw::Campaign = src.deserialize()?;
    let c = Checker { src: &src };
    let root = KeyPath::root();

    let name = match &raw.name {
        Some(n) => n.clone(),
        // The file's stem names a campaign without `name`; standard input has none.
        None if src.file == Path::new(crate::input::STDIN) => {
            return Err(src.error(
                &root.key("name"),
                "a campaign on standard input needs a `name` (it names the run's directory)",
            ));
        }
        None => src
            .file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "campaign".into()),
    };
    if name.is_empty()
        || !name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '_' | '-' | '.'))
        || name.starts_with('.')
    {
        return Err(src.error(
            &root.key("name"),
            format!(
                "{name:?}: use letters, digits, '_', '-' and '.' (it names the output directory)"
            ),
        ));
    }

    // Rotor: a preset, or a file relative to the campaign file.
    let (rotor, rotor_text) = match presets::text(&raw.rotor) {
        Some(t) => {
            let r = presets::load_spec(&raw.rotor)
                .map_err(|e| src.error(&root.key("rotor"), e.to_string()))?;
            (r, t.to_string())
        }
        None => {
            let p = resolve(&src.file, &raw.rotor);
            let text = read_text(&p, crate::input::FileKind::Toml).map_err(|e| {
                src.error(
                    &root.key("rotor"),
                    format!(
                        "{:?} is neither a preset ({}) nor a readable rotor file: {e}",
                        raw.rotor,
                        presets::NAMES.join(", ")
                    ),
                )
            })?;
            let r = crate::rotor::file::parse_str(&p, &text)
                .map_err(|e| src.error(&root.key("rotor"), e.to_string()))?;
            (r, text)
        }
    };
    let nb = rotor.num_blades();

    // Fuselage: a shipped model, a file relative to the campaign, "none", or the rotor
    // preset's own (sh60) when not given.
    let fuselage_spec = match &raw.fuselage {
        Some(f) => Some(f.clone()),
        None => crate::fuselage::presets::default_for_rotor(&raw.rotor).map(String::from),
    }
    .filter(|f| f != "none");
    let (fuselage, fuselage_hash) = match &fuselage_spec {
        None => (None, String::new()),
        Some(f) => {
            let fp = root.key("fuselage");
            let (text, path) = match crate::fuselage::presets::text(f) {
                Some(t) => (t.to_string(), None),
                None => {
                    let p = resolve(&src.file, f);
                    let t = read_text(&p, crate::input::FileKind::Toml).map_err(|e| {
                        src.error(
                            &fp,
                            format!(
                                "{f:?} is neither a shipped fuselage ({}), \"none\", nor a readable fuselage file: {e}",
                                crate::fuselage::presets::NAMES.join(", ")
                            ),
                        )
                    })?;
                    (t, Some(p))
                }
            };
            let model = match &path {
                None => crate::fuselage::presets::load_spec(f),
                Some(p) => crate::fuselage::file::parse_str(p, &text),
            }
            .map_err(|e| src.error(&fp, e.to_string()))?;
            (Some(std::sync::Arc::new(model)), crate::hash::hex_of(&text))
        }
    };

    let mut conditions = conditions(&src, &c, &raw.conditions)?;
    if let Some(fi) = &raw.flap_inputs {
        if rotor.flap.is_none() {
            return Err(src.error(
                &root.key("flap_inputs"),
                format!(
                    "the rotor {:?} has no trailing-edge flap (a rotor file's [flap]; the presets s76-flap and s76-flap-soft have one)",
                    raw.rotor
                ),
            ));
        }
        let inputs = flap_inputs(&src, &c, fi)?;
        conditions = conditions
            .into_iter()
            .flat_map(|cond| {
                inputs.iter().map(move |&f| ConditionPoint {
                    flap: Some(f),
                    ..cond.clone()
                })
            })
            .collect();
    }
    let has_flap = rotor.flap.is_some();
    let model = model(&src, &c, &raw.model)?;
    if model.coupling == crate::case::Coupling::TwoWay && fuselage.is_none() {
        return Err(src.error(
            &root.key("model").key("coupling"),
            "\"two-way\" couples the rotor to an airframe: give a fuselage (a shipped one or a fuselage file)",
        ));
    }

    let mut faults = Vec::new();
    for (i, g) in raw.fault.iter().enumerate() {
        faults.extend(fault_grid(
            &src,
            &c,
            &root.key("fault").index(i),
            g,
            nb,
            has_flap,
        )?);
    }
    for (i, g) in raw.combined.iter().enumerate() {
        let p = root.key("combined").index(i);
        if g.faults.is_empty() {
            return Err(src.error(
                &p.key("faults"),
                "a combined fault needs at least one fault",
            ));
        }
        let mut set = Vec::new();
        for (j, f) in g.faults.iter().enumerate() {
            let fp = p.key("faults").index(j);
            let fault = fault_of(
                &src,
                &fp,
                &fp.key("severity"),
                &f.kind,
                f.severity,
                f.unit.as_deref(),
                f.station.as_deref(),
                has_flap,
            )?;
            blade_in_range(&src, &fp.key("blade"), f.blade, nb)?;
            set.push((fault, f.blade));
        }
        check_name(&src, &p.key("name"), &g.name)?;
        faults.push(FaultSet {
            name: g.name.clone(),
            faults: set,
        });
    }

    let dissimilarity = match &raw.dissimilarity {
        None => None,
        Some(d) => {
            let p = root.key("dissimilarity");
            if d.draws == 0 || d.draws > 10_000 {
                return Err(src.error(
                    &p.key("draws"),
                    format!("must lie in 1..=10000, got {}", d.draws),
                ));
            }
            let sd = |key: &str, v: Option<f64>, max: f64| -> Result<f64, InputError> {
                let v = v.unwrap_or(0.0);
                c.in_range(&p.key(key), v, 0.0, max)
            };
            let dis = Dissimilarity {
                draws: d.draws,
                mass_sd_lb: sd("mass_sd_lb", d.mass_sd_lb, 5.0)?,
                pitch_sd_deg: sd("pitch_sd_deg", d.pitch_sd_deg, 0.5)?,
                tab_sd_in: sd("tab_sd_in", d.tab_sd_in, 0.02)?,
            };
            if dis.mass_sd_lb == 0.0 && dis.pitch_sd_deg == 0.0 && dis.tab_sd_in == 0.0 {
                return Err(src.error(
                    &p,
                    "give at least one of mass_sd_lb, pitch_sd_deg, tab_sd_in (all are zero)",
                ));
            }
            Some(dis)
        }
    };

    let output = OutputOptions {
        cases_per_file: match raw.output.cases_per_file {
            None => DEFAULT_CASES_PER_FILE,
            Some(n) if (1..=100_000).contains(&n) => n,
            Some(n) => {
                return Err(src.error(
                    &root.key("output").key("cases_per_file"),
                    format!("must lie in 1..=100000, got {n}"),
                ));
            }
        },
        histories: raw.output.histories.unwrap_or(false),
    };

    let campaign = Campaign {
        name,
        description: raw.description.clone().unwrap_or_default(),
        source: src.file.clone(),
        text: src.text.clone(),
        seed: raw.seed.unwrap_or(0),
        rotor_spec: raw.rotor.clone(),
        // The rotor file and the airfoil tables it names (a table file edited in place is
        // another rotor).
        rotor_hash: crate::hash::hex_of(&rotor.airfoils.iter().fold(
            rotor_text.clone(),
            |mut t, a| {
                if let Some(tab) = &a.table {
                    t.push_str(&tab.to_c81_string());
                }
                t
            },
        )),
        rotor,
        fuselage_spec: fuselage_spec.unwrap_or_else(|| "none".into()),
        fuselage,
        fuselage_hash,
        conditions,
        model,
        faults,
        dissimilarity,
        output,
        hash_cache: Default::default(),
    };
    let n = campaign.case_count();
    if n > MAX_CASES {
        return Err(src.error(
            &root,
            format!("the campaign plans {n} cases, more than the limit of {MAX_CASES}"),
        ));
    }
    if let Some((a, b)) = super::first_duplicate(&campaign) {
        let key = if raw.combined.iter().any(|c| c.name == b.fault_name) {
            "combined"
        } else {
            "fault"
        };
        return Err(src.error(
            &root.key(key),
            format!(
                "{:?} ({}) and {:?} ({}) are the same case: list each fault, severity and blade once",
                a.fault_name,
                super::faults_text(&a.faults),
                b.fault_name,
                super::faults_text(&b.faults)
            ),
        ));
    }
    Ok(campaign)
}

/// A path relative to the directory of `file`.
fn resolve(file: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    file.parent().map_or_else(|| p.to_path_buf(), |d| d.join(p))
}

fn check_name(src: &TomlSource, path: &KeyPath, name: &str) -> Result<(), InputError> {
    if name.is_empty()
        || name == "baseline"
        || name.contains(['\n', '"'])
        || name.chars().any(char::is_control)
    {
        return Err(src.error(
            path,
            format!("{name:?}: a fault name must be non-empty, one line without control characters, and not \"baseline\""),
        ));
    }
    Ok(())
}

fn blade_in_range(
    src: &TomlSource,
    path: &KeyPath,
    blade: usize,
    nb: usize,
) -> Result<(), InputError> {
    if blade < 1 || blade > nb {
        return Err(src.error(
            path,
            format!("blade {blade} does not exist: the rotor has blades 1..={nb}"),
        ));
    }
    Ok(())
}

/// Values of a list or a `{start, stop, count}` range (one of the two, non-empty).
fn grid(
    src: &TomlSource,
    c: &Checker,
    list_path: &KeyPath,
    list: Option<&Vec<f64>>,
    range_path: &KeyPath,
    range: Option<&raw::Range>,
) -> Result<Option<Vec<f64>>, InputError> {
    match (list, range) {
        (Some(_), Some(_)) => Err(src.error(
            range_path,
            format!("give either {list_path} or {range_path}, not both"),
        )),
        (Some(v), None) => {
            if v.is_empty() {
                return Err(src.error(list_path, "empty grid: give at least one value"));
            }
            for (i, &x) in v.iter().enumerate() {
                c.finite(&list_path.index(i), x)?;
            }
            Ok(Some(v.clone()))
        }
        (None, Some(r)) => {
            c.finite(&range_path.key("start"), r.start)?;
            c.finite(&range_path.key("stop"), r.stop)?;
            match r.count {
                0 => Err(src.error(
                    &range_path.key("count"),
                    "empty grid: count must be at least 1",
                )),
                1 if r.start != r.stop => Err(src.error(
                    &range_path.key("count"),
                    "count = 1 needs start = stop (a one-point grid)",
                )),
                1 => Ok(Some(vec![r.start])),
                n if n > 100_000 => Err(src.error(
                    &range_path.key("count"),
                    format!("count {n} is more than 100000 points"),
                )),
                n => Ok(Some(
                    (0..n)
                        .map(|i| {
                            // Endpoints exact, interior points rounded to 12 significant digits
                            // so that a grid written as a range equals the same grid written as
                            // a list.
                            let x = r.start + (r.stop - r.start) * i as f64 / (n - 1) as f64;
                            crate::units::round_significant(x, 12)
                        })
                        .collect(),
                )),
            }
        }
        (None, None) => Ok(None),
    }
}

fn conditions(
    src: &TomlSource,
    c: &Checker,
    raw: &raw::Conditions,
) -> Result<Vec<ConditionPoint>, InputError> {
    let p = KeyPath::root().key("conditions");
    let kt = grid(
        src,
        c,
        &p.key("speed_kt"),
        raw.speed_kt.as_ref(),
        &p.key("speed_kt_range"),
        raw.speed_kt_range.as_ref(),
    )?;
    let mu = grid(
        src,
        c,
        &p.key("mu"),
        raw.mu.as_ref(),
        &p.key("mu_range"),
        raw.mu_range.as_ref(),
    )?;
    let speeds: Vec<Speed> = match (kt, mu) {
        (Some(_), Some(_)) => {
            return Err(src.error(
                &p.key("mu"),
                "give speeds either in knots (speed_kt) or as advance ratios (mu), not both",
            ));
        }
        (Some(v), None) => {
            for (i, &x) in v.iter().enumerate() {
                c.in_range(&p.key("speed_kt").index(i), x, 0.0, 250.0)?;
            }
            v.into_iter().map(Speed::Knots).collect()
        }
        (None, Some(v)) => {
            for (i, &x) in v.iter().enumerate() {
                c.in_range(&p.key("mu").index(i), x, 0.0, 0.6)?;
            }
            v.into_iter().map(Speed::AdvanceRatio).collect()
        }
        (None, None) => {
            return Err(src.error(
                &p,
                "give the flight speeds: speed_kt, speed_kt_range, mu or mu_range",
            ));
        }
    };
    let list = |key: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>, InputError> {
        grid(src, c, &p.key(key), v.as_ref(), &p.key(key), None)
    };
    let weights = list("weight_lb", &raw.weight_lb)?;
    if let Some(w) = &weights {
        for (i, &x) in w.iter().enumerate() {
            c.positive(&p.key("weight_lb").index(i), x)?;
        }
    }
    let cts = list("ct_over_sigma", &raw.ct_over_sigma)?;
    if let Some(v) = &cts {
        for (i, &x) in v.iter().enumerate() {
            c.in_range(&p.key("ct_over_sigma").index(i), x, 1e-4, 0.16)?;
        }
    }
    let altitudes = list("altitude_ft", &raw.altitude_ft)?;
    let densities = list("density_kg_m3", &raw.density_kg_m3)?;
    let air: Vec<(Option<f64>, f64)> = match (altitudes, densities) {
        (Some(_), Some(_)) => {
            return Err(src.error(
                &p.key("density_kg_m3"),
                "give either altitude_ft or density_kg_m3, not both",
            ));
        }
        (Some(h), None) => {
            let mut v = Vec::new();
            for (i, &ft) in h.iter().enumerate() {
                let rho = isa_density_kg_m3(ft * M_PER_FT).ok_or_else(|| {
                    src.error(
                        &p.key("altitude_ft").index(i),
                        format!("{ft} ft is outside the ISA troposphere (-2000 to 36089 ft)"),
                    )
                })?;
                v.push((Some(ft), rho));
            }
            v
        }
        (None, Some(d)) => {
            for (i, &x) in d.iter().enumerate() {
                c.in_range(&p.key("density_kg_m3").index(i), x, 0.3, 1.5)?;
            }
            d.into_iter().map(|rho| (None, rho)).collect()
        }
        (None, None) => vec![(None, crate::units::RHO_SEA_LEVEL_KG_PER_M3)],
    };
    let trim = raw.trim.unwrap_or(TrimKind::Propulsive);
    let shafts = list("shaft_deg", &raw.shaft_deg)?;
    let shafts: Vec<Option<f64>> = match (trim, shafts) {
        (TrimKind::Propulsive, Some(_)) => {
            return Err(src.error(
                &p.key("shaft_deg"),
                "propulsive trim finds the shaft angle itself; shaft_deg is for trim = \"windtunnel\"",
            ));
        }
        (TrimKind::Propulsive, None) => vec![None],
        (TrimKind::Windtunnel, None) => vec![Some(0.0)],
        (TrimKind::Windtunnel, Some(v)) => {
            for (i, &x) in v.iter().enumerate() {
                c.in_range(&p.key("shaft_deg").index(i), x, -20.0, 20.0)?;
            }
            v.into_iter().map(Some).collect()
        }
    };
    if trim == TrimKind::Propulsive && cts.is_some() {
        return Err(src.error(
            &p.key("ct_over_sigma"),
            "propulsive trim takes its thrust from the weight; ct_over_sigma is for trim = \"windtunnel\"",
        ));
    }
    let weights: Vec<Option<f64>> =
        weights.map_or(vec![None], |v| v.into_iter().map(Some).collect());
    let cts: Vec<Option<f64>> = cts.map_or(vec![None], |v| v.into_iter().map(Some).collect());

    let mut out = Vec::new();
    for &speed in &speeds {
        for &weight_lb in &weights {
            for &ct in &cts {
                for &(altitude_ft, density) in &air {
                    for &shaft in &shafts {
                        out.push(ConditionPoint {
                            speed,
                            weight_lb,
                            ct_over_sigma: ct,
                            altitude_ft,
                            density_kg_m3: density,
                            trim: match shaft {
                                Some(deg) => TrimMode::WindTunnel {
                                    shaft_rad: deg.to_radians(),
                                },
                                None => TrimMode::Propulsive,
                            },
                            flap: None,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

fn model(src: &TomlSource, _c: &Checker, raw: &raw::Model) -> Result<ModelChoice, InputError> {
    let p = KeyPath::root().key("model");
    // Unstated: the most faithful model (README "Model defaults").
    let aero = raw.aero.unwrap_or(AeroKind::DynamicStall);
    let inflow = raw.inflow.unwrap_or(InflowKind::Linear);
    let in_range = |key: &str, v: Option<usize>, lo: usize, hi: usize, default: usize| {
        let v = v.unwrap_or(default);
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(src.error(&p.key(key), format!("must lie in {lo}..={hi}, got {v}")))
        }
    };
    let defaults = crate::case::ModelOptions::for_aero(aero);
    let modes = in_range("modes", raw.modes, 2, 20, defaults.modes)?;
    let azimuths = in_range(
        "azimuths",
        raw.azimuths,
        8,
        720,
        defaults.periodic.n_azimuth,
    )?;
    let hub_harmonics = in_range(
        "hub_harmonics",
        raw.hub_harmonics,
        1,
        20,
        defaults.hub_harmonics,
    )?;
    let tip_harmonics = in_range(
        "tip_harmonics",
        raw.tip_harmonics,
        1,
        20,
        defaults.tip_harmonics,
    )?;
    let tracker_azimuth_deg = match raw.tracker_azimuth_deg {
        None => defaults.tracker_azimuth_deg,
        Some(v) if v.is_finite() && (0.0..360.0).contains(&v) => v,
        Some(v) => {
            return Err(src.error(
                &p.key("tracker_azimuth_deg"),
                format!("must lie in [0, 360), got {v}"),
            ));
        }
    };
    let coupling = match raw.coupling.as_deref() {
        None => crate::case::Coupling::OneWay,
        Some(name) => crate::case::Coupling::from_name(name).ok_or_else(|| {
            src.error(
                &p.key("coupling"),
                format!("{name:?}: must be \"one-way\" or \"two-way\""),
            )
        })?,
    };
    if 2 * hub_harmonics.max(tip_harmonics) >= azimuths {
        return Err(src.error(
            &p.key("azimuths"),
            format!(
                "{azimuths} azimuths resolve harmonics below {}/rev only (Nyquist): raise azimuths or lower the harmonics",
                azimuths / 2
            ),
        ));
    }
    let wake = match (raw.wake, inflow) {
        (None, _) => crate::aero::free_wake::WakeOptions::default(),
        (Some(w), InflowKind::FreeWake) => {
            w.check().map_err(|m| src.error(&p.key("wake"), m))?;
            w
        }
        (Some(_), _) => {
            return Err(src.error(
                &p.key("wake"),
                format!(
                    "the wake's options need inflow = \"free-wake\" (this campaign's: {:?})",
                    inflow.name()
                ),
            ));
        }
    };
    Ok(ModelChoice {
        aero,
        inflow,
        wake,
        modes,
        azimuths,
        hub_harmonics,
        tip_harmonics,
        tracker_azimuth_deg,
        coupling,
        absorbers: raw.absorbers.unwrap_or(true),
    })
}

/// A fault from its parts, checked by the fault parser (kind, unit, range, station) and
/// against the rotor (a flap fault needs a flap).
#[allow(clippy::too_many_arguments)]
fn fault_of(
    src: &TomlSource,
    path: &KeyPath,
    severity_path: &KeyPath,
    kind: &str,
    value: f64,
    unit: Option<&str>,
    station: Option<&str>,
    has_flap: bool,
) -> Result<Fault, InputError> {
    let k = FaultKind::from_id(kind).ok_or_else(|| {
        src.error(
            &path.key("kind"),
            format!(
                "unknown fault kind {kind:?}; known kinds: {}",
                FaultKind::ALL.map(|k| k.id()).join(", ")
            ),
        )
    })?;
    if let Some(u) = unit {
        let allowed = k.units();
        if !allowed.iter().any(|a| a.suffix() == u) {
            return Err(src.error(
                &path.key("unit"),
                format!(
                    "{k} takes {}, not {u:?}",
                    allowed
                        .iter()
                        .map(|a| format!("{:?}", a.suffix()))
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
            ));
        }
    }
    let text = format!(
        "{kind}:{value}{}{}",
        unit.unwrap_or(""),
        station.map(|s| format!("@{s}")).unwrap_or_default()
    );
    let fault = text.parse::<Fault>().map_err(|e| {
        let at = match (&e, station) {
            (crate::fault::FaultError::OutOfRange { .. }, _) | (_, None) => severity_path.clone(),
            (_, Some(_)) => path.key("station"),
        };
        src.error(&at, e.to_string())
    })?;
    if fault.is_flap() && !has_flap {
        let e = crate::fault::FaultError::NoFlap {
            fault: fault.to_string(),
        };
        return Err(src.error(&path.key("kind"), e.to_string()));
    }
    Ok(fault)
}

/// The flap-input grid: every harmonic's cosine x sine grid, harmonics outer, sine inner.
fn flap_inputs(
    src: &TomlSource,
    c: &Checker,
    raw: &raw::FlapInputs,
) -> Result<Vec<FlapInput>, InputError> {
    let p = KeyPath::root().key("flap_inputs");
    if raw.harmonic.is_empty() {
        return Err(src.error(
            &p.key("harmonic"),
            "empty list: give at least one harmonic (n/rev)",
        ));
    }
    for (i, &n) in raw.harmonic.iter().enumerate() {
        if !(1..=20).contains(&n) {
            return Err(src.error(
                &p.key("harmonic").index(i),
                format!(
                    "harmonic {n} is outside 1..=20 /rev (a fixed deflection is the rotor file's [flap] schedule)"
                ),
            ));
        }
    }
    let angles = |key: &str, list: &Option<Vec<f64>>, range: &Option<raw::Range>| {
        let values = grid(
            src,
            c,
            &p.key(key),
            list.as_ref(),
            &p.key(&format!("{key}_range")),
            range.as_ref(),
        )?
        .ok_or_else(|| {
            src.error(
                &p,
                format!("give the {key} amplitudes: {key} = [...] or {key}_range"),
            )
        })?;
        for (i, &x) in values.iter().enumerate() {
            let at = match list {
                Some(_) => p.key(key).index(i),
                None => p.key(&format!("{key}_range")),
            };
            c.in_range(&at, x, -30.0, 30.0)?;
        }
        Ok::<_, InputError>(values)
    };
    let cos = angles("cos_deg", &raw.cos_deg, &raw.cos_deg_range)?;
    let sin = angles("sin_deg", &raw.sin_deg, &raw.sin_deg_range)?;
    let mut out = Vec::new();
    for &harmonic in &raw.harmonic {
        for &cos_deg in &cos {
            for &sin_deg in &sin {
                out.push(FlapInput {
                    harmonic,
                    cos_deg,
                    sin_deg,
                });
            }
        }
    }
    Ok(out)
}

fn fault_grid(
    src: &TomlSource,
    c: &Checker,
    p: &KeyPath,
    g: &raw::FaultGrid,
    nb: usize,
    has_flap: bool,
) -> Result<Vec<FaultSet>, InputError> {
    let values = grid(
        src,
        c,
        &p.key("severity"),
        g.severity.as_ref(),
        &p.key("severity_range"),
        g.severity_range.as_ref(),
    )?
    .ok_or_else(|| src.error(p, "give the severities: severity = [...] or severity_range"))?;
    let blades = match &g.blades {
        None => (1..=nb).collect(),
        Some(b) if b.is_empty() => {
            return Err(src.error(
                &p.key("blades"),
                "empty blade list: give at least one blade",
            ));
        }
        Some(b) => {
            for (i, &k) in b.iter().enumerate() {
                blade_in_range(src, &p.key("blades").index(i), k, nb)?;
            }
            b.clone()
        }
    };
    let name = g.name.clone().unwrap_or_else(|| g.kind.clone());
    check_name(src, &p.key("name"), &name)?;
    let mut out = Vec::new();
    for (i, &v) in values.iter().enumerate() {
        let severity_path = match g.severity {
            Some(_) => p.key("severity").index(i),
            None => p.key("severity_range"),
        };
        let fault = fault_of(
            src,
            p,
            &severity_path,
            &g.kind,
            v,
            g.unit.as_deref(),
            g.station.as_deref(),
            has_flap,
        )?;
        for &k in &blades {
            out.push(FaultSet {
                name: name.clone(),
                faults: vec![(fault, k)],
            });
        }
    }
    Ok(out)
}
