//! Tiled light culling (Olsson & Assarsson, "Tiled Shading", JGT 2011), binned on the CPU
//! while the frame is built: the G-buffer is cut into square tiles of `LIGHT_TILE` pixels, and
//! each light whose influence ends — a falling-off point or spot light with a range, where
//! KHR_lights_punctual's window reaches exactly 0 — is listed in the tiles its bounding box
//! projects to in each view; every other light (directional, or without falloff or range) is on
//! the global list every pixel loops over. A pixel then pays for the lights that can reach
//! it. The lists are indices into the frame's light buffer, laid out as the shaders read them
//! (lighting.glsl's `LightList`): a (first, count) pair per tile, then the global list, the
//! list of every light (for stages without a pixel), and the tiles' lists.

use super::frame_data::scaled;
use super::uniforms::LightUniform;
use crate::common::view::ViewSetup;
use crate::scene::light::{Light, LightKind};
use crate::shader_interface::LIGHT_TILE;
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

/// The sphere outside which `light` adds nothing, where there is one.
fn bound(light: &Light) -> Option<(DVec3, f64)> {
    match light.kind {
        LightKind::Directional => None,
        LightKind::Point | LightKind::Spot => light.falloff.then_some(light.range).flatten().map(|r| (light.vector, r)),
    }
}

/// Bins `lights` (their uniforms `uniforms`, in the same order) for `views`, all seen through
/// the camera's `view`, over a G-buffer of `extent` × `supersample` pixels. `culled` false puts
/// every light on the global list (the bench's unculled variant).
pub fn bin(
    lights: &[Light],
    uniforms: Vec<LightUniform>,
    (view, views): (&DMat4, &[ViewSetup]),
    (extent, supersample): (vk::Extent2D, u32),
    culled: bool,
) -> LightTiles {
    let inverse = view.inverse();
    let projections: Vec<DMat4> = views.iter().map(|v| v.view_proj * inverse).collect();
    let size = |v: u32| (v * supersample).div_ceil(LIGHT_TILE);
    let tiles = (size(extent.width).max(1), size(extent.height).max(1));
    let count = (tiles.0 * tiles.1) as usize;
    // Each bounded light's tile boxes, one a view, in light order; the rest are global.
    let mut boxes: Vec<(u32, TileBox)> = Vec::new();
    let mut global = Vec::new();
    for (i, light) in lights.iter().enumerate() {
        let Some(sphere) = bound(light).filter(|_| culled) else {
            global.push(i as u32);
            continue;
        };
        for (v, projection) in views.iter().zip(&projections) {
            let rect = scaled(v.rect, supersample);
            boxes.extend(reach((view, projection), rect, sphere, tiles).map(|b| (i as u32, b)));
        }
    }
    // Two passes, no list a tile: count each tile's lights, then fill them in place.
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
    LightTiles { lights: uniforms, data, tiles, global: global_range, all }
}

/// Calls `f` with every (tile, light) pair of `boxes` (lights' tile boxes, in light order, over
/// `count` tiles of `per_row` a row) once: views side by side share a tile at their border.
fn each_pair(boxes: &[(u32, TileBox)], (per_row, count): (u32, usize), mut f: impl FnMut(usize, u32)) {
    let mut last = vec![u32::MAX; count];
    for &(i, (x0, x1, y0, y1)) in boxes {
        for t in (y0..y1).flat_map(|ty| (x0..x1).map(move |tx| (ty * per_row + tx) as usize)) {
            if last[t] != i {
                last[t] = i;
                f(t, i);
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
    fn bin_one(lights: &[Light], v: &(ViewSetup, DMat4), extent: Extent, culled: bool) -> LightTiles {
        let uniforms = vec![LightUniform::default(); lights.len()];
        let size = vk::Extent2D { width: extent.width, height: extent.height };
        bin(lights, uniforms, (&v.1, std::slice::from_ref(&v.0)), (size, 1), culled)
    }

    fn point(at: DVec3, range: f64) -> Light {
        Light { kind: LightKind::Point, vector: at, falloff: true, range: Some(range), ..Light::default() }
    }

    /// Every pixel a light's sphere covers lies in a tile that lists it: points on spheres
    /// everywhere around the view, projected, fall in their light's tiles.
    #[test]
    fn a_light_is_listed_in_every_tile_its_sphere_covers() {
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
        let t = bin_one(&lights, &v, extent, true);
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
                let (first, count) = (t.data[2 * tile as usize] as usize, t.data[2 * tile as usize + 1] as usize);
                assert!(t.data[first..first + count].contains(&(i as u32)), "light {i} missing from tile {tile}");
                checked += 1;
            }
        }
        assert!(checked > 10_000, "{checked} points checked");
        // The lists are short where the lights are small: culling culls.
        let listed: usize = (0..(t.tiles.0 * t.tiles.1) as usize).map(|i| t.data[2 * i + 1] as usize).sum();
        assert!(listed < lights.len() * (t.tiles.0 * t.tiles.1) as usize / 4, "{listed} entries");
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
        let t = bin_one(&lights, &v, extent, true);
        assert_eq!(&t.data[t.global.0 as usize..][..t.global.1 as usize], &[3, 4]);
        assert_eq!(t.all, (t.global.0 + 2, 5));
        let tiles = (t.tiles.0 * t.tiles.1) as usize;
        for tile in 0..tiles {
            let (first, count) = (t.data[2 * tile] as usize, t.data[2 * tile + 1] as usize);
            assert_eq!(&t.data[first..first + count], &[1], "tile {tile}");
        }
        let unculled = bin_one(&lights, &v, extent, false);
        assert_eq!(unculled.global.1, 5);
    }
}
