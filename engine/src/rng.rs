//! Random and low-discrepancy numbers: every generator, hash and sequence the engine's CPU code
//! draws from, one implementation each (as pbrt-v4 keeps one rng, one hash and one
//! low-discrepancy module).
//!
//! - [`mix64`] and [`SplitMix64`] (Steele, Lea and Flood 2014, "Fast splittable pseudorandom
//!   number generators"): hashing seeds and indices, the disk patterns' random points, the
//!   importer's scramble masks;
//! - [`Pcg32`] (O'Neill 2014, "PCG: A family of simple fast space-efficient statistically good
//!   algorithms for random number generation", XSH-RR output): one stream per pixel sample of the
//!   reference renderer and the path tracer;
//! - [`Xoshiro256StarStar`] (Blackman and Vigna 2021, "Scrambled linear pseudorandom number
//!   generators"): the photon batches of the Monte Carlo BSSRDF simulation;
//! - [`radical_inverse`] (Halton sequence; its one implementation is in
//!   `lucent_formats::lowdiscrepancy`, which the scene's direction lattice needs) and
//!   [`sobol_points`] (the digitally shifted Sobol' (0, 2)-sequence of the environment importer).
//!
//! The GPU draws its own numbers (the PCG hash of `shaders/wgsl/inc/frame.wgsl`); nothing here
//! has to match it bit for bit.

pub use lucent_formats::lowdiscrepancy::radical_inverse;

/// The SplitMix64 increment: 2^64 divided by the golden ratio, an odd Weyl-sequence step.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output for state `z`: one Weyl step then the finaliser. Nearby inputs (pixel
/// indices, seeds 1, 2, 3) give unrelated outputs, so it decorrelates them before seeding.
pub fn mix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(GOLDEN_GAMMA);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `u64` bits to a uniform `[0, 1)` double with 53 random bits (exactly representable, never 1).
fn unit_f64(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// SplitMix64: a small, fast, well-mixed 64-bit generator for reproducible patterns and tests.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        let out = mix64(self.0);
        self.0 = self.0.wrapping_add(GOLDEN_GAMMA);
        out
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        unit_f64(self.next_u64())
    }
}

/// PCG32 (XSH-RR): 64-bit LCG state, 32-bit permuted output, 2^63 selectable streams.
#[derive(Debug, Clone)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    /// The LCG multiplier of PCG's reference implementation.
    const MULTIPLIER: u64 = 6_364_136_223_846_793_005;

    /// A generator for stream `stream` of seed `seed`; both are hashed with [`mix64`] first, so
    /// neighbouring pixels' streams are unrelated.
    pub fn new(seed: u64, stream: u64) -> Pcg32 {
        Pcg32::from_state(mix64(seed), mix64(stream ^ GOLDEN_GAMMA))
    }

    /// O'Neill's `pcg32_srandom_r(initstate, initseq)`: the reference seeding, unhashed.
    pub fn from_state(initstate: u64, initseq: u64) -> Pcg32 {
        let mut rng = Pcg32 {
            state: 0,
            inc: (initseq << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(initstate);
        rng.next_u32();
        rng
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(Pcg32::MULTIPLIER).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in `[0, 1)`: 24 random mantissa bits, exactly representable, never 1.0.
    pub fn f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

/// xoshiro256**: 256 bits of state, fast 64-bit output, for long photon simulations.
#[derive(Debug, Clone)]
pub struct Xoshiro256StarStar {
    s: [u64; 4],
}

impl Xoshiro256StarStar {
    /// A generator for stream `stream` of seed `seed`: the state is four SplitMix64 outputs, as
    /// the xoshiro authors recommend (an all-zero state would be a fixed point).
    pub fn new(seed: u64, stream: u64) -> Xoshiro256StarStar {
        let mut seeder = SplitMix64::new(seed ^ stream.wrapping_mul(GOLDEN_GAMMA));
        Xoshiro256StarStar::from_state([
            seeder.next_u64(),
            seeder.next_u64(),
            seeder.next_u64(),
            seeder.next_u64(),
        ])
    }

    /// A generator with the given raw state (not all zero).
    pub fn from_state(s: [u64; 4]) -> Xoshiro256StarStar {
        Xoshiro256StarStar { s }
    }

    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        unit_f64(self.next_u64())
    }
}

/// Second dimension of the Sobol' sequence (generator matrix: Pascal's triangle mod 2); the
/// first is the base-2 radical inverse, `i.reverse_bits()` in 32-bit fixed point.
fn sobol2(mut i: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut r = 0;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

/// `count` points of the 2D Sobol' (0, 2)-sequence in `[0, 1)^2` with a digital (XOR) shift from
/// `seed`. The shift keeps the net property: the first 2^m points put exactly one point in every
/// elementary box of area 2^-m, whatever the seed.
pub fn sobol_points(count: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut masks = SplitMix64::new(seed);
    let m1 = masks.next_u64() as u32;
    let m2 = masks.next_u64() as u32;
    let scale = 1.0 / 4_294_967_296.0;
    (0..count as u32)
        .map(|i| {
            [
                f64::from(i.reverse_bits() ^ m1) * scale,
                f64::from(sobol2(i) ^ m2) * scale,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_outputs() {
        // The first outputs of Vigna's splitmix64.c for seed 1234567.
        let mut rng = SplitMix64::new(1_234_567);
        let got: Vec<u64> = (0..5).map(|_| rng.next_u64()).collect();
        assert_eq!(
            got,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423,
                4_593_380_528_125_082_431,
                16_408_922_859_458_223_821,
            ]
        );
        assert_eq!(mix64(1_234_567), got[0]);
    }

    #[test]
    fn pcg32_matches_the_reference_demo() {
        // pcg32-demo of the PCG C library: pcg32_srandom_r(42, 54), first six outputs.
        let mut rng = Pcg32::from_state(42, 54);
        let got: Vec<u32> = (0..6).map(|_| rng.next_u32()).collect();
        assert_eq!(
            got,
            [
                0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e
            ]
        );
    }

    #[test]
    fn xoshiro256starstar_matches_the_reference_outputs() {
        // xoshiro256starstar.c from the state [1, 2, 3, 4] (the rand_xoshiro crate's vector).
        let mut rng = Xoshiro256StarStar::from_state([1, 2, 3, 4]);
        let got: Vec<u64> = (0..10).map(|_| rng.next_u64()).collect();
        assert_eq!(
            got,
            [
                11520,
                0,
                1509978240,
                1215971899390074240,
                1216172134540287360,
                607988272756665600,
                16172922978634559625,
                8476171486693032832,
                10595114339597558777,
                2904607092377533576,
            ]
        );
    }

    #[test]
    fn uniform_numbers_have_the_right_mean_and_streams_differ() {
        let n = 100_000;
        let mut a = Pcg32::new(3, 0);
        let mut b = Pcg32::new(3, 1);
        let mean = (0..n).map(|_| f64::from(a.f32())).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        let same = (0..100).filter(|_| a.next_u32() == b.next_u32()).count();
        assert!(same < 3);
        let mut s = SplitMix64::new(9);
        let mean = (0..n).map(|_| s.next_f64()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        let mut x = Xoshiro256StarStar::new(9, 0);
        let mut y = Xoshiro256StarStar::new(9, 1);
        let mean = (0..n).map(|_| x.next_f64()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert!((0..100).filter(|_| x.next_u64() == y.next_u64()).count() < 3);
    }

    #[test]
    fn sobol_points_are_a_net_for_every_seed() {
        // 16 points: one in each of the 4 x 4 boxes (and each 16 x 1, 1 x 16 strip).
        for seed in [0, 1, 77] {
            let pts = sobol_points(16, seed);
            for (bx, by) in [(4, 4), (16, 1), (1, 16), (2, 8), (8, 2)] {
                let mut seen = vec![0; 16];
                for p in &pts {
                    seen[(p[0] * bx as f64) as usize * by + (p[1] * by as f64) as usize] += 1;
                }
                assert!(
                    seen.iter().all(|&c| c == 1),
                    "seed {seed} boxes {bx}x{by}: {seen:?}"
                );
            }
        }
    }
}
