//! Resident memory stays flat over hundreds of frames: the process's resident set (the
//! driver's heap and its compiled shaders included, which counting the Rust heap does not see)
//! after 300 further frames is within 16 MB of what it was after the first 100, with shadows
//! on — the demo's key light under each model (its default), per-vertex lighting, a point and
//! a spot light's cube and perspective maps — each case's pipelines bound in turn, a frame at a
//! time, as a viewer cycling M binds them.
//!
//! Its own test binary, one test: no other test's threads allocate beside it.

mod common;

use illum::common::settings::{Model, RenderSettings};
use illum::common::shadows::{ShadowMode, ShadowParams};
use illum::scene::graph::Scene;
use illum::scene::{demo, shadow_scenes};

/// The resident set of this process in bytes (`/proc/self/statm`'s second field, in pages).
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm.split_whitespace().nth(1).and_then(|p| p.parse().ok()).expect("statm's resident pages");
    // SAFETY: sysconf has no preconditions.
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as u64
}

/// `frames` frames, one case after another.
fn run(h: &mut common::TestGpu, cases: &mut [(Scene, RenderSettings)], frames: usize) {
    for i in 0..frames {
        let (scene, settings) = &mut cases[i % cases.len()];
        h.capture(scene, settings, 1).expect("render");
    }
}

#[test]
fn shadowed_frames_keep_resident_memory_flat_over_hundreds_of_frames() {
    let Some(mut h) = common::headless(64, 64) else { return };
    let on = |s: RenderSettings| RenderSettings { shadows: ShadowParams { mode: ShadowMode::On, ..s.shadows }, ..s };
    let model = |model| RenderSettings { model, ..RenderSettings::default() };
    let mut per_vertex = model(Model::BlinnPhong);
    per_vertex.bench.per_vertex = true;
    let demo = || demo::demo().expect("demo scene");
    let mut cases = vec![
        (demo(), model(Model::BlinnPhong)),
        (demo(), on(model(Model::Gooch))),
        (demo(), model(Model::Pbr)),
        (demo(), per_vertex),
        (shadow_scenes::point_and_spot(), model(Model::BlinnPhong)),
        (shadow_scenes::point_and_spot(), model(Model::Pbr)),
    ];
    for (scene, settings) in &mut cases {
        scene.update_world();
        let data = illum::render::frame_data::build(scene, settings, ash::vk::Extent2D { width: 64, height: 64 });
        assert!(!data.shadows.layers.is_empty(), "every case casts shadows");
    }
    run(&mut h, &mut cases, 100);
    let after_100 = resident_bytes();
    run(&mut h, &mut cases, 300);
    let after_400 = resident_bytes();
    let grown_mb = (after_400 as f64 - after_100 as f64) / 1e6;
    eprintln!(
        "resident after 100 frames {:.1} MB, after 400 {:.1} MB ({grown_mb:+.1} MB)",
        after_100 as f64 / 1e6,
        after_400 as f64 / 1e6
    );
    assert!(grown_mb < 16.0, "300 frames kept {grown_mb:.1} MB resident");
    common::finish(h);
}
