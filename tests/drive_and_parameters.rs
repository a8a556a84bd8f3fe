//! Drive anything, fit anything: recording channels `ITEM.FIELD` driving a pump's flow and a
//! boundary's pressure, one parameter registry for node kinds (tanks, accumulators, compliant
//! nodes, pumps), experiments rejecting fields that do not exist or cannot be driven with
//! file:line:column, and the oil compliance a diagnosis switches on (`oil_compliance`)
//! against its closed form.

mod common;
use hydronet::diagnose::experiment::Experiment;
use hydronet::diagnose::model::{circuit_bounds, circuit_parameter, CircuitModel, Model, Setting};
use hydronet::model::load_circuit;
use hydronet::recording::{Channel, Recording};
use hydronet::sim::drive::{drive_target, DriveTarget};
use hydronet::sim::{drive_from_recording, simulate, uniform_times, Drive, Signal, SimOptions};
use hydronet::units::Dim;

fn cascaded() -> std::path::PathBuf {
    common::root().join("networks/cascaded_tanks_overflow.yaml")
}

fn pump_recording(n: usize, q_lpm: f64) -> Recording {
    let time: Vec<f64> = (0..n).map(|i| 4.0 * i as f64).collect();
    Recording {
        time,
        channels: vec![Channel {
            name: "pump.flow".into(),
            unit: "L/min".into(),
            dim: Dim::FLOW,
            values: vec![q_lpm / 6e4; n],
        }],
    }
}

#[test]
fn node_fields_are_parameters_with_the_declared_bounds() {
    let c = load_circuit(&cascaded()).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(circuit_parameter(&c, "upper_tank.height").unwrap(), 0.25);
    assert!((circuit_parameter(&c, "upper_tank.area").unwrap() - 154e-4).abs() < 1e-15);
    assert_eq!(circuit_parameter(&c, "upper_tank.level").unwrap(), 0.05);
    assert_eq!(circuit_parameter(&c, "upper_tank.overflow_fraction").unwrap(), 0.6);
    assert_eq!(circuit_parameter(&c, "upper_tank.overflow").unwrap(), 1.0);
    assert_eq!(circuit_parameter(&c, "pump.flow_scale").unwrap(), 1.0);
    assert!((circuit_parameter(&c, "upper_outlet.area").unwrap() - 15e-6).abs() < 1e-18);
    assert_eq!(circuit_bounds(&c, "upper_tank.overflow_fraction"), Some((0.0, 1.0)));
    assert_eq!(circuit_bounds(&c, "pump.flow_scale"), Some((0.0, 10.0)));
    assert_eq!(circuit_bounds(&c, "upper_tank.height").map(|b| b.0), Some(f64::MIN_POSITIVE));
    let e = circuit_parameter(&c, "upper_tank.wall_thickness").unwrap_err();
    assert!(e.contains("has no field `wall_thickness`") && e.contains("height"), "{e}");
    // the boundary's pressure
    assert!((circuit_parameter(&c, "reservoir.pressure").unwrap() - 101325.0).abs() < 1e-6);
}

#[test]
fn a_recorded_pump_flow_and_its_calibration_drive_the_tanks() {
    let m = CircuitModel::load(&cascaded(), vec![]).unwrap();
    let rec = pump_recording(60, 1.0);
    assert_eq!(m.drive_channels(&rec), vec!["pump.flow".to_string()]);
    let kinds: Vec<(String, String)> = m.components().into_iter().map(|c| (c.name, c.kind)).collect();
    assert!(
        kinds.contains(&("upper_tank".into(), "tank".into()))
            && kinds.contains(&("upper_outlet".into(), "outfall".into())),
        "{kinds:?}"
    );
    let full = m.simulate(&[], &rec).unwrap();
    let half = m.simulate(&[Setting::num("pump.flow_scale", 0.5)], &rec).unwrap();
    let q = |r: &Recording| r.channel("pump.q").unwrap().values.clone();
    for (a, b) in q(&full).iter().zip(q(&half)) {
        assert!((a - 1.0 / 6e4).abs() < 1e-15 && (b - 0.5 / 6e4).abs() < 1e-15, "{a} {b}");
    }
    let level = |r: &Recording| *r.channel("upper_tank.level").unwrap().values.last().unwrap();
    assert!(level(&half) < level(&full));
    assert_eq!(m.parameter("upper_tank.height").unwrap(), 0.25);
}

#[test]
fn a_boundary_pressure_follows_its_channel() {
    // a recorded supply pressure across an orifice into an open tank: q = Cd a sqrt(2 dp / rho)
    let d = common::temp_dir("drive-boundary");
    let text = "circuit: supply\nfluid: { density: 1000 kg/m^3, kinematic_viscosity: 1 cSt }\nnodes:\n  supply: { kind: boundary, pressure: 1.01325 bar }\n  tank: { kind: tank, area: 100 m^2 }\nbranches:\n  feed: { kind: orifice, from: supply, to: tank, area: 10 mm^2 }\n";
    let c = load_circuit(&common::write(&d, "supply.yaml", text)).unwrap_or_else(|r| panic!("{r}"));
    let time: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
    let p: Vec<f64> = time.iter().map(|t| 101325.0 + 1e5 * (1.0 + t)).collect();
    let rec = Recording {
        time: time.clone(),
        channels: vec![Channel {
            name: "supply.pressure".into(),
            unit: "bar".into(),
            dim: Dim::PRESSURE,
            values: p.clone(),
        }],
    };
    assert_eq!(
        drive_target(&c, "supply.pressure").unwrap(),
        Some((DriveTarget::Boundary(c.node("supply").unwrap()), Dim::PRESSURE))
    );
    let (drive, unused) = drive_from_recording(&c, &rec).unwrap();
    assert!(unused.is_empty());
    assert_eq!(
        drive.controls,
        vec![(
            Drive::boundary(&c, c.node("supply").unwrap()),
            Signal::Samples { t: time.clone(), x: p.clone(), v: None }
        )]
    );
    let res = simulate(&c, &drive, &time, SimOptions::default(), None).unwrap();
    let q = &res.recording.channel("feed.q").unwrap().values;
    let h = &res.recording.channel("tank.level").unwrap().values;
    for i in 0..time.len() {
        let dp = p[i] - 101325.0 - 1000.0 * hydronet::model::GRAVITY * h[i];
        let exact = 0.65 * 10e-6 * (2.0 * dp / 1000.0).sqrt();
        assert!((q[i] / exact - 1.0).abs() < 1e-6, "t {}: {} vs {exact}", time[i], q[i]);
    }
}

#[test]
fn a_field_that_cannot_be_driven_is_refused_with_the_reason() {
    let c = load_circuit(&cascaded()).unwrap();
    let e = drive_target(&c, "upper_tank.area").unwrap_err();
    assert!(e.contains("cannot be driven") && e.contains("upper_tank"), "{e}");
    let e = drive_target(&c, "upper_outlet.area").unwrap_err();
    assert!(e.contains("cannot be driven") && e.contains("outfall"), "{e}");
    // outputs are not fields: not inputs, no error
    assert_eq!(drive_target(&c, "upper_tank.p").unwrap(), None);
    assert_eq!(drive_target(&c, "pump.q").unwrap(), None);
    let mut rec = pump_recording(5, 1.0);
    rec.channels.push(Channel {
        name: "upper_tank.area".into(),
        unit: "m^2".into(),
        dim: Dim::AREA,
        values: vec![0.01; 5],
    });
    let (_, unused) = drive_from_recording(&c, &rec).unwrap();
    assert!(
        unused.len() == 1 && unused[0].starts_with("upper_tank.area (") && unused[0].contains("cannot be driven"),
        "{unused:?}"
    );
    // a driving channel of the wrong dimension
    let bad = Recording {
        time: vec![0.0, 1.0],
        channels: vec![Channel {
            name: "pump.flow".into(),
            unit: "bar".into(),
            dim: Dim::PRESSURE,
            values: vec![0.0; 2],
        }],
    };
    let e = drive_from_recording(&c, &bad).unwrap_err();
    assert!(e.contains("pump.flow") && e.contains("unit `bar`"), "{e}");
}

fn experiment(dir: &std::path::Path, body: &str) -> Result<Experiment, String> {
    let rec = pump_recording(40, 1.0);
    let mut rec = rec;
    rec.channels.push(Channel {
        name: "upper_tank.level".into(),
        unit: "m".into(),
        dim: Dim::LENGTH,
        values: vec![0.1; 40],
    });
    rec.write(&dir.join("rec.csv")).unwrap();
    let net = cascaded();
    let text = format!("experiment: tanks\nmodel:\n  circuit: {}\nrecording: rec.csv\n{body}outputs:\n  upper_tank.level: {{ gain: 1, offset: 0 }}\nsplit: {{ validation_from: 80 s }}\n", net.display());
    let p = common::write(dir, "exp.yaml", &text);
    Experiment::load(&p).map_err(|r| r.to_string())
}

#[test]
fn experiments_reject_missing_fields_unbounded_parameters_and_undrivable_drives_at_their_location() {
    let d = common::temp_dir("drive-exp");
    let ok = experiment(&d, "drive: [pump.flow]\nparameters:\n  upper_tank.height: { min: 20 cm, max: 30 cm }\n  pump.flow_scale: { min: 0.5, max: 2 }\n").unwrap();
    assert_eq!(ok.parameters.len(), 2);
    let e = experiment(&d, "parameters:\n  upper_tank.wall_thickness: { min: 1, max: 2 }\n").unwrap_err();
    assert!(e.contains("exp.yaml:6:3") && e.contains("has no field `wall_thickness`"), "{e}");
    let e = experiment(&d, "parameters:\n  lower_tnk.height: { min: 0.1, max: 0.4 }\n").unwrap_err();
    assert!(e.contains("exp.yaml:6:3") && e.contains("did you mean `lower_tank`?"), "{e}");
    let e = experiment(&d, "parameters:\n  upper_tank.height: { min: 0.2 }\n").unwrap_err();
    assert!(e.contains("exp.yaml:6:") && e.contains("needs `min` and `max`"), "{e}");
    let e = experiment(&d, "parameters:\n  upper_tank.overflow_fraction: { min: 2, max: 3 }\n").unwrap_err();
    assert!(e.contains("exp.yaml:6:3") && e.contains("outside the field's physical range"), "{e}");
    // the tank's `level` is its start value: a measured level is an output, not a drive
    let e = experiment(&d, "drive: [pump.flow, upper_tank.level]\n").unwrap_err();
    assert!(e.contains("exp.yaml:5:20") && e.contains("cannot be driven"), "{e}");
    let e = experiment(&d, "drive: [pump.flw]\n").unwrap_err();
    assert!(e.contains("exp.yaml:5:9") && e.contains("did you mean `pump.flow`?"), "{e}");
}

#[test]
fn oil_compliance_switched_on_by_a_diagnosis_matches_the_closed_chamber() {
    // a closed piston chamber (a leak of 1e-9 L/min/bar keeps it connected) with 0.5 L of oil:
    // compressed by dV it rises by beta dV / V, V = V0 - dV the compressed volume
    let d = common::temp_dir("oil-compliance");
    let text = "circuit: closed_chamber
nodes:
  piston: { kind: chamber, oil_volume: 0.5 L }
  rod: chamber
  air: { kind: boundary, pressure: 1 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  seal: { kind: leak, from: piston, to: air, conductance: 1e-9 L/min/bar }
  breather: { kind: orifice, from: rod, to: air, area: 40 mm^2 }
";
    let path = common::write(&d, "closed.yaml", text);
    let m = CircuitModel::load(&path, vec![]).unwrap();
    // incompressible as written; the effect attaches to the chamber at the fluid's modulus
    assert!(m.build(&[]).unwrap().nodes.iter().all(|n| n.compliance.is_none()));
    assert_eq!(m.parameter("piston.bulk_modulus").unwrap(), 1.5e9);
    assert_eq!(m.parameter("piston.oil_volume").unwrap(), 0.5e-3);
    assert!(m.components().iter().any(|c| c.name == "piston" && c.kind == "chamber"));
    assert!(m.parameter("rod.bulk_modulus").is_err(), "a chamber without an oil volume takes no compliance");
    let beta = 0.4e9;
    let c = m.build(&[Setting::num("piston.bulk_modulus", beta)]).unwrap();
    let k = c.nodes[c.node("piston").unwrap()].compliance.clone().expect("switched on");
    assert_eq!((k.volume, k.bulk_modulus), (0.5e-3, beta));
    let x0 = 1e-3; // dV = 4 cm^3
    let drive = Drive { cylinders: vec![Signal::Step { amplitude: x0, time: 0.01, rise: 0.02 }], controls: vec![] };
    let res = simulate(&c, &drive, &uniform_times(0.05, 1e-3), SimOptions::default(), None).unwrap();
    let p = &res.recording.channel("piston.p").unwrap().values;
    let dv = 40e-4 * x0;
    let rise = beta * dv / (0.5e-3 - dv);
    let got = p[p.len() - 1] - p[0];
    assert!((got / rise - 1.0).abs() < 1e-6, "closed chamber: {got} Pa vs beta dV / V = {rise} Pa");
    // and the written model has the node's bulk modulus, and loads
    let out = d.join("fixed.yaml");
    m.write(&[Setting::num("piston.bulk_modulus", beta)], &out).unwrap();
    let back = load_circuit(&out).unwrap();
    assert_eq!(back.nodes[back.node("piston").unwrap()].compliance.as_ref().map(|k| k.bulk_modulus), Some(beta));
    eprintln!("closed chamber: rise {:.4} bar, beta dV / V = {:.4} bar", got / 1e5, rise / 1e5);
}

#[test]
fn a_compliance_block_takes_the_node_level_parameter_names() {
    let d = common::temp_dir("oil-block");
    let text = "circuit: block
nodes:
  piston: { kind: chamber, compliance: { volume: 0.4 L, bulk_modulus: 1.2 GPa } }
  rod: chamber
  air: { kind: boundary, pressure: 1 bar }
cylinders:
  cyl: { piston: piston, rod: rod, piston_area: 40 cm^2, ring_area: 20 cm^2, stroke: 250 mm }
branches:
  valve: { kind: orifice, from: piston, to: air, area: 10 mm^2 }
  breather: { kind: orifice, from: rod, to: air, area: 40 mm^2 }
";
    let path = common::write(&d, "block.yaml", text);
    let m = CircuitModel::load(&path, vec![]).unwrap();
    assert_eq!(m.parameter("piston.bulk_modulus").unwrap(), 1.2e9);
    assert_eq!(m.parameter("piston.oil_volume").unwrap(), 0.4e-3);
    assert_eq!(m.bounds("piston.bulk_modulus").map(|b| b.0), Some(f64::MIN_POSITIVE));
    let c = m.build(&[Setting::num("piston.bulk_modulus", 0.3e9), Setting::num("piston.oil_volume", 0.6e-3)]).unwrap();
    let k = c.nodes[c.node("piston").unwrap()].compliance.clone().unwrap();
    assert_eq!((k.volume, k.bulk_modulus), (0.6e-3, 0.3e9));
    // a node gives its oil in one place
    let both = common::write(
        &d,
        "both.yaml",
        &text.replace(
            "compliance: { volume: 0.4 L, bulk_modulus: 1.2 GPa }",
            "oil_volume: 1 L, compliance: { volume: 0.4 L }",
        ),
    );
    let e = load_circuit(&both).unwrap_err().to_string();
    assert!(e.contains("both on the node and in its `compliance:` block") && e.contains("both.yaml:3:"), "{e}");
    let no_volume = common::write(
        &d,
        "nov.yaml",
        &text.replace("compliance: { volume: 0.4 L, bulk_modulus: 1.2 GPa }", "bulk_modulus: 1 GPa"),
    );
    let e = load_circuit(&no_volume).unwrap_err().to_string();
    assert!(e.contains("no `oil_volume`") && e.contains("nov.yaml:3:"), "{e}");
}
