//! Cameras from Python arguments: the `lines` command's camera and the `render` command's
//! (the same rules as the CLI's `settings.rs`, which lives in the binary crate), and the
//! cameras of view sets with their matrices (`linedraw_batch::views`, as `linedraw batch`
//! places them).

use crate::errors::view_error;
use glam::Vec3;
use linedraw_core::Surface;
use linedraw_core::view::camera::{Camera, LINES_FOV_Y_DEG, fit_fov_y_deg};
use pyo3::prelude::*;

/// rtsc's default eye: [`Camera::rtsc_eye`] of the bounding sphere (the CLI's default).
pub(crate) fn default_eye(surf: &Surface) -> Vec3 {
    Camera::rtsc_eye(surf.bsphere().center, surf.bsphere().radius)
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

/// A camera of [`Camera::look_at`] (the CLI's rule) or a `ViewError` saying why not.
fn look_at(
    eye: Vec3,
    target: Vec3,
    up: Vec3,
    fov: f32,
    ortho: bool,
    size: (u32, u32),
) -> PyResult<Camera> {
    Camera::look_at(eye, target, up, fov, ortho, size).map_err(|e| view_error(e.to_string()))
}

/// The camera of `linedraw lines`: a [`LINES_FOV_Y_DEG`] perspective from `eye` (default
/// rtsc's) at the bounding-sphere centre (or `target`) with +y (or `up`) up.
pub(crate) fn lines_camera(
    surf: &Surface,
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Vec3>,
) -> PyResult<Camera> {
    let eye = eye.unwrap_or_else(|| default_eye(surf));
    let target = target.unwrap_or(surf.bsphere().center);
    let up = up.unwrap_or(Vec3::Y);
    look_at(eye, target, up, LINES_FOV_Y_DEG, false, (1, 1))
}

/// The camera of `linedraw render` for `--eye`, `--target`, `--up`, `--fov` and `--ortho`.
pub(crate) fn render_camera(
    surf: &Surface,
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Vec3>,
    fov: Option<f32>,
    ortho: bool,
    size: (u32, u32),
) -> PyResult<Camera> {
    let eye = eye.unwrap_or_else(|| default_eye(surf));
    let target = target.unwrap_or(surf.bsphere().center);
    let up = up.unwrap_or(Vec3::Y);
    let fov = fov.unwrap_or_else(|| fit_fov_y_deg(size.0, size.1));
    look_at(eye, target, up, fov, ortho, size)
}

/// The cameras of a view set for a prepared surface, as `linedraw batch` places them: the
/// options `views` (a Fibonacci sphere of N directions) or `azimuths` and `elevations` (a
/// grid; one elevation is an orbit), `distance` (bounding radii), `size`, `fov`, `ortho`.
/// Each camera is the index row's JSON (eye, target, up, fov_y_deg, width, height, near, far,
/// view_matrix, projection_matrix), which the Python side turns into a dict.
#[pyfunction]
#[pyo3(signature = (surface, **options))]
fn view_cameras(
    surface: &Bound<'_, crate::surface::PySurface>,
    options: Option<&Bound<'_, pyo3::types::PyDict>>,
) -> PyResult<Vec<String>> {
    use linedraw_batch::{run, views};
    let settings = crate::options::settings_from(&crate::options::option_pairs(options)?)?;
    let surf = &surface.get().surf;
    let b = surf.bsphere();
    views::ViewSpec::from_settings(&settings)
        .iter()
        .map(|spec| {
            let cam =
                views::camera(surf, spec, &settings).map_err(|e| view_error(e.to_string()))?;
            serde_json::to_string(&run::camera_row(&cam, b.center, b.radius))
                .map_err(|e| view_error(e.to_string()))
        })
        .collect()
}

/// Registers the camera functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(view_cameras, m)?)?;
    Ok(())
}
