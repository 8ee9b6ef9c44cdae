// Render pass 2: the extracted segments as instanced screen-space quads (draw_indirect, six
// vertices an instance), depth-tested against pass 1 (reversed z). Each quad covers the
// segment's capsule of the line radius plus one pixel; the fragment stage computes the
// coverage exactly as linedraw_core's CPU rasteriser: min(r + 0.5 - distance, 1) · min(width,
// 1) · the alpha interpolated at the nearest point of the segment, and discards outside.

// `struct View` and binding 0 come from raster_view.wgsl.
// Segment records, three vec4 each: [kind, face, p0.x, p0.y], [p0.z, p1.xyz],
// [edge0, edge1, alpha0, alpha1].
@group(0) @binding(1) var<storage, read> segs: array<vec4<f32>>;

// Smallest depth a line point may have (linedraw_core::raster::NEAR_DEPTH).
const NEAR: f32 = 1e-5;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Both ends in pixels.
    @location(0) @interpolate(flat) ab: vec4<f32>,
    // Opacity at both ends.
    @location(1) @interpolate(flat) alpha: vec2<f32>,
    @location(2) @interpolate(flat) kind: u32,
}

fn to_eye(p: vec3<f32>) -> vec3<f32> {
    let d = p - V.eye.xyz;
    return vec3<f32>(dot(d, V.right.xyz), dot(d, V.up.xyz), dot(d, V.fwd.xyz));
}

fn pixel(e: vec3<f32>) -> vec2<f32> {
    var s = V.up.w;
    if V.right.w > 0.5 {
        s = V.up.w / e.z;
    }
    return vec2<f32>(V.screen.x + e.x * s, V.screen.y - e.y * s);
}

fn depth_ndc(z: f32) -> f32 {
    if V.right.w > 0.5 {
        return V.fwd.w / z;
    }
    return 1.0 - z * V.fwd.w;
}

fn culled() -> VsOut {
    var out: VsOut;
    out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    out.ab = vec4<f32>(0.0);
    out.alpha = vec2<f32>(0.0);
    out.kind = 0u;
    return out;
}

@vertex
fn vs_main(@builtin(vertex_index) vid: u32, @builtin(instance_index) iid: u32) -> VsOut {
    let s0 = segs[3u * iid];
    let s1 = segs[3u * iid + 1u];
    let s2 = segs[3u * iid + 2u];
    let kind = min(bitcast<u32>(s0.x) & 0xffu, 31u);
    var e0 = to_eye(vec3<f32>(s0.z, s0.w, s1.x));
    var e1 = to_eye(s1.yzw);
    var al = clamp(s2.zw, vec2<f32>(0.0), vec2<f32>(1.0));
    let r = V.styles[kind].color.w;
    if r <= 0.0 || (al.x <= 0.0 && al.y <= 0.0) {
        return culled();
    }
    if V.right.w > 0.5 {
        // Clip to the near depth, like the CPU path.
        if e0.z < NEAR && e1.z < NEAR {
            return culled();
        }
        if e0.z < NEAR {
            let t = (NEAR - e0.z) / (e1.z - e0.z);
            e0 = mix(e0, e1, t);
            al.x = mix(al.x, al.y, t);
        } else if e1.z < NEAR {
            let t = (NEAR - e1.z) / (e0.z - e1.z);
            e1 = mix(e1, e0, t);
            al.y = mix(al.y, al.x, t);
        }
    }
    let a = pixel(e0);
    let b = pixel(e1);
    let d = b - a;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if len > 1e-6 {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let ext = r + 1.0;
    // Two triangles: (0,-1) (1,-1) (1,1), (0,-1) (1,1) (0,1) in (end, side).
    var ends = array<u32, 6>(0u, 1u, 1u, 0u, 1u, 0u);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let c = vid % 6u;
    var q: vec2<f32>;
    var z: f32;
    if ends[c] == 0u {
        q = a - dir * ext;
        z = depth_ndc(e0.z);
    } else {
        q = b + dir * ext;
        z = depth_ndc(e1.z);
    }
    q = q + nrm * (ext * sides[c]);
    var out: VsOut;
    out.clip = vec4<f32>(q.x * V.screen.z - 1.0, 1.0 - q.y * V.screen.w, z, 1.0);
    out.ab = vec4<f32>(a, b);
    out.alpha = al;
    out.kind = kind;
    return out;
}

// linedraw_core's dash_mask: 1 on dashes, 0 in gaps, a one-pixel ramp between, at arc length
// `s` (pixels) of a pattern of `dl` on, `dl` off.
fn dash_mask(s: f32, dl: f32) -> f32 {
    let p = 2.0 * dl;
    let u = s - p * floor(s / p);
    if u < dl {
        return clamp(min(u, dl - u) + 0.5, 0.0, 1.0);
    }
    return clamp(0.5 - min(u - dl, p - u), 0.0, 1.0);
}

fn shade(in: VsOut, opacity: f32, dashed: bool) -> vec4<f32> {
    let a = in.ab.xy;
    let d = in.ab.zw - a;
    let l2 = dot(d, d);
    var inv = 0.0;
    if l2 > 1e-12 {
        inv = 1.0 / l2;
    }
    let p = in.clip.xy - a;
    let t = clamp(dot(p, d) * inv, 0.0, 1.0);
    let dist = length(p - d * t);
    let st = V.styles[in.kind];
    let r = st.color.w;
    var v = r + 0.5 - dist;
    if v <= 0.0 {
        discard;
    }
    v = min(v, 1.0) * st.size.x * opacity * mix(in.alpha.x, in.alpha.y, t);
    if dashed {
        // The dash pattern along the segment's major screen axis, continuous from segment
        // to segment (see RenderOptions in render/mod.rs).
        let dl = V.misc.y;
        var s = in.clip.y;
        if abs(d.x) >= abs(d.y) {
            s = in.clip.x;
        }
        v *= dash_mask(s, dl);
    }
    if v <= 0.0 {
        discard;
    }
    let col = st.color.xyz;
    if V.misc.z > 0.5 {
        // Min blending: the colour over the background.
        return vec4<f32>(mix(V.bg.xyz, col, v), 1.0);
    }
    return vec4<f32>(col, v);
}

@fragment
fn fs_visible(in: VsOut) -> @location(0) vec4<f32> {
    return shade(in, 1.0, false);
}

@fragment
fn fs_hidden(in: VsOut) -> @location(0) vec4<f32> {
    return shade(in, V.misc.x, V.misc.y > 0.0);
}
