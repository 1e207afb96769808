//! The Rig panel: choose an output profile, connect, engage (soft start), park, E-STOP
//! (the button, Space or Esc), master intensity, the value each actuator is sent against its
//! range, frames/s and the rig's state with its log. Nothing moves until Engage; the first
//! lane drives the rig.

use super::palette;
use super::rig_link::{RigCommand, RigLink, RigStatus};
use super::session::LiveSession;
use super::status::Status;
use crate::platform::Rig;
use crate::rig::{Profile, RigState};
use eframe::egui;

/// The panel's state: the profile field, the link, and what the user asked for.
pub struct RigPanel {
    profile: String,
    link: Option<RigLink>,
    intensity_pct: f64,
    /// Engage was pressed and neither Park nor E-STOP since: after a source timeout's park
    /// the rig soft-starts again when motion returns.
    wants_motion: bool,
}

impl RigPanel {
    /// A panel for `profile` (a name in `rigs/` or a path); connected at once when given.
    pub fn new(profile: Option<&str>, rig: &Rig, status: &mut Status) -> Self {
        let mut panel = RigPanel {
            profile: profile.unwrap_or("decimal16").to_string(),
            link: None,
            intensity_pct: 100.0,
            wants_motion: false,
        };
        if profile.is_some() {
            panel.connect(rig, status);
        }
        panel
    }

    fn connect(&mut self, rig: &Rig, status: &mut Status) {
        self.link = None;
        let opened = Profile::load(self.profile.trim()).and_then(|p| RigLink::open(p, rig));
        match opened {
            Ok(link) => {
                status.info(format!(
                    "rig connected: {} (parked until Engage)",
                    link.description
                ));
                link.command(RigCommand::Intensity(self.intensity_pct));
                self.link = Some(link);
            }
            Err(e) => status.warn(format!("cannot open the rig output: {e}")),
        }
        self.wants_motion = false;
    }

    /// Hand the rig the first lane's legs when the motion is fresh (`None` otherwise: the
    /// flight stopped or a live source faded out), re-engaging after a timeout's park when
    /// the user wants motion. Call once a frame.
    pub fn feed(&mut self, session: &LiveSession) {
        let Some(link) = &self.link else { return };
        let fresh = session.ended().is_none() && session.live().is_none_or(|l| l.weight > 0.0);
        let legs = session
            .lanes()
            .next()
            .and_then(|(_, l)| l.last)
            .map(|r| r.legs_m)
            .filter(|_| fresh);
        link.set_legs(legs);
        if self.wants_motion
            && legs.is_some()
            && let Some(s) = link.status()
            && matches!(s.state, RigState::Connected | RigState::Parked)
        {
            link.command(RigCommand::Engage);
        }
    }

    /// Space (unless a text field is being typed in) or Esc: E-STOP.
    pub fn keys(&mut self, ctx: &egui::Context) {
        let typing = ctx.egui_wants_keyboard_input();
        if ctx.input(|i| {
            (i.key_pressed(egui::Key::Space) && !typing) || i.key_pressed(egui::Key::Escape)
        }) {
            self.estop();
        }
    }

    fn estop(&mut self) {
        if let Some(link) = &self.link {
            link.command(RigCommand::EStop);
        }
        self.wants_motion = false;
    }

    /// Show the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, rig: &Rig, status: &mut Status) {
        ui.horizontal(|ui| {
            ui.label("profile");
            ui.add(
                egui::TextEdit::singleline(&mut self.profile)
                    .hint_text("decimal16 or FILE.toml")
                    .desired_width(140.0),
            );
            if self.link.is_none() {
                if ui.button("Connect").clicked() {
                    self.connect(rig, status);
                }
            } else if ui.button("Disconnect").clicked() {
                // Dropping the link parks the rig smoothly and closes it.
                self.link = None;
                self.wants_motion = false;
                status.info("rig parked and disconnected");
            }
        });
        let Some(link) = &self.link else {
            ui.label("no rig output (profiles: rigs/*.toml)");
            return;
        };
        let Some(s) = link.status() else { return };
        ui.label(&link.description);
        let estop = egui::Button::new(
            egui::RichText::new("E-STOP")
                .size(22.0)
                .strong()
                .color(egui::Color32::WHITE),
        )
        .fill(egui::Color32::from_rgb(200, 20, 20))
        .min_size(egui::vec2(ui.available_width().min(260.0), 44.0));
        if ui.add(estop).on_hover_text("Space or Esc").clicked() {
            link.command(RigCommand::EStop);
            self.wants_motion = false;
        }
        ui.horizontal(|ui| {
            let latched = matches!(s.state, RigState::EStop | RigState::Fault);
            if ui
                .add_enabled(
                    !latched && !s.state.is_moving_live(),
                    egui::Button::new("Engage"),
                )
                .clicked()
            {
                link.command(RigCommand::Engage);
                self.wants_motion = true;
            }
            if ui.button("Park").clicked() {
                link.command(RigCommand::Park);
                self.wants_motion = false;
            }
            if latched && ui.button("Reset (at park)").clicked() {
                link.command(RigCommand::Reset);
            }
            state_label(ui, &s);
        });
        let slider = egui::Slider::new(&mut self.intensity_pct, 0.0..=100.0)
            .text("intensity %")
            .fixed_decimals(0);
        if ui.add(slider).changed() {
            link.command(RigCommand::Intensity(self.intensity_pct));
        }
        let (lo, hi) = link.leg_range_m;
        for (k, leg) in s.legs_m.iter().enumerate() {
            let share = ((leg - lo) / (hi - lo)).clamp(0.0, 1.0) as f32;
            ui.add(
                egui::ProgressBar::new(share)
                    .desired_height(12.0)
                    .text(format!("actuator {} {:.4} m ({lo:.3}…{hi:.3})", k + 1, leg)),
            );
        }
        ui.label(format!(
            "{:.0} frames/s, {} sent, intensity {:.0} %, {} clamped, {} send errors",
            s.frames_per_s, s.frames, s.intensity_pct, s.clamped, s.send_errors
        ));
        if let Some(e) = &s.last_error {
            ui.colored_label(palette::ALARM, format!("last send error: {e}"));
        }
        for change in s.log.iter().rev().take(4) {
            ui.small(format!("{change}"));
        }
    }
}

fn state_label(ui: &mut egui::Ui, s: &RigStatus) {
    let text = format!("rig: {}", s.state);
    match s.state {
        RigState::EStop | RigState::Fault => ui.colored_label(palette::ALARM, text),
        RigState::Starting | RigState::Engaged => ui.colored_label(palette::WARNING, text),
        _ => ui.label(text),
    };
}
