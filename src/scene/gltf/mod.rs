//! glTF 2.0 scenes (`.gltf` with its buffers in files or data URIs, `.glb`), read into
//! illum's own scene: the node hierarchy into the scene graph, meshes with a part per
//! primitive, materials mapped from metallic-roughness, base colour textures, the first
//! perspective camera and the KHR_lights_punctual lights.
//!
//! `document` reads and checks the file and its buffers, `accessor` its typed data, `meshes`,
//! `material` and `nodes` what they are named for. Every error names the file and the place
//! in it (`meshes[3].primitives[0].attributes.NORMAL`); what is drawn differently from the
//! file is a note (one line each).

mod accessor;
mod document;
mod material;
mod meshes;
mod nodes;

pub use document::MAX_GLTF_BYTES;
pub use material::blinn_phong;
pub use nodes::{Perspective, Punctual, PunctualKind};

use crate::files::LoadError;
use crate::scene::camera::Camera;
use crate::scene::graph::{NodeId, Scene, Shape};
use crate::scene::light::{Light, LightKind};
use crate::scene::mesh::MeshData;
use crate::scene::{MAX_LIGHTS, MAX_MATERIALS, MAX_TEXTURES};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// Whether `path` names a glTF file by its extension.
pub fn is_gltf(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// How a glTF file is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Which of its scenes (`None`: the default scene).
    pub scene: Option<usize>,
    /// The crease angle for normals a primitive lacks.
    pub crease_deg: f64,
}

/// A glTF file read, ready to be inserted into a scene.
pub struct GltfScene {
    meshes: Vec<MeshData>,
    materials: material::Materials,
    nodes: Vec<nodes::NodeDesc>,
    roots: Vec<usize>,
    /// What is drawn differently from the file, one line each.
    pub notes: Vec<String>,
    /// Every file read: what hot reload watches.
    pub sources: Vec<PathBuf>,
}

/// Reads the glTF at `path`; its buffers and images must lie inside `asset_root`.
pub fn load(path: &Path, asset_root: &Path, options: Options) -> Result<GltfScene, LoadError> {
    read(document::read(path, asset_root)?, options)
}

/// A glTF's bytes (`origin` names it in errors) read as [`load`] reads a file, its URIs
/// resolved against `folder`, which they must stay inside.
pub fn parse(bytes: &[u8], origin: &str, folder: &Path, options: Options) -> Result<GltfScene, LoadError> {
    read(document::parse(bytes, origin, false, folder, folder)?, options)
}

fn read(mut asset: document::Asset, options: Options) -> Result<GltfScene, LoadError> {
    let origin = asset.origin.clone();
    let materials = material::materials(&mut asset);
    let meshes =
        meshes::meshes(&mut asset, &materials, options.crease_deg).map_err(|e| LoadError::value(&origin, e))?;
    let (nodes, roots) = nodes::nodes(&mut asset, options.scene).map_err(|e| LoadError::value(&origin, e))?;
    // Something to draw among the nodes the chosen scene reaches (a tree: checked above).
    let mut stack = roots.clone();
    let mut drawn = false;
    while let Some(i) = stack.pop() {
        drawn |= nodes[i].mesh.is_some_and(|m| !meshes[m].indices.is_empty());
        stack.extend(&nodes[i].children);
    }
    if !drawn {
        return Err(LoadError::value(&origin, "no triangles with non-zero area in the scene's nodes"));
    }
    Ok(GltfScene { meshes, materials, nodes, roots, notes: asset.notes, sources: asset.sources })
}

/// Where an inserted glTF's cameras and lights ended up in the scene graph.
pub struct Placed {
    /// The file's root nodes, as scene nodes.
    pub roots: Vec<NodeId>,
    pub cameras: Vec<(NodeId, Perspective)>,
    pub lights: Vec<(NodeId, Punctual)>,
}

impl GltfScene {
    /// Adds the file's nodes under `parent`, its meshes, materials and textures to `scene`;
    /// `material`: a material every mesh is drawn with instead of the file's. An error past
    /// the scene's material limit; textures past theirs are left out with a note.
    pub fn insert(
        mut self,
        scene: &mut Scene,
        parent: Option<NodeId>,
        material: Option<usize>,
    ) -> Result<Placed, String> {
        let (material_base, mesh_base) = (scene.materials.len(), scene.meshes.len());
        if material.is_none() {
            let count = self.materials.materials.len();
            if material_base + count > MAX_MATERIALS {
                return Err(format!(
                    "{material_base} scene and {count} glTF materials, at most {MAX_MATERIALS} are supported"
                ));
            }
            let room = MAX_TEXTURES.saturating_sub(scene.textures.len());
            let texture_base = scene.textures.len();
            for m in &mut self.materials.materials {
                m.texture = m.texture.filter(|&t| t < room).map(|t| texture_base + t);
            }
            if self.materials.textures.len() > room {
                self.notes.push(format!(
                    "{} textures left out: at most {MAX_TEXTURES} in a scene",
                    self.materials.textures.len() - room
                ));
            }
            scene.textures.extend(self.materials.textures.into_iter().take(room));
            scene.materials.extend(self.materials.materials);
        }
        for mut mesh in self.meshes {
            mesh.parts
                .iter_mut()
                .for_each(|p| p.material = p.material.filter(|_| material.is_none()).map(|m| material_base + m));
            scene.meshes.push(mesh);
        }
        if let Some(first) = scene.meshes.get_mut(mesh_base) {
            first.sources.extend(self.sources);
        }
        let mut placed = Placed { roots: Vec::new(), cameras: Vec::new(), lights: Vec::new() };
        let mut stack: Vec<(usize, Option<NodeId>)> = self.roots.iter().rev().map(|&r| (r, parent)).collect();
        while let Some((i, under)) = stack.pop() {
            let desc = &self.nodes[i];
            let shape = desc.mesh.map(|m| Shape::Mesh(mesh_base + m));
            let own = desc.mesh.and_then(|m| scene.meshes[mesh_base + m].parts.first()).and_then(|p| p.material);
            let node_material = material.or(own).unwrap_or(0);
            if scene.nodes.len() >= crate::scene::file::MAX_NODES {
                return Err(format!("more than {} nodes", crate::scene::file::MAX_NODES));
            }
            let id = scene.add(under, &desc.name, desc.local, shape, node_material);
            if under == parent {
                placed.roots.push(id);
            }
            placed.cameras.extend(desc.camera.map(|c| (id, c)));
            placed.lights.extend(desc.light.map(|l| (id, l)));
            stack.extend(desc.children.iter().rev().map(|&c| (c, Some(id))));
        }
        Ok(placed)
    }
}

impl Placed {
    /// The inserted nodes' bounding sphere (the union of the roots' subtrees), as of the
    /// scene's last `update_world`.
    pub fn sphere(&self, scene: &Scene) -> Option<(DVec3, f64)> {
        let spheres: Vec<(DVec3, f64)> =
            self.roots.iter().filter_map(|&r| scene.bounds.subtree.get(r).copied().flatten()).collect();
        let (lo, hi) = spheres
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), (c, r)| (l.min(*c - *r), h.max(*c + *r)));
        let center = (lo + hi) * 0.5;
        let radius = spheres.iter().map(|(c, r)| (*c - center).length() + r).fold(0.0, f64::max);
        (!spheres.is_empty()).then_some((center, radius))
    }

    /// The file's first perspective camera in the scene (after `update_world`): its eye, its
    /// −Z as the view direction, its +Y as up; the target where the view ray passes the
    /// scene's centre; an infinite far plane placed beyond the scene.
    pub fn camera(&self, scene: &Scene) -> Option<Camera> {
        self.cameras.first().map(|&(node, p)| self.camera_of(scene, node, p))
    }

    /// Every perspective camera of the file, named by its node, as [`camera`](Self::camera)
    /// places the first.
    pub fn viewpoints(&self, scene: &Scene) -> Vec<(String, Camera)> {
        self.cameras.iter().map(|&(node, p)| (scene.nodes[node].name.clone(), self.camera_of(scene, node, p))).collect()
    }

    fn camera_of(&self, scene: &Scene, node: NodeId, p: Perspective) -> Camera {
        let world = scene.nodes[node].world();
        let eye = world.transform_point3(DVec3::ZERO);
        let forward = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
        let (center, radius) = self.sphere(scene).unwrap_or((eye + forward, 1.0));
        let depth = (center - eye).dot(forward).max(p.znear * 10.0);
        let far = p.zfar.unwrap_or(((center - eye).length() + radius) * 2.0);
        Camera { eye, target: eye + forward * depth, up, fov_y_deg: p.yfov_deg, near: p.znear, far }
    }

    /// The file's lights in the scene (after `update_world`), at most `room`, with a note for
    /// those left out: directional lights as they are (lux as illum's unit irradiance), point
    /// and spot lights with their inverse-square falloff, range and cone, all shining down
    /// their node's −Z.
    pub fn lights(&self, scene: &Scene, room: usize) -> (Vec<Light>, Vec<String>) {
        let mut notes = Vec::new();
        let lights: Vec<Light> = self
            .lights
            .iter()
            .take(room)
            .map(|&(node, l)| {
                let world = scene.nodes[node].world();
                let kind = match l.kind {
                    PunctualKind::Directional => LightKind::Directional,
                    PunctualKind::Point => LightKind::Point,
                    PunctualKind::Spot => LightKind::Spot,
                };
                let vector = match kind {
                    LightKind::Directional => world.transform_vector3(DVec3::Z).normalize_or(DVec3::Y),
                    _ => world.transform_point3(DVec3::ZERO),
                };
                Light {
                    kind,
                    vector,
                    color: l.color,
                    intensity: l.intensity,
                    falloff: kind != LightKind::Directional,
                    range: l.range,
                    direction: world.transform_vector3(DVec3::NEG_Z).normalize_or(DVec3::NEG_Y),
                    inner_cone_deg: l.cone_deg.0,
                    outer_cone_deg: l.cone_deg.1,
                }
            })
            .collect();
        if self.lights.len() > room {
            notes.push(format!("{} lights left out: at most {MAX_LIGHTS} in a scene", self.lights.len() - room));
        }
        (lights, notes)
    }
}

#[cfg(test)]
mod tests {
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
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bytes)
        );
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
        let options = Options { scene: None, crease_deg: 35.0 };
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
        let options = Options { scene: None, crease_deg: 35.0 };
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
        let mut doc: serde_json::Value =
            serde_json::from_slice(&file(&QUAD, &[0, 1, 2], 4, json!([{"mesh": 0}]), textured)).unwrap();
        doc["meshes"][0]["primitives"][0]["material"] = json!(0);
        let bytes = serde_json::to_vec(&doc).unwrap();
        let options = Options { scene: None, crease_deg: 35.0 };
        let file = parse(&bytes, "test.gltf", Path::new("."), options).expect("loads without its textures");
        let notes = file.notes.join("\n");
        assert!(notes.contains("no-such-texture.png") && notes.contains("drawn with its base colour"), "{notes}");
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
        assert!(
            (l.vector - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12 && (l.direction - DVec3::NEG_Z).length() < 1e-12
        );
        assert!(
            (l.inner_cone_deg - 0.2f32.to_degrees() as f64).abs() < 1e-4
                && (l.outer_cone_deg - 0.4f32.to_degrees() as f64).abs() < 1e-4
        );
    }

    #[test]
    fn quantized_positions_read_as_their_integer_values() {
        // KHR_mesh_quantization: i16 positions, not normalized, scaled by the node.
        let mut doc: serde_json::Value = serde_json::from_slice(&file(
            &QUAD,
            &[0, 1, 2],
            4,
            json!([{"mesh": 0, "scale": [0.5, 0.5, 0.5]}]),
            json!({}),
        ))
        .unwrap();
        let ints: Vec<u8> =
            [[0i16, 0, 0, 7], [2, 0, 0, 7], [0, 2, 0, 7]].iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let mut bytes = ints.clone();
        bytes.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
        doc["buffers"][0] = json!({"byteLength": bytes.len(), "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes))});
        doc["bufferViews"] = json!([{"buffer": 0, "byteLength": ints.len(), "byteStride": 8}, {"buffer": 0, "byteOffset": ints.len(), "byteLength": 6}]);
        doc["accessors"][0] = json!({"bufferView": 0, "componentType": 5122, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [2, 2, 0]});
        doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
        // byteStride 8: each 6-byte element is followed by 2 bytes (7) that are not read.
        let (scene, _) = placed(&serde_json::to_vec(&doc).unwrap());
        let xs: Vec<f32> = scene.meshes[0].vertices.iter().map(|v| v[0].max(v[1])).collect();
        assert!(xs.contains(&2.0) && xs.contains(&0.0), "{xs:?}");
        let world = scene.nodes[0].world();
        assert!((world.transform_point3(DVec3::new(2.0, 0.0, 0.0)) - DVec3::X).length() < 1e-12);
    }
}
