//! Newton iterations on a sparse nonlinear system, with faer's sparse LU.
//!
//! **Owns:** the Newton loop (analytic Jacobian, backtracking line search on the scaled
//! residual norm, convergence on both residual and step), the sparse LU (symbolic analysis once
//! per sparsity pattern, numeric factorisation per iteration, all workspaces allocated up
//! front so the loop does not allocate), and the failure reports (worst equation, worst
//! unknown, singular or non-finite step).
//! **Must not:** know what a valve, a node or a branch is. It sees a [`NonlinearSystem`]:
//! a vector of unknowns, a residual, a Jacobian with a fixed pattern, and names for
//! equations and unknowns that it can quote back when something goes wrong.
//!
//! The shape follows faer: an owned, convenient [`Newton::solve`] over a workspace that is
//! built once ([`Newton::new`]) and reused for every solve of the same system, so a time
//! integrator calling it thousands of times per second never allocates.

mod cholesky;
mod gradient;
mod newton;
mod nodal;
mod sparse_lu;

pub use cholesky::SparseCholesky;
pub use gradient::{GradientMethod, GradientOptions, GradientStats};
pub use newton::{Newton, NewtonCounters, NewtonOptions, SolveStats};
pub use nodal::{branch_flow, End, NodalNewton, NodalOptions, NodalStats, NodalSystem};
pub use sparse_lu::SparseLu;

/// Sparsity pattern of a square Jacobian in compressed sparse column form.
///
/// Row indices within a column are sorted and unique. The pattern never changes during a
/// solve; only the values do.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    pub n: usize,
    /// `col_ptr[j]..col_ptr[j+1]` index into `row_idx` and into the value array.
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
}

impl Pattern {
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Build a pattern from (row, col) pairs; duplicates are merged. Returns the pattern and,
    /// for every input pair, the position of its value in the CSC value array, so that an
    /// assembler can stamp `values[slot[k]] += v` without searching.
    pub fn from_entries(n: usize, entries: &[(usize, usize)]) -> (Pattern, Vec<usize>) {
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(r, c) in entries {
            cols[c].push(r);
        }
        for col in &mut cols {
            col.sort_unstable();
            col.dedup();
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for col in &cols {
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        let slots = entries
            .iter()
            .map(|&(r, c)| {
                let s = &row_idx[col_ptr[c]..col_ptr[c + 1]];
                col_ptr[c] + s.binary_search(&r).expect("entry is in its own pattern")
            })
            .collect();
        (Pattern { n, col_ptr, row_idx }, slots)
    }
}

/// A square nonlinear system `r(x) = 0` whose Jacobian has a fixed sparsity pattern.
///
/// Implementors scale their unknowns and residuals so that a unit change is meaningful
/// (the hydraulic network works in bar and L/s), because the convergence tests and the line
/// search use plain max-norms.
pub trait NonlinearSystem {
    /// Number of unknowns (and of equations).
    fn len(&self) -> usize;

    /// The Jacobian's sparsity pattern; it must not change between calls.
    fn pattern(&self) -> &Pattern;

    /// Evaluate the residual into `r` and, when `jac` is `Some`, the Jacobian values in the
    /// order of [`NonlinearSystem::pattern`]. The Jacobian slice arrives zeroed.
    fn eval(&mut self, x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>);

    /// A human name for equation `i` (e.g. "flow balance at node FL.piston").
    fn equation_name(&self, i: usize) -> String;

    /// A human name for unknown `i` (e.g. "pressure at node FL.piston").
    fn unknown_name(&self, i: usize) -> String;
}

/// Why a solve failed. Every variant names where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error(
        "Newton did not converge in {iterations} iterations: residual {residual:.3e} is largest in {worst_equation}; step {step:.3e} is largest for {worst_unknown}"
    )]
    NotConverged { iterations: usize, residual: f64, worst_equation: String, step: f64, worst_unknown: String },
    #[error("the Jacobian is singular (zero pivot near {unknown}); check that every part of the circuit has a pressure reference and a path for flow")]
    Singular { unknown: String },
    #[error("non-finite value in {what} at {place}")]
    NonFinite { what: &'static str, place: String },
    /// A converged solution whose pressure at a node is far outside the physical range (above
    /// 10,000 bar): the circuit has no meaningful steady state there (a flow source into a
    /// part whose only outlet blocks).
    #[error("the solution has {pressure_bar:.4e} bar at node `{node}`, far outside the physical range (above 10,000 bar): a flow source feeds a part whose outlets block (a check valve in its closed direction?); give that flow a path")]
    Implausible { node: String, pressure_bar: f64 },
}
