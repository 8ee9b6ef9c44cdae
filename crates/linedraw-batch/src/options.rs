//! The settings of a batch ([`Settings`]): every option of `linedraw render` and `lines`, the
//! image size, the view set and the output formats, settable by name with values written as on
//! the command line ([`Settings::set`]), validated by the core's rules plus the batch's own
//! ([`Settings::validate`]), and fingerprinted for resuming ([`Settings::fingerprint`]).
//!
//! The command line's value parsers live here too ([`parse_size`], [`parse_vec3`], ...), so
//! that `linedraw`'s flags, [`Settings::set`] and the Python keywords read a value alike.

use glam::Vec3;
use linedraw_core::export::{VectorSettings, Visibility};
use linedraw_core::params::{self, RTSC_EYE_DISTANCE_RADII};
use linedraw_core::raster::{DrawOptions, HiddenLines, Shading};
use linedraw_core::{ExtractParams, FieldParams, Light, LightFrame, LineSet, LineType, ParamError};

/// Largest image side, pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Most views of one model.
pub const MAX_VIEWS: u32 = 100_000;

/// An output format of a drawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutputFormat {
    /// 8-bit RGB PNG (depth-buffer visibility), as `linedraw render`.
    Png,
    /// Layered SVG, as `linedraw render`.
    Svg,
    /// One-page PDF, as `linedraw render`.
    Pdf,
    /// The view's extracted segments (object space) and camera matrices as a NumPy `.npz`
    /// ([`crate::npz`]).
    Npz,
}

impl OutputFormat {
    /// Every format, in the order files are written and listed.
    pub const ALL: [OutputFormat; 4] = [
        OutputFormat::Png,
        OutputFormat::Svg,
        OutputFormat::Pdf,
        OutputFormat::Npz,
    ];

    /// The file extension, without the dot (also the format's name on the command line).
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::Png => "png",
            OutputFormat::Svg => "svg",
            OutputFormat::Pdf => "pdf",
            OutputFormat::Npz => "npz",
        }
    }

    /// The format named `name` (`png`, `svg`, `pdf`, `npz`, any case).
    pub fn parse(name: &str) -> Option<OutputFormat> {
        let n = name.trim().to_ascii_lowercase();
        OutputFormat::ALL.into_iter().find(|f| f.extension() == n)
    }
}

/// A set of output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Formats(u8);

impl Formats {
    /// No format.
    pub const EMPTY: Formats = Formats(0);
    /// PNG only (the default).
    pub const PNG: Formats = Formats(1);

    /// True if `f` is in the set.
    pub fn contains(self, f: OutputFormat) -> bool {
        self.0 & (1 << f as u8) != 0
    }

    /// The set with `f` added.
    pub fn with(self, f: OutputFormat) -> Formats {
        Formats(self.0 | 1 << f as u8)
    }

    /// The members, in [`OutputFormat::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = OutputFormat> {
        OutputFormat::ALL
            .into_iter()
            .filter(move |&f| self.contains(f))
    }

    /// True if no format is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// The views every model is drawn from (unless a manifest row names its own). Directions are
/// turned into cameras by [`crate::views`], at [`Settings::distance_radii`].
#[derive(Clone, Debug, PartialEq)]
pub enum ViewSet {
    /// `n` directions spread evenly over the sphere ([`crate::views::fibonacci`]).
    Fibonacci(u32),
    /// Every azimuth of `azimuths` equal steps about +y (from +z towards +x) at each elevation
    /// (degrees above the x-z plane) ([`crate::views::grid`]).
    Grid {
        /// Number of azimuths, 360° / `azimuths` apart, starting at 0 (+z).
        azimuths: u32,
        /// Elevations, degrees, in [-90, 90].
        elevations: Vec<f32>,
    },
}

/// Azimuths of a grid made by giving only its elevations.
pub const DEFAULT_GRID_AZIMUTHS: u32 = 8;

/// Everything that decides a batch's drawings. [`Settings::DEFAULT`] are `linedraw render`'s
/// defaults (1440x900 pixels, contours, suggestive contours and boundaries, PNG) with 8
/// Fibonacci views at rtsc's eye distance.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Per-view field controls (`sug_thresh`, `td`, `lod`, `feature_size`).
    pub fields: FieldParams,
    /// Line types and their thresholds.
    pub extract: ExtractParams,
    /// Light of the isophotes.
    pub light: Light,
    /// Hidden parts of lines.
    pub hidden: HiddenLines,
    /// Base mesh under the lines (PNG).
    pub shading: Shading,
    /// Contour width in pixels (other types scaled alike); `None`: the default styles.
    pub contour_width_px: Option<f32>,
    /// SVG and PDF settings.
    pub vector: VectorSettings,
    /// Image width and height, pixels.
    pub size: (u32, u32),
    /// Vertical field of view, degrees; `None`: the bounding sphere fits the image with a 5%
    /// margin seen from the view's own distance
    /// ([`linedraw_core::view::camera::fit_fov_y_deg_at`]).
    pub fov_y_deg: Option<f32>,
    /// Orthographic projection (spanning what the perspective view spans at the target).
    pub ortho: bool,
    /// Files written per drawing.
    pub formats: Formats,
    /// Views of each model (unless its manifest row gives its own).
    pub views: ViewSet,
    /// Eye distance from the bounding-sphere centre, in bounding radii (more than 1), of the
    /// views given as directions.
    pub distance_radii: f32,
    /// Redraw drawings that a previous run finished (not part of the fingerprint).
    pub force: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings::DEFAULT
    }
}

/// A setting could not be set or the settings do not go together.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptionError {
    /// No setting has this name.
    #[error("unknown batch option '{key}' (expected one of: {expected})")]
    UnknownKey {
        /// The name given.
        key: String,
        /// The names there are.
        expected: String,
    },
    /// The value cannot be read as the setting's type.
    #[error("{key}: {message}")]
    BadValue {
        /// The setting's name (with `_`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value outside its range (the core's [`ParamError`], named as the setting).
    #[error(transparent)]
    Param(#[from] ParamError),
}

/// Every key [`Settings::set`] takes, with `_` (a `-` works as well), in the order of the
/// canonical text ([`Settings::canonical_text`]).
pub const KEYS: &[&str] = &[
    "lines",
    "feature_size",
    "sug_thresh",
    "fade",
    "theta_c",
    "td",
    "lod",
    "crease_angle",
    "rv_thresh",
    "ar_thresh",
    "ph_thresh",
    "sh_thresh",
    "niso",
    "ntopo",
    "topo_offset",
    "light",
    "light_frame",
    "hidden",
    "shading",
    "width",
    "visibility",
    "qi",
    "taper",
    "fill",
    "width_mm",
    "page",
    "margin",
    "plotter",
    "merge_tol",
    "min_length",
    "simplify",
    "size",
    "fov",
    "ortho",
    "format",
    "views",
    "azimuths",
    "elevations",
    "distance",
    "force",
];

impl Settings {
    /// The defaults (see [`Settings`]).
    pub const DEFAULT: Settings = Settings {
        fields: FieldParams::DEFAULT,
        extract: ExtractParams::DEFAULT,
        light: Light::HEADLIGHT,
        hidden: HiddenLines::None,
        shading: Shading::None,
        contour_width_px: None,
        vector: VectorSettings::DEFAULT,
        size: (1440, 900),
        fov_y_deg: None,
        ortho: false,
        formats: Formats::PNG,
        views: ViewSet::Fibonacci(8),
        distance_radii: RTSC_EYE_DISTANCE_RADII,
        force: false,
    };

    /// Sets the setting `key` (a flag of `linedraw batch` without its dashes, `-` or `_`
    /// between words: [`KEYS`]) from `value` written as on the command line: `"lines" ->
    /// "c,sc"`, `"size" -> "800x600"`, `"views" -> "8"`, `"light" -> "0,1,1"`, `"qi" ->
    /// "true"` (an empty value also turns a switch on), `"none"` for an optional value left
    /// unset (`feature_size`, `width`, `fill`, `width_mm`, `fov`). Ranges are checked by
    /// [`Settings::validate`], not here.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), OptionError> {
        let key = key.trim().trim_start_matches('-').replace('-', "_");
        let bad = |message: String| OptionError::BadValue {
            key: key.clone(),
            message,
        };
        let v = value.trim();
        let f32v = || parse_f32(v).map_err(bad);
        let u32v = || parse_u32(v).map_err(bad);
        let boolv = || parse_bool(v).map_err(bad);
        let opt = |p: &dyn Fn(&str) -> Result<f32, String>| -> Result<Option<f32>, OptionError> {
            if is_none(v) {
                Ok(None)
            } else {
                p(v).map(Some).map_err(bad)
            }
        };
        let feat = &mut self.extract.features;
        match key.as_str() {
            "lines" => self.extract.lines = parse_line_set(v).map_err(bad)?,
            "feature_size" => self.fields.feature_size = opt(&parse_f32)?,
            "sug_thresh" => self.fields.sug_thresh = f32v()?,
            "fade" => self.extract.fade = f32v()?,
            "theta_c" => self.extract.theta_c_deg = f32v()?,
            "td" => self.fields.td = f32v()?,
            "lod" => self.fields.lod = boolv()?,
            "crease_angle" => self.extract.crease_angle_deg = f32v()?,
            "rv_thresh" => feat.rv_thresh = f32v()?,
            "ar_thresh" => feat.ar_thresh = f32v()?,
            "ph_thresh" => feat.ph_thresh = f32v()?,
            "sh_thresh" => feat.sh_thresh = f32v()?,
            "niso" => feat.niso = u32v()?,
            "ntopo" => feat.ntopo = u32v()?,
            "topo_offset" => feat.topo_offset = f32v()?,
            "light" => self.light.dir = parse_vec3(v).map_err(bad)?,
            "light_frame" => {
                self.light.frame = match v.to_ascii_lowercase().as_str() {
                    "camera" => LightFrame::Camera,
                    "world" => LightFrame::World,
                    _ => return Err(bad(format!("expected camera or world, got '{v}'"))),
                }
            }
            "hidden" => {
                self.hidden = match v.to_ascii_lowercase().as_str() {
                    "none" => HiddenLines::None,
                    "dashed" => HiddenLines::Dashed,
                    "show" => HiddenLines::Show,
                    _ => return Err(bad(format!("expected none, dashed or show, got '{v}'"))),
                }
            }
            "shading" => {
                self.shading = match v.to_ascii_lowercase().as_str() {
                    "none" => Shading::None,
                    "gray" => Shading::Gray,
                    "toon" => Shading::Toon,
                    "gooch" => Shading::Gooch,
                    _ => {
                        return Err(bad(format!(
                            "expected none, gray, toon or gooch, got '{v}'"
                        )));
                    }
                }
            }
            "width" => self.contour_width_px = opt(&parse_f32)?,
            "visibility" => {
                self.vector.visibility = match v.to_ascii_lowercase().as_str() {
                    "exact" => Visibility::Exact,
                    "depth" => Visibility::Depth,
                    _ => return Err(bad(format!("expected exact or depth, got '{v}'"))),
                }
            }
            "qi" => self.vector.qi = boolv()?,
            "taper" => self.vector.taper = boolv()?,
            "fill" => {
                self.vector.fill = if is_none(v) {
                    None
                } else if v.is_empty() {
                    Some(DEFAULT_FILL)
                } else {
                    Some(parse_colour(v).map_err(bad)?)
                }
            }
            "width_mm" => self.vector.width_mm = opt(&parse_f32)?,
            "page" => self.vector.page_mm = parse_page(v).map_err(bad)?,
            "margin" => self.vector.margin_mm = f32v()?,
            "plotter" => self.vector.plotter = boolv()?,
            "merge_tol" => self.vector.merge_tol_px = f32v()?,
            "min_length" => self.vector.min_length_px = f32v()?,
            "simplify" => self.vector.simplify_px = f32v()?,
            "size" => self.size = parse_size(v).map_err(bad)?,
            "fov" => self.fov_y_deg = opt(&parse_f32)?,
            "ortho" => self.ortho = boolv()?,
            "format" | "formats" => self.formats = parse_formats(v).map_err(bad)?,
            "views" => self.views = ViewSet::Fibonacci(u32v()?),
            "azimuths" => {
                let n = u32v()?;
                self.views = match std::mem::replace(&mut self.views, ViewSet::Fibonacci(0)) {
                    ViewSet::Grid { elevations, .. } => ViewSet::Grid {
                        azimuths: n,
                        elevations,
                    },
                    ViewSet::Fibonacci(_) => ViewSet::Grid {
                        azimuths: n,
                        elevations: vec![0.0],
                    },
                }
            }
            "elevations" => {
                let elevations = parse_f32_list(v).map_err(bad)?;
                self.views = match std::mem::replace(&mut self.views, ViewSet::Fibonacci(0)) {
                    ViewSet::Grid { azimuths, .. } => ViewSet::Grid {
                        azimuths,
                        elevations,
                    },
                    ViewSet::Fibonacci(_) => ViewSet::Grid {
                        azimuths: DEFAULT_GRID_AZIMUTHS,
                        elevations,
                    },
                }
            }
            "distance" => self.distance_radii = f32v()?,
            "force" => self.force = boolv()?,
            _ => {
                return Err(OptionError::UnknownKey {
                    key: key.clone(),
                    expected: KEYS.join(", "),
                });
            }
        }
        Ok(())
    }

    /// Checks the settings: the core's rules ([`params::validate`],
    /// [`VectorSettings::validate`], [`DrawOptions::with_contour_width`]) and the batch's:
    /// image sides 1 to [`MAX_IMAGE_SIDE`], a field of view in (0°, 180°), an eye distance of
    /// more than 1 bounding radius, at least one format, 1 to [`MAX_VIEWS`] views with
    /// elevations in [-90°, 90°], and quantitative invisibility only with exact visibility and
    /// without PNG output.
    pub fn validate(&self) -> Result<(), OptionError> {
        params::validate(&self.fields, &self.extract, self.light.dir)?;
        self.vector.validate()?;
        self.draw_options()?;
        let (w, h) = self.size;
        check_size(w, h).map_err(|message| OptionError::BadValue {
            key: "size".into(),
            message,
        })?;
        if let Some(fov) = self.fov_y_deg {
            range(
                fov > 0.0 && fov < 180.0,
                "fov",
                "between 0 and 180 degrees",
                fov,
            )?;
        }
        range(
            self.distance_radii.is_finite() && self.distance_radii > 1.0,
            "distance",
            "more than 1 (bounding radii from the centre: the eye outside the bounding sphere)",
            self.distance_radii,
        )?;
        if self.formats.is_empty() {
            return Err(OptionError::BadValue {
                key: "format".into(),
                message: "no output format (expected some of png, svg, pdf, npz)".into(),
            });
        }
        let views = match &self.views {
            ViewSet::Fibonacci(n) => {
                range(
                    (1..=MAX_VIEWS).contains(n),
                    "views",
                    "between 1 and 100000",
                    n,
                )?;
                *n
            }
            ViewSet::Grid {
                azimuths,
                elevations,
            } => {
                range(
                    (1..=MAX_VIEWS).contains(azimuths),
                    "azimuths",
                    "between 1 and 100000",
                    azimuths,
                )?;
                if elevations.is_empty() {
                    return Err(OptionError::BadValue {
                        key: "elevations".into(),
                        message: "no elevation given".into(),
                    });
                }
                for &e in elevations {
                    range(
                        (-90.0..=90.0).contains(&e),
                        "elevations",
                        "between -90 and 90 degrees",
                        e,
                    )?;
                }
                azimuths.saturating_mul(elevations.len() as u32)
            }
        };
        range(views <= MAX_VIEWS, "views", "at most 100000 in all", views)?;
        if self.vector.qi
            && (self.vector.visibility != Visibility::Exact
                || self.formats.contains(OutputFormat::Png))
        {
            return Err(OptionError::BadValue {
                key: "qi".into(),
                message: "quantitative invisibility needs exact visibility and vector output \
                          (visibility exact, no png among the formats)"
                    .into(),
            });
        }
        Ok(())
    }

    /// The drawing options: `linedraw render`'s defaults with [`Self::hidden`],
    /// [`Self::shading`] and [`Self::contour_width_px`].
    pub fn draw_options(&self) -> Result<DrawOptions, ParamError> {
        let opts = DrawOptions {
            hidden: self.hidden,
            shading: self.shading,
            ..DrawOptions::default()
        };
        match self.contour_width_px {
            Some(w) => opts.with_contour_width(w),
            None => Ok(opts),
        }
    }

    /// Every setting but [`Self::force`] as `key=value` lines in [`KEYS`]' order, each value
    /// written as [`Settings::set`] reads it back (floats in their shortest exact form).
    /// Applying the lines to [`Settings::DEFAULT`] gives these settings again.
    pub fn canonical_text(&self) -> String {
        let mut out = String::new();
        for (k, v) in self.pairs() {
            out.push_str(k);
            out.push('=');
            out.push_str(&v);
            out.push('\n');
        }
        out
    }

    /// The settings as `(key, value)` pairs ([`Self::canonical_text`]'s lines, without
    /// `force`).
    pub fn pairs(&self) -> Vec<(&'static str, String)> {
        let opt = |x: Option<f32>| x.map_or_else(|| "none".to_string(), |v| v.to_string());
        let b = |x: bool| x.to_string();
        let f = &self.fields;
        let e = &self.extract;
        let ft = &e.features;
        let vs = &self.vector;
        let lines: Vec<_> = e.lines.iter().map(LineType::short_name).collect();
        let mut p = vec![
            ("lines", lines.join(",")),
            ("feature_size", opt(f.feature_size)),
            ("sug_thresh", f.sug_thresh.to_string()),
            ("fade", e.fade.to_string()),
            ("theta_c", e.theta_c_deg.to_string()),
            ("td", f.td.to_string()),
            ("lod", b(f.lod)),
            ("crease_angle", e.crease_angle_deg.to_string()),
            ("rv_thresh", ft.rv_thresh.to_string()),
            ("ar_thresh", ft.ar_thresh.to_string()),
            ("ph_thresh", ft.ph_thresh.to_string()),
            ("sh_thresh", ft.sh_thresh.to_string()),
            ("niso", ft.niso.to_string()),
            ("ntopo", ft.ntopo.to_string()),
            ("topo_offset", ft.topo_offset.to_string()),
            ("light", vec3_text(self.light.dir)),
            (
                "light_frame",
                match self.light.frame {
                    LightFrame::Camera => "camera",
                    LightFrame::World => "world",
                }
                .into(),
            ),
            (
                "hidden",
                match self.hidden {
                    HiddenLines::None => "none",
                    HiddenLines::Dashed => "dashed",
                    HiddenLines::Show => "show",
                }
                .into(),
            ),
            (
                "shading",
                match self.shading {
                    Shading::None => "none",
                    Shading::Gray => "gray",
                    Shading::Toon => "toon",
                    Shading::Gooch => "gooch",
                }
                .into(),
            ),
            ("width", opt(self.contour_width_px)),
            (
                "visibility",
                match vs.visibility {
                    Visibility::Exact => "exact",
                    Visibility::Depth => "depth",
                }
                .into(),
            ),
            ("qi", b(vs.qi)),
            ("taper", b(vs.taper)),
            (
                "fill",
                vs.fill.map_or_else(
                    || "none".into(),
                    |c| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]),
                ),
            ),
            ("width_mm", opt(vs.width_mm)),
            ("page", format!("{}x{}", vs.page_mm.0, vs.page_mm.1)),
            ("margin", vs.margin_mm.to_string()),
            ("plotter", b(vs.plotter)),
            ("merge_tol", vs.merge_tol_px.to_string()),
            ("min_length", vs.min_length_px.to_string()),
            ("simplify", vs.simplify_px.to_string()),
            ("size", format!("{}x{}", self.size.0, self.size.1)),
            ("fov", opt(self.fov_y_deg)),
            ("ortho", b(self.ortho)),
            (
                "format",
                self.formats
                    .iter()
                    .map(OutputFormat::extension)
                    .collect::<Vec<_>>()
                    .join(","),
            ),
        ];
        match &self.views {
            ViewSet::Fibonacci(n) => p.push(("views", n.to_string())),
            ViewSet::Grid {
                azimuths,
                elevations,
            } => {
                p.push(("azimuths", azimuths.to_string()));
                let e: Vec<_> = elevations.iter().map(f32::to_string).collect();
                p.push(("elevations", e.join(",")));
            }
        }
        p.push(("distance", self.distance_radii.to_string()));
        p
    }

    /// A fingerprint of everything that decides the drawings (not [`Self::force`]): 16 hex
    /// digits of the FNV-1a 64-bit hash of [`Self::canonical_text`]. A finished drawing is
    /// kept on a rerun only when its row holds the same fingerprint.
    pub fn fingerprint(&self) -> String {
        format!("{:016x}", fnv1a64(self.canonical_text().as_bytes()))
    }
}

/// The colour of a fill given without one (`--fill` alone), as `linedraw render`'s.
pub const DEFAULT_FILL: [u8; 3] = [0xe8, 0xe8, 0xe8];

fn range(
    ok: bool,
    name: &'static str,
    expected: &'static str,
    v: impl ToString,
) -> Result<(), OptionError> {
    if ok {
        Ok(())
    } else {
        Err(OptionError::Param(ParamError::OutOfRange {
            name,
            expected,
            value: v.to_string(),
        }))
    }
}

fn is_none(v: &str) -> bool {
    v.eq_ignore_ascii_case("none")
}

/// FNV-1a, 64 bits: a small stable hash (the same on every platform and Rust version).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn vec3_text(v: Vec3) -> String {
    format!("{},{},{}", v.x, v.y, v.z)
}

/// Parses a number.
pub fn parse_f32(s: &str) -> Result<f32, String> {
    s.trim()
        .parse::<f32>()
        .map_err(|e| format!("'{s}' is not a number ({e})"))
}

/// Parses a whole non-negative number.
pub fn parse_u32(s: &str) -> Result<u32, String> {
    s.trim()
        .parse::<u32>()
        .map_err(|e| format!("'{s}' is not a whole non-negative number ({e})"))
}

/// Parses a switch: true/false, yes/no, on/off, 1/0, or empty (on).
pub fn parse_bool(s: &str) -> Result<bool, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "" | "true" | "yes" | "on" | "1" => Ok(true),
        "false" | "no" | "off" | "0" => Ok(false),
        _ => Err(format!("expected true or false, got '{s}'")),
    }
}

/// Parses comma-separated numbers (`0,30,-30`).
pub fn parse_f32_list(s: &str) -> Result<Vec<f32>, String> {
    s.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(parse_f32)
        .collect()
}

/// Parses `X,Y,Z` (three finite numbers).
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>().map_err(|e| format!("'{t}': {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers X,Y,Z, got '{s}'")),
    }
}

/// Checks an image size: 1 to [`MAX_IMAGE_SIDE`] pixels a side.
pub fn check_size(w: u32, h: u32) -> Result<(), String> {
    let side = 1..=MAX_IMAGE_SIDE;
    if side.contains(&w) && side.contains(&h) {
        Ok(())
    } else {
        Err(format!(
            "size {w}x{h} out of range (1 to {MAX_IMAGE_SIDE} pixels a side)"
        ))
    }
}

/// Parses `WxH` (pixels; checked by [`check_size`]).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH, got '{s}'"))?;
    let parse = |t: &str| t.trim().parse::<u32>().map_err(|e| format!("'{t}': {e}"));
    let (w, h) = (parse(w)?, parse(h)?);
    check_size(w, h)?;
    Ok((w, h))
}

/// Parses a line type's short or long name.
pub fn parse_line_type(s: &str) -> Result<LineType, String> {
    LineType::parse(s.trim()).ok_or_else(|| {
        let names: Vec<_> = LineType::ALL.iter().map(|t| t.short_name()).collect();
        format!(
            "unknown line type '{s}' (expected one of {})",
            names.join(", ")
        )
    })
}

/// Parses comma-separated line types (`c,sc,bdy`).
pub fn parse_line_set(s: &str) -> Result<LineSet, String> {
    s.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(parse_line_type)
        .collect()
}

/// Parses comma-separated output formats (`png,svg,npz`).
pub fn parse_formats(s: &str) -> Result<Formats, String> {
    let mut f = Formats::EMPTY;
    for t in s.split(',').filter(|t| !t.trim().is_empty()) {
        f = f.with(OutputFormat::parse(t).ok_or_else(|| {
            format!(
                "unknown format '{}' (expected png, svg, pdf or npz)",
                t.trim()
            )
        })?);
    }
    Ok(f)
}

/// Parses `#rrggbb` (or `rrggbb`).
pub fn parse_colour(s: &str) -> Result<[u8; 3], String> {
    let h = s.trim().trim_start_matches('#');
    let bad = || format!("expected a colour #rrggbb, got '{s}'");
    if h.len() != 6 || !h.is_ascii() {
        return Err(bad());
    }
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).map_err(|_| bad());
    Ok([c(0)?, c(2)?, c(4)?])
}

/// Parses a page name (A3, A4, A5, letter) or `WxH` in millimetres (10 to 5000 a side).
pub fn parse_page(s: &str) -> Result<(f32, f32), String> {
    let size = match s.trim().to_ascii_lowercase().as_str() {
        "a3" => (297.0, 420.0),
        "a4" => (210.0, 297.0),
        "a5" => (148.0, 210.0),
        "letter" => (215.9, 279.4),
        other => {
            let (w, h) = other
                .split_once('x')
                .ok_or_else(|| format!("unknown page '{s}' (A3, A4, A5, letter or WxH in mm)"))?;
            let parse = |t: &str| t.trim().parse::<f32>().map_err(|e| format!("'{t}': {e}"));
            (parse(w)?, parse(h)?)
        }
    };
    if !(size.0.is_finite()
        && size.1.is_finite()
        && size.0 >= 10.0
        && size.1 >= 10.0
        && size.0 <= 5000.0
        && size.1 <= 5000.0)
    {
        return Err(format!(
            "page {}x{} mm out of range (10 to 5000 mm a side)",
            size.0, size.1
        ));
    }
    Ok(size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_text_sets_back_to_the_same_settings() {
        let mut s = Settings::DEFAULT;
        for (k, v) in [
            ("lines", "c,sc,ridge"),
            ("feature-size", "0.0125"),
            ("sug_thresh", "0.03"),
            ("light", "0.1,-2,3e-3"),
            ("light-frame", "world"),
            ("hidden", "dashed"),
            ("width", "3.5"),
            ("fill", "#102030"),
            ("page", "A3"),
            ("size", "640x480"),
            ("fov", "33.3"),
            ("format", "svg,npz,png"),
            ("azimuths", "12"),
            ("elevations", "-30,0,45.5"),
            ("distance", "7.25"),
        ] {
            s.set(k, v).unwrap();
        }
        let mut back = Settings::DEFAULT;
        for (k, v) in s.pairs() {
            back.set(k, &v).unwrap();
        }
        assert_eq!(back, s);
        assert_eq!(back.fingerprint(), s.fingerprint());
        assert_ne!(s.fingerprint(), Settings::DEFAULT.fingerprint());
        // force does not change what is drawn, so not the fingerprint.
        let mut forced = s.clone();
        forced.set("force", "").unwrap();
        assert!(forced.force);
        assert_eq!(forced.fingerprint(), s.fingerprint());
        assert_eq!(
            s.formats.iter().collect::<Vec<_>>(),
            [OutputFormat::Png, OutputFormat::Svg, OutputFormat::Npz]
        );
    }

    #[test]
    fn defaults_are_render_s() {
        let s = Settings::DEFAULT;
        assert_eq!(s.validate(), Ok(()));
        assert_eq!(s.size, (1440, 900));
        assert_eq!(s.draw_options().unwrap(), DrawOptions::default());
        assert_eq!(s.vector, VectorSettings::DEFAULT);
        assert_eq!(s.distance_radii, RTSC_EYE_DISTANCE_RADII);
    }

    #[test]
    fn bad_values_and_ranges_name_the_setting() {
        let mut s = Settings::DEFAULT;
        let e = s.set("no_such_thing", "1").unwrap_err();
        assert!(matches!(e, OptionError::UnknownKey { .. }), "{e}");
        let e = s.set("size", "800").unwrap_err().to_string();
        assert!(e.starts_with("size:"), "{e}");
        assert!(
            s.set("lines", "c,bogus")
                .unwrap_err()
                .to_string()
                .contains("bogus")
        );
        assert!(
            s.set("format", "png,gif")
                .unwrap_err()
                .to_string()
                .contains("gif")
        );
        let name = |s: &Settings| match s.validate() {
            Err(OptionError::Param(ParamError::OutOfRange { name, .. })) => name.to_string(),
            Err(OptionError::BadValue { key, .. }) => key,
            Err(e) => e.to_string(),
            Ok(()) => "ok".into(),
        };
        let with = |k: &str, v: &str| {
            let mut s = Settings::DEFAULT;
            s.set(k, v).unwrap();
            s
        };
        assert_eq!(name(&with("distance", "1")), "distance");
        assert_eq!(name(&with("distance", "1.01")), "ok");
        assert_eq!(name(&with("sug_thresh", "-1")), "sug_thresh");
        assert_eq!(name(&with("merge_tol", "NaN")), "merge_tol");
        assert_eq!(name(&with("width_mm", "0")), "width_mm");
        assert_eq!(name(&with("width", "0")), "width");
        assert_eq!(name(&with("fov", "180")), "fov");
        assert_eq!(name(&with("views", "0")), "views");
        assert_eq!(name(&with("elevations", "10,95")), "elevations");
        assert_eq!(name(&with("format", "")), "format");
        // qi needs exact visibility and no PNG.
        let mut qi = with("qi", "true");
        assert_eq!(name(&qi), "qi");
        qi.set("format", "svg").unwrap();
        assert_eq!(name(&qi), "ok");
        qi.set("visibility", "depth").unwrap();
        assert_eq!(name(&qi), "qi");
    }
}
