//! Scene + settings → the uniform data and draw list of one frame (CPU only). The caller
//! builds it, the renderer uploads and draws it, the bench times it, and capture reads back
//! which draw was which node.

use super::cull::{closed_cull, Cull};
pub use super::draw_sink::NodeBlocks;
use super::draw_sink::{prefetch_node, KeyRuns, NodeSink, PREFETCH_AHEAD};
pub use super::draws::{Draw, DrawClass, MeshKey, Outline};
use super::frame_uniforms::frame_uniforms;
use super::uniforms::{FrameUniform, MaterialsUniform, NodeUniform};
use crate::common::settings::{Antialiasing, RenderSettings};
pub use crate::common::view::{full_extent, view_setups, ViewSetup};
use crate::common::view::{Extent, Rect};
use crate::scene::graph::{cofactor, Scene, Shape, Tessellation};
use crate::scene::lod;
pub use crate::scene::lod::bounds_radius_px;
use crate::shader_interface::{MAX_MATERIALS, MAX_TEXTURES, NODE_CUBE_IN_FRONT, NODE_DET_NEGATIVE, NODE_EYE_OUTSIDE};
use ash::vk;
use glam::{DMat4, DVec3};

pub struct FrameData {
    pub frame: FrameUniform,
    pub materials: Box<MaterialsUniform>,
    pub draws: Vec<Draw>,
    /// Draw i's node block (its instance's), packed as the GPU reads them.
    pub nodes: NodeBlocks,
    /// The instanced draws: runs of `draws` of one class, mesh and index range, in order (noted
    /// as the build pushes the draws: walking them again costs a cache miss each).
    pub batches: Vec<(DrawClass, std::ops::Range<usize>)>,
    pub views: Vec<ViewSetup>,
    /// What the lighting shaders are specialised for (the lights in `frame.lights`).
    pub lights: super::frame_uniforms::LightSetup,
    /// Every light and the tiles' lists, where `lights.tiled` (else empty); the shadow maps'
    /// layers (none: no light casts).
    pub light_tiles: super::light_tiles::LightTiles,
    pub shadows: super::shadow_fit::ShadowSetup,
    /// The settings the frame was built with (pipeline variants, clear values).
    pub settings: RenderSettings,
    /// Visible nodes with a shape that no view's frustum reaches (not drawn).
    pub culled: usize,
    /// G-buffer pixels per output pixel along each axis (the anti-aliasing's): the G-buffer
    /// pass draws `views` scaled by it, the post pass filters back to `views`.
    pub supersample: u32,
    /// The particle simulation's steps and draws (`None`: no emitters, or particles off).
    pub particles: Option<super::particle_data::ParticleFrame>,
    /// The scene's image textures, which the materials' texture indices name.
    pub textures: Vec<std::sync::Arc<crate::scene::texture::TextureData>>,
    /// The post-process pass would only copy the shaded image and draw the background (no
    /// contour lines, no anti-aliasing in it: analytic coverage blends its fringes in the
    /// shading subpass): the shading subpass writes the output over the background (copied in
    /// or drawn: `render::background`), the post pass is skipped (`passes::gbuffer`).
    pub direct: bool,
    /// The mesh edges analytic anti-aliasing draws (`select::mesh_edges`).
    pub edges: super::select::EdgeList,
}

impl FrameData {
    /// Some draw writes the G-buffer's material texel (`Draw::texels`): the shading reads it.
    pub fn texels(&self) -> bool {
        self.batches.iter().any(|(class, _)| class.texels)
    }

    /// Whether `view` is anti-aliased by analytic coverage (`RenderSettings::analytic_aa`).
    pub fn analytic_aa(&self, view: &ViewSetup) -> bool {
        self.settings.analytic_aa(view.contours)
    }

    /// Runs of `draws` that share a geometry pipeline (`draws` is sorted by class).
    pub fn class_runs(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.batches.chunk_by(|a, b| a.0 == b.0).map(|run| run[0].1.start..run[run.len() - 1].1.end)
    }

    /// Runs within `run` that draw the same mesh and index range: one instanced draw each
    /// (the draws' node blocks are consecutive, instance i reads block `first + i`).
    pub fn instance_runs(&self, run: std::ops::Range<usize>) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.batches.iter().map(|b| b.1.clone()).filter(move |b| b.start >= run.start && b.end <= run.end)
    }
}

impl From<vk::Extent2D> for Extent {
    fn from(e: vk::Extent2D) -> Self {
        Extent { width: e.width, height: e.height }
    }
}

/// `rect` in a grid `factor` times finer (the G-buffer's pixels under supersampling), as the
/// viewport Vulkan takes.
pub fn scaled(rect: Rect, factor: u32) -> vk::Rect2D {
    vk_rect(rect.scaled(factor))
}

/// `rect` as the viewport Vulkan takes.
pub fn vk_rect(r: Rect) -> vk::Rect2D {
    vk::Rect2D {
        offset: vk::Offset2D { x: r.offset.x, y: r.offset.y },
        extent: vk::Extent2D { width: r.extent.width, height: r.extent.height },
    }
}

/// The tessellation a sphere node gets in this frame.
/// `radius_px`: its projected radius ([`bounds_radius_px`]).
pub fn sphere_key(radius_px: f64, tessellation: Tessellation, settings: &RenderSettings) -> MeshKey {
    if let Some((slices, stacks)) = settings.bench.spheres {
        return MeshKey::Sphere { slices, stacks };
    }
    match tessellation {
        Tessellation::Fixed { slices, stacks } => MeshKey::Sphere { slices, stacks },
        Tessellation::Auto => {
            let (slices, stacks) = lod::sphere_tessellation(radius_px);
            MeshKey::Sphere { slices, stacks }
        }
    }
}

/// Spheres with a smaller projected radius (pixels) keep one sample: no fringe.
pub const MIN_FRINGE_RADIUS_PX: f64 = 0.75;

/// Builds the frame's uniforms and draws. `scene.update_world()` must have run.
///
/// Camera-relative: every position the GPU sees is relative to the eye, computed in f64
/// first, so an object 10⁶ units from the origin keeps full f32 precision near the camera.
pub fn build(scene: &Scene, settings: &RenderSettings, extent: vk::Extent2D) -> FrameData {
    build_into(scene, settings, extent, None)
}

/// [`build`], writing the node blocks into `mapped` — frame slot `.0`'s node buffer
/// (`Renderer::node_blocks`) — while they fit (`FrameData::nodes` says where they went).
pub fn build_into(
    scene: &Scene,
    settings: &RenderSettings,
    extent: vk::Extent2D,
    mapped: Option<(usize, &mut [NodeUniform])>,
) -> FrameData {
    let camera = scene.camera.sanitized();
    let views = view_setups(scene, settings, extent);
    // The G-buffer's pixels: the output's, `supersample` times along each axis.
    let supersample = settings.aa.supersample();
    let origin = camera.eye;
    let (frame, materials, lights, light_tiles, shadows) = frame_uniforms(scene, settings, &camera, &views, extent);
    let full = full_extent(settings, extent.into());
    let forward = (camera.target - camera.eye).normalize_or_zero();
    // Auto-LOD's 0.5 px silhouette bound holds at the spacing of the frame's samples: a
    // G-buffer pixel of supersampling (half an output pixel), half a pixel under MSAA 4× (its
    // samples resolve a silhouette twice as finely along each axis).
    let sample_rate = supersample as f64 * if settings.aa.msaa() { 2.0 } else { 1.0 };
    let lod_height = full.height as f64 * sample_rate;
    let mut draws = Vec::with_capacity(scene.nodes.len());
    let mut nodes = NodeSink::new(mapped, scene.nodes.len());
    let maps: Vec<DMat4> = shadows.layers.iter().map(|l| l.view_proj).collect(); // casters too
    let mut culler = super::visibility::Culler::new(scene, &views, &maps);
    // What the shadow maps' passes draw: every draw's mesh, range and matrix.
    let mut casters = (!maps.is_empty()).then(super::digest::Digest::default);
    let mut culled = 0;
    // Each draw's sort key, (class, rank of its mesh and range), as runs of equal keys.
    let mut keys = KeyRuns::default();
    let mut first_seen: std::collections::HashMap<(MeshKey, Option<(u32, u32)>), usize> = Default::default();
    let mut last = None;
    let mut rank_of = |key: (MeshKey, Option<(u32, u32)>)| match last {
        Some((k, rank)) if k == key => rank, // runs of one mesh: no lookup
        _ => {
            let next = first_seen.len();
            let rank = *first_seen.entry(key).or_insert(next);
            last = Some((key, rank));
            rank
        }
    };
    let mut next = 0;
    while next < scene.nodes.len() {
        let (node_id, node) = (next, &scene.nodes[next]);
        if let Some(ahead) = scene.nodes.get(next + PREFETCH_AHEAD) {
            prefetch_node(ahead);
        }
        let seen = culler.visit(node_id, node.parent);
        let (after, passed) = culler.next(node_id);
        (next, culled) = (after, culled + passed as usize);
        let Some(shape) = &node.shape else { continue };
        if !node.visible {
            continue;
        }
        if !seen {
            culled += 1;
            continue;
        }
        let world = node.world();
        // A sphere's projected radius decides both its tessellation and its fringe.
        let (key, local_scale, radius_px) = match *shape {
            Shape::Sphere { radius, tessellation } => {
                let px = bounds_radius_px(&world, DVec3::ZERO, radius, &camera, lod_height);
                (sphere_key(px, tessellation, settings), radius, px)
            }
            Shape::Plane { size } => (MeshKey::Plane, size, 0.0),
            Shape::Cube { size } => (MeshKey::Cube, size, 0.0),
            Shape::Mesh(i) => match scene.meshes.get(i) {
                Some(mesh) => (MeshKey::Loaded(mesh.id()), 1.0, 0.0),
                None => continue,
            },
        };
        // world × scale(s) and translate(−eye) × model, written out: the same values as the
        // matrix products (a column scaled, the translation moved), without two 4×4 products.
        let model = DMat4::from_cols(
            world.x_axis * local_scale,
            world.y_axis * local_scale,
            world.z_axis * local_scale,
            world.w_axis,
        );
        let relative = DMat4::from_cols(model.x_axis, model.y_axis, model.z_axis, model.w_axis - origin.extend(0.0));
        // (The normal matrix is the shaders' to compute from the model's: node.glsl.)
        let cofactors = cofactor(&model);
        // det(A) = a · (b × c): the cofactors' first column is b × c.
        let det = model.x_axis.truncate().dot(cofactors.x_axis);
        let mut node_u = NodeUniform::new(&relative, node.material.min(MAX_MATERIALS - 1) as u32);
        node_u.set_flag(NODE_DET_NEGATIVE, det < 0.0);
        let wood = settings.wood && scene.materials.get(node.material).is_some_and(|m| m.wood);
        let mut sphere = false;
        let mut cull = Cull::None;
        let closed = matches!(shape, Shape::Sphere { .. } | Shape::Cube { .. });
        // The eye (the origin of camera-relative space) in the shape's object space:
        // −A⁻¹t for relative = [A | t], with A⁻¹ = cofactorsᵀ / det (no 4×4 inverse).
        let eye_object = -(cofactors.transpose() * relative.w_axis.truncate()) / det;
        if !closed && det.abs() > 1e-300 && eye_object.is_finite() && !settings.bench.per_vertex {
            // A mesh's silhouettes from the eye (`passes::mesh_edges`).
            node_u.eye_object = eye_object.as_vec3().to_array();
        }
        if closed && det.abs() > 1e-300 && eye_object.is_finite() {
            // The unit sphere (its mesh is inscribed) or the unit cube [-0.5, 0.5]^3.
            let (outside, radius) = match shape {
                Shape::Sphere { .. } => (eye_object.length_squared() > 1.0, 1.0),
                _ => (eye_object.abs().max_element() > 0.5, 0.75f64.sqrt()),
            };
            cull = closed_cull(&relative, radius, outside, forward, camera.near, det);
            if !settings.bench.per_vertex {
                node_u.eye_object = eye_object.as_vec3().to_array();
                node_u.set_flag(NODE_EYE_OUTSIDE, outside);
                sphere = matches!(shape, Shape::Sphere { .. });
            }
            // A cube's outline is anti-aliased where every corner is in front of the eye
            // (its fringe rings the hull of the projected corners).
            if matches!(shape, Shape::Cube { .. }) {
                let in_front = |k: usize| {
                    let corner = DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64);
                    relative.transform_point3(corner - 0.5).dot(forward) > camera.near
                };
                node_u.set_flag(NODE_CUBE_IN_FRONT, (0..8).all(in_front));
            }
        }
        let outline = match shape {
            _ if settings.bench.per_vertex || det.abs() <= 1e-300 => Outline::None,
            // A sphere under about a pixel has no outline worth a fringe: its draws cost the
            // same as a large one's, for no visible edge.
            Shape::Sphere { .. } if sphere && radius_px >= MIN_FRINGE_RADIUS_PX => Outline::Sphere,
            Shape::Plane { .. } => Outline::Plane,
            Shape::Cube { .. } if node_u.flag(NODE_EYE_OUTSIDE) => Outline::Cube,
            _ => Outline::None,
        };
        if let Some(d) = casters.as_mut() {
            use std::hash::Hash;
            (key, node_id, sphere).hash(d);
            d.matrix(&model);
        }
        let mesh = match shape {
            Shape::Mesh(i) => scene.meshes.get(*i),
            _ => None,
        };
        let parts = mesh.map_or(&[][..], |m| &m.parts[..]);
        let (has_uvs, has_colors) = mesh.map_or((false, false), |m| (!m.uvs.is_empty(), !m.colors.is_empty()));
        // Vertex colours, or an image texture where the mesh has coordinates for it (procedural
        // wood replaces both).
        let textured = |material: usize, wood: bool| {
            let image =
                scene.materials.get(material).is_some_and(|m| m.maps.textures(m.texture).any(|t| t < MAX_TEXTURES));
            !wood && (has_colors || (has_uvs && image))
        };
        let masked = |material: usize| scene.materials.get(material).is_some_and(|m| m.alpha_cutoff.is_some());
        // Per-texel material values need the coordinates too (wood replaces every texture).
        let texels = |material: usize, wood: bool| {
            !wood && has_uvs && scene.materials.get(material).is_some_and(|m| m.maps.per_texel())
        };
        if parts.is_empty() {
            let (textured, masked) = (textured(node.material, wood), masked(node.material));
            let texels = texels(node.material, wood);
            let draw = Draw { node_id, mesh: key, wood, sphere, cull, outline, range: None, textured, masked, texels };
            keys.push((draw.class(), rank_of((key, None))), draws.len());
            draws.push(draw);
            nodes.push(node_u);
        }
        // An OBJ's material groups: one draw each, with its MTL material.
        for part in parts {
            let material = part.material.unwrap_or(node.material).min(MAX_MATERIALS - 1);
            let mut node_u = node_u;
            node_u.set_material(material as u32);
            let wood = settings.wood && scene.materials.get(material).is_some_and(|m| m.wood);
            let range = Some((part.first_index, part.index_count));
            let (textured, masked, texels) = (textured(material, wood), masked(material), texels(material, wood));
            let draw = Draw { node_id, mesh: key, wood, sphere, cull, outline, range, textured, masked, texels };
            keys.push((draw.class(), rank_of((key, range))), draws.len());
            draws.push(draw);
            nodes.push(node_u);
        }
    }
    let batches = keys.into_batches(&mut draws, &mut nodes);
    let mut shadows = shadows;
    shadows.casters = casters.map_or(0, |d| std::hash::Hasher::finish(&d));
    // Only where some view is anti-aliased analytically (`FrameData::analytic_aa`).
    let mut edges = match views.iter().any(|v| settings.analytic_aa(v.contours)) {
        true => super::select::mesh_edges::select(scene, &draws, &camera, lod_height),
        false => Default::default(),
    };
    // Object-space contour lines, in output pixels (`select::lines`).
    if settings.contour.detector.object_space() && views.iter().any(|v| v.contours) {
        super::select::lines::select(scene, &draws, &camera, settings, full.height as f64, &mut edges);
    }
    // The focal length in G-buffer pixels (a tile's pixels are the full image's).
    let focal_px = full.height as f64 * supersample as f64 / (2.0 * (camera.fov_y_deg.to_radians() / 2.0).tan());
    let particles = super::particle_data::build(scene, settings, origin, focal_px);
    // Decided for the whole image, not a tile's views: every tile renders the same way. Tone
    // mapping is the post pass's (a direct frame writes clamped scene colours).
    let direct = matches!(settings.aa, Antialiasing::Off | Antialiasing::Analytic | Antialiasing::Msaa)
        && settings.viewport_models().into_iter().all(|m| !settings.contours_on(m))
        && settings.tone_map == crate::common::color::ToneMap::Off;
    FrameData {
        frame,
        materials,
        draws,
        nodes: nodes.finish(),
        batches,
        views,
        lights,
        light_tiles,
        shadows,
        culled,
        settings: settings.clone(),
        supersample,
        particles,
        textures: scene.textures.iter().take(MAX_TEXTURES).cloned().collect(),
        direct,
        edges,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes(blocks: &[NodeUniform]) -> &[u8] {
        bytemuck::cast_slice(blocks)
    }

    /// The demo scene and a plain cube after its wooden draws: out of class order, so the
    /// build sorts them.
    fn demo() -> (Scene, RenderSettings, vk::Extent2D) {
        let mut scene = crate::scene::demo::demo().expect("demo scene");
        let plain = scene.materials.iter().position(|m| !m.wood).expect("a plain material");
        let cube = Some(Shape::Cube { size: 1.0 });
        scene.add(None, "plain, last", crate::scene::graph::Transform::default(), cube, plain);
        scene.update_world();
        (scene, RenderSettings::default(), vk::Extent2D { width: 320, height: 180 })
    }

    #[test]
    fn blocks_written_in_place_are_the_blocks_a_frame_keeps() {
        let (scene, settings, extent) = demo();
        let NodeBlocks::Owned(owned) = build(&scene, &settings, extent).nodes else { panic!("no slice: owned") };
        assert!(owned.len() > 2);
        // 16-byte aligned (streaming stores, as into a mapped buffer) and 4 bytes off (plain).
        let block = std::mem::size_of::<NodeUniform>();
        let mut memory = vec![0u128; (owned.len() + 4) * block / 16];
        for offset in [0, 4] {
            let room = &mut bytemuck::cast_slice_mut::<u128, u8>(&mut memory)[offset..][..(owned.len() + 3) * block];
            let slice: &mut [NodeUniform] = bytemuck::cast_slice_mut(room);
            assert_eq!(slice.as_ptr() as usize % 16, offset);
            let data = build_into(&scene, &settings, extent, Some((1, slice)));
            assert!(data.draws.windows(2).any(|w| w[0].node_id > w[1].node_id), "the draws were sorted");
            assert!(matches!(data.nodes, NodeBlocks::InPlace { slot: 1, count } if count == owned.len()));
            assert_eq!(bytes(&slice[..owned.len()]), bytes(&owned), "in place, sorted the same way (offset {offset})");
        }
    }

    #[test]
    fn a_slice_too_small_moves_the_blocks_to_the_frame() {
        let (scene, settings, extent) = demo();
        let NodeBlocks::Owned(owned) = build(&scene, &settings, extent).nodes else { panic!("no slice: owned") };
        let mut slice = vec![NodeUniform::default(); owned.len() - 2];
        let NodeBlocks::Owned(spilled) = build_into(&scene, &settings, extent, Some((0, &mut slice))).nodes else {
            panic!("the blocks do not fit the slice: owned")
        };
        assert_eq!(bytes(&spilled), bytes(&owned));
    }
}
