//! The exact CPU truth: f64 versions of every GPU formula and a ray-caster for analytic
//! scenes. It depends on the scene only, never on the GPU renderer (`crate::accuracy` compares).

pub mod contour;
pub mod noise;
pub mod raycast;
pub mod shading;
pub mod wood;

pub use noise::perlin_noise;
