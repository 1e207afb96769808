//! Piecewise-linear tables for the derivative evaluation, the same interpolation as
//! [`crate::table::Table1`] (`y = yᵢ + sᵢ(x − xᵢ)`, `sᵢ = (yᵢ₊₁ − yᵢ)/(xᵢ₊₁ − xᵢ)`, held
//! constant outside the breakpoints) found in constant time: a uniform grid over the
//! breakpoints' range, its cells no wider than the closest pair of breakpoints, stores for
//! each cell the interval its left edge lies in, so at most one step forward finds the
//! interval of `x`. The slopes are computed once, so a value differs from `Table1::eval`'s
//! by round-off only (a few ulp).

use crate::table::Table1;

/// Largest number of grid cells (tables with closer breakpoints take a few more steps).
const MAX_CELLS: usize = 4096;

/// One interval `[x₀, x₁]` of a table: `y = y₀ + s(x − x₀)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    x0: f64,
    x1: f64,
    y0: f64,
    slope: f64,
}

/// A [`Table1`] prepared for constant-time lookup.
#[derive(Debug, Clone, PartialEq)]
pub struct FastTable {
    segments: Vec<Segment>,
    /// First and last breakpoint's x and y.
    x_first: f64,
    x_last: f64,
    y_first: f64,
    y_last: f64,
    /// For each grid cell, the index of the segment holding the cell's left edge.
    cell_segment: Vec<u32>,
    /// 1/(cell width) (1/unit of x).
    cells_per_x: f64,
}

impl FastTable {
    /// Prepare `table` (breakpoints strictly increasing, at least two).
    pub fn new(table: &Table1) -> FastTable {
        let rows: Vec<[f64; 2]> = table.clone().into();
        let n = rows.len();
        let segments: Vec<Segment> = rows
            .windows(2)
            .map(|w| Segment {
                x0: w[0][0],
                x1: w[1][0],
                y0: w[0][1],
                slope: (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]),
            })
            .collect();
        let (x_first, x_last) = (rows[0][0], rows[n - 1][0]);
        let range = x_last - x_first;
        let min_gap = segments
            .iter()
            .map(|s| s.x1 - s.x0)
            .fold(f64::INFINITY, f64::min);
        let cells = ((range / min_gap).ceil() as usize).clamp(1, MAX_CELLS);
        let cells_per_x = cells as f64 / range;
        let mut cell_segment = Vec::with_capacity(cells);
        let mut i = 0;
        for c in 0..cells {
            let left = x_first + c as f64 / cells_per_x;
            while i + 1 < segments.len() && segments[i].x1 <= left {
                i += 1;
            }
            cell_segment.push(i as u32);
        }
        FastTable {
            segments,
            x_first,
            x_last,
            y_first: rows[0][1],
            y_last: rows[n - 1][1],
            cell_segment,
            cells_per_x,
        }
    }

    /// The segment whose interval `(x₀, x₁]` holds `x` (the first or last outside the table),
    /// for [`FastTable::eval_near`].
    #[inline]
    pub fn locate(&self, x: f64) -> usize {
        if x <= self.x_first {
            return 0;
        }
        if x >= self.x_last {
            return self.segments.len() - 1;
        }
        let cell =
            (((x - self.x_first) * self.cells_per_x) as usize).min(self.cell_segment.len() - 1);
        let mut i = self.cell_segment[cell] as usize;
        // The cell's left edge lies in segment i; x may lie in a later one (one step when
        // the cells are no wider than the closest breakpoints, a few more when capped).
        while i + 1 < self.segments.len() && self.segments[i].x1 < x {
            i += 1;
        }
        // An x a few ulp below a breakpoint can round onto the cell that starts there: the
        // segment is then the one before (x₀ < x ≤ x₁ always holds for the one returned).
        while i > 0 && x <= self.segments[i].x0 {
            i -= 1;
        }
        i
    }

    /// [`FastTable::locate`], first trying segment `hint` (a nearby x's, such as the last
    /// step's): two comparisons where `x` lies strictly inside it, the search otherwise. The
    /// same segment either way (a breakpoint itself is always searched for).
    #[inline]
    pub fn locate_from(&self, x: f64, hint: usize) -> usize {
        match self.segments.get(hint) {
            Some(s) if x > s.x0 && x < s.x1 => hint,
            _ => self.locate(x),
        }
    }

    /// `y(x)`, linear between breakpoints, held constant outside them.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        if x <= self.x_first {
            return self.y_first;
        }
        if x >= self.x_last {
            return self.y_last;
        }
        let s = &self.segments[self.locate(x)];
        s.y0 + s.slope * (x - s.x0)
    }

    /// `y(x)` when `x` is expected in segment `hint` (from [`FastTable::locate`] at a nearby
    /// x): two comparisons and the interpolation, or [`FastTable::eval`] when it is not.
    #[inline]
    pub fn eval_near(&self, x: f64, hint: usize) -> f64 {
        match self.segments.get(hint) {
            Some(s) if x > s.x0 && x <= s.x1 => s.y0 + s.slope * (x - s.x0),
            _ => self.eval(x),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Agrees with `Table1::eval` to round-off everywhere, breakpoints and both ends included.
    #[test]
    fn matches_table1() {
        let rows = vec![
            [-1.57, 0.0],
            [-0.3, -0.6],
            [-0.0873, 0.0041],
            [0.0, 0.0052],
            [0.0175, 0.0099],
            [0.28, 1.47],
            [0.6, 0.85],
            [1.57, 0.0],
        ];
        let table = Table1::try_from(rows.clone()).unwrap();
        let fast = FastTable::new(&table);
        let mut x = -2.0;
        while x < 2.0 {
            let (a, b) = (table.eval(x), fast.eval(x));
            assert!((a - b).abs() <= 1e-14, "x {x}: {a} vs {b}");
            x += 1.0e-4;
        }
        for r in &rows {
            assert!((table.eval(r[0]) - fast.eval(r[0])).abs() <= 1e-15);
        }
        // A hint from anywhere gives the same value.
        for hint in [0, 3, 6, 99] {
            for x in [-2.0, -0.2, 0.01, 0.0175, 0.3, 2.0] {
                assert!(
                    (fast.eval_near(x, hint) - fast.eval(x)).abs() <= 1e-15,
                    "x {x} hint {hint}"
                );
            }
        }
        assert!(fast.eval(f64::NAN).is_nan() && table.eval(f64::NAN).is_nan());
        // The segment found holds x, and a hint from anywhere finds the same one: at the
        // breakpoints and a few ulp either side of them (where the grid cell rounds), at the
        // ends, at NaN.
        let mut xs: Vec<f64> = vec![-2.0, -1.0, -0.2, 0.01, 0.3, 1.0, 2.0, f64::NAN];
        for r in &rows {
            let (mut below, mut above) = (r[0], r[0]);
            xs.push(r[0]);
            for _ in 0..4 {
                below = below.next_down();
                above = above.next_up();
                xs.extend([below, above]);
            }
            // The band where x − x_first rounds onto the breakpoint's own cell.
            for d in [1e-17, 5e-17, 1e-16, 2e-16, 5e-16, 1e-15] {
                xs.extend([r[0] - d, r[0] + d]);
            }
        }
        let last = fast.segments.len() - 1;
        for x in xs {
            let i = fast.locate(x);
            let s = &fast.segments[i];
            let holds = x > s.x0 && x <= s.x1;
            let beyond = (x <= fast.x_first && i == 0) || (x >= fast.x_last && i == last);
            assert!(holds || beyond || x.is_nan(), "x {x}: segment {i} {s:?}");
            for hint in 0..10 {
                assert_eq!(fast.locate_from(x, hint), i, "x {x} hint {hint}");
            }
        }
    }
}
