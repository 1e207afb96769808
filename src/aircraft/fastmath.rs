//! Inverse trigonometric functions and the ISA density for small departures from a known
//! nearby value, equal to the library functions to round-off (series truncated where the
//! next term is below 10⁻¹⁶ relative) but without their cost in every step. Each result is a
//! function of its arguments only: the reference each uses is the one nearest the argument on a
//! fixed grid, so a cached reference never changes a result.

use super::atmosphere::{LAPSE_RATE_KPM, density_kgpm3};

/// `atan d = d − d³/3 + d⁵/5 − d⁷/7 (+ d⁹/9 …)`, for |d| ≤ 0.01 (the first term left out is
/// below 1.2·10⁻¹⁹).
#[inline(always)]
pub(crate) fn atan_small(d: f64) -> f64 {
    let d2 = d * d;
    d * (1.0 - d2 * (1.0 / 3.0 - d2 * (1.0 / 5.0 - d2 * (1.0 / 7.0))))
}

/// `asin s`: for |s| ≤ 0.01 the series `s + s³/6 + 3s⁵/40 + 5s⁷/112` (the next term,
/// 35s⁹/1152, is below 3.1·10⁻²⁰), otherwise the library function.
#[inline(always)]
pub(crate) fn asin(s: f64) -> f64 {
    if s.abs() <= 0.01 {
        let s2 = s * s;
        s * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0))))
    } else {
        s.asin()
    }
}

/// `1/√s` for `s` near 1 (a quaternion's squared norm within a step, `s = 1 + ε` with
/// |ε| ~ 10⁻⁸): `1 − ε/2 + 3ε²/8 − 5ε³/16` for |ε| ≤ 10⁻⁵ (the next term, 35ε⁴/128, is
/// below 3·10⁻²¹), otherwise `1/√s`.
#[inline(always)]
pub(crate) fn inverse_sqrt_near_one(s: f64) -> f64 {
    let e = s - 1.0;
    if e.abs() <= 1e-5 {
        1.0 - e * (0.5 - e * (3.0 / 8.0 - e * (5.0 / 16.0)))
    } else {
        1.0 / s.sqrt()
    }
}

/// Spacing of the reference angles of [`AngleGrid`] (rad).
const GRID_RAD: f64 = 1.0 / 64.0;
/// tan(GRID_RAD/2) = 0.007 812 658 949 600 008, less 10⁻¹⁴: a grid angle is taken only for
/// an angle within half a spacing of it, so only the nearest one ever is, and a result does
/// not depend on the grid kept (within about 10⁻¹⁴ rad of a midpoint neither neighbour is,
/// and the library function answers).
const HALF_GRID_TAN: f64 = 0.007_812_658_949_59;

/// `atan2(y, x)` as `g + atan δ`, `δ = tan(θ − g) = (y cos g − x sin g)/(x cos g + y sin g)`,
/// with `g` the multiple of 1/64 rad nearest the angle (so |δ| ≤ tan(1/128)); the grid angle
/// and its sine and cosine are kept for the next call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngleGrid {
    angle_rad: f64,
    sin: f64,
    cos: f64,
}

impl Default for AngleGrid {
    fn default() -> Self {
        AngleGrid::nearest(0.0)
    }
}

impl AngleGrid {
    fn nearest(angle_rad: f64) -> Self {
        let g = (angle_rad / GRID_RAD).round() * GRID_RAD;
        let (sin, cos) = g.sin_cos();
        AngleGrid {
            angle_rad: g,
            sin,
            cos,
        }
    }

    #[inline(always)]
    fn try_atan2(&self, y: f64, x: f64) -> Option<f64> {
        let num = y * self.cos - x * self.sin;
        let den = x * self.cos + y * self.sin;
        if den > 0.0 && num.abs() <= HALF_GRID_TAN * den {
            let a = self.angle_rad + atan_small(num / den);
            // Within atan2's range (−π, π] only: across ±π the grid is not uniform (2π is
            // no multiple of its spacing), so there the nearest grid angle is re-taken.
            (a > -std::f64::consts::PI && a <= std::f64::consts::PI).then_some(a)
        } else {
            None
        }
    }

    /// `atan2(y, x)` to round-off (NaN for non-finite input, as atan2).
    #[inline]
    pub(crate) fn atan2(&mut self, y: f64, x: f64) -> f64 {
        if let Some(a) = self.try_atan2(y, x) {
            return a;
        }
        let exact = y.atan2(x);
        if !exact.is_finite() {
            return exact;
        }
        *self = AngleGrid::nearest(exact);
        // The nearest grid angle holds the angle within half a spacing (ties aside).
        self.try_atan2(y, x).unwrap_or(exact)
    }
}

/// Spacing of the reference altitudes of [`DensityGrid`] (m).
const DENSITY_GRID_M: f64 = 4.0;
/// Below this geopotential altitude (m) the troposphere's law holds for the reference and
/// the argument (tropopause at 11 km).
const DENSITY_SERIES_TOP_M: f64 = 10_900.0;

/// ISA density in the troposphere from the nearest multiple of 4 m, `H_r`:
/// `ρ(H) = ρ(H_r)(1 − x)^k`, `x = L(H − H_r)/T(H_r)`, `k = g₀/(R L) − 1`, with
/// `(1 − x)^k = 1 − kx + C(k,2)x² − C(k,3)x³ + C(k,4)x⁴` (|x| ≤ 6·10⁻⁵, the next term is
/// below 10⁻²²); elsewhere [`density_kgpm3`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DensityGrid {
    altitude_m: f64,
    density_kgpm3: f64,
    /// L/T(H_r) (1/m).
    lapse_per_temperature_per_m: f64,
}

impl Default for DensityGrid {
    fn default() -> Self {
        DensityGrid::at(0.0)
    }
}

impl DensityGrid {
    fn at(altitude_m: f64) -> Self {
        use super::atmosphere::SEA_LEVEL_TEMPERATURE_K;
        DensityGrid {
            altitude_m,
            density_kgpm3: density_kgpm3(altitude_m),
            lapse_per_temperature_per_m: LAPSE_RATE_KPM
                / (SEA_LEVEL_TEMPERATURE_K - LAPSE_RATE_KPM * altitude_m),
        }
    }

    /// Density (kg/m³) at geopotential altitude `geopotential_m`, equal to
    /// [`density_kgpm3`] to round-off.
    #[inline]
    pub(crate) fn density_kgpm3(&mut self, geopotential_m: f64) -> f64 {
        use super::atmosphere::GAS_CONSTANT_JPKGK;
        use crate::frames::STANDARD_GRAVITY_MPS2;
        if geopotential_m.is_nan() || geopotential_m.abs() >= DENSITY_SERIES_TOP_M {
            return density_kgpm3(geopotential_m);
        }
        let reference = (geopotential_m / DENSITY_GRID_M).round() * DENSITY_GRID_M;
        if reference != self.altitude_m {
            *self = DensityGrid::at(reference);
        }
        let k = STANDARD_GRAVITY_MPS2 / (GAS_CONSTANT_JPKGK * LAPSE_RATE_KPM) - 1.0;
        let x = self.lapse_per_temperature_per_m * (geopotential_m - self.altitude_m);
        let c2 = k * (k - 1.0) / 2.0;
        let c3 = c2 * (k - 2.0) / 3.0;
        let c4 = c3 * (k - 3.0) / 4.0;
        self.density_kgpm3 * (1.0 - x * (k - x * (c2 - x * (c3 - x * c4))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_matches_library() {
        let mut grid = AngleGrid::default();
        let mut a: f64 = -3.2;
        while a < 3.2 {
            let (y, x) = (2.0 * a.sin(), 2.0 * a.cos());
            let (fast, exact) = (grid.atan2(y, x), y.atan2(x));
            assert!((fast - exact).abs() <= 4e-16, "{a}: {fast} vs {exact}");
            // A fresh grid gives the same result: no history.
            assert_eq!(AngleGrid::default().atan2(y, x), fast);
            a += 0.000_37;
        }
        assert!(grid.atan2(f64::NAN, 1.0).is_nan());
    }

    /// Near a midpoint between two grid angles the result is the same whichever neighbour
    /// is kept, or none.
    #[test]
    fn atan2_has_no_history_at_midpoints() {
        let at = |g: f64| {
            let mut grid = AngleGrid::default();
            grid.atan2(g.sin(), g.cos());
            grid
        };
        for k in [-150, -7, -1, 0, 1, 3, 64, 149] {
            let mid = (k as f64 + 0.5) * GRID_RAD;
            for d in [0.0, 1e-16, 1e-15, 5e-15, 1e-14, 2e-14, 1e-13, 1e-12] {
                for a in [mid - d, mid + d] {
                    let (y, x) = (3.0 * a.sin(), 3.0 * a.cos());
                    let fresh = AngleGrid::default().atan2(y, x);
                    let low = at(mid - 0.5 * GRID_RAD).atan2(y, x);
                    let high = at(mid + 0.5 * GRID_RAD).atan2(y, x);
                    assert_eq!(low.to_bits(), fresh.to_bits(), "{a}");
                    assert_eq!(high.to_bits(), fresh.to_bits(), "{a}");
                    assert!((fresh - y.atan2(x)).abs() <= 4e-16, "{a}");
                }
            }
        }
    }

    #[test]
    fn inverse_sqrt_matches_library() {
        let mut e = -2e-5;
        while e < 2e-5 {
            let s = 1.0 + e;
            let (fast, exact) = (inverse_sqrt_near_one(s), 1.0 / s.sqrt());
            assert!((fast - exact).abs() <= 3e-16, "{s}: {fast} vs {exact}");
            e += 3.1e-8;
        }
    }

    #[test]
    fn asin_matches_library() {
        let mut s = -0.02;
        while s < 0.02 {
            assert!((asin(s) - s.asin()).abs() <= 1e-18 + 2e-16 * s.abs(), "{s}");
            s += 1.7e-5;
        }
    }

    #[test]
    fn density_matches_isa() {
        let mut grid = DensityGrid::default();
        let mut h = -500.0;
        while h < 12_000.0 {
            let (fast, exact) = (grid.density_kgpm3(h), density_kgpm3(h));
            assert!(
                (fast - exact).abs() <= 3e-15 * exact,
                "{h}: {fast} vs {exact}"
            );
            assert_eq!(DensityGrid::default().density_kgpm3(h), fast);
            h += 0.731;
        }
    }
}
