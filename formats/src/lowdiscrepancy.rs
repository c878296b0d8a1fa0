//! The radical inverse, the one low-discrepancy primitive below the engine: the scene's Halton
//! K-direction lattice needs it here, and `lucent_engine::rng` re-exports it for the disk
//! patterns, so both use the same digits.

/// Van der Corput radical inverse of `i` in `base` (`base` at least 2): the digits of `i` in
/// `base` mirrored about the radix point, in `[0, 1)`. Successive `i` fill `[0, 1)` evenly; two
/// coprime bases make the Halton sequence (Halton 1960).
///
/// Each digit's weight is divided down rather than multiplied by `1 / base`, so base-3 weights
/// carry no accumulated rounding of `1 / 3`.
pub fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let mut weight = 1.0 / base as f64;
    let mut result = 0.0;
    while i > 0 {
        result += (i % base) as f64 * weight;
        i /= base;
        weight /= base as f64;
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_are_mirrored_about_the_radix_point() {
        // 6 = 110 in base 2 -> 0.011 = 3/8; 7 = 21 in base 3 -> 0.12 = 1/3 + 2/9 = 5/9.
        assert_eq!(radical_inverse(6, 2), 0.375);
        assert!((radical_inverse(7, 3) - 5.0 / 9.0).abs() < 1e-15);
        assert_eq!(radical_inverse(0, 5), 0.0);
        // The first 3^4 base-3 values are exactly the 81 multiples of 1/81 (a permutation).
        let mut k: Vec<u64> = (0..81)
            .map(|i| (radical_inverse(i, 3) * 81.0).round() as u64)
            .collect();
        k.sort_unstable();
        assert_eq!(k, (0..81).collect::<Vec<u64>>());
    }
}
