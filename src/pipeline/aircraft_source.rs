//! The built-in aircraft as a motion source: trimmed at the start, flown by a scenario's
//! control script or by the pilot's controls, with ground contact and divergence reported as
//! the end of the flight.

use super::AircraftRecord;
use super::source::{MotionSource, SourceEnd, SourceSample};
use crate::aircraft::{Aircraft, AircraftModel, AircraftOutputs, Controls, Trim, TrimError, trim};
use crate::cueing::MotionSample;
use crate::error::InputError;
use crate::scenario::Scenario;

impl From<&AircraftOutputs> for MotionSample {
    fn from(o: &AircraftOutputs) -> Self {
        MotionSample {
            specific_force_mps2: o.specific_force_pilot_mps2,
            rates_radps: o.rates_body_radps,
        }
    }
}

/// Specific force beyond which the flight model is taken to have diverged (m/s², ≈ 100 g:
/// no airframe survives it).
pub const DIVERGED_SPECIFIC_FORCE_MPS2: f64 = 1000.0;
/// Body rate beyond which the flight model is taken to have diverged (rad/s, ≈ 8 rev/s).
pub const DIVERGED_RATE_RADPS: f64 = 50.0;
/// Airspeed beyond which the flight model is taken to have diverged (m/s).
pub const DIVERGED_AIRSPEED_MPS: f64 = 1000.0;
/// Trimmed flight an aircraft must survive before it is accepted (s).
pub const PREFLIGHT_S: f64 = 5.0;
/// Body-rate disturbance (p, q, r) at the start of the pre-flight check (rad/s): it excites
/// every rotational mode, so a violently unstable model shows within [`PREFLIGHT_S`], while a
/// slow spiral or phugoid divergence of a real aircraft stays far inside the bounds above.
pub const PREFLIGHT_DISTURBANCE_RADPS: f64 = 0.02;

/// Why the aircraft could not be started.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartError {
    /// No trim at the requested airspeed and altitude.
    #[error("{0}")]
    Trim(#[from] TrimError),
    /// The model diverges in trimmed flight: the aircraft file is at fault.
    #[error(
        "the flight model diverges {t_s:.2} s into trimmed flight at {airspeed_mps} m/s ({why})"
    )]
    Diverges {
        /// Time into the pre-flight check (s).
        t_s: f64,
        /// Trimmed airspeed (m/s).
        airspeed_mps: f64,
        /// Which quantity diverged.
        why: String,
    },
}

impl StartError {
    /// As bad input: a trim failure blames `trim_place` (the scenario or `--airspeed`), a
    /// diverging model blames the aircraft file.
    pub fn blame(self, model: &AircraftModel, trim_place: &str, trim_field: &str) -> InputError {
        match self {
            StartError::Trim(e) => e.blame(model, trim_place, None, trim_field),
            e @ StartError::Diverges { .. } => InputError::new(model.source_name(), e.to_string()),
        }
    }
}

/// What drives the controls.
#[derive(Debug, Clone)]
struct Script {
    scenario: Scenario,
    /// Flight time at which the script's time 0 falls (s).
    start_s: f64,
    /// The flight ends with the script (headless runs) or hands back to the pilot (window).
    ends_flight: bool,
}

/// The built-in aircraft.
#[derive(Debug, Clone)]
pub struct AircraftSource {
    aircraft: Aircraft,
    trim: Trim,
    script: Option<Script>,
    /// Controls flown while no script plays (sanitised before use).
    pub pilot: Controls,
    last: Option<AircraftRecord>,
}

/// Which quantity of the outputs is non-finite or absurd, if any.
fn divergence(o: &AircraftOutputs, aircraft: &Aircraft) -> Option<String> {
    let f = o.specific_force_pilot_mps2.norm();
    let w = o.rates_body_radps.norm();
    if !aircraft.state.is_finite() || !f.is_finite() || !w.is_finite() {
        return Some("non-finite state".into());
    }
    if f > DIVERGED_SPECIFIC_FORCE_MPS2 {
        return Some(format!("specific force {f:.3e} m/s²"));
    }
    if w > DIVERGED_RATE_RADPS {
        return Some(format!("body rate {w:.3e} rad/s"));
    }
    if !o.airspeed_mps.is_finite() || o.airspeed_mps > DIVERGED_AIRSPEED_MPS {
        return Some(format!("airspeed {:.3e} m/s", o.airspeed_mps));
    }
    None
}

impl AircraftSource {
    /// Trim `model` at `airspeed_mps` and `altitude_m`, check that trimmed flight (disturbed
    /// by [`PREFLIGHT_DISTURBANCE_RADPS`]) stays within the divergence bounds for
    /// [`PREFLIGHT_S`] at step `dt_s`, and start there with the pilot's controls at trim.
    pub fn trimmed(
        model: &AircraftModel,
        airspeed_mps: f64,
        altitude_m: f64,
        dt_s: f64,
    ) -> Result<Self, StartError> {
        let trimmed = trim(model, airspeed_mps, altitude_m)?;
        let aircraft = Aircraft::new(model.clone(), trimmed.state);
        let mut check = aircraft.clone();
        check.state.rates_body_radps += nalgebra::Vector3::repeat(PREFLIGHT_DISTURBANCE_RADPS);
        let steps = (PREFLIGHT_S / dt_s).ceil() as usize;
        for k in 0..steps {
            let o = check.step(&trimmed.controls, dt_s);
            if let Some(why) = divergence(&o, &check) {
                return Err(StartError::Diverges {
                    t_s: k as f64 * dt_s,
                    airspeed_mps,
                    why,
                });
            }
        }
        Ok(AircraftSource {
            aircraft,
            trim: trimmed,
            script: None,
            pilot: trimmed.controls,
            last: None,
        })
    }

    /// Trimmed at `scenario`'s start and flown by its script; the flight ends with it.
    /// Errors are bad input naming the scenario (no trim) or the aircraft file (diverges).
    pub fn scripted(
        model: &AircraftModel,
        scenario: &Scenario,
        dt_s: f64,
    ) -> Result<Self, InputError> {
        let mut source = Self::trimmed(
            model,
            scenario.trim.airspeed_mps,
            scenario.trim.altitude_m,
            dt_s,
        )
        .map_err(|e| match e {
            StartError::Trim(e) => e.blame(
                model,
                &scenario.source_name(),
                scenario.line_of("trim.airspeed_mps"),
                "trim.airspeed_mps",
            ),
            e => e.blame(model, "", ""),
        })?;
        source.script = Some(Script {
            scenario: scenario.clone(),
            start_s: 0.0,
            ends_flight: true,
        });
        Ok(source)
    }

    /// Play `scenario` from flight time `start_s`, then hand the controls back to the pilot.
    pub fn play(&mut self, scenario: Scenario, start_s: f64) {
        self.script = Some(Script {
            scenario,
            start_s,
            ends_flight: false,
        });
    }

    /// Stop a playing scenario; the pilot flies from here.
    pub fn stop_script(&mut self) {
        self.script = None;
    }

    /// The scenario playing and its start time, if any.
    pub fn script(&self) -> Option<(&Scenario, f64)> {
        self.script.as_ref().map(|s| (&s.scenario, s.start_s))
    }

    /// The trim this flight started from.
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// The aircraft (model and state).
    pub fn aircraft(&self) -> &Aircraft {
        &self.aircraft
    }

    /// Controls and outputs of the last step (before the first: at trim).
    pub fn last(&self) -> AircraftRecord {
        self.last.unwrap_or_else(|| AircraftRecord {
            controls: self.trim.controls,
            outputs: self.aircraft.outputs(&self.trim.controls),
        })
    }

    /// The controls at flight time `t_s`; a script that ends the flight ends it after the
    /// step nearest its duration (`round(duration / dt)` steps after its start).
    fn controls_at(&self, t_s: f64, dt_s: f64) -> Result<Controls, SourceEnd> {
        let within = |s: &Script| {
            ((t_s - s.start_s) / dt_s).round() <= (s.scenario.duration_s / dt_s).round()
        };
        match &self.script {
            Some(s) if within(s) => {
                Ok(s.scenario.controls_at(t_s - s.start_s, &self.trim.controls))
            }
            Some(s) if s.ends_flight => Err(SourceEnd::EndOfInput),
            _ => Ok(self.pilot.sanitized()),
        }
    }
}

impl MotionSource for AircraftSource {
    fn next(&mut self, t_s: f64, dt_s: f64) -> Result<SourceSample, SourceEnd> {
        let controls = self.controls_at(t_s, dt_s)?;
        let outputs = self.aircraft.step(&controls, dt_s);
        if let Some(why) = divergence(&outputs, &self.aircraft) {
            return Err(SourceEnd::Diverged(why));
        }
        if outputs.altitude_m <= 0.0 {
            return Err(SourceEnd::ReachedGround);
        }
        let record = AircraftRecord { controls, outputs };
        self.last = Some(record);
        Ok(SourceSample {
            motion: MotionSample::from(&outputs),
            aircraft: Some(record),
        })
    }

    /// Known only while a script that ends the flight plays (headless runs): the pilot's
    /// controls, and a script that hands back to the pilot, are not.
    fn future_is_known(&self) -> bool {
        self.script.as_ref().is_some_and(|s| s.ends_flight)
    }

    fn describe(&self) -> serde_json::Value {
        let v = self.trim.state.velocity_body_mps;
        serde_json::json!({
            "kind": "aircraft",
            "aircraft": self.aircraft.model.name,
            "scenario": self.script.as_ref().map(|s| &s.scenario),
            "trim": {
                "throttle": self.trim.controls.throttle,
                "elevator": self.trim.controls.elevator,
                "alpha_rad": v.z.atan2(v.x),
            },
        })
    }
}
