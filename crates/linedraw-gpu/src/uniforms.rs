//! The uniform blocks of the compute passes and how a view fills them with the object-space
//! thresholds of [`linedraw_core::params`] (the one place that divides them by the feature
//! size, for the CPU and the GPU alike).
//!
//! Each struct mirrors a WGSL `struct` field by field (16-byte vectors):
//! [`FieldsUniform`] is `Params` of view_inputs.wgsl (the view-fields and feature-fields
//! passes), [`ExtractUniform`] is `Params` of extract.wgsl, [`FeatureUniform`] is
//! `FeatureParams` of features.wgsl. The render passes' uniform is in [`crate::render`].

use crate::pipelines::grid;
use crate::surface::{FaceRange, GpuSurface};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use linedraw_core::extract::features::{FeatureParams, isolines::topo_scale_for};
use linedraw_core::lines::LineType;
use linedraw_core::{ExtractParams, ExtractThresholds, FieldThresholds, View, Viewpoint};

/// Per-view fields-pass uniforms (matches `Params` in view_inputs.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct FieldsUniform {
    /// xyz: the eye (perspective) or zero; w: 1 for perspective, 0 for a direction.
    pub(crate) eye: [f32; 4],
    /// xyz: the constant view direction (orthographic) or zero.
    pub(crate) dir: [f32; 4],
    /// Thresholds in object units (see view_inputs.wgsl).
    pub(crate) thresh: [f32; 4],
    /// x: vertex count, y: invocations per dispatch row.
    pub(crate) counts: [u32; 4],
}

/// Extraction-pass uniforms (matches `Params` in extract.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct ExtractUniform {
    /// Contours on, suggestive on, edge-line bits, face count.
    pub(crate) flags: [u32; 4],
    /// Invocations per row, first face, θc test on, t_d test on.
    pub(crate) misc: [u32; 4],
    /// fade / fs², cos θc, crease threshold.
    pub(crate) vals: [f32; 4],
}

/// Uniforms of `features_main` (matches `FeatureParams` in features.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct FeatureUniform {
    /// Selected types' bits, niso, ntopo, faded.
    pub(crate) a: [u32; 4],
    /// rv / fs, ar / fs², ph / fs², suggestive-highlight fade / fs².
    pub(crate) t: [f32; 4],
    /// Light direction, 1 / niso.
    pub(crate) light: [f32; 4],
    /// Bounding-sphere centre, topographic scale.
    pub(crate) center: [f32; 4],
    /// Camera axis, topographic offset.
    pub(crate) axis: [f32; 4],
    /// Eye, perspective flag.
    pub(crate) eye: [f32; 4],
    /// View direction.
    pub(crate) dir: [f32; 4],
}

/// The eye (w = 1) or the constant view direction (w = 0) of a viewpoint, as the shaders read
/// them.
fn eye_dir(vp: Viewpoint) -> ([f32; 4], [f32; 4]) {
    let (eye, dir, persp) = match vp {
        Viewpoint::Eye(c) => (c, Vec3::ZERO, 1.0f32),
        Viewpoint::Direction(d) => (Vec3::ZERO, d, 0.0f32),
    };
    ([eye.x, eye.y, eye.z, persp], [dir.x, dir.y, dir.z, 0.0])
}

/// The fields pass's and the extraction pass's uniforms of face range `c` for `view`, with
/// the object-space thresholds `ft` and `et` ([`linedraw_core::params`], the CPU's own), for
/// dispatches of at most `max_workgroups_x` workgroups a row.
pub(crate) fn view_uniforms(
    view: &View,
    ft: &FieldThresholds,
    et: &ExtractThresholds,
    params: &ExtractParams,
    c: &FaceRange,
    max_workgroups_x: u32,
) -> (FieldsUniform, ExtractUniform) {
    let (eye, dir) = eye_dir(view.viewpoint);
    let (_, _, fwidth) = grid(c.vertex_count, max_workgroups_x);
    let (_, _, ewidth) = grid(c.face_count, max_workgroups_x);
    let fu = FieldsUniform {
        eye,
        dir,
        thresh: [ft.scthresh, ft.tdthresh, 0.0, 0.0],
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
            et.cos_theta_c.is_some() as u32,
            (ft.td > 0.0) as u32,
        ],
        vals: [
            et.fade,
            et.cos_theta_c.unwrap_or(1.0),
            params.crease_threshold(),
            0.0,
        ],
    };
    (fu, eu)
}

/// The curvature-based lines' uniforms for `view` with the extraction's object-space
/// thresholds `t`: `features_main`'s (the same for every face range) and, per face range of
/// `surf`, its feature-fields pass's, for dispatches of at most `max_workgroups_x` workgroups
/// a row.
pub(crate) fn feature_uniforms(
    surf: &GpuSurface,
    view: &View,
    params: &ExtractParams,
    t: &ExtractThresholds,
    max_workgroups_x: u32,
) -> (FeatureUniform, Vec<FieldsUniform>) {
    let lines = params.lines;
    let fp: &FeatureParams = &params.features;
    let src = &surf.features;
    let (eye, dir) = eye_dir(view.viewpoint);
    let (light, axis) = (view.light, view.axis);
    let (scale, offset) = topo_scale_for(src.radius, fp);
    let niso = fp.niso;
    let fu = FeatureUniform {
        a: [lines.bits(), niso, fp.ntopo, (params.fade > 0.0) as u32],
        t: [t.rv, t.ar, t.ph, t.fade],
        light: [
            light.x,
            light.y,
            light.z,
            if niso > 0 { 1.0 / niso as f32 } else { 0.0 },
        ],
        center: [src.center.x, src.center.y, src.center.z, scale],
        axis: [axis.x, axis.y, axis.z, offset],
        eye,
        dir,
    };
    let per_range = surf
        .ranges
        .iter()
        .map(|c| {
            let (_, _, width) = grid(c.vertex_count, max_workgroups_x);
            FieldsUniform {
                eye,
                dir,
                thresh: [t.sh, 1.0, 0.0, 0.0],
                counts: [c.vertex_count, width, 0, 0],
            }
        })
        .collect();
    (fu, per_range)
}
