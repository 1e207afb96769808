//! Trim for steady, wings-level, unaccelerated flight: solve for angle of attack, elevator,
//! throttle and propeller speed so that `u̇ = ẇ = q̇ = ṅ = 0` at the requested airspeed and
//! altitude (pitch attitude = α, flight-path angle 0). Newton's method with a
//! finite-difference Jacobian.

use super::atmosphere::{density_kgpm3, geopotential_altitude_m};
use super::dynamics::{Aircraft, AircraftState, Controls};
use super::model::AircraftModel;
use super::propulsion::commanded_power_w;
use nalgebra::{Matrix4, UnitQuaternion, Vector3, Vector4};

/// A trimmed start: the state and the controls that hold it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// The trimmed state (wings level, flight-path angle 0).
    pub state: AircraftState,
    /// The controls that hold it (elevator and throttle; aileron and rudder centred).
    pub controls: Controls,
}

fn state_for(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    x: &Vector4<f64>,
) -> AircraftState {
    let (alpha, throttle, prop_speed) = (x[0], x[2], x[3]);
    let rho = density_kgpm3(geopotential_altitude_m(altitude_m));
    AircraftState {
        position_ned_m: Vector3::new(0.0, 0.0, -altitude_m),
        velocity_body_mps: Vector3::new(
            airspeed_mps * alpha.cos(),
            0.0,
            airspeed_mps * alpha.sin(),
        ),
        attitude: UnitQuaternion::from_euler_angles(0.0, alpha, 0.0),
        rates_body_radps: Vector3::zeros(),
        engine_power_w: commanded_power_w(model, throttle, rho),
        prop_speed_rps: prop_speed,
        alpha_dot_radps: 0.0,
    }
}

fn controls_for(x: &Vector4<f64>) -> Controls {
    Controls {
        throttle: x[2],
        elevator: x[1],
        aileron: 0.0,
        rudder: 0.0,
    }
}

fn residual(
    model: &AircraftModel,
    airspeed_mps: f64,
    altitude_m: f64,
    x: &Vector4<f64>,
) -> Vector4<f64> {
    let aircraft = Aircraft::new(model.clone(), state_for(model, airspeed_mps, altitude_m, x));
    let r = aircraft.trim_residual(&controls_for(x));
    // Scale the propeller equation so every residual is of similar size.
    Vector4::new(r[0], r[1], r[2], r[3] * 0.1)
}

/// Why no steady level flight exists at the requested airspeed and altitude.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// Newton's method met a singular Jacobian.
    #[error("trim Jacobian is singular")]
    SingularJacobian,
    /// Newton's iterate became non-finite.
    #[error("trim diverged")]
    Diverged,
    /// No convergence within the iteration limit.
    #[error("no steady level flight found at {airspeed_mps} m/s and {altitude_m} m")]
    NoSolution {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
    },
    /// The engine cannot hold (or must fall below idle for) this speed.
    #[error(
        "level flight at {airspeed_mps} m/s and {altitude_m} m needs throttle {throttle:.3} (outside 0…1)"
    )]
    Throttle {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
        /// The throttle level flight would need.
        throttle: f64,
    },
    /// The elevator cannot trim this speed.
    #[error("level flight at {airspeed_mps} m/s needs elevator {elevator:.3} (outside −1…1)")]
    Elevator {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// The elevator level flight would need.
        elevator: f64,
    },
    /// Below the stall speed.
    #[error("{airspeed_mps} m/s is below the stall speed at {altitude_m} m")]
    BelowStall {
        /// Requested airspeed (m/s).
        airspeed_mps: f64,
        /// Requested altitude (m).
        altitude_m: f64,
    },
}

/// Trim `model` at `airspeed_mps` and `altitude_m`; errors say why no trim exists.
pub fn trim(model: &AircraftModel, airspeed_mps: f64, altitude_m: f64) -> Result<Trim, TrimError> {
    let rated_rps = model.file().engine.rated_rpm / 60.0;
    let mut x = Vector4::new(0.05, 0.0, 0.5, 0.8 * rated_rps);
    let mut converged = false;
    // Residual evaluation clones the model; trim runs once per run, so this is cheap enough.
    for _ in 0..100 {
        let r = residual(model, airspeed_mps, altitude_m, &x);
        if r.amax() < 1e-11 {
            converged = true;
            break;
        }
        let mut jac = Matrix4::zeros();
        let steps = [1e-7, 1e-7, 1e-7, 1e-5];
        for j in 0..4 {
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
            return Err(TrimError::SingularJacobian);
        };
        // Damped step: never move α by more than 0.05 rad or a control by more than 0.2.
        let limits = [0.05, 0.2, 0.2, 5.0];
        let scale = (0..4)
            .map(|i| (limits[i] / dx[i].abs().max(1e-300)).min(1.0))
            .fold(1.0, f64::min);
        x += dx * scale;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(TrimError::Diverged);
        }
    }
    if !converged {
        return Err(TrimError::NoSolution {
            airspeed_mps,
            altitude_m,
        });
    }
    let (alpha, elevator, throttle, prop) = (x[0], x[1], x[2], x[3]);
    if !(0.0..=1.0).contains(&throttle) {
        return Err(TrimError::Throttle {
            airspeed_mps,
            altitude_m,
            throttle,
        });
    }
    if !(-1.0..=1.0).contains(&elevator) {
        return Err(TrimError::Elevator {
            airspeed_mps,
            elevator,
        });
    }
    if alpha >= model.alpha_stall_rad() || prop <= 0.0 {
        return Err(TrimError::BelowStall {
            airspeed_mps,
            altitude_m,
        });
    }
    Ok(Trim {
        state: state_for(model, airspeed_mps, altitude_m, &x),
        controls: controls_for(&x),
    })
}
