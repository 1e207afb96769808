//! The algorithms list: one row per lane (colour, algorithm selector, remove), its parameter
//! sliders, and adding a lane. Any algorithm may run in several lanes; labels stay unique
//! (see [`lane_edits`]).

use super::lane_edits::{self, defaults_instead};
use super::palette;
use super::params_ui;
use super::session::{LiveSession, MAX_LANES};
use super::status::Status;
use crate::cueing::params::defaults;
use crate::cueing::{Algorithm, AlgorithmSpec};
use eframe::egui;

/// The algorithms panel.
pub struct AlgorithmsPanel;

/// A change asked for in one frame.
enum Edit {
    Switch(usize, Box<AlgorithmSpec>),
    Remove(usize),
    Add(Algorithm),
}

impl AlgorithmsPanel {
    /// Show the lanes and apply what was changed to the session (errors go to `status`).
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut LiveSession, status: &mut Status) {
        let mut edit = None;
        let lanes = session.lane_count();
        for (i, (spec, _)) in session.lanes().enumerate() {
            ui.push_id(i, |ui| {
                ui.horizontal(|ui| {
                    let (swatch, _) =
                        ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                    ui.painter().rect_filled(swatch, 2.0, palette::lane(i));
                    if let Some(new) =
                        algorithm_selector_ui(ui, spec).and_then(|a| defaults_instead(spec, a))
                    {
                        edit = Some(Edit::Switch(i, Box::new(new)));
                    }
                    if lanes > 1
                        && ui
                            .small_button("x")
                            .on_hover_text("remove from side-by-side")
                            .clicked()
                    {
                        edit = Some(Edit::Remove(i));
                    }
                });
                egui::CollapsingHeader::new("parameters")
                    .default_open(false)
                    .show(ui, |ui| {
                        if let Some(new) = params_ui::edit(ui, spec) {
                            edit = Some(Edit::Switch(i, Box::new(new)));
                        }
                    });
            });
        }
        if lanes < MAX_LANES {
            ui.menu_button("+ add algorithm (side by side)", |ui| {
                for a in offered() {
                    if ui.button(a.name()).clicked() {
                        edit = Some(Edit::Add(a));
                        ui.close();
                    }
                }
            });
        }
        let done = match edit {
            Some(Edit::Switch(i, spec)) => lane_edits::switch(session, i, *spec),
            Some(Edit::Add(a)) => lane_edits::add(session, defaults(a)),
            Some(Edit::Remove(i)) => {
                session.remove_lane(i);
                Ok(())
            }
            None => Ok(()),
        };
        if let Err(e) = done {
            status.warn(e.to_string());
        }
    }
}

/// The algorithms the window offers: every built-in one (`mpc` runs causal here: a pilot's
/// future is not known), without `classical+deadzone`, which is `deadzone`.
fn offered() -> impl Iterator<Item = Algorithm> {
    Algorithm::NAMED
        .into_iter()
        .filter(|a| *a != Algorithm::ClassicalDeadZone)
}

/// The lane's algorithm selector, labelled with the lane's label (hover: what was chosen);
/// `Some` when an algorithm was picked, the lane's own included (back to its defaults).
fn algorithm_selector_ui(ui: &mut egui::Ui, spec: &AlgorithmSpec) -> Option<Algorithm> {
    let mut picked = None;
    egui::ComboBox::from_id_salt("algorithm")
        .selected_text(&spec.label)
        .show_ui(ui, |ui| {
            for a in offered() {
                if ui.selectable_label(a == spec.algorithm, a.name()).clicked() {
                    picked = Some(a);
                }
            }
        })
        .response
        .on_hover_text(&spec.choice);
    picked
}
