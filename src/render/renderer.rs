//! The renderer: owns the passes, their pipelines and bindings, the G-buffer targets and the
//! mesh and texture caches, and turns a [`FrameData`] the caller built into one submitted
//! frame: G-buffer pass (geometry subpass, shading subpass) → post-process pass → optional
//! readback; or, when the post pass would do nothing, the direct G-buffer pass writing the
//! output image → readback.
//! Recording lives in `record.rs`, uniforms and descriptor sets in `bindings.rs`.

use super::background::BackgroundCopy;
use super::bindings::Bindings;
use super::frame_data::FrameData;
use super::meshes::MeshCache;
use super::particle_data::ParticleSlot;
use super::particles::ParticleSystem;
use super::passes::gbuffer::Passes;
use super::passes::readback::Readback;
use super::pick::Picker;
use super::pipelines::Pipelines;
use super::plan::{Capabilities, Extras, FramePlan, Stamp};
use super::record::{Effects, Recording};
use super::targets::Targets;
use super::textures::Textures;
use super::timing::GpuTimes;
use super::uniforms::NodeUniform;
use crate::gpu::frame::{Frames, FRAMES_IN_FLIGHT};
use crate::gpu::pipeline_cache::PipelineCache;
use crate::gpu::query::TimestampPool;
use crate::gpu::render_pass::Framebuffer;
use crate::gpu::{Device, GpuResult};
use crate::scene::mesh::MeshData;
use ash::vk;
use std::sync::Arc;
use std::time::Instant;

mod frame_loop;
mod targets;
mod warm;
pub use frame_loop::FrameStep;

/// Creation parameters of a [`Renderer`].
pub struct RendererDesc {
    pub extent: vk::Extent2D,
    /// Format of the image the post-process pass writes (swapchain or headless output).
    pub output_format: vk::Format,
    /// Whether that image is presented (swapchain) or copied to the host (headless).
    pub present: bool,
    /// A file that keeps the pipeline cache between runs (`gpu::pipeline_cache`); `None`:
    /// a cache for this run only.
    pub pipeline_cache: Option<std::path::PathBuf>,
    /// The output images take copies (TRANSFER_DST usage): direct frames copy their
    /// background in (`render::background`) where the format allows, else draw it.
    pub output_copies: bool,
    /// The output images can be copied from (TRANSFER_SRC usage): a direct frame's mesh edges
    /// read such a copy (`passes::mesh_edges`); else direct frames draw none.
    pub output_copy_source: bool,
}

/// Where one frame goes: the post pass's framebuffer, an optional copy to the host, and the
/// semaphores its submission waits on and signals.
pub struct FrameOutput<'a> {
    pub framebuffer: &'a Framebuffer,
    pub readback: Option<Readback<'a>>,
    pub wait: Option<(vk::Semaphore, vk::PipelineStageFlags)>,
    pub signal: Option<vk::Semaphore>,
    /// The output image the framebuffer's attachment views (the background's copy target).
    pub image: vk::Image,
    /// Recorded after the post pass, before the readback: the viewer's panel.
    pub overlay: Option<&'a mut dyn FnMut(vk::CommandBuffer) -> GpuResult<()>>,
    /// An output pixel whose node to find (`render/pick.rs`); read it with
    /// [`Renderer::picked`] after this frame.
    pub pick: Option<(u32, u32)>,
}

/// What one frame cost, as measured.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameReport {
    /// Building uniforms and the draw list from the scene (measured by the caller, who builds).
    pub cpu_build_ms: f64,
    /// Uploading uniforms and recording the command buffer.
    pub cpu_record_ms: f64,
    /// The same two as the building thread's CPU time (`stats::thread_cpu_ms`): without the
    /// time other threads — a CPU driver's rasterizers among them — held the cores.
    pub cpu_build_thread_ms: f64,
    pub cpu_record_thread_ms: f64,
    /// Of the recording's wall time: creating the pipelines the frame needed and did not have
    /// (the first frame's, a newly switched mode's; 0 once they exist).
    pub cpu_pipelines_ms: f64,
    pub draws: usize,
    /// Instanced draw calls that drew them (all views).
    pub draw_calls: usize,
    /// Shapes left out because no view's frustum reaches them (`render::visibility`).
    pub culled: usize,
    /// Shadow map layers this frame drew, and those it kept as an earlier frame drew them
    /// (nothing they see changed: `ShadowMaps::kept`).
    pub shadow_layers_drawn: u32,
    pub shadow_layers_kept: u32,
    /// This frame's GPU times (`None` where the queue has no timestamps).
    pub gpu: Option<GpuTimes>,
    /// The frame's number, from 1, in the order the renderer began them.
    pub frame: u64,
}

pub struct Renderer {
    // Field order is drop order: everything below holds an Arc<Device>.
    pub frames: Frames,
    /// Made for the first frame with particles; remade when a frame needs more slots.
    particles: Option<ParticleSystem>,
    /// Made for the first pick (a click in the viewer).
    picker: Option<Picker>,
    textures: Textures,
    /// The shadow map array; one texel until a frame casts shadows (`shadow_maps`).
    shadow_maps: super::shadow_maps::ShadowMaps,
    /// The environment's maps; black until a frame is lit by one.
    environment: super::environment::EnvironmentMaps,
    bindings: Bindings,
    /// The G-buffer pass's framebuffer (the MSAA pass's with 4-sample targets): only with an
    /// HDR target (a frame that needs post).
    gbuffer_fb: Option<Framebuffer>,
    /// The direct pass's framebuffers (G-buffer targets + an output image), by output view;
    /// made on first use, dropped when the targets or the output images change.
    direct_fbs: std::collections::HashMap<vk::ImageView, Framebuffer>,
    /// At the output's size times the frame's supersampling.
    targets: Targets,
    /// The size of the image the post pass writes.
    output_extent: vk::Extent2D,
    output_format: vk::Format,
    /// The output images can be copied from (`RendererDesc::output_copy_source`).
    output_copy_source: bool,
    supersample: u32,
    meshes: MeshCache,
    pipelines: Pipelines,
    timestamps: Option<TimestampPool>,
    /// The G-buffer passes (plain, MSAA, each also writing the output directly) and post.
    passes: Passes,
    /// The frames' background, where it is copied in (`Passes::copied_background`).
    background: Option<BackgroundCopy>,
    /// The report of the frame each slot holds, until its fence (`frame_loop`).
    in_flight: [Option<FrameReport>; FRAMES_IN_FLIGHT],
    frames_begun: u64,
    /// The slot whose fence `begin_frame` waited for, until the frame recorded in it is
    /// submitted: its buffers may be written (`node_blocks`).
    waited: Option<usize>,
    pub device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> GpuResult<Self> {
        check_texture_limits(device)?;
        let copied_background = desc.output_copies && super::background::encodes(desc.output_format);
        let passes = Passes::new(device, desc.output_format, desc.present, copied_background)?;
        let background = copied_background.then(|| BackgroundCopy::new(device, desc.output_format));
        // No HDR target until a frame needs the post pass (the default frame does not).
        let targets = Targets::new(device, desc.extent, false, 1, None)?;
        let gbuffer_fb = None;
        let cache = match &desc.pipeline_cache {
            Some(path) => PipelineCache::persistent(device, path.clone())?,
            None => PipelineCache::new(device)?,
        };
        let frames = Frames::new(device)?;
        let bindings = Bindings::new(device, &targets)?;
        let textures = Textures::new(device, &bindings.layouts.textures, &frames.pool)?;
        let shadow_maps = super::shadow_maps::ShadowMaps::new(device, &passes.shadow, &frames.pool, 1, 1)?;
        // SAFETY: no frame has been recorded yet.
        unsafe { bindings.write_shadow_maps(&shadow_maps) };
        let environment = super::environment::EnvironmentMaps::new(device, &frames.pool)?;
        // SAFETY: no frame has been recorded yet.
        unsafe { bindings.write_environment(&environment) };
        Ok(Self {
            shadow_maps,
            environment,
            frames,
            particles: None,
            picker: None,
            textures,
            bindings,
            gbuffer_fb,
            direct_fbs: Default::default(),
            targets,
            output_extent: desc.extent,
            output_format: desc.output_format,
            output_copy_source: desc.output_copy_source,
            supersample: 1,
            meshes: MeshCache::default(),
            pipelines: Pipelines::new(device, cache)?,
            timestamps: TimestampPool::new(device, FRAMES_IN_FLIGHT as u32, Stamp::ALL.len() as u32)?,
            passes,
            waited: None,
            in_flight: Default::default(),
            frames_begun: 0,
            background,
            device: device.clone(),
        })
    }

    /// The output's size (the G-buffer's may be larger: supersampling).
    pub fn extent(&self) -> vk::Extent2D {
        self.output_extent
    }

    /// Whether the queue can time frames (`begin_frame` returns GPU times).
    pub fn has_timestamps(&self) -> bool {
        self.timestamps.is_some()
    }

    /// Waits for the next frame slot's fence and begins its command buffer.
    /// Returns the GPU times of the frame this slot ran last.
    fn begin_frame(&mut self) -> GpuResult<Option<GpuTimes>> {
        let slot = self.frames.begin()?;
        self.waited = Some(slot);
        self.slot_times(slot)
    }

    /// The node buffer of the slot [`begin_frame`](Self::begin_frame) began, with room for
    /// at least `count` blocks, for the frame's build to write into
    /// (`frame_data::build_into`: no copy at upload); `None` outside a begun frame or where
    /// the mapping does not fit the blocks' alignment (the build then keeps its own).
    fn node_blocks(&mut self, count: usize) -> GpuResult<Option<(usize, &mut [NodeUniform])>> {
        let slot = self.frames.current;
        if self.waited != Some(slot) {
            return Ok(None);
        }
        // SAFETY: begin_frame waited for this slot's fence, and nothing was submitted in it
        // since (`render` clears `waited` when it submits).
        Ok(unsafe { self.bindings.node_blocks(slot, count)? }.map(|blocks| (slot, blocks)))
    }

    /// The GPU times slot `slot` measured last; call after its fence (e.g. after
    /// [`wait_idle`](Self::wait_idle)). `None` without timestamps or before its first frame.
    pub fn slot_times(&self, slot: usize) -> GpuResult<Option<GpuTimes>> {
        match (&self.timestamps, self.frames.frames[slot].submitted) {
            (Some(ts), true) => Ok(Some(GpuTimes::from_stamps(&ts.read_ms(slot)?))),
            _ => Ok(None),
        }
    }

    /// Uploads what `data` needs (meshes from `meshes`, pipelines, uniforms), records the
    /// frame into the command buffer begun by [`begin_frame`](Self::begin_frame) and submits it.
    fn render(&mut self, data: &FrameData, meshes: &[MeshData], mut output: FrameOutput<'_>) -> GpuResult<FrameReport> {
        let (started, started_cpu) = (Instant::now(), crate::stats::thread_cpu_ms());
        self.fit_shadow_maps(data)?;
        self.fit_environment(data)?;
        let shadow_contents = data.shadows.layer_contents();
        let kept_shadows = self.shadow_maps.kept(&shadow_contents);
        let extras = Extras {
            overlay: output.overlay.is_some(),
            readback: output.readback.is_some(),
            pick: output.pick,
            kept_shadows,
        };
        let plan = FramePlan::build(data, self.capabilities(), extras);
        self.prepare_resources(data, &plan, meshes)?;
        let slot = self.frames.current;
        let cpu_pipelines_ms = self.ensure_pipelines(&plan, data)?;
        if let Some(frame) = &data.particles {
            if let Some(system) = self.particles.as_mut() {
                // SAFETY: begin_frame waited for this slot's fence.
                unsafe { system.prepare(slot, frame, self.pipelines.cache.raw, self.targets.extent)? };
            }
        }
        // SAFETY: begin_frame waited for this slot's fence.
        unsafe { self.bindings.upload(slot, data)? };
        let output_view = output.framebuffer.views.first().copied().unwrap_or_default();
        self.ensure_direct_framebuffer(data, output_view)?;
        if output.pick.is_some() {
            let picker = match &mut self.picker {
                Some(picker) => picker,
                None => self.picker.insert(Picker::new(&self.device)?),
            };
            picker.ensure(data, self.bindings.layouts.geometry.raw, self.pipelines.cache.raw)?;
        }
        let gbuffer_fb =
            targets::gbuffer_framebuffer_for(&self.direct_fbs, self.gbuffer_fb.as_ref(), data, output_view)?;
        let background = match &mut self.background {
            Some(background) => {
                // SAFETY: as above.
                unsafe { background.prepare(slot, &data.frame, output.framebuffer.extent, data.supersample)? };
                Some((&*background, output.image))
            }
            None => None,
        };
        let recording = Recording {
            device: &self.device,
            cmd: self.frames.current().cmd,
            slot,
            data,
            bindings: &self.bindings,
            pipelines: &self.pipelines,
            meshes: &self.meshes,
            timestamps: self.timestamps.as_ref(),
            passes: &self.passes,
            gbuffer_fb,
            output: output.framebuffer,
            background,
            textures: self.textures.set(),
            output_image: output.image,
            edge_source: self.targets.edge_source.as_ref(),
            shadow_maps: &self.shadow_maps,
        };
        let effects = Effects {
            particles: if data.particles.is_some() { self.particles.as_mut() } else { None },
            overlay: output.overlay.take(),
            readback: output.readback.as_ref(),
            picker: self.picker.as_mut(),
        };
        // SAFETY: the slot's command buffer is recording (begin_frame); the pipelines and
        // meshes were made above and its uniforms hold `data`.
        unsafe { recording.record(&plan, effects)? };
        let cpu_record_ms = started.elapsed().as_secs_f64() * 1e3;
        let cpu_record_thread_ms = crate::stats::thread_cpu_ms() - started_cpu;
        self.waited = None;
        self.frames.submit(output.wait.as_slice(), output.signal.as_slice())?;
        self.shadow_maps.note_drawn(&shadow_contents, kept_shadows);
        let shadow_layers = data.shadows.layers.len() as u32;
        let shadow_layers_kept = kept_shadows.count_ones().min(shadow_layers);
        let calls = data.batches.len();
        let draw_calls = calls * data.views.len();
        Ok(FrameReport {
            cpu_build_ms: 0.0,
            cpu_record_ms,
            cpu_build_thread_ms: 0.0,
            cpu_record_thread_ms,
            cpu_pipelines_ms,
            draws: data.draws.len(),
            draw_calls,
            culled: data.culled,
            shadow_layers_drawn: shadow_layers - shadow_layers_kept,
            shadow_layers_kept,
            gpu: None,
            frame: 0,
        })
    }

    /// What this renderer's device and output can do, for the frame plan.
    fn capabilities(&self) -> Capabilities {
        Capabilities {
            copied_background: self.passes.copied_background,
            splat: super::particles::can_splat(&self.device),
            copy_output: self.output_copy_source,
        }
    }

    /// Creates the pipelines `plan` binds and does not have yet; returns the milliseconds it
    /// took. The particles' compute pipelines are made on a thread beside the graphics
    /// pipelines' (which `ensure_all` spreads over the cores).
    fn ensure_pipelines(&mut self, plan: &FramePlan, data: &FrameData) -> GpuResult<f64> {
        let layouts = self.bindings.layouts.pipeline_layouts();
        let cache = self.pipelines.cache.raw;
        let started = Instant::now();
        let (pipelines, passes) = (&mut self.pipelines, &self.passes);
        let compute = self.particles.as_mut().zip(data.particles.as_ref()).filter(|(s, f)| !s.has_pipelines(f));
        std::thread::scope(|scope| {
            let compute = compute.map(|(system, frame)| scope.spawn(move || system.ensure_pipelines(frame, cache)));
            let graphics = pipelines.ensure_all(plan.keys(), &layouts, passes);
            let compute = compute.map(|h| {
                h.join().unwrap_or_else(|_| Err(crate::gpu::GpuError::Setup("compute pipeline thread panicked".into())))
            });
            graphics.and(compute.unwrap_or(Ok(())))
        })?;
        Ok(started.elapsed().as_secs_f64() * 1e3)
    }

    /// The particle slots as the GPU left them (waits for every frame in flight); empty
    /// before the first frame with particles.
    pub fn read_particles(&mut self) -> GpuResult<Vec<ParticleSlot>> {
        self.frames.wait_all()?;
        match &self.particles {
            Some(system) => system.read_slots(&self.frames.pool),
            None => Ok(Vec::new()),
        }
    }

    /// Steps the particle slots hold the result of (0 without particles).
    pub fn particle_steps(&self) -> u64 {
        self.particles.as_ref().map_or(0, |p| p.steps_done)
    }

    /// The node under the pixel of the last frame that asked for a pick (`None`: background, a
    /// particle, or no pick yet). Waits for every frame in flight.
    pub fn picked(&mut self) -> GpuResult<Option<crate::scene::graph::NodeId>> {
        self.frames.wait_all()?;
        match &self.picker {
            Some(picker) => picker.result(),
            None => Ok(None),
        }
    }

    /// Meshes resident on the GPU (generated shapes and the loaded meshes frames drew lately).
    pub fn resident_meshes(&self) -> usize {
        self.meshes.len()
    }

    /// Waits for the GPU to finish every frame in flight.
    pub fn wait_idle(&mut self) -> GpuResult<()> {
        self.frames.wait_all()
    }
}

/// The geometry pipelines' fragment stage samples `MAX_TEXTURES` image textures beside the
/// globals set's two maps (shadow, environment), each a combined image sampler: a device that
/// allows fewer samplers or sampled images per stage is refused by name, with what it allows.
fn check_texture_limits(device: &Device) -> GpuResult<()> {
    let l = &device.properties.limits;
    let needed = crate::shader_interface::MAX_TEXTURES as u32 + 2;
    let allowed = l.max_per_stage_descriptor_samplers.min(l.max_per_stage_descriptor_sampled_images);
    if allowed < needed {
        return Err(crate::gpu::GpuError::Setup(format!(
            "{} allows {allowed} sampled images per shader stage; illum's texture set needs {needed}",
            device.name
        )));
    }
    Ok(())
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing may be freed while a frame still runs.
        let _ = self.frames.wait_all();
    }
}
