//! `washout`: a flight-motion workbench. A 6-DOF aircraft model produces the specific force
//! and body rates a pilot feels; switchable washout (motion-cueing) algorithms turn them into
//! a platform pose; Stewart-platform kinematics gives six actuator lengths.
//!
//! The numeric core (`aircraft`, `cueing`, `platform`, `scenario`) is pure: the time step is
//! data, nothing reads a clock or does I/O except the recorder's writers, and the same input
//! gives bit-identical output.

pub mod aircraft;
pub mod app;
pub mod bench;
pub mod config;
pub mod cueing;
pub mod error;
pub mod evaluate;
pub mod frames;
pub mod platform;
pub mod render;
pub mod scenario;
pub mod table;
pub mod tune;
