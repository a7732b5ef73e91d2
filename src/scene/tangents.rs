//! Tangents for normal textures where a file has none: MikkTSpace (Mikkelsen 2008, "Simulation
//! of Wrinkled Surfaces Revisited"), the tangent space glTF 2.0 names for this (§3.7.2.1) and
//! that baking tools use, through `bevy_mikktspace` (a safe Rust port that matches the
//! reference implementation's output).

use super::mesh::MeshData;

/// The triangles `mesh.indices[first_index..]` (whose vertices are all at or after
/// `first_vertex`) as MikkTSpace reads them, with illum's texture coordinates (v up): the
/// bitangent then points up the image, glTF's "+Y up" for normal textures (§3.9.3), as the
/// tangents its exporters write do (bitangent = cross(normal, tangent) · w).
struct Triangles<'a> {
    mesh: &'a mut MeshData,
    first_index: usize,
    second_uv: bool,
}

impl Triangles<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices[self.first_index + face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Triangles<'_> {
    fn num_faces(&self) -> usize {
        (self.mesh.indices.len() - self.first_index) / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        let v = &self.mesh.vertices[self.vertex(face, vert)];
        [v[0], v[1], v[2]]
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        let v = &self.mesh.vertices[self.vertex(face, vert)];
        [v[3], v[4], v[5]]
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let uvs = if self.second_uv { &self.mesh.uvs2 } else { &self.mesh.uvs };
        uvs.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }

    fn set_tangent(&mut self, space: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        let i = self.vertex(face, vert);
        // A vertex no face gives a tangent (degenerate texture coordinates) keeps zero: its
        // normal texture then reads as the vertex normal (gbuffer.frag).
        if let Some(space) = space {
            self.mesh.tangents[i] = space.tangent_encoded();
        }
    }
}

/// Fills the tangents of the vertices from `first_vertex` on, for the triangles from
/// `first_index` on, from their positions, normals and the coordinates the normal texture
/// reads (`second_uv`: `uvs2`).
pub fn generate(mesh: &mut MeshData, first_vertex: usize, first_index: usize, second_uv: bool) {
    mesh.tangents.resize(mesh.vertices.len(), [0.0; 4]);
    mesh.tangents[first_vertex..].fill([0.0; 4]);
    let mut triangles = Triangles { mesh, first_index, second_uv };
    // An error means no triangle to work on: the tangents stay zero.
    let _ = bevy_mikktspace::generate_tangents(&mut triangles);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_mapped_straight_gets_u_as_its_tangent_and_a_mirrored_one_flips_w() {
        // A unit quad in the xy plane facing +z, u along +x, v (illum's, up) along +y.
        let quad = |mirror: f32| {
            let mut m = MeshData::new(
                vec![
                    [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
                    [1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
                    [1.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                    [0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                ],
                vec![0, 1, 2, 0, 2, 3],
            );
            m.uvs = vec![[0.0, 0.0], [mirror, 0.0], [mirror, 1.0], [0.0, 1.0]];
            generate(&mut m, 0, 0, false);
            m.tangents
        };
        for t in quad(1.0) {
            assert!((t[0] - 1.0).abs() < 1e-5 && t[1].abs() < 1e-5 && t[2].abs() < 1e-5, "{t:?}");
            // The bitangent points up the image (+y here): cross(n, t) · w = +y · w, so w = 1.
            assert_eq!(t[3], 1.0, "{t:?}");
        }
        for t in quad(-1.0) {
            assert!((t[0] + 1.0).abs() < 1e-5, "mirrored u: the tangent points along −x: {t:?}");
            // cross(z, −x) = −y: w = −1 keeps the bitangent up the image.
            assert_eq!(t[3], -1.0, "{t:?}");
        }
    }
}
