//! The Henyey-Greenstein phase function of the media in [`super`]: its value for next-event
//! estimation and exact importance sampling for the random walk (Henyey and Greenstein 1941;
//! the inversion is pbrt-v3's, section 15.2.3).
//!
//! The photon simulation `bssrdf::montecarlo` samples the same distribution with its own f64
//! code; the two are kept apart on purpose, so that the slab tests compare two independent
//! implementations.

use crate::reference::sampling::basis;
use glam::Vec3;
use std::f32::consts::PI;

/// `p(cos) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^(3/2))` (1/sr), with `cos` the cosine between
/// the direction of travel before and after scattering (g > 0 scatters forward).
pub fn hg(cos: f32, g: f32) -> f32 {
    let denom = (1.0 + g * g - 2.0 * g * cos).max(1e-12);
    (1.0 - g * g) / (4.0 * PI * denom * denom.sqrt())
}

/// A new direction of travel after scattering from direction `d` (unit), distributed exactly as
/// [`hg`] (so the sample's weight is 1); `u1`, `u2` uniform in [0, 1).
pub fn sample_hg(d: Vec3, g: f32, u1: f32, u2: f32) -> Vec3 {
    let cos = if g.abs() < 1e-3 {
        1.0 - 2.0 * u1
    } else {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u1);
        ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
    };
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = 2.0 * PI * u2;
    let (t, b) = basis(d);
    (t * (sin * phi.cos()) + b * (sin * phi.sin()) + d * cos).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg32;

    /// Samples land in each band of the scattering angle as often as the integral of `hg` over
    /// the band says, and their mean cosine is `g`.
    #[test]
    fn samples_follow_the_phase_function() {
        let d = Vec3::new(0.3, -0.5, 0.8).normalize();
        for g in [-0.6f32, 0.0, 0.4, 0.9] {
            let mut rng = Pcg32::new(5, 0);
            let bands = 10;
            let n = 200_000;
            let mut count = vec![0u32; bands];
            let mut mean = 0.0f64;
            for _ in 0..n {
                let w = sample_hg(d, g, rng.f32(), rng.f32());
                let cos = w.dot(d).clamp(-1.0, 1.0);
                mean += cos as f64;
                count[(((cos + 1.0) * 0.5 * bands as f32) as usize).min(bands - 1)] += 1;
            }
            mean /= n as f64;
            assert!((mean - g as f64).abs() < 0.01, "g {g}: mean cosine {mean}");
            for (k, &c) in count.iter().enumerate() {
                // Integral of hg over the band, 2 pi Integral p(mu) dmu by the midpoint rule.
                let steps = 2000;
                let (lo, hi) = (
                    -1.0 + 2.0 * k as f32 / bands as f32,
                    -1.0 + 2.0 * (k + 1) as f32 / bands as f32,
                );
                let h = (hi - lo) / steps as f32;
                let p: f32 = (0..steps)
                    .map(|i| 2.0 * PI * hg(lo + (i as f32 + 0.5) * h, g) * h)
                    .sum();
                let got = c as f32 / n as f32;
                let sigma = (p * (1.0 - p) / n as f32).sqrt();
                assert!(
                    (got - p).abs() < 5.0 * sigma + 1e-4,
                    "g {g}, band {k}: sampled {got}, integral {p}"
                );
            }
        }
    }
}
