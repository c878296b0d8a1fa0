//! The glTF extensions Lucent reads from a file's JSON (the `gltf` crate keeps only those it
//! implements): below both the geometry reader, which lets a file require them, and the scene
//! conversion, which reads them and lists every other one as ignored.

/// The material extensions the scene conversion reads.
pub(crate) const KNOWN_MATERIAL_EXTENSIONS: [&str; 5] = [
    "KHR_materials_volume",
    "KHR_materials_volume_scatter",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_diffuse_transmission",
];

/// Whether the conversion reads extension `name` from the file's JSON: KHR_lights_punctual
/// and the material extensions.
pub(crate) fn reads_extension(name: &str) -> bool {
    name == "KHR_lights_punctual" || KNOWN_MATERIAL_EXTENSIONS.contains(&name)
}
