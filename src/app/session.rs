//! The live simulation behind the window: the aircraft flown by the pilot (or a scenario),
//! one lane per algorithm, stepped at the fixed simulation rate from an accumulator driven by
//! wall time with a catch-up cap, plot histories, and recording. Wall time comes in as data,
//! so the session is testable without a window.

use super::history::Series;
use crate::aircraft::{Aircraft, AircraftModel, AircraftOutputs, Controls, Trim, trim};
use crate::cueing::{AlgorithmSpec, MotionSample};
use crate::error::{Error, Result};
use crate::platform::Rig;
use crate::scenario::runner::AircraftRecord;
use crate::scenario::{Lane, Row, Scenario};
use std::collections::VecDeque;

/// Plot resolution (Hz) and history length (s).
pub const PLOT_HZ: f64 = 10.0;
/// Rate of recorded rows and of the live metrics (Hz), as the `run` CSV's default.
pub const RECORD_HZ: f64 = 100.0;
pub const HISTORY_S: f64 = 60.0;
/// Wall time beyond which the session stops catching up and drops time (s).
pub const MAX_CATCH_UP_S: f64 = 0.25;

/// Plot series of one lane (what the platform delivers).
pub struct LaneHistory {
    pub sim_f: [Series; 3],
    pub sim_w: [Series; 3],
    pub hp_accel: [Series; 3],
    pub tilt: [Series; 2],
    pub tilt_rate: [Series; 2],
    pub hp_rate: [Series; 3],
    pub legs: [Series; 6],
}

impl LaneHistory {
    fn new(span: usize) -> Self {
        let s = || Series::new(span);
        LaneHistory {
            sim_f: [s(), s(), s()],
            sim_w: [s(), s(), s()],
            hp_accel: [s(), s(), s()],
            tilt: [s(), s()],
            tilt_rate: [s(), s()],
            hp_rate: [s(), s(), s()],
            legs: [s(), s(), s(), s(), s(), s()],
        }
    }

    fn push(&mut self, row: &Row) {
        let t = row.t_s;
        for i in 0..3 {
            self.sim_f[i].push(t, row.felt.specific_force_mps2[i]);
            self.sim_w[i].push(t, row.felt.rates_radps[i]);
            self.hp_accel[i].push(t, row.channels.hp_accel_mps2[i]);
            self.hp_rate[i].push(t, row.channels.hp_rate_radps[i]);
        }
        for i in 0..2 {
            self.tilt[i].push(t, row.channels.tilt_rad[i]);
            self.tilt_rate[i].push(t, row.channels.tilt_rate_radps[i]);
        }
        for i in 0..6 {
            self.legs[i].push(t, row.legs_m[i]);
        }
    }
}

/// Plot series of the aircraft (what the pilot would feel in the aircraft).
pub struct AircraftHistory {
    pub f: [Series; 3],
    pub w: [Series; 3],
}

/// One algorithm running live.
pub struct LiveLane {
    pub lane: Lane,
    pub history: LaneHistory,
    pub last: Option<Row>,
    /// The last 60 s of rows at the record rate, for live metrics.
    pub recent: VecDeque<Row>,
    recording: Option<Vec<Row>>,
}

/// Result of one `advance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    pub steps: usize,
    /// Wall time dropped by the catch-up cap (s).
    pub dropped_s: f64,
}

pub struct LiveSession {
    pub model: AircraftModel,
    pub rig: Rig,
    pub dt_s: f64,
    pub aircraft: Aircraft,
    pub trim: Trim,
    pub lanes: Vec<LiveLane>,
    pub aircraft_history: AircraftHistory,
    pub t_s: f64,
    pub paused: bool,
    pub last_outputs: AircraftOutputs,
    pub last_controls: Controls,
    /// A scenario playing instead of the pilot, with its start time.
    pub scenario: Option<(Scenario, f64)>,
    /// Why the flight stopped (the ground, a non-finite state).
    pub ended: Option<String>,
    accumulator_s: f64,
    step_index: u64,
    rate_window: VecDeque<(f64, usize)>,
    dropped_recently_s: f64,
}

fn span() -> usize {
    (HISTORY_S * PLOT_HZ) as usize
}

fn recent_span() -> usize {
    (HISTORY_S * RECORD_HZ) as usize
}

impl LiveSession {
    pub fn new(
        model: AircraftModel,
        rig: Rig,
        specs: &[AlgorithmSpec],
        airspeed_mps: f64,
        altitude_m: f64,
        rate_hz: f64,
    ) -> Result<Self> {
        let trimmed = trim(&model, airspeed_mps, altitude_m).map_err(Error::internal)?;
        let dt_s = 1.0 / rate_hz;
        let aircraft = Aircraft::new(model.clone(), trimmed.state);
        let last_outputs = aircraft.outputs(&trimmed.controls);
        let s = || Series::new(span());
        let mut session = LiveSession {
            model,
            rig,
            dt_s,
            aircraft,
            trim: trimmed,
            lanes: Vec::new(),
            aircraft_history: AircraftHistory {
                f: [s(), s(), s()],
                w: [s(), s(), s()],
            },
            t_s: 0.0,
            paused: false,
            last_outputs,
            last_controls: trimmed.controls,
            scenario: None,
            ended: None,
            accumulator_s: 0.0,
            step_index: 0,
            rate_window: VecDeque::new(),
            dropped_recently_s: 0.0,
        };
        for spec in specs {
            session.add_lane(spec.clone())?;
        }
        Ok(session)
    }

    fn sample(&self) -> MotionSample {
        MotionSample {
            specific_force_mps2: self.last_outputs.specific_force_pilot_mps2,
            rates_radps: self.last_outputs.rates_body_radps,
        }
    }

    /// Add an algorithm; it starts at rest for the current motion.
    pub fn add_lane(&mut self, spec: AlgorithmSpec) -> Result<()> {
        let mut lane = Lane::new(spec, &self.rig, self.dt_s)?;
        let sample = self.sample();
        lane.advance(&self.rig, self.t_s, &sample, None, true, true);
        let last = lane.rows.pop();
        self.lanes.push(LiveLane {
            lane,
            history: LaneHistory::new(span()),
            last,
            recent: VecDeque::with_capacity(recent_span()),
            recording: None,
        });
        Ok(())
    }

    pub fn remove_lane(&mut self, index: usize) {
        if index < self.lanes.len() && self.lanes.len() > 1 {
            self.lanes.remove(index);
        }
    }

    /// Switch lane `index` to another algorithm or parameter set, without a jump.
    pub fn switch_algorithm(&mut self, index: usize, spec: AlgorithmSpec) -> Result<()> {
        let algorithm = spec.build(self.dt_s).map_err(Error::internal)?;
        if let Some(l) = self.lanes.get_mut(index) {
            l.lane.cueing.switch_to(algorithm);
            l.lane.spec = spec;
        }
        Ok(())
    }

    /// Back to the trimmed state of the current trim; clears the plots.
    pub fn reset_to_trim(&mut self) -> Result<()> {
        let (v, h) = (self.trim_airspeed(), self.trim_altitude());
        self.retrim(v, h)
    }

    fn trim_airspeed(&self) -> f64 {
        self.trim.state.velocity_body_mps.norm()
    }

    fn trim_altitude(&self) -> f64 {
        self.trim.state.altitude_m()
    }

    /// Re-trim at the current airspeed and altitude (or the given ones) and restart there.
    pub fn retrim(&mut self, airspeed_mps: f64, altitude_m: f64) -> Result<()> {
        let trimmed = trim(&self.model, airspeed_mps, altitude_m).map_err(Error::internal)?;
        self.trim = trimmed;
        self.aircraft = Aircraft::new(self.model.clone(), trimmed.state);
        self.last_outputs = self.aircraft.outputs(&trimmed.controls);
        self.last_controls = trimmed.controls;
        self.ended = None;
        self.accumulator_s = 0.0;
        let specs: Vec<AlgorithmSpec> = self.lanes.iter().map(|l| l.lane.spec.clone()).collect();
        self.lanes.clear();
        for series in self
            .aircraft_history
            .f
            .iter_mut()
            .chain(self.aircraft_history.w.iter_mut())
        {
            series.clear();
        }
        for spec in specs {
            self.add_lane(spec)?;
        }
        Ok(())
    }

    pub fn retrim_here(&mut self) -> Result<()> {
        let (v, h) = (self.last_outputs.airspeed_mps, self.last_outputs.altitude_m);
        self.retrim(v, h)
    }

    /// Play a scenario: re-trim to its start and let it drive the controls.
    pub fn play_scenario(&mut self, scenario: Scenario) -> Result<()> {
        self.retrim(scenario.trim.airspeed_mps, scenario.trim.altitude_m)?;
        self.scenario = Some((scenario, self.t_s));
        Ok(())
    }

    pub fn start_recording(&mut self) {
        for l in &mut self.lanes {
            l.recording = Some(Vec::new());
        }
    }

    pub fn is_recording(&self) -> bool {
        self.lanes.iter().any(|l| l.recording.is_some())
    }

    /// Stop recording; returns (label, rows) per lane, in the `run` CSV format's rows.
    pub fn stop_recording(&mut self) -> Vec<(String, Vec<Row>)> {
        self.lanes
            .iter_mut()
            .filter_map(|l| l.recording.take().map(|r| (l.lane.spec.label.clone(), r)))
            .collect()
    }

    /// Perception and workspace metrics of every lane over its recent rows.
    pub fn live_metrics(&self) -> Vec<(String, crate::evaluate::Metrics)> {
        let thresholds = crate::evaluate::Thresholds::default();
        self.lanes
            .iter()
            .filter(|l| l.recent.len() > 10)
            .map(|l| {
                let rows: Vec<Row> = l.recent.iter().copied().collect();
                (
                    l.lane.spec.label.clone(),
                    crate::evaluate::evaluate(&rows, &self.rig, &thresholds),
                )
            })
            .collect()
    }

    /// Simulation steps per wall second over the last second.
    pub fn sim_rate_hz(&self) -> f64 {
        let (wall, steps) = self
            .rate_window
            .iter()
            .fold((0.0, 0usize), |(w, s), (dw, ds)| (w + dw, s + ds));
        if wall > 0.0 { steps as f64 / wall } else { 0.0 }
    }

    /// True when the simulation could not keep up with wall time recently.
    pub fn behind_real_time(&self) -> bool {
        self.dropped_recently_s > 0.0
    }

    /// Advance by `wall_dt_s` of wall time with the pilot's controls.
    pub fn advance(&mut self, wall_dt_s: f64, pilot: Controls) -> Advance {
        let wall = if wall_dt_s.is_finite() {
            wall_dt_s.max(0.0)
        } else {
            0.0
        };
        let mut dropped = 0.0;
        let mut steps = 0usize;
        if !self.paused && self.ended.is_none() {
            self.accumulator_s += wall;
            if self.accumulator_s > MAX_CATCH_UP_S {
                dropped = self.accumulator_s - MAX_CATCH_UP_S;
                self.accumulator_s = MAX_CATCH_UP_S;
            }
            // A tolerance of 1e-9 of a step absorbs the rounding of repeated subtraction.
            while self.accumulator_s >= self.dt_s * (1.0 - 1e-9) && self.ended.is_none() {
                self.accumulator_s -= self.dt_s;
                self.step(pilot);
                steps += 1;
            }
        }
        // Rate meter over the last second of wall time.
        self.rate_window.push_back((wall, steps));
        let mut total: f64 = self.rate_window.iter().map(|e| e.0).sum();
        while total > 1.0 && self.rate_window.len() > 1 {
            total -= self.rate_window.pop_front().map(|e| e.0).unwrap_or(0.0);
        }
        self.dropped_recently_s = if dropped > 0.0 {
            1.0
        } else {
            (self.dropped_recently_s - wall).max(0.0)
        };
        Advance {
            steps,
            dropped_s: dropped,
        }
    }

    fn step(&mut self, pilot: Controls) {
        let controls = match &self.scenario {
            Some((s, t0)) if self.t_s - t0 <= s.duration_s => {
                s.controls_at(self.t_s - t0, &self.trim.controls)
            }
            _ => pilot.sanitized(),
        };
        let outputs = self.aircraft.step(&controls, self.dt_s);
        let sample = MotionSample {
            specific_force_mps2: outputs.specific_force_pilot_mps2,
            rates_radps: outputs.rates_body_radps,
        };
        if !sample.is_finite() || !self.aircraft.state.is_finite() {
            self.ended = Some(format!(
                "the flight model became non-finite at t = {:.2} s",
                self.t_s
            ));
            return;
        }
        if outputs.altitude_m <= 0.0 {
            self.ended = Some(format!(
                "the aircraft reached the ground at t = {:.2} s (no ground model): reset or re-trim",
                self.t_s
            ));
            return;
        }
        self.last_outputs = outputs;
        self.last_controls = controls;
        let every = |hz: f64| (1.0 / (self.dt_s * hz)).round().max(1.0) as u64;
        let log = self.step_index.is_multiple_of(every(RECORD_HZ));
        let plot = self.step_index.is_multiple_of(every(PLOT_HZ));
        let record = Some(AircraftRecord { controls, outputs });
        for l in &mut self.lanes {
            l.lane
                .advance(&self.rig, self.t_s, &sample, record, false, log);
            if let Some(row) = l.lane.rows.pop() {
                if plot {
                    l.history.push(&row);
                }
                if l.recent.len() >= recent_span() {
                    l.recent.pop_front();
                }
                l.recent.push_back(row);
                if let Some(rec) = &mut l.recording {
                    rec.push(row);
                }
                l.last = Some(row);
            }
        }
        if plot {
            for i in 0..3 {
                self.aircraft_history.f[i].push(self.t_s, outputs.specific_force_pilot_mps2[i]);
                self.aircraft_history.w[i].push(self.t_s, outputs.rates_body_radps[i]);
            }
        }
        self.t_s += self.dt_s;
        self.step_index += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cueing::parse_list;

    fn session() -> LiveSession {
        LiveSession::new(
            AircraftModel::load("c172").unwrap(),
            Rig::load("default").unwrap(),
            &parse_list("classical,optimal").unwrap(),
            50.0,
            1000.0,
            1000.0,
        )
        .unwrap()
    }

    #[test]
    fn keeps_the_fixed_rate_at_any_frame_rate() {
        for fps in [30.0, 60.0, 144.0] {
            let mut s = session();
            let trim = s.trim.controls;
            for _ in 0..(10.0 * fps) as usize {
                s.advance(1.0 / fps, trim);
            }
            assert!((s.t_s - 10.0).abs() < 2e-3, "{fps} fps: sim time {}", s.t_s);
            assert!(
                (s.sim_rate_hz() - 1000.0).abs() < 10.0,
                "{}",
                s.sim_rate_hz()
            );
            assert!(!s.behind_real_time());
        }
    }

    #[test]
    fn catch_up_is_capped_and_reported() {
        let mut s = session();
        let a = s.advance(2.0, s.trim.controls);
        assert_eq!(a.steps, (MAX_CATCH_UP_S / 0.001).round() as usize);
        assert!((a.dropped_s - (2.0 - MAX_CATCH_UP_S)).abs() < 1e-9);
        assert!(s.behind_real_time());
    }

    #[test]
    fn pause_stops_time_and_scenario_drives_controls() {
        let mut s = session();
        s.paused = true;
        s.advance(0.5, s.trim.controls);
        assert_eq!(s.t_s, 0.0);
        s.paused = false;
        s.play_scenario(Scenario::load("throttle-step").unwrap())
            .unwrap();
        for _ in 0..(11.0 * 60.0) as usize {
            s.advance(1.0 / 60.0, Controls::default());
        }
        assert_eq!(
            s.last_controls.throttle, 1.0,
            "the scenario's full throttle, not the pilot's idle"
        );
        assert!(
            s.lanes
                .iter()
                .all(|l| !l.history.legs[0].points().is_empty())
        );
    }

    #[test]
    fn switching_and_recording() {
        let mut s = session();
        s.start_recording();
        for _ in 0..60 {
            s.advance(1.0 / 60.0, s.trim.controls);
        }
        s.switch_algorithm(0, crate::cueing::params::built_in("deadzone").unwrap())
            .unwrap();
        for _ in 0..60 {
            s.advance(1.0 / 60.0, s.trim.controls);
        }
        let metrics = s.live_metrics();
        assert_eq!(metrics.len(), 2);
        assert!(metrics.iter().all(|(_, m)| m.workspace.limited_s == 0.0));
        let rec = s.stop_recording();
        assert_eq!(rec.len(), 2);
        assert_eq!(rec[0].0, "deadzone");
        assert!(
            (rec[0].1.len() as i64 - 200).abs() <= 2,
            "{} rows at 100 Hz over 2 s",
            rec[0].1.len()
        );
    }
}
