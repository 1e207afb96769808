//! The side panel: flight instruments and controls, the live metrics table, and the
//! algorithms with their parameters.

use super::algorithms::AlgorithmsPanel;
use super::metrics_table::MetricsTable;
use super::session::LiveSession;
use super::status::Status;
use eframe::egui;

const MPS_PER_KT: f64 = 0.514444;
const M_PER_FT: f64 = 0.3048;

/// The side panel.
#[derive(Default)]
pub struct SidePanel {
    metrics: MetricsTable,
}

impl SidePanel {
    /// Show the instruments, the metrics and the algorithms.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut LiveSession, status: &mut Status) {
        ui.heading("Flight");
        instruments_ui(ui, session);
        ui.separator();
        ui.heading("Metrics (last 60 s)");
        self.metrics.ui(ui, session);
        ui.separator();
        ui.heading("Algorithms");
        AlgorithmsPanel.ui(ui, session, status);
    }
}

/// Airspeed, altitude, climb, attitude, heading, α/β, and the controls.
fn instruments_ui(ui: &mut egui::Ui, session: &LiveSession) {
    let last = session.last();
    let (o, c) = (&last.outputs, &last.controls);
    egui::Grid::new("instruments")
        .num_columns(2)
        .show(ui, |ui| {
            let mut row = |name: &str, value: String| {
                ui.label(name);
                ui.label(value);
                ui.end_row();
            };
            row(
                "airspeed",
                format!(
                    "{:.1} m/s ({:.0} kt)",
                    o.airspeed_mps,
                    o.airspeed_mps / MPS_PER_KT
                ),
            );
            row(
                "altitude",
                format!("{:.0} m ({:.0} ft)", o.altitude_m, o.altitude_m / M_PER_FT),
            );
            row("climb", format!("{:+.1} m/s", o.climb_mps));
            row(
                "roll / pitch",
                format!(
                    "{:+.1}° / {:+.1}°",
                    o.roll_rad.to_degrees(),
                    o.pitch_rad.to_degrees()
                ),
            );
            row(
                "heading",
                format!("{:.0}°", o.yaw_rad.to_degrees().rem_euclid(360.0)),
            );
            row(
                "α / β",
                format!(
                    "{:+.1}° / {:+.1}°",
                    o.alpha_rad.to_degrees(),
                    o.beta_rad.to_degrees()
                ),
            );
        });
    ui.add(
        egui::ProgressBar::new(c.throttle as f32)
            .text(format!("throttle {:.0} %", c.throttle * 100.0)),
    );
    ui.label(format!(
        "elevator {:+.2}  aileron {:+.2}  rudder {:+.2}",
        c.elevator, c.aileron, c.rudder
    ));
}
