//! Benchmarks of the main models (criterion). `cargo bench` reports medians; compare runs as
//! ratios. The S-4200 suite is the issue-3 target (five tests, 331 s simulated, 50 cars), run
//! both on one thread per core (the default of `consist s4200`) and on one thread; and the
//! conventional rack's emergency (quick action down 300 pipe elements, 50 AB valves).
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn model(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

fn two_reservoirs(c: &mut Criterion) {
    let (flat, sys) = consist::load_system(&model("two_reservoirs.yaml")).unwrap();
    let sc = flat.scenarios[0].clone();
    c.bench_function("two_reservoirs_120s", |b| {
        b.iter(|| consist::solver::simulate(&sys, &sc.plan(&sys).unwrap(), &Default::default(), &mut |_| {}).unwrap())
    });
}

fn ecp_single_car(c: &mut Criterion) {
    let (flat, sys) = consist::load_system(&model("ecp_single_car.yaml")).unwrap();
    let sc = flat.scenarios[0].clone();
    c.bench_function("ecp_single_car_80s", |b| {
        b.iter(|| consist::solver::simulate(&sys, &sc.plan(&sys).unwrap(), &Default::default(), &mut |_| {}).unwrap())
    });
}

fn s4200_suite(c: &mut Criterion) {
    let (_, sys) = consist::load_system(&model("s4200_rack_50.yaml")).unwrap();
    let mut g = c.benchmark_group("s4200");
    g.sample_size(10);
    g.bench_function("rack_50_all_five_tests", |b| b.iter(|| consist::s4200::run_suite(&sys, 0, &|_, _| {}).unwrap()));
    g.bench_function("rack_50_all_five_tests_one_thread", |b| {
        b.iter(|| consist::s4200::run_suite(&sys, 1, &|_, _| {}).unwrap())
    });
    g.finish();
}

fn conventional_rack_emergency(c: &mut Criterion) {
    let (flat, sys) = consist::load_system(&model("conventional_rack_50.yaml")).unwrap();
    let sc = flat.scenarios.iter().find(|s| s.name == "emergency").unwrap().clone();
    let plan = sc.plan(&sys).unwrap();
    let opts = consist::solver::Options::default();
    let mut g = c.benchmark_group("conventional");
    g.sample_size(10);
    g.bench_function("rack_50_emergency_40s", |b| {
        b.iter(|| consist::solver::simulate(&sys, &plan, &opts, &mut |_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, two_reservoirs, ecp_single_car, s4200_suite, conventional_rack_emergency);
criterion_main!(benches);
