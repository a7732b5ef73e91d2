//! illum: a Vulkan renderer that demonstrates illumination models and makes them comparable.
//!
//! The module map, and a walk through one frame, is docs/architecture.md.
//!
//! Layers: `app` → `bench` → `accuracy` → `render` → `reference` → `common` → `scene` → `gpu` → `files` → `image` → `stats` → `shader_interface`.
//!
//! Each module uses only those after it on that line (`.ci/layers.py` checks every
//! `crate::` path): the renderer and the f64 reference meet in `common`, Vulkan stays in
//! `gpu` and `render`.

pub mod accuracy;
pub mod app;
pub mod bench;
pub mod common;
pub mod files;
pub mod gpu;
pub mod image;
pub mod reference;
pub mod render;
pub mod scene;
/// The constants Rust and GLSL share; build.rs defines each as a shader macro.
pub mod shader_interface;
pub mod stats;
