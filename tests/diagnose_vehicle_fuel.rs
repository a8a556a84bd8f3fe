//! The fuel spring's start from the model (issue 22, item 4): free fuel on a 1 kN/m and on a
//! 20 kN/m spring is found and fitted within 10 %, starting from the catalogue's 100 kN/m
//! and the model's own starts (`Model::starts`: a grid and `m (2 pi f)^2` of the recording's
//! strongest frequency), each scored switched on where it starts.
//!
//! The recordings are made here (the shipped truck with its fuel free, on the ramp at 77 km/h,
//! 6 s, validated from 4 s): with the issue-15 truck a 1 kN/m slide moves the channels by
//! about one noise level at the suite's 40 dB and a 20 kN/m one by a fifth of it
//! (`cargo run --release --example make_vehicle_suite -- iso_fuel_slosh --probe`: 0.6-1.4), so
//! these use 60 dB (a 0.1 % noise), where both are seen. Minutes:
//! `cargo test --release --test diagnose diagnose_vehicle_fuel:: -- --ignored --nocapture`.

use hydronet::diagnose::experiment::{Experiment, Output, Validation};
use hydronet::diagnose::model::{Model, Setting};
use hydronet::diagnose::{self, Options};
use hydronet::recording::noise::Noise;
use hydronet::recording::{Channel, Recording};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

/// Compared channels: (name, undisclosed gain, offset SI), as the vehicle suite's.
const SENSORS: &[(&str, f64, f64)] = &[
    ("FL.x", 0.83, 0.004),
    ("FR.x", 1.17, -0.003),
    ("RL.x", 0.91, 0.002),
    ("RR.x", 1.08, -0.005),
    ("FL.accumulator.p", 1.21, 3e5),
    ("RL.accumulator.p", 0.88, -2e5),
];

fn fuel_case(stiffness: f64, seed: u64) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let vehicle_path = root.join("vehicles/ginaf_dakar_2008.yaml");
    let road_path = root.join("roads/ramp.yaml");
    let load = || {
        let v = hydronet::vehicle::load_vehicle(&vehicle_path).unwrap();
        let road = hydronet::road::load_road(&road_path).unwrap();
        VehicleDiagModel::new(v, road, road_path.clone(), Some(77.0 / 3.6), vec![]).unwrap()
    };
    // the "measured" run: the truth simulated by its own model instance
    let time: Vec<f64> = (0..=1500).map(|i| i as f64 * 0.004).collect();
    let truth = load()
        .simulate(
            &[Setting::num("fuel.mode", 1.0), Setting::num("fuel.stiffness", stiffness)],
            &Recording { time: time.clone(), channels: vec![] },
        )
        .unwrap();
    let mut noise = Noise(seed);
    let mut rec = Recording { time, channels: vec![] };
    let mut outputs = Vec::new();
    for (name, gain, offset) in SENSORS {
        let ch = truth.channel(name).unwrap();
        let clean: Vec<f64> = ch.values.iter().map(|v| gain * v + offset).collect();
        let sigma = 1e-3 * hydronet::diagnose::regimes::std_dev(&clean); // 60 dB
        rec.channels.push(Channel {
            name: name.to_string(),
            unit: ch.unit.clone(),
            dim: ch.dim,
            values: clean.iter().map(|v| v + sigma * noise.normal()).collect(),
        });
        outputs.push(Output { gain: None, offset: None, noise: Some(sigma), ..Output::calibrated(*name) });
    }
    let exp = Experiment {
        name: format!("ramp_fuel_{stiffness}"),
        description: "free fuel on the ramp".into(),
        path: root.join("ramp_fuel.yaml"),
        circuit: vehicle_path.clone(),
        road: Some(road_path.clone()),
        speed: Some(77.0 / 3.6),
        settings: vec![],
        recording_path: root.join("ramp_fuel.csv"),
        recording: rec,
        drive: None,
        outputs,
        parameters: vec![],
        validation: Validation::From(4.0),
        effects: Some(vec!["fuel_slosh".into()]),
    };
    let model = load();
    let d = diagnose::diagnose(&exp, &model, &Options::default()).unwrap();
    let r = &d.report;
    println!(
        "{} N/m: {:?}, {} simulations, {:.1} s",
        stiffness,
        r.effects.iter().map(|e| (e.effect.clone(), e.parameters[0].value, e.parameters[0].start)).collect::<Vec<_>>(),
        r.simulations,
        r.seconds
    );
    assert_eq!(r.effects.len(), 1, "{}", r.words());
    let e = &r.effects[0];
    assert_eq!((e.effect.as_str(), e.component.as_str()), ("fuel_slosh", "fuel"), "{}", r.words());
    let k = e.parameters[0].value;
    assert!((k / stiffness - 1.0).abs() < 0.10, "fuel.stiffness {k} against the truth {stiffness}\n{}", r.words());
}

#[test]
#[ignore = "minutes: cargo test --release --test diagnose diagnose_vehicle_fuel:: -- --ignored --nocapture"]
fn a_1_kn_per_m_fuel_spring_is_reached() {
    fuel_case(1.0e3, 0x5eed_f001);
}

#[test]
#[ignore = "minutes: cargo test --release --test diagnose diagnose_vehicle_fuel:: -- --ignored --nocapture"]
fn a_20_kn_per_m_fuel_spring_is_reached() {
    fuel_case(20.0e3, 0x5eed_f020);
}
