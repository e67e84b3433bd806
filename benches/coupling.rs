//! Benchmark of the two-way rotor-fuselage coupling (issue 16 target): a coupled
//! forward-flight case with bifilar absorbers and 20 airframe modes at most 1.5x the uncoupled
//! case. The SH-60 with its four 3/rev absorbers at 120 kt, propulsive trim, quasi-steady,
//! uniform inflow, the baseline rotor and one with a pitch link 0.5 deg off (whose coupled
//! case solves every blade on its own, where one-way shares the healthy blades'); the shipped
//! airframe's five modes plus fifteen more (8-40 Hz, generalized mass 500 kg, hub shapes of a
//! few centimetres and centiradians), the kind of set a NASTRAN SOL 103 run gives.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use rotorfault::case::{CaseSpec, Condition, Coupling, ModelOptions, Speed, run_case};
use rotorfault::fuselage::{Fuselage, Mode, presets as airframes};
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;

/// The shipped airframe with 15 more elastic modes (20 in all).
fn twenty_modes() -> Fuselage {
    let mut f = airframes::load("sh60").expect("a preset").expect("parses");
    let stations = f.stations.len();
    for j in 0..15 {
        let s = (j as f64 * 0.7).sin();
        let c = (j as f64 * 1.3).cos();
        f.modes.push(Mode {
            name: format!("synthetic_{j}"),
            frequency_hz: 8.0 + 2.2 * j as f64,
            damping_ratio: 0.02,
            generalized_mass_kg: 500.0,
            hub: [
                0.03 * s,
                0.03 * c,
                0.02 * (s + c),
                0.01 * c,
                0.01 * s,
                0.005,
            ],
            stations: (0..stations)
                .map(|k| 0.05 * ((j + k) as f64).sin())
                .collect(),
        });
    }
    f
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupling");
    g.sample_size(10);
    let spec = |coupling, faulted: bool| CaseSpec {
        rotor: presets::load("sh60-bifilar")
            .expect("a preset")
            .expect("parses"),
        condition: Condition::propulsive(Speed::Knots(120.0), 16_500.0 * N_PER_LBF),
        faults: if faulted {
            vec![("pitch_link:0.5deg".parse().expect("a fault"), 1)]
        } else {
            vec![]
        },
        options: ModelOptions {
            coupling,
            ..ModelOptions::default()
        },
        fuselage: Some(Arc::new(twenty_modes())),
    };
    for (name, faulted) in [("", false), ("_pitch_link", true)] {
        let one = spec(Coupling::OneWay, faulted);
        g.bench_function(format!("sh60_bifilar_120kt{name}_one_way"), |b| {
            b.iter(|| run_case(black_box(&one)).expect("converges"))
        });
        let two = spec(Coupling::TwoWay, faulted);
        g.bench_function(format!("sh60_bifilar_120kt{name}_two_way_20_modes"), |b| {
            b.iter(|| run_case(black_box(&two)).expect("converges"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
