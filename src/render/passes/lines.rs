//! Object-space contour lines' draws (the default `ContourDetector::Geometry`): the segments
//! `render::select::lines` kept, each drawn by lines.vert as a quad of the line width, which
//! lines.frag covers exactly (box filter) and blends over the post pass's output, hidden where
//! the G-buffer holds nearer surfaces on both sides.
//!
//! The segments share the mesh edges' stream (`render::edge_stream`) and layout: they are
//! drawn in the post pass after each view's draw, where the G-buffer's surface is sampled.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::common::settings::RenderSettings;
use crate::gpu::pipeline::GraphicsPipelineDesc;
use crate::gpu::GpuResult;
use crate::render::frame_data::{vk_rect, FrameData};
use crate::render::pipelines::DescContext;
use crate::render::record::Recording;
use crate::shader_interface as si;

/// `supersample`: G-buffer pixels per output pixel (the surface is read at the G-buffer's).
/// `one_sample`: the lines' own truth, coverage by the pixel centre alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LineKey {
    pub supersample: u32,
    pub one_sample: bool,
}

impl LineKey {
    pub fn new(settings: &RenderSettings) -> Self {
        LineKey { supersample: settings.aa.supersample(), one_sample: settings.bench.one_sample_lines }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::Post, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        let (vertex, fragment) = (&c.shaders.lines_vert, &c.shaders.lines_frag);
        let desc = super::shading::full_screen(name, vertex, fragment, c.layouts.mesh_edges, self.target(), c, None);
        let constants =
            vec![(si::SPEC_SUPERSAMPLE, self.supersample), (si::SPEC_LINE_ONE_SAMPLE, u32::from(self.one_sample))];
        GraphicsPipelineDesc { blend: true, constants, ..desc }
    }
}

/// Whether the frame draws object-space lines in some view.
pub fn wanted(data: &FrameData) -> bool {
    !data.edges.lines.is_empty() && data.views.iter().any(|v| drawn_in(data, v))
}

/// Whether `view` gets object-space lines.
fn drawn_in(data: &FrameData, view: &crate::common::view::ViewSetup) -> bool {
    view.contours && data.settings.contour.detector.object_space()
}

/// One step per view with object-space lines, inside the post pass.
pub fn plan(data: &FrameData, plan: &mut FramePlan) {
    if !wanted(data) {
        return;
    }
    let key = PipelineKey::Lines(LineKey::new(&data.settings));
    for (vi, view) in data.views.iter().enumerate().filter(|(_, v)| drawn_in(data, v)) {
        plan.draw(DrawStep::new(key, vi, vk_rect(view.rect), Draw::Lines));
    }
}

/// Draws the frame's line segments, one call per node, six vertices a segment.
///
/// # Safety
/// `r` must be recording inside the post pass with this pass's pipeline and sets bound, the
/// slot's edge stream holding `r.data.edges`.
pub unsafe fn record(r: &Recording<'_>, view: u32) -> GpuResult<()> {
    // SAFETY: guaranteed by the caller.
    unsafe { super::mesh_edges::record_runs(r, view, &r.data.edges.lines) }
}
