//! Regenerate the diagnosis proof suite: `cargo run --release --example make_recordings`.
//!
//! Each case simulates a GINAF circuit with hydronet itself, a known effect switched on,
//! driven by a synthetic cylinder displacement record; the compared channels then get a
//! sensor model (undisclosed gains that conceal the scale, offsets) and white noise at about
//! 40 dB signal-to-noise (noise standard deviation 1 % of the channel's own). It writes
//! - `recordings/CASE.csv`: the drive (noise-free displacement, as the box's input) and the
//!   "measured" outputs;
//! - `experiments/CASE.yaml`: the experiment `hydronet diagnose` reads (the baseline model,
//!   which lacks the effect);
//! - `recordings/truth/CASE.json`: the hidden truth (effects, sensor factors, noise), which
//!   `diagnose` never reads; only the tests compare against it.

use hydronet::diagnose::model::{CircuitModel, Model, Setting};
use hydronet::recording::{Channel, Recording};
use hydronet::sim::Signal;
use hydronet::units::Dim;
use std::path::Path;

use hydronet::recording::noise::Noise;

/// One compared channel: name, gain, offset (SI), concealed (gain free in the experiment).
struct Sensor {
    name: String,
    gain: f64,
    offset: f64,
    /// In the experiment: gain free?
    gain_free: bool,
    /// In the experiment: offset free?
    offset_free: bool,
    /// In the experiment: the stated tolerance of a calibrated sensor (`gain_tolerance: 0.1`),
    /// when the user suspects it more than the default 2 % / 1 % of range allow.
    tolerance: Option<&'static str>,
}

struct Case {
    name: &'static str,
    description: &'static str,
    circuit: &'static str,
    cylinders: Vec<&'static str>,
    /// Settings of the truth (on top of the file).
    truth: Vec<Setting>,
    /// Settings of the baseline the experiment hands to diagnose.
    baseline: Vec<Setting>,
    /// The effects hidden (for the truth file): (effect id, component, parameter, value).
    hidden: Vec<(&'static str, String, String, f64)>,
    sensors: Vec<Sensor>,
    uncertain: Vec<(String, f64, f64)>,
    duration: f64,
    validation_from: f64,
    seed: u64,
    /// Amplitude (m), duration (s) and first start time (s) of the ramp-like events of the
    /// drive.
    event: (f64, f64, f64),
}

fn corner_sensors(prefix: &str, k: usize) -> Vec<Sensor> {
    // undisclosed factors, as the thesis conceals its data
    let g = [0.8173, 1.2391, 0.9127, 1.1043][k % 4];
    vec![
        Sensor {
            name: format!("{prefix}piston.p"),
            gain: g,
            offset: 1.7e5,
            gain_free: true,
            offset_free: true,
            tolerance: None,
        },
        Sensor {
            name: format!("{prefix}accumulator.p"),
            gain: 1.0 / g,
            offset: -2.3e5,
            gain_free: true,
            offset_free: true,
            tolerance: None,
        },
        Sensor {
            name: format!("{prefix}cylinder.F"),
            gain: 1.0,
            offset: 350.0,
            gain_free: false,
            offset_free: true,
            tolerance: None,
        },
    ]
}

fn drive(t: f64, k: usize, duration: f64, event: (f64, f64, f64)) -> f64 {
    // two sines and two ramp-like events per cylinder, shifted per corner
    let ph = k as f64 * 0.7;
    let ev =
        |a: f64, t0: f64| Signal::Event { amplitude: a * event.0 / 0.04, time: t0, duration: event.1 }.eval(t, t).0;
    0.045 * (2.0 * std::f64::consts::PI * 1.3 * t + ph).sin()
        + 0.015 * (2.0 * std::f64::consts::PI * 3.1 * t + 1.0 + ph).sin()
        + ev(0.04, event.2 + 0.1 * k as f64)
        + ev(0.04, duration - 0.75 + 0.1 * k as f64)
        + ev(-0.03, 0.45 * duration)
}

fn corner(
    name: &'static str,
    description: &'static str,
    truth: Vec<Setting>,
    hidden: Vec<(&'static str, String, String, f64)>,
    seed: u64,
) -> Case {
    Case {
        name,
        description,
        circuit: "networks/ginaf_front_corner.yaml",
        cylinders: vec!["cylinder"],
        truth,
        baseline: vec![],
        hidden,
        sensors: corner_sensors("", 0),
        uncertain: vec![("manifold.accumulator_hose.friction_scale".into(), 0.5, 2.0)],
        duration: 3.0,
        validation_from: 2.0,
        seed,
        event: (0.04, 0.3, 0.45),
    }
}

fn cases() -> Vec<Case> {
    let mut v = vec![
        corner("corner_none", "front corner, no hidden effect: the diagnosis must find nothing", vec![], vec![], 1),
        corner("corner_polytropic", "front corner, accumulator gas exponent 1.40 where the model has 1.2", vec![Setting::num("accumulator.polytropic_exponent", 1.40)], vec![("polytropic_exponent", "accumulator".into(), "accumulator.polytropic_exponent".into(), 1.40)], 2),
        corner("corner_precharge", "front corner, gas precharge 40 bar where the model has 50 bar", vec![Setting::num("accumulator.precharge_pressure", 40e5)], vec![("gas_precharge", "accumulator".into(), "accumulator.precharge_pressure".into(), 40e5)], 3),
        {
            // the accumulator hose is not uncertain here: with the plunger cylinders (issue 15)
            // it carries the stamp flow, 0.92 of the piston port's, so a calibrated hose
            // absorbs any piston-port loss (the two are not identifiable from these sensors)
            let mut c = corner("corner_tubing", "front corner, the piston-port elbow loses four times what the model says (k 3.06 for 0.764)", vec![Setting::num("manifold.piston_port.k", 3.057)], vec![("tubing_loss", "manifold.piston_port".into(), "manifold.piston_port.k".into(), 3.057)], 4);
            c.uncertain = vec![];
            c
        },
        corner("corner_check_crack", "front corner, the compression routing check valve cracks at 4 bar (model 0.05 bar)", vec![Setting::num("manifold.compression_check.crack_pressure", 4e5)], vec![("check_valve_crack", "manifold.compression_check".into(), "manifold.compression_check.crack_pressure".into(), 4e5)], 5),
        corner("corner_friction", "front corner, 2 kN Coulomb friction in the cylinder (model: none)", vec![Setting::num("cylinder.friction_force", 2000.0)], vec![("coulomb_friction", "cylinder".into(), "cylinder.friction_force".into(), 2000.0)], 6),
        corner(
            "corner_two",
            "front corner, two hidden effects: gas exponent 1.40 and 2 kN cylinder friction",
            vec![Setting::num("accumulator.polytropic_exponent", 1.40), Setting::num("cylinder.friction_force", 2000.0)],
            vec![("polytropic_exponent", "accumulator".into(), "accumulator.polytropic_exponent".into(), 1.40), ("coulomb_friction", "cylinder".into(), "cylinder.friction_force".into(), 2000.0)],
            8,
        ),
        corner(
            "corner_three",
            "front corner, three hidden effects: gas exponent 1.40, 2 kN cylinder friction and a compression check valve cracking at 4 bar",
            vec![Setting::num("accumulator.polytropic_exponent", 1.40), Setting::num("cylinder.friction_force", 2000.0), Setting::num("manifold.compression_check.crack_pressure", 4e5)],
            vec![
                ("polytropic_exponent", "accumulator".into(), "accumulator.polytropic_exponent".into(), 1.40),
                ("coulomb_friction", "cylinder".into(), "cylinder.friction_force".into(), 2000.0),
                ("check_valve_crack", "manifold.compression_check".into(), "manifold.compression_check.crack_pressure".into(), 4e5),
            ],
            13,
        ),
    ];
    let mut c = corner("corner_snubber", "front corner, 60 kN s/m position-dependent damping near the ends of stroke (model: none); large events reach the band", vec![Setting::num("cylinder.snubber_damping", 60e3)], vec![("position_dependent_damping", "cylinder".into(), "cylinder.snubber_damping".into(), 60e3)], 7);
    // the first event's peak on a crest of the sine, so the estimation part reaches the band
    c.event = (0.10, 0.3, 0.81);
    v.push(c);
    // the relief valve's overshoot missing from the model. Since issue 15 the type-2 valve
    // opens as under fast flow variation (table 4.2) and the extension relief valve carries
    // the rod flow of the shipped corner, so the case runs the shipped corner (before: a
    // 100 mm-bore variant) with fast events; since session 7 the shipped type-2 valve is at
    // 600 mA (twice the opening), which keeps the relief valve shut in these events, so the
    // case sets it to 400 mA (truth and model alike)
    let variant = [Setting::num("manifold.extension.nc2.current", 0.4)];
    let mut truth = variant.to_vec();
    truth.push(Setting::flag("manifold.compression.prv4.overshoot", false));
    let mut c = corner(
        "corner_overshoot",
        "front corner: the extension relief valve overshoots (the component's K and tau) but the model has the overshoot off; fast events open it",
        truth,
        vec![("valve_overshoot", "manifold.extension.prv5".into(), "manifold.extension.prv5.overshoot_gain".into(), PRV5_GAIN)],
        9,
    );
    c.event = (0.07, 0.22, 0.45);
    c.baseline = variant.to_vec();
    c.baseline.push(Setting::flag("manifold.compression.prv4.overshoot", false));
    c.baseline.push(Setting::flag("manifold.extension.prv5.overshoot", false));
    v.push(c);
    // a sensor offset alone: the accumulator sensor is calibrated (gain 1, offset 0 fixed)
    let mut c = corner(
        "corner_offset",
        "front corner, the calibrated accumulator pressure sensor reads 3 bar high; no physics missing",
        vec![],
        vec![("sensor_offset", "accumulator.p".into(), "accumulator.p.offset".into(), 3e5)],
        10,
    );
    // the user suspects this sensor: its stated offset tolerance (5 bar) lets a sensor effect
    // reach 3 bar (the default, 1 % of the range, would not: tests/diagnose_honesty.rs)
    c.sensors[1] = Sensor {
        name: "accumulator.p".into(),
        gain: 1.0,
        offset: 3e5,
        gain_free: false,
        offset_free: false,
        tolerance: Some("offset_tolerance: 5 bar"),
    };
    v.push(c);
    let mut c = corner(
        "corner_gain",
        "front corner, the load cell reads 8 % high; no physics missing",
        vec![],
        vec![("sensor_gain", "cylinder.F".into(), "cylinder.F.gain".into(), 1.08)],
        11,
    );
    c.sensors[2].gain = 1.08;
    // the load cell is suspect: a stated gain tolerance of 10 % (the default 2 % would not
    // reach 8 %: tests/diagnose_honesty.rs)
    c.sensors[2].tolerance = Some("gain_tolerance: 0.1");
    v.push(c);
    // the whole isolated suspension box
    let mut sensors = Vec::new();
    for (k, p) in ["FL.", "FR.", "RL.", "RR."].iter().enumerate() {
        sensors.extend(corner_sensors(p, k));
    }
    v.push(Case {
        name: "box_tubing",
        description: "isolated suspension box (four corners, rear roll compensator), the FR piston-port elbow loses four times what the model says",
        circuit: "networks/ginaf_suspension_box.yaml",
        cylinders: vec!["FL.cylinder", "FR.cylinder", "RL.cylinder", "RR.cylinder"],
        truth: vec![Setting::num("FR.manifold.piston_port.k", 3.057)],
        baseline: vec![],
        hidden: vec![("tubing_loss", "FR.manifold.piston_port".into(), "FR.manifold.piston_port.k".into(), 3.057)],
        sensors,
        uncertain: vec![],
        // shorter than the corner cases: a box simulation costs about 15 times a corner's
        duration: 2.4,
        validation_from: 1.6,
        seed: 12,
        event: (0.04, 0.3, 0.45),
    });
    v
}

/// `overshoot_gain` of components/prv5.yaml.
const PRV5_GAIN: f64 = 0.59855;

fn yaml_value(s: &Setting) -> String {
    if s.flag {
        (s.value != 0.0).to_string()
    } else {
        format!("{}", s.value)
    }
}

fn main() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(root.join("recordings/truth")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(root.join("experiments")).map_err(|e| e.to_string())?;
    let only: Vec<String> = std::env::args().skip(1).collect();
    for case in cases() {
        if !only.is_empty() && !only.iter().any(|o| o == case.name) {
            continue;
        }
        let dt = 0.002;
        let n = (case.duration / dt).round() as usize;
        let time: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
        let mut rec = Recording { time: time.clone(), channels: vec![] };
        for (k, c) in case.cylinders.iter().enumerate() {
            rec.channels.push(Channel {
                name: format!("{c}.x"),
                unit: "mm".into(),
                dim: Dim::LENGTH,
                values: time
                    .iter()
                    .map(|t| drive(*t, k, case.duration, case.event) - drive(0.0, k, case.duration, case.event))
                    .collect(),
            });
        }
        // round the drive as the file stores it, so the truth sees what diagnose will read
        let tmp = std::env::temp_dir().join(format!("hydronet_drive_{}.csv", case.name));
        rec.write(&tmp).map_err(|e| e.to_string())?;
        let rec = Recording::read(&tmp).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(&tmp);
        let model = CircuitModel::load(&root.join(case.circuit), case.truth.clone())?;
        let sim = model.simulate(&[], &rec)?;
        let mut out = rec.clone();
        let mut noise = Noise(case.seed.wrapping_mul(0x2545F4914F6CDD1D));
        let mut truth_sensors = Vec::new();
        for s in &case.sensors {
            let ch = sim.channel(&s.name).ok_or_else(|| format!("{}: no channel {}", case.name, s.name))?;
            let clean: Vec<f64> = ch.values.iter().map(|v| s.gain * v + s.offset).collect();
            let sd = hydronet::diagnose::regimes::std_dev(&clean);
            let sigma = 0.01 * sd; // 40 dB
            let values = clean.iter().map(|v| v + sigma * noise.normal()).collect();
            out.channels.push(Channel { name: s.name.clone(), unit: ch.unit.clone(), dim: ch.dim, values });
            truth_sensors
                .push(serde_json::json!({ "channel": s.name, "gain": s.gain, "offset": s.offset, "noise": sigma }));
        }
        let rec_path = root.join(format!("recordings/{}.csv", case.name));
        out.write(&rec_path).map_err(|e| e.to_string())?;
        let truth = serde_json::json!({
            "case": case.name,
            "description": case.description,
            "effects": case.hidden.iter().map(|(e, c, p, v)| serde_json::json!({ "effect": e, "component": c, "parameter": p, "value": v })).collect::<Vec<_>>(),
            "truth_settings": case.truth.iter().map(|s| serde_json::json!({ "name": s.name, "value": s.value, "flag": s.flag })).collect::<Vec<_>>(),
            "sensors": truth_sensors,
            "snr_db": 40.0,
        });
        std::fs::write(
            root.join(format!("recordings/truth/{}.json", case.name)),
            serde_json::to_string_pretty(&truth).map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string())?;
        // the experiment
        let mut y = String::new();
        y.push_str(&format!(
            "# Generated by `cargo run --release --example make_recordings` (examples/make_recordings.rs).\n# {}\n",
            case.description
        ));
        y.push_str(&format!(
            "experiment: {}\ndescription: \"{}\"\nmodel:\n  circuit: ../{}\n",
            case.name, case.description, case.circuit
        ));
        if !case.baseline.is_empty() {
            y.push_str("  set:\n");
            for s in &case.baseline {
                y.push_str(&format!("    {}: {}\n", s.name, yaml_value(s)));
            }
        }
        y.push_str(&format!("recording: ../recordings/{}.csv\n", case.name));
        y.push_str(&format!(
            "drive: [{}]\n",
            case.cylinders.iter().map(|c| format!("{c}.x")).collect::<Vec<_>>().join(", ")
        ));
        y.push_str("outputs:\n");
        for s in &case.sensors {
            let unit = if s.name.ends_with(".F") { "N" } else { "Pa" };
            let g = if s.gain_free { "free".to_string() } else { "1".to_string() };
            let o = if s.offset_free { "free".to_string() } else { format!("0 {unit}") };
            let tol = s.tolerance.map(|t| format!(", {t}")).unwrap_or_default();
            y.push_str(&format!("  {}: {{ gain: {g}, offset: {o}{tol} }}\n", s.name));
        }
        if !case.uncertain.is_empty() {
            y.push_str("parameters:\n");
            for (n, a, b) in &case.uncertain {
                y.push_str(&format!("  {n}: {{ min: {a}, max: {b} }}\n"));
            }
        }
        y.push_str(&format!("split: {{ validation_from: {} s }}\neffects: all\n", case.validation_from));
        std::fs::write(root.join(format!("experiments/{}.yaml", case.name)), y).map_err(|e| e.to_string())?;
        println!("{}: {} samples, {} outputs", case.name, time.len(), case.sensors.len());
    }
    Ok(())
}
