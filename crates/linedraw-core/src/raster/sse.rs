//! Four-pixel SSE2 steps shared by the depth pass ([`super::depth`]'s `span4`) and the line
//! drawing ([`super::draw`]'s `cover4`). SSE2 is part of x86-64, so nothing is checked at run
//! time.

use std::arch::x86_64::*;

/// The pixels `x .. x + 4` of a row span whose first column past the end is `end` (in every
/// lane): the mask of those before `end` and their centres `i + 0.5`, each lane the scalar
/// `i as f32 + 0.5`.
#[inline(always)]
pub(super) fn centres(x: usize, end: __m128i) -> (__m128, __m128) {
    // SAFETY: SSE2 is part of x86-64.
    unsafe {
        let i = _mm_add_epi32(_mm_set1_epi32(x as i32), _mm_setr_epi32(0, 1, 2, 3));
        (
            _mm_castsi128_ps(_mm_cmplt_epi32(i, end)),
            _mm_add_ps(_mm_cvtepi32_ps(i), _mm_set1_ps(0.5)),
        )
    }
}

/// `new` in the lanes of `mask`, `old` elsewhere (bit for bit: floats or integers alike).
#[inline(always)]
pub(super) fn select(mask: __m128, new: __m128, old: __m128) -> __m128 {
    // SAFETY: SSE2 is part of x86-64.
    unsafe { _mm_or_ps(_mm_and_ps(mask, new), _mm_andnot_ps(mask, old)) }
}
