//! What the pilot feels on the platform: specific force and angular rate at the head, cab
//! axes, from the platform's motion and gravity.
//!
//! Head position in the base frame `h = t + R r_head`; `ḧ` by backward second differences at
//! the simulation step; `f_sim = Rᵀ(ḧ − g)` with `g = (0, 0, g₀)` (z down); the cab's body
//! rates from the Euler-angle rates (backward differences) through the inverse of `T_s`.

use super::geometry::Rig;
use crate::frames::{EulerTrig, Pose, STANDARD_GRAVITY_MPS2};
use nalgebra::{Matrix3, Vector3};

/// Specific force (m/s²) and angular rate (rad/s) felt at the head, cab axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeltMotion {
    /// Specific force `f_sim = Rᵀ(ḧ − g)` at the head, cab axes (m/s²).
    pub specific_force_mps2: Vector3<f64>,
    /// Cab body rates (p, q, r) (rad/s).
    pub rates_radps: Vector3<f64>,
}

/// Tracks the head position and the pose over the last steps to difference them into
/// [`FeltMotion`].
#[derive(Debug, Clone)]
pub struct FeltMotionTracker {
    dt_s: f64,
    head_m: [Vector3<f64>; 2],
    pose: Pose,
}

fn head_in_base(rig: &Rig, pose: &Pose, r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(pose.x_m, pose.y_m, rig.neutral_z_m + pose.z_m) + r * rig.pilot_head_m
}

impl FeltMotionTracker {
    /// Start at rest in `pose`.
    pub fn new(rig: &Rig, pose: &Pose, dt_s: f64) -> Self {
        let h = head_in_base(rig, pose, &pose.rotation());
        FeltMotionTracker {
            dt_s,
            head_m: [h, h],
            pose: *pose,
        }
    }

    /// What is felt at `pose`, reached one step after the previous call.
    pub fn step(&mut self, rig: &Rig, pose: &Pose) -> FeltMotion {
        self.step_with_trig(rig, pose, &pose.trig())
    }

    /// [`Self::step`] with the sines and cosines of the pose's angles already computed
    /// (`trig` must be `pose.trig()`).
    pub fn step_with_trig(&mut self, rig: &Rig, pose: &Pose, trig: &EulerTrig) -> FeltMotion {
        let r = trig.rotation();
        let h = head_in_base(rig, pose, &r);
        let accel = (h - 2.0 * self.head_m[0] + self.head_m[1]) / (self.dt_s * self.dt_s);
        let f = r.transpose() * (accel - Vector3::new(0.0, 0.0, STANDARD_GRAVITY_MPS2));
        let euler_rates = Vector3::new(
            pose.roll_rad - self.pose.roll_rad,
            pose.pitch_rad - self.pose.pitch_rad,
            pose.yaw_rad - self.pose.yaw_rad,
        ) / self.dt_s;
        let rates = trig.body_rates_from_euler_rates(euler_rates);
        self.head_m = [h, self.head_m[0]];
        self.pose = *pose;
        FeltMotion {
            specific_force_mps2: f,
            rates_radps: rates,
        }
    }

    /// What is felt at rest in the current pose (gravity only).
    pub fn at_rest(&self) -> FeltMotion {
        FeltMotion {
            specific_force_mps2: self.pose.rotation().transpose()
                * Vector3::new(0.0, 0.0, -STANDARD_GRAVITY_MPS2),
            rates_radps: Vector3::zeros(),
        }
    }
}
