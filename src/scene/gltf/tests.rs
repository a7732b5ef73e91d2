//! The glTF loader's own tests, on small files written here: topology, cameras, transforms,
//! lights, materials, accessors.

use super::*;
use base64::Engine;
use serde_json::json;

/// A glTF of one mesh (positions as f32 `positions`, indices u16, primitive `mode`) with
/// `nodes` and `extra` top-level keys.
fn file(
    positions: &[[f32; 3]],
    indices: &[u16],
    mode: u32,
    nodes: serde_json::Value,
    extra: serde_json::Value,
) -> Vec<u8> {
    let mut bytes: Vec<u8> = positions.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let p_len = bytes.len();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let i_len = bytes.len() - p_len;
    let uri =
        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes));
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "buffers": [{"byteLength": bytes.len(), "uri": uri}],
        "bufferViews": [{"buffer": 0, "byteLength": p_len}, {"buffer": 0, "byteOffset": p_len, "byteLength": i_len}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3", "min": [-1, -1, -1], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": indices.len(), "type": "SCALAR"}
        ]
    });
    if let (Some(d), Some(e)) = (doc.as_object_mut(), extra.as_object()) {
        d.extend(e.clone());
    }
    serde_json::to_vec(&doc).unwrap()
}

const QUAD: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];

fn placed(bytes: &[u8]) -> (Scene, Placed) {
    let options = Options { scene: None, crease_deg: Some(35.0) };
    let file = parse(bytes, "test.gltf", Path::new("."), options).expect("loads");
    let mut scene = Scene::default();
    let placed = file.insert(&mut scene, None, None).expect("inserts");
    scene.update_world();
    (scene, placed)
}

#[test]
fn a_scene_with_nothing_to_draw_is_refused_though_other_nodes_have_meshes() {
    let scenes = json!({"scenes": [{"nodes": [1]}, {"nodes": [0]}], "scene": 0});
    let bytes = file(&QUAD, &[0, 1, 2], 4, json!([{"mesh": 0}, {"name": "empty"}]), scenes);
    let options = Options { scene: None, crease_deg: Some(35.0) };
    let e = parse(&bytes, "test.gltf", Path::new("."), options).err().expect("nothing to draw").to_string();
    assert!(e.contains("no triangles") && e.contains("scene's nodes"), "{e}");
    assert!(parse(&bytes, "test.gltf", Path::new("."), Options { scene: Some(1), ..options }).is_ok());
}

#[test]
fn strips_and_fans_become_lists_facing_the_same_way() {
    for (mode, indices) in [(5, vec![0u16, 1, 2, 3]), (6, vec![0u16, 1, 3, 2])] {
        let (scene, _) = placed(&file(&QUAD, &indices, mode, json!([{"mesh": 0}]), json!({})));
        let mesh = &scene.meshes[0];
        assert_eq!(mesh.indices.len(), 6, "mode {mode}: two triangles");
        for t in mesh.indices.chunks_exact(3) {
            let p = |i: u32| glam::Vec3::from_slice(&mesh.vertices[i as usize][..3]);
            let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            assert!(n.z > 0.0, "mode {mode}: triangle {t:?} faces +z");
        }
    }
}

#[test]
fn the_first_camera_looks_down_its_nodes_minus_z_from_its_world_position() {
    let nodes = json!([
        {"children": [1, 2]},
        {"mesh": 0},
        {"translation": [0.5, 0.5, 4.0], "camera": 0}
    ]);
    let cameras = json!({"cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05}}]});
    let (scene, placed) = placed(&file(&QUAD, &[0, 1, 2, 2, 1, 3], 4, nodes, cameras));
    let camera = placed.camera(&scene).expect("a camera");
    assert!((camera.eye - DVec3::new(0.5, 0.5, 4.0)).length() < 1e-9);
    assert!((camera.target - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-6, "target {:?}", camera.target);
    assert!((camera.fov_y_deg - 0.8f64.to_degrees()).abs() < 1e-4 && camera.near == 0.05f32 as f64);
    assert!(camera.far > 4.0, "an infinite projection's far plane lies beyond the scene");
}

#[test]
fn a_mirroring_matrix_decomposes_to_a_negative_scale() {
    let nodes = json!([{"mesh": 0, "matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 1]}]);
    let (scene, _) = placed(&file(&QUAD, &[0, 1, 2], 4, nodes, json!({})));
    let world = scene.nodes[0].world();
    assert!(world.determinant() < 0.0, "the winding flips");
    assert!((world.transform_point3(DVec3::X) - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
}

#[test]
fn directional_lights_shine_down_their_nodes_minus_z() {
    let half = std::f64::consts::FRAC_1_SQRT_2;
    let nodes = json!([
        {"children": [1, 2]},
        {"mesh": 0},
        {"rotation": [-half, 0, 0, half], "extensions": {"KHR_lights_punctual": {"light": 0}}}
    ]);
    let lights = json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 2.0, "color": [1, 0.5, 0.25]}]}}
    });
    let (scene, placed) = placed(&file(&QUAD, &[0, 1, 2], 4, nodes, lights));
    let (lights, _) = placed.lights(&scene, MAX_LIGHTS);
    // A quarter turn about −x points the node's −Z straight down: the light is above.
    assert_eq!(lights.len(), 1);
    assert!((lights[0].vector - DVec3::Y).length() < 1e-6, "{:?}", lights[0].vector);
    assert_eq!((lights[0].intensity, lights[0].color), (2.0, [1.0, 0.5, 0.25]));
}

/// One quad with material 0 and `textured`'s materials, textures and images, parsed as
/// `origin` in `folder` (which its image files are read from).
fn parse_textured(textured: serde_json::Value, origin: &str, folder: &Path) -> GltfScene {
    let mut doc: serde_json::Value =
        serde_json::from_slice(&file(&QUAD, &[0, 1, 2], 4, json!([{"mesh": 0}]), textured)).expect("a glTF");
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    let bytes = serde_json::to_vec(&doc).expect("its bytes");
    let options = Options { scene: None, crease_deg: Some(35.0) };
    parse(&bytes, origin, folder, options).expect("loads without its textures")
}

/// An image file that is empty, or not an image, is named by its file and why.
#[test]
fn an_unusable_image_file_is_named_by_its_file() {
    let dir = std::env::temp_dir().join(format!("illum-gltf-images-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    std::fs::write(dir.join("helmet_normal.png"), b"").expect("an empty file");
    std::fs::write(dir.join("helmet_base.png"), b"<html>not found</html>").expect("not an image");
    let textured = json!({
        "materials": [
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}},
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}}
        ],
        "textures": [{"source": 0}, {"source": 1}],
        "images": [{"uri": "helmet_normal.png"}, {"uri": "helmet_base.png"}]
    });
    let file = parse_textured(textured, "helmet.gltf", &dir);
    let notes = file.notes.join("\n");
    assert!(notes.contains("images[0] (helmet_normal.png): empty file"), "{notes}");
    assert!(notes.contains("images[1] (helmet_base.png): neither a PNG nor a JPEG"), "{notes}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_or_undecodable_texture_is_a_note_and_the_base_colour() {
    let textured = json!({
        "materials": [
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "baseColorFactor": [1, 0, 0, 1]}},
            {"pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}}
        ],
        "textures": [{"source": 0}, {"source": 1}],
        "images": [{"uri": "no-such-texture.png"}, {"uri": "data:image/png;base64,AAAA"}]
    });
    let file = parse_textured(textured, "test.gltf", Path::new("."));
    let notes = file.notes.join("\n");
    assert!(
        notes.contains("no-such-texture.png")
            && notes.contains("base colour texture")
            && notes.contains("drawn with its factor"),
        "{notes}"
    );
    assert!(notes.contains("neither a PNG nor a JPEG"), "{notes}");
    let mut scene = Scene::default();
    file.insert(&mut scene, None, None).expect("inserts");
    assert!(scene.textures.is_empty() && scene.materials.iter().all(|m| m.texture.is_none()));
    assert_eq!(scene.materials[0].base_color, [1.0, 0.0, 0.0]);
}

#[test]
fn emission_is_the_factor_times_the_strength() {
    let materials = json!({
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "materials": [{"emissiveFactor": [1.0, 0.5, 0.0], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}}}]
    });
    let mut doc: serde_json::Value =
        serde_json::from_slice(&file(&QUAD, &[0, 1, 2], 4, json!([{"mesh": 0}]), materials)).unwrap();
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    let (scene, _) = placed(&serde_json::to_vec(&doc).unwrap());
    assert_eq!(scene.materials[0].emissive, [2.0, 1.0, 0.0]);
    assert_eq!(scene.materials.last().map(|m| m.emissive), Some([0.0; 3]), "glTF's default material");
}

#[test]
fn a_spot_light_keeps_its_cone_range_and_falloff() {
    let nodes = json!([
        {"children": [1, 2]},
        {"mesh": 0},
        {"translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}
    ]);
    let lights = json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "spot", "intensity": 40.0, "range": 5.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.4}}
        ]}}
    });
    let (scene, placed) = placed(&file(&QUAD, &[0, 1, 2], 4, nodes, lights));
    let (lights, _) = placed.lights(&scene, MAX_LIGHTS);
    let l = lights[0];
    assert_eq!((l.kind, l.falloff, l.range, l.intensity), (LightKind::Spot, true, Some(5.0), 40.0));
    assert!((l.vector - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12 && (l.direction - DVec3::NEG_Z).length() < 1e-12);
    assert!(
        (l.inner_cone_deg - 0.2f32.to_degrees() as f64).abs() < 1e-4
            && (l.outer_cone_deg - 0.4f32.to_degrees() as f64).abs() < 1e-4
    );
}

#[test]
fn quantized_positions_read_as_their_integer_values() {
    // KHR_mesh_quantization: i16 positions, not normalized, scaled by the node.
    let mut doc: serde_json::Value =
        serde_json::from_slice(&file(&QUAD, &[0, 1, 2], 4, json!([{"mesh": 0, "scale": [0.5, 0.5, 0.5]}]), json!({})))
            .unwrap();
    let ints: Vec<u8> =
        [[0i16, 0, 0, 7], [2, 0, 0, 7], [0, 2, 0, 7]].iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let mut bytes = ints.clone();
    bytes.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
    doc["buffers"][0] = json!({"byteLength": bytes.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes))});
    doc["bufferViews"] = json!([{"buffer": 0, "byteLength": ints.len(), "byteStride": 8}, {"buffer": 0, "byteOffset": ints.len(), "byteLength": 6}]);
    doc["accessors"][0] =
        json!({"bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [2, 2, 0]});
    doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    // byteStride 8: each 6-byte element is followed by 2 bytes (7) that are not read.
    let (scene, _) = placed(&serde_json::to_vec(&doc).unwrap());
    let xs: Vec<f32> = scene.meshes[0].vertices.iter().map(|v| v[0].max(v[1])).collect();
    assert!(xs.contains(&2.0) && xs.contains(&0.0), "{xs:?}");
    let world = scene.nodes[0].world();
    assert!((world.transform_point3(DVec3::new(2.0, 0.0, 0.0)) - DVec3::X).length() < 1e-12);
}
