//! The segment records the extraction shaders append ([`GpuSegment`], `segments.wgsl`), the
//! line types they cover ([`GPU_LINE_TYPES`]) and the deterministic order the GPU path returns
//! ([`sort_segments`]).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use linedraw_core::lines::{LineSet, LineType, Segment};

/// The line types the GPU path extracts: extract.wgsl's (rtsc's defaults: contours,
/// suggestive contours, boundaries; creases and material boundaries) and features.wgsl's (the
/// curvature-based lines of [`linedraw_core::extract::features::FEATURE_TYPES`]). A shader for a further
/// type appends through `append_segment` (segments.wgsl) and adds its type here; asking
/// [`crate::GpuExtractor`] for a type outside this set is
/// [`crate::GpuError::UnsupportedLines`], never a silently missing line.
pub const GPU_LINE_TYPES: LineSet = LineSet::DEFAULT
    .with(LineType::Crease)
    .with(LineType::Material)
    .union(linedraw_core::extract::features::FEATURE_TYPES);

/// Bytes of one segment record on the GPU.
pub(crate) const SEG_BYTES: u64 = std::mem::size_of::<GpuSegment>() as u64;

/// One segment as the extraction pass writes it (48 bytes; `struct Seg` in segments.wgsl).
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
    pub(crate) fn key(&self) -> (u32, u32, u32) {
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

/// The deterministic order [`crate::GpuExtractor::extract`] returns (defined in the core, as
/// the batch renderer sorts its CPU segments the same way).
pub use linedraw_core::lines::sort_segments;

/// A segment buffer of `capacity` records (at least one).
pub(crate) fn segment_buffer(dev: &wgpu::Device, capacity: u32) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("segments"),
        size: capacity.max(1) as u64 * SEG_BYTES,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gpu_line_types_are_the_default_creases_materials_and_every_curvature_type() {
        let want: LineSet = LineSet::DEFAULT
            .iter()
            .chain([LineType::Crease, LineType::Material])
            .chain(linedraw_core::extract::features::FEATURE_TYPES.iter())
            .collect();
        assert_eq!(GPU_LINE_TYPES, want);
    }

    #[test]
    fn segment_record_is_48_bytes() {
        assert_eq!(SEG_BYTES, 48);
    }

    #[test]
    fn records_read_back_with_their_type_and_emission_order() {
        let s = GpuSegment {
            kind: LineType::Isophote as u32 | 3 << 8,
            face: 7,
            ..Default::default()
        };
        assert_eq!(s.key(), (7, LineType::Isophote as u32, 3));
        assert_eq!(s.to_segment().kind, LineType::Isophote);
    }
}
