//! `washout`: a flight-motion workbench. A 6-DOF aircraft model (or recorded motion) produces
//! the specific force and body rates a pilot feels; switchable washout (motion-cueing)
//! algorithms turn them into a platform pose; Stewart-platform kinematics gives six actuator
//! lengths.
//!
//! The numeric core (`aircraft`, `cueing`, `platform`, `pipeline`, `evaluate`) is pure: the
//! time step is data, nothing reads a clock or does I/O, and the same input gives
//! bit-identical output. [`pipeline::Flight`] is the one step loop every command drives.
//! The window, the renderer and the joystick (`app`, `render`) are behind the default `gui`
//! feature.

#![warn(missing_docs)]

pub mod aircraft;
#[cfg(feature = "gui")]
pub mod app;
pub mod bench;
pub mod config;
pub mod cueing;
pub mod error;
pub mod evaluate;
pub mod frames;
pub mod outdir;
pub mod pipeline;
pub mod platform;
#[cfg(feature = "gui")]
pub mod render;
pub mod rig;
pub mod scenario;
pub mod sources;
pub mod table;
pub mod tune;
