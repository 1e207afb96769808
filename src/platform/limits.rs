//! Workspace checks and the limiter that keeps every command inside them without false cues.
//!
//! Checks (reference sheet §5.4): each leg within `[min + margin, max − margin]`; base joint
//! angle from vertical below its limit; top joint deviation from perpendicular to its radial
//! direction below its limit; optionally leg speed below `leg_max_speed_mps`.
//!
//! # The limiter's law
//!
//! The limiter never clips legs one by one (that distorts the pose), and it never lets the
//! pose jump: a jump of the pose, or of its velocity, is a one-step spike of the specific
//! force felt at the head ([`super::felt`]). It runs three stages each step, the command `c`
//! (pose relative to neutral, m and rad) in, the pose `q` let through out:
//!
//! 1. **Soft saturation toward neutral along the command's own direction** (smooth; its only
//!    state is a filtered rate of the gauge, below).
//!    A smooth workspace usage `U(q) = (1/β)·ln Σⱼ exp(β·gⱼ(q))` (dimensionless, `β` =
//!    [`SHARPNESS`]) over the normalised constraints, each `gⱼ ≤ 1` exactly when it holds:
//!    leg length `±(Lᵢ − L_mid)/h` with `L_mid` mid-stroke and `h` half the stroke less the
//!    margin; base joint `(1 − cos αᵢ)/(1 − cos α_max)`; top joint `cos²γᵢ / sin²γ_max` with
//!    `cos γᵢ` the cosine between the leg and its joint's radial direction. The log-sum-exp is
//!    at least the largest `gⱼ`, so `U ≤ 1` implies every check passes, and unlike that
//!    maximum it has no kinks where the binding constraint changes. The command's gauge is
//!    `ρ(c) = 1/s*` with `s*` the first scale where `U(s*·c) = 1` (by bisection): `ρ < 1`
//!    inside the smooth workspace, `ρ = 1` on its boundary; the ray is cut where its largest
//!    angle reaches [`ANGLE_REACH_RAD`] (π/2), that end counted as outside, since the
//!    constraints are trigonometric and a ray scaled far enough wraps round to poses that
//!    pass (a roll of 2π is neutral). The target is
//!    `r = c·σ_w(ρ)/ρ` with the band `w` and the knee `1 − w`:
//!    `σ_w(ρ) = ρ` for `ρ ≤ 1 − w`, `σ_w(ρ) = (1 − w) + (w − ε)·tanh((ρ − 1 + w)/(w − ε))`
//!    beyond, `ε` = [`SATURATION_GAP`]: the identity inside the knee, `C²` at the knee
//!    (`tanh″(0) = 0`, so the felt force is continuous there), and `σ < 1 − ε`, so `U(r) < 1`
//!    and every check passes for any command however far out, with room for stage 2's small
//!    lag behind a target that slides along the boundary (with `ε = 0` the target sat on the
//!    boundary and that lag made the last resort act). `σ′ ≤ 1`: along the ray the target
//!    never moves faster than the command (across it, it can: where the ray grazes the
//!    boundary near a corner, the gauge dips and the target runs toward the command and back,
//!    80 rad/s² of roll in `keyboard-push-left`; see the README). The band widens with how
//!    fast the gauge grows, so a command racing outward is braked over more of the stroke:
//!    `w = w_min + (w_max − w_min)·tanh(u²/(2 a_ρ (w_max − w_min)))` with `u` the gauge's
//!    rate `dρ/dt` (1/s) through two cascaded first-order low-passes of [`RATE_TIME_S`] each,
//!    negative values counted as 0 ([`BAND_MIN`] 0.15, so the knee [`KNEE`] is 0.85 for a
//!    slow command; [`BAND_MAX`] 0.8; [`BAND_BRAKE`] `a_ρ` = 10 /s²; 20 ms filters).
//! 2. **Bounded velocity and acceleration per DOF** (state: the last pose and its velocity
//!    `v = (qₖ − qₖ₋₁)/Δt`). When landing on the target this step needs at most the
//!    [`MotionBounds`] (`|(r − q)/Δt| ≤ V`, `|((r − q)/Δt − v)/Δt| ≤ A`, `A` =
//!    [`ACCEL_BOUND`] 30 m/s² or rad/s², `V` the leg speed limit, over the top-joint radius
//!    for rotations) the pose is the target exactly. Otherwise (a command that jumps, a
//!    non-finite one that is held, a gap left by the leg-speed limit) each DOF closes the
//!    lag `e = rₖ₋₁ − q` behind the target's last position (the gap left after a step at the
//!    target's own velocity) with `v_des = ṙ + sign(e)·min(√(A_c·|e|), |e|/τ_p)` (`ṙ` the
//!    target's velocity, `A_c` = [`CATCH_UP_ACCEL`] 3 m/s², the braking parabola far out and a linear
//!    law of `τ_p` = 20 ms near the target, so it does not chatter), `v_des` clamped to
//!    `±V`, the acceleration `a_r + (v_des − v − a_r·Δt)/max(Δt, τ_v)` (`τ_v` = 5 ms)
//!    clamped to `±A`. `a_r = (ṙₖ − ṙₖ₋₁)/Δt` is the target's own acceleration over the
//!    step, fed forward (0 where `|a_r|` exceeds [`FEED_FORWARD_ACCEL`] 10 m/s², a jump,
//!    and while a held target stands in for a non-finite command and two steps after): the
//!    loop acts on the velocity relative to the target, so a DOF that leaves the target
//!    keeps the target's acceleration instead of dropping to `Δt/τ_v` of it in one step.
//!    The feed-forward may not carry the new velocity beyond `±V` or beyond where the loop
//!    without it would (`A` taking precedence).
//!    A DOF that was closing a gap lands again only when that step's acceleration is within
//!    [`LANDING_ACCEL`] 0.1 m/s² of the target's own (landing at `A` was a one-step felt
//!    spike of up to 30 m/s²), and within `A` (a target that itself jumps is not followed).
//!    Then the leg speed, smoothly: with `s` the fastest leg's speed over
//!    `leg_max_speed_mps` for the step, the step is scaled by `σ(s)/s` (the saturation of
//!    stage 1 with the knee [`SPEED_KNEE`] 0.85), so legs below 85 % of their limit are
//!    untouched and the others slow toward it without the velocity jump that clipping at
//!    the limit made. A step that still moves a leg too fast (the legs are not linear in
//!    the pose) is shortened to the limit. Scaling the whole step would change every DOF's
//!    velocity by the same share, for a fast DOF a harder brake than `A` (up to 2.95 `A`
//!    measured for a hostile jump out and back at 0.1 ms steps), so each DOF's scaled step
//!    is clamped to within `A·Δt²` of its coasting step `v·Δt`, and the shortening goes
//!    from the coasting step toward the proposal (toward the last pose only where coasting
//!    itself moves a leg too fast). The legs' limit is the rig's own and takes precedence
//!    there: in `tests/limiter_hostile.rs`, 27 of 969,600 hostile steps exceed `A`, by at
//!    most 11 %, and 6 of the 242,400 of its motion-bound test, by at most 25 % (52,068 and
//!    16,508, by up to 2.95 `A`, before the clamp).
//! 3. **Hard guarantee**: the pose let through must pass [`check`] and the leg speed limit.
//!    Should stage 2 propose one that does not (the DOFs closing their gaps at different
//!    rates take a path that can leave a non-convex workspace), it is tried once more with
//!    the joint catch-up: the lag as one vector (rotations weighted by the largest top-joint
//!    radius) closed by the braking law of its length along a straight line, counted in
//!    [`WorkspaceLimiter::joint_steps`]. Should that fail too, the old law acts as a last resort:
//!    scale toward neutral by bisection, then shorten the step from the last pose by
//!    bisection until no leg moves faster than `leg_max_speed_mps`. Those steps are counted
//!    apart ([`WorkspaceLimiter::hard_steps`]).
//!
//! A non-finite command holds the last target (stage 2 brings the pose to rest there). A step
//! is `limited` when the pose let through differs from the command.
//!
//! Cost: a command so near neutral that [`super::neutral_reach`]'s conservative bound puts
//! every constraint of `c/(1 − w_max)` below `1 − ln 24/β` has the stage-1 gauge `1 − w_max`
//! without evaluating the constraints; so has a command whose scaled pose is near enough the
//! last one at which they were evaluated that a bound on their growth keeps them there (the
//! anchor, `KneeAnchor`: in a trimmed flight with `classical` they are evaluated on about 3 %
//! of the steps instead of every step); and a pose that bound puts inside every joint-angle
//! limit is checked for its leg lengths only. All give the same result as the full test.
//! Beyond the lowest knee the gauge's root is tracked from step to step (`tracked_gauge`:
//! predicted from the last two roots, bracketed next to the prediction, closed by a guarded
//! secant step: about 4 evaluations of `U` instead of the 13 of a search from `[0, s_max]`);
//! it may differ from the full search's by that search's own bracket (2⁻⁴⁰ relative).

use super::geometry::Rig;
use super::kinematics::leg_vectors_with_rotation;
use super::neutral_reach::NeutralReach;
use crate::frames::{EulerTrig, Pose, PoseTrig};

/// Why a pose is outside the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// A pose component is NaN or infinite.
    NotFinite,
    /// Leg (0-based) length (m).
    LegLength(usize, f64),
    /// Leg (0-based) base joint angle from vertical (rad).
    BaseJoint(usize, f64),
    /// Leg (0-based) top joint deviation from perpendicular (rad).
    TopJoint(usize, f64),
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Violation::NotFinite => write!(f, "pose is not finite"),
            Violation::LegLength(i, l) => {
                write!(f, "leg {} length {l:.4} m outside its limits", i + 1)
            }
            Violation::BaseJoint(i, a) => write!(
                f,
                "leg {} base joint angle {:.1} deg",
                i + 1,
                a.to_degrees()
            ),
            Violation::TopJoint(i, a) => {
                write!(f, "leg {} top joint angle {:.1} deg", i + 1, a.to_degrees())
            }
        }
    }
}

/// Leg lengths of a pose inside the workspace, or the first violation. Angles are compared
/// through their cosine/sine, so the check needs no inverse trigonometry.
pub fn check(rig: &Rig, pose: &Pose) -> Result<[f64; 6], Violation> {
    if !pose.is_finite() {
        return Err(Violation::NotFinite);
    }
    let r = pose.rotation();
    check_with_rotation(rig, pose, &r, true)
}

/// [`check`], skipping the joint angles (they pass) when `pose` is within `joints` (a reach
/// at level 1, see [`super::neutral_reach`]); the same result.
/// Also returns the sines and cosines of the pose's angles (computed on the way, or taken from
/// `known` where it holds them for these angles).
fn check_near_neutral(
    rig: &Rig,
    pose: &Pose,
    joints: &NeutralReach,
    known: Option<&PoseTrig>,
) -> Result<([f64; 6], EulerTrig), Violation> {
    if !pose.is_finite() {
        return Err(Violation::NotFinite);
    }
    let trig = known.map_or_else(|| pose.trig(), |k| k.trig_for(pose));
    let joint_angles = !joints.contains_scaled(pose, 1.0);
    check_with_rotation(rig, pose, &trig.rotation(), joint_angles).map(|l| (l, trig))
}

/// [`check`] of a finite pose with its rotation `r` (`pose.rotation()`); the joint angles
/// only where `joint_angles` is set.
fn check_with_rotation(
    rig: &Rig,
    pose: &Pose,
    r: &nalgebra::Matrix3<f64>,
    joint_angles: bool,
) -> Result<[f64; 6], Violation> {
    let legs = leg_vectors_with_rotation(rig, pose, r);
    let (min, max) = (
        rig.leg_min_m + rig.leg_margin_m,
        rig.leg_max_m - rig.leg_margin_m,
    );
    // The limits' cosine and sine, only where the angles are checked (a hot path skips them).
    let (cos_base_max, sin_top_max) = if joint_angles {
        (
            rig.base_joint_max_angle_rad.cos(),
            rig.top_joint_max_angle_rad.sin(),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    let mut lengths = [0.0; 6];
    for (i, l) in legs.iter().enumerate() {
        let len = l.norm();
        lengths[i] = len;
        if !(min..=max).contains(&len) {
            return Err(Violation::LegLength(i, len));
        }
        if !joint_angles {
            continue;
        }
        // Base frame z is down; the leg points up from the base joint (negative z).
        let cos_from_vertical = -l.z / len;
        if cos_from_vertical < cos_base_max {
            return Err(Violation::BaseJoint(
                i,
                cos_from_vertical.clamp(-1.0, 1.0).acos(),
            ));
        }
        // Deviation from perpendicular to the radial direction: |asin(cos(leg, radial))|.
        let radial = r * rig.top_joints_m[i];
        let radial_len = radial.norm();
        if radial_len > 1e-9 {
            let cos = l.dot(&radial) / (len * radial_len);
            if cos.abs() > sin_top_max {
                return Err(Violation::TopJoint(i, cos.clamp(-1.0, 1.0).asin().abs()));
            }
        }
    }
    Ok(lengths)
}

/// Result of limiting one command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limited {
    /// The pose let through, relative to neutral, base frame.
    pub pose: Pose,
    /// Its six leg lengths (m).
    pub lengths_m: [f64; 6],
    /// True when the command was changed.
    pub limited: bool,
    /// Sines and cosines of the pose's angles (for its rotation and rate transform).
    pub trig: EulerTrig,
}

/// Largest `s ∈ [0, 1]` with `check(lerp(from, to, s))` passing, `from` feasible.
fn bisect(
    rig: &Rig,
    from: &Pose,
    to: &Pose,
    ok: impl Fn(&Pose, &[f64; 6]) -> bool,
) -> (Pose, [f64; 6]) {
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut best = (*from, check(rig, from).unwrap_or([rig.leg_min_m; 6]));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        let p = Pose::lerp(*from, *to, mid);
        match check(rig, &p) {
            Ok(l) if ok(&p, &l) => {
                lo = mid;
                best = (p, l);
            }
            _ => hi = mid,
        }
    }
    best
}

/// Knee `ρ₀` of the soft saturation while the command's gauge is not growing fast: commands
/// whose gauge is at most this pass unchanged. The band `w = 1 − ρ₀` beyond it widens with
/// the gauge's growth rate (see [`band`]).
pub const KNEE: f64 = 1.0 - BAND_MIN;

/// Narrowest band of the soft saturation (gauge units).
pub const BAND_MIN: f64 = 0.15;

/// Widest band of the soft saturation (gauge units): the knee never moves below `1 − w_max`.
pub const BAND_MAX: f64 = 0.8;

/// Gauge deceleration the band is sized for (1/s²): `w = w_min + u²/(2 a_ρ)` for a gauge
/// growing at `u` (1/s), saturated smoothly at `w_max`.
pub const BAND_BRAKE: f64 = 10.0;

/// Time constant of each of the two cascaded low-pass filters on the gauge's growth rate (s).
pub const RATE_TIME_S: f64 = 0.02;

/// Band width `w(u) = w_min + (w_max − w_min)·tanh(u²/(2 a_ρ (w_max − w_min)))` for a
/// filtered gauge growth rate `u` (1/s): about `w_min + u²/(2 a_ρ)`, the distance in which
/// the gauge stops from `u` at `a_ρ`, and never wider than `w_max`.
pub fn band(rate_per_s: f64) -> f64 {
    let span = BAND_MAX - BAND_MIN;
    BAND_MIN + span * (rate_per_s * rate_per_s / (2.0 * BAND_BRAKE * span)).tanh()
}

/// Sharpness `β` of the log-sum-exp workspace usage (1/unit of normalised constraint). The
/// usage exceeds the largest constraint by at most `ln 24 / β` ≈ 0.16, and where two
/// constraints meet it rounds the corner over about `1/β` of each: a target pushed along a
/// corner turns with it, and the sharper the corner the harder (β = 40 gave one-step felt
/// bumps of 9 m/s² in `keyboard-dive-turn`, 20 about 2.5).
pub const SHARPNESS: f64 = 20.0;

/// Gap `ε` (gauge units) the soft saturation keeps from the boundary: `σ < 1 − ε`.
pub const SATURATION_GAP: f64 = 0.02;

/// `U − 1` taken at the end of a ray cut at [`ANGLE_REACH_RAD`] where `U` is below 1 there.
const CUT_END_EXCESS: f64 = 1e-3;

/// Most evaluations of the gauge's root finding (it stops at a bracket of 2⁻⁴⁰ relative,
/// usually within a dozen).
const GAUGE_STEPS: usize = 60;

/// The 24 normalised constraints `gⱼ(q)` of the module's law (each `≤ 1` exactly when it
/// holds), or `None` for a non-finite pose.
fn constraints(rig: &Rig, pose: &Pose) -> Option<[f64; 24]> {
    if !pose.is_finite() {
        return None;
    }
    let r = pose.rotation();
    let legs = leg_vectors_with_rotation(rig, pose, &r);
    let mid = 0.5 * (rig.leg_min_m + rig.leg_max_m);
    let inv_half = 1.0 / (0.5 * (rig.leg_max_m - rig.leg_min_m) - rig.leg_margin_m);
    let inv_base_den = 1.0 / (1.0 - rig.base_joint_max_angle_rad.cos());
    let inv_top_den = 1.0 / rig.top_joint_max_angle_rad.sin().powi(2);
    let mut g = [0.0f64; 24];
    for (i, l) in legs.iter().enumerate() {
        let len = l.norm();
        g[4 * i] = (len - mid) * inv_half;
        g[4 * i + 1] = -g[4 * i];
        g[4 * i + 2] = (1.0 + l.z / len) * inv_base_den;
        let radial = r * rig.top_joints_m[i];
        let radial_len = radial.norm();
        g[4 * i + 3] = if radial_len > 1e-9 {
            (l.dot(&radial) / (len * radial_len)).powi(2) * inv_top_den
        } else {
            0.0
        };
    }
    Some(g)
}

/// The largest normalised constraint `max gⱼ(q)` (infinite for a non-finite pose).
#[cfg(test)]
pub(crate) fn largest_constraint(rig: &Rig, pose: &Pose) -> f64 {
    constraints(rig, pose).map_or(f64::INFINITY, |g| {
        g.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    })
}

/// Terms of the log-sum-exp this far below the largest (`β·(gⱼ − g_max)`) add less than
/// `24·e⁻³⁶ ≈ 6·10⁻¹⁵` to the sum and are skipped (round-off).
const NEGLIGIBLE_EXPONENT: f64 = -36.0;

/// `U = (1/β)·ln Σⱼ exp(β·gⱼ)` of the constraints, computed about the largest.
fn log_sum_exp(g: &[f64; 24]) -> f64 {
    let top = g.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return f64::INFINITY;
    }
    let sum: f64 = g
        .iter()
        .map(|v| SHARPNESS * (v - top))
        .filter(|&e| e > NEGLIGIBLE_EXPONENT)
        .map(f64::exp)
        .sum();
    top + sum.ln() / SHARPNESS
}

/// Smooth workspace usage `U(q) = (1/β)·ln Σⱼ exp(β·gⱼ(q))` (dimensionless): `U ≤ 1`
/// implies [`check`] passes (see the module's law). Infinite for a non-finite pose.
pub fn usage(rig: &Rig, pose: &Pose) -> f64 {
    constraints(rig, pose).map_or(f64::INFINITY, |g| log_sum_exp(&g))
}

/// Whether `U(pose) < 1`, without the exponentials when the largest constraint is so far
/// inside that the log-sum-exp (at most `g_max + ln 24/β`) cannot reach 1.
fn usage_below_one(rig: &Rig, pose: &Pose) -> bool {
    constraints(rig, pose).is_some_and(|g| {
        let top = g.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        below_one(&g, top)
    })
}

/// Whether `U < 1` for the constraints `g` whose largest is `top`: without the exponentials
/// where `top + ln 24/β < 1`.
fn below_one(g: &[f64; 24], top: f64) -> bool {
    top + LN_CONSTRAINT_COUNT / SHARPNESS < 1.0 || log_sum_exp(g) < 1.0
}

/// `ln 24`: the log-sum-exp over the 24 constraints exceeds the largest by at most this/β.
const LN_CONSTRAINT_COUNT: f64 = 3.178_053_830_347_945_6;

/// Smallest gauge the bisection resolves: below it (`U(c/ρ_min) < 1`) the gauge is taken as
/// `ρ_min`. It is the lowest knee `1 − w_max`, the floor of stage 1's gauge: with a higher
/// floor the stage-1 gauge would jump from the knee to it as a command crossed the knee.
const GAUGE_MIN: f64 = 1.0 - BAND_MAX;

/// Largest angle (rad) along a command's ray that stage 1's gauge looks at: the
/// constraints are trigonometric, so a ray scaled far enough wraps round (a roll of 2π is
/// neutral again) and would look feasible; no Stewart platform tilts a quarter turn, so
/// the ray is cut at π/2 and its end counted as outside.
pub const ANGLE_REACH_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// The largest |angle| of a pose (rad).
fn largest_angle(c: &Pose) -> f64 {
    c.roll_rad.abs().max(c.pitch_rad.abs()).max(c.yaw_rad.abs())
}

/// Whether `c` is inside `knee` (`U(c/knee) < 1`, so `ρ(c) < knee` when `U` grows along
/// rays); never when `c/knee` turns beyond [`ANGLE_REACH_RAD`].
fn inside_knee(rig: &Rig, c: &Pose, knee: f64) -> bool {
    largest_angle(c) <= ANGLE_REACH_RAD * knee
        && usage_below_one(rig, &Pose::lerp(Pose::NEUTRAL, *c, 1.0 / knee))
}

/// The gauge `ρ(c) = 1/s*`, `U(s*·c) = 1`, on `[0, 1/ρ_min]`: at least `GAUGE_MIN`;
/// infinite when even neutral has `U ≥ 1` (a rig with no smooth workspace). The root is
/// bracketed and found by the Illinois variant of false position (superlinear, about a
/// dozen evaluations of `U` where bisection took 50), to a bracket of 2⁻⁴⁰ relative, and
/// the feasible end of the bracket is returned, so `U(c/ρ) < 1` as before. The ray ends
/// where its largest angle reaches [`ANGLE_REACH_RAD`], that end counted as outside, so the
/// gauge is at least `max|angle|/ANGLE_REACH_RAD` (no command aliases through 2π).
pub fn gauge(rig: &Rig, c: &Pose) -> f64 {
    let hi0 = (1.0 / GAUGE_MIN).min(ANGLE_REACH_RAD / largest_angle(c));
    let cut = hi0 < 1.0 / GAUGE_MIN;
    let f = |s: f64| usage(rig, &Pose::lerp(Pose::NEUTRAL, *c, s)) - 1.0;
    let mut f_hi = f(hi0);
    if f_hi < 0.0 {
        if !cut {
            return GAUGE_MIN;
        }
        // The end of a cut ray counts as outside: a small positive value for the secant.
        f_hi = CUT_END_EXCESS;
    }
    let f_lo = f(0.0);
    if f_lo >= 0.0 {
        return f64::INFINITY;
    }
    gauge_of_root(illinois(f, (0.0, f_lo), (hi0, f_hi)))
}

/// The gauge `1/a` of the root search's feasible end `a` (infinite for `a ≤ 0`).
fn gauge_of_root(a: f64) -> f64 {
    if a > 0.0 { 1.0 / a } else { f64::INFINITY }
}

/// The Illinois variant of false position on the bracket `[a, b]` with `f(a) < 0 ≤ f(b)`,
/// to a bracket of 2⁻⁴⁰ relative (at most [`GAUGE_STEPS`] evaluations of `f`); returns its
/// feasible end `a`.
fn illinois(f: impl Fn(f64) -> f64, lower: Sample, upper: Sample) -> f64 {
    // `fa`, `fb` are the (Illinois-scaled) values at the ends.
    let ((mut a, mut fa), (mut b, mut fb)) = (lower, upper);
    let mut kept = 0i8;
    for _ in 0..GAUGE_STEPS {
        if b - a <= b * f64::EPSILON * 4096.0 {
            break;
        }
        let secant = (a * fb - b * fa) / (fb - fa);
        let s = if secant > a && secant < b && fb.is_finite() {
            secant
        } else {
            0.5 * (a + b)
        };
        let fs = f(s);
        if fs < 0.0 {
            a = s;
            fa = fs;
            if kept == 1 {
                fb *= 0.5;
            }
            kept = 1;
        } else {
            b = s;
            fb = fs;
            if kept == -1 {
                fa *= 0.5;
            }
            kept = -1;
        }
    }
    a
}

/// A point of a root search and the function's value there.
type Sample = (f64, f64);

/// One secant step inside the bracket `[a, b]` (`f(a) < 0 ≤ f(b)`) and a probe half the
/// root search's final bracket (2⁻⁴¹ relative) beyond it, toward the root: where the secant
/// landed that close (a tight bracket of a smooth `f`), the root's feasible end, in two
/// evaluations; otherwise the tighter bracket, for [`illinois`].
fn guarded_secant(
    f: &impl Fn(f64) -> f64,
    (a, fa): Sample,
    (b, fb): Sample,
) -> Result<f64, (Sample, Sample)> {
    let x = (a * fb - b * fa) / (fb - fa);
    if !(x > a && x < b) {
        return Err(((a, fa), (b, fb)));
    }
    let fx = f(x);
    let half_final = x * f64::EPSILON * 2048.0;
    if fx < 0.0 {
        let y = x + half_final;
        if y >= b {
            return Err(((x, fx), (b, fb)));
        }
        let fy = f(y);
        if fy >= 0.0 {
            Ok(x)
        } else {
            Err(((y, fy), (b, fb)))
        }
    } else {
        let y = x - half_final;
        if y <= a {
            return Err(((a, fa), (x, fx)));
        }
        let fy = f(y);
        if fy < 0.0 {
            Ok(y)
        } else {
            Err(((a, fa), (y, fy)))
        }
    }
}

/// Smallest and largest first probe distance while tracking a moving root (relative to it).
const TRACK_STEP_RANGE: (f64, f64) = (1e-12, 1e-2);

/// Growth of the probe's distance per probe while tracking a moving root.
const TRACK_GROWTH: f64 = 16.0;

/// Probes after which tracking gives up for the full search.
const TRACK_PROBES: usize = 12;

/// The gauge's root over the last steps, for [`tracked_gauge`].
#[derive(Debug, Clone, Copy)]
struct GaugeTrack {
    /// The roots `s = 1/ρ` at the last two steps (NaN where that step's gauge came from no
    /// root search).
    roots: [f64; 2],
    /// First probe distance (relative to the predicted root): twice the last prediction's
    /// error.
    step: f64,
}

impl GaugeTrack {
    const LOST: GaugeTrack = GaugeTrack {
        roots: [f64::NAN; 2],
        step: TRACK_STEP_RANGE.1,
    };
}

/// [`gauge`] of `c`, tracking the root found at the last steps: predicted as `2s₁ − s₂`
/// (or `s₁`), bracketed by probes outward from there that start at twice the last
/// prediction's error and grow ×[`TRACK_GROWTH`], and closed by a [`guarded_secant`] step
/// (the same Illinois iteration where that does not close it): about 4 evaluations of `U`
/// where the full search from `[0, s_max]` takes about 13. The result keeps the full
/// search's contract (`U(c/ρ) < 1`, a bracket of 2⁻⁴⁰ relative, never below `GAUGE_MIN` nor
/// past the ray's cut) and falls back to it where the prediction is not strictly inside the
/// ray's range or no bracket is found; it may differ from it by that bracket. That assumes
/// `U` crosses 1 once along the ray: where it crossed more than once, the track would follow
/// the crossing next to its prediction and the full search whichever its iteration met (a
/// hostile search of 32,000 rays on the test rigs found none that does; a pose either choice
/// let outside would still be caught by stage 3). Returns the gauge and the track for the
/// next step.
fn tracked_gauge(rig: &Rig, c: &Pose, track: GaugeTrack) -> (f64, GaugeTrack) {
    let cold = || {
        let g = gauge(rig, c);
        let s = 1.0 / g;
        let root = if s.is_finite() && s > 0.0 && g > GAUGE_MIN {
            s
        } else {
            f64::NAN
        };
        (
            g,
            GaugeTrack {
                roots: [root, track.roots[0]],
                step: TRACK_STEP_RANGE.1,
            },
        )
    };
    let hi0 = (1.0 / GAUGE_MIN).min(ANGLE_REACH_RAD / largest_angle(c));
    let [s1, s2] = track.roots;
    if !(s1.is_finite() && s1 > 0.0 && s1 < hi0) {
        return cold();
    }
    let predicted = if s2.is_finite() { 2.0 * s1 - s2 } else { s1 };
    let start = if predicted > 0.0 && predicted < hi0 {
        predicted
    } else {
        s1
    };
    let f = |s: f64| usage(rig, &Pose::lerp(Pose::NEUTRAL, *c, s)) - 1.0;
    let (mut s, mut fs) = (start, f(start));
    // U grows along the ray through the root: below it f < 0, so the root lies outward.
    let outward = fs < 0.0;
    let mut step = start * track.step.clamp(TRACK_STEP_RANGE.0, TRACK_STEP_RANGE.1);
    for _ in 0..TRACK_PROBES {
        let probe = if outward { s + step } else { s - step };
        if !(probe > 0.0 && probe < hi0) {
            break;
        }
        let fp = f(probe);
        if (fp < 0.0) != outward {
            let (lower, upper) = if outward {
                ((s, fs), (probe, fp))
            } else {
                ((probe, fp), (s, fs))
            };
            let a = match guarded_secant(&f, lower, upper) {
                Ok(a) => a,
                Err((lower, upper)) => illinois(f, lower, upper),
            };
            let next = GaugeTrack {
                roots: [a, s1],
                step: 2.0 * (a - start).abs() / start,
            };
            return (gauge_of_root(a), next);
        }
        (s, fs) = (probe, fp);
        step *= TRACK_GROWTH;
    }
    cold()
}

/// The soft saturation `σ(ρ)` for the band `w`: identity to the knee `1 − w`,
/// `(1 − w) + (w − ε)·tanh((ρ − 1 + w)/(w − ε))` beyond (`ε` = [`SATURATION_GAP`]); `C²`,
/// increasing, below `1 − ε`.
pub fn saturation(rho: f64, width: f64) -> f64 {
    let knee = 1.0 - width;
    let reach = width - SATURATION_GAP;
    if rho <= knee {
        rho
    } else {
        knee + reach * ((rho - knee) / reach).tanh()
    }
}

/// Soft-saturation scale `κ = σ(ρ)/ρ ∈ [0, 1]` (stage 1 of the law) of a command of gauge
/// `rho` for the band `width`.
fn soft_scale(rho: f64, width: f64) -> f64 {
    if rho <= 1.0 - width {
        return 1.0;
    }
    if !rho.is_finite() {
        return 0.0;
    }
    (saturation(rho, width) / rho).min(1.0)
}

/// The gauge of `c` as stage 1 needs it: at least the lowest knee `1 − w_max`.
fn stage_gauge(rig: &Rig, c: &Pose) -> f64 {
    let low = 1.0 - BAND_MAX;
    if inside_knee(rig, c, low) {
        low
    } else {
        gauge(rig, c).max(low)
    }
}

/// The scaled command `c/(1 − w_max)` at which stage 1 last evaluated the constraints, with
/// their largest value and the shortest leg there: a later scaled command near it is inside
/// the lowest knee without evaluating them when a bound on how much the constraints can have
/// grown on the way says so ([`KneeAnchor::still_inside`]). It saves work only: the gauge is
/// the one [`stage_gauge`] computes.
#[derive(Debug, Clone, Copy)]
struct KneeAnchor {
    scaled: Pose,
    largest: f64,
    shortest_leg_m: f64,
}

/// Per-rig constants of the bound in [`KneeAnchor::still_inside`].
#[derive(Debug, Clone, Copy)]
struct ConstraintSlopes {
    /// `L_mid`, mid-stroke (m).
    mid_stroke_m: f64,
    /// `1/h` (1/m): the leg-length constraints' slope in the leg's length.
    length_per_m: f64,
    /// `1/(1 − cos α_max)`: the base joint constraint per unit change of `l_z/|l|`.
    base: f64,
    /// `1/sin² γ_max`: the top joint constraint per unit change of `cos² γ`.
    top: f64,
    /// Largest top-joint radius (m).
    top_radius_m: f64,
    /// Whether the bound holds for this rig: every slope positive and finite, and no top
    /// joint so near the platform's centre that its constraint's `|R·p| > 10⁻⁹` branch can
    /// flip with round-off (the constraint is then not continuous).
    usable: bool,
}

/// Top joints nearer the platform's centre than this (m) disable the anchor.
const ANCHOR_MIN_JOINT_RADIUS_M: f64 = 1e-6;

impl ConstraintSlopes {
    /// The shortest leg (m) from the leg-length constraints `gᵢ = (Lᵢ − L_mid)/h`, less a
    /// hair for round-off (the bound needs a length no longer than the true one).
    fn shortest_leg_m(&self, g: &[f64; 24]) -> f64 {
        let lowest = (0..6).map(|i| g[4 * i]).fold(f64::INFINITY, f64::min);
        (self.mid_stroke_m + lowest / self.length_per_m) * (1.0 - 1e-12) - 1e-12
    }

    fn for_rig(rig: &Rig) -> Self {
        let length_per_m = 1.0 / (0.5 * (rig.leg_max_m - rig.leg_min_m) - rig.leg_margin_m);
        let base = 1.0 / (1.0 - rig.base_joint_max_angle_rad.cos());
        let top = 1.0 / rig.top_joint_max_angle_rad.sin().powi(2);
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let nearest_joint_m = rig
            .top_joints_m
            .iter()
            .map(|p| p.norm())
            .fold(f64::INFINITY, f64::min);
        ConstraintSlopes {
            mid_stroke_m: 0.5 * (rig.leg_min_m + rig.leg_max_m),
            length_per_m,
            base,
            top,
            top_radius_m: rig.top_joint_radius_m(),
            usable: positive(length_per_m)
                && positive(base)
                && positive(top)
                && nearest_joint_m >= ANCHOR_MIN_JOINT_RADIUS_M,
        }
    }
}

impl KneeAnchor {
    /// Whether every constraint at `scaled` is below `1 − ln 24/β` (so `U < 1` there), from
    /// the anchor alone. Between the two poses (straight in pose space) no leg vector moves
    /// more than `Δ = |Δt| + r·Σ|Δangle|` (`r` the largest top-joint radius: the rotation
    /// between two Z-Y-X attitudes is at most `Σ|Δangle|`) and none is shorter than
    /// `L_min − Δ`; so a length constraint grows by at most `Δ/h`, a base joint constraint
    /// by `Δ/((L_min − Δ)(1 − cos α_max))` (`|∇(l_z/|l|)| ≤ 1/|l|`), a top joint one by
    /// `2(Δ/(L_min − Δ) + Σ|Δangle|)/sin² γ_max` (the leg's unit vector turns by at most
    /// the first, the radial direction's by the second). Non-finite or degenerate values, and
    /// a rig the bound does not hold for (`ConstraintSlopes::usable`), answer false.
    fn still_inside(&self, scaled: &Pose, slopes: &ConstraintSlopes) -> bool {
        let (a, b) = (self.scaled.to_array(), scaled.to_array());
        let translation =
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let turn = (3..6).map(|i| (b[i] - a[i]).abs()).sum::<f64>();
        let delta = translation + slopes.top_radius_m * turn;
        let shortest = self.shortest_leg_m - delta;
        if !(slopes.usable && delta.is_finite() && shortest > 0.0 && slopes.top_radius_m > 0.0) {
            return false;
        }
        let growth = (delta * slopes.length_per_m)
            .max(delta / shortest * slopes.base)
            .max(2.0 * (delta / shortest + turn) * slopes.top);
        // A hair of room for round-off in the constraints themselves.
        self.largest + growth + LN_CONSTRAINT_COUNT / SHARPNESS < 1.0 - 1e-9
    }
}

/// Stage 1 alone, with the narrowest band: the command scaled toward neutral by `σ(ρ)/ρ` (the
/// command itself inside the knee, neutral for a rig without a smooth workspace).
pub fn soft_saturate(rig: &Rig, c: &Pose) -> Pose {
    let k = soft_scale(stage_gauge(rig, c), BAND_MIN);
    if k >= 1.0 {
        *c
    } else {
        Pose::lerp(Pose::NEUTRAL, *c, k)
    }
}

/// Per-DOF bounds of the limiter's stage 2: `[x, y, z, roll, pitch, yaw]` speed (m/s, rad/s)
/// and acceleration (m/s², rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionBounds {
    /// Largest speed of each DOF (m/s, rad/s).
    pub speed: [f64; 6],
    /// Largest acceleration of each DOF while landing on the target (m/s², rad/s²).
    pub accel: [f64; 6],
    /// Acceleration of each DOF while closing a gap to the target (m/s², rad/s²).
    pub catch_up_accel: [f64; 6],
}

/// Acceleration (m/s², rad/s²) up to which stage 2 lets the pose land exactly on the target
/// (follow the command unchanged): about 3 g, above anything a cueing algorithm commands in
/// the built-in scenarios at 1 kHz (measured: at most 11 m/s², the MPC's interpolation
/// kinks), so it acts only on commands that jump.
pub const ACCEL_BOUND: f64 = 30.0;

/// Acceleration (m/s², rad/s²) with which stage 2 closes a gap to the target (after a jump,
/// a held non-finite command or a leg-speed limit): gentle, so catching up is no jolt.
pub const CATCH_UP_ACCEL: f64 = 3.0;

/// Acceleration (m/s², rad/s²) beyond the target's own up to which a DOF that was closing a
/// gap lands on the target: the last step of a catch-up is then no jolt (landing at
/// [`ACCEL_BOUND`] was a one-step spike of up to 30 m/s² in the felt force).
pub const LANDING_ACCEL: f64 = 0.1;

/// Largest acceleration of the target (m/s², rad/s²) that stage 2 feeds forward when a DOF
/// is off the target; a larger one is taken for a jump (measured: at most 11 m/s² from any
/// algorithm in the built-in scenarios, 1.6 m/s² where the leg-speed saturation lets a DOF
/// leave the target in `keyboard-dive-turn`). Feeding the full bound forward let the
/// leg-speed stage of `tests/limiter_hostile.rs` exceed the acceleration bound by 45 %
/// instead of 25 %.
pub const FEED_FORWARD_ACCEL: f64 = 10.0;

/// Share of the leg-speed limit from which stage 2 saturates the step smoothly (the knee of
/// [`saturation`] applied to the fastest leg's speed over the limit).
pub const SPEED_KNEE: f64 = 0.85;

/// Per-DOF speed bound of stage 2 as a multiple of the leg-speed bound: the legs' own limit
/// is kept by scaling the step (stage 2, leg speed); the per-DOF bound only catches jumps, so
/// it is set above what a pose within the leg limit can need along one DOF.
pub const SPEED_FACTOR: f64 = 1.0;

/// Time constant of stage 2's velocity loop (s): the acceleration is the target's own `a_r`
/// (see [`FEED_FORWARD_ACCEL`]) plus `(v_des − v − a_r·Δt)/max(Δt, τ_v)`.
const VELOCITY_TIME_S: f64 = 0.005;

/// Time constant of stage 2's position loop near the target (s): `v_des − ṙ = e/τ_p` there,
/// `τ_p = 4 τ_v` (the cascade is then critically damped, no chatter).
const POSITION_TIME_S: f64 = 0.02;

impl MotionBounds {
    /// Bounds for `rig`: translation at most the leg speed limit (a pure translation moves no
    /// leg faster than itself), rotation at most that over the largest top-joint radius (no
    /// joint faster than the limit); 1 m/s and 2 rad/s without a limit; acceleration
    /// [`ACCEL_BOUND`] to land, [`CATCH_UP_ACCEL`] to close a gap.
    pub fn for_rig(rig: &Rig) -> MotionBounds {
        let radius = rig.top_joint_radius_m().max(0.1);
        let (v, w) = match rig.leg_max_speed_mps {
            Some(v) if v.is_finite() && v > 0.0 => (SPEED_FACTOR * v, SPEED_FACTOR * v / radius),
            _ => (1.0, 2.0),
        };
        MotionBounds {
            speed: [v, v, v, w, w, w],
            accel: [ACCEL_BOUND; 6],
            catch_up_accel: [CATCH_UP_ACCEL; 6],
        }
    }
}

/// A pose's check near neutral: leg lengths and the pose's sines and cosines, or the violation.
type Checked = Result<([f64; 6], EulerTrig), Violation>;

/// The limiter: its state is the last pose let through, that pose's velocity and the last
/// target (all relative to neutral, base frame). It is made for one rig: its speed bounds and
/// near-neutral reaches are computed from the rig given to [`WorkspaceLimiter::new`], so
/// `apply` and `reset` must be given that same rig.
#[derive(Debug, Clone)]
pub struct WorkspaceLimiter {
    last: Pose,
    last_lengths: [f64; 6],
    velocity: [f64; 6],
    last_target: Pose,
    /// The target's velocity over the last step (m/s, rad/s).
    target_velocity: [f64; 6],
    last_gauge: f64,
    gauge_rate: [f64; 2],
    /// Steps since the last non-finite command (its target held), saturating at 3: the
    /// target's velocity over the hold and the two steps after is not its motion.
    steps_since_hold: u8,
    bounds: MotionBounds,
    /// Largest distance of a top joint from the platform's centre (m).
    top_radius_m: f64,
    /// Commands within this reach, scaled by 1/(1 − w_max), are inside the lowest knee (their
    /// stage-1 gauge is that knee without computing it).
    knee_reach: NeutralReach,
    /// Where stage 1 last evaluated the constraints of a command beyond the knee reach.
    knee_anchor: Option<KneeAnchor>,
    /// The gauge's roots at the last steps, from which [`tracked_gauge`] starts.
    gauge_track: GaugeTrack,
    /// The constants of the anchor's bound for this rig.
    slopes: ConstraintSlopes,
    /// Poses within this reach pass every joint-angle check.
    joints_reach: NeutralReach,
    dt_s: f64,
    /// `1/dt_s` (1/s): the differences per step become rates by a product, not a division.
    per_step: f64,
    /// Whether the band widens with the gauge's growth (off behind the workspace planner,
    /// which brakes ahead of time: see [`WorkspaceLimiter::behind_planner`]).
    widening: bool,
    /// Steps on which the limiter acted (the pose let through differed from the command).
    pub limited_steps: u64,
    /// Steps on which the hard last resort (stage 3) had to act.
    pub hard_steps: u64,
    /// Steps on which the DOFs' own catch-up left the workspace or a leg too fast and the
    /// joint catch-up (along the lag vector) passed instead.
    pub joint_steps: u64,
}

impl WorkspaceLimiter {
    /// A limiter for the step `dt_s` (s) that starts at rest at `start`, or at neutral when
    /// `start` is outside the workspace.
    pub fn new(rig: &Rig, start: &Pose, dt_s: f64) -> Self {
        let start = if check(rig, start).is_ok() {
            *start
        } else {
            Pose::NEUTRAL
        };
        let lengths = check(rig, &start).unwrap_or([rig.leg_min_m; 6]);
        WorkspaceLimiter {
            last: start,
            last_lengths: lengths,
            velocity: [0.0; 6],
            last_target: start,
            target_velocity: [0.0; 6],
            last_gauge: stage_gauge(rig, &start),
            gauge_rate: [0.0; 2],
            steps_since_hold: 3,
            bounds: MotionBounds::for_rig(rig),
            top_radius_m: rig.top_joint_radius_m(),
            knee_reach: NeutralReach::for_level(rig, 1.0 - LN_CONSTRAINT_COUNT / SHARPNESS),
            knee_anchor: None,
            gauge_track: GaugeTrack::LOST,
            slopes: ConstraintSlopes::for_rig(rig),
            joints_reach: NeutralReach::for_level(rig, 1.0),
            dt_s,
            per_step: 1.0 / dt_s,
            widening: true,
            limited_steps: 0,
            hard_steps: 0,
            joint_steps: 0,
        }
    }

    /// The limiter as the guard behind a [`super::WorkspacePlanner`]: its band stays at
    /// [`BAND_MIN`] (the knee at [`KNEE`]) however fast the command moves, since the planner
    /// has braked it already; a band that widened would brake the planned pose again, by a
    /// static saturation of its own.
    pub fn behind_planner(mut self) -> Self {
        self.widening = false;
        self
    }

    /// The stage-2 bounds in use.
    pub fn bounds(&self) -> MotionBounds {
        self.bounds
    }

    /// The last target (stage 1's output, relative to neutral).
    pub fn last_target(&self) -> Pose {
        self.last_target
    }

    /// Reset to a pose without counting (start of a run): at rest there, or at its soft
    /// saturation (stage 1) when the pose is beyond the knee. No speed or acceleration bound
    /// applies: the run starts at rest in this pose.
    pub fn reset(&mut self, rig: &Rig, pose: &Pose) -> Limited {
        let target = self.soft_target(rig, pose);
        let out = match check(rig, &target) {
            Ok(lengths) => Limited {
                pose: target,
                lengths_m: lengths,
                limited: target != *pose,
                trig: target.trig(),
            },
            Err(_) => {
                let (p, l) = bisect(rig, &Pose::NEUTRAL, pose, |_, _| true);
                Limited {
                    pose: p,
                    lengths_m: l,
                    limited: true,
                    trig: p.trig(),
                }
            }
        };
        self.last = out.pose;
        self.last_lengths = out.lengths_m;
        self.velocity = [0.0; 6];
        self.last_target = out.pose;
        self.target_velocity = [0.0; 6];
        self.last_gauge = stage_gauge(rig, &out.pose);
        self.gauge_track = GaugeTrack::LOST;
        self.gauge_rate = [0.0; 2];
        self.steps_since_hold = 3;
        self.limited_steps = u64::from(out.limited);
        self.hard_steps = 0;
        self.joint_steps = 0;
        out
    }

    /// Stage 1: the soft-saturated target for a finite command (the last target for a
    /// non-finite one); updates the filtered gauge growth rate that sizes the band.
    fn soft_target(&mut self, rig: &Rig, command: &Pose) -> Pose {
        if !command.is_finite() {
            return self.last_target;
        }
        let low = 1.0 - BAND_MAX;
        // Within the knee reach every constraint of command/low is below 1 − ln 24/β, so
        // `inside_knee` holds and the gauge is `low`: the same value, without the legs.
        let rho = if self.knee_reach.contains_scaled(command, 1.0 / low) {
            self.gauge_track = GaugeTrack::LOST;
            low
        } else {
            self.anchored_stage_gauge(rig, command)
        };
        let growth = if rho.is_finite() && self.last_gauge.is_finite() {
            (rho - self.last_gauge) * self.per_step
        } else {
            0.0
        };
        let alpha = self.dt_s / (RATE_TIME_S + self.dt_s);
        self.gauge_rate[0] += alpha * (growth - self.gauge_rate[0]);
        self.gauge_rate[1] += alpha * (self.gauge_rate[0] - self.gauge_rate[1]);
        self.last_gauge = rho;
        let width = if self.widening {
            band(self.gauge_rate[1].max(0.0))
        } else {
            BAND_MIN
        };
        let k = soft_scale(rho, width);
        if k >= 1.0 {
            *command
        } else {
            Pose::lerp(Pose::NEUTRAL, *command, k)
        }
    }

    /// [`stage_gauge`] of a finite command, the constraints of `command/low` evaluated only
    /// where the anchor cannot tell that they are inside (the same value either way).
    fn anchored_stage_gauge(&mut self, rig: &Rig, command: &Pose) -> f64 {
        let low = 1.0 - BAND_MAX;
        // `inside_knee(rig, command, low)`, its constraints from the anchor where it can.
        let inside = largest_angle(command) <= ANGLE_REACH_RAD * low && {
            let scaled = Pose::lerp(Pose::NEUTRAL, *command, 1.0 / low);
            if self
                .knee_anchor
                .is_some_and(|a| a.still_inside(&scaled, &self.slopes))
            {
                true
            } else {
                match constraints(rig, &scaled) {
                    None => false,
                    Some(g) => {
                        let largest = g.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                        let shortest_leg_m = self.slopes.shortest_leg_m(&g);
                        self.knee_anchor = Some(KneeAnchor {
                            scaled,
                            largest,
                            shortest_leg_m,
                        });
                        below_one(&g, largest)
                    }
                }
            }
        };
        if inside {
            self.gauge_track = GaugeTrack::LOST;
            low
        } else {
            let (rho, track) = tracked_gauge(rig, command, self.gauge_track);
            self.gauge_track = track;
            rho.max(low)
        }
    }

    /// Stage 2: the next pose toward `target` within the speed and acceleration bounds, then
    /// through the smooth leg-speed saturation.
    fn track(&self, rig: &Rig, target: &Pose, feed_forward: bool, along_the_lag: bool) -> Pose {
        let (h, per_step) = (self.dt_s, self.per_step);
        let (q, r, r_prev) = (
            self.last.to_array(),
            target.to_array(),
            self.last_target.to_array(),
        );
        let (vb, ab) = (self.bounds.speed, self.bounds.accel);
        // The joint catch-up (`along_the_lag`): the lag `e` as one vector, rotations weighted
        // by the largest top-joint radius, closed by the braking law of its length and shared
        // among the DOFs in proportion, so the pose closes it along a straight line.
        // Only computed on that retry: `(lag length, its closing speed)`.
        let joint = along_the_lag.then(|| {
            let radius = self.top_radius_m.max(0.1);
            let lag_length = (0..6)
                .map(|i| ((r_prev[i] - q[i]) * if i < 3 { 1.0 } else { radius }).powi(2))
                .sum::<f64>()
                .sqrt();
            let closing = (self.bounds.catch_up_accel[0] * lag_length)
                .sqrt()
                .min(lag_length / POSITION_TIME_S);
            (lag_length, closing)
        });
        let next: [f64; 6] = std::array::from_fn(|i| {
            let e = r[i] - q[i];
            let v = self.velocity[i];
            let v1 = e * per_step;
            let r_dot = (r[i] - r_prev[i]) * per_step;
            // A DOF that was closing a gap lands only when that step's acceleration is within
            // LANDING_ACCEL of the target's own, and never beyond the bound (the target's
            // own may be a jump).
            let landing_accel = (v1 - v) * per_step;
            let target_accel = (r_dot - self.target_velocity[i]) * per_step;
            let landing = landing_accel.abs() <= ab[i]
                && (q[i] == r_prev[i] || (landing_accel - target_accel).abs() <= LANDING_ACCEL);
            if v1.abs() <= vb[i] && landing {
                return r[i];
            }
            // The gap left after a step at the target's own velocity: the lag behind the
            // target's last position (the whole gap r − q counted the target's step twice,
            // so a pose a hair behind it sped up to 1 + Δt/τ_p times its velocity, a kink).
            let lag = r_prev[i] - q[i];
            let ac = self.bounds.catch_up_accel[i];
            let closing = match joint {
                Some((length, closing)) if length > 0.0 => closing * lag.abs() / length,
                _ => (ac * lag.abs()).sqrt().min(lag.abs() / POSITION_TIME_S),
            };
            // The target's own acceleration over this step is fed forward, so a DOF that
            // leaves the target (a lag of a hair from the leg-speed saturation is enough)
            // keeps accelerating with it: without it the pose's acceleration dropped to
            // Δt/τ_v of the target's in one step, a felt step (1.9 m/s² in 1 ms in
            // `keyboard-dive-turn`). A jump's (beyond FEED_FORWARD_ACCEL) is not.
            // Not while a held target (a non-finite command) stands in for the target, nor on
            // the two steps after: the held target's velocity drops to 0, then makes up the
            // step it missed, then returns (accelerations of −v/Δt, 2v/Δt, −v/Δt), no motion.
            let ff = if feed_forward && target_accel.abs() <= FEED_FORWARD_ACCEL.min(ab[i]) {
                target_accel
            } else {
                0.0
            };
            let v_des = (r_dot + lag.signum() * closing).clamp(-vb[i], vb[i]);
            let tau = h.max(VELOCITY_TIME_S);
            // The feed-forward must not carry the velocity beyond `±V`, or beyond where the
            // loop without it would (a DOF above `V` after a last-resort step still brakes
            // at the loop's own rate).
            let unforced = v + (v_des - v) / tau * h;
            let reach = vb[i].max(unforced.abs());
            let a = (ff + (v_des - v - ff * h) / tau)
                .clamp((-reach - v) / h, (reach - v) / h)
                .clamp(-ab[i], ab[i]);
            q[i] + (v + a * h) * h
        });
        let proposed = Pose::from_array(next);
        let Some(limit) = rig.leg_max_speed_mps.filter(|v| v.is_finite() && *v > 0.0) else {
            return proposed;
        };
        // No leg's length changes faster than |Δt| + |ω|·(largest top-joint radius), and
        // |ω| ≤ |Δφ| + |Δθ| + |Δψ| over the step (each Euler rate's axis is a unit vector):
        // far below the knee the legs need not be computed (10 % margin for the step's
        // curvature).
        let (p, l) = (proposed.to_array(), self.last.to_array());
        let translation =
            ((p[0] - l[0]).powi(2) + (p[1] - l[1]).powi(2) + (p[2] - l[2]).powi(2)).sqrt();
        let rotation = (3..6).map(|i| (p[i] - l[i]).abs()).sum::<f64>();
        if translation + rotation * self.top_radius_m < 0.9 * SPEED_KNEE * limit * h {
            return proposed;
        }
        // Leg speed as a share of the limit: s = max |L(q_next) − L(q)| / (h·v_max); the
        // step is scaled by σ(s)/s (the soft saturation with the knee SPEED_KNEE), smooth in
        // the step, so the legs slow toward their limit without a jerk and never reach it.
        let lengths = leg_vectors_with_rotation(rig, &proposed, &proposed.rotation());
        let share = (0..6)
            .map(|i| (lengths[i].norm() - self.last_lengths[i]).abs())
            .fold(0.0, f64::max)
            / (h * limit);
        let scale = soft_scale(share, 1.0 - SPEED_KNEE);
        if scale >= 1.0 {
            return proposed;
        }
        // Scaling the whole step changes every DOF's velocity by the same share, which for
        // a fast DOF can be a harder brake than the bound: each DOF's step is kept within
        // `A·Δt²` of its coasting step `v·Δt` (a continuous clamp; the legs' hard limit is
        // kept by `apply` should it leave one too fast).
        let scaled = Pose::lerp(self.last, proposed, scale).to_array();
        let coast = self.coasting_pose().to_array();
        Pose::from_array(std::array::from_fn(|i| {
            scaled[i].clamp(coast[i] - ab[i] * h * h, coast[i] + ab[i] * h * h)
        }))
    }

    /// The pose one step on at the last velocity: `q + v·Δt`.
    fn coasting_pose(&self) -> Pose {
        let q = self.last.to_array();
        Pose::from_array(std::array::from_fn(|i| q[i] + self.velocity[i] * self.dt_s))
    }

    /// A step whose fastest leg moves `fastest` (m) shortened so that it moves about `m`
    /// (leg lengths are nearly linear over one step): from the coasting step `v·Δt` toward
    /// the proposal when coasting moves no leg that far (each DOF's acceleration then
    /// shrinks with the step, and stays within its bound), else toward the last pose.
    fn shorten_to_leg_limit(&self, rig: &Rig, proposed: &Pose, fastest: f64, m: f64) -> Pose {
        let coast = self.coasting_pose();
        let coast_fastest = super::kinematics::inverse(rig, &coast)
            .iter()
            .zip(&self.last_lengths)
            .map(|(l, l0)| (l - l0).abs())
            .fold(0.0, f64::max);
        if coast_fastest < m && coast.is_finite() {
            Pose::lerp(
                coast,
                *proposed,
                (m - coast_fastest) / (fastest - coast_fastest),
            )
        } else {
            Pose::lerp(self.last, *proposed, m / fastest)
        }
    }

    /// Stage 2 for one step: the tracked proposal, shortened where it moves a leg too fast,
    /// and its check.
    fn stage_2(
        &self,
        rig: &Rig,
        target: &Pose,
        feed_forward: bool,
        along_the_lag: bool,
        known: Option<&PoseTrig>,
    ) -> (Pose, Checked) {
        let mut proposed = self.track(rig, target, feed_forward, along_the_lag);
        // Stage 2, leg speed: a step that moves a leg too fast is shortened along its own
        // direction by the ratio of the limit to the fastest leg's speed (leg lengths are
        // nearly linear over one step), so the pose moves at the limit without a jerk.
        let mut checked = check_near_neutral(rig, &proposed, &self.joints_reach, known);
        if let (Some(v), Ok((l, _))) = (rig.leg_max_speed_mps, checked) {
            let m = v * self.dt_s;
            let fastest = (0..6)
                .map(|i| (l[i] - self.last_lengths[i]).abs())
                .fold(0.0, f64::max);
            if fastest > m {
                proposed = self.shorten_to_leg_limit(rig, &proposed, fastest, 0.999 * m);
                checked = check_near_neutral(rig, &proposed, &self.joints_reach, None);
            }
        }
        (proposed, checked)
    }

    /// Limit a command (the module's law). A non-finite command holds the last target.
    pub fn apply(&mut self, rig: &Rig, command: &Pose) -> Limited {
        self.apply_known(rig, command, None)
    }

    /// [`WorkspaceLimiter::apply`], taking the sines and cosines of a pose it lets through from
    /// `known` where it holds them for that pose's angles (the same result, less work).
    pub fn apply_known(&mut self, rig: &Rig, command: &Pose, known: Option<&PoseTrig>) -> Limited {
        let target = self.soft_target(rig, command);
        self.steps_since_hold = if command.is_finite() {
            self.steps_since_hold.saturating_add(1).min(3)
        } else {
            0
        };
        let feed_forward = self.steps_since_hold >= 3;
        let step_max = rig.leg_max_speed_mps.map(|v| v * self.dt_s);
        let too_fast = |l: &[f64; 6]| {
            step_max.is_some_and(|m| (0..6).any(|i| (l[i] - self.last_lengths[i]).abs() > m))
        };
        let passes = |checked: &Checked| matches!(checked, Ok((l, _)) if !too_fast(l));
        let (mut proposed, mut checked) = self.stage_2(rig, &target, feed_forward, false, known);
        if !passes(&checked) {
            // The DOFs' own catch-up paths can leave a workspace that is not convex where
            // they close their gaps at different rates; the straight line may not.
            let joint = self.stage_2(rig, &target, feed_forward, true, known);
            if passes(&joint.1) {
                (proposed, checked) = joint;
                self.joint_steps += 1;
            }
        }
        let (pose, lengths, trig) = match checked {
            Ok((l, trig)) if !too_fast(&l) => (proposed, l, trig),
            first => {
                // Stage 3, the hard last resort.
                self.hard_steps += 1;
                let (mut p, mut l) = match first {
                    Ok((l, _)) => (proposed, l),
                    Err(_) => bisect(rig, &Pose::NEUTRAL, &proposed, |_, _| true),
                };
                if too_fast(&l) {
                    (p, l) = bisect(rig, &self.last, &p, |_, l| !too_fast(l));
                }
                (p, l, p.trig())
            }
        };
        let limited = pose != *command;
        if limited {
            self.limited_steps += 1;
        }
        let (q, q_prev) = (pose.to_array(), self.last.to_array());
        self.velocity = std::array::from_fn(|i| (q[i] - q_prev[i]) * self.per_step);
        self.last = pose;
        self.last_lengths = lengths;
        let (r, r_prev) = (target.to_array(), self.last_target.to_array());
        self.target_velocity = std::array::from_fn(|i| (r[i] - r_prev[i]) * self.per_step);
        self.last_target = target;
        Limited {
            pose,
            lengths_m: lengths,
            limited,
            trig,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default rig and variants a user's file could give: top joints at different radii
    /// and turned, tight joint-angle limits, a wide leg margin, a lower neutral.
    fn rig_variants() -> Vec<Rig> {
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
        vec![base, uneven, tight, margin, low]
    }

    /// Sines and cosines handed to the limiter change nothing: the same commands through
    /// `apply`, through `apply_known` with the command's own and with another pose's give the
    /// same results, from inside the workspace to far outside it (every stage acting), on
    /// every variant.
    #[test]
    fn handed_on_trig_changes_no_result() {
        for rig in rig_variants() {
            let dt = 1e-3;
            let mut plain = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
            let mut own = plain.clone();
            let mut other = plain.clone();
            for k in 0..6000 {
                let t = k as f64 * dt;
                let size = 0.02 + 0.3 * (0.5 * t).sin().abs();
                let command =
                    Pose::from_array(std::array::from_fn(|j| size * (1.3 * t + j as f64).sin()));
                let expected = plain.apply(&rig, &command);
                let kept = PoseTrig::of(&command);
                assert_eq!(
                    own.apply_known(&rig, &command, Some(&kept)),
                    expected,
                    "{k}"
                );
                let stale = PoseTrig::of(&Pose::from_array([0.01; 6]));
                assert_eq!(
                    other.apply_known(&rig, &command, Some(&stale)),
                    expected,
                    "{k}"
                );
            }
            assert!(plain.limited_steps > 0, "the limiter acted");
        }
    }

    /// The fast paths give what the full tests give: `check_near_neutral` the same lengths or
    /// violation as `check`, and a command inside the knee reach the gauge `stage_gauge`
    /// computes, on random poses from far inside to far outside, for every variant.
    #[test]
    fn near_neutral_shortcuts_agree_with_the_full_tests() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let mut next = || rng.random_range(-1.0..1.0);
        let rigs = rig_variants();
        for (i, r) in rigs.iter().enumerate() {
            assert!(
                check(r, &Pose::NEUTRAL).is_ok(),
                "variant {i}: {:?}",
                check(r, &Pose::NEUTRAL)
            );
        }
        for rig in rigs {
            let joints = NeutralReach::for_level(&rig, 1.0);
            let knee = NeutralReach::for_level(&rig, 1.0 - LN_CONSTRAINT_COUNT / SHARPNESS);
            let low = 1.0 - BAND_MAX;
            let (mut fast_checks, mut fast_gauges) = (0, 0);
            for k in 0..20_000 {
                // Sizes from 0.1 mm / 0.1 mrad to 0.3 m / 0.3 rad.
                let size = 10f64.powf(-4.0 + 3.5 * (k % 100) as f64 / 100.0);
                let pose = Pose::from_array(std::array::from_fn(|_| size * next()));
                let full = check(&rig, &pose);
                assert_eq!(
                    check_near_neutral(&rig, &pose, &joints, None).map(|(l, _)| l),
                    full,
                    "{pose:?}"
                );
                // Sines and cosines handed on, for this pose or for another, change nothing.
                for known in [PoseTrig::of(&pose), PoseTrig::of(&Pose::NEUTRAL)] {
                    assert_eq!(
                        check_near_neutral(&rig, &pose, &joints, Some(&known)),
                        check_near_neutral(&rig, &pose, &joints, None),
                        "{pose:?}"
                    );
                }
                if joints.contains_scaled(&pose, 1.0) {
                    fast_checks += 1;
                }
                if knee.contains_scaled(&pose, 1.0 / low) {
                    fast_gauges += 1;
                    assert_eq!(stage_gauge(&rig, &pose), low, "{pose:?}");
                }
            }
            // The shortcuts do act (else they would save nothing), and not everywhere.
            assert!(fast_checks > 2000 && fast_checks < 19_000, "{fast_checks}");
            assert!(
                fast_gauges > 1000 && fast_gauges < fast_checks,
                "{fast_gauges}"
            );
        }
    }

    /// The anchored knee test gives the gauge `stage_gauge` gives on random walks of the
    /// command that cross the lowest knee (steps of 0.01 mm to 10 mm and mrad), for every
    /// variant, and it does save evaluations (beyond the knee the tracked root, within the
    /// root search's bracket).
    #[test]
    fn the_anchored_knee_test_agrees_with_the_full_gauge() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut totals = (0, 0);
        for rig in rig_variants() {
            let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, 1e-3);
            let (mut anchored, mut outside_reach) = (0, 0);
            for walk in 0..40 {
                let step = 10f64.powf(-5.0 + 3.0 * (walk % 10) as f64 / 9.0);
                // Starts from 2 mm / 2 mrad to 30 mm / 30 mrad per DOF: about the lowest knee.
                let size = rng.random_range(0.002..0.03);
                let mut c =
                    Pose::from_array(std::array::from_fn(|_| size * rng.random_range(-1.0..1.0)));
                for _ in 0..500 {
                    c = Pose::from_array(
                        c.to_array().map(|v| v + step * rng.random_range(-1.0..1.0)),
                    );
                    if limiter
                        .knee_reach
                        .contains_scaled(&c, 1.0 / (1.0 - BAND_MAX))
                    {
                        continue;
                    }
                    outside_reach += 1;
                    let before = limiter.knee_anchor.map(|a| a.scaled);
                    let rho = limiter.anchored_stage_gauge(&rig, &c);
                    let full = stage_gauge(&rig, &c);
                    // Inside the lowest knee exactly the full test's value; beyond it the
                    // tracked root, within the root search's bracket of it.
                    if full == 1.0 - BAND_MAX || rho == 1.0 - BAND_MAX {
                        assert_eq!(rho.to_bits(), full.to_bits(), "{c:?}");
                    } else {
                        assert!((rho / full - 1.0).abs() < 1e-11, "{rho} vs {full} at {c:?}");
                    }
                    if before.is_some()
                        && before == limiter.knee_anchor.map(|a| a.scaled)
                        && rho == 1.0 - BAND_MAX
                    {
                        anchored += 1;
                    }
                }
            }
            assert!(outside_reach > 5000, "{outside_reach}");
            assert!(anchored > 0, "{anchored} of {outside_reach}");
            totals = (totals.0 + anchored, totals.1 + outside_reach);
        }
        // Measured: 13,245 of 80,270 over the five variants (430 of 20,000 for the one with
        // tight joint-angle limits, whose constraints grow fastest).
        assert!(totals.0 > totals.1 / 10, "{totals:?}");
    }

    /// A top joint at the platform's centre makes its constraint jump (the `|R·p| > 10⁻⁹`
    /// branch flips with round-off), which no growth bound covers: such a rig does without
    /// the anchor. Found by a hostile review: with the anchor, the second command below got
    /// the gauge 0.2 where the full test gives 0.20000000000194562.
    #[test]
    fn a_joint_at_the_centre_turns_the_anchor_off() {
        let mut rig = Rig::load("default").unwrap();
        rig.top_joints_m[0] = nalgebra::Vector3::new(0.0, 0.0, 1e-9);
        rig.base_joints_m[0] =
            nalgebra::Vector3::new(0.18760260881327695, -0.5038133470917338, 1e-9);
        let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, 1e-3);
        assert!(!limiter.slopes.usable);
        for roll_rad in [0.002001, 0.0020010000006000003] {
            let c = Pose {
                x_m: 1e-4,
                roll_rad,
                pitch_rad: 0.0006003,
                ..Pose::NEUTRAL
            };
            let rho = limiter.anchored_stage_gauge(&rig, &c);
            assert_eq!(rho.to_bits(), stage_gauge(&rig, &c).to_bits(), "{c:?}");
        }
        // Every default-like rig keeps it.
        for rig in rig_variants() {
            assert!(ConstraintSlopes::for_rig(&rig).usable);
        }
    }

    /// The tracked gauge follows a command sweeping smoothly in and out beyond the knee (a
    /// slow and a fast sweep, every variant): within the root search's bracket of the full
    /// search's gauge, feasible (`U(c/ρ) < 1` to round-off), and from the track on almost
    /// every step.
    #[test]
    fn the_tracked_gauge_follows_a_moving_command() {
        for rig in rig_variants() {
            for rate in [0.5, 5.0] {
                let mut track = GaugeTrack::LOST;
                let (mut tracked, mut steps) = (0, 0);
                for k in 0..2000 {
                    let t = k as f64 * 1e-3;
                    let w = rate * t;
                    let size = 2.0 + 1.5 * (0.7 * w).sin();
                    let c = Pose {
                        x_m: 0.05 * size * w.cos(),
                        y_m: 0.04 * size * w.sin(),
                        z_m: 0.02 * size * (1.3 * w).sin(),
                        roll_rad: 0.03 * size * (0.9 * w).cos(),
                        pitch_rad: 0.04 * size * (1.1 * w).sin(),
                        yaw_rad: 0.05 * size,
                    };
                    let (rho, next) = tracked_gauge(&rig, &c, track);
                    let full = gauge(&rig, &c);
                    assert!((rho / full - 1.0).abs() < 1e-11, "{rho} vs {full} at {c:?}");
                    // Feasible to round-off: U is not monotone along the ray at 1e-16.
                    for g in [rho, full] {
                        let u = usage(&rig, &Pose::lerp(Pose::NEUTRAL, c, 1.0 / g));
                        assert!(u < 1.0 + 1e-12, "U {u} at c/{g} ({c:?})");
                    }
                    // A step after one whose gauge came from a root starts from it.
                    if track.roots[0].is_finite() {
                        steps += 1;
                        if next.step < TRACK_STEP_RANGE.1 {
                            tracked += 1;
                        }
                    }
                    track = next;
                }
                assert!(steps > 1000, "{steps} at {rate}");
                assert!(
                    tracked * 100 >= steps * 99,
                    "{tracked} of {steps} at {rate}"
                );
            }
        }
    }

    #[test]
    fn saturation_is_identity_to_the_knee_c2_there_and_below_one() {
        for w in [BAND_MIN, 0.3, BAND_MAX] {
            let knee = 1.0 - w;
            assert_eq!(saturation(0.5 * knee, w), 0.5 * knee);
            let h = 1e-4;
            let d1 = (saturation(knee + h, w) - saturation(knee, w)) / h;
            let d2 = (saturation(knee + h, w) - 2.0 * saturation(knee, w)
                + saturation(knee - h, w))
                / (h * h);
            assert!((d1 - 1.0).abs() < 1e-3, "{d1}");
            assert!(d2.abs() < 1e-2, "{d2}");
            assert!(saturation(1e6, w) <= 1.0 - SATURATION_GAP && saturation(1.0, w) < 1.0);
        }
        assert!(band(0.0) == BAND_MIN && band(1e3) <= BAND_MAX);
    }

    #[test]
    fn commands_inside_the_knee_pass_unchanged_and_far_ones_stay_inside() {
        let rig = Rig::load("default").unwrap();
        let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, 0.001);
        for k in 0..2000 {
            let s = k as f64 * 1e-3;
            let c = Pose {
                x_m: 0.02 * s.sin(),
                pitch_rad: 0.03 * s.sin(),
                ..Pose::NEUTRAL
            };
            let out = limiter.apply(&rig, &c);
            assert_eq!(out.pose, c);
            assert!(!out.limited);
        }
        assert_eq!(limiter.limited_steps, 0);
        for c in [
            Pose {
                z_m: -5.0,
                ..Pose::NEUTRAL
            },
            Pose {
                roll_rad: 3.0,
                yaw_rad: -2.0,
                ..Pose::NEUTRAL
            },
        ] {
            let s = soft_saturate(&rig, &c);
            assert!(usage(&rig, &s) < 1.0 && check(&rig, &s).is_ok(), "{s:?}");
        }
    }

    /// A DOF a hair (1 µm) behind a target that moves at a steady 0.3 m/s closes that lag
    /// gently. The catch-up law once measured the gap to the new target, which counts the
    /// target's step (0.3 mm) twice, and accelerated at 3 m/s² for that one step.
    #[test]
    fn a_hair_behind_a_moving_target_follows_without_a_kink() {
        let rig = Rig::load("default").unwrap();
        let h = 0.001;
        let speed = 0.3;
        let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, h);
        limiter.reset(&rig, &Pose::NEUTRAL);
        let lag = 1e-6;
        limiter.velocity[0] = speed;
        limiter.target_velocity[0] = speed;
        limiter.last_target = Pose {
            x_m: lag,
            ..Pose::NEUTRAL
        };
        let target = Pose {
            x_m: lag + speed * h,
            ..Pose::NEUTRAL
        };
        let next = limiter.track(&rig, &target, true, false);
        let accel = (next.x_m / h - speed) / h;
        assert!(next.x_m < target.x_m, "it does not land in one step here");
        assert!(accel.abs() < LANDING_ACCEL, "{accel} m/s²");
    }

    /// A DOF catching up with a jumped command, whose command then jumps again just as it
    /// would land (0.9 of the speed bound against its velocity): it must not land on that
    /// target at whatever acceleration the target's own jump needs (−450 m/s² measured for
    /// x, when the landing rule compared only with the target's acceleration).
    #[test]
    fn landing_after_a_catch_up_stays_within_the_acceleration_bound() {
        let rig = Rig::load("default").unwrap();
        for dt in [1e-4, 1e-3, 2.5e-3, 0.01, 0.02] {
            for axis in 0..6 {
                let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
                let bounds = limiter.bounds();
                let mut held = [0.0; 6];
                held[axis] = if axis < 3 { 0.03 } else { 0.05 };
                let mut command = Pose::from_array(held);
                let mut moved = false;
                let (mut q1, mut q2) = ([0.0; 6], [0.0; 6]);
                for k in 0..(1.5 / dt) as usize {
                    let lands =
                        limiter.clone().apply(&rig, &command).pose.to_array()[axis] == held[axis];
                    if !moved && lands && q1[axis] != held[axis] {
                        let mut jumped = held;
                        jumped[axis] = q1[axis] - 0.9 * bounds.speed[axis] * dt;
                        command = Pose::from_array(jumped);
                        moved = true;
                    }
                    let q = limiter.apply(&rig, &command).pose.to_array();
                    let accel = (q[axis] - 2.0 * q1[axis] + q2[axis]) / (dt * dt);
                    assert!(
                        k < 1 || accel.abs() <= bounds.accel[axis] * (1.0 + 1e-9),
                        "dt {dt} axis {axis} step {k}: {accel}"
                    );
                    (q2, q1) = (q1, q);
                }
                assert!(moved, "dt {dt} axis {axis}: the catch-up never landed");
                assert_eq!(limiter.hard_steps, 0);
            }
        }
    }

    /// A DOF catching up behind a moving target when one non-finite command comes: the
    /// held target's velocity drops to 0 and back, which is no motion, so it is not fed
    /// forward. Against the same flight without the NaN, the pose's acceleration around
    /// the hold changes only by the catch-up loop's own response to the held target
    /// (measured 1.2 m/s²; fed forward, 10, and 4.0 when only the hold and the step after
    /// were left out).
    #[test]
    fn a_held_target_is_not_fed_forward() {
        let rig = Rig::load("default").unwrap();
        let dt = 1e-3;
        // A 3 cm jump (a gap to close), then a ramp at 5 mm/s; in one run a NaN at step 100.
        let fly = |nan_at: Option<usize>| {
            let mut limiter = WorkspaceLimiter::new(&rig, &Pose::NEUTRAL, dt);
            (0..110)
                .map(|k| {
                    let x_m = if nan_at == Some(k) {
                        f64::NAN
                    } else {
                        0.03 + 0.005 * k as f64 * dt
                    };
                    limiter
                        .apply(
                            &rig,
                            &Pose {
                                x_m,
                                ..Pose::NEUTRAL
                            },
                        )
                        .pose
                        .x_m
                })
                .collect::<Vec<f64>>()
        };
        let (clean, held) = (fly(None), fly(Some(100)));
        let accel = |q: &[f64], k: usize| (q[k] - 2.0 * q[k - 1] + q[k - 2]) / (dt * dt);
        assert!(held[99] < 0.03, "the gap must still be closing at the hold");
        let change = (100..=103)
            .map(|k| (accel(&held, k) - accel(&clean, k)).abs())
            .fold(0.0f64, f64::max);
        eprintln!("largest change of the acceleration around the hold: {change:.3} m/s²");
        assert!(change <= 3.0, "{change} m/s²");
    }

    /// Rotations so large that a multiple of them wraps round near 2πk (a roll of 4.787
    /// rad at a quarter is 1.2 rad, at four times 19.1 ≡ 0.26 rad) once looked inside the
    /// workspace to stage 1's gauge and knee test: the target must be inside for every
    /// command, and the gauge at least the angle over the ray's reach.
    #[test]
    fn rotations_that_wrap_round_are_gauged_outside() {
        use rand::{Rng, SeedableRng};
        let rig = Rig::load("default").unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(12);
        let mut commands = vec![
            Pose {
                roll_rad: 4.787,
                ..Pose::NEUTRAL
            },
            Pose {
                yaw_rad: -5.566,
                ..Pose::NEUTRAL
            },
            Pose {
                roll_rad: std::f64::consts::TAU,
                ..Pose::NEUTRAL
            },
        ];
        for _ in 0..300 {
            let mut v = [0.0; 6];
            v[rng.random_range(3..6)] = rng.random_range(-7.0..7.0);
            commands.push(Pose::from_array(v));
        }
        for c in commands {
            let target = soft_saturate(&rig, &c);
            assert!(usage(&rig, &target) < 1.0, "{c:?} -> {target:?}");
            assert!(check(&rig, &target).is_ok(), "{c:?} -> {target:?}");
            let rho = gauge(&rig, &c);
            assert!(rho >= largest_angle(&c) / ANGLE_REACH_RAD, "{c:?}: {rho}");
        }
    }
}
