//! What the side panel controls: line types, thresholds, hidden lines, shading and style, and
//! how they become the parameters of the per-view fields, the extraction and the drawing.

use linedraw_core::extract::ExtractParams;
use linedraw_core::extract::features::FeatureParams;
use linedraw_core::lines::{LineSet, LineType};
use linedraw_core::render::{DrawOptions, HiddenLines, LineStyle, Shading, Style};
use linedraw_core::view::{FieldParams, lod_td};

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

/// Most isophote or topographic levels the panel offers.
pub const MAX_LEVELS: u32 = 100;

/// t_d the level of detail starts from when t_d itself is 0 (as `linedraw render --lod`).
pub const LOD_DEFAULT_TD: f32 = 0.02;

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
    /// Level of detail: t_d scaled by (d / 5r)².
    pub lod: bool,
    /// The curvature lines' thresholds and levels (rtsc's controls; a headlight).
    pub features: FeatureParams,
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
            lod: false,
            features: e.features,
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

    /// The field parameters for an eye `eye_distance` from the centre of a model of
    /// bounding radius `radius` (level of detail as `linedraw render --lod`).
    pub fn field_params(&self, eye_distance: f32, radius: f32) -> FieldParams {
        let mut td = self.td.max(0.0);
        if self.lod {
            let base = if td > 0.0 { td } else { LOD_DEFAULT_TD };
            td = lod_td(base, eye_distance, 5.0 * radius);
        }
        FieldParams {
            sug_thresh: self.sug_thresh.max(0.0),
            td,
        }
    }

    /// The extraction parameters.
    pub fn extract_params(&self) -> ExtractParams {
        ExtractParams {
            lines: self.lines,
            fade: self.fade.max(0.0),
            theta_c_deg: self.theta_c.clamp(0.0, 89.9),
            features: FeatureParams {
                rv_thresh: self.features.rv_thresh.max(0.0),
                ar_thresh: self.features.ar_thresh.max(0.0),
                ph_thresh: self.features.ph_thresh.max(0.0),
                sh_thresh: self.features.sh_thresh.max(0.0),
                niso: self.features.niso.min(MAX_LEVELS),
                ntopo: self.features.ntopo.min(MAX_LEVELS),
                ..self.features
            },
            crease_angle_deg: self.crease_angle.clamp(0.0, 180.0),
        }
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
        assert_eq!(s.field_params(5.0, 1.0), FieldParams::default());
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
    fn line_controls_reach_the_extraction_clamped() {
        let s = Settings {
            crease_angle: 45.0,
            features: FeatureParams {
                niso: 1000,
                rv_thresh: -1.0,
                topo_offset: 0.25,
                ..FeatureParams::default()
            },
            ..Settings::default()
        };
        let e = s.extract_params();
        assert_eq!(e.crease_angle_deg, 45.0);
        assert_eq!(e.features.niso, MAX_LEVELS);
        assert_eq!(e.features.rv_thresh, 0.0);
        assert_eq!(e.features.topo_offset, 0.25);
        assert_eq!(e.features.ntopo, FeatureParams::default().ntopo);
    }

    #[test]
    fn lod_scales_td_with_distance_squared() {
        let s = Settings {
            lod: true,
            ..Settings::default()
        };
        assert_eq!(s.field_params(5.0, 1.0).td, LOD_DEFAULT_TD);
        assert!((s.field_params(10.0, 1.0).td - 4.0 * LOD_DEFAULT_TD).abs() < 1e-7);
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
