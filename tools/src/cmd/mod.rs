//! One module per `lucent` subcommand.

pub mod check;
pub mod materials;
