//! The WGSL twins against their CPU versions on the same inputs, on the shared test device:
//! the dipoles (`inc/bssrdf.wgsl`, run by `bssrdf_eval.wgsl`) against `crate::bssrdf` on random
//! planes and spheres plus the edge cases of the BSSRDF issue, the tabulated model
//! (`inc/tabulated.wgsl`) against `crate::bssrdf::tabulated` on the same geometry, the shading
//! functions (`inc/shading.wgsl`, run by `shading_eval.wgsl`) against `crate::shading`, and the
//! disk sampler (`inc/disk.wgsl`, run by `disk_eval.wgsl`) against `crate::sampling::disk::Disk`.

use super::raw::{LightRaw, constants};
use super::twin::{
    DiskCaseRaw, EvalCaseRaw, GpuEvaluator, MODEL_DIRECTIONAL, MODEL_STANDARD, MODEL_TABULATED,
    ShadingCaseRaw, eval_disk, eval_shading,
};
use crate::bssrdf::tabulated::{Slab, sd_tabulated};
use crate::bssrdf::{MaterialRaw, sampling_sigma, sd_directional, sd_standard};
use crate::extract::LightData;
use crate::rng::{Pcg32, SplitMix64};
use crate::sampling::disk::{Bound, Disk, EQUAL_MIX, disk_mix, disk_rates};
use crate::sampling::pattern::{digital_shift, window_start};
use crate::shading;
use crate::world::{DirectionalLight, PointLight};
use glam::Vec3;
use lucent_formats::material::preset;

/// Deterministic random test geometry.
struct GeometryRng(Pcg32);

impl GeometryRng {
    fn f(&mut self) -> f32 {
        self.0.f32()
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.f(), self.f(), self.f()) * 2.0 - 1.0;
            let l2 = v.length_squared();
            if l2 > 1e-4 && l2 <= 1.0 {
                return v / l2.sqrt();
            }
        }
    }
    /// A direction in the hemisphere around `n`.
    fn hemi(&mut self, n: Vec3) -> Vec3 {
        let v = self.unit();
        if v.dot(n) < 0.0 { -v } else { v }
    }
}

/// A geometric configuration `(x_i, n_i, w_i, x_o, n_o)` and a label for failures.
type Geometry = (Vec3, Vec3, Vec3, Vec3, Vec3, &'static str);

fn geometries(rng: &mut GeometryRng, range: f32) -> Vec<Geometry> {
    let mut out = Vec::new();
    // Random planes: both points on one plane, light from the upper hemisphere.
    for _ in 0..150 {
        let n = rng.unit();
        let t = n.any_orthonormal_vector();
        let b = n.cross(t);
        let xi = rng.unit() * range;
        let (u, v) = (rng.f() * 2.0 - 1.0, rng.f() * 2.0 - 1.0);
        let xo = xi + (t * u + b * v) * range;
        out.push((xi, n, rng.hemi(n), xo, n, "plane"));
    }
    // Random spheres: radial normals; pairs include points behind each other's tangent plane and
    // back-lit configurations (mu0 <= 0) on the far side.
    for k in 0..150 {
        let radius = if k % 2 == 0 { range } else { 0.2 * range };
        let ni = rng.unit();
        let no = rng.unit();
        out.push((ni * radius, ni, rng.hemi(ni), no * radius, no, "sphere"));
    }
    let n = Vec3::Z;
    let t = Vec3::X;
    let oblique = Vec3::new(-0.6, 0.0, 0.8);
    // r -> 0: the same point, and points a millionth of the range apart.
    out.push((Vec3::ZERO, n, n, Vec3::ZERO, n, "r = 0"));
    out.push((Vec3::ZERO, n, oblique, Vec3::ZERO, n, "r = 0 oblique"));
    out.push((Vec3::ZERO, n, oblique, t * 1e-6 * range, n, "r tiny"));
    out.push((Vec3::ZERO, n, oblique, -t * 1e-4 * range, n, "r small"));
    // Grazing incidence: the light in the tangent plane, and just above it.
    for (xo, label) in [
        (t * 0.1 * range, "grazing"),
        (-t * 0.1 * range, "grazing back"),
    ] {
        out.push((Vec3::ZERO, n, Vec3::new(-1.0, 0.0, 0.0), xo, n, label));
        out.push((
            Vec3::ZERO,
            n,
            Vec3::new(-1.0, 0.0, 1e-4).normalize(),
            xo,
            n,
            label,
        ));
    }
    // Back-lit: x_o's normal faces along the refracted ray (mu0 <= 0), and exactly across it.
    out.push((Vec3::ZERO, n, n, -n * 0.5 * range, -n, "back-lit"));
    out.push((
        Vec3::ZERO,
        n,
        oblique,
        Vec3::new(0.3, 0.0, -0.5) * range,
        -n,
        "back-lit oblique",
    ));
    out.push((Vec3::ZERO, n, n, t * 0.3 * range, t, "mu0 = 0"));
    // x_o behind x_i's tangent plane, normal still up (a crease).
    out.push((
        Vec3::ZERO,
        n,
        oblique,
        Vec3::new(0.2, 0.1, -0.3) * range,
        n,
        "behind tangent plane",
    ));
    // x_o straight below x_i (x parallel to n_i: the modified normal falls back to n_i).
    out.push((
        Vec3::ZERO,
        n,
        oblique,
        -n * 0.4 * range,
        n,
        "x parallel to n_i",
    ));
    out
}

#[test]
fn wgsl_dipoles_match_the_cpu_twins() {
    let ctx = super::test_context();
    let mut media = Vec::new();
    for name in [
        "potato",
        "marble",
        "ketchup",
        "skin1",
        "coffee",
        "spectralon",
        "merlot",
        "beer",
    ] {
        media.push((name, preset(name).expect("preset").medium));
    }
    // A scene-unit conversion (1 unit = 100 mm multiplies the coefficients by 100).
    media.push((
        "potato x100",
        preset("potato").expect("preset").medium.scaled(100.0),
    ));
    let materials: Vec<MaterialRaw> = media.iter().map(|(_, m)| MaterialRaw::new(m)).collect();
    let mut rng = GeometryRng(Pcg32::new(7, 0));
    let mut cases = Vec::new();
    let mut labels = Vec::new();
    for (k, m) in materials.iter().enumerate() {
        // Geometry up to a few scattering ranges (spectralon and merlot: their mean free path).
        let range = (4.0 / sampling_sigma(m)).min(200.0 / (3.0 * m.d[0]).max(1e-3));
        for (xi, ni, wi, xo, no, label) in geometries(&mut rng, range) {
            for model in [MODEL_DIRECTIONAL, MODEL_STANDARD] {
                cases.push(EvalCaseRaw {
                    xi: xi.to_array(),
                    material: k as u32,
                    ni: ni.to_array(),
                    model,
                    wi: wi.extend(0.0).to_array(),
                    xo: xo.extend(0.0).to_array(),
                    no: no.extend(0.0).to_array(),
                });
                labels.push(label);
            }
        }
    }
    let evaluator = GpuEvaluator::new(ctx, &materials, &cases).expect("evaluation pass");
    let gpu = evaluator.evaluate(ctx).expect("GPU results");
    let cpu: Vec<Vec3> = cases
        .iter()
        .map(|c| {
            let m = &materials[c.material as usize];
            let v = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
            if c.model == MODEL_DIRECTIONAL {
                sd_directional(m, c.xi.into(), c.ni.into(), v(c.wi), v(c.xo), v(c.no))
            } else {
                sd_standard(m, c.xi.into(), v(c.xo))
            }
        })
        .collect();
    // The largest value per (material, model, channel) sets the significance threshold.
    let key = |c: &EvalCaseRaw| (c.material * 2 + c.model) as usize;
    let mut max = vec![[0f32; 3]; materials.len() * 2];
    for (c, s) in cases.iter().zip(&cpu) {
        for ch in 0..3 {
            max[key(c)][ch] = max[key(c)][ch].max(s[ch]);
        }
    }
    let mut worst = 0f32;
    let mut compared = 0;
    for (i, c) in cases.iter().enumerate() {
        for ch in 0..3 {
            let (g, s) = (gpu[i][ch], cpu[i][ch]);
            assert!(
                g.is_finite() && s.is_finite() && g >= 0.0 && s >= 0.0,
                "case {i} ({}, {}, model {}): CPU {s}, GPU {g}",
                labels[i],
                media[c.material as usize].0,
                c.model
            );
            if s > 1e-6 * max[key(c)][ch] {
                let rel = (g - s).abs() / s;
                worst = worst.max(rel);
                compared += 1;
                assert!(
                    rel <= 1e-4,
                    "case {i} ({}, {}, model {}, channel {ch}): CPU {s:e}, GPU {g:e}, relative difference {rel:e}\n{c:?}",
                    labels[i],
                    media[c.material as usize].0,
                    c.model
                );
            }
        }
    }
    eprintln!(
        "{} cases on {}: {compared} values compared, worst relative difference {worst:e}",
        cases.len(),
        ctx.adapter_name()
    );
}

/// The WGSL tabulated model equals its CPU twin on the dipoles' geometry, for media inside the
/// table at its eta nodes and between them, in millimetres and in scene units of 100 mm.
#[test]
fn wgsl_tabulated_matches_the_cpu_twin() {
    let ctx = super::test_context();
    let mut media = Vec::new();
    for (name, eta) in [
        ("potato", 1.3),
        ("ketchup", 1.3),
        ("skin1", 1.0),
        ("skin2", 1.2),
    ] {
        let medium = preset(name).expect("preset").medium;
        media.push(lucent_formats::material::Medium { eta, ..medium });
    }
    media.push(media[0].scaled(100.0));
    for m in &media {
        crate::bssrdf::tabulated::check_medium(m).expect("inside the table");
    }
    let materials: Vec<MaterialRaw> = media.iter().map(MaterialRaw::new).collect();
    let table = crate::bssrdf::tabulated::shipped().expect("the shipped table");
    let slabs: Vec<Slab> = materials.iter().map(|m| Slab::new(table, m)).collect();
    let mut rng = GeometryRng(Pcg32::new(11, 0));
    let mut cases = Vec::new();
    for (k, m) in materials.iter().enumerate() {
        for (xi, ni, wi, xo, no, _) in geometries(&mut rng, 4.0 / sampling_sigma(m)) {
            cases.push(EvalCaseRaw {
                xi: xi.to_array(),
                material: k as u32,
                ni: ni.to_array(),
                model: MODEL_TABULATED,
                wi: wi.extend(0.0).to_array(),
                xo: xo.extend(0.0).to_array(),
                no: no.extend(0.0).to_array(),
            });
        }
    }
    let evaluator = GpuEvaluator::new(ctx, &materials, &cases).expect("evaluation pass");
    let gpu = evaluator.evaluate(ctx).expect("GPU results");
    let v = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
    let cpu: Vec<Vec3> = cases
        .iter()
        .map(|c| {
            sd_tabulated(
                &slabs[c.material as usize],
                &materials[c.material as usize],
                c.xi.into(),
                c.ni.into(),
                v(c.wi),
                v(c.xo),
                v(c.no),
            )
        })
        .collect();
    let mut max = vec![[0f32; 3]; materials.len()];
    for (c, s) in cases.iter().zip(&cpu) {
        for ch in 0..3 {
            max[c.material as usize][ch] = max[c.material as usize][ch].max(s[ch]);
        }
    }
    let (mut worst, mut compared) = (0f32, 0);
    for (i, c) in cases.iter().enumerate() {
        for ch in 0..3 {
            let (g, s) = (gpu[i][ch], cpu[i][ch]);
            assert!(g.is_finite() && g >= 0.0, "case {i}: GPU {g}");
            if s > 1e-6 * max[c.material as usize][ch] {
                let rel = (g - s).abs() / s;
                worst = worst.max(rel);
                compared += 1;
                // f32 rounding of log, pow and acos differs between the two sides.
                assert!(
                    rel <= 2e-3,
                    "case {i}, channel {ch}: CPU {s:e}, GPU {g:e}\n{c:?}"
                );
            }
        }
    }
    // Values below a millionth of the material's largest (far from the entry point) are not
    // compared; a quarter of all must be.
    assert!(
        4 * compared >= 3 * cases.len(),
        "{compared} of {} values compared",
        3 * cases.len()
    );
    eprintln!(
        "{} cases on {}: {compared} values compared, worst relative difference {worst:e}",
        cases.len(),
        ctx.adapter_name()
    );
}

/// The WGSL shading functions equal their CPU twins (`crate::shading`) on random cases:
/// both renderers must shade with the same formulas. Roughness stays >= 0.2: sharper lobes
/// amplify f32 rounding of `n . h` differently on the two sides.
#[test]
fn wgsl_shading_matches_the_cpu_twin() {
    let mut rng = GeometryRng(Pcg32::new(11, 0));
    let mut cases = Vec::new();
    let mut lights = Vec::new();
    for i in 0..256 {
        let n = rng.unit();
        let wo = rng.unit();
        let wl = rng.unit();
        let roughness = 0.2 + 0.8 * rng.f();
        let eta = 1.0 + 0.6 * rng.f();
        let x = Vec3::new(rng.f(), rng.f(), rng.f()) * 4.0 - Vec3::splat(2.0);
        let colour = Vec3::new(rng.f(), rng.f(), rng.f()) * 10.0;
        // The shader reads a directional light's direction, or a point light's position with
        // w = 1, from `dir`.
        let (light, kind, dir) = if i % 2 == 0 {
            let d = rng.unit();
            let light = LightData::Directional(DirectionalLight {
                direction: d,
                irradiance: colour,
            });
            (light, constants::LIGHT_DIRECTIONAL, d.extend(0.0))
        } else {
            let p = Vec3::new(rng.f(), rng.f(), rng.f()) * 10.0 - Vec3::splat(5.0);
            let light = LightData::Point(PointLight {
                position: p,
                intensity: colour,
            });
            (light, constants::LIGHT_POINT, p.extend(1.0))
        };
        let raw = LightRaw {
            kind,
            first_view: 0,
            first_layer: 0,
            faces: 1,
            dir: dir.to_array(),
            colour: colour.extend(0.0).to_array(),
            texel: 0.0,
            focus_distance: 0.0,
            samples: 0,
            pad0: 0.0,
        };
        lights.push(light);
        cases.push(ShadingCaseRaw {
            n: n.extend(roughness).to_array(),
            wo: wo.extend(eta).to_array(),
            wl: wl.extend(0.0).to_array(),
            x: x.extend(0.0).to_array(),
            light: raw,
        });
    }
    let gpu = eval_shading(super::test_context(), &cases).expect("the shading cases evaluate");
    let close = |a: f32, b: f32, what: &str, i: usize| {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs().max(a.abs()) + 1e-6,
            "case {i} {what}: GPU {a} CPU {b}"
        );
    };
    for (i, (c, g)) in cases.iter().zip(&gpu).enumerate() {
        let (n, wo, wl) = (
            Vec3::from_slice(&c.n[..3]),
            Vec3::from_slice(&c.wo[..3]),
            Vec3::from_slice(&c.wl[..3]),
        );
        let (roughness, eta) = (c.n[3], c.wo[3]);
        let alpha = (roughness * roughness).max(shading::MIN_ALPHA);
        let h = (wo + wl).normalize();
        close(
            g[0][0],
            shading::specular(n, wo, wl, roughness, eta),
            "specular",
            i,
        );
        close(g[0][1], shading::ggx_d(n.dot(h), alpha), "ggx_d", i);
        close(
            g[0][2],
            shading::smith_g1(n.dot(wo).max(1e-4), alpha),
            "smith_g1",
            i,
        );
        close(g[0][3], shading::lambert(Vec3::ONE).x, "lambert", i);
        let (cwl, ce, cd) = shading::incident(&lights[i], Vec3::from_slice(&c.x[..3]));
        for k in 0..3 {
            close(g[1][k], cwl[k], "incident wl", i);
            close(g[2][k], ce[k], "incident E", i);
        }
        close(g[1][3], cd.min(1e30), "incident distance", i);
    }
}

/// The WGSL sampler (`inc/disk.wgsl`) equals its CPU twin on random cases: grey and coloured
/// rates (ratios up to 40) with a near field up to 50 times shorter, equal and random weights,
/// no bound or bounding circles that truncate the radius and cut the arcs, points over the
/// whole square with random digital shifts, window starts for patterns of 1 to 2000 points and
/// windows of 1 to 100; and the rates and weights of every preset, lit and not.
#[test]
fn wgsl_disk_sampler_matches_the_cpu_twin() {
    let materials: Vec<MaterialRaw> = lucent_formats::material::PRESETS
        .iter()
        .map(|p| MaterialRaw::new(&p.medium))
        .collect();
    let mut rng = SplitMix64::new(17);
    let mut u = || rng.next_f64() as f32;
    let cases: Vec<DiskCaseRaw> = (0..4096)
        .map(|i| {
            let base = 0.01 + 2.0 * u();
            let near = base * (2.0 + 50.0 * u());
            let sigma = if i % 4 == 0 {
                [base, base, base, near]
            } else {
                [
                    base,
                    base * (1.0 + 10.0 * u()),
                    base * (1.0 + 40.0 * u()),
                    near,
                ]
            };
            let mix = if i % 5 == 0 {
                EQUAL_MIX
            } else {
                let w = [0.1 + u(), 0.1 + u(), 0.1 + u(), u()];
                let sum: f32 = w.iter().sum();
                w.map(|x| x / sum)
            };
            let radius = 8.0 / base;
            let bound = if i % 2 == 0 {
                Bound::NONE
            } else {
                Bound {
                    offset: radius * u(),
                    radius: radius * (0.05 + u()),
                }
            };
            DiskCaseRaw {
                sigma,
                mix,
                u_radius: [u(), u(), radius, 0.0],
                bound: [
                    bound.offset,
                    bound.radius,
                    (1 + i % 2000) as f32,
                    (1 + i % 100) as f32,
                ],
                material: [
                    i % materials.len() as u32,
                    u32::from(i % 3 == 0),
                    (u() * 16_777_215.0) as u32,
                    (u() * 16_777_215.0) as u32,
                ],
            }
        })
        .collect();
    let gpu =
        eval_disk(super::test_context(), &materials, &cases).expect("the disk sampler evaluates");
    for (case, [got, rates, mix]) in cases.iter().zip(&gpu) {
        let m = &materials[case.material[0] as usize];
        let lit = case.material[1] == 1;
        let (want_rates, want_mix) = (disk_rates(m), disk_mix(m, lit));
        for k in 0..4 {
            assert!(
                (rates[k] - want_rates[k]).abs() <= 1e-5 * want_rates[k]
                    && (mix[k] - want_mix[k]).abs() <= 1e-5,
                "material {}, lit {lit}: WGSL rates {rates:?}, weights {mix:?}; CPU {want_rates:?}, {want_mix:?}",
                case.material[0]
            );
        }
        let [u1, u2, radius, _] = case.u_radius;
        let bound = Bound {
            offset: case.bound[0],
            radius: case.bound[1],
        };
        let mask = [case.material[2], case.material[3]];
        let disk = Disk::new(case.sigma, case.mix, radius, bound);
        let u = digital_shift([u1, u2], mask);
        let want = disk.warp(u);
        let start = window_start(mask[0], case.bound[2] as usize, case.bound[3] as usize);
        assert_eq!(
            got[3], start as f32,
            "case {case:?}: WGSL window start {}, CPU {start}",
            got[3]
        );
        // Relative to the value, or for values near 0 (u1 near 0, where 1 - u1 c rounds) to
        // the scale of the quantity: the radius, and the weight at one range 1 / sigma_min.
        // The arc's half-width theta comes from acos, whose WGSL accuracy is absolute (it is
        // inherited from atan2's) and on lavapipe reaches about 2e-5 rad; where the arc is cut
        // short (r near the bounding circle's far side) that is a large part of theta, so the
        // angle may also differ by 3e-5 |2 u2 - 1| and the weight, proportional to theta, by
        // 3e-5 / theta of itself.
        const ACOS_ERROR: f32 = 3e-5;
        let side = (2.0 * u[1] - 1.0).abs();
        let theta = want.phi.abs() / side.max(1e-6);
        let close = |a: f32, b: f32, scale: f32, arc: f32| {
            (a - b).abs() <= 2e-4 * b.abs() + 1e-5 * scale + arc
        };
        let weight_scale = std::f32::consts::TAU / (case.sigma[0] * case.sigma[0]);
        let weight_arc = if theta > 0.0 {
            want.weight * ACOS_ERROR / theta
        } else {
            0.0
        };
        assert!(
            close(got[0], want.r, radius, 0.0)
                && close(got[1], want.phi, 1.0, ACOS_ERROR * side)
                && close(got[2], want.weight, weight_scale, weight_arc),
            "case {case:?}: WGSL (r, phi, weight) = {:?}, CPU {want:?}",
            &got[..3]
        );
    }
}
