//! RGBA8 images: PNG files and the comparison metrics of the image tests.

use std::path::Path;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first, 4 bytes per pixel.
    pub data: Vec<u8>,
}

impl RgbaImage {
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, data: vec![0; width as usize * height as usize * 4] }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [self.data[i], self.data[i + 1], self.data[i + 2], self.data[i + 3]]
    }

    pub fn set(&mut self, x: u32, y: u32, p: [u8; 4]) {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.data[i..i + 4].copy_from_slice(&p);
    }

    /// Nearest-neighbour upscale to `w`×`h` (a lower render scale compared at output size).
    pub fn upscaled(&self, w: u32, h: u32) -> RgbaImage {
        let mut out = RgbaImage::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let sx = ((x as f64 + 0.5) * self.width as f64 / w as f64) as u32;
                let sy = ((y as f64 + 0.5) * self.height as f64 / h as f64) as u32;
                out.set(x, y, self.pixel(sx.min(self.width - 1), sy.min(self.height - 1)));
            }
        }
        out
    }

    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let mut writer = png_writer(path, self.width, self.height)?;
        writer.write_image_data(&self.data).map_err(|e| format!("{}: {e}", path.display()))?;
        writer.finish().map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn read_png(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        decode_png(&bytes, &path.display().to_string(), 1 << 15)
    }
}

/// Decodes a PNG of any colour type and bit depth (palette and grey expanded, 16-bit cut
/// to 8) into RGBA8; `origin` names it in errors. Refuses a side over `max_side`, before
/// decoding (the png crate's memory limit stops what the header hides).
pub fn decode_png(bytes: &[u8], origin: &str, max_side: u32) -> Result<RgbaImage, String> {
    let limits = png::Limits { bytes: (max_side as usize).pow(2) * 8 };
    let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("{origin}: not a readable PNG ({e})"))?;
    let (width, height) = (reader.info().width, reader.info().height);
    if width == 0 || height == 0 || width > max_side || height > max_side {
        return Err(format!("{origin}: {width}x{height} pixels; at most {max_side}x{max_side} are supported"));
    }
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| format!("{origin}: damaged PNG ({e})"))?;
    let pixels = (info.width * info.height) as usize;
    let data = match info.color_type {
        png::ColorType::Rgba => buf[..pixels * 4].to_vec(),
        png::ColorType::Rgb => buf[..pixels * 3].chunks_exact(3).flat_map(|c| [c[0], c[1], c[2], 255]).collect(),
        png::ColorType::GrayscaleAlpha => {
            buf[..pixels * 2].chunks_exact(2).flat_map(|c| [c[0], c[0], c[0], c[1]]).collect()
        }
        png::ColorType::Grayscale => buf[..pixels].iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => return Err(format!("{origin}: palette PNG left unexpanded")),
    };
    Ok(RgbaImage { width: info.width, height: info.height, data })
}

/// Decodes a baseline or progressive JPEG to RGBA (alpha 255), at most `max_side` a side.
pub fn decode_jpeg(bytes: &[u8], origin: &str, max_side: u32) -> Result<RgbaImage, String> {
    use zune_jpeg::zune_core::{bytestream::ZCursor, colorspace::ColorSpace, options::DecoderOptions};
    let options = DecoderOptions::default()
        .jpeg_set_out_colorspace(ColorSpace::RGBA)
        .set_max_width(max_side as usize)
        .set_max_height(max_side as usize);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    let damaged = |e: zune_jpeg::errors::DecodeErrors| format!("{origin}: not a readable JPEG ({e})");
    decoder.decode_headers().map_err(damaged)?;
    let (width, height) = decoder.dimensions().unwrap_or((0, 0));
    let data = decoder.decode().map_err(damaged)?;
    if width == 0 || height == 0 || data.len() != width * height * 4 {
        return Err(format!("{origin}: a JPEG of {width}x{height} pixels decoded to {} bytes", data.len()));
    }
    Ok(RgbaImage { width: width as u32, height: height as u32, data })
}

/// Decodes a PNG or a JPEG, told apart by their signatures.
pub fn decode_image(bytes: &[u8], origin: &str, max_side: u32) -> Result<RgbaImage, String> {
    match bytes {
        [0x89, b'P', b'N', b'G', ..] => decode_png(bytes, origin, max_side),
        [0xFF, 0xD8, 0xFF, ..] => decode_jpeg(bytes, origin, max_side),
        _ => Err(format!("{origin}: neither a PNG nor a JPEG (the image formats illum reads)")),
    }
}

type PngFile = std::io::BufWriter<std::fs::File>;

/// An sRGB RGBA8 PNG encoder writing to `path`.
fn png_writer(path: &Path, width: u32, height: u32) -> Result<png::Writer<PngFile>, String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    encoder.write_header().map_err(|e| format!("{}: {e}", path.display()))
}

/// A PNG written a band of rows at a time, so an image larger than memory never exists whole
/// (tiled captures).
pub struct PngRows {
    writer: png::StreamWriter<'static, PngFile>,
    path: std::path::PathBuf,
}

impl PngRows {
    pub fn create(path: &Path, width: u32, height: u32) -> Result<Self, String> {
        let writer =
            png_writer(path, width, height)?.into_stream_writer().map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { writer, path: path.to_path_buf() })
    }

    /// Appends whole rows (4 bytes per pixel, top row first).
    pub fn write_rows(&mut self, rows: &[u8]) -> Result<(), String> {
        use std::io::Write as _;
        self.writer.write_all(rows).map_err(|e| format!("{}: {e}", self.path.display()))
    }

    /// Completes the file; an error if fewer rows were written than the header says.
    pub fn finish(self) -> Result<(), String> {
        let path = self.path.display().to_string();
        self.writer.finish().map_err(|e| format!("{path}: {e}"))
    }
}

/// Per-channel absolute differences between two images of the same size, over the pixels
/// `mask` selects (all when `None`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    /// Mean absolute error, in units of 1/255.
    pub mean: f64,
    /// 99th percentile of the absolute error, in units of 1/255.
    pub p99: f64,
    /// 99.9th percentile, in units of 1/255.
    pub p999: f64,
    pub max: f64,
    pub pixels: usize,
}

pub fn error_stats(a: &RgbaImage, b: &RgbaImage, mask: Option<&[bool]>) -> ErrorStats {
    assert_eq!((a.width, a.height), (b.width, b.height), "image sizes differ");
    let mut hist = [0usize; 256];
    let mut sum = 0u64;
    let mut pixels = 0;
    for i in 0..(a.width * a.height) as usize {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        pixels += 1;
        for c in 0..3 {
            let d = a.data[i * 4 + c].abs_diff(b.data[i * 4 + c]) as usize;
            hist[d] += 1;
            sum += d as u64;
        }
    }
    let samples = pixels * 3;
    if samples == 0 {
        return ErrorStats::default();
    }
    let percentile = |q: f64| {
        let rank = ((samples as f64) * q).ceil() as usize;
        let mut seen = 0;
        hist.iter().position(|&n| {
            seen += n;
            seen >= rank
        })
    };
    let max = hist.iter().rposition(|&n| n > 0).unwrap_or(0);
    ErrorStats {
        mean: sum as f64 / samples as f64,
        p99: percentile(0.99).unwrap_or(max) as f64,
        p999: percentile(0.999).unwrap_or(max) as f64,
        max: max as f64,
        pixels,
    }
}

/// A visualization of |a − b|, amplified ×8, for failure reports.
pub fn difference_image(a: &RgbaImage, b: &RgbaImage) -> RgbaImage {
    let mut out = RgbaImage::new(a.width, a.height);
    for i in 0..(a.width * a.height) as usize {
        for c in 0..3 {
            let d = a.data[i * 4 + c].abs_diff(b.data[i * 4 + c]);
            out.data[i * 4 + c] = d.saturating_mul(8);
        }
        out.data[i * 4 + 3] = 255;
    }
    out
}

/// Precision, recall and F1 of `actual` contour pixels against `expected`, where a pixel
/// matches when the other set has a pixel within `tolerance` pixels (Chebyshev distance).
pub fn contour_f1(expected: &[bool], actual: &[bool], width: u32, height: u32, tolerance: i32) -> (f64, f64, f64) {
    let near = |set: &[bool], x: i32, y: i32| {
        for dy in -tolerance..=tolerance {
            for dx in -tolerance..=tolerance {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0
                    && ny >= 0
                    && nx < width as i32
                    && ny < height as i32
                    && set[(ny * width as i32 + nx) as usize]
                {
                    return true;
                }
            }
        }
        false
    };
    let (mut tp_a, mut n_a, mut tp_e, mut n_e) = (0usize, 0usize, 0usize, 0usize);
    for y in 0..height as i32 {
        for x in 0..width as i32 {
            let i = (y * width as i32 + x) as usize;
            if actual[i] {
                n_a += 1;
                tp_a += near(expected, x, y) as usize;
            }
            if expected[i] {
                n_e += 1;
                tp_e += near(actual, x, y) as usize;
            }
        }
    }
    let precision = if n_a == 0 { 1.0 } else { tp_a as f64 / n_a as f64 };
    let recall = if n_e == 0 { 1.0 } else { tp_e as f64 / n_e as f64 };
    let f1 = if precision + recall == 0.0 { 0.0 } else { 2.0 * precision * recall / (precision + recall) };
    (precision, recall, f1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_and_f1() {
        let mut a = RgbaImage::new(10, 10);
        let b = a.clone();
        a.set(0, 0, [10, 0, 0, 255]);
        let s = error_stats(&a, &b, None);
        assert_eq!(s.max, 10.0);
        assert!((s.mean - 10.0 / 300.0).abs() < 1e-12);
        assert_eq!(s.p99, 0.0);
        let mut e = vec![false; 100];
        let mut c = vec![false; 100];
        e[55] = true;
        c[56] = true;
        assert_eq!(contour_f1(&e, &c, 10, 10, 1).2, 1.0);
        assert_eq!(contour_f1(&e, &c, 10, 10, 0).2, 0.0);
    }

    #[test]
    fn png_round_trip() {
        let mut a = RgbaImage::new(3, 2);
        a.set(2, 1, [1, 2, 3, 255]);
        let path = std::env::temp_dir().join(format!("illum-png-{}.png", std::process::id()));
        a.write_png(&path).unwrap();
        assert_eq!(RgbaImage::read_png(&path).unwrap(), a);
        let _ = std::fs::remove_file(path);
    }
}
