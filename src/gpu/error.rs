//! The error type of the Vulkan layer: every failing call names what it was doing.

use ash::vk;

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// The Vulkan loader (libvulkan.so.1) could not be opened: no driver is installed.
    #[error("no Vulkan loader found ({0}); install a Vulkan driver (e.g. mesa-vulkan-drivers and libvulkan1)")]
    Loader(String),
    #[error("{context}: {result}")]
    Vk { context: &'static str, result: vk::Result },
    #[error("{0}")]
    Setup(String),
    #[error("GPU memory allocation failed for {name}: {source}")]
    Alloc {
        name: String,
        #[source]
        source: gpu_allocator::AllocationError,
    },
}

pub type GpuResult<T> = Result<T, GpuError>;

/// Attaches a context string to a raw `VkResult`, so errors read "vkCreateDevice: ERROR_...".
pub trait VkContext<T> {
    fn ctx(self, context: &'static str) -> GpuResult<T>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn ctx(self, context: &'static str) -> GpuResult<T> {
        self.map_err(|result| GpuError::Vk { context, result })
    }
}
