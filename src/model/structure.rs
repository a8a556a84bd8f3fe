//! Structural checks for a unique steady solution (issue 14), before any solve.
//!
//! A network of monotone branch laws has exactly one steady solution when every free node
//! (junction, chamber) reaches a pressure reference (accumulator, tank, boundary) through
//! branches whose flow depends on their pressure drop. Two kinds of branch carry a flow that
//! does not: a flow source (`pump`, `dr/d(dp) = 0` at every drop) and a closed branch (a
//! `leak` of zero conductance). A part of the circuit that reaches a reference only through
//! such branches has an undetermined pressure (a pump into it either has nowhere to go or
//! floats the part's pressure; a node between two zero-conductance leaks can take any
//! pressure), and the solver then reports either a singular Jacobian or a nonsense pressure.
//! [`check`] finds those parts and names their nodes.
//!
//! Whether a branch is pressure-determining is read from its law, not its kind: its
//! `dr/d(dp)` is probed at zero flow over drops of 0, +-1 mbar, +-1 bar and +-100 bar with its
//! default control; a law whose partial vanishes at every probe determines no pressure.
//!
//! A pump into a node whose only outlet is a check valve in its blocking direction passes
//! this check (the seat leakage does depend on the drop), but its solution is far outside the
//! physical range; the solution's sanity check
//! ([`crate::network::Solution::implausible_pressure`]) names that node after a solve.

use super::{Branch, Node};
use crate::components::{Fluid, LawInput};
use crate::spec::report::Report;
use petgraph::unionfind::UnionFind;

/// Drops (Pa) at which a law is probed for a pressure-dependent flow.
const PROBE_DROPS: [f64; 7] = [0.0, 100.0, -100.0, 1e5, -1e5, 1e7, -1e7];

/// Whether `b`'s flow depends on its drop somewhere (module documentation).
pub fn determines_pressure(b: &Branch, fluid: &Fluid) -> bool {
    let input = LawInput { fluid, control: b.law.default_control() };
    PROBE_DROPS.iter().any(|&dp| {
        let e = b.law.eval(0.0, dp, &input);
        e.d_ddp != 0.0 && e.d_ddp.is_finite()
    })
}

/// Report every part of the circuit that reaches a pressure reference only through flow
/// sources or closed branches, naming its nodes. Parts with no reference at all are the
/// graph check's (`no pressure reference`), not repeated here.
pub fn check(nodes: &[Node], branches: &[Branch], fluid: &Fluid, r: &mut Report) {
    let n = nodes.len();
    let mut all = UnionFind::<usize>::new(n);
    let mut determined = UnionFind::<usize>::new(n);
    let mut sources: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, b) in branches.iter().enumerate() {
        if b.from >= n || b.to >= n {
            continue;
        }
        all.union(b.from, b.to);
        if determines_pressure(b, fluid) {
            determined.union(b.from, b.to);
        } else {
            sources[b.from].push(k);
            sources[b.to].push(k);
        }
    }
    // does the whole connected part have a reference, and does each determined sub-part?
    let mut part_ref = vec![false; n];
    let mut sub_ref = vec![false; n];
    for (i, node) in nodes.iter().enumerate() {
        if node.kind.is_reference() {
            part_ref[all.find(i)] = true;
            sub_ref[determined.find(i)] = true;
        }
    }
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let root = determined.find(i);
        if !sub_ref[root] && part_ref[all.find(i)] {
            members.entry(root).or_default().push(i);
        }
    }
    let mut groups: Vec<Vec<usize>> = members.into_values().collect();
    groups.sort_by_key(|m| m[0]);
    for m in groups {
        let names: Vec<String> = m.iter().take(6).map(|&i| format!("`{}`", nodes[i].name)).collect();
        let more = if m.len() > 6 { format!(" and {} more", m.len() - 6) } else { String::new() };
        let mut via: Vec<String> = m
            .iter()
            .flat_map(|&i| sources[i].iter())
            .map(|&k| format!("`{}` ({})", branches[k].name, branches[k].kind))
            .collect();
        via.sort();
        via.dedup();
        via.truncate(6);
        let what = if m.len() == 1 { "node" } else { "nodes" };
        r.error(
            &nodes[m[0]].loc,
            format!(
                "{what} {}{more} reach a pressure reference only through flow sources or closed branches ({}): the steady pressure there has no unique solution",
                names.join(", "),
                via.join(", ")
            ),
            "give this part a path whose flow depends on pressure (an orifice, a relief valve, a leak with conductance > 0) to an accumulator, tank or boundary",
        );
    }
}
