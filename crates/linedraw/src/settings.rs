//! Validated settings from the raw flags of [`crate::args`]: the line parameters (by the
//! core's validation, which the viewer shares), the camera and the vector settings.

use crate::args::*;
use anyhow::Result;
use glam::Vec3;
use linedraw_core::export::{VectorSettings, Visibility};
use linedraw_core::extract::ExtractParams;
use linedraw_core::extract::features::FeatureParams;
use linedraw_core::raster::{DrawOptions, HiddenLines, Shading};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::{Camera, CameraError, LINES_FOV_Y_DEG, fit_fov_y_deg};
use linedraw_core::{Light, ParamError, Surface};

/// The field and extraction parameters and the light of the command line, validated by the
/// core's rule ([`linedraw_core::params::validate`], which the viewer shares).
pub(crate) fn line_params(a: &LineArgs) -> Result<(FieldParams, ExtractParams, Light)> {
    let fp = FieldParams {
        sug_thresh: a.sug_thresh,
        td: a.td,
        lod: a.lod,
        feature_size: a.feature_size,
    };
    let ep = ExtractParams {
        lines: a.lines.iter().copied().collect(),
        fade: a.fade,
        theta_c_deg: a.theta_c,
        features: FeatureParams {
            rv_thresh: a.rv_thresh,
            ar_thresh: a.ar_thresh,
            ph_thresh: a.ph_thresh,
            sh_thresh: a.sh_thresh,
            niso: a.niso,
            ntopo: a.ntopo,
            topo_offset: a.topo_offset,
        },
        crease_angle_deg: a.crease_angle,
    };
    linedraw_core::params::validate(&fp, &ep, a.light).map_err(flag_error)?;
    let light = Light {
        dir: a.light,
        frame: match a.light_frame {
            LightFrame::Camera => linedraw_core::LightFrame::Camera,
            LightFrame::World => linedraw_core::LightFrame::World,
        },
    };
    Ok((fp, ep, light))
}

/// A parameter error with the parameter named as its flag (`sug_thresh` → `--sug-thresh`).
pub(crate) fn flag_error(e: ParamError) -> anyhow::Error {
    match e {
        ParamError::OutOfRange {
            name,
            expected,
            value,
        } => anyhow::anyhow!(
            "--{} must be {expected}, got {value}",
            name.replace('_', "-")
        ),
    }
}

/// The camera of the `lines` command: from `eye` at the bounding-sphere centre with +y up and
/// [`LINES_FOV_Y_DEG`] (only its eye and axis matter to the lines).
pub(crate) fn lines_camera(surf: &Surface, eye: Vec3) -> Result<Camera> {
    Camera::look_at(
        eye,
        surf.bsphere().center,
        Vec3::Y,
        LINES_FOV_Y_DEG,
        false,
        (1, 1),
    )
    .map_err(camera_error)
}

/// rtsc's default eye: [`Camera::rtsc_eye`] of the bounding sphere.
pub(crate) fn default_eye(surf: &Surface) -> Vec3 {
    Camera::rtsc_eye(surf.bsphere().center, surf.bsphere().radius)
}

/// A camera error with the flags that caused it named.
fn camera_error(e: CameraError) -> anyhow::Error {
    match e {
        CameraError::EyeIsTarget => anyhow::anyhow!("--eye and --target are the same point"),
        CameraError::UpParallel => anyhow::anyhow!("--up is parallel to the viewing direction"),
        CameraError::Fov(fov) => {
            anyhow::anyhow!("--fov must be between 0 and 180 degrees, got {fov}")
        }
        CameraError::NotFinite => anyhow::anyhow!("--eye, --target and --up must be finite"),
    }
}

/// The camera of `render` ([`Camera::look_at`], the rule `batch` and Python share): `--eye`
/// (default rtsc's), `--target` (default the bounding-sphere centre), `--up`, `--fov`
/// (default: fits the bounding sphere), `--ortho`.
pub(crate) fn camera(a: &CameraArgs, surf: &Surface, size: (u32, u32)) -> Result<Camera> {
    let eye = a.eye.unwrap_or_else(|| default_eye(surf));
    let target = a.target.unwrap_or(surf.bsphere().center);
    let fov = a.fov.unwrap_or_else(|| fit_fov_y_deg(size.0, size.1));
    Camera::look_at(eye, target, a.up, fov, a.ortho, size).map_err(camera_error)
}

/// The vector settings of the command line, validated by the core's rule
/// ([`VectorSettings::validate`], which `linedraw batch` and the Python package share).
pub(crate) fn vector_settings(v: &VectorArgs) -> Result<VectorSettings> {
    let vs = VectorSettings {
        visibility: match v.visibility {
            VisibilityArg::Exact => Visibility::Exact,
            VisibilityArg::Depth => Visibility::Depth,
        },
        qi: v.qi,
        taper: v.taper,
        fill: v.fill,
        width_mm: v.width_mm,
        page_mm: v.page,
        margin_mm: v.margin,
        plotter: v.plotter,
        merge_tol_px: v.merge_tol,
        min_length_px: v.min_length,
        simplify_px: v.simplify,
    };
    vs.validate().map_err(flag_error)?;
    Ok(vs)
}

/// The hidden-line mode of the command line.
pub(crate) fn hidden_lines(h: Hidden) -> HiddenLines {
    match h {
        Hidden::None => HiddenLines::None,
        Hidden::Dashed => HiddenLines::Dashed,
        Hidden::Show => HiddenLines::Show,
    }
}

/// The shading of the command line.
pub(crate) fn shading(s: ShadingArg) -> Shading {
    match s {
        ShadingArg::None => Shading::None,
        ShadingArg::Gray => Shading::Gray,
        ShadingArg::Toon => Shading::Toon,
        ShadingArg::Gooch => Shading::Gooch,
    }
}

/// The drawing options of `--hidden`, `--shading` and `--width` (contour width in pixels,
/// checked by [`DrawOptions::with_contour_width`]).
pub(crate) fn draw_options(h: Hidden, s: ShadingArg, width: Option<f32>) -> Result<DrawOptions> {
    let opts = DrawOptions {
        hidden: hidden_lines(h),
        shading: shading(s),
        ..DrawOptions::default()
    };
    match width {
        Some(w) => opts.with_contour_width(w).map_err(flag_error),
        None => Ok(opts),
    }
}
