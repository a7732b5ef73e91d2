//! The contour detector of shaders-glsl/post.frag, in f64 on exact depth and normals.

use crate::common::settings::{ContourDetector, ContourParams};
use crate::common::view::Rect;
use glam::DVec3;

#[derive(Clone, Copy, Debug, Default)]
pub struct GBufferSample {
    pub covered: bool,
    /// 1 / z_view: linear in screen space across planes.
    pub inverse_z: f64,
    pub z: f64,
    pub normal: DVec3,
}

/// Whether pixel (x, y) of viewport `rect` lies on a contour, sampling neighbours `width`
/// pixels away (clamped to the viewport) along x and y.
pub fn detect(samples: &[GBufferSample], stride: usize, rect: Rect, x: usize, y: usize, p: &ContourParams) -> bool {
    let w = p.width.clamp(1, 8) as i64;
    let (lo_x, lo_y) = (rect.offset.x as i64, rect.offset.y as i64);
    let (hi_x, hi_y) = (lo_x + rect.extent.width as i64 - 1, lo_y + rect.extent.height as i64 - 1);
    let at = |dx: i64, dy: i64| {
        let sx = (x as i64 + dx).clamp(lo_x, hi_x) as usize;
        let sy = (y as i64 + dy).clamp(lo_y, hi_y) as usize;
        samples[sy * stride + sx]
    };
    edge_at(&at, w, p)
}

/// The detector on any sample grid: `at(dx, dy)` is the (clamped) sample that far from the
/// centre, `step` the neighbours' distance in grid cells.
pub fn edge_at(at: &impl Fn(i64, i64) -> GBufferSample, step: i64, p: &ContourParams) -> bool {
    let c = at(0, 0);
    if !c.covered {
        return false;
    }
    let cos_crease = p.crease_angle_deg.to_radians().cos();
    for (dx, dy) in [(step, 0), (0, step)] {
        let a = at(-dx, -dy);
        let b = at(dx, dy);
        if !a.covered || !b.covered {
            return true;
        }
        let edge = match p.detector {
            // The reference marks object-space lines' pixels (their truth is their own
            // rendering: `passes::lines`) by the depth-normal rule on exact depth and normals.
            ContourDetector::DepthNormal | ContourDetector::Geometry => {
                (a.inverse_z + b.inverse_z - 2.0 * c.inverse_z).abs() > p.depth_threshold * c.inverse_z
                    || c.normal.dot(a.normal) < cos_crease
                    || c.normal.dot(b.normal) < cos_crease
            }
            ContourDetector::AbsoluteDepth => {
                (a.z - c.z).abs() > p.absolute_threshold || (b.z - c.z).abs() > p.absolute_threshold
            }
        };
        if edge {
            return true;
        }
    }
    false
}
