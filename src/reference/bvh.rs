//! Triangle meshes for the reference ray-caster: a bounding volume hierarchy over a mesh's
//! triangles in f64 (axis-aligned boxes, split at the median centroid of the widest axis,
//! at most 4 triangles a leaf) and ray–triangle intersection (Möller & Trumbore 1997). The
//! vertices and normals are the renderer's own (`MeshData`, the same normal generation), so
//! comparing the two measures rendering, not input. Written here rather than taken from a
//! crate: it is 150 lines, exact in f64, and needs no conversion of the mesh.

use crate::scene::mesh::MeshData;
use glam::DVec3;

const LEAF: usize = 4;

struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: the first triangle in `order`; inner: the first child (the second follows it).
    start: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

pub struct MeshBvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<u32>,
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    indices: Vec<u32>,
}

/// A ray's hit on a mesh: distance, the interpolated vertex normal (as the rasterizer
/// interpolates it: barycentric, not yet renormalized) and the triangle's geometric normal
/// (counter-clockwise front, which decides the side seen, as `gl_FrontFacing` does).
pub struct MeshHit {
    pub t: f64,
    /// The triangle hit (its first index is 3 × this).
    pub triangle: usize,
    pub normal: DVec3,
    pub face_normal: DVec3,
    /// Barycentric (u, v): the hit is (1 − u − v) a + u b + v c of the triangle's corners.
    pub barycentric: (f64, f64),
}

impl MeshBvh {
    pub fn new(mesh: &MeshData) -> Self {
        let positions: Vec<DVec3> =
            mesh.vertices.iter().map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)).collect();
        let normals: Vec<DVec3> =
            mesh.vertices.iter().map(|v| DVec3::new(v[3] as f64, v[4] as f64, v[5] as f64)).collect();
        let indices = mesh.indices.clone();
        let triangles = indices.len() / 3;
        let centroid = |t: u32| {
            let i = t as usize * 3;
            (positions[indices[i] as usize] + positions[indices[i + 1] as usize] + positions[indices[i + 2] as usize])
                / 3.0
        };
        let centroids: Vec<DVec3> = (0..triangles as u32).map(centroid).collect();
        let mut bvh = Self { nodes: Vec::new(), order: (0..triangles as u32).collect(), positions, normals, indices };
        if triangles > 0 {
            bvh.nodes.push(Node { min: DVec3::ZERO, max: DVec3::ZERO, start: 0, count: triangles as u32 });
            bvh.split(0, &centroids);
        }
        bvh
    }

    fn bounds(&self, start: usize, count: usize) -> (DVec3, DVec3) {
        let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &t in &self.order[start..start + count] {
            for k in 0..3 {
                let p = self.positions[self.indices[t as usize * 3 + k] as usize];
                (min, max) = (min.min(p), max.max(p));
            }
        }
        (min, max)
    }

    fn split(&mut self, node: usize, centroids: &[DVec3]) {
        let (start, count) = (self.nodes[node].start as usize, self.nodes[node].count as usize);
        let (min, max) = self.bounds(start, count);
        (self.nodes[node].min, self.nodes[node].max) = (min, max);
        if count <= LEAF {
            return;
        }
        let extent = max - min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let slice = &mut self.order[start..start + count];
        let half = count / 2;
        slice
            .select_nth_unstable_by(half, |&a, &b| centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis]));
        let first = self.nodes.len();
        self.nodes.push(Node { min, max, start: start as u32, count: half as u32 });
        self.nodes.push(Node { min, max, start: (start + half) as u32, count: (count - half) as u32 });
        self.nodes[node].start = first as u32;
        self.nodes[node].count = 0;
        self.split(first, centroids);
        self.split(first + 1, centroids);
    }

    /// The nearest hit of the ray `o + t d` with t > `t_min`.
    pub fn intersect(&self, o: DVec3, d: DVec3, t_min: f64) -> Option<MeshHit> {
        self.intersect_where(o, d, t_min, |_, _| true)
    }

    /// [`intersect`](Self::intersect) over the hits `keep(triangle, (u, v))` accepts (an alpha
    /// mask's: the ray passes through what it cuts out).
    pub fn intersect_where(
        &self,
        o: DVec3,
        d: DVec3,
        t_min: f64,
        keep: impl Fn(usize, (f64, f64)) -> bool,
    ) -> Option<MeshHit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = DVec3::ONE / d;
        let mut best: Option<(f64, u32, f64, f64)> = None;
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let limit = best.map_or(f64::INFINITY, |b| b.0);
            if !slab(node.min, node.max, o, inv, limit) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.start as usize);
                stack.push(node.start as usize + 1);
                continue;
            }
            for &tri in &self.order[node.start as usize..(node.start + node.count) as usize] {
                if let Some((t, u, v)) = self.triangle(tri, o, d) {
                    if t > t_min && t < best.map_or(f64::INFINITY, |b| b.0) && keep(tri as usize, (u, v)) {
                        best = Some((t, tri, u, v));
                    }
                }
            }
        }
        let (t, tri, u, v) = best?;
        let [a, b, c] = self.corners(tri);
        let normal = self.normals[a] * (1.0 - u - v) + self.normals[b] * u + self.normals[c] * v;
        let face_normal = (self.positions[b] - self.positions[a]).cross(self.positions[c] - self.positions[a]);
        Some(MeshHit { t, triangle: tri as usize, normal, face_normal, barycentric: (u, v) })
    }

    fn corners(&self, tri: u32) -> [usize; 3] {
        let i = tri as usize * 3;
        [self.indices[i] as usize, self.indices[i + 1] as usize, self.indices[i + 2] as usize]
    }

    /// Möller–Trumbore: (t, u, v) with the hit at (1 − u − v) a + u b + v c.
    fn triangle(&self, tri: u32, o: DVec3, d: DVec3) -> Option<(f64, f64, f64)> {
        let [a, b, c] = self.corners(tri).map(|i| self.positions[i]);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-300 {
            return None;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        Some((e2.dot(q) / det, u, v))
    }
}

/// Whether the ray meets the box before `limit`.
fn slab(min: DVec3, max: DVec3, o: DVec3, inv: DVec3, limit: f64) -> bool {
    let (t1, t2) = ((min - o) * inv, (max - o) * inv);
    let (near, far) = (t1.min(t2).max_element(), t1.max(t2).min_element());
    near <= far && far >= 0.0 && near < limit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bvh_finds_what_a_brute_force_loop_finds() {
        let mesh = crate::scene::mesh::uv_sphere(1.0, 24, 12);
        let bvh = MeshBvh::new(&mesh);
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..500 {
            let o = DVec3::new(next(), next(), next()) * 3.0 + DVec3::new(0.0, 0.0, 4.0);
            let d = (DVec3::new(next(), next(), next()) * 0.6 - o).normalize();
            let brute = (0..mesh.triangle_count() as u32)
                .filter_map(|t| bvh.triangle(t, o, d).map(|h| h.0))
                .filter(|&t| t > 1e-9)
                .fold(f64::INFINITY, f64::min);
            let fast = bvh.intersect(o, d, 1e-9).map_or(f64::INFINITY, |h| h.t);
            assert_eq!(brute, fast);
        }
    }
}
