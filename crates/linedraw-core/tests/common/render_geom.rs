//! Test geometry shared by the `render_*` tests (included with `#[path]`).
#![allow(dead_code)]

use glam::Vec3;
use linedraw_core::raster::SurfaceRef;
use linedraw_core::{Camera, LineType, NO_EDGE, Projection, Segment};

/// An owned triangle mesh with unit vertex normals.
pub struct Shape {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub faces: Vec<[u32; 3]>,
    /// `normals` split into x, y and z, as [`SurfaceRef`] takes them.
    normal_xyz: [Vec<f32>; 3],
}

impl Shape {
    pub fn new(positions: Vec<Vec3>, normals: Vec<Vec3>, faces: Vec<[u32; 3]>) -> Shape {
        let normal_xyz = std::array::from_fn(|i| normals.iter().map(|n| n[i]).collect());
        Shape {
            positions,
            normals,
            faces,
            normal_xyz,
        }
    }

    pub fn surf(&self) -> SurfaceRef<'_> {
        SurfaceRef {
            positions: &self.positions,
            normals: self.normal_xyz.each_ref().map(Vec::as_slice),
            faces: &self.faces,
        }
    }
}

/// UV sphere of radius 1 at the origin, poles on the y axis, outward normals, counter-clockwise
/// seen from outside. `2 * slices * (stacks - 1)` triangles.
pub fn uv_sphere(stacks: u32, slices: u32) -> Shape {
    let mut positions = vec![Vec3::Y];
    for i in 1..stacks {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..slices {
            let ph = std::f32::consts::TAU * j as f32 / slices as f32;
            positions.push(Vec3::new(
                th.sin() * ph.cos(),
                th.cos(),
                th.sin() * ph.sin(),
            ));
        }
    }
    positions.push(-Vec3::Y);
    let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
    let last = positions.len() as u32 - 1;
    let mut faces = Vec::new();
    for j in 0..slices {
        faces.push([0, ring(1, j), ring(1, j + 1)]);
        faces.push([last, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            faces.push([a, c, d]);
            faces.push([a, d, b]);
        }
    }
    // Make every face counter-clockwise seen from outside.
    for f in &mut faces {
        let [a, b, c] = f.map(|v| positions[v as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            f.swap(1, 2);
        }
    }
    let normals = positions.iter().map(|p| p.normalize()).collect();
    Shape::new(positions, normals, faces)
}

/// Square plane z = 0, [-1, 1]^2, two triangles, normal +z.
pub fn square() -> Shape {
    Shape::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        vec![Vec3::Z; 4],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

pub const FOV_Y_DEG: f32 = 30.0;

/// Perspective camera at (0, 0, 5) looking at the origin, +y up, 30 degree vertical field of
/// view.
pub fn camera(width: u32, height: u32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 5.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Perspective {
            fov_y_deg: FOV_Y_DEG,
        },
        width,
        height,
    }
}

/// Radius in pixels of the unit sphere's outline seen by [`camera`] (tangent cone of half
/// angle asin(1/5)).
pub fn disc_radius_px(height: u32) -> f32 {
    let scale = 0.5 * height as f32 / (0.5 * FOV_Y_DEG.to_radians()).tan();
    scale * (0.2f32).asin().tan()
}

/// The segments of a polyline, all of one kind, alpha 1.
pub fn polyline(points: &[Vec3], kind: LineType) -> Vec<Segment> {
    points
        .windows(2)
        .enumerate()
        .map(|(i, w)| Segment {
            kind,
            face: i as u32,
            p: [w[0], w[1]],
            edge: [NO_EDGE; 2],
            alpha: [1.0; 2],
        })
        .collect()
}

/// `n + 1` points of the curve `f(t)` for t from `t0` to `t1`.
pub fn sample(n: usize, t0: f32, t1: f32, f: impl Fn(f32) -> Vec3) -> Vec<Vec3> {
    (0..=n)
        .map(|k| f(t0 + (t1 - t0) * k as f32 / n as f32))
        .collect()
}

/// The mesh's own occluding contour as an extractor makes it: in every face where
/// g = n · (eye - p) changes sign between vertices, the segment between the zero crossings
/// on its edges (linear interpolation). These segments lie on the mesh's faces.
pub fn mesh_contour(shape: &Shape, eye: Vec3) -> Vec<Segment> {
    let g: Vec<f32> = shape
        .positions
        .iter()
        .zip(&shape.normals)
        .map(|(&p, &n)| n.dot((eye - p).normalize()))
        .collect();
    let mut out = Vec::new();
    for (fi, f) in shape.faces.iter().enumerate() {
        let mut pts = Vec::new();
        for k in 0..3 {
            let (a, b) = (f[k] as usize, f[(k + 1) % 3] as usize);
            if (g[a] > 0.0) != (g[b] > 0.0) {
                let t = g[a] / (g[a] - g[b]);
                pts.push(shape.positions[a].lerp(shape.positions[b], t));
            }
        }
        if pts.len() == 2 {
            out.push(Segment {
                kind: LineType::Contour,
                face: fi as u32,
                p: [pts[0], pts[1]],
                edge: [NO_EDGE; 2],
                alpha: [1.0; 2],
            });
        }
    }
    out
}

/// Reads a PNG file into (width, height, RGB8 pixels).
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(bytes);
    let mut reader = dec.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    buf.truncate(info.buffer_size());
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf,
        png::ColorType::Rgba => buf
            .chunks_exact(4)
            .flat_map(|c| [c[0], c[1], c[2]])
            .collect(),
        other => panic!("unexpected colour type {other:?}"),
    };
    (info.width, info.height, rgb)
}

/// Pixel (i, j) of an RGB8 image of width `w`.
pub fn px(rgb: &[u8], w: u32, i: u32, j: u32) -> [u8; 3] {
    let k = 3 * (j as usize * w as usize + i as usize);
    [rgb[k], rgb[k + 1], rgb[k + 2]]
}
