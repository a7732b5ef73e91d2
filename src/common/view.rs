//! The views of a frame: the pixel rectangle and exact (f64) matrices of each viewport, which
//! the renderer draws and the reference ray-casts, so both see the same camera.

use super::settings::{Model, RenderSettings};
use crate::scene::graph::Scene;
use glam::{DMat4, DVec3};

/// A size in pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extent {
    pub width: u32,
    pub height: u32,
}

/// A pixel position.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Offset {
    pub x: i32,
    pub y: i32,
}

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rect {
    pub offset: Offset,
    pub extent: Extent,
}

impl Rect {
    /// The rectangle in a grid `factor` times finer.
    pub fn scaled(self, factor: u32) -> Rect {
        let f = factor as i32;
        Rect {
            offset: Offset { x: self.offset.x * f, y: self.offset.y * f },
            extent: Extent { width: self.extent.width * factor, height: self.extent.height * factor },
        }
    }

    /// Whether pixel (`x`, `y`) lies inside.
    pub fn contains(&self, x: i64, y: i64) -> bool {
        let (x0, y0) = (self.offset.x as i64, self.offset.y as i64);
        x >= x0 && y >= y0 && x < x0 + self.extent.width as i64 && y < y0 + self.extent.height as i64
    }
}

/// One viewport: its pixel rectangle and exact (f64) matrices, shared with the reference.
#[derive(Clone, Copy, Debug)]
pub struct ViewSetup {
    pub rect: Rect,
    pub view_proj: DMat4,
    pub eye: DVec3,
    pub model: Model,
    pub contours: bool,
}

/// The full image a frame belongs to: the target itself, or the image a tile is part of.
pub fn full_extent(settings: &RenderSettings, extent: Extent) -> Extent {
    settings.tile.map_or(extent, |t| Extent { width: t.width, height: t.height })
}

/// Splits the image into one viewport per model, left to right. For a tile, each viewport is
/// cut to the tile (in the tile's pixels) and its projection cropped to match, so the tile
/// shows exactly those pixels of the full image; a viewport outside the tile is left out.
pub fn view_setups(scene: &Scene, settings: &RenderSettings, extent: impl Into<Extent>) -> Vec<ViewSetup> {
    let extent = extent.into();
    let camera = scene.camera.sanitized();
    let full = full_extent(settings, extent);
    let (ox, oy) = settings.tile.map_or((0, 0), |t| (t.x as i64, t.y as i64));
    let models = settings.viewport_models();
    let count = models.len() as u32;
    // The views share what the panel leaves of the width (at least a pixel each).
    let inset = settings.panel_width.min(full.width.saturating_sub(count));
    let mut x = inset;
    let mut views = Vec::new();
    // The scene's reach across the whole image (narrower views open their field to it).
    let reach = (inset > 0 || count > 1).then(|| content_reach(scene, &camera, full));
    for (i, &model) in models.iter().enumerate() {
        let width = if i as u32 == count - 1 { full.width - x } else { (full.width - inset) / count };
        let (vx, vw, vh) = (x as i64, width as i64, full.height as i64);
        x += width;
        // The view's pixels that fall in the target, in the target's coordinates.
        let (x0, x1) = ((vx - ox).max(0), (vx + vw - ox).min(extent.width as i64));
        let (y0, y1) = ((-oy).max(0), (vh - oy).min(extent.height as i64));
        if x0 >= x1 || y0 >= y1 {
            continue;
        }
        let rect = Rect {
            offset: Offset { x: x0 as i32, y: y0 as i32 },
            extent: Extent { width: (x1 - x0) as u32, height: (y1 - y0) as u32 },
        };
        let aspect = width.max(1) as f64 / full.height.max(1) as f64;
        let fov_y_deg = framed_fov_deg(camera.fov_y_deg, reach, full.width, width);
        let framed = crate::scene::camera::Camera { fov_y_deg, ..camera };
        let projection = framed.projection(aspect, settings.reversed_z);
        // Crop: NDC of the whole view → NDC of its part in this target (identity untiled).
        let crop = |start: i64, size: i64, part_start: i64, part_size: i64| {
            let scale = size as f64 / part_size as f64;
            (scale, (2 * (start - part_start) + size - part_size) as f64 / part_size as f64)
        };
        let (ax, bx) = crop(vx - ox, vw, x0, x1 - x0);
        let (ay, by) = crop(-oy, vh, y0, y1 - y0);
        let cropped = DMat4::from_cols(
            glam::DVec4::new(ax, 0.0, 0.0, 0.0),
            glam::DVec4::new(0.0, ay, 0.0, 0.0),
            glam::DVec4::Z,
            glam::DVec4::new(bx, by, 0.0, 1.0),
        );
        let view_proj = cropped * projection * camera.view();
        views.push(ViewSetup { rect, view_proj, eye: camera.eye, model, contours: settings.contours_on(model) });
    }
    views
}

/// How much of a view's half-width the scene's reach may fill before its field opens.
const FIT: f64 = 0.95;

/// The vertical field (degrees) of a view `width` pixels wide in an image `full_width` wide,
/// its camera's being `fov_y_deg`: each view is framed for its own aspect, its field opened
/// by at most the image's width over the view's (the whole image's horizontal field), just
/// enough that the scene's `reach` across the whole image ([`content_reach`]; `None`: the
/// view is the whole width) fits across the view — neither side by side nor the panel beside
/// the views crops the scene, and a tall model keeps its size.
pub fn framed_fov_deg(fov_y_deg: f64, reach: Option<f64>, full_width: u32, width: u32) -> f64 {
    let ratio = full_width.max(1) as f64 / width.max(1) as f64;
    let opened = reach.map_or(1.0, |r| (r * ratio / FIT).clamp(1.0, ratio));
    let widened = 2.0 * ((fov_y_deg.to_radians() / 2.0).tan() * opened).atan();
    widened.to_degrees().min(170.0)
}

/// How far across the whole image (`full`, seen by `camera`) the scene's shapes reach: the
/// largest |x| in normalized device coordinates of their bounds — a mesh's box corners, other
/// shapes' bounding spheres — hidden or not (planes left out: a floor runs past any view).
/// Infinite where a shape reaches behind the eye.
pub fn content_reach(scene: &Scene, camera: &crate::scene::camera::Camera, full: Extent) -> f64 {
    use crate::scene::graph::Shape;
    let aspect = full.width.max(1) as f64 / full.height.max(1) as f64;
    let projection = camera.projection(aspect, false);
    let view = camera.view();
    // |x| in NDC of a view-space point padded by `radius`; infinite behind the eye.
    let reach_of = |c: DVec3, radius: f64| {
        let depth = -c.z;
        match depth <= radius {
            true => f64::INFINITY,
            false => projection.x_axis.x * (c.x.abs() + radius) / depth,
        }
    };
    let mut reach = 0.0f64;
    // Hidden nodes count too: hiding one must not zoom the view.
    for node in &scene.nodes {
        let Some(shape) = node.shape.as_ref().filter(|s| !matches!(s, Shape::Plane { .. })) else { continue };
        // A mesh's box: a flat or long mesh (a ground slab) reaches far less than its sphere.
        let boxed = match shape {
            Shape::Mesh(i) => scene.meshes.get(*i).and_then(|m| m.bounds()),
            _ => None,
        };
        let shape_reach = match boxed {
            Some((lo, hi)) => (0..8)
                .map(|k| {
                    let corner = DVec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x } as f64,
                        if k & 2 == 0 { lo.y } else { hi.y } as f64,
                        if k & 4 == 0 { lo.z } else { hi.z } as f64,
                    );
                    reach_of(view.transform_point3(node.world().transform_point3(corner)), 0.0)
                })
                .fold(0.0, f64::max),
            None => match crate::scene::bounds::shape_sphere(shape, &node.world(), scene) {
                Some((centre, radius)) => reach_of(view.transform_point3(centre), radius),
                None => continue,
            },
        };
        reach = reach.max(shape_reach);
        if reach.is_infinite() {
            return reach;
        }
    }
    reach
}
