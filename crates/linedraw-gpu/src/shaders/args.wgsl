// One thread per face range: the indirect draw arguments of the line pass from the range's
// append counter, without a CPU read-back: 6 vertices (one quad) per segment,
// min(count, capacity) instances (the capacity is the segment buffer's length).

@group(0) @binding(0) var<storage, read> segs: array<array<u32, 12>>;
@group(0) @binding(1) var<storage, read> counter: array<u32>;
@group(0) @binding(2) var<storage, read_write> args: array<u32, 4>;

@compute @workgroup_size(1)
fn main() {
    args[0] = 6u;
    args[1] = min(counter[0], arrayLength(&segs));
    args[2] = 0u;
    args[3] = 0u;
}
