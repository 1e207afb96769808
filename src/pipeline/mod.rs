//! The one flight pipeline every caller drives (run, cue, compare, tune, fly, bench):
//!
//! ```text
//! motion source ──▶ motion sample ──▶ every lane: cueing → workspace limiter → IK → felt
//! (aircraft, recording, …)                        motion ──▶ one Row per lane per step
//! ```
//!
//! [`Flight`] owns the source, the rig and the lanes; [`Flight::step`] returns the step's
//! rows or a typed [`Termination`]. Pure: the time step is data, nothing reads a clock.

mod aircraft_source;
mod flight;
mod lane;
mod rates;
mod recorded;
mod sink;
mod source;

pub use aircraft_source::{
    AircraftSource, DIVERGED_AIRSPEED_MPS, DIVERGED_RATE_RADPS, DIVERGED_SPECIFIC_FORCE_MPS2,
    PREFLIGHT_DISTURBANCE_RADPS, PREFLIGHT_S, StartError,
};
pub use flight::{Flight, LaneLog, RunResult, Step, fly, fly_into};
pub use lane::Lane;
pub use rates::Rates;
pub use recorded::RecordedSource;
pub use sink::{Counted, KeepRows, RowSink};
pub use source::{MotionSource, SourceEnd, SourceSample};

use crate::aircraft::{AircraftOutputs, Controls};
use crate::cueing::{ChannelSignals, MotionSample};
use crate::frames::Pose;
use crate::platform::FeltMotion;

/// Aircraft-side values of one instant (absent for recorded and live motion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftRecord {
    /// The controls flown.
    pub controls: Controls,
    /// What the aircraft did.
    pub outputs: AircraftOutputs,
}

/// One instant of one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Flight time (s).
    pub t_s: f64,
    /// The aircraft's controls and outputs, where the source is the built-in aircraft.
    pub aircraft: Option<AircraftRecord>,
    /// The motion the cueing was given.
    pub motion: MotionSample,
    /// What the pilot feels on the platform.
    pub felt: FeltMotion,
    /// The platform pose the cueing commanded, before the workspace limiter.
    pub command: Pose,
    /// The platform pose after the workspace limiter.
    pub pose: Pose,
    /// The six actuator lengths (m).
    pub legs_m: [f64; 6],
    /// True when the limiter changed the command.
    pub limited: bool,
    /// The algorithm's internal channel signals.
    pub channels: ChannelSignals,
}

/// How a flight ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Termination {
    /// The input is over (scenario duration, last recorded sample) at this time (s).
    EndOfInput {
        /// Time of the first step past the input (s).
        t_s: f64,
    },
    /// The aircraft reached altitude 0 (there is no ground model) at this time (s).
    ReachedGround {
        /// Time of ground contact (s).
        t_s: f64,
    },
    /// The flight model's state became non-finite or absurd.
    Diverged {
        /// Time of divergence (s).
        t_s: f64,
        /// Which quantity.
        why: String,
    },
    /// A live source stopped delivering.
    SourceLost {
        /// Time the source was lost (s).
        t_s: f64,
        /// Why.
        why: String,
    },
}

impl Termination {
    /// True when the flight ran to the end of its input.
    pub fn is_complete(&self) -> bool {
        matches!(self, Termination::EndOfInput { .. })
    }

    /// The time the flight ended (s).
    pub fn t_s(&self) -> f64 {
        match self {
            Termination::EndOfInput { t_s }
            | Termination::ReachedGround { t_s }
            | Termination::Diverged { t_s, .. }
            | Termination::SourceLost { t_s, .. } => *t_s,
        }
    }

    /// Short machine-readable status for `run.json`.
    pub fn status(&self) -> &'static str {
        match self {
            Termination::EndOfInput { .. } => "completed",
            Termination::ReachedGround { .. } => "reached_ground",
            Termination::Diverged { .. } => "diverged",
            Termination::SourceLost { .. } => "source_lost",
        }
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Termination::EndOfInput { t_s } => write!(f, "the input ended at t = {t_s:.3} s"),
            Termination::ReachedGround { t_s } => write!(
                f,
                "the aircraft reached altitude 0 m at t = {t_s:.3} s (there is no ground model)"
            ),
            Termination::Diverged { t_s, why } => {
                write!(f, "the flight model diverged at t = {t_s:.3} s ({why})")
            }
            Termination::SourceLost { t_s, why } => {
                write!(f, "the motion source was lost at t = {t_s:.3} s ({why})")
            }
        }
    }
}
