//! Scenario files (`scenarios/*.toml`): a trimmed start and control events over time.
//!
//! ```toml
//! name = "throttle-step"
//! duration_s = 40.0
//! [trim]
//! airspeed_mps = 50.0
//! altitude_m = 1000.0
//! [[event]]
//! t_s = 10.0
//! control = "throttle"   # throttle | elevator | aileron | rudder
//! value = 1.0            # absolute setting, or `delta = …` relative to the trim setting
//! ramp_s = 0.0           # optional: reach the new setting linearly over this time
//! ```

use crate::aircraft::Controls;
use crate::config::Source;
use crate::error::{InputError, Num};
use serde::{Deserialize, Serialize};

/// The scenario files built into the binary (name, file text).
pub const BUILT_IN: &[(&str, &str)] = &[
    (
        "throttle-step",
        include_str!("../../scenarios/throttle-step.toml"),
    ),
    ("descent", include_str!("../../scenarios/descent.toml")),
    ("roll-turn", include_str!("../../scenarios/roll-turn.toml")),
    ("pull-up", include_str!("../../scenarios/pull-up.toml")),
];

/// The control an event sets (`control = "throttle"` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControlName {
    /// Throttle, 0 … 1.
    Throttle,
    /// Elevator, −1 (pull) … +1 (push).
    Elevator,
    /// Aileron, −1 (roll left) … +1 (roll right).
    Aileron,
    /// Rudder, −1 (nose left) … +1 (nose right).
    Rudder,
}

/// The trimmed start (`[trim]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrimFile {
    /// Trim airspeed (m/s).
    pub airspeed_mps: f64,
    /// Trim altitude (m).
    pub altitude_m: f64,
}

/// One control event (`[[event]]`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Time the event begins (s), within the scenario's duration.
    pub t_s: f64,
    /// The control it sets.
    pub control: ControlName,
    /// Absolute setting; exactly one of `value` and `delta`.
    pub value: Option<f64>,
    /// Setting relative to the trim setting; exactly one of `value` and `delta`.
    pub delta: Option<f64>,
    /// Time to reach the new setting linearly (s); 0 (a step) if omitted.
    #[serde(default)]
    pub ramp_s: f64,
}

/// A scripted flight: a trimmed start and control events over time.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The scenario's name.
    pub name: String,
    /// Free text about the scenario (optional).
    #[serde(default)]
    pub description: String,
    /// Length of the flight (s).
    pub duration_s: f64,
    /// The trimmed start.
    pub trim: TrimFile,
    #[serde(default)]
    /// Control events, in time order once loaded.
    pub event: Vec<Event>,
    /// Where the scenario was loaded from (not part of the file).
    #[serde(skip)]
    origin: Origin,
}

/// The source of a loaded scenario, for messages.
#[derive(Debug, Clone, Default)]
struct Origin {
    source_name: String,
    text: std::sync::Arc<str>,
}

fn get(c: &Controls, name: ControlName) -> f64 {
    match name {
        ControlName::Throttle => c.throttle,
        ControlName::Elevator => c.elevator,
        ControlName::Aileron => c.aileron,
        ControlName::Rudder => c.rudder,
    }
}

fn set(c: &mut Controls, name: ControlName, v: f64) {
    match name {
        ControlName::Throttle => c.throttle = v,
        ControlName::Elevator => c.elevator = v,
        ControlName::Aileron => c.aileron = v,
        ControlName::Rudder => c.rudder = v,
    }
}

impl Scenario {
    /// Load a built-in scenario by name, or a file by path.
    pub fn load(name_or_path: &str) -> Result<Self, InputError> {
        let (name, text) = crate::config::read_named(BUILT_IN, name_or_path, "scenario")?;
        Self::from_toml(&Source::new(name, &text))
    }

    /// Parse and check a scenario file's text; events are sorted by time.
    pub fn from_toml(source: &Source) -> Result<Self, InputError> {
        let mut s: Scenario = source.parse()?;
        let c = source.checker();
        c.range("duration_s", s.duration_s, 1e-3, 24.0 * 3600.0)?;
        c.range("trim.airspeed_mps", s.trim.airspeed_mps, 1.0, 300.0)?;
        c.range("trim.altitude_m", s.trim.altitude_m, 1.0, 20_000.0)?;
        for (i, e) in s.event.iter().enumerate() {
            let field = |k: &str| format!("event[{i}].{k}");
            let err = |k: &str, m: String| {
                let mut e = c.error(&field(k), m);
                e.line = nth_event_key_line(source.text, i, k).or(e.line);
                e
            };
            if !e.t_s.is_finite() || e.t_s < 0.0 || e.t_s > s.duration_s {
                return Err(err(
                    "t_s",
                    format!(
                        "event time {} is outside 0…{} s",
                        Num(e.t_s),
                        Num(s.duration_s)
                    ),
                ));
            }
            if !e.ramp_s.is_finite() || e.ramp_s < 0.0 {
                return Err(err(
                    "ramp_s",
                    format!("ramp {} must be a finite time ≥ 0", Num(e.ramp_s)),
                ));
            }
            match (e.value, e.delta) {
                (Some(v), None) => {
                    let (lo, hi) = if e.control == ControlName::Throttle {
                        (0.0, 1.0)
                    } else {
                        (-1.0, 1.0)
                    };
                    if !v.is_finite() || v < lo || v > hi {
                        return Err(err(
                            "value",
                            format!("value {} is outside {lo}…{hi}", Num(v)),
                        ));
                    }
                }
                (None, Some(d)) => {
                    if !d.is_finite() || d.abs() > 2.0 {
                        return Err(err(
                            "delta",
                            format!("delta {} must be finite and within ±2", Num(d)),
                        ));
                    }
                }
                _ => {
                    return Err(err(
                        "value",
                        "give exactly one of `value` and `delta`".into(),
                    ));
                }
            }
        }
        // Events in time order (stable, so same-time events keep their file order); the
        // hot path `controls_at` relies on it.
        s.event.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        s.origin = Origin {
            source_name: source.name.clone(),
            text: source.text.into(),
        };
        Ok(s)
    }

    /// Where the scenario came from: its file path or `built-in scenario NAME` (for one not
    /// loaded from a file, `scenario NAME`).
    pub fn source_name(&self) -> String {
        if self.origin.source_name.is_empty() {
            format!("scenario {}", self.name)
        } else {
            self.origin.source_name.clone()
        }
    }

    /// Line of the dotted field `path` (`trim.airspeed_mps`) in the scenario's file.
    pub fn line_of(&self, path: &str) -> Option<usize> {
        crate::config::find_key_line(&self.origin.text, path)
    }

    /// Control settings at time `t_s` from a trimmed start; each control follows its events
    /// in time order (sorted when the file is loaded), ramping linearly from wherever it was when the event began. Results
    /// are clamped to the valid ranges.
    pub fn controls_at(&self, t_s: f64, trim: &Controls) -> Controls {
        let mut c = *trim;
        for name in [
            ControlName::Throttle,
            ControlName::Elevator,
            ControlName::Aileron,
            ControlName::Rudder,
        ] {
            let mut value = get(trim, name);
            for e in self.event.iter().filter(|e| e.control == name) {
                if e.t_s > t_s {
                    break;
                }
                let target = e
                    .value
                    .unwrap_or_else(|| get(trim, name) + e.delta.unwrap_or(0.0));
                let progress = if e.ramp_s > 0.0 {
                    ((t_s - e.t_s) / e.ramp_s).min(1.0)
                } else {
                    1.0
                };
                value += (target - value) * progress;
            }
            set(&mut c, name, value);
        }
        c.sanitized()
    }
}

/// Line of key `k` inside the `i`-th `[[event]]` table.
fn nth_event_key_line(text: &str, i: usize, key: &str) -> Option<usize> {
    let mut count = 0usize;
    let mut inside = false;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        match crate::config::header_of(t) {
            Some((name, true)) if name == ["event"] => {
                inside = count == i;
                count += 1;
                continue;
            }
            Some(_) => inside = false,
            None => {}
        }
        if inside && t.split('=').next().map(str::trim) == Some(key) {
            return Some(n + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_ins_parse() {
        for (name, _) in BUILT_IN {
            assert_eq!(&Scenario::load(name).unwrap().name, name);
        }
    }

    #[test]
    fn steps_and_ramps() {
        let s = Scenario::load("descent").unwrap();
        let trim = Controls {
            throttle: 0.5,
            elevator: 0.1,
            aileron: 0.0,
            rudder: 0.0,
        };
        assert_eq!(s.controls_at(5.0, &trim).elevator, 0.1);
        assert!((s.controls_at(10.25, &trim).elevator - 0.14).abs() < 1e-12);
        assert!((s.controls_at(11.0, &trim).elevator - 0.18).abs() < 1e-12);
        assert!((s.controls_at(39.0, &trim).elevator - 0.1).abs() < 1e-12);
        let t = Scenario::load("throttle-step").unwrap();
        assert_eq!(t.controls_at(12.0, &trim).throttle, 1.0);
        assert_eq!(t.controls_at(20.0, &trim).throttle, 0.0);
        assert_eq!(t.controls_at(30.0, &trim).throttle, 0.5);
    }

    #[test]
    fn bad_event_names_its_line() {
        let text = "name = \"x\"\nduration_s = 10.0\n[trim]\nairspeed_mps = 50.0\naltitude_m = 1000.0\n[[event]]\nt_s = 1.0\ncontrol = \"throttle\"\nvalue = 1.0\n[[event]]\nt_s = 2.0\ncontrol = \"throttle\"\nvalue = 1.5\n";
        let err = Scenario::from_toml(&Source::new("s.toml", text)).unwrap_err();
        assert_eq!(err.line, Some(13));
        assert_eq!(err.field.as_deref(), Some("event[1].value"));
    }
}
