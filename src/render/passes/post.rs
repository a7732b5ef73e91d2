//! The post-process pass, at the output's size, per view: contour lines from neighbouring
//! surface texels (1/z and normal), the box filter of supersampled pixels, FXAA, sRGB output.
//! Skipped by direct frames, whose shading subpass writes the output itself.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::common::settings::{Antialiasing, ContourDetector, RenderSettings};
use crate::gpu::pipeline::GraphicsPipelineDesc;
use crate::gpu::render_pass::{attachment, single_subpass, RenderPass};
use crate::gpu::{Device, GpuResult};
use crate::render::frame_data::{vk_rect, FrameData};
use crate::render::pipelines::DescContext;
use crate::shader_interface as si;
use ash::vk;
use std::sync::Arc;

/// `detector`: the contour detector (`None`: no lines). `wide`: contour lines wider than 1 px.
/// `supersample`: G-buffer pixels per output pixel along each axis, box-filtered.
/// `fxaa`: FXAA 3.11 before the contours (single-sample frames only).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PostKey {
    pub detector: Option<ContourDetector>,
    pub wide: bool,
    pub supersample: u32,
    pub fxaa: bool,
}

impl PostKey {
    /// The pipeline for a view with or without contours.
    pub fn new(settings: &RenderSettings, contours: bool) -> Self {
        // Object-space lines are drawn after it (`passes::lines`).
        let detector = contours.then_some(settings.contour.detector).filter(|d| !d.object_space());
        let wide = detector.is_some() && settings.contour.width.clamp(1, 8) > 1;
        // Contour lines are drawn over the silhouettes FXAA would blend: it would only smear
        // the surface and background beside them, so a view with contours keeps its single
        // sample.
        let fxaa = settings.aa == Antialiasing::Fxaa && detector.is_none();
        PostKey { detector, wide, supersample: settings.aa.supersample(), fxaa }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::Post, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        let detector = match self.detector {
            None => si::DETECTOR_NONE,
            Some(ContourDetector::DepthNormal | ContourDetector::Geometry) => si::DETECTOR_DEPTH_NORMAL,
            Some(ContourDetector::AbsoluteDepth) => si::DETECTOR_ABSOLUTE_DEPTH,
        };
        let constants = vec![
            (si::SPEC_DETECTOR, detector),
            (si::SPEC_WIDE, self.wide as u32),
            (si::SPEC_SUPERSAMPLE, self.supersample),
            (si::SPEC_FXAA, self.fxaa as u32),
            (si::SPEC_BACKGROUND_LOADED, c.passes.copied_background as u32),
        ];
        let (vertex, fragment) = (&c.shaders.fullscreen, &c.shaders.post);
        let desc = super::shading::full_screen(name, vertex, fragment, c.layouts.post, self.target(), c, None);
        GraphicsPipelineDesc { constants, ..desc }
    }
}

/// The post pass's draws (a frame that is not direct): one per view, at the output's size.
pub fn plan(data: &FrameData, plan: &mut FramePlan) {
    for (vi, view) in data.views.iter().enumerate() {
        let key = PipelineKey::Post(PostKey::new(&data.settings, view.contours));
        plan.draw(DrawStep::new(key, vi, vk_rect(view.rect), Draw::FullScreen));
    }
}

/// The post-process pass: one subpass writing the final sRGB image. `present` selects the
/// swapchain's final layout; otherwise the image is left ready for a copy to the host.
///
/// `loaded`: the pass loads the background the frame copied into the image (in
/// TRANSFER_DST_OPTIMAL at its start), and post.frag leaves the pixels that show only
/// background as they are (`SPEC_BACKGROUND_LOADED`); else it writes every pixel.
/// `after_copy`: instead, the mesh edge pass's twin (compatible with this one, so it uses its
/// framebuffers), which loads the output a direct frame left in TRANSFER_SRC_OPTIMAL for its
/// copy (`passes::mesh_edges`).
pub fn render_pass(
    device: &Arc<Device>,
    format: vk::Format,
    present: bool,
    loaded: bool,
    after_copy: bool,
) -> GpuResult<RenderPass> {
    use vk::AccessFlags as A;
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags as S;
    let final_layout = if present { L::PRESENT_SRC_KHR } else { L::TRANSFER_SRC_OPTIMAL };
    let output = match (loaded, after_copy) {
        (_, true) => attachment(format, vk::AttachmentLoadOp::LOAD, vk::AttachmentStoreOp::STORE, final_layout)
            .initial_layout(L::TRANSFER_SRC_OPTIMAL),
        (true, false) => attachment(format, vk::AttachmentLoadOp::LOAD, vk::AttachmentStoreOp::STORE, final_layout)
            .initial_layout(L::TRANSFER_DST_OPTIMAL),
        (false, false) => {
            attachment(format, vk::AttachmentLoadOp::DONT_CARE, vk::AttachmentStoreOp::STORE, final_layout)
        }
    };
    let attachments = [output];
    let colors = [vk::AttachmentReference { attachment: 0, layout: L::COLOR_ATTACHMENT_OPTIMAL }];
    let (after_stage, after_access) = if present {
        // Presentation waits on a semaphore, which orders everything before it.
        (S::COLOR_ATTACHMENT_OUTPUT, A::empty())
    } else {
        (S::TRANSFER, A::TRANSFER_READ)
    };
    let dependencies = [
        // Orders the last use of the output image (the previous frame's copy to the host, or
        // the acquire semaphore's wait at COLOR_ATTACHMENT_OUTPUT) before this pass's layout
        // transition and colour writes; loaded: the copy of the background into it (transfer
        // writes) before its load (colour attachment reads) and the writes over it. After a
        // copy: the copy's reads (transfer) before the transition, load and writes.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT | S::TRANSFER)
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(if loaded { A::TRANSFER_WRITE } else { A::empty() })
            // (The read for the load, which the mesh edge pass always makes: the two passes'
            // dependencies must be the same to be compatible.)
            .dst_access_mask(A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ),
        // Orders the colour writes before the copy to the host (headless) or the present.
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(after_stage)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(after_access),
    ];
    let name = if after_copy { "mesh edge pass" } else { "post-process pass" };
    single_subpass(device, &attachments, &colors, None, &dependencies, name)
}
