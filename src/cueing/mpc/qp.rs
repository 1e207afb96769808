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
//!      + (z_N − Z_r r_N)ᵀ P_f (z_N − Z_r r_N)  (terminal weight, [`terminal_weight`])
//!      = ½ Uᵀ P U + qᵀ U + const,
//! subject to  |c_j·z_k| ≤ b_j  (k = 1..N, every state bound j),  |u_k,i| ≤ u_max,i.
//! ```
//!
//! Move blocking: the controls are held over blocks of grid steps that lengthen towards the
//! end of the horizon ([`block_lengths`]), `U = M V` with `M` the 0/1 expansion of the block
//! values `V`. The QP is solved for `V`: `½ Vᵀ (MᵀPM) V + (Mᵀq)ᵀ V`, the state bounds still at
//! every grid step (`A_s M V ≤ b_s`), the control bounds once per block. This cuts the
//! variables from `N·n_u` to `n_b·n_u` where the plan's far end, which is never applied, does
//! not need the grid's resolution.
//!
//! `P` and the constraint matrix are fixed for a channel; each solve only changes `q` and
//! the right-hand sides, `q = F_z z_0 + F_r R + F_u u_{−1}` and `b = b_0 − G_z z_0 − G_r R`.

use super::model::{ChannelModel, DiscreteModel};
use nalgebra::{DMatrix, DVector};

/// One pose component a channel drives, at grid steps 1..N (row k−1 for step k), affine in
/// the block values: `pose_k = u_k·V + z_k·z_0 + r_k·R`.
#[derive(Debug, Clone)]
pub struct PoseMap {
    /// Pose index (0 x, 1 y, 2 z, 3 roll, 4 pitch, 5 yaw).
    pub index: usize,
    /// `∂pose/∂V` (N × n_b·n_u).
    pub u: DMatrix<f64>,
    /// `∂pose/∂z_0` (N × n_z).
    pub z: DMatrix<f64>,
    /// `∂pose/∂R` (N × N·n_r).
    pub r: DMatrix<f64>,
}

/// The fixed matrices of one channel's condensed QP.
#[derive(Debug, Clone)]
pub struct CondensedQp {
    /// Grid steps N.
    pub steps: usize,
    /// Controls per step n_u.
    pub controls: usize,
    /// Reference inputs per step n_r.
    pub references: usize,
    /// The grid steps at which the state bounds are imposed ([`constrained_steps`]).
    pub checked_steps: Vec<usize>,
    /// Length of each control block, in grid steps (they sum to N).
    pub blocks: Vec<usize>,
    /// Hessian P of the block values (n_b·n_u square, symmetric positive definite).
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
    /// The pose components this channel drives over the horizon (for the leg rows).
    pub pose_maps: Vec<PoseMap>,
}

impl CondensedQp {
    /// Condense `model` discretised for the grid step `grid_s` over `steps` steps, the
    /// controls held over `blocks` blocks (see [`block_lengths`]).
    pub fn new(
        model: &ChannelModel,
        grid: &DiscreteModel,
        grid_s: f64,
        steps: usize,
        blocks: usize,
    ) -> Self {
        let (nz, nu, nr) = (model.states(), model.controls(), model.references());
        let n = steps;
        let lengths = block_lengths(n, blocks);
        let nb = lengths.len();
        // Expansion M (N·n_u × n_b·n_u): grid step k of block j takes the block's value.
        let mut m = DMatrix::zeros(n * nu, nb * nu);
        let mut k = 0;
        for (j, len) in lengths.iter().enumerate() {
            for _ in 0..*len {
                for i in 0..nu {
                    m[(k * nu + i, j * nu + i)] = 1.0;
                }
                k += 1;
            }
        }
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
        // Terminal cost (z_N − Z_r r_N)ᵀ P_f (z_N − Z_r r_N) ([`terminal_weight`]), r_N the
        // reference at the horizon's end (the last block of R), Z_r r_N its steady state.
        let terminal = terminal_weight(model, grid, grid_s);
        let (s_zn, s_un, s_rn) = (
            s_z.rows((n - 1) * nz, nz),
            s_u.rows((n - 1) * nz, nz),
            s_r.rows((n - 1) * nz, nz),
        );
        let mut last_reference = DMatrix::zeros(nr, n * nr);
        for i in 0..nr {
            last_reference[(i, (n - 1) * nr + i)] = 1.0;
        }
        let pf_u = &terminal.weight * s_un;
        let pf_r = &terminal.weight * (s_rn - &terminal.steady_state * &last_reference);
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
        let mut p =
            (y_u.transpose() * &wy_u + d.transpose() * &wd_d + s_un.transpose() * &pf_u) * 2.0;
        for i in 0..n * nu {
            p[(i, i)] += 2.0 * w_u[i] + 1e-9;
        }
        let p = (&p + p.transpose()) * 0.5;
        let f_z = (wy_u.transpose() * &y_z + pf_u.transpose() * s_zn) * 2.0;
        let f_r = (wy_u.transpose() * &y_r + s_un.transpose() * &pf_r) * 2.0;
        // q from the first difference: −2 Dᵀ W_Δ e_0 u_{−1}.
        let mut e0 = DMatrix::zeros(n * nu, nu);
        for i in 0..nu {
            e0[(i, i)] = 1.0;
        }
        let f_u = -(wd_d.transpose() * e0) * 2.0;
        // Onto the block values.
        let mt = m.transpose();
        let p = &mt * &p * &m;
        let p = (&p + p.transpose()) * 0.5;
        let (f_z, f_r, f_u) = (&mt * f_z, &mt * f_r, &mt * f_u);
        let s_u = &s_u * &m;
        // Inequalities.
        let n_bounds = model.state_bounds.len();
        let checked = constrained_steps(n);
        let rows = 2 * checked.len() * n_bounds + 2 * nb * nu;
        let mut a_in = DMatrix::zeros(rows, nb * nu);
        let mut b0 = DVector::zeros(rows);
        let mut g_z = DMatrix::zeros(rows, nz);
        let mut g_r = DMatrix::zeros(rows, n * nr);
        let mut row = 0;
        for &k in &checked {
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
        for j in 0..nb * nu {
            for sign in [1.0, -1.0] {
                a_in[(row, j)] = sign;
                b0[row] = model.control_max[j % nu];
                row += 1;
            }
        }
        let pose_maps = model
            .pose_rows
            .iter()
            .map(|(index, row)| {
                let c = row.transpose();
                let mut map = PoseMap {
                    index: *index,
                    u: DMatrix::zeros(n, nb * nu),
                    z: DMatrix::zeros(n, nz),
                    r: DMatrix::zeros(n, n * nr),
                };
                for k in 0..n {
                    map.u.set_row(k, &(&c * s_u.rows(k * nz, nz)));
                    map.z.set_row(k, &(&c * s_z.rows(k * nz, nz)));
                    map.r.set_row(k, &(&c * s_r.rows(k * nz, nz)));
                }
                map
            })
            .collect();
        CondensedQp {
            checked_steps: checked,
            pose_maps,
            steps: n,
            controls: nu,
            references: nr,
            blocks: lengths,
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

    /// The plan on the grid (`N·n_u`, step by step) from the block values `V`.
    pub fn expand(&self, block_values: &[f64]) -> Vec<f64> {
        let nu = self.controls;
        let mut plan = Vec::with_capacity(self.steps * nu);
        for (j, len) in self.blocks.iter().enumerate() {
            for _ in 0..*len {
                plan.extend_from_slice(&block_values[j * nu..(j + 1) * nu]);
            }
        }
        plan
    }

    /// Right-hand side `b` of `A_in U ≤ b`.
    pub fn bounds(&self, z0: &DVector<f64>, reference: &DVector<f64>) -> DVector<f64> {
        &self.b0 - &self.g_z * z0 - &self.g_r * reference
    }
}

/// Most Riccati iterations for the terminal weight (they stop once `P` changes by less than
/// 10⁻¹⁰ relative; the slowest vestibular mode, up to 30 s with the reference canals, needs a
/// few thousand 0.1 s steps).
const RICCATI_ITERATIONS: usize = 20_000;

/// The terminal cost `(z_N − Z_r r_N)ᵀ P_f (z_N − Z_r r_N)` of the horizon's last state.
#[derive(Debug, Clone)]
pub struct TerminalWeight {
    /// `P_f` (n_z × n_z): the cost-to-go of a departure from the steady state.
    pub weight: DMatrix<f64>,
    /// `Z_r` (n_z × n_r): the cheapest steady state for a constant reference.
    pub steady_state: DMatrix<f64>,
}

/// The terminal cost of a channel: the horizon ends with the infinite-horizon cost-to-go of
/// the departure of `z_N` from the steady state the held reference `r_N` calls for.
///
/// - `P_f`: the fixed point of the discrete Riccati recursion on the grid model,
///   `P ← Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA`, `Q = h·C_yᵀ W_y C_y`, `R = h·W_u` (the
///   control-rate weight left out): departures from a steady state obey the model without
///   the reference.
/// - `Z_r`: every control drives an integrator, so a steady state has `u = 0` and
///   `A z + E r = 0` (continuous model); of those, the one of least stage cost `zᵀQz`
///   (least squares on the KKT system, so the free integrator states — positions, angles —
///   are fixed by the pull-back weights).
///
/// Without it the 2 s horizon is short against the otolith's and canals' slow modes (5–30 s;
/// the default planning canals adapt over 10 s, the reference canals over 30 s):
/// the closed loop rang for a minute after a large input and a sustained cue drifted past
/// its static optimum. Zero weight if the recursion does not converge (a model without a
/// stabilising control; not one this crate builds).
pub fn terminal_weight(model: &ChannelModel, grid: &DiscreteModel, grid_s: f64) -> TerminalWeight {
    let (nz, nr) = (grid.a.nrows(), grid.e.ncols());
    let q = model.cost_c.transpose()
        * DMatrix::from_diagonal(&(&model.cost_w * grid_s))
        * &model.cost_c;
    TerminalWeight {
        weight: riccati(&grid.a, &grid.b, &q, &(&model.control_w * grid_s))
            .unwrap_or_else(|| DMatrix::zeros(nz, nz)),
        steady_state: steady_state_map(&model.a, &model.e, &q)
            .unwrap_or_else(|| DMatrix::zeros(nz, nr)),
    }
}

/// The stabilising solution of the discrete Riccati equation by its recursion from `P = Q`,
/// or `None` if it does not converge (to 10⁻¹⁰ relative) or leaves the finite numbers.
fn riccati(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r_diagonal: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    let r = DMatrix::from_diagonal(r_diagonal);
    let mut p = q.clone();
    for _ in 0..RICCATI_ITERATIONS {
        let pa = &p * a;
        let pb = &p * b;
        let inv = (&r + b.transpose() * &pb).try_inverse()?;
        let next = q + a.transpose() * &pa - a.transpose() * &pb * inv * pb.transpose() * a;
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).norm();
        p = next;
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        if change <= 1e-10 * p.norm().max(1e-300) {
            return Some(p);
        }
    }
    None
}

/// `Z_r` with `z_ss = Z_r r` the steady state of least `zᵀQz` among those with
/// `A z + E r = 0` (controls zero): the KKT system `[[2Q, Aᵀ], [A, 0]] [z; μ] = [0; −E r]`,
/// solved by least squares (SVD) because the integrators' rows of `A` are zero.
fn steady_state_map(a: &DMatrix<f64>, e: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (nz, nr) = (a.nrows(), e.ncols());
    let mut kkt = DMatrix::zeros(2 * nz, 2 * nz);
    kkt.view_mut((0, 0), (nz, nz)).copy_from(&(q * 2.0));
    kkt.view_mut((0, nz), (nz, nz)).copy_from(&a.transpose());
    kkt.view_mut((nz, 0), (nz, nz)).copy_from(a);
    let mut rhs = DMatrix::zeros(2 * nz, nr);
    rhs.view_mut((nz, 0), (nz, nr)).copy_from(&(-e));
    let solution = kkt.svd(true, true).solve(&rhs, 1e-12).ok()?;
    let map = solution.rows(0, nz).into_owned();
    map.iter().all(|v| v.is_finite()).then_some(map)
}

/// The grid steps (0-based: index k is the state after k + 1 steps) at which the state
/// bounds and the leg rows are imposed: every step of the first four, then every second to
/// the twelfth, then every fourth, and always the last. The plan's first steps, the only
/// ones applied before the next solve, are always checked; between the later checked
/// steps the blocked controls keep the trajectory smooth, and the applied pose is checked
/// again at the simulation step (see [`super::algorithm`]).
pub fn constrained_steps(steps: usize) -> Vec<usize> {
    let mut k = Vec::new();
    let mut step = 1;
    while step <= steps {
        k.push(step - 1);
        step += match step {
            0..4 => 1,
            4..12 => 2,
            _ => 4,
        };
    }
    if k.last() != Some(&(steps.saturating_sub(1))) && steps > 0 {
        k.push(steps - 1);
    }
    k
}

/// Lengths of `blocks` control blocks over `steps` grid steps: block `i` ends at grid step
/// `round(N·(i/n_b)²)`, at least one step after the previous one, so the first blocks are
/// single grid steps and the last ones long. `blocks` is clamped to 1..=N; `blocks = N`
/// gives one block per step (no blocking).
pub fn block_lengths(steps: usize, blocks: usize) -> Vec<usize> {
    let nb = blocks.clamp(1, steps.max(1));
    let mut lengths = Vec::with_capacity(nb);
    let mut end = 0;
    for i in 1..=nb {
        let ideal = (steps as f64 * (i as f64 / nb as f64).powi(2)).round() as usize;
        // Leave at least one step for each block still to come.
        let next = ideal.max(end + 1).min(steps - (nb - i));
        lengths.push(next - end);
        end = next;
    }
    lengths
}
