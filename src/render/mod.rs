//! Rendering: the G-buffer pass (geometry + shading subpasses) and the post-process pass.

pub mod frame_data;
pub mod headless;
pub mod meshes;
pub mod noise_probe;
pub mod pipelines;
pub mod renderer;
pub mod renderpass;
pub mod settings;
pub mod targets;
pub mod uniforms;

pub use renderer::{FrameReport, Renderer, RendererDesc};
pub use settings::{Model, RenderSettings};
