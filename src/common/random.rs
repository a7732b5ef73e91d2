//! Counter-based random numbers for the particles (Salmon et al., SC 2011): every number is a
//! hash of (seed, slot, generation, index), so the GPU simulation and the f64 reference draw the
//! same ones.

/// The PCG hash (Jarzynski & Olano, "Hash Functions for GPU Rendering", JCGT 2020): one
/// round of a PCG generator's state update and output permutation, as a stateless function.
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Emitter `index`'s seed under the simulation seed.
pub fn emitter_seed(seed: u32, index: usize) -> u32 {
    pcg(seed.wrapping_add((index as u32).wrapping_mul(0x9E37_79B9)))
}

/// The key of the particle in `slot` in its `generation`-th use: all its random numbers
/// follow from it, so a particle depends on (seed, slot, generation) and nothing else.
pub fn particle_key(seed: u32, slot: u32, generation: u32) -> u32 {
    pcg(pcg(seed ^ slot) ^ generation.wrapping_mul(0x85EB_CA6B))
}

/// Random number `j` of a particle, in [0, 1) with 24 bits (exact in f32 and f64).
pub fn uniform(key: u32, j: u32) -> f64 {
    (pcg(key.wrapping_add(j.wrapping_mul(0x9E37_79B9))) >> 8) as f64 * (1.0 / 16_777_216.0)
}
