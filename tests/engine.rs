//! The engine under validation: device on lavapipe, several frames, full teardown, 0 messages.

mod common;

use illum::render::settings::RenderSettings;
use illum::scene::demo;

#[test]
fn validation_layer_is_present() {
    // In CI a missing layer fails here (and in every test below); elsewhere it skips, loudly.
    let available = common::validation_available();
    assert!(available || !common::in_ci(), "CI=true but the validation layer is unavailable");
}

#[test]
fn renders_frames_and_tears_down_with_zero_validation_messages() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let mut scene = demo::demo().expect("demo scene");
    let mut settings = RenderSettings::default();
    // Every model, toggles, both depth conventions and the comparison view, frame after frame.
    for i in 0..6 {
        settings.model = if i % 2 == 0 { illum::render::Model::BlinnPhong } else { illum::render::Model::Gooch };
        settings.texture = i % 3 != 0;
        settings.contours = Some(i % 2 == 1);
        settings.compare = i == 4;
        settings.reversed_z = i != 5;
        let (image, reports) = h.capture(&mut scene, &settings, 2).expect("capture");
        assert_eq!(reports.len(), 2);
        assert!(image.data.chunks_exact(4).any(|p| p[0] != image.data[0]), "frame {i} is blank");
    }
    // Every anti-aliasing method in turn (targets of another size or sample count each) with
    // the demo's particles, splatted and as impostors, lines on and off, one side by side.
    use illum::render::settings::Antialiasing;
    for (i, aa) in Antialiasing::ALL.into_iter().enumerate() {
        for splat in [true, false] {
            let settings = RenderSettings {
                aa,
                contours: Some(i % 2 == 0),
                compare: i == 1,
                particle_time: Some(0.5),
                particle_splat: splat,
                ..RenderSettings::default()
            };
            let (image, _) = h.capture(&mut scene, &settings, 1).expect("capture");
            assert!(image.data.chunks_exact(4).any(|p| p[0] != image.data[0]), "{aa:?} is blank");
        }
    }
    h.renderer.resize(ash::vk::Extent2D { width: 200, height: 100 }).expect("resize");
    common::finish(h);
}

#[test]
fn gpu_timestamps_are_reported() {
    let Some(mut h) = common::headless(64, 64) else { return };
    let mut scene = demo::demo().expect("demo scene");
    let (_, reports) = h.capture(&mut scene, &RenderSettings::default(), 3).expect("capture");
    if h.device.timestamp_period.is_some() {
        assert!(reports.iter().all(|r| r.gpu.is_some_and(|g| g.total_ms > 0.0)), "{reports:?}");
    }
    common::finish(h);
}
