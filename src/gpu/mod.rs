//! The Vulkan layer: one file per concept. Each resource owns its handle (`raw`) and its
//! memory and frees both in `Drop`; creation parameters are `*Desc` structs.

pub mod barrier;
pub mod buffer;
pub mod command;
pub mod debug;
pub mod descriptor;
pub mod device;
pub mod error;
pub mod frame;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod pipeline_cache;
pub mod query;
pub mod render_pass;
pub mod sampler;
pub mod shaders;
pub mod swapchain;

pub use buffer::{Buffer, BufferDesc};
pub use device::{Device, DeviceDesc};
pub use error::{GpuError, GpuResult, VkContext};
pub use image::{Image, ImageDesc};
pub use instance::{Instance, InstanceDesc};
