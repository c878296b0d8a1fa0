//! The volumetric path tracer (`lucent_engine::truth`) against independent truth: Chandrasekhar's
//! exact reflection by an index-matched half-space, the half-space photon simulation
//! (`bssrdf::montecarlo`, its own random walk) on a large flat slab, energy conservation of a
//! non-absorbing sphere, the 1/sqrt(spp) fall of the noise, thread-count independence, opaque
//! surfaces shaded exactly as the reference renderer shades them, and the refusal of a smooth
//! boundary that no delta light can be reached through.

use glam::{Mat4, Vec3};
use lucent_engine::bssrdf::{energy, montecarlo};
use lucent_engine::extract::{CameraData, FrameData, LightData, ObjectData, ObjectKind};
use lucent_engine::reference::bvh::{Bvh, Triangle};
use lucent_engine::reference::sampling::basis;
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::rng::Pcg32;
use lucent_engine::truth::{self, Truth, TruthOptions};
use lucent_engine::world::{
    Assets, Camera, DirectionalLight, MeshHandle, Opaque, PointLight, Translucent,
};
use lucent_formats::material::Medium;
use lucent_formats::mesh::Mesh;
use lucent_formats::scene::Settings;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

/// A box from `lo` to `hi` with outward-wound triangles.
fn box_mesh(lo: Vec3, hi: Vec3) -> Mesh {
    let p = |i: usize| {
        [
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        ]
    };
    let positions = (0..8).map(p).collect();
    let indices = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    Mesh::new(Path::new("box"), positions, indices).expect("a box is a valid mesh")
}

/// content/meshes/sphere_1848.obj (radius 10).
fn sphere_mesh() -> Mesh {
    let path = lucent_tests::workspace_root().join("content/meshes/sphere_1848.obj");
    lucent_formats::mesh::load(&path).expect("the content sphere loads")
}

fn assets(meshes: Vec<Mesh>) -> Assets {
    Assets {
        topology: meshes.iter().map(Mesh::topology).collect(),
        meshes: meshes.into_iter().map(Arc::new).collect(),
        textures: Vec::new(),
    }
}

fn translucent(name: &str, mesh: usize, model: Mat4, medium: Medium, roughness: f32) -> ObjectData {
    ObjectData {
        name: name.into(),
        mesh: MeshHandle(mesh),
        model,
        kind: ObjectKind::Translucent {
            material: Translucent {
                medium,
                roughness,
                texture: None,
            },
            directions: vec![Vec3::Z],
        },
    }
}

fn grey(sigma_a: f32, sigma_s: f32, g: f32, eta: f32) -> Medium {
    Medium {
        sigma_a: [sigma_a; 3],
        sigma_s: [sigma_s; 3],
        g: [g; 3],
        eta,
    }
}

fn frame(
    objects: Vec<ObjectData>,
    lights: Vec<LightData>,
    eye: Vec3,
    size: (u32, u32),
) -> FrameData {
    let camera = Camera {
        eye,
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 40.0,
    };
    FrameData {
        camera: CameraData::new(&camera, size.0, size.1),
        light_groups: vec![1; lights.len()],
        objects,
        lights,
        background: None,
        settings: Settings {
            size,
            background: [0.0; 3],
            ..Settings::default()
        },
    }
}

fn sun(direction: Vec3, irradiance: f32) -> LightData {
    LightData::Directional(DirectionalLight {
        direction: direction.normalize(),
        irradiance: Vec3::splat(irradiance),
    })
}

/// Mean and standard error of samples.
fn mean_and_error(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Where the slab tests look: near the centre of the top face, away from the diagonal edge
/// between its two triangles (a ray through an edge may slip between them).
const SLAB_POINT: Vec3 = Vec3::new(0.31, 0.17, 0.0);

/// A slab 600 mean free paths wide and 300 deep under a directional light of irradiance 1 from
/// `light`: near the centre of its top face, a half-space.
fn slab(medium: Medium, light: Vec3) -> (FrameData, Assets) {
    let mesh = box_mesh(
        Vec3::new(-300.0, -300.0, -300.0),
        Vec3::new(300.0, 300.0, 0.0),
    );
    let objects = vec![translucent("slab", 0, Mat4::IDENTITY, medium, 0.3)];
    (
        frame(
            objects,
            vec![sun(light, 1.0)],
            Vec3::new(0.0, 0.0, 10.0),
            (1, 1),
        ),
        assets(vec![mesh]),
    )
}

/// The mean of the three channels of a radiance sample (a grey medium's channels are three
/// independent paths of the same distribution from the same ray, so they are averaged before
/// the standard error is taken).
fn grey_mean(l: Vec3) -> f64 {
    (l.x as f64 + l.y as f64 + l.z as f64) / 3.0
}

/// Radiance samples seen at [`SLAB_POINT`] from direction `w` (unit, upwards).
fn slab_samples(truth: &Truth, w: Vec3, n: usize, rng: &mut Pcg32) -> Vec<f64> {
    (0..n)
        .map(|_| grey_mean(truth.radiance(SLAB_POINT + w * 10.0, -w, rng)))
        .collect()
}

/// Index-matched half-space of isotropic scatterers under a collimated beam from the direction
/// cosine `mu0`: the radiance in each direction is Chandrasekhar's exact
/// `E (a / 4 pi) mu0 H(mu) H(mu0) / (mu + mu0)`, whatever the azimuth. Albedo 0.9 at normal
/// incidence, and albedo 0.75 (ketchup's red) lit at 60 degrees.
#[test]
fn slab_radiance_matches_chandrasekhar() {
    for (a, mu0) in [(0.9f64, 1.0f64), (0.75, 0.5)] {
        let light = Vec3::new(-(1.0 - mu0 * mu0).sqrt() as f32, 0.0, mu0 as f32);
        let (frame, assets) = slab(grey((1.0 - a) as f32, a as f32, 0.0, 1.0), light);
        let truth = Truth::new(&frame, &assets).expect("an index-matched slab");
        let mut rng = Pcg32::new(7, 0);
        for mu in [1.0f64, 0.5, 0.2] {
            let w = Vec3::new((1.0 - mu * mu).sqrt() as f32, 0.0, mu as f32);
            let (got, err) = mean_and_error(&slab_samples(&truth, w, 20_000, &mut rng));
            let exact = energy::chandrasekhar_radiance(a, 1.0, mu0, mu);
            eprintln!(
                "albedo {a}, mu0 {mu0}, mu {mu}: truth {got:.5} +- {err:.5}, Chandrasekhar \
                 {exact:.5}"
            );
            assert!(
                (got - exact).abs() < 4.0 * err + 2e-3 * exact,
                "albedo {a}, mu0 {mu0}, mu {mu}: truth {got} +- {err}, Chandrasekhar {exact}"
            );
        }
    }
}

/// Total diffuse reflectance of a forward-scattering slab (g = 0.7) lit at 60 degrees, from
/// the path tracer's radiance integrated over the hemisphere (cosine-weighted directions:
/// `R = pi E[L] / (E cos theta_i)`), against the photon simulation of the same half-space.
#[test]
fn slab_reflectance_matches_the_photon_simulation() {
    let (sigma_a, sigma_s, g) = (0.05, 1.0, 0.7);
    let theta = 60f32.to_radians();
    let light = Vec3::new(-theta.sin(), 0.0, theta.cos());
    let (frame, assets) = slab(grey(sigma_a, sigma_s, g, 1.0), light);
    let truth = Truth::new(&frame, &assets).expect("an index-matched slab");
    let mut rng = Pcg32::new(8, 0);
    let n = 20_000;
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let (u1, u2) = (rng.f32(), rng.f32());
        let r = u1.sqrt();
        let phi = 2.0 * std::f32::consts::PI * u2;
        let w = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
        let l = truth.radiance(SLAB_POINT + w * 10.0, -w, &mut rng);
        samples.push(grey_mean(l) * PI / theta.cos() as f64);
    }
    let (got, err) = mean_and_error(&samples);
    let mc = montecarlo::simulate(&montecarlo::McSetup {
        sigma_a: sigma_a as f64,
        sigma_s: sigma_s as f64,
        g: g as f64,
        eta: 1.0,
        incidence_deg: 60.0,
        photons: 40_000,
        seed: 5,
        edges: vec![0.0, 1e30],
        sector: PI,
    });
    eprintln!(
        "reflectance: truth {got:.4} +- {err:.4}, photon simulation {:.4} +- {:.4}",
        mc.total_exitant, mc.total_exitant_err
    );
    let tolerance = 4.0 * (err * err + mc.total_exitant_err.powi(2)).sqrt() + 2e-3;
    assert!(
        (got - mc.total_exitant).abs() < tolerance,
        "truth {got} +- {err}, photon simulation {} +- {}",
        mc.total_exitant,
        mc.total_exitant_err
    );
}

/// The flux of radiance leaving the unit sphere at the origin, through an enclosing sphere of
/// radius 1.05 (uniform points on it, cosine-weighted directions inwards: the flux is
/// `4 pi R^2 pi E[L]`), with its standard error, from `n` rays.
fn flux_out(truth: &Truth, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Pcg32::new(seed, 0);
    let radius = 1.05f32;
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let z = 1.0 - 2.0 * rng.f32();
        let phi = 2.0 * std::f32::consts::PI * rng.f32();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let outward = Vec3::new(s * phi.cos(), s * phi.sin(), z);
        let (t, b) = basis(-outward);
        let (u1, u2) = (rng.f32(), rng.f32());
        let r = u1.sqrt();
        let a = 2.0 * std::f32::consts::PI * u2;
        let dir = (t * (r * a.cos()) + b * (r * a.sin()) - outward * (1.0 - u1).sqrt()).normalize();
        let l = truth.radiance(outward * radius, dir, &mut rng);
        samples.push(grey_mean(l) * 4.0 * PI * (radius as f64).powi(2) * PI);
    }
    mean_and_error(&samples)
}

/// A frame of the sphere (mesh 0 placed by `model`) in `medium` under a directional light from
/// `light` of irradiance 1.
fn lit_sphere(model: Mat4, medium: Medium, roughness: f32, light: Vec3) -> FrameData {
    let objects = vec![translucent("sphere", 0, model, medium, roughness)];
    frame(
        objects,
        vec![sun(light, 1.0)],
        Vec3::new(0.0, 0.0, 5.0),
        (1, 1),
    )
}

/// The content sphere scaled to radius 1 and the area it shows a light from `wl`.
fn unit_sphere(wl: Vec3) -> (Mesh, Mat4, f64) {
    let mesh = sphere_mesh();
    let model = Mat4::from_scale(Vec3::splat(0.1));
    let projected: f64 = mesh
        .indices
        .iter()
        .map(|t| {
            let [a, b, c] =
                t.map(|i| model.transform_point3(Vec3::from(mesh.positions[i as usize])));
            0.25 * (b - a).cross(c - a).dot(wl).abs() as f64
        })
        .sum();
    (mesh, model, projected)
}

/// The path tracer (backwards from the viewer, next-event estimation at every scattering event
/// or boundary interaction) against analog photon tracing forwards from the light (each event
/// absorbs the photon or scatters it isotropically; the photon is scored where it leaves), on
/// the same sphere mesh: the flux that leaves must agree. Index-matched, with optical radius 7.2
/// and albedo 0.75 (ketchup's red at 30 mm) and optical radius 4 and albedo 0.99, only photons
/// that scattered count (the unscattered ones leave in the light's own direction, which no
/// sampled ray sees). Through a rough dielectric (eta 1.3) the photons cross the boundary by
/// sampling the same BSDF the path tracer samples; the path tracer reaches the light by
/// evaluating it instead, so this checks next-event estimation at the boundary, the sides of the
/// boundary and the cancelling of the refraction radiance factors.
#[test]
fn sphere_exitance_matches_forward_photon_tracing() {
    let light = Vec3::new(0.3, 1.0, 0.5).normalize();
    let (mesh, model, _) = unit_sphere(light);
    let triangles: Vec<Triangle> = mesh
        .indices
        .iter()
        .map(|t| Triangle {
            p: t.map(|i| model.transform_point3(Vec3::from(mesh.positions[i as usize]))),
            n: [Vec3::ZERO; 3],
            uv: [[0.0; 2]; 3],
            object: 0,
        })
        .collect();
    let bvh = Bvh::new(triangles);
    let assets = assets(vec![mesh]);
    let cases = [
        (7.2f32, 0.75f32, 1.0f32, 0.3f32),
        (4.0, 0.99, 1.0, 0.3),
        (4.0, 0.9, 1.3, 0.6),
        (4.0, 0.9, 1.3, 0.3),
    ];
    for (sigma_t, albedo, eta, roughness) in cases {
        let medium = grey(sigma_t * (1.0 - albedo), sigma_t * albedo, 0.0, eta);
        let frame = lit_sphere(model, medium, roughness, light);
        let truth = Truth::new(&frame, &assets).expect("a valid sphere");
        let rays = if eta == 1.0 { 20_000 } else { 40_000 };
        let (backward, backward_err) = flux_out(&truth, rays, 10);
        // Forwards: photons over a disk of radius 1.05 facing the light, each carrying
        // E pi 1.05^2 / photons.
        let mut rng = Pcg32::new(11, 0);
        let (t, b) = basis(light);
        let photons = 200_000;
        let mut scored = Vec::with_capacity(photons);
        // Crosses the boundary at a hit from direction `d`: the new direction and weight factor,
        // or None if the photon is lost (a zero-weight sample).
        let cross = |hit: &lucent_engine::reference::bvh::Hit, d: Vec3, rng: &mut Pcg32| {
            if eta == 1.0 {
                return Some((d, 1.0));
            }
            let n = bvh.triangle(hit.triangle).geometric_normal().normalize();
            let u = [rng.f32(), rng.f32(), rng.f32()];
            truth::dielectric::sample(n, -d, eta, roughness, u).map(|s| (s.wo, s.weight))
        };
        for _ in 0..photons {
            let r = 1.05 * rng.f32().sqrt();
            let a = 2.0 * std::f32::consts::PI * rng.f32();
            let mut p = light * 3.0 + t * (r * a.cos()) + b * (r * a.sin());
            let mut d = -light;
            let mut weight = PI * 1.05f64.powi(2);
            let mut score = 0.0;
            let mut scattered = false;
            let mut inside = false;
            let mut t_min = 0.0;
            for _ in 0..100_000 {
                let s = if inside {
                    -(1.0 - rng.f32()).ln() / sigma_t
                } else {
                    f32::INFINITY
                };
                match bvh.closest(p, d, t_min, s) {
                    Some(hit) => {
                        p += d * hit.t;
                        t_min = 1e-4;
                        let Some((next, w)) = cross(&hit, d, &mut rng) else {
                            break;
                        };
                        let n = bvh.triangle(hit.triangle).geometric_normal();
                        weight *= w as f64;
                        d = next;
                        inside = d.dot(n) < 0.0;
                    }
                    None if inside => {
                        p += d * s;
                        t_min = 0.0;
                        if rng.f32() >= albedo {
                            break;
                        }
                        scattered = true;
                        let z = 1.0 - 2.0 * rng.f32();
                        let phi = 2.0 * std::f32::consts::PI * rng.f32();
                        let q = (1.0 - z * z).max(0.0).sqrt();
                        d = Vec3::new(q * phi.cos(), q * phi.sin(), z);
                    }
                    None => {
                        // Left the sphere (or missed it): scored if it ever entered and, for
                        // an index-matched sphere, scattered.
                        if t_min > 0.0 && (scattered || eta != 1.0) {
                            score = weight;
                        }
                        break;
                    }
                }
            }
            scored.push(score);
        }
        let (forward, forward_err) = mean_and_error(&scored);
        eprintln!(
            "sigma_t {sigma_t}, albedo {albedo}, eta {eta}: path tracer {backward:.4} +- \
             {backward_err:.4}, photons {forward:.4} +- {forward_err:.4}"
        );
        let tolerance = 4.0 * (backward_err.powi(2) + forward_err.powi(2)).sqrt() + 2e-3 * forward;
        assert!(
            (backward - forward).abs() < tolerance,
            "sigma_t {sigma_t}, albedo {albedo}, eta {eta}: path tracer {backward} +- \
             {backward_err}, photons {forward} +- {forward_err}"
        );
    }
}

/// A sphere of albedo 1 (no absorption) gives back all the light it intercepts: the flux of
/// radiance leaving through a slightly larger sphere around it equals the irradiance times the
/// mesh's projected area. Index-matched, the light that crosses without scattering leaves in the
/// light's own direction, a delta that no sampled ray sees: for a sphere of optical radius
/// `tau` it is `(1 - e^(-2 tau) (1 + 2 tau)) / (2 tau^2)` of the intercepted light (2 % for
/// tau = 5), so the rest must come back. Through a rough dielectric boundary that light is seen
/// (it is refracted twice), but the single-scattering microfacet model (no light scattered
/// between microfacets) loses energy at every boundary interaction: its albedo from inside at
/// roughness 0.5 is 0.95 at normal incidence and 0.71 at grazing, where total internal
/// reflection keeps a path bouncing. There the test checks that no energy is created and that
/// no more is lost than that worst single interaction loses.
#[test]
fn albedo_one_returns_all_light() {
    let light = Vec3::new(0.3, 1.0, 0.5).normalize();
    let (mesh, model, projected) = unit_sphere(light);
    let assets = assets(vec![mesh]);
    let tau = 5.0f64;
    let unscattered = (1.0 - (-2.0 * tau).exp() * (1.0 + 2.0 * tau)) / (2.0 * tau * tau);
    for (eta, roughness, lowest, highest) in [
        (1.0f32, 0.3, 0.99 - unscattered, 1.01 - unscattered),
        (1.3, 0.5, 0.71, 1.0),
    ] {
        let frame = lit_sphere(model, grey(0.0, tau as f32, 0.0, eta), roughness, light);
        let truth = Truth::new(&frame, &assets).expect("a valid sphere");
        let (flux, err) = flux_out(&truth, 20_000, 9);
        let (ratio, ratio_err) = (flux / projected, err / projected);
        eprintln!(
            "eta {eta}: flux out {flux:.4} +- {err:.4}, intercepted {projected:.4}, ratio \
             {ratio:.4} +- {ratio_err:.4}, expected {lowest:.4} to {highest:.4}"
        );
        assert!(
            ratio > lowest - 4.0 * ratio_err && ratio < highest + 4.0 * ratio_err,
            "eta {eta}: out / in = {ratio} +- {ratio_err}, expected {lowest} to {highest}"
        );
    }
}

/// A small frame: a skin-like sphere (per-channel absorption) under a directional light and a
/// point light, beside an opaque box.
fn small_scene(eta: f32, roughness: f32) -> (FrameData, Assets) {
    let medium = Medium {
        sigma_a: [0.3, 1.5, 4.0],
        sigma_s: [8.0, 9.0, 10.0],
        g: [0.0, 0.3, 0.6],
        eta,
    };
    let objects = vec![
        translucent(
            "ball",
            0,
            Mat4::from_scale(Vec3::splat(0.1)),
            medium,
            roughness,
        ),
        ObjectData {
            name: "block".into(),
            mesh: MeshHandle(1),
            model: Mat4::IDENTITY,
            kind: ObjectKind::Opaque(Opaque {
                albedo: Vec3::new(0.8, 0.6, 0.4),
                texture: None,
            }),
        },
    ];
    let lights = vec![
        sun(Vec3::new(-0.5, 0.8, 0.6), 3.0),
        LightData::Point(PointLight {
            position: Vec3::new(2.0, 1.0, 2.0),
            intensity: Vec3::splat(6.0),
        }),
    ];
    let block = box_mesh(Vec3::new(-3.0, -3.0, -2.0), Vec3::new(3.0, 3.0, -1.5));
    (
        frame(objects, lights, Vec3::new(0.0, 0.5, 4.0), (16, 16)),
        assets(vec![sphere_mesh(), block]),
    )
}

fn render(frame: &FrameData, assets: &Assets, spp: u32, seed: u64) -> Vec<[f32; 3]> {
    truth::render(frame, assets, &TruthOptions { spp, seed }, &|_, _| {})
        .expect("a valid frame")
        .0
        .pixels
}

fn rmse(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] as f64 - q[c] as f64).powi(2)))
        .sum();
    (sum / (3 * a.len()) as f64).sqrt()
}

/// Independent renders differ by noise only, and four times the samples halve it.
#[test]
fn rmse_falls_as_one_over_sqrt_spp() {
    let (frame, assets) = small_scene(1.0, 0.3);
    let coarse = rmse(
        &render(&frame, &assets, 4, 1),
        &render(&frame, &assets, 4, 2),
    );
    let fine = rmse(
        &render(&frame, &assets, 16, 3),
        &render(&frame, &assets, 16, 4),
    );
    eprintln!(
        "RMSE between independent renders: 4 spp {coarse:.5}, 16 spp {fine:.5}, ratio {:.3}",
        coarse / fine
    );
    assert!(fine > 0.0);
    assert!(
        (1.6..2.5).contains(&(coarse / fine)),
        "4x the samples should halve the noise: {coarse} -> {fine}"
    );
}

/// The same seed gives the same image on one thread and on three, for both boundaries.
#[test]
fn images_do_not_depend_on_the_thread_count() {
    for eta in [1.0, 1.3] {
        let (frame, assets) = small_scene(eta, 0.4);
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool")
                .install(|| {
                    truth::render(
                        &frame,
                        &assets,
                        &TruthOptions { spp: 2, seed: 3 },
                        &|_, _| {},
                    )
                })
                .expect("a valid frame")
                .0
        };
        let (one, three) = (on(1), on(3));
        assert_eq!(one.pixels, three.pixels, "eta {eta}");
        assert!(one.pixels.iter().any(|p| p[0] > 0.0), "the ball is lit");
        assert_eq!(one.meta("lucent.renderer"), Some("cpu-truth"));
        assert_eq!(one.meta("lucent.spp"), Some("2"));
    }
}

/// Without translucent objects the truth is the reference image, pixel for pixel: the same
/// camera rays, Lambertian shading, shadows and background.
#[test]
fn opaque_surfaces_are_shaded_as_the_reference_shades_them() {
    let (mut frame, assets) = small_scene(1.0, 0.3);
    frame.objects[0].kind = ObjectKind::Opaque(Opaque {
        albedo: Vec3::new(0.2, 0.9, 0.5),
        texture: None,
    });
    let truth = render(&frame, &assets, 3, 5);
    let reference = reference::render(
        &frame,
        &assets,
        &ReferenceOptions { spp: 3, seed: 5 },
        &|_, _| {},
    );
    assert_eq!(truth, reference.pixels);
    assert!(truth.iter().any(|p| p[1] > 0.0));
}

#[test]
fn a_smooth_boundary_with_delta_lights_is_refused_by_name() {
    let (frame, assets) = small_scene(1.3, 0.0);
    let err = truth::render(
        &frame,
        &assets,
        &TruthOptions { spp: 1, seed: 1 },
        &|_, _| {},
    )
    .expect_err("a smooth dielectric cannot be rendered under delta lights")
    .to_string();
    assert!(
        err.contains("\"ball\"") && err.contains("roughness"),
        "{err}"
    );
    // Index-matched, the same roughness is fine: there is no boundary to refract at.
    let (frame, assets) = small_scene(1.0, 0.0);
    assert!(Truth::new(&frame, &assets).is_ok());
}
