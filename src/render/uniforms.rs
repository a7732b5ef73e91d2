//! The std140 uniform blocks of shaders-glsl/include/frame.glsl and node.glsl, byte for byte.
//! Every field is a vec4, a mat4 or an array of them (or of structs of them), so `repr(C)` has no padding (bytemuck's
//! `Pod` derive checks that at compile time) and each offset is the std140 one (asserted per
//! field below).

use crate::scene::material::Material;
use crate::shader_interface::{
    BRDF_TABLE_SIZE, FRAME_LIGHTS, MAX_MATERIALS, MAX_SHADOWED_LIGHTS, MAX_SHADOW_LAYERS, MAX_VIEWS,
};
use bytemuck::{Pod, Zeroable};

pub type Vec4 = [f32; 4];
pub type Mat4 = [[f32; 4]; 4];

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ViewUniform {
    pub view_proj: Mat4,
    pub inv_view_proj: Mat4,
    pub eye: Vec4,
    pub viewport: Vec4,
    /// near, far, reversed-Z flag, unused.
    pub depth: Vec4,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct LightUniform {
    pub position: Vec4,
    pub color: Vec4,
    /// A spot's unit axis (xyz) and its cone's scale (w).
    pub spot: Vec4,
    /// x: the falloff's nearest distance (0: no falloff), y: 1 / range (0: none), z: the
    /// cone's offset, w: 1 for a spot.
    pub params: Vec4,
}

/// One layer of the shadow map array (`render::shadow_fit`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ShadowLayerUniform {
    /// Camera-relative position → the map's clip space.
    pub view_proj: Mat4,
    /// x: a texel's world size (at unit depth where perspective), y: perspective (1), z and w
    /// unused.
    pub params: Vec4,
    /// w = 1: the light's camera-relative position; w = 0: the direction its light travels.
    pub light: Vec4,
    /// The casters' footprint in the map's texture coordinates (min u, min v, max u, max v;
    /// min > max: none): outside it no lookup can find a caster.
    pub casters: Vec4,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniform {
    pub views: [ViewUniform; MAX_VIEWS],
    /// The scene's first lights: all of them where it has at most this many (no tiles).
    pub lights: [LightUniform; FRAME_LIGHTS],
    pub ambient: Vec4,
    pub gooch: Vec4,
    pub highlight: Vec4,
    pub contour: Vec4,
    pub contour_color: Vec4,
    pub background_top: Vec4,
    pub background_bottom: Vec4,
    pub extent: Vec4,
    /// x: energy-normalized specular, y: the first row of a tile in the full image, z: absolute
    /// depth threshold, w: tone mapping (1: PBR Neutral).
    pub options: Vec4,
    /// The PBR model: x the widened specular anti-aliasing's variance σ², y energy compensation
    /// on (1), z unused, w the widening's bound κ.
    pub pbr: Vec4,
    /// Light culling's tiles per row and per column, the scene's light count, unused.
    pub light_tiles: Vec4,
    /// In the light lists: the global list's first and count, every light's first and count.
    pub light_lists: Vec4,
    /// The specular lobe's directional albedo E(μ_o, α²) (`reference::brdf::AlbedoTable`),
    /// row-major, four entries a vec4.
    pub brdf_albedo: [Vec4; BRDF_TABLE_VEC4S],
    /// The shadow maps' size in texels, its inverse, the normal offset in texels (the filter's
    /// reach plus one), unused.
    pub shadow: Vec4,
    /// The view depth where each cascade ends (`shadow_fit::ShadowSetup::splits`).
    pub shadow_splits: Vec4,
    /// Per shadow-casting light: its first layer, its layer count, cube faces (1), its index
    /// among the scene's lights.
    pub shadow_lights: [Vec4; MAX_SHADOWED_LIGHTS],
    pub shadow_layers: [ShadowLayerUniform; MAX_SHADOW_LAYERS],
    /// The lobe's Schlick share B(μ_o, α²) (`AlbedoTable::bias`), as `brdf_albedo`: the
    /// environment's split sum.
    pub brdf_bias: [Vec4; BRDF_TABLE_VEC4S],
    /// The Lambert part's Fresnel loss Q(μ_o) under light from everywhere
    /// (`reference::brdf::fresnel_cosine_table`).
    pub fresnel_cosine: [Vec4; BRDF_TABLE_SIZE / 4],
}

impl Default for FrameUniform {
    fn default() -> Self {
        Self::zeroed()
    }
}

/// The albedo table's vec4s in the frame block.
pub const BRDF_TABLE_VEC4S: usize = BRDF_TABLE_SIZE * BRDF_TABLE_SIZE / 4;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct MaterialUniform {
    pub base_color: Vec4,
    /// ambient, specular, shininess, and the image texture's index + 1 (0: none; wood is a
    /// pipeline variant, not a uniform).
    pub coeffs: Vec4,
    pub wood_light: Vec4,
    pub wood_dark: Vec4,
    pub wood_params: Vec4,
    /// rgb: the emitted radiance; w: the alpha cutoff (negative: none).
    pub emissive: Vec4,
    /// The PBR model's metallic, roughness, the dark wood rings' roughness (= roughness where
    /// no wood is drawn), the occlusion of indirect light (1; a texel's where textured).
    pub pbr: Vec4,
    /// The metallic-roughness, normal, occlusion and emissive textures' indices + 1 (0: none).
    pub maps: Vec4,
    /// The normal texture's scale, the occlusion's strength, which textures read the second
    /// coordinate set (`MAP_SECOND_UV_*` bits), and `MAP_FLAG_*` bits; as f32.
    pub map_params: Vec4,
}

use crate::scene::material::MapRef;

impl From<&Material> for MaterialUniform {
    fn from(m: &Material) -> Self {
        let c = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
        Self {
            base_color: c(m.base_color, m.alpha),
            coeffs: [
                m.ambient as f32,
                m.specular as f32,
                m.shininess as f32,
                m.texture.map_or(0.0, |t| t as f32 + 1.0),
            ],
            wood_light: c(m.wood_light, m.ring_scale),
            wood_dark: c(m.wood_dark, m.wobble),
            wood_params: [m.wood_frequency as f32, m.octaves as f32, m.ring_fall as f32, 0.0],
            emissive: c(m.emissive, m.alpha_cutoff.unwrap_or(-1.0)),
            // The dark rings' roughness is the frame's to set (`frame_uniforms`: wood drawn).
            pbr: {
                let (metallic, roughness) = m.metallic_roughness();
                // w: the occlusion of indirect light (a texel's, `material_texel.glsl`).
                [metallic as f32, roughness as f32, roughness as f32, 1.0]
            },
            maps: {
                let index = |r: Option<MapRef>| r.map_or(0.0, |r| r.texture as f32 + 1.0);
                let maps = &m.maps;
                [index(maps.metallic_roughness), index(maps.normal), index(maps.occlusion), index(maps.emissive)]
            },
            map_params: {
                use crate::shader_interface as si;
                let maps = &m.maps;
                let second = |r: Option<MapRef>, bit: u32| if r.is_some_and(|r| r.second_uv) { bit } else { 0 };
                let bits = if maps.base_second_uv { si::MAP_SECOND_UV_BASE } else { 0 }
                    | second(maps.metallic_roughness, si::MAP_SECOND_UV_METALLIC_ROUGHNESS)
                    | second(maps.normal, si::MAP_SECOND_UV_NORMAL)
                    | second(maps.occlusion, si::MAP_SECOND_UV_OCCLUSION)
                    | second(maps.emissive, si::MAP_SECOND_UV_EMISSIVE);
                // A metallic-roughness texture gives Blinn-Phong and Gooch their parameters
                // per texel, through the mapping the factors had (`gltf::material::blinn_phong`).
                let flags = if maps.metallic_roughness.is_some() { si::MAP_FLAG_BLINN_PHONG_PER_TEXEL } else { 0 };
                [maps.normal_scale as f32, maps.occlusion_strength as f32, bits as f32, flags as f32]
            },
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MaterialsUniform {
    pub materials: [MaterialUniform; MAX_MATERIALS],
}

impl Default for MaterialsUniform {
    fn default() -> Self {
        Self::zeroed()
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct NodeUniform {
    /// Object → camera-relative world, affine: its first three rows (the fourth is 0 0 0 1).
    /// Its normal matrix is computed where it is used (node.glsl). 64 bytes in all, one cache
    /// line: at 100,000 nodes writing the blocks is a fifth of the build's time.
    pub rows: [[f32; 4]; 3],
    /// The eye in object space (where `NODE_EYE_OUTSIDE` is set).
    pub eye_object: [f32; 3],
    /// The material index (`NODE_MATERIAL_MASK`) and the `NODE_*` flags (shader_interface).
    pub bits: u32,
}

impl NodeUniform {
    /// The block of the affine `model` (its fourth row is taken as 0 0 0 1) and `material`.
    pub fn new(model: &glam::DMat4, material: u32) -> Self {
        let m = model.as_mat4();
        Self {
            rows: [m.row(0).to_array(), m.row(1).to_array(), m.row(2).to_array()],
            eye_object: [0.0; 3],
            bits: material,
        }
    }

    pub fn set_material(&mut self, material: u32) {
        let mask = crate::shader_interface::NODE_MATERIAL_MASK;
        self.bits = (self.bits & !mask) | (material & mask);
    }

    /// Sets or clears `flag` (a `NODE_*` flag bit).
    pub fn set_flag(&mut self, flag: u32, on: bool) {
        self.bits = if on { self.bits | flag } else { self.bits & !flag };
    }

    pub fn flag(&self, flag: u32) -> bool {
        self.bits & flag != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// Offsets by the std140 rules (OpenGL 4.6 spec, section 7.6.2.2): vec4 and mat4 columns
    /// align to 16 bytes and arrays of them have a 16-byte stride, so each field starts where
    /// the previous one ends.
    #[test]
    fn fields_sit_at_their_std140_offsets() {
        assert_eq!(
            [offset_of!(ViewUniform, view_proj), offset_of!(ViewUniform, inv_view_proj), offset_of!(ViewUniform, eye)],
            [0, 64, 128]
        );
        assert_eq!(
            [offset_of!(ViewUniform, viewport), offset_of!(ViewUniform, depth), size_of::<ViewUniform>()],
            [144, 160, 176]
        );
        assert_eq!(
            [
                offset_of!(LightUniform, position),
                offset_of!(LightUniform, color),
                offset_of!(LightUniform, spot),
                offset_of!(LightUniform, params),
                size_of::<LightUniform>()
            ],
            [0, 16, 32, 48, 64]
        );
        let frame = [
            offset_of!(FrameUniform, views),
            offset_of!(FrameUniform, lights),
            offset_of!(FrameUniform, ambient),
            offset_of!(FrameUniform, gooch),
            offset_of!(FrameUniform, highlight),
            offset_of!(FrameUniform, contour),
            offset_of!(FrameUniform, contour_color),
            offset_of!(FrameUniform, background_top),
            offset_of!(FrameUniform, background_bottom),
            offset_of!(FrameUniform, extent),
            offset_of!(FrameUniform, options),
            offset_of!(FrameUniform, pbr),
            offset_of!(FrameUniform, light_tiles),
            offset_of!(FrameUniform, light_lists),
            offset_of!(FrameUniform, brdf_albedo),
            offset_of!(FrameUniform, shadow),
            offset_of!(FrameUniform, shadow_splits),
            offset_of!(FrameUniform, shadow_lights),
            offset_of!(FrameUniform, shadow_layers),
            offset_of!(FrameUniform, brdf_bias),
            offset_of!(FrameUniform, fresnel_cosine),
            size_of::<FrameUniform>(),
        ];
        assert_eq!(
            frame,
            [
                0, 528, 784, 800, 816, 832, 848, 864, 880, 896, 912, 928, 944, 960, 976, 2000, 2016, 2032, 2096, 4784,
                5808, 5872
            ]
        );
        assert_eq!(
            [
                offset_of!(ShadowLayerUniform, params),
                offset_of!(ShadowLayerUniform, light),
                offset_of!(ShadowLayerUniform, casters),
                size_of::<ShadowLayerUniform>()
            ],
            [64, 80, 96, 112]
        );
        let material = [
            offset_of!(MaterialUniform, base_color),
            offset_of!(MaterialUniform, coeffs),
            offset_of!(MaterialUniform, wood_light),
            offset_of!(MaterialUniform, wood_dark),
            offset_of!(MaterialUniform, wood_params),
            offset_of!(MaterialUniform, emissive),
            offset_of!(MaterialUniform, pbr),
            offset_of!(MaterialUniform, maps),
            offset_of!(MaterialUniform, map_params),
            size_of::<MaterialUniform>(),
        ];
        assert_eq!(material, [0, 16, 32, 48, 64, 80, 96, 112, 128, 144]);
        assert_eq!(size_of::<MaterialsUniform>(), 144 * MAX_MATERIALS);
        // std430 (node.glsl's storage buffer): a uint after a vec3 fills its fourth word.
        let node = [
            offset_of!(NodeUniform, rows),
            offset_of!(NodeUniform, eye_object),
            offset_of!(NodeUniform, bits),
            size_of::<NodeUniform>(),
        ];
        assert_eq!(node, [0, 48, 60, 64]);
    }
}
