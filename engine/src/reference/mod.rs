//! The offline CPU reference renderer: the same [`FrameData`] as the real-time renderer (camera,
//! objects, materials in scene units, lights with environments expanded to their directional
//! lights), integrated without the real-time approximations, so that the real-time images can be
//! measured against it.
//!
//! Per pixel, jittered camera rays find the visible point `x_o`. Opaque surfaces are Lambertian
//! with exact shadow rays. Translucent surfaces get the specular reflection plus the subsurface
//! term of METHOD.md section 2 for delta lights,
//!
//! ```text
//! L_o = T(eta, n_o.w_o) sum_lights Integral_A S_d(x_i, w_l; x_o) T(eta, n_i.w_l) E(x_i) (n_i.w_l) V(x_i) dA_i
//! ```
//!
//! over the whole surface of the object `x_o` belongs to (light does not scatter from one object
//! into another), estimated without bias by sampling `x_i` with probe rays through the object or
//! with rays from a directional light, combined by multiple importance sampling (`subsurface`).
//! The image is rendered in square tiles of `TILE` pixels a side: each round of camera samples
//! of a tile pools the entry points of its exit points on each object, so one light or probe
//! ray serves every pixel of the tile (each pixel's estimate stays unbiased).
//! Unlike the real-time method there is no light-map resolution, no disk truncation, no
//! radiance-map directions and no depth bias: every `x_i` of the object can be chosen, and its
//! visibility from each light is an exact ray cast.

pub mod bvh;
pub mod sampling;
mod subsurface;
mod tiles;

use crate::bssrdf::{self, MaterialRaw};
use crate::extract::{FrameData, LightData, ObjectKind};
use crate::rng::Pcg32;
use crate::shading;
use crate::world::Assets;
use bvh::{Bvh, Hit, Triangle};
use glam::Vec3;
use lucent_formats::image::HdrImage;
use lucent_formats::texture::{Texture, UvTransform};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
use subsurface::Pool;
pub use tiles::parallel_image;
use tiles::parallel_tiles;

/// Pixels per side of the tiles whose camera samples share their entry points. A 2 x 2 tile
/// spans about a millimetre on the content scenes at 256 x 256, below the media's scattering
/// ranges, so its pixels' entry points serve each other about as well as their own: four times
/// the entry points per pixel for four times the S_d evaluations and the same rays. The pooled
/// points lower each pixel's noise, not that of the tile's mean (their number is the tile's).
const TILE: u32 = 2;

/// How much work a reference render does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReferenceOptions {
    /// Camera samples per pixel; each draws 8 entry-point samples per translucent hit (the
    /// subsurface module's `SAMPLES`), shared with the other pixels of its tile.
    pub spp: u32,
    /// Seed of every random number (the same seed gives the same image on any thread count).
    pub seed: u64,
}

/// What a render cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderStats {
    pub seconds: f64,
    /// Number of S_d evaluations (one per sampled entry point and unoccluded light).
    pub bssrdf_evaluations: u64,
}

impl RenderStats {
    pub fn bssrdf_evaluations_per_second(&self) -> f64 {
        self.bssrdf_evaluations as f64 / self.seconds.max(1e-9)
    }
}

/// Renders the frame: `progress(done, total)` is called with pixel counts as rows finish.
pub fn render(
    frame: &FrameData,
    assets: &Assets,
    opts: &ReferenceOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> HdrImage {
    render_with_stats(frame, assets, opts, progress).0
}

/// [`render`], also returning its cost. The image's metadata records the renderer, spp, seed,
/// model, seconds and BSSRDF evaluations.
pub fn render_with_stats(
    frame: &FrameData,
    assets: &Assets,
    opts: &ReferenceOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> (HdrImage, RenderStats) {
    let start = Instant::now();
    let reference = Reference::new(frame, assets);
    let evaluations = AtomicU64::new(0);
    let mut image = parallel_tiles(
        frame.settings.size,
        (TILE, TILE),
        progress,
        &|x, y, size| {
            let mut count = 0;
            let p = reference.tile(x, y, size, opts, &mut count);
            evaluations.fetch_add(count, Ordering::Relaxed);
            p
        },
    );
    let stats = RenderStats {
        seconds: start.elapsed().as_secs_f64(),
        bssrdf_evaluations: evaluations.into_inner(),
    };
    let model = frame.settings.model().name();
    image.metadata = vec![
        ("lucent.renderer".into(), "cpu-reference".into()),
        ("lucent.spp".into(), opts.spp.to_string()),
        ("lucent.seed".into(), opts.seed.to_string()),
        ("lucent.model".into(), model.into()),
        ("lucent.seconds".into(), format!("{:.3}", stats.seconds)),
        (
            "lucent.bssrdf_evaluations".into(),
            stats.bssrdf_evaluations.to_string(),
        ),
        (
            "lucent.bssrdf_evaluations_per_second".into(),
            format!("{:.0}", stats.bssrdf_evaluations_per_second()),
        ),
    ];
    (image, stats)
}

struct Medium {
    /// The material's `S_d` under the frame's model (its constants in `.raw`).
    sd: bssrdf::MaterialSd,
    eta: f32,
    roughness: f32,
    /// Per channel, the sigma of the exponential radius distribution.
    sigma: [f32; 3],
    /// The smallest of `sigma`: the longest scattering range.
    sigma_min: f32,
    /// The texture that tints the light entering, where the medium has one.
    tint: Option<crate::world::EntryTint>,
}

impl Medium {
    /// The scale of the light entering at `xi`: the texture's tint there, else 1.
    fn entry_tint(&self, xi: &SurfacePoint) -> Vec3 {
        self.tint.as_ref().map_or(Vec3::ONE, |t| t.at(xi.uv))
    }
}

enum Surface {
    /// Lambertian: `albedo` times the texture's colour at the transformed coordinates.
    Opaque {
        albedo: Vec3,
        texture: Option<(Arc<Texture>, UvTransform)>,
    },
    Translucent(Box<Medium>),
}

struct Object {
    surface: Surface,
    /// Bounding sphere, so a probe line can be made to cross the whole object.
    centre: Vec3,
    radius: f32,
    /// Whether the mesh is closed (every edge shared by two triangles): then the first surface
    /// a light's ray meets faces the light.
    closed: bool,
}

/// What a camera ray sees.
enum Shade<'r> {
    /// The whole radiance (background, opaque surface).
    Done(Vec3),
    /// A translucent surface, whose subsurface term is still to be estimated.
    Translucent(TranslucentHit<'r>),
}

/// A camera ray's translucent hit: `L = specular + t_o * subsurface(sp)`.
struct TranslucentHit<'r> {
    specular: Vec3,
    /// Fresnel transmittance towards the viewer.
    t_o: f32,
    /// The hit with the mesh's own normals (the subsurface integral's exit point).
    sp: SurfacePoint,
    medium: &'r Medium,
}

/// A surface point found by a ray.
#[derive(Debug, Clone, Copy)]
pub struct SurfacePoint {
    pub x: Vec3,
    /// Interpolated vertex normal (unit): used for shading and in S_d.
    pub shading: Vec3,
    /// Unit geometric normal of the triangle (outward for closed meshes): used for the area
    /// measure and ray offsets.
    pub geometric: Vec3,
    /// Index of the object in `FrameData::objects`.
    pub object: u32,
    /// Interpolated texture coordinates.
    pub uv: [f32; 2],
}

impl SurfacePoint {
    /// The point with its normals turned towards `wo` (a surface seen from behind, like an open
    /// mesh or a floor seen from below, is shaded from the side it is seen from).
    pub fn facing(&self, wo: Vec3) -> SurfacePoint {
        if self.geometric.dot(wo) < 0.0 {
            SurfacePoint {
                geometric: -self.geometric,
                shading: -self.shading,
                ..*self
            }
        } else {
            *self
        }
    }
}

/// A frame prepared for ray casting: the BVH over every object's world-space triangles, the
/// per-object materials and the lights. Tests use it to render single pixels.
pub struct Reference<'a> {
    frame: &'a FrameData,
    bvh: Bvh,
    objects: Vec<Object>,
    /// Ray offset along the geometric normal, relative to the scene's size, so that a shadow
    /// or probe ray does not hit the triangle it starts on.
    eps: f32,
    /// Index in `frame.lights` and unit direction towards the light of every directional light:
    /// the lights whose rays sample entry points.
    directional: Vec<(usize, Vec3)>,
    /// A sphere around every triangle, from which rays of a directional light start.
    scene_centre: Vec3,
    scene_radius: f32,
}

impl<'a> Reference<'a> {
    pub fn new(frame: &'a FrameData, assets: &Assets) -> Reference<'a> {
        let mut triangles = Vec::new();
        let mut objects = Vec::new();
        let mut scene_extent = 0.0f32;
        let mut scene_box = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (id, o) in frame.objects.iter().enumerate() {
            let mesh = &assets.meshes[o.mesh.0];
            let normal_matrix = o.model.inverse().transpose();
            let positions: Vec<Vec3> = mesh
                .positions
                .iter()
                .map(|&p| o.model.transform_point3(Vec3::from(p)))
                .collect();
            let normals: Vec<Vec3> = mesh
                .normals
                .iter()
                .map(|&n| {
                    normal_matrix
                        .transform_vector3(Vec3::from(n))
                        .normalize_or_zero()
                })
                .collect();
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for &p in &positions {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            scene_extent = scene_extent.max(lo.abs().max(hi.abs()).max_element());
            scene_extent = scene_extent.max((hi - lo).max_element());
            scene_box = (scene_box.0.min(lo), scene_box.1.max(hi));
            let uv = |i: usize| mesh.uvs.as_ref().map_or([0.0; 2], |uvs| uvs[i]);
            for t in &mesh.indices {
                let [a, b, c] = t.map(|i| i as usize);
                triangles.push(Triangle {
                    p: [positions[a], positions[b], positions[c]],
                    n: [normals[a], normals[b], normals[c]],
                    uv: [uv(a), uv(b), uv(c)],
                    object: id as u32,
                });
            }
            let centre = (lo + hi) * 0.5;
            let surface = match &o.kind {
                ObjectKind::Opaque(op) => Surface::Opaque {
                    albedo: op.albedo,
                    texture: op
                        .texture
                        .map(|t| (assets.textures[t.texture].clone(), t.transform)),
                },
                ObjectKind::Translucent { material, .. } => {
                    let raw = MaterialRaw::new(&material.medium);
                    let floor = bssrdf::sampling_sigma(&raw);
                    // Sampling each channel's own range (one-sample MIS over channels) keeps
                    // strongly absorbing channels (ketchup's green and blue) from being
                    // sampled only at the longest range.
                    let sigma: [f32; 3] = std::array::from_fn(|c| {
                        let s = raw.sigma_tr[c];
                        if s.is_finite() { s.max(floor) } else { floor }
                    });
                    let sigma_min = sigma.iter().copied().fold(f32::INFINITY, f32::min);
                    Surface::Translucent(Box::new(Medium {
                        sd: bssrdf::MaterialSd::new(frame.settings.model(), raw),
                        eta: material.medium.eta,
                        roughness: material.roughness,
                        sigma,
                        sigma_min,
                        tint: material.texture.map(|t| {
                            crate::world::EntryTint::new(
                                assets.textures[t.texture].clone(),
                                t.transform,
                            )
                        }),
                    }))
                }
            };
            objects.push(Object {
                surface,
                centre,
                radius: (hi - lo).length() * 0.5,
                closed: assets.topology.get(o.mesh.0).is_some_and(|t| t.is_closed()),
            });
        }
        let eps = 2e-5 * scene_extent.max(1e-6);
        let directional = frame
            .lights
            .iter()
            .enumerate()
            .filter_map(|(i, l)| match l {
                LightData::Directional(d) => Some((i, d.direction)),
                LightData::Point(_) => None,
            })
            .collect();
        let (scene_centre, scene_radius) = if triangles.is_empty() {
            (Vec3::ZERO, 0.0)
        } else {
            let (lo, hi) = scene_box;
            ((lo + hi) * 0.5, (hi - lo).length() * 0.5 + eps)
        };
        Reference {
            frame,
            bvh: Bvh::new(triangles),
            objects,
            eps,
            directional,
            scene_centre,
            scene_radius,
        }
    }

    /// The estimate of pixel (x, y) (top-left origin) with `opts.spp` jittered camera samples,
    /// rendered alone (a tile of one pixel); `evaluations` counts the S_d evaluations.
    pub fn pixel(&self, x: u32, y: u32, opts: &ReferenceOptions, evaluations: &mut u64) -> Vec3 {
        self.tile(x, y, (1, 1), opts, evaluations)[0]
    }

    /// The estimates of the `size.0 x size.1` pixels (row by row) of the tile whose top-left
    /// pixel is (x, y), with `opts.spp` jittered camera samples each. The camera rays of a
    /// pixel come from its own random stream of `opts.seed` (those of [`Reference::pixel_mean`]),
    /// the entry points from the tile's. Each round of samples pools the entry points of the
    /// tile's exit points on each translucent object (the subsurface module); `evaluations`
    /// counts the S_d evaluations.
    pub fn tile(
        &self,
        x: u32,
        y: u32,
        size: (u32, u32),
        opts: &ReferenceOptions,
        evaluations: &mut u64,
    ) -> Vec<Vec3> {
        let n = (size.0 * size.1) as usize;
        let pixel = |k: usize| (x + k as u32 % size.0, y + k as u32 / size.0);
        let mut cameras: Vec<Pcg32> = (0..n)
            .map(|k| {
                let (px, py) = pixel(k);
                self.pixel_rng(px, py, opts)
            })
            .collect();
        let (w, h) = self.frame.settings.size;
        let tile_stream = u64::from(w) * u64::from(h) + u64::from(y) * u64::from(w) + u64::from(x);
        let mut rng = Pcg32::new(opts.seed, tile_stream);
        // f64 sums: thousands of f32 additions would round the mean noticeably.
        let mut sums = vec![glam::DVec3::ZERO; n];
        let mut hits: Vec<(usize, TranslucentHit)> = Vec::with_capacity(n);
        let mut points = Vec::with_capacity(n);
        let mut out = vec![Vec3::ZERO; n];
        let mut pool = Pool::default();
        for _ in 0..opts.spp {
            hits.clear();
            for (k, (sum, camera)) in sums.iter_mut().zip(&mut cameras).enumerate() {
                let (px, py) = pixel(k);
                let dir = self.camera_ray(px, py, camera);
                match self.shade(self.frame.camera.eye, dir) {
                    Shade::Done(l) => *sum += l.as_dvec3(),
                    Shade::Translucent(t) => hits.push((k, t)),
                }
            }
            hits.sort_by_key(|h| h.1.sp.object);
            for group in hits.chunk_by(|a, b| a.1.sp.object == b.1.sp.object) {
                points.clear();
                points.extend(group.iter().map(|h| h.1.sp));
                let medium = group[0].1.medium;
                let out = &mut out[..group.len()];
                self.subsurface(&points, medium, &mut rng, &mut pool, evaluations, out);
                for ((k, t), sub) in group.iter().zip(out.iter()) {
                    sums[*k] += (t.specular + t.t_o * *sub).as_dvec3();
                }
            }
        }
        let spp = f64::from(opts.spp.max(1));
        sums.iter().map(|s| (*s / spp).as_vec3()).collect()
    }

    /// The random stream of pixel (x, y)'s camera samples for `opts.seed`.
    fn pixel_rng(&self, x: u32, y: u32, opts: &ReferenceOptions) -> Pcg32 {
        let w = self.frame.settings.size.0;
        Pcg32::new(opts.seed, u64::from(y) * u64::from(w) + u64::from(x))
    }

    /// The direction of a camera ray through a uniformly jittered point of pixel (x, y).
    fn camera_ray(&self, x: u32, y: u32, rng: &mut Pcg32) -> Vec3 {
        let (w, h) = self.frame.settings.size;
        let ndc_x = (x as f32 + rng.f32()) / w as f32 * 2.0 - 1.0;
        let ndc_y = 1.0 - (y as f32 + rng.f32()) / h as f32 * 2.0;
        self.frame.camera.ray_direction(ndc_x, ndc_y)
    }

    /// The mean of `radiance(origin, dir, rng)` over `opts.spp` jittered camera rays through
    /// pixel (x, y) (top-left origin), with the pixel's own random stream of `opts.seed`.
    pub fn pixel_mean(
        &self,
        x: u32,
        y: u32,
        opts: &ReferenceOptions,
        radiance: &mut dyn FnMut(Vec3, Vec3, &mut Pcg32) -> Vec3,
    ) -> Vec3 {
        let mut rng = self.pixel_rng(x, y, opts);
        // An f64 sum: thousands of f32 additions would round the mean noticeably.
        let mut sum = glam::DVec3::ZERO;
        for _ in 0..opts.spp {
            let dir = self.camera_ray(x, y, &mut rng);
            sum += radiance(self.frame.camera.eye, dir, &mut rng).as_dvec3();
        }
        (sum / f64::from(opts.spp.max(1))).as_vec3()
    }

    /// One-sample estimate of the radiance arriving at `origin` from direction `-dir` (a
    /// translucent hit's subsurface term from its own entry points alone).
    pub fn radiance(
        &self,
        origin: Vec3,
        dir: Vec3,
        rng: &mut Pcg32,
        evaluations: &mut u64,
    ) -> Vec3 {
        match self.shade(origin, dir) {
            Shade::Done(l) => l,
            Shade::Translucent(t) => {
                let mut sub = [Vec3::ZERO];
                let mut pool = Pool::default();
                self.subsurface(&[t.sp], t.medium, rng, &mut pool, evaluations, &mut sub);
                t.specular + t.t_o * sub[0]
            }
        }
    }

    /// What a ray from `origin` along `dir` sees, but for the subsurface term of a translucent
    /// surface, which is left to the caller.
    fn shade(&self, origin: Vec3, dir: Vec3) -> Shade<'_> {
        let Some(hit) = self.bvh.closest(origin, dir, 0.0, f32::INFINITY) else {
            return Shade::Done(self.background(dir));
        };
        let sp = self.surface_point(&hit);
        let wo = -dir;
        // Like the real-time renderer, a surface seen from behind (an open mesh, a floor seen
        // from below) is shaded with its normals turned towards the viewer. The subsurface
        // integral keeps the mesh's outward normals: it describes the object, not the view.
        let seen = sp.facing(wo);
        match &self.objects[sp.object as usize].surface {
            Surface::Opaque { albedo, texture } => {
                let albedo = match texture {
                    Some((t, transform)) => {
                        let c = t.sample(transform.apply(seen.uv));
                        *albedo * Vec3::new(c[0], c[1], c[2])
                    }
                    None => *albedo,
                };
                Shade::Done(self.lambert_direct(&seen, albedo))
            }
            Surface::Translucent(m) => {
                let mut specular = Vec3::ZERO;
                for light in &self.frame.lights {
                    let (wl, e, dist) = shading::incident(light, seen.x);
                    let cos = seen.shading.dot(wl);
                    if cos > 0.0 && self.visible(&seen, wl, dist) {
                        let f = shading::specular(seen.shading, wo, wl, m.roughness, m.eta);
                        specular += e * (f * cos);
                    }
                }
                Shade::Translucent(TranslucentHit {
                    specular,
                    t_o: bssrdf::fresnel_t(seen.shading.dot(wo).clamp(0.0, 1.0), m.eta),
                    sp,
                    medium: m,
                })
            }
        }
    }

    /// Direct light reflected by a Lambertian surface of `albedo` at `seen` (normals facing the
    /// viewer), with exact shadows: the shading of every opaque surface.
    pub fn lambert_direct(&self, seen: &SurfacePoint, albedo: Vec3) -> Vec3 {
        let brdf = shading::lambert(albedo);
        let mut l = Vec3::ZERO;
        for light in &self.frame.lights {
            let (wl, e, dist) = shading::incident(light, seen.x);
            let cos = seen.shading.dot(wl);
            if cos > 0.0 && self.visible(seen, wl, dist) {
                l += brdf * e * cos;
            }
        }
        l
    }

    /// The hierarchy over every object's world-space triangles.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Ray offset along the geometric normal (scene units) that keeps a ray from hitting the
    /// triangle it starts on.
    pub fn eps(&self) -> f32 {
        self.eps
    }

    /// Whether the light in direction `wl` at distance `dist` reaches `sp` (shadow ray from
    /// just above the surface on the light's side).
    pub fn visible(&self, sp: &SurfacePoint, wl: Vec3, dist: f32) -> bool {
        let side = if sp.geometric.dot(wl) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let origin = sp.x + sp.geometric * (side * self.eps);
        let t_max = if dist.is_finite() {
            dist - 2.0 * self.eps
        } else {
            f32::INFINITY
        };
        !self.bvh.occluded(origin, wl, 0.0, t_max)
    }

    /// The surface point of a hit, with its interpolated and geometric normals.
    pub fn surface_point(&self, hit: &Hit) -> SurfacePoint {
        let tri = self.bvh.triangle(hit.triangle);
        let w = 1.0 - hit.u - hit.v;
        let x = tri.p[0] * w + tri.p[1] * hit.u + tri.p[2] * hit.v;
        let geometric = tri.geometric_normal().normalize_or_zero();
        let interpolated = tri.n[0] * w + tri.n[1] * hit.u + tri.n[2] * hit.v;
        let shading = interpolated.try_normalize().unwrap_or(geometric);
        let uv =
            std::array::from_fn(|k| tri.uv[0][k] * w + tri.uv[1][k] * hit.u + tri.uv[2][k] * hit.v);
        SurfacePoint {
            x,
            shading,
            geometric,
            object: tri.object,
            uv,
        }
    }

    /// What a camera ray that hits nothing sees: the environment's background map (bilinear,
    /// equirectangular convention of `lucent_formats::envlights`) or the settings' colour.
    pub fn background(&self, dir: Vec3) -> Vec3 {
        let Some(map) = &self.frame.background else {
            return Vec3::from(self.frame.settings.background);
        };
        if map.width == 0 || map.height == 0 {
            return Vec3::from(self.frame.settings.background);
        }
        let (u, v) = lucent_formats::envlights::direction_to_uv(dir.to_array());
        let fx = u * map.width as f32 - 0.5;
        let fy = (v * map.height as f32 - 0.5).clamp(0.0, (map.height - 1) as f32);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let wrap = |x: f32| (x as i64).rem_euclid(map.width as i64) as usize;
        let (xa, xb) = (wrap(x0), wrap(x0 + 1.0));
        let ya = y0 as usize;
        let yb = (ya + 1).min(map.height - 1);
        let px = |x: usize, y: usize| Vec3::from(map.get(x, y));
        let top = px(xa, ya).lerp(px(xb, ya), tx);
        let bottom = px(xa, yb).lerp(px(xb, yb), tx);
        top.lerp(bottom, ty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extract::CameraData;
    use crate::world::Camera;
    use lucent_formats::scene::Settings;
    use std::sync::Arc;

    #[test]
    fn background_shows_the_map_texel_seen_in_each_direction() {
        let (w, h) = (8, 4);
        let mut map = HdrImage::new(w, h);
        for (i, p) in map.pixels.iter_mut().enumerate() {
            *p = [i as f32, 100.0 - i as f32, 1.0];
        }
        let camera = Camera {
            eye: Vec3::ZERO,
            target: -Vec3::Z,
            up: Vec3::Y,
            fov_y_deg: 40.0,
        };
        let frame = FrameData {
            camera: CameraData::new(&camera, 1, 1),
            objects: Vec::new(),
            lights: Vec::new(),
            light_groups: Vec::new(),
            background: Some(Arc::new(map.clone())),
            settings: Settings::default(),
        };
        let reference = Reference::new(&frame, &Assets::default());
        let mut rng = Pcg32::new(1, 1);
        let mut evaluations = 0;
        for y in 0..h {
            for x in 0..w {
                // The direction through a texel centre sees exactly that texel.
                let d = lucent_formats::envlights::uv_to_direction(
                    (x as f32 + 0.5) / w as f32,
                    (y as f32 + 0.5) / h as f32,
                );
                let got = reference.radiance(Vec3::ZERO, Vec3::from(d), &mut rng, &mut evaluations);
                let want = Vec3::from(map.get(x, y));
                assert!(
                    (got - want).abs().max_element() < 1e-3,
                    "texel ({x}, {y}): {got} vs {want}"
                );
            }
        }
        // Without a map, the settings' colour.
        let plain = FrameData {
            background: None,
            settings: Settings {
                background: [0.1, 0.2, 0.3],
                ..Settings::default()
            },
            ..frame.clone()
        };
        let reference = Reference::new(&plain, &Assets::default());
        let got = reference.radiance(Vec3::ZERO, Vec3::X, &mut rng, &mut evaluations);
        assert_eq!(got, Vec3::new(0.1, 0.2, 0.3));
    }

    /// The same seed gives the same image whatever the number of threads.
    #[test]
    fn images_do_not_depend_on_the_thread_count() {
        let positions = vec![
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, -1.0],
            [0.0, 1.0, -1.0],
            [0.0, 0.0, 1.0],
        ];
        let indices = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        let mesh = lucent_formats::mesh::Mesh::new(
            std::path::Path::new("tetrahedron"),
            positions,
            indices,
        )
        .expect("the tetrahedron is a valid mesh");
        let assets = Assets {
            topology: vec![mesh.topology()],
            meshes: vec![Arc::new(mesh)],
            textures: Vec::new(),
        };
        let medium = lucent_formats::material::preset("potato")
            .expect("potato is a preset")
            .medium;
        let camera = Camera {
            eye: Vec3::new(0.5, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 40.0,
        };
        let settings = Settings {
            size: (12, 8),
            ..Settings::default()
        };
        let frame = FrameData {
            camera: CameraData::new(&camera, 12, 8),
            objects: vec![crate::extract::ObjectData {
                name: "tetrahedron".into(),
                mesh: crate::world::MeshHandle(0),
                model: glam::Mat4::IDENTITY,
                kind: ObjectKind::Translucent {
                    material: crate::world::Translucent {
                        medium: medium.scaled(10.0),
                        roughness: 0.3,
                        texture: None,
                    },
                    directions: vec![Vec3::Z],
                },
            }],
            lights: vec![crate::extract::LightData::Directional(
                crate::world::DirectionalLight {
                    direction: Vec3::new(0.3, 1.0, 0.5).normalize(),
                    irradiance: Vec3::splat(4.0),
                },
            )],
            light_groups: vec![1],
            background: None,
            settings,
        };
        let opts = ReferenceOptions { spp: 8, seed: 3 };
        let render_on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool can be made")
                .install(|| render(&frame, &assets, &opts, &|_, _| {}))
        };
        let one = render_on(1);
        let three = render_on(3);
        assert_eq!(one.pixels, three.pixels);
        assert!(
            one.pixels.iter().any(|p| p[0] > 0.0),
            "the tetrahedron is visible and lit"
        );
        assert_eq!(one.meta("lucent.spp"), Some("8"));
        assert_eq!(one.meta("lucent.renderer"), Some("cpu-reference"));
    }
}
