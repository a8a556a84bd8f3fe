//! Generated circuits for benchmarks and property tests: a random but well-posed network of
//! orifices of any size, built directly as a validated [`Circuit`].
//!
//! The graph is a random spanning tree over junctions (so every node is connected), plus
//! extra random chords (loops, so that flow division is non-trivial), a few boundary nodes
//! as pressure references, and cylinders pushing flow into random junctions. With `b`
//! branches the system has roughly `b` flow unknowns and `b/1.5` pressure unknowns.
//!
//! Connections are *local* (a node links to nodes at most [`REACH`] places away in the
//! numbering), as in real hydraulic layouts where a hose joins neighbouring parts. A random
//! graph with long-range links would be an expander, whose LU factors are dense whatever the
//! ordering: that measures graph theory, not the solver.

use crate::components::orifice::Orifice;
use crate::components::Fluid;
use crate::model::{Branch, Circuit, Cylinder, Node, NodeKind};
use crate::spec::tree::Loc;
use std::sync::Arc;

/// A small deterministic random generator (xorshift64*), so generated circuits are the same
/// on every machine without a dependency.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// How far apart in the numbering two connected nodes may be.
pub const REACH: usize = 8;

/// A random orifice network with about `branches` branches.
pub fn orifice_network(branches: usize, seed: u64) -> Circuit {
    let mut rng = Rng::new(seed);
    let file: Arc<str> = Arc::from("<generated>");
    let loc = Loc::new(&file, 1, 1);
    let branches = branches.max(4);
    let n_nodes = (branches * 2 / 3).max(3);
    let n_refs = (n_nodes / 50).max(1);
    // references spread along the numbering, every `stride` nodes
    let stride = n_nodes / n_refs;
    let mut nodes = Vec::with_capacity(n_nodes);
    for i in 0..n_nodes {
        let kind = if i % stride == 0 && i / stride < n_refs { NodeKind::Boundary { pressure: 1e5 + 2e5 * rng.uniform() } } else { NodeKind::Junction };
        nodes.push(Node { name: format!("n{i}"), kind, compliance: None, loc: loc.clone() });
    }
    let mut edges = Vec::with_capacity(branches);
    // spanning tree: node i > 0 links to a random one of the REACH nodes before it
    for i in 1..n_nodes {
        edges.push((i - 1 - rng.below(i.min(REACH)), i));
    }
    while edges.len() < branches {
        let a = rng.below(n_nodes);
        let b = (a + 1 + rng.below(REACH)).min(n_nodes - 1);
        if a != b {
            edges.push((a, b));
        }
    }
    let mk = |(from, to): (usize, usize), k: usize, rng: &mut Rng| Branch {
        name: format!("b{k}"),
        from,
        to,
        law: Box::new(Orifice { area: 5e-6 + 50e-6 * rng.uniform(), discharge_coefficient: 0.65, critical_reynolds: 12.0 }),
        kind: "orifice",
        component: None,
        group: None,
        params: Default::default(),
        loc: loc.clone(),
    };
    let branches: Vec<Branch> = edges.into_iter().enumerate().map(|(k, e)| mk(e, k, &mut rng)).collect();
    // cylinders between pairs of free junctions, one per 20 branches
    let mut cylinders = Vec::new();
    let n_cyl = (branches.len() / 20).max(1);
    for k in 0..n_cyl {
        let free = |i: usize| !(i % stride == 0 && i / stride < n_refs);
        let piston = rng.below(n_nodes);
        let rod = (piston + 1 + rng.below(REACH)).min(n_nodes - 1);
        if rod == piston || !free(piston) || !free(rod) {
            continue;
        }
        cylinders.push(Cylinder {
            name: format!("c{k}"),
            piston,
            rod,
            piston_area: 5e-3,
            ring_area: 3e-3,
            stroke: 0.3,
            position: 0.0,
            velocity: 0.2 * (rng.uniform() - 0.5),
            extra: Default::default(),
            loc: loc.clone(),
        });
    }
    Circuit { name: format!("orifice_network_{}", branches.len()), description: String::new(), fluid: Fluid::default(), nodes, branches, cylinders, groups: vec![] }
}
