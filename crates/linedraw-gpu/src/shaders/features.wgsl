// Per-face extraction of the curvature-based lines: linedraw_core::features' rules, one
// invocation per face of a range, with the CPU code's f32 operations in its order. Appended
// to segments.wgsl and extract.wgsl: it shares their bindings 0 to 6 (the range's faces,
// edges, positions, view fields, segment buffer and counter) and their crossing / emit /
// push_piece helpers; its entry point is `features_main`.

struct FeatureParams {
    // x: the selected types' bits (LineSet::bits), y: niso, z: ntopo, w: faded (rtsc's
    // draw_faded).
    a: vec4<u32>,
    // Thresholds in object units: rv / fs, ar / fs², ph / fs²; w: suggestive-highlight fade
    // / fs² (0: none).
    t: vec4<f32>,
    // xyz: unit light direction (object space); w: 1 / niso.
    light: vec4<f32>,
    // xyz: the bounding-sphere centre; w: topographic scale ntopo / 2r.
    center: vec4<f32>,
    // xyz: the camera axis (towards the eye); w: topographic offset ntopo / 2 - topo_offset.
    axis: vec4<f32>,
    // xyz: the eye (perspective) or zero; w: 1 for perspective, 0 for a direction.
    eye: vec4<f32>,
    // xyz: the constant view direction (orthographic).
    dir: vec4<f32>,
}

@group(0) @binding(7) var<uniform> F: FeatureParams;
// The range's normal xyz, curv2.
@group(0) @binding(8) var<storage, read> nrm_k2: array<vec4<f32>>;
// The range's pdir1 xyz.
@group(0) @binding(9) var<storage, read> pdir1: array<vec4<f32>>;
// feature_fields.wgsl's outputs: [q1, shtest, C111, n·v] and [t1 xyz, D_t1 q1].
@group(0) @binding(10) var<storage, read> ff: array<vec4<f32>>;
@group(0) @binding(11) var<storage, read> ft1: array<vec4<f32>>;

// Line-type ids, fdot and is_nan: prelude.wgsl.

fn on(kind: u32) -> bool {
    return (F.a.x & (1u << kind)) != 0u;
}

fn fcross(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
}

fn finite3(p: vec3<f32>) -> bool {
    let m = 0x7f800000u;
    return (bitcast<u32>(p.x) & m) != m && (bitcast<u32>(p.y) & m) != m
        && (bitcast<u32>(p.z) & m) != m;
}

fn back_facing(ndotv: array<f32, 3>) -> bool {
    return ndotv[0] <= 0.0 && ndotv[1] <= 0.0 && ndotv[2] <= 0.0;
}

fn count3(z: vec3<bool>) -> u32 {
    return u32(z.x) + u32(z.y) + u32(z.z);
}

// features::side_edge: the mesh edge of the side between corner slots a and b.
fn side_edge(f: u32, a: u32, b: u32) -> u32 {
    let fe4 = face_edges[f];
    var fe = array<u32, 3>(fe4.x, fe4.y, fe4.z);
    if b == (a + 1u) % 3u {
        return fe[a];
    }
    return fe[b];
}

// The inputs of one ridge-like face (features::RidgeSegments).
struct Ridge {
    f: u32,
    kind: u32,
    p: array<vec3<f32>, 3>,
    e: array<f32, 3>,
    k: array<f32, 3>,
    thresh: f32,
    use_tmax: bool,
    tmax: array<vec3<f32>, 3>,
}

// RidgeSegments::segment around the corner slots (c0, c1, c2); returns whether it appended.
fn ridge_segment(g: Ridge, c0: u32, c1: u32, c2: u32, to_center: bool, idx: u32) -> bool {
    let p0 = g.p[c0];
    let p1 = g.p[c1];
    let p2 = g.p[c2];
    let w10 = abs(g.e[c0]) / (abs(g.e[c0]) + abs(g.e[c1]));
    let w01 = 1.0 - w10;
    let p01 = w01 * p0 + w10 * p1;
    var k01 = abs(w01 * g.k[c0] + w10 * g.k[c1]);
    var p12: vec3<f32>;
    var k12: f32;
    var e12 = NO_EDGE;
    if to_center {
        p12 = (p0 + p1 + p2) / 3.0;
        k12 = abs(g.k[c0] + g.k[c1] + g.k[c2]) / 3.0;
    } else {
        let w21 = abs(g.e[c1]) / (abs(g.e[c1]) + abs(g.e[c2]));
        let w12 = 1.0 - w21;
        p12 = w12 * p1 + w21 * p2;
        k12 = abs(w12 * g.k[c1] + w21 * g.k[c2]);
        e12 = side_edge(g.f, c1, c2);
    }
    k01 -= g.thresh;
    if k01 < 0.0 {
        k01 = 0.0;
    }
    k12 -= g.thresh;
    if k12 < 0.0 {
        k12 = 0.0;
    }
    if k01 == 0.0 && k12 == 0.0 {
        return false;
    }
    if g.use_tmax {
        let n = 0.5 * fcross(p1 - p0, p2 - p0);
        let perp = fcross(n, p01 - p12);
        if fdot(g.tmax[c0], perp) <= 0.0 || fdot(g.tmax[c1], perp) >= 0.0
            || fdot(g.tmax[c2], perp) <= 0.0 {
            return false;
        }
    }
    if !(finite3(p01) && finite3(p12)) {
        return false;
    }
    var a01 = 1.0;
    var a12 = 1.0;
    if F.a.w != 0u {
        a01 = k01 / (k01 + g.thresh);
        a12 = k12 / (k12 + g.thresh);
        a01 = select(min(max(a01, 0.0), 1.0), 0.0, is_nan(a01));
        a12 = select(min(max(a12, 0.0), 1.0), 0.0, is_nan(a12));
    }
    append_segment(make_seg(
        g.kind | (idx << 8u),
        P.misc.y + g.f,
        p01,
        p12,
        side_edge(g.f, c0, c1),
        e12,
        a01,
        a12,
    ));
    return true;
}

// RidgeSegments::emit for the side flags z = (z01, z12, z20).
fn ridge_emit(g: Ridge, z: vec3<bool>, to_center: bool) {
    if !z.x {
        ridge_segment(g, 1u, 2u, 0u, false, 0u);
    } else if !z.y {
        ridge_segment(g, 2u, 0u, 1u, false, 0u);
    } else if !z.z {
        ridge_segment(g, 0u, 1u, 2u, false, 0u);
    } else if to_center {
        var idx = 0u;
        idx += u32(ridge_segment(g, 1u, 2u, 0u, true, idx));
        idx += u32(ridge_segment(g, 2u, 0u, 1u, true, idx));
        ridge_segment(g, 0u, 1u, 2u, true, idx);
    }
}

fn flips(t: array<vec3<f32>, 3>) -> vec3<bool> {
    return vec3<bool>(fdot(t[0], t[1]) <= 0.0, fdot(t[1], t[2]) <= 0.0, fdot(t[2], t[0]) <= 0.0);
}

// features::ridges::face.
fn ridges(f: u32, tv: array<u32, 3>, p: array<vec3<f32>, 3>, ridge: bool) {
    var k = array<f32, 3>(pos_k1[tv[0]].w, pos_k1[tv[1]].w, pos_k1[tv[2]].w);
    if ridge {
        if k[0] <= 0.0 || k[1] <= 0.0 || k[2] <= 0.0 {
            return;
        }
    } else if k[0] >= 0.0 || k[1] >= 0.0 || k[2] >= 0.0 {
        return;
    }
    let sgn = select(-1.0, 1.0, ridge);
    var g: Ridge;
    g.f = f;
    g.kind = select(VALLEY, RIDGE, ridge);
    g.p = p;
    g.k = k;
    g.thresh = F.t.x;
    g.use_tmax = false;
    for (var j = 0u; j < 3u; j++) {
        g.e[j] = ff[tv[j]].z;
        g.tmax[j] = (sgn * g.e[j]) * pdir1[tv[j]].xyz;
    }
    var z = flips(g.tmax);
    if count3(z) < 2u {
        return;
    }
    var zz = array<bool, 3>(z.x, z.y, z.z);
    for (var j = 0u; j < 3u; j++) {
        let b = (j + 1u) % 3u;
        let d = p[b] - p[j];
        zz[j] = zz[j] && (fdot(g.tmax[j], d) >= 0.0 || fdot(g.tmax[b], d) <= 0.0);
    }
    z = vec3<bool>(zz[0], zz[1], zz[2]);
    if count3(z) < 2u {
        return;
    }
    ridge_emit(g, z, true);
}

// features::apparent::face.
fn apparent(f: u32, tv: array<u32, 3>, p: array<vec3<f32>, 3>) {
    var g: Ridge;
    g.f = f;
    g.kind = APPARENT_RIDGE;
    g.p = p;
    g.thresh = F.t.y;
    g.use_tmax = true;
    for (var j = 0u; j < 3u; j++) {
        g.k[j] = ff[tv[j]].x;
        let t = ft1[tv[j]];
        g.e[j] = t.w;
        g.tmax[j] = t.w * t.xyz;
    }
    if g.k[0] <= g.thresh && g.k[1] <= g.thresh && g.k[2] <= g.thresh {
        return;
    }
    let z = flips(g.tmax);
    if count3(z) < 2u {
        return;
    }
    ridge_emit(g, z, true);
}

// The view vector of draw_face_ph (trimesh2's normalize: a zero vector becomes +x).
fn ph_view(p: vec3<f32>) -> vec3<f32> {
    if F.eye.w == 0.0 {
        return F.dir.xyz;
    }
    let w = F.eye.xyz - p;
    let l = sqrt(fdot(w, w));
    if l <= 0.0 {
        return vec3<f32>(1.0, 0.0, 0.0);
    }
    let s = 1.0 / l;
    return vec3<f32>(w.x * s, w.y * s, w.z * s);
}

// features::highlights::principal_face.
fn principal(f: u32, tv: array<u32, 3>, p: array<vec3<f32>, 3>, ridge: bool) {
    let k = array<f32, 3>(pos_k1[tv[0]].w, pos_k1[tv[1]].w, pos_k1[tv[2]].w);
    if ridge && min(min(k[0], k[1]), k[2]) < 0.0 {
        return;
    }
    if !ridge && max(max(k[0], k[1]), k[2]) > 0.0 {
        return;
    }
    var d = array<vec3<f32>, 3>(pdir1[tv[0]].xyz, pdir1[tv[1]].xyz, pdir1[tv[2]].xyz);
    var kmax = abs(k[0]);
    var dref = d[0];
    for (var j = 1u; j < 3u; j++) {
        if abs(k[j]) > kmax {
            kmax = abs(k[j]);
            dref = d[j];
        }
    }
    // 1/√2 rounded down to f32: x as f64 < 1/√2 ⇔ x ≤ this.
    let half_turn = bitcast<f32>(0x3f3504f3u);
    for (var j = 0u; j < 3u; j++) {
        if fdot(d[j], dref) < 0.0 {
            d[j] = -d[j];
        }
    }
    for (var j = 0u; j < 3u; j++) {
        if fdot(d[j], dref) <= half_turn {
            return;
        }
    }
    var view = array<vec3<f32>, 3>(ph_view(p[0]), ph_view(p[1]), ph_view(p[2]));
    var g: Ridge;
    g.f = f;
    g.kind = select(HIGHLIGHT_VALLEY, HIGHLIGHT_RIDGE, ridge);
    g.p = p;
    g.thresh = F.t.z;
    g.use_tmax = false;
    // e: v·pdir1; k: the strength (curv1² - curv2²) n·v, each corner with its own view vector.
    for (var j = 0u; j < 3u; j++) {
        g.e[j] = fdot(view[j], d[j]);
        let nk = nrm_k2[tv[j]];
        let s = k[j] * k[j] - nk.w * nk.w;
        g.k[j] = fdot(view[j] * s, nk.xyz);
    }
    let z = vec3<bool>(g.e[0] * g.e[1] <= 0.0, g.e[1] * g.e[2] <= 0.0, g.e[2] * g.e[0] <= 0.0);
    if count3(z) < 2u {
        return;
    }
    ridge_emit(g, z, false);
}

// features::isoline without a test: the whole zero-crossing segment, at full opacity.
fn isoline(f: u32, t: vec4<u32>, kind: u32, val: array<f32, 3>) -> bool {
    let r = lone_corner(val);
    if r < 3u {
        push_piece(kind, crossing(f, t, r, val, array<f32, 3>(1.0, 1.0, 1.0)), 0.0, 1.0, 0.0);
        return true;
    }
    return false;
}

@compute @workgroup_size(64)
fn features_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let f = gid.x + gid.y * P.misc.x;
    if f >= P.flags.w {
        return;
    }
    let t = faces[f];
    var tv = array<u32, 3>(t.x, t.y, t.z);
    let p = array<vec3<f32>, 3>(pos_k1[t.x].xyz, pos_k1[t.y].xyz, pos_k1[t.z].xyz);
    let v0 = fields[t.x];
    let v1 = fields[t.y];
    let v2 = fields[t.z];
    let ndotv = array<f32, 3>(v0.x, v1.x, v2.x);
    let back = back_facing(ndotv);
    if on(RIDGE) && !back {
        ridges(f, tv, p, true);
    }
    if on(VALLEY) && !back {
        ridges(f, tv, p, false);
    }
    if on(APPARENT_RIDGE) {
        apparent(f, tv, p);
    }
    if on(HIGHLIGHT_RIDGE) && !back {
        principal(f, tv, p, true);
    }
    if on(HIGHLIGHT_VALLEY) && !back {
        principal(f, tv, p, false);
    }
    if on(SUGGESTIVE_HIGHLIGHT) && !back {
        // features::highlights::suggestive_face: κr = 0 where shtest / n·v ≥ 0.
        let kr = array<f32, 3>(v0.y, v1.y, v2.y);
        let num = array<f32, 3>(ff[t.x].y, ff[t.y].y, ff[t.z].y);
        let rej1 = num[0] <= 0.0 && ndotv[0] >= 0.0 && num[1] <= 0.0 && ndotv[1] >= 0.0
            && num[2] <= 0.0 && ndotv[2] >= 0.0;
        let rej2 = num[0] >= 0.0 && ndotv[0] <= 0.0 && num[1] >= 0.0 && ndotv[1] <= 0.0
            && num[2] >= 0.0 && ndotv[2] <= 0.0;
        if !(rej1 || rej2) {
            let r = lone_corner(kr);
            if r < 3u {
                var x = crossing(f, t, r, kr, num);
                x.den = interp(x, ndotv);
                emit(SUGGESTIVE_HIGHLIGHT, x, F.t.w);
            }
        }
    }
    if back {
        return;
    }
    var k1 = array<f32, 3>(pos_k1[t.x].w, pos_k1[t.y].w, pos_k1[t.z].w);
    var k2 = array<f32, 3>(nrm_k2[t.x].w, nrm_k2[t.y].w, nrm_k2[t.z].w);
    if on(K0) {
        isoline(f, t, K0, array<f32, 3>(k1[0] * k2[0], k1[1] * k2[1], k1[2] * k2[2]));
    }
    if on(H0) {
        isoline(f, t, H0, array<f32, 3>(
            0.5 * (k1[0] + k2[0]),
            0.5 * (k1[1] + k2[1]),
            0.5 * (k1[2] + k2[2]),
        ));
    }
    if on(DWKR) {
        isoline(f, t, DWKR, array<f32, 3>(v0.z, v1.z, v2.z));
    }
    if on(ISOPHOTE) && F.a.y > 0u {
        // features::isolines::isophote_face: levels by repeated subtraction, then addition.
        let l = F.light.xyz;
        var x = array<f32, 3>(
            fdot(nrm_k2[t.x].xyz, l),
            fdot(nrm_k2[t.y].xyz, l),
            fdot(nrm_k2[t.z].xyz, l),
        );
        let n = F.a.y;
        let dt = F.light.w;
        var idx = 0u;
        for (var it = 0u; it < n; it++) {
            if it > 0u {
                x = array<f32, 3>(x[0] - dt, x[1] - dt, x[2] - dt);
            }
            idx += u32(isoline(f, t, ISOPHOTE | (idx << 8u), x));
        }
        let bk = dt * f32(n - 1u);
        x = array<f32, 3>(x[0] + bk, x[1] + bk, x[2] + bk);
        for (var it = 1u; it < n; it++) {
            x = array<f32, 3>(x[0] + dt, x[1] + dt, x[2] + dt);
            idx += u32(isoline(f, t, ISOPHOTE | (idx << 8u), x));
        }
    }
    if on(TOPO) {
        // features::isolines::topo_face.
        let c = F.center.xyz;
        let ax = F.axis.xyz;
        var x = array<f32, 3>(
            fdot(p[0] - c, ax) * F.center.w + F.axis.w,
            fdot(p[1] - c, ax) * F.center.w + F.axis.w,
            fdot(p[2] - c, ax) * F.center.w + F.axis.w,
        );
        var idx = 0u;
        for (var it = 0u; it < F.a.z; it++) {
            idx += u32(isoline(f, t, TOPO | (idx << 8u), x));
            x = array<f32, 3>(x[0] - 1.0, x[1] - 1.0, x[2] - 1.0);
        }
    }
}
