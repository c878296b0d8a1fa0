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
use lucent_formats::scene::{BssrdfModel, MapDensity, ToneMap};

/// A command that ran to the end but whose verdict is negative: a threshold exceeded
/// (`diff --max-mean`) or problems found in a scene (`check`). The process exits with status 1
/// for it, and 2 for every other error (usage, unreadable or unwritable files), so scripts can
/// tell "different" from "broken".
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Verdict(pub String);

/// The render-settings flags `render` and `play` share, checked as the scene file's own values
/// are; they become the engine's [`lucent_engine::systems::Overrides`], which applies them (and
/// `render`'s own flags) to the scene.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct SettingsArgs {
    /// Image size in pixels, `WIDTHxHEIGHT` (default: the scene's `size`).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// N: BSSRDF samples per radiance-map texel, per light, per frame (default: the scene's).
    #[arg(long, value_parser = parse_samples)]
    pub samples: Option<u32>,
    /// K: radiance-map directions of every translucent object, as a Fibonacci lattice
    /// (default: each object's own directions).
    #[arg(long, value_parser = parse_directions)]
    pub directions: Option<u32>,
    /// W_s: radiance-map size in texels (default: the scene's). Smaller is faster; on a CPU
    /// driver (lavapipe) 128 or 256 keeps the player responsive.
    #[arg(long, value_parser = parse_radiance_size)]
    pub radiance_size: Option<u32>,
    /// The most GPU memory all maps of a frame may take, in MiB (default: the scene's
    /// `map_budget_mib`, 128): the radiance maps are made coarser until they fit.
    #[arg(long, value_parser = parse_map_budget)]
    pub map_budget: Option<u32>,
    /// How radiance-map texels are given out: `screen` (about one screen pixel per texel,
    /// within W_s and the budget) or `uniform` (W_s x W_s per map, the seed's; the budget is
    /// not applied) (default: the scene's `map_density`).
    #[arg(long, value_parser = parse_map_density)]
    pub map_density: Option<MapDensity>,
    /// BSSRDF model: `directional`, `standard` or `tabulated` (default: the scene's `model`).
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
    /// These flags as overrides; the settings no shared flag sets are left to the scene.
    pub fn overrides(&self) -> lucent_engine::systems::Overrides {
        lucent_engine::systems::Overrides {
            size: self.size,
            samples: self.samples,
            directions: self.directions,
            radiance_size: self.radiance_size,
            map_budget_mib: self.map_budget,
            map_density: self.map_density,
            exposure: self.exposure,
            model: self.model,
            tone_map: self.tone_map,
            ..Default::default()
        }
    }
}

/// Parses a BSSRDF model name (case-insensitive) for the `--model` options.
pub fn parse_model(text: &str) -> Result<BssrdfModel, String> {
    match text.to_ascii_lowercase().as_str() {
        "directional" => Ok(BssrdfModel::Directional),
        "standard" => Ok(BssrdfModel::Standard),
        "tabulated" => Ok(BssrdfModel::Tabulated),
        _ => Err(format!(
            "unknown model `{text}` (expected `directional`, `standard` or `tabulated`)"
        )),
    }
}

/// A flag's value checked against the scene format's range for the same setting
/// (`lucent_formats::limits`), so that a flag accepts what a scene file accepts.
fn checked<T>(
    text: &str,
    value: Option<T>,
    check: impl FnOnce(&T) -> Result<(), limits::OutOfRange>,
) -> Result<T, String> {
    let v = value.ok_or_else(|| format!("`{text}` is not a number"))?;
    check(&v).map_err(|e| format!("`{text}`: {e}"))?;
    Ok(v)
}

/// The unsigned integer types of count and size flags, with their largest value.
trait Count: std::str::FromStr {
    const MAX: Self;
}

impl Count for u32 {
    const MAX: u32 = u32::MAX;
}

impl Count for u64 {
    const MAX: u64 = u64::MAX;
}

/// A whole number of a count or size flag; one too large for `T` reads as `T::MAX`, so that
/// the flag's range check names the range instead of calling it no number.
fn whole<T: Count>(text: &str) -> Option<T> {
    let digits = text.strip_prefix('+').unwrap_or(text);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some(digits.parse().unwrap_or(T::MAX))
}

/// Parses N, the samples per texel per light per frame.
fn parse_samples(text: &str) -> Result<u32, String> {
    checked(text, whole(text), |&n| limits::check_samples(n))
}

/// Parses K, the radiance-map directions of every translucent object.
fn parse_directions(text: &str) -> Result<u32, String> {
    checked(text, whole(text), |&k| limits::check_directions(k as usize))
}

/// Parses W_s, the radiance-map size in texels.
fn parse_radiance_size(text: &str) -> Result<u32, String> {
    checked(text, whole(text), |&w| {
        limits::check_map_size(w, limits::MAX_RADIANCE_SIZE)
    })
}

/// Parses the map budget in MiB.
fn parse_map_budget(text: &str) -> Result<u32, String> {
    checked(text, whole(text), |&b| limits::check_map_budget(b))
}

/// Parses a map density name (case-insensitive).
fn parse_map_density(text: &str) -> Result<MapDensity, String> {
    match text.to_ascii_lowercase().as_str() {
        "screen" => Ok(MapDensity::Screen),
        "uniform" => Ok(MapDensity::Uniform),
        _ => Err(format!(
            "unknown map density `{text}` (expected `screen` or `uniform`)"
        )),
    }
}

/// Parses W_l, the light-map size in texels.
pub fn parse_light_size(text: &str) -> Result<u32, String> {
    checked(text, whole(text), |&w| {
        limits::check_map_size(w, limits::MAX_LIGHT_SIZE)
    })
}

/// Parses a linear exposure.
pub fn parse_exposure(text: &str) -> Result<f32, String> {
    checked(text, text.parse().ok(), |&e| limits::check_exposure(e))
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
        ("exp" | "exponential", Some(g)) => {
            checked(g, g.parse().ok(), |&gamma| limits::check_gamma(gamma))
                .map(|gamma| ToneMap::Exponential { gamma })
                .map_err(|e| format!("gamma {e} (for example exp:1.8)"))
        }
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

/// Parses an image size `WIDTHxHEIGHT` (for example `256x256`), in the range of a scene's `size`
/// (`limits::check_size`), for the `--size` options of render, play and reference.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not a size (expected WIDTHxHEIGHT, for example 256x256)");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    limits::check_size((w, h)).map_err(|e| format!("`{text}`: {e}"))?;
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
        assert!(
            parse_tone_map("exp:-1")
                .unwrap_err()
                .contains("0.01 to 100")
        );
        assert!(parse_tone_map("exp:1000").is_err());
        assert!(parse_tone_map("aces").unwrap_err().contains("expected"));
    }

    #[test]
    fn model_and_exposure_flags_reject_nonsense() {
        assert_eq!(parse_model("Standard"), Ok(BssrdfModel::Standard));
        assert!(parse_model("jensen").unwrap_err().contains("expected"));
        assert_eq!(parse_exposure("2.5"), Ok(2.5));
        for bad in ["0", "-1", "inf", "NaN", "x", "1e7"] {
            assert!(parse_exposure(bad).is_err(), "{bad}");
        }
        assert!(parse_exposure("0").unwrap_err().contains("0 < exposure"));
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
        assert!(super::parse_size("0x5").unwrap_err().contains("1 to 16384"));
        assert!(
            super::parse_size("99999x5")
                .unwrap_err()
                .contains("1 to 16384")
        );
    }

    #[test]
    fn setting_flags_take_the_scene_formats_ranges() {
        assert_eq!(parse_samples("4096"), Ok(limits::MAX_SAMPLES));
        assert!(parse_samples("0").is_err() && parse_samples("4097").is_err());
        assert_eq!(parse_directions("64"), Ok(limits::MAX_DIRECTIONS));
        assert!(parse_directions("65").unwrap_err().contains("1 to 64"));
        assert_eq!(parse_radiance_size("8"), Ok(limits::MIN_MAP_SIZE));
        assert!(parse_radiance_size("7").is_err() && parse_radiance_size("8192").is_err());
        assert_eq!(parse_light_size("8192"), Ok(limits::MAX_LIGHT_SIZE));
        assert!(parse_light_size("8193").is_err());
        assert!(parse_samples("many").unwrap_err().contains("not a number"));
        // Beyond u32 is still a number, out of the range.
        for huge in ["4294967296", "99999999999999999999999"] {
            assert!(
                parse_samples(huge).unwrap_err().contains("1 to 4096"),
                "{huge}"
            );
        }
        assert!(parse_samples("-1").unwrap_err().contains("not a number"));
    }
}
