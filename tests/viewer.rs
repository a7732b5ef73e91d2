//! The interactive viewer end to end, in a real X window (Xvfb in CI) on lavapipe with
//! validation: resize storm with minimize/restore, hotkeys, state persistence across runs,
//! and corrupt state files.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn display_available() -> bool {
    let ok = std::env::var_os("DISPLAY").is_some();
    assert!(ok || !common::in_ci(), "CI=true but no DISPLAY: run the suite under xvfb-run");
    if !ok {
        eprintln!("SKIPPED: no DISPLAY (run under xvfb-run)");
    }
    ok && common::validation_available()
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("viewer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// One viewer at a time: the tests share one X server.
static X_SERVER: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Runs `illum view` with validation; returns (success, stdout, stderr). A run whose X
/// connection was refused (Xvfb busy) is retried, at most twice.
fn view(dir: &Path, frames: u64, script: Option<&str>, extra: &[&str]) -> (bool, String, String) {
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    for _ in 0..2 {
        let result = view_once(dir, frames, script, extra);
        if !result.2.contains("Failed to open connection to X server") {
            return result;
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
    }
    view_once(dir, frames, script, extra)
}

fn view_once(dir: &Path, frames: u64, script: Option<&str>, extra: &[&str]) -> (bool, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_illum"));
    // Screenshots (P) go to the XDG pictures folder: here, the test's own folder.
    cmd.current_dir(dir).env("XDG_PICTURES_DIR", dir).args(["view", "--validation", "--frames", &frames.to_string()]);
    // 320x200 unless the caller gives a size; "--size -" gives none (the saved one applies).
    if !extra.contains(&"--size") {
        cmd.args(["--size", "320x200"]);
    }
    cmd.arg("--state").arg(dir.join("state.json"));
    if let Some(s) = script {
        let path = dir.join("script.json");
        std::fs::write(&path, s).expect("script");
        cmd.arg("--script").arg(path);
    }
    let no_size = extra.windows(2).position(|w| w == ["--size", "-"]);
    for (i, a) in extra.iter().enumerate() {
        if no_size.is_none_or(|at| i != at && i != at + 1) {
            cmd.arg(a);
        }
    }
    let out = cmd.output().expect("run illum view");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn state(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("state.json")).expect("state file written");
    serde_json::from_str(&text).expect("state is JSON")
}

#[test]
fn resize_storm_with_minimize_restore_has_no_validation_messages() {
    if !display_available() {
        return;
    }
    let dir = scratch("storm");
    let mut steps = Vec::new();
    let mut seed: u32 = 7;
    for frame in 1..=200u64 {
        seed = seed.wrapping_mul(1103515245).wrapping_add(12345);
        let w = 48 + (seed >> 16) % 600;
        let h = 48 + (seed >> 4) % 400;
        steps.push(format!(r#"{{"frame": {frame}, "resize": [{w}, {h}]}}"#));
        if frame % 50 == 0 {
            // The same size again: must change nothing.
            steps.push(format!(r#"{{"frame": {frame}, "resize": [{w}, {h}]}}"#));
        }
    }
    steps.push(r#"{"frame": 120, "minimize": true}"#.into());
    steps.push(r#"{"frame": 125, "restore": true}"#.into());
    let script = format!("[{}]", steps.join(","));
    let (ok, stdout, stderr) = view(&dir, 210, Some(&script), &[]);
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("0 validation messages"), "{stdout}\n{stderr}");
    let events: u64 = stdout
        .split(" resize events")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the viewer reports its resize events");
    assert!(events >= 200, "only {events} resize events reached the viewer");
}

#[test]
fn hotkeys_change_the_view_and_quit_saves_it() {
    if !display_available() {
        return;
    }
    let dir = scratch("keys");
    let script = r#"[{"frame": 1, "key": "M"}, {"frame": 2, "key": "C"}, {"frame": 3, "key": "T"},
                     {"frame": 4, "key": "V"}, {"frame": 5, "key": "X"}, {"frame": 6, "key": "P"},
                     {"frame": 7, "key": "X"}, {"frame": 8, "key": "Escape"}]"#;
    let (ok, stdout, stderr) = view(&dir, 1000, Some(script), &[]);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("0 validation messages"), "{stdout}\n{stderr}");
    let s = state(&dir);
    let look = &s["scenes"]["demo"]["look"];
    assert_eq!(look["model"], "gooch");
    assert_eq!(look["contours"], false, "M turns Gooch's contours on, C turns them off");
    assert_eq!(look["wood"], false);
    assert_eq!(look["compare"], true);
    // Analytic → MSAA (4-sample targets, the screenshot taken with them) → SSAA (the G-buffer
    // grows), under validation.
    assert_eq!(s["aa"], "ssaa", "X switches anti-aliasing twice (one setting for every scene)");
    let shots = screenshots(&dir);
    assert_eq!(shots.len(), 1, "P saves one screenshot");
    let shot = illum::image::RgbaImage::read_png(&shots[0]).expect("screenshot PNG");
    assert_eq!((shot.width, shot.height), (320, 200));
    assert!(stdout.contains("illum viewer keys"), "the key map is printed at start");
}

/// B cycles the shadow mode (auto → on → off): the demo's key light's shadows go, and nothing
/// else of the frame changes (particles off, the camera still).
#[test]
fn b_turns_the_shadows_off() {
    if !display_available() {
        return;
    }
    let dir = scratch("shadows");
    let script = r#"[{"frame": 1, "key": "P"}, {"frame": 2, "key": "B"}, {"frame": 3, "key": "B"},
                     {"frame": 4, "key": "P"}, {"frame": 5, "key": "Escape"}]"#;
    let (ok, stdout, stderr) = view(&dir, 1000, Some(script), &["--particles", "off"]);
    assert!(ok && stdout.contains("0 validation messages"), "{stdout}\n{stderr}");
    let shots = screenshots(&dir);
    assert_eq!(shots.len(), 2, "two screenshots: {shots:?}");
    let [on, off] = [&shots[0], &shots[1]].map(|p| illum::image::RgbaImage::read_png(p).expect("screenshot PNG"));
    let changed = on.data.chunks_exact(4).zip(off.data.chunks_exact(4)).filter(|(a, b)| a != b).count();
    assert!(changed > 100, "{changed} pixels changed: the shadows went");
    let brighter = on.data.chunks_exact(4).zip(off.data.chunks_exact(4)).filter(|(a, b)| b[0] > a[0]).count();
    assert!(brighter * 10 > changed * 9, "without shadows nothing gets darker: {brighter} of {changed}");
    // The mode is the view's: saved with it, and back after a restart (the title names it).
    let saved = state(&dir).to_string();
    assert!(saved.contains(r#""shadows":"off""#), "B's mode saved with the view: {saved}");
    let (ok, stdout, stderr) = view(&dir, 3, None, &["--particles", "off"]);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(state(&dir).to_string().contains(r#""shadows":"off""#), "kept across a restart");
}

#[test]
fn camera_survives_a_restart_bit_for_bit() {
    if !display_available() {
        return;
    }
    let dir = scratch("restart");
    let script = r#"[{"frame": 1, "orbit": [0.7, 0.21]}, {"frame": 2, "orbit": [-0.13, 0.05]}]"#;
    let (ok, out, err) = view(&dir, 4, Some(script), &[]);
    assert!(ok, "{out}\n{err}");
    let first = std::fs::read(dir.join("state.json")).expect("state");
    let before = state(&dir);
    assert_ne!(before["scenes"]["demo"]["camera"]["yaw"], 0.0, "the orbit moved the camera");
    // A second session with no input restores and saves the same camera, byte for byte.
    let (ok, out, err) = view(&dir, 3, None, &[]);
    assert!(ok, "{out}\n{err}");
    let second = std::fs::read(dir.join("state.json")).expect("state");
    assert_eq!(String::from_utf8_lossy(&first), String::from_utf8_lossy(&second));
}

/// The window's size is saved with the view state and restored when no --size is given.
#[test]
fn window_size_survives_a_restart() {
    if !display_available() {
        return;
    }
    let dir = scratch("window");
    let (ok, out, err) = view(&dir, 3, None, &["--size", "344x216"]);
    assert!(ok, "{out}\n{err}");
    assert_eq!(state(&dir)["window"]["size"], serde_json::json!([344, 216]));
    let (ok, out, err) = view(&dir, 3, None, &["--size", "-"]);
    assert!(ok, "{out}\n{err}");
    assert_eq!(state(&dir)["window"]["size"], serde_json::json!([344, 216]), "restored, then saved again");
}

#[test]
fn corrupt_state_files_are_kept_aside_and_defaults_used() {
    if !display_available() {
        return;
    }
    let cases = [
        ("garbage", "this is not json"),
        ("truncated", r#"{"version": 1, "camera": {"eye": [0.0, 1.0"#),
        ("wrong-version", r#"{"version": 99, "camera": {}, "view": {}}"#),
        ("nan", r#"{"version": 1, "camera": {"eye": [NaN, 0, 0]}}"#),
        (
            "huge",
            r#"{"version":1,"camera":{"eye":[1e999,0,0],"target":[0,0,0],"up":[0,1,0],"yaw":0,"pitch":0,"fov_y_deg":45,"near":0.1,"far":100},"view":{"model":"gooch","contours":true,"texture":true,"compare":false}}"#,
        ),
    ];
    for (name, text) in cases {
        let dir = scratch(&format!("corrupt-{name}"));
        std::fs::write(dir.join("state.json"), text).unwrap();
        let (ok, out, err) = view(&dir, 2, None, &[]);
        assert!(ok, "{name}: {out}\n{err}");
        assert!(err.contains("kept it as"), "{name}: one clear line expected, got:\n{err}");
        let kept: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".corrupt-"))
            .collect();
        assert_eq!(kept.len(), 1, "{name}: the bad file is kept aside");
        assert_eq!(std::fs::read_to_string(kept[0].path()).unwrap(), text, "{name}: kept unchanged");
        assert_eq!(state(&dir)["version"], 2, "{name}: a fresh valid state is written on quit");
    }
}

/// CPU seconds (user + system) the process has used, from /proc/PID/stat.
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("/proc/PID/stat");
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')').expect("comm") + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().expect("utime") + fields[12].parse::<f64>().expect("stime");
    // SAFETY: sysconf has no preconditions.
    ticks / unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64
}

/// `illum view --validation` at 320x200 in `dir` with its state there and `extra`, its output
/// discarded: a viewer left running for a while.
fn spawn_quiet(dir: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_illum"))
        .current_dir(dir)
        .args(["view", "--validation", "--size", "320x200"])
        .args(extra)
        .arg("--state")
        .arg(dir.join("state.json"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("run illum view")
}

/// With nothing moving, the viewer renders on demand: after its first frames it sleeps in the
/// event loop, measured as CPU time over 2 s of idle.
#[test]
fn an_idle_viewer_sleeps() {
    if !display_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("idle");
    // Running particles are animation: they keep frames coming (turned off here).
    let mut child = spawn_quiet(&dir, &["--particles", "off"]);
    // Start-up (device, pipelines, the first frames) takes a machine-dependent while: measure
    // 2-second windows until one is idle, for at most 12 s; a viewer that keeps rendering
    // never has one.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let mut windows = Vec::new();
    let mut percent = f64::INFINITY;
    for _ in 0..6 {
        if child.try_wait().expect("try_wait").is_some() {
            break;
        }
        let before = cpu_seconds(child.id());
        std::thread::sleep(std::time::Duration::from_secs(2));
        percent = (cpu_seconds(child.id()) - before) / 2.0 * 100.0;
        windows.push(format!("{percent:.2} %"));
        if percent < 2.0 {
            break;
        }
    }
    let running = child.try_wait().expect("try_wait").is_none();
    let _ = child.kill();
    let _ = child.wait();
    assert!(running, "the viewer exited early");
    eprintln!("idle viewer, CPU of one core per 2 s window: {}", windows.join(", "));
    assert!(percent < 2.0, "idle viewer used {percent:.1} % CPU");
}

/// Resident memory of process `pid` in MB (`VmRSS` of /proc/PID/status).
fn resident_mb(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc/PID/status");
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).expect("VmRSS");
    line.split_whitespace().nth(1).and_then(|kb| kb.parse::<f64>().ok()).expect("VmRSS in kB") / 1e3
}

/// The default demo viewer — its key light casting shadows, its particles keeping frames
/// coming — holds its resident memory flat (within 32 MB) over 20 s of rendering.
#[test]
fn the_demo_viewer_keeps_resident_memory_flat() {
    if !display_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("soak");
    let mut child = spawn_quiet(&dir, &[]);
    // Past start-up (device, pipelines, the first frames).
    std::thread::sleep(std::time::Duration::from_secs(6));
    let (before, cpu_before) = (resident_mb(child.id()), cpu_seconds(child.id()));
    std::thread::sleep(std::time::Duration::from_secs(20));
    let running = child.try_wait().expect("try_wait").is_none();
    let (after, cpu_after) = if running { (resident_mb(child.id()), cpu_seconds(child.id())) } else { (0.0, 0.0) };
    let _ = child.kill();
    let _ = child.wait();
    assert!(running, "the viewer exited early");
    eprintln!("demo viewer: resident {before:.1} MB, 20 s later {after:.1} MB, {:.1} s of CPU", cpu_after - cpu_before);
    assert!(cpu_after - cpu_before > 5.0, "the viewer was not rendering: {:.1} s of CPU", cpu_after - cpu_before);
    assert!(after - before < 32.0, "20 s of frames kept {:.1} MB resident", after - before);
}

/// Runs `xdotool` with `args`; its output. Real X requests from another client: resizes go
/// through the X server (racing the viewer's presents), keys through XTEST.
fn xdotool(args: &[&str]) -> String {
    for _ in 0..3 {
        let out = Command::new("xdotool").args(args).output().expect("run xdotool");
        // A busy Xvfb can refuse a connection for a moment: try again, as a user would.
        if !String::from_utf8_lossy(&out.stderr).contains("Can't open display") {
            return String::from_utf8_lossy(&out.stdout).into_owned();
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
    }
    panic!("xdotool could not open the display three times: {args:?}")
}

/// Starts `illum` with `args` in `dir` and finds its X window; a start whose X connection was
/// refused (Xvfb busy) is retried, at most twice.
fn spawn_with_window(dir: &Path, args: &[&std::ffi::OsStr]) -> (std::process::Child, String) {
    for attempt in 0..3 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_illum"))
            .current_dir(dir)
            .env("XDG_PICTURES_DIR", dir)
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("run illum view");
        let pid = child.id().to_string();
        for _ in 0..150 {
            let window = xdotool(&["search", "--pid", &pid]).lines().next().unwrap_or("").to_string();
            if !window.is_empty() {
                return (child, window);
            }
            if child.try_wait().expect("try_wait").is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        let _ = child.kill();
        let out = child.wait_with_output().expect("wait");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(attempt < 2 && stderr.contains("X server"), "the viewer's window never appeared: {stderr}");
        std::thread::sleep(std::time::Duration::from_millis(300));
    }
    unreachable!("three attempts")
}

/// Waits for a viewer from [`spawn_with_window`]: it must exit 0 with 0 validation messages.
/// Returns its stdout and stderr.
fn finish_clean(child: std::process::Child) -> (String, String) {
    let out = child.wait_with_output().expect("wait for the viewer");
    let (stdout, stderr) =
        (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned());
    assert!(out.status.success(), "viewer failed: {stdout}\n{stderr}");
    assert!(stdout.contains("0 validation messages"), "{stdout}\n{stderr}");
    (stdout, stderr)
}

/// The screenshots (P) the viewer wrote into `dir`, oldest first.
fn screenshots(dir: &Path) -> Vec<PathBuf> {
    let mut shots: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("illum-screenshot")))
        .collect();
    shots.sort();
    shots
}

/// assets/scenes/hierarchy.json and the models it loads, copied into `dir` (scenes/, models/):
/// a scene file a test may edit. Returns the scene file's path.
fn copy_hierarchy(dir: &Path) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(dir.join("scenes")).expect("scenes");
    std::fs::create_dir_all(dir.join("models")).expect("models");
    let scene = dir.join("scenes/hierarchy.json");
    std::fs::copy(root.join("assets/scenes/hierarchy.json"), &scene).expect("scene");
    for m in ["torus.obj", "gem.obj"] {
        std::fs::copy(root.join("assets/models").join(m), dir.join("models").join(m)).expect("model");
    }
    scene
}

fn xdotool_available() -> bool {
    // Found on PATH (`xdotool version` would need the display, which a loaded Xvfb can refuse
    // for a moment).
    let path = std::env::var_os("PATH").unwrap_or_default();
    let ok = std::env::split_paths(&path).any(|dir| dir.join("xdotool").is_file());
    assert!(ok || !common::in_ci(), "CI=true but xdotool is missing (.ci/run installs it)");
    if !ok {
        eprintln!("SKIPPED: xdotool is not installed");
    }
    ok
}

/// The issue's user: 60 `xdotool windowsize` requests as fast as X takes them, an unmap and a
/// map, then Escape pressed through XTEST — with `--validation`, the viewer exits 0 with 0
/// messages. A frame whose window changed size after its image was acquired is not presented;
/// a resize that lands during a present is proven by the surface extent (see presenter.rs).
#[test]
fn real_x_resizes_unmaps_and_keys_stay_clean() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("xdotool");
    // Particles on: frames keep coming, so presents overlap the resizes.
    let state = dir.join("state.json");
    let args = ["view", "--validation", "--size", "320x200", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state.as_os_str()]].concat());
    std::thread::sleep(std::time::Duration::from_millis(800));
    for i in 0..60u32 {
        let (w, h) = (300 + (i * 37) % 400, 200 + (i * 53) % 300);
        xdotool(&["windowsize", &window, &w.to_string(), &h.to_string()]);
    }
    xdotool(&["windowunmap", &window]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    xdotool(&["windowmap", &window]);
    std::thread::sleep(std::time::Duration::from_millis(500));
    xdotool(&["windowfocus", "--sync", &window]);
    std::thread::sleep(std::time::Duration::from_millis(200));
    // The shadow mode through a whole cycle (its pipelines and maps made and dropped), by real
    // presses.
    for _ in 0..3 {
        xdotool(&["key", "b"]);
        std::thread::sleep(std::time::Duration::from_millis(150));
    }
    xdotool(&["key", "Escape"]);
    let (stdout, _) = finish_clean(child);
    let summary: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains("frames") || l.contains("validation") || l.contains("Suboptimal"))
        .collect();
    eprintln!("{}", summary.join("\n"));
    assert!(dir.join("state.json").exists(), "Escape (a real key press) saved the state");
}

/// Hot reload: the viewer watches its scene file and the OBJ files it loaded. An edit (the
/// stage's colour) reloads within half a second and shows (screenshots before and after
/// differ); a broken edit keeps the last good scene and names the file and line (on stderr, in
/// the title and in the panel, until mended); touching an OBJ the scene loaded reloads too.
/// Keys are real XTEST presses.
#[test]
fn scene_edits_reload_and_broken_ones_keep_the_last_good_scene() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("reload");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene = copy_hierarchy(&dir);
    let scene_text = std::fs::read_to_string(&scene).expect("hierarchy.json");
    let state = dir.join("state.json");
    let args = ["view", "--validation", "--size", "320x200", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state.as_os_str(), scene.as_os_str()]].concat());
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    pause(1500);
    xdotool(&["windowfocus", "--sync", &window]);
    xdotool(&["key", "p"]);
    pause(800);
    // The first material (the stage) recoloured, written over the file as an editor would.
    let start = scene_text.find("\"base_color\": [").expect("a base_color") + "\"base_color\": [".len();
    let end = start + scene_text[start..].find(']').expect("]");
    let recoloured = format!("{}0.9, 0.1, 0.1{}", &scene_text[..start], &scene_text[end..]);
    std::fs::write(&scene, &recoloured).expect("edit");
    pause(700);
    xdotool(&["key", "p"]);
    pause(800);
    std::fs::write(&scene, "{ \"version\": 1,\n  \"nodes\": [ oops ] }\n").expect("break");
    pause(700);
    std::fs::write(dir.join("models/torus.obj"), std::fs::read(root.join("assets/models/torus.obj")).expect("torus"))
        .expect("touch");
    pause(700);
    // The panel names the error while the file is broken, and no longer once it is mended.
    xdotool(&["key", "F1"]);
    pause(2000);
    xdotool(&["key", "p"]);
    pause(800);
    std::fs::write(&scene, &recoloured).expect("mend");
    pause(700);
    xdotool(&["key", "p"]);
    pause(800);
    xdotool(&["key", "Escape"]);
    let (stdout, stderr) = finish_clean(child);
    assert_eq!(stdout.matches("reloaded").count(), 2, "the edit and the mend reload: {stdout}");
    let failed = stderr.lines().filter(|l| l.contains("reload failed")).collect::<Vec<_>>();
    eprintln!("{}", failed.join("\n"));
    assert!(failed.len() >= 2, "the broken edit and the touched OBJ each tried: {stderr}");
    assert!(failed[0].contains("hierarchy.json:2:"), "the error names file and line: {}", failed[0]);
    let s = screenshots(&dir);
    assert_eq!(s.len(), 4, "four screenshots: {s:?}");
    let shot = |i: usize| illum::image::RgbaImage::read_png(&s[i]).expect("png").data;
    assert_ne!(shot(0), shot(1), "the edit shows on screen");
    assert_ne!(shot(2), shot(3), "the panel's error line goes once the file is mended");
}

/// The panel (F1) with real input: F1 through XTEST shows it (the screenshot changes), and a
/// real click on its "Gooch" button switches the model (the image changes again, and the
/// saved view says so), all with 0 validation messages.
#[test]
fn the_panel_toggles_and_its_controls_change_the_image() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("panel");
    let state = dir.join("state.json");
    let args = ["view", "--validation", "--size", "800x450", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state.as_os_str()]].concat());
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    pause(1500);
    xdotool(&["windowfocus", "--sync", &window]);
    pause(200);
    for step in [&["key", "p"][..], &["key", "F1"], &["key", "p"], &["mousemove", "--window", &window, "113", "35"]] {
        xdotool(step);
        pause(900);
    }
    xdotool(&["click", "1"]);
    pause(900);
    xdotool(&["key", "p"]);
    pause(900);
    xdotool(&["key", "Escape"]);
    finish_clean(child);
    let shots = screenshots(&dir);
    assert_eq!(shots.len(), 3, "three screenshots: {shots:?}");
    let image = |i: usize| illum::image::RgbaImage::read_png(&shots[i]).expect("png").data;
    assert_ne!(image(0), image(1), "F1 shows the panel");
    assert_ne!(image(1), image(2), "the click on Gooch changes the image");
    let saved = std::fs::read_to_string(&state).expect("state");
    assert!(saved.contains("\"gooch\""), "the panel's choice is the view's: {saved}");
}

/// The panel's Save (a real click): the lights and materials go back into the scene file,
/// which still loads, keeps its top-level order and its nodes, and is reloaded from.
#[test]
fn the_panel_saves_into_the_scene_file() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("panel-save");
    std::fs::create_dir_all(dir.join("scenes")).expect("scenes");
    let scene = dir.join("scenes/demo.json");
    let original = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo.json"))
        .expect("demo.json");
    std::fs::write(&scene, &original).expect("scene");
    let state = dir.join("state.json");
    let args = ["view", "--validation", "--size", "800x450", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state.as_os_str(), scene.as_os_str()]].concat());
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    pause(1500);
    xdotool(&["windowfocus", "--sync", &window]);
    pause(200);
    xdotool(&["key", "F1"]);
    // The panel's first frame makes its pipeline and font texture: give a loaded machine time.
    pause(2000);
    // "Save", first on the panel's save row.
    xdotool(&["mousemove", "--window", &window, "24", "35"]);
    pause(300);
    xdotool(&["click", "1"]);
    pause(1200);
    xdotool(&["key", "Escape"]);
    let (stdout, _) = finish_clean(child);
    assert!(stdout.contains(&format!("saved {}", scene.display())), "Save was clicked: {stdout}");
    assert!(stdout.contains("reloaded"), "the saved file is reloaded from: {stdout}");
    let saved = std::fs::read_to_string(&scene).expect("saved scene");
    let loaded = illum::scene::file::load(&scene).expect("the saved file loads");
    assert_eq!(loaded.nodes.len(), illum::scene::demo::demo().expect("demo").nodes.len());
    let keys = |t: &str| -> Vec<String> {
        let v: serde_json::Value = serde_json::from_str(t).expect("json");
        v.as_object().expect("object").keys().cloned().collect()
    };
    assert_eq!(keys(&original), keys(&saved), "the file keeps its field order");
}

/// The node a click selects, as the exact ray caster sees the pixel (`None`: background),
/// when the 5×5 block around it is one node; `None` (not usable) at a silhouette.
/// `panel`: whether the panel is shown (the views then lie beside it).
fn node_at(
    scene: &illum::scene::graph::Scene,
    size: (u32, u32),
    x: u32,
    y: u32,
    panel: bool,
) -> Option<Option<String>> {
    let panel_width = if panel { illum::app::panel::PANEL_WIDTH as u32 } else { 0 };
    let settings = illum::render::RenderSettings { panel_width, ..Default::default() };
    let caster =
        illum::reference::raycast::Caster::new(scene, &settings, ash::vk::Extent2D { width: size.0, height: size.1 });
    let hit = |dx: i32, dy: i32| caster.sample(0, (x as i32 + dx) as f64 + 0.5, (y as i32 + dy) as f64 + 0.5).node;
    let centre = hit(0, 0);
    let uniform = (-2..=2).all(|dy| (-2..=2).all(|dx| hit(dx, dy) == centre));
    uniform.then(|| centre.map(|n| scene.nodes[n].name.clone()))
}

/// Real clicks (XTEST) select the node under the cursor, through the GPU's pick pass: the
/// node the exact ray caster finds at that pixel, or nothing over the background; with the
/// panel shown the selection is named in it. Then the panel's "Save as" (a real click) writes
/// a new scene file next to the old one that loads, and leaves the old one as it was.
#[test]
fn a_click_selects_the_node_under_the_cursor_and_save_as_writes_a_new_file() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("pick");
    std::fs::create_dir_all(dir.join("scenes")).expect("scenes");
    let scene_path = dir.join("scenes/demo.json");
    let original = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo.json"))
        .expect("demo.json");
    std::fs::write(&scene_path, &original).expect("scene");
    let mut scene = illum::scene::file::load(&scene_path).expect("the demo loads");
    // The viewer starts from the scene's camera (no saved state) as its orbit rig holds it.
    let rig = illum::app::rig::CameraRig::from_camera(&scene.camera);
    scene.camera = rig.camera();
    scene.update_world();
    let size = (800, 450);
    // Pixels away from silhouettes: two nodes and the background; the last with the panel
    // shown, in the view beside it.
    let clicks = [(400, 225), (30, 30), (600, 300)];
    let expected: Vec<Option<String>> = (clicks.iter().enumerate())
        .map(|(i, &(x, y))| {
            node_at(&scene, size, x, y, i == 2).unwrap_or_else(|| panic!("({x}, {y}) is at a silhouette"))
        })
        .collect();
    assert!(expected.iter().flatten().count() >= 2 && expected.contains(&None), "{expected:?}");
    let state = dir.join("state.json");
    let args = ["view", "--validation", "--size", "800x450", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state.as_os_str(), scene_path.as_os_str()]].concat());
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    pause(1500);
    xdotool(&["windowfocus", "--sync", &window]);
    pause(200);
    let click = |(x, y): (u32, u32)| {
        xdotool(&["mousemove", "--window", &window, &x.to_string(), &y.to_string()]);
        pause(300);
        xdotool(&["click", "1"]);
        pause(900);
    };
    click(clicks[0]);
    click(clicks[1]);
    xdotool(&["key", "F1"]);
    pause(2000);
    xdotool(&["key", "p"]);
    pause(900);
    click(clicks[2]);
    xdotool(&["key", "p"]);
    pause(900);
    // "Save as", between "Save" and the name field (default name: demo-edited.json).
    click((75, 35));
    // The panel's own strip, off its widgets (its headings, its empty foot): the panel's, so
    // the selection stays.
    for at in [(20, 440), (150, 200), (45, 150), (45, 171), (45, 192)] {
        click(at);
    }
    xdotool(&["key", "Escape"]);
    let (stdout, _) = finish_clean(child);
    let said: Vec<&str> = stdout.lines().filter(|l| l.starts_with("selected ")).collect();
    let wanted: Vec<String> = expected
        .iter()
        .map(|e| match e {
            Some(name) => format!("selected node {name:?}"),
            None => "selected nothing (background)".to_string(),
        })
        .collect();
    assert_eq!(said.len(), 3, "three clicks in the views, three selections, none from the panel's: {stdout}");
    for (line, want) in said.iter().zip(&wanted) {
        assert!(line.starts_with(want.as_str()), "{line:?} should be {want:?}");
    }
    let copy = dir.join("scenes/demo-edited.json");
    assert!(stdout.contains(&format!("saved as {}", copy.display())), "Save as was clicked: {stdout}");
    illum::scene::file::load(&copy).expect("the new file loads");
    assert_eq!(std::fs::read_to_string(&scene_path).expect("scene"), original, "the old file is untouched");
    // The panel names the selection: the last click changed the panel's pixels, and only
    // those (a click does not move the camera).
    let shots = screenshots(&dir);
    assert_eq!(shots.len(), 2, "{shots:?}");
    let [before, after] = [0, 1].map(|i| illum::image::RgbaImage::read_png(&shots[i]).expect("png"));
    let differ =
        |x0: u32, x1: u32| (0..before.height).any(|y| (x0..x1).any(|x| before.pixel(x, y) != after.pixel(x, y)));
    assert!(differ(0, 300), "the panel shows the selection");
    assert!(!differ(300, before.width), "a click does not move the camera");
}

/// Each scene keeps its own view: a scene file orbited with a real mouse drag (XTEST) and
/// switched to Gooch, then a bare OBJ opened with no input, then the scene file again. The
/// state holds both, the scene file's camera and model come back as they were left, and the
/// OBJ has its own framing and the default model.
#[test]
fn two_scenes_keep_their_own_views() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("two-scenes");
    let scene = copy_hierarchy(&dir);
    let obj = dir.join("models/torus.obj");
    let state_file = dir.join("state.json");
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    let args = ["view", "--validation", "--size", "320x200", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let open_with = |state_file: &Path, path: &Path, input: &dyn Fn(&str)| {
        let (child, window) =
            spawn_with_window(&dir, &[&args[..], &[state_file.as_os_str(), path.as_os_str()]].concat());
        pause(1500);
        xdotool(&["windowfocus", "--sync", &window]);
        input(&window);
        xdotool(&["key", "Escape"]);
        finish_clean(child);
    };
    let open = |path: &Path, input: &dyn Fn(&str)| open_with(&state_file, path, input);
    open(&scene, &|window| {
        // A left drag orbits: press, move 80 px, release (real motion events).
        xdotool(&["mousemove", "--window", window, "100", "100"]);
        xdotool(&["mousedown", "1"]);
        for _ in 0..8 {
            xdotool(&["mousemove_relative", "--", "10", "3"]);
            pause(30);
        }
        xdotool(&["mouseup", "1"]);
        pause(300);
        xdotool(&["key", "m"]);
        pause(300);
    });
    let key_of = |p: &Path| std::fs::canonicalize(p).expect("canonical").display().to_string();
    let (scene_key, obj_key) = (key_of(&scene), key_of(&obj));
    let first = state(&dir)["scenes"][&scene_key].clone();
    assert_eq!(first["look"]["model"], "gooch", "M switched the scene file's model: {first}");
    open(&obj, &|_| pause(300));
    open(&scene, &|_| pause(300));
    let s = state(&dir);
    let (again, torus) = (&s["scenes"][&scene_key], &s["scenes"][&obj_key]);
    eprintln!("scene file: {again}\nbare OBJ: {torus}");
    assert_eq!(*again, first, "the scene file's camera and view come back as they were left");
    assert_eq!(torus["look"]["model"], "blinn-phong", "the OBJ does not take the other scene's model");
    assert_eq!(torus["look"]["wood"], false, "a bare OBJ starts in its neutral material");
    assert_ne!(torus["camera"], first["camera"], "the OBJ has its own camera");
    // The scene's own camera, as a first session with no input saves it.
    let fresh = dir.join("fresh-state.json");
    open_with(&fresh, &scene, &|_| pause(300));
    let text = std::fs::read_to_string(&fresh).expect("fresh state");
    let home: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_ne!(home["scenes"][&scene_key]["camera"], first["camera"], "the drag orbited the scene file's camera");
}

/// A bare OBJ's up axis is kept with its view: opened with `--up z`, the scene's saved look
/// says so; opened again without it, the model is loaded turned the same way (and says so).
#[test]
fn a_bare_objs_up_axis_is_saved_with_its_view() {
    if !display_available() {
        return;
    }
    let dir = scratch("up-axis");
    let obj = dir.join("torus.obj");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/torus.obj"), &obj).expect("copy");
    let path = obj.to_str().expect("UTF-8 path");
    let (ok, out, err) = view(&dir, 2, None, &["--up", "z", path]);
    assert!(ok && (out.clone() + &err).contains("0 validation messages"), "{out}\n{err}");
    let key = std::fs::canonicalize(&obj).expect("canonical").display().to_string();
    let look = state(&dir)["scenes"][&key]["look"].clone();
    assert_eq!(look["up"], "z", "the scene's look keeps the axis: {look}");
    let (ok, out, err) = view(&dir, 2, None, &[path]);
    assert!(ok && out.contains("up axis z (saved with its view)"), "{out}\n{err}");
    assert_eq!(state(&dir)["scenes"][&key]["look"]["up"], "z");
    let (ok, out, err) = view(&dir, 2, None, &["--up", "y", path]);
    assert!(ok && !out.contains("up axis"), "{out}\n{err}");
    assert!(state(&dir)["scenes"][&key]["look"].get("up").is_none(), "y, the default, is not written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The viewer makes the pipelines of the views a key reaches (every AA method among them)
/// between frames: once it is idle, and while particles keep frames running, X (real key
/// events) switches to MSAA with no frame waiting for pipelines compiled on demand.
#[test]
fn the_first_switch_to_msaa_compiles_nothing() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    // Idle (particles off), and with particles running, frames never stopping: the pipelines
    // are made between frames then.
    for particles in ["off", "on"] {
        let dir = scratch(&format!("warm-{particles}"));
        let args = ["view", "--validation", "--size", "320x200", "--particles", particles, "--aa", "analytic"];
        let state_file = dir.join("state.json");
        let args: Vec<&std::ffi::OsStr> = args
            .iter()
            .map(std::ffi::OsStr::new)
            .chain([std::ffi::OsStr::new("--state"), state_file.as_os_str()])
            .collect();
        let (child, window) = spawn_with_window(&dir, &args);
        if particles == "off" {
            // Idle: the start-up and the pipelines made ahead are done (as in
            // an_idle_viewer_sleeps).
            for _ in 0..10 {
                let before = cpu_seconds(child.id());
                std::thread::sleep(std::time::Duration::from_millis(1500));
                if (cpu_seconds(child.id()) - before) / 1.5 < 0.02 {
                    break;
                }
            }
        } else {
            // A user's pause before the first key.
            std::thread::sleep(std::time::Duration::from_secs(8));
        }
        xdotool(&["windowfocus", "--sync", &window]);
        xdotool(&["key", "x"]);
        std::thread::sleep(std::time::Duration::from_millis(800));
        xdotool(&["key", "Escape"]);
        let (stdout, stderr) = finish_clean(child);
        assert!(stdout.contains("pipelines ahead for the views a key reaches"), "{particles}: {stdout}\n{stderr}");
        assert!(!stdout.contains("compiled on demand"), "particles {particles}: the switch waited: {stdout}");
        // With particles the X server shares the cores with a busy viewer and may take the
        // key for held (its auto-repeat then reaches winit as a second press): one switch or
        // two, never a stall.
        let aa = state(&dir)["aa"].as_str().unwrap_or("").to_string();
        let expected: &[&str] = if particles == "off" { &["msaa"] } else { &["msaa", "ssaa"] };
        assert!(expected.contains(&aa.as_str()), "X switched to MSAA, not {aa}: {stdout}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Orbiting follows the cursor, as in Blender and three.js' OrbitControls: a real left drag
/// (XTEST) to the right moves the camera to its left (the scene turns right), a drag down moves
/// it up (the scene's top tips towards the viewer); with `invert_orbit` in the state file (the
/// panel's "invert orbit") a drag right moves it right.
#[test]
fn orbiting_follows_the_cursor_unless_inverted() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("orbit-direction");
    let state_file = dir.join("state.json");
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    let args = ["view", "--validation", "--size", "320x200", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    // The demo's saved camera after dragging by (dx, dy) pixels from `before` (a state text, or
    // none: the scene's own camera).
    let drag = |before: Option<&str>, (dx, dy): (i32, i32)| -> (glam::DVec3, glam::DVec3) {
        match before {
            Some(text) => std::fs::write(&state_file, text).expect("state"),
            None => {
                let _ = std::fs::remove_file(&state_file);
            }
        }
        let (child, window) = spawn_with_window(&dir, &[&args[..], &[state_file.as_os_str()]].concat());
        pause(1500);
        xdotool(&["windowfocus", "--sync", &window]);
        xdotool(&["mousemove", "--window", &window, "160", "100"]);
        xdotool(&["mousedown", "1"]);
        for _ in 0..8 {
            xdotool(&["mousemove_relative", "--", &(dx / 8).to_string(), &(dy / 8).to_string()]);
            pause(30);
        }
        xdotool(&["mouseup", "1"]);
        pause(300);
        xdotool(&["key", "Escape"]);
        finish_clean(child);
        let camera = &state(&dir)["scenes"]["demo"]["camera"];
        let v = |key: &str| {
            glam::DVec3::new(
                camera[key][0].as_f64().unwrap(),
                camera[key][1].as_f64().unwrap(),
                camera[key][2].as_f64().unwrap(),
            )
        };
        (v("eye"), v("target"))
    };
    let (home, target) = drag(None, (0, 0));
    let forward = (target - home).normalize();
    let right = forward.cross(glam::DVec3::Y).normalize();
    let (after_right, _) = drag(None, (80, 0));
    let (after_down, _) = drag(None, (0, 48));
    let inverted = {
        let mut s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&state_file).expect("state")).expect("JSON");
        s["scenes"] = serde_json::json!({});
        s["invert_orbit"] = serde_json::json!(true);
        s.to_string()
    };
    let (inverted_right, _) = drag(Some(&inverted), (80, 0));
    eprintln!("home {home}, dragged right {after_right}, down {after_down}, inverted right {inverted_right}");
    assert!((after_right - home).dot(right) < -0.05, "a drag right moves the camera left");
    assert!(after_down.y - home.y > 0.05, "a drag down moves the camera up");
    assert!((inverted_right - home).dot(right) > 0.05, "inverted, a drag right moves the camera right");
    assert_eq!(state(&dir)["invert_orbit"], true, "the choice is kept");
}

/// A binary glTF in the viewer, driven as a person drives it (XTEST keys and a real drag):
/// M switches the model, V side by side, a drag orbits, Escape saves — under validation, exit
/// 0 with no message, and the state keeps the file's own view (Gooch, side by side).
#[test]
fn a_gltf_scene_is_viewed_with_real_input_and_its_view_kept() {
    if !display_available() || !xdotool_available() {
        return;
    }
    let _one = X_SERVER.lock().unwrap_or_else(|p| p.into_inner());
    let dir = scratch("gltf-viewer");
    let model = dir.join("CesiumMan.glb");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/gltf/CesiumMan.glb"), &model).expect("copy");
    let state_file = dir.join("state.json");
    let args = ["view", "--validation", "--size", "480x270", "--particles", "off", "--state"].map(std::ffi::OsStr::new);
    let (child, window) = spawn_with_window(&dir, &[&args[..], &[state_file.as_os_str(), model.as_os_str()]].concat());
    let pause = |ms| std::thread::sleep(std::time::Duration::from_millis(ms));
    pause(1500);
    xdotool(&["windowfocus", "--sync", &window]);
    xdotool(&["mousemove", "--window", &window, "240", "135"]);
    xdotool(&["mousedown", "1"]);
    for _ in 0..6 {
        xdotool(&["mousemove_relative", "--", "12", "2"]);
        pause(30);
    }
    xdotool(&["mouseup", "1"]);
    pause(300);
    for key in ["m", "v"] {
        xdotool(&["key", key]);
        pause(400);
    }
    xdotool(&["key", "Escape"]);
    let (_, stderr) = finish_clean(child);
    assert!(stderr.contains("bind pose"), "the skin is noted: {stderr}");
    let key = std::fs::canonicalize(&model).expect("canonical").display().to_string();
    let look = state(&dir)["scenes"][&key]["look"].clone();
    assert_eq!((look["model"].as_str(), look["compare"].as_bool()), (Some("gooch"), Some(true)), "{look}");
}
