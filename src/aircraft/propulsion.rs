//! Piston engine and fixed-pitch propeller.
//!
//! Engine: commanded shaft power `P_cmd = P_max · σ_lapse · τ(throttle)` with the Gagg–Ferrar
//! lapse `σ_lapse = σ − (1 − σ)/7.55` (σ = ρ/ρ₀) and torque fraction
//! `τ = idle + (1 − idle)·throttle`; actual power follows with a first-order lag
//! `Ṗ = (P_cmd − P)/T_engine`. Engine torque at the rated speed is `Q_e = P/(2π n_rated)`
//! (a piston engine's torque is roughly constant with rpm at fixed throttle).
//! Propeller: `J = V/(nD)`, `T = C_T(J) ρ n² D⁴`, `P_prop = C_P(J) ρ n³ D⁵`,
//! `Q_p = P_prop/(2πn)`; shaft speed `I·2π·ṅ = Q_e − Q_p` (reference sheet §6.3).
//!
//! On the airframe (see [`super::dynamics`]): thrust along body x at the hub `r_prop`
//! (moment `r_prop × (T, 0, 0)`); the engine's torque reaction `−s·Q_e` about body x
//! (s = +1 for a propeller turning clockwise seen from behind, which rolls the aircraft
//! left); the gyroscopic moment `−ω × h` of the propeller's angular momentum
//! `h = (s·I·2πn, 0, 0)`.
//!
//! Slipstream (actuator-disc theory, as JSBSim's FGPropeller): induced velocity at the disc
//! `v_i = ½(−u + √(u² + 2T/(ρA)))`, A = πD²/4; the fully developed slipstream moves at
//! `u + 2v_i`, so the tail sees `q̄_s = ½ρ(u + 2v_i)²` (JSBSim c172p's `qbar-induced-psf`).

use super::atmosphere::SEA_LEVEL_DENSITY_KGPM3;
use super::model::AircraftModel;
use std::f64::consts::TAU;

/// Propeller speed below which the advance ratio is evaluated at this speed (rev/s).
const MIN_PROP_SPEED_RPS: f64 = 1.0;

/// Propeller thrust and the engine and propeller state derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropulsionOutput {
    /// Propeller thrust T = C_T(J) ρ n² D⁴ (N), along body x.
    pub thrust_n: f64,
    /// Time derivative of the propeller speed (rev/s²).
    pub prop_speed_dot_rps2: f64,
    /// Time derivative of engine power (W/s).
    pub engine_power_dot_wps: f64,
    /// Engine torque on the propeller shaft Q_e = P/(2π n_rated) (N·m); the airframe feels
    /// its reaction.
    pub engine_torque_nm: f64,
}

/// Actuator-disc induced velocity at the propeller disc (m/s):
/// `v_i = ½(−u + √(u² + 2T/(ρA)))`, 0 for zero or negative thrust.
pub fn induced_velocity_mps(
    thrust_n: f64,
    density_kgpm3: f64,
    axial_speed_mps: f64,
    disc_area_m2: f64,
) -> f64 {
    if thrust_n <= 0.0 {
        return 0.0;
    }
    let u = axial_speed_mps.max(0.0);
    0.5 * (-u + (u * u + 2.0 * thrust_n / (density_kgpm3 * disc_area_m2)).sqrt())
}

/// Commanded engine power (W) for a throttle setting 0…1 at an air density.
pub fn commanded_power_w(model: &AircraftModel, throttle: f64, density_kgpm3: f64) -> f64 {
    let e = &model.file().engine;
    let sigma = density_kgpm3 / SEA_LEVEL_DENSITY_KGPM3;
    let lapse = (sigma - (1.0 - sigma) / 7.55).max(0.0);
    let torque_fraction = e.idle_torque_fraction + (1.0 - e.idle_torque_fraction) * throttle;
    e.max_power_w * lapse * torque_fraction
}

/// Thrust (N) and the state derivatives of the engine and propeller, for the commanded
/// power [`commanded_power_w`] (computed once per step: it depends only on throttle and
/// air density).
pub fn evaluate(
    model: &AircraftModel,
    commanded_power_w: f64,
    density_kgpm3: f64,
    airspeed_mps: f64,
    prop_speed_rps: f64,
    engine_power_w: f64,
) -> PropulsionOutput {
    let hint = model.tables().thrust_coefficient.locate(advance_ratio(
        model,
        airspeed_mps,
        prop_speed_rps,
    ));
    evaluate_near(
        model,
        commanded_power_w,
        density_kgpm3,
        airspeed_mps,
        prop_speed_rps,
        engine_power_w,
        hint,
    )
}

/// Advance ratio `J = V/(nD)` (n held at 1 rev/s or more, V at 0 or more). As `V·(1/(nD))`:
/// the reciprocal needs only the propeller speed, so it is ready before the airspeed's square
/// root and no division waits on it.
#[inline]
pub(crate) fn advance_ratio(model: &AircraftModel, airspeed_mps: f64, prop_speed_rps: f64) -> f64 {
    let per_nd = 1.0 / (prop_speed_rps.max(MIN_PROP_SPEED_RPS) * model.file().propeller.diameter_m);
    airspeed_mps.max(0.0) * per_nd
}

/// [`evaluate`] with the C_T and C_P tables' segment expected at `hint` (both tables share
/// the breakpoints in the usual case; a wrong hint only costs a lookup).
#[inline(always)]
pub(crate) fn evaluate_near(
    model: &AircraftModel,
    commanded_power_w: f64,
    density_kgpm3: f64,
    airspeed_mps: f64,
    prop_speed_rps: f64,
    engine_power_w: f64,
    hint: usize,
) -> PropulsionOutput {
    let p = &model.file().propeller;
    let tables = model.tables();
    let d = p.diameter_m;
    let n = prop_speed_rps.max(MIN_PROP_SPEED_RPS);
    let j = advance_ratio(model, airspeed_mps, prop_speed_rps);
    let d2 = d * d;
    let d4 = d2 * d2;
    let ct = tables.thrust_coefficient.eval_near(j, hint);
    let cp = tables.power_coefficient.eval_near(j, hint);
    let rho_n2_d4 = density_kgpm3 * n * n * d4;
    let thrust_n = ct * rho_n2_d4;
    let prop_torque_nm = cp * rho_n2_d4 * d * (1.0 / TAU);
    let k = model.derived();
    let engine_torque_nm = engine_power_w * k.torque_per_power_s;
    PropulsionOutput {
        thrust_n,
        prop_speed_dot_rps2: (engine_torque_nm - prop_torque_nm) * k.inv_rotary_inertia,
        engine_power_dot_wps: (commanded_power_w - engine_power_w)
            * k.inv_power_time_constant_per_s,
        engine_torque_nm,
    }
}
