//! Headless rendering: an offscreen sRGB output image, its framebuffer and a host-visible
//! readback buffer; renders N frames and reads the last one back.

use super::frame_data::FrameData;
use super::passes::readback::Readback;
use super::renderer::{FrameOutput, FrameReport, Renderer, RendererDesc};
use super::targets::OUTPUT_FORMAT;
use crate::common::settings::RenderSettings;
use crate::gpu::render_pass::Framebuffer;
use crate::gpu::{
    Buffer, BufferDesc, Device, DeviceDesc, GpuError, GpuResult, Image, ImageDesc, Instance, InstanceDesc,
};
use crate::image::RgbaImage;
use crate::scene::graph::Scene;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

pub struct Offscreen {
    // Drop order: framebuffer before the image it views.
    framebuffer: Framebuffer,
    pub image: Image,
    readback: Buffer,
}

impl Offscreen {
    pub fn new(renderer: &Renderer, extent: vk::Extent2D) -> GpuResult<Self> {
        let device = &renderer.device;
        let image = Image::new(
            device,
            &ImageDesc {
                name: "headless output",
                extent,
                format: OUTPUT_FORMAT,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSFER_SRC
                    | vk::ImageUsageFlags::TRANSFER_DST,
                samples: vk::SampleCountFlags::TYPE_1,
            },
        )?;
        let framebuffer = renderer.output_framebuffer(image.view, extent, "headless output framebuffer")?;
        let readback = Buffer::new(
            device,
            &BufferDesc {
                name: "headless readback",
                size: extent.width as u64 * extent.height as u64 * 4,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        Ok(Self { framebuffer, image, readback })
    }
}

/// What [`Headless::render_frames`] produced: the last frame's image and frame data, and
/// every frame's report.
pub struct Capture {
    pub image: RgbaImage,
    pub reports: Vec<FrameReport>,
    /// The last frame's uniforms and draws (which draw showed which node, at which LOD).
    pub frame: FrameData,
}

/// A complete headless setup: instance, device, renderer and offscreen output.
pub struct Headless {
    // Drop order: the renderer first (its Drop waits for every frame in flight), then the
    // offscreen output the frames wrote, then the device and instance.
    pub renderer: Renderer,
    pub offscreen: Offscreen,
    pub device: Arc<Device>,
    pub instance: Arc<Instance>,
    /// A pixel the last frame of the next render picks (see [`pick`](Self::pick)).
    pick: Option<(u32, u32)>,
}

impl Headless {
    pub fn new(extent: vk::Extent2D, validation: bool, device_name: Option<String>) -> GpuResult<Self> {
        Self::with_pipeline_cache(extent, validation, device_name, None)
    }

    /// As [`new`](Self::new), its pipeline cache kept in `pipeline_cache` between runs.
    pub fn with_pipeline_cache(
        extent: vk::Extent2D,
        validation: bool,
        device_name: Option<String>,
        pipeline_cache: Option<std::path::PathBuf>,
    ) -> GpuResult<Self> {
        Self::with_desc(extent, validation, device_name, pipeline_cache, true)
    }

    /// As [`new`](Self::new), treating the output image as one that takes no copies: frames
    /// draw their background (as on a swapchain without TRANSFER_DST usage), for the tests
    /// that compare that with the copy.
    pub fn drawing_background(extent: vk::Extent2D, validation: bool, device_name: Option<String>) -> GpuResult<Self> {
        Self::with_desc(extent, validation, device_name, None, false)
    }

    fn with_desc(
        extent: vk::Extent2D,
        validation: bool,
        device_name: Option<String>,
        pipeline_cache: Option<std::path::PathBuf>,
        output_copies: bool,
    ) -> GpuResult<Self> {
        let instance = Arc::new(Instance::new(&InstanceDesc { validation, extensions: Vec::new() })?);
        let device = Device::new(instance.clone(), &DeviceDesc { name_contains: device_name, surface: None })?;
        // The headless output is copied to the host: it can always be copied from.
        let desc = RendererDesc {
            extent,
            output_format: OUTPUT_FORMAT,
            present: false,
            pipeline_cache,
            output_copies,
            output_copy_source: true,
        };
        let renderer = Renderer::new(&device, &desc)?;
        let offscreen = Offscreen::new(&renderer, extent)?;
        Ok(Self { renderer, offscreen, device, instance, pick: None })
    }

    /// Renders `frames` frames (at least 1) and returns the last one with each frame's report.
    pub fn capture(
        &mut self,
        scene: &mut Scene,
        settings: &RenderSettings,
        frames: u32,
    ) -> GpuResult<(RgbaImage, Vec<FrameReport>)> {
        let capture = self.render_frames(scene, settings, frames)?;
        Ok((capture.image, capture.reports))
    }

    /// As [`capture`](Self::capture), keeping the last frame's data. GPU times are attached
    /// to the frame they measured. The last frame shows the particles at
    /// `settings.particle_time`; the frames before it are 1/60 s apart before that, so the
    /// image does not depend on the frame count and each frame simulates a frame's steps.
    pub fn render_frames(&mut self, scene: &mut Scene, settings: &RenderSettings, frames: u32) -> GpuResult<Capture> {
        self.render_frames_with(scene, settings, frames, None)
    }

    /// As [`render_frames`](Self::render_frames); `overlay` records into the last frame after
    /// its post pass, before the readback (`capture --overlay`: the panel).
    pub fn render_frames_with(
        &mut self,
        scene: &mut Scene,
        settings: &RenderSettings,
        frames: u32,
        mut overlay: Option<&mut dyn FnMut(vk::CommandBuffer) -> GpuResult<()>>,
    ) -> GpuResult<Capture> {
        let frames = frames.max(1);
        let extent = self.offscreen.image.extent;
        let mut reports: Vec<FrameReport> = Vec::new();
        let mut last = None;
        for i in 0..frames {
            let before_last = (frames - 1 - i) as f64 / 60.0;
            let frame_settings = RenderSettings {
                particle_time: settings.particle_time.map(|t| (t - before_last).max(0.0)),
                ..settings.clone()
            };
            let is_last = i == frames - 1;
            let offscreen = &self.offscreen;
            let overlay = match overlay.as_deref_mut() {
                Some(draw) if is_last => Some(draw as &mut dyn FnMut(vk::CommandBuffer) -> GpuResult<()>),
                _ => None,
            };
            let pick = if is_last { self.pick } else { None };
            let step = self.renderer.frame(scene, &frame_settings, |_| {
                let readback = is_last.then_some(Readback {
                    image: offscreen.image.raw,
                    extent,
                    layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer: &offscreen.readback,
                });
                let framebuffer = &offscreen.framebuffer;
                let image = offscreen.image.raw;
                Ok(Some(FrameOutput { framebuffer, image, readback, wait: None, signal: None, overlay, pick }))
            })?;
            reports.extend(step.finished);
            last = step.data;
        }
        reports.extend(self.renderer.finish_frames()?);
        let bytes = self.offscreen.readback.mapped()?;
        let data = bytes[..(extent.width * extent.height * 4) as usize].to_vec();
        let image = RgbaImage { width: extent.width, height: extent.height, data };
        let frame = last.ok_or_else(|| GpuError::Setup("no frame was rendered".into()))?;
        Ok(Capture { image, reports, frame })
    }

    /// The node under output pixel `pixel` in a frame of `scene` (`None`: nothing, or a
    /// particle), found by the GPU's pick pass as the viewer's click does.
    pub fn pick(
        &mut self,
        scene: &mut Scene,
        settings: &RenderSettings,
        pixel: (u32, u32),
    ) -> GpuResult<Option<crate::scene::graph::NodeId>> {
        self.pick = Some(pixel);
        let frame = self.render_frames(scene, settings, 1);
        self.pick = None;
        frame?;
        self.renderer.picked()
    }

    pub fn validation_messages(&self) -> u64 {
        self.instance.canary().count()
    }
}
