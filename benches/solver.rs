//! Benchmarks of the main models (criterion). `cargo bench` reports medians.
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn two_reservoirs(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/two_reservoirs.yaml");
    let (flat, sys) = consist::load_system(&path).unwrap();
    let sc = flat.scenarios[0].clone();
    c.bench_function("two_reservoirs", |b| {
        b.iter(|| consist::solver::simulate(&sys, &sc, &Default::default(), &mut |_| {}).unwrap())
    });
}

criterion_group!(benches, two_reservoirs);
criterion_main!(benches);
