//! Mechanics benchmark (issue 5): the GINAF truck on spring-damper struts over a rough road,
//! classic RK4 at 1 ms. Reports the time per step (four evaluations of the equations of
//! motion, the kinematics of four corners each) on a rough road (three sines per height,
//! three heights per wheel and stage: the road's own cost is included) and on a flat road
//! (the mechanics alone), and for 6 s at 1 ms; the adaptive Dormand-Prince 5(4) at its
//! default tolerance for 6 s on the rough road and over the thesis's ramp (springs for
//! struts, the mechanics alone of the issue-5 ramp event).
//!
//! `cargo bench --bench multibody`.

use criterion::{criterion_group, criterion_main, Criterion};
use hydronet::multibody::vehicle::NQ;
use hydronet::multibody::{equilibrium_at_lengths, Simulation, SpringDamper, Vehicle, VehicleMechanics};
use hydronet::road::{Ramp, Road};
use std::hint::black_box;
use std::time::Duration;

struct Sines;
impl Road for Sines {
    fn height(&self, x: f64, y: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        0.02 * (tau * x / 11.0).sin() + 0.01 * (tau * x / 4.3 + 0.8 * y).sin() + 0.005 * (tau * x / 2.3 + 2.0 * y).sin()
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}

fn setup(mech: &VehicleMechanics) -> (SpringDamper, [f64; NQ]) {
    let v = Vehicle::new(mech).unwrap();
    let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
    let s = equilibrium_at_lengths(&v, &Sines, 0.0, &lengths).unwrap();
    (SpringDamper::with_preload(&[8e5; 4], &[3e4; 4], &s.strut_length, &s.strut_force), s.q)
}

fn mechanics(c: &mut Criterion) {
    let mech = VehicleMechanics::ginaf_dakar_2008();
    let (springs, q0) = setup(&mech);
    let road = Sines;
    let mut g = c.benchmark_group("multibody");
    g.measurement_time(Duration::from_secs(5));
    g.bench_function("rk4_step_1ms", |b| {
        let mut sim = Simulation::new(&mech, &road, springs.clone()).unwrap();
        sim.set_q(&q0, &[0.0; NQ]).unwrap();
        b.iter(|| {
            if sim.time() > 60.0 {
                sim.set_time(0.0);
                sim.set_q(&q0, &[0.0; NQ]).unwrap();
            }
            sim.step(black_box(1e-3)).unwrap();
        })
    });
    g.bench_function("rk4_step_1ms_flat_road", |b| {
        let flat = hydronet::road::Flat;
        let mut sim = Simulation::new(&mech, &flat, springs.clone()).unwrap();
        sim.set_q(&q0, &[0.0; NQ]).unwrap();
        sim.set_q(&q0, &[0.1, 0.01, 0.01, 0.2, -0.1, 0.1, 0.3, 0.0]).unwrap();
        b.iter(|| {
            if sim.time() > 10.0 {
                sim.set_time(0.0);
                sim.set_q(&q0, &[0.1, 0.01, 0.01, 0.2, -0.1, 0.1, 0.3, 0.0]).unwrap();
            }
            sim.step(black_box(1e-3)).unwrap();
        })
    });
    g.bench_function("rk4_step_1ms_with_outputs", |b| {
        let mut sim = Simulation::new(&mech, &road, springs.clone()).unwrap();
        sim.set_q(&q0, &[0.0; NQ]).unwrap();
        b.iter(|| {
            if sim.time() > 60.0 {
                sim.set_time(0.0);
                sim.set_q(&q0, &[0.0; NQ]).unwrap();
            }
            sim.step(black_box(1e-3)).unwrap();
            black_box(sim.outputs().unwrap().tyre_force[0]);
        })
    });
    g.sample_size(20);
    g.bench_function("six_seconds_at_1ms", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(&mech, &road, springs.clone()).unwrap();
            sim.set_q(&q0, &[0.0; NQ]).unwrap();
            for _ in 0..6000 {
                sim.step(1e-3).unwrap();
            }
            black_box(sim.q()[0])
        })
    });
    g.bench_function("six_seconds_adaptive", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(&mech, &road, springs.clone()).unwrap();
            sim.set_q(&q0, &[0.0; NQ]).unwrap();
            sim.adaptive_run_to(6.0).unwrap();
            black_box(sim.q()[0])
        })
    });
    {
        // the ramp event: 30 m run-up from the road's start, springs about the gas springs' rates
        let ramp = Ramp::default();
        let v = Vehicle::new(&mech).unwrap();
        let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
        let s = equilibrium_at_lengths(&v, &ramp, 0.0, &lengths).unwrap();
        let sp = SpringDamper::with_preload(
            &[6e4, 6e4, 1.65e5, 1.65e5],
            &[8e3, 8e3, 1.5e4, 1.5e4],
            &s.strut_length,
            &s.strut_force,
        );
        let mut sim = Simulation::new(&mech, &ramp, sp.clone()).unwrap();
        sim.set_q(&s.q, &[0.0; NQ]).unwrap();
        sim.adaptive_run_to(6.0).unwrap();
        println!("ramp, springs, adaptive: {:?}", sim.stats());
        g.bench_function("ramp_six_seconds_adaptive", |b| {
            b.iter(|| {
                let mut sim = Simulation::new(&mech, &ramp, sp.clone()).unwrap();
                sim.set_q(&s.q, &[0.0; NQ]).unwrap();
                sim.adaptive_run_to(6.0).unwrap();
                black_box(sim.q()[0])
            })
        });
        g.bench_function("ramp_six_seconds_rk4_1ms", |b| {
            b.iter(|| {
                let mut sim = Simulation::new(&mech, &ramp, sp.clone()).unwrap();
                sim.set_q(&s.q, &[0.0; NQ]).unwrap();
                for _ in 0..6000 {
                    sim.step(1e-3).unwrap();
                }
                black_box(sim.q()[0])
            })
        });
    }
    g.bench_function("corner_kinematics", |b| {
        let v = Vehicle::new(&mech).unwrap();
        let mut a = 0.0;
        b.iter(|| {
            a = if a > 0.2 { -0.2 } else { a + 1e-3 };
            black_box(v.corners[0].evaluate(black_box(a)).unwrap().length)
        })
    });
    g.finish();
}

criterion_group!(benches, mechanics);
criterion_main!(benches);
