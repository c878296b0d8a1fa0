//! `lucent check`: loads scenes and everything they reference, validates them and prints what
//! they contain, so a user finds a bad path or value before a long render.

use anyhow::Context;
use lucent_engine::world::Scene;
use lucent_formats::material::Resolved;
use lucent_formats::scene::Light;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Scene files (RON, glTF or GLB).
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    /// Print one JSON object per scene (a line each) on stdout instead of the text summary:
    /// `scene`, `ok`, `error`, `objects`, `lights`, `warnings`, settings.
    #[arg(long)]
    pub json: bool,
}

/// Exit status 1 ([`super::Verdict`]) when a scene is invalid, 2 when a scene file cannot be
/// read at all.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut failed = 0;
    for path in &args.scenes {
        match std::fs::metadata(path) {
            Ok(m) if m.is_file() => {}
            Ok(m) if m.is_dir() => anyhow::bail!(
                "{}: is a folder, not a scene file (check takes scene files: for example `lucent check {}/*.ron`)",
                path.display(),
                path.display()
            ),
            Ok(m) => anyhow::bail!(
                "{}: is {}, not a scene file",
                path.display(),
                lucent_formats::files::special_kind(&m)
            ),
            Err(_) => anyhow::bail!("{}: no such scene file", path.display()),
        }
        match summarise(path) {
            Ok(summary) => {
                if args.json {
                    println!("{}", summary.json);
                } else {
                    print!("{}", summary.text);
                }
            }
            Err(e) => {
                failed += 1;
                if args.json {
                    let record = serde_json::json!({
                        "scene": path.display().to_string(),
                        "ok": false,
                        "error": format!("{e:#}"),
                    });
                    println!("{record}");
                } else {
                    eprintln!("error: {e:#}");
                }
            }
        }
    }
    if failed > 0 {
        return Err(super::Verdict(format!(
            "{failed} of {} scenes failed to check",
            args.scenes.len()
        ))
        .into());
    }
    Ok(())
}

/// One scene's summary, as text lines and as a JSON object with the same content.
struct Summary {
    text: String,
    json: serde_json::Value,
}

fn summarise(path: &Path) -> anyhow::Result<Summary> {
    use serde_json::json;
    use std::fmt::Write;
    let scene = Scene::load(path).with_context(|| format!("checking {}", path.display()))?;
    let s = &scene.file.scene;
    let st = &s.settings;
    let model = scene.settings.model();
    let mut text = String::new();
    writeln!(text, "{}: ok", path.display())?;
    writeln!(
        text,
        "  unit: 1 scene unit = {} mm; output {}x{}, N = {}, W_s = {} ({:?} density, maps within {} MiB), W_l = {}, {} frames, model {}{}",
        s.unit_mm,
        st.size.0,
        st.size.1,
        st.samples,
        st.radiance_size,
        st.map_density,
        st.map_budget_mib,
        st.light_size,
        st.frames,
        model.name(),
        if st.model.is_some() {
            ""
        } else {
            " (the most faithful for its materials: the scene chooses none)"
        }
    )?;
    let c = &s.camera;
    writeln!(
        text,
        "  camera: eye {:?}, target {:?}, up {:?}, fov_y_deg {}",
        c.eye, c.target, c.up, c.fov_y_deg
    )?;
    // Extraction keeps file order, so frame object i is scene object i.
    let frame = lucent_engine::extract::extract(&scene);
    writeln!(text, "  objects:")?;
    let mut objects = Vec::new();
    let mut energy_warnings = Vec::new();
    for (i, o) in s.objects.iter().enumerate() {
        let mesh = &scene.assets.meshes[frame.objects[i].mesh.0];
        let name = scene.file.object_name(i);
        let mut record = json!({
            "name": name,
            "mesh": o.mesh.display().to_string(),
            "vertices": mesh.positions.len(),
            "triangles": mesh.indices.len(),
        });
        let material = match scene.file.materials[i] {
            Resolved::Translucent { medium, .. } => {
                if let Some(w) = super::bssrdf::energy_warning(&medium, model) {
                    energy_warnings.push(format!("object \"{name}\": {w}"));
                }
                let tr = medium.sigma_tr();
                let per_unit = tr.map(|v| v * s.unit_mm);
                let range = per_unit.map(|v| if v > 0.0 { 1.0 / v } else { f32::INFINITY });
                record["material"] = json!({
                    "kind": "translucent",
                    "label": o.material_label(),
                    "sigma_a_per_mm": medium.sigma_a,
                    "sigma_s_per_mm": medium.sigma_s,
                    "g": medium.g,
                    "eta": medium.eta,
                    "directions": o.directions.count(),
                    "sigma_tr_per_unit": per_unit,
                    "range_units": range.map(|r| r.is_finite().then_some(r)),
                });
                let show = |v: [f32; 3]| format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2]);
                // A texture varies the colour: the coefficients are its mean colour's.
                let textured = match scene.file.object_textures[i] {
                    Some(t) => {
                        let tex = &scene.file.textures[t.texture];
                        let mean = tex.mean();
                        record["material"]["texture"] = json!({
                            "index": t.texture, "width": tex.width, "height": tex.height,
                            "mean_colour": mean,
                        });
                        format!(
                            " (the mean colour {} of texture {} ({} x {}), which scales the light entering)",
                            show(mean),
                            t.texture,
                            tex.width,
                            tex.height
                        )
                    }
                    None => String::new(),
                };
                format!(
                    "translucent {:?}, sigma_a = {} per mm, sigma_s = {} per mm{textured}, g = {}, eta = {}, K = {}; sigma_tr = ({:.4}, {:.4}, {:.4}) per unit, range 1/sigma_tr = ({:.4}, {:.4}, {:.4}) units",
                    o.material_label(),
                    show(medium.sigma_a),
                    show(medium.sigma_s),
                    show(medium.g),
                    medium.eta,
                    o.directions.count(),
                    per_unit[0],
                    per_unit[1],
                    per_unit[2],
                    range[0],
                    range[1],
                    range[2]
                )
            }
            Resolved::Opaque { albedo } => match scene.file.object_textures[i] {
                Some(t) => {
                    let tex = &scene.file.textures[t.texture];
                    record["material"] = json!({
                        "kind": "opaque",
                        "albedo": albedo,
                        "texture": {"index": t.texture, "width": tex.width, "height": tex.height},
                    });
                    format!(
                        "opaque, albedo {albedo:?} times texture {} ({} x {})",
                        t.texture, tex.width, tex.height
                    )
                }
                None => {
                    record["material"] = json!({"kind": "opaque", "albedo": albedo});
                    format!("opaque, albedo {albedo:?}")
                }
            },
        };
        writeln!(
            text,
            "    {name}: {} ({} vertices, {} triangles): {material}",
            o.mesh.display(),
            mesh.positions.len(),
            mesh.indices.len(),
        )?;
        objects.push(record);
    }
    writeln!(text, "  lights:")?;
    let mut lights = Vec::new();
    for (i, l) in s.lights.iter().enumerate() {
        let on = if l.enabled() { "" } else { " (disabled)" };
        match l {
            Light::Directional {
                direction,
                color,
                irradiance,
                ..
            } => {
                writeln!(
                    text,
                    "    directional towards {direction:?}, colour {color:?}, irradiance {irradiance}{on}"
                )?;
                lights.push(json!({
                    "kind": "directional", "direction": direction, "color": color,
                    "irradiance": irradiance, "enabled": l.enabled(),
                }));
            }
            Light::Point {
                position,
                color,
                intensity,
                ..
            } => {
                writeln!(
                    text,
                    "    point at {position:?}, colour {color:?}, intensity {intensity}{on}"
                )?;
                lights.push(json!({
                    "kind": "point", "position": position, "color": color,
                    "intensity": intensity, "enabled": l.enabled(),
                }));
            }
            Light::Environment {
                lights: list,
                scale,
                background,
                ..
            } => {
                let env = scene.file.environments[i]
                    .as_ref()
                    .expect("validated environments are loaded");
                writeln!(
                    text,
                    "    environment {} ({} lights, {:?} weights, scale {scale}){}{on}",
                    list.display(),
                    env.lights.len(),
                    env.method,
                    background
                        .as_ref()
                        .map(|b| format!(", background {}", b.display()))
                        .unwrap_or_default()
                )?;
                lights.push(json!({
                    "kind": "environment", "lights": list.display().to_string(),
                    "count": env.lights.len(), "weights": format!("{:?}", env.method),
                    "scale": scale,
                    "background": background.as_ref().map(|b| b.display().to_string()),
                    "enabled": l.enabled(),
                }));
            }
        }
    }
    let rig = &scene.file.rig;
    let mut animations = Vec::new();
    if !rig.animations.is_empty() {
        writeln!(text, "  animations:")?;
    }
    for (i, a) in rig.animations.iter().enumerate() {
        let mut interpolations: Vec<&str> =
            a.channels.iter().map(|c| c.interpolation.name()).collect();
        interpolations.sort_unstable();
        interpolations.dedup();
        let nodes = a
            .channels
            .iter()
            .map(|c| c.node)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        writeln!(
            text,
            "    {i} \"{}\": {:.3} s, {} channels on {nodes} nodes ({})",
            a.name,
            a.duration(),
            a.channels.len(),
            if interpolations.is_empty() {
                "no keyframes".to_string()
            } else {
                interpolations.join(", ")
            }
        )?;
        animations.push(json!({
            "index": i, "name": a.name, "duration_s": a.duration(),
            "channels": a.channels.len(), "nodes": nodes, "interpolations": interpolations,
        }));
    }
    let warnings: Vec<String> = scene
        .warnings
        .iter()
        .map(|w| w.to_string())
        .chain(energy_warnings)
        .collect();
    for w in &warnings {
        writeln!(text, "  warning: {w}")?;
    }
    let json = json!({
        "scene": path.display().to_string(),
        "ok": true,
        "unit_mm": s.unit_mm,
        "size": [st.size.0, st.size.1],
        "samples": st.samples,
        "radiance_size": st.radiance_size,
        "map_density": format!("{:?}", st.map_density),
        "map_budget_mib": st.map_budget_mib,
        "light_size": st.light_size,
        "frames": st.frames,
        "model": model.name(),
        "model_chosen": st.model.is_some(),
        "camera": json!({
            "eye": c.eye, "target": c.target, "up": c.up, "fov_y_deg": c.fov_y_deg,
        }),
        "objects": objects,
        "lights": lights,
        "animations": animations,
        "warnings": warnings,
    });
    Ok(Summary { text, json })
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
            Material::Look { colour, .. } => format!(
                "look, colour ({:.3}, {:.3}, {:.3})",
                colour[0], colour[1], colour[2]
            ),
            Material::Opaque { .. } => "opaque".into(),
        }
    }
}
