//! What to draw for one instant of one rig, as instances of the primitive meshes. Pure: the
//! same rig, pose and legs give the same instances. World space is the base frame.

use crate::frames::Pose;
use crate::platform::Rig;
use bytemuck::{Pod, Zeroable};
use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3};

/// Which primitive mesh an instance uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    /// [`super::mesh::cylinder`]: radius 1, axis along z from 0 to 1.
    Cylinder,
    /// [`super::mesh::cube`]: edge 1, centred on the origin.
    Cube,
    /// [`super::mesh::sphere`]: radius 1.
    Sphere,
}

/// Per-instance data as the shader reads it: model matrix, normal matrix, colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Instance {
    /// Model matrix `world_from_mesh`, column-major (world = base frame, m).
    pub model: [[f32; 4]; 4],
    /// Inverse-transpose of the model's 3×3 part, columns padded to vec4.
    pub normal: [[f32; 4]; 3],
    /// RGBA colour, each 0…1.
    pub color: [f32; 4],
}

/// A drawable item.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Item {
    /// The primitive mesh to draw.
    pub shape: Shape,
    /// Its placement and colour.
    pub instance: Instance,
}

/// The rig at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigState {
    /// Platform pose relative to neutral, base frame.
    pub pose: Pose,
    /// Leg lengths (m).
    pub legs_m: [f64; 6],
    /// Whether the workspace limiter changed the command (legs drawn magenta).
    pub limited: bool,
    /// Aircraft attitude (roll, pitch) for the attitude indicator, if known.
    pub aircraft_attitude_rad: Option<(f64, f64)>,
}

impl RigState {
    /// The rig at rest in the neutral pose, no aircraft attitude.
    pub fn neutral(rig: &Rig) -> RigState {
        RigState {
            pose: Pose::NEUTRAL,
            legs_m: crate::platform::kinematics::inverse(rig, &Pose::NEUTRAL),
            limited: false,
            aircraft_attitude_rad: None,
        }
    }
}

fn instance(model: Matrix4<f64>, color: [f32; 4]) -> Instance {
    let m3: Matrix3<f64> = model.fixed_view::<3, 3>(0, 0).into_owned();
    let normal = m3
        .try_inverse()
        .map(|i| i.transpose())
        .unwrap_or(Matrix3::identity());
    Instance {
        model: std::array::from_fn(|c| std::array::from_fn(|r| model[(r, c)] as f32)),
        normal: std::array::from_fn(|c| {
            let mut col = [0.0f32; 4];
            for r in 0..3 {
                col[r] = normal[(r, c)] as f32;
            }
            col
        }),
        color,
    }
}

/// Model matrix of a cylinder of `radius` from `a` to `b`.
fn cylinder_between(a: Vector3<f64>, b: Vector3<f64>, radius: f64) -> Matrix4<f64> {
    let axis = b - a;
    let len = axis.norm().max(1e-9);
    let rot = Rotation3::rotation_between(&Vector3::z(), &(axis / len))
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    Matrix4::new_translation(&a)
        * rot.to_homogeneous()
        * Matrix4::new_nonuniform_scaling(&Vector3::new(radius, radius, len))
}

/// Colour of an actuator by stroke use: `u = |2(L − L_min)/(L_max − L_min) − 1|`, green at
/// mid-stroke, yellow from u = 0.7, red at the end of the stroke; magenta while limited.
pub fn leg_color(length_m: f64, min_m: f64, max_m: f64, limited: bool) -> [f32; 4] {
    if limited {
        return [0.85, 0.1, 0.75, 1.0];
    }
    let u = ((2.0 * (length_m - min_m) / (max_m - min_m) - 1.0).abs()).clamp(0.0, 1.0) as f32;
    let green = [0.20, 0.70, 0.30];
    let yellow = [0.95, 0.80, 0.15];
    let red = [0.90, 0.15, 0.10];
    let mix = |a: [f32; 3], b: [f32; 3], s: f32| -> [f32; 4] {
        [
            a[0] + (b[0] - a[0]) * s,
            a[1] + (b[1] - a[1]) * s,
            a[2] + (b[2] - a[2]) * s,
            1.0,
        ]
    };
    if u < 0.7 {
        mix(green, yellow, u / 0.7)
    } else {
        mix(yellow, red, (u - 0.7) / 0.3)
    }
}

/// Stroke use of every leg (0 mid-stroke, 1 at a limit).
pub fn stroke_use(rig: &Rig, legs_m: &[f64; 6]) -> [f64; 6] {
    legs_m.map(|l| {
        ((2.0 * (l - rig.leg_min_m) / (rig.leg_max_m - rig.leg_min_m) - 1.0).abs()).min(1.0)
    })
}

/// Every item of the rig, the ground grid and the attitude indicator.
pub fn build(rig: &Rig, state: &RigState) -> Vec<Item> {
    let mut items = Vec::with_capacity(80);
    let mut add = |shape, model, color| {
        items.push(Item {
            shape,
            instance: instance(model, color),
        })
    };
    let base_r = rig
        .base_joints_m
        .iter()
        .map(|b| b.xy().norm())
        .fold(0.0, f64::max);
    let top_r = rig
        .top_joints_m
        .iter()
        .map(|p| p.xy().norm())
        .fold(0.0, f64::max);

    // Base plate (a flat disc under the base joints) with a forward marker.
    add(
        Shape::Cylinder,
        cylinder_between(
            Vector3::new(0.0, 0.0, 0.04),
            Vector3::new(0.0, 0.0, 0.0),
            base_r + 0.08,
        ),
        [0.30, 0.32, 0.36, 1.0],
    );
    add(
        Shape::Cube,
        Matrix4::new_translation(&Vector3::new(base_r + 0.12, 0.0, 0.02))
            * Matrix4::new_nonuniform_scaling(&Vector3::new(0.08, 0.04, 0.04)),
        [0.85, 0.85, 0.9, 1.0],
    );

    // The cab: top plate, seat, head marker, all moved by the pose.
    let pose = &state.pose;
    let cab = Matrix4::new_translation(&Vector3::new(
        pose.x_m,
        pose.y_m,
        rig.neutral_z_m + pose.z_m,
    )) * pose.rotation().to_homogeneous();
    add(
        Shape::Cylinder,
        cab * cylinder_between(
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, -0.03),
            top_r + 0.06,
        ),
        [0.55, 0.58, 0.65, 1.0],
    );
    let seat = [0.15, 0.25, 0.45, 1.0];
    add(
        Shape::Cube,
        cab * Matrix4::new_translation(&Vector3::new(0.0, 0.0, -0.12))
            * Matrix4::new_nonuniform_scaling(&Vector3::new(0.45, 0.45, 0.16)),
        seat,
    );
    add(
        Shape::Cube,
        cab * Matrix4::new_translation(&Vector3::new(-0.25, 0.0, -0.45))
            * Matrix4::new_nonuniform_scaling(&Vector3::new(0.08, 0.45, 0.6)),
        seat,
    );
    // Forward marker on the cab.
    add(
        Shape::Cube,
        cab * Matrix4::new_translation(&Vector3::new(top_r + 0.05, 0.0, -0.04))
            * Matrix4::new_nonuniform_scaling(&Vector3::new(0.1, 0.05, 0.03)),
        [0.95, 0.95, 1.0, 1.0],
    );
    let head = rig.pilot_head_m;
    add(
        Shape::Sphere,
        cab * Matrix4::new_translation(&head) * Matrix4::new_scaling(0.09),
        [0.95, 0.65, 0.45, 1.0],
    );

    // Actuators: housing from the base joint, rod from the top joint, coloured by stroke use.
    let r = pose.rotation();
    let t = Vector3::new(pose.x_m, pose.y_m, rig.neutral_z_m + pose.z_m);
    let housing_len = 0.55 * rig.leg_min_m;
    for i in 0..6 {
        let b = rig.base_joints_m[i];
        let p = t + r * rig.top_joints_m[i];
        let dir = (p - b).normalize();
        let color = leg_color(state.legs_m[i], rig.leg_min_m, rig.leg_max_m, state.limited);
        add(
            Shape::Cylinder,
            cylinder_between(b, b + dir * housing_len, 0.035),
            color,
        );
        add(
            Shape::Cylinder,
            cylinder_between(b + dir * (housing_len - 0.05), p, 0.016),
            [0.82, 0.84, 0.88, 1.0],
        );
        add(
            Shape::Sphere,
            Matrix4::new_translation(&b) * Matrix4::new_scaling(0.032),
            [0.2, 0.2, 0.22, 1.0],
        );
        add(
            Shape::Sphere,
            Matrix4::new_translation(&p) * Matrix4::new_scaling(0.028),
            [0.2, 0.2, 0.22, 1.0],
        );
    }

    // Attitude indicator: a small aircraft beside the rig, rolled and pitched like the aircraft.
    if let Some((roll, pitch)) = state.aircraft_attitude_rad {
        let place = Matrix4::new_translation(&Vector3::new(0.0, -(base_r + 0.7), -1.1))
            * Rotation3::from_euler_angles(roll, pitch, 0.0).to_homogeneous();
        let body = [0.9, 0.9, 0.92, 1.0];
        add(
            Shape::Cube,
            place * Matrix4::new_nonuniform_scaling(&Vector3::new(0.5, 0.06, 0.06)),
            body,
        );
        add(
            Shape::Cube,
            place
                * Matrix4::new_translation(&Vector3::new(0.05, 0.0, 0.0))
                * Matrix4::new_nonuniform_scaling(&Vector3::new(0.1, 0.7, 0.015)),
            body,
        );
        add(
            Shape::Cube,
            place
                * Matrix4::new_translation(&Vector3::new(-0.22, 0.0, -0.06))
                * Matrix4::new_nonuniform_scaling(&Vector3::new(0.06, 0.02, 0.12)),
            [0.9, 0.3, 0.2, 1.0],
        );
    }
    items
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_colours_go_green_to_red() {
        let mid = leg_color(0.85, 0.7, 1.0, false);
        let end = leg_color(0.999, 0.7, 1.0, false);
        assert!(mid[1] > mid[0], "mid-stroke is green");
        assert!(end[0] > end[1], "end of stroke is red");
        assert_eq!(leg_color(0.85, 0.7, 1.0, true), [0.85, 0.1, 0.75, 1.0]);
    }

    #[test]
    fn legs_join_their_joints() {
        let rig = Rig::load("default").unwrap();
        let pose = Pose {
            x_m: 0.05,
            pitch_rad: 0.1,
            ..Pose::NEUTRAL
        };
        let legs = crate::platform::kinematics::inverse(&rig, &pose);
        let items = build(
            &rig,
            &RigState {
                pose,
                legs_m: legs,
                limited: false,
                aircraft_attitude_rad: None,
            },
        );
        let rods: Vec<&Item> = items
            .iter()
            .filter(|i| i.shape == Shape::Cylinder && i.instance.color == [0.82, 0.84, 0.88, 1.0])
            .collect();
        assert_eq!(rods.len(), 6);
        // The rod cylinder's end (z = 1 in mesh space) is the top joint.
        let r = pose.rotation();
        let t = Vector3::new(pose.x_m, pose.y_m, rig.neutral_z_m + pose.z_m);
        for (i, rod) in rods.iter().enumerate() {
            let m = Matrix4::from_fn(|r, c| rod.instance.model[c][r] as f64);
            let end = m * nalgebra::Vector4::new(0.0, 0.0, 1.0, 1.0);
            let p = t + r * rig.top_joints_m[i];
            assert!((end.xyz() - p).norm() < 1e-5, "leg {i}");
        }
    }
}
