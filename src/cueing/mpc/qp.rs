//! The condensed quadratic programme of one channel over the receding horizon.
//!
//! On the prediction grid (step `h`, `N` steps) the discrete model is
//! `z_{k+1} = A_d z_k + B_d u_k + E_d r_k`, so every predicted state is affine in the stacked
//! controls `U = [u_0 … u_{N−1}]`: `Z = S_z z_0 + S_u U + S_r R`. With cost outputs
//! `y_k = C_y z_k` (weights `W_y`), control weights `W_u` and control-rate weights `W_Δ`:
//!
//! ```text
//! J(U) = Σ_{k=1..N} h·y_kᵀ W_y y_k + Σ_{k=0..N−1} h·u_kᵀ W_u u_k
//!      + Σ_{k=0..N−1} h·((u_k − u_{k−1})/h)ᵀ W_Δ ((u_k − u_{k−1})/h),   u_{−1} = last applied
//!      = ½ Uᵀ P U + qᵀ U + const,
//! subject to  |c_j·z_k| ≤ b_j  (k = 1..N, every state bound j),  |u_k,i| ≤ u_max,i.
//! ```
//!
//! `P` and the constraint matrix are fixed for a channel; each solve only changes `q` and
//! the right-hand sides, `q = F_z z_0 + F_r R + F_u u_{−1}` and `b = b_0 − G_z z_0 − G_r R`.

use super::model::{ChannelModel, DiscreteModel};
use nalgebra::{DMatrix, DVector};

/// The fixed matrices of one channel's condensed QP.
#[derive(Debug, Clone)]
pub struct CondensedQp {
    /// Grid steps N.
    pub steps: usize,
    /// Controls per step n_u.
    pub controls: usize,
    /// Reference inputs per step n_r.
    pub references: usize,
    /// Hessian P (N·n_u square, symmetric positive definite).
    pub p: DMatrix<f64>,
    /// `∂q/∂z_0`.
    pub f_z: DMatrix<f64>,
    /// `∂q/∂R`.
    pub f_r: DMatrix<f64>,
    /// `∂q/∂u_{−1}`.
    pub f_u: DMatrix<f64>,
    /// Inequality matrix `A_in U ≤ b` (state bounds above and below, then control bounds).
    pub a_in: DMatrix<f64>,
    /// Constant part of `b`.
    pub b0: DVector<f64>,
    /// `−∂b/∂z_0`.
    pub g_z: DMatrix<f64>,
    /// `−∂b/∂R`.
    pub g_r: DMatrix<f64>,
}

impl CondensedQp {
    /// Condense `model` discretised for the grid step `grid_s` over `steps` steps.
    pub fn new(model: &ChannelModel, grid: &DiscreteModel, grid_s: f64, steps: usize) -> Self {
        let (nz, nu, nr) = (model.states(), model.controls(), model.references());
        let n = steps;
        // Predicted states z_k (k = 1..N): S_z (N·nz × nz), S_u (N·nz × N·nu), S_r.
        let mut s_z = DMatrix::zeros(n * nz, nz);
        let mut s_u = DMatrix::zeros(n * nz, n * nu);
        let mut s_r = DMatrix::zeros(n * nz, n * nr);
        let mut powers = vec![DMatrix::<f64>::identity(nz, nz)];
        for k in 1..=n {
            powers.push(&grid.a * &powers[k - 1]);
        }
        for k in 1..=n {
            s_z.view_mut(((k - 1) * nz, 0), (nz, nz))
                .copy_from(&powers[k]);
            for j in 0..k {
                let ap = &powers[k - 1 - j];
                s_u.view_mut(((k - 1) * nz, j * nu), (nz, nu))
                    .copy_from(&(ap * &grid.b));
                s_r.view_mut(((k - 1) * nz, j * nr), (nz, nr))
                    .copy_from(&(ap * &grid.e));
            }
        }
        // Cost outputs: Y = C̄ Z.
        let ny = model.cost_c.nrows();
        let mut c_bar = DMatrix::zeros(n * ny, n * nz);
        let mut w_bar = DVector::zeros(n * ny);
        for k in 0..n {
            c_bar
                .view_mut((k * ny, k * nz), (ny, nz))
                .copy_from(&model.cost_c);
            for i in 0..ny {
                w_bar[k * ny + i] = grid_s * model.cost_w[i];
            }
        }
        let y_u = &c_bar * &s_u;
        let y_z = &c_bar * &s_z;
        let y_r = &c_bar * &s_r;
        let wy_u = DMatrix::from_diagonal(&w_bar) * &y_u;
        // Control and control-rate weights; D maps U to the differences (u_0 − u_{−1} has
        // u_{−1} moved into q).
        let mut w_u = DVector::zeros(n * nu);
        let mut w_d = DVector::zeros(n * nu);
        let mut d = DMatrix::<f64>::identity(n * nu, n * nu);
        for k in 0..n {
            for i in 0..nu {
                w_u[k * nu + i] = grid_s * model.control_w[i];
                w_d[k * nu + i] = model.control_rate_w[i] / grid_s;
                if k > 0 {
                    d[(k * nu + i, (k - 1) * nu + i)] = -1.0;
                }
            }
        }
        let wd_d = DMatrix::from_diagonal(&w_d) * &d;
        let mut p = (y_u.transpose() * &wy_u + d.transpose() * &wd_d) * 2.0;
        for i in 0..n * nu {
            p[(i, i)] += 2.0 * w_u[i] + 1e-9;
        }
        let p = (&p + p.transpose()) * 0.5;
        let f_z = wy_u.transpose() * &y_z * 2.0;
        let f_r = wy_u.transpose() * &y_r * 2.0;
        // q from the first difference: −2 Dᵀ W_Δ e_0 u_{−1}.
        let mut e0 = DMatrix::zeros(n * nu, nu);
        for i in 0..nu {
            e0[(i, i)] = 1.0;
        }
        let f_u = -(wd_d.transpose() * e0) * 2.0;
        // Inequalities.
        let nb = model.state_bounds.len();
        let rows = 2 * n * nb + 2 * n * nu;
        let mut a_in = DMatrix::zeros(rows, n * nu);
        let mut b0 = DVector::zeros(rows);
        let mut g_z = DMatrix::zeros(rows, nz);
        let mut g_r = DMatrix::zeros(rows, n * nr);
        let mut row = 0;
        for k in 0..n {
            for sb in &model.state_bounds {
                let c = sb.row.transpose();
                let cu = &c * s_u.rows(k * nz, nz);
                let cz = &c * s_z.rows(k * nz, nz);
                let cr = &c * s_r.rows(k * nz, nz);
                for sign in [1.0, -1.0] {
                    a_in.set_row(row, &(&cu * sign));
                    g_z.set_row(row, &(&cz * sign));
                    g_r.set_row(row, &(&cr * sign));
                    b0[row] = sb.bound;
                    row += 1;
                }
            }
        }
        for j in 0..n * nu {
            for sign in [1.0, -1.0] {
                a_in[(row, j)] = sign;
                b0[row] = model.control_max[j % nu];
                row += 1;
            }
        }
        CondensedQp {
            steps: n,
            controls: nu,
            references: nr,
            p,
            f_z,
            f_r,
            f_u,
            a_in,
            b0,
            g_z,
            g_r,
        }
    }

    /// Linear cost `q` for the initial state, the stacked reference and the last control.
    pub fn linear_cost(
        &self,
        z0: &DVector<f64>,
        reference: &DVector<f64>,
        u_prev: &DVector<f64>,
    ) -> DVector<f64> {
        &self.f_z * z0 + &self.f_r * reference + &self.f_u * u_prev
    }

    /// Right-hand side `b` of `A_in U ≤ b`.
    pub fn bounds(&self, z0: &DVector<f64>, reference: &DVector<f64>) -> DVector<f64> {
        &self.b0 - &self.g_z * z0 - &self.g_r * reference
    }
}
