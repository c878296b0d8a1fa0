//! Random numbers and sampling helpers of the reference renderer.
//!
//! Every pixel sample gets its own generator seeded from (seed, pixel, sample), so an image is
//! the same whatever the thread count or scheduling, and a different `--seed` gives independent
//! noise.

use glam::Vec3;

/// PCG32 (O'Neill 2014, "PCG: A family of simple fast space-efficient statistically good
/// algorithms for random number generation"), XSH-RR output.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
    inc: u64,
}

impl Rng {
    /// A generator for stream `stream` of seed `seed`.
    pub fn new(seed: u64, stream: u64) -> Rng {
        let mut rng = Rng {
            state: 0,
            inc: (mix(stream ^ 0x9e37_79b9_7f4a_7c15) << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(mix(seed));
        rng.next_u32();
        rng
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        // 24 random mantissa bits: exactly representable, never 1.0.
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

/// SplitMix64's finaliser: decorrelates nearby integers (pixel indices) before seeding.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// An orthonormal basis (t, b) completing the unit vector `n` (Duff et al. 2017, "Building an
/// orthonormal basis, revisited").
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A radius with pdf `sigma exp(-sigma r)` on [0, inf) (METHOD.md section 5).
pub fn sample_exponential(sigma: f32, u: f32) -> f32 {
    // 1 - u is in (0, 1], so the logarithm is finite.
    -(1.0 - u).ln() / sigma
}

/// The area density on a plane of a point at distance `r` from the disk centre when the radius
/// has pdf `sigma exp(-sigma r)` and the angle is uniform: `sigma exp(-sigma r) / (2 pi r)`.
pub fn exponential_area_pdf(sigma: f32, r: f32) -> f32 {
    sigma * (-sigma * r).exp() / (2.0 * std::f32::consts::PI * r.max(1e-30))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_numbers_have_the_right_mean_and_streams_differ() {
        let mut a = Rng::new(3, 0);
        let mut b = Rng::new(3, 1);
        let n = 100_000;
        let mean = (0..n).map(|_| a.f32() as f64).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        let same = (0..100).filter(|_| a.next_u32() == b.next_u32()).count();
        assert!(same < 3);
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.4, 0.1).normalize()] {
            let (t, b) = basis(n);
            assert!(t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6 && t.dot(b).abs() < 1e-6);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn exponential_radius_has_mean_one_over_sigma() {
        let mut rng = Rng::new(1, 2);
        let sigma = 2.5;
        let n = 100_000;
        let mean = (0..n)
            .map(|_| sample_exponential(sigma, rng.f32()) as f64)
            .sum::<f64>()
            / n as f64;
        assert!((mean * sigma as f64 - 1.0).abs() < 0.02, "{mean}");
    }
}
