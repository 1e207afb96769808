//! `washout compare SCENARIO|--input FILE`: every algorithm on identical motion, scored;
//! lane CSVs, plots, rig strips at key instants, metrics.csv, report.md, run.json.

use super::args::{AircraftArgs, PlatformArgs, RateArgs};
use super::output::commit_run;
use std::path::PathBuf;
use std::process::ExitCode;
use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::error::{InputError, Result};
use washout::evaluate::compare::{self, Described};
use washout::outdir::OutDir;
use washout::pipeline::{AircraftSource, MotionSource, RunResult, fly};
use washout::platform::Rig;
use washout::scenario::Scenario;
use washout::scenario::recorder::RunInfo;

/// Arguments of `compare`.
#[derive(clap::Args)]
pub struct CompareArgs {
    /// Built-in scenario or scenario file (or use --input).
    scenario: Option<String>,
    /// Recorded motion CSV instead of a scenario (as for `cue`).
    #[arg(long)]
    input: Option<PathBuf>,
    /// Names, files and inline variants (`classical:x.hp_wn=4.0`), comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    cueing: String,
    #[command(flatten)]
    aircraft: AircraftArgs,
    #[command(flatten)]
    platform: PlatformArgs,
    /// Output folder.
    #[arg(long, default_value = "compare")]
    out: PathBuf,
    #[command(flatten)]
    rates: RateArgs,
}

pub fn compare(args: CompareArgs) -> Result<ExitCode> {
    let rates = args.rates.rates()?;
    let rig = Rig::load(&args.platform.platform)?;
    let specs = parse_list(&args.cueing)?;
    let (source, title, described, key_times): (Box<dyn MotionSource>, _, _, _) =
        match (args.scenario, args.input) {
            (Some(name), None) => {
                let scenario = Scenario::load(&name)?;
                let model = AircraftModel::load(&args.aircraft.aircraft)?;
                let described = format!(
                    "scenario `{}` ({}), aircraft {}",
                    scenario.name, scenario.description, model.name
                );
                (
                    Box::new(AircraftSource::scripted(&model, &scenario, rates.dt_s())?),
                    scenario.name.clone(),
                    described,
                    compare::key_times(&scenario),
                )
            }
            (None, Some(path)) => {
                let name = path.display().to_string();
                (
                    Box::new(super::cue::load_recording(&path, rates.dt_s())?),
                    name.clone(),
                    format!("recorded motion `{name}`"),
                    Vec::new(),
                )
            }
            _ => {
                return Err(InputError::new(
                    "compare",
                    "give either a SCENARIO or --input FILE.csv (not both)",
                )
                .into());
            }
        };
    let mut out = OutDir::prepare(&args.out, "--out")?;
    let result = fly(source, &rig, &specs, rates)?;
    let mut notes = Vec::new();
    let images = key_instant_strips(&mut out, &result, &rig, &key_times, &mut notes);
    let info = RunInfo {
        mode: "compare",
        rates,
        rig: &rig,
    };
    let described = Described {
        title: &title,
        source: &described,
    };
    compare::stage(&mut out, &described, &info, &result, images, &notes)?;
    commit_run(out, &info, &result)
}

/// Rig strips at the key instants; a rendering failure becomes a note in the report.
#[cfg(feature = "gui")]
fn key_instant_strips(
    out: &mut OutDir,
    result: &RunResult,
    rig: &Rig,
    key_times: &[f64],
    notes: &mut Vec<String>,
) -> Vec<(String, String)> {
    washout::render::frames::key_instant_strips(out, &result.lanes, rig, key_times).unwrap_or_else(
        |e| {
            notes.push(format!("Rig frames at key instants were not rendered: {e}"));
            Vec::new()
        },
    )
}

/// Without the renderer, the report says why it has no rig strips.
#[cfg(not(feature = "gui"))]
fn key_instant_strips(
    _: &mut OutDir,
    _: &RunResult,
    _: &Rig,
    _: &[f64],
    notes: &mut Vec<String>,
) -> Vec<(String, String)> {
    notes.push("Rig frames at key instants need the `gui` feature; this build has none.".into());
    Vec::new()
}
