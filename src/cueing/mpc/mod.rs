//! Model-predictive motion cueing (MPC).
//!
//! Per channel (surge + pitch, sway + roll, heave, yaw) a linear prediction model
//! ([`model`]) of the platform's degrees of freedom as integrators, the gravity-tilt term of
//! the felt specific force and the otolith and canal models, so that the cost is on the
//! *perceived* error; a condensed QP over a receding horizon on a coarse grid ([`qp`]),
//! solved by a dual active-set method ([`solver`]) at the control rate; the run-time algorithm with its
//! state, plan and fallback ([`algorithm`]); the workspace box from the rig's geometry
//! ([`workspace`]); the parameters in physical units ([`params`]). The README's "MPC" section
//! writes the QP out.

pub mod algorithm;
pub mod joint;
pub mod model;
pub mod params;
pub mod qp;
pub mod solver;
pub mod workspace;

pub use algorithm::{Mpc, MpcCounters, MpcError};
pub use params::{MpcParams, WorkspaceShare};
