//! Embeds every `.wgsl` file under `wgsl/` into the crate, so adding a shader needs no list edit,
//! and names each pass file (outside `inc/`) by a variant of the `Shader` enum, so that code
//! naming a shader that does not exist fails to compile rather than at run time.
//!
//! Paths are written relative to the package (`rerun-if-changed`) and to `CARGO_MANIFEST_DIR`
//! (`include_str!`), never as this checkout's absolute path: cargo's hashes of a workspace
//! package do not depend on where the checkout is, so a target folder reused by another checkout
//! must still watch and embed that checkout's files.

use std::path::{Path, PathBuf};

fn collect(dir: &Path, root: &Path, out: &mut Vec<(String, PathBuf)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("shaders/wgsl is readable")
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            collect(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "wgsl") {
            let name = path
                .strip_prefix(root)
                .expect("under root")
                .to_string_lossy()
                .replace('\\', "/");
            out.push((name, path));
        }
    }
}

/// `radiance_geometry.wgsl` -> `RadianceGeometry`.
fn variant(file: &str) -> String {
    file.trim_end_matches(".wgsl")
        .split('_')
        .map(|word| {
            let mut c = word.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("wgsl");
    println!("cargo:rerun-if-changed=wgsl");
    let mut files = Vec::new();
    collect(&root, &root, &mut files);
    let mut code = String::from(
        "/// Every WGSL file, by path relative to `shaders/wgsl/`.\npub static FILES: &[(&str, &str)] = &[\n",
    );
    for (name, _) in &files {
        println!("cargo:rerun-if-changed=wgsl/{name}");
        code.push_str(&format!(
            "    ({name:?}, include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/wgsl/\", {name:?}))),\n"
        ));
    }
    code.push_str("];\n");
    let passes: Vec<(String, &str)> = files
        .iter()
        .map(|(name, _)| name.as_str())
        .filter(|name| !name.starts_with("inc/"))
        .map(|name| (variant(name), name))
        .collect();
    code.push_str(
        "\n/// A pass shader: a complete module, one file of `shaders/wgsl/` outside `inc/`.\n\
         #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]\npub enum Shader {\n",
    );
    for (v, name) in &passes {
        code.push_str(&format!("    /// `{name}`\n    {v},\n"));
    }
    code.push_str("}\n\nimpl Shader {\n    /// Every pass shader, in file-name order.\n    pub const ALL: &[Shader] = &[\n");
    for (v, _) in &passes {
        code.push_str(&format!("        Shader::{v},\n"));
    }
    code.push_str("    ];\n\n    /// The file name, relative to `shaders/wgsl/`.\n    pub fn file(self) -> &'static str {\n        match self {\n");
    for (v, name) in &passes {
        code.push_str(&format!("            Shader::{v} => {name:?},\n"));
    }
    code.push_str("        }\n    }\n}\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("files.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
