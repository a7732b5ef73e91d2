//! What a frame keeps of its shapes' edges, chosen on the CPU as the frame's data is built
//! (`frame_data`): mesh anti-aliasing's edges ([`mesh_edges`]) and the object-space contour
//! lines' segments ([`lines`]), in one list that the edge stream uploads (`render::edge_stream`)
//! and the passes of the same names draw (`passes::mesh_edges`, `passes::lines`).

pub mod lines;
pub mod mesh_edges;

use crate::render::edge_stream::GpuEdge;

/// The edges a frame draws: the kept records of every draw, one run each — mesh
/// anti-aliasing's in `draws`, the object-space contour lines' ([`lines`]) in `lines`.
#[derive(Clone, Debug, Default)]
pub struct EdgeList {
    pub records: Vec<GpuEdge>,
    pub draws: Vec<EdgeDraw>,
    pub lines: Vec<EdgeDraw>,
}

/// One draw's kept edges: `records[first..first + count]`, with the node block of draw `draw`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EdgeDraw {
    pub draw: u32,
    pub first: u32,
    pub count: u32,
}
