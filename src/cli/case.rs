//! `rotorfault case`: one trimmed case, damaged beside baseline, classified by Table 4.

use std::fmt::Write as _;

use serde_json::Value;

use super::{CliError, pair_faults};
use crate::aero::AeroKind;
use crate::aero::free_wake::WakeOptions;
use crate::aero::inflow::InflowKind;
use crate::campaign::TrimKind;
use crate::case::{CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_comparison};
use crate::classify::Thresholds;
use crate::classify::quantity::{self, Quantity};
use crate::harmonics::Harmonic;
use crate::rotor::presets;
use crate::units::{M_PER_IN, N_PER_LBF, RHO_SEA_LEVEL_KG_PER_M3, W_PER_HP};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  rotorfault case --rotor sh60 --mu 0 --weight-lb 16000 --fault moisture:2.74% --blade 1
  rotorfault case --rotor sh60 --mu 0.3 --fault pitch_link:-1deg --blade 1 --format json
  rotorfault case --rotor s76 --mu 0.38 --trim windtunnel --shaft-deg -5 --ct-sigma 0.0801
  rotorfault case --rotor s76-flap --mu 0.38 --trim windtunnel --shaft-deg -5 \\
      --ct-sigma 0.0801 --aero unsteady --flap 3:0,-1.5

Runs the damaged rotor and the baseline (same condition, no fault, the flap at rest), each
trimmed, and prints trim controls, blade-tip harmonics 0-5 and hub harmonics 0-10, and their
differences (vector differences of harmonics, wrapped phase changes) classified by seed 000
Table 4. Units: lb, lb-in, in, deg. A case that does not converge exits 1 with its iterations and residual.")]
pub struct CaseArgs {
    /// A preset (sh60, sh60-bifilar, s76, s76-flap, s76-flap-soft) or a rotor file (`-`:
    /// standard input).
    #[arg(long, default_value = "sh60", value_name = "PRESET|FILE")]
    pub rotor: String,
    /// Flight speed, knots (with propulsive trim the in-plane advance ratio follows).
    #[arg(long, conflicts_with = "mu", allow_negative_numbers = true)]
    pub speed_kt: Option<f64>,
    /// Advance ratio in the shaft plane.
    #[arg(long, allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// Gross weight, lb (default: the rotor file's helicopter).
    #[arg(long, allow_negative_numbers = true)]
    pub weight_lb: Option<f64>,
    /// Thrust target CT/sigma for wind-tunnel trim (default: from the weight; the campaign
    /// key's name, --ct-over-sigma, is taken too).
    #[arg(long, visible_alias = "ct-over-sigma", allow_negative_numbers = true)]
    pub ct_sigma: Option<f64>,
    /// Trim: propulsive (free flight) or windtunnel (CT/sigma and zero 1/rev flapping).
    #[arg(long, value_enum, default_value_t = TrimKind::Propulsive)]
    pub trim: TrimKind,
    /// Shaft angle for wind-tunnel trim, deg, positive forward tilt.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub shaft_deg: f64,
    /// Aerodynamics (the default is the most faithful; quasi-steady is about a fifth of its
    /// cost in forward flight: README "Model defaults").
    #[arg(long, value_enum, default_value_t = AeroKind::DynamicStall)]
    pub aero: AeroKind,
    /// Inflow model.
    #[arg(long, value_enum, default_value_t = InflowKind::Linear)]
    pub inflow: InflowKind,
    /// The free wake's azimuth and wake-age step, deg (with --inflow free-wake).
    #[arg(long, value_name = "DEG", default_value_t = WakeOptions::default().step_deg)]
    pub wake_step_deg: f64,
    /// The free wake's length, revolutions of wake age.
    #[arg(long, value_name = "TURNS", default_value_t = WakeOptions::default().turns)]
    pub wake_turns: f64,
    /// The free wake's free part, revolutions of wake age (older markers move with the last
    /// free one).
    #[arg(long, value_name = "TURNS", default_value_t = WakeOptions::default().free_turns)]
    pub wake_free_turns: f64,
    /// The free wake's initial vortex core radius, tip chords.
    #[arg(long, value_name = "CHORDS", default_value_t = WakeOptions::default().core_chords)]
    pub wake_core_chords: f64,
    /// The free wake's relaxation factor: the fraction of the way to the new geometry each
    /// sweep moves, in (0, 1].
    #[arg(long, value_name = "FACTOR", default_value_t = WakeOptions::default().relaxation)]
    pub wake_relaxation: f64,
    /// Fault KIND:VALUE[UNIT][@STATION] (repeatable; applies to the --blade that follows).
    #[arg(long = "fault", value_name = "KIND:SEVERITY", long_help = super::fault_help())]
    pub faults: Vec<String>,
    /// Blade (1-based) of the preceding --fault (default 1).
    #[arg(long = "blade", value_name = "K")]
    pub blades: Vec<usize>,
    /// Trailing-edge flap input N:COS,SIN in degrees, in each blade's own azimuth (repeatable:
    /// the harmonics add; 0:D a fixed deflection; N:COS,SIN@K on blade K alone, individual
    /// blade control). `--flap 3:0,-1.5` is seed 002's 3/rev input: cosine 0 deg, sine
    /// -1.5 deg. Needs a rotor with a [flap] (s76-flap, s76-flap-soft).
    #[arg(long = "flap", value_name = "N:COS,SIN")]
    pub flap: Vec<String>,
    /// Rotating modes per blade.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(2..=20))]
    pub modes: u32,
    /// Airframe for seat vibration: sh60 (representative), a fuselage file, or none (default:
    /// sh60 with the sh60 rotor, none otherwise).
    #[arg(long, value_name = "sh60|FILE|none")]
    pub fuselage: Option<String>,
    /// How the rotor and the airframe interact: one-way (the airframe responds to the hub
    /// loads of a rotor on a still hub) or two-way (the hub's motion, with the rotor's
    /// absorbers, enters every blade's equations and the two are solved together; needs an
    /// airframe).
    #[arg(long, default_value = "one-way", value_parser = ["one-way", "two-way"])]
    pub coupling: String,
    /// The rotor's hub absorbers (its `[[bifilar]]` sets, e.g. the sh60-bifilar preset's): on
    /// (as the rotor file has them) or off (the same rotor without them).
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub absorbers: String,
    /// Fixed-frame azimuth of the blade tracker, deg (180: the nose).
    #[arg(long, default_value_t = 180.0, allow_negative_numbers = true)]
    pub tracker_azimuth_deg: f64,
    /// Thresholds file for the classes (default: the shipped seed 000 Table 4,
    /// src/classify/table4.toml), as `featuremap` and `diagnose` take it.
    #[arg(long, value_name = "FILE")]
    pub thresholds: Option<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// The version of the `--format json` layout; a change of its keys or their meaning raises it.
pub const SCHEMA_VERSION: u32 = 1;

/// One harmonic of a quantity in its unit, with what it belongs to and, for a change, its
/// classes.
#[derive(Clone, Debug, serde::Serialize)]
struct Entry {
    harmonic: usize,
    cos: f64,
    sin: f64,
    magnitude: f64,
    phase_deg: f64,
    unit: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    component: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    blade: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    station: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    class: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    phase_change_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    phase_class: Option<&'static str>,
}

fn entry(h: &Harmonic, k: f64, unit: &'static str) -> Entry {
    let s = h.scaled(k);
    Entry {
        harmonic: h.n,
        cos: s.cos,
        sin: s.sin,
        magnitude: s.magnitude(),
        phase_deg: s.phase_deg(),
        unit,
        component: None,
        blade: None,
        station: None,
        class: None,
        phase_change_deg: None,
        phase_class: None,
    }
}

fn tips(r: &CaseResult) -> Vec<(usize, usize, &Vec<Harmonic>)> {
    let mut v = Vec::new();
    for (b, br) in r.blades.iter().enumerate() {
        for (c, h) in [&br.tip_flap, &br.tip_lag, &br.tip_torsion]
            .into_iter()
            .enumerate()
        {
            v.push((b, c, h));
        }
    }
    v
}

/// Station entries: velocity (in/s) and acceleration (g) per station and harmonic.
fn stations_json(r: &CaseResult) -> Vec<Entry> {
    let mut out = Vec::new();
    for st in &r.stations {
        for (hs, q) in [
            (&st.velocity_m_s, &quantity::STATION_VELOCITY),
            (&st.acceleration_m_s2, &quantity::STATION_ACCELERATION),
        ] {
            for h in hs {
                out.push(Entry {
                    station: Some(st.name.clone()),
                    ..entry(h, q.scale, q.unit)
                });
            }
        }
    }
    out
}

/// A track entry: a flap or lag deviation from the blade mean at the tracker, in.
#[derive(Clone, Debug, serde::Serialize)]
struct TrackEntry {
    blade: usize,
    component: &'static str,
    value: f64,
    unit: &'static str,
}

/// Track entries: flap and lag deviations from the blade mean at the tracker, in.
fn track_json(
    track: &[crate::case::TrackDeviation],
    base: Option<&[crate::case::TrackDeviation]>,
) -> Vec<TrackEntry> {
    let mut out = Vec::new();
    for (i, t) in track.iter().enumerate() {
        for (component, v, b) in [
            ("flap", t.flap_m, base.map(|b| b[i].flap_m)),
            ("lag", t.lag_m, base.map(|b| b[i].lag_m)),
        ] {
            out.push(TrackEntry {
                blade: t.blade,
                component,
                value: (v - b.unwrap_or(0.0)) / M_PER_IN,
                unit: "in",
            });
        }
    }
    out
}

/// Trim controls and state.
#[derive(Clone, Debug, serde::Serialize)]
struct TrimJson {
    theta0_deg: f64,
    theta1c_deg: f64,
    theta1s_deg: f64,
    alpha_s_deg: f64,
    phi_s_deg: f64,
    mu: f64,
    lambda: f64,
    /// The inflow's first harmonics at the tip (cos: rear of the disk; sin: advancing side).
    lambda_1c: f64,
    lambda_1s: f64,
    ct_over_sigma: f64,
    thrust_lb: f64,
    main_rotor_power_hp: f64,
    /// With an airframe: fuselage pitch attitude (nose up), its angle of attack, the
    /// stabilator's incidence, the tail rotor's thrust and power.
    #[serde(skip_serializing_if = "Option::is_none")]
    pitch_attitude_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fuselage_alpha_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stabilator_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tail_rotor_thrust_lb: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tail_rotor_power_hp: Option<f64>,
}

/// One rotor's result.
#[derive(Clone, Debug, serde::Serialize)]
struct ResultJson {
    trim: TrimJson,
    hub: Vec<Entry>,
    tip: Vec<Entry>,
    stations: Vec<Entry>,
    track: Vec<TrackEntry>,
    status: &'static str,
    iterations: usize,
    response_iterations: usize,
    residual: f64,
    response_residual: f64,
    coupling_iterations: usize,
    coupling_residual: f64,
    /// The free wake: its relaxations, the last change of the inflow, and the wake itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    wake: Option<WakeJson>,
}

/// A case's wake in the JSON output.
#[derive(Clone, Debug, serde::Serialize)]
struct WakeJson {
    passes: usize,
    change: f64,
    #[serde(flatten)]
    summary: crate::aero::free_wake::WakeSummary,
}

fn result_json(r: &CaseResult) -> ResultJson {
    let mut hub = Vec::new();
    for (q, hs) in quantity::HUB.iter().zip(&r.hub) {
        for h in hs {
            hub.push(Entry {
                component: Some(q.name()),
                ..entry(h, q.scale, q.unit)
            });
        }
    }
    let mut tip = Vec::new();
    for (b, c, hs) in tips(r) {
        let q = &quantity::TIP[c];
        for h in hs {
            tip.push(Entry {
                blade: Some(b + 1),
                component: Some(q.name()),
                ..entry(h, q.scale, q.unit)
            });
        }
    }
    ResultJson {
        trim: trim_json(r),
        hub,
        tip,
        stations: stations_json(r),
        track: track_json(&r.track, None),
        status: "converged",
        iterations: r.convergence.trim_iterations,
        response_iterations: r.convergence.response_iterations,
        residual: r.convergence.trim_residual,
        response_residual: r.convergence.response_residual,
        coupling_iterations: r.convergence.coupling_iterations,
        coupling_residual: r.convergence.coupling_residual,
        wake: r.wake.clone().map(|summary| WakeJson {
            passes: r.convergence.wake_passes,
            change: r.convergence.wake_change,
            summary,
        }),
    }
}

fn trim_json(r: &CaseResult) -> TrimJson {
    let t = &r.trim;
    TrimJson {
        theta0_deg: t.theta0_deg,
        theta1c_deg: t.theta1c_deg,
        theta1s_deg: t.theta1s_deg,
        alpha_s_deg: t.alpha_s_deg,
        phi_s_deg: t.phi_s_deg,
        mu: t.mu,
        lambda: t.lambda,
        lambda_1c: t.lambda_1c,
        lambda_1s: t.lambda_1s,
        ct_over_sigma: t.ct_over_sigma,
        thrust_lb: t.thrust_n / N_PER_LBF,
        main_rotor_power_hp: t.main_rotor_power_w / W_PER_HP,
        pitch_attitude_deg: t.pitch_attitude_deg,
        fuselage_alpha_deg: t.airframe.map(|a| a.fuselage_alpha_deg),
        stabilator_deg: t.airframe.map(|a| a.stabilator_incidence_deg),
        tail_rotor_thrust_lb: t.airframe.map(|a| a.tail_rotor_thrust_n / N_PER_LBF),
        tail_rotor_power_hp: t.airframe.map(|a| a.tail_rotor_power_w / W_PER_HP),
    }
}

/// The changes from the baseline.
#[derive(Clone, Debug, serde::Serialize)]
struct DeltaJson {
    hub: Vec<Entry>,
    tip: Vec<Entry>,
    stations: Vec<Entry>,
    track: Vec<TrackEntry>,
}

/// `case --format json`.
#[derive(Clone, Debug, serde::Serialize)]
struct CaseJson {
    schema_version: u32,
    rotor: String,
    faults: Vec<String>,
    trim: TrimJson,
    baseline: ResultJson,
    damaged: ResultJson,
    delta: DeltaJson,
    status: &'static str,
    iterations: usize,
    residual: f64,
}

/// A difference entry: vector difference with its class, and the wrapped phase change with
/// its class, by the one classification of a change ([`Thresholds::classify_change`]: the
/// phase counts only where both the damaged and the baseline quantity are not negligible).
fn delta_entry(d: &Harmonic, b: &Harmonic, q: &Quantity, t: &Thresholds) -> Entry {
    let c = t.classify_change(q.measure, q.steady, d, b, q.scale);
    Entry {
        class: Some(c.class.as_str()),
        phase_change_deg: Some(c.phase_change_deg),
        phase_class: Some(c.phase_class.as_str()),
        ..entry(&d.minus(b), q.scale, q.unit)
    }
}

/// The case the arguments describe (the damaged rotor, its flap input) and the thresholds of
/// its classes.
pub(super) fn spec_of(
    args: &CaseArgs,
    matches: &clap::ArgMatches,
) -> Result<(CaseSpec, Thresholds), CliError> {
    super::one_stdin(&[
        ("--rotor", Some(std::path::Path::new(&args.rotor))),
        (
            "--fuselage",
            args.fuselage.as_deref().map(std::path::Path::new),
        ),
        ("--thresholds", args.thresholds.as_deref()),
    ])?;
    let mut rotor = presets::load_spec(&args.rotor).map_err(CliError::config)?;
    if !args.flap.is_empty() {
        // N:COS,SIN on every blade, N:COS,SIN@K on blade K alone.
        let mut harmonics = Vec::new();
        let mut own = Vec::new();
        for f in &args.flap {
            let (h, blade) = match f.split_once('@') {
                Some((h, k)) => {
                    let k: usize = k.trim().parse().map_err(|_| {
                        CliError::config(anyhow::anyhow!(
                            "--flap {f}: `{k}` after @ is not a blade number"
                        ))
                    })?;
                    (h, Some(k))
                }
                None => (f.as_str(), None),
            };
            let h = h
                .parse::<crate::aero::flap::FlapHarmonic>()
                .map_err(|e| CliError::config(anyhow::anyhow!("--flap {e}")))?;
            match blade {
                Some(k) => own.push((k, h)),
                None => harmonics.push(h),
            }
        }
        let Some(flap) = rotor.flap.as_mut() else {
            return Err(CliError::config(anyhow::anyhow!(
                "--flap: rotor {} has no trailing-edge flap (a rotor file's [flap] table; the \
                 presets s76-flap and s76-flap-soft have seed 002's)",
                args.rotor
            )));
        };
        flap.schedule.harmonics = harmonics;
        flap.blade_harmonics = own;
    }
    let thresholds = match &args.thresholds {
        Some(p) => Thresholds::load(p).map_err(CliError::config)?,
        None => *Thresholds::table4(),
    };
    let faults = pair_faults(&args.faults, &args.blades, matches, rotor.num_blades())?;
    let speed = match (args.speed_kt, args.mu) {
        (Some(v), _) => Speed::Knots(v),
        (None, Some(m)) => Speed::AdvanceRatio(m),
        (None, None) => {
            return Err(CliError::config(anyhow::anyhow!(
                "give the flight speed: --speed-kt V or --mu MU"
            )));
        }
    };
    let trim = args.trim.mode(args.shaft_deg.to_radians());
    let mut options = ModelOptions::for_aero(args.aero);
    options.inflow = args.inflow;
    options.wake = WakeOptions {
        step_deg: args.wake_step_deg,
        turns: args.wake_turns,
        free_turns: args.wake_free_turns,
        core_chords: args.wake_core_chords,
        relaxation: args.wake_relaxation,
        ..WakeOptions::default()
    };
    options
        .wake
        .check()
        .map_err(|m| CliError::config(anyhow::anyhow!(m)))?;
    options.modes = args.modes as usize;
    if !(args.tracker_azimuth_deg.is_finite() && (0.0..360.0).contains(&args.tracker_azimuth_deg)) {
        return Err(CliError::config(anyhow::anyhow!(
            "--tracker-azimuth-deg {}: must lie in [0, 360)",
            args.tracker_azimuth_deg
        )));
    }
    options.tracker_azimuth_deg = args.tracker_azimuth_deg;
    let fuselage = match args
        .fuselage
        .clone()
        .or_else(|| crate::fuselage::presets::default_for_rotor(&args.rotor).map(String::from))
    {
        None => None,
        Some(f) if f == "none" => None,
        Some(f) => Some(std::sync::Arc::new(
            crate::fuselage::presets::load_spec(&f).map_err(CliError::config)?,
        )),
    };
    options.coupling = crate::case::Coupling::from_name(&args.coupling).ok_or_else(|| {
        CliError::config(anyhow::anyhow!(
            "--coupling {}: one-way or two-way",
            args.coupling
        ))
    })?;
    options.absorbers = args.absorbers == "on";
    if options.coupling == crate::case::Coupling::TwoWay && fuselage.is_none() {
        return Err(CliError::config(anyhow::anyhow!(
            "--coupling two-way needs an airframe (--fuselage sh60 or a fuselage file)"
        )));
    }
    let condition = Condition {
        speed,
        weight_n: args.weight_lb.map(|w| w * N_PER_LBF),
        ct_over_sigma: args.ct_sigma,
        density_kg_m3: RHO_SEA_LEVEL_KG_PER_M3,
        trim,
    };
    Ok((
        CaseSpec {
            rotor,
            condition,
            faults,
            options,
            fuselage,
        },
        thresholds,
    ))
}

/// How a case's failure exits: bad input (2) or a computation that failed (1).
pub(super) fn case_failure(e: crate::case::CaseError) -> CliError {
    match e {
        crate::case::CaseError::Invalid { .. } | crate::case::CaseError::Fault(_) => {
            CliError::config(anyhow::anyhow!("{e}"))
        }
        other => CliError::Failed(anyhow::anyhow!("{other}")),
    }
}

pub(super) fn run(args: &CaseArgs, matches: &clap::ArgMatches) -> Result<String, CliError> {
    let (damaged_spec, thresholds) = spec_of(args, matches)?;
    let faults = damaged_spec.faults.clone();
    let rotor = damaged_spec.rotor.clone();
    // The damaged rotor starts from its trimmed baseline, as in a campaign (the same numbers
    // as the dataset's rows).
    let (base, dam) = run_comparison(&damaged_spec).map_err(case_failure)?;

    // Differences.
    let mut dhub = Vec::new();
    for (c, q) in quantity::HUB.iter().enumerate() {
        for (d, b) in dam.hub[c].iter().zip(&base.hub[c]) {
            dhub.push(Entry {
                component: Some(q.name()),
                ..delta_entry(d, b, q, &thresholds)
            });
        }
    }
    let mut dtip = Vec::new();
    for ((bd, c, hd), (_, _, hb)) in tips(&dam).into_iter().zip(tips(&base)) {
        let q = &quantity::TIP[c];
        for (d, b) in hd.iter().zip(hb) {
            dtip.push(Entry {
                blade: Some(bd + 1),
                component: Some(q.name()),
                ..delta_entry(d, b, q, &thresholds)
            });
        }
    }
    // Station changes: vector differences, classified like the other vibration measures only
    // where Table 4 has a class (it has none for seat vibration): the class is omitted.
    let mut dstations = Vec::new();
    for (sd, sb) in dam.stations.iter().zip(&base.stations) {
        for (hd, hb, q) in [
            (
                &sd.velocity_m_s,
                &sb.velocity_m_s,
                &quantity::STATION_VELOCITY,
            ),
            (
                &sd.acceleration_m_s2,
                &sb.acceleration_m_s2,
                &quantity::STATION_ACCELERATION,
            ),
        ] {
            for (d, b) in hd.iter().zip(hb) {
                dstations.push(Entry {
                    station: Some(sd.name.clone()),
                    ..entry(&d.minus(b), q.scale, q.unit)
                });
            }
        }
    }
    let faults_text: Vec<String> = faults
        .iter()
        .map(|(f, k)| format!("{f} on blade {k}"))
        .collect();
    let out = CaseJson {
        schema_version: SCHEMA_VERSION,
        rotor: rotor.name.clone(),
        faults: faults_text,
        trim: trim_json(&dam),
        baseline: result_json(&base),
        damaged: result_json(&dam),
        delta: DeltaJson {
            hub: dhub,
            tip: dtip,
            stations: dstations,
            track: track_json(&dam.track, Some(&base.track)),
        },
        status: "converged",
        iterations: dam.convergence.trim_iterations,
        residual: dam.convergence.trim_residual,
    };
    Ok(match args.format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&out).map_err(CliError::io)?;
            s.push('\n');
            s
        }
        Format::Table => table(&serde_json::to_value(&out).map_err(CliError::io)?, &faults),
    })
}

/// One row of a difference table: component, harmonic, magnitude (with `digits`), unit,
/// phase, class, phase change and its class.
fn delta_row(s: &mut String, lead: &str, e: &Value, digits: usize) {
    let f = |x: &Value| x.as_f64().unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "{lead}{:<9} {:>2} {:>11.digits$} {:<6} {:>9.1}  {:<12} {:>7.1}       {}",
        e["component"].as_str().unwrap_or(""),
        e["harmonic"],
        f(&e["magnitude"]),
        e["unit"].as_str().unwrap_or(""),
        f(&e["phase_deg"]),
        e["class"].as_str().unwrap_or(""),
        f(&e["phase_change_deg"]),
        e["phase_class"].as_str().unwrap_or("")
    );
}

/// Number of blades, from the track entries (two per blade).
fn track_len(v: &Value) -> u64 {
    v["damaged"]["track"]
        .as_array()
        .map_or(0, |a| a.len() as u64 / 2)
}

fn table(v: &Value, faults: &[(crate::fault::Fault, usize)]) -> String {
    let mut s = String::new();
    let f = |x: &Value| x.as_f64().unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "rotor {}; faults: {}",
        v["rotor"].as_str().unwrap_or(""),
        if faults.is_empty() {
            "none".to_string()
        } else {
            v["faults"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(|x| x.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .unwrap_or_default()
        }
    );
    let _ = writeln!(s, "\ntrim            baseline    damaged");
    for key in [
        "theta0_deg",
        "theta1c_deg",
        "theta1s_deg",
        "alpha_s_deg",
        "phi_s_deg",
        "lambda",
        "lambda_1c",
        "lambda_1s",
        "ct_over_sigma",
        "thrust_lb",
        "main_rotor_power_hp",
        "pitch_attitude_deg",
        "stabilator_deg",
        "tail_rotor_thrust_lb",
        "tail_rotor_power_hp",
    ] {
        if v["baseline"]["trim"].get(key).is_none() {
            continue;
        }
        let _ = writeln!(
            s,
            "{key:<14} {:>10.4} {:>10.4}",
            f(&v["baseline"]["trim"][key]),
            f(&v["damaged"]["trim"][key])
        );
    }
    let faulty: Vec<usize> = faults.iter().map(|x| x.1).collect();
    let _ = writeln!(
        s,
        "\ntip response change (damaged - baseline), faulty blade(s), Table 4 class"
    );
    let _ = writeln!(
        s,
        " blade component  n   magnitude unit  phase_deg  class        phase change  class"
    );
    for e in v["delta"]["tip"].as_array().into_iter().flatten() {
        let b = e["blade"].as_u64().unwrap_or(0) as usize;
        if faulty.contains(&b) {
            delta_row(&mut s, &format!(" {b:>5} "), e, 4);
        }
    }
    let _ = writeln!(s, "\nhub load change (damaged - baseline), Table 4 class");
    let _ = writeln!(
        s,
        " component  n   magnitude unit   phase_deg  class        phase change  class"
    );
    for e in v["delta"]["hub"].as_array().into_iter().flatten() {
        delta_row(&mut s, " ", e, 1);
    }
    let stations = v["delta"]["stations"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    if !stations.is_empty() {
        let _ = writeln!(
            s,
            "\nstation vibration change (damaged - baseline), velocity at 1/rev and Nb/rev (every harmonic 1..2Nb, and g, in --format json); damaged level beside it"
        );
        let _ = writeln!(
            s,
            " station              n   change in/s  phase_deg   damaged in/s  phase_deg"
        );
        let damaged = v["damaged"]["stations"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        let nb = track_len(v);
        for e in stations
            .iter()
            .filter(|e| e["unit"] == "in/s" && (e["harmonic"] == 1 || e["harmonic"] == nb))
        {
            let d = damaged.iter().find(|x| {
                x["station"] == e["station"]
                    && x["harmonic"] == e["harmonic"]
                    && x["unit"] == "in/s"
            });
            let _ = writeln!(
                s,
                " {:<20} {:>2} {:>13.4} {:>10.1} {:>14.4} {:>10.1}",
                e["station"].as_str().unwrap_or(""),
                e["harmonic"],
                f(&e["magnitude"]),
                f(&e["phase_deg"]),
                d.map_or(f64::NAN, |x| f(&x["magnitude"])),
                d.map_or(f64::NAN, |x| f(&x["phase_deg"]))
            );
        }
    }
    let track = v["damaged"]["track"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    if !track.is_empty() {
        let _ = writeln!(
            s,
            "\ntrack of the damaged rotor at the tracker: deviation from the blade mean, in (flap up, lag lead)"
        );
        for e in &track {
            let _ = writeln!(
                s,
                " blade {} {:<5} {:>9.3}",
                e["blade"],
                e["component"].as_str().unwrap_or(""),
                f(&e["value"])
            );
        }
    }
    let _ = writeln!(
        s,
        "\nconverged: trim {} iterations, residual {:.2e}",
        v["iterations"],
        f(&v["residual"])
    );
    s
}
