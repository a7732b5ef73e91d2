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
    /// The crease angle for normals a primitive lacks (`None`: its own shape's,
    /// `crease::auto_crease_deg`).
    pub crease_deg: Option<f64>,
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
    let mut log = std::mem::take(&mut asset.log);
    let (asset, origin) = (&asset, asset.origin.as_str());
    let materials = material::materials(asset, &mut log);
    let meshes =
        meshes::meshes(asset, &mut log, &materials, options.crease_deg).map_err(|e| LoadError::value(origin, e))?;
    let (nodes, roots) = nodes::nodes(asset, &mut log, options.scene).map_err(|e| LoadError::value(origin, e))?;
    // Something to draw among the nodes the chosen scene reaches (a tree: checked above).
    let mut stack = roots.clone();
    let mut drawn = false;
    while let Some(i) = stack.pop() {
        drawn |= nodes[i].mesh.is_some_and(|m| !meshes[m].indices.is_empty());
        stack.extend(&nodes[i].children);
    }
    if !drawn {
        return Err(LoadError::value(origin, "no triangles with non-zero area in the scene's nodes"));
    }
    Ok(GltfScene { meshes, materials, nodes, roots, notes: log.notes, sources: log.sources })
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
                let moved = |t: usize| (t < room).then_some(texture_base + t);
                m.texture = m.texture.and_then(moved);
                m.maps.map_textures(moved);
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
                    // KHR_lights_punctual says nothing of shadows: `--shadows on` casts them.
                    shadows: false,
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
mod tests;
