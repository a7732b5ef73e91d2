//! Shared test harness: Vulkan availability (CI fails instead of skipping), validated headless
//! setups, and image comparisons that write -actual / -expected / -difference PNGs.
#![allow(dead_code)]

use ash::vk;
use illum::gpu::{Instance, InstanceDesc};
use illum::image::{difference_image, RgbaImage};
use illum::render::headless::Headless;
use std::path::PathBuf;

pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// A validated headless setup on lavapipe, or `None` (test skipped, said loudly) when this
/// machine has no Vulkan driver or validation layer. In CI that is a failure, never a skip.
pub fn headless(width: u32, height: u32) -> Option<Headless> {
    let extent = vk::Extent2D { width, height };
    match Headless::new(extent, true, std::env::var("ILLUM_TEST_DEVICE").ok()) {
        Ok(h) => {
            if in_ci() {
                assert!(h.device.is_cpu() && h.device.name.contains("llvmpipe"), "CI must run on lavapipe, got {}", h.device.name);
            }
            Some(h)
        }
        Err(e) => {
            assert!(!in_ci(), "CI=true but Vulkan with validation is unavailable: {e}");
            eprintln!("SKIPPED: Vulkan with the validation layer is unavailable here: {e}");
            None
        }
    }
}

/// Asserts that the instance behind `h` saw no validation message, after tearing it down so
/// that leak reports at destruction count too.
pub fn finish(h: Headless) {
    let canary = h.instance.canary();
    drop(h);
    let n = canary.count();
    assert_eq!(n, 0, "{n} validation messages: {:#?}", canary.messages());
}

/// Validation is required: checks that an instance with the layer can be made at all.
pub fn validation_instance() -> Option<Instance> {
    match Instance::new(&InstanceDesc { validation: true, extensions: Vec::new() }) {
        Ok(i) => Some(i),
        Err(e) => {
            assert!(!in_ci(), "CI=true but the validation layer is unavailable: {e}");
            eprintln!("SKIPPED: {e}");
            None
        }
    }
}

pub fn artifacts_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("image-failures");
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// Writes `<name>-actual.png`, `<name>-expected.png` and `<name>-difference.png` and returns
/// where they went (called when a comparison fails).
pub fn write_failure(name: &str, actual: &RgbaImage, expected: &RgbaImage) -> String {
    let dir = artifacts_dir();
    let _ = actual.write_png(&dir.join(format!("{name}-actual.png")));
    let _ = expected.write_png(&dir.join(format!("{name}-expected.png")));
    let _ = difference_image(actual, expected).write_png(&dir.join(format!("{name}-difference.png")));
    dir.join(name).display().to_string()
}
