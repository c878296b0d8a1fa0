//! glTF materials as Lucent materials: KHR_materials_volume (absorption), KHR_materials_ior,
//! KHR_materials_transmission and KHR_materials_diffuse_transmission make a material
//! translucent, `extras.lucent` adds a preset or scattering coefficients (docs/SCENE.md,
//! section 11); everything else is opaque with the base colour as albedo. Beside the material,
//! the volume (KHR_materials_volume and KHR_materials_volume_scatter, read by `volume`) is
//! returned as the file gives it; the material takes at most its absorption, and every other
//! field the file sets is listed as ignored.

use super::volume::{VolumeScatter, read_volume};
use super::warnings::{Warnings, lucent_extras, number_field, rgb_field};
use crate::gltf_extensions::KNOWN_MATERIAL_EXTENSIONS;
use crate::limits::show3;
use crate::look;
use crate::material::{Material, Rgb};
use crate::texture::UvTransform;
use serde::Deserialize;
use serde_json::Value;

/// Scattering coefficient (mm^-1, every channel) of a translucent glTF material without
/// `extras.lucent` (glTF has no scattering coefficient).
pub const DEFAULT_SIGMA_S: f32 = 1.0;

/// `extras.lucent` of a material.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialExtras {
    /// A measured preset (`lucent materials`).
    preset: Option<String>,
    /// Scattering coefficient, mm^-1: one number or three.
    sigma_s: Option<Channels>,
    /// Henyey-Greenstein asymmetry: one number or three.
    g: Option<Channels>,
    /// Multiplies sigma_a and sigma_s.
    density: Option<f32>,
}

/// One value for every channel, or one per channel.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
enum Channels {
    One(f32),
    Three([f32; 3]),
}

impl Channels {
    fn rgb(self) -> Rgb {
        match self {
            Channels::One(v) => [v; 3],
            Channels::Three(v) => v,
        }
    }
}

/// A glTF material as Lucent reads it: the material, its volume where it has
/// KHR_materials_volume or KHR_materials_volume_scatter, and the texture its colour comes from:
/// an opaque material's base colour is multiplied by it, a translucent one's multi-scatter
/// colour is it (`multiscatterColorTexture`).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Converted {
    pub material: Material,
    pub volume: Option<VolumeScatter>,
    pub texture: Option<MaterialTexture>,
}

/// A texture of a material (`baseColorTexture`, `multiscatterColorTexture`): the index of the
/// file's texture and the transform of its texture coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct MaterialTexture {
    pub texture: usize,
    pub transform: UvTransform,
}

/// The material of a primitive (`None`: the glTF default material, opaque white).
/// `multiscatter` is its `multiscatterColorTexture` ([`multiscatter_texture`]) with the mean
/// colour of the decoded image: a translucent material's coefficients are resolved for that
/// mean, and the texture scales the light entering at each point by its colour over the mean.
pub(super) fn convert_material(
    json: &Value,
    index: Option<usize>,
    unit_mm: f32,
    warnings: &mut Warnings,
    multiscatter: Option<(MaterialTexture, Rgb)>,
) -> std::result::Result<Converted, String> {
    let plain = |material: Material, volume: Option<VolumeScatter>| Converted {
        material,
        volume,
        texture: None,
    };
    let Some(index) = index else {
        return Ok(plain(
            Material::Opaque {
                albedo: [1.0; 3],
                texture: None,
            },
            None,
        ));
    };
    let m = &json["materials"][index];
    if !m.is_object() {
        return Err(format!("material {index} does not exist"));
    }
    let what = match m.get("name").and_then(Value::as_str) {
        Some(n) => format!("material {index} \"{n}\""),
        None => format!("material {index}"),
    };
    let err = |e: String| format!("{what}: {e}");
    warnings.unknown_keys(
        m,
        &what,
        &["name", "pbrMetallicRoughness", "extensions", "extras"],
    );
    let pbr = &m["pbrMetallicRoughness"];
    warnings.unknown_keys(
        pbr,
        &format!("{what}: pbrMetallicRoughness"),
        &[
            "baseColorFactor",
            "baseColorTexture",
            "roughnessFactor",
            "metallicFactor",
            "extras",
        ],
    );
    let base = match pbr.get("baseColorFactor") {
        None => [1.0; 4],
        Some(v) => serde_json::from_value::<[f32; 4]>(v.clone())
            .map_err(|e| err(format!("baseColorFactor {v}: {e} (expected 4 numbers)")))?,
    };
    let roughness = number_field(pbr, "roughnessFactor", 1.0).map_err(err)?;
    let metallic = number_field(pbr, "metallicFactor", 1.0).map_err(err)?;
    if metallic != 0.0 {
        warnings.push(format!(
            "{what}: metallicFactor {metallic} ignored (Lucent's surfaces are dielectric)"
        ));
    }
    if base[3] != 1.0 {
        warnings.push(format!("{what}: base colour alpha {} ignored", base[3]));
    }
    let ext = &m["extensions"];
    if let Some(map) = ext.as_object() {
        for key in map.keys() {
            if !KNOWN_MATERIAL_EXTENSIONS.contains(&key.as_str()) {
                warnings.push(format!("{what}: extension {key} ignored"));
            }
        }
    }
    let volume = &ext["KHR_materials_volume"];
    let scatter = &ext["KHR_materials_volume_scatter"];
    let transmission = &ext["KHR_materials_transmission"];
    let diffuse = &ext["KHR_materials_diffuse_transmission"];
    let ior = &ext["KHR_materials_ior"];
    for (obj, name, known) in [
        (
            volume,
            "KHR_materials_volume",
            &["attenuationColor", "attenuationDistance"][..],
        ),
        (
            scatter,
            "KHR_materials_volume_scatter",
            &[
                "multiscatterColor",
                "multiscatterColorTexture",
                "scatterAnisotropy",
            ][..],
        ),
        (
            transmission,
            "KHR_materials_transmission",
            &["transmissionFactor"][..],
        ),
        (
            diffuse,
            "KHR_materials_diffuse_transmission",
            &["diffuseTransmissionFactor"][..],
        ),
        (ior, "KHR_materials_ior", &["ior"][..]),
    ] {
        warnings.unknown_keys(obj, &format!("{what}: {name}"), known);
    }
    let textures = json["textures"].as_array().map_or(0, Vec::len);
    let volume_scatter = read_volume(ext, textures).map_err(err)?;
    if scatter.is_object() && !volume.is_object() {
        warnings.push(format!(
            "{what}: KHR_materials_volume_scatter without KHR_materials_volume, which it extends (the volume's defaults are assumed)"
        ));
    }
    let extras: MaterialExtras = lucent_extras(m)
        .map(|v| serde_json::from_value(v.clone()).map_err(|e| err(format!("extras.lucent: {e}"))))
        .transpose()?
        .unwrap_or_default();
    let transmits = number_field(transmission, "transmissionFactor", 0.0).map_err(err)? > 0.0
        || number_field(diffuse, "diffuseTransmissionFactor", 0.0).map_err(err)? > 0.0;
    let translucent = transmits || extras.preset.is_some() || extras.sigma_s.is_some();
    let density = extras.density.unwrap_or(1.0);
    let others = [
        (volume, "KHR_materials_volume"),
        (scatter, "KHR_materials_volume_scatter"),
        (ior, "KHR_materials_ior"),
    ];
    if !translucent {
        for (obj, name) in others {
            if obj.is_object() {
                warnings.push(format!(
                    "{what}: {name} ignored (the material neither transmits light nor has extras.lucent, so it is opaque)"
                ));
            }
        }
        if extras.g.is_some() || extras.density.is_some() {
            warnings.push(format!(
                "{what}: extras.lucent g and density ignored (the material is opaque without sigma_s or a preset)"
            ));
        }
        let albedo = [base[0], base[1], base[2]];
        let base_colour =
            material_texture(pbr, "baseColorTexture", textures, &what, warnings).map_err(err)?;
        return Ok(Converted {
            material: Material::Opaque {
                albedo,
                texture: None,
            },
            volume: volume_scatter,
            texture: base_colour,
        });
    }
    if pbr.get("baseColorTexture").is_some() {
        warnings.push(format!(
            "{what}: baseColorTexture ignored (the material is translucent; its colour comes from the medium)"
        ));
    }
    if let Some(name) = extras.preset {
        if extras.sigma_s.is_some() || extras.g.is_some() {
            return Err(err(
                "extras.lucent gives both a preset and sigma_s or g (a preset has its own)".into(),
            ));
        }
        for (obj, name) in others {
            if obj.is_object() {
                warnings.push(format!(
                    "{what}: {name} ignored (extras.lucent names a preset, which has its own coefficients)"
                ));
            }
        }
        let preset = Material::Preset {
            name,
            density,
            roughness,
        };
        return Ok(plain(preset, volume_scatter));
    }
    let eta = number_field(ior, "ior", 1.5).map_err(err)?;
    if extras.sigma_s.is_none()
        && let Some(v) = volume_scatter.as_ref().filter(|_| scatter.is_object())
    {
        let colour = VolumeScatter {
            multiscatter_color: multiscatter.map_or(v.multiscatter_color, |(_, mean)| mean),
            ..v.clone()
        };
        let (sigma_a, sigma_s) = scattering(&colour, eta, unit_mm, &what, warnings);
        let material = Material::Coefficients {
            sigma_a,
            sigma_s,
            g: [v.scatter_anisotropy; 3],
            eta,
            density,
            roughness,
        };
        return Ok(Converted {
            texture: multiscatter.map(|(t, _)| t),
            ..plain(material, volume_scatter)
        });
    }
    if scatter.is_object() {
        warnings.push(format!(
            "{what}: KHR_materials_volume_scatter ignored (extras.lucent.sigma_s gives the scattering)"
        ));
    }
    let sigma_a = absorption(volume, unit_mm).map_err(err)?;
    let sigma_s = match extras.sigma_s {
        Some(s) => s.rgb(),
        None => {
            warnings.push(format!(
                "{what}: translucent without extras.lucent.sigma_s (glTF has no scattering coefficient); sigma_s = {DEFAULT_SIGMA_S} per mm is used"
            ));
            [DEFAULT_SIGMA_S; 3]
        }
    };
    let material = Material::Coefficients {
        sigma_a,
        sigma_s,
        g: extras.g.map_or([0.0; 3], Channels::rgb),
        eta,
        density,
        roughness,
    };
    Ok(plain(material, volume_scatter))
}

/// `multiscatterColorTexture` of material `index`'s KHR_materials_volume_scatter, as
/// [`material_texture`] reads it; errors name the material.
pub(super) fn multiscatter_texture(
    json: &Value,
    index: Option<usize>,
    warnings: &mut Warnings,
) -> std::result::Result<Option<MaterialTexture>, String> {
    let Some(index) = index else {
        return Ok(None);
    };
    let scatter = &json["materials"][index]["extensions"]["KHR_materials_volume_scatter"];
    let textures = json["textures"].as_array().map_or(0, Vec::len);
    let what = format!("material {index}");
    material_texture(
        scatter,
        "multiscatterColorTexture",
        textures,
        &what,
        warnings,
    )
    .map_err(|e| format!("{what}: KHR_materials_volume_scatter.{e}"))
}

/// The texture `key` of a material's `obj` (`pbrMetallicRoughness`, an extension): its texture
/// index (below the file's `textures` count) and KHR_texture_transform; a TEXCOORD set other
/// than 0 is read as 0, with a warning.
fn material_texture(
    obj: &Value,
    key: &str,
    textures: usize,
    what: &str,
    warnings: &mut Warnings,
) -> std::result::Result<Option<MaterialTexture>, String> {
    let Some(info) = obj.get(key) else {
        return Ok(None);
    };
    let index = info.get("index").and_then(Value::as_u64);
    let Some(texture) = index.filter(|&i| i < textures as u64) else {
        return Err(format!(
            "{key}.index = {} (expected an index into the file's {textures} textures)",
            info.get("index")
                .map_or("missing".to_string(), Value::to_string)
        ));
    };
    let transform = super::textures::texture_transform(info).map_err(|e| format!("{key}: {e}"))?;
    let set = transform
        .tex_coord
        .or(info
            .get("texCoord")
            .and_then(Value::as_u64)
            .map(|t| t as u32))
        .unwrap_or(0);
    if set != 0 {
        warnings.push(format!(
            "{what}: {key} reads TEXCOORD_{set}, which is ignored; TEXCOORD_0 is used"
        ));
    }
    Ok(Some(MaterialTexture {
        texture: texture as usize,
        transform,
    }))
}

/// The coefficients (sigma_a, sigma_s per mm) of a volume with KHR_materials_volume_scatter,
/// read as the extension says: the extinction sigma_t = -ln(`attenuationColor`) /
/// `attenuationDistance`, split by the single-scatter albedo that shows `multiscatterColor`. The
/// albedo comes from the renderer's own curve ([`crate::look`]), not the extension's closed-form
/// fit, so that the colour the file sets is the colour rendered (docs/MATERIALS.md compares the
/// two). Colours brighter than a medium of this index can show are lowered to the brightest, and
/// a volume without attenuation (which the extension reads as no scattering) gets a mean free
/// path of 1 / [`DEFAULT_SIGMA_S`] mm; both with a warning.
fn scattering(
    v: &VolumeScatter,
    eta: f32,
    unit_mm: f32,
    what: &str,
    warnings: &mut Warnings,
) -> (Rgb, Rgb) {
    let sigma_t: Rgb = if v.attenuation_distance.is_finite() {
        v.attenuation_color
            .map(|c| -c.max(1e-30).ln() / (v.attenuation_distance * unit_mm))
    } else {
        warnings.push(format!(
            "{what}: KHR_materials_volume_scatter without an attenuationDistance (no attenuation, so no scattering); a mean free path of {} mm is used",
            1.0 / DEFAULT_SIGMA_S
        ));
        [DEFAULT_SIGMA_S; 3]
    };
    let look_eta = eta.clamp(
        look::CURVE_ETAS[0],
        look::CURVE_ETAS[look::CURVE_ETAS.len() - 1],
    );
    if look_eta != eta {
        warnings.push(format!(
            "{what}: ior {eta} is outside the range the colour is inverted over; the multiscatterColor is matched at ior {look_eta}"
        ));
    }
    let max = look::max_colour(look_eta);
    let colour = v.multiscatter_color.map(|c| c.min(max));
    if colour != v.multiscatter_color {
        warnings.push(format!(
            "{what}: KHR_materials_volume_scatter.multiscatterColor {} is brighter than a medium of ior {look_eta} shows; {} is used",
            show3(&v.multiscatter_color),
            show3(&colour)
        ));
    }
    let mut sigma_a = [0.0; 3];
    let mut sigma_s = [0.0; 3];
    for c in 0..3 {
        let albedo = if colour[c] > 0.0 {
            look::single_scatter_albedo(
                look::reduced_albedo(colour[c], look_eta),
                v.scatter_anisotropy,
            )
        } else {
            0.0
        };
        sigma_s[c] = albedo * sigma_t[c];
        sigma_a[c] = (1.0 - albedo) * sigma_t[c];
    }
    (sigma_a, sigma_s)
}

/// KHR_materials_volume's absorption, per mm: light keeps the fraction `attenuationColor` of
/// itself over `attenuationDistance` (in the file's units), so sigma_a = -ln(color) / distance
/// per file unit, divided by `unit_mm`. No extension, or an infinite distance: no absorption.
fn absorption(volume: &Value, unit_mm: f32) -> std::result::Result<Rgb, String> {
    let color = rgb_field(volume, "attenuationColor", [1.0; 3])?;
    let distance = number_field(volume, "attenuationDistance", f32::INFINITY)?;
    if distance.is_nan() || distance <= 0.0 {
        return Err(format!(
            "KHR_materials_volume.attenuationDistance = {distance} (expected > 0)"
        ));
    }
    if !color.iter().all(|c| *c > 0.0 && *c <= 1.0) {
        return Err(format!(
            "KHR_materials_volume.attenuationColor = {} (expected each channel in (0, 1]: the fraction of light left after attenuationDistance)",
            show3(&color)
        ));
    }
    Ok(color.map(|c| -c.ln() / (distance * unit_mm)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scatter_extension_without_a_volume_is_read_over_the_volume_defaults() {
        let json = serde_json::json!({"materials": [{"name": "wax", "extensions": {
            "KHR_materials_volume_scatter": {"scatterAnisotropy": 0.5}
        }}]});
        let mut w = Warnings::default();
        let Converted {
            material, volume, ..
        } = convert_material(&json, Some(0), 1000.0, &mut w, None).unwrap();
        assert_eq!(
            material,
            Material::Opaque {
                albedo: [1.0; 3],
                texture: None
            }
        );
        assert_eq!(
            volume,
            Some(VolumeScatter {
                scatter_anisotropy: 0.5,
                ..VolumeScatter::default()
            })
        );
        for expect in [
            "material 0 \"wax\": KHR_materials_volume_scatter without KHR_materials_volume",
            "material 0 \"wax\": KHR_materials_volume_scatter ignored (the material neither transmits",
        ] {
            assert!(
                w.list.iter().any(|m| m.starts_with(expect)),
                "{expect}: {:?}",
                w.list
            );
        }
    }

    /// KHR_materials_volume_scatter as its specification reads: sigma_t from the attenuation,
    /// split by the single-scatter albedo that shows multiscatterColor (the look curve), g from
    /// scatterAnisotropy; the texture it cannot use yet is named as ignored.
    #[test]
    fn volume_scatter_gives_the_extinction_split_by_the_albedo_that_shows_its_colour() {
        let json = serde_json::json!({
            "textures": [{"source": 0}],
            "materials": [{"name": "wax", "extensions": {
                "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0},
                "KHR_materials_ior": {"ior": 1.4},
                "KHR_materials_volume": {"attenuationColor": [0.5, 0.25, 0.1], "attenuationDistance": 0.002, "thicknessFactor": 0.01},
                "KHR_materials_volume_scatter": {
                    "multiscatterColor": [0.8, 0.5, 0.35],
                    "scatterAnisotropy": 0.3,
                    "multiscatterColorTexture": {"index": 0}
                }
            }}]
        });
        let mut w = Warnings::default();
        let material = convert_material(&json, Some(0), 1000.0, &mut w, None)
            .unwrap()
            .material;
        let Material::Coefficients {
            sigma_a,
            sigma_s,
            g,
            eta,
            ..
        } = material
        else {
            panic!("{material:?}")
        };
        assert_eq!((g, eta), ([0.3; 3], 1.4));
        for (c, (colour, kept)) in [(0.8f32, 0.5f32), (0.5, 0.25), (0.35, 0.1)]
            .into_iter()
            .enumerate()
        {
            // 2 mm of attenuation distance.
            let sigma_t = -kept.ln() / 2.0;
            assert!((sigma_a[c] + sigma_s[c] - sigma_t).abs() < 1e-5 * sigma_t);
            let albedo = look::single_scatter_albedo(look::reduced_albedo(colour, 1.4), 0.3);
            assert!(
                (sigma_s[c] / sigma_t - albedo).abs() < 1e-5,
                "{c}: {sigma_s:?}"
            );
        }
        assert!(
            w.list
                .iter()
                .any(|m| m.contains("KHR_materials_volume: thicknessFactor ignored")),
            "{:?}",
            w.list
        );
        assert!(
            !w.list
                .iter()
                .any(|m| m.contains("multiscatterColorTexture")),
            "the texture is read: {:?}",
            w.list
        );

        // With its texture decoded, the coefficients are those of the texture's mean colour
        // (which replaces multiscatterColor) and the texture is the material's.
        let texture = multiscatter_texture(&json, Some(0), &mut w)
            .unwrap()
            .expect("the material names one");
        assert_eq!(texture.texture, 0);
        let mean = [0.6, 0.4, 0.3];
        let converted = convert_material(&json, Some(0), 1000.0, &mut w, Some((texture, mean)));
        let converted = converted.unwrap();
        assert_eq!(converted.texture, Some(texture));
        let Material::Coefficients {
            sigma_a, sigma_s, ..
        } = converted.material
        else {
            panic!("{:?}", converted.material)
        };
        for c in 0..3 {
            let albedo = look::single_scatter_albedo(look::reduced_albedo(mean[c], 1.4), 0.3);
            assert!((sigma_s[c] / (sigma_a[c] + sigma_s[c]) - albedo).abs() < 1e-5);
        }
    }

    #[test]
    fn volume_absorption_is_minus_log_colour_over_distance() {
        let v: Value =
            serde_json::json!({"attenuationColor": [0.5, 1.0, 0.25], "attenuationDistance": 0.02});
        let a = absorption(&v, 1000.0).unwrap();
        // ln 2 / (0.02 m = 20 mm) and ln 4 / 20 mm.
        let expect = [2f32.ln() / 20.0, 0.0, 4f32.ln() / 20.0];
        for c in 0..3 {
            assert!((a[c] - expect[c]).abs() < 1e-7, "{a:?} vs {expect:?}");
        }
        assert_eq!(absorption(&Value::Null, 1000.0).unwrap(), [0.0; 3]);
        let zero: Value = serde_json::json!({"attenuationColor": [0.0, 1.0, 1.0]});
        assert!(
            absorption(&zero, 1.0)
                .unwrap_err()
                .contains("attenuationColor")
        );
    }
}
