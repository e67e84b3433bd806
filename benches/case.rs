//! Benchmarks of the trimmed case (the seam `run_case`), issue targets:
//! hover with one faulty blade <= 5 ms; mu = 0.3 one faulty blade quasi-steady <= 30 ms,
//! unsteady <= 60 ms (one core). And of the comparison a dataset row and `rotorfault case`
//! compute (`run_comparison`: the baseline, then the damaged rotor from it): hover <= 4 ms,
//! mu = 0.3 quasi-steady <= 10 ms, unsteady <= 25 ms. And the mu = 0.3 case with the preset's
//! C81 table: dynamic stall at most 2x the indicial option (issue 13). The preset is the
//! default model: the SC1095 table on the UH-60A airframe. And Pitt-Peters' inflow (three
//! more trim unknowns) against the linear inflow of the same mu = 0.3 cases: at most 1.5x
//! (issue 14); and the free wake's mu = 0.3 case: at most 1 s on one core (issue 14).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rotorfault::aero::AeroKind;
use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case, run_comparison};
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;

fn spec(mu: f64, kind: AeroKind) -> CaseSpec {
    CaseSpec {
        fuselage: None,
        rotor: presets::load("sh60").expect("preset").expect("valid"),
        condition: Condition::propulsive(Speed::AdvanceRatio(mu), 16_000.0 * N_PER_LBF),
        faults: vec![("moisture:2.74%".parse().expect("fault"), 1)],
        options: ModelOptions::for_aero(kind),
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("case");
    g.sample_size(10);
    let hover = spec(0.0, AeroKind::QuasiSteady);
    g.bench_function("hover_one_faulty_blade", |b| {
        b.iter(|| run_case(black_box(&hover)).expect("converges"))
    });
    // The same rotor on a flat plate: without the airframe's tail rotor and fuselage moments
    // the hover trim needs no cyclic and takes the axisymmetric path.
    let alone = CaseSpec {
        rotor: presets::sh60_rotor_alone().expect("valid"),
        ..spec(0.0, AeroKind::QuasiSteady)
    };
    g.bench_function("hover_one_faulty_blade_rotor_alone", |b| {
        b.iter(|| run_case(black_box(&alone)).expect("converges"))
    });
    let fwd = spec(0.3, AeroKind::QuasiSteady);
    g.bench_function("mu03_one_faulty_blade_quasi_steady", |b| {
        b.iter(|| run_case(black_box(&fwd)).expect("converges"))
    });
    // Station vibration (sh60 airframe, harmonics 1..8) and track on top of the same case:
    // issue target at most 5 % more.
    let fwd_st = CaseSpec {
        fuselage: Some(std::sync::Arc::new(
            rotorfault::fuselage::presets::load("sh60")
                .expect("preset")
                .expect("valid"),
        )),
        ..spec(0.3, AeroKind::QuasiSteady)
    };
    g.bench_function("mu03_one_faulty_blade_quasi_steady_with_stations", |b| {
        b.iter(|| run_case(black_box(&fwd_st)).expect("converges"))
    });
    // The preset reads its section from the shipped SC1095 C81 table; the thin-airfoil polar
    // it carried before (issue 13) shows what the table costs.
    let polar = CaseSpec {
        rotor: rotorfault::rotor::file::parse_str(
            std::path::Path::new("<sh60 with the polar>"),
            &presets::sh60_text_with_polar(),
        )
        .expect("valid"),
        ..spec(0.3, AeroKind::QuasiSteady)
    };
    g.bench_function("mu03_one_faulty_blade_quasi_steady_polar", |b| {
        b.iter(|| run_case(black_box(&polar)).expect("converges"))
    });
    let fwd_ds = spec(0.3, AeroKind::DynamicStall);
    g.bench_function("mu03_one_faulty_blade_dynamic_stall", |b| {
        b.iter(|| run_case(black_box(&fwd_ds)).expect("converges"))
    });
    for (name, kind) in [
        ("quasi_steady", AeroKind::QuasiSteady),
        ("dynamic_stall", AeroKind::DynamicStall),
    ] {
        let mut pp = spec(0.3, kind);
        pp.options.inflow = rotorfault::aero::inflow::InflowKind::Dynamic;
        g.bench_function(format!("mu03_one_faulty_blade_{name}_pitt_peters"), |b| {
            b.iter(|| run_case(black_box(&pp)).expect("converges"))
        });
    }
    // The free wake (issue 14 target: a trimmed mu = 0.3 case, 4 blades, 15 deg, 4 turns, at
    // most 1 s on one core: RAYON_NUM_THREADS=1), the healthy rotor (one geometry serves the
    // four blades) and one faulty blade (a geometry per blade), and the cost against the
    // azimuth step.
    for (name, fault, step) in [
        ("healthy", false, 15.0),
        ("one_faulty_blade", true, 15.0),
        ("one_faulty_blade_step10", true, 10.0),
        ("one_faulty_blade_step20", true, 20.0),
    ] {
        let mut fw = spec(0.3, AeroKind::QuasiSteady);
        if !fault {
            fw.faults.clear();
        }
        fw.options.inflow = rotorfault::aero::inflow::InflowKind::FreeWake;
        fw.options.wake.step_deg = step;
        g.bench_function(format!("mu03_{name}_quasi_steady_free_wake"), |b| {
            b.iter(|| run_case(black_box(&fw)).expect("converges"))
        });
    }
    let fwd_u = spec(0.3, AeroKind::Unsteady);
    g.bench_function("mu03_one_faulty_blade_unsteady", |b| {
        b.iter(|| run_case(black_box(&fwd_u)).expect("converges"))
    });
    g.bench_function("hover_comparison", |b| {
        b.iter(|| run_comparison(black_box(&hover)).expect("converges"))
    });
    g.bench_function("mu03_comparison_quasi_steady", |b| {
        b.iter(|| run_comparison(black_box(&fwd)).expect("converges"))
    });
    g.bench_function("mu03_comparison_unsteady", |b| {
        b.iter(|| run_comparison(black_box(&fwd_u)).expect("converges"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
