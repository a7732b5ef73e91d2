//! GPU meshes: vertex and index buffers in device-local memory, uploaded once through a
//! staging buffer and cached by [`MeshKey`]. A loaded mesh no frame has drawn for a whole
//! round of frames in flight is freed (a hot reload's old versions).

use super::frame_data::MeshKey;
use crate::gpu::barrier::{self, Use};
use crate::gpu::command::CommandPool;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, GpuResult};
use crate::scene::mesh::{self, MeshData};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

pub struct GpuMesh {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
    /// Surface attributes (vertex binding 1: [`SurfaceVertex`]), for meshes with texture
    /// coordinates or colours.
    pub surface: Option<Buffer>,
}

#[derive(Default)]
pub struct MeshCache {
    /// Each mesh with the last frame that drew it.
    meshes: HashMap<MeshKey, (GpuMesh, u64)>,
    /// The frame being prepared (`begin_frame`).
    frame: u64,
}

impl MeshCache {
    pub fn get(&self, key: &MeshKey) -> Option<&GpuMesh> {
        self.meshes.get(key).map(|(mesh, _)| mesh)
    }

    /// Starts frame `frame` (numbered from 1), whose begin waited for every frame up to
    /// `frame - FRAMES_IN_FLIGHT`: loaded meshes last drawn by one of those are freed (a
    /// scene replaced by a hot reload no longer names them). Generated shapes stay: their
    /// keys are few, and the level of detail returns to them.
    pub fn begin_frame(&mut self, frame: u64) {
        self.frame = frame;
        let done = frame.saturating_sub(crate::gpu::frame::FRAMES_IN_FLIGHT as u64);
        self.meshes.retain(|key, (_, last)| !matches!(key, MeshKey::Loaded(_)) || *last > done);
    }

    /// Meshes resident on the GPU.
    pub fn len(&self) -> usize {
        self.meshes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.meshes.is_empty()
    }

    /// Makes sure `key` is resident, generating and uploading it when missing.
    pub fn ensure(
        &mut self,
        device: &Arc<Device>,
        pool: &CommandPool,
        key: MeshKey,
        loaded: &[MeshData],
    ) -> GpuResult<()> {
        if let Some((_, last)) = self.meshes.get_mut(&key) {
            *last = self.frame;
            return Ok(());
        }
        let data = match key {
            MeshKey::Sphere { slices, stacks } => mesh::uv_sphere(1.0, slices, stacks),
            MeshKey::Plane => mesh::plane(1.0),
            MeshKey::Cube => mesh::cube(1.0),
            MeshKey::Loaded(id) => (loaded.iter().find(|m| m.id() == id).cloned())
                .ok_or_else(|| GpuError::Setup(format!("mesh {id} is not in the scene")))?,
        };
        let gpu = upload(device, pool, &data, &format!("{key:?}"))?;
        self.meshes.insert(key, (gpu, self.frame));
        Ok(())
    }
}

/// One vertex's surface attributes as vertex binding 1 holds them
/// (`gpu::pipeline::SURFACE_VERTEX_STRIDE`): texture coordinates, the colour, the second
/// coordinates and the tangent.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfaceVertex {
    pub uv: [f32; 2],
    /// Linear RGBA, 8 bits a channel (UNORM).
    pub color: [u8; 4],
    pub uv2: [f32; 2],
    /// xyz and the bitangent's sign (`MeshData::tangents`); zero: none.
    pub tangent: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<SurfaceVertex>() == crate::gpu::pipeline::SURFACE_VERTEX_STRIDE as usize);

/// A mesh's surface attributes, where it has texture coordinates or colours (what it lacks:
/// zero coordinates and tangents, white).
pub fn surface_vertices(data: &MeshData) -> Vec<SurfaceVertex> {
    if data.uvs.is_empty() && data.colors.is_empty() {
        return Vec::new();
    }
    (0..data.vertices.len())
        .map(|i| SurfaceVertex {
            uv: data.uvs.get(i).copied().unwrap_or_default(),
            color: data.colors.get(i).copied().unwrap_or([255; 4]),
            uv2: data.uvs2.get(i).copied().unwrap_or_default(),
            tangent: data.tangents.get(i).copied().unwrap_or_default(),
        })
        .collect()
}

pub fn upload(device: &Arc<Device>, pool: &CommandPool, data: &MeshData, name: &str) -> GpuResult<GpuMesh> {
    let vbytes: &[u8] = bytemuck::cast_slice(&data.vertices);
    let ibytes: &[u8] = bytemuck::cast_slice(&data.indices);
    let surface_vertices = surface_vertices(data);
    let tbytes: &[u8] = bytemuck::cast_slice(&surface_vertices);
    let mut staging = Buffer::new(
        device,
        &BufferDesc {
            name: "mesh staging",
            size: (vbytes.len() + ibytes.len() + tbytes.len()) as u64,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    staging.write(0, vbytes)?;
    staging.write(vbytes.len(), ibytes)?;
    staging.write(vbytes.len() + ibytes.len(), tbytes)?;
    // Device-local, filled by the copies below.
    let local = |what: &str, size: usize, usage: vk::BufferUsageFlags| {
        let usage = usage | vk::BufferUsageFlags::TRANSFER_DST;
        let name = format!("{name} {what}");
        Buffer::new(device, &BufferDesc { name: &name, size: size as u64, usage, location: MemoryLocation::GpuOnly })
    };
    let surface = match tbytes.is_empty() {
        true => None,
        false => Some(local("surface attributes", tbytes.len(), vk::BufferUsageFlags::VERTEX_BUFFER)?),
    };
    let vertices = local("vertices", vbytes.len(), vk::BufferUsageFlags::VERTEX_BUFFER)?;
    let indices = local("indices", ibytes.len(), vk::BufferUsageFlags::INDEX_BUFFER)?;
    pool.run_once(|cmd| {
        // SAFETY: `cmd` is recording; the buffers are live and large enough.
        unsafe {
            device.raw.cmd_copy_buffer(
                cmd,
                staging.raw,
                vertices.raw,
                &[vk::BufferCopy { src_offset: 0, dst_offset: 0, size: vbytes.len() as u64 }],
            );
            device.raw.cmd_copy_buffer(
                cmd,
                staging.raw,
                indices.raw,
                &[vk::BufferCopy { src_offset: vbytes.len() as u64, dst_offset: 0, size: ibytes.len() as u64 }],
            );
            if let Some(surface) = &surface {
                let src_offset = (vbytes.len() + ibytes.len()) as u64;
                let region = vk::BufferCopy { src_offset, dst_offset: 0, size: tbytes.len() as u64 };
                device.raw.cmd_copy_buffer(cmd, staging.raw, surface.raw, &[region]);
            }
            // Orders the copies before every later vertex and index fetch from these buffers.
            let fetch = vk::AccessFlags::VERTEX_ATTRIBUTE_READ | vk::AccessFlags::INDEX_READ;
            let vertex_input = Use::new(vk::PipelineStageFlags::VERTEX_INPUT, fetch);
            barrier::memory(&device.raw, cmd, Use::TRANSFER_WRITE, vertex_input);
        }
    })?;
    Ok(GpuMesh { vertices, indices, index_count: data.indices.len() as u32, surface })
}
