//! Image textures in f64: texture coordinates and tangents interpolated as the rasterizer does
//! (barycentric over the triangle's corners), the texel lookup a magnifying sampler makes —
//! bilinear (or nearest) on the full-resolution level, wrapped as the texture's sampler says,
//! colour texels decoded from sRGB first (Vulkan decodes sRGB texels before filtering) — and
//! what glTF's material textures make of a point's material and normal. Minification is not
//! modelled per ray: the pixel-integrated truth averages many rays per pixel, which is the box
//! filter mipmaps approximate.

use crate::image::RgbaImage;
use crate::scene::graph::Scene;
use crate::scene::material::{MapRef, Material};
use crate::scene::mesh::MeshData;
use crate::scene::texture::{Sampling, TextureData, Wrap};
use glam::{DVec2, DVec3};

/// The texture coordinates at barycentric (u, v) of triangle `triangle`, if the mesh has any.
pub fn interpolated_uv(mesh: &MeshData, triangle: usize, bary: (f64, f64)) -> Option<DVec2> {
    interpolated_pair(&mesh.uvs, mesh, triangle, bary)
}

/// The second texture coordinates (`MeshData::uvs2`), as [`interpolated_uv`].
pub fn interpolated_uv2(mesh: &MeshData, triangle: usize, bary: (f64, f64)) -> Option<DVec2> {
    interpolated_pair(&mesh.uvs2, mesh, triangle, bary)
}

fn interpolated_pair(values: &[[f32; 2]], mesh: &MeshData, triangle: usize, (u, v): (f64, f64)) -> Option<DVec2> {
    let corners = mesh.indices.get(triangle * 3..triangle * 3 + 3)?;
    let uv = |i: u32| values.get(i as usize).map(|t| DVec2::new(t[0] as f64, t[1] as f64));
    let (a, b, c) = (uv(corners[0])?, uv(corners[1])?, uv(corners[2])?);
    Some(a * (1.0 - u - v) + b * u + c * v)
}

/// The tangent and its bitangent sign at barycentric (u, v), if the mesh has tangents: each
/// corner's taken to world space by `linear` (the model matrix's, as directions are) and made
/// unit, then interpolated as the rasterizer does (gbuffer.vert).
pub fn interpolated_tangent(
    mesh: &MeshData,
    triangle: usize,
    (u, v): (f64, f64),
    linear: &glam::DMat3,
) -> Option<(DVec3, f64)> {
    let corners = mesh.indices.get(triangle * 3..triangle * 3 + 3)?;
    let t = |i: u32| mesh.tangents.get(i as usize).copied();
    let (a, b, c) = (t(corners[0])?, t(corners[1])?, t(corners[2])?);
    let world = |t: [f32; 4]| (*linear * DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64)).normalize_or_zero();
    let w = a[3] as f64 * (1.0 - u - v) + b[3] as f64 * u + c[3] as f64 * v;
    Some((world(a) * (1.0 - u - v) + world(b) * u + world(c) * v, if w < 0.0 { -1.0 } else { 1.0 }))
}

/// What a hit point's material textures make of it: the texture coordinates of both sets and
/// the tangent (world, [`interpolated_tangent`]) with its bitangent's sign times det's, where
/// the mesh has them.
#[derive(Clone, Copy, Debug, Default)]
pub struct SurfacePoint {
    pub uv: Option<DVec2>,
    pub uv2: Option<DVec2>,
    pub tangent: Option<(DVec3, f64)>,
}

impl SurfacePoint {
    fn uv_of(&self, second: bool) -> Option<DVec2> {
        if second {
            self.uv2
        } else {
            self.uv
        }
    }

    /// The texel of `map` (data as stored, or colour decoded where its texture is sRGB) at its
    /// coordinates, rgb and alpha.
    fn texel(&self, scene: &Scene, map: Option<MapRef>) -> Option<(DVec3, f64)> {
        let map = map?;
        let t = scene.textures.get(map.texture)?;
        let uv = self.uv_of(map.second_uv)?;
        Some(sample_texture(t, uv))
    }

    /// `m` at this point: glTF 2.0 §3.9.3's textures over its factors — metalness (B) and
    /// roughness (G) times the factors, with Blinn-Phong's parameters from them and base
    /// colour `kd` where a metallic-roughness texture is named (`gltf::material::blinn_phong`);
    /// the ambient strength times the occlusion (R, towards 1 by its strength); the emission
    /// times the emissive texel. As gbuffer.frag and shade.frag, without the G-buffer's
    /// quantization of the values (material_texel.glsl).
    pub fn material(&self, scene: &Scene, m: &Material, kd: DVec3) -> Material {
        let mut out = m.clone();
        let (metallic, roughness) = m.metallic_roughness();
        if let Some((mr, _)) = self.texel(scene, m.maps.metallic_roughness) {
            let (metallic, roughness) = (metallic * mr.z, roughness * mr.y);
            let mapped = crate::scene::gltf::blinn_phong(String::new(), kd.to_array(), metallic, roughness);
            out.specular = mapped.specular;
            out.shininess = mapped.shininess;
            out.metallic = Some(metallic);
            out.roughness = Some(roughness);
        }
        out.ambient *= self.occlusion(scene, m);
        if let Some((e, _)) = self.texel(scene, m.maps.emissive) {
            out.emissive = (DVec3::from(m.emissive) * e).to_array();
        }
        out
    }

    /// How much indirect light reaches the point: the occlusion texture's R blended towards 1
    /// by its strength (1 without one).
    pub fn occlusion(&self, scene: &Scene, m: &Material) -> f64 {
        self.texel(scene, m.maps.occlusion).map_or(1.0, |(o, _)| 1.0 + m.maps.occlusion_strength * (o.x - 1.0))
    }

    /// The normal `n` (world, unit, the side the node's winding faces) with the material's
    /// normal texture applied: (2 texel − 1) with x and y times the scale, in the frame of the
    /// tangent, the bitangent cross(n, t) · w and `n` (glTF 2.0 §3.7.2.1, §3.9.3), normalized.
    pub fn mapped_normal(&self, scene: &Scene, m: &Material, n: DVec3) -> DVec3 {
        let (Some((texel, _)), Some((t, w))) = (self.texel(scene, m.maps.normal), self.tangent) else { return n };
        let scale = m.maps.normal_scale;
        let tn = texel * 2.0 - DVec3::ONE;
        let b = n.cross(t) * w;
        (t * tn.x * scale + b * tn.y * scale + n * tn.z).normalize_or(n)
    }
}

/// The vertex colour at barycentric (u, v) of triangle `triangle` (linear, each 8-bit channel
/// read as UNORM, as the GPU's R8G8B8A8_UNORM attribute), if the mesh has colours.
pub fn interpolated_color(mesh: &MeshData, triangle: usize, (u, v): (f64, f64)) -> Option<DVec3> {
    let corners = mesh.indices.get(triangle * 3..triangle * 3 + 3)?;
    let color = |i: u32| mesh.colors.get(i as usize).map(|c| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) / 255.0);
    let (a, b, c) = (color(corners[0])?, color(corners[1])?, color(corners[2])?);
    Some(a * (1.0 - u - v) + b * u + c * v)
}

/// Whether triangle `triangle` of `mesh` (drawn with material `node_material` where its part
/// names none) cuts out the point at barycentric (u, v): its material has an alpha cutoff
/// and the alpha there — the material's, times the vertex colour's and the texture's
/// (bilinear, unfiltered by sRGB) — is under it, as gbuffer.frag decides.
pub fn cut_out(scene: &Scene, mesh: &MeshData, node_material: usize, triangle: usize, uv: (f64, f64)) -> bool {
    let material = mesh.part_of(triangle).and_then(|p| p.material).unwrap_or(node_material);
    let Some(m) = scene.materials.get(material) else { return false };
    let Some(cutoff) = m.alpha_cutoff else { return false };
    let mut alpha = m.alpha;
    let corners = mesh.indices.get(triangle * 3..triangle * 3 + 3).unwrap_or_default();
    let vertex_alpha = |i: u32| mesh.colors.get(i as usize).map(|c| c[3] as f64 / 255.0);
    if let [a, b, c] = corners {
        if let (Some(x), Some(y), Some(z)) = (vertex_alpha(*a), vertex_alpha(*b), vertex_alpha(*c)) {
            alpha *= x * (1.0 - uv.0 - uv.1) + y * uv.0 + z * uv.1;
        }
    }
    let coords = match m.maps.base_second_uv {
        true => interpolated_uv2(mesh, triangle, uv),
        false => interpolated_uv(mesh, triangle, uv),
    };
    if let Some((t, at)) = m.texture.and_then(|t| scene.textures.get(t)).zip(coords) {
        alpha *= sample_texture(t, at).1;
    }
    alpha < cutoff
}

/// The sRGB decoding of an 8-bit value (IEC 61966-2-1).
fn decode(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The linear colour at texture coordinates `uv` (OBJ's: v up from the image's bottom row).
pub fn sample(image: &RgbaImage, uv: DVec2) -> DVec3 {
    filtered(image, uv, &Sampling::default(), |p| DVec3::new(decode(p[0]), decode(p[1]), decode(p[2])))
}

/// The alpha at texture coordinates `uv`, filtered as [`sample`] filters colour (alpha is not
/// sRGB-encoded).
pub fn sample_alpha(image: &RgbaImage, uv: DVec2) -> f64 {
    filtered(image, uv, &Sampling::default(), |p| p[3] as f64 / 255.0)
}

/// The texel of `texture` at `uv` as its sampling reads it when magnifying: rgb (sRGB-decoded
/// for a colour texture, as stored for data) and alpha, with its wrap modes and filter.
pub fn sample_texture(texture: &TextureData, uv: DVec2) -> (DVec3, f64) {
    let s = &texture.sampling;
    let channel = |c: u8| if s.srgb { decode(c) } else { c as f64 / 255.0 };
    let rgb = filtered(&texture.image, uv, s, |p| DVec3::new(channel(p[0]), channel(p[1]), channel(p[2])));
    (rgb, filtered(&texture.image, uv, s, |p| p[3] as f64 / 255.0))
}

/// A texel index `i` of an axis of `n` texels brought back by `wrap` (Vulkan's addressing
/// modes: repeat, mirrored repeat, clamp to edge).
fn wrapped(i: f64, n: f64, wrap: Wrap) -> u32 {
    let i = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2.0 * n);
            if m < n {
                m
            } else {
                2.0 * n - 1.0 - m
            }
        }
        Wrap::ClampToEdge => i.clamp(0.0, n - 1.0),
    };
    i as u32
}

/// `value` of the texels around `uv`, bilinearly weighted (or the nearest, where the sampling
/// magnifies with nearest), wrapped as the sampling says.
fn filtered<T>(image: &RgbaImage, uv: DVec2, sampling: &Sampling, value: impl Fn([u8; 4]) -> T) -> T
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let (w, h) = (image.width as f64, image.height as f64);
    // Texel centres sit at half-integers; rows count down from the top.
    let (x, y) = (uv.x * w - 0.5, (1.0 - uv.y) * h - 0.5);
    let texel = |i: f64, j: f64| {
        let (i, j) = (wrapped(i, w, sampling.wrap[0]), wrapped(j, h, sampling.wrap[1]));
        value(image.pixel(i.min(image.width - 1), j.min(image.height - 1)))
    };
    if sampling.mag_nearest {
        return texel((x + 0.5).floor(), (y + 0.5).floor());
    }
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let top = texel(x0, y0) * (1.0 - fx) + texel(x0 + 1.0, y0) * fx;
    let bottom = texel(x0, y0 + 1.0) * (1.0 - fx) + texel(x0 + 1.0, y0 + 1.0) * fx;
    top * (1.0 - fy) + bottom * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_lookup_hits_texel_centres_and_wraps() {
        // 2x1: black, white (sRGB 255 = linear 1).
        let image = RgbaImage { width: 2, height: 1, data: vec![0, 0, 0, 255, 255, 255, 255, 255] };
        assert_eq!(sample(&image, DVec2::new(0.25, 0.5)), DVec3::ZERO, "the first texel's centre");
        assert_eq!(sample(&image, DVec2::new(0.75, 0.5)), DVec3::ONE, "the second texel's centre");
        let middle = sample(&image, DVec2::new(0.5, 0.5)).x;
        assert!((middle - 0.5).abs() < 1e-12, "halfway, in linear light: {middle}");
        // u = 0 lies halfway between the last texel (wrapped) and the first.
        assert!((sample(&image, DVec2::new(0.0, 0.5)).x - 0.5).abs() < 1e-12);
        assert!((sample(&image, DVec2::new(1.25, 0.5)).x).abs() < 1e-12, "repeats");
        assert!((decode(188) - 0.5029).abs() < 1e-3, "sRGB 188 is about half in linear light");
    }
}
