//! The WGSL sources of every pass, assembled from the files in `src/shaders/`: the prelude
//! first (compute passes), then the shared interface pieces the pass needs, then the pass's
//! own file. These strings are what wgpu compiles and what the naga tests parse.

/// Constants and helpers every compute shader starts with (`prelude.wgsl`): the line-type
/// ids, the view fields' sign bits, `NO_EDGE`, `fdot` (glam's dot) and `is_nan`.
pub const PRELUDE_WGSL: &str = include_str!("shaders/prelude.wgsl");

/// WGSL source of the per-vertex view-fields pass (prelude.wgsl, view_inputs.wgsl, then
/// view_fields.wgsl; twin of [`linedraw_core::view::vertex_view`]).
pub const FIELDS_WGSL: &str = concat!(
    include_str!("shaders/prelude.wgsl"),
    include_str!("shaders/view_inputs.wgsl"),
    include_str!("shaders/view_fields.wgsl")
);
/// WGSL of the segment output interface (`struct Seg`, the segment buffer and counter
/// bindings, `append_segment`), which every extraction shader has after the prelude.
pub const SEGMENTS_WGSL: &str = include_str!("shaders/segments.wgsl");
/// WGSL source of the per-face extraction pass (prelude.wgsl, segments.wgsl, then
/// extract.wgsl; twin of `linedraw_core::extract`'s per-face rules).
pub const EXTRACT_WGSL: &str = concat!(
    include_str!("shaders/prelude.wgsl"),
    include_str!("shaders/segments.wgsl"),
    include_str!("shaders/extract.wgsl")
);
/// WGSL source of the one-thread pass writing a range's indirect draw arguments.
pub const ARGS_WGSL: &str = include_str!("shaders/args.wgsl");
/// WGSL of the feature lines' per-view fields: prelude.wgsl, view_inputs.wgsl, then
/// feature_fields.wgsl (entry points `main` and `dt1q1_main`; twin of
/// [`linedraw_core::extract::features::FeatureFields`]).
pub const FEATURE_FIELDS_WGSL: &str = concat!(
    include_str!("shaders/prelude.wgsl"),
    include_str!("shaders/view_inputs.wgsl"),
    include_str!("shaders/feature_fields.wgsl")
);
/// WGSL of the feature lines' extraction: prelude.wgsl, segments.wgsl, extract.wgsl, then
/// features.wgsl (entry point `features_main`; twin of [`linedraw_core::extract::features`]'s
/// per-face rules).
pub const FEATURES_WGSL: &str = concat!(
    include_str!("shaders/prelude.wgsl"),
    include_str!("shaders/segments.wgsl"),
    include_str!("shaders/extract.wgsl"),
    include_str!("shaders/features.wgsl")
);
/// WGSL source of render pass 1 (raster_view.wgsl, then depth.wgsl: the mesh into the depth
/// buffer, optional shading).
pub const DEPTH_WGSL: &str = concat!(
    include_str!("shaders/raster_view.wgsl"),
    include_str!("shaders/depth.wgsl")
);
/// WGSL source of render pass 2 (raster_view.wgsl, then lines.wgsl: the segments as
/// instanced quads).
pub const LINES_WGSL: &str = concat!(
    include_str!("shaders/raster_view.wgsl"),
    include_str!("shaders/lines.wgsl")
);
