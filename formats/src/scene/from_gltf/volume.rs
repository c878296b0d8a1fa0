//! KHR_materials_volume and KHR_materials_volume_scatter of a glTF material as plain data, with
//! the specifications' defaults and ranges: the medium a translucent material fills its mesh
//! with, as the file describes it, for the conversion into scattering coefficients.
//!
//! KHR_materials_volume (ratified) gives the attenuation and the thickness;
//! KHR_materials_volume_scatter (a draft, Khronos glTF pull request 2453) adds the multi-scatter
//! albedo and the phase function's anisotropy. Values outside the specifications' ranges are errors naming the
//! field; which fields the renderer leaves out is said by the material conversion.

use super::warnings::{number_field, rgb_field};
use crate::limits::show3;
use crate::material::Rgb;
use serde_json::Value;

/// A texture that a material extension names (glTF's `textureInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TextureRef {
    /// Index of the texture in the file's `textures`.
    pub index: usize,
    /// Which TEXCOORD_n set looks it up.
    pub tex_coord: u32,
}

/// The volume of a glTF material: the fields of KHR_materials_volume and of
/// KHR_materials_volume_scatter, each the file's value or the specification's default.
///
/// The attenuation coefficient is sigma_t = -ln(`attenuation_color`) / `attenuation_distance`
/// per channel. With the scattering extension it covers absorption and scattering, split by the
/// single-scatter albedo that `multiscatter_color` maps to (Kulla and Conty 2017); without it,
/// absorption only. The default multi-scatter albedo 0 maps to no scattering, so both readings
/// agree where the scattering extension is absent.
#[derive(Debug, Clone, PartialEq)]
pub struct VolumeScatter {
    /// `thicknessFactor`: the thickness of the volume under the surface, in the mesh's
    /// coordinates; 0 (the default) makes the material thin-walled. At least 0.
    pub thickness_factor: f32,
    /// `thicknessTexture`: the thickness (its G channel) times `thickness_factor`.
    pub thickness_texture: Option<TextureRef>,
    /// `attenuationColor`: the colour white light turns into over `attenuation_distance`; each
    /// channel in [0, 1], default white.
    pub attenuation_color: Rgb,
    /// `attenuationDistance`, in the file's world units (glTF's metre): above 0, default
    /// infinite (no attenuation).
    pub attenuation_distance: f32,
    /// KHR_materials_volume_scatter `multiscatterColor`: the multi-scatter albedo, the colour
    /// the medium shows after many scattering events; each channel in [0, 1], default black.
    pub multiscatter_color: Rgb,
    /// `multiscatterColorTexture`: replaces `multiscatter_color` where light enters.
    pub multiscatter_color_texture: Option<TextureRef>,
    /// `scatterAnisotropy`: the Henyey-Greenstein asymmetry g of a scattering event, in
    /// (-1, 1) (1 forward, -1 backward), default 0 (isotropic).
    pub scatter_anisotropy: f32,
}

impl Default for VolumeScatter {
    fn default() -> Self {
        VolumeScatter {
            thickness_factor: 0.0,
            thickness_texture: None,
            attenuation_color: [1.0; 3],
            attenuation_distance: f32::INFINITY,
            multiscatter_color: [0.0; 3],
            multiscatter_color_texture: None,
            scatter_anisotropy: 0.0,
        }
    }
}

/// The volume of a material from its `extensions` object, where it has either extension;
/// `textures` is the number of the file's textures, which a texture index must stay below.
/// Errors name the extension and the field, with the value and the range.
pub(super) fn read_volume(
    extensions: &Value,
    textures: usize,
) -> std::result::Result<Option<VolumeScatter>, String> {
    let volume = &extensions["KHR_materials_volume"];
    let scatter = &extensions["KHR_materials_volume_scatter"];
    if !volume.is_object() && !scatter.is_object() {
        return Ok(None);
    }
    let d = VolumeScatter::default();
    let field = |ext: &str, e: String| format!("{ext}.{e}");
    let number = |obj: &Value, ext: &str, key: &str, default: f32| {
        number_field(obj, key, default).map_err(|e| field(ext, e))
    };
    let colour = |obj: &Value, ext: &str, key: &str, default: Rgb| {
        let c = rgb_field(obj, key, default).map_err(|e| field(ext, e))?;
        if c.iter().all(|v| (0.0..=1.0).contains(v)) {
            Ok(c)
        } else {
            Err(format!(
                "{ext}.{key} = {} (expected each channel in [0, 1])",
                show3(&c)
            ))
        }
    };
    let v = "KHR_materials_volume";
    let s = "KHR_materials_volume_scatter";
    let thickness_factor = number(volume, v, "thicknessFactor", d.thickness_factor)?;
    if !thickness_factor.is_finite() || thickness_factor < 0.0 {
        return Err(format!(
            "{v}.thicknessFactor = {thickness_factor} (expected a finite thickness, 0 or more)"
        ));
    }
    let attenuation_distance = number(volume, v, "attenuationDistance", d.attenuation_distance)?;
    // A number too large for f32 reads as infinite, which is what the default means.
    if attenuation_distance.is_nan() || attenuation_distance <= 0.0 {
        return Err(format!(
            "{v}.attenuationDistance = {attenuation_distance} (expected a distance above 0; leave it out for no attenuation)"
        ));
    }
    let scatter_anisotropy = number(scatter, s, "scatterAnisotropy", d.scatter_anisotropy)?;
    // The draft's schema allows -1 and 1, its text the open interval: the Henyey-Greenstein
    // phase function is a delta at either end, which no renderer integrates.
    if scatter_anisotropy.is_nan() || scatter_anisotropy <= -1.0 || scatter_anisotropy >= 1.0 {
        return Err(format!(
            "{s}.scatterAnisotropy = {scatter_anisotropy} (expected more than -1 and less than 1)"
        ));
    }
    Ok(Some(VolumeScatter {
        thickness_factor,
        thickness_texture: texture(volume, v, "thicknessTexture", textures)?,
        attenuation_color: colour(volume, v, "attenuationColor", d.attenuation_color)?,
        attenuation_distance,
        multiscatter_color: colour(scatter, s, "multiscatterColor", d.multiscatter_color)?,
        multiscatter_color_texture: texture(scatter, s, "multiscatterColorTexture", textures)?,
        scatter_anisotropy,
    }))
}

/// A `textureInfo` field of an extension: an object whose `index` names one of the file's
/// `textures` and whose `texCoord` (default 0) is a TEXCOORD set.
fn texture(
    obj: &Value,
    ext: &str,
    key: &str,
    textures: usize,
) -> std::result::Result<Option<TextureRef>, String> {
    let Some(info) = obj.get(key) else {
        return Ok(None);
    };
    let index = info.get("index").and_then(Value::as_u64);
    let Some(index) = index.filter(|&i| i < textures as u64) else {
        let available = match textures {
            0 => "the file has no textures".to_string(),
            n => format!(
                "expected 0 to {}, an index into the file's {n} textures",
                n - 1
            ),
        };
        return Err(format!(
            "{ext}.{key}.index = {} ({available})",
            info.get("index").unwrap_or(&Value::Null)
        ));
    };
    let tex_coord = match info.get("texCoord") {
        None => 0,
        Some(t) => t
            .as_u64()
            .and_then(|t| u32::try_from(t).ok())
            .ok_or_else(|| {
                format!("{ext}.{key}.texCoord = {t} (expected a TEXCOORD set: 0, 1, ...)")
            })?,
    };
    Ok(Some(TextureRef {
        index: index as usize,
        tex_coord,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn both_extensions_parse_to_their_values() {
        let ext = json!({
            "KHR_materials_volume": {
                "thicknessFactor": 0.02,
                "thicknessTexture": {"index": 1, "texCoord": 1},
                "attenuationColor": [0.9, 0.5, 0.25],
                "attenuationDistance": 0.01
            },
            "KHR_materials_volume_scatter": {
                "multiscatterColor": [0.572, 0.227, 0.075],
                "multiscatterColorTexture": {"index": 0},
                "scatterAnisotropy": -0.3
            }
        });
        assert_eq!(
            read_volume(&ext, 2).unwrap(),
            Some(VolumeScatter {
                thickness_factor: 0.02,
                thickness_texture: Some(TextureRef {
                    index: 1,
                    tex_coord: 1
                }),
                attenuation_color: [0.9, 0.5, 0.25],
                attenuation_distance: 0.01,
                multiscatter_color: [0.572, 0.227, 0.075],
                multiscatter_color_texture: Some(TextureRef {
                    index: 0,
                    tex_coord: 0
                }),
                scatter_anisotropy: -0.3,
            })
        );
    }

    #[test]
    fn missing_fields_take_the_specifications_defaults() {
        assert_eq!(read_volume(&json!({}), 0).unwrap(), None);
        assert_eq!(
            read_volume(&json!({"KHR_materials_unlit": {}}), 0).unwrap(),
            None
        );
        let spec = VolumeScatter {
            thickness_factor: 0.0,
            thickness_texture: None,
            attenuation_color: [1.0, 1.0, 1.0],
            attenuation_distance: f32::INFINITY,
            multiscatter_color: [0.0, 0.0, 0.0],
            multiscatter_color_texture: None,
            scatter_anisotropy: 0.0,
        };
        assert_eq!(VolumeScatter::default(), spec);
        for ext in [
            json!({"KHR_materials_volume": {}}),
            json!({"KHR_materials_volume_scatter": {}}),
            json!({"KHR_materials_volume": {}, "KHR_materials_volume_scatter": {}}),
        ] {
            assert_eq!(read_volume(&ext, 0).unwrap(), Some(spec.clone()), "{ext}");
        }
        let some = json!({
            "KHR_materials_volume": {"attenuationDistance": 2.5},
            "KHR_materials_volume_scatter": {"scatterAnisotropy": 0.8}
        });
        assert_eq!(
            read_volume(&some, 0).unwrap(),
            Some(VolumeScatter {
                attenuation_distance: 2.5,
                scatter_anisotropy: 0.8,
                ..spec
            })
        );
    }

    #[test]
    fn values_outside_the_specifications_are_named_errors() {
        let v = |fields: Value| json!({"KHR_materials_volume": fields});
        let s = |fields: Value| json!({"KHR_materials_volume_scatter": fields});
        for (ext, message) in [
            (
                v(json!({"attenuationDistance": 0.0})),
                "KHR_materials_volume.attenuationDistance = 0 (expected a distance above 0",
            ),
            (
                v(json!({"attenuationDistance": -1})),
                "KHR_materials_volume.attenuationDistance = -1 (expected",
            ),
            (
                v(json!({"attenuationDistance": "far"})),
                "KHR_materials_volume.attenuationDistance = \"far\" (expected a number)",
            ),
            (
                v(json!({"thicknessFactor": -0.5})),
                "KHR_materials_volume.thicknessFactor = -0.5 (expected a finite thickness, 0 or more)",
            ),
            (
                v(json!({"attenuationColor": [1.5, 0.5, 0.5]})),
                "KHR_materials_volume.attenuationColor = (1.5, 0.5, 0.5) (expected each channel in [0, 1])",
            ),
            (
                v(json!({"attenuationColor": [0.5, 0.5]})),
                "KHR_materials_volume.attenuationColor = [0.5,0.5] (expected 3 numbers)",
            ),
            (
                s(json!({"scatterAnisotropy": 1.0})),
                "KHR_materials_volume_scatter.scatterAnisotropy = 1 (expected more than -1 and less than 1)",
            ),
            (
                s(json!({"scatterAnisotropy": -1.0})),
                "KHR_materials_volume_scatter.scatterAnisotropy = -1 (expected",
            ),
            (
                s(json!({"multiscatterColor": [0.5, -0.1, 0.5]})),
                "KHR_materials_volume_scatter.multiscatterColor = (0.5, -0.1, 0.5) (expected each channel in [0, 1])",
            ),
            (
                s(json!({"multiscatterColorTexture": {"index": 2}})),
                "KHR_materials_volume_scatter.multiscatterColorTexture.index = 2 (expected 0 to 1, an index into the file's 2 textures)",
            ),
            (
                v(json!({"thicknessTexture": {"texCoord": 0}})),
                "KHR_materials_volume.thicknessTexture.index = null (expected 0 to 1",
            ),
            (
                v(json!({"thicknessTexture": {"index": 0, "texCoord": -1}})),
                "KHR_materials_volume.thicknessTexture.texCoord = -1 (expected a TEXCOORD set",
            ),
        ] {
            let e = read_volume(&ext, 2).unwrap_err();
            assert!(e.starts_with(message), "{ext}: {e}");
        }
        let e = read_volume(&v(json!({"thicknessTexture": {"index": 0}})), 0).unwrap_err();
        assert!(e.ends_with("(the file has no textures)"), "{e}");
    }
}
