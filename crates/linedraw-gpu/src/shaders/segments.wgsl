// The segment output of the extraction pass: the one interface every line type appends
// through. Prepended to extract.wgsl when it is loaded (after prelude.wgsl, which holds
// NO_EDGE and the line-type ids); it mirrors `GpuSegment` in segments.rs
// (48 bytes a record). To add a line type: compute its ends in object space and call
// `append_segment(make_seg(...))` from the extraction's `main`; the record lands in the
// segment buffer of the face range being extracted, and the host grows that buffer and
// re-runs the view when the counter says it was too small (nothing is dropped silently).

// One segment. `kind`: the line type id (`LineType as u32`, below 32) in the low byte; above
// it, the CPU path's emission index within the face and type (it orders segments exactly as
// the CPU path does; 0 where a type emits one segment a face).
struct Seg {
    kind: u32,
    // Global face index (the face range's first face + the local face index).
    face: u32,
    p0x: f32,
    p0y: f32,
    p0z: f32,
    p1x: f32,
    p1y: f32,
    p1z: f32,
    // Mesh edge (global id) each end lies on, or NO_EDGE.
    e0: u32,
    e1: u32,
    // Opacity at each end, in [0, 1].
    a0: f32,
    a1: f32,
}

struct Counter {
    n: atomic<u32>,
}

// The face range's segment buffer; its length (arrayLength) is its capacity.
@group(0) @binding(5) var<storage, read_write> segs: array<Seg>;
// Segments appended so far; it keeps counting past the capacity so that the host sees an
// overflow.
@group(0) @binding(6) var<storage, read_write> counter: Counter;

// A segment record from its parts: ends `p0`, `p1` in object space, their mesh edges and
// alphas.
fn make_seg(kind: u32, face: u32, p0: vec3<f32>, p1: vec3<f32>, e0: u32, e1: u32, a0: f32, a1: f32) -> Seg {
    var s: Seg;
    s.kind = kind;
    s.face = face;
    s.p0x = p0.x;
    s.p0y = p0.y;
    s.p0z = p0.z;
    s.p1x = p1.x;
    s.p1y = p1.y;
    s.p1z = p1.z;
    s.e0 = e0;
    s.e1 = e1;
    s.a0 = a0;
    s.a1 = a1;
    return s;
}

// Appends one segment through the atomic counter (dropped, but counted, when the buffer is
// full: the host then grows it and runs the view again).
fn append_segment(s: Seg) {
    let i = atomicAdd(&counter.n, 1u);
    if i < arrayLength(&segs) {
        segs[i] = s;
    }
}
