//! The built-in aircraft: a nonlinear 6-DOF rigid body with aerodynamics from non-dimensional
//! coefficients, the ISA atmosphere, a piston engine with a fixed-pitch propeller, and trim.

pub mod aero;
pub mod atmosphere;
pub mod dynamics;
mod fastmath;
mod lookup;
pub mod model;
pub mod propulsion;
pub mod trim;

pub use dynamics::{Aircraft, AircraftOutputs, AircraftState, Controls, Integrator};
pub use model::AircraftModel;
pub use trim::{Trim, TrimError, trim};
