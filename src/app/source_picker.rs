//! The source selector: the built-in aircraft, FlightGear (native FDM or the generic
//! protocol), X-Plane (RREF) or a recording replayed in real time, with its address or file.

use super::session::LiveSession;
use super::status::Status;
use crate::sources::link::{FLIGHTGEAR_DEFAULT, FLIGHTGEAR_GENERIC_DEFAULT, XPLANE_DEFAULT};
use crate::sources::{LiveTiming, SourceSpec};
use eframe::egui;

/// The kinds of source the window can fly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// The built-in aircraft (pilot, scenarios).
    Aircraft,
    /// FlightGear's native FDM.
    FlightGear,
    /// FlightGear's generic protocol with `protocols/washout.xml`.
    FlightGearGeneric,
    /// X-Plane's RREF subscription.
    XPlane,
    /// A recording in the `cue` format, played in real time.
    Replay,
}

impl SourceKind {
    const ALL: [SourceKind; 5] = [
        SourceKind::Aircraft,
        SourceKind::FlightGear,
        SourceKind::FlightGearGeneric,
        SourceKind::XPlane,
        SourceKind::Replay,
    ];

    fn name(self) -> &'static str {
        match self {
            SourceKind::Aircraft => "built-in aircraft",
            SourceKind::FlightGear => "FlightGear (native FDM)",
            SourceKind::FlightGearGeneric => "FlightGear (generic protocol)",
            SourceKind::XPlane => "X-Plane (RREF)",
            SourceKind::Replay => "replay a recording",
        }
    }

    /// The `--source` prefix, the field's label and its default.
    fn field(self) -> Option<(&'static str, &'static str, &'static str)> {
        match self {
            SourceKind::Aircraft => None,
            SourceKind::FlightGear => Some(("flightgear", "listen on", FLIGHTGEAR_DEFAULT)),
            SourceKind::FlightGearGeneric => Some((
                "flightgear-generic",
                "listen on",
                FLIGHTGEAR_GENERIC_DEFAULT,
            )),
            SourceKind::XPlane => Some(("xplane", "X-Plane at", XPLANE_DEFAULT)),
            SourceKind::Replay => Some(("replay", "file", "")),
        }
    }
}

/// The selector's state: the chosen kind and the text of each kind's field.
pub struct SourcePicker {
    kind: SourceKind,
    fields: [String; 5],
}

impl Default for SourcePicker {
    fn default() -> Self {
        SourcePicker {
            kind: SourceKind::Aircraft,
            fields: SourceKind::ALL.map(|k| k.field().map_or("", |f| f.2).to_string()),
        }
    }
}

impl SourcePicker {
    /// A picker showing the session's source.
    pub fn for_session(session: &LiveSession) -> Self {
        let mut picker = SourcePicker::default();
        if let Some(live) = session.live() {
            let spec = live.spec.to_spec();
            let (prefix, rest) = spec.split_once(':').unwrap_or((&spec, ""));
            if let Some(kind) = SourceKind::ALL
                .into_iter()
                .find(|k| k.field().is_some_and(|f| f.0 == prefix))
            {
                picker.kind = kind;
                picker.fields[kind as usize] = rest.to_string();
            }
        }
        picker
    }

    /// The `--source` text of the chosen kind and field.
    fn spec_text(&self) -> Option<String> {
        let (prefix, _, _) = self.kind.field()?;
        Some(format!(
            "{prefix}:{}",
            self.fields[self.kind as usize].trim()
        ))
    }

    /// Show the selector; Connect switches the session's source. Returns true when the
    /// source changed (the caller re-centres the pilot's controls on the trim).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut LiveSession,
        status: &mut Status,
    ) -> bool {
        egui::ComboBox::from_id_salt("source kind")
            .selected_text(self.kind.name())
            .show_ui(ui, |ui| {
                for kind in SourceKind::ALL {
                    ui.selectable_value(&mut self.kind, kind, kind.name());
                }
            });
        let mut changed = false;
        ui.horizontal(|ui| {
            if let Some((_, label, default)) = self.kind.field() {
                ui.label(label);
                let field = &mut self.fields[self.kind as usize];
                ui.add(
                    egui::TextEdit::singleline(field)
                        .hint_text(if default.is_empty() {
                            "FILE.csv"
                        } else {
                            default
                        })
                        .desired_width(170.0),
                );
            }
            let button = if self.kind == SourceKind::Aircraft {
                "Fly"
            } else {
                "Connect"
            };
            if ui.button(button).clicked() {
                changed = self.apply(session, status);
            }
        });
        changed
    }

    fn apply(&self, session: &mut LiveSession, status: &mut Status) -> bool {
        let Some(text) = self.spec_text() else {
            return match session.disconnect() {
                Ok(()) => {
                    status.info("flying the built-in aircraft");
                    true
                }
                Err(e) => {
                    status.warn(format!("cannot trim the built-in aircraft: {e}"));
                    false
                }
            };
        };
        let connected = SourceSpec::parse(&text, None)
            .map_err(crate::error::Error::from)
            .and_then(|spec| session.connect(&spec, LiveTiming::default()));
        match connected {
            Ok(()) => {
                status.info(format!("connected: {text}"));
                true
            }
            Err(e) => {
                status.warn(format!("cannot connect {text}: {e}"));
                true
            }
        }
    }
}
