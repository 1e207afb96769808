//! The one step loop: a motion source feeds every lane at the fixed step; the flight ends
//! with a typed [`Termination`].
//!
//! Preview: when a lane's algorithm asks for the future input (`mpc:preview=true`) and the
//! source's future is fixed ([`MotionSource::future_is_known`]: a scripted scenario, a
//! recording), the flight reads the source ahead by the longest such horizon and hands each
//! preview lane the samples ahead, every [`PREVIEW_SPACING_S`], before its step. The lanes
//! still see every sample at its own time, so the rows are those of the same flight. With a
//! pilot or a live simulator the future is not known: the algorithm gets no preview and runs
//! causal, which its diagnostics in `run.json` show.

use super::lane::Lane;
use super::rates::Rates;
use super::sink::{Counted, KeepRows, RowSink};
use super::source::{MotionSource, SourceEnd, SourceSample};
use super::{Row, Termination};
use crate::cueing::{AlgorithmSpec, MotionSample};
use crate::error::Result;
use crate::platform::Rig;
use std::collections::VecDeque;

/// Spacing of the future samples handed to a preview lane (s), or the step if longer.
pub const PREVIEW_SPACING_S: f64 = 0.01;

/// What one step produced.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// Flight time of the step (s).
    pub t_s: f64,
    /// The source's motion at that time.
    pub sample: &'a SourceSample,
    /// One row per lane, in lane order.
    pub rows: &'a [Row],
}

/// A flight: a motion source, the rig, and one lane per algorithm.
pub struct Flight<S: MotionSource> {
    source: S,
    rig: Rig,
    lanes: Vec<Lane>,
    dt_s: f64,
    step_index: u64,
    last: Option<SourceSample>,
    rows: Vec<Row>,
    ended: Option<Termination>,
    /// Samples read ahead of the step for preview lanes, the next step's first.
    ahead: VecDeque<SourceSample>,
    /// How the source ended while reading ahead, handed on once `ahead` is empty.
    ahead_end: Option<SourceEnd>,
    /// The future handed to preview lanes (scratch).
    preview: Vec<MotionSample>,
}

impl<S: MotionSource> Flight<S> {
    /// A flight of `source` through one lane per spec at step `dt_s`.
    pub fn new(source: S, rig: Rig, specs: &[AlgorithmSpec], dt_s: f64) -> Result<Self> {
        let lanes = specs
            .iter()
            .map(|s| Lane::new(s.clone(), &rig, dt_s))
            .collect::<Result<Vec<_>>>()?;
        Ok(Flight {
            source,
            rig,
            rows: Vec::with_capacity(lanes.len()),
            lanes,
            dt_s,
            step_index: 0,
            last: None,
            ended: None,
            ahead: VecDeque::new(),
            ahead_end: None,
            preview: Vec::new(),
        })
    }

    /// Steps to read ahead: the longest preview horizon of any lane, if the source's future
    /// is known; 0 otherwise.
    fn preview_steps(&self) -> usize {
        if !self.source.future_is_known() {
            return 0;
        }
        let horizon_s = self
            .lanes
            .iter()
            .filter_map(Lane::preview_horizon_s)
            .fold(0.0, f64::max);
        if horizon_s.is_finite() && horizon_s > 0.0 {
            (horizon_s / self.dt_s).ceil().min(1e7) as usize
        } else {
            0
        }
    }

    /// The source's sample for step `step_index`: read directly, or from the samples read
    /// ahead, after reading ahead to `preview_steps` beyond it.
    fn next_sample(&mut self, t_s: f64) -> std::result::Result<SourceSample, SourceEnd> {
        let wanted = self.preview_steps();
        if wanted == 0 && self.ahead.is_empty() && self.ahead_end.is_none() {
            return self.source.next(t_s, self.dt_s);
        }
        while self.ahead_end.is_none() && self.ahead.len() <= wanted {
            let t = (self.step_index + self.ahead.len() as u64) as f64 * self.dt_s;
            match self.source.next(t, self.dt_s) {
                Ok(sample) => self.ahead.push_back(sample),
                Err(end) => self.ahead_end = Some(end),
            }
        }
        match self.ahead.pop_front() {
            Some(sample) => Ok(sample),
            None => Err(self.ahead_end.take().unwrap_or(SourceEnd::EndOfInput)),
        }
    }

    /// Hand every preview lane the samples read ahead (after the one it steps with now).
    fn hand_out_preview(&mut self) {
        if self.ahead.is_empty() && self.ahead_end.is_none() {
            return;
        }
        let stride = ((PREVIEW_SPACING_S / self.dt_s).round() as usize).max(1);
        let spacing_s = stride as f64 * self.dt_s;
        self.preview.clear();
        self.preview.extend(
            self.ahead
                .iter()
                .skip(stride - 1)
                .step_by(stride)
                .map(|s| s.motion),
        );
        for lane in &mut self.lanes {
            if lane.preview_horizon_s().is_some() {
                lane.set_preview(&self.preview, spacing_s);
            }
        }
    }

    /// Advance one step: the first puts every lane at rest for the source's first motion.
    /// After the flight has ended, every call returns the same termination.
    pub fn step(&mut self) -> std::result::Result<Step<'_>, Termination> {
        if let Some(end) = &self.ended {
            return Err(end.clone());
        }
        let t_s = self.t_s();
        let sample = match self.next_sample(t_s) {
            Ok(sample) => sample,
            Err(end) => {
                let termination = Termination::from_source(end, t_s);
                self.ended = Some(termination.clone());
                return Err(termination);
            }
        };
        self.hand_out_preview();
        let first = self.step_index == 0;
        // The sample is kept where the step's result points to, and each row is written in
        // its place: no copy of either through a temporary.
        let sample = &*self.last.insert(sample);
        if first || self.rows.len() != self.lanes.len() {
            self.rows.clear();
            for lane in &mut self.lanes {
                self.rows.push(if first {
                    lane.reset(&self.rig, t_s, &sample.motion, sample.aircraft)
                } else {
                    lane.step(&self.rig, t_s, &sample.motion, sample.aircraft)
                });
            }
        } else {
            for (lane, row) in self.lanes.iter_mut().zip(&mut self.rows) {
                lane.step_into(&self.rig, t_s, sample, row);
            }
        }
        self.step_index += 1;
        Ok(Step {
            t_s,
            sample,
            rows: &self.rows,
        })
    }

    /// Flight time of the next step (s).
    pub fn t_s(&self) -> f64 {
        self.step_index as f64 * self.dt_s
    }

    /// Simulation step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.step_index
    }

    /// How the flight ended, once it has.
    pub fn ended(&self) -> Option<&Termination> {
        self.ended.as_ref()
    }

    /// The source's last motion.
    pub fn last_sample(&self) -> Option<&SourceSample> {
        self.last.as_ref()
    }

    /// The rows of the last step, one per lane.
    pub fn last_rows(&self) -> &[Row] {
        &self.rows
    }

    /// The motion source.
    pub fn source(&self) -> &S {
        &self.source
    }

    /// The motion source, to change its inputs (the pilot's controls, a script).
    pub fn source_mut(&mut self) -> &mut S {
        &mut self.source
    }

    /// The rig every lane drives.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The lanes, in order.
    pub fn lanes(&self) -> &[Lane] {
        &self.lanes
    }

    /// Add a lane; mid-flight it starts at rest for the last motion and its row there is
    /// returned (before the first step it starts with the others).
    pub fn add_lane(&mut self, spec: AlgorithmSpec) -> Result<Option<Row>> {
        let mut lane = Lane::new(spec, &self.rig, self.dt_s)?;
        let row = self.last.map(|s| {
            let t_s = (self.step_index.saturating_sub(1)) as f64 * self.dt_s;
            lane.reset(&self.rig, t_s, &s.motion, s.aircraft)
        });
        self.lanes.push(lane);
        Ok(row)
    }

    /// Remove lane `index` (no effect when out of range).
    pub fn remove_lane(&mut self, index: usize) {
        if index < self.lanes.len() {
            self.lanes.remove(index);
        }
    }

    /// Switch lane `index` to another algorithm or parameter set, without a jump.
    pub fn switch_lane(&mut self, index: usize, spec: AlgorithmSpec) -> Result<()> {
        match self.lanes.get_mut(index) {
            Some(lane) => lane.switch_to(spec),
            None => Ok(()),
        }
    }

    /// Fly to the end, keeping every `decimation`-th step's rows (the first included).
    pub fn run_to_end(self, decimation: usize) -> RunResult {
        let mut keep = KeepRows::new(self.lanes.len());
        // KeepRows never fails.
        let mut result = match self.run_into(decimation, &mut keep) {
            Ok(result) => result,
            Err(_) => unreachable!("keeping rows in memory cannot fail"),
        };
        for (lane, rows) in result.lanes.iter_mut().zip(keep.lanes) {
            lane.rows = rows;
        }
        result
    }

    /// Fly to the end, handing every `decimation`-th step's rows (the first included) to
    /// `sink` as they are produced; the result's lanes count the rows but hold none. A sink's
    /// error (a full disk) ends the flight with that error.
    pub fn run_into(mut self, decimation: usize, sink: &mut dyn RowSink) -> Result<RunResult> {
        let every = decimation.max(1) as u64;
        let mut counted = Counted::new(sink, self.lanes.len());
        let termination = loop {
            let keep = self.step_index.is_multiple_of(every);
            match self.step() {
                Ok(step) if keep => {
                    for (lane, row) in step.rows.iter().enumerate() {
                        counted.push(lane, row)?;
                    }
                }
                Ok(_) => {}
                Err(end) => break end,
            }
        };
        let counts = counted.counts;
        let mut result = self.result(Vec::new(), termination);
        for (lane, count) in result.lanes.iter_mut().zip(counts) {
            lane.logged_rows = count;
        }
        Ok(result)
    }

    /// The flight's result: `logs` (one list of rows per lane, in lane order; missing lists
    /// are empty) with each lane's parameters and limiter count, how it ended, and the
    /// source's description.
    pub fn result(&self, logs: Vec<Vec<Row>>, termination: Termination) -> RunResult {
        let mut logs = logs.into_iter();
        RunResult {
            source: self.source.describe(),
            lanes: self
                .lanes
                .iter()
                .map(|lane| {
                    let rows = logs.next().unwrap_or_default();
                    LaneLog {
                        spec: lane.spec().clone(),
                        parameters: lane.parameters(),
                        diagnostics: lane.diagnostics(),
                        limited_steps: lane.limited_steps(),
                        planner: lane.planner_counters(),
                        logged_rows: rows.len() as u64,
                        rows,
                    }
                })
                .collect(),
            termination,
        }
    }
}

/// A lane's logged rows and what `run.json` says of it.
#[derive(Debug, Clone)]
pub struct LaneLog {
    /// The algorithm.
    pub spec: AlgorithmSpec,
    /// Its full parameters.
    pub parameters: serde_json::Value,
    /// Its run-time counters (the MPC's solves and fallbacks), if it has any.
    pub diagnostics: Option<serde_json::Value>,
    /// Steps at which the workspace planner or limiter acted.
    pub limited_steps: u64,
    /// What the workspace planner did.
    pub planner: crate::platform::planner::PlannerCounters,
    /// Rows logged at the log rate (in `rows`, or streamed to a sink).
    pub logged_rows: u64,
    /// The logged rows, where they were kept in memory (empty when streamed).
    pub rows: Vec<Row>,
}

/// A finished flight: one log per lane, how it ended, and what its source was.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One per algorithm, in order.
    pub lanes: Vec<LaneLog>,
    /// How the flight ended.
    pub termination: Termination,
    /// The source's description (for `run.json`).
    pub source: serde_json::Value,
}

/// Fly `source` through `specs` on `rig` at `rates` to the end, streaming the logged rows
/// to `sink`.
pub fn fly_into<S: MotionSource>(
    source: S,
    rig: &Rig,
    specs: &[AlgorithmSpec],
    rates: Rates,
    sink: &mut dyn RowSink,
) -> Result<RunResult> {
    Flight::new(source, rig.clone(), specs, rates.dt_s())?.run_into(rates.decimation(), sink)
}

/// Fly `source` through `specs` on `rig` at `rates` to the end, keeping the logged rows.
pub fn fly<S: MotionSource>(
    source: S,
    rig: &Rig,
    specs: &[AlgorithmSpec],
    rates: Rates,
) -> Result<RunResult> {
    Ok(Flight::new(source, rig.clone(), specs, rates.dt_s())?.run_to_end(rates.decimation()))
}

impl Termination {
    fn from_source(end: SourceEnd, t_s: f64) -> Termination {
        match end {
            SourceEnd::EndOfInput => Termination::EndOfInput { t_s },
            SourceEnd::ReachedGround => Termination::ReachedGround { t_s },
            SourceEnd::Diverged(why) => Termination::Diverged { t_s, why },
            SourceEnd::Lost(why) => Termination::SourceLost { t_s, why },
        }
    }
}
