//! Which shapes cast a light's shadows, and where (CPU only): the box around every visible
//! shape in a light's space, the planes that shadow nothing under a light (a stage floor under
//! its models), and the points and radii that cover a shape. `shadow_fit` fits the maps to
//! them, the shadow passes leave the grounds out.

use crate::scene::graph::{Scene, Shape};
use crate::scene::light::{Light, LightKind};
use glam::{DMat4, DVec3};

/// The box around every visible shape in the space `to` maps world space into (a rotation,
/// or the identity): planes' and cubes' corners, spheres and meshes by their bounding spheres.
pub fn scene_box(scene: &Scene, to: &DMat4) -> Option<(DVec3, DVec3)> {
    shapes_box(scene, to, |_| true)
}

/// The box around `light`'s casters — every visible shape but those `ground` marks — and the
/// space it is in: the light's (a rotation looking down its direction) for a directional light,
/// else the world.
pub(super) fn casters_box(scene: &Scene, light: &Light, ground: &[bool]) -> (DMat4, Option<(DVec3, DVec3)>) {
    let to = match matches!(light.kind, LightKind::Directional) {
        true => {
            let dir = -light.vector.normalize_or(DVec3::Y);
            DMat4::look_to_rh(DVec3::ZERO, dir, up_for(dir))
        }
        false => DMat4::IDENTITY,
    };
    (to, shapes_box(scene, &to, |i| !ground[i]))
}

/// Planes that can shadow nothing under `light`: every other visible shape lies wholly on the
/// plane's lit side (a stage floor under its models), so the plane's shadow falls where
/// nothing is. Only for scenes of a few planes (each is checked against every shape).
pub(super) fn grounds(scene: &Scene, light: &Light) -> Vec<bool> {
    const MAX_PLANES: usize = 16;
    let mut ground = vec![false; scene.nodes.len()];
    let planes: Vec<usize> = (0..scene.nodes.len())
        .filter(|&i| scene.nodes[i].visible && matches!(scene.nodes[i].shape, Some(Shape::Plane { .. })))
        .collect();
    if planes.len() > MAX_PLANES {
        return ground;
    }
    for &i in &planes {
        let world = scene.nodes[i].world();
        let (at, normal) = (world.w_axis.truncate(), world.z_axis.truncate().cross(world.x_axis.truncate()));
        let towards = match light.kind {
            LightKind::Directional => light.vector,
            LightKind::Point | LightKind::Spot => light.vector - at,
        };
        let side = normal.dot(towards);
        if !side.is_finite() || side.abs() <= 1e-12 * normal.length() * towards.length() {
            continue;
        }
        let lit = normal.normalize() * side.signum();
        let slack = 1e-9 * (1.0 + at.length());
        let on_lit_side = |j: usize| {
            let node = &scene.nodes[j];
            let Some(shape) = node.shape.as_ref().filter(|_| node.visible && j != i) else { return true };
            let mut lowest = f64::INFINITY;
            for_each_shape_point(shape, &node.world(), scene, |p, r| lowest = lowest.min((p - at).dot(lit) - r));
            lowest >= -slack
        };
        ground[i] = (0..scene.nodes.len()).all(on_lit_side);
    }
    ground
}

/// Calls `f` with points (world) and radii whose balls cover a shape under `world`: a plane's
/// or cube's corners (the unit square at y = 0 and the unit cube, scaled), a sphere's or
/// mesh's bounding sphere.
pub(super) fn for_each_shape_point(shape: &Shape, world: &DMat4, scene: &Scene, mut f: impl FnMut(DVec3, f64)) {
    let half = match *shape {
        Shape::Plane { size } => DVec3::new(0.5, 0.0, 0.5) * size,
        Shape::Cube { size } => DVec3::splat(0.5 * size),
        _ => {
            if let Some((c, r)) = crate::scene::bounds::shape_sphere(shape, world, scene) {
                f(c, r);
            }
            return;
        }
    };
    box_corners((-half, half)).for_each(|p| f(world.transform_point3(p), 0.0));
}

/// [`scene_box`] of the visible shapes of the nodes `keep` keeps.
fn shapes_box(scene: &Scene, to: &DMat4, keep: impl Fn(usize) -> bool) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut add = |p: DVec3, r: f64| {
        lo = lo.min(p - r);
        hi = hi.max(p + r);
    };
    // `to` is a rotation (or the identity): a ball stays a ball of its radius.
    for (_, node) in scene.nodes.iter().enumerate().filter(|&(i, n)| n.visible && keep(i)) {
        let Some(shape) = &node.shape else { continue };
        for_each_shape_point(shape, &node.world(), scene, |p, r| add(to.transform_point3(p), r));
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

pub(super) fn box_corners((lo, hi): (DVec3, DVec3)) -> impl Iterator<Item = DVec3> {
    (0..8).map(move |k: u32| DVec3::select(glam::BVec3::new(k & 1 != 0, k & 2 != 0, k & 4 != 0), hi, lo))
}

/// An up vector not parallel to `dir`.
pub(super) fn up_for(dir: DVec3) -> DVec3 {
    if dir.normalize_or_zero().y.abs() > 0.99 {
        DVec3::Z
    } else {
        DVec3::Y
    }
}
