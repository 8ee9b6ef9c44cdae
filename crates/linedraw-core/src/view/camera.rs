//! Cameras: where the eye is and how object space maps onto the image.
//!
//! Image coordinates are pixels with the origin at the top-left corner, x to the right and y
//! down; pixel (i, j) covers [i, i+1) x [j, j+1). Depth is the distance along the viewing
//! axis in object-space units (positive in front of the eye).

use glam::{Vec2, Vec3};

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole perspective with the given vertical field of view, in degrees.
    Perspective {
        /// Vertical field of view, degrees (0, 180).
        fov_y_deg: f32,
    },
    /// Parallel projection; `height` is the object-space height the image spans.
    Orthographic {
        /// Object-space extent of the image's vertical side.
        height: f32,
    },
}

/// What the per-view fields need of a camera: a point for perspective views (v = c - p) or a
/// constant direction towards the viewer for orthographic ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viewpoint {
    /// The eye position c, object space.
    Eye(Vec3),
    /// Unit vector from the scene towards the viewer, object space.
    Direction(Vec3),
}

impl Viewpoint {
    /// Unit view vector v at object-space point `p`: normalize(c - p), or the constant
    /// direction.
    #[inline]
    pub fn view_dir(&self, p: Vec3) -> Vec3 {
        match *self {
            Viewpoint::Eye(c) => (c - p).normalize_or_zero(),
            Viewpoint::Direction(d) => d,
        }
    }
}

/// Where a light direction is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightFrame {
    /// The camera's frame: x right, y up, z from the looked-at point towards the eye (rtsc's
    /// light widget; (0, 0, 1) is a headlight).
    #[default]
    Camera,
    /// Object space.
    World,
}

/// A light direction (towards the light; need not be unit length) in a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Direction towards the light, in `frame`.
    pub dir: Vec3,
    /// The frame `dir` is given in.
    pub frame: LightFrame,
}

impl Light {
    /// rtsc's default light: a headlight, +z in the camera frame.
    pub const HEADLIGHT: Light = Light {
        dir: Vec3::Z,
        frame: LightFrame::Camera,
    };
}

impl Default for Light {
    fn default() -> Self {
        Light::HEADLIGHT
    }
}

/// Everything a view contributes to the per-view fields and the extraction, on the CPU and
/// the GPU alike: built from a [`Camera`] by [`View::from_camera`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The eye (perspective) or the direction towards the viewer (orthographic).
    pub viewpoint: Viewpoint,
    /// Unit camera axis from the looked-at point towards the eye, object space (topographic
    /// depth is measured along it).
    pub axis: Vec3,
    /// Unit direction towards the light, object space (isophotes).
    pub light: Vec3,
    /// Distance of the eye from the bounding-sphere centre, object units (level of detail).
    pub distance: f32,
}

impl Default for View {
    /// Looking down −z from far away (orthographic), headlight.
    fn default() -> Self {
        View {
            viewpoint: Viewpoint::Direction(Vec3::Z),
            axis: Vec3::Z,
            light: Vec3::Z,
            distance: 0.0,
        }
    }
}

impl View {
    /// The view of `cam` of a surface whose bounding sphere is centred at `center`, with the
    /// light `light`.
    pub fn from_camera(cam: &Camera, center: Vec3, light: Light) -> View {
        let (right, up, forward) = cam.basis();
        let l = light.dir;
        let light = match light.frame {
            LightFrame::Camera => l.x * right + l.y * up - l.z * forward,
            LightFrame::World => l,
        };
        View {
            viewpoint: cam.viewpoint(),
            axis: -forward,
            light: light.normalize(),
            distance: cam.eye.distance(center),
        }
    }

    /// The view from `vp` without a camera, as rtsc looks: the axis from `center` (the
    /// bounding-sphere centre) towards the eye, or the view direction of an orthographic
    /// view; a headlight; the eye's distance from `center` (for a direction, `reference`, the
    /// level of detail's reference distance, so that it leaves t_d as given).
    pub fn from_viewpoint(vp: Viewpoint, center: Vec3, reference: f32) -> View {
        let (axis, distance) = match vp {
            Viewpoint::Eye(c) => ((c - center).normalize_or(Vec3::Z), c.distance(center)),
            Viewpoint::Direction(d) => (d, reference),
        };
        View {
            viewpoint: vp,
            axis,
            light: axis,
            distance,
        }
    }

    /// [`Self::from_viewpoint`] for `surf`'s bounding sphere, with the level of detail's
    /// reference distance ([`crate::params::LOD_REFERENCE_RADII`] radii) for a direction.
    pub fn of(surf: &crate::prepare::Surface, vp: Viewpoint) -> View {
        let b = &surf.bsphere();
        View::from_viewpoint(vp, b.center, crate::params::LOD_REFERENCE_RADII * b.radius)
    }

    /// This view with a light direction `light` (unit, towards the light) in object space.
    pub fn with_world_light(self, light: Vec3) -> View {
        View { light, ..self }
    }
}

/// A camera looking from `eye` at `target`, with `up` as the image's up direction, rendering an
/// image of `width` x `height` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position, object space.
    pub eye: Vec3,
    /// Point looked at, object space.
    pub target: Vec3,
    /// Approximate up direction, object space (made orthogonal to the view axis).
    pub up: Vec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

/// Vertical field of view (degrees) that rtsc (trimesh2's GLCamera, field_of_view 0.7 spread
/// over the image diagonal) uses for an image of this size.
pub fn rtsc_fov_y_deg(width: u32, height: u32) -> f32 {
    let (w, h) = (width.max(1) as f32, height.max(1) as f32);
    let half_tan = 0.5 * 0.7 * h / (w * w + h * h).sqrt();
    2.0 * half_tan.atan().to_degrees()
}

/// Vertical field of view (degrees) at which a sphere seen from 5 radii away fills the image
/// with a 5% margin on its tighter side: the default of linedraw's views. (rtsc's own,
/// [`rtsc_fov_y_deg`], crops the bounding sphere of wide images.)
pub fn fit_fov_y_deg(width: u32, height: u32) -> f32 {
    fit_fov_y_deg_at(width, height, crate::params::RTSC_EYE_DISTANCE_RADII)
}

/// Vertical field of view (degrees) at which a sphere seen from `distance_radii` of its radii
/// away (from its centre; more than 1) fills the image with a 5% margin on its tighter side:
/// [`fit_fov_y_deg`] for any distance (the same value at 5 radii).
pub fn fit_fov_y_deg_at(width: u32, height: u32, distance_radii: f32) -> f32 {
    let aspect = width.max(1) as f32 / height.max(1) as f32;
    let half_tan = 1.05 * ((1.0 / distance_radii).asin()).tan() / aspect.min(1.0);
    2.0 * half_tan.atan().to_degrees()
}

/// Why [`Camera::look_at`] cannot place a camera.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// The eye is the point looked at.
    #[error("the eye and the target are the same point")]
    EyeIsTarget,
    /// The up direction is zero or parallel to the viewing direction.
    #[error("the up direction is parallel to the viewing direction")]
    UpParallel,
    /// The vertical field of view is not strictly between 0 and 180 degrees.
    #[error("the field of view must be between 0 and 180 degrees, got {0}")]
    Fov(f32),
    /// A coordinate is not a finite number.
    #[error("a camera coordinate is not a finite number")]
    NotFinite,
}

/// The vertical field of view (degrees) of the camera `linedraw lines` extracts from: only its
/// eye and axis matter to the lines (the image is 1x1 pixel).
pub const LINES_FOV_Y_DEG: f32 = 60.0;

impl Camera {
    /// rtsc's default view of a mesh whose smallest enclosing sphere has `center` and
    /// `radius`: eye at center + (0, 0, 5 radius), looking at the center, +y up, rtsc's field
    /// of view.
    pub fn rtsc_default(center: Vec3, radius: f32, width: u32, height: u32) -> Self {
        Camera {
            eye: Camera::rtsc_eye(center, radius),
            target: center,
            up: Vec3::Y,
            projection: Projection::Perspective {
                fov_y_deg: fit_fov_y_deg(width, height),
            },
            width,
            height,
        }
    }

    /// rtsc's default eye for a bounding sphere: [`crate::params::RTSC_EYE_DISTANCE_RADII`]
    /// radii from `center` along +z (object space).
    pub fn rtsc_eye(center: Vec3, radius: f32) -> Vec3 {
        center + Vec3::new(0.0, 0.0, crate::params::RTSC_EYE_DISTANCE_RADII * radius)
    }

    /// A camera at `eye` looking at `target` (object space) with `up` as the image's up, a
    /// vertical field of view of `fov_y_deg` degrees and an image of `width` x `height`
    /// pixels; `ortho` makes it orthographic, spanning what the perspective view spans at the
    /// target (height 2 d tan(fov / 2), d the eye's distance from the target). The one
    /// camera rule of `linedraw render`, `linedraw batch` and the Python package.
    ///
    /// Errors, checked in this order: a non-finite coordinate ([`CameraError::NotFinite`]), the
    /// eye at the target, `up` zero or along the view, a field of view outside (0, 180) or NaN.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y_deg: f32,
        ortho: bool,
        (width, height): (u32, u32),
    ) -> Result<Camera, CameraError> {
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return Err(CameraError::NotFinite);
        }
        if eye.distance(target) <= 0.0 {
            return Err(CameraError::EyeIsTarget);
        }
        if up.cross(target - eye).length_squared() == 0.0 {
            return Err(CameraError::UpParallel);
        }
        if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
            return Err(CameraError::Fov(fov_y_deg));
        }
        let projection = if ortho {
            Projection::Orthographic {
                height: 2.0 * eye.distance(target) * (0.5 * fov_y_deg.to_radians()).tan(),
            }
        } else {
            Projection::Perspective { fov_y_deg }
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

    /// The orthonormal camera frame (right, up, forward), object space. Forward points from
    /// the eye to the target.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let f = (self.target - self.eye).normalize_or(Vec3::NEG_Z);
        let mut r = f.cross(self.up);
        if r.length_squared() < 1e-12 {
            r = f.any_orthonormal_vector();
        }
        let r = r.normalize();
        let u = r.cross(f);
        (r, u, f)
    }

    /// What the per-view fields see of this camera.
    pub fn viewpoint(&self) -> Viewpoint {
        match self.projection {
            Projection::Perspective { .. } => Viewpoint::Eye(self.eye),
            Projection::Orthographic { .. } => {
                let (_, _, f) = self.basis();
                Viewpoint::Direction(-f)
            }
        }
    }

    /// A projector with the frame precomputed, for projecting many points.
    pub fn projector(&self) -> Projector {
        let (right, up, forward) = self.basis();
        let h = self.height.max(1) as f32;
        let (scale, perspective) = match self.projection {
            Projection::Perspective { fov_y_deg } => {
                let t = (0.5 * fov_y_deg.clamp(1e-3, 179.0).to_radians()).tan();
                (0.5 * h / t, true)
            }
            Projection::Orthographic { height } => (h / height.max(f32::MIN_POSITIVE), false),
        };
        Projector {
            eye: self.eye,
            right,
            up,
            forward,
            scale,
            perspective,
            center: Vec2::new(0.5 * self.width as f32, 0.5 * h),
        }
    }
}

/// Maps object-space points to image pixels and depth (see the module docs for the frame).
#[derive(Clone, Copy, Debug)]
pub struct Projector {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    scale: f32,
    perspective: bool,
    center: Vec2,
}

impl Projector {
    /// Eye-space coordinates (x right, y up, z = depth along the view axis).
    #[inline]
    pub fn to_eye(&self, p: Vec3) -> Vec3 {
        let d = p - self.eye;
        Vec3::new(d.dot(self.right), d.dot(self.up), d.dot(self.forward))
    }

    /// Pixel position (x, y) and depth of object-space point `p`. Points at or behind the eye
    /// of a perspective camera give non-finite or meaningless x, y; check depth > 0 first.
    #[inline]
    pub fn project(&self, p: Vec3) -> Vec3 {
        let e = self.to_eye(p);
        let s = if self.perspective {
            self.scale / e.z
        } else {
            self.scale
        };
        Vec3::new(self.center.x + e.x * s, self.center.y - e.y * s, e.z)
    }

    /// The object-space point that projects to pixel (x, y) at depth z: the inverse of
    /// [`Projector::project`].
    #[inline]
    pub fn unproject(&self, q: Vec3) -> Vec3 {
        let s = if self.perspective {
            q.z / self.scale
        } else {
            1.0 / self.scale
        };
        let (ex, ey) = ((q.x - self.center.x) * s, -(q.y - self.center.y) * s);
        self.eye + self.right * ex + self.up * ey + self.forward * q.z
    }

    /// True for perspective projection.
    pub fn is_perspective(&self) -> bool {
        self.perspective
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_image_centre_and_up_is_up() {
        let cam = Camera {
            eye: Vec3::new(1.0, 2.0, 10.0),
            target: Vec3::new(1.0, 2.0, 0.0),
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 90.0 },
            width: 200,
            height: 100,
        };
        let pr = cam.projector();
        let c = pr.project(cam.target);
        assert!((c.x - 100.0).abs() < 1e-4 && (c.y - 50.0).abs() < 1e-4);
        assert!((c.z - 10.0).abs() < 1e-5);
        // With a 90 degree field of view a point at height = depth sits on the top edge.
        let top = pr.project(Vec3::new(1.0, 12.0, 0.0));
        assert!(top.y.abs() < 1e-3, "{top}");
        let right = pr.project(Vec3::new(2.0, 2.0, 0.0));
        assert!(right.x > 100.0);
        // unproject inverts project.
        let p = Vec3::new(1.7, -0.4, 2.5);
        assert!((pr.unproject(pr.project(p)) - p).length() < 1e-5);
    }

    #[test]
    fn orthographic_scale_and_direction() {
        let cam = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Orthographic { height: 2.0 },
            width: 100,
            height: 100,
        };
        let pr = cam.projector();
        let p = pr.project(Vec3::new(0.0, 1.0, -3.0));
        assert!(p.y.abs() < 1e-4 && (p.z - 8.0).abs() < 1e-5);
        assert_eq!(cam.viewpoint(), Viewpoint::Direction(Vec3::Z));
    }

    #[test]
    fn fitted_field_of_view_holds_the_sphere() {
        // The old constant (asin 0.2) at rtsc's 5 radii, to the bit.
        let old = 2.0 * (1.05 * (0.2f32.asin()).tan() / 1.0).atan().to_degrees();
        assert_eq!(fit_fov_y_deg(1440, 900), old);
        // From d radii a unit sphere's silhouette spans asin(1/d) off the axis: the fitted
        // half angle's tangent is 5% above tan(asin(1/d)) on the tighter side.
        for d in [1.5f32, 3.0, 10.0] {
            let half = 0.5 * fit_fov_y_deg_at(900, 1440, d).to_radians();
            let want = 1.05 * (1.0 / d).asin().tan() * 1440.0 / 900.0;
            assert!((half.tan() - want).abs() < 1e-5 * want, "{d}");
        }
    }

    #[test]
    fn rtsc_field_of_view() {
        // 0.35 * 900 / hypot(1440, 900) = 0.18549...
        let f = rtsc_fov_y_deg(1440, 900);
        assert!(
            (f - 2.0 * 0.185_493_f32.atan().to_degrees()).abs() < 1e-3,
            "{f}"
        );
    }

    #[test]
    fn look_at_checks_in_order_and_spans_the_perspective_view_when_orthographic() {
        let (e, t, up) = (Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y);
        let cam = Camera::look_at(e, t, up, 30.0, true, (640, 480)).unwrap();
        // Orthographic height = 2 d tan(fov / 2) with d = 4.
        let Projection::Orthographic { height } = cam.projection else {
            panic!("{cam:?}")
        };
        assert!((height - 8.0 * 15f32.to_radians().tan()).abs() < 1e-6);
        let p = Camera::look_at(e, t, up, 30.0, false, (640, 480)).unwrap();
        assert_eq!(p.projection, Projection::Perspective { fov_y_deg: 30.0 });
        assert_eq!(
            (p.width, p.height, p.eye, p.target, p.up),
            (640, 480, e, t, up)
        );
        let err = |e, t, up, fov| Camera::look_at(e, t, up, fov, false, (1, 1)).unwrap_err();
        let nan = Vec3::new(f32::NAN, 0.0, 0.0);
        assert_eq!(err(nan, t, up, 30.0), CameraError::NotFinite);
        assert_eq!(err(t, t, Vec3::X, 400.0), CameraError::EyeIsTarget);
        assert_eq!(err(e, t, Vec3::Z, 400.0), CameraError::UpParallel);
        assert_eq!(err(e, t, Vec3::ZERO, 30.0), CameraError::UpParallel);
        assert_eq!(err(e, t, up, 180.0), CameraError::Fov(180.0));
        assert!(matches!(err(e, t, up, f32::NAN), CameraError::Fov(f) if f.is_nan()));
        assert_eq!(Camera::rtsc_eye(Vec3::X, 2.0), Vec3::new(1.0, 0.0, 10.0));
    }
}
