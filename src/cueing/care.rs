//! Continuous algebraic Riccati equation (hand-written: no maintained crate solves it for
//! nalgebra):
//!
//! `AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q = 0`, `K = R⁻¹(BᵀP + Nᵀ)`.
//!
//! Method: the cross term is folded in (`Ã = A − BR⁻¹Nᵀ`, `Q̃ = Q − NR⁻¹Nᵀ`,
//! `G = BR⁻¹Bᵀ`); the stable invariant subspace of the Hamiltonian
//! `H = [[Ã, −G], [−Q̃, −Ãᵀ]]` is found with the matrix-sign iteration
//! `Z ← (cZ + (cZ)⁻¹)/2` (determinant scaling), `P` from `[W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁]`
//! in least squares; then Newton–Kleinman steps (Lyapunov equations solved by
//! vectorisation) polish it. The relative residual is reported and checked by the caller.

use nalgebra::DMatrix;

/// The stabilising solution of the CARE and its feedback gain.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// Stabilising solution P (symmetric).
    pub p: DMatrix<f64>,
    /// Optimal feedback gain `K = R⁻¹(BᵀP + Nᵀ)` (control `u = −Kx`).
    pub k: DMatrix<f64>,
    /// `‖residual‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖(PB+N)R⁻¹(BᵀP+Nᵀ)‖_F + ‖Q‖_F)`.
    pub relative_residual: f64,
}

fn residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r_inv: &DMatrix<f64>,
    n: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let at_p = a.transpose() * p;
    let p_a = p * a;
    let pb_n = p * b + n;
    let quad = &pb_n * r_inv * pb_n.transpose();
    let res = &at_p + &p_a - &quad + q;
    let scale = at_p.norm() + p_a.norm() + quad.norm() + q.norm();
    res.norm() / scale.max(f64::MIN_POSITIVE)
}

/// Solve `X` from `Mᵀ X + X M = −C` by vectorisation (column-major `vec`).
fn lyapunov(m: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = m.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let mt = m.transpose();
    // vec(MᵀX) = (I ⊗ Mᵀ) vec X; vec(XM) = (Mᵀ ⊗ I) vec X.
    let big = eye.kronecker(&mt) + mt.kronecker(&eye);
    let rhs = DMatrix::from_column_slice(n * n, 1, (-c).as_slice());
    let x = big.lu().solve(&rhs)?;
    Some(DMatrix::from_column_slice(n, n, x.as_slice()))
}

/// Why the CARE has no (computable) stabilising solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CareError {
    /// The control weight R cannot be inverted (a zero weight).
    #[error("R is singular (a control weight is zero)")]
    SingularR,
    /// No stabilising solution: typically a state that no weight penalises.
    #[error(
        "the Hamiltonian has eigenvalues on the imaginary axis (no stabilising solution: a mode that no weight penalises)"
    )]
    ImaginaryAxis,
    /// The matrix-sign iteration did not converge.
    #[error("matrix-sign iteration did not converge")]
    NoConvergence,
    /// The least-squares solve for P failed.
    #[error("least-squares solve for P failed: {0}")]
    LeastSquares(String),
}

/// Solve the CARE. `n` is the cross term (`None`: zero).
pub fn solve(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<CareSolution, CareError> {
    let dim = a.nrows();
    let m = b.ncols();
    let n = n.cloned().unwrap_or_else(|| DMatrix::zeros(dim, m));
    let r_inv = r.clone().try_inverse().ok_or(CareError::SingularR)?;
    let a_t = a - b * &r_inv * n.transpose();
    let q_t = q - &n * &r_inv * n.transpose();
    let g = b * &r_inv * b.transpose();

    let mut z = DMatrix::<f64>::zeros(2 * dim, 2 * dim);
    z.view_mut((0, 0), (dim, dim)).copy_from(&a_t);
    z.view_mut((0, dim), (dim, dim)).copy_from(&(-&g));
    z.view_mut((dim, 0), (dim, dim)).copy_from(&(-&q_t));
    z.view_mut((dim, dim), (dim, dim))
        .copy_from(&(-a_t.transpose()));

    let mut converged = false;
    for _ in 0..200 {
        let lu = z.clone().lu();
        let log_det: f64 = (0..2 * dim).map(|i| lu.u()[(i, i)].abs().ln()).sum();
        let inv = lu.try_inverse().ok_or(CareError::ImaginaryAxis)?;
        let c = (-log_det / (2 * dim) as f64).exp();
        let next = (&z * c + inv / c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(CareError::NoConvergence);
    }
    let w11 = z.view((0, 0), (dim, dim)).into_owned();
    let w12 = z.view((0, dim), (dim, dim)).into_owned();
    let w21 = z.view((dim, 0), (dim, dim)).into_owned();
    let w22 = z.view((dim, dim), (dim, dim)).into_owned();
    let eye = DMatrix::<f64>::identity(dim, dim);
    let mut lhs = DMatrix::<f64>::zeros(2 * dim, dim);
    lhs.view_mut((0, 0), (dim, dim)).copy_from(&w12);
    lhs.view_mut((dim, 0), (dim, dim)).copy_from(&(w22 + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * dim, dim);
    rhs.view_mut((0, 0), (dim, dim)).copy_from(&(-(w11 + &eye)));
    rhs.view_mut((dim, 0), (dim, dim)).copy_from(&(-w21));
    let mut p = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| CareError::LeastSquares(e.to_string()))?;
    p = (&p + p.transpose()) * 0.5;

    // Newton–Kleinman refinement: (Ã − GP)ᵀX + X(Ã − GP) = −(Q̃ + PGP).
    let mut best_res = residual(a, b, q, &r_inv, &n, &p);
    for _ in 0..4 {
        if best_res < 1e-14 {
            break;
        }
        let closed = &a_t - &g * &p;
        let rhs = &q_t + &p * &g * &p;
        let Some(next) = lyapunov(&closed, &rhs) else {
            break;
        };
        let next = (&next + next.transpose()) * 0.5;
        let res = residual(a, b, q, &r_inv, &n, &next);
        if res < best_res {
            best_res = res;
            p = next;
        } else {
            break;
        }
    }
    let k = &r_inv * (b.transpose() * &p + n.transpose());
    Ok(CareSolution {
        p,
        k,
        relative_residual: best_res,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_care_has_closed_form() {
        // ẋ = ax + bu, cost qx² + ru²: P = r(a + sqrt(a² + b²q/r))/b².
        let (a, b, q, r) = (0.7, 2.0, 3.0, 0.5);
        let sol = solve(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
            None,
        )
        .unwrap();
        let expected = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!((sol.p[(0, 0)] - expected).abs() < 1e-12);
        assert!(sol.relative_residual < 1e-12);
    }

    #[test]
    fn double_integrator_with_cross_term() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        let r = DMatrix::from_element(1, 1, 1.0);
        let n = DMatrix::from_row_slice(2, 1, &[0.1, 0.2]);
        let sol = solve(&a, &b, &q, &r, Some(&n)).unwrap();
        assert!(sol.relative_residual < 1e-12, "{}", sol.relative_residual);
        // Closed loop is stable.
        let cl = &a - &b * &sol.k;
        for e in cl.complex_eigenvalues().iter() {
            assert!(e.re < 0.0);
        }
    }
}
