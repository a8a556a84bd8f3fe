//! Ride-height control (thesis 3.2.3): the accumulator pressures that make the cylinders carry
//! given static forces, for the independent front corner and the cross-linked rear axle.

use hydronet::model::{load_circuit, NodeKind};
use hydronet::network::CircuitSolver;
use hydronet::sim::statics::ride_height;
use std::path::Path;

fn load(name: &str) -> hydronet::model::Circuit {
    load_circuit(&Path::new(env!("CARGO_MANIFEST_DIR")).join("networks").join(name)).unwrap()
}

/// The forces the circuit produces at rest after the ride-height control.
fn forces_at_rest(c: &hydronet::model::Circuit) -> Vec<f64> {
    let mut s = CircuitSolver::new(c).unwrap();
    s.op.cylinder_velocity.iter_mut().for_each(|v| *v = 0.0);
    s.solve().unwrap().cylinder_force
}

#[test]
fn front_corner_pressure_is_force_over_stamp_area() {
    let mut c = load("ginaf_front_corner.yaml");
    let stamp = c.cylinders[0].piston_area - c.cylinders[0].ring_area;
    let f = 45.0e3;
    let p = ride_height(&mut c, &[0], &[f]).unwrap();
    assert_eq!(p.len(), 1);
    assert!((p[0] - f / stamp).abs() < 1e-6 * p[0], "{} vs {}", p[0], f / stamp);
    let got = forces_at_rest(&c);
    assert!((got[0] - f).abs() < 1e-6 * f);
}

#[test]
fn rear_axle_carries_unequal_loads_through_its_cross_link() {
    let mut c = load("ginaf_rear_axle.yaml");
    let l = c.cylinder("RL.cylinder").unwrap();
    let r = c.cylinder("RR.cylinder").unwrap();
    // a static roll moment (fuel off-centre): 10 % more on the left
    let forces = [30.0e3, 27.0e3];
    let p = ride_height(&mut c, &[l, r], &forces).unwrap();
    let got = forces_at_rest(&c);
    assert!((got[l] - forces[0]).abs() < 1e-6 * forces[0] && (got[r] - forces[1]).abs() < 1e-6 * forces[1], "{got:?}");
    // the left accumulator feeds the left piston and the right rod chamber, so
    // F_L = A_p p_L - A_r p_R, F_R = A_p p_R - A_r p_L: check against that closed form
    let (ap, ar) = (c.cylinders[l].piston_area, c.cylinders[l].ring_area);
    let (pl, pr) = (p[0], p[1]);
    let accs: Vec<&str> =
        c.nodes.iter().filter(|n| matches!(n.kind, NodeKind::Accumulator(_))).map(|n| n.name.as_str()).collect();
    assert_eq!(accs, ["RL.accumulator", "RR.accumulator"]);
    assert!((ap * pl - ar * pr - forces[0]).abs() < 1e-3 && (ap * pr - ar * pl - forces[1]).abs() < 1e-3);
    assert!(pl > pr);
}

#[test]
fn a_load_below_the_precharge_is_an_error_not_an_empty_accumulator() {
    let mut c = load("ginaf_front_corner.yaml");
    let e = ride_height(&mut c, &[0], &[100.0]).unwrap_err();
    assert!(e.contains("precharge"), "{e}");
}
