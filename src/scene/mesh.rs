//! Triangle meshes on the CPU: generated shapes (UV sphere, plane, cube) and OBJ files.

pub use super::crease::{crease_normals, crease_normals_with};
pub use super::up::Up;
use glam::Vec3;

/// Interleaved position + normal vertices (the layout of `gpu::pipeline::MESH_VERTEX_STRIDE`).
#[derive(Clone, Debug)]
pub struct MeshData {
    pub vertices: Vec<[f32; 6]>,
    pub indices: Vec<u32>,
    /// Which mesh this is, for the GPU's mesh cache: unique per mesh made (a clone keeps it),
    /// so two scenes' "mesh 0" in one renderer are never taken for each other.
    id: u64,
    /// The bounding box (min, max; `None`: empty) and sphere (centre, radius) of the
    /// positions, computed on first use (frustum culling, framing). Like the GPU copy, they
    /// assume the mesh no longer changes once drawn.
    sphere: std::sync::OnceLock<Extent>,
    /// Its feature edges (`super::edges`), found on first use (mesh anti-aliasing).
    edges: std::sync::OnceLock<Vec<super::edges::EdgeRecord>>,
    /// Its welded smooth surface (`super::edges::smooth_surface`), found on first use
    /// (object-space contour lines).
    smooth: std::sync::OnceLock<super::edges::SmoothSurface>,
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
    /// A second set of texture coordinates (as `uvs`), one per vertex, or empty: kept only
    /// when a material's textures read two sets or two texture transforms.
    pub uvs2: Vec<[f32; 2]>,
    /// Vertex colours (glTF's COLOR_0, linear RGBA, 8 bits a channel) multiplying the base
    /// colour, one per vertex, or empty.
    pub colors: Vec<[u8; 4]>,
    /// Tangents (xyz, unit) with the bitangent's sign in w (glTF's TANGENT: bitangent =
    /// cross(normal, tangent) · w, pointing up the image), one per vertex, or empty: kept only
    /// where a material has a normal texture (zero elsewhere).
    pub tangents: Vec<[f32; 4]>,
    /// The image textures its MTL materials name (their `texture` indexes these until the
    /// scene adopts them).
    pub textures: Vec<std::sync::Arc<super::texture::TextureData>>,
}

/// A mesh's bounding box (`None`: empty) and bounding sphere (centre, radius).
type Extent = (Option<(Vec3, Vec3)>, (Vec3, f32));

/// What a mesh's vertices may carry besides position and normal, each one per vertex, or empty.
#[derive(Clone, Copy, Debug, Default)]
pub struct Attributes<'a> {
    pub uvs: &'a [[f32; 2]],
    pub uvs2: &'a [[f32; 2]],
    pub colors: &'a [[u8; 4]],
    /// Kept where the normals are; made anew (`super::tangents`) where normals are made.
    pub tangents: &'a [[f32; 4]],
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
        self.vertices == other.vertices
            && self.indices == other.indices
            && self.uvs == other.uvs
            && self.uvs2 == other.uvs2
            && self.colors == other.colors
            && self.tangents == other.tangents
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
            edges: std::sync::OnceLock::new(),
            smooth: std::sync::OnceLock::new(),
            parts: Vec::new(),
            materials: Vec::new(),
            sources: Vec::new(),
            uvs: Vec::new(),
            uvs2: Vec::new(),
            colors: Vec::new(),
            tangents: Vec::new(),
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
            m.maps.map_textures(|t| Some(texture_base + t));
            m
        }));
        textures.extend(own_textures);
        self.parts.iter_mut().for_each(|p| p.material = p.material.map(|m| base + m));
        Ok(())
    }

    /// Appends triangles (`triangles`: indices into `positions`, all in range) with their
    /// vertices: triangles of zero area are dropped; `normals` (one per position) are kept
    /// when every one is finite and non-zero, else normals are made with creases sharper than
    /// `crease_deg` (`None`: the angle the mesh's own shape asks for, `crease::auto_crease_deg`);
    /// the `attributes` (one per position, or empty) go along. Returns whether
    /// the normals (and tangents) were kept; where they were made, tangents are zero.
    pub fn append_triangles(
        &mut self,
        positions: &[Vec3],
        normals: &[Vec3],
        attributes: Attributes,
        triangles: &[u32],
        crease_deg: Option<f64>,
    ) -> bool {
        let mut indices = Vec::with_capacity(triangles.len());
        for tri in triangles.chunks_exact(3) {
            let [a, b, c] = [positions[tri[0] as usize], positions[tri[1] as usize], positions[tri[2] as usize]];
            let area2 = (b - a).cross(c - a).length();
            if area2 > 1e-12 * (b - a).length().max((c - a).length()).powi(2).max(f32::MIN_POSITIVE) && area2 > 0.0 {
                indices.extend_from_slice(tri);
            }
        }
        let normals_ok =
            normals.len() == positions.len() && normals.iter().all(|n| n.is_finite() && n.length_squared() > 1e-12);
        let base = self.vertices.len() as u32;
        if normals_ok {
            // The file's normals are kept as they are.
            for (p, n) in positions.iter().zip(normals) {
                let n = n.normalize();
                self.vertices.push([p.x, p.y, p.z, n.x, n.y, n.z]);
            }
            self.uvs.extend_from_slice(attributes.uvs);
            self.uvs2.extend_from_slice(attributes.uvs2);
            self.colors.extend_from_slice(attributes.colors);
            self.tangents.extend_from_slice(attributes.tangents);
            self.indices.extend(indices.iter().map(|i| i + base));
        } else {
            let crease = crease_deg.unwrap_or_else(|| super::crease::auto_crease_deg(positions, &indices));
            let generated = crease_normals_with(positions, attributes, &indices, crease);
            self.vertices.extend_from_slice(&generated.vertices);
            self.uvs.extend_from_slice(&generated.uvs);
            self.uvs2.extend_from_slice(&generated.uvs2);
            self.colors.extend_from_slice(&generated.colors);
            if !attributes.tangents.is_empty() {
                self.tangents.resize(self.vertices.len(), [0.0; 4]);
            }
            self.indices.extend(generated.indices.iter().map(|i| i + base));
        }
        normals_ok
    }

    /// A sphere around every position: the bounding box's centre and the farthest position
    /// from it (empty meshes: a point at the origin).
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        self.extent().1
    }

    fn extent(&self) -> &Extent {
        self.sphere.get_or_init(|| {
            let mut it = self.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2]));
            let Some(first) = it.next() else { return (None, (Vec3::ZERO, 0.0)) };
            let (lo, hi) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
            let c = (lo + hi) * 0.5;
            let r = self.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2]).distance(c)).fold(0.0, f32::max);
            (Some((lo, hi)), (c, r))
        })
    }

    /// The feature edges (`super::edges::feature_edges`), found on first use. Like the
    /// bounding sphere, they assume the mesh no longer changes once drawn.
    pub fn feature_edges(&self) -> &[super::edges::EdgeRecord] {
        self.edges.get_or_init(|| super::edges::feature_edges(self))
    }

    /// The smooth surface of its shading normals, welded (`super::edges::smooth_surface`),
    /// found on first use; it too assumes the mesh no longer changes once drawn.
    pub fn smooth_surface(&self) -> &super::edges::SmoothSurface {
        self.smooth.get_or_init(|| super::edges::smooth_surface(self))
    }

    /// Turns positions, normals and tangents so `up` points up (before the mesh is first drawn
    /// or bounded).
    pub fn turn_up(&mut self, up: Up) {
        if up == Up::Y {
            return;
        }
        for v in &mut self.vertices {
            let [px, py, pz] = up.turn([v[0], v[1], v[2]]);
            let [nx, ny, nz] = up.turn([v[3], v[4], v[5]]);
            *v = [px, py, pz, nx, ny, nz];
        }
        for t in &mut self.tangents {
            let [x, y, z] = up.turn([t[0], t[1], t[2]]);
            *t = [x, y, z, t[3]];
        }
        self.sphere = Default::default();
    }

    pub fn id(&self) -> u64 {
        self.id
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max) of the positions, computed on first use; `None` for an
    /// empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.extent().0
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
