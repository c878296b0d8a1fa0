//! The accumulation pass's disk sampling (METHOD.md section 5): the precomputed patterns of
//! M points ([`pattern`]), made once per scene and uploaded, and the disk sampler that warps
//! them per texel and frame ([`disk`], the CPU twin of `inc/disk.wgsl`).
//!
//! The pass integrates `T S_d` over a disk of radius `R` around the light-map projection of each
//! radiance-map texel, with N samples per texel per light per frame. Instead of drawing fresh
//! random numbers on the GPU, a pattern of M points is computed once here and uploaded.
//!
//! # The form the shader consumes
//!
//! [`pattern::disk_pattern`] returns M points `(u1, u2)` in `[0, 1)^2`, the *unwarped* sample space. For
//! texel `t` in frame `f` the shader:
//!
//! 1. takes N consecutive points `pattern[(start + j) % M]`, `j = 0..N`, with `start` a
//!    multiple of the power of two `P >= N` hashed from `t` and `f` ([`pattern::window_start`]): with the
//!    default pattern, the Sobol' (0, 2)-sequence, every such window of `P = N` points is a
//!    `(0, m, 2)`-net, one point in each elementary box `2^-a x 2^-(m - a)` (Niederreiter 1992,
//!    ch. 4), so the radii and the angles are stratified at once and jointly;
//! 2. shifts them digitally by a random mask `(d1, d2)` of 24 bits hashed from `t` and `f`:
//!    every coordinate's 24 fixed-point bits are XORed with its mask ([`pattern::digital_shift`]). A
//!    digital shift keeps the net property (it permutes the elementary boxes), and every shifted
//!    point is uniform on the `2^-24` grid of `[0, 1)^2`, which is what makes the estimator
//!    unbiased for any pattern;
//! 3. warps each point with [`disk::Disk::warp`]: the angle from `u2`, the radius from the
//!    inverse at `u1` of the CDF of a mixture of exponential pdfs (the three channels' ranges,
//!    weighted by their share of the luminance, and the near field), truncated where the
//!    object's bounding sphere ends (see [`disk::Disk`]);
//!    the weight is the inverse of the area density, and the estimate is
//!    `sum weight * f(r, phi) / N`. The disk's point is then mapped onto the light's plane by a
//!    [`disk::Squash`] along the tilt of the surface the light enters by, which multiplies the weight
//!    by its factor.
//!
//! [`disk::estimate`] is the CPU twin of those three steps (the squash is the integrand's to apply,
//! as `tests/tests/sampling.rs` does); the measurements and tests use it, and
//! `engine/src/gpu/twin_tests.rs` compares [`disk::Disk::warp`] with the WGSL sampler.

pub mod disk;
pub mod pattern;

#[cfg(test)]
mod tests;
