//! The panel's "Frame time" section: the frame and GPU times and each pass's, as graphs, and
//! the validation count.

use super::panel::PanelInfo;

pub fn timing_section(ui: &mut egui::Ui, info: &PanelInfo<'_>) {
    ui.collapsing("Frame time", |ui| {
        let last = |v: &[f64]| v.last().map_or("-".to_string(), |t| format!("{t:.1} ms"));
        ui.label(format!("frame {} · GPU {}", last(info.frame_ms), last(info.gpu_ms)));
        let white = [(info.frame_ms, egui::Color32::WHITE), (info.gpu_ms, egui::Color32::from_rgb(255, 160, 40))];
        graph(ui, &white);
        // The GPU passes, each its own colour, on their own scale.
        let passes: Vec<(&[f64], egui::Color32)> =
            info.passes.iter().enumerate().map(|(i, (_, v))| (&v[..], PASS_COLOURS[i % PASS_COLOURS.len()])).collect();
        if passes.iter().any(|(v, _)| v.len() >= 2) {
            graph(ui, &passes);
            ui.horizontal_wrapped(|ui| {
                for (i, (name, v)) in info.passes.iter().enumerate() {
                    let colour = PASS_COLOURS[i % PASS_COLOURS.len()];
                    let text = egui::RichText::new(format!("{name} {}", last(v))).color(colour);
                    ui.add(egui::Label::new(text).extend());
                }
            });
        }
        if let Some((drawn, kept)) = info.shadow_layers.filter(|&(d, k)| d + k > 0) {
            ui.label(format!("shadow map layers: {drawn} drawn, {kept} kept unchanged"));
        }
        match info.validation_messages {
            Some(n) => ui.label(format!("validation messages: {n}")),
            None => ui.label("validation: off (--validation)"),
        };
    });
}

const PASS_COLOURS: [egui::Color32; 6] = [
    egui::Color32::from_rgb(170, 170, 190),
    egui::Color32::from_rgb(120, 200, 255),
    egui::Color32::from_rgb(140, 230, 120),
    egui::Color32::from_rgb(230, 200, 90),
    egui::Color32::from_rgb(240, 120, 200),
    egui::Color32::from_rgb(190, 160, 255),
];

/// Time series as lines over a shared scale, 0 at the bottom.
fn graph(ui: &mut egui::Ui, series: &[(&[f64], egui::Color32)]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width(), 60.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, egui::Color32::from_gray(30));
    let top = series.iter().flat_map(|(v, _)| v.iter()).fold(1.0f64, |m, &v| m.max(v));
    for &(values, color) in series {
        if values.len() < 2 {
            continue;
        }
        let points: Vec<egui::Pos2> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let x = rect.left() + rect.width() * i as f32 / (values.len() - 1) as f32;
                egui::pos2(x, rect.bottom() - rect.height() * (v / top) as f32)
            })
            .collect();
        painter.add(egui::Shape::line(points, egui::Stroke::new(1.0, color)));
    }
    painter.text(
        rect.left_top(),
        egui::Align2::LEFT_TOP,
        format!("{top:.0} ms"),
        egui::FontId::monospace(10.0),
        egui::Color32::GRAY,
    );
}
