//! Physical truth for the models: an unbiased volumetric path tracer that treats every
//! translucent object as a closed homogeneous medium with its own per-channel `sigma_a`,
//! `sigma_s` and Henyey-Greenstein `g` (not only the reduced coefficients the dipoles see), on
//! the same [`FrameData`] as the real-time and reference renderers.
//!
//! What it shares with [`crate::reference`]: the BVH, the camera rays and pixel streams
//! ([`Reference::pixel_mean`]), the Lambertian shading of opaque surfaces with exact shadows,
//! the background, the lights ([`shading::incident`]) and the parallel image loop. So a truth
//! image differs from a reference image only where light travels through a translucent object.
//!
//! The light transport, per colour channel `c` (each camera sample traces one path per channel,
//! so the three channels are unbiased and no spectral weights can grow):
//!
//! - Inside a medium, free paths are exponential with `sigma_t[c]`; at each scattering event the
//!   path's weight is multiplied by the single-scattering albedo `sigma_s[c] / sigma_t[c]` and
//!   the new direction is drawn from Henyey-Greenstein `g[c]` ([`phase`]). Russian roulette ends
//!   faint paths without bias.
//! - An index-matched boundary (`eta = 1`) neither reflects nor refracts. Delta lights are
//!   reached from every scattering event by next-event estimation: phase function times the
//!   light's irradiance times the transmittance `exp(-sigma_t[c] l)` of the straight shadow ray
//!   through every index-matched medium it crosses.
//! - A rough dielectric boundary (`eta != 1`, GGX with `alpha = roughness^2`, [`dielectric`])
//!   reflects and refracts. A straight shadow ray cannot cross it, so next-event estimation
//!   happens at the boundary itself: where a path meets it (from either side), the BSDF towards
//!   each light times the light's irradiance and the shadow ray's transmittance is added, then
//!   the BSDF is sampled to continue. A smooth boundary (roughness 0) lets no delta light through
//!   by either route, so [`Truth::new`] refuses it when the frame has lights.
//!
//! Like the reference renderer, the scene is lit by its delta lights only: a camera ray that
//! misses everything sees the background, a path that leaves the translucent objects and
//! escapes carries nothing, and opaque surfaces are shaded by direct light only (they reflect no
//! light onto translucent objects; a path that reaches one ends). Objects must not overlap.

pub mod compare;
pub mod dielectric;
pub mod phase;

use crate::extract::{FrameData, LightData, ObjectKind};
use crate::reference::{self, Reference, ReferenceOptions, SurfacePoint};
use crate::rng::Pcg32;
use crate::shading;
use crate::world::Assets;
use glam::Vec3;
use lucent_formats::image::HdrImage;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// How much work a truth render does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TruthOptions {
    /// Camera samples per pixel; each traces one path per colour channel.
    pub spp: u32,
    /// Seed of every random number (the same seed gives the same image on any thread count).
    pub seed: u64,
}

/// What a render cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthStats {
    pub seconds: f64,
    /// Scattering events inside media, over all paths.
    pub events: u64,
}

/// Weight below which Russian roulette may end a path; survivors continue with this weight.
const ROULETTE_WEIGHT: f32 = 0.1;

/// Longest walk (surface interactions plus scattering events): a guard against a path caught
/// by broken geometry. In a medium of albedo 0.9999 a path's weight falls below the roulette
/// weight after 23 000 events, and roulette then ends it after about 10 000 more, so no path
/// of a real material comes near this.
const MAX_VERTICES: u32 = 1 << 22;

/// Most surfaces a shadow ray crosses before it is counted as blocked (broken geometry).
const MAX_CROSSINGS: u32 = 256;

/// The boundary of a medium.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Boundary {
    /// `eta = 1`: light passes straight through.
    IndexMatched,
    /// GGX rough dielectric of relative index `eta` and the object's roughness.
    Rough { eta: f32, roughness: f32 },
}

/// How many mean free paths deep a scattering event may be and still aim at the boundary
/// towards a light ([`Truth::aim`]): light refracted in there arrives attenuated by at most
/// `e^-8`. Deeper events leave that light to the walk alone (the choice depends on the event's
/// position only, so both estimators stay unbiased).
const AIM_DEPTH: f32 = 8.0;

/// A rough dielectric boundary's optics.
#[derive(Debug, Clone, Copy)]
struct BoundaryLobe {
    eta: f32,
    roughness: f32,
}

/// A scattering event of one channel's path: where, the direction the path arrived in, and
/// the medium's phase asymmetry and extinction there.
#[derive(Debug, Clone, Copy)]
struct Scatter {
    x: Vec3,
    d: Vec3,
    g: f32,
    sigma_t: f32,
}

impl Scatter {
    /// The density (1/sr, defective) with which the walk leaves this event along `w` and reaches
    /// `y` unscattered: the phase function times the transmittance.
    fn walk_pdf(&self, w: Vec3, y: Vec3) -> f32 {
        phase::hg(self.d.dot(w), self.g) * (-self.sigma_t * (y - self.x).length()).exp()
    }
}

/// Where a scattering event aims at a light: the light's direction `wl` and the outward normal
/// `n` of the boundary point straight towards it.
#[derive(Debug, Clone, Copy)]
struct Aim {
    wl: Vec3,
    n: Vec3,
}

impl Aim {
    /// The density (1/sr) of leaving the event along `w` by [`dielectric::sample_transmission`]
    /// from this aim.
    fn pdf(&self, w: Vec3, b: BoundaryLobe) -> f32 {
        dielectric::transmission_pdf(self.n, self.wl, -w, b.eta, b.roughness)
    }
}

#[derive(Debug, Clone, Copy)]
struct Medium {
    sigma_t: [f32; 3],
    albedo: [f32; 3],
    g: [f32; 3],
    boundary: Boundary,
}

enum Surface {
    Opaque { albedo: Vec3 },
    Translucent(Medium),
}

/// A frame the path tracer cannot render.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    #[error(
        "object \"{object}\": roughness 0 with eta = {eta} is a smooth dielectric boundary, \
         through which the path tracer cannot reach the frame's {lights} delta light(s) (a \
         refracted shadow ray from inside hits a light with probability 0); give the material a \
         roughness > 0 (for example roughness: 0.3) or eta = 1 (index-matched)"
    )]
    SmoothBoundary {
        object: String,
        eta: f32,
        lights: usize,
    },
}

/// A frame prepared for volumetric path tracing. Tests use [`Truth::radiance`] to estimate
/// single rays.
pub struct Truth<'a> {
    reference: Reference<'a>,
    frame: &'a FrameData,
    surfaces: Vec<Surface>,
}

impl<'a> Truth<'a> {
    /// Prepares `frame`; fails for a smooth dielectric boundary in a frame with lights, naming
    /// the object.
    pub fn new(frame: &'a FrameData, assets: &Assets) -> Result<Truth<'a>, TruthError> {
        let mut surfaces = Vec::with_capacity(frame.objects.len());
        for o in &frame.objects {
            surfaces.push(match &o.kind {
                ObjectKind::Opaque(op) => Surface::Opaque { albedo: op.albedo },
                ObjectKind::Translucent { material, .. } => {
                    let m = &material.medium;
                    let boundary = if m.eta == 1.0 {
                        Boundary::IndexMatched
                    } else if material.roughness > 0.0 {
                        Boundary::Rough {
                            eta: m.eta,
                            roughness: material.roughness,
                        }
                    } else if frame.lights.is_empty() {
                        // Nothing to reach: any boundary gives a black object; a very sharp
                        // GGX lobe stands in for the mirror.
                        Boundary::Rough {
                            eta: m.eta,
                            roughness: 0.0,
                        }
                    } else {
                        return Err(TruthError::SmoothBoundary {
                            object: o.name.clone(),
                            eta: m.eta,
                            lights: frame.lights.len(),
                        });
                    };
                    let sigma_t: [f32; 3] =
                        std::array::from_fn(|c| m.sigma_a[c].max(0.0) + m.sigma_s[c].max(0.0));
                    Surface::Translucent(Medium {
                        sigma_t,
                        albedo: std::array::from_fn(|c| {
                            if sigma_t[c] > 0.0 {
                                m.sigma_s[c].max(0.0) / sigma_t[c]
                            } else {
                                0.0
                            }
                        }),
                        g: m.g,
                        boundary,
                    })
                }
            });
        }
        Ok(Truth {
            reference: Reference::new(frame, assets),
            frame,
            surfaces,
        })
    }

    /// One-sample estimate of the radiance arriving at `origin` from direction `-dir` (one path
    /// per channel).
    pub fn radiance(&self, origin: Vec3, dir: Vec3, rng: &mut Pcg32) -> Vec3 {
        let mut events = 0;
        self.radiance_counted(origin, dir, rng, &mut events)
    }

    fn radiance_counted(&self, origin: Vec3, dir: Vec3, rng: &mut Pcg32, events: &mut u64) -> Vec3 {
        Vec3::from_array(std::array::from_fn(|c| {
            self.trace(origin, dir, c, rng, events)
        }))
    }

    /// The estimate of pixel (x, y) (top-left origin) with `opts.spp` camera samples.
    pub fn pixel(&self, x: u32, y: u32, opts: &TruthOptions, events: &mut u64) -> Vec3 {
        let camera = ReferenceOptions {
            spp: opts.spp,
            seed: opts.seed,
        };
        self.reference
            .pixel_mean(x, y, &camera, &mut |origin, dir, rng| {
                self.radiance_counted(origin, dir, rng, events)
            })
    }

    /// How far along a ray that leaves a surface point hits are ignored, so that it does not
    /// find the triangle it starts on. The ray starts at the point itself: moving the start off
    /// the surface instead would skip a layer of medium (or add one) and bias what a thin
    /// layer near the surface scatters, which at grazing angles is most of the light.
    fn skip(&self) -> f32 {
        self.reference.eps()
    }

    /// One path of channel `c`: the radiance it carries back to `origin` along `-dir`.
    fn trace(&self, origin: Vec3, dir: Vec3, c: usize, rng: &mut Pcg32, events: &mut u64) -> f32 {
        let bvh = self.reference.bvh();
        let (mut o, mut d) = (origin, dir);
        // Hits closer than this to `o` are the surface the path is leaving.
        let mut t_min = 0.0f32;
        let mut weight = 1.0f32;
        let mut radiance = 0.0f32;
        // The medium the path is in (an object index), if any.
        let mut inside: Option<usize> = None;
        // Whether the path has not met a translucent surface yet (a camera ray).
        let mut primary = true;
        // The scattering event the path went straight from, inside a rough dielectric, and
        // where it aimed at each light (`aims`): the second strategy of the boundary's
        // next-event estimation, for the balance heuristic.
        let mut scattered_at: Option<Scatter> = None;
        let mut aims: Vec<Option<Aim>> = Vec::new();
        for _ in 0..MAX_VERTICES {
            let free_path = match inside {
                Some(k) => match &self.surfaces[k] {
                    Surface::Translucent(m) => {
                        reference::sampling::sample_exponential(m.sigma_t[c], rng.f32())
                    }
                    Surface::Opaque { .. } => unreachable!("paths are only inside media"),
                },
                None => f32::INFINITY,
            };
            let Some(hit) = bvh.closest(o, d, t_min, free_path) else {
                match inside {
                    Some(k) if free_path.is_finite() => {
                        // A scattering event inside medium k.
                        let Surface::Translucent(m) = &self.surfaces[k] else {
                            unreachable!("paths are only inside media")
                        };
                        *events += 1;
                        o += d * free_path;
                        t_min = 0.0;
                        weight *= m.albedo[c];
                        let at = Scatter {
                            x: o,
                            d,
                            g: m.g[c],
                            sigma_t: m.sigma_t[c],
                        };
                        match m.boundary {
                            Boundary::IndexMatched => {
                                radiance += weight * self.medium_nee(o, d, m.g[c], c);
                            }
                            Boundary::Rough { eta, roughness } => {
                                aims.clear();
                                aims.extend(self.frame.lights.iter().map(|l| self.aim(&at, l, k)));
                                let b = BoundaryLobe { eta, roughness };
                                radiance += weight * self.aimed_nee(&at, k, b, &aims, c, rng);
                                scattered_at = Some(at);
                            }
                        }
                        d = phase::sample_hg(d, m.g[c], rng.f32(), rng.f32());
                        if weight < ROULETTE_WEIGHT {
                            if rng.f32() * ROULETTE_WEIGHT >= weight {
                                break;
                            }
                            weight = ROULETTE_WEIGHT;
                        }
                    }
                    // Escaped (or left a medium through a gap in its mesh): no light returns.
                    Some(_) => break,
                    None => {
                        if primary {
                            radiance += self.reference.background(d)[c];
                        }
                        break;
                    }
                }
                continue;
            };
            let sp = self.reference.surface_point(&hit);
            let n = sp.geometric;
            match &self.surfaces[sp.object as usize] {
                Surface::Opaque { albedo } => {
                    if primary {
                        radiance += self.reference.lambert_direct(&sp.facing(-d), *albedo)[c];
                    }
                    break;
                }
                Surface::Translucent(m) => {
                    primary = false;
                    match m.boundary {
                        Boundary::IndexMatched => {}
                        Boundary::Rough { eta, roughness } => {
                            let b = BoundaryLobe { eta, roughness };
                            let from = scattered_at.take().map(|at| (at, aims.as_slice()));
                            radiance += weight * self.boundary_nee(&sp, -d, b, from, c);
                            let u = [rng.f32(), rng.f32(), rng.f32()];
                            let Some(s) = dielectric::sample(n, -d, eta, roughness, u) else {
                                break;
                            };
                            weight *= s.weight;
                            d = s.wo;
                        }
                    }
                    // The side of the boundary the path continues on decides the medium.
                    inside = (d.dot(n) < 0.0).then_some(sp.object as usize);
                    o = sp.x;
                    t_min = self.skip();
                }
            }
        }
        radiance
    }

    /// Next-event estimation from a scattering event at `x` inside an index-matched medium,
    /// travelling along `d`: `sum_lights p(d.wl) E T`.
    fn medium_nee(&self, x: Vec3, d: Vec3, g: f32, c: usize) -> f32 {
        let mut sum = 0.0;
        for light in &self.frame.lights {
            let (wl, e, dist) = shading::incident(light, x);
            let p = phase::hg(d.dot(wl), g);
            if p > 0.0 && e[c] > 0.0 {
                sum += p * e[c] * self.transmittance(x, 0.0, wl, dist, c);
            }
        }
        sum
    }

    /// Next-event estimation at a rough boundary point `sp` reached from direction `wi`:
    /// `sum_lights f(wi, wl) |n.wl| E T`. When the path came straight from a scattering event
    /// (`from`, with that event's aims), each light's term is weighted by the balance heuristic
    /// against [`Self::aimed_nee`]'s estimate of the same light.
    fn boundary_nee(
        &self,
        sp: &SurfacePoint,
        wi: Vec3,
        b: BoundaryLobe,
        from: Option<(Scatter, &[Option<Aim>])>,
        c: usize,
    ) -> f32 {
        let n = sp.geometric;
        let mut sum = 0.0;
        for (j, light) in self.frame.lights.iter().enumerate() {
            let (wl, e, dist) = shading::incident(light, sp.x);
            let f = dielectric::eval(n, wi, wl, b.eta, b.roughness);
            if f > 0.0 && e[c] > 0.0 {
                let t = self.transmittance(sp.x, self.skip(), wl, dist, c);
                let mis = match from {
                    Some((at, aims)) => {
                        let p_walk = at.walk_pdf(-wi, sp.x);
                        let p_aim = aims[j].map_or(0.0, |a| a.pdf(-wi, b));
                        p_walk / (p_walk + p_aim)
                    }
                    None => 1.0,
                };
                sum += mis * f * n.dot(wl).abs() * e[c] * t;
            }
        }
        sum
    }

    /// Where a scattering event `at` inside rough medium `k` aims at `light`: the boundary point
    /// straight towards the light, if it is on `k`'s boundary within [`AIM_DEPTH`] mean free
    /// paths. Depends on `at` alone, so [`Self::boundary_nee`] can evaluate the density of a
    /// direction the walk drew.
    fn aim(&self, at: &Scatter, light: &LightData, k: usize) -> Option<Aim> {
        let (wl, _, _) = shading::incident(light, at.x);
        let reach = AIM_DEPTH / at.sigma_t;
        let hit = self.reference.bvh().closest(at.x, wl, 0.0, reach)?;
        let sp = self.reference.surface_point(&hit);
        (sp.object as usize == k && wl.dot(sp.geometric) > 0.0).then_some(Aim {
            wl,
            n: sp.geometric,
        })
    }

    /// The second strategy of the boundary's next-event estimation from a scattering event `at`
    /// inside rough medium `k`: for each light, a direction drawn from the transmission lobe of
    /// the boundary point it aims at ([`dielectric::sample_transmission`], light arriving along
    /// `-wl`), a straight ray to the boundary it actually meets, and there the BSDF towards the
    /// light: `p(d.w) exp(-sigma_t t) f |n.wl| E T / (p_walk + p_aim)`, the balance heuristic
    /// against the walk's own estimate (phase sampling, then [`Self::boundary_nee`]). From
    /// inside, the transmission lobe of a smooth-ish boundary is a few degrees wide, so the walk
    /// alone meets it by chance and a few paths carry most of the light.
    fn aimed_nee(
        &self,
        at: &Scatter,
        k: usize,
        b: BoundaryLobe,
        aims: &[Option<Aim>],
        c: usize,
        rng: &mut Pcg32,
    ) -> f32 {
        let mut sum = 0.0;
        for (light, aim) in self.frame.lights.iter().zip(aims) {
            let u = [rng.f32(), rng.f32()];
            let Some(aim) = aim else { continue };
            let Some((into, p_aim)) =
                dielectric::sample_transmission(aim.n, aim.wl, b.eta, b.roughness, u)
            else {
                continue;
            };
            let w = -into;
            let Some(hit) = self.reference.bvh().closest(at.x, w, 0.0, f32::INFINITY) else {
                continue;
            };
            let sp = self.reference.surface_point(&hit);
            let n = sp.geometric;
            if sp.object as usize != k || w.dot(n) <= 0.0 {
                continue;
            }
            let (wl, e, dist) = shading::incident(light, sp.x);
            let f = dielectric::eval(n, -w, wl, b.eta, b.roughness);
            if f <= 0.0 || e[c] <= 0.0 {
                continue;
            }
            let p_walk = at.walk_pdf(w, sp.x);
            let t = self.transmittance(sp.x, self.skip(), wl, dist, c);
            sum += p_walk * f * n.dot(wl).abs() * e[c] * t / (p_walk + p_aim);
        }
        sum
    }

    /// The fraction of channel `c` that reaches `x + dist dir` from `x` in a straight line
    /// (hits nearer than `t_min` ignored): `exp(-sigma_t l)` for every index-matched medium
    /// crossed, 0 if an opaque surface or a refracting boundary is in the way. A surface crossed
    /// outwards ends a stretch inside its medium, so the start may be inside a medium or outside.
    fn transmittance(&self, x: Vec3, t_min: f32, dir: Vec3, dist: f32, c: usize) -> f32 {
        let bvh = self.reference.bvh();
        let (mut o, mut t_min, mut left, mut t) = (x, t_min, dist - self.skip(), 1.0f32);
        for _ in 0..MAX_CROSSINGS {
            let Some(hit) = bvh.closest(o, dir, t_min, left) else {
                return t;
            };
            let sp = self.reference.surface_point(&hit);
            match &self.surfaces[sp.object as usize] {
                Surface::Opaque { .. } => return 0.0,
                Surface::Translucent(m) => {
                    if let Boundary::Rough { .. } = m.boundary {
                        return 0.0;
                    }
                    if dir.dot(sp.geometric) > 0.0 {
                        t *= (-m.sigma_t[c] * hit.t).exp();
                        if t == 0.0 {
                            return 0.0;
                        }
                    }
                }
            }
            o = sp.x;
            t_min = self.skip();
            left -= hit.t;
        }
        0.0
    }
}

/// Renders the frame: `progress(done, total)` is called with pixel counts as rows finish. The
/// image's metadata records the renderer, spp, seed, seconds and scattering events.
pub fn render(
    frame: &FrameData,
    assets: &Assets,
    opts: &TruthOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(HdrImage, TruthStats), TruthError> {
    let start = Instant::now();
    let truth = Truth::new(frame, assets)?;
    let events = AtomicU64::new(0);
    let mut image = reference::parallel_image(frame.settings.size, progress, &|x, y| {
        let mut count = 0;
        let p = truth.pixel(x, y, opts, &mut count);
        events.fetch_add(count, Ordering::Relaxed);
        p
    });
    let stats = TruthStats {
        seconds: start.elapsed().as_secs_f64(),
        events: events.into_inner(),
    };
    image.metadata = vec![
        ("lucent.renderer".into(), "cpu-truth".into()),
        ("lucent.spp".into(), opts.spp.to_string()),
        ("lucent.seed".into(), opts.seed.to_string()),
        ("lucent.model".into(), "volumetric-path-tracing".into()),
        ("lucent.seconds".into(), format!("{:.3}", stats.seconds)),
        ("lucent.scattering_events".into(), stats.events.to_string()),
    ];
    Ok((image, stats))
}
