//! The GPU particle system: the slot buffer the compute shader advances and the impostor
//! pass draws, the per-frame-slot simulation and draw blocks, the compute pipelines (one per
//! integrator and collision test) and the recording of a frame's steps with its barriers.
//!
//! Frames in flight: the slot buffer is one buffer shared by every frame. That is safe
//! because each frame's steps begin with a barrier after everything earlier on the queue
//! that read or wrote it (the previous frame's draws and steps), and end with a barrier
//! before this frame's vertex reads; frames are submitted to one queue in order. The blocks
//! the CPU writes are per frame slot, written after that slot's fence.

use super::bindings::Layouts;
use super::particle_data::{DrawBlock, ParticleFrame, ParticleSlot, SimBlock};
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::pipeline::{Pipeline, PipelineLayout, ShaderModule};
use crate::gpu::{shaders, Buffer, BufferDesc, Device, GpuError, GpuResult};
use crate::scene::emitter::{CollisionTest, Integrator};
use crate::shader_interface as si;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

/// Invocations per workgroup of particles.comp.
const GROUP: u32 = 64;

pub struct ParticleSystem {
    // Field order is drop order: sets (pool) before the buffers they point at.
    pipelines: HashMap<(Integrator, CollisionTest), Pipeline>,
    compute_sets: Vec<vk::DescriptorSet>,
    draw_sets: Vec<vk::DescriptorSet>,
    _pool: DescriptorPool,
    sim_blocks: Vec<Buffer>,
    draw_blocks: Vec<Buffer>,
    pub state: Buffer,
    pub slots: u32,
    compute_layout: PipelineLayout,
    _compute_set_layout: DescriptorSetLayout,
    module: ShaderModule,
    /// Steps the slot buffer holds the result of.
    pub steps_done: u64,
    signature: String,
    device: Arc<Device>,
}

impl ParticleSystem {
    /// A system of `slots` particle slots. `noise` is Perlin's permutation table.
    pub fn new(device: &Arc<Device>, layouts: &Layouts, noise: &Buffer, slots: u32) -> GpuResult<Self> {
        use vk::DescriptorType as T;
        let c = vk::ShaderStageFlags::COMPUTE;
        let compute_set_layout = DescriptorSetLayout::new(
            device,
            "particle simulation",
            &[(T::STORAGE_BUFFER, c), (T::STORAGE_BUFFER, c), (T::UNIFORM_BUFFER, c)],
        )?;
        let compute_layout = PipelineLayout::new(device, "particle simulation", &[compute_set_layout.raw], 16)?;
        let n = FRAMES_IN_FLIGHT as u32;
        let size = |ty, descriptor_count| vk::DescriptorPoolSize { ty, descriptor_count };
        let pool = DescriptorPool::new(
            device,
            "particle descriptors",
            2 * n,
            &[size(T::STORAGE_BUFFER, 3 * n), size(T::UNIFORM_BUFFER, 2 * n)],
        )?;
        let state = Buffer::new(
            device,
            &BufferDesc {
                name: "particle slots",
                size: slots.max(1) as u64 * std::mem::size_of::<ParticleSlot>() as u64,
                usage: vk::BufferUsageFlags::STORAGE_BUFFER
                    | vk::BufferUsageFlags::TRANSFER_DST
                    | vk::BufferUsageFlags::TRANSFER_SRC,
                location: MemoryLocation::GpuOnly,
            },
        )?;
        let host = |name: String, size: usize, usage| {
            Buffer::new(
                device,
                &BufferDesc { name: &name, size: size as u64, usage, location: MemoryLocation::CpuToGpu },
            )
        };
        let (mut sim_blocks, mut draw_blocks, mut compute_sets, mut draw_sets) = (vec![], vec![], vec![], vec![]);
        for slot in 0..FRAMES_IN_FLIGHT {
            let sim = host(
                format!("frame {slot} particle simulation"),
                size_of::<SimBlock>(),
                vk::BufferUsageFlags::STORAGE_BUFFER,
            )?;
            let draw = host(
                format!("frame {slot} particle draws"),
                size_of::<DrawBlock>(),
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            )?;
            let (cs, ds) = (pool.allocate(&compute_set_layout)?, pool.allocate(&layouts.particle_set)?);
            // SAFETY: fresh sets no command buffer has used; the buffers live in this system
            // as long as the sets (the pool is dropped first).
            unsafe {
                descriptor::write_buffer(device, cs, 0, T::STORAGE_BUFFER, state.raw, vk::WHOLE_SIZE);
                descriptor::write_buffer(device, cs, 1, T::STORAGE_BUFFER, sim.raw, sim.size);
                descriptor::write_buffer(device, cs, 2, T::UNIFORM_BUFFER, noise.raw, noise.size);
                descriptor::write_buffer(device, ds, 0, T::STORAGE_BUFFER, state.raw, vk::WHOLE_SIZE);
                descriptor::write_buffer(device, ds, 1, T::UNIFORM_BUFFER, draw.raw, draw.size);
            }
            sim_blocks.push(sim);
            draw_blocks.push(draw);
            compute_sets.push(cs);
            draw_sets.push(ds);
        }
        Ok(Self {
            pipelines: HashMap::new(),
            compute_sets,
            draw_sets,
            _pool: pool,
            sim_blocks,
            draw_blocks,
            state,
            slots,
            compute_layout,
            _compute_set_layout: compute_set_layout,
            module: ShaderModule::new(device, "particles.comp", shaders::PARTICLES_COMP)?,
            steps_done: 0,
            signature: String::new(),
            device: device.clone(),
        })
    }

    /// The draw set (slots, draw block) of frame slot `slot`.
    pub fn draw_set(&self, slot: usize) -> vk::DescriptorSet {
        self.draw_sets[slot]
    }

    /// Makes the compute pipeline for the frame and writes its blocks into slot `slot`.
    ///
    /// # Safety
    /// Slot `slot`'s fence must have signalled (no pending frame reads its blocks).
    pub unsafe fn prepare(&mut self, slot: usize, frame: &ParticleFrame, cache: vk::PipelineCache) -> GpuResult<()> {
        let key = (frame.integrator, frame.collisions);
        if !self.pipelines.contains_key(&key) {
            let name = format!("particles {} {:?}", frame.integrator.name(), frame.collisions);
            let constants = [
                (si::SPEC_INTEGRATOR, frame.integrator.index()),
                (si::SPEC_DISCRETE, (frame.collisions == CollisionTest::Discrete) as u32),
            ];
            let pipeline = Pipeline::compute_specialized(
                &self.device,
                cache,
                &name,
                &self.module,
                self.compute_layout.raw,
                &constants,
            )?;
            self.pipelines.insert(key, pipeline);
        }
        self.sim_blocks[slot].write(0, bytemuck::bytes_of(&*frame.sim))?;
        self.draw_blocks[slot].write(0, bytemuck::bytes_of(&frame.draw))?;
        Ok(())
    }

    /// Records the steps from the state the slot buffer holds to `frame.target_step`,
    /// starting over first when the frame's emitters differ or its target lies behind.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass; [`prepare`](Self::prepare) ran for
    /// this frame and slot.
    pub unsafe fn record_steps(&mut self, cmd: vk::CommandBuffer, slot: usize, frame: &ParticleFrame) -> GpuResult<()> {
        let d = &self.device.raw;
        use vk::AccessFlags as A;
        use vk::PipelineStageFlags as S;
        let barrier = |src: S, dst: S, src_access: A, dst_access: A| {
            let b = vk::MemoryBarrier::default().src_access_mask(src_access).dst_access_mask(dst_access);
            // SAFETY: `cmd` is recording outside a render pass (the caller's guarantee).
            unsafe { d.cmd_pipeline_barrier(cmd, src, dst, vk::DependencyFlags::empty(), &[b], &[], &[]) };
        };
        let signature = frame.signature();
        let rw = A::SHADER_READ | A::SHADER_WRITE;
        if signature != self.signature || frame.target_step < self.steps_done {
            // Orders earlier frames' steps (writes) and draws (reads) before the fill.
            barrier(S::COMPUTE_SHADER | S::VERTEX_SHADER, S::TRANSFER, A::SHADER_WRITE, A::TRANSFER_WRITE);
            // Every word 0xFFFFFFFF: every slot's key is NONE (empty).
            // SAFETY: recording outside a render pass; the buffer has TRANSFER_DST usage.
            unsafe { d.cmd_fill_buffer(cmd, self.state.raw, 0, vk::WHOLE_SIZE, u32::MAX) };
            // Orders the fill before the first step's reads and writes.
            barrier(S::TRANSFER, S::COMPUTE_SHADER, A::TRANSFER_WRITE, rw);
            self.steps_done = 0;
            self.signature = signature;
        }
        let pipeline = self
            .pipelines
            .get(&(frame.integrator, frame.collisions))
            .ok_or_else(|| GpuError::Setup("particle pipeline was never created".into()))?;
        if frame.target_step > self.steps_done {
            // Orders the previous frame's steps (writes) and draws (reads, a write-after-read
            // hazard) before this frame's first step.
            barrier(S::COMPUTE_SHADER | S::VERTEX_SHADER, S::COMPUTE_SHADER, A::SHADER_WRITE, rw);
            // SAFETY: recording; the set and pipeline live in this system.
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
                let sets = [self.compute_sets[slot]];
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.compute_layout.raw, 0, &sets, &[]);
            }
            let dt = frame.time_step;
            for n in self.steps_done..frame.target_step {
                if n > self.steps_done {
                    // Orders step n − 1's writes before step n reads and writes the slots.
                    barrier(S::COMPUTE_SHADER, S::COMPUTE_SHADER, A::SHADER_WRITE, rw);
                }
                for (i, run) in frame.emitters.iter().enumerate() {
                    let e = &run.emitter;
                    let push = [i as u32, n as u32, e.emitted(n, dt) as u32, e.emitted(n + 1, dt) as u32];
                    let stages =
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
                    // SAFETY: recording with the compute pipeline bound; 16 push bytes declared.
                    unsafe {
                        d.cmd_push_constants(cmd, self.compute_layout.raw, stages, 0, bytemuck::bytes_of(&push));
                        d.cmd_dispatch(cmd, e.max_count.div_ceil(GROUP), 1, 1);
                    }
                }
            }
            self.steps_done = frame.target_step;
        }
        // Orders the steps' writes before the impostors' vertex shader reads the slots.
        barrier(S::COMPUTE_SHADER | S::TRANSFER, S::VERTEX_SHADER, A::SHADER_WRITE | A::TRANSFER_WRITE, A::SHADER_READ);
        Ok(())
    }

    /// Copies the slot buffer to the host (tests and the bench); waits for the GPU.
    pub fn read_slots(&self, pool: &crate::gpu::command::CommandPool) -> GpuResult<Vec<ParticleSlot>> {
        let readback = Buffer::new(
            &self.device,
            &BufferDesc {
                name: "particle readback",
                size: self.state.size,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        pool.run_once(|cmd| {
            let d = &self.device.raw;
            use vk::PipelineStageFlags as S;
            let region = [vk::BufferCopy { src_offset: 0, dst_offset: 0, size: self.state.size }];
            // SAFETY: `cmd` is recording; both buffers outlive run_once, which waits.
            unsafe {
                // Orders earlier steps' writes before the copy, and the copy before the host read.
                let before = vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::TRANSFER_READ);
                let flags = vk::DependencyFlags::empty();
                d.cmd_pipeline_barrier(cmd, S::COMPUTE_SHADER | S::TRANSFER, S::TRANSFER, flags, &[before], &[], &[]);
                d.cmd_copy_buffer(cmd, self.state.raw, readback.raw, &region);
                let after = vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::HOST_READ);
                d.cmd_pipeline_barrier(cmd, S::TRANSFER, S::HOST, flags, &[after], &[], &[]);
            }
        })?;
        let bytes = readback.mapped()?;
        let n = self.slots as usize * std::mem::size_of::<ParticleSlot>();
        Ok(bytes[..n].chunks_exact(size_of::<ParticleSlot>()).map(bytemuck::pod_read_unaligned).collect())
    }
}

use std::mem::size_of;
