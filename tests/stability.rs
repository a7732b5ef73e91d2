//! Stability where methods fail: each case renders on the GPU under validation and is
//! compared with the f64 reference. Every frame: no NaN/Inf pixel (shown as magenta), and the
//! default methods stay within their bounds (mean <= 1/255, p99 <= 4/255 inside silhouettes,
//! contour F1 >= 0.95). Where a weaker variant fails, the test shows that failure next to the
//! default's success.

mod common;

use glam::{DQuat, DVec3};
use illum::accuracy::{evaluate, Accuracy};
use illum::common::settings::{ContourDetector, Model, RenderSettings};
use illum::scene::demo;
use illum::scene::graph::{Scene, Shape, Transform};
use illum::scene::light::{Light, LightKind};
use illum::scene::mesh::MeshData;

const W: u32 = 320;
const H: u32 = 180;

fn within_bounds(a: &Accuracy, contours: bool) -> bool {
    a.non_finite_px == 0 && a.colour.mean <= 1.0 && a.colour.p99 <= 4.0 && (!contours || a.contour_f1 >= 0.95)
}

fn report(name: &str, a: &Accuracy) {
    eprintln!(
        "{name:<28} mean {:.3}/255 p99 {:.0}/255 max {:.0}/255 ({} px) contour F1 {:.3} ({} ref px, {} gpu px) non-finite {}",
        a.colour.mean, a.colour.p99, a.colour.max, a.colour.pixels, a.contour_f1, a.reference_contour_px, a.gpu_contour_px, a.non_finite_px
    );
}

/// Every model with contours on, on a modified analytic scene, under its lights alone (the
/// environment's split sum has its own error, tests/environment.rs; the sweep below keeps it
/// on and checks it stays finite).
fn check_case(h: &mut illum::render::headless::Headless, name: &str, scene: &mut Scene, failures: &mut Vec<String>) {
    for model in Model::ALL {
        let environment = illum::common::environment::Environment::Off;
        let settings = common::with_detector(RenderSettings {
            model,
            contours: Some(true),
            environment,
            ..RenderSettings::default()
        });
        let (acc, gpu, reference) = evaluate(h, scene, &settings).expect("render");
        let label = format!("{name} ({})", model.name());
        report(&label, &acc);
        if !within_bounds(&acc, true) {
            let at = common::write_failure(
                &format!("stability-{name}-{}", model.name()).replace(' ', "_"),
                &gpu,
                &reference.image,
            );
            failures.push(format!("{label}: {acc:?} (images at {at}-*.png)"));
        }
    }
}

fn set_scale(scene: &mut Scene, node: usize, scale: f64) {
    let mut t = *scene.nodes[node].local();
    t.scale = DVec3::splat(scale);
    scene.set_local(node, t);
    scene.update_world();
}

#[test]
fn failure_modes_stay_finite_and_accurate() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut failures = Vec::new();
    let base = demo::analytic();
    type Edit = Box<dyn Fn(&mut Scene)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "light behind surface",
            Box::new(|s| {
                s.lights =
                    vec![Light { kind: LightKind::Directional, vector: DVec3::new(0.2, -1.0, 0.1), ..Light::default() }]
            }),
        ),
        (
            "l = -v",
            Box::new(|s| {
                let v = (s.camera.target - s.camera.eye).normalize();
                s.lights = vec![Light { kind: LightKind::Directional, vector: v, ..Light::default() }];
            }),
        ),
        ("shininess 0", Box::new(|s| s.materials.iter_mut().for_each(|m| m.shininess = 0.0))),
        ("shininess 10000", Box::new(|s| s.materials.iter_mut().for_each(|m| m.shininess = 10_000.0))),
        (
            "grazing view",
            Box::new(|s| {
                s.camera.eye = DVec3::new(3.9, 0.03, 0.3);
                s.camera.target = DVec3::new(-3.0, 0.0, 0.0);
            }),
        ),
        (
            "1e6 from the origin",
            Box::new(|s| {
                let offset = DVec3::new(1.0e6, 0.0, -1.0e6);
                for i in 0..s.nodes.len() {
                    if s.nodes[i].parent.is_none() {
                        let mut t = *s.nodes[i].local();
                        t.translation += offset;
                        s.set_local(i, t);
                    }
                }
                s.camera.eye += offset;
                s.camera.target += offset;
                for l in &mut s.lights {
                    if l.kind == LightKind::Point {
                        l.vector += offset;
                    }
                }
                s.update_world();
            }),
        ),
        ("near 1e-4", Box::new(|s| s.camera.near = 1e-4)),
        (
            "far/near 1e7",
            Box::new(|s| {
                s.camera.near = 1e-3;
                s.camera.far = 1e4;
            }),
        ),
        ("scale 0", Box::new(|s| set_scale(s, 1, 0.0))),
        ("scale -1", Box::new(|s| set_scale(s, 1, -1.0))),
        ("scale 1e-8", Box::new(|s| set_scale(s, 1, 1e-8))),
        ("scale 1e8", Box::new(|s| set_scale(s, 1, 1e8))),
        ("fov 1", Box::new(|s| s.camera.fov_y_deg = 1.0)),
        ("fov 179", Box::new(|s| s.camera.fov_y_deg = 179.0)),
    ];
    for (name, edit) in &cases {
        let mut scene = base.clone();
        edit(&mut scene);
        check_case(&mut h, name, &mut scene, &mut failures);
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

#[test]
fn degenerate_triangles_render_no_nan() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    // Zero-area triangles straight into the scene, bypassing the OBJ loader that drops them.
    let v = |x: f32, y: f32, z: f32| [x, y, z, 0.0, 0.0, 0.0];
    let mesh = MeshData::new(
        vec![
            v(0.0, 0.5, 0.5),
            v(0.0, 0.5, 0.5),
            v(0.0, 0.5, 0.5),
            v(-1.0, 0.2, 0.8),
            v(1.0, 0.2, 0.8),
            v(0.0, 1.4, 0.8),
        ],
        vec![0, 1, 2, 0, 0, 0, 3, 4, 4, 3, 4, 5],
    );
    scene.meshes.push(mesh);
    scene.add(
        None,
        "degenerate",
        Transform { rotation: DQuat::IDENTITY, ..Transform::default() },
        Some(Shape::Mesh(0)),
        1,
    );
    scene.update_world();
    for model in Model::ALL {
        let settings =
            common::with_detector(RenderSettings { model, contours: Some(true), ..RenderSettings::default() });
        let (image, _) = h.capture(&mut scene, &settings, 1).expect("capture");
        assert_eq!(illum::accuracy::non_finite_pixels(&image), 0, "{}", model.name());
    }
    common::finish(h);
}

/// Standard-Z depth loses precision far from the camera when far/near is large; the relative
/// 1/z detector then fires on planes. Reversed-Z keeps it clean. The scene is the analytic one
/// seen from 200x further with a 200x narrower view (same framing).
#[test]
fn standard_z_contours_fail_where_reversed_z_does_not() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    let c = scene.camera;
    scene.camera.eye = c.target + (c.eye - c.target) * 200.0;
    scene.camera.fov_y_deg = 2.0 * ((c.fov_y_deg.to_radians() * 0.5).tan() / 200.0).atan().to_degrees();
    scene.camera.near = 1e-3;
    scene.camera.far = 1e4;
    let mut results = Vec::new();
    for reversed_z in [true, false] {
        let settings =
            common::with_detector(RenderSettings { model: Model::Gooch, reversed_z, ..RenderSettings::default() });
        let (acc, _, _) = evaluate(&mut h, &mut scene, &settings).expect("render");
        report(if reversed_z { "far/near 1e7, reversed-Z" } else { "far/near 1e7, standard Z" }, &acc);
        results.push(acc);
    }
    assert!(within_bounds(&results[0], true), "the default (reversed-Z) must hold: {:?}", results[0]);
    assert!(
        results[1].contour_f1 < results[0].contour_f1 - 0.05,
        "standard Z was expected to fail here: {:?}",
        results[1]
    );
    common::finish(h);
}

/// The absolute-depth detector fires on a plane seen at a grazing angle; the default does not.
#[test]
fn absolute_depth_contours_fire_on_grazing_planes() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    scene.camera.eye = DVec3::new(3.9, 0.15, 0.3);
    scene.camera.target = DVec3::new(-3.0, 0.0, 0.0);
    let default = common::with_detector(RenderSettings { model: Model::Gooch, ..RenderSettings::default() });
    let mut absolute = default.clone();
    absolute.contour.detector = ContourDetector::AbsoluteDepth;
    let (a, _, _) = evaluate(&mut h, &mut scene, &default).expect("render");
    let (b, _, _) = evaluate(&mut h, &mut scene, &absolute).expect("render");
    report("grazing, depth+normal", &a);
    report("grazing, absolute depth", &b);
    assert!(within_bounds(&a, true), "{a:?}");
    assert!(b.gpu_contour_px > a.gpu_contour_px * 2, "the absolute detector was expected to over-fire: {b:?}");
    common::finish(h);
}

/// A camera moved in tiny steps changes the lines smoothly: no step changes the image-space
/// detector's contour pixel count, or the object-space lines' total coverage (their pixels'
/// fractions of the way to the line colour, in pixels), by more than 3% + 10 px.
#[test]
fn contours_are_temporally_stable() {
    let Some(mut h) = common::headless(W, H) else { return };
    let line = [0u8, 0, 0];
    let geometry = RenderSettings { model: Model::Gooch, ..RenderSettings::default() };
    for settings in [common::with_detector(geometry.clone()), geometry] {
        let mut scene = demo::analytic();
        let off = RenderSettings { contours: Some(false), ..settings.clone() };
        let mut counts = Vec::new();
        for step in 0..24 {
            let angle = step as f64 * 2e-3;
            let e = demo::analytic().camera.eye - scene.camera.target;
            scene.camera.eye = scene.camera.target + DQuat::from_rotation_y(angle) * e;
            let (on, _) = h.capture(&mut scene, &settings, 1).expect("capture");
            let (no, _) = h.capture(&mut scene, &off, 1).expect("capture");
            counts.push(match settings.contour.detector {
                ContourDetector::Geometry => illum::accuracy::line_coverage(&on, &no, line).round() as i64,
                _ => illum::accuracy::contour_pixels(&on, &no, line).iter().filter(|&&c| c).count() as i64,
            });
        }
        let worst = counts.windows(2).map(|w| (w[1] - w[0]).abs()).max().unwrap_or(0);
        let what = format!("{:?}", settings.contour.detector);
        eprintln!("{what}: line pixels over 24 steps of 2e-3 rad: {counts:?}; largest step change {worst}");
        for w in counts.windows(2) {
            let bound = (w[0] as f64 * 0.03 + 10.0) as i64;
            assert!((w[1] - w[0]).abs() <= bound, "{what}: lines jumped {} -> {} (bound {bound})", w[0], w[1]);
        }
    }
    common::finish(h);
}
