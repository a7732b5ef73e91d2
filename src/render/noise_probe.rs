//! Evaluates the GPU's `perlin_noise` / `turbulence` (shaders-glsl/include/noise.glsl) at given
//! points with a compute shader, so tests and the bench can compare it with the f64 reference.

use super::bindings::noise_table;
use crate::gpu::barrier::{self, Use};
use crate::gpu::command::CommandPool;
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::pipeline::{Pipeline, PipelineLayout, ShaderModule};
use crate::gpu::{shaders, Buffer, BufferDesc, Device, GpuResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Noise (octaves = 0) or turbulence (octaves >= 1) at each point, as the GPU computes it.
pub fn evaluate(device: &Arc<Device>, points: &[[f32; 3]], octaves: u32) -> GpuResult<Vec<f32>> {
    use vk::DescriptorType as T;
    let n = points.len().max(1);
    let mut input = Buffer::new(
        device,
        &BufferDesc {
            name: "noise points",
            size: (n * 16) as u64,
            usage: vk::BufferUsageFlags::STORAGE_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    let packed: Vec<[f32; 4]> = points.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
    input.write(0, bytemuck::cast_slice(&packed))?;
    let output = Buffer::new(
        device,
        &BufferDesc {
            name: "noise values",
            size: (n * 4) as u64,
            usage: vk::BufferUsageFlags::STORAGE_BUFFER,
            location: MemoryLocation::GpuToCpu,
        },
    )?;
    let table = noise_table(device)?;
    let stage = vk::ShaderStageFlags::COMPUTE;
    let layout = DescriptorSetLayout::new(
        device,
        "noise probe",
        &[(T::STORAGE_BUFFER, stage), (T::STORAGE_BUFFER, stage), (T::UNIFORM_BUFFER, stage)],
    )?;
    let pool = DescriptorPool::new(
        device,
        "noise probe",
        1,
        &[
            vk::DescriptorPoolSize { ty: T::STORAGE_BUFFER, descriptor_count: 2 },
            vk::DescriptorPoolSize { ty: T::UNIFORM_BUFFER, descriptor_count: 1 },
        ],
    )?;
    let set = pool.allocate(&layout)?;
    // SAFETY: a fresh set no command buffer has used; the buffers outlive the dispatch below.
    unsafe {
        descriptor::write_buffer(device, set, 0, T::STORAGE_BUFFER, input.raw, input.size);
        descriptor::write_buffer(device, set, 1, T::STORAGE_BUFFER, output.raw, output.size);
        descriptor::write_buffer(device, set, 2, T::UNIFORM_BUFFER, table.raw, table.size);
    }
    let pipeline_layout = PipelineLayout::new(device, "noise probe", &[layout.raw], 16)?;
    let module = ShaderModule::new(device, "noise.comp", shaders::NOISE_COMP)?;
    let pipeline = Pipeline::compute(device, vk::PipelineCache::null(), "noise probe", &module, pipeline_layout.raw)?;
    let commands = CommandPool::new(device, "noise probe")?;
    let push = [points.len() as u32, octaves, 0, 0];
    commands.run_once(|cmd| {
        // SAFETY: `cmd` is recording; every bound object lives until run_once has waited.
        unsafe {
            let d = &device.raw;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, pipeline_layout.raw, 0, &[set], &[]);
            d.cmd_push_constants(
                cmd,
                pipeline_layout.raw,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE,
                0,
                bytemuck::bytes_of(&push),
            );
            d.cmd_dispatch(cmd, (points.len() as u32).div_ceil(64), 1, 1);
            // Orders the shader's writes before the host reads the results.
            barrier::memory(d, cmd, Use::COMPUTE_WRITE, Use::HOST_READ);
        }
    })?;
    let bytes = output.mapped()?;
    Ok(bytes[..points.len() * 4].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}
