//! The frame's background, copied in rather than drawn: the vertical gradient as the output
//! image's bytes, filled on the CPU when its colours, size or rows change, and copied into the
//! output image before the frame's passes. The pass that writes the output loads it: a direct
//! frame's shading subpass writes the covered pixels over it, the post pass leaves the pixels
//! that show only background (post.frag's `BACKGROUND_LOADED`). Drawn instead, as a
//! full-screen triangle behind a depth test that passes the uncovered pixels, it costs a CPU
//! rasterizer the test and the gradient's sRGB encoding at every pixel (most of an empty
//! frame's work; docs/methods.md has the measurement); the copy is a memcpy,
//! and its bytes are exactly encoded (lavapipe's encoder is a level off on some rows, which
//! FLIP sees on a smooth gradient). Where the output images take no copies (no TRANSFER_DST
//! usage) or have a format this does not encode, the background pipeline and the post pass
//! draw it (`Passes::copied_background`).

use super::uniforms::FrameUniform;
use crate::gpu::barrier::{self, Layout, Use};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Whether the background of an output image in `format` can be copied in: 8-bit sRGB
/// formats whose bytes this module writes.
pub fn encodes(format: vk::Format) -> bool {
    matches!(format, vk::Format::R8G8B8A8_SRGB | vk::Format::B8G8R8A8_SRGB)
}

/// What the gradient's bytes depend on: the output's size and format, the two colours and the
/// rows of the full image the output shows (a tile's first row, the full height).
#[derive(Clone, Copy, PartialEq)]
struct Key {
    extent: (u32, u32),
    top: [f32; 3],
    bottom: [f32; 3],
    first_row: f32,
    inverse_height: f32,
    /// G-buffer rows per output row (the gradient is the G-buffer's: `frame.extent`).
    supersample: u32,
}

/// One staging buffer per frame slot (a slot's copy may still be reading its buffer while
/// the next slot's frame is built), each with the gradient it holds; made by the slot's first
/// `prepare`.
pub struct BackgroundCopy {
    slots: Vec<Option<(Buffer, Key)>>,
    format: vk::Format,
    device: Arc<Device>,
}

impl BackgroundCopy {
    pub fn new(device: &Arc<Device>, format: vk::Format) -> Self {
        Self { slots: (0..FRAMES_IN_FLIGHT).map(|_| None).collect(), format, device: device.clone() }
    }

    /// Makes slot `slot`'s buffer hold the background of `frame` (its colours and rows, as
    /// `frame.glsl`'s `background_at` reads them in G-buffer rows, `supersample` of them per
    /// output row) at the output's `extent`.
    ///
    /// # Safety
    /// Slot `slot`'s fence must have signalled: no copy of its buffer is pending.
    pub unsafe fn prepare(
        &mut self,
        slot: usize,
        frame: &FrameUniform,
        extent: vk::Extent2D,
        supersample: u32,
    ) -> GpuResult<()> {
        let rgb = |c: [f32; 4]| [c[0], c[1], c[2]];
        let key = Key {
            extent: (extent.width, extent.height),
            top: rgb(frame.background_top),
            bottom: rgb(frame.background_bottom),
            first_row: frame.options[1],
            inverse_height: frame.extent[3],
            supersample: supersample.max(1),
        };
        let bytes = extent.width as usize * extent.height as usize * 4;
        let held = self.slots[slot].take();
        let mut buffer = match held {
            Some((buffer, held)) if held == key => {
                self.slots[slot] = Some((buffer, held));
                return Ok(());
            }
            Some((buffer, _)) if buffer.size as usize >= bytes => buffer,
            _ => staging(&self.device, slot, bytes)?,
        };
        let mapped = buffer.mapped_mut()?;
        let row_bytes = extent.width as usize * 4;
        for (y, row) in mapped[..bytes].chunks_exact_mut(row_bytes).enumerate() {
            let texel = texel(&key, self.format, y);
            for px in row.chunks_exact_mut(4) {
                px.copy_from_slice(&texel);
            }
        }
        self.slots[slot] = Some((buffer, key));
        Ok(())
    }

    /// Records the copy of slot `slot`'s background into `image` (the output, of the extent
    /// [`prepare`](Self::prepare) was given), leaving it in TRANSFER_DST_OPTIMAL, the initial
    /// layout of the passes that load it.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass, after `prepare` for this slot; `image`
    /// must have TRANSFER_DST usage and outlive the frame.
    pub unsafe fn record(&self, cmd: vk::CommandBuffer, slot: usize, image: vk::Image) {
        let d = &self.device.raw;
        let Some(Some((buffer, key))) = self.slots.get(slot) else { return };
        let extent = vk::Extent2D { width: key.extent.0, height: key.extent.1 };
        let range = crate::gpu::image::color_range(vk::ImageAspectFlags::COLOR);
        let to_transfer =
            Layout { image, range, old: vk::ImageLayout::UNDEFINED, new: vk::ImageLayout::TRANSFER_DST_OPTIMAL };
        let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
        let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        });
        use vk::PipelineStageFlags as S;
        // SAFETY: guaranteed by the caller; the buffer lives in this slot until its fence.
        unsafe {
            // Orders the image's last use — an earlier frame's colour writes and its copy to
            // the host (transfer), or for a swapchain image the acquire semaphore's wait,
            // which the viewer places at both stages — before the transition and the copy.
            // Its old contents are discarded (UNDEFINED): every pixel is written here.
            let last_use = Use::new(S::COLOR_ATTACHMENT_OUTPUT | S::TRANSFER, vk::AccessFlags::COLOR_ATTACHMENT_WRITE);
            barrier::image(d, cmd, last_use, Use::TRANSFER_WRITE, to_transfer);
            d.cmd_copy_buffer_to_image(cmd, buffer.raw, image, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &[region]);
        }
    }
}

/// Output row `y`'s texel: `background_at` at the row's pixel centre (in G-buffer rows: the
/// mean of a supersampled pixel's rows, the gradient being linear), clamped, sRGB-encoded, in
/// `format`'s byte order.
fn texel(key: &Key, format: vk::Format, y: usize) -> [u8; 4] {
    let t = ((y as f32 + 0.5) * key.supersample as f32 + key.first_row) * key.inverse_height;
    let linear = |i: usize| (key.top[i] * (1.0 - t) + key.bottom[i] * t) as f64;
    // The reference's encoding (clamped, rounded to the nearest level).
    let [r, g, b, _] = crate::common::color::to_srgb8(glam::DVec3::new(linear(0), linear(1), linear(2)));
    match format {
        vk::Format::B8G8R8A8_SRGB => [b, g, r, 255],
        _ => [r, g, b, 255],
    }
}

/// A host-visible buffer of `bytes` the copies read.
fn staging(device: &Arc<Device>, slot: usize, bytes: usize) -> GpuResult<Buffer> {
    Buffer::new(
        device,
        &BufferDesc {
            name: &format!("frame {slot} background"),
            size: bytes as u64,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        },
    )
}
