//! The RON scene format: camera, render settings, objects with meshes and materials, lights.
//!
//! Every struct rejects unknown fields, so a misspelt key is an error that lists the valid ones
//! rather than a silently ignored setting. Paths inside a scene are relative to the scene file.
//! Directions are in scene coordinates (right-handed, +y up by convention).
//!
//! `types` holds the types, `read` turns files into them, `validate` checks every value that
//! reaches a renderer and [`from_gltf`] makes a scene of a glTF or GLB file; this module gathers
//! what they offer, and they never reach back through it.

pub mod from_gltf;
mod read;
mod types;
mod validate;

pub use read::{load, load_posed, parse, to_ron};
pub use types::{
    BssrdfModel, Camera, DEFAULT_FILTER_FRAMES, DEFAULT_HISTORY, DEFAULT_MAP_BUDGET_MIB,
    Directions, Light, MapDensity, Object, Scene, SceneFile, Settings, TextureUse, ToneMap,
    Transform,
};
pub use validate::{validate, validate_in_memory};
