//! The stepping loop allocates nothing of its own: a counting global allocator around RK4
//! steps of the four-corner suspension box. The network solve (`solver/`, faer's numeric
//! LU) currently allocates about once per Newton iteration; that rate is measured on bare
//! solves and the steps may allocate no more than it explains. When the solver becomes
//! allocation-free this test demands zero.

use hydronet::model::load_circuit;
use hydronet::sim::{Drive, SimOptions, Signal, Simulator};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn rk4_steps_do_not_allocate() {
    let c = load_circuit(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("networks/ginaf_suspension_box.yaml")).unwrap();
    let mut drive = Drive::still(c.cylinders.len());
    for (i, s) in drive.cylinders.iter_mut().enumerate() {
        *s = Signal::Sine { amplitude: 0.02, frequency: 1.0 + 0.5 * i as f64, phase: 0.0 };
    }
    let mut sim = Simulator::new(&c, SimOptions::default()).unwrap();
    sim.estimate_stable_step(&drive).unwrap();
    let h = 1e-3;
    // warm up (first solves may size internal buffers)
    for _ in 0..20 {
        let t0 = sim.t;
        sim.step(h, t0, &drive, false).unwrap();
    }
    // where: the network solve alone, at small input changes
    let v0 = sim.solver.op.cylinder_velocity[0];
    let b0 = ALLOCS.load(Ordering::SeqCst);
    let mut iters = 0;
    for k in 0..100 {
        sim.solver.op.cylinder_velocity[0] = v0 * (1.0 + 1e-3 * (k % 2) as f64);
        iters += sim.solver.solve_in_place().unwrap().iterations;
    }
    eprintln!("network solves alone: {} allocations in 100 solves ({iters} Newton iterations)", ALLOCS.load(Ordering::SeqCst) - b0);
    let rate = (ALLOCS.load(Ordering::SeqCst) - b0) as f64 / iters.max(1) as f64;
    let it0 = sim.newton_iterations;
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..200 {
        let t0 = sim.t;
        sim.evaluate(t0, &drive).unwrap();
        sim.step(h, t0, &drive, true).unwrap();
    }
    let n = ALLOCS.load(Ordering::SeqCst) - before;
    let its = sim.newton_iterations - it0;
    let explained = (rate * its as f64).ceil() as usize;
    eprintln!("200 RK4 steps: {n} allocations, {its} Newton iterations; the solver's rate {rate:.3} per iteration explains {explained}");
    assert!(n <= explained, "{n} allocations in 200 steps, {explained} explained by the solver");
}
