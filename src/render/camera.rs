//! Orbit camera in the base frame (x forward, y right, z down, so "up" is −z), and the
//! projection for wgpu's clip space (depth 0…1).

use nalgebra::{Matrix4, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// Camera orbiting a target point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrbitCamera {
    /// Azimuth of the eye around the vertical through the target, from +x toward +y (deg).
    pub azimuth_deg: f64,
    /// Elevation of the eye above the horizontal (deg).
    pub elevation_deg: f64,
    /// Distance of the eye from the target (m).
    pub distance_m: f64,
    /// Point looked at, base frame (m).
    pub target_m: [f64; 3],
    /// Vertical field of view (deg).
    pub fov_deg: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            azimuth_deg: 65.0,
            elevation_deg: 18.0,
            distance_m: 3.4,
            target_m: [0.0, 0.0, -0.5],
            fov_deg: 40.0,
        }
    }
}

impl OrbitCamera {
    /// Eye position, base frame (m).
    pub fn eye_m(&self) -> Vector3<f64> {
        let (az, el) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        Vector3::from(self.target_m)
            + self.distance_m * Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), -el.sin())
    }

    /// Clip-from-world matrix for an aspect ratio (width / height).
    pub fn clip_from_world(&self, aspect: f64) -> Matrix4<f64> {
        let eye = Point3::from(self.eye_m());
        let target = Point3::from(self.target_m);
        let view = Matrix4::look_at_rh(&eye, &target, &Vector3::new(0.0, 0.0, -1.0));
        perspective(self.fov_deg.to_radians(), aspect, 0.05, 100.0) * view
    }

    /// Orbit by mouse drag (deg), keeping the elevation between −5° and 89°.
    pub fn orbit(&mut self, d_azimuth_deg: f64, d_elevation_deg: f64) {
        self.azimuth_deg = (self.azimuth_deg + d_azimuth_deg).rem_euclid(360.0);
        self.elevation_deg = (self.elevation_deg + d_elevation_deg).clamp(-5.0, 89.0);
    }

    /// Zoom by a factor (> 1 moves away), distance kept within 0.5…30 m.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m = (self.distance_m * factor).clamp(0.5, 30.0);
        }
    }

    /// Pan the target in the view plane by fractions of the distance.
    pub fn pan(&mut self, right: f64, up: f64) {
        let az = self.azimuth_deg.to_radians();
        // Screen right is perpendicular to the horizontal view direction.
        let right_dir = Vector3::new(az.sin(), -az.cos(), 0.0);
        let up_dir = Vector3::new(0.0, 0.0, -1.0);
        let t = Vector3::from(self.target_m) + self.distance_m * (right * right_dir + up * up_dir);
        self.target_m = [t.x, t.y, t.z];
    }
}

/// Right-handed perspective projection to wgpu clip space (depth 0 at `near`, 1 at `far`).
pub fn perspective(fovy_rad: f64, aspect: f64, near: f64, far: f64) -> Matrix4<f64> {
    let f = 1.0 / (fovy_rad / 2.0).tan();
    Matrix4::new(
        f / aspect,
        0.0,
        0.0,
        0.0,
        0.0,
        f,
        0.0,
        0.0,
        0.0,
        0.0,
        far / (near - far),
        near * far / (near - far),
        0.0,
        0.0,
        -1.0,
        0.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    #[test]
    fn target_projects_to_centre_and_up_is_up() {
        let cam = OrbitCamera::default();
        let m = cam.clip_from_world(16.0 / 9.0);
        let t = cam.target_m;
        let c = m * Vector4::new(t[0], t[1], t[2], 1.0);
        assert!((c.x / c.w).abs() < 1e-9 && (c.y / c.w).abs() < 1e-9);
        assert!(c.z / c.w > 0.0 && c.z / c.w < 1.0);
        // A point above the target (more negative z) appears higher on screen.
        let above = m * Vector4::new(t[0], t[1], t[2] - 0.5, 1.0);
        assert!(above.y / above.w > 0.0);
    }

    #[test]
    fn orbit_and_zoom_are_clamped() {
        let mut cam = OrbitCamera::default();
        cam.orbit(400.0, 200.0);
        assert!(cam.elevation_deg <= 89.0 && cam.azimuth_deg < 360.0);
        cam.zoom(1e9);
        assert_eq!(cam.distance_m, 30.0);
        cam.zoom(f64::NAN);
        assert_eq!(cam.distance_m, 30.0);
    }
}
