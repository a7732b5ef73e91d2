//! The shading subpass (subpass 1 of the G-buffer pass): per-pixel lighting from the input
//! attachments, one full-screen draw per view — with MSAA 4× the deferred-MSAA edge mask
//! first, then the pixels shaded once and those shaded per sample (Lauritzen 2010) — and, in a
//! direct frame that draws its background, the background where nothing was drawn.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Target};
use crate::common::settings::Model;
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput};
use crate::render::frame_data::{scaled, FrameData, ViewSetup};
use crate::render::frame_uniforms::LightSetup;
use crate::render::pipelines::DescContext;
use crate::shader_interface as si;
use ash::vk;

/// Which draw of MSAA's shading subpass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MsaaStep {
    /// Writes the edge mask: where a pixel's samples agree, differ, or none is covered.
    Classify,
    /// Shades the pixels whose samples agree, once.
    ShadeOnce,
    /// Shades each sample of the edge pixels and resolves them in linear light.
    ShadeSamples,
}

impl MsaaStep {
    pub const ALL: [MsaaStep; 3] = [MsaaStep::Classify, MsaaStep::ShadeOnce, MsaaStep::ShadeSamples];

    /// The shaders' `SPEC_MSAA_STEP` value.
    fn code(self) -> u32 {
        match self {
            MsaaStep::Classify => si::MSAA_CLASSIFY,
            MsaaStep::ShadeOnce => si::MSAA_SHADE_ONCE,
            MsaaStep::ShadeSamples => si::MSAA_SHADE_SAMPLES,
        }
    }

    /// The viewport's depth range: the classifier writes the mask per pixel, each shading draw
    /// is pinned to the mask value of the pixels it shades.
    fn depth(self) -> (f32, f32) {
        match self {
            MsaaStep::Classify => (0.0, 1.0),
            MsaaStep::ShadeOnce => (si::MSAA_MASK_SAME, si::MSAA_MASK_SAME),
            MsaaStep::ShadeSamples => (si::MSAA_MASK_EDGE, si::MSAA_MASK_EDGE),
        }
    }
}

/// What the shading draw computes per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lighting {
    /// An illumination model.
    Model(Model),
    /// The colour the geometry subpass lit per vertex, passed through.
    PerVertex,
    /// Nothing lit: MSAA's edge-mask classifier.
    None,
}

impl Lighting {
    /// The shaders' `SPEC_SHADE_MODEL` value.
    fn code(self) -> u32 {
        match self {
            Lighting::Model(model) => model.index(),
            Lighting::PerVertex => si::SHADE_PASSTHROUGH,
            Lighting::None => 0,
        }
    }
}

/// `lights`: what the lighting is specialised for (nothing for the variants that light nothing). `direct`:
/// writing the output image (clamped, NaN as magenta).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ShadeKey {
    pub reversed_z: bool,
    pub lighting: Lighting,
    pub lights: LightSetup,
    pub direct: bool,
    /// `None`: the single-sample G-buffer.
    pub msaa: Option<MsaaStep>,
    /// The material texel is read (`FrameData::texels`).
    pub texels: bool,
}

impl ShadeKey {
    pub fn new(data: &FrameData, view: &ViewSetup, msaa: Option<MsaaStep>) -> Self {
        let (reversed_z, direct, texels) = (data.settings.reversed_z, data.direct, data.texels());
        if msaa == Some(MsaaStep::Classify) {
            // The same for every model.
            ShadeKey { reversed_z, lighting: Lighting::None, lights: LightSetup::default(), direct, msaa, texels }
        } else if data.settings.bench.per_vertex {
            let lights = LightSetup::default();
            ShadeKey { reversed_z, lighting: Lighting::PerVertex, lights, direct, msaa, texels: false }
        } else {
            let lighting = Lighting::Model(view.model);
            let lights = data.lights.in_view(&data.settings, view.model);
            ShadeKey { reversed_z, lighting, lights, direct, msaa, texels }
        }
    }

    pub fn target(&self) -> Target {
        Target { pass: PassId::GBuffer { direct: self.direct, msaa: self.msaa.is_some() }, subpass: 1 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        // A read-only depth test picks the pixels: covered ones lie beyond the cleared value
        // (reversed: > 0, standard: < 1), where the triangle is drawn. MSAA's subpass 1 tests
        // its edge mask instead (a 1-sample depth): the classifying draw writes it (always),
        // the two shading draws pass where it equals the triangle's depth.
        let compare = match self.msaa {
            None if self.reversed_z => vk::CompareOp::LESS,
            None => vk::CompareOp::GREATER,
            Some(MsaaStep::Classify) => vk::CompareOp::ALWAYS,
            Some(_) => vk::CompareOp::EQUAL,
        };
        let s = c.shaders;
        let (vertex, fragment) = match self.msaa {
            None => (&s.shade_vert, &s.shade),
            // The classifier needs no view ray.
            Some(MsaaStep::Classify) => (&s.fullscreen, &s.shade_ms_classify),
            Some(_) => (&s.shade_vert, &s.shade_ms),
        };
        let classify = self.msaa == Some(MsaaStep::Classify);
        GraphicsPipelineDesc {
            // MSAA: HDR and the single-sample surface (neither by the classifying draw).
            color_attachments: if self.msaa.is_some() { 2 } else { 1 },
            color_write: !classify,
            unwritten: 0,
            depth_write: classify,
            depth_bias: None,
            constants: [
                (si::SPEC_SHADE_MODEL, self.lighting.code()),
                (si::SPEC_DIRECT, self.direct as u32),
                (si::SPEC_MSAA_STEP, self.msaa.map_or(0, MsaaStep::code)),
                (si::SPEC_MATERIAL_TEXELS, self.texels as u32),
            ]
            .into_iter()
            .chain(self.lights.constants())
            .collect(),
            ..full_screen(name, vertex, fragment, c.layouts.shade, self.target(), c, Some(compare))
        }
    }
}

/// A direct frame's background where nothing was drawn (`msaa`: where MSAA's edge mask says
/// no sample is covered).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BackgroundKey {
    pub msaa: bool,
}

impl BackgroundKey {
    pub fn target(&self) -> Target {
        Target { pass: PassId::GBuffer { direct: true, msaa: self.msaa }, subpass: 1 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        // The pixels still at the cleared depth (MSAA: the edge mask's cleared value), where the
        // triangle is drawn.
        let fragment = if self.msaa { &c.shaders.background_ms } else { &c.shaders.background };
        let compare = Some(vk::CompareOp::EQUAL);
        let desc = full_screen(name, &c.shaders.fullscreen, fragment, c.layouts.shade, self.target(), c, compare);
        // MSAA: the subpass also has the single-sample surface (written, not kept).
        GraphicsPipelineDesc { color_attachments: if self.msaa { 2 } else { 1 }, ..desc }
    }
}

/// A full-screen triangle's pipeline in `target` (no depth writes, no blending).
pub(super) fn full_screen<'a>(
    name: &'a str,
    vertex: &'a crate::gpu::pipeline::ShaderModule,
    fragment: &'a crate::gpu::pipeline::ShaderModule,
    layout: vk::PipelineLayout,
    target: Target,
    c: &DescContext<'a>,
    depth_compare: Option<vk::CompareOp>,
) -> GraphicsPipelineDesc<'a> {
    GraphicsPipelineDesc {
        name,
        vertex,
        fragment,
        layout,
        render_pass: c.passes.of(target.pass).raw,
        subpass: target.subpass,
        color_attachments: 1,
        mesh_input: MeshInput::None,
        depth_compare,
        depth_write: false,
        depth_bias: None,
        cull: vk::CullModeFlags::NONE,
        polygon: vk::PolygonMode::FILL,
        blend: false,
        color_write: true,
        unwritten: 0,
        samples: super::samples(false),
        constants: Vec::new(),
    }
}

/// The shading draws of every view (and a direct frame's drawn background).
pub fn plan(data: &FrameData, drawn_background: bool, plan: &mut FramePlan) {
    let msaa = data.settings.aa.msaa();
    let clear = if data.settings.reversed_z { 0.0 } else { 1.0 };
    for (vi, view) in data.views.iter().enumerate() {
        let rect = scaled(view.rect, data.supersample);
        if msaa {
            for step in MsaaStep::ALL {
                let key = PipelineKey::Shade(ShadeKey::new(data, view, Some(step)));
                plan.draw(DrawStep::new(key, vi, rect, Draw::FullScreen).depth(step.depth()));
            }
        } else {
            // The triangle's depth is the cleared value (viewport depth range pinned to it):
            // covered pixels only (the depth test).
            let key = PipelineKey::Shade(ShadeKey::new(data, view, None));
            plan.draw(DrawStep::new(key, vi, rect, Draw::FullScreen).depth((clear, clear)));
        }
        if data.direct && drawn_background {
            // No post pass and no background copied in: the pixels left uncovered (MSAA: where
            // no sample is covered).
            let depth = if msaa { si::MSAA_MASK_CLEAR } else { clear };
            let key = PipelineKey::Background(BackgroundKey { msaa });
            plan.draw(DrawStep::new(key, vi, rect, Draw::FullScreen).depth((depth, depth)));
        }
    }
}
