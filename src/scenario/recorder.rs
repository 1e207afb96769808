//! Output files: `DIR/<label>.csv` per algorithm and `DIR/run.json`. Files are written
//! under temporary names and renamed into place only when all of them are complete, so a
//! failed run never leaves half-written results under the final names.

use super::runner::{Rates, Row, RunResult, Termination};
use crate::error::{Error, Result};
use crate::platform::Rig;
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};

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

/// One CSV line (without the newline).
pub fn format_row(row: &Row, line: &mut String) {
    line.clear();
    push_f64(line, row.t_s);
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
    pub mode: &'a str,
    pub scenario: serde_json::Value,
    pub aircraft: Option<&'a str>,
    pub rates: Rates,
    pub rig: &'a Rig,
}

pub fn run_json(info: &RunInfo, result: &RunResult) -> serde_json::Value {
    let rig = info.rig;
    let termination = match result.termination {
        Termination::Completed => json!({"status": "completed"}),
        Termination::ReachedGround { t_s } => json!({"status": "reached_ground", "t_s": t_s,
            "message": "the aircraft reached altitude 0 m; there is no ground model"}),
        Termination::NonFinite { t_s } => json!({"status": "non_finite", "t_s": t_s}),
    };
    json!({
        "mode": info.mode,
        "scenario": info.scenario,
        "aircraft": info.aircraft,
        "trim": result.trim.map(|t| json!({
            "throttle": t.controls.throttle, "elevator": t.controls.elevator,
            "alpha_rad": t.state.velocity_body_mps.z.atan2(t.state.velocity_body_mps.x),
        })),
        "rates": {"sim_hz": info.rates.sim_hz, "log_hz": info.rates.log_hz},
        "termination": termination,
        "columns": COLUMNS,
        "algorithms": result.lanes.iter().map(|l| json!({
            "label": l.spec.label,
            "algorithm": l.spec.algorithm,
            "csv": format!("{}.csv", l.spec.label),
            "parameters": l.cueing.algorithm().parameters(),
            "limited_steps": l.limiter.limited_steps,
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
    })
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::internal(format!("{}: {e}", path.display()))
}

/// Write every lane's CSV and `run.json` into `dir`, atomically per file set.
pub fn write_outputs(dir: &Path, info: &RunInfo, result: &RunResult) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let mut files: Vec<(PathBuf, String)> = result
        .lanes
        .iter()
        .map(|l| (dir.join(format!("{}.csv", l.spec.label)), csv_text(&l.rows)))
        .collect();
    let json = serde_json::to_string_pretty(&run_json(info, result))
        .map_err(|e| Error::internal(e.to_string()))?;
    files.push((dir.join("run.json"), json + "\n"));
    let mut temps = Vec::new();
    for (path, text) in &files {
        let tmp = path.with_extension("partial");
        let written = std::fs::File::create(&tmp).and_then(|mut f| f.write_all(text.as_bytes()));
        if let Err(e) = written {
            for t in &temps {
                let _ = std::fs::remove_file(t);
            }
            let _ = std::fs::remove_file(&tmp);
            return Err(io_err(&tmp, e));
        }
        temps.push(tmp);
    }
    for ((path, _), tmp) in files.iter().zip(&temps) {
        std::fs::rename(tmp, path).map_err(|e| io_err(path, e))?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}
