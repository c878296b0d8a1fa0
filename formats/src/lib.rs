//! `lucent-formats`: the files Lucent reads and writes, and nothing about GPUs.
//!
//! - [`scene`]: the RON scene format and its validation;
//! - [`material`]: material specifications and the measured presets;
//! - [`envlights`]: the environment importer's light lists and the equirectangular convention;
//! - [`mesh`]: OBJ and glTF loading into one mesh type;
//! - [`image`]: EXR and PNG reading and writing;
//! - [`atomic`]: write-to-temporary-then-rename for every output.

pub mod atomic;
pub mod envlights;
pub mod error;
pub mod image;
pub mod material;
pub mod mesh;
pub mod scene;

pub use error::{Error, Result};
