//! GPU image textures (MTL `map_Kd`, glTF's material textures): each texture uploaded once with
//! a full mip chain (linear blits, which filter sRGB texels in linear light), sRGB or data as
//! its kind is, and the one descriptor set the geometry pipelines sample them through (set 2:
//! an array of `MAX_TEXTURES`, each entry with its texture's sampler, unused entries a white
//! texel).

use crate::gpu::barrier::{self, Layout};
use crate::gpu::command::CommandPool;
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::Frames;
use crate::gpu::sampler::Sampler;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult, Image, ImageDesc};
use crate::image::RgbaImage;
use crate::scene::texture::{Sampling, TextureData, Wrap};
use crate::shader_interface::MAX_TEXTURES;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

/// Texels as the files hold them: colour sRGB-encoded, decoded to linear by the sampler; data
/// as stored.
fn format(srgb: bool) -> vk::Format {
    if srgb {
        vk::Format::R8G8B8A8_SRGB
    } else {
        vk::Format::R8G8B8A8_UNORM
    }
}

pub struct Textures {
    // Field order is drop order: the pool (and its set) before the images it points at.
    _pool: DescriptorPool,
    set: vk::DescriptorSet,
    images: HashMap<u64, Image>,
    white: Image,
    /// One sampler per distinct sampling (filters, wrap modes, mipmaps).
    samplers: HashMap<SamplerKey, Sampler>,
    /// The texture ids the set holds, in order.
    bound: Vec<u64>,
    device: Arc<Device>,
}

impl Textures {
    pub fn new(device: &Arc<Device>, layout: &DescriptorSetLayout, uploads: &CommandPool) -> GpuResult<Self> {
        let size = vk::DescriptorPoolSize {
            ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            descriptor_count: MAX_TEXTURES as u32,
        };
        let pool = DescriptorPool::new(device, "image textures", 1, &[size])?;
        let set = pool.allocate(layout)?;
        let white = RgbaImage { width: 1, height: 1, data: vec![255; 4] };
        let mut textures = Self {
            _pool: pool,
            set,
            images: HashMap::new(),
            white: upload(device, uploads, &white, true, "white texel")?,
            samplers: HashMap::new(),
            bound: vec![u64::MAX],
            device: device.clone(),
        };
        let default = SamplerKey::of(&Default::default());
        textures.samplers.insert(default, default.create(device)?);
        // SAFETY: a fresh set no command buffer has used.
        unsafe { textures.write(&[], &[]) };
        textures.bound.clear();
        Ok(textures)
    }

    pub fn set(&self) -> vk::DescriptorSet {
        self.set
    }

    /// Makes `textures` resident and the set hold them in this order (index i is the
    /// materials' texture i), uploading through `frames`' pool. Changing the set waits for
    /// every frame in flight.
    pub fn ensure(&mut self, textures: &[Arc<TextureData>], frames: &mut Frames) -> GpuResult<()> {
        let ids: Vec<u64> = textures.iter().take(MAX_TEXTURES).map(|t| t.id()).collect();
        if ids == self.bound {
            return Ok(());
        }
        let mut samplers = Vec::new();
        for t in textures.iter().take(MAX_TEXTURES) {
            if !self.images.contains_key(&t.id()) {
                let name = t.path.display().to_string();
                let image = upload(&self.device, &frames.pool, &t.image, t.sampling.srgb, &name)?;
                self.images.insert(t.id(), image);
            }
            let key = SamplerKey::of(&t.sampling);
            if !self.samplers.contains_key(&key) {
                self.samplers.insert(key, key.create(&self.device)?);
            }
            samplers.push(key);
        }
        frames.wait_all()?;
        // SAFETY: every frame finished (waited above): no pending command buffer uses the set.
        unsafe { self.write(&ids, &samplers) };
        // Textures no longer named (a hot-reloaded scene reads its files anew): no frame uses
        // them any more (waited above) and the set no longer points at them.
        self.images.retain(|id, _| ids.contains(id));
        self.bound = ids;
        Ok(())
    }

    /// Points the set's entries at the images of `ids` with the samplers of `samplers` (one
    /// each), the rest at the white texel.
    ///
    /// # Safety
    /// No pending command buffer may use the set.
    unsafe fn write(&self, ids: &[u64], samplers: &[SamplerKey]) {
        let default = &self.samplers[&SamplerKey::of(&Default::default())];
        let infos: Vec<vk::DescriptorImageInfo> = (0..MAX_TEXTURES)
            .map(|i| {
                let image = ids.get(i).and_then(|id| self.images.get(id)).unwrap_or(&self.white);
                let sampler = samplers.get(i).and_then(|k| self.samplers.get(k)).unwrap_or(default);
                vk::DescriptorImageInfo::default()
                    .image_view(image.view)
                    .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
                    .sampler(sampler.raw)
            })
            .collect();
        // SAFETY: guaranteed by the caller; the images and sampler live as long as `self`.
        unsafe {
            descriptor::write_image_array(&self.device, self.set, 0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, &infos)
        };
    }
}

/// A sampler's state: a texture's sampling less its encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct SamplerKey {
    wrap: [Wrap; 2],
    mag_nearest: bool,
    min_nearest: bool,
    mipmaps: Option<bool>,
}

impl SamplerKey {
    fn of(s: &Sampling) -> Self {
        Self { wrap: s.wrap, mag_nearest: s.mag_nearest, min_nearest: s.min_nearest, mipmaps: s.mipmaps }
    }

    fn create(&self, device: &Arc<Device>) -> GpuResult<Sampler> {
        let filter = |nearest: bool| if nearest { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
        let address = |w: Wrap| match w {
            Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
            Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
            Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        };
        // Without mipmaps only the full-resolution level (max LOD 0).
        let (mode, max_lod) = match self.mipmaps {
            None => (vk::SamplerMipmapMode::NEAREST, 0.0),
            Some(false) => (vk::SamplerMipmapMode::NEAREST, vk::LOD_CLAMP_NONE),
            Some(true) => (vk::SamplerMipmapMode::LINEAR, vk::LOD_CLAMP_NONE),
        };
        // Texture coordinates keep illum's v up (v' = 1 − v): the shader samples at (u, 1 − v'),
        // glTF's own v, so the wrap modes apply as the file means them.
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter(self.mag_nearest))
            .min_filter(filter(self.min_nearest))
            .mipmap_mode(mode)
            .address_mode_u(address(self.wrap[0]))
            .address_mode_v(address(self.wrap[1]))
            .address_mode_w(vk::SamplerAddressMode::REPEAT)
            .max_lod(max_lod);
        Sampler::new(device, &format!("image texture sampler {self:?}"), &info)
    }
}

/// Mip levels of a full chain down to 1×1, or 1 where the format cannot be blitted with a
/// linear filter.
fn levels(device: &Device, width: u32, height: u32, srgb: bool) -> u32 {
    // SAFETY: a query on the live physical device.
    let props = unsafe { device.instance.raw.get_physical_device_format_properties(device.physical, format(srgb)) };
    use vk::FormatFeatureFlags as F;
    let needed = F::BLIT_SRC | F::BLIT_DST | F::SAMPLED_IMAGE_FILTER_LINEAR;
    if props.optimal_tiling_features.contains(needed) {
        32 - width.max(height).leading_zeros()
    } else {
        1
    }
}

/// Uploads `image` through a staging buffer and fills its mip chain by blits.
fn upload(device: &Arc<Device>, uploads: &CommandPool, image: &RgbaImage, srgb: bool, name: &str) -> GpuResult<Image> {
    let mut staging = Buffer::new(
        device,
        &BufferDesc {
            name: "texture staging",
            size: image.data.len() as u64,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    staging.write(0, &image.data)?;
    let levels = levels(device, image.width, image.height, srgb);
    use vk::ImageUsageFlags as U;
    let extent = vk::Extent2D { width: image.width, height: image.height };
    let desc = ImageDesc {
        name,
        extent,
        format: format(srgb),
        usage: U::SAMPLED | U::TRANSFER_DST | U::TRANSFER_SRC,
        samples: vk::SampleCountFlags::TYPE_1,
    };
    let gpu = Image::with_levels(device, &desc, levels)?;
    let d = &device.raw;
    let range = |level: u32, count: u32| {
        vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .base_mip_level(level)
            .level_count(count)
            .layer_count(1)
    };
    let layers = |level: u32| {
        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).mip_level(level).layer_count(1)
    };
    let change =
        |level, count, old, new, src, dst| (Layout { image: gpu.raw, range: range(level, count), old, new }, src, dst);
    use vk::AccessFlags as A;
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags as S;
    uploads.run_once(|cmd| {
        // SAFETY: `cmd` is recording; image and staging buffer are live and sized for this.
        unsafe {
            // Every level from UNDEFINED to TRANSFER_DST before the copy and the blits write it.
            let all = change(0, levels, L::UNDEFINED, L::TRANSFER_DST_OPTIMAL, A::empty(), A::TRANSFER_WRITE);
            barrier::images(d, cmd, S::TOP_OF_PIPE, S::TRANSFER, &[all]);
            let region = vk::BufferImageCopy::default().image_subresource(layers(0)).image_extent(vk::Extent3D {
                width: image.width,
                height: image.height,
                depth: 1,
            });
            d.cmd_copy_buffer_to_image(cmd, staging.raw, gpu.raw, L::TRANSFER_DST_OPTIMAL, &[region]);
            let size = |level: u32| {
                let (w, h) = ((image.width >> level).max(1) as i32, (image.height >> level).max(1) as i32);
                [vk::Offset3D::default(), vk::Offset3D { x: w, y: h, z: 1 }]
            };
            for level in 1..levels {
                // Orders the write of the level above (copy or blit) before the blit reads it.
                let above = change(
                    level - 1,
                    1,
                    L::TRANSFER_DST_OPTIMAL,
                    L::TRANSFER_SRC_OPTIMAL,
                    A::TRANSFER_WRITE,
                    A::TRANSFER_READ,
                );
                barrier::images(d, cmd, S::TRANSFER, S::TRANSFER, &[above]);
                let blit = vk::ImageBlit::default()
                    .src_subresource(layers(level - 1))
                    .src_offsets(size(level - 1))
                    .dst_subresource(layers(level))
                    .dst_offsets(size(level));
                d.cmd_blit_image(
                    cmd,
                    gpu.raw,
                    L::TRANSFER_SRC_OPTIMAL,
                    gpu.raw,
                    L::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    vk::Filter::LINEAR,
                );
            }
            // Orders the last writes and reads before every later fragment shader sample.
            let read = L::SHADER_READ_ONLY_OPTIMAL;
            let mut done =
                vec![change(levels - 1, 1, L::TRANSFER_DST_OPTIMAL, read, A::TRANSFER_WRITE, A::SHADER_READ)];
            if levels > 1 {
                done.push(change(0, levels - 1, L::TRANSFER_SRC_OPTIMAL, read, A::empty(), A::SHADER_READ));
            }
            barrier::images(d, cmd, S::TRANSFER, S::FRAGMENT_SHADER, &done);
        }
    })?;
    Ok(gpu)
}
