// Per-view fields of every vertex: exactly linedraw_core::view::vertex_view in f32, with the
// CPU code's order of operations (no fma: the CPU uses none). One invocation per vertex.
// Output per vertex: [ndotv, kr, sctest_num, td_test].

// Params and bindings 0-5: view_inputs.wgsl; fdot: prelude.wgsl.
@group(0) @binding(6) var<storage, read_write> fields: array<vec4<f32>>;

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
    // v = normalize(c - p) for perspective, the constant direction otherwise:
    // v * (persp / |v|) + dir, as the CPU writes it.
    let v0 = vec3<f32>(P.eye.x - pk.x, P.eye.y - pk.y, P.eye.z - pk.z);
    let len = sqrt(fdot(v0, v0));
    let s = P.eye.w / len;
    let v = vec3<f32>(v0.x * s + P.dir.x, v0.y * s + P.dir.y, v0.z * s + P.dir.z);

    let ndotv = fdot(v, n);
    let u = fdot(v, d1);
    let w = fdot(v, d2);
    let u2 = u * u;
    let w2 = w * w;
    let kr = curv1 * u2 + curv2 * w2;
    let csc2theta = 1.0 / (u2 + w2);
    let dwii = (u2 * (u * c.x + 3.0 * w * c.y) + w2 * (3.0 * u * c.z + w * c.w)) * csc2theta;
    let tr = (curv2 - curv1) * u * w * csc2theta;
    let sin_dwkr = dwii - 2.0 * ndotv * tr * tr;
    let sctest_num = sin_dwkr - P.thresh.x * ndotv;
    let td_test = sqrt(u2 + w2) * sin_dwkr - P.thresh.y;
    fields[i] = vec4<f32>(ndotv, kr, sctest_num, td_test);
}
