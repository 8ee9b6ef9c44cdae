// One thread: the indirect draw arguments of the line pass from the extraction's append
// counter, without a CPU read-back: 6 vertices (one quad) per segment, min(count, capacity)
// instances.

struct Caps {
    // x: segment capacity.
    counts: vec4<u32>,
}

@group(0) @binding(0) var<uniform> C: Caps;
@group(0) @binding(1) var<storage, read> counter: array<u32>;
@group(0) @binding(2) var<storage, read_write> args: array<u32, 4>;

@compute @workgroup_size(1)
fn main() {
    args[0] = 6u;
    args[1] = min(counter[0], C.counts.x);
    args[2] = 0u;
    args[3] = 0u;
}
