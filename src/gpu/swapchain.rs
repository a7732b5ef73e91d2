//! The window surface and its swapchain. OUT_OF_DATE and SUBOPTIMAL are states the caller
//! handles (recreate), not errors; one render-finished semaphore per swapchain image.

use super::device::Device;
use super::error::{GpuError, GpuResult, VkContext};
use super::image::create_view;
use super::instance::Instance;
use ash::vk;
use std::sync::Arc;

/// A VkSurfaceKHR; destroyed in Drop (after the swapchain, before the instance).
pub struct Surface {
    pub raw: vk::SurfaceKHR,
    pub loader: ash::khr::surface::Instance,
    _instance: Arc<Instance>,
}

impl Surface {
    /// # Safety
    /// The window behind the handles must outlive the surface.
    pub unsafe fn new(
        instance: &Arc<Instance>,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> GpuResult<Self> {
        // SAFETY: the caller guarantees the handles stay valid; the instance enabled the
        // surface extensions ash_window reported for this display.
        let raw = unsafe { ash_window::create_surface(&instance.entry, &instance.raw, display, window, None) }
            .ctx("vkCreate*SurfaceKHR")?;
        let loader = ash::khr::surface::Instance::new(&instance.entry, &instance.raw);
        Ok(Self { raw, loader, _instance: instance.clone() })
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the swapchain made from this surface is dropped first (field order).
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// Creation parameters of a [`Swapchain`].
#[derive(Clone, Copy, Debug)]
pub struct SwapchainDesc {
    /// The window's size in pixels; used when the surface does not dictate one.
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
}

pub struct Swapchain {
    pub raw: vk::SwapchainKHR,
    pub loader: ash::khr::swapchain::Device,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub images: Vec<vk::Image>,
    pub views: Vec<vk::ImageView>,
    /// Signalled by the frame that renders into image i, waited on by its present.
    pub render_finished: Vec<vk::Semaphore>,
    pub present_mode: vk::PresentModeKHR,
    /// Whether images can be copied from (screenshots).
    pub transfer_src: bool,
    /// Whether images can be copied into (the direct frame's background).
    pub transfer_dst: bool,
    device: Arc<Device>,
}

/// What acquiring an image gave.
pub enum Acquired {
    /// An image; `suboptimal` means: render it, present it, then recreate.
    Image { index: u32, suboptimal: bool },
    /// No image was acquired (the semaphore is untouched): recreate and skip the frame.
    OutOfDate,
}

/// What presenting gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presented {
    Ok,
    /// Shown, but the swapchain no longer matches the surface: recreate.
    Suboptimal,
    /// Not shown: recreate.
    OutOfDate,
}

impl Surface {
    /// The surface's current extent (the window's size on X11), `None` where the surface
    /// lets the swapchain choose.
    pub fn current_extent(&self, device: &Device) -> GpuResult<Option<vk::Extent2D>> {
        // SAFETY: the surface and physical device are live.
        let caps = unsafe { self.loader.get_physical_device_surface_capabilities(device.physical, self.raw) }
            .ctx("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        Ok((caps.current_extent.width != u32::MAX).then_some(caps.current_extent))
    }
}

impl Swapchain {
    pub fn new(
        device: &Arc<Device>,
        surface: &Surface,
        desc: &SwapchainDesc,
        old: Option<&Swapchain>,
    ) -> GpuResult<Self> {
        let (pd, s) = (device.physical, surface.raw);
        // SAFETY: the surface and physical device are live; queried before creation (best practice).
        let (caps, formats, modes) = unsafe {
            (
                surface
                    .loader
                    .get_physical_device_surface_capabilities(pd, s)
                    .ctx("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?,
                surface
                    .loader
                    .get_physical_device_surface_formats(pd, s)
                    .ctx("vkGetPhysicalDeviceSurfaceFormatsKHR")?,
                surface
                    .loader
                    .get_physical_device_surface_present_modes(pd, s)
                    .ctx("vkGetPhysicalDeviceSurfacePresentModesKHR")?,
            )
        };
        let format = choose_format(&formats).ok_or_else(|| GpuError::Setup("the surface offers no formats".into()))?;
        let present_mode =
            if modes.contains(&desc.present_mode) { desc.present_mode } else { vk::PresentModeKHR::FIFO };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: desc.extent.width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: desc.extent.height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let transfer_src = caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let transfer_dst = caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST);
        let mut usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if transfer_src {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        if transfer_dst {
            usage |= vk::ImageUsageFlags::TRANSFER_DST;
        }
        let alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|a| caps.supported_composite_alpha.contains(*a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(s)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(alpha)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let loader = ash::khr::swapchain::Device::new(&device.instance.raw, &device.raw);
        // SAFETY: valid create info; the old swapchain (if any) is retired by this call.
        let raw = unsafe { loader.create_swapchain(&info, None) }.ctx("vkCreateSwapchainKHR")?;
        let mut swapchain = Self {
            raw,
            loader,
            format: format.format,
            extent,
            images: Vec::new(),
            views: Vec::new(),
            render_finished: Vec::new(),
            present_mode,
            transfer_src,
            transfer_dst,
            device: device.clone(),
        };
        // SAFETY: `raw` is live.
        swapchain.images = unsafe { swapchain.loader.get_swapchain_images(raw) }.ctx("vkGetSwapchainImagesKHR")?;
        for (i, &image) in swapchain.images.clone().iter().enumerate() {
            swapchain.views.push(create_view(device, image, format.format)?);
            // SAFETY: valid create info; destroyed in Drop.
            let sem = unsafe { device.raw.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .ctx("vkCreateSemaphore")?;
            device.set_name(sem, &format!("render finished (image {i})"));
            swapchain.render_finished.push(sem);
        }
        Ok(swapchain)
    }

    /// Acquires the next image, signalling `signal` when it is ready.
    pub fn acquire(&self, signal: vk::Semaphore) -> GpuResult<Acquired> {
        // SAFETY: `signal` is unsignalled with no pending wait: it belongs to a frame slot whose
        // fence has signalled.
        match unsafe { self.loader.acquire_next_image(self.raw, u64::MAX, signal, vk::Fence::null()) } {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(GpuError::Vk { context: "vkAcquireNextImageKHR", result }),
        }
    }

    /// Presents image `index` after its render-finished semaphore.
    pub fn present(&self, index: u32) -> GpuResult<Presented> {
        let waits = [self.render_finished[index as usize]];
        let swapchains = [self.raw];
        let indices = [index];
        let info =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the image was acquired and rendered by a submission that signals `waits`.
        match unsafe { self.loader.queue_present(self.device.queue, &info) } {
            Ok(false) => Ok(Presented::Ok),
            Ok(true) => Ok(Presented::Suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Presented::OutOfDate),
            Err(result) => Err(GpuError::Vk { context: "vkQueuePresentKHR", result }),
        }
    }
}

/// sRGB 8-bit formats first: the post-process pass writes linear values and lets the
/// hardware encode.
fn choose_format(formats: &[vk::SurfaceFormatKHR]) -> Option<vk::SurfaceFormatKHR> {
    let preferred = [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB];
    formats
        .iter()
        .find(|f| preferred.contains(&f.format) && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
        .or_else(|| formats.first())
        .copied()
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // SAFETY: callers wait for the device to be idle before dropping a swapchain, so no
        // present or submission still uses its images, views or semaphores.
        unsafe {
            for &view in &self.views {
                self.device.raw.destroy_image_view(view, None);
            }
            for &sem in &self.render_finished {
                self.device.raw.destroy_semaphore(sem, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}

/// A binary semaphore owned by its creator (image-available semaphores, one per frame slot).
pub struct Semaphore {
    pub raw: vk::Semaphore,
    device: Arc<Device>,
}

impl Semaphore {
    pub fn new(device: &Arc<Device>, name: &str) -> GpuResult<Self> {
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
            .ctx("vkCreateSemaphore")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for Semaphore {
    fn drop(&mut self) {
        // SAFETY: dropped after the device is idle.
        unsafe { self.device.raw.destroy_semaphore(self.raw, None) };
    }
}
