//! Workspace checks and the limiter that keeps every command inside them.
//!
//! Checks (reference sheet §5.4): each leg within `[min + margin, max − margin]`; base joint
//! angle from vertical below its limit; top joint deviation from perpendicular to its radial
//! direction below its limit; optionally leg speed below `leg_max_speed_mps`.
//! The limiter never clips legs one by one (that distorts the pose): a pose outside the
//! workspace is scaled toward neutral along the same direction, `q = s·q_cmd`, with the
//! largest feasible `s` found by bisection; a command that moves a leg too fast is shortened
//! along its own direction from the previous pose. Either case sets `limited`.

use super::geometry::Rig;
use super::kinematics::leg_vectors_with_rotation;
use crate::frames::Pose;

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
    let legs = leg_vectors_with_rotation(rig, pose, &r);
    let (min, max) = (
        rig.leg_min_m + rig.leg_margin_m,
        rig.leg_max_m - rig.leg_margin_m,
    );
    let cos_base_max = rig.base_joint_max_angle_rad.cos();
    let sin_top_max = rig.top_joint_max_angle_rad.sin();
    let mut lengths = [0.0; 6];
    for (i, l) in legs.iter().enumerate() {
        let len = l.norm();
        lengths[i] = len;
        if !(min..=max).contains(&len) {
            return Err(Violation::LegLength(i, len));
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

/// The limiter: remembers the last pose it let through (for the speed check).
#[derive(Debug, Clone)]
pub struct WorkspaceLimiter {
    last: Pose,
    last_lengths: [f64; 6],
    dt_s: f64,
    /// Steps on which the limiter acted.
    pub limited_steps: u64,
}

impl WorkspaceLimiter {
    /// A limiter for the step `dt_s` (s) that starts at `start`, or at neutral when `start`
    /// is outside the workspace.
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
            dt_s,
            limited_steps: 0,
        }
    }

    /// Reset to a pose without counting (start of a run).
    /// The speed check does not apply: the run starts at rest in this pose.
    pub fn reset(&mut self, rig: &Rig, pose: &Pose) -> Limited {
        let out = match check(rig, pose) {
            Ok(lengths) => Limited {
                pose: *pose,
                lengths_m: lengths,
                limited: false,
            },
            Err(_) => {
                let (p, l) = bisect(rig, &Pose::NEUTRAL, pose, |_, _| true);
                Limited {
                    pose: p,
                    lengths_m: l,
                    limited: true,
                }
            }
        };
        self.last = out.pose;
        self.last_lengths = out.lengths_m;
        self.limited_steps = u64::from(out.limited);
        out
    }

    /// Limit a command. A non-finite command holds the last pose.
    pub fn apply(&mut self, rig: &Rig, command: &Pose) -> Limited {
        let (mut pose, mut lengths, mut limited) = match check(rig, command) {
            Ok(l) => (*command, l, false),
            Err(_) if !command.is_finite() => (self.last, self.last_lengths, true),
            Err(_) => {
                let (p, l) = bisect(rig, &Pose::NEUTRAL, command, |_, _| true);
                (p, l, true)
            }
        };
        if let Some(v_max) = rig.leg_max_speed_mps {
            let step_max = v_max * self.dt_s;
            let too_fast =
                |l: &[f64; 6]| (0..6).any(|i| (l[i] - self.last_lengths[i]).abs() > step_max);
            if too_fast(&lengths) {
                let (p, l) = bisect(rig, &self.last, &pose, |_, l| !too_fast(l));
                pose = p;
                lengths = l;
                limited = true;
            }
        }
        if limited {
            self.limited_steps += 1;
        }
        self.last = pose;
        self.last_lengths = lengths;
        Limited {
            pose,
            lengths_m: lengths,
            limited,
        }
    }
}
