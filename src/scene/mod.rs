//! The scene: graph, meshes, materials, lights, camera, level of detail and scene files.
//!
//! - `graph`: nodes and world transforms; `bounds`: their world bounding spheres (culling); `camera`, `light`, `material`: what nodes are seen
//!   with; `emitter`: particle emitters and their simulation, `collider`: what particles
//!   bounce off; `mesh`: generated shapes and mesh data; `texture`: image textures (MTL
//!   `map_Kd`); `lod`: tessellation from screen-space error.
//! - `file`: scene JSON; `save`: edits written back into it; `obj`: OBJ meshes; `demo`: the
//!   built-in scenes; `shadow_scenes`: where shadow maps fail. Their error is
//!   `crate::files::LoadError` (re-exported here), and they read through `crate::files`.

pub mod bounds;
pub mod camera;
pub mod collider;
pub mod crease;
pub mod demo;
pub mod edges;
pub mod emitter;
pub mod file;
pub mod gltf;
pub mod graph;
pub mod light;
pub mod lod;
pub mod material;
pub mod mesh;
pub mod obj;
pub mod save;
pub mod shadow_scenes;
pub mod staging;
pub mod tangents;
pub mod texture;
pub mod up;

pub use crate::files::{LoadError, LoadErrorKind};
/// The scene's limits: the shaders' uniform arrays hold this many lights and materials.
pub use crate::shader_interface::{MAX_LIGHTS, MAX_MATERIALS, MAX_TEXTURES};
pub use graph::{Scene, Shape};
