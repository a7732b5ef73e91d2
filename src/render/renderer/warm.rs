//! Pipelines made ahead of need: the viewer asks, while idle, for the pipelines of the frames
//! a key could switch to, so a switch (to MSAA, say) does not stall on their compilation.

use super::Renderer;
use crate::common::settings::RenderSettings;
use crate::gpu::GpuResult;
use crate::render::frame_data;
use crate::render::passes::PipelineKey;
use crate::render::plan::{Extras, FramePlan};
use crate::scene::Scene;

impl Renderer {
    /// The pipelines frames of `scene` under each of `settings` would bind that do not exist
    /// yet (a frame with the viewer's panel; no readback or pick, which bind none).
    pub fn missing_pipelines(&self, scene: &Scene, settings: &[RenderSettings]) -> Vec<PipelineKey> {
        let mut missing = Vec::new();
        for s in settings {
            let data = frame_data::build(scene, s, self.extent());
            let plan = FramePlan::build(&data, self.capabilities(), Extras { overlay: true, ..Extras::default() });
            for key in plan.keys() {
                if !self.pipelines.has(key) && !missing.contains(&key) {
                    missing.push(key);
                }
            }
        }
        missing
    }

    /// Creates `keys`' pipelines (on every core) that do not exist yet.
    pub fn create_pipelines(&mut self, keys: &[PipelineKey]) -> GpuResult<()> {
        let layouts = self.bindings.layouts.pipeline_layouts();
        self.pipelines.ensure_all(keys.iter().copied(), &layouts, &self.passes)
    }

    /// Graphics pipelines made so far.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }
}
