//! The GPU against the truth: renders a scene headless and with the f64 reference, and
//! measures colour error inside silhouettes (against the centre-sampled truth), contour F1,
//! and the error of every pixel, background and silhouettes included, against the
//! pixel-integrated truth (mean, percentiles, edge pixels, FLIP). Shared by the tests and
//! `illum bench`; it lives outside `reference/`, which stays free of the GPU renderer.

use crate::common::settings::RenderSettings;
use crate::gpu::GpuResult;
use crate::image::{contour_f1, error_stats, ErrorStats, RgbaImage};
use crate::reference::integrated::{self, IntegratedImage};
use crate::reference::raycast::{self, ReferenceImage};
use crate::render::headless::Headless;
use crate::scene::graph::Scene;
use ash::vk;

pub mod shadows;

/// Every pixel of the image against the pixel-integrated truth.
#[derive(Clone, Copy, Debug, Default)]
pub struct ImageError {
    /// All pixels, background included (per channel, in 1/255).
    pub all: ErrorStats,
    /// The pixels whose 3×3 block is not one surface (silhouettes, occlusion edges).
    pub edge: ErrorStats,
    /// Mean NVIDIA FLIP error (0 identical .. 1), at the default 67 pixels per degree.
    pub flip_mean: f64,
    /// Sub-samples per pixel axis of the truth.
    pub samples_per_axis: u32,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct Accuracy {
    /// Inside silhouettes ([`interior_mask`]) against the centre-sampled truth.
    pub colour: ErrorStats,
    /// Every pixel against the integrated truth, when it was rendered.
    pub image: Option<ImageError>,
    pub contour_f1: f64,
    pub contour_precision: f64,
    pub contour_recall: f64,
    pub reference_contour_px: usize,
    pub gpu_contour_px: usize,
    /// Pixels shown as NaN/Inf (magenta) by the post pass.
    pub non_finite_px: usize,
}

/// Pixels inside a silhouette: the reference hit the same node in the whole 3×3 block, and
/// neither image draws a contour within 1 px (contours are compared as sets instead).
pub fn interior_mask(reference: &ReferenceImage, gpu_contour: &[bool], width: u32, height: u32) -> Vec<bool> {
    let (w, h) = (width as i32, height as i32);
    let mut mask = vec![false; (width * height) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let Some(node) = reference.node[i] else { continue };
            let mut ok = true;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        ok = false;
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    ok &= reference.node[j] == Some(node) && !reference.contour[j] && !gpu_contour[j];
                }
            }
            mask[i] = ok;
        }
    }
    mask
}

/// GPU contour pixels: at least half covered by the line — the frame with contours moved
/// at least half of the way from the frame without them to the line colour (all the way
/// without anti-aliasing). A pixel already line-coloured without contours is not one.
pub fn contour_pixels(on: &RgbaImage, off: &RgbaImage, line: [u8; 3]) -> Vec<bool> {
    line_pixels(on, off, line, 0.5)
}

/// Pixels at least `fraction` covered by the line, as [`contour_pixels`] measures half. A
/// quarter keeps an anti-aliased line of one pixel connected (of the two pixels it straddles,
/// one is at least half covered), where a half breaks it wherever it runs along a pixel edge.
pub fn line_pixels(on: &RgbaImage, off: &RgbaImage, line: [u8; 3], fraction: f64) -> Vec<bool> {
    on.data.chunks_exact(4).zip(off.data.chunks_exact(4)).map(|(a, b)| covered(a, b, line) >= fraction).collect()
}

/// The lines' coverage summed over the image, in pixels: each pixel's share of the way from
/// the frame without lines to the line colour.
pub fn line_coverage(on: &RgbaImage, off: &RgbaImage, line: [u8; 3]) -> f64 {
    on.data.chunks_exact(4).zip(off.data.chunks_exact(4)).map(|(a, b)| covered(a, b, line)).sum()
}

/// How much of the way from `off` (without lines) to the line colour `on` has moved, 0..=1:
/// the least of how far it came and how near it is to the line (0 where `off` already is the
/// line colour).
fn covered(on: &[u8], off: &[u8], line: [u8; 3]) -> f64 {
    let distance = |a: &[u8], b: &[u8]| -> f64 { (0..3).map(|c| a[c].abs_diff(b[c]) as f64).sum() };
    let full = distance(&line, off);
    if full == 0.0 {
        return 0.0;
    }
    (distance(on, off) / full).min(1.0 - distance(on, &line) / full).clamp(0.0, 1.0)
}

/// Line pixels (`mask`, `width` wide) and how many of them lie in fragments — 8-connected
/// components — of fewer than `min` pixels: specks, not lines.
pub fn speckle(mask: &[bool], width: u32, min: usize) -> (usize, usize) {
    let (w, h) = (width as i64, (mask.len() / width.max(1) as usize) as i64);
    let mut seen = vec![false; mask.len()];
    let (mut lines, mut specks) = (0, 0);
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let mut size = 0;
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i as i64 % w, i as i64 / w);
            for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                let j = (ny * w + nx) as usize;
                if nx >= 0 && ny >= 0 && nx < w && ny < h && mask[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        lines += size;
        if size < min {
            specks += size;
        }
    }
    (lines, specks)
}

/// The error beyond rounding of `gpu` against `truth` over the pixels of `mask`: the mean of
/// Σ max(|d| − 1, 0) over the three channels (1/255) — what differs beyond the half-unit
/// rounding every pixel carries (a highlight's error, not the image's noise floor).
pub fn excess_error(gpu: &RgbaImage, truth: &RgbaImage, mask: &[bool]) -> f64 {
    let pixels = gpu.data.chunks_exact(4).zip(truth.data.chunks_exact(4)).zip(mask);
    let (sum, n) = pixels.filter(|(_, &m)| m).fold((0.0, 0usize), |(sum, n), ((p, q), _)| {
        (sum + (0..3).map(|c| (p[c].abs_diff(q[c]) as f64 - 1.0).max(0.0)).sum::<f64>(), n + 1)
    });
    sum / n.max(1) as f64
}

/// The pixels off `edge` (an integrated truth's edge pixels) where some frame of `frames`
/// differs from the first by more than 1/255 in a channel: where variants of a method act.
pub fn changed_inside(frames: &[RgbaImage], edge: &[bool]) -> Vec<bool> {
    let first = &frames[0].data;
    let differs = |f: &RgbaImage, i: usize| (0..3).any(|c| f.data[4 * i + c].abs_diff(first[4 * i + c]) > 1);
    (0..edge.len()).map(|i| !edge[i] && frames.iter().any(|f| differs(f, i))).collect()
}

pub fn non_finite_pixels(image: &RgbaImage) -> usize {
    image.data.chunks_exact(4).filter(|p| p[..3] == [255, 0, 255]).count()
}

/// NVIDIA FLIP of `test` against `reference`: the per-pixel error map (0..1, row-major).
pub fn flip_map(reference: &RgbaImage, test: &RgbaImage) -> Vec<f32> {
    let rgb = |i: &RgbaImage| -> Vec<u8> { i.data.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let r = nv_flip::FlipImageRgb8::with_data(reference.width, reference.height, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(test.width, test.height, &rgb(test));
    nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
}

/// A FLIP error map as a heat map (FLIP's magma colour map: black none, yellow-white most).
pub fn heat_map(map: &[f32], width: u32, height: u32) -> RgbaImage {
    let lut = nv_flip::magma_lut();
    let errors = nv_flip::FlipImageFloat::with_data(width, height, map);
    let rgb = errors.apply_color_lut(&lut).to_vec();
    let mut out = RgbaImage::new(width, height);
    for (i, p) in rgb.chunks_exact(3).enumerate() {
        out.set(i as u32 % width, i as u32 / width, [p[0], p[1], p[2], 255]);
    }
    out
}

/// Every pixel of `gpu` against the integrated truth.
pub fn image_error(gpu: &RgbaImage, truth: &IntegratedImage) -> ImageError {
    let map = flip_map(&truth.image, gpu);
    ImageError {
        all: error_stats(gpu, &truth.image, None),
        edge: error_stats(gpu, &truth.image, Some(&truth.edge)),
        flip_mean: map.iter().map(|&e| e as f64).sum::<f64>() / map.len().max(1) as f64,
        samples_per_axis: truth.samples_per_axis,
    }
}

/// Compares GPU `gpu` (and `gpu_off`, the same frame without contours, when contours are on)
/// against the reference image.
pub fn compare(
    gpu: &RgbaImage,
    gpu_off: Option<&RgbaImage>,
    reference: &ReferenceImage,
    settings: &RenderSettings,
) -> Accuracy {
    let (w, h) = (gpu.width, gpu.height);
    let line = crate::common::color::to_srgb8(glam::DVec3::from(settings.contour.color));
    let gpu_contour = match gpu_off {
        Some(off) => contour_pixels(gpu, off, [line[0], line[1], line[2]]),
        None => vec![false; (w * h) as usize],
    };
    let mask = interior_mask(reference, &gpu_contour, w, h);
    let colour = error_stats(gpu, &reference.image, Some(&mask));
    let (contour_precision, contour_recall, contour_f1) = contour_f1(&reference.contour, &gpu_contour, w, h, 1);
    Accuracy {
        colour,
        image: None,
        contour_f1,
        contour_precision,
        contour_recall,
        reference_contour_px: reference.contour.iter().filter(|&&c| c).count(),
        gpu_contour_px: gpu_contour.iter().filter(|&&c| c).count(),
        non_finite_px: non_finite_pixels(gpu),
    }
}

/// Renders `scene` on the GPU (with and without contours when they are on) and on the
/// reference at the headless size, and compares. Returns the GPU image too.
pub fn evaluate(
    headless: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
) -> GpuResult<(Accuracy, RgbaImage, ReferenceImage)> {
    evaluate_against(headless, scene, settings, settings)
}

/// As [`evaluate`], but the reference renders `truth` (e.g. the converged, ideal method)
/// while the GPU renders `settings`.
pub fn evaluate_against(
    headless: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    truth: &RenderSettings,
) -> GpuResult<(Accuracy, RgbaImage, ReferenceImage)> {
    let (accuracy, gpu, reference, _) = measure(headless, scene, settings, truth, None)?;
    Ok((accuracy, gpu, reference))
}

/// As [`evaluate_against`], and every pixel against the truth integrated over `samples`²
/// sub-samples per pixel (when `Some`); returns that truth too.
pub fn measure(
    headless: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    truth: &RenderSettings,
    samples: Option<u32>,
) -> GpuResult<(Accuracy, RgbaImage, ReferenceImage, Option<IntegratedImage>)> {
    let (gpu, _) = headless.capture(scene, settings, 1)?;
    let contours = settings.viewport_models().iter().any(|&m| settings.contours_on(m));
    let off = if contours {
        let off_settings = RenderSettings { contours: Some(false), ..settings.clone() };
        Some(headless.capture(scene, &off_settings, 1)?.0)
    } else {
        None
    };
    let extent = vk::Extent2D { width: gpu.width, height: gpu.height };
    let reference = raycast::render(scene, truth, extent);
    let mut accuracy = compare(&gpu, off.as_ref(), &reference, settings);
    let integrated = samples.map(|n| integrated::render(scene, truth, extent, n));
    accuracy.image = integrated.as_ref().map(|t| image_error(&gpu, t));
    Ok((accuracy, gpu, reference, integrated))
}

/// The contour lines' own truth: the frame rendered `factor` times the size with lines
/// `factor` times wider, each pixel covered by its centre alone (`BenchOverrides::
/// one_sample_lines`, anti-aliasing off), box-filtered back in linear light. `line` marks the
/// pixels a line reaches in it: those where some sub-pixel differs from the same big frame
/// without lines.
pub struct LineTruth {
    pub image: RgbaImage,
    pub line: Vec<bool>,
}

/// Renders [`LineTruth`] of `settings` with `big`, a headless renderer `factor` times the
/// size of the image it judges.
pub fn line_truth(
    big: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    factor: u32,
) -> GpuResult<LineTruth> {
    let mut truth = RenderSettings { aa: crate::common::settings::Antialiasing::Off, ..settings.clone() };
    truth.contour.width = settings.contour.width * factor;
    truth.bench.one_sample_lines = true;
    let (with, _) = big.capture(scene, &truth, 1)?;
    let (without, _) = big.capture(scene, &RenderSettings { contours: Some(false), ..truth.clone() }, 1)?;
    let (w, h) = (with.width / factor, with.height / factor);
    let mut line = vec![false; (w * h) as usize];
    for (i, (a, b)) in with.data.chunks_exact(4).zip(without.data.chunks_exact(4)).enumerate() {
        let (x, y) = ((i as u32 % with.width) / factor, (i as u32 / with.width) / factor);
        if a[..3] != b[..3] && x < w && y < h {
            line[(y * w + x) as usize] = true;
        }
    }
    Ok(LineTruth { image: box_filter(&with, factor), line })
}

/// `image` reduced `factor` times along each axis, each pixel the mean of its block in linear
/// light.
pub fn box_filter(image: &RgbaImage, factor: u32) -> RgbaImage {
    use crate::common::color::{srgb_decode, srgb_encode};
    let decode: Vec<f64> = (0..256).map(|v| srgb_decode(v as f64 / 255.0)).collect();
    let (w, h) = (image.width / factor, image.height / factor);
    let mut out = RgbaImage::new(w, h);
    let n = (factor * factor) as f64;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0f64; 3];
            for j in 0..factor {
                for i in 0..factor {
                    let p = image.pixel(x * factor + i, y * factor + j);
                    for c in 0..3 {
                        sum[c] += decode[p[c] as usize];
                    }
                }
            }
            let q = |v: f64| (srgb_encode(v / n) * 255.0).round() as u8;
            out.set(x, y, [q(sum[0]), q(sum[1]), q(sum[2]), 255]);
        }
    }
    out
}

/// `gpu` against the line truth over its line pixels.
pub fn line_error(gpu: &RgbaImage, truth: &LineTruth) -> ErrorStats {
    error_stats(gpu, &truth.image, Some(&truth.line))
}
