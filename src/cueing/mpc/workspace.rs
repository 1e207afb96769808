//! The workspace the MPC plans in: per-DOF bounds from the rig's single-axis ranges and
//! linearised leg-length limits ([`LegPolytope`]) that couple the DOFs.
//!
//! Per-DOF bounds: the single-axis range `r_j` of each DOF (smaller of the two directions,
//! by bisection on [`crate::platform::limits::check`], which includes the leg margin and the
//! joint-angle limits) times its share and [`BOX_SAFETY`]. On their own they would allow
//! combinations the legs cannot reach; the six leg-length rows (linearised about neutral and
//! shrunk to cover the linearisation error) forbid those, so one DOF can use nearly its whole
//! single-axis range while the others are small — a box whose every corner must be reachable
//! gives each DOF only about half of it. The rows couple the four channels into one QP
//! (see [`super::algorithm`]). Unit tests check random poses inside both against IK, on
//! every built-in platform.
//! The translational velocity and angular-rate bounds are lowered, if needed, so that the
//! leg speed `Σ_j |∂L_i/∂q_j| q̇_max,j` stays below 80 % of the rig's leg speed limit.

use crate::frames::Pose;
use crate::platform::Rig;
use crate::platform::kinematics::inverse;
use crate::platform::limits::check;

/// Safety factor on the single-axis ranges and on the leg polytope's stroke.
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
    /// The linearised leg-length limits inside the per-DOF bounds.
    pub legs: LegPolytope,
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

impl WorkspaceBox {
    /// The box for `rig` with the per-DOF shares (x, y, z, roll, pitch, yaw; each ≥ 0) and
    /// the legs' stroke share (see [`LegPolytope::new`]).
    pub fn new(rig: &Rig, share: [f64; 6], stroke_share: f64) -> WorkspaceBox {
        let single_axis: [f64; 6] = std::array::from_fn(|j| single_axis_range(rig, j));
        let share = share.map(|s| {
            if s.is_finite() {
                s.clamp(0.0, 1.0)
            } else {
                0.0
            }
        });
        let half_width: [f64; 6] = std::array::from_fn(|j| share[j] * single_axis[j] * BOX_SAFETY);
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
            legs: LegPolytope::new(rig, &half_width, stroke_share),
        }
    }

    /// Whether `pose` is inside the per-DOF bounds and the leg polytope.
    pub fn contains(&self, pose: &Pose) -> bool {
        let q = pose.to_array();
        q.iter().zip(self.half_width).all(|(v, b)| v.abs() <= b) && self.legs.contains(&q)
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

/// Linearised leg-length limits about neutral, `lower_i ≤ L0_i + J_i·q ≤ upper_i` for the six
/// legs, with the pose `q = (x, y, z, φ, θ, ψ)`: the constraint that lets the MPC use the rig's
/// workspace along any combination of DOFs instead of a box whose corners must all be
/// reachable. Used together with the per-DOF bounds of the single-axis ranges.
///
/// The linearisation error and the joint-angle limits are covered by shrinking the stroke
/// about `L0` by the largest factor `s ≤ 1` for which every sampled pose (the 3⁶ grid and
/// 4,000 seeded random poses in the per-DOF box) that satisfies the linear limits passes
/// [`crate::platform::limits::check`], times [`BOX_SAFETY`]. `tests/mpc_workspace.rs` checks
/// fresh random poses against IK.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LegPolytope {
    /// Leg lengths at neutral (m).
    pub neutral_m: [f64; 6],
    /// `∂L_i/∂q_j` at neutral (row i: leg, column j: pose component; m per m or rad).
    pub jacobian: [[f64; 6]; 6],
    /// Upper limit of the linearised length (m).
    pub upper_m: [f64; 6],
    /// Lower limit of the linearised length (m).
    pub lower_m: [f64; 6],
    /// The stroke share kept (the `s` above).
    pub stroke_share: f64,
}

impl LegPolytope {
    /// The polytope for `rig` inside the per-DOF bounds `half_width` (x, y, z, roll, pitch,
    /// yaw), the legs kept within `stroke_share` of their half stroke about mid-stroke
    /// (less the margin; 1 = the whole stroke) and the joints within the same share of
    /// their angle measures.
    pub fn new(rig: &Rig, half_width: &[f64; 6], stroke_share: f64) -> LegPolytope {
        use rand::{Rng, SeedableRng};
        let neutral_m = inverse(rig, &Pose::NEUTRAL);
        let h = 1e-6;
        let columns: [[f64; 6]; 6] = std::array::from_fn(|j| {
            let (lp, lm) = (inverse(rig, &along(j, h)), inverse(rig, &along(j, -h)));
            std::array::from_fn(|i| (lp[i] - lm[i]) / (2.0 * h))
        });
        let jacobian: [[f64; 6]; 6] =
            std::array::from_fn(|i| std::array::from_fn(|j| columns[j][i]));
        let (lo, hi) = (
            rig.leg_min_m + rig.leg_margin_m,
            rig.leg_max_m - rig.leg_margin_m,
        );
        let share = if stroke_share.is_finite() {
            stroke_share.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let (lo, hi) = (mid - share * half, mid + share * half);
        let at = |s: f64| LegPolytope {
            neutral_m,
            jacobian,
            upper_m: std::array::from_fn(|i| neutral_m[i] + s * (hi - neutral_m[i]).max(0.0)),
            lower_m: std::array::from_fn(|i| neutral_m[i] - s * (neutral_m[i] - lo).max(0.0)),
            stroke_share: s,
        };
        let mut samples: Vec<[f64; 6]> = (0..729)
            .map(|mut code| {
                std::array::from_fn(|j| {
                    let v = ((code % 3) as f64 - 1.0) * half_width[j];
                    code /= 3;
                    v
                })
            })
            .collect();
        let mut rng = rand::rngs::StdRng::seed_from_u64(0x5eed);
        samples.extend(
            (0..4000)
                .map(|_| std::array::from_fn(|j| half_width[j] * rng.random_range(-1.0..=1.0))),
        );
        // The joints are held to the same share of their range: base `1 − cos α` and top
        // `sin γ` (the deviation's measures in the rig check) scaled by the share.
        let mut strict = rig.clone();
        let cos_base = 1.0 - share * (1.0 - rig.base_joint_max_angle_rad.cos());
        strict.base_joint_max_angle_rad = cos_base.clamp(-1.0, 1.0).acos();
        strict.top_joint_max_angle_rad = (share.sqrt() * rig.top_joint_max_angle_rad.sin())
            .clamp(0.0, 1.0)
            .asin();
        let ok = |p: &LegPolytope| {
            samples
                .iter()
                .filter(|q| p.contains(q))
                .all(|q| check(&strict, &Pose::from_array(*q)).is_ok())
        };
        let (mut s_lo, mut s_hi) = (0.0, 1.0);
        if ok(&at(1.0)) {
            s_lo = 1.0;
        } else {
            for _ in 0..20 {
                let mid = 0.5 * (s_lo + s_hi);
                if ok(&at(mid)) {
                    s_lo = mid;
                } else {
                    s_hi = mid;
                }
            }
        }
        at(s_lo * BOX_SAFETY)
    }

    /// The same polytope with each leg's range about neutral shrunk by `factor` (≤ 1).
    pub fn shrunk(&self, factor: f64) -> LegPolytope {
        let f = if factor.is_finite() {
            factor.clamp(0.0, 1.0)
        } else {
            0.0
        };
        LegPolytope {
            upper_m: std::array::from_fn(|i| {
                self.neutral_m[i] + f * (self.upper_m[i] - self.neutral_m[i])
            }),
            lower_m: std::array::from_fn(|i| {
                self.neutral_m[i] - f * (self.neutral_m[i] - self.lower_m[i])
            }),
            stroke_share: self.stroke_share * f,
            ..*self
        }
    }

    /// The linearised length of leg `i` at pose `q` (m).
    pub fn length(&self, i: usize, q: &[f64; 6]) -> f64 {
        self.neutral_m[i] + (0..6).map(|j| self.jacobian[i][j] * q[j]).sum::<f64>()
    }

    /// `q` scaled toward neutral just enough to satisfy the six linearised limits (the
    /// polytope is convex and holds neutral), and whether it had to be.
    pub fn scale_into(&self, q: &[f64; 6]) -> ([f64; 6], bool) {
        let mut s: f64 = 1.0;
        for i in 0..6 {
            let d = self.length(i, q) - self.neutral_m[i];
            let room = if d > 0.0 {
                self.upper_m[i] - self.neutral_m[i]
            } else {
                self.neutral_m[i] - self.lower_m[i]
            };
            if d.abs() > room {
                s = s.min(room / d.abs());
            }
        }
        if s < 1.0 && s.is_finite() {
            // A hair inside, so that rounding cannot leave the scaled pose on the outside.
            let s = (s * (1.0 - 1e-9)).max(0.0);
            (q.map(|v| v * s), true)
        } else {
            (*q, false)
        }
    }

    /// Whether `q` satisfies the six linearised limits.
    pub fn contains(&self, q: &[f64; 6]) -> bool {
        (0..6).all(|i| {
            let l = self.length(i, q);
            l <= self.upper_m[i] && l >= self.lower_m[i]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random poses inside the per-DOF bounds and the leg polytope pass IK and the joint
    /// limits, on every built-in platform; and the polytope keeps most of the single-axis
    /// stroke (it is not a trivially small region).
    #[test]
    fn poses_inside_the_workspace_pass_the_rig_check() {
        for (name, _) in crate::platform::file::BUILT_IN {
            let rig = Rig::load(name).unwrap();
            let ws = WorkspaceBox::new(&rig, [1.0, 1.0, 0.8, 1.0, 1.0, 0.2], 0.75);
            assert!(ws.legs.stroke_share > 0.5, "{name}: {:?}", ws.legs);
            assert!(ws.legs.upper_m.iter().all(|u| *u > rig.leg_min_m), "{name}");
            let mut rng = rand::rngs::StdRng::seed_from_u64(42);
            let mut inside = 0;
            for _ in 0..50_000 {
                let q: [f64; 6] =
                    std::array::from_fn(|j| ws.half_width[j] * rng.random_range(-1.0..=1.0));
                let pose = Pose::from_array(q);
                if ws.contains(&pose) {
                    inside += 1;
                    assert!(check(&rig, &pose).is_ok(), "{name}: {q:?}");
                }
            }
            assert!(inside > 200, "{name}: only {inside} of 50000 inside");
            // Each DOF alone keeps at least half its single-axis range at a 75 % stroke
            // share (the box whose corners all had to be reachable gave it about a quarter).
            for j in 0..5 {
                let mut q = [0.0; 6];
                q[j] = 0.5 * ws.single_axis[j];
                assert!(ws.legs.contains(&q), "{name}: DOF {j} alone at 50 %");
            }
        }
    }
}
