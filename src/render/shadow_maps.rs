//! The shadow map array the shadow passes draw and the lighting samples: one depth layer per
//! layer `shadow_fit` fits, its framebuffers, and the sampler whose texels shadow.glsl fetches. Until a frame casts
//! shadows it is one texel of one layer, so the globals set always points at an image.
//!
//! The maps are kept between frames: each layer remembers the digest of what it was last drawn
//! with (`ShadowSetup::layer_content`), and a frame whose layer has the same digest leaves its
//! pass out. The one array serves every frame in flight: the GPU runs frames in submission
//! order, and the shadow pass's external dependencies order its writes after the earlier
//! frames' reads and before the later frames' (`passes::shadow::render_pass`).

use super::passes::shadow::FORMAT;
use crate::gpu::barrier::{self, Use};
use crate::gpu::command::CommandPool;
use crate::gpu::image::{color_range, Image, ImageDesc, LayerView};
use crate::gpu::render_pass::{Framebuffer, RenderPass};
use crate::gpu::sampler::Sampler;
use crate::gpu::{Device, GpuResult};
use ash::vk;
use std::sync::Arc;

pub struct ShadowMaps {
    // Field order is drop order: the framebuffers and views before the image.
    framebuffers: Vec<Framebuffer>,
    _layer_views: Vec<LayerView>,
    image: Image,
    pub sampler: Sampler,
    pub size: u32,
    pub layers: u32,
    /// Per layer, the digest of the content it holds (`None`: cleared, or never drawn).
    drawn: Vec<Option<u64>>,
}

impl ShadowMaps {
    /// `layers` layers of `size`² texels, cleared to the far plane, in the layout the shaders
    /// sample.
    pub fn new(
        device: &Arc<Device>,
        pass: &RenderPass,
        uploads: &CommandPool,
        size: u32,
        layers: u32,
    ) -> GpuResult<Self> {
        let extent = vk::Extent2D { width: size, height: size };
        let desc = ImageDesc {
            name: "shadow maps",
            extent,
            format: FORMAT,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        let image = Image::array(device, &desc, layers)?;
        let views = (0..layers).map(|l| LayerView::new(&image, l)).collect::<GpuResult<Vec<_>>>()?;
        let framebuffers = views
            .iter()
            .enumerate()
            .map(|(l, v)| Framebuffer::new(device, pass, &[v.raw], extent, &format!("shadow map layer {l}")))
            .collect::<GpuResult<Vec<_>>>()?;
        let range = color_range(vk::ImageAspectFlags::DEPTH).layer_count(layers);
        let (transfer, read) =
            (vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL);
        let to_clear = barrier::Layout { image: image.raw, range, old: vk::ImageLayout::UNDEFINED, new: transfer };
        let to_read = barrier::Layout { image: image.raw, range, old: transfer, new: read };
        let top = Use::new(vk::PipelineStageFlags::TOP_OF_PIPE, vk::AccessFlags::empty());
        let shaders = Use::new(vk::PipelineStageFlags::FRAGMENT_SHADER, vk::AccessFlags::SHADER_READ);
        let far = vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 };
        // SAFETY: a fresh command buffer outside any pass; the image was just made, cleared
        // (the far plane: lit) in TRANSFER_DST_OPTIMAL.
        uploads.run_once(|cmd| unsafe {
            barrier::image(&device.raw, cmd, top, Use::TRANSFER_WRITE, to_clear);
            device.raw.cmd_clear_depth_stencil_image(cmd, image.raw, transfer, &far, &[range]);
            barrier::image(&device.raw, cmd, Use::TRANSFER_WRITE, shaders, to_read);
        })?;
        let sampler = Sampler::shadow(device, "shadow map comparison", vk::CompareOp::GREATER_OR_EQUAL)?;
        Ok(Self { framebuffers, _layer_views: views, image, sampler, size, layers, drawn: vec![None; layers as usize] })
    }

    /// Whether the maps have `layers` layers of `size`² texels (more layers serve too).
    pub fn fits(&self, size: u32, layers: u32) -> bool {
        self.size == size && self.layers >= layers
    }

    /// The layers whose digests are `contents` (`ShadowSetup::layer_contents`) that the maps
    /// already hold (bit i: layer i).
    pub fn kept(&self, contents: &[u64]) -> u64 {
        let holds = |l: usize| self.drawn.get(l).copied().flatten() == Some(contents[l]);
        (0..contents.len().min(64)).filter(|&l| holds(l)).fold(0, |bits, l| bits | 1 << l)
    }

    /// The layers not in `kept` were drawn by a submitted frame: they hold `contents` now.
    pub fn note_drawn(&mut self, contents: &[u64], kept: u64) {
        for l in (0..contents.len().min(self.drawn.len())).filter(|&l| kept & (1 << l) == 0) {
            self.drawn[l] = Some(contents[l]);
        }
    }

    /// The 2D array view the shaders sample.
    pub fn view(&self) -> vk::ImageView {
        self.image.view
    }

    pub fn framebuffer(&self, layer: u32) -> Option<&Framebuffer> {
        self.framebuffers.get(layer as usize)
    }
}
