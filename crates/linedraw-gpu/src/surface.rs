//! [`GpuSurface`]: a prepared [`Surface`] uploaded once, split into [`FaceRange`]s whose every
//! buffer fits the device's storage-binding limit (see the crate documentation, "Sizes").

use crate::pipelines::{input_buffer, uniform_buffer};
use crate::segments::{SEG_BYTES, segment_buffer};
use crate::uniforms::{ExtractUniform, FieldsUniform};
use crate::{GpuContext, GpuError, features};
use glam::Vec3;
use linedraw_core::Surface;

/// How [`GpuSurface::upload_with`] lays the mesh out. The defaults take the device's limits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UploadOptions {
    /// Largest storage binding in bytes (default and upper bound: the device's
    /// `max_storage_buffer_binding_size` and `max_buffer_size`). A smaller value splits small
    /// meshes into face ranges, for tests of the split.
    pub max_binding_bytes: Option<u64>,
    /// Segments each face range's segment buffer starts with (default: an eighth of its faces
    /// plus its boundary sides plus 1024, at most its worst case); the buffer grows when a
    /// view needs more.
    pub initial_segments: Option<u32>,
}

/// One face range of a [`GpuSurface`]: its faces, its own copy of the vertices they use, and
/// its own fields, segment buffer, counter and indirect draw arguments. Every buffer is within
/// the storage-binding limit, including the segment buffer at its worst case.
#[derive(Debug)]
pub(crate) struct FaceRange {
    /// Global index of the first face.
    pub(crate) face_base: u32,
    /// Faces in the range.
    pub(crate) face_count: u32,
    /// Vertices in the range's vertex arrays.
    pub(crate) vertex_count: u32,
    /// Global index of each local vertex; `None` when the range's vertex arrays are the
    /// mesh's own (a single range).
    pub(crate) vertex_ids: Option<Vec<u32>>,
    /// Most segments the range can produce in one view (3 a face plus its boundary sides).
    pub(crate) worst: u32,
    /// Position xyz, curv1 (vec4 per vertex).
    pub(crate) pos_k1: wgpu::Buffer,
    /// Normal xyz, curv2.
    pub(crate) nrm_k2: wgpu::Buffer,
    /// pdir1 xyz, 0.
    pub(crate) pdir1: wgpu::Buffer,
    /// pdir2 xyz, 0.
    pub(crate) pdir2: wgpu::Buffer,
    /// C111, C112, C122, C222.
    pub(crate) dcurv: wgpu::Buffer,
    /// Local corner vertices and, in `w`, boundary side bits (0-2) and material side bits
    /// (6-8) (`vec4<u32>` per face).
    pub(crate) faces: wgpu::Buffer,
    /// Global edge ids of the three sides, 0 (`vec4<u32>` per face).
    pub(crate) face_edges: wgpu::Buffer,
    /// Dihedral angle of each side the face owns, radians, else -1; 0 (`vec4<f32>` per face;
    /// [`linedraw_core::prepare::edges::EdgeLines::side_angle`]).
    pub(crate) side_angle: wgpu::Buffer,
    /// Output: `[ndotv, kr, sctest_num, td_test]` per local vertex.
    pub(crate) fields: wgpu::Buffer,
    /// Output: segment records; its length is the capacity.
    pub(crate) segments: wgpu::Buffer,
    /// Segments `segments` holds.
    pub(crate) capacity: u32,
    /// Output: the append counter (one atomic u32, 16 bytes).
    pub(crate) counter: wgpu::Buffer,
    /// Output: the line pass's indirect draw arguments (`draw_indirect` layout).
    pub(crate) args: wgpu::Buffer,
    /// The fields pass's uniforms ([`FieldsUniform`]).
    pub(crate) fields_uniform: wgpu::Buffer,
    /// The extraction pass's uniforms ([`ExtractUniform`]).
    pub(crate) extract_uniform: wgpu::Buffer,
}

/// A prepared [`Surface`] on the GPU, uploaded once: split into face ranges whose every buffer
/// (per-vertex and per-face inputs, fields, segments) is within the device's storage-binding
/// limit. Most meshes are one range; see the crate documentation.
#[derive(Debug)]
pub struct GpuSurface {
    /// Vertex count of the mesh.
    pub vertex_count: u32,
    /// Face count of the mesh.
    pub face_count: u32,
    /// The surface's own feature-size estimate (object units), used where the view's
    /// [`linedraw_core::FieldParams::feature_size`] does not replace it.
    pub feature_size: f32,
    /// The bounding-sphere radius, object units (level of detail).
    pub bsphere_radius: f32,
    /// The face ranges, in face order.
    pub(crate) ranges: Vec<FaceRange>,
    /// Storage-binding limit the layout was made for, bytes.
    pub(crate) binding_limit: u64,
    /// Distinguishes surfaces (and their buffer generations) for cached bind groups.
    pub(crate) id: u64,
    /// Bumped whenever a segment buffer is replaced.
    pub(crate) generation: u64,
    /// What the curvature-based lines need beyond the ranges' buffers.
    pub(crate) features: features::FeatureSource,
}

/// Worst-case segments of a face with `edge_sides` sides that may carry edge lines (its
/// boundary sides, its owned sides that may be creases, its material sides): one contour
/// piece, two suggestive pieces, one segment per such side.
fn worst_segments(edge_sides: u8) -> u64 {
    3 + edge_sides as u64
}

/// Per face: how many of its sides may carry edge lines (see [`worst_segments`]).
fn edge_side_counts(surf: &Surface) -> Vec<u8> {
    let el = surf.edge_lines();
    (0..surf.face_count())
        .map(|f| {
            let owned = el.side_angle[f].iter().filter(|&&a| a >= 0.0).count() as u8;
            surf.topology().boundary_sides[f].count_ones() as u8
                + owned
                + el.material_sides(f).count_ones() as u8
        })
        .collect()
}

/// The `w` word of a face record: boundary side bits (0-2) and material side bits (6-8).
fn face_bits(surf: &Surface, f: usize) -> u32 {
    surf.topology().boundary_sides[f] as u32 | (surf.edge_lines().material_sides(f) as u32) << 6
}

/// Splits faces `0..nf` into ranges `(first, end)` such that each range's worst-case segments
/// fit `max_segs`, and its faces and distinct vertices fit `max_elems` each.
fn face_ranges(
    faces: &[[u32; 3]],
    edge_sides: &[u8],
    nv: usize,
    max_segs: u64,
    max_elems: u64,
) -> Vec<(usize, usize)> {
    let mut stamp = vec![u32::MAX; nv];
    let mut out = Vec::new();
    let (mut start, mut segs, mut verts) = (0usize, 0u64, 0u64);
    for (f, t) in faces.iter().enumerate() {
        let w = worst_segments(edge_sides[f]);
        let fresh = t
            .iter()
            .enumerate()
            .filter(|&(j, &v)| stamp[v as usize] != out.len() as u32 && !t[..j].contains(&v))
            .count() as u64;
        let n = (f - start) as u64;
        if n > 0 && (segs + w > max_segs || n + 1 > max_elems || verts + fresh > max_elems) {
            out.push((start, f));
            (start, segs, verts) = (f, 0, 0);
        }
        let id = out.len() as u32;
        for &v in t {
            if stamp[v as usize] != id {
                stamp[v as usize] = id;
                verts += 1;
            }
        }
        segs += w;
    }
    if start < faces.len() || faces.is_empty() {
        out.push((start, faces.len()));
    }
    out
}

static NEXT_SURFACE_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl GpuSurface {
    /// Uploads everything the per-view passes need, laid out for the device's limits.
    pub fn upload(ctx: &GpuContext, surf: &Surface) -> Result<GpuSurface, GpuError> {
        Self::upload_with(ctx, surf, UploadOptions::default())
    }

    /// [`GpuSurface::upload`] with explicit layout options. Fails with
    /// [`GpuError::TooLarge`] only when the binding limit cannot hold even one face's data
    /// (below 288 bytes), and with [`GpuError::OutOfMemory`] when the device cannot allocate.
    pub fn upload_with(
        ctx: &GpuContext,
        surf: &Surface,
        opts: UploadOptions,
    ) -> Result<GpuSurface, GpuError> {
        ctx.check()?;
        let limits = ctx.device.limits();
        let device_limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let limit = opts
            .max_binding_bytes
            .unwrap_or(device_limit)
            .min(device_limit);
        let max_segs = limit / SEG_BYTES;
        let max_elems = limit / 16;
        if max_segs < 6 {
            return Err(GpuError::TooLarge {
                what: "one face's segments",
                bytes: 6 * SEG_BYTES,
                limit,
            });
        }
        let nv = surf.vertex_count();
        let nf = surf.face_count();
        let topo = &surf.topology();
        let bsides = &topo.boundary_sides;
        let esides = edge_side_counts(surf);
        let total_worst: u64 = esides.iter().map(|&b| worst_segments(b)).sum();
        let single = nv as u64 <= max_elems && nf as u64 <= max_elems && total_worst <= max_segs;
        let ranges = if single {
            vec![(0, nf)]
        } else {
            face_ranges(surf.faces(), &esides, nv, max_segs, max_elems)
        };
        let c = surf.view_inputs();
        let v4 = |a: Vec3, w: f32| [a.x, a.y, a.z, w];
        let dev = &ctx.device;
        let storage = wgpu::BufferUsages::STORAGE;
        let input = |label: &str, data: &[u8]| input_buffer(ctx, label, data);
        let output = |label: &str, size: u64, extra: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: storage | wgpu::BufferUsages::COPY_SRC | extra,
                mapped_at_creation: false,
            })
        };
        let uniform = |label: &str, size: u64| uniform_buffer(dev, label, size);
        let mut local = vec![u32::MAX; if single { 0 } else { nv }];
        let mut out = Vec::with_capacity(ranges.len());
        for &(f0, f1) in &ranges {
            // The range's vertices: the mesh's own for a single range, else those its faces
            // use, in first-use order.
            let (ids, tris): (Option<Vec<u32>>, Vec<[u32; 4]>) = if single {
                let tris = (f0..f1)
                    .map(|f| {
                        let t = surf.faces()[f];
                        [t[0], t[1], t[2], face_bits(surf, f)]
                    })
                    .collect();
                (None, tris)
            } else {
                let mut ids = Vec::new();
                let tris = (f0..f1)
                    .map(|f| {
                        let t = surf.faces()[f].map(|v| {
                            let l = &mut local[v as usize];
                            if *l == u32::MAX || ids.get(*l as usize) != Some(&v) {
                                *l = ids.len() as u32;
                                ids.push(v);
                            }
                            *l
                        });
                        [t[0], t[1], t[2], face_bits(surf, f)]
                    })
                    .collect();
                (Some(ids), tris)
            };
            let gather = |f: &dyn Fn(usize) -> [f32; 4]| -> Vec<[f32; 4]> {
                match &ids {
                    None => (0..nv).map(f).collect(),
                    Some(ids) => ids.iter().map(|&v| f(v as usize)).collect(),
                }
            };
            let pos_k1 = gather(&|i| v4(surf.positions()[i], c.curv1()[i]));
            let nrm_k2 = gather(&|i| v4(c.normal(i), c.curv2()[i]));
            let pdir1 = gather(&|i| v4(c.pdir1(i), 0.0));
            let pdir2 = gather(&|i| v4(c.pdir2(i), 0.0));
            let dcurv = gather(&|i| c.dcurv(i));
            let face_edges: Vec<[u32; 4]> = topo.face_edges[f0..f1]
                .iter()
                .map(|e| [e[0], e[1], e[2], 0])
                .collect();
            let side_angle: Vec<[f32; 4]> = surf.edge_lines().side_angle[f0..f1]
                .iter()
                .map(|a| [a[0], a[1], a[2], 0.0])
                .collect();
            let worst: u64 = esides[f0..f1].iter().map(|&b| worst_segments(b)).sum();
            let nfc = (f1 - f0) as u64;
            let bdy: u64 = bsides[f0..f1].iter().map(|b| b.count_ones() as u64).sum();
            let capacity = opts
                .initial_segments
                .map_or(nfc / 8 + bdy + 1024, u64::from)
                .clamp(1, worst.max(1)) as u32;
            let vcount = pos_k1.len() as u64;
            out.push(ctx.scoped(|| FaceRange {
                face_base: f0 as u32,
                face_count: nfc as u32,
                vertex_count: vcount as u32,
                worst: worst as u32,
                pos_k1: input("pos_k1", bytemuck::cast_slice(&pos_k1)),
                nrm_k2: input("nrm_k2", bytemuck::cast_slice(&nrm_k2)),
                pdir1: input("pdir1", bytemuck::cast_slice(&pdir1)),
                pdir2: input("pdir2", bytemuck::cast_slice(&pdir2)),
                dcurv: input("dcurv", bytemuck::cast_slice(&dcurv)),
                faces: input("faces", bytemuck::cast_slice(&tris)),
                face_edges: input("face_edges", bytemuck::cast_slice(&face_edges)),
                side_angle: input("side_angle", bytemuck::cast_slice(&side_angle)),
                fields: output("fields", vcount * 16, wgpu::BufferUsages::empty()),
                segments: segment_buffer(dev, capacity),
                capacity,
                counter: output("counter", 16, wgpu::BufferUsages::COPY_DST),
                args: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("line draw args"),
                    size: 16,
                    usage: storage | wgpu::BufferUsages::INDIRECT,
                    mapped_at_creation: false,
                }),
                fields_uniform: uniform(
                    "fields params",
                    std::mem::size_of::<FieldsUniform>() as u64,
                ),
                extract_uniform: uniform(
                    "extract params",
                    std::mem::size_of::<ExtractUniform>() as u64,
                ),
                vertex_ids: ids,
            })?);
        }
        ctx.queue.submit([]);
        Ok(GpuSurface {
            vertex_count: nv as u32,
            face_count: nf as u32,
            feature_size: surf.feature_size(),
            bsphere_radius: surf.bsphere().radius,
            ranges: out,
            binding_limit: limit,
            id: NEXT_SURFACE_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            generation: 0,
            features: features::FeatureSource::new(surf, single),
        })
    }

    /// Number of face ranges the mesh was split into (1 unless a buffer would exceed the
    /// storage-binding limit).
    pub fn range_count(&self) -> usize {
        self.ranges.len()
    }

    /// Segments the segment buffers hold now, over all ranges (they grow as views need).
    pub fn segment_capacity(&self) -> u64 {
        self.ranges.iter().map(|c| c.capacity as u64).sum()
    }

    /// The storage-binding limit the layout keeps every buffer within, bytes.
    pub fn binding_limit(&self) -> u64 {
        self.binding_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_ranges_keep_every_range_within_the_limits() {
        // A strip of 100 faces over 102 vertices, faces 10..20 with a boundary side each.
        let faces: Vec<[u32; 3]> = (0..100u32).map(|f| [f, f + 1, f + 2]).collect();
        let mut bsides = vec![0u8; 100];
        for b in &mut bsides[10..20] {
            *b = 1;
        }
        let r = face_ranges(&faces, &bsides, 102, 30, 12);
        assert_eq!(r.first().unwrap().0, 0);
        assert_eq!(r.last().unwrap().1, 100);
        for w in r.windows(2) {
            assert_eq!(w[0].1, w[1].0, "ranges are consecutive");
        }
        for &(a, b) in &r {
            let segs: u64 = bsides[a..b].iter().map(|&x| worst_segments(x)).sum();
            let mut verts: Vec<u32> = faces[a..b].iter().flatten().copied().collect();
            verts.sort_unstable();
            verts.dedup();
            assert!(segs <= 30 && b - a <= 12 && verts.len() <= 12, "{a}..{b}");
        }
        assert_eq!(face_ranges(&[], &[], 0, 30, 12), vec![(0, 0)]);
    }
}
