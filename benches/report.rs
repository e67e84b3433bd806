//! Benchmark of the dataset report (`rotorfault report`) on a synthetic dataset of 5,000 cases
//! in the shape a campaign writes (report::sample: 16 speeds, 4 fault entries on every blade
//! at 5 severities, dissimilarity draws): the report built from the records (signatures,
//! feature maps, every figure) and the page written as text. Reading the dataset's Parquet
//! files is measured with the binary (README "Performance").

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rotorfault::dataset::read::Provenance;
use rotorfault::report::{self, Options, sample::Sample};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    let (cases, rows) = Sample::of_size(5000).records();
    assert!(cases.len() >= 5000, "{} cases", cases.len());
    let options = Options::default();
    let prov = Provenance::default();
    g.bench_function("build_and_write_5000_cases", |b| {
        b.iter(|| {
            let r = report::build("bench", &prov, &cases, &rows, &[], &options);
            black_box(r.to_html().len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
