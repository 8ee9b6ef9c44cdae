//! What the side panel controls: line types, thresholds, hidden lines, shading and style, and
//! how they become the parameters of the per-view fields, the extraction and the drawing.

use glam::Vec3;
use linedraw_core::extract::ExtractParams;
use linedraw_core::extract::features::FeatureParams;
use linedraw_core::lines::{LineSet, LineType};
use linedraw_core::raster::{DrawOptions, HiddenLines, LineStyle, Shading, Style};
use linedraw_core::view::FieldParams;
use linedraw_core::{Camera, Light, ParamError, View};

/// The base shadings the panel offers, with their names, in the order the `M` key cycles.
pub const SHADINGS: &[(Shading, &str)] = &[
    (Shading::None, "none"),
    (Shading::Gray, "Lambertian"),
    (Shading::Toon, "toon"),
    (Shading::Gooch, "Gooch"),
];

/// The hidden-line modes, with their names, in the order the `H` key cycles.
pub const HIDDEN: [(HiddenLines, &str); 3] = [
    (HiddenLines::None, "none"),
    (HiddenLines::Dashed, "dashed"),
    (HiddenLines::Show, "show"),
];

/// Most isophote or topographic levels the panel's sliders offer (the core accepts up to
/// [`linedraw_core::params::MAX_LEVELS`]).
pub const MAX_LEVELS: u32 = 100;

/// Everything the side panel sets. Defaults are `linedraw render`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The line types drawn.
    pub lines: LineSet,
    /// Suggestive-contour threshold (rtsc's, dimensionless).
    pub sug_thresh: f32,
    /// Suggestive-contour fade (0: off).
    pub fade: f32,
    /// The paper's θc, degrees.
    pub theta_c: f32,
    /// The paper's t_d (0: off).
    pub td: f32,
    /// Level of detail: t_d scaled by (d / 5r)² ([`FieldParams::td_at`]).
    pub lod: bool,
    /// The curvature lines' thresholds and levels (rtsc's controls).
    pub features: FeatureParams,
    /// The light of the isophotes (a headlight, as `linedraw render`'s default).
    pub light: Light,
    /// Creases: dihedral angles above this, degrees.
    pub crease_angle: f32,
    /// Hidden parts of lines.
    pub hidden: HiddenLines,
    /// Base mesh under the lines.
    pub shading: Shading,
    /// Widths, colours, background.
    pub style: Style,
}

impl Default for Settings {
    fn default() -> Self {
        let e = ExtractParams::default();
        let f = FieldParams::default();
        Settings {
            lines: e.lines,
            sug_thresh: f.sug_thresh,
            fade: e.fade,
            theta_c: e.theta_c_deg,
            td: f.td,
            lod: f.lod,
            features: e.features,
            light: Light::HEADLIGHT,
            crease_angle: e.crease_angle_deg,
            hidden: HiddenLines::None,
            shading: Shading::None,
            style: Style::default(),
        }
    }
}

impl Settings {
    /// Is line type `k` drawn?
    pub fn is_enabled(&self, k: LineType) -> bool {
        self.lines.contains(k)
    }

    /// Turns line type `k` on or off.
    pub fn toggle(&mut self, k: LineType) {
        self.lines.set(k, !self.lines.contains(k));
    }

    /// The field parameters (level of detail applied per view by the core's rule,
    /// [`FieldParams::td_at`], as `linedraw render --lod`).
    pub fn field_params(&self) -> FieldParams {
        FieldParams {
            sug_thresh: self.sug_thresh,
            td: self.td,
            lod: self.lod,
            feature_size: None,
        }
    }

    /// The extraction parameters.
    pub fn extract_params(&self) -> ExtractParams {
        ExtractParams {
            lines: self.lines,
            fade: self.fade,
            theta_c_deg: self.theta_c,
            features: self.features,
            crease_angle_deg: self.crease_angle,
        }
    }

    /// The core's check of every control, the one `linedraw render` and `lines` apply.
    pub fn validate(&self) -> Result<(), ParamError> {
        linedraw_core::params::validate(
            &self.field_params(),
            &self.extract_params(),
            self.light.dir,
        )
    }

    /// The view of `camera` of a model whose bounding sphere is centred at `center`, with the
    /// panel's light: what the per-view fields and the extraction see, as `linedraw render`
    /// builds it from the same camera.
    pub fn view(&self, camera: &Camera, center: Vec3) -> View {
        View::from_camera(camera, center, self.light)
    }

    /// The drawing options.
    pub fn draw_options(&self) -> DrawOptions {
        DrawOptions {
            hidden: self.hidden,
            shading: self.shading,
            style: self.style,
            ..DrawOptions::default()
        }
    }

    /// The style of line type `k`, to edit.
    pub fn line_style_mut(&mut self, k: LineType) -> &mut LineStyle {
        self.style.for_kind_mut(k)
    }

    /// Next hidden-line mode (none, dashed, show, none, ...).
    pub fn cycle_hidden(&mut self) {
        let i = HIDDEN.iter().position(|h| h.0 == self.hidden).unwrap_or(0);
        self.hidden = HIDDEN[(i + 1) % HIDDEN.len()].0;
    }

    /// Next base shading, in [`SHADINGS`] order.
    pub fn cycle_shading(&mut self) {
        let i = SHADINGS
            .iter()
            .position(|s| s.0 == self.shading)
            .unwrap_or(0);
        self.shading = SHADINGS[(i + 1) % SHADINGS.len()].0;
    }
}

/// Name of a shading for the panel.
pub fn shading_name(s: Shading) -> &'static str {
    SHADINGS.iter().find(|x| x.0 == s).map_or("?", |x| x.1)
}

/// Name of a hidden-line mode for the panel.
pub fn hidden_name(h: HiddenLines) -> &'static str {
    HIDDEN.iter().find(|x| x.0 == h).map_or("?", |x| x.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_render_commands() {
        let s = Settings::default();
        assert_eq!(s.extract_params(), ExtractParams::default());
        assert_eq!(s.field_params(), FieldParams::default());
        assert_eq!(s.draw_options(), DrawOptions::default());
    }

    #[test]
    fn toggles_reach_the_extraction_for_every_type() {
        for k in LineType::ALL {
            let mut s = Settings::default();
            let before = s.extract_params();
            s.toggle(k);
            assert_ne!(s.extract_params(), before, "{k:?}");
            assert_eq!(s.extract_params().lines.contains(k), s.is_enabled(k));
            s.toggle(k);
            assert_eq!(s.extract_params(), before);
        }
    }

    #[test]
    fn line_controls_reach_the_extraction_and_are_validated_as_the_cli_does() {
        let s = Settings {
            crease_angle: 45.0,
            features: FeatureParams {
                niso: 7,
                topo_offset: 0.25,
                ..FeatureParams::default()
            },
            ..Settings::default()
        };
        let e = s.extract_params();
        assert_eq!(e.crease_angle_deg, 45.0);
        assert_eq!(e.features.niso, 7);
        assert_eq!(e.features.topo_offset, 0.25);
        assert_eq!(e.features.ntopo, FeatureParams::default().ntopo);
        assert_eq!(s.validate(), Ok(()));
        // Out of range: refused with the parameter named, as `linedraw render` refuses it.
        let bad = |s: Settings| match s.validate() {
            Err(ParamError::OutOfRange { name, .. }) => name,
            Ok(()) => "ok",
        };
        let theta = |t| Settings {
            theta_c: t,
            ..Settings::default()
        };
        assert_eq!(bad(theta(90.0)), "theta_c");
        assert_eq!(bad(theta(89.0)), "ok");
        let mut neg = Settings::default();
        neg.features.rv_thresh = -1.0;
        assert_eq!(bad(neg), "rv_thresh");
    }

    #[test]
    fn lod_reaches_the_field_parameters() {
        let s = Settings {
            lod: true,
            ..Settings::default()
        };
        assert!(s.field_params().lod);
        assert!(!Settings::default().field_params().lod);
    }

    #[test]
    fn the_view_follows_the_camera_axis_after_a_pan() {
        // A panned camera looks at a point off the centre: topographic depth and the
        // headlight follow the camera's axis, not the direction from the centre to the eye.
        let s = Settings::default();
        let cam = Camera {
            eye: Vec3::new(1.0, 0.0, 5.0),
            target: Vec3::new(1.0, 0.0, 0.0),
            ..Camera::rtsc_default(Vec3::ZERO, 1.0, 64, 64)
        };
        let v = s.view(&cam, Vec3::ZERO);
        assert!((v.axis - Vec3::Z).length() < 1e-6, "{:?}", v.axis);
        assert!((v.light - Vec3::Z).length() < 1e-6, "{:?}", v.light);
        assert!((v.distance - 26f32.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn cycles_visit_every_mode() {
        let mut s = Settings::default();
        let mut seen = vec![s.shading];
        for _ in 1..SHADINGS.len() {
            s.cycle_shading();
            seen.push(s.shading);
        }
        assert_eq!(seen, SHADINGS.iter().map(|x| x.0).collect::<Vec<_>>());
        s.cycle_shading();
        assert_eq!(s.shading, Shading::None);
        s.cycle_hidden();
        assert_eq!(s.hidden, HiddenLines::Dashed);
    }

    #[test]
    fn line_style_edits_reach_the_drawing() {
        for k in LineType::ALL {
            let mut s = Settings::default();
            s.line_style_mut(k).width_px = 7.0;
            assert_eq!(s.draw_options().style.for_kind(k).width_px, 7.0);
        }
    }
}
