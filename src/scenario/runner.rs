//! The headless pipeline: the aircraft (or recorded motion) is advanced once per step and
//! the same motion feeds one lane per algorithm: cueing → workspace limiter → kinematics →
//! felt motion. Rows are kept at the log rate.

use crate::aircraft::{Aircraft, AircraftModel, AircraftOutputs, Controls, trim};
use crate::cueing::{AlgorithmSpec, ChannelSignals, MotionSample, SwitchableCueing};
use crate::error::{Error, InputError, Result};
use crate::frames::Pose;
use crate::platform::{FeltMotion, FeltMotionTracker, Rig, WorkspaceLimiter};
use crate::scenario::script::Scenario;

/// Aircraft-side values of one logged instant (absent in `cue` mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftRecord {
    pub controls: Controls,
    pub outputs: AircraftOutputs,
}

/// One logged instant of one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub t_s: f64,
    pub aircraft: Option<AircraftRecord>,
    pub motion: MotionSample,
    pub felt: FeltMotion,
    pub pose: Pose,
    pub legs_m: [f64; 6],
    pub limited: bool,
    pub channels: ChannelSignals,
}

/// One algorithm's chain and its log.
pub struct Lane {
    pub spec: AlgorithmSpec,
    pub cueing: SwitchableCueing,
    pub limiter: WorkspaceLimiter,
    pub felt: FeltMotionTracker,
    pub rows: Vec<Row>,
    dt_s: f64,
}

impl Lane {
    pub fn new(spec: AlgorithmSpec, rig: &Rig, dt_s: f64) -> Result<Lane> {
        let algorithm = spec
            .build(dt_s)
            .map_err(|e| Error::internal(format!("cannot design `{}`: {e}", spec.label)))?;
        Ok(Lane {
            spec,
            cueing: SwitchableCueing::new(algorithm, dt_s),
            limiter: WorkspaceLimiter::new(rig, &Pose::NEUTRAL, dt_s),
            felt: FeltMotionTracker::new(rig, &Pose::NEUTRAL, dt_s),
            rows: Vec::new(),
            dt_s,
        })
    }

    /// Advance one step (`first`: put everything at rest for this input instead).
    #[inline]
    pub fn advance(
        &mut self,
        rig: &Rig,
        t_s: f64,
        sample: &MotionSample,
        aircraft: Option<AircraftRecord>,
        first: bool,
        log: bool,
    ) {
        let (cue, limited, felt) = if first {
            let cue = self.cueing.reset(sample);
            let limited = self.limiter.reset(rig, &cue.pose);
            self.felt = FeltMotionTracker::new(rig, &limited.pose, self.dt_s);
            (cue, limited, self.felt.at_rest())
        } else {
            let cue = self.cueing.step(sample);
            let limited = self.limiter.apply(rig, &cue.pose);
            let felt = self.felt.step(rig, &limited.pose);
            (cue, limited, felt)
        };
        if log {
            self.rows.push(Row {
                t_s,
                aircraft,
                motion: *sample,
                felt,
                pose: limited.pose,
                legs_m: limited.lengths_m,
                limited: limited.limited,
                channels: cue.channels,
            });
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Termination {
    Completed,
    /// The aircraft reached altitude 0 (there is no ground model) at this time.
    ReachedGround {
        t_s: f64,
    },
    /// The flight model produced a non-finite state at this time.
    NonFinite {
        t_s: f64,
    },
}

/// Rates of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    pub sim_hz: f64,
    pub log_hz: f64,
}

impl Rates {
    /// Validate: the log rate must divide the simulation rate.
    pub fn new(sim_hz: f64, log_hz: f64) -> std::result::Result<Rates, InputError> {
        if !sim_hz.is_finite() || !(10.0..=100_000.0).contains(&sim_hz) {
            return Err(InputError::new(
                "--rate",
                format!("simulation rate {sim_hz} Hz is outside 10…100000 Hz"),
            ));
        }
        if !log_hz.is_finite() || log_hz <= 0.0 || log_hz > sim_hz {
            return Err(InputError::new(
                "--log-rate",
                format!("log rate {log_hz} Hz must be above 0 and at most the simulation rate"),
            ));
        }
        let ratio = sim_hz / log_hz;
        if (ratio - ratio.round()).abs() > 1e-9 {
            return Err(InputError::new(
                "--log-rate",
                format!("log rate {log_hz} Hz must divide the simulation rate {sim_hz} Hz"),
            ));
        }
        Ok(Rates { sim_hz, log_hz })
    }

    pub fn decimation(&self) -> usize {
        (self.sim_hz / self.log_hz).round() as usize
    }

    pub fn dt_s(&self) -> f64 {
        1.0 / self.sim_hz
    }
}

/// Result of a run: one lane per algorithm.
pub struct RunResult {
    pub lanes: Vec<Lane>,
    pub termination: Termination,
    pub trim: Option<crate::aircraft::Trim>,
}

/// Fly a scenario once and feed every algorithm.
pub fn run_scenario(
    scenario: &Scenario,
    model: &AircraftModel,
    rig: &Rig,
    specs: &[AlgorithmSpec],
    rates: Rates,
) -> Result<RunResult> {
    let trimmed =
        trim(model, scenario.trim.airspeed_mps, scenario.trim.altitude_m).map_err(|why| {
            InputError::new(format!("scenario {}", scenario.name), why).field("trim.airspeed_mps")
        })?;
    let dt = rates.dt_s();
    let mut lanes = specs
        .iter()
        .map(|s| Lane::new(s.clone(), rig, dt))
        .collect::<Result<Vec<_>>>()?;
    let mut aircraft = Aircraft::new(model.clone(), trimmed.state);
    let steps = (scenario.duration_s * rates.sim_hz).round() as usize;
    let decimation = rates.decimation();
    let mut termination = Termination::Completed;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let controls = scenario.controls_at(t, &trimmed.controls);
        let outputs = aircraft.step(&controls, dt);
        let sample = MotionSample {
            specific_force_mps2: outputs.specific_force_pilot_mps2,
            rates_radps: outputs.rates_body_radps,
        };
        if !sample.is_finite() || !aircraft.state.is_finite() {
            termination = Termination::NonFinite { t_s: t };
            break;
        }
        if outputs.altitude_m <= 0.0 {
            termination = Termination::ReachedGround { t_s: t };
            break;
        }
        let record = Some(AircraftRecord { controls, outputs });
        let log = k % decimation == 0;
        for lane in &mut lanes {
            lane.advance(rig, t, &sample, record, k == 0, log);
        }
    }
    Ok(RunResult {
        lanes,
        termination,
        trim: Some(trimmed),
    })
}

/// Replay recorded motion (already resampled to the simulation rate) through every algorithm.
pub fn run_motion(
    samples: &[(f64, MotionSample)],
    rig: &Rig,
    specs: &[AlgorithmSpec],
    rates: Rates,
) -> Result<RunResult> {
    let dt = rates.dt_s();
    let mut lanes = specs
        .iter()
        .map(|s| Lane::new(s.clone(), rig, dt))
        .collect::<Result<Vec<_>>>()?;
    let decimation = rates.decimation();
    for (k, (t, sample)) in samples.iter().enumerate() {
        for lane in &mut lanes {
            lane.advance(rig, *t, sample, None, k == 0, k % decimation == 0);
        }
    }
    Ok(RunResult {
        lanes,
        termination: Termination::Completed,
        trim: None,
    })
}
