//! Descriptor set layouts and a pool, each owning its handle.

use super::device::Device;
use super::error::{GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct DescriptorSetLayout {
    pub raw: vk::DescriptorSetLayout,
    device: Arc<Device>,
}

impl DescriptorSetLayout {
    /// One binding per entry: (descriptor type, shader stages), numbered from 0.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        bindings: &[(vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> GpuResult<Self> {
        let counted: Vec<_> = bindings.iter().map(|&(ty, stages)| (ty, stages, 1)).collect();
        Self::with_counts(device, name, &counted)
    }

    /// As [`new`](Self::new), each binding an array of `count` descriptors.
    pub fn with_counts(
        device: &Arc<Device>,
        name: &str,
        bindings: &[(vk::DescriptorType, vk::ShaderStageFlags, u32)],
    ) -> GpuResult<Self> {
        let bindings: Vec<_> = bindings
            .iter()
            .enumerate()
            .map(|(i, (ty, stages, count))| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(i as u32)
                    .descriptor_type(*ty)
                    .descriptor_count(*count)
                    .stage_flags(*stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }.ctx("vkCreateDescriptorSetLayout")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: layouts may be destroyed once no pipeline or set is being created from them.
        unsafe { self.device.raw.destroy_descriptor_set_layout(self.raw, None) };
    }
}

pub struct DescriptorPool {
    pub raw: vk::DescriptorPool,
    device: Arc<Device>,
}

impl DescriptorPool {
    pub fn new(device: &Arc<Device>, name: &str, max_sets: u32, sizes: &[vk::DescriptorPoolSize]) -> GpuResult<Self> {
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(sizes);
        // SAFETY: valid create info; destroyed in Drop (which frees its sets).
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }.ctx("vkCreateDescriptorPool")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }

    pub fn allocate(&self, layout: &DescriptorSetLayout) -> GpuResult<vk::DescriptorSet> {
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        // SAFETY: pool and layout are live.
        let sets = unsafe { self.device.raw.allocate_descriptor_sets(&info) }.ctx("vkAllocateDescriptorSets")?;
        Ok(sets[0])
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: dropped after every frame using its sets finished.
        unsafe { self.device.raw.destroy_descriptor_pool(self.raw, None) };
    }
}

/// Points binding `binding` of `set` at the first `range` bytes of `buffer`.
///
/// # Safety
/// No command buffer that uses `set` may be pending (submitted and not yet past its fence),
/// and `buffer` must outlive every later use of `set`.
pub unsafe fn write_buffer(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    ty: vk::DescriptorType,
    buffer: vk::Buffer,
    range: u64,
) {
    let info = [vk::DescriptorBufferInfo::default().buffer(buffer).offset(0).range(range)];
    let write =
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty).buffer_info(&info);
    // SAFETY: the caller guarantees no pending command buffer uses the set.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Points binding `binding` of `set` at an image view (input attachment or sampled image).
///
/// # Safety
/// No command buffer that uses `set` may be pending, and `view` (and `sampler`) must outlive
/// every later use of `set`.
pub unsafe fn write_image(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    ty: vk::DescriptorType,
    view: vk::ImageView,
    layout: vk::ImageLayout,
    sampler: vk::Sampler,
) {
    let info = [vk::DescriptorImageInfo::default().image_view(view).image_layout(layout).sampler(sampler)];
    let write =
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty).image_info(&info);
    // SAFETY: the caller guarantees no pending command buffer uses the set.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Points the array binding `binding` of `set` at `images`, from element 0.
///
/// # Safety
/// No command buffer that uses `set` may be pending, and every view and sampler must outlive
/// every later use of `set`.
pub unsafe fn write_image_array(
    device: &Device,
    set: vk::DescriptorSet,
    binding: u32,
    ty: vk::DescriptorType,
    images: &[vk::DescriptorImageInfo],
) {
    let write =
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty).image_info(images);
    // SAFETY: the caller guarantees no pending command buffer uses the set.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}
