//! `washout cue --input FILE.csv`: recorded motion through every algorithm.

use super::args::{CueingArgs, OutArgs, PlatformArgs, RateArgs};
use super::output::commit_run;
use std::path::PathBuf;
use std::process::ExitCode;
use washout::cueing::parse_list;
use washout::error::{InputError, Result};
use washout::outdir::OutDir;
use washout::pipeline::{RecordedSource, fly_into};
use washout::platform::Rig;
use washout::scenario::lane_csv::LaneCsvFiles;
use washout::scenario::recorder::RunInfo;
use washout::scenario::replay;

/// Arguments of `cue`.
#[derive(clap::Args)]
pub struct CueArgs {
    /// Recorded motion: CSV with t_s,f_x_mps2,f_y_mps2,f_z_mps2,p_radps,q_radps,r_radps.
    #[arg(long)]
    input: PathBuf,
    #[command(flatten)]
    cueing: CueingArgs,
    #[command(flatten)]
    platform: PlatformArgs,
    #[command(flatten)]
    out: OutArgs,
    #[command(flatten)]
    rates: RateArgs,
}

/// A recording as a motion source for the simulation step `dt_s` (s). Samples closer than a
/// step to the one before are not seen by the interpolation onto the steps: how many is
/// printed (a recording faster than `--rate` would otherwise lose its peaks without a word).
pub fn load_recording(
    path: &std::path::Path,
    dt_s: f64,
) -> std::result::Result<RecordedSource, InputError> {
    let name = path.display().to_string();
    let samples = replay::load(path)?;
    let unseen = replay::samples_within_a_step(&samples, dt_s);
    if unseen > 0 {
        eprintln!(
            "washout: warning: {name}: {unseen} of {} samples lie between two simulation \
             steps ({} s apart) with no step between their neighbours, so the interpolation \
             onto the steps never sees them; give --rate at least the recording's rate",
            samples.len(),
            dt_s
        );
    }
    Ok(RecordedSource::new(name, samples))
}

pub fn cue(args: CueArgs) -> Result<ExitCode> {
    let rates = args.rates.rates()?;
    let source = load_recording(&args.input, rates.dt_s())?;
    let rig = Rig::load(&args.platform.platform)?;
    let specs = parse_list(&args.cueing.cueing)?;
    let mut out = OutDir::prepare(&args.out.out, "--out")?;
    // Streamed to the CSVs: memory does not grow with the recording's length.
    let mut csv = LaneCsvFiles::stage(&mut out, &specs)?;
    let result = fly_into(source, &rig, &specs, rates, &mut csv)?;
    csv.finish()?;
    let info = RunInfo {
        mode: "cue",
        rates,
        rig: &rig,
    };
    commit_run(out, &info, &result)
}
