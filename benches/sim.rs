//! Time-simulation benchmark (issue 4): 6 s of the isolated suspension box (four corners,
//! the rear roll compensator, all relief-valve overshoot states) driven at 1 kHz input,
//! classic RK4 (four network solves per step), Heun (two) and AB2 (one).
//!
//! `cargo bench --bench sim`; figures and machine in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use hydronet::model::load_circuit;
use hydronet::network::tabulated::TableOptions;
use hydronet::sim::{simulate, simulate_reusing, uniform_times, Drive, Method, Signal, SimOptions};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn drive(n: usize) -> Drive {
    // a ramp-like event per corner, staggered as a truck's axles meet a ramp, plus a small
    // sine on every corner so that the valves keep working
    let mut d = Drive::still(n);
    for (i, s) in d.cylinders.iter_mut().enumerate() {
        *s = if i % 2 == 0 {
            Signal::Event { amplitude: 0.08, time: 0.5 + 0.2 * i as f64, duration: 0.3 }
        } else {
            Signal::Sine { amplitude: 0.02, frequency: 1.5 + 0.3 * i as f64, phase: 0.0 }
        };
    }
    d
}

/// The drive `d` as a recording on `times` would give it: displacement samples, the
/// velocity the slope of each sampling interval.
fn sampled(d: &Drive, times: &[f64]) -> Drive {
    let mut out = d.clone();
    for s in &mut out.cylinders {
        let x = times.iter().map(|&t| s.eval(t, t).0).collect();
        *s = Signal::Samples { t: times.to_vec(), x, v: None };
    }
    out
}

/// `HYDRONET_QUICK=N cargo bench --bench sim`: N timed runs per method with the effort
/// counters, no criterion statistics (for profiling and quick comparisons).
fn quick(runs: usize) {
    let circuit = load_circuit(Path::new("networks/ginaf_suspension_box.yaml")).expect("box loads");
    {
        // cost of one residual evaluation of the whole box, with and without the Jacobian
        use hydronet::network::{CircuitSolver, NetworkSystem};
        use hydronet::solver::NonlinearSystem;
        let mut s = CircuitSolver::new(&circuit).unwrap();
        s.op.cylinder_velocity.iter_mut().enumerate().for_each(|(i, v)| *v = 0.1 * (i as f64 - 1.5));
        s.solve_in_place().unwrap();
        let x = s.unknowns().to_vec();
        let mut sys = NetworkSystem { circuit: &circuit, network: &s.network, op: &s.op, pseudo: None };
        let mut r = vec![0.0; x.len()];
        let mut j = vec![0.0; s.network.pattern().nnz()];
        let n = 20000;
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            sys.eval(black_box(&x), &mut r, None);
        }
        let e = t0.elapsed().as_secs_f64() / n as f64;
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            j.fill(0.0);
            sys.eval(black_box(&x), &mut r, Some(&mut j));
        }
        let ej = t0.elapsed().as_secs_f64() / n as f64;
        println!(
            "box network: {} unknowns, {} branches; one residual evaluation {:.2} us, with the Jacobian {:.2} us",
            x.len(),
            circuit.branches.len(),
            e * 1e6,
            ej * 1e6
        );
    }
    let times = uniform_times(6.0, 1e-3);
    let bench = drive(circuit.cylinders.len());
    for (name, d) in [
        ("bench drive", bench.clone()),
        ("bench drive as a 1 kHz recording", sampled(&bench, &times)),
        ("ramp drive (CLI run of BENCHMARKS.md)", ramp(&circuit)),
    ] {
        println!("{name}:");
        quick_drive(&circuit, &d, runs);
    }
}

/// The ramp run of BENCHMARKS.md: 80 mm, 0.28 s events, front at 0.5 s, rear at 0.706 s.
fn ramp(c: &hydronet::model::Circuit) -> Drive {
    let mut d = Drive::still(c.cylinders.len());
    for (i, cy) in c.cylinders.iter().enumerate() {
        let time = if cy.name.starts_with('F') { 0.5 } else { 0.706 };
        d.cylinders[i] = Signal::Event { amplitude: 0.08, time, duration: 0.28 };
    }
    d
}

fn quick_drive(circuit: &hydronet::model::Circuit, d: &Drive, runs: usize) {
    let (circuit, d) = (circuit, d);
    let times = uniform_times(6.0, 1e-3);
    for (m, tables) in
        [(Method::Rk4, false), (Method::Heun, false), (Method::Ab2, false), (Method::Rk4, true), (Method::Ab2, true)]
    {
        let mut best = f64::INFINITY;
        let mut r = None;
        for _ in 0..runs {
            let t0 = std::time::Instant::now();
            let mut o = SimOptions { method: m, tables: tables.then(TableOptions::default), ..Default::default() };
            if let Ok(v) = std::env::var("HN_REUSE") {
                o.newton.reuse_factorization = v == "1";
            }
            if let Ok(v) = std::env::var("HN_MAXSTEP") {
                o.newton.max_step = v.parse().unwrap();
            }
            if let Ok(v) = std::env::var("HN_ITER") {
                o.newton.max_iterations = v.parse().unwrap();
            }
            if let Ok(v) = std::env::var("HN_TOL") {
                o.newton.residual_tol = v.parse().unwrap();
            }
            let res = simulate(circuit, d, &times, o, None).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
            r = Some(res);
        }
        let r = r.unwrap();
        let k = r.counters;
        let per = |x: usize| x as f64 / k.solves as f64;
        if let Ok(t) = &r.tables {
            println!("{m:?} with tables: {t:?}");
        }
        println!(
            "{m:?}: best of {runs}: {:.3} ms ({:.0}x real time), {} steps, {} solves ({:.2} per step), {} retries",
            best * 1e3,
            6.0 / best,
            r.steps,
            r.solves,
            r.solves as f64 / r.steps as f64,
            r.retries
        );
        println!("  per Newton solve ({} solves, {} failed): {:.2} iterations, {:.2} evaluations ({:.2} with Jacobian), {:.2} factorisations", k.solves, k.failed_solves, per(k.iterations), per(k.evaluations), per(k.jacobian_evaluations), per(k.factorizations));
    }
    // a loop of runs: tables and output buffers reused
    let o = SimOptions { method: Method::Ab2, tables: Some(TableOptions::default()), ..Default::default() };
    let mut buffers = Some(simulate(circuit, d, &times, o.clone(), None).unwrap().recording);
    let (mut best, mut sum) = (f64::INFINITY, 0.0);
    for _ in 0..runs {
        let t0 = std::time::Instant::now();
        let r = simulate_reusing(circuit, d, &times, o.clone(), None, buffers.take()).unwrap();
        let e = t0.elapsed().as_secs_f64();
        (best, sum) = (best.min(e), sum + e);
        buffers = Some(r.recording);
    }
    println!(
        "Ab2, tables and output buffers reused: best of {runs}: {:.3} ms ({:.0}x real time), mean {:.3} ms ({:.0}x)",
        best * 1e3,
        6.0 / best,
        sum / runs as f64 * 1e3,
        6.0 * runs as f64 / sum
    );
}

fn suspension_box(c: &mut Criterion) {
    if let Ok(n) = std::env::var("HYDRONET_QUICK") {
        quick(n.parse().unwrap_or(5));
        std::process::exit(0);
    }
    let circuit = load_circuit(Path::new("networks/ginaf_suspension_box.yaml")).expect("box loads");
    let d = drive(circuit.cylinders.len());
    let times = uniform_times(6.0, 1e-3);
    let mut g = c.benchmark_group("suspension_box_6s_1kHz");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for m in [Method::Rk4, Method::Heun, Method::Ab2] {
        let r = simulate(&circuit, &d, &times, SimOptions { method: m, ..Default::default() }, None).unwrap();
        println!("{m:?}: {} steps, {} network solves, {} channels", r.steps, r.solves, r.recording.channels.len());
        g.bench_function(format!("{m:?}"), |b| {
            b.iter(|| {
                black_box(
                    simulate(&circuit, &d, &times, SimOptions { method: m, ..Default::default() }, None)
                        .unwrap()
                        .solves,
                )
            })
        });
    }
    // tables (`--tables`): the first run fills them (no cache), later runs of the same
    // network reuse them (the process cache)
    for m in [Method::Rk4, Method::Ab2] {
        let cold = SimOptions {
            method: m,
            tables: Some(TableOptions { cache: false, ..TableOptions::default() }),
            ..Default::default()
        };
        let warm = SimOptions { method: m, tables: Some(TableOptions::default()), ..Default::default() };
        let r = simulate(&circuit, &d, &times, warm.clone(), None).unwrap();
        println!("{m:?} with tables: {:?}", r.tables);
        g.bench_function(format!("{m:?}_tables_filled_in_the_run"), |b| {
            b.iter(|| black_box(simulate(&circuit, &d, &times, cold.clone(), None).unwrap().steps))
        });
        g.bench_function(format!("{m:?}_tables_reused"), |b| {
            b.iter(|| black_box(simulate(&circuit, &d, &times, warm.clone(), None).unwrap().steps))
        });
    }
    // a loop of runs (a study, a fit): tables and output buffers reused, on the synthetic
    // drive and on the same motion as a 1 kHz recording (displacement samples, velocity
    // differentiated, as `--inputs REC.csv` drives the box)
    let warm = SimOptions { method: Method::Ab2, tables: Some(TableOptions::default()), ..Default::default() };
    for (name, drv) in [("synthetic", d.clone()), ("recording_1kHz", sampled(&d, &times))] {
        let mut buffers = Some(simulate(&circuit, &drv, &times, warm.clone(), None).unwrap().recording);
        g.bench_function(format!("Ab2_tables_and_buffers_reused_{name}"), |b| {
            b.iter(|| {
                let r = simulate_reusing(&circuit, &drv, &times, warm.clone(), None, buffers.take()).unwrap();
                let steps = r.steps;
                buffers = Some(r.recording);
                black_box(steps)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, suspension_box);
criterion_main!(benches);
