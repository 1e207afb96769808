//! `washout bench`: steps per second of each stage and of the whole pipeline, and with
//! `--render` offscreen frame times.

use std::process::ExitCode;
use washout::error::{Error, Result};

/// Shortest time per item (s): below it a measurement is mostly the clock's resolution and
/// the warm-up (1e-300 s reported 0 steps/s for every item).
const MIN_SECONDS: f64 = 0.01;

fn parse_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (MIN_SECONDS..=3600.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "`{s}` is not a number of seconds in [{MIN_SECONDS}, 3600]"
        )),
    }
}

/// Arguments of `bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Seconds spent measuring each item.
    #[arg(long, default_value = "1", value_parser = parse_seconds)]
    seconds: f64,
    /// Also time offscreen rendering of 1280×720 frames (needs a graphics adapter).
    #[arg(long)]
    render: bool,
}

pub fn bench(args: BenchArgs) -> Result<ExitCode> {
    super::frames::check_renderer(args.render)?;
    #[allow(unused_mut)]
    let mut report = washout::bench::run(args.seconds)?;
    #[cfg(feature = "gui")]
    if args.render {
        report.render_1280x720 = vec![
            washout::bench::render(200, 1)?,
            washout::bench::render(200, 4)?,
        ];
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| Error::internal(e.to_string()))?
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!("whole pipeline (c172 at 1000 Hz + algorithm + limiter + IK + felt motion), steps/s:");
    for (k, v) in &report.pipeline_steps_per_s {
        println!("  {k:<18} {v:>14.0}");
    }
    println!(
        "whole pipeline flying `{}` (the limiter at work), steps/s:",
        washout::bench::SCENARIO
    );
    for (k, v) in &report.scenario_pipeline_steps_per_s {
        println!("  {k:<18} {v:>14.0}");
    }
    println!("stages, steps/s:");
    for (k, v) in &report.stage_steps_per_s {
        println!("  {k:<18} {v:>14.0}");
    }
    println!(
        "mpc control step (the joint QP of its four channels) at 100 Hz: mean {:.0} µs, p99 {:.0} µs ({} steps)",
        report.mpc_solve_us.mean, report.mpc_solve_us.p99, report.mpc_solve_us.samples
    );
    for r in &report.render_1280x720 {
        println!(
            "offscreen render + read-back, 1280x720, {}x MSAA on {}: median {:.2} ms, p90 {:.2} ms ({} frames)",
            r.msaa_samples, r.adapter, r.median_ms, r.p90_ms, r.frames
        );
    }
    Ok(ExitCode::SUCCESS)
}
