//! A 10,000-node scene (a grid of spheres under 100 row nodes) renders correctly: every
//! sphere is drawn where its centre projects, under validation with 0 messages.

mod common;

use glam::{DVec3, DVec4};
use illum::render::settings::RenderSettings;
use illum::scene::camera::Camera;
use illum::scene::graph::{Scene, Shape, Tessellation, Transform};
use illum::scene::light::Light;
use illum::scene::material::Material;

fn grid(n: usize) -> Scene {
    let mut s = Scene {
        camera: Camera { eye: DVec3::new(0.0, 80.0, 0.01), target: DVec3::ZERO, up: DVec3::NEG_Z, fov_y_deg: 60.0, near: 1.0, far: 200.0 },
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
            s.add(Some(parent), &format!("ball {row},{col}"), Transform::at(DVec3::new(x, 0.0, 0.0)), Some(shape), (row + col) % 2);
            count += 1;
        }
    }
    s.update_world();
    s
}

#[test]
fn ten_thousand_nodes_render_where_they_should() {
    let (w, h) = (1280u32, 720u32);
    let Some(mut headless) = common::headless(w, h) else { return };
    let mut scene = grid(10_000);
    let settings = RenderSettings { texture: false, ..RenderSettings::default() };
    let (image, reports) = headless.capture(&mut scene, &settings, 2).expect("capture");
    assert_eq!(reports.last().unwrap().draws, 10_000);
    let aspect = w as f64 / h as f64;
    let (camera, _) = scene.camera.sanitized();
    let view_proj = camera.projection(aspect, true) * camera.view();
    let background = illum::reference::shading::to_srgb8(DVec3::from(settings.background_top));
    let mut checked = 0;
    for node in scene.nodes.iter().filter(|n| n.shape.is_some()) {
        let c = node.world().w_axis;
        let clip = view_proj * DVec4::new(c.x, c.y + 0.4, c.z, 1.0);
        let (x, y) = ((clip.x / clip.w + 1.0) * 0.5 * w as f64, (clip.y / clip.w + 1.0) * 0.5 * h as f64);
        if x < 1.0 || y < 1.0 || x >= w as f64 - 1.0 || y >= h as f64 - 1.0 {
            continue;
        }
        let p = image.pixel(x as u32, y as u32);
        let gray = p[0].abs_diff(p[1]) < 8 && p[1].abs_diff(p[2]) < 8;
        assert!(!gray && p[..3] != background[..3], "{} missing at ({x:.0}, {y:.0}): {p:?}", node.name);
        checked += 1;
    }
    assert!(checked >= 5_000, "only {checked} spheres fall inside the frame");
    common::finish(headless);
}

#[test]
fn cpu_cost_per_node_is_measured() {
    // Reports (does not assert) the per-frame CPU cost of building and recording.
    let Some(mut headless) = common::headless(320, 180) else { return };
    for n in [1usize, 100, 1_000, 10_000] {
        let mut scene = grid(n);
        let (_, reports) = headless.capture(&mut scene, &RenderSettings::default(), 6).expect("capture");
        let r = &reports[1..];
        let build = r.iter().map(|r| r.cpu_build_ms).sum::<f64>() / r.len() as f64;
        let record = r.iter().map(|r| r.cpu_record_ms).sum::<f64>() / r.len() as f64;
        eprintln!("{n:>6} nodes: build {build:.3} ms, upload+record {record:.3} ms, {:.3} us/node", (build + record) * 1e3 / n as f64);
        assert_eq!(reports[0].draws, n);
    }
    common::finish(headless);
}
