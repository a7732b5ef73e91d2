//! Triangle meshes on the CPU: generated shapes (UV sphere, plane, cube) and OBJ files.

use glam::Vec3;

/// Interleaved position + normal vertices (the layout of `gpu::pipeline::MESH_VERTEX_STRIDE`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    pub vertices: Vec<[f32; 6]>,
    pub indices: Vec<u32>,
}

impl MeshData {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max) of the positions; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2]));
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }
}

/// A UV sphere of radius `radius` centred on the origin, `slices` around the y axis and
/// `stacks` from pole to pole; counter-clockwise seen from outside. Normals are exact.
pub fn uv_sphere(radius: f32, slices: u32, stacks: u32) -> MeshData {
    let slices = slices.max(3);
    let stacks = stacks.max(2);
    let mut mesh = MeshData::default();
    for j in 0..=stacks {
        let theta = std::f64::consts::PI * j as f64 / stacks as f64; // from +y down to -y
        for i in 0..=slices {
            let phi = 2.0 * std::f64::consts::PI * i as f64 / slices as f64;
            let n = [(theta.sin() * phi.cos()) as f32, theta.cos() as f32, (-theta.sin() * phi.sin()) as f32];
            mesh.vertices.push([n[0] * radius, n[1] * radius, n[2] * radius, n[0], n[1], n[2]]);
        }
    }
    let row = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * row + i;
            let b = a + row;
            // Skip the degenerate triangle at each pole.
            if j != 0 {
                mesh.indices.extend_from_slice(&[a, b, a + 1]);
            }
            if j != stacks - 1 {
                mesh.indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    mesh
}

/// A square in the xz plane, side `size`, normal +y; counter-clockwise seen from above.
pub fn plane(size: f32) -> MeshData {
    let h = size * 0.5;
    let v = |x: f32, z: f32| [x, 0.0, z, 0.0, 1.0, 0.0];
    MeshData { vertices: vec![v(-h, -h), v(-h, h), v(h, h), v(h, -h)], indices: vec![0, 1, 2, 0, 2, 3] }
}

/// A cube of side `size` centred on the origin, with flat faces (24 vertices).
pub fn cube(size: f32) -> MeshData {
    let h = size * 0.5;
    let mut mesh = MeshData::default();
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let (n, u, v) = (Vec3::from(n), Vec3::from(u), Vec3::from(v));
        let base = mesh.vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = (n + u * su + v * sv) * h;
            mesh.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
        }
        mesh.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// Smooth vertex normals from the faces around each vertex, weighted by face area.
pub fn regenerate_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    normals.iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn winding_outward(mesh: &MeshData) -> bool {
        mesh.indices.chunks_exact(3).all(|t| {
            let p = |i: u32| {
                Vec3::new(mesh.vertices[i as usize][0], mesh.vertices[i as usize][1], mesh.vertices[i as usize][2])
            };
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(c - a);
            n.dot((a + b + c) / 3.0) > 0.0
        })
    }

    #[test]
    fn sphere_and_cube_wind_counter_clockwise_from_outside() {
        assert!(winding_outward(&uv_sphere(1.0, 16, 8)));
        assert!(winding_outward(&cube(2.0)));
        let s = uv_sphere(1.0, 16, 8);
        assert_eq!(s.triangle_count(), 16 * 8 * 2 - 2 * 16);
    }

    #[test]
    fn plane_faces_up() {
        let m = plane(2.0);
        let p = |i: usize| Vec3::new(m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]);
        let n = (p(1) - p(0)).cross(p(2) - p(0));
        assert!(n.y > 0.0);
    }
}
