//! Samplers: nearest and clamped for the post-process pass (it reads exact texels), the shadow
//! maps' comparison, equirectangular maps' (the environment), and image textures' as their
//! files ask (`render::textures`).

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct Sampler {
    pub raw: vk::Sampler,
    device: Arc<Device>,
}

impl Sampler {
    pub fn nearest(device: &Arc<Device>, name: &str) -> GpuResult<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Self::create(device, name, &info)
    }
}

impl Sampler {
    /// Bilinear, one level, repeating around and clamped at the poles: an equirectangular map
    /// (the environment's layers).
    pub fn equirectangular(device: &Arc<Device>, name: &str) -> GpuResult<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Self::create(device, name, &info)
    }

    /// Bilinear depth comparison (`compare`: what a lit texel's reference depth satisfies)
    /// clamped to the edge: each lookup a 2×2-texel percentage-closer filter.
    pub fn shadow(device: &Arc<Device>, name: &str, compare: vk::CompareOp) -> GpuResult<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .compare_enable(true)
            .compare_op(compare)
            .max_lod(0.0);
        Self::create(device, name, &info)
    }

    /// A sampler of `info` (an image texture's, as its file asks).
    pub fn new(device: &Arc<Device>, name: &str, info: &vk::SamplerCreateInfo<'_>) -> GpuResult<Self> {
        Self::create(device, name, info)
    }

    fn create(device: &Arc<Device>, name: &str, info: &vk::SamplerCreateInfo<'_>) -> GpuResult<Self> {
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_sampler(info, None) }.ctx("vkCreateSampler")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: dropped after every frame sampling with it finished.
        unsafe { self.device.raw.destroy_sampler(self.raw, None) };
    }
}
