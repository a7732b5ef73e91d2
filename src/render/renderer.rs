//! The renderer: owns both passes, their pipelines and descriptor sets, the per-frame
//! uniform buffers, the G-buffer targets and the mesh cache, and records one frame:
//! G-buffer pass (geometry subpass, shading subpass) → post-process pass → optional readback.

use super::frame_data::{self, Draw, DrawClass, FrameData};
use super::meshes::MeshCache;
use super::renderpass::{self, Framebuffer, RenderPass};
use super::settings::RenderSettings;
use super::targets::Targets;
use super::uniforms::{bytes_of, FrameUniform, MaterialsUniform, NodeUniform};
use crate::gpu::descriptor::{self, DescriptorPool, DescriptorSetLayout};
use crate::gpu::frame::{Frames, FRAMES_IN_FLIGHT};
use crate::gpu::pipeline::PipelineLayout;
use super::pipelines::{self as variants, PipelineKey, Pipelines};
use crate::gpu::query::{GpuTimes, TimestampPool};
use crate::gpu::sampler::Sampler;
use crate::gpu::{Buffer, BufferDesc, Device, GpuResult};
use crate::scene::graph::Scene;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;
use std::time::Instant;

/// Creation parameters of a [`Renderer`].
pub struct RendererDesc {
    pub extent: vk::Extent2D,
    /// Format of the image the post-process pass writes (swapchain or headless output).
    pub output_format: vk::Format,
    /// Whether that image is presented (swapchain) or copied to the host (headless).
    pub present: bool,
}

/// Copies the output image to a host-visible buffer after the post-process pass.
pub struct Readback<'a> {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    /// The layout the post-process pass leaves the image in (TRANSFER_SRC_OPTIMAL headless,
    /// PRESENT_SRC_KHR for a swapchain image, which is moved to TRANSFER_SRC and back).
    pub layout: vk::ImageLayout,
    pub buffer: &'a Buffer,
}

/// What one frame cost, as measured.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameReport {
    /// Building uniforms and the draw list from the scene.
    pub cpu_build_ms: f64,
    /// Uploading uniforms and recording the command buffer.
    pub cpu_record_ms: f64,
    pub draws: usize,
    /// GPU times of the frame that last used this frame slot (available after its fence).
    pub gpu: Option<GpuTimes>,
}

struct FrameResources {
    frame_ubo: Buffer,
    materials_ubo: Buffer,
    nodes: Buffer,
    node_capacity: usize,
    globals_set: vk::DescriptorSet,
    node_set: vk::DescriptorSet,
}

struct Layouts {
    globals: DescriptorSetLayout,
    node: DescriptorSetLayout,
    inputs: DescriptorSetLayout,
    post: DescriptorSetLayout,
    geometry: PipelineLayout,
    shade: PipelineLayout,
    post_pipeline: PipelineLayout,
}

pub struct Renderer {
    // Field order is drop order: everything below holds an Arc<Device>.
    pub frames: Frames,
    resources: Vec<FrameResources>,
    targets: Targets,
    gbuffer_fb: Framebuffer,
    input_set: vk::DescriptorSet,
    post_set: vk::DescriptorSet,
    pub meshes: MeshCache,
    /// Perlin's permutation; constant, so one buffer serves every frame.
    _noise: Buffer,
    pipelines: Pipelines,
    layouts: Layouts,
    sampler: Sampler,
    _descriptor_pool: DescriptorPool,
    pub timestamps: Option<TimestampPool>,
    pub gbuffer_pass: RenderPass,
    pub post_pass: RenderPass,
    node_stride: u64,
    pub device: Arc<Device>,
}

const PUSH_BYTES: u32 = 16;

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> GpuResult<Self> {
        let gbuffer_pass = renderpass::gbuffer(device)?;
        let post_pass = renderpass::post(device, desc.output_format, desc.present)?;
        let layouts = create_layouts(device)?;
        let pipelines = Pipelines::new(device)?;
        let sampler = Sampler::nearest(device, "post-process nearest sampler")?;
        let frames_n = FRAMES_IN_FLIGHT as u32;
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: 3 * frames_n },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, descriptor_count: frames_n },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::INPUT_ATTACHMENT, descriptor_count: 2 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: 2 },
        ];
        let descriptor_pool = DescriptorPool::new(device, "renderer descriptors", 2 * frames_n + 2, &sizes)?;
        let node_stride = device.uniform_stride(std::mem::size_of::<NodeUniform>() as u64);
        let noise = noise_table(device)?;
        let mut resources = Vec::new();
        for i in 0..FRAMES_IN_FLIGHT {
            resources.push(create_frame_resources(device, &descriptor_pool, &layouts, &noise, i, node_stride, 64)?);
        }
        let targets = Targets::new(device, desc.extent)?;
        let gbuffer_fb = gbuffer_framebuffer(device, &gbuffer_pass, &targets)?;
        let input_set = descriptor_pool.allocate(&layouts.inputs)?;
        let post_set = descriptor_pool.allocate(&layouts.post)?;
        write_target_sets(device, &targets, input_set, post_set, sampler.raw);
        let frames = Frames::new(device)?;
        let timestamps = TimestampPool::new(device, FRAMES_IN_FLIGHT as u32)?;
        Ok(Self {
            frames,
            resources,
            targets,
            gbuffer_fb,
            input_set,
            post_set,
            meshes: MeshCache::default(),
            _noise: noise,
            pipelines,
            layouts,
            sampler,
            _descriptor_pool: descriptor_pool,
            timestamps,
            gbuffer_pass,
            post_pass,
            node_stride,
            device: device.clone(),
        })
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.targets.extent
    }

    pub fn attachment_bytes_per_pixel(&self) -> u64 {
        self.targets.bytes_per_pixel()
    }

    /// Recreates the size-dependent targets; waits for every frame in flight first.
    pub fn resize(&mut self, extent: vk::Extent2D) -> GpuResult<()> {
        if extent == self.targets.extent || extent.width == 0 || extent.height == 0 {
            return Ok(());
        }
        self.frames.wait_all()?;
        self.targets = Targets::new(&self.device, extent)?;
        self.gbuffer_fb = gbuffer_framebuffer(&self.device, &self.gbuffer_pass, &self.targets)?;
        // No frame is pending (waited above), so updating these sets is allowed.
        write_target_sets(&self.device, &self.targets, self.input_set, self.post_set, self.sampler.raw);
        Ok(())
    }

    /// A framebuffer for the post-process pass around an output image view.
    pub fn output_framebuffer(&self, view: vk::ImageView, extent: vk::Extent2D, name: &str) -> GpuResult<Framebuffer> {
        Framebuffer::new(&self.device, &self.post_pass, &[view], extent, name)
    }

    /// Waits for the next frame slot's fence and begins its command buffer.
    /// Returns the GPU times that slot measured last time.
    pub fn begin_frame(&mut self) -> GpuResult<Option<GpuTimes>> {
        let index = self.frames.begin()?;
        let times = match (&self.timestamps, self.frames.current().submitted) {
            (Some(ts), true) => Some(ts.read(index)?),
            _ => None,
        };
        Ok(times)
    }

    /// Records the frame into the command buffer begun by [`begin_frame`](Self::begin_frame)
    /// and submits it. `readback` copies the output image into a host buffer afterwards.
    pub fn render(
        &mut self,
        scene: &mut Scene,
        settings: &RenderSettings,
        output: &Framebuffer,
        readback: Option<Readback<'_>>,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
    ) -> GpuResult<FrameReport> {
        let t0 = Instant::now();
        scene.update_world();
        let data = frame_data::build(scene, settings, self.targets.extent);
        let t1 = Instant::now();
        for draw in &data.draws {
            self.meshes.ensure(&self.device, &self.frames.pool, draw.mesh, &scene.meshes)?;
        }
        let layouts = variants::Layouts { geometry: self.layouts.geometry.raw, shade: self.layouts.shade.raw, post: self.layouts.post_pipeline.raw };
        for key in pipeline_keys(&data, settings) {
            self.pipelines.ensure(key, &layouts, &self.gbuffer_pass, &self.post_pass)?;
        }
        self.upload(&data)?;
        self.record(&data, settings, output, readback);
        let t2 = Instant::now();
        self.frames.submit(wait, signal)?;
        Ok(FrameReport {
            cpu_build_ms: (t1 - t0).as_secs_f64() * 1e3,
            cpu_record_ms: (t2 - t1).as_secs_f64() * 1e3,
            draws: data.draws.len(),
            gpu: None,
        })
    }

    /// Writes the frame's uniforms into this frame slot's buffers (its fence has signalled).
    fn upload(&mut self, data: &FrameData) -> GpuResult<()> {
        let index = self.frames.current;
        if data.draws.len() > self.resources[index].node_capacity {
            let capacity = data.draws.len().next_power_of_two();
            let fresh = create_node_buffer(&self.device, index, self.node_stride, capacity)?;
            let res = &mut self.resources[index];
            // The slot's fence signalled, so no pending command buffer uses the old buffer or set.
            let old = std::mem::replace(&mut res.nodes, fresh);
            self.frames.current_mut().deletions.defer(old);
            res.node_capacity = capacity;
            descriptor::write_buffer(&self.device, res.node_set, 0, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, res.nodes.raw, std::mem::size_of::<NodeUniform>() as u64);
        }
        let res = &mut self.resources[index];
        res.frame_ubo.write(0, bytes_of(&data.frame))?;
        res.materials_ubo.write(0, bytes_of(&*data.materials))?;
        let stride = self.node_stride as usize;
        let mapped = res.nodes.mapped_mut()?;
        for (i, draw) in data.draws.iter().enumerate() {
            let bytes = bytes_of(&draw.node);
            mapped[i * stride..i * stride + bytes.len()].copy_from_slice(bytes);
        }
        Ok(())
    }

    fn record(&self, data: &FrameData, settings: &RenderSettings, output: &Framebuffer, readback: Option<Readback<'_>>) {
        let d = &self.device.raw;
        let index = self.frames.current;
        let cmd = self.frames.current().cmd;
        let res = &self.resources[index];
        let extent = self.targets.extent;
        let full = vk::Rect2D { offset: vk::Offset2D::default(), extent };
        let clear_depth = if settings.reversed_z { 0.0 } else { 1.0 };
        let clears = [
            vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }, // not loaded
            vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: clear_depth, stencil: 0 } },
            vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } },
        ];
        // SAFETY: `cmd` is this slot's command buffer in the recording state (begin_frame);
        // every handle bound below is owned by `self` and outlives the submission, because
        // replacing any of them waits for or defers past this slot's fence.
        unsafe {
            if let Some(ts) = &self.timestamps {
                ts.reset(cmd, index);
                ts.stamp(cmd, index, 0, vk::PipelineStageFlags::TOP_OF_PIPE);
            }
            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(self.gbuffer_pass.raw)
                .framebuffer(self.gbuffer_fb.raw)
                .render_area(full)
                .clear_values(&clears);
            d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);

            // Subpass 0: geometry into the G-buffer, once per viewport, one pipeline per run
            // of draws of the same class: plain before wooden, so early depth tests spare
            // the wood noise the pixels plain objects cover.
            let mut bound_globals = false;
            for (vi, view) in data.views.iter().enumerate() {
                for run in class_runs(data) {
                    let key = geometry_key(data, settings, data.draws[run[0]].class(), view.model);
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key));
                    if !bound_globals {
                        d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layouts.geometry.raw, 0, &[res.globals_set], &[]);
                        bound_globals = true;
                    }
                    set_viewport(d, cmd, view.rect);
                    push_index(d, cmd, self.layouts.geometry.raw, vi as u32);
                    self.draw_nodes(cmd, res, &data.draws, run);
                }
            }

            // Subpass 1: per-pixel shading from the input attachments, per viewport and model.
            if let Some(ts) = &self.timestamps {
                ts.stamp(cmd, index, 1, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            }
            d.cmd_next_subpass(cmd, vk::SubpassContents::INLINE);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layouts.shade.raw, 0, &[res.globals_set, self.input_set], &[]);
            for (vi, view) in data.views.iter().enumerate() {
                // The triangle's depth is the cleared value (viewport depth range pinned to it).
                set_viewport_depth(d, cmd, view.rect, clear_depth);
                push_index(d, cmd, self.layouts.shade.raw, vi as u32);
                // Covered pixels only (the depth test); the post pass draws the background.
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(shade_key(data, settings, view.model)));
                d.cmd_draw(cmd, 3, 1, 0, 0);
            }
            d.cmd_end_render_pass(cmd);
            if let Some(ts) = &self.timestamps {
                ts.stamp(cmd, index, 2, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            }

            // Post-process: contours from neighbouring surface texels (1/z and normal), sRGB output.
            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(self.post_pass.raw)
                .framebuffer(output.raw)
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: output.extent });
            d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layouts.post_pipeline.raw, 0, &[res.globals_set, self.post_set], &[]);
            for (vi, view) in data.views.iter().enumerate() {
                let key = post_key(settings, view.contours);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipelines.get(key));
                set_viewport(d, cmd, view.rect);
                push_index(d, cmd, self.layouts.post_pipeline.raw, vi as u32);
                d.cmd_draw(cmd, 3, 1, 0, 0);
            }
            d.cmd_end_render_pass(cmd);
            if let Some(ts) = &self.timestamps {
                ts.stamp(cmd, index, 3, vk::PipelineStageFlags::BOTTOM_OF_PIPE);
            }

            if let Some(rb) = readback {
                record_readback(d, cmd, &rb);
            }
        }
    }

    /// Draws every node with its dynamic uniform offset.
    ///
    /// # Safety
    /// `cmd` must be recording inside subpass 0 with the geometry pipeline bound.
    unsafe fn draw_nodes(&self, cmd: vk::CommandBuffer, res: &FrameResources, draws: &[Draw], run: &[usize]) {
        let d = &self.device.raw;
        let mut bound = None;
        for &i in run {
            let draw = &draws[i];
            let Some(mesh) = self.meshes.get(&draw.mesh) else { continue };
            if mesh.index_count == 0 {
                continue;
            }
            // SAFETY: guaranteed by the caller; offsets stay inside the node buffer.
            unsafe {
                if bound != Some(draw.mesh) {
                    d.cmd_bind_vertex_buffers(cmd, 0, &[mesh.vertices.raw], &[0]);
                    d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                    bound = Some(draw.mesh);
                }
                let offset = (i as u64 * self.node_stride) as u32;
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layouts.geometry.raw, 1, &[res.node_set], &[offset]);
                d.cmd_draw_indexed(cmd, mesh.index_count, 1, 0, 0, 0);
            }
        }
    }

    /// Waits for the GPU to finish every frame in flight.
    pub fn wait_idle(&mut self) -> GpuResult<()> {
        self.frames.wait_all()
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing may be freed while a frame still runs.
        let _ = self.frames.wait_all();
    }
}

/// Runs of `data.order` whose draws share a geometry pipeline.
fn class_runs(data: &FrameData) -> impl Iterator<Item = &[usize]> {
    data.order.chunk_by(|&a, &b| data.draws[a].class() == data.draws[b].class())
}

fn geometry_key(data: &FrameData, settings: &RenderSettings, (wood, sphere, cull): DrawClass, model: super::settings::Model) -> PipelineKey {
    let per_vertex = settings.per_vertex;
    let (model, lights) = if per_vertex { (model.index(), data.light_count) } else { (0, 0) };
    PipelineKey::Geometry { reversed_z: settings.reversed_z, wood, per_vertex, model, sphere, lights, cull }
}

/// The shading subpass's pipeline for covered pixels of a view with `model`.
fn shade_key(data: &FrameData, settings: &RenderSettings, model: super::settings::Model) -> PipelineKey {
    let reversed_z = settings.reversed_z;
    if settings.per_vertex {
        PipelineKey::Shade { reversed_z, variant: variants::SHADE_PASSTHROUGH, lights: 0 }
    } else {
        PipelineKey::Shade { reversed_z, variant: model.index(), lights: data.light_count }
    }
}

/// The post pass's pipeline for a view with or without contours.
fn post_key(settings: &RenderSettings, contours: bool) -> PipelineKey {
    let detector = match (contours, &settings.contour.detector) {
        (false, _) => 0,
        (true, super::settings::ContourDetector::DepthNormal) => 1,
        (true, super::settings::ContourDetector::AbsoluteDepth) => 2,
    };
    PipelineKey::Post { detector, wide: detector != 0 && settings.contour.width.clamp(1, 8) > 1 }
}

/// Every pipeline variant the frame will bind.
fn pipeline_keys(data: &FrameData, settings: &RenderSettings) -> Vec<PipelineKey> {
    let mut keys = Vec::new();
    for view in &data.views {
        for run in class_runs(data) {
            keys.push(geometry_key(data, settings, data.draws[run[0]].class(), view.model));
        }
        keys.push(shade_key(data, settings, view.model));
        keys.push(post_key(settings, view.contours));
    }
    keys
}

/// Copies the output image into the readback buffer.
fn record_readback(d: &ash::Device, cmd: vk::CommandBuffer, rb: &Readback<'_>) {
    let range = crate::gpu::image::color_range(vk::ImageAspectFlags::COLOR);
    let to_transfer = vk::ImageMemoryBarrier::default()
        .old_layout(rb.layout)
        .new_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .src_access_mask(vk::AccessFlags::empty())
        .dst_access_mask(vk::AccessFlags::TRANSFER_READ)
        .image(rb.image)
        .subresource_range(range);
    let back = vk::ImageMemoryBarrier::default()
        .old_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .new_layout(rb.layout)
        .src_access_mask(vk::AccessFlags::empty())
        .dst_access_mask(vk::AccessFlags::empty())
        .image(rb.image)
        .subresource_range(range);
    let moved = rb.layout != vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1))
        .image_extent(vk::Extent3D { width: rb.extent.width, height: rb.extent.height, depth: 1 });
    // SAFETY: `cmd` is recording outside a render pass; image and buffer outlive the frame.
    unsafe {
        if moved {
            // Orders the post pass's colour writes (made available by its outgoing
            // dependency) before the layout change to TRANSFER_SRC and the copy.
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT, vk::PipelineStageFlags::TRANSFER, vk::DependencyFlags::empty(), &[], &[], &[to_transfer]);
        }
        // Headless: the post pass left the image in TRANSFER_SRC_OPTIMAL, its writes ordered
        // before this copy by the pass's outgoing dependency.
        d.cmd_copy_image_to_buffer(cmd, rb.image, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, rb.buffer.raw, &[region]);
        if moved {
            // Orders the copy's read before the transition back for presentation.
            d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::BOTTOM_OF_PIPE, vk::DependencyFlags::empty(), &[], &[], &[back]);
        }
        // Orders the copy's writes before the host reads the buffer after the fence.
        let barrier = vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::TRANSFER_WRITE).dst_access_mask(vk::AccessFlags::HOST_READ);
        d.cmd_pipeline_barrier(cmd, vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST, vk::DependencyFlags::empty(), &[barrier], &[], &[]);
    }
}

fn set_viewport(d: &ash::Device, cmd: vk::CommandBuffer, rect: vk::Rect2D) {
    set_viewport_range(d, cmd, rect, 0.0, 1.0);
}

/// A viewport whose depth range is the single value `depth`.
fn set_viewport_depth(d: &ash::Device, cmd: vk::CommandBuffer, rect: vk::Rect2D, depth: f32) {
    set_viewport_range(d, cmd, rect, depth, depth);
}

fn set_viewport_range(d: &ash::Device, cmd: vk::CommandBuffer, rect: vk::Rect2D, min_depth: f32, max_depth: f32) {
    let viewport = vk::Viewport {
        x: rect.offset.x as f32,
        y: rect.offset.y as f32,
        width: rect.extent.width as f32,
        height: rect.extent.height as f32,
        min_depth,
        max_depth,
    };
    // SAFETY: `cmd` is recording with a pipeline that declares dynamic viewport and scissor.
    unsafe {
        d.cmd_set_viewport(cmd, 0, &[viewport]);
        d.cmd_set_scissor(cmd, 0, &[rect]);
    }
}

fn push_index(d: &ash::Device, cmd: vk::CommandBuffer, layout: vk::PipelineLayout, index: u32) {
    let bytes = [index, 0, 0, 0];
    // SAFETY: the layout declares PUSH_BYTES of push constants for these stages.
    unsafe {
        d.cmd_push_constants(cmd, layout, vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE, 0, bytes_of(&bytes));
    }
}

fn create_layouts(device: &Arc<Device>) -> GpuResult<Layouts> {
    use vk::DescriptorType as T;
    use vk::ShaderStageFlags as St;
    let vf = St::VERTEX | St::FRAGMENT;
    let globals = DescriptorSetLayout::new(device, "globals (frame, materials, noise)", &[(T::UNIFORM_BUFFER, vf), (T::UNIFORM_BUFFER, vf), (T::UNIFORM_BUFFER, vf)])?;
    let node = DescriptorSetLayout::new(device, "per-node uniforms", &[(T::UNIFORM_BUFFER_DYNAMIC, vf)])?;
    let inputs = DescriptorSetLayout::new(device, "G-buffer inputs", &[(T::INPUT_ATTACHMENT, St::FRAGMENT); 2])?;
    let post = DescriptorSetLayout::new(device, "post-process samplers", &[(T::COMBINED_IMAGE_SAMPLER, St::FRAGMENT); 2])?;
    let geometry = PipelineLayout::new(device, "geometry layout", &[globals.raw, node.raw], PUSH_BYTES)?;
    let shade = PipelineLayout::new(device, "shading layout", &[globals.raw, inputs.raw], PUSH_BYTES)?;
    let post_pipeline = PipelineLayout::new(device, "post layout", &[globals.raw, post.raw], PUSH_BYTES)?;
    Ok(Layouts { globals, node, inputs, post, geometry, shade, post_pipeline })
}

fn create_node_buffer(device: &Arc<Device>, frame: usize, stride: u64, capacity: usize) -> GpuResult<Buffer> {
    Buffer::new(device, &BufferDesc {
        name: &format!("frame {frame} node uniforms"),
        size: stride * capacity as u64,
        usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
        location: MemoryLocation::CpuToGpu,
    })
}

/// Perlin's permutation as adjacent pairs in std140 `uvec4[64]` (include/noise.glsl).
pub fn noise_table(device: &Arc<Device>) -> GpuResult<Buffer> {
    // Entry i holds the pair p[i] | p[i + 1] << 16 (include/noise.glsl): the noise reads
    // p[A] and p[A + 1] together, 7 lookups per octave instead of 14.
    let p = &crate::reference::noise::PERMUTATION;
    let mut table = [[0u32; 4]; 64];
    for i in 0..256 {
        table[i / 4][i % 4] = p[i] as u32 | (p[(i + 1) % 256] as u32) << 16;
    }
    let mut buffer = Buffer::new(device, &BufferDesc {
        name: "noise permutation",
        size: std::mem::size_of_val(&table) as u64,
        usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
        location: MemoryLocation::CpuToGpu,
    })?;
    buffer.write(0, bytes_of(&table))?;
    Ok(buffer)
}

fn create_frame_resources(device: &Arc<Device>, pool: &DescriptorPool, layouts: &Layouts, noise: &Buffer, frame: usize, stride: u64, capacity: usize) -> GpuResult<FrameResources> {
    let ubo = |name: String, size: usize| {
        Buffer::new(device, &BufferDesc { name: &name, size: size as u64, usage: vk::BufferUsageFlags::UNIFORM_BUFFER, location: MemoryLocation::CpuToGpu })
    };
    let frame_ubo = ubo(format!("frame {frame} uniforms"), std::mem::size_of::<FrameUniform>())?;
    let materials_ubo = ubo(format!("frame {frame} materials"), std::mem::size_of::<MaterialsUniform>())?;
    let nodes = create_node_buffer(device, frame, stride, capacity)?;
    let globals_set = pool.allocate(&layouts.globals)?;
    let node_set = pool.allocate(&layouts.node)?;
    use vk::DescriptorType as T;
    descriptor::write_buffer(device, globals_set, 0, T::UNIFORM_BUFFER, frame_ubo.raw, frame_ubo.size);
    descriptor::write_buffer(device, globals_set, 1, T::UNIFORM_BUFFER, materials_ubo.raw, materials_ubo.size);
    descriptor::write_buffer(device, globals_set, 2, T::UNIFORM_BUFFER, noise.raw, noise.size);
    descriptor::write_buffer(device, node_set, 0, T::UNIFORM_BUFFER_DYNAMIC, nodes.raw, std::mem::size_of::<NodeUniform>() as u64);
    Ok(FrameResources { frame_ubo, materials_ubo, nodes, node_capacity: capacity, globals_set, node_set })
}

fn gbuffer_framebuffer(device: &Arc<Device>, pass: &RenderPass, t: &Targets) -> GpuResult<Framebuffer> {
    Framebuffer::new(device, pass, &[t.albedo.view, t.surface.view, t.depth.view, t.hdr.view], t.extent, "G-buffer framebuffer")
}

fn write_target_sets(device: &Device, t: &Targets, input_set: vk::DescriptorSet, post_set: vk::DescriptorSet, sampler: vk::Sampler) {
    use vk::DescriptorType as T;
    use vk::ImageLayout as L;
    let inputs = [(t.albedo.view, L::SHADER_READ_ONLY_OPTIMAL), (t.surface.view, L::SHADER_READ_ONLY_OPTIMAL)];
    for (i, (view, layout)) in inputs.into_iter().enumerate() {
        descriptor::write_image(device, input_set, i as u32, T::INPUT_ATTACHMENT, view, layout, vk::Sampler::null());
    }
    let sampled = [(t.hdr.view, L::SHADER_READ_ONLY_OPTIMAL), (t.surface.view, L::SHADER_READ_ONLY_OPTIMAL)];
    for (i, (view, layout)) in sampled.into_iter().enumerate() {
        descriptor::write_image(device, post_set, i as u32, T::COMBINED_IMAGE_SAMPLER, view, layout, sampler);
    }
}

