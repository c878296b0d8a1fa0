//! One module per `lucent` subcommand.

pub mod bench;
pub mod bssrdf;
pub mod check;
pub mod diff;
pub mod import_env;
pub mod materials;
pub mod play;
pub mod quality;
pub mod reference;
pub mod render;
