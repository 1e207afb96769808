//! Stewart-platform kinematics (reference sheet §5).
//!
//! Inverse: `lᵢ = t + R pᵢ − bᵢ`, `Lᵢ = |lᵢ|`, with `t = (x, y, z_neutral + z)` and
//! `R = Rz(ψ)Ry(θ)Rx(φ)` from the pose relative to neutral.
//! Forward: Newton–Raphson on `Fᵢ(q) = |lᵢ(q)| − Lᵢ` with a central-difference Jacobian,
//! from a starting pose (the previous solution or neutral).

use super::geometry::Rig;
use crate::frames::Pose;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Leg vectors (base frame) for a pose relative to neutral.
#[inline]
pub fn leg_vectors(rig: &Rig, pose: &Pose) -> [Vector3<f64>; 6] {
    leg_vectors_with_rotation(rig, pose, &pose.rotation())
}

/// [`leg_vectors`] with the pose's rotation matrix already computed.
#[inline]
pub fn leg_vectors_with_rotation(rig: &Rig, pose: &Pose, r: &Matrix3<f64>) -> [Vector3<f64>; 6] {
    let t = Vector3::new(pose.x_m, pose.y_m, rig.neutral_z_m + pose.z_m);
    std::array::from_fn(|i| t + r * rig.top_joints_m[i] - rig.base_joints_m[i])
}

/// Actuator lengths (joint to joint, m) for a pose relative to neutral.
#[inline]
pub fn inverse(rig: &Rig, pose: &Pose) -> [f64; 6] {
    leg_vectors(rig, pose).map(|l| l.norm())
}

/// Why forward kinematics found no pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ForwardError {
    /// The Jacobian is singular: the pose is at or near a singularity.
    #[error("singular Jacobian (pose near a singularity)")]
    Singular,
    /// Newton–Raphson did not converge in 50 iterations.
    #[error("forward kinematics did not converge")]
    NoConvergence,
}

/// Pose (relative to neutral) that gives `lengths`, by Newton–Raphson from `start`.
/// Errors when it does not converge to `max|F| < 1e-10 m` in 50 iterations.
pub fn forward(rig: &Rig, lengths: &[f64; 6], start: &Pose) -> Result<Pose, ForwardError> {
    let residual = |q: &SVector<f64, 6>| -> SVector<f64, 6> {
        let l = inverse(rig, &Pose::from_array((*q).into()));
        SVector::from_fn(|i, _| l[i] - lengths[i])
    };
    let mut q = SVector::<f64, 6>::from(start.to_array());
    for _ in 0..50 {
        let f = residual(&q);
        if f.amax() < 1e-10 {
            return Ok(Pose::from_array(q.into()));
        }
        let h = 1e-7;
        let mut jac = SMatrix::<f64, 6, 6>::zeros();
        for j in 0..6 {
            let mut qp = q;
            let mut qm = q;
            qp[j] += h;
            qm[j] -= h;
            jac.set_column(j, &((residual(&qp) - residual(&qm)) / (2.0 * h)));
        }
        let dq = jac.lu().solve(&(-f)).ok_or(ForwardError::Singular)?;
        q += dq;
    }
    Err(ForwardError::NoConvergence)
}
