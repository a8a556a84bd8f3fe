//! Sparse $LU$ factorisation of a square matrix whose sparsity pattern is fixed, on faer's
//! simplicial (left-looking, Gilbert–Peierls) $LU$ with partial pivoting.
//!
//! # why this shape
//!
//! A Newton solve factorises many matrices that share one pattern: the Jacobian of a
//! network changes its values at every iteration and every time step, never its structure.
//! [`SparseLu`] therefore splits the work the way faer does:
//!
//! - [`SparseLu::new`] runs the *symbolic* analysis once per pattern: the COLAMD
//!   fill-reducing column ordering, and the sizing of every workspace (the numeric
//!   factorisation scratch, the solve scratch, the row permutation, the column scales).
//! - [`SparseLu::factorize`] computes the *numeric* factors $P A Q = L U$ for new values, in
//!   the order of the pattern, reusing the symbolic structure and all buffers.
//! - [`SparseLu::solve_in_place`] solves $A x = b$ with the current factors, overwriting
//!   $b$ with $x$.
//!
//! The column ordering $Q$ is fixed by the symbolic analysis; the row permutation $P$ is
//! chosen afresh by partial pivoting at each numeric factorisation. Partial pivoting matters
//! here: a hydraulic network's Jacobian is a saddle-point matrix with a zero diagonal block
//! (the pressure unknowns do not appear in the flow-balance equations), so an $LU$ without
//! row exchanges would meet exact zero pivots.
//!
//! The simplicial variant is used on purpose, even where faer's heuristic would pick the
//! supernodal one: circuit-like matrices produce very little fill, which is the regime where
//! left-looking $LU$ wins (this is the KLU design), and owning the simplicial factors gives
//! access to the diagonal of $U$, which the singularity test below needs.
//!
//! # allocation
//!
//! Nothing is allocated by [`SparseLu::solve_in_place`], and nothing by
//! [`SparseLu::factorize`] except faer's storage for the values and indices of $L$ and $U$:
//! those vectors grow on the first factorisation and are kept. Because the row pivots may
//! change with the values, a later factorisation can produce more fill than any before it;
//! only then does the storage grow again (amortised, and rare in practice).
//!
//! # singularity
//!
//! faer's partial-pivoting $LU$ reports only *structural* singularity (a column with no
//! pivot candidate at all); a numerically zero pivot silently produces infinities. After
//! every numeric factorisation [`SparseLu`] therefore checks each pivot $u_{jj}$ against the
//! largest magnitude in the column of $A$ it was computed from, and reports
//! [`SolveError::Singular`] for the first column (in elimination order) where
//! $|u_{jj}| \le \tau \max_i |a_{i,q_j}|$, with $\tau$ = [`SparseLu::pivot_tolerance`]
//! (default [`SparseLu::DEFAULT_PIVOT_TOLERANCE`]). Exactly dependent rows or columns give an
//! exactly zero pivot; dependence up to rounding gives a pivot at the level of the unit
//! roundoff, far below the default tolerance. The column reported is an unknown whose column
//! is (numerically) a combination of the columns eliminated before it: in a network that is
//! typically a pressure of a part of the circuit with no pressure reference, or a flow with
//! no path. Non-finite input values are reported as [`SolveError::NonFinite`] before any
//! arithmetic is done.
//!
//! [`SparseLu`] knows no names: its own errors call unknowns `unknown j` and entries
//! `row i, column j`. [`Newton`](super::Newton) uses an internal variant of
//! [`SparseLu::factorize`] and maps the indices to the names that its
//! [`NonlinearSystem`](super::NonlinearSystem) provides.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::lu::simplicial::{self, SimplicialLu};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, SymbolicLu};
use faer::sparse::linalg::{LuError, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

use super::{Pattern, SolveError};

/// Why a numeric factorisation failed, by index; [`LuFailure::into_error`] names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LuFailure {
    /// The pivot of this column (an unknown) is zero or negligible.
    Singular { column: usize },
    /// The matrix entry at (`row`, `column`) is NaN or infinite.
    NonFinite { row: usize, column: usize },
}

impl LuFailure {
    /// Converts to a [`SolveError`], naming rows (equations) and columns (unknowns) with the
    /// given functions; `what` is the name of the matrix in a [`SolveError::NonFinite`].
    pub(super) fn into_error(
        self,
        what: &'static str,
        row_name: impl FnOnce(usize) -> String,
        column_name: impl FnOnce(usize) -> String,
    ) -> SolveError {
        match self {
            LuFailure::Singular { column } => SolveError::Singular {
                unknown: column_name(column),
            },
            LuFailure::NonFinite { row, column } => SolveError::NonFinite {
                what,
                place: format!("{}, with respect to {}", row_name(row), column_name(column)),
            },
        }
    }
}

/// A sparse $LU$ factorisation workspace for one sparsity pattern.
///
/// Built once per [`Pattern`] by [`SparseLu::new`] (symbolic analysis and all allocations),
/// then [`SparseLu::factorize`] and [`SparseLu::solve_in_place`] any number of times. All work
/// runs on one core ([`Par::Seq`]); parallelism belongs to the caller.
///
/// See the [module documentation](self) for the algorithm and the singularity test.
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    lu: SimplicialLu<usize, f64>,
    row_perm: Vec<usize>,
    row_perm_inv: Vec<usize>,
    /// Largest magnitude of each column of the last matrix factorised.
    col_max: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    pivot_tolerance: f64,
    /// Whether the last call to `factorize` succeeded (the factors are usable).
    factorized: bool,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("n", &self.n)
            .field("nnz", &self.row_idx.len())
            .field("pivot_tolerance", &self.pivot_tolerance)
            .field("factorized", &self.factorized)
            .finish_non_exhaustive()
    }
}

impl SparseLu {
    /// Default relative pivot tolerance $\tau$ of the singularity test: a pivot is negligible
    /// when $|u_{jj}| \le \tau \max_i |a_{i,q_j}|$. Far above rounding noise (about 450 units
    /// in the last place), far below any pivot of a usefully conditioned system.
    pub const DEFAULT_PIVOT_TOLERANCE: f64 = 1e-13;

    /// Runs the symbolic analysis of `pattern` and allocates every workspace.
    ///
    /// # errors
    /// none at present: structural singularity (an empty row or column, or a pattern with no
    /// perfect matching) is reported by [`SparseLu::factorize`], where the caller can name the
    /// unknown. The `Result` is kept so that analysis failures can be reported in the future.
    ///
    /// # panics
    /// - panics if `pattern` violates its invariants (`col_ptr` of length `n + 1`,
    ///   non-decreasing from 0 to `row_idx.len()`, row indices below `n`, sorted and unique
    ///   within each column)
    /// - panics if faer's analysis runs out of memory
    #[track_caller]
    pub fn new(pattern: &Pattern) -> Result<SparseLu, SolveError> {
        let n = pattern.n;
        let a = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(a, params)
            .unwrap_or_else(|e| panic!("faer symbolic LU analysis failed: {e:?}"));
        let factor_req = simplicial::factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n);
        let solve_req = simplicial::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq);
        Ok(SparseLu {
            n,
            col_ptr: pattern.col_ptr.clone(),
            row_idx: pattern.row_idx.clone(),
            symbolic,
            lu: SimplicialLu::new(),
            row_perm: vec![0; n],
            row_perm_inv: vec![0; n],
            col_max: vec![0.0; n],
            factor_mem: MemBuffer::new(factor_req),
            solve_mem: MemBuffer::new(solve_req),
            pivot_tolerance: Self::DEFAULT_PIVOT_TOLERANCE,
            factorized: false,
        })
    }

    /// Dimension $n$ of the (square) matrix.
    #[inline]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of structural nonzeros of the pattern (the length `factorize` expects).
    #[inline]
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Relative pivot tolerance of the singularity test.
    #[inline]
    pub fn pivot_tolerance(&self) -> f64 {
        self.pivot_tolerance
    }

    /// Sets the relative pivot tolerance of the singularity test; `0.0` reports only exactly
    /// zero (or non-finite) pivots.
    #[inline]
    pub fn set_pivot_tolerance(&mut self, tolerance: f64) {
        self.pivot_tolerance = tolerance;
    }

    /// Computes the numeric factors of the matrix with the given values, in the order of the
    /// pattern (`values[k]` is the entry at row `row_idx[k]` of the column that owns `k`).
    ///
    /// # errors
    /// - [`SolveError::NonFinite`] if a value is NaN or infinite (`place` is `row i, column j`)
    /// - [`SolveError::Singular`] if the matrix is structurally or numerically singular
    ///   (`unknown` is `unknown j`, the column of the first negligible pivot)
    ///
    /// After an error the factors are unusable until the next successful call.
    ///
    /// # panics
    /// - panics if `values.len()` is not the number of nonzeros of the pattern
    #[track_caller]
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolveError> {
        self.try_factorize(values).map_err(|failure| {
            failure.into_error("matrix", |i| format!("row {i}"), |j| format!("unknown {j}"))
        })
    }

    /// [`SparseLu::factorize`], with the failure reported by index.
    #[track_caller]
    pub(super) fn try_factorize(&mut self, values: &[f64]) -> Result<(), LuFailure> {
        assert!(
            values.len() == self.row_idx.len(),
            "SparseLu::factorize: {} values for a pattern with {} nonzeros",
            values.len(),
            self.row_idx.len(),
        );
        self.factorized = false;
        let n = self.n;

        for j in 0..n {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let mut max = 0.0_f64;
            for (&i, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                if !v.is_finite() {
                    return Err(LuFailure::NonFinite { row: i, column: j });
                }
                max = max.max(v.abs());
            }
            self.col_max[j] = max;
        }

        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx),
            values,
        );
        let col_perm = self.symbolic.col_perm();
        let result = simplicial::factorize_simplicial_numeric_lu(
            &mut self.row_perm,
            &mut self.row_perm_inv,
            &mut self.lu,
            a,
            col_perm,
            MemStack::new(&mut self.factor_mem),
        );
        let (q, _) = col_perm.arrays();
        match result {
            Ok(()) => {}
            Err(LuError::SymbolicSingular { index }) => {
                return Err(LuFailure::Singular { column: q[index] });
            }
            Err(LuError::Generic(e)) => panic!("faer numeric LU factorisation failed: {e:?}"),
        }

        // faer picks the largest candidate as the pivot but never rejects a tiny one; the
        // pivot of elimination step j is the diagonal entry of column j of U.
        let u = self.lu.u_factor_unsorted();
        for (j, &column) in q.iter().enumerate() {
            let rows = u.row_idx_of_col_raw(j);
            let vals = u.val_of_col(j);
            // faer stores the diagonal last in its column; search in case that changes.
            let pivot = match rows.last() {
                Some(&i) if i == j => vals[vals.len() - 1],
                _ => rows.iter().zip(vals).find(|(&i, _)| i == j).map_or(0.0, |(_, &v)| v),
            };
            let threshold = self.pivot_tolerance * self.col_max[column];
            if !(pivot.is_finite() && pivot.abs() > threshold) {
                return Err(LuFailure::Singular { column });
            }
        }

        self.factorized = true;
        Ok(())
    }

    /// Solves $A x = b$ with the factors of the last successful [`SparseLu::factorize`]:
    /// `rhs` holds $b$ on entry and $x$ on exit. Does not allocate.
    ///
    /// # panics
    /// - panics if `rhs.len()` is not the dimension
    /// - panics if there are no valid factors (no successful `factorize` since the last
    ///   failed one, or ever)
    #[track_caller]
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert!(
            rhs.len() == self.n,
            "SparseLu::solve_in_place: right-hand side of length {} for dimension {}",
            rhs.len(),
            self.n,
        );
        assert!(
            self.factorized,
            "SparseLu::solve_in_place: no valid factorisation (factorize failed or was never called)"
        );
        let n = self.n;
        let rhs = MatMut::from_column_major_slice_mut(rhs, n, 1);
        let row_perm = PermRef::<'_, usize>::new_checked(&self.row_perm, &self.row_perm_inv, n);
        self.lu.solve_in_place_with_conj(
            row_perm,
            self.symbolic.col_perm(),
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// SplitMix64: a tiny deterministic generator, enough for test matrices.
    pub(crate) struct Rng(u64);

    impl Rng {
        pub(crate) fn new(seed: u64) -> Rng {
            Rng(seed)
        }

        pub(crate) fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        /// Uniform in [0, 1).
        pub(crate) fn unit(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }

        /// Uniform in [-1, 1).
        pub(crate) fn signed(&mut self) -> f64 {
            2.0 * self.unit() - 1.0
        }

        pub(crate) fn below(&mut self, n: usize) -> usize {
            (self.next_u64() % n as u64) as usize
        }
    }

    fn dense(pattern: &Pattern, values: &[f64]) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(pattern.n, pattern.n);
        for j in 0..pattern.n {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                a[(pattern.row_idx[k], j)] += values[k];
            }
        }
        a
    }

    fn dense_solve(a: &DMatrix<f64>, b: &[f64]) -> Vec<f64> {
        let x = a.clone().lu().solve(&DVector::from_column_slice(b)).expect("dense reference is nonsingular");
        x.iter().copied().collect()
    }

    fn rel_err(x: &[f64], reference: &[f64]) -> f64 {
        let diff = x.iter().zip(reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
        diff / scale
    }

    /// A random nonsymmetric pattern with a full diagonal and about `per_col` off-diagonal
    /// entries per column, plus the slot of each diagonal entry.
    fn random_pattern(n: usize, per_col: usize, rng: &mut Rng) -> (Pattern, Vec<usize>) {
        let mut entries: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        for j in 0..n {
            for _ in 0..per_col {
                entries.push((rng.below(n), j));
            }
        }
        let (pattern, slots) = Pattern::from_entries(n, &entries);
        (pattern, slots[..n].to_vec())
    }

    /// Random values, made diagonally dominant by rows and columns.
    fn dominant_values(pattern: &Pattern, diag_slots: &[usize], rng: &mut Rng) -> Vec<f64> {
        let mut values: Vec<f64> = (0..pattern.nnz()).map(|_| rng.signed()).collect();
        let mut row_sum = vec![0.0; pattern.n];
        let mut col_sum = vec![0.0; pattern.n];
        for j in 0..pattern.n {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                row_sum[pattern.row_idx[k]] += values[k].abs();
                col_sum[j] += values[k].abs();
            }
        }
        for (i, &k) in diag_slots.iter().enumerate() {
            let sign = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            values[k] = sign * (1.0 + row_sum[i].max(col_sum[i]));
        }
        values
    }

    #[test]
    fn random_dominant_systems_match_dense_solve() {
        let mut rng = Rng::new(7);
        for &(n, per_col) in &[(1, 0), (2, 1), (10, 2), (57, 3), (200, 4)] {
            let (pattern, diag) = random_pattern(n, per_col, &mut rng);
            let values = dominant_values(&pattern, &diag, &mut rng);
            let mut lu = SparseLu::new(&pattern).unwrap();
            lu.factorize(&values).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let reference = dense_solve(&dense(&pattern, &values), &b);
            assert!(rel_err(&x, &reference) < 1e-10, "n = {n}: {}", rel_err(&x, &reference));
        }
    }

    #[test]
    fn refactorizing_the_same_pattern_gives_each_solution() {
        let mut rng = Rng::new(11);
        let n = 80;
        let (pattern, diag) = random_pattern(n, 3, &mut rng);
        let mut lu = SparseLu::new(&pattern).unwrap();
        for round in 0..6 {
            let mut values = dominant_values(&pattern, &diag, &mut rng);
            if round % 2 == 1 {
                // Weaken the diagonal so that partial pivoting picks other rows too.
                for &k in &diag {
                    values[k] *= 0.05;
                }
            }
            let a = dense(&pattern, &values);
            if a.clone().lu().determinant().abs() < 1e-8 {
                continue;
            }
            lu.factorize(&values).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let reference = dense_solve(&a, &b);
            assert!(rel_err(&x, &reference) < 1e-10, "round {round}: {}", rel_err(&x, &reference));
        }
    }

    /// A random connected network for the saddle-point system with unknowns `[p; q]` and
    /// equations `[A q + s = 0 ; q - g(A^T p) = 0]`: `A` is the node-branch incidence matrix
    /// (`+1` at the branch's first node, `-1` at its second) without the row of node 0, the
    /// pressure reference, unless `floating`.
    pub(crate) struct Network {
        /// Number of pressure unknowns; they come first, then one flow per branch.
        pub(crate) np: usize,
        /// `(from, to)` nodes of each branch.
        pub(crate) branches: Vec<(usize, usize)>,
        pub(crate) pattern: Pattern,
        /// Per branch: for its two nodes, the unknown and the value slots of `A[v, b]` (in
        /// the balance row) and of `d r_b / d p_v` (in the branch row); then the slot of `d r_b
        /// / d q_b`.
        pub(crate) slots: Vec<([Option<(usize, usize, usize)>; 2], usize)>,
    }

    impl Network {
        pub(crate) fn random(nodes: usize, extra_branches: usize, floating: bool, rng: &mut Rng) -> Network {
            let mut branches = Vec::new();
            for v in 1..nodes {
                branches.push((rng.below(v), v)); // spanning tree
            }
            while branches.len() < nodes - 1 + extra_branches {
                let (a, b) = (rng.below(nodes), rng.below(nodes));
                if a != b {
                    branches.push((a, b));
                }
            }
            let np = if floating { nodes } else { nodes - 1 };
            let unknown = |v: usize| if floating { Some(v) } else { v.checked_sub(1) };
            let mut entries = Vec::new();
            for (b, &(from, to)) in branches.iter().enumerate() {
                let qb = np + b;
                for v in [from, to] {
                    if let Some(p) = unknown(v) {
                        entries.push((p, qb));
                        entries.push((qb, p));
                    }
                }
                entries.push((qb, qb));
            }
            let (pattern, entry_slots) = Pattern::from_entries(np + branches.len(), &entries);
            let mut next = entry_slots.into_iter();
            let slots = branches
                .iter()
                .map(|&(from, to)| {
                    let mut node = |v: usize| unknown(v).map(|p| (p, next.next().unwrap(), next.next().unwrap()));
                    let ends = [node(from), node(to)];
                    (ends, next.next().unwrap())
                })
                .collect();
            Network { np, branches, pattern, slots }
        }

        /// Jacobian values for branch conductances `dg/d(dp)`.
        pub(crate) fn jacobian(&self, conductance: &[f64]) -> Vec<f64> {
            let mut values = vec![0.0; self.pattern.nnz()];
            for (b, (ends, diag)) in self.slots.iter().enumerate() {
                for (end, sign) in ends.iter().zip([1.0, -1.0]) {
                    if let Some((_, balance, branch)) = *end {
                        values[balance] += sign;
                        values[branch] -= conductance[b] * sign;
                    }
                }
                values[*diag] += 1.0;
            }
            values
        }
    }

    #[test]
    fn saddle_point_with_zero_diagonal_block() {
        let mut rng = Rng::new(3);
        for &(nodes, extra) in &[(2, 0), (5, 2), (20, 8), (120, 60)] {
            let net = Network::random(nodes, extra, false, &mut rng);
            let (pattern, np) = (&net.pattern, net.np);
            let conductance: Vec<f64> = net.branches.iter().map(|_| 0.1 + rng.unit() * 10.0).collect();
            let values = net.jacobian(&conductance);
            let a = dense(pattern, &values);
            // The pressure-pressure block really is structurally zero.
            for i in 0..np {
                for j in 0..np {
                    assert_eq!(a[(i, j)], 0.0);
                }
            }
            let mut lu = SparseLu::new(pattern).unwrap();
            lu.factorize(&values).unwrap();
            let b: Vec<f64> = (0..pattern.n).map(|_| rng.signed()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let reference = dense_solve(&a, &b);
            assert!(rel_err(&x, &reference) < 1e-10, "nodes = {nodes}: {}", rel_err(&x, &reference));
        }
    }

    #[test]
    fn floating_network_is_singular() {
        // Without a pressure reference the pressures are defined up to a constant.
        let mut rng = Rng::new(5);
        let net = Network::random(12, 4, true, &mut rng);
        let values = net.jacobian(&vec![1.0; net.branches.len()]);
        let mut lu = SparseLu::new(&net.pattern).unwrap();
        assert!(matches!(lu.factorize(&values), Err(SolveError::Singular { .. })));
    }

    #[test]
    fn identical_rows_are_singular() {
        let mut rng = Rng::new(13);
        let n = 30;
        let (pattern, diag) = random_pattern(n, 3, &mut rng);
        // Make rows 4 and 17 structurally equal, then give them equal values.
        let mut entries = Vec::new();
        for j in 0..n {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[k];
                entries.push((i, j));
                if i == 4 {
                    entries.push((17, j));
                }
                if i == 17 {
                    entries.push((4, j));
                }
            }
        }
        let (pattern2, _) = Pattern::from_entries(n, &entries);
        let _ = diag;
        let mut values: Vec<f64> = (0..pattern2.nnz()).map(|_| rng.signed()).collect();
        for j in 0..n {
            let range = pattern2.col_ptr[j]..pattern2.col_ptr[j + 1];
            let rows = &pattern2.row_idx[range.clone()];
            let k4 = rows.binary_search(&4).ok().map(|k| k + range.start);
            let k17 = rows.binary_search(&17).ok().map(|k| k + range.start);
            if let (Some(k4), Some(k17)) = (k4, k17) {
                values[k17] = values[k4];
            }
        }
        let mut lu = SparseLu::new(&pattern2).unwrap();
        match lu.factorize(&values) {
            Err(SolveError::Singular { unknown }) => assert!(unknown.starts_with("unknown ")),
            other => panic!("expected Singular, got {other:?}"),
        }
    }

    #[test]
    fn dependent_rows_up_to_rounding_are_singular() {
        // Dense 6x6 (every pattern entry present): row 5 = 0.3 row 1 + 0.7 row 2, which
        // cancels only up to rounding.
        let n = 6;
        let entries: Vec<_> = (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).collect();
        let (pattern, _) = Pattern::from_entries(n, &entries);
        let mut rng = Rng::new(17);
        let mut a = DMatrix::from_fn(n, n, |_, _| rng.signed());
        for j in 0..n {
            a[(5, j)] = 0.3 * a[(1, j)] + 0.7 * a[(2, j)];
        }
        let values: Vec<f64> = (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).map(|(i, j)| a[(i, j)]).collect();
        let mut lu = SparseLu::new(&pattern).unwrap();
        assert!(matches!(lu.factorize(&values), Err(SolveError::Singular { .. })));
        // A tolerance of zero only catches exact zeros: this one passes, and an inconsistent
        // right-hand side gives a garbage (huge or non-finite) solution.
        lu.set_pivot_tolerance(0.0);
        if lu.factorize(&values).is_ok() {
            let mut x = vec![0.0; n];
            x[5] = 1.0;
            lu.solve_in_place(&mut x);
            assert!(x.iter().any(|v| !v.is_finite() || v.abs() > 1e8), "{x:?}");
        }
    }

    #[test]
    fn structurally_singular_and_non_finite() {
        // Column 1 is empty.
        let (pattern, _) = Pattern::from_entries(3, &[(0, 0), (1, 0), (2, 2), (1, 2)]);
        let mut lu = SparseLu::new(&pattern).unwrap();
        assert_eq!(lu.factorize(&[1.0, 2.0, 3.0, 4.0]), Err(SolveError::Singular { unknown: "unknown 1".into() }));

        let (pattern, _) = Pattern::from_entries(2, &[(0, 0), (1, 1), (0, 1)]);
        let mut lu = SparseLu::new(&pattern).unwrap();
        // values order: (0,0), (0,1), (1,1)
        match lu.factorize(&[1.0, f64::NAN, 1.0]) {
            Err(SolveError::NonFinite { what: "matrix", place }) => assert_eq!(place, "row 0, with respect to unknown 1"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
        // A failure leaves no usable factors, a success restores them.
        lu.factorize(&[2.0, 1.0, 4.0]).unwrap();
        let mut x = vec![3.0, 4.0];
        lu.solve_in_place(&mut x);
        assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn singular_then_regular_values_recover() {
        let (pattern, _) = Pattern::from_entries(2, &[(0, 0), (1, 0), (0, 1), (1, 1)]);
        let mut lu = SparseLu::new(&pattern).unwrap();
        assert!(matches!(lu.factorize(&[1.0, 2.0, 2.0, 4.0]), Err(SolveError::Singular { .. })));
        lu.factorize(&[0.0, 1.0, 1.0, 0.0]).unwrap(); // needs a row exchange
        let mut x = vec![5.0, 7.0];
        lu.solve_in_place(&mut x);
        assert_eq!(x, vec![7.0, 5.0]);
    }

    #[test]
    #[should_panic(expected = "no valid factorisation")]
    fn solve_without_factors_panics() {
        let (pattern, _) = Pattern::from_entries(1, &[(0, 0)]);
        let mut lu = SparseLu::new(&pattern).unwrap();
        lu.solve_in_place(&mut [1.0]);
    }

    #[test]
    fn empty_system() {
        let pattern = Pattern { n: 0, col_ptr: vec![0], row_idx: vec![] };
        let mut lu = SparseLu::new(&pattern).unwrap();
        lu.factorize(&[]).unwrap();
        lu.solve_in_place(&mut []);
    }
}
