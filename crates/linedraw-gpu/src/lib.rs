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
//! No binding may exceed the device's `max_storage_buffer_binding_size` (128 MiB on
//! lavapipe). [`GpuSurface::upload`] keeps the whole mesh in one range when its per-vertex
//! and per-face buffers (16 bytes an element, one attribute a buffer) and its worst-case
//! segment buffer (48 bytes a segment, 3 a face plus boundary sides) all fit; otherwise it
//! splits the faces into consecutive ranges that each fit, each range with its own copy of the
//! vertices its faces use (about half as many as faces for a mesh in scan order), its own
//! fields, segment buffer, append counter and indirect draw arguments. The extraction then
//! runs range by range (the range's first face index in its uniform, so segments carry global
//! face ids) and [`render::GpuRenderer`] draws each range's segments by its own indirect draw.
//! On lavapipe a range holds up to 932,067 faces.
//!
//! Segment buffers start small (an eighth of the faces, plus boundary sides, plus 1024) and
//! grow: after a view the append counters are read back, and a range whose counter passed its
//! capacity gets a larger buffer ([`GpuExtractor::ensure_capacity`]);
//! [`GpuExtractor::extract`] then runs the view again and the renderer redraws; on the
//! interactive path ([`render::GpuRenderer::draw`]) the counters are mapped without waiting
//! ([`GpuExtractor::after_submit`]) and a frame or two later holds everything. A segment is
//! never lost silently.
//!
//! # Errors
//!
//! Every wait polls the device in short steps and returns [`GpuError::DeviceLost`] as soon
//! as the device-lost callback has fired (or [`GpuContext::destroy`] was called); out of
//! memory and validation errors are caught in error scopes around buffer and pipeline
//! creation.

#![warn(missing_docs)]

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use linedraw_core::lines::{LineSet, LineType, Segment};
use linedraw_core::{ExtractParams, FieldParams, Surface, Viewpoint};
use std::sync::atomic::Ordering::Relaxed;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

mod features;
pub mod render;
mod timestamp_trust;

pub use features::{FEATURE_FIELDS_WGSL, FEATURES_WGSL};
pub use timestamp_trust::timestamps_trusted_on;
pub use wgpu;

/// WGSL source of the per-vertex fields pass (vertex_inputs.wgsl, then fields.wgsl).
pub const FIELDS_WGSL: &str = concat!(
    include_str!("shaders/vertex_inputs.wgsl"),
    include_str!("shaders/fields.wgsl")
);
/// WGSL of the segment output interface (`struct Seg`, the segment buffer and counter
/// bindings, `append_segment`), which every extraction shader starts with.
pub const SEGMENTS_WGSL: &str = include_str!("shaders/segments.wgsl");
/// WGSL source of the per-face extraction pass (segments.wgsl, then extract.wgsl).
pub const EXTRACT_WGSL: &str = concat!(
    include_str!("shaders/segments.wgsl"),
    include_str!("shaders/extract.wgsl")
);
/// WGSL source of the one-thread pass writing a range's indirect draw arguments.
pub const ARGS_WGSL: &str = include_str!("shaders/args.wgsl");

/// The line types the GPU path extracts: extract.wgsl's (rtsc's defaults: contours,
/// suggestive contours, boundaries; creases and material boundaries) and features.wgsl's (the
/// curvature-based lines of [`linedraw_core::features::FEATURE_TYPES`]). A shader for a further
/// type appends through `append_segment` (segments.wgsl) and adds its type here; asking
/// [`GpuExtractor`] for a type outside this set is [`GpuError::UnsupportedLines`], never a
/// silently missing line.
pub const GPU_LINE_TYPES: LineSet = LineSet::DEFAULT
    .with(LineType::Crease)
    .with(LineType::Material)
    .union(linedraw_core::features::FEATURE_TYPES);

/// Invocations per workgroup of both passes (the shaders' `@workgroup_size`).
pub const WORKGROUP_SIZE: u32 = 64;

/// Bytes of one segment record on the GPU.
const SEG_BYTES: u64 = std::mem::size_of::<GpuSegment>() as u64;

/// How long a wait for the device may take before it counts as hung (a last resort: waits
/// return at once when the device is lost).
const WAIT_TIMEOUT: Duration = Duration::from_secs(300);

/// Step of the polling loop of every wait: how soon a lost device is noticed.
const POLL_STEP: Duration = Duration::from_millis(50);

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
    /// A face range produced more segments than its buffer holds (the buffer has grown since;
    /// run the view again), or more than its worst case (a bug).
    #[error("{count} segments do not fit the segment buffer of {capacity}")]
    SegmentOverflow {
        /// Segments the view produced.
        count: u32,
        /// Segments the buffer holds.
        capacity: u32,
    },
    /// The extraction parameters ask for line types the GPU shaders do not extract yet.
    #[error("the GPU path does not extract {0} lines yet")]
    UnsupportedLines(String),
    /// wgpu reported another error (validation, mapping).
    #[error("wgpu error: {0}")]
    Wgpu(String),
    /// The request cannot be met on the GPU path for this mesh.
    #[error("not supported on the GPU: {0}")]
    Unsupported(String),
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

    /// Destroys the device: every later call on this context (and the extractors and
    /// renderers made from it) returns [`GpuError::DeviceLost`] instead of touching it.
    pub fn destroy(&self) {
        self.lost
            .lock()
            .unwrap()
            .get_or_insert_with(|| "destroyed by GpuContext::destroy".into());
        self.device.destroy();
    }

    /// Whether the device is lost (the device-lost callback fired, or [`Self::destroy`]).
    pub fn is_lost(&self) -> bool {
        self.lost.lock().unwrap().is_some()
    }

    /// An error reported since the last check: device loss first, then uncaptured errors.
    pub(crate) fn check(&self) -> Result<(), GpuError> {
        if let Some(m) = self.lost.lock().unwrap().clone() {
            return Err(GpuError::DeviceLost(m));
        }
        if let Some(m) = self.uncaptured.lock().unwrap().take() {
            return Err(classify(m));
        }
        Ok(())
    }

    /// Polls the device in steps of [`POLL_STEP`] until `done` says so, returning early with
    /// [`GpuError::DeviceLost`] once the device is lost; a device that neither finishes nor
    /// reports loss within [`WAIT_TIMEOUT`] counts as hung.
    fn poll_until(&self, mut done: impl FnMut() -> bool) -> Result<(), GpuError> {
        let start = std::time::Instant::now();
        loop {
            self.check()?;
            let r = self.device.poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(POLL_STEP),
            });
            self.check()?;
            match r {
                Ok(_) | Err(wgpu::PollError::Timeout) => {}
                Err(e) => return Err(classify(e.to_string())),
            }
            if done() {
                return Ok(());
            }
            if start.elapsed() > WAIT_TIMEOUT {
                return Err(GpuError::Timeout(WAIT_TIMEOUT));
            }
        }
    }

    /// Blocks until the queue's work is done (see [`Self::poll_until`]).
    pub fn wait(&self) -> Result<(), GpuError> {
        let mut idle = false;
        self.poll_until(|| {
            // A non-blocking poll that reports an empty queue.
            idle = idle
                || matches!(
                    self.device.poll(wgpu::PollType::Poll),
                    Ok(wgpu::PollStatus::QueueEmpty)
                );
            idle
        })
    }

    /// Runs `f` inside out-of-memory and validation error scopes.
    pub(crate) fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        self.check()?;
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
    pub(crate) fn read_buffer(&self, buf: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
        self.with_mapped(buf, bytes, <[u8]>::to_vec)
    }

    /// Maps `buf`'s first `bytes` bytes for reading, waits, and hands them to `f` (no copy:
    /// what the per-frame read-backs use).
    pub(crate) fn with_mapped<T>(
        &self,
        buf: &wgpu::Buffer,
        bytes: u64,
        f: impl FnOnce(&[u8]) -> T,
    ) -> Result<T, GpuError> {
        if bytes == 0 {
            return Ok(f(&[]));
        }
        self.check()?;
        let (tx, rx) = mpsc::channel();
        buf.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
            let _ = tx.send(r);
        });
        let mut result = None;
        let waited = self.poll_until(|| {
            if result.is_none() {
                result = rx.try_recv().ok();
            }
            result.is_some()
        });
        if let Err(e) = waited {
            buf.unmap();
            return Err(e);
        }
        if let Some(Err(e)) = result {
            return Err(classify(format!("map failed: {e}")));
        }
        let out = {
            let view = buf
                .get_mapped_range(0..bytes)
                .map_err(|e| GpuError::Wgpu(e.to_string()))?;
            f(&view)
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

/// [`GpuExtractor::read_feature_fields`]'s result: `[q1, shtest, C111, n·v]` and
/// `[t1 xyz, D_t1 q1]` per vertex.
pub type FeatureFieldsReadback = (Vec<[f32; 4]>, Vec<[f32; 4]>);

/// One segment as the extraction pass writes it (48 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSegment {
    /// [`LineType`] id (`as u32`) in the low byte; the CPU's emission index within face and type above.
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
        let kind = line_type(self.kind & 0xff);
        Segment {
            kind,
            face: self.face,
            p: [Vec3::from_array(self.p0), Vec3::from_array(self.p1)],
            edge: self.edge,
            alpha: self.alpha,
        }
    }
}

/// The line type of a type id (`LineType as u32`); unknown ids read as the last type.
fn line_type(id: u32) -> LineType {
    u8::try_from(id)
        .ok()
        .and_then(LineType::from_id)
        .unwrap_or(LineType::ALL[LineType::COUNT - 1])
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
pub(crate) struct Chunk {
    /// Global index of the first face.
    pub(crate) face_base: u32,
    /// Faces in the range.
    pub(crate) face_count: u32,
    /// Vertices in the range's vertex arrays.
    pub(crate) vertex_count: u32,
    /// Global index of each local vertex; `None` when the range's vertex arrays are the
    /// mesh's own (a single range).
    vertex_ids: Option<Vec<u32>>,
    /// Most segments the range can produce in one view (3 a face plus its boundary sides).
    worst: u32,
    /// Position xyz, curv1 (vec4 per vertex).
    pub(crate) pos_k1: wgpu::Buffer,
    /// Normal xyz, curv2.
    pub(crate) nrm_k2: wgpu::Buffer,
    /// pdir1 xyz, 0.
    pdir1: wgpu::Buffer,
    /// pdir2 xyz, 0.
    pdir2: wgpu::Buffer,
    /// C111, C112, C122, C222.
    dcurv: wgpu::Buffer,
    /// Local corner vertices and, in `w`, boundary side bits (0-2) and material side bits
    /// (6-8) (`vec4<u32>` per face).
    pub(crate) faces: wgpu::Buffer,
    /// Global edge ids of the three sides, 0 (`vec4<u32>` per face).
    face_edges: wgpu::Buffer,
    /// Dihedral angle of each side the face owns, radians, else -1; 0 (`vec4<f32>` per face;
    /// [`linedraw_core::edges::EdgeLines::side_angle`]).
    side_angle: wgpu::Buffer,
    /// Output: `[ndotv, kr, sctest_num, td_test]` per local vertex.
    fields: wgpu::Buffer,
    /// Output: segment records; its length is the capacity.
    pub(crate) segments: wgpu::Buffer,
    /// Segments `segments` holds.
    pub(crate) capacity: u32,
    /// Output: the append counter (one atomic u32, 16 bytes).
    counter: wgpu::Buffer,
    /// Output: the line pass's indirect draw arguments (`draw_indirect` layout).
    pub(crate) args: wgpu::Buffer,
    fields_uniform: wgpu::Buffer,
    extract_uniform: wgpu::Buffer,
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
    /// The surface's feature size (object units); thresholds are scaled by its square.
    pub feature_size: f32,
    pub(crate) chunks: Vec<Chunk>,
    /// Storage-binding limit the layout was made for, bytes.
    binding_limit: u64,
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
            surf.topology.boundary_sides[f].count_ones() as u8
                + owned
                + el.material_sides(f).count_ones() as u8
        })
        .collect()
}

/// The `w` word of a face record: boundary side bits (0-2) and material side bits (6-8).
fn face_bits(surf: &Surface, f: usize) -> u32 {
    surf.topology.boundary_sides[f] as u32 | (surf.edge_lines().material_sides(f) as u32) << 6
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
        let topo = &surf.topology;
        let bsides = &topo.boundary_sides;
        let esides = edge_side_counts(surf);
        let total_worst: u64 = esides.iter().map(|&b| worst_segments(b)).sum();
        let single = nv as u64 <= max_elems && nf as u64 <= max_elems && total_worst <= max_segs;
        let ranges = if single {
            vec![(0, nf)]
        } else {
            face_ranges(&surf.faces, &esides, nv, max_segs, max_elems)
        };
        let c = &surf.curvature;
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
        let uniform = |label: &str, size: u64| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let mut local = vec![u32::MAX; if single { 0 } else { nv }];
        let mut chunks = Vec::with_capacity(ranges.len());
        for &(f0, f1) in &ranges {
            // The range's vertices: the mesh's own for a single range, else those its faces
            // use, in first-use order.
            let (ids, tris): (Option<Vec<u32>>, Vec<[u32; 4]>) = if single {
                let tris = (f0..f1)
                    .map(|f| {
                        let t = surf.faces[f];
                        [t[0], t[1], t[2], face_bits(surf, f)]
                    })
                    .collect();
                (None, tris)
            } else {
                let mut ids = Vec::new();
                let tris = (f0..f1)
                    .map(|f| {
                        let t = surf.faces[f].map(|v| {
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
            let pos_k1 = gather(&|i| v4(surf.positions[i], c.curv1[i]));
            let nrm_k2 = gather(&|i| v4(surf.normals[i], c.curv2[i]));
            let pdir1 = gather(&|i| v4(c.pdir1[i], 0.0));
            let pdir2 = gather(&|i| v4(c.pdir2[i], 0.0));
            let dcurv = gather(&|i| surf.dcurv[i]);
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
            chunks.push(ctx.scoped(|| Chunk {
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
            feature_size: surf.feature_size,
            chunks,
            binding_limit: limit,
            id: NEXT_SURFACE_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            generation: 0,
            features: features::FeatureSource::new(surf, single),
        })
    }

    /// Number of face ranges the mesh was split into (1 unless a buffer would exceed the
    /// storage-binding limit).
    pub fn range_count(&self) -> usize {
        self.chunks.len()
    }

    /// Segments the segment buffers hold now, over all ranges (they grow as views need).
    pub fn segment_capacity(&self) -> u64 {
        self.chunks.iter().map(|c| c.capacity as u64).sum()
    }

    /// The storage-binding limit the layout keeps every buffer within, bytes.
    pub fn binding_limit(&self) -> u64 {
        self.binding_limit
    }
}

/// A segment buffer of `capacity` records.
/// A compute pipeline of WGSL `src`'s entry point `entry`, its layout derived from the shader.
pub(crate) fn compute_pipeline(
    dev: &wgpu::Device,
    label: &str,
    src: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A read-only storage buffer holding `data` (at least 16 bytes, so that an empty input still
/// binds).
pub(crate) fn input_buffer(ctx: &GpuContext, label: &str, data: &[u8]) -> wgpu::Buffer {
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (data.len() as u64).max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    if !data.is_empty() {
        ctx.queue.write_buffer(&buf, 0, data);
    }
    buf
}

fn segment_buffer(dev: &wgpu::Device, capacity: u32) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("segments"),
        size: capacity.max(1) as u64 * SEG_BYTES,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

/// GPU time of the two passes of the last [`GpuExtractor::run`], from timestamp queries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimings {
    /// The fields pass (every face range).
    pub fields: Duration,
    /// The extraction pass (every face range), with the indirect-argument writes.
    pub extract: Duration,
}

/// Timestamp queries, where the device has them: four (the beginning and end of two
/// passes), resolved and copied to a mappable buffer at the end of each submission that
/// writes them.
#[derive(Debug)]
pub(crate) struct Timestamps {
    pub(crate) set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: wgpu::Buffer,
    count: u32,
    period_ns: f32,
}

impl Timestamps {
    /// Four timestamp queries (two passes), where the device has the feature.
    pub(crate) fn new(ctx: &GpuContext) -> Option<Timestamps> {
        let count = 4;
        let dev = &ctx.device;
        let bytes = 8 * count as u64;
        dev.features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            .then(|| Timestamps {
                set: dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("pass timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count,
                }),
                resolve: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamp resolve"),
                    size: bytes,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                staging: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamp staging"),
                    size: bytes,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                count,
                period_ns: ctx.queue.get_timestamp_period(),
            })
    }

    /// Writes for a compute pass between queries `b` and `b + 1`.
    pub(crate) fn compute(&self, b: u32) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(b),
            end_of_pass_write_index: Some(b + 1),
        }
    }

    /// Writes for a render pass between queries `b` and `b + 1`.
    pub(crate) fn render(&self, b: u32) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(b),
            end_of_pass_write_index: Some(b + 1),
        }
    }

    /// Records the resolve and the copy to the mappable buffer.
    pub(crate) fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.set, 0..self.count, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.staging, 0, 8 * self.count as u64);
    }

    /// The durations between queries 0 and 1, and 2 and 3, waiting for the submission.
    pub(crate) fn read(&self, ctx: &GpuContext) -> Result<[Duration; 2], GpuError> {
        ctx.with_mapped(&self.staging, 8 * self.count as u64, |b| {
            let t = |i: usize| u64::from_le_bytes(b[8 * i..8 * i + 8].try_into().unwrap());
            let d = |a: usize| {
                let ns = t(a + 1).saturating_sub(t(a)) as f64 * self.period_ns as f64;
                Duration::from_nanos(ns as u64)
            };
            [d(0), d(2)]
        })
    }
}

/// Bind groups of one face range.
#[derive(Debug)]
struct ChunkBinds {
    fields: wgpu::BindGroup,
    extract: wgpu::BindGroup,
    args: wgpu::BindGroup,
}

/// The per-view GPU pipeline of one [`GpuSurface`]: the compute pipelines, their bind
/// groups and read-back buffers, created once (a face range's segment buffer and its bind
/// groups are replaced when a view needs more room than it has; read-back staging grows
/// likewise and is kept).
#[derive(Debug)]
pub struct GpuExtractor {
    ctx: GpuContext,
    surf: GpuSurface,
    fields_pipeline: wgpu::ComputePipeline,
    extract_pipeline: wgpu::ComputePipeline,
    args_pipeline: wgpu::ComputePipeline,
    binds: Vec<ChunkBinds>,
    count_staging: wgpu::Buffer,
    /// Per-range counts of the last read-back.
    counts: Vec<u32>,
    seg_staging: Option<wgpu::Buffer>,
    max_workgroups_x: u32,
    timestamps: Option<Timestamps>,
    /// Views re-run because a segment buffer was too small (for tests and reports).
    pub regrows: u32,
    /// The first range's (count, capacity) that the last read-back found overflowing.
    overflow: Option<(u32, u32)>,
    /// The curvature-based lines' pipelines and buffers, made when a view first selects one.
    features: Option<features::FeatureGpu>,
    /// Worst-case segments a face adds for the curvature-based types of the last encode.
    feature_extra: u64,
    /// Per range: the segment capacity the last encode ran with (a count above it lost
    /// segments, even if the buffer has grown since).
    encoded_caps: Vec<u32>,
    /// A segment buffer was replaced since the last encode: that frame's segments are gone.
    replaced: bool,
    /// The interactive path's counter read-back, which never waits.
    watch: CountWatch,
}

/// Non-blocking counter read-back for the interactive path: a frame copies the counters into
/// `staging` and maps it; a later frame reads it once the map is done.
#[derive(Debug)]
struct CountWatch {
    staging: wgpu::Buffer,
    /// Per range: the capacity of the frame whose counters `staging` holds.
    caps: Vec<u32>,
    /// [`GpuExtractor::feature_extra`] of that frame.
    extra: u64,
    /// [`WATCH_IDLE`], [`WATCH_ARMED`] (copy recorded), [`WATCH_PENDING`] (mapping),
    /// [`WATCH_READY`] (mapped) or [`WATCH_FAILED`].
    state: Arc<std::sync::atomic::AtomicU8>,
}

const WATCH_IDLE: u8 = 0;
const WATCH_ARMED: u8 = 1;
const WATCH_PENDING: u8 = 2;
const WATCH_READY: u8 = 3;
const WATCH_FAILED: u8 = 4;

/// Workgroup grid for `n` invocations: (x, y, invocations per row), x at most `max_x`.
fn grid(n: u32, max_x: u32) -> (u32, u32, u32) {
    let groups = n.div_ceil(WORKGROUP_SIZE);
    if groups <= max_x {
        (groups, 1, groups * WORKGROUP_SIZE)
    } else {
        (max_x, groups.div_ceil(max_x), max_x * WORKGROUP_SIZE)
    }
}

/// A bind group of `p`'s group 0 from buffers in binding order.
pub(crate) fn bind_buffers(
    dev: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    bufs: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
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
        layout,
        entries: &entries,
    })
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
        ctx.check()?;
        let dev = &ctx.device;
        let max_x = max_x.clamp(1, dev.limits().max_compute_workgroups_per_dimension);
        let max_y = dev.limits().max_compute_workgroups_per_dimension;
        for c in &surf.chunks {
            for (what, n) in [
                ("the fields dispatch", c.vertex_count),
                ("the extraction dispatch", c.face_count),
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
        }
        let n = surf.chunks.len();
        ctx.scoped(|| {
            let pipeline = |label: &str, src: &str| compute_pipeline(dev, label, src, "main");
            let mut ex = GpuExtractor {
                ctx: ctx.clone(),
                fields_pipeline: pipeline("fields", FIELDS_WGSL),
                extract_pipeline: pipeline("extract", EXTRACT_WGSL),
                args_pipeline: pipeline("indirect args", ARGS_WGSL),
                binds: Vec::with_capacity(n),
                count_staging: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("count staging"),
                    size: 4 * n.max(1) as u64,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                counts: vec![0; n],
                seg_staging: None,
                max_workgroups_x: max_x,
                timestamps: Timestamps::new(ctx),
                regrows: 0,
                overflow: None,
                features: None,
                feature_extra: 0,
                encoded_caps: vec![0; n],
                replaced: false,
                watch: CountWatch {
                    caps: vec![0; n],
                    extra: 0,
                    staging: dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("count watch"),
                        size: 4 * n.max(1) as u64,
                        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    }),
                    state: Arc::new(std::sync::atomic::AtomicU8::new(WATCH_IDLE)),
                },
                surf,
            };
            for i in 0..n {
                let b = ex.chunk_binds(i);
                ex.binds.push(b);
            }
            ex
        })
    }

    /// The bind groups of range `i`.
    fn chunk_binds(&self, i: usize) -> ChunkBinds {
        let dev = &self.ctx.device;
        let c = &self.surf.chunks[i];
        ChunkBinds {
            fields: bind_buffers(
                dev,
                "fields",
                &self.fields_pipeline.get_bind_group_layout(0),
                &[
                    &c.fields_uniform,
                    &c.pos_k1,
                    &c.nrm_k2,
                    &c.pdir1,
                    &c.pdir2,
                    &c.dcurv,
                    &c.fields,
                ],
            ),
            extract: bind_buffers(
                dev,
                "extract",
                &self.extract_pipeline.get_bind_group_layout(0),
                &[
                    &c.extract_uniform,
                    &c.faces,
                    &c.face_edges,
                    &c.pos_k1,
                    &c.fields,
                    &c.segments,
                    &c.counter,
                    &c.side_angle,
                ],
            ),
            args: bind_buffers(
                dev,
                "indirect args",
                &self.args_pipeline.get_bind_group_layout(0),
                &[&c.segments, &c.counter, &c.args],
            ),
        }
    }

    /// The uploaded surface.
    pub fn surface(&self) -> &GpuSurface {
        &self.surf
    }

    /// The device context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Records both passes for the view into `enc` (fields, then extraction into each face
    /// range's segment buffer, then each range's indirect draw arguments), after writing the
    /// ranges' uniforms. Nothing is submitted.
    pub fn encode(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        vp: Viewpoint,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<(), GpuError> {
        self.ctx.check()?;
        if let Some(k) = params.lines.iter().find(|&k| !GPU_LINE_TYPES.contains(k)) {
            return Err(GpuError::UnsupportedLines(k.long_name().to_string()));
        }
        // The curvature-based lines: their pipelines and buffers on first use, then the
        // view's uniforms.
        let with_features = linedraw_core::features::any_feature(params.lines);
        self.feature_extra = features::extra_per_face(params);
        for (cap, c) in self.encoded_caps.iter_mut().zip(&self.surf.chunks) {
            *cap = c.capacity;
        }
        self.replaced = false;
        if with_features {
            if self.features.is_none() {
                self.features = Some(features::FeatureGpu::new(&self.ctx, &self.surf)?);
            }
            if let Some(g) = self.features.as_mut() {
                g.prepare(&self.ctx, &self.surf, vp, params, self.max_workgroups_x)?;
            }
        }
        let feat = self.features.as_ref().filter(|_| with_features);
        let s = &self.surf;
        let fs2 = s.feature_size * s.feature_size;
        let (eye, dir, persp) = match vp {
            Viewpoint::Eye(c) => (c, Vec3::ZERO, 1.0f32),
            Viewpoint::Direction(d) => (Vec3::ZERO, d, 0.0f32),
        };
        let fade = if params.fade > 0.0 {
            params.fade / fs2
        } else {
            0.0
        };
        let q = &self.ctx.queue;
        for c in &s.chunks {
            let (_, _, fwidth) = grid(c.vertex_count, self.max_workgroups_x);
            let (_, _, ewidth) = grid(c.face_count, self.max_workgroups_x);
            let fu = FieldsUniform {
                eye: [eye.x, eye.y, eye.z, persp],
                dir: [dir.x, dir.y, dir.z, 0.0],
                thresh: [fields.sug_thresh / fs2, fields.td / fs2, 0.0, 0.0],
                counts: [c.vertex_count, fwidth, 0, 0],
            };
            let eu = ExtractUniform {
                flags: [
                    params.lines.contains(LineType::Contour) as u32,
                    params.lines.contains(LineType::Suggestive) as u32,
                    params.lines.contains(LineType::Boundary) as u32
                        | (params.lines.contains(LineType::Crease) as u32) << 1
                        | (params.lines.contains(LineType::Material) as u32) << 2,
                    c.face_count,
                ],
                misc: [
                    ewidth,
                    c.face_base,
                    (params.theta_c_deg > 0.0) as u32,
                    (fields.td > 0.0) as u32,
                ],
                vals: [
                    fade,
                    params.theta_c_deg.to_radians().cos(),
                    params.crease_threshold(),
                    0.0,
                ],
            };
            q.write_buffer(&c.fields_uniform, 0, bytemuck::bytes_of(&fu));
            q.write_buffer(&c.extract_uniform, 0, bytemuck::bytes_of(&eu));
            enc.clear_buffer(&c.counter, 0, None);
        }
        let ts = self.timestamps.as_ref();
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("fields"),
                timestamp_writes: ts.map(|t| t.compute(0)),
            });
            pass.set_pipeline(&self.fields_pipeline);
            for (c, b) in s.chunks.iter().zip(&self.binds) {
                let (fx, fy, _) = grid(c.vertex_count, self.max_workgroups_x);
                if fx > 0 {
                    pass.set_bind_group(0, &b.fields, &[]);
                    pass.dispatch_workgroups(fx, fy, 1);
                }
            }
            if let Some(g) = feat {
                g.dispatch_fields(&mut pass, s, self.max_workgroups_x);
            }
        }
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("extract"),
                timestamp_writes: ts.map(|t| t.compute(2)),
            });
            pass.set_pipeline(&self.extract_pipeline);
            for (c, b) in s.chunks.iter().zip(&self.binds) {
                let (ex, ey, _) = grid(c.face_count, self.max_workgroups_x);
                if ex > 0 {
                    pass.set_bind_group(0, &b.extract, &[]);
                    pass.dispatch_workgroups(ex, ey, 1);
                }
            }
            if let Some(g) = feat {
                g.dispatch_extract(&mut pass, s, self.max_workgroups_x);
            }
            pass.set_pipeline(&self.args_pipeline);
            for b in &self.binds {
                pass.set_bind_group(0, &b.args, &[]);
                pass.dispatch_workgroups(1, 1, 1);
            }
        }
        if let Some(t) = ts {
            t.resolve(enc);
        }
        if self.watch.state.load(Relaxed) == WATCH_IDLE {
            for (i, c) in s.chunks.iter().enumerate() {
                enc.copy_buffer_to_buffer(&c.counter, 0, &self.watch.staging, 4 * i as u64, 4);
            }
            self.watch.caps.copy_from_slice(&self.encoded_caps);
            self.watch.extra = self.feature_extra;
            self.watch.state.store(WATCH_ARMED, Relaxed);
        }
        Ok(())
    }

    /// The interactive path's capacity check, which never waits: call it after submitting a
    /// command buffer made by [`Self::encode`] ([`Self::run`] and
    /// [`crate::render::GpuRenderer::draw`] do). It starts mapping the counters that
    /// submission copies out, and once an earlier mapping is done grows the segment buffers
    /// that view overflowed, so that the following frames hold every segment. Returns whether
    /// a buffer grew.
    pub fn after_submit(&mut self) -> Result<bool, GpuError> {
        let st = self.watch.state.clone();
        match st.load(Relaxed) {
            WATCH_ARMED => {
                st.store(WATCH_PENDING, Relaxed);
                let n = self.surf.chunks.len() as u64;
                self.watch
                    .staging
                    .map_async(wgpu::MapMode::Read, 0..4 * n, move |r| {
                        st.store(if r.is_ok() { WATCH_READY } else { WATCH_FAILED }, Relaxed);
                    });
                // Lets wgpu run the callback of a map that finished meanwhile.
                let _ = self.ctx.device.poll(wgpu::PollType::Poll);
                Ok(false)
            }
            WATCH_PENDING => {
                let _ = self.ctx.device.poll(wgpu::PollType::Poll);
                Ok(false)
            }
            WATCH_READY => {
                {
                    let view = self
                        .watch
                        .staging
                        .get_mapped_range(..)
                        .map_err(|e| GpuError::Wgpu(e.to_string()))?;
                    for (dst, src) in self.counts.iter_mut().zip(view.chunks_exact(4)) {
                        *dst = u32::from_le_bytes([src[0], src[1], src[2], src[3]]);
                    }
                }
                self.watch.staging.unmap();
                st.store(WATCH_IDLE, Relaxed);
                // Judged against the frame those counters came from, not the latest one.
                let caps = std::mem::take(&mut self.watch.caps);
                let r = self.grow_to_counts(&caps, self.watch.extra);
                self.watch.caps = caps;
                r
            }
            WATCH_FAILED => {
                st.store(WATCH_IDLE, Relaxed);
                self.ctx.check()?;
                Ok(false)
            }
            _ => Ok(false),
        }
    }

    /// Records and submits both passes for the view (see [`Self::encode`]), without waiting
    /// or reading anything back.
    pub fn run(
        &mut self,
        vp: Viewpoint,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<(), GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("linedraw view"),
            });
        self.encode(&mut enc, vp, fields, params)?;
        self.ctx.queue.submit([enc.finish()]);
        self.ctx.check()?;
        self.after_submit().map(drop)
    }

    /// Reads every range's append counter (waits for the last submission) and grows the
    /// segment buffers that were too small, to the count with some room (never beyond the
    /// range's worst case, which the binding limit holds). Returns whether any grew: then the
    /// last view lost segments and must be run again; the next run holds them all.
    pub fn ensure_capacity(&mut self) -> Result<bool, GpuError> {
        let n = self.surf.chunks.len();
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("count read-back"),
            });
        for (i, c) in self.surf.chunks.iter().enumerate() {
            enc.copy_buffer_to_buffer(&c.counter, 0, &self.count_staging, 4 * i as u64, 4);
        }
        self.ctx.queue.submit([enc.finish()]);
        let counts = &mut self.counts;
        self.ctx
            .with_mapped(&self.count_staging, 4 * n as u64, |b| {
                for (dst, src) in counts.iter_mut().zip(b.chunks_exact(4)) {
                    *dst = u32::from_le_bytes([src[0], src[1], src[2], src[3]]);
                }
            })?;
        let caps = std::mem::take(&mut self.encoded_caps);
        let r = self.grow_to_counts(&caps, self.feature_extra);
        self.encoded_caps = caps;
        // A buffer replaced after the view ran (by the interactive path's read-back of an
        // older frame) no longer holds its segments either.
        Ok(r? || self.replaced)
    }

    /// Judges the counts in `self.counts` of a frame that ran with the per-range capacities
    /// `caps` and [`Self::feature_extra`] `extra`: returns true if that frame lost segments
    /// (a count above its capacity), growing every segment buffer still too small for it.
    fn grow_to_counts(&mut self, caps: &[u32], extra: u64) -> Result<bool, GpuError> {
        let n = self.surf.chunks.len();
        let mut grew = false;
        self.overflow = None;
        for i in 0..n {
            let (count, c) = (self.counts[i], &self.surf.chunks[i]);
            let ran_with = caps.get(i).copied().unwrap_or(c.capacity);
            if count <= ran_with {
                continue;
            }
            self.overflow.get_or_insert((count, ran_with));
            if count <= c.capacity {
                // Grown since that frame (from an earlier read-back): it still lost segments.
                grew = true;
                continue;
            }
            // The worst case, with the curvature-based types' segments, within the binding
            // limit.
            let worst = (c.worst as u64 + c.face_count as u64 * extra)
                .min(self.surf.binding_limit / SEG_BYTES) as u32;
            if count > worst {
                return Err(GpuError::SegmentOverflow {
                    count,
                    capacity: worst,
                });
            }
            let cap = (count as u64 + count as u64 / 4 + 256).min(worst as u64) as u32;
            let dev = &self.ctx.device;
            let buf = self.ctx.scoped(|| segment_buffer(dev, cap))?;
            let c = &mut self.surf.chunks[i];
            (c.segments, c.capacity) = (buf, cap);
            self.replaced = true;
            self.binds[i] = self.ctx.scoped(|| self.chunk_binds(i))?;
            grew = true;
        }
        if grew {
            self.surf.generation += 1;
            self.regrows += 1;
        }
        Ok(grew)
    }

    /// Number of segments the last [`Self::run`] appended over all ranges (waits for it,
    /// growing buffers that were too small as [`Self::ensure_capacity`] does). Counts above a
    /// range's capacity are included: they are segments that view lost.
    pub fn segment_count(&mut self) -> Result<u64, GpuError> {
        self.ensure_capacity()?;
        Ok(self.counts.iter().map(|&c| c as u64).sum())
    }

    /// Segments over all ranges at the last counter read-back ([`Self::ensure_capacity`],
    /// [`Self::segment_count`]), including any a range lost.
    pub fn last_segment_count(&self) -> u64 {
        self.counts.iter().map(|&c| c as u64).sum()
    }

    /// GPU time of each pass of the last [`Self::run`], where the device has timestamp
    /// queries (waits for the run).
    pub fn pass_timings(&self) -> Result<Option<PassTimings>, GpuError> {
        let Some(t) = &self.timestamps else {
            return Ok(None);
        };
        let d = t.read(&self.ctx)?;
        Ok(Some(PassTimings {
            fields: d[0],
            extract: d[1],
        }))
    }

    /// Runs both passes for the view and returns its segments, sorted by face, then line type,
    /// then the CPU path's emission order within those: the order [`sort_segments`] gives the
    /// CPU path's output. A view that overflows a segment buffer grows it and runs again.
    pub fn extract(
        &mut self,
        vp: Viewpoint,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<Vec<Segment>, GpuError> {
        self.run(vp, fields, params)?;
        if self.ensure_capacity()? {
            // The buffers now hold this very view's counts.
            self.run(vp, fields, params)?;
        }
        let mut raw = self.read_segments()?;
        raw.sort_unstable_by_key(GpuSegment::key);
        Ok(raw.iter().map(GpuSegment::to_segment).collect())
    }

    /// The raw segment records of the last [`Self::run`] (range by range, each in the GPU's
    /// arbitrary append order; waits for the run). Fails with [`GpuError::SegmentOverflow`]
    /// if a range lost segments (its buffer has grown since: run the view again).
    pub fn read_segments(&mut self) -> Result<Vec<GpuSegment>, GpuError> {
        if self.ensure_capacity()? {
            let (count, capacity) = self.overflow.unwrap_or_default();
            return Err(GpuError::SegmentOverflow { count, capacity });
        }
        let mut out = Vec::new();
        for i in 0..self.surf.chunks.len() {
            let count = self.counts[i];
            let bytes = count as u64 * SEG_BYTES;
            if bytes == 0 {
                continue;
            }
            if self.seg_staging.as_ref().is_none_or(|b| b.size() < bytes) {
                let size = bytes
                    .next_power_of_two()
                    .min(self.surf.binding_limit)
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
            enc.copy_buffer_to_buffer(&self.surf.chunks[i].segments, 0, staging, 0, bytes);
            self.ctx.queue.submit([enc.finish()]);
            let b = self.ctx.read_buffer(staging, bytes)?;
            out.extend(bytemuck::pod_collect_to_vec::<u8, GpuSegment>(&b));
        }
        Ok(out)
    }

    /// The curvature-based lines' per-vertex fields of the last [`Self::run`] that selected
    /// one of them, for a mesh in one face range: `[q1, shtest, C111, n·v]` and
    /// `[t1 xyz, D_t1 q1]` per vertex, as in [`linedraw_core::features::FeatureFields`]
    /// (waits; allocates staging buffers: for tests and debugging). `None` before such a run.
    pub fn read_feature_fields(&self) -> Result<Option<FeatureFieldsReadback>, GpuError> {
        match &self.features {
            None => Ok(None),
            Some(g) => g.read(&self.ctx, &self.surf).map(Some),
        }
    }

    /// The per-vertex fields of the last [`Self::run`], `[ndotv, kr, sctest_num, td_test]`
    /// per vertex as in [`linedraw_core::ViewFields::values`] (waits for the run; allocates
    /// staging buffers, so meant for tests and debugging). When the mesh is split into face
    /// ranges, a vertex no face uses has no fields and reads as NaN.
    pub fn read_fields(&self) -> Result<Vec<[f32; 4]>, GpuError> {
        let mut out = vec![[f32::NAN; 4]; self.surf.vertex_count as usize];
        let dev = &self.ctx.device;
        for c in &self.surf.chunks {
            let bytes = c.vertex_count as u64 * 16;
            if bytes == 0 {
                continue;
            }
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
            enc.copy_buffer_to_buffer(&c.fields, 0, &staging, 0, bytes);
            self.ctx.queue.submit([enc.finish()]);
            let b = self.ctx.read_buffer(&staging, bytes)?;
            let vals: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&b);
            match &c.vertex_ids {
                None => out.copy_from_slice(&vals),
                Some(ids) => {
                    for (&v, x) in ids.iter().zip(&vals) {
                        out[v as usize] = *x;
                    }
                }
            }
        }
        Ok(out)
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
    fn error_messages_are_sorted() {
        assert!(matches!(
            classify("Not enough memory left: Out of Memory".into()),
            GpuError::OutOfMemory(_)
        ));
        assert!(matches!(
            classify("Parent device is lost".into()),
            GpuError::DeviceLost(_)
        ));
        assert!(matches!(
            classify("Validation Error: bad binding".into()),
            GpuError::Wgpu(_)
        ));
    }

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

    #[test]
    fn gpu_line_types_are_the_default_creases_materials_and_every_curvature_type() {
        let want: LineSet = LineSet::DEFAULT
            .iter()
            .chain([LineType::Crease, LineType::Material])
            .chain(linedraw_core::features::FEATURE_TYPES.iter())
            .collect();
        assert_eq!(GPU_LINE_TYPES, want);
    }

    #[test]
    fn segment_record_is_48_bytes() {
        assert_eq!(SEG_BYTES, 48);
    }
}
