//! Mesh anti-aliasing (the default with analytic coverage): each frame [`select`] keeps, of
//! every drawn mesh's feature edges (`scene::edges`), the silhouettes from the eye, the
//! creases whose faces are seen and the boundaries (on the CPU: a few dot products an edge,
//! where a CPU driver's vertex stage would pay far more for every edge); mesh_edges.vert makes
//! each a quad, and mesh_edges.frag blends each pixel it crosses with its neighbour across by
//! the part of its square beyond the edge. A cube's outline is the fringe's
//! (`passes::fringe`): only its creases are drawn here. Meshes under about a pixel get none,
//! and so do meshes finer than the pixel grid (their edges' cost bounded by what is seen).
//!
//! The neighbours are read from an image the edges do not write: in a frame with a post pass,
//! its HDR input (the edges are drawn in that pass after each view's draw); after a direct
//! frame, a copy of the output (`Step::CopyOutput`), in a pass of their own that loads it.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::gpu::barrier::{self, Layout, Use};
use crate::gpu::pipeline::GraphicsPipelineDesc;
use crate::gpu::{GpuResult, Image};
use crate::render::draws::{Draw as NodeDraw, MeshKey, Outline};
use crate::render::edge_stream::GpuEdge;
use crate::render::frame_data::{bounds_radius_px, vk_rect, FrameData};
use crate::render::pipelines::DescContext;
use crate::render::record::Recording;
use crate::scene::camera::Camera;
use crate::scene::edges::EdgeRecord;
use crate::scene::graph::Scene;
use crate::shader_interface as si;
use crate::shader_interface::{EDGE_BOUNDARY, EDGE_CREASE};
use ash::vk;
use glam::{DVec3, Vec3};

/// `in_post`: drawn in the post pass, reading its HDR input (else in the edge pass after a
/// direct frame, reading the output's copy).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshEdgeKey {
    pub in_post: bool,
}

impl MeshEdgeKey {
    pub fn target(&self) -> Target {
        Target { pass: if self.in_post { PassId::Post } else { PassId::Edges }, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        let (vertex, fragment) = (&c.shaders.mesh_edges_vert, &c.shaders.mesh_edges_frag);
        let desc = super::shading::full_screen(name, vertex, fragment, c.layouts.mesh_edges, self.target(), c, None);
        let constants = vec![(si::SPEC_EDGE_SOURCE_FINAL, u32::from(!self.in_post))];
        GraphicsPipelineDesc { blend: true, constants, ..desc }
    }
}

/// Whether a draw's mesh has feature edges to draw (loaded meshes; a cube's creases).
pub fn has_edges(mesh: MeshKey) -> bool {
    matches!(mesh, MeshKey::Loaded(_) | MeshKey::Cube)
}

/// Whether the frame draws mesh edges: analytic anti-aliasing in some view, an edge kept.
pub fn wanted(data: &FrameData) -> bool {
    !data.edges.draws.is_empty() && data.views.iter().any(|v| data.analytic_aa(v))
}

/// The edges a frame draws: the kept records of every draw, one run each — mesh
/// anti-aliasing's in `draws`, the object-space contour lines' (`passes::lines`) in `lines`.
#[derive(Clone, Debug, Default)]
pub struct EdgeList {
    pub records: Vec<GpuEdge>,
    pub draws: Vec<EdgeDraw>,
    pub lines: Vec<EdgeDraw>,
}

/// One draw's kept edges: `records[first..first + count]`, with the node block of draw `draw`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EdgeDraw {
    pub draw: u32,
    pub first: u32,
    pub count: u32,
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

/// One step per view that analytic anti-aliasing applies to, over every draw (inside the post
/// pass, `in_post`, or the edge pass).
pub fn plan(data: &FrameData, in_post: bool, plan: &mut FramePlan) {
    if !wanted(data) {
        return;
    }
    let key = PipelineKey::MeshEdges(MeshEdgeKey { in_post });
    for (vi, view) in data.views.iter().enumerate().filter(|(_, v)| data.analytic_aa(v)) {
        plan.draw(DrawStep::new(key, vi, vk_rect(view.rect), Draw::Edges));
    }
}

/// Draws the frame's kept edges, one call per node, six vertices an edge (`render::edge_stream`
/// holds them for the slot).
///
/// # Safety
/// `r` must be recording inside the post pass or the edge pass with this pass's pipeline and
/// sets bound, the slot's edge stream holding `r.data.edges`.
pub unsafe fn record(r: &Recording<'_>, view: u32) -> GpuResult<()> {
    // SAFETY: guaranteed by the caller.
    unsafe { record_runs(r, view, &r.data.edges.draws) }
}

/// Draws `runs` of the slot's edge stream (the mesh edges' or the contour lines'), one call per
/// node, six vertices an edge.
///
/// # Safety
/// As [`record`], with the pipeline that draws `runs` bound.
pub(super) unsafe fn record_runs(r: &Recording<'_>, view: u32, runs: &[EdgeDraw]) -> GpuResult<()> {
    let d = &r.device.raw;
    let layout = r.bindings.layouts.mesh_edges.raw;
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
    for e in runs {
        let push = [view, e.draw, e.first, 0];
        // SAFETY: guaranteed by the caller; the node index is a draw of this frame, whose
        // block the slot's node buffer holds, and the run lies in the slot's edge stream.
        unsafe {
            d.cmd_push_constants(r.cmd, layout, stages, 0, bytemuck::bytes_of(&push));
            d.cmd_draw(r.cmd, 6 * e.count, 1, 0, 0);
        }
    }
    Ok(())
}

/// Copies the output image (left in TRANSFER_SRC_OPTIMAL by `PassId::DirectKeep`) into
/// `source`, which the edge pass samples.
///
/// # Safety
/// `cmd` must be recording outside a render pass, after the direct G-buffer pass; both images
/// live until the frame's fence, `source` at least `extent` in size and of the output's format.
pub unsafe fn record_copy(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    output: vk::Image,
    source: &Image,
    extent: vk::Extent2D,
) {
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags as S;
    let range = crate::gpu::image::color_range(vk::ImageAspectFlags::COLOR);
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let region = vk::ImageCopy::default().src_subresource(layers).dst_subresource(layers).extent(vk::Extent3D {
        width: extent.width,
        height: extent.height,
        depth: 1,
    });
    let sampled = Use::new(S::FRAGMENT_SHADER, vk::AccessFlags::SHADER_READ);
    // SAFETY: guaranteed by the caller.
    unsafe {
        // The previous frame's sampling of the copy before it is written again (its old
        // contents discarded).
        let to_write = Layout { image: source.raw, range, old: L::UNDEFINED, new: L::TRANSFER_DST_OPTIMAL };
        barrier::image(d, cmd, sampled, Use::TRANSFER_WRITE, to_write);
        d.cmd_copy_image(cmd, output, L::TRANSFER_SRC_OPTIMAL, source.raw, L::TRANSFER_DST_OPTIMAL, &[region]);
        let to_read =
            Layout { image: source.raw, range, old: L::TRANSFER_DST_OPTIMAL, new: L::SHADER_READ_ONLY_OPTIMAL };
        barrier::image(d, cmd, Use::TRANSFER_WRITE, sampled, to_read);
    }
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
