//! The live metrics table: each lane's perception and workspace metrics over its last 60 s,
//! recomputed once a second.

use super::session::LiveSession;
use crate::evaluate::Metrics;
use eframe::egui;
use std::time::Instant;

/// Seconds between recomputations.
const REFRESH_S: f64 = 1.0;

/// The metrics table and its cached rows.
#[derive(Default)]
pub struct MetricsTable {
    rows: Vec<(String, Metrics)>,
    computed_at: Option<Instant>,
}

impl MetricsTable {
    /// Show the table, recomputing it when a second old.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &LiveSession) {
        if self
            .computed_at
            .is_none_or(|t| t.elapsed().as_secs_f64() > REFRESH_S)
        {
            self.rows = session.live_metrics();
            self.computed_at = Some(Instant::now());
        }
        egui::Grid::new("metrics")
            .num_columns(6)
            .striped(true)
            .show(ui, |ui| {
                for h in ["", "score", "f_x rms", "q rms", "false s", "stroke %"] {
                    ui.label(h);
                }
                ui.end_row();
                for (label, m) in &self.rows {
                    let false_cues: f64 = m
                        .specific_force
                        .iter()
                        .chain(m.rate.iter())
                        .map(|a| a.false_cue_s)
                        .sum();
                    let peak = m
                        .workspace
                        .peak_stroke_use_pct
                        .iter()
                        .cloned()
                        .fold(0.0, f64::max);
                    ui.label(label);
                    ui.label(format!("{:.3}", m.perceived_error_score()));
                    ui.label(format!("{:.3}", m.specific_force[0].rms_error));
                    ui.label(format!("{:.3}", m.rate[1].rms_error.to_degrees()));
                    ui.label(format!("{false_cues:.1}"));
                    ui.label(format!("{peak:.0}"));
                    ui.end_row();
                }
            });
    }
}
