//! `--exit-after` and `--screenshot`: after the given time, save what the window shows to a
//! PNG (when asked) and close the window once it is written.

use eframe::egui;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The scripted exit's state.
pub struct ScriptedExit {
    after_s: Option<f64>,
    screenshot: Option<PathBuf>,
    requested: bool,
    saved: Arc<AtomicBool>,
}

impl ScriptedExit {
    /// Close after `after_s` (never when `None`), saving `screenshot` first when given.
    pub fn new(after_s: Option<f64>, screenshot: Option<PathBuf>) -> Self {
        ScriptedExit {
            after_s,
            screenshot,
            requested: false,
            saved: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Called every frame with the time since the window opened.
    pub fn update(&mut self, ctx: &egui::Context, uptime_s: f64) {
        if self.after_s.is_none_or(|after| uptime_s < after) {
            return;
        }
        match (&self.screenshot, self.requested) {
            (Some(path), false) => {
                let path = path.clone();
                let saved = self.saved.clone();
                ctx.request_screenshot(move |image| {
                    let [w, h] = image.size;
                    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
                    match image::RgbaImage::from_raw(w as u32, h as u32, bytes)
                        .map(|img| img.save(&path))
                    {
                        Some(Ok(())) => eprintln!("saved screenshot {}", path.display()),
                        other => eprintln!(
                            "washout: cannot save screenshot {}: {other:?}",
                            path.display()
                        ),
                    }
                    saved.store(true, Ordering::SeqCst);
                });
                self.requested = true;
            }
            (Some(_), true) if !self.saved.load(Ordering::SeqCst) => {}
            _ => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
        }
    }
}
