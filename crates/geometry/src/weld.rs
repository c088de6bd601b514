//! Welding: one index per distinct vertex position (mesh files repeat a corner per
//! triangle, or split it by normal or texture coordinate).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use nalgebra::Vector3;

/// Gives each distinct position one index, in order of first appearance. Positions are
/// equal when their coordinates are (bit for bit, -0 and +0 alike).
#[derive(Debug, Default)]
pub struct Welder {
    index: HashMap<Key, u32, BuildHasherDefault<KeyHasher>>,
    vertices: Vec<Vector3<f64>>,
}

impl Welder {
    /// A welder with room for `n` distinct positions.
    pub fn with_capacity(n: usize) -> Welder {
        Welder {
            index: HashMap::with_capacity_and_hasher(n, BuildHasherDefault::default()),
            vertices: Vec::with_capacity(n),
        }
    }

    /// The index of `v`'s position: a new one the first time it is seen.
    pub fn index(&mut self, v: &Vector3<f64>) -> u32 {
        // `+ 0.0` makes -0 and +0 one key.
        let key = Key(v.map(|x| (x + 0.0).to_bits()).into());
        let next = self.vertices.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.vertices.push(*v);
            next
        })
    }

    /// The distinct positions, by index.
    pub fn into_vertices(self) -> Vec<Vector3<f64>> {
        self.vertices
    }
}

/// A position's coordinates as bits, hashed by a multiply-xor per word and splitmix64's
/// finaliser ([`KeyHasher`]). SipHash, the standard library's default, cost more than the
/// rest of a weld; these keys are not chosen by an adversary that could make them
/// collide, and a collision costs time, not correctness.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key([u64; 3]);

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        let h = self.0.iter().fold(0u64, |h, &x| {
            (h ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(29)
        });
        state.write_u64(h);
    }
}

/// The hasher of [`Key`]: its one word through splitmix64's finaliser.
#[derive(Debug, Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        let mut z = self.0 ^ x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        self.0 = z ^ (z >> 31);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_positions_share_an_index_and_signed_zeros_are_one() {
        let mut w = Welder::with_capacity(4);
        let a = w.index(&Vector3::new(0.0, 1.0, 2.0));
        let b = w.index(&Vector3::new(-0.0, 1.0, 2.0));
        let c = w.index(&Vector3::new(0.0, 1.0, 2.0 + f64::EPSILON * 2.0));
        let d = w.index(&Vector3::new(0.0, 1.0, 2.0));
        assert_eq!((a, b, c, d), (0, 0, 1, 0));
        let v = w.into_vertices();
        assert_eq!(v.len(), 2);
        assert_eq!(v[1].z, 2.0 + f64::EPSILON * 2.0);
    }

    #[test]
    fn many_distinct_positions_keep_their_order() {
        // A grid whose coordinates share their low bits (multiples of 1/8): the hash
        // must still tell them apart (a weak one would only be slow, so check order and
        // count, which any hash must get right).
        let mut w = Welder::default();
        let mut n = 0;
        for i in 0..40 {
            for j in 0..40 {
                let p = Vector3::new(f64::from(i) / 8.0, f64::from(j) / 8.0, 0.0);
                assert_eq!(w.index(&p), n);
                n += 1;
            }
        }
        assert_eq!(w.index(&Vector3::new(1.0 / 8.0, 0.0, 0.0)), 40);
        assert_eq!(w.into_vertices().len(), 1600);
    }
}
