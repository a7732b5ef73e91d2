//! Writes a scene's edited lights and materials back into its scene file (the viewer's
//! panel, "Save"): the file's own JSON is updated in place — its field order, its nodes and
//! every field the edits do not touch stay as they were — pretty-printed and written
//! atomically (a crash leaves the old file or the new one, never half of one).

use super::graph::Scene;
use super::material::Material;
use crate::files::{self, LoadError};
use serde_json::{json, Map, Value};
use std::path::Path;

/// The material fields the panel edits, as the scene file spells them.
fn material_fields(m: &Material) -> Vec<(&'static str, Value)> {
    let mut fields = vec![
        ("base_color", json!(m.base_color)),
        ("ambient", json!(m.ambient)),
        ("specular", json!(m.specular)),
        ("shininess", json!(m.shininess)),
        ("wood", json!(m.wood)),
    ];
    // Metallic and roughness where set, emission where there is some: a file written before
    // they existed stays as it was.
    for (key, value) in [("metallic", m.metallic), ("roughness", m.roughness)] {
        if let Some(v) = value {
            fields.push((key, json!(v)));
        }
    }
    if m.emissive.iter().any(|&e| e != 0.0) {
        fields.push(("emissive", json!(m.emissive)));
    }
    if m.wood {
        fields.extend([
            ("wood_frequency", json!(m.wood_frequency)),
            ("ring_scale", json!(m.ring_scale)),
            ("wobble", json!(m.wobble)),
            ("octaves", json!(m.octaves)),
        ]);
    }
    fields
}

fn set(object: &mut Map<String, Value>, key: &str, value: Value) {
    // An existing key keeps its place; a new one goes last.
    object.insert(key.to_string(), value);
}

/// `text` (a scene file) with `scene`'s lights and its materials of the same names.
pub fn updated(text: &str, origin: &str, scene: &Scene) -> Result<String, LoadError> {
    let mut root: Value =
        serde_json::from_str(files::strip_bom(text)).map_err(|e| LoadError::json(origin, e.to_string(), &e))?;
    let object = root.as_object_mut().ok_or_else(|| LoadError::value(origin, "a scene file is a JSON object"))?;
    let lights: Vec<Value> = scene.lights.iter().map(|l| serde_json::to_value(l).unwrap_or(Value::Null)).collect();
    match object.get_mut("lights").and_then(Value::as_array_mut) {
        Some(existing) if existing.len() == lights.len() => {
            for (old, new) in existing.iter_mut().zip(lights) {
                if let (Some(old), Value::Object(new)) = (old.as_object_mut(), new) {
                    for (k, v) in new {
                        set(old, &k, v);
                    }
                }
            }
        }
        _ => set(object, "lights", Value::Array(lights)),
    }
    if let Some(materials) = object.get_mut("materials").and_then(Value::as_array_mut) {
        for entry in materials.iter_mut().filter_map(Value::as_object_mut) {
            let name = entry.get("name").and_then(Value::as_str).unwrap_or("default").to_string();
            if let Some(m) = scene.materials.iter().find(|m| m.name == name) {
                for (k, v) in material_fields(m) {
                    set(entry, k, v);
                }
            }
        }
    }
    serde_json::to_string_pretty(&root).map(|s| s + "\n").map_err(|e| LoadError::value(origin, e.to_string()))
}

/// Saves `scene`'s lights and materials into its scene file at `path`.
pub fn save(path: &Path, scene: &Scene) -> Result<(), String> {
    write(path, path, scene)
}

/// "Save as": the scene file at `source` with `scene`'s lights and materials, written to a new
/// file `target` (never over an existing one). The file's OBJ paths are relative to its
/// folder, so the copy must load from `target`'s folder as it is.
pub fn save_as(source: &Path, target: &Path, scene: &Scene) -> Result<(), String> {
    if target.extension().and_then(|e| e.to_str()) != Some("json") {
        return Err(format!("{}: a scene file's name ends in .json", target.display()));
    }
    if std::fs::symlink_metadata(target).is_ok() {
        return Err(format!("{} exists; Save as writes a new file (choose another name)", target.display()));
    }
    write(source, target, scene)
}

fn write(source: &Path, target: &Path, scene: &Scene) -> Result<(), String> {
    let origin = source.display().to_string();
    let text = files::read_text(source, super::file::MAX_SCENE_BYTES).map_err(|e| e.to_string())?;
    let out = updated(&text, &origin, scene).map_err(|e| e.to_string())?;
    // What we write must load as it did, from where it goes.
    let folder = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    super::file::parse(&out, &target.display().to_string(), Some(folder))
        .map_err(|e| format!("the saved scene would not load: {e}"))?;
    files::write_atomic(target, out.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saving_changes_only_what_was_edited_and_keeps_the_order() {
        let text = super::super::demo::DEMO_JSON;
        let mut scene = super::super::demo::demo().expect("demo");
        scene.materials[3].shininess = 7.0; // "red"
        scene.lights[0].intensity = 0.5;
        let out = updated(text, "demo.json", &scene).expect("update");
        let again = super::super::file::parse(&out, "saved.json", None).expect("loads");
        assert_eq!(again.materials[3].shininess, 7.0);
        assert_eq!(again.lights[0].intensity, 0.5);
        assert_eq!(again.nodes.len(), scene.nodes.len());
        assert_eq!(again.emitters.len(), scene.emitters.len());
        // The top-level keys keep the file's order.
        let keys = |t: &str| -> Vec<String> {
            serde_json::from_str::<Value>(t).unwrap().as_object().unwrap().keys().cloned().collect()
        };
        assert_eq!(keys(text), keys(&out));
    }

    #[test]
    fn save_as_writes_a_new_file_that_loads_from_its_folder() {
        let dir = std::env::temp_dir().join(format!("illum-save-as-{}", std::process::id()));
        let models = dir.join("models");
        let scenes = dir.join("scenes");
        std::fs::create_dir_all(&models).unwrap();
        std::fs::create_dir_all(&scenes).unwrap();
        let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
        std::fs::copy(repo.join("assets/models/torus.obj"), models.join("torus.obj")).unwrap();
        std::fs::copy(repo.join("assets/models/gem.obj"), models.join("gem.obj")).unwrap();
        let source = scenes.join("hierarchy.json");
        std::fs::copy(repo.join("assets/scenes/hierarchy.json"), &source).unwrap();
        let mut scene = super::super::file::load(&source).expect("loads");
        scene.lights[0].intensity = 0.25;
        let copy = scenes.join("copy.json");
        save_as(&source, &copy, &scene).expect("save as");
        assert_eq!(super::super::file::load(&copy).expect("the copy loads").lights[0].intensity, 0.25);
        let original = super::super::file::load(&source).expect("loads");
        assert_ne!(original.lights[0].intensity, 0.25, "the source file is untouched");
        let again = save_as(&source, &copy, &scene).expect_err("an existing file is not written over");
        assert!(again.contains("exists"), "{again}");
        // From another folder its "../models/torus.obj" would point elsewhere.
        let elsewhere = save_as(&source, &dir.join("moved.json"), &scene).expect_err("paths would break");
        assert!(elsewhere.contains("would not load"), "{elsewhere}");
        assert!(!dir.join("moved.json").exists());
        let named = save_as(&source, &scenes.join("copy.txt"), &scene).expect_err("not .json");
        assert!(named.contains(".json"), "{named}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
