//! Plot history: per-series sliding windows of `(t, value)` points that stay contiguous, so
//! plots borrow them without copying. A window holds up to `2N` points; when full, the
//! oldest `N` are dropped in one move (amortised O(1) per point), keeping at least the last
//! `N` (the requested span).

use egui_plot::PlotPoint;

/// One series.
#[derive(Debug, Clone)]
pub struct Series {
    points: Vec<PlotPoint>,
    span: usize,
}

impl Series {
    /// An empty series keeping at least the last `span` points.
    pub fn new(span: usize) -> Self {
        Series {
            points: Vec::with_capacity(2 * span.max(1)),
            span: span.max(1),
        }
    }

    /// Append the point `(t, v)`.
    pub fn push(&mut self, t: f64, v: f64) {
        if self.points.len() >= 2 * self.span {
            self.points.drain(..self.span);
        }
        self.points.push(PlotPoint::new(t, v));
    }

    /// The points, oldest first (at least the last `span`, at most `2·span`).
    pub fn points(&self) -> &[PlotPoint] {
        &self.points
    }

    /// Drop every point.
    pub fn clear(&mut self) {
        self.points.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_recent_span_contiguous() {
        let mut s = Series::new(100);
        for k in 0..1000 {
            s.push(k as f64, -(k as f64));
        }
        let p = s.points();
        assert!(p.len() >= 100 && p.len() <= 200);
        assert_eq!(p.last().unwrap(), &PlotPoint::new(999.0, -999.0));
        assert!(
            p.windows(2).all(|w| w[1].x == w[0].x + 1.0),
            "contiguous and ordered"
        );
    }
}
