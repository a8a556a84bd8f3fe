//! The flagship diagnosis case, thesis chapter 6 itself: a "measured" ramp test at 77 km/h
//! from a truck with cylinder friction, position-dependent damping (snubbing), stiffer tyres
//! and more frame inertia, to be diagnosed against the baseline of section 6.1.
//!
//! `cargo run --release --example make_flagship` writes
//! - `recordings/flagship_ramp_77kmh.csv`: the four cylinder displacements and the four
//!   accumulator pressures as "measured": each channel scaled by an undisclosed factor (the
//!   thesis's concealment), offset, with white noise at 40 dB signal-to-noise;
//! - `recordings/truth/flagship_ramp_77kmh.json`: the hidden truth, never read by `diagnose`;
//! - `experiments/flagship_ramp_77kmh.yaml`: the experiment (baseline = the shipped truck);
//! - the same for four single-effect cases on 4 s of the ramp (`vehicle_friction`,
//!   `vehicle_inertia`, `vehicle_tyre`, `vehicle_snubbing`).
//! `-- --probe` prints how much each hidden effect alone moves the outputs instead.

use hydronet::diagnose::model::{Model, Setting};
use hydronet::recording::{Channel, Recording};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

use hydronet::recording::noise::Noise;

/// The hidden effects of the flagship: (catalogue id, component, parameter, value).
const HIDDEN: &[(&str, &str, &str, f64)] = &[
    ("coulomb_friction", "front.cylinders", "front.cylinders.friction_force", 2000.0),
    ("coulomb_friction", "rear.cylinders", "rear.cylinders.friction_force", 1000.0),
    ("position_dependent_damping", "front.cylinders", "front.cylinders.snubber_damping", 150e3),
    ("tyre_stiffness", "front.tyre", "front.tyre.stiffness", 900e3),
    ("tyre_stiffness", "rear.tyre", "rear.tyre.stiffness", 900e3),
    ("chassis_inertia", "chassis", "chassis.inertia_scale", 2.0),
];

/// Single-effect cases the test suite runs: the same truck, the same concealed sensors, 4 s
/// of the ramp (validated on its last 1.5 s), one vehicle effect of the catalogue hidden in
/// each: (case, description, hidden effect).
const SINGLE: &[(&str, &str, (&str, &str, &str, f64))] = &[
    (
        "vehicle_friction",
        "the ramp at 77 km/h, 4 s: the front cylinders' 2 kN Coulomb friction hidden",
        ("coulomb_friction", "front.cylinders", "front.cylinders.friction_force", 2000.0),
    ),
    (
        "vehicle_inertia",
        "the ramp at 77 km/h, 4 s: twice the frame inertia hidden",
        ("chassis_inertia", "chassis", "chassis.inertia_scale", 2.0),
    ),
    (
        "vehicle_tyre",
        "the ramp at 77 km/h, 4 s: 900 kN/m rear tyres hidden (baseline 600)",
        ("tyre_stiffness", "rear.tyre", "rear.tyre.stiffness", 900e3),
    ),
    (
        "vehicle_snubbing",
        "the ramp at 77 km/h, 4 s: 150 kN s/m snubbing at the front cylinders' ends of stroke hidden",
        ("position_dependent_damping", "front.cylinders", "front.cylinders.snubber_damping", 150e3),
    ),
];

/// Compared channels: (name, undisclosed gain, offset SI).
const SENSORS: &[(&str, f64, f64)] = &[
    ("FL.x", 0.83, 0.004),
    ("FR.x", 1.17, -0.003),
    ("RL.x", 0.91, 0.002),
    ("RR.x", 1.08, -0.005),
    ("FL.accumulator.p", 1.21, 3e5),
    ("RL.accumulator.p", 0.88, -2e5),
];

fn main() -> Result<(), String> {
    let probe = std::env::args().any(|a| a == "--probe");
    make("flagship_ramp_77kmh", "thesis chapter 6: the ramp at 77 km/h, a truck with cylinder friction, snubbing at the front, 900 kN/m tyres and twice the frame inertia; validated on a second run at 60 km/h", HIDDEN, 6.0, Split::Run(60.0), probe)?;
    if !probe {
        for (case, description, hidden) in SINGLE {
            make(case, description, &[*hidden], 4.0, Split::From(2.5), false)?;
        }
    }
    Ok(())
}

/// The held-out part: a time split, or a second run of the same truck at another speed, km/h.
#[derive(Clone, Copy)]
enum Split {
    From(f64),
    Run(f64),
}

/// The "measured" recording of the truth over `time`, driven at `speed` (km/h) when given
/// (as a recorded `speed` channel), through the concealing sensors.
fn measured(
    model: &VehicleDiagModel,
    truth: &[Setting],
    time: &[f64],
    speed: Option<f64>,
    seed: u64,
) -> Result<(Recording, Vec<serde_json::Value>), String> {
    let mut base = Recording { time: time.to_vec(), channels: vec![] };
    if let Some(v) = speed {
        base.channels.push(Channel {
            name: "speed".into(),
            unit: "km/h".into(),
            dim: hydronet::units::Dim::VELOCITY,
            values: vec![v / 3.6; time.len()],
        });
    }
    let full = model.simulate(truth, &base)?;
    let mut out = base.clone();
    let mut noise = Noise(seed);
    let mut sensors = Vec::new();
    for (name, gain, offset) in SENSORS {
        let ch = full.channel(name).ok_or_else(|| format!("no channel {name}"))?;
        let clean: Vec<f64> = ch.values.iter().map(|v| gain * v + offset).collect();
        let sigma = 0.01 * hydronet::diagnose::regimes::std_dev(&clean); // 40 dB
        out.channels.push(Channel {
            name: name.to_string(),
            unit: ch.unit.clone(),
            dim: ch.dim,
            values: clean.iter().map(|v| v + sigma * noise.normal()).collect(),
        });
        sensors.push(
            serde_json::json!({ "channel": name, "gain": gain, "offset": offset, "noise": sigma, "speed_kmh": speed }),
        );
    }
    Ok((out, sensors))
}

fn make(
    case: &str,
    description: &str,
    hidden: &[(&str, &str, &str, f64)],
    duration: f64,
    split: Split,
    probe: bool,
) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let vehicle =
        hydronet::vehicle::load_vehicle(&root.join("vehicles/ginaf_dakar_2008.yaml")).map_err(|r| r.to_string())?;
    let road_path = root.join("roads/ramp.yaml");
    let road = hydronet::road::load_road(&road_path).map_err(|r| r.to_string())?;
    let truth: Vec<Setting> = hidden.iter().map(|h| Setting::num(h.2, h.3)).collect();
    let model = VehicleDiagModel::new(vehicle, road, road_path.clone(), Some(77.0 / 3.6), vec![])?;
    let dt = 0.004;
    let time: Vec<f64> = (0..=(duration / dt).round() as usize).map(|i| i as f64 * dt).collect();
    if probe {
        let base = Recording { time: time.clone(), channels: vec![] };
        let full = model.simulate(&truth, &base)?;
        let none = model.simulate(&[], &base)?;
        let d = |a: &Recording, b: &Recording, n: &str| {
            let (x, y) = (&a.channel(n).unwrap().values, &b.channel(n).unwrap().values);
            let sd = hydronet::diagnose::regimes::std_dev(y);
            (x.iter().zip(y.iter()).map(|(p, q)| (p - q) * (p - q)).sum::<f64>() / x.len() as f64).sqrt() / sd
        };
        println!(
            "all hidden effects vs baseline: FL.x {:.3}, RL.x {:.3} (NRMSE of the difference)",
            d(&full, &none, "FL.x"),
            d(&full, &none, "RL.x")
        );
        for h in hidden {
            let one = model.simulate(&[Setting::num(h.2, h.3)], &base)?;
            println!("{:32} alone: FL.x {:.3}, RL.x {:.3}", h.2, d(&one, &none, "FL.x"), d(&one, &none, "RL.x"));
        }
        return Ok(());
    }
    std::fs::create_dir_all(root.join("recordings/truth")).map_err(|e| e.to_string())?;
    let (out, mut sensors) =
        measured(&model, &truth, &time, matches!(split, Split::Run(_)).then_some(77.0), 0x5eed_f1a9)?;
    if let Split::Run(v) = split {
        let (val, s2) = measured(&model, &truth, &time, Some(v), 0x5eed_f1aa)?;
        val.write(&root.join(format!("recordings/{case}_validation.csv"))).map_err(|e| e.to_string())?;
        sensors.extend(s2);
    }
    out.write(&root.join(format!("recordings/{case}.csv"))).map_err(|e| e.to_string())?;
    let truth_json = serde_json::json!({
        "case": case,
        "description": description,
        "effects": hidden.iter().map(|(e, c, p, v)| serde_json::json!({ "effect": e, "component": c, "parameter": p, "value": v })).collect::<Vec<_>>(),
        "sensors": sensors,
        "snr_db": 40.0,
    });
    std::fs::write(
        root.join(format!("recordings/truth/{case}.json")),
        serde_json::to_string_pretty(&truth_json).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    let mut y = String::new();
    y.push_str(&format!("# {description}, diagnosed against the baseline truck of section 6.1\n"));
    y.push_str("# (no friction, no snubbing, 600 kN/m tyres, the estimated frame inertia). Channels are\n");
    y.push_str("# concealed (undisclosed gains), offset and noisy (40 dB).\n");
    y.push_str("# Generated by `cargo run --release --example make_flagship`.\n");
    y.push_str(&format!("experiment: {case}\n"));
    y.push_str(&format!("description: \"{description}\"\n"));
    y.push_str("model:\n  vehicle: ../vehicles/ginaf_dakar_2008.yaml\n  road: ../roads/ramp.yaml\n  speed: 77 km/h\n");
    y.push_str(&format!("recording: ../recordings/{case}.csv\n"));
    y.push_str("outputs:\n");
    for (name, _, _) in SENSORS {
        y.push_str(&format!("  {name}: {{ gain: free, offset: free }}\n"));
    }
    match split {
        Split::From(t) => y.push_str(&format!("split: {{ validation_from: {t} s }}\n")),
        Split::Run(_) => y.push_str(&format!("validation: ../recordings/{case}_validation.csv\n")),
    }
    // the effects chapter 6 weighs (the hydraulics were validated on their own in chapter 5)
    y.push_str("effects: [coulomb_friction, position_dependent_damping, bump_stop, tyre_stiffness, chassis_inertia, fuel_slosh, sensor_gain, sensor_offset]\n");
    std::fs::write(root.join(format!("experiments/{case}.yaml")), y).map_err(|e| e.to_string())?;
    println!("wrote recordings/{case}.csv, recordings/truth/{case}.json, experiments/{case}.yaml");
    Ok(())
}
