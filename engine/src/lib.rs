//! `lucent-engine`: Lucent's physics and rendering. It knows GPUs, not file syntax (that is
//! `lucent-formats`).
//!
//! - [`world`]: the hecs world a scene file spawns; [`extract`]: plain per-frame data from it;
//! - [`tonemap`]: the one tone curve every image goes through;
//! - [`reference`]: the offline CPU renderer of the models; [`truth`]: the volumetric path
//!   tracer the models are measured against;
//! - [`rng`]: the one implementation of each random generator and low-discrepancy sequence.

pub mod bssrdf;
pub mod envimport;
pub mod extract;
pub mod gpu;
pub mod imagediff;
pub mod reference;
pub mod rng;
pub mod sampling;
pub mod shading;
pub mod systems;
pub mod tonemap;
pub mod truth;
pub mod world;
