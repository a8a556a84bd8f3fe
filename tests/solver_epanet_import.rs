//! `hydronet import epanet` (issue 14): hand-written EPANET networks imported, loaded and
//! solved, their heads matched against EPANET 2.3's (owa-epanet 2.3.5, computed once by
//! `scripts/epanet_reference.py NET.inp > NET_heads.csv`; not a test dependency):
//! - tests/fixtures/epanet/looped.inp: two loops, one reservoir, junctions at 145-155 m;
//! - tests/fixtures/epanet/elevated.inp: a reservoir (head 80 m) and a tank (55 m, level 4 m)
//!   feeding junctions 25-48 m up, every pipe turbulent (Re 6e4-3e5 in EPANET's solution).
//!
//! The import carries the elevations (node `elevation`s, pressures absolute and static) and
//! EPANET's friction correlation (`swamee_jain: true`), so the two solvers solve the same
//! equations but for EPANET's gravity (32.2 ft/s^2 = 9.8146 m/s^2 against hydronet's
//! 9.80665 m/s^2: the same flow loses 0.08 % less head in EPANET) and its convergence
//! (`Accuracy 1e-6`, relative flow change). Hence the bound: 0.3 % of the head lost between
//! the highest fixed head and the node. Measured (this commit): looped 0.081 %, elevated
//! 0.022 % (the gravity difference); with hydronet's Haaland correlation instead the
//! looped network was within 2 % (session 7).

mod common;
use hydronet::import::epanet;
use hydronet::model::{load_circuit, ATMOSPHERE};
use hydronet::network::CircuitSolver;

/// The largest head difference as a share of the head lost from `top` (m), after asserting
/// every node within `bound` of it; `(name, head)` of EPANET per node from the CSV.
fn compare(inp: &str, csv: &str, top: f64, bound: f64) -> (hydronet::model::Circuit, hydronet::network::Solution) {
    let root = common::root().join("tests/fixtures/epanet");
    let net = epanet::parse(&std::fs::read_to_string(root.join(inp)).unwrap()).unwrap();
    let dir = common::temp_dir("epanet");
    let yaml = common::write(&dir, "net.yaml", &net.to_yaml("net"));
    let c = load_circuit(&yaml).unwrap_or_else(|r| panic!("{r}"));
    let sol = CircuitSolver::new(&c).unwrap().solve().unwrap();
    let rho_g = net.density * epanet::G;
    let reference = std::fs::read_to_string(root.join(csv)).unwrap();
    let mut worst = 0.0f64;
    for line in reference.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let head_epanet: f64 = f[1].parse().unwrap();
        let n = c.node(f[0]).unwrap_or_else(|| panic!("node {} not imported", f[0]));
        let head = c.nodes[n].elevation + (sol.pressure[n] - ATMOSPHERE) / rho_g;
        let loss = top - head_epanet;
        let rel = if loss > 0.0 { (head - head_epanet).abs() / loss } else { (head - head_epanet).abs() };
        worst = worst.max(rel);
        assert!(
            rel <= bound,
            "{inp}: node {}: head {head:.4} m against EPANET's {head_epanet:.4} m ({:.3} % of the {loss:.3} m lost)",
            f[0],
            100.0 * rel
        );
    }
    println!("{inp}: largest head difference {:.3} % of the head lost", 100.0 * worst);
    (c, sol)
}

#[test]
fn an_imported_looped_network_matches_epanets_heads() {
    let (c, sol) = compare("looped.inp", "looped_heads.csv", 210.0, 0.003);
    assert_eq!(c.nodes.iter().filter(|n| n.kind.name() == "junction").count(), 6);
    // the elevations are carried (J6 at 145 m) and every pipe takes Swamee-Jain
    assert_eq!(c.nodes[c.node("J6").unwrap()].elevation, 145.0);
    assert!(c.branches.iter().filter(|b| b.kind == "hose").all(|b| b.params.flag("swamee_jain")));
    // conservation: the reservoir delivers the total demand (61 L/s)
    let r = c.node("R1").unwrap();
    assert!((sol.node_inflow[r] + 61e-3).abs() < 1e-12, "{}", sol.node_inflow[r]);
}

#[test]
fn an_imported_hilly_network_with_a_tank_matches_epanets_heads() {
    let (c, sol) = compare("elevated.inp", "elevated_heads.csv", 80.0, 0.003);
    // EPANET: the reservoir delivers 60.84 L/s, the tank takes 30.34 L/s of it (30.5 L/s demand)
    let (r, t) = (c.node("R1").unwrap(), c.node("T1").unwrap());
    assert!((sol.node_inflow[r] + 60.841e-3).abs() < 0.003 * 60.841e-3, "{}", sol.node_inflow[r]);
    assert!((sol.node_inflow[t] - 30.341e-3).abs() < 0.003 * 60.841e-3, "{}", sol.node_inflow[t]);
    assert!((sol.node_inflow[r] + sol.node_inflow[t] + 30.5e-3).abs() < 1e-12);
}

#[test]
fn what_cannot_be_imported_is_refused_with_its_line() {
    let e = epanet::parse("[OPTIONS]\n Headloss H-W\n").unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("Darcy-Weisbach"), "{}", e.message);
    let e = epanet::parse("[JUNCTIONS]\n J1 10 1\n[PIPES]\n P1 J1 X 100 100 0.1 0 Open\n").unwrap_err();
    assert_eq!(e.line, 4);
    assert!(e.message.contains("`X`"), "{}", e.message);
    let e = epanet::parse("[PUMPS]\n PU1 A B HEAD 1\n").unwrap_err();
    assert_eq!(e.line, 2);
}
