//! `hydronet import epanet` (issue 14): a hand-written two-loop EPANET network
//! (tests/fixtures/epanet/looped.inp, Darcy-Weisbach, demands at every junction) imported,
//! loaded and solved; its heads match EPANET 2.3's (tests/fixtures/epanet/looped_heads.csv,
//! computed once by `scripts/epanet_reference.py`) within the friction-correlation
//! difference: EPANET's Swamee-Jain against hydronet's Haaland, at most about 2 % of each
//! pipe's friction factor, so 2 % of the head lost between the reservoir and the node.

mod common;
use hydronet::import::epanet;
use hydronet::model::load_circuit;
use hydronet::network::CircuitSolver;

#[test]
fn an_imported_looped_network_matches_epanets_heads() {
    let root = common::root().join("tests/fixtures/epanet");
    let text = std::fs::read_to_string(root.join("looped.inp")).unwrap();
    let net = epanet::parse(&text).unwrap();
    assert_eq!((net.junctions.len(), net.fixed.len(), net.pipes.len()), (6, 1, 8));
    let dir = common::temp_dir("epanet");
    let yaml = common::write(&dir, "looped.yaml", &net.to_yaml("looped"));
    let c = load_circuit(&yaml).unwrap_or_else(|r| panic!("{r}"));
    let sol = CircuitSolver::new(&c).unwrap().solve().unwrap();
    let rho_g = net.density * epanet::G;
    let reference = std::fs::read_to_string(root.join("looped_heads.csv")).unwrap();
    let reservoir_head = 210.0;
    let mut worst = 0.0f64;
    for line in reference.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let head_epanet: f64 = f[1].parse().unwrap();
        let n = c.node(f[0]).unwrap_or_else(|| panic!("node {} not imported", f[0]));
        let head = sol.pressure[n] / rho_g;
        let loss = reservoir_head - head_epanet;
        let rel = if loss > 0.0 { (head - head_epanet).abs() / loss } else { (head - head_epanet).abs() };
        worst = worst.max(rel);
        assert!(
            rel <= 0.02,
            "node {}: head {head:.4} m against EPANET's {head_epanet:.4} m ({:.2} % of the {loss:.3} m lost)",
            f[0],
            100.0 * rel
        );
    }
    println!("largest head difference: {:.3} % of the head lost from the reservoir", 100.0 * worst);
    // conservation: the reservoir delivers the total demand (61 L/s)
    let r = c.node("R1").unwrap();
    assert!((sol.node_inflow[r] + 61e-3).abs() < 1e-12, "{}", sol.node_inflow[r]);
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
