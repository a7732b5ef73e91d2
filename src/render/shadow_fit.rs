//! Shadow maps fitted to the frame: each casting light's layers of the shadow map array and
//! their projections (CPU only). A directional light's map is split along the view's depth
//! into cascades (Zhang et al. 2006's practical split scheme), each the bounding
//! sphere of its slice of the view frustum, a fixed size, its centre snapped to whole texels
//! so edges do not crawl as the camera moves (Engel 2006) — or, where the scene is smaller
//! than the slice, the scene's own box, after which no further cascade is needed. A spot light
//! with a cone up to [`SPOT_MAX_DEG`] has one perspective map down its axis; a wider spot and a
//! point light have six cube faces. Depth is reversed (1 at the near plane), as the views'.

use super::shadow_casters::{box_corners, casters_box, grounds, scene_box, up_for};
use crate::common::shadows::{ShadowFilter, ShadowParams};
use crate::scene::camera::Camera;
use crate::scene::graph::Scene;
use crate::scene::light::{Light, LightKind};
use glam::{DMat4, DVec3, DVec4};

/// The practical split scheme's weight of the logarithmic split against the uniform one (Zhang
/// et al. 2006): wholly logarithmic, as any uniform share makes the nearest cascade metres
/// wide where the view reaches a kilometre (tests/shadows.rs' kilometre floor).
pub const SPLIT_LOG: f64 = 1.0;

/// A spot's widest outer cone half-angle (degrees) drawn into one perspective map.
pub const SPOT_MAX_DEG: f64 = 60.0;

/// One layer of the shadow map array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowLayer {
    /// World → the map's clip space (reversed depth).
    pub view_proj: DMat4,
    /// A texel's world size: at unit depth from the light where `perspective`, else everywhere.
    pub texel: f64,
    pub perspective: bool,
    /// w = 1: the light's position; w = 0: the direction its light travels.
    pub light: DVec4,
    /// The casters' footprint in the map's texture coordinates (min u, min v, max u, max v;
    /// min > max: no caster): a lookup farther from it than the filter reaches finds none
    /// (shadow.glsl leaves it out). [`caster_footprint`] fits it.
    pub casters: [f64; 4],
}

/// A footprint covering the whole map.
pub const WHOLE_MAP: [f64; 4] = [0.0, 0.0, 1.0, 1.0];

/// The frame's shadow maps: every layer, and per light how its layers are found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadowSetup {
    pub layers: Vec<ShadowLayer>,
    /// Per scene light: `None`, or its layers.
    pub lights: Vec<Option<LightLayers>>,
    pub params: ShadowParams,
    /// The view depth where each cascade ends (the same for every directional light): a point
    /// takes the first cascade whose end lies beyond it, the last at most.
    pub splits: [f64; crate::common::shadows::MAX_CASCADES as usize],
    /// A digest of every caster the layers' passes draw — mesh, index range, world matrix —
    /// filled in by the frame's build (`frame_data`): with a layer's own projection, all that
    /// layer's depth depends on ([`layer_content`](Self::layer_content)).
    pub casters: u64,
    /// Per scene light (as `lights`), the nodes that shadow nothing under it ([`grounds`]):
    /// its layers' passes leave them out.
    pub grounds: Vec<Vec<usize>>,
}

impl ShadowSetup {
    /// The nodes layer `layer`'s pass leaves out: its light's grounds.
    pub fn grounds_of(&self, layer: usize) -> &[usize] {
        let light = self
            .lights
            .iter()
            .position(|l| l.is_some_and(|l| (l.first as usize..(l.first + l.count) as usize).contains(&layer)));
        light.and_then(|i| self.grounds.get(i)).map_or(&[], |g| &g[..])
    }

    /// [`layer_content`](Self::layer_content) of every layer, in order.
    pub fn layer_contents(&self) -> Vec<u64> {
        (0..self.layers.len()).map(|l| self.layer_content(l)).collect()
    }

    /// A digest of what layer `layer` holds once drawn: its projection and light, the map's
    /// size and the casters. Two frames with equal digests draw the same depth into the layer
    /// (`ShadowMaps::kept`: a layer drawn once is kept while they stay equal).
    pub fn layer_content(&self, layer: usize) -> u64 {
        use std::hash::Hasher;
        let mut d = super::digest::Digest::default();
        let l = &self.layers[layer];
        d.matrix(&l.view_proj);
        d.write_u64(l.texel.to_bits());
        d.write_u8(l.perspective as u8);
        for x in l.light.to_array() {
            d.write_u64(x.to_bits());
        }
        d.write_u32(self.params.map_size);
        d.write_u64(self.casters);
        d.finish()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightLayers {
    pub first: u32,
    pub count: u32,
    /// Six cube faces (+x, −x, +y, −y, +z, −z), chosen by the major axis.
    pub cube: bool,
}

/// Fits the maps of the lights `casting` says cast (`common::shadows::casting`).
pub fn fit(scene: &Scene, camera: &Camera, aspect: f64, casting: &[bool], params: ShadowParams) -> ShadowSetup {
    let mut setup = ShadowSetup { params, ..Default::default() };
    let world = scene_box(scene, &DMat4::IDENTITY);
    for (light, &casts) in scene.lights.iter().zip(casting) {
        let layers = match (casts, world) {
            (true, Some(world)) => {
                let first = setup.layers.len() as u32;
                let (new, cube) = match light.kind {
                    LightKind::Directional => {
                        let (layers, splits) = cascades(scene, camera, aspect, light.vector, world, &params);
                        setup.splits = splits;
                        (layers, false)
                    }
                    LightKind::Spot if light.outer_cone_deg <= SPOT_MAX_DEG => {
                        (vec![spot(light, world, &params)], false)
                    }
                    LightKind::Point | LightKind::Spot => (cube_faces(light.vector, world, &params), true),
                };
                let mut new = new;
                let ground = grounds(scene, light);
                caster_footprint(scene, light, &ground, &mut new);
                setup.layers.extend(new);
                setup.grounds.push((0..ground.len()).filter(|&i| ground[i]).collect());
                Some(LightLayers { first, count: setup.layers.len() as u32 - first, cube })
            }
            _ => {
                setup.grounds.push(Vec::new());
                None
            }
        };
        setup.lights.push(layers);
    }
    setup
}

/// Each of `layers`' caster footprint (`ShadowLayer::casters`): the box around `light`'s
/// casters — every visible shape but the planes that can shadow nothing ([`grounds`]) —
/// projected into the layer, in light space for a directional light's layers (its box is then
/// exact), in world space for a perspective layer; the whole map where the box reaches behind
/// a perspective layer's light.
fn caster_footprint(scene: &Scene, light: &Light, ground: &[bool], layers: &mut [ShadowLayer]) {
    let (to, boxed) = casters_box(scene, light, ground);
    let from = to.inverse();
    for layer in layers {
        layer.casters = match boxed {
            None => [1.0, 1.0, 0.0, 0.0],
            Some(b) => {
                let corners: Vec<DVec4> =
                    box_corners(b).map(|p| layer.view_proj * from.transform_point3(p).extend(1.0)).collect();
                if corners.iter().any(|c| c.w <= 0.0 || !c.is_finite()) {
                    WHOLE_MAP
                } else {
                    let uv = corners.iter().map(|c| glam::DVec2::new(c.x / c.w, c.y / c.w) * 0.5 + 0.5);
                    let lo = uv.clone().fold(glam::DVec2::splat(f64::INFINITY), |a, p| a.min(p));
                    let hi = uv.fold(glam::DVec2::splat(f64::NEG_INFINITY), |a, p| a.max(p));
                    [lo.x, lo.y, hi.x, hi.y]
                }
            }
        };
    }
}

/// The reversed-depth orthographic projection of the light-space box [lo, hi] (the light looks
/// down −z).
fn ortho(lo: DVec3, hi: DVec3) -> DMat4 {
    let pad = (hi.z - lo.z).max(1e-3) * 0.01;
    DMat4::orthographic_rh(lo.x, hi.x, lo.y, hi.y, -(lo.z - pad), -(hi.z + pad))
}

/// A directional light's cascades (`towards`: the direction towards the light).
fn cascades(
    scene: &Scene,
    camera: &Camera,
    aspect: f64,
    towards: DVec3,
    world: (DVec3, DVec3),
    params: &ShadowParams,
) -> (Vec<ShadowLayer>, [f64; 4]) {
    let mut splits = [f64::INFINITY; 4];
    let dir = -towards.normalize_or(DVec3::Y);
    let rotation = DMat4::look_to_rh(DVec3::ZERO, dir, up_for(dir));
    let Some((lo, hi)) = scene_box(scene, &rotation) else { return (Vec::new(), splits) };
    let size = params.map_size as f64;
    let whole_scene = ShadowLayer {
        view_proj: ortho(lo, hi) * rotation,
        texel: ((hi.x - lo.x).max(hi.y - lo.y)) / size,
        perspective: false,
        light: dir.extend(0.0),
        casters: WHOLE_MAP,
    };
    // The view depth the scene spans.
    let view = camera.view();
    let far_scene = box_corners(world).map(|p| -view.transform_point3(p).z).fold(f64::NEG_INFINITY, f64::max);
    // Powers of two: the splits (and the cascades' sizes) stay put as the camera moves.
    let far_scene = 2f64.powf(far_scene.max(camera.near).log2().ceil());
    let near_scene = 2f64.powf(nearest_in_view(camera, aspect, world, far_scene).log2().floor());
    let (near, far) = (near_scene.max(camera.near), far_scene.min(camera.far));
    if far <= near {
        return (vec![whole_scene], splits);
    }
    let n = params.cascades.clamp(1, crate::common::shadows::MAX_CASCADES) as usize;
    let split = |i: usize| {
        let t = i as f64 / n as f64;
        SPLIT_LOG * near * (far / near).powf(t) + (1.0 - SPLIT_LOG) * (near + (far - near) * t)
    };
    let tan_y = (camera.fov_y_deg.to_radians() / 2.0).tan();
    let forward = (camera.target - camera.eye).normalize_or(DVec3::NEG_Z);
    let mut layers = Vec::new();
    for (i, end) in splits.iter_mut().enumerate().take(n) {
        let (z0, z1) = (split(i), split(i + 1));
        *end = z1;
        // The slice's bounding sphere: centre on the view axis, the same for every camera
        // rotation (its radius depends on the slice alone).
        let half = |z: f64| z * tan_y * (1.0 + aspect * aspect).sqrt();
        let (a, b) = (half(z0), half(z1));
        let c = ((z1 * z1 + b * b - z0 * z0 - a * a) / (2.0 * (z1 - z0))).clamp(z0, z1);
        let radius = ((z1 - c).powi(2) + b * b).sqrt().max(((c - z0).powi(2) + a * a).sqrt());
        if i == n - 1 || 2.0 * radius >= (hi.x - lo.x).max(hi.y - lo.y) {
            layers.push(whole_scene);
            break;
        }
        let texel = 2.0 * radius / size;
        let centre = rotation.transform_point3(camera.eye + forward * c);
        let snap = |v: f64| (v / texel).round() * texel;
        let (cx, cy) = (snap(centre.x), snap(centre.y));
        let box_lo = DVec3::new(cx - radius, cy - radius, lo.z);
        let box_hi = DVec3::new(cx + radius, cy + radius, hi.z);
        let view_proj = ortho(box_lo, box_hi) * rotation;
        layers.push(ShadowLayer { view_proj, texel, perspective: false, light: dir.extend(0.0), casters: WHOLE_MAP });
    }
    (layers, splits)
}

/// About the nearest view depth (at most `far`) where the view's frustum reaches the scene's box
/// `world`: no cascade is spent on the empty space before it. Slices of the frustum at depths
/// spaced evenly in log depth, each tested by its corners' box; the last slice short of the box.
fn nearest_in_view(camera: &Camera, aspect: f64, world: (DVec3, DVec3), far: f64) -> f64 {
    const SLICES: u32 = 64;
    let to_world = camera.view().inverse();
    let tan_y = (camera.fov_y_deg.to_radians() / 2.0).tan();
    let reaches = |z: f64| {
        let (h, w) = (z * tan_y, z * tan_y * aspect);
        let corners =
            [(-w, -h), (w, -h), (-w, h), (w, h)].map(|(x, y)| to_world.transform_point3(DVec3::new(x, y, -z)));
        let lo = corners.iter().fold(DVec3::splat(f64::INFINITY), |a, c| a.min(*c));
        let hi = corners.iter().fold(DVec3::splat(f64::NEG_INFINITY), |a, c| a.max(*c));
        lo.cmple(world.1).all() && hi.cmpge(world.0).all()
    };
    let near = camera.near.max(1e-6);
    let depth = |k: u32| near * (far.max(near) / near).powf(k as f64 / SLICES as f64);
    (1..=SLICES).find(|&k| reaches(depth(k))).map_or(near, |k| depth(k - 1))
}

/// The reversed-depth perspective from `at` looking along `dir` with the vertical field
/// `fov` (radians), reaching to the scene's farthest corner.
fn perspective(at: DVec3, dir: DVec3, up: DVec3, fov: f64, world: (DVec3, DVec3), size: f64) -> ShadowLayer {
    let far = box_corners(world).map(|p| p.distance(at)).fold(0.0, f64::max).max(1e-2) * 1.01;
    let near = far * 1e-4;
    let view = DMat4::look_to_rh(at, dir, up);
    ShadowLayer {
        view_proj: DMat4::perspective_rh(fov, 1.0, far, near) * view,
        texel: 2.0 * (fov / 2.0).tan() / size,
        perspective: true,
        light: at.extend(1.0),
        casters: WHOLE_MAP,
    }
}

/// Margin in texels around a map's field of view for the filter's taps at its rim.
fn margin_fov(half: f64, params: &ShadowParams) -> f64 {
    let reach = params.filter.reach_texels() + 1.0;
    2.0 * (half.tan() * (1.0 + 2.0 * reach / params.map_size as f64)).atan()
}

fn spot(light: &Light, world: (DVec3, DVec3), params: &ShadowParams) -> ShadowLayer {
    let axis = light.direction.normalize_or(DVec3::NEG_Y);
    let fov = margin_fov(light.outer_cone_deg.to_radians(), params);
    perspective(light.vector, axis, up_for(axis), fov, world, params.map_size as f64)
}

/// The six faces' directions and up vectors, in the order shadow.glsl picks them.
pub const CUBE_FACES: [(DVec3, DVec3); 6] = [
    (DVec3::X, DVec3::NEG_Y),
    (DVec3::NEG_X, DVec3::NEG_Y),
    (DVec3::Y, DVec3::Z),
    (DVec3::NEG_Y, DVec3::NEG_Z),
    (DVec3::Z, DVec3::NEG_Y),
    (DVec3::NEG_Z, DVec3::NEG_Y),
];

fn cube_faces(at: DVec3, world: (DVec3, DVec3), params: &ShadowParams) -> Vec<ShadowLayer> {
    let fov = margin_fov(std::f64::consts::FRAC_PI_4, params);
    CUBE_FACES.iter().map(|&(dir, up)| perspective(at, dir, up, fov, world, params.map_size as f64)).collect()
}

/// The normal offset's length for a receiver under `layer` at light-space depth `depth`
/// (perspective layers), its normal at angle θ to the light: the filter's reach plus one texel,
/// times sin θ — the lookup lifted clear of its own surface's texels, by nothing where the
/// surface faces the light. f64 twin of shadow.glsl's `shadow_offset`.
pub fn normal_offset(layer: &ShadowLayer, depth: f64, cos_theta: f64, filter: ShadowFilter) -> f64 {
    let texel = layer.texel * if layer.perspective { depth } else { 1.0 };
    (filter.reach_texels() + 1.0) * texel * (1.0 - cos_theta * cos_theta).max(0.0).sqrt()
}

/// Where `p` (world) falls in `layer`: texture coordinates and depth.
pub fn project(layer: &ShadowLayer, p: DVec3) -> DVec3 {
    let c = layer.view_proj * DVec4::new(p.x, p.y, p.z, 1.0);
    let ndc = c.truncate() / c.w;
    DVec3::new(ndc.x * 0.5 + 0.5, ndc.y * 0.5 + 0.5, ndc.z)
}

#[cfg(test)]
mod tests {
    use super::super::shadow_casters::for_each_shape_point;
    use super::*;
    use crate::common::settings::RenderSettings;
    use crate::scene::graph::Shape;

    fn demo() -> Scene {
        let mut scene = crate::scene::demo::demo().expect("demo");
        scene.update_world();
        scene
    }

    #[test]
    fn the_demo_key_light_has_cascades_ending_with_the_whole_scene() {
        let scene = demo();
        let casting = crate::common::shadows::casting(&scene.lights, &RenderSettings::default());
        assert!(casting[0], "the demo's key light casts");
        let setup = fit(&scene, &scene.camera, 16.0 / 9.0, &casting, ShadowParams::default());
        let l = setup.lights[0].expect("layers");
        assert!((1..=4).contains(&l.count) && !l.cube);
        // Every shape's centre is inside the last cascade's map.
        let last = &setup.layers[(l.first + l.count - 1) as usize];
        for p in scene.nodes.iter().filter(|n| n.shape.is_some()).map(|n| n.world().w_axis.truncate()) {
            let q = project(last, p);
            assert!((-1e-9..=1.0 + 1e-9).contains(&q.x) && (-1e-9..=1.0 + 1e-9).contains(&q.y), "{q}");
            assert!((0.0..=1.0).contains(&q.z), "depth {q}");
        }
    }

    /// The demo's floor shadows nothing (every model stands on it): it is left out of the
    /// casters, whose footprint in each layer then covers every other shape's points and not
    /// the whole floor. A plane with a shape below it casts.
    #[test]
    fn a_floor_under_everything_is_no_caster_and_the_footprint_covers_the_rest() {
        let scene = demo();
        let floor = scene.nodes.iter().position(|n| n.name == "floor").expect("the floor");
        let key = &scene.lights[0];
        assert!(grounds(&scene, key)[floor], "the floor shadows nothing");
        let casting = crate::common::shadows::casting(&scene.lights, &RenderSettings::default());
        let setup = fit(&scene, &scene.camera, 16.0 / 9.0, &casting, ShadowParams::default());
        for layer in &setup.layers {
            let [u0, v0, u1, v1] = layer.casters;
            let within = (u1.min(1.0) - u0.max(0.0)).max(0.0) * (v1.min(1.0) - v0.max(0.0)).max(0.0);
            assert!(within < 0.5, "the footprint leaves most of the map out: {:?}", layer.casters);
            for (i, node) in scene.nodes.iter().enumerate().filter(|&(i, n)| n.shape.is_some() && i != floor) {
                let Some(shape) = &node.shape else { continue };
                for_each_shape_point(shape, &node.world(), &scene, |p, _| {
                    let q = project(layer, p);
                    let inside = (u0 - 1e-9..=u1 + 1e-9).contains(&q.x) && (v0 - 1e-9..=v1 + 1e-9).contains(&q.y);
                    assert!(inside, "node {i}'s point {p} at {q} outside {:?}", layer.casters);
                });
            }
        }
        let mut below = scene.clone();
        let sphere = Some(Shape::Sphere { radius: 0.2, tessellation: crate::scene::graph::Tessellation::Auto });
        let under = crate::scene::graph::Transform { translation: DVec3::new(0.0, -1.0, 0.0), ..Default::default() };
        below.add(None, "under the floor", under, sphere, 0);
        below.update_world();
        assert!(!grounds(&below, key)[floor], "a shape below the floor: it casts onto it");
    }

    #[test]
    fn cascades_move_by_whole_texels_and_keep_their_size() {
        let scene = demo();
        let params = ShadowParams { cascades: 4, ..Default::default() };
        let mut camera = scene.camera;
        camera.target = DVec3::new(0.0, 0.2, 30.0);
        camera.far = 1000.0;
        let mut floor = scene.clone();
        floor.nodes[0].shape = Some(Shape::Plane { size: 2000.0 });
        floor.update_world();
        let light = floor.lights[0].vector;
        let (a, _) = cascades(&floor, &camera, 1.5, light, scene_box(&floor, &DMat4::IDENTITY).unwrap(), &params);
        assert_eq!(a.len(), 4, "a kilometre floor takes every cascade");
        camera.eye += DVec3::new(0.0123, 0.0, 0.0071);
        camera.target += DVec3::new(0.0123, 0.0, 0.0071);
        let (b, _) = cascades(&floor, &camera, 1.5, light, scene_box(&floor, &DMat4::IDENTITY).unwrap(), &params);
        for (x, y) in a.iter().zip(&b).take(3) {
            assert!((x.texel - y.texel).abs() < 1e-12, "the same size");
            // A world point's texel coordinates move by whole texels.
            let p = DVec3::new(0.3, 0.0, 2.0);
            let (qa, qb) = (project(x, p), project(y, p));
            let moved = (qa - qb).truncate() * params.map_size as f64;
            assert!((moved - moved.round()).length() < 1e-6, "moved {moved} texels");
        }
    }

    #[test]
    fn the_normal_offset_lifts_only_what_the_light_grazes() {
        let ortho = ShadowLayer {
            view_proj: DMat4::IDENTITY,
            texel: 0.01,
            perspective: false,
            light: DVec4::ZERO,
            casters: WHOLE_MAP,
        };
        assert_eq!(normal_offset(&ortho, 5.0, 1.0, ShadowFilter::Pcf), 0.0, "facing the light: not moved");
        let grazing = normal_offset(&ortho, 5.0, 0.0, ShadowFilter::Pcf);
        assert!((grazing - (ShadowFilter::Pcf.reach_texels() + 1.0) * 0.01).abs() < 1e-15);
        let perspective = ShadowLayer { perspective: true, ..ortho };
        assert!(
            (normal_offset(&perspective, 5.0, 0.0, ShadowFilter::Hard) - 2.0 * 0.05).abs() < 1e-12,
            "texel at depth"
        );
    }

    #[test]
    fn cube_faces_cover_every_direction() {
        let world = (DVec3::splat(-5.0), DVec3::splat(5.0));
        let params = ShadowParams::default();
        let faces = cube_faces(DVec3::new(0.5, 1.0, -0.25), world, &params);
        for k in 0..200 {
            let t = k as f64 * 0.7;
            let d = DVec3::new(t.sin() * (t * 0.3).cos(), (t * 1.3).cos(), t.cos() * (t * 0.3).sin() + 0.1);
            let p = DVec3::new(0.5, 1.0, -0.25) + d.normalize() * 2.0;
            let a = d.abs();
            let axis = if a.x >= a.y && a.x >= a.z {
                0
            } else if a.y >= a.z {
                1
            } else {
                2
            };
            let face = 2 * axis + (d[axis] < 0.0) as usize;
            let q = project(&faces[face], p);
            assert!((0.0..=1.0).contains(&q.x) && (0.0..=1.0).contains(&q.y) && (0.0..=1.0).contains(&q.z), "{q}");
        }
    }
}
