//! Frames in flight: one command pool, command buffer and fence per frame slot.
//!
//! Resource lifetime follows from the slots: every resource a frame writes (its uniform
//! buffers, descriptor sets) belongs to one slot and is replaced only after that slot's fence
//! has signalled in [`Frames::begin`]; what every slot shares (targets, framebuffers) is
//! replaced only after [`Frames::wait_all`]. So nothing needs a deferred-deletion queue.

use super::command::CommandPool;
use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub const FRAMES_IN_FLIGHT: usize = 2;

pub struct Frame {
    /// This frame's own pool, reset whole once its fence has signalled.
    pool: CommandPool,
    pub cmd: vk::CommandBuffer,
    /// Signalled when this frame's submission finished on the GPU.
    pub fence: vk::Fence,
    /// Whether this frame was ever submitted (its timestamps are readable).
    pub submitted: bool,
}

pub struct Frames {
    pub frames: Vec<Frame>,
    pub current: usize,
    /// For one-shot work outside frames (mesh uploads).
    pub pool: CommandPool,
    device: Arc<Device>,
}

impl Frames {
    pub fn new(device: &Arc<Device>) -> GpuResult<Self> {
        let pool = CommandPool::new(device, "upload command pool")?;
        let mut frames = Vec::new();
        for i in 0..FRAMES_IN_FLIGHT {
            let frame_pool = CommandPool::new(device, &format!("frame {i} command pool"))?;
            let cmd = frame_pool.allocate(1)?[0];
            // Created signalled so the first wait of each frame returns at once.
            let info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            // SAFETY: valid create info; destroyed in Drop after waiting.
            let fence = unsafe { device.raw.create_fence(&info, None) }.ctx("vkCreateFence")?;
            device.set_name(fence, &format!("frame {i} fence"));
            device.set_name(cmd, &format!("frame {i} commands"));
            frames.push(Frame { pool: frame_pool, cmd, fence, submitted: false });
        }
        Ok(Self { frames, current: 0, pool, device: device.clone() })
    }

    /// Waits for the current slot's previous submission and begins its command buffer.
    /// Returns the slot index; from here on the slot's own resources may be rewritten.
    pub fn begin(&mut self) -> GpuResult<usize> {
        let device = &self.device;
        let frame = &mut self.frames[self.current];
        // SAFETY: the fence and buffer belong to this device; after the wait the GPU no
        // longer uses this slot's command buffer, so its pool may be reset.
        unsafe {
            device.raw.wait_for_fences(&[frame.fence], true, u64::MAX).ctx("vkWaitForFences")?;
            frame.pool.reset()?;
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device.raw.begin_command_buffer(frame.cmd, &begin).ctx("vkBeginCommandBuffer")?;
        }
        Ok(self.current)
    }

    pub fn current(&self) -> &Frame {
        &self.frames[self.current]
    }

    /// Ends and submits the current frame's commands, then advances to the next frame.
    pub fn submit(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
    ) -> GpuResult<()> {
        let device = &self.device;
        let frame = &mut self.frames[self.current];
        let cmds = [frame.cmd];
        let wait_sems: Vec<vk::Semaphore> = wait.iter().map(|w| w.0).collect();
        let wait_stages: Vec<vk::PipelineStageFlags> = wait.iter().map(|w| w.1).collect();
        // Empty slices are left unset: best practices flags a pointer with a zero count.
        let mut info = vk::SubmitInfo::default().command_buffers(&cmds);
        if !wait.is_empty() {
            info = info.wait_semaphores(&wait_sems).wait_dst_stage_mask(&wait_stages);
        }
        if !signal.is_empty() {
            info = info.signal_semaphores(signal);
        }
        let submit = [info];
        // SAFETY: the buffer is in the recording state; the fence is unsignalled only right
        // before the submit that will signal it.
        unsafe {
            device.raw.end_command_buffer(frame.cmd).ctx("vkEndCommandBuffer")?;
            device.raw.reset_fences(&[frame.fence]).ctx("vkResetFences")?;
            device.raw.queue_submit(device.queue, &submit, frame.fence).ctx("vkQueueSubmit")?;
        }
        frame.submitted = true;
        self.current = (self.current + 1) % self.frames.len();
        Ok(())
    }

    /// Ends the current command buffer without submitting (e.g. a skipped frame).
    pub fn abandon(&mut self) -> GpuResult<()> {
        let frame = &self.frames[self.current];
        // SAFETY: the buffer is recording; it is reset at the next begin.
        unsafe { self.device.raw.end_command_buffer(frame.cmd) }.ctx("vkEndCommandBuffer")
    }

    /// Waits for every frame in flight (before resizing shared targets or shutting down).
    pub fn wait_all(&mut self) -> GpuResult<()> {
        let fences: Vec<vk::Fence> = self.frames.iter().map(|f| f.fence).collect();
        // SAFETY: fences of this device.
        unsafe { self.device.raw.wait_for_fences(&fences, true, u64::MAX) }.ctx("vkWaitForFences")
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        // SAFETY: after waiting on every fence nothing of ours is in use by the GPU.
        unsafe {
            let fences: Vec<vk::Fence> = self.frames.iter().map(|f| f.fence).collect();
            let _ = self.device.raw.wait_for_fences(&fences, true, u64::MAX);
            for frame in &self.frames {
                self.device.raw.destroy_fence(frame.fence, None);
            }
        }
    }
}
