//! Dead-zone washout block (Springer et al., seed `000_720a1c5cc89aa1fc.txt` §2, after Liao,
//! Huang & Chieng 2004), one translational axis.
//!
//! The commanded platform acceleration `a_S` passes through while `|a_S| > a_th` (the
//! perception threshold). Below it the command is replaced by a restoring profile that brings
//! the platform to neutral with `|a| ≤ a_ret ≤ a_th` and without overshoot: each step takes
//! the largest acceleration toward neutral that still lets the platform stop at neutral when
//! braking at `a_ret` (the time-optimal bang-bang return, solved exactly per step for
//! constant acceleration over the step). The block integrates its own output twice to give
//! the displacement.

use serde::{Deserialize, Serialize};

/// Parameters of the dead-zone block.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadZoneParams {
    /// Perception threshold a_th (m/s²): commands below it are replaced by the return.
    pub threshold_mps2: f64,
    /// Largest acceleration used to return to neutral (m/s²), at most the threshold.
    pub return_accel_mps2: f64,
}

impl Default for DeadZoneParams {
    fn default() -> Self {
        DeadZoneParams {
            threshold_mps2: 0.28,
            return_accel_mps2: 0.25,
        }
    }
}

/// One axis: displacement and velocity of the platform from this block's output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeadZoneAxis {
    /// Displacement from neutral (m).
    pub position_m: f64,
    /// Velocity (m/s).
    pub velocity_mps: f64,
}

/// Output of one step of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadZoneStep {
    /// Displacement from neutral at the end of the step (m).
    pub position_m: f64,
    /// Velocity at the end of the step (m/s).
    pub velocity_mps: f64,
    /// Acceleration held over the step: the command, or the return profile's (m/s²).
    pub accel_mps2: f64,
    /// True while the restoring profile is in charge.
    pub returning: bool,
}

/// Largest acceleration toward neutral (m/s²; the sign is "toward") for distance to go
/// `x ≥ 0`, approach speed `w` (positive toward neutral), bound `a_max`, step `h`, such that
/// after the step `w'² ≤ 2·a_max·x'` (still able to stop at neutral).
fn return_accel_toward(x: f64, w: f64, a_max: f64, h: f64) -> f64 {
    // Terminal phase: the two-step dead-beat law a₁ = (x − 1.5wh)/h², a₂ = −w/h − a₁ reaches
    // neutral at rest in exactly two steps (its state map is nilpotent), ending the
    // bang-bang limit cycle a discrete return would otherwise keep near neutral.
    let a1 = (x - 1.5 * w * h) / (h * h);
    let a2 = -w / h - a1;
    let x1 = x - w * h - 0.5 * a1 * h * h;
    if a1.abs() <= a_max && a2.abs() <= a_max && x1 >= 0.0 {
        return a1;
    }
    if w + a_max * h <= 0.0 {
        // Even at full return acceleration the platform is still moving away at the step's end.
        return a_max;
    }
    // (w + a h)² − 2 a_max (x − w h − a h²/2) ≤ 0, a quadratic in a.
    let qa = h * h;
    let qb = h * (2.0 * w + a_max * h);
    let qc = w * w - 2.0 * a_max * x + 2.0 * a_max * w * h;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return -a_max;
    }
    ((-qb + disc.sqrt()) / (2.0 * qa)).clamp(-a_max, a_max)
}

impl DeadZoneAxis {
    /// Advance one step of `dt_s` (s): the commanded acceleration (m/s²) passes while
    /// `|a_S| > a_th`, else the return profile acts; the acceleration is held constant over
    /// the step and integrated twice.
    pub fn step(
        &mut self,
        commanded_mps2: f64,
        params: &DeadZoneParams,
        dt_s: f64,
    ) -> DeadZoneStep {
        let returning = commanded_mps2.abs() <= params.threshold_mps2;
        let accel = if returning {
            let x = self.position_m.abs();
            let toward = -self.position_m.signum();
            if x == 0.0 && self.velocity_mps == 0.0 {
                0.0
            } else if x == 0.0 {
                // At neutral but moving: brake.
                (-self.velocity_mps / dt_s)
                    .clamp(-params.return_accel_mps2, params.return_accel_mps2)
            } else {
                let w = toward * self.velocity_mps;
                toward * return_accel_toward(x, w, params.return_accel_mps2, dt_s)
            }
        } else {
            commanded_mps2
        };
        self.position_m += self.velocity_mps * dt_s + 0.5 * accel * dt_s * dt_s;
        self.velocity_mps += accel * dt_s;
        DeadZoneStep {
            position_m: self.position_m,
            velocity_mps: self.velocity_mps,
            accel_mps2: accel,
            returning,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_return(p0: f64, v0: f64) -> (f64, f64, f64, f64) {
        let params = DeadZoneParams::default();
        let mut axis = DeadZoneAxis {
            position_m: p0,
            velocity_mps: v0,
        };
        let (mut max_a, mut min_signed_p) = (0.0f64, f64::INFINITY);
        for _ in 0..20_000 {
            let s = axis.step(0.0, &params, 0.001);
            max_a = max_a.max(s.accel_mps2.abs());
            min_signed_p = min_signed_p.min(s.position_m * p0.signum());
        }
        (axis.position_m, axis.velocity_mps, max_a, min_signed_p)
    }

    #[test]
    fn returns_without_overshoot_and_under_threshold() {
        for (p0, v0) in [
            (0.2, 0.0),
            (-0.15, 0.0),
            (0.1, 0.05),
            (0.1, -0.05),
            (-0.05, -0.1),
        ] {
            let (p, v, max_a, min_signed_p) = run_return(p0, v0);
            assert!(
                p.abs() < 1e-12 && v.abs() < 1e-12,
                "{p0},{v0}: ended at {p}, {v}"
            );
            assert!(max_a <= 0.25 + 1e-12, "accel {max_a}");
            assert!(min_signed_p >= -1e-12, "overshoot to {min_signed_p}");
        }
    }

    #[test]
    fn return_time_is_close_to_bang_bang_minimum() {
        // d = 0.2 m at 0.25 m/s²: minimum time 2·sqrt(d/a) = 1.789 s.
        let params = DeadZoneParams::default();
        let mut axis = DeadZoneAxis {
            position_m: 0.2,
            velocity_mps: 0.0,
        };
        let mut t = 0.0f64;
        while axis.position_m > 1e-4 {
            axis.step(0.0, &params, 0.001);
            t += 0.001;
        }
        assert!((t - 1.789).abs() < 0.05, "{t}");
    }

    #[test]
    fn large_commands_pass_through() {
        let params = DeadZoneParams::default();
        let mut axis = DeadZoneAxis::default();
        let s = axis.step(1.0, &params, 0.01);
        assert_eq!(s.accel_mps2, 1.0);
        assert!(!s.returning);
    }
}
