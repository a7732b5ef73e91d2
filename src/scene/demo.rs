//! The built-in demo scene (assets/scenes/demo.json, embedded in the binary) and the
//! analytic test scenes the reference ray-caster renders exactly.

use super::camera::Camera;
use super::file;
use super::graph::{Scene, Shape, Tessellation, Transform};
use super::light::{Light, LightKind};
use super::material::Material;
use glam::{DQuat, DVec3};

pub const DEMO_JSON: &str = include_str!("../../assets/scenes/demo.json");

pub fn demo() -> Result<Scene, String> {
    file::parse(DEMO_JSON, "built-in demo scene (assets/scenes/demo.json)", None)
}

/// An analytic scene: a plain sphere and a wooden sphere on a plane, one of them a child of
/// a parent that is rotated and translated (a hierarchy), lit by a directional key light and
/// a point light. Spheres and planes only, so the reference renders it exactly.
pub fn analytic() -> Scene {
    let mut s = Scene {
        camera: Camera { eye: DVec3::new(0.25, 1.35, 3.1), target: DVec3::new(0.0, 0.5, 0.0), fov_y_deg: 45.0, near: 0.1, far: 50.0, ..Camera::default() },
        lights: vec![
            Light { kind: LightKind::Directional, vector: DVec3::new(0.5, 1.0, 0.6), color: [1.0, 1.0, 1.0], intensity: 0.85 },
            Light { kind: LightKind::Point, vector: DVec3::new(-2.0, 2.5, 2.0), color: [0.6, 0.7, 1.0], intensity: 0.35 },
        ],
        materials: vec![
            Material::plain("floor", [0.35, 0.36, 0.38]),
            Material { shininess: 64.0, specular: 0.6, ..Material::plain("red", [0.75, 0.15, 0.1]) },
            Material { octaves: 3, ..Material::wooden("oak") },
        ],
        ..Scene::default()
    };
    s.add(None, "floor", Transform::default(), Some(Shape::Plane { size: 8.0 }), 0);
    let fixed = Tessellation::Fixed { slices: 256, stacks: 128 };
    s.add(None, "red ball", Transform::at(DVec3::new(-0.8, 0.6, 0.0)), Some(Shape::Sphere { radius: 0.6, tessellation: fixed }), 1);
    let parent = s.add(
        None,
        "stand",
        Transform { translation: DVec3::new(0.7, 0.0, -0.2), rotation: DQuat::from_rotation_y(0.6), scale: DVec3::ONE },
        None,
        0,
    );
    s.add(
        Some(parent),
        "wooden ball",
        Transform { translation: DVec3::new(0.0, 0.55, 0.0), rotation: DQuat::from_rotation_x(1.2), scale: DVec3::ONE },
        Some(Shape::Sphere { radius: 0.55, tessellation: fixed }),
        2,
    );
    s.update_world();
    s
}
