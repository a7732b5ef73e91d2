//! glTF materials as illum's: metallic-roughness mapped to the Blinn-Phong and Gooch
//! parameters (docs/methods.md states the mapping), base colour textures decoded (PNG, JPEG;
//! a missing or undecodable one is a note and the base colour) with their texture transform
//! (KHR_texture_transform) kept for the texture coordinates.

use super::document::{uri_bytes, uri_file, Asset, Log};
use crate::scene::material::Material;
use crate::scene::texture::{TextureData, MAX_TEXTURE_BYTES, MAX_TEXTURE_SIDE};
use crate::scene::MAX_TEXTURES;
use std::path::Path;
use std::sync::Arc;

/// How a material's texture reads a primitive's texture coordinates: which set, and the
/// affine map (KHR_texture_transform: translation · rotation · scale) applied to them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvMap {
    pub set: u32,
    /// Rows of the 2×3 matrix: u' = m[0]·(u, v, 1), v' = m[1]·(u, v, 1).
    pub matrix: [[f32; 3]; 2],
}

impl UvMap {
    /// `uv` (glTF's, origin at the image's top left) mapped, then turned to illum's texture
    /// coordinates (OBJ's, origin at the bottom left).
    pub fn apply(&self, [u, v]: [f32; 2]) -> [f32; 2] {
        let [a, b] = self.matrix;
        [a[0] * u + a[1] * v + a[2], 1.0 - (b[0] * u + b[1] * v + b[2])]
    }
}

/// The file's materials (and, last, glTF's default material for primitives without one).
pub struct Materials {
    pub materials: Vec<Material>,
    /// Per material: its base colour texture's coordinates, where it has a texture.
    pub uv_maps: Vec<Option<UvMap>>,
    /// The decoded images the materials' `texture` index.
    pub textures: Vec<Arc<TextureData>>,
}

/// A metallic-roughness material (`base` linear RGB) as illum's: its base colour, metallic and
/// roughness kept as authored (the PBR model's), and for Blinn-Phong and Gooch, with
/// w = metallic · (1 − roughness) the share of a metal's reflection that shows as a highlight
/// rather than a blur: shininess s = 2 / α² − 2 with α = roughness² (the Blinn-Phong exponent whose lobe matches
/// Beckmann's of width α, Walter et al. 2007, "Microfacet Models for Refraction"), in
/// [1, 4096]; k_s = F0 · (s + 8) / 8 at most 1, with F0 = mix(0.04, max(base), metallic · w)
/// (glTF 2.0 Appendix B's F0 where the reflection is a highlight) and (s + 8) / 8 the
/// normalised Blinn-Phong lobe's peak relative to Lambert's (Akenine-Möller et al.,
/// Real-Time Rendering).
pub fn blinn_phong(name: String, base: [f64; 3], metallic: f64, roughness: f64) -> Material {
    let (metallic, roughness) = (metallic.clamp(0.0, 1.0), roughness.clamp(0.0, 1.0));
    let highlight = metallic * (1.0 - roughness);
    let alpha = (roughness * roughness).max(1e-3);
    let shininess = (2.0 / (alpha * alpha) - 2.0).clamp(1.0, 4096.0);
    let f0 = 0.04 + (base.iter().fold(0.0f64, |a, &b| a.max(b)) - 0.04) * highlight;
    Material {
        name,
        base_color: base.map(|c| c.clamp(0.0, 1.0)),
        specular: (f0 * (shininess + 8.0) / 8.0).min(1.0),
        shininess,
        metallic: Some(metallic),
        roughness: Some(roughness),
        ..Material::default()
    }
}

/// Every material of the file, its textures decoded; `log` gets one note per kind of thing
/// drawn differently from the file, and the image files read.
pub fn materials(asset: &Asset, log: &mut Log) -> Materials {
    let mut out = Materials { materials: Vec::new(), uv_maps: Vec::new(), textures: Vec::new() };
    let mut images: Vec<(usize, Option<usize>)> = Vec::new();
    let (mut blend, mut emissive) = (Vec::new(), Vec::new());
    for m in asset.doc.materials() {
        let i = m.index().unwrap_or(0);
        let name = m.name().map_or_else(|| format!("materials[{i}]"), str::to_string);
        let pbr = m.pbr_metallic_roughness();
        let [r, g, b, a] = pbr.base_color_factor().map(|c| c as f64);
        let mut material =
            blinn_phong(name.clone(), [r, g, b], pbr.metallic_factor() as f64, pbr.roughness_factor() as f64);
        material.alpha = a.clamp(0.0, 1.0);
        match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => {}
            // §3.9.4: the cutoff defaults to 0.5.
            gltf::material::AlphaMode::Mask => {
                material.alpha_cutoff = Some(m.alpha_cutoff().unwrap_or(0.5).clamp(0.0, 1.0) as f64);
            }
            gltf::material::AlphaMode::Blend => blend.push(name.clone()),
        }
        // KHR_materials_emissive_strength scales the factor; the emissive texture is not drawn.
        let strength = m.emissive_strength().unwrap_or(1.0) as f64;
        material.emissive = m.emissive_factor().map(|e| e as f64 * strength);
        if m.emissive_texture().is_some() {
            emissive.push(name.clone());
        }
        let mut uv_map = None;
        if let Some(info) = pbr.base_color_texture() {
            let image = info.texture().source().index();
            let known = images.iter().find(|(at, _)| *at == image).map(|(_, t)| *t);
            let slot = match known {
                Some(slot) => slot,
                None => {
                    let slot = texture(asset, log, &mut out.textures, image, &name);
                    images.push((image, slot));
                    slot
                }
            };
            if let Some(slot) = slot {
                material.texture = Some(slot);
                uv_map = Some(uv_map_of(&info));
            }
        }
        out.materials.push(material);
        out.uv_maps.push(uv_map);
    }
    // glTF's default material (§3.9.1: base colour 1, metallic 1, roughness 1).
    out.materials.push(blinn_phong("glTF default".into(), [1.0; 3], 1.0, 1.0));
    out.uv_maps.push(None);
    let listed = |names: &[String]| names.iter().map(|n| crate::files::quote(n)).collect::<Vec<_>>().join(", ");
    if !blend.is_empty() {
        log.notes.push(format!(
            "alpha mode BLEND is drawn opaque (the G-buffer holds one surface a pixel): {}",
            listed(&blend)
        ));
    }
    if !emissive.is_empty() {
        log.notes.push(format!("emissive textures are not drawn (their factor is): {}", listed(&emissive)));
    }
    out
}

/// The map of a texture reference: its coordinate set and its KHR_texture_transform.
fn uv_map_of(info: &gltf::texture::Info) -> UvMap {
    let identity = UvMap { set: info.tex_coord(), matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] };
    let Some(t) = info.texture_transform() else { return identity };
    let ([ox, oy], [sx, sy], r) = (t.offset(), t.scale(), t.rotation());
    let (s, c) = r.sin_cos();
    UvMap {
        set: t.tex_coord().unwrap_or(identity.set),
        // translation · rotation · scale, the rotation as the extension's
        // [[cos, sin], [−sin, cos]].
        matrix: [[c * sx, s * sy, ox], [-s * sx, c * sy, oy]],
    }
}

/// Decodes image `image` into `textures` and returns its slot; `None` (with a note) when it
/// cannot be read or decoded, or the texture slots are full: the material keeps its colour.
fn texture(
    asset: &Asset,
    log: &mut Log,
    textures: &mut Vec<Arc<TextureData>>,
    image: usize,
    material: &str,
) -> Option<usize> {
    let source = asset.doc.images().nth(image)?.source();
    let (bytes, path) = match source {
        gltf::image::Source::View { view, .. } => {
            let bytes = asset.buffers[view.buffer().index()].get(view.offset()..view.offset() + view.length());
            (
                bytes
                    .map(<[u8]>::to_vec)
                    .ok_or_else(|| format!("bufferViews[{}] runs beyond its buffer", view.index())),
                None,
            )
        }
        gltf::image::Source::Uri { uri, .. } => {
            let path = uri_file(asset, uri);
            (uri_bytes(asset, uri, MAX_TEXTURE_BYTES), path)
        }
    };
    // The image's file where it has one ("images[3] (FlightHelmet_normal.png)"): what a user
    // can look for.
    let label = format!("images[{image}]");
    let named = match &path {
        Some(file) => format!("{label} ({})", file.file_name().map_or(file.display(), |n| Path::new(n).display())),
        None => label.clone(),
    };
    let decoded = bytes.and_then(|b| match b.is_empty() {
        true => Err(format!("{named}: empty file")),
        false => crate::image::decode_image(&b, &named, MAX_TEXTURE_SIDE),
    });
    let note = |why: String| {
        format!("material {}: base colour texture {why}; drawn with its base colour", crate::files::quote(material))
    };
    match decoded {
        Err(e) => {
            log.notes.push(note(e));
            None
        }
        Ok(_) if textures.len() >= MAX_TEXTURES => {
            log.notes.push(note(format!("{label} left out: at most {MAX_TEXTURES} textures are supported")));
            None
        }
        Ok(image) => {
            let path = path.unwrap_or_else(|| std::path::PathBuf::from(format!("{}#{label}", asset.origin)));
            if path.is_file() {
                log.sources.push(path.clone());
            }
            textures.push(TextureData::new(path, image));
            Some(textures.len() - 1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_white_dielectric_keeps_its_colour_and_rougher_means_a_wider_dimmer_highlight() {
        let smooth = blinn_phong("a".into(), [1.0; 3], 0.0, 0.3);
        let rough = blinn_phong("b".into(), [1.0; 3], 0.0, 0.8);
        assert_eq!(smooth.base_color, [1.0; 3]);
        assert!(smooth.shininess > rough.shininess && smooth.specular > rough.specular);
        // roughness 0.5: α = 0.25, s = 2 / 0.0625 − 2 = 30, k_s = 0.04 · 38 / 8.
        let mid = blinn_phong("c".into(), [0.5; 3], 0.0, 0.5);
        assert!((mid.shininess - 30.0).abs() < 1e-9 && (mid.specular - 0.19).abs() < 1e-9);
        let metal = blinn_phong("d".into(), [0.9, 0.6, 0.2], 1.0, 0.0);
        assert_eq!((metal.specular, metal.base_color[0]), (1.0, 0.9));
        assert_eq!(metal.metallic_roughness(), (1.0, 0.0), "kept for the PBR model");
        assert!(metal.validate().is_ok() && metal.shininess == 4096.0);
        // A rough metal (glTF's default material) is drawn as a diffuse surface of its colour.
        let rough_metal = blinn_phong("e".into(), [0.9, 0.6, 0.2], 1.0, 1.0);
        assert_eq!(rough_metal.base_color, [0.9, 0.6, 0.2]);
        assert!(rough_metal.specular < 0.05);
    }

    #[test]
    fn texture_transform_maps_then_flips_to_bottom_left_origin() {
        let identity = UvMap { set: 0, matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] };
        assert_eq!(identity.apply([0.25, 0.0]), [0.25, 1.0]);
        let shifted = UvMap { set: 0, matrix: [[2.0, 0.0, 0.5], [0.0, 2.0, 0.0]] };
        assert_eq!(shifted.apply([0.25, 0.25]), [1.0, 0.5]);
    }
}
