//! The pipeline cache, kept between runs: a `VkPipelineCache` seeded from a file under the
//! XDG cache folder and written back, atomically, when the program is done with it. The file
//! is keyed by driver and build (vendor, device, driver version, the cache UUID, illum's
//! version and its SPIR-V) and carries a checksum; a file for another driver or build, or a
//! damaged one, is ignored with a message and replaced. The driver validates the data too.

use super::{shaders, Device, GpuResult, VkContext};
use ash::vk;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"ILLUMPC1";
/// Bytes of a cache file before the driver's data: magic, key, payload length, payload checksum.
pub const HEADER: usize = 32;
/// A larger file is not a pipeline cache of ours.
const LIMIT: u64 = 256 << 20;

/// Where the cache lives: `ILLUM_PIPELINE_CACHE` (a path, or `off`), else
/// `$XDG_CACHE_HOME/illum/pipelines.bin`, else `$HOME/.cache/illum/pipelines.bin`.
pub fn default_path() -> Option<PathBuf> {
    if let Some(v) = std::env::var_os("ILLUM_PIPELINE_CACHE") {
        return (v != "off" && !v.is_empty()).then(|| PathBuf::from(v));
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty() && Path::new(v).is_absolute())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").filter(|v| !v.is_empty()).map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("illum").join("pipelines.bin"))
}

/// FNV-1a, 64 bit: enough to tell a damaged or foreign file from ours.
fn fnv(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// What the file must have been written by: this driver and this build.
fn key(p: &vk::PhysicalDeviceProperties) -> u64 {
    let ids = [p.vendor_id, p.device_id, p.driver_version].map(u32::to_le_bytes).concat();
    let mut parts: Vec<&[u8]> = vec![env!("CARGO_PKG_VERSION").as_bytes(), &ids, &p.pipeline_cache_uuid];
    parts.extend(shaders::ALL.iter().copied());
    fnv(&parts)
}

/// The payload of a cache file, or why it cannot be used.
fn payload<'a>(bytes: &'a [u8], p: &vk::PhysicalDeviceProperties) -> Result<&'a [u8], String> {
    let word = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap_or([0; 8]));
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return Err("not an illum pipeline cache".into());
    }
    if word(8) != key(p) {
        return Err("written by another driver or build".into());
    }
    let data = &bytes[HEADER..];
    if word(16) != data.len() as u64 || word(24) != fnv(&[data]) {
        return Err("damaged (length or checksum)".into());
    }
    // The driver's own header (VkPipelineCacheHeaderVersionOne), checked before it is handed over.
    let u32_at = |i: usize| data.get(i..i + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let ok = u32_at(0).is_some_and(|n| n >= 32)
        && u32_at(4) == Some(vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32)
        && u32_at(8) == Some(p.vendor_id)
        && u32_at(12) == Some(p.device_id)
        && data.get(16..32) == Some(&p.pipeline_cache_uuid[..]);
    if !ok {
        return Err("its Vulkan header is not this device's".into());
    }
    Ok(data)
}

/// How the cache started.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seed {
    /// No file (first run) or caching off.
    Empty,
    /// Seeded with this many bytes from the file.
    Loaded(usize),
    /// The file was unusable (why); the cache started empty and the file will be replaced.
    Ignored(String),
}

pub struct PipelineCache {
    pub raw: vk::PipelineCache,
    pub seed: Seed,
    path: Option<PathBuf>,
    device: Arc<Device>,
}

impl PipelineCache {
    /// An empty cache that is never written (tests, tools).
    pub fn new(device: &Arc<Device>) -> GpuResult<Self> {
        Self::create(device, &[], Seed::Empty, None)
    }

    /// A cache seeded from `path` when it holds a valid cache of this driver and build, and
    /// written back there when dropped.
    pub fn persistent(device: &Arc<Device>, path: PathBuf) -> GpuResult<Self> {
        let (bytes, seed) = match crate::files::read_bytes(&path, LIMIT) {
            Ok(bytes) => match payload(&bytes, &device.properties) {
                Ok(data) => (data.to_vec(), Seed::Loaded(data.len())),
                Err(why) => (Vec::new(), Seed::Ignored(why)),
            },
            Err(e) if matches!(e.kind, crate::files::LoadErrorKind::Io(_)) && !path.exists() => {
                (Vec::new(), Seed::Empty)
            }
            Err(e) => (Vec::new(), Seed::Ignored(e.to_string())),
        };
        if let Seed::Ignored(why) = &seed {
            eprintln!("pipeline cache {}: ignored ({why}); starting empty", path.display());
        }
        Self::create(device, &bytes, seed, Some(path))
    }

    fn create(device: &Arc<Device>, data: &[u8], seed: Seed, path: Option<PathBuf>) -> GpuResult<Self> {
        let info = vk::PipelineCacheCreateInfo::default().initial_data(data);
        // SAFETY: valid create info (the data passed the header checks; the driver checks it
        // again and ignores what it does not accept); destroyed in Drop.
        let raw = unsafe { device.raw.create_pipeline_cache(&info, None) }.ctx("vkCreatePipelineCache")?;
        Ok(Self { raw, seed, path, device: device.clone() })
    }

    /// Writes the cache's data to its file (atomically); `Ok(None)` for a cache without one.
    pub fn save(&self) -> Result<Option<usize>, String> {
        let Some(path) = &self.path else { return Ok(None) };
        // SAFETY: the cache is valid; no pipeline is being created with it (&self, one thread).
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }
            .map_err(|e| format!("vkGetPipelineCacheData: {e}"))?;
        let mut file = Vec::with_capacity(HEADER + data.len());
        file.extend_from_slice(MAGIC);
        for word in [key(&self.device.properties), data.len() as u64, fnv(&[&data])] {
            file.extend_from_slice(&word.to_le_bytes());
        }
        file.extend_from_slice(&data);
        crate::files::write_atomic(path, &file)?;
        Ok(Some(data.len()))
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        if let Err(e) = self.save() {
            eprintln!("pipeline cache not saved: {e}");
        }
        // SAFETY: no pipeline creation is in progress.
        unsafe { self.device.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foreign_and_damaged_files_are_refused() {
        let p = vk::PhysicalDeviceProperties::default();
        assert!(payload(b"short", &p).unwrap_err().contains("not an illum"));
        let mut other = MAGIC.to_vec();
        other.extend_from_slice(&(key(&p) ^ 1).to_le_bytes());
        other.extend_from_slice(&[0; 16]);
        assert!(payload(&other, &p).unwrap_err().contains("another driver"));
        let mut damaged = MAGIC.to_vec();
        damaged.extend_from_slice(&key(&p).to_le_bytes());
        damaged.extend_from_slice(&4u64.to_le_bytes());
        damaged.extend_from_slice(&fnv(&[b"abcd"]).to_le_bytes());
        damaged.extend_from_slice(b"abce");
        assert!(payload(&damaged, &p).unwrap_err().contains("damaged"));
    }
}
