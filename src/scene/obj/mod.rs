//! OBJ meshes through tobj, made safe: read as a regular, bounded file; the syntax seen in
//! the wild normalized first (CR-only line ends, trailing `#` comments, `\` continuations;
//! `vp`, `l` and `p` lines dropped with a note); a line-numbered pre-check (finite numbers in
//! f32 range, indices in range), size and vertex caps, material files kept inside the asset
//! folder (lexically and through symlinks), zero-area triangles dropped and missing or
//! mismatched normals generated with a crease angle.

use super::material::Material;
use super::mesh::MeshData;
use super::texture::TextureData;
use crate::files::{self, LoadError};
use glam::Vec3;
use std::path::Path;

/// OBJ files larger than this are refused: 1 GiB holds ordinary scans (the Stanford XYZ RGB
/// dragon's 7.2 million triangles fit) and bounds the memory a file
/// can make illum take; what is not a regular file never gets this far (`crate::files`).
pub const MAX_FILE_BYTES: u64 = 1 << 30;
pub const MAX_MTL_BYTES: u64 = 4 << 20;
pub const MAX_VERTICES: usize = 16_000_000;

/// Files above this size print their load stages on stderr.
mod polygon;
mod text;
use text::{normalize, precheck};

const REPORT_BYTES: usize = 8 << 20;

/// Where a load's time went (seconds).
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadTimes {
    pub read: f64,
    /// The line checks and tobj's parse.
    pub parse: f64,
    /// Index checks, degenerate faces and (where the file has none) crease-angle normals.
    pub normals: f64,
}

/// Loads `path` with the default crease angle ([`load_with`]).
pub fn load(path: &Path, asset_root: &Path) -> Result<MeshData, LoadError> {
    load_with(path, asset_root, None)
}

/// Loads `path`; `mtllib` files must stay inside `asset_root`; missing normals are made with
/// creases sharper than `crease_deg` degrees (`mesh::crease_normals`). Notes about what was
/// dropped go to stderr, one line each.
pub fn load_with(path: &Path, asset_root: &Path, crease_deg: Option<f64>) -> Result<MeshData, LoadError> {
    load_timed(path, asset_root, crease_deg).map(|(mesh, _)| mesh)
}

/// [`load_with`], with the time of each stage; a file over 8 MB says on stderr what it is
/// doing (a progress line) and where the time went.
pub fn load_timed(path: &Path, asset_root: &Path, crease_deg: Option<f64>) -> Result<(MeshData, LoadTimes), LoadError> {
    let started = std::time::Instant::now();
    let origin = path.display().to_string();
    let bytes = files::read_bytes(path, MAX_FILE_BYTES)?;
    let large = bytes.len() > REPORT_BYTES;
    if large {
        eprintln!("illum: {origin}: loading {:.1} MB of OBJ…", bytes.len() as f64 / 1e6);
    }
    let read = started.elapsed().as_secs_f64();
    let base = path.parent().unwrap_or(Path::new("."));
    let (mut mesh, notes, mut times) = parse_timed(&bytes, &origin, base, asset_root, crease_deg)?;
    mesh.sources.insert(0, path.to_path_buf());
    times.read = read;
    for note in notes {
        eprintln!("illum: {origin}: {note}");
    }
    if large {
        eprintln!(
            "illum: {origin}: {} triangles, {} vertices: read {:.2} s, parse {:.2} s, normals {:.2} s",
            mesh.triangle_count(),
            mesh.vertices.len(),
            times.read,
            times.parse,
            times.normals
        );
    }
    Ok((mesh, times))
}

/// Parses OBJ bytes; `origin` names the file in errors, `base` is where mtllib paths resolve.
pub fn parse(bytes: &[u8], origin: &str, base: &Path, asset_root: &Path) -> Result<MeshData, LoadError> {
    parse_with_notes(bytes, origin, base, asset_root, None).map(|(mesh, _)| mesh)
}

/// [`parse`] with a crease angle for generated normals, also returning a note for each kind
/// of line it dropped.
pub fn parse_with_notes(
    bytes: &[u8],
    origin: &str,
    base: &Path,
    asset_root: &Path,
    crease_deg: Option<f64>,
) -> Result<(MeshData, Vec<String>), LoadError> {
    parse_timed(bytes, origin, base, asset_root, crease_deg).map(|(mesh, notes, _)| (mesh, notes))
}

fn parse_timed(
    bytes: &[u8],
    origin: &str,
    base: &Path,
    asset_root: &Path,
    crease_deg: Option<f64>,
) -> Result<(MeshData, Vec<String>, LoadTimes), LoadError> {
    let started = std::time::Instant::now();
    let (text, notes) = normalize(files::text(bytes, origin)?);
    let libraries = std::sync::Mutex::new(Vec::new());
    // Libraries that could not be read, with why: named once each, at their mtllib line.
    let unread = std::sync::Mutex::new(Vec::<(String, String)>::new());
    let parse = || {
        let options =
            tobj::LoadOptions { triangulate: false, single_index: true, ignore_points: true, ignore_lines: true };
        let mut reader = std::io::BufReader::new(text.as_bytes());
        tobj::load_obj_buf(&mut reader, &options, |mtl| {
            // Libraries outside the asset folder are refused (the precheck says so, with the
            // line), and the file is read the one safe way (a missing or unreadable one leaves
            // the default material).
            if !files::contained(Path::new(mtl), base, asset_root) {
                return Err(tobj::LoadError::OpenFileFailed);
            }
            if let Ok(mut seen) = libraries.lock() {
                seen.push(base.join(mtl));
            }
            let text = files::read_text(&base.join(mtl), MAX_MTL_BYTES).map_err(|e| {
                if let Ok(mut unread) = unread.lock() {
                    let name = mtl.display().to_string();
                    if !unread.iter().any(|(seen, _)| *seen == name) {
                        unread.push((name, e.to_string()));
                    }
                }
                tobj::LoadError::OpenFileFailed
            })?;
            tobj::load_mtl_buf(&mut text.as_bytes())
        })
        .map_err(|e| LoadError::syntax(origin, e.to_string()))
    };
    // Small files are checked before tobj sees them; a large one is checked while tobj parses
    // it on the other core (the check's error, with its line, wins over tobj's).
    let (models, materials) = if text.len() > REPORT_BYTES {
        let (checked, parsed) = std::thread::scope(|s| {
            let check = s.spawn(|| precheck(&text, origin, base, asset_root));
            let parsed = parse();
            (check.join(), parsed)
        });
        checked.map_err(|_| LoadError::value(origin, "the OBJ check failed"))??;
        parsed?
    } else {
        precheck(&text, origin, base, asset_root)?;
        parse()?
    };
    let parse = started.elapsed().as_secs_f64();
    let mut mesh = MeshData::default();
    mesh.sources = libraries.into_inner().unwrap_or_default();
    let mut notes = notes;
    for (mtl, why) in unread.into_inner().unwrap_or_default() {
        let named = |l: &str| l.trim_start().strip_prefix("mtllib").is_some_and(|rest| rest.contains(mtl.as_str()));
        let at = text.lines().position(named).map_or(String::new(), |i| format!(" at line {}", i + 1));
        notes.push(format!("mtllib{at}: {why}; drawn with the default material"));
    }
    let materials = materials.unwrap_or_default();
    // Texture coordinates are kept only when some material has an image to map with them.
    let textured = materials.iter().any(|m| m.diffuse_texture.is_some());
    for model in &models {
        let first = mesh.indices.len() as u32;
        append(&mut mesh, &model.mesh, origin, crease_deg, textured)?;
        let count = mesh.indices.len() as u32 - first;
        let material = model.mesh.material_id.filter(|&m| m < materials.len());
        if count > 0 && !materials.is_empty() {
            mesh.parts.push(super::mesh::MeshPart { first_index: first, index_count: count, material });
        }
    }
    let mut textures: Vec<std::path::PathBuf> = Vec::new();
    for m in &materials {
        let (mut material, note) = mtl_material(m, origin)?;
        notes.extend(note);
        if let Some(spec) = &m.diffuse_texture {
            match texture_file(spec, base, asset_root, origin)? {
                Err(note) => notes.push(note),
                Ok(path) => {
                    let known = textures.iter().position(|t| *t == path);
                    let index = match known {
                        Some(i) => Some(i),
                        None => match TextureData::load(path.clone()).and_then(|t| {
                            let used = mesh.textures.iter().map(|t| super::texture::gpu_bytes(&t.image)).sum();
                            super::texture::check_budget(used, &t.image, super::texture::MAX_TEXTURE_MEMORY)
                                .map_err(|why| format!("{} {why}", path.display()))?;
                            Ok(t)
                        }) {
                            Ok(texture) => {
                                mesh.textures.push(texture);
                                mesh.sources.push(path.clone());
                                textures.push(path);
                                Some(mesh.textures.len() - 1)
                            }
                            Err(e) => {
                                notes.push(format!("material {}: map_Kd {e}; drawn without it", files::quote(&m.name)));
                                None
                            }
                        },
                    };
                    material.texture = index;
                }
            }
        }
        mesh.materials.push(material);
    }
    if mesh.indices.is_empty() {
        return Err(LoadError::value(origin, "no triangles with non-zero area"));
    }
    let normals = started.elapsed().as_secs_f64() - parse;
    Ok((mesh, notes, LoadTimes { read: 0.0, parse, normals }))
}

/// The file an MTL `map_Kd` names (options such as `-s 1 1 1` before it are skipped: the
/// name is the last word), which must lie inside the asset folder like the MTL itself.
/// `Ok(Err(note))`: nothing to read (a name left empty).
fn texture_file(
    spec: &str,
    base: &Path,
    asset_root: &Path,
    origin: &str,
) -> Result<Result<std::path::PathBuf, String>, LoadError> {
    let Some(name) = spec.split_whitespace().last() else {
        return Ok(Err(format!("map_Kd {}: no file name", files::quote(spec))));
    };
    if !files::contained(Path::new(name), base, asset_root) {
        return Err(LoadError::path(
            origin,
            format!("texture {} must be a relative path inside the asset folder", files::quote(name)),
        ));
    }
    Ok(Ok(base.join(name)))
}

/// An MTL material as a Blinn-Phong one: `Kd` the base colour (linear, as the MTL format's
/// reflectances are), the largest `Ks` component the specular strength, `Ns` the shininess;
/// the PBR extension's `Pm` and `Pr` (metallic, roughness) where present;
/// `d` < 1 (dissolve) is noted and drawn opaque — the G-buffer holds one surface per pixel.
fn mtl_material(m: &tobj::Material, origin: &str) -> Result<(Material, Option<String>), LoadError> {
    let mut out = Material { name: m.name.clone(), ..Material::default() };
    if let Some(kd) = m.diffuse {
        out.base_color = kd.map(|v| v as f64);
    }
    if let Some(ks) = m.specular {
        out.specular = ks.iter().fold(0.0f32, |a, &b| a.max(b)) as f64;
    }
    if let Some(ns) = m.shininess {
        out.shininess = ns as f64;
    }
    for (key, field) in [("Pm", &mut out.metallic), ("Pr", &mut out.roughness)] {
        if let Some(text) = m.unknown_param.get(key) {
            let value = text.trim().parse::<f64>().ok().filter(|v| (0.0..=1.0).contains(v));
            let message =
                || format!("material {}: {key} {} is not a number in 0..=1", files::quote(&m.name), files::quote(text));
            *field = Some(value.ok_or_else(|| LoadError::value(origin, message()))?);
        }
    }
    out.validate().map_err(|e| LoadError::value(origin, e))?;
    let note = m
        .dissolve
        .filter(|&d| d < 1.0)
        .map(|d| format!("material {}: d = {d} (transparency) is drawn opaque", files::quote(&m.name)));
    Ok((out, note))
}

/// Appends one tobj mesh: its triangles of non-zero area, its normals (or crease-aware
/// generated ones) and, when `uvs`, its texture coordinates (zeros where it has none).
fn append(
    out: &mut MeshData,
    mesh: &tobj::Mesh,
    origin: &str,
    crease_deg: Option<f64>,
    uvs: bool,
) -> Result<(), LoadError> {
    let positions: Vec<Vec3> = mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(LoadError::value(origin, "non-finite position"));
    }
    // Polygons triangulated here, not by tobj's fan: a concave face keeps its shape.
    let triangles = polygon::triangulate(&positions, &mesh.indices, &mesh.face_arities);
    if triangles.iter().any(|&i| i as usize >= positions.len()) {
        return Err(LoadError::value(origin, "face index out of range"));
    }
    let normals: Vec<Vec3> = mesh.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])).collect();
    let texcoords: Vec<[f32; 2]> = if !uvs {
        Vec::new()
    } else if mesh.texcoords.len() == positions.len() * 2 && mesh.texcoords.iter().all(|t| t.is_finite()) {
        mesh.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]).collect()
    } else {
        vec![[0.0; 2]; positions.len()]
    };
    let attributes = super::mesh::Attributes { uvs: &texcoords, ..Default::default() };
    out.append_triangles(&positions, &normals, attributes, &triangles, crease_deg);
    if out.vertices.len() > MAX_VERTICES {
        return Err(LoadError::limit(origin, format!("more than {MAX_VERTICES} vertices")));
    }
    Ok(())
}
