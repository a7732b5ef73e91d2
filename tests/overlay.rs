//! `illum capture --overlay`: the viewer's panel beside the views of a headless capture, under
//! validation with 0 messages. The panel covers the left of the image and the views take the
//! rest: it is, byte for byte, a capture of the remaining width. A tiled capture refuses it by
//! name.

mod common;

use illum::image::RgbaImage;
use std::path::Path;
use std::process::Command;

fn capture(dir: &Path, name: &str, extra: &[&str]) -> (bool, String) {
    capture_sized(dir, name, "640x360", extra)
}

fn capture_sized(dir: &Path, name: &str, size: &str, extra: &[&str]) -> (bool, String) {
    let run = Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(dir)
        .args(["capture", "--frames", "1", "--size", size, "--validation", "--particles", "off", "--out", name])
        .args(extra)
        .env("ILLUM_PIPELINE_CACHE", "off")
        .output()
        .expect("run illum capture");
    let text = String::from_utf8_lossy(&run.stderr).into_owned() + &String::from_utf8_lossy(&run.stdout);
    (run.status.success(), text)
}

#[test]
fn the_panel_draws_over_a_capture_and_nowhere_else() {
    if !common::validation_available() {
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("overlay-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    // Without shadows: a filtered shadow outline follows the cascades' fit to the view's
    // float framing, which the two frames reach by different sums.
    let (ok, text) = capture(&dir, "panel.png", &["--overlay", "--shadows", "off"]);
    assert!(ok && text.contains("0 validation messages"), "{text}");
    let covered: u32 = text
        .split("the panel covers ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("capture says how much the panel covers");
    assert!((200..400).contains(&covered), "the panel covers {covered} px");
    // The views beside the panel: the frame of the width it leaves, byte for byte, with the
    // view framed for its own aspect (`common::view::framed_fov_deg`: its vertical field
    // opened just enough that the scene still fits across it).
    let Some(mut h) = common::headless(640 - covered, 360) else { return };
    let mut scene = illum::scene::staging::load(None).expect("demo");
    let full = illum::common::view::Extent { width: 640, height: 360 };
    let reach = illum::common::view::content_reach(&scene, &scene.camera.sanitized(), full);
    scene.camera.fov_y_deg =
        illum::common::view::framed_fov_deg(scene.camera.fov_y_deg, Some(reach), 640, 640 - covered);
    let shadows =
        illum::common::shadows::ShadowParams { mode: illum::common::shadows::ShadowMode::Off, ..Default::default() };
    let settings = illum::render::RenderSettings { particle_time: None, shadows, ..Default::default() };
    let (narrow, _) = h.capture(&mut scene, &settings, 1).expect("the narrow frame");
    let panel = RgbaImage::read_png(&dir.join("panel.png")).expect("png");
    let differing = (0..narrow.height)
        .flat_map(|y| (0..narrow.width).map(move |x| (x, y)))
        .filter(|&(x, y)| panel.pixel(x + covered, y).iter().zip(narrow.pixel(x, y)).any(|(a, b)| a.abs_diff(b) > 1))
        .count();
    eprintln!("the panel covers {covered} px; {differing} of the views' pixels differ by more than 1/255");
    assert!(differing * 1000 < (narrow.width * narrow.height) as usize, "{differing} pixels of the views differ");
    common::finish(h);
    // Dark panel background over the left edge (egui's dark theme).
    let [r, g, b, _] = panel.pixel(2, panel.height - 3);
    assert!(r < 60 && g < 60 && b < 60, "panel background at the bottom left: {r} {g} {b}");
    let (ok, text) = capture(&dir, "tiled.png", &["--overlay", "--tile", "256"]);
    assert!(!ok && text.contains("--overlay draws the panel on untiled captures only"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Side by side, each view is labelled with its model at its top left (the overlay's pass):
/// a `--compare` capture differs from the same frame without labels only in a box at each
/// view's corner, and there in enough pixels to be text.
#[test]
fn side_by_side_views_are_labelled() {
    if !common::validation_available() {
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("labels-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let (ok, text) = capture(&dir, "compare.png", &["--compare"]);
    assert!(ok && text.contains("0 validation messages"), "{text}");
    let labelled = RgbaImage::read_png(&dir.join("compare.png")).expect("png");
    let Some(mut h) = common::headless(640, 360) else { return };
    let mut scene = illum::scene::staging::load(None).expect("demo");
    let settings = illum::render::RenderSettings { particle_time: None, compare: true, ..Default::default() };
    let (plain, _) = h.capture(&mut scene, &settings, 1).expect("the frame without labels");
    common::finish(h);
    // A label's box: from its view's corner (a view per model, a third of the width each),
    // under 180 × 40 px.
    let view_of = |x: u32| (x / (plain.width / 3)).min(2) as usize;
    let in_box = |x: u32, y: u32| y < 40 && x - view_of(x) as u32 * (plain.width / 3) < 180;
    let (mut inside, mut outside) = ([0usize; 3], 0usize);
    for y in 0..plain.height {
        for x in 0..plain.width {
            if labelled.pixel(x, y).iter().zip(plain.pixel(x, y)).any(|(a, b)| a.abs_diff(b) > 1) {
                match in_box(x, y) {
                    true => inside[view_of(x)] += 1,
                    false => outside += 1,
                }
            }
        }
    }
    eprintln!("label pixels: {inside:?} in the views' corners, {outside} elsewhere");
    assert!(inside.iter().all(|&n| n > 300), "each view labelled: {inside:?}");
    assert_eq!(outside, 0, "labels only in the corners");
    let _ = std::fs::remove_dir_all(&dir);
}
