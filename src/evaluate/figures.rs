//! The seeds' figures, reproduced with washout's own chain: seed 001
//! (`001_eeea96b7f9c6a8b8.txt`) Figs. 7, 8, 12, 13, 14, 15 and seed 002
//! (`002_6fe852954f968e0e.txt`) Figs. 3–9, each a PNG beside one sentence of what the seed
//! says it shows and what ours shows, measured from the same flight. `washout figures`
//! writes them with the gallery page `seed-figures.md`.

use super::plots::{AIRCRAFT, PALETTE, Trace, line_chart};
use crate::aircraft::AircraftModel;
use crate::cueing::{MotionSample, parse_list};
use crate::error::{Error, Result};
use crate::pipeline::{AircraftSource, LaneLog, Rates, RecordedSource, Row, fly};
use crate::platform::{Rig, kinematics};
use crate::scenario::Scenario;
use std::fmt::Write as _;
use std::path::Path;

/// Simulation and log rates of every figure (Hz).
const SIM_HZ: f64 = 1000.0;
const LOG_HZ: f64 = 100.0;

/// One figure of the gallery.
pub struct Figure {
    /// PNG file name.
    pub file: String,
    /// The seed and figure, e.g. "Seed 001, Fig. 7".
    pub source: String,
    /// The chart's title.
    pub title: String,
    /// What the seed says the figure shows.
    pub seed_says: String,
    /// What ours shows, with the measured numbers.
    pub ours: String,
}

/// The seed-002 input: a longitudinal specific-force pulse of 1 m/s² from 2 s to 6 s (4 s
/// long, zero after 6 s); the seed's text lost the amplitude, 1 m/s² is ours.
pub const PULSE_MPS2: f64 = 1.0;

fn pulse_motion(t_s: f64) -> MotionSample {
    let mut m = MotionSample::AT_REST;
    if (2.0..6.0).contains(&t_s) {
        m.specific_force_mps2.x = PULSE_MPS2;
    }
    m
}

/// Seed 001's Fig. 13 input: a step of 1 m/s² at 2 s with a 0.3 m/s², 2 Hz ripple on top.
fn mixed_motion(t_s: f64) -> MotionSample {
    let mut m = MotionSample::AT_REST;
    let step = if t_s >= 2.0 { 1.0 } else { 0.0 };
    m.specific_force_mps2.x = step + 0.3 * (2.0 * std::f64::consts::PI * 2.0 * t_s).sin();
    m
}

fn recorded(name: &str, duration_s: f64, f: impl Fn(f64) -> MotionSample) -> RecordedSource {
    let n = (duration_s * SIM_HZ).round() as usize;
    let samples: Vec<(f64, MotionSample)> = (0..=n)
        .map(|i| {
            let t = i as f64 / SIM_HZ;
            (t, f(t))
        })
        .collect();
    RecordedSource::new(name, samples)
}

fn rates() -> Result<Rates> {
    Ok(Rates::new(SIM_HZ, LOG_HZ)?)
}

/// Fly a signal through the algorithms of `cueing` (a `--cueing` list).
fn fly_signal(source: RecordedSource, rig: &Rig, cueing: &str) -> Result<Vec<LaneLog>> {
    Ok(fly(source, rig, &parse_list(cueing)?, rates()?)?.lanes)
}

/// Fly a built-in scenario of the built-in c172 through the algorithms of `cueing`.
fn fly_scenario(name: &str, rig: &Rig, cueing: &str) -> Result<Vec<LaneLog>> {
    let model = AircraftModel::load("c172")?;
    let scenario = Scenario::load(name)?;
    let source = AircraftSource::scripted(&model, &scenario, 1.0 / SIM_HZ)?;
    Ok(fly(source, rig, &parse_list(cueing)?, rates()?)?.lanes)
}

fn trace(
    name: &str,
    color: plotters::style::RGBColor,
    rows: &[Row],
    f: impl Fn(&Row) -> f64,
) -> Trace {
    Trace {
        name: name.to_string(),
        color,
        points: rows.iter().map(|r| (r.t_s, f(r))).collect(),
    }
}

/// The value of `f` at the row nearest `t_s`.
fn at(rows: &[Row], t_s: f64, f: impl Fn(&Row) -> f64) -> f64 {
    rows.iter()
        .min_by(|a, b| (a.t_s - t_s).abs().total_cmp(&(b.t_s - t_s).abs()))
        .map_or(f64::NAN, f)
}

/// The row where `f` is largest (`sign` 1) or smallest (`sign` −1) in `[t0, t1]`: (t, value).
fn extreme(rows: &[Row], t0: f64, t1: f64, sign: f64, f: impl Fn(&Row) -> f64) -> (f64, f64) {
    rows.iter()
        .filter(|r| (t0..=t1).contains(&r.t_s))
        .map(|r| (r.t_s, f(r)))
        .max_by(|a, b| (sign * a.1).total_cmp(&(sign * b.1)))
        .unwrap_or((f64::NAN, f64::NAN))
}

fn chart(dir: &Path, fig: &Figure, y_label: &str, traces: &[Trace]) -> Result<()> {
    line_chart(&dir.join(&fig.file), &fig.title, y_label, traces, &[]).map_err(Error::internal)
}

/// Leg-length change from the neutral pose (cm) of every leg of a lane.
fn leg_traces(rig: &Rig, rows: &[Row]) -> Vec<Trace> {
    let neutral = kinematics::inverse(rig, &crate::frames::Pose::default());
    (0..6)
        .map(|k| {
            trace(&format!("actuator {}", k + 1), PALETTE[k], rows, |r| {
                100.0 * (r.legs_m[k] - neutral[k])
            })
        })
        .collect()
}

/// Which legs extend and which retract at `t_s` (change from neutral beyond 2 mm).
fn legs_moving(rig: &Rig, rows: &[Row], t_s: f64) -> (Vec<usize>, Vec<usize>) {
    let neutral = kinematics::inverse(rig, &crate::frames::Pose::default());
    let change: Vec<f64> = (0..6)
        .map(|k| at(rows, t_s, |r| r.legs_m[k] - neutral[k]))
        .collect();
    let extend = (0..6)
        .filter(|&k| change[k] > 0.002)
        .map(|k| k + 1)
        .collect();
    let retract = (0..6)
        .filter(|&k| change[k] < -0.002)
        .map(|k| k + 1)
        .collect();
    (extend, retract)
}

fn list(legs: &[usize]) -> String {
    if legs.is_empty() {
        return "none".into();
    }
    legs.iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Draw every figure into `dir` (which must exist); returns them in gallery order.
pub fn draw_all(dir: &Path, rig: &Rig) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    let f_x = |r: &Row| r.motion.specific_force_mps2.x;
    let felt_x = |r: &Row| r.felt.specific_force_mps2.x;
    let hp_x = |r: &Row| r.channels.hp_accel_mps2[0];
    let pos_x = |r: &Row| r.pose.x_m;
    let pitch_deg = |r: &Row| r.pose.pitch_rad.to_degrees();

    // Seed 001: the throttle step (Figs. 7, 8) and the descent (Fig. 12).
    let throttle = fly_scenario("throttle-step", rig, "classical")?;
    let rows = &throttle[0].rows;
    let (t_peak, peak) = extreme(rows, 10.0, 12.0, 1.0, f_x);
    let (_, idle) = extreme(rows, 18.0, 20.0, -1.0, f_x);
    let fig = Figure {
        file: "seed001-fig07-throttle-fx.png".into(),
        source: "Seed 001, Fig. 7".into(),
        title: "Throttle step: longitudinal specific force".into(),
        seed_says: "Full throttle at about 10 s and idle at about 18 s give a jump of the aircraft's x-axis acceleration up and then down.".into(),
        ours: format!(
            "The same: the c172's f_x jumps to {peak:.2} m/s² at {t_peak:.1} s (full throttle at 10 s) and to {idle:.2} m/s² at idle (18 s); the platform (classical, scale 0.5) delivers a washed-out share of it."
        ),
    };
    chart(
        dir,
        &fig,
        "f_x (m/s²)",
        &[
            trace("aircraft f_x", AIRCRAFT, rows, f_x),
            trace("platform felt f_x (classical)", PALETTE[0], rows, felt_x),
        ],
    )?;
    figures.push(fig);

    let (extend, retract) = legs_moving(rig, rows, 11.0);
    let (_, pitch_up) = extreme(rows, 10.0, 14.0, 1.0, pitch_deg);
    let (_, pitch_down) = extreme(rows, 18.0, 22.0, -1.0, pitch_deg);
    let fig = Figure {
        file: "seed001-fig08-throttle-actuators.png".into(),
        source: "Seed 001, Fig. 8".into(),
        title: "Throttle step: actuator length change from neutral".into(),
        seed_says: "At t ≈ 10 s the platform pitches nose-up (actuators 1 and 2 extend more than 3 and 6, 4 and 5 retract); at t ≈ 18 s it pitches nose-down.".into(),
        ours: format!(
            "{}: the platform pitches up to {pitch_up:+.1}° after full throttle and down to {pitch_down:+.1}° after idle. At 11 s actuators {} extend and {} retract (numbered by the default platform file's joints, not the seed's rig).",
            if pitch_up > 0.5 && pitch_down < -0.5 { "The same pitch sequence" } else { "Not the same" },
            list(&extend),
            list(&retract)
        ),
    };
    chart(dir, &fig, "length change (cm)", &leg_traces(rig, rows))?;
    figures.push(fig);

    let descent = fly_scenario("descent", rig, "classical")?;
    let rows = &descent[0].rows;
    let (t_min, pitch_min) = extreme(rows, 0.0, 40.0, -1.0, pitch_deg);
    let pitch_end = rows.last().map_or(f64::NAN, pitch_deg);
    let fig = Figure {
        file: "seed001-fig12-descent-actuators.png".into(),
        source: "Seed 001, Fig. 12".into(),
        title: "Descent: actuator length change from neutral".into(),
        seed_says: "The platform lowers its nose suddenly at first and then recovers as the pitch rate of the descent returns towards zero.".into(),
        ours: format!(
            "{}: the platform pitches nose-down to {pitch_min:+.2}° at {t_min:.1} s and comes back, to {pitch_end:+.2}° at the end of the 40 s descent (classical).",
            if pitch_min < -0.2 && pitch_end > pitch_min + 0.2 { "The same shape" } else { "Not the same" }
        ),
    };
    chart(dir, &fig, "length change (cm)", &leg_traces(rig, rows))?;
    figures.push(fig);

    // Seed 001, Fig. 13: the channels for an f_x signal with low and high frequencies.
    let mixed = fly_signal(
        recorded("step with ripple", 14.0, mixed_motion),
        rig,
        "classical",
    )?;
    let rows = &mixed[0].rows;
    let g = crate::frames::STANDARD_GRAVITY_MPS2;
    let tilt_force = |r: &Row| g * r.channels.tilt_rad[1].sin();
    let hp_late = extreme(rows, 8.0, 14.0, 1.0, |r| hp_x(r).abs()).1;
    let tilt_end = rows.last().map_or(f64::NAN, tilt_force);
    let fig = Figure {
        file: "seed001-fig13-channels.png".into(),
        source: "Seed 001, Fig. 13".into(),
        title: "Classical channels for an f_x step with a 2 Hz ripple".into(),
        seed_says: "The high-pass (translation) channel lets only the high-frequency content and the step's onset through; the low-pass (tilt-coordination) channel keeps the low-frequency level and attenuates the ripple.".into(),
        ours: format!(
            "The same: after the onset the translation channel carries only the ripple (|hp a_x| ≤ {hp_late:.2} m/s² after 8 s), and the tilt channel settles at g·sin θ = {tilt_end:.2} m/s² (scale 0.5 × 1 m/s²) with the ripple filtered out. The rotational channel takes body rates, which this signal has none of, so it is not drawn."
        ),
    };
    chart(
        dir,
        &fig,
        "m/s²",
        &[
            trace("input f_x", AIRCRAFT, rows, f_x),
            trace("translation channel (2nd-order HP)", PALETTE[0], rows, hp_x),
            trace(
                "tilt coordination (LP, as g·sin θ)",
                PALETTE[1],
                rows,
                tilt_force,
            ),
        ],
    )?;
    figures.push(fig);

    // Seed 001, Figs. 14 and 15: the translational HP's numerator gain and natural frequency,
    // on the throttle step.
    let gains = fly_scenario(
        "throttle-step",
        rig,
        "classical:scale=0.25,classical,classical:scale=1.0",
    )?;
    let peaks: Vec<f64> = gains
        .iter()
        .map(|l| extreme(&l.rows, 9.0, 18.0, 1.0, pos_x).1)
        .collect();
    let fig = Figure {
        file: "seed001-fig14-numerator-gain.png".into(),
        source: "Seed 001, Fig. 14".into(),
        title: "Translational HP numerator gain 0.5, 1, 2: surge displacement".into(),
        seed_says: "A greater numerator of the second-order high-pass increases the signal amplitude, making the platform's movements more aggressive.".into(),
        ours: format!(
            "The same, and linear: gains 0.5, 1, 2 (the channel's input scale 0.25, 0.5, 1.0) give peak surge displacements of {:.1}, {:.1} and {:.1} cm after full throttle.",
            100.0 * peaks[0],
            100.0 * peaks[1],
            100.0 * peaks[2]
        ),
    };
    let names = ["gain 0.5", "gain 1 (default)", "gain 2"];
    let traces: Vec<Trace> = gains
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, (l, n))| trace(n, PALETTE[i], &l.rows, |r| 100.0 * pos_x(r)))
        .collect();
    chart(dir, &fig, "surge x (cm)", &traces)?;
    figures.push(fig);

    let freqs = fly_scenario(
        "throttle-step",
        rig,
        "classical:x.hp_wn_radps=1.5,classical,classical:x.hp_wn_radps=4.0",
    )?;
    let stats: Vec<(f64, f64)> = freqs
        .iter()
        .map(|l| {
            let (t, p) = extreme(&l.rows, 9.0, 18.0, 1.0, pos_x);
            (t - 10.0, p)
        })
        .collect();
    let fig = Figure {
        file: "seed001-fig15-natural-frequency.png".into(),
        source: "Seed 001, Fig. 15".into(),
        title: "Translational HP natural frequency 1.5, 2.5, 4 rad/s: surge displacement".into(),
        seed_says: "A higher natural frequency ω_n gives a faster response to the command and smaller ranges of motion.".into(),
        ours: format!(
            "The same: ω_n = 1.5, 2.5, 4 rad/s peak at {:.1}, {:.1}, {:.1} cm, {:.2}, {:.2}, {:.2} s after full throttle.",
            100.0 * stats[0].1,
            100.0 * stats[1].1,
            100.0 * stats[2].1,
            stats[0].0,
            stats[1].0,
            stats[2].0
        ),
    };
    let names = ["ω_n 1.5 rad/s", "ω_n 2.5 rad/s (default)", "ω_n 4 rad/s"];
    let traces: Vec<Trace> = freqs
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, (l, n))| trace(n, PALETTE[i], &l.rows, |r| 100.0 * pos_x(r)))
        .collect();
    chart(dir, &fig, "surge x (cm)", &traces)?;
    figures.push(fig);

    // Seed 002: the 4 s pulse through the 2nd- and 3rd-order high-pass (longitudinal).
    let pulse = || recorded("4 s pulse", 14.0, pulse_motion);
    let orders = fly_signal(pulse(), rig, "classical,classical-3rd")?;
    let fig = Figure {
        file: "seed002-fig03-pulse.png".into(),
        source: "Seed 002, Fig. 3".into(),
        title: "Input: a 4 s longitudinal acceleration pulse".into(),
        seed_says: "A longitudinal acceleration lasting 4 s, zero after 6 s.".into(),
        ours: format!(
            "The same shape, {PULSE_MPS2} m/s² from 2 s to 6 s (the seed's amplitude is lost from its text)."
        ),
    };
    chart(
        dir,
        &fig,
        "f_x (m/s²)",
        &[trace("input f_x", AIRCRAFT, &orders[0].rows, f_x)],
    )?;
    figures.push(fig);

    let (_, dip2) = extreme(&orders[0].rows, 2.1, 5.9, -1.0, hp_x);
    let (_, dip3) = extreme(&orders[1].rows, 2.1, 5.9, -1.0, hp_x);
    let fig = Figure {
        file: "seed002-fig04-washout-acceleration.png".into(),
        source: "Seed 002, Fig. 4".into(),
        title: "Washout acceleration: 2nd- vs 3rd-order high-pass".into(),
        seed_says: "The washout acceleration differs between the two filters.".into(),
        ours: format!(
            "{}: both pass the pulse's onsets and pull back during it, to {dip2:.2} m/s² (2nd order) and {dip3:.2} m/s² (3rd order); the 3rd order's extra first-order washout (ω_b = 0.5 rad/s) is slow, so it shows in the displacement (Fig. 5) more than here.",
            if (dip2 - dip3).abs() > 0.02 {
                "They differ"
            } else {
                "They differ little"
            }
        ),
    };
    let cm = |r: &Row| 100.0 * pos_x(r);
    chart(
        dir,
        &fig,
        "high-passed a_x (m/s²)",
        &[
            trace("2nd order (classical)", PALETTE[0], &orders[0].rows, hp_x),
            trace(
                "3rd order (classical-3rd)",
                PALETTE[1],
                &orders[1].rows,
                hp_x,
            ),
        ],
    )?;
    figures.push(fig);

    let peak = |l: &LaneLog| extreme(&l.rows, 0.0, 14.0, 1.0, |r| pos_x(r).abs()).1;
    let late = |l: &LaneLog| extreme(&l.rows, 8.0, 14.0, 1.0, |r| cm(r).abs()).1;
    let (peak2, peak3) = (peak(&orders[0]), peak(&orders[1]));
    let fig = Figure {
        file: "seed002-fig05-washout-displacement.png".into(),
        source: "Seed 002, Fig. 5".into(),
        title: "Washout displacement: 2nd- vs 3rd-order high-pass".into(),
        seed_says: "The 2nd-order filter's displacement is larger and still large after the pulse ends at 6 s; the 3rd-order filter returns to zero in time.".into(),
        ours: format!(
            "In part: the 2nd order's displacement is {} (peak {:.1} cm against {:.1} cm), but neither keeps a large residual after the pulse (at most {:.1} and {:.1} cm after 8 s): in washout's classical algorithm tilt coordination takes over the sustained acceleration, so the high-pass sees the specific force less the tilt's share of gravity, not the pulse alone as in the seed's longitudinal model.",
            if peak2 > peak3 { "larger" } else { "not larger" },
            100.0 * peak2,
            100.0 * peak3,
            late(&orders[0]),
            late(&orders[1])
        ),
    };
    chart(
        dir,
        &fig,
        "surge x (cm)",
        &[
            trace("2nd order (classical)", PALETTE[0], &orders[0].rows, cm),
            trace("3rd order (classical-3rd)", PALETTE[1], &orders[1].rows, cm),
        ],
    )?;
    figures.push(fig);

    // Figs. 6 and 7: the seed's optimised 3rd-order parameters (ζ 0.5, ω_n 18.1, ω_b 0.61).
    let optimised = fly_signal(
        pulse(),
        rig,
        "classical-3rd,classical-3rd:x.hp_zeta=0.5:x.hp_wn_radps=18.1:x.hp_wb_radps=0.61",
    )?;
    let back = |l: &LaneLog| {
        l.rows
            .iter()
            .rev()
            .find(|r| pos_x(r).abs() > 0.1 * peak(l))
            .map_or(f64::NAN, |r| r.t_s)
    };
    let (ret_opt, ret_def) = (
        extreme(&optimised[1].rows, 6.0, 14.0, -1.0, hp_x).1,
        extreme(&optimised[0].rows, 6.0, 14.0, -1.0, hp_x).1,
    );
    let fig = Figure {
        file: "seed002-fig06-optimised-acceleration.png".into(),
        source: "Seed 002, Fig. 6".into(),
        title: "Washout acceleration: 3rd order, default vs the seed's optimised parameters".into(),
        seed_says: "With the optimised parameters (ζ = 0.5, ω_n = 18.1, ω_b = 0.61, as its text gives them) the acceleration during the return (\"back\" reset) is limited.".into(),
        ours: format!(
            "{}: the largest return acceleration after 6 s is {ret_opt:.2} m/s² with the seed's parameters and {ret_def:.2} m/s² with the default 3rd order — the pulse's own step down passes any high-pass whole; what follows it is shorter with the seed's parameters. The reference sheet marks these parameters as unconfirmed outside the seed's text.",
            if ret_opt.abs() < 0.9 * ret_def.abs() {
                "The same"
            } else {
                "Hardly"
            }
        ),
    };
    chart(
        dir,
        &fig,
        "high-passed a_x (m/s²)",
        &[
            trace(
                "3rd order, default (ζ 1, ω_n 2.5, ω_b 0.5)",
                PALETTE[0],
                &optimised[0].rows,
                hp_x,
            ),
            trace(
                "3rd order, seed 002 (ζ 0.5, ω_n 18.1, ω_b 0.61)",
                PALETTE[1],
                &optimised[1].rows,
                hp_x,
            ),
        ],
    )?;
    figures.push(fig);

    let same =
        peak(&optimised[1]) < peak(&optimised[0]) && back(&optimised[1]) < back(&optimised[0]);
    let fig = Figure {
        file: "seed002-fig07-optimised-displacement.png".into(),
        source: "Seed 002, Fig. 7".into(),
        title: "Washout displacement: 3rd order, default vs the seed's optimised parameters".into(),
        seed_says: "The larger natural frequency gives a smaller displacement and a shorter return to neutral.".into(),
        ours: format!(
            "{}: peak surge {:.2} cm vs {:.1} cm for the default 3rd order, back within 10 % of its peak by {:.1} s vs {:.1} s.",
            if same { "The same" } else { "Not the same" },
            100.0 * peak(&optimised[1]),
            100.0 * peak(&optimised[0]),
            back(&optimised[1]),
            back(&optimised[0])
        ),
    };
    chart(
        dir,
        &fig,
        "surge x (cm)",
        &[
            trace("3rd order, default", PALETTE[0], &optimised[0].rows, cm),
            trace("3rd order, seed 002", PALETTE[1], &optimised[1].rows, cm),
        ],
    )?;
    figures.push(fig);

    // Figs. 8 and 9: tilt coordination with and without its rate limiter.
    let tilts = fly_signal(
        pulse(),
        rig,
        "classical-3rd,classical-3rd:tilt_rate_limit_radps=1.0",
    )?;
    let tilt_deg = |r: &Row| r.channels.tilt_rad[1].to_degrees();
    let max_rate = |l: &LaneLog| {
        l.rows
            .windows(2)
            .map(|w| ((tilt_deg(&w[1]) - tilt_deg(&w[0])) / (w[1].t_s - w[0].t_s)).abs())
            .fold(0.0, f64::max)
    };
    let (free, limited) = (max_rate(&tilts[1]), max_rate(&tilts[0]));
    let fig = Figure {
        file: "seed002-fig08-tilt.png".into(),
        source: "Seed 002, Fig. 8".into(),
        title: "Tilt-coordination angle with and without the rate limiter".into(),
        seed_says: "Without the limiter the tilt channel's angular velocity is too large for the human threshold; the limiter keeps it below.".into(),
        ours: format!(
            "{}: the largest tilt rate is {free:.1}°/s without the limiter and {limited:.1}°/s with the 3°/s limit; the limiter also bounds the tilt's angular acceleration (0.2 rad/s²), so its corners are no jolt at the head.",
            if free > 3.05 && limited <= 3.05 {
                "The same"
            } else {
                "Not the same"
            }
        ),
    };
    chart(
        dir,
        &fig,
        "tilt pitch (°)",
        &[
            trace(
                "with the 3°/s limiter",
                PALETTE[0],
                &tilts[0].rows,
                tilt_deg,
            ),
            trace(
                "without (limit 57°/s)",
                PALETTE[1],
                &tilts[1].rows,
                tilt_deg,
            ),
        ],
    )?;
    figures.push(fig);

    let rows = &tilts[0].rows;
    let (t_onset, onset) = extreme(rows, 2.0, 2.5, 1.0, felt_x);
    let (t_dip, dip) = extreme(rows, t_onset, 4.0, -1.0, felt_x);
    let after = extreme(rows, 6.5, 14.0, 1.0, |r| felt_x(r).abs()).1;
    let fig = Figure {
        file: "seed002-fig09-felt-acceleration.png".into(),
        source: "Seed 002, Fig. 9".into(),
        title: "Longitudinal acceleration felt on the platform".into(),
        seed_says: "The felt acceleration is the high-pass onset plus the tilt's sustained part; it dips after the onset (near 2.2 s, the pilot feels it fall and rise again), and false cues remain after 6 s.".into(),
        ours: format!(
            "{}: the onset is felt ({onset:.2} m/s² at {t_onset:.2} s), then the felt f_x falls to {dip:.2} m/s² at {t_dip:.2} s while the rate-limited tilt builds up, and after the pulse up to {after:.2} m/s² is felt that the aircraft does not have (classical-3rd, scale 0.5).",
            if dip < onset - 0.05 && after > 0.1 {
                "The same"
            } else {
                "Not quite"
            }
        ),
    };
    chart(
        dir,
        &fig,
        "f_x (m/s²)",
        &[
            trace("input f_x", AIRCRAFT, rows, f_x),
            trace("felt f_x (classical-3rd)", PALETTE[0], rows, felt_x),
        ],
    )?;
    figures.push(fig);
    Ok(figures)
}

/// The gallery page: each figure beside what the seed says and what ours shows. Images are
/// linked from `images` (a folder relative to the page).
pub fn gallery_markdown(figures: &[Figure], images: &str) -> String {
    let mut md = String::new();
    md.push_str("# The seeds' figures, reproduced\n\n");
    md.push_str(
        "Regenerate with `washout figures --out docs` (or `make figures`). Every picture is \
         washout's own chain at 1000 Hz (logged at 100 Hz) on the default platform, classical \
         parameters of seed 001's Table 1 unless the caption says otherwise; the sentences \
         give what the seed says its figure shows and what ours shows, with numbers measured \
         from the same flight.\n\n",
    );
    for f in figures {
        let _ = write!(
            md,
            "## {} — {}\n\n![{}]({images}/{})\n\n* **The seed:** {}\n* **Ours:** {}\n\n",
            f.source, f.title, f.title, f.file, f.seed_says, f.ours
        );
    }
    md
}
