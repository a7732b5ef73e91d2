//! Physical-device choice, the logical device, its graphics queue and the memory allocator.

use super::error::{GpuError, GpuResult, VkContext};
use super::instance::Instance;
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, Allocator, AllocatorCreateDesc};

use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

/// Creation parameters of a [`Device`].
#[derive(Default)]
pub struct DeviceDesc<'a> {
    /// Pick the first device whose name contains this (case-insensitive) substring.
    pub name_contains: Option<String>,
    /// A surface the queue must be able to present to (the viewer); `None` when headless.
    pub surface: Option<(&'a ash::khr::surface::Instance, vk::SurfaceKHR)>,
}

/// What we know about a candidate GPU, enough to rank it.
#[derive(Clone, Debug)]
pub struct Adapter {
    pub raw: vk::PhysicalDevice,
    pub name: String,
    pub kind: vk::PhysicalDeviceType,
    pub queue_family: u32,
}

/// Rank by device type: a discrete GPU first, a CPU implementation (lavapipe) last.
pub fn type_rank(kind: vk::PhysicalDeviceType) -> u32 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::OTHER => 3,
        _ => 4, // CPU
    }
}

/// Chooses among candidates: the `--device` substring when given, else the best type.
pub fn choose_adapter(candidates: &[Adapter], name_contains: Option<&str>) -> Result<Adapter, String> {
    if let Some(wanted) = name_contains {
        let wanted = wanted.to_lowercase();
        return candidates.iter().find(|a| a.name.to_lowercase().contains(&wanted)).cloned().ok_or_else(|| {
            let names: Vec<&str> = candidates.iter().map(|a| a.name.as_str()).collect();
            format!("no Vulkan device matches --device {wanted:?}; available: {names:?}")
        });
    }
    candidates
        .iter()
        .min_by_key(|a| type_rank(a.kind))
        .cloned()
        .ok_or_else(|| "no Vulkan device with a graphics queue was found".to_string())
}

pub struct Device {
    pub raw: ash::Device,
    pub instance: Arc<Instance>,
    pub physical: vk::PhysicalDevice,
    pub properties: vk::PhysicalDeviceProperties,
    pub name: String,
    pub queue_family: u32,
    pub queue: vk::Queue,
    /// Nanoseconds per timestamp tick, or `None` when the queue has no timestamps.
    pub timestamp_period: Option<f64>,
    /// `shaderInt64` and `shaderBufferInt64Atomics` are enabled (the particle splat).
    pub atomic_int64: bool,
    /// `fragmentStoresAndAtomics` is enabled (the particle splat's resolve).
    pub fragment_stores: bool,
    /// `independentBlend` is enabled (colour attachments with different write masks).
    pub independent_blend: bool,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
}

impl Device {
    pub fn new(instance: Arc<Instance>, desc: &DeviceDesc<'_>) -> GpuResult<Arc<Self>> {
        let adapters = enumerate(&instance, desc)?;
        let adapter = choose_adapter(&adapters, desc.name_contains.as_deref()).map_err(GpuError::Setup)?;
        let inst = &instance.raw;
        // SAFETY: `adapter.raw` came from this instance.
        let (properties, features, families) = unsafe {
            (
                inst.get_physical_device_properties(adapter.raw),
                inst.get_physical_device_features(adapter.raw),
                inst.get_physical_device_queue_family_properties(adapter.raw),
            )
        };
        let family = families[adapter.queue_family as usize];
        let timestamp_period = (properties.limits.timestamp_compute_and_graphics == vk::TRUE
            && family.timestamp_valid_bits > 0)
            .then_some(properties.limits.timestamp_period as f64);

        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(adapter.queue_family)
            .queue_priorities(&priorities)];
        let mut extensions = Vec::new();
        if desc.surface.is_some() {
            extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        // Optional features, enabled where offered: 64-bit buffer atomics let the particle
        // splat (render/particles.rs) keep the nearest particle per pixel in one atomicMin,
        // and its resolve clears the words it read; without both every particle is drawn as a
        // rasterized impostor.
        let mut offered12 = vk::PhysicalDeviceVulkan12Features::default();
        if properties.api_version >= vk::API_VERSION_1_2 {
            let mut query = vk::PhysicalDeviceFeatures2::default().push_next(&mut offered12);
            // SAFETY: `adapter.raw` came from this instance, which is Vulkan 1.2, as is the device.
            unsafe { inst.get_physical_device_features2(adapter.raw, &mut query) };
        }
        let atomic_int64 = features.shader_int64 == vk::TRUE && offered12.shader_buffer_int64_atomics == vk::TRUE;
        // The splat's resolve resets the words it read (a store from a fragment shader).
        let fragment_stores = features.fragment_stores_and_atomics == vk::TRUE;
        // Draws that leave one G-buffer target alone (an empty write mask on it) beside the
        // others: without it they write every target.
        let independent_blend = features.independent_blend == vk::TRUE;
        let enabled = vk::PhysicalDeviceFeatures::default()
            .shader_int64(atomic_int64)
            .fragment_stores_and_atomics(fragment_stores)
            .independent_blend(independent_blend);
        let mut enabled12 = vk::PhysicalDeviceVulkan12Features::default().shader_buffer_int64_atomics(atomic_int64);
        let mut create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&extensions)
            .enabled_features(&enabled);
        if properties.api_version >= vk::API_VERSION_1_2 {
            create_info = create_info.push_next(&mut enabled12);
        }
        // SAFETY: the create info points at locals that outlive the call.
        let raw = unsafe { inst.create_device(adapter.raw, &create_info, None) }.ctx("vkCreateDevice")?;
        // SAFETY: queue 0 of the family we asked for exists.
        let queue = unsafe { raw.get_device_queue(adapter.queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: inst.clone(),
            device: raw.clone(),
            physical_device: adapter.raw,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(source) => {
                // SAFETY: nothing else was created on this device.
                unsafe { raw.destroy_device(None) };
                return Err(GpuError::Alloc { name: "allocator".into(), source });
            }
        };
        let debug_utils = instance.validation.then(|| ash::ext::debug_utils::Device::new(inst, &raw));
        let device = Arc::new(Self {
            raw,
            physical: adapter.raw,
            properties,
            name: adapter.name,
            queue_family: adapter.queue_family,
            queue,
            timestamp_period,
            atomic_int64,
            fragment_stores,
            independent_blend,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug_utils,
            instance,
        });
        device.set_name(device.queue, "graphics queue");
        Ok(device)
    }

    /// True when the device is a CPU implementation such as lavapipe.
    pub fn is_cpu(&self) -> bool {
        self.properties.device_type == vk::PhysicalDeviceType::CPU
    }

    /// Names a Vulkan object for validation messages and debuggers (no-op without validation).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(utils) = &self.debug_utils else { return };
        let Ok(name) = std::ffi::CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // SAFETY: the handle belongs to this device; a failure to name is harmless.
        let _ = unsafe { utils.set_debug_utils_object_name(&info) };
    }

    pub fn allocate(&self, desc: &AllocationCreateDesc<'_>) -> GpuResult<Allocation> {
        let mut allocator = self.allocator.lock().map_err(|_| GpuError::Setup("allocator lock poisoned".into()))?;
        allocator.allocate(desc).map_err(|source| GpuError::Alloc { name: desc.name.to_string(), source })
    }

    pub fn free(&self, allocation: Allocation) {
        if let Ok(mut allocator) = self.allocator.lock() {
            if let Err(e) = allocator.free(allocation) {
                log::warn!("freeing GPU memory failed: {e}");
            }
        }
    }

    /// Waits until the GPU is idle (shutdown, swapchain recreation).
    pub fn wait_idle(&self) -> GpuResult<()> {
        // SAFETY: plain device call; no other thread submits concurrently in illum.
        unsafe { self.raw.device_wait_idle() }.ctx("vkDeviceWaitIdle")
    }

    /// The stride of per-node uniform blocks: `size` rounded up to the offset alignment.
    pub fn uniform_stride(&self, size: u64) -> u64 {
        let align = self.properties.limits.min_uniform_buffer_offset_alignment.max(1);
        size.div_ceil(align) * align
    }
}

fn enumerate(instance: &Instance, desc: &DeviceDesc<'_>) -> GpuResult<Vec<Adapter>> {
    let inst = &instance.raw;
    // SAFETY: plain enumeration.
    let physicals = unsafe { inst.enumerate_physical_devices() }.ctx("vkEnumeratePhysicalDevices")?;
    let mut adapters = Vec::new();
    for raw in physicals {
        // SAFETY: `raw` came from this instance.
        let (props, families) = unsafe {
            (inst.get_physical_device_properties(raw), inst.get_physical_device_queue_family_properties(raw))
        };
        let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        let family = families.iter().enumerate().position(|(i, f)| {
            let graphics = f.queue_flags.contains(vk::QueueFlags::GRAPHICS);
            let present = match desc.surface {
                // SAFETY: the surface was created from this instance.
                Some((loader, surface)) => unsafe {
                    loader.get_physical_device_surface_support(raw, i as u32, surface).unwrap_or(false)
                },
                None => true,
            };
            graphics && present
        });
        if let Some(family) = family {
            adapters.push(Adapter { raw, name, kind: props.device_type, queue_family: family as u32 });
        }
    }
    Ok(adapters)
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every resource created on this device holds an Arc to it and is already
        // dropped; we wait for the GPU, free the allocator's memory blocks, then the device.
        unsafe {
            let _ = self.raw.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}

/// Human-readable device type for logs.
pub fn type_name(kind: vk::PhysicalDeviceType) -> &'static str {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}
