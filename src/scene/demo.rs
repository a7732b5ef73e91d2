//! The built-in demo scene (assets/scenes/demo.json, embedded in the binary) and the
//! analytic test scenes the reference ray-caster renders exactly.

use super::camera::Camera;
use super::file;
use super::graph::{Scene, Shape, Tessellation, Transform};
use super::light::{Light, LightKind};
use super::material::Material;
use glam::{DQuat, DVec3};

pub const DEMO_JSON: &str = include_str!("../../assets/scenes/demo.json");

pub fn demo() -> Result<Scene, crate::files::LoadError> {
    file::parse(DEMO_JSON, "built-in demo scene (assets/scenes/demo.json)", None)
}

/// An analytic scene: a plain sphere and a wooden sphere on a plane, one of them a child of
/// a parent that is rotated and translated (a hierarchy), lit by a directional key light and
/// a point light. Spheres and planes only, so the reference renders it exactly.
pub fn analytic() -> Scene {
    let mut s = Scene {
        camera: Camera {
            eye: DVec3::new(0.25, 1.35, 3.1),
            target: DVec3::new(0.0, 0.5, 0.0),
            fov_y_deg: 45.0,
            near: 0.1,
            far: 50.0,
            ..Camera::default()
        },
        lights: vec![
            Light {
                kind: LightKind::Directional,
                vector: DVec3::new(0.5, 1.0, 0.6),
                color: [1.0, 1.0, 1.0],
                intensity: 0.85,
                ..Light::default()
            },
            Light {
                kind: LightKind::Point,
                vector: DVec3::new(-2.0, 2.5, 2.0),
                color: [0.6, 0.7, 1.0],
                intensity: 0.35,
                ..Light::default()
            },
        ],
        materials: vec![
            Material::plain("floor", [0.35, 0.36, 0.38]),
            Material { shininess: 64.0, specular: 0.6, ..Material::plain("red", [0.75, 0.15, 0.1]) },
            Material::wooden("oak"),
        ],
        ..Scene::default()
    };
    s.add(None, "floor", Transform::default(), Some(Shape::Plane { size: 8.0 }), 0);
    let fixed = Tessellation::Fixed { slices: 256, stacks: 128 };
    s.add(
        None,
        "red ball",
        Transform::at(DVec3::new(-0.8, 0.6, 0.0)),
        Some(Shape::Sphere { radius: 0.6, tessellation: fixed }),
        1,
    );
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

/// `n` small spheres in a square grid under one parent node per row, seen from above
/// (the node-count scaling scene of the tests and the bench).
pub fn grid(n: usize) -> Scene {
    let mut s = Scene {
        camera: Camera {
            eye: DVec3::new(0.0, 80.0, 0.01),
            target: DVec3::ZERO,
            up: DVec3::NEG_Z,
            fov_y_deg: 60.0,
            near: 1.0,
            far: 200.0,
        },
        lights: vec![Light::default()],
        materials: vec![Material::plain("a", [0.9, 0.3, 0.2]), Material::plain("b", [0.2, 0.5, 0.9])],
        ..Scene::default()
    };
    let side = (n as f64).sqrt().ceil() as usize;
    let mut count = 0;
    for row in 0..side {
        let z = row as f64 - side as f64 / 2.0 + 0.5;
        let parent = s.add(None, &format!("row {row}"), Transform::at(DVec3::new(0.0, 0.0, z)), None, 0);
        for col in 0..side {
            if count == n {
                break;
            }
            let x = col as f64 - side as f64 / 2.0 + 0.5;
            let shape = Shape::Sphere { radius: 0.4, tessellation: Tessellation::Fixed { slices: 8, stacks: 4 } };
            s.add(
                Some(parent),
                &format!("ball {row},{col}"),
                Transform::at(DVec3::new(x, 0.0, 0.0)),
                Some(shape),
                (row + col) % 2,
            );
            count += 1;
        }
    }
    s.update_world();
    s
}

/// [`grid`] seen whole: the camera raised until every sphere is in its (60°, 16:9 or wider)
/// view, so nothing is culled — the bench's all-in-view baseline.
pub fn grid_overview(n: usize) -> Scene {
    let mut s = grid(n);
    let side = (n as f64).sqrt().ceil();
    let height = ((side / 2.0 + 1.0) / 30f64.to_radians().tan()).max(s.camera.eye.y);
    s.camera.eye.y = height;
    s.camera.far = height + 10.0;
    s
}

/// The analytic scene with its spheres tessellated by screen-space error (auto-LOD).
pub fn analytic_auto() -> Scene {
    let mut s = analytic();
    for node in &mut s.nodes {
        if let Some(Shape::Sphere { tessellation, .. }) = &mut node.shape {
            *tessellation = Tessellation::Auto;
        }
    }
    s
}

/// The PBR model's test scene: a grid of spheres sweeping metallic (rows, 0 at the bottom to 1
/// at the top) × roughness (columns, 0 to 1), one gold-coloured base, lit by a directional key
/// light or (`point`) by a point light with inverse-square falloff and a range. Spheres only,
/// so the reference renders it exactly.
pub fn pbr_spheres(point: bool) -> Scene {
    const ROUGHNESS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
    const METALLIC: [f64; 3] = [0.0, 0.5, 1.0];
    let light = if point {
        Light {
            kind: LightKind::Point,
            vector: DVec3::new(1.5, 2.5, 3.0),
            intensity: 14.0,
            falloff: true,
            range: Some(20.0),
            ..Light::default()
        }
    } else {
        Light { kind: LightKind::Directional, vector: DVec3::new(0.4, 0.7, 1.0), intensity: 1.0, ..Light::default() }
    };
    let mut s = Scene {
        camera: Camera { eye: DVec3::new(0.0, 0.0, 7.5), target: DVec3::ZERO, fov_y_deg: 40.0, ..Camera::default() },
        lights: vec![light],
        ..Scene::default()
    };
    for (row, &metallic) in METALLIC.iter().enumerate() {
        for (column, &roughness) in ROUGHNESS.iter().enumerate() {
            let name = format!("metallic {metallic} roughness {roughness}");
            s.materials.push(Material {
                metallic: Some(metallic),
                roughness: Some(roughness),
                ..Material::plain(&name, [0.95, 0.64, 0.34])
            });
            let at = DVec3::new((column as f64 - 2.0) * 1.1, (row as f64 - 1.0) * 1.1, 0.0);
            let sphere = Shape::Sphere { radius: 0.45, tessellation: Tessellation::Fixed { slices: 128, stacks: 64 } };
            s.add(None, &name, Transform::at(at), Some(sphere), s.materials.len() - 1);
        }
    }
    s.update_world();
    s
}

/// Smooth dielectric spheres (roughness `roughness`) in a 6 × 4 grid, each a dozen pixels
/// across at 160 × 120, lit from above the camera: their highlights are smaller than a pixel
/// and fall at every sub-pixel position — specular aliasing's case.
pub fn pbr_glossy_spheres(roughness: f64) -> Scene {
    let mut s = Scene {
        camera: Camera { eye: DVec3::new(0.0, 0.0, 16.0), target: DVec3::ZERO, fov_y_deg: 30.0, ..Camera::default() },
        lights: vec![Light {
            kind: LightKind::Directional,
            vector: DVec3::new(0.3, 0.5, 1.0),
            intensity: 1.0,
            ..Light::default()
        }],
        materials: vec![Material { roughness: Some(roughness), ..Material::plain("glossy", [0.2, 0.3, 0.8]) }],
        ..Scene::default()
    };
    for i in 0..24 {
        let at = DVec3::new((i % 6) as f64 * 1.13 - 2.8, (i / 6) as f64 * 1.17 - 1.7, 0.0);
        let sphere = Shape::Sphere { radius: 0.45, tessellation: Tessellation::Fixed { slices: 64, stacks: 32 } };
        s.add(None, &format!("glossy ball {i}"), Transform::at(at), Some(sphere), 0);
    }
    s.update_world();
    s
}

/// A floor with a 4 × 4 grid of spheres lit by `n` point lights (inverse-square falloff, each
/// with a range) on a square grid a little above it, in varied colours: many lights, each of
/// which reaches a small part of the frame — a floor point lies within range of about five.
/// The lights' spacing shrinks with their number, their height with it and their intensity
/// with its square, so the floor is about as bright at every `n`.
pub fn many_lights(n: usize) -> Scene {
    let mut s = Scene {
        camera: Camera {
            eye: DVec3::new(0.0, 7.0, 9.0),
            target: DVec3::new(0.0, 0.0, 0.5),
            fov_y_deg: 50.0,
            ..Camera::default()
        },
        lights: Vec::new(),
        materials: vec![
            Material::plain("floor", [0.5, 0.5, 0.52]),
            Material { shininess: 64.0, specular: 0.6, ..Material::plain("ball", [0.7, 0.7, 0.7]) },
        ],
        ..Scene::default()
    };
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let spacing = 14.0 / side as f64;
    for i in 0..n {
        let (gx, gz) = ((i % side) as f64, (i / side) as f64);
        let height = (0.3 + 0.15 * (i % 3) as f64) * spacing;
        let at = DVec3::new((gx + 0.5) * spacing - 7.0, height, (gz + 0.5) * spacing - 7.0);
        // A hue per light from its index (golden-ratio steps around the colour wheel).
        let hue = (i as f64 * 0.618_034).fract() * std::f64::consts::TAU;
        let color = [0.6 + 0.4 * hue.cos(), 0.6 + 0.4 * (hue - 2.1).cos(), 0.6 + 0.4 * (hue + 2.1).cos()];
        s.lights.push(Light {
            kind: LightKind::Point,
            vector: at,
            color,
            intensity: 0.15 * spacing * spacing,
            falloff: true,
            range: Some(1.25 * spacing),
            ..Light::default()
        });
    }
    s.add(None, "floor", Transform::default(), Some(Shape::Plane { size: 16.0 }), 0);
    for i in 0..16 {
        let at = DVec3::new((i % 4) as f64 * 3.0 - 4.5, 0.5, (i / 4) as f64 * 3.0 - 4.5);
        let sphere = Shape::Sphere { radius: 0.5, tessellation: Tessellation::Auto };
        s.add(None, &format!("ball {i}"), Transform::at(at), Some(sphere), 1);
    }
    s.update_world();
    s
}
