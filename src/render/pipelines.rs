//! The renderer's pipeline variants, created on first use and cached. Every mode is its own
//! pipeline (specialization constants) so no shader carries code for a mode that is off:
//! CPU rasterizers such as lavapipe run both sides of a branch under a SIMD mask.

use super::frame_data::Cull;
use super::renderpass::RenderPass;
use crate::gpu::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineCache, ShaderModule};
use crate::gpu::{shaders, Device, GpuResult};
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

/// Shading-subpass variants (shade.frag `MODEL`).
pub const SHADE_BLINN_PHONG: u32 = 0;
pub const SHADE_GOOCH: u32 = 1;
/// Per-vertex lighting already happened in subpass 0: copy the colour through.
pub const SHADE_PASSTHROUGH: u32 = 3;

/// lighting.glsl's `LIGHT_COUNT` specialization constant.
const LIGHT_COUNT_ID: u32 = 8;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PipelineKey {
    /// Subpass 0. `model` and `lights` matter only per vertex (Gouraud lighting in the
    /// vertex shader); they are 0 otherwise.
    Geometry { reversed_z: bool, wood: bool, per_vertex: bool, model: u32, sphere: bool, lights: u32, cull: Cull },
    /// Subpass 1: one of the SHADE_* variants; covered pixels only.
    /// `lights`: the scene's light count (0 for the variants that light nothing).
    Shade { reversed_z: bool, variant: u32, lights: u32 },
    /// Post-process: contour detector 0 (none), 1 (depth + normals), 2 (absolute depth).
    /// `wide`: contour lines wider than 1 px.
    Post { detector: u32, wide: bool },
}

pub struct Layouts {
    pub geometry: vk::PipelineLayout,
    pub shade: vk::PipelineLayout,
    pub post: vk::PipelineLayout,
}

pub struct Pipelines {
    map: HashMap<PipelineKey, Pipeline>,
    gbuffer_vert: ShaderModule,
    gbuffer_frag: ShaderModule,
    fullscreen: ShaderModule,
    shade_vert: ShaderModule,
    shade: ShaderModule,
    post: ShaderModule,
    cache: PipelineCache,
    device: Arc<Device>,
}

impl Pipelines {
    pub fn new(device: &Arc<Device>) -> GpuResult<Self> {
        Ok(Self {
            map: HashMap::new(),
            gbuffer_vert: ShaderModule::new(device, "gbuffer.vert", shaders::GBUFFER_VERT)?,
            gbuffer_frag: ShaderModule::new(device, "gbuffer.frag", shaders::GBUFFER_FRAG)?,
            fullscreen: ShaderModule::new(device, "fullscreen.vert", shaders::FULLSCREEN_VERT)?,
            shade_vert: ShaderModule::new(device, "shade.vert", shaders::SHADE_VERT)?,
            shade: ShaderModule::new(device, "shade.frag", shaders::SHADE_FRAG)?,
            post: ShaderModule::new(device, "post.frag", shaders::POST_FRAG)?,
            cache: PipelineCache::new(device)?,
            device: device.clone(),
        })
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The pipeline for `key`; it must have been made by [`ensure`](Self::ensure).
    pub fn get(&self, key: PipelineKey) -> vk::Pipeline {
        self.map.get(&key).map_or(vk::Pipeline::null(), |p| p.raw)
    }

    /// Creates the pipeline for `key` if it does not exist yet.
    pub fn ensure(&mut self, key: PipelineKey, layouts: &Layouts, gbuffer: &RenderPass, post: &RenderPass) -> GpuResult<()> {
        if self.map.contains_key(&key) {
            return Ok(());
        }
        let name = format!("{key:?}");
        let full_screen = |vertex, fragment, layout, render_pass, subpass, constants: &[(u32, u32)], depth_compare| GraphicsPipelineDesc {
            name: &name,
            vertex,
            fragment,
            layout,
            render_pass,
            subpass,
            color_attachments: 1,
            mesh_input: false,
            depth_compare,
            depth_write: false,
            cull: vk::CullModeFlags::NONE,
            polygon: vk::PolygonMode::FILL,
            constants: constants.to_vec(),
        };
        let desc = match key {
            PipelineKey::Geometry { reversed_z, wood, per_vertex, model, sphere, lights, cull } => GraphicsPipelineDesc {
                name: &name,
                vertex: &self.gbuffer_vert,
                fragment: &self.gbuffer_frag,
                layout: layouts.geometry,
                render_pass: gbuffer.raw,
                subpass: 0,
                color_attachments: 2,
                mesh_input: true,
                depth_compare: Some(if reversed_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS }),
                depth_write: true,
                // Two-sided unless the draw is a closed shape seen from outside (frame_data::Cull).
                cull: match cull {
                    Cull::None => vk::CullModeFlags::NONE,
                    Cull::Back => vk::CullModeFlags::BACK,
                    Cull::Front => vk::CullModeFlags::FRONT,
                },
                polygon: vk::PolygonMode::FILL,
                constants: vec![(0, wood as u32), (1, per_vertex as u32), (2, model), (3, sphere as u32), (LIGHT_COUNT_ID, lights)],
            },
            PipelineKey::Shade { reversed_z, variant, lights } => {
                // A read-only depth test picks the pixels: covered ones lie beyond the cleared
                // value (reversed: > 0, standard: < 1), where the triangle is drawn.
                let compare = if reversed_z { vk::CompareOp::LESS } else { vk::CompareOp::GREATER };
                full_screen(&self.shade_vert, &self.shade, layouts.shade, gbuffer.raw, 1, &[(0, variant), (LIGHT_COUNT_ID, lights)], Some(compare))
            }
            PipelineKey::Post { detector, wide } => full_screen(&self.fullscreen, &self.post, layouts.post, post.raw, 0, &[(0, detector), (1, wide as u32)], None),
        };
        let pipeline = Pipeline::graphics(&self.device, self.cache.raw, &desc)?;
        self.map.insert(key, pipeline);
        Ok(())
    }
}
