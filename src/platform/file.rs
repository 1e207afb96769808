//! Platform files (`platforms/*.toml`): joint positions given directly or built from radii
//! and joint-pair angles, leg limits, joint-angle limits, neutral height, pilot head
//! position; checked value by value, then the neutral pose against the workspace.

use super::geometry::Rig;
use crate::config::Source;
use crate::error::{Approx, InputError, Num};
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
    /// Radius of the base-joint circle (m).
    pub base_radius_m: f64,
    /// Radius of the top-joint circle (m).
    pub top_radius_m: f64,
    /// Angle s_b between the two base joints of a pair (rad).
    pub base_pair_separation_rad: f64,
    /// Angle s_t between the two top joints of a pair (rad).
    pub top_pair_separation_rad: f64,
    /// Azimuth T_0 of the first top pair's centre (degrees).
    pub top_first_pair_azimuth_deg: f64,
}

/// Joints listed directly: leg i joins `top_joints_m[i]` (cab frame) to `base_joints_m[i]`
/// (base frame).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointList {
    /// Base joints, base frame (m): exactly six `[x, y, z]`.
    #[serde(deserialize_with = "crate::config::exact_rows")]
    pub base_joints_m: [[f64; 3]; 6],
    /// Top joints, cab frame (m): exactly six `[x, y, z]`.
    #[serde(deserialize_with = "crate::config::exact_rows")]
    pub top_joints_m: [[f64; 3]; 6],
}

/// One platform file (`platforms/*.toml`) as written, before conversion to a [`Rig`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformFile {
    /// The platform's name.
    pub name: String,
    /// Free text about the platform (optional).
    #[serde(default)]
    pub description: String,
    /// Shortest leg length (m).
    pub leg_min_m: f64,
    /// Longest leg length (m).
    pub leg_max_m: f64,
    /// Distance from either length limit the limiter keeps (m); 0 if omitted.
    #[serde(default)]
    pub leg_margin_m: f64,
    /// Largest leg speed (m/s); none if omitted.
    pub leg_max_speed_mps: Option<f64>,
    /// Largest leg acceleration (m/s²); none if omitted.
    #[serde(default)]
    pub leg_max_accel_mps2: Option<f64>,
    /// Largest base-joint angle, leg from vertical (degrees).
    pub base_joint_max_angle_deg: f64,
    /// Largest top-joint angle, leg's deviation from perpendicular to the joint's radial
    /// direction (degrees).
    pub top_joint_max_angle_deg: f64,
    /// Height of the cab origin above the base at neutral (m).
    pub neutral_height_m: f64,
    /// Pilot's head, cab frame (m): exactly `[x, y, z]`.
    #[serde(deserialize_with = "crate::config::exact_array")]
    pub pilot_head_m: [f64; 3],
    /// Joints from radii and pair angles; exactly one of `radial` and `joints`.
    pub radial: Option<RadialGeometry>,
    /// Joints listed directly; exactly one of `radial` and `joints`.
    pub joints: Option<JointList>,
}

/// The neutral pose outside the workspace, blamed on the field that decides it: the joint
/// layout for a joint angle, the stroke and neutral height for a leg length.
fn neutral_error(
    c: &crate::config::Checker,
    file: &PlatformFile,
    why: super::limits::Violation,
) -> InputError {
    use super::limits::Violation;
    let layout = if file.radial.is_some() {
        "radial"
    } else {
        "joints"
    };
    let (field, hint) = match why {
        Violation::LegLength(_, len) if len < file.leg_min_m + file.leg_margin_m => (
            "neutral_height_m".to_string(),
            format!(
                "at neutral a leg is {} m, shorter than leg_min_m + leg_margin_m = {} m: raise \
                 neutral_height_m or change the joints",
                Approx(len),
                Num(file.leg_min_m + file.leg_margin_m)
            ),
        ),
        Violation::LegLength(_, len) => (
            "neutral_height_m".to_string(),
            format!(
                "at neutral a leg is {} m, longer than leg_max_m − leg_margin_m = {} m: lower \
                 neutral_height_m or change the joints",
                Approx(len),
                Num(file.leg_max_m - file.leg_margin_m)
            ),
        ),
        Violation::BaseJoint(..) => (
            "base_joint_max_angle_deg".to_string(),
            format!("at neutral the {why} exceeds base_joint_max_angle_deg (check [{layout}])"),
        ),
        Violation::TopJoint(..) => (
            "top_joint_max_angle_deg".to_string(),
            format!("at neutral the {why} exceeds top_joint_max_angle_deg (check [{layout}])"),
        ),
        Violation::NotFinite => (layout.to_string(), why.to_string()),
    };
    c.error(
        &field,
        format!("the neutral pose is outside the workspace: {hint}"),
    )
}

/// Shares of the usable stroke `[leg_min + margin, leg_max − margin]` within which every leg
/// must be at neutral: a neutral nearer a stroke end leaves the cueing almost no room on
/// that side (with neutral at 13 % of the stroke the MPC's leg constraints exclude neutral
/// and `classical` felt 40 m/s² spikes in `pull-up`; at 1.5 % the rig never moved).
pub const NEUTRAL_STROKE_SHARE: (f64, f64) = (0.15, 0.85);

/// Neutral must leave the cueing room: each leg within [`NEUTRAL_STROKE_SHARE`] of its usable
/// stroke, and the limiter's smooth usage there below its knee (beyond it every command,
/// however small, is scaled toward neutral).
fn neutral_room(
    c: &crate::config::Checker,
    rig: &Rig,
    lengths_m: &[f64; 6],
) -> Result<(), InputError> {
    let low = rig.leg_min_m + rig.leg_margin_m;
    let usable = rig.leg_max_m - rig.leg_margin_m - low;
    let (lo, hi) = NEUTRAL_STROKE_SHARE;
    for (i, &len) in lengths_m.iter().enumerate() {
        let share = (len - low) / usable;
        if !(lo..=hi).contains(&share) {
            return Err(c.error(
                "neutral_height_m",
                format!(
                    "at neutral leg {} is {} m, at {:.0} % of its usable stroke {}…{} m: \
                     washout needs neutral within {:.0}–{:.0} % of the stroke to cue both ways \
                     (set neutral_height_m so that the legs are near mid-stroke, {} m long, \
                     or check leg_min_m and leg_max_m)",
                    i + 1,
                    Approx(len),
                    100.0 * share,
                    Num(low),
                    Num(low + usable),
                    100.0 * lo,
                    100.0 * hi,
                    Approx(0.5 * (rig.leg_min_m + rig.leg_max_m)),
                ),
            ));
        }
    }
    let usage = super::limits::usage(rig, &crate::frames::Pose::NEUTRAL);
    if usage >= super::limits::KNEE {
        return Err(c.error(
            "neutral_height_m",
            format!(
                "the neutral pose uses {} of the workspace (the joint angles and legs there), \
                 beyond the limiter's knee {}: every command would be scaled toward neutral \
                 (check the joint angle limits and neutral_height_m)",
                Approx(usage),
                Num(super::limits::KNEE)
            ),
        ));
    }
    Ok(())
}

/// Largest condition number of the legs' Jacobian at neutral: beyond it the six legs do not
/// determine the pose (joints coincident or on one line, legs parallel), so a pose reported
/// from their lengths would mean nothing. The default rig's is 2.5.
pub const MAX_NEUTRAL_CONDITION: f64 = 1e6;

/// The legs' Jacobian at neutral, `∂L/∂(t, ω)` with rows `(uᵢ, pᵢ × uᵢ)` (`uᵢ` the unit leg,
/// `pᵢ` the top joint, base axes), must be well conditioned.
fn neutral_not_singular(
    c: &crate::config::Checker,
    file: &PlatformFile,
    rig: &Rig,
) -> Result<(), InputError> {
    let legs = super::kinematics::leg_vectors(rig, &crate::frames::Pose::NEUTRAL);
    let rows: Vec<nalgebra::RowSVector<f64, 6>> = (0..6)
        .map(|i| {
            let u = legs[i] / legs[i].norm();
            let m = rig.top_joints_m[i].cross(&u);
            nalgebra::RowSVector::<f64, 6>::from_row_slice(&[u.x, u.y, u.z, m.x, m.y, m.z])
        })
        .collect();
    let sv = nalgebra::SMatrix::<f64, 6, 6>::from_rows(&rows).singular_values();
    let (largest, smallest) = (sv.max(), sv.min());
    let condition = largest / smallest;
    if condition.is_finite() && condition <= MAX_NEUTRAL_CONDITION {
        return Ok(());
    }
    let layout = if file.radial.is_some() {
        "radial"
    } else {
        "joints"
    };
    Err(c.error(
        layout,
        format!(
            "at neutral the six legs do not determine the platform's pose (their Jacobian's \
             condition number is {}, above {}): joints coincide, lie on one line, or the legs \
             are parallel; check [{layout}]",
            if condition.is_finite() {
                format!("{condition:.3e}")
            } else {
                "infinite".to_string()
            },
            Num(MAX_NEUTRAL_CONDITION)
        ),
    ))
}

fn on_circle(radius: f64, azimuth_rad: f64) -> Vector3<f64> {
    Vector3::new(radius * azimuth_rad.cos(), radius * azimuth_rad.sin(), 0.0)
}

impl RadialGeometry {
    /// (base joints in the base frame, top joints in the cab frame) (m).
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

    /// Parse and check a platform file's text, including that the neutral pose is inside
    /// the workspace.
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
        if let Some(v) = file.leg_max_accel_mps2 {
            c.positive("leg_max_accel_mps2", v)?;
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
                    for (i, p) in list.iter().enumerate() {
                        for v in p {
                            c.range(name, *v, -10.0, 10.0).map_err(|mut e| {
                                e.message = format!("joint {} of 6: {}", i + 1, e.message);
                                e
                            })?;
                        }
                    }
                }
                (
                    j.base_joints_m.map(Vector3::from),
                    j.top_joints_m.map(Vector3::from),
                )
            }
            (Some(_), Some(_)) => {
                return Err(c.error(
                    "joints",
                    "give the joints either as a [radial] table or as a [joints] table, not both",
                ));
            }
            (None, None) => {
                return Err(InputError::new(
                    &source.name,
                    "give the joints either as a [radial] table or as a [joints] table (exactly one)",
                )
                .at_line(Some(1)));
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
            leg_max_accel_mps2: file.leg_max_accel_mps2,
            base_joint_max_angle_rad: file.base_joint_max_angle_deg.to_radians(),
            top_joint_max_angle_rad: file.top_joint_max_angle_deg.to_radians(),
            pilot_head_m: Vector3::from(file.pilot_head_m),
        };
        let lengths = match super::limits::check(&rig, &crate::frames::Pose::NEUTRAL) {
            Ok(lengths) => lengths,
            Err(why) => return Err(neutral_error(&c, &file, why)),
        };
        neutral_room(&c, &rig, &lengths)?;
        neutral_not_singular(&c, &file, &rig)?;
        Ok(rig)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_line(key: &str, value: &str) -> String {
        BUILT_IN[0]
            .1
            .lines()
            .map(|l| {
                if l.starts_with(&format!("{key} =")) {
                    format!("{key} = {value}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// A neutral near a stroke end is refused naming `neutral_height_m`: at 2 % of the stroke
    /// (`leg_max_m = 10`) the rig never moved, at 12 % (`leg_min_m = 0.83`) the MPC's leg
    /// constraints excluded neutral; 18 % (`leg_min_m = 0.82`) is accepted.
    #[test]
    fn neutral_must_leave_room_both_ways() {
        for (key, value) in [("leg_max_m", "10"), ("leg_min_m", "0.83")] {
            let text = with_line(key, value);
            let e = Rig::from_toml(&Source::new("p.toml", &text)).unwrap_err();
            assert_eq!(e.field.as_deref(), Some("neutral_height_m"), "{e}");
            assert!(e.message.contains("% of its usable stroke"), "{e}");
        }
        let ok = with_line("leg_min_m", "0.82");
        // A singular layout (every joint on the x axis) is refused naming its table.
        let singular = "name = \"s\"\nleg_min_m = 0.5\nleg_max_m = 1.0\nleg_margin_m = 0.0\n\
            base_joint_max_angle_deg = 90.0\ntop_joint_max_angle_deg = 90.0\n\
            neutral_height_m = 0.75\npilot_head_m = [0.0, 0.0, -0.9]\n[joints]\n\
            base_joints_m = [[0.5,0,0],[0.4,0,0],[0.3,0,0],[-0.3,0,0],[-0.4,0,0],[-0.5,0,0]]\n\
            top_joints_m = [[0.3,0,0],[0.2,0,0],[0.1,0,0],[-0.1,0,0],[-0.2,0,0],[-0.3,0,0]]\n";
        let e = Rig::from_toml(&Source::new("s.toml", singular)).unwrap_err();
        assert!(e.message.contains("do not determine"), "{e}");
        assert!(Rig::from_toml(&Source::new("p.toml", &ok)).is_ok());
        assert!(Rig::from_toml(&Source::new("p.toml", BUILT_IN[0].1)).is_ok());
    }
}
