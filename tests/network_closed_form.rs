//! The network solver against closed-form results: one orifice, orifices in series and in
//! parallel, the parallel-valve law of eq. 2.20 with flow division by area, and flow balance
//! at every node.

mod common;
use hydronet::model::load_circuit;
use hydronet::network::CircuitSolver;

const RHO: f64 = 860.0;
const CD: f64 = 0.65;

/// A cylinder whose piston chamber drains through `body` into a boundary at 10 bar and whose
/// rod chamber is fed from the same boundary through a large orifice.
fn circuit(body: &str) -> String {
    format!(
        r#"circuit: closed_form
nodes:
  piston: chamber
  rod: chamber
  tank: {{ kind: boundary, pressure: 10 bar }}
cylinders:
  cyl: {{ piston: piston, rod: rod, bore: 100 mm, rod_diameter: 50 mm, stroke: 300 mm }}
branches:
{body}
  rod_feed: {{ kind: orifice, from: tank, to: rod, area: 2000 mm^2 }}
"#
    )
}

fn solve(yaml: &str, velocity: f64) -> (hydronet::model::Circuit, hydronet::network::Solution) {
    let dir = common::temp_dir("cf");
    let p = common::write(&dir, "c.yaml", yaml);
    let c = load_circuit(&p).unwrap_or_else(|r| panic!("{r}"));
    let sol = {
        let mut s = CircuitSolver::new(&c).unwrap();
        s.op.cylinder_velocity[0] = velocity;
        s.solve().unwrap()
    };
    (c, sol)
}

fn quadratic(q: f64, area: f64) -> f64 {
    RHO * q * q / (2.0 * CD * CD * area * area)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn one_orifice_matches_the_quadratic_law() {
    let (c, s) = solve(&circuit("  o: { kind: orifice, from: piston, to: tank, area: 20 mm^2 }"), 0.2);
    let ap = std::f64::consts::PI / 4.0 * 0.1f64.powi(2);
    let q = ap * 0.2;
    let b = c.branch("o").unwrap();
    assert!(rel(s.flow[b], q) < 1e-12, "flow {} vs {q}", s.flow[b]);
    let dp = s.pressure[c.node("piston").unwrap()] - 10e5;
    assert!(rel(dp, quadratic(q, 20e-6)) < 1e-6, "dp {dp} vs {}", quadratic(q, 20e-6));
}

#[test]
fn orifices_in_series_add_their_losses() {
    let body = "  o1: { kind: orifice, from: piston, to: mid, area: 20 mm^2 }\n  o2: { kind: orifice, from: mid, to: tank, area: 35 mm^2 }";
    let yaml = circuit(body).replace("  rod: chamber\n", "  rod: chamber\n  mid: junction\n");
    let (c, s) = solve(&yaml, 0.15);
    let q = std::f64::consts::PI / 4.0 * 0.01 * 0.15;
    let dp = s.pressure[c.node("piston").unwrap()] - 10e5;
    let expect = quadratic(q, 20e-6) + quadratic(q, 35e-6);
    assert!(rel(dp, expect) < 1e-6, "{dp} vs {expect}");
    let dp1 = s.pressure[c.node("piston").unwrap()] - s.pressure[c.node("mid").unwrap()];
    assert!(rel(dp1, quadratic(q, 20e-6)) < 1e-6);
}

#[test]
fn parallel_group_follows_eq_2_20_and_divides_flow_by_area() {
    let body = "  manifold:\n    kind: parallel\n    from: piston\n    to: tank\n    members:\n      a: { kind: orifice, area: 10 mm^2 }\n      b: { kind: orifice, area: 25 mm^2 }\n      c: { kind: orifice, area: 40 mm^2 }";
    let (c, s) = solve(&circuit(body), -0.3);
    let q = -std::f64::consts::PI / 4.0 * 0.01 * 0.3; // extension: flow runs tank -> piston
    let total: f64 = ["manifold.a", "manifold.b", "manifold.c"].iter().map(|n| s.flow[c.branch(n).unwrap()]).sum();
    assert!(rel(total, q) < 1e-12);
    // eq. 2.20: dp = rho Q^2 / (2 Cd^2 (a1 + a2 + a3)^2)
    let dp = 10e5 - s.pressure[c.node("piston").unwrap()];
    assert!(rel(dp, quadratic(q, 75e-6)) < 1e-6, "{dp} vs {}", quadratic(q, 75e-6));
    // figure 3.20: each valve carries Q a_i / sum(a)
    for (n, a) in [("manifold.a", 10.0), ("manifold.b", 25.0), ("manifold.c", 40.0)] {
        let qi = s.flow[c.branch(n).unwrap()];
        assert!(rel(qi, q * a / 75.0) < 1e-6, "{n}: {qi} vs {}", q * a / 75.0);
    }
    assert_eq!(c.groups.len(), 1);
    assert_eq!(c.groups[0].members.len(), 3);
}

#[test]
fn flow_balances_at_every_free_node_to_1e_9_relative() {
    let body = "  o1: { kind: orifice, from: piston, to: mid, area: 20 mm^2 }\n  o2: { kind: orifice, from: mid, to: tank, area: 35 mm^2 }\n  o3: { kind: orifice, from: mid, to: rod, area: 15 mm^2 }";
    let yaml = circuit(body).replace("  rod: chamber\n", "  rod: chamber\n  mid: junction\n");
    let (c, s) = solve(&yaml, 0.4);
    let scale = s.flow.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    for (i, n) in c.nodes.iter().enumerate() {
        if !n.kind.is_reference() {
            assert!(s.node_inflow[i].abs() <= 1e-9 * scale, "{}: imbalance {}", n.name, s.node_inflow[i]);
        }
    }
}
