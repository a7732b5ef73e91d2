//! The engine under validation: device on lavapipe, several frames, full teardown, 0 messages.

mod common;

use illum::common::settings::RenderSettings;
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
        settings.wood = i % 3 != 0;
        settings.contours = Some(i % 2 == 1);
        settings.compare = i == 4;
        settings.reversed_z = i != 5;
        let (image, reports) = h.capture(&mut scene, &settings, 2).expect("capture");
        assert_eq!(reports.len(), 2);
        assert!(image.data.chunks_exact(4).any(|p| p[0] != image.data[0]), "frame {i} is blank");
    }
    // Every anti-aliasing method in turn (targets of another size or sample count each) with
    // the demo's particles, splatted and as impostors, lines on and off, one side by side.
    use illum::common::settings::Antialiasing;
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

/// The background copied into the output image (the default where the image takes copies)
/// and drawn (a swapchain without TRANSFER_DST: the direct frame's background pipeline, the
/// post pass's background_at) give the same image within 1/255 (the CPU's exact sRGB
/// encoding of the gradient against the driver's): direct frames at one sample and MSAA,
/// post-pass frames with contour lines, FXAA and supersampling, tiles of a larger image (their
/// rows offset), two sizes.
#[test]
fn copied_and_drawn_backgrounds_give_the_same_image() {
    use illum::common::settings::{Antialiasing, Model, Tile};
    let mut scene = demo::demo().expect("demo scene");
    let tile = Tile { x: 80, y: 60, width: 320, height: 180 };
    let gooch = RenderSettings { model: Model::Gooch, ..RenderSettings::default() };
    let ssaa = RenderSettings { aa: Antialiasing::Ssaa, ..RenderSettings::default() };
    let cases = [
        ("one sample", RenderSettings::default()),
        ("MSAA", RenderSettings { aa: Antialiasing::Msaa, ..RenderSettings::default() }),
        ("tile", RenderSettings { tile: Some(tile), ..RenderSettings::default() }),
        ("contours", gooch.clone()),
        ("MSAA, contours", RenderSettings { aa: Antialiasing::Msaa, ..gooch }),
        ("FXAA", RenderSettings { aa: Antialiasing::Fxaa, ..RenderSettings::default() }),
        ("SSAA", ssaa.clone()),
        ("SSAA tile", RenderSettings { tile: Some(tile), ..ssaa }),
    ];
    for (w, h) in [(160, 90), (97, 61)] {
        let mut images = Vec::new();
        for make in [common::headless, common::headless_drawing_background] {
            let Some(mut gpu) = make(w, h) else { return };
            images
                .push(cases.iter().map(|(_, s)| gpu.capture(&mut scene, s, 2).expect("capture").0).collect::<Vec<_>>());
            common::finish(gpu);
        }
        for ((name, _), (copied, drawn)) in cases.iter().zip(images[0].iter().zip(&images[1])) {
            let max = copied.data.iter().zip(&drawn.data).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
            let differing = copied.data.chunks_exact(4).zip(drawn.data.chunks_exact(4)).filter(|(a, b)| a != b).count();
            eprintln!("{name} at {w}x{h}: max difference {max}/255 at {differing} pixels");
            assert!(max <= 1, "{name} at {w}x{h}: copied and drawn backgrounds differ by {max}/255");
            let shaded = drawn.data.chunks_exact(4).filter(|p| p[0].abs_diff(p[2]) > 40).count();
            assert!(shaded > 0, "{name} at {w}x{h}: nothing but background");
        }
    }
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

/// Pipelines made ahead of need (as the idle viewer does for what a key reaches): once the
/// renderer has made the ones `missing_pipelines` names for every anti-aliasing method and
/// the other model, frames under each of them make no pipeline at all.
#[test]
fn pipelines_made_ahead_leave_a_switch_nothing_to_compile() {
    use illum::common::settings::{Antialiasing, Model};
    let Some(mut h) = common::headless(320, 180) else { return };
    let mut scene = illum::scene::demo::demo().expect("demo");
    let default = RenderSettings { particle_time: None, ..RenderSettings::default() };
    h.capture(&mut scene, &default, 1).expect("first frame");
    let mut others: Vec<_> = Antialiasing::ALL.map(|aa| RenderSettings { aa, ..default.clone() }).to_vec();
    others.push(RenderSettings { model: Model::Gooch, ..default.clone() });
    let missing = h.renderer.missing_pipelines(&scene, &others);
    assert!(missing.len() > 3, "MSAA, SSAA, FXAA and Gooch need their own: {missing:?}");
    h.renderer.create_pipelines(&missing).expect("made ahead");
    let made = h.renderer.pipeline_count();
    for settings in &others {
        h.capture(&mut scene, settings, 1).expect("switched frame");
        assert_eq!(h.renderer.pipeline_count(), made, "{:?} made a pipeline of its own", settings.aa);
    }
    assert!(h.renderer.missing_pipelines(&scene, &others).is_empty());
    common::finish(h);
}
