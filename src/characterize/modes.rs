//! Stiffness (and damping) of a circuit's struts by vehicle mode: heave, roll, pitch, warp.
//!
//! **Owns:** the corners a circuit's cylinders sit at (from their names), the static
//! pressures each strut's two chambers see, the gas-spring stiffness matrix of the struts and
//! its value in each mode; the damping coefficient of a mode from a quasi-static sweep.
//! **Must not:** know a vehicle's geometry (track, installation ratio): the figures are at the
//! cylinders, per unit of cylinder compression.
//!
//! # Corners
//! A cylinder's corner is read from its name, from its first dotted segment or the whole name
//! (case-insensitive): `FL`, `FR`, `RL`, `RR` (front/rear, left/right), or `left`/`L`,
//! `right`/`R` (one axle). `RL.cylinder` sits at RL, `left.strut` on the left.
//!
//! # Stiffness matrix
//! With incompressible oil and the valves at rest (zero flow), every chamber is at the pressure
//! of the accumulator its valves lead to (the nearest one, [`nearest_accumulator`]). Compressing
//! cylinder `k` by `x_k` pushes `A_piston,k x_k` into the accumulator of its piston chamber and
//! draws `A_ring,k x_k` from the accumulator of its rod chamber, so accumulator `j` takes
//! `dV_j = sum_k G_jk x_k`, `G_jk = A_piston,k [piston_k -> j] - A_ring,k [rod_k -> j]`, and its
//! pressure rises by `D_j dV_j`, `D_j = n_j p_s,j / V_s,j` (polytropic about the static state).
//! The strut forces `F_i = A_piston,i p_piston,i - A_ring,i p_rod,i` (extension positive) then
//! change by `dF = K x` with the symmetric matrix
//! ```text
//! K = G^T D G          (N/m; K_ii: one strut compressed with the others held)
//! ```
//!
//! # Modes
//! A mode is a shape `phi` of cylinder compressions (+1 compresses, -1 extends):
//! ```text
//! heave  phi = +1 at every corner
//! roll   phi = +1 on the left, -1 on the right        (left side compresses)
//! pitch  phi = +1 at the front, -1 at the rear         (four corners only)
//! warp   phi = +1 at FL and RR, -1 at FR and RL        (four corners only)
//! ```
//! and its stiffness per strut is `k_mode = phi^T K phi / phi^T phi` (N/m): the force each
//! strut adds per metre of its own compression when all move in the mode. For an axle of
//! track `t` the roll stiffness is `(t/2)^2 phi^T K phi` in N m/rad of body roll (at the
//! cylinders). The damping coefficient of a mode at velocity `v` is the secant
//! `c_mode(v) = phi^T dF(v phi) / (v phi^T phi)` from a quasi-static solve with the cylinders at
//! `v phi` (`dF` the force change from rest).

use super::section_5_2::nearest_accumulator;
use crate::model::{Circuit, NodeKind};
use crate::network::CircuitSolver;

/// Where a cylinder sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Position {
    FrontLeft,
    FrontRight,
    RearLeft,
    RearRight,
    Left,
    Right,
}

impl Position {
    /// The position a cylinder's name gives (first dotted segment or whole name).
    pub fn of(name: &str) -> Option<Position> {
        let first = name.split('.').next().unwrap_or(name).to_ascii_lowercase();
        let whole = name.to_ascii_lowercase();
        for s in [first.as_str(), whole.as_str()] {
            let p = match s {
                "fl" => Position::FrontLeft,
                "fr" => Position::FrontRight,
                "rl" => Position::RearLeft,
                "rr" => Position::RearRight,
                "left" | "l" => Position::Left,
                "right" | "r" => Position::Right,
                _ => continue,
            };
            return Some(p);
        }
        None
    }
    /// +1 on the left, -1 on the right.
    pub fn side(self) -> f64 {
        match self {
            Position::FrontLeft | Position::RearLeft | Position::Left => 1.0,
            _ => -1.0,
        }
    }
    /// +1 at the front, -1 at the rear, 0 on a single axle.
    pub fn end(self) -> f64 {
        match self {
            Position::FrontLeft | Position::FrontRight => 1.0,
            Position::RearLeft | Position::RearRight => -1.0,
            _ => 0.0,
        }
    }
}

/// One strut at the static state.
#[derive(Clone, Debug, PartialEq)]
pub struct StrutStatic {
    pub cylinder: String,
    pub position: Option<Position>,
    /// Accumulator the piston chamber leads to, and its static pressure (Pa).
    pub piston_accumulator: Option<String>,
    pub piston_pressure: f64,
    /// Accumulator the rod chamber leads to (None: a boundary or tank), and its pressure (Pa).
    pub rod_accumulator: Option<String>,
    pub rod_pressure: f64,
    /// Static force `A_piston p_piston - A_ring p_rod`, N (extension positive).
    pub force: f64,
}

/// A mode's shape and its stiffness per strut.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeStiffness {
    pub name: &'static str,
    pub shape: Vec<f64>,
    /// `phi^T K phi / phi^T phi`, N/m.
    pub stiffness: f64,
}

/// The struts' static state, stiffness matrix and mode stiffnesses.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    pub struts: Vec<StrutStatic>,
    /// `K` (N/m), cylinders in circuit order.
    pub matrix: Vec<Vec<f64>>,
    pub modes: Vec<ModeStiffness>,
    /// Why no mode is reported (cylinders without a corner in their name), when so.
    pub note: Option<String>,
}

/// The static pressure a node sees: its own for a reference node, else its nearest
/// accumulator's (with its name).
fn chamber_pressure(c: &Circuit, node: usize) -> (Option<usize>, f64) {
    match &c.nodes[node].kind {
        NodeKind::Accumulator(a) => (Some(node), a.initial_pressure),
        NodeKind::Boundary { pressure } => (None, *pressure),
        NodeKind::Tank(t) => (None, t.pressure(t.initial_level, c.fluid.density)),
        _ => match nearest_accumulator(c, node) {
            Some(j) => match &c.nodes[j].kind {
                NodeKind::Accumulator(a) => (Some(j), a.initial_pressure),
                _ => (None, f64::NAN),
            },
            None => (None, f64::NAN),
        },
    }
}

/// The shapes of the modes a set of positions allows (all cylinders need a position).
pub fn mode_shapes(positions: &[Position]) -> Vec<(&'static str, Vec<f64>)> {
    let mut out = vec![("heave", vec![1.0; positions.len()])];
    let has = |f: &dyn Fn(Position) -> bool| positions.iter().any(|&p| f(p));
    if has(&|p| p.side() > 0.0) && has(&|p| p.side() < 0.0) {
        out.push(("roll", positions.iter().map(|p| p.side()).collect()));
    }
    if has(&|p| p.end() > 0.0) && has(&|p| p.end() < 0.0) && positions.iter().all(|p| p.end() != 0.0) {
        out.push(("pitch", positions.iter().map(|p| p.end()).collect()));
        out.push(("warp", positions.iter().map(|p| p.side() * p.end()).collect()));
    }
    out
}

/// The struts' static pressures, the stiffness matrix `K = G^T D G` and the mode stiffnesses.
pub fn modes(c: &Circuit) -> Modes {
    let n = c.cylinders.len();
    let accs: Vec<usize> =
        (0..c.nodes.len()).filter(|&i| matches!(c.nodes[i].kind, NodeKind::Accumulator(_))).collect();
    let mut g = vec![vec![0.0; n]; accs.len()];
    let mut struts = Vec::with_capacity(n);
    for (k, cy) in c.cylinders.iter().enumerate() {
        let (pa, pp) = chamber_pressure(c, cy.piston);
        let (ra, pr) = chamber_pressure(c, cy.rod);
        if let Some(j) = pa.and_then(|a| accs.iter().position(|&x| x == a)) {
            g[j][k] += cy.piston_area;
        }
        if let Some(j) = ra.and_then(|a| accs.iter().position(|&x| x == a)) {
            g[j][k] -= cy.ring_area;
        }
        struts.push(StrutStatic {
            cylinder: cy.name.clone(),
            position: Position::of(&cy.name),
            piston_accumulator: pa.map(|a| c.nodes[a].name.clone()),
            piston_pressure: pp,
            rod_accumulator: ra.map(|a| c.nodes[a].name.clone()),
            rod_pressure: pr,
            force: cy.piston_area * pp - cy.ring_area * pr,
        });
    }
    let d: Vec<f64> = accs
        .iter()
        .map(|&a| match &c.nodes[a].kind {
            NodeKind::Accumulator(acc) => acc.polytropic_exponent * acc.initial_pressure / acc.static_gas_volume(),
            _ => 0.0,
        })
        .collect();
    let mut matrix = vec![vec![0.0; n]; n];
    for (i, row) in matrix.iter_mut().enumerate() {
        for (k, cell) in row.iter_mut().enumerate() {
            *cell = (0..accs.len()).map(|j| g[j][i] * d[j] * g[j][k]).sum();
        }
    }
    let positions: Vec<Option<Position>> = struts.iter().map(|s| s.position).collect();
    let (modes, note) = if n == 0 {
        (Vec::new(), Some("no cylinders".to_string()))
    } else if positions.iter().all(Option::is_some) {
        let pos: Vec<Position> = positions.iter().map(|p| p.unwrap()).collect();
        let m = mode_shapes(&pos)
            .into_iter()
            .map(|(name, shape)| {
                let kphi: Vec<f64> =
                    matrix.iter().map(|row| row.iter().zip(&shape).map(|(a, b)| a * b).sum()).collect();
                let num: f64 = shape.iter().zip(&kphi).map(|(a, b)| a * b).sum();
                let den: f64 = shape.iter().map(|a| a * a).sum();
                ModeStiffness { name, shape, stiffness: num / den }
            })
            .collect();
        (m, None)
    } else {
        let missing: Vec<&str> = struts.iter().filter(|s| s.position.is_none()).map(|s| s.cylinder.as_str()).collect();
        (Vec::new(), Some(format!("no mode stiffness: cylinder(s) {} do not name a corner (name them FL, FR, RL, RR, left or right, e.g. `left.strut`)", missing.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", "))))
    };
    Modes { struts, matrix, modes, note }
}

/// Write `NAME_modes.csv`: one row per mode, its stiffness (kN/m, at the cylinders) and its
/// damping coefficient (kN s/m) at each velocity of `damping` (`(v, mode_damping(v))`, the
/// columns `damping at V m/s`). A mode missing from a velocity's list is written empty.
pub fn write_modes_csv(
    path: &std::path::Path,
    m: &Modes,
    damping: &[(f64, Vec<(&'static str, f64)>)],
) -> Result<(), String> {
    crate::output::write_atomically(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(crate::output::other)?;
        let mut head = vec!["mode".to_string(), "stiffness [kN/m]".to_string()];
        head.extend(damping.iter().map(|(v, _)| format!("damping at {v:.3} m/s [kN*s/m]")));
        w.write_record(&head).map_err(crate::output::other)?;
        for mode in &m.modes {
            let mut row = vec![mode.name.to_string(), format!("{:.6}", mode.stiffness / 1e3)];
            for (_, d) in damping {
                row.push(
                    d.iter().find(|(n, _)| *n == mode.name).map(|(_, k)| format!("{:.6}", k / 1e3)).unwrap_or_default(),
                );
            }
            w.write_record(&row).map_err(crate::output::other)?;
        }
        w.flush()?;
        Ok(())
    })
    .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// The damping coefficient of each mode at cylinder velocity `v` (m/s, the amplitude of the
/// shape): `phi^T (F(v phi) - F(0)) / (v phi^T phi)`, N s/m, from one quasi-static solve.
pub fn mode_damping(c: &Circuit, m: &Modes, v: f64) -> Result<Vec<(&'static str, f64)>, String> {
    let mut solver = CircuitSolver::new(c).map_err(|e| e.to_string())?;
    let base = solver.solve().map_err(|e| e.to_string())?.cylinder_force;
    let mut out = Vec::new();
    for mode in &m.modes {
        solver.reset();
        solver.op.cylinder_velocity = mode.shape.iter().map(|s| s * v).collect();
        let s = solver.solve().map_err(|e| format!("{} at {v} m/s: {e}", mode.name))?;
        let num: f64 = mode.shape.iter().zip(s.cylinder_force.iter().zip(&base)).map(|(p, (f, f0))| p * (f - f0)).sum();
        let den: f64 = mode.shape.iter().map(|a| a * a).sum();
        out.push((mode.name, num / (v * den)));
    }
    Ok(out)
}

impl std::fmt::Display for Modes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for s in &self.struts {
            let rod = match &s.rod_accumulator {
                Some(a) => format!("rod side {:.1} bar (`{a}`)", s.rod_pressure / 1e5),
                None => format!("rod side {:.1} bar", s.rod_pressure / 1e5),
            };
            writeln!(
                f,
                "    - {}: piston side {:.1} bar (`{}`), {rod}, static force {:.2} kN",
                s.cylinder,
                s.piston_pressure / 1e5,
                s.piston_accumulator.as_deref().unwrap_or("-"),
                s.force / 1e3
            )?;
        }
        for m in &self.modes {
            let shape: Vec<String> = m.shape.iter().map(|x| format!("{x:+}")).collect();
            writeln!(
                f,
                "    - {} stiffness {:.1} kN/m per strut (shape {})",
                m.name,
                m.stiffness / 1e3,
                shape.join(" ")
            )?;
        }
        if let Some(n) = &self.note {
            writeln!(f, "    - {n}")?;
        }
        Ok(())
    }
}

/// The accumulators of `c` (node ids) and `G`: `G[j][k]` the oil volume accumulator `j` takes
/// per metre of compression of cylinder `k` (see the module docs).
pub fn volume_matrix(c: &Circuit) -> (Vec<usize>, Vec<Vec<f64>>) {
    let accs: Vec<usize> =
        (0..c.nodes.len()).filter(|&i| matches!(c.nodes[i].kind, NodeKind::Accumulator(_))).collect();
    let mut g = vec![vec![0.0; c.cylinders.len()]; accs.len()];
    for (k, cy) in c.cylinders.iter().enumerate() {
        if let Some(j) = chamber_pressure(c, cy.piston).0.and_then(|a| accs.iter().position(|&x| x == a)) {
            g[j][k] += cy.piston_area;
        }
        if let Some(j) = chamber_pressure(c, cy.rod).0.and_then(|a| accs.iter().position(|&x| x == a)) {
            g[j][k] -= cy.ring_area;
        }
    }
    (accs, g)
}

/// Where an imposed motion goes beyond what the circuit holds, named with the part and the
/// time: a cylinder driven past its bump stops (displacement rate `static_rate + x / stroke`
/// outside -0.4 .. 0.6), an accumulator whose gas the strokes would push out entirely
/// (`V_s - sum_k G_jk x_k <= 0`, the oil being incompressible) or expand beyond its size.
/// `x(k, t)`: compression of cylinder `k` from the static position at time `t`, m.
pub fn stroke_warnings(c: &Circuit, times: &[f64], x: impl Fn(usize, f64) -> f64) -> Vec<String> {
    let (accs, g) = volume_matrix(c);
    let mut out = Vec::new();
    let n = c.cylinders.len();
    let mut bump: Vec<Option<(f64, f64, &str)>> = vec![None; n];
    let mut worst = vec![0.0f64; n];
    let mut empty: Vec<Option<f64>> = vec![None; accs.len()];
    let mut full: Vec<Option<f64>> = vec![None; accs.len()];
    for &t in times {
        let xs: Vec<f64> = (0..n).map(|k| x(k, t)).collect();
        for (k, cy) in c.cylinders.iter().enumerate() {
            let rate = cy.extra.static_rate + xs[k] / cy.stroke;
            let beyond = if rate > crate::model::BUMP_COMPRESSION {
                Some(((rate - crate::model::BUMP_COMPRESSION) * cy.stroke, "compression"))
            } else if rate < crate::model::BUMP_EXTENSION {
                Some(((crate::model::BUMP_EXTENSION - rate) * cy.stroke, "extension"))
            } else {
                None
            };
            if let Some((d, which)) = beyond {
                if bump[k].is_none() {
                    bump[k] = Some((t, d, which));
                }
                worst[k] = worst[k].max(d);
            }
        }
        for (j, &a) in accs.iter().enumerate() {
            let NodeKind::Accumulator(acc) = &c.nodes[a].kind else { continue };
            let v = acc.static_gas_volume() - (0..n).map(|k| g[j][k] * xs[k]).sum::<f64>();
            if v <= 0.0 && empty[j].is_none() {
                empty[j] = Some(t);
            }
            if v >= acc.gas_volume && full[j].is_none() {
                full[j] = Some(t);
            }
        }
    }
    for (k, b) in bump.iter().enumerate() {
        if let Some((t, _, which)) = b {
            out.push(format!("cylinder `{}` is driven past its {which} bump stop from t = {t:.4} s, up to {:.1} mm beyond it (no bump stop force unless `bump_stop_stiffness` is given)", c.cylinders[k].name, worst[k] * 1e3));
        }
    }
    for (j, &a) in accs.iter().enumerate() {
        if let Some(t) = empty[j] {
            out.push(format!("accumulator `{}`: the strokes push more oil into it than it has gas from t = {t:.4} s (the static gas volume is {:.3} L): the network cannot be solved beyond that", c.nodes[a].name, match &c.nodes[a].kind { NodeKind::Accumulator(acc) => acc.static_gas_volume() * 1e3, _ => 0.0 }));
        }
        if let Some(t) = full[j] {
            out.push(format!("accumulator `{}` is emptied of oil by the strokes from t = {t:.4} s (its gas expands to its full volume)", c.nodes[a].name));
        }
    }
    out
}
