//! The circuit as a system of equations: unknown numbering, residual, Jacobian stamping.
//!
//! **Owns:** which quantities are unknown at an instant (the pressure of every node that does
//! not fix its own, the flow of every branch), the equations (flow balance at those nodes,
//! each branch's law), their scaling, the fixed sparsity pattern, and the operating point
//! (cylinder velocities, valve currents, accumulator and tank states) that an instant is
//! solved for.
//! **Must not:** integrate in time (that is `sim`, later) or know how the linear algebra is
//! done (that is `solver`).
//!
//! # Equations
//! With `q_b` the flow of branch `b` from its `from` node to its `to` node and `p_n` node
//! pressures:
//! - at every node `n` without a pressure of its own (junction, chamber):
//!   `sum_{b into n} q_b - sum_{b out of n} q_b + s_n = 0`, where `s_n` is the flow a
//!   cylinder pushes into the node: `A_piston v` into its piston chamber and `-A_ring v` into
//!   its rod chamber (`v > 0` in compression, eqs. 3.10-3.11), less the node's `demand`
//!   (a flow leaving the circuit there, [`crate::model::Node::demand`]; EPANET's base demand);
//! - for every branch: its law `r_b(q_b, p_from - p_to + rho g (z_from - z_to)) = 0` (see
//!   `components`), `z` the nodes' `elevation`s: the law sees the drop of piezometric pressure
//!   while node pressures stay static ([`crate::model::Circuit::gravity_drop`], computed once
//!   per branch in [`Network`]; zero where the ends are at one height, so circuits without
//!   elevations solve exactly as before).
//!
//! Accumulators (pressure from their gas volume, eq. 3.21), tanks (surface pressure plus
//! head) and boundary nodes fix their pressure at an instant; the net flow into them is an
//! output (what an integrator turns into a new gas volume or level). In a time simulation
//! ([`Network::compliant`]) so do compliant nodes (a junction or chamber declaring
//! `compliance:`, [`crate::model::Compliance`]): their pressure follows from their oil content,
//! a state, and the flow into them is what the integrator turns into a new content. Static
//! solves ([`Network::new`]) keep them free: at steady state a compliant node is an
//! incompressible one.
//!
//! Unknowns are scaled to bar and L/s, residuals to L/s, so that the solver's max-norm
//! tolerances mean the same for every row: `1e-10` is 1e-13 m^3/s of flow imbalance.

pub mod synthetic;
pub mod tabulated;

use crate::components::LawInput;
use crate::model::{Circuit, NodeKind};
use crate::solver::{
    End, GradientMethod, GradientOptions, Newton, NewtonOptions, NodalNewton, NodalOptions, NodalSystem,
    NonlinearSystem, Pattern, SolveError, SolveStats,
};
use crate::units::{parse_as, Dim};

/// Pressure scale of the unknowns, Pa (1 bar).
pub const P_REF: f64 = 1e5;
/// Flow scale of the unknowns and residuals, m^3/s (1 L/s).
pub const Q_REF: f64 = 1e-3;

/// The inputs of one instant.
#[derive(Debug, PartialEq)]
pub struct OperatingPoint {
    /// Compression rate of every cylinder, m/s.
    pub cylinder_velocity: Vec<f64>,
    /// Control input of every branch (valve current in A).
    pub control: Vec<f64>,
    /// Pressure of every reference node (accumulator, tank, boundary, and in a time
    /// simulation a compliant node), Pa; unused for others.
    pub reference_pressure: Vec<f64>,
    /// Internal states of the branch laws (a relief valve's overshoot lag), all branches in
    /// order, [`Network::state_offset`] giving each branch's slice. Empty: every law at its
    /// equilibrium (the quasi-static law), which is what static solves use.
    pub law_state: Vec<f64>,
}

impl Clone for OperatingPoint {
    fn clone(&self) -> Self {
        OperatingPoint {
            cylinder_velocity: self.cylinder_velocity.clone(),
            control: self.control.clone(),
            reference_pressure: self.reference_pressure.clone(),
            law_state: self.law_state.clone(),
        }
    }
    /// Copies into the existing vectors (no allocation once they have the capacity): the
    /// solver keeps the last good operating point this way at every solve.
    fn clone_from(&mut self, o: &Self) {
        self.cylinder_velocity.clone_from(&o.cylinder_velocity);
        self.control.clone_from(&o.control);
        self.reference_pressure.clone_from(&o.reference_pressure);
        self.law_state.clone_from(&o.law_state);
    }
}

impl OperatingPoint {
    /// The operating point a circuit file describes: its cylinder velocities, valve currents,
    /// and the initial accumulator pressures and tank levels.
    pub fn initial(c: &Circuit) -> Self {
        OperatingPoint {
            cylinder_velocity: c.cylinders.iter().map(|cy| cy.velocity).collect(),
            control: c.branches.iter().map(|b| b.law.default_control()).collect(),
            reference_pressure: c
                .nodes
                .iter()
                .map(|n| match &n.kind {
                    NodeKind::Boundary { pressure } => *pressure,
                    NodeKind::Accumulator(a) => a.initial_pressure,
                    NodeKind::Tank(t) => t.pressure(t.initial_level, c.fluid.density),
                    _ => n.compliance.as_ref().and_then(|k| k.pressure).unwrap_or(f64::NAN),
                })
                .collect(),
            law_state: Vec::new(),
        }
    }

    /// Apply `NAME=VALUE` as given on the command line: `CYL.velocity`, `BRANCH.current`,
    /// `ACC.pressure`, `ACC.gas_volume`, `TANK.level`, `NODE.pressure` (boundary).
    pub fn set(&mut self, c: &Circuit, assignment: &str) -> Result<(), String> {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| format!("`{assignment}` is not NAME=VALUE; write e.g. `cyl.velocity=0.5 m/s`"))?;
        let (item, quantity) = name
            .trim()
            .rsplit_once('.')
            .ok_or_else(|| format!("`{name}` must be ITEM.QUANTITY, e.g. `cyl.velocity`"))?;
        let value = value.trim();
        let read = |dim: Dim| parse_as(value, dim).map_err(|e| format!("{name}: {e}; {}", e.help()));
        if let Some(i) = c.cylinder(item) {
            return match quantity {
                "velocity" => {
                    self.cylinder_velocity[i] = read(Dim::VELOCITY)?;
                    Ok(())
                }
                _ => Err(format!("cylinder `{item}` has no settable `{quantity}`; use `{item}.velocity`")),
            };
        }
        if let Some(b) = c.branch(item) {
            return match quantity {
                "current" if c.branches[b].law.has_current() => {
                    self.control[b] = read(Dim::CURRENT)?;
                    Ok(())
                }
                _ => Err(format!("branch `{item}` ({}) has no settable `{quantity}`", c.branches[b].kind)),
            };
        }
        if let Some(g) = c.group(item) {
            if quantity == "current" {
                let v = read(Dim::CURRENT)?;
                for &m in &c.groups[g].members {
                    if c.branches[m].law.has_current() {
                        self.control[m] = v;
                    }
                }
                return Ok(());
            }
        }
        if let Some(n) = c.node(item) {
            return match (&c.nodes[n].kind, quantity) {
                (NodeKind::Accumulator(a), "pressure") => {
                    let p = read(Dim::PRESSURE)?;
                    if p < a.precharge_pressure {
                        return Err(format!(
                            "{name}: {:.1} bar is below the precharge of {:.1} bar (the accumulator would be empty)",
                            p / 1e5,
                            a.precharge_pressure / 1e5
                        ));
                    }
                    self.reference_pressure[n] = p;
                    Ok(())
                }
                (NodeKind::Accumulator(a), "gas_volume") => {
                    let v = read(Dim::VOLUME)?;
                    if !(v > 0.0 && v <= a.gas_volume && a.pressure(v) >= a.precharge_pressure) {
                        return Err(format!("{name}: gas volume must be positive and small enough that the pressure stays above the precharge (static gas volume {:.3} L)", a.static_gas_volume() * 1e3));
                    }
                    self.reference_pressure[n] = a.pressure(v);
                    Ok(())
                }
                (NodeKind::Tank(t), "level") => {
                    let h = read(Dim::LENGTH)?;
                    self.reference_pressure[n] = t.pressure(h, c.fluid.density);
                    Ok(())
                }
                (NodeKind::Boundary { .. }, "pressure") => {
                    self.reference_pressure[n] = read(Dim::PRESSURE)?;
                    Ok(())
                }
                (k, _) => Err(format!("node `{item}` ({}) has no settable `{quantity}`", k.name())),
            };
        }
        Err(format!("`{item}` is not a cylinder, branch, group or node of circuit `{}`", c.name))
    }
}

/// Numbering and stamping positions, built once per circuit.
#[derive(Clone, Debug)]
pub struct Network {
    /// Unknown index of each node's pressure (None for reference nodes).
    node_unknown: Vec<Option<usize>>,
    /// Node of each pressure unknown.
    free_nodes: Vec<usize>,
    pattern: Pattern,
    /// Per branch: slots of (balance row of `from`, col q), (balance row of `to`, col q),
    /// (law row, col q), (law row, col p_from), (law row, col p_to); usize::MAX when absent.
    slots: Vec<[usize; 5]>,
    /// Slot of the diagonal entry (balance row, own pressure) of every free node: zero in a
    /// plain solve, the pseudo-capacitance in pseudo-transient continuation.
    diag: Vec<usize>,
    /// Start of each branch's law states in [`OperatingPoint::law_state`], and their total.
    state_offset: Vec<usize>,
    state_count: usize,
    /// Gravity head of each branch, Pa ([`Circuit::gravity_drop`]): added to `p_from - p_to`
    /// before the law sees the drop.
    gravity: Vec<f64>,
    /// `(pressure unknown, demand in m^3/s)` of every free node with a nonzero
    /// [`crate::model::Node::demand`]: a constant outflow in its balance.
    demands: Vec<(usize, f64)>,
}

/// The drop a law sees: the static pressure difference `dp` plus the gravity head `g` (Pa);
/// `dp` itself, bit for bit, when `g` is zero (a circuit without elevations).
#[inline]
pub(crate) fn with_gravity(dp: f64, g: f64) -> f64 {
    if g == 0.0 {
        dp
    } else {
        dp + g
    }
}

/// Most internal states one law may declare.
pub const MAX_LAW_STATES: usize = 8;

const NONE: usize = usize::MAX;

impl Network {
    /// The network of a static solve: every junction and chamber is free (incompressible
    /// oil), compliant or not.
    pub fn new(c: &Circuit) -> Result<Network, SolveError> {
        Self::build(c, false)
    }

    /// The network of an instant of a time simulation: compliant nodes
    /// ([`crate::model::Compliance`]) are reference nodes too, their pressure in
    /// [`OperatingPoint::reference_pressure`] (set by the simulator from their oil content).
    /// Identical to [`Network::new`] for a circuit without compliant nodes.
    pub fn compliant(c: &Circuit) -> Result<Network, SolveError> {
        Self::build(c, true)
    }

    /// Whether node `n` is a reference node of this network (its pressure not an unknown).
    pub fn is_reference(&self, n: usize) -> bool {
        self.node_unknown[n].is_none()
    }

    fn build(c: &Circuit, compliant: bool) -> Result<Network, SolveError> {
        let mut node_unknown = vec![None; c.nodes.len()];
        let mut free_nodes = Vec::new();
        for (i, n) in c.nodes.iter().enumerate() {
            if matches!(n.kind, NodeKind::Port) {
                return Err(SolveError::NonFinite {
                    what: "open port (a sub-circuit cannot be solved on its own; instantiate it)",
                    place: n.name.clone(),
                });
            }
            let reference = if compliant { n.is_reference_in_time() } else { n.kind.is_reference() };
            if !reference {
                node_unknown[i] = Some(free_nodes.len());
                free_nodes.push(i);
            }
        }
        let ends: Vec<(usize, usize)> = c
            .branches
            .iter()
            .map(|br| (node_unknown[br.from].unwrap_or(NONE), node_unknown[br.to].unwrap_or(NONE)))
            .collect();
        let (pattern, slots, diag) = branch_pattern(free_nodes.len(), &ends);
        let mut state_offset = Vec::with_capacity(c.branches.len());
        let mut state_count = 0;
        for br in &c.branches {
            state_offset.push(state_count);
            let k = br.law.states();
            if k > MAX_LAW_STATES {
                return Err(SolveError::NonFinite {
                    what: "law with more internal states than MAX_LAW_STATES",
                    place: br.name.clone(),
                });
            }
            state_count += k;
        }
        let gravity = (0..c.branches.len()).map(|b| c.gravity_drop(b)).collect();
        let demands = free_nodes
            .iter()
            .enumerate()
            .filter(|&(_, &n)| c.nodes[n].demand != 0.0)
            .map(|(k, &n)| (k, c.nodes[n].demand))
            .collect();
        Ok(Network { node_unknown, free_nodes, pattern, slots, diag, state_offset, state_count, gravity, demands })
    }

    pub fn len(&self) -> usize {
        self.pattern.n
    }

    pub fn is_empty(&self) -> bool {
        self.pattern.n == 0
    }

    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The unknown holding node `node`'s pressure (scaled by [`P_REF`]), or `None` for a
    /// reference node.
    pub fn pressure_unknown(&self, node: usize) -> Option<usize> {
        self.node_unknown[node]
    }

    pub fn pressure_unknowns(&self) -> usize {
        self.free_nodes.len()
    }

    /// Total number of law states (length of a non-empty [`OperatingPoint::law_state`]).
    pub fn law_states(&self) -> usize {
        self.state_count
    }

    /// `(pressure unknown, m^3/s)` of every free node with a demand (a constant outflow).
    pub fn demands(&self) -> &[(usize, f64)] {
        &self.demands
    }

    /// Gravity head of branch `b`, Pa: its law sees `p_from - p_to + gravity_drop(b)`.
    #[inline]
    pub fn gravity_drop(&self, b: usize) -> f64 {
        self.gravity[b]
    }

    /// Where branch `b`'s law states start in [`OperatingPoint::law_state`].
    pub fn state_offset(&self, b: usize) -> usize {
        self.state_offset[b]
    }

    /// Node pressure (Pa) from the unknowns and the operating point.
    #[inline]
    pub fn pressure(&self, node: usize, x: &[f64], op: &OperatingPoint) -> f64 {
        match self.node_unknown[node] {
            Some(i) => x[i] * P_REF,
            None => op.reference_pressure[node],
        }
    }

    /// An initial guess: every free node at the mean reference pressure, no flow.
    pub fn initial_guess(&self, c: &Circuit, op: &OperatingPoint) -> Vec<f64> {
        let refs: Vec<f64> = (0..c.nodes.len())
            .filter(|&i| self.node_unknown[i].is_none())
            .map(|i| op.reference_pressure[i])
            .filter(|p| p.is_finite())
            .collect();
        let p0 = if refs.is_empty() { 0.0 } else { refs.iter().sum::<f64>() / refs.len() as f64 };
        let mut x = vec![0.0; self.len()];
        for xi in x.iter_mut().take(self.free_nodes.len()) {
            *xi = p0 / P_REF;
        }
        x
    }
}

/// The network at one operating point, as the solver sees it.
pub struct NetworkSystem<'a> {
    pub circuit: &'a Circuit,
    pub network: &'a Network,
    pub op: &'a OperatingPoint,
    /// Pseudo-transient term: every free node gets a capacitance `c` ((L/s)/bar) against the
    /// previous pseudo-time iterate: `balance - c (p - p_old) = 0`. `None` in a plain solve.
    pub pseudo: Option<(f64, &'a [f64])>,
}

impl NonlinearSystem for NetworkSystem<'_> {
    fn len(&self) -> usize {
        self.network.len()
    }

    fn pattern(&self) -> &Pattern {
        &self.network.pattern
    }

    fn eval(&mut self, x: &[f64], r: &mut [f64], mut jac: Option<&mut [f64]>) {
        let (c, net, op) = (self.circuit, self.network, self.op);
        let np = net.free_nodes.len();
        r[..np].iter_mut().for_each(|v| *v = 0.0);
        // cylinder injections
        for (i, cy) in c.cylinders.iter().enumerate() {
            let v = op.cylinder_velocity[i];
            if let Some(k) = net.node_unknown[cy.piston] {
                r[k] += cy.piston_area * v / Q_REF;
            }
            if let Some(k) = net.node_unknown[cy.rod] {
                r[k] -= cy.ring_area * v / Q_REF;
            }
        }
        for &(k, d) in &net.demands {
            r[k] -= d / Q_REF;
        }
        for (b, br) in c.branches.iter().enumerate() {
            let xq = x[np + b];
            let q = xq * Q_REF;
            let pf = net.pressure(br.from, x, op);
            let pt = net.pressure(br.to, x, op);
            let dp = with_gravity(pf - pt, net.gravity[b]);
            if let Some(k) = net.node_unknown[br.from] {
                r[k] -= xq;
            }
            if let Some(k) = net.node_unknown[br.to] {
                r[k] += xq;
            }
            let input = LawInput { fluid: &c.fluid, control: op.control[b] };
            let nst = br.law.states();
            let e = if nst > 0 && !op.law_state.is_empty() {
                let off = net.state_offset[b];
                let mut d_dx = [0.0; MAX_LAW_STATES];
                br.law.eval_with_states(q, dp, &input, &op.law_state[off..off + nst], &mut d_dx[..nst])
            } else {
                br.law.eval(q, dp, &input)
            };
            r[np + b] = e.residual / Q_REF;
            if let Some(j) = jac.as_deref_mut() {
                stamp_branch(j, &net.slots[b], &e);
            }
        }
        if let Some((cap, x_old)) = self.pseudo {
            for k in 0..np {
                r[k] -= cap * (x[k] - x_old[k]);
            }
            if let Some(j) = jac.as_deref_mut() {
                for &d in &net.diag {
                    j[d] -= cap;
                }
            }
        }
    }

    fn equation_name(&self, i: usize) -> String {
        let np = self.network.free_nodes.len();
        if i < np {
            format!("flow balance at node `{}`", self.circuit.nodes[self.network.free_nodes[i]].name)
        } else {
            let b = &self.circuit.branches[i - np];
            format!("law of branch `{}` ({})", b.name, b.kind)
        }
    }

    fn unknown_name(&self, i: usize) -> String {
        let np = self.network.free_nodes.len();
        if i < np {
            format!("pressure at node `{}`", self.circuit.nodes[self.network.free_nodes[i]].name)
        } else {
            format!("flow through branch `{}`", self.circuit.branches[i - np].name)
        }
    }
}

/// The network at one operating point as a node system ([`crate::solver::NodalSystem`]):
/// free nodes, branches with their laws, the cylinders' flows as injections; scaled to bar
/// and L/s like [`NetworkSystem`].
pub struct NodalView<'a> {
    pub circuit: &'a Circuit,
    pub network: &'a Network,
    pub op: &'a OperatingPoint,
}

impl NodalSystem for NodalView<'_> {
    fn nodes(&self) -> usize {
        self.network.free_nodes.len()
    }

    fn branches(&self) -> usize {
        self.circuit.branches.len()
    }

    fn ends(&self, b: usize) -> (End, End) {
        let br = &self.circuit.branches[b];
        let end = |n: usize| match self.network.node_unknown[n] {
            Some(i) => End::Free(i),
            None => End::Fixed(self.op.reference_pressure[n] / P_REF),
        };
        (end(br.from), end(br.to))
    }

    fn injections(&self, s: &mut [f64]) {
        s.fill(0.0);
        for (i, cy) in self.circuit.cylinders.iter().enumerate() {
            let v = self.op.cylinder_velocity[i];
            if let Some(k) = self.network.node_unknown[cy.piston] {
                s[k] += cy.piston_area * v / Q_REF;
            }
            if let Some(k) = self.network.node_unknown[cy.rod] {
                s[k] -= cy.ring_area * v / Q_REF;
            }
        }
        for &(k, d) in &self.network.demands {
            s[k] -= d / Q_REF;
        }
    }

    fn law(&self, b: usize, q: f64, u: f64) -> (f64, f64, f64) {
        let (c, net, op) = (self.circuit, self.network, self.op);
        let br = &c.branches[b];
        let input = LawInput { fluid: &c.fluid, control: op.control[b] };
        let nst = br.law.states();
        let dp = with_gravity(u * P_REF, net.gravity[b]);
        let e = if nst > 0 && !op.law_state.is_empty() {
            let off = net.state_offset[b];
            let mut d_dx = [0.0; MAX_LAW_STATES];
            br.law.eval_with_states(q * Q_REF, dp, &input, &op.law_state[off..off + nst], &mut d_dx[..nst])
        } else {
            br.law.eval(q * Q_REF, dp, &input)
        };
        (e.residual / Q_REF, e.d_dq, e.d_ddp * P_REF / Q_REF)
    }

    fn law_and_own_drop(&self, b: usize, q: f64, u: f64) -> ((f64, f64, f64), Option<(f64, f64)>) {
        let (c, op) = (self.circuit, self.op);
        let br = &c.branches[b];
        if br.law.states() > 0 && !op.law_state.is_empty() {
            return (self.law(b, q, u), None);
        }
        let input = LawInput { fluid: &c.fluid, control: op.control[b] };
        let g = self.network.gravity[b];
        let (e, own) = br.law.eval_and_drop(q * Q_REF, with_gravity(u * P_REF, g), &input);
        // the drop in bar (of the static pressures: the law's own drop less the gravity head),
        // the conductance dq/du = 1/(d dp/dq) in (L/s)/bar
        let own = own.and_then(|(dp, slope)| {
            (slope > 0.0 && slope.is_finite() && dp.is_finite())
                .then(|| (with_gravity(dp, -g) / P_REF, P_REF / (Q_REF * slope)))
        });
        ((e.residual / Q_REF, e.d_dq, e.d_ddp * P_REF / Q_REF), own)
    }

    fn node_name(&self, n: usize) -> String {
        format!("node `{}`", self.circuit.nodes[self.network.free_nodes[n]].name)
    }

    fn branch_name(&self, b: usize) -> String {
        let br = &self.circuit.branches[b];
        format!("branch `{}` ({})", br.name, br.kind)
    }
}

/// Whether the full system's residual `r` (balances, then laws; scaled) at `(p, q)` is
/// within `tol` plus what rounding of each equation's terms leaves (64 ulp of the flows a
/// balance sums, of a law's `|dr/dq q| + |dr/du| max(|p_from|, |p_to|)`).
fn within_rounding(view: &NodalView, p: &[f64], q: &[f64], r: &[f64], tol: f64) -> bool {
    const ULPS: f64 = 64.0 * f64::EPSILON;
    let np = p.len();
    let mut sums = vec![0.0; np];
    view.injections(&mut sums);
    sums.iter_mut().for_each(|v| *v = v.abs());
    for b in 0..q.len() {
        let (f, t) = view.ends(b);
        let (pf, pt) = (f.potential(p), t.potential(p));
        let (_, rq, ru) = view.law(b, q[b], pf - pt);
        let g = view.network.gravity[b] / P_REF;
        let floor = ULPS * ((rq * q[b]).abs() + ru.abs() * pf.abs().max(pt.abs()).max(g.abs()));
        if !(r[np + b].abs() <= tol + floor) {
            return false;
        }
        for e in [f, t] {
            if let End::Free(i) = e {
                sums[i] += q[b].abs();
            }
        }
    }
    (0..np).all(|i| r[i].abs() <= tol + ULPS * sums[i])
}

/// The Jacobian pattern of a network of `np` pressure unknowns and one flow unknown per
/// branch (unknown `np + b`, law row `np + b`), the branches given by the pressure rows of
/// their ends (`NONE` for a reference node): per branch its slots (balance row of `from`,
/// balance row of `to`, law row: q, p_from, p_to; `NONE` where absent) and per pressure
/// unknown the slot of its diagonal (the pseudo-transient capacitance).
pub(crate) fn branch_pattern(np: usize, ends: &[(usize, usize)]) -> (Pattern, Vec<[usize; 5]>, Vec<usize>) {
    let mut entries = Vec::with_capacity(5 * ends.len() + np);
    let mut want = Vec::with_capacity(ends.len());
    for (b, &(pf, pt)) in ends.iter().enumerate() {
        let q = np + b;
        let mut w = [NONE; 5];
        let mut push = |r: usize, col: usize, k: usize| {
            w[k] = entries.len();
            entries.push((r, col));
        };
        if pf != NONE {
            push(pf, q, 0);
        }
        if pt != NONE {
            push(pt, q, 1);
        }
        push(q, q, 2);
        if pf != NONE {
            push(q, pf, 3);
        }
        if pt != NONE {
            push(q, pt, 4);
        }
        want.push(w);
    }
    let diag_start = entries.len();
    entries.extend((0..np).map(|k| (k, k)));
    let (pattern, entry_slot) = Pattern::from_entries(np + ends.len(), &entries);
    let slots = want.into_iter().map(|w| w.map(|e| if e == NONE { NONE } else { entry_slot[e] })).collect();
    let diag = (0..np).map(|k| entry_slot[diag_start + k]).collect();
    (pattern, slots, diag)
}

/// Stamp one branch's Jacobian entries: `-1`/`+1` for its flow in the balance rows of its
/// `from`/`to` nodes, and its law's partials (scaled to bar and L/s) in its law row; `slots`
/// as in [`Network`] (`usize::MAX` where an end is a reference node).
#[inline]
pub(crate) fn stamp_branch(j: &mut [f64], s: &[usize; 5], e: &crate::components::LawEval) {
    if s[0] != NONE {
        j[s[0]] -= 1.0;
    }
    if s[1] != NONE {
        j[s[1]] += 1.0;
    }
    j[s[2]] += e.d_dq;
    let dp_scaled = e.d_ddp * P_REF / Q_REF;
    if s[3] != NONE {
        j[s[3]] += dp_scaled;
    }
    if s[4] != NONE {
        j[s[4]] -= dp_scaled;
    }
}

/// Pressures and flows at one instant, SI.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Solution {
    /// Absolute pressure of every node, Pa.
    pub pressure: Vec<f64>,
    /// Flow of every branch from its `from` to its `to` node, m^3/s.
    pub flow: Vec<f64>,
    /// Net flow the network delivers into each node, m^3/s (inflow minus outflow plus cylinder
    /// injection minus the node's demand). Zero at free nodes to solver tolerance; at an accumulator, what it receives.
    pub node_inflow: Vec<f64>,
    /// Force of every cylinder along its axis, extension positive, N (eq. 3.15).
    pub cylinder_force: Vec<f64>,
    pub stats: SolveStats,
}

/// Highest pressure a solution may have to be physical, Pa (10,000 bar).
pub const MAX_PLAUSIBLE_PRESSURE: f64 = 1e9;

impl Solution {
    /// The node whose pressure is furthest outside the physical range, `(node, Pa)`: above
    /// [`MAX_PLAUSIBLE_PRESSURE`] or below 0 absolute; `None` when every pressure is within.
    pub fn implausible_pressure(&self) -> Option<(usize, f64)> {
        let mut worst: Option<(usize, f64, f64)> = None;
        for (n, &p) in self.pressure.iter().enumerate() {
            let excess = if p > MAX_PLAUSIBLE_PRESSURE {
                p / MAX_PLAUSIBLE_PRESSURE
            } else if p < 0.0 {
                1.0 - p / 1e5
            } else {
                0.0
            };
            if excess > 0.0 && worst.is_none_or(|w| excess > w.2) {
                worst = Some((n, p, excess));
            }
        }
        worst.map(|(n, p, _)| (n, p))
    }
}

/// A failed solve that in fact sits at the rounding floor of its residual: the Newton step has
/// shrunk below 1e-8 (bar or L/s) and the residual is within 100 times the tolerance. A law
/// whose residual carries the difference of two large pressures (a 100 Pa loss between two
/// 113 bar nodes) cannot be resolved below ~1e-11 L/s in double precision.
fn at_rounding_floor(e: &SolveError) -> Option<SolveStats> {
    match e {
        SolveError::NotConverged { iterations, residual, step, .. } if *residual <= 1e-9 && *step <= 1e-8 => {
            Some(SolveStats {
                iterations: *iterations,
                residual: *residual,
                step: *step,
                backtracks: 0,
                ..SolveStats::default()
            })
        }
        _ => None,
    }
}

/// Schedule of a pseudo-transient continuation: first and last pseudo-capacitance
/// ((L/s)/bar), most pseudo steps, and most Newton steps per pseudo step (None: the options').
#[derive(Clone, Copy)]
struct Pseudo {
    cap0: f64,
    cap_end: f64,
    steps: usize,
    iterations: Option<usize>,
}

/// The continuation from the last converged solution when a warm Newton solve fails: a
/// 0.1 L/s imbalance moves a node by 1 bar in the first pseudo step; it ends once the
/// capacitance term is below 1e-6 L/s per bar of change (the final plain solve polishes), and
/// gives up after 40 pseudo steps or a pseudo step of more than 10 Newton steps, for the
/// input and cold continuations to try.
const WARM_PSEUDO: Pseudo = Pseudo { cap0: 0.1, cap_end: 1e-6, steps: 40, iterations: Some(10) };

/// A circuit, its network and a Newton workspace: solve instant after instant, warm-started.
pub struct CircuitSolver<'c> {
    pub circuit: &'c Circuit,
    pub network: Network,
    pub op: OperatingPoint,
    newton: Newton,
    x: Vec<f64>,
    /// The last accepted pseudo-transient iterate (continuation workspace, sized once).
    x_old: Vec<f64>,
    /// The last converged solve: its unknowns and operating point (for the input
    /// continuation of [`CircuitSolver::solve_in_place`]), and scratch for the target.
    good: Option<(Vec<f64>, OperatingPoint)>,
    target: OperatingPoint,
    /// The nodal method's workspace ([`crate::solver::NodalNewton`]), built on first use.
    nodal: Option<NodalNewton>,
    /// The gradient method's workspace ([`crate::solver::GradientMethod`]), built on first use.
    gradient: Option<GradientMethod>,
    /// Whether every branch law is of a monotone kind ([`MONOTONE_KINDS`]): the gradient
    /// method applies.
    monotone: bool,
    /// Whether every law is also explicit in the flow ([`EXPLICIT_FLOW_KINDS`]): the nodal
    /// method goes first.
    explicit_flow: bool,
    /// The warm start kept while a method is tried (sized once).
    x_try: Vec<f64>,
    /// Which method produced the last solution.
    method: Method,
}

/// Branch kinds whose laws are strictly increasing in their flow and nonincreasing in their
/// drop (orifice, hose or pipe, leak, check valve with its crack plateau, relief valve with
/// its leakage, pump as a flow source): a network of them has one solution and the gradient
/// method ([`crate::solver::GradientMethod`]) applies.
pub const MONOTONE_KINDS: &[&str] = &["orifice", "hose", "leak", "check_valve", "relief_valve", "pump"];

/// Monotone kinds whose law gives the flow explicitly from the drop (`r = q - f(dp)`): a
/// network of only these is solved by the nodal method first (the flows eliminated exactly,
/// one law evaluation each), where the gradient method would start from the laminar
/// linearisation at zero drop and shrink the flows by halves.
pub const EXPLICIT_FLOW_KINDS: &[&str] = &["orifice", "leak", "pump"];

/// Free nodes from which a monotone network is solved by the gradient method even when warm
/// (smaller ones keep the full Newton iteration on warm solves: a time integrator's hot path,
/// one or two LU steps).
pub const GRADIENT_MIN_NODES: usize = 500;

/// Unknowns up to which a gradient solution is polished by the full Newton iteration (to the
/// network's absolute tolerance, as every other path ends).
const POLISH_MAX_UNKNOWNS: usize = 5000;

/// The method that produced a solution ([`CircuitSolver::method`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Full Newton on pressures and flows (sparse LU), with its continuations.
    #[default]
    Newton,
    /// The gradient method (Todini-Pilati, sparse Cholesky on the node system).
    Gradient,
    /// The nodal method (exact flow elimination, convex line search).
    Nodal,
}

impl OperatingPoint {
    /// `self = a + s (b - a)`, element-wise (law states from `b` when `a` has none).
    fn lerp_from(&mut self, a: &OperatingPoint, b: &OperatingPoint, s: f64) {
        let mix = |out: &mut Vec<f64>, a: &[f64], b: &[f64]| {
            if a.len() == b.len() {
                out.clear();
                out.extend(a.iter().zip(b).map(|(x, y)| x + s * (y - x)));
            } else {
                out.clear();
                out.extend_from_slice(b);
            }
        };
        mix(&mut self.cylinder_velocity, &a.cylinder_velocity, &b.cylinder_velocity);
        mix(&mut self.control, &a.control, &b.control);
        mix(&mut self.reference_pressure, &a.reference_pressure, &b.reference_pressure);
        mix(&mut self.law_state, &a.law_state, &b.law_state);
    }
}

impl<'c> CircuitSolver<'c> {
    /// A solver with the network's default tolerances: residuals (scaled to L/s) below
    /// 1e-11, i.e. 1e-14 m^3/s of flow imbalance at any node or in any law.
    pub fn new(circuit: &'c Circuit) -> Result<Self, SolveError> {
        Self::with_options(circuit, Self::default_options())
    }

    pub fn default_options() -> NewtonOptions {
        // the rounding floor as `at_rounding_floor` accepts it, detected without a line search
        NewtonOptions { residual_tol: 1e-11, rounding_floor_residual: 1e-9, ..NewtonOptions::default() }
    }

    pub fn with_options(circuit: &'c Circuit, options: NewtonOptions) -> Result<Self, SolveError> {
        Self::with_network(circuit, Network::new(circuit)?, options)
    }

    /// A solver on a given numbering of `circuit` ([`Network::new`] or, in a time
    /// simulation, [`Network::compliant`]).
    pub fn with_network(circuit: &'c Circuit, network: Network, options: NewtonOptions) -> Result<Self, SolveError> {
        let op = OperatingPoint::initial(circuit);
        let newton = Newton::new(network.pattern(), options)?;
        let x = network.initial_guess(circuit, &op);
        let x_old = vec![0.0; x.len()];
        let target = op.clone();
        let monotone = circuit.branches.iter().all(|b| MONOTONE_KINDS.contains(&b.law.kind()));
        let explicit_flow = circuit.branches.iter().all(|b| EXPLICIT_FLOW_KINDS.contains(&b.law.kind()));
        let x_try = vec![0.0; x.len()];
        Ok(CircuitSolver {
            circuit,
            network,
            op,
            newton,
            x,
            x_old,
            good: None,
            target,
            nodal: None,
            gradient: None,
            monotone,
            explicit_flow,
            x_try,
            method: Method::Newton,
        })
    }

    /// The Newton options (a time integrator loosens or tightens the tolerance).
    pub fn newton_options_mut(&mut self) -> &mut NewtonOptions {
        self.newton.options_mut()
    }

    /// Effort of the Newton workspace since this solver was built (all solves, continuation
    /// steps and failed attempts included).
    pub fn counters(&self) -> crate::solver::NewtonCounters {
        self.newton.counters()
    }

    /// Forget the warm start (next solve starts from the initial guess).
    pub fn reset(&mut self) {
        self.x = self.network.initial_guess(self.circuit, &self.op);
    }

    /// The warm start of the next solve (scaled unknowns), for a time integrator's
    /// predictor.
    pub fn unknowns_mut(&mut self) -> &mut [f64] {
        &mut self.x
    }

    /// The numbering, the operating point and the unknowns at once (a table lookup reads the
    /// first two and writes the third).
    pub fn parts_mut(&mut self) -> (&Network, &OperatingPoint, &mut [f64]) {
        (&self.network, &self.op, &mut self.x)
    }

    /// The current iterate (scaled unknowns), for benchmarks and tests.
    pub fn unknowns(&self) -> &[f64] {
        &self.x
    }

    /// Solve the current operating point, warm-started from the last solution.
    ///
    /// Plain Newton from the warm start first: the hot path of a time integrator, where the
    /// last solution is close. If that fails and an earlier solve of this solver converged,
    /// the solve restarts from that solution, first with a short pseudo-transient
    /// continuation (below, starting at 0.1 (L/s)/bar, at most 40 pseudo steps), then with a
    /// continuation in the inputs (the operating point moved from that solve's to this one in
    /// 2-16 pieces). Both follow the solution branch from the last solution, which a time
    /// integrator wants. If those fail too (or on a cold start with closed check valves,
    /// whose linearisation sends pressures to infinity), the solve falls back to
    /// pseudo-transient continuation from the initial guess: every free node is given a capacitance `c`, so a
    /// pressure can move only by `flow / c` per pseudo step; `c` is divided by 4 after each
    /// converged step until it is negligible, then a last plain Newton solve polishes the
    /// steady solution. On failure the warm start is reset so the next call starts clean.
    pub fn solve_in_place(&mut self) -> Result<SolveStats, SolveError> {
        let r = self.solve_inner();
        match (&r, &mut self.good) {
            (Ok(_), Some((x, op))) => {
                x.copy_from_slice(&self.x);
                op.clone_from(&self.op);
            }
            (Ok(_), None) => self.good = Some((self.x.clone(), self.op.clone())),
            (Err(_), _) => {}
        }
        r
    }

    /// Which method produced the last solution.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Whether the gradient method applies to this circuit (every law of a monotone kind).
    pub fn is_monotone(&self) -> bool {
        self.monotone
    }

    fn solve_inner(&mut self) -> Result<SolveStats, SolveError> {
        if self.monotone && (self.good.is_none() || self.network.pressure_unknowns() >= GRADIENT_MIN_NODES) {
            self.x_try.copy_from_slice(&self.x);
            if self.explicit_flow {
                match self.nodal_solve_from_x() {
                    Ok(stats) => {
                        self.method = Method::Nodal;
                        return Ok(stats);
                    }
                    Err(e) => {
                        if std::env::var_os("HYDRONET_DEBUG_SOLVER").is_some() {
                            eprintln!("nodal method failed: {e}");
                        }
                        self.x.copy_from_slice(&self.x_try);
                    }
                }
            }
            match self.gradient_solve() {
                Ok(stats) => {
                    self.method = Method::Gradient;
                    return Ok(stats);
                }
                Err(e) => {
                    if std::env::var_os("HYDRONET_DEBUG_SOLVER").is_some() {
                        eprintln!("gradient method failed: {e}");
                    }
                }
            }
            self.x.copy_from_slice(&self.x_try);
            if self.good.is_none() && !self.explicit_flow {
                if let Ok(stats) = self.nodal_solve() {
                    self.method = Method::Nodal;
                    return Ok(stats);
                }
                self.x.copy_from_slice(&self.x_try);
            }
        }
        self.method = Method::Newton;
        let mut sys = NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
        let first = self.newton.solve(&mut sys, &mut self.x);
        let err = match first {
            Ok(stats) => return Ok(stats),
            Err(e) => e,
        };
        if let Some(stats) = at_rounding_floor(&err) {
            return Ok(stats);
        }
        if self.good.is_none() && !self.monotone {
            if let Ok(stats) = self.nodal_solve() {
                self.method = Method::Nodal;
                return Ok(stats);
            }
        }
        // from the last converged solution, first a pseudo-transient continuation (nodes
        // given a small capacitance, so the iteration follows a damped path to the new
        // solution), then a continuation in the inputs
        if let Some((x_good, _)) = &self.good {
            self.x.copy_from_slice(x_good);
            if let Ok(stats) = self.continuation_from(WARM_PSEUDO) {
                return Ok(stats);
            }
        }
        if let Ok(stats) = self.input_continuation() {
            return Ok(stats);
        }
        if matches!(err, SolveError::NonFinite { .. }) {
            self.reset();
            return Err(err);
        }
        match self.continuation() {
            Ok(stats) => Ok(stats),
            Err(_) => {
                self.reset();
                Err(err)
            }
        }
    }

    /// Continuation in the inputs from the last converged solve: the operating point moves
    /// from that solve's to the requested one in 2, 4, 8 or 16 equal pieces, each a warm
    /// Newton solve from the one before (a time step that crosses a check valve's opening
    /// in one jump can leave plain Newton cycling; halves of the jump do not).
    fn input_continuation(&mut self) -> Result<SolveStats, SolveError> {
        let Some((x_good, op_good)) = self.good.take() else {
            return Err(SolveError::Singular { unknown: String::new() });
        };
        self.target.clone_from(&self.op);
        let mut total = SolveStats::default();
        let mut result = Err(SolveError::Singular { unknown: String::new() });
        'pieces: for pieces in [2usize, 4, 8, 16] {
            self.x.copy_from_slice(&x_good);
            for k in 1..=pieces {
                if k == pieces {
                    self.op.clone_from(&self.target);
                } else {
                    self.op.lerp_from(&op_good, &self.target, k as f64 / pieces as f64);
                }
                let mut sys =
                    NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
                match self.newton.solve(&mut sys, &mut self.x).or_else(|e| at_rounding_floor(&e).ok_or(e)) {
                    Ok(st) => total.then(&st),
                    Err(e) => {
                        result = Err(e);
                        continue 'pieces;
                    }
                }
            }
            result = Ok(total);
            break;
        }
        self.op.clone_from(&self.target);
        if result.is_err() {
            self.x.copy_from_slice(&x_good);
        }
        self.good = Some((x_good, op_good));
        result
    }

    /// The gradient method ([`crate::solver::GradientMethod`]: Newton on pressures and flows
    /// with the flows eliminated, one sparse Cholesky factorisation of the node matrix per
    /// iteration, relative convergence criteria) from the current `x`; on a network of at
    /// most [`POLISH_MAX_UNKNOWNS`] unknowns the full Newton iteration then polishes to the
    /// absolute tolerance (one step), which keeps small circuits' solutions those of every
    /// other path.
    fn gradient_solve(&mut self) -> Result<SolveStats, SolveError> {
        let view = NodalView { circuit: self.circuit, network: &self.network, op: &self.op };
        if self.gradient.is_none() {
            self.gradient = Some(GradientMethod::new(&view)?);
        }
        let np = self.network.pressure_unknowns();
        let (p, q) = self.x.split_at_mut(np);
        let small = self.network.len() <= POLISH_MAX_UNKNOWNS;
        let options =
            GradientOptions { flow_tolerance: if small { 1e-13 } else { 1e-10 }, ..GradientOptions::default() };
        let gradient = self.gradient.as_mut().expect("built above");
        let st = gradient.solve(&view, p, q, &options)?;
        let mut stats = SolveStats {
            iterations: st.iterations,
            evaluations: st.evaluations,
            factorizations: st.iterations,
            residual: st.residual,
            ..SolveStats::default()
        };
        if small {
            // polish to the network's absolute tolerance: first by up to two more gradient
            // steps (each a Newton step of the full system, on the node Cholesky), checked on
            // the full residual; only if that does not get there, by the full Newton
            // iteration (its sparse LU analysed on first use)
            let tol = self.newton.options().residual_tol;
            let mut sys = NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
            for extra in 0..=2 {
                sys.eval(&self.x, &mut self.x_old, None);
                stats.evaluations += 1;
                let r = self.x_old.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                // below the tolerance, or within what rounding leaves: a stiff pipe between
                // two 50 bar nodes resolves its flow only to `g' 1e-14` bar, and the full
                // Newton iteration cannot do better (it would fail after 50 LU steps and keep
                // this solution)
                if (r <= tol && r.is_finite()) || within_rounding(&view, &self.x[..np], &self.x[np..], &self.x_old, tol)
                {
                    stats.residual = r;
                    return Ok(stats);
                }
                if extra == 2 {
                    break;
                }
                let (p, q) = self.x.split_at_mut(np);
                let one = GradientOptions {
                    flow_tolerance: 0.0,
                    pressure_tolerance: 0.0,
                    max_iterations: 1,
                    ..GradientOptions::default()
                };
                // "iterations exhausted" after its one step is the expected outcome
                let more = gradient.solve(&view, p, q, &one);
                let done = match &more {
                    Ok(s) => s.iterations,
                    Err(SolveError::NotConverged { iterations, .. }) => *iterations,
                    Err(_) => 0,
                };
                stats.iterations += done;
                stats.factorizations += done;
                if done == 0 {
                    break;
                }
            }
            self.x_old.copy_from_slice(&self.x);
            let mut sys = NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
            match self.newton.solve(&mut sys, &mut self.x) {
                Ok(polish) => stats.then(&polish),
                Err(e) => match at_rounding_floor(&e) {
                    Some(polish) => stats.then(&polish),
                    // converged by the relative criteria: keep the gradient solution
                    None => self.x.copy_from_slice(&self.x_old),
                },
            }
        }
        Ok(stats)
    }

    /// The nodal method ([`crate::solver::NodalNewton`]: Newton on the node pressures with
    /// the branch flows eliminated exactly, a line search on the network's convex content)
    /// from the last converged solution or the initial guess, then the plain Newton solve to
    /// polish (one or two steps).
    fn nodal_solve(&mut self) -> Result<SolveStats, SolveError> {
        match &self.good {
            Some((x, _)) => self.x.copy_from_slice(x),
            None => self.x = self.network.initial_guess(self.circuit, &self.op),
        }
        self.nodal_solve_from_x()
    }

    /// The nodal method from the current `x`, polished by the full Newton iteration on a
    /// network of at most [`POLISH_MAX_UNKNOWNS`] unknowns (larger ones keep the nodal
    /// solution: balances within 1e-10 L/s or at their rounding floor, every law exact).
    fn nodal_solve_from_x(&mut self) -> Result<SolveStats, SolveError> {
        let view = NodalView { circuit: self.circuit, network: &self.network, op: &self.op };
        if self.nodal.is_none() {
            self.nodal = Some(NodalNewton::new(&view)?);
        }
        let np = self.network.pressure_unknowns();
        let (p, q) = self.x.split_at_mut(np);
        let nodal = self.nodal.as_mut().expect("built above");
        // small networks to 1e-13 L/s (the rounding floor stops it where that is out of
        // reach), so that the polish below starts inside its own tolerance
        let small = self.network.len() <= POLISH_MAX_UNKNOWNS;
        let opts = NodalOptions { tolerance: if small { 1e-13 } else { 1e-10 }, ..NodalOptions::default() };
        let st = nodal.solve(&view, p, q, &opts)?;
        let mut stats = SolveStats {
            iterations: st.iterations,
            evaluations: st.evaluations,
            factorizations: st.iterations,
            residual: st.residual,
            ..SolveStats::default()
        };
        if !small {
            return Ok(stats);
        }
        let mut sys = NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
        let polish = match self.newton.solve(&mut sys, &mut self.x) {
            Ok(st) => st,
            Err(e) => match at_rounding_floor(&e) {
                Some(st) => st,
                None if st.at_rounding_floor => {
                    // the nodal solution is as exact as rounding allows: keep it
                    let (p, q) = self.x.split_at_mut(np);
                    let view = NodalView { circuit: self.circuit, network: &self.network, op: &self.op };
                    self.nodal.as_mut().expect("built above").solve(&view, p, q, &opts)?;
                    SolveStats { residual: st.residual, ..SolveStats::default() }
                }
                None => return Err(e),
            },
        };
        stats.then(&polish);
        Ok(stats)
    }

    /// Pseudo-transient continuation from the initial guess (see [`Self::solve_in_place`]).
    fn continuation(&mut self) -> Result<SolveStats, SolveError> {
        self.reset();
        self.continuation_from(Pseudo { cap0: 1.0, cap_end: 1e-9, steps: 200, iterations: None })
    }

    /// Pseudo-transient continuation from the current `x` on the schedule `p`.
    fn continuation_from(&mut self, p: Pseudo) -> Result<SolveStats, SolveError> {
        // pseudo steps only need to follow the path; the last plain solve is exact
        let exact = self.newton.options().clone();
        self.newton.options_mut().residual_tol = 1e-6;
        if let Some(n) = p.iterations {
            self.newton.options_mut().max_iterations = n.min(exact.max_iterations);
        }
        let result = self.continuation_steps(p);
        *self.newton.options_mut() = exact;
        let mut stats = result?;
        let mut sys = NetworkSystem { circuit: self.circuit, network: &self.network, op: &self.op, pseudo: None };
        let st = match self.newton.solve(&mut sys, &mut self.x) {
            Ok(st) => st,
            Err(e) => at_rounding_floor(&e).ok_or(e)?,
        };
        stats.then(&st);
        Ok(stats)
    }

    fn continuation_steps(&mut self, p: Pseudo) -> Result<SolveStats, SolveError> {
        // the workspace is taken out for the loop (no allocation) and put back after
        let mut x_old = std::mem::take(&mut self.x_old);
        x_old.copy_from_slice(&self.x);
        let r = self.continuation_loop(p, &mut x_old);
        self.x_old = x_old;
        r
    }

    fn continuation_loop(&mut self, p: Pseudo, x_old: &mut [f64]) -> Result<SolveStats, SolveError> {
        let mut total = SolveStats::default();
        let mut cap = p.cap0; // (L/s)/bar: a 1 L/s imbalance moves a node by `1/cap` bar per step
        for _ in 0..p.steps {
            let mut sys = NetworkSystem {
                circuit: self.circuit,
                network: &self.network,
                op: &self.op,
                pseudo: Some((cap, &*x_old)),
            };
            match self.newton.solve(&mut sys, &mut self.x) {
                Ok(st) => {
                    let (residual, step) = (total.residual, total.step);
                    total.then(&st);
                    // a pseudo step's residual is not the plain problem's: keep the last plain one
                    (total.residual, total.step) = (residual, step);
                    x_old.copy_from_slice(&self.x);
                    cap *= if st.iterations <= 4 { 0.1 } else { 0.5 };
                }
                Err(SolveError::NonFinite { what, place }) => return Err(SolveError::NonFinite { what, place }),
                Err(_) => {
                    // step too long: go back and take a shorter pseudo step
                    self.x.copy_from_slice(&x_old);
                    cap *= 8.0;
                    if cap > 1e12 {
                        break;
                    }
                    continue;
                }
            }
            if cap < p.cap_end {
                return Ok(total);
            }
        }
        Ok(total)
    }

    /// Solve and collect the solution. A converged solution with a pressure above
    /// [`MAX_PLAUSIBLE_PRESSURE`] is refused ([`SolveError::Implausible`], naming the node);
    /// [`Solution::implausible_pressure`] also finds pressures below 0 absolute, for the caller
    /// to warn about.
    pub fn solve(&mut self) -> Result<Solution, SolveError> {
        let stats = self.solve_in_place()?;
        let mut s = self.solution();
        s.stats = stats;
        if let Some((n, p)) = s.implausible_pressure() {
            if p > MAX_PLAUSIBLE_PRESSURE {
                return Err(SolveError::Implausible {
                    node: self.circuit.nodes[n].name.clone(),
                    pressure_bar: p / 1e5,
                });
            }
        }
        Ok(s)
    }

    /// The solution at the current iterate.
    pub fn solution(&self) -> Solution {
        let c = self.circuit;
        let np = self.network.pressure_unknowns();
        let pressure: Vec<f64> = (0..c.nodes.len()).map(|n| self.network.pressure(n, &self.x, &self.op)).collect();
        let flow: Vec<f64> = (0..c.branches.len()).map(|b| self.x[np + b] * Q_REF).collect();
        let mut node_inflow = vec![0.0; c.nodes.len()];
        for (b, br) in c.branches.iter().enumerate() {
            node_inflow[br.from] -= flow[b];
            node_inflow[br.to] += flow[b];
        }
        for (i, cy) in c.cylinders.iter().enumerate() {
            node_inflow[cy.piston] += cy.piston_area * self.op.cylinder_velocity[i];
            node_inflow[cy.rod] -= cy.ring_area * self.op.cylinder_velocity[i];
        }
        // a demand leaves its node (a reference node too: a junction held at the cavitation
        // floor receives what the network delivers less its demand)
        for (n, node) in c.nodes.iter().enumerate() {
            node_inflow[n] -= node.demand;
        }
        let cylinder_force = c
            .cylinders
            .iter()
            .map(|cy| cy.piston_area * pressure[cy.piston] - cy.ring_area * pressure[cy.rod])
            .collect();
        Solution { pressure, flow, node_inflow, cylinder_force, stats: SolveStats::default() }
    }
}
