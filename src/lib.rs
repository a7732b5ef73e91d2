//! illum: a Vulkan renderer that demonstrates illumination models and makes them comparable.
//!
//! - [`gpu`]: Vulkan objects, one file per concept.
//! - [`render`]: the G-buffer and post-process passes, frame recording, headless capture.
//! - [`scene`]: the scene graph, meshes, materials, lights, camera and scene files.
//! - [`reference`]: the exact CPU truth (f64 noise, shading, ray-caster, contours).
//! - [`bench`]: `illum bench`, speed against accuracy.
//! - [`image`]: RGBA images, PNG I/O and image comparison metrics.

pub mod app;
pub mod bench;
pub mod gpu;
pub mod image;
pub mod reference;
pub mod render;
pub mod scene;
