//! Writes the structural part of `docs/validation.md`: every reference beside ours, with the
//! error. `cargo run --release --example validation > docs/validation.md`.

use std::fmt::Write as _;

use rotorfault::fault::{Fault, SEED000_PITCH_CONTROL_PCT};
use rotorfault::rotor::{Blade, RootKind, Rotor, presets};
use rotorfault::structure::calibrate::{S76_TARGETS, frequency_of};
use rotorfault::structure::reference::{
    CANTILEVER_BETA_L, HINGED_FLAP, HINGED_LAG, TORSION_SPRING, WRIGHT_1982, cable_per_rev,
    rigid_uniform_per_rev,
};
use rotorfault::structure::{BladeModes, ModeKind, ModeOptions, blade_modes};

fn modes(b: &Blade, omega: f64, elements: usize, count: usize) -> BladeModes {
    blade_modes(b, &ModeOptions::at(omega).elements(elements).count(count)).expect("modes")
}

fn kind(m: &BladeModes, k: ModeKind) -> Vec<f64> {
    m.modes
        .iter()
        .filter(|x| x.kind == k)
        .map(|x| x.omega_rad_s)
        .collect()
}

fn row(s: &mut String, case: &str, reference: f64, ours: f64, source: &str) {
    let _ = writeln!(
        s,
        "| {case} | {reference:.5} | {ours:.5} | {:+.4} % | {source} |",
        100.0 * (ours / reference - 1.0)
    );
}

fn main() {
    let mut s = String::new();
    s.push_str(include_str!("validation_intro.md"));

    s.push_str("\n## 1. Beam finite elements against independent references\n\n");
    s.push_str(
        "Uniform beams of unit length, mass and stiffness (frequencies non-dimensional), 20 \
         elements unless stated. Sources: `docs/references.md` section 1.\n\n",
    );
    s.push_str("| case | reference | ours | error | source |\n|---|---:|---:|---:|---|\n");
    let cant = Blade::uniform(RootKind::Hingeless, 0.0, 1.0, 1.0, 1.0, 50.0, 1e4);
    let m = modes(&cant, 0.0, 20, 12);
    let f = kind(&m, ModeKind::Flap);
    for (i, w) in CANTILEVER_BETA_L.iter().enumerate() {
        row(
            &mut s,
            &format!("non-rotating cantilever beta{} L", i + 1),
            *w,
            f[i].sqrt(),
            "Thomson App. D",
        );
    }
    for (rot, want) in WRIGHT_1982.iter().filter(|r| r.0 > 0.0) {
        let m = modes(&cant, *rot, 20, 16);
        let f = kind(&m, ModeKind::Flap);
        for i in 0..4 {
            row(
                &mut s,
                &format!("rotating cantilever, rotation {rot}, mode {}", i + 1),
                want[i],
                f[i],
                if i < 3 {
                    "Wright et al. 1982 (Bir 2009 T3a)"
                } else {
                    "derived"
                },
            );
        }
    }
    let cable = Blade::uniform(RootKind::Articulated, 0.0, 1.0, 1.0, 1e-7, 1.0, 1e4);
    let m = modes(&cable, 1.0, 40, 12);
    let f = kind(&m, ModeKind::Flap);
    for k in 1..=3 {
        row(
            &mut s,
            &format!("spinning cable mode {k} (40 elements)"),
            cable_per_rev(k),
            f[k - 1],
            "Bir 2009 III.B",
        );
    }
    let e = 0.0466;
    let rigid = Blade::uniform(RootKind::Articulated, e, 1.0, 1.0, 10.0, 10.0, 1e3);
    let m = modes(&rigid, 1.0, 20, 6);
    let (nf, nl) = rigid_uniform_per_rev(e);
    row(
        &mut s,
        "rigid articulated flap, e/R = 0.0466",
        nf,
        kind(&m, ModeKind::Flap)[0],
        "closed form (1.0360)",
    );
    row(
        &mut s,
        "rigid articulated lag, e/R = 0.0466",
        nl,
        kind(&m, ModeKind::Lag)[0],
        "closed form (0.2708)",
    );
    for (e, sv, want) in HINGED_FLAP {
        let b = Blade::uniform(RootKind::Articulated, e, 1.0, 1.0, sv, 50.0 * sv, 1e4);
        let m = modes(&b, 1.0, 20, 16);
        let f = kind(&m, ModeKind::Flap);
        for i in 0..4 {
            row(
                &mut s,
                &format!("hinged flap e/R={e} S={sv:e} mode {}", i + 1),
                want[i],
                f[i],
                "derived",
            );
        }
    }
    for (sv, want) in HINGED_LAG {
        let b = Blade::uniform(RootKind::Articulated, 0.05, 1.0, 1.0, sv, sv, 1e4);
        let m = modes(&b, 1.0, 20, 16);
        let l = kind(&m, ModeKind::Lag);
        for i in 0..3 {
            row(
                &mut s,
                &format!("hinged lag e/R=0.05 S={sv:e} mode {}", i + 1),
                want[i],
                l[i],
                "derived",
            );
        }
    }
    for (k, roots) in TORSION_SPRING {
        let mut b = Blade::uniform(RootKind::Articulated, 0.0, 1.0, 1.0, 1e3, 1e3, 1.0);
        b.root.pitch_link_stiffness_n_per_m = k;
        b.root.pitch_horn_arm_m = 1.0;
        let m = modes(&b, 1.0, 20, 24);
        let t = kind(&m, ModeKind::Torsion);
        for i in 0..3 {
            row(
                &mut s,
                &format!("torsion, root spring kL/GJ={k}, mode {}", i + 1),
                (1.0 + roots[i] * roots[i]).sqrt(),
                t[i],
                "derived",
            );
        }
    }

    s.push_str("\n### Mesh convergence (rotating cantilever, rotation 12)\n\n");
    s.push_str(
        "| elements | mode 1 | mode 2 | mode 3 | error mode 3 |\n|---:|---:|---:|---:|---:|\n",
    );
    for n in [2, 4, 8, 16, 32] {
        let m = modes(&cant, 12.0, n, 16);
        let f = kind(&m, ModeKind::Flap);
        let _ = writeln!(
            s,
            "| {n} | {:.5} | {:.5} | {:.5} | {:+.4} % |",
            f[0],
            f[1],
            f[2],
            100.0 * (f[2] / WRIGHT_1982[2].1[2] - 1.0)
        );
    }
    s.push_str(
        "\nFrequencies fall monotonically with refinement (consistent-mass Rayleigh-Ritz on \
         nested meshes); the test `mesh_convergence_is_monotone` holds this.\n",
    );

    // SH-60.
    let sh = presets::load("sh60").expect("preset").expect("valid");
    let m = modes(&sh.blades[0], sh.omega_rad_s, 20, 9);
    s.push_str("\n## 2. SH-60 preset against seed 000 Tables 3 and 5\n\n");
    s.push_str(
        "Calibrated (`src/rotor/presets/sh60.toml`, `cargo run --release --example calibrate \
         -- sh60`): the UH-60A distribution with flap EI x 1.2595, lag EI x 1.0565, mass and \
         polar inertia inboard of 0.5 R x 1.2615, pitch-link stiffness 1.361e6 N/m on a \
         0.2032 m horn. The second flap mode is set by the mass distribution, not the \
         stiffness: the UH-60A set gives 2.84 /rev whatever EI, and only a heavier inboard \
         blade reaches the seed's 2.75 (its CAMRAD column says 2.8).\n\n",
    );
    s.push_str(
        "| mode | seed UMARC (/rev) | ours (/rev) | error | kind |\n|---|---:|---:|---:|---|\n",
    );
    let names = [
        ("first lag", 0.271),
        ("first flap", 1.036),
        ("second flap", 2.75),
        ("first torsion", 4.29),
        ("second lag", 4.51),
        ("third flap", 5.08),
        ("fourth flap", 7.84),
        ("fifth flap (Table 5)", 11.61),
        ("third lag (Table 5)", 12.04),
    ];
    for (i, (name, want)) in names.iter().enumerate() {
        let got = m.per_rev(i);
        let _ = writeln!(
            s,
            "| {name} | {want} | {got:.4} | {:+.2} % | {} |",
            100.0 * (got / want - 1.0),
            m.modes[i].kind.as_str()
        );
    }
    let _ = writeln!(
        s,
        "\nLock number {:.3} (seeds: 8; within {:.1} %), blade mass {:.1} kg = {:.1} lb, \
         solidity {:.4} (seed 001: 0.0826; its own chord and radius give 0.0822).",
        sh.lock_number(0),
        100.0 * (sh.lock_number(0) / 8.0 - 1.0).abs(),
        sh.blades[0].mass_kg(),
        sh.blades[0].mass_kg() / rotorfault::units::KG_PER_LB,
        sh.solidity()
    );

    s.push_str("\n### Table 5: frequencies of damaged blades (/rev)\n\n");
    s.push_str(
        "Seed values first, ours after the slash. The seed's undamaged torsion is 4.26 in \
         Table 5 and 4.29 in Table 3.\n\n",
    );
    let pc = format!("pitch_control:{SEED000_PITCH_CONTROL_PCT}%");
    let cases: [(&str, Option<&str>, [f64; 9]); 4] = [
        (
            "undamaged",
            None,
            [0.271, 1.036, 2.75, 4.26, 4.51, 5.08, 7.84, 11.61, 12.04],
        ),
        (
            "moisture +2.74 %",
            Some("moisture:2.74%"),
            [0.271, 1.036, 2.74, 4.23, 4.48, 5.051, 7.80, 11.48, 11.89],
        ),
        (
            "loss of trim mass",
            Some("trim_mass_loss:25%"),
            [0.272, 1.036, 2.74, 4.30, 4.52, 5.07, 7.83, 11.56, 12.04],
        ),
        (
            "damaged pitch control",
            Some(pc.as_str()),
            [0.271, 1.036, 2.75, 4.00, 4.51, 5.08, 7.84, 11.61, 12.04],
        ),
    ];
    s.push_str("| case | lag 1 | flap 1 | flap 2 | torsion 1 | lag 2 | flap 3 | flap 4 | flap 5 | lag 3 |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let base = m;
    for (name, fault, seed) in cases {
        let blade = match fault {
            Some(f) => f
                .parse::<Fault>()
                .expect("fault")
                .apply(&sh.blades[0], sh.radius_m)
                .expect("apply"),
            None => sh.blades[0].clone(),
        };
        let mm = modes(&blade, sh.omega_rad_s, 20, 9);
        let cells: Vec<String> = (0..9)
            .map(|i| format!("{} / {:.3}", seed[i], mm.per_rev(i)))
            .collect();
        let label = fault.map_or(name.to_string(), |f| format!("{name} (`{f}`)"));
        let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
        if fault == Some(pc.as_str()) {
            let _ = writeln!(
                s,
                "\nThe control-system stiffness reduction that gives 4.00 /rev is {SEED000_PITCH_CONTROL_PCT} % \
                 (first torsion {:.4} /rev; the seed quotes the frequency, not the stiffness).\n",
                mm.per_rev(3)
            );
        }
    }
    let ld = "lag_damper:100%"
        .parse::<Fault>()
        .expect("fault")
        .apply(&sh.blades[0], sh.radius_m)
        .expect("apply");
    let mm = modes(&ld, sh.omega_rad_s, 20, 9);
    let same = (0..9).all(|i| mm.modes[i].omega_rad_s == base.modes[i].omega_rad_s);
    let _ = writeln!(
        s,
        "A lag damper fault (`lag_damper:100%`) changes no undamped frequency: {}.",
        if same {
            "identical to the last bit"
        } else {
            "DIFFERENT (bug)"
        }
    );
    s.push_str(
        "\nMoisture lowers every mode above the first flap and lag by 0.1-1.2 % (the seed: \
         0.4-1.3 %), the trim-mass loss moves nothing by more than 0.4 %, as Table 5 shows; our \
         moisture case lowers torsion more than the seed's (1.2 % against 0.7 %) because the \
         polar inertia grows with the mass here.\n",
    );

    // S-76.
    let s76: Rotor = presets::load("s76").expect("preset").expect("valid");
    let m = modes(&s76.blades[0], s76.omega_rad_s, 20, 10);
    s.push_str("\n## 3. S-76 preset against seed 002 Table 1\n\n");
    s.push_str(
        "A uniform blade by choice (the seed gives no distribution): mass from the Lock \
         number, chord from the solidity, flap EI x 0.8269, lag EI x 1.6811 and the pitch-link \
         stiffness fitted. A uniform blade with this hinge offset cannot place both the second \
         and third flap modes (their ratio is 1.70 in the table, at least 1.79 here), so the \
         fit splits the difference.\n\n",
    );
    s.push_str("| mode | seed (/rev) | ours (/rev) | error |\n|---|---:|---:|---:|\n");
    for t in S76_TARGETS {
        let got = frequency_of(&m, t.kind, t.nth).unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "| {} {} | {} | {got:.4} | {:+.2} % |",
            t.kind.as_str(),
            t.nth + 1,
            t.per_rev,
            100.0 * (got / t.per_rev - 1.0)
        );
    }
    let _ = writeln!(
        s,
        "\nLock number {:.3} (seed 10.8), solidity {:.5} (seed 0.07476), delta-3 17 deg.",
        s76.lock_number(0),
        s76.solidity()
    );
    print!("{s}");
}
