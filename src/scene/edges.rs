//! A mesh's feature edges for mesh anti-aliasing (`render/passes/mesh_edges.rs`): every edge
//! that can be a silhouette (its two faces not coplanar), every crease (the shading normals
//! break across it) and every boundary, each with the normals of the faces beside it, so the
//! GPU can tell per frame which are silhouettes from the eye.

use super::mesh::MeshData;
use crate::shader_interface::{EDGE_BOUNDARY, EDGE_CREASE, EDGE_SMOOTH};
use glam::Vec3;

/// One edge: endpoint `a` with the kind (`EDGE_*`) in w, endpoint `b`, the normals of the
/// faces on either side (a boundary's second normal repeats the first), by which a frame keeps
/// it or not (`render::select::mesh_edges::select`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeRecord {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub n0: [f32; 4],
    pub n1: [f32; 4],
}

impl EdgeRecord {
    pub fn kind(&self) -> u32 {
        self.a[3] as u32
    }
}

/// Faces whose unit normals agree this closely are one plane: the edge between them is
/// never a silhouette.
const COPLANAR_COS: f32 = 0.999_99;
/// Shading normals within 5° across an edge are one smooth surface (no crease): a file's
/// patches meet with normals a little apart, and the step in shading that leaves is too
/// small to alias.
const SMOOTH_COS: f32 = 0.996;

/// One side of an edge: the welded endpoints (ordered), the face and its corners' shading
/// normals at the two endpoints (in the endpoints' order).
struct HalfEdge {
    key: (u32, u32),
    face: u32,
    normals: [Vec3; 2],
}

/// The feature edges of `mesh`, in O(n log n) (a sort of its half-edges). Positions are
/// welded by value, so vertices the file split for a crease or a texture seam still join
/// their faces.
pub fn feature_edges(mesh: &MeshData) -> Vec<EdgeRecord> {
    let position = |i: u32| {
        let v = &mesh.vertices[i as usize];
        Vec3::new(v[0], v[1], v[2])
    };
    let normal = |i: u32| {
        let v = &mesh.vertices[i as usize];
        Vec3::new(v[3], v[4], v[5])
    };
    let welded = weld(mesh);
    let tris: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    // Each face's geometric normal, turned to the side its shading normals face: a file's
    // winding may be inconsistent (the facing test would then find silhouettes everywhere).
    let face_normals: Vec<Vec3> = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = (position(b) - position(a)).cross(position(c) - position(a)).normalize_or_zero();
            if n.dot(normal(a) + normal(b) + normal(c)) < 0.0 {
                -n
            } else {
                n
            }
        })
        .collect();
    let mut halves = Vec::with_capacity(tris.len() * 3);
    for (f, t) in tris.iter().enumerate() {
        if face_normals[f] == Vec3::ZERO {
            continue;
        }
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            let (wi, wj) = (welded[i as usize], welded[j as usize]);
            if wi == wj {
                continue;
            }
            let (key, normals) =
                if wi < wj { ((wi, wj), [normal(i), normal(j)]) } else { ((wj, wi), [normal(j), normal(i)]) };
            halves.push(HalfEdge { key, face: f as u32, normals });
        }
    }
    halves.sort_unstable_by_key(|h| h.key);
    let mut edges = Vec::new();
    // The original vertex of each welded id, for the endpoints' positions.
    let mut first = vec![0u32; welded.iter().map(|&w| w as usize + 1).max().unwrap_or(0)];
    for (i, &w) in welded.iter().enumerate().rev() {
        first[w as usize] = i as u32;
    }
    for group in halves.chunk_by(|x, y| x.key == y.key) {
        let n0 = face_normals[group[0].face as usize];
        let kind = match group {
            [one] => {
                let _ = one;
                EDGE_BOUNDARY
            }
            [p, q] => {
                let n1 = face_normals[q.face as usize];
                let smooth = (0..2)
                    .all(|e| p.normals[e].normalize_or_zero().dot(q.normals[e].normalize_or_zero()) >= SMOOTH_COS);
                match (smooth, n0.dot(n1) >= COPLANAR_COS) {
                    (true, true) => continue,
                    (true, false) => EDGE_SMOOTH,
                    (false, _) => EDGE_CREASE,
                }
            }
            _ => EDGE_BOUNDARY,
        };
        let n1 = if group.len() == 2 { face_normals[group[1].face as usize] } else { n0 };
        let (a, b) = (position(first[group[0].key.0 as usize]), position(first[group[0].key.1 as usize]));
        edges.push(EdgeRecord {
            a: [a.x, a.y, a.z, kind as f32],
            b: [b.x, b.y, b.z, 0.0],
            n0: [n0.x, n0.y, n0.z, 0.0],
            n1: [n1.x, n1.y, n1.z, 0.0],
        });
    }
    edges
}

/// Positions closer than this fraction of the mesh's bounding-box diagonal are one point: a
/// file that repeats a seam's vertices with their last digits rounded differently still joins
/// the faces on either side (else every seam would be a boundary).
const WELD_FRACTION: f32 = 1e-5;

/// A mesh as one smooth surface: its positions welded (a vertex the file or the crease
/// normals split is one), each with the mean of its copies' shading normals, and the
/// triangles in those ids that the welded normals describe (a triangle each of whose corners'
/// welded normals strays from its face by more than [`SMOOTH_CORNER_DEG`] — a box's, whose
/// corners are the mean of three faces — lies between real creases: its edges are creases,
/// it has no smooth silhouette; a scan's triangle with one or two noisy corners stays, or its
/// silhouette would break there; those welding makes degenerate are dropped too). Its
/// silhouette is one curve across the splits (`render::passes::lines`).
#[derive(Clone, Debug, Default)]
pub struct SmoothSurface {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// The median dihedral angle (degrees) between the faces of its interior edges under
    /// [`SMOOTH_EDGE_DEG`]: the noise of its smooth parts (a CAD part's is near 0, a scan's
    /// several degrees; a box's, all creases and diagonals, 0), by which contour lines raise
    /// their crease angle (`render::passes::lines`).
    pub median_dihedral_deg: f32,
}

/// How far (degrees) a welded corner normal may stray from its face's normal on the smooth
/// surface: a scan's noise creases split vertices into copies a few tens of degrees apart,
/// whose mean stays near each face; a box's corner, the mean of three faces, is 55° off each.
pub const SMOOTH_CORNER_DEG: f32 = 50.0;

/// The welded smooth surface of `mesh`'s shading normals.
pub fn smooth_surface(mesh: &MeshData) -> SmoothSurface {
    let welded = weld(mesh);
    let count = welded.iter().map(|&w| w as usize + 1).max().unwrap_or(0);
    let mut positions = vec![Vec3::ZERO; count];
    let mut normals = vec![Vec3::ZERO; count];
    for (v, &w) in mesh.vertices.iter().zip(&welded) {
        positions[w as usize] = Vec3::new(v[0], v[1], v[2]);
        normals[w as usize] += Vec3::new(v[3], v[4], v[5]);
    }
    for n in &mut normals {
        *n = n.normalize_or_zero();
    }
    let shading = |i: u32| {
        let v = &mesh.vertices[i as usize];
        Vec3::new(v[3], v[4], v[5])
    };
    let corner_cos = SMOOTH_CORNER_DEG.to_radians().cos();
    // The face's normal, turned to its shading normals' side, against each welded corner's.
    let described = |t: &[u32], w: &[u32; 3]| {
        let [a, b, c] = w.map(|i| positions[i as usize]);
        let face = (b - a).cross(c - a).normalize_or_zero();
        let face = if face.dot(shading(t[0]) + shading(t[1]) + shading(t[2])) < 0.0 { -face } else { face };
        w.iter().any(|&i| normals[i as usize].dot(face) > corner_cos)
    };
    let all: Vec<[u32; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [welded[t[0] as usize], welded[t[1] as usize], welded[t[2] as usize]])
        .collect();
    let median_dihedral_deg = median_dihedral(&positions, &all);
    let triangles = (mesh.indices.chunks_exact(3).zip(&all))
        .filter(|(t, w)| w[0] != w[1] && w[1] != w[2] && w[2] != w[0] && described(t, w))
        .map(|(_, w)| *w)
        .collect();
    SmoothSurface { positions, normals, triangles, median_dihedral_deg }
}

/// Edges whose faces meet at less than this (degrees) belong to a mesh's smooth parts.
pub const SMOOTH_EDGE_DEG: f32 = 30.0;

/// The median angle (degrees) between the geometric normals of the two faces of each edge
/// that has two (welded ids), of those under [`SMOOTH_EDGE_DEG`], in O(n log n).
fn median_dihedral(positions: &[Vec3], triangles: &[[u32; 3]]) -> f32 {
    let mut angles = dihedral_angles(positions, triangles);
    angles.retain(|&angle| angle < SMOOTH_EDGE_DEG);
    median(&mut angles)
}

/// The angle (degrees) between the geometric normals of the two faces of each edge that has
/// two (`triangles` index `positions` by welded id; a degenerate side is no edge), from a sort.
pub fn dihedral_angles(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<f32> {
    let normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut sides: Vec<((u32, u32), u32)> = Vec::with_capacity(triangles.len() * 3);
    for (f, t) in triangles.iter().enumerate() {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if a != b {
                sides.push(((a.min(b), a.max(b)), f as u32));
            }
        }
    }
    sides.sort_unstable();
    sides
        .chunk_by(|x, y| x.0 == y.0)
        .filter(|run| run.len() == 2)
        .map(|run| {
            let (n0, n1) = (normal(&triangles[run[0].1 as usize]), normal(&triangles[run[1].1 as usize]));
            n0.dot(n1).clamp(-1.0, 1.0).acos().to_degrees()
        })
        .collect()
}

/// The median of `values` (reordered), 0 when there are none.
pub fn median(values: &mut [f32]) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let middle = values.len() / 2;
    *values.select_nth_unstable_by(middle, f32::total_cmp).1
}

/// One id per distinct vertex position (snapped to a grid of `WELD_FRACTION` of the
/// diagonal), from a sort.
fn weld(mesh: &MeshData) -> Vec<u32> {
    let position = |v: &[f32; 6]| Vec3::new(v[0], v[1], v[2]);
    let (lo, hi) =
        mesh.vertices.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), v| (lo.min(position(v)), hi.max(position(v))));
    let cell = ((hi - lo).length() * WELD_FRACTION).max(f32::MIN_POSITIVE);
    let key = |i: u32| {
        let q = ((position(&mesh.vertices[i as usize]) - lo) / cell).round();
        [q.x as i64, q.y as i64, q.z as i64]
    };
    let keys: Vec<[i64; 3]> = (0..mesh.vertices.len() as u32).map(key).collect();
    let mut order: Vec<u32> = (0..mesh.vertices.len() as u32).collect();
    order.sort_unstable_by_key(|&i| keys[i as usize]);
    let mut welded = vec![0u32; mesh.vertices.len()];
    let mut id = 0u32;
    for (j, &i) in order.iter().enumerate() {
        if j > 0 && keys[i as usize] != keys[order[j - 1] as usize] {
            id += 1;
        }
        welded[i as usize] = id;
    }
    welded
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mesh;

    fn kinds(edges: &[EdgeRecord]) -> [usize; 3] {
        let mut n = [0; 3];
        for e in edges {
            n[e.kind() as usize] += 1;
        }
        n
    }

    #[test]
    fn a_cube_has_twelve_creases_and_no_diagonals() {
        let edges = feature_edges(&mesh::cube(1.0));
        assert_eq!(kinds(&edges), [0, 12, 0], "{edges:?}");
        for e in &edges {
            let (a, b) = (Vec3::from_slice(&e.a[..3]), Vec3::from_slice(&e.b[..3]));
            assert!(((a - b).length() - 1.0).abs() < 1e-6, "an edge of the cube's side: {e:?}");
            assert!(Vec3::from_slice(&e.n0[..3]).dot(Vec3::from_slice(&e.n1[..3])).abs() < 1e-6);
        }
    }

    #[test]
    fn a_plane_has_four_boundaries_and_a_sphere_only_smooth_edges() {
        assert_eq!(kinds(&feature_edges(&mesh::plane(1.0))), [0, 0, 4]);
        let sphere = mesh::uv_sphere(1.0, 16, 8);
        let k = kinds(&feature_edges(&sphere));
        assert_eq!(k[1] + k[2], 0, "a closed smooth mesh: {k:?}");
        // Every edge but the ones between coplanar faces: each ring's and meridian's.
        assert!(k[0] > 16 * 8, "{k:?}");
    }
}
