//! The `rig-test` motion, pure: after the soft start, each actuator alone across its range
//! (neutral → longest → shortest → neutral, `L = N + A·sin(2πτ)` with `A` the distance to the
//! longest leg while the sine is positive and to the shortest while negative, both less the
//! limiter's margin), then each of the six DOFs alone (`q = a·sin(2πτ)`, `a` 90 % of the
//! largest excursion inside the workspace, at most 0.1 m or 0.2 rad), each over `segment_s`.

use crate::frames::Pose;
use crate::platform::Rig;
use crate::platform::kinematics::inverse;
use crate::platform::limits::check;

/// Names of the sweep's segments, in order.
pub const SEGMENTS: [&str; 12] = [
    "leg 1", "leg 2", "leg 3", "leg 4", "leg 5", "leg 6", "surge x", "sway y", "heave z", "roll",
    "pitch", "yaw",
];

/// The rig-test sweep for one platform.
#[derive(Debug, Clone)]
pub struct Sweep {
    neutral_m: [f64; 6],
    up_m: [f64; 6],
    down_m: [f64; 6],
    dof_amplitude: [f64; 6],
    rig: Rig,
    /// Duration of one segment (s).
    pub segment_s: f64,
}

impl Sweep {
    /// The sweep of `rig`, each segment lasting `segment_s` seconds.
    pub fn new(rig: &Rig, segment_s: f64) -> Self {
        let neutral_m = inverse(rig, &Pose::NEUTRAL);
        let (lo, hi) = (
            rig.leg_min_m + rig.leg_margin_m,
            rig.leg_max_m - rig.leg_margin_m,
        );
        let dof_amplitude = std::array::from_fn(|k| {
            let cap = if k < 3 { 0.1 } else { 0.2 };
            let ok = |a: f64| {
                [a, -a].iter().all(|&s| {
                    let mut v = [0.0; 6];
                    v[k] = s;
                    check(rig, &Pose::from_array(v)).is_ok()
                })
            };
            let (mut good, mut bad) = (0.0, cap);
            if ok(cap) {
                good = cap;
            } else {
                for _ in 0..40 {
                    let mid = 0.5 * (good + bad);
                    if ok(mid) { good = mid } else { bad = mid }
                }
            }
            0.9 * good
        });
        Sweep {
            up_m: neutral_m.map(|n| (hi - n).max(0.0)),
            down_m: neutral_m.map(|n| (n - lo).max(0.0)),
            neutral_m,
            dof_amplitude,
            rig: rig.clone(),
            segment_s,
        }
    }

    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        SEGMENTS.len() as f64 * self.segment_s
    }

    /// The neutral legs (m): the target before the sweep starts.
    pub fn neutral_m(&self) -> [f64; 6] {
        self.neutral_m
    }

    /// Excursion used for each DOF (m for surge, sway, heave; rad for roll, pitch, yaw).
    pub fn dof_amplitudes(&self) -> [f64; 6] {
        self.dof_amplitude
    }

    /// The segment running at `t_s` after the sweep started (`None` once it is over).
    pub fn segment_at(&self, t_s: f64) -> Option<usize> {
        if !(0.0..self.duration_s()).contains(&t_s) {
            return None;
        }
        Some(((t_s / self.segment_s) as usize).min(SEGMENTS.len() - 1))
    }

    /// Target legs (m) at `t_s` after the sweep started; `None` once it is over.
    pub fn legs_at(&self, t_s: f64) -> Option<[f64; 6]> {
        let k = self.segment_at(t_s)?;
        let tau = t_s / self.segment_s - k as f64;
        let s = (2.0 * std::f64::consts::PI * tau).sin();
        if k < 6 {
            let mut legs = self.neutral_m;
            legs[k] += if s >= 0.0 {
                self.up_m[k] * s
            } else {
                self.down_m[k] * s
            };
            Some(legs)
        } else {
            let mut v = [0.0; 6];
            v[k - 6] = self.dof_amplitude[k - 6] * s;
            Some(inverse(&self.rig, &Pose::from_array(v)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_stays_in_range_and_moves_every_leg_and_dof() {
        let rig = Rig::load("default").unwrap();
        let sweep = Sweep::new(&rig, 2.0);
        assert!(sweep.dof_amplitudes().iter().all(|a| *a > 0.0));
        let mut reached = [(f64::MAX, f64::MIN); 6];
        let mut t = 0.0;
        while let Some(legs) = sweep.legs_at(t) {
            for (i, l) in legs.iter().enumerate() {
                assert!(
                    (rig.leg_min_m..=rig.leg_max_m).contains(l),
                    "leg {i} {l} at {t}"
                );
                reached[i] = (reached[i].0.min(*l), reached[i].1.max(*l));
            }
            t += 0.001;
        }
        for (lo, hi) in reached {
            assert!(
                lo < rig.leg_min_m + rig.leg_margin_m + 1e-3
                    && hi > rig.leg_max_m - rig.leg_margin_m - 1e-3
            );
        }
        assert_eq!(sweep.legs_at(sweep.duration_s()), None);
    }
}
