//! Analytic anti-aliasing's fringe (in the shading subpass, after the shading): a band along
//! every analytic outline — a sphere's silhouette, a plane's or a cube's edges — shaded forward
//! at the covered part's centre and blended over what lies behind by the covered fraction.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::common::settings::Model;
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput};
use crate::render::draws::{DrawClass, Outline};
use crate::render::frame_data::{scaled, FrameData, ViewSetup};
use crate::render::pipelines::DescContext;
use crate::shader_interface as si;
use ash::vk;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FringeKey {
    pub reversed_z: bool,
    pub coverage: Outline,
    pub wood: bool,
    pub band_limit: bool,
    pub model: Model,
    pub lights: crate::render::frame_uniforms::LightSetup,
    pub direct: bool,
}

impl FringeKey {
    /// The fringe of draws of `class` (an outline) in `view`.
    pub fn new(data: &FrameData, class: DrawClass, view: &ViewSetup) -> Self {
        let settings = &data.settings;
        FringeKey {
            reversed_z: settings.reversed_z,
            coverage: class.outline,
            wood: class.wood,
            band_limit: class.wood && settings.band_limited_wood,
            model: view.model,
            lights: data.lights.in_view(settings, view.model),
            direct: data.direct,
        }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::GBuffer { direct: self.direct, msaa: false }, subpass: 1 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        GraphicsPipelineDesc {
            name,
            vertex: &c.shaders.fringe_vert,
            fragment: &c.shaders.fringe_frag,
            layout: c.layouts.geometry,
            render_pass: c.passes.gbuffer_for(self.direct, false).raw,
            subpass: 1,
            color_attachments: 1,
            mesh_input: MeshInput::None,
            // Behind nearer surfaces (the read-only depth of subpass 1), in front of what the
            // G-buffer holds at its partly covered pixels.
            depth_compare: Some(super::depth_compare(self.reversed_z)),
            depth_write: false,
            depth_bias: None,
            cull: vk::CullModeFlags::NONE,
            polygon: vk::PolygonMode::FILL,
            blend: true,
            color_write: true,
            unwritten: 0,
            samples: super::samples(false),
            constants: vec![
                (si::SPEC_COVERAGE, self.coverage.code()),
                (si::SPEC_WOOD, self.wood as u32),
                (si::SPEC_BAND_LIMIT, self.band_limit as u32),
                (si::SPEC_VERTEX_MODEL, self.model.index()),
                (si::SPEC_FRINGE_DIRECT, self.direct as u32),
            ]
            .into_iter()
            .chain(self.lights.constants())
            .collect(),
        }
    }
}

/// The band's vertices per instance for an outline (`None`: no fringe).
fn vertices(outline: Outline) -> Option<u32> {
    match outline {
        Outline::None => None,
        Outline::Sphere => Some(6 * si::FRINGE_SPHERE_SEGMENTS),
        Outline::Plane => Some(6 * 4 * si::FRINGE_EDGE_SEGMENTS),
        Outline::Cube => Some(6 * 8),
    }
}

/// One fringe draw per class run with an outline, in the views analytic coverage applies to
/// (the fringe reads only node blocks: one instanced draw covers a run's meshes).
pub fn plan(data: &FrameData, plan: &mut FramePlan) {
    for (vi, view) in data.views.iter().enumerate().filter(|(_, v)| data.analytic_aa(v)) {
        for run in data.class_runs() {
            let class = data.draws[run.start].class();
            let Some(vertices) = vertices(class.outline) else { continue };
            let key = PipelineKey::Fringe(FringeKey::new(data, class, view));
            let rect = scaled(view.rect, data.supersample);
            plan.draw(DrawStep::new(key, vi, rect, Draw::Instanced { vertices, instances: run }));
        }
    }
}
