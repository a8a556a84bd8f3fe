//! `hydronet diagnose` naming `tank_overflow` on the cascaded tanks: a recording of the circuit
//! with the upper tank overflowing (rim 25 cm, 60 % of the spill into the lower tank), levels
//! with 1 mm of noise, diagnosed from the same circuit with the overflow off and the rim
//! written 2 cm too high (the share of the spill stays the file's 60 %: the engine fits one
//! parameter per effect). The recording is hydronet's own (the independent generator is
//! `refgen`'s); this checks that the catalogue entry attaches to a tank and fits its fields.

mod common;
use hydronet::diagnose::{self, experiment::Experiment, model::CircuitModel, Options};
use hydronet::model::load_circuit;
use hydronet::recording::{Channel, Recording};
use hydronet::sim::{drive_from_recording, simulate, SimOptions};
use hydronet::units::Dim;

#[test]
fn tank_overflow_is_found_with_its_rim() {
    let net = common::root().join("networks/cascaded_tanks_overflow.yaml");
    let c = load_circuit(&net).unwrap_or_else(|r| panic!("{r}"));
    // pump flow: 1024 samples at 4 s, slow swings and steps, overflowing at the peaks
    let time: Vec<f64> = (0..1024).map(|i| 4.0 * i as f64).collect();
    let flow: Vec<f64> = time.iter().enumerate().map(|(i, &t)| (1.0 + 0.6 * (2.0 * std::f64::consts::PI * t / 900.0).sin() + if (i / 96) % 2 == 0 { 0.35 } else { -0.35 }).max(0.0) / 6e4).collect();
    let input = Recording { time: time.clone(), channels: vec![Channel { name: "pump.flow".into(), unit: "L/min".into(), dim: Dim::FLOW, values: flow.clone() }] };
    let (drive, _) = drive_from_recording(&c, &input).unwrap();
    let truth = simulate(&c, &drive, &time, SimOptions::default(), None).unwrap().recording;
    let spill = &truth.channel("upper_tank.q_spill").unwrap().values;
    assert!(spill.iter().filter(|&&s| s > 1e-7).count() > 50, "the recording overflows");
    // 1 mm of noise (a fixed linear congruential sequence, uniform, sd 1 mm)
    let mut state: u64 = 0x2545F4914F6CDD1D;
    let mut noise = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-3 * 12f64.sqrt()
    };
    let mut rec = input.clone();
    for name in ["upper_tank.level", "lower_tank.level"] {
        let v = truth.channel(name).unwrap().values.iter().map(|x| x + noise()).collect();
        rec.channels.push(Channel { name: name.into(), unit: "m".into(), dim: Dim::LENGTH, values: v });
    }
    let d = common::temp_dir("tanks-diagnose");
    rec.write(&d.join("rec.csv")).unwrap();
    let text = format!(
        "experiment: cascaded_overflow\nmodel:\n  circuit: {}\n  set:\n    upper_tank.overflow: false\n    upper_tank.height: 27 cm\nrecording: rec.csv\ndrive: [pump.flow]\noutputs:\n  upper_tank.level: {{ gain: 1, offset: 0 }}\n  lower_tank.level: {{ gain: 1, offset: 0 }}\nsplit: {{ validation_from: 2048 s }}\neffects: all\n",
        net.display()
    );
    let exp = Experiment::load(&common::write(&d, "exp.yaml", &text)).unwrap_or_else(|r| panic!("{r}"));
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let dg = diagnose::diagnose(&exp, &model, &Options { threads: 1, ..Options::default() }).unwrap();
    let r = &dg.report;
    let words = r.words();
    assert!(!r.effects.is_empty(), "{words}");
    let e = &r.effects[0];
    assert_eq!((e.effect.as_str(), e.component.as_str()), ("tank_overflow", "upper_tank"), "{words}");
    let value = |n: &str| e.parameters.iter().find(|p| p.name == n).unwrap_or_else(|| panic!("{n}: {words}")).value;
    // the share stays the model's (0.6, the truth's): the engine fits one parameter per effect
    let h = value("upper_tank.height");
    assert!((h / 0.25 - 1.0).abs() < 0.02, "rim {h} m against 0.25 m\n{words}");
    assert_eq!(r.effects.len(), 1, "nothing else:\n{words}");
    eprintln!("tank_overflow on upper_tank: rim {h:.4} m (truth 0.25)\n{words}");
}
