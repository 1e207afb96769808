//! The status line: the latest message of an action (saved recording, failed re-trim, skipped
//! stored algorithm), shown at the end of the top bar.

use super::palette;
use eframe::egui;

/// The latest message and whether it is a warning.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Status {
    text: String,
    warning: bool,
}

impl Status {
    /// An informational message.
    pub fn info(&mut self, text: impl Into<String>) {
        self.text = text.into();
        self.warning = false;
    }

    /// A warning (shown in the warning colour).
    pub fn warn(&mut self, text: impl Into<String>) {
        self.text = text.into();
        self.warning = true;
    }

    /// The message ("" when none).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Show the message, if any.
    pub fn ui(&self, ui: &mut egui::Ui) {
        if self.text.is_empty() {
            return;
        }
        if self.warning {
            ui.colored_label(palette::WARNING, format!("WARNING: {}", self.text));
        } else {
            ui.label(&self.text);
        }
    }
}
