//! `washout fly`: the interactive session in a window.

use super::args::{AircraftArgs, PlatformArgs};
use super::has_display;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;
use washout::aircraft::AircraftModel;
use washout::app::session::{LiveSession, MAX_LANES};
use washout::cueing::parse_list;
use washout::error::{Error, InputError, Result};
use washout::pipeline::Rates;
use washout::platform::Rig;
use washout::scenario::Scenario;
use washout::sources::{LiveTiming, SourceSpec};

fn in_range(s: &str, lo: f64, hi: f64, what: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not {what} in {lo}…{hi}")),
    }
}

fn parse_airspeed(s: &str) -> std::result::Result<f64, String> {
    in_range(s, 1.0, 1000.0, "an airspeed (m/s)")
}

fn parse_altitude(s: &str) -> std::result::Result<f64, String> {
    in_range(s, 1.0, 20_000.0, "an altitude (m)")
}

fn parse_seconds(s: &str) -> std::result::Result<f64, String> {
    in_range(s, 0.0, 1e6, "a number of seconds")
}

/// Arguments of `fly`.
#[derive(clap::Args, Debug, Clone)]
pub struct FlyArgs {
    #[command(flatten)]
    aircraft: AircraftArgs,
    #[command(flatten)]
    platform: PlatformArgs,
    /// Algorithm(s) to run side by side (1–4, comma-separated names or files).
    #[arg(long)]
    cueing: Option<String>,
    /// Joystick and keyboard mapping file (default: the built-in controls/default.toml).
    #[arg(long)]
    controls: Option<String>,
    /// Trimmed start airspeed (m/s).
    #[arg(long, default_value = "50", value_parser = parse_airspeed)]
    airspeed: f64,
    /// Trimmed start altitude (m).
    #[arg(long, default_value = "1000", value_parser = parse_altitude)]
    altitude: f64,
    /// Simulation rate (Hz).
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Close the window after this many seconds (with --screenshot: after saving it).
    #[arg(long = "exit-after", value_parser = parse_seconds)]
    exit_after: Option<f64>,
    /// Save what the window shows to this PNG before exiting (needs --exit-after).
    #[arg(long, requires = "exit_after")]
    screenshot: Option<PathBuf>,
    /// Ignore stored settings (camera, algorithms) and do not overwrite them.
    #[arg(long)]
    fresh: bool,
    /// Start by playing this scenario (built-in name or file) instead of the pilot's controls.
    #[arg(long, conflicts_with = "source")]
    scenario: Option<String>,
    /// Take the motion from a live simulator or a replayed recording instead of the built-in
    /// aircraft, as `washout live --source`: `flightgear[:ADDR]`, `flightgear-generic[:ADDR]`,
    /// `xplane[:HOST:PORT]` or `replay:FILE.csv`. The window's Source selector does the same.
    #[arg(long)]
    source: Option<String>,
    /// Connect a motion rig through this output profile (`rigs/*.toml` name or a file); it
    /// stays parked until Engage is pressed in the Rig panel (E-STOP: the button, Space or
    /// Esc).
    #[arg(long)]
    rig: Option<String>,
}

#[derive(Parser)]
struct Defaults {
    #[command(flatten)]
    args: FlyArgs,
}

impl FlyArgs {
    /// `fly` with every default (what plain `washout` opens).
    pub fn defaults() -> FlyArgs {
        Defaults::parse_from(["fly"]).args
    }
}

pub fn fly(args: FlyArgs) -> Result<ExitCode> {
    if !has_display() {
        return Err(InputError::new("fly", "no display (DISPLAY / WAYLAND_DISPLAY not set): run headless with `washout run SCENARIO --render`, or use `xvfb-run -a washout fly`").into());
    }
    let rates = Rates::new(args.rate, args.rate)?;
    let model = AircraftModel::load(&args.aircraft.aircraft)?;
    let rig = Rig::load(&args.platform.platform)?;
    let cueing_given = args.cueing.is_some();
    let specs = parse_list(args.cueing.as_deref().unwrap_or("classical"))?;
    if specs.len() > MAX_LANES {
        return Err(InputError::new(
            "--cueing",
            format!("at most {MAX_LANES} algorithms side by side"),
        )
        .into());
    }
    let controls = washout::app::input::ControlsConfig::load(args.controls.as_deref())?;
    let mut session = LiveSession::new(
        model,
        rig,
        &specs,
        args.airspeed,
        args.altitude,
        rates.sim_hz,
    )?;
    if let Some(name) = &args.scenario {
        session.play_scenario(Scenario::load(name)?)?;
    }
    if let Some(text) = &args.source {
        let spec = SourceSpec::parse(text, None)?;
        session.connect(&spec, LiveTiming::default())?;
    }
    washout::app::window::run(washout::app::window::FlyOptions {
        session,
        controls,
        exit_after_s: args.exit_after,
        screenshot: args.screenshot,
        fresh: args.fresh,
        cueing_given,
        rig_profile: args.rig.clone(),
    })
    .map_err(|e| Error::internal(format!("the window failed: {e}")))?;
    Ok(ExitCode::SUCCESS)
}
