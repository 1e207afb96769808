//! The live simulation behind the window: a [`Flight`] of the built-in aircraft flown by the
//! pilot (or a scenario) or of a live simulator (FlightGear, X-Plane, a replayed recording),
//! one lane per algorithm, stepped at the fixed simulation rate from an accumulator driven by
//! wall time with a catch-up cap, plot histories, and recording. Wall time comes in as data,
//! so the session is testable without a window; a live source's packets are stamped with the
//! flight time they are stepped at (the frame's end), so pause and the catch-up cap keep the
//! live source's timeout in flight time.

use super::history::Series;
use crate::aircraft::{AircraftModel, Controls, Trim};
use crate::cueing::AlgorithmSpec;
use crate::error::Result;
use crate::pipeline::{
    AircraftRecord, AircraftSource, Flight, MotionSource, Row, SourceEnd, SourceSample, Termination,
};
use crate::platform::Rig;
use crate::scenario::Scenario;
use crate::sources::{LiveLink, LiveSource, LiveStats, LiveTiming, SourceSpec};
use std::collections::VecDeque;

/// Plot resolution (Hz) and history length (s).
pub const PLOT_HZ: f64 = 10.0;
/// Rate of recorded rows and of the live metrics (Hz), as the `run` CSV's default.
pub const RECORD_HZ: f64 = 100.0;
/// Length of the plot histories and of the live metrics' window (s).
pub const HISTORY_S: f64 = 60.0;
/// Wall time beyond which the session stops catching up and drops time (s).
pub const MAX_CATCH_UP_S: f64 = 0.25;

/// Plot series of one lane (what the platform delivers).
pub struct LaneHistory {
    /// Felt specific force x, y, z at the head, cab axes (m/s²).
    pub sim_f: [Series; 3],
    /// Felt body rates p, q, r (rad/s).
    pub sim_w: [Series; 3],
    /// High-passed (onset) acceleration command x, y, z (m/s²).
    pub hp_accel: [Series; 3],
    /// Tilt-coordination roll, pitch (rad).
    pub tilt: [Series; 2],
    /// Tilt-coordination rate roll, pitch (rad/s).
    pub tilt_rate: [Series; 2],
    /// High-passed Euler-angle rates roll, pitch, yaw (rad/s).
    pub hp_rate: [Series; 3],
    /// Leg lengths 1…6 (m).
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
    /// Specific force x, y, z at the pilot's head, body axes (m/s²).
    pub f: [Series; 3],
    /// Body rates p, q, r (rad/s).
    pub w: [Series; 3],
}

/// Most algorithms side by side in the window.
pub const MAX_LANES: usize = 4;

/// What the window keeps of one lane besides the pipeline's own state.
pub struct LiveLane {
    /// Plot series.
    pub history: LaneHistory,
    /// The last row.
    pub last: Option<Row>,
    /// The last 60 s of rows at the record rate, for live metrics.
    pub recent: VecDeque<Row>,
    recording: Option<Vec<Row>>,
}

impl LiveLane {
    fn new(last: Option<Row>) -> Self {
        LiveLane {
            history: LaneHistory::new(span()),
            last,
            recent: VecDeque::with_capacity(recent_span()),
            recording: None,
        }
    }
}

/// Result of one `advance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Simulation steps taken.
    pub steps: usize,
    /// Wall time dropped by the catch-up cap (s).
    pub dropped_s: f64,
}

/// A recording, lane by lane: (label, rows in the `run` CSV format).
pub type Recording = Vec<(String, Vec<Row>)>;

/// Where the window's motion comes from.
pub enum SessionSource {
    /// The built-in aircraft, flown by the pilot or a scenario.
    Aircraft(Box<AircraftSource>),
    /// A live simulator or a replayed recording.
    Live(Box<LiveSource>),
}

impl MotionSource for SessionSource {
    fn next(&mut self, t_s: f64, dt_s: f64) -> std::result::Result<SourceSample, SourceEnd> {
        match self {
            SessionSource::Aircraft(a) => a.next(t_s, dt_s),
            SessionSource::Live(l) => l.next(t_s, dt_s),
        }
    }

    fn describe(&self) -> serde_json::Value {
        match self {
            SessionSource::Aircraft(a) => a.describe(),
            SessionSource::Live(l) => l.describe(),
        }
    }
}

/// What the window shows of a live source.
pub struct LiveView<'a> {
    /// The source as given (`flightgear:127.0.0.1:5501`, …).
    pub spec: &'a SourceSpec,
    /// What the link listens on or plays.
    pub description: &'a str,
    /// Counts of what arrived.
    pub stats: LiveStats,
    /// Weight of the live motion in the cue (0: faded to rest, 1: live).
    pub weight: f64,
    /// Age of the newest accepted sample in flight time (s); `None` before the first.
    pub age_s: Option<f64>,
    /// Accepted samples per second over the last second of flight time.
    pub rate_hz: f64,
    /// True once a replay has played to its end.
    pub finished: bool,
    /// The simulator's flight data of the newest sample, where the protocol carries them.
    pub flight: Option<crate::sources::FlightData>,
}

/// A connected live source: the receiving link and a packet-rate meter.
struct LiveConnection {
    spec: SourceSpec,
    link: LiveLink,
    /// (flight time, accepted count) at the start of the rate window.
    rate_mark: (f64, u64),
    rate_hz: f64,
}

/// The live session: the flight, per-lane views, the accumulator and the recordings.
pub struct LiveSession {
    model: AircraftModel,
    /// The built-in aircraft's trim: the flight's when flying it, the one to go back to when
    /// a live source is connected.
    trim: Trim,
    flight: Flight<SessionSource>,
    live: Option<LiveConnection>,
    lanes: Vec<LiveLane>,
    /// Plot series of the aircraft.
    pub aircraft_history: AircraftHistory,
    /// Time stands still while paused.
    pub paused: bool,
    finished_recordings: Vec<Recording>,
    accumulator_s: f64,
    rate_window: VecDeque<(f64, usize)>,
    dropped_recently_s: f64,
}

fn span() -> usize {
    (HISTORY_S * PLOT_HZ) as usize
}

fn recent_span() -> usize {
    (HISTORY_S * RECORD_HZ) as usize
}

fn aircraft_history() -> AircraftHistory {
    let s = || Series::new(span());
    AircraftHistory {
        f: [s(), s(), s()],
        w: [s(), s(), s()],
    }
}

/// A trimmed flight of `model` at these conditions; errors blame `--airspeed` (no trim) or
/// the aircraft file (diverges).
fn trimmed_flight(
    model: &AircraftModel,
    rig: Rig,
    specs: &[AlgorithmSpec],
    airspeed_mps: f64,
    altitude_m: f64,
    dt_s: f64,
) -> Result<(Flight<SessionSource>, Trim)> {
    let source = AircraftSource::trimmed(model, airspeed_mps, altitude_m, dt_s)
        .map_err(|e| e.blame(model, "--airspeed", "airspeed_mps"))?;
    let trim = *source.trim();
    Ok((
        Flight::new(SessionSource::Aircraft(Box::new(source)), rig, specs, dt_s)?,
        trim,
    ))
}

impl LiveSession {
    /// A session trimmed at `airspeed_mps` and `altitude_m`, stepping at `rate_hz`.
    pub fn new(
        model: AircraftModel,
        rig: Rig,
        specs: &[AlgorithmSpec],
        airspeed_mps: f64,
        altitude_m: f64,
        rate_hz: f64,
    ) -> Result<Self> {
        let specs = &specs[..specs.len().min(MAX_LANES)];
        let (flight, trim) =
            trimmed_flight(&model, rig, specs, airspeed_mps, altitude_m, 1.0 / rate_hz)?;
        Ok(LiveSession {
            model,
            trim,
            live: None,
            lanes: specs.iter().map(|_| LiveLane::new(None)).collect(),
            flight,
            aircraft_history: aircraft_history(),
            paused: false,
            finished_recordings: Vec::new(),
            accumulator_s: 0.0,
            rate_window: VecDeque::new(),
            dropped_recently_s: 0.0,
        })
    }

    /// The rig.
    pub fn rig(&self) -> &Rig {
        self.flight.rig()
    }

    /// Simulation step (s).
    pub fn dt_s(&self) -> f64 {
        self.flight.dt_s()
    }

    /// Flight time (s).
    pub fn t_s(&self) -> f64 {
        self.flight.t_s()
    }

    /// The built-in aircraft's trim (the flight's start, or the one to go back to from a live
    /// source).
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// The built-in aircraft's controls and outputs at the last step; `None` while a live
    /// source is connected.
    pub fn last(&self) -> Option<AircraftRecord> {
        match self.flight.source() {
            SessionSource::Aircraft(a) => Some(a.last()),
            SessionSource::Live(_) => None,
        }
    }

    /// The motion the source gave at the last step (what the pilot feels in the aircraft).
    pub fn last_motion(&self) -> Option<crate::cueing::MotionSample> {
        self.flight.last_sample().map(|s| s.motion)
    }

    /// The connected live source, if any.
    pub fn live(&self) -> Option<LiveView<'_>> {
        let (SessionSource::Live(source), Some(c)) = (self.flight.source(), &self.live) else {
            return None;
        };
        let stats = source.stats();
        Some(LiveView {
            spec: &c.spec,
            description: &c.link.description,
            stats,
            weight: source.weight(),
            age_s: stats.last_arrival_s.map(|t| (self.t_s() - t).max(0.0)),
            rate_hz: c.rate_hz,
            finished: c.link.finished(),
            flight: source.flight_data(),
        })
    }

    /// Take the motion from a live simulator (or a replayed recording) instead of the
    /// built-in aircraft, with the same lanes; clears the plots. A recording in progress is
    /// finished and goes on with the new source. On an error (a port in use, a bad file) the
    /// session flies the built-in aircraft: as before, or at its trim if a live source was
    /// connected.
    pub fn connect(&mut self, spec: &SourceSpec, timing: LiveTiming) -> Result<()> {
        // The old link goes first: a reconnect binds the same port.
        self.live = None;
        let link = match LiveLink::open(spec) {
            Ok(link) => link,
            Err(e) => {
                if matches!(self.flight.source(), SessionSource::Live(_)) {
                    self.reset_to_trim()?;
                }
                return Err(e.into());
            }
        };
        let specs: Vec<AlgorithmSpec> = self.lanes().map(|(s, _)| s.clone()).collect();
        let source = SessionSource::Live(Box::new(LiveSource::new(spec.to_spec(), timing)));
        let flight = Flight::new(source, self.rig().clone(), &specs, self.dt_s())?;
        self.replace_flight(flight, specs.len());
        self.live = Some(LiveConnection {
            spec: spec.clone(),
            link,
            rate_mark: (0.0, 0),
            rate_hz: 0.0,
        });
        Ok(())
    }

    /// Back to the built-in aircraft at its last trim (a no-op when already flying it).
    pub fn disconnect(&mut self) -> Result<()> {
        if self.live.is_some() {
            self.reset_to_trim()?;
        }
        Ok(())
    }

    /// Put a new flight in place with fresh lane views and plots; a recording in progress is
    /// finished and restarted on the new flight.
    fn replace_flight(&mut self, flight: Flight<SessionSource>, lanes: usize) {
        let recording = self.is_recording();
        if recording {
            let done = self.stop_recording();
            self.finished_recordings.push(done);
        }
        self.flight = flight;
        self.live = None;
        self.lanes = (0..lanes).map(|_| LiveLane::new(None)).collect();
        self.aircraft_history = aircraft_history();
        self.accumulator_s = 0.0;
        if recording {
            self.start_recording();
        }
    }

    /// Why the flight stopped (the ground, divergence), if it has.
    pub fn ended(&self) -> Option<&Termination> {
        self.flight.ended()
    }

    /// The playing scenario, if any.
    pub fn scenario(&self) -> Option<&Scenario> {
        match self.flight.source() {
            SessionSource::Aircraft(a) => a.script().map(|(s, _)| s),
            SessionSource::Live(_) => None,
        }
    }

    /// Every lane: what it runs and what the window keeps of it.
    pub fn lanes(&self) -> impl Iterator<Item = (&AlgorithmSpec, &LiveLane)> {
        self.flight
            .lanes()
            .iter()
            .map(|l| l.spec())
            .zip(&self.lanes)
    }

    /// Number of lanes.
    pub fn lane_count(&self) -> usize {
        self.lanes.len()
    }

    /// Add an algorithm (at most [`MAX_LANES`]); it starts at rest for the current motion.
    pub fn add_lane(&mut self, spec: AlgorithmSpec) -> Result<()> {
        if self.lanes.len() >= MAX_LANES {
            return Err(crate::error::InputError::new(
                "--cueing",
                format!("at most {MAX_LANES} algorithms side by side"),
            )
            .into());
        }
        let recording = self.is_recording();
        let row = self.flight.add_lane(spec)?;
        let mut lane = LiveLane::new(row);
        if recording {
            lane.recording = Some(Vec::new());
        }
        self.lanes.push(lane);
        Ok(())
    }

    /// Replace every lane; a spec that cannot be built is skipped and its error returned.
    /// Recordings in progress on the removed lanes are finished (see
    /// [`LiveSession::take_finished_recordings`]).
    pub fn set_lanes(&mut self, specs: &[AlgorithmSpec]) -> Vec<crate::error::Error> {
        if self.is_recording() {
            let done = self.stop_recording();
            self.finished_recordings.push(done);
        }
        while !self.lanes.is_empty() {
            self.lanes.pop();
            self.flight.remove_lane(self.lanes.len());
        }
        specs
            .iter()
            .filter_map(|s| self.add_lane(s.clone()).err())
            .collect()
    }

    /// Remove lane `index` (the last one stays).
    pub fn remove_lane(&mut self, index: usize) {
        if index < self.lanes.len() && self.lanes.len() > 1 {
            self.finish_recording_of(index);
            self.lanes.remove(index);
            self.flight.remove_lane(index);
        }
    }

    /// Switch lane `index` to another algorithm or parameter set, without a jump.
    pub fn switch_algorithm(&mut self, index: usize, spec: AlgorithmSpec) -> Result<()> {
        self.flight.switch_lane(index, spec)
    }

    /// Back to the built-in aircraft's trimmed state (from a live source too); clears the
    /// plots.
    pub fn reset_to_trim(&mut self) -> Result<()> {
        let (v, h) = (
            self.trim.state.velocity_body_mps.norm(),
            self.trim.state.altitude_m(),
        );
        self.retrim(v, h)
    }

    /// Restart the built-in aircraft trimmed at this airspeed and altitude, with the same
    /// lanes (a live source is disconnected); clears the plots. A recording in progress is
    /// finished (see [`LiveSession::take_finished_recordings`]) and goes on in the new flight.
    pub fn retrim(&mut self, airspeed_mps: f64, altitude_m: f64) -> Result<()> {
        let specs: Vec<AlgorithmSpec> = self.lanes().map(|(s, _)| s.clone()).collect();
        let (flight, trim) = trimmed_flight(
            &self.model,
            self.rig().clone(),
            &specs,
            airspeed_mps,
            altitude_m,
            self.dt_s(),
        )?;
        self.trim = trim;
        self.replace_flight(flight, specs.len());
        Ok(())
    }

    /// Re-trim at the current airspeed and altitude (the trim's while a live source is
    /// connected).
    pub fn retrim_here(&mut self) -> Result<()> {
        match self.last() {
            Some(last) => self.retrim(last.outputs.airspeed_mps, last.outputs.altitude_m),
            None => self.reset_to_trim(),
        }
    }

    /// Play a scenario: re-trim to its start and let it drive the controls; when it is over
    /// the pilot flies on.
    pub fn play_scenario(&mut self, scenario: Scenario) -> Result<()> {
        self.retrim(scenario.trim.airspeed_mps, scenario.trim.altitude_m)?;
        let t0 = self.t_s();
        if let SessionSource::Aircraft(a) = self.flight.source_mut() {
            a.play(scenario, t0);
        }
        Ok(())
    }

    /// Stop a playing scenario (the pilot flies from here).
    pub fn stop_scenario(&mut self) {
        if let SessionSource::Aircraft(a) = self.flight.source_mut() {
            a.stop_script();
        }
    }

    /// Start recording every lane at the record rate.
    pub fn start_recording(&mut self) {
        for l in &mut self.lanes {
            l.recording = Some(Vec::new());
        }
    }

    /// True while recording.
    pub fn is_recording(&self) -> bool {
        self.lanes.iter().any(|l| l.recording.is_some())
    }

    /// Stop recording; returns (label, rows) per lane.
    pub fn stop_recording(&mut self) -> Recording {
        let labels: Vec<String> = self.lanes().map(|(s, _)| s.label.clone()).collect();
        labels
            .into_iter()
            .zip(&mut self.lanes)
            .filter_map(|(label, l)| l.recording.take().map(|r| (label, r)))
            .collect()
    }

    fn finish_recording_of(&mut self, index: usize) {
        let label = self.flight.lanes()[index].spec().label.clone();
        if let Some(rows) = self.lanes[index].recording.take() {
            self.finished_recordings.push(vec![(label, rows)]);
        }
    }

    /// Recordings finished by a reset, a re-trim, a scenario start or a removed lane, for the
    /// window to save.
    pub fn take_finished_recordings(&mut self) -> Vec<Recording> {
        std::mem::take(&mut self.finished_recordings)
    }

    /// Perception and workspace metrics of every lane over its recent rows.
    pub fn live_metrics(&self) -> Vec<(String, crate::evaluate::Metrics)> {
        let thresholds = crate::evaluate::Thresholds::default();
        self.lanes()
            .filter(|(_, l)| l.recent.len() > 10)
            .map(|(spec, l)| {
                let rows: Vec<Row> = l.recent.iter().copied().collect();
                (
                    spec.label.clone(),
                    crate::evaluate::evaluate(&rows, self.rig(), &thresholds),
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
        if let SessionSource::Aircraft(a) = self.flight.source_mut() {
            a.pilot = pilot;
        }
        if !self.paused && self.ended().is_none() {
            self.accumulator_s += wall;
            if self.accumulator_s > MAX_CATCH_UP_S {
                dropped = self.accumulator_s - MAX_CATCH_UP_S;
                self.accumulator_s = MAX_CATCH_UP_S;
            }
        }
        // Drained while paused too: the channel stays short, the newest sample is held.
        self.receive_live();
        if !self.paused && self.ended().is_none() {
            // A tolerance of 1e-9 of a step absorbs the rounding of repeated subtraction.
            let dt = self.dt_s();
            while self.accumulator_s >= dt * (1.0 - 1e-9) && self.step() {
                self.accumulator_s -= dt;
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

    /// Hand the packets that arrived since the last frame to the live source, stamped with
    /// the flight time this frame steps to; update the packet-rate meter.
    fn receive_live(&mut self) {
        let frame_end_s = self.flight.t_s() + self.accumulator_s;
        let (SessionSource::Live(source), Some(c)) = (self.flight.source_mut(), &mut self.live)
        else {
            return;
        };
        c.link.drain_into_at(source, frame_end_s);
        let accepted = source.stats().accepted;
        let (t0, n0) = c.rate_mark;
        if frame_end_s - t0 >= 1.0 {
            c.rate_hz = (accepted - n0) as f64 / (frame_end_s - t0);
            c.rate_mark = (frame_end_s, accepted);
        }
    }

    /// One simulation step; false once the flight has ended.
    fn step(&mut self) -> bool {
        let every = |hz: f64| (1.0 / (self.flight.dt_s() * hz)).round().max(1.0) as u64;
        let (log_every, plot_every) = (every(RECORD_HZ), every(PLOT_HZ));
        let index = self.flight.steps();
        let Ok(step) = self.flight.step() else {
            return false;
        };
        let (log, plot) = (
            index.is_multiple_of(log_every),
            index.is_multiple_of(plot_every),
        );
        for (l, row) in self.lanes.iter_mut().zip(step.rows) {
            l.last = Some(*row);
            if plot {
                l.history.push(row);
            }
            if log {
                if l.recent.len() >= recent_span() {
                    l.recent.pop_front();
                }
                l.recent.push_back(*row);
                if let Some(rec) = &mut l.recording {
                    rec.push(*row);
                }
            }
        }
        if plot {
            let m = &step.sample.motion;
            for i in 0..3 {
                self.aircraft_history.f[i].push(step.t_s, m.specific_force_mps2[i]);
                self.aircraft_history.w[i].push(step.t_s, m.rates_radps[i]);
            }
        }
        true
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
            let trim = s.trim().controls;
            for _ in 0..(10.0 * fps) as usize {
                s.advance(1.0 / fps, trim);
            }
            assert!(
                (s.t_s() - 10.0).abs() < 2e-3,
                "{fps} fps: sim time {}",
                s.t_s()
            );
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
        let a = s.advance(2.0, s.trim().controls);
        assert_eq!(a.steps, (MAX_CATCH_UP_S / 0.001).round() as usize);
        assert!((a.dropped_s - (2.0 - MAX_CATCH_UP_S)).abs() < 1e-9);
        assert!(s.behind_real_time());
    }

    #[test]
    fn pause_stops_time_and_scenario_drives_controls() {
        let mut s = session();
        s.paused = true;
        s.advance(0.5, s.trim().controls);
        assert_eq!(s.t_s(), 0.0);
        s.paused = false;
        s.play_scenario(Scenario::load("throttle-step").unwrap())
            .unwrap();
        for _ in 0..(11.0 * 60.0) as usize {
            s.advance(1.0 / 60.0, Controls::default());
        }
        assert_eq!(
            s.last().unwrap().controls.throttle,
            1.0,
            "the scenario's full throttle, not the pilot's idle"
        );
        assert!(
            s.lanes()
                .all(|(_, l)| !l.history.legs[0].points().is_empty())
        );
    }

    #[test]
    fn switching_and_recording() {
        let mut s = session();
        s.start_recording();
        for _ in 0..60 {
            s.advance(1.0 / 60.0, s.trim().controls);
        }
        s.switch_algorithm(0, crate::cueing::params::built_in("deadzone").unwrap())
            .unwrap();
        for _ in 0..60 {
            s.advance(1.0 / 60.0, s.trim().controls);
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

    #[test]
    fn a_live_source_drives_the_lanes_fades_when_it_stops_and_hands_back() {
        use crate::sources::link::Protocol;
        use std::net::UdpSocket;
        let mut s = session();
        let addr = UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap();
        s.connect(
            &SourceSpec::FlightGear(Protocol::Generic, addr),
            LiveTiming::default(),
        )
        .unwrap();
        assert!(s.live().is_some() && s.last().is_none());
        assert_eq!(s.t_s(), 0.0, "a new flight");
        // A port in use: an error, and the session flies the built-in aircraft.
        let busy = UdpSocket::bind("127.0.0.1:0").unwrap();
        let busy_addr = busy.local_addr().unwrap();
        let again = s.connect(
            &SourceSpec::FlightGear(Protocol::Generic, busy_addr),
            LiveTiming::default(),
        );
        assert!(again.is_err() && s.live().is_none() && s.last().is_some());
        s.connect(
            &SourceSpec::FlightGear(Protocol::Generic, addr),
            LiveTiming::default(),
        )
        .unwrap();

        // 2 s at 60 Hz of a 0.3 g surge (f_x = 9.65 ft/s²), one packet a frame.
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        for i in 0..120 {
            let line = format!("{},9.65,0,-32.174,0,0.05,0\n", i as f64 / 60.0);
            tx.send_to(line.as_bytes(), addr).unwrap();
            std::thread::sleep(std::time::Duration::from_millis(3));
            s.advance(1.0 / 60.0, Controls::default());
        }
        let live = s.live().unwrap();
        assert!(live.stats.accepted >= 100, "{:?}", live.stats);
        assert_eq!(live.weight, 1.0);
        assert!(live.rate_hz > 40.0, "{} packets/s", live.rate_hz);
        let m = s.last_motion().unwrap();
        assert!(
            (m.specific_force_mps2.x - 9.65 * 0.3048).abs() < 1e-9,
            "{m:?}"
        );
        for (_, lane) in s.lanes() {
            let felt_x = lane.history.sim_f[0].points();
            assert!(
                felt_x.iter().any(|p| p.y > 0.5),
                "the surge onset is felt in every lane"
            );
        }
        // Packets stop: after 1 s the cue is back at 1 g level flight.
        for _ in 0..60 {
            s.advance(1.0 / 60.0, Controls::default());
        }
        let live = s.live().unwrap();
        assert_eq!(live.weight, 0.0);
        assert!(live.age_s.unwrap() > 0.9);
        assert_eq!(
            s.last_motion().unwrap(),
            crate::cueing::MotionSample::AT_REST
        );
        s.disconnect().unwrap();
        assert!(s.live().is_none() && s.last().is_some());
        assert_eq!(s.trim().controls, session().trim().controls);
    }
}
