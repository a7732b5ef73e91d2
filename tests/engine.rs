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
