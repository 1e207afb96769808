//! `washout run SCENARIO`: fly a scenario through every algorithm; lane CSVs, run.json and,
//! with `--render`, frames.

use super::args::{AircraftArgs, CueingArgs, OutArgs, PlatformArgs, RateArgs, RenderArgs};
use super::output::commit_run;
use std::process::ExitCode;
use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::error::Result;
use washout::outdir::OutDir;
use washout::pipeline::{AircraftSource, fly, fly_into};
use washout::platform::Rig;
use washout::scenario::Scenario;
use washout::scenario::lane_csv::LaneCsvFiles;
use washout::scenario::recorder::{self, RunInfo};

/// Arguments of `run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Built-in scenario (throttle-step, descent, roll-turn, pull-up) or a scenario file.
    scenario: String,
    #[command(flatten)]
    cueing: CueingArgs,
    #[command(flatten)]
    aircraft: AircraftArgs,
    #[command(flatten)]
    platform: PlatformArgs,
    #[command(flatten)]
    out: OutArgs,
    #[command(flatten)]
    rates: RateArgs,
    #[command(flatten)]
    render: RenderArgs,
}

pub fn run(args: RunArgs) -> Result<ExitCode> {
    let rates = args.rates.rates()?;
    let scenario = Scenario::load(&args.scenario)?;
    let model = AircraftModel::load(&args.aircraft.aircraft)?;
    let rig = Rig::load(&args.platform.platform)?;
    let specs = parse_list(&args.cueing.cueing)?;
    super::frames::check(&args.render)?;
    let mut out = OutDir::prepare(&args.out.out, "--out")?;
    // Staged before the flight: a `frames/` there that washout did not write is refused
    // before any work, not after it.
    let frames = if args.render.render {
        Some(out.stage_dir(super::frames::FOLDER)?)
    } else {
        None
    };
    let source = AircraftSource::scripted(&model, &scenario, rates.dt_s())?;
    let (result, rendered) = if let Some(frames) = frames {
        // The frames need the rows: kept in memory.
        let result = fly(source, &rig, &specs, rates)?;
        recorder::stage_lanes(&mut out, &result)?;
        // A rendering failure (no adapter) keeps the CSVs and run.json, then reports it.
        let rendered = super::frames::render(&mut out, &frames, &result, &rig, &args.render);
        (result, rendered)
    } else {
        // Streamed to the CSVs: memory does not grow with the flight.
        let mut csv = LaneCsvFiles::stage(&mut out, &specs)?;
        let result = fly_into(source, &rig, &specs, rates, &mut csv)?;
        csv.finish()?;
        (result, Ok(()))
    };
    let info = RunInfo {
        mode: "run",
        rates,
        rig: &rig,
    };
    let code = commit_run(out, &info, &result)?;
    rendered.map(|_| code)
}
