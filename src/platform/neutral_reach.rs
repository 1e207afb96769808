//! A cheap, conservative test that a pose is so near neutral that no workspace constraint
//! can be close to binding, so the limiter can skip evaluating them (it saves work only and
//! never changes a result).
//!
//! **Reach.** For a pose with translation `t` (from neutral) and Euler angles `(φ, θ, ψ)`,
//! every top joint `pᵢ` moves from its neutral place by at most
//! `δ = |t| + R·(|φ| + |θ| + |ψ|)`, `R` the largest `|pᵢ|`: the rotation `R_z R_y R_x` turns by
//! at most `|φ| + |θ| + |ψ|` (angles of composed rotations add at most), and a point at
//! radius `R` moves at most `R` times that. So each leg vector `lᵢ` moves by at most `δ`, and:
//! - its length stays in `[L₀ − δ, L₀ + δ]`;
//! - its direction turns by at most `asin(δ/L₀)` (the widest angle of the ball of radius `δ`
//!   about `l₀` seen from the base joint), so the base joint's angle from vertical is at most
//!   `α₀ + asin(δ/L₀)`;
//! - the top joint's radial direction turns by at most `|φ| + |θ| + |ψ| ≤ δ/R`, so the leg's
//!   deviation from perpendicular to it is at most `γ₀ + asin(δ/L₀) + δ/R`.
//!
//! [`NeutralReach::for_level`] finds, by bisection on these monotone bounds, the reach `δ*`
//! below which every normalised constraint of [`super::limits`] is at most a level `λ`.

use super::geometry::Rig;
use crate::frames::Pose;

/// Largest top-joint radius (m) and the reach (m) below which every constraint is within a
/// level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeutralReach {
    top_radius_m: f64,
    reach_m: f64,
}

/// Allowance (in normalised constraint units) for round-off between the bound and the
/// constraints as computed; ample for any joint-angle limit above about 0.001°.
const ROUND_OFF: f64 = 1e-9;

impl NeutralReach {
    /// The reach below which every normalised constraint (leg length `|L − L_mid|/h`, base
    /// joint `(1 − cos α)/(1 − cos α_max)`, top joint `sin² γ/sin² γ_max`, as in
    /// [`super::limits`]) is at most `level` (less a round-off allowance); 0 when neutral
    /// itself is not (the test then never passes).
    pub fn for_level(rig: &Rig, level: f64) -> NeutralReach {
        let top_radius_m = rig.top_joint_radius_m();
        let level = level - ROUND_OFF;
        let within = |delta: f64| worst_constraint(rig, top_radius_m, delta) <= level;
        let reach_m = if top_radius_m > 0.0 && within(0.0) {
            let (mut lo, mut hi) = (0.0, rig.leg_max_m.max(1e-3));
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if within(mid) { lo = mid } else { hi = mid }
            }
            lo
        } else {
            0.0
        };
        NeutralReach {
            top_radius_m,
            reach_m,
        }
    }

    /// Whether every constraint of `pose` scaled by `scale ≥ 0` (`scale·pose` from neutral)
    /// is within the level: `scale·δ(pose) < δ*`. False for a non-finite pose or scale and
    /// for a negative scale.
    pub fn contains_scaled(&self, pose: &Pose, scale: f64) -> bool {
        let translation = (pose.x_m * pose.x_m + pose.y_m * pose.y_m + pose.z_m * pose.z_m).sqrt();
        let turn = pose.roll_rad.abs() + pose.pitch_rad.abs() + pose.yaw_rad.abs();
        // NaN compares false.
        scale >= 0.0 && scale * (translation + self.top_radius_m * turn) < self.reach_m
    }
}

/// The largest of the bounds on the normalised constraints when every top joint moves at
/// most `delta` (m) from neutral.
fn worst_constraint(rig: &Rig, top_radius_m: f64, delta: f64) -> f64 {
    let mid = 0.5 * (rig.leg_min_m + rig.leg_max_m);
    let half = 0.5 * (rig.leg_max_m - rig.leg_min_m) - rig.leg_margin_m;
    let base_den = 1.0 - rig.base_joint_max_angle_rad.cos();
    let top_den = rig.top_joint_max_angle_rad.sin().powi(2);
    if half <= 0.0 || base_den <= 0.0 || top_den <= 0.0 {
        return f64::INFINITY;
    }
    let legs = super::kinematics::leg_vectors(rig, &Pose::NEUTRAL);
    let mut worst = 0.0f64;
    for (i, l0) in legs.iter().enumerate() {
        let len0 = l0.norm();
        if delta >= len0 {
            return f64::INFINITY;
        }
        let turn = (delta / len0).asin();
        let length = ((len0 - mid).abs() + delta) / half;
        let base_angle = (-l0.z / len0).clamp(-1.0, 1.0).acos() + turn;
        let base = if base_angle >= std::f64::consts::PI {
            f64::INFINITY
        } else {
            (1.0 - base_angle.cos()) / base_den
        };
        let radial = rig.top_joints_m[i];
        // Where `limits` skips a joint (radius ≤ 1e-9 m) its constraint is 0; bounding it
        // anyway is still an upper bound.
        let top = if radial.norm() > 0.0 {
            let cos0 = l0.dot(&radial) / (len0 * radial.norm());
            let deviation = cos0.clamp(-1.0, 1.0).asin().abs() + turn + delta / top_radius_m;
            if deviation >= std::f64::consts::FRAC_PI_2 {
                f64::INFINITY
            } else {
                deviation.sin().powi(2) / top_den
            }
        } else {
            0.0
        };
        worst = worst.max(length).max(base).max(top);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::platform::limits::{check, largest_constraint};

    /// Poses on the reach's boundary, in many directions, all pass the checks and have a
    /// smooth usage below the level.
    #[test]
    fn every_pose_within_the_reach_is_within_the_level() {
        let rig = Rig::load("default").unwrap();
        let level = 0.5;
        let reach = NeutralReach::for_level(&rig, level);
        assert!(reach.reach_m > 0.005, "{reach:?}");
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut next = || rng.random_range(-1.0..1.0);
        let mut worst_seen = 0.0f64;
        for _ in 0..20_000 {
            let dir = Pose::from_array(std::array::from_fn(|_| next()));
            // Scale the direction to just inside the reach.
            let mut lo = 0.0;
            let mut hi = 10.0;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if reach.contains_scaled(&dir, mid) {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let pose = Pose::lerp(Pose::NEUTRAL, dir, lo);
            assert!(check(&rig, &pose).is_ok(), "{pose:?}");
            let worst = largest_constraint(&rig, &pose);
            assert!(worst <= level, "{worst} at {pose:?}");
            // Not far inside either: the bound is conservative, not useless.
            worst_seen = worst_seen.max(worst);
        }
        assert!(worst_seen > 0.2 * level, "{worst_seen}");
        assert!(!reach.contains_scaled(
            &Pose {
                x_m: f64::NAN,
                ..Pose::NEUTRAL
            },
            1.0
        ));
    }
}
