//! Headless rendering: an offscreen sRGB output image, its framebuffer and a host-visible
//! readback buffer; renders N frames and reads the last one back.

use super::renderer::{FrameReport, Readback, Renderer, RendererDesc};
use super::renderpass::Framebuffer;
use super::settings::RenderSettings;
use super::targets::OUTPUT_FORMAT;
use crate::gpu::{Buffer, BufferDesc, Device, DeviceDesc, GpuResult, Image, ImageDesc, Instance, InstanceDesc};
use crate::image::RgbaImage;
use crate::scene::graph::Scene;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

pub struct Offscreen {
    // Drop order: framebuffer before the image it views.
    framebuffer: Framebuffer,
    image: Image,
    readback: Buffer,
}

impl Offscreen {
    pub fn new(renderer: &Renderer, extent: vk::Extent2D) -> GpuResult<Self> {
        let device = &renderer.device;
        let image = Image::new(device, &ImageDesc {
            name: "headless output",
            extent,
            format: OUTPUT_FORMAT,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        })?;
        let framebuffer = renderer.output_framebuffer(image.view, extent, "headless output framebuffer")?;
        let readback = Buffer::new(device, &BufferDesc {
            name: "headless readback",
            size: extent.width as u64 * extent.height as u64 * 4,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        })?;
        Ok(Self { framebuffer, image, readback })
    }
}

/// A complete headless setup: instance, device, renderer and offscreen output.
pub struct Headless {
    // Drop order matters: offscreen and renderer before the device and instance.
    pub offscreen: Offscreen,
    pub renderer: Renderer,
    pub device: Arc<Device>,
    pub instance: Arc<Instance>,
}

impl Headless {
    pub fn new(extent: vk::Extent2D, validation: bool, device_name: Option<String>) -> GpuResult<Self> {
        let instance = Arc::new(Instance::new(&InstanceDesc { validation, extensions: Vec::new() })?);
        let device = Device::new(instance.clone(), &DeviceDesc { name_contains: device_name, surface: None })?;
        let renderer = Renderer::new(&device, &RendererDesc { extent, output_format: OUTPUT_FORMAT, present: false })?;
        let offscreen = Offscreen::new(&renderer, extent)?;
        Ok(Self { offscreen, renderer, device, instance })
    }

    /// Renders `frames` frames (at least 1) and returns the last one with each frame's report.
    /// GPU times are attached to the frame they measured.
    pub fn capture(&mut self, scene: &mut Scene, settings: &RenderSettings, frames: u32) -> GpuResult<(RgbaImage, Vec<FrameReport>)> {
        let frames = frames.max(1);
        let mut reports: Vec<FrameReport> = Vec::new();
        let mut slots: Vec<usize> = Vec::new();
        for i in 0..frames {
            let slot = self.renderer.frames.current;
            let gpu = self.renderer.begin_frame()?;
            // The times read now belong to the last frame rendered in this slot.
            if let Some(prev) = slots.iter().rposition(|&s| s == slot) {
                reports[prev].gpu = gpu;
            }
            let last = i == frames - 1;
            let readback = last.then_some(Readback {
                image: self.offscreen.image.raw,
                extent: self.offscreen.image.extent,
                layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer: &self.offscreen.readback,
            });
            let report = self.renderer.render(scene, settings, &self.offscreen.framebuffer, readback, &[], &[])?;
            reports.push(report);
            slots.push(slot);
        }
        self.renderer.wait_idle()?;
        // Collect the outstanding timestamps (every slot's fence has signalled now).
        if let Some(ts) = &self.renderer.timestamps {
            for slot in 0..crate::gpu::frame::FRAMES_IN_FLIGHT {
                if let Some(prev) = slots.iter().rposition(|&s| s == slot) {
                    if reports[prev].gpu.is_none() {
                        reports[prev].gpu = Some(ts.read(slot)?);
                    }
                }
            }
        }
        let extent = self.offscreen.image.extent;
        let bytes = self.offscreen.readback.mapped()?;
        let image = RgbaImage { width: extent.width, height: extent.height, data: bytes[..(extent.width * extent.height * 4) as usize].to_vec() };
        Ok((image, reports))
    }

    pub fn validation_messages(&self) -> u64 {
        self.instance.canary().count()
    }
}

impl Drop for Headless {
    fn drop(&mut self) {
        // The offscreen image is dropped first: no frame may still be writing it.
        let _ = self.renderer.wait_idle();
    }
}
