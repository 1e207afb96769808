//! The workspace the MPC plans in: a conservative per-DOF box computed from the rig.
//!
//! Chosen over linearised leg-length limits about the predicted pose because a box keeps
//! the channels separate (four small QPs with simple bounds instead of one QP with six dense
//! rows per grid step), which is what keeps the solve time's p99 low; the price is that the
//! box's corners, where all DOFs are at their bounds together, must be reachable, so a
//! single DOF cannot use its full single-axis range.
//!
//! Construction: the single-axis range `r_j` of each DOF (smaller of the two directions,
//! by bisection on [`crate::platform::limits::check`], which includes the leg margin and the
//! joint-angle limits); the box half-widths `b_j = s·share_j·r_j` with the largest `s ≤ 1`
//! for which every point of the 3⁶ grid {−b, 0, +b}⁶ passes the check, times a safety
//! factor 0.97. `tests/mpc_workspace.rs` checks random poses in the box against IK.
//! The translational velocity and angular-rate bounds are lowered, if needed, so that the
//! leg speed `Σ_j |∂L_i/∂q_j| q̇_max,j` stays below 90 % of the rig's leg speed limit.

use crate::frames::Pose;
use crate::platform::Rig;
use crate::platform::kinematics::inverse;
use crate::platform::limits::check;

/// Safety factor on the box scale.
pub const BOX_SAFETY: f64 = 0.97;

/// The box and the rate scale for one rig.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WorkspaceBox {
    /// Half-widths (x, y, z in m; roll, pitch, yaw in rad).
    pub half_width: [f64; 6],
    /// Single-axis ranges of the rig (same units).
    pub single_axis: [f64; 6],
    /// Largest |∂L_i/∂q_j| over the legs at neutral (m per unit of q_j).
    pub leg_jacobian_abs_max: [[f64; 6]; 6],
}

fn along(j: usize, v: f64) -> Pose {
    let mut a = [0.0; 6];
    a[j] = v;
    Pose::from_array(a)
}

fn single_axis_range(rig: &Rig, j: usize) -> f64 {
    let mut best = f64::INFINITY;
    for sign in [1.0, -1.0] {
        // 1 m and 1 rad are outside every rig this project models.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if check(rig, &along(j, sign * mid)).is_ok() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        best = best.min(lo);
    }
    best
}

fn grid_ok(rig: &Rig, b: &[f64; 6]) -> bool {
    (0..729).all(|mut code| {
        let mut q = [0.0; 6];
        for (j, v) in q.iter_mut().enumerate() {
            *v = (code % 3) as f64 - 1.0;
            *v *= b[j];
            code /= 3;
        }
        check(rig, &Pose::from_array(q)).is_ok()
    })
}

impl WorkspaceBox {
    /// The box for `rig` with the per-DOF shares (x, y, z, roll, pitch, yaw; each ≥ 0).
    pub fn new(rig: &Rig, share: [f64; 6]) -> WorkspaceBox {
        let single_axis: [f64; 6] = std::array::from_fn(|j| single_axis_range(rig, j));
        let share = share.map(|s| {
            if s.is_finite() {
                s.clamp(0.0, 1.0)
            } else {
                0.0
            }
        });
        let at = |s: f64| -> [f64; 6] { std::array::from_fn(|j| s * share[j] * single_axis[j]) };
        let (mut lo, mut hi) = (0.0, 1.0);
        if grid_ok(rig, &at(1.0)) {
            lo = 1.0;
        } else {
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if grid_ok(rig, &at(mid)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        let half_width = at(lo * BOX_SAFETY);
        let h = 1e-6;
        let columns: [[f64; 6]; 6] = std::array::from_fn(|j| {
            let (lp, lm) = (inverse(rig, &along(j, h)), inverse(rig, &along(j, -h)));
            std::array::from_fn(|i| ((lp[i] - lm[i]) / (2.0 * h)).abs())
        });
        // Row i, column j: |∂L_i/∂q_j|.
        let jac: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| columns[j][i]));
        WorkspaceBox {
            half_width,
            single_axis,
            leg_jacobian_abs_max: jac,
        }
    }

    /// Whether `pose` is inside the box.
    pub fn contains(&self, pose: &Pose) -> bool {
        pose.to_array()
            .iter()
            .zip(self.half_width)
            .all(|(v, b)| v.abs() <= b)
    }

    /// `pose` clamped into the box (NaN → 0).
    pub fn clamp(&self, pose: &Pose) -> Pose {
        let a = pose.to_array();
        Pose::from_array(std::array::from_fn(|j| {
            if a[j].is_nan() {
                0.0
            } else {
                a[j].clamp(-self.half_width[j], self.half_width[j])
            }
        }))
    }

    /// Factor (≤ 1) by which translational velocity and angular-rate bounds `rate_max`
    /// (x, y, z in m/s; roll, pitch, yaw in rad/s) must shrink so that no leg exceeds
    /// `fraction · leg_speed_max_mps`.
    pub fn rate_scale(&self, rate_max: [f64; 6], leg_speed_max_mps: f64, fraction: f64) -> f64 {
        let worst = self
            .leg_jacobian_abs_max
            .iter()
            .map(|row| row.iter().zip(rate_max).map(|(j, v)| j * v).sum::<f64>())
            .fold(0.0, f64::max);
        if worst > 0.0 && leg_speed_max_mps.is_finite() {
            (fraction * leg_speed_max_mps / worst).min(1.0)
        } else {
            1.0
        }
    }
}
