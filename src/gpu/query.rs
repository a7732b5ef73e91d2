//! GPU timestamps: a few per frame in flight, read back after that frame's fence.

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

/// Timestamps per frame: 0 begin, 4 after the particle simulation, 6 after the particle
/// splat, 5 after the nodes' draws (before the particles'), 1 after the geometry subpass, 2
/// after the G-buffer pass, 3 after the post-process pass.
pub const STAMPS: u32 = 7;

pub struct TimestampPool {
    pub raw: vk::QueryPool,
    period_ns: f64,
    frames: u32,
    device: Arc<Device>,
}

/// GPU durations of one frame, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuTimes {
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

impl TimestampPool {
    /// `None` when the queue has no timestamps.
    pub fn new(device: &Arc<Device>, frames: u32) -> GpuResult<Option<Self>> {
        let Some(period_ns) = device.timestamp_period else { return Ok(None) };
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(STAMPS * frames);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_query_pool(&info, None) }.ctx("vkCreateQueryPool")?;
        device.set_name(raw, "frame timestamps");
        Ok(Some(Self { raw, period_ns, frames, device: device.clone() }))
    }

    /// Resets this frame's queries; record before the first `stamp`.
    ///
    /// # Safety
    /// `cmd` must be recording, outside a render pass, and no pending submission may still
    /// write this frame's queries (its fence has signalled).
    pub unsafe fn reset(&self, cmd: vk::CommandBuffer, frame: usize) {
        // SAFETY: guaranteed by the caller; the range is this frame's own.
        unsafe { self.device.raw.cmd_reset_query_pool(cmd, self.raw, frame as u32 * STAMPS, STAMPS) };
    }

    /// Writes timestamp `index` (< STAMPS) of `frame` when `stage` completes.
    ///
    /// # Safety
    /// `cmd` must be recording and have reset this frame's queries with [`reset`](Self::reset)
    /// before, and write each stamp once.
    pub unsafe fn stamp(&self, cmd: vk::CommandBuffer, frame: usize, index: u32, stage: vk::PipelineStageFlags) {
        debug_assert!(index < STAMPS);
        // SAFETY: guaranteed by the caller.
        unsafe { self.device.raw.cmd_write_timestamp(cmd, stage, self.raw, frame as u32 * STAMPS + index) };
    }

    /// Reads the frame's results; call only after its fence signalled.
    pub fn read(&self, frame: usize) -> GpuResult<GpuTimes> {
        debug_assert!((frame as u32) < self.frames);
        let mut ticks = [0u64; STAMPS as usize];
        // SAFETY: the frame's fence signalled, so its queries are available.
        unsafe {
            self.device.raw.get_query_pool_results(
                self.raw,
                frame as u32 * STAMPS,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .ctx("vkGetQueryPoolResults")?;
        let ms = |a: u64, b: u64| b.saturating_sub(a) as f64 * self.period_ns / 1e6;
        Ok(GpuTimes {
            simulation_ms: ms(ticks[0], ticks[4]),
            particles_ms: ms(ticks[4], ticks[6]) + ms(ticks[5], ticks[1]),
            splat_ms: ms(ticks[4], ticks[6]),
            geometry_ms: ms(ticks[6], ticks[1]),
            shading_ms: ms(ticks[1], ticks[2]),
            gbuffer_ms: ms(ticks[6], ticks[2]),
            post_ms: ms(ticks[2], ticks[3]),
            total_ms: ms(ticks[0], ticks[3]),
        })
    }
}

impl Drop for TimestampPool {
    fn drop(&mut self) {
        // SAFETY: dropped after the frames that used it finished.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
