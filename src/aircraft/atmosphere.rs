//! International Standard Atmosphere (US Standard Atmosphere 1976), troposphere and the
//! isothermal layer from 11 to 20 km geopotential altitude. Reference sheet §6.4.
//!
//! Troposphere: `T = T₀ − L·H`, `p = p₀ (T/T₀)^(g₀/(R L))`.
//! 11–20 km: `T = T₁₁`, `p = p₁₁ exp(−g₀ (H − 11000)/(R T₁₁))`. `ρ = p/(R T)`, `a = √(γ R T)`.

use crate::frames::STANDARD_GRAVITY_MPS2;

/// Sea-level temperature T₀ (K).
pub const SEA_LEVEL_TEMPERATURE_K: f64 = 288.15;
/// Sea-level pressure p₀ (Pa).
pub const SEA_LEVEL_PRESSURE_PA: f64 = 101_325.0;
/// Sea-level density ρ₀ (kg/m³).
pub const SEA_LEVEL_DENSITY_KGPM3: f64 = 1.225;
/// Troposphere lapse rate L (K/m).
pub const LAPSE_RATE_KPM: f64 = 0.0065;
/// Specific gas constant of dry air R = R*/M (J/(kg·K)).
pub const GAS_CONSTANT_JPKGK: f64 = 8.31432 / 0.0289644;
/// Ratio of specific heats of air γ (dimensionless).
pub const HEAT_CAPACITY_RATIO: f64 = 1.4;
/// Geopotential altitude of the tropopause (m).
pub const TROPOPAUSE_ALTITUDE_M: f64 = 11_000.0;
/// Temperature of the isothermal layer above the tropopause T₁₁ (K).
pub const TROPOPAUSE_TEMPERATURE_K: f64 = 216.65;
/// Earth radius used for the geometric → geopotential conversion (m).
pub const EARTH_RADIUS_M: f64 = 6_356_766.0;

/// Air properties at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirProperties {
    /// Static temperature T (K).
    pub temperature_k: f64,
    /// Static pressure p (Pa).
    pub pressure_pa: f64,
    /// Density ρ = p/(R T) (kg/m³).
    pub density_kgpm3: f64,
    /// Speed of sound a = √(γ R T) (m/s).
    pub speed_of_sound_mps: f64,
}

/// Geopotential altitude H from geometric altitude Z: `H = r₀Z/(r₀ + Z)`.
pub fn geopotential_altitude_m(geometric_m: f64) -> f64 {
    EARTH_RADIUS_M * geometric_m / (EARTH_RADIUS_M + geometric_m)
}

/// Temperature (K) and pressure (Pa) at geopotential altitude (clamped below at −1000 m).
fn temperature_and_pressure(geopotential_m: f64) -> (f64, f64) {
    let h = geopotential_m.max(-1000.0);
    let exponent = STANDARD_GRAVITY_MPS2 / (GAS_CONSTANT_JPKGK * LAPSE_RATE_KPM);
    if h <= TROPOPAUSE_ALTITUDE_M {
        let t = SEA_LEVEL_TEMPERATURE_K - LAPSE_RATE_KPM * h;
        (
            t,
            SEA_LEVEL_PRESSURE_PA * (t / SEA_LEVEL_TEMPERATURE_K).powf(exponent),
        )
    } else {
        let p11 = SEA_LEVEL_PRESSURE_PA
            * (TROPOPAUSE_TEMPERATURE_K / SEA_LEVEL_TEMPERATURE_K).powf(exponent);
        let p = p11
            * (-STANDARD_GRAVITY_MPS2 * (h - TROPOPAUSE_ALTITUDE_M)
                / (GAS_CONSTANT_JPKGK * TROPOPAUSE_TEMPERATURE_K))
                .exp();
        (TROPOPAUSE_TEMPERATURE_K, p)
    }
}

/// ISA at geopotential altitude `geopotential_m` (clamped below at −1000 m). Above 20 km
/// the isothermal layer is extended (the model is not meant for that height).
pub fn isa(geopotential_m: f64) -> AirProperties {
    let (temperature_k, pressure_pa) = temperature_and_pressure(geopotential_m);
    AirProperties {
        temperature_k,
        pressure_pa,
        density_kgpm3: pressure_pa / (GAS_CONSTANT_JPKGK * temperature_k),
        speed_of_sound_mps: (HEAT_CAPACITY_RATIO * GAS_CONSTANT_JPKGK * temperature_k).sqrt(),
    }
}

/// Density only, the quantity the flight model needs every derivative evaluation.
#[inline]
pub fn density_kgpm3(geopotential_m: f64) -> f64 {
    let (t, p) = temperature_and_pressure(geopotential_m);
    p / (GAS_CONSTANT_JPKGK * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference sheet §6.4 check values (H, T, p, ρ, a).
    #[test]
    fn isa_table_values() {
        let table = [
            (0.0, 288.150, 101_325.0, 1.22500, 340.294),
            (1000.0, 281.650, 89_874.6, 1.11164, 336.434),
            (1524.0, 278.244, 84_307.3, 1.05555, 334.394),
            (3048.0, 268.338, 69_681.6, 0.90464, 328.387),
            (5000.0, 255.650, 54_019.9, 0.73612, 320.529),
            (11_000.0, 216.650, 22_632.0, 0.36392, 295.069),
            (15_000.0, 216.650, 12_044.6, 0.19367, 295.069),
            (20_000.0, 216.650, 5_474.9, 0.08803, 295.069),
        ];
        for (h, t, p, rho, a) in table {
            let air = isa(h);
            assert!((air.temperature_k - t).abs() < 1e-3, "T at {h}");
            assert!(
                (air.pressure_pa - p).abs() / p < 2e-5,
                "p at {h}: {}",
                air.pressure_pa
            );
            assert!((air.density_kgpm3 - rho).abs() / rho < 1e-4, "rho at {h}");
            assert!((air.speed_of_sound_mps - a).abs() < 2e-3, "a at {h}");
        }
    }

    #[test]
    fn geopotential_conversion_is_small_at_low_altitude() {
        assert!((geopotential_altitude_m(1000.0) - 999.8427).abs() < 1e-3);
        assert_eq!(geopotential_altitude_m(0.0), 0.0);
    }
}
