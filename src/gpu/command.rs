//! Command pools and one-shot submissions (uploads, readbacks).

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

/// A command pool, reset as a whole (best practice) rather than per buffer; destroyed with
/// its buffers in Drop.
pub struct CommandPool {
    pub raw: vk::CommandPool,
    device: Arc<Device>,
}

impl CommandPool {
    pub fn new(device: &Arc<Device>, name: &str) -> GpuResult<Self> {
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(device.queue_family);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_command_pool(&info, None) }.ctx("vkCreateCommandPool")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }

    pub fn allocate(&self, count: u32) -> GpuResult<Vec<vk::CommandBuffer>> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.raw)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(count);
        // SAFETY: the pool is live and used from this thread only.
        unsafe { self.device.raw.allocate_command_buffers(&info) }.ctx("vkAllocateCommandBuffers")
    }

    /// Resets every buffer of the pool.
    ///
    /// # Safety
    /// No command buffer of this pool may be pending: every submission from it has passed
    /// its fence.
    pub unsafe fn reset(&self) -> GpuResult<()> {
        // SAFETY: guaranteed by the caller.
        unsafe { self.device.raw.reset_command_pool(self.raw, vk::CommandPoolResetFlags::empty()) }
            .ctx("vkResetCommandPool")
    }

    /// Records `record` into a fresh command buffer, submits it and waits for it to finish.
    pub fn run_once(&self, record: impl FnOnce(vk::CommandBuffer)) -> GpuResult<()> {
        let device = &self.device;
        let cmd = self.allocate(1)?[0];
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let fence_info = vk::FenceCreateInfo::default();
        // SAFETY: `cmd` is a fresh primary buffer of this pool; the fence and the buffer are
        // released only after the fence says the GPU finished.
        unsafe {
            device.raw.begin_command_buffer(cmd, &begin).ctx("vkBeginCommandBuffer")?;
            record(cmd);
            device.raw.end_command_buffer(cmd).ctx("vkEndCommandBuffer")?;
            let fence = device.raw.create_fence(&fence_info, None).ctx("vkCreateFence")?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            let result = device
                .raw
                .queue_submit(device.queue, &submit, fence)
                .ctx("vkQueueSubmit")
                .and_then(|_| device.raw.wait_for_fences(&[fence], true, u64::MAX).ctx("vkWaitForFences"));
            device.raw.destroy_fence(fence, None);
            device.raw.free_command_buffers(self.raw, &cmds);
            result
        }
    }
}

impl Drop for CommandPool {
    fn drop(&mut self) {
        // SAFETY: owners drop the pool after the GPU finished every buffer from it.
        unsafe { self.device.raw.destroy_command_pool(self.raw, None) };
    }
}
