//! Benchmarks of the structural hot paths named by the issues:
//! - SH-60 modes (assembly plus eigen solve, default mesh), target <= 1 ms on one core;
//! - a 25-speed fan plot (0-120 % rotor speed), target <= 25 ms.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rotorfault::rotor::presets;
use rotorfault::structure::{BeamOptions, DEFAULT_ELEMENTS, ModeOptions, blade_modes, fan_plot};

fn bench(c: &mut Criterion) {
    let rotor = presets::load("sh60").expect("preset").expect("valid");
    let opts = ModeOptions {
        beam: BeamOptions {
            elements: DEFAULT_ELEMENTS,
            omega_rad_s: rotor.omega_rad_s,
            collective_rad: 0.0,
        },
        count: 9,
    };
    let blade = &rotor.blades[0];
    c.bench_function("sh60_modes", |b| {
        b.iter(|| blade_modes(black_box(blade), black_box(&opts)).expect("modes"))
    });
    let speeds: Vec<f64> = (0..25).map(|i| 0.05 * i as f64).collect();
    c.bench_function("sh60_fan_plot_25_speeds", |b| {
        b.iter(|| fan_plot(black_box(blade), rotor.omega_rad_s, &speeds, &opts).expect("fan"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
