//! Rig geometry in SI units: joint positions, leg and joint-angle limits, neutral height,
//! pilot head position. Loaded and checked by [`super::file`].

use nalgebra::Vector3;

/// A rig in SI units.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The rig's name (from its file).
    pub name: String,
    /// Base joints, base frame (m).
    pub base_joints_m: [Vector3<f64>; 6],
    /// Top joints, cab frame (m).
    pub top_joints_m: [Vector3<f64>; 6],
    /// z of the cab origin at neutral, base frame (negative: above the base).
    pub neutral_z_m: f64,
    /// Shortest and longest leg length (m).
    pub leg_min_m: f64,
    /// Longest leg length (m).
    pub leg_max_m: f64,
    /// Distance from either length limit the limiter keeps (m).
    pub leg_margin_m: f64,
    /// Largest leg speed (m/s), where the rig has one.
    pub leg_max_speed_mps: Option<f64>,
    /// Largest leg acceleration (m/s²), where the rig has one (used by the rig output's
    /// safety layer).
    pub leg_max_accel_mps2: Option<f64>,
    /// Largest angle between a leg and its base joint's axis (rad).
    pub base_joint_max_angle_rad: f64,
    /// Largest angle between a leg and its top joint's axis (rad).
    pub top_joint_max_angle_rad: f64,
    /// Pilot's head, cab frame (m).
    pub pilot_head_m: Vector3<f64>,
}

impl Rig {
    /// Largest distance of a top joint from the platform's centre (m).
    pub fn top_joint_radius_m(&self) -> f64 {
        self.top_joints_m
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max)
    }
}
