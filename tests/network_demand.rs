//! Node demands (issue 14, pipe networks): a junction's `demand` is a flow leaving the node,
//! a constant term in its balance. The same looped network written with demands and with
//! pumps into a sink gives the same pressures and pipe flows (a supply, a negative demand,
//! among them), conservation at the source; the field's units and refusals.

mod common;
use hydronet::model::load_circuit;
use hydronet::network::CircuitSolver;

fn load(name: &str, yaml: &str) -> Result<hydronet::model::Circuit, String> {
    let dir = common::temp_dir("demand");
    let p = common::write(&dir, name, yaml);
    load_circuit(&p).map_err(|r| r.to_string())
}

const PIPES: &str = r#"branches:
  a_b: { kind: hose, from: source, to: b, bore: 150 mm, length: 300 m, roughness: 0.1 mm, swamee_jain: true, connectors: 0 }
  b_c: { kind: hose, from: b, to: c, bore: 100 mm, length: 200 m, roughness: 0.1 mm, swamee_jain: true, connectors: 0 }
  c_d: { kind: hose, from: c, to: d, bore: 80 mm, length: 250 m, roughness: 0.1 mm, swamee_jain: true, connectors: 0 }
  d_b: { kind: hose, from: d, to: b, bore: 120 mm, length: 400 m, roughness: 0.1 mm, swamee_jain: true, connectors: 0 }
  c_e: { kind: hose, from: c, to: e, bore: 90 mm, length: 150 m, roughness: 0.1 mm, swamee_jain: true, connectors: 0 }
"#;

/// The looped network with its demands as `demand:` (in three flow units) ...
fn with_demands() -> String {
    format!(
        r#"circuit: looped_demands
fluid: {{ density: 998.2 kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  source: {{ kind: boundary, pressure: 4 bar, elevation: 30 m }}
  b: {{ kind: junction, elevation: 12 m, demand: 6 L/s }}
  c: {{ kind: junction, elevation: 8 m, demand: 36 m^3/h }}
  d: {{ kind: junction, elevation: 10 m, demand: -1.5 L/s }}
  e: {{ kind: chamber, elevation: 3 m, demand: 240 L/min }}
{PIPES}"#
    )
}

/// ... and as pumps of the same flows into (and out of) a sink boundary.
fn with_pumps() -> String {
    format!(
        r#"circuit: looped_pumps
fluid: {{ density: 998.2 kg/m^3, kinematic_viscosity: 1 cSt }}
nodes:
  source: {{ kind: boundary, pressure: 4 bar, elevation: 30 m }}
  b: {{ kind: junction, elevation: 12 m }}
  c: {{ kind: junction, elevation: 8 m }}
  d: {{ kind: junction, elevation: 10 m }}
  e: {{ kind: chamber, elevation: 3 m }}
  sink: {{ kind: boundary, pressure: 1 bar }}
{PIPES}  out_b: {{ kind: pump, from: b, to: sink, flow: 6 L/s }}
  out_c: {{ kind: pump, from: c, to: sink, flow: 10 L/s }}
  in_d: {{ kind: pump, from: sink, to: d, flow: 1.5 L/s }}
  out_e: {{ kind: pump, from: e, to: sink, flow: 4 L/s }}
"#
    )
}

#[test]
fn demands_give_the_solution_of_pumps_into_a_sink() {
    let cd = load("demands.yaml", &with_demands()).unwrap_or_else(|e| panic!("{e}"));
    let cp = load("pumps.yaml", &with_pumps()).unwrap_or_else(|e| panic!("{e}"));
    // the units: 36 m^3/h = 10 L/s, 240 L/min = 4 L/s, a supply is negative
    let demand = |n: &str| cd.nodes[cd.node(n).unwrap()].demand;
    assert!((demand("b") - 6e-3).abs() < 1e-15 && (demand("c") - 10e-3).abs() < 1e-15);
    assert!((demand("d") + 1.5e-3).abs() < 1e-15 && (demand("e") - 4e-3).abs() < 1e-15);
    assert_eq!(cd.branches.len() + 4, cp.branches.len());
    let sd = CircuitSolver::new(&cd).unwrap().solve().unwrap();
    let sp = CircuitSolver::new(&cp).unwrap().solve().unwrap();
    for n in ["b", "c", "d", "e"] {
        let (pd, pp) = (sd.pressure[cd.node(n).unwrap()], sp.pressure[cp.node(n).unwrap()]);
        assert!((pd - pp).abs() < 1e-6 * pp, "{n}: {pd} Pa with demands, {pp} Pa with pumps");
        // the balance with the demand taken off is zero at a junction
        assert!(sd.node_inflow[cd.node(n).unwrap()].abs() < 1e-12, "{n}: {}", sd.node_inflow[cd.node(n).unwrap()]);
    }
    let total = 6e-3 + 10e-3 - 1.5e-3 + 4e-3;
    for (b, br) in cd.branches.iter().enumerate() {
        let k = cp.branch(&br.name).unwrap();
        assert!((sd.flow[b] - sp.flow[k]).abs() < 1e-9 * total, "{}: {} against {}", br.name, sd.flow[b], sp.flow[k]);
    }
    // conservation: the source delivers the net demand, all through its one pipe
    let a_b = cd.branch("a_b").unwrap();
    assert!((sd.flow[a_b] - total).abs() < 1e-12, "{}", sd.flow[a_b]);
    assert!((sd.node_inflow[cd.node("source").unwrap()] + total).abs() < 1e-12);
    // the dead end `e` carries its own demand
    assert!((sd.flow[cd.branch("c_e").unwrap()] - 4e-3).abs() < 1e-12);
}

#[test]
fn demand_takes_a_flow_with_its_unit_and_only_on_incompressible_junctions() {
    let text = |field: &str| {
        format!("circuit: t\nnodes:\n  tank_in: {{ kind: boundary, pressure: 2 bar }}\n  j: {{ kind: junction, {field} }}\nbranches:\n  o: {{ kind: orifice, from: tank_in, to: j, area: 3 mm^2 }}\n")
    };
    for bad in ["demand: 3", "demand: 3 bar", "demand: 300 m^3/s"] {
        let e = load("bad.yaml", &text(bad)).unwrap_err();
        assert!(e.contains("bad.yaml:4:"), "{bad}: the error names the line: {e}");
        assert!(e.contains("demand"), "{bad}: {e}");
    }
    let e = load("compliant.yaml", &text("demand: 1 L/min, compliance: { volume: 0.4 L }")).unwrap_err();
    assert!(e.contains("compliant.yaml:4:") && e.contains("compliant"), "{e}");
    // an orifice of 3 mm^2 from 2 bar: the junction's pressure falls as its demand rises
    let p = |field: &str| {
        let c = load("ok.yaml", &text(field)).unwrap_or_else(|e| panic!("{e}"));
        let s = CircuitSolver::new(&c).unwrap().solve().unwrap();
        assert!((s.flow[0] - c.nodes[1].demand).abs() < 1e-12);
        s.pressure[1]
    };
    let (p1, p2) = (p("demand: 1 L/min"), p("demand: 2 L/min"));
    assert!(p2 < p1 && p1 < 2e5, "{p1} {p2}");
}
