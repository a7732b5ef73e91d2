//! Pipeline barriers, said as what they order: a [`Use`] (stages and their memory accesses)
//! before, a use after, and for images the layout change between.

use ash::vk;

/// Pipeline stages and the memory accesses they make.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Use {
    pub stages: vk::PipelineStageFlags,
    pub access: vk::AccessFlags,
}

impl Use {
    pub const fn new(stages: vk::PipelineStageFlags, access: vk::AccessFlags) -> Self {
        Use { stages, access }
    }

    /// The host reading mapped memory after the submission's fence.
    pub const HOST_READ: Use = Use::new(vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ);
    pub const TRANSFER_WRITE: Use = Use::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE);
    pub const TRANSFER_READ: Use = Use::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_READ);
    pub const COMPUTE_WRITE: Use = Use::new(vk::PipelineStageFlags::COMPUTE_SHADER, vk::AccessFlags::SHADER_WRITE);
}

/// Orders `before`'s memory accesses before `after`'s (a global memory barrier).
///
/// # Safety
/// `cmd` must be recording outside a render pass.
pub unsafe fn memory(d: &ash::Device, cmd: vk::CommandBuffer, before: Use, after: Use) {
    let b = vk::MemoryBarrier::default().src_access_mask(before.access).dst_access_mask(after.access);
    // SAFETY: guaranteed by the caller.
    unsafe { d.cmd_pipeline_barrier(cmd, before.stages, after.stages, vk::DependencyFlags::empty(), &[b], &[], &[]) };
}

/// A layout change of part of an image.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub image: vk::Image,
    pub range: vk::ImageSubresourceRange,
    pub old: vk::ImageLayout,
    pub new: vk::ImageLayout,
}

/// Orders `before` before the layout change, and the change before `after`.
///
/// # Safety
/// `cmd` must be recording outside a render pass; the image is in `layout.old` when the
/// barrier runs.
pub unsafe fn image(d: &ash::Device, cmd: vk::CommandBuffer, before: Use, after: Use, layout: Layout) {
    // SAFETY: guaranteed by the caller.
    unsafe { images(d, cmd, before.stages, after.stages, &[(layout, before.access, after.access)]) };
}

/// Several layout changes between the same stages, each with its own accesses (before, after).
///
/// # Safety
/// As [`image`], for every change.
pub unsafe fn images(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    before: vk::PipelineStageFlags,
    after: vk::PipelineStageFlags,
    changes: &[(Layout, vk::AccessFlags, vk::AccessFlags)],
) {
    let barriers: Vec<_> = changes
        .iter()
        .map(|(l, src, dst)| {
            vk::ImageMemoryBarrier::default()
                .old_layout(l.old)
                .new_layout(l.new)
                .src_access_mask(*src)
                .dst_access_mask(*dst)
                .image(l.image)
                .subresource_range(l.range)
        })
        .collect();
    // SAFETY: guaranteed by the caller.
    unsafe { d.cmd_pipeline_barrier(cmd, before, after, vk::DependencyFlags::empty(), &[], &[], &barriers) };
}
