//! The bench's windowed row: the demo in a real window (where a display exists), as users
//! see it — `illum view --frames N` in mailbox mode, its median frame time (CPU wall time from
//! frame to frame, present included) and GPU time, next to the headless numbers.

use std::path::Path;
use std::time::Duration;

/// The demo scene with its emitter at `slots` particles, all alive within 1/20 s, written to
/// a file in `dir` for the viewer (its path).
pub fn particle_demo(dir: &Path, slots: u32) -> Result<std::path::PathBuf, String> {
    let mut json: serde_json::Value =
        serde_json::from_str(crate::scene::demo::DEMO_JSON).map_err(|e| format!("demo scene: {e}"))?;
    let emitter = json.pointer_mut("/emitters/0").ok_or("the demo scene has no emitter")?;
    emitter["max_count"] = slots.into();
    emitter["rate"] = (slots as f64 * 20.0).into();
    let path = dir.join(format!("illum-bench-demo-{slots}-particles-{}.json", std::process::id()));
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    crate::files::write_file(&path, text.as_bytes())?;
    Ok(path)
}

/// (median frame ms, GPU median ms) of `frames` windowed frames of the demo (or `scene`) at
/// `width` × `height`, the viewer given `flags` besides, or why there is none.
pub fn measure(
    width: u32,
    height: u32,
    frames: u32,
    scene: Option<&Path>,
    flags: &[&str],
) -> Result<(f64, Option<f64>), String> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err("no display".into());
    }
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let state = std::env::temp_dir().join(format!("illum-bench-window-{}.json", std::process::id()));
    let output = std::process::Command::new(exe)
        .arg("view")
        .args(scene)
        .args(["--present-mode", "mailbox", "--frames", &frames.to_string()])
        .args(flags)
        .args(["--size", &format!("{width}x{height}"), "--state"])
        .arg(&state)
        .output()
        .map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(&state);
    std::thread::sleep(Duration::from_millis(100));
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        return Err(format!("the viewer failed: {}", String::from_utf8_lossy(&output.stderr).trim()));
    }
    let after = |key: &str| -> Option<f64> {
        let at = stdout.find(key)? + key.len();
        stdout[at..].split_whitespace().next()?.parse().ok()
    };
    let frame = after("median frame time ").ok_or_else(|| format!("no frame times in: {stdout}"))?;
    Ok((frame, after("GPU median ")))
}
