//! Emulator speed: full fights with the built-in behaviour on both sides.
//!
//! `cargo bench --bench sim`. Targets (issue 2): 2 Dragoons vs 3 Hydralisks under 100 µs
//! per fight on one core; 50 vs 50 Dragoons under 10 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use qsrmicro::agents::builtin::Builtin;
use qsrmicro::run::run_episode;
use qsrmicro::sim::Scenario;
use std::hint::black_box;
use std::path::Path;

fn fifty_v_fifty() -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/fifty_v_fifty.json"))
        .expect("benches/fifty_v_fifty.json")
}

fn fights(c: &mut Criterion) {
    let dvh = Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/dragoons_vs_hydralisks.json"),
    )
    .expect("map");
    let mut seed = 0u64;
    c.bench_function("dragoons_vs_hydralisks builtin/builtin (full fight)", |b| {
        b.iter(|| {
            seed += 1;
            let (mut a, mut o) = (Builtin::new(), Builtin::new());
            black_box(run_episode(&dvh, [&mut a, &mut o], seed))
        })
    });
    let big = fifty_v_fifty();
    let mut group = c.benchmark_group("large");
    group.sample_size(10);
    group.bench_function("50 vs 50 Dragoons builtin/builtin (full fight)", |b| {
        b.iter(|| {
            seed += 1;
            let (mut a, mut o) = (Builtin::new(), Builtin::new());
            black_box(run_episode(&big, [&mut a, &mut o], seed))
        })
    });
    group.finish();
}

criterion_group!(benches, fights);
criterion_main!(benches);
