//! Shared test harness: Vulkan availability (CI fails instead of skipping), validated headless
//! setups, and image comparisons that write -actual / -expected / -difference PNGs.
#![allow(dead_code)]

use ash::vk;
use illum::gpu::{Instance, InstanceDesc};
use illum::image::{difference_image, RgbaImage};
use illum::render::headless::Headless;
use std::ops::{Deref, DerefMut};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// One Vulkan setup at a time per test process. Mesa 22.3's lavapipe (Debian 12) can crash
/// when several threads bring up devices at once (a CI run died with a call through a null
/// pointer, `segfault at 0 ip 0`, in a test thread creating its device beside two others);
/// the application itself only ever makes one device, so the tests take turns.
static VULKAN: Mutex<()> = Mutex::new(());

fn vulkan_turn() -> MutexGuard<'static, ()> {
    // A test that panicked while holding it has already failed; the next may go on.
    VULKAN.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A headless setup that holds this process's Vulkan turn until dropped (after the setup).
pub struct TestGpu {
    headless: Headless,
    _turn: MutexGuard<'static, ()>,
}

impl Deref for TestGpu {
    type Target = Headless;
    fn deref(&self) -> &Headless {
        &self.headless
    }
}

impl DerefMut for TestGpu {
    fn deref_mut(&mut self) -> &mut Headless {
        &mut self.headless
    }
}

pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// A validated headless setup on lavapipe, or `None` (test skipped, said loudly) when this
/// machine has no Vulkan driver or validation layer. In CI that is a failure, never a skip.
pub fn headless(width: u32, height: u32) -> Option<TestGpu> {
    headless_made(width, height, Headless::new)
}

/// As [`headless`], its output image treated as one that takes no copies: frames draw their
/// background instead of copying it in.
pub fn headless_drawing_background(width: u32, height: u32) -> Option<TestGpu> {
    headless_made(width, height, Headless::drawing_background)
}

fn headless_made(
    width: u32,
    height: u32,
    make: fn(vk::Extent2D, bool, Option<String>) -> illum::gpu::GpuResult<Headless>,
) -> Option<TestGpu> {
    let extent = vk::Extent2D { width, height };
    let turn = vulkan_turn();
    match make(extent, true, std::env::var("ILLUM_TEST_DEVICE").ok()) {
        Ok(h) => {
            if in_ci() {
                assert!(
                    h.device.is_cpu() && h.device.name.contains("llvmpipe"),
                    "CI must run on lavapipe, got {}",
                    h.device.name
                );
            }
            Some(TestGpu { headless: h, _turn: turn })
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
pub fn finish(gpu: TestGpu) {
    let TestGpu { headless: h, _turn } = gpu;
    let canary = h.instance.canary();
    drop(h);
    let n = canary.count();
    assert_eq!(n, 0, "{n} validation messages: {:#?}", canary.messages());
}

/// Validation is required: whether an instance with the layer can be made at all (made and
/// dropped within this process's Vulkan turn).
pub fn validation_available() -> bool {
    let _turn = vulkan_turn();
    match Instance::new(&InstanceDesc { validation: true, extensions: Vec::new() }) {
        Ok(i) => i.validation,
        Err(e) => {
            assert!(!in_ci(), "CI=true but the validation layer is unavailable: {e}");
            eprintln!("SKIPPED: {e}");
            false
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

/// Runs `f` (which brings up Vulkan itself, e.g. a tiled capture) in this process's Vulkan turn.
pub fn with_vulkan<T>(f: impl FnOnce() -> T) -> T {
    let _turn = vulkan_turn();
    f()
}

/// Runs `illum ARGS` in `dir` and measures it: (exit success, stderr, seconds, peak resident MB).
pub fn measured_run(dir: &Path, args: &[&str]) -> (bool, String, f64, f64) {
    let err_path = dir.join(format!("stderr-{}.txt", args.join("_").replace('/', "_")));
    let err = std::fs::File::create(&err_path).expect("stderr file");
    let started = std::time::Instant::now();
    #[allow(clippy::zombie_processes)] // reaped by wait4 below, which also gives its peak memory
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(dir)
        .args(args)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(err)
        .spawn()
        .expect("spawn illum");
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid out-parameter; wait4 reaps only this child.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `child.id()` is our unreaped child; status and usage point at live locals.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let seconds = started.elapsed().as_secs_f64();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let ok = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    (ok, stderr, seconds, usage.ru_maxrss as f64 / 1024.0)
}

/// Makes a FIFO (named pipe) at `path`: an input no repository can hold.
pub fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).expect("path without NUL");
    // SAFETY: a NUL-terminated path and a mode.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo {}", path.display());
}

/// `settings` with the image-space contour detector, the one the f64 reference draws its
/// lines with (`reference::contour`): what a test that judges lines against the reference
/// renders. Object-space lines, the default, are judged against their own truth
/// (tests/lines.rs) and the exact feature curves (tests/models.rs).
pub fn with_detector(mut settings: illum::common::settings::RenderSettings) -> illum::common::settings::RenderSettings {
    settings.contour.detector = illum::common::settings::ContourDetector::DepthNormal;
    settings
}
