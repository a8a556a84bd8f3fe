//! `hydronet diagnose` naming `tank_overflow` on the cascaded tanks: a recording of the circuit
//! with the upper tank overflowing (rim 25 cm, 60 % of the spill into the lower tank), levels
//! with 1 mm of noise, diagnosed from the same circuit with the overflow off and the rim
//! written 2 cm too high; the effect fits the rim and the share of the spill. The recording is
//! hydronet's own; the independent generator's cases (`refgen/tanks.py`,
//! `experiments/independent/tanks_*`) follow, diagnosed from the Torricelli circuit.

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
    let flow: Vec<f64> = time
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            (1.0 + 0.6 * (2.0 * std::f64::consts::PI * t / 900.0).sin() + if (i / 96) % 2 == 0 { 0.35 } else { -0.35 })
                .max(0.0)
                / 6e4
        })
        .collect();
    let input = Recording {
        time: time.clone(),
        channels: vec![Channel {
            name: "pump.flow".into(),
            unit: "L/min".into(),
            dim: Dim::FLOW,
            values: flow.clone(),
        }],
    };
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
    // both fitted: the rim from the level the simulated tank exceeds a tenth of the time, the
    // share from the file's (here the truth's) 0.6
    let h = value("upper_tank.height");
    assert!((h / 0.25 - 1.0).abs() < 0.02, "rim {h} m against 0.25 m\n{words}");
    let share = value("upper_tank.overflow_fraction");
    assert!((share / 0.6 - 1.0).abs() < 0.05, "share {share} against 0.6\n{words}");
    assert_eq!(r.effects.len(), 1, "nothing else:\n{words}");
    eprintln!("tank_overflow on upper_tank: rim {h:.4} m (truth 0.25), share {share:.4} (0.6)\n{words}");
}

/// The independent generator's tanks cases (refgen/tanks.py: its own integrator, a 0.1 m
/// weir crest where hydronet's default spills all round, a zero-order-hold input), diagnosed
/// from the Torricelli circuit `networks/cascaded_tanks.yaml` as the experiments write them.
fn independent(case: &str) -> (hydronet::diagnose::report::Report, serde_json::Value, f64) {
    let root = common::root();
    let exp =
        Experiment::load(&root.join(format!("experiments/independent/{case}.yaml"))).unwrap_or_else(|r| panic!("{r}"));
    let model = CircuitModel::load(&exp.circuit, exp.settings.clone()).unwrap();
    let dg = diagnose::diagnose(&exp, &model, &Options { threads: 1, ..Options::default() }).unwrap();
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join(format!("recordings/independent/truth/{case}.json"))).unwrap(),
    )
    .unwrap();
    // the test record's measured spread, V: NRMSE times it is the RMS simulation error in volts
    let test = Recording::read(&root.join(format!("recordings/independent/{case}_test.csv"))).unwrap();
    let y = &test.channel("lower.p").unwrap().values;
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    (dg.report, truth, sd)
}

fn truth_value(t: &serde_json::Value, parameter: &str) -> f64 {
    t["effects"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["parameter"] == parameter)
        .unwrap_or_else(|| panic!("{parameter} in the truth"))["value"]
        .as_f64()
        .unwrap()
}

#[test]
fn diagnose_names_tank_overflow_and_sensor_saturation_on_the_independent_benchmark_tanks() {
    let (r, truth, sd) = independent("tanks_benchmark");
    let words = r.words();
    let ids: Vec<(&str, &str)> = r.effects.iter().map(|e| (e.effect.as_str(), e.component.as_str())).collect();
    assert_eq!(ids.len(), 2, "the two hidden effects and nothing else: {ids:?}\n{words}");
    assert!(
        ids.contains(&("tank_overflow", "upper")) && ids.contains(&("sensor_saturation", "lower.p")),
        "{ids:?}\n{words}"
    );
    let param = |id: &str, name: &str| {
        r.effects
            .iter()
            .find(|e| e.effect == id)
            .unwrap()
            .parameters
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("{name}\n{words}"))
            .value
    };
    let (rim, share) = (param("tank_overflow", "upper.height"), param("tank_overflow", "upper.overflow_fraction"));
    let (rim_t, share_t) = (truth_value(&truth, "upper.height"), truth_value(&truth, "upper.overflow_fraction"));
    assert!((rim / rim_t - 1.0).abs() < 0.1, "rim {rim} m against {rim_t} m\n{words}");
    assert!((share / share_t - 1.0).abs() < 0.1, "share {share} against {share_t}\n{words}");
    let clip = param("sensor_saturation", "lower.p.saturation_max");
    let clip_t = truth_value(&truth, "lower.p.saturation");
    assert!((clip / clip_t - 1.0).abs() < 0.1, "clip {clip} V against {clip_t} V\n{words}");
    // the final model reaches the noise floor of the test record (Cascaded Tanks' figure of
    // merit: RMS simulation error on the test record, in volts)
    let (before, after) = (r.baseline.nrmse["lower.p"].validation, r.final_nrmse["lower.p"]);
    let floor = r.baseline.nrmse["lower.p"].noise_floor;
    assert!(after < 1.3 * floor, "final test NRMSE {after} against the floor {floor}\n{words}");
    eprintln!(
        "tanks_benchmark: rim {rim:.4} m (truth {rim_t}), share {share:.4} ({share_t}), clip {clip:.4} V ({clip_t}); test RMS error {:.4} V from the Torricelli circuit's {:.4} V (noise {:.4} V)",
        after * sd,
        before * sd,
        floor * sd
    );
}

#[test]
fn the_other_independent_tanks_cases_get_their_own_effect_and_nothing_else() {
    for (case, want) in [
        ("tanks_overflow", Some("tank_overflow")),
        ("tanks_saturation", Some("sensor_saturation")),
        ("tanks_clean", None),
    ] {
        let (r, truth, sd) = independent(case);
        let words = r.words();
        let ids: Vec<&str> = r.effects.iter().map(|e| e.effect.as_str()).collect();
        assert_eq!(ids, want.into_iter().collect::<Vec<_>>(), "{case}\n{words}");
        if want == Some("tank_overflow") {
            let p = &r.effects[0].parameters;
            for (name, v) in [("upper.height", p[0].value), ("upper.overflow_fraction", p[1].value)] {
                assert_eq!(p.iter().find(|x| x.name == name).map(|x| x.value), Some(v));
                let t = truth_value(&truth, name);
                assert!((v / t - 1.0).abs() < 0.1, "{case}: {name} {v} against {t}\n{words}");
            }
        }
        eprintln!(
            "{case}: {ids:?}, test RMS error {:.4} V (Torricelli {:.4} V)",
            r.final_nrmse["lower.p"] * sd,
            r.baseline.nrmse["lower.p"].validation * sd
        );
    }
}
