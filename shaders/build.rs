//! Embeds every `.wgsl` file under `wgsl/` into the crate, so adding a shader needs no list edit.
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
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("files.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
