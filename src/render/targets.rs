//! The attachments of one render size: the G-buffer (base colour, surface, depth) and the HDR
//! colour the shading subpass writes; and the format of the headless output image, which
//! `headless.rs` owns (a swapchain brings its own).

use crate::gpu::{Device, GpuResult, Image, ImageDesc};
use ash::vk;
use std::sync::Arc;

/// Base colour k_d (rgb, sRGB-encoded 8 bits: a step below half an output step at any
/// lighting up to 1) and material index (linear alpha, index / 255); include/albedo.glsl.
pub const ALBEDO_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// The surface target (include/surface.glsl): x the world normal, octahedral as two snorm16
/// (angular error < 5e-5 rad: under 0.5/255 of specular even at shininess 10,000); y 1/z_view
/// as f32, 0 where nothing was drawn. The contour detector reads a neighbour's normal and
/// depth in one fetch.
pub const SURFACE_FORMAT: vk::Format = vk::Format::R32G32_UINT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The headless output; the hardware does the sRGB encoding on write.
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

pub struct Targets {
    pub extent: vk::Extent2D,
    pub albedo: Image,
    pub surface: Image,
    pub depth: Image,
    /// HDR colour for the post pass; `None` while every frame has gone through the direct
    /// pass (`FrameData::direct`), which writes the output image instead.
    pub hdr: Option<Image>,
}

impl Targets {
    pub fn new(device: &Arc<Device>, extent: vk::Extent2D, hdr: bool) -> GpuResult<Self> {
        let make = |name: &str, format, usage| Image::new(device, &ImageDesc { name, extent, format, usage });
        use vk::ImageUsageFlags as U;
        Ok(Self {
            extent,
            // Only read inside the render pass (input attachment), never stored.
            albedo: make(
                "gbuffer albedo",
                ALBEDO_FORMAT,
                U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
            )?,
            surface: make("gbuffer surface", SURFACE_FORMAT, U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::SAMPLED)?,
            // Only depth-tested inside the render pass; shaders read 1/z from the surface.
            depth: make("gbuffer depth", DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT | U::TRANSIENT_ATTACHMENT)?,
            hdr: match hdr {
                true => Some(make("hdr colour", HDR_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED)?),
                false => None,
            },
        })
    }

    /// Bytes per pixel of the attachments a frame uses: with the post pass's HDR target or
    /// without it (a direct frame). Reported by the bench.
    pub fn bytes_per_pixel_of(post: bool) -> u64 {
        use crate::gpu::image::texel_bytes;
        let gbuffer = texel_bytes(ALBEDO_FORMAT) + texel_bytes(SURFACE_FORMAT) + texel_bytes(DEPTH_FORMAT);
        gbuffer + if post { texel_bytes(HDR_FORMAT) } else { 0 }
    }
}
