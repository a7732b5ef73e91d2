//! The auto-LOD's promise, checked on rendered silhouettes rather than on its formula: a
//! sphere on the optical axis, whose exact silhouette is a circle of radius f·tan(β) in the
//! image (β = asin(r/d), f the focal length in pixels), is rendered at projected radii from 6
//! to 180 px; every pixel whose centre lies more than 0.5 px inside that circle must be
//! covered (the mesh is inscribed, so coverage can only fall short).

mod common;

use glam::DVec3;
use illum::common::settings::RenderSettings;
use illum::scene::camera::Camera;
use illum::scene::graph::{Scene, Shape, Tessellation, Transform};
use illum::scene::light::Light;
use illum::scene::material::Material;

const SIZE: u32 = 400;

/// The deepest a covered-pixel test may find the rendered outline inside the exact one.
fn worst_inside_miss_px(image: &illum::image::RgbaImage, camera: &Camera, distance: f64) -> f64 {
    let f = SIZE as f64 / 2.0 / (camera.fov_y_deg.to_radians() / 2.0).tan();
    let silhouette = f * (1.0f64 / distance).asin().tan();
    let mut worst: f64 = 0.0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let (dx, dy) = (x as f64 + 0.5 - SIZE as f64 / 2.0, y as f64 + 0.5 - SIZE as f64 / 2.0);
            let inside = silhouette - (dx * dx + dy * dy).sqrt();
            let covered = image.pixel(x, y)[..3].iter().any(|&c| c > 40);
            if !covered && inside > 0.0 {
                worst = worst.max(inside);
            }
        }
    }
    worst
}

#[test]
fn auto_lod_silhouettes_stay_within_half_a_pixel() {
    let Some(mut h) = common::headless(SIZE, SIZE) else { return };
    let settings =
        RenderSettings { background_top: [0.0; 3], background_bottom: [0.0; 3], ..RenderSettings::default() };
    let mut failures = Vec::new();
    for rho in [6.0, 11.0, 19.0, 33.0, 57.0, 100.0, 180.0] {
        let camera = Camera {
            eye: DVec3::ZERO,
            target: DVec3::NEG_Z,
            fov_y_deg: 40.0,
            near: 0.01,
            far: 1e4,
            ..Camera::default()
        };
        // The distance at which a unit sphere projects to `rho` pixels.
        let f = SIZE as f64 / 2.0 / (camera.fov_y_deg.to_radians() / 2.0).tan();
        let distance = (1.0 + (f / rho).powi(2)).sqrt();
        let mut scene = Scene {
            camera,
            lights: vec![Light::default()],
            materials: vec![Material { ambient: 1.0, ..Material::plain("white", [1.0; 3]) }],
            ..Scene::default()
        };
        let sphere = Shape::Sphere { radius: 1.0, tessellation: Tessellation::Auto };
        scene.add(None, "ball", Transform::at(DVec3::new(0.0, 0.0, -distance)), Some(sphere), 0);
        scene.update_world();
        let capture = h.render_frames(&mut scene, &settings, 1).expect("render");
        let miss = worst_inside_miss_px(&capture.image, &scene.camera, distance);
        let mesh = capture.frame.draws[0].mesh;
        eprintln!("rho {rho:>5.1} px: {mesh:?}, deepest uncovered pixel centre {miss:.3} px inside the silhouette");
        if miss > 0.5 {
            failures.push(format!("rho {rho}: {mesh:?} leaves a pixel {miss:.3} px inside uncovered"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}
