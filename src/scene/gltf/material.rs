//! glTF materials as illum's: metallic-roughness mapped to the Blinn-Phong and Gooch
//! parameters (docs/methods.md states the mapping), every core texture — base colour,
//! metallic-roughness, normal, occlusion, emissive — decoded (PNG, JPEG; a missing or
//! undecodable one is a note and the factor alone) with its sampler and its coordinate set and
//! texture transform (KHR_texture_transform), which the mesh's vertices carry.

use super::document::{uri_bytes, uri_file, Asset, Log};
use crate::scene::material::{MapRef, Material};
use crate::scene::texture::{Sampling, TextureData, Wrap, MAX_TEXTURE_BYTES, MAX_TEXTURE_SIDE};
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
    /// Per material: the maps of its textures' coordinates — the first set a mesh's vertices
    /// carry and the second (`MapRef::second_uv`), where it has textures.
    pub uv_maps: Vec<[Option<UvMap>; 2]>,
    /// The decoded images the materials' textures index.
    pub textures: Vec<Arc<TextureData>>,
}

/// One texture a material names, as read: the texture, its coordinate map, and the
/// kind's extra factor (a normal texture's scale, an occlusion texture's strength).
struct Named<'a> {
    texture: gltf::Texture<'a>,
    uv: UvMap,
    factor: f64,
}

/// The kinds of texture a material has, in the order their coordinate maps are assigned.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    BaseColor,
    MetallicRoughness,
    Normal,
    Occlusion,
    Emissive,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::BaseColor => "base colour",
            Kind::MetallicRoughness => "metallic-roughness",
            Kind::Normal => "normal",
            Kind::Occlusion => "occlusion",
            Kind::Emissive => "emissive",
        }
    }

    /// Colour textures are sRGB-encoded (§3.9.2, §3.9.3); the others hold data.
    fn srgb(self) -> bool {
        matches!(self, Kind::BaseColor | Kind::Emissive)
    }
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
    // Each (image, sampling) decoded once: a colour and a data use of one image are two.
    let mut decoded: Vec<((usize, Sampling), Result<usize, String>)> = Vec::new();
    let (mut blend, mut third_maps) = (Vec::new(), Vec::new());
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
        // KHR_materials_emissive_strength scales the factor.
        let strength = m.emissive_strength().unwrap_or(1.0) as f64;
        material.emissive = m.emissive_factor().map(|e| e as f64 * strength);
        fn info(i: gltf::texture::Info<'_>) -> Named<'_> {
            Named { uv: uv_map_of(&i), texture: i.texture(), factor: 1.0 }
        }
        let named = [
            (Kind::BaseColor, pbr.base_color_texture().map(info)),
            (Kind::MetallicRoughness, pbr.metallic_roughness_texture().map(info)),
            (
                Kind::Normal,
                m.normal_texture().map(|t| Named {
                    uv: uv_map_from(t.tex_coord(), t.extension_value("KHR_texture_transform")),
                    texture: t.texture(),
                    factor: t.scale() as f64,
                }),
            ),
            (
                Kind::Occlusion,
                m.occlusion_texture().map(|t| Named {
                    uv: uv_map_from(t.tex_coord(), t.extension_value("KHR_texture_transform")),
                    texture: t.texture(),
                    factor: t.strength() as f64,
                }),
            ),
            (Kind::Emissive, m.emissive_texture().map(info)),
        ];
        let mut maps: [Option<UvMap>; 2] = [None, None];
        for (kind, named) in named {
            let Some(named) = named else { continue };
            let sampling = sampling_of(&named.texture, kind.srgb());
            let image = named.texture.source().index();
            let slot = match decoded.iter().find(|(key, _)| *key == (image, sampling)) {
                Some((_, Ok(slot))) => Some(*slot),
                // The same image failed for another texture: said again for this one.
                Some((_, Err(why))) => {
                    log.notes.push(unusable(&name, kind.name(), why));
                    None
                }
                None => {
                    let slot = texture(asset, &mut out.textures, image, sampling);
                    match &slot {
                        Err(why) => log.notes.push(unusable(&name, kind.name(), why)),
                        // Its file is watched (hot reload), where it has one.
                        Ok(slot) if out.textures[*slot].path.is_file() => {
                            log.sources.push(out.textures[*slot].path.clone())
                        }
                        Ok(_) => {}
                    }
                    decoded.push(((image, sampling), slot.clone()));
                    slot.ok()
                }
            };
            let Some(texture) = slot else { continue };
            // The first two distinct coordinate maps ride on the vertices; a third is read
            // through the first (noted).
            let second_uv = match maps {
                [None, _] => {
                    maps[0] = Some(named.uv);
                    false
                }
                [Some(first), _] if first == named.uv => false,
                [_, None] => {
                    maps[1] = Some(named.uv);
                    true
                }
                [_, Some(second)] if second == named.uv => true,
                _ => {
                    third_maps.push(format!("{} ({})", crate::files::quote(&name), kind.name()));
                    false
                }
            };
            let map = Some(MapRef { texture, second_uv });
            match kind {
                Kind::BaseColor => {
                    material.texture = Some(texture);
                    material.maps.base_second_uv = second_uv;
                }
                Kind::MetallicRoughness => material.maps.metallic_roughness = map,
                Kind::Normal => {
                    material.maps.normal = map;
                    material.maps.normal_scale = named.factor;
                }
                Kind::Occlusion => {
                    material.maps.occlusion = map;
                    material.maps.occlusion_strength = named.factor.clamp(0.0, 1.0);
                }
                Kind::Emissive => material.maps.emissive = map,
            }
        }
        out.materials.push(material);
        out.uv_maps.push(maps);
    }
    // glTF's default material (§3.9.1: base colour 1, metallic 1, roughness 1).
    out.materials.push(blinn_phong("glTF default".into(), [1.0; 3], 1.0, 1.0));
    out.uv_maps.push([None, None]);
    let listed = |names: &[String]| names.iter().map(|n| crate::files::quote(n)).collect::<Vec<_>>().join(", ");
    if !blend.is_empty() {
        log.notes.push(format!(
            "alpha mode BLEND is drawn opaque (the G-buffer holds one surface a pixel): {}",
            listed(&blend)
        ));
    }
    if !third_maps.is_empty() {
        log.notes.push(format!(
            "a third coordinate set or texture transform in one material is read through its first: {}",
            third_maps.join(", ")
        ));
    }
    out
}

/// How a texture is sampled: its sampler's filters and wrap modes (§3.8.4, §5.26), `srgb` for
/// a colour texture.
fn sampling_of(texture: &gltf::Texture, srgb: bool) -> Sampling {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let s = texture.sampler();
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let (min_nearest, mipmaps) = match s.min_filter() {
        None | Some(MinFilter::LinearMipmapLinear) => (false, Some(true)),
        Some(MinFilter::Nearest) => (true, None),
        Some(MinFilter::Linear) => (false, None),
        Some(MinFilter::NearestMipmapNearest) => (true, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (false, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (true, Some(true)),
    };
    Sampling {
        srgb,
        wrap: [wrap(s.wrap_s()), wrap(s.wrap_t())],
        mag_nearest: s.mag_filter() == Some(MagFilter::Nearest),
        min_nearest,
        mipmaps,
    }
}

/// The map of a texture reference: its coordinate set and its KHR_texture_transform.
fn uv_map_of(info: &gltf::texture::Info) -> UvMap {
    match info.texture_transform() {
        None => uv_map_from(info.tex_coord(), None),
        Some(t) => transform(info.tex_coord(), t.offset(), t.rotation(), t.scale(), t.tex_coord()),
    }
}

/// The map of a normal or occlusion texture reference, whose KHR_texture_transform the gltf
/// crate leaves as JSON (`extension`); a malformed one is read as absent.
fn uv_map_from(set: u32, extension: Option<&serde_json::Value>) -> UvMap {
    let Some(t) = extension else { return transform(set, [0.0; 2], 0.0, [1.0; 2], None) };
    let pair = |key: &str, default: [f32; 2]| -> [f32; 2] {
        match t.get(key).and_then(|v| v.as_array()).map(|a| a.iter().map(|x| x.as_f64()).collect::<Vec<_>>()) {
            Some(v) if v.len() == 2 && v.iter().all(Option::is_some) => [v[0].unwrap() as f32, v[1].unwrap() as f32],
            _ => default,
        }
    };
    let rotation = t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
    let set_override = t.get("texCoord").and_then(|v| v.as_u64()).map(|v| v as u32);
    transform(set, pair("offset", [0.0; 2]), rotation, pair("scale", [1.0; 2]), set_override)
}

/// translation · rotation · scale, the rotation as the extension's [[cos, sin], [−sin, cos]].
fn transform(set: u32, [ox, oy]: [f32; 2], r: f32, [sx, sy]: [f32; 2], set_override: Option<u32>) -> UvMap {
    let (s, c) = r.sin_cos();
    UvMap { set: set_override.unwrap_or(set), matrix: [[c * sx, s * sy, ox], [-s * sx, c * sy, oy]] }
}

/// The note for a texture that cannot be used: the material keeps its factor.
fn unusable(material: &str, kind: &str, why: &str) -> String {
    format!("material {}: {kind} texture {why}; drawn with its factor", crate::files::quote(material))
}

/// Decodes image `image` into `textures` and returns its slot, or why it cannot be used (unreadable, undecodable, or the texture
/// slots full).
fn texture(
    asset: &Asset,
    textures: &mut Vec<Arc<TextureData>>,
    image: usize,
    sampling: Sampling,
) -> Result<usize, String> {
    let label = format!("images[{image}]");
    let source = asset.doc.images().nth(image).ok_or_else(|| format!("{label} does not exist"))?.source();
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
    let named = match &path {
        Some(file) => format!("{label} ({})", file.file_name().map_or(file.display(), |n| Path::new(n).display())),
        None => label.clone(),
    };
    let image = bytes.and_then(|b| match b.is_empty() {
        true => Err(format!("{named}: empty file")),
        false => crate::image::decode_image(&b, &named, MAX_TEXTURE_SIDE),
    })?;
    if textures.len() >= MAX_TEXTURES {
        return Err(format!("{named} left out: at most {MAX_TEXTURES} textures are supported"));
    }
    let used = textures.iter().map(|t| crate::scene::texture::gpu_bytes(&t.image)).sum();
    crate::scene::texture::check_budget(used, &image, crate::scene::texture::MAX_TEXTURE_MEMORY)
        .map_err(|why| format!("{named} {why}"))?;
    let path = path.unwrap_or_else(|| std::path::PathBuf::from(format!("{}#{label}", asset.origin)));
    textures.push(TextureData::sampled(path, image, sampling));
    Ok(textures.len() - 1)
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
