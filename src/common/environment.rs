//! Light from an environment: what surrounds the scene, as radiance by direction — illum's
//! built-in neutral studio (a function, made at start-up, no file) or a Radiance `.hdr`
//! equirectangular image (Poly Haven's, for one) — and which one a frame asks for. The GPU's
//! prefiltered copies are `render::environment`'s; the reference integrates the radiance
//! itself (`reference::environment`).
//!
//! Directions map to the equirectangular image as u = ½ + atan2(x, −z) / 2π (the image's
//! centre column looks along −z, its left and right edges along +z) and v = acos(y) / π (the
//! top row straight up): the layout of Poly Haven's and three.js' equirectangular maps.

use glam::DVec3;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Largest side of an environment image.
pub const MAX_ENVIRONMENT_SIDE: u32 = 16384;
/// An environment file's largest size on disk.
pub const MAX_ENVIRONMENT_BYTES: u64 = 512 << 20;

/// Radiance (linear RGB, in the scene's units: a white Lambert surface under a uniform
/// environment of radiance L shows L) over directions, as an equirectangular image.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top row (straight up).
    pub texels: Vec<[f32; 3]>,
}

/// The texture coordinates (u, v in [0, 1]) of direction `d` (unit).
pub fn direction_uv(d: DVec3) -> (f64, f64) {
    (0.5 + d.x.atan2(-d.z) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The direction of texture coordinates (u, v): [`direction_uv`]'s inverse.
pub fn uv_direction(u: f64, v: f64) -> DVec3 {
    let (phi, theta) = ((u - 0.5) * 2.0 * PI, v * PI);
    DVec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

impl EnvironmentMap {
    /// A `width` × `height` map of `radiance` at each texel's centre.
    pub fn from_fn(width: u32, height: u32, radiance: impl Fn(DVec3) -> DVec3 + Sync) -> Self {
        let texels = (0..width * height)
            .map(|i| {
                let (x, y) = (i % width, i / width);
                let d = uv_direction((x as f64 + 0.5) / width as f64, (y as f64 + 0.5) / height as f64);
                radiance(d).as_vec3().to_array()
            })
            .collect();
        Self { width, height, texels }
    }

    pub fn texel(&self, x: u32, y: u32) -> DVec3 {
        glam::Vec3::from(self.texels[(y * self.width + x) as usize]).as_dvec3()
    }

    /// The radiance towards `d` (unit), bilinear between texel centres, repeating around and
    /// clamped at the poles (as the GPU samples it).
    pub fn radiance(&self, d: DVec3) -> DVec3 {
        let (u, v) = direction_uv(d);
        let (w, h) = (self.width as f64, self.height as f64);
        let (x, y) = (u * w - 0.5, (v * h - 0.5).clamp(0.0, h - 1.0));
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |i: f64, j: f64| self.texel(i.rem_euclid(w) as u32, (j.min(h - 1.0)) as u32);
        let top = at(x0, y0) * (1.0 - fx) + at(x0 + 1.0, y0) * fx;
        let bottom = at(x0, y0 + 1.0) * (1.0 - fx) + at(x0 + 1.0, y0 + 1.0) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// Reads a Radiance `.hdr` (RGBE, flat or run-length encoded scanlines, `-Y H +X W`) through
    /// `crate::files` (regular file, bounded); errors name the file and what is wrong.
    pub fn load_hdr(path: &Path) -> Result<Self, String> {
        let name = path.display().to_string();
        let bytes = crate::files::read_bytes(path, MAX_ENVIRONMENT_BYTES).map_err(|e| e.to_string())?;
        decode_hdr(&bytes).map_err(|e| format!("{name}: {e}"))
    }
}

/// A Radiance RGBE image's texels.
pub fn decode_hdr(bytes: &[u8]) -> Result<EnvironmentMap, String> {
    if bytes.is_empty() {
        return Err("empty file".into());
    }
    if !bytes.starts_with(b"#?") {
        return Err("not a Radiance .hdr file (no #? signature)".into());
    }
    // Header lines up to an empty one, then the resolution line.
    let mut at = 0usize;
    let line = |at: &mut usize| -> Option<String> {
        let end = bytes[*at..].iter().position(|&b| b == b'\n')? + *at;
        let text = String::from_utf8_lossy(&bytes[*at..end]).trim_end_matches('\r').to_string();
        *at = end + 1;
        Some(text)
    };
    loop {
        let l = line(&mut at).ok_or("the header never ends")?;
        if l.starts_with("FORMAT=") && l != "FORMAT=32-bit_rle_rgbe" {
            return Err(format!("{l}: only 32-bit_rle_rgbe is read"));
        }
        if l.is_empty() {
            break;
        }
    }
    let size = line(&mut at).ok_or("no resolution line")?;
    let parts: Vec<&str> = size.split_whitespace().collect();
    let (height, width) = match parts.as_slice() {
        ["-Y", h, "+X", w] => (h.parse::<u32>().ok(), w.parse::<u32>().ok()),
        _ => return Err(format!("resolution line {size:?}: only \"-Y H +X W\" is read")),
    };
    let (Some(width), Some(height)) = (width, height) else { return Err(format!("resolution line {size:?}")) };
    if width == 0 || height == 0 || width > MAX_ENVIRONMENT_SIDE || height > MAX_ENVIRONMENT_SIDE {
        return Err(format!("{width} × {height}: sides 1 to {MAX_ENVIRONMENT_SIDE} are read"));
    }
    let mut texels = Vec::with_capacity((width * height) as usize);
    let mut row = vec![[0u8; 4]; width as usize];
    for y in 0..height {
        let data = &bytes[at.min(bytes.len())..];
        let truncated = || format!("truncated at row {y}");
        let rle =
            (8..0x8000).contains(&width) && data.len() >= 4 && data[0] == 2 && data[1] == 2 && data[2] & 0x80 == 0;
        if rle {
            if ((data[2] as u32) << 8 | data[3] as u32) != width {
                return Err(format!("row {y}: its run-length width is not the image's"));
            }
            at += 4;
            for channel in 0..4 {
                let mut x = 0usize;
                while x < width as usize {
                    let count = *bytes.get(at).ok_or_else(truncated)? as usize;
                    at += 1;
                    if count > 128 {
                        let run = count - 128;
                        let value = *bytes.get(at).ok_or_else(truncated)?;
                        at += 1;
                        if x + run > width as usize {
                            return Err(format!("row {y}: a run beyond the row"));
                        }
                        row[x..x + run].iter_mut().for_each(|t| t[channel] = value);
                        x += run;
                    } else {
                        if count == 0 || x + count > width as usize {
                            return Err(format!("row {y}: a literal beyond the row"));
                        }
                        let values = bytes.get(at..at + count).ok_or_else(truncated)?;
                        row[x..x + count].iter_mut().zip(values).for_each(|(t, &v)| t[channel] = v);
                        at += count;
                        x += count;
                    }
                }
            }
        } else {
            let flat = bytes.get(at..at + 4 * width as usize).ok_or_else(truncated)?;
            row.iter_mut().zip(flat.chunks_exact(4)).for_each(|(t, p)| t.copy_from_slice(p));
            at += 4 * width as usize;
        }
        texels.extend(row.iter().map(|&[r, g, b, e]| {
            // RGBE: each mantissa times 2^(e − 136); e = 0 is black.
            let f = if e == 0 { 0.0 } else { (2.0f32).powi(e as i32 - 136) };
            [r as f32 * f, g as f32 * f, b as f32 * f]
        }));
    }
    if texels.iter().flatten().any(|c| !c.is_finite()) {
        return Err("a texel is not finite".into());
    }
    Ok(EnvironmentMap { width, height, texels })
}

/// illum's neutral studio: a grey room lit from above — a sky-like gradient from a dark floor
/// through the horizon to a brighter ceiling, a large soft key panel above and in front and a
/// dimmer fill behind — colourless, so materials keep their own colours (three.js'
/// RoomEnvironment and Filament's neutral studio light a model the same way). Smooth: every
/// feature spans many degrees.
pub fn neutral_radiance(d: DVec3) -> DVec3 {
    let y = d.y;
    let smooth = |a: f64, b: f64, x: f64| {
        let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let (floor, horizon, ceiling) = (0.10, 0.30, 0.42);
    let gradient = floor + (horizon - floor) * smooth(-0.35, 0.05, y) + (ceiling - horizon) * smooth(0.0, 1.0, y);
    let panel =
        |towards: DVec3, width: f64, radiance: f64| radiance * (-(1.0 - d.dot(towards.normalize())) / width).exp();
    DVec3::splat(
        gradient + panel(DVec3::new(0.45, 0.75, 0.5), 0.03, 2.4) + panel(DVec3::new(-0.6, 0.35, -0.7), 0.06, 0.7),
    )
}

/// One environment's radiance with what identifies it (the GPU keeps its prefiltered copy by
/// `id`).
pub struct EnvironmentLight {
    /// What a message or the panel calls it: "neutral" or the file's name.
    pub name: String,
    pub map: EnvironmentMap,
    /// The radiance as a function where it is one (the neutral studio): the reference reads
    /// it exactly, not through the map's texels.
    pub exact: Option<fn(DVec3) -> DVec3>,
    id: u64,
}

impl std::fmt::Debug for EnvironmentLight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "EnvironmentLight({}, {} × {})", self.name, self.map.width, self.map.height)
    }
}

impl EnvironmentLight {
    pub fn new(name: String, map: EnvironmentMap, exact: Option<fn(DVec3) -> DVec3>) -> Arc<Self> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Arc::new(Self { name, map, exact, id })
    }

    pub fn id(&self) -> u64 {
        self.id
    }

    /// The radiance towards `d`: the exact function, or the map's bilinear texels.
    pub fn radiance(&self, d: DVec3) -> DVec3 {
        match self.exact {
            Some(f) => f(d),
            None => self.map.radiance(d),
        }
    }

    /// The neutral studio (made once a process).
    pub fn neutral() -> Arc<Self> {
        static NEUTRAL: OnceLock<Arc<EnvironmentLight>> = OnceLock::new();
        NEUTRAL
            .get_or_init(|| {
                Self::new("neutral".into(), EnvironmentMap::from_fn(512, 256, neutral_radiance), Some(neutral_radiance))
            })
            .clone()
    }

    /// The environment of a Radiance `.hdr` file.
    pub fn load(path: &Path) -> Result<Arc<Self>, String> {
        let map = EnvironmentMap::load_hdr(path)?;
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Ok(Self::new(name, map, None))
    }
}

/// Which environment lights a frame: the neutral studio under PBR alone (the default: the
/// report's Blinn-Phong and Gooch keep their constant ambient), none, or one asked for — the
/// neutral studio or a file — which lights PBR and gives Blinn-Phong its ambient light.
#[derive(Clone, Debug, Default)]
pub enum Environment {
    #[default]
    Default,
    Off,
    On(Arc<EnvironmentLight>),
}

impl PartialEq for Environment {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Environment::Default, Environment::Default) | (Environment::Off, Environment::Off) => true,
            (Environment::On(a), Environment::On(b)) => a.id == b.id,
            _ => false,
        }
    }
}

impl Environment {
    /// `neutral`, `off`, or a `.hdr` file's path (read now).
    pub fn parse(text: &str) -> Result<Self, String> {
        match text {
            "neutral" => Ok(Environment::On(EnvironmentLight::neutral())),
            "off" => Ok(Environment::Off),
            path => EnvironmentLight::load(&PathBuf::from(path)).map(Environment::On),
        }
    }

    /// The environment a view of `model` is lit by (its PBR light, or Blinn-Phong's ambient);
    /// Gooch takes none (its tone has no ambient term).
    pub fn for_model(&self, model: super::settings::Model) -> Option<Arc<EnvironmentLight>> {
        use super::settings::Model;
        match (self, model) {
            (_, Model::Gooch) | (Environment::Off, _) => None,
            (Environment::Default, Model::Pbr) => Some(EnvironmentLight::neutral()),
            (Environment::Default, _) => None,
            (Environment::On(light), _) => Some(light.clone()),
        }
    }

    /// The environment the frame's maps hold: the one any of `models` is lit by.
    pub fn for_models(&self, models: &[super::settings::Model]) -> Option<Arc<EnvironmentLight>> {
        models.iter().find_map(|&m| self.for_model(m))
    }

    /// What the panel and messages call it.
    pub fn name(&self) -> String {
        match self {
            Environment::Default => "neutral under PBR".into(),
            Environment::Off => "off".into(),
            Environment::On(light) => light.name.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_coordinates_invert_each_other() {
        for d in [DVec3::new(0.3, 0.5, -0.8), DVec3::new(-0.9, -0.1, 0.4), DVec3::new(0.0, 0.2, 1.0)] {
            let d = d.normalize();
            let (u, v) = direction_uv(d);
            assert!((uv_direction(u, v) - d).length() < 1e-12, "{d}");
        }
        assert!((direction_uv(DVec3::NEG_Z).0 - 0.5).abs() < 1e-12, "the centre column looks along −z");
        assert!(direction_uv(DVec3::Y).1.abs() < 1e-12, "the top row looks up");
    }

    #[test]
    fn a_flat_and_a_run_length_hdr_decode_to_the_same_texels() {
        // 8 × 2, RGBE (128, 64, 32, 129): 1.0, 0.5, 0.25 in the first row, black in the second.
        let header = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 8\n".to_vec();
        let mut flat = header.clone();
        for y in 0..2 {
            for _ in 0..8 {
                flat.extend(if y == 0 { [128, 64, 32, 129] } else { [0, 0, 0, 0] });
            }
        }
        let mut rle = header;
        for y in 0..2 {
            rle.extend([2, 2, 0, 8]);
            for c in 0..4 {
                let value = if y == 0 { [128u8, 64, 32, 129][c] } else { 0 };
                rle.extend([128 + 8, value]);
            }
        }
        let (a, b) = (decode_hdr(&flat).expect("flat"), decode_hdr(&rle).expect("rle"));
        assert_eq!(a, b);
        assert_eq!(a.texels[0], [1.0, 0.5, 0.25]);
        assert_eq!(a.texels[8], [0.0; 3]);
        assert!(decode_hdr(&rle[..rle.len() - 3]).unwrap_err().contains("truncated at row 1"));
        assert_eq!(decode_hdr(b"").unwrap_err(), "empty file");
    }

    #[test]
    fn the_neutral_studio_is_grey_brighter_above_and_smooth() {
        let up = neutral_radiance(DVec3::Y);
        let down = neutral_radiance(DVec3::NEG_Y);
        assert!(up.x > down.x && up.x == up.y && up.y == up.z, "{up} {down}");
        let map = EnvironmentLight::neutral();
        // The map's bilinear texels stay within a few per cent of the function.
        for d in [DVec3::new(0.3, 0.2, -0.9), DVec3::new(0.45, 0.75, 0.5), DVec3::new(-0.2, -0.6, 0.1)] {
            let d = d.normalize();
            let (exact, texels) = (neutral_radiance(d), map.map.radiance(d));
            assert!((exact - texels).length() < 0.03 * exact.length().max(0.1), "{d}: {exact} vs {texels}");
        }
    }
}
