//! The top bar: session controls (pause, reset, re-trim, scenarios, recording) and the state
//! line (simulation rate, frame time, flight time, input, why the flight stopped, status).

use super::frame_stats::FrameStats;
use super::input::InputMapper;
use super::joystick::Joystick;
use super::palette;
use super::recordings;
use super::session::LiveSession;
use super::status::Status;
use crate::scenario::Scenario;
use eframe::egui;

/// Seconds after start-up before a low simulation rate counts as behind real time.
const RATE_GRACE_S: f64 = 2.0;

/// The top bar panel.
pub struct TopBar;

/// What the top bar reads and drives besides the session.
pub struct TopBarInputs<'a> {
    /// Follows every new trim; its warning is shown.
    pub mapper: &'a mut InputMapper,
    /// The stick in use, if any.
    pub joystick: &'a Joystick,
    /// Frame time and uptime.
    pub stats: &'a FrameStats,
}

impl TopBar {
    /// Show the controls and the state line; actions change the session.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        s: &mut LiveSession,
        inputs: TopBarInputs<'_>,
        status: &mut Status,
    ) {
        let TopBarInputs {
            mapper,
            joystick,
            stats,
        } = inputs;
        ui.horizontal_wrapped(|ui| {
            controls_ui(ui, s, mapper, status);
            ui.separator();
            let rate = s.sim_rate_hz();
            let target = 1.0 / s.dt_s();
            let rate_text = format!("sim {rate:.0} Hz / {target:.0} Hz");
            if s.behind_real_time()
                || (rate > 0.0
                    && rate < 0.99 * target
                    && !s.paused
                    && stats.uptime_s() > RATE_GRACE_S)
            {
                ui.colored_label(palette::WARNING, format!("{rate_text}: BEHIND real time"));
            } else {
                ui.label(rate_text);
            }
            ui.label(format!("frame {:.1} ms", stats.median_frame_ms()));
            ui.label(format!("t = {:.1} s", s.t_s()));
            if let Some(sc) = s.scenario() {
                ui.label(format!("playing scenario {}", sc.name));
            }
            if let Some(live) = s.live() {
                ui.label(format!("source: {}", live.spec.to_spec()));
            } else if let Some(w) = mapper.warning() {
                ui.colored_label(palette::ALARM, format!("WARNING: {w}"));
            } else if let Some(name) = joystick.active_name() {
                ui.label(format!("joystick: {name}"));
            } else {
                ui.label("keyboard: arrows, Z/X, PgUp/PgDn");
            }
            if let Some(e) = s.ended() {
                ui.colored_label(palette::ALARM, format!("STOPPED: {e}"));
            }
            status.ui(ui);
        });
    }
}

/// The buttons; the mapper follows every new trim.
fn controls_ui(
    ui: &mut egui::Ui,
    s: &mut LiveSession,
    mapper: &mut InputMapper,
    status: &mut Status,
) {
    if ui
        .button(if s.paused { "Resume" } else { "Pause" })
        .clicked()
        || ui.input(|i| i.key_pressed(egui::Key::P))
    {
        s.paused = !s.paused;
    }
    if ui.button("Reset to trim").clicked() {
        s.stop_scenario();
        match s.reset_to_trim() {
            Ok(()) => mapper.set_trim(s.trim().controls),
            Err(e) => status.warn(e.to_string()),
        }
    }
    if ui.button("Re-trim here").clicked() {
        match s.retrim_here() {
            Ok(()) => mapper.set_trim(s.trim().controls),
            Err(e) => status.warn(format!("cannot re-trim here: {e}")),
        }
    }
    ui.menu_button("Play scenario", |ui| {
        for (name, _) in crate::scenario::script::BUILT_IN {
            if ui.button(*name).clicked() {
                let played = Scenario::load(name)
                    .map_err(crate::error::Error::from)
                    .and_then(|sc| s.play_scenario(sc));
                match played {
                    Ok(()) => mapper.set_trim(s.trim().controls),
                    Err(e) => status.warn(format!("cannot play {name}: {e}")),
                }
                ui.close();
            }
        }
        if s.scenario().is_some() && ui.button("Stop scenario").clicked() {
            s.stop_scenario();
            ui.close();
        }
    });
    if s.is_recording() {
        if ui.button("Stop recording").clicked() {
            recordings::save(&s.stop_recording(), status);
        }
    } else if ui.button("Record").clicked() {
        s.start_recording();
    }
}
