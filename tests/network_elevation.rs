//! Node elevations (issue 14, pipe networks): branch laws see `p_from - p_to + rho g (z_from -
//! z_to)`. Closed forms: a pipe between two reservoirs at different heights carries the
//! Darcy-Weisbach flow of its head difference with the Swamee-Jain friction factor; a column
//! of still water has the hydrostatic pressures `p + rho g dz` and no flow, even with two
//! boundaries at different pressures and heights that balance; the field's units.

mod common;
use hydronet::model::{load_circuit, GRAVITY};
use hydronet::network::CircuitSolver;

const RHO: f64 = 998.2;
const NU: f64 = 1.0e-6;

fn load(yaml: &str) -> hydronet::model::Circuit {
    let dir = common::temp_dir("elev");
    let p = common::write(&dir, "c.yaml", yaml);
    load_circuit(&p).unwrap_or_else(|r| panic!("{r}"))
}

/// Swamee-Jain: `f = 0.25 / log10(eps/(3.7 D) + 5.74 / Re^0.9)^2`.
fn swamee_jain(re: f64, eps: f64, d: f64) -> f64 {
    0.25 / (eps / (3.7 * d) + 5.74 / re.powf(0.9)).log10().powi(2)
}

#[test]
fn a_pipe_between_two_reservoirs_carries_the_darcy_weisbach_flow_of_their_height_difference() {
    // pick the flow, compute the head it needs from Darcy-Weisbach with Swamee-Jain's f, put
    // the reservoirs that far apart (both open to the atmosphere): the solve must return it
    let (d, l, eps) = (0.2, 1500.0, 0.1e-3);
    for q in [5e-3, 30e-3, 80e-3] {
        let a = std::f64::consts::PI * d * d / 4.0;
        let v = q / a;
        let re = v * d / NU;
        let head = swamee_jain(re, eps, d) * l / d * v * v / (2.0 * GRAVITY);
        let (z_up, z_down) = (12.0 + head, 12.0);
        let c = load(&format!(
            r#"circuit: two_reservoirs
fluid: {{ density: {RHO} kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  upper: {{ kind: boundary, pressure: 1.01325 bar, elevation: {z_up} m }}
  middle: {{ kind: junction, elevation: 3 m }}
  lower: {{ kind: boundary, pressure: 1.01325 bar, elevation: {z_down} m }}
branches:
  first_half: {{ kind: hose, from: upper, to: middle, bore: {d} m, length: {} m, roughness: {eps} m, swamee_jain: true, connectors: 0 }}
  second_half: {{ kind: hose, from: middle, to: lower, bore: {d} m, length: {} m, roughness: {eps} m, swamee_jain: true, connectors: 0 }}
"#,
            l / 2.0,
            l / 2.0
        ));
        let sol = CircuitSolver::new(&c).unwrap().solve().unwrap();
        for b in 0..2 {
            assert!(((sol.flow[b] - q) / q).abs() < 1e-9, "q {q}: branch {b} carries {}", sol.flow[b]);
        }
        // the middle junction sits halfway down the hydraulic grade line, 3 m up
        let m = c.node("middle").unwrap();
        let expect = 1.01325e5 + RHO * GRAVITY * (z_down + head / 2.0 - 3.0);
        assert!((sol.pressure[m] - expect).abs() < 1e-6 * expect, "{} vs {expect}", sol.pressure[m]);
        // Haaland on the same pipe gives a different flow (the option is not a no-op)
        let haaland = load(&format!(
            r#"circuit: two_reservoirs_haaland
fluid: {{ density: {RHO} kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  upper: {{ kind: boundary, pressure: 1.01325 bar, elevation: {z_up} m }}
  lower: {{ kind: boundary, pressure: 1.01325 bar, elevation: {z_down} m }}
branches:
  pipe: {{ kind: hose, from: upper, to: lower, bore: {d} m, length: {l} m, roughness: {eps} m, connectors: 0 }}
"#
        ));
        let qh = CircuitSolver::new(&haaland).unwrap().solve().unwrap().flow[0];
        let rel = (qh - q).abs() / q;
        assert!(rel > 1e-4 && rel < 0.02, "q {q}: Haaland's flow {qh} differs by {rel}");
    }
}

#[test]
fn still_water_has_hydrostatic_pressures_and_no_flow() {
    // a column from 20 m down to 0 m with a dead-end branch up to 5 m, between two boundaries
    // whose pressures balance their height difference: no flow anywhere, p = p_top + rho g dz
    let p_top = 3e5;
    let p_bottom = p_top + RHO * GRAVITY * 20.0;
    let c = load(&format!(
        r#"circuit: column
fluid: {{ density: {RHO} kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  top: {{ kind: boundary, pressure: {p_top} Pa, elevation: 20 m }}
  upper: {{ kind: junction, elevation: 12 m }}
  lower: {{ kind: junction, elevation: 0 m }}
  side: {{ kind: junction, elevation: 5 m }}
  bottom: {{ kind: boundary, pressure: {p_bottom} Pa, elevation: 0 m }}
branches:
  riser_1: {{ kind: hose, from: top, to: upper, bore: 50 mm, length: 8 m }}
  riser_2: {{ kind: hose, from: upper, to: lower, bore: 50 mm, length: 12 m, roughness: 0.05 mm }}
  branch_up: {{ kind: orifice, from: lower, to: side, area: 100 mm^2 }}
  to_bottom: {{ kind: orifice, from: lower, to: bottom, area: 50 mm^2 }}
"#
    ));
    let sol = CircuitSolver::new(&c).unwrap().solve().unwrap();
    for (b, q) in sol.flow.iter().enumerate() {
        assert!(q.abs() < 1e-12, "branch {} carries {q} m^3/s", c.branches[b].name);
    }
    for (name, z) in [("upper", 12.0), ("lower", 0.0), ("side", 5.0)] {
        let p = sol.pressure[c.node(name).unwrap()];
        let expect = p_top + RHO * GRAVITY * (20.0 - z);
        assert!((p - expect).abs() < 1e-6, "{name}: {p} Pa, hydrostatics {expect} Pa");
    }
    // the same circuit without the elevations is a 2 bar drop that drives a flow
    let flat = load(&format!(
        r#"circuit: flat
fluid: {{ density: {RHO} kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  top: {{ kind: boundary, pressure: {p_top} Pa }}
  bottom: {{ kind: boundary, pressure: {p_bottom} Pa }}
branches:
  pipe: {{ kind: orifice, from: top, to: bottom, area: 50 mm^2 }}
"#
    ));
    assert!(CircuitSolver::new(&flat).unwrap().solve().unwrap().flow[0] < -1e-4);
}

#[test]
fn elevation_takes_a_length_with_its_unit() {
    let dir = common::temp_dir("elev_units");
    let text = |z: &str| {
        format!(
            "circuit: u\nnodes:\n  a: {{ kind: boundary, pressure: 2 bar, elevation: {z} }}\n  b: {{ kind: junction, elevation: 30 cm }}\n  c: {{ kind: boundary, pressure: 1 bar }}\nbranches:\n  o: {{ kind: orifice, from: a, to: b, area: 10 mm^2 }}\n  l: {{ kind: orifice, from: b, to: c, area: 10 mm^2 }}\n"
        )
    };
    let c = load_circuit(&common::write(&dir, "ok.yaml", &text("12 m"))).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(c.nodes[c.node("a").unwrap()].elevation, 12.0);
    assert!((c.nodes[c.node("b").unwrap()].elevation - 0.3).abs() < 1e-15);
    for (bad, says) in [("12", "without a unit"), ("3 bar", "")] {
        let e = load_circuit(&common::write(&dir, "bad.yaml", &text(bad))).unwrap_err().to_string();
        assert!(e.contains("elevation") && e.contains(says), "{bad}: {e}");
        assert!(e.contains("bad.yaml:3:"), "{bad}: the error names the line: {e}");
    }
}

/// A relief valve with its overshoot state (a law with internal states) between a source at
/// 0 m and a drain 5 m lower: in time its state equation sees the gravity head too. The same
/// circuit with no elevations and the drain's boundary pressure lowered by `rho g 5 m` is the
/// same physics (every law sees the same drop): the valve's flow must agree at every sample
/// (without the head in its state equation the overshoot state tracks another drop).
#[test]
fn a_law_with_states_sees_the_gravity_head_in_time() {
    use hydronet::recording::{Channel, Recording};
    use hydronet::units::Dim;
    let prv = common::root().join("components/prv4.yaml");
    let circuit = |z: f64, p_drain_bar: f64| {
        load(&format!(
            r#"circuit: lifted_relief
fluid: {{ density: 870 kg/m^3, kinematic_viscosity: 46 mm^2/s }}
import:
  prv4: {prv}
nodes:
  src: {{ kind: boundary, pressure: 60 bar }}
  mid: {{ kind: junction, elevation: {z} m }}
  drain: {{ kind: boundary, pressure: {p_drain_bar} bar, elevation: {z} m }}
branches:
  relief: {{ component: prv4, from: src, to: mid, current: 400 mA }}
  outlet: {{ kind: orifice, from: mid, to: drain, area: 20 mm^2 }}
"#,
            prv = prv.display()
        ))
    };
    let head = 870.0 * GRAVITY * 5.0;
    let lifted = circuit(-5.0, 10.0);
    let flat = circuit(0.0, 10.0 - head / 1e5);
    assert!(lifted.gravity_drop(lifted.branch("relief").unwrap()) > 0.0);
    // the source pressure rises through the crack pressure and back
    let time: Vec<f64> = (0..=400).map(|i| i as f64 * 1e-3).collect();
    let p: Vec<f64> =
        time.iter().map(|t| 1e5 * (20.0 + 60.0 * (std::f64::consts::PI * t / 0.4).sin().powi(2))).collect();
    let rec = Recording {
        time: time.clone(),
        channels: vec![Channel { name: "src.pressure".into(), unit: "bar".into(), dim: Dim::PRESSURE, values: p }],
    };
    let run = |c: &hydronet::model::Circuit| {
        let (drive, _) = hydronet::sim::drive_from_recording(c, &rec).unwrap();
        hydronet::sim::simulate(c, &drive, &time, hydronet::sim::SimOptions::default(), None).unwrap().recording
    };
    let (a, b) = (run(&lifted), run(&flat));
    let q = |r: &Recording| r.channel("relief.q").unwrap().values.clone();
    let (qa, qb) = (q(&a), q(&b));
    let q_max = qb.iter().fold(0f64, |m, v| m.max(v.abs()));
    // the valve opens (so its overshoot state acts) and the two runs carry the same flow
    assert!(q_max > 1e-5, "the relief valve never opened: {q_max} m^3/s");
    for (i, (x, y)) in qa.iter().zip(&qb).enumerate() {
        assert!((x - y).abs() <= 1e-6 * q_max, "t = {} s: relief flow {x} with elevations, {y} without", time[i]);
    }
}
