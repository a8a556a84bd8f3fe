//! Quasi-static damping characteristics of the shipped circuits (thesis figures 5.9-5.10).

mod common;
use hydronet::characterize::{sweep, Motion};
use hydronet::model::load_circuit;

#[test]
fn front_corner_damping_opposes_motion_and_grows_with_speed() {
    let c = load_circuit(&common::root().join("networks/ginaf_front_corner.yaml")).unwrap();
    let s = sweep(&c, Motion::Heave, 1.0, 20).unwrap();
    assert_eq!(s.points.len(), 41);
    let mut prev = f64::NEG_INFINITY;
    for p in &s.points {
        let f = p.damping_force[0];
        // a damper: force along the axis resists the motion (extension positive, compression velocity positive)
        assert!(p.velocity == 0.0 || f * p.velocity > 0.0, "v {} F {f}", p.velocity);
        assert!(f > prev, "damping force must grow with velocity: {f} after {prev} at {}", p.velocity);
        prev = f;
    }
}

#[test]
fn rear_roll_damps_more_than_heave_and_writes_csv_and_svg() {
    let c = load_circuit(&common::root().join("networks/ginaf_rear_axle.yaml")).unwrap();
    let heave = sweep(&c, Motion::Heave, 0.5, 10).unwrap();
    let roll = sweep(&c, Motion::Roll, 0.5, 10).unwrap();
    let at = |s: &hydronet::characterize::Sweep, v: f64| {
        s.points.iter().find(|p| (p.velocity - v).abs() < 1e-12).unwrap().damping_force[0]
    };
    // in roll both chambers of a cylinder push oil through valves: more force for the same speed
    assert!(at(&roll, 0.5) > at(&heave, 0.5), "roll {} heave {}", at(&roll, 0.5), at(&heave, 0.5));
    let dir = common::temp_dir("char");
    roll.write_csv(&dir.join("roll.csv")).unwrap();
    roll.plot_damping(&dir.join("roll.svg"), "roll").unwrap();
    let csv = std::fs::read_to_string(dir.join("roll.csv")).unwrap();
    assert!(csv.starts_with("velocity [m/s],RL.cylinder.damping_force [kN]"));
    assert_eq!(csv.lines().count(), 1 + 21);
    assert!(std::fs::read_to_string(dir.join("roll.svg")).unwrap().starts_with("<svg"));
}
