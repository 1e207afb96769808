//! Scenarios, the headless runner, recorded-motion replay and the recorder.

pub mod recorder;
pub mod replay;
pub mod runner;
pub mod script;

pub use runner::{Lane, Rates, Row, RunResult, Termination, run_motion, run_scenario};
pub use script::Scenario;
