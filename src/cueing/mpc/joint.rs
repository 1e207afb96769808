//! The four channels' QPs joined into one by the leg-length rows.
//!
//! Variables: the channels' block values stacked, `V = [V_surge; V_sway; V_heave; V_yaw]`.
//! Cost: the sum of the channels' costs (`P` block-diagonal, `q` stacked). Constraints: each
//! channel's own rows (velocity, per-DOF pose bounds, control bounds) on its own columns, and
//! for every grid step k = 1..N and leg i the linearised leg length of the predicted pose,
//! `lower_i ≤ L0_i + Σ_j J_ij·pose_j,k ≤ upper_i` ([`super::workspace::LegPolytope`]), where
//! `pose_j,k = u·V + z·z_0 + r·R` is affine in the variables ([`super::qp::PoseMap`]); the
//! leg rows, like the channels' state rows, at the steps of [`super::qp::constrained_steps`].

use super::qp::CondensedQp;
use super::solver::{QpSolver, SolveFailure};
use super::workspace::LegPolytope;
use nalgebra::{DMatrix, DVector};

/// The joined QP and its solver.
pub struct JointQp {
    /// Column offset and width of each channel's variables.
    columns: Vec<(usize, usize)>,
    /// Row offset and count of each channel's own rows.
    rows: Vec<(usize, usize)>,
    /// First leg row.
    leg_row0: usize,
    /// The grid steps with leg rows.
    checked: Vec<usize>,
    legs: LegPolytope,
    solver: QpSolver,
    q: DVector<f64>,
    b: DVector<f64>,
}

impl JointQp {
    /// Join `channels` with the leg rows of `legs`; a solve adding more than
    /// `max_active_set_changes` constraints fails.
    pub fn new(channels: &[&CondensedQp], legs: LegPolytope, max_active_set_changes: u32) -> Self {
        let checked: Vec<usize> = channels
            .first()
            .map_or_else(Vec::new, |c| c.checked_steps.clone());
        let mut columns = Vec::new();
        let mut rows = Vec::new();
        let (mut n, mut m) = (0, 0);
        for c in channels {
            columns.push((n, c.p.ncols()));
            rows.push((m, c.a_in.nrows()));
            n += c.p.ncols();
            m += c.a_in.nrows();
        }
        let leg_row0 = m;
        m += 2 * 6 * checked.len();
        let mut p = DMatrix::zeros(n, n);
        let mut a = DMatrix::zeros(m, n);
        for (c, (&(col, width), &(row, count))) in channels.iter().zip(columns.iter().zip(&rows)) {
            p.view_mut((col, col), (width, width)).copy_from(&c.p);
            a.view_mut((row, col), (count, width)).copy_from(&c.a_in);
        }
        for (row, &k) in checked.iter().enumerate() {
            for i in 0..6 {
                let upper = leg_row0 + 2 * (6 * row + i);
                for (c, &(col, width)) in channels.iter().zip(&columns) {
                    for map in &c.pose_maps {
                        let jij = legs.jacobian[i][map.index];
                        for v in 0..width {
                            let d = jij * map.u[(k, v)];
                            a[(upper, col + v)] += d;
                            a[(upper + 1, col + v)] -= d;
                        }
                    }
                }
            }
        }
        JointQp {
            columns,
            rows,
            leg_row0,
            checked,
            legs,
            solver: QpSolver::new(&p, &a, max_active_set_changes),
            q: DVector::zeros(n),
            b: DVector::zeros(m),
        }
    }

    /// Solve for the channels' linear costs `q_c` and right-hand sides `b_c`, with the
    /// affine part of the predicted pose from each channel's initial state `z0_c` and
    /// reference `r_c`; each channel's block values, or why there are none.
    pub fn solve(
        &mut self,
        channels: &[&CondensedQp],
        q: &[DVector<f64>],
        b: &[DVector<f64>],
        z0: &[&DVector<f64>],
        reference: &[DVector<f64>],
    ) -> Result<Vec<Vec<f64>>, SolveFailure> {
        for (c, (&(col, width), &(row, count))) in self.columns.iter().zip(&self.rows).enumerate() {
            self.q.rows_mut(col, width).copy_from(&q[c]);
            self.b.rows_mut(row, count).copy_from(&b[c]);
        }
        // The predicted pose's part that does not depend on the variables, per grid step.
        let steps = channels.first().map_or(0, |c| c.steps);
        let mut affine = vec![[0.0; 6]; steps];
        for (c, qp) in channels.iter().enumerate() {
            for map in &qp.pose_maps {
                let from_state = &map.z * z0[c] + &map.r * &reference[c];
                for (k, a) in affine.iter_mut().enumerate() {
                    a[map.index] += from_state[k];
                }
            }
        }
        for (row, &k) in self.checked.iter().enumerate() {
            for i in 0..6 {
                let l = self.legs.length(i, &affine[k]);
                let upper = self.leg_row0 + 2 * (6 * row + i);
                self.b[upper] = self.legs.upper_m[i] - l;
                self.b[upper + 1] = l - self.legs.lower_m[i];
            }
        }
        let x = self.solver.solve(&self.q, &self.b)?;
        Ok(self
            .columns
            .iter()
            .map(|&(col, width)| x[col..col + width].to_vec())
            .collect())
    }

    /// Constraints added to the active set in the last solve.
    pub fn last_iterations(&self) -> u32 {
        self.solver.last_iterations
    }
}
