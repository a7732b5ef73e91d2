//! Where the frame's build puts what it makes per draw: the node blocks (straight into the
//! frame slot's mapped node buffer, by streaming stores) and the draws' sort keys (as runs of
//! equal keys, which become the instanced batches), and the prefetch of the nodes it reads.
//! At 100,000 nodes the build is bound by memory traffic, and these are the bytes it moves.

use super::frame_data::{Draw, DrawClass};
use super::uniforms::NodeUniform;

/// Where a frame's node blocks are: its own (one copy uploads them all), or already in frame
/// slot `slot`'s node buffer, written there by the build (`build_into`): at 100,000 nodes the
/// copy was a tenth of a megabyte per thousand nodes to read and write again.
#[derive(Clone, Debug)]
pub enum NodeBlocks {
    Owned(Vec<NodeUniform>),
    InPlace { slot: usize, count: usize },
}

/// The build's sink for node blocks: a mapped slice while it has room, else (and always without
/// one) a vector — a frame with more draws than the slice holds moves what it wrote there.
pub(super) struct NodeSink<'a> {
    mapped: Option<(usize, &'a mut [NodeUniform])>,
    owned: Vec<NodeUniform>,
    len: usize,
}

impl<'a> NodeSink<'a> {
    pub(super) fn new(mapped: Option<(usize, &'a mut [NodeUniform])>, expected: usize) -> Self {
        let owned = if mapped.is_some() { Vec::new() } else { Vec::with_capacity(expected) };
        Self { mapped, owned, len: 0 }
    }

    #[inline]
    pub(super) fn push(&mut self, block: NodeUniform) {
        if let Some((_, slice)) = &mut self.mapped {
            if let Some(slot) = slice.get_mut(self.len) {
                write_streaming(slot, &block);
                self.len += 1;
                return;
            }
            // Out of room: the rest goes to a vector, after what the slice holds.
            self.owned = slice[..self.len].to_vec();
            self.mapped = None;
        }
        self.owned.push(block);
        self.len += 1;
    }

    /// Puts block `order[i]` at position i.
    pub(super) fn permute(&mut self, order: &[usize]) {
        match &mut self.mapped {
            Some((_, slice)) => {
                store_fence();
                let before = slice[..self.len].to_vec();
                for (dst, &i) in slice.iter_mut().zip(order) {
                    *dst = before[i];
                }
            }
            None => self.owned = order.iter().map(|&i| self.owned[i]).collect(),
        }
    }

    pub(super) fn finish(self) -> NodeBlocks {
        if self.mapped.is_some() {
            store_fence();
        }
        match self.mapped {
            Some((slot, _)) => NodeBlocks::InPlace { slot, count: self.len },
            None => NodeBlocks::Owned(self.owned),
        }
    }
}

/// Writes `block` to `dst` with non-temporal (streaming) stores where `dst` is 16-byte
/// aligned. The build writes each node block once and never reads it back, so a plain store's
/// read for ownership (fetching the lines it overwrites) only spends memory bandwidth — the
/// build's bound at large node counts.
/// On mapped write-combined memory, streaming stores are also the way to fill whole lines.
/// [`store_fence`] orders them before anything reads the blocks.
#[inline(always)]
fn write_streaming(dst: &mut NodeUniform, block: &NodeUniform) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
        const _: () = assert!(std::mem::size_of::<NodeUniform>() % 16 == 0);
        let (to, from) = (dst as *mut NodeUniform as *mut f32, block as *const NodeUniform as *const f32);
        if to as usize % 16 == 0 {
            for lane in 0..std::mem::size_of::<NodeUniform>() / 16 {
                // SAFETY: NodeUniform is plain f32/u32 data (Pod) and a multiple of 16 bytes;
                // `to` is 16-byte aligned and valid for writes of one block (it is `dst`), and
                // each 16-byte lane read from `block` lies within it. SSE is part of x86_64.
                unsafe { _mm_stream_ps(to.add(4 * lane), _mm_loadu_ps(from.add(4 * lane))) };
            }
            return;
        }
    }
    *dst = *block;
}

/// Makes the streaming stores of [`write_streaming`] visible before the stores that follow
/// (the submit that hands the blocks to the device, the in-place sort's reads).
#[inline]
fn store_fence() {
    // SAFETY: a store fence has no preconditions; SSE is part of x86_64.
    #[cfg(target_arch = "x86_64")]
    unsafe {
        std::arch::x86_64::_mm_sfence()
    };
}

/// A draw's sort key: its class, then the rank of its mesh and index range (by first
/// appearance).
pub(super) type DrawKey = (DrawClass, usize);

/// The build's sort keys as runs of equal keys, noted as the draws are pushed. Where the
/// scene's order already groups its draws (the generators' grids, files written depth-first)
/// the runs are the frame's batches: no key is stored per draw and no second pass reads them
/// (at 100,000 nodes a 16-byte key per draw was written, then read twice).
#[derive(Default)]
pub(super) struct KeyRuns {
    /// (key, index of the run's first draw), in draw order.
    runs: Vec<(DrawKey, usize)>,
    /// Some run's key is less than the run's before it.
    out_of_order: bool,
}

impl KeyRuns {
    /// Notes the key of draw `index` (pushed in order).
    #[inline]
    pub(super) fn push(&mut self, key: DrawKey, index: usize) {
        match self.runs.last() {
            Some((last, _)) if *last == key => {}
            last => {
                self.out_of_order |= last.is_some_and(|(last, _)| *last > key);
                self.runs.push((key, index));
            }
        }
    }

    /// Plain before wooden (early depth tests spare the noise where plain objects cover it),
    /// then by mesh and index range (ranked by first appearance), so nodes sharing a mesh draw
    /// as one instanced call; in scene order within (a stable sort), and not sorted at all
    /// where the scene's order already groups them. Returns the runs as batches.
    pub(super) fn into_batches(
        self,
        draws: &mut Vec<Draw>,
        nodes: &mut NodeSink,
    ) -> Vec<(DrawClass, std::ops::Range<usize>)> {
        let ends = |runs: &[(DrawKey, usize)], len: usize| -> Vec<(DrawClass, std::ops::Range<usize>)> {
            (runs.iter().enumerate())
                .map(|(i, &((class, _), start))| (class, start..runs.get(i + 1).map_or(len, |r| r.1)))
                .collect()
        };
        if !self.out_of_order {
            return ends(&self.runs, draws.len());
        }
        let mut keys = Vec::with_capacity(draws.len());
        for (key, range) in self.runs.iter().map(|r| r.0).zip(ends(&self.runs, draws.len())) {
            keys.extend(std::iter::repeat_n(key, range.1.len()));
        }
        let mut order: Vec<usize> = (0..draws.len()).collect();
        order.sort_by_key(|&i| keys[i]);
        *draws = order.iter().map(|&i| draws[i]).collect();
        nodes.permute(&order);
        let mut sorted = KeyRuns::default();
        for (index, &i) in order.iter().enumerate() {
            sorted.push(keys[i], index);
        }
        ends(&sorted.runs, draws.len())
    }
}

/// How many nodes ahead of the one it builds the frame's build asks for the next one's cache
/// lines: about the time one node takes against a fetch from the last-level cache.
pub(super) const PREFETCH_AHEAD: usize = 6;

/// Asks the CPU to fetch what the build reads of `node` (its first three cache lines:
/// `graph::Node`'s layout) before it is needed. At 100,000 nodes the walk waited on each
/// node's lines in turn (the stride, 320 bytes of which it reads 192, defeats the hardware
/// prefetcher).
#[inline(always)]
pub(super) fn prefetch_node(node: &crate::scene::graph::Node) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = node as *const crate::scene::graph::Node as *const i8;
        // SAFETY: a prefetch is a hint that never faults; the three addresses lie within
        // `node` (`Node` is 320 bytes, aligned to 64).
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p);
            _mm_prefetch::<_MM_HINT_T0>(p.add(64));
            _mm_prefetch::<_MM_HINT_T0>(p.add(128));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = node;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::cull::Cull;
    use crate::render::draws::{MeshKey, Outline};

    /// The runs noted while pushing give what a stable sort of per-draw keys gives: the same
    /// order of draws and blocks and, as batches, the maximal runs of equal keys — for keys
    /// already grouped and for keys in any order.
    #[test]
    fn key_runs_batch_as_a_stable_sort_of_the_keys() {
        let mut seed = 99u64;
        let mut random = move |n: u64| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) % n) as usize
        };
        for case in 0..300 {
            let len = random(40);
            let mut keys: Vec<DrawKey> = (0..len)
                .map(|_| {
                    let class = random(3);
                    (
                        DrawClass {
                            wood: class == 1,
                            sphere: false,
                            cull: Cull::None,
                            textured: false,
                            masked: false,
                            texels: false,
                            outline: if class == 2 { Outline::Plane } else { Outline::None },
                        },
                        random(3),
                    )
                })
                .collect();
            if case % 3 == 0 {
                keys.sort();
            }
            let draw = |node_id| Draw {
                node_id,
                mesh: MeshKey::Cube,
                wood: false,
                sphere: false,
                cull: Cull::None,
                outline: Outline::None,
                range: None,
                textured: false,
                masked: false,
                texels: false,
            };
            let mut draws: Vec<Draw> = (0..len).map(draw).collect();
            let (mut runs, mut sink) = (KeyRuns::default(), NodeSink::new(None, len));
            for (i, &key) in keys.iter().enumerate() {
                runs.push(key, i);
                sink.push(NodeUniform { bits: i as u32, ..NodeUniform::default() });
            }
            let batches = runs.into_batches(&mut draws, &mut sink);
            let mut order: Vec<usize> = (0..len).collect();
            order.sort_by_key(|&i| keys[i]);
            assert_eq!(draws.iter().map(|d| d.node_id).collect::<Vec<_>>(), order, "case {case}");
            let NodeBlocks::Owned(blocks) = sink.finish() else { panic!("no slice: owned") };
            assert_eq!(blocks.iter().map(|b| b.bits as usize).collect::<Vec<_>>(), order, "case {case}");
            let sorted: Vec<DrawKey> = order.iter().map(|&i| keys[i]).collect();
            let mut expected = Vec::new();
            let mut start = 0;
            for run in sorted.chunk_by(|a, b| a == b) {
                expected.push((run[0].0, start..start + run.len()));
                start += run.len();
            }
            assert_eq!(batches, expected, "case {case}");
        }
    }
}
