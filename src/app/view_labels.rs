//! The labels of side-by-side views: each view's illumination model (and its contour lines)
//! at its top left, painted by the overlay's egui pass over the image — in the viewer with or
//! without the panel, and in captures.

use crate::common::settings::RenderSettings;
use crate::scene::Scene;
use ash::vk;

/// A label's text and where its view starts (output pixels).
#[derive(Clone, Debug, PartialEq)]
pub struct ViewLabel {
    pub x: f32,
    pub y: f32,
    pub text: String,
}

/// The labels of `settings`' views at `extent` (none for a single view).
pub fn of(scene: &Scene, settings: &RenderSettings, extent: vk::Extent2D) -> Vec<ViewLabel> {
    if !settings.compare {
        return Vec::new();
    }
    let views = crate::common::view::view_setups(scene, settings, extent);
    views
        .iter()
        .map(|v| ViewLabel {
            x: v.rect.offset.x as f32,
            y: v.rect.offset.y as f32,
            text: format!("{}{}", super::controls::label(v.model), if v.contours { " + contour lines" } else { "" }),
        })
        .collect()
}

/// Paints `labels` on the foreground: white text on a dark rounded box, inset from the view's
/// corner.
pub fn paint(ctx: &egui::Context, labels: &[ViewLabel]) {
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::new("view labels")));
    let per_point = ctx.pixels_per_point();
    for label in labels {
        let at = egui::pos2(label.x / per_point, label.y / per_point) + egui::vec2(10.0, 8.0);
        let text = painter.layout_no_wrap(label.text.clone(), egui::FontId::proportional(15.0), egui::Color32::WHITE);
        let back = egui::Rect::from_min_size(at, text.size()).expand2(egui::vec2(6.0, 3.0));
        painter.rect_filled(back, 4.0, egui::Color32::from_black_alpha(170));
        painter.galley(at, text, egui::Color32::WHITE);
    }
}
