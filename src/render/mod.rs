//! Rendering: the frame plan, its passes (G-buffer with geometry and shading subpasses, post
//! process) and the renderer that records and submits them. docs/architecture.md maps the files.

pub mod background;
pub mod bindings;
pub mod cull;
mod digest;
mod draw_sink;
pub mod draws;
pub mod edge_stream;
pub mod environment;
pub mod frame_data;
mod frame_uniforms;
pub mod headless;
mod light_buffers;
pub mod light_tiles;
pub mod meshes;
pub mod noise_probe;
pub mod particle_data;
pub mod particles;
pub mod passes;
pub mod pick;
pub mod pipelines;
pub mod plan;
#[cfg(test)]
mod plan_tests;
pub mod record;
pub mod renderer;
pub mod select;
mod shadow_casters;
pub mod shadow_fit;
mod shadow_maps;
pub mod targets;
pub mod textures;
pub mod tiled;
pub mod timing;
pub mod uniforms;
pub mod visibility;

pub use crate::common::settings::{Model, RenderSettings};
pub use renderer::{FrameOutput, FrameReport, Renderer, RendererDesc};
pub use timing::GpuTimes;
