//! Switching algorithms (or their parameters) mid-run without a jump of the platform.
//!
//! At a switch the new algorithm is put at rest for the current input, and the difference
//! between the old output and the new one (pose Δp and pose rate Δv) is carried as an
//! offset that decays as a critically damped second-order motion:
//! `offset(τ) = (Δp + (Δv + λΔp)·τ)·e^(−λτ)`, which starts at Δp with rate Δv, so pose and
//! pose rate are continuous, and the offset's acceleration is at most about `λ²|Δp|`.

use super::{CueOutput, CueingAlgorithm, MotionSample};
use crate::frames::Pose;

/// Default hand-over rate λ (rad/s): a 0.1 m difference returns with ≤ 0.1 m/s².
pub const DEFAULT_HANDOVER_RADPS: f64 = 1.0;

#[derive(Debug, Clone, Copy)]
struct Handover {
    offset: [f64; 6],
    rate: [f64; 6],
    elapsed_s: f64,
}

/// An algorithm that can be replaced while running.
pub struct SwitchableCueing {
    algorithm: Box<dyn CueingAlgorithm>,
    dt_s: f64,
    handover_radps: f64,
    handover: Option<Handover>,
    /// The pose of the last output and of the one before it.
    last_pose: Pose,
    previous_pose: Pose,
    last_input: MotionSample,
}

impl SwitchableCueing {
    /// Wrap `algorithm`, discretised for the step `dt_s` (s), with the default hand-over
    /// rate [`DEFAULT_HANDOVER_RADPS`].
    pub fn new(algorithm: Box<dyn CueingAlgorithm>, dt_s: f64) -> Self {
        SwitchableCueing {
            algorithm,
            dt_s,
            handover_radps: DEFAULT_HANDOVER_RADPS,
            handover: None,
            last_pose: Pose::NEUTRAL,
            previous_pose: Pose::NEUTRAL,
            last_input: MotionSample::AT_REST,
        }
    }

    /// Put the current algorithm at rest for `input` and drop any hand-over in progress.
    pub fn reset(&mut self, input: &MotionSample) -> CueOutput {
        self.handover = None;
        let out = self.algorithm.reset(input);
        (self.last_pose, self.previous_pose) = (out.pose, out.pose);
        self.last_input = *input;
        out
    }

    /// Replace the algorithm; the platform continues from where it is.
    pub fn switch_to(&mut self, mut algorithm: Box<dyn CueingAlgorithm>) {
        let start = algorithm.reset(&self.last_input).pose.to_array();
        let now = self.last_pose.to_array();
        let before = self.previous_pose.to_array();
        self.handover = Some(Handover {
            offset: std::array::from_fn(|i| now[i] - start[i]),
            rate: std::array::from_fn(|i| (now[i] - before[i]) / self.dt_s),
            elapsed_s: 0.0,
        });
        self.algorithm = algorithm;
    }

    /// The algorithm running now.
    pub fn algorithm(&self) -> &dyn CueingAlgorithm {
        self.algorithm.as_ref()
    }

    /// Hand the future input to the running algorithm (see
    /// [`CueingAlgorithm::set_preview`]).
    pub fn set_preview(&mut self, future: &[MotionSample], spacing_s: f64) {
        self.algorithm.set_preview(future, spacing_s);
    }

    /// Advance one step: the algorithm's output plus the decaying hand-over offset.
    pub fn step(&mut self, input: &MotionSample) -> CueOutput {
        let mut out = self.algorithm.step(input);
        if let Some(h) = &mut self.handover {
            h.elapsed_s += self.dt_s;
            let (l, t) = (self.handover_radps, h.elapsed_s);
            let decay = (-l * t).exp();
            let mut pose = out.pose.to_array();
            for ((p, offset), rate) in pose.iter_mut().zip(h.offset).zip(h.rate) {
                *p += (offset + (rate + l * offset) * t) * decay;
            }
            out.pose = Pose::from_array(pose);
            if l * t > 40.0 {
                self.handover = None;
            }
        }
        self.previous_pose = self.last_pose;
        self.last_pose = out.pose;
        self.last_input = *input;
        out
    }
}
