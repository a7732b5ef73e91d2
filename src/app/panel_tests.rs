//! The panel's own tests: what it draws for a selection and side by side.

use super::*;

/// The text the panel draws in `ctx` with `selection` and `compare`, once settled.
fn frame(ctx: &egui::Context, scene: &mut Scene, selection: Option<usize>, compare: bool) -> String {
    let mut view = ViewState { compare, ..ViewState::default() };
    let mut base = RenderSettings::default();
    let (mut material, mut selection, mut saved, mut save_as, mut request) =
        (0, selection, String::new(), String::new(), None);
    let info = PanelInfo {
        frame_ms: &[],
        gpu_ms: &[],
        passes: &[],
        shadow_layers: None,
        validation_messages: None,
        reload_error: None,
    };
    // Tall enough for every section; a few frames, for a section's opening animation.
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(800.0, 4000.0));
    let mut output = egui::FullOutput::default();
    for _ in 0..12 {
        output = ctx.run_ui(egui::RawInput { screen_rect: Some(screen), ..Default::default() }, |root| {
            let mut edits = Edits {
                scene: &mut *scene,
                view: &mut view,
                base: &mut base,
                selected: &mut material,
                selection: &mut selection,
                save_to: None,
                saved: &mut saved,
                save_as: &mut save_as,
                request: &mut request,
                obj: false,
            };
            show(root, &mut edits, &info);
        });
    }
    fn collect(shape: &egui::Shape, out: &mut String) {
        match shape {
            egui::Shape::Text(t) => {
                out.push_str(t.galley.text());
                out.push('\n');
            }
            egui::Shape::Vec(shapes) => shapes.iter().for_each(|s| collect(s, out)),
            _ => {}
        }
    }
    let mut text = String::new();
    output.shapes.iter().for_each(|s| collect(&s.shape, &mut text));
    text
}

/// Selecting a node opens the Material section on its material; side by side names every
/// model instead of lighting one model's button.
#[test]
fn a_selection_opens_its_material_and_side_by_side_names_every_model() {
    let ctx = egui::Context::default();
    let mut scene = crate::scene::demo::demo().expect("demo");
    assert!(!frame(&ctx, &mut scene, None, false).contains("shininess"), "closed with nothing selected");
    let ball = scene.nodes.iter().position(|n| n.shape.is_some()).expect("a shape");
    let material = frame(&ctx, &mut scene, Some(ball), false);
    assert!(material.contains("shininess") && material.contains("roughness (PBR)"), "opened by the selection");
    let both = frame(&ctx, &mut scene, None, true);
    assert!(both.contains("Blinn-Phong, Gooch and PBR: side by side"), "{both}");
}

/// A scene with cameras of its own (a glTF's) offers them; one without shows no camera list.
#[test]
fn a_scene_with_cameras_offers_them() {
    let ctx = egui::Context::default();
    let mut scene = crate::scene::demo::demo().expect("demo");
    assert!(!frame(&ctx, &mut scene, None, false).contains("go to"), "no cameras, no list");
    scene.cameras.push(("overview".into(), scene.camera));
    assert!(frame(&ctx, &mut scene, None, false).contains("go to"), "the list of cameras");
}
