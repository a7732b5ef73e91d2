//! The scene: graph, meshes, materials, lights, camera, level of detail and scene files.

pub mod camera;
pub mod demo;
pub mod file;
pub mod graph;
pub mod light;
pub mod lod;
pub mod material;
pub mod mesh;
pub mod obj;

pub use graph::{Scene, Shape};
