//! Cache hints for the passes over vertices or faces that gather scattered data (the
//! preparation's per-vertex sums, its per-face fits, the edge construction). Those passes read,
//! for each item, the data of its faces or vertices, which lie scattered over other arrays:
//! each cache miss there stalls the pass. Asking for the lines of an item a few steps ahead
//! ([`AHEAD`]) overlaps those misses with the work on the current one. Hints change no result.
//! A leaf module: it imports nothing of the crate.

/// How many vertices ahead the per-vertex passes ask for their faces' data.
pub(crate) const AHEAD: usize = 8;

/// How many chunks of eight faces ahead the per-face passes of the preparation (normals,
/// curvature, derivative of curvature) ask for their vertices' data.
pub(crate) const CHUNKS_AHEAD: usize = 2;

/// The `len` items of `items` from `start` on, fewer at its end, none past it: the block a
/// pass asks the cache for while it works on an earlier one.
#[inline(always)]
pub(crate) fn ahead<T>(items: &[T], start: usize, len: usize) -> &[T] {
    items
        .get(start..(start + len).min(items.len()))
        .unwrap_or(&[])
}

/// Asks the cache for the line holding `x` (a hint only; nothing where `x` is None or the
/// target has no prefetch instruction).
#[inline(always)]
pub(crate) fn hint<T>(x: Option<&T>) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
    #[cfg(target_arch = "x86_64")]
    if let Some(x) = x {
        // SAFETY: SSE is part of x86-64's baseline, and a prefetch only hints the cache (it
        // reads nothing, and `x` is a valid reference anyway).
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                (x as *const T).cast(),
            )
        };
    }
}
