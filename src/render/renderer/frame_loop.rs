//! The frame loop the viewer and headless capture share: wait for the next frame slot, build
//! the scene's frame into it, render it into the caller's output; and the reports of the
//! frames that finished, complete with their GPU times.

use super::{FrameOutput, FrameReport, Renderer};
use crate::common::settings::RenderSettings;
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::GpuResult;
use crate::render::frame_data::{self, FrameData};
use crate::scene::graph::Scene;
use std::time::Instant;

/// What one turn of the loop gives back.
pub struct FrameStep {
    /// The report of the frame this slot held before this one, now finished: complete with
    /// its GPU times (`None` for a slot's first frame).
    pub finished: Option<FrameReport>,
    /// This frame's data; `None` when the caller had no output for it (the frame was skipped,
    /// e.g. an out-of-date swapchain).
    pub data: Option<FrameData>,
    /// Milliseconds this frame spent making pipelines it needed and did not have.
    pub pipelines_ms: f64,
}

impl Renderer {
    /// One frame of `scene` under `settings`: waits for the next slot's fence, asks `output`
    /// for the slot's target (it acquires a swapchain image, say; `None` skips the frame),
    /// builds the frame's data straight into the slot's node buffer, and records and submits
    /// it.
    pub fn frame<'o, E: From<crate::gpu::GpuError>>(
        &mut self,
        scene: &mut Scene,
        settings: &RenderSettings,
        output: impl FnOnce(usize) -> Result<Option<FrameOutput<'o>>, E>,
    ) -> Result<FrameStep, E> {
        let slot = self.frames.current;
        let gpu = self.begin_frame()?;
        let finished = self.in_flight[slot].take().map(|report| FrameReport { gpu, ..report });
        let Some(output) = output(slot)? else {
            self.frames.abandon()?;
            self.waited = None;
            return Ok(FrameStep { finished, data: None, pipelines_ms: 0.0 });
        };
        let (started, started_cpu) = (Instant::now(), crate::stats::thread_cpu_ms());
        scene.update_world();
        let extent = self.extent();
        let blocks = self.node_blocks(scene.nodes.len())?;
        let data = frame_data::build_into(scene, settings, extent, blocks);
        let cpu_build_ms = started.elapsed().as_secs_f64() * 1e3;
        let cpu_build_thread_ms = crate::stats::thread_cpu_ms() - started_cpu;
        let report = self.render(&data, &scene.meshes, output)?;
        self.frames_begun += 1;
        let frame = self.frames_begun;
        self.in_flight[slot] = Some(FrameReport { cpu_build_ms, cpu_build_thread_ms, frame, ..report });
        Ok(FrameStep { finished, data: Some(data), pipelines_ms: report.cpu_pipelines_ms })
    }

    /// Waits for every frame in flight and returns their reports, complete, oldest first.
    pub fn finish_frames(&mut self) -> GpuResult<Vec<FrameReport>> {
        self.wait_idle()?;
        let mut reports = Vec::new();
        for slot in 0..FRAMES_IN_FLIGHT {
            if let Some(report) = self.in_flight[slot].take() {
                reports.push(FrameReport { gpu: self.slot_times(slot)?, ..report });
            }
        }
        reports.sort_by_key(|r| r.frame);
        Ok(reports)
    }
}
