//! [`GpuExtractor`]: the per-view compute passes of one [`GpuSurface`] (view fields, then
//! per-face extraction into each face range's segment buffer, then the indirect draw
//! arguments), the growth of segment buffers a view overflowed, and the read-backs.

use crate::features;
use crate::pipelines::{WORKGROUP_SIZE, bind_buffers, compute_pipeline, grid, staging_buffer};
use crate::segments::{GPU_LINE_TYPES, GpuSegment, SEG_BYTES, segment_buffer};
use crate::shaders::{ARGS_WGSL, EXTRACT_WGSL, FIELDS_WGSL};
use crate::timestamps::{PassTimings, Timestamps};
use crate::uniforms::view_uniforms;
use crate::{GpuContext, GpuError, GpuSurface};
use linedraw_core::lines::Segment;
use linedraw_core::{ExtractParams, ExtractThresholds, FieldParams, FieldThresholds, View};
use std::sync::Arc;
use std::sync::atomic::AtomicU8;
use std::sync::atomic::Ordering::Relaxed;

/// [`GpuExtractor::read_feature_fields`]'s result: `[q1, shtest, C111, n·v]` and
/// `[t1 xyz, D_t1 q1]` per vertex.
pub type FeatureFieldsReadback = (Vec<[f32; 4]>, Vec<[f32; 4]>);

/// Bind groups of one face range.
#[derive(Debug)]
struct RangeBinds {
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
    binds: Vec<RangeBinds>,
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
    state: Arc<AtomicU8>,
}

const WATCH_IDLE: u8 = 0;
const WATCH_ARMED: u8 = 1;
const WATCH_PENDING: u8 = 2;
const WATCH_READY: u8 = 3;
const WATCH_FAILED: u8 = 4;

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
        for c in &surf.ranges {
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
        let n = surf.ranges.len();
        ctx.scoped(|| {
            let pipeline = |label: &str, src: &str| compute_pipeline(dev, label, src, "main");
            let mut ex = GpuExtractor {
                ctx: ctx.clone(),
                fields_pipeline: pipeline("fields", FIELDS_WGSL),
                extract_pipeline: pipeline("extract", EXTRACT_WGSL),
                args_pipeline: pipeline("indirect args", ARGS_WGSL),
                binds: Vec::with_capacity(n),
                count_staging: staging_buffer(dev, "count staging", 4 * n.max(1) as u64),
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
                    staging: staging_buffer(dev, "count watch", 4 * n.max(1) as u64),
                    state: Arc::new(AtomicU8::new(WATCH_IDLE)),
                },
                surf,
            };
            for i in 0..n {
                let b = ex.range_binds(i);
                ex.binds.push(b);
            }
            ex
        })
    }

    /// The bind groups of range `i`.
    fn range_binds(&self, i: usize) -> RangeBinds {
        let dev = &self.ctx.device;
        let c = &self.surf.ranges[i];
        RangeBinds {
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
        view: &View,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<(), GpuError> {
        self.ctx.check()?;
        let (fs, r) = (self.surf.feature_size, self.surf.bsphere_radius);
        let ft = FieldThresholds::new(&fields, fs, view.distance, r);
        let et = ExtractThresholds::new(params, ft.feature_size);
        if let Some(k) = params.lines.iter().find(|&k| !GPU_LINE_TYPES.contains(k)) {
            return Err(GpuError::UnsupportedLines(k.long_name().to_string()));
        }
        // The curvature-based lines: their pipelines and buffers on first use, then the
        // view's uniforms.
        let with_features = linedraw_core::extract::features::any_feature(params.lines);
        self.feature_extra = features::extra_per_face(params);
        for (cap, c) in self.encoded_caps.iter_mut().zip(&self.surf.ranges) {
            *cap = c.capacity;
        }
        self.replaced = false;
        if with_features {
            if self.features.is_none() {
                self.features = Some(features::FeatureGpu::new(&self.ctx, &self.surf)?);
            }
            if let Some(g) = self.features.as_mut() {
                g.prepare(
                    &self.ctx,
                    &self.surf,
                    view,
                    params,
                    &et,
                    self.max_workgroups_x,
                )?;
            }
        }
        let feat = self.features.as_ref().filter(|_| with_features);
        let s = &self.surf;
        let q = &self.ctx.queue;
        for c in &s.ranges {
            let (fu, eu) = view_uniforms(view, &ft, &et, params, c, self.max_workgroups_x);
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
            for (c, b) in s.ranges.iter().zip(&self.binds) {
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
            for (c, b) in s.ranges.iter().zip(&self.binds) {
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
            for (i, c) in s.ranges.iter().enumerate() {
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
                let n = self.surf.ranges.len() as u64;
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
                    let view = self.watch.staging.get_mapped_range(..)?;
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
        view: &View,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<(), GpuError> {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("linedraw view"),
            });
        self.encode(&mut enc, view, fields, params)?;
        self.ctx.queue.submit([enc.finish()]);
        self.ctx.check()?;
        self.after_submit().map(drop)
    }

    /// Reads every range's append counter (waits for the last submission) and grows the
    /// segment buffers that were too small, to the count with some room (never beyond the
    /// range's worst case, which the binding limit holds). Returns whether any grew: then the
    /// last view lost segments and must be run again; the next run holds them all.
    pub fn ensure_capacity(&mut self) -> Result<bool, GpuError> {
        let n = self.surf.ranges.len();
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("count read-back"),
            });
        for (i, c) in self.surf.ranges.iter().enumerate() {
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
        let n = self.surf.ranges.len();
        let mut grew = false;
        self.overflow = None;
        for i in 0..n {
            let (count, c) = (self.counts[i], &self.surf.ranges[i]);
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
            let c = &mut self.surf.ranges[i];
            (c.segments, c.capacity) = (buf, cap);
            self.replaced = true;
            self.binds[i] = self.ctx.scoped(|| self.range_binds(i))?;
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
    /// then the CPU path's emission order within those: the order [`crate::sort_segments`] gives the
    /// CPU path's output. A view that overflows a segment buffer grows it and runs again.
    pub fn extract(
        &mut self,
        view: &View,
        fields: FieldParams,
        params: &ExtractParams,
    ) -> Result<Vec<Segment>, GpuError> {
        self.run(view, fields, params)?;
        if self.ensure_capacity()? {
            // The buffers now hold this very view's counts.
            self.run(view, fields, params)?;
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
        for i in 0..self.surf.ranges.len() {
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
            enc.copy_buffer_to_buffer(&self.surf.ranges[i].segments, 0, staging, 0, bytes);
            self.ctx.queue.submit([enc.finish()]);
            let b = self.ctx.read_buffer(staging, bytes)?;
            out.extend(bytemuck::pod_collect_to_vec::<u8, GpuSegment>(&b));
        }
        Ok(out)
    }

    /// The curvature-based lines' per-vertex fields of the last [`Self::run`] that selected
    /// one of them, for a mesh in one face range: `[q1, shtest, C111, n·v]` and
    /// `[t1 xyz, D_t1 q1]` per vertex, as in [`linedraw_core::extract::features::FeatureFields`]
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
        for c in &self.surf.ranges {
            let bytes = c.vertex_count as u64 * 16;
            if bytes == 0 {
                continue;
            }
            let staging = self
                .ctx
                .scoped(|| staging_buffer(dev, "fields staging", bytes))?;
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
