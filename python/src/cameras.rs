//! Cameras from Python arguments: the `lines` command's camera, the `render` command's, and
//! the view and projection matrices of a camera.

use crate::errors::view_error;
use glam::{Mat4, Vec3};
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};
use linedraw_core::{Surface, params::RTSC_EYE_DISTANCE_RADII};
use pyo3::prelude::*;

/// rtsc's default eye: 5 bounding radii from the centre along +z (the CLI's default).
pub(crate) fn default_eye(surf: &Surface) -> Vec3 {
    surf.bsphere().center + Vec3::new(0.0, 0.0, RTSC_EYE_DISTANCE_RADII * surf.bsphere().radius)
}

/// A point or direction from a Python sequence of three finite numbers.
pub(crate) fn vec3_arg(what: &str, v: Option<[f32; 3]>) -> PyResult<Option<Vec3>> {
    match v {
        None => Ok(None),
        Some(a) if a.iter().all(|c| c.is_finite()) => Ok(Some(Vec3::from_array(a))),
        Some(a) => Err(view_error(format!(
            "{what} must be three finite numbers, got ({}, {}, {})",
            a[0], a[1], a[2]
        ))),
    }
}

/// The camera checks of the command line: eye away from the target, up not along the view.
fn check(eye: Vec3, target: Vec3, up: Vec3) -> PyResult<()> {
    if eye.distance(target) <= 0.0 {
        return Err(view_error("eye and target are the same point"));
    }
    if up.cross(target - eye).length_squared() == 0.0 {
        return Err(view_error("up is parallel to the viewing direction"));
    }
    Ok(())
}

/// The camera of `linedraw lines`: a 60° perspective from `eye` (default rtsc's) at the
/// bounding-sphere centre (or `target`) with +y (or `up`) up.
pub(crate) fn lines_camera(
    surf: &Surface,
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Vec3>,
) -> PyResult<Camera> {
    let eye = eye.unwrap_or_else(|| default_eye(surf));
    let target = target.unwrap_or(surf.bsphere().center);
    let up = up.unwrap_or(Vec3::Y);
    check(eye, target, up)?;
    Ok(Camera {
        eye,
        target,
        up,
        projection: Projection::Perspective { fov_y_deg: 60.0 },
        width: 1,
        height: 1,
    })
}

/// The camera of `linedraw render` for `--eye`, `--target`, `--up`, `--fov` and `--ortho`.
pub(crate) fn render_camera(
    surf: &Surface,
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Vec3>,
    fov: Option<f32>,
    ortho: bool,
    (width, height): (u32, u32),
) -> PyResult<Camera> {
    let eye = eye.unwrap_or_else(|| default_eye(surf));
    let target = target.unwrap_or(surf.bsphere().center);
    let up = up.unwrap_or(Vec3::Y);
    check(eye, target, up)?;
    let fov = fov.unwrap_or_else(|| fit_fov_y_deg(width, height));
    if !(fov > 0.0 && fov < 180.0) {
        return Err(view_error(format!(
            "fov must be between 0 and 180 degrees, got {fov}"
        )));
    }
    let projection = if ortho {
        Projection::Orthographic {
            height: 2.0 * eye.distance(target) * (0.5 * fov.to_radians()).tan(),
        }
    } else {
        Projection::Perspective { fov_y_deg: fov }
    };
    Ok(Camera {
        eye,
        target,
        up,
        projection,
        width,
        height,
    })
}

/// A camera's view matrix (object space → eye space, right-handed, looking down −z) and
/// OpenGL-style projection matrix (eye space → clip space), both column-major as nested lists
/// of rows for Python (`m[row][col]`).
pub(crate) fn matrices(cam: &Camera, near: f32, far: f32) -> ([[f32; 4]; 4], [[f32; 4]; 4]) {
    let (_, _, _) = cam.basis();
    let view = Mat4::look_at_rh(cam.eye, cam.target, cam.up);
    let aspect = cam.width.max(1) as f32 / cam.height.max(1) as f32;
    let proj = match cam.projection {
        Projection::Perspective { fov_y_deg } => {
            Mat4::perspective_rh_gl(fov_y_deg.to_radians(), aspect, near, far)
        }
        Projection::Orthographic { height } => {
            let (hh, hw) = (0.5 * height, 0.5 * height * aspect);
            Mat4::orthographic_rh_gl(-hw, hw, -hh, hh, near, far)
        }
    };
    (rows(view), rows(proj))
}

fn rows(m: Mat4) -> [[f32; 4]; 4] {
    let t = m.transpose().to_cols_array_2d();
    [t[0], t[1], t[2], t[3]]
}

/// Nothing is registered yet besides the classes; the view sets come from the batch crate.
pub(crate) fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
