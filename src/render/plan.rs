//! The frame plan: one frame declared as the ordered steps its command buffer records — named
//! timestamps, compute work, render passes, and draws that each carry their pipeline key, view,
//! viewport and what they draw. It is built once per frame from the frame's data, before any
//! Vulkan call: the renderer creates the pipelines of [`FramePlan::keys`] and the recorder walks
//! the same steps, so no decision is derived twice. Each pass module (`render/passes/`) plans
//! its own steps; [`FramePlan::build`] orders them.

use super::frame_data::FrameData;
use super::passes::{self, PipelineKey};
use ash::vk;

/// What the frame's device and output can do, beside the frame's data.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Capabilities {
    /// The output image takes copies of the background (`render::background`); else a direct
    /// frame draws it.
    pub copied_background: bool,
    /// The device splats particles (64-bit atomics and fragment stores).
    pub splat: bool,
    /// The output image can be copied from (TRANSFER_SRC): a direct frame's mesh edges read
    /// a copy of it (`passes::mesh_edges`); else they are not drawn in direct frames.
    pub copy_output: bool,
}

/// What the caller asks of the frame beside drawing it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extras {
    /// The viewer's panel, drawn over the output.
    pub overlay: bool,
    /// The output copied to the host.
    pub readback: bool,
    /// The node under this output pixel (`render/pick.rs`).
    pub pick: Option<(u32, u32)>,
    /// The shadow map layers the maps already hold as this frame would draw them (bit i:
    /// layer i; `ShadowMaps::kept`): their passes are left out.
    pub kept_shadows: u64,
}

/// The frame's timestamps, in the order the frame writes them (the discriminant is the
/// query's index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stamp {
    Begin,
    /// After the shadow map layers' passes (none when every layer was kept).
    ShadowsDone,
    /// After the particle simulation's steps.
    Simulated,
    /// After the particle splat.
    Splatted,
    /// After the nodes' draws, before the particles'.
    NodesDrawn,
    /// After the geometry subpass.
    GeometryDone,
    /// After the G-buffer pass.
    GBufferDone,
    /// After the post-process pass (a direct frame: right after the G-buffer pass).
    PostDone,
}

impl Stamp {
    pub const ALL: [Stamp; 8] = [
        Stamp::Begin,
        Stamp::ShadowsDone,
        Stamp::Simulated,
        Stamp::Splatted,
        Stamp::NodesDrawn,
        Stamp::GeometryDone,
        Stamp::GBufferDone,
        Stamp::PostDone,
    ];

    /// The pipeline stage whose completion the stamp waits for.
    pub fn stage(self) -> vk::PipelineStageFlags {
        match self {
            Stamp::Begin => vk::PipelineStageFlags::TOP_OF_PIPE,
            Stamp::Simulated | Stamp::Splatted => vk::PipelineStageFlags::COMPUTE_SHADER,
            _ => vk::PipelineStageFlags::BOTTOM_OF_PIPE,
        }
    }
}

/// A render pass of the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassId {
    /// The G-buffer pass (geometry subpass, shading subpass); `direct`: writing the output
    /// image (no post pass); `msaa`: with 4-sample targets.
    GBuffer {
        direct: bool,
        msaa: bool,
    },
    /// The direct single-sample G-buffer pass of a frame mesh anti-aliasing follows: it keeps
    /// the surface target and leaves the output for a copy. It runs the pipelines of
    /// `GBuffer { direct: true, msaa: false }` and uses its framebuffers (compatible render
    /// passes: they differ in load and store operations and layouts only).
    DirectKeep,
    Post,
    /// Mesh anti-aliasing after a direct frame: loads the output, blends the edges over it.
    Edges,
    /// A shadow map layer's depth (`passes::shadow`); every layer's pass runs the pipelines
    /// of layer 0's (one render pass, a framebuffer a layer).
    Shadow {
        layer: u32,
    },
}

impl PassId {
    /// The pass whose pipelines this one runs.
    pub fn pipelines(self) -> PassId {
        match self {
            PassId::DirectKeep => PassId::GBuffer { direct: true, msaa: false },
            PassId::Shadow { .. } => PassId::Shadow { layer: 0 },
            pass => pass,
        }
    }
}

/// Where a pipeline draws: its pass and subpass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Target {
    pub pass: PassId,
    pub subpass: u32,
}

/// What a draw step draws.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Draw {
    /// A run of `FrameData::draws` of one class: its meshes, instanced.
    Nodes(std::ops::Range<usize>),
    /// `vertices` per instance, one instance per node block of `instances` (no mesh).
    Instanced { vertices: u32, instances: std::ops::Range<usize> },
    /// A full-screen triangle.
    FullScreen,
    /// An emitter's particle impostors (an indirect draw the splat wrote).
    Impostors { emitter: u32, first_slot: u32 },
    /// The particle splat's resolve over its tiles (indirect).
    Resolve,
    /// The frame's kept mesh edges (`FrameData::edges`), a call per node.
    Edges,
    /// The frame's object-space contour lines (`FrameData::edges.lines`), a call per node.
    Lines,
}

/// One draw: its pipeline, the view it belongs to, its viewport and what it draws.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawStep {
    pub key: PipelineKey,
    pub view: u32,
    pub rect: vk::Rect2D,
    /// The viewport's depth range.
    pub depth: (f32, f32),
    pub draw: Draw,
}

impl DrawStep {
    pub fn new(key: PipelineKey, view: usize, rect: vk::Rect2D, draw: Draw) -> Self {
        DrawStep { key, view: view as u32, rect, depth: (0.0, 1.0), draw }
    }

    /// The same step with the viewport depth range `depth`.
    pub fn depth(self, depth: (f32, f32)) -> Self {
        DrawStep { depth, ..self }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    Stamp(Stamp),
    /// The particle simulation's compute steps for this frame.
    Simulate,
    /// The particle splat: which particles each pixel keeps and which are rasterized.
    Splat,
    /// The background copied into the output image (`render::background`).
    CopyBackground,
    /// The output image copied for the edge pass to read (`passes::mesh_edges`).
    CopyOutput,
    Begin(PassId),
    NextSubpass,
    End,
    Draw(DrawStep),
    /// The caller's panel over the output image.
    Overlay,
    /// The output image copied to the host.
    Readback,
    /// The node under an output pixel.
    Pick((u32, u32)),
}

/// The ordered steps of one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FramePlan {
    pub steps: Vec<Step>,
}

impl FramePlan {
    /// The frame `data` as steps, for a renderer that can do `caps`, with `extras`.
    pub fn build(data: &FrameData, caps: Capabilities, extras: Extras) -> Self {
        let mut plan = FramePlan { steps: Vec::with_capacity(16 + 8 * data.views.len()) };
        let edges_after = data.direct && caps.copy_output && passes::mesh_edges::wanted(data);
        let gbuffer = match edges_after {
            true => PassId::DirectKeep,
            false => PassId::GBuffer { direct: data.direct, msaa: data.settings.aa.msaa() },
        };
        plan.push(Step::Stamp(Stamp::Begin));
        passes::shadow::plan(data, extras.kept_shadows, &mut plan);
        plan.push(Step::Stamp(Stamp::ShadowsDone));
        passes::particles::plan_compute(data, &mut plan);
        if caps.copied_background {
            plan.push(Step::CopyBackground);
        }
        plan.push(Step::Begin(gbuffer));
        passes::geometry::plan(data, &mut plan);
        plan.push(Step::Stamp(Stamp::NodesDrawn));
        passes::particles::plan_draws(data, caps.splat, &mut plan);
        plan.push(Step::Stamp(Stamp::GeometryDone));
        plan.push(Step::NextSubpass);
        passes::shading::plan(data, !caps.copied_background, &mut plan);
        passes::fringe::plan(data, &mut plan);
        plan.push(Step::End);
        plan.push(Step::Stamp(Stamp::GBufferDone));
        if !data.direct {
            plan.push(Step::Begin(PassId::Post));
            passes::post::plan(data, &mut plan);
            passes::mesh_edges::plan(data, true, &mut plan);
            passes::lines::plan(data, &mut plan);
            plan.push(Step::End);
        } else if edges_after {
            plan.push(Step::CopyOutput);
            plan.push(Step::Begin(PassId::Edges));
            passes::mesh_edges::plan(data, false, &mut plan);
            plan.push(Step::End);
        }
        plan.push(Step::Stamp(Stamp::PostDone));
        if extras.overlay {
            plan.push(Step::Overlay);
        }
        if extras.readback {
            plan.push(Step::Readback);
        }
        if let Some(pixel) = extras.pick {
            plan.push(Step::Pick(pixel));
        }
        plan
    }

    pub fn push(&mut self, step: Step) {
        self.steps.push(step);
    }

    pub fn draw(&mut self, step: DrawStep) {
        self.steps.push(Step::Draw(step));
    }

    /// Every pipeline the plan binds, in the order it binds them (repeats included).
    pub fn keys(&self) -> impl Iterator<Item = PipelineKey> + '_ {
        self.draws().map(|d| d.key)
    }

    pub fn draws(&self) -> impl Iterator<Item = &DrawStep> + '_ {
        self.steps.iter().filter_map(|s| match s {
            Step::Draw(d) => Some(d),
            _ => None,
        })
    }

    /// Whether the plan has `step`.
    pub fn has(&self, step: &Step) -> bool {
        self.steps.contains(step)
    }

    /// Checks the plan is one a renderer can record: every stamp once and in order; passes
    /// begun and ended in pairs, never nested, with one subpass step per G-buffer pass; every
    /// draw inside a pass, in the pass and subpass its pipeline was made for, with a draw its
    /// pipeline can make; compute and copies outside passes.
    pub fn check(&self) -> Result<(), String> {
        let mut stamps = Vec::new();
        let mut open: Option<(PassId, u32)> = None;
        for (i, step) in self.steps.iter().enumerate() {
            let at = |what: &str| format!("step {i} ({step:?}): {what}");
            match step {
                Step::Stamp(s) => stamps.push(*s),
                Step::Begin(pass) => match open {
                    Some(_) => return Err(at("a pass begins inside another")),
                    None => open = Some((*pass, 0)),
                },
                Step::NextSubpass => match open {
                    Some((pass, 0)) if matches!(pass.pipelines(), PassId::GBuffer { .. }) => open = Some((pass, 1)),
                    _ => return Err(at("no G-buffer pass in its first subpass to move on from")),
                },
                Step::End => match open.take().map(|(pass, subpass)| (pass.pipelines(), subpass)) {
                    Some((PassId::GBuffer { .. }, 1))
                    | Some((PassId::Post | PassId::Edges | PassId::Shadow { .. }, 0)) => {}
                    _ => return Err(at("ends no pass, or a G-buffer pass before its shading subpass")),
                },
                Step::Draw(d) => {
                    let (pass, subpass) = open.ok_or_else(|| at("a draw outside any pass"))?;
                    let target = d.key.target();
                    if target != (Target { pass: pass.pipelines(), subpass }) {
                        return Err(at(&format!("its pipeline is made for {target:?}, drawn in {pass:?} {subpass}")));
                    }
                    d.key.check_draw(&d.draw).map_err(|e| at(&e))?;
                }
                Step::Simulate
                | Step::Splat
                | Step::CopyBackground
                | Step::CopyOutput
                | Step::Overlay
                | Step::Readback
                | Step::Pick(_) => {
                    if open.is_some() {
                        return Err(at("recorded inside a render pass"));
                    }
                }
            }
        }
        if open.is_some() {
            return Err("a render pass is never ended".into());
        }
        if stamps != Stamp::ALL {
            return Err(format!("timestamps {stamps:?}, expected each once in order {:?}", Stamp::ALL));
        }
        Ok(())
    }
}
