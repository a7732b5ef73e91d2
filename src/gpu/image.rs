//! A 2D image with its view, owning handle and memory and freeing both in `Drop`.

use super::device::Device;
use super::error::{GpuError, GpuResult, VkContext};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Creation parameters of an [`Image`].
pub struct ImageDesc<'a> {
    pub name: &'a str,
    pub extent: vk::Extent2D,
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    /// Samples per pixel (`TYPE_1` but for a multisampled G-buffer).
    pub samples: vk::SampleCountFlags,
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub extent: vk::Extent2D,
    pub format: vk::Format,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

pub fn is_depth(format: vk::Format) -> bool {
    matches!(format, vk::Format::D32_SFLOAT | vk::Format::D24_UNORM_S8_UINT | vk::Format::D16_UNORM)
}

/// The aspect an image view of `format` covers.
pub fn aspect(format: vk::Format) -> vk::ImageAspectFlags {
    if is_depth(format) {
        vk::ImageAspectFlags::DEPTH
    } else {
        vk::ImageAspectFlags::COLOR
    }
}

/// Bytes per texel of the formats illum uses (for memory reports).
pub fn texel_bytes(format: vk::Format) -> u64 {
    match format {
        vk::Format::R32G32B32A32_SFLOAT => 16,
        vk::Format::R16G16B16A16_SFLOAT | vk::Format::R32G32_SFLOAT | vk::Format::R32G32_UINT => 8,
        _ => 4,
    }
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: &ImageDesc<'_>) -> GpuResult<Self> {
        Self::with_levels(device, desc, 1)
    }

    /// An image with `levels` mip levels, its view covering all of them.
    pub fn with_levels(device: &Arc<Device>, desc: &ImageDesc<'_>, levels: u32) -> GpuResult<Self> {
        Self::create(device, desc, levels, 1, false)
    }

    /// An image of `layers` layers, its view a 2D array of all of them
    /// ([`LayerView`] views one).
    pub fn array(device: &Arc<Device>, desc: &ImageDesc<'_>, layers: u32) -> GpuResult<Self> {
        Self::create(device, desc, 1, layers, true)
    }

    fn create(device: &Arc<Device>, desc: &ImageDesc<'_>, levels: u32, layers: u32, array: bool) -> GpuResult<Self> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.extent.width, height: desc.extent.height, depth: 1 })
            .mip_levels(levels)
            .array_layers(layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_image(&info, None) }.ctx("vkCreateImage")?;
        // SAFETY: `raw` is a live image of this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = match device.allocate(&AllocationCreateDesc {
            name: desc.name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        }) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound image.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let mut image = Self {
            raw,
            view: vk::ImageView::null(),
            extent: desc.extent,
            format: desc.format,
            allocation: Some(allocation),
            device: device.clone(),
        };
        let alloc = image.allocation.as_ref().ok_or_else(|| GpuError::Setup("no allocation".into()))?;
        // SAFETY: memory from an allocation made for these requirements.
        unsafe { device.raw.bind_image_memory(raw, alloc.memory(), alloc.offset()) }.ctx("vkBindImageMemory")?;
        image.view = match array {
            false => create_view_levels(device, raw, desc.format, levels)?,
            true => create_layer_view(device, raw, desc.format, vk::ImageViewType::TYPE_2D_ARRAY, 0, layers)?,
        };
        device.set_name(raw, desc.name);
        device.set_name(image.view, desc.name);
        Ok(image)
    }
}

/// A 2D view of one mip and layer (also used for swapchain images).
pub fn create_view(device: &Device, image: vk::Image, format: vk::Format) -> GpuResult<vk::ImageView> {
    create_view_levels(device, image, format, 1)
}

/// A 2D view of the first `levels` mip levels of one layer.
fn create_view_levels(device: &Device, image: vk::Image, format: vk::Format, levels: u32) -> GpuResult<vk::ImageView> {
    let info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(color_range(aspect(format)).level_count(levels));
    // SAFETY: `image` is a live image of this device with this format.
    unsafe { device.raw.create_image_view(&info, None) }.ctx("vkCreateImageView")
}

/// A view of `count` layers from `first`.
fn create_layer_view(
    device: &Device,
    image: vk::Image,
    format: vk::Format,
    kind: vk::ImageViewType,
    first: u32,
    count: u32,
) -> GpuResult<vk::ImageView> {
    let range = color_range(aspect(format)).base_array_layer(first).layer_count(count);
    let info = vk::ImageViewCreateInfo::default().image(image).view_type(kind).format(format).subresource_range(range);
    // SAFETY: `image` is a live image of this device with this format and these layers.
    unsafe { device.raw.create_image_view(&info, None) }.ctx("vkCreateImageView")
}

/// A 2D view of one layer of an array [`Image`] (a framebuffer's attachment), destroyed in
/// `Drop`; its owner drops it before the image.
pub struct LayerView {
    pub raw: vk::ImageView,
    device: Arc<Device>,
}

impl LayerView {
    pub fn new(image: &Image, layer: u32) -> GpuResult<Self> {
        let device = image.device.clone();
        let raw = create_layer_view(&device, image.raw, image.format, vk::ImageViewType::TYPE_2D, layer, 1)?;
        Ok(Self { raw, device })
    }
}

impl Drop for LayerView {
    fn drop(&mut self) {
        // SAFETY: owners drop a view only after the fences of the frames that used it.
        unsafe { self.device.raw.destroy_image_view(self.raw, None) };
    }
}

pub fn color_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: owners drop an image only after the fences of the frames that used it.
        unsafe {
            self.device.raw.destroy_image_view(self.view, None);
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(allocation) = self.allocation.take() {
            self.device.free(allocation);
        }
    }
}
