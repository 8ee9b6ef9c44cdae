//! The viewer's camera: an orbit around a target point, panned and zoomed, turned into a
//! [`Camera`] for each frame's image size.

use glam::{Quat, Vec3};
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};

/// Radians turned per pixel of drag.
pub const ORBIT_RAD_PER_PX: f32 = 0.01;
/// Radians turned per key press.
pub const ORBIT_RAD_PER_KEY: f32 = 0.1;
/// Distance factor per wheel notch or zoom key press.
pub const ZOOM_STEP: f32 = 1.1;

/// An orbit camera: the eye on a sphere of radius `distance` about `target`, at the rotation
/// `rotation` from rtsc's default view (eye on +z, +y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point orbited and looked at.
    pub target: Vec3,
    /// Eye distance from the target.
    pub distance: f32,
    /// Rotation of the default frame (right +x, up +y, towards the eye +z).
    pub rotation: Quat,
    /// Orthographic instead of perspective projection.
    pub ortho: bool,
    /// The model's bounding-sphere centre and radius (what [`Self::reset`] returns to).
    home: (Vec3, f32),
}

impl OrbitCamera {
    /// rtsc's default view of a model with bounding sphere `center`, `radius`: eye at
    /// center + (0, 0, 5 radius), +y up, perspective.
    pub fn new(center: Vec3, radius: f32) -> OrbitCamera {
        let radius = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            1.0
        };
        OrbitCamera {
            target: center,
            distance: 5.0 * radius,
            rotation: Quat::IDENTITY,
            ortho: false,
            home: (center, radius),
        }
    }

    /// Back to the default view (keeping the projection).
    pub fn reset(&mut self) {
        let ortho = self.ortho;
        *self = OrbitCamera::new(self.home.0, self.home.1);
        self.ortho = ortho;
    }

    /// The model's bounding-sphere radius.
    pub fn radius(&self) -> f32 {
        self.home.1
    }

    /// The model's bounding-sphere centre.
    pub fn center(&self) -> Vec3 {
        self.home.0
    }

    /// (right, up, towards the eye), object space.
    fn frame(&self) -> (Vec3, Vec3, Vec3) {
        (
            self.rotation * Vec3::X,
            self.rotation * Vec3::Y,
            self.rotation * Vec3::Z,
        )
    }

    /// Eye position.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.frame().2
    }

    /// Turns the view by `dx`, `dy` radians: about the camera's up axis (dragging right turns
    /// the model right) and its right axis (dragging down tips the model towards the viewer).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        let (right, up, _) = self.frame();
        let q = Quat::from_axis_angle(up, -dx) * Quat::from_axis_angle(right, -dy);
        self.rotation = (q * self.rotation).normalize();
    }

    /// Moves target and eye in the image plane by `dx`, `dy` pixels of a `width` x `height`
    /// image (the model follows the pointer at the target's depth).
    pub fn pan(&mut self, dx: f32, dy: f32, width: u32, height: u32) {
        let (right, up, _) = self.frame();
        let per_px = self.view_height(width, height) / height.max(1) as f32;
        self.target += (-dx * right + dy * up) * per_px;
    }

    /// Moves the eye `steps` zoom steps closer (negative: further), keeping it between 0.05
    /// and 1000 bounding radii from the target.
    pub fn zoom(&mut self, steps: f32) {
        let r = self.home.1;
        self.distance = (self.distance / ZOOM_STEP.powf(steps)).clamp(0.05 * r, 1000.0 * r);
    }

    /// Object-space height a `width` x `height` image spans at the target (perspective and
    /// orthographic views agree there, so toggling keeps the model's size).
    fn view_height(&self, width: u32, height: u32) -> f32 {
        let fov = fit_fov_y_deg(width.max(1), height.max(1));
        2.0 * self.distance * (0.5 * fov.to_radians()).tan()
    }

    /// The camera for an image of `width` x `height` pixels.
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        let (_, up, _) = self.frame();
        let projection = if self.ortho {
            Projection::Orthographic {
                height: self.view_height(width, height),
            }
        } else {
            Projection::Perspective {
                fov_y_deg: fit_fov_y_deg(width.max(1), height.max(1)),
            }
        };
        Camera {
            eye: self.eye(),
            target: self.target,
            up,
            projection,
            width: width.max(1),
            height: height.max(1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_rtsc_view_and_reset_returns_to_it() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let mut o = OrbitCamera::new(c, 2.0);
        let cam = o.camera(640, 480);
        let rtsc = Camera::rtsc_default(c, 2.0, 640, 480);
        assert!((cam.eye - rtsc.eye).length() < 1e-5);
        assert_eq!(cam.target, rtsc.target);
        assert_eq!(cam.projection, rtsc.projection);
        o.orbit(0.7, -0.3);
        o.pan(30.0, 10.0, 640, 480);
        o.zoom(3.0);
        assert_ne!(o.camera(640, 480).eye, rtsc.eye);
        o.reset();
        assert!((o.camera(640, 480).eye - rtsc.eye).length() < 1e-5);
    }

    #[test]
    fn orbit_keeps_distance_and_turns_the_eye() {
        let mut o = OrbitCamera::new(Vec3::ZERO, 1.0);
        o.orbit(std::f32::consts::FRAC_PI_2, 0.0);
        let e = o.eye();
        assert!((e.length() - 5.0).abs() < 1e-4);
        // Dragging right turns the model right: the eye goes to the model's left (-x).
        assert!(e.x < -4.99, "{e}");
        o.orbit(0.0, 0.5);
        assert!((o.eye().length() - 5.0).abs() < 1e-4);
    }

    #[test]
    fn pan_moves_target_in_image_plane_and_zoom_scales_distance() {
        let mut o = OrbitCamera::new(Vec3::ZERO, 1.0);
        o.pan(100.0, 0.0, 500, 500);
        assert!(o.target.x < 0.0 && o.target.y.abs() < 1e-6 && o.target.z.abs() < 1e-6);
        let p = o.camera(500, 500).projector().project(Vec3::ZERO);
        // The origin moved right on screen, by about the drag.
        assert!((p.x - 350.0).abs() < 2.0, "{p}");
        o.zoom(1.0);
        assert!((o.distance - 5.0 / ZOOM_STEP).abs() < 1e-5);
        o.zoom(-1e6);
        assert_eq!(o.distance, 1000.0);
    }

    #[test]
    fn ortho_toggle_keeps_size_at_the_target() {
        let mut o = OrbitCamera::new(Vec3::ZERO, 1.0);
        let p = o
            .camera(400, 300)
            .projector()
            .project(Vec3::new(0.0, 1.0, 0.0));
        o.ortho = true;
        let q = o
            .camera(400, 300)
            .projector()
            .project(Vec3::new(0.0, 1.0, 0.0));
        assert!((p.y - q.y).abs() < 0.5, "{p} {q}");
    }
}
