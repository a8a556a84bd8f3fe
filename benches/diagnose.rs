//! Diagnosis benchmark (issue 6): `hydronet diagnose` on a front corner with a hidden
//! polytropic exponent (3 s at 500 Hz, 3 outputs, one uncertain parameter) and on the whole
//! isolated suspension box with a hidden tubing loss (2.4 s, 12 outputs).
//!
//! Also a single strut on a dyno recorded by the independent generator (`refgen/`, a hidden
//! viscous friction, the whole catalogue tried: issue 13's "a single-strut diagnosis under
//! 2 s"), the flagship vehicle case (issue 13 and 22: "under 10 s") and the three-effect
//! vehicle cases of the extended suite on the blocked and ISO roads (issue 22: "under 20 s").
//!
//! The compliant strut cases (a hidden 0.6 GPa bulk modulus, the heat case) are a criterion
//! group of their own, `diagnose_compliant` (`cargo bench --bench diagnose --
//! diagnose_compliant`).
//!
//! `cargo bench --bench diagnose`; figures and machine in BENCHMARKS.md. The box and the
//! flagship are timed over a few runs with `Instant` (a criterion sample of ten would take
//! minutes).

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

fn flagship() -> (usize, usize) {
    vehicle("experiments/flagship_ramp_77kmh.yaml")
}

/// A vehicle experiment diagnosed once: effects accepted and simulations spent.
fn vehicle(path: &str) -> (usize, usize) {
    let exp = Experiment::load(Path::new(path)).expect("experiment loads");
    let road_path = exp.road.clone().expect("a vehicle experiment names its road");
    let v = hydronet::vehicle::load_vehicle(&exp.circuit).expect("vehicle loads");
    let road = hydronet::road::load_road(&road_path).expect("road loads");
    let model = hydronet::vehicle::diagnose::VehicleDiagModel::new(v, road, road_path, exp.speed, exp.settings.clone())
        .expect("model");
    let d = diagnose(&exp, &model, &Options::default()).expect("diagnosis runs");
    (d.report.effects.len(), d.report.simulations)
}

fn corner(c: &mut Criterion) {
    let mut g = c.benchmark_group("diagnose");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("corner_polytropic", |b| b.iter(|| black_box(run("corner_polytropic"))));
    g.bench_function("independent_strut_viscous", |b| b.iter(|| black_box(run("independent/strut_viscous_2k"))));
    g.finish();
    // issue 13's "a single-strut diagnosis under 2 s" on the strut cases with a compliant
    // state (a hidden bulk modulus; a heat case where compliance is a stand-in for rounds):
    // their cost is the trial fits (40-70 % of the network solves: the modulus fits' RK4
    // sub-steps, halved in session 9, and ROS2 replays) and, in the heat case, its rounds
    // (`HYDRONET_SIM_LOG=bt` counts them per phase; BENCHMARKS.md, session 9)
    let mut g = c.benchmark_group("diagnose_compliant");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    for case in ["strut_compliance_0.6GPa", "strut_heat_0.15s"] {
        g.bench_function(format!("independent_{case}"), |b| b.iter(|| black_box(run(&format!("independent/{case}")))));
    }
    g.finish();
    for _ in 0..2 {
        let t = Instant::now();
        let (effects, sims) = flagship();
        println!("diagnose/flagship: {:.2} s wall, {sims} simulations, {effects} effect(s)", t.elapsed().as_secs_f64());
    }
    // issue 22: a three-effect vehicle case under 20 s (examples/make_vehicle_suite.rs)
    for case in ["blocks_three", "iso_three"] {
        let t = Instant::now();
        let (effects, sims) = vehicle(&format!("experiments/vehicle_suite/{case}.yaml"));
        println!("diagnose/{case}: {:.2} s wall, {sims} simulations, {effects} effect(s)", t.elapsed().as_secs_f64());
    }
    // the independent strut cases over issue 13's 2 s (session 5: 8.75, 5.2 and 10.6 s), and
    // the compliance case: once each
    for case in ["strut_heat_0.15s", "strut_pair_coulomb_heat", "strut_outside_rig_mount", "strut_compliance_0.6GPa"] {
        let t = Instant::now();
        let (effects, sims) = run(&format!("independent/{case}"));
        println!(
            "diagnose/independent/{case}: {:.2} s wall, {sims} simulations, {effects} effect(s)",
            t.elapsed().as_secs_f64()
        );
    }
    for _ in 0..3 {
        let t = Instant::now();
        let (effects, sims) = run("box_tubing");
        println!(
            "diagnose/box_tubing: {:.2} s wall, {sims} simulations, {effects} effect(s)",
            t.elapsed().as_secs_f64()
        );
    }
}

criterion_group!(benches, corner);
criterion_main!(benches);
