//! Materials as scene files write them, the measured presets of `docs/MATERIALS.md`, and their
//! resolution into plain optical coefficients.
//!
//! Presets come from Jensen et al. 2001, Fig. 5(b) (reduced scattering and absorption, g = 0) and
//! Narasimhan et al. 2006 as used in the seed thesis (scattering, absorption and asymmetry).
//! All coefficients are per millimetre; a scene's `unit_mm` converts them to scene units later.

use crate::limits::show;
use serde::{Deserialize, Serialize};

/// An RGB triple (linear colour or per-channel coefficient).
pub type Rgb = [f32; 3];

/// A material as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Material {
    /// A measured preset by name (see `lucent materials`), e.g. `Preset(name: "potato")`.
    Preset {
        name: String,
        /// Multiplies sigma_a and sigma_s: a denser (or thinner) version of the same medium.
        #[serde(default = "one")]
        density: f32,
        /// Surface roughness of the specular reflection (GGX with alpha = roughness^2), 0 = mirror.
        #[serde(default = "default_roughness")]
        roughness: f32,
    },
    /// Explicit coefficients in mm^-1: absorption, scattering, Henyey-Greenstein g, relative index.
    Coefficients {
        sigma_a: Rgb,
        sigma_s: Rgb,
        #[serde(default)]
        g: Rgb,
        eta: f32,
        #[serde(default = "one")]
        density: f32,
        #[serde(default = "default_roughness")]
        roughness: f32,
    },
    /// Reduced scattering and absorption in mm^-1 (g = 0), as in Jensen et al. 2001.
    Reduced {
        sigma_s_prime: Rgb,
        sigma_a: Rgb,
        eta: f32,
        #[serde(default = "one")]
        density: f32,
        #[serde(default = "default_roughness")]
        roughness: f32,
    },
    /// A medium by how it looks ([`crate::look`]): the colour it shows (its diffuse albedo,
    /// linear RGB) and the mean free path `1 / sigma_t` in mm per channel; the coefficients
    /// follow, so that the colour set is the colour rendered. With a `texture` (a PNG or JPEG
    /// image, sRGB-encoded, relative to the scene file) the colour at a point is `colour` times
    /// the texture's colour there: the coefficients are those of `colour` times the texture's
    /// mean colour, and the light entering at a point is scaled by the texture's colour there
    /// over that mean.
    Look {
        colour: Rgb,
        distance: Rgb,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        texture: Option<String>,
        /// Henyey-Greenstein asymmetry of every channel, in (-1, 1).
        #[serde(default)]
        g: f32,
        /// Relative index of refraction, 1 to 1.6 (the range the look is tabulated over).
        #[serde(default = "default_look_eta")]
        eta: f32,
        #[serde(default = "default_roughness")]
        roughness: f32,
    },
    /// An opaque Lambertian surface (floors, occluders): `albedo` times the colour of
    /// `texture` (a PNG or JPEG image, sRGB-encoded, relative to the scene file) at the mesh's
    /// texture coordinates, where it has one.
    Opaque {
        albedo: Rgb,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        texture: Option<String>,
    },
}

fn one() -> f32 {
    1.0
}

/// The relative index of a look that does not give one: between water's 1.33 and glass's 1.5,
/// as skin, wax and milk are.
pub const DEFAULT_LOOK_ETA: f32 = 1.4;

fn default_look_eta() -> f32 {
    DEFAULT_LOOK_ETA
}

fn default_roughness() -> f32 {
    0.3
}

/// Optical coefficients of a homogeneous scattering medium, per millimetre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Medium {
    pub sigma_a: Rgb,
    pub sigma_s: Rgb,
    pub g: Rgb,
    /// Relative index of refraction n_inside / n_outside.
    pub eta: f32,
}

impl Medium {
    /// Reduced scattering coefficient sigma_s' = sigma_s (1 - g) per channel.
    pub fn sigma_s_prime(&self) -> Rgb {
        std::array::from_fn(|c| self.sigma_s[c] * (1.0 - self.g[c]))
    }

    /// Effective transport coefficient sigma_tr = sqrt(3 sigma_a sigma_t') per channel (mm^-1).
    pub fn sigma_tr(&self) -> Rgb {
        let sp = self.sigma_s_prime();
        std::array::from_fn(|c| (3.0 * self.sigma_a[c] * (self.sigma_a[c] + sp[c])).sqrt())
    }

    /// The same medium with every coefficient multiplied by `factor` (density or unit change).
    pub fn scaled(&self, factor: f32) -> Medium {
        Medium {
            sigma_a: self.sigma_a.map(|v| v * factor),
            sigma_s: self.sigma_s.map(|v| v * factor),
            ..*self
        }
    }
}

/// A material after presets are looked up and values checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resolved {
    Translucent { medium: Medium, roughness: f32 },
    Opaque { albedo: Rgb },
}

/// A named measured material.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    pub name: &'static str,
    pub source: &'static str,
    pub medium: Medium,
}

const JENSEN: &str = "Jensen et al. 2001";
const NARASIMHAN: &str = "Narasimhan et al. 2006";

const fn reduced(name: &'static str, sp: Rgb, sa: Rgb, eta: f32) -> Preset {
    Preset {
        name,
        source: JENSEN,
        medium: Medium {
            sigma_a: sa,
            sigma_s: sp,
            g: [0.0; 3],
            eta,
        },
    }
}

const fn full(name: &'static str, sa: Rgb, ss: Rgb, g: Rgb) -> Preset {
    Preset {
        name,
        source: NARASIMHAN,
        medium: Medium {
            sigma_a: sa,
            sigma_s: ss,
            g,
            eta: 1.3,
        },
    }
}

/// Every preset of `docs/MATERIALS.md`, in its order.
pub const PRESETS: &[Preset] = &[
    reduced("apple", [2.29, 2.39, 1.97], [0.0030, 0.0034, 0.046], 1.3),
    reduced("chicken1", [0.15, 0.21, 0.38], [0.015, 0.077, 0.19], 1.3),
    reduced("chicken2", [0.19, 0.25, 0.32], [0.018, 0.088, 0.20], 1.3),
    reduced("cream", [7.38, 5.47, 3.15], [0.0002, 0.0028, 0.0163], 1.3),
    reduced("ketchup", [0.18, 0.07, 0.03], [0.061, 0.97, 1.45], 1.3),
    reduced("marble", [2.19, 2.62, 3.00], [0.0021, 0.0041, 0.0071], 1.5),
    reduced("potato", [0.68, 0.70, 0.55], [0.0024, 0.0090, 0.12], 1.3),
    reduced(
        "skimmilk",
        [0.70, 1.22, 1.90],
        [0.0014, 0.0025, 0.0142],
        1.3,
    ),
    reduced("skin1", [0.74, 0.88, 1.01], [0.032, 0.17, 0.48], 1.3),
    reduced("skin2", [1.09, 1.59, 1.79], [0.013, 0.070, 0.145], 1.3),
    reduced(
        "wholemilk",
        [2.55, 3.21, 3.77],
        [0.0011, 0.0024, 0.014],
        1.3,
    ),
    reduced("spectralon", [11.6, 20.4, 14.9], [0.0, 0.0, 0.0], 1.3),
    full(
        "coffee",
        [0.1669, 0.2287, 0.3078],
        [0.2707, 0.2828, 0.297],
        [0.907, 0.896, 0.88],
    ),
    full(
        "soymilk",
        [0.0001, 0.0005, 0.0034],
        [0.2433, 0.2714, 0.4563],
        [0.873, 0.858, 0.832],
    ),
    full(
        "merlot",
        [0.7586, 1.6429, 1.9196],
        [0.0053, 0.0, 0.0],
        [0.974, 0.0, 0.0],
    ),
    full(
        "beer",
        [0.1449, 0.3141, 0.7286],
        [0.0037, 0.0069, 0.0074],
        [0.917, 0.956, 0.982],
    ),
    full(
        "grapefruit",
        [0.0096, 0.0131, 0.0395],
        [0.3513, 0.3669, 0.5237],
        [0.548, 0.545, 0.565],
    ),
];

/// Looks a preset up by name (case-insensitive; `white_grapefruit` and `budweiser` are accepted
/// aliases of `grapefruit` and `beer`).
pub fn preset(name: &str) -> Option<&'static Preset> {
    let lower = name.to_ascii_lowercase();
    let canonical = match lower.as_str() {
        "white_grapefruit" | "whitegrapefruit" | "grapefruit_white" => "grapefruit",
        "budweiser" => "beer",
        other => other,
    };
    PRESETS.iter().find(|p| p.name == canonical)
}

/// The preset names, comma separated, for error messages.
pub fn preset_names() -> String {
    PRESETS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// What is wrong with a material: each names the material's owner (for example
/// `object "bunny" material`), the field and its value, and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error(
        "{owner}: unknown preset \"{name}\"; known presets: {}",
        preset_names()
    )]
    UnknownPreset { owner: String, name: String },
    #[error(
        "{owner}: {field}[{channel}] = {} is not a coefficient (expected a finite value >= 0, in mm^-1)",
        show(*.value)
    )]
    Coefficient {
        owner: String,
        field: &'static str,
        channel: usize,
        value: f32,
    },
    #[error(
        "{owner}: g[{channel}] = {} is not a Henyey-Greenstein asymmetry (expected -1 < g < 1)",
        show(*.value)
    )]
    Asymmetry {
        owner: String,
        channel: usize,
        value: f32,
    },
    #[error(
        "{owner}: eta = {} is not a relative index of refraction (expected 0.1 to 10, e.g. 1.3)",
        show(*.value)
    )]
    Eta { owner: String, value: f32 },
    #[error("{owner}: density = {} is invalid (expected a finite value > 0)", show(*.value))]
    Density { owner: String, value: f32 },
    #[error("{owner}: roughness = {} is out of range (expected 0 to 1)", show(*.value))]
    Roughness { owner: String, value: f32 },
    #[error("{owner}: albedo[{channel}] = {} is out of range (expected 0 to 1)", show(*.value))]
    Albedo {
        owner: String,
        channel: usize,
        value: f32,
    },
    #[error(
        "{owner}: channel {channel} has sigma_a + sigma_s' = 0: light would never interact (expected a positive extinction)"
    )]
    NoExtinction { owner: String, channel: usize },
    #[error(
        "{owner}: colour[{channel}] = {} is out of range (expected above 0 and at most {max:.3}, the brightest a medium of eta {eta} shows)",
        show(*.value)
    )]
    LookColour {
        owner: String,
        channel: usize,
        value: f32,
        max: f32,
        eta: f32,
    },
    #[error(
        "{owner}: distance[{channel}] = {} is not a mean free path (expected a finite length above 0, in mm)",
        show(*.value)
    )]
    LookDistance {
        owner: String,
        channel: usize,
        value: f32,
    },
    #[error(
        "{owner}: eta = {} is outside the look form's range (expected 1 to 1.6; give coefficients for other indices)",
        show(*.value)
    )]
    LookEta { owner: String, value: f32 },
    #[error("{owner}: g = {} is out of range (expected more than -1 and less than 1)", show(*.value))]
    LookAsymmetry { owner: String, value: f32 },
}

impl Material {
    /// Looks up presets and checks every value; `what` names the material's owner in errors
    /// (for example `object "bunny" material`). `texture_mean` is the mean colour of the
    /// material's texture, where it has one: a `Look` resolves for its colour times it.
    pub fn resolve(
        &self,
        what: &str,
        texture_mean: Option<Rgb>,
    ) -> Result<Resolved, MaterialError> {
        match self {
            Material::Preset {
                name,
                density,
                roughness,
            } => {
                let p = preset(name).ok_or_else(|| MaterialError::UnknownPreset {
                    owner: what.to_string(),
                    name: name.clone(),
                })?;
                check_density(what, *density)?;
                check_roughness(what, *roughness)?;
                Ok(Resolved::Translucent {
                    medium: p.medium.scaled(*density),
                    roughness: *roughness,
                })
            }
            Material::Coefficients {
                sigma_a,
                sigma_s,
                g,
                eta,
                density,
                roughness,
            } => {
                check_rgb(what, "sigma_a", sigma_a)?;
                check_rgb(what, "sigma_s", sigma_s)?;
                for (c, v) in g.iter().enumerate() {
                    if !v.is_finite() || *v <= -1.0 || *v >= 1.0 {
                        return Err(MaterialError::Asymmetry {
                            owner: what.to_string(),
                            channel: c,
                            value: *v,
                        });
                    }
                }
                check_eta(what, *eta)?;
                check_density(what, *density)?;
                check_roughness(what, *roughness)?;
                let medium = Medium {
                    sigma_a: *sigma_a,
                    sigma_s: *sigma_s,
                    g: *g,
                    eta: *eta,
                };
                check_extinction(what, &medium)?;
                Ok(Resolved::Translucent {
                    medium: medium.scaled(*density),
                    roughness: *roughness,
                })
            }
            Material::Reduced {
                sigma_s_prime,
                sigma_a,
                eta,
                density,
                roughness,
            } => {
                check_rgb(what, "sigma_s_prime", sigma_s_prime)?;
                check_rgb(what, "sigma_a", sigma_a)?;
                check_eta(what, *eta)?;
                check_density(what, *density)?;
                check_roughness(what, *roughness)?;
                let medium = Medium {
                    sigma_a: *sigma_a,
                    sigma_s: *sigma_s_prime,
                    g: [0.0; 3],
                    eta: *eta,
                };
                check_extinction(what, &medium)?;
                Ok(Resolved::Translucent {
                    medium: medium.scaled(*density),
                    roughness: *roughness,
                })
            }
            Material::Look {
                colour,
                distance,
                g,
                eta,
                roughness,
                ..
            } => {
                let mean = texture_mean.unwrap_or([1.0; 3]);
                let colour = &std::array::from_fn(|c| colour[c] * mean[c]);
                let owner = || what.to_string();
                if !(1.0..=1.6).contains(eta) {
                    return Err(MaterialError::LookEta {
                        owner: owner(),
                        value: *eta,
                    });
                }
                if !(g.is_finite() && g.abs() < 1.0) {
                    return Err(MaterialError::LookAsymmetry {
                        owner: owner(),
                        value: *g,
                    });
                }
                check_roughness(what, *roughness)?;
                let medium = crate::look::look_medium(*colour, *distance, *g, *eta).map_err(
                    |e| match e {
                        crate::look::LookError::Colour {
                            channel,
                            value,
                            max,
                        } => MaterialError::LookColour {
                            owner: match texture_mean {
                                Some(_) => format!("{what} (its colour times its texture's mean)"),
                                None => owner(),
                            },
                            channel,
                            value,
                            max,
                            eta: *eta,
                        },
                        crate::look::LookError::Distance { channel, value } => {
                            MaterialError::LookDistance {
                                owner: owner(),
                                channel,
                                value,
                            }
                        }
                    },
                )?;
                Ok(Resolved::Translucent {
                    medium,
                    roughness: *roughness,
                })
            }
            Material::Opaque { albedo, .. } => {
                for (c, v) in albedo.iter().enumerate() {
                    if !v.is_finite() || *v < 0.0 || *v > 1.0 {
                        return Err(MaterialError::Albedo {
                            owner: what.to_string(),
                            channel: c,
                            value: *v,
                        });
                    }
                }
                Ok(Resolved::Opaque { albedo: *albedo })
            }
        }
    }
}

fn check_rgb(what: &str, field: &'static str, v: &Rgb) -> Result<(), MaterialError> {
    for (c, x) in v.iter().enumerate() {
        if !x.is_finite() || *x < 0.0 {
            return Err(MaterialError::Coefficient {
                owner: what.to_string(),
                field,
                channel: c,
                value: *x,
            });
        }
    }
    Ok(())
}

fn check_density(what: &str, v: f32) -> Result<(), MaterialError> {
    if !v.is_finite() || v <= 0.0 {
        return Err(MaterialError::Density {
            owner: what.to_string(),
            value: v,
        });
    }
    Ok(())
}

fn check_eta(what: &str, eta: f32) -> Result<(), MaterialError> {
    if !(0.1..=10.0).contains(&eta) {
        return Err(MaterialError::Eta {
            owner: what.to_string(),
            value: eta,
        });
    }
    Ok(())
}

fn check_roughness(what: &str, r: f32) -> Result<(), MaterialError> {
    if !r.is_finite() || !(0.0..=1.0).contains(&r) {
        return Err(MaterialError::Roughness {
            owner: what.to_string(),
            value: r,
        });
    }
    Ok(())
}

fn check_extinction(what: &str, m: &Medium) -> Result<(), MaterialError> {
    let sp = m.sigma_s_prime();
    for (c, (a, s)) in m.sigma_a.iter().zip(sp).enumerate() {
        if a + s <= 0.0 {
            return Err(MaterialError::NoExtinction {
                owner: what.to_string(),
                channel: c,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_documented_preset_resolves() {
        assert_eq!(PRESETS.len(), 17);
        for p in PRESETS {
            let m = Material::Preset {
                name: p.name.to_uppercase(),
                density: 1.0,
                roughness: 0.3,
            };
            assert!(
                matches!(m.resolve("t", None), Ok(Resolved::Translucent { .. })),
                "{}",
                p.name
            );
        }
        assert_eq!(preset("white_grapefruit").unwrap().name, "grapefruit");
    }

    #[test]
    fn potato_sigma_tr_matches_hand_computation() {
        let m = preset("potato").unwrap().medium;
        let expected = (3.0f32 * 0.0024 * (0.0024 + 0.68)).sqrt();
        assert!((m.sigma_tr()[0] - expected).abs() < 1e-7);
    }

    #[test]
    fn unknown_preset_lists_known_ones() {
        let m = Material::Preset {
            name: "potatoe".into(),
            density: 1.0,
            roughness: 0.3,
        };
        let err = m
            .resolve("object \"bunny\" material", None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("object \"bunny\""), "{err}");
        assert!(err.contains("potato, skimmilk"), "{err}");
    }

    #[test]
    fn non_physical_values_name_the_field() {
        let bad = Material::Reduced {
            sigma_s_prime: [1.0, 1.0, 1.0],
            sigma_a: [0.1, -0.1, 0.1],
            eta: 1.3,
            density: 1.0,
            roughness: 0.3,
        };
        assert_eq!(
            bad.resolve("m", None),
            Err(MaterialError::Coefficient {
                owner: "m".into(),
                field: "sigma_a",
                channel: 1,
                value: -0.1
            })
        );
        let bad = Material::Coefficients {
            sigma_a: [0.1; 3],
            sigma_s: [1.0, f32::NAN, 1.0],
            g: [0.0; 3],
            eta: 1.3,
            density: 1.0,
            roughness: 0.3,
        };
        let e = bad.resolve("m", None).unwrap_err().to_string();
        assert!(e.contains("sigma_s[1] = NaN"), "{e}");
        let bad = Material::Reduced {
            sigma_s_prime: [1.0; 3],
            sigma_a: [0.1; 3],
            eta: 0.0,
            density: 1.0,
            roughness: 0.3,
        };
        let e = bad.resolve("m", None).unwrap_err().to_string();
        assert!(
            e.starts_with("m: eta = 0 ") && e.contains("0.1 to 10"),
            "{e}"
        );
    }
}
