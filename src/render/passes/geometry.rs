//! The geometry subpass (subpass 0 of the G-buffer pass): every draw's surface — base colour,
//! normal and 1/z, depth — one pipeline per run of draws of one class, plain before wooden so
//! early depth tests spare the wood noise the pixels plain objects cover.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::common::settings::Model;
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput};
use crate::gpu::{GpuError, GpuResult};
use crate::render::cull::Cull;
use crate::render::draws::{DrawClass, Outline};
use crate::render::frame_data::{scaled, FrameData, ViewSetup};
use crate::render::pipelines::DescContext;
use crate::render::record::Recording;
use crate::shader_interface as si;
use ash::vk;

/// `model` and `lights` matter only per vertex (Gouraud lighting in the vertex shader): `None`
/// and 0 otherwise. `band_limit`: band-limited wood turbulence (only with `wood`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GeometryKey {
    pub reversed_z: bool,
    pub wood: bool,
    pub band_limit: bool,
    pub per_vertex: bool,
    pub model: Option<Model>,
    pub sphere: bool,
    pub lights: crate::render::frame_uniforms::LightSetup,
    pub cull: Cull,
    /// Texture coordinates and colours from vertex binding 1, the material's image sampled.
    pub textured: bool,
    /// The material's alpha cutoff discards.
    pub masked: bool,
    /// The material texel is written (`Draw::texels`).
    pub texels: bool,
    /// In the direct G-buffer pass (no post pass; `FrameData::direct`).
    pub direct: bool,
    /// Analytic anti-aliasing: the outline whose partly covered pixels are left to the fringe.
    pub coverage: Outline,
    /// In the MSAA 4× G-buffer pass (4 samples, the float surface target).
    pub msaa: bool,
}

impl GeometryKey {
    /// The pipeline for draws of `class` in `view`.
    pub fn new(data: &FrameData, class: DrawClass, view: &ViewSetup) -> Self {
        let settings = &data.settings;
        let per_vertex = settings.bench.per_vertex;
        let (model, lights) = match per_vertex {
            true => (Some(view.model), data.lights.in_view(settings, view.model)),
            false => (None, Default::default()),
        };
        GeometryKey {
            reversed_z: settings.reversed_z,
            wood: class.wood,
            band_limit: class.wood && !per_vertex && settings.band_limited_wood,
            per_vertex,
            model,
            sphere: class.sphere,
            lights,
            cull: class.cull,
            textured: class.textured && !per_vertex,
            masked: class.masked,
            texels: class.texels && !per_vertex,
            direct: data.direct,
            coverage: if data.analytic_aa(view) { class.outline } else { Outline::None },
            msaa: settings.aa.msaa(),
        }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::GBuffer { direct: self.direct, msaa: self.msaa }, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        GraphicsPipelineDesc {
            name,
            vertex: &c.shaders.gbuffer_vert,
            fragment: if self.msaa { &c.shaders.gbuffer_ms_frag } else { &c.shaders.gbuffer_frag },
            layout: c.layouts.geometry,
            render_pass: c.passes.gbuffer_for(self.direct, self.msaa).raw,
            subpass: 0,
            color_attachments: 3,
            mesh_input: if self.textured { MeshInput::PositionNormalUv } else { MeshInput::PositionNormal },
            depth_compare: Some(super::depth_compare(self.reversed_z)),
            depth_write: true,
            depth_bias: None,
            cull: self.cull.mode(),
            polygon: vk::PolygonMode::FILL,
            blend: false,
            color_write: true,
            unwritten: if self.texels { 0 } else { 1 << super::gbuffer::MATERIAL_OUTPUT },
            samples: super::samples(self.msaa),
            constants: vec![
                (si::SPEC_WOOD, self.wood as u32),
                (si::SPEC_PER_VERTEX, self.per_vertex as u32),
                (si::SPEC_VERTEX_MODEL, self.model.map_or(0, Model::index)),
                (si::SPEC_SPHERE, self.sphere as u32),
                (si::SPEC_BAND_LIMIT, self.band_limit as u32),
                (si::SPEC_TEXTURED, self.textured as u32),
                (si::SPEC_ALPHA_MASK, self.masked as u32),
                (si::SPEC_MATERIAL_TEXELS, self.texels as u32),
                (si::SPEC_COVERAGE, self.coverage.code()),
            ]
            .into_iter()
            .chain(self.lights.constants())
            .collect(),
        }
    }
}

/// The geometry steps of every view: one per run of draws of one class.
pub fn plan(data: &FrameData, plan: &mut FramePlan) {
    for (vi, view) in data.views.iter().enumerate() {
        for run in data.class_runs() {
            let key = GeometryKey::new(data, data.draws[run.start].class(), view);
            let rect = scaled(view.rect, data.supersample);
            plan.draw(DrawStep::new(PipelineKey::Geometry(key), vi, rect, Draw::Nodes(run)));
        }
    }
}

/// Draws the nodes of one class run: one instanced call per mesh and index range, the
/// instance index naming the node block.
///
/// # Safety
/// `r` must be recording inside subpass 0 with a geometry pipeline and the node set bound.
pub unsafe fn record_nodes(r: &Recording<'_>, run: std::ops::Range<usize>) -> GpuResult<()> {
    let (d, data) = (&r.device.raw, r.data);
    let mut bound = None;
    for batch in data.instance_runs(run) {
        let draw = &data.draws[batch.start];
        let mesh = r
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
                d.cmd_bind_vertex_buffers(r.cmd, 0, &[mesh.vertices.raw], &[0]);
                d.cmd_bind_index_buffer(r.cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                // A run's draws share a class: textured ones all have surface attributes.
                if let (true, Some(surface)) = (draw.textured, &mesh.surface) {
                    d.cmd_bind_vertex_buffers(r.cmd, 1, &[surface.raw], &[0]);
                }
                bound = Some(draw.mesh);
            }
            let (first, count) = draw.range.unwrap_or((0, mesh.index_count));
            let instances = (batch.end - batch.start) as u32;
            d.cmd_draw_indexed(r.cmd, count, instances, first, 0, batch.start as u32);
        }
    }
    Ok(())
}
