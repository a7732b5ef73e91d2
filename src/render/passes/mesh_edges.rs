//! Mesh anti-aliasing's draws (the default with analytic coverage): the edges
//! `render::select::mesh_edges` kept, each made a quad by mesh_edges.vert, mesh_edges.frag
//! blending each pixel it crosses with its neighbour across by the part of its square beyond
//! the edge.
//!
//! The neighbours are read from an image the edges do not write: in a frame with a post pass,
//! its HDR input (the edges are drawn in that pass after each view's draw); after a direct
//! frame, a copy of the output (`Step::CopyOutput`), in a pass of their own that loads it.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::gpu::barrier::{self, Layout, Use};
use crate::gpu::pipeline::GraphicsPipelineDesc;
use crate::gpu::{GpuResult, Image};
use crate::render::frame_data::{vk_rect, FrameData};
use crate::render::pipelines::DescContext;
use crate::render::record::Recording;
use crate::render::select::EdgeDraw;
use crate::shader_interface as si;
use ash::vk;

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

/// Whether the frame draws mesh edges: analytic anti-aliasing in some view, an edge kept.
pub fn wanted(data: &FrameData) -> bool {
    !data.edges.draws.is_empty() && data.views.iter().any(|v| data.analytic_aa(v))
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
