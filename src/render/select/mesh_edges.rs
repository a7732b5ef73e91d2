//! Mesh anti-aliasing's edges (the default with analytic coverage): of every drawn mesh's
//! feature edges (`scene::edges`), the silhouettes from the eye, the creases whose faces are
//! seen and the boundaries — on the CPU: a few dot products an edge, where a CPU driver's
//! vertex stage would pay far more for every edge. A cube's outline is the fringe's
//! (`passes::fringe`): only its creases are kept. Meshes under about a pixel get none, and so
//! do meshes finer than the pixel grid (their edges' cost bounded by what is seen).
//! `passes::mesh_edges` draws them.

use super::{EdgeDraw, EdgeList};
use crate::render::draws::{Draw as NodeDraw, MeshKey, Outline};
use crate::render::edge_stream::GpuEdge;
use crate::scene::camera::Camera;
use crate::scene::edges::EdgeRecord;
use crate::scene::graph::Scene;
use crate::scene::lod::bounds_radius_px;
use crate::shader_interface::{EDGE_BOUNDARY, EDGE_CREASE};
use glam::{DVec3, Vec3};

/// Whether a draw's mesh has feature edges to draw (loaded meshes; a cube's creases).
pub fn has_edges(mesh: MeshKey) -> bool {
    matches!(mesh, MeshKey::Loaded(_) | MeshKey::Cube)
}

/// Meshes whose bounding sphere projects smaller than this (pixels of radius) get no edges.
const MIN_RADIUS_PX: f64 = 1.0;

/// Meshes whose triangles' mean projected edge is shorter than this (pixels) get no edges:
/// far finer than the pixel grid, each outline pixel is crossed by many edges whose blends
/// overlap, and their cost grows with the mesh, not with what is seen.
const MIN_EDGE_PX: f64 = 0.25;

/// The mean projected edge length (pixels) of a mesh of `triangles` triangles whose bounding
/// sphere projects to a radius of `rho` pixels: the side of a triangle's share of the
/// sphere's disc (its area π ρ² over the triangles, as a right isosceles triangle's legs).
fn mean_edge_px(rho: f64, triangles: usize) -> f64 {
    (2.0 * std::f64::consts::PI * rho * rho / triangles.max(1) as f64).sqrt()
}

/// The edges of `draws` (sorted, as the frame draws them) seen from `camera`: per node (its
/// first part, for a mesh drawn in parts), the silhouettes and boundaries (where the outline is
/// not the fringe's), and the creases whose faces face the eye.
pub fn select(scene: &Scene, draws: &[NodeDraw], camera: &Camera, height_px: f64) -> EdgeList {
    let mut list = EdgeList::default();
    for (index, draw) in draws.iter().enumerate() {
        if !has_edges(draw.mesh) || draw.range.is_some_and(|(first, _)| first != 0) {
            continue;
        }
        let Some(node) = scene.nodes.get(draw.node_id) else { continue };
        let mesh = match (draw.mesh, &node.shape) {
            (MeshKey::Cube, _) => None,
            (_, Some(crate::scene::Shape::Mesh(i))) => match scene.meshes.get(*i) {
                Some(mesh) => Some(mesh),
                None => continue,
            },
            _ => continue,
        };
        let mut world = node.world();
        if let Some(crate::scene::Shape::Cube { size }) = node.shape {
            world *= glam::DMat4::from_scale(DVec3::splat(size));
        }
        let (centre, radius) = mesh.map_or((Vec3::ZERO, 0.75f32.sqrt()), |m| m.bounding_sphere());
        let rho = bounds_radius_px(&world, centre.as_dvec3(), radius as f64, camera, height_px);
        let dense = mesh.is_some_and(|m| mean_edge_px(rho, m.triangle_count()) < MIN_EDGE_PX);
        if world.determinant().abs() <= 1e-300 || rho < MIN_RADIUS_PX || dense {
            continue;
        }
        let eye = world.inverse().transform_point3(camera.eye).as_vec3();
        let edges: &[EdgeRecord] = match mesh {
            Some(m) => m.feature_edges(),
            None => cube_edges(),
        };
        let first = list.records.len();
        let silhouettes = draw.outline == Outline::None;
        list.records.extend(edges.iter().filter(|e| kept(e, eye, silhouettes)).map(|e| GpuEdge { a: e.a, b: e.b }));
        let count = list.records.len() - first;
        if count > 0 {
            list.draws.push(EdgeDraw { draw: index as u32, first: first as u32, count: count as u32 });
        }
    }
    list
}

/// Whether `edge` is drawn from `eye` (object space): a silhouette or a boundary (with
/// `silhouettes`), or a crease whose faces both face the eye.
fn kept(edge: &EdgeRecord, eye: Vec3, silhouettes: bool) -> bool {
    let a = Vec3::from_slice(&edge.a[..3]);
    let to_eye = eye - a;
    let f0 = Vec3::from_slice(&edge.n0[..3]).dot(to_eye);
    let f1 = Vec3::from_slice(&edge.n1[..3]).dot(to_eye);
    match edge.kind() {
        EDGE_BOUNDARY => silhouettes,
        _ if (f0 > 0.0) != (f1 > 0.0) => silhouettes,
        EDGE_CREASE => f0 > 0.0,
        _ => false,
    }
}

/// The unit cube's edges (its generated mesh's).
fn cube_edges() -> &'static [EdgeRecord] {
    static EDGES: std::sync::OnceLock<Vec<EdgeRecord>> = std::sync::OnceLock::new();
    EDGES.get_or_init(|| crate::scene::edges::feature_edges(&crate::scene::mesh::cube(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_finer_than_the_pixel_grid_are_left_out() {
        // A disc of radius 100 px in 31,416 px², split into 10,000 triangles: 3.1 px² each,
        // legs of 2.5 px.
        assert!((mean_edge_px(100.0, 10_000) - (2.0 * std::f64::consts::PI).sqrt()).abs() < 1e-12);
        // A 2-million-triangle grid in a 64 × 64 frame (radius about 30 px): left out.
        assert!(mean_edge_px(30.0, 2_000_000) < MIN_EDGE_PX);
        // The Stanford bunny (69,451 triangles) at the mesh AA test's size (radius about 90 px): kept.
        assert!(mean_edge_px(90.0, 69_451) > MIN_EDGE_PX);
    }
}
