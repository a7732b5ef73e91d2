//! The exact CPU truth: f64 versions of every GPU formula and a ray-caster for analytic scenes.

pub mod compare;
pub mod contour;
pub mod noise;
pub mod raycast;
pub mod shading;
pub mod wood;

pub use noise::perlin_noise;
