//! The live plots below the rig views, one page at a time: specific force, angular rate, the
//! washout channels, leg lengths and stroke use. White is the aircraft, colours what each
//! lane's platform delivers. The histories are borrowed, not copied (10 Hz points). Each
//! plot shows at least a minimum span for its unit and keeps its legend above the data
//! ([`super::plot_range`]); a lane's lines share one legend entry (its colour).

use super::history::Series;
use super::palette;
use super::plot_range::{self, y_range};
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
        AlgorithmParams::Mpc(p) => Some(p.tilt_rate_limit_radps),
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
        let plot = |id: &str, y_label: &str, range: Option<(f64, f64)>| {
            let mut plot = Plot::new(id.to_string())
                .height(height)
                .width(width)
                .show_crosshair(false)
                .show_background(false)
                .allow_scroll(false)
                .legend(Legend::default().position(egui_plot::Corner::RightTop))
                .y_axis_label(y_label.to_string())
                .x_axis_label("t (s)");
            if let Some((lo, hi)) = range {
                plot = plot.include_y(lo).include_y(hi);
            }
            plot
        };
        let s = session;
        let lanes = s.lane_count();
        let height_px = f64::from(height);
        ui.horizontal(|ui| match self.page {
            PlotPage::SpecificForce | PlotPage::AngularRate => {
                let force = self.page == PlotPage::SpecificForce;
                for axis in 0..3 {
                    let (name, unit, min_span) = if force {
                        (
                            ["f_x", "f_y", "f_z"][axis],
                            "m/s²",
                            plot_range::MIN_SPAN_MPS2,
                        )
                    } else {
                        (["p", "q", "r"][axis], "rad/s", plot_range::MIN_SPAN_RADPS)
                    };
                    let range = y_range(
                        motion_series(s, force, axis),
                        &[],
                        min_span,
                        1 + lanes,
                        height_px,
                    );
                    plot(name, &format!("{name} ({unit})"), range).show(ui, |p| {
                        motion_lines(p, s, force, axis, name);
                    });
                }
            }
            PlotPage::Channels => {
                let range = y_range(
                    s.lanes()
                        .flat_map(|(_, l)| l.history.hp_accel.iter().map(Series::points)),
                    &[],
                    plot_range::MIN_SPAN_MPS2,
                    lanes,
                    height_px,
                );
                plot("hp_accel", "high-passed accel x, y, z (m/s²)", range).show(ui, |p| {
                    lane_axis_lines(p, s, |h| &h.hp_accel);
                });
                let limits: Vec<f64> = s
                    .lanes()
                    .filter_map(|(spec, _)| tilt_rate_limit_radps(spec))
                    .flat_map(|l| [l, -l])
                    .collect();
                let range = y_range(
                    s.lanes().flat_map(|(_, l)| {
                        l.history
                            .tilt
                            .iter()
                            .chain(&l.history.tilt_rate)
                            .map(Series::points)
                    }),
                    &limits,
                    plot_range::MIN_SPAN_RAD,
                    lanes,
                    height_px,
                );
                plot(
                    "tilt",
                    "tilt (rad, solid), tilt rate (rad/s, dashed; limit dotted)",
                    range,
                )
                .show(ui, |p| tilt_lines(p, s));
                let range = y_range(
                    s.lanes()
                        .flat_map(|(_, l)| l.history.hp_rate.iter().map(Series::points)),
                    &[],
                    plot_range::MIN_SPAN_RADPS,
                    lanes,
                    height_px,
                );
                plot(
                    "hp_rate",
                    "high-passed rates roll, pitch, yaw (rad/s)",
                    range,
                )
                .show(ui, |p| {
                    lane_axis_lines(p, s, |h| &h.hp_rate);
                });
            }
            PlotPage::Legs => {
                let limits = [s.rig().leg_min_m, s.rig().leg_max_m];
                for (k, legs) in [(0usize, 0..3usize), (1, 3..6)] {
                    let range = y_range(
                        s.lanes().flat_map(|(_, l)| {
                            l.history.legs[legs.clone()].iter().map(Series::points)
                        }),
                        &limits,
                        plot_range::MIN_SPAN_M,
                        lanes + 1,
                        height_px,
                    );
                    let title = format!("leg {}–{} length (m)", legs.start + 1, legs.end);
                    plot(&format!("legs{k}"), &title, range).show(ui, |p| {
                        leg_lines(p, s, legs);
                    });
                }
                let range = y_range([], &[0.0, 100.0], 0.0, lanes, height_px);
                plot("pose", "stroke use per leg (%)", range).show(ui, |p| stroke_bars(p, s));
            }
        });
    }
}

/// The aircraft's and every lane's felt specific force (or rate) series on one axis.
fn motion_series(
    s: &LiveSession,
    force: bool,
    axis: usize,
) -> impl Iterator<Item = &[egui_plot::PlotPoint]> {
    let aircraft = if force {
        &s.aircraft_history.f[axis]
    } else {
        &s.aircraft_history.w[axis]
    };
    std::iter::once(aircraft.points()).chain(s.lanes().map(move |(_, l)| {
        if force {
            l.history.sim_f[axis].points()
        } else {
            l.history.sim_w[axis].points()
        }
    }))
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

/// One line per lane and axis of a three-axis channel, shaded per axis (darker: later
/// axis); one legend entry per lane.
fn lane_axis_lines<'a>(
    p: &mut PlotUi<'a>,
    s: &'a LiveSession,
    series: impl Fn(&'a LaneHistory) -> &'a [Series; 3],
) {
    for (i, (spec, l)) in s.lanes().enumerate() {
        for k in 0..3 {
            p.line(
                Line::new(
                    spec.label.clone(),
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
            for y in [limit, -limit] {
                p.hline(
                    HLine::new(spec.label.clone(), y)
                        .color(color)
                        .style(egui_plot::LineStyle::dotted_loose()),
                );
            }
        }
        for k in 0..2 {
            p.line(
                Line::new(
                    spec.label.clone(),
                    PlotPoints::Borrowed(l.history.tilt[k].points()),
                )
                .color(color.gamma_multiply(1.0 - 0.3 * k as f32)),
            );
            p.line(
                Line::new(
                    spec.label.clone(),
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
    p.hline(HLine::new("leg limits", s.rig().leg_min_m).color(palette::LIMIT));
    p.hline(HLine::new("leg limits", s.rig().leg_max_m).color(palette::LIMIT));
    for (i, (spec, l)) in s.lanes().enumerate() {
        for leg in legs.clone() {
            p.line(
                Line::new(
                    spec.label.clone(),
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
