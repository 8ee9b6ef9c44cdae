//! Chaining segments into polylines by the mesh edges (or boundary vertices) their ends share:
//! `vector::chain::chain_segments`.

use glam::{Quat, Vec3};
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::mesh::Mesh;
use linedraw_core::mesh::shapes;
use linedraw_core::mesh::topology::Topology;
use linedraw_core::vector::Chain;
use linedraw_core::vector::chain::{Chainer, ID_FACE_BIT, chain_segments, id_key, id_kind};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineType, NO_EDGE, Segment, Surface, io};
use linedraw_models::{SHARED_MODELS, model_path};
use std::collections::{HashMap, HashSet};

fn segments(s: &Surface, eye: Vec3) -> Vec<Segment> {
    extract_view(
        s,
        &View::of(s, Viewpoint::Eye(eye)),
        FieldParams::default(),
        &ExtractParams::default(),
    )
}

fn of_kind(chains: &[Chain], kind: LineType) -> Vec<&Chain> {
    chains.iter().filter(|c| c.kind == kind).collect()
}

/// `eye` rotated by `deg` degrees about the axis `axis` through `target`.
fn orbit(eye: Vec3, target: Vec3, axis: Vec3, deg: f32) -> Vec3 {
    target + Quat::from_axis_angle(axis.normalize(), deg.to_radians()) * (eye - target)
}

/// Checks everything that must hold of any chaining: every segment in exactly one chain (as a
/// multiset of (kind, face)), each chain's consecutive points are the ends of a segment of its
/// face, point/alpha/face counts agree, ids unique, carry the kind, and are sorted.
fn check_invariants(name: &str, segs: &[Segment], chains: &[Chain]) {
    let mut want: HashMap<(LineType, u32), usize> = HashMap::new();
    for s in segs {
        *want.entry((s.kind, s.face)).or_default() += 1;
    }
    let mut got: HashMap<(LineType, u32), usize> = HashMap::new();
    let mut by_face: HashMap<(LineType, u32), Vec<&Segment>> = HashMap::new();
    for s in segs {
        by_face.entry((s.kind, s.face)).or_default().push(s);
    }
    let mut ids = HashSet::new();
    for c in chains {
        assert!(ids.insert(c.id), "{name}: duplicate id {:#x}", c.id);
        assert_eq!(id_kind(c.id), Some(c.kind), "{name}: id {:#x}", c.id);
        let m = c.faces.len();
        assert!(m >= 1, "{name}: empty chain");
        assert_eq!(c.points.len(), if c.closed { m } else { m + 1 }, "{name}");
        assert_eq!(c.alpha.len(), c.points.len(), "{name}");
        for (i, &f) in c.faces.iter().enumerate() {
            *got.entry((c.kind, f)).or_default() += 1;
            let (a, b) = (c.points[i], c.points[(i + 1) % c.points.len()]);
            // Joint points are taken from one of the two ends, so each chain step matches a
            // segment of its face up to the rounding of the other face's zero crossing.
            let ok = by_face[&(c.kind, f)].iter().any(|s| {
                let tol = 1e-4 * (1.0 + s.p[0].length());
                (a.distance(s.p[0]) < tol && b.distance(s.p[1]) < tol)
                    || (a.distance(s.p[1]) < tol && b.distance(s.p[0]) < tol)
            });
            assert!(
                ok,
                "{name}: chain {:#x} step {i} (face {f}) matches no segment",
                c.id
            );
        }
        for &a in &c.alpha {
            assert!((0.0..=1.0).contains(&a), "{name}: alpha {a}");
        }
    }
    assert_eq!(got, want, "{name}: segments per (kind, face)");
    assert!(
        chains.windows(2).all(|w| w[0].id < w[1].id),
        "{name}: not sorted by id"
    );
}

fn prepare(mesh: Mesh) -> Surface {
    Surface::prepare(mesh)
}

#[test]
fn sphere_contour_is_one_closed_circle() {
    let s = prepare(shapes::icosphere(1.0, 5));
    let segs = segments(&s, Vec3::new(0.0, 0.0, 4.0));
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("sphere", &segs, &chains);
    let nc = segs.iter().filter(|x| x.kind == LineType::Contour).count();
    let c = of_kind(&chains, LineType::Contour);
    assert_eq!(c.len(), 1, "one contour chain");
    let c = c[0];
    assert!(c.closed);
    assert_eq!(c.points.len(), nc);
    assert_eq!(c.faces.len(), nc);
    // The contour generator of the unit sphere seen from distance 4: the circle z = 1/4,
    // radius √15 / 4.
    let r = 15f32.sqrt() / 4.0;
    for p in &c.points {
        assert!((p.z - 0.25).abs() < 2e-3, "{p}");
        assert!((p.truncate().length() - r).abs() < 2e-3, "{p}");
    }
    // Consecutive points go round the circle one way: the signed angle steps all have one
    // sign and sum to ±2π.
    let ang: Vec<f32> = c.points.iter().map(|p| p.y.atan2(p.x)).collect();
    let steps: Vec<f32> = (0..ang.len())
        .map(|i| {
            let d = ang[(i + 1) % ang.len()] - ang[i];
            (d + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI
        })
        .collect();
    let total: f32 = steps.iter().sum();
    assert!(
        (total.abs() - std::f32::consts::TAU).abs() < 1e-3,
        "{total}"
    );
    assert!(steps.iter().all(|d| d.signum() == total.signum()));
    // Its id is its smallest edge, and it starts at that edge.
    let min_edge = segs
        .iter()
        .filter(|x| x.kind == LineType::Contour)
        .flat_map(|x| x.edge)
        .min()
        .unwrap();
    assert_eq!(id_key(c.id), min_edge);
    assert_eq!(c.id & ID_FACE_BIT, 0);
    let start = segs
        .iter()
        .find(|x| x.kind == LineType::Contour && x.edge.contains(&min_edge))
        .unwrap();
    let k = start.edge.iter().position(|&e| e == min_edge).unwrap();
    assert!(c.points[0].distance(start.p[k]) < 1e-5);
}

#[test]
fn sphere_contour_id_and_points_survive_a_small_move() {
    let s = prepare(shapes::icosphere(1.0, 5));
    let eye = Vec3::new(0.0, 0.0, 4.0);
    let a = chain_segments(&segments(&s, eye), s.topology(), s.faces());
    let eye2 = orbit(eye, Vec3::ZERO, Vec3::new(1.0, 0.3, 0.0), 0.1);
    let b = chain_segments(&segments(&s, eye2), s.topology(), s.faces());
    let (a, b) = (
        of_kind(&a, LineType::Contour),
        of_kind(&b, LineType::Contour),
    );
    assert_eq!((a.len(), b.len()), (1, 1));
    assert_eq!(a[0].id, b[0].id);
    assert_eq!(a[0].points.len(), b[0].points.len());
    // Same start, and same direction (the second points are close too).
    assert!(a[0].points[0].distance(b[0].points[0]) < 0.02);
    assert!(a[0].points[1].distance(b[0].points[1]) < 0.02);
}

/// Mean distance of a chain's points from the z axis.
fn mean_rho(c: &Chain) -> f32 {
    c.points.iter().map(|p| p.truncate().length()).sum::<f32>() / c.points.len() as f32
}

#[test]
fn torus_contour_is_an_outer_and_an_inner_loop() {
    let s = prepare(shapes::torus(2.0, 0.6, 200, 60));
    let segs = segments(&s, Vec3::new(0.0, -7.0, 5.0));
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("torus", &segs, &chains);
    // For every angle u around the axis the tube circle has two points where n ⟂ v, so the
    // contour generator is two curves, each going once round the axis: the outer silhouette
    // (on the outer, elliptic half, mean distance from the axis > R = 2) and the rim of the
    // hole (on the inner, hyperbolic half, < R). Seen from 35° above the equatorial plane,
    // κr > 0 all along both (at the hole's rim the view runs mostly along the tube's
    // meridians, curvature 1/r), so nothing is trimmed: two closed loops.
    let c = of_kind(&chains, LineType::Contour);
    assert_eq!(c.len(), 2);
    assert!(c.iter().all(|c| c.closed));
    let mut rho: Vec<f32> = c.iter().map(|c| mean_rho(c)).collect();
    rho.sort_by(f32::total_cmp);
    assert!(rho[0] < 1.8 && rho[1] > 2.2, "{rho:?}");
    let n: usize = c.iter().map(|c| c.points.len()).sum();
    assert_eq!(
        n,
        segs.iter().filter(|x| x.kind == LineType::Contour).count()
    );

    // From 15° above, the rim of the hole crosses the saddle region with the view along the
    // parallels (κr < 0) on the near side: trimmed there into two open pieces, each ending
    // on trimmed (NO_EDGE) ends, while the outer loop stays closed.
    let e = 15f32.to_radians();
    let segs = segments(&s, Vec3::new(0.0, -e.cos(), e.sin()) * 8.6);
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("torus 15°", &segs, &chains);
    let c = of_kind(&chains, LineType::Contour);
    assert_eq!(c.len(), 3);
    let closed: Vec<_> = c.iter().filter(|c| c.closed).collect();
    assert_eq!(closed.len(), 1);
    assert!(mean_rho(closed[0]) > 2.2);
    let trimmed: Vec<Vec3> = segs
        .iter()
        .filter(|x| x.kind == LineType::Contour)
        .flat_map(|x| {
            (0..2)
                .filter(|&k| x.edge[k] == NO_EDGE)
                .map(|k| x.p[k])
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(
        trimmed.len(),
        2 * 2,
        "two open pieces, each with two trimmed ends"
    );
    for o in c.iter().filter(|c| !c.closed) {
        assert!(mean_rho(o) < 2.0);
        for end in [o.points[0], *o.points.last().unwrap()] {
            assert!(
                trimmed.contains(&end),
                "open chains end where they were trimmed"
            );
        }
    }
}

/// A `n × n` grid patch of unit squares in the plane z = 0 with the squares `holes` removed.
fn grid_with_holes(n: u32, holes: &[(u32, u32)]) -> Mesh {
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            pos.push(Vec3::new(i as f32, j as f32, 0.0));
        }
    }
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if holes.contains(&(i, j)) {
                continue;
            }
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    Mesh::new(pos, faces)
}

/// Number of loops of boundary edges: components of a union-find over boundary edges joined
/// at shared vertices.
fn boundary_components(topo: &Topology, faces: &[[u32; 3]]) -> usize {
    let bdy: Vec<[u32; 2]> = (0..topo.edge_count())
        .filter(|&e| topo.is_boundary(e as u32))
        .map(|e| topo.edge(e, faces))
        .collect();
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn find(p: &mut HashMap<u32, u32>, x: u32) -> u32 {
        let q = *p.entry(x).or_insert(x);
        if q == x {
            return x;
        }
        let r = find(p, q);
        p.insert(x, r);
        r
    }
    for [a, b] in &bdy {
        let (ra, rb) = (find(&mut parent, *a), find(&mut parent, *b));
        if ra != rb {
            parent.insert(ra, rb);
        }
    }
    let verts: Vec<u32> = parent.keys().copied().collect();
    verts
        .into_iter()
        .map(|v| find(&mut parent, v))
        .collect::<HashSet<_>>()
        .len()
}

#[test]
fn grid_boundaries_are_one_loop_per_hole_plus_the_rim() {
    let holes = [(2, 2), (5, 5), (2, 6), (7, 1)];
    let s = prepare(grid_with_holes(10, &holes));
    let segs = segments(&s, Vec3::new(3.0, 4.0, 20.0));
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("grid", &segs, &chains);
    let b = of_kind(&chains, LineType::Boundary);
    assert_eq!(b.len(), 1 + holes.len());
    assert!(b.iter().all(|c| c.closed));
    let mut sizes: Vec<usize> = b.iter().map(|c| c.faces.len()).collect();
    sizes.sort();
    assert_eq!(sizes, vec![4, 4, 4, 4, 40]);
    // Boundary chains follow the face winding (counter-clockwise faces seen from +z: the rim
    // counter-clockwise, the holes clockwise), and start at their smallest vertex.
    for c in &b {
        let area: f32 = (0..c.points.len())
            .map(|i| {
                let (p, q) = (c.points[i], c.points[(i + 1) % c.points.len()]);
                p.x * q.y - q.x * p.y
            })
            .sum::<f32>()
            / 2.0;
        let want = if c.faces.len() == 40 { 100.0 } else { -1.0 };
        assert!((area - want).abs() < 1e-3, "area {area}");
        let min = c
            .points
            .iter()
            .min_by(|p, q| (p.y, p.x).partial_cmp(&(q.y, q.x)).unwrap())
            .unwrap();
        assert_eq!(c.points[0], *min, "starts at the vertex of smallest id");
    }
    // Ids: the smallest boundary edge of each loop.
    let keys: HashSet<u32> = b.iter().map(|c| id_key(c.id)).collect();
    assert_eq!(keys.len(), b.len());
}

#[test]
fn bunny_boundaries_are_closed_loops_one_per_hole() {
    let Some(p) = model_path("stanford-bunny.ply") else {
        return;
    };
    let s = prepare(io::load(&p).unwrap());
    let eye = s.bsphere().center + Vec3::new(0.0, 0.0, 5.0 * s.bsphere().radius);
    let segs = segments(&s, eye);
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("bunny", &segs, &chains);
    let b = of_kind(&chains, LineType::Boundary);
    let holes = boundary_components(s.topology(), s.faces());
    eprintln!(
        "bunny: {holes} holes, boundary chain sizes {:?}",
        b.iter().map(|c| c.faces.len()).collect::<Vec<_>>()
    );
    assert!(b.iter().all(|c| c.closed));
    assert_eq!(b.iter().map(|c| c.faces.len()).sum::<usize>(), 223);
    assert_eq!(b.len(), holes);
}

#[test]
fn shared_models_chain_far_below_segment_count() {
    let mut seen = 0;
    for info in SHARED_MODELS {
        let Some(p) = model_path(info.file) else {
            continue;
        };
        seen += 1;
        let s = prepare(io::load(&p).unwrap());
        let eye = s.bsphere().center + Vec3::new(0.0, 0.0, 5.0 * s.bsphere().radius);
        let segs = segments(&s, eye);
        let t = std::time::Instant::now();
        let chains = chain_segments(&segs, s.topology(), s.faces());
        let dt = t.elapsed();
        check_invariants(info.file, &segs, &chains);
        let mut line = format!("{}: {} segs in {:.2?}", info.file, segs.len(), dt);
        for kind in LineType::ALL {
            let ns = segs.iter().filter(|x| x.kind == kind).count();
            let c = of_kind(&chains, kind);
            let closed = c.iter().filter(|c| c.closed).count();
            let n: usize = c.iter().map(|c| c.faces.len()).sum();
            assert_eq!(n, ns, "{}: {kind:?}", info.file);
            line += &format!(
                "; {} {ns} segs -> {} chains ({closed} closed)",
                kind.short_name(),
                c.len()
            );
        }
        eprintln!("{line}");
        assert!(
            4 * chains.len() <= segs.len(),
            "{}: {} chains of {} segments",
            info.file,
            chains.len(),
            segs.len()
        );
    }
    eprintln!("{seen} shared models");
}

/// A contour segment of face `face` from a point on edge `e0` to one on `e1`.
fn seg(kind: LineType, face: u32, p: [Vec3; 2], edge: [u32; 2]) -> Segment {
    Segment {
        kind,
        face,
        p,
        edge,
        alpha: [1.0, 0.5],
    }
}

#[test]
fn non_manifold_edge_joins_the_first_two_and_leaves_the_third_an_end() {
    // Three triangles on the edge (0, 1), apexes 2, 3, 4.
    let pos = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::new(0.5, 1.0, 0.0),
        Vec3::new(0.5, -1.0, 0.0),
        Vec3::new(0.5, 0.0, 1.0),
    ];
    let faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]];
    let topo = Topology::build(pos.len(), &faces);
    assert_eq!(topo.nonmanifold_edges, 1);
    let e = |a: u32, b: u32| {
        (0..topo.edge_count())
            .position(|x| topo.edge(x, &faces) == [a.min(b), a.max(b)])
            .unwrap() as u32
    };
    let mid = 0.5 * (pos[0] + pos[1]);
    let on = |a: usize, b: usize| 0.5 * (pos[a] + pos[b]);
    let c = LineType::Contour;
    let segs = vec![
        // Face 0: from the apex side (0, 2) to the shared edge.
        seg(c, 0, [on(0, 2), mid], [e(0, 2), e(0, 1)]),
        // Face 1: from the shared edge to (0, 3).
        seg(c, 1, [mid, on(0, 3)], [e(0, 1), e(0, 3)]),
        // Face 2: the third end on the shared edge.
        seg(c, 2, [mid, on(0, 4)], [e(0, 1), e(0, 4)]),
        // A suggestive contour on the same edge joins none of them.
        seg(LineType::Suggestive, 0, [mid, on(1, 2)], [e(0, 1), e(1, 2)]),
        // A piece trimmed at both ends.
        seg(c, 1, [on(0, 3), on(1, 3)], [NO_EDGE, NO_EDGE]),
    ];
    let chains = chain_segments(&segs, &topo, &faces);
    check_invariants("fan", &segs, &chains);
    let cc = of_kind(&chains, c);
    assert_eq!(cc.len(), 3);
    let long: Vec<_> = cc.iter().filter(|c| c.faces.len() == 2).collect();
    assert_eq!(
        long.len(),
        1,
        "faces 0 and 1 (first in segment order) joined"
    );
    let long = long[0];
    assert!(!long.closed);
    assert_eq!(long.points.len(), 3);
    assert_eq!(long.points[1], mid);
    // The joint alpha is the mean of the two ends' (0.5 and 1).
    assert_eq!(long.alpha[1], 0.75);
    // The end on edge (0, 2) has a smaller edge id than the one on (0, 3): it starts there.
    assert!(e(0, 2) < e(0, 3));
    assert_eq!(long.faces, vec![0, 1]);
    assert_eq!(long.points[0], on(0, 2));
    // Face 2's segment alone, also keyed by edge (0, 1): same key, next rank.
    let third = cc.iter().find(|c| c.faces == [2]).unwrap();
    assert_eq!(id_key(third.id), e(0, 1));
    assert_eq!(id_key(long.id), e(0, 1));
    assert_ne!(third.id, long.id);
    // The trimmed piece is keyed by its face.
    let lone = cc.iter().find(|c| c.faces == [1]).unwrap();
    assert_eq!(lone.id & ID_FACE_BIT, ID_FACE_BIT);
    assert_eq!(id_key(lone.id), 1);
    assert_eq!(
        lone.points,
        vec![on(0, 3), on(1, 3)],
        "keeps its own direction"
    );
    let sc = of_kind(&chains, LineType::Suggestive);
    assert_eq!(sc.len(), 1);
    assert_eq!(sc[0].faces, vec![0]);
}

#[test]
fn bowtie_boundary_vertex_keeps_both_loops_closed() {
    // Two triangles touching at vertex 0 only: two boundary loops through one vertex.
    let pos = [
        Vec3::ZERO,
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(-1.0, -1.0, 0.0),
    ];
    let faces = vec![[0, 1, 2], [0, 3, 4]];
    let s = prepare(Mesh::new(pos.to_vec(), faces));
    let segs = segments(&s, Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(segs.len(), 6);
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("bowtie", &segs, &chains);
    let b = of_kind(&chains, LineType::Boundary);
    assert!(b.iter().all(|c| c.closed));
    assert_eq!(b.iter().map(|c| c.faces.len()).sum::<usize>(), 6);
    // In segment order the first arrival at vertex 0 (face 0's side 2 → 0) joins the first
    // departure (face 0's side 0 → 1): face 0's loop closes on itself, and so does face 1's.
    assert_eq!(b.len(), 2);
    for c in &b {
        assert_eq!(c.points[0], Vec3::ZERO, "starts at vertex 0, the smallest");
        assert_eq!(c.faces[0], c.faces[2]);
    }
    // Counter-clockwise, as the faces wind.
    assert_eq!(b[0].points[1], pos[1]);
}

/// The same segments, listed backwards with contour and suggestive segments turned round.
fn reversed(segs: &[Segment]) -> Vec<Segment> {
    segs.iter()
        .rev()
        .map(|s| {
            let mut s = *s;
            if s.kind != LineType::Boundary {
                s.p.swap(0, 1);
                s.edge.swap(0, 1);
                s.alpha.swap(0, 1);
            }
            s
        })
        .collect()
}

#[test]
fn chains_do_not_depend_on_segment_order_or_direction() {
    let Some(p) = model_path("stanford-bunny.ply") else {
        return;
    };
    let s = prepare(io::load(&p).unwrap());
    let eye = s.bsphere().center + Vec3::new(1.0, 2.0, 5.0) * s.bsphere().radius;
    let segs = segments(&s, eye);
    let a = chain_segments(&segs, s.topology(), s.faces());
    let b = chain_segments(&reversed(&segs), s.topology(), s.faces());
    assert_eq!(
        a,
        chain_segments(&segs, s.topology(), s.faces()),
        "deterministic"
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((x.id, x.kind, x.closed), (y.id, y.kind, y.closed));
        let lone_trimmed = x.faces.len() == 1 && x.id & ID_FACE_BIT != 0;
        let mut yp = y.points.clone();
        if lone_trimmed && x.points[0] != yp[0] {
            yp.reverse();
        }
        assert_eq!(x.faces, y.faces, "{:#x}", x.id);
        for (p, q) in x.points.iter().zip(&yp) {
            assert!(p.distance(*q) < 1e-5, "{:#x}: {p} vs {q}", x.id);
        }
    }
}

#[test]
fn bunny_long_chains_keep_their_ids_when_the_eye_moves() {
    let Some(p) = model_path("stanford-bunny.ply") else {
        return;
    };
    let s = prepare(io::load(&p).unwrap());
    let c = s.bsphere().center;
    let eye = c + Vec3::new(0.0, 0.0, 5.0 * s.bsphere().radius);
    let a = chain_segments(&segments(&s, eye), s.topology(), s.faces());
    for (axis, deg) in [
        (Vec3::Y, 0.1),
        (Vec3::X, -0.1),
        (Vec3::new(1.0, 1.0, 0.0), 0.1),
    ] {
        let b = chain_segments(
            &segments(&s, orbit(eye, c, axis, deg)),
            s.topology(),
            s.faces(),
        );
        let by_id: HashMap<u64, &Chain> = b.iter().map(|c| (c.id, c)).collect();
        let long: Vec<&Chain> = a.iter().filter(|c| c.faces.len() >= 20).collect();
        let kept: Vec<(&Chain, &Chain)> = long
            .iter()
            .filter_map(|c| by_id.get(&c.id).map(|d| (*c, *d)))
            .collect();
        let same_len = kept
            .iter()
            .filter(|(c, d)| c.points.len() == d.points.len())
            .count();
        let same_start = kept
            .iter()
            .filter(|(c, d)| c.points[0].distance(d.points[0]) < 0.01 * s.bsphere().radius)
            .count();
        eprintln!(
            "bunny {axis} {deg}°: {} long chains, {} ids kept, {same_len} with the same \
             point count, {same_start} with the same start",
            long.len(),
            kept.len()
        );
        // A small move changes a line's length by a segment here and there (where the zero
        // set crosses a vertex, or a trimmed end moves across an edge), so the point counts
        // mostly but not always stay the same; the ids and starts should.
        assert!(
            5 * kept.len() >= 4 * long.len(),
            "{} of {}",
            kept.len(),
            long.len()
        );
        assert!(
            3 * same_len >= 2 * kept.len(),
            "{same_len} of {}",
            kept.len()
        );
        assert!(
            5 * same_start >= 4 * kept.len(),
            "{same_start} of {}",
            kept.len()
        );
        assert!(long.len() >= 10);
    }
}

/// A unit sphere with many small bumps: lots of contours and suggestive contours.
fn bumpy_sphere(levels: u32, freq: f32, amp: f32) -> Mesh {
    let mut m = shapes::icosphere(1.0, levels);
    for p in &mut m.positions {
        let b = (freq * p.x).sin() * (freq * p.y).sin() * (freq * p.z).sin();
        *p *= 1.0 + amp * b;
    }
    m
}

#[test]
fn a_reused_chainer_gives_what_a_fresh_one_gives() {
    let sphere = prepare(shapes::icosphere(1.0, 5));
    let torus = prepare(shapes::torus(2.0, 0.6, 200, 60));
    let grid = prepare(grid_with_holes(10, &[(2, 2), (5, 5)]));
    let mut chainer = Chainer::new();
    for (s, eye) in [
        (&torus, Vec3::new(0.0, -7.0, 5.0)),
        (&sphere, Vec3::new(0.0, 0.0, 4.0)),
        (&torus, Vec3::new(1.0, -7.0, 2.0)),
        (&grid, Vec3::new(3.0, 4.0, 20.0)),
        (&sphere, Vec3::new(0.0, 3.0, 3.0)),
    ] {
        let segs = segments(s, eye);
        assert_eq!(
            chainer.chain(&segs, s.topology(), s.faces()),
            chain_segments(&segs, s.topology(), s.faces())
        );
    }
    // A second run over the same segments (the joining table must be clean again).
    let segs = segments(&torus, Vec3::new(0.0, -7.0, 5.0));
    let a = chainer.chain(&segs, torus.topology(), torus.faces());
    assert_eq!(a, chainer.chain(&segs, torus.topology(), torus.faces()));
    assert_eq!(of_kind(&a, LineType::Contour).len(), 2);
}

#[test]
fn large_segment_sets_chain_with_the_invariants_and_a_reused_chainer_agrees() {
    // 1.3M faces in release (124k segments); a quarter of that in debug builds. Speed is
    // measured by the benchmarks, not here.
    let levels = if cfg!(debug_assertions) { 7 } else { 8 };
    let s = prepare(bumpy_sphere(levels, 110.0, 0.01));
    let segs = segments(&s, Vec3::new(0.3, 0.5, 4.0));
    let chains = chain_segments(&segs, s.topology(), s.faces());
    check_invariants("bumpy", &segs, &chains);
    let mut chainer = Chainer::new();
    for _ in 0..2 {
        assert_eq!(chainer.chain(&segs, s.topology(), s.faces()), chains);
    }
    assert!(segs.len() >= 50_000, "{}", segs.len());
    assert!(4 * chains.len() <= segs.len());
}
