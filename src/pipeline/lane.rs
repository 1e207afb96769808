//! One algorithm's chain: cueing → workspace planner → workspace limiter → inverse kinematics →
//! felt motion.

use super::source::SourceSample;
use super::{AircraftRecord, Row};
use crate::cueing::{AlgorithmSpec, CueOutput, CueingAlgorithm, MotionSample, SwitchableCueing};
use crate::error::{Error, InputError, Result};
use crate::frames::Pose;
use crate::platform::{
    FeltMotion, FeltMotionTracker, Limited, Rig, WorkspaceLimiter, WorkspacePlanner,
};

/// One algorithm's chain, stepped at the flight's fixed rate.
pub struct Lane {
    spec: AlgorithmSpec,
    /// The rig the algorithm is designed for (the MPC plans in its workspace).
    rig: Rig,
    cueing: SwitchableCueing,
    /// Brakes the command ahead of the workspace's boundary (see [`WorkspacePlanner`]).
    planner: WorkspacePlanner,
    /// Whether the planner is in use: not for an algorithm that plans within the workspace
    /// itself. After a switch to one, an engaged planner runs on until its offset is at rest.
    planner_on: bool,
    /// The planner was switched on mid-flight and starts at rest at the next command.
    planner_reset_pending: bool,
    limiter: WorkspaceLimiter,
    /// Steps at which the pose let through differed from the command.
    limited_steps: u64,
    felt: FeltMotionTracker,
    dt_s: f64,
}

impl Lane {
    /// Design the algorithm for step `dt_s`; a design failure is bad input naming the lane.
    pub fn new(spec: AlgorithmSpec, rig: &Rig, dt_s: f64) -> Result<Lane> {
        let algorithm = build(&spec, rig, dt_s)?;
        let planner_on = !algorithm.plans_workspace();
        let planner = WorkspacePlanner::new(rig, dt_s);
        // The limiter's band widens with a fast command unless the planner brakes it ahead
        // of time. The setting is per lane, whatever algorithm is switched in: an `mpc` lane
        // (no planner in front; it plans within the workspace itself) keeps the fixed knee
        // too, and where the planner stands aside (a step beyond its `MAX_STEP_S`) every
        // lane's band widens.
        let limiter = WorkspaceLimiter::new(rig, &Pose::NEUTRAL, dt_s);
        let limiter = if planner.stands_aside() {
            limiter
        } else {
            limiter.behind_planner()
        };
        Ok(Lane {
            spec,
            rig: rig.clone(),
            cueing: SwitchableCueing::new(algorithm, dt_s),
            planner,
            planner_on,
            planner_reset_pending: false,
            limiter,
            limited_steps: 0,
            felt: FeltMotionTracker::new(rig, &Pose::NEUTRAL, dt_s),
            dt_s,
        })
    }

    /// What this lane runs.
    pub fn spec(&self) -> &AlgorithmSpec {
        &self.spec
    }

    /// The algorithm's full parameters, for `run.json`.
    pub fn parameters(&self) -> serde_json::Value {
        self.cueing.algorithm().parameters()
    }

    /// Steps at which the workspace planner or limiter acted.
    pub fn limited_steps(&self) -> u64 {
        self.limited_steps
    }

    /// The workspace planner's counters.
    pub fn planner_counters(&self) -> crate::platform::planner::PlannerCounters {
        self.planner.counters
    }

    /// The algorithm's run-time counters, for `run.json` (the MPC's solves and fallbacks).
    pub fn diagnostics(&self) -> Option<serde_json::Value> {
        self.cueing.algorithm().diagnostics()
    }

    /// How far ahead (s) the algorithm wants the future input, if it runs in a preview mode.
    pub fn preview_horizon_s(&self) -> Option<f64> {
        self.cueing.algorithm().preview_horizon_s()
    }

    /// Hand the future input to the algorithm before the next step.
    pub fn set_preview(&mut self, future: &[MotionSample], spacing_s: f64) {
        self.cueing.set_preview(future, spacing_s);
    }

    /// Put every stage at rest for `sample` (the first instant of a flight, or a lane added
    /// mid-flight); returns the row there.
    pub fn reset(
        &mut self,
        rig: &Rig,
        t_s: f64,
        sample: &MotionSample,
        aircraft: Option<AircraftRecord>,
    ) -> Row {
        let cue = self.cueing.reset(sample);
        self.planner.reset(&cue.pose);
        self.planner_reset_pending = false;
        let limited = self.limiter.reset(rig, &cue.pose);
        self.felt = FeltMotionTracker::new(rig, &limited.pose, self.dt_s);
        let felt = self.felt.at_rest();
        row(t_s, sample, aircraft, &cue, &limited, felt)
    }

    /// Advance one step with the new input.
    #[inline]
    pub fn step(
        &mut self,
        rig: &Rig,
        t_s: f64,
        sample: &MotionSample,
        aircraft: Option<AircraftRecord>,
    ) -> Row {
        let (cue, limited, felt) = self.advance(rig, sample);
        row(t_s, sample, aircraft, &cue, &limited, felt)
    }

    /// [`Lane::step`], writing the row in place of the last one.
    #[inline]
    pub fn step_into(&mut self, rig: &Rig, t_s: f64, sample: &SourceSample, out: &mut Row) {
        let (cue, limited, felt) = self.advance(rig, &sample.motion);
        *out = row(t_s, &sample.motion, sample.aircraft, &cue, &limited, felt);
    }

    /// The chain for one input: cueing, limiter (with IK), felt motion.
    #[inline]
    fn advance(&mut self, rig: &Rig, sample: &MotionSample) -> (CueOutput, Limited, FeltMotion) {
        let cue = self.cueing.step(sample);
        if self.planner_reset_pending {
            self.planner.reset(&cue.pose);
            self.planner_reset_pending = false;
        }
        let planned = if self.planner_on || self.planner.engaged() {
            self.planner.apply(&cue.pose)
        } else {
            cue.pose
        };
        let mut limited = self
            .limiter
            .apply_known(rig, &planned, cue.pose_trig.as_ref());
        limited.limited = limited.pose != cue.pose;
        self.limited_steps += u64::from(limited.limited);
        let felt = self.felt.step_with_trig(rig, &limited.pose, &limited.trig);
        (cue, limited, felt)
    }

    /// Switch to another algorithm or parameter set mid-flight, without a jump.
    pub fn switch_to(&mut self, spec: AlgorithmSpec) -> Result<()> {
        let algorithm = build(&spec, &self.rig, self.dt_s)?;
        let planner_on = !algorithm.plans_workspace();
        self.planner_reset_pending = planner_on
            && (self.planner_reset_pending || (!self.planner_on && !self.planner.engaged()));
        self.planner_on = planner_on;
        self.cueing.switch_to(algorithm);
        self.spec = spec;
        Ok(())
    }
}

/// Design `spec` for `rig` and step `dt_s`; a design failure is bad input naming the
/// algorithm as the user chose it.
fn build(spec: &AlgorithmSpec, rig: &Rig, dt_s: f64) -> Result<Box<dyn CueingAlgorithm>> {
    spec.build_for_rig(rig, dt_s).map_err(|e| {
        Error::from(InputError::new(
            format!("algorithm `{}`", spec.choice),
            format!("cannot design `{}`: {e}", spec.label),
        ))
    })
}

fn row(
    t_s: f64,
    sample: &MotionSample,
    aircraft: Option<AircraftRecord>,
    cue: &CueOutput,
    limited: &Limited,
    felt: FeltMotion,
) -> Row {
    Row {
        t_s,
        aircraft,
        motion: *sample,
        felt,
        command: cue.pose,
        pose: limited.pose,
        legs_m: limited.lengths_m,
        limited: limited.limited,
        channels: cue.channels,
    }
}
