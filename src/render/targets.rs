//! The attachments of one render size: the G-buffer (base colour, normal, depth), the HDR
//! colour the shading subpass writes, and (headless) the sRGB output image.

use crate::gpu::{GpuResult, Image, ImageDesc};
use crate::gpu::Device;
use ash::vk;
use std::sync::Arc;

/// Base colour k_d (rgb) and material index (a, exact in half floats up to 2048). Half
/// floats: 8-bit would quantize k_d before lighting.
pub const ALBEDO_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// World normal, octahedral-encoded in two full floats (include/octahedral.glsl): f32
/// precision, which specular with high shininess needs (d/dx x^s = s x^(s-1)), at 8 bytes.
pub const NORMAL_FORMAT: vk::Format = vk::Format::R32G32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The headless output; the hardware does the sRGB encoding on write.
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

pub struct Targets {
    pub extent: vk::Extent2D,
    pub albedo: Image,
    pub normal: Image,
    pub depth: Image,
    pub hdr: Image,
}

impl Targets {
    pub fn new(device: &Arc<Device>, extent: vk::Extent2D) -> GpuResult<Self> {
        let make = |name: &str, format, usage| Image::new(device, &ImageDesc { name, extent, format, usage });
        use vk::ImageUsageFlags as U;
        Ok(Self {
            extent,
            // Only read inside the render pass (input attachment), never stored.
            albedo: make("gbuffer albedo", ALBEDO_FORMAT, U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::TRANSIENT_ATTACHMENT)?,
            normal: make("gbuffer normal", NORMAL_FORMAT, U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::SAMPLED)?,
            depth: make("gbuffer depth", DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT | U::INPUT_ATTACHMENT | U::SAMPLED)?,
            hdr: make("hdr colour", HDR_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED)?,
        })
    }

    /// Bytes per pixel of the attachments (reported by the bench).
    pub fn bytes_per_pixel(&self) -> u64 {
        [&self.albedo, &self.normal, &self.depth, &self.hdr]
            .iter()
            .map(|i| crate::gpu::image::texel_bytes(i.format))
            .sum()
    }
}
