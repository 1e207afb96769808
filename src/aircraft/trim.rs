//! Trim for steady, wings-level, unaccelerated flight: solve for angle of attack, elevator,
//! throttle, propeller speed, sideslip, aileron and rudder so that
//! `u̇ = v̇ = ẇ = ṗ = q̇ = ṙ = ṅ = 0` at the requested airspeed and altitude (roll 0, pitch
//! attitude = α, flight-path angle 0): aileron and rudder hold the propeller's torque
//! reaction (and, with the thrust-line and slipstream terms, whatever else is asymmetric),
//! a small sideslip balances the rudder's side force. Newton's method with a
//! finite-difference Jacobian.

use super::atmosphere::{density_kgpm3, geopotential_altitude_m};
use super::dynamics::{Aircraft, AircraftState, Controls};
use super::model::AircraftModel;
use super::propulsion::commanded_power_w;
use crate::error::{Approx, InputError, Num};
use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};

/// Trim unknowns: α (rad), elevator, throttle, propeller speed (rev/s), β (rad), aileron,
/// rudder (normalised commands).
type Unknowns = SVector<f64, 7>;

/// A trimmed start: the state and the controls that hold it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// The trimmed state (wings level, flight-path angle 0).
    pub state: AircraftState,
    /// The controls that hold it (elevator, throttle, and the aileron and rudder against the
    /// propeller torque).
    pub controls: Controls,
}

fn state_for(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    x: &Unknowns,
) -> AircraftState {
    let (alpha, throttle, prop_speed, beta) = (x[0], x[2], x[3], x[4]);
    let rho = density_kgpm3(geopotential_altitude_m(altitude_m));
    AircraftState {
        position_ned_m: Vector3::new(0.0, 0.0, -altitude_m),
        velocity_body_mps: Vector3::new(
            airspeed_mps * alpha.cos() * beta.cos(),
            airspeed_mps * beta.sin(),
            airspeed_mps * alpha.sin() * beta.cos(),
        ),
        attitude: UnitQuaternion::from_euler_angles(0.0, alpha, 0.0),
        rates_body_radps: Vector3::zeros(),
        engine_power_w: commanded_power_w(model, throttle, rho),
        prop_speed_rps: prop_speed,
        alpha_dot_radps: 0.0,
    }
}

fn controls_for(x: &Unknowns) -> Controls {
    Controls {
        throttle: x[2],
        elevator: x[1],
        aileron: x[5],
        rudder: x[6],
    }
}

fn residual(model: &AircraftModel, airspeed_mps: f64, altitude_m: f64, x: &Unknowns) -> Unknowns {
    let aircraft = Aircraft::new(model.clone(), state_for(model, airspeed_mps, altitude_m, x));
    let r = aircraft.trim_residual(&controls_for(x));
    // Scale the propeller equation so every residual is of similar size.
    Unknowns::from([r[0], r[1], r[2], r[3], r[4], r[5], r[6] * 0.1])
}

/// Why no steady level flight exists at the requested airspeed and altitude. Each says the
/// physical cause; [`TrimError::blame`] turns it into bad input naming the scenario (or
/// argument) or, when the aircraft is at fault, the aircraft file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// Below the stall speed.
    #[error(
        "{} m/s is below the stall speed at {} m (about {} m/s for this aircraft: lift \
         cannot carry its weight)",
        Num(*airspeed_mps), Num(*altitude_m), Approx(*stall_mps)
    )]
    BelowStall {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
        /// Stall speed at that altitude, 1 g, power off (m/s).
        stall_mps: f64,
    },
    /// Above the maximum level speed at that altitude: the engine cannot hold it.
    #[error(
        "{} m/s is above the maximum level speed at {} m: the engine cannot hold it{}{}",
        Num(*airspeed_mps), Num(*altitude_m),
        throttle.map(|t| format!(" (it would need throttle {:.2} of 1)", t)).unwrap_or_default(),
        max_mps.map(|v| format!("; the maximum level speed there is about {} m/s", Approx(v)))
            .unwrap_or_default()
    )]
    AboveMaxSpeed {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
        /// The throttle level flight would need, where the solver found one.
        throttle: Option<f64>,
        /// The highest level speed at that altitude, where found (m/s).
        max_mps: Option<f64>,
    },
    /// Level flight would need less than idle power (a descent is needed to fly this slowly
    /// with this engine).
    #[error(
        "level flight at {} m/s and {} m needs less power than idle (throttle {:.2}): fly \
         faster, or lower the aircraft's engine.idle_torque_fraction",
        Num(*airspeed_mps), Num(*altitude_m), throttle
    )]
    BelowIdle {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
        /// The throttle level flight would need (< 0).
        throttle: f64,
    },
    /// The elevator is at its limit: trimming this speed needs more travel than the
    /// aircraft file's `[controls]` gives.
    #[error(
        "level flight at {} m/s needs {:.2}× the elevator's full travel {} (the elevator is \
         at its limit: the aircraft's [controls] {} = {} deg)",
        Num(*airspeed_mps), elevator.abs(), if *elevator > 0.0 { "down" } else { "up" },
        field, Num(*limit_deg)
    )]
    ControlLimit {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// The elevator command level flight would need (outside −1…1).
        elevator: f64,
        /// The aircraft file's field that limits it (`elevator_max_down_deg`).
        field: &'static str,
        /// Its value (deg).
        limit_deg: f64,
    },
    /// Above the stall speed by the lift table, yet slower than the slowest steady level
    /// flight the full model finds (thrust, elevator lift and drag near the stall).
    #[error(
        "{} m/s is below the slowest steady level flight at {} m (about {} m/s; the 1 g stall \
         speed from the lift table is about {} m/s)",
        Num(*airspeed_mps), Num(*altitude_m), Approx(*min_mps), Approx(*stall_mps)
    )]
    BelowMinimumSpeed {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
        /// The slowest level flight found (m/s).
        min_mps: f64,
        /// Stall speed at that altitude, 1 g, power off (m/s).
        stall_mps: f64,
    },
    /// Above the aircraft's ceiling: no level flight at this altitude, though there is lower.
    #[error(
        "no steady level flight exists at {} m: that is above the aircraft's ceiling (it flies \
         level at {} m); lower trim.altitude_m",
        Num(*altitude_m), Num(*flies_at_m)
    )]
    AboveCeiling {
        /// Requested altitude (m).
        altitude_m: f64,
        /// An altitude where it does fly level (m).
        flies_at_m: f64,
    },
    /// No steady level flight at any airspeed: the aircraft's coefficients cannot balance.
    #[error(
        "no steady level flight exists at any airspeed between {} and {} m/s at {} m: the \
         aircraft's pitching moment, lift or thrust data cannot balance (check [aero] \
         pitch_zero_lift, pitch_alpha_per_rad, pitch_elevator_per_rad, the lift table and \
         [propeller])",
        Num(*from_mps), Num(*to_mps), Num(*altitude_m)
    )]
    NoTrim {
        /// Lowest airspeed tried (m/s).
        from_mps: f64,
        /// Highest airspeed tried (m/s).
        to_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
    },
}

impl TrimError {
    /// True when the aircraft file is at fault (no trim at any speed), not the requested
    /// airspeed.
    pub fn blames_aircraft(&self) -> bool {
        matches!(self, TrimError::NoTrim { .. })
    }

    /// As bad input: at `place` (the scenario file or an argument), its `line` and `field`
    /// (`trim.airspeed_mps`), or — when the aircraft is at fault — the aircraft file at the
    /// line of the field that decides it.
    pub fn blame(
        &self,
        model: &AircraftModel,
        place: &str,
        line: Option<usize>,
        field: &str,
    ) -> InputError {
        if self.blames_aircraft() {
            return InputError::new(model.source_name(), self.to_string())
                .at_line(model.line_of("aero.pitch_zero_lift"))
                .field("aero");
        }
        let mut message = self.to_string();
        if let TrimError::ControlLimit { field: limit, .. } = self {
            let path = format!("controls.{limit}");
            message += &format!(
                "; {}{}: field `{path}`",
                model.source_name(),
                model
                    .line_of(&path)
                    .map(|l| format!(":{l}"))
                    .unwrap_or_default()
            );
        }
        InputError::new(place, message).at_line(line).field(field)
    }
}

/// Why Newton's method gave up.
enum Fail {
    Singular,
    Diverged,
    NoConvergence,
}

/// Newton's method for `(α, elevator, throttle, propeller speed, β, aileron, rudder)`,
/// unconstrained.
fn solve(model: &AircraftModel, airspeed_mps: f64, altitude_m: f64) -> Result<Unknowns, Fail> {
    let rated_rps = model.file().engine.rated_rpm / 60.0;
    let mut x = Unknowns::from([0.05, 0.0, 0.5, 0.8 * rated_rps, 0.0, 0.0, 0.0]);
    // Residual evaluation clones the model; trim runs once per run, so this is cheap enough.
    for _ in 0..100 {
        let r = residual(model, airspeed_mps, altitude_m, &x);
        if !r.iter().all(|v| v.is_finite()) {
            return Err(Fail::Diverged);
        }
        if r.amax() < 1e-11 {
            return Ok(x);
        }
        let mut jac = SMatrix::<f64, 7, 7>::zeros();
        let steps = [1e-7, 1e-7, 1e-7, 1e-5, 1e-7, 1e-7, 1e-7];
        for j in 0..7 {
            let mut xp = x;
            let mut xm = x;
            xp[j] += steps[j];
            xm[j] -= steps[j];
            let col = (residual(model, airspeed_mps, altitude_m, &xp)
                - residual(model, airspeed_mps, altitude_m, &xm))
                / (2.0 * steps[j]);
            jac.set_column(j, &col);
        }
        let Some(dx) = jac.lu().solve(&(-r)) else {
            return Err(Fail::Singular);
        };
        // Damped step: never move α by more than 0.05 rad or a control by more than 0.2.
        let limits = [0.05, 0.2, 0.2, 5.0, 0.05, 0.2, 0.2];
        let scale = (0..7)
            .map(|i| (limits[i] / dx[i].abs().max(1e-300)).min(1.0))
            .fold(1.0, f64::min);
        x += dx * scale;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Fail::Diverged);
        }
    }
    Err(Fail::NoConvergence)
}

/// Stall speed at `altitude_m`, 1 g, power off: `√(2 m g / (ρ S CL_max))` (m/s).
pub fn stall_speed_mps(model: &AircraftModel, altitude_m: f64) -> f64 {
    let rho = density_kgpm3(geopotential_altitude_m(altitude_m));
    let f = model.file();
    let cl_max = f.aero.lift_alpha_table.max_y().max(1e-3);
    (2.0 * model.mass_kg() * G0_MPS2 / (rho * f.geometry.wing_area_m2 * cl_max)).sqrt()
}

const G0_MPS2: f64 = 9.80665;

/// A trim solution checked against the physical limits.
fn check(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    x: &Unknowns,
    stall_mps: f64,
) -> Result<(), TrimError> {
    let (alpha, elevator, throttle, prop) = (x[0], x[1], x[2], x[3]);
    if alpha >= model.alpha_stall_rad() || prop <= 0.0 {
        return Err(TrimError::BelowStall {
            airspeed_mps,
            altitude_m,
            stall_mps,
        });
    }
    if throttle > 1.0 {
        return Err(TrimError::AboveMaxSpeed {
            airspeed_mps,
            altitude_m,
            throttle: Some(throttle),
            max_mps: None,
        });
    }
    if throttle < 0.0 {
        return Err(TrimError::BelowIdle {
            airspeed_mps,
            altitude_m,
            throttle,
        });
    }
    if !(-1.0..=1.0).contains(&elevator) {
        return Err(control_limit(model, airspeed_mps, elevator));
    }
    Ok(())
}

fn control_limit(model: &AircraftModel, airspeed_mps: f64, elevator: f64) -> TrimError {
    let k = &model.file().controls;
    let (field, limit_deg) = if elevator > 0.0 {
        ("elevator_max_down_deg", k.elevator_max_down_deg)
    } else {
        ("elevator_max_up_deg", k.elevator_max_up_deg)
    };
    TrimError::ControlLimit {
        airspeed_mps,
        elevator,
        field,
        limit_deg,
    }
}

/// The elevator command level flight at `airspeed_mps` needs by the pitching-moment balance
/// alone (α from the lift table for 1 g, no thrust, elevator-lift or rate terms):
/// `δe = −(Cm₀ + Cm_α α)/Cm_δe`, over the travel that way. `None` where the lift table
/// cannot carry the weight or the elevator has no pitch effect.
fn elevator_estimate(model: &AircraftModel, airspeed_mps: f64, altitude_m: f64) -> Option<f64> {
    let f = model.file();
    let rho = density_kgpm3(geopotential_altitude_m(altitude_m));
    let q = 0.5 * rho * airspeed_mps * airspeed_mps;
    let cl_needed = model.mass_kg() * G0_MPS2 / (q * f.geometry.wing_area_m2);
    let stall = model.alpha_stall_rad();
    let steps = 2000;
    let alpha = (0..=steps)
        .map(|i| -0.5 + (stall + 0.5) * i as f64 / steps as f64)
        .find(|&a| f.aero.lift_alpha_table.eval(a) >= cl_needed)?;
    let a = &f.aero;
    if a.pitch_elevator_per_rad.abs() < 1e-9 {
        return None;
    }
    let deflection_rad =
        -(a.pitch_zero_lift + a.pitch_alpha_per_rad * alpha) / a.pitch_elevator_per_rad;
    let limits = model.control_limits_rad();
    let travel = if deflection_rad >= 0.0 {
        limits.elevator_down_rad
    } else {
        limits.elevator_up_rad
    };
    Some(if travel > 0.0 {
        deflection_rad / travel
    } else if deflection_rad == 0.0 {
        0.0
    } else {
        deflection_rad.signum() * f64::INFINITY
    })
}

/// Whether level flight at `v` exists within every limit.
fn feasible(model: &AircraftModel, v: f64, altitude_m: f64, stall_mps: f64) -> bool {
    solve(model, v, altitude_m).is_ok_and(|x| check(model, v, altitude_m, &x, stall_mps).is_ok())
}

/// Trim `model` at `airspeed_mps` and `altitude_m`; errors say the physical cause.
pub fn trim(model: &AircraftModel, airspeed_mps: f64, altitude_m: f64) -> Result<Trim, TrimError> {
    let stall_mps = stall_speed_mps(model, altitude_m);
    if airspeed_mps < stall_mps {
        return Err(TrimError::BelowStall {
            airspeed_mps,
            altitude_m,
            stall_mps,
        });
    }
    let failure = match solve(model, airspeed_mps, altitude_m) {
        Ok(x) => match check(model, airspeed_mps, altitude_m, &x, stall_mps) {
            Ok(()) => {
                return Ok(Trim {
                    state: state_for(model, airspeed_mps, altitude_m, &x),
                    controls: controls_for(&x),
                });
            }
            Err(e) => Some(e),
        },
        Err(Fail::Singular | Fail::Diverged | Fail::NoConvergence) => None,
    };
    Err(diagnose(
        model,
        airspeed_mps,
        altitude_m,
        stall_mps,
        failure,
    ))
}

/// The real cause of a failed trim: compare with a slow speed that should trim (1.3 × the
/// stall speed); if it does, the requested speed is beyond the maximum level speed (found by
/// bisection) unless the solver already named another limit; if it does not, the aircraft
/// cannot trim at all.
fn diagnose(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    stall_mps: f64,
    failure: Option<TrimError>,
) -> TrimError {
    if let Some(e @ (TrimError::BelowIdle { .. } | TrimError::ControlLimit { .. })) = failure {
        return e;
    }
    if let Some(e @ TrimError::BelowStall { .. }) = failure {
        return e;
    }
    if let Some(elevator) = elevator_estimate(model, airspeed_mps, altitude_m)
        && elevator.abs() > 1.0
    {
        return control_limit(model, airspeed_mps, elevator);
    }
    // A reference speed that trims at this altitude, well above the stall.
    let reference = [1.3, 1.6, 2.0, 2.5]
        .map(|k| k * stall_mps)
        .into_iter()
        .find(|&v| feasible(model, v, altitude_m, stall_mps));
    let Some(reference) = reference else {
        // None: above the ceiling if the aircraft flies lower down, else the aircraft.
        let low_m = 1000.0f64.min(altitude_m);
        let low_stall = stall_speed_mps(model, low_m);
        if low_m < altitude_m
            && [1.3, 1.6, 2.0]
                .into_iter()
                .any(|k| feasible(model, k * low_stall, low_m, low_stall))
        {
            return TrimError::AboveCeiling {
                altitude_m,
                flies_at_m: low_m,
            };
        }
        return failure.unwrap_or(TrimError::NoTrim {
            from_mps: 1.3 * stall_mps,
            to_mps: 2.5 * stall_mps,
            altitude_m,
        });
    };
    if airspeed_mps < reference {
        // Slower than a speed that trims: find the slowest that does.
        let (mut lo, mut hi) = (airspeed_mps, reference);
        for _ in 0..30 {
            if hi - lo < 0.05 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if feasible(model, mid, altitude_m, stall_mps) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        return TrimError::BelowMinimumSpeed {
            airspeed_mps,
            altitude_m,
            min_mps: (hi * 10.0).ceil() / 10.0,
            stall_mps,
        };
    }
    above_max(
        model,
        airspeed_mps,
        altitude_m,
        stall_mps,
        reference,
        failure,
    )
}

/// The speed is above the highest feasible level speed: find it by bisection from `lo`.
fn above_max(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    stall_mps: f64,
    lo: f64,
    failure: Option<TrimError>,
) -> TrimError {
    let (mut lo, mut hi) = (lo, airspeed_mps);
    for _ in 0..30 {
        if hi - lo < 0.05 {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if feasible(model, mid, altitude_m, stall_mps) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let throttle = match failure {
        Some(TrimError::AboveMaxSpeed { throttle, .. }) => throttle,
        _ => None,
    };
    TrimError::AboveMaxSpeed {
        airspeed_mps,
        altitude_m,
        throttle,
        max_mps: Some((lo * 10.0).floor() / 10.0),
    }
}
