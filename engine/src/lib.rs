//! `lucent-engine`: Lucent's physics and rendering. It knows GPUs, not file syntax (that is
//! `lucent-formats`).
//!
//! - [`builder`]: scenes built in code, checked as scene files are;
//! - [`world`]: the scene the engine renders (from a file, [`world::Scene::load`], or a
//!   [`builder::SceneBuilder`]); [`extract`]: its plain per-frame data; [`systems`]: what
//!   changes it (camera, light switches, radiance-map directions, reload); [`animate`]: a glTF
//!   scene's animations played through object transforms;
//! - [`gpu`]: the real-time renderer; [`tonemap`]: the one tone curve every image goes through;
//!   [`convergence`]: when a progressive render's noise is low enough to stop;
//! - [`bssrdf`]: the models and the photon simulation; [`sampling`]: the disk patterns and the
//!   disk sampler of the accumulation; [`shading`]: the surface terms;
//! - [`rng`]: the one implementation of each random generator and low-discrepancy sequence;
//!   [`parallel`]: the photon simulation's work over the cores;
//! - with the `offline` feature (off by default, so that an application embedding the real-time
//!   renderer compiles none of it, nor rayon and nv-flip): `reference`, the CPU reference
//!   renderer of the models; `truth`, the volumetric path tracer the models are measured
//!   against; `envimport`, the environment-map importer; `imagediff`, the image metrics.
//!
//! # Use as a library
//!
//! A scene built in memory (a tetrahedron of marble under the sun) is validated exactly as a
//! scene file is, and what the renderers will draw can be read back as plain data:
//!
//! ```
//! use lucent_engine::builder::{SceneBuilder, camera, preset};
//! use lucent_formats::scene::{Light, Transform};
//!
//! let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let triangles = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
//! let scene = SceneBuilder::new(10.0, camera([2.0, 2.0, 4.0], [0.3, 0.3, 0.3], 40.0))
//!     .object_from_slices("gem", &positions, &triangles, preset("marble"), Transform::default())
//!     .light(Light::Directional {
//!         direction: [0.3, 1.0, 0.5],
//!         color: [1.0; 3],
//!         irradiance: 2.0,
//!         enabled: true,
//!     })
//!     .build()?;
//! let frame = lucent_engine::extract::extract(&scene);
//! assert_eq!(frame.objects[0].name, "gem");
//! assert_eq!(frame.lights.len(), 1);
//! # Ok::<(), lucent_formats::Error>(())
//! ```
//!
//! Rendering it needs a GPU (or Mesa's lavapipe): the renderer accumulates the scene's
//! `settings.frames` frames into linear HDR, which is tone mapped for a PNG
//! (`engine/examples/headless.rs` is the whole program). A host with its own wgpu frame has
//! [`gpu::renderer::Renderer::encode`] record the passes into its command encoder and draw
//! into its colour and depth targets (`engine/examples/embed_winit.rs`: a winit window, the
//! host's own geometry and tone map pass; the crate's README).
//!
//! ```no_run
//! # fn scene() -> lucent_engine::world::Scene { unimplemented!() }
//! use lucent_engine::gpu::{context::GpuContext, render_headless};
//!
//! let scene = scene();
//! let ctx = GpuContext::new_headless()?;
//! let hdr = render_headless(&ctx, &scene, scene.settings.frames, &mut |_| {})?;
//! let s = &scene.settings;
//! let png = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
//! lucent_formats::image::write_png("out.png".as_ref(), &png)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod animate;
pub mod bssrdf;
pub mod builder;
pub mod convergence;
pub mod extract;
pub mod gpu;
pub mod parallel;
pub mod rng;
pub mod sampling;
pub mod shading;
pub mod systems;
pub mod tonemap;
pub mod world;

#[cfg(feature = "offline")]
pub mod envimport;
#[cfg(feature = "offline")]
pub mod imagediff;
#[cfg(feature = "offline")]
pub mod reference;
#[cfg(feature = "offline")]
pub mod truth;

/// The examples of the crate's README (its guide as a library), compiled and run as doc tests so
/// that the page stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct LibraryPage;
