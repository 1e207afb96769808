//! One input mapping layer for joystick and keyboard (`controls/*.toml`): dead zone,
//! inversion, expo, a throttle axis, keyboard deflection with spring-back, and a hold of the
//! trimmed controls when the stick disconnects. Pure: time and device events come in as
//! data, the controls go out.

use crate::aircraft::Controls;
use crate::config::Source;
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// The built-in `controls/default.toml`.
pub const DEFAULT_CONTROLS: &str = include_str!("../../controls/default.toml");

pub use crate::scenario::script::ControlName;

/// The axis names a controls file may use: gilrs's `Axis` variants as the joystick reports
/// them (`format!("{axis:?}")`).
pub const AXIS_NAMES: [&str; 8] = [
    "LeftStickX",
    "LeftStickY",
    "LeftZ",
    "RightStickX",
    "RightStickY",
    "RightZ",
    "DPadX",
    "DPadY",
];

/// One joystick axis mapped to a control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisMapping {
    /// gilrs axis name (`LeftStickX`, …).
    pub axis: String,
    /// The control it moves.
    pub control: ControlName,
    /// Reverse the axis.
    #[serde(default)]
    pub invert: bool,
    /// Cubic expo 0…1: `y = (1 − e)x + e x³`.
    #[serde(default)]
    pub expo: f64,
    /// Overrides the joystick's dead zone for this axis (fraction of full travel).
    pub deadzone: Option<f64>,
    /// For a throttle axis: the axis runs −1…1 (else 0…1).
    #[serde(default)]
    pub bipolar_throttle: bool,
}

/// The `[joystick]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JoystickConfig {
    /// Dead zone of every axis (fraction of full travel).
    pub deadzone: f64,
    /// The mapped axes.
    #[serde(default)]
    pub axis: Vec<AxisMapping>,
}

/// The `[keyboard]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyboardConfig {
    /// How fast a held key deflects a control surface (full travel per second).
    pub surface_rate_per_s: f64,
    /// How fast a held key moves the throttle (full travel per second).
    pub throttle_rate_per_s: f64,
}

/// The controls file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlsConfig {
    /// Joystick axes.
    pub joystick: JoystickConfig,
    /// Keyboard rates.
    pub keyboard: KeyboardConfig,
}

impl ControlsConfig {
    /// Load a controls file, or the built-in one for `None`.
    pub fn load(path: Option<&str>) -> Result<Self, InputError> {
        match path {
            None => Self::from_toml(&Source::new("built-in controls", DEFAULT_CONTROLS)),
            Some(p) => {
                let text = crate::config::read_text_at_most(p, crate::config::MAX_DATA_FILE_BYTES)
                    .map_err(|e| InputError::new(p, format!("cannot read controls file: {e}")))?;
                Self::from_toml(&Source::new(p, &text))
            }
        }
    }

    /// Parse and check a controls file.
    pub fn from_toml(source: &Source) -> Result<Self, InputError> {
        let c: ControlsConfig = source.parse()?;
        let check = source.checker();
        check.range("joystick.deadzone", c.joystick.deadzone, 0.0, 0.9)?;
        for (i, a) in c.joystick.axis.iter().enumerate() {
            if !AXIS_NAMES.contains(&a.axis.as_str()) {
                let near = AXIS_NAMES
                    .iter()
                    .find(|n| n.eq_ignore_ascii_case(&a.axis))
                    .map(|n| format!(" (did you mean \"{n}\"? names are case-sensitive)"))
                    .unwrap_or_default();
                return Err(check.error(
                    &format!("joystick.axis[{i}].axis"),
                    format!(
                        "unknown axis \"{}\"{near}; the gilrs axis names are {}",
                        a.axis.escape_debug(),
                        AXIS_NAMES.join(", ")
                    ),
                ));
            }
            check.range(&format!("joystick.axis[{i}].expo"), a.expo, 0.0, 1.0)?;
            if let Some(d) = a.deadzone {
                check.range(&format!("joystick.axis[{i}].deadzone"), d, 0.0, 0.9)?;
            }
        }
        check.range(
            "keyboard.surface_rate_per_s",
            c.keyboard.surface_rate_per_s,
            0.01,
            100.0,
        )?;
        check.range(
            "keyboard.throttle_rate_per_s",
            c.keyboard.throttle_rate_per_s,
            0.01,
            100.0,
        )?;
        Ok(c)
    }
}

/// Shape a raw axis value: non-finite → 0 (safe fallback), clamp to ±1, invert, dead zone
/// (rescaled so the output is continuous: `sign(x)(|x| − d)/(1 − d)`), then expo.
pub fn shape_axis(raw: f64, deadzone: f64, expo: f64, invert: bool) -> f64 {
    let mut x = if raw.is_finite() {
        raw.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    if invert {
        x = -x;
    }
    let d = deadzone.clamp(0.0, 0.99);
    let x = if x.abs() <= d {
        0.0
    } else {
        x.signum() * (x.abs() - d) / (1.0 - d)
    };
    (1.0 - expo) * x + expo * x * x * x
}

/// Keys held this frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeyState {
    /// Nose down (elevator forward).
    pub push: bool,
    /// Nose up (elevator back).
    pub pull: bool,
    /// Aileron left.
    pub roll_left: bool,
    /// Aileron right.
    pub roll_right: bool,
    /// Rudder left.
    pub yaw_left: bool,
    /// Rudder right.
    pub yaw_right: bool,
    /// More throttle.
    pub throttle_up: bool,
    /// Less throttle.
    pub throttle_down: bool,
}

/// Whether a stick is there.
#[derive(Debug, Clone, PartialEq)]
pub enum StickStatus {
    /// No stick was ever seen: keyboard only.
    None,
    /// This stick is in use.
    Connected(String),
    /// The stick went away: controls hold their trimmed values until it returns.
    Lost(String),
}

/// The mapping layer's state.
#[derive(Debug, Clone)]
pub struct InputMapper {
    /// The mapping.
    pub config: ControlsConfig,
    trim: Controls,
    axes: Vec<(String, f64)>,
    key_offsets: [f64; 3],
    throttle: f64,
    /// Whether a stick is there.
    pub stick: StickStatus,
}

fn approach(value: f64, target: f64, step: f64) -> f64 {
    if value < target {
        (value + step).min(target)
    } else {
        (value - step).max(target)
    }
}

impl InputMapper {
    /// Controls at `trim` until input moves them.
    pub fn new(config: ControlsConfig, trim: Controls) -> Self {
        InputMapper {
            config,
            trim,
            axes: Vec::new(),
            key_offsets: [0.0; 3],
            throttle: trim.throttle,
            stick: StickStatus::None,
        }
    }

    /// New trimmed controls (reset, re-trim): offsets and the keyboard throttle follow.
    pub fn set_trim(&mut self, trim: Controls) {
        self.trim = trim;
        self.throttle = trim.throttle;
        self.key_offsets = [0.0; 3];
    }

    /// The trimmed controls.
    pub fn trim(&self) -> Controls {
        self.trim
    }

    /// A stick named `name` is in use.
    pub fn stick_connected(&mut self, name: &str) {
        self.stick = StickStatus::Connected(name.to_string());
    }

    /// The stick in use went away: hold the trimmed controls.
    pub fn stick_disconnected(&mut self) {
        let name = match &self.stick {
            StickStatus::Connected(n) | StickStatus::Lost(n) => n.clone(),
            StickStatus::None => return,
        };
        self.axes.clear();
        self.stick = StickStatus::Lost(name);
    }

    /// A raw axis value from the stick.
    pub fn set_axis(&mut self, axis: &str, value: f64) {
        match self.axes.iter_mut().find(|(a, _)| a == axis) {
            Some(entry) => entry.1 = value,
            None => self.axes.push((axis.to_string(), value)),
        }
    }

    /// A warning to show, if any.
    pub fn warning(&self) -> Option<String> {
        match &self.stick {
            StickStatus::Lost(name) => Some(format!(
                "joystick \"{name}\" disconnected: controls held at trim until it returns"
            )),
            _ => None,
        }
    }

    /// The controls after `dt_s` with these keys held.
    pub fn update(&mut self, keys: &KeyState, dt_s: f64) -> Controls {
        let dt = if dt_s.is_finite() {
            dt_s.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let kb = &self.config.keyboard;
        let surface_step = kb.surface_rate_per_s * dt;
        let axis_target = |neg: bool, pos: bool| match (neg, pos) {
            (true, false) => -1.0,
            (false, true) => 1.0,
            _ => 0.0,
        };
        let targets = [
            axis_target(keys.pull, keys.push),
            axis_target(keys.roll_left, keys.roll_right),
            axis_target(keys.yaw_left, keys.yaw_right),
        ];
        for (offset, target) in self.key_offsets.iter_mut().zip(targets) {
            *offset = approach(*offset, target, surface_step);
        }
        let throttle_step = kb.throttle_rate_per_s * dt;
        if keys.throttle_up && !keys.throttle_down {
            self.throttle = (self.throttle + throttle_step).min(1.0);
        } else if keys.throttle_down && !keys.throttle_up {
            self.throttle = (self.throttle - throttle_step).max(0.0);
        }

        let mut stick = [0.0f64; 3];
        let mut stick_throttle = None;
        if let StickStatus::Lost(_) = self.stick {
            // Hold at trim: the stick contributes nothing and the throttle returns to trim.
            self.throttle = self.trim.throttle;
        } else {
            let cfg = &self.config.joystick;
            for m in &cfg.axis {
                let Some((_, raw)) = self.axes.iter().find(|(a, _)| *a == m.axis) else {
                    continue;
                };
                let v = shape_axis(*raw, m.deadzone.unwrap_or(cfg.deadzone), m.expo, m.invert);
                match m.control {
                    ControlName::Elevator => stick[0] += v,
                    ControlName::Aileron => stick[1] += v,
                    ControlName::Rudder => stick[2] += v,
                    ControlName::Throttle => {
                        stick_throttle = Some(if m.bipolar_throttle {
                            0.5 * (v + 1.0)
                        } else {
                            v
                        })
                    }
                }
            }
        }
        if let Some(t) = stick_throttle {
            self.throttle = t.clamp(0.0, 1.0);
        }
        let o = &self.key_offsets;
        Controls {
            throttle: self.throttle,
            elevator: self.trim.elevator + stick[0] + o[0],
            aileron: self.trim.aileron + stick[1] + o[1],
            rudder: self.trim.rudder + stick[2] + o[2],
        }
        .sanitized()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mapper() -> InputMapper {
        let trim = Controls {
            throttle: 0.55,
            elevator: 0.15,
            aileron: 0.0,
            rudder: 0.0,
        };
        InputMapper::new(ControlsConfig::load(None).unwrap(), trim)
    }

    #[test]
    fn dead_zone_is_flat_then_continuous() {
        assert_eq!(shape_axis(0.04, 0.05, 0.0, false), 0.0);
        assert_eq!(shape_axis(-0.05, 0.05, 0.0, false), 0.0);
        assert!(shape_axis(0.0501, 0.05, 0.0, false) < 1e-3);
        assert!((shape_axis(1.0, 0.05, 0.0, false) - 1.0).abs() < 1e-12);
        assert!((shape_axis(0.525, 0.05, 0.0, false) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn inversion_and_expo() {
        assert_eq!(shape_axis(0.5, 0.0, 0.0, true), -0.5);
        let e = shape_axis(0.5, 0.0, 0.5, false);
        assert!((e - (0.25 + 0.5 * 0.125)).abs() < 1e-12);
        assert_eq!(
            shape_axis(1.0, 0.0, 0.7, false),
            1.0,
            "expo keeps full deflection"
        );
        assert_eq!(
            shape_axis(f64::NAN, 0.0, 0.0, false),
            0.0,
            "non-finite → centre"
        );
        assert_eq!(
            shape_axis(7.0, 0.0, 0.0, false),
            1.0,
            "out of range → clamped"
        );
    }

    #[test]
    fn stick_adds_to_trim_and_throttle_axis_is_absolute() {
        let mut m = mapper();
        m.stick_connected("pad");
        m.set_axis("LeftStickY", 1.0);
        m.set_axis("RightStickY", -1.0);
        let c = m.update(&KeyState::default(), 0.01);
        assert_eq!(c.elevator, 1.0, "0.15 trim + full push, clamped");
        assert_eq!(c.throttle, 0.0);
        m.set_axis("LeftStickY", 0.0);
        m.set_axis("RightStickY", 1.0);
        let c = m.update(&KeyState::default(), 0.01);
        assert!((c.elevator - 0.15).abs() < 1e-12);
        assert_eq!(c.throttle, 1.0);
    }

    #[test]
    fn disconnect_holds_trim_and_reconnect_resumes() {
        let mut m = mapper();
        m.stick_connected("stick");
        m.set_axis("LeftStickX", 0.8);
        m.set_axis("RightStickY", 1.0);
        assert!(m.update(&KeyState::default(), 0.01).aileron > 0.5);
        m.stick_disconnected();
        let held = m.update(&KeyState::default(), 0.01);
        assert_eq!(held, m.trim().sanitized());
        assert!(m.warning().unwrap().contains("disconnected"));
        m.stick_connected("stick");
        assert!(m.warning().is_none());
        m.set_axis("LeftStickX", -0.8);
        assert!(m.update(&KeyState::default(), 0.01).aileron < -0.5);
    }

    #[test]
    fn keyboard_deflects_at_rate_and_springs_back() {
        let mut m = mapper();
        let keys = KeyState {
            roll_right: true,
            throttle_up: true,
            ..Default::default()
        };
        let c = m.update(&keys, 0.25);
        assert!((c.aileron - 0.5).abs() < 1e-12, "2/s × 0.25 s");
        assert!((c.throttle - 0.675).abs() < 1e-12);
        let c = m.update(&KeyState::default(), 0.1);
        assert!(
            (c.aileron - 0.3).abs() < 1e-12,
            "springs back at the same rate"
        );
        assert!((c.throttle - 0.675).abs() < 1e-12, "throttle stays");
        let c = m.update(&KeyState::default(), 1.0);
        assert_eq!(c.aileron, 0.0);
    }

    #[test]
    fn unknown_axis_names_list_the_gilrs_names() {
        for (bad, hint) in [("Wheel", ""), ("LeftStickx", "LeftStickX")] {
            let text = DEFAULT_CONTROLS.replacen("\"RightStickX\"", &format!("\"{bad}\""), 1);
            let err = ControlsConfig::from_toml(&Source::new("c.toml", &text)).unwrap_err();
            assert_eq!(err.field.as_deref(), Some("joystick.axis[2].axis"));
            let line = text.lines().position(|l| l.contains(bad)).unwrap() + 1;
            assert_eq!(err.line, Some(line), "{err}");
            assert!(
                err.message.contains("LeftStickX, LeftStickY, LeftZ"),
                "{err}"
            );
            assert!(err.message.contains(hint), "{err}");
        }
        // The list is gilrs's own names.
        use gilrs::Axis::*;
        for axis in [
            LeftStickX,
            LeftStickY,
            LeftZ,
            RightStickX,
            RightStickY,
            RightZ,
            DPadX,
            DPadY,
        ] {
            assert!(AXIS_NAMES.contains(&format!("{axis:?}").as_str()));
        }
    }

    #[test]
    fn bad_controls_file_names_the_field() {
        let text = DEFAULT_CONTROLS.replace("deadzone = 0.05", "deadzone = 2.0");
        let err = ControlsConfig::from_toml(&Source::new("c.toml", &text)).unwrap_err();
        assert_eq!(err.field.as_deref(), Some("joystick.deadzone"));
        assert!(err.line.is_some());
    }
}
