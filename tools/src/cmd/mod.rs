//! One module per `lucent` subcommand.

pub mod bench;
pub mod bssrdf;
pub mod check;
pub mod diff;
pub mod import_env;
pub mod import_gltf;
pub mod materials;
pub mod play;
pub mod quality;
pub mod reference;
pub mod render;
pub mod truth;

use lucent_formats::limits;
use lucent_formats::scene::{BssrdfModel, ToneMap};

/// A command that ran to the end but whose verdict is negative: a threshold exceeded
/// (`diff --max-mean`) or problems found in a scene (`check`). The process exits with status 1
/// for it, and 2 for every other error (usage, unreadable or unwritable files), so scripts can
/// tell "different" from "broken".
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Verdict(pub String);

/// The render-settings flags `render` and `play` share, checked as the scene file's own values
/// are; they become the engine's [`lucent_engine::systems::Overrides`].
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct SettingsArgs {
    /// Image size in pixels, `WIDTHxHEIGHT` (default: the scene's `size`).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// N: BSSRDF samples per radiance-map texel, per light, per frame (default: the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(limits::MAX_SAMPLES)))]
    pub samples: Option<u32>,
    /// K: radiance-map directions of every translucent object, as a Fibonacci lattice
    /// (default: each object's own directions).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(limits::MAX_DIRECTIONS)))]
    pub directions: Option<u32>,
    /// W_s: radiance-map size in texels (default: the scene's). Smaller is faster; on a CPU
    /// driver (lavapipe) 128 or 256 keeps the player responsive.
    #[arg(long, value_parser = clap::value_parser!(u32).range(
        i64::from(limits::MIN_MAP_SIZE)..=i64::from(limits::MAX_RADIANCE_SIZE)
    ))]
    pub radiance_size: Option<u32>,
    /// BSSRDF model: `directional` or `standard` (default: the scene's `model`).
    #[arg(long, value_parser = parse_model)]
    pub model: Option<BssrdfModel>,
    /// Linear exposure applied before the tone curve, > 0 (default: the scene's `exposure`).
    #[arg(long, value_parser = parse_exposure)]
    pub exposure: Option<f32>,
    /// Tone curve of PNG output and the window: `exp:GAMMA` (1 - exp(-x), then display gamma)
    /// or `srgb` (clamp, sRGB encoding) (default: the scene's `tone_map`).
    #[arg(long, value_parser = parse_tone_map)]
    pub tone_map: Option<ToneMap>,
}

impl SettingsArgs {
    pub fn overrides(&self) -> lucent_engine::systems::Overrides {
        lucent_engine::systems::Overrides {
            size: self.size,
            samples: self.samples,
            directions: self.directions,
            radiance_size: self.radiance_size,
            exposure: self.exposure,
            model: self.model,
            tone_map: self.tone_map,
        }
    }
}

/// Parses a BSSRDF model name (case-insensitive) for the `--model` options.
pub fn parse_model(text: &str) -> Result<BssrdfModel, String> {
    match text.to_ascii_lowercase().as_str() {
        "directional" => Ok(BssrdfModel::Directional),
        "standard" => Ok(BssrdfModel::Standard),
        _ => Err(format!(
            "unknown model `{text}` (expected `directional` or `standard`)"
        )),
    }
}

/// Parses a linear exposure: a finite number > 0.
pub fn parse_exposure(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(e) if e.is_finite() && e > 0.0 => Ok(e),
        _ => Err(format!("exposure `{text}` must be a number > 0")),
    }
}

/// Parses `exp`, `exp:GAMMA` or `srgb` (case-insensitive) into a [`ToneMap`].
pub fn parse_tone_map(text: &str) -> Result<ToneMap, String> {
    let lower = text.to_ascii_lowercase();
    let (kind, arg) = match lower.split_once(':') {
        Some((k, a)) => (k, Some(a)),
        None => (lower.as_str(), None),
    };
    match (kind, arg) {
        ("srgb", None) => Ok(ToneMap::Srgb),
        ("exp" | "exponential", None) => Ok(ToneMap::default()),
        ("exp" | "exponential", Some(g)) => match g.parse::<f32>() {
            Ok(gamma) if gamma.is_finite() && gamma > 0.0 => Ok(ToneMap::Exponential { gamma }),
            _ => Err(format!(
                "gamma `{g}` must be a number > 0 (for example exp:1.8)"
            )),
        },
        _ => Err(format!(
            "unknown tone map `{text}` (expected `exp:GAMMA`, for example exp:1.8, or `srgb`)"
        )),
    }
}

/// The `--tone-map` spelling of a tone curve, for messages.
pub fn tone_map_name(t: ToneMap) -> String {
    match t {
        ToneMap::Exponential { gamma } => format!("exp:{gamma}"),
        ToneMap::Srgb => "srgb".into(),
    }
}

/// A progress bar for `len` steps drawn on stderr, hidden under `--quiet`.
pub fn progress_bar(len: u64) -> indicatif::ProgressBar {
    if crate::quiet() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(len)
    }
}

/// Parses an image size `WIDTHxHEIGHT` (for example `256x256`), 1 to `MAX_IMAGE_SIDE` pixels each, for the
/// `--size` options of render, play and reference.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not a size (expected WIDTHxHEIGHT, for example 256x256)");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    let max = limits::MAX_IMAGE_SIDE as u32;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("size {w}x{h} must be between 1x1 and {max}x{max}"));
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_map_flag_parses_both_curves_and_rejects_nonsense() {
        assert_eq!(parse_tone_map("srgb"), Ok(ToneMap::Srgb));
        assert_eq!(
            parse_tone_map("EXP:2.2"),
            Ok(ToneMap::Exponential { gamma: 2.2 })
        );
        assert_eq!(parse_tone_map("exp"), Ok(ToneMap::default()));
        assert!(parse_tone_map("exp:-1").unwrap_err().contains("> 0"));
        assert!(parse_tone_map("aces").unwrap_err().contains("expected"));
    }

    #[test]
    fn model_and_exposure_flags_reject_nonsense() {
        assert_eq!(parse_model("Standard"), Ok(BssrdfModel::Standard));
        assert!(parse_model("jensen").unwrap_err().contains("expected"));
        assert_eq!(parse_exposure("2.5"), Ok(2.5));
        for bad in ["0", "-1", "inf", "NaN", "x"] {
            assert!(parse_exposure(bad).is_err(), "{bad}");
        }
    }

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
