//! The MPC algorithm at run time: four channels (surge/pitch, sway/roll, heave, yaw), each
//! with its prediction model, condensed QP and solver, the platform and vestibular state,
//! and the last plan.
//!
//! Every `1/control_rate_hz` seconds each channel's QP is solved from the present state for
//! the reference over the horizon (causal: the present input held or decaying; preview:
//! the future samples handed over with [`Mpc::set_preview`], faded as the causal one
//! decays). Between solves the plan's control for the elapsed time (held over its grid
//! interval) drives the model at the simulation step, so the pose is the plan's trajectory interpolated at the simulation rate, with
//! continuous position and velocity. A failed solve (infeasible, iteration limit,
//! numerical, non-finite data) is counted and the previous plan is continued, shifted by
//! its age; once it is used up the channel returns to neutral as a critically damped
//! second-order motion at `washout_radps`, within the control bounds. The pose sent on is
//! clamped into the workspace box, which every IK pose in it satisfies.

use super::joint::JointQp;
use super::model::{ChannelKind, ChannelModel, ChannelSpec, DiscreteModel};
use super::params::{MpcParams, YAW_PULL_SHARE};
use super::qp::CondensedQp;
use super::workspace::{BOX_SAFETY, WorkspaceBox};
use crate::cueing::{
    ChannelSignals, CueOutput, CueingAlgorithm, MotionSample, scale_rates, scale_specific_force,
};
use crate::frames::{Pose, STANDARD_GRAVITY_MPS2};
use crate::platform::Rig;
use nalgebra::DVector;

/// Share of the workspace (per-DOF bounds and leg rows) the plans are held to, inside the
/// one the output guard enforces: the applied trajectory (lagged controls, poses between
/// the checked grid steps) runs a little off the plan, and it should not meet the guard.
pub const PLAN_MARGIN: f64 = 0.95;

/// Counters of the solver, for `run.json`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct MpcCounters {
    /// Control steps at which the QPs were solved.
    pub control_steps: u64,
    /// Solves that failed and fell back (previous plan, then washout).
    pub failed_solves: u64,
    /// Control steps on which at least one channel ran on its fallback.
    pub fallback_control_steps: u64,
    /// Constraints added to the active sets, summed over all solves.
    pub solver_iterations: u64,
    /// Control steps solved with the future input handed over (preview mode).
    pub preview_control_steps: u64,
    /// Simulation steps whose pose had to be clamped or scaled into the workspace (the
    /// model's pose between the checked grid steps, or after a fallback).
    pub pose_guard_steps: u64,
}

struct Channel {
    model: ChannelModel,
    sim: DiscreteModel,
    qp: CondensedQp,
    z: DVector<f64>,
    u_applied: DVector<f64>,
    plan: Vec<f64>,
    plan_age_s: f64,
}

impl Channel {
    fn control(&self, grid_s: f64, washout_radps: f64) -> DVector<f64> {
        let nu = self.model.controls();
        let k = (self.plan_age_s / grid_s + 1e-9).floor();
        if k.is_finite() && k >= 0.0 && (k as usize) < self.qp.steps && !self.plan.is_empty() {
            let k = k as usize;
            return DVector::from_column_slice(&self.plan[k * nu..(k + 1) * nu]);
        }
        // Washout to neutral: a = −2λv − λ²p, ω = −λ·angle.
        let l = washout_radps;
        let z = &self.z;
        let mut u = match self.model.kind {
            ChannelKind::Surge | ChannelKind::Sway => {
                let pos = self.model.pose_rows[0].1.dot(z);
                DVector::from_vec(vec![-2.0 * l * z[1] - l * l * pos, -l * z[2], -l * z[3]])
            }
            ChannelKind::Heave => DVector::from_vec(vec![-2.0 * l * z[1] - l * l * z[0]]),
            ChannelKind::Yaw => DVector::from_vec(vec![-l * z[0]]),
        };
        for (v, m) in u.iter_mut().zip(self.model.control_max.iter()) {
            *v = if v.is_finite() { v.clamp(-m, *m) } else { 0.0 };
        }
        u
    }
}

/// Which entries of each channel's reference ([`Mpc::references`]: surge/pitch `[f_x, q]`,
/// sway/roll `[f_y, p]`, heave `[f_z + g]`, yaw `[r]`) are angular rates rather than specific
/// forces.
const REFERENCE_IS_RATE: [&[bool]; 4] = [&[false, true], &[false, true], &[false], &[true]];

/// Channel `c`'s reference fade over `steps` grid steps of `grid_s` (s), stacked as its
/// horizon reference is: `e^(−λ·k·h)` with λ = `reference_decay_radps` for a specific force,
/// `rate_reference_decay_radps` for a rate (see [`Mpc::horizon_reference`]).
fn reference_fade(p: &MpcParams, c: usize, grid_s: f64, steps: usize) -> DVector<f64> {
    let kinds = REFERENCE_IS_RATE[c];
    DVector::from_iterator(
        steps * kinds.len(),
        (0..steps).flat_map(|k| {
            let t = k as f64 * grid_s;
            kinds.iter().map(move |&is_rate| {
                let lambda = if is_rate {
                    p.rate_reference_decay_radps
                } else {
                    p.reference_decay_radps
                };
                (-lambda.max(0.0) * t).exp()
            })
        }),
    )
}

/// The model-predictive cueing algorithm for one rig and one simulation step.
pub struct Mpc {
    params: MpcParams,
    workspace: WorkspaceBox,
    channels: Vec<Channel>,
    joint: JointQp,
    dt_s: f64,
    grid_s: f64,
    steps_per_control: u64,
    step_count: u64,
    counters: MpcCounters,
    preview: Vec<MotionSample>,
    preview_spacing_s: f64,
    reference_now: [DVector<f64>; 4],
    /// Per channel, the fade of each stacked reference entry over the horizon (causal and
    /// preview): `e^(−λ·k·h)` at `k·n_r + j`, λ the force's or the rates' decay.
    reference_fade: [DVector<f64>; 4],
    /// Every solve fails (the fallback test's seam; see [`Mpc::fail_every_solve`]).
    fail_every_solve: bool,
    /// The poses the last successful plan predicts at grid steps 1..N.
    predicted: Vec<[f64; 6]>,
}

/// Why the algorithm could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MpcError {
    /// A parameter is outside what the algorithm can run with.
    #[error("MPC parameter {0}")]
    Parameter(String),
    /// The rig leaves no workspace box around neutral.
    #[error(
        "no workspace around neutral for the MPC: the rig leaves none, or a workspace_share \
         of 0 takes it away"
    )]
    NoWorkspace,
}

impl Mpc {
    /// Design the four channels for `rig` and the simulation step `dt_s` (s).
    pub fn new(params: MpcParams, rig: &Rig, dt_s: f64) -> Result<Mpc, MpcError> {
        let p = &params;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(MpcError::Parameter(format!("step dt_s = {dt_s}")));
        }
        if !(p.grid_s.is_finite() && p.grid_s > 0.0 && p.horizon_s >= 2.0 * p.grid_s) {
            return Err(MpcError::Parameter(format!(
                "grid_s = {} with horizon_s = {}: the horizon must hold at least two grid steps",
                p.grid_s, p.horizon_s
            )));
        }
        if !(p.control_rate_hz.is_finite() && p.control_rate_hz > 0.0) {
            return Err(MpcError::Parameter(format!(
                "control_rate_hz = {}",
                p.control_rate_hz
            )));
        }
        let workspace = WorkspaceBox::new(rig, p.workspace_share.to_array(), p.leg_stroke_share);
        if workspace.half_width.iter().take(5).any(|b| *b <= 0.0) {
            return Err(MpcError::NoWorkspace);
        }
        let b = workspace.half_width;
        let yaw_pull_range_rad = (workspace.single_axis[5] * YAW_PULL_SHARE * BOX_SAFETY).max(1e-6);
        // Leg speed: translational velocities and total angular rates.
        let w_max = p.tilt_rate_limit_radps + p.rate_limit_radps;
        let rates = [
            p.velocity_limit_mps,
            p.velocity_limit_mps,
            p.velocity_limit_mps,
            w_max,
            w_max,
            p.rate_limit_radps,
        ];
        let k = workspace.rate_scale(rates, rig.leg_max_speed_mps.unwrap_or(f64::INFINITY), 0.8);
        let head_z_m = rig.pilot_head_m.z;
        let base = ChannelSpec {
            q_force: p.q_force,
            q_rate: p.q_rate,
            w_position: p.w_position,
            w_velocity: p.w_velocity,
            w_tilt: p.w_tilt,
            w_angle: p.w_angle,
            r_accel: p.r_accel,
            r_rate: p.r_rate,
            r_jerk: p.r_jerk,
            r_angular_accel: p.r_angular_accel,
            position_max_m: 0.0,
            angle_max_rad: 0.0,
            velocity_max_mps: p.velocity_limit_mps * k,
            accel_max_mps2: p.accel_limit_mps2,
            tilt_rate_max_radps: p.tilt_rate_limit_radps.min(p.tilt_rate_limit_radps * k),
            rate_max_radps: p.rate_limit_radps * k,
            head_z_m,
        };
        let specs = [
            (
                ChannelKind::Surge,
                ChannelSpec {
                    position_max_m: PLAN_MARGIN * b[0],
                    angle_max_rad: PLAN_MARGIN * b[4],
                    ..base
                },
                p.canal_pitch,
            ),
            (
                ChannelKind::Sway,
                ChannelSpec {
                    position_max_m: PLAN_MARGIN * b[1],
                    angle_max_rad: PLAN_MARGIN * b[3],
                    ..base
                },
                p.canal_roll,
            ),
            (
                ChannelKind::Heave,
                ChannelSpec {
                    position_max_m: PLAN_MARGIN * b[2],
                    q_force: p.q_force_z,
                    ..base
                },
                p.canal_pitch,
            ),
            (
                ChannelKind::Yaw,
                ChannelSpec {
                    angle_max_rad: PLAN_MARGIN * b[5],
                    // The pull back per share of the range, as for roll, with yaw's range
                    // taken at `YAW_PULL_SHARE` of its single-axis range: it is a fraction
                    // of roll's, so the same `w_angle` would let yaw sit at its bound, and a
                    // pull scaled to a wider share would bring it home over minutes.
                    w_angle: p.w_angle * (b[3] / yaw_pull_range_rad).powi(2),
                    ..base
                },
                p.canal_yaw,
            ),
        ];
        let steps = p.steps();
        let grid_s = p.horizon_s / steps as f64;
        let max_iter = if p.solver_max_iter.is_finite() {
            p.solver_max_iter.clamp(1.0, 10_000.0) as u32
        } else {
            50
        };
        let channels = specs
            .iter()
            .map(|(kind, spec, canal)| {
                let model = ChannelModel::new(*kind, spec, &p.otolith, canal);
                let grid = model.discretise(grid_s);
                let sim = model.discretise(dt_s);
                let qp = CondensedQp::new(&model, &grid, grid_s, steps, p.blocks());
                let (nz, nu) = (model.states(), model.controls());
                Channel {
                    model,
                    sim,
                    qp,
                    z: DVector::zeros(nz),
                    u_applied: DVector::zeros(nu),
                    plan: Vec::new(),
                    plan_age_s: 0.0,
                }
            })
            .collect::<Vec<Channel>>();
        let joint = JointQp::new(
            &channels.iter().map(|c| &c.qp).collect::<Vec<_>>(),
            workspace.legs.shrunk(PLAN_MARGIN),
            max_iter,
        );
        let control_period_s = 1.0 / p.control_rate_hz;
        let steps_per_control = (control_period_s / dt_s).round().max(1.0) as u64;
        let reference_fade = std::array::from_fn(|c| reference_fade(p, c, grid_s, steps));
        Ok(Mpc {
            params,
            workspace,
            channels,
            joint,
            dt_s,
            grid_s,
            steps_per_control,
            step_count: 0,
            counters: MpcCounters::default(),
            preview: Vec::new(),
            preview_spacing_s: dt_s,
            reference_now: std::array::from_fn(|c| DVector::zeros(REFERENCE_IS_RATE[c].len())),
            reference_fade,
            fail_every_solve: false,
            predicted: Vec::new(),
        })
    }

    /// From now on every solve fails as an infeasible one would, so that the fallback
    /// (previous plan, then washout to neutral) can be tested on a moved platform.
    pub fn fail_every_solve(&mut self, fail: bool) {
        self.fail_every_solve = fail;
    }

    /// The poses (x, y, z, roll, pitch, yaw; relative to neutral) that the last successful
    /// plan predicts at the grid steps 1..N, on the prediction model.
    pub fn predicted_poses(&self) -> &[[f64; 6]] {
        &self.predicted
    }

    /// The workspace box the plans stay in.
    pub fn workspace(&self) -> &WorkspaceBox {
        &self.workspace
    }

    /// Solver counters since the last reset.
    pub fn counters(&self) -> MpcCounters {
        self.counters
    }

    /// The parameters.
    pub fn params(&self) -> &MpcParams {
        &self.params
    }

    /// Preview mode: hand over the future input, `future[i]` being the sample
    /// `(i + 1)·spacing_s` after the one the next [`CueingAlgorithm::step`] receives. Used
    /// only when `preview = true`; a short or empty buffer holds its last sample.
    pub fn set_preview(&mut self, future: &[MotionSample], spacing_s: f64) {
        self.preview.clear();
        self.preview.extend_from_slice(future);
        self.preview_spacing_s = if spacing_s.is_finite() && spacing_s > 0.0 {
            spacing_s
        } else {
            self.dt_s
        };
    }

    /// How far ahead the preview needs the future input (s): the horizon.
    pub fn preview_horizon_s(&self) -> f64 {
        self.params.horizon_s
    }

    fn references(&self, input: &MotionSample) -> [DVector<f64>; 4] {
        let p = &self.params;
        let f = scale_specific_force(
            &input.specific_force_mps2,
            p.scale,
            p.specific_force_limit_mps2,
        );
        let w = scale_rates(
            &input.rates_radps,
            p.rotational_scale,
            p.angular_rate_limit_radps,
        );
        [
            DVector::from_vec(vec![f.x, w.y]),
            DVector::from_vec(vec![f.y, w.x]),
            DVector::from_vec(vec![f.z + STANDARD_GRAVITY_MPS2]),
            DVector::from_vec(vec![w.z]),
        ]
    }

    /// The stacked reference over the horizon for channel `c`: `r(t + τ)·e^(−λτ)`, where
    /// `r(t + τ)` is the present value (causal) or the previewed one (preview), and `λ` the
    /// reference decay of its kind (force or rate). For the causal reference the fade is the
    /// prediction itself. A previewed reference is faded too, so its far end counts less,
    /// the held last entry that the terminal cost assumes for ever included. Unfaded, preview
    /// scored worse than causal on three of the four built-in scenarios, with larger
    /// perceived-rate errors; faded, better on all four (README, "Preview"). Both decays at 0
    /// give the previewed reference as it is.
    fn horizon_reference(&self, c: usize, now: &DVector<f64>) -> DVector<f64> {
        let n = self.qp_steps();
        let nr = now.len();
        let mut r = DVector::zeros(n * nr);
        let use_preview = self.params.preview && !self.preview.is_empty();
        for k in 0..n {
            let t = k as f64 * self.grid_s;
            let fade = self.reference_fade[c].rows(k * nr, nr);
            let value = if use_preview && k > 0 {
                let i = ((t / self.preview_spacing_s).round() as usize)
                    .saturating_sub(1)
                    .min(self.preview.len() - 1);
                self.references(&self.preview[i])[c].component_mul(&fade)
            } else {
                now.component_mul(&fade)
            };
            r.rows_mut(k * nr, nr).copy_from(&value);
        }
        r
    }

    fn qp_steps(&self) -> usize {
        self.channels[0].qp.steps
    }

    fn solve_all(&mut self) {
        self.counters.control_steps += 1;
        if self.params.preview && !self.preview.is_empty() {
            self.counters.preview_control_steps += 1;
        }
        let references: Vec<DVector<f64>> = (0..self.channels.len())
            .map(|c| self.horizon_reference(c, &self.reference_now[c]))
            .collect();
        let (q, b): (Vec<_>, Vec<_>) = self
            .channels
            .iter()
            .zip(&references)
            .map(|(ch, r)| {
                (
                    ch.qp.linear_cost(&ch.z, r, &ch.u_applied),
                    ch.qp.bounds(&ch.z, r),
                )
            })
            .unzip();
        let solved = if self.fail_every_solve {
            Err(super::solver::SolveFailure::NotSolved)
        } else {
            let qps: Vec<&CondensedQp> = self.channels.iter().map(|c| &c.qp).collect();
            let z0: Vec<&DVector<f64>> = self.channels.iter().map(|c| &c.z).collect();
            self.joint.solve(&qps, &q, &b, &z0, &references)
        };
        self.counters.solver_iterations += u64::from(self.joint.last_iterations());
        match solved {
            Ok(values) => {
                // The poses the plan predicts at the grid steps (what the QP constrained).
                let n = self.qp_steps();
                self.predicted.clear();
                self.predicted.resize(n, [0.0; 6]);
                for ((ch, v), r) in self.channels.iter().zip(&values).zip(&references) {
                    let v = DVector::from_column_slice(v);
                    for map in &ch.qp.pose_maps {
                        let pose = &map.u * &v + &map.z * &ch.z + &map.r * r;
                        for (k, p) in self.predicted.iter_mut().enumerate() {
                            p[map.index] = pose[k];
                        }
                    }
                }
                for (ch, v) in self.channels.iter_mut().zip(values) {
                    ch.plan = ch.qp.expand(&v);
                    ch.plan_age_s = 0.0;
                }
            }
            Err(_) => {
                self.counters.failed_solves += 1;
                self.counters.fallback_control_steps += 1;
            }
        }
    }

    /// The pose the channels' models hold (before the guard).
    fn model_pose(&self) -> [f64; 6] {
        let mut pose = [0.0; 6];
        for ch in &self.channels {
            for (index, row) in &ch.model.pose_rows {
                pose[*index] = row.dot(&ch.z);
            }
        }
        pose
    }

    /// The output, and whether the guard had to move the model's pose into the workspace.
    fn output(&self) -> (CueOutput, bool) {
        let model = Pose::from_array(self.model_pose());
        let clamped = self.workspace.clamp(&model).to_array();
        let (scaled, _) = self.workspace.legs.scale_into(&clamped);
        let pose = Pose::from_array(scaled);
        let guarded = pose != model;
        let (s, l) = (&self.channels[0], &self.channels[1]);
        let (h, y) = (&self.channels[2], &self.channels[3]);
        let out = CueOutput {
            pose,
            channels: ChannelSignals {
                hp_accel_mps2: [s.u_applied[0], l.u_applied[0], h.u_applied[0]],
                tilt_rad: [l.z[2], s.z[2]],
                tilt_rate_radps: [l.u_applied[1], s.u_applied[1]],
                hp_rate_radps: [l.u_applied[2], s.u_applied[2], y.u_applied[0]],
            },
            pose_trig: None,
        };
        (out, guarded)
    }
}

impl CueingAlgorithm for Mpc {
    fn reset(&mut self, input: &MotionSample) -> CueOutput {
        let refs = self.references(input);
        let g = STANDARD_GRAVITY_MPS2;
        let p = self.params;
        for (c, ch) in self.channels.iter_mut().enumerate() {
            ch.z.fill(0.0);
            ch.u_applied.fill(0.0);
            ch.plan.clear();
            ch.plan_age_s = 0.0;
            let r = &refs[c];
            match ch.model.kind {
                ChannelKind::Surge | ChannelKind::Sway => {
                    // Static optimum of q_f (K(r − σgθ))² + w_t θ² within the angle bound.
                    let sigma = if ch.model.kind == ChannelKind::Surge {
                        1.0
                    } else {
                        -1.0
                    };
                    let kq = p.q_force * p.otolith.gain * p.otolith.gain;
                    let theta = kq * sigma * g * r[0] / (kq * g * g + p.w_tilt.max(1e-12));
                    let bound = ch.model.state_bounds[2].bound;
                    let theta = if theta.is_finite() {
                        theta.clamp(-bound, bound)
                    } else {
                        0.0
                    };
                    ch.z[2] = theta;
                    // Pose translation at neutral: x_h = −lever·θ.
                    let lever = ch.model.pose_rows[0].1[2];
                    ch.z[0] = -lever * theta;
                    ch.model
                        .rest_vestibular(&mut ch.z, &[r[0] - sigma * g * theta, r[1]]);
                }
                ChannelKind::Heave | ChannelKind::Yaw => {
                    ch.model.rest_vestibular(&mut ch.z, &[r[0]]);
                }
            }
        }
        self.reference_now = refs;
        self.step_count = 0;
        self.counters = MpcCounters::default();
        self.output().0
    }

    fn step(&mut self, input: &MotionSample) -> CueOutput {
        self.reference_now = self.references(input);
        if self.step_count.is_multiple_of(self.steps_per_control) {
            self.solve_all();
        }
        self.step_count += 1;
        let (grid_s, washout, dt) = (self.grid_s, self.params.washout_radps, self.dt_s);
        // First-order lag on the applied control, `τ u̇ = u_plan − u` (exact for the step):
        // the plan's controls are piecewise constant and change at every re-plan, and a jump
        // of a rate control is a jump of the pose's velocity, felt as a spike.
        let tau = self.params.control_smoothing_s;
        let follow = if tau.is_finite() && tau > 0.0 {
            1.0 - (-dt / tau).exp()
        } else {
            1.0
        };
        for (c, ch) in self.channels.iter_mut().enumerate() {
            let target = ch.control(grid_s, washout);
            let u = &ch.u_applied + (target - &ch.u_applied) * follow;
            ch.z = ch.sim.step(&ch.z, &u, &self.reference_now[c]);
            if !ch.z.iter().all(|v| v.is_finite()) {
                // Cannot happen with finite, clipped references; never let it reach the pose.
                ch.z.fill(0.0);
                ch.plan.clear();
            }
            ch.u_applied = u;
            ch.plan_age_s += dt;
        }
        let (out, guarded) = self.output();
        if guarded {
            self.counters.pose_guard_steps += 1;
        }
        out
    }

    fn diagnostics(&self) -> Option<serde_json::Value> {
        let mut v = serde_json::to_value(self.counters).ok()?;
        let c = &self.counters;
        let mode = match (self.params.preview, c.preview_control_steps) {
            (false, _) => "causal".to_string(),
            (true, 0) => "causal (preview asked for, but the source's future is not known)".into(),
            (true, n) => format!(
                "preview (the future was known at {n} of {} control steps)",
                c.control_steps
            ),
        };
        if let serde_json::Value::Object(map) = &mut v {
            map.insert("mode".into(), mode.into());
            let solves = c.control_steps.max(1);
            map.insert(
                "mean_active_set_changes".into(),
                (c.solver_iterations as f64 / solves as f64).into(),
            );
        }
        Some(v)
    }

    fn set_preview(&mut self, future: &[MotionSample], spacing_s: f64) {
        Mpc::set_preview(self, future, spacing_s);
    }

    fn preview_horizon_s(&self) -> Option<f64> {
        self.params.preview.then_some(self.params.horizon_s)
    }

    fn plans_workspace(&self) -> bool {
        true
    }

    fn parameters(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self.params).unwrap_or(serde_json::Value::Null);
        if let serde_json::Value::Object(map) = &mut v {
            map.insert(
                "workspace_box".into(),
                serde_json::to_value(self.workspace.half_width).unwrap_or_default(),
            );
            map.insert("grid_steps".into(), self.qp_steps().into());
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The causal reference decays the specific force at `reference_decay_radps` and the
    /// body rates at `rate_reference_decay_radps`, on every channel.
    #[test]
    fn forces_and_rates_decay_at_their_own_rates() {
        let params = MpcParams {
            reference_decay_radps: 0.2,
            rate_reference_decay_radps: 1.5,
            ..MpcParams::default()
        };
        let mpc = Mpc::new(params, &Rig::load("default").unwrap(), 0.001).unwrap();
        let h = mpc.grid_s;
        for (c, rates) in [(0, [false, true]), (1, [false, true])] {
            let r = mpc.horizon_reference(c, &DVector::from_vec(vec![2.0, 0.5]));
            for k in 0..mpc.qp_steps() {
                let t = k as f64 * h;
                for (j, now) in [2.0, 0.5].into_iter().enumerate() {
                    let lambda = if rates[j] { 1.5 } else { 0.2 };
                    let want = now * (-lambda * t).exp();
                    assert!(
                        (r[2 * k + j] - want).abs() < 1e-12,
                        "channel {c} k {k} j {j}"
                    );
                }
            }
        }
        let heave = mpc.horizon_reference(2, &DVector::from_vec(vec![1.0]));
        let yaw = mpc.horizon_reference(3, &DVector::from_vec(vec![1.0]));
        let t = (mpc.qp_steps() - 1) as f64 * h;
        assert!((heave[mpc.qp_steps() - 1] - (-0.2 * t).exp()).abs() < 1e-12);
        assert!((yaw[mpc.qp_steps() - 1] - (-1.5 * t).exp()).abs() < 1e-12);
    }

    /// A previewed reference is faded as the causal one decays, each kind at its own rate,
    /// past the first entry (the present); with both decays at 0 it is handed over as it is.
    #[test]
    fn a_previewed_reference_is_faded_as_the_causal_one_decays() {
        use nalgebra::Vector3;
        let future = MotionSample {
            specific_force_mps2: Vector3::new(0.8, -0.4, -9.3),
            rates_radps: Vector3::new(0.05, -0.03, 0.02),
        };
        let now = [
            DVector::from_vec(vec![0.1, 0.01]),
            DVector::from_vec(vec![-0.2, 0.02]),
            DVector::from_vec(vec![0.3]),
            DVector::from_vec(vec![0.04]),
        ];
        for (force_decay, rate_decay) in [(0.2, 1.5), (0.0, 0.0)] {
            let params = MpcParams {
                preview: true,
                reference_decay_radps: force_decay,
                rate_reference_decay_radps: rate_decay,
                ..MpcParams::default()
            };
            let dt = 0.001;
            let mut mpc = Mpc::new(params, &Rig::load("default").unwrap(), dt).unwrap();
            mpc.set_preview(&vec![future; 3000], dt);
            let previewed = mpc.references(&future);
            for c in 0..4 {
                let r = mpc.horizon_reference(c, &now[c]);
                let kinds = REFERENCE_IS_RATE[c];
                for k in 0..mpc.qp_steps() {
                    let t = k as f64 * mpc.grid_s;
                    for (j, &is_rate) in kinds.iter().enumerate() {
                        let got = r[k * kinds.len() + j];
                        let want = if k == 0 {
                            now[c][j]
                        } else {
                            let lambda = if is_rate { rate_decay } else { force_decay };
                            previewed[c][j] * (-lambda * t).exp()
                        };
                        assert!(
                            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                            "decays {force_decay}/{rate_decay}, channel {c} k {k} j {j}: {got}"
                        );
                        if force_decay == 0.0 && k > 0 {
                            assert_eq!(got, previewed[c][j], "unfaded at k {k}");
                        }
                    }
                }
            }
        }
    }
}
