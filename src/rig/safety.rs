//! The safety layer every rig output passes through, pure and deterministic (the frame
//! interval `dt_s` is data; nothing reads a clock).
//!
//! Per frame, with park legs `P`, neutral legs `N`, live legs `L` and intensity `I ∈ [0, 1]`:
//!
//! 1. intensity ramps toward its set point at most `dt/intensity_ramp_s` a frame (never steps);
//!    the live legs are scaled about neutral, `L_I = N + I·(L − N)`;
//! 2. the blend target: starting `T = P + s(w)·(L_I − P)` with `w` rising `dt/soft_start_s`
//!    a frame; engaged `T = L_I`; parking `T = P + s(w)·(F − P)` with `F` the target when the
//!    park began and `w` falling `dt/park_s` a frame; otherwise `T = P`. `s(w) = w²(3 − 2w)`
//!    (smoothstep: zero slope at both ends, so position and velocity are smooth);
//! 3. per actuator, a tracker with speed limit `v_max` and acceleration limit `a_max` follows
//!    `T`: desired speed toward `T` the largest from which it can still stop in the distance
//!    left, `v_stop = (−a·dt + √((a·dt)² + 8·a·|e|))/2`, capped by `v_max` and `|e|/dt`; the
//!    speed changes by at most `a·dt` a frame;
//! 4. a final clamp to `[leg_min, leg_max]`: a non-finite value becomes the last value sent,
//!    an out-of-range one the nearest limit; both are counted (they would be a bug upstream).
//!
//! Parking starts on [`SafetyLayer::park`] (exit, signal), [`SafetyLayer::estop`],
//! [`SafetyLayer::fault`] (an internal error, or non-finite live legs) and when the live legs
//! stop coming (`None` while starting or engaged: the source timed out). E-stop and fault are
//! latched: nothing engages again until [`SafetyLayer::reset`] at park.

use super::state::{RigState, StateChange};
use crate::platform::Rig;

/// Speed limit used when the platform file gives none (m/s).
pub const DEFAULT_MAX_SPEED_MPS: f64 = 0.25;
/// Acceleration limit used when the platform file gives none (m/s²).
pub const DEFAULT_MAX_ACCEL_MPS2: f64 = 2.0;

/// Where the rig rests when parked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ParkPose {
    /// Every leg at its minimum (a rig resting on its end stops).
    Minimum,
    /// The neutral pose (mid-stroke; for bases that park themselves, such as MOOG).
    Neutral,
}

/// The safety settings of a profile (the `[safety]` table).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetySettings {
    /// Soft start from park to the live pose (s).
    pub soft_start_s: f64,
    /// Park from wherever the rig is (s).
    pub park_s: f64,
    /// Park position.
    pub park: ParkPose,
    /// Master intensity at start (%, 0 … 100).
    pub intensity_pct: f64,
    /// Time the intensity takes from 0 to 100 % (s).
    pub intensity_ramp_s: f64,
}

impl Default for SafetySettings {
    fn default() -> Self {
        SafetySettings {
            soft_start_s: 3.0,
            park_s: 3.0,
            park: ParkPose::Minimum,
            intensity_pct: 100.0,
            intensity_ramp_s: 2.0,
        }
    }
}

/// The limits and positions the layer works with, from the platform and the settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyConfig {
    /// Settings from the profile.
    pub settings: SafetySettings,
    /// Shortest leg (m).
    pub leg_min_m: f64,
    /// Longest leg (m).
    pub leg_max_m: f64,
    /// Speed limit of every actuator (m/s).
    pub max_speed_mps: f64,
    /// Acceleration limit of every actuator (m/s²).
    pub max_accel_mps2: f64,
    /// Leg lengths at park (m).
    pub park_legs_m: [f64; 6],
    /// Leg lengths at the neutral pose (m).
    pub neutral_legs_m: [f64; 6],
}

impl SafetyConfig {
    /// The configuration for `rig` with `settings`: limits from the platform file (or
    /// [`DEFAULT_MAX_SPEED_MPS`], [`DEFAULT_MAX_ACCEL_MPS2`]), neutral from its inverse
    /// kinematics.
    pub fn new(rig: &Rig, settings: SafetySettings) -> Self {
        let neutral = crate::platform::kinematics::inverse(rig, &crate::frames::Pose::NEUTRAL);
        SafetyConfig {
            settings,
            leg_min_m: rig.leg_min_m,
            leg_max_m: rig.leg_max_m,
            max_speed_mps: rig.leg_max_speed_mps.unwrap_or(DEFAULT_MAX_SPEED_MPS),
            max_accel_mps2: rig.leg_max_accel_mps2.unwrap_or(DEFAULT_MAX_ACCEL_MPS2),
            park_legs_m: match settings.park {
                ParkPose::Minimum => [rig.leg_min_m; 6],
                ParkPose::Neutral => neutral,
            },
            neutral_legs_m: neutral,
        }
    }
}

/// `s(w) = w²(3 − 2w)`.
fn smoothstep(w: f64) -> f64 {
    let w = w.clamp(0.0, 1.0);
    w * w * (3.0 - 2.0 * w)
}

/// The safety layer's state: see the module documentation for the equations.
#[derive(Debug, Clone)]
pub struct SafetyLayer {
    config: SafetyConfig,
    state: RigState,
    t_s: f64,
    weight: f64,
    from_m: [f64; 6],
    target_m: [f64; 6],
    intensity: f64,
    intensity_set: f64,
    pos_m: [f64; 6],
    sent_m: [f64; 6],
    vel_mps: [f64; 6],
    at_park: bool,
    clamped: u64,
    frames: u64,
    log: Vec<StateChange>,
}

impl SafetyLayer {
    /// A layer at park (the rig is assumed parked when washout connects), disconnected.
    pub fn new(config: SafetyConfig) -> Self {
        let intensity = (config.settings.intensity_pct / 100.0).clamp(0.0, 1.0);
        SafetyLayer {
            state: RigState::Disconnected,
            t_s: 0.0,
            weight: 0.0,
            from_m: config.park_legs_m,
            target_m: config.park_legs_m,
            intensity,
            intensity_set: intensity,
            pos_m: config.park_legs_m,
            sent_m: config.park_legs_m,
            vel_mps: [0.0; 6],
            at_park: true,
            clamped: 0,
            frames: 0,
            log: Vec::new(),
            config,
        }
    }

    fn set_state(&mut self, to: RigState, why: impl Into<String>) {
        if to != self.state {
            self.log.push(StateChange {
                t_s: self.t_s,
                from: self.state,
                to,
                why: why.into(),
            });
            self.state = to;
        }
    }

    /// The transport is open: hold park.
    pub fn connected(&mut self, what: &str) {
        if self.state == RigState::Disconnected {
            self.set_state(RigState::Connected, what.to_string());
        }
    }

    /// The transport closed or failed.
    pub fn disconnected(&mut self, why: &str) {
        self.set_state(RigState::Disconnected, why.to_string());
    }

    /// Begin the soft start: only when connected or parked, at park, and not latched.
    pub fn engage(&mut self) -> Result<(), String> {
        match self.state {
            RigState::Connected | RigState::Parked if self.at_park => {
                self.weight = 0.0;
                let why = format!("soft start over {:.1} s", self.config.settings.soft_start_s);
                self.set_state(RigState::Starting, why);
                Ok(())
            }
            RigState::Starting | RigState::Engaged => Ok(()),
            s => Err(format!("cannot engage while {s}")),
        }
    }

    fn begin_park(&mut self, to: RigState, why: String) {
        // Park from the last target over the whole park time.
        if !self.at_park || self.state.is_moving_live() {
            self.from_m = self.target_m;
            self.weight = 1.0;
        }
        self.set_state(to, why);
    }

    /// Park smoothly (normal exit, a signal, a request). No effect while parked or latched.
    pub fn park(&mut self, why: &str) {
        if matches!(self.state, RigState::Starting | RigState::Engaged) {
            self.begin_park(RigState::Parking, why.to_string());
        }
    }

    /// Emergency stop: park smoothly and latch.
    pub fn estop(&mut self, why: &str) {
        if self.state != RigState::EStop {
            self.begin_park(RigState::EStop, why.to_string());
        }
    }

    /// An internal error: park smoothly and latch (an E-stop stays an E-stop).
    pub fn fault(&mut self, why: &str) {
        if !matches!(self.state, RigState::EStop | RigState::Fault) {
            self.begin_park(RigState::Fault, why.to_string());
        }
    }

    /// Clear a latched E-stop or fault once at park (state becomes parked).
    pub fn reset(&mut self) -> Result<(), String> {
        match self.state {
            RigState::EStop | RigState::Fault if self.at_park => {
                self.set_state(RigState::Parked, "reset at park");
                Ok(())
            }
            RigState::EStop | RigState::Fault => Err("the rig is still parking".into()),
            _ => Ok(()),
        }
    }

    /// Set the master intensity (%, 0 … 100); it ramps there.
    pub fn set_intensity_pct(&mut self, pct: f64) -> Result<(), String> {
        if !pct.is_finite() || !(0.0..=100.0).contains(&pct) {
            return Err(format!("intensity {pct} is not 0 … 100 %"));
        }
        self.intensity_set = pct / 100.0;
        Ok(())
    }

    /// One output frame `dt_s` after the previous: `live_m` is the live pose's legs (m), or
    /// `None` when the source has no fresh motion. Returns the legs to send, always finite
    /// and within `[leg_min, leg_max]`.
    pub fn step(&mut self, dt_s: f64, live_m: Option<&[f64; 6]>) -> [f64; 6] {
        let dt = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            1e-3
        };
        self.t_s += dt;
        self.frames += 1;
        let c = self.config;
        // Intensity ramp.
        let step = dt / c.settings.intensity_ramp_s.max(1e-9);
        self.intensity += (self.intensity_set - self.intensity).clamp(-step, step);
        // Live legs: any non-finite value is an internal error.
        let live = match live_m {
            Some(l) if l.iter().all(|v| v.is_finite()) => Some(*l),
            Some(_) => {
                self.fault("non-finite leg length from the pipeline");
                None
            }
            None => None,
        };
        if self.state.is_moving_live() && live.is_none() {
            self.begin_park(RigState::Parking, "no fresh motion (source timeout)".into());
        }
        let scaled = |l: &[f64; 6]| -> [f64; 6] {
            std::array::from_fn(|i| {
                c.neutral_legs_m[i] + self.intensity * (l[i] - c.neutral_legs_m[i])
            })
        };
        let blend = |a: &[f64; 6], b: &[f64; 6], s: f64| -> [f64; 6] {
            std::array::from_fn(|i| a[i] + s * (b[i] - a[i]))
        };
        self.target_m = match (self.state, live) {
            (RigState::Starting, Some(l)) => {
                self.weight = (self.weight + dt / c.settings.soft_start_s.max(1e-9)).min(1.0);
                let t = blend(&c.park_legs_m, &scaled(&l), smoothstep(self.weight));
                if self.weight >= 1.0 {
                    self.set_state(RigState::Engaged, "soft start complete");
                }
                t
            }
            (RigState::Engaged, Some(l)) => scaled(&l),
            (RigState::Parking | RigState::EStop | RigState::Fault, _) => {
                self.weight = (self.weight - dt / c.settings.park_s.max(1e-9)).max(0.0);
                blend(&c.park_legs_m, &self.from_m, smoothstep(self.weight))
            }
            _ => c.park_legs_m,
        };
        // Speed- and acceleration-limited tracker.
        let (v_max, a_max) = (c.max_speed_mps, c.max_accel_mps2);
        let mut moved = 0.0f64;
        for i in 0..6 {
            let e = self.target_m[i] - self.pos_m[i];
            let v_stop =
                0.5 * (-a_max * dt + ((a_max * dt).powi(2) + 8.0 * a_max * e.abs()).sqrt());
            let v_des = e.signum() * v_stop.min(v_max).min(e.abs() / dt);
            let v_prev = self.vel_mps[i];
            let v = v_des
                .clamp(v_prev - a_max * dt, v_prev + a_max * dt)
                .clamp(-v_max, v_max);
            self.vel_mps[i] = v;
            self.pos_m[i] += v * dt;
            moved = moved
                .max((self.pos_m[i] - c.park_legs_m[i]).abs())
                .max(v.abs());
        }
        // Final clamp: nothing non-finite or out of range reaches the wire.
        let mut out = [0.0; 6];
        for (i, o) in out.iter_mut().enumerate() {
            let p = self.pos_m[i];
            *o = if !p.is_finite() {
                self.clamped += 1;
                self.vel_mps[i] = 0.0;
                self.sent_m[i]
            } else if p < c.leg_min_m || p > c.leg_max_m {
                self.clamped += 1;
                p.clamp(c.leg_min_m, c.leg_max_m)
            } else {
                p
            };
            self.pos_m[i] = *o;
        }
        self.sent_m = out;
        let parking = matches!(
            self.state,
            RigState::Parking | RigState::EStop | RigState::Fault
        );
        self.at_park =
            moved < 1e-9 && (self.weight == 0.0 || !parking) && !self.state.is_moving_live();
        if self.state == RigState::Parking && self.weight == 0.0 && moved < 1e-9 {
            self.set_state(RigState::Parked, "at park");
        }
        out
    }

    /// The current state.
    pub fn state(&self) -> RigState {
        self.state
    }

    /// True when the rig is at rest at its park position.
    pub fn at_park(&self) -> bool {
        self.at_park
    }

    /// Output time: the sum of the frame intervals so far (s).
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The intensity now (%, after the ramp).
    pub fn intensity_pct(&self) -> f64 {
        100.0 * self.intensity
    }

    /// Values the final clamp had to change (non-finite or out of range): should stay 0.
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// Frames produced.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Every state change so far, in order.
    pub fn log(&self) -> &[StateChange] {
        &self.log
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig {
        &self.config
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer() -> SafetyLayer {
        let rig = Rig::load("default").unwrap();
        let mut s = SafetyLayer::new(SafetyConfig::new(&rig, SafetySettings::default()));
        s.connected("test");
        s
    }

    /// Run `n` frames toward `live`, checking range, speed and acceleration every frame.
    fn run(s: &mut SafetyLayer, n: usize, live: Option<[f64; 6]>, prev: &mut Vec<[f64; 6]>) {
        let c = *s.config();
        let dt = 0.01;
        for _ in 0..n {
            let out = s.step(dt, live.as_ref());
            for i in 0..6 {
                assert!((c.leg_min_m..=c.leg_max_m).contains(&out[i]));
                if let Some(p) = prev.last() {
                    assert!((out[i] - p[i]).abs() <= c.max_speed_mps * dt + 1e-12);
                    if prev.len() >= 2 {
                        let pp = prev[prev.len() - 2];
                        let acc = (out[i] - 2.0 * p[i] + pp[i]) / (dt * dt);
                        assert!(
                            acc.abs() <= c.max_accel_mps2 + 1e-6,
                            "acc {acc} frame {} state {:?} leg {i} {:?} {:?} {:?}",
                            prev.len(),
                            s.state(),
                            pp[i],
                            p[i],
                            out[i]
                        );
                    }
                }
            }
            prev.push(out);
        }
    }

    #[test]
    fn nothing_moves_before_engage_then_soft_start_timeout_park_and_estop_latch() {
        let mut s = layer();
        let c = *s.config();
        let live = c.neutral_legs_m.map(|n| n + 0.05);
        let mut out = Vec::new();
        run(&mut s, 100, Some(live), &mut out);
        assert_eq!(out.last().unwrap(), &c.park_legs_m, "connected holds park");
        s.engage().unwrap();
        run(&mut s, 400, Some(live), &mut out);
        assert_eq!(s.state(), RigState::Engaged);
        assert!((out.last().unwrap()[0] - live[0]).abs() < 1e-9);
        run(&mut s, 500, None, &mut out);
        assert_eq!(s.state(), RigState::Parked, "timeout parks");
        assert_eq!(out.last().unwrap(), &c.park_legs_m);
        s.engage().unwrap();
        run(&mut s, 200, Some(live), &mut out);
        s.estop("test");
        run(&mut s, 500, Some(live), &mut out);
        assert_eq!(s.state(), RigState::EStop);
        assert!(s.at_park());
        assert!(s.engage().is_err(), "E-stop is latched");
        s.reset().unwrap();
        assert_eq!(s.clamped(), 0);
        let states: Vec<RigState> = s.log().iter().map(|c| c.to).collect();
        assert_eq!(
            states,
            [
                RigState::Connected,
                RigState::Starting,
                RigState::Engaged,
                RigState::Parking,
                RigState::Parked,
                RigState::Starting,
                RigState::EStop,
                RigState::Parked
            ]
        );
    }

    #[test]
    fn intensity_ramps_and_non_finite_input_faults() {
        let mut s = layer();
        let c = *s.config();
        let live = c.neutral_legs_m.map(|n| n + 0.1);
        let mut out = Vec::new();
        s.engage().unwrap();
        run(&mut s, 400, Some(live), &mut out);
        s.set_intensity_pct(50.0).unwrap();
        assert!(s.set_intensity_pct(f64::NAN).is_err() && s.set_intensity_pct(101.0).is_err());
        run(&mut s, 1, Some(live), &mut out);
        assert!(s.intensity_pct() > 99.0, "ramped, not stepped");
        run(&mut s, 300, Some(live), &mut out);
        assert!((s.intensity_pct() - 50.0).abs() < 1e-9);
        assert!((out.last().unwrap()[0] - (c.neutral_legs_m[0] + 0.05)).abs() < 1e-9);
        run(&mut s, 10, Some([f64::NAN; 6]), &mut out);
        assert_eq!(s.state(), RigState::Fault);
        run(&mut s, 500, Some(live), &mut out);
        assert!(s.at_park() && s.engage().is_err());
    }
}
