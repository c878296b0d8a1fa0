//! What a glTF file holds that the scene leaves out, each kind listed once, and the readers of
//! the JSON fields the conversion takes (`extras.lucent`, numbers, colours).

use crate::gltf_extensions::reads_extension;
use crate::material::Rgb;
use crate::mesh::GltfFile;
use serde_json::Value;
use std::collections::BTreeSet;

/// The `lucent` entry of an object's `extras`, if there is one.
pub(super) fn lucent_extras(v: &Value) -> Option<&Value> {
    v.get("extras").and_then(|e| e.get("lucent"))
}

pub(super) fn number_field(
    obj: &Value,
    key: &str,
    default: f32,
) -> std::result::Result<f32, String> {
    match obj.get(key) {
        None => Ok(default),
        Some(v) => v
            .as_f64()
            .map(|x| x as f32)
            .ok_or_else(|| format!("{key} = {v} (expected a number)")),
    }
}

pub(super) fn rgb_field(obj: &Value, key: &str, default: Rgb) -> std::result::Result<Rgb, String> {
    match obj.get(key) {
        None => Ok(default),
        Some(v) => serde_json::from_value::<Rgb>(v.clone())
            .map_err(|_| format!("{key} = {v} (expected 3 numbers)")),
    }
}

/// What the conversion leaves out, each kind said once.
#[derive(Default)]
pub(super) struct Warnings {
    pub(super) list: Vec<String>,
    /// Vertex attributes seen and not read.
    seen_attributes: BTreeSet<String>,
}

impl Warnings {
    pub(super) fn push(&mut self, w: String) {
        if !self.list.contains(&w) {
            self.list.push(w);
        }
    }

    /// Keys of a JSON object that the conversion does not read (`extras` of the file's objects
    /// hold application data and are not listed).
    pub(super) fn unknown_keys(&mut self, obj: &Value, what: &str, known: &[&str]) {
        if let Some(map) = obj.as_object() {
            for key in map
                .keys()
                .filter(|k| !known.contains(&k.as_str()) && *k != "extras")
            {
                self.push(format!("{what}: {key} ignored"));
            }
        }
    }

    pub(super) fn attributes(&mut self, prim: &Value) {
        if let Some(map) = prim["attributes"].as_object() {
            for key in map.keys() {
                if !["POSITION", "NORMAL", "TEXCOORD_0"].contains(&key.as_str())
                    && self.seen_attributes.insert(key.clone())
                {
                    self.push(format!(
                        "vertex attribute {key} ignored (Lucent reads POSITION, NORMAL and TEXCOORD_0)"
                    ));
                }
            }
        }
        if prim.get("targets").is_some() {
            self.push("morph targets ignored".into());
        }
    }

    /// Parts of the file outside its scene's nodes that the scene leaves out.
    pub(super) fn top_level(&mut self, json: &Value, file: &GltfFile) {
        let count = |key: &str| json.get(key).and_then(Value::as_array).map_or(0, Vec::len);
        let skins = count("skins");
        if skins > 0 {
            self.push(format!(
                "{skins} skins ignored (meshes are drawn in their rest pose)"
            ));
        }
        let scenes = count("scenes");
        if scenes > 1 {
            self.push(format!(
                "{} other scenes ignored (scene {} is used)",
                scenes - 1,
                file.scene
            ));
        }
        if let Some(used) = json.get("extensionsUsed").and_then(Value::as_array) {
            for e in used.iter().filter_map(Value::as_str) {
                if !reads_extension(e) {
                    self.push(format!("extension {e} ignored"));
                }
            }
        }
        let in_scene: BTreeSet<usize> = file.nodes.iter().map(|(n, _)| *n).collect();
        let outside = count("nodes") - in_scene.len().min(count("nodes"));
        if outside > 0 {
            self.push(format!(
                "{outside} nodes outside scene {} ignored",
                file.scene
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texcoord_0_is_read_and_every_other_attribute_is_listed_once() {
        let mut w = Warnings::default();
        let prim = serde_json::json!({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3}});
        w.attributes(&prim);
        w.attributes(&prim);
        assert_eq!(
            w.list,
            ["vertex attribute TEXCOORD_1 ignored (Lucent reads POSITION, NORMAL and TEXCOORD_0)"]
        );
    }
}
