//! The G-buffer pass and its twins — MSAA 4×, and both writing the output image directly for
//! frames the post pass has nothing to do for — with the clear values a frame begins them
//! with; and [`Passes`], every render pass a renderer records into. Every subpass dependency
//! says what it orders.

use super::PassId;
use crate::gpu::render_pass::{attachment, RenderPass};
use crate::gpu::{Device, GpuResult};
use crate::render::targets::{
    sample_flags, ALBEDO_FORMAT, DEPTH_FORMAT, HDR_FORMAT, MATERIAL_FORMAT, SURFACE_FORMAT, SURFACE_MS_FORMAT,
};
use crate::shader_interface as si;
use ash::vk;
use std::sync::Arc;

/// Every render pass a renderer records into (pipelines are made for them).
pub struct Passes {
    pub gbuffer: RenderPass,
    /// MSAA 4×'s G-buffer pass (4-sample targets).
    pub gbuffer_ms: RenderPass,
    /// The G-buffer pass writing the output image itself, for frames the post pass has
    /// nothing to do for (`FrameData::direct`), and MSAA's.
    pub direct: RenderPass,
    pub direct_ms: RenderPass,
    /// The direct pass of frames mesh anti-aliasing follows (`PassId::DirectKeep`).
    pub direct_keep: RenderPass,
    pub post: RenderPass,
    /// Mesh anti-aliasing's pass after a direct frame (`passes::mesh_edges`).
    pub edges: RenderPass,
    /// Each shadow map layer's depth pass (`passes::shadow`).
    pub shadow: RenderPass,
    /// The direct passes and the post pass load the output image, into which the frame
    /// copied its background (`render::background`), instead of drawing the background.
    pub copied_background: bool,
}

impl Passes {
    /// `format`: the output image's; `present`: whether it is presented; `copied_background`:
    /// whether frames copy their background into it (it takes copies, and
    /// `background::encodes` its format).
    pub fn new(device: &Arc<Device>, format: vk::Format, present: bool, copied_background: bool) -> GpuResult<Self> {
        let direct = Direct { format, present, loaded: copied_background, keep: false };
        Ok(Self {
            gbuffer: gbuffer(device)?,
            gbuffer_ms: gbuffer_ms(device)?,
            direct: gbuffer_direct(device, direct)?,
            direct_ms: gbuffer_direct_ms(device, direct)?,
            direct_keep: gbuffer_direct(device, Direct { keep: true, ..direct })?,
            post: super::post::render_pass(device, format, present, copied_background, false)?,
            edges: super::post::render_pass(device, format, present, copied_background, true)?,
            shadow: super::shadow::render_pass(device)?,
            copied_background,
        })
    }

    /// The render pass `pass` names.
    pub fn of(&self, pass: PassId) -> &RenderPass {
        match pass {
            PassId::GBuffer { direct, msaa } => self.gbuffer_for(direct, msaa),
            PassId::DirectKeep => &self.direct_keep,
            PassId::Post => &self.post,
            PassId::Edges => &self.edges,
            PassId::Shadow { .. } => &self.shadow,
        }
    }

    /// The G-buffer pass writing the output image (`direct`) or HDR for the post pass, with
    /// 4-sample targets (`msaa`) or 1-sample ones.
    pub fn gbuffer_for(&self, direct: bool, msaa: bool) -> &RenderPass {
        match (direct, msaa) {
            (true, true) => &self.direct_ms,
            (true, false) => &self.direct,
            (false, true) => &self.gbuffer_ms,
            (false, false) => &self.gbuffer,
        }
    }
}

/// Attachment indices of the G-buffer pass.
pub const ALBEDO: u32 = 0;
pub const SURFACE: u32 = 1;
pub const DEPTH: u32 = 2;
pub const HDR: u32 = 3;
/// MSAA pass only: the single-sample surface the shading subpass writes for the post pass
/// (attachment `SURFACE` is then the 4-sample one).
pub const SURFACE_SINGLE: u32 = 4;
/// MSAA pass only: the edge mask, a 1-sample depth the shading subpass writes and tests.
pub const MASK: u32 = 5;

/// The material texel (metalness, roughness, occlusion, emission from a material's textures;
/// `targets::MATERIAL_FORMAT`), last: 4, or MSAA's 6. Written by the draws whose material reads
/// them per texel (the others leave it alone) and read by the shading subpass where the frame
/// has such a draw; never leaves the pass.
/// The geometry subpass's colour output (fragment location) of the material texel.
pub const MATERIAL_OUTPUT: u32 = 2;

pub const fn material(msaa: bool) -> u32 {
    if msaa {
        6
    } else {
        4
    }
}

use vk::AccessFlags as A;
use vk::ImageLayout as L;
use vk::PipelineStageFlags as S;

/// The G-buffer pass: subpass 0 rasterizes geometry into base colour, surface (normal and
/// 1/z) and depth;
/// subpass 1 shades each pixel from them (input attachments) into HDR colour.
pub fn gbuffer(device: &Arc<Device>) -> GpuResult<RenderPass> {
    gbuffer_into(device, None, 1)
}

/// The G-buffer pass of MSAA 4×: base colour, surface (`SURFACE_MS_FORMAT`) and depth have 4
/// samples and never leave the pass; subpass 1 reads all four of a pixel (`subpassInputMS`)
/// and writes the 1-sample HDR target and the 1-sample surface (`SURFACE_SINGLE`: the surface
/// most of a pixel's samples hold, for the post pass's contour detector). Its depth attachment is the edge mask (`MASK`, one
/// sample: a subpass's colour and depth attachments share one sample count): its first draw
/// classifies each pixel, the next two shade the pixels of one class each (`shade.frag`).
pub fn gbuffer_ms(device: &Arc<Device>) -> GpuResult<RenderPass> {
    gbuffer_into(device, None, 4)
}

/// The G-buffer pass of a frame whose post-process pass would do nothing (no contour lines, no
/// anti-aliasing): subpass 1 writes the shaded pixels straight into the output image (left
/// for presentation when `present`, else for the copy to the host) over the background — loaded,
/// copied in before the pass, or drawn by subpass 1 — so there is no HDR target and no post pass.
pub fn gbuffer_direct(device: &Arc<Device>, direct: Direct) -> GpuResult<RenderPass> {
    gbuffer_into(device, Some(direct), 1)
}

/// The output image of a direct pass: its format, whether it is presented (else copied to the
/// host), and whether the pass loads it (the background copied in: in TRANSFER_DST_OPTIMAL
/// at the pass's start) or writes every pixel itself.
#[derive(Clone, Copy)]
pub struct Direct {
    pub format: vk::Format,
    pub present: bool,
    pub loaded: bool,
    /// Mesh anti-aliasing follows (`PassId::DirectKeep`): the surface target is cleared and
    /// kept for it, and the output left for a copy (TRANSFER_SRC_OPTIMAL).
    pub keep: bool,
}

/// MSAA 4×'s direct pass: as [`gbuffer_ms`] with the output image as attachment 3 (its shading
/// draws put the background behind an edge's uncovered samples, a background draw fills the
/// pixels no sample covers); the single-sample surface is written but not kept.
pub fn gbuffer_direct_ms(device: &Arc<Device>, direct: Direct) -> GpuResult<RenderPass> {
    gbuffer_into(device, Some(direct), 4)
}

fn gbuffer_into(device: &Arc<Device>, direct: Option<Direct>, samples: u32) -> GpuResult<RenderPass> {
    use vk::AttachmentLoadOp as Load;
    use vk::AttachmentStoreOp as Store;
    // Attachment 3: HDR colour for the post pass, or the output image itself. Every output
    // pixel is written (shaded or background), or, loaded, holds the copied background where
    // the shading writes nothing: its old contents are never needed.
    let colour = match direct {
        None => attachment(HDR_FORMAT, Load::CLEAR, Store::STORE, L::SHADER_READ_ONLY_OPTIMAL),
        Some(Direct { format, present, loaded, keep }) => {
            let final_layout = if present && !keep { L::PRESENT_SRC_KHR } else { L::TRANSFER_SRC_OPTIMAL };
            match loaded {
                true => {
                    attachment(format, Load::LOAD, Store::STORE, final_layout).initial_layout(L::TRANSFER_DST_OPTIMAL)
                }
                false => attachment(format, Load::DONT_CARE, Store::STORE, final_layout),
            }
        }
    };
    let loaded = direct.is_some_and(|d| d.loaded);
    let (ms, msaa) = (sample_flags(samples), samples > 1);
    // Cleared: 1/z = 0 marks the pixels no surface covers, for the contour detector; the
    // 4-sample one is cleared for the shading subpass and not stored.
    // Direct: no post pass reads it and the shading subpass reads covered pixels only, so it
    // is neither cleared nor stored.
    // Kept for mesh anti-aliasing (`Direct::keep`), as for the post pass.
    let surface = match (msaa, direct.is_some_and(|d| !d.keep)) {
        (true, _) => {
            attachment(SURFACE_MS_FORMAT, Load::CLEAR, Store::DONT_CARE, L::SHADER_READ_ONLY_OPTIMAL).samples(ms)
        }
        (false, true) => attachment(SURFACE_FORMAT, Load::DONT_CARE, Store::DONT_CARE, L::SHADER_READ_ONLY_OPTIMAL),
        (false, false) => attachment(SURFACE_FORMAT, Load::CLEAR, Store::STORE, L::SHADER_READ_ONLY_OPTIMAL),
    };
    let mut attachments = vec![
        attachment(ALBEDO_FORMAT, Load::DONT_CARE, Store::DONT_CARE, L::SHADER_READ_ONLY_OPTIMAL).samples(ms),
        surface,
        // Only this pass uses depth (the geometry subpass's tests and the shading subpass's
        // read-only test that picks covered pixels); the post pass gets 1/z from the surface.
        attachment(DEPTH_FORMAT, Load::CLEAR, Store::DONT_CARE, L::DEPTH_STENCIL_READ_ONLY_OPTIMAL).samples(ms),
        // HDR: cleared to alpha 0; the shading subpass writes the covered pixels with alpha
        // 1, so the post pass knows the background from the one texel it reads anyway.
        colour,
    ];
    if msaa {
        let (load, store) =
            if direct.is_some() { (Load::DONT_CARE, Store::DONT_CARE) } else { (Load::CLEAR, Store::STORE) };
        attachments.push(attachment(SURFACE_FORMAT, load, store, L::SHADER_READ_ONLY_OPTIMAL));
        // Cleared to MSAA_MASK_CLEAR: no shading draw passes where the classifier wrote nothing.
        attachments.push(attachment(DEPTH_FORMAT, Load::CLEAR, Store::DONT_CARE, L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL));
    }
    // Read only where a draw wrote it (its material's texels): never cleared nor stored.
    attachments
        .push(attachment(MATERIAL_FORMAT, Load::DONT_CARE, Store::DONT_CARE, L::SHADER_READ_ONLY_OPTIMAL).samples(ms));
    let material = material(msaa);
    let geometry_colors = [
        vk::AttachmentReference { attachment: ALBEDO, layout: L::COLOR_ATTACHMENT_OPTIMAL },
        vk::AttachmentReference { attachment: SURFACE, layout: L::COLOR_ATTACHMENT_OPTIMAL },
        vk::AttachmentReference { attachment: material, layout: L::COLOR_ATTACHMENT_OPTIMAL },
    ];
    let geometry_depth = vk::AttachmentReference { attachment: DEPTH, layout: L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL };
    let shading_inputs = [
        vk::AttachmentReference { attachment: ALBEDO, layout: L::SHADER_READ_ONLY_OPTIMAL },
        vk::AttachmentReference { attachment: SURFACE, layout: L::SHADER_READ_ONLY_OPTIMAL },
        vk::AttachmentReference { attachment: material, layout: L::SHADER_READ_ONLY_OPTIMAL },
    ];
    let shading_colors = [
        vk::AttachmentReference { attachment: HDR, layout: L::COLOR_ATTACHMENT_OPTIMAL },
        vk::AttachmentReference { attachment: SURFACE_SINGLE, layout: L::COLOR_ATTACHMENT_OPTIMAL },
    ];
    // Read-only depth test in the shading subpass: picks covered vs background pixels
    // before any shading runs.
    let shading_depth = vk::AttachmentReference { attachment: DEPTH, layout: L::DEPTH_STENCIL_READ_ONLY_OPTIMAL };
    let mask = vk::AttachmentReference { attachment: MASK, layout: L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL };
    let shading = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .input_attachments(&shading_inputs)
        .color_attachments(&shading_colors[..if msaa { 2 } else { 1 }]);
    let subpasses = [
        vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&geometry_colors)
            .depth_stencil_attachment(&geometry_depth),
        // Multisampled: the edge mask (see gbuffer_ms).
        shading.depth_stencil_attachment(if msaa { &mask } else { &shading_depth }),
    ];
    let dependencies = [
        // Orders the previous frame's post-process reads of the surface target (sampled in its
        // fragment shader) before this frame's clears and writes of it (write-after-read),
        // and covers the layout transitions from UNDEFINED.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(S::FRAGMENT_SHADER)
            .dst_stage_mask(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS | S::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::empty())
            .dst_access_mask(
                A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
            ),
        // Orders the previous frame's post-process reads of HDR (fragment shader) and its
        // shading writes before this frame's HDR layout transition and writes in subpass 1
        // (MSAA: and the single-sample surface's clear and writes, read by that post pass;
        // and the previous frame's edge-mask tests and writes before this frame's clear of it).
        // Direct: the output image's last use — the acquire semaphore's wait (at colour
        // output), the previous copy to the host (transfer) — before its transition and writes;
        // loaded: the copy of the background into it (transfer writes) before its load
        // (colour attachment reads) and the writes over it.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(1)
            .src_stage_mask(
                S::COLOR_ATTACHMENT_OUTPUT
                    | S::FRAGMENT_SHADER
                    | S::TRANSFER
                    | S::EARLY_FRAGMENT_TESTS
                    | S::LATE_FRAGMENT_TESTS,
            )
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT | S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .src_access_mask(
                A::COLOR_ATTACHMENT_WRITE
                    | A::DEPTH_STENCIL_ATTACHMENT_WRITE
                    | if loaded { A::TRANSFER_WRITE } else { A::empty() },
            )
            .dst_access_mask(
                A::COLOR_ATTACHMENT_WRITE
                    | A::DEPTH_STENCIL_ATTACHMENT_WRITE
                    | A::DEPTH_STENCIL_ATTACHMENT_READ
                    | if loaded { A::COLOR_ATTACHMENT_READ } else { A::empty() },
            ),
        // Orders subpass 0's writes of base colour, surface and depth before subpass 1 reads
        // them as input attachments and tests against depth, at the same pixel (BY_REGION).
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(1)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT | S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .dst_stage_mask(S::FRAGMENT_SHADER | S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_WRITE)
            .dst_access_mask(A::INPUT_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_READ)
            .dependency_flags(vk::DependencyFlags::BY_REGION),
        // Orders the shading subpass's HDR writes, and the store operations of the surface
        // target and depth (which happen at the end of subpass 1, their last use), before the
        // post-process pass samples HDR and the surface at neighbouring pixels: not BY_REGION.
        // Direct: the output's writes before the copy to the host, the panel's pass (colour
        // output) or the present (which waits on a semaphore).
        vk::SubpassDependency::default()
            .src_subpass(1)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT | S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .dst_stage_mask(S::FRAGMENT_SHADER | S::TRANSFER | S::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_WRITE)
            .dst_access_mask(A::SHADER_READ | A::TRANSFER_READ | A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE),
    ];
    let info =
        vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses).dependencies(&dependencies);
    let name = match (direct.is_some(), samples > 1) {
        (true, false) if direct.is_some_and(|d| d.keep) => "G-buffer pass (direct output, surface kept)",
        (true, true) => "G-buffer pass (MSAA 4x, direct output)",
        (true, false) => "G-buffer pass (direct output)",
        (false, true) => "G-buffer pass (MSAA 4x)",
        (false, false) => "G-buffer pass",
    };
    RenderPass::new(device, &info, name)
}

/// The clear values of a G-buffer pass with `attachments` attachments (5, or MSAA's 7; the
/// material texel, last, is not cleared).
pub fn clears(reversed_z: bool, attachments: usize) -> Vec<vk::ClearValue> {
    let depth = if reversed_z { 0.0 } else { 1.0 };
    let clears = [
        vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }, // not loaded
        vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
        vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth, stencil: 0 } },
        vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } },
        // MSAA: the single-sample surface (SURFACE_SINGLE) and the edge mask.
        vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
        vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: si::MSAA_MASK_CLEAR, stencil: 0 } },
    ];
    clears[..attachments.min(clears.len())].to_vec()
}
