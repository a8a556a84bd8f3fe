//! The mechanics' stepping loop allocates nothing: a counting global allocator around RK4
//! steps (with outputs and energy read every step) of the GINAF truck on springs over a
//! road whose wheels leave the ground.

use hydronet::multibody::vehicle::NQ;
use hydronet::multibody::{equilibrium_at_lengths, Simulation, SpringDamper, Vehicle, VehicleMechanics};
use hydronet::road::Road;

mod common;
use common::alloc::allocations;

#[global_allocator]
static A: common::alloc::Counting = common::alloc::Counting;

struct Bumps;
impl Road for Bumps {
    fn height(&self, x: f64, y: f64) -> f64 {
        0.08 * (x * 1.3 + 0.5 * y).sin().max(0.0)
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}

#[test]
fn mechanics_steps_do_not_allocate() {
    let mech = VehicleMechanics::ginaf_dakar_2008();
    let v = Vehicle::new(&mech).unwrap();
    let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
    let s = equilibrium_at_lengths(&v, &Bumps, 0.0, &lengths).unwrap();
    let springs = SpringDamper::with_preload(&[8e5; 4], &[3e4; 4], &s.strut_length, &s.strut_force);
    let mut sim = Simulation::new(&mech, &Bumps, springs).unwrap();
    sim.set_q(&s.q, &[0.0; NQ]).unwrap();
    sim.step(1e-3).unwrap();
    let before = allocations();
    let mut airborne = 0;
    for _ in 0..2000 {
        sim.step(1e-3).unwrap();
        let o = sim.outputs().unwrap();
        airborne += o.tyre_force.iter().filter(|&&f| f == 0.0).count();
        std::hint::black_box(sim.energy().unwrap().balance());
    }
    let after = allocations();
    assert!(airborne > 0, "the road should lift some wheels off");
    assert_eq!(after - before, 0, "allocations in 2000 steps");
}

#[test]
fn adaptive_steps_and_dense_output_do_not_allocate() {
    let mech = VehicleMechanics::ginaf_dakar_2008();
    let v = Vehicle::new(&mech).unwrap();
    let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
    let road = hydronet::road::Blocks::default();
    let s = equilibrium_at_lengths(&v, &road, 0.0, &lengths).unwrap();
    let springs = SpringDamper::with_preload(&[8e5; 4], &[3e4; 4], &s.strut_length, &s.strut_force);
    let mut sim = Simulation::new(&mech, &road, springs).unwrap();
    sim.set_q(&s.q, &[0.0; NQ]).unwrap();
    sim.adaptive_step(10.0).unwrap();
    let mut y = vec![0.0; sim.state().len()];
    let before = allocations();
    while sim.time() < 3.0 {
        let t0 = sim.time();
        sim.adaptive_step(10.0).unwrap();
        sim.interpolate(0.5 * (t0 + sim.time()), &mut y).unwrap();
        std::hint::black_box(sim.evaluate_at(0.5 * (t0 + sim.time()), &y).unwrap().tyre_force[0]);
    }
    let after = allocations();
    assert!(sim.stats().breakpoints >= 4, "the blocks' faces are crossed ({:?})", sim.stats());
    assert_eq!(after - before, 0, "allocations in {} adaptive steps", sim.stats().accepted);
}
