//! Timestamp queries around two passes ([`Timestamps`]), where the device has them, and the
//! extractor's pass times ([`PassTimings`]).

use crate::{GpuContext, GpuError};
use std::time::Duration;

/// GPU time of the two passes of the last [`crate::GpuExtractor::run`], from timestamp queries.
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
