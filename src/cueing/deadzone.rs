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
//!
//! [`WithDeadZone`] makes the block a stage after any algorithm: the seed puts it "in the
//! translational part", between the simulator acceleration `ᴵa_S` an algorithm commands and
//! the double integration `1/s²` that gives the displacement `ᴵr_S` (its Fig. 1 for the
//! classical filter, Fig. 3 for the optimal one). The wrapper takes the inner algorithm's
//! translational acceleration ([`super::ChannelSignals::hp_accel_mps2`]), passes it through
//! the block per axis, and replaces the pose's translation with the block's own double
//! integral; attitude and every other channel are the inner algorithm's, untouched.

use super::{CueOutput, CueingAlgorithm, MotionSample};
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

impl DeadZoneParams {
    /// The return acceleration must stay at most the threshold (below perception); `prefix`
    /// is the table holding `deadzone` (for the error's place).
    pub fn check_return(
        &self,
        c: &crate::config::Checker,
        prefix: &str,
    ) -> Result<(), crate::error::InputError> {
        if self.return_accel_mps2 > self.threshold_mps2 {
            return Err(c.error(
                &format!("{prefix}deadzone.return_accel_mps2"),
                format!(
                    "value {} must be at most the threshold {} (the return must stay below the perception threshold)",
                    self.return_accel_mps2, self.threshold_mps2
                ),
            ));
        }
        Ok(())
    }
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

/// Any algorithm followed by the dead-zone block on its translational acceleration (see the
/// module notes): `optimal+deadzone`, `mpc+deadzone`. Pure and deterministic, the step
/// `dt_s` fixed at construction.
pub struct WithDeadZone {
    inner: Box<dyn CueingAlgorithm>,
    params: DeadZoneParams,
    axes: [DeadZoneAxis; 3],
    dt_s: f64,
}

impl WithDeadZone {
    /// `inner` (built for the step `dt_s`, s) followed by the block with `params`.
    pub fn new(inner: Box<dyn CueingAlgorithm>, params: DeadZoneParams, dt_s: f64) -> Self {
        WithDeadZone {
            inner,
            params,
            axes: [DeadZoneAxis::default(); 3],
            dt_s,
        }
    }

    /// The block's parameters.
    pub fn params(&self) -> &DeadZoneParams {
        &self.params
    }

    /// The block's state per axis (x, y, z).
    pub fn axes(&self) -> &[DeadZoneAxis; 3] {
        &self.axes
    }
}

impl CueingAlgorithm for WithDeadZone {
    /// The inner algorithm at rest; the block at neutral and at rest (as `deadzone` does):
    /// a steady input commands no acceleration, so the first step stays there.
    fn reset(&mut self, input: &MotionSample) -> CueOutput {
        let mut out = self.inner.reset(input);
        self.axes = [DeadZoneAxis::default(); 3];
        out.pose.x_m = 0.0;
        out.pose.y_m = 0.0;
        out.pose.z_m = 0.0;
        out.channels.hp_accel_mps2 = [0.0; 3];
        out
    }

    fn step(&mut self, input: &MotionSample) -> CueOutput {
        let mut out = self.inner.step(input);
        let mut position = [0.0; 3];
        for (i, axis) in self.axes.iter_mut().enumerate() {
            let s = axis.step(out.channels.hp_accel_mps2[i], &self.params, self.dt_s);
            position[i] = s.position_m;
            out.channels.hp_accel_mps2[i] = s.accel_mps2;
        }
        [out.pose.x_m, out.pose.y_m, out.pose.z_m] = position;
        out
    }

    /// The inner algorithm's parameters with the block's under `deadzone` (where the
    /// classical family keeps its own).
    fn parameters(&self) -> serde_json::Value {
        let block = serde_json::to_value(self.params).unwrap_or(serde_json::Value::Null);
        match self.inner.parameters() {
            serde_json::Value::Object(mut map) => {
                map.insert("deadzone".into(), block);
                serde_json::Value::Object(map)
            }
            other => serde_json::json!({ "inner": other, "deadzone": block }),
        }
    }

    fn diagnostics(&self) -> Option<serde_json::Value> {
        self.inner.diagnostics()
    }

    fn set_preview(&mut self, future: &[MotionSample], spacing_s: f64) {
        self.inner.set_preview(future, spacing_s);
    }

    fn preview_horizon_s(&self) -> Option<f64> {
        self.inner.preview_horizon_s()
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

    /// An inner algorithm whose translational acceleration is the input's f_x departure
    /// from zero on every axis, with a translation the wrapper must replace, an attitude it
    /// must keep, and a record of the preview it was handed.
    struct Scripted {
        previews: usize,
    }

    impl CueingAlgorithm for Scripted {
        fn reset(&mut self, input: &MotionSample) -> CueOutput {
            self.step(input)
        }
        fn step(&mut self, input: &MotionSample) -> CueOutput {
            let a = input.specific_force_mps2.x;
            let mut out = CueOutput::default();
            out.pose.x_m = 42.0;
            out.pose.y_m = -42.0;
            out.pose.z_m = 7.0;
            out.pose.roll_rad = 0.01;
            out.pose.pitch_rad = -0.02;
            out.pose.yaw_rad = 0.03;
            out.channels.hp_accel_mps2 = [a, -a, 0.5 * a];
            out.channels.tilt_rad = [0.1, 0.2];
            out
        }
        fn parameters(&self) -> serde_json::Value {
            serde_json::json!({ "gain": 1.0 })
        }
        fn diagnostics(&self) -> Option<serde_json::Value> {
            Some(serde_json::json!({ "previews": self.previews }))
        }
        fn set_preview(&mut self, _future: &[MotionSample], _spacing_s: f64) {
            self.previews += 1;
        }
        fn preview_horizon_s(&self) -> Option<f64> {
            Some(1.5)
        }
    }

    fn accel_input(a: f64) -> MotionSample {
        let mut m = MotionSample::AT_REST;
        m.specific_force_mps2.x = a;
        m
    }

    fn scripted() -> WithDeadZone {
        WithDeadZone::new(
            Box::new(Scripted { previews: 0 }),
            DeadZoneParams::default(),
            0.001,
        )
    }

    #[test]
    fn wrapper_passes_large_commands_and_integrates_them() {
        let mut w = scripted();
        let rest = w.reset(&accel_input(0.0));
        assert_eq!([rest.pose.x_m, rest.pose.y_m, rest.pose.z_m], [0.0; 3]);
        let mut out = rest;
        for _ in 0..500 {
            out = w.step(&accel_input(1.0));
        }
        // 0.5 s at 1 m/s² (x), −1 m/s² (y), 0.5 m/s² (z; above 0.28): ½at².
        assert_eq!(out.channels.hp_accel_mps2, [1.0, -1.0, 0.5]);
        for (got, a) in [
            (out.pose.x_m, 1.0),
            (out.pose.y_m, -1.0),
            (out.pose.z_m, 0.5),
        ] {
            assert!((got - 0.5 * a * 0.25).abs() < 1e-9, "{got}");
        }
        // Attitude and the other channels are the inner algorithm's.
        assert_eq!(
            [out.pose.roll_rad, out.pose.pitch_rad, out.pose.yaw_rad],
            [0.01, -0.02, 0.03]
        );
        assert_eq!(out.channels.tilt_rad, [0.1, 0.2]);
    }

    #[test]
    fn wrapper_returns_sub_threshold_commands_to_neutral_within_the_bang_bang_bound() {
        let params = DeadZoneParams::default();
        let mut w = scripted();
        w.reset(&accel_input(0.0));
        for _ in 0..400 {
            w.step(&accel_input(0.8));
        }
        // x: 0.064 m, moving away at 0.32 m/s. A sub-threshold command (0.2 < 0.28 m/s²,
        // pushing further away) is replaced by the return.
        let [ax, _, _] = *w.axes();
        let a = params.return_accel_mps2;
        let (x0, v0) = (ax.position_m, ax.velocity_mps);
        let reach = x0 + v0 * v0 / (2.0 * a);
        let bound = v0 / a + 2.0 * (reach / a).sqrt();
        let (mut t, mut peak, mut furthest) = (0.0f64, 0.0f64, 0.0f64);
        let mut done_at = None;
        while t < bound + 1.0 {
            let out = w.step(&accel_input(0.2));
            t += 0.001;
            peak = peak.max(out.channels.hp_accel_mps2[0].abs());
            furthest = furthest.max(out.pose.x_m);
            assert!(out.pose.x_m >= -1e-12, "overshoot to {}", out.pose.x_m);
            if done_at.is_none() && out.pose.x_m.abs() < 1e-9 && w.axes()[0].velocity_mps == 0.0 {
                done_at = Some(t);
            }
        }
        let done_at = done_at.expect("back at neutral");
        assert!(done_at <= bound + 0.02, "{done_at} s > bound {bound} s");
        assert!(peak <= a + 1e-12, "return accel {peak}");
        assert!(furthest <= reach + 1e-6, "{furthest} > {reach}");
        // All three axes at neutral, at rest.
        for axis in w.axes() {
            assert!(axis.position_m.abs() < 1e-12 && axis.velocity_mps.abs() < 1e-12);
        }
    }

    #[test]
    fn wrapper_forwards_parameters_diagnostics_and_preview() {
        let mut w = scripted();
        w.set_preview(&[MotionSample::AT_REST; 3], 0.01);
        assert_eq!(w.preview_horizon_s(), Some(1.5));
        assert_eq!(w.diagnostics(), Some(serde_json::json!({ "previews": 1 })));
        let p = w.parameters();
        assert_eq!(p["gain"], 1.0);
        assert_eq!(p["deadzone"]["threshold_mps2"], 0.28);
        assert_eq!(p["deadzone"]["return_accel_mps2"], 0.25);
    }

    /// The classical family's built-in block and the wrapper around the block-less algorithm
    /// are the same computation: bit-identical poses and channels, 2nd and 3rd order.
    #[test]
    fn wrapper_around_classical_is_bit_identical_to_the_built_in_block() {
        use crate::cueing::classical::{self, ClassicalParams};
        for order in [2u8, 3] {
            let with = ClassicalParams {
                hp_order: Some(order),
                deadzone: Some(DeadZoneParams::default()),
                ..ClassicalParams::default()
            };
            let without = ClassicalParams {
                deadzone: None,
                ..with
            };
            let dt = 0.001;
            let mut built_in = classical::build(with, dt);
            let mut wrapped =
                WithDeadZone::new(classical::build(without, dt), with.deadzone.unwrap(), dt);
            let input = |k: usize| {
                let t = k as f64 * dt;
                let mut m = MotionSample::AT_REST;
                m.specific_force_mps2.x = 2.0 * (0.9 * t).sin() * (-0.1 * t).exp();
                m.specific_force_mps2.y = if (3.0..4.0).contains(&t) { 1.5 } else { 0.05 };
                m.specific_force_mps2.z = -9.81 + 0.8 * (2.3 * t).sin();
                m.rates_radps.x = 0.2 * (0.7 * t).cos();
                m.rates_radps.z = 0.05;
                m
            };
            assert_eq!(built_in.reset(&input(0)), wrapped.reset(&input(0)));
            for k in 1..12_000 {
                assert_eq!(
                    built_in.step(&input(k)),
                    wrapped.step(&input(k)),
                    "order {order}, step {k}"
                );
            }
        }
    }
}
