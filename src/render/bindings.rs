//! What the shaders bind: the descriptor set layouts and pipeline layouts, the per-frame-slot
//! uniform buffers (frame, materials, per-node blocks at dynamic offsets) with their growth
//! and upload, Perlin's permutation table, and the sets that point at the G-buffer targets.

use super::frame_data::{FrameData, NodeBlocks};
use super::pipelines;
use super::targets::Targets;
use super::uniforms::{FrameUniform, MaterialsUniform, NodeUniform};
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::pipeline::PipelineLayout;
use crate::gpu::sampler::Sampler;
use crate::gpu::{Buffer, BufferDesc, Device, GpuError, GpuResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Push constants of every pipeline: the view index (a uvec4, for std430 alignment).
pub const PUSH_BYTES: u32 = 16;

/// Node blocks each frame slot holds before its first growth.
const INITIAL_NODES: usize = 64;

/// Set 0 (globals) is shared by every pipeline; set 1 is per pipeline kind.
pub struct Layouts {
    globals: DescriptorSetLayout,
    node: DescriptorSetLayout,
    inputs: DescriptorSetLayout,
    post: DescriptorSetLayout,
    /// Set 1 of the particle splat, impostors and resolve (`render/particles.rs`).
    pub particle_set: DescriptorSetLayout,
    /// Set 2 of the geometry pipelines: the image textures (`render/textures.rs`).
    pub textures: DescriptorSetLayout,
    /// Set 3 of the mesh edge pipelines: the frame's kept edges (`render/edge_stream.rs`).
    pub edges: DescriptorSetLayout,
    pub geometry: PipelineLayout,
    pub shade: PipelineLayout,
    pub post_pipeline: PipelineLayout,
    pub particles: PipelineLayout,
    /// Mesh anti-aliasing's edges: the post samplers, the node blocks (set 2), a mesh's edges
    /// (set 3).
    pub mesh_edges: PipelineLayout,
}

impl Layouts {
    fn new(device: &Arc<Device>) -> GpuResult<Self> {
        use vk::DescriptorType as T;
        use vk::ShaderStageFlags as St;
        let vf = St::VERTEX | St::FRAGMENT;
        // The particle splat (a compute shader) reads the frame block too.
        let ubo = (T::UNIFORM_BUFFER, vf | St::COMPUTE);
        // The lights and their tile lists (render/light_tiles.rs), for the stages that light.
        let ssbo = (T::STORAGE_BUFFER, vf);
        // The shadow maps (render/shadow_maps.rs).
        let maps = (T::COMBINED_IMAGE_SAMPLER, vf);
        // The environment's maps (render/environment.rs).
        let environment = (T::COMBINED_IMAGE_SAMPLER, vf);
        let globals = DescriptorSetLayout::new(
            device,
            "globals (frame, materials, noise, lights, light lists, shadow maps, environment)",
            &[ubo, ubo, ubo, ssbo, ssbo, maps, environment],
        )?;
        let node = DescriptorSetLayout::new(device, "per-node blocks", &[(T::STORAGE_BUFFER, vf)])?;
        let inputs = DescriptorSetLayout::new(device, "G-buffer inputs", &[(T::INPUT_ATTACHMENT, St::FRAGMENT); 3])?;
        let post =
            DescriptorSetLayout::new(device, "post-process samplers", &[(T::COMBINED_IMAGE_SAMPLER, St::FRAGMENT); 2])?;
        // Slots, draw block, and the splat's nearest-particle words, lists and indirect draws
        // (render/particles.rs), shared by the splat, the impostors and the resolve.
        let all = vf | St::COMPUTE;
        let particle_set = DescriptorSetLayout::new(
            device,
            "particle drawing",
            &[
                (T::STORAGE_BUFFER, all),
                (T::UNIFORM_BUFFER, all),
                (T::STORAGE_BUFFER, St::FRAGMENT | St::COMPUTE),
                (T::STORAGE_BUFFER, St::VERTEX | St::COMPUTE),
                (T::STORAGE_BUFFER, St::COMPUTE),
            ],
        )?;
        let textures = DescriptorSetLayout::with_counts(
            device,
            "image textures",
            &[(T::COMBINED_IMAGE_SAMPLER, St::FRAGMENT, crate::shader_interface::MAX_TEXTURES as u32)],
        )?;
        let geometry =
            PipelineLayout::new(device, "geometry layout", &[globals.raw, node.raw, textures.raw], PUSH_BYTES)?;
        let particles =
            PipelineLayout::new(device, "particle impostor layout", &[globals.raw, particle_set.raw], PUSH_BYTES)?;
        let shade = PipelineLayout::new(device, "shading layout", &[globals.raw, inputs.raw], PUSH_BYTES)?;
        let post_pipeline = PipelineLayout::new(device, "post layout", &[globals.raw, post.raw], PUSH_BYTES)?;
        let edges = DescriptorSetLayout::new(device, "mesh edges", &[(T::STORAGE_BUFFER, St::VERTEX)])?;
        let sets = [globals.raw, post.raw, node.raw, edges.raw];
        let mesh_edges = PipelineLayout::new(device, "mesh edge layout", &sets, PUSH_BYTES)?;
        Ok(Self {
            globals,
            node,
            inputs,
            post,
            particle_set,
            textures,
            edges,
            geometry,
            shade,
            post_pipeline,
            particles,
            mesh_edges,
        })
    }

    pub fn pipeline_layouts(&self) -> pipelines::Layouts {
        pipelines::Layouts {
            geometry: self.geometry.raw,
            shade: self.shade.raw,
            post: self.post_pipeline.raw,
            particles: self.particles.raw,
            mesh_edges: self.mesh_edges.raw,
        }
    }
}

/// One frame slot's uniform buffers and the sets pointing at them.
struct SlotUniforms {
    frame: Buffer,
    materials: Buffer,
    nodes: Buffer,
    node_capacity: usize,
    /// Every light and the tiles' lists (globals bindings 3 and 4), where the frame culls.
    lights: super::light_buffers::LightBuffers,
    globals_set: vk::DescriptorSet,
    node_set: vk::DescriptorSet,
}

pub struct Bindings {
    // Field order is drop order; the pool frees every set.
    slots: Vec<SlotUniforms>,
    /// Input attachments of the shading subpass (base colour, surface).
    pub input_set: vk::DescriptorSet,
    /// Samplers of the post pass (HDR, surface).
    pub post_set: vk::DescriptorSet,
    /// The same layout for the edge pass after a direct frame (the output's copy, surface).
    pub edge_set: vk::DescriptorSet,
    /// Perlin's permutation; constant, so one buffer serves every slot.
    pub noise: Buffer,
    /// Each slot's kept mesh edges.
    pub edge_stream: super::edge_stream::EdgeStream,
    sampler: Sampler,
    _pool: DescriptorPool,
    pub layouts: Layouts,
    device: Arc<Device>,
}

impl Bindings {
    pub fn new(device: &Arc<Device>, targets: &Targets) -> GpuResult<Self> {
        let layouts = Layouts::new(device)?;
        let slots_n = FRAMES_IN_FLIGHT as u32;
        let size = |ty, descriptor_count| vk::DescriptorPoolSize { ty, descriptor_count };
        let sizes = [
            size(vk::DescriptorType::UNIFORM_BUFFER, 3 * slots_n),
            size(vk::DescriptorType::STORAGE_BUFFER, 3 * slots_n),
            size(vk::DescriptorType::INPUT_ATTACHMENT, 3),
            size(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 4 + 2 * slots_n),
        ];
        let pool = DescriptorPool::new(device, "renderer descriptors", 2 * slots_n + 3, &sizes)?;
        let noise = noise_table(device)?;
        let slots = (0..FRAMES_IN_FLIGHT)
            .map(|i| SlotUniforms::new(device, &pool, &layouts, &noise, i))
            .collect::<GpuResult<Vec<_>>>()?;
        let sampler = Sampler::nearest(device, "post-process nearest sampler")?;
        let input_set = pool.allocate(&layouts.inputs)?;
        let post_set = pool.allocate(&layouts.post)?;
        let edge_set = pool.allocate(&layouts.post)?;
        let edge_stream = super::edge_stream::EdgeStream::new(device, &layouts.edges)?;
        let bindings = Self {
            slots,
            input_set,
            post_set,
            edge_set,
            noise,
            edge_stream,
            sampler,
            _pool: pool,
            layouts,
            device: device.clone(),
        };
        // SAFETY: the sets were just allocated; no command buffer has used them.
        unsafe { bindings.write_targets(targets) };
        Ok(bindings)
    }

    /// The globals set (frame, materials, noise, lights, light lists) of frame slot `slot`.
    pub fn globals_set(&self, slot: usize) -> vk::DescriptorSet {
        self.slots[slot].globals_set
    }

    /// The per-node set of frame slot `slot`, bound with [`node_offset`](Self::node_offset).
    pub fn node_set(&self, slot: usize) -> vk::DescriptorSet {
        self.slots[slot].node_set
    }

    /// Points every slot's globals set at `maps` (binding 5).
    /// # Safety
    /// No frame may be pending; `maps` must outlive every later frame that samples it.
    pub unsafe fn write_shadow_maps(&self, maps: &super::shadow_maps::ShadowMaps) {
        let (layout, ty) =
            (vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        for s in &self.slots {
            // SAFETY: guaranteed by the caller.
            unsafe {
                descriptor::write_image(&self.device, s.globals_set, 5, ty, maps.view(), layout, maps.sampler.raw)
            };
        }
    }

    /// Points every slot's globals set at `maps` (binding 6).
    /// # Safety
    /// No frame may be pending; `maps` must outlive every later frame that samples it.
    pub unsafe fn write_environment(&self, maps: &super::environment::EnvironmentMaps) {
        let (layout, ty) = (vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        for s in &self.slots {
            // SAFETY: guaranteed by the caller.
            unsafe {
                descriptor::write_image(&self.device, s.globals_set, 6, ty, maps.view(), layout, maps.sampler.raw)
            };
        }
    }

    /// Points the input-attachment and sampler sets at `targets`.
    ///
    /// # Safety
    /// No frame may be pending (every slot's fence has signalled): the sets are shared by all.
    pub unsafe fn write_targets(&self, targets: &Targets) {
        use vk::DescriptorType as T;
        let read = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        let (albedo, surface) = (targets.albedo.view, targets.surface.view);
        // The shading subpass reads the G-buffer's own surface: the 4-sample one with MSAA.
        let input_surface = targets.surface_ms.as_ref().map_or(surface, |s| s.view);
        // SAFETY: guaranteed by the caller; the views live as long as `targets`, which the
        // renderer replaces only together with a new call of this function.
        unsafe {
            for (i, view) in [albedo, input_surface, targets.material.view].into_iter().enumerate() {
                descriptor::write_image(
                    &self.device,
                    self.input_set,
                    i as u32,
                    T::INPUT_ATTACHMENT,
                    view,
                    read,
                    vk::Sampler::null(),
                );
            }
            // Without an HDR target (an output copy) no frame binds the post set (the edge
            // set): it stays as it was.
            let hdr = targets.hdr.as_ref().map(|h| h.view);
            let copy = targets.edge_source.as_ref().map(|c| c.view);
            for (set, source) in [(self.post_set, hdr), (self.edge_set, copy)] {
                for (i, view) in source.into_iter().flat_map(|h| [h, surface]).enumerate() {
                    let sampler = self.sampler.raw;
                    descriptor::write_image(
                        &self.device,
                        set,
                        i as u32,
                        T::COMBINED_IMAGE_SAMPLER,
                        view,
                        read,
                        sampler,
                    );
                }
            }
        }
    }

    /// Writes the frame's uniforms into slot `slot`'s buffers, growing the node buffer to fit.
    ///
    /// # Safety
    /// Slot `slot`'s fence must have signalled (`Frames::begin`), so no pending command buffer
    /// reads its buffers or its node set.
    pub unsafe fn upload(&mut self, slot: usize, data: &FrameData) -> GpuResult<()> {
        let res = &mut self.slots[slot];
        if data.draws.len() > res.node_capacity && matches!(data.nodes, NodeBlocks::Owned(_)) {
            // SAFETY: guaranteed by the caller.
            unsafe { res.grow_nodes(&self.device, slot, data.draws.len())? };
        }
        res.frame.write(0, bytemuck::bytes_of(&data.frame))?;
        // SAFETY: guaranteed by the caller.
        unsafe { self.edge_stream.upload(slot, &data.edges.records)? };
        res.materials.write(0, bytemuck::bytes_of(&*data.materials))?;
        if data.lights.tiled {
            // SAFETY: guaranteed by the caller.
            unsafe { res.lights.write(&self.device, (slot, res.globals_set), &data.light_tiles)? };
        }
        // Draw i's block is element i of the array (its instance index), packed.
        match &data.nodes {
            NodeBlocks::Owned(blocks) => res.nodes.write(0, bytemuck::cast_slice(blocks))?,
            // Written there by the build (`node_blocks`), which had room for them.
            NodeBlocks::InPlace { slot: s, count } if *s == slot && *count <= res.node_capacity => {}
            NodeBlocks::InPlace { slot: s, .. } => {
                return Err(GpuError::Setup(format!(
                    "frame built into slot {s}'s node blocks, rendered in slot {slot}"
                )))
            }
        }
        Ok(())
    }

    /// Slot `slot`'s node buffer as blocks, with room for at least `count` (grown to fit), for
    /// the frame's build to write into (`frame_data::build_into`); `None` where the mapping is
    /// not aligned for them (the build then keeps its own, and `upload` copies them).
    ///
    /// # Safety
    /// As [`upload`](Self::upload): slot `slot`'s fence must have signalled.
    pub unsafe fn node_blocks(&mut self, slot: usize, count: usize) -> GpuResult<Option<&mut [NodeUniform]>> {
        let res = &mut self.slots[slot];
        if count > res.node_capacity {
            // SAFETY: guaranteed by the caller.
            unsafe { res.grow_nodes(&self.device, slot, count)? };
        }
        let capacity = res.node_capacity;
        let bytes = res.nodes.mapped_mut()?;
        let len = (capacity * std::mem::size_of::<NodeUniform>()).min(bytes.len());
        Ok(bytemuck::try_cast_slice_mut(&mut bytes[..len]).ok())
    }
}

impl SlotUniforms {
    /// Replaces the node buffer by one with room for `count` blocks (the next power of two).
    ///
    /// # Safety
    /// The slot's fence must have signalled: only its finished frames used the old buffer,
    /// which is dropped here, and its node set.
    unsafe fn grow_nodes(&mut self, device: &Arc<Device>, slot: usize, count: usize) -> GpuResult<()> {
        let capacity = count.next_power_of_two();
        self.nodes = node_buffer(device, slot, capacity)?;
        self.node_capacity = capacity;
        // SAFETY: guaranteed by the caller; the set now points at the buffer it holds.
        unsafe {
            descriptor::write_buffer(
                device,
                self.node_set,
                0,
                vk::DescriptorType::STORAGE_BUFFER,
                self.nodes.raw,
                vk::WHOLE_SIZE,
            )
        };
        Ok(())
    }

    fn new(
        device: &Arc<Device>,
        pool: &DescriptorPool,
        layouts: &Layouts,
        noise: &Buffer,
        slot: usize,
    ) -> GpuResult<Self> {
        let ubo = |name: String, size: usize| {
            let usage = vk::BufferUsageFlags::UNIFORM_BUFFER;
            Buffer::new(
                device,
                &BufferDesc { name: &name, size: size as u64, usage, location: MemoryLocation::CpuToGpu },
            )
        };
        let frame = ubo(format!("frame {slot} uniforms"), std::mem::size_of::<FrameUniform>())?;
        let materials = ubo(format!("frame {slot} materials"), std::mem::size_of::<MaterialsUniform>())?;
        let nodes = node_buffer(device, slot, INITIAL_NODES)?;
        let globals_set = pool.allocate(&layouts.globals)?;
        let node_set = pool.allocate(&layouts.node)?;
        use vk::DescriptorType as T;
        // SAFETY: fresh sets no command buffer has used; the buffers live in this slot (the
        // noise table in `Bindings`) as long as the sets.
        unsafe {
            descriptor::write_buffer(device, globals_set, 0, T::UNIFORM_BUFFER, frame.raw, frame.size);
            descriptor::write_buffer(device, globals_set, 1, T::UNIFORM_BUFFER, materials.raw, materials.size);
            descriptor::write_buffer(device, globals_set, 2, T::UNIFORM_BUFFER, noise.raw, noise.size);
            descriptor::write_buffer(device, node_set, 0, T::STORAGE_BUFFER, nodes.raw, vk::WHOLE_SIZE);
        }
        let lights = super::light_buffers::LightBuffers::new(device, slot, globals_set)?;
        Ok(Self { frame, materials, nodes, node_capacity: INITIAL_NODES, lights, globals_set, node_set })
    }
}

/// The node blocks of one frame slot: a storage buffer, one packed block per draw (instanced
/// draws index it by instance).
fn node_buffer(device: &Arc<Device>, slot: usize, capacity: usize) -> GpuResult<Buffer> {
    Buffer::new(
        device,
        &BufferDesc {
            name: &format!("frame {slot} node blocks"),
            size: (std::mem::size_of::<NodeUniform>() * capacity) as u64,
            usage: vk::BufferUsageFlags::STORAGE_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )
}

/// Perlin's permutation as adjacent pairs in std140 `uvec4[64]` (include/noise.glsl): entry i
/// holds p[i] | p[i + 1] << 16, so the noise reads p[A] and p[A + 1] with one lookup.
pub fn noise_table(device: &Arc<Device>) -> GpuResult<Buffer> {
    let p = &crate::common::noise_table::PERMUTATION;
    let mut table = [[0u32; 4]; 64];
    for i in 0..256 {
        table[i / 4][i % 4] = p[i] as u32 | (p[(i + 1) % 256] as u32) << 16;
    }
    let mut buffer = Buffer::new(
        device,
        &BufferDesc {
            name: "noise permutation",
            size: std::mem::size_of_val(&table) as u64,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    buffer.write(0, bytemuck::bytes_of(&table))?;
    Ok(buffer)
}
