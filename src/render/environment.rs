//! The environment's light as the GPU reads it (lighting.glsl's `environment_*`): one 2D array
//! of equirectangular layers (`common::environment`'s layout) — the radiance prefiltered for
//! `ENVIRONMENT_LEVELS` perceptual roughnesses r = k / (levels − 1) (Karis 2013's split sum:
//! GGX-weighted by n·l with n = v = the reflected direction, importance-sampled and read from a
//! box-filtered pyramid by each sample's solid angle, Colbert & Křivánek 2007), then the
//! cosine-weighted mean radiance (irradiance / π, summed over every texel of a 64 × 32 copy).
//! Computed on the CPU when an environment is first used (a fraction of a second, cached per
//! process), uploaded once; without an environment a black texel.

use crate::common::environment::{uv_direction, EnvironmentLight, EnvironmentMap};
use crate::gpu::barrier::{self, Use};
use crate::gpu::command::CommandPool;
use crate::gpu::sampler::Sampler;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult, Image, ImageDesc};
use crate::shader_interface::ENVIRONMENT_LEVELS;
use ash::vk;
use glam::DVec3;
use gpu_allocator::MemoryLocation;
use std::sync::{Arc, Mutex};

/// Each layer's size (2:1, equirectangular).
pub const WIDTH: u32 = 256;
pub const HEIGHT: u32 = 128;
/// Half-float texels: linear filtering is required for them, and radiance up to 65,504.
const FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// GGX samples per prefiltered texel (stratified, `SAMPLES`²).
const SAMPLES: usize = 8;

/// The layers of an environment: `ENVIRONMENT_LEVELS` prefiltered radiances, then the
/// irradiance / π.
pub struct Layers {
    pub layers: Vec<EnvironmentMap>,
}

/// The layers of `light`, computed once a process per environment.
pub fn layers(light: &Arc<EnvironmentLight>) -> Arc<Layers> {
    static CACHE: Mutex<Vec<(u64, Arc<Layers>)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, layers)) = cache.iter().find(|(id, _)| *id == light.id()) {
        return layers.clone();
    }
    let made = Arc::new(compute(light));
    // A few kept: the neutral studio and the files last used.
    if cache.len() >= 3 {
        cache.remove(0);
    }
    cache.push((light.id(), made.clone()));
    made
}

/// Box-filtered halvings of the radiance from `WIDTH` × `HEIGHT` down to 4 × 2.
fn pyramid(light: &EnvironmentLight) -> Vec<EnvironmentMap> {
    // Level 0: each texel the mean of a grid of the source's (or the exact function's)
    // values over it.
    let steps = (light.map.width / WIDTH).clamp(2, 8);
    let base = EnvironmentMap::from_fn(WIDTH * steps, HEIGHT * steps, |d| light.radiance(d));
    let mut levels = vec![halve(&base, steps)];
    while levels.last().is_some_and(|l| l.width > 4) {
        let last = levels.last().expect("a level");
        levels.push(halve(last, 2));
    }
    levels
}

/// `map` with each `n` × `n` block of texels averaged.
fn halve(map: &EnvironmentMap, n: u32) -> EnvironmentMap {
    let (width, height) = (map.width / n, map.height / n);
    let texels = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let mut sum = DVec3::ZERO;
            for j in 0..n {
                for k in 0..n {
                    sum += map.texel(x * n + k, y * n + j);
                }
            }
            (sum / (n * n) as f64).as_vec3().to_array()
        })
        .collect();
    EnvironmentMap { width, height, texels }
}

/// The pyramid's radiance towards `d` at level `lod` (fractional: the two levels blended).
fn sample(pyramid: &[EnvironmentMap], d: DVec3, lod: f64) -> DVec3 {
    let lod = lod.clamp(0.0, (pyramid.len() - 1) as f64);
    let (l0, f) = (lod.floor() as usize, lod.fract());
    let a = pyramid[l0].radiance(d);
    match f > 0.0 && l0 + 1 < pyramid.len() {
        true => a * (1.0 - f) + pyramid[l0 + 1].radiance(d) * f,
        false => a,
    }
}

fn compute(light: &EnvironmentLight) -> Layers {
    let pyramid = pyramid(light);
    let mut layers: Vec<EnvironmentMap> = (0..ENVIRONMENT_LEVELS)
        .map(|k| {
            let r = k as f64 / (ENVIRONMENT_LEVELS - 1) as f64;
            if k == 0 {
                return pyramid[0].clone();
            }
            prefiltered(&pyramid, r)
        })
        .collect();
    // The cosine-weighted mean radiance, from a 64 × 32 copy (every texel, its solid angle).
    let coarse = pyramid.iter().find(|l| l.width <= 64).unwrap_or(&pyramid[pyramid.len() - 1]);
    let mut sources = Vec::new();
    for y in 0..coarse.height {
        let theta = (y as f64 + 0.5) / coarse.height as f64 * std::f64::consts::PI;
        let solid = theta.sin()
            * (std::f64::consts::PI / coarse.height as f64)
            * (2.0 * std::f64::consts::PI / coarse.width as f64);
        for x in 0..coarse.width {
            let d = uv_direction((x as f64 + 0.5) / coarse.width as f64, (y as f64 + 0.5) / coarse.height as f64);
            sources.push((d, coarse.texel(x, y) * solid));
        }
    }
    let irradiance = EnvironmentMap::from_fn(64, 32, |n| {
        let sum: DVec3 = sources.iter().map(|(d, l)| *l * n.dot(*d).max(0.0)).sum();
        sum / std::f64::consts::PI
    });
    layers.push(EnvironmentMap::from_fn(WIDTH, HEIGHT, |d| irradiance.radiance(d)));
    Layers { layers }
}

/// The radiance prefiltered for perceptual roughness `r`: per texel (its direction R = n = v),
/// Σ L(l) (n·l) / Σ (n·l) over GGX-drawn half vectors, each read at the pyramid level whose
/// texels span the sample's solid angle 1 / (N pdf), pdf = D / 4 (n = v).
fn prefiltered(pyramid: &[EnvironmentMap], r: f64) -> EnvironmentMap {
    use crate::reference::brdf::{alpha2, distribution, ggx_half_vector};
    let a2 = alpha2(r, 0.0);
    let texel_solid = 4.0 * std::f64::consts::PI / (WIDTH * HEIGHT) as f64;
    let count = (SAMPLES * SAMPLES) as f64;
    let halves: Vec<(DVec3, f64)> = (0..SAMPLES * SAMPLES)
        .map(|i| {
            let h = ggx_half_vector(
                ((i / SAMPLES) as f64 + 0.5) / SAMPLES as f64,
                ((i % SAMPLES) as f64 + 0.5) / SAMPLES as f64,
                a2,
            );
            let pdf = distribution(h.z, 1.0 - h.z * h.z, a2) / 4.0;
            let lod = (0.5 * (1.0 / (count * pdf.max(1e-12)) / texel_solid).log2() + 1.0).max(0.0);
            (h, lod)
        })
        .collect();
    let rows: Vec<Vec<[f32; 3]>> = std::thread::scope(|s| {
        let workers = std::thread::available_parallelism().map_or(2, |n| n.get()).min(8) as u32;
        let chunk = HEIGHT.div_ceil(workers);
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let halves = &halves;
                s.spawn(move || {
                    let mut out = Vec::new();
                    for y in (w * chunk)..((w + 1) * chunk).min(HEIGHT) {
                        for x in 0..WIDTH {
                            let n = uv_direction((x as f64 + 0.5) / WIDTH as f64, (y as f64 + 0.5) / HEIGHT as f64);
                            let (t, b) = crate::reference::environment::orthonormal(n);
                            let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
                            for &(h, lod) in halves {
                                let h = t * h.x + b * h.y + n * h.z;
                                let l = h * (2.0 * n.dot(h)) - n;
                                let ndl = n.dot(l);
                                if ndl > 0.0 {
                                    sum += sample(pyramid, l, lod) * ndl;
                                    weight += ndl;
                                }
                            }
                            out.push((sum / weight.max(1e-12)).as_vec3().to_array());
                        }
                    }
                    out
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or_default()).collect()
    });
    EnvironmentMap { width: WIDTH, height: HEIGHT, texels: rows.concat() }
}

/// IEEE half of `v`, rounded to nearest even (beyond the range: infinity).
fn half(v: f32) -> u16 {
    let x = v.to_bits();
    let sign = ((x >> 16) & 0x8000) as u16;
    let abs = x & 0x7fff_ffff;
    if abs > 0x7f80_0000 {
        return sign | 0x7e00;
    }
    // At least 65,520: rounds past the largest half.
    if abs >= 0x477f_f000 {
        return sign | 0x7c00;
    }
    // A normal half: the exponent rebiased, the mantissa rounded to 10 bits.
    if abs >= 0x3880_0000 {
        let rounded = abs + 0x0fff + ((abs >> 13) & 1);
        return sign | ((rounded - 0x3800_0000) >> 13) as u16;
    }
    // A subnormal one: whole multiples of 2⁻²⁴.
    sign | (f32::from_bits(abs) * 16_777_216.0).round_ties_even() as u16
}

/// The environment maps the lighting samples (set 0, binding 6), and which environment they
/// hold.
pub struct EnvironmentMaps {
    image: Image,
    pub sampler: Sampler,
    /// The id of the environment held; `None`: black.
    held: Option<u64>,
}

impl EnvironmentMaps {
    /// Black maps (1 × 1 texels).
    pub fn new(device: &Arc<Device>, uploads: &CommandPool) -> GpuResult<Self> {
        let black =
            vec![EnvironmentMap { width: 1, height: 1, texels: vec![[0.0; 3]] }; ENVIRONMENT_LEVELS as usize + 1];
        let image = upload(device, uploads, &black, "no environment")?;
        let sampler = Sampler::equirectangular(device, "environment sampler")?;
        Ok(Self { image, sampler, held: None })
    }

    pub fn view(&self) -> vk::ImageView {
        self.image.view
    }

    /// Whether the maps hold `light` (or black, for `None`).
    pub fn holds(&self, light: Option<&Arc<EnvironmentLight>>) -> bool {
        self.held == light.map(|l| l.id())
    }

    /// Maps holding `light`'s layers.
    pub fn of(device: &Arc<Device>, uploads: &CommandPool, light: &Arc<EnvironmentLight>) -> GpuResult<Self> {
        let made = layers(light);
        let mut maps = Self::new(device, uploads)?;
        maps.image = upload(device, uploads, &made.layers, &format!("environment {}", light.name))?;
        maps.held = Some(light.id());
        Ok(maps)
    }
}

/// An array image of `layers` (one size), uploaded and left for fragment shaders to sample.
fn upload(device: &Arc<Device>, uploads: &CommandPool, layers: &[EnvironmentMap], name: &str) -> GpuResult<Image> {
    let (width, height) = (layers[0].width, layers[0].height);
    let bytes: Vec<u8> = layers
        .iter()
        .flat_map(|l| l.texels.iter())
        .flat_map(|t| [half(t[0]), half(t[1]), half(t[2]), half(1.0)])
        .flat_map(u16::to_le_bytes)
        .collect();
    let mut staging = Buffer::new(
        device,
        &BufferDesc {
            name: "environment staging",
            size: bytes.len() as u64,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    staging.write(0, &bytes)?;
    let desc = ImageDesc {
        name,
        extent: vk::Extent2D { width, height },
        format: FORMAT,
        usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        samples: vk::SampleCountFlags::TYPE_1,
    };
    let image = Image::array(device, &desc, layers.len() as u32)?;
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(layers.len() as u32);
    let (dst, read) = (vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    let to_copy = barrier::Layout { image: image.raw, range, old: vk::ImageLayout::UNDEFINED, new: dst };
    let to_read = barrier::Layout { image: image.raw, range, old: dst, new: read };
    let top = Use::new(vk::PipelineStageFlags::TOP_OF_PIPE, vk::AccessFlags::empty());
    let shaders = Use::new(
        vk::PipelineStageFlags::FRAGMENT_SHADER | vk::PipelineStageFlags::VERTEX_SHADER,
        vk::AccessFlags::SHADER_READ,
    );
    let region = vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(layers.len() as u32),
        )
        .image_extent(vk::Extent3D { width, height, depth: 1 });
    // SAFETY: a fresh command buffer outside any pass; image and staging buffer are live and
    // sized for the copy; the image goes from UNDEFINED to TRANSFER_DST before it and to
    // SHADER_READ_ONLY after it.
    uploads.run_once(|cmd| unsafe {
        barrier::image(&device.raw, cmd, top, Use::TRANSFER_WRITE, to_copy);
        device.raw.cmd_copy_buffer_to_image(cmd, staging.raw, image.raw, dst, &[region]);
        barrier::image(&device.raw, cmd, Use::TRANSFER_WRITE, shaders, to_read);
    })?;
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_round_trip_and_saturate() {
        for v in [0.0f32, 1.0, 0.5, 0.333, 1234.5, 6.0e-5, -2.0] {
            let h = half(v);
            // Back through the half's own fields.
            let (e, m) = (((h >> 10) & 0x1f) as i32, (h & 0x3ff) as f32);
            let back = if e == 0 { m * 2f32.powi(-24) } else { (1.0 + m / 1024.0) * 2f32.powi(e - 15) };
            let back = if h & 0x8000 != 0 { -back } else { back };
            assert!((back - v).abs() <= v.abs() * 1e-3 + 1e-7, "{v}: {back}");
        }
        assert_eq!(half(1e6), 0x7c00, "beyond the range: infinity");
    }

    #[test]
    fn a_uniform_environment_prefilters_and_averages_to_itself() {
        let light = EnvironmentLight::new("grey".into(), EnvironmentMap::from_fn(64, 32, |_| DVec3::splat(0.5)), None);
        let made = compute(&light);
        assert_eq!(made.layers.len(), ENVIRONMENT_LEVELS as usize + 1);
        // The prefiltered layers exactly; the mean radiance within the midpoint rule's error over
        // the 64 × 32 texels' solid angles.
        for (i, layer) in made.layers.iter().enumerate() {
            let tolerance = if i < ENVIRONMENT_LEVELS as usize { 1e-5 } else { 1e-3 };
            for t in &layer.texels {
                assert!((t[0] - 0.5).abs() < tolerance, "layer {i}: {t:?}");
            }
        }
    }
}
