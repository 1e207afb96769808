//! Frame conventions shared by every stage: x forward, y right, z down; Euler angles roll φ,
//! pitch θ, yaw ψ in Z-Y-X order, `R = Rz(ψ)·Ry(θ)·Rx(φ)` (rotates body/cab vectors into the
//! parent frame).

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Standard gravity g₀ (m/s²).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// `parent_from_body` for Euler angles (rad), Z-Y-X order.
pub fn rotation_zyx(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Matrix3<f64> {
    EulerTrig::new(roll_rad, pitch_rad, yaw_rad).rotation()
}

/// Sines and cosines of Z-Y-X Euler angles, computed once for the rotation and the rate
/// transform of the same attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerTrig {
    /// (sin φ, cos φ).
    pub roll: (f64, f64),
    /// (sin θ, cos θ).
    pub pitch: (f64, f64),
    /// (sin ψ, cos ψ).
    pub yaw: (f64, f64),
}

impl EulerTrig {
    /// The sines and cosines of these angles (rad).
    pub fn new(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Self {
        EulerTrig {
            roll: roll_rad.sin_cos(),
            pitch: pitch_rad.sin_cos(),
            yaw: yaw_rad.sin_cos(),
        }
    }

    /// `parent_from_body`, `R = Rz(ψ)·Ry(θ)·Rx(φ)`.
    pub fn rotation(&self) -> Matrix3<f64> {
        let ((sf, cf), (st, ct), (sp, cp)) = (self.roll, self.pitch, self.yaw);
        Matrix3::new(
            cp * ct,
            cp * st * sf - sp * cf,
            cp * st * cf + sp * sf,
            sp * ct,
            sp * st * sf + cp * cf,
            sp * st * cf - cp * sf,
            -st,
            ct * sf,
            ct * cf,
        )
    }

    /// Body rates (p, q, r) from Euler-angle rates at this attitude (see
    /// [`body_rates_from_euler_rates`]).
    pub fn body_rates_from_euler_rates(&self, euler: Vector3<f64>) -> Vector3<f64> {
        let ((sf, cf), (st, ct)) = (self.roll, self.pitch);
        Vector3::new(
            euler.x - st * euler.z,
            cf * euler.y + sf * ct * euler.z,
            -sf * euler.y + cf * ct * euler.z,
        )
    }

    /// Euler-angle rates from body rates at this attitude (see
    /// [`euler_rates_from_body_rates`]).
    pub fn euler_rates_from_body_rates(&self, body: Vector3<f64>) -> Vector3<f64> {
        let ((sf, cf), (st, ct)) = (self.roll, self.pitch);
        let ct = ct.max(1e-6);
        let tt = st / ct;
        Vector3::new(
            body.x + sf * tt * body.y + cf * tt * body.z,
            cf * body.y - sf * body.z,
            (sf * body.y + cf * body.z) / ct,
        )
    }
}

/// The sines and cosines of a pose's three angles, kept with those angles: a stage that
/// computed them hands them on, and a later stage takes them only for the same angles, bit
/// for bit (a pose changed on the way gets its own). It saves work only and never changes a
/// result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseTrig {
    /// (φ, θ, ψ) the sines and cosines belong to (rad).
    angles_rad: [f64; 3],
    trig: EulerTrig,
}

impl PoseTrig {
    /// The sines and cosines of `pose`'s angles.
    pub fn of(pose: &Pose) -> Self {
        PoseTrig {
            angles_rad: [pose.roll_rad, pose.pitch_rad, pose.yaw_rad],
            trig: pose.trig(),
        }
    }

    /// [`Pose::trig`] of `pose`: the kept values where its angles are the kept ones.
    #[inline]
    pub fn trig_for(&self, pose: &Pose) -> EulerTrig {
        let [roll, pitch, yaw] = self.angles_rad.map(f64::to_bits);
        if roll == pose.roll_rad.to_bits()
            && pitch == pose.pitch_rad.to_bits()
            && yaw == pose.yaw_rad.to_bits()
        {
            self.trig
        } else {
            pose.trig()
        }
    }

    /// The kept sines and cosines, unchecked: those of the angles given to
    /// [`PoseTrig::of`] ([`PoseTrig::trig_for`] checks a pose's).
    pub fn trig(&self) -> EulerTrig {
        self.trig
    }
}

/// Euler-angle rates (φ̇, θ̇, ψ̇) from body rates (p, q, r): the `T_s` matrix of the classical
/// washout. Singular at θ = ±90°; the cosine is kept away from zero.
pub fn euler_rates_from_body_rates(
    roll_rad: f64,
    pitch_rad: f64,
    body: Vector3<f64>,
) -> Vector3<f64> {
    EulerTrig::new(roll_rad, pitch_rad, 0.0).euler_rates_from_body_rates(body)
}

/// Body rates (p, q, r) from Euler-angle rates: the inverse of [`euler_rates_from_body_rates`].
pub fn body_rates_from_euler_rates(
    roll_rad: f64,
    pitch_rad: f64,
    euler: Vector3<f64>,
) -> Vector3<f64> {
    EulerTrig::new(roll_rad, pitch_rad, 0.0).body_rates_from_euler_rates(euler)
}

/// A rigid-body pose: translation (m) and Z-Y-X Euler angles (rad). Used for the platform's
/// pose relative to neutral, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Pose {
    /// Translation along x, forward (m).
    pub x_m: f64,
    /// Translation along y, right (m).
    pub y_m: f64,
    /// Translation along z, down (m).
    pub z_m: f64,
    /// Roll φ, positive right side down (rad).
    pub roll_rad: f64,
    /// Pitch θ, positive nose up (rad).
    pub pitch_rad: f64,
    /// Yaw ψ, positive nose right (rad).
    pub yaw_rad: f64,
}

impl Pose {
    /// Zero translation and zero angles.
    pub const NEUTRAL: Pose = Pose {
        x_m: 0.0,
        y_m: 0.0,
        z_m: 0.0,
        roll_rad: 0.0,
        pitch_rad: 0.0,
        yaw_rad: 0.0,
    };

    /// From `[x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad]`.
    pub fn from_array(v: [f64; 6]) -> Self {
        Pose {
            x_m: v[0],
            y_m: v[1],
            z_m: v[2],
            roll_rad: v[3],
            pitch_rad: v[4],
            yaw_rad: v[5],
        }
    }

    /// As `[x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad]`.
    pub fn to_array(self) -> [f64; 6] {
        [
            self.x_m,
            self.y_m,
            self.z_m,
            self.roll_rad,
            self.pitch_rad,
            self.yaw_rad,
        ]
    }

    /// Translation (x, y, z) (m).
    pub fn translation(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.z_m)
    }

    /// Rotation `R = Rz(ψ)·Ry(θ)·Rx(φ)`, `parent_from_body` (see [`rotation_zyx`]).
    pub fn rotation(&self) -> Matrix3<f64> {
        self.trig().rotation()
    }

    /// Sines and cosines of the Euler angles.
    pub fn trig(&self) -> EulerTrig {
        EulerTrig::new(self.roll_rad, self.pitch_rad, self.yaw_rad)
    }

    /// `a + s·(b − a)`, component-wise.
    pub fn lerp(a: Pose, b: Pose, s: f64) -> Pose {
        let (a, b) = (a.to_array(), b.to_array());
        Pose::from_array(std::array::from_fn(|i| a[i] + s * (b[i] - a[i])))
    }

    /// Whether all six components are finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_trig_is_taken_only_for_the_same_angles() {
        let pose = Pose {
            roll_rad: 0.1,
            pitch_rad: -0.2,
            yaw_rad: 0.3,
            ..Pose::NEUTRAL
        };
        let kept = PoseTrig::of(&pose);
        assert_eq!(kept.trig_for(&pose), pose.trig());
        let moved = Pose { x_m: 0.5, ..pose };
        assert_eq!(kept.trig_for(&moved), pose.trig());
        for other in [
            Pose {
                yaw_rad: 0.3 + 1e-16,
                ..pose
            },
            Pose {
                roll_rad: -0.0,
                ..Pose::NEUTRAL
            },
        ] {
            let fresh = other.trig();
            let from_kept = kept.trig_for(&other);
            assert_eq!(from_kept, fresh);
            assert_ne!(from_kept, kept.trig());
        }
        // A signed zero is another angle: its sine keeps the sign.
        let zero = PoseTrig::of(&Pose::NEUTRAL);
        let negative = Pose {
            roll_rad: -0.0,
            ..Pose::NEUTRAL
        };
        assert!(zero.trig_for(&negative).roll.0.is_sign_negative());
    }

    #[test]
    fn rotation_matches_nalgebra_zyx() {
        let r = rotation_zyx(0.3, -0.2, 1.1);
        let n = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        assert!((r - n.matrix()).norm() < 1e-14);
    }

    #[test]
    fn euler_rate_transforms_are_inverse() {
        let w = Vector3::new(0.1, -0.4, 0.25);
        let e = euler_rates_from_body_rates(0.4, -0.3, w);
        let back = body_rates_from_euler_rates(0.4, -0.3, e);
        assert!((back - w).norm() < 1e-14);
    }

    #[test]
    fn positive_pitch_is_nose_up_and_positive_roll_right_side_down() {
        // Nose (body +x) rotated into the parent frame points up (negative z) for θ > 0.
        let nose = rotation_zyx(0.0, 0.2, 0.0) * Vector3::x();
        assert!(nose.z < 0.0);
        // Right wing (body +y) points down (positive z) for φ > 0.
        let wing = rotation_zyx(0.2, 0.0, 0.0) * Vector3::y();
        assert!(wing.z > 0.0);
    }
}
