//! Colours shared by the panels: one per lane (as many as [`MAX_LANES`]) and the aircraft's.

use super::session::MAX_LANES;
use eframe::egui::Color32;

/// One colour per lane, in lane order.
const LANE_COLORS: [Color32; MAX_LANES] = [
    Color32::from_rgb(90, 170, 255),
    Color32::from_rgb(255, 150, 60),
    Color32::from_rgb(120, 220, 120),
    Color32::from_rgb(230, 110, 220),
];

/// The aircraft's lines (what the pilot would feel in the aircraft).
pub const AIRCRAFT: Color32 = Color32::from_rgb(235, 235, 235);

/// Warnings in the status line.
pub const WARNING: Color32 = Color32::from_rgb(255, 170, 60);

/// Errors that stop the flight and input faults.
pub const ALARM: Color32 = Color32::from_rgb(255, 90, 90);

/// Limit lines in plots.
pub const LIMIT: Color32 = Color32::RED;

/// The colour of lane `index`.
pub fn lane(index: usize) -> Color32 {
    LANE_COLORS[index % MAX_LANES]
}
