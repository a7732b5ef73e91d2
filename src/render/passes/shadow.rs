//! The shadow passes: before the G-buffer pass, one depth-only pass per layer of the shadow
//! map array (`render::shadow_fit` fits the layers), drawing every node a map sees — sphere
//! nodes at their exact surface (shadow.frag). Casters are pushed back by a slope-scaled depth
//! bias; receivers lift their lookups along the normal (shadow.glsl): the bias rule.

use super::{Draw, DrawStep, FramePlan, PassId, PipelineKey, Step, Target};
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput};
use crate::gpu::render_pass::{self, RenderPass};
use crate::gpu::{Device, GpuResult};
use crate::render::frame_data::FrameData;
use crate::render::pipelines::DescContext;
use ash::vk;
use std::sync::Arc;

/// The shadow maps' depth format.
pub const FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The depth bias of every caster (constant, slope factor): negative, as the maps' depth is
/// reversed (nearer is greater). The slope term keeps a surface tilted away from the light
/// behind its own texels' depth; the normal offset does the rest.
pub const DEPTH_BIAS: (f32, f32) = (-1.0, -1.5);

/// `sphere`: the caster is a sphere node, drawn at its exact surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ShadowKey {
    pub sphere: bool,
}

impl ShadowKey {
    pub fn target(&self) -> Target {
        Target { pass: PassId::Shadow { layer: 0 }, subpass: 0 }
    }

    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        GraphicsPipelineDesc {
            name,
            vertex: if self.sphere { &c.shaders.shadow_sphere_vert } else { &c.shaders.shadow_vert },
            fragment: if self.sphere { &c.shaders.shadow_sphere_frag } else { &c.shaders.shadow_frag },
            layout: c.layouts.geometry,
            render_pass: c.passes.shadow.raw,
            subpass: 0,
            color_attachments: 0,
            mesh_input: MeshInput::Position,
            depth_compare: Some(vk::CompareOp::GREATER),
            depth_write: true,
            depth_bias: Some(DEPTH_BIAS),
            // Both faces: a thin plate's or an open mesh's back faces cast too.
            cull: vk::CullModeFlags::NONE,
            polygon: vk::PolygonMode::FILL,
            blend: false,
            color_write: false,
            unwritten: 0,
            samples: vk::SampleCountFlags::TYPE_1,
            constants: Vec::new(),
        }
    }
}

/// Every layer's pass but those `kept` (bit i: layer i, which the maps already hold as this
/// frame would draw it): the frame's draws but its light's grounds (planes that shadow
/// nothing: a stage floor would fill every map's texels for no shadow), a step per run of
/// drawn instances of a class, over the whole map.
pub fn plan(data: &FrameData, kept: u64, plan: &mut FramePlan) {
    let size = data.shadows.params.map_size;
    let rect = vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width: size, height: size } };
    for layer in (0..data.shadows.layers.len()).filter(|&l| kept & (1 << l) == 0) {
        plan.push(Step::Begin(PassId::Shadow { layer: layer as u32 }));
        let grounds = data.shadows.grounds_of(layer);
        for run in data.class_runs() {
            let key = ShadowKey { sphere: data.draws[run.start].class().sphere };
            // Consecutive batches with a caster, as one step each.
            let mut open: Option<std::ops::Range<usize>> = None;
            let casts = |b: &std::ops::Range<usize>| {
                data.draws[b.clone()].iter().any(|d| grounds.binary_search(&d.node_id).is_err())
            };
            for batch in data.instance_runs(run.clone()) {
                match (casts(&batch), open.as_mut()) {
                    (true, Some(r)) if r.end == batch.start => r.end = batch.end,
                    (true, _) => {
                        if let Some(r) = open.replace(batch) {
                            plan.draw(DrawStep::new(PipelineKey::Shadow(key), layer, rect, Draw::Nodes(r)));
                        }
                    }
                    (false, _) => {}
                }
            }
            if let Some(r) = open {
                plan.draw(DrawStep::new(PipelineKey::Shadow(key), layer, rect, Draw::Nodes(r)));
            }
        }
        plan.push(Step::End);
    }
}

/// The clear of a layer: the far plane of reversed depth.
pub fn clears() -> Vec<vk::ClearValue> {
    vec![vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } }]
}

/// The shadow pass: one depth attachment (a layer of the map array), cleared, left for the
/// shaders to sample; after the frame's earlier reads of the maps, before this frame's.
pub fn render_pass(device: &Arc<Device>) -> GpuResult<RenderPass> {
    use vk::AccessFlags as A;
    use vk::PipelineStageFlags as S;
    let attachment = render_pass::attachment(
        FORMAT,
        vk::AttachmentLoadOp::CLEAR,
        vk::AttachmentStoreOp::STORE,
        vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
    );
    let depth = vk::AttachmentReference { attachment: 0, layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL };
    let tests = S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS;
    let readers = S::VERTEX_SHADER | S::FRAGMENT_SHADER;
    let dependencies = [
        vk::SubpassDependency {
            src_subpass: vk::SUBPASS_EXTERNAL,
            dst_subpass: 0,
            src_stage_mask: readers,
            dst_stage_mask: tests,
            src_access_mask: A::empty(),
            dst_access_mask: A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            dependency_flags: vk::DependencyFlags::empty(),
        },
        vk::SubpassDependency {
            src_subpass: 0,
            dst_subpass: vk::SUBPASS_EXTERNAL,
            src_stage_mask: tests,
            dst_stage_mask: readers,
            src_access_mask: A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            dst_access_mask: A::SHADER_READ,
            dependency_flags: vk::DependencyFlags::empty(),
        },
    ];
    render_pass::single_subpass(device, &[attachment], &[], Some(&depth), &dependencies, "shadow pass")
}
