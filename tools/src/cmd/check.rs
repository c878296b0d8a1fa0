//! `lucent check`: loads scenes and everything they reference, validates them and prints what
//! they contain, so a user finds a bad path or value before a long render.

use anyhow::Context;
use lucent_engine::world::Scene;
use lucent_formats::material::Resolved;
use lucent_formats::scene::Light;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Scene files (RON).
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut failed = 0;
    for path in &args.scenes {
        match summarise(path) {
            Ok(()) => {}
            Err(e) => {
                failed += 1;
                eprintln!("error: {e:#}");
            }
        }
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} scenes failed to check", args.scenes.len());
    }
    Ok(())
}

fn summarise(path: &Path) -> anyhow::Result<()> {
    let scene = Scene::load(path).with_context(|| format!("checking {}", path.display()))?;
    let s = &scene.file.scene;
    let st = &s.settings;
    println!("{}: ok", path.display());
    println!(
        "  unit: 1 scene unit = {} mm; output {}x{}, N = {}, W_s = {}, W_l = {}, {} frames, {:?} dipole",
        s.unit_mm,
        st.size.0,
        st.size.1,
        st.samples,
        st.radiance_size,
        st.light_size,
        st.frames,
        st.model
    );
    // Extraction keeps file order, so frame object i is scene object i.
    let frame = lucent_engine::extract::extract(&scene);
    println!("  objects:");
    let mut energy_warnings = Vec::new();
    for (i, o) in s.objects.iter().enumerate() {
        let mesh = &scene.assets.meshes[frame.objects[i].mesh.0];
        let material = match scene.file.materials[i] {
            Resolved::Translucent { medium, .. } => {
                if let Some(w) = super::bssrdf::energy_warning(&medium, st.model) {
                    energy_warnings.push(format!("object \"{}\": {w}", scene.file.object_name(i)));
                }
                let tr = medium.sigma_tr();
                let per_unit = tr.map(|v| v * s.unit_mm);
                let range = per_unit.map(|v| if v > 0.0 { 1.0 / v } else { f32::INFINITY });
                format!(
                    "translucent {:?}, K = {}; sigma_tr = ({:.4}, {:.4}, {:.4}) per unit, range 1/sigma_tr = ({:.4}, {:.4}, {:.4}) units",
                    o.material_label(),
                    o.directions.count(),
                    per_unit[0],
                    per_unit[1],
                    per_unit[2],
                    range[0],
                    range[1],
                    range[2]
                )
            }
            Resolved::Opaque { albedo } => format!("opaque, albedo {albedo:?}"),
        };
        println!(
            "    {}: {} ({} vertices, {} triangles): {}",
            scene.file.object_name(i),
            o.mesh.display(),
            mesh.positions.len(),
            mesh.indices.len(),
            material
        );
    }
    println!("  lights:");
    for (i, l) in s.lights.iter().enumerate() {
        let on = if l.enabled() { "" } else { " (disabled)" };
        match l {
            Light::Directional {
                direction,
                color,
                irradiance,
                ..
            } => println!(
                "    directional towards {direction:?}, colour {color:?}, irradiance {irradiance}{on}"
            ),
            Light::Point {
                position,
                color,
                intensity,
                ..
            } => println!("    point at {position:?}, colour {color:?}, intensity {intensity}{on}"),
            Light::Environment {
                lights,
                scale,
                background,
                ..
            } => {
                let env = scene.file.environments[i]
                    .as_ref()
                    .expect("validated environments are loaded");
                println!(
                    "    environment {} ({} lights, {:?} weights, scale {scale}){}{on}",
                    lights.display(),
                    env.lights.len(),
                    env.method,
                    background
                        .as_ref()
                        .map(|b| format!(", background {}", b.display()))
                        .unwrap_or_default()
                );
            }
        }
    }
    for w in scene.warnings.iter().chain(&energy_warnings) {
        println!("  warning: {w}");
    }
    Ok(())
}

trait MaterialLabel {
    fn material_label(&self) -> String;
}

impl MaterialLabel for lucent_formats::scene::Object {
    fn material_label(&self) -> String {
        use lucent_formats::material::Material;
        match &self.material {
            Material::Preset { name, density, .. } if *density == 1.0 => name.clone(),
            Material::Preset { name, density, .. } => format!("{name} x{density}"),
            Material::Coefficients { .. } => "coefficients".into(),
            Material::Reduced { .. } => "reduced coefficients".into(),
            Material::Opaque { .. } => "opaque".into(),
        }
    }
}
