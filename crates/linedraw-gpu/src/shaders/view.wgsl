// The view uniform shared by both render passes (prepended to depth.wgsl and lines.wgsl
// when they are loaded; it mirrors `ViewUniform` in render.rs).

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
    // Background rgb; w: shading (0 none, 1 gray, 2 toon).
    bg: vec4<f32>,
    // Line radius (pixels) per type; w: hidden opacity.
    radius: vec4<f32>,
    // Thin-line factor min(width, 1) per type.
    thin: vec4<f32>,
    // Colour per type, rgb.
    color0: vec4<f32>,
    color1: vec4<f32>,
    color2: vec4<f32>,
    // x: segment capacity; y: 1 for min blending (the colour over the background).
    counts: vec4<u32>,
}

@group(0) @binding(0) var<uniform> V: View;
