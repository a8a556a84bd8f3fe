//! Sparse Cholesky ($L L^T$) factorisation of a symmetric positive definite matrix with a
//! fixed sparsity pattern, on faer's sparse Cholesky.
//!
//! The node matrix of a network of monotone branches, `H = A diag(g) A^T` (the weighted node
//! Laplacian with the reference nodes' rows and columns removed), is symmetric and positive
//! definite whenever every free node reaches a reference through branches of positive
//! conductance. [`SparseCholesky`] stores only its **lower triangle** (row >= column) in
//! compressed sparse columns, like [`super::Pattern`]:
//!
//! - [`SparseCholesky::new`] runs faer's symbolic analysis once per pattern (the AMD
//!   fill-reducing ordering, the choice between simplicial and supernodal factors, the
//!   elimination tree) and sizes every workspace (factor values, numeric and solve scratch);
//! - [`SparseCholesky::factorize`] computes the numeric factor for new values in the
//!   pattern's order, reusing the symbolic analysis and all buffers (no allocation);
//! - [`SparseCholesky::solve_in_place`] solves `H x = b`, overwriting `b`.
//!
//! A matrix that is not numerically positive definite (a node reached only through closed
//! branches or flow sources) is refused ([`SolveError::Singular`], naming the unknown at
//! which the factorisation stopped when faer says so), never regularised: the caller then
//! falls back to a method that does not need definiteness.

use super::{Pattern, SolveError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// The Cholesky factorisation of an SPD matrix given by its lower triangle (module docs).
pub struct SparseCholesky {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    factorized: bool,
}

impl SparseCholesky {
    /// The symbolic analysis of `lower`, the pattern of a lower triangle (every row index
    /// at or below its column; the diagonal present).
    pub fn new(lower: &Pattern) -> Result<SparseCholesky, SolveError> {
        let n = lower.n;
        debug_assert!(
            (0..n).all(|j| lower.row_idx[lower.col_ptr[j]..lower.col_ptr[j + 1]].iter().all(|&i| i >= j)),
            "not a lower triangle"
        );
        let a = SymbolicSparseColMatRef::new_checked(n, n, &lower.col_ptr, None, &lower.row_idx);
        let symbolic =
            factorize_symbolic_cholesky(a, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
                .map_err(|e| SolveError::NonFinite {
                    what: "sparse Cholesky symbolic analysis (out of memory?)",
                    place: format!("{e:?}"),
                })?;
        let factor_req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let solve_req = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        Ok(SparseCholesky {
            n,
            col_ptr: lower.col_ptr.clone(),
            row_idx: lower.row_idx.clone(),
            l_values: vec![0.0; symbolic.len_val()],
            symbolic,
            factor_mem: MemBuffer::new(factor_req),
            solve_mem: MemBuffer::new(solve_req),
            factorized: false,
        })
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Nonzeros of the factor `L` (fill included).
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    /// Factorise the matrix whose lower triangle has `values` (in the pattern's order).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolveError> {
        assert_eq!(values.len(), self.row_idx.len(), "SparseCholesky::factorize: values do not match the pattern");
        self.factorized = false;
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite { what: "node matrix", place: format!("entry {k}") });
        }
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx),
            values,
        );
        let stack = MemStack::new(&mut self.factor_mem);
        match self.symbolic.factorize_numeric_llt::<f64>(
            &mut self.l_values,
            a,
            Side::Lower,
            Default::default(),
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(_) => {
                self.factorized = true;
                Ok(())
            }
            Err(e) => {
                Err(SolveError::Singular { unknown: format!("{e:?} (the node matrix is not positive definite)") })
            }
        }
    }

    /// Solve `H x = rhs` with the current factor, `rhs` overwritten by `x`.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert!(self.factorized, "SparseCholesky::solve_in_place: no valid factorisation");
        assert_eq!(rhs.len(), self.n);
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let rhs = MatMut::from_column_major_slice_mut(rhs, self.n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.solve_mem));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path Laplacian with one grounded end (tridiagonal SPD): solve against a known x.
    #[test]
    fn solves_a_grounded_path_laplacian_and_refuses_an_indefinite_matrix() {
        let n = 50;
        let mut entries = Vec::new();
        for j in 0..n {
            entries.push((j, j));
            if j + 1 < n {
                entries.push((j + 1, j));
            }
        }
        let (pattern, slot) = Pattern::from_entries(n, &entries);
        let mut v = vec![0.0; pattern.nnz()];
        let g = |j: usize| 1.0 + (j % 7) as f64; // conductance of the edge j -- j+1
        for j in 0..n {
            // node j: edge to j-1 (or the ground for j = 0) and to j+1
            let left = if j == 0 { 3.0 } else { g(j - 1) };
            let right = if j + 1 < n { g(j) } else { 0.0 };
            v[slot[2 * j]] = left + right;
            if j + 1 < n {
                v[slot[2 * j + 1]] = -g(j);
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        // b = H x
        let mut b = vec![0.0; n];
        for j in 0..n {
            b[j] += v[slot[2 * j]] * x[j];
            if j + 1 < n {
                let o = v[slot[2 * j + 1]];
                b[j + 1] += o * x[j];
                b[j] += o * x[j + 1];
            }
        }
        let mut c = SparseCholesky::new(&pattern).unwrap();
        for _ in 0..2 {
            c.factorize(&v).unwrap();
            let mut y = b.clone();
            c.solve_in_place(&mut y);
            let err = x.iter().zip(&y).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(err < 1e-12, "{err}");
        }
        // an ungrounded Laplacian plus a negative diagonal entry is not positive definite
        v[slot[0]] = -1.0;
        assert!(matches!(c.factorize(&v), Err(SolveError::Singular { .. })));
    }
}
