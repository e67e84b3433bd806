//! The seed 000 study (six faults on blade 1 of the SH-60 preset, hover and mu = 0.3,
//! W = 16,000 lb, propulsive trim) beside the cells of docs/seed_results.md, as Markdown for
//! docs/validation.md: `cargo run --release --example seed000 >> docs/validation.md`.

use rotorfault::aero::AeroKind;
use rotorfault::aero::inflow::InflowKind;
use rotorfault::case::{CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_case};
use rotorfault::classify::{Measure, Thresholds};
use rotorfault::fault::SEED000_PITCH_CONTROL_PCT;
use rotorfault::harmonics::Harmonic;
use rotorfault::rotor::presets;
use rotorfault::units::{M_PER_IN, N_PER_LBF, wrap_deg};

fn run(mu: f64, fault: Option<&str>, opts: ModelOptions) -> CaseResult {
    let spec = CaseSpec {
        fuselage: None,
        rotor: presets::load("sh60").expect("preset").expect("valid"),
        condition: Condition::propulsive(Speed::AdvanceRatio(mu), 16_000.0 * N_PER_LBF),
        faults: fault
            .map(|f| vec![(f.parse().expect("fault"), 1)])
            .unwrap_or_default(),
        options: opts,
    };
    run_case(&spec).expect("case converges")
}

fn cell(d: &Harmonic, b: &Harmonic, k: f64, m: Measure, with_phase: bool) -> String {
    let diff = d.minus(b).scaled(k);
    let c = m.classify(diff.magnitude());
    let mut s = if d.n == 0 {
        // A change that rounds to zero prints as +0.00 whatever the sign of its round-off.
        let v = (d.cos - b.cos) * k;
        let v = if v.abs() < 0.005 { 0.0 } else { v };
        format!("{v:+.2} ({})", short(c.as_str()))
    } else {
        format!("{:.2} ({})", diff.magnitude(), short(c.as_str()))
    };
    // The phase of a negligible difference is round-off: not shown.
    if with_phase && d.n > 0 && c != rotorfault::classify::Class::Negligible {
        s.push_str(&format!(", phase {:.0}", diff.phase_deg()));
        let dp = wrap_deg(d.phase_deg() - b.phase_deg());
        if m.classify(b.scaled(k).magnitude()).as_str() != "negligible" {
            s.push_str(&format!(", change {dp:+.0}"));
        }
    }
    s
}

/// Every harmonic whose change is at least moderate (magnitude of the vector difference, or
/// phase change where both are non-negligible), in the seed's notation `n-o` / `n-●`.
fn notable(
    label: &str,
    d: &[Harmonic],
    b: &[Harmonic],
    k: f64,
    m: Measure,
    unit: &str,
) -> Vec<String> {
    let mut out = Vec::new();
    for (x, y) in d.iter().zip(b) {
        let ch = Thresholds::table4().classify_change(Some(m), false, x, y, k);
        let (diff, c, pc) = (ch.change.magnitude(), ch.class, ch.phase_class);
        if c != rotorfault::classify::Class::Negligible {
            out.push(
                format!("{label} {}-{} {diff:.0} {unit}", x.n, c.symbol()).replace(" 0 in", " in"),
            );
        } else if pc != rotorfault::classify::Class::Negligible {
            out.push(format!(
                "{label} {}-{} phase {:+.0}",
                x.n,
                pc.symbol(),
                ch.phase_change_deg
            ));
        }
    }
    out
}

/// A quantity of a case: a tip response of blade 1 (0 flap, 1 lag, 2 torsion) or a hub
/// component (0..6 = Fx .. Mz).
#[derive(Clone, Copy)]
enum Q {
    Tip(usize),
    Hub(usize),
}

impl Q {
    fn label(self) -> &'static str {
        match self {
            Q::Tip(c) => ["flap", "lag", "torsion"][c],
            Q::Hub(c) => ["Fx", "Fy", "Fz", "Mx", "My", "Mz"][c],
        }
    }
    fn unit(self) -> &'static str {
        match self {
            Q::Tip(2) => "deg",
            Q::Tip(_) => "in",
            Q::Hub(c) if c < 3 => "lb",
            Q::Hub(_) => "lb-in",
        }
    }
}

/// The harmonics of `q` in the damaged and baseline cases, the factor to US units, the Table 4
/// measure, and whether a phase is shown.
fn quantity<'a>(
    d: &'a CaseResult,
    b: &'a CaseResult,
    q: Q,
) -> (&'a [Harmonic], &'a [Harmonic], f64, Measure, bool) {
    let tip = |r: &'a CaseResult, c: usize| -> &'a [Harmonic] {
        let bl = &r.blades[0];
        [&bl.tip_flap, &bl.tip_lag, &bl.tip_torsion][c]
    };
    match q {
        Q::Tip(2) => (
            tip(d, 2),
            tip(b, 2),
            180.0 / std::f64::consts::PI,
            Measure::TipTorsionDeg,
            false,
        ),
        Q::Tip(c) => (
            tip(d, c),
            tip(b, c),
            1.0 / M_PER_IN,
            Measure::TipDisplacementIn,
            false,
        ),
        Q::Hub(c) if c < 3 => (
            &d.hub[c],
            &b.hub[c],
            1.0 / N_PER_LBF,
            Measure::ForceLb,
            true,
        ),
        Q::Hub(c) => (
            &d.hub[c],
            &b.hub[c],
            1.0 / (N_PER_LBF * M_PER_IN),
            Measure::MomentLbIn,
            true,
        ),
    }
}

/// Columns of the forward-flight table: label, quantity, harmonic.
const FWD_COLUMNS: [(&str, Q, usize); 12] = [
    ("flap 0", Q::Tip(0), 0),
    ("flap 1", Q::Tip(0), 1),
    ("lag 0", Q::Tip(1), 0),
    ("torsion 3", Q::Tip(2), 3),
    ("Fx 1", Q::Hub(0), 1),
    ("Fy 1", Q::Hub(1), 1),
    ("Fz 1", Q::Hub(2), 1),
    ("Mx 1", Q::Hub(3), 1),
    ("My 1", Q::Hub(4), 1),
    ("My 4", Q::Hub(4), 4),
    ("Mz 4", Q::Hub(5), 4),
    ("Mz 5", Q::Hub(5), 5),
];

fn short(c: &str) -> &str {
    match c {
        "significant" => "sig",
        "moderate" => "mod",
        _ => "neg",
    }
}

/// docs/seed_results.md forward-flight cells: (tip, forces, moments) per fault.
const SEED_FWD: [(&str, &str, &str); 6] = [
    (
        "steady lag +0.7 in (sig); steady flap -0.6 in (sig); 1/rev flap 0.3 in (mod)",
        "1/rev Fx ~2000 lb (sig); 1/rev Fy ~2000 lb (sig); 1/rev Fz ~180 lb, phase ~40 deg (mod)",
        "5/rev Mz ~5000 lb-in (mod); 10/rev Mz ~3000 lb-in (mod)",
    ),
    (
        "neg",
        "1/rev Fx ~360 lb, phase 90 deg (sig); 1/rev Fy ~360 lb, phase ~0 (sig)",
        "neg",
    ),
    (
        "steady lag +0.3 in (mod); steady flap -1 in (sig); 1/rev flap +0.4 in (mod)",
        "4/rev Fx just under 200 lb (mod), 4/rev Fx phase change (sig)",
        "1/rev Mx ~3000 lb-in (mod); 4/rev Mx phase change ~40 deg (sig); 1/rev My ~2800 lb-in, phase ~90 deg (mod); 4/rev My change ~5000 lb-in (sig), phase 50 -> -20 deg (sig); 4/rev Mz +6000 lb-in (sig), phase change ~90 deg (sig); steady Mx +40 %, steady Mz +30 %",
    ),
    (
        "steady flap -0.8 in (sig); 1/rev flap +0.8 in (sig)",
        "4/rev Fx phase change ~40 deg (sig); 1/rev Fz ~250 lb, phase ~-70 deg (mod)",
        "4/rev Mx phase change 35-40 deg (sig); 4/rev My +5000 lb-in (sig), phase change ~70 deg (sig); 4/rev Mz +6000 lb-in (sig), phase change ~90 deg (sig); steady Mx +40 %, steady Mz +30 %",
    ),
    (
        "steady lag +0.36 in (mod); steady flap -1.36 in (sig); 1/rev flap 0.47 in (mod); 3/rev flap 0.4 in, phase ~30 deg (mod); 3/rev torsion 0.4 deg, phase ~30 deg (mod)",
        "1/rev Fx ~620 lb (sig); 5, 6, 9, 10/rev Fx 200-400 lb (mod); 1/rev Fy ~620 lb, phase ~90 deg (sig); 5, 6/rev Fy 200-250 lb (mod); 1/rev Fz ~410 lb, phase -70 deg (sig); 2, 3/rev Fz 170-200 lb (mod)",
        "1/rev Mx ~5000 lb-in (sig), phase ~-20 deg; 2, 6/rev Mx 2500-4000 lb-in (mod); 1/rev My ~5000 lb-in (sig), phase ~-85 deg; 6/rev My ~3200 lb-in (mod); 4/rev My phase change ~20 deg (mod); 5/rev Mz ~8600 lb-in (sig); 10/rev Mz ~5500 lb-in (sig); 6/rev Mz ~2500 lb-in (mod); 4/rev Mz phase 85 -> -60 deg (sig); steady Mx, My +10 %",
    ),
    (
        "steady flap -0.3 in (mod); 1/rev flap 0.5 in (mod); 3/rev flap 0.27 in, phase change ~30 deg (mod); 3/rev torsion 0.44 deg (mod); 4/rev torsion 0.25 deg (mod), phase change ~95 deg (sig)",
        "1/rev Fx ~720 lb, phase ~0 (sig); 5, 6, 9, 10/rev Fx 200-400 lb (mod); 1/rev Fy ~720 lb, phase ~90 deg (sig); 5, 6/rev Fy ~200 lb (mod); 1, 2, 5, 8, 10/rev Fz 175-225 lb (mod)",
        "4/rev Mx reduction ~3500 lb-in (mod); 5/rev Mz ~8500 lb-in (sig); 10/rev Mz ~5500 lb-in (sig); 4/rev Mz phase 85 -> -60 deg (sig)",
    ),
];

fn main() {
    let faults = [
        (
            "moisture absorption (+2.74 %)",
            "moisture:2.74%".to_string(),
        ),
        ("loss of trim mass", "trim_mass_loss:25%".to_string()),
        (
            "misadjusted pitch link (-1 deg)",
            "pitch_link:-1deg".to_string(),
        ),
        ("damaged flap (5 deg tab)", "tab:5deg".to_string()),
        (
            "damaged pitch control (4.29 -> 4.00 /rev)",
            format!("pitch_control:{SEED000_PITCH_CONTROL_PCT}%"),
        ),
        ("damaged lag damper", "lag_damper:100%".to_string()),
    ];
    let seed_hover = [
        "-1.4 (sig) | -1.0 (sig) | -0.01 (neg) | ~2400, phase ~55 (sig) | neg",
        "0.27 (mod) | 0.27 (mod) | neg | ~300, phase ~85 (mod) | neg",
        "-1 (sig) | -1 (sig) | 0.004 (neg) | ~200, phase ~20 (mod) | ~3000 (mod)",
        "-0.46 (mod) | -0.5 (mod/sig) | -0.1 (neg) | neg | neg",
        "-1.58 (sig) | -1.41 (sig) | -0.15 (neg) | ~400, phase ~15 (sig) | >4000, phase ~0 (mod)",
        "none | none | none | none | none",
    ];
    let in_k = 1.0 / M_PER_IN;
    let deg_k = 180.0 / std::f64::consts::PI;
    // The defaults of `rotorfault case` and the campaigns (README "Model defaults"): dynamic
    // stall on the preset's SC1095 table, linear inflow, the UH-60A airframe in the trim.
    let opts = ModelOptions {
        inflow: InflowKind::Linear,
        ..ModelOptions::for_aero(AeroKind::DynamicStall)
    };
    let hover_opts = opts;
    let base = run(0.0, None, hover_opts);
    println!("\n## 4. The seed 000 study (aeroelastic response, trim and hub loads)\n");
    println!(
        "SH-60 preset, blade 1 damaged, W = 16,000 lb, propulsive trim; generated by `cargo \
         run --release --example seed000`, on the defaults (README \"Model defaults\"): the \
         SC1095 C81 table, Leishman-Beddoes dynamic stall, linear (Drees) inflow, the UH-60A \
         airframe in the trim. Each cell: damaged minus baseline (vector difference for harmonics; signed change for \
         steady values) in in, deg, lb, lb-in, with the Table 4 class. Seed values from \
         docs/seed_results.md (UMARC with free wake and Leishman-Beddoes aerodynamics).\n"
    );
    println!(
        "Baseline hover: collective {:.2} deg, CT/sigma {:.4}; steady tip lag {:.1} in, flap \
         {:.1} in, torsion {:.2} deg (seed: -31.7 in, 19.91 in, 0.48 deg).\n",
        base.trim.theta0_deg,
        base.trim.ct_over_sigma,
        base.blades[0].tip_lag[0].cos * in_k,
        base.blades[0].tip_flap[0].cos * in_k,
        base.blades[0].tip_torsion[0].cos * deg_k
    );
    println!("### Hover (Table 6)\n");
    println!(
        "| fault | tip lag | tip flap | tip torsion | 1/rev Fx | 1/rev Mx | seed: lag / flap / torsion / Fx / Mx |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (i, (name, f)) in faults.iter().enumerate() {
        let d = run(0.0, Some(f), hover_opts);
        let row: Vec<String> = [
            (Q::Tip(1), 0),
            (Q::Tip(0), 0),
            (Q::Tip(2), 0),
            (Q::Hub(0), 1),
            (Q::Hub(3), 1),
        ]
        .iter()
        .map(|&(q, n)| {
            let (hd, hb, k, m, phase) = quantity(&d, &base, q);
            cell(&hd[n], &hb[n], k, m, phase)
        })
        .collect();
        println!("| {name} | {} | {} |", row.join(" | "), seed_hover[i]);
    }

    let fwd_opts = opts;
    let base = run(0.3, None, fwd_opts);
    println!("\n### Forward flight, mu = 0.3 (Tables 7-9)\n");
    println!(
        "The same model. Baseline: collective {:.2}, \
         theta1c {:.2}, theta1s {:.2}, shaft {:.2} deg. Columns: tip flap steady and 1/rev, \
         tip lag steady, tip torsion 3/rev; 1/rev Fx, Fy, Fz; 1/rev Mx, My; 4/rev My; 4/rev \
         and 5/rev Mz.\n",
        base.trim.theta0_deg, base.trim.theta1c_deg, base.trim.theta1s_deg, base.trim.alpha_s_deg
    );
    let header: Vec<&str> = FWD_COLUMNS.iter().map(|c| c.0).collect();
    println!("| fault | {} |", header.join(" | "));
    println!("|---|{}", "---|".repeat(header.len()));
    let mut cells = Vec::new();
    for (i, (name, f)) in faults.iter().enumerate() {
        let d = run(0.3, Some(f), fwd_opts);
        let row: Vec<String> = FWD_COLUMNS
            .iter()
            .map(|&(_, q, n)| {
                let (hd, hb, k, m, phase) = quantity(&d, &base, q);
                cell(&hd[n], &hb[n], k, m, phase)
            })
            .collect();
        println!("| {name} | {} |", row.join(" | "));
        let group = |qs: &[Q]| {
            let v: Vec<String> = qs
                .iter()
                .flat_map(|&q| {
                    let (hd, hb, k, m, _) = quantity(&d, &base, q);
                    notable(q.label(), hd, hb, k, m, q.unit())
                })
                .collect();
            if v.is_empty() {
                "neg".to_string()
            } else {
                v.join("; ")
            }
        };
        cells.push((
            name.to_string(),
            group(&[Q::Tip(1), Q::Tip(0), Q::Tip(2)]),
            group(&[Q::Hub(0), Q::Hub(1), Q::Hub(2)]),
            group(&[Q::Hub(3), Q::Hub(4), Q::Hub(5)]),
            SEED_FWD[i],
        ));
    }
    println!("\n#### Every seed cell beside ours (mu = 0.3)\n");
    println!(
        "Ours lists every harmonic whose change is moderate (`o`) or significant (`●`) in the \
         seed's notation (`n-o` = n/rev moderate), by magnitude of the vector difference, or \
         by phase change where both magnitudes are not negligible.\n"
    );
    println!("| fault | group | ours | seed 000 |\n|---|---|---|---|");
    for (name, tip, forces, moments, seed) in cells {
        println!("| {name} | tip | {tip} | {} |", seed.0);
        println!("| | hub forces | {forces} | {} |", seed.1);
        println!("| | hub moments | {moments} | {} |", seed.2);
    }
}
