//! What the on-screen panel (F1) shows and edits, live: the view toggles, the lights, a
//! material, the Gooch and contour parameters, frame times, the validation count, the scene
//! graph and the key map. Edits change the scene and settings the next frame is built from.

use super::state::ViewState;
use crate::common::settings::{Antialiasing, Model, RenderSettings};
use crate::scene::graph::Scene;
use glam::DVec3;

/// What the panel reads besides what it edits.
pub struct PanelInfo<'a> {
    pub frame_ms: &'a [f64],
    pub gpu_ms: &'a [f64],
    /// GPU time of each pass (name, recent values), drawn under the frame graph.
    pub passes: &'a [(&'static str, Vec<f64>)],
    /// The last timed frame's shadow map layers: drawn, and kept as an earlier frame drew them.
    pub shadow_layers: Option<(u32, u32)>,
    pub validation_messages: Option<u64>,
    /// Why the last edit of the scene's files did not load (the last good scene stays).
    pub reload_error: Option<&'a str>,
}

/// What the panel edits: the scene, the view's toggles, the settings, and which material.
pub struct Edits<'a> {
    pub scene: &'a mut Scene,
    pub view: &'a mut ViewState,
    pub base: &'a mut RenderSettings,
    pub selected: &'a mut usize,
    /// The node a click in the image (or in the scene graph) selected.
    pub selection: &'a mut Option<usize>,
    /// The scene file "Save" writes the lights and materials into (none: the demo or a bare
    /// OBJ), and what the last save said.
    pub save_to: Option<&'a std::path::Path>,
    pub saved: &'a mut String,
    /// "Save as": the name typed; what the viewer is asked to do after the frame.
    pub save_as: &'a mut String,
    pub request: &'a mut Option<Request>,
    /// The scene is a bare OBJ: its up axis can be chosen.
    pub obj: bool,
}

/// What the panel asks the viewer for after its frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// "Save as" wrote this file: the scene from now on.
    Follow(std::path::PathBuf),
    /// One of the scene's cameras was chosen: the view moves there.
    View(crate::scene::camera::Camera),
}

/// Draws the panel into the frame's root `ui`; edits in place.
/// The panel's width in points.
pub const PANEL_WIDTH: f32 = 280.0;

/// Shows the panel at the left; returns its right edge in points (the views go beside it).
pub fn show(root: &mut egui::Ui, edits: &mut Edits<'_>, info: &PanelInfo<'_>) -> f32 {
    // A fixed width: opening a section must not move what is under the cursor.
    let panel = egui::Panel::left("illum-panel").exact_size(PANEL_WIDTH).resizable(false).show(root, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.heading("illum");
            if let Some(e) = info.reload_error {
                let text = format!("reload failed, showing the last good scene:\n{e}");
                ui.colored_label(egui::Color32::from_rgb(255, 110, 90), text);
            }
            save_section(ui, edits);
            let Edits { scene, view, base, selected, selection, .. } = edits;
            let (scene, view, base, selected): (&mut Scene, &mut ViewState, &mut RenderSettings, &mut usize) =
                (scene, view, base, selected);
            view_section(ui, view, edits.obj);
            cameras_section(ui, scene, edits.request);
            selection_section(ui, scene, selection);
            lights_section(ui, scene);
            material_section(ui, scene, selected, **selection);
            model_section(ui, base, view);
            super::panel_timing::timing_section(ui, info);
            ui.collapsing("Scene graph", |ui| {
                for root in (0..scene.nodes.len()).filter(|&i| scene.nodes[i].parent.is_none()) {
                    if let Some(clicked) = tree(ui, scene, root, **selection) {
                        **selection = Some(clicked);
                        *selected = scene.nodes[clicked].material;
                        println!("{}", super::selection::describe(scene, Some(clicked)));
                    }
                }
            });
            ui.collapsing("Keys", |ui| {
                ui.label(egui::RichText::new(super::input::keymap_text()).monospace());
            });
        });
    });
    panel.response.rect.right()
}

/// "Save" into the scene file, "Save as" a new file next to it.
fn save_section(ui: &mut egui::Ui, edits: &mut Edits<'_>) {
    let Some(path) = edits.save_to else { return };
    let say = |saved: &mut String, text: String| {
        println!("{text}");
        *saved = text;
    };
    if edits.save_as.is_empty() {
        let stem = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        *edits.save_as = format!("{stem}-edited.json");
    }
    // One row whatever the path's length, so the buttons stay where a user (or a test) finds them.
    ui.horizontal(|ui| {
        let save = ui.button("Save").on_hover_text("write the lights and materials into the scene file");
        let save_as = ui.button("Save as").on_hover_text("write them into a new file in the scene's folder");
        ui.add(egui::TextEdit::singleline(edits.save_as).desired_width(140.0));
        if save.clicked() {
            let text = match crate::scene::save::save(path, edits.scene) {
                Ok(()) => format!("saved {}", path.display()),
                Err(e) => format!("not saved: {e}"),
            };
            say(edits.saved, text);
        }
        if save_as.clicked() {
            let folder = path.parent().unwrap_or(std::path::Path::new("."));
            let target = folder.join(edits.save_as.trim());
            let text = match crate::scene::save::save_as(path, &target, edits.scene) {
                Ok(()) => {
                    *edits.request = Some(Request::Follow(target.clone()));
                    format!("saved as {}", target.display())
                }
                Err(e) => format!("not saved: {e}"),
            };
            say(edits.saved, text);
        }
    });
    ui.label(format!("scene file: {}", path.display()));
    if !edits.saved.is_empty() {
        ui.label(edits.saved.as_str());
    }
}

/// The clicked node: its name, shape and material (the Material section switches to it when
/// the selection changes).
fn selection_section(ui: &mut egui::Ui, scene: &Scene, selection: &mut Option<usize>) {
    match *selection {
        Some(n) if n < scene.nodes.len() => {
            ui.horizontal(|ui| {
                ui.label(super::selection::describe(scene, Some(n)).replacen("selected node", "Selected:", 1));
                if ui.small_button("×").on_hover_text("clear the selection").clicked() {
                    *selection = None;
                }
            });
        }
        _ => {
            ui.label("Click a node in the image to select it.");
        }
    }
}

fn view_section(ui: &mut egui::Ui, view: &mut ViewState, obj: bool) {
    ui.horizontal(|ui| {
        if view.compare {
            // Side by side shows every model: one button lit would say otherwise.
            let all = Model::ALL.map(super::controls::label);
            let (last, rest) = all.split_last().expect("models");
            ui.label(format!("{} and {last}: side by side", rest.join(", ")));
            return;
        }
        for model in Model::ALL {
            if ui.radio_value(&mut view.model, model, super::controls::label(model)).changed() {
                view.contours = model == Model::Gooch;
            }
        }
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut view.contours, "contours");
        ui.checkbox(&mut view.wood, "wood");
        ui.checkbox(&mut view.compare, "side by side");
    });
    ui.checkbox(&mut view.invert_orbit, "invert orbit");
    egui::ComboBox::from_label("anti-aliasing").selected_text(view.aa.name()).show_ui(ui, |ui| {
        for aa in Antialiasing::ALL {
            ui.selectable_value(&mut view.aa, aa, aa.name());
        }
    });
    // A bare OBJ turned by quarter turns until its up axis is the world's (saved per scene).
    if obj {
        egui::ComboBox::from_label("model's up axis").selected_text(view.up.name()).show_ui(ui, |ui| {
            for up in crate::scene::up::Up::ALL {
                ui.selectable_value(&mut view.up, up, up.name());
            }
        });
    }
}

/// The scene's cameras (a glTF's), where it has more than its starting view: choosing one
/// moves the view there.
fn cameras_section(ui: &mut egui::Ui, scene: &Scene, request: &mut Option<Request>) {
    if scene.cameras.is_empty() {
        return;
    }
    egui::ComboBox::from_label("camera").selected_text("go to…").show_ui(ui, |ui| {
        let starting = std::iter::once(("starting view", &scene.camera));
        for (name, camera) in starting.chain(scene.cameras.iter().map(|(n, c)| (n.as_str(), c))) {
            if ui.selectable_label(false, name).clicked() {
                *request = Some(Request::View(*camera));
            }
        }
    });
}

fn lights_section(ui: &mut egui::Ui, scene: &mut Scene) {
    ui.collapsing(format!("Lights ({})", scene.lights.len()), |ui| {
        // The first few: a scene of a thousand lights is edited in its file.
        const SHOWN: usize = 8;
        if scene.lights.len() > SHOWN {
            ui.label(format!("the first {SHOWN} of {} lights", scene.lights.len()));
        }
        for (i, light) in scene.lights.iter_mut().enumerate().take(SHOWN) {
            ui.label(format!("light {i} ({:?})", light.kind));
            // Direction (or position's direction from the origin) as two angles.
            let length = light.vector.length().max(1e-9);
            let mut azimuth = light.vector.z.atan2(light.vector.x).to_degrees();
            let mut elevation = (light.vector.y / length).clamp(-1.0, 1.0).asin().to_degrees();
            let a = ui.add(egui::Slider::new(&mut azimuth, -180.0..=180.0).text("azimuth °"));
            let e = ui.add(egui::Slider::new(&mut elevation, -90.0..=90.0).text("elevation °"));
            if a.changed() || e.changed() {
                let (az, el) = (azimuth.to_radians(), elevation.to_radians());
                light.vector = DVec3::new(el.cos() * az.cos(), el.sin(), el.cos() * az.sin()) * length;
            }
            ui.add(egui::Slider::new(&mut light.intensity, 0.0..=4.0).text("intensity"));
            colour(ui, &mut light.color, "colour");
            ui.checkbox(&mut light.shadows, "casts shadows");
            if light.kind != crate::scene::light::LightKind::Directional {
                ui.checkbox(&mut light.falloff, "inverse-square falloff");
            }
            if light.kind == crate::scene::light::LightKind::Spot {
                let outer = light.outer_cone_deg;
                ui.add(egui::Slider::new(&mut light.inner_cone_deg, 0.0..=(outer - 0.1).max(0.0)).text("inner cone °"));
                ui.add(egui::Slider::new(&mut light.outer_cone_deg, 0.2..=90.0).text("outer cone °"));
                light.inner_cone_deg = light.inner_cone_deg.min(light.outer_cone_deg - 0.1).max(0.0);
            }
        }
    });
}

/// The material being edited; a node newly selected (`selection`) opens the section on its
/// material (the user may close it again).
fn material_section(ui: &mut egui::Ui, scene: &mut Scene, selected: &mut usize, selection: Option<usize>) {
    let shown_for = egui::Id::new("illum-material-opened-for");
    let newly = selection.is_some() && ui.ctx().data(|d| d.get_temp::<Option<usize>>(shown_for)) != Some(selection);
    ui.ctx().data_mut(|d| d.insert_temp(shown_for, selection));
    egui::CollapsingHeader::new("Material").open(newly.then_some(true)).show(ui, |ui| {
        *selected = (*selected).min(scene.materials.len().saturating_sub(1));
        let name = scene.materials.get(*selected).map_or(String::new(), |m| m.name.clone());
        egui::ComboBox::from_label("material").selected_text(name).show_ui(ui, |ui| {
            for (i, m) in scene.materials.iter().enumerate() {
                ui.selectable_value(selected, i, m.name.as_str());
            }
        });
        let Some(m) = scene.materials.get_mut(*selected) else { return };
        colour(ui, &mut m.base_color, "base colour");
        colour(ui, &mut m.emissive, "emission");
        ui.add(egui::Slider::new(&mut m.ambient, 0.0..=1.0).text("ambient"));
        ui.add(egui::Slider::new(&mut m.specular, 0.0..=2.0).text("specular"));
        ui.add(egui::Slider::new(&mut m.shininess, 1.0..=512.0).logarithmic(true).text("shininess"));
        let (mut metallic, mut roughness) = m.metallic_roughness();
        if ui.add(egui::Slider::new(&mut metallic, 0.0..=1.0).text("metallic (PBR)")).changed() {
            m.metallic = Some(metallic);
        }
        if ui.add(egui::Slider::new(&mut roughness, 0.0..=1.0).text("roughness (PBR)")).changed() {
            m.roughness = Some(roughness);
        }
        ui.checkbox(&mut m.wood, "procedural wood");
        if m.wood {
            ui.add(egui::Slider::new(&mut m.wood_frequency, 0.05..=20.0).logarithmic(true).text("frequency"));
            ui.add(egui::Slider::new(&mut m.ring_scale, 0.5..=20.0).text("rings"));
            ui.add(egui::Slider::new(&mut m.wobble, 0.0..=3.0).text("wobble"));
            ui.add(egui::Slider::new(&mut m.octaves, 1..=8).text("octaves"));
        }
    });
}

/// The environment: the default (the neutral studio under PBR alone), the studio for every
/// model that takes one, none, or the file the command line or scene named.
fn environment_combo(ui: &mut egui::Ui, environment: &mut crate::common::environment::Environment) {
    use crate::common::environment::{Environment, EnvironmentLight};
    let mut choices = vec![Environment::Default, Environment::On(EnvironmentLight::neutral()), Environment::Off];
    if !choices.contains(environment) {
        choices.push(environment.clone());
    }
    let label = |e: &Environment| match e {
        Environment::On(light) if light.name == "neutral" => "neutral (PBR, Blinn-Phong)".to_string(),
        other => other.name(),
    };
    egui::ComboBox::from_label("environment").selected_text(label(environment)).show_ui(ui, |ui| {
        for choice in choices {
            let text = label(&choice);
            ui.selectable_value(environment, choice, text);
        }
    });
}

fn model_section(ui: &mut egui::Ui, base: &mut RenderSettings, view: &mut ViewState) {
    let mut neutral = base.tone_map == crate::common::color::ToneMap::Neutral;
    if ui.checkbox(&mut neutral, "tone mapping (Khronos PBR Neutral)").changed() {
        base.tone_map =
            if neutral { crate::common::color::ToneMap::Neutral } else { crate::common::color::ToneMap::Off };
    }
    ui.collapsing("Shadows", |ui| {
        let s = &mut base.shadows;
        egui::ComboBox::from_label("shadows (B)").selected_text(view.shadows.name()).show_ui(ui, |ui| {
            for mode in crate::common::shadows::ShadowMode::ALL {
                ui.selectable_value(&mut view.shadows, mode, mode.name());
            }
        });
        egui::ComboBox::from_label("filter").selected_text(s.filter.name()).show_ui(ui, |ui| {
            for filter in crate::common::shadows::ShadowFilter::ALL {
                ui.selectable_value(&mut s.filter, filter, filter.name());
            }
        });
        egui::ComboBox::from_label("map size").selected_text(s.map_size.to_string()).show_ui(ui, |ui| {
            for size in [512, 1024, 2048, 4096] {
                ui.selectable_value(&mut s.map_size, size, size.to_string());
            }
        });
        ui.add(egui::Slider::new(&mut s.cascades, 1..=crate::common::shadows::MAX_CASCADES).text("cascades"));
    });
    ui.collapsing("PBR", |ui| {
        egui::ComboBox::from_label("specular AA").selected_text(base.pbr.specular_aa.name()).show_ui(ui, |ui| {
            for aa in crate::common::settings::SpecularAa::ALL {
                ui.selectable_value(&mut base.pbr.specular_aa, aa, aa.name());
            }
        });
        ui.checkbox(&mut base.pbr.energy_compensation, "energy compensation");
        environment_combo(ui, &mut base.environment);
    });
    ui.collapsing("Gooch", |ui| {
        let g = &mut base.gooch;
        ui.add(egui::Slider::new(&mut g.b, 0.0..=1.0).text("b (blue)"));
        ui.add(egui::Slider::new(&mut g.y, 0.0..=1.0).text("y (yellow)"));
        ui.add(egui::Slider::new(&mut g.alpha, 0.0..=1.0).text("α"));
        ui.add(egui::Slider::new(&mut g.beta, 0.0..=1.0).text("β"));
        ui.checkbox(&mut g.highlight, "highlight");
    });
    ui.collapsing("Contours", |ui| {
        let c = &mut base.contour;
        ui.add(egui::Slider::new(&mut c.depth_threshold, 0.001..=0.5).logarithmic(true).text("depth threshold"));
        ui.add(egui::Slider::new(&mut c.crease_angle_deg, 1.0..=179.0).text("crease angle °"));
        ui.add(egui::Slider::new(&mut c.width, 1..=8).text("width px"));
        colour(ui, &mut c.color, "line colour");
    });
}

fn colour(ui: &mut egui::Ui, rgb: &mut [f64; 3], label: &str) {
    ui.horizontal(|ui| {
        let mut c = rgb.map(|v| v as f32);
        if ui.color_edit_button_rgb(&mut c).changed() {
            *rgb = c.map(f64::from);
        }
        ui.label(label);
    });
}

/// The subtree at `node`, the selection highlighted; returns a node whose label was clicked.
fn tree(ui: &mut egui::Ui, scene: &Scene, node: usize, selection: Option<usize>) -> Option<usize> {
    let n = &scene.nodes[node];
    let label = format!("{}{}", n.name, if n.shape.is_some() { "" } else { " (group)" });
    let mut clicked = None;
    if n.children.is_empty() {
        if ui.selectable_label(selection == Some(node), label).clicked() {
            clicked = Some(node);
        }
    } else {
        let id = ui.make_persistent_id(("scene-node", node));
        egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, true)
            .show_header(ui, |ui| {
                if ui.selectable_label(selection == Some(node), label).clicked() {
                    clicked = Some(node);
                }
            })
            .body(|ui| {
                for &child in &n.children {
                    clicked = clicked.or(tree(ui, scene, child, selection));
                }
            });
    }
    clicked
}

#[cfg(test)]
#[path = "panel_tests.rs"]
mod tests;
