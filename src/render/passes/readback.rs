//! The output image's copy to a host-visible buffer, after the passes that wrote it.

use crate::gpu::barrier::{self, Layout, Use};
use crate::gpu::Buffer;
use ash::vk;

/// Copies the output image to a host-visible buffer after the post-process pass.
pub struct Readback<'a> {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    /// The layout the post-process pass leaves the image in (TRANSFER_SRC_OPTIMAL headless,
    /// PRESENT_SRC_KHR for a swapchain image, which is moved to TRANSFER_SRC and back).
    pub layout: vk::ImageLayout,
    pub buffer: &'a Buffer,
}

/// Copies the output image into the readback buffer.
///
/// # Safety
/// `cmd` must be recording outside a render pass, after the post pass wrote `rb.image`.
pub unsafe fn record(d: &ash::Device, cmd: vk::CommandBuffer, rb: &Readback<'_>) {
    let range = crate::gpu::image::color_range(vk::ImageAspectFlags::COLOR);
    let transfer_src = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let layout = |old, new| Layout { image: rb.image, range, old, new };
    let moved = rb.layout != transfer_src;
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let extent = vk::Extent3D { width: rb.extent.width, height: rb.extent.height, depth: 1 };
    let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(extent);
    use vk::{AccessFlags as A, PipelineStageFlags as S};
    // SAFETY: guaranteed by the caller; image and buffer outlive the frame.
    unsafe {
        if moved {
            // Orders the post pass's colour writes (made available by its outgoing
            // dependency) before the layout change to TRANSFER_SRC and the copy.
            let written = Use::new(S::COLOR_ATTACHMENT_OUTPUT, A::empty());
            barrier::image(d, cmd, written, Use::TRANSFER_READ, layout(rb.layout, transfer_src));
        }
        // Headless: the post pass left the image in TRANSFER_SRC_OPTIMAL, its writes ordered
        // before this copy by the pass's outgoing dependency.
        d.cmd_copy_image_to_buffer(cmd, rb.image, transfer_src, rb.buffer.raw, &[region]);
        if moved {
            // Orders the copy's read before the transition back for presentation.
            let copied = Use::new(S::TRANSFER, A::empty());
            barrier::image(d, cmd, copied, Use::new(S::BOTTOM_OF_PIPE, A::empty()), layout(transfer_src, rb.layout));
        }
        // Orders the copy's writes before the host reads the buffer after the fence.
        barrier::memory(d, cmd, Use::TRANSFER_WRITE, Use::HOST_READ);
    }
}
