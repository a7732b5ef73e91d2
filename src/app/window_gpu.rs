//! The viewer's GPU for one window: instance (with the window system's surface extensions),
//! surface, device, renderer and presenter, torn down in the right order.

use super::presenter::Presenter;
use crate::gpu::swapchain::Surface;
use crate::gpu::{Device, DeviceDesc, Instance, InstanceDesc};
use crate::render::{Renderer, RendererDesc};
use anyhow::{anyhow, Context, Result};
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::sync::Arc;
use winit::window::Window;

pub struct WindowGpu {
    // Field order is drop order, after one wait for the device: the presenter (swapchain,
    // then surface), the renderer, the device, the instance, and last the window the
    // surface was made for.
    pub presenter: Presenter,
    pub renderer: Renderer,
    pub device: Arc<Device>,
    pub instance: Arc<Instance>,
    _window: Arc<Window>,
}

impl WindowGpu {
    /// Brings up Vulkan for `window`: `device_name` picks the device as `--device` does.
    pub fn new(
        window: &Arc<Window>,
        validation: bool,
        device_name: Option<String>,
        present_mode: vk::PresentModeKHR,
    ) -> Result<Self> {
        let display = window.display_handle().map_err(|e| anyhow!("display handle: {e}"))?.as_raw();
        let handle = window.window_handle().map_err(|e| anyhow!("window handle: {e}"))?.as_raw();
        let required = ash_window::enumerate_required_extensions(display).context("surface extensions")?;
        // SAFETY: ash_window returns pointers to static, NUL-terminated extension names.
        let extensions = required.iter().map(|&p| unsafe { std::ffi::CStr::from_ptr(p) }).collect();
        let instance = Arc::new(Instance::new(&InstanceDesc { validation, extensions })?);
        // SAFETY: the window outlives the surface: `Self` holds it and drops it last.
        let surface = unsafe { Surface::new(&instance, display, handle)? };
        let desc = DeviceDesc { name_contains: device_name, surface: Some((&surface.loader, surface.raw)) };
        let device = Device::new(instance.clone(), &desc)?;
        eprintln!("device: {} ({})", device.name, crate::gpu::device::type_name(device.properties.device_type));
        let size = window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let mut presenter = Presenter::new(&device, surface, extent, present_mode)?;
        let desc = RendererDesc {
            extent: presenter.extent(),
            output_format: presenter.format(),
            present: true,
            pipeline_cache: crate::gpu::pipeline_cache::default_path(),
            output_copies: presenter.takes_copies(),
            output_copy_source: presenter.gives_copies(),
        };
        let renderer = Renderer::new(&device, &desc)?;
        presenter.attach(&renderer)?;
        Ok(Self { presenter, renderer, device, instance, _window: window.clone() })
    }
}

impl Drop for WindowGpu {
    fn drop(&mut self) {
        // Frames and presentation may still use the swapchain images and every resource.
        let _ = self.device.wait_idle();
    }
}
