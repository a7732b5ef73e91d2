//! Frames in flight: one command buffer, fence and deletion queue per frame.
//!
//! Destruction is deferred (Granite-style): a resource retired while frame N's commands may
//! still use it goes into frame N's deletion queue and is dropped the next time frame N's
//! fence has signalled, i.e. when the GPU has proved it is done with it.

use super::command::CommandPool;
use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::any::Any;
use std::sync::Arc;

pub const FRAMES_IN_FLIGHT: usize = 2;

/// Resources waiting for a fence; dropping them frees their Vulkan objects.
#[derive(Default)]
pub struct DeletionQueue {
    items: Vec<Box<dyn Any>>,
}

impl DeletionQueue {
    pub fn defer<T: 'static>(&mut self, item: T) {
        self.items.push(Box::new(item));
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Drops everything; call only after the owning frame's fence signalled.
    pub fn drain(&mut self) {
        self.items.clear();
    }
}

pub struct Frame {
    /// This frame's own pool, reset whole once its fence has signalled.
    pool: CommandPool,
    pub cmd: vk::CommandBuffer,
    /// Signalled when this frame's submission finished on the GPU.
    pub fence: vk::Fence,
    pub deletions: DeletionQueue,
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
            frames.push(Frame { pool: frame_pool, cmd, fence, deletions: DeletionQueue::default(), submitted: false });
        }
        Ok(Self { frames, current: 0, pool, device: device.clone() })
    }

    /// Waits for the current frame's previous submission, frees its deferred resources and
    /// begins its command buffer. Returns the frame index.
    pub fn begin(&mut self) -> GpuResult<usize> {
        let device = &self.device;
        let frame = &mut self.frames[self.current];
        // SAFETY: the fence and buffer belong to this device; after the wait the GPU no
        // longer uses the command buffer or anything in the deletion queue.
        unsafe {
            device.raw.wait_for_fences(&[frame.fence], true, u64::MAX).ctx("vkWaitForFences")?;
            frame.deletions.drain();
            frame.pool.reset()?;
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            device.raw.begin_command_buffer(frame.cmd, &begin).ctx("vkBeginCommandBuffer")?;
        }
        Ok(self.current)
    }

    pub fn current(&self) -> &Frame {
        &self.frames[self.current]
    }

    pub fn current_mut(&mut self) -> &mut Frame {
        &mut self.frames[self.current]
    }

    /// Ends and submits the current frame's commands, then advances to the next frame.
    pub fn submit(&mut self, wait: &[(vk::Semaphore, vk::PipelineStageFlags)], signal: &[vk::Semaphore]) -> GpuResult<()> {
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
        unsafe { self.device.raw.wait_for_fences(&fences, true, u64::MAX) }.ctx("vkWaitForFences")?;
        for frame in &mut self.frames {
            frame.deletions.drain();
        }
        Ok(())
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        // SAFETY: after waiting on every fence nothing of ours is in use by the GPU.
        unsafe {
            let fences: Vec<vk::Fence> = self.frames.iter().map(|f| f.fence).collect();
            let _ = self.device.raw.wait_for_fences(&fences, true, u64::MAX);
            for frame in &mut self.frames {
                frame.deletions.drain();
                self.device.raw.destroy_fence(frame.fence, None);
            }
        }
    }
}
