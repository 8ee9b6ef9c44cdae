//! A bounding-volume hierarchy over the triangles of a mesh, for ray-cast visibility.
//!
//! Built top-down with a binned surface-area heuristic (16 bins along the longest axis of the
//! centroid bounds), in parallel on the rayon pool for large subtrees. The result does not depend on the
//! number of threads: every split is a pure function of the triangles below it, bin bounds are
//! exact minima and maxima, and subtrees are laid out in a fixed (depth-first, left first)
//! order. Nodes are flattened into one array (left child right after its parent) and the
//! triangles' corners are copied in leaf order, so that traversal touches memory in order.
//!
//! Rays walk a 4-wide copy of the tree (every other level folded in, `Node4`), testing the
//! four children's boxes of a node at once in SIMD lanes. A leaf is reached exactly when the
//! binary tree's walk would reach it (the box test is monotonic: a box that passes has
//! ancestors that pass), so the same triangles are tested, in another order; every query is
//! independent of that order. The binary nodes serve the box queries
//! ([`Bvh::for_each_overlap`]) and the bounds.
//!
//! Everything is in object space, the frame of the positions the hierarchy was built from.

use glam::{BVec4A, Vec3, Vec3A, Vec4};
use rayon::prelude::*;

/// Bins of the SAH build (along the longest axis of the centroid bounds).
const BINS: usize = 16;
/// Largest number of triangles in a leaf.
const MAX_LEAF: usize = 8;
/// Subtrees with fewer triangles than this are built on one thread.
const PAR_MIN: usize = 8192;
/// Nodes with more triangles than this bin their centroids in parallel.
const PAR_BIN_MIN: usize = 65536;
/// SAH cost of traversing a node, relative to intersecting one triangle.
const TRAVERSAL_COST: f32 = 1.0;
/// Traversal stack depth (the tree is at most this deep, see `build`).
const STACK: usize = 64;
/// Segment hits with parameter within this of 0 or 1 (of the segment's length) are ignored.
pub const END_TOLERANCE: f32 = 1e-5;

/// Flag in [`Node::b`] marking an interior node (the low bits then hold the split axis).
const INTERIOR: u32 = 1 << 31;

/// One flattened node: a box, and either two children (left right after this node, right `a`
/// nodes after it) or a run of `b` triangles starting at `a` in leaf order.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    min: Vec3,
    a: u32,
    max: Vec3,
    b: u32,
}

/// A triangle in leaf order: its corners (object space) and its face index in the mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Tri {
    v: [Vec3; 3],
    face: u32,
}

/// A ray hit: the face and the parameter along the queried segment (0 at `from`, 1 at `to`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the face hit, into the mesh's face list.
    pub face: u32,
    /// Where along the segment: `from + t (to - from)`.
    pub t: f32,
}

/// Triangles kept by [`RecentHits`].
const RECENT: usize = 8;

/// The last triangles (up to eight) that counted as hits in [`Bvh::hits_any`], tried first by
/// the next query: along a chain of samples the occluder of one sample usually hides the next.
/// Start each chain (or any run of nearby queries) with [`RecentHits::default`] and use it
/// with one hierarchy only (its entries are that hierarchy's triangles); a stale entry costs
/// one triangle test and never changes an answer.
#[derive(Clone, Debug, Default)]
pub struct RecentHits {
    tris: [Tri; RECENT],
    /// Entries filled (at most [`RECENT`]).
    len: usize,
    /// Where the next entry goes (the oldest once full).
    next: usize,
}

/// Bounding-volume hierarchy over a mesh's triangles, object space. Faces with an index out of
/// range or a non-finite corner are left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// The same tree 4-wide, for rays; its root is node 0.
    nodes4: Vec<Node4>,
    tris: Vec<Tri>,
}

/// [`Node4::count`] of a child that is a node of the 4-wide tree.
const INTERIOR4: u32 = u32::MAX;

/// A node of the 4-wide tree: up to four children of the binary tree's nodes, their boxes one
/// per lane (`min[axis]`, `max[axis]`), each either a 4-wide node (`start`, with `count` ==
/// [`INTERIOR4`]) or a run of `count` triangles at `start` (an unused slot is an empty run).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node4 {
    min: [Vec4; 3],
    max: [Vec4; 3],
    start: [u32; 4],
    count: [u32; 4],
}

/// Folds the binary subtree at `i` (an interior node) into 4-wide nodes appended to `out`;
/// returns the index of its top one. Each node takes the two children of `i`, then opens the
/// interior child of largest surface area until it has four.
fn fold4(nodes: &[Node], i: usize, out: &mut Vec<Node4>) -> u32 {
    let me = out.len();
    out.push(Node4 {
        min: [Vec4::INFINITY; 3],
        max: [Vec4::NEG_INFINITY; 3],
        start: [0; 4],
        count: [0; 4],
    });
    let interior = |j: usize| nodes[j].b & INTERIOR != 0;
    let half_area = |j: usize| {
        let d = nodes[j].max - nodes[j].min;
        d.x * d.y + d.y * d.z + d.z * d.x
    };
    // The children so far, in order (`len` of them); opening one puts its two children in
    // its place.
    let mut kids = [i + 1, i + nodes[i].a as usize, 0, 0];
    let mut len = 2;
    while len < 4 {
        let Some(k) = (0..len)
            .filter(|&k| interior(kids[k]))
            .max_by(|&x, &y| half_area(kids[x]).total_cmp(&half_area(kids[y])))
        else {
            break;
        };
        let j = kids[k];
        kids.copy_within(k + 1..len, k + 2);
        (kids[k], kids[k + 1]) = (j + 1, j + nodes[j].a as usize);
        len += 1;
    }
    let mut n = out[me];
    for (k, &j) in kids[..len].iter().enumerate() {
        for axis in 0..3 {
            n.min[axis][k] = nodes[j].min[axis];
            n.max[axis][k] = nodes[j].max[axis];
        }
        if interior(j) {
            n.start[k] = fold4(nodes, j, out);
            n.count[k] = INTERIOR4;
        } else {
            (n.start[k], n.count[k]) = (nodes[j].a, nodes[j].b);
        }
    }
    out[me] = n;
    me as u32
}

#[derive(Clone, Copy, Debug)]
struct Aabb {
    min: Vec3A,
    max: Vec3A,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: Vec3A::splat(f32::INFINITY),
        max: Vec3A::splat(f32::NEG_INFINITY),
    };

    #[inline]
    fn grow(&mut self, b: &Aabb) {
        self.min = self.min.min(b.min);
        self.max = self.max.max(b.max);
    }

    #[inline]
    fn grow_point(&mut self, p: Vec3A) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    #[inline]
    fn half_area(&self) -> f32 {
        let d = self.max - self.min;
        if d.x < 0.0 {
            return 0.0;
        }
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// [`Prim::tri`] of a face left out (a corner out of range or not finite).
const LEFT_OUT: u32 = u32::MAX;

/// Per triangle during the build: its bounds and its face. Moved around (not referenced by
/// index) so that each subtree's triangles stay contiguous. The box is kept as two packed
/// vectors (28 bytes a triangle, where an [`Aabb`] and the face took 48): the build holds one
/// a face and moves them around.
#[derive(Clone, Copy, Debug)]
struct Prim {
    min: Vec3,
    max: Vec3,
    tri: u32,
}

impl Prim {
    /// Its bounds.
    #[inline]
    fn bounds(&self) -> Aabb {
        Aabb {
            min: self.min.into(),
            max: self.max.into(),
        }
    }

    /// Twice the centroid of the bounds (the factor 2 cancels in the binning).
    #[inline]
    fn centroid2(&self) -> Vec3A {
        Vec3A::from(self.min) + Vec3A::from(self.max)
    }
}

/// Bounds of a set of primitives and of their (doubled) centroids.
#[derive(Clone, Copy, Debug)]
struct Extent {
    bounds: Aabb,
    cbounds: Aabb,
}

impl Extent {
    const EMPTY: Extent = Extent {
        bounds: Aabb::EMPTY,
        cbounds: Aabb::EMPTY,
    };

    fn of(prims: &[Prim]) -> Extent {
        let mut e = Extent::EMPTY;
        for p in prims {
            e.add(p);
        }
        e
    }

    #[inline]
    fn add(&mut self, p: &Prim) {
        self.bounds.grow(&p.bounds());
        self.cbounds.grow_point(p.centroid2());
    }

    #[inline]
    fn merge(&mut self, o: &Extent) {
        self.bounds.grow(&o.bounds);
        self.cbounds.grow(&o.cbounds);
    }
}

#[derive(Clone, Copy, Debug)]
struct Bin {
    ext: Extent,
    count: u32,
}

const EMPTY_BIN: Bin = Bin {
    ext: Extent::EMPTY,
    count: 0,
};

/// Bin of a (doubled) centroid coordinate `c` among `nb` bins starting at `lo`, `k` bins per
/// unit.
#[inline]
fn bin_of(c: f32, lo: f32, k: f32, nb: usize) -> usize {
    (((c - lo) * k).min(nb as f32 - 1.0)).max(0.0) as usize
}

fn bin_into(prims: &[Prim], axis: usize, lo: f32, k: f32, bins: &mut [Bin]) {
    let nb = bins.len();
    for p in prims {
        let b = &mut bins[bin_of(p.centroid2()[axis], lo, k, nb)];
        b.count += 1;
        b.ext.add(p);
    }
}

/// Builds the subtree over `prims` (with extent `ext`), whose triangles will sit from position
/// `first` of the leaf order, as a list of node runs to be concatenated in order. Links are
/// relative (a right child is `a` nodes after its parent), so runs built on different threads
/// need no fixing up.
fn build_par(prims: &mut [Prim], ext: Extent, first: u32, depth: u32) -> Vec<Vec<Node>> {
    let n = prims.len();
    let split = if n >= PAR_MIN && depth + 2 < STACK as u32 {
        split(prims, &ext)
    } else {
        None
    };
    let Some((axis, mid, lext, rext)) = split else {
        let mut out = Vec::with_capacity(n);
        build(prims, ext, first, depth, &mut out);
        return vec![out];
    };
    let (left, right) = prims.split_at_mut(mid);
    let (mut l, r) = rayon::join(
        || build_par(left, lext, first, depth + 1),
        || build_par(right, rext, first + mid as u32, depth + 1),
    );
    let left_nodes: usize = l.iter().map(Vec::len).sum();
    let me = Node {
        min: ext.bounds.min.into(),
        a: 1 + left_nodes as u32,
        max: ext.bounds.max.into(),
        b: INTERIOR | axis as u32,
    };
    l.insert(0, vec![me]);
    l.extend(r);
    l
}

/// Builds the subtree over `prims` on this thread, appending its nodes to `out` (see
/// [`build_par`]).
fn build(prims: &mut [Prim], ext: Extent, first: u32, depth: u32, out: &mut Vec<Node>) {
    let n = prims.len();
    let me = out.len();
    out.push(Node {
        min: ext.bounds.min.into(),
        a: first,
        max: ext.bounds.max.into(),
        b: n as u32,
    });
    // Leaves at the depth limit may hold more than MAX_LEAF triangles (only for degenerate
    // inputs); the limit bounds the traversal stack.
    if n <= 2 || depth + 2 >= STACK as u32 {
        return;
    }
    let Some((axis, mid, lext, rext)) = split(prims, &ext) else {
        return;
    };
    let (left, right) = prims.split_at_mut(mid);
    build(left, lext, first, depth + 1, out);
    out[me].a = (out.len() - me) as u32;
    build(right, rext, first + mid as u32, depth + 1, out);
    out[me].b = INTERIOR | axis as u32;
}

/// Chooses a split by binned SAH along the longest axis of the centroid bounds and partitions
/// `prims`: returns the axis, the size of the left part and both parts' extents, or `None` for
/// a leaf.
fn split(prims: &mut [Prim], ext: &Extent) -> Option<(usize, usize, Extent, Extent)> {
    let n = prims.len();
    let cb = &ext.cbounds;
    let size = cb.max - cb.min;
    let axis = if size.x >= size.y && size.x >= size.z {
        0
    } else if size.y >= size.z {
        1
    } else {
        2
    };
    let width = size[axis];
    if !(width > 0.0 && width.is_finite()) {
        // All centroids coincide: split in the middle if the leaf would be too big.
        return (n > MAX_LEAF).then(|| middle(prims, axis));
    }
    // Fewer bins for small nodes, where setting up and sweeping them would dominate.
    if n < 16 {
        split_binned::<4>(prims, ext, axis)
    } else if n < 64 {
        split_binned::<8>(prims, ext, axis)
    } else {
        split_binned::<BINS>(prims, ext, axis)
    }
}

/// [`split`] with `NB` bins along `axis`.
fn split_binned<const NB: usize>(
    prims: &mut [Prim],
    ext: &Extent,
    axis: usize,
) -> Option<(usize, usize, Extent, Extent)> {
    let n = prims.len();
    let nb = NB;
    let cb = &ext.cbounds;
    let width = cb.max[axis] - cb.min[axis];
    let (lo, k) = (cb.min[axis], nb as f32 / width);
    let bins = if n >= PAR_BIN_MIN {
        prims
            .par_chunks(8192)
            .map(|c| {
                let mut b = [EMPTY_BIN; NB];
                bin_into(c, axis, lo, k, &mut b);
                b
            })
            .reduce(
                || [EMPTY_BIN; NB],
                |mut a, b| {
                    for (p, q) in a.iter_mut().zip(b.iter()) {
                        p.count += q.count;
                        p.ext.merge(&q.ext);
                    }
                    a
                },
            )
    } else {
        let mut b = [EMPTY_BIN; NB];
        bin_into(prims, axis, lo, k, &mut b);
        b
    };
    // Sweep from the right, then from the left.
    let mut right = [(Extent::EMPTY, 0.0f32); NB];
    let (mut acc, mut cnt) = (Extent::EMPTY, 0u32);
    for s in (1..nb).rev() {
        acc.merge(&bins[s].ext);
        cnt += bins[s].count;
        right[s] = (acc, acc.bounds.half_area() * cnt as f32);
    }
    let mut best: Option<(f32, usize, Extent)> = None;
    let (mut acc, mut cnt) = (Extent::EMPTY, 0u32);
    for s in 1..nb {
        acc.merge(&bins[s - 1].ext);
        cnt += bins[s - 1].count;
        if cnt == 0 || cnt as usize == n {
            continue;
        }
        let c = acc.bounds.half_area() * cnt as f32 + right[s].1;
        if best.is_none_or(|b| c < b.0) {
            best = Some((c, s, acc));
        }
    }
    let Some((cost, s, lext)) = best else {
        return (n > MAX_LEAF).then(|| middle(prims, axis));
    };
    let split_cost = TRAVERSAL_COST + cost / ext.bounds.half_area().max(f32::MIN_POSITIVE);
    if n <= MAX_LEAF && split_cost >= n as f32 {
        return None;
    }
    // Partition: bins below s to the left (the same arithmetic as the binning).
    let (mut i, mut j) = (0usize, n);
    while i < j {
        if bin_of(prims[i].centroid2()[axis], lo, k, nb) < s {
            i += 1;
        } else {
            j -= 1;
            prims.swap(i, j);
        }
    }
    Some((axis, i, lext, right[s].0))
}

/// Splits `prims` in the middle, as they lie.
fn middle(prims: &[Prim], axis: usize) -> (usize, usize, Extent, Extent) {
    let mid = prims.len() / 2;
    let (l, r) = prims.split_at(mid);
    (axis, mid, Extent::of(l), Extent::of(r))
}

/// A segment prepared for Woop et al.'s watertight ray–triangle test ("Watertight Ray/Triangle
/// Intersection", JCGT 2013).
struct Ray {
    org: Vec3,
    dir: Vec3,
    inv: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl Ray {
    fn new(from: Vec3, to: Vec3) -> Ray {
        let dir = to - from;
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        Ray {
            org: from,
            dir,
            inv: dir.recip(),
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        }
    }

    /// Slab test against a node's box over t in [0, 1] (widened a little so that hits on the box
    /// surface are not lost to rounding).
    #[inline]
    fn hits_box(&self, n: &Node) -> bool {
        let t0 = (n.min - self.org) * self.inv;
        let t1 = (n.max - self.org) * self.inv;
        // NaN is 0 * inf: the segment runs in the plane of a box face, which bounds nothing.
        let t0 = Vec3::select(t0.is_nan_mask(), Vec3::NEG_INFINITY, t0);
        let t1 = Vec3::select(t1.is_nan_mask(), Vec3::INFINITY, t1);
        let tmin = t0.min(t1).max_element().max(0.0);
        let tmax = t0.max(t1).min_element().min(1.0);
        tmin <= tmax * (1.0 + 4.0 * f32::EPSILON) + 1e-7
    }

    /// [`Self::hits_box`] of the four boxes of `n`, one per lane: the same operations on each
    /// lane, so the same answers.
    #[inline]
    fn hits_boxes(&self, n: &Node4) -> BVec4A {
        let mut lo = [Vec4::ZERO; 3];
        let mut hi = [Vec4::ZERO; 3];
        for axis in 0..3 {
            let (o, inv) = (Vec4::splat(self.org[axis]), Vec4::splat(self.inv[axis]));
            let t0 = (n.min[axis] - o) * inv;
            let t1 = (n.max[axis] - o) * inv;
            let t0 = Vec4::select(t0.is_nan_mask(), Vec4::NEG_INFINITY, t0);
            let t1 = Vec4::select(t1.is_nan_mask(), Vec4::INFINITY, t1);
            (lo[axis], hi[axis]) = (t0.min(t1), t0.max(t1));
        }
        let tmin = lo[0].max(lo[1]).max(lo[2]).max(Vec4::ZERO);
        let tmax = hi[0].min(hi[1]).min(hi[2]).min(Vec4::ONE);
        tmin.cmple(tmax * (1.0 + 4.0 * f32::EPSILON) + Vec4::splat(1e-7))
    }

    /// Whether the segment crosses `tri` and `accept` counts that crossing (asked only for
    /// crossings).
    #[inline]
    fn counts(&self, tri: &Tri, accept: &mut impl FnMut(Hit) -> bool) -> bool {
        self.cross(&tri.v)
            .is_some_and(|t| accept(Hit { face: tri.face, t }))
    }

    /// Parameter t in (tol, 1 - tol) where the segment crosses the triangle, if it does. Points
    /// exactly on an edge belong to one of the two triangles sharing it (a top-left style
    /// rule on the sheared 2D edge functions, which are exactly antisymmetric between them).
    #[inline]
    fn cross(&self, v: &[Vec3; 3]) -> Option<f32> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        // As arrays: a component picked by a run-time index is then one load, where `Vec3`'s
        // index is a three-way branch.
        let a = (v[0] - self.org).to_array();
        let b = (v[1] - self.org).to_array();
        let c = (v[2] - self.org).to_array();
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let u = cx * by - cy * bx;
        let vv = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + vv + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        if u == 0.0 || vv == 0.0 || w == 0.0 {
            // On an edge or vertex of the projection: count it as inside where the ray, moved
            // by an infinitesimal (e, e^2) in the sheared plane, would be inside. Both
            // triangles on an edge (and all around a vertex) see the same edge functions up to
            // sign, so exactly one of them keeps the hit where the surface is not folded.
            // U = -(C - B) x (0 - B) for edge B -> C (likewise V, W), so the perturbed point is
            // inside iff sign(det) (d x (e, e^2)) < 0 for the edge's direction d.
            let s = det.signum();
            let owns = |px: f32, py: f32, qx: f32, qy: f32| {
                let (ex, ey) = (s * (qx - px), s * (qy - py));
                ey > 0.0 || (ey == 0.0 && ex < 0.0)
            };
            if (u == 0.0 && !owns(bx, by, cx, cy))
                || (vv == 0.0 && !owns(cx, cy, ax, ay))
                || (w == 0.0 && !owns(ax, ay, bx, by))
            {
                return None;
            }
        }
        let (az, bz, cz) = (self.sz * a[kz], self.sz * b[kz], self.sz * c[kz]);
        let t = (u * az + vv * bz + w * cz) / det;
        (t > END_TOLERANCE && t < 1.0 - END_TOLERANCE).then_some(t)
    }
}

impl Bvh {
    /// Builds the hierarchy over the triangles `faces` (indices into `positions`, object
    /// space), in parallel on the current rayon pool; the result does not depend on the number
    /// of threads.
    pub fn new(positions: &[Vec3], faces: &[[u32; 3]]) -> Bvh {
        // The corners of face `f`, where they are in range and finite (else it is left out).
        let corners = |f: usize| -> Option<[Vec3; 3]> {
            let mut v = [Vec3::ZERO; 3];
            for (k, &i) in faces[f].iter().enumerate() {
                v[k] = *positions.get(i as usize)?;
            }
            v.iter().all(|p| p.is_finite()).then_some(v)
        };
        // Straight from the faces (one array a face, written in place): each face's bounds,
        // and a mark on those left out, removed after (if any).
        let mut prims: Vec<Prim> = (0..faces.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|f| match corners(f) {
                Some(v) => {
                    let mut b = Aabb::EMPTY;
                    for p in v {
                        b.grow_point(p.into());
                    }
                    Prim {
                        min: b.min.into(),
                        max: b.max.into(),
                        tri: f as u32,
                    }
                }
                None => Prim {
                    min: Vec3::ZERO,
                    max: Vec3::ZERO,
                    tri: LEFT_OUT,
                },
            })
            .collect();
        if prims.par_iter().any(|p| p.tri == LEFT_OUT) {
            prims.retain(|p| p.tri != LEFT_OUT);
        }
        if prims.is_empty() {
            return Bvh::default();
        }
        let ext = prims.par_chunks(8192).map(Extent::of).reduce(
            || Extent::EMPTY,
            |mut a, b| {
                a.merge(&b);
                a
            },
        );
        let runs = build_par(&mut prims, ext, 0, 0);
        let mut nodes = Vec::with_capacity(runs.iter().map(Vec::len).sum());
        for r in runs {
            nodes.extend_from_slice(&r);
        }
        // The triangles in leaf order; the build's array goes before the 4-wide tree is made.
        let tris = prims
            .par_iter()
            .map(|p| Tri {
                v: corners(p.tri as usize).unwrap_or_default(),
                face: p.tri,
            })
            .collect();
        drop(prims);
        let mut nodes4 = Vec::with_capacity(nodes.len() / 3 + 1);
        if nodes[0].b & INTERIOR != 0 {
            fold4(&nodes, 0, &mut nodes4);
        }
        Bvh {
            nodes,
            nodes4,
            tris,
        }
    }

    /// Number of triangles in the hierarchy.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// True if the hierarchy holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Number of nodes (interior and leaves).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bounding box (min, max) of all triangles, object space; `None` if empty.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.nodes.first().map(|n| (n.min, n.max))
    }

    /// Calls `visit(triangle)` for every triangle in a leaf whose box the segment may
    /// touch; stops when `visit` returns false.
    #[inline]
    fn traverse(&self, ray: &Ray, mut visit: impl FnMut(&Tri) -> bool) {
        if self.nodes.is_empty() || !ray.org.is_finite() || !ray.dir.is_finite() {
            return;
        }
        let root = &self.nodes[0];
        if !ray.hits_box(root) {
            return;
        }
        if root.b & INTERIOR == 0 {
            for t in &self.tris[root.a as usize..(root.a + root.b) as usize] {
                if !visit(t) {
                    return;
                }
            }
            return;
        }
        // Each node pops one entry and pushes at most four, and the 4-wide tree is no deeper
        // than the binary one (at most `STACK` levels): three more entries a level at most.
        let mut stack = [0u32; 3 * STACK + 1];
        let mut sp = 0usize;
        let mut i = 0u32;
        loop {
            let n = &self.nodes4[i as usize];
            let hit = ray.hits_boxes(n).bitmask();
            for k in (0..4).filter(|k| hit & (1 << k) != 0) {
                let (start, count) = (n.start[k], n.count[k]);
                if count == INTERIOR4 {
                    stack[sp] = start;
                    sp += 1;
                    continue;
                }
                for t in &self.tris[start as usize..(start + count) as usize] {
                    if !visit(t) {
                        return;
                    }
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            i = stack[sp];
        }
    }

    /// Calls `visit(face, corners)` for every triangle whose bounding box overlaps the box
    /// `[min, max]` (object space, bounds inclusive), in a fixed order (depth first, left
    /// child first, leaf order). For pairwise tests such as triangle–triangle intersection.
    pub fn for_each_overlap(&self, min: Vec3, max: Vec3, mut visit: impl FnMut(u32, &[Vec3; 3])) {
        if self.nodes.is_empty() || !min.is_finite() || !max.is_finite() {
            return;
        }
        let overlaps = |lo: Vec3, hi: Vec3| lo.cmple(max).all() && hi.cmpge(min).all();
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut i = 0u32;
        loop {
            let n = &self.nodes[i as usize];
            if overlaps(n.min, n.max) {
                if n.b & INTERIOR != 0 {
                    stack[sp] = i + n.a;
                    sp += 1;
                    i += 1;
                    continue;
                }
                for t in &self.tris[n.a as usize..(n.a + n.b) as usize] {
                    let lo = t.v[0].min(t.v[1]).min(t.v[2]);
                    let hi = t.v[0].max(t.v[1]).max(t.v[2]);
                    if overlaps(lo, hi) {
                        visit(t.face, &t.v);
                    }
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            i = stack[sp];
        }
    }

    /// How many triangles the open segment `from` → `to` (object space) crosses, counting up
    /// to `max` (the count stops there). Faces for which `skip(face)` is true are ignored;
    /// `skip` is only called for faces the segment crosses. Crossings within
    /// [`END_TOLERANCE`] of the segment's length from either end are ignored. The test is
    /// Woop et al.'s watertight one: a segment through an edge or vertex shared by triangles
    /// is not lost between them, and a crossing exactly on a shared edge counts once where the
    /// surface passes straight through it.
    pub fn occluders(&self, from: Vec3, to: Vec3, skip: impl Fn(u32) -> bool, max: u32) -> u32 {
        self.count_hits(from, to, |h| !skip(h.face), max)
    }

    /// Like [`occluders`](Self::occluders), but `accept` sees each crossing (face and
    /// parameter along the segment, in traversal order, not sorted) and decides whether it
    /// counts.
    pub fn count_hits(
        &self,
        from: Vec3,
        to: Vec3,
        mut accept: impl FnMut(Hit) -> bool,
        max: u32,
    ) -> u32 {
        if max == 0 {
            return 0;
        }
        let ray = Ray::new(from, to);
        let mut count = 0;
        self.traverse(&ray, |tri| {
            if ray.counts(tri, &mut accept) {
                count += 1;
            }
            count < max
        });
        count
    }

    /// Whether [`count_hits`](Self::count_hits) with `max` 1 would count a crossing: the same
    /// answer (a count up to one does not depend on the order the triangles are met in), found
    /// sooner along a chain of nearby segments by trying first the triangles that counted for
    /// the segments before (`recent`, which this updates). `accept` must answer the same for
    /// the same hit each time it is asked.
    pub fn hits_any(
        &self,
        from: Vec3,
        to: Vec3,
        mut accept: impl FnMut(Hit) -> bool,
        recent: &mut RecentHits,
    ) -> bool {
        let ray = Ray::new(from, to);
        if !ray.org.is_finite() || !ray.dir.is_finite() {
            // What `traverse` returns for such a ray: nothing.
            return false;
        }
        let n = recent.len;
        for k in 0..n {
            // Newest first.
            let tri = &recent.tris[(recent.next + RECENT - 1 - k) % RECENT];
            if ray.counts(tri, &mut accept) {
                return true;
            }
        }
        let mut found = None;
        self.traverse(&ray, |tri| {
            if ray.counts(tri, &mut accept) {
                found = Some(*tri);
                return false;
            }
            true
        });
        let Some(tri) = found else {
            return false;
        };
        recent.tris[recent.next] = tri;
        recent.next = (recent.next + 1) % RECENT;
        recent.len = (recent.len + 1).min(RECENT);
        true
    }

    /// The crossing nearest to `from` on the open segment `from` → `to` (object space),
    /// ignoring faces for which `skip(face)` is true and crossings within [`END_TOLERANCE`] of
    /// either end. Ties go to the lower face index.
    pub fn first_hit(&self, from: Vec3, to: Vec3, skip: impl Fn(u32) -> bool) -> Option<Hit> {
        let ray = Ray::new(from, to);
        let mut best: Option<Hit> = None;
        self.traverse(&ray, |t| {
            if let Some(tt) = ray.cross(&t.v) {
                let better = match best {
                    None => true,
                    Some(b) => tt < b.t || (tt == b.t && t.face < b.face),
                };
                if better && !skip(t.face) {
                    best = Some(Hit {
                        face: t.face,
                        t: tt,
                    });
                }
            }
            true
        });
        best
    }

    /// Brute force reference for [`occluders`](Self::occluders): the same test against every
    /// triangle, no hierarchy. For tests.
    pub fn occluders_brute_force(
        positions: &[Vec3],
        faces: &[[u32; 3]],
        from: Vec3,
        to: Vec3,
        skip: impl Fn(u32) -> bool,
    ) -> u32 {
        let ray = Ray::new(from, to);
        let mut count = 0;
        for (f, face) in faces.iter().enumerate() {
            let Some(v) = face
                .iter()
                .map(|&i| positions.get(i as usize).copied())
                .collect::<Option<Vec<Vec3>>>()
            else {
                continue;
            };
            if ray.cross(&[v[0], v[1], v[2]]).is_some() && !skip(f as u32) {
                count += 1;
            }
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    impl Bvh {
        /// The binary tree's own walk: every leaf whose box and ancestors' boxes the segment
        /// may touch, in depth-first order.
        fn traverse_binary(&self, ray: &Ray, mut visit: impl FnMut(&Tri)) {
            let mut stack = vec![0u32];
            while let Some(i) = stack.pop() {
                let n = &self.nodes[i as usize];
                if !ray.hits_box(n) {
                    continue;
                }
                if n.b & INTERIOR != 0 {
                    stack.push(i + n.a);
                    stack.push(i + 1);
                } else {
                    self.tris[n.a as usize..(n.a + n.b) as usize]
                        .iter()
                        .for_each(&mut visit);
                }
            }
        }
    }

    /// The faces each walk reaches along a segment, sorted.
    fn walks(bvh: &Bvh, from: Vec3, to: Vec3) -> (Vec<u32>, Vec<u32>) {
        let ray = Ray::new(from, to);
        let (mut four, mut two) = (vec![], vec![]);
        bvh.traverse(&ray, |t| {
            four.push(t.face);
            true
        });
        bvh.traverse_binary(&ray, |t| two.push(t.face));
        four.sort_unstable();
        two.sort_unstable();
        (four, two)
    }

    #[test]
    fn four_wide_walk_reaches_the_binary_walks_leaves() {
        let torus = shapes::torus(1.0, 0.4, 90, 36);
        // Many copies of one triangle: a tree as deep as the build allows.
        let pile: Vec<[u32; 3]> = (0..3000).map(|_| [0, 1, 2]).collect();
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let mut s = 7u64;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 40) as f32 / (1u64 << 24) as f32 * 4.0 - 2.0
        };
        let mut reached = 0;
        for (positions, faces) in [
            (&torus.positions[..], &torus.faces[..]),
            (&tri[..], &pile[..]),
        ] {
            let bvh = Bvh::new(positions, faces);
            assert!(!bvh.nodes4.is_empty());
            for k in 0..400 {
                let a = Vec3::new(rnd(), rnd(), rnd());
                // Some along an axis (a zero direction component: NaN slab terms).
                let b = if k % 4 == 0 {
                    a + Vec3::new(0.0, 0.0, 3.0)
                } else {
                    Vec3::new(rnd(), rnd(), rnd())
                };
                let (four, two) = walks(&bvh, a, b);
                assert_eq!(four, two, "segment {k}: {a} -> {b}");
                reached += four.len();
            }
        }
        assert!(reached > 1000, "the segments reach leaves: {reached}");
    }

    #[test]
    fn recent_hits_give_count_hits_answers() {
        // Coherent segments, as along a chain: from points on a small circle inside a torus
        // tube and on its surface, towards an eye, in order, some through the hole, with an
        // `accept` that refuses every third face (so a recent triangle can be crossed and
        // refused) and one that refuses a face near each segment's start.
        let torus = shapes::torus(1.0, 0.4, 90, 36);
        let bvh = Bvh::new(&torus.positions, &torus.faces);
        let eye = Vec3::new(0.3, 0.2, 5.0);
        let mut recent = RecentHits::default();
        let (mut hits, mut from_recent) = (0, 0);
        for k in 0..3000 {
            let a = k as f32 * 0.002;
            let r = if k % 1000 < 500 { 1.0 } else { 1.38 };
            let from = Vec3::new(r * a.cos(), r * a.sin(), -0.2 + 0.0001 * k as f32);
            let to = if k % 7 == 0 { eye * -1.0 } else { eye };
            let near = (k as u32 * 13) % torus.faces.len() as u32;
            let accept = |h: Hit| !h.face.is_multiple_of(3) && h.face != near;
            let want = bvh.count_hits(from, to, accept, 1) == 1;
            let before = (recent.len, recent.next);
            assert_eq!(
                bvh.hits_any(from, to, accept, &mut recent),
                want,
                "segment {k}"
            );
            hits += want as usize;
            from_recent += (want && (recent.len, recent.next) == before) as usize;
        }
        assert!(
            hits > 1000 && from_recent > 500,
            "{hits} hits, {from_recent} from recent"
        );
        // Non-finite segments cross nothing, as in count_hits.
        let nan = Vec3::new(f32::NAN, 0.0, 0.0);
        assert!(!bvh.hits_any(nan, eye, |_| true, &mut recent));
    }

    #[test]
    fn faces_out_of_range_or_not_finite_are_left_out() {
        let m = crate::mesh::shapes::torus(1.0, 0.3, 24, 12);
        let mut positions = m.positions.clone();
        let nan = positions.len() as u32;
        positions.push(Vec3::new(f32::NAN, 0.0, 0.0));
        positions.push(Vec3::new(0.0, f32::INFINITY, 0.0));
        let mut faces = m.faces.clone();
        let bad = [
            [0, 1, 1 << 30],
            [nan, 0, 1],
            [2, nan + 1, 3],
            [u32::MAX, 0, 1],
        ];
        for (k, b) in bad.iter().enumerate() {
            faces.insert(k * faces.len() / bad.len(), *b);
        }
        faces.push([0, 1, nan]);
        let bvh = Bvh::new(&positions, &faces);
        assert_eq!(bvh.len(), m.faces.len());
        let mut seen = vec![0u32; faces.len()];
        bvh.for_each_overlap(Vec3::splat(-10.0), Vec3::splat(10.0), |f, v| {
            seen[f as usize] += 1;
            assert_eq!(*v, faces[f as usize].map(|i| positions[i as usize]));
        });
        for (f, t) in faces.iter().enumerate() {
            let ok = t
                .iter()
                .all(|&i| positions.get(i as usize).is_some_and(|p| p.is_finite()));
            assert_eq!(seen[f], ok as u32, "face {f} {t:?}");
        }
        // The same hierarchy as over the good faces alone (face ids aside).
        let clean = Bvh::new(&m.positions, &m.faces);
        assert_eq!(bvh.node_count(), clean.node_count());
        assert_eq!(bvh.bounds(), clean.bounds());
        // Only faces made entirely of bad corners: nothing to build.
        assert!(Bvh::new(&positions, &[[nan, nan + 1, nan]]).is_empty());
    }
}
