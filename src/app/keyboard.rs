//! The keyboard's flight controls read from egui (none while a text field has the focus).

use super::input::KeyState;
use eframe::egui;

/// The flight keys held now.
pub fn keys(ctx: &egui::Context) -> KeyState {
    if ctx.egui_wants_keyboard_input() {
        return KeyState::default();
    }
    ctx.input(|i| KeyState {
        push: i.key_down(egui::Key::ArrowUp),
        pull: i.key_down(egui::Key::ArrowDown),
        roll_left: i.key_down(egui::Key::ArrowLeft),
        roll_right: i.key_down(egui::Key::ArrowRight),
        yaw_left: i.key_down(egui::Key::Z),
        yaw_right: i.key_down(egui::Key::X),
        throttle_up: i.key_down(egui::Key::PageUp)
            || i.key_down(egui::Key::Plus)
            || i.key_down(egui::Key::Equals),
        throttle_down: i.key_down(egui::Key::PageDown) || i.key_down(egui::Key::Minus),
    })
}
