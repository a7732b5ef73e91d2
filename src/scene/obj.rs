//! OBJ meshes through tobj, made safe: a line-numbered pre-check (finite numbers, indices in
//! range), size and vertex caps, material files kept inside the asset folder, zero-area
//! triangles dropped and missing or mismatched normals regenerated.

use super::error::{LoadError, LoadErrorKind};
use super::mesh::{regenerate_normals, MeshData};
use glam::Vec3;
use std::path::{Component, Path};

pub const MAX_FILE_BYTES: u64 = 64 << 20;
pub const MAX_VERTICES: usize = 4_000_000;

/// Loads `path`; `mtllib` files must stay inside `asset_root`.
pub fn load(path: &Path, asset_root: &Path) -> Result<MeshData, LoadError> {
    let origin = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| LoadError::io(&origin, e))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(LoadError::limit(origin, format!("{} bytes is over the {MAX_FILE_BYTES}-byte limit", meta.len())));
    }
    let bytes = std::fs::read(path).map_err(|e| LoadError::io(&origin, e))?;
    let base = path.parent().unwrap_or(Path::new("."));
    parse(&bytes, &path.display().to_string(), base, asset_root)
}

/// Parses OBJ bytes; `origin` names the file in errors, `base` is where mtllib paths resolve.
pub fn parse(bytes: &[u8], origin: &str, base: &Path, asset_root: &Path) -> Result<MeshData, LoadError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| LoadError::new(origin, LoadErrorKind::Encoding(format!("not UTF-8 text ({e})"))))?;
    precheck(text, origin)?;
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |mtl| {
        // Materials are not used for shading; a library path must still be safe to open.
        if !inside(mtl) {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let full = base.join(mtl);
        let root = asset_root.canonicalize().map_err(|_| tobj::LoadError::OpenFileFailed)?;
        match full.canonicalize() {
            Ok(p) if p.starts_with(&root) => tobj::load_mtl(p),
            _ => Err(tobj::LoadError::OpenFileFailed),
        }
    })
    .map_err(|e| LoadError::syntax(origin, e.to_string()))?;
    let mut mesh = MeshData::default();
    for model in &models {
        append(&mut mesh, &model.mesh, origin)?;
    }
    if mesh.indices.is_empty() {
        return Err(LoadError::value(origin, "no triangles with non-zero area"));
    }
    Ok(mesh)
}

/// True for a relative path with no `..` (it cannot leave the folder it is joined to).
pub fn inside(path: &Path) -> bool {
    path.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

/// Line-numbered checks tobj does not make: numbers finite, face indices in range, caps,
/// and mtllib paths (absolute or `..` paths are refused).
fn precheck(text: &str, origin: &str) -> Result<(), LoadError> {
    let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut words = line.split_whitespace();
        let Some(tag) = words.next() else { continue };
        match tag {
            "v" | "vn" | "vt" => {
                for w in words {
                    let x: f64 = w
                        .parse()
                        .map_err(|_| LoadError::syntax(origin, format!("{w:?} is not a number")).at_line(n))?;
                    if !x.is_finite() {
                        return Err(LoadError::value(origin, format!("non-finite value {w:?}")).at_line(n));
                    }
                }
                match tag {
                    "v" => v += 1,
                    "vt" => vt += 1,
                    _ => vn += 1,
                }
                if v as usize > MAX_VERTICES {
                    return Err(LoadError::limit(origin, format!("more than {MAX_VERTICES} vertices")).at_line(n));
                }
            }
            "f" => {
                let mut count = 0;
                for w in words {
                    count += 1;
                    for (k, part) in w.split('/').enumerate() {
                        if part.is_empty() {
                            if k == 0 {
                                let message = format!("face vertex {w:?} has no position index");
                                return Err(LoadError::syntax(origin, message).at_line(n));
                            }
                            continue;
                        }
                        let idx: i64 = part
                            .parse()
                            .map_err(|_| LoadError::syntax(origin, format!("bad index {part:?}")).at_line(n))?;
                        let limit = [v, vt, vn].get(k).copied().unwrap_or(0);
                        let ok = if idx > 0 { idx <= limit } else { idx < 0 && -idx <= limit };
                        if !ok {
                            let message = format!("index {idx} out of range (1..={limit} defined so far)");
                            return Err(LoadError::value(origin, message).at_line(n));
                        }
                    }
                }
                if count < 3 {
                    let message = format!("a face needs at least 3 vertices, got {count}");
                    return Err(LoadError::syntax(origin, message).at_line(n));
                }
            }
            "mtllib" => {
                let rest = line.trim_start()[6..].trim();
                if !inside(Path::new(rest)) {
                    let message = format!("material library {rest:?} must be a relative path inside the asset folder");
                    return Err(LoadError::path(origin, message).at_line(n));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn append(out: &mut MeshData, mesh: &tobj::Mesh, origin: &str) -> Result<(), LoadError> {
    let positions: Vec<Vec3> = mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(LoadError::value(origin, "non-finite position"));
    }
    let mut indices = Vec::with_capacity(mesh.indices.len());
    for tri in mesh.indices.chunks_exact(3) {
        if tri.iter().any(|&i| i as usize >= positions.len()) {
            return Err(LoadError::value(origin, "face index out of range"));
        }
        let [a, b, c] = [positions[tri[0] as usize], positions[tri[1] as usize], positions[tri[2] as usize]];
        let area2 = (b - a).cross(c - a).length();
        if area2 > 1e-12 * (b - a).length().max((c - a).length()).powi(2).max(f32::MIN_POSITIVE) && area2 > 0.0 {
            indices.extend_from_slice(tri);
        }
    }
    let normals_ok = mesh.normals.len() == mesh.positions.len()
        && mesh
            .normals
            .chunks_exact(3)
            .all(|n| n.iter().all(|v| v.is_finite()) && Vec3::new(n[0], n[1], n[2]).length_squared() > 1e-12);
    let normals: Vec<Vec3> = if normals_ok {
        mesh.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2]).normalize()).collect()
    } else {
        regenerate_normals(&positions, &indices)
    };
    let base = out.vertices.len() as u32;
    for (p, n) in positions.iter().zip(&normals) {
        out.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
    }
    out.indices.extend(indices.iter().map(|i| i + base));
    if out.vertices.len() > MAX_VERTICES {
        return Err(LoadError::limit(origin, format!("more than {MAX_VERTICES} vertices")));
    }
    Ok(())
}
