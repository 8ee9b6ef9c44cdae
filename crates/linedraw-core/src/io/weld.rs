//! Welding vertices by exact position, for the formats that store every face's corners
//! separately (STL) or split every seam (glTF).
//!
//! Two positions weld when their `f32` x, y and z are bitwise equal, `-0.0` counted as `0.0`
//! (so NaN never welds; the readers refuse non-finite coordinates before welding). Welded
//! vertices are numbered in order of first appearance.

use glam::Vec3;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

/// Multiplicative hash (FxHash) for the welding map: fast, and the keys are not adversarial
/// enough to matter.
#[derive(Default)]
struct Fx(u64);

impl Hasher for Fx {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.add(b as u64);
        }
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

impl Fx {
    #[inline]
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

#[derive(PartialEq, Eq, Clone, Copy)]
struct Key([u32; 3]);

impl Hash for Key {
    fn hash<H: Hasher>(&self, h: &mut H) {
        h.write_u64(((self.0[0] as u64) << 32) | self.0[1] as u64);
        h.write_u32(self.0[2]);
    }
}

/// Numbers distinct positions in order of first appearance.
pub(crate) struct Welder {
    map: HashMap<Key, u32, BuildHasherDefault<Fx>>,
    positions: Vec<Vec3>,
}

impl Welder {
    /// A welder with room for `cap` distinct positions.
    pub(crate) fn new(cap: usize) -> Self {
        Self {
            map: HashMap::with_capacity_and_hasher(cap, Default::default()),
            positions: Vec::with_capacity(cap),
        }
    }

    /// The index of position `p`: that of an earlier bitwise-equal position, else the next.
    #[inline]
    pub(crate) fn index(&mut self, p: Vec3) -> u32 {
        let bits = |c: f32| if c == 0.0 { 0u32 } else { c.to_bits() };
        let key = Key([bits(p.x), bits(p.y), bits(p.z)]);
        let next = self.positions.len() as u32;
        let positions = &mut self.positions;
        *self.map.entry(key).or_insert_with(|| {
            positions.push(p);
            next
        })
    }

    /// The number of distinct positions so far.
    pub(crate) fn len(&self) -> usize {
        self.positions.len()
    }

    /// The distinct positions, in order of first appearance.
    pub(crate) fn into_positions(self) -> Vec<Vec3> {
        self.positions
    }
}
