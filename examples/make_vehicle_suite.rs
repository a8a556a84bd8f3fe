//! The extended vehicle proof suite (issue 22): "measured" runs of the GINAF truck on the
//! blocked road of thesis 6.8 (which rolls the truck: left and right blocks alternate, so the
//! corners can be told apart) and on an ISO 8608 class C road, each with hidden effects, to be
//! diagnosed against the shipped truck.
//!
//! `cargo run --release --example make_vehicle_suite` writes, for every case of [`CASES`],
//! - `recordings/vehicle_suite/CASE.csv`: the four cylinder displacements and three
//!   accumulator pressures as "measured": each channel scaled by an undisclosed factor,
//!   offset, with white noise at 40 dB signal-to-noise (60 dB for the fuel, see `Case::snr_db`);
//! - `recordings/truth/CASE.json`: the hidden truth (never read by `diagnose`; the tests read
//!   it, so regenerating after a change of the truck's data keeps them right);
//! - `experiments/vehicle_suite/CASE.yaml`: the experiment (baseline = the shipped truck).
//! `-- --probe` prints instead how far each hidden effect alone moves the outputs, in units
//! of the noise floor (an effect near 1 is at the floor).
//!
//! `tests/diagnose_vehicle_suite.rs` diagnoses them (the CI part: the cases marked `ci`).

use hydronet::diagnose::model::{Model, Setting};
use hydronet::recording::noise::Noise;
use hydronet::recording::{Channel, Recording};
use hydronet::vehicle::diagnose::VehicleDiagModel;
use std::path::Path;

/// A hidden effect: (catalogue id, component, parameter, value).
type Hidden = (&'static str, &'static str, &'static str, f64);

/// One case of the suite.
struct Case {
    name: &'static str,
    description: &'static str,
    road: &'static str,
    speed_kmh: f64,
    duration: f64,
    validation_from: f64,
    hidden: &'static [Hidden],
    /// Switches the truth sets besides the hidden parameters (the fuel free to slide).
    switches: &'static [(&'static str, f64)],
    /// Run in CI (short); the others are `#[ignore]`d.
    ci: bool,
    /// Signal-to-noise ratio of the sensors, dB (noise sigma = 10^(-snr/20) of each channel's
    /// standard deviation): 40 dB, but the fuel's case, whose effect is 0.6-1.4 noise sigma at
    /// 40 dB on every road probed (the thesis, 6.6, sees no fuel effect either), at 60 dB.
    snr_db: f64,
}

const CASES: &[Case] = &[
    Case { name: "blocks_friction_fl", description: "the blocked road at 50 km/h, 3 s: 2 kN Coulomb friction at the front left cylinder only", road: "blocks", speed_kmh: 50.0, duration: 3.0, validation_from: 2.0, hidden: &[("coulomb_friction", "FL.cylinder", "FL.cylinder.friction_force", 2000.0)], switches: &[], ci: true, snr_db: 40.0 },
    Case { name: "blocks_friction_front", description: "the blocked road at 50 km/h, 3 s: 2 kN Coulomb friction at both front cylinders", road: "blocks", speed_kmh: 50.0, duration: 3.0, validation_from: 2.0, hidden: &[("coulomb_friction", "front.cylinders", "front.cylinders.friction_force", 2000.0)], switches: &[], ci: false, snr_db: 40.0 },
    Case { name: "blocks_friction_rear_small", description: "the blocked road at 50 km/h, 3 s: 300 N Coulomb friction at the rear cylinders (near the noise floor)", road: "blocks", speed_kmh: 50.0, duration: 3.0, validation_from: 2.0, hidden: &[("coulomb_friction", "rear.cylinders", "rear.cylinders.friction_force", 300.0)], switches: &[], ci: true, snr_db: 40.0 },
    Case { name: "blocks_snubbing_rear", description: "the blocked road at 50 km/h, 3 s: 150 kN s/m snubbing at the rear cylinders' ends of stroke", road: "blocks", speed_kmh: 50.0, duration: 3.0, validation_from: 2.0, hidden: &[("position_dependent_damping", "rear.cylinders", "rear.cylinders.snubber_damping", 150e3)], switches: &[], ci: false, snr_db: 40.0 },
    Case {
        name: "blocks_three",
        description: "the blocked road at 50 km/h, 3 s: front friction 2 kN, 900 kN/m rear tyres, twice the frame inertia",
        road: "blocks",
        speed_kmh: 50.0,
        duration: 3.0,
        validation_from: 2.0,
        hidden: &[("coulomb_friction", "front.cylinders", "front.cylinders.friction_force", 2000.0), ("tyre_stiffness", "rear.tyre", "rear.tyre.stiffness", 900e3), ("chassis_inertia", "chassis", "chassis.inertia_scale", 2.0)],
        switches: &[],
        ci: false,
        snr_db: 40.0,
    },
    Case { name: "iso_friction_rear", description: "the ISO 8608 class C road at 77 km/h, 3 s: 1.5 kN Coulomb friction at the rear cylinders", road: "iso_c", speed_kmh: 77.0, duration: 3.0, validation_from: 2.0, hidden: &[("coulomb_friction", "rear.cylinders", "rear.cylinders.friction_force", 1500.0)], switches: &[], ci: false, snr_db: 40.0 },
    Case { name: "iso_tyre_front", description: "the ISO 8608 class C road at 77 km/h, 3 s: 900 kN/m front tyres (baseline 600)", road: "iso_c", speed_kmh: 77.0, duration: 3.0, validation_from: 2.0, hidden: &[("tyre_stiffness", "front.tyre", "front.tyre.stiffness", 900e3)], switches: &[], ci: false, snr_db: 40.0 },
    Case { name: "iso_fuel_slosh", description: "the ISO 8608 class C road at 77 km/h, 8 s: the fuel sliding on a 1 kN/m spring (thesis 6.6) instead of welded", road: "iso_c", speed_kmh: 77.0, duration: 8.0, validation_from: 5.0, hidden: &[("fuel_slosh", "fuel", "fuel.stiffness", 1000.0)], switches: &[("fuel.mode", 1.0)], ci: false, snr_db: 60.0 },
    Case { name: "iso_inertia", description: "the ISO 8608 class C road at 77 km/h, 3 s: twice the frame inertia", road: "iso_c", speed_kmh: 77.0, duration: 3.0, validation_from: 2.0, hidden: &[("chassis_inertia", "chassis", "chassis.inertia_scale", 2.0)], switches: &[], ci: false, snr_db: 40.0 },
    Case {
        name: "iso_three",
        description: "the ISO 8608 class C road at 77 km/h, 3 s: rear friction 1 kN, 900 kN/m front tyres, 1.5 times the frame inertia",
        road: "iso_c",
        speed_kmh: 77.0,
        duration: 3.0,
        validation_from: 2.0,
        hidden: &[("coulomb_friction", "rear.cylinders", "rear.cylinders.friction_force", 1000.0), ("tyre_stiffness", "front.tyre", "front.tyre.stiffness", 900e3), ("chassis_inertia", "chassis", "chassis.inertia_scale", 1.5)],
        switches: &[],
        ci: false,
        snr_db: 40.0,
    },
];

/// Compared channels: (name, undisclosed gain, offset SI).
const SENSORS: &[(&str, f64, f64)] = &[
    ("FL.x", 0.83, 0.004),
    ("FR.x", 1.17, -0.003),
    ("RL.x", 0.91, 0.002),
    ("RR.x", 1.08, -0.005),
    ("FL.accumulator.p", 1.21, 3e5),
    ("FR.accumulator.p", 0.94, 1e5),
    ("RL.accumulator.p", 0.88, -2e5),
];

/// Sampling interval of the recordings, s.
const DT: f64 = 0.004;

fn main() -> Result<(), String> {
    let probe = std::env::args().any(|a| a == "--probe");
    let only: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    for (k, case) in CASES.iter().enumerate() {
        if !only.is_empty() && !only.iter().any(|o| o == case.name) {
            continue;
        }
        make(case, 0x5eed_0022 + k as u64, probe)?;
    }
    Ok(())
}

fn truth_settings(case: &Case, hidden: &[Hidden]) -> Vec<Setting> {
    let mut s: Vec<Setting> = case.switches.iter().map(|(n, v)| Setting::num(*n, *v)).collect();
    s.extend(hidden.iter().map(|h| Setting::num(h.2, h.3)));
    s
}

fn make(case: &Case, seed: u64, probe: bool) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let vehicle =
        hydronet::vehicle::load_vehicle(&root.join("vehicles/ginaf_dakar_2008.yaml")).map_err(|r| r.to_string())?;
    let road_path = root.join(format!("roads/{}.yaml", case.road));
    let road = hydronet::road::load_road(&road_path).map_err(|r| r.to_string())?;
    let model = VehicleDiagModel::new(vehicle, road, road_path, Some(case.speed_kmh / 3.6), vec![])?;
    let time: Vec<f64> = (0..=(case.duration / DT).round() as usize).map(|i| i as f64 * DT).collect();
    let base = Recording { time: time.clone(), channels: vec![] };
    let truth = truth_settings(case, case.hidden);
    let full = model.simulate(&truth, &base)?;
    if probe {
        // each hidden effect alone against the baseline, as rms difference over the noise
        // (the case's noise: 1 % of the channel's standard deviation at 40 dB), per channel
        let none = model.simulate(&[], &base)?;
        let ratio = |a: &Recording, n: &str| {
            let (x, y) = (&a.channel(n).unwrap().values, &none.channel(n).unwrap().values);
            let sd = hydronet::diagnose::regimes::std_dev(y);
            (x.iter().zip(y.iter()).map(|(p, q)| (p - q) * (p - q)).sum::<f64>() / x.len() as f64).sqrt()
                / (10f64.powf(-case.snr_db / 20.0) * sd)
        };
        for h in case.hidden {
            let one = model.simulate(&truth_settings(case, &[*h]), &base)?;
            let v: Vec<String> = SENSORS.iter().map(|(n, _, _)| format!("{n} {:.1}", ratio(&one, n))).collect();
            println!("{:28} {:34} alone: {}", case.name, h.2, v.join(", "));
        }
        return Ok(());
    }
    let mut out = base.clone();
    let mut noise = Noise(seed);
    let mut sensors = Vec::new();
    for (name, gain, offset) in SENSORS {
        let ch = full.channel(name).ok_or_else(|| format!("no channel {name}"))?;
        let clean: Vec<f64> = ch.values.iter().map(|v| gain * v + offset).collect();
        let sigma = 10f64.powf(-case.snr_db / 20.0) * hydronet::diagnose::regimes::std_dev(&clean);
        out.channels.push(Channel {
            name: name.to_string(),
            unit: ch.unit.clone(),
            dim: ch.dim,
            values: clean.iter().map(|v| v + sigma * noise.normal()).collect(),
        });
        sensors.push(serde_json::json!({ "channel": name, "gain": gain, "offset": offset, "noise": sigma }));
    }
    std::fs::create_dir_all(root.join("recordings/vehicle_suite")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(root.join("recordings/truth")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(root.join("experiments/vehicle_suite")).map_err(|e| e.to_string())?;
    out.write(&root.join(format!("recordings/vehicle_suite/{}.csv", case.name))).map_err(|e| e.to_string())?;
    let truth_json = serde_json::json!({
        "case": case.name,
        "description": case.description,
        "effects": case.hidden.iter().map(|(e, c, p, v)| serde_json::json!({ "effect": e, "component": c, "parameter": p, "value": v })).collect::<Vec<_>>(),
        "switches": case.switches.iter().map(|(n, v)| serde_json::json!({ "parameter": n, "value": v })).collect::<Vec<_>>(),
        "sensors": sensors,
        "snr_db": case.snr_db,
        "ci": case.ci,
    });
    std::fs::write(
        root.join(format!("recordings/truth/{}.json", case.name)),
        serde_json::to_string_pretty(&truth_json).map_err(|e| e.to_string())? + "\n",
    )
    .map_err(|e| e.to_string())?;
    let mut y = String::new();
    y.push_str(&format!("# {}, diagnosed against the shipped truck.\n", case.description));
    y.push_str("# Channels are concealed (undisclosed gains), offset and noisy (40 dB).\n");
    y.push_str("# Generated by `cargo run --release --example make_vehicle_suite`.\n");
    y.push_str(&format!("experiment: {}\n", case.name));
    y.push_str(&format!("description: \"{}\"\n", case.description));
    y.push_str(&format!(
        "model:\n  vehicle: ../../vehicles/ginaf_dakar_2008.yaml\n  road: ../../roads/{}.yaml\n  speed: {} km/h\n",
        case.road, case.speed_kmh
    ));
    y.push_str(&format!("recording: ../../recordings/vehicle_suite/{}.csv\n", case.name));
    y.push_str("outputs:\n");
    for (name, _, _) in SENSORS {
        y.push_str(&format!("  {name}: {{ gain: free, offset: free }}\n"));
    }
    y.push_str(&format!("split: {{ validation_from: {} s }}\n", case.validation_from));
    y.push_str("effects: [coulomb_friction, position_dependent_damping, bump_stop, tyre_stiffness, chassis_inertia, fuel_slosh, sensor_gain, sensor_offset]\n");
    std::fs::write(root.join(format!("experiments/vehicle_suite/{}.yaml", case.name)), y).map_err(|e| e.to_string())?;
    println!(
        "wrote {0}: recordings/vehicle_suite/{0}.csv, recordings/truth/{0}.json, experiments/vehicle_suite/{0}.yaml",
        case.name
    );
    Ok(())
}
