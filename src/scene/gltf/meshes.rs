//! glTF meshes as illum's: one `MeshData` per mesh, one part per primitive with its
//! material; strips and fans turned into lists, points and lines left out; positions checked
//! finite, indices checked in range; normals kept, or made with creases where a primitive has
//! none; texture coordinates mapped by their material's texture transforms (two sets at most);
//! tangents kept, or made with MikkTSpace, where the material has a normal texture.

use super::accessor;
use super::document::{Asset, Log};
use super::material::Materials;
use crate::scene::mesh::{MeshData, MeshPart};
use glam::Vec3;
use gltf::mesh::{Mode, Semantic};

/// Every mesh of the file; `log` gets one note for what is left out.
pub fn meshes(
    asset: &Asset,
    log: &mut Log,
    materials: &Materials,
    crease_deg: Option<f64>,
) -> Result<Vec<MeshData>, String> {
    let doc = &asset.doc;
    let mut out = Vec::new();
    let (mut skipped, mut morphs) = (0usize, false);
    let mut vertices = 0usize;
    for mesh in doc.meshes() {
        let mut data = MeshData::default();
        // Texture coordinates and colours for every primitive where one of them has any.
        let wants = Wants {
            uvs: mesh.primitives().any(|p| material_of(&p, materials).1[0].is_some()),
            uvs2: mesh.primitives().any(|p| material_of(&p, materials).1[1].is_some()),
            colors: mesh.primitives().any(|p| p.get(&Semantic::Colors(0)).is_some()),
            tangents: mesh.primitives().any(|p| normal_mapped(&p, materials)),
        };
        for p in mesh.primitives() {
            let at = format!("meshes[{}].primitives[{}]", mesh.index(), p.index());
            let Some(triangles) = triangles(asset, &p, &at)? else {
                skipped += 1;
                continue;
            };
            morphs |= p.morph_targets().next().is_some();
            let (first, before) = (data.indices.len() as u32, data.vertices.len());
            append(asset, &p, &at, triangles, wants, materials, crease_deg, &mut data)?;
            let count = data.indices.len() as u32 - first;
            if count > 0 {
                let material = Some(material_of(&p, materials).0);
                data.parts.push(MeshPart { first_index: first, index_count: count, material });
            }
            vertices += data.vertices.len() - before;
            if vertices > crate::scene::obj::MAX_VERTICES {
                return Err(format!("{at}: more than {} vertices in the file", crate::scene::obj::MAX_VERTICES));
            }
        }
        out.push(data);
    }
    if skipped > 0 {
        log.notes.push(format!("{skipped} primitives of points or lines are not drawn"));
    }
    if morphs || doc.skins().next().is_some() || doc.animations().next().is_some() {
        log.notes.push("skins, morph targets and animations: drawn in the bind pose".into());
    }
    Ok(out)
}

/// A primitive's material (into `materials`, the default last) and its textures' two maps.
fn material_of(p: &gltf::Primitive, materials: &Materials) -> (usize, [Option<super::material::UvMap>; 2]) {
    let i = p.material().index().unwrap_or(materials.materials.len() - 1);
    (i, materials.uv_maps[i])
}

/// Whether a primitive's material has a normal texture (its vertices then carry tangents).
fn normal_mapped(p: &gltf::Primitive, materials: &Materials) -> bool {
    materials.materials[material_of(p, materials).0].maps.normal.is_some()
}

/// The primitive's triangles as a list of vertex indices (checked against its vertex count);
/// `None` for points and lines.
fn triangles(asset: &Asset, p: &gltf::Primitive, at: &str) -> Result<Option<Vec<u32>>, String> {
    let position = p.get(&Semantic::Positions).ok_or_else(|| format!("{at}.attributes has no POSITION"))?;
    let count = position.count();
    let list: Vec<u32> = match p.indices() {
        Some(a) => accessor::indices(asset, &a).map_err(|e| format!("{at}.indices: {e}"))?,
        None => (0..count as u32).collect(),
    };
    if let Some(bad) = list.iter().find(|&&i| i as usize >= count) {
        return Err(format!("{at}.indices: index {bad} is beyond the {count} vertices"));
    }
    let n = list.len();
    Ok(match p.mode() {
        Mode::Triangles => Some(list[..n - n % 3].to_vec()),
        // glTF 2.0 §3.7.2.1: strip triangle i is (i, i + 1 + i % 2, i + 2 − i % 2).
        Mode::TriangleStrip => {
            Some((0..n.saturating_sub(2)).flat_map(|i| [list[i], list[i + 1 + i % 2], list[i + 2 - i % 2]]).collect())
        }
        // Fan triangle i is (i + 1, i + 2, 0).
        Mode::TriangleFan => Some((1..n.saturating_sub(1)).flat_map(|i| [list[i], list[i + 1], list[0]]).collect()),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => None,
    })
}

/// Which attributes a mesh's vertices carry.
#[derive(Clone, Copy)]
struct Wants {
    uvs: bool,
    uvs2: bool,
    colors: bool,
    tangents: bool,
}

/// Appends one primitive's triangles and vertices to `out`.
#[allow(clippy::too_many_arguments)]
fn append(
    asset: &Asset,
    p: &gltf::Primitive,
    at: &str,
    triangles: Vec<u32>,
    wants: Wants,
    materials: &Materials,
    crease_deg: Option<f64>,
    out: &mut MeshData,
) -> Result<(), String> {
    let read = |semantic: Semantic, width: usize| -> Result<Option<Vec<f32>>, String> {
        let name = semantic.to_string();
        match p.get(&semantic) {
            None => Ok(None),
            Some(a) => accessor::floats(asset, &a, width).map(Some).map_err(|e| format!("{at}.attributes.{name}: {e}")),
        }
    };
    let positions: Vec<Vec3> =
        read(Semantic::Positions, 3)?.unwrap_or_default().chunks_exact(3).map(Vec3::from_slice).collect();
    if let Some(k) = positions.iter().position(|v| !v.is_finite()) {
        return Err(format!("{at}.attributes.POSITION: vertex {k} is not finite"));
    }
    let normals: Vec<Vec3> = match read(Semantic::Normals, 3)? {
        Some(n) if n.len() == positions.len() * 3 => n.chunks_exact(3).map(Vec3::from_slice).collect(),
        _ => Vec::new(),
    };
    let maps = material_of(p, materials).1;
    let mapped = |wanted: bool, map: Option<super::material::UvMap>| -> Result<Vec<[f32; 2]>, String> {
        if !wanted {
            return Ok(Vec::new());
        }
        let coords = match map {
            Some(m) => read(Semantic::TexCoords(m.set), 2)?,
            None => None,
        };
        Ok(match (map, coords) {
            (Some(m), Some(c)) if c.len() == positions.len() * 2 && c.iter().all(|v| v.is_finite()) => {
                c.chunks_exact(2).map(|t| m.apply([t[0], t[1]])).collect()
            }
            _ => vec![[0.0; 2]; positions.len()],
        })
    };
    let (uvs, uvs2) = (mapped(wants.uvs, maps[0])?, mapped(wants.uvs2, maps[1])?);
    let colors = if !wants.colors { Vec::new() } else { colors(asset, p, at, positions.len())? };
    // The file's tangents where its normals are kept, else MikkTSpace's (after the normals
    // are made); zero where the material has no normal texture.
    let tangents = match (wants.tangents, normal_mapped(p, materials)) {
        (false, _) => Vec::new(),
        (true, false) => vec![[0.0; 4]; positions.len()],
        (true, true) => match read(Semantic::Tangents, 4)? {
            Some(t) if t.len() == positions.len() * 4 && t.iter().all(|v| v.is_finite()) => {
                t.chunks_exact(4).map(|t| [t[0], t[1], t[2], if t[3] < 0.0 { -1.0 } else { 1.0 }]).collect()
            }
            _ => Vec::new(),
        },
    };
    let normal_second = materials.materials[material_of(p, materials).0].maps.normal.is_some_and(|m| m.second_uv);
    let attributes = crate::scene::mesh::Attributes { uvs: &uvs, uvs2: &uvs2, colors: &colors, tangents: &tangents };
    let (first_vertex, first_index) = (out.vertices.len(), out.indices.len());
    let kept = out.append_triangles(&positions, &normals, attributes, &triangles, crease_deg);
    if wants.tangents && normal_mapped(p, materials) && (tangents.is_empty() || !kept) {
        crate::scene::tangents::generate(out, first_vertex, first_index, normal_second);
    }
    Ok(())
}

/// COLOR_0 (RGB or RGBA, any component type) as linear RGBA8, one per vertex; white where
/// the primitive has none.
fn colors(asset: &Asset, p: &gltf::Primitive, at: &str, count: usize) -> Result<Vec<[u8; 4]>, String> {
    let Some(a) = p.get(&Semantic::Colors(0)) else { return Ok(vec![[255; 4]; count]) };
    let width = if a.dimensions() == gltf::accessor::Dimensions::Vec3 { 3 } else { 4 };
    let values = accessor::floats(asset, &a, width).map_err(|e| format!("{at}.attributes.COLOR_0: {e}"))?;
    if values.len() != count * width {
        return Err(format!("{at}.attributes.COLOR_0: {} colours for {count} vertices", values.len() / width));
    }
    let unorm = |v: f32| if v.is_finite() { (v.clamp(0.0, 1.0) * 255.0).round() as u8 } else { 255 };
    Ok(values
        .chunks_exact(width)
        .map(|c| [unorm(c[0]), unorm(c[1]), unorm(c[2]), c.get(3).map_or(255, |&a| unorm(a))])
        .collect())
}
