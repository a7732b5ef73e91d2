//! The renderer's graphics pipelines: created for the keys a frame plan binds, on first use,
//! on every core, and cached. Every mode is its own pipeline (specialization constants) so no
//! shader carries code for a mode that is off: CPU rasterizers such as lavapipe run both sides
//! of a branch under a SIMD mask. Each key's description is its pass module's
//! (`render/passes/`).

use super::passes::gbuffer::Passes;
use super::passes::PipelineKey;
use crate::gpu::pipeline::{Pipeline, ShaderModule};
use crate::gpu::pipeline_cache::PipelineCache;
use crate::gpu::{shaders, Device, GpuError, GpuResult};
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

pub struct Layouts {
    pub geometry: vk::PipelineLayout,
    pub shade: vk::PipelineLayout,
    pub post: vk::PipelineLayout,
    pub particles: vk::PipelineLayout,
    pub mesh_edges: vk::PipelineLayout,
}

/// What a pass module's pipeline description points at.
pub struct DescContext<'a> {
    pub shaders: &'a Shaders,
    pub layouts: &'a Layouts,
    pub passes: &'a Passes,
}

/// The shader modules of the frame's pipelines (build.rs compiles them).
pub struct Shaders {
    pub gbuffer_vert: ShaderModule,
    pub gbuffer_frag: ShaderModule,
    /// The `_ms` modules: build.rs's variants for the MSAA 4× G-buffer (float surface).
    pub gbuffer_ms_frag: ShaderModule,
    pub shade_ms: ShaderModule,
    pub shade_ms_classify: ShaderModule,
    pub background_ms: ShaderModule,
    pub particle_ms_frag: ShaderModule,
    pub resolve_ms_frag: ShaderModule,
    pub fullscreen: ShaderModule,
    pub shade_vert: ShaderModule,
    pub shade: ShaderModule,
    pub post: ShaderModule,
    pub background: ShaderModule,
    pub particle_vert: ShaderModule,
    pub particle_frag: ShaderModule,
    pub resolve_vert: ShaderModule,
    pub resolve_frag: ShaderModule,
    pub fringe_vert: ShaderModule,
    pub fringe_frag: ShaderModule,
    pub mesh_edges_vert: ShaderModule,
    pub mesh_edges_frag: ShaderModule,
    pub lines_vert: ShaderModule,
    pub lines_frag: ShaderModule,
    pub shadow_vert: ShaderModule,
    pub shadow_frag: ShaderModule,
    pub shadow_sphere_vert: ShaderModule,
    pub shadow_sphere_frag: ShaderModule,
}

pub struct Pipelines {
    map: HashMap<PipelineKey, Pipeline>,
    shaders: Shaders,
    pub cache: PipelineCache,
    device: Arc<Device>,
}

impl Shaders {
    fn new(device: &Arc<Device>) -> GpuResult<Self> {
        Ok(Self {
            gbuffer_vert: ShaderModule::new(device, "gbuffer.vert", shaders::GBUFFER_VERT)?,
            gbuffer_frag: ShaderModule::new(device, "gbuffer.frag", shaders::GBUFFER_FRAG)?,
            gbuffer_ms_frag: ShaderModule::new(device, "gbuffer_ms.frag", shaders::GBUFFER_MS_FRAG)?,
            shade_ms: ShaderModule::new(device, "shade_ms.frag", shaders::SHADE_MS_FRAG)?,
            shade_ms_classify: ShaderModule::new(device, "shade_ms_classify.frag", shaders::SHADE_MS_CLASSIFY_FRAG)?,
            background_ms: ShaderModule::new(device, "background_ms.frag", shaders::BACKGROUND_MS_FRAG)?,
            particle_ms_frag: ShaderModule::new(device, "particle_ms.frag", shaders::PARTICLE_MS_FRAG)?,
            resolve_ms_frag: ShaderModule::new(device, "particle_resolve_ms.frag", shaders::PARTICLE_RESOLVE_MS_FRAG)?,
            fullscreen: ShaderModule::new(device, "fullscreen.vert", shaders::FULLSCREEN_VERT)?,
            shade_vert: ShaderModule::new(device, "shade.vert", shaders::SHADE_VERT)?,
            shade: ShaderModule::new(device, "shade.frag", shaders::SHADE_FRAG)?,
            post: ShaderModule::new(device, "post.frag", shaders::POST_FRAG)?,
            background: ShaderModule::new(device, "background.frag", shaders::BACKGROUND_FRAG)?,
            particle_vert: ShaderModule::new(device, "particle.vert", shaders::PARTICLE_VERT)?,
            particle_frag: ShaderModule::new(device, "particle.frag", shaders::PARTICLE_FRAG)?,
            resolve_vert: ShaderModule::new(device, "particle_resolve.vert", shaders::PARTICLE_RESOLVE_VERT)?,
            resolve_frag: ShaderModule::new(device, "particle_resolve.frag", shaders::PARTICLE_RESOLVE_FRAG)?,
            fringe_vert: ShaderModule::new(device, "fringe.vert", shaders::FRINGE_VERT)?,
            fringe_frag: ShaderModule::new(device, "fringe.frag", shaders::FRINGE_FRAG)?,
            mesh_edges_vert: ShaderModule::new(device, "mesh_edges.vert", shaders::MESH_EDGES_VERT)?,
            mesh_edges_frag: ShaderModule::new(device, "mesh_edges.frag", shaders::MESH_EDGES_FRAG)?,
            lines_vert: ShaderModule::new(device, "lines.vert", shaders::LINES_VERT)?,
            lines_frag: ShaderModule::new(device, "lines.frag", shaders::LINES_FRAG)?,
            shadow_vert: ShaderModule::new(device, "shadow.vert", shaders::SHADOW_VERT)?,
            shadow_frag: ShaderModule::new(device, "shadow.frag", shaders::SHADOW_FRAG)?,
            shadow_sphere_vert: ShaderModule::new(device, "shadow_sphere.vert", shaders::SHADOW_SPHERE_VERT)?,
            shadow_sphere_frag: ShaderModule::new(device, "shadow_sphere.frag", shaders::SHADOW_SPHERE_FRAG)?,
        })
    }
}

impl Pipelines {
    pub fn new(device: &Arc<Device>, cache: PipelineCache) -> GpuResult<Self> {
        Ok(Self { map: HashMap::new(), shaders: Shaders::new(device)?, cache, device: device.clone() })
    }

    /// Whether `key`'s pipeline exists.
    pub fn has(&self, key: PipelineKey) -> bool {
        self.map.contains_key(&key)
    }

    /// Pipelines made so far.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The pipeline for `key`; an error if [`ensure`](Self::ensure) has not made it.
    pub fn get(&self, key: PipelineKey) -> GpuResult<vk::Pipeline> {
        self.map.get(&key).map(|p| p.raw).ok_or_else(|| GpuError::Setup(format!("pipeline {key:?} was never created")))
    }

    /// Creates the pipelines of `keys` that do not exist yet, on as many threads as the
    /// machine has cores (pipeline creation is compilation: on a CPU driver it is most of the
    /// first frame's time, and drivers compile separate pipelines concurrently).
    pub fn ensure_all(
        &mut self,
        keys: impl IntoIterator<Item = PipelineKey>,
        layouts: &Layouts,
        passes: &Passes,
    ) -> GpuResult<()> {
        let mut missing = Vec::new();
        for key in keys {
            if !self.map.contains_key(&key) && !missing.contains(&key) {
                missing.push(key);
            }
        }
        if missing.is_empty() {
            return Ok(());
        }
        let names: Vec<String> = missing.iter().map(|k| format!("{k:?}")).collect();
        let context = DescContext { shaders: &self.shaders, layouts, passes };
        let descs: Vec<_> = missing.iter().zip(&names).map(|(k, name)| k.desc(name, &context)).collect();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, descs.len());
        let (device, cache) = (&self.device, self.cache.raw);
        let created: Vec<GpuResult<Pipeline>> = if threads == 1 {
            descs.iter().map(|d| Pipeline::graphics(device, cache, d)).collect()
        } else {
            // Pipeline i on thread i mod threads; the cache is internally synchronized.
            let per_thread: Vec<Vec<(usize, GpuResult<Pipeline>)>> = std::thread::scope(|scope| {
                let handles: Vec<_> = (0..threads)
                    .map(|t| {
                        let descs = &descs;
                        scope.spawn(move || {
                            (t..descs.len())
                                .step_by(threads)
                                .map(|i| (i, Pipeline::graphics(device, cache, &descs[i])))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| {
                        h.join().unwrap_or_else(|_| vec![(0, Err(GpuError::Setup("pipeline thread panicked".into())))])
                    })
                    .collect()
            });
            let mut ordered: Vec<Option<GpuResult<Pipeline>>> = (0..descs.len()).map(|_| None).collect();
            for (i, result) in per_thread.into_iter().flatten() {
                ordered[i] = Some(result);
            }
            ordered
                .into_iter()
                .map(|r| r.unwrap_or_else(|| Err(GpuError::Setup("pipeline not created".into()))))
                .collect()
        };
        drop(descs);
        for (key, pipeline) in missing.into_iter().zip(created) {
            self.map.insert(key, pipeline?);
        }
        Ok(())
    }
}
