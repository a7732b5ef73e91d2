//! The frame's uniform blocks, built from the scene and settings: views, lights, the models'
//! parameters, contours, background, and the materials.

use super::frame_data::{scaled, ViewSetup};
use super::light_tiles::{self, LightTiles};
use super::shadow_fit::{self, ShadowSetup};
use super::uniforms::{FrameUniform, LightUniform, Mat4, MaterialUniform, MaterialsUniform, Vec4};
use crate::common::settings::{RenderSettings, SpecularAa};
use crate::common::view::full_extent;
use crate::scene::camera::Camera;
use crate::scene::graph::Scene;
use crate::shader_interface::{FRAME_LIGHTS, MAX_MATERIALS};
use ash::vk;
use glam::DMat4;

fn v4(v: [f64; 3], w: f64) -> Vec4 {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}

fn m4(m: &DMat4) -> Mat4 {
    m.as_mat4().to_cols_array_2d()
}

/// The frame block, the materials block, what the lighting is specialised for and (with more
/// lights than the frame block holds) the lights binned per tile; camera-relative (every
/// position relative to the eye).
pub fn frame_uniforms(
    scene: &Scene,
    settings: &RenderSettings,
    camera: &Camera,
    views: &[ViewSetup],
    extent: vk::Extent2D,
) -> (FrameUniform, Box<MaterialsUniform>, LightSetup, LightTiles, ShadowSetup) {
    let supersample = settings.aa.supersample();
    let ss = supersample as f32;
    let flag = |on: bool| if on { 1.0 } else { 0.0 };
    let origin = camera.eye;
    let from_origin = DMat4::from_translation(origin);
    let mut frame = FrameUniform::default();
    for (slot, v) in frame.views.iter_mut().zip(views) {
        let relative = v.view_proj * from_origin;
        slot.view_proj = m4(&relative);
        slot.inv_view_proj = m4(&relative.inverse());
        slot.eye = v4((v.eye - origin).to_array(), 1.0);
        let r = scaled(v.rect, supersample);
        slot.viewport = [r.offset.x as f32, r.offset.y as f32, r.extent.width as f32, r.extent.height as f32];
        slot.depth = [camera.near as f32, camera.far as f32, if settings.reversed_z { 1.0 } else { 0.0 }, 0.0];
    }
    let casting = crate::common::shadows::casting(&scene.lights, settings);
    let shadows = match casting.iter().any(|&c| c) {
        true => shadow_fit::fit(scene, camera, full_aspect(settings, extent), &casting, settings.shadows),
        false => ShadowSetup::default(),
    };
    let from_eye = DMat4::from_translation(origin);
    for (slot, layer) in frame.shadow_layers.iter_mut().zip(&shadows.layers) {
        slot.view_proj = m4(&(layer.view_proj * from_eye));
        slot.params = [layer.texel as f32, flag(layer.perspective), 0.0, 0.0];
        let l = layer.light;
        let at = if l.w != 0.0 { l.truncate() - origin } else { l.truncate() };
        slot.light = v4(at.to_array(), l.w);
        slot.casters = layer.casters.map(|x| x as f32);
    }
    // Each casting light's slot: where its layers are; the light's code names the slot.
    let mut codes = vec![0.0; scene.lights.len()];
    let casting_lights = shadows.lights.iter().enumerate().filter_map(|(i, l)| l.map(|l| (i, l)));
    for (slot, (index, l)) in casting_lights.enumerate() {
        frame.shadow_lights[slot] = [l.first as f32, l.count as f32, flag(l.cube), index as f32];
        codes[index] = slot as f32 + 1.0;
    }
    frame.shadow_splits = shadows.splits.map(|z| z.min(f32::MAX as f64) as f32);
    let reach = settings.shadows.filter.reach_texels() as f32;
    frame.shadow = [settings.shadows.map_size as f32, 1.0 / settings.shadows.map_size as f32, reach + 1.0, 0.0];
    let uniforms: Vec<LightUniform> =
        scene.lights.iter().zip(&codes).map(|(l, &code)| light_uniform(l, origin, code)).collect();
    for (slot, l) in frame.lights.iter_mut().zip(&uniforms) {
        *slot = *l;
    }
    let tiled = scene.lights.len() > FRAME_LIGHTS || settings.bench.unculled_lights;
    let lights = LightSetup {
        count: if tiled { 0 } else { scene.lights.len() as u32 },
        tiled,
        shaped: scene.lights.iter().any(|l| l.falloff || l.kind == crate::scene::light::LightKind::Spot),
        emissive: scene.materials.iter().take(MAX_MATERIALS).any(|m| m.emissive.iter().any(|&e| e != 0.0)),
        specular_aa: if settings.viewport_models().contains(&crate::common::settings::Model::Pbr) {
            settings.pbr.specular_aa
        } else {
            SpecularAa::Off
        },
        shadowed: shadows.lights.iter().flatten().count() as u32,
        shadow_filter: settings.shadows.filter,
        // Per view's model (`in_view`).
        environment: false,
    };
    let tiles = if tiled {
        let culling = match (settings.bench.unculled_lights, settings.bench.unsliced_lights) {
            (true, _) => light_tiles::Culling::None,
            (false, true) => light_tiles::Culling::Tiled,
            (false, false) => light_tiles::Culling::Clustered,
        };
        let seen = (&camera.view(), views, camera.near);
        light_tiles::bin(&scene.lights, uniforms, seen, (extent, supersample), culling)
    } else {
        LightTiles::default()
    };
    let slices = tiles.slices;
    frame.light_tiles = [tiles.tiles.0 as f32, tiles.tiles.1 as f32, slices.scale as f32, slices.bias as f32];
    frame.light_lists = [tiles.global.0, tiles.global.1, tiles.all.0, tiles.all.1].map(|v| v as f32);
    frame.ambient = v4([1.0, 1.0, 1.0], 0.0);
    let g = &settings.gooch;
    frame.gooch = [g.b as f32, g.y as f32, g.alpha as f32, g.beta as f32];
    frame.highlight = v4(g.highlight_color, if g.highlight { 1.0 } else { 0.0 });
    let c = &settings.contour;
    frame.contour =
        [c.depth_threshold as f32, c.crease_angle_deg.to_radians().cos() as f32, c.width.clamp(1, 8) as f32, 0.0];
    frame.contour_color = v4(c.color, 1.0);
    frame.background_top = v4(settings.background_top, 1.0);
    frame.background_bottom = v4(settings.background_bottom, 1.0);
    // The background gradient spans the full image; a tile says where its rows start.
    let full = full_extent(settings, extent.into());
    let (full_w, full_h) = (full.width as f32 * ss, full.height as f32 * ss);
    frame.extent = [full_w, full_h, 1.0 / full_w, 1.0 / full_h];
    let tile_y = settings.tile.map_or(0.0, |t| t.y as f32) * ss;
    let tone = match settings.tone_map {
        crate::common::color::ToneMap::Off => 0.0,
        crate::common::color::ToneMap::Neutral => 1.0,
    };
    frame.options = [if settings.energy_normalized { 1.0 } else { 0.0 }, tile_y, c.absolute_threshold as f32, tone];
    let p = &settings.pbr;
    frame.pbr = [WIDENED_VARIANCE, flag(p.energy_compensation), 0.0, WIDENED_BOUND];
    let table = crate::reference::brdf::AlbedoTable::get().values.as_flattened();
    for (slot, four) in frame.brdf_albedo.iter_mut().zip(table.chunks_exact(4)) {
        slot.copy_from_slice(four);
    }
    let bias = crate::reference::brdf::AlbedoTable::bias().values.as_flattened();
    for (slot, four) in frame.brdf_bias.iter_mut().zip(bias.chunks_exact(4)) {
        slot.copy_from_slice(four);
    }
    let q = crate::reference::brdf::fresnel_cosine_table();
    for (slot, four) in frame.fresnel_cosine.iter_mut().zip(q.chunks_exact(4)) {
        slot.copy_from_slice(four);
    }

    let mut materials = Box::<MaterialsUniform>::default();
    for (slot, m) in materials.materials.iter_mut().zip(&scene.materials) {
        let mut u = MaterialUniform::from(m);
        if let Some(octaves) = settings.bench.octaves {
            u.wood_params[1] = octaves.clamp(1, 8) as f32;
        }
        if settings.wood && m.wood {
            u.pbr[2] = m.late_wood_roughness() as f32;
        }
        *slot = u;
    }

    (frame, materials, lights, tiles, shadows)
}

/// The whole image's aspect ratio (a tile's too), which no view is wider than: the cascades'
/// slices bound every view's frustum, and every tile of an image fits the same maps.
fn full_aspect(settings: &RenderSettings, extent: vk::Extent2D) -> f64 {
    let full = full_extent(settings, extent.into());
    full.width as f64 / full.height.max(1) as f64
}

/// `l` as the shaders read it, its position relative to `origin` (the eye): the falloff and
/// cone of `Light::arriving`, their constants worked out here.
fn light_uniform(l: &crate::scene::light::Light, origin: glam::DVec3, shadow: f32) -> LightUniform {
    use crate::scene::light::LightKind;
    let (vector, w) = match l.kind {
        LightKind::Directional => (l.vector, 0.0),
        LightKind::Point | LightKind::Spot => (l.vector - origin, 1.0),
    };
    let (scale, offset) = l.cone();
    let axis = l.direction.normalize_or(glam::DVec3::NEG_Y);
    let near = if l.falloff { crate::scene::light::MIN_DISTANCE } else { 0.0 };
    let spot = if l.kind == LightKind::Spot { 1.0 } else { 0.0 };
    LightUniform {
        position: v4(vector.to_array(), w),
        color: v4(l.radiance().to_array(), shadow as f64),
        spot: v4(axis.to_array(), scale),
        params: [near as f32, l.range.map_or(0.0, |r| 1.0 / r) as f32, offset as f32, spot],
    }
}

/// `SpecularAa::Widened`'s constants (Tokuyoshi & Kaplanyan 2021): the pixel filter's
/// variance σ² in screen space, and κ, the most it widens α².
const WIDENED_VARIANCE: f32 = 1.0 / (2.0 * std::f32::consts::PI);
const WIDENED_BOUND: f32 = 0.18;

/// What the lighting shaders are specialised for: the frame's light count (at most
/// FRAME_LIGHTS) or its tiles, whether any light falls off or is a spot (else the lighting is
/// the plain direction and colour), whether any material emits, the PBR model's specular
/// anti-aliasing. Per-frame facts, so pixels pay only for what the scene uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct LightSetup {
    /// The lights in the frame block (0 with tiles).
    pub count: u32,
    /// The lights are culled per tile (`light_tiles`).
    pub tiled: bool,
    pub shaped: bool,
    pub emissive: bool,
    /// The PBR model's specular anti-aliasing (off where no view is PBR).
    pub specular_aa: SpecularAa,
    /// How many lights cast shadows (`shadow_fit`), looked up with `shadow_filter`; a view
    /// whose model draws none is lit without ([`in_view`](Self::in_view)).
    pub shadowed: u32,
    pub shadow_filter: crate::common::shadows::ShadowFilter,
    /// An environment lights the view's model ([`in_view`](Self::in_view); the frame's maps
    /// hold it: `render::environment`).
    pub environment: bool,
}

impl LightSetup {
    /// The pipeline constants of every stage that lights.
    pub fn constants(&self) -> [(u32, u32); 8] {
        use crate::shader_interface as si;
        [
            (si::SPEC_LIGHT_COUNT, self.count),
            (si::SPEC_LIGHT_TILED, self.tiled as u32),
            (si::SPEC_LIGHT_SHAPED, self.shaped as u32),
            (si::SPEC_EMISSIVE, self.emissive as u32),
            (si::SPEC_SPECULAR_AA, self.specular_aa.index()),
            (si::SPEC_SHADOWS, self.shadowed),
            (si::SPEC_SHADOW_FILTER, if self.shadowed > 0 { self.shadow_filter.index() } else { 0 }),
            (si::SPEC_ENVIRONMENT, self.environment as u32),
        ]
    }

    /// The setup of a view drawn with `model`: without shadows where the model draws none, lit
    /// by the environment where the model takes one.
    pub fn in_view(self, settings: &RenderSettings, model: crate::common::settings::Model) -> Self {
        let shadowed = if settings.shadows_in(model) { self.shadowed } else { 0 };
        let environment = settings.environment.for_model(model).is_some();
        LightSetup { shadowed, environment, ..self }
    }
}
