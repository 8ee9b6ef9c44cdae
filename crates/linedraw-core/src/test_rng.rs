//! A deterministic stream of pseudo-random bits for the unit tests (xorshift64).

/// The xorshift64 stream from `seed` (non-zero): each call the next 64 bits.
pub(crate) fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    }
}
