//! Where a flight's motion comes from. A source is asked for the motion at each fixed step;
//! it answers with the motion (and, for the built-in aircraft, what the aircraft did) or with
//! why the flight cannot go on.

use super::AircraftRecord;
use crate::cueing::MotionSample;

/// The motion at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceSample {
    /// Specific force and body rates at the pilot's head.
    pub motion: MotionSample,
    /// Controls and outputs of the built-in aircraft (`None` for recorded or live motion).
    pub aircraft: Option<AircraftRecord>,
}

/// Why a source gives no more motion.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceEnd {
    /// The input is over: the scenario's duration or the recording's last sample.
    EndOfInput,
    /// The aircraft reached altitude 0 (there is no ground model).
    ReachedGround,
    /// The flight model's state became non-finite or absurd; the text says which quantity.
    Diverged(String),
    /// A live source stopped delivering; the text says why.
    Lost(String),
}

/// A motion source: the built-in aircraft, recorded motion, or (later) a live simulator.
pub trait MotionSource {
    /// The motion at time `t_s` of the flight, `dt_s` after the previous call (the first call
    /// is at `t_s = 0`). Pure for the built-in sources: the same calls give the same answers.
    fn next(&mut self, t_s: f64, dt_s: f64) -> Result<SourceSample, SourceEnd>;

    /// A description for `run.json` (`{"kind": …, …}`).
    fn describe(&self) -> serde_json::Value;

    /// Whether the motion ahead is fixed before it is flown (a scripted scenario flown to
    /// its end, a recording), so that a flight may read ahead for algorithms in a preview
    /// mode. False for anything a pilot or a live simulator drives.
    fn future_is_known(&self) -> bool {
        false
    }
}

impl<S: MotionSource + ?Sized> MotionSource for Box<S> {
    fn next(&mut self, t_s: f64, dt_s: f64) -> Result<SourceSample, SourceEnd> {
        (**self).next(t_s, dt_s)
    }

    fn describe(&self) -> serde_json::Value {
        (**self).describe()
    }

    fn future_is_known(&self) -> bool {
        (**self).future_is_known()
    }
}
