//! Simulation and log rates of a flight.

use crate::error::InputError;

/// Rates of a run: the fixed simulation rate and the rate rows are kept at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Simulation (cueing) rate (Hz).
    pub sim_hz: f64,
    /// Log rate (Hz); divides `sim_hz`.
    pub log_hz: f64,
}

impl Rates {
    /// Validate: the simulation rate in 10…100000 Hz, the log rate divides it.
    pub fn new(sim_hz: f64, log_hz: f64) -> Result<Rates, InputError> {
        if !sim_hz.is_finite() || !(10.0..=100_000.0).contains(&sim_hz) {
            return Err(InputError::new(
                "--rate",
                format!("simulation rate {sim_hz} Hz is outside 10…100000 Hz"),
            ));
        }
        if !log_hz.is_finite() || log_hz <= 0.0 || log_hz > sim_hz {
            return Err(InputError::new(
                "--log-rate",
                format!("log rate {log_hz} Hz must be above 0 and at most the simulation rate"),
            ));
        }
        let ratio = sim_hz / log_hz;
        if (ratio - ratio.round()).abs() > 1e-9 {
            return Err(InputError::new(
                "--log-rate",
                format!("log rate {log_hz} Hz must divide the simulation rate {sim_hz} Hz"),
            ));
        }
        Ok(Rates { sim_hz, log_hz })
    }

    /// Simulation steps per logged row.
    pub fn decimation(&self) -> usize {
        (self.sim_hz / self.log_hz).round() as usize
    }

    /// Simulation step (s).
    pub fn dt_s(&self) -> f64 {
        1.0 / self.sim_hz
    }
}
