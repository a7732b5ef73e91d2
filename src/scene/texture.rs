//! Image textures of materials (MTL `map_Kd`, glTF's base colour, metallic-roughness, normal,
//! occlusion and emissive textures): decoded PNG or JPEG texels as the file holds them, with
//! how they are sampled, shared between the meshes and materials that use them. The GPU
//! samples them with mipmaps (`render/textures.rs`); the reference samples the same texels
//! (`reference::texture`).

use crate::image::RgbaImage;
use std::path::PathBuf;
use std::sync::Arc;

/// Largest side of a texture (the GPU's 2D image limit is at least 4096; 8192 on lavapipe).
pub const MAX_TEXTURE_SIDE: u32 = 8192;
/// A texture file's largest size on disk.
pub const MAX_TEXTURE_BYTES: u64 = 64 << 20;
/// The most memory a scene's decoded textures may take on the GPU (RGBA8 with full mip
/// chains); a texture past it is left out, named.
pub const MAX_TEXTURE_MEMORY: u64 = 1 << 30;

/// The GPU bytes of `image` with its full mip chain (a third more than its level 0).
pub fn gpu_bytes(image: &RgbaImage) -> u64 {
    image.width as u64 * image.height as u64 * 4 * 4 / 3
}

/// Whether `image` fits beside textures taking `used` bytes within `budget`; else why not.
pub fn check_budget(used: u64, image: &RgbaImage, budget: u64) -> Result<(), String> {
    let total = used + gpu_bytes(image);
    if total > budget {
        return Err(format!(
            "left out: the scene's textures would take {} MiB on the GPU, past illum's budget of {} MiB",
            total >> 20,
            budget >> 20
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_budget_counts_mip_chains_and_says_what_it_would_take() {
        let image = crate::image::RgbaImage { width: 1024, height: 1024, data: Vec::new() };
        assert_eq!(super::gpu_bytes(&image), 1024 * 1024 * 4 * 4 / 3);
        assert!(super::check_budget(0, &image, 8 << 20).is_ok());
        let why = super::check_budget(4 << 20, &image, 8 << 20).unwrap_err();
        assert!(why.contains("would take 9 MiB") && why.contains("budget of 8 MiB"), "{why}");
    }
}

#[derive(Debug)]
pub struct TextureData {
    /// The file it was read from (messages, hot reload).
    pub path: PathBuf,
    pub image: RgbaImage,
    /// How its texels are read: colour (sRGB-decoded) or data, and its sampler.
    pub sampling: Sampling,
    /// Unique per texture read, for the GPU's texture cache (like `MeshData::id`).
    id: u64,
}

/// How a texture coordinate outside [0, 1] is brought back (glTF 2.0 §5.26, `wrapS`/`wrapT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// How a texture is sampled: its texels' encoding and the sampler glTF's `samplers` name
/// (§3.8.4: without one, repeat with the implementation's filtering — trilinear here).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampling {
    /// Colour (base colour, emissive: sRGB-encoded, decoded before filtering) or data
    /// (metallic-roughness, normal, occlusion: the values as stored).
    pub srgb: bool,
    /// `[u, v]`.
    pub wrap: [Wrap; 2],
    /// Nearest texel when magnified, else bilinear.
    pub mag_nearest: bool,
    /// Nearest texel within a mip level when minified, else bilinear.
    pub min_nearest: bool,
    /// Between mip levels: `None` samples the full-resolution level only; `Some(false)` the
    /// nearest level, `Some(true)` blends the two nearest.
    pub mipmaps: Option<bool>,
}

impl Default for Sampling {
    fn default() -> Self {
        Self { srgb: true, wrap: [Wrap::Repeat; 2], mag_nearest: false, min_nearest: false, mipmaps: Some(true) }
    }
}

impl TextureData {
    pub fn new(path: PathBuf, image: RgbaImage) -> Arc<Self> {
        Self::sampled(path, image, Sampling::default())
    }

    pub fn sampled(path: PathBuf, image: RgbaImage, sampling: Sampling) -> Arc<Self> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Arc::new(Self { path, image, sampling, id })
    }

    pub fn id(&self) -> u64 {
        self.id
    }

    /// Reads the PNG or JPEG at `path` through `crate::files` (regular file, bounded) and
    /// decodes it.
    pub fn load(path: PathBuf) -> Result<Arc<Self>, String> {
        let bytes = crate::files::read_bytes(&path, MAX_TEXTURE_BYTES).map_err(|e| e.to_string())?;
        let image = crate::image::decode_image(&bytes, &path.display().to_string(), MAX_TEXTURE_SIDE)?;
        Ok(Self::new(path, image))
    }
}
