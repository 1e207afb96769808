//! The workspace planner: a look-ahead brake in front of the [`super::WorkspaceLimiter`] that
//! keeps every algorithm's pose inside the rig with a bounded felt jerk.
//!
//! The limiter's soft saturation is static: the pose is a function of the command, so the
//! felt jerk where it brakes a fast command is `σ‴·ρ̇³·|c|` and no choice of its band bounds
//! it (README, "The platform"). The planner brakes ahead of time instead. It plans an
//! **offset** `d` (per DOF: position, velocity and acceleration, m or rad) that is taken off
//! the command, `q = c − d`, as a receding-horizon QP solved at [`CONTROL_RATE_HZ`]:
//!
//! - model: each DOF of `d` a triple integrator, `d⃛ = u`, on a grid of [`GRID_S`],
//!   [`GRID_STEPS`] intervals (0.6 s); the jerk is held over each of the move blocks
//!   [`BLOCKS`] (1, 1, 1, 2, 2, 3 and 5 intervals: 7 values per DOF, 42 in all);
//! - prediction of the command (causal): its velocity decays critically damped from the
//!   present velocity and acceleration, `ċ(τ) = (ċ + (c̈ + λċ)·τ)·e^(−λτ)`, so
//!   `c(τ) = c + ċ·φ(τ) + (c̈ + λċ)·ψ(τ)` with `φ = (1 − e^(−λτ))/λ` and
//!   `ψ = (1 − (1 + λτ)·e^(−λτ))/λ²` (λ = [`PREDICTION_DECAY_RADPS`]; `ċ` and `c̈` by
//!   differences over the last control steps, `c̈` the min-mod of the last two, so that a
//!   velocity that jumps once, as a rate limiter's output does, is not read as an
//!   acceleration): a command speeding outward is expected to go on for a while and then
//!   stop, `2ċ/λ + c̈/λ²` further on;
//! - cost: `Σₖ Δ·Σⱼ wⱼ·(q_d·d²ⱼ,ₖ + q_a·d̈²ⱼ,ₖ + r·u²ⱼ,ₖ)` with `q_d = 1`, `q_a = 2/ω⁴`,
//!   `r = 1/ω⁶`, `ω` = [`BANDWIDTH_RADPS`] (the offset returns to zero at about that
//!   bandwidth once the command is inside again), rotations weighted by `wⱼ = ℓ²` with
//!   `ℓ` = 1 m and roll and pitch also by the tilt they put into the felt force, `g²·q_a` on
//!   `d²` — the offset's acceleration and tilt are what the pilot feels of it;
//! - constraints, at the grid steps [`CHECKED_STEPS`] (the blocks' ends), on the predicted
//!   pose `c(τ) − d(τ)`:
//!   the six linearised leg lengths of [`LegPolytope`], the per-DOF single-axis bounds of
//!   [`WorkspaceBox`] (its shares all 1, legs at [`STROKE_SHARE`] of the stroke, about
//!   where the limiter's knee begins) and, where the rig has a leg speed limit, each leg's
//!   linearised speed `|J·(ċ(τ) − ḋ(τ))|` below [`SPEED_SHARE`] of it.
//!
//! The linear term of the cost is the offset's free response only: with the offset at rest
//! at zero the unconstrained optimum is zero, so a command whose prediction stays inside is
//! let through bit for bit. The planner therefore solves only while **engaged**: from the
//! first control step where the prediction with no offset breaks a constraint until the
//! offset has come back to rest at zero (within [`REST_M`]: a step of that size at 1 kHz is
//! 10⁻³ m/s² of felt force) with the prediction inside again. Between control steps the
//! first interval's jerk drives the offset at the simulation step (exactly integrated), so
//! the pose's acceleration is continuous: the felt force has no steps, only jerk.
//!
//! Every QP is feasible: the jerk is unbounded, so the position rows alone can always be met,
//! and the leg-speed rows share one slack `s ≥ 0` (`|J·(ċ − ḋ)| ≤ S + s`, cost
//! [`SPEED_SLACK_WEIGHT`]`·s²`), since at the first grid step the offset's position and
//! velocity both follow from the one jerk (`ḋ = 3d/Δ` from rest): engaging onto a prediction
//! already a centimetre outside would otherwise need a leg faster than the limit, and the QP
//! would have no solution. A failed solve is then a numerical failure or the active-set limit: the
//! previous plan continues, shifted by its age, and when it runs out the offset is brought to
//! rest at zero by a critically damped law (the limiter behind keeps the pose inside). A
//! prediction beyond [`PLAN_REACH`] at the first checked step is not solved for but takes
//! the same fallback, and at a simulation step beyond [`MAX_STEP_S`] the planner stands
//! aside (no counter moves then). Failed and skipped solves are counted
//! ([`PlannerCounters`]). The planner never sees a non-finite command: it lets it
//! through to the limiter (which holds its last target) and keeps its own state. A finite
//! command is planned for clamped to [`COMMAND_REACH`] times each DOF's bound (beyond that
//! every command is equally far outside, and 1e300 would overflow the prediction); should the
//! offset still become non-finite, it is dropped (the limiter behind catches the pose up
//! within its acceleration bound) and counted as a failed solve.

use crate::cueing::mpc::solver::QpSolver;
use crate::cueing::mpc::workspace::{LegPolytope, WorkspaceBox};
use crate::frames::Pose;
use crate::platform::Rig;
use nalgebra::{DMatrix, DVector};

/// Rate of the planner's solves (Hz).
pub const CONTROL_RATE_HZ: f64 = 100.0;
/// The prediction grid's interval (s).
pub const GRID_S: f64 = 0.04;
/// Intervals of the horizon (so 0.6 s).
pub const GRID_STEPS: usize = 15;
/// Boundaries of the move blocks (grid intervals): block `b` holds one jerk over intervals
/// `BLOCKS[b] .. BLOCKS[b + 1]`.
pub const BLOCKS: [usize; 8] = [0, 1, 2, 3, 5, 7, 10, 15];
/// Move blocks per DOF.
const NB: usize = BLOCKS.len() - 1;
/// Grid steps (1-based) at which the constraints are imposed: the blocks' ends.
pub const CHECKED_STEPS: [usize; 7] = [1, 2, 3, 5, 7, 10, 15];
/// Decay of the command's predicted velocity (rad/s).
pub const PREDICTION_DECAY_RADPS: f64 = 2.0;
/// Bandwidth of the offset's return to zero (rad/s), which sets the weights.
pub const BANDWIDTH_RADPS: f64 = 6.0;
/// Share of each leg's half stroke (about mid-stroke, less the margin) the plan may use.
pub const STROKE_SHARE: f64 = 0.8;
/// Share of the rig's leg speed limit the plan may use.
pub const SPEED_SHARE: f64 = 0.75;
/// An offset within this (m or rad; its velocity within this per 1 ms, its acceleration
/// within this per 1 ms²) counts as at rest at zero.
pub const REST_M: f64 = 1e-9;
/// Weight of the leg-speed rows' slack ((m/s)⁻²): large, so that the slack is used only where
/// the rows cannot all be met.
pub const SPEED_SLACK_WEIGHT: f64 = 1e6;
/// A command is planned for clamped to this many times each DOF's bound.
pub const COMMAND_REACH: f64 = 1000.0;
/// How far (m of leg length, m or rad of a DOF) the offset's free response may leave the
/// prediction outside a position row at the first checked step for the planner to solve: a
/// command further out (an adversarial jump, or engaging onto a command far outside) cannot
/// be braked ahead of time, and its QP is so ill-conditioned that the solver spent about
/// 3 ms on each to declare it infeasible. Such a control step is skipped and takes the
/// fallback of a failed solve (the previous plan, then the return to rest); the limiter
/// behind holds the pose.
pub const PLAN_REACH: f64 = 0.1;
/// Longest simulation step (s) the planner acts at: two per grid interval. Its plan's jerk is
/// held for a whole simulation step, so at a coarser step the first interval's jerk acts
/// longer than planned; at 10 Hz the offset then overshot each re-plan and rang at 7 cm for
/// the 90 s of the property test's quiet flight. Coarser, the planner stands aside and the
/// limiter alone holds the pose.
pub const MAX_STEP_S: f64 = GRID_S / 2.0;
/// Active-set changes allowed per solve.
pub const MAX_ACTIVE_SET_CHANGES: u32 = 400;
const GRAVITY_MPS2: f64 = 9.80665;
/// Lever (m) that weighs a rotation's offset against a translation's.
const ROTATION_LEVER_M: f64 = 1.0;

/// What the planner did over a flight.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct PlannerCounters {
    /// Simulation steps while engaged (the offset planned; it is non-zero where a constraint
    /// acted).
    pub engaged_steps: u64,
    /// QPs solved.
    pub solves: u64,
    /// Control steps not solved because the prediction was beyond [`PLAN_REACH`].
    pub skipped_solves: u64,
    /// Active-set changes over all solves (their mean is the solver's work per solve).
    pub active_set_changes: u64,
    /// Solves that failed (the previous plan or the return to rest took over).
    pub failed_solves: u64,
    /// Simulation steps driven by a previous plan or the return to rest.
    pub fallback_steps: u64,
}

/// The condensed matrices of one DOF's offset over the horizon: row `k` (grid step `k + 1`)
/// of position, velocity and acceleration as `F·s₀ + G·U` with `s₀ = (d, ḋ, d̈)` and `U` the
/// block jerks.
struct Condensed {
    f_pos: Vec<[f64; 3]>,
    f_vel: Vec<[f64; 3]>,
    g_pos: DMatrix<f64>,
    g_vel: DMatrix<f64>,
    g_acc: DMatrix<f64>,
}

impl Condensed {
    fn new() -> Self {
        let (n, h) = (GRID_STEPS, GRID_S);
        let mut c = Condensed {
            f_pos: Vec::with_capacity(n),
            f_vel: Vec::with_capacity(n),
            g_pos: DMatrix::zeros(n, NB),
            g_vel: DMatrix::zeros(n, NB),
            g_acc: DMatrix::zeros(n, NB),
        };
        for k in 0..n {
            let t = (k + 1) as f64 * h;
            c.f_pos.push([1.0, t, 0.5 * t * t]);
            c.f_vel.push([0.0, 1.0, t]);
            for i in 0..=k {
                // Jerk held over interval i, then coasting for `s` to grid step k + 1.
                let s = (k - i) as f64 * h;
                let b = block_of(i);
                c.g_pos[(k, b)] += h * h * h / 6.0 + 0.5 * h * h * s + 0.5 * h * s * s;
                c.g_vel[(k, b)] += 0.5 * h * h + h * s;
                c.g_acc[(k, b)] += h;
            }
        }
        c
    }
}

/// The planner of one lane.
pub struct WorkspacePlanner {
    legs: LegPolytope,
    /// `|∂L_i/∂q_j|` of `legs`.
    jacobian_abs: [[f64; 6]; 6],
    /// How far the command's prediction can reach over the checked steps (see
    /// [`PredictionReach`]).
    reach: PredictionReach,
    half_width: [f64; 6],
    /// Leg speed the plan may use (m/s; infinite where the rig has no limit).
    speed_limit_mps: f64,
    condensed: Condensed,
    /// `P`'s factor and the constraint rows, fixed.
    solver: QpSolver,
    /// Per DOF the weights of `q_d`, `q_a` in the linear term (2Δ·wⱼ·…).
    linear_weights: [[f64; 2]; 6],
    dt_s: f64,
    /// The simulation step is longer than [`MAX_STEP_S`]: the command passes unchanged.
    stands_aside: bool,
    steps_per_control: u32,
    step_in_control: u32,
    /// The offset per DOF: (d, ḋ, d̈).
    offset: [[f64; 3]; 6],
    /// The jerk applied now, per DOF.
    jerk: [f64; 6],
    /// The last plan (jerk per DOF and grid interval) and the simulation steps since it.
    plan: Option<(Vec<f64>, u32)>,
    engaged: bool,
    /// The command at the last control step, for its velocity.
    command_at_control: [f64; 6],
    command_velocity: [f64; 6],
    command_accel: [f64; 6],
    /// The last control step's acceleration by differences, before the min-mod.
    command_accel_raw: [f64; 6],
    /// Control steps since the reset whose commands the estimates have (0, 1, 2 and more).
    estimates: u8,
    /// Counters for `run.json`.
    pub counters: PlannerCounters,
    b: DVector<f64>,
    q: DVector<f64>,
}

fn rotation_weight(j: usize) -> f64 {
    if j < 3 {
        1.0
    } else {
        ROTATION_LEVER_M * ROTATION_LEVER_M
    }
}

impl WorkspacePlanner {
    /// The planner for `rig` at the simulation step `dt_s` (s), at rest with no offset.
    pub fn new(rig: &Rig, dt_s: f64) -> WorkspacePlanner {
        let workspace = WorkspaceBox::new(rig, [1.0; 6], STROKE_SHARE);
        let speed_limit_mps = rig
            .leg_max_speed_mps
            .filter(|v| v.is_finite() && *v > 0.0)
            .map_or(f64::INFINITY, |v| SPEED_SHARE * v);
        let condensed = Condensed::new();
        let n = NB;
        let (q_d, q_a, r) = (
            1.0,
            2.0 / BANDWIDTH_RADPS.powi(4),
            1.0 / BANDWIDTH_RADPS.powi(6),
        );
        // The variables: per DOF its block jerks, then the leg-speed rows' slack.
        let mut p = DMatrix::zeros(6 * n + 1, 6 * n + 1);
        p[(6 * n, 6 * n)] = 2.0 * SPEED_SLACK_WEIGHT;
        let mut linear_weights = [[0.0; 2]; 6];
        for (j, weights) in linear_weights.iter_mut().enumerate() {
            let w = rotation_weight(j);
            let tilt = if j == 3 || j == 4 {
                GRAVITY_MPS2 * GRAVITY_MPS2 * q_a
            } else {
                0.0
            };
            let wd = 2.0 * GRID_S * (w * q_d + tilt);
            let wa = 2.0 * GRID_S * w * q_a;
            let block = condensed.g_pos.transpose() * &condensed.g_pos * wd
                + condensed.g_acc.transpose() * &condensed.g_acc * wa
                + DMatrix::from_diagonal(&DVector::from_fn(n, |b, _| {
                    (BLOCKS[b + 1] - BLOCKS[b]) as f64
                })) * (2.0 * GRID_S * w * r);
            p.view_mut((j * n, j * n), (n, n)).copy_from(&block);
            *weights = [wd, wa];
        }
        let a = constraint_rows(&condensed, &workspace.legs, speed_limit_mps.is_finite());
        let rows = a.nrows();
        let steps_per_control = ((1.0 / (CONTROL_RATE_HZ * dt_s)).round() as u32).max(1);
        WorkspacePlanner {
            jacobian_abs: workspace.legs.jacobian.map(|row| row.map(f64::abs)),
            reach: PredictionReach::new(),
            legs: workspace.legs,
            half_width: workspace.half_width,
            speed_limit_mps,
            condensed,
            solver: QpSolver::new(&p, &a, MAX_ACTIVE_SET_CHANGES),
            linear_weights,
            dt_s,
            stands_aside: dt_s > MAX_STEP_S,
            steps_per_control,
            step_in_control: 0,
            offset: [[0.0; 3]; 6],
            jerk: [0.0; 6],
            plan: None,
            engaged: false,
            command_at_control: [0.0; 6],
            command_velocity: [0.0; 6],
            command_accel: [0.0; 6],
            command_accel_raw: [0.0; 6],
            estimates: 0,
            counters: PlannerCounters::default(),
            b: DVector::zeros(rows),
            q: DVector::zeros(6 * NB + 1),
        }
    }

    /// At rest at `command` with no offset (the start of a flight). The command's velocity and
    /// acceleration are estimated anew: the first control step takes the command as it is,
    /// the second its velocity, the third on its acceleration too, so that a reset onto a
    /// moving command reads no jump.
    pub fn reset(&mut self, command: &Pose) {
        self.estimates = 0;
        self.offset = [[0.0; 3]; 6];
        self.jerk = [0.0; 6];
        self.plan = None;
        self.engaged = false;
        self.step_in_control = 0;
        let c = command.to_array();
        self.command_at_control = if c.iter().all(|v| v.is_finite()) {
            c
        } else {
            [0.0; 6]
        };
        self.command_velocity = [0.0; 6];
        self.command_accel = [0.0; 6];
        self.command_accel_raw = [0.0; 6];
    }

    /// Whether the simulation step is longer than [`MAX_STEP_S`], so that every command
    /// passes unchanged and nothing brakes it ahead of the workspace's boundary.
    pub fn stands_aside(&self) -> bool {
        self.stands_aside
    }

    /// Whether an offset is being planned.
    pub fn engaged(&self) -> bool {
        self.engaged
    }

    /// The pose for `command` this step: the command less the planned offset.
    pub fn apply(&mut self, command: &Pose) -> Pose {
        let raw = command.to_array();
        if self.stands_aside || !raw.iter().all(|v| v.is_finite()) {
            return *command;
        }
        let c: [f64; 6] = std::array::from_fn(|j| {
            let reach = COMMAND_REACH * self.half_width[j];
            raw[j].clamp(-reach, reach)
        });
        if self.step_in_control == 0 {
            self.control_step(&c);
        }
        self.step_in_control = (self.step_in_control + 1) % self.steps_per_control;
        if !self.engaged {
            return *command;
        }
        self.integrate();
        if !self.offset.iter().flatten().all(|v| v.is_finite()) {
            self.counters.failed_solves += 1;
            self.reset(&Pose::from_array(c));
            return *command;
        }
        self.counters.engaged_steps += 1;
        Pose::from_array(std::array::from_fn(|j| c[j] - self.offset[j][0]))
    }

    /// Advance the offset one simulation step under the held jerk.
    fn integrate(&mut self) {
        let dt = self.dt_s;
        for (s, u) in self.offset.iter_mut().zip(self.jerk) {
            s[0] += dt * (s[1] + dt * (0.5 * s[2] + dt * u / 6.0));
            s[1] += dt * (s[2] + 0.5 * dt * u);
            s[2] += dt * u;
        }
    }

    fn control_step(&mut self, c: &[f64; 6]) {
        let period = f64::from(self.steps_per_control) * self.dt_s;
        if self.estimates >= 1 {
            let v: [f64; 6] = std::array::from_fn(|j| (c[j] - self.command_at_control[j]) / period);
            if self.estimates >= 2 {
                let raw: [f64; 6] =
                    std::array::from_fn(|j| (v[j] - self.command_velocity[j]) / period);
                self.command_accel =
                    std::array::from_fn(|j| min_mod(raw[j], self.command_accel_raw[j]));
                self.command_accel_raw = raw;
            }
            self.command_velocity = v;
        }
        self.estimates = (self.estimates + 1).min(2);
        self.command_at_control = *c;
        if !self.engaged {
            if self.prediction_inside(c) {
                return;
            }
            self.engaged = true;
            self.offset = [[0.0; 3]; 6];
        } else if self.at_rest() && self.prediction_inside(c) {
            self.engaged = false;
            self.offset = [[0.0; 3]; 6];
            self.jerk = [0.0; 6];
            self.plan = None;
            return;
        }
        self.solve(c);
    }

    fn at_rest(&self) -> bool {
        let dt = self.dt_s.max(1e-3);
        self.offset.iter().all(|s| {
            s[0].abs() <= REST_M && s[1].abs() * dt <= REST_M && s[2].abs() * dt * dt <= REST_M
        })
    }

    /// Whether the command's prediction with no offset satisfies every constraint at every
    /// checked step (what the QP would find with the offset at rest at zero).
    fn prediction_inside(&self, c: &[f64; 6]) -> bool {
        self.prediction_surely_inside(c) || self.every_prediction_inside(c)
    }

    /// A sufficient test for [`Self::prediction_inside`] that needs none of the seven
    /// predictions: over the checked steps each predicted component lies within
    /// `c ± (|ċ|·φ_max + |c̈ + λċ|·ψ_max)` and each predicted velocity within
    /// `±(|ċ| + |c̈ + λċ|·max τe^(−λτ))` ([`PredictionReach`]), so where those boxes and their
    /// images through `|J|` keep [`SURE_MARGIN`] inside every constraint, every prediction is
    /// inside (the margin is far above the round-off of either test). It saves work only:
    /// where it cannot tell, the predictions are checked one by one.
    fn prediction_surely_inside(&self, c: &[f64; 6]) -> bool {
        let l = PREDICTION_DECAY_RADPS;
        let r = &self.reach;
        let mut position = [0.0; 6];
        let mut velocity = [0.0; 6];
        for j in 0..6 {
            let v = self.command_velocity[j].abs();
            let b = (self.command_accel[j] + l * self.command_velocity[j]).abs();
            position[j] = v * r.phi_max_s + b * r.psi_max_s2;
            velocity[j] = v + b * r.ramp_max_s;
        }
        // NaN compares false.
        let in_box = (0..6).all(|j| c[j].abs() + position[j] <= self.half_width[j] - SURE_MARGIN);
        in_box
            && (0..6).all(|i| {
                let length = self.legs.length(i, c);
                let spread = dot6(&self.jacobian_abs[i], &position);
                length + spread <= self.legs.upper_m[i] - SURE_MARGIN
                    && length - spread >= self.legs.lower_m[i] + SURE_MARGIN
                    && dot6(&self.jacobian_abs[i], &velocity) <= self.speed_limit_mps - SURE_MARGIN
            })
    }

    /// [`Self::prediction_inside`], each checked step's prediction computed and checked.
    fn every_prediction_inside(&self, c: &[f64; 6]) -> bool {
        CHECKED_STEPS.iter().all(|&step| {
            let (q, v) = self.predicted(c, step as f64 * GRID_S);
            q.iter().zip(self.half_width).all(|(x, h)| x.abs() <= h)
                && self.legs.contains(&q)
                && (0..6).all(|i| dot6(&self.legs.jacobian[i], &v).abs() <= self.speed_limit_mps)
        })
    }

    /// The command's predicted pose and velocity `τ` (s) after the control step.
    fn predicted(&self, c: &[f64; 6], tau_s: f64) -> ([f64; 6], [f64; 6]) {
        let l = PREDICTION_DECAY_RADPS;
        let e = (-l * tau_s).exp();
        let phi = (1.0 - e) / l;
        let psi = (1.0 - (1.0 + l * tau_s) * e) / (l * l);
        let (v, a) = (self.command_velocity, self.command_accel);
        (
            std::array::from_fn(|j| c[j] + v[j] * phi + (a[j] + l * v[j]) * psi),
            std::array::from_fn(|j| (v[j] + (a[j] + l * v[j]) * tau_s) * e),
        )
    }

    fn solve(&mut self, c: &[f64; 6]) {
        let cd = &self.condensed;
        let s0 = self.offset;
        // Linear term: the offset's free response, weighted.
        for (j, (&[wd, wa], s)) in self.linear_weights.iter().zip(&s0).enumerate() {
            for (b, &first) in BLOCKS[..NB].iter().enumerate() {
                let mut acc = 0.0;
                for k in first..GRID_STEPS {
                    let fp = dot3(&cd.f_pos[k], s);
                    acc += cd.g_pos[(k, b)] * wd * fp + cd.g_acc[(k, b)] * wa * s[2];
                }
                self.q[j * NB + b] = acc;
            }
        }
        // Right-hand sides, in the order of `constraint_rows`.
        let mut row = 0;
        for &step in &CHECKED_STEPS {
            let k = step - 1;
            let (pred, pred_vel) = self.predicted(c, step as f64 * GRID_S);
            let free: [f64; 6] = std::array::from_fn(|j| dot3(&cd.f_pos[k], &s0[j]));
            let free_vel: [f64; 6] = std::array::from_fn(|j| dot3(&cd.f_vel[k], &s0[j]));
            for i in 0..6 {
                let jac = &self.legs.jacobian[i];
                let e = self.legs.neutral_m[i] + dot6(jac, &pred);
                let jf = dot6(jac, &free);
                self.b[row] = self.legs.upper_m[i] - e + jf;
                self.b[row + 1] = e - self.legs.lower_m[i] - jf;
                row += 2;
            }
            for j in 0..6 {
                self.b[row] = self.half_width[j] - pred[j] + free[j];
                self.b[row + 1] = self.half_width[j] + pred[j] - free[j];
                row += 2;
            }
            if self.speed_limit_mps.is_finite() {
                for i in 0..6 {
                    let jac = &self.legs.jacobian[i];
                    let cv = dot6(jac, &pred_vel);
                    let jf = dot6(jac, &free_vel);
                    self.b[row] = self.speed_limit_mps - cv + jf;
                    self.b[row + 1] = self.speed_limit_mps + cv - jf;
                    row += 2;
                }
            }
        }
        // The first checked step's position rows (legs, then DOF bounds) come first.
        let excess = self
            .b
            .rows(0, POSITION_ROWS)
            .iter()
            .fold(0.0f64, |m, &b| m.max(-b));
        if excess > PLAN_REACH {
            self.counters.skipped_solves += 1;
            self.fallback();
        } else {
            self.counters.solves += 1;
            let solved = self.solver.solve(&self.q, &self.b);
            self.counters.active_set_changes += u64::from(self.solver.last_iterations);
            match solved {
                Ok(u) => {
                    self.jerk = std::array::from_fn(|j| u[j * NB]);
                    self.plan = Some((u, 0));
                }
                Err(_) => {
                    self.counters.failed_solves += 1;
                    self.fallback();
                }
            }
        }
        if let Some((_, age)) = &mut self.plan {
            *age += self.steps_per_control;
        }
    }

    /// The previous plan's jerk at its age, or the critically damped return to rest.
    fn fallback(&mut self) {
        self.counters.fallback_steps += u64::from(self.steps_per_control);
        if let Some((u, age)) = &self.plan {
            let interval = (f64::from(*age) * self.dt_s / GRID_S) as usize;
            if interval < GRID_STEPS {
                let b = block_of(interval);
                self.jerk = std::array::from_fn(|j| u[j * NB + b]);
                return;
            }
        }
        self.plan = None;
        // Triple pole at −ω: d⃛ = −(3ω d̈ + 3ω² ḋ + ω³ d).
        let w = BANDWIDTH_RADPS;
        self.jerk = std::array::from_fn(|j| {
            let s = self.offset[j];
            -(3.0 * w * s[2] + 3.0 * w * w * s[1] + w * w * w * s[0])
        });
    }
}

/// The smaller in magnitude of `a` and `b` where they share a sign, else 0: an acceleration
/// that lasts over two control steps, not the one-step spike of a velocity that jumps (a rate
/// limiter's output, a step input through a filter of relative degree one).
fn min_mod(a: f64, b: f64) -> f64 {
    if a * b > 0.0 {
        a.signum() * a.abs().min(b.abs())
    } else {
        0.0
    }
}

/// The move block that holds grid interval `i`.
fn block_of(i: usize) -> usize {
    BLOCKS.windows(2).position(|w| i < w[1]).unwrap_or(NB - 1)
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Margin (m, rad, m/s) of [`WorkspacePlanner::prediction_surely_inside`]: far above the
/// round-off of a prediction or a linearised leg length (about 10⁻¹⁵ of quantities below
/// 10³), far below any constraint's size.
const SURE_MARGIN: f64 = 1e-9;

/// The largest values over [`CHECKED_STEPS`] of the prediction's factors: `φ(τ)` and `ψ(τ)`
/// (both increasing in τ) and the velocity's `τ·e^(−λτ)`, computed as the prediction computes
/// them.
#[derive(Debug, Clone, Copy)]
struct PredictionReach {
    /// max φ (s).
    phi_max_s: f64,
    /// max ψ (s²).
    psi_max_s2: f64,
    /// max τ·e^(−λτ) (s).
    ramp_max_s: f64,
}

impl PredictionReach {
    fn new() -> Self {
        let l = PREDICTION_DECAY_RADPS;
        let mut reach = PredictionReach {
            phi_max_s: 0.0,
            psi_max_s2: 0.0,
            ramp_max_s: 0.0,
        };
        for step in CHECKED_STEPS {
            let tau_s = step as f64 * GRID_S;
            let e = (-l * tau_s).exp();
            reach.phi_max_s = reach.phi_max_s.max((1.0 - e) / l);
            reach.psi_max_s2 = reach
                .psi_max_s2
                .max((1.0 - (1.0 + l * tau_s) * e) / (l * l));
            reach.ramp_max_s = reach.ramp_max_s.max(tau_s * e);
        }
        reach
    }
}

fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..6).map(|j| a[j] * b[j]).sum()
}

/// The constraint rows `A U ≤ b` (the variables: per DOF its block jerks, then the slack),
/// per checked step: each leg's linearised length (upper, lower), each DOF's bound (upper,
/// lower), and with `speed` each leg's linearised speed (upper, lower, less the slack); last
/// the slack's own row `−s ≤ 0`. The pose is `c − d`, so a row on the pose is the negated row
/// on the offset.
fn constraint_rows(cd: &Condensed, legs: &LegPolytope, speed: bool) -> DMatrix<f64> {
    let per_step = if speed {
        POSITION_ROWS + 12
    } else {
        POSITION_ROWS
    };
    let slack = 6 * NB;
    let mut a = DMatrix::zeros(per_step * CHECKED_STEPS.len() + 1, 6 * NB + 1);
    let mut row = 0;
    let unit = |j: usize| std::array::from_fn::<f64, 6, _>(|i| if i == j { 1.0 } else { 0.0 });
    for &step in &CHECKED_STEPS {
        let k = step - 1;
        for jac in &legs.jacobian {
            put_pair(&mut a, row, jac, &cd.g_pos, k);
            row += 2;
        }
        for j in 0..6 {
            put_pair(&mut a, row, &unit(j), &cd.g_pos, k);
            row += 2;
        }
        if speed {
            for jac in &legs.jacobian {
                put_pair(&mut a, row, jac, &cd.g_vel, k);
                a[(row, slack)] = -1.0;
                a[(row + 1, slack)] = -1.0;
                row += 2;
            }
        }
    }
    // The slack is not negative (its right-hand side stays 0).
    a[(row, slack)] = -1.0;
    a
}

/// Position rows per checked step, first in each step's rows: each leg's length and each
/// DOF's bound, upper and lower.
const POSITION_ROWS: usize = 24;

/// Rows `row` (a limit above the pose's combination `Σⱼ wⱼ·qⱼ`) and `row + 1` (below) on the
/// offset's grid step `k` of `g` (position or velocity): `∓Σⱼ wⱼ·g[k, ·]` on each DOF's block
/// jerks, the pose being `c − d`.
fn put_pair(a: &mut DMatrix<f64>, row: usize, weights: &[f64; 6], g: &DMatrix<f64>, k: usize) {
    for (j, w) in weights.iter().enumerate() {
        for b in 0..NB {
            a[(row, j * NB + b)] = -w * g[(k, b)];
            a[(row + 1, j * NB + b)] = w * g[(k, b)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sure test never calls a prediction inside that is not, on every built-in rig, from
    /// far inside to far outside; and it settles a fair share of the commands that are inside
    /// (else it would save nothing).
    #[test]
    fn the_sure_test_implies_the_full_one() {
        use rand::{Rng, SeedableRng};
        for (name, _) in crate::platform::file::BUILT_IN {
            let rig = Rig::load(name).unwrap();
            let mut p = WorkspacePlanner::new(&rig, 1e-3);
            let mut rng = rand::rngs::StdRng::seed_from_u64(5);
            let (mut sure, mut inside) = (0, 0);
            for k in 0..20_000 {
                // Shares of each DOF's bound from 10⁻³ to 3.
                let share = 10f64.powf(-3.0 + 3.5 * (k % 100) as f64 / 100.0);
                let mut next = |scale: f64| scale * share * rng.random_range(-1.0..1.0);
                let h = p.half_width;
                let c: [f64; 6] = std::array::from_fn(|j| next(h[j]));
                p.command_velocity = std::array::from_fn(|j| next(2.0 * h[j]));
                p.command_accel = std::array::from_fn(|j| next(8.0 * h[j]));
                let full = p.every_prediction_inside(&c);
                if p.prediction_surely_inside(&c) {
                    assert!(
                        full,
                        "{name}: {c:?} {:?} {:?}",
                        p.command_velocity, p.command_accel
                    );
                    sure += 1;
                }
                inside += usize::from(full);
            }
            assert!(
                sure * 2 > inside && inside < 20_000,
                "{name}: {sure} of {inside}"
            );
        }
    }

    /// A command whose prediction stays inside is let through bit for bit, and the planner
    /// never engages.
    #[test]
    fn a_command_inside_passes_unchanged() {
        let rig = Rig::load("default").unwrap();
        let mut p = WorkspacePlanner::new(&rig, 1e-3);
        let at = |t: f64| {
            Pose::from_array([0.02 * (2.0 * t).sin(), 0.0, 0.01 * t.sin(), 0.0, 0.01, 0.0])
        };
        p.reset(&at(0.0));
        for k in 0..5000 {
            let c = at(k as f64 * 1e-3);
            assert_eq!(p.apply(&c), c);
        }
        assert_eq!(p.counters.solves, 0);
    }

    /// Hostile commands (±1e300 flipping every step, f64::MAX, NaN) give finite poses for
    /// finite commands, and once the command is back at neutral the planner lets it through
    /// unchanged again: the offset comes to rest and the planner disengages.
    #[test]
    fn hostile_commands_leave_no_trace() {
        let rig = Rig::load("default").unwrap();
        let dt = 1e-3;
        let mut p = WorkspacePlanner::new(&rig, dt);
        p.reset(&Pose::NEUTRAL);
        for k in 0..3000 {
            let v = match k % 7 {
                0 => f64::NAN,
                1 => f64::MAX,
                2 => -f64::INFINITY,
                _ if k % 2 == 0 => 1e300,
                _ => -1e300,
            };
            let c = Pose::from_array([v, -v, v, 0.1 * (k as f64).sin(), v, -v]);
            let q = p.apply(&c);
            if c.is_finite() {
                assert!(q.is_finite(), "step {k}: {q:?}");
            }
        }
        let mut last = Pose::NEUTRAL;
        for _ in 0..20_000 {
            last = p.apply(&Pose::NEUTRAL);
        }
        assert_eq!(last, Pose::NEUTRAL);
        assert!(!p.engaged(), "{:?}", p.counters);
    }

    /// At a simulation step longer than [`MAX_STEP_S`] (10 Hz here) the planner stands aside:
    /// a command far outside passes unchanged and nothing is solved.
    #[test]
    fn stands_aside_at_a_coarse_simulation_step() {
        let rig = Rig::load("default").unwrap();
        let mut p = WorkspacePlanner::new(&rig, 0.1);
        p.reset(&Pose::NEUTRAL);
        let c = Pose::from_array([0.5, 0.0, 0.3, 0.0, 0.2, 0.0]);
        for _ in 0..100 {
            assert_eq!(p.apply(&c), c);
        }
        assert_eq!(p.counters, PlannerCounters::default());
        assert!(!p.engaged());
    }

    /// A command far beyond the planner's reach (1 m out in surge, from rest at neutral) is
    /// not solved for: every control step is skipped, none fails, and the command passes
    /// while the offset stays at rest (the limiter behind holds the pose).
    #[test]
    fn a_command_beyond_reach_is_skipped_not_solved() {
        let rig = Rig::load("default").unwrap();
        let mut p = WorkspacePlanner::new(&rig, 1e-3);
        p.reset(&Pose::NEUTRAL);
        let c = Pose::from_array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        for _ in 0..1000 {
            assert_eq!(p.apply(&c), c);
        }
        assert_eq!(p.counters.solves, 0, "{:?}", p.counters);
        assert_eq!(p.counters.skipped_solves, 100, "{:?}", p.counters);
        assert_eq!(p.counters.failed_solves, 0, "{:?}", p.counters);
    }

    /// Engaging onto a command already far outside (a reset at neutral, then the command 5 cm
    /// beyond the polytope in heave, held): every solve succeeds (the leg-speed rows' slack
    /// keeps the QP feasible) and the pose comes inside the polytope.
    #[test]
    fn engaging_onto_a_command_outside_solves() {
        let rig = Rig::load("default").unwrap();
        let dt = 1e-3;
        let mut p = WorkspacePlanner::new(&rig, dt);
        p.reset(&Pose::NEUTRAL);
        let ws = WorkspaceBox::new(&rig, [1.0; 6], STROKE_SHARE);
        let inside = |z: f64| ws.legs.contains(&[0.0, 0.0, z, 0.0, 0.0, 0.0]);
        let mut edge = 0.0;
        while inside(edge - 1e-4) {
            edge -= 1e-4;
        }
        let c = Pose::from_array([0.0, 0.0, edge - 0.05, 0.0, 0.0, 0.0]);
        let mut q = c;
        for _ in 0..3000 {
            q = p.apply(&c);
            assert!(q.is_finite());
        }
        assert!(
            p.counters.solves > 0 && p.counters.failed_solves == 0,
            "{:?}",
            p.counters
        );
        assert!(inside(q.z_m * (1.0 - 1e-3)), "{q:?} (edge {edge})");
    }

    /// A heave command racing out at 0.6 m/s is braked before the boundary: every pose
    /// within the planner's polytope (with the small excess that the command's motion within
    /// one control step allows), the pose's acceleration continuous and its jerk bounded.
    #[test]
    fn a_command_racing_out_is_braked_smoothly() {
        let rig = Rig::load("default").unwrap();
        let dt = 1e-3;
        let mut p = WorkspacePlanner::new(&rig, dt);
        p.reset(&Pose::NEUTRAL);
        let mut poses = Vec::new();
        // Up to 0.6 m/s with a smooth acceleration (0.25 s, 3.75 m/s² at most), then on.
        let heave = |t: f64| {
            let r = 0.25;
            if t < r {
                let s = t / r;
                -0.6 * r * (s * s * s - 0.5 * s * s * s * s)
            } else {
                -0.6 * (r * 0.5 + (t - r))
            }
        };
        for k in 0..3000 {
            let c = Pose::from_array([0.0, 0.0, heave(k as f64 * dt), 0.0, 0.0, 0.0]);
            poses.push(p.apply(&c).to_array());
        }
        assert!(
            p.counters.solves > 0 && p.counters.failed_solves == 0,
            "{:?}",
            p.counters
        );
        let ws = WorkspaceBox::new(&rig, [1.0; 6], STROKE_SHARE);
        let relaxed = ws.legs.shrunk(1.0);
        for q in &poses {
            let lengths: Vec<f64> = (0..6).map(|i| relaxed.length(i, q)).collect();
            assert!(
                lengths
                    .iter()
                    .zip(relaxed.upper_m.iter().zip(&relaxed.lower_m))
                    .all(|(l, (u, lo))| *l <= u + 1e-3 && *l >= lo - 1e-3),
                "{q:?}"
            );
        }
        let accel: Vec<f64> = poses
            .windows(3)
            .map(|w| (w[2][2] - 2.0 * w[1][2] + w[0][2]) / (dt * dt))
            .collect();
        let jerk = accel
            .windows(2)
            .map(|w| (w[1] - w[0]).abs() / dt)
            .fold(0.0, f64::max);
        eprintln!(
            "largest jerk {jerk:.1} m/s³, end heave {:.4} m",
            poses.last().unwrap()[2]
        );
        assert!(jerk < 200.0, "jerk {jerk}");
    }
}
