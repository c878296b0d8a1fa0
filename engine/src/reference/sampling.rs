//! Sampling helpers of the reference renderer: the exponential radius and its area density, and
//! an orthonormal basis (the random numbers come from [`crate::rng::Pcg32`]).

use glam::Vec3;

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
    use crate::rng::Pcg32;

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
        let mut rng = Pcg32::new(1, 2);
        let sigma = 2.5;
        let n = 100_000;
        let mean = (0..n)
            .map(|_| sample_exponential(sigma, rng.f32()) as f64)
            .sum::<f64>()
            / n as f64;
        assert!((mean * sigma as f64 - 1.0).abs() < 0.02, "{mean}");
    }
}
