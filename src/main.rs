//! The `washout` command line: parse arguments, call into the library, map errors to exit
//! codes (2: bad input, 1: internal failure, 3: the run ended before the scenario's end).

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use washout::aircraft::AircraftModel;
use washout::cueing::{optimal, parse_list};
use washout::error::{Error, InputError, Result};
use washout::platform::Rig;
use washout::scenario::recorder::{RunInfo, write_outputs};
use washout::scenario::{Rates, Scenario, Termination, replay, run_motion, run_scenario};

#[derive(Parser)]
#[command(
    name = "washout",
    version,
    about = "Motion-cueing workbench: aircraft → washout → Stewart platform"
)]
struct Cli {
    /// Without a command, `washout` opens the interactive session (`fly`) when a display is
    /// available and otherwise explains how to run headless.
    #[command(subcommand)]
    command: Option<Command>,
}

/// Offscreen frames of the rig (`--render`).
#[derive(clap::Args, Debug, Clone)]
struct RenderArgs {
    /// Also write PNG frames of each rig and side-by-side strips to DIR/frames/.
    #[arg(long)]
    render: bool,
    /// Frames per second of simulation time.
    #[arg(long, default_value_t = 10.0)]
    fps: f64,
    /// Frame size of one rig, WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "640x360")]
    size: String,
    /// Multisampling of the frames: 1 (fastest on software adapters) or 4 (anti-aliased).
    #[arg(long, default_value_t = 4)]
    msaa: u32,
    /// Camera: azimuth (deg from forward toward right), elevation (deg), distance (m).
    #[arg(long, default_value = "65,18,3.4")]
    camera: String,
}

impl RenderArgs {
    fn settings(&self) -> std::result::Result<washout::render::frames::FrameSettings, InputError> {
        if !self.fps.is_finite() || self.fps <= 0.0 || self.fps > 1000.0 {
            return Err(InputError::new(
                "--fps",
                format!("{} is not a frame rate in 0…1000 fps", self.fps),
            ));
        }
        let size_err = || {
            InputError::new(
                "--size",
                format!("`{}` is not WIDTHxHEIGHT with each 16…8192", self.size),
            )
        };
        let (w, h) = self.size.split_once(['x', 'X']).ok_or_else(size_err)?;
        let (width, height): (u32, u32) = (
            w.trim().parse().map_err(|_| size_err())?,
            h.trim().parse().map_err(|_| size_err())?,
        );
        if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
            return Err(size_err());
        }
        let cam_err = || {
            InputError::new(
                "--camera",
                format!(
                    "`{}` is not AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_M",
                    self.camera
                ),
            )
        };
        let v: Vec<f64> = self
            .camera
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| cam_err())?;
        if v.len() != 3
            || v.iter().any(|x| !x.is_finite())
            || !(0.3..=30.0).contains(&v[2])
            || !(-89.0..=89.0).contains(&v[1])
        {
            return Err(cam_err());
        }
        let camera = washout::render::OrbitCamera {
            azimuth_deg: v[0],
            elevation_deg: v[1],
            distance_m: v[2],
            ..Default::default()
        };
        if self.msaa != 1 && self.msaa != 4 {
            return Err(InputError::new(
                "--msaa",
                format!("{} is not 1 or 4", self.msaa),
            ));
        }
        Ok(washout::render::frames::FrameSettings {
            fps: self.fps,
            width,
            height,
            camera,
            msaa_samples: self.msaa,
        })
    }
}

#[derive(clap::Args, Debug, Clone)]
struct FlyArgs {
    #[arg(long, default_value = "c172")]
    aircraft: String,
    #[arg(long, default_value = "default")]
    platform: String,
    /// Algorithm(s) to run side by side (1–4, comma-separated names or files).
    #[arg(long)]
    cueing: Option<String>,
    /// Joystick and keyboard mapping file (default: the built-in controls/default.toml).
    #[arg(long)]
    controls: Option<String>,
    /// Trimmed start (m/s, m).
    #[arg(long, default_value_t = 50.0)]
    airspeed: f64,
    #[arg(long, default_value_t = 1000.0)]
    altitude: f64,
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Close the window after this many seconds (with --screenshot: after saving it).
    #[arg(long = "exit-after")]
    exit_after: Option<f64>,
    /// Save what the window shows to this PNG before exiting (needs --exit-after).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Ignore stored settings (camera, algorithms) and do not overwrite them.
    #[arg(long)]
    fresh: bool,
    /// Start by playing this scenario (built-in name or file) instead of the pilot's controls.
    #[arg(long)]
    scenario: Option<String>,
}

fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|v| !v.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|v| !v.is_empty())
}

fn fly(args: FlyArgs) -> Result<ExitCode> {
    if !has_display() {
        return Err(InputError::new("fly", "no display (DISPLAY / WAYLAND_DISPLAY not set): run headless with `washout run SCENARIO --render`, or use `xvfb-run -a washout fly`").into());
    }
    if let Some(t) = args.exit_after
        && (!t.is_finite() || t < 0.0)
    {
        return Err(InputError::new(
            "--exit-after",
            format!("{t} is not a number of seconds ≥ 0"),
        )
        .into());
    }
    if args.screenshot.is_some() && args.exit_after.is_none() {
        return Err(InputError::new("--screenshot", "needs --exit-after SECONDS").into());
    }
    let rates = Rates::new(args.rate, args.rate)?;
    let model = AircraftModel::load(&args.aircraft)?;
    let rig = Rig::load(&args.platform)?;
    let cueing_given = args.cueing.is_some();
    let specs = parse_list(args.cueing.as_deref().unwrap_or("classical"))?;
    if specs.len() > 4 {
        return Err(InputError::new("--cueing", "at most 4 algorithms side by side").into());
    }
    let controls = washout::app::input::ControlsConfig::load(args.controls.as_deref())?;
    let mut session = washout::app::session::LiveSession::new(
        model,
        rig,
        &specs,
        args.airspeed,
        args.altitude,
        rates.sim_hz,
    )
    .map_err(|e| InputError::new("--airspeed", e.to_string()))?;
    if let Some(name) = &args.scenario {
        let scenario = Scenario::load(name)?;
        session
            .play_scenario(scenario)
            .map_err(|e| InputError::new(name, e.to_string()))?;
    }
    washout::app::window::run(washout::app::window::FlyOptions {
        session,
        controls,
        exit_after_s: args.exit_after,
        screenshot: args.screenshot,
        fresh: args.fresh,
        cueing_given,
    })
    .map_err(|e| Error::internal(format!("the window failed: {e}")))?;
    Ok(ExitCode::SUCCESS)
}

/// `washout compare`: run, score, write CSVs, run.json, metrics.csv and report.md.
fn compare(
    scenario: Option<String>,
    input: Option<PathBuf>,
    cueing: &str,
    aircraft: &str,
    platform: &str,
    out: &std::path::Path,
    rates: Rates,
) -> Result<ExitCode> {
    use washout::evaluate::{self, report};
    let rig = Rig::load(platform)?;
    let specs = parse_list(cueing)?;
    let mut key_times: Vec<f64> = Vec::new();
    let (result, info_scenario, model_name, title, source) = match (scenario, input) {
        (Some(name), None) => {
            let scenario = Scenario::load(&name)?;
            // Key instants: just before the first event, and 3 s after each event.
            key_times = scenario
                .event
                .iter()
                .map(|e| e.t_s + 3.0)
                .filter(|t| *t <= scenario.duration_s)
                .collect();
            if let Some(first) = scenario.event.iter().map(|e| e.t_s).reduce(f64::min) {
                key_times.insert(0, (first - 0.5).max(0.0));
            }
            let model = AircraftModel::load(aircraft)?;
            let result = run_scenario(&scenario, &model, &rig, &specs, rates)?;
            let json =
                serde_json::to_value(&scenario).map_err(|e| Error::internal(e.to_string()))?;
            let source = format!(
                "scenario `{}` ({}), aircraft {}",
                scenario.name, scenario.description, model.name
            );
            (
                result,
                json,
                Some(model.name),
                scenario.name.clone(),
                source,
            )
        }
        (None, Some(path)) => {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(&path)
                .map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
            let samples = replay::parse(&name, &text)?;
            let result = run_motion(
                &replay::resample(&samples, rates.dt_s()),
                &rig,
                &specs,
                rates,
            )?;
            (
                result,
                serde_json::json!({"input": name, "samples": samples.len()}),
                None,
                name.clone(),
                format!("recorded motion `{name}`"),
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
    let info = RunInfo {
        mode: "compare",
        scenario: info_scenario,
        aircraft: model_name.as_deref(),
        rates,
        rig: &rig,
    };
    let mut files = write_outputs(out, &info, &result)?;
    let thresholds = evaluate::Thresholds::default();
    let entries: Vec<report::Entry> = result
        .lanes
        .iter()
        .map(|l| report::Entry {
            label: l.spec.label.clone(),
            algorithm: l.spec.algorithm.clone(),
            parameters: l.cueing.algorithm().parameters(),
            metrics: evaluate::evaluate(&l.rows, &rig, &thresholds),
        })
        .collect();
    let mut images =
        washout::evaluate::plots::write_all(out, &result.lanes, &rig).map_err(Error::internal)?;
    let mut notes = Vec::new();
    match key_instant_strips(out, &result, &rig, &key_times) {
        Ok(strips) => images.extend(strips),
        Err(e) => notes.push(format!("Rig frames at key instants were not rendered: {e}")),
    }
    for (name, text) in [
        ("metrics.csv", report::metrics_csv(&entries)),
        (
            "report.md",
            report::report_md(&title, &source, &rig.name, &entries, &images, &notes),
        ),
    ] {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| Error::internal(format!("{}: {e}", path.display())))?;
        files.push(path);
    }
    report_files(&files);
    Ok(finish(&result.termination))
}

/// Side-by-side rig frames at key instants (`key_t<seconds>.png`); instants default to four
/// evenly spaced ones.
fn key_instant_strips(
    out: &std::path::Path,
    result: &washout::scenario::RunResult,
    rig: &Rig,
    times: &[f64],
) -> std::result::Result<Vec<(String, String)>, String> {
    use washout::render::frames::{rig_state, row_at, side_by_side, write_png};
    let end = result
        .lanes
        .iter()
        .filter_map(|l| l.rows.last())
        .map(|r| r.t_s)
        .fold(f64::INFINITY, f64::min);
    if !end.is_finite() {
        return Ok(Vec::new());
    }
    let mut times: Vec<f64> = times.to_vec();
    if times.is_empty() {
        times = (1..=4).map(|k| end * k as f64 / 5.0).collect();
    }
    times.dedup_by(|a, b| (*a - *b).abs() < 0.05);
    let mut offscreen = washout::render::Offscreen::new(480, 300).map_err(|e| e.to_string())?;
    let camera = washout::render::OrbitCamera::default();
    let mut written = Vec::new();
    for t in times {
        let mut frames = Vec::new();
        for lane in &result.lanes {
            let items = washout::render::scene::build(rig, &rig_state(row_at(&lane.rows, t)));
            frames.push((
                lane.spec.label.clone(),
                offscreen
                    .render(&items, &camera)
                    .map_err(|e| e.to_string())?,
            ));
        }
        let file = format!("key_t{:05.1}.png", t);
        write_png(&out.join(&file), &side_by_side(&frames, t))?;
        written.push((file, format!("rigs at t = {t:.1} s")));
    }
    Ok(written)
}

#[allow(clippy::too_many_arguments)]
fn tune_command(
    cueing: &str,
    platform: &str,
    aircraft: &str,
    scenarios: &str,
    holdout: &str,
    out: &std::path::Path,
    seed: u64,
    starts: usize,
    iterations: u64,
    rate: f64,
) -> Result<ExitCode> {
    use washout::tune;
    let rates = Rates::new(rate, 100.0)?;
    let rig = Rig::load(platform)?;
    let model = AircraftModel::load(aircraft)?;
    let specs = parse_list(cueing)?;
    let [base] = specs.as_slice() else {
        return Err(InputError::new("--cueing", "tune one algorithm at a time").into());
    };
    if !(1..=16).contains(&starts) || !(1..=10_000).contains(&iterations) {
        return Err(
            InputError::new("--starts/--iterations", "starts 1…16, iterations 1…10000").into(),
        );
    }
    let split = |l: &str| {
        l.split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect::<Vec<_>>()
    };
    let (tune_names, holdout_names) = (split(scenarios), split(holdout));
    if tune_names.is_empty() {
        return Err(InputError::new("--scenarios", "at least one scenario").into());
    }
    eprintln!(
        "flying {} scenario(s) once…",
        tune_names.len() + holdout_names.len()
    );
    let motions = tune::fly(&tune_names, &model, rates)?;
    let holdouts = tune::fly(&holdout_names, &model, rates)?;
    let bar = indicatif::ProgressBar::new(starts as u64 * (iterations + 12));
    bar.set_style(
        indicatif::ProgressStyle::with_template("tuning {bar:40} {pos} evaluations, {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let progress = |n: usize| bar.set_position(n as u64);
    let started = std::time::Instant::now();
    let tuned = tune::tune(
        base,
        &motions,
        &rig,
        rates,
        tune::Search {
            seed,
            starts,
            iterations,
        },
        &progress,
    )?;
    bar.finish_and_clear();
    let label = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("preset")
        .to_string();
    std::fs::write(out, tune::preset_toml(&tuned.spec, &label)?)
        .map_err(|e| Error::internal(format!("{}: {e}", out.display())))?;
    println!(
        "tuned `{}` in {:.1} s ({} evaluations, seed {seed}); cost {:.4} → {:.4}",
        base.label,
        started.elapsed().as_secs_f64(),
        tuned.evaluations,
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
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Render frames after a run, with a progress line on stderr.
fn render_frames(
    out: &std::path::Path,
    result: &washout::scenario::RunResult,
    rig: &Rig,
    settings: &washout::render::frames::FrameSettings,
) -> Result<()> {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("rendering frames {bar:40} {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let dir =
        washout::render::frames::write_frames(out, &result.lanes, rig, settings, |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
        .map_err(|e| Error::internal(format!("rendering failed: {e}")))?;
    bar.finish_and_clear();
    println!("wrote {}", dir.display());
    Ok(())
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario and run it through the cueing algorithms and the platform.
    Run {
        /// Built-in scenario (throttle-step, descent, roll-turn) or a scenario file.
        scenario: String,
        /// Comma-separated algorithm names or parameter files, or `all`.
        #[arg(long, default_value = "classical")]
        cueing: String,
        /// Built-in aircraft (c172, navion) or an aircraft file.
        #[arg(long, default_value = "c172")]
        aircraft: String,
        /// Built-in platform (default) or a platform file.
        #[arg(long, default_value = "default")]
        platform: String,
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Simulation rate (Hz).
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// CSV rate (Hz); must divide the simulation rate.
        #[arg(long = "log-rate", default_value_t = 100.0)]
        log_rate: f64,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Fly the aircraft interactively (joystick or keyboard) and watch the platforms live.
    Fly(FlyArgs),
    /// Replay recorded motion (CSV) through the cueing algorithms and the platform.
    Cue {
        #[arg(long)]
        input: PathBuf,
        #[arg(long, default_value = "classical")]
        cueing: String,
        #[arg(long, default_value = "default")]
        platform: String,
        #[arg(long, default_value = "out")]
        out: PathBuf,
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        #[arg(long = "log-rate", default_value_t = 100.0)]
        log_rate: f64,
    },
    /// Run several algorithms on identical motion and score them by perceived motion and rig use.
    Compare {
        /// Built-in scenario or scenario file (or use --input).
        scenario: Option<String>,
        /// Recorded motion CSV instead of a scenario (as for `cue`).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Names, files and inline variants (`classical:x.hp_wn=4.0`), comma-separated, or `all`.
        #[arg(long, default_value = "all")]
        cueing: String,
        #[arg(long, default_value = "c172")]
        aircraft: String,
        #[arg(long, default_value = "default")]
        platform: String,
        #[arg(long, default_value = "compare")]
        out: PathBuf,
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        #[arg(long = "log-rate", default_value_t = 100.0)]
        log_rate: f64,
    },
    /// Tune an algorithm's parameters for a rig: minimise the perceived-motion error over
    /// scenarios with no limiter action and a stroke margin kept.
    Tune {
        /// Base algorithm (classical, classical-3rd, deadzone) or a parameter file.
        #[arg(long, default_value = "classical")]
        cueing: String,
        #[arg(long, default_value = "default")]
        platform: String,
        #[arg(long, default_value = "c172")]
        aircraft: String,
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
        /// Optimiser starts run in parallel (the first at the current parameters).
        #[arg(long, default_value_t = 2)]
        starts: usize,
        /// Nelder–Mead iterations per start.
        #[arg(long, default_value_t = 200)]
        iterations: u64,
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
    },
    /// Print the design of an algorithm (`optimal`: LQR problems and solutions).
    Design {
        /// Algorithm to design: `optimal` or a parameter file with `algorithm = "optimal"`.
        algorithm: String,
        #[arg(long)]
        json: bool,
    },
    /// Steps per second of each stage and of the whole pipeline.
    Bench {
        #[arg(long)]
        json: bool,
        /// Seconds spent measuring each item.
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
        /// Also time offscreen rendering of 1280×720 frames (needs a graphics adapter).
        #[arg(long)]
        render: bool,
    },
}

fn report_files(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}

fn finish(termination: &Termination) -> ExitCode {
    match termination {
        Termination::Completed => ExitCode::SUCCESS,
        Termination::ReachedGround { t_s } => {
            eprintln!(
                "washout: the run ended at t = {t_s:.3} s: the aircraft reached altitude 0 m (there is no ground model); outputs hold the flight up to then"
            );
            ExitCode::from(3)
        }
        Termination::NonFinite { t_s } => {
            eprintln!(
                "washout: the run ended at t = {t_s:.3} s: the flight model produced a non-finite state; outputs hold the flight up to then"
            );
            ExitCode::from(1)
        }
    }
}

fn matrix(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn design(algorithm: &str, as_json: bool) -> Result<String> {
    use std::fmt::Write as _;
    let mut out = String::new();
    let specs = parse_list(algorithm)?;
    let params = match specs.first().map(|s| &s.params) {
        Some(washout::cueing::params::AlgorithmParams::Optimal(p)) if specs.len() == 1 => *p,
        _ => return Err(InputError::new("design", format!("`{algorithm}` is not an optimal-control algorithm; only `optimal` has a design to print")).into()),
    };
    let designs = optimal::design(&params).map_err(Error::internal)?;
    if as_json {
        let channels: Vec<_> = designs
            .iter()
            .map(|d| {
                serde_json::json!({
                    "name": d.name,
                    "A": matrix(&d.a), "B": matrix(&d.b), "Q": matrix(&d.q), "R": matrix(&d.r),
                    "N": d.n.as_ref().map(matrix),
                    "P": matrix(&d.solution.p), "K": matrix(&d.solution.k),
                    "riccati_relative_residual": d.solution.relative_residual,
                    "closed_loop_eigenvalues": d.closed_loop_eigenvalues.iter().map(|e| [e.0, e.1]).collect::<Vec<_>>(),
                    "filter": {"A": matrix(&d.filter_a), "B": matrix(&d.filter_b), "C": matrix(&d.filter_c), "D": matrix(&d.filter_d)},
                })
            })
            .collect();
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({"channels": channels}))
                .map_err(|e| Error::internal(e.to_string()))?
        );
        return Ok(out);
    }
    for d in &designs {
        let _ = writeln!(out, "== {} ==", d.name);
        let _ = writeln!(
            out,
            "A' P + P A - (P B + N) R^-1 (B' P + N') + Q = 0, K = R^-1 (B' P + N'), N = 0"
        );
        let _ = writeln!(out, "A ={:.5}B ={:.5}Q ={:.5}R ={:.5}", d.a, d.b, d.q, d.r);
        let _ = writeln!(out, "P ={:.6}K ={:.6}", d.solution.p, d.solution.k);
        let _ = writeln!(
            out,
            "Riccati relative residual: {:.3e}",
            d.solution.relative_residual
        );
        let _ = writeln!(out, "closed-loop eigenvalues:");
        for e in &d.closed_loop_eigenvalues {
            let _ = writeln!(out, "  {:+.6} {:+.6}i", e.0, e.1);
        }
        let _ = writeln!(out, "washout filter W(s) = C (sI - A)^-1 B + D:");
        let _ = writeln!(
            out,
            "A ={:.5}B ={:.5}C ={:.5}D ={:.5}",
            d.filter_a, d.filter_b, d.filter_c, d.filter_d
        );
    }
    Ok(out)
}

/// Write to stdout; a closed pipe (`| head`) ends the output quietly.
fn emit(text: &str) {
    use std::io::Write as _;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn run(cli: Cli) -> Result<ExitCode> {
    let Some(command) = cli.command else {
        if has_display() {
            let Ok(Cli {
                command: Some(Command::Fly(args)),
            }) = Cli::try_parse_from(["washout", "fly"])
            else {
                return Err(Error::internal("default fly arguments did not parse"));
            };
            return fly(args);
        }
        return Err(InputError::new(
            "washout",
            "no display for the interactive session; headless: `washout run throttle-step --cueing all --render --out out` (see `washout --help`)",
        )
        .into());
    };
    match command {
        Command::Fly(args) => fly(args),
        Command::Run {
            scenario,
            cueing,
            aircraft,
            platform,
            out,
            rate,
            log_rate,
            render,
        } => {
            let rates = Rates::new(rate, log_rate)?;
            let frame_settings = render.settings()?;
            let scenario = Scenario::load(&scenario)?;
            let model = AircraftModel::load(&aircraft)?;
            let rig = Rig::load(&platform)?;
            let specs = parse_list(&cueing)?;
            let result = run_scenario(&scenario, &model, &rig, &specs, rates)?;
            let info = RunInfo {
                mode: "run",
                scenario: serde_json::to_value(&scenario)
                    .map_err(|e| Error::internal(e.to_string()))?,
                aircraft: Some(&model.name),
                rates,
                rig: &rig,
            };
            report_files(&write_outputs(&out, &info, &result)?);
            if render.render {
                render_frames(&out, &result, &rig, &frame_settings)?;
            }
            Ok(finish(&result.termination))
        }
        Command::Cue {
            input,
            cueing,
            platform,
            out,
            rate,
            log_rate,
        } => {
            let rates = Rates::new(rate, log_rate)?;
            let name = input.display().to_string();
            let text = std::fs::read_to_string(&input)
                .map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
            let samples = replay::parse(&name, &text)?;
            let rig = Rig::load(&platform)?;
            let specs = parse_list(&cueing)?;
            let result = run_motion(
                &replay::resample(&samples, rates.dt_s()),
                &rig,
                &specs,
                rates,
            )?;
            let info = RunInfo {
                mode: "cue",
                scenario: serde_json::json!({"input": name, "samples": samples.len()}),
                aircraft: None,
                rates,
                rig: &rig,
            };
            report_files(&write_outputs(&out, &info, &result)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare {
            scenario,
            input,
            cueing,
            aircraft,
            platform,
            out,
            rate,
            log_rate,
        } => compare(
            scenario,
            input,
            &cueing,
            &aircraft,
            &platform,
            &out,
            Rates::new(rate, log_rate)?,
        ),
        Command::Tune {
            cueing,
            platform,
            aircraft,
            scenarios,
            holdout,
            out,
            seed,
            starts,
            iterations,
            rate,
        } => tune_command(
            &cueing, &platform, &aircraft, &scenarios, &holdout, &out, seed, starts, iterations,
            rate,
        ),
        Command::Design { algorithm, json } => {
            emit(&design(&algorithm, json)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            json,
            seconds,
            render,
        } => {
            if !seconds.is_finite() || seconds <= 0.0 {
                return Err(
                    InputError::new("--seconds", "must be a positive number of seconds").into(),
                );
            }
            let mut report = washout::bench::run(seconds)?;
            if render {
                report.render_1280x720 = vec![
                    washout::bench::render(200, 1)?,
                    washout::bench::render(200, 4)?,
                ];
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report)
                        .map_err(|e| Error::internal(e.to_string()))?
                );
            } else {
                println!(
                    "whole pipeline (c172 at 1000 Hz + algorithm + limiter + IK + felt motion), steps/s:"
                );
                for (k, v) in &report.pipeline_steps_per_s {
                    println!("  {k:<18} {v:>14.0}");
                }
                println!("stages, steps/s:");
                for (k, v) in &report.stage_steps_per_s {
                    println!("  {k:<18} {v:>14.0}");
                }
                for r in &report.render_1280x720 {
                    println!(
                        "offscreen render + read-back, 1280x720, {}x MSAA on {}: median {:.2} ms, p90 {:.2} ms ({} frames)",
                        r.msaa_samples, r.adapter, r.median_ms, r.p90_ms, r.frames
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(Error::Input(e)) => {
            eprintln!("washout: error: {e}");
            ExitCode::from(2)
        }
        Err(Error::Internal(e)) => {
            eprintln!("washout: internal error: {e}");
            ExitCode::from(1)
        }
    }
}
