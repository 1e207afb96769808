//! `washout tune`: search an algorithm's parameters for a rig and write a preset.

use super::args::{AircraftArgs, PlatformArgs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use washout::aircraft::AircraftModel;
use washout::cueing::parse_list;
use washout::error::{InputError, Result};
use washout::pipeline::Rates;
use washout::platform::Rig;
use washout::tune;

/// Arguments of `tune`.
#[derive(clap::Args)]
pub struct TuneArgs {
    /// Base algorithm (any built-in name, e.g. classical, optimal, mpc) or a parameter file.
    #[arg(long, default_value = "classical")]
    cueing: String,
    #[command(flatten)]
    platform: PlatformArgs,
    #[command(flatten)]
    aircraft: AircraftArgs,
    /// Scenarios to tune on (comma-separated names or files).
    #[arg(long, default_value = "throttle-step,roll-turn,descent")]
    scenarios: String,
    /// Scenarios only reported, not tuned on.
    #[arg(long, default_value = "pull-up")]
    holdout: String,
    /// Where to write the preset.
    #[arg(long, default_value = "preset.toml")]
    out: PathBuf,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Optimiser starts run in parallel (the first at the current parameters), 1…16.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=16))]
    starts: u64,
    /// Nelder–Mead iterations per start, 1…10000.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    iterations: u64,
    /// Simulation rate (Hz).
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
}

/// The entries of a comma-separated scenario list (none for an empty or blank list); an
/// empty entry (`a,,b`) or one named twice is an error naming `flag`.
fn split(list: &str, flag: &str) -> std::result::Result<Vec<String>, InputError> {
    if list.trim().is_empty() {
        return Ok(Vec::new());
    }
    let mut names: Vec<String> = Vec::new();
    for (i, entry) in list.split(',').map(str::trim).enumerate() {
        if entry.is_empty() {
            return Err(InputError::new(
                flag,
                format!("entry {} of `{list}` is empty", i + 1),
            ));
        }
        if names.iter().any(|n| n == entry) {
            return Err(InputError::new(flag, format!("`{entry}` is named twice")));
        }
        names.push(entry.to_string());
    }
    Ok(names)
}

/// The simulation rate for `tune`, which scores its flights at 100 Hz: at least that and a
/// whole multiple of it.
fn tune_rates(rate_hz: f64) -> std::result::Result<Rates, InputError> {
    let ratio = rate_hz / 100.0;
    if rate_hz.is_finite() && (ratio < 1.0 || (ratio - ratio.round()).abs() > 1e-9) {
        return Err(InputError::new(
            "--rate",
            format!(
                "tune scores its flights at 100 Hz: the simulation rate {rate_hz} Hz must be a \
                 whole multiple of 100 Hz"
            ),
        ));
    }
    Rates::new(rate_hz, 100.0)
}

/// The preset's label: the stem of `--out`.
fn preset_label(out: &Path) -> String {
    out.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("preset")
        .to_string()
}

/// `--out` must be a file path whose folder exists and is writable, and whose stem is a
/// valid label (the preset's): checked before the search.
fn check_out(out: &Path) -> std::result::Result<(), InputError> {
    let place = format!("--out {}", out.display());
    if out.is_dir() {
        return Err(InputError::new(
            place,
            "is a folder; give the preset's file name",
        ));
    }
    // The preset is written beside it and renamed over it: that would replace a device
    // (`/dev/null`), a pipe or a socket with a plain file.
    if out.exists() && !out.is_file() {
        return Err(InputError::new(
            place,
            "exists and is not a regular file; give the preset's file name",
        ));
    }
    washout::cueing::params::check_label(&preset_label(out))
        .map_err(|why| InputError::new(&place, format!("names the preset's label: {why}")))?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    tempfile::Builder::new()
        .prefix(".washout-probe-")
        .tempfile_in(parent)
        .map(|_| ())
        .map_err(|e| InputError::new(place, format!("cannot write there: {e}")))
}

pub fn tune(args: TuneArgs) -> Result<ExitCode> {
    let rates = tune_rates(args.rate)?;
    let rig = Rig::load(&args.platform.platform)?;
    let model = AircraftModel::load(&args.aircraft.aircraft)?;
    let specs = parse_list(&args.cueing)?;
    let [base] = specs.as_slice() else {
        return Err(InputError::new("--cueing", "tune one algorithm at a time").into());
    };
    tune::check_tunable(base)?;
    let tune_names = split(&args.scenarios, "--scenarios")?;
    let holdout_names = split(&args.holdout, "--holdout")?;
    if tune_names.is_empty() {
        return Err(InputError::new("--scenarios", "at least one scenario").into());
    }
    if let Some(both) = holdout_names.iter().find(|h| tune_names.contains(h)) {
        return Err(InputError::new(
            "--holdout",
            format!("`{both}` is also a tuning scenario (--scenarios): it would not be held out"),
        )
        .into());
    }
    check_out(&args.out)?;
    eprintln!(
        "flying {} scenario(s) once…",
        tune_names.len() + holdout_names.len()
    );
    let motions = tune::capture(&tune_names, &model, &rig, rates)?;
    let holdouts = tune::capture(&holdout_names, &model, &rig, rates)?;
    let bar = indicatif::ProgressBar::new(args.starts * (args.iterations + 12));
    bar.set_style(
        indicatif::ProgressStyle::with_template("tuning {bar:40} {pos} evaluations, {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let progress = |n: usize| bar.set_position(n as u64);
    let started = std::time::Instant::now();
    let search = tune::Search {
        seed: args.seed,
        starts: args.starts as usize,
        iterations: args.iterations,
    };
    let tuned = tune::tune(base, &motions, &rig, rates, search, &progress)?;
    bar.finish_and_clear();
    let preset = tune::preset_toml(&tuned.spec, &preset_label(&args.out))?;
    washout::outdir::write_file_atomically(&args.out, preset.as_bytes())?;
    println!(
        "tuned `{}` in {:.1} s ({} evaluations, seed {}); cost {:.4} → {:.4}",
        base.label,
        started.elapsed().as_secs_f64(),
        tuned.evaluations,
        args.seed,
        tuned.cost_before,
        tuned.cost_after
    );
    println!(
        "| scenario | role | score before | score after | limited before (s) | limited after (s) | min margin after (mm) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (set, role) in [(&motions, "tuned on"), (&holdouts, "held out")] {
        let before = tune::score(base, set, &rig, rates)?;
        let after = tune::score(&tuned.spec, set, &rig, rates)?;
        for (b, a) in before.iter().zip(&after) {
            println!(
                "| {} | {role} | {:.4} | {:.4} | {:.2} | {:.2} | {:.1} |",
                b.scenario,
                b.perceived_error_score,
                a.perceived_error_score,
                b.limited_s,
                a.limited_s,
                a.min_margin_m * 1e3
            );
        }
    }
    let probe = [tune::return_probe(rates)];
    let (before, after) = (
        tune::score(base, &probe, &rig, rates)?,
        tune::score(&tuned.spec, &probe, &rig, rates)?,
    );
    println!(
        "return probe ({:.0} s at rest after a manoeuvre on every axis): pose from neutral at its \
         end {:.4} m / {:.4} rad before, {:.4} m / {:.4} rad after (tolerance {} m / {} rad)",
        tune::RETURN_QUIET_S,
        before[0].end_offset_m,
        before[0].end_offset_rad,
        after[0].end_offset_m,
        after[0].end_offset_rad,
        tune::RETURN_TOLERANCE_M,
        tune::RETURN_TOLERANCE_RAD
    );
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
