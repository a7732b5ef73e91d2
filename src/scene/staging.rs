//! Resolves the scene a command renders: the built-in demo, a scene file or a bare OBJ; warns
//! once about camera values the renderer will clamp.

use crate::scene::camera::Camera;
use crate::scene::graph::{Scene, Shape, Transform};
use crate::scene::mesh::{MeshData, Up};
use crate::scene::{demo, file, gltf, obj, LoadError, MAX_LIGHTS};
use glam::DVec3;
use std::path::Path;

/// Whether `path` names a bare OBJ (by its extension) rather than a scene file.
pub fn is_obj(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"))
}

/// Whether `path` names a bare model (OBJ or glTF, by its extension), which illum stages,
/// rather than a scene file.
pub fn is_model(path: &Path) -> bool {
    is_obj(path) || gltf::is_gltf(path)
}

/// Formats people bring that illum does not read, by extension, and what each is.
const FOREIGN: &[(&str, &str)] = &[
    ("fbx", "an Autodesk FBX file"),
    ("dae", "a COLLADA scene"),
    ("ply", "a PLY mesh"),
    ("stl", "an STL mesh"),
    ("3ds", "a 3ds Max scene"),
    ("blend", "a Blender file"),
    ("usd", "a USD scene"),
    ("usda", "a USD scene"),
    ("usdc", "a USD scene"),
    ("usdz", "a USD scene"),
    ("abc", "an Alembic file"),
];

/// What illum reads, for the errors about what it does not.
pub const READS: &str =
    "illum reads Wavefront OBJ models (.obj), glTF 2.0 scenes (.gltf, .glb) and illum scene files (.json: docs/scene-format.md)";

/// The error for a file of a kind illum does not read, by its extension.
fn foreign(path: &Path) -> Option<LoadError> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    let (_, what) = FOREIGN.iter().find(|(e, _)| *e == ext)?;
    Some(LoadError::value(
        path.display().to_string(),
        format!("this is {what} (.{ext}), not a file illum reads; {READS}"),
    ))
}

pub fn load(path: Option<&Path>) -> Result<Scene, LoadError> {
    load_with(path, ObjOptions::default())
}

/// How a bare OBJ is read (scene files give both per OBJ node).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjOptions {
    /// The crease angle for normals the file lacks (`None`: from the mesh's shape).
    pub crease_deg: Option<f64>,
    /// The model's up axis, turned to +y.
    pub up: Up,
}

/// [`load`] with `options` for a bare OBJ.
pub fn load_with(path: Option<&Path>, options: ObjOptions) -> Result<Scene, LoadError> {
    let crease = options.crease_deg;
    let scene = match path {
        None => demo::demo(),
        Some(p) if is_obj(p) => load_obj(p, crease, options.up),
        Some(p) if gltf::is_gltf(p) => load_gltf(p, crease, options.up),
        Some(p) => match foreign(p) {
            Some(e) => Err(e),
            None => file::load(p),
        },
    }?;
    let origin = path.map_or_else(|| "the demo scene".to_string(), |p| p.display().to_string());
    for note in scene.camera.sanitize_notes() {
        eprintln!("illum: {origin}: camera {note}");
    }
    Ok(scene)
}

/// A bare OBJ on the default stage: the demo's lights, a floor under it, the model scaled to
/// a bounding radius of 1 and standing on the floor, its wood rings sized to the model, and
/// the camera framing it (see [`frame`]).
fn load_obj(path: &Path, crease_deg: Option<f64>, up: Up) -> Result<Scene, LoadError> {
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut mesh = obj::load_with(path, folder, crease_deg)?;
    mesh.turn_up(up);
    stage(mesh, path)
}

/// The default stage around `mesh`, loaded from `path` (named in errors); see [`load_obj`].
pub fn stage(mesh: MeshData, path: &Path) -> Result<Scene, LoadError> {
    let (lo, hi) = mesh.bounds().ok_or_else(|| LoadError::value(path.display().to_string(), "empty mesh"))?;
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let t = standing(lo, hi, glam::DQuat::IDENTITY);
    let radius = 1.0 / t.scale.x;
    let (mut scene, stage) = empty_stage()?;
    let oak = scene.materials.iter().position(|m| m.name == "oak").unwrap_or(0);
    // Wood is computed in the mesh's own units: rings per model, not per unit of its file.
    let mut wood = scene.materials[oak].clone();
    wood.name = "oak, sized to the model".into();
    wood.wood_frequency /= radius;
    scene.materials.push(wood);
    let wood = scene.materials.len() - 1;
    // Its MTL materials where it has them (else the wood sized to it).
    let mut mesh = mesh;
    let origin = path.display().to_string();
    mesh.adopt_materials(&mut scene.materials, &mut scene.textures, crate::scene::MAX_MATERIALS, false)
        .map_err(|e| LoadError::limit(origin, e))?;
    scene.meshes = vec![mesh];
    add_floor(&mut scene, stage);
    scene.add(None, "model", t, Some(Shape::Mesh(0)), wood);
    scene.update_world();
    scene.camera = framing(&scene);
    Ok(scene)
}

/// The demo's stage with nothing on it — no nodes, and no emitters (the demo's sawdust belonged
/// to its nodes) — and the index of its stage material.
fn empty_stage() -> Result<(Scene, usize), LoadError> {
    let mut scene = demo::demo()?;
    let stage = scene.materials.iter().position(|m| m.name == "stage").unwrap_or(0);
    // A model's own shadows are `--shadows on`'s: by default its thin parts' shadows on
    // themselves are what a map's normal offset loses first (docs/methods.md).
    for light in &mut scene.lights {
        light.shadows = false;
    }
    scene.nodes.clear();
    scene.emitters.clear();
    Ok((scene, stage))
}

/// The transform that stands a model of bounds `lo`..`hi` (after `rotation`) on the floor:
/// scaled to a bounding radius of 1, centred over the origin, its lowest point at y = 0. Any
/// positive size is scaled: a model 2e-10 wide like one 2e3 wide.
fn standing(lo: DVec3, hi: DVec3, rotation: glam::DQuat) -> Transform {
    let center = (lo + hi) * 0.5;
    let s = 1.0 / ((hi - lo).length() * 0.5).max(f32::MIN_POSITIVE as f64);
    Transform { translation: DVec3::new(-center.x * s, -lo.y * s, -center.z * s), scale: DVec3::splat(s), rotation }
}

/// The stage's floor, [`FLOOR_GAP`] under a standing model.
fn add_floor(scene: &mut Scene, stage: usize) {
    let floor = Transform { translation: DVec3::new(0.0, -FLOOR_GAP, 0.0), ..Transform::default() };
    scene.add(None, "floor", floor, Some(Shape::Plane { size: 14.0 }), stage);
}

/// The framing camera ([`frame`]) around the scene's mesh vertices where they stand.
fn framing(scene: &Scene) -> Camera {
    frame(&mesh_points(scene), Camera::default().fov_y_deg)
}

/// A bare glTF on the default stage, as a bare OBJ (see [`stage`]): its scene under one node
/// that turns it `up`, scales it to a bounding radius of 1 and stands it on the floor, with its
/// own materials; its first camera as the starting view (else the framing camera), its lights
/// where it has any (else the demo's).
fn load_gltf(path: &Path, crease_deg: Option<f64>, up: Up) -> Result<Scene, LoadError> {
    let origin = path.display().to_string();
    let folder = path.parent().unwrap_or(Path::new("."));
    let file = gltf::load(path, folder, gltf::Options { scene: None, crease_deg })?;
    for note in &file.notes {
        eprintln!("illum: {origin}: {note}");
    }
    let (mut scene, stage) = empty_stage()?;
    let turned = Transform { rotation: up.rotation(), ..Transform::default() };
    let model = scene.add(None, "model", turned, None, stage);
    let placed = file.insert(&mut scene, Some(model), None).map_err(|e| LoadError::limit(&origin, e))?;
    scene.update_world();
    let points = mesh_points(&scene);
    let (lo, hi) = points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| (l.min(*p), h.max(*p)));
    scene.set_local(model, standing(lo, hi, up.rotation()));
    add_floor(&mut scene, stage);
    scene.update_world();
    scene.camera = placed.camera(&scene).unwrap_or_else(|| framing(&scene));
    scene.cameras = placed.viewpoints(&scene);
    let (lights, notes) = placed.lights(&scene, MAX_LIGHTS);
    for note in notes {
        eprintln!("illum: {origin}: {note}");
    }
    if !lights.is_empty() {
        scene.lights = lights;
    }
    Ok(scene)
}

/// The world positions of the scene's mesh vertices (about 20,000 of them at most, spread
/// over every mesh node), for the framing.
fn mesh_points(scene: &Scene) -> Vec<DVec3> {
    let drawn = |n: &crate::scene::graph::Node| match n.shape {
        Some(Shape::Mesh(m)) => Some((n.world(), &scene.meshes[m])),
        _ => None,
    };
    let total: usize = scene.nodes.iter().filter_map(drawn).map(|(_, m)| m.vertices.len()).sum();
    let step = (total / 20_000).max(1);
    let mut points = Vec::new();
    for (world, mesh) in scene.nodes.iter().filter_map(drawn) {
        let positions = mesh.vertices.iter().step_by(step);
        points.extend(positions.map(|v| world.transform_point3(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))));
    }
    points
}

/// How far the stage floor lies below a bare model's lowest point, in the units of its
/// bounding radius (1): a flat model, or a model's flat base, would otherwise share the
/// floor's plane and z-fight with it (floor-coloured specks over the model, no contour line
/// where they meet). Far above depth precision at any framing, far below a visible gap.
pub const FLOOR_GAP: f64 = 2e-3;

/// Share of the view's height (and of a 16:9 view's width) the model fills.
pub const FRAME_FILL: f64 = 2.0 / 3.0;

/// A camera looking at `points` (a model's vertices) from a three-quarter view above (35°
/// around, 25° up), centred on their projection, at the distance where their projected
/// bounding box fills [`FRAME_FILL`] of the height or of a 16:9 width, whichever is reached
/// first: the model's own outline, not its bounding sphere or box, so round, long and flat
/// models all fill the view.
pub fn frame(points: &[DVec3], fov_y_deg: f64) -> Camera {
    let (azimuth, elevation) = (35f64.to_radians(), 25f64.to_radians());
    let dir = DVec3::new(azimuth.sin() * elevation.cos(), elevation.sin(), azimuth.cos() * elevation.cos());
    let (lo, hi) = points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| (l.min(*p), h.max(*p)));
    let mut center = (lo + hi) * 0.5;
    let radius = ((hi - lo) * 0.5).length().max(f64::MIN_POSITIVE);
    let camera_at = |center: DVec3, d: f64| Camera {
        eye: center + dir * d,
        target: center,
        near: (d - radius).max(d * 1e-3) * 0.5,
        far: (d + radius) * 4.0 + 20.0 * radius,
        fov_y_deg,
        ..Camera::default()
    };
    // The projected bounding box in NDC at a 16:9 aspect: (min x, max x, min y, max y).
    let projected = |c: &Camera| {
        let m = c.projection(16.0 / 9.0, true) * c.view();
        points.iter().fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |b, p| {
            let q = m * p.extend(1.0);
            let (x, y) = (q.x / q.w, q.y / q.w);
            [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)]
        })
    };
    let mut distance = radius * 3.0;
    for _ in 0..3 {
        // Bisection on the distance (the outline shrinks as it grows), from just outside the
        // bounding sphere; then the target moves to centre the outline, and again.
        let fill = |d: f64| {
            let b = projected(&camera_at(center, d));
            ((b[1] - b[0]) / 2.0).max((b[3] - b[2]) / 2.0)
        };
        let (mut near, mut far) = (radius * 1.01, radius * 1e3);
        for _ in 0..50 {
            let mid = (near * far).sqrt();
            if fill(mid) > FRAME_FILL {
                near = mid;
            } else {
                far = mid;
            }
        }
        distance = far;
        let c = camera_at(center, distance);
        let b = projected(&c);
        // NDC offset → world offset in the view plane at the target's depth.
        let half_h = distance * (fov_y_deg.to_radians() / 2.0).tan();
        let right = (c.target - c.eye).cross(DVec3::Y).normalize();
        let up = right.cross(c.target - c.eye).normalize();
        let (ox, oy) = ((b[0] + b[1]) / 2.0, (b[2] + b[3]) / 2.0);
        // Vulkan NDC y points down.
        center += right * (ox * half_h * 16.0 / 9.0) - up * (oy * half_h);
    }
    camera_at(center, distance)
}
