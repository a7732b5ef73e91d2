//! A fast 64-bit digest of what a cached GPU result depends on (FxHash's multiply–rotate step,
//! as rustc's hash maps use): equal inputs give equal digests within a run; a change of any
//! input changes the digest but for a 2⁻⁶⁴ chance. Not for untrusted input (no keying).

use std::hash::Hasher;

#[derive(Clone, Copy, Debug, Default)]
pub struct Digest(u64);

const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl Digest {
    /// Every component of `m`, bit for bit.
    pub fn matrix(&mut self, m: &glam::DMat4) {
        for x in m.to_cols_array() {
            self.write_u64(x.to_bits());
        }
    }
}

impl Hasher for Digest {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(K);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::Hash;

    fn of(v: impl Hash) -> u64 {
        let mut d = Digest::default();
        v.hash(&mut d);
        d.finish()
    }

    #[test]
    fn equal_inputs_agree_and_a_changed_bit_differs() {
        assert_eq!(of((1u32, 2.5f64.to_bits())), of((1u32, 2.5f64.to_bits())));
        assert_ne!(of((1u32, 2.5f64.to_bits())), of((1u32, 2.5000000000000004f64.to_bits())));
        assert_ne!(of((1u32, 2u32)), of((2u32, 1u32)), "order counts");
        let (mut a, mut b) = (Digest::default(), Digest::default());
        a.matrix(&glam::DMat4::IDENTITY);
        b.matrix(&glam::DMat4::from_translation(glam::DVec3::new(0.0, 1e-12, 0.0)));
        assert_ne!(a.finish(), b.finish());
    }
}
