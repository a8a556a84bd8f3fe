//! Diagnosis benchmark (issue 6): `hydronet diagnose` on a front corner with a hidden
//! polytropic exponent (3 s at 500 Hz, 3 outputs, one uncertain parameter) and on the whole
//! isolated suspension box with a hidden tubing loss (2.4 s, 12 outputs).
//!
//! `cargo bench --bench diagnose`; figures and machine in BENCHMARKS.md. The box case is
//! timed over three runs with `Instant` (a criterion sample of ten would take minutes).

use criterion::{criterion_group, criterion_main, Criterion};
use hydronet::diagnose::{diagnose, experiment::Experiment, model::CircuitModel, Options};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

fn run(case: &str) -> (usize, usize) {
    let exp = Experiment::load(Path::new(&format!("experiments/{case}.yaml"))).expect("experiment loads");
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).expect("model loads");
    let d = diagnose(&exp, &model, &Options::default()).expect("diagnosis runs");
    (d.report.effects.len(), d.report.simulations)
}

fn corner(c: &mut Criterion) {
    let mut g = c.benchmark_group("diagnose");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("corner_polytropic", |b| b.iter(|| black_box(run("corner_polytropic"))));
    g.finish();
    for _ in 0..3 {
        let t = Instant::now();
        let (effects, sims) = run("box_tubing");
        println!("diagnose/box_tubing: {:.2} s wall, {sims} simulations, {effects} effect(s)", t.elapsed().as_secs_f64());
    }
}

criterion_group!(benches, corner);
criterion_main!(benches);
