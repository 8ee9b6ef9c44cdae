// Per-view fields of the curvature-based lines (linedraw_core::extract::features::FeatureFields), for
// the vertices of one face range, with the CPU code's f32 operations in its order (no fma).
// Run only when one of those line types is selected.
//   main:       q1 and t1 (apparent ridges), shtest (suggestive highlights), n·v, C111.
//   dt1q1_main: D_t1 q1 from the faces around each vertex (needs the whole mesh in the range).

// Params and bindings 0-5 (the range's per-vertex inputs, as for view_fields.wgsl):
// view_inputs.wgsl; fdot: prelude.wgsl.
// Output: [q1, shtest, C111, n·v] per vertex.
@group(0) @binding(6) var<storage, read_write> ff: array<vec4<f32>>;
// Output: [t1 xyz (object space), D_t1 q1] per vertex.
@group(0) @binding(7) var<storage, read_write> ft1: array<vec4<f32>>;
// dt1q1_main: the faces (corner vertices, boundary bits) and, per vertex, its corners
// (3 · face + slot) in increasing order: adj[adj_off[v] .. adj_off[v + 1]].
@group(0) @binding(8) var<storage, read> faces: array<vec4<u32>>;
@group(0) @binding(9) var<storage, read> adj_off: array<u32>;
@group(0) @binding(10) var<storage, read> adj: array<u32>;

// a · b, rounded before any addition: multiplied by the uniform 1 (P.thresh.y), which the
// compiler cannot see, so that a fused multiply-add (which the driver may form from a product
// and a sum) only ever adds an already rounded product, as the CPU does.
fn pm(a: f32, b: f32) -> f32 {
    return (a * b) * P.thresh.y;
}

// fdot with every product rounded (see `pm`).
fn pdot(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return pm(a.x, b.x) + pm(a.y, b.y) + pm(a.z, b.z);
}

// glam's Vec3::cross, products rounded (see `pm`).
fn fcross(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        pm(a.y, b.z) - pm(b.y, a.z),
        pm(a.z, b.x) - pm(b.z, a.x),
        pm(a.x, b.y) - pm(b.x, a.y),
    );
}

// features::apparent::largest_eig_2x2: (l1, e1).
fn largest_eig(m1: f32, m12: f32, m2: f32) -> vec3<f32> {
    var l1 = 0.5 * (m1 + m2);
    let r = sqrt(pm(m12, m12) + pm(0.25, (m2 - m1) * (m2 - m1)));
    if l1 > 0.0 {
        l1 += r;
    } else {
        l1 -= r;
    }
    let e = vec2<f32>(m2 - l1, -m12);
    let l = sqrt(pm(e.x, e.x) + pm(e.y, e.y));
    if l <= 0.0 {
        return vec3<f32>(l1, 1.0, 0.0);
    }
    let s = 1.0 / l;
    return vec3<f32>(l1, e.x * s, e.y * s);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * P.counts.y;
    if i >= P.counts.x {
        return;
    }
    let pk = pos_k1[i];
    let nk = nrm_k2[i];
    let n = nk.xyz;
    let d1 = pdir1[i].xyz;
    let d2 = pdir2[i].xyz;
    let curv1 = pk.w;
    let curv2 = nk.w;
    let c = dcurv[i];
    // features::view_vector: (c - p) · (1 / |c - p|), or the direction.
    var v = P.dir.xyz;
    if P.eye.w != 0.0 {
        let v0 = vec3<f32>(P.eye.x - pk.x, P.eye.y - pk.y, P.eye.z - pk.z);
        let s = 1.0 / sqrt(fdot(v0, v0));
        v = vec3<f32>(v0.x * s, v0.y * s, v0.z * s);
    }
    let ndotv = fdot(v, n);
    let u = fdot(v, d1);
    let w = fdot(v, d2);
    let u2 = u * u;
    let w2 = w * w;
    let csc2 = 1.0 / (u2 + w2);
    // Suggestive highlights: view::vertex_view's sinθ·DwKr (scthresh 0), negated, minus
    // sh_thresh / fs² · n·v.
    let dwii = (u2 * (u * c.x + 3.0 * w * c.y) + w2 * (3.0 * u * c.z + w * c.w)) * csc2;
    let tr = (curv2 - curv1) * u * w * csc2;
    let sin_dwkr = dwii - 2.0 * ndotv * tr * tr;
    let sctest0 = sin_dwkr - 0.0 * ndotv;
    let shtest = -sctest0 - P.thresh.x * ndotv;
    // Apparent ridges: features::apparent::viewdep_curv.
    let u2n = u2 * csc2;
    let uvn = u * w * csc2;
    let v2n = w2 * csc2;
    let sec_minus1 = 1.0 / abs(ndotv) - 1.0;
    let q11 = curv1 * (1.0 + pm(sec_minus1, u2n));
    let q12 = curv1 * (sec_minus1 * uvn);
    let q21 = curv2 * (sec_minus1 * uvn);
    let q22 = curv2 * (1.0 + pm(sec_minus1, v2n));
    let a = pm(q11, q11) + pm(q21, q21);
    let b = pm(q11, q12) + pm(q21, q22);
    let cc = pm(q12, q12) + pm(q22, q22);
    let eig = largest_eig(a, b, cc);
    let t1 = vec3<f32>(
        pm(eig.y, d1.x) + pm(eig.z, d2.x),
        pm(eig.y, d1.y) + pm(eig.z, d2.y),
        pm(eig.y, d1.z) + pm(eig.z, d2.z),
    );
    ff[i] = vec4<f32>(eig.x, shtest, c.x, ndotv);
    ft1[i] = vec4<f32>(t1, 0.0);
}

// features::apparent::dt1q1: the first two estimates over the vertex's faces, in face order.
@compute @workgroup_size(64)
fn dt1q1_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * P.counts.y;
    if i >= P.counts.x {
        return;
    }
    let p0 = pos_k1[i].xyz;
    let here = ff[i].x;
    let ndotv = ff[i].w;
    let t1w = ft1[i].xyz;
    let t2w = fcross(nrm_k2[i].xyz, t1w);
    let p0_t2 = pdot(p0, t2w);
    var sum = 0.0;
    var n = 0u;
    for (var k = adj_off[i]; k < adj_off[i + 1u]; k++) {
        let f = adj[k] / 3u;
        let t = faces[f];
        var tv = array<u32, 3>(t.x, t.y, t.z);
        // The vertex's first slot in the face (trimesh2's indexof).
        var slot = 0u;
        if tv[0] != i {
            slot = select(2u, 1u, tv[1] == i);
        }
        let i1 = tv[(slot + 1u) % 3u];
        let i2 = tv[(slot + 2u) % 3u];
        let p1 = pos_k1[i1].xyz;
        let p2 = pos_k1[i2].xyz;
        let p1_t2 = pdot(p1, t2w);
        let p2_t2 = pdot(p2, t2w);
        let w1 = (p2_t2 - p0_t2) / (p2_t2 - p1_t2);
        // Outside [0, 1): not this face (a NaN goes on, as on the CPU).
        if w1 < 0.0 || w1 >= 1.0 {
            continue;
        }
        let w2 = 1.0 - w1;
        let p = vec3<f32>(
            pm(w1, p1.x) + pm(w2, p2.x),
            pm(w1, p1.y) + pm(w2, p2.y),
            pm(w1, p1.z) + pm(w2, p2.z),
        );
        let q = pm(w1, ff[i1].x) + pm(w2, ff[i2].x);
        var dist = pdot(vec3<f32>(p.x - p0.x, p.y - p0.y, p.z - p0.z), t1w);
        dist *= abs(ndotv);
        sum += (q - here) / dist;
        n += 1u;
        if n == 2u {
            sum *= 0.5;
            break;
        }
    }
    ft1[i].w = sum;
}
