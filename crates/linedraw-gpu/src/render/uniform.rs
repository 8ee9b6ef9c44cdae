//! The render passes' uniform block ([`ViewUniform`], `View` in raster_view.wgsl) and how a
//! camera and draw options fill it.

use super::{MAX_LINE_TYPES, RenderOptions};
use bytemuck::{Pod, Zeroable};
use linedraw_core::lines::LineType;
use linedraw_core::raster::{GOOCH_COOL, GOOCH_WARM, HiddenLines, NEAR_DEPTH, Shading};
use linedraw_core::view::camera::{Camera, Projection};

/// Relative `units` term of the depth bias (as in `linedraw_core::raster`'s depth buffer).
const BIAS_UNITS_REL: f32 = 1e-4;
/// Length of a dash and of a gap, pixels (the CPU's `DASH_PX`).
const DASH_PX: f32 = 4.0;

/// Uniforms of both render passes (matches `View` in raster_view.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct ViewUniform {
    right: [f32; 4],
    up: [f32; 4],
    fwd: [f32; 4],
    eye: [f32; 4],
    screen: [f32; 4],
    bg: [f32; 4],
    /// Hidden opacity, dash length (0: undashed), min blending (0/1), 0.
    pub(super) misc: [f32; 4],
    gooch_cool: [f32; 4],
    gooch_warm: [f32; 4],
    /// Per line type: rgb, radius; thin factor, 0, 0, 0.
    styles: [[f32; 8]; MAX_LINE_TYPES],
}

/// The uniforms of both passes for a camera, options and an image of `width` x
/// `image_height` pixels.
pub(super) fn view_uniform(
    camera: &Camera,
    opts: &RenderOptions,
    width: u32,
    image_height: u32,
) -> ViewUniform {
    let (right, up, fwd) = camera.basis();
    let h = image_height as f32;
    let (scale, persp, depth_param) = match camera.projection {
        Projection::Perspective { fov_y_deg } => {
            let t = (0.5 * fov_y_deg.clamp(1e-3, 179.0).to_radians()).tan();
            (0.5 * h / t, 1.0, NEAR_DEPTH)
        }
        Projection::Orthographic { height } => {
            let range = 4.0 * (camera.target - camera.eye).length().max(1e-6);
            (h / height.max(f32::MIN_POSITIVE), 0.0, 1.0 / range)
        }
    };
    let k = 1.0 + BIAS_UNITS_REL * opts.depth_bias.max(0.0);
    let st = &opts.style;
    let mut styles = [[0.0f32; 8]; MAX_LINE_TYPES];
    for kind in LineType::ALL {
        let ls = st.for_kind(kind);
        let radius = if ls.width_px > 0.0 {
            (0.5 * ls.width_px).clamp(0.5, 1e4)
        } else {
            0.0
        };
        let c = ls.color.map(|c| c as f32 / 255.0);
        styles[kind as usize] = [
            c[0],
            c[1],
            c[2],
            radius,
            ls.width_px.min(1.0),
            0.0,
            0.0,
            0.0,
        ];
    }
    let bg = st.background.map(|c| c as f32 / 255.0);
    let mode = match opts.shading {
        Shading::None => 0.0,
        Shading::Gray => 1.0,
        Shading::Toon => 2.0,
        Shading::Gooch => 3.0,
    };
    let dash = if opts.hidden == HiddenLines::Dashed {
        DASH_PX
    } else {
        0.0
    };
    let v4 = |c: [f32; 3]| [c[0], c[1], c[2], 0.0];
    ViewUniform {
        right: [right.x, right.y, right.z, persp],
        up: [up.x, up.y, up.z, scale],
        fwd: [fwd.x, fwd.y, fwd.z, depth_param],
        eye: [camera.eye.x, camera.eye.y, camera.eye.z, k],
        screen: [0.5 * width as f32, 0.5 * h, 2.0 / width as f32, 2.0 / h],
        bg: [bg[0], bg[1], bg[2], mode],
        misc: [st.hidden_opacity.clamp(0.0, 1.0), dash, 0.0, 0.0],
        gooch_cool: v4(GOOCH_COOL),
        gooch_warm: v4(GOOCH_WARM),
        styles,
    }
}
