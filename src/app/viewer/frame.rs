//! One frame of the viewer: what the panel, keys and clock changed, the renderer's frame into
//! the next swapchain image, the present, a pick's answer, a screenshot, the title.

use super::Viewer;
use crate::render::FrameOutput;
use anyhow::Result;
use ash::vk;
use std::time::Instant;

impl Viewer {
    /// Draws one frame into the window: the panel's edits, the camera and particle clock,
    /// then the renderer's frame into the next swapchain image, presented.
    pub(super) fn redraw(&mut self) -> Result<()> {
        let ws = &self.window_size;
        if ws.minimized || ws.size.width == 0 || ws.size.height == 0 {
            return Ok(());
        }
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        if self.window_size.recreate {
            let extent = vk::Extent2D { width: self.window_size.size.width, height: self.window_size.size.height };
            gpu.presenter.recreate(extent, &mut gpu.renderer)?;
            self.window_size.recreate = false;
        }
        // The panel's UI first: its edits apply to this frame.
        self.run_panel()?;
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        let now = Instant::now();
        let elapsed = self.stats.since_last(now);
        self.controls.tick(elapsed);
        let time_step = self.scene.simulation.time_step;
        let running = self.base.particle_time.is_some() && !self.scene.emitters.is_empty();
        let slot = gpu.renderer.frames.current;
        // Paused: advance() adds nothing.
        let steps = if running { self.controls.particles.advance(elapsed, time_step) } else { 0 };
        self.scene.camera = self.controls.rig.camera();
        let mut settings = self.controls.settings(&self.base, time_step);
        // The views beside the panel, never under it.
        settings.panel_width = self.overlay.as_ref().map_or(0, crate::app::overlay::Overlay::covered_left);
        // Side by side: the views' labels, which the overlay draws (made for them, hidden,
        // where F1 never was); a change shows from the next frame on.
        let labels = crate::app::view_labels::of(&self.scene, &settings, gpu.presenter.extent());
        if let (false, Some(window)) = (labels.is_empty(), self.window.as_ref()) {
            crate::app::overlay::ensure(&mut self.overlay, gpu, window);
        }
        if let Some(o) = self.overlay.as_mut().filter(|o| o.labels != labels) {
            o.labels = labels;
            self.dirty = true;
        }
        let shot = std::mem::take(&mut self.screenshot_requested);
        if shot && !gpu.presenter.can_screenshot() {
            eprintln!("illum: this swapchain's images cannot be copied (no TRANSFER_SRC usage): no screenshot");
        }
        let shot = shot && gpu.presenter.can_screenshot();
        if shot {
            gpu.presenter.prepare_screenshot()?;
        }
        let presenter = &gpu.presenter;
        let overlay = &mut self.overlay;
        // The image acquired for the frame (set when the renderer asks for its output).
        let acquired: std::cell::Cell<Option<(u32, bool)>> = Default::default();
        let mut draw_panel = |cmd| match overlay.as_mut() {
            // SAFETY: called by the renderer while recording, after the post pass.
            Some(o) => unsafe { o.record(cmd, acquired.get().map_or(0, |a| a.0)) },
            None => Ok(()),
        };
        let panel: &mut dyn FnMut(vk::CommandBuffer) -> crate::gpu::GpuResult<()> = &mut draw_panel;
        let pick = self.selection.pending.take();
        // The image is first written by the copy of the background (transfer) or the colour
        // attachment writes: the acquire's wait holds both.
        let stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | vk::PipelineStageFlags::TRANSFER;
        let acquired_at = &acquired;
        let step = gpu.renderer.frame(&mut self.scene, &settings, move |slot| -> Result<Option<FrameOutput<'_>>> {
            let Some((index, suboptimal)) = presenter.acquire(slot)? else { return Ok(None) };
            acquired_at.set(Some((index, suboptimal)));
            Ok(Some(FrameOutput {
                framebuffer: presenter.framebuffer(index),
                image: presenter.image(index),
                readback: if shot { presenter.screenshot_copy(index) } else { None },
                wait: Some((presenter.image_available(slot), stages)),
                signal: Some(presenter.render_finished(index)),
                overlay: Some(panel),
                pick,
            }))
        })?;
        // Past the first frame, a frame that compiled pipelines stalled the user.
        if step.pipelines_ms > ON_DEMAND_MS && self.stats.frames > 0 {
            println!("this frame waited {:.0} ms for pipelines compiled on demand", step.pipelines_ms);
        }
        let times = step.finished.and_then(|r| r.gpu);
        if let Some(r) = step.finished {
            self.stats.shadow_layers = Some((r.shadow_layers_drawn, r.shadow_layers_kept));
        }
        // The slot's last frame: what its steps cost (the clock's budget).
        if let Some(t) = times {
            self.controls.particles.measured(t.simulation_ms, self.steps_in_slot[slot]);
        }
        let Some((index, suboptimal)) = acquired.get() else {
            self.window_size.recreate = true;
            return Ok(());
        };
        self.steps_in_slot[slot] = steps;
        self.window_size.recreate |= suboptimal;
        self.window_size.recreate |= gpu.presenter.present(index)?;
        if pick.is_some() {
            // A click is rare: waiting for this frame to read its answer costs one frame.
            let node = gpu.renderer.picked()?;
            if let Some(material) = self.selection.picked(&self.scene, node) {
                self.panel_material = material;
            }
        }
        if shot {
            gpu.renderer.wait_idle()?;
            println!("saved {}", gpu.presenter.save_screenshot(&self.screenshots)?.display());
        }
        self.stats.frame(now, times);
        // A pick's answer came after this frame's panel: one more frame shows it there.
        self.dirty = pick.is_some();
        self.update_title(time_step);
        Ok(())
    }

    /// The window title: frame time, method, particles and a failed reload, twice a second.
    fn update_title(&mut self, time_step: f64) {
        if self.title_at.elapsed().as_secs_f64() > 0.5 {
            if let Some(w) = &self.window {
                let title = self.controls.title(self.stats.title_ms(), self.stats.last_gpu_ms());
                let particles =
                    self.base.particle_time.map(|_| self.controls.particles.title(&self.scene.emitters, time_step));
                let reload = self.reloader.as_ref().and_then(|r| r.error.as_ref());
                let reload = reload.map(|e| format!(" | reload failed: {}", crate::files::quote(e)));
                w.set_title(&(title + &particles.unwrap_or_default() + &reload.unwrap_or_default()));
            }
            self.title_at = Instant::now();
        }
    }

    /// Between frames: makes the next `batch` of the pipelines the views a key reaches from
    /// this one would bind (every AA method among them), so the first switch does not stall
    /// on compiling them; says how many it made once done. Returns whether some remain.
    pub(super) fn warm_step(&mut self, batch: usize) -> bool {
        let Some(gpu) = self.gpu.as_mut() else { return false };
        let view = self.controls.view;
        let warm = &mut self.warm;
        if warm.view != Some(view) {
            let time_step = self.scene.simulation.time_step;
            let reachable = self.controls.reachable();
            let settings: Vec<_> =
                reachable.into_iter().map(|v| self.controls.settings_of(v, &self.base, time_step)).collect();
            *warm = Warm {
                view: Some(view),
                queue: gpu.renderer.missing_pipelines(&self.scene, &settings),
                ..Warm::default()
            };
        }
        if warm.queue.is_empty() {
            return false;
        }
        let started = Instant::now();
        let batch: Vec<_> = warm.queue.drain(..warm.queue.len().min(batch)).collect();
        if let Err(e) = gpu.renderer.create_pipelines(&batch) {
            eprintln!("illum: could not make pipelines ahead of need: {e}");
            warm.queue.clear();
            return false;
        }
        warm.made += batch.len();
        warm.ms += started.elapsed().as_secs_f64() * 1e3;
        if warm.queue.is_empty() {
            println!(
                "made {} pipelines ahead for the views a key reaches ({:.0} ms between frames)",
                warm.made, warm.ms
            );
        }
        !warm.queue.is_empty()
    }
}

/// Pipeline creation a frame may take unremarked (ms).
const ON_DEMAND_MS: f64 = 20.0;

/// Pipelines made per idle pass of the event loop: as many as the cores make at once.
pub(super) const WARM_BATCH: usize = 2;

/// The pipelines the idle viewer makes ahead of need, for the views a key reaches from `view`.
#[derive(Default)]
pub struct Warm {
    view: Option<crate::app::state::ViewState>,
    queue: Vec<crate::render::passes::PipelineKey>,
    made: usize,
    ms: f64,
}
