//! Records a frame plan (`render::plan`) into the frame slot's command buffer: each step in
//! order, binding a draw's pipeline and descriptor sets where they change and its viewport.
//! What a draw records is its pass module's (`render/passes/`).

use super::background::BackgroundCopy;
use super::bindings::Bindings;
use super::frame_data::FrameData;
use super::meshes::MeshCache;
use super::particles::ParticleSystem;
use super::passes::gbuffer::{self, Passes};
use super::passes::readback::Readback;
use super::passes::{self, Draw, DrawStep, PassId, PipelineKey, Sets};
use super::pick::Picker;
use super::pipelines::Pipelines;
use super::plan::{FramePlan, Step};
use crate::gpu::query::TimestampPool;
use crate::gpu::render_pass::Framebuffer;
use crate::gpu::{Device, GpuError, GpuResult};
use ash::vk;

/// Everything one frame's recording reads; borrowed from the renderer.
pub struct Recording<'a> {
    pub device: &'a Device,
    pub cmd: vk::CommandBuffer,
    /// The frame slot: which uniform sets and timestamps this frame uses.
    pub slot: usize,
    pub data: &'a FrameData,
    pub bindings: &'a Bindings,
    pub pipelines: &'a Pipelines,
    pub meshes: &'a MeshCache,
    pub timestamps: Option<&'a TimestampPool>,
    pub passes: &'a Passes,
    pub gbuffer_fb: &'a Framebuffer,
    /// The post pass's framebuffer around the output image.
    pub output: &'a Framebuffer,
    /// The frame's background and the output image it is copied into before the G-buffer pass.
    pub background: Option<(&'a BackgroundCopy, vk::Image)>,
    /// Set 2 of the geometry pipelines: the image textures.
    pub textures: vk::DescriptorSet,
    /// The output image the post pass's framebuffer views.
    pub output_image: vk::Image,
    /// The copy of the output the edge pass reads, where the targets have one.
    pub edge_source: Option<&'a crate::gpu::Image>,
    /// The shadow map array the shadow passes draw (`render::shadow_maps`).
    pub shadow_maps: &'a super::shadow_maps::ShadowMaps,
}

/// What the steps other than draws act on, owned by the renderer or the caller.
pub struct Effects<'a, 'o> {
    pub particles: Option<&'a mut ParticleSystem>,
    pub overlay: Option<&'a mut (dyn FnMut(vk::CommandBuffer) -> GpuResult<()> + 'o)>,
    pub readback: Option<&'a Readback<'o>>,
    pub picker: Option<&'a mut Picker>,
}

/// What is bound while the steps are recorded.
#[derive(Default)]
struct Bound {
    sets: Option<Sets>,
    pipeline: Option<PipelineKey>,
}

impl Recording<'_> {
    /// Records `plan`.
    ///
    /// # Safety
    /// `cmd` must be slot `slot`'s command buffer in the recording state; every pipeline of
    /// the plan and every mesh of its draws must exist; the slot's uniforms hold `data`
    /// (uploaded after its fence), the particle system is prepared for it.
    pub unsafe fn record(&self, plan: &FramePlan, mut fx: Effects<'_, '_>) -> GpuResult<()> {
        let (d, cmd, slot) = (&self.device.raw, self.cmd, self.slot);
        let mut bound = Bound::default();
        let missing = |what: &str| GpuError::Setup(format!("the frame plan records {what}, which the frame lacks"));
        // SAFETY: `cmd` is recording (guaranteed by the caller); every handle bound below is
        // owned by the renderer and outlives the submission, because replacing any of them
        // waits for this slot's fence (uniforms) or for every frame (targets, framebuffers).
        unsafe {
            if let Some(ts) = self.timestamps {
                ts.reset(cmd, slot);
            }
            for step in &plan.steps {
                match step {
                    Step::Stamp(stamp) => {
                        if let Some(ts) = self.timestamps {
                            ts.stamp(cmd, slot, *stamp as u32, stamp.stage());
                        }
                    }
                    Step::Simulate | Step::Splat => {
                        let system = fx.particles.as_deref_mut().ok_or_else(|| missing("particles"))?;
                        let frame = self.data.particles.as_ref().ok_or_else(|| missing("particles"))?;
                        if *step == Step::Simulate {
                            system.record_steps(cmd, slot, frame)?;
                        } else {
                            let (globals, views) = (self.bindings.globals_set(slot), self.data.views.len() as u32);
                            system.record_splat(cmd, slot, frame, globals, views)?;
                        }
                    }
                    Step::CopyOutput => {
                        let source = self.edge_source.ok_or_else(|| missing("an output copy"))?;
                        passes::mesh_edges::record_copy(d, cmd, self.output_image, source, self.output.extent);
                    }
                    Step::CopyBackground => {
                        let (background, image) = self.background.ok_or_else(|| missing("a background copy"))?;
                        background.record(cmd, slot, image);
                    }
                    Step::Begin(pass) => self.begin(*pass)?,
                    Step::NextSubpass => d.cmd_next_subpass(cmd, vk::SubpassContents::INLINE),
                    Step::End => d.cmd_end_render_pass(cmd),
                    Step::Draw(draw) => self.draw(draw, &mut bound, fx.particles.as_deref())?,
                    Step::Overlay => {
                        let overlay = fx.overlay.as_mut().ok_or_else(|| missing("an overlay"))?;
                        overlay(cmd)?;
                    }
                    Step::Readback => {
                        let readback = fx.readback.ok_or_else(|| missing("a readback"))?;
                        passes::readback::record(d, cmd, readback);
                    }
                    Step::Pick(pixel) => {
                        let picker = fx.picker.as_deref_mut().ok_or_else(|| missing("a pick"))?;
                        // An earlier pick was read by `Renderer::picked`, which waited for it.
                        picker.record(cmd, slot, self.data, self.bindings, self.meshes, *pixel)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Begins `pass` over its framebuffer.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass.
    unsafe fn begin(&self, pass: PassId) -> GpuResult<()> {
        let (framebuffer, clears) = match pass {
            PassId::Shadow { layer } => {
                let fb = self.shadow_maps.framebuffer(layer);
                let fb = fb.ok_or_else(|| GpuError::Setup(format!("no shadow map layer {layer}")))?;
                (fb, passes::shadow::clears())
            }
            PassId::GBuffer { .. } | PassId::DirectKeep => {
                (self.gbuffer_fb, gbuffer::clears(self.data.settings.reversed_z, self.gbuffer_fb.views.len()))
            }
            // The edge pass's render pass is compatible with the post pass's: its framebuffer.
            PassId::Post | PassId::Edges => (self.output, Vec::new()),
        };
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: framebuffer.extent };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.passes.of(pass).raw)
            .framebuffer(framebuffer.raw)
            .render_area(area)
            .clear_values(&clears);
        // SAFETY: guaranteed by the caller; the framebuffer was made for this pass.
        unsafe { self.device.raw.cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE) };
        Ok(())
    }

    /// Records one draw step: its pipeline and sets where they change, its viewport and view
    /// index, then the pass module's draw.
    ///
    /// # Safety
    /// `cmd` must be recording inside the pass and subpass the step's pipeline was made for.
    unsafe fn draw(&self, step: &DrawStep, bound: &mut Bound, particles: Option<&ParticleSystem>) -> GpuResult<()> {
        let (d, cmd) = (&self.device.raw, self.cmd);
        let sets = step.key.sets();
        let layout = self.layout(sets);
        // SAFETY: guaranteed by the caller; the pipelines and sets live in the renderer.
        unsafe {
            if bound.pipeline != Some(step.key) {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(step.key)?);
                bound.pipeline = Some(step.key);
            }
            if bound.sets != Some(sets) {
                let sets = self.sets(sets, particles)?;
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &sets, &[]);
                bound.sets = Some(step.key.sets());
            }
            set_viewport(d, cmd, step.rect, step.depth);
            match &step.draw {
                Draw::Nodes(run) => {
                    push_view_index(d, cmd, layout, step.view);
                    passes::geometry::record_nodes(self, run.clone())?;
                }
                Draw::Instanced { vertices, instances } => {
                    push_view_index(d, cmd, layout, step.view);
                    let count = (instances.end - instances.start) as u32;
                    d.cmd_draw(cmd, *vertices, count, 0, instances.start as u32);
                }
                Draw::FullScreen => {
                    push_view_index(d, cmd, layout, step.view);
                    d.cmd_draw(cmd, 3, 1, 0, 0);
                }
                Draw::Edges => passes::mesh_edges::record(self, step.view)?,
                Draw::Lines => passes::lines::record(self, step.view)?,
                Draw::Impostors { .. } | Draw::Resolve => {
                    let system = particles.ok_or_else(|| GpuError::Setup("particle draw without particles".into()))?;
                    passes::particles::record(self, system, step.view, &step.draw)?;
                }
            }
        }
        Ok(())
    }

    fn layout(&self, sets: Sets) -> vk::PipelineLayout {
        let layouts = &self.bindings.layouts;
        match sets {
            Sets::Geometry => layouts.geometry.raw,
            Sets::Shade => layouts.shade.raw,
            Sets::Particles => layouts.particles.raw,
            Sets::Post => layouts.post_pipeline.raw,
            Sets::MeshEdges { .. } => layouts.mesh_edges.raw,
        }
    }

    fn sets(&self, sets: Sets, particles: Option<&ParticleSystem>) -> GpuResult<Vec<vk::DescriptorSet>> {
        let (b, slot) = (self.bindings, self.slot);
        let globals = b.globals_set(slot);
        Ok(match sets {
            Sets::Geometry => vec![globals, b.node_set(slot), self.textures],
            Sets::Shade => vec![globals, b.input_set],
            Sets::Post => vec![globals, b.post_set],
            Sets::MeshEdges { in_post } => {
                let samplers = if in_post { b.post_set } else { b.edge_set };
                vec![globals, samplers, b.node_set(slot), b.edge_stream.set(slot)]
            }
            Sets::Particles => {
                let system = particles.ok_or_else(|| GpuError::Setup("particle draw without particles".into()))?;
                vec![globals, system.draw_set(slot)]
            }
        })
    }
}

/// Viewport and scissor of `rect`, with the depth range `depth`.
fn set_viewport(d: &ash::Device, cmd: vk::CommandBuffer, rect: vk::Rect2D, depth: (f32, f32)) {
    let viewport = vk::Viewport {
        x: rect.offset.x as f32,
        y: rect.offset.y as f32,
        width: rect.extent.width as f32,
        height: rect.extent.height as f32,
        min_depth: depth.0,
        max_depth: depth.1,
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
