//! The frame's passes, one module each: its pipeline key and description, the steps it adds to
//! the frame plan (`render::plan`), and what it records. A new pass or method is a module here,
//! a variant of [`PipelineKey`] and a line in `FramePlan::build`.
//!
//! - `gbuffer`: the G-buffer render passes (plain, MSAA, direct) and their clears.
//! - `geometry`: subpass 0, the draws' surfaces. `particles`: the particle impostors and the
//!   splat's resolve in subpass 0, and the compute steps before the pass.
//! - `shading`: subpass 1, lighting per pixel (MSAA's edge mask and per-sample shading) and a
//!   direct frame's background. `fringe`: analytic anti-aliasing's blended outline bands.
//! - `post`: the post-process pass (image-space contours, supersampling's filter, FXAA).
//!   `mesh_edges`: mesh anti-aliasing's edges, blended in it. `lines`: object-space contour
//!   lines, drawn in it.
//! - `shadow`: before them all, each shadow map layer's depth-only pass.
//! - `readback`: the output image's copy to the host.

pub mod fringe;
pub mod gbuffer;
pub mod geometry;
pub mod lines;
pub mod mesh_edges;
pub mod particles;
pub mod post;
pub mod readback;
pub mod shading;
pub mod shadow;

use super::pipelines::DescContext;
pub use super::plan::{Draw, DrawStep, FramePlan, PassId, Stamp, Step, Target};
use crate::gpu::pipeline::GraphicsPipelineDesc;
use ash::vk;

/// A graphics pipeline of the frame: the pass module's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PipelineKey {
    Geometry(geometry::GeometryKey),
    Particles(particles::ParticleKey),
    Shade(shading::ShadeKey),
    Background(shading::BackgroundKey),
    Fringe(fringe::FringeKey),
    Post(post::PostKey),
    MeshEdges(mesh_edges::MeshEdgeKey),
    Lines(lines::LineKey),
    Shadow(shadow::ShadowKey),
}

/// The descriptor sets a pipeline's layout takes (set 0, the globals, is every layout's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sets {
    /// The node blocks and image textures.
    Geometry,
    /// The G-buffer's input attachments.
    Shade,
    /// The particle slots and splat buffers.
    Particles,
    /// The post pass's samplers.
    Post,
    /// The post pass's samplers (`in_post`) or the output copy's, and the node blocks.
    MeshEdges { in_post: bool },
}

impl PipelineKey {
    /// The pass and subpass the pipeline is made for.
    pub fn target(&self) -> Target {
        match self {
            PipelineKey::Geometry(k) => k.target(),
            PipelineKey::Particles(k) => k.target(),
            PipelineKey::Shade(k) => k.target(),
            PipelineKey::Background(k) => k.target(),
            PipelineKey::Fringe(k) => k.target(),
            PipelineKey::Post(k) => k.target(),
            PipelineKey::MeshEdges(k) => k.target(),
            PipelineKey::Lines(k) => k.target(),
            PipelineKey::Shadow(k) => k.target(),
        }
    }

    pub fn sets(&self) -> Sets {
        match self {
            PipelineKey::Geometry(_) | PipelineKey::Fringe(_) | PipelineKey::Shadow(_) => Sets::Geometry,
            PipelineKey::Particles(_) => Sets::Particles,
            PipelineKey::Shade(_) | PipelineKey::Background(_) => Sets::Shade,
            PipelineKey::Post(_) => Sets::Post,
            PipelineKey::MeshEdges(k) => Sets::MeshEdges { in_post: k.in_post },
            PipelineKey::Lines(_) => Sets::MeshEdges { in_post: true },
        }
    }

    /// Whether the pipeline can make `draw` (a mesh pipeline draws nodes, a full-screen one a
    /// triangle, …).
    pub fn check_draw(&self, draw: &Draw) -> Result<(), String> {
        let fits = match (self, draw) {
            (PipelineKey::Geometry(_) | PipelineKey::Shadow(_), Draw::Nodes(run)) => !run.is_empty(),
            (PipelineKey::Fringe(k), Draw::Instanced { instances, .. }) => {
                k.coverage != crate::render::draws::Outline::None && !instances.is_empty()
            }
            (PipelineKey::MeshEdges(_), Draw::Edges) => true,
            (PipelineKey::Lines(_), Draw::Lines) => true,
            (PipelineKey::Particles(k), Draw::Impostors { .. }) => !k.resolve,
            (PipelineKey::Particles(k), Draw::Resolve) => k.resolve,
            (PipelineKey::Shade(_) | PipelineKey::Background(_) | PipelineKey::Post(_), Draw::FullScreen) => true,
            _ => false,
        };
        match fits {
            true => Ok(()),
            false => Err(format!("pipeline {self:?} cannot draw {draw:?}")),
        }
    }

    /// Creation parameters of the pipeline.
    pub fn desc<'a>(&self, name: &'a str, c: &DescContext<'a>) -> GraphicsPipelineDesc<'a> {
        match self {
            PipelineKey::Geometry(k) => k.desc(name, c),
            PipelineKey::Particles(k) => k.desc(name, c),
            PipelineKey::Shade(k) => k.desc(name, c),
            PipelineKey::Background(k) => k.desc(name, c),
            PipelineKey::Fringe(k) => k.desc(name, c),
            PipelineKey::Post(k) => k.desc(name, c),
            PipelineKey::MeshEdges(k) => k.desc(name, c),
            PipelineKey::Lines(k) => k.desc(name, c),
            PipelineKey::Shadow(k) => k.desc(name, c),
        }
    }
}

/// The depth test of the drawing pipelines: nearer passes (reversed Z: greater is nearer).
fn depth_compare(reversed_z: bool) -> vk::CompareOp {
    if reversed_z {
        vk::CompareOp::GREATER
    } else {
        vk::CompareOp::LESS
    }
}

/// Rasterization samples of a pipeline in an MSAA 4× pass or a single-sample one.
fn samples(msaa: bool) -> vk::SampleCountFlags {
    crate::render::targets::sample_flags(if msaa { 4 } else { 1 })
}
