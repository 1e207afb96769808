//! Sliders for the parameters of a lane's algorithm, drawn from the family's parameter table
//! ([`crate::cueing::param_table`]): label, display unit and range come from there. A
//! changed value gives a new parameter set, validated like a parameter file before the
//! session switches to it with its no-jump hand-over.

use crate::config::Source;
use crate::cueing::AlgorithmSpec;
use crate::cueing::param_table::{self, Param};
use crate::cueing::params::AlgorithmParams;
use eframe::egui;

/// One slider per applicable table row that has one; true when a value changed.
fn sliders<P: Copy>(ui: &mut egui::Ui, table: &[Param<P>], p: &mut P) -> bool {
    let mut changed = false;
    for row in table {
        let Some(s) = row.slider else { continue };
        if !(row.applies)(p) {
            continue;
        }
        let mut shown = row.get(p) * s.display_scale;
        let text = if s.display_unit.is_empty() {
            row.label.to_string()
        } else {
            format!("{} ({})", row.label, s.display_unit)
        };
        let slider = egui::Slider::new(&mut shown, s.range.0..=s.range.1)
            .logarithmic(s.logarithmic)
            .text(text);
        if ui.add(slider).on_hover_text(row.key).changed() {
            row.set(p, shown / s.display_scale);
            changed = true;
        }
    }
    changed
}

/// Show the sliders; `Some(new spec)` when a value changed and the new set is valid (an
/// invalid one, e.g. a dead-zone return above its threshold, is corrected or dropped).
pub fn edit(ui: &mut egui::Ui, spec: &AlgorithmSpec) -> Option<AlgorithmSpec> {
    let mut new = spec.clone();
    let changed = match &mut new.params {
        AlgorithmParams::Classical(p) => {
            let changed = sliders(ui, &param_table::classical(), p);
            if let Some(dz) = &mut p.deadzone {
                dz.return_accel_mps2 = dz.return_accel_mps2.min(dz.threshold_mps2);
            }
            changed
        }
        AlgorithmParams::Optimal(p) => sliders(ui, &param_table::optimal(), p),
        AlgorithmParams::Mpc(p) => sliders(ui, &param_table::mpc(), p),
    };
    if !changed {
        return None;
    }
    let source = Source::new(format!("slider of `{}`", spec.label), "");
    let checker = source.checker();
    let valid = match &new.params {
        AlgorithmParams::Classical(p) => p.validate(&checker, "classical."),
        AlgorithmParams::Optimal(p) => p.validate(&checker, "optimal."),
        AlgorithmParams::Mpc(p) => p.validate(&checker, "mpc."),
    };
    valid.ok().map(|_| new)
}
