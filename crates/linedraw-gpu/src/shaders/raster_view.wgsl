// The view uniform shared by both render passes (prepended to depth.wgsl and lines.wgsl
// when they are loaded; it mirrors `ViewUniform` in render/uniform.rs).

struct View {
    // xyz: camera right; w: 1 for perspective, 0 for orthographic.
    right: vec4<f32>,
    // xyz: camera up; w: pixels per unit (Projector's scale).
    up: vec4<f32>,
    // xyz: camera forward; w: depth parameter (perspective: near depth n, z_ndc = n / depth;
    // orthographic: 1 / range, z_ndc = 1 - depth / range).
    fwd: vec4<f32>,
    // xyz: eye; w: the mesh's depth factor k (the `units` term of the bias: the mesh is drawn
    // at k · depth).
    eye: vec4<f32>,
    // Image centre (pixels), 2 / width, 2 / height.
    screen: vec4<f32>,
    // Background rgb; w: shading (0 none, 1 gray, 2 toon, 3 Gooch).
    bg: vec4<f32>,
    // x: hidden opacity; y: dash length in pixels (0: hidden lines undashed); z: 1 for min
    // blending (the colour over the background).
    misc: vec4<f32>,
    // Gooch shading's cool and warm colours (linedraw_core::raster::GOOCH_COOL, GOOCH_WARM).
    gooch_cool: vec4<f32>,
    gooch_warm: vec4<f32>,
    // Per line type id (`LineType as usize`, up to 32 types).
    styles: array<LineStyle, 32>,
}

// How one line type is drawn.
struct LineStyle {
    // rgb; w: radius in pixels (0: not drawn).
    color: vec4<f32>,
    // x: thin-line factor min(width, 1).
    size: vec4<f32>,
}

@group(0) @binding(0) var<uniform> V: View;
