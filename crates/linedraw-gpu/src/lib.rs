//! linedraw-gpu: the per-view work of linedraw (per-vertex view fields, per-face zero
//! crossings) in wgpu compute shaders, after "Smooth Line Drawing on Graphics Hardware"
//! (Zhao et al. 2009), whose Direct3D 10 geometry shader becomes a compute pass appending
//! segments to a buffer.
//!
//! The CPU path in `linedraw_core` is the reference: `fields.wgsl` is
//! [`linedraw_core::view::vertex_view`] and `extract.wgsl` is the per-face rules of
//! `linedraw_core::extract`, both with the same f32 operations in the same order.
//!
//! ```no_run
//! use linedraw_core::{ExtractParams, FieldParams, Surface, Viewpoint, shapes};
//! use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
//!
//! let surf = Surface::prepare(shapes::icosphere(1.0, 4));
//! let ctx = GpuContext::new()?;
//! let gsurf = GpuSurface::upload(&ctx, &surf)?;
//! let mut ex = GpuExtractor::new(&ctx, gsurf)?;
//! let eye = Viewpoint::Eye(glam::Vec3::new(0.0, 0.0, 4.0));
//! let segs = ex.extract(eye, FieldParams::default(), &ExtractParams::default())?;
//! # Ok::<(), linedraw_gpu::GpuError>(())
//! ```
//!
//! # Sizes
//!
//! Every input lives in its own storage buffer of 16 bytes per vertex or per face, so a mesh
//! fits while `16 · max(vertices, faces)` is within the device's
//! `max_storage_buffer_binding_size` (128 MiB on lavapipe: 8,388,608 vertices and faces). A
//! larger mesh is refused by [`GpuSurface::upload`] with [`GpuError::TooLarge`]; nothing is
//! split. The segment buffer holds the worst case, 3 segments a face for contours and
//! suggestive contours (one contour piece, up to two suggestive pieces) plus one per boundary
//! side, clamped to the binding limit; when clamped (about 930,000 faces on lavapipe) and a
//! view produces more segments than fit, [`GpuExtractor::extract`] returns
//! [`GpuError::SegmentOverflow`] instead of a partial result.

#![warn(missing_docs)]

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use linedraw_core::lines::{LineType, Segment};
use linedraw_core::{ExtractParams, FieldParams, Surface, Viewpoint};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub mod render;

/// WGSL source of the per-vertex fields pass.
pub const FIELDS_WGSL: &str = include_str!("shaders/fields.wgsl");
/// WGSL source of the per-face extraction pass.
pub const EXTRACT_WGSL: &str = include_str!("shaders/extract.wgsl");

/// Invocations per workgroup of both passes (the shaders' `@workgroup_size`).
pub const WORKGROUP_SIZE: u32 = 64;

/// Bytes of one segment record on the GPU.
const SEG_BYTES: u64 = std::mem::size_of::<GpuSegment>() as u64;

/// How long a wait for the device may take before it counts as hung.
const WAIT_TIMEOUT: Duration = Duration::from_secs(120);

/// What can go wrong on the GPU path.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter (hardware or software) was found.
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("device request failed: {0}")]
    DeviceRequest(String),
    /// The device ran out of memory creating a buffer or running a pass.
    #[error("out of GPU memory: {0}")]
    OutOfMemory(String),
    /// The device was lost (driver reset, removal).
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    /// A wait for the device did not finish in time.
    #[error("GPU did not finish within {0:?}")]
    Timeout(Duration),
    /// A buffer the mesh needs exceeds a device limit.
    #[error("{what} needs {bytes} bytes, above the device's limit of {limit} bytes")]
    TooLarge {
        /// Which buffer.
        what: &'static str,
        /// Its size in bytes.
        bytes: u64,
        /// The limit it exceeds.
        limit: u64,
    },
    /// The view produced more segments than the (limit-clamped) segment buffer holds.
    #[error("{count} segments do not fit the segment buffer of {capacity}")]
    SegmentOverflow {
        /// Segments the view produced.
        count: u32,
        /// Segments the buffer holds.
        capacity: u32,
    },
    /// wgpu reported another error (validation, mapping).
    #[error("wgpu error: {0}")]
    Wgpu(String),
}

/// A wgpu device and queue, with the adapter's description.
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter says about itself.
    pub adapter_info: wgpu::AdapterInfo,
    lost: Arc<Mutex<Option<String>>>,
    uncaptured: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    /// Opens a device on the best adapter (of the backends `WGPU_BACKEND` names, if set): a
    /// high-performance one if there is one, else any adapter, software ones (lavapipe, WARP) included. The device gets the
    /// adapter's own limits, and `TIMESTAMP_QUERY` where the adapter has it.
    pub fn new() -> Result<GpuContext, GpuError> {
        // The primary backends (Vulkan, Metal, DX12) first, then GL, unless `WGPU_BACKEND`
        // names some: probing GL needs a display and complains on stderr without one, so it
        // is only tried when nothing else is there.
        let tries = match wgpu::Backends::from_env() {
            Some(b) => vec![b],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::SECONDARY],
        };
        let mut last = None;
        for backends in tries {
            match Self::open(backends) {
                Ok(ctx) => return Ok(ctx),
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or_else(|| GpuError::NoAdapter("no backend to try".into())))
    }

    /// [`GpuContext::new`] on the given backends.
    fn open(backends: wgpu::Backends) -> Result<GpuContext, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .or_else(|_| {
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::None,
                force_fallback_adapter: true,
                ..Default::default()
            }))
        })
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("linedraw-gpu"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::DeviceRequest(e.to_string()))?;
        Ok(Self::from_device(device, queue, adapter.get_info()))
    }

    /// Wraps a device and queue opened elsewhere (for example by a window's renderer, so that
    /// the line drawing is rendered on the device that presents it). Installs a device-lost
    /// callback and an uncaptured-error handler on `device` (replacing any installed before),
    /// whose errors the next GPU call reports as a [`GpuError`] instead of panicking.
    ///
    /// The buffers and passes of this crate size themselves from `device.limits()`; a device
    /// opened with low limits refuses large meshes with [`GpuError::TooLarge`].
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> GpuContext {
        let lost = Arc::new(Mutex::new(None));
        let l = lost.clone();
        device.set_device_lost_callback(move |reason, msg| {
            *l.lock().unwrap() = Some(format!("{reason:?}: {msg}"));
        });
        // Errors outside an error scope are kept (the default handler panics) and reported by
        // the next call that checks.
        let uncaptured = Arc::new(Mutex::new(None));
        let u = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut slot = u.lock().unwrap();
            if slot.is_none() {
                *slot = Some(e.to_string());
            }
        }));
        GpuContext {
            device,
            queue,
            adapter_info,
            lost,
            uncaptured,
        }
    }

    /// An error reported since the last check: device loss first, then uncaptured errors.
    fn check(&self) -> Result<(), GpuError> {
        if let Some(m) = self.lost.lock().unwrap().clone() {
            return Err(GpuError::DeviceLost(m));
        }
        if let Some(m) = self.uncaptured.lock().unwrap().take() {
            return Err(classify(m));
        }
        Ok(())
    }

    /// Blocks until the queue's work is done (bounded by a timeout).
    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(WAIT_TIMEOUT),
            })
            .map_err(|e| match e {
                wgpu::PollError::Timeout => GpuError::Timeout(WAIT_TIMEOUT),
                e => GpuError::Wgpu(e.to_string()),
            })?;
        self.check()
    }

    /// Runs `f` inside out-of-memory and validation error scopes.
    fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let r = f();
        let v = pollster::block_on(val.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(e) = o {
            return Err(GpuError::OutOfMemory(e.to_string()));
        }
        if let Some(e) = v {
            return Err(classify(e.to_string()));
        }
        self.check()?;
        Ok(r)
    }

    /// Maps `buf`'s first `bytes` bytes for reading, waits, and returns a copy.
    fn read_buffer(&self, buf: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
        if bytes == 0 {
            return Ok(Vec::new());
        }
        let (tx, rx) = mpsc::channel();
        buf.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        match rx.recv_timeout(WAIT_TIMEOUT) {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(GpuError::Wgpu(format!("map failed: {e}"))),
            Err(_) => return Err(GpuError::Timeout(WAIT_TIMEOUT)),
        }
        let out = {
            let view = buf
                .get_mapped_range(0..bytes)
                .map_err(|e| GpuError::Wgpu(e.to_string()))?;
            view.to_vec()
        };
        buf.unmap();
        Ok(out)
    }
}

/// Sorts an error message into a [`GpuError`].
fn classify(msg: String) -> GpuError {
    let low = msg.to_lowercase();
    if low.contains("out of memory") || low.contains("outofmemory") {
        GpuError::OutOfMemory(msg)
    } else if low.contains("device lost") || low.contains("lost") && low.contains("device") {
        GpuError::DeviceLost(msg)
    } else {
        GpuError::Wgpu(msg)
    }
}

/// One segment as the extraction pass writes it (48 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSegment {
    /// [`LineType`] as u8 in the low byte; the CPU's emission index within face and type above.
    pub kind: u32,
    /// Face index.
    pub face: u32,
    /// First end, object space.
    pub p0: [f32; 3],
    /// Second end, object space.
    pub p1: [f32; 3],
    /// Mesh edge of each end, or [`linedraw_core::NO_EDGE`].
    pub edge: [u32; 2],
    /// Opacity at each end.
    pub alpha: [f32; 2],
}

impl GpuSegment {
    /// The sort key: face, line type, the CPU's emission order within those.
    fn key(&self) -> (u32, u32, u32) {
        (self.face, self.kind & 0xff, self.kind >> 8)
    }

    /// As a [`Segment`].
    pub fn to_segment(&self) -> Segment {
        let kind = match self.kind & 0xff {
            0 => LineType::Contour,
            1 => LineType::Suggestive,
            _ => LineType::Boundary,
        };
        Segment {
            kind,
            face: self.face,
            p: [Vec3::from_array(self.p0), Vec3::from_array(self.p1)],
            edge: self.edge,
            alpha: self.alpha,
        }
    }
}

/// The deterministic order [`GpuExtractor::extract`] returns: by face, then line type
/// ([`LineType`]'s order: contour, suggestive, boundary), keeping the order of `segs` within
/// a face and type (a stable sort). Applied to the CPU path's output
/// ([`linedraw_core::extract::extract_view`], which emits boundaries, contours and suggestive
/// contours in face order per chunk) it gives exactly the GPU path's order.
pub fn sort_segments(segs: &mut [Segment]) {
    segs.sort_by_key(|s| (s.face, s.kind));
}

/// Fields-pass uniforms (matches `Params` in fields.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FieldsUniform {
    eye: [f32; 4],
    dir: [f32; 4],
    thresh: [f32; 4],
    counts: [u32; 4],
}

/// Extraction-pass uniforms (matches `Params` in extract.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ExtractUniform {
    flags: [u32; 4],
    misc: [u32; 4],
    vals: [f32; 4],
}

/// A prepared [`Surface`] on the GPU: its per-vertex and per-face inputs, uploaded once, and
/// the per-frame output buffers.
#[derive(Debug)]
pub struct GpuSurface {
    /// Vertex count.
    pub vertex_count: u32,
    /// Face count.
    pub face_count: u32,
    /// The surface's feature size (object units); thresholds are scaled by its square.
    pub feature_size: f32,
    /// Segments the segment buffer holds.
    pub segment_capacity: u32,
    /// Position xyz, curv1 (vec4 per vertex).
    pos_k1: wgpu::Buffer,
    /// Normal xyz, curv2.
    nrm_k2: wgpu::Buffer,
    /// pdir1 xyz, 0.
    pdir1: wgpu::Buffer,
    /// pdir2 xyz, 0.
    pdir2: wgpu::Buffer,
    /// C111, C112, C122, C222.
    dcurv: wgpu::Buffer,
    /// Corner vertices and boundary side bits (`vec4<u32>` per face).
    faces: wgpu::Buffer,
    /// Edge ids of the three sides, 0 (`vec4<u32>` per face).
    face_edges: wgpu::Buffer,
    /// Output: `[ndotv, kr, sctest_num, td_test]` per vertex.
    fields: wgpu::Buffer,
    /// Output: segment records.
    segments: wgpu::Buffer,
    /// Output: the append counter (one atomic u32).
    counter: wgpu::Buffer,
}

impl GpuSurface {
    /// Uploads everything the per-view passes need. Fails with [`GpuError::TooLarge`] when a
    /// buffer would exceed the device's storage-binding or buffer size limit.
    pub fn upload(ctx: &GpuContext, surf: &Surface) -> Result<GpuSurface, GpuError> {
        let limits = ctx.device.limits();
        let limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let nv = surf.vertex_count();
        let nf = surf.face_count();
        let check = |what: &'static str, bytes: u64| {
            if bytes > limit {
                Err(GpuError::TooLarge { what, bytes, limit })
            } else {
                Ok(())
            }
        };
        check("the per-vertex buffers", nv as u64 * 16)?;
        check("the per-face buffers", nf as u64 * 16)?;
        let c = &surf.curvature;
        let v4 = |a: Vec3, w: f32| [a.x, a.y, a.z, w];
        let pos_k1: Vec<[f32; 4]> = (0..nv).map(|i| v4(surf.positions[i], c.curv1[i])).collect();
        let nrm_k2: Vec<[f32; 4]> = (0..nv).map(|i| v4(surf.normals[i], c.curv2[i])).collect();
        let pdir1: Vec<[f32; 4]> = c.pdir1.iter().map(|&d| v4(d, 0.0)).collect();
        let pdir2: Vec<[f32; 4]> = c.pdir2.iter().map(|&d| v4(d, 0.0)).collect();
        let topo = &surf.topology;
        let faces: Vec<[u32; 4]> = (0..nf)
            .map(|f| {
                let t = surf.faces[f];
                [t[0], t[1], t[2], topo.boundary_sides[f] as u32]
            })
            .collect();
        let face_edges: Vec<[u32; 4]> = topo
            .face_edges
            .iter()
            .map(|e| [e[0], e[1], e[2], 0])
            .collect();
        // Worst case: 1 contour + 2 suggestive pieces a face, plus its boundary sides.
        let worst: u64 = nf as u64 * 3
            + topo
                .boundary_sides
                .iter()
                .map(|b| b.count_ones() as u64)
                .sum::<u64>();
        let capacity = worst.min(limit / SEG_BYTES).min(u32::MAX as u64) as u32;
        let storage = wgpu::BufferUsages::STORAGE;
        let dev = &ctx.device;
        let input = |label: &str, data: &[u8]| {
            let size = (data.len() as u64).max(16);
            let buf = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: storage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if !data.is_empty() {
                ctx.queue.write_buffer(&buf, 0, data);
            }
            buf
        };
        let output = |label: &str, size: u64, extra: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: storage | wgpu::BufferUsages::COPY_SRC | extra,
                mapped_at_creation: false,
            })
        };
        let gs = ctx.scoped(|| GpuSurface {
            vertex_count: nv as u32,
            face_count: nf as u32,
            feature_size: surf.feature_size,
            segment_capacity: capacity,
            pos_k1: input("pos_k1", bytemuck::cast_slice(&pos_k1)),
            nrm_k2: input("nrm_k2", bytemuck::cast_slice(&nrm_k2)),
            pdir1: input("pdir1", bytemuck::cast_slice(&pdir1)),
            pdir2: input("pdir2", bytemuck::cast_slice(&pdir2)),
            dcurv: input("dcurv", bytemuck::cast_slice(&surf.dcurv)),
            faces: input("faces", bytemuck::cast_slice(&faces)),
            face_edges: input("face_edges", bytemuck::cast_slice(&face_edges)),
            fields: output("fields", nv as u64 * 16, wgpu::BufferUsages::empty()),
            segments: output(
                "segments",
                capacity as u64 * SEG_BYTES,
                wgpu::BufferUsages::empty(),
            ),
            counter: output("counter", 4, wgpu::BufferUsages::COPY_DST),
        })?;
        ctx.queue.submit([]);
        Ok(gs)
    }
}

/// GPU time of the two passes of the last [`GpuExtractor::run`], from timestamp queries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimings {
    /// The fields pass.
    pub fields: Duration,
    /// The extraction pass.
    pub extract: Duration,
}

/// Timestamp queries, where the device has them.
#[derive(Debug)]
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: wgpu::Buffer,
    period_ns: f32,
}

/// The per-view GPU pipeline of one [`GpuSurface`]: both compute pipelines, their bind
/// groups, uniforms and read-back buffers, all created once (read-back staging grows when a
/// view needs more room than any before it, and is kept).
#[derive(Debug)]
pub struct GpuExtractor {
    ctx: GpuContext,
    surf: GpuSurface,
    fields_pipeline: wgpu::ComputePipeline,
    extract_pipeline: wgpu::ComputePipeline,
    fields_bind: wgpu::BindGroup,
    extract_bind: wgpu::BindGroup,
    fields_uniform: wgpu::Buffer,
    extract_uniform: wgpu::Buffer,
    count_staging: wgpu::Buffer,
    seg_staging: Option<wgpu::Buffer>,
    max_workgroups_x: u32,
    timestamps: Option<Timestamps>,
}

/// Workgroup grid for `n` invocations: (x, y, invocations per row), x at most `max_x`.
fn grid(n: u32, max_x: u32) -> (u32, u32, u32) {
    let groups = n.div_ceil(WORKGROUP_SIZE);
    if groups <= max_x {
        (groups, 1, groups * WORKGROUP_SIZE)
    } else {
        (max_x, groups.div_ceil(max_x), max_x * WORKGROUP_SIZE)
    }
}

impl GpuExtractor {
    /// Builds the pipelines for `surf` on `ctx`'s device.
    pub fn new(ctx: &GpuContext, surf: GpuSurface) -> Result<GpuExtractor, GpuError> {
        let max_x = ctx
            .device
            .limits()
            .max_compute_workgroups_per_dimension
            .min(65_535);
        Self::with_max_workgroups_x(ctx, surf, max_x)
    }

    /// As [`GpuExtractor::new`], with at most `max_x` workgroups along a dispatch's x (rows of
    /// workgroups along y take the rest). For tests of the 2D dispatch on small meshes.
    pub fn with_max_workgroups_x(
        ctx: &GpuContext,
        surf: GpuSurface,
        max_x: u32,
    ) -> Result<GpuExtractor, GpuError> {
        let dev = &ctx.device;
        let max_x = max_x.clamp(1, dev.limits().max_compute_workgroups_per_dimension);
        let max_y = dev.limits().max_compute_workgroups_per_dimension;
        for (what, n) in [
            ("the fields dispatch", surf.vertex_count),
            ("the extraction dispatch", surf.face_count),
        ] {
            let (_, y, _) = grid(n, max_x);
            if y > max_y {
                return Err(GpuError::TooLarge {
                    what,
                    bytes: n as u64,
                    limit: max_x as u64 * max_y as u64 * WORKGROUP_SIZE as u64,
                });
            }
        }
        ctx.scoped(|| {
            let pipeline = |label: &str, src: &str| {
                let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                });
                dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module: &module,
                    entry_point: Some("main"),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let fields_pipeline = pipeline("fields", FIELDS_WGSL);
            let extract_pipeline = pipeline("extract", EXTRACT_WGSL);
            let uniform = |label: &str, size: u64| {
                dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            let fields_uniform =
                uniform("fields params", std::mem::size_of::<FieldsUniform>() as u64);
            let extract_uniform = uniform(
                "extract params",
                std::mem::size_of::<ExtractUniform>() as u64,
            );
            let bind = |label: &str, p: &wgpu::ComputePipeline, bufs: &[&wgpu::Buffer]| {
                let entries: Vec<wgpu::BindGroupEntry> = bufs
                    .iter()
                    .enumerate()
                    .map(|(i, b)| wgpu::BindGroupEntry {
                        binding: i as u32,
                        resource: b.as_entire_binding(),
                    })
                    .collect();
                dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout: &p.get_bind_group_layout(0),
                    entries: &entries,
                })
            };
            let s = &surf;
            let fields_bind = bind(
                "fields",
                &fields_pipeline,
                &[
                    &fields_uniform,
                    &s.pos_k1,
                    &s.nrm_k2,
                    &s.pdir1,
                    &s.pdir2,
                    &s.dcurv,
                    &s.fields,
                ],
            );
            let extract_bind = bind(
                "extract",
                &extract_pipeline,
                &[
                    &extract_uniform,
                    &s.faces,
                    &s.face_edges,
                    &s.pos_k1,
                    &s.fields,
                    &s.segments,
                    &s.counter,
                ],
            );
            let count_staging = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("count staging"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let timestamps = dev
                .features()
                .contains(wgpu::Features::TIMESTAMP_QUERY)
                .then(|| Timestamps {
                    set: dev.create_query_set(&wgpu::QuerySetDescriptor {
                        label: Some("pass timestamps"),
                        ty: wgpu::QueryType::Timestamp,
                        count: 4,
                    }),
                    resolve: dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("timestamp resolve"),
                        size: 32,
                        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                        mapped_at_creation: false,
                    }),
                    staging: dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("timestamp staging"),
                        size: 32,
                        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    }),
                    period_ns: ctx.queue.get_timestamp_period(),
                });
            GpuExtractor {
                ctx: ctx.clone(),
                surf,
                fields_pipeline,
                extract_pipeline,
                fields_bind,
                extract_bind,
                fields_uniform,
                extract_uniform,
                count_staging,
                seg_staging: None,
                max_workgroups_x: max_x,
                timestamps,
            }
        })
    }

    /// The uploaded surface.
    pub fn surface(&self) -> &GpuSurface {
        &self.surf
    }

    /// The device context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The segment buffer (records of [`GpuSegment`]; the first [`Self::segment_count`] are
    /// valid after a [`Self::run`]), for drawing from it directly.
    pub fn segment_buffer(&self) -> &wgpu::Buffer {
        &self.surf.segments
    }

    /// The append counter (one u32), e.g. to build an indirect draw from it.
    pub fn counter_buffer(&self) -> &wgpu::Buffer {
        &self.surf.counter
    }

    /// Records and submits both passes for the view (fields, then extraction into the segment
    /// buffer), without waiting or reading anything back.
    pub fn run(
        &mut self,
        vp: Viewpoint,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<(), GpuError> {
        let s = &self.surf;
        let fs2 = s.feature_size * s.feature_size;
        let (eye, dir, persp) = match vp {
            Viewpoint::Eye(c) => (c, Vec3::ZERO, 1.0f32),
            Viewpoint::Direction(d) => (Vec3::ZERO, d, 0.0f32),
        };
        let (fx, fy, fwidth) = grid(s.vertex_count, self.max_workgroups_x);
        let (ex, ey, ewidth) = grid(s.face_count, self.max_workgroups_x);
        let fu = FieldsUniform {
            eye: [eye.x, eye.y, eye.z, persp],
            dir: [dir.x, dir.y, dir.z, 0.0],
            thresh: [fields.sug_thresh / fs2, fields.td / fs2, 0.0, 0.0],
            counts: [s.vertex_count, fwidth, 0, 0],
        };
        let fade = if params.fade > 0.0 {
            params.fade / fs2
        } else {
            0.0
        };
        let eu = ExtractUniform {
            flags: [
                params.contours as u32,
                params.suggestive as u32,
                params.boundaries as u32,
                s.face_count,
            ],
            misc: [
                ewidth,
                s.segment_capacity,
                (params.theta_c_deg > 0.0) as u32,
                (fields.td > 0.0) as u32,
            ],
            vals: [fade, params.theta_c_deg.to_radians().cos(), 0.0, 0.0],
        };
        let q = &self.ctx.queue;
        q.write_buffer(&self.fields_uniform, 0, bytemuck::bytes_of(&fu));
        q.write_buffer(&self.extract_uniform, 0, bytemuck::bytes_of(&eu));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("linedraw view"),
            });
        enc.clear_buffer(&s.counter, 0, None);
        let ts = self.timestamps.as_ref();
        let writes = |b: u32| {
            ts.map(|t| wgpu::ComputePassTimestampWrites {
                query_set: &t.set,
                beginning_of_pass_write_index: Some(b),
                end_of_pass_write_index: Some(b + 1),
            })
        };
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("fields"),
                timestamp_writes: writes(0),
            });
            pass.set_pipeline(&self.fields_pipeline);
            pass.set_bind_group(0, &self.fields_bind, &[]);
            if fx > 0 {
                pass.dispatch_workgroups(fx, fy, 1);
            }
        }
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("extract"),
                timestamp_writes: writes(2),
            });
            pass.set_pipeline(&self.extract_pipeline);
            pass.set_bind_group(0, &self.extract_bind, &[]);
            if ex > 0 {
                pass.dispatch_workgroups(ex, ey, 1);
            }
        }
        if let Some(t) = ts {
            enc.resolve_query_set(&t.set, 0..4, &t.resolve, 0);
            enc.copy_buffer_to_buffer(&t.resolve, 0, &t.staging, 0, 32);
        }
        q.submit([enc.finish()]);
        self.ctx.check()
    }

    /// Number of segments the last [`Self::run`] appended (waits for it). It may exceed
    /// [`GpuSurface::segment_capacity`] only when the capacity was clamped to a device limit.
    pub fn segment_count(&self) -> Result<u32, GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("count read-back"),
            });
        enc.copy_buffer_to_buffer(&self.surf.counter, 0, &self.count_staging, 0, 4);
        self.ctx.queue.submit([enc.finish()]);
        let b = self.ctx.read_buffer(&self.count_staging, 4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// GPU time of each pass of the last [`Self::run`], where the device has timestamp
    /// queries (waits for the run).
    pub fn pass_timings(&self) -> Result<Option<PassTimings>, GpuError> {
        let Some(t) = &self.timestamps else {
            return Ok(None);
        };
        let b = self.ctx.read_buffer(&t.staging, 32)?;
        let ts: &[u64] = bytemuck::cast_slice(&b);
        let d = |a: u64, b: u64| {
            Duration::from_nanos((b.saturating_sub(a) as f64 * t.period_ns as f64) as u64)
        };
        Ok(Some(PassTimings {
            fields: d(ts[0], ts[1]),
            extract: d(ts[2], ts[3]),
        }))
    }

    /// Runs both passes for the view and returns its segments, sorted by face, then line type,
    /// then the CPU path's emission order within those: the order [`sort_segments`] gives the
    /// CPU path's output.
    pub fn extract(
        &mut self,
        vp: Viewpoint,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<Vec<Segment>, GpuError> {
        self.run(vp, fields, params)?;
        let mut raw = self.read_segments()?;
        raw.sort_unstable_by_key(GpuSegment::key);
        Ok(raw.iter().map(GpuSegment::to_segment).collect())
    }

    /// The raw segment records of the last [`Self::run`], in the GPU's (arbitrary) append
    /// order (waits for the run).
    pub fn read_segments(&mut self) -> Result<Vec<GpuSegment>, GpuError> {
        let count = self.segment_count()?;
        let capacity = self.surf.segment_capacity;
        if count > capacity {
            return Err(GpuError::SegmentOverflow { count, capacity });
        }
        let bytes = count as u64 * SEG_BYTES;
        if bytes == 0 {
            return Ok(Vec::new());
        }
        if self.seg_staging.as_ref().is_none_or(|b| b.size() < bytes) {
            let size = bytes
                .next_power_of_two()
                .min(capacity as u64 * SEG_BYTES)
                .max(bytes);
            let dev = &self.ctx.device;
            self.seg_staging = Some(self.ctx.scoped(|| {
                dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("segment staging"),
                    size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?);
        }
        let staging = self.seg_staging.as_ref().unwrap();
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("segment read-back"),
            });
        enc.copy_buffer_to_buffer(&self.surf.segments, 0, staging, 0, bytes);
        self.ctx.queue.submit([enc.finish()]);
        let b = self.ctx.read_buffer(staging, bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&b))
    }

    /// The per-vertex fields of the last [`Self::run`], `[ndotv, kr, sctest_num, td_test]`
    /// per vertex as in [`linedraw_core::ViewFields::values`] (waits for the run; allocates a
    /// staging buffer, so meant for tests and debugging).
    pub fn read_fields(&self) -> Result<Vec<[f32; 4]>, GpuError> {
        let bytes = self.surf.vertex_count as u64 * 16;
        if bytes == 0 {
            return Ok(Vec::new());
        }
        let dev = &self.ctx.device;
        let staging = self.ctx.scoped(|| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fields staging"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("fields read-back"),
        });
        enc.copy_buffer_to_buffer(&self.surf.fields, 0, &staging, 0, bytes);
        self.ctx.queue.submit([enc.finish()]);
        let b = self.ctx.read_buffer(&staging, bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_every_invocation() {
        assert_eq!(grid(0, 65_535), (0, 1, 0));
        assert_eq!(grid(64, 65_535), (1, 1, 64));
        assert_eq!(grid(65, 65_535), (2, 1, 128));
        // 7 workgroups a row: 1000 invocations need 16 groups, 3 rows of 7 · 64.
        let (x, y, w) = grid(1000, 7);
        assert_eq!((x, y, w), (7, 3, 448));
        assert!(x * y * WORKGROUP_SIZE >= 1000);
        let n = 65_535 * 64 + 1;
        let (x, y, w) = grid(n, 65_535);
        assert_eq!((x, y, w), (65_535, 2, 65_535 * 64));
    }

    #[test]
    fn segment_record_is_48_bytes() {
        assert_eq!(SEG_BYTES, 48);
    }
}
