//! The Stewart platform: geometry, inverse and forward kinematics, workspace limits, and
//! the motion the pilot feels on it.

pub mod felt;
pub mod file;
pub mod geometry;
pub mod kinematics;
pub mod limits;
pub mod neutral_reach;
pub mod planner;

pub use felt::{FeltMotion, FeltMotionTracker};
pub use geometry::Rig;
pub use limits::{Limited, WorkspaceLimiter};
pub use planner::WorkspacePlanner;
