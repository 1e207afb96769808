//! The live plots below the rig views, one page at a time: specific force, angular rate, the
//! washout channels, leg lengths and stroke use. White is the aircraft, colours what each
//! lane's platform delivers. The histories are borrowed, not copied (10 Hz points).

use super::history::Series;
use super::palette;
use super::session::{LaneHistory, LiveSession};
use crate::cueing::AlgorithmSpec;
use crate::cueing::params::AlgorithmParams;
use crate::render::scene;
use eframe::egui;
use egui_plot::{HLine, Legend, Line, Plot, PlotPoints, PlotUi};
use serde::{Deserialize, Serialize};

/// Which plots are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlotPage {
    /// Specific force per axis: the aircraft's and what each platform delivers.
    SpecificForce,
    /// Angular rate per axis: the aircraft's and what each platform delivers.
    AngularRate,
    /// The washout channels: high-passed accelerations, tilt coordination, high-passed rates.
    Channels,
    /// Leg lengths against the rig's limits, and stroke use now.
    Legs,
}

impl PlotPage {
    const ALL: [(PlotPage, &'static str); 4] = [
        (PlotPage::SpecificForce, "specific force"),
        (PlotPage::AngularRate, "angular rate"),
        (PlotPage::Channels, "washout channels"),
        (PlotPage::Legs, "leg lengths"),
    ];
}

/// The plot panel.
pub struct Plots {
    /// The page shown.
    pub page: PlotPage,
}

/// The tilt-rate limit of a lane's tilt coordination (rad/s); `None` where the algorithm
/// has none (optimal).
pub fn tilt_rate_limit_radps(spec: &AlgorithmSpec) -> Option<f64> {
    match &spec.params {
        AlgorithmParams::Classical(p) => Some(p.tilt_rate_limit_radps),
        AlgorithmParams::Optimal(_) => None,
    }
}

impl Plots {
    /// The panel showing `page`.
    pub fn new(page: PlotPage) -> Self {
        Plots { page }
    }

    /// Show the page selector and the page's plots.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &LiveSession) {
        ui.horizontal(|ui| {
            for (page, name) in PlotPage::ALL {
                ui.selectable_value(&mut self.page, page, name);
            }
            ui.label("(white: aircraft; colours: what each platform delivers)");
        });
        let height = (ui.available_height() - 8.0).max(60.0);
        let width = (ui.available_width() / 3.0 - 8.0).max(100.0);
        let plot = |id: &str, y_label: &str| {
            Plot::new(id.to_string())
                .height(height)
                .width(width)
                .show_crosshair(false)
                .show_background(false)
                .allow_scroll(false)
                .legend(Legend::default())
                .y_axis_label(y_label.to_string())
                .x_axis_label("t (s)")
        };
        let s = session;
        ui.horizontal(|ui| match self.page {
            PlotPage::SpecificForce | PlotPage::AngularRate => {
                let force = self.page == PlotPage::SpecificForce;
                for axis in 0..3 {
                    let (name, unit) = if force {
                        (["f_x", "f_y", "f_z"][axis], "m/s²")
                    } else {
                        (["p", "q", "r"][axis], "rad/s")
                    };
                    plot(name, &format!("{name} ({unit})")).show(ui, |p| {
                        motion_lines(p, s, force, axis, name);
                    });
                }
            }
            PlotPage::Channels => {
                plot("hp_accel", "high-passed accel (m/s²)").show(ui, |p| {
                    lane_axis_lines(p, s, &["x", "y", "z"], |h| &h.hp_accel);
                });
                plot("tilt", "tilt (rad), tilt rate (rad/s)").show(ui, |p| tilt_lines(p, s));
                plot("hp_rate", "high-passed rates (rad/s)").show(ui, |p| {
                    lane_axis_lines(p, s, &["roll", "pitch", "yaw"], |h| &h.hp_rate);
                });
            }
            PlotPage::Legs => {
                for (k, legs) in [(0usize, 0..3usize), (1, 3..6)] {
                    plot(&format!("legs{k}"), "leg length (m)").show(ui, |p| {
                        leg_lines(p, s, legs);
                    });
                }
                plot("pose", "stroke use (%)").show(ui, |p| stroke_bars(p, s));
            }
        });
    }
}

/// The aircraft's and every lane's felt specific force (or rate) on one axis.
fn motion_lines<'a>(p: &mut PlotUi<'a>, s: &'a LiveSession, force: bool, axis: usize, name: &str) {
    let a = if force {
        &s.aircraft_history.f[axis]
    } else {
        &s.aircraft_history.w[axis]
    };
    p.line(
        Line::new(format!("aircraft {name}"), PlotPoints::Borrowed(a.points()))
            .color(palette::AIRCRAFT),
    );
    for (i, (spec, l)) in s.lanes().enumerate() {
        let h = if force {
            &l.history.sim_f[axis]
        } else {
            &l.history.sim_w[axis]
        };
        p.line(
            Line::new(
                format!("{} sim {name}", spec.label),
                PlotPoints::Borrowed(h.points()),
            )
            .color(palette::lane(i)),
        );
    }
}

/// One line per lane and axis of a three-axis channel, shaded per axis.
fn lane_axis_lines<'a>(
    p: &mut PlotUi<'a>,
    s: &'a LiveSession,
    axes: &[&str; 3],
    series: impl Fn(&'a LaneHistory) -> &'a [Series; 3],
) {
    for (i, (spec, l)) in s.lanes().enumerate() {
        for (k, n) in axes.iter().enumerate() {
            p.line(
                Line::new(
                    format!("{} {n}", spec.label),
                    PlotPoints::Borrowed(series(&l.history)[k].points()),
                )
                .color(palette::lane(i).gamma_multiply(1.0 - 0.25 * k as f32)),
            );
        }
    }
}

/// Tilt and tilt rate of every lane, with each lane's own tilt-rate limit (±).
fn tilt_lines<'a>(p: &mut PlotUi<'a>, s: &'a LiveSession) {
    for (i, (spec, l)) in s.lanes().enumerate() {
        let color = palette::lane(i);
        if let Some(limit) = tilt_rate_limit_radps(spec) {
            let name = format!("{} tilt-rate limit", spec.label);
            for y in [limit, -limit] {
                p.hline(
                    HLine::new(name.clone(), y)
                        .color(color)
                        .style(egui_plot::LineStyle::dotted_loose()),
                );
            }
        }
        for (k, n) in ["roll", "pitch"].iter().enumerate() {
            p.line(
                Line::new(
                    format!("{} tilt {n}", spec.label),
                    PlotPoints::Borrowed(l.history.tilt[k].points()),
                )
                .color(color.gamma_multiply(1.0 - 0.3 * k as f32)),
            );
            p.line(
                Line::new(
                    format!("{} tilt rate {n}", spec.label),
                    PlotPoints::Borrowed(l.history.tilt_rate[k].points()),
                )
                .color(color.gamma_multiply(0.5))
                .style(egui_plot::LineStyle::dashed_dense()),
            );
        }
    }
}

/// Lengths of legs `legs` of every lane, between the rig's limits.
fn leg_lines<'a>(p: &mut PlotUi<'a>, s: &'a LiveSession, legs: std::ops::Range<usize>) {
    p.hline(HLine::new("min", s.rig().leg_min_m).color(palette::LIMIT));
    p.hline(HLine::new("max", s.rig().leg_max_m).color(palette::LIMIT));
    for (i, (spec, l)) in s.lanes().enumerate() {
        for leg in legs.clone() {
            p.line(
                Line::new(
                    format!("{} leg {}", spec.label, leg + 1),
                    PlotPoints::Borrowed(l.history.legs[leg].points()),
                )
                .color(palette::lane(i).gamma_multiply(1.0 - 0.2 * (leg % 3) as f32)),
            );
        }
    }
}

/// The stroke use of each leg now, one bar group per leg, one bar per lane.
fn stroke_bars(p: &mut PlotUi<'_>, s: &LiveSession) {
    for (i, (spec, l)) in s.lanes().enumerate() {
        let Some(row) = &l.last else { continue };
        let bars: Vec<egui_plot::Bar> = scene::stroke_use(s.rig(), &row.legs_m)
            .iter()
            .enumerate()
            .map(|(k, u)| {
                egui_plot::Bar::new((k + 1) as f64 + 0.18 * i as f64, u * 100.0).width(0.16)
            })
            .collect();
        p.bar_chart(egui_plot::BarChart::new(spec.label.clone(), bars).color(palette::lane(i)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cueing::params::built_in;

    #[test]
    fn the_tilt_rate_limit_is_the_lanes_own() {
        let spec = crate::cueing::parse_list("classical:tilt_rate_limit=0.1")
            .unwrap()
            .remove(0);
        assert_eq!(tilt_rate_limit_radps(&spec), Some(0.1));
        let default = built_in("classical").unwrap();
        assert!((tilt_rate_limit_radps(&default).unwrap() - 3f64.to_radians()).abs() < 1e-12);
        assert_eq!(tilt_rate_limit_radps(&built_in("optimal").unwrap()), None);
    }
}
