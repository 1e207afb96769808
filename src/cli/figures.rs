//! `washout figures [--out DIR]`: the seeds' figures reproduced, `DIR/seed-figures.md` with
//! its pictures in `DIR/seed-figures/`.

use super::args::PlatformArgs;
use super::output::report_files;
use std::path::PathBuf;
use std::process::ExitCode;
use washout::error::Result;
use washout::evaluate::figures;
use washout::outdir::OutDir;
use washout::platform::Rig;

/// Arguments of `figures`.
#[derive(clap::Args)]
pub struct FiguresArgs {
    /// Folder of the gallery page (`seed-figures.md`) and its pictures (`seed-figures/`).
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    #[command(flatten)]
    platform: PlatformArgs,
}

/// Folder of the pictures, beside the page.
const IMAGES: &str = "seed-figures";

pub fn figures(args: FiguresArgs) -> Result<ExitCode> {
    let rig = Rig::load(&args.platform.platform)?;
    let mut out = OutDir::prepare(&args.out, "--out")?;
    let images = out.stage_dir(IMAGES)?;
    let drawn = figures::draw_all(&images, &rig)?;
    out.write(
        "seed-figures.md",
        figures::gallery_markdown(&drawn, IMAGES).as_bytes(),
    )?;
    report_files(&out.commit()?);
    println!(
        "{} figures in {}",
        drawn.len(),
        args.out.join(IMAGES).display()
    );
    Ok(ExitCode::SUCCESS)
}
