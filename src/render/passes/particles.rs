//! The particles' drawing: the simulation's compute steps and the splat before the G-buffer
//! pass (recorded by `render::particles`), then in the geometry subpass each emitter's
//! impostors (the slots the splat left to the rasterizer, an indirect count) and the splat's
//! resolve over its tiles.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Stamp, Step, Target};
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput};
use crate::gpu::GpuResult;
use crate::render::frame_data::{scaled, FrameData};
use crate::render::particles::{ParticleSystem, SplatLayout};
use crate::render::pipelines::DescContext;
use crate::render::record::Recording;
use crate::shader_interface as si;
use ash::vk;

/// What selects a particle pipeline: impostors of one emitter or the splat's resolve
/// (`wood`: the emitter's material, or for the resolve any emitter's, is wooden).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParticleKey {
    pub resolve: bool,
    pub reversed_z: bool,
    pub wood: bool,
    pub band_limit: bool,
    pub direct: bool,
    pub msaa: bool,
}

impl ParticleKey {
    fn new(data: &FrameData, resolve: bool, wood: bool) -> Self {
        let s = &data.settings;
        let band_limit = wood && s.band_limited_wood;
        ParticleKey { resolve, reversed_z: s.reversed_z, wood, band_limit, direct: data.direct, msaa: s.aa.msaa() }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::GBuffer { direct: self.direct, msaa: self.msaa }, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        let s = c.shaders;
        let (vertex, fragment) = match (self.resolve, self.msaa) {
            (false, false) => (&s.particle_vert, &s.particle_frag),
            (false, true) => (&s.particle_vert, &s.particle_ms_frag),
            (true, false) => (&s.resolve_vert, &s.resolve_frag),
            (true, true) => (&s.resolve_vert, &s.resolve_ms_frag),
        };
        GraphicsPipelineDesc {
            name,
            vertex,
            fragment,
            layout: c.layouts.particles,
            render_pass: c.passes.gbuffer_for(self.direct, self.msaa).raw,
            subpass: 0,
            color_attachments: 3,
            mesh_input: MeshInput::None,
            depth_compare: Some(super::depth_compare(self.reversed_z)),
            depth_write: true,
            depth_bias: None,
            cull: vk::CullModeFlags::NONE,
            polygon: vk::PolygonMode::FILL,
            blend: false,
            color_write: true,
            // Particles' materials have no texels: the material texel is left alone.
            unwritten: 1 << super::gbuffer::MATERIAL_OUTPUT,
            samples: super::samples(self.msaa),
            constants: vec![(si::SPEC_WOOD, self.wood as u32), (si::SPEC_BAND_LIMIT, self.band_limit as u32)],
        }
    }
}

/// The compute work before the G-buffer pass: the simulation's steps, then (drawn) the splat.
pub fn plan_compute(data: &FrameData, plan: &mut FramePlan) {
    let particles = data.particles.as_ref();
    if particles.is_some() {
        plan.push(Step::Simulate);
    }
    plan.push(Step::Stamp(Stamp::Simulated));
    if particles.is_some_and(|p| p.visible) {
        plan.push(Step::Splat);
    }
    plan.push(Step::Stamp(Stamp::Splatted));
}

/// The draws in the geometry subpass, after the nodes': every view's impostors per emitter,
/// then the resolve where the frame splats and the device can (`can_splat`).
pub fn plan_draws(data: &FrameData, can_splat: bool, plan: &mut FramePlan) {
    let Some(frame) = data.particles.as_ref().filter(|p| p.visible) else { return };
    let resolve_wood = frame.emitters.iter().any(|e| e.wood);
    for (vi, view) in data.views.iter().enumerate() {
        let rect = scaled(view.rect, data.supersample);
        for (ei, run) in frame.emitters.iter().enumerate() {
            let key = PipelineKey::Particles(ParticleKey::new(data, false, run.wood));
            plan.draw(DrawStep::new(key, vi, rect, Draw::Impostors { emitter: ei as u32, first_slot: run.base }));
        }
        if can_splat && frame.splat {
            let key = PipelineKey::Particles(ParticleKey::new(data, true, resolve_wood));
            plan.draw(DrawStep::new(key, vi, rect, Draw::Resolve));
        }
    }
}

/// Records one particle draw (its pipeline and sets bound): the push constants and the
/// indirect draw the splat wrote.
///
/// # Safety
/// `r` must be recording inside subpass 0 after the frame's splat, with the particle layout's
/// sets bound; the particle system is prepared for this slot.
pub unsafe fn record(r: &Recording<'_>, system: &ParticleSystem, view: u32, draw: &Draw) -> GpuResult<()> {
    let d = &r.device.raw;
    let (draws, splat) = system.draw_buffer(r.slot)?;
    let (push, offset) = match *draw {
        Draw::Impostors { emitter, first_slot } => {
            ([view, emitter, splat.impostor_list(view, first_slot), 0], SplatLayout::impostor_draw(view, emitter))
        }
        _ => ([view, 0, splat.tile_list(view), 0], SplatLayout::tile_draw(view)),
    };
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
    let layout = r.bindings.layouts.particles.raw;
    // SAFETY: guaranteed by the caller; the buffer lives in the particle system.
    unsafe {
        d.cmd_push_constants(r.cmd, layout, stages, 0, bytemuck::bytes_of(&push));
        d.cmd_draw_indirect(r.cmd, draws, offset, 1, 0);
    }
    Ok(())
}
