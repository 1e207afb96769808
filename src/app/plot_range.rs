//! Vertical range of a live plot: at least a minimum span per unit, so that trim-level noise
//! (0.001 m/s²) is not magnified into apparent signal, and headroom above the data for the
//! legend in the top corner, so that it never covers a trace.

use egui_plot::PlotPoint;

/// Smallest vertical span of a specific-force or acceleration plot (m/s²).
pub const MIN_SPAN_MPS2: f64 = 1.0;
/// Smallest vertical span of a rate plot (rad/s): 2 °/s.
pub const MIN_SPAN_RADPS: f64 = 0.034_906_585_039_886_59;
/// Smallest vertical span of an angle plot (rad): 2°.
pub const MIN_SPAN_RAD: f64 = 0.034_906_585_039_886_59;
/// Smallest vertical span of a length plot (m): 1 cm.
pub const MIN_SPAN_M: f64 = 0.01;
/// Height of one legend entry (points), with the legend's margin.
const LEGEND_ENTRY_PX: f64 = 18.0;
const LEGEND_MARGIN_PX: f64 = 10.0;

/// The range `(lo, hi)` a plot of `series` (and of the `fixed` values, e.g. limit lines)
/// shows: the data's range widened about its centre to `min_span`, then raised at the top so
/// that a legend of `legend_entries` rows in a plot `height_px` high sits above the data.
/// Non-finite points are ignored; `None` without any finite value.
pub fn y_range<'a>(
    series: impl IntoIterator<Item = &'a [PlotPoint]>,
    fixed: &[f64],
    min_span: f64,
    legend_entries: usize,
    height_px: f64,
) -> Option<(f64, f64)> {
    let values = series
        .into_iter()
        .flat_map(|s| s.iter().map(|p| p.y))
        .chain(fixed.iter().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold(None, |acc: Option<(f64, f64)>, v| {
        Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
    })?;
    let (mut lo, mut hi) = (lo, hi);
    if hi - lo < min_span {
        let centre = 0.5 * (lo + hi);
        lo = centre - 0.5 * min_span;
        hi = centre + 0.5 * min_span;
    }
    // The legend takes `legend_px` of the plot's height at the top: the data get the rest.
    let legend_px = if legend_entries == 0 {
        0.0
    } else {
        legend_entries as f64 * LEGEND_ENTRY_PX + LEGEND_MARGIN_PX
    };
    let share = (legend_px / height_px.max(1.0)).clamp(0.0, 0.6);
    hi += (hi - lo) * share / (1.0 - share);
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(values: &[f64]) -> Vec<PlotPoint> {
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| PlotPoint::new(i as f64, v))
            .collect()
    }

    #[test]
    fn trim_noise_is_shown_at_the_minimum_span() {
        let trim = points(&[-9.8061, -9.8058, -9.8060]);
        let (lo, hi) = y_range([trim.as_slice()], &[], MIN_SPAN_MPS2, 0, 300.0).unwrap();
        assert!((hi - lo - 1.0).abs() < 1e-12, "{lo}…{hi}");
        assert!((0.5 * (lo + hi) + 9.80595).abs() < 1e-9);
    }

    #[test]
    fn a_wide_signal_keeps_its_range_and_the_legend_sits_above_it() {
        let a = points(&[-2.0, 3.0]);
        let b = points(&[f64::NAN, 1.0]);
        let (lo, hi) = y_range([a.as_slice(), b.as_slice()], &[], 1.0, 3, 200.0).unwrap();
        assert_eq!(lo, -2.0);
        // 3 entries: 64 px of 200 are legend, so the data's 5 units are 136/200 of the span.
        let share = 64.0 / 200.0;
        assert!(
            (hi - (3.0 + 5.0 * share / (1.0 - share))).abs() < 1e-12,
            "{hi}"
        );
        // The top of the data is below the legend's bottom edge.
        let legend_bottom = hi - (hi - lo) * share;
        assert!(legend_bottom >= 3.0 - 1e-12);
    }

    #[test]
    fn limit_lines_count_and_no_data_gives_none() {
        let (lo, hi) = y_range([], &[0.4, 0.6], MIN_SPAN_M, 0, 100.0).unwrap();
        assert_eq!((lo, hi), (0.4, 0.6));
        assert_eq!(y_range([], &[f64::INFINITY], 1.0, 2, 100.0), None);
    }
}
