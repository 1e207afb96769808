//! The `washout` command line: parse arguments, dispatch to `cli/`, map errors to exit codes
//! (2: bad input, 1: internal failure, 3: the flight ended before its input did).

mod cli;

use clap::Parser;
use std::process::ExitCode;
use washout::error::Error;

fn main() -> ExitCode {
    match cli::dispatch(cli::Cli::parse()) {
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
