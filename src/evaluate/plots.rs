//! PNG plots for `washout compare`, drawn with plotters: aircraft vs each algorithm's felt
//! and perceived signals per axis, platform pose, and leg lengths with their limits.

use super::perception;
use crate::cueing::vestibular::{CanalParams, OtolithParams};
use crate::frames::STANDARD_GRAVITY_MPS2;
use crate::outdir::OutDir;
use crate::pipeline::{LaneLog, Row};
use crate::platform::Rig;
use plotters::prelude::*;
use std::path::Path;

/// One line of a chart.
pub struct Trace {
    /// Legend entry.
    pub name: String,
    /// Line colour.
    pub color: RGBColor,
    /// (time (s), value) pairs, in the chart's y unit.
    pub points: Vec<(f64, f64)>,
}

/// Line colour of the aircraft's signals (near-black).
pub const AIRCRAFT: RGBColor = RGBColor(20, 20, 20);
/// Line colours of the algorithms (and legs), cycled in order (matplotlib's tab10).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// A time chart with a title, axis labels, a legend and optional horizontal reference lines.
pub fn line_chart(
    path: &Path,
    title: &str,
    y_label: &str,
    traces: &[Trace],
    hlines: &[(f64, &str)],
) -> Result<(), String> {
    register_font();
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = BitMapBackend::new(path, (1000, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let all = traces.iter().flat_map(|t| t.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    for (y, _) in hlines {
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, -1.0, 1.0);
    }
    // A range so wide that its span overflows (values near f64's limits) has no axis the
    // plotting library can divide: refused, not drawn (it looped forever).
    let pad = ((y1 - y0) * 0.08).max(1e-6);
    let (lo, hi) = (y0 - pad, y1 + pad);
    let x_hi = x1.max(x0 + 1e-9);
    if !(lo.is_finite() && hi.is_finite() && hi > lo && x_hi.is_finite() && x_hi > x0) {
        return Err(format!(
            "{}: values span {x0:e}…{x1:e} × {y0:e}…{y1:e}, too wide to plot",
            path.display()
        ));
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x_hi, lo..hi)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    for (y, name) in hlines {
        let c = RED.mix(0.7);
        chart
            .draw_series(LineSeries::new(
                [(x0, *y), (x1, *y)],
                ShapeStyle::from(&c).stroke_width(1),
            ))
            .map_err(|e| err(&e))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c));
    }
    for t in traces {
        let color = t.color;
        chart
            .draw_series(LineSeries::new(
                t.points.iter().copied(),
                ShapeStyle::from(&color).stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(t.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(
                    [(x, y), (x + 20, y)],
                    ShapeStyle::from(&color).stroke_width(2),
                )
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

fn series(rows: &[Row], f: impl Fn(&Row) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t_s, f(r))).collect()
}

/// Every plot of a comparison into `dir`; returns (file name, caption) pairs.
pub fn write_all(
    out: &mut OutDir,
    lanes: &[LaneLog],
    rig: &Rig,
) -> Result<Vec<(String, String)>, String> {
    let mut written = Vec::new();
    let Some(first) = lanes.first() else {
        return Ok(written);
    };
    let dt = super::row_dt(&first.rows);
    let mut chart = |file: String,
                     caption: String,
                     y: &str,
                     traces: Vec<Trace>,
                     hlines: &[(f64, &str)]|
     -> Result<(), String> {
        let path = out.stage(&file).map_err(|e| e.to_string())?;
        line_chart(&path, &caption, y, &traces, hlines)?;
        written.push((file, caption));
        Ok(())
    };
    let has_aircraft = first
        .rows
        .iter()
        .any(|r| r.motion.specific_force_mps2.iter().any(|v| *v != 0.0));
    let oto = OtolithParams::default();
    let canals = [CanalParams::ROLL, CanalParams::PITCH, CanalParams::YAW];
    for i in 0..6 {
        let force = i < 3;
        let k = i % 3;
        let name = ["f_x", "f_y", "f_z", "p", "q", "r"][i];
        let (unit, scale) = if force {
            ("m/s²", 1.0)
        } else {
            ("deg/s", 180.0 / std::f64::consts::PI)
        };
        let pick_motion = |r: &Row| {
            if force {
                r.motion.specific_force_mps2[k]
            } else {
                r.motion.rates_radps[k] * scale
            }
        };
        let pick_felt = |r: &Row| {
            if force {
                r.felt.specific_force_mps2[k]
            } else {
                r.felt.rates_radps[k] * scale
            }
        };
        let mut felt = Vec::new();
        if has_aircraft {
            felt.push(Trace {
                name: "aircraft".into(),
                color: AIRCRAFT,
                points: series(&first.rows, pick_motion),
            });
        }
        for (j, l) in lanes.iter().enumerate() {
            felt.push(Trace {
                name: format!("{} (felt on the platform)", l.spec.label),
                color: PALETTE[j % 8],
                points: series(&l.rows, pick_felt),
            });
        }
        chart(
            format!("felt_{name}.png"),
            format!("{name}: aircraft vs felt on each platform"),
            &format!("{name} ({unit})"),
            felt,
            &[],
        )?;
        // Perceived: through the vestibular model (z as the departure from 1 g).
        let offset = if i == 2 { STANDARD_GRAVITY_MPS2 } else { 0.0 };
        let perceive = |v: &[f64]| {
            if force {
                perception::perceived_force(v, dt, &oto)
            } else {
                perception::perceived_rate(v, dt, &canals[k])
            }
        };
        let times: Vec<f64> = first.rows.iter().map(|r| r.t_s).collect();
        let mut perceived = Vec::new();
        if has_aircraft {
            let a: Vec<f64> = first.rows.iter().map(|r| pick_motion(r) + offset).collect();
            perceived.push(Trace {
                name: "aircraft (perceived)".into(),
                color: AIRCRAFT,
                points: times.iter().copied().zip(perceive(&a)).collect(),
            });
        }
        for (j, l) in lanes.iter().enumerate() {
            let p: Vec<f64> = l.rows.iter().map(|r| pick_felt(r) + offset).collect();
            perceived.push(Trace {
                name: format!("{} (perceived)", l.spec.label),
                color: PALETTE[j % 8],
                points: l.rows.iter().map(|r| r.t_s).zip(perceive(&p)).collect(),
            });
        }
        let label = if i == 2 {
            "perceived f_z + g (m/s²)".to_string()
        } else {
            format!("perceived {name} ({unit})")
        };
        chart(
            format!("perceived_{name}.png"),
            format!("{name} as perceived (vestibular model)"),
            &label,
            perceived,
            &[],
        )?;
    }
    for (file, caption, y, idx, scale) in [
        (
            "pose_translation.png",
            "platform translation",
            "x, y, z (m)",
            [0usize, 1, 2],
            1.0,
        ),
        (
            "pose_rotation.png",
            "platform attitude",
            "roll, pitch, yaw (deg)",
            [3, 4, 5],
            180.0 / std::f64::consts::PI,
        ),
    ] {
        let mut traces = Vec::new();
        for (j, l) in lanes.iter().enumerate() {
            for (m, &d) in idx.iter().enumerate() {
                let axis = ["x", "y", "z", "roll", "pitch", "yaw"][d];
                let mut color = PALETTE[j % 8];
                if m > 0 {
                    color = RGBColor(
                        (color.0 as f64 * (1.0 - 0.3 * m as f64)) as u8,
                        (color.1 as f64 * (1.0 - 0.3 * m as f64)) as u8,
                        (color.2 as f64 * (1.0 - 0.3 * m as f64)) as u8,
                    );
                }
                traces.push(Trace {
                    name: format!("{} {axis}", l.spec.label),
                    color,
                    points: series(&l.rows, |r| r.pose.to_array()[d] * scale),
                });
            }
        }
        chart(file.to_string(), caption.to_string(), y, traces, &[])?;
    }
    for (j, l) in lanes.iter().enumerate() {
        let traces = (0..6)
            .map(|leg| Trace {
                name: format!("leg {}", leg + 1),
                color: PALETTE[(j + leg) % 8],
                points: series(&l.rows, |r| r.legs_m[leg]),
            })
            .collect();
        chart(
            format!("legs_{}.png", l.spec.label),
            format!("{}: actuator lengths and limits", l.spec.label),
            "leg length (m)",
            traces,
            &[(rig.leg_min_m, "leg_min_m"), (rig.leg_max_m, "leg_max_m")],
        )?;
    }
    Ok(written)
}
