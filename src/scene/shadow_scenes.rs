//! Scenes where shadow maps fail, each with an exact answer the reference's visibility rays
//! give: a cube resting on a floor (contact), a thin plate over it (light leaking), spheres
//! over a floor under a point or spot light, a plane lit at a grazing angle (acne), and a
//! kilometre floor with a small object near the camera (perspective aliasing).

use super::camera::Camera;
use super::graph::{Scene, Shape, Tessellation, Transform};
use super::light::{Light, LightKind};
use super::material::Material;
use glam::DVec3;

fn light(kind: LightKind, vector: DVec3, intensity: f64) -> Light {
    Light { kind, vector, intensity, shadows: true, ..Light::default() }
}

fn stage(camera: Camera, lights: Vec<Light>) -> Scene {
    Scene {
        camera,
        lights,
        materials: vec![Material::plain("floor", [0.7, 0.7, 0.7]), Material::plain("caster", [0.8, 0.3, 0.2])],
        ..Scene::default()
    }
}

/// A cube resting on a floor and a sphere beside it, a plate 0.01 thick above the floor,
/// under `lights` (default: a directional light from above and to the side).
pub fn contact(lights: Option<Vec<Light>>) -> Scene {
    let camera = Camera { eye: DVec3::new(0.0, 2.6, 4.2), target: DVec3::new(0.0, 0.3, 0.0), ..Camera::default() };
    let key = light(LightKind::Directional, DVec3::new(0.6, 1.0, 0.35), 0.9);
    let mut s = stage(camera, lights.unwrap_or(vec![key]));
    s.add(
        None,
        "floor",
        Transform { scale: DVec3::splat(8.0), ..Default::default() },
        Some(Shape::Plane { size: 1.0 }),
        0,
    );
    let cube = Transform { translation: DVec3::new(-0.7, 0.35, 0.0), scale: DVec3::splat(0.7), ..Default::default() };
    s.add(None, "cube", cube, Some(Shape::Cube { size: 1.0 }), 1);
    let sphere = Shape::Sphere { radius: 0.4, tessellation: Tessellation::Auto };
    s.add(None, "sphere", Transform::at(DVec3::new(0.8, 0.6, 0.4)), Some(sphere), 1);
    let plate =
        Transform { translation: DVec3::new(0.6, 1.0, -1.2), scale: DVec3::new(1.0, 0.01, 0.8), ..Default::default() };
    s.add(None, "thin plate", plate, Some(Shape::Cube { size: 1.0 }), 1);
    s.update_world();
    s
}

/// [`contact`] under a point light with falloff and a spot light (one perspective map, and a
/// cube of six).
pub fn point_and_spot() -> Scene {
    let point = Light { falloff: true, range: Some(30.0), ..light(LightKind::Point, DVec3::new(-1.5, 2.2, 1.2), 6.0) };
    let spot = Light {
        falloff: true,
        direction: DVec3::new(-0.3, -1.0, -0.2),
        inner_cone_deg: 20.0,
        outer_cone_deg: 35.0,
        ..light(LightKind::Spot, DVec3::new(1.4, 3.0, 0.9), 12.0)
    };
    contact(Some(vec![point, spot]))
}

/// A unit plane seen from above, lit by a directional light `angle_deg` from its normal, the
/// light's intensity 0.5 / cos(angle) (the lit plane mid-grey at every angle).
pub fn grazing(angle_deg: f64) -> Scene {
    let camera = Camera { eye: DVec3::new(0.0, 3.0, 0.01), target: DVec3::ZERO, fov_y_deg: 30.0, ..Camera::default() };
    // Across the texel grid: turned 20° about the normal from the map's axes.
    let (a, turn) = (angle_deg.to_radians(), 20f64.to_radians());
    let towards = DVec3::new(a.sin() * turn.cos(), a.cos(), a.sin() * turn.sin());
    let key = light(LightKind::Directional, towards, 0.5 / a.cos());
    let mut s = stage(camera, vec![key]);
    s.materials[0].ambient = 0.0;
    s.materials[0].specular = 0.0;
    let plane = Transform { scale: DVec3::splat(2.0), ..Default::default() };
    s.add(None, "plane", plane, Some(Shape::Plane { size: 1.0 }), 0);
    s.update_world();
    s
}

/// A floor 1 km across, a post 0.3 high a metre in front of the camera, the camera low
/// over the floor looking to the horizon.
pub fn kilometre_floor() -> Scene {
    let camera = Camera {
        eye: DVec3::new(0.0, 0.6, 2.0),
        target: DVec3::new(0.0, 0.2, 0.0),
        near: 0.05,
        far: 2000.0,
        ..Camera::default()
    };
    let key = light(LightKind::Directional, DVec3::new(0.5, 0.8, -0.3), 0.9);
    let mut s = stage(camera, vec![key]);
    s.add(None, "floor", Transform::default(), Some(Shape::Plane { size: 1000.0 }), 0);
    let post =
        Transform { translation: DVec3::new(0.0, 0.15, 0.8), scale: DVec3::new(0.08, 0.3, 0.08), ..Default::default() };
    s.add(None, "post", post, Some(Shape::Cube { size: 1.0 }), 1);
    s.update_world();
    s
}
