//! The command line: one file per subcommand, shared argument groups in [`args`].

pub mod args;
mod bench;
mod compare;
mod cue;
mod design;
mod figures;
#[cfg(feature = "gui")]
mod fly;
mod frames;
mod live;
mod output;
mod pacing;
mod rig_test;
mod run;
mod tune;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use washout::error::{InputError, Result};

/// `washout`.
#[derive(Parser)]
#[command(
    name = "washout",
    version,
    about = "Motion-cueing workbench: aircraft → washout → Stewart platform"
)]
pub struct Cli {
    /// Without a command, `washout` opens the interactive session (`fly`) when a display is
    /// available and otherwise explains how to run headless.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario and run it through the cueing algorithms and the platform.
    Run(run::RunArgs),
    /// Fly the aircraft interactively (joystick or keyboard) and watch the platforms live.
    #[cfg(feature = "gui")]
    Fly(fly::FlyArgs),
    /// Replay recorded motion (CSV) through the cueing algorithms and the platform.
    Cue(cue::CueArgs),
    /// Take motion live from a running simulator (FlightGear) or a recording played in real
    /// time, through the cueing algorithms and the platform.
    Live(live::LiveArgs),
    /// Test a rig output before the rig: soft start, each actuator and each DOF alone, park,
    /// through the same safety layer as `live --rig`.
    RigTest(rig_test::RigTestArgs),
    /// Run several algorithms on identical motion and score them by perceived motion and rig use.
    Compare(compare::CompareArgs),
    /// Tune an algorithm's parameters for a rig: minimise the perceived-motion error over
    /// scenarios with no limiter action and a stroke margin kept.
    Tune(tune::TuneArgs),
    /// Print the design of an algorithm (`optimal`: LQR problems and solutions).
    Design(design::DesignArgs),
    /// Steps per second of each stage and of the whole pipeline.
    Bench(bench::BenchArgs),
    /// Reproduce the seed papers' figures with washout's chain: a gallery page with each
    /// picture beside what the seed says and what ours shows.
    Figures(figures::FiguresArgs),
}

/// True when a window can open.
#[cfg(feature = "gui")]
pub fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|v| !v.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|v| !v.is_empty())
}

/// Run the parsed command line.
pub fn dispatch(cli: Cli) -> Result<ExitCode> {
    let Some(command) = cli.command else {
        #[cfg(feature = "gui")]
        if has_display() {
            return fly::fly(fly::FlyArgs::defaults());
        }
        #[cfg(not(feature = "gui"))]
        return Err(InputError::new(
            "washout",
            "this build has no interactive session (built without the `gui` feature); headless: `washout run throttle-step --cueing all --out out` (see `washout --help`)",
        )
        .into());
        #[cfg(feature = "gui")]
        return Err(InputError::new(
            "washout",
            "no display for the interactive session; headless: `washout run throttle-step --cueing all --render --out out` (see `washout --help`)",
        )
        .into());
    };
    match command {
        Command::Run(a) => run::run(a),
        #[cfg(feature = "gui")]
        Command::Fly(a) => fly::fly(a),
        Command::Cue(a) => cue::cue(a),
        Command::Live(a) => live::live(a),
        Command::RigTest(a) => rig_test::rig_test(a),
        Command::Compare(a) => compare::compare(a),
        Command::Figures(a) => figures::figures(a),
        Command::Tune(a) => tune::tune(a),
        Command::Design(a) => design::design(a),
        Command::Bench(a) => bench::bench(a),
    }
}
