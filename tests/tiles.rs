//! Tiled captures (images larger than a memory budget, rendered tile by tile and streamed to
//! PNG) against the untiled frame at a size both can do: the same image but for a few
//! contour pixels at the detector's threshold, no seam along any tile border, under
//! validation; and a large tiled capture measured to stay within a memory bound.

mod common;

use illum::common::settings::{Model, RenderSettings};
use illum::image::RgbaImage;
use illum::render::tiled;
use illum::scene::demo;
use std::path::PathBuf;

const W: u32 = 333; // odd sizes: the last tiles are partial and the render origins clamp
const H: u32 = 201;
const TILE: u32 = 64;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("tiles-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Differing pixels along the worst tile border (the two pixel lines either side of it): a
/// seam would fill one.
fn worst_border(diff: &[(u32, u32)]) -> usize {
    let borders = |size: u32| (TILE..size).step_by(TILE as usize);
    let vertical = borders(W).map(|b| diff.iter().filter(|(x, _)| *x + 1 == b || *x == b).count());
    let horizontal = borders(H).map(|b| diff.iter().filter(|(_, y)| *y + 1 == b || *y == b).count());
    vertical.chain(horizontal).max().unwrap_or(0)
}

#[test]
fn tiled_captures_match_the_untiled_frame_without_seams() {
    let Some(mut h) = common::headless(W, H) else { return };
    let dir = scratch("match");
    let mut wide = RenderSettings { model: Model::Gooch, ..RenderSettings::default() };
    wide.contour.width = 3;
    let cases = [
        ("blinn-phong", RenderSettings::default()),
        ("gooch-wide-lines", wide),
        ("compare", RenderSettings { compare: true, ..RenderSettings::default() }),
    ];
    let mut untiled = Vec::new();
    for (name, settings) in &cases {
        let mut scene = demo::demo().expect("demo");
        untiled.push((name, settings.clone(), h.capture(&mut scene, settings, 1).expect("capture").0));
    }
    common::finish(h);
    let mut failures = Vec::new();
    for (name, settings, expected) in untiled {
        let mut scene = demo::demo().expect("demo");
        let out = dir.join(format!("{name}.png"));
        let extent = ash::vk::Extent2D { width: W, height: H };
        let report = common::with_vulkan(|| tiled::capture(&mut scene, &settings, extent, TILE, true, None, &out))
            .expect("tiled capture");
        assert_eq!(report.validation_messages, 0, "{name}: validation messages");
        let actual = RgbaImage::read_png(&out).expect("tiled PNG");
        let diff: Vec<(u32, u32)> = (0..W * H)
            .filter(|&i| {
                let k = i as usize * 4;
                actual.data[k..k + 3] != expected.data[k..k + 3]
            })
            .map(|i| (i % W, i / W))
            .collect();
        let seam = worst_border(&diff);
        eprintln!(
            "{name}: {} tiles, {} of {} pixels differ, worst border line {seam}",
            report.tiles,
            diff.len(),
            W * H
        );
        // Measured: 3-9 pixels differ (contour tests at their threshold, as the cropped
        // projection rounds depth differently), at most 3 on one border. With margins too
        // small for 3 px lines (2 px), 60 pixels differ, 14 of them on one border.
        if diff.len() > (W * H) as usize / 2000 || seam > 6 {
            let at = common::write_failure(&format!("tiles-{name}"), &actual, &expected);
            failures.push(format!("{name}: {} pixels differ, {seam} on one border (images at {at}-*.png)", diff.len()));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A 4096 x 4096 capture in 512-pixel tiles, through the binary, measured: the tiles bound
/// the memory (an untiled frame of this size holds about 600 MB of attachments; 1.2 GB at 8192²).
#[test]
fn a_large_tiled_capture_stays_within_its_memory_bound() {
    if !common::validation_available() {
        return;
    }
    let dir = scratch("large");
    let out = dir.join("large.png");
    let (ok, stderr, seconds, mb) = common::measured_run(
        &dir,
        &["capture", "--size", "4096x4096", "--tile", "512", "--frames", "1", "--out", out.to_str().expect("path")],
    );
    eprintln!("4096x4096 in 512 tiles: {seconds:.1} s, {mb:.0} MB resident\n{stderr}");
    assert!(ok, "{stderr}");
    // The tiles' bound, and the demo's shadow maps beside them (2048² texels × 4 cascades ×
    // 4 bytes: 64 MB, whatever the image's size).
    assert!(mb < 470.0, "{mb:.0} MB resident");
    let image = RgbaImage::read_png(&out).expect("PNG");
    assert_eq!((image.width, image.height), (4096, 4096));
}
