//! `lucent-formats`: the files Lucent reads and writes, and nothing about GPUs.
//!
//! - [`scene`]: the RON scene format and its validation;
//! - [`material`]: material specifications and the measured presets;
//! - [`envlights`]: the environment importer's light lists and the equirectangular convention;
//! - [`mesh`]: OBJ and glTF loading into one mesh type;
//! - [`gltf_scene`]: a glTF or GLB file as a whole scene (nodes, materials, lights, camera);
//! - [`image`]: EXR and PNG reading and writing;
//! - [`atomic`]: the output rule every written file follows (never onto an input, the extension
//!   decides the format, only regular files of the same kind replaced, atomic rename);
//! - [`files`]: reading input files (regular files only, the size limit, RON text);
//! - [`limits`]: the documented upper limits of every input value;
//! - [`lowdiscrepancy`]: the radical inverse of the Halton direction lattice.

pub mod atomic;
pub mod envlights;
pub mod error;
pub mod files;
mod gltf_extensions;
pub mod gltf_scene;
mod guard;
pub mod image;
pub mod limits;
pub mod lowdiscrepancy;
pub mod material;
pub mod mesh;
pub mod scene;

pub use error::{Error, Result};
