//! `lucent import-gltf`: writes the RON scene a glTF or GLB file stands for (one object per
//! primitive, referring to the file, with its material, the lights and the camera), so that a
//! glTF export can be kept as a scene and edited by hand.

use anyhow::Context;
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use lucent_formats::scene;
use std::path::{Component, Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The glTF or GLB file.
    pub input: PathBuf,
    /// Output scene (RON), written atomically; never the input.
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let ext = args
        .input
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
        anyhow::bail!(
            "{}: expected a .gltf or .glb file to import",
            args.input.display()
        );
    }
    // Loading the whole scene checks every primitive's geometry, not only the JSON, and lists
    // every file it reads (the file and its external buffers), none of which the output may be.
    let loaded =
        Scene::load(&args.input).with_context(|| format!("importing {}", args.input.display()))?;
    atomic::check_output(&args.output, &[Kind::Scene], &loaded.file.inputs())?;
    let folder = args
        .output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let mesh = relative_to(&args.input, folder)?;
    let mut out = loaded.file.scene.clone();
    for o in &mut out.objects {
        o.mesh = mesh.clone();
    }
    let text = format!(
        "// The scene of {}, as `lucent import-gltf` read it.\n{}\n",
        args.input.display(),
        scene::to_ron(&out)
    );
    atomic::write_bytes(&args.output, Kind::Scene, text.as_bytes())?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let animations = loaded.file.rig.animations.len();
    if animations > 0 {
        eprintln!(
            "warning: the file's {animations} animations are not carried into the RON scene, which is static (its objects are in the rest pose); `lucent render {} --time SECONDS` renders them",
            args.input.display()
        );
    }
    info!(
        "{}: {} objects, {} lights from {}",
        args.output.display(),
        out.objects.len(),
        out.lights.len(),
        args.input.display()
    );
    Ok(())
}

/// `file` as a path relative to `folder` where both lie under one root (`../x.glb`), else its
/// absolute path.
fn relative_to(file: &Path, folder: &Path) -> anyhow::Result<PathBuf> {
    let file = file
        .canonicalize()
        .with_context(|| format!("resolving {}", file.display()))?;
    let folder = folder
        .canonicalize()
        .with_context(|| format!("resolving {}", folder.display()))?;
    let f: Vec<Component> = file.components().collect();
    let d: Vec<Component> = folder.components().collect();
    let common = f.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return Ok(file);
    }
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &f[common..] {
        rel.push(c);
    }
    Ok(rel)
}

#[cfg(test)]
mod tests {
    use super::relative_to;
    use std::path::Path;

    #[test]
    fn mesh_paths_are_relative_to_the_output_folder() {
        let dir = std::env::temp_dir().join(format!("lucent-import-gltf-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("a/b")).unwrap();
        std::fs::create_dir_all(dir.join("c")).unwrap();
        std::fs::write(dir.join("a/b/s.glb"), b"").unwrap();
        let file = dir.join("a/b/s.glb");
        assert_eq!(
            relative_to(&file, &dir.join("a/b")).unwrap(),
            Path::new("s.glb")
        );
        assert_eq!(
            relative_to(&file, &dir.join("c")).unwrap(),
            Path::new("../a/b/s.glb")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
