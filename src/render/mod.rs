//! Rendering: the G-buffer pass (geometry + shading subpasses) and the post-process pass.
//!
//! - `settings`: what the user chooses; `frame_data`: scene + settings → uniforms and draws;
//!   `draw_sink`: where the build writes its node blocks and sort keys (the batches);
//!   `cull`: which faces a draw may skip; `visibility`: which nodes the frusta see;
//!   `uniforms`: the std140 blocks.
//! - `renderer`: owns the passes and turns frame data into a submitted frame; `record`: the
//!   command recording; `bindings`: descriptor sets and uniform buffers; `pipelines`: the
//!   variants; `renderpass`, `targets`, `meshes`, `textures`: Vulkan objects of the passes.
//! - `particles`: the GPU particle system (slot buffer, compute steps, barriers);
//!   `particle_data`: scene → its simulation and draw blocks.
//! - `pick`: which node is under a pixel (the viewer's click), by a 1×1 id pass.
//! - `headless`: offscreen output and readback; `noise_probe`: the GPU noise for tests.

pub mod background;
pub mod bindings;
pub mod cull;
mod draw_sink;
pub mod frame_data;
pub mod headless;
pub mod meshes;
pub mod noise_probe;
pub mod particle_data;
pub mod particles;
pub mod pick;
pub mod pipelines;
pub mod record;
pub mod renderer;
pub mod renderpass;
pub mod settings;
pub mod targets;
pub mod textures;
pub mod tiled;
pub mod uniforms;
pub mod visibility;

pub use renderer::{FrameOutput, FrameReport, Renderer, RendererDesc};
pub use settings::{Model, RenderSettings};
