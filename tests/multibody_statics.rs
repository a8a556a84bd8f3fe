//! Static equilibrium of the GINAF truck (issue 5): axle loads, strut forces against the
//! installation ratio, consistency of the two static solves and of the dynamics at rest.

use hydronet::multibody::vehicle::{FUEL, NQ, PITCH};
use hydronet::multibody::{
    equilibrium_at_lengths, equilibrium_free, FuelMount, Simulation, SpringDamper, Vehicle, VehicleMechanics,
};
use hydronet::road::Flat;

fn design_lengths(v: &Vehicle) -> [f64; 4] {
    std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length)
}

/// Total tyre load = 11200 kg g; the cylinder forces split 59/41 within 0.5 % (eqs.
/// 3.2-3.3; the tyre loads then split 58/42: the sprung subframe and the fuel behind the rear
/// axle, docs/ginaf.md); each strut force times the
/// installation ratio equals the tyre load less the unsprung weight (virtual work on the
/// arm), with r_i ~ 0.53.
#[test]
fn ginaf_static_axle_loads_and_strut_forces() {
    let mech = VehicleMechanics::ginaf_dakar_2008();
    assert!((mech.total_mass() - 11200.0).abs() < 1e-9);
    let v = Vehicle::new(&mech).unwrap();
    let s = equilibrium_at_lengths(&v, &Flat, 0.0, &design_lengths(&v)).unwrap();
    let g = mech.gravity;
    let total: f64 = s.tyre_force.iter().sum();
    assert!((total - 11200.0 * g).abs() < 1e-6 * total, "total {total}");
    let front = (s.tyre_force[0] + s.tyre_force[1]) / total;
    assert!(front > 0.575 && front < 0.59, "tyre front share {front}");
    let cyl = (s.strut_force[0] + s.strut_force[1]) / s.strut_force.iter().sum::<f64>();
    assert!((cyl - 0.59).abs() < 0.005, "cylinder-force front share {cyl}");
    assert!((s.tyre_force[0] - s.tyre_force[1]).abs() < 1e-6 && (s.tyre_force[2] - s.tyre_force[3]).abs() < 1e-6);
    for i in 0..4 {
        let r = s.installation_ratio[i];
        assert!((r - 0.53).abs() < 0.01, "ratio {r}");
        let mu = mech.corner_axle(i).unsprung_mass;
        let expect = (s.tyre_force[i] - mu * g) / r;
        assert!((s.strut_force[i] - expect).abs() < 5e-3 * expect, "corner {i}: {} vs {expect}", s.strut_force[i]);
        // tyre deflection = load / stiffness
        assert!((s.tyre_deflection[i] - s.tyre_force[i] / 600e3).abs() < 1e-12);
    }
    // the chassis stands nearly level (rear tyres deflect less: rear up, nose down by ~18 mm over 4.4 m)
    assert!(s.q[PITCH] > 0.0 && s.q[PITCH] < 0.01, "pitch {}", s.q[PITCH]);
    println!(
        "static strut forces {:?} N, tyre loads {:?} N, ratios {:?}, q {:?}",
        s.strut_force, s.tyre_force, s.installation_ratio, s.q
    );
}

/// Springs preloaded with the ride-height solution's forces: the free static solve from the
/// design position finds the same pose; the dynamics started there stay at rest.
#[test]
fn free_solve_with_springs_matches_and_rest_is_rest() {
    for mount in [FuelMount::Welded, FuelMount::Free { stiffness: 1000.0, damping: 0.0 }] {
        let mut mech = VehicleMechanics::ginaf_dakar_2008();
        mech.fuel.mount = mount.clone();
        let v = Vehicle::new(&mech).unwrap();
        let s = equilibrium_at_lengths(&v, &Flat, 0.0, &design_lengths(&v)).unwrap();
        if matches!(mount, FuelMount::Free { .. }) {
            // the fuel slides until its spring holds the weight's component along the pitched frame
            let expect = mech.fuel.mass * mech.gravity * s.q[PITCH].sin() / 1000.0;
            assert!((s.q[FUEL] - expect).abs() < 1e-6, "fuel {} vs {expect}", s.q[FUEL]);
        }
        let mut springs = SpringDamper::with_preload(&[8e5; 4], &[0.0; 4], &s.strut_length, &s.strut_force);
        let f = equilibrium_free(&v, &Flat, 0.0, &mut springs, &[], &[0.0; NQ]).unwrap();
        for k in 0..NQ {
            assert!((f.q[k] - s.q[k]).abs() < 1e-8, "q[{k}] {} vs {}", f.q[k], s.q[k]);
        }
        let mut sim = Simulation::new(&mech, &Flat, springs).unwrap();
        let f2 = sim.equilibrium_free().unwrap();
        let s2 = sim.equilibrium_at_lengths(&design_lengths(&v)).unwrap();
        for k in 0..NQ {
            assert!((f2.q[k] - s.q[k]).abs() < 1e-8 && (s2.q[k] - s.q[k]).abs() < 1e-12);
        }
        sim.set_static(&s).unwrap();
        sim.run_to(1.0, 1e-3).unwrap();
        for k in 0..NQ {
            assert!((sim.q()[k] - s.q[k]).abs() < 1e-9, "drift q[{k}] {}", sim.q()[k] - s.q[k]);
        }
    }
}

/// Bad data is rejected with an error, not a panic.
#[test]
fn bad_data_is_an_error() {
    let mut mech = VehicleMechanics::ginaf_dakar_2008();
    mech.front.track = 2.3;
    assert!(Vehicle::new(&mech).unwrap_err().contains("track"));
    let mut mech = VehicleMechanics::ginaf_dakar_2008();
    mech.rear.tyre.stiffness = -1.0;
    assert!(Vehicle::new(&mech).is_err());
    let mut mech = VehicleMechanics::ginaf_dakar_2008();
    mech.front.hardpoints.upper_ball_joint = mech.front.hardpoints.lower_ball_joint;
    assert!(Vehicle::new(&mech).is_err());
    let mech = VehicleMechanics::ginaf_dakar_2008();
    let v = Vehicle::new(&mech).unwrap();
    assert!(equilibrium_at_lengths(&v, &Flat, 0.0, &[5.0; 4]).is_err());
    let sim = Simulation::new(&mech, &Flat, SpringDamper::with_preload(&[1.0; 3], &[0.0; 3], &[0.7; 3], &[0.0; 3]));
    assert!(sim.is_err());
}
