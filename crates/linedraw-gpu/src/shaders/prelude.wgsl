// Prelude of every compute shader: the constants the shaders share with the Rust code and the
// helpers more than one shader needs. tests/wgsl_constants.rs checks every constant here
// against its Rust twin (no GPU needed), so a changed Rust value fails a test until this file
// follows.
//
// The view vector is deliberately not here: each pass computes it as its CPU twin does
// (view_fields.wgsl as view::vertex_view, feature_fields.wgsl as features::view_vector,
// features.wgsl's ph_view as rtsc's draw_face_ph), and the forms round differently.

// Line-type ids: `linedraw_core::LineType as u32`, named after the variants in
// SCREAMING_SNAKE_CASE. Segment records carry the id in the low byte of `kind`; the render
// styles and `LineSet::bits` index by it.
const CONTOUR: u32 = 0u;
const SUGGESTIVE: u32 = 1u;
const BOUNDARY: u32 = 2u;
const RIDGE: u32 = 3u;
const VALLEY: u32 = 4u;
const APPARENT_RIDGE: u32 = 5u;
const HIGHLIGHT_RIDGE: u32 = 6u;
const HIGHLIGHT_VALLEY: u32 = 7u;
const SUGGESTIVE_HIGHLIGHT: u32 = 8u;
const K0: u32 = 9u;
const H0: u32 = 10u;
const DWKR: u32 = 11u;
const ISOPHOTE: u32 = 12u;
const TOPO: u32 = 13u;
const SILHOUETTE: u32 = 14u;
const CREASE: u32 = 15u;
const MATERIAL: u32 = 16u;
const INTERSECTION: u32 = 17u;

// Sign bits of a vertex's view fields: `linedraw_core::view::sign`.
const NDOTV_POS: u32 = 1u;
const NDOTV_NEG: u32 = 2u;
const KR_POS: u32 = 4u;
const KR_NEG: u32 = 8u;
const SCTEST_POS: u32 = 16u;

// A segment end on no mesh edge: `linedraw_core::NO_EDGE`.
const NO_EDGE: u32 = 0xffffffffu;

// glam's Vec3::dot: (x·x') + (y·y') + (z·z'), left to right.
fn fdot(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// NaN test on the bits, so that no compiler assumption about NaN can remove it.
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}
