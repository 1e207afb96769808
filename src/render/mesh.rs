//! Triangle meshes of the primitive shapes the rig is drawn with, built on the CPU:
//! a unit cylinder (radius 1, from z = 0 to z = 1), a unit cube (−0.5…0.5) and a unit sphere
//! (radius 1). Instances scale and place them.

use bytemuck::{Pod, Zeroable};

/// One vertex: position and outward normal, mesh space.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position, mesh space.
    pub position: [f32; 3],
    /// Unit outward normal (the colour for grid lines, see [`grid_lines`]).
    pub normal: [f32; 3],
}

/// Indexed triangle mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list: three vertex indices per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl Mesh {
    fn push(&mut self, position: [f32; 3], normal: [f32; 3]) -> u32 {
        self.vertices.push(Vertex { position, normal });
        (self.vertices.len() - 1) as u32
    }
}

/// Closed cylinder with `segments` sides, radius 1, axis along z from 0 to 1.
pub fn cylinder(segments: u32) -> Mesh {
    let mut m = Mesh::default();
    let ring = |i: u32| {
        let a = std::f32::consts::TAU * i as f32 / segments as f32;
        (a.cos(), a.sin())
    };
    // Side: two vertices per segment edge with radial normals.
    for i in 0..segments {
        let (c0, s0) = ring(i);
        let (c1, s1) = ring(i + 1);
        let a = m.push([c0, s0, 0.0], [c0, s0, 0.0]);
        let b = m.push([c1, s1, 0.0], [c1, s1, 0.0]);
        let c = m.push([c1, s1, 1.0], [c1, s1, 0.0]);
        let d = m.push([c0, s0, 1.0], [c0, s0, 0.0]);
        m.indices.extend_from_slice(&[a, b, c, a, c, d]);
    }
    // Caps.
    for (z, nz) in [(0.0f32, -1.0f32), (1.0, 1.0)] {
        let centre = m.push([0.0, 0.0, z], [0.0, 0.0, nz]);
        for i in 0..segments {
            let (c0, s0) = ring(i);
            let (c1, s1) = ring(i + 1);
            let a = m.push([c0, s0, z], [0.0, 0.0, nz]);
            let b = m.push([c1, s1, z], [0.0, 0.0, nz]);
            if nz > 0.0 {
                m.indices.extend_from_slice(&[centre, a, b]);
            } else {
                m.indices.extend_from_slice(&[centre, b, a]);
            }
        }
    }
    m
}

/// Unit cube centred on the origin, edge 1.
pub fn cube() -> Mesh {
    let mut m = Mesh::default();
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let corner = |su: f32, sv: f32| -> [f32; 3] {
            std::array::from_fn(|k| 0.5 * n[k] + 0.5 * su * u[k] + 0.5 * sv * v[k])
        };
        let a = m.push(corner(-1.0, -1.0), n);
        let b = m.push(corner(1.0, -1.0), n);
        let c = m.push(corner(1.0, 1.0), n);
        let d = m.push(corner(-1.0, 1.0), n);
        m.indices.extend_from_slice(&[a, b, c, a, c, d]);
    }
    m
}

/// Ground grid as line-list vertices (the `normal` slot carries the colour): lines every
/// `spacing_m` over a square of half-width `half_m` on the plane z = `z_m`.
pub fn grid_lines(half_m: f32, spacing_m: f32, z_m: f32) -> Vec<Vertex> {
    let mut v = Vec::new();
    let n = (half_m / spacing_m).round() as i32;
    for k in -n..=n {
        let c = k as f32 * spacing_m;
        let color = if k == 0 {
            [0.42, 0.44, 0.50]
        } else {
            [0.24, 0.25, 0.28]
        };
        for (a, b) in [([c, -half_m], [c, half_m]), ([-half_m, c], [half_m, c])] {
            v.push(Vertex {
                position: [a[0], a[1], z_m],
                normal: color,
            });
            v.push(Vertex {
                position: [b[0], b[1], z_m],
                normal: color,
            });
        }
    }
    v
}

/// UV sphere of radius 1.
pub fn sphere(rings: u32, segments: u32) -> Mesh {
    let mut m = Mesh::default();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let p = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            m.push(p, p);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            m.indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's winding agrees with the vertex normals (counter-clockwise outward).
    fn assert_outward(m: &Mesh) {
        for t in m.indices.chunks(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.vertices[i as usize]);
            let e1: [f32; 3] = std::array::from_fn(|k| b.position[k] - a.position[k]);
            let e2: [f32; 3] = std::array::from_fn(|k| c.position[k] - a.position[k]);
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len < 1e-5 {
                continue; // degenerate pole triangles of the sphere (f32 sin(π) ≠ 0)
            }
            let avg: [f32; 3] = std::array::from_fn(|k| a.normal[k] + b.normal[k] + c.normal[k]);
            let dot = n[0] * avg[0] + n[1] * avg[1] + n[2] * avg[2];
            assert!(dot > 0.0, "inward triangle {t:?}");
        }
    }

    #[test]
    fn meshes_are_closed_and_outward() {
        for m in [cylinder(16), cube(), sphere(8, 12)] {
            assert!(!m.indices.is_empty());
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            assert_eq!(m.indices.len() % 3, 0);
            assert_outward(&m);
        }
    }
}
