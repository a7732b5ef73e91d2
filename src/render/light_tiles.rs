//! Clustered light culling (Olsson, Billeter & Assarsson, "Clustered Deferred and Forward
//! Shading", HPG 2012), binned on the CPU while the frame is built: the G-buffer is cut into
//! square tiles of `LIGHT_TILE` pixels, each tile into `LIGHT_SLICES` slices of view depth
//! spaced evenly in log depth over the depths the lights reach (Persson, "Practical Clustered
//! Shading", 2013), and each light whose influence ends — a falling-off point or spot light
//! with a range, where KHR_lights_punctual's window reaches exactly 0 — is listed in the
//! clusters its bounding box projects to in each view and its sphere's depth range spans;
//! every other light (directional, or without falloff or range) is on the global list every
//! pixel loops over. A pixel takes its tile's slice at its own depth, and pays for the lights
//! that can reach that depth there. The lists are indices into the frame's light buffer, laid
//! out as the shaders read them (lighting.glsl's `LightList`): a (first, count) pair per
//! cluster (tile-major), then the global list, the list of every light (for stages without a
//! pixel), and the clusters' lists.

use super::frame_data::scaled;
use super::uniforms::LightUniform;
use crate::common::view::ViewSetup;
use crate::scene::light::{Light, LightKind};
use crate::shader_interface::{LIGHT_SLICES, LIGHT_TILE};
use ash::vk;
use glam::{DMat4, DVec3};

/// The frame's lights and their lists.
#[derive(Clone, Debug, Default)]
pub struct LightTiles {
    /// Every light of the scene, camera-relative.
    pub lights: Vec<LightUniform>,
    /// Tile headers (first, count), then the lists (`LightTiles` says where each starts).
    pub data: Vec<u32>,
    /// Tiles per row and per column of the G-buffer.
    pub tiles: (u32, u32),
    /// A view depth z's slice is ⌊log2(z) · scale + bias⌋, clamped to the slices
    /// ([`Slices::of`]); all 0 without depth slices.
    pub slices: Slices,
    /// The global list (first, count) and the list of every light (first, count) in `data`.
    pub global: (u32, u32),
    pub all: (u32, u32),
}

/// The tiles (x0..x1, y0..y1) a light bounded by the sphere (`center`, `radius`, world) reaches
/// in the view seen through `view` and drawn with `projection` into `rect` (G-buffer pixels):
/// the exact bounding box of the projected sphere (Mara & McGuire, "2D Polyhedral Bounds of a
/// Clipped, Perspective-Projected 3D Sphere", JCGT 2013: each axis from the sphere's tangent
/// lines in that axis' plane through the eye), or the whole view where the sphere reaches the
/// eye's plane; `None` where it lies wholly behind the eye or beside the view.
pub fn reach(
    (view, projection): (&DMat4, &DMat4),
    rect: vk::Rect2D,
    (center, radius): (DVec3, f64),
    tiles: (u32, u32),
) -> Option<TileBox> {
    let (rx, ry) = (rect.offset.x as f64, rect.offset.y as f64);
    let (rw, rh) = (rect.extent.width as f64, rect.extent.height as f64);
    let c = view.transform_point3(center);
    let depth = -c.z;
    let (lo, hi) = if depth + radius <= 0.0 {
        return None;
    } else if depth - radius <= 1e-6 * radius.max(1.0) {
        ((rx, ry), (rx + rw, ry + rh))
    } else {
        // The slopes x/depth of the two tangent lines in the plane of axis value `a`.
        let (d2, r2) = (depth * depth, radius * radius);
        let slopes = |a: f64| {
            let t = (a * a + d2 - r2).max(0.0).sqrt();
            ((a * depth - radius * t) / (d2 - r2), (a * depth + radius * t) / (d2 - r2))
        };
        // A perspective projection (cropped or not) maps slope s to NDC as P00 s − P02 (and y
        // alike): affine, so the box's corners are the slopes' images.
        let ndc = |(s0, s1): (f64, f64), scale: f64, shift: f64| {
            let (a, b) = (scale * s0 - shift, scale * s1 - shift);
            (a.min(b), a.max(b))
        };
        let (px, py) = (projection.col(0), projection.col(1));
        let (x0, x1) = ndc(slopes(c.x), px.x, projection.col(2).x);
        let (y0, y1) = ndc(slopes(c.y), py.y, projection.col(2).y);
        let to_px = |v: f64, offset: f64, size: f64| offset + (v * 0.5 + 0.5) * size;
        ((to_px(x0, rx, rw), to_px(y0, ry, rh)), (to_px(x1, rx, rw), to_px(y1, ry, rh)))
    };
    // Clipped to the view; a box beside it reaches no tile.
    let (x0, y0) = (lo.0.max(rx), lo.1.max(ry));
    let (x1, y1) = (hi.0.min(rx + rw), hi.1.min(ry + rh));
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    let t = LIGHT_TILE as f64;
    let tile = |v: f64, n: u32| ((v / t).floor().max(0.0) as u32).min(n);
    Some((tile(x0, tiles.0), tile(x1 - 1e-9, tiles.0 - 1) + 1, tile(y0, tiles.1), tile(y1 - 1e-9, tiles.1 - 1) + 1))
}

/// Tiles x0..x1 and y0..y1.
type TileBox = (u32, u32, u32, u32);

/// The depth slices' spacing: log2 of the view depth, scaled and shifted to slice units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Slices {
    pub scale: f64,
    pub bias: f64,
}

impl Slices {
    /// Slices spaced evenly in log depth from `near` to `far` (one slice where `near` is not
    /// below `far`).
    fn spanning(near: f64, far: f64) -> Self {
        let near = near.max(1e-6);
        if far.partial_cmp(&(near * (1.0 + 1e-9))) != Some(std::cmp::Ordering::Greater) || !far.is_finite() {
            return Slices::default();
        }
        let scale = LIGHT_SLICES as f64 / (far / near).log2();
        Slices { scale, bias: -near.log2() * scale }
    }

    /// The slice (in f64) of view depth `z`, unclamped.
    fn at(&self, z: f64) -> f64 {
        z.max(1e-30).log2() * self.scale + self.bias
    }

    /// The slices a range of view depth [z0, z1] spans, a hundredth of a slice wider each side
    /// (a pixel's depth, found in f32, may round across a slice's end).
    fn span(&self, z0: f64, z1: f64) -> (u32, u32) {
        let clamp = |s: f64| s.floor().clamp(0.0, (LIGHT_SLICES - 1) as f64) as u32;
        (clamp(self.at(z0) - 0.01), clamp(self.at(z1) + 0.01) + 1)
    }

    /// The slice of view depth `z` (lighting.glsl's `light_list` finds it the same way).
    pub fn of(&self, z: f64) -> u32 {
        self.at(z).floor().clamp(0.0, (LIGHT_SLICES - 1) as f64) as u32
    }
}

/// The sphere outside which `light` adds nothing, where there is one.
fn bound(light: &Light) -> Option<(DVec3, f64)> {
    match light.kind {
        LightKind::Directional => None,
        LightKind::Point | LightKind::Spot => light.falloff.then_some(light.range).flatten().map(|r| (light.vector, r)),
    }
}

/// How `bin` culls: `Clustered` per tile and depth slice (the default), `Tiled` per tile alone,
/// `None`: every light on the global list (the bench's baselines).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Culling {
    Clustered,
    Tiled,
    None,
}

/// Bins `lights` (their uniforms `uniforms`, in the same order) for `views`, all seen through
/// the camera's `view` whose near plane is at `near`, over a G-buffer of `extent` ×
/// `supersample` pixels, culled as `culling` says.
pub fn bin(
    lights: &[Light],
    uniforms: Vec<LightUniform>,
    (view, views, near_plane): (&DMat4, &[ViewSetup], f64),
    (extent, supersample): (vk::Extent2D, u32),
    culling: Culling,
) -> LightTiles {
    let inverse = view.inverse();
    let projections: Vec<DMat4> = views.iter().map(|v| v.view_proj * inverse).collect();
    let size = |v: u32| (v * supersample).div_ceil(LIGHT_TILE);
    let tiles = (size(extent.width).max(1), size(extent.height).max(1));
    let count = (tiles.0 * tiles.1 * LIGHT_SLICES) as usize;
    // The bounded lights' spheres with their view depths; the rest are global.
    let mut bounded = Vec::new();
    let mut global = Vec::new();
    for (i, light) in lights.iter().enumerate() {
        match bound(light).filter(|_| culling != Culling::None) {
            Some(sphere) => bounded.push((i as u32, sphere, -view.transform_point3(sphere.0).z)),
            None => global.push(i as u32),
        }
    }
    // The slices span the view depths the bounded lights reach.
    let near = bounded.iter().map(|&(_, (_, r), z)| z - r).fold(f64::INFINITY, f64::min).max(near_plane);
    let far = bounded.iter().map(|&(_, (_, r), z)| z + r).fold(0.0, f64::max);
    let slices = match culling {
        Culling::Clustered => Slices::spanning(near, far),
        _ => Slices::default(),
    };
    // Each bounded light's tile boxes, one a view, with its slices, in light order.
    let mut boxes: Vec<(u32, TileBox, (u32, u32))> = Vec::new();
    for &(i, sphere, z) in &bounded {
        let depths = slices.span(z - sphere.1, z + sphere.1);
        for (v, projection) in views.iter().zip(&projections) {
            let rect = scaled(v.rect, supersample);
            boxes.extend(reach((view, projection), rect, sphere, tiles).map(|b| (i, b, depths)));
        }
    }
    // Two passes, no list a cluster: count each cluster's lights, then fill them in place.
    let mut lengths = vec![0u32; count];
    each_pair(&boxes, (tiles.0, count), |t, _| lengths[t] += 1);
    let mut data = vec![0u32; 2 * count];
    let global_range = (data.len() as u32, global.len() as u32);
    data.extend_from_slice(&global);
    let all = (data.len() as u32, lights.len() as u32);
    data.extend(0..lights.len() as u32);
    let mut next = data.len() as u32;
    for (t, &n) in lengths.iter().enumerate() {
        (data[2 * t], data[2 * t + 1]) = (next, n);
        next += n;
    }
    data.resize(next as usize, 0);
    let mut cursor: Vec<u32> = (0..count).map(|t| data[2 * t]).collect();
    each_pair(&boxes, (tiles.0, count), |t, i| {
        data[cursor[t] as usize] = i;
        cursor[t] += 1;
    });
    LightTiles { lights: uniforms, data, tiles, slices, global: global_range, all }
}

/// Calls `f` with every (cluster, light) pair of `boxes` (lights' tile boxes and slice ranges,
/// in light order, over `count` clusters, tiles of `per_row` a row, `LIGHT_SLICES` a tile) once:
/// views side by side share a tile at their border.
fn each_pair(boxes: &[(u32, TileBox, (u32, u32))], (per_row, count): (u32, usize), mut f: impl FnMut(usize, u32)) {
    let mut last = vec![u32::MAX; count];
    for &(i, (x0, x1, y0, y1), (s0, s1)) in boxes {
        for t in (y0..y1).flat_map(|ty| (x0..x1).map(move |tx| ty * per_row + tx)) {
            for c in (s0..s1).map(|s| (t * LIGHT_SLICES + s) as usize) {
                if last[c] != i {
                    last[c] = i;
                    f(c, i);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::view::{Extent, Offset, Rect};

    /// A view from `eye` towards the origin, and the camera's view matrix.
    fn view(eye: DVec3, extent: Extent) -> (ViewSetup, DMat4) {
        let camera = crate::scene::camera::Camera { eye, target: DVec3::ZERO, ..Default::default() };
        let aspect = extent.width as f64 / extent.height as f64;
        let view_proj = camera.projection(aspect, true) * camera.view();
        let rect = Rect { offset: Offset { x: 0, y: 0 }, extent };
        let setup =
            ViewSetup { rect, view_proj, eye, model: crate::common::settings::Model::BlinnPhong, contours: false };
        (setup, camera.view())
    }

    /// `lights` binned for the one view `v` of `extent`.
    fn bin_one(lights: &[Light], v: &(ViewSetup, DMat4), extent: Extent, culling: Culling) -> LightTiles {
        let uniforms = vec![LightUniform::default(); lights.len()];
        let size = vk::Extent2D { width: extent.width, height: extent.height };
        bin(lights, uniforms, (&v.1, std::slice::from_ref(&v.0), 0.1), (size, 1), culling)
    }

    /// The list of cluster `c`.
    fn list(t: &LightTiles, c: usize) -> &[u32] {
        let (first, count) = (t.data[2 * c] as usize, t.data[2 * c + 1] as usize);
        &t.data[first..first + count]
    }

    fn point(at: DVec3, range: f64) -> Light {
        Light { kind: LightKind::Point, vector: at, falloff: true, range: Some(range), ..Light::default() }
    }

    /// Every point a light's sphere covers lies in a cluster that lists it: points on spheres
    /// everywhere around the view, projected, fall in their light's tiles, at a depth whose
    /// slice lists it; a tile's slices list fewer lights than the tile does.
    #[test]
    fn a_light_is_listed_in_every_cluster_its_sphere_covers() {
        let extent = Extent { width: 320, height: 180 };
        let v = view(DVec3::new(0.0, 2.0, 6.0), extent);
        let mut lights = Vec::new();
        for i in 0..200 {
            let f = i as f64;
            lights.push(point(
                DVec3::new((f * 0.37).sin() * 6.0, (f * 0.11).cos() * 3.0, (f * 0.23).sin() * 6.0),
                0.2 + (i % 7) as f64 * 0.3,
            ));
        }
        let t = bin_one(&lights, &v, extent, Culling::Clustered);
        let tiled = bin_one(&lights, &v, extent, Culling::Tiled);
        let mut checked = 0;
        for (i, l) in lights.iter().enumerate() {
            let r = l.range.expect("a range");
            for k in 0..400 {
                let (a, b) = (k as f64 * 0.618 * std::f64::consts::TAU, (k as f64 / 400.0) * 2.0 - 1.0);
                let s = (1.0 - b * b).sqrt();
                let p = l.vector + DVec3::new(s * a.cos(), s * a.sin(), b) * r * 0.999;
                let clip = v.0.view_proj * p.extend(1.0);
                if clip.w <= 0.0 {
                    continue;
                }
                let (x, y) = ((clip.x / clip.w * 0.5 + 0.5) * 320.0, (clip.y / clip.w * 0.5 + 0.5) * 180.0);
                if !(0.0..320.0).contains(&x) || !(0.0..180.0).contains(&y) {
                    continue;
                }
                let tile = (y as u32 / LIGHT_TILE) * t.tiles.0 + x as u32 / LIGHT_TILE;
                let cluster = (tile * LIGHT_SLICES + t.slices.of(clip.w)) as usize;
                assert!(list(&t, cluster).contains(&(i as u32)), "light {i} missing from cluster {cluster}");
                assert!(list(&tiled, (tile * LIGHT_SLICES) as usize).contains(&(i as u32)), "tiled: light {i}");
                checked += 1;
            }
        }
        assert!(checked > 10_000, "{checked} points checked");
        // The lists are short where the lights are small: culling culls, and the slices cull
        // within a tile: the mean list of a tile's non-empty slices is shorter than the tile's.
        let tiles = (t.tiles.0 * t.tiles.1) as usize;
        let listed: usize = (0..tiles).map(|i| tiled.data[2 * i * LIGHT_SLICES as usize + 1] as usize).sum();
        assert!(listed < lights.len() * tiles / 4, "{listed} entries");
        let slices = LIGHT_SLICES as usize;
        let (mut entries, mut clusters) = (0, 0);
        for c in (0..tiles * slices).filter(|&c| t.data[2 * c + 1] > 0) {
            entries += t.data[2 * c + 1] as usize;
            clusters += 1;
        }
        let (per_cluster, per_tile) = (entries as f64 / clusters as f64, listed as f64 / tiles as f64);
        assert!(per_cluster < 0.75 * per_tile, "{per_cluster:.2} a cluster against {per_tile:.2} a tile");
    }

    #[test]
    fn lights_behind_the_eye_beside_the_view_or_unbounded_are_placed_right() {
        let extent = Extent { width: 320, height: 180 };
        let v = view(DVec3::new(0.0, 0.0, 6.0), extent);
        let lights = [
            point(DVec3::new(0.0, 0.0, 20.0), 1.0),              // behind the eye
            point(DVec3::new(0.0, 0.0, 6.0), 1.0),               // around the eye: every tile
            point(DVec3::new(60.0, 0.0, 0.0), 1.0),              // beside the view
            Light { falloff: false, ..point(DVec3::ZERO, 1.0) }, // no falloff: global
            Light::default(),                                    // directional: global
        ];
        let t = bin_one(&lights, &v, extent, Culling::Clustered);
        assert_eq!(&t.data[t.global.0 as usize..][..t.global.1 as usize], &[3, 4]);
        assert_eq!(t.all, (t.global.0 + 2, 5));
        let tiles = (t.tiles.0 * t.tiles.1) as usize;
        for tile in 0..tiles {
            // The light around the eye reaches the view's nearest depths: the first slice.
            assert_eq!(list(&t, tile * LIGHT_SLICES as usize), &[1], "tile {tile}");
        }
        let unculled = bin_one(&lights, &v, extent, Culling::None);
        assert_eq!(unculled.global.1, 5);
    }
}
