// Render pass 1: the mesh into the depth buffer (reversed z: 1 near, 0 far), by vertex
// pulling from the GpuSurface storage buffers, three vertices a face, non-indexed. The
// projection is linedraw_core::view::camera::Projector::project (pixels, origin top-left, y down)
// mapped to NDC. The fragment stage shades (gray Lambert with a headlight, toon, or Gooch cool-to-warm) when the
// pipeline writes colour; the depth-only pipeline masks colour writes.

// `struct View` and binding 0 come from raster_view.wgsl.
// Corner vertices, boundary bits.
@group(0) @binding(1) var<storage, read> faces: array<vec4<u32>>;
// Position xyz, curv1.
@group(0) @binding(2) var<storage, read> pos_k1: array<vec4<f32>>;
// Normal xyz, curv2.
@group(0) @binding(3) var<storage, read> nrm_k2: array<vec4<f32>>;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) p: vec3<f32>,
    @location(1) n: vec3<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vid: u32) -> VsOut {
    let f = faces[vid / 3u];
    let v = f[vid % 3u];
    let p = pos_k1[v].xyz;
    let d = p - V.eye.xyz;
    let e = vec3<f32>(dot(d, V.right.xyz), dot(d, V.up.xyz), dot(d, V.fwd.xyz));
    var out: VsOut;
    out.p = p;
    out.n = nrm_k2[v].xyz;
    if V.right.w > 0.5 {
        let s = V.up.w / e.z;
        let px = V.screen.x + e.x * s;
        let py = V.screen.y - e.y * s;
        let nx = px * V.screen.z - 1.0;
        let ny = 1.0 - py * V.screen.w;
        // z_ndc = n / (k · depth); clipping keeps depth >= n / k.
        out.clip = vec4<f32>(nx * e.z, ny * e.z, V.fwd.w / V.eye.w, e.z);
    } else {
        let s = V.up.w;
        let px = V.screen.x + e.x * s;
        let py = V.screen.y - e.y * s;
        let nx = px * V.screen.z - 1.0;
        let ny = 1.0 - py * V.screen.w;
        out.clip = vec4<f32>(nx, ny, 1.0 - V.eye.w * e.z * V.fwd.w, 1.0);
    }
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let mode = u32(V.bg.w + 0.5);
    if mode == 0u {
        return vec4<f32>(V.bg.xyz, 1.0);
    }
    let n = normalize(in.n);
    var v = -V.fwd.xyz;
    if V.right.w > 0.5 {
        v = normalize(V.eye.xyz - in.p);
    }
    let ndv = min(abs(dot(n, v)), 1.0);
    if mode == 3u {
        // Gooch with a headlight: linedraw_core::raster::gooch.
        let t = ndv;
        return vec4<f32>(t * V.gooch_warm.xyz + (1.0 - t) * V.gooch_cool.xyz, 1.0);
    }
    var g = 0.35 + 0.6 * ndv;
    if mode == 2u {
        if ndv < 0.3 {
            g = 0.45;
        } else if ndv < 0.75 {
            g = 0.7;
        } else {
            g = 0.92;
        }
    }
    return vec4<f32>(g, g, g, 1.0);
}
