//! The shapes particles bounce off: every visible sphere, plane and cube node in its world
//! transform, as oriented boxes, discs-free squares and spheres in f64. The GPU simulation
//! receives them relative to the simulation's origin in f32; the reference uses them as they are.

use super::graph::{Scene, Shape};
use glam::{DMat3, DVec3};

/// Colliders the GPU simulation reads (a scene with more collides with the first ones).
pub use crate::shader_interface::MAX_COLLIDERS;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColliderKind {
    /// Centre and radius (`half[0]`); a non-uniformly scaled sphere collides as the sphere of
    /// its largest axis.
    Sphere = 0,
    /// A two-sided square: normal `axes[1]`, half-sizes `half[0]` along `axes[0]` and
    /// `half[2]` along `axes[2]`.
    Plane = 1,
    /// An oriented box with half-sizes `half` along `axes`.
    Box = 2,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collider {
    pub kind: ColliderKind,
    pub center: DVec3,
    /// Unit axes (the node's world axes, normalized).
    pub axes: [DVec3; 3],
    pub half: [f64; 3],
}

/// The scene's colliders, at most [`MAX_COLLIDERS`], in node order. `update_world` must have run.
pub fn colliders(scene: &Scene) -> Vec<Collider> {
    let mut out = Vec::new();
    for node in &scene.nodes {
        let (Some(shape), true) = (&node.shape, node.visible) else { continue };
        let world = node.world();
        let m = DMat3::from_mat4(world);
        let lengths = [m.x_axis.length(), m.y_axis.length(), m.z_axis.length()];
        if lengths.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
            continue;
        }
        let axes = [m.x_axis / lengths[0], m.y_axis / lengths[1], m.z_axis / lengths[2]];
        let center = world.w_axis.truncate();
        let (kind, half) = match *shape {
            Shape::Sphere { radius, .. } => {
                let r = radius * lengths.iter().fold(0.0f64, |a, &b| a.max(b));
                (ColliderKind::Sphere, [r, r, r])
            }
            Shape::Plane { size } => (ColliderKind::Plane, [size * lengths[0] / 2.0, 0.0, size * lengths[2] / 2.0]),
            Shape::Cube { size } => (ColliderKind::Box, lengths.map(|l| size * l / 2.0)),
            Shape::Mesh(_) => continue,
        };
        out.push(Collider { kind, center, axes, half });
        if out.len() == MAX_COLLIDERS {
            break;
        }
    }
    out
}
