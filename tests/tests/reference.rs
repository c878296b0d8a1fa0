//! Correctness of the CPU reference renderer (`lucent_engine::reference`), against truth that does
//! not come from its own sampler:
//!
//! 1. a large flat translucent slab under a directional light at normal incidence: the radiance
//!    at the centre is `E T(eta, 1) T(eta, n.w_o) Integral_plane S_d dA` plus the specular term,
//!    with the plane integral computed here by quadrature over the radius;
//!    the same for each pixel of a tile whose exit points share their entry points;
//! 2. the error against a high-spp render falls as `1/sqrt(spp)` (slope -1/2 in log-log);
//! 3. the BVH's closest, any and all-hits queries agree with brute force over every triangle,
//!    using an intersection routine written here (plane hit, then edge tests);
//! 4. the real-time renderer and the reference agree in mean brightness on the comparison
//!    scenes (needs a Vulkan adapter; lavapipe in CI).
//!
//! `cargo test -p lucent-tests --test reference -- --nocapture` prints the measured figures.

use glam::{Mat4, Vec3};
use lucent_engine::bssrdf::{self, MaterialRaw};
use lucent_engine::extract::{CameraData, FrameData, LightData, ObjectData, ObjectKind};
use lucent_engine::reference::bvh::{Bvh, Hit, Triangle};
use lucent_engine::reference::{Reference, ReferenceOptions};
use lucent_engine::rng::Pcg32;
use lucent_engine::shading;
use lucent_engine::world::{
    Assets, Camera, DirectionalLight, MeshHandle, PointLight, Scene, Translucent,
};
use lucent_formats::material::preset;
use lucent_formats::mesh::Mesh;
use lucent_formats::scene::{BssrdfModel, Settings};
use std::path::Path;
use std::sync::Arc;

/// An axis-aligned box with flat faces (24 vertices, so vertex normals are the face normals).
fn box_mesh(half: Vec3) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let (mut u, mut v) = (Vec3::ZERO, Vec3::ZERO);
            u[(axis + 1) % 3] = 1.0;
            v[(axis + 2) % 3] = 1.0;
            // Counter-clockwise seen from outside: (u x v) must point along n.
            if u.cross(v).dot(n) < 0.0 {
                std::mem::swap(&mut u, &mut v);
            }
            let base = positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let p = (n + u * a + v * b) * half;
                positions.push(p.to_array());
            }
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    let mut mesh = Mesh::new(Path::new("box (built in code)"), positions, indices)
        .expect("the box is a valid mesh");
    // Mesh::new welds equal positions for its normals, which would round the box's edges;
    // a slab must be flat right up to its edges.
    mesh.normals = (0..mesh.positions.len())
        .map(|i| {
            let [a, b, c] = mesh.indices[i / 4 * 2].map(|k| Vec3::from(mesh.positions[k as usize]));
            (b - a).cross(c - a).normalize().to_array()
        })
        .collect();
    mesh
}

/// A frame with one translucent object of `mesh`, seen from `eye` towards `target` on an image
/// of `size` pixels (width, height) with a narrow field of view, lit by one directional light.
#[allow(clippy::too_many_arguments)]
fn frame(
    mesh: Mesh,
    medium: lucent_formats::material::Medium,
    roughness: f32,
    light: DirectionalLight,
    eye: Vec3,
    target: Vec3,
    fov_y_deg: f32,
    size: (u32, u32),
) -> (FrameData, Assets) {
    let settings = Settings {
        size,
        ..Settings::default()
    };
    let camera = Camera {
        eye,
        target,
        up: Vec3::Z,
        fov_y_deg,
    };
    let topology = mesh.topology();
    let assets = Assets {
        meshes: vec![Arc::new(mesh)],
        topology: vec![topology],
        textures: Vec::new(),
    };
    let frame = FrameData {
        camera: CameraData::new(&camera, settings.size.0, settings.size.1),
        objects: vec![ObjectData {
            name: "slab".into(),
            mesh: MeshHandle(0),
            model: Mat4::IDENTITY,
            kind: ObjectKind::Translucent {
                material: Translucent {
                    medium,
                    roughness,
                    texture: None,
                },
                directions: vec![Vec3::Y],
            },
        }],
        lights: vec![LightData::Directional(light)],
        light_groups: vec![1],
        background: None,
        settings,
    };
    (frame, assets)
}

/// `Integral over the plane of S_d dA = 2 pi Integral r S_d(r) dr` at normal incidence (where
/// the directional dipole is radially symmetric), by the midpoint rule in `ln r`.
fn plane_integral(m: &MaterialRaw, model: BssrdfModel) -> Vec3 {
    let sigma_min = m.sigma_tr[..3]
        .iter()
        .copied()
        .fold(f32::INFINITY, f32::min) as f64;
    let (lo, hi) = ((1e-6 / sigma_min).ln(), (80.0 / sigma_min).ln());
    let steps = 20_000;
    let h = (hi - lo) / steps as f64;
    let mut sum = [0.0f64; 3];
    let material = bssrdf::MaterialSd::new(model, *m);
    for k in 0..steps {
        let r = (lo + (k as f64 + 0.5) * h).exp();
        let sd = material.sd(
            Vec3::new(r as f32, 0.0, 0.0),
            Vec3::Y,
            Vec3::Y,
            Vec3::ZERO,
            Vec3::Y,
        );
        for c in 0..3 {
            sum[c] += 2.0 * std::f64::consts::PI * r * r * sd[c] as f64 * h;
        }
    }
    Vec3::new(sum[0] as f32, sum[1] as f32, sum[2] as f32)
}

/// The flat slab of the closed-form tests: potato, 1000 x 200 x 1000 mm (the half width is 35
/// scattering ranges of potato's red channel), lit from straight above, seen from 300 mm at 30
/// degrees off the normal towards a point near the top face's centre (away from the diagonal
/// shared by its two triangles), on an image of `size` pixels with a vertical field of view of
/// `fov_y_deg`. Returns the frame, its assets and the two lightings that sample entry points by
/// different strategies: the directional light by its own rays, a point light by probe rays.
/// The point light straight above is so far away (100 m) that its direction and irradiance vary
/// by less than 1e-6 over the scattering ranges around the target.
fn slab(
    roughness: f32,
    fov_y_deg: f32,
    size: (u32, u32),
) -> (FrameData, Assets, [(&'static str, Vec<LightData>); 2]) {
    let medium = preset("potato").expect("potato is a preset").medium;
    let half = Vec3::new(500.0, 100.0, 500.0);
    let light = DirectionalLight {
        direction: Vec3::Y,
        irradiance: SLAB_IRRADIANCE,
    };
    let target = Vec3::new(37.3, half.y, -21.7);
    let (frame, assets) = frame(
        box_mesh(half),
        medium,
        roughness,
        light,
        target + SLAB_VIEW * 300.0,
        target,
        fov_y_deg,
        size,
    );
    let height = 1e5;
    let point = LightData::Point(PointLight {
        position: target + Vec3::Y * height,
        intensity: light.irradiance * (height * height),
    });
    let lightings = [
        ("directional light", vec![LightData::Directional(light)]),
        ("point light", vec![point]),
    ];
    (frame, assets, lightings)
}

/// The slab's irradiance (from straight above) and the direction towards its camera.
const SLAB_IRRADIANCE: Vec3 = Vec3::new(2.0, 3.0, 4.0);
const SLAB_VIEW: Vec3 = Vec3::new(0.0, 0.866_025_4, 0.5);

#[test]
fn flat_slab_matches_the_plane_integral_of_sd() {
    let medium = preset("potato").expect("potato is a preset").medium;
    let roughness = 0.3;
    let irradiance = SLAB_IRRADIANCE;
    for model in [BssrdfModel::Directional, BssrdfModel::Standard] {
        // One pixel that covers well under a millimetre of the top face.
        let (mut frame, assets, lightings) = slab(roughness, 0.05, (1, 1));
        frame.settings.model = Some(model);
        let raw = MaterialRaw::new(&medium);
        let integral = plane_integral(&raw, model);
        if model == BssrdfModel::Standard {
            // The quadrature itself against the closed form R_total / pi (METHOD.md section 4).
            let sp = medium.sigma_s_prime();
            for c in 0..3 {
                let alpha = f64::from(sp[c] / (sp[c] + medium.sigma_a[c]));
                let closed =
                    bssrdf::standard_r_total(alpha, f64::from(medium.eta)) / std::f64::consts::PI;
                let q = f64::from(integral[c]);
                println!(
                    "standard plane integral channel {c}: quadrature {q:.6e}, closed form {closed:.6e}"
                );
                assert!(
                    (q / closed - 1.0).abs() < 2e-3,
                    "quadrature {q} vs closed form {closed}"
                );
            }
        }
        let wo = SLAB_VIEW;
        // The same integral through both strategies.
        for (lit, lights) in lightings {
            frame.lights = lights;
            let reference = Reference::new(&frame, &assets);
            let t = bssrdf::fresnel_t(1.0, medium.eta) * bssrdf::fresnel_t(wo.y, medium.eta);
            let spec = shading::specular(Vec3::Y, wo, Vec3::Y, roughness, medium.eta);
            let expected = irradiance * (integral * t + Vec3::splat(spec));
            let n = 400_000;
            let mut rng = Pcg32::new(11, 0);
            // f64 sums: adding 10^5 values in f32 would itself bias the mean by percents.
            let (mut sum, mut sum2) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
            let mut evaluations = 0;
            for _ in 0..n {
                let l = reference
                    .radiance(frame.camera.eye, -wo, &mut rng, &mut evaluations)
                    .as_dvec3();
                sum += l;
                sum2 += l * l;
            }
            let mean = sum / n as f64;
            let std_err = ((sum2 / n as f64 - mean * mean).max(glam::DVec3::ZERO) / n as f64)
                .powf(0.5)
                .as_vec3();
            let mean = mean.as_vec3();
            let rel = (mean - expected) / expected;
            println!(
                "{model:?}, {lit}: reference {mean:?} +- {std_err:?}, E T T Integral S_d + specular {expected:?}, relative error {rel:?}"
            );
            for c in 0..3 {
                assert!(
                    rel[c].abs() < 0.02,
                    "{model:?}, {lit}, channel {c}: reference {} vs plane integral {} ({:+.2} %, standard error {:.2} %)",
                    mean[c],
                    expected[c],
                    100.0 * rel[c],
                    100.0 * std_err[c] / expected[c]
                );
            }
        }
    }
}

/// The exit points of a tile share their entry points (`Reference::tile`): spread here over
/// about two thirds of a scattering range of potato's red channel (over 9 mm, thirty times a
/// content scene's pixel), each pixel's estimate must still be
/// `E T(eta, 1) T(eta, n.w_o) Integral_plane S_d dA` plus the specular term, under a directional
/// light (entry points from its rays) and a point light (from probe rays).
#[test]
fn pooled_exit_points_each_match_the_plane_integral_of_sd() {
    let medium = preset("potato").expect("potato is a preset").medium;
    let roughness = 0.3;
    // 3 x 3 pixels over about 9 mm of the top face.
    let size = (3u32, 3u32);
    let (mut frame, assets, lightings) = slab(roughness, 1.5, size);
    frame.settings.model = Some(BssrdfModel::Directional);
    let integral = plane_integral(&MaterialRaw::new(&medium), BssrdfModel::Directional);
    // Each pixel's expectation: the Fresnel and specular factors of its jittered view
    // directions, averaged over a grid of points in the pixel.
    let grid = 16;
    let expected: Vec<Vec3> = (0..size.0 * size.1)
        .map(|k| {
            let (x, y) = ((k % size.0) as f32, (k / size.0) as f32);
            let mut sum = Vec3::ZERO;
            for i in 0..grid * grid {
                let sx = ((i % grid) as f32 + 0.5) / grid as f32;
                let sy = ((i / grid) as f32 + 0.5) / grid as f32;
                let ndc_x = (x + sx) / size.0 as f32 * 2.0 - 1.0;
                let ndc_y = 1.0 - (y + sy) / size.1 as f32 * 2.0;
                let wo = -frame.camera.ray_direction(ndc_x, ndc_y);
                let t = bssrdf::fresnel_t(1.0, medium.eta) * bssrdf::fresnel_t(wo.y, medium.eta);
                let spec = shading::specular(Vec3::Y, wo, Vec3::Y, roughness, medium.eta);
                sum += SLAB_IRRADIANCE * (integral * t + Vec3::splat(spec));
            }
            sum / (grid * grid) as f32
        })
        .collect();
    for (lit, lights) in lightings {
        frame.lights = lights;
        let reference = Reference::new(&frame, &assets);
        // Independent batches give each pixel's standard error.
        let (batches, spp) = (40u32, 100u32);
        let n = expected.len();
        let (mut sum, mut sum2) = (vec![glam::DVec3::ZERO; n], vec![glam::DVec3::ZERO; n]);
        let mut evaluations = 0;
        for b in 0..batches {
            let opts = ReferenceOptions {
                spp,
                seed: 100 + u64::from(b),
            };
            let pixels = reference.tile(0, 0, size, &opts, &mut evaluations);
            for (k, p) in pixels.iter().enumerate() {
                sum[k] += p.as_dvec3();
                sum2[k] += (*p * *p).as_dvec3();
            }
        }
        let per_pixel = (batches * spp) as f64 * 8.0;
        assert!(
            evaluations as f64 > per_pixel * n as f64,
            "{lit}: {evaluations} S_d evaluations, fewer than one per pixel and entry point drawn"
        );
        for k in 0..n {
            let mean = sum[k] / f64::from(batches);
            let std_err = ((sum2[k] / f64::from(batches) - mean * mean).max(glam::DVec3::ZERO)
                / f64::from(batches - 1))
            .powf(0.5)
            .as_vec3();
            let mean = mean.as_vec3();
            let rel = (mean - expected[k]) / expected[k];
            println!(
                "{lit}, pixel {k}: reference {mean:?} +- {std_err:?}, expected {:?}, relative error {rel:?}",
                expected[k]
            );
            for c in 0..3 {
                assert!(
                    rel[c].abs() < 0.02,
                    "{lit}, pixel {k}, channel {c}: reference {} vs plane integral {} ({:+.2} %, standard error {:.2} %)",
                    mean[c],
                    expected[k][c],
                    100.0 * rel[c],
                    100.0 * std_err[c] / expected[k][c]
                );
            }
        }
    }
}

#[test]
fn error_falls_as_one_over_sqrt_spp() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes/sphere_potato.ron");
    let mut scene = Scene::load(&path).expect("the sphere potato content scene loads");
    scene.settings.size = (32, 32);
    let frame = lucent_engine::extract::extract(&scene);
    let reference = Reference::new(&frame, &scene.assets);
    // Sixteen pixels on the sphere, lit and unlit.
    let pixels: Vec<(u32, u32)> = (0..4)
        .flat_map(|i| (0..4).map(move |j| (7 + 6 * i, 7 + 6 * j)))
        .collect();
    let mut evaluations = 0;
    let render = |spp: u32, seed: u64, evaluations: &mut u64| -> Vec<Vec3> {
        let opts = ReferenceOptions { spp, seed };
        pixels
            .iter()
            .map(|&(x, y)| reference.pixel(x, y, &opts, evaluations))
            .collect()
    };
    let truth = render(4096, 1000, &mut evaluations);
    assert!(
        truth.iter().all(|p| p.max_element() > 0.0),
        "every chosen pixel shows the lit or back-lit sphere: {truth:?}"
    );
    let spps = [4u32, 16, 64];
    let mut points = Vec::new();
    for &spp in &spps {
        // Average the squared error over several independent renders to steady the estimate.
        let repeats = 6;
        let mut mse = 0.0f64;
        for r in 0..repeats {
            let img = render(spp, 1 + r, &mut evaluations);
            for (a, b) in img.iter().zip(&truth) {
                mse += ((*a - *b) * (*a - *b)).element_sum() as f64;
            }
        }
        mse /= (repeats as usize * pixels.len() * 3) as f64;
        points.push(((spp as f64).ln(), 0.5 * mse.ln()));
        println!("spp {spp:>4}: RMSE {:.4e}", mse.sqrt());
    }
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("log-log slope of RMSE against spp: {slope:.3} (expected -0.5)");
    assert!(
        (slope + 0.5).abs() < 0.12,
        "RMSE should fall as spp^-0.5, measured slope {slope:.3}"
    );
}

/// Ray/triangle intersection written independently of the BVH's: intersect the triangle's
/// plane, then test the point against the three edges.
fn brute_hit(tri: &Triangle, o: Vec3, d: Vec3) -> Option<f32> {
    let n = (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]);
    let denom = n.dot(d);
    if denom.abs() < 1e-12 {
        return None;
    }
    let t = n.dot(tri.p[0] - o) / denom;
    let x = o + d * t;
    for k in 0..3 {
        let (a, b) = (tri.p[k], tri.p[(k + 1) % 3]);
        if (b - a).cross(x - a).dot(n) < 0.0 {
            return None;
        }
    }
    Some(t)
}

/// Checks the BVH's closest, any and all-hits queries on `rays` (origin, direction, t_min,
/// t_max) against brute force over every triangle of `soup`; returns how many rays hit.
fn check_against_brute_force(soup: &[Triangle], rays: &[(Vec3, Vec3, f32, f32)]) -> usize {
    let bvh = Bvh::new(soup.to_vec());
    assert_eq!(bvh.triangles().len(), soup.len());
    let objects = soup.iter().map(|t| t.object).max().map_or(0, |m| m + 1);
    let mut hits = 0;
    for &(o, d, t_min, t_max) in rays {
        let all: Vec<(f32, &Triangle)> = soup
            .iter()
            .filter_map(|t| brute_hit(t, o, d).map(|h| (h, t)))
            .filter(|h| h.0 > t_min && h.0 < t_max)
            .collect();
        let nearest = all.iter().min_by(|a, b| a.0.total_cmp(&b.0));
        match (nearest, bvh.closest(o, d, t_min, t_max)) {
            (None, None) => {}
            (Some((t, tri)), Some(h)) => {
                hits += 1;
                assert!((t - h.t).abs() < 1e-4, "distance {t} vs BVH {}", h.t);
                // Equal distances (within rounding) may come from two triangles; otherwise the
                // very triangle must be found.
                let found = bvh.triangle(h.triangle);
                assert!(
                    found == *tri
                        || (brute_hit(found, o, d).expect("found is hit") - t).abs() < 1e-4
                );
            }
            other => panic!("brute force and BVH disagree on ray {o} {d}: {other:?}"),
        }
        assert_eq!(bvh.occluded(o, d, t_min, t_max), nearest.is_some());
        for object in 0..objects {
            let expected = all.iter().filter(|h| h.1.object == object).count();
            let mut found = Vec::new();
            bvh.for_each_hit(o, d, t_min, t_max, object, &mut |h: Hit| {
                found.push(h.triangle)
            });
            assert_eq!(
                found.len(),
                expected,
                "hits of object {object} on ray {o} {d}"
            );
            found.sort_unstable();
            found.dedup();
            assert_eq!(found.len(), expected, "a triangle reported twice");
        }
    }
    hits
}

#[test]
fn bvh_hits_match_brute_force_on_random_rays() {
    let mut rng = Pcg32::new(7, 0);
    let mut v3 = |s: f32| Vec3::new(rng.f32(), rng.f32(), rng.f32()) * s;
    let soup: Vec<Triangle> = (0..3000)
        .map(|k| {
            let c = v3(10.0);
            let p = [c + v3(1.0), c + v3(1.0), c + v3(1.0)];
            Triangle {
                p,
                n: [Vec3::Y; 3],
                uv: [[0.0; 2]; 3],
                object: (k % 3) as u32,
            }
        })
        .collect();
    let mut rng = Pcg32::new(8, 0);
    let rays: Vec<_> = (0..3000)
        .map(|_| {
            let o = Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 14.0 - 2.0;
            let d = (Vec3::new(rng.f32(), rng.f32(), rng.f32()) - 0.5).normalize();
            (o, d, 0.0, 9.0)
        })
        .collect();
    let hits = check_against_brute_force(&soup, &rays);
    println!(
        "{hits} of {} random rays hit the soup; all agree with brute force",
        rays.len()
    );
    assert!(
        hits > rays.len() / 4,
        "the test should exercise hits: {hits} of {}",
        rays.len()
    );
}

/// Rays along the axes (direction components exactly zero) against triangles in axis planes
/// (boxes of zero thickness), with segments that start past t = 0; and a stack of identical
/// triangles, which no split separates (one leaf of many triangles).
#[test]
fn bvh_hits_match_brute_force_on_axis_aligned_rays_and_large_leaves() {
    let mut rng = Pcg32::new(9, 0);
    let mut flat = Vec::new();
    for k in 0..600 {
        let axis = k % 3;
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut c = Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 8.0;
        // Planes on a coarse grid, so rays start on some of them.
        c[axis] = (c[axis] * 2.0).round() / 2.0;
        let mut corner = |da: f32, db: f32| {
            let mut p = c;
            p[a] += da * (0.2 + rng.f32());
            p[b] += db * (0.2 + rng.f32());
            p
        };
        flat.push(Triangle {
            p: [corner(0.0, 0.0), corner(1.0, 0.0), corner(0.0, 1.0)],
            n: [Vec3::Y; 3],
            uv: [[0.0; 2]; 3],
            object: (k % 2) as u32,
        });
    }
    let rays: Vec<_> = (0..3000)
        .map(|k| {
            let mut o = Vec3::new(rng.f32(), rng.f32(), rng.f32()) * 9.0 - 0.5;
            let axis = k % 3;
            let mut d = Vec3::ZERO;
            d[axis] = if k % 2 == 0 { 1.0 } else { -1.0 };
            // Some origins on a grid plane of another axis: a zero direction component exactly
            // on a box face.
            if k % 5 == 0 {
                let other = (axis + 1) % 3;
                o[other] = (o[other] * 2.0).round() / 2.0;
            }
            let t_min = if k % 4 == 0 { rng.f32() * 3.0 } else { 0.0 };
            (o, d, t_min, t_min + 1.0 + rng.f32() * 9.0)
        })
        .collect();
    let hits = check_against_brute_force(&flat, &rays);
    println!(
        "{hits} of {} axis-aligned rays hit the flat soup",
        rays.len()
    );
    assert!(hits > rays.len() / 10, "{hits} of {}", rays.len());

    let same = Triangle {
        p: [Vec3::ZERO, Vec3::X, Vec3::Y],
        n: [Vec3::Z; 3],
        uv: [[0.0; 2]; 3],
        object: 0,
    };
    let mut stack = vec![same; 37];
    stack.push(Triangle { object: 1, ..same });
    let rays = [
        (Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 0.0, 10.0),
        (Vec3::new(0.2, 0.2, -1.0), Vec3::Z, 0.0, 10.0),
        (Vec3::new(0.7, 0.7, 1.0), -Vec3::Z, 0.0, 10.0),
        (Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 1.5, 10.0),
    ];
    assert_eq!(check_against_brute_force(&stack, &rays), 2);
}

/// Mean linear value over the image and channels.
fn mean_value(image: &lucent_formats::image::HdrImage) -> f64 {
    image
        .pixels
        .iter()
        .map(|p| p.iter().map(|&v| f64::from(v)).sum::<f64>())
        .sum::<f64>()
        / (3 * image.pixels.len()) as f64
}

/// The real-time renderer (on whatever adapter `GpuContext::new_headless` finds, lavapipe in
/// CI) and the reference agree in mean brightness on the four comparison scenes: a lost factor
/// (a Fresnel term, the estimator weight, a point light's falloff) shows here first. Both are
/// noisy at these sizes; the means are not. The size is 128 x 128 because the reference
/// averages each pixel's area and the real-time image samples its centre: on a back-lit bunny,
/// whose brightest parts are its thin edges, that alone makes a 64 x 64 real-time image 2.4 %
/// brighter (0.3 % at 128 x 128; both against 1024 spp at the same size).
#[test]
fn realtime_and_reference_agree_in_mean_brightness() {
    let ctx =
        lucent_engine::gpu::context::GpuContext::new_headless().unwrap_or_else(|e| panic!("{e}"));
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes");
    for name in [
        "sphere_potato",
        "sphere_grapefruit",
        "bunny_potato",
        "dragon_ketchup",
    ] {
        let path = dir.join(format!("{name}.ron"));
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let s = &mut scene.settings;
        s.size = (128, 128);
        s.radiance_size = 128;
        // Ketchup's green and blue scatter over less than a 128-texel light-map texel of the
        // dragon (measured: mean -4.6 % at 128, -1.3 % at 512); 512 keeps this a test of
        // normalisation, not of light-map resolution.
        s.light_size = 512;
        s.samples = 16;
        let realtime = lucent_engine::gpu::render_headless(&ctx, &scene, 8, &mut |_| {})
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let frame = lucent_engine::extract::extract(&scene);
        let opts = ReferenceOptions { spp: 16, seed: 5 };
        let reference = lucent_engine::reference::render(&frame, &scene.assets, &opts, &|_, _| {});
        let (rt, rf) = (mean_value(&realtime), mean_value(&reference));
        println!(
            "{name}: mean real-time {rt:.5}, reference {rf:.5} ({:+.2} %)",
            100.0 * (rt / rf - 1.0)
        );
        assert!(
            (rt / rf - 1.0).abs() < 0.03,
            "{name}: real-time mean {rt:.5} differs from the reference mean {rf:.5} by {:+.2} % (more than 3 %)",
            100.0 * (rt / rf - 1.0)
        );
    }
}

/// Opaque surfaces: Lambertian `albedo / pi * E * cos` in the open, zero in a cast shadow.
#[test]
fn opaque_surface_is_lambertian_and_shadowed() {
    let albedo = Vec3::new(0.2, 0.5, 0.8);
    let theta = 50f32.to_radians();
    let wl = Vec3::new(theta.sin(), theta.cos(), 0.0);
    let light = DirectionalLight {
        direction: wl,
        irradiance: Vec3::new(3.0, 2.0, 1.0),
    };
    let medium = preset("potato").expect("potato is a preset").medium;
    let (mut frame, mut assets) = frame(
        box_mesh(Vec3::new(50.0, 1.0, 50.0)),
        medium,
        0.3,
        light,
        Vec3::new(0.0, 40.0, 30.0),
        Vec3::new(0.0, 1.0, 0.0),
        0.05,
        (1, 1),
    );
    frame.objects[0].kind = ObjectKind::Opaque(lucent_engine::world::Opaque {
        albedo,
        texture: None,
    });
    let lit = {
        let reference = Reference::new(&frame, &assets);
        let mut evaluations = 0;
        reference.pixel(
            0,
            0,
            &ReferenceOptions { spp: 4, seed: 1 },
            &mut evaluations,
        )
    };
    let expected = shading::lambert(albedo) * light.irradiance * wl.y;
    assert!(
        (lit - expected).abs().max_element() < 1e-4,
        "lit {lit} vs albedo / pi E cos {expected}"
    );
    // A small box above the point, on the way to the light, casts its shadow there.
    assets.meshes.push(Arc::new(box_mesh(Vec3::splat(2.0))));
    assets.topology.push(assets.meshes[1].topology());
    let mut blocker = frame.objects[0].clone();
    blocker.mesh = MeshHandle(1);
    blocker.model = Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0) + wl * 10.0);
    frame.objects.push(blocker);
    let reference = Reference::new(&frame, &assets);
    let mut evaluations = 0;
    let shadowed = reference.pixel(
        0,
        0,
        &ReferenceOptions { spp: 4, seed: 1 },
        &mut evaluations,
    );
    assert_eq!(shadowed, Vec3::ZERO, "the blocker should shadow the point");
}
