//! Tests of the disk patterns and of the disk sampler's warp and weights against their
//! definitions.

use super::disk::*;
use super::pattern::*;
use crate::bssrdf::DISK_MIX_FLOOR;
use crate::rng::SplitMix64;

#[test]
fn patterns_are_in_the_unit_square_and_sized() {
    for kind in PatternKind::ALL {
        let p = disk_pattern(kind, 200, 7);
        assert_eq!(p.len(), 200, "{kind:?}");
        assert!(
            p.iter().flatten().all(|&v| (0.0..1.0).contains(&v)),
            "{kind:?}"
        );
    }
    assert!(disk_pattern(PatternKind::BlueNoise, 0, 1).is_empty());
    assert_eq!(disk_pattern(PatternKind::BlueNoise, 2, 1).len(), 2);
}

/// Lloyd relaxation must spread the points: the smallest toroidal distance between two
/// points of a relaxed set is far above that of random points (for 256 uniform random points
/// it is typically ~0.003; an ideal hexagonal packing gives ~0.067).
#[test]
fn blue_noise_spreads_points() {
    let min_dist = |p: &[[f32; 2]]| {
        let mut best = f32::MAX;
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let d = |a: f32, b: f32| {
                    let t = (a - b).abs();
                    t.min(1.0 - t)
                };
                let dx = d(p[i][0], p[j][0]);
                let dy = d(p[i][1], p[j][1]);
                best = best.min((dx * dx + dy * dy).sqrt());
            }
        }
        best
    };
    let blue = min_dist(&disk_pattern(PatternKind::BlueNoise, 256, 3));
    let random = min_dist(&disk_pattern(PatternKind::Random, 256, 3));
    assert!(blue > 0.04, "relaxed minimum distance {blue}");
    assert!(blue > 5.0 * random, "relaxed {blue} vs random {random}");
}

/// The radial CDF `G(r)` of the sampler from its definition (the mixture of exponentials
/// with weights `mix`, truncated at `R'`), and the area density `G'(r) / (2 theta r)` by a
/// central difference, with the arc's half-width `theta` from the law of cosines;
/// independent of `warp`'s weight formula.
fn radial(
    sigma: [f32; DISK_COMPONENTS],
    mix: [f32; DISK_COMPONENTS],
    truncated: f32,
    bound: Bound,
    r: f64,
) -> (f64, f64) {
    let truncated = f64::from(truncated);
    let cdf = |r: f64| -> f64 {
        (0..DISK_COMPONENTS)
            .map(|k| {
                let s = f64::from(sigma[k]);
                f64::from(mix[k]) * (1.0 - (-s * r).exp()) / (1.0 - (-s * truncated).exp())
            })
            .sum()
    };
    let (b, big) = (f64::from(bound.offset), f64::from(bound.radius));
    let theta = if r + b <= big {
        std::f64::consts::PI
    } else {
        ((r * r + b * b - big * big) / (2.0 * r * b)).acos()
    };
    let h = 1e-6 * truncated;
    let density = (cdf(r + h) - cdf(r - h)) / (2.0 * h) / (2.0 * theta * r);
    (cdf(r), density)
}

#[test]
fn warp_inverts_the_radial_cdf_and_weights_by_its_density() {
    let radius = 3.0;
    // Grey, coloured, and rate ratios of 12 to 300 (ketchup's channels differ by about 12),
    // with a near field 4 to 40 times shorter than the shortest channel; equal and uneven
    // weights (down to the floor), with and without the near field; no bound, one that
    // truncates the radius and one that also cuts the circles' arcs.
    let rates = [
        [2.0, 2.0, 2.0, 8.0],
        [2.0, 5.0, 9.0, 40.0],
        [2.0, 21.0, 24.0, 100.0],
        [0.5, 5.0, 50.0, 200.0],
        [0.5, 0.6, 150.0, 25.0],
    ];
    let mixes = [
        EQUAL_MIX,
        [0.8, 0.1, 0.1, 0.0],
        [0.075, 0.075, 0.6, 0.25],
        [0.2, 0.5, 0.05, 0.25],
    ];
    let bounds = [
        Bound::NONE,
        Bound {
            offset: 0.0,
            radius: 1.5,
        },
        Bound {
            offset: 1.0,
            radius: 1.2,
        },
    ];
    for sigma in rates {
        for mix in mixes {
            for bound in bounds {
                let disk = Disk::new(sigma, mix, radius, bound);
                let truncated = radius.min(bound.offset + bound.radius);
                let s = disk.warp([0.999_999, 0.75]);
                assert!(
                    s.r < truncated && s.r > 0.9 * truncated,
                    "{sigma:?} {mix:?} {bound:?}: r {}",
                    s.r
                );
                for i in 1..200 {
                    let u1 = i as f32 / 200.0;
                    let w = disk.warp([u1, 0.75]);
                    let (cdf, pdf) = radial(sigma, mix, truncated, bound, w.r as f64);
                    // The residual of the inverse CDF after the Newton steps: f32 rounding.
                    assert!(
                        (cdf - u1 as f64).abs() < 4e-6,
                        "{sigma:?} {mix:?} {bound:?}, u1 {u1}: G(r) = {cdf}"
                    );
                    assert!(
                        (w.weight as f64 * pdf - 1.0).abs() < 2e-4,
                        "{sigma:?} {mix:?} {bound:?}, u1 {u1}: weight {} against 1 / pdf {}",
                        w.weight,
                        1.0 / pdf
                    );
                    // The sample lies inside the bounding circle, at the arc's three
                    // quarters.
                    let (x, y) = (w.r * w.phi.cos(), w.r * w.phi.sin());
                    let inside = (x - bound.offset).hypot(y);
                    assert!(
                        inside <= bound.radius * (1.0 + 1e-5),
                        "{bound:?}: r {}, phi {} is {inside} from the centre",
                        w.r,
                        w.phi
                    );
                }
            }
        }
    }
}

/// The weights: a bright channel takes the samples of a dark one (ketchup: red carries most
/// of the luminance), no channel falls below the floor, the near field takes its share only
/// where `x_o` is lit, and they sum to 1.
#[test]
fn weights_follow_the_luminance_share() {
    let ketchup = crate::bssrdf::MaterialRaw::new(
        &lucent_formats::material::preset("ketchup")
            .expect("ketchup is a preset")
            .medium,
    );
    for lit in [false, true] {
        let w = disk_mix(&ketchup, lit);
        let near = if lit { DISK_NEAR_FIELD } else { 0.0 };
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{w:?}");
        assert_eq!(w[3], near);
        assert!(w[0] > 0.6 * (1.0 - near), "{w:?}");
        for k in 1..3 {
            assert!(w[k] >= DISK_MIX_FLOOR * (1.0 - near) * 0.999, "{w:?}");
        }
    }
}

/// Step 1 and 2 of the module header keep the default pattern's nets: every aligned window of
/// N = 2^m points of it, digitally shifted by any mask, puts exactly one point in every
/// elementary box `2^-a x 2^-(m - a)` of the square; and every window starts inside the pattern
/// on a multiple of the power of two at or above N.
#[test]
fn shifted_sobol_windows_are_nets() {
    let pattern = disk_pattern(PatternKind::Sobol, 1000, 3);
    let mut rng = SplitMix64::new(9);
    for m in 0..=5u32 {
        let n = 1usize << m;
        for _ in 0..50 {
            let offset = FrameOffset::random(&mut rng, pattern.len(), n);
            assert_eq!(offset.start % n, 0);
            assert!(offset.start + n <= pattern.len());
            let points: Vec<[f32; 2]> = (0..n)
                .map(|j| digital_shift(pattern[offset.start + j], offset.mask))
                .collect();
            for a in 0..=m {
                let mut boxes = vec![0u32; n];
                for p in &points {
                    let x = (p[0] * (1u32 << a) as f32) as usize;
                    let y = (p[1] * (1u32 << (m - a)) as f32) as usize;
                    boxes[(x << (m - a)) | y] += 1;
                }
                assert!(
                    boxes.iter().all(|&c| c == 1),
                    "N = {n}, boxes 2^-{a} x 2^-{}: counts {boxes:?}",
                    m - a
                );
            }
        }
    }
    // A window larger than the pattern starts at 0 (and wraps).
    assert_eq!(window_start(12345, 20, 32), 0);
}
