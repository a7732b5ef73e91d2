//! Shadow maps against the reference's visibility rays: which pixels the casting lights'
//! shadows darken, which lie on a shadow's outline, and the GPU's error on each (tests and
//! `illum bench`).

use super::interior_mask;
use crate::common::settings::RenderSettings;
use crate::common::shadows::ShadowMode;
use crate::gpu::GpuResult;
use crate::image::{error_stats, ErrorStats, RgbaImage};
use crate::reference::{integrated, raycast};
use crate::render::headless::Headless;
use crate::scene::graph::Scene;

/// Pixels within this many of a change in the truth's shadowing on the same surface are its
/// outline.
pub const EDGE_RADIUS: i32 = 2;

/// One frame's shadows against the truth.
#[derive(Clone, Debug)]
pub struct ShadowAccuracy {
    /// Inside silhouettes, shadowed in the truth, off the outline: against the centre-sampled
    /// truth.
    pub shadowed: ErrorStats,
    /// Inside silhouettes, lit in the truth, off the outline: against the centre-sampled truth.
    pub lit: ErrorStats,
    /// Inside silhouettes on the outline: against the pixel-integrated truth.
    pub edge: ErrorStats,
    /// Lit in the truth (inside silhouettes, off the outline) but darker on the GPU by more
    /// than 4/255 in some channel: acne and leaks.
    pub wrongly_shadowed: usize,
    /// Shadowed in the truth (likewise) but brighter on the GPU by more than 4/255: light leaking.
    pub wrongly_lit: usize,
    pub gpu: RgbaImage,
    /// The truth with shadows, centre-sampled and integrated.
    pub truth: RgbaImage,
    pub integrated: RgbaImage,
    /// Per pixel: shadowed in the truth; on its outline.
    pub shadowed_mask: Vec<bool>,
    pub edge_mask: Vec<bool>,
    /// The wrongly shadowed (red) and wrongly lit (green) pixels over the GPU image, dimmed.
    pub wrong: RgbaImage,
    /// Their indices, and the node the truth hit at each pixel.
    pub wrong_pixels: Vec<usize>,
    pub truth_node: Vec<Option<usize>>,
}

/// Renders `scene` with `settings` on the GPU and the reference (with the same shadows and with
/// none), and measures the shadows. `samples`: the integrated truth's sub-samples per axis.
pub fn measure(
    headless: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    samples: u32,
) -> GpuResult<ShadowAccuracy> {
    let (gpu, _) = headless.capture(scene, settings, 1)?;
    let extent = ash::vk::Extent2D { width: gpu.width, height: gpu.height };
    let truth = raycast::render(scene, settings, extent);
    let unshadowed = RenderSettings {
        shadows: crate::common::shadows::ShadowParams { mode: ShadowMode::Off, ..settings.shadows },
        ..settings.clone()
    };
    let bare = raycast::render(scene, &unshadowed, extent);
    let integrated = integrated::render(scene, settings, extent, samples).image;
    let (w, h) = (gpu.width as i32, gpu.height as i32);
    let shadowed_mask: Vec<bool> =
        truth.linear.iter().zip(&bare.linear).map(|(a, b)| (*a - *b).abs().max_element() > 1e-6).collect();
    let interior = interior_mask(&truth, &vec![false; (w * h) as usize], gpu.width, gpu.height);
    let mut edge_mask = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let near = |dx: i32, dy: i32| {
                let (nx, ny) = (x + dx, y + dy);
                let j = (ny * w + nx) as usize;
                // A change on the same surface: a shadow's outline, not a silhouette.
                nx >= 0
                    && ny >= 0
                    && nx < w
                    && ny < h
                    && truth.node[j] == truth.node[i]
                    && shadowed_mask[j] != shadowed_mask[i]
            };
            let r = EDGE_RADIUS;
            edge_mask[i] = interior[i] && (-r..=r).any(|dy| (-r..=r).any(|dx| near(dx, dy)));
        }
    }
    let region = |shadowed: bool| -> Vec<bool> {
        (0..edge_mask.len()).map(|i| interior[i] && !edge_mask[i] && shadowed_mask[i] == shadowed).collect()
    };
    let (in_shadow, in_light) = (region(true), region(false));
    let darker = |i: usize, sign: i32| {
        (0..3).any(|c| sign * (truth.image.data[4 * i + c] as i32 - gpu.data[4 * i + c] as i32) > 4)
    };
    let mut wrong = gpu.clone();
    let mut wrong_pixels = Vec::new();
    for i in 0..edge_mask.len() {
        let p = &mut wrong.data[4 * i..4 * i + 3];
        let mark = [in_light[i] && darker(i, 1), in_shadow[i] && darker(i, -1)];
        if mark[0] || mark[1] {
            wrong_pixels.push(i);
        }
        p.copy_from_slice(&match mark {
            [true, _] => [255, 0, 0],
            [_, true] => [0, 255, 0],
            _ => [p[0] / 3, p[1] / 3, p[2] / 3],
        });
    }
    Ok(ShadowAccuracy {
        wrong,
        wrong_pixels,
        truth_node: truth.node.clone(),
        shadowed: error_stats(&gpu, &truth.image, Some(&in_shadow)),
        lit: error_stats(&gpu, &truth.image, Some(&in_light)),
        edge: error_stats(&gpu, &integrated, Some(&edge_mask)),
        wrongly_shadowed: (0..in_light.len()).filter(|&i| in_light[i] && darker(i, 1)).count(),
        wrongly_lit: (0..in_shadow.len()).filter(|&i| in_shadow[i] && darker(i, -1)).count(),
        gpu,
        truth: truth.image,
        integrated,
        shadowed_mask,
        edge_mask,
    })
}
