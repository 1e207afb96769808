//! Motion cueing (washout) algorithms: aircraft specific force and body rates at the pilot's
//! head in, platform pose relative to neutral out. Each algorithm is discretised for a fixed
//! step at construction, starts at rest for the trimmed input, and is pure and deterministic.

pub mod care;
pub mod classical;
pub mod deadzone;
pub mod linear;
pub mod mpc;
pub mod optimal;
pub mod optimal_design;
pub mod param_table;
pub mod params;
pub mod switcher;
pub mod vestibular;

use crate::frames::{Pose, PoseTrig, STANDARD_GRAVITY_MPS2};
use nalgebra::Vector3;

pub use params::{Algorithm, AlgorithmSpec, parse_list};
pub use switcher::SwitchableCueing;

/// The motion a cueing algorithm reproduces, at the pilot's head, body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionSample {
    /// Specific force `f = a − g` (m/s²); level unaccelerated flight ≈ (0, 0, −9.81).
    pub specific_force_mps2: Vector3<f64>,
    /// Body angular rates (p, q, r) (rad/s).
    pub rates_radps: Vector3<f64>,
}

impl MotionSample {
    /// At rest, level: the pilot feels 1 g through the seat.
    pub const AT_REST: MotionSample = MotionSample {
        specific_force_mps2: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY_MPS2),
        rates_radps: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Whether every component of the specific force and the rates is finite.
    pub fn is_finite(&self) -> bool {
        self.specific_force_mps2.iter().all(|v| v.is_finite())
            && self.rates_radps.iter().all(|v| v.is_finite())
    }
}

/// Internal channel signals worth plotting, all in the simulator base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelSignals {
    /// High-passed (onset) translational acceleration commanded to the platform (m/s²).
    pub hp_accel_mps2: [f64; 3],
    /// Tilt-coordination angles (roll, pitch) (rad).
    pub tilt_rad: [f64; 2],
    /// Tilt-coordination rates (roll, pitch) after the rate limit (rad/s).
    pub tilt_rate_radps: [f64; 2],
    /// High-passed Euler-angle rates (roll, pitch, yaw) (rad/s).
    pub hp_rate_radps: [f64; 3],
}

/// One step's result.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CueOutput {
    /// Platform pose relative to neutral, base frame.
    pub pose: Pose,
    /// Internal channel signals of this step, for plots.
    pub channels: ChannelSignals,
    /// The sines and cosines of `pose`'s angles, where the algorithm computed them anyway:
    /// the limiter takes them for a pose whose angles it lets through unchanged.
    pub pose_trig: Option<PoseTrig>,
}

/// A washout algorithm, discretised for one step size.
pub trait CueingAlgorithm: Send {
    /// Put every filter at rest for a constant input (the trimmed flight); returns the pose
    /// there, which the first `step` with the same input reproduces.
    fn reset(&mut self, input: &MotionSample) -> CueOutput;
    /// Advance one step with the new input.
    fn step(&mut self, input: &MotionSample) -> CueOutput;
    /// The full parameters, for `run.json`.
    fn parameters(&self) -> serde_json::Value;
    /// Run-time counters for `run.json` (the MPC's solves and fallbacks); `None` for
    /// algorithms without any.
    fn diagnostics(&self) -> Option<serde_json::Value> {
        None
    }
    /// Preview: the future input, `future[i]` being the sample `(i + 1)·spacing_s` after the
    /// one the next `step` receives. Only algorithms in a preview mode use it.
    fn set_preview(&mut self, _future: &[MotionSample], _spacing_s: f64) {}
    /// How far ahead (s) this algorithm wants the future input; `None`: it does not.
    fn preview_horizon_s(&self) -> Option<f64> {
        None
    }
    /// Whether the algorithm plans within the rig's workspace itself (the MPC), so that the
    /// lane's workspace planner ([`crate::platform::WorkspacePlanner`]) stands aside.
    fn plans_workspace(&self) -> bool {
        false
    }
}

/// Scale and limit the specific force's departure from 1 g, per axis. A platform cannot
/// scale gravity, so scaling acts on `f − (0, 0, −g)`; the limit clips each axis of the
/// scaled departure at ±`limit` (±inf included). A NaN axis counts as no departure (1 g on
/// that axis), so a bad sample can never poison the filters' state.
pub fn scale_specific_force(f: &Vector3<f64>, scale: f64, limit_mps2: f64) -> Vector3<f64> {
    let departure = (f + Vector3::new(0.0, 0.0, STANDARD_GRAVITY_MPS2)) * scale;
    departure.map(|v| clip_or_zero(v, limit_mps2)) - Vector3::new(0.0, 0.0, STANDARD_GRAVITY_MPS2)
}

/// Scale and clip body rates per axis; a NaN axis counts as zero rate.
pub fn scale_rates(w: &Vector3<f64>, scale: f64, limit_radps: f64) -> Vector3<f64> {
    (w * scale).map(|v| clip_or_zero(v, limit_radps))
}

/// `v` clipped to ±`limit`; NaN (also `0 × inf` and `inf − inf`) → 0.
fn clip_or_zero(v: f64, limit: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(-limit, limit)
    }
}
