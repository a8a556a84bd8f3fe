//! The nodal (Schur) method for networks of monotone branches: Newton on the node potentials
//! alone, globalised by a line search on a convex function, so it converges from any start.
//!
//! # the problem
//!
//! A [`NodalSystem`] has free nodes with unknown potentials `p` and branches between two ends,
//! each end a free node or a fixed potential. Branch `b` carries a flow `q_b` from its first
//! end to its second that satisfies its law `r_b(q_b, u_b) = 0`, `u_b = p_from - p_to`. The
//! node equations are the balances `B_n(p) = sum_{b into n} q_b - sum_{b out of n} q_b + s_n = 0`
//! with fixed injections `s_n`.
//!
//! When every law is monotone (`dr/dq > 0`, `dr/du <= 0`: more drop, more flow), the law
//! defines the flow as a nondecreasing function of the drop, `q_b = g_b(u_b)`, and the
//! balances are the negative gradient of the convex function
//! ```text
//! F(p) = sum_b G_b(u_b) - s . p,          G_b' = g_b,
//! ```
//! whose Hessian is the weighted node Laplacian `H = A diag(g') A^T`, symmetric positive
//! definite when every free node reaches a fixed potential through branches with `g' > 0`
//! (the monotone-resistor theorem: one solution). A pump (`dr/du = 0`) has `g' = 0`: a
//! constant injection.
//!
//! # the method
//!
//! This is the idea of EPANET's gradient method (Todini and Pilati 1988: eliminate the branch
//! flows, solve an SPD node system), with the branch flows eliminated *exactly* rather than
//! linearised:
//!
//! 1. for every branch, `q_b = g_b(u_b)` by a safeguarded scalar Newton iteration on its own
//!    law (bracketed, bisecting when Newton leaves the bracket), warm-started from the last
//!    flow, and `g_b' = -(dr/du)/(dr/dq)` at that root;
//! 2. the Newton step of `F`: `H d = B(p)`, factorised by [`SparseLu`] on the node pattern
//!    (symbolic analysis once);
//! 3. a line search on `F` along `d` that needs only the balances: with
//!    `phi(t) = F(p + t d)`, `phi'(t) = -B(p + t d) . d` is nondecreasing (`F` convex) and
//!    `phi'(0) = -d^T H d < 0`. The full step is taken when `phi'(1) <= 0` (then `F` fell all
//!    the way); otherwise the minimum along `d` lies in `(0, 1)` and regula falsi (Illinois)
//!    on `phi'` finds a `t` on its descending side with `|phi'(t)| <= |phi'(0)| / 2`.
//!
//! Every accepted step lowers the strictly convex `F`, so the iteration cannot cycle, which is
//! what a Newton iteration on pressures and flows together does at a check valve: across the
//! kink between the seated leakage and the crack plateau its linearisation sends the flow to
//! thousands of litres per minute and back. A closed check valve here is only a tiny `g'`.
//! Near the root the steps are Newton steps, so convergence is quadratic.
//!
//! It stops when `||B||_inf <= tolerance`; the caller polishes with its full Newton
//! iteration (one or two steps from there). Laws that are not monotone are not refused: the
//! scalar solve still finds a flow where the law has one, and a failure is reported, for the
//! caller to fall back on another method.

use super::cholesky::SparseCholesky;
use super::{Pattern, SolveError};

/// One end of a branch in a [`NodalSystem`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// A free node (index among the free nodes).
    Free(usize),
    /// A node of fixed potential (the value in the system's scaled units).
    Fixed(f64),
}

impl End {
    /// The end's potential: a free node's entry of `p`, or the fixed value.
    #[inline]
    pub fn potential(self, p: &[f64]) -> f64 {
        match self {
            End::Free(i) => p[i],
            End::Fixed(v) => v,
        }
    }
}

/// A network of free nodes and branches with implicit laws, in scaled units (the hydraulic
/// network: bar and L/s), for [`NodalNewton`].
pub trait NodalSystem {
    /// Number of free nodes.
    fn nodes(&self) -> usize;
    /// Number of branches.
    fn branches(&self) -> usize;
    /// The two ends of branch `b` (flow positive from the first to the second). The free ends
    /// must not change between calls; fixed potentials may (an operating point).
    fn ends(&self, b: usize) -> (End, End);
    /// Fixed flows injected into the free nodes, written to `s` (one per free node).
    fn injections(&self, s: &mut [f64]);
    /// Branch `b`'s law at flow `q` and drop `u`: `(r, dr/dq, dr/du)`.
    fn law(&self, b: usize, q: f64, u: f64) -> (f64, f64, f64);
    /// [`NodalSystem::law`], and for a law whose drop is an explicit function of its flow
    /// (a pipe or hose in pressure form) that drop `u_s(q)` with the conductance
    /// `1 / u_s'(q)` there, from the same evaluation (the gradient method's linearisation at
    /// the law's own drop costs no second evaluation); default: `None` for the drop.
    fn law_and_own_drop(&self, b: usize, q: f64, u: f64) -> ((f64, f64, f64), Option<(f64, f64)>) {
        (self.law(b, q, u), None)
    }
    /// Name of free node `n` (for errors).
    fn node_name(&self, n: usize) -> String;
    /// Name of branch `b` (for errors).
    fn branch_name(&self, b: usize) -> String;
}

/// Options of [`NodalNewton::solve`].
#[derive(Clone, Debug)]
pub struct NodalOptions {
    /// Converged when every balance is at most this; default `1e-10`.
    pub tolerance: f64,
    /// Most Newton steps; default 200.
    pub max_iterations: usize,
    /// Most balance evaluations in one line search; default 40.
    pub max_line_search: usize,
}

impl Default for NodalOptions {
    fn default() -> Self {
        NodalOptions { tolerance: 1e-10, max_iterations: 200, max_line_search: 40 }
    }
}

/// What a [`NodalNewton::solve`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NodalStats {
    /// Newton steps (factorisations).
    pub iterations: usize,
    /// Balance evaluations (each one scalar solve per branch).
    pub evaluations: usize,
    /// Largest balance at the end.
    pub residual: f64,
    /// Whether the solve ended at the rounding floor (every balance within what rounding of
    /// its node's pressures and flows resolves: [`NodalNewton::solve`]) rather than below the
    /// tolerance.
    pub at_rounding_floor: bool,
}

/// Workspace of the nodal method for one network topology: the node pattern and its LU
/// (symbolic analysis once), and every vector of the iteration.
pub struct NodalNewton {
    np: usize,
    /// Per branch: the slots of (from,from), (to,to) and the lower off-diagonal entry in the
    /// node matrix's lower triangle (`usize::MAX` where an end is fixed).
    slots: Vec<[usize; 3]>,
    /// Slot of each node's diagonal.
    diag: Vec<usize>,
    chol: SparseCholesky,
    h: Vec<f64>,
    balance: Vec<f64>,
    trial_balance: Vec<f64>,
    d: Vec<f64>,
    p_trial: Vec<f64>,
    q_trial: Vec<f64>,
    g: Vec<f64>,
    g_trial: Vec<f64>,
}

const NONE: usize = usize::MAX;

/// Ulps of the drops and flows a balance sums that rounding may leave in it.
const ROUNDING_FLOOR: f64 = 64.0;

/// A flow of this size (scaled units) is the start of a bracket search from zero.
const FLOW_PROBE: f64 = 1e-3;
/// Largest flow a bracket search tries (scaled units).
const FLOW_LIMIT: f64 = 1e12;

impl NodalNewton {
    /// The workspace for `sys`'s topology (its free ends).
    pub fn new<S: NodalSystem + ?Sized>(sys: &S) -> Result<NodalNewton, SolveError> {
        let np = sys.nodes();
        let nb = sys.branches();
        let mut entries = Vec::with_capacity(np + 4 * nb);
        entries.extend((0..np).map(|k| (k, k)));
        let mut want = Vec::with_capacity(nb);
        for b in 0..nb {
            let (f, t) = sys.ends(b);
            let mut w = [NONE; 3];
            if let End::Free(i) = f {
                w[0] = entries.len();
                entries.push((i, i));
            }
            if let End::Free(j) = t {
                w[1] = entries.len();
                entries.push((j, j));
            }
            if let (End::Free(i), End::Free(j)) = (f, t) {
                if i != j {
                    w[2] = entries.len();
                    entries.push((i.max(j), i.min(j)));
                } else {
                    // a loop on one node carries no potential difference
                    w = [NONE; 3];
                }
            }
            want.push(w);
        }
        let (pattern, slot) = Pattern::from_entries(np, &entries);
        let slots = want.into_iter().map(|w| w.map(|e| if e == NONE { NONE } else { slot[e] })).collect();
        let diag = (0..np).map(|k| slot[k]).collect();
        let chol = SparseCholesky::new(&pattern)?;
        Ok(NodalNewton {
            np,
            slots,
            diag,
            chol,
            h: vec![0.0; pattern.nnz()],
            balance: vec![0.0; np],
            trial_balance: vec![0.0; np],
            d: vec![0.0; np],
            p_trial: vec![0.0; np],
            q_trial: vec![0.0; nb],
            g: vec![0.0; nb],
            g_trial: vec![0.0; nb],
        })
    }

    /// Solve for the free potentials `p` (warm start on entry) and the branch flows `q`
    /// (warm start of the scalar solves on entry; the flows of the final `p` on exit).
    pub fn solve<S: NodalSystem + ?Sized>(
        &mut self,
        sys: &S,
        p: &mut [f64],
        q: &mut [f64],
        options: &NodalOptions,
    ) -> Result<NodalStats, SolveError> {
        assert_eq!(p.len(), self.np);
        assert_eq!(q.len(), self.slots.len());
        let mut stats = NodalStats::default();
        evaluate(sys, p, q, &mut self.g, &mut self.balance)?;
        stats.evaluations += 1;
        loop {
            let res = self.balance.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            stats.residual = res;
            if res <= options.tolerance {
                return Ok(stats);
            }
            // the rounding floor: every balance within what rounding of its pressures and
            // flows can resolve
            if self.at_rounding_floor(sys, p, q) {
                stats.at_rounding_floor = true;
                return Ok(stats);
            }
            if stats.iterations >= options.max_iterations {
                let (worst, _) =
                    self.balance
                        .iter()
                        .enumerate()
                        .fold((0, 0.0), |(im, m), (i, &v)| if v.abs() > m { (i, v.abs()) } else { (im, m) });
                return Err(SolveError::NotConverged {
                    iterations: stats.iterations,
                    residual: res,
                    worst_equation: format!("flow balance at {}", sys.node_name(worst)),
                    step: f64::NAN,
                    worst_unknown: format!("pressure at {}", sys.node_name(worst)),
                });
            }
            stats.iterations += 1;
            // the node matrix H = A diag(g') A^T
            self.h.fill(0.0);
            for (s, &g) in self.slots.iter().zip(&self.g) {
                if s[0] != NONE {
                    self.h[s[0]] += g;
                }
                if s[1] != NONE {
                    self.h[s[1]] += g;
                }
                if s[2] != NONE {
                    self.h[s[2]] -= g;
                }
            }
            if let Some(n) = self.diag.iter().position(|&k| !(self.h[k] > 0.0)) {
                return Err(SolveError::Singular {
                    unknown: format!("pressure at {} (no conducting branch reaches it)", sys.node_name(n)),
                });
            }
            self.chol.factorize(&self.h)?;
            self.d.copy_from_slice(&self.balance);
            self.chol.solve_in_place(&mut self.d);
            if let Some(i) = self.d.iter().position(|v| !v.is_finite()) {
                return Err(SolveError::NonFinite {
                    what: "nodal Newton step",
                    place: format!("pressure at {}", sys.node_name(i)),
                });
            }
            let slope0 = -dot(&self.balance, &self.d);
            if !(slope0 < 0.0) {
                // H is positive definite for monotone laws: a non-descent step means it is not
                let (i, _) = self
                    .d
                    .iter()
                    .enumerate()
                    .fold((0, 0.0), |(im, m), (i, &v)| if v.abs() > m { (i, v.abs()) } else { (im, m) });
                return Err(SolveError::NotConverged {
                    iterations: stats.iterations,
                    residual: res,
                    worst_equation: "the nodal system (a branch law is not monotone)".into(),
                    step: f64::NAN,
                    worst_unknown: format!("pressure at {}", sys.node_name(i)),
                });
            }
            self.line_search(sys, p, q, slope0, options, &mut stats)?;
        }
    }

    /// Whether every balance is within `ROUNDING_FLOOR` ulp of what its branches carry:
    /// `|B_n| <= k eps sum_{b at n} (g'_b max(|p_from|, |p_to|) + |q_b|)`, the rounding of
    /// the drops and flows it sums (a stiff branch between two 100 bar nodes resolves its
    /// flow only to `g' 1e-14` bar).
    fn at_rounding_floor<S: NodalSystem + ?Sized>(&mut self, sys: &S, p: &[f64], q: &[f64]) -> bool {
        let floor = &mut self.trial_balance;
        floor.fill(0.0);
        for b in 0..q.len() {
            let (f, t) = sys.ends(b);
            let w = self.g[b] * f.potential(p).abs().max(t.potential(p).abs()) + q[b].abs();
            if let End::Free(i) = f {
                floor[i] += w;
            }
            if let End::Free(j) = t {
                floor[j] += w;
            }
        }
        self.balance.iter().zip(floor.iter()).all(|(r, fl)| r.abs() <= ROUNDING_FLOOR * f64::EPSILON * fl)
    }

    /// Move `p` (and `q`, `g`, `balance`) along `d` to a point where `F` is lower (module
    /// documentation).
    fn line_search<S: NodalSystem + ?Sized>(
        &mut self,
        sys: &S,
        p: &mut [f64],
        q: &mut [f64],
        slope0: f64,
        options: &NodalOptions,
        stats: &mut NodalStats,
    ) -> Result<(), SolveError> {
        // bracket [a, b] of t with phi'(a) < 0 < phi'(b); Illinois regula falsi on phi'
        let (mut a, mut fa) = (0.0f64, slope0);
        let (mut b, mut fb) = (1.0f64, f64::INFINITY);
        let mut side = 0i32;
        let mut t = 1.0f64;
        for k in 0..options.max_line_search {
            for i in 0..self.np {
                self.p_trial[i] = p[i] + t * self.d[i];
            }
            self.q_trial.copy_from_slice(q);
            let ok =
                evaluate(sys, &self.p_trial, &mut self.q_trial, &mut self.g_trial, &mut self.trial_balance).is_ok();
            stats.evaluations += 1;
            let slope = if ok { -dot(&self.trial_balance, &self.d) } else { f64::NAN };
            if ok && slope <= 0.0 && (k == 0 || slope.abs() <= 0.5 * slope0.abs()) {
                p.copy_from_slice(&self.p_trial);
                q.copy_from_slice(&self.q_trial);
                self.g.copy_from_slice(&self.g_trial);
                self.balance.copy_from_slice(&self.trial_balance);
                return Ok(());
            }
            if ok && slope <= 0.0 {
                (a, fa) = (t, slope);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (b, fb) = (t, if slope.is_finite() { slope } else { f64::INFINITY });
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            if b - a <= 1e-12 {
                break;
            }
            t = if fb.is_finite() {
                (a + (b - a) * (-fa) / (fb - fa)).clamp(a + 0.01 * (b - a), b - 0.01 * (b - a))
            } else {
                0.5 * (a + b)
            };
        }
        // the best point on the descending side
        if a > 0.0 {
            for i in 0..self.np {
                p[i] += a * self.d[i];
            }
            evaluate(sys, p, q, &mut self.g, &mut self.balance)?;
            stats.evaluations += 1;
            return Ok(());
        }
        let (i, _) = self
            .d
            .iter()
            .enumerate()
            .fold((0, 0.0), |(im, m), (i, &v)| if v.abs() > m { (i, v.abs()) } else { (im, m) });
        Err(SolveError::NotConverged {
            iterations: stats.iterations,
            residual: stats.residual,
            worst_equation: "the nodal line search (no decrease along the Newton step)".into(),
            step: self.d[i].abs(),
            worst_unknown: format!("pressure at {}", sys.node_name(i)),
        })
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Flows, conductances and balances at potentials `p` (`q` holds the warm starts).
fn evaluate<S: NodalSystem + ?Sized>(
    sys: &S,
    p: &[f64],
    q: &mut [f64],
    g: &mut [f64],
    balance: &mut [f64],
) -> Result<(), SolveError> {
    sys.injections(balance);
    for b in 0..q.len() {
        let (f, t) = sys.ends(b);
        let u = f.potential(p) - t.potential(p);
        let (qb, gb) = branch_flow(sys, b, u, q[b]).ok_or_else(|| SolveError::NonFinite {
            what: "branch flow (the law has no flow for this drop)",
            place: sys.branch_name(b),
        })?;
        q[b] = qb;
        g[b] = gb;
        if let End::Free(i) = f {
            balance[i] -= qb;
        }
        if let End::Free(j) = t {
            balance[j] += qb;
        }
    }
    Ok(())
}

/// The flow of branch `b` at drop `u` (its law's root in `q`, safeguarded Newton from `q0`)
/// and the conductance `dq/du` there. `None` when no finite root is found.
pub fn branch_flow<S: NodalSystem + ?Sized>(sys: &S, b: usize, u: f64, q0: f64) -> Option<(f64, f64)> {
    if !u.is_finite() {
        return None;
    }
    let q0 = if q0.is_finite() { q0 } else { 0.0 };
    let mut q = q0;
    let (mut r, mut rq, mut ru) = sys.law(b, q, u);
    // bracket: lo has r < 0, hi has r > 0 (r increases with q through its root)
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    let mut last_width = f64::INFINITY;
    for it in 0..200 {
        if !r.is_finite() {
            return None;
        }
        if r == 0.0 {
            break;
        }
        if r < 0.0 {
            lo = q;
        } else {
            hi = q;
        }
        let newton = if rq > 0.0 && rq.is_finite() { q - r / rq } else { f64::NAN };
        let width = hi - lo;
        let mut next = newton;
        // without a bracket on one side, Newton may not run further than the expansion would
        let reach = 4.0 * if lo.is_finite() { lo.abs() } else { hi.abs() }.max(FLOW_PROBE);
        let bounded = (lo.is_finite() && hi.is_finite())
            || (lo.is_finite() && next <= lo + reach)
            || (hi.is_finite() && next >= hi - reach);
        let inside = next.is_finite() && next > lo && next < hi && bounded;
        if !inside || (it % 4 == 3 && width > 0.5 * last_width) {
            next = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => 0.5 * (lo + hi),
                (true, false) => {
                    let s = (lo.abs()).max(FLOW_PROBE);
                    if newton.is_finite() && newton > lo {
                        newton.min(lo + 4.0 * s)
                    } else {
                        lo + 2.0 * s
                    }
                }
                (false, true) => {
                    let s = (hi.abs()).max(FLOW_PROBE);
                    if newton.is_finite() && newton < hi {
                        newton.max(hi - 4.0 * s)
                    } else {
                        hi - 2.0 * s
                    }
                }
                (false, false) => unreachable!(),
            };
        }
        if it % 4 == 3 {
            last_width = width;
        }
        if next.abs() > FLOW_LIMIT {
            return None;
        }
        let tiny = 1e-15 * (q.abs() + next.abs()) + 1e-300;
        let converged = (next - q).abs() <= tiny || (lo.is_finite() && hi.is_finite() && hi - lo <= 4.0 * tiny);
        q = next;
        (r, rq, ru) = sys.law(b, q, u);
        if converged {
            break;
        }
    }
    let g = if rq > 0.0 && rq.is_finite() { (-ru / rq).max(0.0) } else { 0.0 };
    g.is_finite().then_some((q, g))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fixed 10 - (a) - free 0 - (b) - free 1 - (c) - fixed 0, with a 1.0 injection into
    /// node 1; branch a linear (conductance 2), b a square-root law `q |q| = u` in pressure
    /// form (a flat-then-steep law like an orifice), c a check-valve-like law: conductance 1e-9
    /// in reverse, 1 forward.
    struct Chain;

    impl NodalSystem for Chain {
        fn nodes(&self) -> usize {
            2
        }
        fn branches(&self) -> usize {
            3
        }
        fn ends(&self, b: usize) -> (End, End) {
            [(End::Fixed(10.0), End::Free(0)), (End::Free(0), End::Free(1)), (End::Free(1), End::Fixed(0.0))][b]
        }
        fn injections(&self, s: &mut [f64]) {
            s.copy_from_slice(&[0.0, 1.0]);
        }
        fn law(&self, b: usize, q: f64, u: f64) -> (f64, f64, f64) {
            match b {
                0 => (q - 2.0 * u, 1.0, -2.0),
                1 => (q * q.abs() - u, 2.0 * q.abs() + 1e-12, -1.0),
                _ => {
                    let g = if u > 0.0 { 1.0 } else { 1e-9 };
                    (q - g * u, 1.0, -g)
                }
            }
        }
        fn node_name(&self, n: usize) -> String {
            format!("n{n}")
        }
        fn branch_name(&self, b: usize) -> String {
            format!("b{b}")
        }
    }

    #[test]
    fn a_chain_with_a_square_root_law_and_a_check_valve_matches_its_closed_form() {
        let mut w = NodalNewton::new(&Chain).unwrap();
        // from a start with the check valve blocking (node 1 below 0)
        let (mut p, mut q) = (vec![0.0, -5.0], vec![0.0; 3]);
        let st =
            w.solve(&Chain, &mut p, &mut q, &NodalOptions { tolerance: 1e-13, ..NodalOptions::default() }).unwrap();
        // closed form: q_a = 2 (10 - p0), q_b = q_a, q_c = q_b + 1 = p1, q_b^2 = p0 - p1
        let qa = 2.0 * (10.0 - p[0]);
        assert!((q[0] - qa).abs() < 1e-12 && (q[1] - qa).abs() < 1e-12, "{q:?}");
        assert!((q[2] - (qa + 1.0)).abs() < 1e-12 && (p[1] - q[2]).abs() < 1e-12, "{p:?} {q:?}");
        assert!((qa * qa - (p[0] - p[1])).abs() < 1e-11, "{p:?} {q:?}");
        assert!(st.iterations <= 12, "{st:?}");
    }
}
