//! Platform files (`platforms/*.toml`): joint positions given directly or built from radii
//! and joint-pair angles, leg limits, joint-angle limits, neutral height, pilot head
//! position; checked value by value, then the neutral pose against the workspace.

use super::geometry::Rig;
use crate::config::Source;
use crate::error::InputError;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The built-in platforms (name, file text).
pub const BUILT_IN: &[(&str, &str)] = &[("default", include_str!("../../platforms/default.toml"))];

/// Joints from radii and pair angles. Leg 2k joins top joint `T_k − s_t/2` to base joint
/// `T_k − 60° + s_b/2`; leg 2k+1 joins `T_k + s_t/2` to `T_k + 60° − s_b/2`, with top pair
/// centres `T_k = T_0 + k·120°` (azimuth from +x toward +y).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadialGeometry {
    pub base_radius_m: f64,
    pub top_radius_m: f64,
    pub base_pair_separation_rad: f64,
    pub top_pair_separation_rad: f64,
    pub top_first_pair_azimuth_deg: f64,
}

/// Joints listed directly: leg i joins `top_joints_m[i]` (cab frame) to `base_joints_m[i]`
/// (base frame).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointList {
    pub base_joints_m: [[f64; 3]; 6],
    pub top_joints_m: [[f64; 3]; 6],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub leg_min_m: f64,
    pub leg_max_m: f64,
    #[serde(default)]
    pub leg_margin_m: f64,
    pub leg_max_speed_mps: Option<f64>,
    pub base_joint_max_angle_deg: f64,
    pub top_joint_max_angle_deg: f64,
    pub neutral_height_m: f64,
    pub pilot_head_m: [f64; 3],
    pub radial: Option<RadialGeometry>,
    pub joints: Option<JointList>,
}

fn on_circle(radius: f64, azimuth_rad: f64) -> Vector3<f64> {
    Vector3::new(radius * azimuth_rad.cos(), radius * azimuth_rad.sin(), 0.0)
}

impl RadialGeometry {
    pub fn joints(&self) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
        let sixty = 60f64.to_radians();
        let mut base = [Vector3::zeros(); 6];
        let mut top = [Vector3::zeros(); 6];
        for k in 0..3 {
            let centre = (self.top_first_pair_azimuth_deg + 120.0 * k as f64).to_radians();
            let (st, sb) = (
                self.top_pair_separation_rad / 2.0,
                self.base_pair_separation_rad / 2.0,
            );
            top[2 * k] = on_circle(self.top_radius_m, centre - st);
            top[2 * k + 1] = on_circle(self.top_radius_m, centre + st);
            base[2 * k] = on_circle(self.base_radius_m, centre - sixty + sb);
            base[2 * k + 1] = on_circle(self.base_radius_m, centre + sixty - sb);
        }
        (base, top)
    }
}

impl Rig {
    /// Load a built-in platform by name, or a file by path.
    pub fn load(name_or_path: &str) -> Result<Self, InputError> {
        let (name, text) = crate::config::read_named(BUILT_IN, name_or_path, "platform")?;
        Self::from_toml(&Source::new(name, &text))
    }

    pub fn from_toml(source: &Source) -> Result<Self, InputError> {
        let file: PlatformFile = source.parse()?;
        let c = source.checker();
        c.positive("leg_min_m", file.leg_min_m)?;
        c.positive("leg_max_m", file.leg_max_m)?;
        if file.leg_max_m <= file.leg_min_m {
            return Err(c.error("leg_max_m", "leg_max_m must be greater than leg_min_m"));
        }
        c.range(
            "leg_margin_m",
            file.leg_margin_m,
            0.0,
            (file.leg_max_m - file.leg_min_m) / 4.0,
        )?;
        if let Some(v) = file.leg_max_speed_mps {
            c.positive("leg_max_speed_mps", v)?;
        }
        c.range(
            "base_joint_max_angle_deg",
            file.base_joint_max_angle_deg,
            0.0,
            90.0,
        )?;
        c.range(
            "top_joint_max_angle_deg",
            file.top_joint_max_angle_deg,
            0.0,
            90.0,
        )?;
        c.positive("neutral_height_m", file.neutral_height_m)?;
        for v in file.pilot_head_m {
            c.range("pilot_head_m", v, -5.0, 5.0)?;
        }
        let (base, top) = match (&file.radial, &file.joints) {
            (Some(r), None) => {
                c.positive("radial.base_radius_m", r.base_radius_m)?;
                c.positive("radial.top_radius_m", r.top_radius_m)?;
                c.range(
                    "radial.base_pair_separation_rad",
                    r.base_pair_separation_rad,
                    0.0,
                    2.0,
                )?;
                c.range(
                    "radial.top_pair_separation_rad",
                    r.top_pair_separation_rad,
                    0.0,
                    2.0,
                )?;
                c.range(
                    "radial.top_first_pair_azimuth_deg",
                    r.top_first_pair_azimuth_deg,
                    -360.0,
                    360.0,
                )?;
                r.joints()
            }
            (None, Some(j)) => {
                for (name, list) in [
                    ("joints.base_joints_m", &j.base_joints_m),
                    ("joints.top_joints_m", &j.top_joints_m),
                ] {
                    for p in list {
                        c.all_finite(name, p)?;
                    }
                }
                (
                    j.base_joints_m.map(Vector3::from),
                    j.top_joints_m.map(Vector3::from),
                )
            }
            _ => {
                return Err(InputError::new(
                    &source.name,
                    "give the joints either as a [radial] table or as a [joints] table (exactly one)",
                ));
            }
        };
        let rig = Rig {
            name: file.name.clone(),
            base_joints_m: base,
            top_joints_m: top,
            neutral_z_m: -file.neutral_height_m,
            leg_min_m: file.leg_min_m,
            leg_max_m: file.leg_max_m,
            leg_margin_m: file.leg_margin_m,
            leg_max_speed_mps: file.leg_max_speed_mps,
            base_joint_max_angle_rad: file.base_joint_max_angle_deg.to_radians(),
            top_joint_max_angle_rad: file.top_joint_max_angle_deg.to_radians(),
            pilot_head_m: Vector3::from(file.pilot_head_m),
        };
        if let Err(why) = super::limits::check(&rig, &crate::frames::Pose::NEUTRAL) {
            return Err(InputError::new(
                &source.name,
                format!("the neutral pose is outside the workspace: {why}"),
            ));
        }
        Ok(rig)
    }
}
