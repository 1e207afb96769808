//! Scoring algorithms by what the pilot would perceive and by how they use the rig.
//!
//! Per axis, the aircraft's and the platform's specific force (z as the departure from 1 g)
//! and angular rate go through the same vestibular models ([`perception`]), and the perceived
//! signals are compared ([`signals`]): RMS and peak of the difference, correlation, false-cue
//! time (platform above threshold with the opposite sign), missing-cue time (aircraft above
//! threshold, platform below) and the lag that maximises the cross-correlation. Workspace use
//! comes from the leg lengths. The workspace limiter's own effect ([`LimiterMetrics`]) comes
//! from the commanded and the limited pose of every row. Pure: rows in, numbers out.

pub mod compare;
pub mod figures;
pub mod perception;
pub mod plots;
pub mod report;
pub mod signals;

use crate::cueing::vestibular::{CanalParams, OtolithParams};
use crate::frames::STANDARD_GRAVITY_MPS2;
use crate::pipeline::Row;
use crate::platform::{FeltMotion, FeltMotionTracker, Rig};
use serde::Serialize;

/// Perception thresholds (reference sheet §4.3, Reid & Nahon design values, \[R\]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Specific force x, y, z (m/s²).
    pub force_mps2: [f64; 3],
    /// Angular rate roll, pitch, yaw (rad/s).
    pub rate_radps: [f64; 3],
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            force_mps2: [0.17, 0.17, 0.28],
            rate_radps: [
                3.0f64.to_radians(),
                3.6f64.to_radians(),
                2.6f64.to_radians(),
            ],
        }
    }
}

/// Perceived-motion comparison of one axis. Errors are in the axis's unit: m/s² for
/// specific force, rad/s for angular rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisMetrics {
    /// RMS of the perceived difference, platform − aircraft.
    pub rms_error: f64,
    /// Largest |platform − aircraft| of the perceived signals.
    pub peak_error: f64,
    /// Pearson correlation of the perceived signals (−1 … 1).
    pub correlation: f64,
    /// Time the platform cue is above threshold with the opposite sign (s).
    pub false_cue_s: f64,
    /// Time the aircraft cue is above threshold and the platform's below it (s).
    pub missing_cue_s: f64,
    /// Delay of the platform cue behind the aircraft's that maximises the cross-correlation,
    /// searched up to 2 s (s).
    pub lag_s: f64,
}

/// How the rig was used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceMetrics {
    /// Peak and RMS stroke use per leg, % of the stroke from mid-stroke (100 = at a limit).
    pub peak_stroke_use_pct: [f64; 6],
    /// RMS stroke use per leg, % of the stroke from mid-stroke.
    pub rms_stroke_use_pct: [f64; 6],
    /// Smallest distance of any leg to a length limit (m).
    pub min_margin_m: f64,
    /// Time the limiter acted (s).
    pub limited_s: f64,
    /// Largest leg speed of any leg, by finite differences at the row rate (m/s).
    pub peak_leg_speed_mps: f64,
    /// Largest leg acceleration of any leg, by second differences at the row rate (m/s²).
    pub peak_leg_accel_mps2: f64,
    /// Time from the largest displacement until the platform stays within 1 cm and 0.5° of
    /// its final pose (s); `None` when it never settles within the run.
    pub return_to_neutral_s: Option<f64>,
}

/// Felt jerk, and what the workspace limiter's changes to the commanded pose do to the felt
/// motion.
///
/// The limiter's contribution is `Δf = f(pose) − f(command)` and `Δω = ω(pose) − ω(command)`:
/// the felt specific force and angular rate ([`FeltMotionTracker`], second and first
/// differences at the row rate) of the pose let through minus those of the pose the cueing
/// commanded, each axis. It is exactly zero while the limiter does not act.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LimiterMetrics {
    /// Largest `|Δf_i|/Δt` over one row step of the platform's felt specific force (as
    /// logged), any axis (m/s³).
    pub peak_felt_jerk_mps3: f64,
    /// The same of the aircraft's specific force, for reference (m/s³).
    pub aircraft_peak_jerk_mps3: f64,
    /// Largest `|Δ(Δf_i)|/Δt` over one row step of the limiter's contribution to the felt
    /// specific force, any axis (m/s³): the limiter's own felt jerk.
    pub limiter_peak_felt_jerk_mps3: f64,
    /// Largest `|Δf_i|` of the limiter's contribution, any axis (m/s²).
    pub limiter_peak_felt_force_mps2: f64,
    /// False-cue time caused by the limiter (s): the time during which, on any axis, the
    /// limiter's contribution *as perceived* (`Δf` through the otolith model, `Δω` through the
    /// canal model, the same models and [`Thresholds`] as the cue metrics) exceeds the
    /// perception threshold — a change of the felt motion the pilot can notice that the
    /// cueing did not ask for.
    pub limiter_false_cue_s: f64,
}

/// Everything measured for one algorithm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// x, y, z.
    pub specific_force: [AxisMetrics; 3],
    /// roll, pitch, yaw.
    pub rate: [AxisMetrics; 3],
    /// How the rig was used.
    pub workspace: WorkspaceMetrics,
    /// Felt jerk and the workspace limiter's own effect on the felt motion.
    pub limiter: LimiterMetrics,
}

impl Metrics {
    /// Sum of the RMS perceived errors, force in m/s² and rate in deg/s (one number to rank by).
    pub fn perceived_error_score(&self) -> f64 {
        self.specific_force.iter().map(|m| m.rms_error).sum::<f64>()
            + self
                .rate
                .iter()
                .map(|m| m.rms_error.to_degrees())
                .sum::<f64>()
    }
}

fn axis(a: &[f64], p: &[f64], threshold: f64, dt_s: f64) -> AxisMetrics {
    AxisMetrics {
        rms_error: signals::rms_error(a, p),
        peak_error: signals::peak_error(a, p),
        correlation: signals::correlation(a, p),
        false_cue_s: signals::false_cue_s(a, p, threshold, dt_s),
        missing_cue_s: signals::missing_cue_s(a, p, threshold, dt_s),
        lag_s: signals::lag_s(a, p, dt_s, 2.0),
    }
}

/// Time step of the rows (their first interval).
pub fn row_dt(rows: &[Row]) -> f64 {
    if rows.len() < 2 {
        0.01
    } else {
        (rows[1].t_s - rows[0].t_s).max(1e-6)
    }
}

/// Metrics of one lane's rows (at the log rate).
pub fn evaluate(rows: &[Row], rig: &Rig, thresholds: &Thresholds) -> Metrics {
    let dt = row_dt(rows);
    let oto = OtolithParams::default();
    let canals = [CanalParams::ROLL, CanalParams::PITCH, CanalParams::YAW];
    let g_offset = |i: usize| if i == 2 { STANDARD_GRAVITY_MPS2 } else { 0.0 };
    let force: [AxisMetrics; 3] = std::array::from_fn(|i| {
        let a: Vec<f64> = rows
            .iter()
            .map(|r| r.motion.specific_force_mps2[i] + g_offset(i))
            .collect();
        let p: Vec<f64> = rows
            .iter()
            .map(|r| r.felt.specific_force_mps2[i] + g_offset(i))
            .collect();
        axis(
            &perception::perceived_force(&a, dt, &oto),
            &perception::perceived_force(&p, dt, &oto),
            thresholds.force_mps2[i],
            dt,
        )
    });
    let rate: [AxisMetrics; 3] = std::array::from_fn(|i| {
        let a: Vec<f64> = rows.iter().map(|r| r.motion.rates_radps[i]).collect();
        let p: Vec<f64> = rows.iter().map(|r| r.felt.rates_radps[i]).collect();
        axis(
            &perception::perceived_rate(&a, dt, &canals[i]),
            &perception::perceived_rate(&p, dt, &canals[i]),
            thresholds.rate_radps[i],
            dt,
        )
    });
    Metrics {
        specific_force: force,
        rate,
        workspace: workspace(rows, rig, dt),
        limiter: limiter(rows, rig, thresholds, dt),
    }
}

/// Felt motion of a pose sequence at the row rate, starting at rest in the first pose.
fn felt_at_row_rate(
    rig: &Rig,
    poses: impl Iterator<Item = crate::frames::Pose>,
    dt: f64,
) -> Vec<FeltMotion> {
    let mut out = Vec::new();
    let mut tracker: Option<FeltMotionTracker> = None;
    for p in poses {
        match tracker.as_mut() {
            None => {
                let t = FeltMotionTracker::new(rig, &p, dt);
                out.push(t.at_rest());
                tracker = Some(t);
            }
            Some(t) => out.push(t.step(rig, &p)),
        }
    }
    out
}

/// Largest `|x[k] − x[k−1]|/dt` of a signal.
fn peak_rate(x: &[f64], dt: f64) -> f64 {
    x.windows(2)
        .map(|w| ((w[1] - w[0]) / dt).abs())
        .fold(0.0, f64::max)
}

fn limiter(rows: &[Row], rig: &Rig, thresholds: &Thresholds, dt: f64) -> LimiterMetrics {
    let felt_pose = felt_at_row_rate(rig, rows.iter().map(|r| r.pose), dt);
    let felt_command = felt_at_row_rate(rig, rows.iter().map(|r| r.command), dt);
    let oto = OtolithParams::default();
    let canals = [CanalParams::ROLL, CanalParams::PITCH, CanalParams::YAW];
    let mut noticed = vec![false; rows.len()];
    let (mut peak, mut aircraft, mut own, mut own_force) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, canal) in canals.iter().enumerate() {
        let felt: Vec<f64> = rows.iter().map(|r| r.felt.specific_force_mps2[i]).collect();
        let air: Vec<f64> = rows
            .iter()
            .map(|r| r.motion.specific_force_mps2[i])
            .collect();
        let df: Vec<f64> = felt_pose
            .iter()
            .zip(&felt_command)
            .map(|(p, c)| p.specific_force_mps2[i] - c.specific_force_mps2[i])
            .collect();
        let dw: Vec<f64> = felt_pose
            .iter()
            .zip(&felt_command)
            .map(|(p, c)| p.rates_radps[i] - c.rates_radps[i])
            .collect();
        peak = peak.max(peak_rate(&felt, dt));
        aircraft = aircraft.max(peak_rate(&air, dt));
        own = own.max(peak_rate(&df, dt));
        own_force = own_force.max(df.iter().fold(0.0, |m, v| m.max(v.abs())));
        let perceived_f = perception::perceived_force(&df, dt, &oto);
        let perceived_w = perception::perceived_rate(&dw, dt, canal);
        for (k, n) in noticed.iter_mut().enumerate() {
            *n |= perceived_f[k].abs() > thresholds.force_mps2[i]
                || perceived_w[k].abs() > thresholds.rate_radps[i];
        }
    }
    LimiterMetrics {
        peak_felt_jerk_mps3: peak,
        aircraft_peak_jerk_mps3: aircraft,
        limiter_peak_felt_jerk_mps3: own,
        limiter_peak_felt_force_mps2: own_force,
        limiter_false_cue_s: noticed.iter().filter(|n| **n).count() as f64 * dt,
    }
}

fn workspace(rows: &[Row], rig: &Rig, dt: f64) -> WorkspaceMetrics {
    let stroke_half = 0.5 * (rig.leg_max_m - rig.leg_min_m);
    let mid = 0.5 * (rig.leg_max_m + rig.leg_min_m);
    let mut peak = [0.0f64; 6];
    let mut sum_sq = [0.0f64; 6];
    let mut min_margin = f64::INFINITY;
    let (mut peak_v, mut peak_a) = (0.0f64, 0.0f64);
    for (k, r) in rows.iter().enumerate() {
        for i in 0..6 {
            let l = r.legs_m[i];
            let u = 100.0 * ((l - mid) / stroke_half).abs();
            peak[i] = peak[i].max(u);
            sum_sq[i] += u * u;
            min_margin = min_margin.min((l - rig.leg_min_m).min(rig.leg_max_m - l));
            if k >= 1 {
                peak_v = peak_v.max(((l - rows[k - 1].legs_m[i]) / dt).abs());
            }
            if k >= 2 {
                peak_a = peak_a.max(
                    ((l - 2.0 * rows[k - 1].legs_m[i] + rows[k - 2].legs_m[i]) / (dt * dt)).abs(),
                );
            }
        }
    }
    let n = rows.len().max(1) as f64;
    // Return to neutral: from the largest displacement to the last time outside the band
    // around the final pose.
    let final_pose = rows.last().map(|r| r.pose.to_array()).unwrap_or([0.0; 6]);
    let off = |r: &Row| {
        let p = r.pose.to_array();
        let d = ((p[0] - final_pose[0]).powi(2)
            + (p[1] - final_pose[1]).powi(2)
            + (p[2] - final_pose[2]).powi(2))
        .sqrt();
        let a = (3..6)
            .map(|i| (p[i] - final_pose[i]).abs())
            .fold(0.0, f64::max);
        (d, a)
    };
    let peak_index = rows
        .iter()
        .enumerate()
        .max_by(|x, y| r_norm(x.1).total_cmp(&r_norm(y.1)))
        .map(|(k, _)| k)
        .unwrap_or(0);
    let last_outside = rows.iter().rposition(|r| {
        let (d, a) = off(r);
        d > 0.01 || a > 0.5f64.to_radians()
    });
    let return_to_neutral_s = match last_outside {
        None => Some(0.0),
        Some(k) if k + 1 < rows.len() => Some((rows[k + 1].t_s - rows[peak_index].t_s).max(0.0)),
        Some(_) => None,
    };
    WorkspaceMetrics {
        peak_stroke_use_pct: peak,
        rms_stroke_use_pct: sum_sq.map(|s| (s / n).sqrt()),
        min_margin_m: if min_margin.is_finite() {
            min_margin
        } else {
            0.0
        },
        limited_s: rows.iter().filter(|r| r.limited).count() as f64 * dt,
        peak_leg_speed_mps: peak_v,
        peak_leg_accel_mps2: peak_a,
        return_to_neutral_s,
    }
}

fn r_norm(r: &Row) -> f64 {
    (r.pose.x_m.powi(2) + r.pose.y_m.powi(2) + r.pose.z_m.powi(2)).sqrt()
}
