//! Every control of a line drawing in one place: the named defaults (rtsc's and the paper's),
//! the rule that turns the dimensionless thresholds into object-space ones for a feature size,
//! the level-of-detail rule, and the validation the command line and the viewer share.
//!
//! Thresholds are given as rtsc's sliders give them: dimensionless multiples of a power of the
//! feature size fs ([`crate::prepare::feature_size`]). A curvature (units 1 / length) is compared with
//! `t / fs`, a curvature derivative or a squared curvature (1 / length²) with `t / fs²`.
//! [`FieldThresholds`] and [`ExtractThresholds`] hold the object-space values; both the CPU
//! code and the GPU uniforms are filled from them, so the two paths divide the same numbers in
//! the same order.

use crate::lines::LineSet;

/// rtsc's suggestive-contour threshold `sug_thresh`: keep where tanθ·DwKr > 0.01 / fs².
pub const DEFAULT_SUG_THRESH: f32 = 0.01;
/// rtsc's suggestive-contour fade: alpha = num / (den · 0.03 / fs² + num).
pub const DEFAULT_FADE: f32 = 0.03;
/// The paper's θc (eq. 3), degrees; 0 disables the test.
pub const DEFAULT_THETA_C_DEG: f32 = 0.0;
/// θc must stay below this, degrees (at 90° no point of the surface would pass).
pub const MAX_THETA_C_DEG: f32 = 90.0;
/// The paper's t_d (eq. 5); 0 disables the test.
pub const DEFAULT_TD: f32 = 0.0;
/// The t_d the level of detail starts from when t_d itself is 0.
pub const DEFAULT_LOD_TD: f32 = 0.02;
/// The eye distance, in bounding radii, at which the level of detail applies t_d unscaled:
/// rtsc's default eye distance ([`RTSC_EYE_DISTANCE_RADII`]).
pub const LOD_REFERENCE_RADII: f32 = RTSC_EYE_DISTANCE_RADII;
/// rtsc's default view: the eye this many bounding radii from the centre, on +z.
pub const RTSC_EYE_DISTANCE_RADII: f32 = 5.0;
/// rtsc's `rv_thresh`: ridges and valleys where |curv1| > 0.1 / fs.
pub const DEFAULT_RV_THRESH: f32 = 0.1;
/// rtsc's `ar_thresh`: apparent ridges where q1 > 0.1 / fs².
pub const DEFAULT_AR_THRESH: f32 = 0.1;
/// rtsc's `ph_thresh`: principal highlights where (curv1² − curv2²) n·v > 0.04 / fs².
pub const DEFAULT_PH_THRESH: f32 = 0.04;
/// rtsc's `sh_thresh`: suggestive highlights where −tanθ·DwKr > 0.02 / fs².
pub const DEFAULT_SH_THRESH: f32 = 0.02;
/// rtsc's `niso`: isophote levels.
pub const DEFAULT_NISO: u32 = 20;
/// rtsc's `ntopo`: topographic levels.
pub const DEFAULT_NTOPO: u32 = 20;
/// rtsc's `topo_offset`, in level spacings.
pub const DEFAULT_TOPO_OFFSET: f32 = 0.0;
/// Most isophote or topographic levels accepted.
pub const MAX_LEVELS: u32 = 10_000;
/// Crease threshold, degrees: faces meeting at less than 150° (Freestyle's default, a face
/// angle of 134.43°, is 45.57° here).
pub const DEFAULT_CREASE_ANGLE_DEG: f32 = 30.0;

/// Controls of the per-view fields, dimensionless (multiples of the feature size's powers,
/// as rtsc's sliders are; defaults in [`crate::params`], object-space values by
/// [`FieldThresholds::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldParams {
    /// rtsc's `sug_thresh`: the test is tanθ · DwKr > sug_thresh / fs². Default
    /// [`DEFAULT_SUG_THRESH`].
    pub sug_thresh: f32,
    /// The paper's t_d (eq. 5): keep suggestive contours where sin²θ · DwKr > t_d / fs²;
    /// 0 disables the test (unless `lod` is on). Default [`DEFAULT_TD`].
    pub td: f32,
    /// The paper's level of detail: t_d scaled with the eye's distance ([`Self::td_at`]).
    pub lod: bool,
    /// The feature size fs, object units, in place of the surface's estimate
    /// ([`crate::prepare::Surface::feature_size`]); `None`: the estimate.
    pub feature_size: Option<f32>,
}

impl Default for FieldParams {
    fn default() -> Self {
        FieldParams::DEFAULT
    }
}

impl FieldParams {
    /// rtsc's defaults: [`DEFAULT_SUG_THRESH`], no t_d, no level of detail, the
    /// surface's own feature size.
    pub const DEFAULT: FieldParams = FieldParams {
        sug_thresh: DEFAULT_SUG_THRESH,
        td: DEFAULT_TD,
        lod: false,
        feature_size: None,
    };

    /// The t_d of a view whose eye is `distance` object units from the centre of a bounding
    /// sphere of `radius`: `td`, or with `lod` on [`lod_td`] from `td` (or
    /// [`DEFAULT_LOD_TD`] when `td` is 0) at [`LOD_REFERENCE_RADII`] radii.
    pub fn td_at(&self, distance: f32, radius: f32) -> f32 {
        if !self.lod {
            return self.td;
        }
        let base = if self.td > 0.0 {
            self.td
        } else {
            DEFAULT_LOD_TD
        };
        lod_td(base, distance, LOD_REFERENCE_RADII * radius)
    }
}

/// Which lines to extract and the controls of the suggestive contours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtractParams {
    /// The line types to extract ([`LineSet::DEFAULT`]: occluding contours, suggestive
    /// contours and boundaries).
    pub lines: LineSet,
    /// rtsc's suggestive-contour fade, dimensionless: alpha = num / (den · fade/fs² + num);
    /// rtsc's default 0.03; 0 draws every kept point at full opacity.
    pub fade: f32,
    /// The paper's θc (eq. 3), degrees: keep suggestive contours only where the angle between
    /// n and v exceeds it; 0 disables.
    pub theta_c_deg: f32,
    /// Thresholds and levels of the curvature-based lines ([`crate::extract::features`]).
    pub features: FeatureParams,
    /// Crease threshold, degrees: a mesh edge is a crease when the angle between its two face
    /// normals exceeds it (0 flat; see [`crate::prepare::edges`]). Default
    /// [`DEFAULT_CREASE_ANGLE_DEG`].
    pub crease_angle_deg: f32,
}

impl ExtractParams {
    /// The crease threshold in radians as the extraction compares it (the angle clamped to
    /// [0°, 180°]; NaN counts as 180°, no creases).
    pub fn crease_threshold(&self) -> f32 {
        let d = if self.crease_angle_deg.is_nan() {
            180.0
        } else {
            self.crease_angle_deg.clamp(0.0, 180.0)
        };
        d.to_radians()
    }
}

impl Default for ExtractParams {
    fn default() -> Self {
        ExtractParams::DEFAULT
    }
}

impl ExtractParams {
    /// rtsc's default lines and controls ([`crate::params`]).
    pub const DEFAULT: ExtractParams = ExtractParams {
        lines: LineSet::DEFAULT,
        fade: DEFAULT_FADE,
        theta_c_deg: DEFAULT_THETA_C_DEG,
        features: FeatureParams::DEFAULT,
        crease_angle_deg: DEFAULT_CREASE_ANGLE_DEG,
    };
}

/// Controls of the curvature-based lines, with rtsc's names and defaults. Thresholds are
/// dimensionless: multiples of the feature size's powers, as rtsc's sliders are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureParams {
    /// rtsc's `rv_thresh`: ridges and valleys are drawn where |curv1| > rv_thresh / fs and fade
    /// as k / (k + thresh) above it. Default 0.1.
    pub rv_thresh: f32,
    /// rtsc's `ar_thresh`: apparent ridges where q1 > ar_thresh / fs². Default 0.1.
    pub ar_thresh: f32,
    /// rtsc's `ph_thresh`: principal highlights where (curv1² - curv2²) n·v > ph_thresh / fs².
    /// Default 0.04.
    pub ph_thresh: f32,
    /// rtsc's `sh_thresh`: suggestive highlights where -tanθ·DwKr > sh_thresh / fs². Default
    /// 0.02.
    pub sh_thresh: f32,
    /// rtsc's `niso`: isophotes at n·l = k / niso for k = 0 .. niso-1 and at the negative
    /// levels -k / niso for k = 1 .. niso-1. Default 20.
    pub niso: u32,
    /// rtsc's `ntopo`: topographic lines at `ntopo` levels of depth spaced 2r / ntopo apart
    /// across the bounding sphere (radius r). Default 20.
    pub ntopo: u32,
    /// rtsc's `topo_offset`: shifts the topographic levels by this fraction of their spacing.
    /// Default 0.
    pub topo_offset: f32,
}

impl Default for FeatureParams {
    fn default() -> Self {
        FeatureParams::DEFAULT
    }
}

impl FeatureParams {
    /// rtsc's defaults ([`crate::params`]).
    pub const DEFAULT: FeatureParams = FeatureParams {
        rv_thresh: DEFAULT_RV_THRESH,
        ar_thresh: DEFAULT_AR_THRESH,
        ph_thresh: DEFAULT_PH_THRESH,
        sh_thresh: DEFAULT_SH_THRESH,
        niso: DEFAULT_NISO,
        ntopo: DEFAULT_NTOPO,
        topo_offset: DEFAULT_TOPO_OFFSET,
    };
}

/// `t / fs`: a threshold on a curvature (1 / object units).
#[inline]
pub fn per_fs(t: f32, fs: f32) -> f32 {
    t / fs
}

/// `t / fs²`: a threshold on a curvature derivative or a squared curvature (1 / object
/// units²).
#[inline]
pub fn per_fs2(t: f32, fs: f32) -> f32 {
    t / (fs * fs)
}

/// A fade in object units (`fade / fs²`), 0 when fading is off (`fade` ≤ 0).
#[inline]
pub fn fade_per_fs2(fade: f32, fs: f32) -> f32 {
    if fade > 0.0 { per_fs2(fade, fs) } else { 0.0 }
}

/// The paper's level of detail (section 3.3), our formula: t_d grows with the square of the
/// eye's distance `d` from the model, `t_d(d) = t_d0 · (d / d_ref)²`, `d_ref` the distance at
/// which `t_d0` applies ([`LOD_REFERENCE_RADII`] bounding radii). DwKr has units of
/// 1/length², and an object-space length shrinks on screen as 1/d, so this keeps the
/// threshold constant in screen-space terms: a feature too small to see is dropped. Because
/// the test field is continuous over the surface, a larger t_d shortens lines from their ends
/// instead of removing whole lines at once.
pub fn lod_td(td0: f32, d: f32, d_ref: f32) -> f32 {
    if d_ref > 0.0 {
        td0 * (d / d_ref).powi(2)
    } else {
        td0
    }
}

/// The object-space thresholds of the per-view fields (DESIGN.md, "Per view").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FieldThresholds {
    /// The feature size they were scaled by, object units.
    pub feature_size: f32,
    /// sug_thresh / fs² (1 / object units²).
    pub scthresh: f32,
    /// The view's t_d (after the level of detail) / fs²; 0 when the t_d test is off.
    pub tdthresh: f32,
    /// The view's t_d, dimensionless, after the level of detail (0: the test is off).
    pub td: f32,
}

impl FieldThresholds {
    /// The thresholds of `params` for a surface whose own feature-size estimate is
    /// `estimated_fs` (replaced by [`FieldParams::feature_size`] when set), seen from
    /// `distance` object units (the eye's distance from the bounding-sphere centre) with
    /// bounding radius `radius` (for the level of detail).
    pub fn new(params: &FieldParams, estimated_fs: f32, distance: f32, radius: f32) -> Self {
        let fs = params.feature_size.unwrap_or(estimated_fs);
        let td = params.td_at(distance, radius);
        FieldThresholds {
            feature_size: fs,
            scthresh: per_fs2(params.sug_thresh, fs),
            tdthresh: per_fs2(td, fs),
            td,
        }
    }
}

/// The object-space thresholds of the extraction, for the feature size the view's fields
/// were computed with.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExtractThresholds {
    /// Suggestive contour (and suggestive highlight) fade / fs²; 0: no fade.
    pub fade: f32,
    /// cos θc when the θc test is on.
    pub cos_theta_c: Option<f32>,
    /// rv_thresh / fs (ridges, valleys).
    pub rv: f32,
    /// ar_thresh / fs² (apparent ridges).
    pub ar: f32,
    /// ph_thresh / fs² (principal highlights).
    pub ph: f32,
    /// sh_thresh / fs² (suggestive highlights).
    pub sh: f32,
}

impl ExtractThresholds {
    /// The thresholds of `params` for the feature size `fs` (object units).
    pub fn new(params: &ExtractParams, fs: f32) -> Self {
        let f = &params.features;
        ExtractThresholds {
            fade: fade_per_fs2(params.fade, fs),
            cos_theta_c: (params.theta_c_deg > 0.0).then(|| params.theta_c_deg.to_radians().cos()),
            rv: per_fs(f.rv_thresh, fs),
            ar: per_fs2(f.ar_thresh, fs),
            ph: per_fs2(f.ph_thresh, fs),
            sh: per_fs2(f.sh_thresh, fs),
        }
    }
}

/// A parameter outside its range. Names are the parameters' (`sug_thresh`, `theta_c`, ...);
/// the command line prints them as its flags (`--sug-thresh`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A value outside its range; `expected` says what the range is.
    #[error("{name} must be {expected}, got {value}")]
    OutOfRange {
        /// The parameter's name.
        name: &'static str,
        /// What it must be ("a non-negative number", ...).
        expected: &'static str,
        /// The value given, printed.
        value: String,
    },
}

/// `Ok` if `ok`, else [`ParamError::OutOfRange`] for `name` (the one way a range check is
/// reported).
pub(crate) fn check(
    ok: bool,
    name: &'static str,
    expected: &'static str,
    value: impl ToString,
) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            name,
            expected,
            value: value.to_string(),
        })
    }
}

/// Checks every control of a drawing: the one validation of `linedraw render`/`lines` and the
/// viewer. `light` is the light direction as given (any frame; it must not be zero).
pub fn validate(
    fields: &FieldParams,
    extract: &ExtractParams,
    light: glam::Vec3,
) -> Result<(), ParamError> {
    if let Some(fs) = fields.feature_size {
        check(
            fs.is_finite() && fs > 0.0,
            "feature_size",
            "a positive number",
            fs,
        )?;
    }
    let f = &extract.features;
    for (name, v) in [
        ("sug_thresh", fields.sug_thresh),
        ("fade", extract.fade),
        ("td", fields.td),
        ("theta_c", extract.theta_c_deg),
        ("rv_thresh", f.rv_thresh),
        ("ar_thresh", f.ar_thresh),
        ("ph_thresh", f.ph_thresh),
        ("sh_thresh", f.sh_thresh),
    ] {
        check(v.is_finite() && v >= 0.0, name, "a non-negative number", v)?;
    }
    check(
        extract.theta_c_deg < MAX_THETA_C_DEG,
        "theta_c",
        "below 90 degrees",
        extract.theta_c_deg,
    )?;
    for (name, n) in [("niso", f.niso), ("ntopo", f.ntopo)] {
        check(
            (1..=MAX_LEVELS).contains(&n),
            name,
            "between 1 and 10000",
            n,
        )?;
    }
    check(
        f.topo_offset.is_finite(),
        "topo_offset",
        "a finite number",
        f.topo_offset,
    )?;
    check(
        light.is_finite() && light.length_squared() > 0.0,
        "light",
        "a finite non-zero vector",
        light,
    )?;
    check(
        (0.0..=180.0).contains(&extract.crease_angle_deg),
        "crease_angle",
        "between 0 and 180 degrees",
        extract.crease_angle_deg,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn thresholds_scale_by_the_feature_size_powers() {
        let fp = FieldParams {
            sug_thresh: 0.02,
            td: 0.5,
            ..FieldParams::default()
        };
        let t = FieldThresholds::new(&fp, 0.1, 1.0, 1.0);
        assert_eq!(t.feature_size, 0.1);
        assert!((t.scthresh - 2.0).abs() < 1e-5);
        assert!((t.tdthresh - 50.0).abs() < 1e-3);
        // The override wins over the estimate.
        let o = FieldThresholds::new(
            &FieldParams {
                feature_size: Some(0.5),
                ..fp
            },
            0.1,
            1.0,
            1.0,
        );
        assert_eq!(o.feature_size, 0.5);
        assert!((o.scthresh - 0.08).abs() < 1e-7);
        let e = ExtractThresholds::new(&ExtractParams::default(), 0.5);
        assert!((e.fade - 0.12).abs() < 1e-7);
        assert!((e.rv - 0.2).abs() < 1e-7);
        assert!((e.ar - 0.4).abs() < 1e-7);
        assert!((e.ph - 0.16).abs() < 1e-7);
        assert!((e.sh - 0.08).abs() < 1e-7);
        assert_eq!(e.cos_theta_c, None);
        let off = ExtractThresholds::new(
            &ExtractParams {
                fade: 0.0,
                theta_c_deg: 60.0,
                ..ExtractParams::default()
            },
            0.5,
        );
        assert_eq!(off.fade, 0.0);
        assert!((off.cos_theta_c.unwrap() - 0.5).abs() < 1e-6);
    }

    #[test]
    fn lod_scales_td_with_distance_squared_from_the_reference() {
        let lod = FieldParams {
            lod: true,
            ..FieldParams::default()
        };
        let r = 2.0;
        let d_ref = LOD_REFERENCE_RADII * r;
        assert_eq!(lod.td_at(d_ref, r), DEFAULT_LOD_TD);
        assert!((lod.td_at(2.0 * d_ref, r) - 4.0 * DEFAULT_LOD_TD).abs() < 1e-7);
        let given = FieldParams { td: 0.1, ..lod };
        assert!((given.td_at(0.5 * d_ref, r) - 0.025).abs() < 1e-7);
        // Without LOD, t_d is what was given, at any distance.
        assert_eq!(FieldParams::default().td_at(100.0, r), DEFAULT_TD);
    }

    #[test]
    fn validation_names_the_parameter() {
        let (f, e) = (FieldParams::default(), ExtractParams::default());
        assert_eq!(validate(&f, &e, Vec3::Z), Ok(()));
        let bad = |f: FieldParams, e: ExtractParams, l: Vec3| match validate(&f, &e, l) {
            Err(ParamError::OutOfRange { name, .. }) => name,
            Ok(()) => "ok",
        };
        let theta = |t| ExtractParams {
            theta_c_deg: t,
            ..e
        };
        assert_eq!(bad(f, theta(90.0), Vec3::Z), "theta_c");
        assert_eq!(bad(f, theta(89.9), Vec3::Z), "ok");
        assert_eq!(bad(f, theta(f32::NAN), Vec3::Z), "theta_c");
        let neg = FieldParams {
            sug_thresh: -0.01,
            ..f
        };
        assert_eq!(bad(neg, e, Vec3::Z), "sug_thresh");
        let fs0 = FieldParams {
            feature_size: Some(0.0),
            ..f
        };
        assert_eq!(bad(fs0, e, Vec3::Z), "feature_size");
        assert_eq!(bad(f, e, Vec3::ZERO), "light");
        let mut many = e;
        many.features.niso = MAX_LEVELS + 1;
        assert_eq!(bad(f, many, Vec3::Z), "niso");
        let crease = ExtractParams {
            crease_angle_deg: 181.0,
            ..e
        };
        assert_eq!(bad(f, crease, Vec3::Z), "crease_angle");
        let msg = validate(&f, &theta(95.0), Vec3::Z).unwrap_err().to_string();
        assert_eq!(msg, "theta_c must be below 90 degrees, got 95");
    }
}
