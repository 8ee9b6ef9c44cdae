// Per-face line extraction: linedraw_core::extract's rules, one invocation per face, in the
// same order of floating-point operations, appending segments with atomicAdd. Params mirrors
// `ExtractUniform` in uniforms.rs.

struct Params {
    // x: contours on, y: suggestive on, z: edge lines on (bit 0 boundaries, 1 creases, 2
    // material boundaries), w: face count of the range.
    flags: vec4<u32>,
    // x: invocations per dispatch row, y: global index of the range's first face, z: θc test
    // on, w: t_d test on.
    misc: vec4<u32>,
    // x: fade / fs² (0: none), y: cos θc, z: crease threshold (radians).
    vals: vec4<f32>,
}

@group(0) @binding(0) var<uniform> P: Params;
// Per face of the range (extraction runs in face ranges, each with its own copy of the
// vertices it uses, so that no binding exceeds the device's limit): corner vertices (indices
// into the range's vertex arrays), boundary side bits (0-2) and material side bits (6-8).
@group(0) @binding(1) var<storage, read> faces: array<vec4<u32>>;
// Global edge ids of the face's sides j → j + 1.
@group(0) @binding(2) var<storage, read> face_edges: array<vec4<u32>>;
// Position xyz (w: curv1, unused here).
@group(0) @binding(3) var<storage, read> pos_k1: array<vec4<f32>>;
// [ndotv, kr, sctest_num, td_test] per vertex.
@group(0) @binding(4) var<storage, read> fields: array<vec4<f32>>;
// Bindings 5 and 6 (the segment buffer and its counter) come from segments.wgsl.
// Dihedral angle (radians) of each side j the face owns, -1 for the others (w unused).
@group(0) @binding(7) var<storage, read> side_angle: array<vec4<f32>>;

// Line-type ids, sign bits, NO_EDGE and is_nan: prelude.wgsl.

// extract.rs's lone_corner: the lone corner of f's sign pattern, or 3 for none.
fn lone_corner(f: array<f32, 3>) -> u32 {
    if is_nan(f[0]) || is_nan(f[1]) || is_nan(f[2]) {
        return 3u;
    }
    let pos = u32(f[0] > 0.0) | (u32(f[1] > 0.0) << 1u) | (u32(f[2] > 0.0) << 2u);
    let neg = u32(f[0] < 0.0) | (u32(f[1] < 0.0) << 1u) | (u32(f[2] < 0.0) << 2u);
    if pos == 0u || neg == 0u {
        return 3u;
    }
    for (var r = 0u; r < 3u; r++) {
        let me = 1u << r;
        let others = 7u & ~me;
        if ((neg & me) != 0u && (neg & others) == 0u) || ((pos & me) != 0u && (pos & others) == 0u) {
            return r;
        }
    }
    return 3u;
}

struct Crossing {
    face: u32,
    r: u32,
    w: vec2<f32>,
    p0: vec3<f32>,
    p1: vec3<f32>,
    e0: u32,
    e1: u32,
    num: vec2<f32>,
    den: vec2<f32>,
    extra0: vec2<f32>,
    extra1: vec2<f32>,
    n_extra: u32,
}

// Crossing::interp: a corner field at the two ends.
fn interp(x: Crossing, f: array<f32, 3>) -> vec2<f32> {
    let i0 = x.r;
    let i1 = (x.r + 1u) % 3u;
    let i2 = (x.r + 2u) % 3u;
    return vec2<f32>(
        (1.0 - x.w.x) * f[i0] + x.w.x * f[i1],
        (1.0 - x.w.y) * f[i0] + x.w.y * f[i2],
    );
}

fn lerp3(a: vec3<f32>, b: vec3<f32>, s: f32) -> vec3<f32> {
    let t = 1.0 - s;
    return vec3<f32>(t * a.x + s * b.x, t * a.y + s * b.y, t * a.z + s * b.z);
}

fn crossing(f: u32, t: vec4<u32>, r: u32, val: array<f32, 3>, num: array<f32, 3>) -> Crossing {
    let i0 = r;
    let i1 = (r + 1u) % 3u;
    let i2 = (r + 2u) % 3u;
    var tv = array<u32, 3>(t.x, t.y, t.z);
    var x: Crossing;
    x.face = P.misc.y + f;
    x.r = r;
    x.w = vec2<f32>(val[i0] / (val[i0] - val[i1]), val[i0] / (val[i0] - val[i2]));
    let p0 = pos_k1[tv[i0]].xyz;
    let p1 = pos_k1[tv[i1]].xyz;
    let p2 = pos_k1[tv[i2]].xyz;
    x.p0 = lerp3(p0, p1, x.w.x);
    x.p1 = lerp3(p0, p2, x.w.y);
    let fe4 = face_edges[f];
    var fe = array<u32, 3>(fe4.x, fe4.y, fe4.z);
    x.e0 = fe[i0];
    x.e1 = fe[i2];
    x.num = interp(x, num);
    x.den = vec2<f32>(1.0, 1.0);
    x.extra0 = vec2<f32>(0.0);
    x.extra1 = vec2<f32>(0.0);
    x.n_extra = 0u;
    return x;
}

// push_piece: the piece [lo, hi] of the crossing's segment with rtsc's fade alpha.
fn push_piece(kind: u32, x: Crossing, lo: f32, hi: f32, fade: f32) {
    let a = lerp3(x.p0, x.p1, lo);
    let b = lerp3(x.p0, x.p1, hi);
    append_segment(make_seg(
        kind,
        x.face,
        a,
        b,
        end_edge(x, lo),
        end_edge(x, hi),
        end_alpha(x, lo, fade),
        end_alpha(x, hi, fade),
    ));
}

fn end_edge(x: Crossing, s: f32) -> u32 {
    if s == 0.0 {
        return x.e0;
    } else if s == 1.0 {
        return x.e1;
    }
    return NO_EDGE;
}

fn end_alpha(x: Crossing, s: f32, fade: f32) -> f32 {
    if fade > 0.0 {
        let num = (1.0 - s) * x.num.x + s * x.num.y;
        let den = (1.0 - s) * x.den.x + s * x.den.y;
        let a = num / (den * fade + num);
        if is_nan(a) {
            return 0.0;
        }
        return min(max(a, 0.0), 1.0);
    }
    return 1.0;
}

// emit_contour: the κr ≥ 0 trim, at most one piece.
fn emit_contour(x: Crossing) {
    let n1 = x.num.x;
    let n2 = x.num.y;
    var z = 0.0;
    if (n1 >= 0.0) != (n2 >= 0.0) {
        z = n1 / (n1 - n2);
    }
    let ok = n1 >= 0.0;
    let cut = z != 0.0;
    if ok && !cut {
        push_piece(CONTOUR, x, 0.0, 1.0, 0.0);
    } else if ok && cut {
        push_piece(CONTOUR, x, 0.0, z, 0.0);
    } else if !ok && cut {
        push_piece(CONTOUR, x, z, 1.0, 0.0);
    }
}

// emit: rtsc's draw_face_isoline2 cut by num/den, then the further tests.
fn emit(kind: u32, x: Crossing, fade: f32) {
    let n1 = x.num.x;
    let n2 = x.num.y;
    let d1 = x.den.x;
    let d2 = x.den.y;
    let valid1 = (n1 >= 0.0) == (d1 >= 0.0);
    var z1 = 0.0;
    if (n1 >= 0.0) != (n2 >= 0.0) {
        z1 = n1 / (n1 - n2);
    }
    var z2 = 0.0;
    if (d1 >= 0.0) != (d2 >= 0.0) {
        z2 = d1 / (d1 - d2);
    }
    if z1 == 0.0 {
        z1 = z2;
        z2 = 0.0;
    } else if z2 < z1 {
        let tmp = z1;
        z1 = z2;
        z2 = tmp;
    }
    if !valid1 && z1 == 0.0 && z2 == 0.0 {
        return;
    }
    var pts = array<f32, 4>(0.0, z1, z2, 1.0);
    var n = u32(valid1);
    pts[n] = z1;
    n += u32(z1 != 0.0);
    pts[n] = z2;
    n += u32(z2 != 0.0);
    pts[n] = 1.0;
    n += u32(n != 2u);
    let npieces = n / 2u;
    for (var k = 0u; k < npieces; k++) {
        var lo = pts[2u * k];
        var hi = pts[2u * k + 1u];
        for (var e = 0u; e < x.n_extra; e++) {
            var g = x.extra0;
            if e == 1u {
                g = x.extra1;
            }
            let g1 = g.x;
            let g2 = g.y;
            let ok1 = g1 >= 0.0;
            if ok1 != (g2 >= 0.0) {
                let s = g1 / (g1 - g2);
                if ok1 {
                    hi = min(hi, s);
                } else {
                    lo = max(lo, s);
                }
            } else if !ok1 {
                hi = lo - 1.0;
            }
        }
        if x.n_extra > 0u && hi <= lo {
            continue;
        }
        push_piece(kind | (k << 8u), x, lo, hi, fade);
    }
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let f = gid.x + gid.y * P.misc.x;
    if f >= P.flags.w {
        return;
    }
    let t = faces[f];
    let bdy = t.w;
    let gf = P.misc.y + f;
    let v0 = fields[t.x];
    let v1 = fields[t.y];
    let v2 = fields[t.z];
    let ndotv = array<f32, 3>(v0.x, v1.x, v2.x);
    let kr = array<f32, 3>(v0.y, v1.y, v2.y);
    let num = array<f32, 3>(v0.z, v1.z, v2.z);
    // The OR of the corners' sign bits and the quick rejection (extract.rs, passes 1 and 2).
    var bits = 0u;
    for (var i = 0u; i < 3u; i++) {
        bits |= select(0u, NDOTV_POS, ndotv[i] > 0.0) | select(0u, NDOTV_NEG, ndotv[i] < 0.0)
            | select(0u, KR_POS, kr[i] > 0.0) | select(0u, KR_NEG, kr[i] < 0.0)
            | select(0u, SCTEST_POS, num[i] > 0.0);
    }
    let c_bits = NDOTV_POS | NDOTV_NEG | KR_POS;
    let sc_bits = KR_POS | KR_NEG | NDOTV_POS;
    let may_c = P.flags.x != 0u && (bits & c_bits) == c_bits;
    let may_sc = P.flags.y != 0u && (bits & sc_bits) == sc_bits
        && (bits & (SCTEST_POS | NDOTV_NEG)) != 0u;
    // Edge-line sides (extract.rs's edge_sides): boundary bits 0-2, crease 3-5, material 6-8.
    var sides = 0u;
    if (P.flags.z & 1u) != 0u {
        sides |= bdy & 7u;
    }
    if (P.flags.z & 2u) != 0u {
        let a = side_angle[f];
        let th = P.vals.z;
        sides |= (u32(a.x > th) | (u32(a.y > th) << 1u) | (u32(a.z > th) << 2u)) << 3u;
    }
    if (P.flags.z & 4u) != 0u {
        sides |= bdy & (7u << 6u);
    }
    let has_bdy = sides != 0u;
    if !(may_c || may_sc || has_bdy) {
        return;
    }

    if has_bdy {
        var tv = array<u32, 3>(t.x, t.y, t.z);
        let fe = face_edges[f];
        var fea = array<u32, 3>(fe.x, fe.y, fe.z);
        let kinds = array<u32, 3>(BOUNDARY, CREASE, MATERIAL);
        for (var k = 0u; k < 3u; k++) {
            for (var j = 0u; j < 3u; j++) {
                if (sides & (1u << (j + 3u * k))) != 0u {
                    let a = pos_k1[tv[j]].xyz;
                    let b = pos_k1[tv[(j + 1u) % 3u]].xyz;
                    append_segment(make_seg(kinds[k] | (j << 8u), gf, a, b, fea[j], fea[j], 1.0, 1.0));
                }
            }
        }
    }
    if may_c {
        // Occluding contours: zeros of n·v, trimmed to κr ≥ 0.
        let r = lone_corner(ndotv);
        if r < 3u {
            emit_contour(crossing(f, t, r, ndotv, kr));
        }
    }
    if may_sc {
        // rtsc's second quick reject: num ≥ 0 and den ≤ 0 at every corner.
        let all_rej = num[0] >= 0.0 && ndotv[0] <= 0.0 && num[1] >= 0.0 && ndotv[1] <= 0.0
            && num[2] >= 0.0 && ndotv[2] <= 0.0;
        if !all_rej {
            let r = lone_corner(kr);
            if r < 3u {
                var x = crossing(f, t, r, kr, num);
                x.den = interp(x, ndotv);
                if P.misc.z != 0u {
                    // θ > θc ⇔ n·v < cos θc.
                    let ct = P.vals.y;
                    x.extra0 = interp(x, array<f32, 3>(ct - ndotv[0], ct - ndotv[1], ct - ndotv[2]));
                    x.n_extra = 1u;
                }
                if P.misc.w != 0u {
                    let g = interp(x, array<f32, 3>(v0.w, v1.w, v2.w));
                    if x.n_extra == 0u {
                        x.extra0 = g;
                    } else {
                        x.extra1 = g;
                    }
                    x.n_extra += 1u;
                }
                emit(SUGGESTIVE, x, P.vals.x);
            }
        }
    }
}
