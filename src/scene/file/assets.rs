//! A scene file's nodes that name files: an OBJ mesh, or a glTF scene placed under the node.
//! Both resolve against the scene file's folder and must stay inside its asset folder
//! ([`super::asset_root`]); their errors name the node and the line of its `path`.

use super::{at, NodeFile, Source};
use crate::files::{self, LoadError, LoadErrorKind};
use crate::scene::graph::{NodeId, Scene, Shape};
use crate::scene::mesh::Up;
use crate::scene::{gltf, MAX_LIGHTS, MAX_MATERIALS};
use std::path::{Path, PathBuf};

/// What an asset node gives: its path, crease angle and up axis.
pub struct Asset<'a> {
    pub path: &'a str,
    pub crease_angle_deg: Option<f64>,
    pub up: Up,
}

/// What the asset folder is, in the words of its error.
const ASSET_FOLDER: &str = "the scene file's folder, or the folder above it for a scene in a folder named scenes";

/// A folder as its error shows it: "." for the current one (a scene run from its own folder).
fn folder_name(folder: &Path) -> String {
    match folder.as_os_str().is_empty() {
        true => ".".into(),
        false => folder.display().to_string(),
    }
}

/// The node's file, checked: its crease angle in range, a scene on disk to resolve it
/// against, inside the asset folder. Returns the file, the asset folder and the crease angle.
fn resolve(
    node: &NodeFile,
    name: &str,
    asset: &Asset,
    src: &Source,
    kind: &str,
) -> Result<(PathBuf, PathBuf, Option<f64>), LoadError> {
    let origin = src.origin;
    let crease = asset.crease_angle_deg;
    if let Some(crease) = crease.filter(|c| !(0.0..=180.0).contains(c)) {
        let message = format!("node {}: crease_angle_deg {crease} must be in 0..=180", files::quote(name));
        return Err(at(src, node, "crease_angle_deg")(LoadError::value(origin, message)));
    }
    let folder = src.folder.ok_or_else(|| {
        let message = format!("node {}: {kind} files need a scene file on disk", files::quote(name));
        at(src, node, "path")(LoadError::value(origin, message))
    })?;
    let root = super::asset_root(folder);
    if !files::contained(Path::new(asset.path), folder, &root) {
        let (quoted, path) = (files::quote(name), files::quote(asset.path));
        let message = format!(
            "node {quoted}: {kind} path {path} must stay inside the asset folder {} ({ASSET_FOLDER})",
            folder_name(&root)
        );
        return Err(at(src, node, "path")(LoadError::path(origin, message)));
    }
    Ok((folder.join(asset.path), root, crease))
}

/// The error of a file the node names, placed at its `path`.
fn nested<'a>(src: &'a Source, node: &'a NodeFile, name: &'a str) -> impl Fn(LoadError) -> LoadError + 'a {
    move |source| {
        at(src, node, "path")(LoadError::new(
            src.origin,
            LoadErrorKind::Node { node: name.to_string(), source: Box::new(source) },
        ))
    }
}

/// An OBJ node's mesh, added to the scene with its MTL materials (unless the node names its
/// own material).
pub fn obj(scene: &mut Scene, node: &NodeFile, name: &str, asset: &Asset, src: &Source) -> Result<Shape, LoadError> {
    let (full, root, crease) = resolve(node, name, asset, src, "OBJ")?;
    let mut mesh = crate::scene::obj::load_with(&full, &root, crease).map_err(nested(src, node, name))?;
    mesh.turn_up(asset.up);
    mesh.adopt_materials(&mut scene.materials, &mut scene.textures, MAX_MATERIALS, node.material.is_some()).map_err(
        |e| at(src, node, "path")(LoadError::limit(src.origin, format!("node {}: {e}", files::quote(name)))),
    )?;
    scene.meshes.push(mesh);
    Ok(Shape::Mesh(scene.meshes.len() - 1))
}

/// A glTF node: the file's scene under node `id`, turned so `up` is +y, drawn with the node's
/// material if it names one, its lights after the scene's own.
pub fn gltf(
    scene: &mut Scene,
    id: NodeId,
    node: &NodeFile,
    name: &str,
    asset: &Asset,
    which: Option<usize>,
    src: &Source,
) -> Result<(), LoadError> {
    let (full, root, crease) = resolve(node, name, asset, src, "glTF")?;
    let options = gltf::Options { scene: which, crease_deg: crease };
    let file = gltf::load(&full, &root, options).map_err(nested(src, node, name))?;
    for note in &file.notes {
        eprintln!("illum: {}: {note}", full.display());
    }
    let material = node.material.as_ref().map(|_| scene.nodes[id].material);
    let limit =
        |e: String| at(src, node, "path")(LoadError::limit(src.origin, format!("node {}: {e}", files::quote(name))));
    let placed = file.insert(scene, Some(id), material).map_err(limit)?;
    for &r in &placed.roots {
        let mut local = *scene.nodes[r].local();
        local.rotation = asset.up.rotation() * local.rotation;
        local.translation = asset.up.rotation() * local.translation;
        scene.set_local(r, local);
    }
    scene.update_world();
    // Its cameras are viewpoints beside the scene file's own.
    scene.cameras.extend(placed.viewpoints(scene));
    let (lights, notes) = placed.lights(scene, MAX_LIGHTS.saturating_sub(scene.lights.len()));
    for note in notes {
        eprintln!("illum: {}: {note}", full.display());
    }
    scene.lights.extend(lights);
    Ok(())
}
