//! Refits the scale factors of a shipped preset to its target frequencies and prints them.
//!
//! `cargo run --release --example calibrate -- sh60` (or `s76`). The preset's own table is
//! read without its `scale` factors; the fit starts from 1 and from the file's pitch-link
//! stiffness, and prints the factors, the achieved frequencies and the residuals, which are
//! what the preset file and docs/validation.md record.

use std::path::Path;

use rotorfault::rotor::{file, presets};
use rotorfault::structure::calibrate::{Factors, Param, S76_TARGETS, SH60_TARGETS, fit};
use rotorfault::structure::{BeamOptions, DEFAULT_ELEMENTS, ModeOptions};

fn main() -> anyhow::Result<()> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "sh60".into());
    let text = presets::text(&name).ok_or_else(|| anyhow::anyhow!("no preset {name}"))?;
    let rotor = file::parse_str_unscaled(Path::new(&name), text)?;
    let (targets, params): (&[_], &[Param]) = match name.as_str() {
        "sh60" => (
            &SH60_TARGETS,
            &[
                Param::EiFlap,
                Param::MassInboard,
                Param::EiLag,
                Param::PitchLink,
            ],
        ),
        _ => (
            &S76_TARGETS,
            &[Param::EiFlap, Param::EiLag, Param::PitchLink],
        ),
    };
    let opts = ModeOptions {
        beam: BeamOptions {
            elements: DEFAULT_ELEMENTS,
            omega_rad_s: rotor.omega_rad_s,
            collective_rad: 0.0,
        },
        count: 14,
    };
    let blade = &rotor.blades[0];
    let start = Factors::default();
    let f = fit(blade, start, params, targets, &opts, 60)?;
    println!("fitted factors: {:?}", f.factors);
    println!(
        "pitch_link_stiffness_n_per_m = {:.6e}",
        blade.root.pitch_link_stiffness_n_per_m * f.factors.pitch_link
    );
    println!(
        "iterations {} rms relative residual {:.3e}",
        f.iterations, f.rms
    );
    for (t, a) in targets.iter().zip(&f.achieved) {
        println!(
            "{:>8} {}: target {:.3} achieved {:.4} residual {:+.2} %",
            t.kind.as_str(),
            t.nth + 1,
            t.per_rev,
            a,
            100.0 * (a / t.per_rev - 1.0)
        );
    }
    let fitted = f.factors.apply(blade);
    let mut r2 = rotor.clone();
    r2.blades = vec![fitted; rotor.num_blades()];
    println!(
        "blade mass {:.2} kg, flap inertia {:.1} kg m^2, Lock number {:.3}",
        r2.blades[0].mass_kg(),
        r2.blades[0].flap_inertia_kg_m2(),
        r2.lock_number(0)
    );
    Ok(())
}
