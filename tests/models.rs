//! Real models from elsewhere (tests/models/, sources in SOURCES.md), as users bring them.
//! Fandisk, the classic sharp-feature CAD part, has no normals in its file: with crease-angle
//! normals its creases stay hard and the contour pass draws them under Gooch; smoothed across
//! every edge (a crease angle of 180°, what illum did before) they mostly vanish.

mod common;

use illum::accuracy::contour_pixels;
use illum::render::settings::{Model, RenderSettings};
use std::path::PathBuf;

#[test]
fn fandisk_keeps_its_creases_under_gooch() {
    let Some(mut h) = common::headless(320, 240) else { return };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models/fandisk.obj");
    assert!(path.is_file(), "tests/models/fandisk.obj");
    let on = RenderSettings { model: Model::Gooch, contours: Some(true), ..RenderSettings::default() };
    let off = RenderSettings { contours: Some(false), ..on.clone() };
    let mut counts = Vec::new();
    let folder = path.parent().expect("folder");
    for crease in [35.0, 180.0] {
        // A three-quarter view from above, where the part's chamfers and steps face the camera.
        let json = format!(
            r#"{{"version": 1, "camera": {{"eye": [4.0, 3.5, 6.0], "target": [0, 0, 0], "fov_y_deg": 40}},
                 "materials": [{{"name": "part", "base_color": [0.7, 0.7, 0.72]}}],
                 "nodes": [{{"name": "holder", "rotation_deg": [0, 35, 0], "children": [{{"name": "fandisk",
                   "translation": [-2.41, -15.23, 1.34], "material": "part",
                   "shape": {{"obj": {{"path": "fandisk.obj", "crease_angle_deg": {crease}}}}}}}]}}]}}"#
        );
        let mut scene = illum::scene::file::parse(&json, "fandisk.json", Some(folder)).expect("fandisk loads");
        let vertices = scene.meshes[0].vertices.len();
        let (with, _) = h.capture(&mut scene, &on, 1).expect("capture");
        let (without, _) = h.capture(&mut scene, &off, 1).expect("capture");
        let lines = contour_pixels(&with, &without, [0, 0, 0]).iter().filter(|&&c| c).count();
        eprintln!("fandisk, crease angle {crease}°: {vertices} vertices, {lines} contour pixels");
        counts.push((vertices, lines));
    }
    let ((creased_v, creased), (smooth_v, smooth)) = (counts[0], counts[1]);
    assert!(creased_v > smooth_v, "creases split vertices ({creased_v} vs {smooth_v})");
    assert!(creased as f64 > smooth as f64 * 1.3, "creases draw lines: {creased} vs {smooth} contour pixels");
    common::finish(h);
}
