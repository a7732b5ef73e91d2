//! A buffer that owns its handle and its memory and frees both in `Drop`.

use super::device::Device;
use super::error::{GpuError, GpuResult, VkContext};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Creation parameters of a [`Buffer`].
pub struct BufferDesc<'a> {
    pub name: &'a str,
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    /// `CpuToGpu` for per-frame uniforms and staging, `GpuOnly` for meshes, `GpuToCpu` for readback.
    pub location: MemoryLocation,
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: &BufferDesc<'_>) -> GpuResult<Self> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(4))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; the buffer is destroyed in Drop.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.ctx("vkCreateBuffer")?;
        // SAFETY: `raw` is a live buffer of this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device.allocate(&AllocationCreateDesc {
            name: desc.name,
            requirements,
            location: desc.location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unused and unbound.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        let buffer = Self { raw, size: desc.size, allocation: Some(allocation), device: device.clone() };
        let alloc = buffer.allocation.as_ref().ok_or_else(|| GpuError::Setup("no allocation".into()))?;
        // SAFETY: memory and offset come from an allocation made for these requirements.
        unsafe { device.raw.bind_buffer_memory(raw, alloc.memory(), alloc.offset()) }.ctx("vkBindBufferMemory")?;
        device.set_name(raw, desc.name);
        Ok(buffer)
    }

    /// The persistently mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> GpuResult<&[u8]> {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(|| GpuError::Setup("buffer is not host visible".into()))
    }

    pub fn mapped_mut(&mut self) -> GpuResult<&mut [u8]> {
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(|| GpuError::Setup("buffer is not host visible".into()))
    }

    /// Copies `bytes` into a host-visible buffer at `offset`.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> GpuResult<()> {
        let mapped = self.mapped_mut()?;
        let end = offset.checked_add(bytes.len()).filter(|&e| e <= mapped.len());
        let Some(end) = end else {
            return Err(GpuError::Setup(format!("write of {} bytes at {offset} overflows buffer", bytes.len())));
        };
        mapped[offset..end].copy_from_slice(bytes);
        Ok(())
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: owners only drop a buffer once the GPU is done with it: after the fence of
        // its frame slot, or of every frame that used it.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            self.device.free(allocation);
        }
    }
}
