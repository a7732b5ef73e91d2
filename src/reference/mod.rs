//! The exact CPU truth: f64 versions of every GPU formula and a ray-caster for analytic
//! scenes. It reads the scene and the renderer's plain data — `render::settings` and the f64
//! view matrices of `render::frame_data::view_setups`, so both see the same camera — but
//! never a GPU object; `crate::accuracy` is what compares the two.

pub mod brdf;
pub mod bvh;
pub mod contour;
pub mod environment;
pub mod features;
pub mod integrated;
pub mod noise;
pub mod particle_motion;
pub mod particle_spheres;
pub mod particles;
pub mod raycast;
pub mod shading;
pub mod texture;
pub mod wood;

pub use noise::perlin_noise;
