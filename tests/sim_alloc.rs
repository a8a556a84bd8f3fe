//! The stepping loop allocates nothing: a counting global allocator (this thread's
//! allocations) around RK4 steps of the four-corner suspension box, network solves included.

use hydronet::model::load_circuit;
use hydronet::sim::{Drive, Signal, SimOptions, Simulator};

mod common;
use common::alloc::allocations_in_steps;

#[global_allocator]
static A: common::alloc::Counting = common::alloc::Counting;

/// Every corner compressing at 0.03-0.07 m/s with a 1.5 Hz ripple: the valves work, no flow
/// reverses (a reversal may take the solver's fallback, which formats messages).
fn creeping(n: usize) -> Drive {
    let mut drive = Drive::still(n);
    let t: Vec<f64> = (0..=2000).map(|i| i as f64 * 1e-3).collect();
    for (k, s) in drive.cylinders.iter_mut().enumerate() {
        let w = 2.0 * std::f64::consts::PI * (1.5 + 0.2 * k as f64);
        let x: Vec<f64> = t.iter().map(|&t| 0.05 * t + 0.002 * (w * t).sin()).collect();
        *s = Signal::Samples { t: t.clone(), x, v: None };
    }
    drive
}

#[test]
fn rk4_steps_do_not_allocate() {
    let c = load_circuit(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("networks/ginaf_suspension_box.yaml"))
        .unwrap();
    let drive = creeping(c.cylinders.len());
    let mut sim = Simulator::new(&c, SimOptions::default()).unwrap();
    sim.estimate_stable_step(&drive).unwrap();
    let h = 1e-3;
    // warm up (first solves may size internal buffers)
    for _ in 0..20 {
        let t0 = sim.t;
        sim.step(h, t0, &drive, false).unwrap();
    }
    let it0 = sim.newton_iterations;
    let n = allocations_in_steps(&mut sim, &drive, h, 200);
    eprintln!("200 RK4 steps: {n} allocations, {} Newton iterations", sim.newton_iterations - it0);
    assert_eq!(n, 0, "{n} allocations in 200 steps");
}

#[test]
fn steps_answered_from_tables_do_not_allocate() {
    // the same drive with tables: the first pass fills them (that allocates), a second pass
    // over the same 200 ms is answered by interpolation alone
    use hydronet::network::tabulated::TableOptions;
    let c = load_circuit(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("networks/ginaf_suspension_box.yaml"))
        .unwrap();
    let drive = creeping(c.cylinders.len());
    let mut sim = Simulator::new(
        &c,
        SimOptions { tables: Some(TableOptions { cache: false, ..TableOptions::default() }), ..SimOptions::default() },
    )
    .unwrap();
    let y0 = sim.y.clone();
    let h = 1e-3;
    for pass in 0..2 {
        sim.y.copy_from_slice(&y0);
        sim.t = 0.0;
        let n = allocations_in_steps(&mut sim, &drive, h, 200);
        let tc = sim.table_status().unwrap();
        eprintln!("pass {pass}: 200 RK4 steps from tables: {n} allocations; {tc:?}");
        if pass == 1 {
            assert_eq!(n, 0, "{n} allocations in 200 steps answered from filled tables");
            assert_eq!(sim.solves, 0, "no network solve");
        }
    }
}
