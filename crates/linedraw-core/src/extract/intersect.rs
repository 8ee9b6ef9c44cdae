//! Intersection lines ([`LineType::Intersection`]): where the surface pierces itself or two of
//! its components pierce each other. View-independent, so computed once per surface
//! ([`Surface::intersections`] caches them).
//!
//! Every pair of faces whose bounding boxes overlap (found with the surface's [`Bvh`]) and
//! that share no vertex is tested. The line where two triangles A and B cross runs between two
//! *piercings*: points where a side of one triangle passes through the other. A piercing is a
//! function of the mesh edge and the face it passes through alone, computed in f64 from the
//! edge's endpoints in a fixed order (lower vertex index first) and the face's corners, so
//! the same piercing found from two face pairs is the same point to the bit. Each segment
//! (face A, the lower face index of the pair) records the mesh edge of each end in
//! [`Segment::edge`]; the chainer joins two intersection ends lying on the same edge at the
//! same point, which makes the segments of one intersection curve a polyline
//! ([`crate::vector::chain`]).
//!
//! The tests are exact in sign for the f64 orientation determinants and break ties (a vertex
//! exactly on the other triangle's plane, a side exactly through the other triangle's edge)
//! as if zero were positive, so that a side through an edge shared by two faces pierces
//! exactly one of them. Coplanar overlapping triangles give no line. Faces that share a vertex
//! are never tested (adjacent faces of a folded mesh cannot give a line here).

use crate::lines::{LineType, Segment};
use crate::prepare::Surface;
use crate::spatial::bvh::Bvh;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Faces per parallel work item.
const CHUNK: usize = 1024;

impl Surface {
    /// The intersection lines of the surface ([`intersection_lines`]), computed on the first
    /// call and kept in the surface: they do not depend on the view.
    pub fn intersections(&self) -> &[Segment] {
        self.intersection_cache()
            .get_or_init(|| intersection_lines(self))
    }
}

/// The intersection segments of `surf`, in order of their face (the lower face of the pair),
/// then the other face. Uses (and builds, on first use) [`Surface::bvh`]. Runs in parallel on
/// the rayon pool; the result does not depend on the number of threads.
pub fn intersection_lines(surf: &Surface) -> Vec<Segment> {
    intersections_of(
        surf.positions(),
        surf.faces(),
        &surf.topology().face_edges,
        surf.file_vertex_ids(),
        surf.bvh(),
    )
}

/// [`intersection_lines`] for a face list with its per-face edge ids (`face_edges[f][j]` the
/// mesh edge of side j, corner j to j + 1) and a [`Bvh`] built over the same faces (faces it
/// names that are out of range, or have an index out of range or a non-finite corner, are
/// skipped). Each side is pierced from its vertex of the lower file number to the other:
/// `file_ids` gives each vertex's ([`Surface::file_vertex_ids`]; `None`: the faces' ids are
/// the file's), so that the points have the same bits whatever order the vertices are in.
pub fn intersections_of(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    face_edges: &[[u32; 3]],
    file_ids: Option<&[u32]>,
    bvh: &Bvh,
) -> Vec<Segment> {
    let valid = |f: usize| {
        faces[f]
            .iter()
            .all(|&v| positions.get(v as usize).is_some_and(|p| p.is_finite()))
            && face_edges.get(f).is_some()
    };
    let parts: Vec<Vec<Segment>> = (0..faces.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut others: Vec<u32> = Vec::new();
            for a in c * CHUNK..((c + 1) * CHUNK).min(faces.len()) {
                if !valid(a) {
                    continue;
                }
                let ta = faces[a];
                let pa = ta.map(|v| positions[v as usize]);
                let (lo, hi) = (pa[0].min(pa[1]).min(pa[2]), pa[0].max(pa[1]).max(pa[2]));
                others.clear();
                bvh.for_each_overlap(lo, hi, |b, _| {
                    // (A hierarchy over another face list may name faces out of range.)
                    if let Some(tb) = faces.get(b as usize)
                        && (b as usize) > a
                        && valid(b as usize)
                        && !ta.iter().any(|v| tb.contains(v))
                    {
                        others.push(b);
                    }
                });
                others.sort_unstable();
                for &b in &others {
                    if let Some(s) =
                        face_pair(positions, faces, face_edges, file_ids, a, b as usize)
                    {
                        out.push(s);
                    }
                }
            }
            out
        })
        .collect();
    parts.concat()
}

/// The intersection segment of faces `a` < `b` (sharing no vertex), if they cross.
fn face_pair(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    face_edges: &[[u32; 3]],
    file_ids: Option<&[u32]>,
    a: usize,
    b: usize,
) -> Option<Segment> {
    let number = |v: u32| file_ids.map_or(v, |ids| ids[v as usize]);
    let corners = |f: usize| faces[f].map(|v| positions[v as usize].as_dvec3());
    let (ca, cb) = (corners(a), corners(b));
    // Quick rejection: all of one triangle strictly on one side of the other's plane.
    let side = |t: &[DVec3; 3], p: DVec3| positive(orient(t[0], t[1], t[2], p));
    let all_same = |t: &[DVec3; 3], q: &[DVec3; 3]| {
        let s = q.map(|p| side(t, p));
        s[0] == s[1] && s[1] == s[2]
    };
    if all_same(&ca, &cb) || all_same(&cb, &ca) {
        return None;
    }
    let mut pts: [(Vec3, u32); 4] = [(Vec3::ZERO, 0); 4];
    let mut n = 0;
    for (edge_face, tri) in [(a, &cb), (b, &ca)] {
        let t = faces[edge_face];
        for j in 0..3 {
            let (u, w) = (t[j], t[(j + 1) % 3]);
            let (u, w) = if number(u) < number(w) {
                (u, w)
            } else {
                (w, u)
            };
            let (p, q) = (
                positions[u as usize].as_dvec3(),
                positions[w as usize].as_dvec3(),
            );
            if let Some(x) = pierce(p, q, tri) {
                if n < pts.len() {
                    pts[n] = (x, face_edges[edge_face][j]);
                }
                n += 1;
            }
        }
    }
    if n != 2 {
        // 0: no crossing; 1 or 3+: a degenerate contact the tie-breaking left odd.
        return None;
    }
    Some(Segment {
        kind: LineType::Intersection,
        face: a as u32,
        p: [pts[0].0, pts[1].0],
        edge: [pts[0].1, pts[1].1],
        alpha: [1.0, 1.0],
    })
}

/// Where the segment `p` → `q` passes through the triangle `t`, if it does (see the module
/// docs for ties). The result depends only on `p`, `q` and `t`, in that order.
fn pierce(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> Option<Vec3> {
    let sp = orient(t[0], t[1], t[2], p);
    let sq = orient(t[0], t[1], t[2], q);
    if positive(sp) == positive(sq) {
        return None;
    }
    let s = [
        positive(orient(p, q, t[0], t[1])),
        positive(orient(p, q, t[1], t[2])),
        positive(orient(p, q, t[2], t[0])),
    ];
    if s[0] != s[1] || s[1] != s[2] {
        return None;
    }
    let x = p + (q - p) * (sp / (sp - sq));
    Some(x.as_vec3())
}

/// The sign rule of the tests: zero counts as positive.
#[inline]
fn positive(x: f64) -> bool {
    x >= 0.0
}

/// Six times the signed volume of the tetrahedron (a, b, c, d): positive when d lies on the
/// side of the plane abc that the counter-clockwise normal points to.
#[inline]
fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    (b - a).cross(c - a).dot(d - a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_crossing_triangles_meet_in_a_segment() {
        // Triangle in z = 0 and one in x = 0.25 crossing it.
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.25, 0.1, -1.0),
            Vec3::new(0.25, 0.1, 1.0),
            Vec3::new(0.25, 0.5, 0.0),
        ];
        let faces = vec![[0, 1, 2], [3, 4, 5]];
        let topo = crate::mesh::topology::Topology::build(6, &faces);
        let bvh = Bvh::new(&positions, &faces);
        let s = intersections_of(&positions, &faces, &topo.face_edges, None, &bvh);
        assert_eq!(s.len(), 1);
        let s = s[0];
        assert_eq!(s.face, 0);
        for p in s.p {
            assert!(p.z.abs() < 1e-6 && (p.x - 0.25).abs() < 1e-6, "{p}");
        }
        // One end where side 3-4 pierces face 0 (y = 0.1); the other is vertex 5, exactly on
        // face 0's plane, which the tie rule gives to side 3-5 (not 4-5): y = 0.5.
        let mut ys: Vec<f32> = s.p.iter().map(|p| p.y).collect();
        ys.sort_by(f32::total_cmp);
        assert!(
            (ys[0] - 0.1).abs() < 1e-6 && (ys[1] - 0.5).abs() < 1e-6,
            "{ys:?}"
        );
    }

    #[test]
    fn mismatched_inputs_do_not_panic() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.2, 0.2, -1.0)];
        let faces = vec![[0, 1, 2], [3, 1, 2], [0, 9, 2]];
        let bvh = Bvh::new(&positions, &[[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]]);
        let s = intersections_of(&positions, &faces, &[[0, 1, 2]], None, &bvh);
        assert!(s.is_empty());
    }
}
