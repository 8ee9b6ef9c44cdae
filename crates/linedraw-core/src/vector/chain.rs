//! Chaining segments into polylines through the mesh elements their ends share, exactly (by
//! id, never by distance).
//!
//! * Contour and suggestive-contour segments end on mesh edges ([`Segment::edge`]): two ends of
//!   the same kind on the same edge are consecutive in a chain. Ends made by trimming inside a
//!   face ([`NO_EDGE`]) are always chain ends.
//! * Boundary segments run along a boundary edge from one of its vertices to the other (as
//!   [`extract`](crate::extract) emits them: `p[0]` at corner j and `p[1]` at corner j + 1 of the
//!   face side j that lies on the edge); they join through their shared mesh vertex, which is
//!   found from the topology alone (the face's corners of the edge's two vertices).
//!
//! * Intersection lines ([`crate::extract::intersect`]) end where a mesh edge pierces a face: two ends
//!   of intersection segments join when they lie on the same edge at the same point (bit for
//!   bit, which the piercing computation guarantees for the same edge and face).
//! * Silhouette pieces chain like the lines they come from: pieces of contours by edge, whole
//!   boundary edges by vertex.
//! * The other field lines (ridges, isophotes, ...) join like contours, ends of one kind on
//!   one edge, but only ends of different faces: lines of several levels (isophotes,
//!   topographic lines) can cross one edge more than once, so where more than two such ends
//!   share an edge each joins the nearest end of another face (the same crossing seen from
//!   both sides; distance only breaks that tie).
//!
//! Where more than two contour (or suggestive) ends meet on one edge — a non-manifold edge,
//! or a suggestive contour cut exactly on an edge — the first two in segment order are joined
//! and the others are left as chain ends. At a vertex where boundary loops touch (a "bowtie")
//! each boundary segment arriving there is joined to one leaving it, in segment order, so that
//! the loops stay closed (ends left over where the orientation flips are joined pairwise in
//! segment order).
//!
//! Each chain is put in a canonical form that depends on the mesh, not on the order of the
//! segments: see [`chain_segments`].

use super::Chain;
use crate::lines::{LineType, NO_EDGE, Segment};
use crate::mesh::topology::Topology;
use glam::Vec3;

/// Marks "none" in the end and slot tables.
const NONE: u32 = u32::MAX;

/// Bit layout of [`Chain::id`]: the line type in bits 56..64.
pub const ID_KIND_SHIFT: u32 = 56;
/// Bit of [`Chain::id`] set when its key is a face id (a chain touching no mesh edge) rather
/// than an edge id.
pub const ID_FACE_BIT: u64 = 1 << 55;
/// [`Chain::id`] holds in bits 32..55 the rank of the chain among those of its kind with the
/// same key (0 for nearly all chains), which keeps ids unique.
pub const ID_RANK_SHIFT: u32 = 32;

/// The key (mesh edge id, without kind, face bit or rank) of a chain id.
pub fn id_key(id: u64) -> u32 {
    id as u32
}

/// The line type encoded in a chain id, if it is a valid one.
pub fn id_kind(id: u64) -> Option<LineType> {
    let k = (id >> ID_KIND_SHIFT) as u8;
    LineType::ALL.into_iter().find(|t| *t as u8 == k)
}

/// One segment of a chain: its index in the input and whether it is walked from `p[1]` to
/// `p[0]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Step {
    seg: u32,
    rev: bool,
}

impl Step {
    /// The end (`2 * seg + k`) the walk enters the segment by.
    #[inline]
    fn entry(self) -> usize {
        2 * self.seg as usize + self.rev as usize
    }
    /// The end the walk leaves the segment by.
    #[inline]
    fn exit(self) -> usize {
        2 * self.seg as usize + !self.rev as usize
    }
}

/// Joins segments into chains (polylines) through the mesh edges (contours, suggestive
/// contours) or vertices (boundaries) their ends share; see the module docs for the rules.
///
/// `topo` is the topology of the mesh the segments were extracted from, `faces` its faces
/// (the segments' edge ids index `topo.edge_faces`, their faces `topo.face_edges` and
/// `faces`). Ends whose edge or face is out of range are treated as chain ends.
///
/// Every segment is in exactly one chain. For each chain:
///
/// * `closed` is true when the walk returns to its first segment; the first point is then not
///   repeated. An open chain runs from one free end to the other, `n` segments giving `n + 1`
///   points; a closed one has as many points as segments.
/// * At a joint the point is that of the end whose segment comes first in `segs` (the two ends
///   are the same zero crossing, possibly rounded differently), and the alpha is the mean of the
///   two ends' alphas. `faces[i]` is the face of the segment from `points[i]` to the next.
/// * Start and direction are canonical. Each joint and free end has a *key*: the mesh edge id
///   for contours and suggestive contours ([`NO_EDGE`] for a trimmed end, sorting last), the
///   mesh vertex id for boundaries. An open contour or suggestive chain starts at its end of
///   smaller key (then: smaller key at the far end of that end's segment, smaller face); a
///   single segment with two trimmed ends keeps its own direction. A closed one starts at its
///   joint of smallest key and goes first towards the neighbouring joint of smaller key
///   (then: smaller face). Boundary chains run the way the face winding runs along them
///   (the face on the left, for a mesh counter-clockwise seen from outside): open ones from
///   the free end the winding leaves, closed ones from their joint (vertex) of smallest id;
///   only where as many of their segments run one way as the other do they fall back on the
///   rules of the other lines.
/// * `id` = `kind << 56 | rank << 32 | key`, where key is the smallest edge id of the chain
///   (contours and suggestive contours: over its joints and free ends; boundaries: over its
///   segments' edges); a contour or suggestive chain touching no edge (one segment trimmed at
///   both ends) uses its smallest face id instead, with [`ID_FACE_BIT`] set. The rank orders
///   chains of one kind with the same key (by their first segment's face, then length, then
///   segment order), so ids are unique; it is 0 unless two chains share their key, which takes
///   an edge with more than two ends on it or a face with two pieces trimmed at both ends. So
///   the id depends on the mesh elements the line passes through, not on the order of `segs`,
///   and survives camera moves small enough to keep that edge on the line.
///
/// The chains are returned sorted by id. Time is linear in the number of segments, plus a
/// table of `2 · topo.edge_count()` slots (zeroed memory, touched only where used); to keep
/// that table and the other buffers from one frame to the next, use a [`Chainer`].
pub fn chain_segments(segs: &[Segment], topo: &Topology, faces: &[[u32; 3]]) -> Vec<Chain> {
    Chainer::new().chain(segs, topo, faces)
}

/// [`chain_segments`] with its buffers kept between calls, so that chaining the segments of
/// view after view allocates little more than the output.
#[derive(Clone, Debug, Default)]
pub struct Chainer {
    /// Per (edge, kind) slot: 0 between calls (see [`Chainer::chain`]).
    slots: Vec<u32>,
    /// True while `slots` may hold entries of an unfinished call.
    dirty: bool,
    key: Vec<u32>,
    partner: Vec<u32>,
    used: Vec<bool>,
    steps: Vec<Step>,
    walks: Vec<(u32, u32, bool)>,
    /// Ends of lines along mesh edges: ((kind, vertex), end).
    bdy: Vec<(u64, u32)>,
    /// Ends of field lines other than contours and suggestive contours: (kind, edge, position
    /// bits (intersection lines only, else 0), end).
    others: Vec<(u8, u32, [u32; 3], u32)>,
}

/// Slot of a contour (0) or suggestive contour (1) end in the per-edge table; other field
/// lines are paired by sorting instead.
#[inline]
fn slot_kind(kind: LineType) -> Option<usize> {
    match kind {
        LineType::Contour => Some(0),
        LineType::Suggestive => Some(1),
        _ => None,
    }
}

impl Chainer {
    /// A chainer with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Chains `segs` as [`chain_segments`] does (same output).
    pub fn chain(&mut self, segs: &[Segment], topo: &Topology, faces: &[[u32; 3]]) -> Vec<Chain> {
        assert!(
            segs.len() < (u32::MAX / 2) as usize,
            "too many segments to chain"
        );
        if self.dirty {
            self.slots.fill(0);
        }
        self.dirty = true;
        let out = self.run(segs, topo, faces);
        // Clear the slots this call used, so that they are all 0 for the next.
        for s in segs {
            if let Some(sc) = slot_kind(s.kind) {
                for e in s.edge {
                    if let Some(sl) = self.slots.get_mut(2 * e as usize + sc)
                        && e != NO_EDGE
                    {
                        *sl = 0;
                    }
                }
            }
        }
        self.dirty = false;
        out
    }

    fn run(&mut self, segs: &[Segment], topo: &Topology, faces: &[[u32; 3]]) -> Vec<Chain> {
        let nedges = topo.edge_count();
        let nverts = topo.vertex_count;

        // The key of every end (edge or vertex id, NONE when it joins nothing) and its partner.
        let Chainer {
            slots,
            key,
            partner,
            used,
            steps,
            walks,
            bdy,
            others,
            ..
        } = self;
        key.clear();
        key.resize(2 * segs.len(), NONE);
        partner.clear();
        partner.resize(2 * segs.len(), NONE);
        let pair = |a: usize, b: usize, partner: &mut [u32]| {
            partner[a] = b as u32;
            partner[b] = a as u32;
        };
        // Contour and suggestive ends: one slot per (edge, kind) holding the first end + 1 (0 =
        // empty, FULL once a second end has joined it; later ends stay free).
        const FULL: u32 = u32::MAX;
        slots.resize(2 * nedges, 0);
        // Boundary ends: (vertex, end), sorted and paired per vertex below.
        bdy.clear();
        others.clear();
        for (i, s) in segs.iter().enumerate() {
            if runs_along_edge(s) {
                if let Some(vs) = boundary_vertices(s, topo, faces)
                    && vs.iter().all(|&v| (v as usize) < nverts)
                {
                    for k in 0..2 {
                        key[2 * i + k] = vs[k];
                        bdy.push(((s.kind as u64) << 32 | vs[k] as u64, (2 * i + k) as u32));
                    }
                }
                continue;
            }
            match slot_kind(s.kind) {
                Some(sc) => {
                    for k in 0..2 {
                        let e = s.edge[k];
                        if e == NO_EDGE || e as usize >= nedges {
                            continue;
                        }
                        let end = 2 * i + k;
                        key[end] = e;
                        let sl = &mut slots[2 * e as usize + sc];
                        match *sl {
                            0 => *sl = end as u32 + 1,
                            FULL => {}
                            first => {
                                *sl = FULL;
                                pair(first as usize - 1, end, partner);
                            }
                        }
                    }
                }
                None => {
                    for k in 0..2 {
                        let e = s.edge[k];
                        if e != NO_EDGE && (e as usize) < nedges {
                            key[2 * i + k] = e;
                            // Intersection ends on one edge are distinct piercings unless
                            // they are the same point (see `crate::extract::intersect`).
                            let bits = if s.kind == LineType::Intersection {
                                s.p[k].to_array().map(f32::to_bits)
                            } else {
                                [0; 3]
                            };
                            others.push((s.kind as u8, e, bits, (2 * i + k) as u32));
                        }
                    }
                }
            }
        }
        // Other field lines: ends of one kind on one edge join across the edge's faces. Most
        // edges hold two; lines of several levels (isophotes, topographic lines) may put
        // more on one edge, and two ends of one face there are always different levels: each
        // end, in segment order, joins the nearest free end of another face.
        others.sort_unstable();
        for group in others.chunk_by(|a, b| a.0 == b.0 && a.1 == b.1 && a.2 == b.2) {
            let at = |e: u32| segs[e as usize / 2].p[e as usize % 2];
            let face = |e: u32| segs[e as usize / 2].face;
            if group[0].0 == LineType::Intersection as u8 {
                // Grouped by point already: the first two join.
                if let [a, b, ..] = group {
                    pair(a.3 as usize, b.3 as usize, partner);
                }
                continue;
            }
            for (i, a) in group.iter().enumerate() {
                if partner[a.3 as usize] != NONE {
                    continue;
                }
                let near = group[i + 1..]
                    .iter()
                    .filter(|b| partner[b.3 as usize] == NONE && face(b.3) != face(a.3))
                    .min_by(|x, y| {
                        let (dx, dy) = (at(x.3).distance(at(a.3)), at(y.3).distance(at(a.3)));
                        dx.total_cmp(&dy)
                    });
                if let Some(b) = near {
                    pair(a.3 as usize, b.3 as usize, partner);
                }
            }
        }
        // At each vertex, pair the boundary segments arriving there (end 1) with those leaving
        // (end 0), in segment order, so that loops touching at a vertex stay closed; ends left
        // over (a mesh whose orientation flips there) are paired in segment order too.
        bdy.sort_unstable();
        let mut heads = Vec::new();
        let mut tails = Vec::new();
        for group in bdy.chunk_by(|a, b| a.0 == b.0) {
            heads.clear();
            tails.clear();
            for &(_, end) in group {
                if end % 2 == 1 {
                    heads.push(end as usize);
                } else {
                    tails.push(end as usize);
                }
            }
            let n = heads.len().min(tails.len());
            for (&h, &t) in heads.iter().zip(&tails) {
                pair(h, t, partner);
            }
            let rest = if heads.len() > n {
                &heads[n..]
            } else {
                &tails[n..]
            };
            for p in rest.chunks_exact(2) {
                pair(p[0], p[1], partner);
            }
        }

        // Walk: first the paths, from each free end in segment order, then the loops. All walks
        // go into one buffer; `walks` holds (start, length, closed).
        used.clear();
        used.resize(segs.len(), false);
        steps.clear();
        walks.clear();
        let mut walk = |start: Step, used: &mut [bool], steps: &mut Vec<Step>| {
            let first = steps.len();
            steps.push(start);
            used[start.seg as usize] = true;
            let mut at = start;
            let closed = loop {
                let p = partner[at.exit()];
                if p == NONE {
                    break false;
                }
                let next = Step {
                    seg: p / 2,
                    rev: p % 2 == 1,
                };
                if used[next.seg as usize] {
                    // Only the start can be met again (each end has at most one partner).
                    break true;
                }
                used[next.seg as usize] = true;
                steps.push(next);
                at = next;
            };
            walks.push((first as u32, (steps.len() - first) as u32, closed));
        };
        for i in 0..segs.len() {
            if used[i] {
                continue;
            }
            let seg = i as u32;
            if partner[2 * i] == NONE {
                walk(Step { seg, rev: false }, used, steps);
            } else if partner[2 * i + 1] == NONE {
                walk(Step { seg, rev: true }, used, steps);
            }
        }
        for i in 0..segs.len() {
            if !used[i] {
                let seg = i as u32;
                walk(Step { seg, rev: false }, used, steps);
            }
        }

        // Canonical form and base id of each walk, then ranks among equal base ids.
        let mut order: Vec<(u64, u32, u32, u32)> = walks
            .iter()
            .enumerate()
            .map(|(w, &(start, len, closed))| {
                let steps = &mut steps[start as usize..(start + len) as usize];
                let kind = segs[steps[0].seg as usize].kind;
                // Boundaries follow the face winding (the walk direction most of their segments
                // agree with); other lines, and boundaries of no clear winding, get one.
                let fixed = kind == LineType::Boundary && {
                    let back = steps.iter().filter(|s| s.rev).count();
                    if 2 * back > steps.len() {
                        reverse(steps);
                    }
                    2 * back != steps.len()
                };
                if closed {
                    canonical_loop(steps, key, segs, fixed);
                } else if !fixed {
                    canonical_path(steps, key, segs);
                }
                let (k, face_key) = chain_key(steps, closed, kind, key, segs);
                let base = ((kind as u64) << ID_KIND_SHIFT)
                    | if face_key { ID_FACE_BIT } else { 0 }
                    | k as u64;
                (base, segs[steps[0].seg as usize].face, len, w as u32)
            })
            .collect();
        let steps: &[Step] = steps;
        order.sort_unstable();
        const MAX_RANK: u64 = (1 << (55 - ID_RANK_SHIFT)) - 1;
        let mut ids: Vec<(u64, u32)> = Vec::with_capacity(order.len());
        let mut rank = 0u64;
        for (i, &(base, _, _, w)) in order.iter().enumerate() {
            rank = if i > 0 && order[i - 1].0 == base {
                rank + 1
            } else {
                0
            };
            ids.push((base | rank.min(MAX_RANK) << ID_RANK_SHIFT, w));
        }
        ids.sort_unstable();
        ids.iter()
            .map(|&(id, w)| {
                let (start, len, closed) = walks[w as usize];
                let steps = &steps[start as usize..(start + len) as usize];
                build_chain(id, steps, closed, segs)
            })
            .collect()
    }
}

/// True for segments that run along a whole mesh edge from vertex to vertex: those of the
/// types that [lie on mesh edges](LineType::lies_on_mesh_edges), and silhouette pieces of
/// boundaries (both ends on the same edge, see [`crate::extract::silhouette`]).
#[inline]
fn runs_along_edge(s: &Segment) -> bool {
    s.kind.lies_on_mesh_edges()
        || (s.kind == LineType::Silhouette && s.edge[0] == s.edge[1] && s.edge[0] != NO_EDGE)
}

/// The mesh vertices at `p[0]` and `p[1]` of a boundary segment, by their file numbers
/// ([`Topology::file_number`], which order the chains' keys): the segment lies on face side
/// j (corner j to corner j + 1) where `face_edges[face][j]` is its edge, from the face's
/// corner j to its corner j + 1.
fn boundary_vertices(s: &Segment, topo: &Topology, faces: &[[u32; 3]]) -> Option<[u32; 2]> {
    let e = s.edge[0];
    let fe = topo.face_edges.get(s.face as usize)?;
    let t = faces.get(s.face as usize)?;
    let j = fe.iter().position(|&x| x == e)?;
    Some([t[j], t[(j + 1) % 3]].map(|v| topo.file_number(v)))
}

/// Sort key of a joint or end key: [`NONE`] (a trimmed end) sorts last.
#[inline]
fn k(key: &[u32], end: usize) -> u32 {
    key[end]
}

/// Reverses the walk direction of a chain.
fn reverse(steps: &mut [Step]) {
    steps.reverse();
    for s in steps {
        s.rev = !s.rev;
    }
}

/// Puts an open chain in canonical direction: from the end with the smaller (key, key at the
/// other end of its segment, face); a single segment with equal keys at both ends keeps its
/// own direction.
fn canonical_path(steps: &mut [Step], key: &[u32], segs: &[Segment]) {
    let (first, last) = (steps[0], steps[steps.len() - 1]);
    let fwd = (
        k(key, first.entry()),
        k(key, first.exit()),
        segs[first.seg as usize].face,
    );
    let bwd = (
        k(key, last.exit()),
        k(key, last.entry()),
        segs[last.seg as usize].face,
    );
    if bwd < fwd || (bwd == fwd && steps.len() == 1 && first.rev) {
        reverse(steps);
    }
}

/// Puts a closed chain in canonical form: it starts at the joint of smallest key and goes
/// first along the segment that gives the smaller (key, key of the next joint, face); with
/// `fixed` it keeps its direction and only the start is chosen.
fn canonical_loop(steps: &mut [Step], key: &[u32], segs: &[Segment], fixed: bool) {
    let m = steps.len();
    // Joint i is where step i is entered (and step i - 1 left).
    let joint = |i: usize| k(key, steps[i % m].entry());
    let mut best = (u32::MAX, u32::MAX, u32::MAX);
    let mut pick = (0usize, false);
    for i in 0..m {
        // Forward from joint i: step i, then joint i + 1.
        let f = (joint(i), joint(i + 1), segs[steps[i].seg as usize].face);
        if f < best || i == 0 {
            best = f;
            pick = (i, false);
        }
        // Backward from joint i: step i - 1 reversed, then joint i - 1.
        let prev = (i + m - 1) % m;
        let b = (joint(i), joint(prev), segs[steps[prev].seg as usize].face);
        if !fixed && b < best {
            best = b;
            pick = (i, true);
        }
    }
    let (i, back) = pick;
    if back {
        // Backward from joint i: reverse, then joint i (entry of old step i) is where
        // reversed step (old i - 1) is entered, at new index m - i (mod m).
        reverse(steps);
        steps.rotate_left((m - i) % m);
    } else {
        steps.rotate_left(i);
    }
}

/// The id key of a chain: the smallest edge id of its joints and free ends (contours,
/// suggestive contours) or of its segments (boundaries); failing any, its smallest face
/// (second value true).
fn chain_key(
    steps: &[Step],
    closed: bool,
    kind: LineType,
    key: &[u32],
    segs: &[Segment],
) -> (u32, bool) {
    let min_edge = match kind {
        k if k.lies_on_mesh_edges() => steps
            .iter()
            .map(|s| segs[s.seg as usize].edge[0])
            .min()
            .unwrap_or(NO_EDGE),
        _ => {
            // Every joint is the entry of a step; an open chain adds its last exit.
            let joints = steps.iter().map(|s| key[s.entry()]).min().unwrap_or(NONE);
            let last = if closed {
                NONE
            } else {
                key[steps[steps.len() - 1].exit()]
            };
            joints.min(last)
        }
    };
    if min_edge != NONE {
        (min_edge, false)
    } else {
        let f = steps.iter().map(|s| segs[s.seg as usize].face).min();
        (f.unwrap_or(0), true)
    }
}

/// The point and alpha of end `end` (`2 · seg + k`).
#[inline]
fn end_point(segs: &[Segment], end: usize) -> (Vec3, f32) {
    let s = &segs[end / 2];
    (s.p[end % 2], s.alpha[end % 2])
}

/// The point of a joint (that of the segment first in `segs`) and its alpha (the mean).
#[inline]
fn joint_point(segs: &[Segment], exit: usize, entry: usize) -> (Vec3, f32) {
    let (pa, aa) = end_point(segs, exit);
    let (pb, ab) = end_point(segs, entry);
    let p = if exit / 2 <= entry / 2 { pa } else { pb };
    (p, 0.5 * (aa + ab))
}

/// Builds the output chain of a canonical walk.
fn build_chain(id: u64, steps: &[Step], closed: bool, segs: &[Segment]) -> Chain {
    let m = steps.len();
    let npts = if closed { m } else { m + 1 };
    let mut points = Vec::with_capacity(npts);
    let mut alpha = Vec::with_capacity(npts);
    let (p, a) = if closed {
        joint_point(segs, steps[m - 1].exit(), steps[0].entry())
    } else {
        end_point(segs, steps[0].entry())
    };
    points.push(p);
    alpha.push(a);
    for w in steps.windows(2) {
        let (p, a) = joint_point(segs, w[0].exit(), w[1].entry());
        points.push(p);
        alpha.push(a);
    }
    if !closed {
        let (p, a) = end_point(segs, steps[m - 1].exit());
        points.push(p);
        alpha.push(a);
    }
    Chain {
        kind: segs[steps[0].seg as usize].kind,
        id,
        closed,
        points,
        alpha,
        faces: steps.iter().map(|s| segs[s.seg as usize].face).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_canonical_start_and_direction() {
        // A loop of four segments whose joints have keys 7, 3, 9, 5 (entry of each step).
        let key = vec![7, 3, 3, 9, 9, 5, 5, 7];
        let seg = |f| Segment {
            kind: LineType::Contour,
            face: f,
            p: [Vec3::ZERO; 2],
            edge: [0; 2],
            alpha: [1.0; 2],
        };
        let segs = [seg(0), seg(1), seg(2), seg(3)];
        let mut steps: Vec<Step> = (0..4).map(|i| Step { seg: i, rev: false }).collect();
        canonical_loop(&mut steps, &key, &segs, false);
        // Start at joint 3 (entry of segment 1); its neighbours are 9 (forward) and 7
        // (backward): backward wins, through segment 0 reversed.
        assert_eq!(k(&key, steps[0].entry()), 3);
        assert_eq!(steps[0], Step { seg: 0, rev: true });
        let joints: Vec<u32> = steps.iter().map(|s| key[s.entry()]).collect();
        assert_eq!(joints, vec![3, 7, 5, 9]);
    }
}
