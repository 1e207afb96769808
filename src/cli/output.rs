//! What every command prints at its end, and the exit code of a flight's end.

use std::path::PathBuf;
use std::process::ExitCode;
use washout::error::Result;
use washout::outdir::OutDir;
use washout::pipeline::{RunResult, Termination};
use washout::scenario::recorder::{self, RunInfo};

/// Exit code of a flight that ended before its input did (outputs hold it up to then).
pub const ENDED_EARLY: u8 = 3;

/// `wrote PATH` for each file.
pub fn report_files(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}

/// Exit 0 when the flight ran to the end of its input, else explain and exit 3.
pub fn finish(termination: &Termination) -> ExitCode {
    if termination.is_complete() {
        return ExitCode::SUCCESS;
    }
    eprintln!("washout: the run ended early: {termination}; outputs hold the flight up to then");
    ExitCode::from(ENDED_EARLY)
}

/// Write to stdout; a closed pipe (`| head`) ends the output quietly.
pub fn emit(text: &str) {
    use std::io::Write as _;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Stage the manifest, move every file into place, say what was written and how the flight
/// ended.
pub fn commit_run(mut out: OutDir, info: &RunInfo, result: &RunResult) -> Result<ExitCode> {
    recorder::stage_manifest(&mut out, info, result)?;
    report_files(&out.commit()?);
    Ok(finish(&result.termination))
}
