//! The interactive pilot session: input mapping, the live simulation, plot histories, and
//! the eframe window.

pub mod history;
pub mod input;
pub mod joystick;
pub mod params_ui;
pub mod session;
pub mod window;
