//! Sparse $LU$ factorisation of a square matrix whose sparsity pattern is fixed, on faer's
//! sparse $LU$ with partial pivoting.
//!
//! # why this shape
//!
//! A Newton solve factorises many matrices that share one pattern: the Jacobian of a
//! network changes its values at every iteration and every time step, never its structure.
//! [`SparseLu`] therefore splits the work the way faer does:
//!
//! - [`SparseLu::new`] runs the *symbolic* analysis once per pattern: the COLAMD
//!   fill-reducing column ordering, the choice between faer's simplicial and supernodal
//!   factorisations, and the sizing of every workspace (numeric factorisation scratch, solve
//!   scratch, permutations, scales).
//! - [`SparseLu::factorize`] computes the *numeric* factors $P A Q = L U$ for new values, in
//!   the order of the pattern, reusing the symbolic structure and all buffers.
//! - [`SparseLu::solve_in_place`] solves $A x = b$ with the current factors, overwriting
//!   $b$ with $x$.
//!
//! The column ordering $Q$ is fixed by the symbolic analysis; the row permutation $P$ is
//! chosen by partial pivoting in faer's numeric factorisation, and small systems then keep
//! it while it stays stable (refactorisation, below). Partial pivoting matters
//! here: a hydraulic network's Jacobian is a saddle-point matrix with a zero diagonal block
//! (the pressure unknowns do not appear in the flow-balance equations), so an $LU$ without
//! row exchanges would meet exact zero pivots.
//!
//! # the two variants
//!
//! faer decides from the symbolic analysis whether the factors are sparse enough for the
//! *simplicial* (left-looking, Gilbert–Peierls, as in KLU) factorisation or dense enough for
//! the *supernodal* one (dense blocks). Circuits the size of a vehicle's suspension, and
//! spatial networks in general, produce little fill and are simplicial; networks with many
//! long-range loops produce a lot, and there the supernodal factorisation is an order of
//! magnitude faster. [`SparseLu`] follows faer's choice
//! ([`SparseLu::with_supernodal_threshold`] overrides it):
//!
//! - simplicial: [`SparseLu`] owns faer's [`SimplicialLu`] directly, which gives it the
//!   diagonal of $U$ for the singularity test below;
//! - supernodal: [`SparseLu`] goes through [`SymbolicLu::factorize_numeric_lu`], whose factors
//!   are opaque, and tests singularity with one extra solve (below).
//!
//! # refactorisation with a recorded pivot sequence
//!
//! For a simplicial system of dimension at most [`SparseLu::REFACTOR_MAX_DIM`] (on by
//! default; [`SparseLu::set_refactorization`] turns it off) [`SparseLu`] factorises like
//! KLU's `refactor`. After a successful faer factorisation it records faer's pivot sequence
//! (the row $p_k$ and column $q_k$ eliminated at step $k$) and computes, once, the
//! structural patterns of $L$ and $U$ of $B = P A Q$ for that sequence (a depth-first reach
//! per column, as in Gilbert–Peierls). Later factorisations compute $B = L U$ numerically
//! *without pivoting* into those patterns: left-looking, one dense work column, no search,
//! no allocation. Each pivot is tested against the candidates of its active column,
//! $|u_{jj}| \ge \theta \max_{i \ge j} |b^{(j)}_{ij}|$ with $\theta$ =
//! [`SparseLu::REFACTOR_PIVOT_THRESHOLD`] (threshold partial pivoting), and against the
//! singularity test below. If either fails (the values drifted and the old pivot order is no
//! longer stable, or the matrix is singular) the factorisation falls back to faer, which
//! pivots afresh and, on success, has its new sequence recorded; on a singular matrix faer
//! reports the error exactly as without refactorisation. The solve uses the refactorised
//! factors. Supernodal systems and larger ones always use faer.
//!
//! On the GINAF rear axle (50 unknowns, 166 nonzeros) a refactorisation costs about 1 us
//! against 3.9 us for faer's numeric factorisation, on the 1,000-branch generated network
//! (1,653 unknowns) 84 us against 470 us (`cargo bench --bench solve -- sparse_lu/`).
//!
//! # allocation
//!
//! [`SparseLu::solve_in_place`] never allocates, nor does a refactorisation. In the
//! simplicial variant
//! [`SparseLu::factorize`] allocates nothing but faer's storage for the values and indices of
//! $L$ and $U$: those vectors grow on the first factorisation and are kept; since the row
//! pivots may change with the values, a later factorisation can produce more fill than any
//! before it, and only then does the storage grow again (amortised, rare in practice). The
//! supernodal variant also allocates faer's temporary contribution blocks in every
//! factorisation; it is only chosen where the factorisation's arithmetic dwarfs that.
//!
//! # singularity
//!
//! faer reports only *structural* singularity (a column left with no pivot candidate at
//! all); a numerically zero pivot silently produces infinities. After every numeric
//! factorisation [`SparseLu`] therefore tests the factors, relative to the scale of each
//! column of $A$ (so that the test does not depend on the units of the unknowns), with the
//! relative tolerance $\tau$ = [`SparseLu::pivot_tolerance`] (default
//! [`SparseLu::DEFAULT_PIVOT_TOLERANCE`]), and reports [`SolveError::Singular`]:
//!
//! - simplicial: for the first column, in elimination order, whose pivot is negligible,
//!   $|u_{jj}| \le \tau \max_i |a_{i,q_j}|$. That unknown's column is (numerically) a
//!   combination of the columns eliminated before it.
//! - supernodal: when the solve of $A x = z$, for a fixed pseudo-random $z$, gives a
//!   non-finite $x$ or the condition estimate
//!   $\kappa = \|A D\|_\infty \|D^{-1} x\|_\infty / \|z\|_\infty$ exceeds $1/\tau$, with
//!   $D^{-1} = \operatorname{diag}(\max_i |a_{ij}|)$. $\kappa$ is a lower bound of the
//!   condition number of $A D$ and, $z$ being generic, within a modest factor of it. The
//!   unknown reported is the largest component of $D^{-1} x$, where the near-null direction
//!   of $A$ is largest.
//!
//! Exactly dependent rows or columns give an exactly zero pivot; dependence up to rounding
//! gives a pivot (or a condition estimate) at the level of the unit roundoff, far beyond the
//! default tolerance. In a network, the unknown reported is typically a pressure of a part of
//! the circuit with no pressure reference, or a flow with no path. Non-finite input values are
//! reported as [`SolveError::NonFinite`] before any arithmetic is done.
//!
//! [`SparseLu`] knows no names: its own errors call unknowns `unknown j` and equations
//! `row i`. [`Newton`](super::Newton) uses an internal variant of [`SparseLu::factorize`] and
//! maps the indices to the names its [`NonlinearSystem`](super::NonlinearSystem) provides.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::lu::simplicial::{self, SimplicialLu};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::{LuError, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

use super::{Pattern, SolveError};

/// Why a numeric factorisation failed, by index; [`LuFailure::into_error`] names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LuFailure {
    /// The matrix is singular; `column` is the unknown the test points at.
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
            LuFailure::Singular { column } => SolveError::Singular { unknown: column_name(column) },
            LuFailure::NonFinite { row, column } => SolveError::NonFinite {
                what,
                place: format!("{}, with respect to {}", row_name(row), column_name(column)),
            },
        }
    }
}

/// The numeric factors, in one of faer's two representations.
enum Factors {
    /// Owned directly, so that the diagonal of $U$ can be read.
    Simplicial { lu: SimplicialLu<usize, f64>, row_perm: Vec<usize>, row_perm_inv: Vec<usize> },
    /// Through faer's high-level API; singularity is probed with a solve of `probe_rhs`.
    Supernodal { lu: NumericLu<usize, f64>, probe_rhs: Vec<f64>, probe: Vec<f64>, row_scale: Vec<f64> },
}

/// A left-looking (Gilbert–Peierls) numeric refactorisation that keeps the pivot sequence of
/// the last faer factorisation (KLU's `refactor`), for small simplicial systems.
///
/// With `prow[k]` the row and `q[k]` the column eliminated at step `k` (`pinv` the inverse of
/// `prow`), the permuted matrix $B = P A Q$, $B_{kj} = a_{prow[k], q[j]}$, is factorised
/// $B = L U$ without pivoting, into the structural patterns of $L$ and $U$ computed once per
/// pivot sequence by [`Refactor::record`]. All indices in `l_idx`/`u_idx` are steps
/// (permuted). `u_idx` of each column is sorted ascending: since $L$ is lower triangular,
/// ascending order is a topological order of the column's dependencies.
struct Refactor {
    /// Whether a pivot sequence and the patterns of $L$ and $U$ are recorded.
    recorded: bool,
    prow: Vec<usize>,
    pinv: Vec<usize>,
    q: Vec<usize>,
    /// Step (permuted row) of each entry of $A$: `pinv[row_idx[k]]`.
    a_pos: Vec<usize>,
    /// Strictly lower, unit-diagonal $L$ in CSC (steps as row indices).
    l_ptr: Vec<usize>,
    l_idx: Vec<usize>,
    l_val: Vec<f64>,
    /// Strictly upper $U$ in CSC (rows ascending within a column), diagonal in `u_diag`.
    u_ptr: Vec<usize>,
    u_idx: Vec<usize>,
    u_val: Vec<f64>,
    u_diag: Vec<f64>,
    /// Dense work column, all zero between calls.
    x: Vec<f64>,
    /// Symbolic scratch: visit stamps and a DFS stack.
    mark: Vec<usize>,
    stack: Vec<usize>,
    /// Successful refactorisations, and fallbacks to faer for an unstable or failed pivot.
    refactorizations: usize,
    fallbacks: usize,
}

impl Refactor {
    fn new(n: usize, nnz: usize) -> Refactor {
        // Room for modest fill up front; `record` grows these only on a fallback.
        let cap = 2 * nnz + n;
        Refactor {
            recorded: false,
            prow: vec![0; n],
            pinv: vec![0; n],
            q: vec![0; n],
            a_pos: vec![0; nnz],
            l_ptr: vec![0; n + 1],
            l_idx: Vec::with_capacity(cap),
            l_val: Vec::with_capacity(cap),
            u_ptr: vec![0; n + 1],
            u_idx: Vec::with_capacity(cap),
            u_val: Vec::with_capacity(cap),
            u_diag: vec![0.0; n],
            x: vec![0.0; n],
            mark: vec![usize::MAX; n],
            stack: Vec::with_capacity(n),
            refactorizations: 0,
            fallbacks: 0,
        }
    }

    /// Records the pivot sequence (`row_perm[k]`: row of step `k`, `q[k]`: column of step
    /// `k`) and computes the structural patterns of $L$ and $U$ for it. Returns `false` (and
    /// records nothing) if a pivot is not in the structural pattern, which faer's pivoting
    /// never produces.
    #[allow(clippy::needless_range_loop)] // j indexes several arrays and is a visit stamp
    fn record(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        q: &[usize],
        row_perm: &[usize],
        row_perm_inv: &[usize],
    ) -> bool {
        let n = q.len();
        self.recorded = false;
        self.prow.copy_from_slice(row_perm);
        self.pinv.copy_from_slice(row_perm_inv);
        self.q.copy_from_slice(q);
        for (pos, &i) in self.a_pos.iter_mut().zip(row_idx) {
            *pos = self.pinv[i];
        }
        self.l_idx.clear();
        self.u_idx.clear();
        self.mark.fill(usize::MAX);
        self.l_ptr[0] = 0;
        self.u_ptr[0] = 0;
        for j in 0..n {
            // Reach of column j of B in the graph of L[:, 0..j].
            let u_start = self.u_idx.len();
            let l_start = self.l_idx.len();
            let mut has_diag = false;
            let col = q[j];
            for &i in &row_idx[col_ptr[col]..col_ptr[col + 1]] {
                let s = self.pinv[i];
                if self.mark[s] == j {
                    continue;
                }
                self.mark[s] = j;
                self.stack.push(s);
                while let Some(k) = self.stack.pop() {
                    if k < j {
                        self.u_idx.push(k);
                        for &r in &self.l_idx[self.l_ptr[k]..self.l_ptr[k + 1]] {
                            if self.mark[r] != j {
                                self.mark[r] = j;
                                self.stack.push(r);
                            }
                        }
                    } else if k == j {
                        has_diag = true;
                    } else {
                        self.l_idx.push(k);
                    }
                }
            }
            if !has_diag {
                return false;
            }
            self.u_idx[u_start..].sort_unstable();
            self.l_idx[l_start..].sort_unstable();
            self.u_ptr[j + 1] = self.u_idx.len();
            self.l_ptr[j + 1] = self.l_idx.len();
        }
        self.l_val.clear();
        self.l_val.resize(self.l_idx.len(), 0.0);
        self.u_val.clear();
        self.u_val.resize(self.u_idx.len(), 0.0);
        self.recorded = true;
        true
    }

    /// Numeric factorisation with the recorded pivot sequence; no allocation. Fails (returns
    /// `false`, the factors unusable) at the first step whose pivot $u_{jj}$ is not finite,
    /// fails the threshold test $|u_{jj}| \ge \theta \max_{i \ge j} |b^{(j)}_{ij}|$ against the
    /// candidates of its active column, or fails the singularity test
    /// $|u_{jj}| > \tau \max_i |a_{i,q_j}|$.
    fn numeric(
        &mut self,
        col_ptr: &[usize],
        values: &[f64],
        col_max: &mut [f64],
        threshold: f64,
        tolerance: f64,
    ) -> bool {
        let n = self.q.len();
        let x = &mut self.x[..];
        for j in 0..n {
            let col = self.q[j];
            let range = col_ptr[col]..col_ptr[col + 1];
            // Scatter column q_j of A, with its largest magnitude for the singularity test.
            let mut a_max = 0.0_f64;
            let mut finite = true;
            for (&pos, &v) in self.a_pos[range.clone()].iter().zip(&values[range.clone()]) {
                x[pos] = v;
                finite &= v.is_finite();
                a_max = a_max.max(v.abs());
            }
            if !finite {
                for &pos in &self.a_pos[range] {
                    x[pos] = 0.0;
                }
                return false;
            }
            col_max[col] = a_max;
            let (u0, u1) = (self.u_ptr[j], self.u_ptr[j + 1]);
            for p in u0..u1 {
                let k = self.u_idx[p];
                let xk = x[k];
                x[k] = 0.0;
                self.u_val[p] = xk;
                let (l0, l1) = (self.l_ptr[k], self.l_ptr[k + 1]);
                for (&r, &l) in self.l_idx[l0..l1].iter().zip(&self.l_val[l0..l1]) {
                    x[r] -= l * xk;
                }
            }
            let d = x[j];
            x[j] = 0.0;
            let (l0, l1) = (self.l_ptr[j], self.l_ptr[j + 1]);
            // Largest candidate; a NaN makes it NaN and fails the test below.
            let mut max = d.abs();
            for &r in &self.l_idx[l0..l1] {
                let a = x[r].abs();
                if a > max || a.is_nan() {
                    max = a;
                }
            }
            let stable = d.is_finite() && d.abs() >= threshold * max && d.abs() > tolerance * a_max && d != 0.0;
            if !stable {
                for &r in &self.l_idx[l0..l1] {
                    x[r] = 0.0;
                }
                return false;
            }
            self.u_diag[j] = d;
            let inv = 1.0 / d;
            for (&r, l) in self.l_idx[l0..l1].iter().zip(&mut self.l_val[l0..l1]) {
                *l = x[r] * inv;
                x[r] = 0.0;
            }
        }
        true
    }

    /// Solves $A x = b$ in place with the factors of the last successful `numeric`.
    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let n = self.q.len();
        let y = &mut self.x[..];
        for (k, y) in y.iter_mut().enumerate() {
            *y = rhs[self.prow[k]];
        }
        for j in 0..n {
            let yj = y[j];
            if yj != 0.0 {
                let (l0, l1) = (self.l_ptr[j], self.l_ptr[j + 1]);
                for (&r, &l) in self.l_idx[l0..l1].iter().zip(&self.l_val[l0..l1]) {
                    y[r] -= l * yj;
                }
            }
        }
        for j in (0..n).rev() {
            let yj = y[j] / self.u_diag[j];
            y[j] = yj;
            if yj != 0.0 {
                let (u0, u1) = (self.u_ptr[j], self.u_ptr[j + 1]);
                for (&r, &u) in self.u_idx[u0..u1].iter().zip(&self.u_val[u0..u1]) {
                    y[r] -= u * yj;
                }
            }
        }
        for j in 0..n {
            rhs[self.q[j]] = y[j];
            y[j] = 0.0;
        }
    }
}

/// A sparse $LU$ factorisation workspace for one sparsity pattern.
///
/// Built once per [`Pattern`] by [`SparseLu::new`] (symbolic analysis and all allocations),
/// then [`SparseLu::factorize`] and [`SparseLu::solve_in_place`] any number of times. All work
/// runs on one core ([`Par::Seq`]); parallelism belongs to the caller.
///
/// The variant (simplicial or supernodal) is faer's choice from the symbolic analysis. After
/// each factorisation the factors are tested for numerical singularity relative to the scale
/// of each column, with [`SparseLu::pivot_tolerance`]. The documentation of the source module
/// (`src/solver/sparse_lu.rs`) gives the details.
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    factors: Factors,
    /// Largest magnitude of each column of the last matrix factorised.
    col_max: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    pivot_tolerance: f64,
    /// Whether the last call to `factorize` succeeded (the factors are usable).
    factorized: bool,
    /// The pivot-reusing refactorisation, for small simplicial systems (`None`: faer only).
    refactor: Option<Refactor>,
    /// Whether the usable factors are those of `refactor` (otherwise faer's).
    refactored: bool,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu")
            .field("n", &self.n)
            .field("nnz", &self.row_idx.len())
            .field("supernodal", &self.is_supernodal())
            .field("pivot_tolerance", &self.pivot_tolerance)
            .field("factorized", &self.factorized)
            .finish_non_exhaustive()
    }
}

impl SparseLu {
    /// Default relative tolerance $\tau$ of the singularity test: far above rounding noise
    /// (about 450 units in the last place), far below any pivot of a usefully conditioned
    /// system.
    pub const DEFAULT_PIVOT_TOLERANCE: f64 = 1e-13;

    /// Runs the symbolic analysis of `pattern` and allocates every workspace; the variant is
    /// faer's automatic choice ([`SupernodalThreshold::AUTO`]).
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
        Self::with_supernodal_threshold(pattern, SupernodalThreshold::AUTO)
    }

    /// [`SparseLu::new`], with faer's threshold for the supernodal variant:
    /// [`SupernodalThreshold::FORCE_SIMPLICIAL`] or [`SupernodalThreshold::FORCE_SUPERNODAL`]
    /// force a variant, other values scale faer's flop-ratio heuristic.
    #[track_caller]
    pub fn with_supernodal_threshold(
        pattern: &Pattern,
        threshold: SupernodalThreshold,
    ) -> Result<SparseLu, SolveError> {
        let n = pattern.n;
        let a = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let params = LuSymbolicParams { supernodal_flop_ratio_threshold: threshold, ..Default::default() };
        let symbolic =
            factorize_symbolic_lu(a, params).unwrap_or_else(|e| panic!("faer symbolic LU analysis failed: {e:?}"));

        // faer does not say which variant it chose. Its numeric scratch is exactly the
        // simplicial one for a simplicial structure, and larger (room for A^T) for a supernodal
        // one. Were this inference ever wrong, the result would be slower, never incorrect:
        // the simplicial path uses nothing of the symbolic structure but its column ordering,
        // and the high-level path works with either variant.
        let simplicial_req = simplicial::factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n);
        let auto_req = symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        let (factors, factor_req, solve_req) = if auto_req == simplicial_req {
            let factors =
                Factors::Simplicial { lu: SimplicialLu::new(), row_perm: vec![0; n], row_perm_inv: vec![0; n] };
            (factors, simplicial_req, simplicial::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq))
        } else {
            // A fixed, generic right-hand side for the singularity probe, entries in ±[0.5, 1].
            let probe_rhs = (0..n)
                .map(|i| {
                    let h = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
                    let u = h as f64 / (1u64 << 53) as f64;
                    if u < 0.5 {
                        -0.5 - u
                    } else {
                        u
                    }
                })
                .collect();
            let factors =
                Factors::Supernodal { lu: NumericLu::new(), probe_rhs, probe: vec![0.0; n], row_scale: vec![0.0; n] };
            (factors, auto_req, symbolic.solve_in_place_scratch::<f64>(1, Par::Seq))
        };
        let simplicial = matches!(factors, Factors::Simplicial { .. });
        Ok(SparseLu {
            n,
            col_ptr: pattern.col_ptr.clone(),
            row_idx: pattern.row_idx.clone(),
            symbolic,
            factors,
            col_max: vec![0.0; n],
            factor_mem: MemBuffer::new(factor_req),
            solve_mem: MemBuffer::new(solve_req),
            pivot_tolerance: Self::DEFAULT_PIVOT_TOLERANCE,
            factorized: false,
            refactor: (simplicial && n <= Self::REFACTOR_MAX_DIM).then(|| Refactor::new(n, pattern.row_idx.len())),
            refactored: false,
        })
    }

    /// Largest dimension for which [`SparseLu`] refactorises with the recorded pivot sequence
    /// (in the simplicial variant); larger systems always go through faer. A limit of
    /// verification, not of speed: the refactorisation was also faster on the generated
    /// networks of 16,533 and 165,333 unknowns (warm solve 12 ms and 0.30 s against 29 ms and
    /// 0.63 s), but is tested here (dense references, Newton) up to the 1,653 of the
    /// 1,000-branch network.
    pub const REFACTOR_MAX_DIM: usize = 2000;

    /// Threshold $\theta$ of the refactorisation's pivot test: the recorded pivot of step $j$
    /// is kept while $|u_{jj}| \ge \theta \max_{i \ge j} |b^{(j)}_{ij}|$ over the candidates
    /// of its active column, otherwise faer pivots afresh. 0.1 is UMFPACK's default threshold
    /// for unsymmetric matrices: each step grows the entries by at most $1 + 1/\theta = 11$,
    /// against 2 for partial pivoting (faer's choice, which the first factorisation
    /// records), while the slowly drifting Jacobians of a Newton solve or of a time step
    /// almost never cross it.
    pub const REFACTOR_PIVOT_THRESHOLD: f64 = 0.1;

    /// Whether [`SparseLu::factorize`] refactorises with the pivot sequence of the last faer
    /// factorisation (small simplicial systems, on by default; see the module documentation).
    #[inline]
    pub fn uses_refactorization(&self) -> bool {
        self.refactor.is_some()
    }

    /// Turns the pivot-reusing refactorisation on or off. On is honoured only for a
    /// simplicial system of dimension at most [`SparseLu::REFACTOR_MAX_DIM`]; off means faer
    /// factorises every time. Invalidates the current factors.
    pub fn set_refactorization(&mut self, enabled: bool) {
        self.factorized = false;
        self.refactored = false;
        self.refactor = (enabled && !self.is_supernodal() && self.n <= Self::REFACTOR_MAX_DIM)
            .then(|| Refactor::new(self.n, self.row_idx.len()));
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

    /// Whether faer's supernodal variant is in use (otherwise: the simplicial one).
    #[inline]
    pub fn is_supernodal(&self) -> bool {
        matches!(self.factors, Factors::Supernodal { .. })
    }

    /// Relative tolerance $\tau$ of the singularity test.
    #[inline]
    pub fn pivot_tolerance(&self) -> f64 {
        self.pivot_tolerance
    }

    /// Sets the relative tolerance $\tau$ of the singularity test; `0.0` reports only exactly
    /// zero pivots and non-finite results.
    #[inline]
    pub fn set_pivot_tolerance(&mut self, tolerance: f64) {
        self.pivot_tolerance = tolerance;
    }

    /// Computes the numeric factors of the matrix with the given values, in the order of the
    /// pattern (`values[k]` is the entry at row `row_idx[k]` of the column that owns `k`).
    ///
    /// # errors
    /// - [`SolveError::NonFinite`] if a value is NaN or infinite (`place` is
    ///   `row i, with respect to unknown j`)
    /// - [`SolveError::Singular`] if the matrix is structurally or numerically singular
    ///   (`unknown` is `unknown j`: in the simplicial variant the column of the first
    ///   negligible pivot, in the supernodal one the largest component of the near-null
    ///   direction)
    ///
    /// After an error the factors are unusable until the next successful call.
    ///
    /// # panics
    /// - panics if `values.len()` is not the number of nonzeros of the pattern
    #[track_caller]
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SolveError> {
        self.try_factorize(values)
            .map_err(|failure| failure.into_error("matrix", |i| format!("row {i}"), |j| format!("unknown {j}")))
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

        self.refactored = false;
        if let Some(re) = self.refactor.as_mut().filter(|re| re.recorded) {
            if re.numeric(
                &self.col_ptr,
                values,
                &mut self.col_max,
                Self::REFACTOR_PIVOT_THRESHOLD,
                self.pivot_tolerance,
            ) {
                re.refactorizations += 1;
                self.refactored = true;
                self.factorized = true;
                return Ok(());
            }
            // The old pivot order is unstable (or singular) for these values: let faer pivot
            // afresh, and report singularity as it does. Non-finite values are reported by
            // the scan below.
            re.fallbacks += 1;
        }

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
        let (q, _) = col_perm.arrays();
        let stack = MemStack::new(&mut self.factor_mem);
        let result = match &mut self.factors {
            Factors::Simplicial { lu, row_perm, row_perm_inv } => {
                simplicial::factorize_simplicial_numeric_lu(row_perm, row_perm_inv, lu, a, col_perm, stack)
            }
            Factors::Supernodal { lu, .. } => {
                self.symbolic.factorize_numeric_lu(lu, a, Par::Seq, stack, Default::default()).map(|_| ())
            }
        };
        match result {
            Ok(()) => {}
            // `index` is the elimination step, whose column is q[index].
            Err(LuError::SymbolicSingular { index }) => return Err(LuFailure::Singular { column: q[index] }),
            Err(LuError::Generic(e)) => panic!("faer numeric LU factorisation failed: {e:?}"),
        }

        let tolerance = self.pivot_tolerance;
        match &mut self.factors {
            Factors::Simplicial { lu, .. } => {
                // faer picks the largest candidate as the pivot but never rejects a tiny one;
                // the pivot of elimination step j is the diagonal entry of column j of U.
                let u = lu.u_factor_unsorted();
                for (j, &column) in q.iter().enumerate() {
                    let rows = u.row_idx_of_col_raw(j);
                    let vals = u.val_of_col(j);
                    // faer stores the diagonal last in its column; search in case that changes.
                    let pivot = match rows.last() {
                        Some(&i) if i == j => vals[vals.len() - 1],
                        _ => rows.iter().zip(vals).find(|(&i, _)| i == j).map_or(0.0, |(_, &v)| v),
                    };
                    if !(pivot.is_finite() && pivot.abs() > tolerance * self.col_max[column]) {
                        return Err(LuFailure::Singular { column });
                    }
                }
            }
            Factors::Supernodal { lu, probe_rhs, probe, row_scale } => {
                // ||A D||_inf with D = diag(1 / col_max).
                row_scale.fill(0.0);
                for j in 0..n {
                    let range = self.col_ptr[j]..self.col_ptr[j + 1];
                    let inv = if self.col_max[j] > 0.0 { 1.0 / self.col_max[j] } else { 0.0 };
                    for (&i, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                        row_scale[i] += v.abs() * inv;
                    }
                }
                let ad_norm = row_scale.iter().fold(0.0_f64, |m, &v| m.max(v));
                probe.copy_from_slice(probe_rhs);
                let lu_ref = LuRef::new_unchecked(&self.symbolic, lu);
                lu_ref.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(probe, n, 1),
                    Par::Seq,
                    MemStack::new(&mut self.solve_mem),
                );
                // D^{-1} x, and its largest entry.
                let mut worst = (0, 0.0_f64);
                for (j, (x, &c)) in probe.iter().zip(&self.col_max).enumerate() {
                    let y = (x * c).abs();
                    if !y.is_finite() {
                        return Err(LuFailure::Singular { column: j });
                    }
                    if y > worst.1 {
                        worst = (j, y);
                    }
                }
                let z_norm = probe_rhs.iter().fold(0.0_f64, |m, &v| m.max(v.abs()));
                // Singular unless kappa * tau < 1 (also when the product is NaN).
                let well_conditioned = ad_norm * worst.1 * tolerance < z_norm;
                if n > 0 && !well_conditioned {
                    return Err(LuFailure::Singular { column: worst.0 });
                }
            }
        }

        // faer's factors passed the singularity test: record its pivot sequence for the
        // refactorisations that follow, and use the refactorised factors at once (same pivot
        // sequence, so they pass; if not, faer's factors serve this time).
        if let (Some(re), Factors::Simplicial { row_perm, row_perm_inv, .. }) = (self.refactor.as_mut(), &self.factors)
        {
            if re.record(&self.col_ptr, &self.row_idx, q, row_perm, row_perm_inv) {
                self.refactored = re.numeric(
                    &self.col_ptr,
                    values,
                    &mut self.col_max,
                    Self::REFACTOR_PIVOT_THRESHOLD,
                    self.pivot_tolerance,
                );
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
        if self.refactored {
            if let Some(re) = self.refactor.as_mut() {
                re.solve_in_place(rhs);
                return;
            }
        }
        let n = self.n;
        let rhs = MatMut::from_column_major_slice_mut(rhs, n, 1);
        let stack = MemStack::new(&mut self.solve_mem);
        match &self.factors {
            Factors::Simplicial { lu, row_perm, row_perm_inv } => {
                let row_perm = PermRef::<'_, usize>::new_checked(row_perm, row_perm_inv, n);
                lu.solve_in_place_with_conj(row_perm, self.symbolic.col_perm(), Conj::No, rhs, Par::Seq, stack);
            }
            Factors::Supernodal { lu, .. } => {
                LuRef::new_unchecked(&self.symbolic, lu).solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
            }
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Both variants, forced, whatever faer's heuristic would pick.
    const VARIANTS: [SupernodalThreshold; 2] =
        [SupernodalThreshold::FORCE_SIMPLICIAL, SupernodalThreshold::FORCE_SUPERNODAL];

    fn lu_with(pattern: &Pattern, variant: SupernodalThreshold) -> SparseLu {
        let lu = SparseLu::with_supernodal_threshold(pattern, variant).unwrap();
        assert_eq!(lu.is_supernodal(), variant == SupernodalThreshold::FORCE_SUPERNODAL);
        lu
    }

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
        for (j, sum) in col_sum.iter_mut().enumerate() {
            let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
            for (&i, v) in pattern.row_idx[range.clone()].iter().zip(&values[range]) {
                row_sum[i] += v.abs();
                *sum += v.abs();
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
        for variant in VARIANTS {
            for &(n, per_col) in &[(1, 0), (2, 1), (10, 2), (57, 3), (200, 4)] {
                let (pattern, diag) = random_pattern(n, per_col, &mut rng);
                let values = dominant_values(&pattern, &diag, &mut rng);
                let mut lu = lu_with(&pattern, variant);
                lu.factorize(&values).unwrap();
                let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
                let mut x = b.clone();
                lu.solve_in_place(&mut x);
                let reference = dense_solve(&dense(&pattern, &values), &b);
                let err = rel_err(&x, &reference);
                assert!(err < 1e-10, "{variant:?}, n = {n}: {err}");
            }
        }
    }

    #[test]
    fn refactorizing_the_same_pattern_gives_each_solution() {
        let mut rng = Rng::new(11);
        let n = 80;
        let (pattern, diag) = random_pattern(n, 3, &mut rng);
        for variant in VARIANTS {
            let mut lu = lu_with(&pattern, variant);
            let mut checked = 0;
            for round in 0..8 {
                let mut values = dominant_values(&pattern, &diag, &mut rng);
                if round % 2 == 1 {
                    // Weaken the diagonal so that partial pivoting picks other rows too.
                    for &k in &diag {
                        values[k] *= 0.05;
                    }
                }
                let a = dense(&pattern, &values);
                if a.clone().svd(false, false).singular_values.min() < 1e-6 {
                    continue;
                }
                lu.factorize(&values).unwrap();
                // Several right-hand sides per factorisation.
                for _ in 0..3 {
                    let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
                    let mut x = b.clone();
                    lu.solve_in_place(&mut x);
                    let err = rel_err(&x, &dense_solve(&a, &b));
                    assert!(err < 1e-10, "{variant:?}, round {round}: {err}");
                }
                checked += 1;
            }
            assert!(checked >= 6, "{variant:?}: only {checked} rounds checked");
        }
    }

    #[test]
    fn automatic_variant_follows_the_fill() {
        // A small network factorises with little fill: simplicial.
        let mut rng = Rng::new(2);
        let net = Network::random(20, 8, false, &mut rng);
        assert!(!SparseLu::new(&net.pattern).unwrap().is_supernodal());
        // A dense 200 x 200 pattern: supernodal.
        let n = 200;
        let entries: Vec<_> = (0..n).flat_map(|j| (0..n).map(move |i| (i, j))).collect();
        let (pattern, _) = Pattern::from_entries(n, &entries);
        let mut lu = SparseLu::new(&pattern).unwrap();
        assert!(lu.is_supernodal());
        let values: Vec<f64> =
            (0..pattern.nnz()).map(|k| rng.signed() + if k % (n + 1) == 0 { 3.0 } else { 0.0 }).collect();
        lu.factorize(&values).unwrap();
        let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
        let mut x = b.clone();
        lu.solve_in_place(&mut x);
        assert!(rel_err(&x, &dense_solve(&dense(&pattern, &values), &b)) < 1e-10);
    }

    #[test]
    fn column_scaling_does_not_trigger_the_singularity_test() {
        // Unknowns in wildly different units: columns scaled by 1e-12 .. 1e12. The test is
        // relative to each column, so the matrix is as regular as the unscaled one.
        let mut rng = Rng::new(19);
        let n = 40;
        let (pattern, diag) = random_pattern(n, 3, &mut rng);
        let mut values = dominant_values(&pattern, &diag, &mut rng);
        for j in 0..n {
            let scale = 10f64.powi((j as i32 % 25) - 12);
            for v in &mut values[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                *v *= scale;
            }
        }
        for variant in VARIANTS {
            let mut lu = lu_with(&pattern, variant);
            lu.factorize(&values).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            // Compare the residual, the solution spans 24 orders of magnitude.
            let a = dense(&pattern, &values);
            let r = &a * DVector::from_column_slice(&x) - DVector::from_column_slice(&b);
            assert!(r.amax() < 1e-12, "{variant:?}: residual {}", r.amax());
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
        pub(crate) branch_slots: Vec<BranchSlots>,
    }

    /// Where a branch's Jacobian entries live in the value array.
    pub(crate) struct BranchSlots {
        /// The branch's two nodes (`None` for the reference node).
        pub(crate) ends: [Option<BranchEnd>; 2],
        /// Slot of `d r_b / d q_b` (always 1).
        pub(crate) diag: usize,
    }

    #[derive(Clone, Copy)]
    pub(crate) struct BranchEnd {
        /// The node's pressure unknown.
        pub(crate) unknown: usize,
        /// Slot of `A[v, b]` in the flow-balance row of the node.
        pub(crate) balance: usize,
        /// Slot of `d r_b / d p_v` in the branch-law row.
        pub(crate) law: usize,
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
            let branch_slots = branches
                .iter()
                .map(|&(from, to)| {
                    let mut end = |v: usize| {
                        unknown(v).map(|p| BranchEnd {
                            unknown: p,
                            balance: next.next().unwrap(),
                            law: next.next().unwrap(),
                        })
                    };
                    let ends = [end(from), end(to)];
                    BranchSlots { ends, diag: next.next().unwrap() }
                })
                .collect();
            Network { np, branches, pattern, branch_slots }
        }

        /// Jacobian values for branch conductances `dg/d(dp)`.
        pub(crate) fn jacobian(&self, conductance: &[f64]) -> Vec<f64> {
            let mut values = vec![0.0; self.pattern.nnz()];
            for (slots, g) in self.branch_slots.iter().zip(conductance) {
                for (end, sign) in slots.ends.iter().zip([1.0, -1.0]) {
                    if let Some(end) = end {
                        values[end.balance] += sign;
                        values[end.law] -= g * sign;
                    }
                }
                values[slots.diag] += 1.0;
            }
            values
        }
    }

    #[test]
    fn saddle_point_with_zero_diagonal_block() {
        let mut rng = Rng::new(3);
        for variant in VARIANTS {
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
                let mut lu = lu_with(pattern, variant);
                lu.factorize(&values).unwrap();
                let b: Vec<f64> = (0..pattern.n).map(|_| rng.signed()).collect();
                let mut x = b.clone();
                lu.solve_in_place(&mut x);
                let err = rel_err(&x, &dense_solve(&a, &b));
                assert!(err < 1e-10, "{variant:?}, nodes = {nodes}: {err}");
            }
        }
    }

    #[test]
    fn floating_network_is_singular() {
        // Without a pressure reference the pressures are defined up to a constant.
        let mut rng = Rng::new(5);
        let net = Network::random(12, 4, true, &mut rng);
        let values = net.jacobian(&vec![1.0; net.branches.len()]);
        for variant in VARIANTS {
            let mut lu = lu_with(&net.pattern, variant);
            match lu.factorize(&values) {
                Err(SolveError::Singular { unknown }) => {
                    // The supernodal probe points along the null vector: a pressure.
                    if variant == SupernodalThreshold::FORCE_SUPERNODAL {
                        let j: usize = unknown.strip_prefix("unknown ").unwrap().parse().unwrap();
                        assert!(j < net.np, "{unknown}");
                    }
                }
                other => panic!("{variant:?}: expected Singular, got {other:?}"),
            }
        }
    }

    /// A random pattern whose rows `a` and `b` have the same structure and the same values.
    fn identical_rows(n: usize, a: usize, b: usize, rng: &mut Rng) -> (Pattern, Vec<f64>) {
        let (pattern, _) = random_pattern(n, 3, rng);
        let mut entries = Vec::new();
        for j in 0..n {
            for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                entries.push((i, j));
                if i == a {
                    entries.push((b, j));
                }
                if i == b {
                    entries.push((a, j));
                }
            }
        }
        let (pattern, _) = Pattern::from_entries(n, &entries);
        let mut values: Vec<f64> = (0..pattern.nnz()).map(|_| rng.signed()).collect();
        for j in 0..n {
            let start = pattern.col_ptr[j];
            let rows = &pattern.row_idx[start..pattern.col_ptr[j + 1]];
            if let (Ok(ka), Ok(kb)) = (rows.binary_search(&a), rows.binary_search(&b)) {
                values[start + kb] = values[start + ka];
            }
        }
        (pattern, values)
    }

    #[test]
    fn identical_rows_are_singular() {
        let mut rng = Rng::new(13);
        for variant in VARIANTS {
            for (n, a, b) in [(2, 0, 1), (30, 4, 17), (100, 3, 90)] {
                let (pattern, values) = identical_rows(n, a, b, &mut rng);
                let mut lu = lu_with(&pattern, variant);
                match lu.factorize(&values) {
                    Err(SolveError::Singular { unknown }) => {
                        assert!(unknown.starts_with("unknown "))
                    }
                    other => panic!("{variant:?}, n = {n}: expected Singular, got {other:?}"),
                }
                // Not a panic, and the factors are not used afterwards.
                assert!(!lu.factorized);
            }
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
        let values: Vec<f64> = entries.iter().map(|&(i, j)| a[(i, j)]).collect();
        for variant in VARIANTS {
            let mut lu = lu_with(&pattern, variant);
            assert!(matches!(lu.factorize(&values), Err(SolveError::Singular { .. })), "{variant:?}");
            // A tolerance of zero only catches exact zeros and non-finite results: this
            // matrix may pass, and an inconsistent right-hand side then gives garbage.
            lu.set_pivot_tolerance(0.0);
            if lu.factorize(&values).is_ok() {
                let mut x = vec![0.0; n];
                x[5] = 1.0;
                lu.solve_in_place(&mut x);
                assert!(x.iter().any(|v| !v.is_finite() || v.abs() > 1e8), "{x:?}");
            }
        }
    }

    #[test]
    fn structurally_singular_and_non_finite() {
        for variant in VARIANTS {
            // Column 1 is empty.
            let (pattern, _) = Pattern::from_entries(3, &[(0, 0), (1, 0), (2, 2), (1, 2)]);
            let mut lu = lu_with(&pattern, variant);
            assert!(matches!(lu.factorize(&[1.0, 2.0, 3.0, 4.0]), Err(SolveError::Singular { .. })), "{variant:?}");

            let (pattern, _) = Pattern::from_entries(2, &[(0, 0), (1, 1), (0, 1)]);
            let mut lu = lu_with(&pattern, variant);
            // values order: (0,0), (0,1), (1,1)
            match lu.factorize(&[1.0, f64::NAN, 1.0]) {
                Err(SolveError::NonFinite { what: "matrix", place }) => {
                    assert_eq!(place, "row 0, with respect to unknown 1")
                }
                other => panic!("expected NonFinite, got {other:?}"),
            }
            // A failure leaves no usable factors, a success restores them.
            lu.factorize(&[2.0, 1.0, 4.0]).unwrap();
            let mut x = vec![3.0, 4.0];
            lu.solve_in_place(&mut x);
            assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 1.0).abs() < 1e-15);
        }
        // With the simplicial variant the empty column is the one reported.
        let (pattern, _) = Pattern::from_entries(3, &[(0, 0), (1, 0), (2, 2), (1, 2)]);
        let mut lu = lu_with(&pattern, SupernodalThreshold::FORCE_SIMPLICIAL);
        assert_eq!(lu.factorize(&[1.0, 2.0, 3.0, 4.0]), Err(SolveError::Singular { unknown: "unknown 1".into() }));
    }

    #[test]
    fn singular_then_regular_values_recover() {
        for variant in VARIANTS {
            let (pattern, _) = Pattern::from_entries(2, &[(0, 0), (1, 0), (0, 1), (1, 1)]);
            let mut lu = lu_with(&pattern, variant);
            assert!(matches!(lu.factorize(&[1.0, 2.0, 2.0, 4.0]), Err(SolveError::Singular { .. })));
            lu.factorize(&[0.0, 1.0, 1.0, 0.0]).unwrap(); // needs a row exchange
            let mut x = vec![5.0, 7.0];
            lu.solve_in_place(&mut x);
            assert_eq!(x, vec![7.0, 5.0]);
        }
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
        for variant in VARIANTS {
            let mut lu = SparseLu::with_supernodal_threshold(&pattern, variant).unwrap();
            lu.factorize(&[]).unwrap();
            lu.solve_in_place(&mut []);
        }
    }

    /// Counts the allocations of the current thread (tests run on several threads).
    struct CountingAlloc;

    thread_local! {
        static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    fn count_allocation() {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
    }

    unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
        unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
            count_allocation();
            unsafe { std::alloc::System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
            unsafe { std::alloc::System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
            count_allocation();
            unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static COUNTING_ALLOC: CountingAlloc = CountingAlloc;

    fn allocations() -> usize {
        ALLOCATIONS.with(|c| c.get())
    }

    fn faer_only(pattern: &Pattern) -> SparseLu {
        let mut lu = SparseLu::new(pattern).unwrap();
        lu.set_refactorization(false);
        assert!(!lu.uses_refactorization());
        lu
    }

    fn counts(lu: &SparseLu) -> (usize, usize) {
        let re = lu.refactor.as_ref().expect("refactorisation in use");
        (re.refactorizations, re.fallbacks)
    }

    /// Factorises with both `lu` and `reference` (faer only), solves two right-hand sides and
    /// checks both against the dense solve and each other.
    fn check_against_faer_and_dense(
        lu: &mut SparseLu,
        reference: &mut SparseLu,
        pattern: &Pattern,
        values: &[f64],
        rng: &mut Rng,
        what: &str,
    ) {
        lu.factorize(values).unwrap();
        reference.factorize(values).unwrap();
        let a = dense(pattern, values);
        for _ in 0..2 {
            let b: Vec<f64> = (0..pattern.n).map(|_| rng.signed()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let mut y = b.clone();
            reference.solve_in_place(&mut y);
            let dense_x = dense_solve(&a, &b);
            let err = rel_err(&x, &dense_x);
            assert!(err < 1e-10, "{what}: refactorised vs dense {err}");
            let err = rel_err(&x, &y);
            assert!(err < 1e-10, "{what}: refactorised vs faer {err}");
        }
    }

    #[test]
    fn small_simplicial_systems_refactorize_by_default() {
        let mut rng = Rng::new(23);
        let net = Network::random(20, 8, false, &mut rng);
        assert!(SparseLu::new(&net.pattern).unwrap().uses_refactorization());
        let (pattern, _) = random_pattern(SparseLu::REFACTOR_MAX_DIM + 1, 1, &mut rng);
        let lu = SparseLu::new(&pattern).unwrap();
        assert!(lu.is_supernodal() || !lu.uses_refactorization());
        let lu = lu_with(&net.pattern, SupernodalThreshold::FORCE_SUPERNODAL);
        assert!(!lu.uses_refactorization());
    }

    #[test]
    fn refactorization_of_random_nonsymmetric_systems() {
        let mut rng = Rng::new(29);
        for &(n, per_col) in &[(1, 0), (2, 1), (10, 2), (57, 3), (110, 3), (300, 2)] {
            let (pattern, diag) = random_pattern(n, per_col, &mut rng);
            let mut lu = SparseLu::new(&pattern).unwrap();
            assert!(lu.uses_refactorization(), "n = {n}");
            let mut reference = faer_only(&pattern);
            let base = dominant_values(&pattern, &diag, &mut rng);
            let mut rounds = 0;
            for round in 0..12 {
                // Values drift around the first ones, by up to 20 % per entry; every third
                // round the diagonal is weakened so that other pivots would be chosen.
                let mut values: Vec<f64> = base.iter().map(|v| v * (1.0 + 0.2 * rng.signed())).collect();
                if round % 3 == 2 {
                    for &k in &diag {
                        values[k] *= 0.05;
                    }
                }
                if dense(&pattern, &values).svd(false, false).singular_values.min() < 1e-6 {
                    continue;
                }
                let what = format!("n = {n}, round {round}");
                check_against_faer_and_dense(&mut lu, &mut reference, &pattern, &values, &mut rng, &what);
                rounds += 1;
            }
            assert!(rounds >= 8, "n = {n}: only {rounds} rounds");
            let (refactorizations, _) = counts(&lu);
            assert!(refactorizations >= 4, "n = {n}: {refactorizations} refactorisations");
        }
    }

    #[test]
    fn refactorization_of_saddle_point_networks() {
        let mut rng = Rng::new(31);
        for &(nodes, extra) in &[(2, 0), (5, 2), (20, 8), (30, 25), (60, 50), (120, 60)] {
            let net = Network::random(nodes, extra, false, &mut rng);
            let pattern = &net.pattern;
            let mut lu = SparseLu::new(pattern).unwrap();
            assert!(lu.uses_refactorization());
            let mut reference = faer_only(pattern);
            let mut conductance: Vec<f64> = net.branches.iter().map(|_| 0.1 + rng.unit() * 10.0).collect();
            for round in 0..10 {
                // A Newton solve or a time step: conductances drift by a few per cent.
                for g in &mut conductance {
                    *g *= 1.0 + 0.05 * rng.signed();
                }
                let values = net.jacobian(&conductance);
                let what = format!("nodes = {nodes}, round {round}");
                check_against_faer_and_dense(&mut lu, &mut reference, pattern, &values, &mut rng, &what);
            }
            let (refactorizations, fallbacks) = counts(&lu);
            assert_eq!(refactorizations + fallbacks, 9, "nodes = {nodes}");
            assert!(refactorizations >= 5, "nodes = {nodes}: {refactorizations}");
        }
    }

    #[test]
    fn drift_that_destabilises_the_pivot_falls_back_to_faer() {
        // Column 0 is (a, 1): with a = 2 faer pivots on row 0; a = 0.01 makes that pivot
        // 1 % of its column, below the threshold, and faer must pivot on row 1.
        let (pattern, _) = Pattern::from_entries(2, &[(0, 0), (1, 0), (0, 1), (1, 1)]);
        let mut lu = SparseLu::new(&pattern).unwrap();
        let mut rng = Rng::new(37);
        let mut reference = faer_only(&pattern);
        // values order: (0,0), (1,0), (0,1), (1,1)
        for (a, expect) in [(2.0, (0, 0)), (1.5, (1, 0)), (0.01, (1, 1)), (0.02, (2, 1))] {
            let values = [a, 1.0, 1.0, -1.0];
            check_against_faer_and_dense(&mut lu, &mut reference, &pattern, &values, &mut rng, &format!("a = {a}"));
            assert_eq!(counts(&lu), expect, "a = {a}");
            assert!(lu.refactored, "a = {a}: the refactorised factors serve the solve");
        }
        // The same on a network: conductances that change by orders of magnitude.
        let net = Network::random(40, 20, false, &mut rng);
        let mut lu = SparseLu::new(&net.pattern).unwrap();
        let mut reference = faer_only(&net.pattern);
        for round in 0..6 {
            let conductance: Vec<f64> = net.branches.iter().map(|_| 10f64.powf(1.5 * rng.signed())).collect();
            let values = net.jacobian(&conductance);
            let what = format!("wild round {round}");
            check_against_faer_and_dense(&mut lu, &mut reference, &net.pattern, &values, &mut rng, &what);
        }
        assert!(counts(&lu).1 >= 1, "{:?}: no fallback", counts(&lu));
    }

    #[test]
    fn singular_values_after_refactorizations_are_reported_as_faer_reports_them() {
        let mut rng = Rng::new(41);
        for (n, a, b) in [(2, 0, 1), (30, 4, 17), (100, 3, 90)] {
            let (pattern, singular) = identical_rows(n, a, b, &mut rng);
            let regular: Vec<f64> = singular.iter().map(|v| v + 0.3 * rng.signed()).collect();
            if dense(&pattern, &regular).svd(false, false).singular_values.min() < 1e-6 {
                continue;
            }
            let mut lu = SparseLu::new(&pattern).unwrap();
            let mut reference = faer_only(&pattern);
            for _ in 0..3 {
                check_against_faer_and_dense(
                    &mut lu,
                    &mut reference,
                    &pattern,
                    &regular,
                    &mut rng,
                    &format!("n = {n}"),
                );
            }
            let expected = reference.factorize(&singular);
            assert!(matches!(expected, Err(SolveError::Singular { .. })), "n = {n}");
            assert_eq!(lu.factorize(&singular), expected, "n = {n}");
            assert!(!lu.factorized);
            // Non-finite values are reported before any refactorisation.
            let mut bad = regular.clone();
            bad[pattern.nnz() / 2] = f64::INFINITY;
            assert_eq!(lu.factorize(&bad), reference.factorize(&bad), "n = {n}");
            assert!(matches!(lu.factorize(&bad), Err(SolveError::NonFinite { .. })));
            // And back.
            check_against_faer_and_dense(
                &mut lu,
                &mut reference,
                &pattern,
                &regular,
                &mut rng,
                &format!("n = {n}, after"),
            );
        }
    }

    #[test]
    fn refactorization_does_not_allocate() {
        let mut rng = Rng::new(43);
        let net = Network::random(60, 40, false, &mut rng);
        let mut lu = SparseLu::new(&net.pattern).unwrap();
        let mut conductance: Vec<f64> = net.branches.iter().map(|_| 1.0 + rng.unit()).collect();
        let mut values = net.jacobian(&conductance);
        lu.factorize(&values).unwrap();
        let mut x = vec![0.0; net.pattern.n];
        let before = allocations();
        for _ in 0..20 {
            for (g, slots) in conductance.iter_mut().zip(&net.branch_slots) {
                let old = *g;
                *g *= 1.0 + 0.01 * rng.signed();
                for (end, sign) in slots.ends.iter().zip([1.0, -1.0]) {
                    if let Some(end) = end {
                        values[end.law] -= (*g - old) * sign;
                    }
                }
            }
            lu.factorize(&values).unwrap();
            x.iter_mut().for_each(|v| *v = 1.0);
            lu.solve_in_place(&mut x);
        }
        let allocated = allocations() - before;
        assert_eq!(counts(&lu), (20, 0));
        assert_eq!(allocated, 0, "{allocated} allocations in 20 refactorisations");
        // The check itself works: faer's factorisation allocates.
        let before = allocations();
        let mut reference = faer_only(&net.pattern);
        reference.factorize(&values).unwrap();
        assert!(allocations() > before);
    }
}
