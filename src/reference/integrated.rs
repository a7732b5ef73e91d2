//! The pixel-integrated truth: what a pixel shows is the box-filtered mean of the image over
//! its square, not the value at its centre. Each pixel is sampled on a stratified N×N grid,
//! every sample shaded exactly (as [`raycast`](super::raycast)), the samples averaged in linear
//! light and the mean sRGB-encoded. Contour lines are drawn by coverage like colour: the
//! detector runs on every sub-sample with its neighbours the line width away (in pixels), so
//! a line is the stated width wide and a pixel it half covers is half line colour.

use super::contour::{edge_at, GBufferSample};
use super::raycast::{Caster, RaySample};
use crate::common::color::to_srgb8;
use crate::common::settings::RenderSettings;
use crate::common::view::Extent;
use crate::image::RgbaImage;
use crate::scene::graph::Scene;
use glam::DVec3;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Sub-samples per pixel axis of the truth the tests and the bench measure against: the
/// smallest N whose mean changes by at most 0.1/255 at 2N on the analytic scenes (the
/// convergence test in tests/integrated.rs checks it).
pub const SAMPLES_PER_AXIS: u32 = 8;

pub struct IntegratedImage {
    /// The sRGB-encoded box-filtered mean.
    pub image: RgbaImage,
    /// The mean in linear light (contours included).
    pub linear: Vec<DVec3>,
    /// Pixels whose 3×3 block is not one surface: some sub-sample in it hit another node or
    /// the background (silhouettes and occlusion edges).
    pub edge: Vec<bool>,
    pub samples_per_axis: u32,
}

/// What a pixel's sub-samples hit: all one node, all background, or a mix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Surface {
    Node(usize),
    Background,
    Mixed,
}

impl Surface {
    fn of(node: Option<usize>) -> Surface {
        node.map_or(Surface::Background, Surface::Node)
    }

    fn and(self, other: Surface) -> Surface {
        if self == other {
            self
        } else {
            Surface::Mixed
        }
    }
}

/// Pixel rows per unit of work (a strip is sampled with a halo of the line width above and
/// below, so the contour detector has its neighbours).
const STRIP_ROWS: usize = 8;

/// Renders the integrated truth of `scene` at `extent` with `n`×`n` samples per pixel, on
/// every core. `update_world` must have run.
pub fn render(scene: &Scene, settings: &RenderSettings, extent: impl Into<Extent>, n: u32) -> IntegratedImage {
    let extent = extent.into();
    let n = n.max(1) as usize;
    let mut caster = Caster::new(scene, settings, extent);
    // n² rays a pixel each integrate an environment's light on a shifted grid: a coarser one
    // each (their average is as fine as one ray's default grid, or finer).
    caster.environment_samples = (super::environment::SAMPLES / n).max(2);
    let (w, h) = (extent.width as usize, extent.height as usize);
    let strips = h.div_ceil(STRIP_ROWS);
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, Strip)>> = Mutex::new(Vec::with_capacity(strips));
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(strips.max(1));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= strips {
                    break;
                }
                let rows = k * STRIP_ROWS..((k + 1) * STRIP_ROWS).min(h);
                let (linear, surfaces) = strip(&caster, settings, w, h, n, rows);
                done.lock().unwrap_or_else(|e| e.into_inner()).push((k, (linear, surfaces)));
            });
        }
    });
    let mut linear = vec![DVec3::ZERO; w * h];
    let mut surface = vec![Surface::Background; w * h];
    for (k, (l, s)) in done.into_inner().unwrap_or_else(|e| e.into_inner()) {
        let at = k * STRIP_ROWS * w;
        linear[at..at + l.len()].copy_from_slice(&l);
        surface[at..at + s.len()].copy_from_slice(&s);
    }
    let mut image = RgbaImage::new(extent.width, extent.height);
    for (i, c) in linear.iter().enumerate() {
        image.set((i % w) as u32, (i / w) as u32, to_srgb8(*c));
    }
    IntegratedImage { image, linear, edge: edge_mask(&surface, w, h), samples_per_axis: n as u32 }
}

/// A strip's pixels: mean linear colour and surface.
type Strip = (Vec<DVec3>, Vec<Surface>);

/// The mean linear colour and the surface of each pixel in `rows`.
fn strip(
    caster: &Caster<'_>,
    settings: &RenderSettings,
    w: usize,
    h: usize,
    n: usize,
    rows: std::ops::Range<usize>,
) -> Strip {
    let contours = caster.views.iter().any(|v| v.contours);
    let line = settings.contour.width.clamp(1, 8) as usize;
    let halo = if contours { line } else { 0 };
    // Sub-sample rows [lo, hi) cover the strip and its halo, clipped to the image.
    let (lo, hi) = (rows.start.saturating_sub(halo) * n, (rows.end + halo).min(h) * n);
    let sw = w * n;
    let mut grid = vec![RaySample::default(); sw * (hi - lo)];
    for sy in lo..hi {
        for sx in 0..sw {
            let view = caster.view_of(sx / n);
            let (x, y) = ((sx as f64 + 0.5) / n as f64, (sy as f64 + 0.5) / n as f64);
            grid[(sy - lo) * sw + sx] = caster.sample(view, x, y);
        }
    }
    let line_color = DVec3::from(settings.contour.color);
    let inv = 1.0 / (n * n) as f64;
    let mut linear = Vec::with_capacity(rows.len() * w);
    let mut surfaces = Vec::with_capacity(rows.len() * w);
    for py in rows {
        for px in 0..w {
            let view = &caster.views[caster.view_of(px)];
            let r = view.rect;
            // The view's sub-sample rectangle, for the detector's clamp (as the GPU's).
            let (x0, x1) = (r.offset.x as i64 * n as i64, (r.offset.x as i64 + r.extent.width as i64) * n as i64 - 1);
            let (y0, y1) = (
                (r.offset.y as i64 * n as i64).max(lo as i64),
                ((r.offset.y as i64 + r.extent.height as i64) * n as i64 - 1).min(hi as i64 - 1),
            );
            let mut sum = DVec3::ZERO;
            let mut surface = None;
            for sy in py * n..(py + 1) * n {
                for sx in px * n..(px + 1) * n {
                    let s = &grid[(sy - lo) * sw + sx];
                    let here = Surface::of(s.node);
                    surface = Some(surface.map_or(here, |prev: Surface| prev.and(here)));
                    let at = |dx: i64, dy: i64| -> GBufferSample {
                        let x = (sx as i64 + dx).clamp(x0, x1) as usize;
                        let y = (sy as i64 + dy).clamp(y0, y1) as usize;
                        grid[(y - lo) * sw + x].gbuffer
                    };
                    let on_line = view.contours && edge_at(&at, (line * n) as i64, &settings.contour);
                    sum += if on_line { line_color } else { s.linear };
                }
            }
            linear.push(sum * inv);
            surfaces.push(surface.unwrap_or(Surface::Background));
        }
    }
    (linear, surfaces)
}

/// Pixels whose 3×3 block (clipped to the image) is not all one surface.
fn edge_mask(surface: &[Surface], w: usize, h: usize) -> Vec<bool> {
    let mut edge = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let centre = surface[y * w + x];
            let mut one = centre != Surface::Mixed;
            for ny in y.saturating_sub(1)..(y + 2).min(h) {
                for nx in x.saturating_sub(1)..(x + 2).min(w) {
                    one &= surface[ny * w + nx] == centre;
                }
            }
            edge[y * w + x] = !one;
        }
    }
    edge
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_per_pixel_is_the_centre_sampled_truth() {
        let mut scene = crate::scene::demo::analytic();
        scene.update_world();
        let settings = RenderSettings { contours: Some(false), ..RenderSettings::default() };
        let extent = Extent { width: 48, height: 27 };
        let centre = super::super::raycast::render(&scene, &settings, extent);
        let integrated = render(&scene, &settings, extent, 1);
        assert_eq!(centre.image.data, integrated.image.data);
        // Sampling more finely moves edge pixels and keeps the inside of surfaces.
        let fine = render(&scene, &settings, extent, 4);
        let moved = (0..48 * 27).filter(|&i| fine.image.data[i * 4..i * 4 + 3] != centre.image.data[i * 4..i * 4 + 3]);
        assert!(moved.clone().count() > 0);
        assert!(fine.edge.iter().any(|&e| e) && fine.edge.iter().any(|&e| !e));
    }

    #[test]
    fn edge_mask_marks_the_block_around_a_boundary() {
        let (w, h) = (5, 3);
        let mut s = vec![Surface::Background; w * h];
        for y in 0..h {
            s[y * w + 4] = Surface::Node(0);
        }
        let e = edge_mask(&s, w, h);
        assert!(!e[0] && !e[1] && !e[2] && e[3] && e[4]);
    }
}
