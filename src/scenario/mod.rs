//! Scenario files, recorded-motion files and the recorder of a flight's outputs.

pub mod lane_csv;
pub mod recorder;
pub mod replay;
pub mod script;

pub use script::Scenario;
