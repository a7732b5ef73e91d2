//! Image textures in f64: texture coordinates interpolated as the rasterizer does (barycentric
//! over the triangle's corners) and the texel lookup a magnifying sampler makes — bilinear on
//! the full-resolution level, repeating, with each texel decoded from sRGB first (Vulkan
//! decodes sRGB texels before filtering). Minification is not modelled per ray: the
//! pixel-integrated truth averages many rays per pixel, which is the box filter mipmaps
//! approximate.

use crate::image::RgbaImage;
use crate::scene::graph::Scene;
use crate::scene::mesh::MeshData;
use glam::{DVec2, DVec3};

/// The texture coordinates at barycentric (u, v) of triangle `triangle`, if the mesh has any.
pub fn interpolated_uv(mesh: &MeshData, triangle: usize, (u, v): (f64, f64)) -> Option<DVec2> {
    let corners = mesh.indices.get(triangle * 3..triangle * 3 + 3)?;
    let uv = |i: u32| mesh.uvs.get(i as usize).map(|t| DVec2::new(t[0] as f64, t[1] as f64));
    let (a, b, c) = (uv(corners[0])?, uv(corners[1])?, uv(corners[2])?);
    Some(a * (1.0 - u - v) + b * u + c * v)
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
    let texture = m.texture.and_then(|t| scene.textures.get(t)).zip(interpolated_uv(mesh, triangle, uv));
    if let Some((t, at)) = texture {
        alpha *= sample_alpha(&t.image, at);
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
    filtered(image, uv, |p| DVec3::new(decode(p[0]), decode(p[1]), decode(p[2])))
}

/// The alpha at texture coordinates `uv`, filtered as [`sample`] filters colour (alpha is not
/// sRGB-encoded).
pub fn sample_alpha(image: &RgbaImage, uv: DVec2) -> f64 {
    filtered(image, uv, |p| p[3] as f64 / 255.0)
}

/// `value` of the texels around `uv`, bilinearly weighted, repeating.
fn filtered<T>(image: &RgbaImage, uv: DVec2, value: impl Fn([u8; 4]) -> T) -> T
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let (w, h) = (image.width as f64, image.height as f64);
    // Texel centres sit at half-integers; rows count down from the top.
    let (x, y) = (uv.x * w - 0.5, (1.0 - uv.y) * h - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |i: f64, j: f64| {
        let (i, j) = (i.rem_euclid(w) as u32, j.rem_euclid(h) as u32);
        value(image.pixel(i.min(image.width - 1), j.min(image.height - 1)))
    };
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
