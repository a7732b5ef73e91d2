//! One frame slot's lights and light lists (render/light_tiles.rs): host-visible storage
//! buffers at bindings 3 and 4 of the slot's globals set, each grown to fit.

use super::light_tiles::LightTiles;
use crate::gpu::descriptor;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Bytes of each buffer before its first growth.
const INITIAL_BYTES: u64 = 4096;
/// The globals set's bindings of the lights and the lists.
const BINDINGS: [u32; 2] = [3, 4];

pub struct LightBuffers {
    lights: Buffer,
    lists: Buffer,
}

impl LightBuffers {
    /// Frame slot `slot`'s buffers, pointed at by `set` (a fresh globals set no command
    /// buffer has used).
    pub fn new(device: &Arc<Device>, slot: usize, set: vk::DescriptorSet) -> GpuResult<Self> {
        let lights = storage_buffer(device, &format!("frame {slot} lights"), INITIAL_BYTES)?;
        let lists = storage_buffer(device, &format!("frame {slot} light lists"), INITIAL_BYTES)?;
        // SAFETY: the set is fresh (guaranteed by the caller); the buffers live in `Self`
        // beside it.
        unsafe {
            point(device, set, BINDINGS[0], &lights);
            point(device, set, BINDINGS[1], &lists);
        }
        Ok(Self { lights, lists })
    }

    /// Writes the frame's lights and lists, each buffer replaced by a larger one (the next
    /// power of two), and `set` pointed at it, where they do not fit.
    ///
    /// # Safety
    /// The slot's fence must have signalled: only its finished frames used the old buffers
    /// and `set`.
    pub unsafe fn write(
        &mut self,
        device: &Arc<Device>,
        (slot, set): (usize, vk::DescriptorSet),
        tiles: &LightTiles,
    ) -> GpuResult<()> {
        let lights: &[u8] = bytemuck::cast_slice(&tiles.lights);
        let lists: &[u8] = bytemuck::cast_slice(&tiles.data);
        let buffers = [(&mut self.lights, lights, "lights"), (&mut self.lists, lists, "light lists")];
        for ((buffer, bytes, name), binding) in buffers.into_iter().zip(BINDINGS) {
            if bytes.len() as u64 > buffer.size {
                let size = (bytes.len() as u64).next_power_of_two();
                *buffer = storage_buffer(device, &format!("frame {slot} {name}"), size)?;
                // SAFETY: guaranteed by the caller; the set now points at the buffer it holds.
                unsafe { point(device, set, binding, buffer) };
            }
            buffer.write(0, bytes)?;
        }
        Ok(())
    }
}

/// A host-visible storage buffer of `size` bytes.
fn storage_buffer(device: &Arc<Device>, name: &str, size: u64) -> GpuResult<Buffer> {
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
    Buffer::new(device, &BufferDesc { name, size, usage, location: MemoryLocation::CpuToGpu })
}

/// # Safety
/// No pending command buffer may use `set`; `buffer` must outlive its uses.
unsafe fn point(device: &Device, set: vk::DescriptorSet, binding: u32, buffer: &Buffer) {
    // SAFETY: guaranteed by the caller.
    unsafe {
        descriptor::write_buffer(device, set, binding, vk::DescriptorType::STORAGE_BUFFER, buffer.raw, vk::WHOLE_SIZE)
    };
}
