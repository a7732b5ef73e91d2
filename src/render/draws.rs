//! The draw list's vocabulary: which mesh a draw uses, what selects its pipeline, which
//! outline analytic anti-aliasing follows.

use super::cull::Cull;
use crate::scene::graph::NodeId;
use crate::shader_interface::{COVERAGE_CUBE, COVERAGE_NONE, COVERAGE_PLANE, COVERAGE_SPHERE};

/// Which GPU mesh a draw uses. Generated shapes are unit-sized and scaled by the node matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshKey {
    Sphere {
        slices: u32,
        stacks: u32,
    },
    Plane,
    Cube,
    /// A scene mesh, by its `MeshData::id` (not its index: indices repeat across scenes).
    Loaded(u64),
}

#[derive(Clone, Copy, Debug)]
pub struct Draw {
    /// The scene node this draw shows.
    pub node_id: NodeId,
    pub mesh: MeshKey,
    /// Drawn with the procedural-wood pipeline variant.
    pub wood: bool,
    /// A generated sphere shaded as the exact analytic sphere (ray per pixel).
    pub sphere: bool,
    /// Which faces the rasterizer may skip.
    pub cull: Cull,
    /// The analytic shape whose exact outline the analytic anti-aliasing follows.
    pub outline: Outline,
    /// Indices drawn (first, count); `None`: the whole mesh.
    pub range: Option<(u32, u32)>,
    /// The mesh's surface attributes (texture coordinates and colours, vertex binding 1) are
    /// bound: its vertex colours multiply the base colour, its material's image is sampled.
    pub textured: bool,
    /// Its material cuts out the pixels under its alpha cutoff.
    pub masked: bool,
    /// Its material's metalness, roughness, occlusion or emission come from textures: it
    /// writes the G-buffer's material texel.
    pub texels: bool,
}

/// What selects a draw's geometry pipeline. Ordered as the draws are sorted: plain before
/// wooden, so early depth tests spare the wood noise the pixels plain objects cover.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DrawClass {
    pub wood: bool,
    /// A generated sphere shaded as the exact analytic sphere.
    pub sphere: bool,
    pub cull: Cull,
    /// Vertex binding 1 read: an image texture sampled through the mesh's coordinates, vertex
    /// colours multiplied in.
    pub textured: bool,
    /// Pixels under the material's alpha cutoff discarded (no early depth test).
    pub masked: bool,
    /// The material texel written (`Draw::texels`).
    pub texels: bool,
    pub outline: Outline,
}

impl Draw {
    pub fn class(&self) -> DrawClass {
        DrawClass {
            wood: self.wood,
            sphere: self.sphere,
            cull: self.cull,
            textured: self.textured,
            masked: self.masked,
            texels: self.texels,
            outline: self.outline,
        }
    }
}

/// The analytic shape whose exact outline analytic anti-aliasing follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outline {
    /// None: the draw keeps one sample.
    #[default]
    None,
    /// An analytic sphere's silhouette.
    Sphere,
    /// A plane's edges.
    Plane,
    /// The hull of a cube's projected corners.
    Cube,
}

impl Outline {
    /// The shaders' `COVERAGE_*` value.
    pub fn code(self) -> u32 {
        match self {
            Outline::None => COVERAGE_NONE,
            Outline::Sphere => COVERAGE_SPHERE,
            Outline::Plane => COVERAGE_PLANE,
            Outline::Cube => COVERAGE_CUBE,
        }
    }
}
