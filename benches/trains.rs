//! Benchmarks of the trains (criterion group `trains`), for the solver's cost against train length
//! (issue 7): the ECP train's `stop` scenario (full service at 5 s, 150 s simulated) at 75 and
//! 300 cars, the conventional 75-car train's `stop`, and the two 75-car trains' `default`
//! scenarios (full service, release at 80 s, recharge: 300 s and 400 s simulated).
//!
//! Each run is one `solver::simulate` on the bench's own thread (faer is built without rayon, so
//! the sparse LU is sequential too), recording what the scenario's `record` list names, as
//! `consist run` does. These are the slowest models: a sample is one run, and criterion's
//! minimum of 10 samples (plus one warm-up run) makes a benchmark cost 11 runs, so this file is
//! kept apart from benches/solver.rs and run on its own (`cargo bench --bench trains`), or one
//! benchmark at a time by name (`cargo bench --bench trains -- train_300_ecp_stop`).
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use std::path::Path;
use std::time::Duration;

fn model(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

/// One benchmark: `scenario` of `models/<name>.yaml`, named `<name>_<scenario>_<duration>s`.
fn bench_scenario(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, name: &str, scenario: &str) {
    let (flat, sys) = consist::load_system(&model(&format!("{name}.yaml"))).unwrap();
    let sc = flat.scenarios.iter().find(|s| s.name == scenario).unwrap().clone();
    let plan = sc.plan(&sys).unwrap();
    let opts = consist::solver::Options::default();
    g.bench_function(format!("{name}_{scenario}_{:.0}s", sc.duration_s), |b| {
        b.iter(|| consist::solver::simulate(&sys, &plan, &opts, &mut |_| {}).unwrap())
    });
}

fn trains(c: &mut Criterion) {
    let mut g = c.benchmark_group("trains");
    // One run per sample: criterion's minimum sample size, one warm-up run, and a measurement
    // time shorter than a run (criterion says it cannot finish 10 samples in it and takes them
    // anyway, one run each).
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_millis(1));
    g.measurement_time(Duration::from_secs(1));
    bench_scenario(&mut g, "train_75_ecp", "stop");
    bench_scenario(&mut g, "train_300_ecp", "stop");
    bench_scenario(&mut g, "train_75_conventional", "stop");
    bench_scenario(&mut g, "train_75_ecp", "default");
    bench_scenario(&mut g, "train_75_conventional", "default");
    g.finish();
}

criterion_group!(benches, trains);
criterion_main!(benches);
