//! The van's mechanics (McPherson front, double-wishbone rear) on lossless springs over a
//! rough road: the energy balance is conserved to the integrator's tolerance and converges
//! at RK4's order, as for the truck (tests/multibody_dynamics.rs). A wrong McPherson
//! derivative (Jacobian or convective term) breaks this balance.

mod common;
use hydronet::multibody::vehicle::NQ;
use hydronet::multibody::{equilibrium_at_lengths, FuelMount, Simulation, SpringDamper, Vehicle, VehicleMechanics};
use hydronet::road::Road;

/// A rough road with different left and right tracks.
struct Sines;
impl Road for Sines {
    fn height(&self, x: f64, y: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        0.006 * (tau * x / 9.0).sin()
            + 0.004 * (tau * x / 3.7 + 1.2 * y + 1.0).sin()
            + 0.002 * (tau * x / 2.1 + 2.5 * y).sin()
    }
    fn length(&self) -> f64 {
        f64::INFINITY
    }
}

fn lossless() -> VehicleMechanics {
    let v = hydronet::vehicle::load_vehicle(&common::root().join("vehicles/van_ambulance.yaml")).unwrap();
    let mut mech = v.mechanics();
    mech.front.tyre.damping = 0.0;
    mech.rear.tyre.damping = 0.0;
    mech.fuel.mount = FuelMount::Free { stiffness: 1000.0, damping: 0.0 };
    mech.speed = 12.0;
    mech
}

/// Max |balance(t) - balance(0)| over 4 s, the road's work and the smallest tyre force.
fn drift(h: f64) -> (f64, f64, f64) {
    let mech = lossless();
    let v = Vehicle::new(&mech).unwrap();
    let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
    let s = equilibrium_at_lengths(&v, &Sines, 0.0, &lengths).unwrap();
    // front 60 kN/m, rear 165 kN/m at the cylinder (about the gas springs' rates)
    let springs = SpringDamper::with_preload(&[6e4, 6e4, 1.65e5, 1.65e5], &[0.0; 4], &s.strut_length, &s.strut_force);
    let reference = springs.clone();
    let mut sim = Simulation::new(&mech, &Sines, springs).unwrap();
    sim.set_q(&s.q, &[0.0; NQ]).unwrap();
    let e0 = sim.energy().unwrap();
    let l0 = sim.outputs().unwrap().strut_length;
    let (mut worst, mut work, mut fmin) = (0.0f64, 0.0f64, f64::INFINITY);
    for _ in 0..(4.0 / h).round() as usize {
        sim.step(h).unwrap();
        let e = sim.energy().unwrap();
        let o = *sim.outputs().unwrap();
        worst = worst.max((e.balance() - e0.balance()).abs());
        work = work.max(e.road_work.abs());
        fmin = o.tyre_force.iter().fold(fmin, |m, &f| m.min(f));
        let de = reference.potential_energy(&o.strut_length) - reference.potential_energy(&l0);
        assert!((e.strut_work + de).abs() < 1e-3, "strut work {} vs -dE {}", e.strut_work, -de);
    }
    (worst, work, fmin)
}

#[test]
fn energy_is_conserved_and_converges_fourth_order() {
    let (d1, w, fmin) = drift(2e-3);
    let (d2, _, _) = drift(1e-3);
    println!("van energy drift: h=2ms {d1:.3e} J, h=1ms {d2:.3e} J, ratio {:.1}; road work up to {w:.1} J; min tyre force {fmin:.0} N", d1 / d2);
    assert!(fmin > 0.0, "the tyres must stay on the road for a smooth test");
    assert!(w > 50.0, "the road must do real work ({w} J)");
    assert!(d2 < 1e-3, "drift {d2} J");
    let ratio = d1 / d2;
    assert!(ratio > 14.0 && ratio < 40.0, "ratio {ratio}");
}
