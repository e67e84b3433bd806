//! Benchmarks of the campaign machinery around `run_case`: planning a 5,208-case campaign,
//! turning one chunk of 64 hover cases into its two Parquet files (rows, Arrow batches, Zstd
//! encoding), and deriving the deltas and features tables of 10,000 cases from their batches
//! (finalize; without reading or encoding the files). The end-to-end runner figures (cases per second, parallel efficiency, memory) are
//! measured with the binary; README "Performance".

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use rotorfault::campaign;
use rotorfault::dataset::derived::Builder;
use rotorfault::dataset::io::{self, RunInfo, encode};
use rotorfault::dataset::rows::{CaseRows, case_rows};
use rotorfault::dataset::{ChunkId, Layout, Table, compact, tables};
use rotorfault::runner::run_one;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dataset");
    g.sample_size(10);
    let grid = campaign::load(Path::new("campaigns/training_grid.toml")).expect("shipped");
    g.bench_function("plan_training_grid_5208_cases", |b| {
        b.iter(|| black_box(&grid).plan())
    });

    let hover = campaign::parse_str(
        Path::new("bench.toml"),
        "rotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nseverity = [2.74]\nblades = [1]\n",
    )
    .expect("valid");
    let plan = hover.plan();
    // One solved case repeated: the encoding cost does not depend on the values.
    let rows: Vec<CaseRows> = (0..64)
        .map(|i| {
            let case = &plan[i % plan.len()];
            let spec = case.spec(&hover);
            let r = rotorfault::case::run_case(&spec);
            case_rows(&hover, case, &r, 0.0)
        })
        .collect();
    let _ = run_one(&hover, &plan[0]);
    let run = RunInfo {
        campaign_name: "bench".into(),
        campaign_hash: "0".into(),
        campaign_text: hover.text.clone(),
        plan_cases: 64,
        cases_per_file: 64,
        tables: vec![Table::Harmonics, Table::Cases],
    };
    let id = ChunkId {
        shard: 0,
        shard_count: 1,
        chunk: 0,
    };
    g.bench_function("encode_chunk_64_cases", |b| {
        b.iter(|| {
            let cases: Vec<_> = rows.iter().flat_map(|r| r.case.iter().cloned()).collect();
            let harm: Vec<_> = rows
                .iter()
                .flat_map(|r| r.harmonics.iter().cloned())
                .collect();
            let a = encode(Table::Cases, tables::CASES, &cases, &run, id, 64).expect("encodes");
            let h =
                encode(Table::Harmonics, tables::HARMONICS, &harm, &run, id, 64).expect("encodes");
            black_box((a.len(), h.len()))
        })
    });

    // The derived tables of a 10,000-case dataset (finalize): the solved hover cases repeated
    // under new ids, every fifth a baseline of its condition.
    let n = 10_000;
    let mut cases = Vec::with_capacity(n);
    let mut harm = Vec::new();
    for i in 0..n {
        let r = &rows[i % rows.len()];
        let id = format!("{i:016x}");
        let mut c = r.case[0].clone();
        c.case_id = id.clone();
        c.case_index = i as u64;
        c.condition_id = format!("cond{}", i / 5);
        c.fault_kind = if i % 5 == 0 { "none" } else { "moisture" }.into();
        cases.push(c);
        harm.extend(r.harmonics.iter().map(|h| {
            let mut h = h.clone();
            h.case_id = id.clone();
            h
        }));
    }
    let cb = tables::batch(tables::CASES, tables::schema(Table::Cases), &cases).expect("batch");
    let hb: Vec<_> = harm
        .chunks(65_536)
        .map(|c| tables::batch(tables::HARMONICS, tables::schema(Table::Harmonics), c))
        .collect::<Result<_, _>>()
        .expect("batch");
    // Compaction of the same 10,000 cases from 157 chunk files of 64 cases (finalize
    // --compact without the checks): read, sort into partitions, encode, write.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let layout = Layout::new(dir.path(), "bench");
    for d in [
        layout.table_dir(Table::Cases),
        layout.table_dir(Table::Harmonics),
        layout.staging(),
    ] {
        std::fs::create_dir_all(d).expect("mkdir");
    }
    let per_case = harm.len() / n;
    let mut files = (Vec::new(), Vec::new());
    for (k, start) in (0..n).step_by(64).enumerate() {
        let end = (start + 64).min(n);
        let id = ChunkId {
            shard: 0,
            shard_count: 1,
            chunk: k,
        };
        let c = encode(
            Table::Cases,
            tables::CASES,
            &cases[start..end],
            &run,
            id,
            end - start,
        )
        .expect("encodes");
        let h = &harm[start * per_case..end * per_case];
        let h = encode(
            Table::Harmonics,
            tables::HARMONICS,
            h,
            &run,
            id,
            end - start,
        )
        .expect("encodes");
        io::install(&layout, Table::Cases, id, &c).expect("writes");
        io::install(&layout, Table::Harmonics, id, &h).expect("writes");
        files.0.push(layout.part(Table::Cases, id));
        files.1.push(layout.part(Table::Harmonics, id));
    }
    let meta = io::common_metadata("bench", "bench", "0");
    let facts = compact::case_facts(&files.0).expect("cases");
    g.bench_function("compact_10000_cases", |b| {
        b.iter(|| {
            let c =
                compact::compact_table(&layout, Table::Cases, &files.0, &facts, &meta, 128 << 20)
                    .expect("compacts");
            let h = compact::compact_table(
                &layout,
                Table::Harmonics,
                &files.1,
                &facts,
                &meta,
                128 << 20,
            )
            .expect("compacts");
            black_box((c.len(), h.len()))
        })
    });
    g.bench_function("derive_deltas_and_features_10000_cases", |b| {
        b.iter(|| {
            let mut d = Builder::new(std::slice::from_ref(&cb)).expect("cases");
            for h in &hb {
                d.add_harmonics(h).expect("harmonics");
            }
            let d = d.finish().expect("one row per quantity");
            let rows: usize = d
                .deltas(65_536)
                .expect("deltas")
                .map(|b| b.expect("batch").num_rows())
                .sum();
            let features = d.features().expect("features");
            black_box((rows, features.num_columns()))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
