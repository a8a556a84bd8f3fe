//! "No unique solution" cases (issue 14): `validate` (loading) rejects, before any solve, a
//! part of a circuit that reaches a pressure reference only through flow sources or closed
//! branches, naming its nodes; a solve refuses a pressure far outside the physical range and
//! names the node; pressures below 0 absolute are found for a warning.

mod common;
use hydronet::model::load_circuit;
use hydronet::network::CircuitSolver;
use hydronet::solver::SolveError;

fn load(yaml: &str) -> Result<hydronet::model::Circuit, String> {
    let dir = common::temp_dir("structure");
    let p = common::write(&dir, "c.yaml", yaml);
    load_circuit(&p).map_err(|r| r.to_string())
}

#[test]
fn a_node_fed_and_drained_only_by_pumps_is_rejected_by_name() {
    let e = load(
        "circuit: pumps_only
nodes:
  supply: { kind: boundary, pressure: 5 bar }
  drain: { kind: boundary, pressure: 1 bar }
  middle: junction
branches:
  feed: { kind: pump, from: supply, to: middle, flow: 10 L/min }
  take: { kind: pump, from: middle, to: drain, flow: 10 L/min }
",
    )
    .unwrap_err();
    assert!(e.contains("node `middle` reach a pressure reference only through flow sources or closed branches"), "{e}");
    assert!(e.contains("`feed` (pump)") && e.contains("`take` (pump)"), "{e}");
}

#[test]
fn a_node_between_two_zero_conductance_leaks_is_rejected_by_name() {
    let e = load(
        "circuit: closed
nodes:
  a: { kind: boundary, pressure: 25.5 bar }
  b: { kind: boundary, pressure: 1 bar }
  between: junction
  beyond: junction
branches:
  l1: { kind: leak, from: a, to: between, conductance: 0 L/min/bar }
  l2: { kind: leak, from: between, to: b, conductance: 0 L/min/bar }
  o: { kind: orifice, from: between, to: beyond, area: 5 mm^2 }
",
    )
    .unwrap_err();
    assert!(e.contains("nodes `between`, `beyond` reach a pressure reference only through flow sources or closed branches"), "{e}");
    // the same circuit with one leak open is accepted and solves
    let c = load(
        "circuit: open
nodes:
  a: { kind: boundary, pressure: 25.5 bar }
  b: { kind: boundary, pressure: 1 bar }
  between: junction
branches:
  l1: { kind: leak, from: a, to: between, conductance: 0 L/min/bar }
  l2: { kind: leak, from: between, to: b, conductance: 0.1 L/min/bar }
",
    )
    .unwrap();
    let s = CircuitSolver::new(&c).unwrap().solve().unwrap();
    assert!((s.pressure[c.node("between").unwrap()] - 1e5).abs() < 1e-3);
}

#[test]
fn a_pump_against_a_closed_check_valve_is_refused_after_the_solve_by_name() {
    let c = load(
        "circuit: blocked
nodes:
  tank: { kind: boundary, pressure: 1 bar }
  dead_end: junction
branches:
  pump: { kind: pump, from: tank, to: dead_end, flow: 100 L/min }
  check: { kind: check_valve, from: tank, to: dead_end, max_area: 100 mm^2, full_open_flow: 30 L/min }
",
    )
    .expect("structurally valid: the seat leakage depends on the drop");
    match CircuitSolver::new(&c).unwrap().solve() {
        Err(e @ SolveError::Implausible { .. }) => {
            let SolveError::Implausible { node, pressure_bar } = &e else { unreachable!() };
            assert_eq!(node, "dead_end");
            assert!(*pressure_bar > 1e4, "{e}");
            assert!(e.to_string().contains("node `dead_end`"), "{e}");
        }
        other => panic!("expected an implausible pressure, got {other:?}"),
    }
}

#[test]
fn a_pressure_below_zero_absolute_is_found_by_name() {
    // a pump draws 50 L/min through a 2 mm^2 orifice from a 1 bar boundary: the quadratic
    // law asks for a drop of ~2,400 bar, so the node sits far below 0 absolute
    let c = load(
        "circuit: suction
nodes:
  tank: { kind: boundary, pressure: 1 bar }
  inlet: junction
branches:
  feed: { kind: orifice, from: tank, to: inlet, area: 2 mm^2 }
  pump: { kind: pump, from: inlet, to: tank, flow: 50 L/min }
",
    )
    .unwrap();
    let s = CircuitSolver::new(&c).unwrap().solve().unwrap();
    let (n, p) = s.implausible_pressure().expect("below 0 absolute");
    assert_eq!(c.nodes[n].name, "inlet");
    let q: f64 = 50e-3 / 60.0;
    let dp = 860.0 * q * q / (2.0 * 0.65f64.powi(2) * 4e-12);
    assert!(((1e5 - p) - dp).abs() < 1e-6 * dp, "{p} vs drop {dp}");
}
