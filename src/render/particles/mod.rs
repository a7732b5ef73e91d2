//! The GPU particle system: the slot buffer the compute shader advances and the impostor
//! pass draws, the per-frame-slot simulation and draw blocks, the compute pipelines (one per
//! integrator and collision test) and the recording of a frame's steps with its barriers;
//! then the splat (`particle_splat.comp`), which sorts each frame's particles into those it
//! keeps per pixel (resolved by `particle_resolve.*` once per covered pixel) and those left
//! to the rasterized impostors (indirect draws of `particle.*`).
//!
//! Frames in flight: the slot buffer is one buffer shared by every frame. That is safe
//! because each frame's steps begin with a barrier after everything earlier on the queue
//! that read or wrote it (the previous frame's draws and steps), and end with a barrier
//! before this frame's vertex reads; frames are submitted to one queue in order. The blocks
//! the CPU writes, and the splat's buffers, are per frame slot, written after that slot's
//! fence (the splat's also behind a barrier after the slot's previous draws).

mod compute;

use super::bindings::Layouts;
use super::particle_data::{DrawBlock, ParticleFrame, ParticleSlot, SimBlock};
use crate::gpu::barrier::{self, Use};
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::pipeline::{Pipeline, PipelineLayout, ShaderModule};
use crate::gpu::{shaders, Buffer, BufferDesc, Device, GpuError, GpuResult};
use crate::scene::emitter::{CollisionTest, Integrator};
use crate::shader_interface::{self as si, MAX_EMITTERS, MAX_VIEWS, SPLAT_TILE};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

/// Invocations per workgroup of particles.comp and particle_splat.comp.
const GROUP: u32 = 64;

/// Indirect draws in a slot's draw buffer: impostors per (view, emitter), tiles per view.
const DRAWS: usize = MAX_VIEWS * MAX_EMITTERS + MAX_VIEWS;

/// Where the parts of the splat's list buffer start (u32 words), as particle_draw.glsl's
/// `impostor_list`, `tile_list` and `tile_flags` compute them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplatLayout {
    pub slots: u32,
    pub width: u32,
    pub height: u32,
}

impl SplatLayout {
    pub fn tiles(&self) -> u32 {
        self.width.div_ceil(SPLAT_TILE as u32) * self.height.div_ceil(SPLAT_TILE as u32)
    }
    pub fn impostor_list(&self, view: u32, first_slot: u32) -> u32 {
        view * self.slots + first_slot
    }
    pub fn tile_list(&self, view: u32) -> u32 {
        MAX_VIEWS as u32 * self.slots + view * self.tiles()
    }
    fn tile_flags(&self) -> u32 {
        MAX_VIEWS as u32 * (self.slots + self.tiles())
    }
    fn list_words(&self) -> u32 {
        self.tile_flags() + self.tiles()
    }
    /// Byte offsets in the draw buffer of the impostor draw of (view, emitter) and of the
    /// tile draw of a view.
    pub fn impostor_draw(view: u32, emitter: u32) -> u64 {
        (view as u64 * MAX_EMITTERS as u64 + emitter as u64) * DRAW_BYTES
    }
    pub fn tile_draw(view: u32) -> u64 {
        (MAX_VIEWS as u64 * MAX_EMITTERS as u64 + view as u64) * DRAW_BYTES
    }
}

const DRAW_BYTES: u64 = std::mem::size_of::<vk::DrawIndirectCommand>() as u64;

/// One frame slot's splat buffers: the nearest particle per G-buffer pixel (64-bit words),
/// the lists (impostor slots, resolve tiles, tile flags) and the indirect draws.
struct SplatBuffers {
    vis: Buffer,
    /// The words hold no all-ones yet (made, not yet filled); afterwards the resolve keeps them.
    vis_fresh: std::cell::Cell<bool>,
    lists: Buffer,
    draws: Buffer,
    layout: SplatLayout,
}

pub struct ParticleSystem {
    // Field order is drop order: sets (pool) before the buffers they point at.
    pipelines: HashMap<(Integrator, CollisionTest), Pipeline>,
    compute_sets: Vec<vk::DescriptorSet>,
    draw_sets: Vec<vk::DescriptorSet>,
    _pool: DescriptorPool,
    splat: Vec<Option<SplatBuffers>>,
    /// The list-only variant and the splat (64-bit atomics); made on first use.
    splat_pipelines: [Option<Pipeline>; 2],
    /// Set 0 (globals) + set 1 (particle drawing): the renderer's particle layout.
    draw_layout: vk::PipelineLayout,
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
            &[size(T::STORAGE_BUFFER, 6 * n), size(T::UNIFORM_BUFFER, 2 * n)],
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
            splat: (0..FRAMES_IN_FLIGHT).map(|_| None).collect(),
            splat_pipelines: [None, None],
            draw_layout: layouts.particles.raw,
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

    /// Makes the compute pipelines `frame` needs and does not have yet: its integrator's
    /// simulation and its splat (or list) pass. The renderer runs this beside the graphics
    /// pipelines' creation, on a thread of its own (on a CPU driver pipeline creation is most
    /// of the first frame's time).
    pub fn ensure_pipelines(&mut self, frame: &ParticleFrame, cache: vk::PipelineCache) -> GpuResult<()> {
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
        let variant = self.splat_variant(frame.splat);
        if self.splat_pipelines[variant].is_none() {
            let (name, code) = match variant {
                0 => ("particle_list.comp", shaders::PARTICLE_LIST_COMP),
                _ => ("particle_splat.comp", shaders::PARTICLE_SPLAT_COMP),
            };
            let module = ShaderModule::new(&self.device, name, code)?;
            // The module may go once the pipeline exists.
            let pipeline = Pipeline::compute_specialized(&self.device, cache, name, &module, self.draw_layout, &[])?;
            self.splat_pipelines[variant] = Some(pipeline);
        }
        Ok(())
    }

    /// Whether the compute pipelines `frame` needs exist.
    pub fn has_pipelines(&self, frame: &ParticleFrame) -> bool {
        self.pipelines.contains_key(&(frame.integrator, frame.collisions))
            && self.splat_pipelines[self.splat_variant(frame.splat)].is_some()
    }

    /// Makes the compute pipelines for the frame (where [`ensure_pipelines`](Self::ensure_pipelines)
    /// has not) and writes its blocks into slot `slot`.
    ///
    /// # Safety
    /// Slot `slot`'s fence must have signalled (no pending frame reads its blocks).
    pub unsafe fn prepare(
        &mut self,
        slot: usize,
        frame: &ParticleFrame,
        cache: vk::PipelineCache,
        gbuffer: vk::Extent2D,
    ) -> GpuResult<()> {
        self.ensure_pipelines(frame, cache)?;
        self.sim_blocks[slot].write(0, bytemuck::bytes_of(&*frame.sim))?;
        let mut draw = frame.draw;
        draw.counts[2] = gbuffer.width;
        draw.counts[3] = gbuffer.height;
        self.draw_blocks[slot].write(0, bytemuck::bytes_of(&draw))?;
        let layout = SplatLayout { slots: self.slots, width: gbuffer.width, height: gbuffer.height };
        if self.splat[slot].as_ref().is_none_or(|b| b.layout != layout) {
            self.splat[slot] = None;
            let buffers = self.splat_buffers(slot, layout)?;
            // SAFETY: the slot's fence signalled (the caller's guarantee): no pending frame
            // uses this set, and the buffers it pointed at go only now.
            unsafe {
                let (d, set) = (&self.device, self.draw_sets[slot]);
                use vk::DescriptorType as T;
                descriptor::write_buffer(d, set, 2, T::STORAGE_BUFFER, buffers.vis.raw, vk::WHOLE_SIZE);
                descriptor::write_buffer(d, set, 3, T::STORAGE_BUFFER, buffers.lists.raw, vk::WHOLE_SIZE);
                descriptor::write_buffer(d, set, 4, T::STORAGE_BUFFER, buffers.draws.raw, vk::WHOLE_SIZE);
            }
            self.splat[slot] = Some(buffers);
        }
        Ok(())
    }

    /// 1 when the frame's particles are splatted (asked, and the device has 64-bit atomics),
    /// 0 when every one is rasterized.
    fn splat_variant(&self, asked: bool) -> usize {
        (asked && can_splat(&self.device)) as usize
    }

    /// The indirect draws of slot `slot` (prepared).
    pub fn draw_buffer(&self, slot: usize) -> GpuResult<(vk::Buffer, SplatLayout)> {
        let b = self.splat[slot].as_ref().ok_or_else(|| GpuError::Setup("particle splat not prepared".into()))?;
        Ok((b.draws.raw, b.layout))
    }

    fn splat_buffers(&self, slot: usize, layout: SplatLayout) -> GpuResult<SplatBuffers> {
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST;
        let make = |what: &str, size: u64, usage| {
            let name = format!("frame {slot} particle {what}");
            Buffer::new(&self.device, &BufferDesc { name: &name, size, usage, location: MemoryLocation::GpuOnly })
        };
        // The per-pixel words only where the splat can run.
        let pixels = if self.splat_variant(true) == 1 { layout.width as u64 * layout.height as u64 } else { 1 };
        Ok(SplatBuffers {
            vis: make("splat words", pixels * 8, storage)?,
            vis_fresh: std::cell::Cell::new(true),
            lists: make("lists", layout.list_words() as u64 * 4, storage)?,
            draws: make("indirect draws", DRAWS as u64 * DRAW_BYTES, storage | vk::BufferUsageFlags::INDIRECT_BUFFER)?,
            layout,
        })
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
            use vk::{AccessFlags as A, PipelineStageFlags as S};
            let region = [vk::BufferCopy { src_offset: 0, dst_offset: 0, size: self.state.size }];
            // SAFETY: `cmd` is recording; both buffers outlive run_once, which waits.
            unsafe {
                // Orders earlier steps' writes before the copy, and the copy before the host read.
                let written = Use::new(S::COMPUTE_SHADER | S::TRANSFER, A::SHADER_WRITE | A::TRANSFER_WRITE);
                barrier::memory(d, cmd, written, Use::TRANSFER_READ);
                d.cmd_copy_buffer(cmd, self.state.raw, readback.raw, &region);
                barrier::memory(d, cmd, Use::TRANSFER_WRITE, Use::HOST_READ);
            }
        })?;
        let bytes = readback.mapped()?;
        let n = self.slots as usize * std::mem::size_of::<ParticleSlot>();
        Ok(bytes[..n].chunks_exact(size_of::<ParticleSlot>()).map(bytemuck::pod_read_unaligned).collect())
    }
}

use std::mem::size_of;

/// Whether `device` can splat particles (64-bit atomics and stores from fragment shaders);
/// without, every particle is rasterized as an impostor.
pub fn can_splat(device: &Device) -> bool {
    device.atomic_int64 && device.fragment_stores
}
