//! Hostile tests of the workspace limiter (`src/platform/limits.rs`): seeded random and
//! adversarial command sequences (huge, non-finite, jumping, 500 Hz, corners, on the
//! boundary, rotations that alias through 2π, resets) on rig variants and steps from 0.1 ms
//! to 20 ms, each step audited against the limiter's documented guarantees:
//!
//! 1. every pose let through passes `limits::check` (and `lengths_m` are its leg lengths);
//! 2. no leg moves faster than `leg_max_speed_mps` between consecutive poses;
//! 3. the pose is always finite;
//! 4. except on steps counted in `hard_steps` (and the 200 after one, reported apart), each
//!    DOF's velocity is within `bounds().speed` and its second difference over dt² within
//!    `bounds().accel`, save where the leg-speed saturation acts (the law lets the rig's leg
//!    limit take precedence; those steps are counted and their worst share printed);
//! 5. a slow command well inside the workspace passes unchanged, bit for bit;
//! 6. the same sequence gives bit-identical output;
//! 7. no panics.
//!
//! Every audit collects its violations with the sequence's label and step, prints a summary
//! (`--nocapture`) and asserts at the end, so one failure shows them all.

use std::panic::{AssertUnwindSafe, catch_unwind};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use washout::frames::Pose;
use washout::platform::{Rig, WorkspaceLimiter, limits};

/// Relative tolerance of the speed and acceleration bounds.
const REL_TOL: f64 = 1e-9;

// ---------------------------------------------------------------------------------------
// Rigs and steps
// ---------------------------------------------------------------------------------------

/// The default rig and variants (those of the unit tests in `limits.rs`, plus leg-speed
/// variants: none, fast, slow).
fn rig_variants() -> Vec<(&'static str, Rig)> {
    let base = Rig::load("default").unwrap();
    let mut uneven = base.clone();
    for (i, p) in uneven.top_joints_m.iter_mut().enumerate() {
        let turn = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.07);
        *p = turn * *p * (0.8 + 0.07 * i as f64);
    }
    let mut tight = base.clone();
    tight.base_joint_max_angle_rad = 0.75;
    tight.top_joint_max_angle_rad = 0.45;
    let mut margin = base.clone();
    margin.leg_margin_m = 0.06;
    let mut low = base.clone();
    low.neutral_z_m *= 0.97;
    let mut no_speed = base.clone();
    no_speed.leg_max_speed_mps = None;
    let mut fast = base.clone();
    fast.leg_max_speed_mps = Some(2.0);
    let mut slow = base.clone();
    slow.leg_max_speed_mps = Some(0.1);
    let rigs = vec![
        ("default", base),
        ("uneven", uneven),
        ("tight", tight),
        ("margin", margin),
        ("low", low),
        ("no-speed", no_speed),
        ("fast-legs", fast),
        ("slow-legs", slow),
    ];
    for (name, r) in &rigs {
        assert!(limits::check(r, &Pose::NEUTRAL).is_ok(), "{name}");
    }
    rigs
}

const DTS: [f64; 6] = [1e-4, 5e-4, 1e-3, 2.5e-3, 1.0 / 60.0, 0.02];

/// Steps of a sequence at `dt`: about 0.6 s of motion, 250 to 2500 steps.
fn steps_for(dt: f64) -> usize {
    ((0.6 / dt).round() as usize).clamp(250, 2500)
}

// ---------------------------------------------------------------------------------------
// The audit
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
enum Step {
    Cmd(Pose),
    Reset(Pose),
}

/// What a run showed, summed over sequences.
#[derive(Default)]
struct Stats {
    sequences: usize,
    steps: usize,
    hard_steps: u64,
    sequences_with_hard: usize,
    limited_steps: usize,
    nonfinite_commands: usize,
    // Guarantee 1.
    outside: usize,
    lengths_mismatch: usize,
    /// Smallest distance of a leg from its margin-reduced stroke (m).
    worst_leg_margin_m: f64,
    // Guarantee 2.
    leg_too_fast: usize,
    /// Largest |ΔL|/(v_max·dt).
    worst_leg_speed_share: f64,
    // Guarantee 3.
    not_finite: usize,
    // Guarantee 4, on steps that are not hard and follow no hard step within `POST_HARD`.
    speed_over: usize,
    accel_over: usize,
    worst_speed_share: f64,
    worst_accel_share: f64,
    // Guarantee 4 on non-hard steps within `POST_HARD` steps after a hard step.
    post_hard_speed_over: usize,
    post_hard_accel_over: usize,
    post_hard_worst_accel_share: f64,
    /// Clean accel violations by the likely stage: the leg-speed saturation acted (the
    /// output's fastest leg at or above 85 % of its limit), the DOF landed on the command
    /// after lagging it (the landing rule), or neither.
    accel_over_leg_stage: usize,
    accel_over_landing: usize,
    accel_over_other: usize,
    worst_accel_share_by_cause: [f64; 3],
    examples_by_cause: [Vec<String>; 3],
    /// Clean accel violations per sequence prefix (kind/rig).
    accel_over_by_rig: std::collections::BTreeMap<String, usize>,
    // Consistency of `limited` with the pose and the command.
    limited_flag_wrong: usize,
    // Guarantee 6.
    nondeterministic: usize,
    // Guarantee 7.
    panics: usize,
    examples: Vec<String>,
}

/// Leg-speed share at and above which stage 2's smooth leg-speed saturation acts.
const SPEED_KNEE_SHARE: f64 = 0.85 * (1.0 - 1e-9);

/// Steps after a hard step whose acceleration is reported apart: the velocity state a hard
/// step leaves may exceed the bounds and is braked at `accel` afterwards.
const POST_HARD: usize = 200;

impl Stats {
    fn new() -> Stats {
        Stats {
            worst_leg_margin_m: f64::INFINITY,
            ..Default::default()
        }
    }

    fn note(&mut self, what: String) {
        if self.examples.len() < 40 {
            self.examples.push(what);
        }
    }

    fn print(&self, title: &str) {
        eprintln!(
            "== {title}: {} sequences, {} steps, {} limited, {} non-finite commands",
            self.sequences, self.steps, self.limited_steps, self.nonfinite_commands
        );
        eprintln!(
            "   hard_steps {} (in {} sequences) | G1 outside {} lengths-mismatch {} worst leg margin {:.3e} m | \
             G2 too fast {} worst leg-speed share {:.12} | G3 not finite {}",
            self.hard_steps,
            self.sequences_with_hard,
            self.outside,
            self.lengths_mismatch,
            self.worst_leg_margin_m,
            self.leg_too_fast,
            self.worst_leg_speed_share,
            self.not_finite
        );
        eprintln!(
            "   G4 clean steps: speed over {} accel over {} worst speed share {:.6} worst accel share {:.6} | \
             within {POST_HARD} steps after a hard step: speed over {} accel over {} worst accel share {:.3}",
            self.speed_over,
            self.accel_over,
            self.worst_speed_share,
            self.worst_accel_share,
            self.post_hard_speed_over,
            self.post_hard_accel_over,
            self.post_hard_worst_accel_share
        );
        eprintln!(
            "   limited flag wrong {} | G6 nondeterministic {} | G7 panics {}",
            self.limited_flag_wrong, self.nondeterministic, self.panics
        );
        eprintln!(
            "   G4 clean accel violations by cause: leg-speed stage {} (worst share {:.3}), landing rule {} (worst {:.3}), other {} (worst {:.3})",
            self.accel_over_leg_stage,
            self.worst_accel_share_by_cause[0],
            self.accel_over_landing,
            self.worst_accel_share_by_cause[1],
            self.accel_over_other,
            self.worst_accel_share_by_cause[2]
        );
        if !self.accel_over_by_rig.is_empty() {
            eprintln!(
                "   G4 clean accel violations per kind/rig: {:?}",
                self.accel_over_by_rig
            );
        }
        for (c, ex) in ["leg-speed stage", "landing rule", "other"]
            .iter()
            .zip(&self.examples_by_cause)
        {
            for e in ex {
                eprintln!("   [{c}] {e}");
            }
        }
        for e in &self.examples {
            eprintln!("   ! {e}");
        }
    }

    fn merge(&mut self, o: &Stats) {
        self.sequences += o.sequences;
        self.steps += o.steps;
        self.hard_steps += o.hard_steps;
        self.sequences_with_hard += o.sequences_with_hard;
        self.limited_steps += o.limited_steps;
        self.nonfinite_commands += o.nonfinite_commands;
        self.outside += o.outside;
        self.lengths_mismatch += o.lengths_mismatch;
        self.worst_leg_margin_m = self.worst_leg_margin_m.min(o.worst_leg_margin_m);
        self.leg_too_fast += o.leg_too_fast;
        self.worst_leg_speed_share = self.worst_leg_speed_share.max(o.worst_leg_speed_share);
        self.not_finite += o.not_finite;
        self.speed_over += o.speed_over;
        self.accel_over += o.accel_over;
        self.worst_speed_share = self.worst_speed_share.max(o.worst_speed_share);
        self.worst_accel_share = self.worst_accel_share.max(o.worst_accel_share);
        self.post_hard_speed_over += o.post_hard_speed_over;
        self.post_hard_accel_over += o.post_hard_accel_over;
        self.post_hard_worst_accel_share = self
            .post_hard_worst_accel_share
            .max(o.post_hard_worst_accel_share);
        self.accel_over_leg_stage += o.accel_over_leg_stage;
        self.accel_over_landing += o.accel_over_landing;
        self.accel_over_other += o.accel_over_other;
        for c in 0..3 {
            self.worst_accel_share_by_cause[c] =
                self.worst_accel_share_by_cause[c].max(o.worst_accel_share_by_cause[c]);
        }
        self.limited_flag_wrong += o.limited_flag_wrong;
        self.nondeterministic += o.nondeterministic;
        self.panics += o.panics;
    }

    /// Guarantees 1, 2, 3, 6, 7 and the `limited` flag: always.
    fn assert_hard_guarantees(&self, title: &str) {
        assert_eq!(self.panics, 0, "{title}: panics");
        assert_eq!(self.not_finite, 0, "{title}: non-finite poses");
        assert_eq!(self.outside, 0, "{title}: poses outside the workspace");
        assert_eq!(
            self.lengths_mismatch, 0,
            "{title}: lengths_m not the pose's"
        );
        assert_eq!(self.leg_too_fast, 0, "{title}: legs too fast");
        assert_eq!(self.limited_flag_wrong, 0, "{title}: limited flag");
        assert_eq!(self.nondeterministic, 0, "{title}: not deterministic");
    }

    /// Guarantee 4 on steps not counted in `hard_steps` and not within `POST_HARD` steps
    /// after one: no DOF beyond its speed bound, and none beyond its acceleration bound
    /// except where the leg-speed saturation acts (a leg at 85 % of its limit or more on
    /// this step or the last), which the limiter's law lets take precedence.
    fn assert_motion_bounds(&self, title: &str) {
        assert_eq!(
            self.speed_over, 0,
            "{title}: per-DOF speed bound exceeded on clean steps"
        );
        assert_eq!(
            (self.accel_over_landing, self.accel_over_other),
            (0, 0),
            "{title}: per-DOF acceleration bound exceeded on clean steps, not by the leg-speed stage"
        );
    }
}

fn bits(p: &Pose) -> [u64; 6] {
    p.to_array().map(f64::to_bits)
}

/// One output step, as compared for determinism.
type Trace = Vec<([u64; 6], [u64; 6], bool, u64)>;

/// Run `steps` through a limiter made at `start`, auditing every output; the bit trace.
fn drive(
    rig: &Rig,
    label: &str,
    dt: f64,
    start: &Pose,
    steps: &[Step],
    stats: &mut Stats,
) -> Option<Trace> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        drive_inner(rig, label, dt, start, steps, stats)
    }));
    match result {
        Ok(t) => Some(t),
        Err(e) => {
            stats.panics += 1;
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            stats.note(format!("{label}: PANIC {msg}"));
            None
        }
    }
}

fn drive_inner(
    rig: &Rig,
    label: &str,
    dt: f64,
    start: &Pose,
    steps: &[Step],
    stats: &mut Stats,
) -> Trace {
    let mut lim = WorkspaceLimiter::new(rig, start, dt);
    let bounds = lim.bounds();
    let start_pose = if limits::check(rig, start).is_ok() {
        *start
    } else {
        Pose::NEUTRAL
    };
    let (lo, hi) = (
        rig.leg_min_m + rig.leg_margin_m,
        rig.leg_max_m - rig.leg_margin_m,
    );
    let step_max = rig.leg_max_speed_mps.map(|v| v * dt);
    // History: the last two poses (at rest at the start and after a reset), their lengths.
    let mut q1 = start_pose.to_array();
    let mut q2 = q1;
    let mut l1 = limits::check(rig, &start_pose).unwrap();
    let mut since_hard = usize::MAX;
    let mut trace = Trace::with_capacity(steps.len());
    let mut hard_before = 0;
    let mut prev_leg_share = 0.0f64;
    for (k, step) in steps.iter().enumerate() {
        let target_before = lim.last_target().to_array();
        let (out, command, is_reset) = match step {
            Step::Cmd(c) => (lim.apply(rig, c), *c, false),
            Step::Reset(p) => (lim.reset(rig, p), *p, true),
        };
        stats.steps += 1;
        if !command.is_finite() {
            stats.nonfinite_commands += 1;
        }
        let hard = lim.hard_steps > hard_before;
        if !is_reset && lim.hard_steps > hard_before + 1 {
            stats.note(format!("{label} k={k}: hard_steps grew by more than one"));
        }
        hard_before = lim.hard_steps;
        if out.limited {
            stats.limited_steps += 1;
        }
        trace.push((
            bits(&out.pose),
            out.lengths_m.map(f64::to_bits),
            out.limited,
            lim.hard_steps,
        ));
        let p = out.pose;
        // Guarantee 3.
        if !p.is_finite() || out.lengths_m.iter().any(|l| !l.is_finite()) {
            stats.not_finite += 1;
            stats.note(format!(
                "{label} k={k}: non-finite output {p:?} for {command:?}"
            ));
            continue;
        }
        // Guarantee 1.
        match limits::check(rig, &p) {
            Ok(l) => {
                if l.map(f64::to_bits) != out.lengths_m.map(f64::to_bits) {
                    stats.lengths_mismatch += 1;
                    stats.note(format!(
                        "{label} k={k}: lengths_m {:?} != {:?}",
                        out.lengths_m, l
                    ));
                }
                for x in l {
                    stats.worst_leg_margin_m = stats.worst_leg_margin_m.min(x - lo).min(hi - x);
                }
            }
            Err(v) => {
                stats.outside += 1;
                stats.note(format!(
                    "{label} k={k}: outside ({v}) pose {p:?} command {command:?}"
                ));
            }
        }
        // `limited` is "the pose let through differs from the command".
        if out.limited != (p != command) {
            stats.limited_flag_wrong += 1;
            stats.note(format!(
                "{label} k={k}: limited={} but pose {p:?} command {command:?}",
                out.limited
            ));
        }
        let q = p.to_array();
        if is_reset {
            // A reset starts at rest, no bound applies to it.
            q1 = q;
            q2 = q;
            l1 = out.lengths_m;
            since_hard = usize::MAX;
            continue;
        }
        // Guarantee 2.
        let leg_share = step_max.map_or(0.0, |m| {
            (0..6)
                .map(|i| (out.lengths_m[i] - l1[i]).abs())
                .fold(0.0, f64::max)
                / m
        });
        if let Some(m) = step_max {
            for (i, (now, before)) in out.lengths_m.iter().zip(&l1).enumerate() {
                let d = (now - before).abs();
                let share = d / m;
                stats.worst_leg_speed_share = stats.worst_leg_speed_share.max(share);
                if d > m {
                    stats.leg_too_fast += 1;
                    stats.note(format!(
                        "{label} k={k}: leg {i} moved {d:.6e} m > {m:.6e} m (hard={hard})"
                    ));
                }
            }
        }
        // Guarantee 4.
        if hard {
            since_hard = 0;
        } else {
            since_hard = since_hard.saturating_add(1);
            let scale = q
                .iter()
                .chain(&q1)
                .chain(&q2)
                .fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..6 {
                let v = (q[i] - q1[i]) / dt;
                let a = (q[i] - 2.0 * q1[i] + q2[i]) / (dt * dt);
                let v_tol = bounds.speed[i] * REL_TOL + 4.0 * f64::EPSILON * scale / dt;
                let a_tol = bounds.accel[i] * REL_TOL + 8.0 * f64::EPSILON * scale / (dt * dt);
                let post = since_hard <= POST_HARD;
                let (vs, as_) = (v.abs() / bounds.speed[i], a.abs() / bounds.accel[i]);
                if post {
                    stats.post_hard_worst_accel_share = stats.post_hard_worst_accel_share.max(as_);
                } else {
                    stats.worst_speed_share = stats.worst_speed_share.max(vs);
                    stats.worst_accel_share = stats.worst_accel_share.max(as_);
                }
                if v.abs() > bounds.speed[i] + v_tol {
                    if post {
                        stats.post_hard_speed_over += 1;
                    } else {
                        stats.speed_over += 1;
                        stats.note(format!(
                            "{label} k={k}: DOF {i} speed {v:.6} > {:.6} (command {command:?})",
                            bounds.speed[i]
                        ));
                    }
                }
                if a.abs() > bounds.accel[i] + a_tol {
                    if post {
                        stats.post_hard_accel_over += 1;
                        if stats.post_hard_accel_over <= 3 {
                            stats.note(format!(
                                "{label} k={k}: {since_hard} steps after a hard step DOF {i} accel {a:.3}"
                            ));
                        }
                    } else {
                        stats.accel_over += 1;
                        // The targets (stage 1's output) before and after this step
                        // (diagnosis only: which stage made the violation).
                        let r = lim.last_target().to_array();
                        let landed = q[i] == r[i] && q1[i] != target_before[i];
                        let cause = if landed {
                            stats.accel_over_landing += 1;
                            1
                        } else if leg_share >= SPEED_KNEE_SHARE
                            || prev_leg_share >= SPEED_KNEE_SHARE
                        {
                            stats.accel_over_leg_stage += 1;
                            0
                        } else {
                            stats.accel_over_other += 1;
                            2
                        };
                        let w = &mut stats.worst_accel_share_by_cause[cause];
                        *w = w.max(as_);
                        let prefix: String = label.split('/').take(2).collect::<Vec<_>>().join("/");
                        *stats.accel_over_by_rig.entry(prefix).or_default() += 1;
                        if stats.examples_by_cause[cause].len() < 6 {
                            stats.examples_by_cause[cause].push(format!(
                                "{label} k={k}: DOF {i} accel {a:.3} > {:.1} (speed {v:.4}, leg share {leg_share:.4} prev {prev_leg_share:.4}, pose {:?}, command {command:?})",
                                bounds.accel[i], q
                            ));
                        }
                    }
                }
            }
        }
        q2 = q1;
        q1 = q;
        l1 = out.lengths_m;
        prev_leg_share = leg_share;
    }
    stats.hard_steps += lim.hard_steps;
    if lim.hard_steps > 0 {
        stats.sequences_with_hard += 1;
    }
    trace
}

/// Drive a sequence, and (when `twice`) again with a fresh limiter, comparing the bits.
fn audit(
    rig: &Rig,
    label: &str,
    dt: f64,
    start: &Pose,
    steps: &[Step],
    twice: bool,
    stats: &mut Stats,
) {
    stats.sequences += 1;
    let a = drive(rig, label, dt, start, steps, stats);
    if twice {
        let mut scratch = Stats::new();
        let b = drive(rig, label, dt, start, steps, &mut scratch);
        if a != b {
            stats.nondeterministic += 1;
            stats.note(format!("{label}: two runs differ"));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Command generators
// ---------------------------------------------------------------------------------------

/// A random unit direction in pose space, translations in m and rotations in rad weighted
/// alike.
fn direction(rng: &mut StdRng) -> [f64; 6] {
    loop {
        let d: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            return d.map(|v| v / n);
        }
    }
}

/// A random sparse direction: one to three DOFs.
fn sparse_direction(rng: &mut StdRng) -> [f64; 6] {
    let mut d = [0.0; 6];
    for _ in 0..rng.random_range(1..=3) {
        d[rng.random_range(0..6)] = rng.random_range(-1.0..1.0);
    }
    let n = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n < 1e-3 {
        d[0] = 1.0;
        return d;
    }
    d.map(|v| v / n)
}

fn pose(v: [f64; 6]) -> Pose {
    Pose::from_array(v)
}

fn scaled(d: &[f64; 6], s: f64) -> Pose {
    pose(d.map(|v| v * s))
}

/// Log-uniform in [10^a, 10^b].
fn log_uniform(rng: &mut StdRng, a: f64, b: f64) -> f64 {
    10f64.powf(rng.random_range(a..b))
}

/// The largest feasible scale along `d` (by bisection on `limits::check`), up to `s_max`.
fn boundary_scale(rig: &Rig, d: &[f64; 6], s_max: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, s_max);
    if limits::check(rig, &scaled(d, hi)).is_ok() {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if limits::check(rig, &scaled(d, mid)).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

const KINDS: [&str; 12] = [
    "sines",
    "jumps",
    "noise",
    "500Hz",
    "corners",
    "boundary",
    "nonfinite",
    "huge",
    "fast-all",
    "resets",
    "aliasing",
    "circle-far",
];

fn generate(kind: &str, rng: &mut StdRng, rig: &Rig, dt: f64, n: usize) -> Vec<Step> {
    let mut out = Vec::with_capacity(n);
    let t = |k: usize| k as f64 * dt;
    match kind {
        // Sums of sines, 1 mm to 10 m amplitudes, 0.1 to 500 Hz.
        "sines" => {
            let comps: Vec<([f64; 6], f64, f64, f64)> = (0..3)
                .map(|_| {
                    (
                        direction(rng),
                        log_uniform(rng, -3.0, 1.0),
                        log_uniform(rng, -1.0, 2.7),
                        rng.random_range(0.0..6.3),
                    )
                })
                .collect();
            for k in 0..n {
                let mut v = [0.0; 6];
                for (d, a, f, ph) in &comps {
                    let s = a * (std::f64::consts::TAU * f * t(k) + ph).sin();
                    for i in 0..6 {
                        v[i] += d[i] * s;
                    }
                }
                out.push(Step::Cmd(pose(v)));
            }
        }
        // Piecewise constant: holds of 1 to 300 steps, sizes 1 mm to 10 m.
        "jumps" => {
            let mut k = 0;
            while k < n {
                let c = scaled(&direction(rng), log_uniform(rng, -3.0, 1.0));
                for _ in 0..rng.random_range(1..300) {
                    out.push(Step::Cmd(c));
                    k += 1;
                }
            }
            out.truncate(n);
        }
        // A new random command every step.
        "noise" => {
            let size = log_uniform(rng, -3.0, 2.0);
            for _ in 0..n {
                out.push(Step::Cmd(scaled(
                    &direction(rng),
                    size * rng.random_range(0.0..1.0),
                )));
            }
        }
        // 500 Hz oscillation (at dt = 1 ms: ± every step), about an offset.
        "500Hz" => {
            let d = direction(rng);
            let a = log_uniform(rng, -3.0, 0.5);
            let offset = scaled(&direction(rng), rng.random_range(0.0..0.3));
            let ph = rng.random_range(0.3..1.2);
            for k in 0..n {
                let s = a * (std::f64::consts::TAU * 500.0 * t(k) + ph).sin();
                let o = offset.to_array();
                out.push(Step::Cmd(pose(std::array::from_fn(|i| o[i] + d[i] * s))));
            }
        }
        // A square path in a random plane (two directions), beyond or across the boundary,
        // laps of 0.2 to 3 s: sharp corners, sliding along the boundary.
        "corners" => {
            let (u, w) = (sparse_direction(rng), direction(rng));
            let r = log_uniform(rng, -1.5, 0.7);
            let lap = rng.random_range(0.2..3.0);
            for k in 0..n {
                let ph = (t(k) / lap).fract() * 4.0;
                let (a, b) = match ph as usize {
                    0 => (1.0, -1.0 + 2.0 * ph.fract()),
                    1 => (1.0 - 2.0 * ph.fract(), 1.0),
                    2 => (-1.0, 1.0 - 2.0 * ph.fract()),
                    _ => (-1.0 + 2.0 * ph.fract(), -1.0),
                };
                out.push(Step::Cmd(pose(std::array::from_fn(|i| {
                    r * (a * u[i] + b * w[i])
                }))));
            }
        }
        // Exactly on the boundary of `check` (last feasible bisection point), a hair in and
        // out, held and slowly rotating the direction.
        "boundary" => {
            let (u, w) = (direction(rng), direction(rng));
            let turn_rate = rng.random_range(0.0..2.0);
            let hair = [0.0, 1e-15, -1e-15, 1e-9, -1e-9][rng.random_range(0..5)];
            let hold = rng.random_bool(0.3);
            for k in 0..n {
                let a = if hold { 0.0 } else { turn_rate * t(k) };
                let d: [f64; 6] = std::array::from_fn(|i| a.cos() * u[i] + a.sin() * w[i]);
                let s = boundary_scale(rig, &d, 4.0);
                out.push(Step::Cmd(scaled(&d, s * (1.0 + hair))));
            }
        }
        // A smooth command with NaN / ±inf components injected, single steps and bursts.
        "nonfinite" => {
            let d = direction(rng);
            let a = log_uniform(rng, -2.0, 0.3);
            let f = log_uniform(rng, -0.5, 1.0);
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN];
            let mut burst: u32 = 0;
            for k in 0..n {
                let mut v = d.map(|x| x * a * (std::f64::consts::TAU * f * t(k)).sin());
                if burst == 0 && rng.random_bool(0.01) {
                    burst = rng.random_range(1..200);
                }
                if burst > 0 || rng.random_bool(0.05) {
                    burst = burst.saturating_sub(1);
                    for _ in 0..rng.random_range(1..=6) {
                        v[rng.random_range(0..6)] = bad[rng.random_range(0..4)];
                    }
                }
                out.push(Step::Cmd(pose(v)));
            }
        }
        // Extreme finite values mixed with ordinary ones, held a few steps each.
        "huge" => {
            let extreme = [
                1e3,
                1e6,
                1e30,
                1e300,
                f64::MAX,
                -f64::MAX,
                f64::MIN_POSITIVE,
                5e-324,
                -0.0,
                1e-300,
                1e17,
                1e20,
                -1e20,
            ];
            let mut k = 0;
            while k < n {
                let mut v: [f64; 6] = std::array::from_fn(|_| rng.random_range(-0.1..0.1));
                for _ in 0..rng.random_range(1..=6) {
                    v[rng.random_range(0..6)] = extreme[rng.random_range(0..extreme.len())];
                }
                for _ in 0..rng.random_range(1..40) {
                    out.push(Step::Cmd(pose(v)));
                    k += 1;
                }
            }
            out.truncate(n);
        }
        // Every DOF at once near its speed bound (cosines with a·ω = V·share, a·ω² ≤ A), so
        // the legs need more than their limit; abrupt reversals at random times.
        "fast-all" => {
            let rig_v = rig.leg_max_speed_mps.unwrap_or(1.0);
            let radius = rig.top_joint_radius_m().max(0.1);
            let share = rng.random_range(0.5..1.0);
            let mut ph: [f64; 6] = std::array::from_fn(|_| rng.random_range(0.0..6.3));
            let omega: [f64; 6] = std::array::from_fn(|i| {
                let v = if i < 3 { rig_v } else { rig_v / radius };
                (25.0 / v).min(40.0) * rng.random_range(0.2..1.0) * share
            });
            let mut v = [0.0; 6];
            for k in 0..n {
                if rng.random_bool(0.002) {
                    ph = ph.map(|p| p + std::f64::consts::PI);
                }
                for i in 0..6 {
                    let speed = if i < 3 { rig_v } else { rig_v / radius } * share;
                    v[i] = speed / omega[i] * (omega[i] * t(k) + ph[i]).sin();
                }
                out.push(Step::Cmd(pose(v)));
            }
        }
        // Jumpy commands with resets to random poses (inside, outside, non-finite).
        "resets" => {
            let mut c = Pose::NEUTRAL;
            for _ in 0..n {
                if rng.random_bool(0.01) {
                    let p = match rng.random_range(0..4) {
                        0 => scaled(&direction(rng), rng.random_range(0.0..0.1)),
                        1 => scaled(&direction(rng), log_uniform(rng, -1.0, 2.0)),
                        2 => pose([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
                        _ => Pose::NEUTRAL,
                    };
                    out.push(Step::Reset(p));
                    continue;
                }
                if rng.random_bool(0.02) {
                    c = scaled(&direction(rng), log_uniform(rng, -2.5, 0.5));
                }
                out.push(Step::Cmd(c));
            }
        }
        // Rotations near multiples of π/2 (the gauge looks at 4× the command: a rotation of
        // 4c near 2π·k is nearly the identity).
        "aliasing" => {
            let mut k = 0;
            while k < n {
                let mut v: [f64; 6] = std::array::from_fn(|_| rng.random_range(-0.05..0.05));
                let i = rng.random_range(3..6);
                v[i] = std::f64::consts::FRAC_PI_2
                    * rng.random_range(1..=8) as f64
                    * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
                    + rng.random_range(-0.15..0.15);
                for _ in 0..rng.random_range(20..200) {
                    out.push(Step::Cmd(pose(v)));
                    k += 1;
                }
            }
            out.truncate(n);
        }
        // A circle far outside the workspace (radius 1 to 100), 0.3 to 20 laps/s: the target
        // slides round the boundary.
        "circle-far" => {
            let (u, w) = (sparse_direction(rng), sparse_direction(rng));
            let r = log_uniform(rng, 0.0, 2.0);
            let f = log_uniform(rng, -0.5, 1.3);
            for k in 0..n {
                let a = std::f64::consts::TAU * f * t(k);
                out.push(Step::Cmd(pose(std::array::from_fn(|i| {
                    r * (a.cos() * u[i] + a.sin() * w[i])
                }))));
            }
        }
        _ => unreachable!(),
    }
    out
}

// ---------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------

/// Every generator on every rig variant and step, two seeds each; every sequence audited,
/// a quarter of them run twice for determinism. Asserts guarantees 1, 2, 3, 6, 7 and the
/// `limited` flag.
#[test]
fn random_and_adversarial_sequences_keep_the_hard_guarantees() {
    let rigs = rig_variants();
    let mut stats = Stats::new();
    let mut per_kind: Vec<(String, Stats)> = Vec::new();
    let started = std::time::Instant::now();
    for kind in KINDS {
        let mut ks = Stats::new();
        for (ri, (rname, rig)) in rigs.iter().enumerate() {
            for (di, &dt) in DTS.iter().enumerate() {
                for seed in 0..2u64 {
                    let s = 1000 * ri as u64
                        + 10 * di as u64
                        + seed
                        + 7919 * KINDS.iter().position(|k| *k == kind).unwrap() as u64;
                    let mut rng = StdRng::seed_from_u64(s);
                    let steps = generate(kind, &mut rng, rig, dt, steps_for(dt));
                    // Start at neutral, or (a third of the time) at a random pose, maybe outside.
                    let start = if rng.random_bool(0.33) {
                        scaled(&direction(&mut rng), log_uniform(&mut rng, -2.0, 0.0))
                    } else {
                        Pose::NEUTRAL
                    };
                    let label = format!("{kind}/{rname}/dt={dt}/seed={s}");
                    audit(
                        rig,
                        &label,
                        dt,
                        &start,
                        &steps,
                        s.is_multiple_of(4),
                        &mut ks,
                    );
                }
            }
        }
        ks.print(kind);
        per_kind.push((kind.to_string(), ks));
    }
    for (_, ks) in &per_kind {
        stats.merge(ks);
    }
    stats.print(&format!(
        "all kinds ({:.1} s)",
        started.elapsed().as_secs_f64()
    ));
    stats.assert_hard_guarantees("all kinds");
}

/// Guarantee 4 on the same generators: no per-DOF speed or acceleration beyond the bounds
/// on any step not counted in `hard_steps`. Kept apart so a failure here does not hide the
/// hard guarantees.
#[test]
fn random_sequences_keep_the_motion_bounds_off_hard_steps() {
    let rigs = rig_variants();
    let mut total = Stats::new();
    for kind in KINDS {
        let mut ks = Stats::new();
        for (ri, (rname, rig)) in rigs.iter().enumerate().step_by(2) {
            for (di, &dt) in DTS.iter().enumerate() {
                let s = 500_000
                    + 1000 * ri as u64
                    + 10 * di as u64
                    + 7919 * KINDS.iter().position(|k| *k == kind).unwrap() as u64;
                let mut rng = StdRng::seed_from_u64(s);
                let steps = generate(kind, &mut rng, rig, dt, steps_for(dt));
                let label = format!("{kind}/{rname}/dt={dt}/seed={s}");
                audit(rig, &label, dt, &Pose::NEUTRAL, &steps, false, &mut ks);
            }
        }
        ks.print(&format!("motion bounds, {kind}"));
        total.merge(&ks);
    }
    total.print("motion bounds, all kinds");
    total.assert_motion_bounds("all kinds");
}

/// Guarantee 5: slow, smooth commands well inside the workspace (gauge below 0.3, legs
/// below 85 % of their speed limit, accelerations far below the bound), some with −0.0
/// components, pass unchanged bit for bit and are not `limited`, on every rig and step;
/// also after a reset to a pose inside.
#[test]
fn slow_commands_well_inside_pass_unchanged_bit_for_bit() {
    let rigs = rig_variants();
    let (mut steps, mut changed, mut worst_gauge) = (0usize, 0usize, 0.0f64);
    let mut first: Option<String> = None;
    for (ri, (rname, rig)) in rigs.iter().enumerate() {
        for (di, &dt) in DTS.iter().enumerate() {
            let mut rng = StdRng::seed_from_u64(77 + 100 * ri as u64 + di as u64);
            let mut lim = WorkspaceLimiter::new(rig, &Pose::NEUTRAL, dt);
            let b = lim.bounds();
            let v_leg = rig.leg_max_speed_mps.unwrap_or(1.0);
            // Sum of two sines per DOF; amplitude and frequency so speed ≤ 0.2 V and
            // accel ≤ 2 m/s².
            let comps: Vec<[(f64, f64, f64); 2]> = (0..6)
                .map(|i| {
                    std::array::from_fn(|_| {
                        let f = log_uniform(&mut rng, -1.0, 0.5);
                        let w = std::f64::consts::TAU * f;
                        let a = if rng.random_bool(0.2) {
                            0.0
                        } else {
                            (0.1 * b.speed[i] / w).min(1.0 / (w * w)) * rng.random_range(0.0..1.0)
                        };
                        (a, w, rng.random_range(0.0..6.3))
                    })
                })
                .collect();
            let n = ((2.0 / dt) as usize).min(6000);
            // An offset (the run starts with a reset to it, at rest) plus terms
            // a·(1 − cos(ω t + 0)) that start at rest too (a jump of the velocity from rest
            // is not slow motion); the sign of each term random.
            let offset: [f64; 6] = std::array::from_fn(|_| {
                if rng.random_bool(0.3) {
                    0.0
                } else {
                    rng.random_range(-0.01..0.01)
                }
            });
            let cmd = |k: usize, scale: f64| -> Pose {
                let t = k as f64 * dt;
                pose(std::array::from_fn(|i| {
                    let v: f64 = comps[i]
                        .iter()
                        .map(|(a, w, p)| {
                            a * (1.0 - (w * t).cos()) * if *p > 3.1 { -1.0 } else { 1.0 }
                        })
                        .sum::<f64>();
                    let v = (offset[i] + v) * scale;
                    if v == 0.0 { -0.0 } else { v }
                }))
            };
            // Shrink the amplitude until every command of the run has gauge < 0.3.
            let mut scale = 1.0;
            loop {
                let g = (0..n)
                    .step_by(7)
                    .map(|k| limits::gauge(rig, &cmd(k, scale)))
                    .fold(0.0, f64::max);
                if g < 0.29 {
                    worst_gauge = worst_gauge.max(g);
                    break;
                }
                scale *= 0.7;
            }
            lim.reset(rig, &cmd(0, scale));
            let mut last_l = limits::check(rig, &cmd(0, scale)).unwrap();
            for k in 1..n {
                let c = cmd(k, scale);
                let out = lim.apply(rig, &c);
                let l = limits::check(rig, &c).unwrap();
                let leg_share =
                    (0..6).map(|i| (l[i] - last_l[i]).abs()).fold(0.0, f64::max) / (v_leg * dt);
                last_l = l;
                assert!(leg_share < 0.85, "test command too fast: {leg_share}");
                steps += 1;
                if out.limited || bits(&out.pose) != bits(&c) {
                    changed += 1;
                    if first.is_none() {
                        first = Some(format!("{rname} dt={dt} k={k}: {c:?} -> {:?}", out.pose));
                    }
                }
            }
            assert_eq!(lim.hard_steps, 0);
        }
    }
    eprintln!(
        "== pass-through: {steps} steps, {changed} changed, largest gauge {worst_gauge:.3} {}",
        first.clone().unwrap_or_default()
    );
    assert_eq!(changed, 0, "{first:?}");
}

/// Guarantee 3: a non-finite command holds the last target: after a slow command inside
/// the knee, a run of NaN (or ±inf) commands brings the pose to rest on that command.
#[test]
fn a_non_finite_command_holds_the_last_target() {
    let rig = Rig::load("default").unwrap();
    let mut worst = 0.0f64;
    for &dt in &DTS {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for axis in 0..6 {
                let mut lim = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
                let mut last = Pose::NEUTRAL;
                let n = (0.5 / dt) as usize;
                for k in 0..n {
                    let t = k as f64 * dt;
                    last = Pose {
                        x_m: 0.02 * (3.0 * t).sin(),
                        pitch_rad: 0.03 * (2.0 * t).sin(),
                        ..Pose::NEUTRAL
                    };
                    lim.apply(&rig, &last);
                }
                let mut bad_cmd = last.to_array();
                bad_cmd[axis] = bad;
                let mut out = lim.apply(&rig, &pose(bad_cmd));
                for _ in 0..(3.0 / dt) as usize {
                    out = lim.apply(&rig, &pose(bad_cmd));
                    assert!(out.pose.is_finite() && out.limited);
                }
                let err = out
                    .pose
                    .to_array()
                    .iter()
                    .zip(last.to_array())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                worst = worst.max(err);
                assert!(
                    err < 1e-9,
                    "dt {dt} {bad} on {axis}: held {:?} not {last:?}",
                    out.pose
                );
                assert_eq!(lim.hard_steps, 0);
            }
        }
    }
    eprintln!("== non-finite hold: worst distance from the last target after 3 s {worst:.3e}");
}

/// Stage 1's own promise (module doc: "`σ < 1 − ε`, so `U(r) < 1` and every check passes
/// for any command however far out"): the soft-saturated target of random and extreme
/// commands has usage below 1. Reported, and asserted.
#[test]
fn soft_saturation_keeps_any_command_inside() {
    let rigs = rig_variants();
    let mut rng = StdRng::seed_from_u64(4242);
    let (mut tried, mut bad) = (0usize, 0usize);
    let mut examples = vec![];
    for (rname, rig) in &rigs {
        for k in 0..3000 {
            let c = match k % 3 {
                0 => scaled(&direction(&mut rng), log_uniform(&mut rng, -2.0, 3.0)),
                1 => scaled(
                    &sparse_direction(&mut rng),
                    log_uniform(&mut rng, -1.0, 1.0),
                ),
                _ => {
                    let mut v = [0.0; 6];
                    v[rng.random_range(3..6)] = rng.random_range(-7.0..7.0);
                    pose(v)
                }
            };
            tried += 1;
            let s = limits::soft_saturate(rig, &c);
            let u = limits::usage(rig, &s);
            if u.is_nan() || u >= 1.0 {
                bad += 1;
                if examples.len() < 8 {
                    examples.push(format!(
                        "{rname}: command {:?} -> target usage {u:.3} gauge {:.3}",
                        c.to_array(),
                        limits::gauge(rig, &c)
                    ));
                }
            }
        }
    }
    eprintln!("== soft saturation: {tried} commands, {bad} with target usage >= 1");
    for e in &examples {
        eprintln!("   ! {e}");
    }
    assert_eq!(bad, 0);
}

/// Guarantee 4 against stage 2's smooth leg-speed saturation, with simple commands: from
/// rest at neutral, a ramp along one to three DOFs at a constant acceleration within the
/// bound (10 to 29 m/s² or rad/s²) up to a constant speed within the per-DOF bound, so the
/// legs need more than their limit and the step is scaled; single jumps; a jump out and
/// back. Asserts that the only steps beyond the per-DOF acceleration bound are those where
/// the leg-speed saturation acts, and reports their worst share of the bound and the first
/// such sequence; here none may (the out-and-back jump at 0.1 ms steps braked at 2.95 times
/// the bound when the leg-speed stage scaled the whole step toward the last pose).
#[test]
fn leg_speed_saturation_is_the_only_stage_beyond_the_acceleration_bound() {
    let rig = Rig::load("default").unwrap();
    let mut stats = Stats::new();
    let mut repro = None;
    let dirs: [&[usize]; 7] = [
        &[0],
        &[2],
        &[0, 1],
        &[0, 2],
        &[0, 1, 2],
        &[2, 4],
        &[3, 4, 5],
    ];
    for &dt in &[1e-4, 1e-3, 0.01] {
        for dofs in dirs {
            for accel in [10.0, 20.0, 29.0] {
                for share in [0.6, 0.9, 0.99] {
                    let lim = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
                    let b = lim.bounds();
                    let n = ((0.25 / dt) as usize).max(30);
                    let cmds: Vec<Step> = (0..n)
                        .map(|k| {
                            let t = (k + 1) as f64 * dt;
                            let mut v = [0.0; 6];
                            for &i in dofs {
                                let vmax = share * b.speed[i];
                                let t_ramp = vmax / accel;
                                v[i] = if t < t_ramp {
                                    0.5 * accel * t * t
                                } else {
                                    0.5 * accel * t_ramp * t_ramp + vmax * (t - t_ramp)
                                };
                            }
                            Step::Cmd(pose(v))
                        })
                        .collect();
                    let before = stats.accel_over;
                    let label = format!("ramp dt={dt} dofs={dofs:?} accel={accel} speed={share}·V");
                    audit(&rig, &label, dt, &Pose::NEUTRAL, &cmds, false, &mut stats);
                    if stats.accel_over > before && repro.is_none() {
                        repro = Some(label);
                    }
                }
            }
        }
    }
    // Single jumps from neutral to a pose held 0.5 s (the catch-up law, then the legs).
    for &dt in &[1e-4, 1e-3, 0.01] {
        for target in [
            [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.05, 0.05, 0.05, 0.0, 0.0, 0.0],
            [0.05, -0.03, 0.04, 0.05, -0.05, 0.05],
            [0.0, 0.0, 0.0, 0.1, 0.1, 0.1],
        ] {
            let n = (0.5 / dt) as usize;
            let cmds = vec![Step::Cmd(pose(target)); n];
            let before = stats.accel_over;
            let label = format!("jump dt={dt} to {target:?}");
            audit(&rig, &label, dt, &Pose::NEUTRAL, &cmds, false, &mut stats);
            if stats.accel_over > before && repro.is_none() {
                repro = Some(label);
            }
        }
    }
    // Out and back: a jump to a far pose (stage 1 saturates it), held 10 ms, then back to
    // neutral (found by the random `jumps` generator, seed 507919, then simplified): the
    // catch-up reverses every DOF at the bound while the legs are saturated.
    let far = pose([0.157, 0.132, 0.103, -0.526, 0.242, -0.166]);
    for &dt in &[1e-4, 1e-3] {
        let hold = (0.01 / dt) as usize;
        let mut cmds = vec![Step::Cmd(Pose::NEUTRAL); 10];
        cmds.extend(vec![Step::Cmd(far); hold]);
        cmds.extend(vec![Step::Cmd(Pose::NEUTRAL); (0.05 / dt) as usize]);
        let before = stats.accel_over;
        let label = format!(
            "out-and-back dt={dt}: neutral ×10, {:?} ×{hold}, then neutral",
            far.to_array()
        );
        audit(&rig, &label, dt, &Pose::NEUTRAL, &cmds, false, &mut stats);
        if stats.accel_over > before {
            eprintln!("   beyond the bound: {label}");
        }
    }
    stats.print("leg-speed ramps and single jumps");
    eprintln!("   first sequence beyond the bound: {repro:?}");
    stats.assert_hard_guarantees("leg-speed ramps");
    stats.assert_motion_bounds("leg-speed ramps");
    assert_eq!(
        stats.accel_over_leg_stage, 0,
        "leg-speed ramps: the leg-speed stage braked a DOF beyond its bound"
    );
}
