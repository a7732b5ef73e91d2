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
use super::pick::Picker;
use super::pipelines::{PipelineKey, Pipelines};
use super::record::{Readback, Recorder};
use super::renderpass::{Framebuffer, Passes, RenderPass};
use super::targets::Targets;
use super::textures::Textures;
use super::uniforms::NodeUniform;
use crate::gpu::frame::{Frames, FRAMES_IN_FLIGHT};
use crate::gpu::pipeline_cache::PipelineCache;
use crate::gpu::query::{GpuTimes, TimestampPool};
use crate::gpu::{Device, GpuResult, Image};
use crate::scene::mesh::MeshData;
use ash::vk;
use std::sync::Arc;
use std::time::Instant;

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
}

/// Where one frame goes: the post pass's framebuffer, an optional copy to the host, and the
/// semaphores its submission waits on and signals.
pub struct FrameOutput<'a> {
    pub framebuffer: &'a Framebuffer,
    pub readback: Option<Readback<'a>>,
    pub wait: &'a [(vk::Semaphore, vk::PipelineStageFlags)],
    pub signal: &'a [vk::Semaphore],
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
    /// This frame's GPU times: `None` from [`Renderer::render`]; the caller fills them in
    /// from [`Renderer::begin_frame`] of the same slot, after this frame's fence.
    pub gpu: Option<GpuTimes>,
}

pub struct Renderer {
    // Field order is drop order: everything below holds an Arc<Device>.
    pub frames: Frames,
    /// Made for the first frame with particles; remade when a frame needs more slots.
    particles: Option<ParticleSystem>,
    /// Made for the first pick (a click in the viewer).
    picker: Option<Picker>,
    textures: Textures,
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
    supersample: u32,
    meshes: MeshCache,
    pipelines: Pipelines,
    timestamps: Option<TimestampPool>,
    /// The G-buffer passes (plain, MSAA, each also writing the output directly) and post.
    passes: Passes,
    /// The frames' background, where it is copied in (`Passes::copied_background`).
    background: Option<BackgroundCopy>,
    /// The slot whose fence `begin_frame` waited for, until the frame recorded in it is
    /// submitted: its buffers may be written (`node_blocks`).
    waited: Option<usize>,
    pub device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> GpuResult<Self> {
        let copied_background = desc.output_copies && super::background::encodes(desc.output_format);
        let passes = Passes::new(device, desc.output_format, desc.present, copied_background)?;
        let background = copied_background.then(|| BackgroundCopy::new(device, desc.output_format));
        // No HDR target until a frame needs the post pass (the default frame does not).
        let targets = Targets::new(device, desc.extent, false, 1)?;
        let gbuffer_fb = None;
        let cache = match &desc.pipeline_cache {
            Some(path) => PipelineCache::persistent(device, path.clone())?,
            None => PipelineCache::new(device)?,
        };
        let frames = Frames::new(device)?;
        let bindings = Bindings::new(device, &targets)?;
        let textures = Textures::new(device, &bindings.layouts.textures, &frames.pool)?;
        Ok(Self {
            frames,
            particles: None,
            picker: None,
            textures,
            bindings,
            gbuffer_fb,
            direct_fbs: Default::default(),
            targets,
            output_extent: desc.extent,
            supersample: 1,
            meshes: MeshCache::default(),
            pipelines: Pipelines::new(device, cache)?,
            timestamps: TimestampPool::new(device, FRAMES_IN_FLIGHT as u32)?,
            passes,
            waited: None,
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

    /// Recreates the size-dependent targets for a new output size; waits for every frame in
    /// flight first.
    pub fn resize(&mut self, extent: vk::Extent2D) -> GpuResult<()> {
        // The output images may be new (a swapchain recreate calls this): the direct
        // framebuffers around the old ones go (every frame waited for by the caller).
        self.frames.wait_all()?;
        self.direct_fbs.clear();
        if extent.width == 0 || extent.height == 0 {
            return Ok(());
        }
        self.output_extent = extent;
        let hdr = self.targets.hdr.is_some();
        self.fit_targets(self.supersample, self.targets.samples, hdr)
    }

    /// Makes the G-buffer targets the output's size times `supersample`, with `samples` per
    /// pixel and an HDR target if `hdr` (kept once made: a view switching contours on and off
    /// does not reallocate).
    fn fit_targets(&mut self, supersample: u32, samples: u32, hdr: bool) -> GpuResult<()> {
        let o = self.output_extent;
        let extent = vk::Extent2D { width: o.width * supersample, height: o.height * supersample };
        self.supersample = supersample;
        let hdr = hdr || self.targets.hdr.is_some();
        if extent == self.targets.extent && hdr == self.targets.hdr.is_some() && samples == self.targets.samples {
            return Ok(());
        }
        self.frames.wait_all()?;
        self.gbuffer_fb = None;
        self.direct_fbs.clear();
        self.targets = Targets::new(&self.device, extent, hdr, samples)?;
        let pass = self.passes.gbuffer_for(false, samples > 1);
        if let Some(hdr) = &self.targets.hdr {
            self.gbuffer_fb = Some(gbuffer_framebuffer(&self.device, pass, &self.targets, hdr)?);
        }
        // SAFETY: every frame finished (waited above), so no pending frame uses the sets.
        unsafe { self.bindings.write_targets(&self.targets) };
        Ok(())
    }

    /// A framebuffer for the post-process pass around an output image view.
    pub fn output_framebuffer(&self, view: vk::ImageView, extent: vk::Extent2D, name: &str) -> GpuResult<Framebuffer> {
        Framebuffer::new(&self.device, &self.passes.post, &[view], extent, name)
    }

    /// Waits for the next frame slot's fence and begins its command buffer.
    /// Returns the GPU times of the frame this slot ran last.
    pub fn begin_frame(&mut self) -> GpuResult<Option<GpuTimes>> {
        let slot = self.frames.begin()?;
        self.waited = Some(slot);
        self.slot_times(slot)
    }

    /// The node buffer of the slot [`begin_frame`](Self::begin_frame) began, with room for
    /// at least `count` blocks, for the frame's build to write into
    /// (`frame_data::build_into`: no copy at upload); `None` outside a begun frame or where
    /// the mapping does not fit the blocks' alignment (the build then keeps its own).
    pub fn node_blocks(&mut self, count: usize) -> GpuResult<Option<(usize, &mut [NodeUniform])>> {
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
            (Some(ts), true) => Ok(Some(ts.read(slot)?)),
            _ => Ok(None),
        }
    }

    /// Uploads what `data` needs (meshes from `meshes`, pipelines, uniforms), records the
    /// frame into the command buffer begun by [`begin_frame`](Self::begin_frame) and submits it.
    pub fn render(
        &mut self,
        data: &FrameData,
        meshes: &[MeshData],
        mut output: FrameOutput<'_>,
    ) -> GpuResult<FrameReport> {
        let (started, started_cpu) = (Instant::now(), crate::stats::thread_cpu_ms());
        // Anti-aliasing switched (a G-buffer of another size), or the first frame that needs the
        // post pass (an HDR target): new targets, after the frames in flight.
        self.fit_targets(data.supersample, data.settings.aa.samples(), !data.direct)?;
        // Draws come sorted by mesh within a class: a lookup per run of one mesh, not per node.
        let mut last = None;
        for (_, batch) in &data.batches {
            let mesh = data.draws[batch.start].mesh;
            if last != Some(mesh) {
                self.meshes.ensure(&self.device, &self.frames.pool, mesh, meshes)?;
                last = Some(mesh);
            }
        }
        // New textures wait for the frames in flight (the set is shared by both slots).
        self.textures.ensure(&data.textures, &mut self.frames)?;
        let slot = self.frames.current;
        if let Some(frame) = &data.particles {
            if self.particles.as_ref().is_none_or(|p| p.slots < frame.slots()) {
                // The old system's buffers may be in use by frames in flight.
                self.frames.wait_all()?;
                self.particles = None;
                self.particles = Some(ParticleSystem::new(
                    &self.device,
                    &self.bindings.layouts,
                    &self.bindings.noise,
                    frame.slots(),
                )?);
            }
        }
        let layouts = self.bindings.layouts.pipeline_layouts();
        let drawn_background = !self.passes.copied_background;
        let keys = PipelineKey::for_frame(data, drawn_background);
        let cache = self.pipelines.cache.raw;
        let pipelines_started = Instant::now();
        let (pipelines, passes) = (&mut self.pipelines, &self.passes);
        // The particles' compute pipelines on a thread beside the graphics pipelines' (which
        // `ensure_all` spreads over the cores): on the first frame they were a serial ~40 ms
        // after them on lavapipe.
        let compute = self.particles.as_mut().zip(data.particles.as_ref()).filter(|(s, f)| !s.has_pipelines(f));
        std::thread::scope(|scope| {
            let compute = compute.map(|(system, frame)| scope.spawn(move || system.ensure_pipelines(frame, cache)));
            let graphics = pipelines.ensure_all(keys, &layouts, passes);
            let compute = compute.map(|h| {
                h.join().unwrap_or_else(|_| Err(crate::gpu::GpuError::Setup("compute pipeline thread panicked".into())))
            });
            graphics.and(compute.unwrap_or(Ok(())))
        })?;
        let cpu_pipelines_ms = pipelines_started.elapsed().as_secs_f64() * 1e3;
        if let Some(frame) = &data.particles {
            if let Some(system) = self.particles.as_mut() {
                // SAFETY: begin_frame waited for this slot's fence.
                unsafe { system.prepare(slot, frame, self.pipelines.cache.raw, self.targets.extent)? };
            }
        }
        // SAFETY: begin_frame waited for this slot's fence.
        unsafe { self.bindings.upload(slot, data)? };
        let background = match &mut self.background {
            Some(background) => {
                // SAFETY: as above.
                unsafe { background.prepare(slot, &data.frame, output.framebuffer.extent, data.supersample)? };
                Some((&*background, output.image))
            }
            None => None,
        };
        // No post pass: the G-buffer pass writes the output image, through a framebuffer of
        // the targets and that image (direct frames are never supersampled: that needs post).
        let output_view = output.framebuffer.views.first().copied().unwrap_or_default();
        let gbuffer_pass = self.passes.gbuffer_for(data.direct, self.targets.samples > 1);
        if data.direct && !self.direct_fbs.contains_key(&output_view) {
            let views = gbuffer_views(&self.targets, output_view);
            let t = &self.targets;
            let fb = Framebuffer::new(&self.device, gbuffer_pass, &views, t.extent, "direct G-buffer framebuffer")?;
            self.direct_fbs.insert(output_view, fb);
        }
        let gbuffer_fb = match data.direct {
            true => &self.direct_fbs[&output_view],
            false => self.gbuffer_fb.as_ref().ok_or_else(|| crate::gpu::GpuError::Setup("no HDR target".into()))?,
        };
        let recorder = Recorder {
            device: &self.device,
            cmd: self.frames.current().cmd,
            slot,
            bindings: &self.bindings,
            pipelines: &self.pipelines,
            meshes: &self.meshes,
            timestamps: self.timestamps.as_ref(),
            gbuffer_pass,
            gbuffer_fb,
            post_pass: &self.passes.post,
            background,
            textures: self.textures.set(),
        };
        // SAFETY: the slot's command buffer is recording (begin_frame); the pipelines and
        // meshes were made above and its uniforms hold `data`.
        let particles = if data.particles.is_some() { self.particles.as_mut() } else { None };
        let overlay = output.overlay.take();
        unsafe { recorder.record(data, output.framebuffer, output.readback.as_ref(), particles, overlay)? };
        if let Some(pixel) = output.pick {
            if self.picker.is_none() {
                self.picker = Some(Picker::new(&self.device)?);
            }
            if let Some(picker) = self.picker.as_mut() {
                picker.ensure(data, self.bindings.layouts.geometry.raw, self.pipelines.cache.raw)?;
                let cmd = self.frames.current().cmd;
                // SAFETY: recording outside a render pass in this slot, whose uniforms hold
                // `data`; an earlier pick was read by `picked`, which waited for its frame.
                unsafe { picker.record(cmd, slot, data, &self.bindings, &self.meshes, pixel)? };
            }
        }
        let cpu_record_ms = started.elapsed().as_secs_f64() * 1e3;
        let cpu_record_thread_ms = crate::stats::thread_cpu_ms() - started_cpu;
        self.waited = None;
        self.frames.submit(output.wait, output.signal)?;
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
            gpu: None,
        })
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

    /// Waits for the GPU to finish every frame in flight.
    pub fn wait_idle(&mut self) -> GpuResult<()> {
        self.frames.wait_all()
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing may be freed while a frame still runs.
        let _ = self.frames.wait_all();
    }
}

fn gbuffer_framebuffer(device: &Arc<Device>, pass: &RenderPass, t: &Targets, hdr: &Image) -> GpuResult<Framebuffer> {
    Framebuffer::new(device, pass, &gbuffer_views(t, hdr.view), t.extent, "G-buffer framebuffer")
}

/// The attachments of a G-buffer pass whose attachment 3 is `colour` (HDR or the output):
/// MSAA's (renderpass::gbuffer_ms) put the 4-sample surface at 1, the single one and the edge
/// mask last.
fn gbuffer_views(t: &Targets, colour: vk::ImageView) -> Vec<vk::ImageView> {
    match (&t.surface_ms, &t.mask) {
        (Some(ms), Some(mask)) => vec![t.albedo.view, ms.view, t.depth.view, colour, t.surface.view, mask.view],
        _ => vec![t.albedo.view, t.surface.view, t.depth.view, colour],
    }
}
