//! Simulation and log rates of a flight.

use crate::error::{InputError, Num};

/// Lowest log rate accepted (Hz): one row per 1000 s.
pub const MIN_LOG_HZ: f64 = 1e-3;

/// Rates of a run: the fixed simulation rate and the rate rows are kept at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Simulation (cueing) rate (Hz).
    pub sim_hz: f64,
    /// Log rate (Hz); divides `sim_hz`.
    pub log_hz: f64,
}

impl Rates {
    /// Validate: the simulation rate in 10…100000 Hz, the log rate at least `MIN_LOG_HZ`
    /// and dividing it.
    pub fn new(sim_hz: f64, log_hz: f64) -> Result<Rates, InputError> {
        if !sim_hz.is_finite() || !(10.0..=100_000.0).contains(&sim_hz) {
            return Err(InputError::new(
                "--rate",
                format!("simulation rate {} Hz is outside 10…100000 Hz", Num(sim_hz)),
            ));
        }
        if !log_hz.is_finite() || log_hz < MIN_LOG_HZ || log_hz > sim_hz {
            return Err(InputError::new(
                "--log-rate",
                format!(
                    "log rate {} Hz must be within {MIN_LOG_HZ}…{} Hz (at least one row per \
                     1000 s, at most the simulation rate)",
                    Num(log_hz),
                    Num(sim_hz)
                ),
            ));
        }
        let ratio = sim_hz / log_hz;
        if (ratio - ratio.round()).abs() > 1e-9 {
            return Err(InputError::new(
                "--log-rate",
                format!(
                    "log rate {} Hz must divide the simulation rate {} Hz",
                    Num(log_hz),
                    Num(sim_hz)
                ),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_and_absurd_log_rates_are_refused() {
        for log in [1e-300, 1e-9, 1e-4, 0.0, -1.0, f64::NAN, 2000.0, 300.0] {
            let e = Rates::new(1000.0, log).unwrap_err();
            assert_eq!(e.source_name, "--log-rate");
            assert!(!e.message.contains("00000000000"), "{e}");
        }
        assert!(Rates::new(1000.0, 0.001).is_ok());
        assert!(Rates::new(1000.0, 100.0).is_ok());
        let e = Rates::new(1e300, 100.0).unwrap_err();
        assert!(e.message.contains("1e300"), "{e}");
    }
}
