//! Parameters of the MPC algorithm, all in physical units and independent of the loop rate:
//! weights are per second of horizon, the horizon and grid in seconds, the control rate in
//! hertz.

use crate::config::Checker;
use crate::cueing::vestibular::{CanalParams, OtolithParams};
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// Share of each degree of freedom's single-axis range that the workspace box gives it,
/// before the common scale that makes the whole box reachable (see [`super::workspace`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkspaceShare {
    /// Surge.
    pub x: f64,
    /// Sway.
    pub y: f64,
    /// Heave.
    pub z: f64,
    /// Roll.
    pub roll: f64,
    /// Pitch.
    pub pitch: f64,
    /// Yaw. Default 0.5: `roll-turn` is the one tuning flight that reaches the 0.2 bound,
    /// and with the other defaults its score is 2.8992 at 0.2, 2.8235 at 0.35, 2.7998 at
    /// 0.5, 2.9939 at 0.7 and 2.9948 at 1.0 (README); yaw's pull back does not weaken with a
    /// wider share ([`YAW_PULL_SHARE`]).
    pub yaw: f64,
}

/// Adaptation time constant `τ_a` (s) of the canal models the MPC plans with, in place of
/// the reference sheet's 30 s (§4.1), which the comparison's perceived signals keep. The
/// adaptation's zero is the canal's second zero at 0 rad/s: it decides how slow a rotation
/// must be to go unnoticed, so how freely a plan may bring the rig home. With 30 s, a rate
/// weight heavy enough to cue the aircraft's rotations (`q_rate` 30000) left the rig 0.0347
/// rad from neutral after `tune`'s return probe (0.01 allowed); with 10 s it ends 0.0060 rad
/// out, and the tuning flights score 6.7991 in sum against 7.2485 with the defaults before
/// (measured on the built-in scenarios, README). 5 s scored 6.8936; 15 s ended the probe
/// 0.0200 rad out.
pub const MPC_CANAL_ADAPTATION_S: f64 = 10.0;

/// Yaw's pull back `w_angle` is scaled as if yaw's range were this share of its single-axis
/// range, whatever [`WorkspaceShare::yaw`] is, so that a wider share lets yaw use more of
/// its range without slowing its return: with the pull scaled to the share itself, the
/// return probe ended 0.021 rad from neutral at share 0.5 and 0.104 rad at 1.0 (0.0004 at
/// 0.2; the defaults before 2026-12-24). 0.15 since the rate weight became 30000: at 0.2
/// yaw ended 0.0105 and 0.0120 rad out 90 s after two of the property test's adversarial
/// segments (0.01 allowed); 0.15 and 0.1 pass, the tuning flights scoring 6.7991 and 6.8320
/// in sum (6.7754 at 0.2).
pub const YAW_PULL_SHARE: f64 = 0.15;

impl Default for WorkspaceShare {
    fn default() -> Self {
        WorkspaceShare {
            x: 1.0,
            y: 1.0,
            z: 0.8,
            roll: 1.0,
            pitch: 1.0,
            yaw: 0.5,
        }
    }
}

impl WorkspaceShare {
    /// As an array (x, y, z, roll, pitch, yaw).
    pub fn to_array(self) -> [f64; 6] {
        [self.x, self.y, self.z, self.roll, self.pitch, self.yaw]
    }
}

/// Parameters of the model-predictive algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcParams {
    /// Scale of the specific force's departure from 1 g (the reference).
    pub scale: f64,
    /// Scale of the body rates (the reference).
    pub rotational_scale: f64,
    /// Limit of the scaled specific-force departure, per axis (m/s²).
    pub specific_force_limit_mps2: f64,
    /// Limit of the scaled body rates, per axis (rad/s).
    pub angular_rate_limit_radps: f64,
    /// Prediction horizon (s).
    pub horizon_s: f64,
    /// Prediction grid step (s); the horizon holds `round(horizon_s / grid_s)` steps.
    pub grid_s: f64,
    /// Control blocks over the horizon (move blocking, see [`super::qp::block_lengths`]):
    /// the controls are held over blocks that lengthen towards the horizon's end; at least
    /// the number of grid steps means no blocking.
    pub control_blocks: f64,
    /// Time constant of the first-order lag between the plan's controls and the applied
    /// ones (s): keeps the pose's velocity continuous across re-plans; 0 applies the plan
    /// as it is.
    pub control_smoothing_s: f64,
    /// Rate at which the QP is solved (Hz); between solves the plan's first control is
    /// applied at the simulation rate.
    pub control_rate_hz: f64,
    /// Preview mode: the future reference is handed to the algorithm (scripted scenarios,
    /// recordings) instead of being predicted from the present. The previewed reference is
    /// faded over the horizon as the causal prediction decays (`reference_decay_radps`,
    /// `rate_reference_decay_radps`, the same two values for both modes; both 0 hand it
    /// over unfaded): unfaded, preview scored worse than causal on three of the four
    /// built-in scenarios (README). So a sustained cue's steady felt share is the causal
    /// one in preview mode too (0.37 of a sustained surge or sway step at the default 0.3).
    pub preview: bool,
    /// Causal prediction of the future specific-force reference, `r(t + τ) = r(t)·e^(−λτ)`
    /// (rad/s); 0 holds the present value over the horizon. In preview mode the previewed
    /// force is faded by the same `e^(−λτ)`. Default 0.3: measured on the tuning scenarios,
    /// a faster decay scores better on transient manoeuvres but delivers less of a
    /// sustained cue (steady felt share of a sustained surge or sway step: 0.99 at 0,
    /// 0.75 at 0.1, 0.37 at 0.3, 0.10 at 0.5; the wrong sign from about 0.6 on).
    pub reference_decay_radps: f64,
    /// Causal prediction of the future angular-rate reference, `ω(t + τ) = ω(t)·e^(−λτ)`
    /// (rad/s), and the fade of a previewed rate, apart from the force's: an aircraft holds a
    /// load or an attitude for many seconds but a body rate only briefly, and a held rate
    /// plans the rotational cue into an angle it must then return from (a felt rate of its
    /// own). Default 1.0: the best of 0.3 (the force's), 0.5, 0.75, 1, 1.5, 2 and 3 rad/s on
    /// the tuning scenarios (`throttle-step`, `roll-turn`, `descent`: score sum 7.61 at 0.3,
    /// 7.25 at 1, 7.36 at 3).
    pub rate_reference_decay_radps: f64,
    /// Otolith model (the perceived specific force).
    pub otolith: OtolithParams,
    /// Canal model of the roll axis (default: the reference sheet's with the adaptation
    /// time constant [`MPC_CANAL_ADAPTATION_S`]).
    pub canal_roll: CanalParams,
    /// Canal model of the pitch axis (as roll).
    pub canal_pitch: CanalParams,
    /// Canal model of the yaw axis (as roll).
    pub canal_yaw: CanalParams,
    /// Weight on the perceived specific-force error ((m/s²)⁻² s⁻¹), surge and sway.
    pub q_force: f64,
    /// Weight on the perceived vertical specific-force error ((m/s²)⁻² s⁻¹).
    pub q_force_z: f64,
    /// Weight on the perceived angular-rate error ((rad/s)⁻² s⁻¹).
    pub q_rate: f64,
    /// Pull back to neutral on the translations (m⁻² s⁻¹).
    pub w_position: f64,
    /// Pull back on the translational velocities ((m/s)⁻² s⁻¹).
    pub w_velocity: f64,
    /// Pull back on the tilt-coordination angles (rad⁻² s⁻¹).
    pub w_tilt: f64,
    /// Pull back on the rotational-cue angles (rad⁻² s⁻¹).
    pub w_angle: f64,
    /// Effort on the translational accelerations ((m/s²)⁻² s⁻¹).
    pub r_accel: f64,
    /// Effort on the angular rates ((rad/s)⁻² s⁻¹).
    pub r_rate: f64,
    /// Effort on the change of the accelerations, the jerk ((m/s³)⁻² s⁻¹). Default 1e-3: with
    /// the rates' faster reference decay, 1e-4 let the keyboard manoeuvre's peak felt jerk
    /// rise from 19.6 to 34.9 m/s³; 1e-3 gives 20.5 for a 0.04 % higher score (README).
    pub r_jerk: f64,
    /// Effort on the change of the angular rates ((rad/s²)⁻² s⁻¹).
    pub r_angular_accel: f64,
    /// Tilt-coordination rate bound (rad/s): at or below the perception threshold.
    pub tilt_rate_limit_radps: f64,
    /// Bound of the rotational-cue angular rate (rad/s); lowered automatically if the
    /// rig's leg speed needs it.
    pub rate_limit_radps: f64,
    /// Bound of the translational velocity (m/s); lowered automatically if the rig's leg
    /// speed needs it.
    pub velocity_limit_mps: f64,
    /// Bound of the translational acceleration (m/s²).
    pub accel_limit_mps2: f64,
    /// Share of each DOF's single-axis range in the per-DOF bounds.
    pub workspace_share: WorkspaceShare,
    /// Share of each leg's half stroke (about mid-stroke, less the margin), and of each
    /// joint's angle range, that the plans may use; below 1 so that the workspace limiter's
    /// soft knee is never reached.
    pub leg_stroke_share: f64,
    /// Rate of the fallback's return to neutral after a failed solve, once the previous
    /// plan is used up (rad/s).
    pub washout_radps: f64,
    /// Limit of the constraints the dual active-set solver may add in one solve; a solve
    /// that needs more counts as failed and falls back.
    pub solver_max_iter: f64,
}

impl Default for MpcParams {
    fn default() -> Self {
        MpcParams {
            scale: 1.0,
            rotational_scale: 1.0,
            specific_force_limit_mps2: 10.0,
            angular_rate_limit_radps: 34.4f64.to_radians(),
            horizon_s: 2.0,
            grid_s: 0.1,
            control_blocks: 5.0,
            control_smoothing_s: 0.05,
            control_rate_hz: 100.0,
            preview: false,
            reference_decay_radps: 0.3,
            rate_reference_decay_radps: 1.0,
            otolith: OtolithParams::default(),
            canal_roll: CanalParams {
                tau_a_s: MPC_CANAL_ADAPTATION_S,
                ..CanalParams::ROLL
            },
            canal_pitch: CanalParams {
                tau_a_s: MPC_CANAL_ADAPTATION_S,
                ..CanalParams::PITCH
            },
            canal_yaw: CanalParams {
                tau_a_s: MPC_CANAL_ADAPTATION_S,
                ..CanalParams::YAW
            },
            q_force: 1.0,
            q_force_z: 1.0,
            // About 9 times the weight at which 1 deg/s weighs as 1 m/s² ((180/π)² =
            // 3283): the rotational cue is then not used to tilt, and the rig follows the
            // aircraft's rotations. Measured on the tuning flights (sum of scores, README):
            // 6.9390 at 10000, 6.7991 at 30000, 6.7595 at 50000; the return probe ends 0.0032,
            // 0.0060 and 0.0096 rad from neutral (0.01 allowed), so 50000 is at its edge.
            q_rate: 30000.0,
            w_position: 2.0,
            w_velocity: 0.5,
            w_tilt: 0.05,
            w_angle: 2.0,
            r_accel: 0.001,
            r_rate: 0.01,
            r_jerk: 1e-3,
            r_angular_accel: 1e-3,
            tilt_rate_limit_radps: 3.0f64.to_radians(),
            rate_limit_radps: 0.5,
            velocity_limit_mps: 0.3,
            accel_limit_mps2: 5.0,
            workspace_share: WorkspaceShare::default(),
            leg_stroke_share: 0.75,
            washout_radps: 1.0,
            solver_max_iter: 1000.0,
        }
    }
}

/// Fewest grid steps in the MPC's horizon.
pub const MIN_GRID_STEPS: usize = 2;
/// Most grid steps in the MPC's horizon (the QP's size grows with their square).
pub const MAX_GRID_STEPS: usize = 200;

impl MpcParams {
    /// Check every value; `prefix` is the TOML table these came from (for error places).
    pub fn validate(&self, c: &Checker, prefix: &str) -> Result<(), InputError> {
        crate::cueing::param_table::check_all(&crate::cueing::param_table::mpc(), self, c, prefix)?;
        // The QP's grid: its step count is not rounded or capped without a word (a grid of
        // 5 ms over 10 s ran at 50 ms while run.json reported 5 ms).
        let n = self.horizon_s / self.grid_s;
        let whole = (n - n.round()).abs() <= 1e-6 * n.abs().max(1.0);
        let range = MIN_GRID_STEPS as f64 - 1e-9..=MAX_GRID_STEPS as f64 + 1e-9;
        if !(n.is_finite() && whole && range.contains(&n)) {
            return Err(c.error(
                &format!("{prefix}grid_s"),
                format!(
                    "horizon_s / grid_s = {} / {} = {} grid steps; the QP's horizon holds a \
                     whole number of steps, {MIN_GRID_STEPS} … {MAX_GRID_STEPS}",
                    self.horizon_s,
                    self.grid_s,
                    (n * 100.0).round() / 100.0
                ),
            ));
        }
        Ok(())
    }

    /// Control blocks (1 ..= [`Self::steps`]).
    pub fn blocks(&self) -> usize {
        if self.control_blocks.is_finite() {
            (self.control_blocks.round().max(1.0) as usize).min(self.steps())
        } else {
            self.steps()
        }
    }

    /// Grid steps in the horizon ([`MIN_GRID_STEPS`] … [`MAX_GRID_STEPS`]; [`Self::validate`]
    /// refuses a horizon and grid outside that).
    pub fn steps(&self) -> usize {
        let n = (self.horizon_s / self.grid_s).round();
        if n.is_finite() {
            (n as usize).clamp(MIN_GRID_STEPS, MAX_GRID_STEPS)
        } else {
            20
        }
    }
}
