//! The renderer's size-dependent targets and the framebuffers around them, and what a frame
//! makes before it is recorded: meshes, textures, the particle system.

use super::{FrameData, Renderer};
use crate::gpu::render_pass::{Framebuffer, RenderPass};
use crate::gpu::{Device, GpuError, GpuResult, Image};
use crate::render::particles::ParticleSystem;
use crate::render::plan::FramePlan;
use crate::render::targets::Targets;
use crate::scene::mesh::MeshData;
use ash::vk;
use std::sync::Arc;

impl Renderer {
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
        let (hdr, edges) = (self.targets.hdr.is_some(), self.targets.edge_source.is_some());
        self.fit_targets(self.supersample, self.targets.samples, hdr, edges)
    }

    /// Makes the G-buffer targets the output's size times `supersample`, with `samples` per
    /// pixel, an HDR target if `hdr` and a copy of the output for mesh edges if `edges` (each
    /// kept once made: a view switching contours on and off does not reallocate).
    pub(super) fn fit_targets(&mut self, supersample: u32, samples: u32, hdr: bool, edges: bool) -> GpuResult<()> {
        let o = self.output_extent;
        let extent = vk::Extent2D { width: o.width * supersample, height: o.height * supersample };
        self.supersample = supersample;
        let hdr = hdr || self.targets.hdr.is_some();
        let edges = edges || self.targets.edge_source.is_some();
        let t = &self.targets;
        if extent == t.extent && hdr == t.hdr.is_some() && samples == t.samples && edges == t.edge_source.is_some() {
            return Ok(());
        }
        self.frames.wait_all()?;
        self.gbuffer_fb = None;
        self.direct_fbs.clear();
        let edge_format = edges.then_some(self.output_format);
        self.targets = Targets::new(&self.device, extent, hdr, samples, edge_format)?;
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

    /// Uploads the meshes and textures `data` draws and makes (or grows) the particle system,
    /// with targets fitting its anti-aliasing.
    pub(super) fn prepare_resources(
        &mut self,
        data: &FrameData,
        plan: &FramePlan,
        meshes: &[MeshData],
    ) -> GpuResult<()> {
        // Anti-aliasing switched (a G-buffer of another size), or the first frame that needs the
        // post pass (an HDR target) or a copy of the output: new targets, after the frames in
        // flight.
        let edges = plan.has(&crate::render::plan::Step::CopyOutput);
        self.fit_targets(data.supersample, data.settings.aa.samples(), !data.direct, edges)?;
        // The frame this is (`frame` numbers them from 1 after it renders).
        self.meshes.begin_frame(self.frames_begun + 1);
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
        Ok(())
    }

    /// Shadow maps with room for `data`'s layers at its size (new ones hold nothing yet: the
    /// plan then draws every layer).
    pub(super) fn fit_shadow_maps(&mut self, data: &FrameData) -> GpuResult<()> {
        let (size, layers) = (data.shadows.params.map_size, data.shadows.layers.len() as u32);
        if layers > 0 && !self.shadow_maps.fits(size, layers) {
            // Every slot's globals set samples the maps.
            self.frames.wait_all()?;
            let pass = &self.passes.shadow;
            self.shadow_maps =
                super::super::shadow_maps::ShadowMaps::new(&self.device, pass, &self.frames.pool, size, layers)?;
            // SAFETY: no frame is pending (waited above); the renderer keeps the maps.
            unsafe { self.bindings.write_shadow_maps(&self.shadow_maps) };
        }
        Ok(())
    }

    /// Environment maps holding the light `data`'s views are lit by (the maps are kept while
    /// the frames keep asking for the same one).
    pub(super) fn fit_environment(&mut self, data: &FrameData) -> GpuResult<()> {
        let light = data.settings.environment.for_models(&data.settings.viewport_models());
        if self.environment.holds(light.as_ref()) || light.is_none() {
            return Ok(());
        }
        let light = light.expect("checked");
        let maps = super::super::environment::EnvironmentMaps::of(&self.device, &self.frames.pool, &light)?;
        // Every slot's globals set samples the maps.
        self.frames.wait_all()?;
        self.environment = maps;
        // SAFETY: no frame is pending (waited above); the renderer keeps the maps.
        unsafe { self.bindings.write_environment(&self.environment) };
        Ok(())
    }

    /// A direct frame's G-buffer framebuffer around the output view, made on first use.
    pub(super) fn ensure_direct_framebuffer(&mut self, data: &FrameData, output_view: vk::ImageView) -> GpuResult<()> {
        if data.direct && !self.direct_fbs.contains_key(&output_view) {
            let pass = self.passes.gbuffer_for(true, self.targets.samples > 1);
            let views = gbuffer_views(&self.targets, output_view);
            let t = &self.targets;
            let fb = Framebuffer::new(&self.device, pass, &views, t.extent, "direct G-buffer framebuffer")?;
            self.direct_fbs.insert(output_view, fb);
        }
        Ok(())
    }
}

/// The framebuffer `data`'s G-buffer pass draws into: the direct one around the output view
/// (made by `ensure_direct_framebuffer`) or HDR's.
pub(super) fn gbuffer_framebuffer_for<'a>(
    direct: &'a std::collections::HashMap<vk::ImageView, Framebuffer>,
    hdr: Option<&'a Framebuffer>,
    data: &FrameData,
    output_view: vk::ImageView,
) -> GpuResult<&'a Framebuffer> {
    let missing = |what: &str| GpuError::Setup(format!("no {what} framebuffer"));
    match data.direct {
        true => direct.get(&output_view).ok_or_else(|| missing("direct")),
        false => hdr.ok_or_else(|| missing("HDR")),
    }
}

fn gbuffer_framebuffer(device: &Arc<Device>, pass: &RenderPass, t: &Targets, hdr: &Image) -> GpuResult<Framebuffer> {
    Framebuffer::new(device, pass, &gbuffer_views(t, hdr.view), t.extent, "G-buffer framebuffer")
}

/// The attachments of a G-buffer pass whose attachment 3 is `colour` (HDR or the output):
/// MSAA's (renderpass::gbuffer_ms) put the 4-sample surface at 1, the single one and the edge
/// mask after the colour; the material texel is last.
fn gbuffer_views(t: &Targets, colour: vk::ImageView) -> Vec<vk::ImageView> {
    let material = t.material.view;
    match (&t.surface_ms, &t.mask) {
        (Some(ms), Some(mask)) => {
            vec![t.albedo.view, ms.view, t.depth.view, colour, t.surface.view, mask.view, material]
        }
        _ => vec![t.albedo.view, t.surface.view, t.depth.view, colour, material],
    }
}
