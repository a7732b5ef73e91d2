//! Scene files (JSON): nodes, meshes, materials, lights and camera, with defaults for what a
//! scene omits. Unknown fields and invalid values are errors naming the file, line and field.

use super::camera::Camera;
use super::emitter::{self, Emitter, EmitterFile, Simulation};
use super::graph::{NodeId, Scene, Shape, Tessellation, Transform};
use super::light::Light;
use super::material::Material;
use super::{MAX_LIGHTS, MAX_MATERIALS};
use crate::files::{self, LoadError};
use glam::{DQuat, DVec3};
use serde::Deserialize;
use std::path::Path;

mod assets;
mod errors;
use errors::explain;

pub const SCENE_VERSION: u32 = 1;

/// Scene files larger than this are refused (the demo is 3 kB; 100,000 nodes fit in 16 MB).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub version: u32,
    #[serde(default)]
    pub camera: Camera,
    #[serde(default = "default_lights")]
    pub lights: Vec<Light>,
    #[serde(default)]
    pub materials: Vec<Material>,
    #[serde(default)]
    pub nodes: Vec<NodeFile>,
    /// Particle emitters, each attached to a node by name.
    #[serde(default)]
    pub emitters: Vec<EmitterFile>,
    #[serde(default)]
    pub simulation: Simulation,
    /// The light from an environment: `"neutral"`, `"off"`, or a Radiance `.hdr` relative to
    /// the file's folder.
    #[serde(default)]
    pub environment: Option<String>,
}

fn default_lights() -> Vec<Light> {
    vec![Light::default()]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ShapeFile {
    Sphere {
        #[serde(default = "one")]
        radius: f64,
        /// `[slices, stacks]`; omitted: chosen from screen-space error.
        #[serde(default)]
        tessellation: Option<[u32; 2]>,
    },
    Plane {
        #[serde(default = "one")]
        size: f64,
    },
    Cube {
        #[serde(default = "one")]
        size: f64,
    },
    /// An OBJ file, relative to the scene file's folder. Where it has no normals they are
    /// made with creases sharper than `crease_angle_deg` (default: from the mesh's shape,
    /// `crease::auto_crease_deg`).
    Obj {
        path: String,
        #[serde(default)]
        crease_angle_deg: Option<f64>,
        /// The model's up axis (`"z"` for most scans), turned to +y; default `"y"`.
        #[serde(default)]
        up: super::mesh::Up,
    },
    /// A glTF 2.0 file (`.gltf` or `.glb`), relative to the scene file's folder: its scene
    /// (`scene`, default the file's default scene) as children of this node, turned so `up`
    /// is +y.
    Gltf {
        path: String,
        #[serde(default)]
        scene: Option<usize>,
        #[serde(default)]
        up: super::mesh::Up,
        #[serde(default)]
        crease_angle_deg: Option<f64>,
    },
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeFile {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub translation: [f64; 3],
    /// Euler angles in degrees, applied Y, then X, then Z.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
    #[serde(default = "unit_scale")]
    pub scale: [f64; 3],
    #[serde(default)]
    pub shape: Option<ShapeFile>,
    /// Material name; omitted: the first material (or the default one).
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default = "yes")]
    pub visible: bool,
    #[serde(default)]
    pub children: Vec<NodeFile>,
}

fn unit_scale() -> [f64; 3] {
    [1.0, 1.0, 1.0]
}

fn yes() -> bool {
    true
}

/// Loads a scene file from disk; OBJ paths resolve against its folder.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let text = files::read_text(path, MAX_SCENE_BYTES)?;
    let folder = path.parent().unwrap_or(Path::new("."));
    parse(&text, &path.display().to_string(), Some(folder))
}

/// Parses scene JSON. `origin` names the file in errors; `folder` is where OBJ paths resolve
/// (`None`: OBJ nodes are an error).
pub fn parse(text: &str, origin: &str, folder: Option<&Path>) -> Result<Scene, LoadError> {
    let text = files::strip_bom(text);
    let file: SceneFile = serde_json::from_str(text).map_err(|e| explain(text, origin, &e))?;
    if file.version != SCENE_VERSION {
        let message = format!("unsupported scene version {} (this build reads version {SCENE_VERSION})", file.version);
        return Err(LoadError::value(origin, message));
    }
    let mut scene = Scene { camera: file.camera, lights: file.lights, materials: file.materials, ..Scene::default() };
    if scene.materials.is_empty() {
        scene.materials.push(Material::default());
    }
    if scene.materials.len() > MAX_MATERIALS {
        let message = format!("{} materials, at most {MAX_MATERIALS} are supported", scene.materials.len());
        return Err(LoadError::limit(origin, message));
    }
    for m in &scene.materials {
        m.validate().map_err(|e| LoadError::value(origin, e))?;
    }
    if scene.lights.len() > MAX_LIGHTS {
        return Err(LoadError::limit(
            origin,
            format!("{} lights, at most {MAX_LIGHTS} are supported", scene.lights.len()),
        ));
    }
    for (i, l) in scene.lights.iter().enumerate() {
        if l.range.is_some() && !l.falloff {
            let message = format!(
                "light {i}: a range without \"falloff\": true (the range is the end of the falloff's window, \
                 KHR_lights_punctual): add \"falloff\": true, or leave the range out"
            );
            return Err(LoadError::value(origin, message).at_line_of(text, &["lights", "range"]));
        }
        l.validate().map_err(|e| LoadError::value(origin, format!("light {i} {e}")).at_line_of(text, &["lights"]))?;
        // The GPU receives colour × intensity and the vector in f32.
        let (radiance, vector) = (l.radiance().abs().max_element(), l.vector.abs().max_element());
        if !f32_finite(&[radiance, vector]) {
            let message = format!(
                "light {i}: colour × intensity ({radiance:e}) or position ({vector:e}) is beyond the f32 range ({:e})",
                f32::MAX
            );
            return Err(LoadError::value(origin, message).at_line_of(text, &["lights"]));
        }
    }
    let c = &scene.camera;
    let finite = [c.fov_y_deg, c.near, c.far].iter().all(|v| v.is_finite());
    if !(c.eye.is_finite() && c.target.is_finite() && c.up.is_finite() && finite) {
        return Err(LoadError::value(origin, "camera has a non-finite value"));
    }
    check_camera(c, text, origin)?;
    scene.environment = match file.environment.as_deref() {
        None => None,
        Some("neutral") => Some(super::graph::EnvironmentKey::Neutral),
        Some("off") => Some(super::graph::EnvironmentKey::Off),
        Some(name) => {
            let at = |e: LoadError| e.at_line_of(text, &["environment"]);
            let Some(folder) = folder else {
                return Err(at(LoadError::value(origin, "environment: a file needs the scene file's folder")));
            };
            let path = folder.join(name);
            if !path.is_file() {
                let message = format!("environment: {} is not a file (\"neutral\", \"off\" or a .hdr)", path.display());
                return Err(at(LoadError::value(origin, message)));
            }
            Some(super::graph::EnvironmentKey::File(path))
        }
    };
    let src = Source { origin, text, folder };
    for node in &file.nodes {
        add_node(&mut scene, None, node, &src)?;
    }
    scene.update_world();
    add_emitters(&mut scene, &file.emitters, &file.simulation, text, origin)?;
    Ok(scene)
}

/// Resolves the emitters' node and material names and checks every value at its line.
fn add_emitters(
    scene: &mut Scene,
    emitters: &[EmitterFile],
    simulation: &Simulation,
    text: &str,
    origin: &str,
) -> Result<(), LoadError> {
    simulation.validate().map_err(|e| LoadError::value(origin, e).at_line_of(text, &["simulation"]))?;
    scene.simulation = simulation.clone();
    for (i, f) in emitters.iter().enumerate() {
        let name = if f.name.is_empty() { format!("emitter{i}") } else { f.name.clone() };
        let at = |message: String| LoadError::value(origin, message).at_line_of(text, &["emitters", &f.node]);
        let node =
            scene.nodes.iter().position(|n| n.name == f.node).ok_or_else(|| {
                at(format!("emitter {}: no node named {}", files::quote(&name), files::quote(&f.node)))
            })?;
        let material =
            match &f.material {
                None => scene.nodes[node].material,
                Some(m) => scene.materials.iter().position(|x| &x.name == m).ok_or_else(|| {
                    at(format!("emitter {}: unknown material {}", files::quote(&name), files::quote(m)))
                })?,
            };
        let e = Emitter {
            name,
            node,
            shape: f.shape,
            rate: f.rate,
            lifetime: f.lifetime,
            speed: f.speed,
            cone_deg: f.cone_deg,
            radius: f.radius,
            material,
            max_count: f.max_count,
            drag: f.drag,
            turbulence: f.turbulence,
            turbulence_scale: f.turbulence_scale,
            restitution: f.restitution,
            friction: f.friction,
        };
        e.validate(scene.simulation.time_step).map_err(at)?;
        scene.emitters.push(e);
    }
    emitter::validate_all(&scene.emitters).map_err(|e| LoadError::limit(origin, e).at_line_of(text, &["emitters"]))?;
    // Particles are stored relative to the first emitter's node: full f32 precision there.
    if let Some(first) = scene.emitters.first() {
        scene.simulation.origin = scene.nodes[first.node].world().w_axis.truncate();
    }
    Ok(())
}

/// Camera values no projection can use are errors at their line: fov in (0°, 180°), near > 0,
/// far > near; and every value must fit in f32 once made camera-relative.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > lo)` is meant: NaN fails too
fn check_camera(c: &Camera, text: &str, origin: &str) -> Result<(), LoadError> {
    let at = |key: &str, message: String| LoadError::value(origin, message).at_line_of(text, &["camera", key]);
    if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
        return Err(at("fov_y_deg", format!("camera fov_y_deg {} must be between 0 and 180 degrees", c.fov_y_deg)));
    }
    if !(c.near > 0.0) {
        return Err(at("near", format!("camera near {} must be positive", c.near)));
    }
    if !(c.far > c.near) {
        return Err(at("far", format!("camera far {} must be beyond near {}", c.far, c.near)));
    }
    if !f32_finite(&[c.near, c.far]) || !f32_finite(&c.eye.to_array()) || !f32_finite(&c.target.to_array()) {
        return Err(LoadError::value(origin, "camera has a value beyond the f32 range").at_line_of(text, &["camera"]));
    }
    Ok(())
}

/// Whether every value stays finite as the f32 the GPU receives.
fn f32_finite(values: &[f64]) -> bool {
    values.iter().all(|&v| (v as f32).is_finite())
}

/// Where a scene's nodes come from: the file's name for errors, its text (for their lines),
/// the folder its OBJ paths resolve against (`None`: OBJ nodes are an error).
struct Source<'a> {
    origin: &'a str,
    text: &'a str,
    folder: Option<&'a Path>,
}

/// Places an error of `node` at the line of its key `field`.
fn at<'a>(src: &'a Source, node: &'a NodeFile, field: &'a str) -> impl Fn(LoadError) -> LoadError + 'a {
    move |e| e.at_node_field(src.text, &node.name, field)
}

/// Adds `node` and its children under `parent`. Each error names the node, and the line of
/// the key it is about.
fn add_node(scene: &mut Scene, parent: Option<NodeId>, node: &NodeFile, src: &Source) -> Result<(), LoadError> {
    let origin = src.origin;
    let name = if node.name.is_empty() { format!("node{}", scene.nodes.len()) } else { node.name.clone() };
    let finite = node.translation.iter().chain(&node.rotation_deg).chain(&node.scale).all(|v| (*v as f32).is_finite());
    if !finite {
        let message = format!("node {}: translation, rotation_deg and scale must be finite", files::quote(&name));
        return Err(at(src, node, "translation")(LoadError::value(origin, message)));
    }
    let [rx, ry, rz] = node.rotation_deg.map(f64::to_radians);
    let local = Transform {
        translation: DVec3::from(node.translation),
        rotation: DQuat::from_euler(glam::EulerRot::YXZ, ry, rx, rz),
        scale: DVec3::from(node.scale),
    };
    let material = match &node.material {
        None => 0,
        Some(m) => scene.materials.iter().position(|x| &x.name == m).ok_or_else(|| {
            let message = format!("node {}: unknown material {}", files::quote(&name), files::quote(m));
            at(src, node, "material")(LoadError::value(origin, message))
        })?,
    };
    let shape = match &node.shape {
        None => None,
        Some(ShapeFile::Sphere { radius, tessellation }) => {
            positive(*radius, origin, &name, "radius").map_err(at(src, node, "radius"))?;
            let tessellation = match tessellation {
                None => Tessellation::Auto,
                Some([slices, stacks]) if (3..=1024).contains(slices) && (2..=1024).contains(stacks) => {
                    Tessellation::Fixed { slices: *slices, stacks: *stacks }
                }
                Some(t) => {
                    let message = format!(
                        "node {}: tessellation {t:?} out of range (slices 3..=1024, stacks 2..=1024)",
                        files::quote(&name)
                    );
                    return Err(at(src, node, "tessellation")(LoadError::value(origin, message)));
                }
            };
            Some(Shape::Sphere { radius: *radius, tessellation })
        }
        Some(ShapeFile::Plane { size }) => {
            positive(*size, origin, &name, "size").map_err(at(src, node, "size"))?;
            Some(Shape::Plane { size: *size })
        }
        Some(ShapeFile::Cube { size }) => {
            positive(*size, origin, &name, "size").map_err(at(src, node, "size"))?;
            Some(Shape::Cube { size: *size })
        }
        Some(ShapeFile::Obj { path, crease_angle_deg, up }) => {
            let asset = assets::Asset { path, crease_angle_deg: *crease_angle_deg, up: *up };
            Some(assets::obj(scene, node, &name, &asset, src)?)
        }
        Some(ShapeFile::Gltf { .. }) => None,
    };
    if scene.nodes.len() >= MAX_NODES {
        return Err(LoadError::limit(origin, format!("more than {MAX_NODES} nodes")));
    }
    let id = scene.add(parent, &name, local, shape, material);
    scene.nodes[id].visible = node.visible;
    if let Some(ShapeFile::Gltf { path, scene: which, up, crease_angle_deg }) = &node.shape {
        let asset = assets::Asset { path, crease_angle_deg: *crease_angle_deg, up: *up };
        assets::gltf(scene, id, node, &name, &asset, *which, src)?;
    }
    for child in &node.children {
        add_node(scene, Some(id), child, src)?;
    }
    Ok(())
}

/// The asset folder of a scene: `assets/` for a scene in `assets/scenes/`, else the scene's
/// own folder. OBJ and material files must stay inside it.
pub fn asset_root(scene_folder: &Path) -> std::path::PathBuf {
    if scene_folder.file_name().is_some_and(|n| n == "scenes") {
        if let Some(parent) = scene_folder.parent() {
            return parent.to_path_buf();
        }
    }
    scene_folder.to_path_buf()
}

/// Nodes a scene may hold (the node uniform buffer grows to fit; this bounds hostile files).
pub const MAX_NODES: usize = 100_000;

fn positive(v: f64, origin: &str, name: &str, field: &str) -> Result<(), LoadError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(LoadError::value(
            origin,
            format!("node {}: {field} must be a positive number, got {v}", files::quote(name)),
        ))
    }
}
