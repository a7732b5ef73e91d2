//! Records one frame's commands: the G-buffer pass (geometry subpass per view and pipeline
//! run, shading subpass per view), the post-process pass per view, timestamps between them,
//! and the optional copy of the output image to the host.

use super::background::BackgroundCopy;
use super::bindings::Bindings;
use super::frame_data::{scaled, FrameData};
use super::meshes::MeshCache;
use super::particles::{ParticleSystem, SplatLayout};
use super::pipelines::{PipelineKey, Pipelines};
use super::renderpass::{Framebuffer, RenderPass};
use crate::gpu::query::TimestampPool;
use crate::gpu::{Buffer, Device, GpuError, GpuResult};
use crate::shader_interface as si;
use ash::vk;

/// Copies the output image to a host-visible buffer after the post-process pass.
pub struct Readback<'a> {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    /// The layout the post-process pass leaves the image in (TRANSFER_SRC_OPTIMAL headless,
    /// PRESENT_SRC_KHR for a swapchain image, which is moved to TRANSFER_SRC and back).
    pub layout: vk::ImageLayout,
    pub buffer: &'a Buffer,
}

/// Everything one frame's recording reads; borrowed from the renderer.
pub struct Recorder<'a> {
    pub device: &'a Device,
    pub cmd: vk::CommandBuffer,
    /// The frame slot: which uniform sets and timestamps this frame uses.
    pub slot: usize,
    pub bindings: &'a Bindings,
    pub pipelines: &'a Pipelines,
    pub meshes: &'a MeshCache,
    pub timestamps: Option<&'a TimestampPool>,
    pub gbuffer_pass: &'a RenderPass,
    pub gbuffer_fb: &'a Framebuffer,
    pub post_pass: &'a RenderPass,
    /// The frame's background and the output image it is copied into before the G-buffer
    /// pass (the pass that writes the output — direct G-buffer or post — then loads it);
    /// `None`: drawn (by subpass 1 of a direct frame, or by the post pass).
    pub background: Option<(&'a BackgroundCopy, vk::Image)>,
    /// Set 2 of the geometry pipelines: the image textures.
    pub textures: vk::DescriptorSet,
}

impl Recorder<'_> {
    /// Records the frame into the output framebuffer `output`, then the readback if asked.
    ///
    /// # Safety
    /// `cmd` must be slot `slot`'s command buffer in the recording state; every pipeline of
    /// [`PipelineKey::for_frame`] and every mesh of the draws must exist; the slot's uniforms
    /// hold `data` (uploaded after its fence).
    pub unsafe fn record(
        &self,
        data: &FrameData,
        output: &Framebuffer,
        readback: Option<&Readback<'_>>,
        mut particles: Option<&mut ParticleSystem>,
        overlay: Option<&mut dyn FnMut(vk::CommandBuffer) -> GpuResult<()>>,
    ) -> GpuResult<()> {
        let d = &self.device.raw;
        let (cmd, slot) = (self.cmd, self.slot);
        let layouts = &self.bindings.layouts;
        let globals = self.bindings.globals_set(slot);
        let full = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.gbuffer_fb.extent };
        let clear_depth = if data.settings.reversed_z { 0.0 } else { 1.0 };
        let clears = [
            vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }, // not loaded
            vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: clear_depth, stencil: 0 } },
            vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } },
            // MSAA: the single-sample surface (renderpass::SURFACE_SINGLE) and the edge mask.
            vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: si::MSAA_MASK_CLEAR, stencil: 0 } },
        ];
        let clears = &clears[..self.gbuffer_fb.views.len()];
        let stamp = |index: u32, stage| {
            if let Some(ts) = self.timestamps {
                // SAFETY: this slot's queries were reset at the start of this command buffer.
                unsafe { ts.stamp(cmd, slot, index, stage) };
            }
        };
        // SAFETY: `cmd` is recording (guaranteed by the caller); every handle bound below is
        // owned by the renderer and outlives the submission, because replacing any of them
        // waits for this slot's fence (uniforms) or for every frame (targets, framebuffers).
        unsafe {
            if let Some(ts) = self.timestamps {
                ts.reset(cmd, slot);
            }
            stamp(0, vk::PipelineStageFlags::TOP_OF_PIPE);
            // The particle simulation's steps for this frame, before the pass that draws them.
            if let (Some(system), Some(frame)) = (particles.as_deref_mut(), data.particles.as_ref()) {
                system.record_steps(cmd, slot, frame)?;
            }
            stamp(4, vk::PipelineStageFlags::COMPUTE_SHADER);
            // Which particles each pixel keeps and which are rasterized (their drawing's first part).
            if let (Some(system), Some(frame)) = (particles.as_deref(), data.particles.as_ref()) {
                if frame.visible {
                    system.record_splat(cmd, slot, frame, globals, data.views.len() as u32)?;
                }
            }
            stamp(6, vk::PipelineStageFlags::COMPUTE_SHADER);
            if let Some((background, image)) = self.background {
                background.record(cmd, slot, image);
            }
            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(self.gbuffer_pass.raw)
                .framebuffer(self.gbuffer_fb.raw)
                .render_area(full)
                .clear_values(clears);
            d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);

            // Subpass 0: geometry into the G-buffer, once per viewport, one pipeline per run
            // of draws of the same class: plain before wooden, so early depth tests spare
            // the wood noise the pixels plain objects cover.
            let mut bound_globals = false;
            for (vi, view) in data.views.iter().enumerate() {
                for run in data.class_runs() {
                    let class = data.draws[run.start].class();
                    let key = PipelineKey::geometry(
                        &data.settings,
                        data.light_count,
                        class,
                        view.model,
                        data.direct,
                        data.analytic_aa(view),
                    );
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                    if !bound_globals {
                        let layout = layouts.geometry.raw;
                        let sets = [globals, self.bindings.node_set(slot), self.textures];
                        d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &sets, &[]);
                        bound_globals = true;
                    }
                    set_viewport(d, cmd, scaled(view.rect, data.supersample), 0.0, 1.0);
                    push_view_index(d, cmd, layouts.geometry.raw, vi as u32);
                    self.draw_nodes(data, run)?;
                }
            }

            // The particles of every view, after the nodes (so their timestamp stands apart).
            stamp(5, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            if let (Some(system), Some(frame)) = (particles.as_deref(), data.particles.as_ref()) {
                if frame.visible {
                    self.draw_particles(data, system, frame)?;
                }
            }

            // Subpass 1: per-pixel shading from the input attachments, per viewport and model.
            stamp(1, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            d.cmd_next_subpass(cmd, vk::SubpassContents::INLINE);
            let sets = [globals, self.bindings.input_set];
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layouts.shade.raw, 0, &sets, &[]);
            for (vi, view) in data.views.iter().enumerate() {
                let rect = scaled(view.rect, data.supersample);
                push_view_index(d, cmd, layouts.shade.raw, vi as u32);
                if data.settings.aa.msaa() {
                    // MSAA: the edge mask (written by the first draw, which sets its depth per
                    // pixel), then each shading draw at the mask value of the pixels it shades.
                    for (step, depth) in [
                        (si::MSAA_CLASSIFY, (0.0, 1.0)),
                        (si::MSAA_SHADE_ONCE, (si::MSAA_MASK_SAME, si::MSAA_MASK_SAME)),
                        (si::MSAA_SHADE_SAMPLES, (si::MSAA_MASK_EDGE, si::MSAA_MASK_EDGE)),
                    ] {
                        let key = PipelineKey::shade(&data.settings, data.light_count, view.model, data.direct, step);
                        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                        set_viewport(d, cmd, rect, depth.0, depth.1);
                        d.cmd_draw(cmd, 3, 1, 0, 0);
                    }
                    if data.direct && self.background.is_none() {
                        // No post pass: the background where no sample is covered (unless
                        // copied in before the pass).
                        let key = PipelineKey::Background { msaa: true };
                        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                        set_viewport(d, cmd, rect, si::MSAA_MASK_CLEAR, si::MSAA_MASK_CLEAR);
                        d.cmd_draw(cmd, 3, 1, 0, 0);
                    }
                    continue;
                }
                // The triangle's depth is the cleared value (viewport depth range pinned to it).
                set_viewport(d, cmd, rect, clear_depth, clear_depth);
                // Covered pixels only (the depth test); the post pass draws the background,
                // or, with no post pass, it was copied in before the pass, or the background
                // pipeline draws the pixels left uncovered.
                let key = PipelineKey::shade(&data.settings, data.light_count, view.model, data.direct, 0);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                d.cmd_draw(cmd, 3, 1, 0, 0);
                if data.direct && self.background.is_none() {
                    d.cmd_bind_pipeline(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines.get(PipelineKey::Background { msaa: false })?,
                    );
                    d.cmd_draw(cmd, 3, 1, 0, 0);
                }
            }
            self.draw_fringes(data)?;
            d.cmd_end_render_pass(cmd);
            stamp(2, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            if data.direct {
                // The G-buffer pass wrote the output image: no post-process pass.
                stamp(3, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
                return self.finish(cmd, overlay, readback);
            }

            // Post-process at the output's size: contours from neighbouring surface texels (1/z
            // and normal), the box filter of supersampled pixels, sRGB output.
            let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: output.extent };
            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(self.post_pass.raw)
                .framebuffer(output.raw)
                .render_area(area);
            d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            let sets = [globals, self.bindings.post_set];
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layouts.post_pipeline.raw, 0, &sets, &[]);
            for (vi, view) in data.views.iter().enumerate() {
                let key = PipelineKey::post(&data.settings, view.contours);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                set_viewport(d, cmd, view.rect, 0.0, 1.0);
                push_view_index(d, cmd, layouts.post_pipeline.raw, vi as u32);
                d.cmd_draw(cmd, 3, 1, 0, 0);
            }
            d.cmd_end_render_pass(cmd);
            stamp(3, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            self.finish(cmd, overlay, readback)
        }
    }

    /// After the passes that wrote the output image: the panel, then the copy to the host.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass, the output image written.
    unsafe fn finish(
        &self,
        cmd: vk::CommandBuffer,
        overlay: Option<&mut dyn FnMut(vk::CommandBuffer) -> GpuResult<()>>,
        readback: Option<&Readback<'_>>,
    ) -> GpuResult<()> {
        if let Some(draw) = overlay {
            draw(cmd)?;
        }
        if let Some(rb) = readback {
            // SAFETY: guaranteed by the caller.
            unsafe { record_readback(&self.device.raw, cmd, rb) };
        }
        Ok(())
    }

    /// Draws the particles in every view: each emitter's impostors (the slots the splat left
    /// to the rasterizer, an indirect count), then the splat's resolve over its tiles.
    ///
    /// # Safety
    /// `cmd` must be recording inside subpass 0, after the frame's splat; the impostor and
    /// resolve pipelines exist.
    unsafe fn draw_particles(
        &self,
        data: &FrameData,
        system: &ParticleSystem,
        frame: &super::particle_data::ParticleFrame,
    ) -> GpuResult<()> {
        let d = &self.device.raw;
        let layout = self.bindings.layouts.particles.raw;
        let sets = [self.bindings.globals_set(self.slot), system.draw_set(self.slot)];
        // SAFETY: guaranteed by the caller; the sets live in the renderer.
        unsafe {
            d.cmd_bind_descriptor_sets(self.cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &sets, &[]);
            let (draws, splat) = system.draw_buffer(self.slot)?;
            let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
            for (vi, view) in data.views.iter().enumerate() {
                let vi = vi as u32;
                set_viewport(d, self.cmd, scaled(view.rect, data.supersample), 0.0, 1.0);
                for (ei, run) in frame.emitters.iter().enumerate() {
                    let key = PipelineKey::particles(&data.settings, run.wood, data.direct);
                    d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                    let push = [vi, ei as u32, splat.impostor_list(vi, run.base), 0];
                    d.cmd_push_constants(self.cmd, layout, stages, 0, bytemuck::bytes_of(&push));
                    d.cmd_draw_indirect(self.cmd, draws, SplatLayout::impostor_draw(vi, ei as u32), 1, 0);
                }
                if system.splats(frame) {
                    let key = PipelineKey::particle_resolve(&data.settings, frame, data.direct);
                    d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                    let push = [vi, 0, splat.tile_list(vi), 0];
                    d.cmd_push_constants(self.cmd, layout, stages, 0, bytemuck::bytes_of(&push));
                    d.cmd_draw_indirect(self.cmd, draws, SplatLayout::tile_draw(vi), 1, 0);
                }
            }
        }
        Ok(())
    }

    /// Analytic anti-aliasing: the fringe band of every draw with an analytic outline, in the
    /// views that use it, blended over the shaded pixels.
    ///
    /// # Safety
    /// `cmd` must be recording inside subpass 1, after the shading; the fringe pipelines exist.
    unsafe fn draw_fringes(&self, data: &FrameData) -> GpuResult<()> {
        let d = &self.device.raw;
        let layout = self.bindings.layouts.geometry.raw;
        let mut bound_sets = false;
        for (vi, view) in data.views.iter().enumerate().filter(|(_, v)| data.analytic_aa(v)) {
            for batch in &data.batches {
                let (class, ref nodes) = *batch;
                let vertices = match class.4 {
                    si::COVERAGE_SPHERE => 6 * si::FRINGE_SPHERE_SEGMENTS,
                    si::COVERAGE_PLANE => 6 * 4 * si::FRINGE_EDGE_SEGMENTS,
                    si::COVERAGE_CUBE => 6 * 8,
                    _ => continue,
                };
                let key = PipelineKey::fringe(&data.settings, data.light_count, class, view.model, data.direct);
                // SAFETY: guaranteed by the caller; the sets live in the renderer, and the
                // instances stay inside the slot's node buffer.
                unsafe {
                    if !bound_sets {
                        let sets =
                            [self.bindings.globals_set(self.slot), self.bindings.node_set(self.slot), self.textures];
                        d.cmd_bind_descriptor_sets(self.cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &sets, &[]);
                        bound_sets = true;
                    }
                    d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key)?);
                    set_viewport(d, self.cmd, scaled(view.rect, data.supersample), 0.0, 1.0);
                    push_view_index(d, self.cmd, layout, vi as u32);
                    d.cmd_draw(self.cmd, vertices, (nodes.end - nodes.start) as u32, 0, nodes.start as u32);
                }
            }
        }
        Ok(())
    }

    /// Draws the nodes of one pipeline run: one instanced call per mesh and index range, the
    /// instance index naming the node block.
    ///
    /// # Safety
    /// `cmd` must be recording inside subpass 0 with a geometry pipeline and the node set bound.
    unsafe fn draw_nodes(&self, data: &FrameData, run: std::ops::Range<usize>) -> GpuResult<()> {
        let d = &self.device.raw;
        let mut bound = None;
        for batch in data.instance_runs(run) {
            let draw = &data.draws[batch.start];
            let mesh = self
                .meshes
                .get(&draw.mesh)
                .ok_or_else(|| GpuError::Setup(format!("mesh {:?} was never uploaded", draw.mesh)))?;
            if mesh.index_count == 0 {
                continue;
            }
            // SAFETY: guaranteed by the caller; the instances stay inside the slot's node
            // buffer, which `Bindings::upload` grew to hold every draw.
            unsafe {
                if bound != Some(draw.mesh) {
                    d.cmd_bind_vertex_buffers(self.cmd, 0, &[mesh.vertices.raw], &[0]);
                    d.cmd_bind_index_buffer(self.cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                    // A run's draws share a class: textured ones all have coordinates.
                    if let (true, Some(uvs)) = (draw.textured, &mesh.uvs) {
                        d.cmd_bind_vertex_buffers(self.cmd, 1, &[uvs.raw], &[0]);
                    }
                    bound = Some(draw.mesh);
                }
                let (first, count) = draw.range.unwrap_or((0, mesh.index_count));
                let instances = (batch.end - batch.start) as u32;
                d.cmd_draw_indexed(self.cmd, count, instances, first, 0, batch.start as u32);
            }
        }
        Ok(())
    }
}

/// Copies the output image into the readback buffer.
///
/// # Safety
/// `cmd` must be recording outside a render pass, after the post pass wrote `rb.image`.
unsafe fn record_readback(d: &ash::Device, cmd: vk::CommandBuffer, rb: &Readback<'_>) {
    let range = crate::gpu::image::color_range(vk::ImageAspectFlags::COLOR);
    let transition = |old, new, dst_access| {
        vk::ImageMemoryBarrier::default()
            .old_layout(old)
            .new_layout(new)
            .src_access_mask(vk::AccessFlags::empty())
            .dst_access_mask(dst_access)
            .image(rb.image)
            .subresource_range(range)
    };
    let to_transfer = transition(rb.layout, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::AccessFlags::TRANSFER_READ);
    let back = transition(vk::ImageLayout::TRANSFER_SRC_OPTIMAL, rb.layout, vk::AccessFlags::empty());
    let moved = rb.layout != vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let extent = vk::Extent3D { width: rb.extent.width, height: rb.extent.height, depth: 1 };
    let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(extent);
    let none = vk::DependencyFlags::empty();
    use vk::PipelineStageFlags as S;
    // SAFETY: guaranteed by the caller; image and buffer outlive the frame.
    unsafe {
        if moved {
            // Orders the post pass's colour writes (made available by its outgoing
            // dependency) before the layout change to TRANSFER_SRC and the copy.
            d.cmd_pipeline_barrier(cmd, S::COLOR_ATTACHMENT_OUTPUT, S::TRANSFER, none, &[], &[], &[to_transfer]);
        }
        // Headless: the post pass left the image in TRANSFER_SRC_OPTIMAL, its writes ordered
        // before this copy by the pass's outgoing dependency.
        d.cmd_copy_image_to_buffer(cmd, rb.image, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, rb.buffer.raw, &[region]);
        if moved {
            // Orders the copy's read before the transition back for presentation.
            d.cmd_pipeline_barrier(cmd, S::TRANSFER, S::BOTTOM_OF_PIPE, none, &[], &[], &[back]);
        }
        // Orders the copy's writes before the host reads the buffer after the fence.
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ);
        d.cmd_pipeline_barrier(cmd, S::TRANSFER, S::HOST, none, &[barrier], &[], &[]);
    }
}

/// Viewport and scissor of `rect`, with the depth range [`min_depth`, `max_depth`].
fn set_viewport(d: &ash::Device, cmd: vk::CommandBuffer, rect: vk::Rect2D, min_depth: f32, max_depth: f32) {
    let viewport = vk::Viewport {
        x: rect.offset.x as f32,
        y: rect.offset.y as f32,
        width: rect.extent.width as f32,
        height: rect.extent.height as f32,
        min_depth,
        max_depth,
    };
    // SAFETY: `cmd` is recording with a pipeline that declares dynamic viewport and scissor.
    unsafe {
        d.cmd_set_viewport(cmd, 0, &[viewport]);
        d.cmd_set_scissor(cmd, 0, &[rect]);
    }
}

/// The view index every stage reads from its push constants.
fn push_view_index(d: &ash::Device, cmd: vk::CommandBuffer, layout: vk::PipelineLayout, index: u32) {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
    // SAFETY: every layout declares PUSH_BYTES (16) of push constants for these stages.
    unsafe { d.cmd_push_constants(cmd, layout, stages, 0, bytemuck::bytes_of(&[index, 0, 0, 0])) };
}
