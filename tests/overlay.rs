//! `illum capture --overlay`: the viewer's panel drawn over a headless capture, under
//! validation with 0 messages. The panel covers the left of the image and nothing else: the
//! rest is the capture without it, byte for byte. A tiled capture refuses it by name.

mod common;

use illum::image::RgbaImage;
use std::path::Path;
use std::process::Command;

fn capture(dir: &Path, name: &str, extra: &[&str]) -> (bool, String) {
    let run = Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(dir)
        .args(["capture", "--frames", "1", "--size", "640x360", "--validation", "--particles", "off", "--out", name])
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
    for (name, extra) in [("plain.png", &[][..]), ("panel.png", &["--overlay"][..])] {
        let (ok, text) = capture(&dir, name, extra);
        assert!(ok && text.contains("0 validation messages"), "{text}");
    }
    let [plain, panel] = ["plain.png", "panel.png"].map(|n| RgbaImage::read_png(&dir.join(n)).expect("png"));
    // The columns the panel changed: a band at the left, and only there.
    let changed: Vec<u32> =
        (0..plain.width).filter(|&x| (0..plain.height).any(|y| plain.pixel(x, y) != panel.pixel(x, y))).collect();
    let right = changed.last().copied().unwrap_or(0);
    assert!(changed.len() as u32 > 150, "the panel is drawn: {} columns changed", changed.len());
    assert_eq!(changed.len() as u32, right + 1, "the changed columns are one band from x = 0");
    assert!(right < plain.width / 2, "the panel keeps to the left: up to x = {right}");
    // Dark panel background over the left edge (egui's dark theme).
    let [r, g, b, _] = panel.pixel(2, plain.height - 3);
    assert!(r < 60 && g < 60 && b < 60, "panel background at the bottom left: {r} {g} {b}");
    let (ok, text) = capture(&dir, "tiled.png", &["--overlay", "--tile", "256"]);
    assert!(!ok && text.contains("--overlay draws the panel on untiled captures only"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
