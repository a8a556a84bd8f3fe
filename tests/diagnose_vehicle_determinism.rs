//! A vehicle diagnosis gives the same answer on identical input whatever the thread count and
//! whatever ran before in the process (issues 16 and 22): the manifolds' tables, kept between
//! simulations and shared by the threads in turn, hold the same numbers whichever simulation
//! filled them (`src/network/tabulated.rs`, "Blocks").

use hydronet::diagnose::{self, experiment::Experiment, Options};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The diagnosis of `case` on `threads` workers: its JSON report without the wall time, and
/// the simulations it spent.
fn diagnose_json(case: &str, threads: usize) -> (serde_json::Value, usize) {
    let exp = Experiment::load(&root().join(format!("experiments/{case}.yaml"))).unwrap_or_else(|r| panic!("{r}"));
    let road_path = exp.road.clone().expect("a vehicle experiment names its road");
    let v = hydronet::vehicle::load_vehicle(&exp.circuit).unwrap();
    let road = hydronet::road::load_road(&road_path).unwrap();
    let model = VehicleDiagModel::new(v, road, road_path, exp.speed, exp.settings.clone()).unwrap();
    let d = diagnose::diagnose(&exp, &model, &Options { threads, ..Options::default() }).unwrap();
    let mut j: serde_json::Value = serde_json::from_str(&d.report.json()).unwrap();
    j.as_object_mut().unwrap().remove("seconds");
    (j, d.report.simulations)
}

#[test]
fn a_vehicle_diagnosis_gives_the_same_json_on_1_and_2_threads() {
    let (two, n2) = diagnose_json("vehicle_friction", 2);
    let (one, n1) = diagnose_json("vehicle_friction", 1);
    assert_eq!(n1, n2);
    assert!(one == two, "1 thread:\n{one:#}\n2 threads:\n{two:#}");
    // it found something (the comparison is not between two empty reports)
    assert!(!one["effects"].as_array().unwrap().is_empty(), "{one:#}");
}

#[test]
fn the_flagship_diagnosis_takes_the_same_simulations_twice() {
    let (a, na) = diagnose_json("flagship_ramp_77kmh", Options::default().threads);
    let (b, nb) = diagnose_json("flagship_ramp_77kmh", Options::default().threads);
    assert_eq!(na, nb, "simulation counts differ");
    assert!(a == b, "first:\n{a:#}\nsecond:\n{b:#}");
}
