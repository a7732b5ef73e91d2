//! illum: a Vulkan renderer that demonstrates illumination models and makes them comparable.
//!
//! Dependencies point down this list: `app` uses everything; `bench` uses `accuracy`,
//! `render` and `reference`; `accuracy` compares `render` with `reference`; `reference` reads
//! the renderer's plain data (settings, view matrices) but no GPU object; `render` uses
//! `scene` and `gpu`; `files`, `gpu`, `image`, `stats` and `shader_interface` use nothing above.
//!
//! - [`app`]: the command line, headless capture and the interactive viewer.
//! - [`bench`]: `illum bench`, speed against accuracy.
//! - [`accuracy`]: GPU frames measured against the reference.
//! - [`render`]: the G-buffer and post-process passes, frame recording, headless capture.
//! - [`reference`]: the exact CPU truth (f64 noise, shading, ray-caster, contours).
//! - [`scene`]: the scene graph, meshes, materials, lights, camera and scene files.
//! - [`gpu`]: Vulkan objects, one file per concept.
//! - [`files`]: reading user files safely (regular, bounded, non-blocking), `LoadError`.
//! - [`image`]: RGBA images, PNG I/O and image comparison metrics.
//! - [`stats`]: order statistics of measured times.
//! - [`shader_interface`]: the constants Rust and GLSL share (build.rs reads the same file).

pub mod accuracy;
pub mod app;
pub mod bench;
pub mod files;
pub mod gpu;
pub mod image;
pub mod reference;
pub mod render;
pub mod scene;
/// The constants Rust and GLSL share; build.rs defines each as a shader macro.
pub mod shader_interface;
pub mod stats;
