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
/// The surface target of a multisampled G-buffer (MSAA 4×; include/surface.glsl,
/// `SURFACE_FLOAT`): xy the octahedral normal, z 1/z_view, as f32. Drivers need not
/// multisample integer colour attachments (lavapipe's `framebufferIntegerColorSampleCounts`
/// is 1 only), so not the packed RG32UI.
pub const SURFACE_MS_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// The material texel (`passes::gbuffer::material`, include/material_texel.glsl): x the
/// roughness (10 bits), metalness and occlusion (7 bits each), y the emissive texel's sRGB
/// bytes, each an integer under 2²⁴ and so exact in f32. A float format: every driver
/// multisamples it (integer ones need not be).
pub const MATERIAL_FORMAT: vk::Format = vk::Format::R32G32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The headless output; the hardware does the sRGB encoding on write.
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

pub struct Targets {
    pub extent: vk::Extent2D,
    /// Samples per pixel of the G-buffer (base colour, surface, depth): 1, or 4 for MSAA.
    /// The HDR target always has one: the shading subpass resolves as it shades.
    pub samples: u32,
    pub albedo: Image,
    /// The material texel (`MATERIAL_FORMAT`), as many samples as the albedo.
    pub material: Image,
    /// Single-sample (RG32UI): what the post pass reads. With MSAA the shading subpass writes it:
    /// per pixel the surface most of its samples hold.
    pub surface: Image,
    /// MSAA only: the 4-sample surface (`SURFACE_MS_FORMAT`) the geometry subpass writes and the
    /// shading subpass reads; never leaves the pass.
    pub surface_ms: Option<Image>,
    /// MSAA only: the shading subpass's edge mask (1-sample depth, `renderpass::MASK`).
    pub mask: Option<Image>,
    pub depth: Image,
    /// HDR colour for the post pass; `None` while every frame has gone through the direct
    /// pass (`FrameData::direct`), which writes the output image instead.
    pub hdr: Option<Image>,
    /// The copy of the output a direct frame's mesh edges read (`passes::mesh_edges`), in the
    /// output's format; `None` until a frame needs it.
    pub edge_source: Option<Image>,
}

impl Targets {
    /// `edge_source`: the output format, for a target to copy the output into.
    pub fn new(
        device: &Arc<Device>,
        extent: vk::Extent2D,
        hdr: bool,
        samples: u32,
        edge_source: Option<vk::Format>,
    ) -> GpuResult<Self> {
        let ms = sample_flags(samples);
        let make_ms = |name: &str, format, usage, samples| {
            Image::new(device, &ImageDesc { name, extent, format, usage, samples })
        };
        let make = |name: &str, format, usage| make_ms(name, format, usage, ms);
        use vk::ImageUsageFlags as U;
        Ok(Self {
            extent,
            samples,
            // Only read inside the render pass (input attachment), never stored.
            albedo: make(
                "gbuffer albedo",
                ALBEDO_FORMAT,
                U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
            )?,
            material: make(
                "gbuffer material texel",
                MATERIAL_FORMAT,
                U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
            )?,
            surface: make_ms(
                "gbuffer surface",
                SURFACE_FORMAT,
                U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::SAMPLED,
                sample_flags(1),
            )?,
            surface_ms: match samples > 1 {
                true => Some(make(
                    "gbuffer surface (4 samples)",
                    SURFACE_MS_FORMAT,
                    U::COLOR_ATTACHMENT | U::INPUT_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
                )?),
                false => None,
            },
            mask: match samples > 1 {
                true => Some(make_ms(
                    "msaa edge mask",
                    DEPTH_FORMAT,
                    U::DEPTH_STENCIL_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
                    sample_flags(1),
                )?),
                false => None,
            },
            // Only depth-tested inside the render pass; shaders read 1/z from the surface.
            depth: make("gbuffer depth", DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT | U::TRANSIENT_ATTACHMENT)?,
            hdr: match hdr {
                true => Some(make_ms("hdr colour", HDR_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED, sample_flags(1))?),
                false => None,
            },
            edge_source: match edge_source {
                Some(format) => {
                    Some(make_ms("output copy for mesh edges", format, U::TRANSFER_DST | U::SAMPLED, sample_flags(1))?)
                }
                None => None,
            },
        })
    }

    /// Bytes per pixel of the attachments a frame uses: with the post pass's HDR target or
    /// without it (a direct frame), with `samples` G-buffer samples. Reported by the bench.
    pub fn bytes_per_pixel_of(post: bool, samples: u32) -> u64 {
        use crate::gpu::image::texel_bytes;
        let ms = match samples > 1 {
            true => {
                samples as u64
                    * (texel_bytes(ALBEDO_FORMAT) + texel_bytes(SURFACE_MS_FORMAT) + texel_bytes(DEPTH_FORMAT))
            }
            false => texel_bytes(ALBEDO_FORMAT) + texel_bytes(DEPTH_FORMAT),
        };
        let mask = if samples > 1 { texel_bytes(DEPTH_FORMAT) } else { 0 };
        ms + mask + texel_bytes(SURFACE_FORMAT) + if post { texel_bytes(HDR_FORMAT) } else { 0 }
    }
}

/// The Vulkan flag of a sample count (1 or 4: the counts every driver supports, Vulkan spec
/// "Required limits", framebufferColorSampleCounts).
pub fn sample_flags(samples: u32) -> vk::SampleCountFlags {
    if samples >= 4 {
        vk::SampleCountFlags::TYPE_4
    } else {
        vk::SampleCountFlags::TYPE_1
    }
}
