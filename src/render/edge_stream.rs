//! Each frame slot's mesh edges: the frame's kept edges (`render::select`), written
//! into the slot's host-visible storage buffer (grown to fit), which set 3 of the mesh edge
//! layout binds.

use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Edges each slot holds before its first growth.
const INITIAL_EDGES: usize = 1024;

struct Slot {
    buffer: Buffer,
    capacity: usize,
    set: vk::DescriptorSet,
}

pub struct EdgeStream {
    // Field order is drop order; the pool frees the sets.
    slots: Vec<Slot>,
    _pool: DescriptorPool,
    device: Arc<Device>,
}

/// A kept edge as mesh_edges.vert reads it (its `Edge`, std430): endpoint `a` with the
/// `EDGE_*` kind in w, endpoint `b` (object space). The faces' normals stay on the CPU, which
/// chose the edge with them.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuEdge {
    pub a: [f32; 4],
    pub b: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<GpuEdge>() == 32);

impl EdgeStream {
    pub fn new(device: &Arc<Device>, layout: &DescriptorSetLayout) -> GpuResult<Self> {
        let n = FRAMES_IN_FLIGHT as u32;
        let sizes = [vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: n }];
        let pool = DescriptorPool::new(device, "mesh edge streams", n, &sizes)?;
        let mut slots = Vec::new();
        for slot in 0..FRAMES_IN_FLIGHT {
            let set = pool.allocate(layout)?;
            let buffer = edge_buffer(device, slot, INITIAL_EDGES)?;
            // SAFETY: a fresh set no command buffer has used; the buffer lives beside it.
            unsafe { point(device, set, &buffer) };
            slots.push(Slot { buffer, capacity: INITIAL_EDGES, set });
        }
        Ok(Self { slots, _pool: pool, device: device.clone() })
    }

    pub fn set(&self, slot: usize) -> vk::DescriptorSet {
        self.slots[slot].set
    }

    /// Writes `records` into slot `slot`'s buffer.
    ///
    /// # Safety
    /// Slot `slot`'s fence must have signalled: no pending frame reads its buffer or set.
    pub unsafe fn upload(&mut self, slot: usize, records: &[GpuEdge]) -> GpuResult<()> {
        let s = &mut self.slots[slot];
        if records.len() > s.capacity {
            let capacity = records.len().next_power_of_two();
            s.buffer = edge_buffer(&self.device, slot, capacity)?;
            s.capacity = capacity;
            // SAFETY: guaranteed by the caller; the set now points at the buffer it holds.
            unsafe { point(&self.device, s.set, &s.buffer) };
        }
        s.buffer.write(0, bytemuck::cast_slice(records))
    }
}

fn edge_buffer(device: &Arc<Device>, slot: usize, capacity: usize) -> GpuResult<Buffer> {
    let name = format!("frame {slot} mesh edges");
    let size = (std::mem::size_of::<GpuEdge>() * capacity) as u64;
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
    Buffer::new(device, &BufferDesc { name: &name, size, usage, location: MemoryLocation::CpuToGpu })
}

/// # Safety
/// No pending command buffer may use `set`; `buffer` must outlive its uses.
unsafe fn point(device: &Device, set: vk::DescriptorSet, buffer: &Buffer) {
    // SAFETY: guaranteed by the caller.
    unsafe { descriptor::write_buffer(device, set, 0, vk::DescriptorType::STORAGE_BUFFER, buffer.raw, vk::WHOLE_SIZE) };
}
