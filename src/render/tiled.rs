//! Tiled captures: an image larger than a memory budget is rendered tile by tile at one
//! render size and streamed to PNG a band of rows at a time, so memory stays bounded by the
//! tile, not the image. Each tile is rendered with a margin of neighbouring pixels (cut off
//! afterwards), so contours and every other neighbourhood filter see what the untiled frame
//! sees: no seams at tile borders.

use super::headless::Headless;
use crate::common::settings::{RenderSettings, Tile};
use crate::image::PngRows;
use crate::scene::graph::Scene;
use anyhow::{Context, Result};
use ash::vk;
use std::path::Path;

/// Pixels rendered beyond each side of a tile: more than the widest contour line (8 px) plus
/// the detector's own neighbour, and even, so a tile starts on the same 2×2 pixel quad
/// parity as the untiled frame (the 1 px detector reads its quad partner by derivative).
pub const MARGIN: u32 = 16;

/// Tile size when a capture must be tiled and none is asked for.
pub const DEFAULT_TILE: u32 = 2048;

/// Attachment bytes per pixel above which a capture is tiled (G-buffer, HDR, output and
/// readback are about 32 bytes per pixel): 1 GiB, i.e. from about 5500 × 5500 pixels.
pub const UNTILED_BYTES: u64 = 1 << 30;

/// Whether a capture of `extent` at `bytes_per_pixel` needs tiles.
pub fn needs_tiles(extent: vk::Extent2D, bytes_per_pixel: u64) -> bool {
    extent.width as u64 * extent.height as u64 * bytes_per_pixel > UNTILED_BYTES
}

/// What a tiled capture did.
pub struct TiledReport {
    pub tiles: usize,
    /// The render size every tile used (the tile plus its margins, within the image).
    pub render_extent: vk::Extent2D,
    pub validation_messages: u64,
}

/// The render size along an axis of `size` pixels: a tile with its margins, no larger than
/// the image; where smaller, of the image's parity, so the even origins of `render_origin`
/// still reach the last pixel.
fn render_size(size: u32, tile: u32) -> u32 {
    let r = (tile + 2 * MARGIN).min(size);
    if r < size && (size - r) % 2 == 1 {
        r - 1
    } else {
        r
    }
}

/// The first pixel of the rendered rectangle for a tile core starting at `core` along an axis
/// of `size` pixels rendered `render` wide: `MARGIN` before it, kept inside the image, even.
fn render_origin(core: u32, size: u32, render: u32) -> u32 {
    let origin = core.saturating_sub(MARGIN).min(size - render);
    origin - origin % 2
}

/// Renders `scene` at `full` in tiles of at most `tile` × `tile` pixels into the PNG `out`.
pub fn capture(
    scene: &mut Scene,
    settings: &RenderSettings,
    full: vk::Extent2D,
    tile: u32,
    validation: bool,
    device: Option<String>,
    out: &Path,
) -> Result<TiledReport> {
    let tile = tile.max(2 * MARGIN);
    let render = vk::Extent2D { width: render_size(full.width, tile), height: render_size(full.height, tile) };
    let mut headless = Headless::new(render, validation, device)?;
    let mut png = PngRows::create(out, full.width, full.height).map_err(anyhow::Error::msg)?;
    let row_bytes = full.width as usize * 4;
    let mut tiles = 0;
    for band_y in (0..full.height).step_by(tile as usize) {
        let band_h = tile.min(full.height - band_y);
        let mut band = vec![0u8; row_bytes * band_h as usize];
        let oy = render_origin(band_y, full.height, render.height);
        for core_x in (0..full.width).step_by(tile as usize) {
            let core_w = tile.min(full.width - core_x);
            let ox = render_origin(core_x, full.width, render.width);
            let tile_settings = RenderSettings {
                tile: Some(Tile { width: full.width, height: full.height, x: ox, y: oy }),
                ..settings.clone()
            };
            let image = headless.render_frames(scene, &tile_settings, 1)?.image;
            for row in 0..band_h {
                let src_y = (band_y + row - oy) as usize;
                let src = (src_y * render.width as usize + (core_x - ox) as usize) * 4;
                let dst = row as usize * row_bytes + core_x as usize * 4;
                let n = core_w as usize * 4;
                band[dst..dst + n].copy_from_slice(&image.data[src..src + n]);
            }
            tiles += 1;
        }
        png.write_rows(&band).map_err(anyhow::Error::msg)?;
    }
    png.finish().map_err(anyhow::Error::msg).context("writing the tiled capture")?;
    let instance = headless.instance.clone();
    drop(headless);
    Ok(TiledReport { tiles, render_extent: render, validation_messages: instance.canary().count() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_rectangles_cover_each_core_with_margins() {
        for (size, tile) in [(5000u32, 2048u32), (333, 64), (64, 64), (97, 32)] {
            let render = render_size(size, tile);
            for core in (0..size).step_by(tile as usize) {
                let w = tile.min(size - core);
                let o = render_origin(core, size, render);
                assert_eq!(o % 2, 0);
                assert!(o + render <= size, "inside the image");
                assert!(o <= core.saturating_sub(MARGIN) || o == 0, "left margin");
                let right = o + render;
                assert!(right >= (core + w + MARGIN - 2).min(size), "right margin: {size} {tile} {core}");
            }
        }
    }
}
