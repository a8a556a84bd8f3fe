//! A solved circuit as JSON: what `hydronet solve --json` prints and the Python package's
//! `solve` returns.
//!
//! **Owns:** the JSON form of a [`Solution`] (SI values, keyed by the names of the circuit's
//! nodes, branches, parallel groups and cylinders).
//! **Must not:** solve, or print: the caller adds what it knows (the CLI its cavitation
//! report) and writes the text.

use crate::model::Circuit;
use crate::network::Solution;

/// The solution as JSON, SI values keyed by name: `circuit`; `nodes` (kind, `pressure_pa`,
/// `inflow_m3_s`); `branches` (kind, `from`, `to`, `flow_m3_s`, `dp_pa`); `groups` (the
/// parallel groups' total `flow_m3_s`, `dp_pa`, `members`); `cylinders` (`force_n`,
/// `piston_pressure_pa`, `rod_pressure_pa`); `newton` (`iterations`, `residual`).
pub fn to_json(c: &Circuit, s: &Solution) -> serde_json::Value {
    use serde_json::json;
    let nodes: serde_json::Map<String, serde_json::Value> = c
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            (
                n.name.clone(),
                json!({"kind": n.kind.name(), "pressure_pa": s.pressure[i], "inflow_m3_s": s.node_inflow[i]}),
            )
        })
        .collect();
    let branches: serde_json::Map<String, serde_json::Value> = c
        .branches
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let dp = s.pressure[b.from] - s.pressure[b.to];
            (b.name.clone(), json!({"kind": b.kind, "from": c.nodes[b.from].name, "to": c.nodes[b.to].name, "flow_m3_s": s.flow[i], "dp_pa": dp}))
        })
        .collect();
    let groups: serde_json::Map<String, serde_json::Value> = c
        .groups
        .iter()
        .map(|g| {
            let q: f64 = g.members.iter().map(|&m| s.flow[m]).sum();
            (g.name.clone(), json!({"flow_m3_s": q, "dp_pa": s.pressure[g.from] - s.pressure[g.to], "members": g.members.iter().map(|&m| c.branches[m].name.clone()).collect::<Vec<_>>()}))
        })
        .collect();
    let cylinders: serde_json::Map<String, serde_json::Value> = c
        .cylinders
        .iter()
        .enumerate()
        .map(|(i, cy)| (cy.name.clone(), json!({"force_n": s.cylinder_force[i], "piston_pressure_pa": s.pressure[cy.piston], "rod_pressure_pa": s.pressure[cy.rod]})))
        .collect();
    json!({
        "circuit": c.name,
        "nodes": nodes,
        "branches": branches,
        "groups": groups,
        "cylinders": cylinders,
        "newton": {"iterations": s.stats.iterations, "residual": s.stats.residual},
    })
}
