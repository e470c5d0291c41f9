//! Counter-based random numbers: a run's noise does not depend on order or threads.

/// A counter-based uniform number in [0, 1) from (seed, agent, step, k): the
/// casual force does not depend on the order or the thread agents are stepped on.
pub fn hash_uniform(seed: u64, agent: u32, step: u64, k: u64) -> f64 {
    let mut z = seed
        ^ (agent as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ step.wrapping_mul(0xBF58_476D_1CE4_E5B9)
        ^ k.wrapping_mul(0x94D0_49BB_1331_11EB);
    // splitmix64 finaliser
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}
