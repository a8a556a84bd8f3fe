//! Tanks in time: the rim's weir spill (`model::Tank`), overflow into another tank, the free
//! outfall (`components::outfall`), against closed forms and conservation; the cascaded
//! tanks circuit driven by a recorded pump flow through the command line.

mod common;
use hydronet::model::{load_circuit, Circuit, NodeKind, Tank, GRAVITY};
use hydronet::recording::{Channel, Recording};
use hydronet::sim::{drive_from_recording, simulate, uniform_times, Drive, SimOptions};
use hydronet::units::Dim;

const WATER: &str = "fluid: { density: 1000 kg/m^3, kinematic_viscosity: 1 cSt }\n";

fn load(tag: &str, text: &str) -> Circuit {
    let d = common::temp_dir(tag);
    load_circuit(&common::write(&d, &format!("{tag}.yaml"), text)).unwrap_or_else(|r| panic!("{r}"))
}

fn tank(c: &Circuit, name: &str) -> Tank {
    match &c.nodes[c.node(name).unwrap()].kind {
        NodeKind::Tank(t) => t.clone(),
        _ => unreachable!(),
    }
}

fn ch<'a>(r: &'a Recording, name: &str) -> &'a [f64] {
    &r.channel(name).unwrap_or_else(|| panic!("no channel {name}")).values
}

#[test]
fn a_tank_filled_at_constant_flow_reaches_its_rim_and_holds_while_the_spill_equals_the_inflow() {
    let c = load(
        "tank-rim",
        &format!("circuit: rim\n{WATER}nodes:\n  supply: {{ kind: boundary, pressure: 2 bar }}\n  tank: {{ kind: tank, area: 0.1 m^2, height: 0.5 m }}\nbranches:\n  pump: {{ kind: pump, from: supply, to: tank, flow: 50 L/min }}\n"),
    );
    let t = tank(&c, "tank");
    let q = 50e-3 / 60.0;
    let t_rim = t.area * 0.5 / q; // 60 s
    let times = uniform_times(150.0, 0.25);
    let res = simulate(&c, &Drive::still(0), &times, SimOptions::default(), None).unwrap();
    let (h, spill) = (ch(&res.recording, "tank.level"), ch(&res.recording, "tank.q_spill"));
    // below the rim: h = Q t / A, no spill
    for (i, &ti) in times.iter().enumerate().filter(|(_, &ti)| ti < t_rim - 1.0) {
        assert!((h[i] - q * ti / t.area).abs() < 1e-9, "t {ti}: {} vs {}", h[i], q * ti / t.area);
        assert_eq!(spill[i], 0.0);
    }
    // then held at the weir's head for the inflow, h_rim + (Q / C_w)^(2/3), spilling Q
    let h_hold = 0.5 + (q / t.weir_coefficient()).powf(2.0 / 3.0);
    let n = times.len();
    for i in n - 40..n {
        assert!((h[i] - h_hold).abs() < 1e-5, "t {}: level {} vs {h_hold}", times[i], h[i]);
        assert!((spill[i] / q - 1.0).abs() < 1e-3, "t {}: spill {} vs inflow {q}", times[i], spill[i]);
    }
    // the whole spill is lost (no `overflow_to`): volume in the tank plus drained is the inflow
    let drained = ch(&res.recording, "tank.V_drained");
    assert!(
        (t.area * h[n - 1] + drained[n - 1] - q * 150.0).abs() < 1e-9 * q * 150.0,
        "{} + {} vs {}",
        t.area * h[n - 1],
        drained[n - 1],
        q * 150.0
    );
    eprintln!("held at {:.5} m (closed form {h_hold:.5} m), spill {:.4} L/min of 50", h[n - 1], spill[n - 1] * 6e4);

    // with `overflow: false` the rim is only a check at the start, as before
    let off = load(
        "tank-rim-off",
        &format!("circuit: rim\n{WATER}nodes:\n  supply: {{ kind: boundary, pressure: 2 bar }}\n  tank: {{ kind: tank, area: 0.1 m^2, height: 0.5 m, overflow: false }}\nbranches:\n  pump: {{ kind: pump, from: supply, to: tank, flow: 50 L/min }}\n"),
    );
    let res = simulate(&off, &Drive::still(0), &times, SimOptions::default(), None).unwrap();
    let h = ch(&res.recording, "tank.level");
    assert!((h[n - 1] - q * 150.0 / 0.1).abs() < 1e-9);
    assert!(res.recording.channel("tank.q_spill").is_none());
}

#[test]
fn the_volume_is_conserved_with_an_overflow_into_another_tank() {
    // the upper tank fed at 30 L/min overflows 70 % into the lower tank, the rest is lost; it
    // also empties through a free outfall into the lower tank, which has no outlet (a closed
    // leak keeps it connected)
    let c = load(
        "tank-cascade",
        &format!(
            "circuit: cascade\n{WATER}nodes:
  supply: {{ kind: boundary, pressure: 1.01325 bar }}
  upper: {{ kind: tank, area: 0.05 m^2, height: 0.3 m, level: 0.1 m, overflow_to: lower, overflow_fraction: 0.7 }}
  lower: {{ kind: tank, area: 0.2 m^2, level: 0.05 m }}
branches:
  pump: {{ kind: pump, from: supply, to: upper, flow: 30 L/min }}
  out: {{ kind: outfall, from: upper, to: lower, area: 50 mm^2 }}
  shut: {{ kind: leak, from: lower, to: supply, conductance: 0 L/min/bar }}
"
        ),
    );
    let (up, lo) = (tank(&c, "upper"), tank(&c, "lower"));
    let times = uniform_times(300.0, 0.5);
    let res = simulate(&c, &Drive::still(0), &times, SimOptions::default(), None).unwrap();
    let r = &res.recording;
    let (h1, h2, vd, spill) =
        (ch(r, "upper.level"), ch(r, "lower.level"), ch(r, "upper.V_drained"), ch(r, "upper.q_spill"));
    let q = 30e-3 / 60.0;
    let v0 = up.area * 0.1 + lo.area * 0.05;
    let mut worst: f64 = 0.0;
    for (i, &t) in times.iter().enumerate() {
        let v = up.area * h1[i] + lo.area * h2[i] + vd[i];
        worst = worst.max((v - (v0 + q * t)).abs());
    }
    assert!(worst < 1e-12, "volume balance off by {worst:e} m^3");
    let n = times.len();
    assert!(spill[n - 1] > 0.1 * q, "the upper tank overflows: {}", spill[n - 1]);
    // the lost share is 30 % of the spill: the drained volume grows at 0.3 q_spill
    let rate = (vd[n - 1] - vd[n - 3]) / (times[n - 1] - times[n - 3]);
    assert!((rate / (0.3 * spill[n - 1]) - 1.0).abs() < 1e-3, "{rate} vs {}", 0.3 * spill[n - 1]);
    eprintln!(
        "volume balance within {worst:.1e} m^3; spill {:.3} L/min, drained {:.2} L",
        spill[n - 1] * 6e4,
        vd[n - 1] * 1e3
    );
}

#[test]
fn a_tank_drains_through_a_free_outfall_in_the_torricelli_time() {
    // h(t) = (sqrt(h0) - (Cd a / A) sqrt(g / 2) t)^2, empty at T = (A / (Cd a)) sqrt(2 h0 / g);
    // the jet falls into a lower tank whose own level (0.3 m) it does not feel
    let c = load(
        "tank-torricelli",
        &format!(
            "circuit: torricelli\n{WATER}nodes:
  upper: {{ kind: tank, area: 0.05 m^2, level: 0.5 m }}
  lower: {{ kind: tank, area: 0.5 m^2, level: 0.3 m }}
branches:
  out: {{ kind: outfall, from: upper, to: lower, area: 2 cm^2, discharge_coefficient: 0.6 }}
"
        ),
    );
    let (a, cd_a, h0) = (0.05, 0.6 * 2e-4, 0.5);
    let t_empty = a / cd_a * (2.0 * h0 / GRAVITY).sqrt();
    let times = uniform_times(0.9 * t_empty, 0.1);
    let res = simulate(&c, &Drive::still(0), &times, SimOptions::default(), None).unwrap();
    let (h1, h2) = (ch(&res.recording, "upper.level"), ch(&res.recording, "lower.level"));
    let mut worst: f64 = 0.0;
    for (i, &t) in times.iter().enumerate() {
        let exact = (h0.sqrt() - cd_a / a * (GRAVITY / 2.0).sqrt() * t).powi(2);
        worst = worst.max((h1[i] - exact).abs());
        // what leaves the upper tank arrives in the lower
        assert!((a * (h0 - h1[i]) - 0.5 * (h2[i] - 0.3)).abs() < 1e-12);
    }
    assert!(worst < 1e-6, "Torricelli closed form: worst level error {worst:e} m (drain time {t_empty:.2} s)");
    eprintln!("Torricelli: drain time {t_empty:.2} s, worst level error {worst:.1e} m over 0.9 of it");
}

#[test]
fn the_cascaded_tanks_circuit_runs_from_a_recorded_pump_flow() {
    let path = common::root().join("networks/cascaded_tanks_overflow.yaml");
    let c = load_circuit(&path).unwrap_or_else(|r| panic!("{r}"));
    // a pump flow stepping between 0.4 and 1.9 L/min, 4 s samples
    let time: Vec<f64> = (0..400).map(|i| 4.0 * i as f64).collect();
    let flow: Vec<f64> = time.iter().map(|&t| if (t / 400.0) as usize % 2 == 0 { 1.9 } else { 0.4 } / 6e4).collect();
    let rec = Recording {
        time: time.clone(),
        channels: vec![Channel {
            name: "pump.flow".into(),
            unit: "L/min".into(),
            dim: Dim::FLOW,
            values: flow.clone(),
        }],
    };
    let (drive, unused) = drive_from_recording(&c, &rec).unwrap();
    assert!(unused.is_empty(), "{unused:?}");
    let res = simulate(&c, &drive, &time, SimOptions::default(), None).unwrap();
    let r = &res.recording;
    let q = ch(r, "pump.q");
    for (a, b) in q.iter().zip(&flow) {
        assert!((a - b).abs() < 1e-15, "the pump delivers the recorded flow: {a} vs {b}");
    }
    // 1.9 L/min overflows the 25 cm upper tank; the lower tank receives 60 % of the spill
    let spill = ch(r, "upper_tank.q_spill");
    assert!(spill.iter().any(|&s| s > 1e-6), "the upper tank never overflows");
    let up = tank(&c, "upper_tank");
    assert!(ch(r, "upper_tank.level").iter().all(|&h| h < up.height.unwrap() + 0.02));

    // and through the command line, as `hydronet simulate ... --inputs REC.csv`
    let d = common::temp_dir("cascaded-cli");
    let rec_path = d.join("pump.csv");
    rec.write(&rec_path).unwrap();
    let out_path = d.join("out.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .arg("simulate")
        .arg(&path)
        .arg("--inputs")
        .arg(&rec_path)
        .arg("-o")
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let back = Recording::read(&out_path).unwrap();
    let (a, b) = (ch(&back, "lower_tank.level"), ch(r, "lower_tank.level"));
    assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6), "the command line gives the same levels");
}

#[test]
fn overflow_links_and_outfalls_are_checked_with_their_location() {
    let d = common::temp_dir("tank-bad");
    let text = format!(
        "circuit: bad\n{WATER}nodes:
  supply: {{ kind: boundary, pressure: 1 bar }}
  upper: {{ kind: tank, area: 0.05 m^2, height: 0.3 m, overflow_to: supply }}
  lower: {{ kind: tank, area: 0.05 m^2, overflow_to: upper }}
  third: {{ kind: tank, area: 0.05 m^2, height: 0.3 m, overflow_to: loower }}
branches:
  a: {{ kind: outfall, from: upper, to: lower, area: 1 mm^2 }}
  b: {{ kind: outfall, from: lower, to: supply, area: 1 mm^2 }}
  c: {{ kind: outfall, from: third, to: supply, area: 1 mm^2 }}
"
    );
    let e = load_circuit(&common::write(&d, "bad.yaml", &text)).unwrap_err().to_string();
    assert!(e.contains("bad.yaml:5:") && e.contains("`supply`, a boundary, not a tank"), "{e}");
    assert!(e.contains("bad.yaml:6:") && e.contains("has `overflow_to` but no rim `height`"), "{e}");
    assert!(e.contains("bad.yaml:7:") && e.contains("did you mean `lower`?"), "{e}");
}

#[test]
fn a_tank_overflowing_into_another_is_one_part_of_the_circuit() {
    // no branch joins the two tanks, only the spill: a diagnosis simulates them together
    let d = common::temp_dir("tank-split");
    let text = format!(
        "circuit: spill_link\n{WATER}nodes:
  supply: {{ kind: boundary, pressure: 1.01325 bar }}
  drain: {{ kind: boundary, pressure: 1.01325 bar }}
  upper: {{ kind: tank, area: 0.05 m^2, height: 0.3 m, level: 0.29 m, overflow_to: lower, overflow_fraction: 1 }}
  lower: {{ kind: tank, area: 0.05 m^2 }}
branches:
  pump: {{ kind: pump, from: supply, to: upper, flow: 30 L/min }}
  out: {{ kind: outfall, from: lower, to: drain, area: 1 mm^2 }}
"
    );
    let path = common::write(&d, "link.yaml", &text);
    let (raw, report) = hydronet::spec::circuit::load_circuit(&path);
    assert!(report.is_empty(), "{report}");
    assert_eq!(hydronet::diagnose::model::split(&raw).len(), 1);
    let m = hydronet::diagnose::model::CircuitModel::load(&path, vec![]).unwrap();
    let rec = Recording { time: (0..20).map(|i| i as f64).collect(), channels: vec![] };
    use hydronet::diagnose::model::Model;
    let out = m.simulate(&[], &rec).unwrap();
    let h2 = &out.channel("lower.level").unwrap().values;
    assert!(h2[19] > 1e-3, "the lower tank receives the spill: {}", h2[19]);
}
