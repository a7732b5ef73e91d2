//! The renderer's pipeline variants: which one each draw needs ([`PipelineKey`]'s
//! constructors) and the pipelines themselves, created on first use and cached. Every mode is
//! its own pipeline (specialization constants) so no shader carries code for a mode that is
//! off: CPU rasterizers such as lavapipe run both sides of a branch under a SIMD mask.

use super::cull::Cull;
use super::frame_data::{DrawClass, FrameData};
use super::particle_data::ParticleFrame;
use super::renderpass::Passes;
use super::settings::{ContourDetector, Model, RenderSettings};
use super::targets::sample_flags;
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput, Pipeline, ShaderModule};
use crate::gpu::pipeline_cache::PipelineCache;
use crate::gpu::{shaders, Device, GpuError, GpuResult};
use crate::shader_interface as si;
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PipelineKey {
    /// Subpass 0. `model` and `lights` matter only per vertex (Gouraud lighting in the
    /// vertex shader); they are 0 otherwise.
    /// `band_limit`: band-limited wood turbulence (only with `wood`).
    Geometry {
        reversed_z: bool,
        wood: bool,
        band_limit: bool,
        per_vertex: bool,
        model: u32,
        sphere: bool,
        lights: u32,
        cull: Cull,
        /// Texture coordinates from vertex binding 1 and the material's image sampled.
        textured: bool,
        /// In the direct G-buffer pass (no post pass; `FrameData::direct`).
        direct: bool,
        /// Analytic anti-aliasing: `COVERAGE_*` of the outline whose partly covered pixels
        /// are left to the fringe.
        coverage: u32,
        /// In the MSAA 4× G-buffer pass (4 samples, the float surface target).
        msaa: bool,
    },
    /// Subpass 1, after the shading: the fringe of draws whose outline is `coverage`
    /// (analytic anti-aliasing), shaded forward with `model` and blended.
    Fringe { reversed_z: bool, coverage: u32, wood: bool, band_limit: bool, model: u32, lights: u32, direct: bool },
    /// Subpass 1: an illumination model or `SHADE_PASSTHROUGH`; covered pixels only.
    /// `lights`: the scene's light count (0 for the variants that light nothing).
    /// `direct`: writing the output image (clamped, NaN as magenta) in the direct pass.
    /// `msaa`: 0, or which draw of MSAA's shading subpass (`si::MSAA_*`: the edge mask, the
    /// pixels shaded once, the pixels shaded per sample) over the 4-sample G-buffer.
    Shade { reversed_z: bool, variant: u32, lights: u32, direct: bool, msaa: u32 },
    /// Direct pass, subpass 1: the background gradient where nothing was drawn (`msaa`: where
    /// MSAA's edge mask says no sample is covered).
    Background { msaa: bool },
    /// Subpass 0: the particle impostors of an emitter (`wood`: its material's texture).
    Particles { reversed_z: bool, wood: bool, band_limit: bool, direct: bool, msaa: bool },
    /// Subpass 0: the particle splat's resolve (`wood`: some emitter's material is wooden).
    ParticleResolve { reversed_z: bool, wood: bool, band_limit: bool, direct: bool, msaa: bool },
    /// Post-process: one of the `DETECTOR_*` values. `wide`: contour lines wider than 1 px.
    /// `supersample`: G-buffer pixels per output pixel along each axis, box-filtered.
    /// `fxaa`: FXAA 3.11 before the contours (single-sample frames only).
    Post { detector: u32, wide: bool, supersample: u32, fxaa: bool },
}

impl PipelineKey {
    /// The geometry pipeline for draws of `class` in a view shading with `model`.
    pub fn geometry(
        settings: &RenderSettings,
        light_count: u32,
        (wood, sphere, cull, textured, outline): DrawClass,
        model: Model,
        direct: bool,
        analytic_aa: bool,
    ) -> Self {
        let per_vertex = settings.per_vertex;
        let (model, lights) = if per_vertex { (model.index(), light_count) } else { (0, 0) };
        let band_limit = wood && !per_vertex && settings.band_limited_wood;
        PipelineKey::Geometry {
            reversed_z: settings.reversed_z,
            wood,
            band_limit,
            per_vertex,
            model,
            sphere,
            lights,
            cull,
            textured: textured && !per_vertex,
            direct,
            coverage: if analytic_aa { outline } else { si::COVERAGE_NONE },
            msaa: settings.aa.msaa(),
        }
    }

    /// The fringe pipeline of draws of `class` (an outline) in a view shading with `model`.
    pub fn fringe(settings: &RenderSettings, light_count: u32, class: DrawClass, model: Model, direct: bool) -> Self {
        let (wood, _, _, _, coverage) = class;
        PipelineKey::Fringe {
            reversed_z: settings.reversed_z,
            coverage,
            wood,
            band_limit: wood && settings.band_limited_wood,
            model: model.index(),
            lights: light_count,
            direct,
        }
    }

    /// The impostor pipeline of an emitter whose material is `wood`en (with the texture on).
    pub fn particles(settings: &RenderSettings, wood: bool, direct: bool) -> Self {
        let band_limit = wood && settings.band_limited_wood;
        let msaa = settings.aa.msaa();
        PipelineKey::Particles { reversed_z: settings.reversed_z, wood, band_limit, direct, msaa }
    }

    /// The splat's resolve for the frame's emitters.
    pub fn particle_resolve(settings: &RenderSettings, frame: &ParticleFrame, direct: bool) -> Self {
        let wood = frame.emitters.iter().any(|e| e.wood);
        let band_limit = wood && settings.band_limited_wood;
        let msaa = settings.aa.msaa();
        PipelineKey::ParticleResolve { reversed_z: settings.reversed_z, wood, band_limit, direct, msaa }
    }

    /// The shading subpass's pipeline for the covered pixels of a view with `model`; with MSAA
    /// the draw `msaa` (`si::MSAA_*`; ignored without MSAA).
    pub fn shade(settings: &RenderSettings, light_count: u32, model: Model, direct: bool, msaa: u32) -> Self {
        let reversed_z = settings.reversed_z;
        let msaa = if settings.aa.msaa() { msaa } else { 0 };
        if msaa == si::MSAA_CLASSIFY {
            // The same for every model.
            PipelineKey::Shade { reversed_z, variant: 0, lights: 0, direct, msaa }
        } else if settings.per_vertex {
            PipelineKey::Shade { reversed_z, variant: si::SHADE_PASSTHROUGH, lights: 0, direct, msaa }
        } else {
            PipelineKey::Shade { reversed_z, variant: model.index(), lights: light_count, direct, msaa }
        }
    }

    /// The post pass's pipeline for a view with or without contours.
    pub fn post(settings: &RenderSettings, contours: bool) -> Self {
        let detector = match (contours, &settings.contour.detector) {
            (false, _) => si::DETECTOR_NONE,
            (true, ContourDetector::DepthNormal) => si::DETECTOR_DEPTH_NORMAL,
            (true, ContourDetector::AbsoluteDepth) => si::DETECTOR_ABSOLUTE_DEPTH,
        };
        let wide = detector != si::DETECTOR_NONE && settings.contour.width.clamp(1, 8) > 1;
        // Contour lines are drawn over the silhouettes FXAA would blend: it would only smear
        // the surface and background beside them (measured: edge error up 7 % under Gooch with
        // lines), so a view with contours keeps its single sample.
        let fxaa = settings.aa == super::settings::Antialiasing::Fxaa && detector == si::DETECTOR_NONE;
        PipelineKey::Post { detector, wide, supersample: settings.aa.supersample(), fxaa }
    }

    /// Every pipeline the frame binds, in the order it binds them (`drawn_background`: a
    /// direct frame draws its background rather than copying it in, `Passes::copied_background`).
    pub fn for_frame(data: &FrameData, drawn_background: bool) -> Vec<Self> {
        let mut keys = Vec::new();
        for view in &data.views {
            let (settings, lights, direct) = (&data.settings, data.light_count, data.direct);
            let analytic = data.analytic_aa(view);
            for run in data.class_runs() {
                let class = data.draws[run.start].class();
                keys.push(Self::geometry(settings, lights, class, view.model, direct, analytic));
            }
            if let Some(p) = data.particles.as_ref().filter(|p| p.visible) {
                keys.extend(p.emitters.iter().map(|e| Self::particles(settings, e.wood, direct)));
                if p.splat {
                    keys.push(Self::particle_resolve(settings, p, direct));
                }
            }
            if settings.aa.msaa() {
                for step in [si::MSAA_CLASSIFY, si::MSAA_SHADE_ONCE, si::MSAA_SHADE_SAMPLES] {
                    keys.push(Self::shade(settings, lights, view.model, direct, step));
                }
            } else {
                keys.push(Self::shade(settings, lights, view.model, direct, 0));
            }
            if direct && drawn_background {
                keys.push(PipelineKey::Background { msaa: settings.aa.msaa() });
            }
            if analytic {
                for run in data.class_runs() {
                    let class = data.draws[run.start].class();
                    if class.4 != si::COVERAGE_NONE {
                        keys.push(Self::fringe(settings, lights, class, view.model, direct));
                    }
                }
            }
            if !direct {
                keys.push(Self::post(settings, view.contours));
            }
        }
        keys
    }
}

pub struct Layouts {
    pub geometry: vk::PipelineLayout,
    pub shade: vk::PipelineLayout,
    pub post: vk::PipelineLayout,
    pub particles: vk::PipelineLayout,
}

pub struct Pipelines {
    map: HashMap<PipelineKey, Pipeline>,
    gbuffer_vert: ShaderModule,
    gbuffer_frag: ShaderModule,
    /// The `_ms` modules: build.rs's variants for the MSAA 4× G-buffer (float surface).
    gbuffer_ms_frag: ShaderModule,
    shade_ms: ShaderModule,
    shade_ms_classify: ShaderModule,
    background_ms: ShaderModule,
    particle_ms_frag: ShaderModule,
    resolve_ms_frag: ShaderModule,
    fullscreen: ShaderModule,
    shade_vert: ShaderModule,
    shade: ShaderModule,
    post: ShaderModule,
    background: ShaderModule,
    particle_vert: ShaderModule,
    particle_frag: ShaderModule,
    resolve_vert: ShaderModule,
    resolve_frag: ShaderModule,
    fringe_vert: ShaderModule,
    fringe_frag: ShaderModule,
    pub cache: PipelineCache,
    device: Arc<Device>,
}

impl Pipelines {
    pub fn new(device: &Arc<Device>, cache: PipelineCache) -> GpuResult<Self> {
        Ok(Self {
            map: HashMap::new(),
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
            cache,
            device: device.clone(),
        })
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
        let descs: Vec<_> = missing.iter().zip(&names).map(|(&k, name)| self.desc(k, name, layouts, passes)).collect();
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

    /// Creation parameters of the pipeline for `key`.
    fn desc<'a>(
        &'a self,
        key: PipelineKey,
        name: &'a str,
        layouts: &Layouts,
        passes: &Passes,
    ) -> GraphicsPipelineDesc<'a> {
        let pass = |direct: bool, msaa: bool| passes.gbuffer_for(direct, msaa).raw;
        let samples = |msaa: bool| sample_flags(if msaa { 4 } else { 1 });
        let one = samples(false);
        let full_screen = |vertex, fragment, layout, render_pass, subpass, constants: &[(u32, u32)], depth_compare| {
            GraphicsPipelineDesc {
                name,
                vertex,
                fragment,
                layout,
                render_pass,
                subpass,
                color_attachments: 1,
                mesh_input: MeshInput::None,
                depth_compare,
                depth_write: false,
                cull: vk::CullModeFlags::NONE,
                polygon: vk::PolygonMode::FILL,
                blend: false,
                color_write: true,
                samples: one,
                constants: constants.to_vec(),
            }
        };
        match key {
            PipelineKey::Geometry {
                reversed_z,
                wood,
                band_limit,
                per_vertex,
                model,
                sphere,
                lights,
                cull,
                textured,
                direct,
                coverage,
                msaa,
            } => GraphicsPipelineDesc {
                name,
                vertex: &self.gbuffer_vert,
                fragment: if msaa { &self.gbuffer_ms_frag } else { &self.gbuffer_frag },
                layout: layouts.geometry,
                render_pass: pass(direct, msaa),
                subpass: 0,
                color_attachments: 2,
                mesh_input: if textured { MeshInput::PositionNormalUv } else { MeshInput::PositionNormal },
                depth_compare: Some(if reversed_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS }),
                depth_write: true,
                cull: cull.mode(),
                polygon: vk::PolygonMode::FILL,
                blend: false,
                color_write: true,
                samples: samples(msaa),
                constants: vec![
                    (si::SPEC_WOOD, wood as u32),
                    (si::SPEC_PER_VERTEX, per_vertex as u32),
                    (si::SPEC_VERTEX_MODEL, model),
                    (si::SPEC_SPHERE, sphere as u32),
                    (si::SPEC_BAND_LIMIT, band_limit as u32),
                    (si::SPEC_TEXTURED, textured as u32),
                    (si::SPEC_LIGHT_COUNT, lights),
                    (si::SPEC_COVERAGE, coverage),
                ],
            },
            PipelineKey::Fringe { reversed_z, coverage, wood, band_limit, model, lights, direct } => {
                GraphicsPipelineDesc {
                    name,
                    vertex: &self.fringe_vert,
                    fragment: &self.fringe_frag,
                    layout: layouts.geometry,
                    render_pass: pass(direct, false),
                    subpass: 1,
                    color_attachments: 1,
                    mesh_input: MeshInput::None,
                    // Behind nearer surfaces (the read-only depth of subpass 1), in front of
                    // what the G-buffer holds at its partly covered pixels.
                    depth_compare: Some(if reversed_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS }),
                    depth_write: false,
                    cull: vk::CullModeFlags::NONE,
                    polygon: vk::PolygonMode::FILL,
                    blend: true,
                    color_write: true,
                    samples: one,
                    constants: vec![
                        (si::SPEC_COVERAGE, coverage),
                        (si::SPEC_WOOD, wood as u32),
                        (si::SPEC_BAND_LIMIT, band_limit as u32),
                        (si::SPEC_VERTEX_MODEL, model),
                        (si::SPEC_LIGHT_COUNT, lights),
                        (si::SPEC_FRINGE_DIRECT, direct as u32),
                    ],
                }
            }
            PipelineKey::Shade { reversed_z, variant, lights, direct, msaa } => {
                // A read-only depth test picks the pixels: covered ones lie beyond the cleared
                // value (reversed: > 0, standard: < 1), where the triangle is drawn. MSAA's
                // subpass 1 tests its edge mask instead (a 1-sample depth): the classifying
                // draw writes it (always), the two shading draws pass where it equals the
                // triangle's depth (the viewport pins it to the mask value they shade).
                let compare = match msaa {
                    0 if reversed_z => vk::CompareOp::LESS,
                    0 => vk::CompareOp::GREATER,
                    si::MSAA_CLASSIFY => vk::CompareOp::ALWAYS,
                    _ => vk::CompareOp::EQUAL,
                };
                let constants = [
                    (si::SPEC_SHADE_MODEL, variant),
                    (si::SPEC_LIGHT_COUNT, lights),
                    (si::SPEC_DIRECT, direct as u32),
                    (si::SPEC_MSAA_STEP, msaa),
                ];
                let fragment = match msaa {
                    0 => &self.shade,
                    si::MSAA_CLASSIFY => &self.shade_ms_classify,
                    _ => &self.shade_ms,
                };
                let pass = pass(direct, msaa != 0);
                // The classifier needs no view ray.
                let vertex = if msaa == si::MSAA_CLASSIFY { &self.fullscreen } else { &self.shade_vert };
                let desc = full_screen(vertex, fragment, layouts.shade, pass, 1, &constants, Some(compare));
                GraphicsPipelineDesc {
                    // MSAA: HDR and the single-sample surface (neither by the classifying draw).
                    color_attachments: if msaa != 0 { 2 } else { 1 },
                    color_write: msaa != si::MSAA_CLASSIFY,
                    depth_write: msaa == si::MSAA_CLASSIFY,
                    ..desc
                }
            }
            PipelineKey::Background { msaa } => {
                // The pixels still at the cleared depth (MSAA: the edge mask's cleared value),
                // where the triangle is drawn.
                let compare = Some(vk::CompareOp::EQUAL);
                let fragment = if msaa { &self.background_ms } else { &self.background };
                let desc = full_screen(&self.fullscreen, fragment, layouts.shade, pass(true, msaa), 1, &[], compare);
                // MSAA: the subpass also has the single-sample surface (written, not kept).
                GraphicsPipelineDesc { color_attachments: if msaa { 2 } else { 1 }, ..desc }
            }
            PipelineKey::Particles { reversed_z, wood, band_limit, direct, msaa }
            | PipelineKey::ParticleResolve { reversed_z, wood, band_limit, direct, msaa } => GraphicsPipelineDesc {
                name,
                vertex: if matches!(key, PipelineKey::Particles { .. }) {
                    &self.particle_vert
                } else {
                    &self.resolve_vert
                },
                fragment: match (matches!(key, PipelineKey::Particles { .. }), msaa) {
                    (true, false) => &self.particle_frag,
                    (true, true) => &self.particle_ms_frag,
                    (false, false) => &self.resolve_frag,
                    (false, true) => &self.resolve_ms_frag,
                },
                layout: layouts.particles,
                render_pass: pass(direct, msaa),
                subpass: 0,
                color_attachments: 2,
                mesh_input: MeshInput::None,
                depth_compare: Some(if reversed_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS }),
                depth_write: true,
                cull: vk::CullModeFlags::NONE,
                polygon: vk::PolygonMode::FILL,
                blend: false,
                color_write: true,
                samples: samples(msaa),
                constants: vec![(si::SPEC_WOOD, wood as u32), (si::SPEC_BAND_LIMIT, band_limit as u32)],
            },
            PipelineKey::Post { detector, wide, supersample, fxaa } => {
                let constants = [
                    (si::SPEC_DETECTOR, detector),
                    (si::SPEC_WIDE, wide as u32),
                    (si::SPEC_SUPERSAMPLE, supersample),
                    (si::SPEC_FXAA, fxaa as u32),
                    (si::SPEC_BACKGROUND_LOADED, passes.copied_background as u32),
                ];
                full_screen(&self.fullscreen, &self.post, layouts.post, passes.post.raw, 0, &constants, None)
            }
        }
    }
}
