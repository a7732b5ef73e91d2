//! Resolves the scene a command renders: the built-in demo, a scene file or a bare OBJ; warns
//! once about camera values the renderer will clamp.

use crate::scene::camera::Camera;
use crate::scene::graph::{Scene, Shape, Transform};
use crate::scene::{demo, file, obj, LoadError};
use glam::DVec3;
use std::path::Path;

pub fn load(path: Option<&Path>) -> Result<Scene, LoadError> {
    load_with(path, None)
}

/// [`load`]; `crease_deg` is the crease angle for a bare OBJ without normals (default 35°;
/// scene files give it per OBJ node).
pub fn load_with(path: Option<&Path>, crease_deg: Option<f64>) -> Result<Scene, LoadError> {
    let crease = crease_deg.unwrap_or(crate::scene::mesh::DEFAULT_CREASE_DEG);
    let scene = match path {
        None => demo::demo(),
        Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) => load_obj(p, crease),
        Some(p) => file::load(p),
    }?;
    let origin = path.map_or_else(|| "the demo scene".to_string(), |p| p.display().to_string());
    for note in scene.camera.sanitize_notes() {
        eprintln!("illum: {origin}: camera {note}");
    }
    Ok(scene)
}

/// A bare OBJ on the default stage: the demo's lights, a floor under it, the camera fitted.
fn load_obj(path: &Path, crease_deg: f64) -> Result<Scene, LoadError> {
    let folder = path.parent().unwrap_or(Path::new("."));
    let mesh = obj::load_with(path, folder, crease_deg)?;
    let (lo, hi) = mesh.bounds().ok_or_else(|| LoadError::value(path.display().to_string(), "empty mesh"))?;
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let center = (lo + hi) * 0.5;
    // Any positive size frames: a model 2e-10 wide is scaled up like one 2e3 wide.
    let radius = ((hi - lo).length() * 0.5).max(f32::MIN_POSITIVE as f64);
    let mut scene = demo::demo()?;
    let stage = scene.materials.iter().position(|m| m.name == "stage").unwrap_or(0);
    let oak = scene.materials.iter().position(|m| m.name == "oak").unwrap_or(0);
    scene.nodes.clear();
    scene.meshes = vec![mesh];
    // Scale the model to radius 1, resting on the floor at y = 0.
    let s = 1.0 / radius;
    let t = Transform {
        translation: DVec3::new(-center.x * s, -lo.y * s, -center.z * s),
        scale: DVec3::splat(s),
        ..Transform::default()
    };
    scene.add(None, "floor", Transform::default(), Some(Shape::Plane { size: 14.0 }), stage);
    scene.add(None, "model", t, Some(Shape::Mesh(0)), oak);
    let height = (hi.y - lo.y) * s;
    let target = DVec3::new(0.0, height * 0.5, 0.0);
    scene.camera = Camera { eye: target + DVec3::new(0.0, 0.9, 3.4), target, ..Camera::default() };
    scene.update_world();
    Ok(scene)
}
