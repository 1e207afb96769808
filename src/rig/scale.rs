//! Leg lengths ↔ wire values: output axis K carries leg `leg[K]`, scaled linearly
//! `c = round((L − L_min)/(L_max − L_min) · (2ᴺ − 1))` (inverted: `c' = 2ᴺ − 1 − c`), so 0 is
//! the shortest leg and 2ᴺ−1 the longest (mid-stroke ≈ half). The value is clamped to
//! 0 … 2ᴺ−1; a non-finite length is not scaled at all (the safety layer never passes one).

/// Which leg each output axis carries and whether it is inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisMap {
    /// Output axis K (0-based) carries leg `leg[K]` (0-based).
    pub leg: [usize; 6],
    /// Output axis K counts down from the longest leg.
    pub invert: [bool; 6],
}

impl AxisMap {
    /// Axis K = leg K, none inverted.
    pub const IDENTITY: AxisMap = AxisMap {
        leg: [0, 1, 2, 3, 4, 5],
        invert: [false; 6],
    };
}

/// The linear map between leg lengths (m) and N-bit values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Leg length at value 0 (m).
    pub leg_min_m: f64,
    /// Leg length at value 2ᴺ−1 (m).
    pub leg_max_m: f64,
    /// Largest value 2ᴺ−1.
    pub max_count: u32,
    /// Axis assignment.
    pub map: AxisMap,
}

impl Scale {
    /// One least-significant bit in metres, `(L_max − L_min)/(2ᴺ − 1)`.
    pub fn lsb_m(&self) -> f64 {
        (self.leg_max_m - self.leg_min_m) / f64::from(self.max_count)
    }

    /// The value of one leg length, clamped to 0 … 2ᴺ−1 (a non-finite length gives 0, the
    /// shortest leg; callers never pass one).
    pub fn count(&self, leg_m: f64, invert: bool) -> u32 {
        let u = (leg_m - self.leg_min_m) / (self.leg_max_m - self.leg_min_m);
        let c = if u.is_finite() {
            (u.clamp(0.0, 1.0) * f64::from(self.max_count)).round() as u32
        } else {
            0
        };
        let c = c.min(self.max_count);
        if invert { self.max_count - c } else { c }
    }

    /// The six axis values of six leg lengths (m).
    pub fn counts(&self, legs_m: &[f64; 6]) -> [u32; 6] {
        std::array::from_fn(|k| self.count(legs_m[self.map.leg[k]], self.map.invert[k]))
    }

    /// Leg length (m) of one axis value.
    pub fn leg_m(&self, count: u32, invert: bool) -> f64 {
        let c = if invert {
            self.max_count.saturating_sub(count)
        } else {
            count.min(self.max_count)
        };
        self.leg_min_m + self.lsb_m() * f64::from(c)
    }

    /// Leg lengths (m) of decoded axis values; legs no axis carries are `None`.
    pub fn legs_m(&self, values: &[Option<u32>; 6]) -> [Option<f64>; 6] {
        let mut legs = [None; 6];
        for k in 0..6 {
            if let Some(c) = values[k] {
                legs[self.map.leg[k]] = Some(self.leg_m(c, self.map.invert[k]));
            }
        }
        legs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_mid_inversion_and_round_trip_within_half_an_lsb() {
        let s = Scale {
            leg_min_m: 0.7,
            leg_max_m: 1.0,
            max_count: 65535,
            map: AxisMap {
                leg: [5, 4, 3, 2, 1, 0],
                invert: [true, false, false, false, false, false],
            },
        };
        assert_eq!(s.count(0.7, false), 0);
        assert_eq!(s.count(1.0, false), 65535);
        assert_eq!(s.count(0.85, false), 32768);
        assert_eq!(s.count(0.7, true), 65535);
        assert_eq!(s.count(2.0, false), 65535);
        assert_eq!(s.count(-1.0, false), 0);
        assert_eq!(s.count(f64::NAN, false), 0);
        let legs = [0.71, 0.75, 0.8, 0.85, 0.9, 0.99];
        let back = s.legs_m(&s.counts(&legs).map(Some));
        for i in 0..6 {
            assert!((back[i].unwrap() - legs[i]).abs() <= 0.5 * s.lsb_m() + 1e-12);
        }
    }
}
