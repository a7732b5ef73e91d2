//! Face culling of one draw. Only a closed shape (sphere, cube) seen from outside, wholly in
//! front of the near plane, hides its back faces behind its front faces: then they are
//! culled, which saves rasterizing and shading pixels the depth test would overwrite.
//! Planes and loaded meshes (maybe open, maybe inconsistently wound) are two-sided.

use ash::vk;
use glam::{DMat3, DMat4, DVec3};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Cull {
    #[default]
    None,
    /// Counter-clockwise (outward) winding: the usual case.
    Back,
    /// A mirrored node (negative determinant) turns the winding over.
    Front,
}

impl Cull {
    /// The rasterizer's cull mode for this choice.
    pub fn mode(self) -> vk::CullModeFlags {
        match self {
            Cull::None => vk::CullModeFlags::NONE,
            Cull::Back => vk::CullModeFlags::BACK,
            Cull::Front => vk::CullModeFlags::FRONT,
        }
    }
}

/// The culling a closed shape allows: `relative` is its object → camera-relative matrix, the
/// shape lies within `radius` of its object origin and `outside` says the eye is outside it;
/// `forward` is the view direction, `near` the near plane and `det` the determinant of the
/// object → world matrix.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN depth must not cull
pub fn closed_cull(relative: &DMat4, radius: f64, outside: bool, forward: DVec3, near: f64, det: f64) -> Cull {
    let m = DMat3::from_mat4(*relative);
    // The longest column: one square root of the largest squared length (the same value).
    let scale = m.x_axis.length_squared().max(m.y_axis.length_squared()).max(m.z_axis.length_squared()).sqrt();
    // The bounding sphere's nearest view depth (the eye is the origin of this space).
    let z_min = relative.w_axis.truncate().dot(forward) - radius * scale;
    if !outside || !(z_min > near) || !det.is_finite() || det == 0.0 {
        Cull::None
    } else if det > 0.0 {
        Cull::Back
    } else {
        Cull::Front
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::settings::RenderSettings;
    use crate::render::frame_data::build;
    use crate::scene::camera::Camera;
    use crate::scene::graph::{Scene, Shape, Tessellation, Transform};

    /// One sphere (or cube) at `at` with `scale`, seen from the origin looking down -z.
    fn cull_of(shape: Shape, at: DVec3, scale: DVec3, near: f64) -> Cull {
        let camera = Camera { eye: DVec3::ZERO, target: DVec3::NEG_Z, near, ..Camera::default() };
        let mut s = Scene { camera, ..Scene::default() };
        s.materials.push(crate::scene::material::Material::plain("m", [0.5; 3]));
        s.add(None, "shape", Transform { translation: at, scale, ..Transform::default() }, Some(shape), 0);
        s.update_world();
        build(&s, &RenderSettings::default(), vk::Extent2D { width: 64, height: 64 }).draws[0].cull
    }

    const SPHERE: Shape = Shape::Sphere { radius: 1.0, tessellation: Tessellation::Fixed { slices: 16, stacks: 8 } };
    const CUBE: Shape = Shape::Cube { size: 1.0 };

    #[test]
    fn closed_shapes_seen_from_outside_cull_back_faces() {
        assert_eq!(cull_of(SPHERE, DVec3::new(0.0, 0.0, -5.0), DVec3::ONE, 0.1), Cull::Back);
        assert_eq!(cull_of(CUBE, DVec3::new(0.0, 0.0, -5.0), DVec3::ONE, 0.1), Cull::Back);
    }

    #[test]
    fn a_mirrored_node_culls_front_faces() {
        assert_eq!(cull_of(SPHERE, DVec3::new(0.0, 0.0, -5.0), DVec3::new(-1.0, 1.0, 1.0), 0.1), Cull::Front);
    }

    #[test]
    fn inside_crossing_the_near_plane_or_degenerate_is_two_sided() {
        // The eye inside the sphere and inside the cube.
        assert_eq!(cull_of(SPHERE, DVec3::ZERO, DVec3::ONE, 0.1), Cull::None);
        assert_eq!(cull_of(CUBE, DVec3::new(0.0, 0.0, -0.2), DVec3::ONE, 0.1), Cull::None);
        // Outside, but the near plane (at 4.5) cuts the sphere open.
        assert_eq!(cull_of(SPHERE, DVec3::new(0.0, 0.0, -5.0), DVec3::ONE, 4.5), Cull::None);
        // Zero scale: no winding to trust.
        assert_eq!(cull_of(SPHERE, DVec3::new(0.0, 0.0, -5.0), DVec3::ZERO, 0.1), Cull::None);
        // A plane is open.
        assert_eq!(cull_of(Shape::Plane { size: 1.0 }, DVec3::new(0.0, 0.0, -5.0), DVec3::ONE, 0.1), Cull::None);
    }
}
