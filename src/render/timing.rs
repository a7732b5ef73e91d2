//! What a frame cost on the GPU, from the frame plan's named timestamps (`plan::Stamp`).

use super::plan::Stamp;

/// GPU durations of one frame, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuTimes {
    /// The shadow map layers' depth passes (0 when every layer was kept).
    pub shadows_ms: f64,
    /// The particle simulation's compute dispatches (0 without particles).
    pub simulation_ms: f64,
    /// Drawing the particles: the splat (a compute pass before the G-buffer pass) and the
    /// impostor and resolve draws within subpass 0.
    pub particles_ms: f64,
    /// The splat alone.
    pub splat_ms: f64,
    /// Subpass 0 (geometry into the G-buffer, with its clears). A timestamp inside a render
    /// pass: exact on an immediate renderer such as lavapipe, approximate on a tiler.
    pub geometry_ms: f64,
    /// Subpass 1 (shading).
    pub shading_ms: f64,
    /// The whole G-buffer pass (geometry, particle draws included, + shading).
    pub gbuffer_ms: f64,
    pub post_ms: f64,
    pub total_ms: f64,
}

impl GpuTimes {
    /// From the frame's stamps, in milliseconds, indexed by `Stamp`.
    pub fn from_stamps(ms: &[f64]) -> Self {
        let at = |s: Stamp| ms.get(s as usize).copied().unwrap_or(0.0);
        let span = |a: Stamp, b: Stamp| (at(b) - at(a)).max(0.0);
        use Stamp as S;
        GpuTimes {
            shadows_ms: span(S::Begin, S::ShadowsDone),
            simulation_ms: span(S::ShadowsDone, S::Simulated),
            particles_ms: span(S::Simulated, S::Splatted) + span(S::NodesDrawn, S::GeometryDone),
            splat_ms: span(S::Simulated, S::Splatted),
            geometry_ms: span(S::Splatted, S::GeometryDone),
            shading_ms: span(S::GeometryDone, S::GBufferDone),
            gbuffer_ms: span(S::Splatted, S::GBufferDone),
            post_ms: span(S::GBufferDone, S::PostDone),
            total_ms: span(S::Begin, S::PostDone),
        }
    }
}
