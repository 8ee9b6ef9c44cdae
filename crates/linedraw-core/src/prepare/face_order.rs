//! Per-vertex sums made face by face, as trimesh2's loops over faces make them, in parallel:
//! the normals' and point areas' pass ([`crate::prepare::normals`]) and the curvature and
//! derivative passes ([`crate::prepare::curvature`]) compute each face's terms once and add
//! each to its corner's vertex, so that every sum runs over its vertex's corners in corner
//! order (the corner lists' order, [`CornerLists`]).
//!
//! The faces go in parts ([`part_len`], [`in_parts`]), one thread each. A part adds straight
//! to the sums of the vertices whose first corner ([`first_corners`]) it holds, through an
//! atomic view of the sums ([`as_atomic_f32`]: each sum is added to by one thread at a time),
//! and keeps the terms of the others ([`Later`]: vertices whose sums an earlier part began) in
//! order; those are added after, part by part ([`add_later`]). So the sums have the bits of the
//! serial loop, whatever the parts and the thread count.

use crate::mesh::topology::CornerLists;
use crate::prepare::lanes::has_avx2;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// How the faces of one mesh go in parts for its passes, worked out once from the corner
/// lists and shared by the preparation's three passes (the normals', the curvature's, the
/// derivative's; each working it out again cost 0.7–1.5 ms a pass on Igea, 17–22 ms on the
/// 4.4M bunny): the parts' length, how many terms they keep, each vertex's first corner.
pub(crate) struct FaceParts {
    /// Number of faces.
    faces: usize,
    /// Faces per part where the kept terms fit: four parts a thread, of at least 4,096.
    part: usize,
    /// The corner terms that parts of `part` faces keep ([`kept_terms`]).
    kept: usize,
    /// Each vertex's first corner ([`first_corners`]).
    first: Vec<u32>,
}

impl FaceParts {
    /// The parts of `faces` faces whose corner lists are `topo`, for the current rayon pool.
    pub(crate) fn new(faces: usize, topo: &CornerLists) -> FaceParts {
        let part = faces.div_ceil(4 * rayon::current_num_threads()).max(4096);
        let (kept, first) = rayon::join(|| kept_terms(topo, part), || first_corners(topo));
        FaceParts {
            faces,
            part,
            kept,
            first,
        }
    }

    /// Parts of `part` faces whatever the terms they keep (for the tests that try any parts).
    #[cfg(test)]
    pub(crate) fn fixed(faces: usize, part: usize, topo: &CornerLists) -> FaceParts {
        FaceParts {
            faces,
            part,
            kept: 0,
            first: first_corners(topo),
        }
    }

    /// Faces per part of a pass whose kept terms take `term_bytes` each: four parts a
    /// thread, of at least 4,096 faces, where the terms the parts would keep for later fit in
    /// [`kept_bytes_max`]; else the whole mesh in one part (on one thread: faces numbered in
    /// no order near their vertices' would have most of their terms kept). The terms kept are
    /// those of the vertices on a part's border with earlier parts: 2.5–14% of the corners (2
    /// to 16 threads) on the Loop-subdivided bunnies, Igea and Lucy, a third to three quarters
    /// on the bunny and the dragon.
    pub(crate) fn part_len(&self, term_bytes: usize) -> usize {
        if self.kept * term_bytes <= kept_bytes_max(self.faces) {
            self.part
        } else {
            self.faces.max(1)
        }
    }

    /// Each vertex's first corner (`u32::MAX` for none), [`first_corners`].
    pub(crate) fn first_corners(&self) -> &[u32] {
        &self.first
    }
}

/// The most bytes a pass keeps terms in: 8 a face, or 64 MiB.
pub(crate) fn kept_bytes_max(faces: usize) -> usize {
    (8 * faces).max(64 << 20)
}

/// How many corner terms a pass would keep in parts of `part` faces: each vertex's corners
/// past the part of its first one (corners are sorted).
pub(crate) fn kept_terms(topo: &CornerLists, part: usize) -> usize {
    (0..topo.vertex_count())
        .into_par_iter()
        .with_min_len(4096)
        .map(|v| {
            let c = topo.corners(v);
            match c.first() {
                Some(&first) => {
                    let end = 3 * (first as usize / 3 / part + 1) * part;
                    c.len() - c.partition_point(|&x| (x as usize) < end)
                }
                None => 0,
            }
        })
        .sum()
}

/// Each vertex's first corner (`u32::MAX` for none): the part that holds it begins the
/// vertex's sum.
pub(crate) fn first_corners(topo: &CornerLists) -> Vec<u32> {
    (0..topo.vertex_count())
        .into_par_iter()
        .with_min_len(4096)
        .map(|v| topo.corners(v).first().copied().unwrap_or(u32::MAX))
        .collect()
}

/// Runs a pass over `faces` in parts of `part`, in parallel: `avx2` (the part's kernel
/// compiled for AVX2) where the CPU has it, else `plain`, each given the part's first face,
/// its faces and its list of kept terms; returns the lists, in part order.
pub(crate) fn in_parts<const N: usize>(
    faces: &[[u32; 3]],
    part: usize,
    plain: impl Fn(usize, &[[u32; 3]], &mut Vec<Later<N>>) + Sync,
    avx2: impl Fn(usize, &[[u32; 3]], &mut Vec<Later<N>>) + Sync,
) -> Vec<Vec<Later<N>>> {
    let use_avx2 = has_avx2();
    let part = part.max(1);
    faces
        .par_chunks(part)
        .enumerate()
        .map(|(k, fs)| {
            let mut later = Vec::new();
            if use_avx2 {
                avx2(k * part, fs, &mut later)
            } else {
                plain(k * part, fs, &mut later)
            }
            later
        })
        .collect()
}

/// A weighted corner term (N components) kept for a vertex whose sum an earlier part began.
pub(crate) struct Later<const N: usize> {
    /// The vertex.
    pub(crate) vertex: u32,
    /// The term, weighted.
    pub(crate) term: [f32; N],
}

/// Adds `term` to the `N` sums of vertex `v` in `acc` ([`as_atomic_f32`]), one thread at a
/// time on each sum.
#[inline(always)]
pub(crate) fn add_term<const N: usize>(acc: &[AtomicU32], v: usize, term: [f32; N]) {
    for (s, t) in acc[N * v..N * v + N].iter().zip(term) {
        let x = f32::from_bits(s.load(Ordering::Relaxed)) + t;
        s.store(x.to_bits(), Ordering::Relaxed);
    }
}

/// Adds `term` to vertex `v`'s sums in `acc` ([`add_term`]) where the vertex's first corner,
/// `first[v]`, is at `own_from` or later (in this part), else keeps it in `later` (an earlier
/// part holds the vertex's first corner: it has one here or before).
#[inline(always)]
pub(crate) fn add_or_keep<const N: usize>(
    acc: &[AtomicU32],
    first: &[u32],
    own_from: u32,
    v: u32,
    term: [f32; N],
    later: &mut Vec<Later<N>>,
) {
    if first[v as usize] >= own_from {
        add_term(acc, v as usize, term);
    } else {
        later.push(Later { vertex: v, term });
    }
}

/// `sums` as atomics, for a pass in which each is added to by one thread at a time (relaxed
/// loads and stores of the f32 bits: plain moves on x86-64 and ARM).
pub(crate) fn as_atomic_f32(sums: &mut [f32]) -> &[AtomicU32] {
    // SAFETY: `AtomicU32` has the same size and alignment as `f32` and `u32`, every bit
    // pattern is valid for each, and the exclusive borrow keeps every other access out while
    // the atomic view lives.
    unsafe { &*(sums as *mut [f32] as *const [AtomicU32]) }
}

/// Adds the kept terms to the sums `acc` (N a vertex), part by part in order; in parallel
/// over ranges of vertices, each range taking the terms of its own vertices.
pub(crate) fn add_later<const N: usize>(acc: &mut [[f32; N]], later: &[Vec<Later<N>>]) {
    let range = acc.len().div_ceil(rayon::current_num_threads()).max(4096);
    acc.par_chunks_mut(range).enumerate().for_each(|(r, sums)| {
        let lo = (r * range) as u32;
        let n = sums.len() as u32;
        for t in later.iter().flatten() {
            let i = t.vertex.wrapping_sub(lo);
            if i < n {
                for (x, term) in sums[i as usize].iter_mut().zip(t.term) {
                    *x += term;
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_terms_are_the_corners_past_their_first_corners_part() {
        let mut m = crate::mesh::shapes::builtin("blob").unwrap();
        // A face far from its vertices' others, and a vertex of no face.
        m.faces.push([0, 1, 2]);
        let nv = m.positions.len() + 1;
        let topo = CornerLists::build(nv, &m.faces);
        for part in [1, 7, 100, m.faces.len() / 2 + 1, m.faces.len()] {
            let kept = m
                .faces
                .iter()
                .enumerate()
                .flat_map(|(i, t)| t.iter().map(move |&v| (i, v)))
                .filter(|&(i, v)| topo.corners(v as usize)[0] as usize / 3 / part != i / part)
                .count();
            assert_eq!(kept_terms(&topo, part), kept, "parts of {part}");
        }
        assert_eq!(kept_terms(&topo, m.faces.len()), 0);
        assert_eq!(first_corners(&topo)[nv - 1], u32::MAX);
    }

    #[test]
    fn sums_in_parts_equal_the_serial_sums_bit_for_bit() {
        // Terms of mixed magnitudes and signs, summed face by face into each vertex's sum: the
        // serial loop, then in parts (straight where a part holds the first corner, else kept
        // and added after).
        let m = crate::mesh::shapes::builtin("blob").unwrap();
        let topo = CornerLists::build(m.positions.len(), &m.faces);
        let term = |f: usize, j: usize| {
            let x = ((f * 7919 + j * 104729) % 1000) as f32 - 500.0;
            [x * 1e-3, x * 1e5, 1.0 / (x + 0.5)]
        };
        let mut serial = vec![[0.0f32; 3]; m.positions.len()];
        for (f, t) in m.faces.iter().enumerate() {
            for (j, &v) in t.iter().enumerate() {
                for (s, x) in serial[v as usize].iter_mut().zip(term(f, j)) {
                    *s += x;
                }
            }
        }
        let bits =
            |a: &[[f32; 3]]| -> Vec<[u32; 3]> { a.iter().map(|s| s.map(f32::to_bits)).collect() };
        let first = first_corners(&topo);
        for part in [1, 5, 64, m.faces.len()] {
            let mut acc = vec![[0.0f32; 3]; m.positions.len()];
            let view = as_atomic_f32(acc.as_flattened_mut());
            let run = |lo: usize, fs: &[[u32; 3]], later: &mut Vec<Later<3>>| {
                for (k, t) in fs.iter().enumerate() {
                    for (j, &v) in t.iter().enumerate() {
                        let x = term(lo + k, j);
                        if first[v as usize] >= (3 * lo) as u32 {
                            add_term(view, v as usize, x);
                        } else {
                            later.push(Later { vertex: v, term: x });
                        }
                    }
                }
            };
            let later = in_parts(&m.faces, part, run, run);
            add_later(&mut acc, &later);
            assert_eq!(bits(&acc), bits(&serial), "parts of {part}");
        }
    }
}
