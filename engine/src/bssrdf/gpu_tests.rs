//! GPU = CPU: the WGSL dipoles (`inc/bssrdf.wgsl`, run by `bssrdf_eval.wgsl`) against the Rust
//! ones on random planes and spheres plus the edge cases of the BSSRDF issue.

use super::gpu::{EvalCaseRaw, GpuEvaluator, MODEL_DIRECTIONAL, MODEL_STANDARD};
use super::{MaterialRaw, sd_directional, sd_standard};
use crate::gpu::context::GpuContext;
use crate::rng::Pcg32;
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
fn gpu_matches_cpu() {
    let ctx =
        GpuContext::new_headless().expect("a GPU adapter (lavapipe at least) on test machines");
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
        let range = (4.0 / super::sampling_sigma(m)).min(200.0 / (3.0 * m.d[0]).max(1e-3));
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
    let evaluator = GpuEvaluator::new(&ctx, &materials, &cases).expect("evaluation pass");
    let gpu = evaluator.evaluate(&ctx).expect("GPU results");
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
