//! The QP solver: the Goldfarb–Idnani dual active-set method of the `quadprog` crate
//! (pure Rust, dense), set up once per channel with the fixed `P` and `A`; each solve
//! changes only `q` and `b`.
//!
//! The channel QPs are small and dense (the condensed form, at most a few dozen controls),
//! which is where a dual active-set method is fastest: the Cholesky factor of `P` is
//! computed once here, so a solve starts from the unconstrained optimum `−P⁻¹q` at O(n²)
//! and then costs O(n·m) per constraint it adds to the active set — most control steps add
//! none or a few. It returns the exact optimum (no tolerance to tune, no iteration noise
//! in the plan), it reads no clock and it is deterministic. The method takes no warm start:
//! it does not need one, because its cost grows with the number of active constraints, not
//! with how far the new optimum is from the last. Measured against Clarabel (interior
//! point, the earlier solver) on the same QPs: about 40× faster per control step; the
//! README gives the numbers.
//!
//! OSQP, the other usual choice, was not taken: the `osqp` crate builds its C sources with
//! CMake (1.0 also fetches a dependency at build time), and its first-order iterations
//! leave a tolerance-sized noise in every plan.

use nalgebra::{DMatrix, DVector};

/// Why a solve gave no plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SolveFailure {
    /// The data (q or b) was not finite.
    NotFinite,
    /// `P` is not positive definite, or the sizes do not match.
    Setup,
    /// Infeasible, or more active-set changes than the limit.
    NotSolved,
}

/// One channel's solver for `min ½UᵀPU + qᵀU` s.t. `A U ≤ b`.
pub struct QpSolver {
    /// `L⁻¹` (row-major, lower triangular) with `L Lᵀ = P`; `None` if `P` is not positive
    /// definite (every solve then fails).
    l_inv: Option<Vec<f64>>,
    /// `A` in row-major order.
    a_rows: Vec<f64>,
    n: usize,
    m: usize,
    max_active_set_changes: u32,
    /// Scratch copy of `L⁻¹` (the solver overwrites it).
    work: Vec<f64>,
    /// Constraints added to the active set during the last solve.
    pub last_iterations: u32,
}

impl QpSolver {
    /// A solver for `P` (n×n, symmetric positive definite) and `A` (m×n); a solve that adds
    /// more than `max_active_set_changes` constraints to the active set counts as failed.
    pub fn new(p: &DMatrix<f64>, a: &DMatrix<f64>, max_active_set_changes: u32) -> Self {
        let n = p.nrows();
        let l_inv = (p.ncols() == n && a.ncols() == n)
            .then(|| p.clone().cholesky())
            .flatten()
            .and_then(|c| c.l().try_inverse())
            .filter(|l| l.iter().all(|v| v.is_finite()))
            .map(|l| {
                let mut rows = Vec::with_capacity(n * n);
                for r in 0..n {
                    rows.extend(l.row(r).iter().copied());
                }
                rows
            });
        let m = a.nrows();
        let mut a_rows = Vec::with_capacity(m * n);
        for r in 0..m {
            a_rows.extend(a.row(r).iter().copied());
        }
        QpSolver {
            l_inv,
            a_rows,
            n,
            m,
            max_active_set_changes: max_active_set_changes.max(1),
            work: vec![0.0; n * n],
            last_iterations: 0,
        }
    }

    /// Solve for `q` and `b`; the optimal `U`, or why there is none.
    pub fn solve(&mut self, q: &DVector<f64>, b: &DVector<f64>) -> Result<Vec<f64>, SolveFailure> {
        self.last_iterations = 0;
        if !q.iter().chain(b.iter()).all(|v| v.is_finite()) {
            return Err(SolveFailure::NotFinite);
        }
        let Some(l_inv) = &self.l_inv else {
            return Err(SolveFailure::Setup);
        };
        if q.len() != self.n || b.len() != self.m {
            return Err(SolveFailure::Setup);
        }
        self.work.copy_from_slice(l_inv);
        let solution = quadprog::solve_qp(
            &mut self.work,
            q.as_slice(),
            &self.a_rows,
            b.as_slice(),
            0,
            true,
        )
        .map_err(|_| SolveFailure::NotSolved)?;
        self.last_iterations = u32::try_from(solution.iter).unwrap_or(u32::MAX);
        if solution.iter > self.max_active_set_changes as usize
            || solution.sol.len() != self.n
            || !solution.sol.iter().all(|v| v.is_finite())
        {
            return Err(SolveFailure::NotSolved);
        }
        Ok(solution.sol)
    }
}
