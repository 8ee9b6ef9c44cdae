//! View sets and cameras: directions around a model ([`fibonacci`], [`grid`], [`orbit`]), a
//! view of one drawing ([`ViewSpec`]), its [`Camera`] ([`camera`]) and the camera's
//! OpenGL-style matrices ([`view_matrix`], [`projection_matrix`]).
//!
//! Directions are unit vectors from the bounding-sphere centre towards the eye, object space.
//! Azimuth turns about +y from +z towards +x, elevation rises from the x-z plane towards +y,
//! both in degrees: azimuth 0, elevation 0 is rtsc's default view (the eye on +z). The image's
//! up is +y, or ∓z when the view looks straight down (up) the y axis.

use crate::options::Settings;
use glam::{Mat4, Vec3, Vec4};
use linedraw_core::view::camera::{Projection, fit_fov_y_deg_at};
use linedraw_core::{Camera, CameraError, Surface};
use serde::{Deserialize, Serialize};

/// A direction from a model's centre towards the eye.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewDir {
    /// Unit vector from the bounding-sphere centre towards the eye, object space.
    pub dir: [f32; 3],
    /// Azimuth, degrees: about +y, from +z towards +x, in (-180, 180].
    pub azimuth_deg: f32,
    /// Elevation, degrees above the x-z plane, in [-90, 90].
    pub elevation_deg: f32,
}

impl ViewDir {
    /// The direction at `azimuth_deg`, `elevation_deg` (see the module docs).
    pub fn from_angles(azimuth_deg: f32, elevation_deg: f32) -> ViewDir {
        let (az, el) = (
            f64::from(azimuth_deg).to_radians(),
            f64::from(elevation_deg).to_radians(),
        );
        let d = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
        ViewDir {
            dir: d.map(|c| c as f32),
            azimuth_deg,
            elevation_deg,
        }
    }

    /// The direction of the (non-zero) vector `d`, normalised, with its angles.
    fn from_f64(d: [f64; 3]) -> ViewDir {
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let u = d.map(|c| c / n);
        ViewDir {
            dir: u.map(|c| c as f32),
            azimuth_deg: u[0].atan2(u[2]).to_degrees() as f32,
            elevation_deg: u[1].clamp(-1.0, 1.0).asin().to_degrees() as f32,
        }
    }

    /// The direction as a vector.
    pub fn vec(&self) -> Vec3 {
        Vec3::from(self.dir)
    }
}

/// `n` directions spread evenly over the sphere: the Fibonacci (golden-angle) lattice, point
/// `i` at height `y = 1 - (2i + 1) / n` and longitude `i · π (3 - √5)`. Deterministic; the
/// first point is near +y, the last near -y.
pub fn fibonacci(n: u32) -> Vec<ViewDir> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - (2.0 * f64::from(i) + 1.0) / f64::from(n);
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = golden * f64::from(i);
            ViewDir::from_f64([r * phi.sin(), y, r * phi.cos()])
        })
        .collect()
}

/// `azimuths` equal steps of 360° / `azimuths` from azimuth 0 at each of `elevations`
/// (degrees), elevation by elevation.
pub fn grid(azimuths: u32, elevations: &[f32]) -> Vec<ViewDir> {
    elevations
        .iter()
        .flat_map(|&el| {
            (0..azimuths).map(move |a| {
                let az = 360.0 * f64::from(a) / f64::from(azimuths);
                ViewDir::from_angles(az as f32, el)
            })
        })
        .collect()
}

/// `n` views turning about +y at one elevation: [`grid`] with a single elevation.
pub fn orbit(n: u32, elevation_deg: f32) -> Vec<ViewDir> {
    grid(n, &[elevation_deg])
}

/// One drawing's view of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewSpec {
    /// Looking at the bounding-sphere centre from a direction, `distance_radii` bounding radii
    /// away ([`Settings::distance_radii`] when `None`).
    Around {
        /// Where the eye is, seen from the centre.
        view: ViewDir,
        /// Eye distance from the centre, bounding radii.
        #[serde(default)]
        distance_radii: Option<f32>,
    },
    /// An explicit camera, object space.
    Eye {
        /// Eye position.
        eye: [f32; 3],
        /// Point looked at (default: the bounding-sphere centre).
        #[serde(default)]
        target: Option<[f32; 3]>,
        /// Image up direction (default: +y, or ∓z when looking along y).
        #[serde(default)]
        up: Option<[f32; 3]>,
    },
}

impl ViewSpec {
    /// The views of `settings`' view set ([`crate::options::ViewSet`]), at its distance.
    pub fn from_settings(settings: &Settings) -> Vec<ViewSpec> {
        let dirs = match &settings.views {
            crate::options::ViewSet::Fibonacci(n) => fibonacci(*n),
            crate::options::ViewSet::Grid {
                azimuths,
                elevations,
            } => grid(*azimuths, elevations),
        };
        dirs.into_iter()
            .map(|view| ViewSpec::Around {
                view,
                distance_radii: None,
            })
            .collect()
    }
}

/// Why a view gives no camera.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ViewError {
    /// The eye is inside (or on) the model's bounding sphere.
    #[error(
        "the eye is {distance_radii} bounding radii from the centre, inside the model's bounding sphere (it must be more than 1)"
    )]
    EyeInside {
        /// The eye's distance from the centre, bounding radii.
        distance_radii: f32,
    },
    /// The eye is the point looked at.
    #[error("the eye and the target are the same point")]
    EyeIsTarget,
    /// The up direction is parallel to the viewing direction (or zero).
    #[error("the up direction is parallel to the viewing direction")]
    UpParallel,
    /// A coordinate is not a finite number.
    #[error("a view coordinate is not a finite number")]
    NotFinite,
    /// The vertical field of view (degrees) is not inside (0, 180).
    #[error("the field of view must be between 0 and 180 degrees, got {0}")]
    Fov(f32),
}

/// The image's up for a view direction `forward` (eye → target): +y, or when `forward` is
/// within about 0.8° of ±y, -z looking down and +z looking up.
pub fn default_up(forward: Vec3) -> Vec3 {
    let f = forward.normalize_or_zero();
    if f.cross(Vec3::Y).length() > 0.015 {
        Vec3::Y
    } else if f.y < 0.0 {
        Vec3::NEG_Z
    } else {
        Vec3::Z
    }
}

/// The camera of `spec` for a model whose bounding sphere has `center` and `radius`, with the
/// image size, field of view and projection of `settings` (see [`camera`]).
pub fn camera_in(
    center: Vec3,
    radius: f32,
    spec: &ViewSpec,
    settings: &Settings,
) -> Result<Camera, ViewError> {
    let (eye, target, up) = match spec {
        ViewSpec::Around {
            view,
            distance_radii,
        } => {
            let d = distance_radii.unwrap_or(settings.distance_radii);
            if !d.is_finite() || !view.vec().is_finite() {
                return Err(ViewError::NotFinite);
            }
            let eye = center + view.vec() * (d * radius);
            (eye, center, None)
        }
        ViewSpec::Eye { eye, target, up } => (
            Vec3::from(*eye),
            target.map_or(center, Vec3::from),
            up.map(Vec3::from),
        ),
    };
    if !(eye.is_finite() && target.is_finite() && up.is_none_or(|u| u.is_finite())) {
        return Err(ViewError::NotFinite);
    }
    let distance_radii = eye.distance(center) / radius.max(f32::MIN_POSITIVE);
    // NaN (a zero radius) counts as inside.
    if distance_radii.is_nan() || distance_radii <= 1.0 {
        return Err(ViewError::EyeInside { distance_radii });
    }
    let up = up.unwrap_or_else(|| default_up(target - eye));
    let (width, height) = settings.size;
    let fov = settings
        .fov_y_deg
        .unwrap_or_else(|| fit_fov_y_deg_at(width, height, distance_radii));
    Camera::look_at(eye, target, up, fov, settings.ortho, settings.size).map_err(|e| match e {
        CameraError::EyeIsTarget => ViewError::EyeIsTarget,
        CameraError::UpParallel => ViewError::UpParallel,
        CameraError::NotFinite => ViewError::NotFinite,
        CameraError::Fov(fov) => ViewError::Fov(fov),
    })
}

/// The camera of `spec` for `surf` ([`camera_in`] with its bounding sphere): looking at the
/// centre (or the spec's target) from the spec's eye, +y up unless looking along y, the
/// field of view of `settings` or else one that fits the bounding sphere with a 5% margin
/// from the eye's own distance ([`fit_fov_y_deg_at`]); orthographic with `settings.ortho`
/// (spanning what the perspective view spans at the target, as `linedraw render --ortho`).
/// An eye inside the bounding sphere is [`ViewError::EyeInside`].
pub fn camera(surf: &Surface, spec: &ViewSpec, settings: &Settings) -> Result<Camera, ViewError> {
    let b = surf.bsphere();
    camera_in(b.center, b.radius, spec, settings)
}

/// The vertical field of view of a camera, degrees (for an orthographic camera, the angle its
/// image height subtends at the target from the eye).
pub fn fov_y_deg(cam: &Camera) -> f32 {
    match cam.projection {
        Projection::Perspective { fov_y_deg } => fov_y_deg,
        Projection::Orthographic { height } => {
            2.0 * (0.5 * height / cam.eye.distance(cam.target))
                .atan()
                .to_degrees()
        }
    }
}

/// The OpenGL-style view matrix of `cam` (object space → eye space, right-handed, the camera
/// looking down -z), from the camera's own frame ([`Camera::basis`]).
pub fn view_matrix(cam: &Camera) -> Mat4 {
    let (r, u, f) = cam.basis();
    let e = cam.eye;
    Mat4::from_cols(
        Vec4::new(r.x, u.x, -f.x, 0.0),
        Vec4::new(r.y, u.y, -f.y, 0.0),
        Vec4::new(r.z, u.z, -f.z, 0.0),
        Vec4::new(-r.dot(e), -u.dot(e), f.dot(e), 1.0),
    )
}

/// Near and far clip distances along the viewing axis that hold a bounding sphere of `center`
/// and `radius`: the sphere's depth range, the near plane kept at least 0.1% of a radius in
/// front of the eye.
pub fn near_far(cam: &Camera, center: Vec3, radius: f32) -> (f32, f32) {
    let (_, _, f) = cam.basis();
    let depth = (center - cam.eye).dot(f);
    let near = (depth - radius).max(1e-3 * radius);
    let far = (depth + radius).max(near * 1.001);
    (near, far)
}

/// The OpenGL-style projection matrix of `cam` (eye space → clip space, depth in [-1, 1]
/// between `near` and `far`). With [`view_matrix`], an object-space point `p` lands on pixel
/// `((ndc.x + 1) / 2 · width, (1 - ndc.y) / 2 · height)` (origin top-left, y down), `ndc` the
/// clip position divided by w: the pixel [`Camera::projector`] gives.
pub fn projection_matrix(cam: &Camera, near: f32, far: f32) -> Mat4 {
    let aspect = cam.width.max(1) as f32 / cam.height.max(1) as f32;
    match cam.projection {
        Projection::Perspective { fov_y_deg } => {
            Mat4::perspective_rh_gl(fov_y_deg.clamp(1e-3, 179.0).to_radians(), aspect, near, far)
        }
        Projection::Orthographic { height } => {
            let hh = 0.5 * height;
            let hw = hh * aspect;
            Mat4::orthographic_rh_gl(-hw, hw, -hh, hh, near, far)
        }
    }
}

/// A matrix as four rows of four numbers (row-major, the order of an index row).
pub fn rows(m: &Mat4) -> [[f32; 4]; 4] {
    std::array::from_fn(|i| m.row(i).to_array())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_and_directions_agree() {
        let v = ViewDir::from_angles(90.0, 0.0);
        assert!((v.vec() - Vec3::X).length() < 1e-6);
        let v = ViewDir::from_angles(0.0, 90.0);
        assert!((v.vec() - Vec3::Y).length() < 1e-6);
        let v = ViewDir::from_f64([0.0, 0.0, 2.0]);
        assert_eq!((v.azimuth_deg, v.elevation_deg), (0.0, 0.0));
        let v = ViewDir::from_f64([-1.0, 1.0, 0.0]);
        assert!((v.azimuth_deg + 90.0).abs() < 1e-4 && (v.elevation_deg - 45.0).abs() < 1e-4);
    }

    #[test]
    fn up_switches_only_along_y() {
        assert_eq!(default_up(Vec3::new(0.0, -1.0, 0.0)), Vec3::NEG_Z);
        assert_eq!(default_up(Vec3::new(0.0, 1.0, 0.0)), Vec3::Z);
        assert_eq!(default_up(Vec3::new(0.3, -1.0, 0.0)), Vec3::Y);
        assert_eq!(default_up(Vec3::new(0.0, 0.0, -1.0)), Vec3::Y);
    }
}
