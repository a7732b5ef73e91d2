//! Contour lines judged pixel by pixel, as the shading is: Gooch's default view of the demo
//! and two meshes (fandisk, the scanned Stanford bunny) at 384×216 against the lines' own
//! truth — the same frame at 8× the size with 8× wider lines, one sample per pixel,
//! box-filtered in linear light (`accuracy::line_truth`) — over the pixels a line reaches in
//! that truth: object-space lines (the default) within a mean of 6/255, and below the
//! image-space detector's error.

mod common;

use illum::accuracy::{line_error, line_truth};
use illum::common::settings::{ContourDetector, Model, RenderSettings};
use illum::image::RgbaImage;
use std::path::PathBuf;

const SIZE: (u32, u32) = (384, 216);
const FACTOR: u32 = 8;

fn scene(name: &str) -> illum::scene::graph::Scene {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    match name {
        "demo" => illum::scene::demo::demo().expect("demo"),
        _ => illum::scene::staging::load(Some(&dir.join(format!("{name}.obj")))).expect("model loads"),
    }
}

fn settings(detector: ContourDetector) -> RenderSettings {
    let mut s = RenderSettings { model: Model::Gooch, ..RenderSettings::default() };
    s.contour.detector = detector;
    s
}

#[test]
fn lines_meet_their_truth() {
    let names = ["demo", "fandisk", "stanford-bunny"];
    let detectors = [ContourDetector::Geometry, ContourDetector::DepthNormal];
    // The frames first, then the truths: one Vulkan device at a time.
    let Some(mut h) = common::headless(SIZE.0, SIZE.1) else { return };
    let mut frames: Vec<Vec<RgbaImage>> = Vec::new();
    for name in names {
        let mut scene = scene(name);
        frames.push(detectors.iter().map(|&d| h.capture(&mut scene, &settings(d), 1).expect("render").0).collect());
    }
    common::finish(h);
    let Some(mut big) = common::headless(SIZE.0 * FACTOR, SIZE.1 * FACTOR) else { return };
    let mut failures = Vec::new();
    for (name, images) in names.iter().zip(&frames) {
        let mut scene = scene(name);
        let mut errors = Vec::new();
        for (&detector, image) in detectors.iter().zip(images) {
            let truth = line_truth(&mut big, &mut scene, &settings(detector), FACTOR).expect("truth");
            let e = line_error(image, &truth);
            eprintln!("{name}, {detector:?}: {} line px, mean {:.2}, p99 {:.0} (/255)", e.pixels, e.mean, e.p99);
            if detector == ContourDetector::Geometry && (e.mean > 6.0 || e.pixels < 500) {
                let at = common::write_failure(&format!("lines-{name}"), image, &truth.image);
                failures.push(format!("{name}: {} line px, mean {:.2} (images at {at}-*.png)", e.pixels, e.mean));
            }
            errors.push(e.mean);
        }
        if errors[0] >= errors[1] {
            failures
                .push(format!("{name}: object-space lines {:.2} not under the detector's {:.2}", errors[0], errors[1]));
        }
        if std::env::var_os("ILLUM_LINES_DUMP").is_some() {
            let dir = common::artifacts_dir();
            images[0].write_png(&dir.join(format!("lines-{name}-gpu.png"))).expect("write");
            let truth = line_truth(&mut big, &mut scene, &settings(detectors[0]), FACTOR).expect("truth");
            truth.image.write_png(&dir.join(format!("lines-{name}-truth.png"))).expect("write");
        }
    }
    common::finish(big);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A flat relief lying on the stage floor (a heightfield whose base, half its area, is at
/// its lowest height; written with z up and turned like a scan with `--up z`): no pixel inside
/// its silhouette shows the floor (the floor lies `FLOOR_GAP` below it, not in its plane), and
/// under Gooch its outline against the floor is drawn.
#[test]
fn a_flat_model_on_the_floor_neither_z_fights_nor_loses_its_outline() {
    use illum::scene::staging::{load_with, ObjOptions};
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("flat-relief.obj");
    let n = 48;
    let mut obj = String::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64 * 2.0 - 1.0, j as f64 / n as f64 * 2.0 - 1.0);
            let z = 0.06 * ((3.0 * x).sin() * (3.0 * y).cos()).max(0.0);
            obj.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = |i: usize, j: usize| j * (n + 1) + i + 1;
            obj.push_str(&format!("f {} {} {} {}\n", v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)));
        }
    }
    std::fs::write(&path, obj).expect("write the relief");
    let options = ObjOptions { up: illum::scene::up::Up::Z, ..Default::default() };
    let mut scene = load_with(Some(&path), options).expect("the relief loads");
    let Some(mut h) = common::headless(SIZE.0, SIZE.1) else { return };
    let on = RenderSettings { model: Model::Gooch, particle_time: None, ..RenderSettings::default() };
    let plain = RenderSettings { contours: Some(false), ..on.clone() };
    let show = |scene: &mut illum::scene::graph::Scene, name: &str, visible: bool| {
        for node in scene.nodes.iter_mut().filter(|n| n.name == name) {
            node.visible = visible;
        }
    };
    let (lined, _) = h.capture(&mut scene, &on, 1).expect("render");
    let (model_and_floor, _) = h.capture(&mut scene, &plain, 1).expect("render");
    show(&mut scene, "model", false);
    let (floor_only, _) = h.capture(&mut scene, &plain, 1).expect("render");
    show(&mut scene, "model", true);
    show(&mut scene, "floor", false);
    let (model_only, _) = h.capture(&mut scene, &plain, 1).expect("render");
    show(&mut scene, "model", false);
    let (nothing, _) = h.capture(&mut scene, &plain, 1).expect("render");
    common::finish(h);
    let (w, hgt) = (SIZE.0 as i64, SIZE.1 as i64);
    let px = |img: &RgbaImage, x: i64, y: i64| img.pixel(x as u32, y as u32);
    let near = |a: [u8; 4], b: [u8; 4]| (0..3).all(|c| a[c].abs_diff(b[c]) <= 2);
    let covered = |x: i64, y: i64| !near(px(&model_only, x, y), px(&nothing, x, y));
    let inside = |x: i64, y: i64| {
        (-2..=2).all(|dy| {
            (-2..=2).all(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0 && ny >= 0 && nx < w && ny < hgt && covered(nx, ny)
            })
        })
    };
    let (mut interior, mut floor_coloured, mut rim, mut rim_lined) = (0, 0, 0, 0);
    for y in 0..hgt {
        for x in 0..w {
            if inside(x, y) {
                interior += 1;
                floor_coloured += near(px(&model_and_floor, x, y), px(&floor_only, x, y)) as usize;
            }
            // The outline: covered pixels with an uncovered 4-neighbour.
            let edge = covered(x, y)
                && [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                    let (nx, ny) = (x + dx, y + dy);
                    nx >= 0 && ny >= 0 && nx < w && ny < hgt && !covered(nx, ny)
                });
            if edge {
                rim += 1;
                // A line there darkens the pixel or one beside it.
                let darker = |x: i64, y: i64| {
                    let (a, b) = (px(&lined, x, y), px(&model_and_floor, x, y));
                    (0..3).map(|c| b[c] as i32 - a[c] as i32).sum::<i32>() > 60
                };
                rim_lined += (-1..=1).any(|d| darker(x + d, y) || darker(x, y + d)) as usize;
            }
        }
    }
    eprintln!("{interior} interior px, {floor_coloured} floor-coloured; {rim} outline px, {rim_lined} lined");
    assert!(interior > 2000, "the relief fills the view: {interior} px");
    assert_eq!(floor_coloured, 0, "floor-coloured pixels inside the relief's silhouette");
    assert!(rim_lined * 10 >= rim * 9, "its outline against the floor is drawn: {rim_lined} of {rim} px");
}
