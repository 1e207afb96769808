//! Output files: `DIR/<label>.csv` per algorithm (one row per logged instant, the columns
//! below) and `DIR/run.json` (rates, source, parameters, platform, termination, files),
//! staged in an [`OutDir`] so that they appear together or not at all.

use crate::error::{Error, Result};
use crate::outdir::{MANIFEST, OutDir};
use crate::pipeline::{Rates, Row, RunResult};
use crate::platform::Rig;
use serde_json::json;

/// CSV columns, in order.
pub const COLUMNS: &[&str] = &[
    "t_s",
    "throttle",
    "elevator",
    "aileron",
    "rudder",
    "airspeed_mps",
    "alpha_rad",
    "beta_rad",
    "altitude_m",
    "climb_mps",
    "ac_roll_rad",
    "ac_pitch_rad",
    "ac_yaw_rad",
    "f_x_mps2",
    "f_y_mps2",
    "f_z_mps2",
    "p_radps",
    "q_radps",
    "r_radps",
    "sim_f_x_mps2",
    "sim_f_y_mps2",
    "sim_f_z_mps2",
    "sim_p_radps",
    "sim_q_radps",
    "sim_r_radps",
    "plat_x_m",
    "plat_y_m",
    "plat_z_m",
    "plat_roll_rad",
    "plat_pitch_rad",
    "plat_yaw_rad",
    "leg1_m",
    "leg2_m",
    "leg3_m",
    "leg4_m",
    "leg5_m",
    "leg6_m",
    "limited",
    "hp_ax_mps2",
    "hp_ay_mps2",
    "hp_az_mps2",
    "tilt_roll_rad",
    "tilt_pitch_rad",
    "tilt_roll_rate_radps",
    "tilt_pitch_rate_radps",
    "hp_roll_rate_radps",
    "hp_pitch_rate_radps",
    "hp_yaw_rate_radps",
];

fn push_f64(line: &mut String, v: f64) {
    let mut buf = ryu::Buffer::new();
    line.push_str(if v.is_finite() { buf.format(v) } else { "" });
    line.push(',');
}

/// A flight time as written: rounded to the nanosecond, so `k·dt` prints as the log step's
/// instant (`31.31`, not `31.310000000000002`). Exact for every rate up to 100 kHz whose
/// step has at most 9 decimals; for other rates within 0.5 ns of the computed time.
pub fn clean_time_s(t_s: f64) -> f64 {
    if !t_s.is_finite() || t_s.abs() >= 1e9 {
        return t_s;
    }
    format!("{t_s:.9}").parse().unwrap_or(t_s)
}

/// One CSV line (without the newline).
pub fn format_row(row: &Row, line: &mut String) {
    line.clear();
    push_f64(line, clean_time_s(row.t_s));
    match &row.aircraft {
        Some(a) => {
            let (c, o) = (&a.controls, &a.outputs);
            for v in [
                c.throttle,
                c.elevator,
                c.aileron,
                c.rudder,
                o.airspeed_mps,
                o.alpha_rad,
                o.beta_rad,
                o.altitude_m,
                o.climb_mps,
                o.roll_rad,
                o.pitch_rad,
                o.yaw_rad,
            ] {
                push_f64(line, v);
            }
        }
        None => line.push_str(",,,,,,,,,,,,"),
    }
    let m = &row.motion;
    for v in m.specific_force_mps2.iter().chain(m.rates_radps.iter()) {
        push_f64(line, *v);
    }
    for v in row
        .felt
        .specific_force_mps2
        .iter()
        .chain(row.felt.rates_radps.iter())
    {
        push_f64(line, *v);
    }
    for v in row.pose.to_array().iter().chain(row.legs_m.iter()) {
        push_f64(line, *v);
    }
    line.push_str(if row.limited { "1," } else { "0," });
    let c = &row.channels;
    for v in c
        .hp_accel_mps2
        .iter()
        .chain(c.tilt_rad.iter())
        .chain(c.tilt_rate_radps.iter())
        .chain(c.hp_rate_radps.iter())
    {
        push_f64(line, *v);
    }
    line.pop();
}

/// The whole CSV of one lane as text.
pub fn csv_text(rows: &[Row]) -> String {
    let mut out = String::with_capacity(rows.len() * 600);
    out.push_str(&COLUMNS.join(","));
    out.push('\n');
    let mut line = String::with_capacity(600);
    for row in rows {
        format_row(row, &mut line);
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// What `run.json` describes besides the lanes.
pub struct RunInfo<'a> {
    /// The command: `run`, `cue`, `compare`.
    pub mode: &'a str,
    /// Simulation and log rates.
    pub rates: Rates,
    /// The rig flown.
    pub rig: &'a Rig,
}

/// `run.json` of a finished flight whose files are `files`.
pub fn run_json(info: &RunInfo, result: &RunResult, files: &[String]) -> serde_json::Value {
    let rig = info.rig;
    let mut termination = json!({"status": result.termination.status(), "t_s": clean_time_s(result.termination.t_s())});
    if !result.termination.is_complete() {
        termination["message"] = json!(result.termination.to_string());
    }
    let source = &result.source;
    json!({
        "mode": info.mode,
        "source": source,
        "scenario": source.get("scenario").cloned().unwrap_or_else(|| json!({
            "input": source.get("input"), "samples": source.get("samples")})),
        "aircraft": source.get("aircraft"),
        "trim": source.get("trim"),
        "rates": {"sim_hz": info.rates.sim_hz, "log_hz": info.rates.log_hz},
        "termination": termination,
        "columns": COLUMNS,
        "algorithms": result.lanes.iter().map(|l| json!({
            "label": l.spec.label,
            "algorithm": l.spec.algorithm,
            "csv": lane_file(&l.spec.label),
            "rows": l.logged_rows,
            "parameters": l.parameters,
            "limited_steps": l.limited_steps,
            "workspace_planner": l.planner,
            "diagnostics": l.diagnostics,
        })).collect::<Vec<_>>(),
        "platform": {
            "name": rig.name,
            "base_joints_m": rig.base_joints_m.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>(),
            "top_joints_m": rig.top_joints_m.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>(),
            "neutral_z_m": rig.neutral_z_m,
            "leg_min_m": rig.leg_min_m,
            "leg_max_m": rig.leg_max_m,
            "leg_margin_m": rig.leg_margin_m,
            "leg_max_speed_mps": rig.leg_max_speed_mps,
            "pilot_head_m": [rig.pilot_head_m.x, rig.pilot_head_m.y, rig.pilot_head_m.z],
        },
        "files": files,
    })
}

/// The CSV file of a lane.
pub fn lane_file(label: &str) -> String {
    format!("{label}.csv")
}

/// Stage every lane's CSV in `out`.
pub fn stage_lanes(out: &mut OutDir, result: &RunResult) -> Result<()> {
    for lane in &result.lanes {
        out.write(
            &lane_file(&lane.spec.label),
            csv_text(&lane.rows).as_bytes(),
        )?;
    }
    Ok(())
}

/// Stage `run.json`, listing every file staged or kept so far and itself.
pub fn stage_manifest(out: &mut OutDir, info: &RunInfo, result: &RunResult) -> Result<()> {
    let mut files = out.names();
    files.push(MANIFEST.to_string());
    let json = serde_json::to_string_pretty(&run_json(info, result, &files))
        .map_err(|e| Error::internal(e.to_string()))?;
    out.write(MANIFEST, (json + "\n").as_bytes())
}
