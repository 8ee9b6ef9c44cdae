// The per-view passes' parameters and per-vertex inputs, shared by view_fields.wgsl and
// feature_fields.wgsl (prepended to each): bindings 0-5 of their group 0. Params mirrors
// `FieldsUniform` in uniforms.rs.

struct Params {
    // xyz: the eye (perspective) or zero; w: 1 for perspective, 0 for a direction.
    eye: vec4<f32>,
    // xyz: the constant view direction (orthographic) or zero.
    dir: vec4<f32>,
    // view_fields.wgsl: x scthresh = sug_thresh / fs², y tdthresh = t_d / fs².
    // feature_fields.wgsl: x sh_thresh / fs², y 1 (see `pm`).
    thresh: vec4<f32>,
    // x: vertex count, y: invocations per dispatch row (workgroups in x · 64).
    counts: vec4<u32>,
}

@group(0) @binding(0) var<uniform> P: Params;
// Position xyz, curv1.
@group(0) @binding(1) var<storage, read> pos_k1: array<vec4<f32>>;
// Normal xyz, curv2.
@group(0) @binding(2) var<storage, read> nrm_k2: array<vec4<f32>>;
// pdir1 xyz.
@group(0) @binding(3) var<storage, read> pdir1: array<vec4<f32>>;
// pdir2 xyz.
@group(0) @binding(4) var<storage, read> pdir2: array<vec4<f32>>;
// C111, C112, C122, C222.
@group(0) @binding(5) var<storage, read> dcurv: array<vec4<f32>>;
