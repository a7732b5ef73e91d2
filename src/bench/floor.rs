//! The floor: a render pass that only clears an output-sized sRGB image, then copies it to
//! the host — what any frame of that size costs at least. Frame times are reported as a
//! ratio to it.

use crate::gpu::command::CommandPool;
use crate::gpu::query::TimestampPool;
use crate::gpu::render_pass::{attachment, single_subpass, Framebuffer, RenderPass};
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, GpuResult, Image, ImageDesc};
use crate::render::targets::OUTPUT_FORMAT;
use crate::stats::Summary;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// GPU milliseconds of `frames` clear-and-copy passes at `extent`.
pub fn measure(device: &Arc<Device>, extent: vk::Extent2D, frames: usize) -> GpuResult<Summary> {
    let image = Image::new(
        device,
        &ImageDesc {
            name: "floor image",
            extent,
            format: OUTPUT_FORMAT,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            samples: vk::SampleCountFlags::TYPE_1,
        },
    )?;
    let buffer = Buffer::new(
        device,
        &BufferDesc {
            name: "floor readback",
            size: extent.width as u64 * extent.height as u64 * 4,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        },
    )?;
    let pass = clear_pass(device)?;
    let framebuffer = Framebuffer::new(device, &pass, &[image.view], extent, "floor framebuffer")?;
    let pool = CommandPool::new(device, "floor commands")?;
    let stamps =
        TimestampPool::new(device, 1, 2)?.ok_or_else(|| GpuError::Setup("no GPU timestamps on this device".into()))?;
    let clear = [vk::ClearValue { color: vk::ClearColorValue { float32: [0.1, 0.1, 0.1, 1.0] } }];
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames {
        pool.run_once(|cmd| {
            let d = &device.raw;
            // SAFETY: `cmd` is recording outside a render pass; the queries are reset before
            // they are stamped, and everything used outlives run_once's wait.
            unsafe {
                stamps.reset(cmd, 0);
                stamps.stamp(cmd, 0, 0, vk::PipelineStageFlags::TOP_OF_PIPE);
                let begin = vk::RenderPassBeginInfo::default()
                    .render_pass(pass.raw)
                    .framebuffer(framebuffer.raw)
                    .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                    .clear_values(&clear);
                d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
                d.cmd_end_render_pass(cmd);
                let region = vk::BufferImageCopy::default()
                    .image_subresource(
                        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                    )
                    .image_extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 });
                d.cmd_copy_image_to_buffer(
                    cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.raw,
                    &[region],
                );
                stamps.stamp(cmd, 0, 1, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            }
        })?;
        // The clear and the copy, begin to end.
        times.push(stamps.read_ms(0)?[1]);
    }
    Ok(Summary::of(&times))
}

fn clear_pass(device: &Arc<Device>) -> GpuResult<RenderPass> {
    use vk::{AttachmentLoadOp as Load, AttachmentStoreOp as Store};
    let attachments = [attachment(OUTPUT_FORMAT, Load::CLEAR, Store::STORE, vk::ImageLayout::TRANSFER_SRC_OPTIMAL)];
    let colors = [vk::AttachmentReference { attachment: 0, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL }];
    let dependencies = [
        // Orders the previous iteration's copy (transfer read) before this clear.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE),
        // Orders the clear's writes before the copy to the host.
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
    ];
    single_subpass(device, &attachments, &colors, None, &dependencies, "floor clear pass")
}
