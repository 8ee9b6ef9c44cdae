//! Command-line arguments.

use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::Vec3;
use linedraw_core::export::VectorSettings;
use linedraw_core::{LineType, params};
use std::path::PathBuf;

/// Line drawings of triangle meshes: occluding contours, suggestive contours and boundaries,
/// extracted in object space on every CPU core, hidden-line tested, written as SVG or PNG.
///
/// MODEL is a mesh file (.ply, .obj, .off, .stl) or a built-in shape: builtin:swirl (the
/// default of `render` and `view`), builtin:blob, builtin:sphere, builtin:torus.
#[derive(Parser, Debug)]
#[command(
    name = "linedraw",
    version,
    propagate_version = true,
    max_term_width = 100
)]
pub struct Cli {
    /// Worker threads (default: all cores).
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Draw a model (or the built-in shape) to an SVG or PNG file.
    Render(RenderArgs),
    /// Print every extracted object-space segment (no visibility test) as TSV or JSON.
    Lines(LinesArgs),
    /// Print per-vertex normals, principal curvatures and directions and dcurv as TSV.
    Curvature(CurvatureArgs),
    /// Print a model's counts, topology, bounds, feature size and timings.
    Info(InfoArgs),
    /// Time preparation and the per-frame stages over a turning camera.
    Bench(BenchArgs),
    /// Loop-subdivide a model (each level makes four faces of one) and write it as binary PLY.
    Subdivide(SubdivideArgs),
    /// Measure temporal coherence: how much visible line length appears and disappears from
    /// frame to frame along a camera path, with and without fade and level of detail.
    Coherence(CoherenceArgs),
    /// Draw many models from many views (PNG, SVG, PDF, .npz) into a folder, with an
    /// index.jsonl of every drawing's camera, counts, timings and status. Resumable (finished
    /// drawings are kept on a rerun), shardable (--shard K/N), every core busy. Exit code: the
    /// number of failed drawings (at most 100), 101 when the batch cannot start.
    Batch(BatchArgs),
    /// Open the interactive viewer: the live line drawing in a window (eframe, wgpu), drawn on
    /// the GPU or the CPU. See the README's Viewer section for mouse and keys.
    View(ViewArgs),
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// Mesh file or builtin:NAME (default: builtin:swirl).
    pub model: Option<String>,
    /// Where the per-view work runs: auto (the window's GPU when it can run compute shaders,
    /// else the CPU), gpu (an error where it cannot) or cpu.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: Backend,
    /// Screenshot file (PNG). With --frames: saved after N frames, then the viewer exits. F12
    /// saves numbered screenshots next to it (FILE_STEM-1.png, FILE_STEM-2.png, ...).
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Draw N frames with the model loaded, save the screenshot and exit (needs --screenshot).
    #[arg(long, value_name = "N", requires = "screenshot")]
    pub frames: Option<u32>,
    /// Window size in points.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1280x800")]
    pub size: (u32, u32),
}

/// Which lines to draw and their thresholds (dimensionless, in rtsc's units).
#[derive(Args, Debug, Clone)]
pub struct LineArgs {
    /// Line types, comma separated: c (contours), sc (suggestive contours), bdy (boundaries),
    /// crease (edges whose faces meet at more than --crease-angle), material (edges between
    /// faces of different OBJ materials/groups or PLY face groups), isect (where the surface
    /// pierces itself), sil (exterior silhouette: the outline against the background), and
    /// rtsc's ridge, valley, ar (apparent ridges), phr / phv (principal highlights, ridge /
    /// valley), sh (suggestive highlights), k0 (K = 0), h0 (H = 0), dwkr (DwKr =
    /// --sug-thresh), iso (isophotes), topo (topographic lines); long names (apparent-ridge,
    /// isophote, ...) work too.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "c,sc,bdy",
        value_delimiter = ',',
        value_parser = parse_line_type
    )]
    pub lines: Vec<LineType>,
    /// Feature size in object units (default: rtsc's estimate from the curvature).
    #[arg(long, value_name = "V")]
    pub feature_size: Option<f32>,
    /// Suggestive-contour threshold: keep where tanθ·DwKr > V / feature_size².
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_SUG_THRESH)]
    pub sug_thresh: f32,
    /// Suggestive-contour fade: alpha = num / (den·V/fs² + num); 0 disables fading.
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_FADE)]
    pub fade: f32,
    /// The paper's θc in degrees: suggestive contours only where angle(n, v) > θc.
    #[arg(long, value_name = "DEG", default_value_t = params::DEFAULT_THETA_C_DEG)]
    pub theta_c: f32,
    /// The paper's t_d (eq. 5): keep where sin²θ·DwKr > V / feature_size²; 0 disables.
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_TD)]
    pub td: f32,
    /// Crease threshold in degrees: an edge is a crease where the angle between its two face
    /// normals exceeds it (0 = flat; Freestyle's default crease angle of 134.43° between the
    /// faces is 45.57 here).
    #[arg(long, value_name = "DEG", default_value_t = params::DEFAULT_CREASE_ANGLE_DEG)]
    pub crease_angle: f32,
    /// Level of detail: scale t_d by (d / 5r)², d the eye's distance from the bounding-sphere
    /// centre, r its radius (t_d defaults to 0.02 when this is on and --td is 0).
    #[arg(long)]
    pub lod: bool,
    /// Ridges and valleys (rtsc's rv_thresh): draw where |curv1| > V / feature_size, faded
    /// as k / (k + threshold) above it (--fade 0 turns off the fading of every type).
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_RV_THRESH)]
    pub rv_thresh: f32,
    /// Apparent ridges (rtsc's ar_thresh): draw where q1 > V / feature_size², faded likewise.
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_AR_THRESH)]
    pub ar_thresh: f32,
    /// Principal highlights (rtsc's ph_thresh): draw where (curv1² - curv2²)·n·v >
    /// V / feature_size², faded likewise.
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_PH_THRESH)]
    pub ph_thresh: f32,
    /// Suggestive highlights (rtsc's sh_thresh): keep where -tanθ·DwKr > V / feature_size²,
    /// faded as suggestive contours are (--fade).
    #[arg(long, value_name = "V", default_value_t = params::DEFAULT_SH_THRESH)]
    pub sh_thresh: f32,
    /// Isophotes (rtsc's niso): lines of n·l = k/N for k = 0..N-1 and of n·l = -k/N for
    /// k = 1..N-1.
    #[arg(long, value_name = "N", default_value_t = params::DEFAULT_NISO)]
    pub niso: u32,
    /// Direction towards the light of the isophotes (need not be unit length), in the frame
    /// --light-frame names; the default is a headlight.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,0,1")]
    pub light: Vec3,
    /// Frame of --light: camera (x right, y up, z towards the viewer, as rtsc's light widget)
    /// or world (object space).
    #[arg(long, value_enum, default_value = "camera")]
    pub light_frame: LightFrame,
    /// Topographic lines (rtsc's ntopo): N levels of depth along the camera axis, 2r/N apart
    /// across the bounding sphere (radius r).
    #[arg(long, value_name = "N", default_value_t = params::DEFAULT_NTOPO)]
    pub ntopo: u32,
    /// Topographic lines (rtsc's topo_offset): shift the levels by V spacings (towards the
    /// viewer for V > 0).
    #[arg(
        long,
        value_name = "V",
        default_value_t = params::DEFAULT_TOPO_OFFSET,
        allow_hyphen_values = true
    )]
    pub topo_offset: f32,
}

/// The frame a light direction is given in.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum LightFrame {
    /// The camera's: x right, y up, z from the looked-at point towards the eye.
    Camera,
    /// Object space.
    World,
}

/// Where the camera is.
#[derive(Args, Debug, Clone)]
pub struct CameraArgs {
    /// Eye position (default: bounding-sphere centre + (0, 0, 5r), as rtsc).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point looked at (default: the bounding-sphere centre).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up direction of the image.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: Vec3,
    /// Vertical field of view in degrees (default: the bounding sphere fits with a 5% margin).
    #[arg(long, value_name = "DEG")]
    pub fov: Option<f32>,
    /// Orthographic projection (the image spans what the perspective view spans at the target).
    #[arg(long)]
    pub ortho: bool,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Mesh file or builtin:NAME (default: builtin:swirl).
    pub model: Option<String>,
    /// Output file, .svg, .pdf or .png; - for stdout (default: MODEL_STEM.svg in the current
    /// directory).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Output format (default: from the output file's extension, else svg).
    #[arg(long, value_enum)]
    pub format: Option<ImageFormat>,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1440x900")]
    pub size: (u32, u32),
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub lines: LineArgs,
    #[command(flatten)]
    pub style: StyleArgs,
    #[command(flatten)]
    pub backend: BackendArgs,
}

/// How a drawing looks: hidden lines, shading, line width and the vector outputs' options
/// (shared by `render` and `batch`).
#[derive(Args, Debug)]
pub struct StyleArgs {
    /// Hidden parts of lines: none (removed), dashed, or show (drawn faint).
    #[arg(long, value_enum, default_value = "none")]
    pub hidden: Hidden,
    /// Base mesh under the lines (PNG): none, gray (Lambertian), toon, or gooch (cool-to-warm,
    /// blue to yellow by n·v with a headlight).
    #[arg(long, value_enum, default_value = "none")]
    pub shading: ShadingArg,
    /// Line width of contours in pixels (other types scale with it).
    #[arg(long, value_name = "PX")]
    pub width: Option<f32>,
    #[command(flatten)]
    pub vector: VectorArgs,
}

/// Where the per-view fields and the extraction run.
#[derive(Args, Debug, Clone, Copy)]
pub struct BackendArgs {
    /// cpu (every core), gpu (wgpu compute shaders; an error without an adapter) or auto (the
    /// GPU when an adapter is found, else the CPU with a one-line notice). Both give the same
    /// segments.
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Backend {
    Cpu,
    Gpu,
    Auto,
}

/// Vector output (SVG, PDF): visibility, strokes, page and plotter options.
#[derive(Args, Debug, Clone)]
pub struct VectorArgs {
    /// Visibility of vector output (lines chained through the mesh edges they share either
    /// way, one path per visible or hidden run of a chain): exact (ray casting against a BVH of
    /// the mesh) or depth (the depth-buffer test of PNG output). PNG always uses the depth
    /// buffer.
    #[arg(long, value_enum, default_value = "exact")]
    pub visibility: VisibilityArg,
    /// Count how many surface layers hide each hidden line (quantitative invisibility).
    #[arg(long)]
    pub qi: bool,
    /// Draw strokes as filled outlines tapering to a point at both ends.
    #[arg(long)]
    pub taper: bool,
    /// Fill the region the shape covers (its silhouette) below the lines, in this colour
    /// (#rrggbb).
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour, num_args = 0..=1, default_missing_value = "#e8e8e8")]
    pub fill: Option<[u8; 3]>,
    /// Physical width of the SVG in millimetres (default: pixels).
    #[arg(long, value_name = "MM")]
    pub width_mm: Option<f32>,
    /// PDF page: A3, A4, A5, letter or WxH in millimetres (landscape when the drawing is wider
    /// than tall).
    #[arg(long, value_name = "PAGE", value_parser = parse_page, default_value = "A4")]
    pub page: (f32, f32),
    /// PDF margin on every side, millimetres.
    #[arg(long, value_name = "MM", default_value_t = VectorSettings::DEFAULT.margin_mm)]
    pub margin: f32,
    /// Pen-plotter mode: join strokes whose ends meet, drop short ones, simplify, order to
    /// shorten pen-up travel (nearest neighbour, then 2-opt), one layer per pen; prints
    /// pen-down and pen-up lengths before and after. No background and no opacity: segments
    /// of mean alpha below 0.5 are left out, the rest drawn in full; one path per stroke.
    #[arg(long)]
    pub plotter: bool,
    /// Plotter: join stroke ends closer than this, pixels.
    #[arg(long, value_name = "PX", default_value_t = VectorSettings::DEFAULT.merge_tol_px)]
    pub merge_tol: f32,
    /// Plotter: drop strokes shorter than this, pixels.
    #[arg(long, value_name = "PX", default_value_t = VectorSettings::DEFAULT.min_length_px)]
    pub min_length: f32,
    /// Plotter: simplification tolerance (Ramer–Douglas–Peucker), pixels.
    #[arg(long, value_name = "PX", default_value_t = VectorSettings::DEFAULT.simplify_px)]
    pub simplify: f32,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum VisibilityArg {
    Exact,
    Depth,
}

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// Mesh files, builtin:NAME, directories (every mesh file inside, recursively), globs
    /// (quoted: 'models/*.ply') or manifests (.jsonl: {"path", "name", "views": [{"azimuth",
    /// "elevation", "distance"} or {"eye", "target", "up"}]} a line; .csv: a header of path,
    /// name, azimuth, elevation, distance, eye, target, up, one view a row). Paths in a
    /// manifest are relative to it.
    #[arg(value_name = "INPUT")]
    pub inputs: Vec<String>,
    /// Output folder: OUTDIR/MODEL/v000.png (...), OUTDIR/MODEL/v000.json (the drawing's row)
    /// and OUTDIR/index.jsonl.
    #[arg(short, long, value_name = "OUTDIR")]
    pub output: PathBuf,
    /// Files per drawing, comma separated: png, svg, pdf, npz (the lines, object space, with
    /// the camera matrices, for NumPy).
    #[arg(long, value_name = "LIST", default_value = "png", value_parser = linedraw_batch::options::parse_formats)]
    pub format: linedraw_batch::options::Formats,
    /// Views per model: N directions spread evenly over the sphere (a Fibonacci lattice)
    /// [default: 8].
    #[arg(long, value_name = "N", conflicts_with_all = ["azimuths", "elevations"])]
    pub views: Option<u32>,
    /// Views on a grid: N azimuths 360/N degrees apart about +y (0 = the eye on +z) at each
    /// of --elevations [default: 8].
    #[arg(long, value_name = "N")]
    pub azimuths: Option<u32>,
    /// Elevations of the grid, degrees above the x-z plane, comma separated [default: 0].
    #[arg(
        long,
        value_name = "DEG,...",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub elevations: Option<Vec<f32>>,
    /// Eye distance from the bounding-sphere centre, in bounding radii (rtsc's is 5).
    #[arg(long, value_name = "RADII", default_value_t = params::RTSC_EYE_DISTANCE_RADII)]
    pub distance: f32,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1440x900")]
    pub size: (u32, u32),
    /// Vertical field of view in degrees (default: the bounding sphere fits with a 5% margin,
    /// from each view's own distance).
    #[arg(long, value_name = "DEG")]
    pub fov: Option<f32>,
    /// Orthographic projection (the image spans what the perspective view spans at the target).
    #[arg(long)]
    pub ortho: bool,
    #[command(flatten)]
    pub lines: LineArgs,
    #[command(flatten)]
    pub style: StyleArgs,
    /// Redraw everything (by default a drawing finished by an earlier run with the same
    /// settings is kept).
    #[arg(long)]
    pub force: bool,
    /// Draw only share K of N (K in 0..N): the models whose position in the plan is K modulo
    /// N; the index is written as index.shard-K-of-N.jsonl. For Slurm array jobs:
    /// --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_name = "K/N", value_parser = linedraw_batch::plan::parse_shard)]
    pub shard: Option<(u32, u32)>,
}

#[derive(Args, Debug)]
pub struct LinesArgs {
    /// Mesh file or builtin:NAME.
    pub model: String,
    /// Eye position (default: as rtsc).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    #[command(flatten)]
    pub lines: LineArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "tsv")]
    pub format: TextFormat,
    /// Output file (default: stdout).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub backend: BackendArgs,
}

#[derive(Args, Debug)]
pub struct CurvatureArgs {
    /// Mesh file or builtin:NAME.
    pub model: String,
    /// Output file (default: stdout).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh file or builtin:NAME.
    pub model: String,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: InfoFormat,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Mesh file or builtin:NAME (not with --table1).
    #[arg(required_unless_present = "table1", conflicts_with = "table1")]
    pub model: Option<String>,
    /// Number of views (the camera turns 0.5° per frame about +y through the centre).
    /// Default: 200; with --table1, 20 per row on a hardware GPU and 3 on a software one
    /// (lavapipe).
    #[arg(long, value_name = "N")]
    pub frames: Option<usize>,
    /// Print the paper's Table 1 (Zhao et al. 2009) measured here, on the GPU: the bunny
    /// (69,451 faces), the dragon (the shared 100,000-face one; the paper's has 197,664),
    /// Igea after one Loop level (1,074,744) and the brain after three (2,352,128). Per row:
    /// GPU ms of each pass from timestamp queries (fields, extraction, depth pass, line
    /// pass; the compute passes timed by the same views on a second, compute-only device, as
    /// lavapipe's timestamps go wrong once a device has drawn), the whole frame's wall time
    /// and frames per second rendering offscreen at --size (each frame: fields, extraction,
    /// depth, lines; waited for), and the paper's fps on a GeForce 8800 GTS. Needs --backend
    /// gpu (or auto with an adapter).
    #[arg(long)]
    pub table1: bool,
    /// With --table1: one more row, the bunny after four Loop levels (17,779,456 faces: several
    /// face ranges on most devices; about 5 GB of device memory on each of the two devices
    /// and minutes a frame on a software one).
    #[arg(long, requires = "table1", conflicts_with = "model")]
    pub large: bool,
    /// Image size of --table1's frames, pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1440x900")]
    pub size: (u32, u32),
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: InfoFormat,
    #[command(flatten)]
    pub backend: BackendArgs,
}

#[derive(Args, Debug)]
pub struct SubdivideArgs {
    /// Mesh file or builtin:NAME.
    pub model: String,
    /// Levels of Loop subdivision (faces grow 4x a level).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(0..=8))]
    pub levels: u32,
    /// Output file (binary little-endian PLY); - for stdout.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
}

#[derive(Args, Debug)]
pub struct CoherenceArgs {
    /// Mesh file or builtin:NAME.
    pub model: String,
    /// Number of frames. The camera orbits about +y through the bounding-sphere centre by
    /// --step degrees a frame while its distance swings between 4 and 8 radii (one period over
    /// the path), so that level of detail has something to do.
    #[arg(long, value_name = "N", default_value_t = 120)]
    pub frames: usize,
    /// Orbit step per frame, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 0.5)]
    pub step: f32,
    /// Image size in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1440x900")]
    pub size: (u32, u32),
    /// Lines closer than this many pixels count as the same line.
    #[arg(long, value_name = "PX", default_value_t = 2.0)]
    pub tolerance: f32,
    /// Print every frame's figures, not only the summary.
    #[arg(long)]
    pub per_frame: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: InfoFormat,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum ImageFormat {
    Svg,
    Pdf,
    Png,
}

impl From<ImageFormat> for linedraw_core::export::ImageFormat {
    fn from(f: ImageFormat) -> Self {
        match f {
            ImageFormat::Svg => Self::Svg,
            ImageFormat::Pdf => Self::Pdf,
            ImageFormat::Png => Self::Png,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum TextFormat {
    Tsv,
    Json,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum InfoFormat {
    Text,
    Json,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Hidden {
    None,
    Dashed,
    Show,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum ShadingArg {
    None,
    Gray,
    Toon,
    Gooch,
}

// The value parsers `linedraw batch`'s settings and the Python package read values with too.
pub use linedraw_batch::options::{
    parse_colour, parse_line_type, parse_page, parse_size, parse_vec3,
};
