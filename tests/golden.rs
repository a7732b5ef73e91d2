//! Golden images of the built-in demo scene in every model × texture × contour combination
//! (and the side-by-side comparison), of scene files, OBJ models and glTF scenes, captured
//! headless on lavapipe under validation.
//!
//! Tolerance: at most 0.1% of channel values may differ from the golden by more than 2/255,
//! and none by more than 48/255 (lavapipe's rasterization is deterministic; the slack absorbs
//! LLVM version differences in transcendental functions). A missing golden fails. Goldens are
//! written only by `ILLUM_BLESS=1 cargo test --release --test golden`, never in CI.

mod common;

use illum::common::settings::{Model, RenderSettings};
use illum::image::RgbaImage;
use illum::scene::demo;
use std::path::PathBuf;

const W: u32 = 320;
const H: u32 = 180;

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(format!("{name}.png"))
}

/// (channels over 2/255, largest difference)
fn compare(a: &RgbaImage, b: &RgbaImage) -> (usize, u8) {
    let mut over = 0;
    let mut max = 0;
    for (i, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
        if i % 4 == 3 {
            continue;
        }
        let d = x.abs_diff(*y);
        over += (d > 2) as usize;
        max = max.max(d);
    }
    (over, max)
}

fn bless() -> bool {
    let bless = std::env::var("ILLUM_BLESS").is_ok_and(|v| v == "1");
    assert!(!(bless && common::in_ci()), "goldens are never written in CI");
    bless
}

/// Captures each case and compares it with its golden; returns the failures.
fn check(
    h: &mut illum::render::headless::Headless,
    scene: &mut illum::scene::Scene,
    cases: &[(String, RenderSettings)],
) -> Vec<String> {
    let bless = bless();
    let mut failures = Vec::new();
    let allowed = (W * H * 3) as usize / 1000;
    for (name, settings) in cases {
        let (image, _) = h.capture(scene, settings, 1).expect("capture");
        let path = golden_path(name);
        if bless {
            image.write_png(&path).expect("write golden");
            continue;
        }
        let golden = match RgbaImage::read_png(&path) {
            Ok(g) => g,
            Err(e) => {
                failures.push(format!("{name}: missing golden ({e}); bless with ILLUM_BLESS=1 outside CI"));
                let _ = common::write_failure(name, &image, &RgbaImage::new(W, H));
                continue;
            }
        };
        assert_eq!((golden.width, golden.height), (W, H), "{name}: golden size");
        let (over, max) = compare(&image, &golden);
        eprintln!("{name}: {over} channel values over 2/255 (allowed {allowed}), max difference {max}/255");
        if over > allowed || max > 48 {
            let at = common::write_failure(name, &image, &golden);
            failures.push(format!("{name}: {over} values over 2/255, max {max} (images at {at}-*.png)"));
        }
    }
    failures
}

#[test]
fn scene_files_match_goldens() {
    let Some(mut h) = common::headless(W, H) else { return };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // A three-level hierarchy with OBJ meshes, then a bare OBJ on the default stage.
    // The shared public models (tests/models/) too, as a user brings them.
    for (file, name) in [
        ("assets/scenes/hierarchy.json", "hierarchy"),
        ("assets/models/torus.obj", "bare-obj-torus"),
        ("tests/models/teapot.obj", "model-teapot"),
        ("tests/models/fandisk.obj", "model-fandisk"),
        ("tests/models/cow.obj", "model-cow"),
        // glTF scenes: Sascha Willems' and a Khronos sample (binary, textured), side by side too.
        ("tests/models/gltf/treasure_smooth.gltf", "gltf-treasure"),
        ("tests/models/gltf/samplebuilding.gltf", "gltf-samplebuilding"),
        ("tests/models/gltf/CesiumMan.glb", "gltf-cesiumman"),
    ] {
        let mut scene = illum::scene::staging::load(Some(&root.join(file))).expect("scene loads");
        let mut cases: Vec<(String, RenderSettings)> = Model::ALL
            .iter()
            .map(|&model| (format!("{name}-{}", model.name()), RenderSettings { model, ..RenderSettings::default() }))
            .collect();
        if name.starts_with("gltf-") {
            cases.push((format!("{name}-compare"), RenderSettings { compare: true, ..RenderSettings::default() }));
        }
        let failures = check(&mut h, &mut scene, &cases);
        assert!(failures.is_empty(), "{failures:#?}");
    }
    common::finish(h);
}

#[test]
fn demo_scene_matches_goldens() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::demo().expect("demo scene");
    let mut cases = Vec::new();
    for model in Model::ALL {
        for texture in [false, true] {
            for contours in [false, true] {
                let name = format!(
                    "demo-{}-{}-{}",
                    model.name(),
                    if texture { "wood" } else { "plain" },
                    if contours { "contours" } else { "nocontours" }
                );
                cases.push((
                    name,
                    RenderSettings { model, wood: texture, contours: Some(contours), ..RenderSettings::default() },
                ));
            }
        }
    }
    cases.push(("demo-compare".to_string(), RenderSettings { compare: true, ..RenderSettings::default() }));
    let failures = check(&mut h, &mut scene, &cases);
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}
