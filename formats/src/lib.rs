//! `lucent-formats`: the files Lucent reads and writes, and nothing about GPUs.
//!
//! - [`animation`]: glTF node animation: keyframe channels, their interpolation, the node
//!   hierarchy posed at a time;
//! - [`scene`]: the RON scene format and its validation, and a glTF or GLB file as a whole
//!   scene (nodes, materials, lights, camera: [`scene::from_gltf`]);
//! - [`material`]: material specifications and the measured presets;
//! - [`look`]: materials by how they look (a colour and a mean free path) as coefficients;
//! - [`envlights`]: the environment importer's light lists and the equirectangular convention;
//! - [`mesh`]: OBJ and glTF loading into one mesh type;
//! - [`image`]: EXR and PNG reading and writing;
//! - [`texture`]: PNG and JPEG textures as linear RGBA, glTF wrap modes, bilinear sampling and
//!   KHR_texture_transform;
//! - [`atomic`]: the output rule every written file follows (never onto an input, the extension
//!   decides the format, only regular files of the same kind replaced, atomic rename);
//! - [`files`]: reading input files (regular files only, the size limit, RON text);
//! - [`limits`]: the documented upper limits of every input value;
//! - [`lowdiscrepancy`]: the radical inverse of the Halton direction lattice.

pub mod animation;
pub mod atomic;
pub mod envlights;
pub mod error;
pub mod files;
mod gltf_extensions;
mod guard;
pub mod image;
pub mod limits;
pub mod look;
pub mod lowdiscrepancy;
pub mod material;
pub mod mesh;
pub mod scene;
pub mod texture;

pub use error::{Error, Result};
