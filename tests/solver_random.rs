//! Property test of the network solver (issue 14): random valid passive circuits of 3 to
//! 2,000 branches (orifices, hoses, leaks, check valves, relief valves, accumulators,
//! boundaries, tanks, pumps that feed a node a reference can drain) all converge from a cold
//! start, within a stated number of Newton iterations.
//!
//! Such circuits have exactly one solution: every branch law is strictly increasing in its
//! flow (the check valve keeps a rising crack plateau, the relief valve a leakage below
//! crack), every part of the graph reaches a pressure reference through passive branches, and
//! every pump feeds a node that has an orifice to a reference. So a failure to converge is a
//! solver failure, never the circuit's.
//!
//! The generator is seeded (xorshift, [`hydronet::network::synthetic::Rng`]): the same 200
//! circuits on every machine. Its connections are local in the numbering (as
//! `synthetic::orifice_network`), so the LU factors stay sparse.

mod common;
use hydronet::model::load_circuit;
use hydronet::network::synthetic::Rng;
use hydronet::network::CircuitSolver;
use std::fmt::Write;

/// Most Newton iterations (all continuation stages summed) one cold solve may take.
const MAX_ITERATIONS: usize = 200;

/// How far apart in the numbering two connected nodes may be.
const REACH: usize = 6;

/// A random valid passive circuit with `branches` branches (at least 3), as hydronet YAML.
pub fn random_circuit(seed: u64, branches: usize) -> String {
    let mut rng = Rng::new(seed);
    let branches = branches.max(3);
    let n_nodes = (branches * 2 / 3).max(2);
    // about one reference per 25 nodes, the first node always one
    let mut is_ref = vec![false; n_nodes];
    is_ref[0] = true;
    for r in is_ref.iter_mut().skip(1) {
        *r = rng.uniform() < 0.04;
    }
    let mut y = String::new();
    let comp = common::root().join("components");
    writeln!(y, "circuit: random_{seed}_{branches}").unwrap();
    writeln!(y, "import:").unwrap();
    for c in ["prv4", "prv5", "cv1", "hose_B", "elbow_B"] {
        writeln!(y, "  {c}: {}", comp.join(format!("{c}.yaml")).display()).unwrap();
    }
    writeln!(y, "nodes:").unwrap();
    for (i, &r) in is_ref.iter().enumerate() {
        if !r {
            writeln!(y, "  n{i}: junction").unwrap();
            continue;
        }
        match rng.below(3) {
            0 => writeln!(y, "  n{i}: {{ kind: boundary, pressure: {:.4} bar }}", 1.0 + 20.0 * rng.uniform()).unwrap(),
            1 => {
                let pre = 20.0 + 40.0 * rng.uniform();
                let p = pre * (1.0 + 2.0 * rng.uniform());
                writeln!(y, "  n{i}: {{ kind: accumulator, precharge_pressure: {pre:.3} bar, gas_volume: 2 L, pressure: {p:.3} bar }}").unwrap()
            }
            _ => writeln!(y, "  n{i}: {{ kind: tank, area: 0.1 m^2, level: {:.3} m }}", rng.uniform()).unwrap(),
        }
    }
    let refs: Vec<usize> = (0..n_nodes).filter(|&i| is_ref[i]).collect();
    writeln!(y, "branches:").unwrap();
    let mut k = 0usize;
    let passive = |y: &mut String, rng: &mut Rng, a: usize, b: usize, k: &mut usize| {
        // random orientation
        let (from, to) = if rng.uniform() < 0.5 { (a, b) } else { (b, a) };
        let body = match rng.below(9) {
            0 | 1 => format!("kind: orifice, area: {:.3} mm^2", 0.5 + 30.0 * rng.uniform()),
            2 => "component: hose_B".to_string(),
            3 => "component: elbow_B".to_string(),
            4 => format!("kind: leak, conductance: {:.4} L/min/bar", 0.01 + rng.uniform()),
            5 | 6 => {
                if rng.uniform() < 0.5 {
                    "component: cv1".to_string()
                } else {
                    format!(
                        "kind: check_valve, max_area: {:.2} mm^2, full_open_flow: {:.2} L/min, crack_pressure: {:.3} bar",
                        20.0 + 100.0 * rng.uniform(),
                        5.0 + 40.0 * rng.uniform(),
                        2.0 * rng.uniform()
                    )
                }
            }
            _ => {
                let c = if rng.uniform() < 0.5 { "prv4" } else { "prv5" };
                format!("component: {c}, current: {} mA", 100 * rng.below(8))
            }
        };
        writeln!(y, "  b{k}: {{ from: n{from}, to: n{to}, {body} }}").unwrap();
        *k += 1;
    };
    // spanning tree of passive branches: every node reaches node 0 (a reference)
    for i in 1..n_nodes {
        let j = i - 1 - rng.below(i.min(REACH));
        passive(&mut y, &mut rng, j, i, &mut k);
    }
    let n_pumps = if branches >= 10 { (branches / 40).max(1) } else { 0 };
    let target = branches.saturating_sub(2 * n_pumps);
    while k < target {
        let a = rng.below(n_nodes);
        let b = (a + 1 + rng.below(REACH)).min(n_nodes - 1);
        if a != b {
            passive(&mut y, &mut rng, a, b, &mut k);
        }
    }
    // pumps from the nearest reference into a junction, which also gets an orifice to that
    // reference (so the pumped flow has a way out whatever the valves do)
    for _ in 0..n_pumps {
        let j = rng.below(n_nodes);
        if is_ref[j] {
            continue;
        }
        let r = *refs.iter().min_by_key(|&&r| r.abs_diff(j)).unwrap();
        let flow = 1.0 + 60.0 * rng.uniform();
        writeln!(y, "  b{k}: {{ kind: pump, from: n{r}, to: n{j}, flow: {flow:.3} L/min }}").unwrap();
        k += 1;
        writeln!(y, "  b{k}: {{ kind: orifice, from: n{j}, to: n{r}, area: {:.3} mm^2 }}", 5.0 + 30.0 * rng.uniform())
            .unwrap();
        k += 1;
    }
    y
}

/// Sizes of the 200 circuits: spread from 3 to 2,000 branches, denser at the small end.
fn size(i: usize) -> usize {
    let t = i as f64 / 199.0;
    (3.0 * (2000.0f64 / 3.0).powf(t)).round() as usize
}

#[test]
fn every_random_passive_circuit_converges() {
    let dir = common::temp_dir("random");
    let mut failures = Vec::new();
    let mut worst = (0usize, 0usize, 0usize);
    let mut total = 0usize;
    let mut by_band = [(0usize, 0usize, 0usize); 4]; // (circuits, iterations, max) per band
    let only: Option<usize> = std::env::var("RANDOM_CIRCUIT").ok().and_then(|v| v.parse().ok());
    for i in 0..200 {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let n = size(i);
        let yaml = random_circuit(1000 + i as u64, n);
        let p = common::write(&dir, &format!("r{i}.yaml"), &yaml);
        let c = load_circuit(&p).unwrap_or_else(|r| panic!("circuit {i} ({n} branches) does not load: {r}"));
        let mut s = CircuitSolver::new(&c).unwrap();
        match s.solve() {
            Ok(sol) => {
                let it = sol.stats.iterations;
                total += it;
                if it > worst.0 {
                    worst = (it, i, c.branches.len());
                }
                let band = match c.branches.len() {
                    0..50 => 0,
                    50..150 => 1,
                    150..500 => 2,
                    _ => 3,
                };
                by_band[band].0 += 1;
                by_band[band].1 += it;
                by_band[band].2 = by_band[band].2.max(it);
                // the solution is one: flow balance at every free node to the tolerance
                for (nd, node) in c.nodes.iter().enumerate() {
                    if !node.kind.is_reference() {
                        assert!(
                            sol.node_inflow[nd].abs() < 1e-9,
                            "circuit {i}: imbalance {} at {}",
                            sol.node_inflow[nd],
                            node.name
                        );
                    }
                }
                if it > MAX_ITERATIONS {
                    failures.push(format!("circuit {i} ({} branches): {it} iterations", c.branches.len()));
                }
            }
            Err(e) => failures.push(format!("circuit {i} ({} branches): {e}", c.branches.len())),
        }
    }
    println!(
        "200 random circuits: {} iterations in total, {:.1} per solve; most {} (circuit {}, {} branches)",
        total,
        total as f64 / 200.0,
        worst.0,
        worst.1,
        worst.2
    );
    for (label, b) in ["< 50", "50-150", "150-500", ">= 500"].iter().zip(by_band) {
        println!(
            "  {label} branches: {} circuits, {:.1} iterations on average, most {}",
            b.0,
            b.1 as f64 / b.0.max(1) as f64,
            b.2
        );
    }
    assert!(failures.is_empty(), "{} of 200 failed:\n{}", failures.len(), failures.join("\n"));
}
