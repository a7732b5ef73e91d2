//! A scene reloaded with a rewritten OBJ frees the meshes it replaces: 40 versions of a torus
//! growing from 2,500 to 22,000 vertices, each loaded as the viewer's hot reload loads it and
//! rendered for a few frames, leave one loaded mesh on the GPU and resident memory within
//! 10 % of what one load of the largest version took.

mod common;

use illum::common::settings::RenderSettings;
use std::fmt::Write;
use std::path::PathBuf;

/// A torus of `n` × `n` quads as OBJ text (no normals: they are made, as for a scan).
fn torus(n: usize) -> String {
    let mut text = String::new();
    for i in 0..n {
        for j in 0..n {
            let (u, v) = (i as f64 / n as f64 * std::f64::consts::TAU, j as f64 / n as f64 * std::f64::consts::TAU);
            let r = 1.0 + 0.35 * v.cos();
            let _ = writeln!(text, "v {:.6} {:.6} {:.6}", r * u.cos(), 0.35 * v.sin(), r * u.sin());
        }
    }
    for i in 0..n {
        for j in 0..n {
            let at = |a: usize, b: usize| (a % n) * n + (b % n) + 1;
            let _ = writeln!(text, "f {} {} {} {}", at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    text
}

/// This process's resident memory in bytes (Linux `/proc/self/statm`).
fn resident() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("statm");
    let pages: u64 = statm.split_whitespace().nth(1).and_then(|p| p.parse().ok()).expect("resident pages");
    pages * 4096
}

#[test]
fn reloading_a_rewritten_obj_frees_what_it_replaces() {
    let Some(mut h) = common::headless(160, 90) else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join("model.obj");
    let settings = RenderSettings { particle_time: None, ..RenderSettings::default() };
    let load = |h: &mut common::TestGpu, n: usize| {
        std::fs::write(&path, torus(n)).expect("write the OBJ");
        let mut scene = illum::scene::staging::load(Some(&path)).expect("load");
        h.capture(&mut scene, &settings, 3).expect("render");
    };
    // A first small load (the driver's lazily made state: compiled shaders, its allocator's
    // first blocks, which a fresh clone's first run measured as growth), one load of the
    // largest version (148 × 148: 21,904 vertices), then the 40 rewrites.
    load(&mut h, 50);
    load(&mut h, 148);
    let (first, meshes_first) = (resident(), h.renderer.resident_meshes());
    for version in 0..40 {
        load(&mut h, 50 + version * 98 / 39);
    }
    let (last, meshes_last) = (resident(), h.renderer.resident_meshes());
    eprintln!(
        "resident {:.1} MB after one load, {:.1} MB after 40 reloads; meshes on the GPU {meshes_first} -> {meshes_last}",
        first as f64 / 1e6,
        last as f64 / 1e6
    );
    assert_eq!(meshes_last, meshes_first, "the old versions' meshes stay on the GPU");
    assert!((last as f64) < first as f64 * 1.10, "resident memory grew {first} -> {last}");
    common::finish(h);
}
