//! A 10,000-node scene (a grid of spheres under 100 row nodes) renders correctly: every
//! sphere is drawn where its centre projects, the ones outside the view are culled, the rest
//! drawn by a few instanced calls, under validation with 0 messages.

mod common;

use glam::{DVec3, DVec4};
use illum::common::settings::RenderSettings;

#[test]
fn ten_thousand_nodes_render_where_they_should() {
    let (w, h) = (1280u32, 720u32);
    let Some(mut headless) = common::headless(w, h) else { return };
    let mut scene = illum::scene::demo::grid(10_000);
    let settings = RenderSettings { wood: false, ..RenderSettings::default() };
    let (image, reports) = headless.capture(&mut scene, &settings, 2).expect("capture");
    let last = reports.last().unwrap();
    assert_eq!(last.draws + last.culled, 10_000);
    // The grid is wider than a 16:9 view: its outer columns are culled.
    assert!(last.culled > 0 && last.draws > 9_000, "{} drawn, {} culled", last.draws, last.culled);
    // Instanced: the spheres share one mesh and two pipeline classes at most (culled both
    // ways or not): a handful of calls, not one per node.
    assert!(last.draw_calls <= 4, "{} draws in {} calls", last.draws, last.draw_calls);
    let aspect = w as f64 / h as f64;
    let camera = scene.camera.sanitized();
    let view_proj = camera.projection(aspect, true) * camera.view();
    let background = illum::common::color::to_srgb8(DVec3::from(settings.background_top));
    let mut checked = 0;
    for node in scene.nodes.iter().filter(|n| n.shape.is_some()) {
        let c = node.world().w_axis;
        let clip = view_proj * DVec4::new(c.x, c.y + 0.4, c.z, 1.0);
        let (x, y) = ((clip.x / clip.w + 1.0) * 0.5 * w as f64, (clip.y / clip.w + 1.0) * 0.5 * h as f64);
        if x < 1.0 || y < 1.0 || x >= w as f64 - 1.0 || y >= h as f64 - 1.0 {
            continue;
        }
        let p = image.pixel(x as u32, y as u32);
        let gray = p[0].abs_diff(p[1]) < 8 && p[1].abs_diff(p[2]) < 8;
        assert!(!gray && p[..3] != background[..3], "{} missing at ({x:.0}, {y:.0}): {p:?}", node.name);
        checked += 1;
    }
    assert!(checked >= 5_000, "only {checked} spheres fall inside the frame");
    common::finish(headless);
}

#[test]
fn cpu_cost_per_node_is_measured() {
    // Reports (does not assert) the per-frame CPU cost of building and recording.
    let Some(mut headless) = common::headless(320, 180) else { return };
    for n in [1usize, 100, 1_000, 10_000] {
        let mut scene = illum::scene::demo::grid(n);
        let (_, reports) = headless.capture(&mut scene, &RenderSettings::default(), 6).expect("capture");
        let r = &reports[1..];
        let build = r.iter().map(|r| r.cpu_build_ms).sum::<f64>() / r.len() as f64;
        let record = r.iter().map(|r| r.cpu_record_ms).sum::<f64>() / r.len() as f64;
        let thread = r.iter().map(|r| r.cpu_build_thread_ms + r.cpu_record_thread_ms).sum::<f64>() / r.len() as f64;
        eprintln!(
            "{n:>6} nodes: build {build:.3} ms, upload+record {record:.3} ms, {:.3} us/node ({:.3} as thread CPU time)",
            (build + record) * 1e3 / n as f64,
            thread * 1e3 / n as f64
        );
        // The thread's CPU time is part of the wall time it ran in (both clocks' resolution
        // is far below these spans).
        assert!(thread <= (build + record) * 1.05 + 0.05, "thread CPU {thread:.3} ms > wall {:.3} ms", build + record);
        assert_eq!(reports[0].draws + reports[0].culled, n);
    }
    common::finish(headless);
}
