//! The stepping loop allocates nothing: a counting global allocator (this thread's
//! allocations) around RK4 steps of the four-corner suspension box, network solves included.

use hydronet::model::load_circuit;
use hydronet::sim::{Drive, SimOptions, Signal, Simulator};
use std::alloc::{GlobalAlloc, Layout, System};

struct Counting;

thread_local! {
    // allocations of this thread only (the test harness's other threads allocate too);
    // const-initialised, so reading it never allocates
    static ALLOCS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCS.with(|a| a.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|a| a.set(a.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn rk4_steps_do_not_allocate() {
    let c = load_circuit(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("networks/ginaf_suspension_box.yaml")).unwrap();
    // every corner compressing at 0.03-0.07 m/s with a 1.5 Hz ripple: the valves work, no
    // flow reverses (a reversal may take the solver's fallback, which formats messages)
    let mut drive = Drive::still(c.cylinders.len());
    let t: Vec<f64> = (0..=2000).map(|i| i as f64 * 1e-3).collect();
    for (k, s) in drive.cylinders.iter_mut().enumerate() {
        let w = 2.0 * std::f64::consts::PI * (1.5 + 0.2 * k as f64);
        let x: Vec<f64> = t.iter().map(|&t| 0.05 * t + 0.002 * (w * t).sin()).collect();
        *s = Signal::Samples { t: t.clone(), x, v: None };
    }
    let mut sim = Simulator::new(&c, SimOptions::default()).unwrap();
    sim.estimate_stable_step(&drive).unwrap();
    let h = 1e-3;
    // warm up (first solves may size internal buffers)
    for _ in 0..20 {
        let t0 = sim.t;
        sim.step(h, t0, &drive, false).unwrap();
    }
    let it0 = sim.newton_iterations;
    let before = allocations();
    for _ in 0..200 {
        let t0 = sim.t;
        sim.evaluate(t0, &drive).unwrap();
        sim.step(h, t0, &drive, true).unwrap();
    }
    let n = allocations() - before;
    eprintln!("200 RK4 steps: {n} allocations, {} Newton iterations", sim.newton_iterations - it0);
    assert_eq!(n, 0, "{n} allocations in 200 steps");
}
