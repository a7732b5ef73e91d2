//! Which node is under a pixel, found by the GPU: the frame's draws rasterized once more into
//! a 1×1 target of draw ids at that pixel (the same transform, views and per-node uniforms as
//! the G-buffer pass, so the answer is what the frame shows), copied to the host.
//! Recorded after the frame when the viewer asks (a click); no CPU ray cast.

use super::bindings::Bindings;
use super::cull::Cull;
use super::frame_data::FrameData;
use super::meshes::MeshCache;
use super::targets::DEPTH_FORMAT;
use crate::gpu::barrier::{self, Use};
use crate::gpu::buffer::BufferDesc;
use crate::gpu::pipeline::{GraphicsPipelineDesc, MeshInput, Pipeline, ShaderModule};
use crate::gpu::render_pass::{attachment, single_subpass, Framebuffer, RenderPass};
use crate::gpu::{shaders, Buffer, Device, GpuError, GpuResult, Image, ImageDesc};
use crate::scene::graph::NodeId;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

/// The id target's format: draw index + 1, 0 where nothing was drawn.
const ID_FORMAT: vk::Format = vk::Format::R32_UINT;

pub struct Picker {
    // Field order is drop order: pipelines and framebuffer before the pass and images.
    pipelines: HashMap<(bool, Cull), Pipeline>,
    framebuffer: Framebuffer,
    pass: RenderPass,
    ids: Image,
    /// Kept alive for the framebuffer.
    _depth: Image,
    buffer: Buffer,
    vertex: ShaderModule,
    fragment: ShaderModule,
    /// The node of each draw of the frame the pending pick was recorded in.
    draws: Vec<NodeId>,
    device: Arc<Device>,
}

impl Picker {
    pub fn new(device: &Arc<Device>) -> GpuResult<Self> {
        let one = vk::Extent2D { width: 1, height: 1 };
        use vk::ImageUsageFlags as U;
        let ids = Image::new(
            device,
            &ImageDesc {
                name: "pick ids",
                extent: one,
                format: ID_FORMAT,
                usage: U::COLOR_ATTACHMENT | U::TRANSFER_SRC,
                samples: vk::SampleCountFlags::TYPE_1,
            },
        )?;
        let depth = Image::new(
            device,
            &ImageDesc {
                name: "pick depth",
                extent: one,
                format: DEPTH_FORMAT,
                usage: U::DEPTH_STENCIL_ATTACHMENT | U::TRANSIENT_ATTACHMENT,
                samples: vk::SampleCountFlags::TYPE_1,
            },
        )?;
        let pass = pick_pass(device)?;
        let framebuffer = Framebuffer::new(device, &pass, &[ids.view, depth.view], one, "pick framebuffer")?;
        let buffer = Buffer::new(
            device,
            &BufferDesc {
                name: "pick readback",
                size: 4,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        Ok(Self {
            pipelines: HashMap::new(),
            framebuffer,
            pass,
            ids,
            _depth: depth,
            buffer,
            vertex: ShaderModule::new(device, "pick.vert", shaders::PICK_VERT)?,
            fragment: ShaderModule::new(device, "pick.frag", shaders::PICK_FRAG)?,
            draws: Vec::new(),
            device: device.clone(),
        })
    }

    /// Makes the pipelines `data`'s draws need (one per depth convention and face culling).
    pub fn ensure(&mut self, data: &FrameData, layout: vk::PipelineLayout, cache: vk::PipelineCache) -> GpuResult<()> {
        let reversed_z = data.settings.reversed_z;
        for draw in &data.draws {
            let key = (reversed_z, draw.cull);
            if self.pipelines.contains_key(&key) {
                continue;
            }
            let name = format!("pick {key:?}");
            let desc = GraphicsPipelineDesc {
                name: &name,
                vertex: &self.vertex,
                fragment: &self.fragment,
                layout,
                render_pass: self.pass.raw,
                subpass: 0,
                color_attachments: 1,
                mesh_input: MeshInput::Position,
                depth_compare: Some(if reversed_z { vk::CompareOp::GREATER } else { vk::CompareOp::LESS }),
                depth_write: true,
                depth_bias: None,
                cull: draw.cull.mode(),
                polygon: vk::PolygonMode::FILL,
                blend: false,
                color_write: true,
                unwritten: 0,
                samples: vk::SampleCountFlags::TYPE_1,
                constants: Vec::new(),
            };
            self.pipelines.insert(key, Pipeline::graphics(&self.device, cache, &desc)?);
        }
        Ok(())
    }

    /// Records the pick of output pixel `pixel` (in the frame's output coordinates): the draws
    /// of the view that holds it, then the copy of the id to the host.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass, in the frame slot `slot` whose uniforms
    /// hold `data`; [`ensure`](Self::ensure) ran for `data`; no earlier pick is still pending
    /// on the GPU (the caller reads each pick, which waits, before asking for the next).
    pub unsafe fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        slot: usize,
        data: &FrameData,
        bindings: &Bindings,
        meshes: &MeshCache,
        pixel: (u32, u32),
    ) -> GpuResult<()> {
        let d = &self.device.raw;
        self.draws = data.draws.iter().map(|draw| draw.node_id).collect();
        let clear_depth = if data.settings.reversed_z { 0.0 } else { 1.0 };
        let clears = [
            vk::ClearValue { color: vk::ClearColorValue { uint32: [0; 4] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: clear_depth, stencil: 0 } },
        ];
        let one = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.framebuffer.extent };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.pass.raw)
            .framebuffer(self.framebuffer.raw)
            .render_area(one)
            .clear_values(&clears);
        let (px, py) = (pixel.0 as i32, pixel.1 as i32);
        let layout = bindings.layouts.geometry.raw;
        // SAFETY: guaranteed by the caller; every handle bound is owned by the renderer or by
        // this picker and outlives the submission (the caller waits before replacing them).
        unsafe {
            d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            let sets = [bindings.globals_set(slot), bindings.node_set(slot)];
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &sets, &[]);
            if let Some((vi, view)) = data.views.iter().enumerate().find(|(_, v)| v.rect.contains(px as i64, py as i64))
            {
                // The view's viewport moved so that the cursor's pixel is the target's only one.
                let viewport = vk::Viewport {
                    x: (view.rect.offset.x - px) as f32,
                    y: (view.rect.offset.y - py) as f32,
                    width: view.rect.extent.width as f32,
                    height: view.rect.extent.height as f32,
                    min_depth: 0.0,
                    max_depth: 1.0,
                };
                d.cmd_set_viewport(cmd, 0, &[viewport]);
                d.cmd_set_scissor(cmd, 0, &[one]);
                for (i, draw) in data.draws.iter().enumerate() {
                    let mesh = meshes
                        .get(&draw.mesh)
                        .ok_or_else(|| GpuError::Setup(format!("mesh {:?} was never uploaded", draw.mesh)))?;
                    if mesh.index_count == 0 {
                        continue;
                    }
                    let pipeline = self
                        .pipelines
                        .get(&(data.settings.reversed_z, draw.cull))
                        .ok_or_else(|| GpuError::Setup("pick pipeline was never created".into()))?;
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
                    d.cmd_bind_vertex_buffers(cmd, 0, &[mesh.vertices.raw], &[0]);
                    d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                    let stages =
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
                    let push = [vi as u32, i as u32 + 1, 0, 0];
                    d.cmd_push_constants(cmd, layout, stages, 0, bytemuck::bytes_of(&push));
                    let (first, count) = draw.range.unwrap_or((0, mesh.index_count));
                    // Instance i: draw i's node block, as the G-buffer pass reads it.
                    d.cmd_draw_indexed(cmd, count, 1, first, 0, i as u32);
                }
            }
            d.cmd_end_render_pass(cmd);
            let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
            let region = vk::BufferImageCopy::default().image_subresource(layers).image_extent(vk::Extent3D {
                width: 1,
                height: 1,
                depth: 1,
            });
            // The pass's outgoing dependency orders its colour write before this copy.
            d.cmd_copy_image_to_buffer(
                cmd,
                self.ids.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                self.buffer.raw,
                &[region],
            );
            // Orders the copy's write before the host reads the id after the frame's fence.
            barrier::memory(d, cmd, Use::TRANSFER_WRITE, Use::HOST_READ);
        }
        Ok(())
    }

    /// The node the last recorded pick found (`None`: background or a particle). Read only
    /// after the fence of the frame the pick was recorded in.
    pub fn result(&self) -> GpuResult<Option<NodeId>> {
        let bytes = self.buffer.mapped()?;
        let id = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
        Ok(id.checked_sub(1).and_then(|i| self.draws.get(i as usize).copied()))
    }
}

/// One subpass: draw ids and depth at one pixel; the ids are left ready for the copy.
fn pick_pass(device: &Arc<Device>) -> GpuResult<RenderPass> {
    use vk::AccessFlags as A;
    use vk::ImageLayout as L;
    use vk::PipelineStageFlags as S;
    let attachments = [
        attachment(ID_FORMAT, vk::AttachmentLoadOp::CLEAR, vk::AttachmentStoreOp::STORE, L::TRANSFER_SRC_OPTIMAL),
        attachment(
            DEPTH_FORMAT,
            vk::AttachmentLoadOp::CLEAR,
            vk::AttachmentStoreOp::DONT_CARE,
            L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        ),
    ];
    let colors = [vk::AttachmentReference { attachment: 0, layout: L::COLOR_ATTACHMENT_OPTIMAL }];
    let depth = vk::AttachmentReference { attachment: 1, layout: L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL };
    let dependencies = [
        // Orders the previous pick's copy out of the id image (and its depth tests) before this
        // pass's layout transitions, clears and writes (write-after-read).
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(S::TRANSFER | S::LATE_FRAGMENT_TESTS)
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT | S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
            .src_access_mask(A::DEPTH_STENCIL_ATTACHMENT_WRITE)
            .dst_access_mask(
                A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
        // Orders the id write (and the transition to TRANSFER_SRC) before the copy to the host.
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(S::TRANSFER)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(A::TRANSFER_READ),
    ];
    single_subpass(device, &attachments, &colors, Some(&depth), &dependencies, "pick pass")
}
