//! The surface's vertex order: vertices renumbered in order of first use by the faces, for
//! locality.
//!
//! The preparation's face-by-face passes read each face's three vertices; where the file
//! numbers its vertices far from the order the faces use them (a Loop-subdivided mesh puts the
//! new edge vertices after all the old ones; many scans list vertices in scan order and faces
//! in another), those reads scatter over the whole vertex arrays. Renumbering the vertices in
//! order of their first corner makes the vertices of nearby faces nearby in memory: the 4.4M
//! face bunny of three Loop levels prepares ~1.4x faster so. Faces keep their order, and each
//! vertex its corners in the same order, so every per-vertex sum (trimesh2's face order) has
//! the same bits; the [`Surface`](crate::Surface) keeps the map back to the file's numbers
//! ([`Surface::file_vertex_ids`](crate::Surface::file_vertex_ids)) and numbers its edges by the
//! file's vertex numbers, so that nothing a user sees changes.
//!
//! ```
//! use linedraw_core::mesh::vertex_order::VertexOrder;
//! // Face 0 uses vertex 2 first, then 0, then 3; face 1 then uses 1.
//! let faces = [[2, 0, 3], [3, 0, 1]];
//! let order = VertexOrder::first_use(4, &faces).expect("not in first-use order");
//! assert_eq!(order.file_of, [2, 0, 3, 1]);
//! assert_eq!(order.surface_of, [1, 3, 0, 2]);
//! // Faces already in first-use order need no map.
//! assert!(VertexOrder::first_use(4, &[[0, 1, 2], [2, 1, 3]]).is_none());
//! ```

use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// A renumbering of a mesh's vertices: `file_of[s]` is the file's number of surface vertex
/// `s`, and `surface_of[i]` the surface's number of file vertex `i` (the two are inverse
/// permutations of `0..vertex_count`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VertexOrder {
    /// For each surface vertex, its index in the file.
    pub file_of: Vec<u32>,
    /// For each file vertex, its index in the surface.
    pub surface_of: Vec<u32>,
}

/// Faces a block of the first-use check takes (a rayon task's share).
const CHECK_BLOCK: usize = 1 << 14;

impl VertexOrder {
    /// The first-use order of `vertex_count` vertices under `faces`: vertices numbered in the
    /// order of their first corner (`3 * face + j`), then the vertices no face uses, in file
    /// order. `None` where that is the file's order already (so that no copy is made). Every
    /// index must be below `vertex_count` (panics otherwise; the loaders guarantee it).
    pub fn first_use(vertex_count: usize, faces: &[[u32; 3]]) -> Option<VertexOrder> {
        if in_first_use_order(vertex_count, faces) {
            return None;
        }
        let corners = faces.as_flattened().iter().map(|&v| (v, None));
        Some(Self::numbered(vertex_count, corners))
    }

    /// [`Self::first_use`], with `faces` renumbered in place to the surface's vertex ids in the
    /// same pass where it gives an order (else they are left as they are).
    pub fn renumber_first_use(vertex_count: usize, faces: &mut [[u32; 3]]) -> Option<VertexOrder> {
        if in_first_use_order(vertex_count, faces) {
            return None;
        }
        let corners = faces.as_flattened_mut().iter_mut().map(|c| (*c, Some(c)));
        Some(Self::numbered(vertex_count, corners))
    }

    /// The first-use order of the vertices of `corners` (one thread, one pass), each given
    /// with the place, if any, to write its surface id to.
    fn numbered<'a>(
        vertex_count: usize,
        corners: impl Iterator<Item = (u32, Option<&'a mut u32>)>,
    ) -> VertexOrder {
        const NEW: u32 = u32::MAX;
        let mut surface_of = vec![NEW; vertex_count];
        let mut file_of = Vec::with_capacity(vertex_count);
        for (v, out) in corners {
            let s = &mut surface_of[v as usize];
            if *s == NEW {
                *s = file_of.len() as u32;
                file_of.push(v);
            }
            if let Some(out) = out {
                *out = *s;
            }
        }
        for (v, s) in surface_of.iter_mut().enumerate() {
            if *s == NEW {
                *s = file_of.len() as u32;
                file_of.push(v as u32);
            }
        }
        VertexOrder {
            file_of,
            surface_of,
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.file_of.len()
    }

    /// A per-vertex array in file order, `values`, put in surface order (in parallel).
    pub fn to_surface<T: Copy + Send + Sync>(&self, values: &[T]) -> Vec<T> {
        self.file_of
            .par_iter()
            .with_min_len(4096)
            .map(|&i| values[i as usize])
            .collect()
    }

    /// A per-vertex array in surface order, `values`, put back in file order (in parallel).
    pub fn to_file<T: Copy + Send + Sync>(&self, values: &[T]) -> Vec<T> {
        self.surface_of
            .par_iter()
            .with_min_len(4096)
            .map(|&s| values[s as usize])
            .collect()
    }
}

/// The inverse of the permutation `p` of `0..p.len()` (in parallel).
pub fn inverse(p: &[u32]) -> Vec<u32> {
    let inv: Vec<AtomicU32> = (0..p.len()).map(|_| AtomicU32::new(0)).collect();
    p.par_iter()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(s, &i)| inv[i as usize].store(s as u32, Ordering::Relaxed));
    // (Collected in place: the two element types have the same layout.)
    inv.into_iter().map(AtomicU32::into_inner).collect()
}

/// Whether `faces` use their vertices in first-use order already: each corner's vertex is at
/// most one above every vertex before it (so that the vertices used are `0..k` in order of
/// first use and the unused ones come after). In parallel: each block's largest vertex, then
/// each block checked against the largest before it.
fn in_first_use_order(vertex_count: usize, faces: &[[u32; 3]]) -> bool {
    let corners = faces.as_flattened();
    let blocks: Vec<&[u32]> = corners.chunks(3 * CHECK_BLOCK).collect();
    let block_max: Vec<Option<u32>> = blocks.par_iter().map(|b| b.iter().copied().max()).collect();
    // The largest vertex before each block, plus one (0 before any).
    let mut before = Vec::with_capacity(blocks.len());
    let mut next = 0u32;
    for m in &block_max {
        before.push(next);
        if let Some(m) = m {
            next = next.max(m.saturating_add(1));
        }
    }
    let ordered = blocks.par_iter().zip(&before).all(|(b, &next)| {
        let mut next = next;
        for &v in b.iter() {
            if v > next {
                return false;
            }
            next = next.max(v + 1);
        }
        true
    });
    ordered && (next as usize) <= vertex_count
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first-use order by its definition, one corner at a time.
    fn first_use_by_definition(nv: usize, faces: &[[u32; 3]]) -> Vec<u32> {
        let mut seen = vec![false; nv];
        let mut order: Vec<u32> = Vec::new();
        for &v in faces.as_flattened() {
            if !std::mem::replace(&mut seen[v as usize], true) {
                order.push(v);
            }
        }
        order.extend((0..nv as u32).filter(|&v| !seen[v as usize]));
        order
    }

    fn shuffled(nv: usize, seed: u64) -> Vec<u32> {
        let mut p: Vec<u32> = (0..nv as u32).collect();
        let mut q = seed;
        for i in (1..nv).rev() {
            q = q
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            p.swap(i, (q >> 33) as usize % (i + 1));
        }
        p
    }

    #[test]
    fn first_use_matches_its_definition_and_inverts() {
        let m = crate::mesh::shapes::torus(1.0, 0.4, 40, 24);
        let nv = m.positions.len() + 3; // three vertices no face uses
        for seed in 0..4 {
            let p = shuffled(nv, seed);
            let faces: Vec<[u32; 3]> = m.faces.iter().map(|f| f.map(|v| p[v as usize])).collect();
            let o = VertexOrder::first_use(nv, &faces).expect("a shuffle is out of order");
            assert_eq!(o.file_of, first_use_by_definition(nv, &faces));
            for (s, &i) in o.file_of.iter().enumerate() {
                assert_eq!(o.surface_of[i as usize] as usize, s);
            }
            // Renumbered, the faces are in first-use order, and name the same points.
            let pos: Vec<u32> = (0..nv as u32).map(|v| v * 7).collect();
            let renumbered: Vec<[u32; 3]> = faces
                .iter()
                .map(|f| f.map(|v| o.surface_of[v as usize]))
                .collect();
            assert!(VertexOrder::first_use(nv, &renumbered).is_none());
            // The one-pass renumbering: the same order and faces.
            let mut in_place = faces.clone();
            assert_eq!(
                VertexOrder::renumber_first_use(nv, &mut in_place).as_ref(),
                Some(&o)
            );
            assert_eq!(in_place, renumbered);
            assert_eq!(VertexOrder::renumber_first_use(nv, &mut in_place), None);
            assert_eq!(in_place, renumbered, "faces in order are left as they are");
            let moved = o.to_surface(&pos);
            for (a, b) in faces.iter().zip(&renumbered) {
                assert_eq!(a.map(|v| pos[v as usize]), b.map(|v| moved[v as usize]));
            }
            assert_eq!(o.to_file(&moved), pos);
            assert_eq!(inverse(&o.file_of), o.surface_of);
        }
    }

    #[test]
    fn the_check_sees_one_vertex_out_of_order_in_any_block() {
        // Four blocks' worth of faces in first-use order...
        let n = 4 * CHECK_BLOCK + 17;
        let faces: Vec<[u32; 3]> = (0..n as u32).map(|f| [f, f + 1, f + 2]).collect();
        let nv = n + 2;
        assert!(in_first_use_order(nv, &faces));
        assert!(
            !in_first_use_order(nv - 1, &faces),
            "an index past the vertex count"
        );
        // ...then one corner that jumps ahead of the next new vertex, in each block in turn.
        for f in [0, CHECK_BLOCK - 1, CHECK_BLOCK, 3 * CHECK_BLOCK + 5, n - 1] {
            let mut bad = faces.clone();
            bad[f][2] = f as u32 + 4;
            assert!(!in_first_use_order(nv + 4, &bad), "face {f}");
            let o = VertexOrder::first_use(nv + 4, &bad).expect("out of order");
            assert_eq!(o.file_of, first_use_by_definition(nv + 4, &bad), "face {f}");
        }
        // A vertex used again later (not new) is in order.
        let mut again = faces.clone();
        again[n - 1][1] = 0;
        assert!(in_first_use_order(nv, &again));
    }
}
