//! GPU timestamps: a fixed number per frame in flight, read back after that frame's fence.
//! What each one marks is the caller's (the renderer's `render::plan::Stamp`).

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct TimestampPool {
    pub raw: vk::QueryPool,
    period_ns: f64,
    frames: u32,
    /// Timestamps per frame.
    stamps: u32,
    device: Arc<Device>,
}

impl TimestampPool {
    /// `stamps` timestamps for each of `frames` frames; `None` when the queue has no timestamps.
    pub fn new(device: &Arc<Device>, frames: u32, stamps: u32) -> GpuResult<Option<Self>> {
        let Some(period_ns) = device.timestamp_period else { return Ok(None) };
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(stamps * frames);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_query_pool(&info, None) }.ctx("vkCreateQueryPool")?;
        device.set_name(raw, "frame timestamps");
        Ok(Some(Self { raw, period_ns, frames, stamps, device: device.clone() }))
    }

    /// Resets this frame's queries; record before the first `stamp`.
    ///
    /// # Safety
    /// `cmd` must be recording, outside a render pass, and no pending submission may still
    /// write this frame's queries (its fence has signalled).
    pub unsafe fn reset(&self, cmd: vk::CommandBuffer, frame: usize) {
        // SAFETY: guaranteed by the caller; the range is this frame's own.
        unsafe { self.device.raw.cmd_reset_query_pool(cmd, self.raw, frame as u32 * self.stamps, self.stamps) };
    }

    /// Writes timestamp `index` (< the pool's stamps per frame) of `frame` when `stage`
    /// completes.
    ///
    /// # Safety
    /// `cmd` must be recording and have reset this frame's queries with [`reset`](Self::reset)
    /// before, and write each stamp once.
    pub unsafe fn stamp(&self, cmd: vk::CommandBuffer, frame: usize, index: u32, stage: vk::PipelineStageFlags) {
        debug_assert!(index < self.stamps);
        // SAFETY: guaranteed by the caller.
        unsafe { self.device.raw.cmd_write_timestamp(cmd, stage, self.raw, frame as u32 * self.stamps + index) };
    }

    /// The frame's timestamps in milliseconds after its first; call only after its fence
    /// signalled, when every stamp was written.
    pub fn read_ms(&self, frame: usize) -> GpuResult<Vec<f64>> {
        debug_assert!((frame as u32) < self.frames);
        let mut ticks = vec![0u64; self.stamps as usize];
        // SAFETY: the frame's fence signalled, so its queries are available.
        unsafe {
            self.device.raw.get_query_pool_results(
                self.raw,
                frame as u32 * self.stamps,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .ctx("vkGetQueryPoolResults")?;
        let first = ticks[0];
        Ok(ticks.iter().map(|&t| t.saturating_sub(first) as f64 * self.period_ns / 1e6).collect())
    }
}

impl Drop for TimestampPool {
    fn drop(&mut self) {
        // SAFETY: dropped after the frames that used it finished.
        unsafe { self.device.raw.destroy_query_pool(self.raw, None) };
    }
}
