//! Image textures of materials (MTL `map_Kd`, glTF base colour textures): decoded PNG or JPEG texels, sRGB-encoded as the file
//! holds them, shared between the meshes and materials that use them. The GPU samples them
//! with mipmaps (`render/textures.rs`); the reference samples the same texels
//! (`reference::shading::sample_texture`).

use crate::image::RgbaImage;
use std::path::PathBuf;
use std::sync::Arc;

/// Largest side of a texture (the GPU's 2D image limit is at least 4096; 8192 on lavapipe).
pub const MAX_TEXTURE_SIDE: u32 = 8192;
/// A texture file's largest size on disk.
pub const MAX_TEXTURE_BYTES: u64 = 64 << 20;

#[derive(Debug)]
pub struct TextureData {
    /// The file it was read from (messages, hot reload).
    pub path: PathBuf,
    pub image: RgbaImage,
    /// Unique per texture read, for the GPU's texture cache (like `MeshData::id`).
    id: u64,
}

impl TextureData {
    pub fn new(path: PathBuf, image: RgbaImage) -> Arc<Self> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Arc::new(Self { path, image, id })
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
