//! Piecewise-linear lookup tables `y(x)`, clamped at both ends (as JSBSim tables are).

use serde::{Deserialize, Serialize};

/// Breakpoints `(x, y)` with strictly increasing `x`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<[f64; 2]>", into = "Vec<[f64; 2]>")]
pub struct Table1 {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl TryFrom<Vec<[f64; 2]>> for Table1 {
    type Error = String;
    fn try_from(rows: Vec<[f64; 2]>) -> Result<Self, String> {
        if rows.len() < 2 {
            return Err("a table needs at least two [x, y] rows".into());
        }
        for (i, r) in rows.iter().enumerate() {
            if !r[0].is_finite() || !r[1].is_finite() {
                return Err(format!("table row {} holds a non-finite number", i + 1));
            }
            if i > 0 && r[0] <= rows[i - 1][0] {
                return Err(format!("table x values must increase (row {})", i + 1));
            }
        }
        Ok(Table1 {
            x: rows.iter().map(|r| r[0]).collect(),
            y: rows.iter().map(|r| r[1]).collect(),
        })
    }
}

impl From<Table1> for Vec<[f64; 2]> {
    fn from(t: Table1) -> Self {
        t.x.iter().zip(&t.y).map(|(&x, &y)| [x, y]).collect()
    }
}

impl Table1 {
    /// Linear interpolation, held constant outside the breakpoints.
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x <= self.x[0] {
            return self.y[0];
        }
        if x >= self.x[n - 1] {
            return self.y[n - 1];
        }
        // Tables are short (≤ 30 rows): a linear scan is as fast as a binary search.
        let mut i = 1;
        while self.x[i] < x {
            i += 1;
        }
        let (x0, x1, y0, y1) = (self.x[i - 1], self.x[i], self.y[i - 1], self.y[i]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// The largest y of the table.
    pub fn max_y(&self) -> f64 {
        self.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    }

    /// x of the largest y.
    pub fn argmax_x(&self) -> f64 {
        let mut best = 0;
        for i in 1..self.y.len() {
            if self.y[i] > self.y[best] {
                best = i;
            }
        }
        self.x[best]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let t = Table1::try_from(vec![[0.0, 0.0], [1.0, 2.0], [2.0, 0.0]]).unwrap();
        assert_eq!(t.eval(-1.0), 0.0);
        assert_eq!(t.eval(0.5), 1.0);
        assert_eq!(t.eval(1.5), 1.0);
        assert_eq!(t.eval(3.0), 0.0);
        assert_eq!(t.max_y(), 2.0);
        assert_eq!(t.argmax_x(), 1.0);
    }

    #[test]
    fn rejects_unsorted_rows() {
        assert!(Table1::try_from(vec![[1.0, 0.0], [0.0, 2.0]]).is_err());
        assert!(Table1::try_from(vec![[1.0, 0.0]]).is_err());
    }
}
