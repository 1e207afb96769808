//! `--render`: offscreen frames of a finished flight (needs the `gui` feature).

use super::args::RenderArgs;
use std::path::Path;
use washout::error::{InputError, Result};
use washout::outdir::OutDir;
use washout::pipeline::RunResult;
use washout::platform::Rig;

/// Refuse `--render` before any work when this build has no renderer.
pub fn check(args: &RenderArgs) -> std::result::Result<(), InputError> {
    check_renderer(args.render)
}

/// Refuse a request for rendering when this build has no renderer.
pub fn check_renderer(render: bool) -> std::result::Result<(), InputError> {
    if render && !cfg!(feature = "gui") {
        return Err(InputError::new(
            "--render",
            "this build has no renderer (built without the `gui` feature)",
        ));
    }
    Ok(())
}

/// The folder of `--out` the frames go into.
pub const FOLDER: &str = "frames";

/// Render the frames into `staged`, the folder `out` staged as [`FOLDER`], with a progress
/// bar on stderr.
#[cfg(feature = "gui")]
pub fn render(
    out: &mut OutDir,
    staged: &Path,
    result: &RunResult,
    rig: &Rig,
    args: &RenderArgs,
) -> Result<()> {
    use washout::error::Error;
    use washout::render::frames::{FrameSettings, write_frames};
    let settings = FrameSettings {
        fps: args.fps,
        width: args.size.width,
        height: args.size.height,
        camera: washout::render::OrbitCamera {
            azimuth_deg: args.camera.azimuth_deg,
            elevation_deg: args.camera.elevation_deg,
            distance_m: args.camera.distance_m,
            ..Default::default()
        },
        msaa_samples: args.msaa,
    };
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("rendering frames {bar:40} {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let written = write_frames(staged, &result.lanes, rig, &settings, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    written.map(|_| ()).map_err(|e| {
        out.discard(FOLDER);
        Error::internal(format!("rendering failed: {e}"))
    })
}

/// Without the renderer `check` has refused `--render` already.
#[cfg(not(feature = "gui"))]
pub fn render(_: &mut OutDir, _: &Path, _: &RunResult, _: &Rig, args: &RenderArgs) -> Result<()> {
    Ok(check(args)?)
}
