//! Triangle meshes on the CPU: generated shapes (UV sphere, plane, cube) and OBJ files.

use glam::Vec3;

/// Which of a model's axes points up. illum's world is y-up with the front toward +z (as in
/// glTF); a model saved z-up (most scans and CAD exports) is turned so that its +z points up
/// and its −y faces the camera.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Up {
    #[serde(rename = "x", alias = "+x")]
    X,
    #[serde(rename = "-x")]
    NegX,
    #[default]
    #[serde(rename = "y", alias = "+y")]
    Y,
    #[serde(rename = "-y")]
    NegY,
    #[serde(rename = "z", alias = "+z")]
    Z,
    #[serde(rename = "-z")]
    NegZ,
}

impl Up {
    /// `x`, `+x`, `-x`, … as the command line and scene files write it.
    pub fn parse(text: &str) -> Result<Up, String> {
        match text.trim() {
            "x" | "+x" => Ok(Up::X),
            "-x" => Ok(Up::NegX),
            "y" | "+y" => Ok(Up::Y),
            "-y" => Ok(Up::NegY),
            "z" | "+z" => Ok(Up::Z),
            "-z" => Ok(Up::NegZ),
            other => Err(format!("{other:?} is not an axis: x, -x, y, -y, z or -z")),
        }
    }

    /// `v` turned so this axis becomes +y (a quarter or half turn; lengths and handedness kept).
    pub fn turn(self, [x, y, z]: [f32; 3]) -> [f32; 3] {
        match self {
            Up::Y => [x, y, z],
            Up::NegY => [x, -y, -z],
            Up::X => [-y, x, z],
            Up::NegX => [y, -x, z],
            Up::Z => [x, z, -y],
            Up::NegZ => [x, -z, y],
        }
    }
}

/// Interleaved position + normal vertices (the layout of `gpu::pipeline::MESH_VERTEX_STRIDE`).
#[derive(Clone, Debug)]
pub struct MeshData {
    pub vertices: Vec<[f32; 6]>,
    pub indices: Vec<u32>,
    /// Which mesh this is, for the GPU's mesh cache: unique per mesh made (a clone keeps it),
    /// so two scenes' "mesh 0" in one renderer are never taken for each other.
    id: u64,
    /// The bounding sphere (centre, radius) of the positions, computed on first use (frustum
    /// culling). Like the GPU copy, it assumes the mesh no longer changes once drawn.
    sphere: std::sync::OnceLock<(Vec3, f32)>,
    /// Index ranges drawn with their own material (an OBJ's `usemtl` groups); empty: the
    /// whole mesh with its node's material.
    pub parts: Vec<MeshPart>,
    /// The materials of its MTL library, which `parts` index (before the scene adopts them).
    pub materials: Vec<super::material::Material>,
    /// The files it was read from (OBJ, MTL, textures): what hot reload watches.
    pub sources: Vec<std::path::PathBuf>,
    /// Texture coordinates, one per vertex (OBJ `vt`, origin at the image's bottom left), or
    /// empty: kept only when a material of the mesh has an image texture.
    pub uvs: Vec<[f32; 2]>,
    /// The image textures its MTL materials name (their `texture` indexes these until the
    /// scene adopts them).
    pub textures: Vec<std::sync::Arc<super::texture::TextureData>>,
}

/// A run of triangles with one material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshPart {
    pub first_index: u32,
    pub index_count: u32,
    /// Into `MeshData::materials` as loaded; into the scene's materials once the scene has
    /// adopted them (`adopt_materials`); `None`: the node's material.
    pub material: Option<usize>,
}

impl Default for MeshData {
    fn default() -> Self {
        Self::new(Vec::new(), Vec::new())
    }
}

/// Equal contents are equal meshes, whatever their ids.
impl PartialEq for MeshData {
    fn eq(&self, other: &Self) -> bool {
        self.vertices == other.vertices && self.indices == other.indices && self.uvs == other.uvs
    }
}

impl MeshData {
    pub fn new(vertices: Vec<[f32; 6]>, indices: Vec<u32>) -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Self {
            vertices,
            indices,
            id,
            sphere: std::sync::OnceLock::new(),
            parts: Vec::new(),
            materials: Vec::new(),
            sources: Vec::new(),
            uvs: Vec::new(),
            textures: Vec::new(),
        }
    }

    /// The part holding triangle `triangle` (by its first index), if the mesh has parts.
    pub fn part_of(&self, triangle: usize) -> Option<&MeshPart> {
        let index = (triangle * 3) as u32;
        let i = self.parts.partition_point(|p| p.first_index <= index);
        self.parts.get(i.checked_sub(1)?).filter(|p| index < p.first_index + p.index_count)
    }

    /// Moves the MTL materials into `materials` (the scene's, at most `limit`) and their
    /// textures into `textures` (at most `MAX_TEXTURES`), and points the parts at them;
    /// `override_material`: the node names its own material, which every part then uses (the
    /// MTL's are left out). Returns an error message past a limit.
    pub fn adopt_materials(
        &mut self,
        materials: &mut Vec<super::material::Material>,
        textures: &mut Vec<std::sync::Arc<super::texture::TextureData>>,
        limit: usize,
        override_material: bool,
    ) -> Result<(), String> {
        let own = std::mem::take(&mut self.materials);
        let own_textures = std::mem::take(&mut self.textures);
        if override_material || own.is_empty() {
            self.parts.iter_mut().for_each(|p| p.material = None);
            return Ok(());
        }
        if materials.len() + own.len() > limit {
            return Err(format!(
                "{} scene and {} MTL materials, at most {limit} are supported",
                materials.len(),
                own.len()
            ));
        }
        let max_textures = crate::shader_interface::MAX_TEXTURES;
        if textures.len() + own_textures.len() > max_textures {
            return Err(format!(
                "{} image textures in the scene, at most {max_textures} are supported",
                textures.len() + own_textures.len()
            ));
        }
        let (base, texture_base) = (materials.len(), textures.len());
        materials.extend(own.into_iter().map(|mut m| {
            m.texture = m.texture.map(|t| texture_base + t);
            m
        }));
        textures.extend(own_textures);
        self.parts.iter_mut().for_each(|p| p.material = p.material.map(|m| base + m));
        Ok(())
    }

    /// A sphere around every position: the bounding box's centre and the farthest position
    /// from it (empty meshes: a point at the origin).
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        *self.sphere.get_or_init(|| {
            let Some((lo, hi)) = self.bounds() else { return (Vec3::ZERO, 0.0) };
            let c = (lo + hi) * 0.5;
            let r = self.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2]).distance(c)).fold(0.0, f32::max);
            (c, r)
        })
    }

    /// Turns positions and normals so `up` points up (before the mesh is first drawn or bounded).
    pub fn turn_up(&mut self, up: Up) {
        if up == Up::Y {
            return;
        }
        for v in &mut self.vertices {
            let [px, py, pz] = up.turn([v[0], v[1], v[2]]);
            let [nx, ny, nz] = up.turn([v[3], v[4], v[5]]);
            *v = [px, py, pz, nx, ny, nz];
        }
        self.sphere = Default::default();
    }

    pub fn id(&self) -> u64 {
        self.id
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max) of the positions; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2]));
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }
}

/// A UV sphere of radius `radius` centred on the origin, `slices` around the y axis and
/// `stacks` from pole to pole; counter-clockwise seen from outside. Normals are exact.
pub fn uv_sphere(radius: f32, slices: u32, stacks: u32) -> MeshData {
    let slices = slices.max(3);
    let stacks = stacks.max(2);
    let mut mesh = MeshData::default();
    for j in 0..=stacks {
        let theta = std::f64::consts::PI * j as f64 / stacks as f64; // from +y down to -y
        for i in 0..=slices {
            let phi = 2.0 * std::f64::consts::PI * i as f64 / slices as f64;
            let n = [(theta.sin() * phi.cos()) as f32, theta.cos() as f32, (-theta.sin() * phi.sin()) as f32];
            mesh.vertices.push([n[0] * radius, n[1] * radius, n[2] * radius, n[0], n[1], n[2]]);
        }
    }
    let row = slices + 1;
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * row + i;
            let b = a + row;
            // Skip the degenerate triangle at each pole.
            if j != 0 {
                mesh.indices.extend_from_slice(&[a, b, a + 1]);
            }
            if j != stacks - 1 {
                mesh.indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    mesh
}

/// A square in the xz plane, side `size`, normal +y; counter-clockwise seen from above.
pub fn plane(size: f32) -> MeshData {
    let h = size * 0.5;
    let v = |x: f32, z: f32| [x, 0.0, z, 0.0, 1.0, 0.0];
    MeshData::new(vec![v(-h, -h), v(-h, h), v(h, h), v(h, -h)], vec![0, 1, 2, 0, 2, 3])
}

/// A cube of side `size` centred on the origin, with flat faces (24 vertices).
pub fn cube(size: f32) -> MeshData {
    let h = size * 0.5;
    let mut mesh = MeshData::default();
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let (n, u, v) = (Vec3::from(n), Vec3::from(u), Vec3::from(v));
        let base = mesh.vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = (n + u * su + v * sv) * h;
            mesh.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
        }
        mesh.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// Crease angle below which neighbouring faces are smoothed across (degrees): Blender's
/// auto-smooth uses 30°, three.js `toCreasedNormals` 60°; 35° keeps a CAD part's chamfers
/// (fandisk's are about 45°) and smooths scanned curvature.
pub const DEFAULT_CREASE_DEG: f64 = 35.0;

/// Normals for a mesh that has none: per corner, the angle-weighted average of the normals of
/// the faces around its position whose normal is within `crease_deg` of the corner's own face
/// (Thürmer & Wüthrich's angle weighting, as Blender's auto-smooth; independent of how finely
/// a surface is split). Positions are welded by value first, so vertices the file split (for
/// texture seams) still smooth together. Corners with the same position and normal share a
/// vertex; a crease duplicates it. Returns the vertices and indices of the new mesh.
pub fn crease_normals(positions: &[Vec3], indices: &[u32], crease_deg: f64) -> MeshData {
    crease_normals_with_uvs(positions, &[], indices, crease_deg)
}

/// [`crease_normals`] carrying texture coordinates along (`uvs`: one per position, or empty):
/// corners share a vertex only where position, normal and texture coordinate all agree, so a
/// texture seam stays a seam.
pub fn crease_normals_with_uvs(positions: &[Vec3], uvs: &[[f32; 2]], indices: &[u32], crease_deg: f64) -> MeshData {
    let cos_crease = crease_deg.to_radians().cos() as f32;
    let tris: Vec<[usize; 3]> =
        indices.chunks_exact(3).map(|t| [t[0] as usize, t[1] as usize, t[2] as usize]).collect();
    // Weld: one id per distinct position (by its bits), from a sort rather than a hash map.
    let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&i| key(&positions[i as usize]));
    let mut welded = vec![0u32; positions.len()];
    let mut welds = 0u32;
    for (j, &i) in order.iter().enumerate() {
        if j > 0 && key(&positions[i as usize]) != key(&positions[order[j - 1] as usize]) {
            welds += 1;
        }
        welded[i as usize] = welds;
    }
    let welds = if positions.is_empty() { 0 } else { welds as usize + 1 };
    // Face normals and corner angles, per triangle (on every core).
    let per_face: Vec<(Vec3, [f32; 3])> = parallel_map(&tris, |&[a, b, c]| {
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]).normalize_or_zero();
        let corner = |p: Vec3, q: Vec3, r: Vec3| {
            (q - p).normalize_or_zero().dot((r - p).normalize_or_zero()).clamp(-1.0, 1.0).acos()
        };
        let (pa, pb, pc) = (positions[a], positions[b], positions[c]);
        (n, [corner(pa, pb, pc), corner(pb, pc, pa), corner(pc, pa, pb)])
    });
    // The corners around each welded position, in triangle order (compressed rows).
    let mut start = vec![0u32; welds + 1];
    for t in &tris {
        for &v in t {
            start[welded[v] as usize + 1] += 1;
        }
    }
    for i in 0..welds {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut around = vec![(0u32, 0u8); tris.len() * 3];
    for (f, t) in tris.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            let w = welded[v] as usize;
            around[fill[w] as usize] = (f as u32, k as u8);
            fill[w] += 1;
        }
    }
    // Each corner's normal: its smooth neighbours' face normals, angle-weighted.
    let corners: Vec<usize> = (0..tris.len() * 3).collect();
    let normals: Vec<Vec3> = parallel_map(&corners, |&c| {
        let (f, k) = (c / 3, c % 3);
        let own = per_face[f].0;
        let w = welded[tris[f][k]] as usize;
        let mut sum = Vec3::ZERO;
        for &(g, corner) in &around[start[w] as usize..start[w + 1] as usize] {
            let (normal, angles) = &per_face[g as usize];
            if own.dot(*normal) >= cos_crease {
                sum += *normal * angles[corner as usize];
            }
        }
        sum.try_normalize().unwrap_or(if own == Vec3::ZERO { Vec3::Y } else { own })
    });
    // Corners with the same position and normal share a vertex (a list per welded position).
    let mut mesh = MeshData::default();
    let mut head = vec![u32::MAX; welds];
    let mut next: Vec<u32> = Vec::new();
    for (c, n) in normals.iter().enumerate() {
        let v = tris[c / 3][c % 3];
        let w = welded[v] as usize;
        let bits = [n.x.to_bits(), n.y.to_bits(), n.z.to_bits()];
        let uv = uvs.get(v).copied();
        let uv_bits = uv.map(|t| [t[0].to_bits(), t[1].to_bits()]);
        let mut at = head[w];
        while at != u32::MAX {
            let e = &mesh.vertices[at as usize];
            let same_uv = uv_bits.is_none_or(|b| mesh.uvs[at as usize].map(f32::to_bits) == b);
            if [e[3].to_bits(), e[4].to_bits(), e[5].to_bits()] == bits && same_uv {
                break;
            }
            at = next[at as usize];
        }
        if at == u32::MAX {
            let p = positions[v];
            at = mesh.vertices.len() as u32;
            mesh.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
            if let Some(t) = uv {
                mesh.uvs.push(t);
            }
            next.push(head[w]);
            head[w] = at;
        }
        mesh.indices.push(at);
    }
    mesh
}

/// `f` over `items` on every core, in order.
fn parallel_map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync) -> Vec<U> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(8);
    if threads == 1 || items.len() < 10_000 {
        return items.iter().map(&f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        let parts: Vec<_> = items.chunks(chunk).map(|c| s.spawn(|| c.iter().map(&f).collect::<Vec<U>>())).collect();
        parts.into_iter().flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn winding_outward(mesh: &MeshData) -> bool {
        mesh.indices.chunks_exact(3).all(|t| {
            let p = |i: u32| {
                Vec3::new(mesh.vertices[i as usize][0], mesh.vertices[i as usize][1], mesh.vertices[i as usize][2])
            };
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(c - a);
            n.dot((a + b + c) / 3.0) > 0.0
        })
    }

    /// A cube of 12 triangles: its edges (90°) are creases, each face flat; the same cube at a
    /// crease angle of 100° smooths into one normal per corner.
    #[test]
    fn creases_split_and_smooth_faces_do_not() {
        let c = cube(2.0);
        let positions: Vec<Vec3> = c.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect();
        let flat = crease_normals(&positions, &c.indices, DEFAULT_CREASE_DEG);
        assert_eq!(flat.vertices.len(), 24, "4 corners per face, none shared across an edge");
        for v in &flat.vertices {
            let n = Vec3::new(v[3], v[4], v[5]);
            assert!(n.abs().max_element() > 0.9999, "axis-aligned: {n}");
        }
        let smooth = crease_normals(&positions, &c.indices, 100.0);
        assert_eq!(smooth.vertices.len(), 8, "one vertex per corner position");
        let n = Vec3::new(smooth.vertices[0][3], smooth.vertices[0][4], smooth.vertices[0][5]);
        let p = Vec3::new(smooth.vertices[0][0], smooth.vertices[0][1], smooth.vertices[0][2]);
        assert!(n.dot(p.normalize()) > 0.9999, "the corner's normal points along its diagonal");
        // A finely tessellated sphere has no crease at 35°: welded, its seam vertices share one
        // normal, close to the exact one.
        let s = uv_sphere(1.0, 32, 16);
        let sp: Vec<Vec3> = s.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect();
        let smoothed = crease_normals(&sp, &s.indices, DEFAULT_CREASE_DEG);
        for v in &smoothed.vertices {
            let (p, n) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
            assert!(n.dot(p) > 0.99, "{p} {n}");
        }
    }

    #[test]
    fn sphere_and_cube_wind_counter_clockwise_from_outside() {
        assert!(winding_outward(&uv_sphere(1.0, 16, 8)));
        assert!(winding_outward(&cube(2.0)));
        let s = uv_sphere(1.0, 16, 8);
        assert_eq!(s.triangle_count(), 16 * 8 * 2 - 2 * 16);
    }

    #[test]
    fn plane_faces_up() {
        let m = plane(2.0);
        let p = |i: usize| Vec3::new(m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]);
        let n = (p(1) - p(0)).cross(p(2) - p(0));
        assert!(n.y > 0.0);
    }
}
