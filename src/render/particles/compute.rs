//! The particle system's compute work each frame: the simulation's steps, and the splat that
//! decides which particles each pixel keeps and which are rasterized as impostors.

use super::{ParticleSystem, DRAWS, DRAW_BYTES, GROUP};
use crate::gpu::barrier::{self, Use};
use crate::gpu::{GpuError, GpuResult};
use crate::render::particle_data::ParticleFrame;
use crate::shader_interface::{MAX_EMITTERS, MAX_VIEWS};
use ash::vk;

impl ParticleSystem {
    /// Records the splat for the frame's `views` after its steps: clears the slot's words,
    /// flags and draw counts, then sorts every particle into the per-pixel words or the
    /// impostor lists. `globals` is the slot's set 0.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass, after [`record_steps`](Self::record_steps);
    /// [`prepare`](Self::prepare) ran for this frame and slot; `globals` holds this frame's views.
    pub unsafe fn record_splat(
        &self,
        cmd: vk::CommandBuffer,
        slot: usize,
        frame: &ParticleFrame,
        globals: vk::DescriptorSet,
        views: u32,
    ) -> GpuResult<()> {
        let d = &self.device.raw;
        use vk::AccessFlags as A;
        use vk::PipelineStageFlags as S;
        // SAFETY: `cmd` is recording outside a render pass (the caller's guarantee).
        let barrier = |src: S, dst: S, src_access: A, dst_access: A| unsafe {
            barrier::memory(d, cmd, Use::new(src, src_access), Use::new(dst, dst_access))
        };
        let variant = self.splat_variant(frame.splat);
        let (Some(b), Some(pipeline)) = (self.splat[slot].as_ref(), self.splat_pipelines[variant].as_ref()) else {
            return Err(GpuError::Setup("particle splat not prepared".into()));
        };
        let draws: Vec<vk::DrawIndirectCommand> = (0..DRAWS)
            .map(|i| vk::DrawIndirectCommand {
                vertex_count: if i < MAX_VIEWS * MAX_EMITTERS { 3 } else { 6 },
                instance_count: 0,
                first_vertex: 0,
                first_instance: 0,
            })
            .collect();
        let words = |n: u32| n as u64 * 4;
        let read = A::SHADER_READ | A::INDIRECT_COMMAND_READ;
        // SAFETY: recording outside a render pass; the buffers have TRANSFER_DST usage and
        // live in this system; the sets were written in `prepare`.
        unsafe {
            // Orders this slot's previous draws (list and indirect reads; the resolve's word
            // reads and resets) before the clears and this splat.
            let (src, dst) =
                (S::VERTEX_SHADER | S::FRAGMENT_SHADER | S::DRAW_INDIRECT, S::TRANSFER | S::COMPUTE_SHADER);
            let dst_access = A::TRANSFER_WRITE | A::SHADER_READ | A::SHADER_WRITE;
            barrier(src, dst, read | A::SHADER_WRITE, dst_access);
            if variant == 1 && b.vis_fresh.replace(false) {
                d.cmd_fill_buffer(cmd, b.vis.raw, 0, vk::WHOLE_SIZE, u32::MAX); // no particle anywhere
            }
            let flags = b.layout.tile_flags();
            d.cmd_fill_buffer(cmd, b.lists.raw, words(flags), words(b.layout.tiles()), 0);
            // SAFETY: DrawIndirectCommand is four u32s.
            let bytes = std::slice::from_raw_parts(draws.as_ptr().cast::<u8>(), draws.len() * DRAW_BYTES as usize);
            d.cmd_update_buffer(cmd, b.draws.raw, 0, bytes);
            // Orders the clears before the splat's reads and atomics.
            barrier(S::TRANSFER, S::COMPUTE_SHADER, A::TRANSFER_WRITE, A::SHADER_READ | A::SHADER_WRITE);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            let sets = [globals, self.draw_sets[slot]];
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.draw_layout, 0, &sets, &[]);
            d.cmd_dispatch(cmd, self.slots.div_ceil(GROUP), views, 1);
            // Orders the splat's writes before the impostors' list reads, the resolve's word
            // reads and both draws' indirect counts.
            let dst = S::VERTEX_SHADER | S::FRAGMENT_SHADER | S::DRAW_INDIRECT;
            barrier(S::COMPUTE_SHADER, dst, A::SHADER_WRITE, read);
        }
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
        // SAFETY: `cmd` is recording outside a render pass (the caller's guarantee).
        let barrier = |src: S, dst: S, src_access: A, dst_access: A| unsafe {
            barrier::memory(d, cmd, Use::new(src, src_access), Use::new(dst, dst_access))
        };
        let signature = frame.signature();
        let rw = A::SHADER_READ | A::SHADER_WRITE;
        if signature != self.signature || frame.target_step < self.steps_done {
            // Orders earlier frames' steps (writes) and draws (reads) before the fill.
            barrier(
                S::COMPUTE_SHADER | S::VERTEX_SHADER | S::FRAGMENT_SHADER,
                S::TRANSFER,
                A::SHADER_WRITE,
                A::TRANSFER_WRITE,
            );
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
            barrier(S::COMPUTE_SHADER | S::VERTEX_SHADER | S::FRAGMENT_SHADER, S::COMPUTE_SHADER, A::SHADER_WRITE, rw);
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
        // Orders the steps' writes before the splat, the impostors' vertex shader and the
        // resolve read the slots.
        let readers = S::COMPUTE_SHADER | S::VERTEX_SHADER | S::FRAGMENT_SHADER;
        barrier(S::COMPUTE_SHADER | S::TRANSFER, readers, A::SHADER_WRITE | A::TRANSFER_WRITE, A::SHADER_READ);
        Ok(())
    }
}
