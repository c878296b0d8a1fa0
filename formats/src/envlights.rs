//! The environment importer's output: a list of directional lights standing in for an
//! equirectangular environment map, with where they came from and how well they reproduce it.
//!
//! Orientation convention (shared by the importer, the renderer's background and the reference
//! renderer): +y is up; texel column u in [0, 1) runs with azimuth phi = 2 pi u measured from -z
//! towards +x, so the map's left edge (u = 0) looks along -z and its centre (u = 0.5) along +z; row v in
//! [0, 1) runs from the zenith (v = 0, +y) to the nadir (v = 1, -y): theta = pi v.

use crate::error::{Error, Result};
use crate::files;
use crate::limits::{self, show3};
use crate::material::Rgb;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How each light's colour was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// E_j = L(w_j) / (count pdf(w_j)), pdf in solid angle (METHOD.md section 7).
    Importance,
    /// E_j = radiant power of the texels nearer to w_j than to any other light direction.
    Voronoi,
}

/// One directional light of an environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvLight {
    /// Unit direction from the scene towards the light.
    pub direction: [f32; 3],
    /// Irradiance on a surface facing the light (linear RGB).
    pub irradiance: Rgb,
}

/// How closely the lights reproduce the map's irradiance E(n) over the 26 cube normals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrradianceError {
    /// Mean over the normals of |E_lights(n) - E(n)| / E(n) (luminance).
    pub mean_relative: f32,
    /// Largest of those relative errors.
    pub max_relative: f32,
    /// RMS over the normals of (E_lights(n) - E(n)) / mean_n E(n) (luminance).
    pub rms_normalised: f32,
}

/// The importer's output file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentLights {
    /// The map the lights were drawn from, as given to the importer.
    pub source: PathBuf,
    pub method: Method,
    pub seed: u64,
    /// Integral of the map's radiance over the sphere (RGB); the lights' irradiances sum to it.
    pub total: Rgb,
    /// The sum of the lights' irradiances (RGB), for comparison with `total`.
    pub lights_total: Rgb,
    /// Pixels that were NaN or infinite and were read as zero.
    #[serde(default)]
    pub invalid_pixels: u64,
    /// Pixels with a negative channel (ringing): negative values were clamped to zero, then each
    /// channel was scaled back to the map's signed total.
    #[serde(default)]
    pub negative_pixels: u64,
    /// Per channel, the relative energy change that clamping alone would have made.
    #[serde(default)]
    pub negative_energy_change: Rgb,
    pub error: IrradianceError,
    pub lights: Vec<EnvLight>,
}

/// Unit direction for equirectangular coordinates (u, v) in [0, 1]^2.
pub fn uv_to_direction(u: f32, v: f32) -> [f32; 3] {
    let phi = 2.0 * std::f32::consts::PI * u;
    let theta = std::f32::consts::PI * v;
    let s = theta.sin();
    [s * phi.sin(), theta.cos(), -s * phi.cos()]
}

/// Equirectangular coordinates (u in [0, 1), v in [0, 1]) of a unit direction.
pub fn direction_to_uv(d: [f32; 3]) -> (f32, f32) {
    let phi = d[0].atan2(-d[2]);
    let u = (phi / (2.0 * std::f32::consts::PI)).rem_euclid(1.0);
    let v = d[1].clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (u, v)
}

/// Reads and checks an environment light list.
pub fn load(path: &Path) -> Result<EnvironmentLights> {
    parse(&files::read_text(path)?, path)
}

/// Parses and checks light-list text; `path` is only used in error messages.
pub fn parse(text: &str, path: &Path) -> Result<EnvironmentLights> {
    let env: EnvironmentLights = files::from_ron(text, path)?;
    let max = limits::MAX_RADIOMETRIC;
    for (i, l) in env.lights.iter().enumerate() {
        let n = l
            .direction
            .iter()
            .map(|v| f64::from(*v).powi(2))
            .sum::<f64>()
            .sqrt();
        if !n.is_finite() || (n - 1.0).abs() > 1e-3 {
            return Err(Error::invalid(
                path,
                format!(
                    "light {i}: direction {} is not a unit vector",
                    show3(&l.direction)
                ),
            ));
        }
        if !l.irradiance.iter().all(|v| *v >= 0.0 && *v <= max) {
            return Err(Error::invalid(
                path,
                format!(
                    "light {i}: irradiance {} (expected each channel 0 to {max:e})",
                    show3(&l.irradiance)
                ),
            ));
        }
    }
    for (name, v) in [("total", &env.total), ("lights_total", &env.lights_total)] {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(Error::invalid(
                path,
                format!("{name} {} must be finite", show3(v)),
            ));
        }
    }
    if env.lights.is_empty() {
        return Err(Error::invalid(path, "the environment has no lights"));
    }
    if env.lights.len() > limits::MAX_LIGHT_MAPS {
        return Err(Error::invalid(
            path,
            format!(
                "{} lights (at most {}, one light map each)",
                env.lights.len(),
                limits::MAX_LIGHT_MAPS
            ),
        ));
    }
    Ok(env)
}

/// Serialises a light list to RON that [`load`] reads back.
pub fn to_ron(env: &EnvironmentLights) -> String {
    let pretty = ron::ser::PrettyConfig::new().struct_names(true);
    files::ron_options()
        .to_string_pretty(env, pretty)
        .expect("environment lights always serialise")
}

/// Writes a light list atomically.
pub fn save(path: &Path, env: &EnvironmentLights) -> Result<()> {
    crate::atomic::write_bytes(path, crate::atomic::Kind::LightList, to_ron(env).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_direction_round_trip() {
        for &(u, v) in &[(0.1, 0.2), (0.5, 0.5), (0.9, 0.7), (0.26, 0.95)] {
            let d = uv_to_direction(u, v);
            let (u2, v2) = direction_to_uv(d);
            assert!(
                (u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5,
                "{u},{v} -> {u2},{v2}"
            );
        }
        // The top row is the zenith, the map's centre looks along +z.
        assert!((uv_to_direction(0.3, 0.0)[1] - 1.0).abs() < 1e-6);
        let c = uv_to_direction(0.5, 0.5);
        assert!((c[2] - 1.0).abs() < 1e-6, "{c:?}");
    }
}
