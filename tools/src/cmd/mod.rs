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
pub mod truth;

/// The render-settings flags `render` and `play` share, checked as the scene file's own values
/// are; they become the engine's [`lucent_engine::systems::Overrides`].
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct SettingsArgs {
    /// Image size in pixels, `WIDTHxHEIGHT` (default: the scene's `size`).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// N: BSSRDF samples per radiance-map texel, per light, per frame (default: the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub samples: Option<u32>,
    /// K: radiance-map directions of every translucent object, as a Fibonacci lattice
    /// (default: each object's own directions).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub directions: Option<u32>,
    /// W_s: radiance-map size in texels (default: the scene's). Smaller is faster; on a CPU
    /// driver (lavapipe) 128 or 256 keeps the player responsive.
    #[arg(long, value_parser = clap::value_parser!(u32).range(8..=4096))]
    pub radiance_size: Option<u32>,
}

impl SettingsArgs {
    pub fn overrides(&self) -> lucent_engine::systems::Overrides {
        lucent_engine::systems::Overrides {
            size: self.size,
            samples: self.samples,
            directions: self.directions,
            radiance_size: self.radiance_size,
            ..Default::default()
        }
    }
}

/// Parses an image size `WIDTHxHEIGHT` (for example `256x256`), 1 to 16384 pixels each, for the
/// `--size` options of render, play and reference.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not a size (expected WIDTHxHEIGHT, for example 256x256)");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("size {w}x{h} must be between 1x1 and 16384x16384"));
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    #[test]
    fn sizes_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!(super::parse_size("640x480"), Ok((640, 480)));
        assert_eq!(super::parse_size("16X9"), Ok((16, 9)));
        assert!(
            super::parse_size("640")
                .unwrap_err()
                .contains("WIDTHxHEIGHT")
        );
        assert!(super::parse_size("0x5").unwrap_err().contains("between"));
        assert!(
            super::parse_size("99999x5")
                .unwrap_err()
                .contains("between")
        );
    }
}
