//! Validated settings from the raw flags of [`crate::args`]: the line parameters (by the
//! core's validation, which the viewer shares), the camera and the vector settings.

use crate::args::*;
use anyhow::{Result, bail};
use glam::Vec3;
use linedraw_core::export::{VectorSettings, Visibility};
use linedraw_core::extract::ExtractParams;
use linedraw_core::extract::features::FeatureParams;
use linedraw_core::params::RTSC_EYE_DISTANCE_RADII;
use linedraw_core::raster::{DrawOptions, HiddenLines, Shading};
use linedraw_core::view::FieldParams;
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};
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

/// The camera of the `lines` command: from `eye` at the bounding-sphere centre with +y up.
pub(crate) fn lines_camera(surf: &Surface, eye: Vec3) -> Camera {
    Camera {
        eye,
        target: surf.bsphere().center,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: 60.0 },
        width: 1,
        height: 1,
    }
}

/// rtsc's default eye: [`RTSC_EYE_DISTANCE_RADII`] bounding radii from the centre along +z.
pub(crate) fn default_eye(surf: &Surface) -> Vec3 {
    surf.bsphere().center + Vec3::new(0.0, 0.0, RTSC_EYE_DISTANCE_RADII * surf.bsphere().radius)
}

pub(crate) fn camera(
    a: &CameraArgs,
    surf: &Surface,
    (width, height): (u32, u32),
) -> Result<Camera> {
    let eye = a.eye.unwrap_or_else(|| default_eye(surf));
    let target = a.target.unwrap_or(surf.bsphere().center);
    if eye.distance(target) <= 0.0 {
        bail!("--eye and --target are the same point");
    }
    if a.up.cross(target - eye).length_squared() == 0.0 {
        bail!("--up is parallel to the viewing direction");
    }
    let fov = a.fov.unwrap_or_else(|| fit_fov_y_deg(width, height));
    if !(fov > 0.0 && fov < 180.0) {
        bail!("--fov must be between 0 and 180 degrees, got {fov}");
    }
    let projection = if a.ortho {
        Projection::Orthographic {
            height: 2.0 * eye.distance(target) * (0.5 * fov.to_radians()).tan(),
        }
    } else {
        Projection::Perspective { fov_y_deg: fov }
    };
    Ok(Camera {
        eye,
        target,
        up: a.up,
        projection,
        width,
        height,
    })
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
