//! Edge and global line types: creases, material boundaries, intersection lines and the
//! exterior silhouette, against answers computed here independently.

use glam::Vec3;
use linedraw_core::View;
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::vector::chain::chain_segments;
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::Viewpoint;
use linedraw_core::{LineSet, LineType, LoadError, Mesh, Segment, Surface, io, mesh::shapes};
use linedraw_models::model_path;
use std::collections::{BTreeSet, HashMap};
use std::path::Path;

fn lines(s: &Surface, vp: Viewpoint, lines: LineSet, crease_deg: f32) -> Vec<Segment> {
    let ep = ExtractParams {
        lines,
        crease_angle_deg: crease_deg,
        ..ExtractParams::default()
    };
    extract_view(s, &View::of(s, vp), FieldParams::default(), &ep)
}

/// The mesh edges (file vertex numbers, smaller first) of segments along mesh edges, checking that
/// each runs exactly from one vertex of its edge to the other and that no edge comes twice.
fn edge_set(s: &Surface, segs: &[Segment], kind: LineType) -> BTreeSet<(u32, u32)> {
    let mut out = BTreeSet::new();
    for g in segs.iter().filter(|g| g.kind == kind) {
        assert_eq!(g.edge[0], g.edge[1]);
        let [a, b] = s.topology().edge(g.edge[0] as usize, s.faces());
        let (pa, pb) = (s.positions()[a as usize], s.positions()[b as usize]);
        assert!(
            (g.p == [pa, pb]) || (g.p == [pb, pa]),
            "segment runs along its edge"
        );
        assert!(s.faces()[g.face as usize].contains(&a) && s.faces()[g.face as usize].contains(&b));
        // By the file's vertex numbers, as the expected sets are made from the file's mesh.
        let (a, b) = (s.topology().file_number(a), s.topology().file_number(b));
        assert!(
            out.insert((a.min(b), a.max(b))),
            "edge {a}-{b} emitted twice"
        );
    }
    out
}

/// The creases of a face list computed from scratch: edges (smaller vertex first) with more
/// than two faces, or two faces whose unit normals are more than `deg` degrees apart.
fn expected_creases(positions: &[Vec3], faces: &[[u32; 3]], deg: f32) -> BTreeSet<(u32, u32)> {
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, t) in faces.iter().enumerate() {
        for j in 0..3 {
            let (a, b) = (t[j], t[(j + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let normal = |f: usize| {
        let p = faces[f].map(|v| positions[v as usize].as_dvec3());
        (p[1] - p[0]).cross(p[2] - p[0]).normalize()
    };
    let thr = (deg as f64).to_radians();
    by_edge
        .into_iter()
        .filter(|(_, fs)| match fs.len() {
            1 => false,
            2 => normal(fs[0]).dot(normal(fs[1])).clamp(-1.0, 1.0).acos() > thr,
            _ => true,
        })
        .map(|(e, _)| e)
        .collect()
}

/// Compares the extracted creases with the expected ones, allowing disagreement only for edges
/// whose angle is within `tol_deg` of the threshold (f32 versus f64 rounding).
fn check_creases(name: &str, mesh: Mesh, deg: f32) -> usize {
    let (pos, faces) = (mesh.positions.clone(), mesh.faces.clone());
    let s = Surface::prepare(mesh);
    let segs = lines(
        &s,
        Viewpoint::Eye(Vec3::new(0.0, 0.0, 10.0)),
        LineSet::only(LineType::Crease),
        deg,
    );
    assert!(segs.iter().all(|g| g.kind == LineType::Crease));
    let got = edge_set(&s, &segs, LineType::Crease);
    let want = expected_creases(&pos, &faces, deg);
    let near = |(a, b): (u32, u32)| {
        let lo = expected_creases(&pos, &faces, deg - 1e-3);
        let hi = expected_creases(&pos, &faces, deg + 1e-3);
        lo.contains(&(a, b)) && !hi.contains(&(a, b))
    };
    let diff: Vec<_> = got.symmetric_difference(&want).copied().collect();
    assert!(
        diff.iter().all(|&e| near(e)),
        "{name}: {} creases, {} expected, differing: {:?}",
        got.len(),
        want.len(),
        &diff[..diff.len().min(10)]
    );
    assert!(!want.is_empty(), "{name} has creases");
    got.len()
}

#[test]
fn fandisk_and_rocker_arm_creases_are_the_edges_above_the_angle() {
    for (name, deg) in [
        ("fandisk.ply", 30.0),
        ("fandisk.ply", 60.0),
        ("rocker-arm.ply", 30.0),
        ("rocker-arm.ply", 45.0),
    ] {
        let Some(p) = model_path(name) else { continue };
        let mesh = io::load(&p).unwrap();
        let n = check_creases(name, mesh, deg);
        eprintln!("{name} at {deg}°: {n} crease edges");
    }
}

/// A closed axis-aligned cube of 12 triangles (8 vertices).
fn cube() -> Mesh {
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let positions = vec![
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(1.0, 1.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, 0.0, 1.0),
        v(1.0, 0.0, 1.0),
        v(1.0, 1.0, 1.0),
        v(0.0, 1.0, 1.0),
    ];
    let quads = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    let faces = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::new(positions, faces)
}

#[test]
fn cube_creases_are_its_twelve_edges_not_the_diagonals() {
    let s = Surface::prepare(cube());
    let segs = lines(
        &s,
        Viewpoint::Eye(Vec3::new(3.0, 2.0, 4.0)),
        LineSet::only(LineType::Crease),
        30.0,
    );
    let got = edge_set(&s, &segs, LineType::Crease);
    assert_eq!(got.len(), 12);
    // The file's numbers: the file's positions.
    let file = cube().positions;
    for (a, b) in got {
        let d = file[a as usize] - file[b as usize];
        assert_eq!(d.abs().max_element(), 1.0);
        assert_eq!(d.abs().element_sum(), 1.0, "axis edge, not a diagonal");
    }
    // Above 90° there are none.
    let none = lines(
        &s,
        Viewpoint::Eye(Vec3::new(3.0, 2.0, 4.0)),
        LineSet::only(LineType::Crease),
        90.5,
    );
    assert!(none.is_empty());
}

/// A 3 x 2 grid of vertices in z = 0 (two unit squares side by side) as OBJ text, the left
/// square with material `red`, the right one `blue`.
const TWO_MATERIALS: &str = "\
mtllib two.mtl
v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0
v 2 1 0
usemtl red
f 1 2 5 4
usemtl blue
f 2 3 6 5
";

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("linedraw-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn obj_materials_round_trip_to_the_edge_between_them() {
    let p = temp_file("two.obj", TWO_MATERIALS.as_bytes());
    let mesh = io::load(&p).unwrap();
    // Id 0 is the (empty) group of faces before the first `usemtl`; red 1, blue 2.
    assert_eq!(mesh.groups, Some(vec![1, 1, 2, 2]));
    let s = Surface::prepare(mesh.clone());
    let segs = lines(
        &s,
        Viewpoint::Eye(Vec3::new(1.0, 0.5, 5.0)),
        LineSet::only(LineType::Material).with(LineType::Boundary),
        30.0,
    );
    // Exactly the shared edge between vertex 2 and 5 (0-based 1 and 4).
    assert_eq!(
        edge_set(&s, &segs, LineType::Material),
        BTreeSet::from([(1, 4)])
    );
    assert_eq!(edge_set(&s, &segs, LineType::Boundary).len(), 6);
    // The groups survive a PLY round trip, and so do the material lines.
    let ply = io::write_ply(&mesh);
    let back = io::load_bytes(&ply, io::Format::Ply, Path::new("two.ply")).unwrap();
    assert_eq!(back, mesh);
    // Without groups: no material lines.
    let plain = Surface::prepare(Mesh::new(mesh.positions.clone(), mesh.faces.clone()));
    assert!(
        lines(
            &plain,
            Viewpoint::Eye(Vec3::Z * 5.0),
            LineSet::only(LineType::Material),
            30.0
        )
        .is_empty()
    );
}

#[test]
fn obj_groups_apply_only_without_materials() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\ng lid top\nf 1 3 4\n";
    let m = io::load_bytes(text.as_bytes(), io::Format::Obj, Path::new("g.obj")).unwrap();
    assert_eq!(m.groups, Some(vec![0, 1]));
    let with_mtl = format!("usemtl a\n{text}");
    let m = io::load_bytes(with_mtl.as_bytes(), io::Format::Obj, Path::new("m.obj")).unwrap();
    assert_eq!(m.groups, Some(vec![1, 1]), "usemtl wins over g");
    let none = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    let m = io::load_bytes(none.as_bytes(), io::Format::Obj, Path::new("n.obj")).unwrap();
    assert_eq!(m.groups, None);
}

#[test]
fn bad_group_data_is_a_typed_error_naming_file_and_line() {
    let bad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl\nf 1 2 3\n";
    match io::load_bytes(bad.as_bytes(), io::Format::Obj, Path::new("bad.obj")) {
        Err(LoadError::Parse { path, location, .. }) => {
            assert_eq!(path, Path::new("bad.obj"));
            assert_eq!(location, "line 4");
        }
        other => panic!("{other:?}"),
    }
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
               property float z\nelement face 2\nproperty list uchar int vertex_indices\n\
               property int material_index\nend_header\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2 4\n\
               3 0 2 1 -2\n";
    match io::load_bytes(ply.as_bytes(), io::Format::Ply, Path::new("bad.ply")) {
        Err(e @ LoadError::Parse { .. }) => {
            let msg = e.to_string();
            assert!(msg.starts_with("bad.ply: face 1: group id -2"), "{msg}");
            assert!(msg.contains("line 15"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    let good = ply.replace("-2", "7");
    let m = io::load_bytes(good.as_bytes(), io::Format::Ply, Path::new("ok.ply")).unwrap();
    assert_eq!(m.groups, Some(vec![4, 7]));
    let float = ply.replace("property int material_index", "property float segment");
    match io::load_bytes(float.as_bytes(), io::Format::Ply, Path::new("f.ply")) {
        Err(e @ LoadError::Parse { .. }) => {
            assert!(e.to_string().contains("header"), "{e}");
            assert!(e.to_string().contains("segment"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

/// Two unit icospheres, the second shifted by `d`, in one mesh.
fn two_spheres(d: Vec3, levels: u32) -> Mesh {
    let a = shapes::icosphere(1.0, levels);
    let b = shapes::icosphere(1.0, levels);
    let n = a.positions.len() as u32;
    let mut positions = a.positions.clone();
    positions.extend(b.positions.iter().map(|&p| p + d));
    let mut faces = a.faces.clone();
    faces.extend(b.faces.iter().map(|t| t.map(|v| v + n)));
    Mesh::new(positions, faces)
}

#[test]
fn overlapping_spheres_intersect_in_their_analytic_circle() {
    let d = Vec3::new(0.83, 0.21, -0.12);
    let s = Surface::prepare(two_spheres(d, 4));
    let segs = lines(
        &s,
        Viewpoint::Eye(Vec3::new(0.0, 0.0, 6.0)),
        LineSet::only(LineType::Intersection),
        30.0,
    );
    assert!(segs.len() > 50, "{} segments", segs.len());
    // The circle: in the plane p·d̂ = |d|/2, radius sqrt(1 - |d|²/4) about d/2. The mesh's
    // faces are chords of the spheres, so points lie slightly inside both (sagitta of an edge
    // of about 0.07: under 1e-3).
    let (dn, h) = (d.normalize(), 0.5 * d.length());
    let radius = (1.0 - h * h).sqrt();
    let mut len = 0.0;
    for g in &segs {
        assert_eq!(g.kind, LineType::Intersection);
        for p in g.p {
            assert!((p.dot(dn) - h).abs() < 2e-3, "off the plane: {p}");
            let r = (p - dn * p.dot(dn)).length();
            assert!((r - radius).abs() < 3e-3, "radius {r} vs {radius}");
        }
        len += g.p[0].distance(g.p[1]);
    }
    let circ = std::f32::consts::TAU * radius;
    assert!((len - circ).abs() < 0.01 * circ, "length {len} vs {circ}");
    // It chains into one closed loop through the mesh edges its ends lie on.
    let chains = chain_segments(&segs, s.topology(), s.faces());
    assert_eq!(chains.len(), 1, "one intersection curve");
    assert!(chains[0].closed);
    assert_eq!(chains[0].points.len(), segs.len());
    // Computed once and cached: the same slice twice.
    assert!(std::ptr::eq(s.intersections(), s.intersections()));
}

#[test]
fn a_closed_sphere_does_not_intersect_itself() {
    let s = Surface::prepare(shapes::icosphere(1.0, 4));
    assert!(s.intersections().is_empty());
    let t = Surface::prepare(shapes::torus(1.0, 0.35, 96, 48));
    assert!(t.intersections().is_empty());
}

#[test]
fn sphere_silhouette_is_its_contour_circle() {
    let s = Surface::prepare(shapes::icosphere(1.0, 5));
    let eye = Vec3::new(0.3, 0.4, 5.0);
    let vp = Viewpoint::Eye(eye);
    let segs = lines(
        &s,
        vp,
        LineSet::only(LineType::Contour).with(LineType::Silhouette),
        30.0,
    );
    let c: Vec<&Segment> = segs
        .iter()
        .filter(|g| g.kind == LineType::Contour)
        .collect();
    let sil: Vec<&Segment> = segs
        .iter()
        .filter(|g| g.kind == LineType::Silhouette)
        .collect();
    assert!(!c.is_empty());
    assert_eq!(sil.len(), c.len(), "every contour segment is silhouette");
    for (a, b) in c.iter().zip(&sil) {
        assert_eq!((a.p, a.edge, a.face), (b.p, b.edge, b.face));
    }
    // Asked alone, the silhouette comes without the contours it was found from.
    let alone = lines(&s, vp, LineSet::only(LineType::Silhouette), 30.0);
    assert!(alone.iter().all(|g| g.kind == LineType::Silhouette));
    assert_eq!(alone.len(), sil.len());
    // One closed chain.
    let chains = chain_segments(&alone, s.topology(), s.faces());
    assert_eq!(chains.len(), 1);
    assert!(chains[0].closed);
}

/// Projects onto the image plane of an orthographic view along -`dir`: (x, y) in the basis.
fn plane_coords(dir: Vec3) -> impl Fn(Vec3) -> glam::Vec2 {
    let u = dir.any_orthonormal_vector();
    let w = dir.cross(u);
    move |p| glam::Vec2::new(p.dot(u), p.dot(w))
}

#[test]
fn oblique_torus_silhouette_is_the_outline_and_the_hole_not_the_inner_rim() {
    // Torus about z (R = 1, r = 0.35). Seen from 60° off its axis the hole is partly open (the
    // background shows through it) and part of the near inner rim's contour lies in front of
    // the far side of the tube; from 75° the hole is closed.
    let s = Surface::prepare(shapes::torus(1.0, 0.35, 192, 72));
    let (outer, hole, interior) = torus_view(&s, 60.0);
    assert!(
        outer > 0 && hole > 0 && interior > 0,
        "{outer} {hole} {interior}"
    );
    let (outer, hole, interior) = torus_view(&s, 75.0);
    assert!(
        outer > 0 && hole == 0 && interior > 0,
        "{outer} {hole} {interior}"
    );
}

/// Checks the torus's silhouette seen `deg` degrees off its axis (orthographic) against the
/// analytic torus, and returns the numbers of silhouette segments outside and inside the tube
/// circle (the outer outline and the hole's), and of interior contour segments (not
/// silhouette).
fn torus_view(s: &Surface, deg: f32) -> (usize, usize, usize) {
    let a = deg.to_radians();
    let dir = Vec3::new(0.0, -a.sin(), a.cos());
    let vp = Viewpoint::Direction(dir);
    let segs = lines(
        s,
        vp,
        LineSet::only(LineType::Contour).with(LineType::Silhouette),
        30.0,
    );
    let sil: Vec<&Segment> = segs
        .iter()
        .filter(|g| g.kind == LineType::Silhouette)
        .collect();
    // Independent answer, in the image plane: the region the torus covers, sampled on a fine
    // grid by casting rays against the analytic torus (the implicit surface). A silhouette
    // point must have background within a small distance outward and torus inward.
    let proj = plane_coords(dir);
    let inside_torus = |p: Vec3| {
        let q = (p.x * p.x + p.y * p.y).sqrt() - 1.0;
        q * q + p.z * p.z < 0.35 * 0.35
    };
    // Whether the line of sight through image point x (in plane coordinates) meets the torus.
    let u = dir.any_orthonormal_vector();
    let w = dir.cross(u);
    let covered = |x: glam::Vec2| {
        let base = u * x.x + w * x.y;
        (-300..=300).any(|k| inside_torus(base + dir * (k as f32 * 0.005)))
    };
    let mut outer = 0usize;
    let mut hole = 0usize;
    for g in &sil {
        let m = 0.5 * (g.p[0] + g.p[1]);
        let x = proj(m);
        // Background within 0.03 of the point in some direction, in the image plane.
        let bg_near = (0..16).any(|k| {
            let t = k as f32 * std::f32::consts::TAU / 16.0;
            !covered(x + 0.03 * glam::Vec2::new(t.cos(), t.sin()))
        });
        assert!(bg_near, "silhouette point {m} has no background beside it");
        let rho = (m.x * m.x + m.y * m.y).sqrt();
        if rho > 1.0 { outer += 1 } else { hole += 1 }
    }
    // Conversely, contours in front of the surface (the inner rim nearest the eye, over the
    // far tube) are not silhouette: every contour segment whose surroundings are all covered
    // within 0.03 is left out.
    let sil_faces: BTreeSet<u32> = sil.iter().map(|g| g.face).collect();
    let mut interior = 0;
    for g in segs.iter().filter(|g| g.kind == LineType::Contour) {
        let m = 0.5 * (g.p[0] + g.p[1]);
        let x = proj(m);
        let all_covered = (0..16).all(|k| {
            let t = k as f32 * std::f32::consts::TAU / 16.0;
            covered(x + 0.03 * glam::Vec2::new(t.cos(), t.sin()))
        });
        // Hidden contours count as interior too (covered all round).
        if all_covered {
            interior += 1;
            assert!(
                !sil_faces.contains(&g.face),
                "interior contour {m} marked silhouette"
            );
        }
    }
    (outer, hole, interior)
}

#[test]
fn cube_silhouette_includes_its_outline_creases() {
    // Seen from a generic eye, a cube's outline is the hexagon of the six edges between a face
    // turned towards the eye and one turned away; those edges are silhouette, whole.
    let s = Surface::prepare(cube());
    let eye = Vec3::new(3.1, 2.3, 4.2);
    let segs = lines(
        &s,
        Viewpoint::Eye(eye),
        LineSet::only(LineType::Silhouette),
        30.0,
    );
    let whole: BTreeSet<(u32, u32)> = segs
        .iter()
        .filter(|g| g.kind == LineType::Silhouette && g.edge[0] == g.edge[1])
        .map(|g| {
            let [a, b] = s.topology().edge(g.edge[0] as usize, s.faces());
            (a, b)
        })
        .collect();
    let front = |t: &[u32; 3]| {
        let p = t.map(|v| s.positions()[v as usize]);
        (p[1] - p[0]).cross(p[2] - p[0]).dot(eye - p[0]) > 0.0
    };
    let mut by_edge: HashMap<(u32, u32), Vec<bool>> = HashMap::new();
    for t in s.faces() {
        for j in 0..3 {
            let (a, b) = (t[j], t[(j + 1) % 3]);
            by_edge
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(front(t));
        }
    }
    let want: BTreeSet<(u32, u32)> = by_edge
        .into_iter()
        .filter(|(_, f)| f.len() == 2 && f[0] != f[1])
        .map(|(e, _)| e)
        .collect();
    assert_eq!(want.len(), 6);
    assert_eq!(whole, want);
    // The outline chains into one closed loop through the cube's corners.
    let outline: Vec<Segment> = segs
        .iter()
        .filter(|g| g.edge[0] == g.edge[1])
        .copied()
        .collect();
    let chains = chain_segments(&outline, s.topology(), s.faces());
    assert_eq!(chains.len(), 1);
    assert!(chains[0].closed && chains[0].points.len() == 6);
}
