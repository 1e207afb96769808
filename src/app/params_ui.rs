//! Sliders (with units) for the parameters of the selected algorithm. A changed value gives a
//! new parameter set, which the session switches to with its no-jump hand-over.

use crate::cueing::AlgorithmSpec;
use crate::cueing::params::AlgorithmParams;
use eframe::egui;

fn slider(
    ui: &mut egui::Ui,
    value: &mut f64,
    range: std::ops::RangeInclusive<f64>,
    text: &str,
) -> bool {
    ui.add(egui::Slider::new(value, range).text(text)).changed()
}

/// Degrees-per-second slider over a rad/s value.
fn slider_degps(
    ui: &mut egui::Ui,
    value_radps: &mut f64,
    range_degps: std::ops::RangeInclusive<f64>,
    text: &str,
) -> bool {
    let mut d = value_radps.to_degrees();
    let changed = ui
        .add(egui::Slider::new(&mut d, range_degps).text(text))
        .changed();
    if changed {
        *value_radps = d.to_radians();
    }
    changed
}

/// Show the sliders; `Some(new spec)` when a value changed.
pub fn edit(ui: &mut egui::Ui, spec: &AlgorithmSpec) -> Option<AlgorithmSpec> {
    let mut new = spec.clone();
    let mut changed = false;
    match &mut new.params {
        AlgorithmParams::Classical(p) => {
            changed |= slider(ui, &mut p.scale, 0.0..=1.5, "scale (force)");
            changed |= slider(ui, &mut p.rotational_scale, 0.0..=1.5, "scale (rate)");
            changed |= slider(ui, &mut p.x.hp_wn_radps, 0.2..=10.0, "x HP ωn (rad/s)");
            changed |= slider(ui, &mut p.y.hp_wn_radps, 0.2..=10.0, "y HP ωn (rad/s)");
            changed |= slider(ui, &mut p.z.hp_wn_radps, 0.2..=10.0, "z HP ωn (rad/s)");
            changed |= slider(ui, &mut p.x.hp_zeta, 0.3..=2.0, "x HP ζ");
            if p.hp_order == Some(3) {
                changed |= slider(ui, &mut p.x.hp_wb_radps, 0.05..=5.0, "x HP ωb (rad/s)");
                changed |= slider(ui, &mut p.y.hp_wb_radps, 0.05..=5.0, "y HP ωb (rad/s)");
                changed |= slider(ui, &mut p.z.hp_wb_radps, 0.05..=5.0, "z HP ωb (rad/s)");
            }
            changed |= slider(ui, &mut p.x.lp_wn_radps, 0.2..=15.0, "x tilt LP ωn (rad/s)");
            changed |= slider(ui, &mut p.y.lp_wn_radps, 0.2..=15.0, "y tilt LP ωn (rad/s)");
            changed |= slider_degps(
                ui,
                &mut p.tilt_rate_limit_radps,
                0.5..=20.0,
                "tilt-rate limit (°/s)",
            );
            changed |= slider(ui, &mut p.roll.hp_wn_radps, 0.1..=5.0, "roll HP ωb (rad/s)");
            changed |= slider(
                ui,
                &mut p.pitch.hp_wn_radps,
                0.1..=5.0,
                "pitch HP ωb (rad/s)",
            );
            changed |= slider(ui, &mut p.yaw.hp_wn_radps, 0.1..=5.0, "yaw HP ωb (rad/s)");
            if let Some(dz) = &mut p.deadzone {
                changed |= slider(
                    ui,
                    &mut dz.threshold_mps2,
                    0.05..=1.0,
                    "dead-zone threshold (m/s²)",
                );
                dz.return_accel_mps2 = dz.return_accel_mps2.min(dz.threshold_mps2);
                changed |= slider(
                    ui,
                    &mut dz.return_accel_mps2,
                    0.02..=1.0,
                    "return accel (m/s²)",
                );
                dz.return_accel_mps2 = dz.return_accel_mps2.min(dz.threshold_mps2);
            }
        }
        AlgorithmParams::Optimal(p) => {
            changed |= slider(ui, &mut p.scale, 0.0..=1.5, "scale (force)");
            changed |= slider(ui, &mut p.rotational_scale, 0.0..=1.5, "scale (rate)");
            changed |= slider(
                ui,
                &mut p.input_bandwidth_radps,
                0.1..=5.0,
                "input model γ (rad/s)",
            );
            for (name, w) in [("surge", &mut p.surge), ("sway", &mut p.sway)] {
                ui.label(name);
                changed |= ui
                    .add(
                        egui::Slider::new(&mut w.q_force, 0.01..=100.0)
                            .logarithmic(true)
                            .text("Q force error"),
                    )
                    .changed();
                changed |= ui
                    .add(
                        egui::Slider::new(&mut w.q_rate, 0.01..=100.0)
                            .logarithmic(true)
                            .text("Q rate error"),
                    )
                    .changed();
                changed |= ui
                    .add(
                        egui::Slider::new(&mut w.rd_position, 0.01..=1000.0)
                            .logarithmic(true)
                            .text("R_d position (1/m²)"),
                    )
                    .changed();
                changed |= ui
                    .add(
                        egui::Slider::new(&mut w.r_accel, 0.001..=10.0)
                            .logarithmic(true)
                            .text("R accel"),
                    )
                    .changed();
                changed |= ui
                    .add(
                        egui::Slider::new(&mut w.r_rate, 0.01..=100.0)
                            .logarithmic(true)
                            .text("R tilt rate"),
                    )
                    .changed();
            }
        }
    }
    changed.then_some(new)
}
