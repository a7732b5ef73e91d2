//! Shader modules, pipeline layouts and pipelines (graphics and compute), owning handles.

use super::device::Device;
use super::error::{GpuError, GpuResult, VkContext};
use ash::vk;
use std::sync::Arc;

pub struct ShaderModule {
    pub raw: vk::ShaderModule,
    device: Arc<Device>,
}

impl ShaderModule {
    pub fn new(device: &Arc<Device>, name: &str, spirv: &[u8]) -> GpuResult<Self> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| GpuError::Setup(format!("shader {name}: invalid SPIR-V: {e}")))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: valid SPIR-V produced by build.rs; destroyed in Drop.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.ctx("vkCreateShaderModule")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: modules are only needed while pipelines are created.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}

pub struct PipelineLayout {
    pub raw: vk::PipelineLayout,
    device: Arc<Device>,
}

impl PipelineLayout {
    pub fn new(device: &Arc<Device>, name: &str, sets: &[vk::DescriptorSetLayout], push_bytes: u32) -> GpuResult<Self> {
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE)
            .size(push_bytes)];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(sets);
        if push_bytes > 0 {
            info = info.push_constant_ranges(&ranges);
        }
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_pipeline_layout(&info, None) }.ctx("vkCreatePipelineLayout")?;
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: dropped after the pipelines and command buffers using it.
        unsafe { self.device.raw.destroy_pipeline_layout(self.raw, None) };
    }
}

/// Vertex layout of a mesh: position and normal, both vec3.
pub const MESH_VERTEX_STRIDE: u32 = 24;
/// Bytes per vertex of a mesh's surface attributes (binding 1): texture coordinates (2 × f32),
/// a colour (RGBA8 UNORM), the second coordinates (2 × f32) and the tangent (4 × f32).
pub const SURFACE_VERTEX_STRIDE: u32 = 36;

/// The vertex attributes a pipeline takes from a mesh's vertex buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshInput {
    None,
    /// Location 0 only (the pick pass: depth and coverage need no normal).
    Position,
    /// Location 0 position, location 1 normal; locations 2 to 5 (texture coordinates, colour,
    /// second coordinates, tangent, which the untextured variants never use) read the
    /// position's bytes.
    PositionNormal,
    /// As `PositionNormal`, locations 2 to 5 from vertex binding 1 ([`SURFACE_VERTEX_STRIDE`]
    /// bytes per vertex).
    PositionNormalUv,
}

/// Creation parameters of a graphics [`Pipeline`].
pub struct GraphicsPipelineDesc<'a> {
    pub name: &'a str,
    pub vertex: &'a ShaderModule,
    pub fragment: &'a ShaderModule,
    pub layout: vk::PipelineLayout,
    pub render_pass: vk::RenderPass,
    pub subpass: u32,
    pub color_attachments: u32,
    /// Which of a mesh's vertex attributes the vertex shader reads (none: a full-screen
    /// triangle or vertex-pulled impostors).
    pub mesh_input: MeshInput,
    /// `Some(compare op)` tests depth; `None` disables depth.
    pub depth_compare: Option<vk::CompareOp>,
    pub depth_write: bool,
    /// Depth bias (constant factor, slope factor): a shadow map's casters pushed back.
    pub depth_bias: Option<(f32, f32)>,
    pub cull: vk::CullModeFlags,
    pub polygon: vk::PolygonMode,
    /// Blends the fragment's colour over the target by its alpha (the analytic
    /// anti-aliasing's fringe: alpha is the covered fraction); alpha accumulates coverage.
    pub blend: bool,
    /// Writes colour at all (false: a draw that writes depth only, e.g. MSAA's edge mask).
    pub color_write: bool,
    /// Colour attachments (bit i: attachment reference i of the subpass) left unwritten (an
    /// empty write mask) though `color_write`, where the device has independent blend (else
    /// written: what the shader leaves undefined there must not be read).
    pub unwritten: u32,
    /// Rasterization samples: the render pass subpass's sample count.
    pub samples: vk::SampleCountFlags,
    /// Specialization constants of both stages: (constant_id, 32-bit value); a stage
    /// ignores the ids it does not declare.
    pub constants: Vec<(u32, u32)>,
}

pub struct Pipeline {
    pub raw: vk::Pipeline,
    device: Arc<Device>,
}

impl Pipeline {
    pub fn graphics(
        device: &Arc<Device>,
        cache: vk::PipelineCache,
        desc: &GraphicsPipelineDesc<'_>,
    ) -> GpuResult<Self> {
        let (entries, data) = specialization(&desc.constants);
        let specialization = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(desc.vertex.raw)
                .name(c"main")
                .specialization_info(&specialization),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(desc.fragment.raw)
                .name(c"main")
                .specialization_info(&specialization),
        ];
        let bindings = [
            vk::VertexInputBindingDescription::default()
                .binding(0)
                .stride(MESH_VERTEX_STRIDE)
                .input_rate(vk::VertexInputRate::VERTEX),
            vk::VertexInputBindingDescription::default()
                .binding(1)
                .stride(SURFACE_VERTEX_STRIDE)
                .input_rate(vk::VertexInputRate::VERTEX),
        ];
        let uv_binding = u32::from(desc.mesh_input == MeshInput::PositionNormalUv);
        let attributes = [
            vk::VertexInputAttributeDescription::default()
                .location(0)
                .binding(0)
                .format(vk::Format::R32G32B32_SFLOAT)
                .offset(0),
            vk::VertexInputAttributeDescription::default()
                .location(1)
                .binding(0)
                .format(vk::Format::R32G32B32_SFLOAT)
                .offset(12),
            vk::VertexInputAttributeDescription::default()
                .location(2)
                .binding(uv_binding)
                .format(vk::Format::R32G32_SFLOAT)
                .offset(0),
            // Without binding 1 the colour reads the position's bytes, never used then.
            vk::VertexInputAttributeDescription::default()
                .location(3)
                .binding(uv_binding)
                .format(vk::Format::R8G8B8A8_UNORM)
                .offset(if uv_binding == 1 { 8 } else { 0 }),
            vk::VertexInputAttributeDescription::default()
                .location(4)
                .binding(uv_binding)
                .format(vk::Format::R32G32_SFLOAT)
                .offset(if uv_binding == 1 { 12 } else { 0 }),
            vk::VertexInputAttributeDescription::default()
                .location(5)
                .binding(uv_binding)
                .format(vk::Format::R32G32B32A32_SFLOAT)
                .offset(if uv_binding == 1 { 20 } else { 0 }),
        ];
        let mut vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
        let (used, bound) = match desc.mesh_input {
            MeshInput::None => (0, 0),
            MeshInput::Position => (1, 1),
            MeshInput::PositionNormal => (6, 1),
            MeshInput::PositionNormalUv => (6, 2),
        };
        if used > 0 {
            vertex_input = vertex_input
                .vertex_binding_descriptions(&bindings[..bound])
                .vertex_attribute_descriptions(&attributes[..used]);
        }
        let assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(desc.polygon)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .depth_bias_enable(desc.depth_bias.is_some())
            .depth_bias_constant_factor(desc.depth_bias.map_or(0.0, |b| b.0))
            .depth_bias_slope_factor(desc.depth_bias.map_or(0.0, |b| b.1))
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(desc.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_compare.is_some())
            .depth_write_enable(desc.depth_compare.is_some() && desc.depth_write)
            .depth_compare_op(desc.depth_compare.unwrap_or(vk::CompareOp::ALWAYS));
        let blend_attachments: Vec<_> = (0..desc.color_attachments)
            .map(|i| {
                use vk::BlendFactor as F;
                vk::PipelineColorBlendAttachmentState::default()
                    .color_write_mask(
                        if desc.color_write && (desc.unwritten & (1 << i) == 0 || !device.independent_blend) {
                            vk::ColorComponentFlags::RGBA
                        } else {
                            vk::ColorComponentFlags::empty()
                        },
                    )
                    .blend_enable(desc.blend)
                    .src_color_blend_factor(F::SRC_ALPHA)
                    .dst_color_blend_factor(F::ONE_MINUS_SRC_ALPHA)
                    .color_blend_op(vk::BlendOp::ADD)
                    .src_alpha_blend_factor(F::ONE)
                    .dst_alpha_blend_factor(F::ONE_MINUS_SRC_ALPHA)
                    .alpha_blend_op(vk::BlendOp::ADD)
            })
            .collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout)
            .render_pass(desc.render_pass)
            .subpass(desc.subpass);
        // SAFETY: every state struct lives until the call returns.
        let raw = unsafe { device.raw.create_graphics_pipelines(cache, &[info], None) }
            .map_err(|(_, result)| GpuError::Vk { context: "vkCreateGraphicsPipelines", result })?[0];
        device.set_name(raw, desc.name);
        Ok(Self { raw, device: device.clone() })
    }

    pub fn compute(
        device: &Arc<Device>,
        cache: vk::PipelineCache,
        name: &str,
        shader: &ShaderModule,
        layout: vk::PipelineLayout,
    ) -> GpuResult<Self> {
        Self::compute_specialized(device, cache, name, shader, layout, &[])
    }

    /// A compute pipeline with specialization constants (constant_id, 32-bit value).
    pub fn compute_specialized(
        device: &Arc<Device>,
        cache: vk::PipelineCache,
        name: &str,
        shader: &ShaderModule,
        layout: vk::PipelineLayout,
        constants: &[(u32, u32)],
    ) -> GpuResult<Self> {
        let (entries, data) = specialization(constants);
        let specialization = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(shader.raw)
            .name(c"main")
            .specialization_info(&specialization);
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { device.raw.create_compute_pipelines(cache, &[info], None) }
            .map_err(|(_, result)| GpuError::Vk { context: "vkCreateComputePipelines", result })?[0];
        device.set_name(raw, name);
        Ok(Self { raw, device: device.clone() })
    }
}

/// Map entries and data of 32-bit specialization constants (constant_id, value).
fn specialization(constants: &[(u32, u32)]) -> (Vec<vk::SpecializationMapEntry>, Vec<u8>) {
    let entries = (constants.iter().enumerate())
        .map(|(i, (id, _))| vk::SpecializationMapEntry { constant_id: *id, offset: (i * 4) as u32, size: 4 })
        .collect();
    (entries, constants.iter().flat_map(|(_, v)| v.to_ne_bytes()).collect())
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: dropped after the command buffers that bound it finished.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}
