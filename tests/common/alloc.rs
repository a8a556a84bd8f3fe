//! A counting global allocator for the allocation tests: each test binary declares
//! `#[global_allocator] static A: common::alloc::Counting = common::alloc::Counting;` and reads
//! [`allocations`] around the loop it checks. Only this thread's allocations count (the test
//! harness's other threads allocate too); the counter is const-initialised, so reading it
//! never allocates.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

pub struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

/// Allocations (and reallocations) made by this thread so far.
pub fn allocations() -> usize {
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

/// Allocations made by `n` steps of `h` of `sim` under `drive`, each starting from the
/// evaluation at its start (the stepping loop of `hydronet::sim::simulate`).
pub fn allocations_in_steps(
    sim: &mut hydronet::sim::Simulator,
    drive: &hydronet::sim::Drive,
    h: f64,
    n: usize,
) -> usize {
    let before = allocations();
    for _ in 0..n {
        let t0 = sim.t;
        sim.evaluate(t0, drive).unwrap();
        sim.step(h, t0, drive, true).unwrap();
    }
    allocations() - before
}
