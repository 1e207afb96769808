//! The QP solver: Clarabel (interior point, pure Rust), set up once per channel with the
//! fixed `P` and `A`; each solve overwrites only `q` and `b`.
//!
//! Why Clarabel and not OSQP: the `osqp` crate (1.0) builds its C sources with CMake and
//! fetches a dependency from GitHub at build time, which fails on these machines (no CMake,
//! no network); `osqp` 0.6 builds only with CMake installed. Clarabel needs no system
//! library, so the headless core still builds anywhere. An interior-point method has no
//! warm start, but its iteration count is nearly independent of the data, which keeps the
//! worst-case (p99) solve time close to the mean — see the README for measured times.
//! Clarabel reads no clock unless a time limit is set (none is), and is deterministic.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Why a solve gave no plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SolveFailure {
    /// The data (q or b) was not finite.
    NotFinite,
    /// The solver could not be set up or updated.
    Setup,
    /// The solver stopped without a solution (infeasible, iteration limit, numerical).
    NotSolved,
}

/// One channel's solver.
pub struct QpSolver {
    solver: Option<DefaultSolver<f64>>,
    n: usize,
    p: CscMatrix<f64>,
    a: CscMatrix<f64>,
    m: usize,
    settings: DefaultSettings<f64>,
    /// Interior-point iterations of the last solve.
    pub last_iterations: u32,
}

fn csc(m: &DMatrix<f64>, upper_only: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for c in 0..cols {
        let last = if upper_only { c + 1 } else { rows };
        for r in 0..last {
            let v = m[(r, c)];
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

impl QpSolver {
    /// A solver for `min ½UᵀPU + qᵀU` s.t. `A U ≤ b`, at most `max_iter` iterations.
    pub fn new(p: &DMatrix<f64>, a: &DMatrix<f64>, max_iter: u32) -> Self {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(max_iter.max(1))
            .tol_gap_abs(1e-7)
            .tol_gap_rel(1e-7)
            .tol_feas(1e-7)
            .build()
            .unwrap_or_default();
        QpSolver {
            solver: None,
            n: p.nrows(),
            p: csc(p, true),
            a: csc(a, false),
            m: a.nrows(),
            settings,
            last_iterations: 0,
        }
    }

    /// Solve for `q` and `b`; the optimal `U`, or why there is none.
    pub fn solve(&mut self, q: &DVector<f64>, b: &DVector<f64>) -> Result<Vec<f64>, SolveFailure> {
        if !q.iter().chain(b.iter()).all(|v| v.is_finite()) {
            return Err(SolveFailure::NotFinite);
        }
        let (q, b) = (q.as_slice().to_vec(), b.as_slice().to_vec());
        match &mut self.solver {
            Some(s) => {
                s.update_q(&q).map_err(|_| SolveFailure::Setup)?;
                s.update_b(&b).map_err(|_| SolveFailure::Setup)?;
            }
            None => {
                let cones = [SupportedConeT::NonnegativeConeT(self.m)];
                let s = DefaultSolver::new(&self.p, &q, &self.a, &b, &cones, self.settings.clone())
                    .map_err(|_| SolveFailure::Setup)?;
                self.solver = Some(s);
            }
        }
        let Some(s) = &mut self.solver else {
            return Err(SolveFailure::Setup);
        };
        s.solve();
        self.last_iterations = s.solution.iterations;
        match s.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved
                if s.solution.x.len() == self.n && s.solution.x.iter().all(|v| v.is_finite()) =>
            {
                Ok(s.solution.x.clone())
            }
            _ => Err(SolveFailure::NotSolved),
        }
    }
}
