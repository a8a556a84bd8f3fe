//! Newton's method with a backtracking line search, for a [`NonlinearSystem`] whose Jacobian
//! has a fixed sparsity pattern.
//!
//! # why this shape
//!
//! A time integrator solves the same network thousands of times per second, each time from a
//! warm start (the previous solution). [`Newton`] is the workspace for that: [`Newton::new`]
//! allocates every vector, and the first factorisation runs the symbolic analysis of the
//! pattern once ([`SparseLu::new`]; a solver whose solves all end in the node methods never
//! needs it); [`Newton::solve`] then only evaluates the system, factorises numerically and solves,
//! without allocating (see [`SparseLu`] for the one exception, faer's amortised growth of the
//! $LU$ factors' storage).
//!
//! # algorithm
//!
//! With $r(x)$ the residual, $J(x)$ its Jacobian and $\phi(x) = \frac12 \|r(x)\|_2^2$:
//!
//! 1. evaluate $r$ and $J$ at the warm start $x_0$. If $\|r(x_0)\|_\infty \le$
//!    `residual_tol`, return at once with zero iterations: one evaluation, no factorisation,
//!    which is the common case of a time integrator at steady state.
//! 2. factorise $J(x_k)$ and solve the Newton step $J(x_k)\, \delta = -r(x_k)$.
//! 3. backtracking line search: try $\lambda = 1, \frac12, \frac14, \dots$ (at most
//!    `max_backtracks` halvings) until the Armijo condition
//!    $\phi(x_k + \lambda \delta) \le (1 - 2\,\alpha\lambda)\, \phi(x_k)$ holds, with $\alpha$ =
//!    `armijo` (the Newton step's directional derivative of $\phi$ is $-2\phi$). A trial point
//!    whose residual is not finite counts as a failed trial: the step is halved. Each trial is
//!    evaluated together with its Jacobian, so an accepted trial needs no new evaluation.
//!
//!    When the accepted step decreases $\phi$ only weakly (to more than a quarter of its
//!    value), the Newton model is poor along $\delta$, typically because a few equations
//!    cycle across a kink of their law (the laminar zone of an orifice) while the others
//!    converge. The line search then keeps halving while $\phi$ still decreases and takes
//!    the best of these steps. Without this, Newton on a random orifice network of a few
//!    thousand branches can spend tens of iterations in such a cycle; with it, those
//!    iterations are replaced by one or two extra evaluations. Near the root $\phi$ decreases
//!    quadratically and this never triggers.
//! 4. $x_{k+1} = x_k + \lambda\delta$. The solve has converged when
//!    $\|r(x_{k+1})\|_\infty \le$ `residual_tol` and either the step was small,
//!    $\|\lambda\delta\|_\infty \le$ `step_tol` $\cdot (1 + \|x_{k+1}\|_\infty)$, or $x_k$ already
//!    met the residual test (then the step was a polishing correction computed at a converged
//!    point). So at most one Newton step is taken after the residual test first passes; it
//!    refines $x$ to the accuracy of the linear solve, which the residual test alone cannot
//!    see when the equations are much stiffer in some unknowns than in others.
//!
//! Two options guard the hot path of a time integrator. A Newton step longer than
//! [`NewtonOptions::max_step`] is shortened along its direction before the line search (the
//! linearisation across a valve's plateau can ask for 1e10 bar). And a point whose residual
//! is within [`NewtonOptions::rounding_floor_residual`] and whose Newton step is below the
//! rounding level of the unknowns (64 ulp of $\|x\|_\infty$) is accepted at once: a law that
//! carries the difference of two large pressures cannot get below ~1e-11 L/s, and without
//! this exit the line search spent up to 31 evaluations with the Jacobian on a step that
//! rounding cannot resolve. Both are off by default.
//!
//! A step taken from a point that already meets the residual test is also accepted when the
//! trial point still meets it, even without Armijo decrease ($\phi$ is then at rounding level
//! and need not decrease).
//!
//! # chord steps
//!
//! With [`NewtonOptions::reuse_factorization`], a solve whose workspace holds the factors of
//! an earlier successful solve starts with simplified Newton (chord) steps,
//! $\delta = -J_{\text{old}}^{-1} r(x_k)$, reusing those factors: each costs one residual
//! evaluation (without the Jacobian) and one triangular solve, no factorisation. A time
//! integrator's warm start differs from the last solution by one time step, so $J_{\text{old}}$
//! is close to $J(x_k)$ and the chord converges linearly at a small rate
//! $\rho \approx \|J_{\text{old}}^{-1}(J(x_k) - J_{\text{old}})\|$. The rules:
//!
//! - a chord step is taken in full (no line search) and accepted when its residual is finite
//!   and $\|r(x_k + \delta)\|_\infty \le \frac14 \|r(x_k)\|_\infty$ (or, from a point
//!   that already meets the residual test, when the trial still meets it);
//! - the solve has converged when $\|r\|_\infty \le$ `residual_tol` and either the
//!   previous iterate already met it or the error estimate of linear convergence,
//!   $\frac{\rho}{1-\rho}\|\delta\|_\infty$ with $\rho$ the observed contraction of
//!   $\|r\|_\infty$, is below `step_tol` $\cdot (1 + \|x\|_\infty)$;
//! - a rejected chord step is discarded; an accepted one with $\rho > \frac1{20}$ is kept.
//!   In both cases the solve continues with full Newton (above) from the last accepted
//!   point, which also leaves fresh factors for the next solve.
//!
//! So stale factors cost at most one wasted evaluation and solve, and the result meets the
//! same residual test. A failed solve leaves no factors to reuse;
//! [`Newton::forget_factorization`] drops them by hand, and [`Newton::factorizations`] says
//! how many factorisations the last solve did.
//!
//! # failure
//!
//! On error, `x` holds the last accepted iterate (the warm start if no step was accepted) and
//! the error says where (the names are the system's
//! [`equation_name`](NonlinearSystem::equation_name) and
//! [`unknown_name`](NonlinearSystem::unknown_name)):
//!
//! - [`SolveError::NotConverged`] after `max_iterations` steps, or as soon as the line search
//!   finds no acceptable step (no decrease of $\phi$ along the Newton direction within
//!   `max_backtracks` halvings: the iterates are stuck at a local minimum of $\phi$ that is
//!   not a root, so further iterations would be wasted). It quotes the equation with the
//!   largest $|r_i|$ at `x` and the unknown with the largest $|\delta_j|$ in the last Newton
//!   step computed (undamped), with their magnitudes.
//! - [`SolveError::Singular`] when the Jacobian is structurally or numerically singular,
//!   naming the unknown of the negligible pivot (see [`SparseLu`]).
//! - [`SolveError::NonFinite`] when the residual at the warm start is not finite
//!   (`what: "residual"`, the equation), when every trial point of a line search gives a
//!   non-finite residual (same), when a Jacobian entry is not finite (`what: "Jacobian"`, the
//!   equation and the unknown), or when the Newton step is not finite (`what: "Newton step"`,
//!   the unknown).
//! - a system whose `len()`, pattern or `x` does not match the pattern given to
//!   [`Newton::new`] is a caller bug; it is reported, without evaluating anything, as a
//!   [`SolveError::NotConverged`] with zero iterations, NaN magnitudes and the mismatch
//!   described in place of the names.
//!
//! # example
//!
//! ```
//! use hydronet::solver::{Newton, NewtonOptions, NonlinearSystem, Pattern};
//!
//! /// r(x) = x^3 - 8, one unknown.
//! struct Cube(Pattern);
//!
//! impl NonlinearSystem for Cube {
//!     fn len(&self) -> usize { 1 }
//!     fn pattern(&self) -> &Pattern { &self.0 }
//!     fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
//!         r[0] = x[0] * x[0] * x[0] - 8.0;
//!         if let Some(jac) = jac {
//!             jac[0] = 3.0 * x[0] * x[0];
//!         }
//!     }
//!     fn equation_name(&self, _: usize) -> String { "cube".into() }
//!     fn unknown_name(&self, _: usize) -> String { "x".into() }
//! }
//!
//! let (pattern, _) = Pattern::from_entries(1, &[(0, 0)]);
//! let mut newton = Newton::new(&pattern, NewtonOptions::default()).unwrap();
//! let mut sys = Cube(pattern);
//! let mut x = [1.0];
//! let stats = newton.solve(&mut sys, &mut x).unwrap();
//! assert!((x[0] - 2.0).abs() < 1e-12);
//!
//! // Warm start at the solution: no iteration, no factorisation.
//! assert_eq!(newton.solve(&mut sys, &mut x).unwrap().iterations, 0);
//! # let _ = stats;
//! ```

use super::sparse_lu::{LuFailure, SparseLu};
use super::{NonlinearSystem, Pattern, SolveError};

/// Tuning of [`Newton::solve`]. All norms are max-norms of the system's scaled quantities.
#[derive(Clone, Debug)]
pub struct NewtonOptions {
    /// Maximum number of Newton steps (factorisations); default 50.
    pub max_iterations: usize,
    /// Converged residual: $\|r\|_\infty \le$ `residual_tol`; default `1e-10`.
    pub residual_tol: f64,
    /// Converged step: $\|\lambda\delta\|_\infty \le$ `step_tol` $\cdot(1 + \|x\|_\infty)$;
    /// default `1e-10`.
    pub step_tol: f64,
    /// Maximum number of step halvings per line search; default 30.
    pub max_backtracks: usize,
    /// Armijo sufficient-decrease constant $\alpha$; default `1e-4`.
    pub armijo: f64,
    /// Simplified Newton (chord) steps at the start of a warm solve: reuse the $LU$ factors
    /// left by the previous solve of this workspace instead of factorising again, while they
    /// contract the residual strongly (module documentation, section *chord steps*);
    /// default `false`. Meant for a time integrator solving the same system at nearby
    /// points; a solve falls back to full Newton as soon as a chord step contracts poorly, so
    /// it is never less robust, only (when the factors are stale) one evaluation slower.
    pub reuse_factorization: bool,
    /// Rounding floor of the residual: a point whose residual is at most this (but above
    /// `residual_tol`) and whose Newton step is below the rounding level of the unknowns
    /// (64 ulp of $\|x\|_\infty$) is accepted as converged at once, instead of spending a
    /// full line search on a step that rounding cannot resolve (a law that carries the
    /// difference of two large pressures); default `0` (off).
    pub rounding_floor_residual: f64,
    /// Longest Newton step, max-norm of the scaled unknowns: a longer step is shortened
    /// along its direction before the line search (the converged result does not depend on
    /// it, only the path); default infinite.
    pub max_step: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            max_iterations: 50,
            residual_tol: 1e-10,
            step_tol: 1e-10,
            max_backtracks: 30,
            armijo: 1e-4,
            reuse_factorization: false,
            rounding_floor_residual: 0.0,
            max_step: f64::INFINITY,
        }
    }
}

/// What a successful [`Newton::solve`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Newton steps taken; 0 when the warm start was converged. Each is one numeric
    /// factorisation, except chord steps (with [`NewtonOptions::reuse_factorization`]), which
    /// reuse existing factors: [`Newton::factorizations`] counts the factorisations.
    pub iterations: usize,
    /// $\|r\|_\infty$ at the solution.
    pub residual: f64,
    /// $\|\lambda\delta\|_\infty$ of the last step taken; 0 with zero iterations.
    pub step: f64,
    /// Total step halvings over all line searches (evaluations beyond the first trial point
    /// of each line search).
    pub backtracks: usize,
    /// Residual evaluations (with or without the Jacobian) the solve made, and how many of
    /// them also evaluated the Jacobian.
    pub evaluations: usize,
    pub jacobian_evaluations: usize,
    /// Numeric factorisations (as [`Newton::factorizations`]).
    pub factorizations: usize,
}

impl SolveStats {
    /// Add the effort of a solve that followed this one (a fallback stage), taking its
    /// residual and last step as the result's.
    pub fn then(&mut self, later: &SolveStats) {
        self.iterations += later.iterations;
        self.backtracks += later.backtracks;
        self.evaluations += later.evaluations;
        self.jacobian_evaluations += later.jacobian_evaluations;
        self.factorizations += later.factorizations;
        self.residual = later.residual;
        self.step = later.step;
    }
}

/// A Newton workspace for one sparsity pattern: the sparse $LU$ (symbolic analysis done) and
/// every vector the iteration needs, so that [`Newton::solve`] does not allocate.
///
/// [`Newton::solve`] evaluates the residual and the Jacobian at the warm start and returns at
/// once (zero iterations, no factorisation) when $\|r\|_\infty \le$ `residual_tol`. Otherwise
/// it iterates: factorise $J$, solve the Newton step $\delta$, backtracking line search with
/// the Armijo condition on $\frac12 \|r\|_2^2$, until $\|r\|_\infty \le$ `residual_tol` and
/// either the step taken was small ($\le$ `step_tol` $\cdot (1 + \|x\|_\infty)$) or the
/// previous iterate already met the residual test. The documentation of the source module
/// (`src/solver/newton.rs`) gives the details.
#[derive(Debug)]
pub struct Newton {
    options: NewtonOptions,
    pattern: Pattern,
    /// The sparse $LU$, built (symbolic analysis) on the first factorisation: a solver whose
    /// solves all end in another method (the gradient or nodal method on the node system)
    /// never pays for the analysis of the full system.
    lu: Option<SparseLu>,
    /// The refactorisation setting for `lu` ([`Newton::set_refactorization`]; `None`: the
    /// LU's default).
    refactorization: Option<bool>,
    /// Residual at the current iterate.
    r: Vec<f64>,
    /// Residual at the trial point.
    r_trial: Vec<f64>,
    x_trial: Vec<f64>,
    /// Newton step, undamped.
    dx: Vec<f64>,
    /// Jacobian values at the current iterate.
    jac: Vec<f64>,
    /// Jacobian values at the trial point.
    jac_trial: Vec<f64>,
    /// Whether `lu` holds factors of a Jacobian from a solve of this workspace that chord
    /// steps may reuse.
    reusable: bool,
    /// Numeric factorisations in the last solve.
    factorizations: usize,
    /// Effort since the workspace was built, failed solves included.
    totals: NewtonCounters,
}

/// Cumulative effort of a [`Newton`] workspace over all its solves, failed ones included.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NewtonCounters {
    /// Calls of [`Newton::solve`].
    pub solves: usize,
    /// Calls that returned an error.
    pub failed_solves: usize,
    /// Newton and chord steps of the successful calls.
    pub iterations: usize,
    /// Residual evaluations, and how many of them also evaluated the Jacobian.
    pub evaluations: usize,
    pub jacobian_evaluations: usize,
    /// Numeric factorisations.
    pub factorizations: usize,
}

/// Rounding level of a Newton step, relative to `1 + ||x||` (64 ulp).
const ROUNDING_STEP: f64 = 64.0 * f64::EPSILON;

/// A chord step is accepted when it shrinks $\|r\|_\infty$ at least by this factor.
const CHORD_ACCEPT: f64 = 0.25;
/// After a chord step that shrinks $\|r\|_\infty$ by less than this factor (but is accepted),
/// the solve continues with full Newton, which refreshes the factors for the next solve.
const CHORD_REFRESH: f64 = 0.05;

/// A step that leaves `phi` above this fraction of its value makes weak progress: the line
/// search then looks for a better (shorter) step along the same direction.
const WEAK_DECREASE: f64 = 0.25;

/// Index and value of the largest magnitude in `v` (`(0, 0.0)` if empty). NaN is ignored.
fn max_abs(v: &[f64]) -> (usize, f64) {
    v.iter().enumerate().fold((0, 0.0), |(im, m), (i, &x)| if x.abs() > m { (i, x.abs()) } else { (im, m) })
}

fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// `0.5 * ||v||_2^2`.
fn half_sum_sq(v: &[f64]) -> f64 {
    0.5 * v.iter().map(|x| x * x).sum::<f64>()
}

/// Zeroes the Jacobian buffer, then evaluates the residual and the Jacobian at `x`.
fn eval_with_jacobian<S: NonlinearSystem + ?Sized>(sys: &mut S, x: &[f64], r: &mut [f64], jac: &mut [f64]) {
    jac.fill(0.0);
    sys.eval(x, r, Some(jac));
}

impl Newton {
    /// Allocates every workspace; the symbolic analysis of `pattern` ([`SparseLu::new`]) runs
    /// on the first factorisation.
    ///
    /// # errors
    /// none today (the analysis's errors come from the first [`Newton::solve`] that
    /// factorises); the `Result` is kept for callers.
    ///
    /// # panics
    /// - panics if `pattern` violates its invariants (see [`SparseLu::new`])
    #[track_caller]
    pub fn new(pattern: &Pattern, options: NewtonOptions) -> Result<Newton, SolveError> {
        let (n, nnz) = (pattern.n, pattern.nnz());
        Ok(Newton {
            options,
            pattern: pattern.clone(),
            lu: None,
            refactorization: None,
            r: vec![0.0; n],
            r_trial: vec![0.0; n],
            x_trial: vec![0.0; n],
            dx: vec![0.0; n],
            jac: vec![0.0; nnz],
            jac_trial: vec![0.0; nnz],
            reusable: false,
            factorizations: 0,
            totals: NewtonCounters::default(),
        })
    }

    /// Numeric factorisations done by the last [`Newton::solve`] (fewer than its iterations
    /// when chord steps reused older factors).
    #[inline]
    pub fn factorizations(&self) -> usize {
        self.factorizations
    }

    /// Effort since [`Newton::new`], over all solves.
    #[inline]
    pub fn counters(&self) -> NewtonCounters {
        self.totals
    }

    /// Forgets the factors kept for [`NewtonOptions::reuse_factorization`]: the next solve
    /// starts with full Newton. Call it when the system changes in more than its operating
    /// point (another system on the same pattern); chord steps with unrelated factors are
    /// caught by their contraction test anyway, at the cost of one evaluation.
    #[inline]
    pub fn forget_factorization(&mut self) {
        self.reusable = false;
    }

    /// Turns the LU's pivot-reusing refactorisation on or off
    /// ([`SparseLu::set_refactorization`]). Off, with [`Newton::forget_factorization`] before
    /// a solve, the solve's result depends only on its system and its start (the table fills
    /// of `network::tabulated` need that: a recorded pivot sequence carries the order of
    /// earlier solves into the rounding of later ones).
    pub fn set_refactorization(&mut self, enabled: bool) {
        self.refactorization = Some(enabled);
        if let Some(lu) = self.lu.as_mut() {
            lu.set_refactorization(enabled);
        }
    }

    /// The sparse $LU$, its symbolic analysis run on first use.
    fn lu_built<'a>(
        lu: &'a mut Option<SparseLu>,
        pattern: &Pattern,
        refactorization: Option<bool>,
    ) -> Result<&'a mut SparseLu, SolveError> {
        if lu.is_none() {
            let mut built = SparseLu::new(pattern)?;
            if let Some(enabled) = refactorization {
                built.set_refactorization(enabled);
            }
            *lu = Some(built);
        }
        Ok(lu.as_mut().expect("built above"))
    }

    /// The options used by [`Newton::solve`].
    #[inline]
    pub fn options(&self) -> &NewtonOptions {
        &self.options
    }

    /// The options used by [`Newton::solve`], to change between solves.
    #[inline]
    pub fn options_mut(&mut self) -> &mut NewtonOptions {
        &mut self.options
    }

    /// Solves `sys` for `r(x) = 0`. `x` holds the warm start on entry and the solution on
    /// exit (on error: the last accepted iterate). Names in errors come from
    /// [`NonlinearSystem::equation_name`] and [`NonlinearSystem::unknown_name`].
    ///
    /// # errors
    /// - [`SolveError::NotConverged`] after `max_iterations` steps, or when the line search
    ///   finds no decrease within `max_backtracks` halvings; it names the equation with the
    ///   largest residual and the unknown with the largest component of the last Newton step
    /// - [`SolveError::Singular`] if a Jacobian is singular, naming an unknown
    /// - [`SolveError::NonFinite`] if the residual at the warm start, at every trial point of
    ///   a line search, a Jacobian entry or the Newton step is NaN or infinite
    /// - a system or `x` that does not match the pattern given to [`Newton::new`] gives
    ///   [`SolveError::NotConverged`] with zero iterations and the mismatch described in the
    ///   names, without evaluating anything
    pub fn solve<S: NonlinearSystem + ?Sized>(&mut self, sys: &mut S, x: &mut [f64]) -> Result<SolveStats, SolveError> {
        self.check_dimensions(sys, x)?;
        self.factorizations = 0;
        let mut counted = Counted { inner: sys, evaluations: 0, jacobians: 0 };
        let mut result = self.solve_checked(&mut counted, x);
        self.totals.solves += 1;
        self.totals.evaluations += counted.evaluations;
        self.totals.jacobian_evaluations += counted.jacobians;
        self.totals.factorizations += self.factorizations;
        match &result {
            Ok(st) => self.totals.iterations += st.iterations,
            Err(_) => self.totals.failed_solves += 1,
        }
        if let Ok(st) = result.as_mut() {
            st.evaluations = counted.evaluations;
            st.jacobian_evaluations = counted.jacobians;
            st.factorizations = self.factorizations;
        }
        // Factors of a failed solve are not offered to the next one.
        self.reusable = result.is_ok() && self.lu_ready();
        result
    }

    /// Whether the $LU$ holds usable factors.
    fn lu_ready(&self) -> bool {
        self.reusable || self.factorizations > 0
    }

    /// [`Newton::solve`] after the dimension check.
    fn solve_checked<S: NonlinearSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        x: &mut [f64],
    ) -> Result<SolveStats, SolveError> {
        let opts = self.options.clone();
        let chord = opts.reuse_factorization && self.reusable;
        let factorizations = &mut self.factorizations;
        let Newton { lu, pattern, refactorization, r, r_trial, x_trial, dx, jac, jac_trial, .. } = self;

        // With reusable factors the Jacobian is not needed unless a chord step fails.
        if chord {
            sys.eval(x, r, None);
        } else {
            eval_with_jacobian(sys, x, r, jac);
        }
        if let Some(i) = first_non_finite(r) {
            return Err(SolveError::NonFinite { what: "residual", place: sys.equation_name(i) });
        }
        let mut r_norm = max_abs(r).1;
        let mut stats =
            SolveStats { iterations: 0, residual: r_norm, step: 0.0, backtracks: 0, ..SolveStats::default() };
        if r_norm <= opts.residual_tol {
            return Ok(stats);
        }

        if chord {
            // Chord steps: dx = -J_old^{-1} r(x), accepted while |r| contracts strongly.
            loop {
                if stats.iterations == opts.max_iterations {
                    let have_step = stats.iterations > 0;
                    return Err(not_converged(sys, stats.iterations, r, have_step.then_some(&dx[..])));
                }
                for (d, &ri) in dx.iter_mut().zip(r.iter()) {
                    *d = -ri;
                }
                lu.as_mut().expect("reusable factors exist").solve_in_place(dx);
                if first_non_finite(dx).is_some() {
                    break;
                }
                for ((xt, &xi), &d) in x_trial.iter_mut().zip(x.iter()).zip(dx.iter()) {
                    *xt = xi + d;
                }
                sys.eval(x_trial, r_trial, None);
                if first_non_finite(r_trial).is_some() {
                    break;
                }
                let trial_norm = max_abs(r_trial).1;
                let rho = trial_norm / r_norm;
                let met_before = r_norm <= opts.residual_tol;
                // a NaN contraction is not an acceptance
                let accept = rho <= CHORD_ACCEPT || (met_before && trial_norm <= opts.residual_tol);
                if !accept {
                    break;
                }
                stats.iterations += 1;
                x.copy_from_slice(x_trial);
                std::mem::swap(r, r_trial);
                r_norm = trial_norm;
                stats.residual = r_norm;
                stats.step = max_abs(dx).1;
                // Linear convergence at rate rho: the error left is about rho/(1-rho) times
                // the step just taken.
                let rho = rho.min(CHORD_ACCEPT);
                let error = rho / (1.0 - rho) * stats.step;
                if r_norm <= opts.residual_tol && (met_before || error <= opts.step_tol * (1.0 + max_abs(x).1)) {
                    return Ok(stats);
                }
                if rho > CHORD_REFRESH {
                    break;
                }
            }
            // Full Newton from the last accepted point, with its Jacobian.
            eval_with_jacobian(sys, x, r, jac);
            if let Some(i) = first_non_finite(r) {
                return Err(SolveError::NonFinite { what: "residual", place: sys.equation_name(i) });
            }
            r_norm = max_abs(r).1;
            stats.residual = r_norm;
        }

        loop {
            // Invariant: r = r(x), jac = J(x), x is not converged.
            if stats.iterations == opts.max_iterations {
                let have_step = stats.iterations > 0;
                return Err(not_converged(sys, stats.iterations, r, have_step.then_some(&dx[..])));
            }

            *factorizations += 1;
            let lu = Self::lu_built(lu, pattern, *refactorization)?;
            lu.try_factorize(jac).map_err(|failure| name_lu_failure(sys, failure))?;
            for (d, &ri) in dx.iter_mut().zip(r.iter()) {
                *d = -ri;
            }
            lu.solve_in_place(dx);
            if let Some(j) = first_non_finite(dx) {
                return Err(SolveError::NonFinite { what: "Newton step", place: sys.unknown_name(j) });
            }
            stats.iterations += 1;

            // A step longer than max_step is shortened along its direction (the line search
            // then works from a sane length instead of halving down from 1e10).
            let dx_norm = max_abs(dx).1;
            if dx_norm > opts.max_step {
                let k = opts.max_step / dx_norm;
                dx.iter_mut().for_each(|d| *d *= k);
            }

            // At the rounding floor: a step below the rounding level of x cannot improve it.
            if r_norm <= opts.rounding_floor_residual && max_abs(dx).1 <= ROUNDING_STEP * (1.0 + max_abs(x).1) {
                stats.residual = r_norm;
                stats.step = 0.0;
                return Ok(stats);
            }

            // Backtracking line search on phi = 0.5 |r|^2.
            let polishing = r_norm <= opts.residual_tol;
            let phi = half_sum_sq(r);
            let mut lambda = 1.0;
            let mut accepted = false;
            let mut halvings = 0;
            let mut phi_trial = f64::INFINITY;
            loop {
                for ((xt, &xi), &d) in x_trial.iter_mut().zip(x.iter()).zip(dx.iter()) {
                    *xt = xi + lambda * d;
                }
                eval_with_jacobian(sys, x_trial, r_trial, jac_trial);
                if first_non_finite(r_trial).is_none() {
                    phi_trial = half_sum_sq(r_trial);
                    if phi_trial <= (1.0 - 2.0 * opts.armijo * lambda) * phi
                        || (polishing && max_abs(r_trial).1 <= opts.residual_tol)
                    {
                        accepted = true;
                        break;
                    }
                }
                if halvings == opts.max_backtracks {
                    break;
                }
                halvings += 1;
                lambda *= 0.5;
            }

            // Weak decrease: the Newton model is poor along dx (typically a few equations
            // cycling across a kink of their law). Keep halving while phi still improves, and
            // take the best step. The residual and Jacobian at x are no longer needed: the
            // candidates are evaluated into `r` and `jac`.
            if accepted && !polishing && phi_trial > WEAK_DECREASE * phi {
                while halvings < opts.max_backtracks {
                    let candidate = 0.5 * lambda;
                    for ((xt, &xi), &d) in x_trial.iter_mut().zip(x.iter()).zip(dx.iter()) {
                        *xt = xi + candidate * d;
                    }
                    eval_with_jacobian(sys, x_trial, r, jac);
                    halvings += 1;
                    let phi_candidate = if first_non_finite(r).is_none() { half_sum_sq(r) } else { f64::INFINITY };
                    if phi_candidate >= phi_trial {
                        break;
                    }
                    std::mem::swap(r, r_trial);
                    std::mem::swap(jac, jac_trial);
                    lambda = candidate;
                    phi_trial = phi_candidate;
                }
                for ((xt, &xi), &d) in x_trial.iter_mut().zip(x.iter()).zip(dx.iter()) {
                    *xt = xi + lambda * d;
                }
            }
            stats.backtracks += halvings;

            if !accepted {
                if let Some(i) = first_non_finite(r_trial) {
                    return Err(SolveError::NonFinite { what: "residual", place: sys.equation_name(i) });
                }
                if polishing {
                    // x already met the residual test and no trial point improves on it.
                    stats.residual = r_norm;
                    stats.step = 0.0;
                    return Ok(stats);
                }
                return Err(not_converged(sys, stats.iterations, r, Some(dx)));
            }

            x.copy_from_slice(x_trial);
            std::mem::swap(r, r_trial);
            std::mem::swap(jac, jac_trial);
            r_norm = max_abs(r).1;
            stats.residual = r_norm;
            stats.step = lambda * max_abs(dx).1;
            let x_norm = max_abs(x).1;
            if r_norm <= opts.residual_tol && (polishing || stats.step <= opts.step_tol * (1.0 + x_norm)) {
                return Ok(stats);
            }
        }
    }

    /// Checks that `sys` and `x` match the pattern given to [`Newton::new`].
    fn check_dimensions<S: NonlinearSystem + ?Sized>(&self, sys: &S, x: &[f64]) -> Result<(), SolveError> {
        let n = self.pattern.n;
        let problem = if sys.len() != n {
            format!("a system with {} equations", sys.len())
        } else if x.len() != n {
            format!("an x of length {}", x.len())
        } else if *sys.pattern() != self.pattern {
            let p = sys.pattern();
            format!("a system whose Jacobian pattern differs ({}x{} with {} nonzeros)", p.n, p.n, p.nnz())
        } else {
            return Ok(());
        };
        let description = format!(
            "<size mismatch: Newton was built for a {n}x{n} pattern with {} nonzeros and given {problem}>",
            self.pattern.nnz()
        );
        Err(SolveError::NotConverged {
            iterations: 0,
            residual: f64::NAN,
            worst_equation: description.clone(),
            step: f64::NAN,
            worst_unknown: description,
        })
    }
}

/// A system that counts its evaluations (for [`SolveStats::evaluations`]).
struct Counted<'a, S: NonlinearSystem + ?Sized> {
    inner: &'a mut S,
    evaluations: usize,
    jacobians: usize,
}

impl<S: NonlinearSystem + ?Sized> NonlinearSystem for Counted<'_, S> {
    #[inline]
    fn len(&self) -> usize {
        self.inner.len()
    }
    #[inline]
    fn pattern(&self) -> &Pattern {
        self.inner.pattern()
    }
    #[inline]
    fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
        self.evaluations += 1;
        self.jacobians += jac.is_some() as usize;
        self.inner.eval(x, r, jac)
    }
    fn equation_name(&self, i: usize) -> String {
        self.inner.equation_name(i)
    }
    fn unknown_name(&self, i: usize) -> String {
        self.inner.unknown_name(i)
    }
}

fn name_lu_failure<S: NonlinearSystem + ?Sized>(sys: &S, failure: LuFailure) -> SolveError {
    failure.into_error("Jacobian", |i| sys.equation_name(i), |j| sys.unknown_name(j))
}

fn not_converged<S: NonlinearSystem + ?Sized>(sys: &S, iterations: usize, r: &[f64], dx: Option<&[f64]>) -> SolveError {
    let (i, residual) = max_abs(r);
    let (worst_unknown, step) = match dx {
        Some(dx) => {
            let (j, step) = max_abs(dx);
            (sys.unknown_name(j), step)
        }
        None => ("<no Newton step computed>".to_string(), 0.0),
    };
    SolveError::NotConverged { iterations, residual, worst_equation: sys.equation_name(i), step, worst_unknown }
}

#[cfg(test)]
mod tests {
    use super::super::sparse_lu::tests::{BranchEnd, Network, Rng};
    use super::*;

    /// `r_i = x_i^3 + x_i - c (x_{i-1} + x_{i+1}) - b_i`, with `b` chosen so that `root` is a
    /// root. Records the max-norm of every residual it evaluates and checks that the
    /// Jacobian arrives zeroed.
    struct Chain {
        pattern: Pattern,
        coupling: f64,
        b: Vec<f64>,
        history: Vec<f64>,
    }

    impl Chain {
        fn new(root: &[f64], coupling: f64) -> Chain {
            let n = root.len();
            let mut entries = Vec::new();
            for i in 0..n {
                entries.push((i, i));
                if i > 0 {
                    entries.push((i, i - 1));
                }
                if i + 1 < n {
                    entries.push((i, i + 1));
                }
            }
            let (pattern, _) = Pattern::from_entries(n, &entries);
            let mut sys = Chain { pattern, coupling, b: vec![0.0; n], history: Vec::new() };
            let mut r = vec![0.0; n];
            sys.residual(root, &mut r);
            sys.b = r;
            sys
        }

        fn residual(&self, x: &[f64], r: &mut [f64]) {
            let n = x.len();
            for i in 0..n {
                let left = if i > 0 { x[i - 1] } else { 0.0 };
                let right = if i + 1 < n { x[i + 1] } else { 0.0 };
                r[i] = x[i].powi(3) + x[i] - self.coupling * (left + right) - self.b[i];
            }
        }
    }

    impl NonlinearSystem for Chain {
        fn len(&self) -> usize {
            self.pattern.n
        }

        fn pattern(&self) -> &Pattern {
            &self.pattern
        }

        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
            self.residual(x, r);
            self.history.push(max_abs(r).1);
            if let Some(jac) = jac {
                assert!(jac.iter().all(|&v| v == 0.0), "the Jacobian must arrive zeroed");
                let p = &self.pattern;
                for (j, &xj) in x.iter().enumerate() {
                    let range = p.col_ptr[j]..p.col_ptr[j + 1];
                    for (v, &i) in jac[range.clone()].iter_mut().zip(&p.row_idx[range]) {
                        // += on purpose: a non-zeroed buffer would give wrong values.
                        *v += if i == j { 3.0 * xj * xj + 1.0 } else { -self.coupling };
                    }
                }
            }
        }

        fn equation_name(&self, i: usize) -> String {
            format!("chain equation {i}")
        }

        fn unknown_name(&self, i: usize) -> String {
            format!("chain unknown {i}")
        }
    }

    fn chain_root(n: usize) -> Vec<f64> {
        (0..n).map(|i| 1.5 * ((i as f64) * 0.7).sin() + 0.2).collect()
    }

    #[test]
    fn chain_converges_quadratically() {
        let root = chain_root(25);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&sys.pattern.clone(), NewtonOptions::default()).unwrap();
        let mut x = vec![0.0; root.len()];
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert!(stats.iterations <= 12, "{stats:?}");
        assert!(stats.residual <= 1e-10, "{stats:?}");
        assert!(x.iter().zip(&root).all(|(a, b)| (a - b).abs() < 1e-10));

        // Quadratic convergence: once the residual is small, each accepted step squares it
        // (up to a constant). The history holds one entry per evaluation; with no
        // backtracking in the final phase, consecutive entries are consecutive iterates.
        let h = &sys.history;
        let tail: Vec<f64> = h.iter().copied().filter(|&v| v < 1e-1 && v > 1e-14).collect();
        assert!(tail.len() >= 2, "{h:?}");
        for w in tail.windows(2) {
            assert!(w[1] <= 10.0 * w[0] * w[0], "not quadratic: {h:?}");
        }
    }

    #[test]
    fn chain_from_a_nearby_start_takes_few_iterations() {
        let root = chain_root(200);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&sys.pattern.clone(), NewtonOptions::default()).unwrap();
        let mut x: Vec<f64> = root.iter().map(|v| v + 0.01).collect();
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert!(stats.iterations <= 4, "{stats:?}");
        assert_eq!(stats.backtracks, 0);
        assert!(stats.step <= 1e-10 * (1.0 + 2.0));
    }

    #[test]
    fn warm_start_at_the_solution_takes_zero_iterations() {
        let root = chain_root(10);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&sys.pattern.clone(), NewtonOptions::default()).unwrap();
        let mut x = root.clone();
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert_eq!(
            stats,
            SolveStats {
                iterations: 0,
                residual: stats.residual,
                step: 0.0,
                backtracks: 0,
                evaluations: 1,
                jacobian_evaluations: 1,
                factorizations: 0,
            }
        );
        assert!(stats.residual <= 1e-10);
        assert_eq!(sys.history.len(), 1, "one evaluation only");
        assert_eq!(x, root);

        // The workspace is reusable: solve again from elsewhere, then from the solution.
        let mut x = vec![1.0; 10];
        newton.solve(&mut sys, &mut x).unwrap();
        sys.history.clear();
        assert_eq!(newton.solve(&mut sys, &mut x).unwrap().iterations, 0);
        assert_eq!(sys.history.len(), 1);
    }

    /// `r = x^2 + 1` (no real root), or, with `nan`, `r = NaN`.
    struct NoRoot {
        pattern: Pattern,
        nan: bool,
    }

    impl NonlinearSystem for NoRoot {
        fn len(&self) -> usize {
            1
        }

        fn pattern(&self) -> &Pattern {
            &self.pattern
        }

        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
            r[0] = if self.nan { f64::NAN } else { x[0] * x[0] + 1.0 };
            if let Some(jac) = jac {
                jac[0] = 2.0 * x[0];
            }
        }

        fn equation_name(&self, _: usize) -> String {
            "x^2 + 1 = 0".into()
        }

        fn unknown_name(&self, _: usize) -> String {
            "x".into()
        }
    }

    fn scalar_pattern() -> Pattern {
        Pattern::from_entries(1, &[(0, 0)]).0
    }

    #[test]
    fn no_root_is_not_converged_and_names_the_equation() {
        let mut sys = NoRoot { pattern: scalar_pattern(), nan: false };
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        for start in [2.0, 0.7, -3.0] {
            let mut x = [start];
            match newton.solve(&mut sys, &mut x) {
                Err(SolveError::NotConverged { worst_equation, worst_unknown, residual, .. }) => {
                    assert_eq!(worst_equation, "x^2 + 1 = 0");
                    assert_eq!(worst_unknown, "x");
                    assert!(residual >= 1.0);
                    // x is the last accepted iterate: its residual is the one reported.
                    assert_eq!(residual, x[0] * x[0] + 1.0);
                }
                other => panic!("start {start}: expected NotConverged, got {other:?}"),
            }
        }
    }

    #[test]
    fn max_iterations_is_not_converged() {
        let root = chain_root(25);
        let mut sys = Chain::new(&root, 0.4);
        let options = NewtonOptions { max_iterations: 2, ..Default::default() };
        let mut newton = Newton::new(&sys.pattern.clone(), options).unwrap();
        let mut x = vec![0.0; 25];
        match newton.solve(&mut sys, &mut x) {
            Err(SolveError::NotConverged { iterations: 2, worst_equation, worst_unknown, .. }) => {
                assert!(worst_equation.starts_with("chain equation "));
                assert!(worst_unknown.starts_with("chain unknown "));
            }
            other => panic!("expected NotConverged after 2 iterations, got {other:?}"),
        }
        // Zero iterations allowed: fails without computing a step.
        newton.options_mut().max_iterations = 0;
        let mut x = vec![0.0; 25];
        assert!(matches!(newton.solve(&mut sys, &mut x), Err(SolveError::NotConverged { iterations: 0, .. })));
        assert_eq!(newton.options().max_iterations, 0);
    }

    #[test]
    fn nan_residual_is_non_finite() {
        let mut sys = NoRoot { pattern: scalar_pattern(), nan: true };
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        let mut x = [1.0];
        assert_eq!(
            newton.solve(&mut sys, &mut x),
            Err(SolveError::NonFinite { what: "residual", place: "x^2 + 1 = 0".into() })
        );
    }

    #[test]
    fn zero_jacobian_is_singular_and_named() {
        // r = x^2 + 1 at x = 0: J = 0.
        let mut sys = NoRoot { pattern: scalar_pattern(), nan: false };
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        let mut x = [0.0];
        assert_eq!(newton.solve(&mut sys, &mut x), Err(SolveError::Singular { unknown: "x".into() }));
    }

    #[test]
    fn mismatched_sizes_are_errors_not_panics() {
        let root = chain_root(5);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        let mut x = vec![0.0; 5];
        assert!(matches!(newton.solve(&mut sys, &mut x), Err(SolveError::NotConverged { iterations: 0, .. })));
        let mut newton = Newton::new(&sys.pattern.clone(), NewtonOptions::default()).unwrap();
        let mut x = vec![0.0; 4];
        assert!(matches!(newton.solve(&mut sys, &mut x), Err(SolveError::NotConverged { iterations: 0, .. })));
        assert!(sys.history.is_empty(), "nothing evaluated");
    }

    /// The hydraulic structure: unknowns `[p; q]`, equations `A q + s = 0` (flow balance) and
    /// `q - g(A^T p) = 0` (branch law) with `g(y) = k (y + y^3)`, monotone and nonlinear.
    struct Hydraulic {
        net: Network,
        k: Vec<f64>,
        s: Vec<f64>,
        nan_above: Option<f64>,
        /// Evaluations that returned NaN because of `nan_above`.
        nan_hits: usize,
        /// Largest `|x_i|` evaluated.
        max_seen: f64,
        law: Law,
    }

    /// Branch laws `q = g(dp)`.
    #[derive(Clone, Copy)]
    enum Law {
        /// `k (dp + dp^3)`: smooth, stiffening.
        Cubic,
        /// `k dp / sqrt(|dp| + delta)`: turbulent square root, laminar near zero flow.
        Orifice { delta: f64 },
    }

    impl Hydraulic {
        fn new(net: Network, rng: &mut Rng) -> (Hydraulic, Vec<f64>) {
            Self::with_law(net, Law::Cubic, rng)
        }

        fn with_law(net: Network, law: Law, rng: &mut Rng) -> (Hydraulic, Vec<f64>) {
            let nb = net.branches.len();
            let k: Vec<f64> = (0..nb).map(|_| 0.2 + 2.0 * rng.unit()).collect();
            let p_root: Vec<f64> = (0..net.np).map(|_| 2.0 * rng.signed()).collect();
            let mut sys =
                Hydraulic { net, k, s: vec![0.0; p_root.len()], nan_above: None, nan_hits: 0, max_seen: 0.0, law };
            // q* = g(A^T p*), s = -A q*.
            let mut root = p_root.clone();
            root.extend((0..nb).map(|b| sys.g(b, sys.drop(b, &p_root)).0));
            let mut r = vec![0.0; root.len()];
            sys.eval(&root, &mut r, None);
            sys.s = r[..sys.net.np].iter().map(|v| -v).collect();
            (sys, root)
        }

        /// `(A^T p)_b`: pressure at the branch's first node minus at its second.
        fn drop(&self, b: usize, p: &[f64]) -> f64 {
            let at = |e: Option<BranchEnd>| e.map_or(0.0, |e| p[e.unknown]);
            let ends = self.net.branch_slots[b].ends;
            at(ends[0]) - at(ends[1])
        }

        /// `g(y)` and `g'(y)` for branch `b`.
        fn g(&self, b: usize, y: f64) -> (f64, f64) {
            let k = self.k[b];
            match self.law {
                Law::Cubic => (k * (y + y * y * y), k * (1.0 + 3.0 * y * y)),
                Law::Orifice { delta } => {
                    let a = y.abs() + delta;
                    (k * y / a.sqrt(), k * (0.5 * y.abs() + delta) / (a * a.sqrt()))
                }
            }
        }
    }

    impl NonlinearSystem for Hydraulic {
        fn len(&self) -> usize {
            self.net.pattern.n
        }

        fn pattern(&self) -> &Pattern {
            &self.net.pattern
        }

        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
            let np = self.net.np;
            let (p, q) = x.split_at(np);
            r[..np].copy_from_slice(&self.s);
            r[np..].fill(0.0);
            let mut conductance = vec![0.0; q.len()];
            for (b, slots) in self.net.branch_slots.iter().enumerate() {
                for (end, sign) in slots.ends.iter().zip([1.0, -1.0]) {
                    if let Some(end) = end {
                        r[end.unknown] += sign * q[b];
                    }
                }
                let (g, dg) = self.g(b, self.drop(b, p));
                r[np + b] = q[b] - g;
                conductance[b] = dg;
            }
            self.max_seen = x.iter().fold(self.max_seen, |m, v| m.max(v.abs()));
            if let Some(limit) = self.nan_above {
                if x.iter().any(|v| v.abs() > limit) {
                    r[0] = f64::NAN;
                    self.nan_hits += 1;
                }
            }
            if let Some(jac) = jac {
                jac.copy_from_slice(&self.net.jacobian(&conductance));
            }
        }

        fn equation_name(&self, i: usize) -> String {
            if i < self.net.np {
                format!("flow balance at node {}", i + 1)
            } else {
                format!("law of branch {}", i - self.net.np)
            }
        }

        fn unknown_name(&self, i: usize) -> String {
            if i < self.net.np {
                format!("pressure at node {}", i + 1)
            } else {
                format!("flow in branch {}", i - self.net.np)
            }
        }
    }

    #[test]
    fn saddle_point_network_converges() {
        let mut rng = Rng::new(21);
        for &(nodes, extra) in &[(2, 0), (8, 3), (40, 15), (400, 200)] {
            let (mut sys, root) = Hydraulic::new(Network::random(nodes, extra, false, &mut rng), &mut rng);
            let mut newton = Newton::new(&sys.net.pattern, NewtonOptions::default()).unwrap();
            let mut x = vec![0.0; root.len()];
            let stats = newton.solve(&mut sys, &mut x).unwrap();
            assert!(stats.iterations <= 30, "nodes = {nodes}: {stats:?}");
            let err = x.iter().zip(&root).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-8, "nodes = {nodes}: error {err}, {stats:?}");
            // The tangent network at the root converges in one more step from nearby.
            let mut x: Vec<f64> = root.iter().map(|v| v * (1.0 + 1e-6)).collect();
            let stats = newton.solve(&mut sys, &mut x).unwrap();
            assert!(stats.iterations <= 3, "nodes = {nodes}: {stats:?}");
        }
    }

    #[test]
    fn square_root_law_network_converges() {
        // Turbulent orifices with a laminar zone at zero flow, started at zero flow: the
        // first Newton step sees the steep laminar slope everywhere.
        let mut rng = Rng::new(31);
        for &(nodes, extra, delta) in &[(40, 20, 1e-6), (400, 200, 1e-6), (200, 100, 1e-9)] {
            for _ in 0..4 {
                let net = Network::random(nodes, extra, false, &mut rng);
                let (mut sys, root) = Hydraulic::with_law(net, Law::Orifice { delta }, &mut rng);
                let mut newton = Newton::new(&sys.net.pattern, NewtonOptions::default()).unwrap();
                let mut x = vec![0.0; root.len()];
                let stats = newton.solve(&mut sys, &mut x).unwrap();
                assert!(stats.iterations <= 20, "nodes = {nodes}: {stats:?}");
                let err = x.iter().zip(&root).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-6, "nodes = {nodes}: error {err}");
            }
        }
    }

    /// `r = atan(x)`, recording where it is evaluated.
    struct Atan {
        pattern: Pattern,
        at: Vec<f64>,
    }

    impl NonlinearSystem for Atan {
        fn len(&self) -> usize {
            1
        }

        fn pattern(&self) -> &Pattern {
            &self.pattern
        }

        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
            self.at.push(x[0]);
            r[0] = x[0].atan();
            if let Some(jac) = jac {
                jac[0] = 1.0 / (1.0 + x[0] * x[0]);
            }
        }

        fn equation_name(&self, _: usize) -> String {
            "atan".into()
        }

        fn unknown_name(&self, _: usize) -> String {
            "x".into()
        }
    }

    #[test]
    fn weak_decrease_takes_the_best_halved_step() {
        // From 1.3 the full Newton step lands at -1.16: |r| barely decreases (Armijo holds).
        // The half step lands near the root, the quarter step is worse again: the line search
        // takes the half step.
        let mut sys = Atan { pattern: scalar_pattern(), at: Vec::new() };
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        let mut x = [1.3];
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert!(x[0].abs() < 1e-12);
        let dx = -(1.3f64.atan()) * (1.0 + 1.3 * 1.3);
        let expected = [1.3, 1.3 + dx, 1.3 + 0.5 * dx, 1.3 + 0.25 * dx];
        for (got, want) in sys.at.iter().zip(&expected) {
            assert!((got - want).abs() < 1e-12, "{:?}", sys.at);
        }
        // The second step starts from the half step.
        let from = 1.3 + 0.5 * dx;
        let next = from - from.atan() * (1.0 + from * from);
        assert!((sys.at[4] - next).abs() < 1e-12, "{:?}", sys.at);
        assert_eq!(stats.backtracks, 2);
        assert!(stats.iterations <= 5, "{stats:?}");
    }

    #[test]
    fn floating_network_is_singular_and_named() {
        let mut rng = Rng::new(22);
        let (mut sys, _) = Hydraulic::new(Network::random(10, 3, true, &mut rng), &mut rng);
        let mut newton = Newton::new(&sys.net.pattern, NewtonOptions::default()).unwrap();
        // Start away from the root so that the first evaluation is not converged.
        let mut x = vec![0.3; sys.len()];
        match newton.solve(&mut sys, &mut x) {
            Err(SolveError::Singular { unknown }) => {
                assert!(unknown.starts_with("pressure at node ") || unknown.starts_with("flow in branch "), "{unknown}")
            }
            other => panic!("expected Singular, got {other:?}"),
        }
    }

    #[test]
    fn non_finite_trial_points_are_backtracked() {
        // Put a NaN region between the root and the farthest point a plain solve visits:
        // the line search must halve out of it, and the solve still converge.
        let mut rng = Rng::new(23);
        let (mut sys, root) = Hydraulic::new(Network::random(12, 4, false, &mut rng), &mut rng);
        let mut newton = Newton::new(&sys.net.pattern, NewtonOptions::default()).unwrap();
        let mut x = vec![0.0; root.len()];
        newton.solve(&mut sys, &mut x).unwrap();
        let root_max = root.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(sys.max_seen > 1.1 * root_max, "the test needs overshooting trials");

        sys.nan_above = Some(0.5 * (root_max + sys.max_seen));
        let mut x = vec![0.0; root.len()];
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert!(sys.nan_hits > 0, "{stats:?}");
        assert!(x.iter().zip(&root).all(|(a, b)| (a - b).abs() < 1e-8));

        // Everything beyond the start is NaN: the failure names the equation.
        sys.nan_above = Some(0.0);
        match newton.solve(&mut sys, &mut vec![0.0; root.len()]) {
            Err(SolveError::NonFinite { what: "residual", place }) => assert_eq!(place, "flow balance at node 1"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }

    #[test]
    fn non_finite_jacobian_is_reported() {
        struct BadJacobian(Pattern);
        impl NonlinearSystem for BadJacobian {
            fn len(&self) -> usize {
                1
            }
            fn pattern(&self) -> &Pattern {
                &self.0
            }
            fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
                r[0] = x[0] - 1.0;
                if let Some(jac) = jac {
                    jac[0] = f64::INFINITY;
                }
            }
            fn equation_name(&self, _: usize) -> String {
                "e".into()
            }
            fn unknown_name(&self, _: usize) -> String {
                "u".into()
            }
        }
        let mut sys = BadJacobian(scalar_pattern());
        let mut newton = Newton::new(&scalar_pattern(), NewtonOptions::default()).unwrap();
        assert_eq!(
            newton.solve(&mut sys, &mut [0.0]),
            Err(SolveError::NonFinite { what: "Jacobian", place: "e, with respect to u".into() })
        );
    }

    #[test]
    fn empty_system_is_trivially_converged() {
        let pattern = Pattern { n: 0, col_ptr: vec![0], row_idx: vec![] };
        let mut sys = Chain { pattern: pattern.clone(), coupling: 0.0, b: vec![], history: vec![] };
        let mut newton = Newton::new(&pattern, NewtonOptions::default()).unwrap();
        assert_eq!(newton.solve(&mut sys, &mut []).unwrap().iterations, 0);
    }

    fn reuse() -> NewtonOptions {
        NewtonOptions { reuse_factorization: true, ..NewtonOptions::default() }
    }

    /// The root of `sys` by a fresh default Newton from `x0`.
    fn reference<S: NonlinearSystem>(sys: &mut S, x0: &[f64]) -> Vec<f64> {
        let mut newton = Newton::new(&sys.pattern().clone(), NewtonOptions::default()).unwrap();
        let mut x = x0.to_vec();
        newton.solve(sys, &mut x).unwrap();
        x
    }

    #[test]
    fn chord_steps_reuse_the_factors_of_a_nearby_solve() {
        let root = chain_root(200);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&sys.pattern.clone(), reuse()).unwrap();
        let mut x = vec![0.0; root.len()];
        let first = newton.solve(&mut sys, &mut x).unwrap();
        assert_eq!(newton.factorizations(), first.iterations);
        for k in 0..6 {
            // a time step's worth of change in the input
            let f = if k % 2 == 0 { 1.001 } else { 1.0 / 1.001 };
            sys.b.iter_mut().for_each(|b| *b *= f);
            let want = reference(&mut sys, &x);
            let stats = newton.solve(&mut sys, &mut x).unwrap();
            assert_eq!(newton.factorizations(), 0, "{stats:?}");
            assert!(stats.iterations >= 1 && stats.iterations <= 6, "{stats:?}");
            assert!(stats.residual <= 1e-10, "{stats:?}");
            let err = x.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-10, "k {k}: {err} {stats:?}");
        }
        // unchanged input: zero iterations, as without reuse
        assert_eq!(newton.solve(&mut sys, &mut x).unwrap().iterations, 0);
    }

    #[test]
    fn stale_factors_fall_back_to_newton() {
        let root = chain_root(50);
        let mut sys = Chain::new(&root, 0.4);
        let mut newton = Newton::new(&sys.pattern.clone(), reuse()).unwrap();
        let mut x = vec![0.0; root.len()];
        newton.solve(&mut sys, &mut x).unwrap();
        // a large change: the old Jacobian no longer contracts
        sys.b.iter_mut().enumerate().for_each(|(i, b)| *b = 3.0 * *b + (i as f64 * 0.3).cos());
        let want = reference(&mut sys, &x);
        let stats = newton.solve(&mut sys, &mut x).unwrap();
        assert!(newton.factorizations() > 0, "{stats:?}");
        let err = x.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-10, "{err} {stats:?}");
        assert!(stats.step <= 1e-10 * (1.0 + max_abs(&x).1), "{stats:?}");

        // a failed solve leaves nothing to reuse
        newton.options_mut().max_iterations = 1;
        sys.b.iter_mut().for_each(|b| *b *= 0.2);
        assert!(newton.solve(&mut sys, &mut x).is_err());
        newton.options_mut().max_iterations = 50;
        newton.solve(&mut sys, &mut x).unwrap();
        assert!(newton.factorizations() > 0);
        // forget_factorization: the next solve factorises
        sys.b.iter_mut().for_each(|b| *b *= 1.0001);
        newton.forget_factorization();
        newton.solve(&mut sys, &mut x).unwrap();
        assert!(newton.factorizations() > 0);
    }

    #[test]
    fn chord_steps_on_saddle_point_networks() {
        let mut rng = Rng::new(41);
        for &(nodes, extra, law) in
            &[(40, 15, Law::Cubic), (400, 200, Law::Cubic), (200, 100, Law::Orifice { delta: 1e-6 })]
        {
            let net = Network::random(nodes, extra, false, &mut rng);
            let (mut sys, root) = Hydraulic::with_law(net, law, &mut rng);
            let mut newton = Newton::new(&sys.net.pattern, reuse()).unwrap();
            let mut x = vec![0.0; root.len()];
            newton.solve(&mut sys, &mut x).unwrap();
            let s0 = sys.s.clone();
            let mut chord_solves = 0;
            for k in 1..=8 {
                let f = 1.0 + 1e-3 * k as f64;
                sys.s.iter_mut().zip(&s0).for_each(|(s, &b)| *s = b * f);
                let want = reference(&mut sys, &x);
                let stats = newton.solve(&mut sys, &mut x).unwrap();
                chord_solves += (newton.factorizations() == 0) as usize;
                let err = x.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-9, "nodes {nodes} k {k}: {err} {stats:?}");
                assert!(stats.residual <= 1e-10);
            }
            assert!(chord_solves >= 4, "nodes {nodes}: {chord_solves} of 8 solves without factorisation");
        }
    }

    /// `r(x) = 1e5 (x - 2)` quantised to a grid of 3e-11 offset by half a cell: like a law
    /// that carries the difference of two large pressures, the residual cannot get below
    /// 1.5e-11 however x is rounded, and near the root the Newton step (1.5e-16) is below the
    /// rounding level of x. With a tolerance of 1e-12 only the rounding-floor exit ends the
    /// solve.
    struct Floor {
        pattern: Pattern,
        evals: usize,
    }

    impl NonlinearSystem for Floor {
        fn len(&self) -> usize {
            1
        }
        fn pattern(&self) -> &Pattern {
            &self.pattern
        }
        fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) {
            self.evals += 1;
            let cell = 3e-11;
            r[0] = ((1e5 * (x[0] - 2.0)) / cell).floor() * cell + 0.5 * cell;
            if let Some(jac) = jac {
                jac[0] = 1e5;
            }
        }
        fn equation_name(&self, _: usize) -> String {
            "floor".into()
        }
        fn unknown_name(&self, _: usize) -> String {
            "x".into()
        }
    }

    #[test]
    fn the_rounding_floor_exit_accepts_at_once_what_rounding_cannot_improve() {
        let tight = NewtonOptions { residual_tol: 1e-12, ..NewtonOptions::default() };
        // without the exit: no step can improve x, the solve fails after a full line search
        let mut sys = Floor { pattern: scalar_pattern(), evals: 0 };
        let mut x = [1.0];
        let mut newton = Newton::new(&sys.pattern.clone(), tight.clone()).unwrap();
        assert!(newton.solve(&mut sys, &mut x).is_err());
        let without = sys.evals;
        // with it: accepted as soon as the Newton step falls below the rounding level of x
        let mut sys = Floor { pattern: scalar_pattern(), evals: 0 };
        let mut x = [1.0];
        let mut newton =
            Newton::new(&sys.pattern.clone(), NewtonOptions { rounding_floor_residual: 1e-9, ..tight }).unwrap();
        let st = newton.solve(&mut sys, &mut x).unwrap();
        assert!((x[0] - 2.0).abs() < 1e-14, "{x:?}");
        assert!(st.residual <= 1e-9 && st.residual > 1e-12, "{st:?}");
        assert!(sys.evals + 10 < without, "{} evaluations with the exit, {without} without", sys.evals);
        assert_eq!(st.evaluations, sys.evals);
    }
}
