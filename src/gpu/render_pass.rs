//! Render passes and framebuffers: each owns its handle and destroys it in `Drop`.

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct RenderPass {
    pub raw: vk::RenderPass,
    device: Arc<Device>,
}

impl RenderPass {
    /// Creates the pass `info` describes and names it `name` (for the validation messages).
    pub fn new(device: &Arc<Device>, info: &vk::RenderPassCreateInfo<'_>, name: &str) -> GpuResult<Self> {
        // SAFETY: the create info and what it points at outlive the call (the caller's locals).
        let raw = unsafe { device.raw.create_render_pass(info, None) }.ctx("vkCreateRenderPass")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        // SAFETY: dropped after the frames and pipelines using it.
        unsafe { self.device.raw.destroy_render_pass(self.raw, None) };
    }
}

/// A single-sample attachment from UNDEFINED to `final_layout`, its stencil unused.
pub fn attachment(
    format: vk::Format,
    load: vk::AttachmentLoadOp,
    store: vk::AttachmentStoreOp,
    final_layout: vk::ImageLayout,
) -> vk::AttachmentDescription {
    vk::AttachmentDescription::default()
        .format(format)
        .samples(vk::SampleCountFlags::TYPE_1)
        .load_op(load)
        .store_op(store)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(vk::ImageLayout::UNDEFINED)
        .final_layout(final_layout)
}

/// A pass with one graphics subpass writing `colors` (and testing `depth`), ordered after and
/// before the rest of the frame by `dependencies`.
pub fn single_subpass(
    device: &Arc<Device>,
    attachments: &[vk::AttachmentDescription],
    colors: &[vk::AttachmentReference],
    depth: Option<&vk::AttachmentReference>,
    dependencies: &[vk::SubpassDependency],
    name: &str,
) -> GpuResult<RenderPass> {
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(colors);
    if let Some(depth) = depth {
        subpass = subpass.depth_stencil_attachment(depth);
    }
    let subpasses = [subpass];
    let info =
        vk::RenderPassCreateInfo::default().attachments(attachments).subpasses(&subpasses).dependencies(dependencies);
    RenderPass::new(device, &info, name)
}

pub struct Framebuffer {
    pub raw: vk::Framebuffer,
    pub extent: vk::Extent2D,
    /// Its attachments' views, in the pass's order.
    pub views: Vec<vk::ImageView>,
    device: Arc<Device>,
}

impl Framebuffer {
    pub fn new(
        device: &Arc<Device>,
        pass: &RenderPass,
        views: &[vk::ImageView],
        extent: vk::Extent2D,
        name: &str,
    ) -> GpuResult<Self> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(pass.raw)
            .attachments(views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        // SAFETY: the views are live and match the pass's attachments.
        let raw = unsafe { device.raw.create_framebuffer(&info, None) }.ctx("vkCreateFramebuffer")?;
        device.set_name(raw, name);
        Ok(Self { raw, extent, views: views.to_vec(), device: device.clone() })
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: owners drop a framebuffer only after waiting for every frame that used it.
        unsafe { self.device.raw.destroy_framebuffer(self.raw, None) };
    }
}
