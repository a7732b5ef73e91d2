//! Image textures in f64: texture coordinates interpolated as the rasterizer does (barycentric
//! over the triangle's corners) and the texel lookup a magnifying sampler makes — bilinear on
//! the full-resolution level, repeating, with each texel decoded from sRGB first (Vulkan
//! decodes sRGB texels before filtering). Minification is not modelled per ray: the
//! pixel-integrated truth averages many rays per pixel, which is the box filter mipmaps
//! approximate.

use crate::image::RgbaImage;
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
    let (w, h) = (image.width as f64, image.height as f64);
    // Texel centres sit at half-integers; rows count down from the top.
    let (x, y) = (uv.x * w - 0.5, (1.0 - uv.y) * h - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |i: f64, j: f64| {
        let (i, j) = (i.rem_euclid(w) as u32, j.rem_euclid(h) as u32);
        let p = image.pixel(i.min(image.width - 1), j.min(image.height - 1));
        DVec3::new(decode(p[0]), decode(p[1]), decode(p[2]))
    };
    let top = texel(x0, y0).lerp(texel(x0 + 1.0, y0), fx);
    let bottom = texel(x0, y0 + 1.0).lerp(texel(x0 + 1.0, y0 + 1.0), fx);
    top.lerp(bottom, fy)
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
