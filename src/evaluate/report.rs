//! `washout compare` outputs: `metrics.csv` (one row per algorithm, one column per metric)
//! and `report.md` (ranking, best algorithm per metric, parameters).

use super::Metrics;
use std::fmt::Write as _;

/// One compared algorithm.
pub struct Entry {
    /// The lane's label.
    pub label: String,
    /// Its base algorithm.
    pub algorithm: String,
    /// Its full parameters.
    pub parameters: serde_json::Value,
    /// Rows the metrics were computed from.
    pub rows: usize,
    /// The metrics.
    pub metrics: Metrics,
}

/// Fewest rows a lane needs to be scored and ranked.
pub const MIN_ROWS: usize = 10;

const AXES: [&str; 6] = ["f_x", "f_y", "f_z", "p", "q", "r"];

/// Header and rows of `metrics.csv`.
pub fn metrics_csv(entries: &[Entry]) -> String {
    let mut header = vec![
        "label".to_string(),
        "algorithm".into(),
        "perceived_error_score".into(),
    ];
    for a in AXES {
        let unit = if a.starts_with('f') { "mps2" } else { "radps" };
        for m in ["rms", "peak"] {
            header.push(format!("{a}_perceived_{m}_error_{unit}"));
        }
        header.push(format!("{a}_correlation"));
        header.push(format!("{a}_false_cue_s"));
        header.push(format!("{a}_missing_cue_s"));
        header.push(format!("{a}_lag_s"));
    }
    for i in 1..=6 {
        header.push(format!("leg{i}_peak_stroke_pct"));
    }
    for i in 1..=6 {
        header.push(format!("leg{i}_rms_stroke_pct"));
    }
    for h in [
        "min_margin_m",
        "limited_s",
        "peak_leg_speed_mps",
        "peak_leg_accel_mps2",
        "return_to_neutral_s",
        "peak_felt_jerk_mps3",
        "aircraft_peak_jerk_mps3",
        "limiter_peak_felt_jerk_mps3",
        "limiter_peak_felt_force_mps2",
        "limiter_false_cue_s",
    ] {
        header.push(h.into());
    }
    let mut out = header.join(",") + "\n";
    for e in entries {
        let m = &e.metrics;
        let mut row = vec![
            e.label.clone(),
            e.algorithm.clone(),
            format!("{}", m.perceived_error_score()),
        ];
        for a in m.specific_force.iter().chain(m.rate.iter()) {
            for v in [
                a.rms_error,
                a.peak_error,
                a.correlation,
                a.false_cue_s,
                a.missing_cue_s,
                a.lag_s,
            ] {
                row.push(format!("{v}"));
            }
        }
        let w = &m.workspace;
        row.extend(w.peak_stroke_use_pct.iter().map(|v| format!("{v}")));
        row.extend(w.rms_stroke_use_pct.iter().map(|v| format!("{v}")));
        row.push(format!("{}", w.min_margin_m));
        row.push(format!("{}", w.limited_s));
        row.push(format!("{}", w.peak_leg_speed_mps));
        row.push(format!("{}", w.peak_leg_accel_mps2));
        row.push(
            w.return_to_neutral_s
                .map(|v| format!("{v}"))
                .unwrap_or_default(),
        );
        let l = &m.limiter;
        for v in [
            l.peak_felt_jerk_mps3,
            l.aircraft_peak_jerk_mps3,
            l.limiter_peak_felt_jerk_mps3,
            l.limiter_peak_felt_force_mps2,
            l.limiter_false_cue_s,
        ] {
            row.push(format!("{v}"));
        }
        out += &(row.join(",") + "\n");
    }
    out
}

/// A metric extracted from an algorithm's results.
type MetricKey = Box<dyn Fn(&Metrics) -> f64>;

/// The best entry by a key (lower is better unless `higher`).
fn best<'a>(
    entries: &[&'a Entry],
    key: impl Fn(&Metrics) -> f64,
    higher: bool,
) -> Option<&'a Entry> {
    entries
        .iter()
        .copied()
        .filter(|e| key(&e.metrics).is_finite())
        .min_by(|a, b| {
            let (x, y) = (key(&a.metrics), key(&b.metrics));
            if higher {
                y.total_cmp(&x)
            } else {
                x.total_cmp(&y)
            }
        })
}

/// `report.md`: what was compared, the ranking, the best algorithm per metric, parameters.
/// `ended_early` (how a flight that stopped before its input's end ended) is said at the top;
/// lanes with fewer than [`MIN_ROWS`] rows are not ranked.
pub fn report_md(
    title: &str,
    source: &str,
    rig_name: &str,
    entries: &[Entry],
    images: &[(String, String)],
    notes: &[String],
    ended_early: Option<&str>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Washout comparison: {title}\n");
    if let Some(why) = ended_early {
        let _ = writeln!(
            s,
            "> **The flight ended early**: {why}. Every metric below covers only the flight up to then, not the whole input.\n"
        );
    }
    let (scored, unscored): (Vec<&Entry>, Vec<&Entry>) =
        entries.iter().partition(|e| e.rows >= MIN_ROWS);
    for e in &unscored {
        let _ = writeln!(
            s,
            "> **`{}` is not ranked**: it has {} rows (at least {MIN_ROWS} are needed to score it).\n",
            e.label, e.rows
        );
    }
    let entries: Vec<&Entry> = scored;
    let _ = writeln!(
        s,
        "Motion: {source}. Platform: {rig_name}. Every algorithm ran on the identical motion.\n"
    );
    let _ = writeln!(
        s,
        "Perceived signals: aircraft and platform specific force (z as the departure from 1 g) and angular rate through the same otolith (Young & Meiry) and semicircular-canal models; errors are platform minus aircraft. Score = Σ RMS perceived force error (m/s²) + Σ RMS perceived rate error (deg/s); lower is better.\n"
    );
    let mut ranked: Vec<&Entry> = entries.clone();
    ranked.sort_by(|a, b| {
        a.metrics
            .perceived_error_score()
            .total_cmp(&b.metrics.perceived_error_score())
    });
    let _ = writeln!(s, "## Ranking\n");
    let _ = writeln!(
        s,
        "| rank | algorithm | score | RMS f_x / f_y / f_z (m/s²) | RMS p / q / r (deg/s) | false cues (s) | missing cues (s) | max lag (s) | peak stroke (%) | min margin (mm) | limited (s) | limiter false cues (s) | peak felt jerk (m/s³) | return to neutral (s) |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (k, e) in ranked.iter().enumerate() {
        let m = &e.metrics;
        let f = &m.specific_force;
        let r = &m.rate;
        let false_cues: f64 = f.iter().chain(r.iter()).map(|a| a.false_cue_s).sum();
        let missing: f64 = f.iter().chain(r.iter()).map(|a| a.missing_cue_s).sum();
        let lag = f
            .iter()
            .chain(r.iter())
            .map(|a| a.lag_s)
            .fold(0.0, f64::max);
        let w = &m.workspace;
        let peak = w.peak_stroke_use_pct.iter().cloned().fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {:.4} / {:.4} / {:.4} | {:.3} / {:.3} / {:.3} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {} |",
            k + 1,
            e.label,
            m.perceived_error_score(),
            f[0].rms_error,
            f[1].rms_error,
            f[2].rms_error,
            r[0].rms_error.to_degrees(),
            r[1].rms_error.to_degrees(),
            r[2].rms_error.to_degrees(),
            false_cues,
            missing,
            lag,
            peak,
            w.min_margin_m * 1e3,
            w.limited_s,
            m.limiter.limiter_false_cue_s,
            m.limiter.peak_felt_jerk_mps3,
            w.return_to_neutral_s
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "not within the run".into())
        );
    }
    let _ = writeln!(s, "\n## Best algorithm per metric\n");
    let total = |key: fn(&super::AxisMetrics) -> f64| {
        move |m: &Metrics| {
            m.specific_force
                .iter()
                .chain(m.rate.iter())
                .map(key)
                .sum::<f64>()
        }
    };
    let rows: Vec<(&str, MetricKey, bool)> = vec![
        (
            "lowest perceived-motion error (score)",
            Box::new(|m: &Metrics| m.perceived_error_score()),
            false,
        ),
        (
            "lowest perceived surge error (RMS f_x)",
            Box::new(|m: &Metrics| m.specific_force[0].rms_error),
            false,
        ),
        (
            "lowest perceived pitch-rate error (RMS q)",
            Box::new(|m: &Metrics| m.rate[1].rms_error),
            false,
        ),
        (
            "highest surge correlation (f_x)",
            Box::new(|m: &Metrics| m.specific_force[0].correlation),
            true,
        ),
        (
            "fewest false cues (total s)",
            Box::new(total(|a| a.false_cue_s)),
            false,
        ),
        (
            "fewest missing cues (total s)",
            Box::new(total(|a| a.missing_cue_s)),
            false,
        ),
        (
            "smallest peak stroke use",
            Box::new(|m: &Metrics| {
                m.workspace
                    .peak_stroke_use_pct
                    .iter()
                    .cloned()
                    .fold(0.0, f64::max)
            }),
            false,
        ),
        (
            "largest margin to a leg limit",
            Box::new(|m: &Metrics| m.workspace.min_margin_m),
            true,
        ),
        (
            "least limiter action",
            Box::new(|m: &Metrics| m.workspace.limited_s),
            false,
        ),
        (
            "fewest false cues caused by the limiter (s)",
            Box::new(|m: &Metrics| m.limiter.limiter_false_cue_s),
            false,
        ),
        (
            "smallest peak felt jerk",
            Box::new(|m: &Metrics| m.limiter.peak_felt_jerk_mps3),
            false,
        ),
    ];
    for (name, key, higher) in rows {
        if let Some(e) = best(&entries, key, higher) {
            let _ = writeln!(s, "- {name}: **{}**", e.label);
        }
    }
    if !images.is_empty() {
        let _ = writeln!(s, "\n## Plots\n");
        for (file, caption) in images {
            let _ = writeln!(s, "![{caption}]({file})\n");
        }
    }
    for n in notes {
        let _ = writeln!(s, "> {n}\n");
    }
    let _ = writeln!(s, "\n## Parameters\n");
    for e in entries.iter().chain(&unscored) {
        let _ = writeln!(
            s,
            "### {} (base algorithm `{}`)\n\n```json\n{}\n```\n",
            e.label,
            e.algorithm,
            serde_json::to_string_pretty(&e.parameters).unwrap_or_default()
        );
    }
    let _ = writeln!(
        s,
        "Per-sample signals of each algorithm are in `<label>.csv` (columns as for `washout run`); every metric is in `metrics.csv`."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{Thresholds, evaluate};
    use crate::platform::Rig;

    fn entry(label: &str, rows: usize) -> Entry {
        let rig = Rig::load("default").unwrap();
        Entry {
            label: label.into(),
            algorithm: "classical".into(),
            parameters: serde_json::Value::Null,
            rows,
            metrics: evaluate(&[], &rig, &Thresholds::default()),
        }
    }

    #[test]
    fn an_early_end_is_said_first_and_lanes_without_rows_are_not_ranked() {
        let entries = [entry("scored", 500), entry("empty", 0)];
        let why = "the flight model diverged at t = 3.000 s (body rate 6.0e1 rad/s)";
        let md = report_md("t", "s", "rig", &entries, &[], &[], Some(why));
        let top: String = md.lines().take(3).collect::<Vec<_>>().join("\n");
        assert!(
            top.contains("The flight ended early") && top.contains(why),
            "{top}"
        );
        assert!(md.contains("`empty` is not ranked"), "{md}");
        let ranking = &md[md.find("## Ranking").unwrap()..md.find("## Best").unwrap()];
        assert!(ranking.contains("| 1 | scored |"), "{ranking}");
        assert!(!ranking.contains("empty"), "{ranking}");
        let best = &md[md.find("## Best").unwrap()..];
        assert!(!best.contains("**empty**"));
        // A complete flight says nothing of the kind.
        let md = report_md("t", "s", "rig", &entries[..1], &[], &[], None);
        assert!(!md.contains("ended early"));
    }
}
