//! Headless frames: `DIR/frames/<label>/frame_NNNNN.png` for each algorithm and
//! `DIR/frames/side_by_side_NNNNN.png` with one labelled rig per algorithm at the same
//! instant; `DIR/frames/frames.csv` gives each frame's simulation time. Written into a
//! folder staged by [`crate::outdir::OutDir::stage_dir`], renamed with the run's other files. Also the side-by-side strips at key
//! instants that `compare` puts in its report.

use super::camera::OrbitCamera;
use super::offscreen::{Frame, Offscreen, RenderError};
use super::scene::{self, RigState};
use crate::outdir::OutDir;
use crate::pipeline::{LaneLog, Row};
use crate::platform::Rig;
use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use image::{ImageEncoder, Rgba, RgbaImage};
use std::path::{Path, PathBuf};

/// Settings of the frame writer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSettings {
    /// Frames per second of simulated time (1/s).
    pub fps: f64,
    /// Width of each lane's frame (px).
    pub width: u32,
    /// Height of each lane's frame (px).
    pub height: u32,
    /// The camera every frame is drawn from.
    pub camera: OrbitCamera,
    /// 1 or 4.
    pub msaa_samples: u32,
}

/// Height of the label bar above each rig in the side-by-side strip (px).
pub const LABEL_BAR_PX: u32 = 30;

/// The rig state of a logged row.
pub fn rig_state(row: &Row) -> RigState {
    RigState {
        pose: row.pose,
        legs_m: row.legs_m,
        limited: row.limited,
        aircraft_attitude_rad: row
            .aircraft
            .map(|a| (a.outputs.roll_rad, a.outputs.pitch_rad)),
    }
}

/// Draw `text` with its top-left corner at (x, y), `px` high.
pub fn draw_text(img: &mut RgbaImage, x: f32, y: f32, px: f32, text: &str, color: [u8; 3]) {
    let Ok(font) = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT) else {
        return;
    };
    let scaled = font.as_scaled(PxScale::from(px));
    let mut caret = x;
    let baseline = y + scaled.ascent();
    for ch in text.chars() {
        let id = font.glyph_id(ch);
        let glyph = id.with_scale_and_position(PxScale::from(px), ab_glyph::point(caret, baseline));
        caret += scaled.h_advance(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px_x, px_y) = (
                bounds.min.x as i64 + gx as i64,
                bounds.min.y as i64 + gy as i64,
            );
            if px_x < 0 || px_y < 0 || px_x >= img.width() as i64 || px_y >= img.height() as i64 {
                return;
            }
            let p = img.get_pixel_mut(px_x as u32, px_y as u32);
            for (channel, &c) in p.0.iter_mut().zip(color.iter()) {
                *channel = (*channel as f32 * (1.0 - coverage) + c as f32 * coverage).round() as u8;
            }
        });
    }
}

/// Compose rigs side by side under labelled bars.
pub fn side_by_side(frames: &[(String, Frame)], t_s: f64) -> RgbaImage {
    let (w, h) = frames.first().map(|f| f.1.dimensions()).unwrap_or((1, 1));
    let mut strip = RgbaImage::from_pixel(
        w * frames.len() as u32,
        h + LABEL_BAR_PX,
        Rgba([24, 26, 32, 255]),
    );
    for (k, (label, frame)) in frames.iter().enumerate() {
        image::imageops::replace(
            &mut strip,
            frame,
            (k as u32 * w) as i64,
            LABEL_BAR_PX as i64,
        );
        draw_text(
            &mut strip,
            k as f32 * w as f32 + 10.0,
            5.0,
            20.0,
            &format!("{label}   t = {t_s:.2} s"),
            [235, 235, 240],
        );
        // Thin separator between rigs.
        if k > 0 {
            for y in 0..strip.height() {
                strip.put_pixel(k as u32 * w, y, Rgba([90, 90, 100, 255]));
            }
        }
    }
    strip
}

/// PNG with fast compression (frames are many).
pub fn write_png(path: &Path, img: &RgbaImage) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    );
    encoder
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Errors of the frame writer.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// Offscreen rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Writing a file or folder failed (the message names the path).
    #[error("{0}")]
    Io(String),
}

/// The last time every lane has a row for (s); `None` when a lane has no rows.
fn common_end_s(lanes: &[LaneLog]) -> Option<f64> {
    lanes
        .iter()
        .map(|l| l.rows.last().map(|r| r.t_s))
        .try_fold(f64::INFINITY, |end, t| t.map(|t| end.min(t)))
        .filter(|end| end.is_finite())
}

/// Frame times from 0 to the end of the shortest lane, at `fps`.
pub fn frame_times(lanes: &[LaneLog], fps: f64) -> Vec<f64> {
    let Some(end) = common_end_s(lanes) else {
        return Vec::new();
    };
    let n = (end * fps).floor() as usize;
    (0..=n).map(|k| k as f64 / fps).collect()
}

/// The logged row nearest `t_s` (rows are sorted by time).
pub fn row_at(rows: &[Row], t_s: f64) -> &Row {
    let i = rows.partition_point(|r| r.t_s < t_s).min(rows.len() - 1);
    if i > 0 && (rows[i - 1].t_s - t_s).abs() <= (rows[i].t_s - t_s).abs() {
        &rows[i - 1]
    } else {
        &rows[i]
    }
}

/// Render every frame into the (empty, staged) folder `dir`; returns it.
pub fn write_frames(
    dir: &Path,
    lanes: &[LaneLog],
    rig: &Rig,
    settings: &FrameSettings,
    mut progress: impl FnMut(usize, usize),
) -> Result<PathBuf, FramesError> {
    let io = |e: std::io::Error, p: &Path| FramesError::Io(format!("{}: {e}", p.display()));
    let partial = dir.to_path_buf();
    for lane in lanes {
        let d = partial.join(&lane.spec.label);
        std::fs::create_dir_all(&d).map_err(|e| io(e, &d))?;
    }
    let mut offscreen =
        Offscreen::with_options(settings.width, settings.height, None, settings.msaa_samples)?;
    let times = frame_times(lanes, settings.fps);
    let mut index = String::from("frame,t_s\n");
    for (k, &t) in times.iter().enumerate() {
        let mut rendered = Vec::with_capacity(lanes.len());
        for lane in lanes {
            let items = scene::build(rig, &rig_state(row_at(&lane.rows, t)));
            let frame = offscreen.render(&items, &settings.camera)?;
            let path = partial
                .join(&lane.spec.label)
                .join(format!("frame_{k:05}.png"));
            write_png(&path, &frame).map_err(FramesError::Io)?;
            rendered.push((lane.spec.label.clone(), frame));
        }
        let strip = side_by_side(&rendered, t);
        write_png(&partial.join(format!("side_by_side_{k:05}.png")), &strip)
            .map_err(FramesError::Io)?;
        index += &format!("{k},{t}\n");
        progress(k + 1, times.len());
    }
    std::fs::write(partial.join("frames.csv"), index).map_err(|e| io(e, &partial))?;
    std::fs::write(
        partial.join("adapter.txt"),
        format!(
            "{} ({}, {})\n",
            offscreen.adapter.name, offscreen.adapter.backend, offscreen.adapter.device_type
        ),
    )
    .map_err(|e| io(e, &partial))?;
    Ok(partial)
}

/// Side-by-side rig frames at key instants (`key_t<seconds>.png`, staged in `out`; four
/// evenly spaced instants when `times` is empty); returns (file, caption) pairs.
pub fn key_instant_strips(
    out: &mut OutDir,
    lanes: &[LaneLog],
    rig: &Rig,
    times: &[f64],
) -> Result<Vec<(String, String)>, String> {
    let Some(end) = common_end_s(lanes) else {
        return Ok(Vec::new());
    };
    let mut times: Vec<f64> = times.iter().copied().filter(|t| *t <= end).collect();
    if times.is_empty() {
        times = (1..=4).map(|k| end * k as f64 / 5.0).collect();
    }
    // Instants that would share a file name (`key_t003.1.png`) are one instant.
    times.dedup_by(|a, b| format!("{a:05.1}") == format!("{b:05.1}"));
    let mut offscreen = Offscreen::new(480, 300).map_err(|e| e.to_string())?;
    let camera = OrbitCamera::default();
    let mut written = Vec::new();
    for t in times {
        let mut frames = Vec::new();
        for lane in lanes {
            let items = scene::build(rig, &rig_state(row_at(&lane.rows, t)));
            let frame = offscreen
                .render(&items, &camera)
                .map_err(|e| e.to_string())?;
            frames.push((lane.spec.label.clone(), frame));
        }
        let file = format!("key_t{t:05.1}.png");
        let path = out.stage(&file).map_err(|e| e.to_string())?;
        write_png(&path, &side_by_side(&frames, t))?;
        written.push((file, format!("rigs at t = {t:.1} s")));
    }
    Ok(written)
}
