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
    assert!(
        e.contains("nodes `between`, `beyond` reach a pressure reference only through flow sources or closed branches"),
        "{e}"
    );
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

/// Two check valves in series with an orifice between two fixed pressures (issue 21: "check
/// valves between fixed pressures solved"). Blocked, the 50 bar difference is held by the two
/// seats, each taking the same drop, and the flow is the seat leakage the valve's own law
/// gives at that drop; turned round, both open and the orifice takes the difference less the
/// two valves' drops at the flow. Each equation is checked against the component's law.
#[test]
fn check_valves_between_fixed_pressures_hold_or_open_by_their_law() {
    use hydronet::components::check_valve::CheckValve;
    let valve = CheckValve {
        max_area: 120e-6,
        full_open_flow: 34e-3 / 60.0,
        crack_pressure: 0.5e5,
        discharge_coefficient: 0.65,
        leak_area: 0.01e-6,
        leak_transition_flow: 0.006e-3 / 60.0,
    };
    let fluid = hydronet::components::Fluid::default();
    for (upstream, downstream, blocked) in [("50 bar", "100 bar", true), ("100 bar", "50 bar", false)] {
        let c = load(&format!(
            "circuit: valves_between_fixed_pressures
nodes:
  a: {{ kind: boundary, pressure: {upstream} }}
  mid: junction
  mid2: junction
  b: {{ kind: boundary, pressure: {downstream} }}
branches:
  cv: {{ kind: check_valve, from: a, to: mid, max_area: 120 mm^2, full_open_flow: 34 L/min, crack_pressure: 0.5 bar }}
  cv2: {{ kind: check_valve, from: mid, to: mid2, max_area: 120 mm^2, full_open_flow: 34 L/min, crack_pressure: 0.5 bar }}
  o: {{ kind: orifice, from: mid2, to: b, area: 5 mm^2 }}
"
        ))
        .unwrap();
        let s = CircuitSolver::new(&c).unwrap().solve().unwrap_or_else(|e| panic!("{e}"));
        let id = |n: &str| c.nodes.iter().position(|x| x.name == n).unwrap();
        let p = |n: &str| s.pressure[id(n)];
        let q = s.flow[0];
        assert!(s.flow.iter().all(|f| (f - q).abs() <= 1e-9 * q.abs()), "one flow in series: {:?}", s.flow);
        let (d1, d2, d_o) = (p("a") - p("mid"), p("mid") - p("mid2"), p("mid2") - p("b"));
        let law = valve.pressure_drop(q, &fluid).0;
        assert!(
            (d1 - law).abs() < 1e-6 * 50e5 && (d2 - law).abs() < 1e-6 * 50e5,
            "each valve on its law: {d1} {d2} vs {law}"
        );
        assert!(((d1 + d2 + d_o) - (p("a") - p("b"))).abs() < 1e-9 * 50e5);
        if blocked {
            assert!(q < 0.0 && q.abs() < 1e-3 / 60.0, "seat leakage only: {} L/min", q * 6e4);
            assert!((d1 / d2 - 1.0).abs() < 1e-6 && d1 < -24.9e5, "the two seats share the 50 bar: {d1} {d2}");
        } else {
            assert!(
                q > 10e-3 / 60.0 && d1 >= 0.5e5 && d_o > 40e5,
                "open: {} L/min, valve {d1} Pa, orifice {d_o} Pa",
                q * 6e4
            );
            // turbulent at this flow: the orifice takes the rest by eq. 2.10
            let orifice = 860.0 * q * q / (2.0 * 0.65f64.powi(2) * 25e-12);
            assert!((d_o / orifice - 1.0).abs() < 1e-4, "orifice {d_o} vs {orifice}");
        }
        eprintln!(
            "{}: {:.4} L/min, valves {:.3} / {:.3} bar, orifice {:.3} bar, {} iterations",
            if blocked { "blocked" } else { "open" },
            q * 6e4,
            d1 / 1e5,
            d2 / 1e5,
            d_o / 1e5,
            s.stats.iterations
        );
    }
}
