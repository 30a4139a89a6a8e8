//! Seeds derived from seeds: the one mixing function every layer uses, so that a stream
//! apart (an episode's, an agent's, a subject's) is a function of its parent seed alone.

/// SplitMix64: a well-mixed 64-bit hash, used to derive independent seeds.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
