//! The scaling table of `lucent bench`: 1, 4, 16 and 64 translucent objects under the default map
//! density and budget, so that the cost's growth with the object count is visible. The scenes are
//! `content/scenes/still_life16.ron` with its objects repeated (cycling through its meshes,
//! presets and turns) over an m x m grid of the same width, each scaled by 4 / m: the image shows
//! the same area whatever the count, covered by more and smaller objects.
//!
//! Per count: the GPU memory of the maps at the seed's settings (K = 16, W_s = W_l = 512, 512 x
//! 512), the median wall time of a frame after the first at the plan's size, and the FLIP mean
//! and per-channel brightness ratio of an accumulated image against a `lucent reference` render
//! of the same scene and size.

use anyhow::{Context, bail};
use lucent_engine::extract::extract;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::imagediff::flip_hdr;
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::material::Material;
use lucent_formats::scene;
use std::ops::ControlFlow;
use std::path::Path;

/// The object counts of the table (squares, for the grid).
pub const COUNTS: [usize; 4] = [1, 4, 16, 64];

/// The scene the grids are made from, and its grid's width (4 objects a row) in scene units.
const BASE: &str = "still_life16.ron";
const BASE_SIDE: usize = 4;

/// What one row renders.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    /// Size, N and frames of the timed and compared real-time image.
    pub size: (u32, u32),
    pub samples: u32,
    pub frames: u32,
    /// Samples per pixel of the reference.
    pub reference_spp: u32,
}

/// One count's figures.
#[derive(Debug, Clone)]
pub struct Row {
    pub objects: usize,
    /// Maps (light maps, radiance geometry and accumulation) and everything, in bytes, at the
    /// seed's settings.
    pub maps: u64,
    pub total: u64,
    /// The atlas's pages and their side.
    pub pages: u32,
    pub page_size: u32,
    /// Median wall time of the frames after the first, in ms.
    pub frame_ms: f64,
    pub flip_mean: f32,
    /// Real-time image over the reference's, per channel.
    pub brightness: [f64; 3],
}

/// The scene with `count` translucent objects (a square number).
pub fn scene(content: &Path, count: usize) -> anyhow::Result<Scene> {
    let side = (count as f64).sqrt().round() as usize;
    if side * side != count {
        bail!("the scaling scenes are square grids, and {count} is not a square");
    }
    let path = content.join("scenes").join(BASE);
    let mut s = scene::load(&path)
        .with_context(|| format!("loading {}", path.display()))?
        .scene;
    let (translucent, rest): (Vec<_>, Vec<_>) = s
        .objects
        .into_iter()
        .partition(|o| !matches!(o.material, Material::Opaque { .. }));
    if translucent.len() != BASE_SIDE * BASE_SIDE {
        bail!(
            "{} must have {} translucent objects, found {}",
            path.display(),
            BASE_SIDE * BASE_SIDE,
            translucent.len()
        );
    }
    // The base grid's spacing and centre, from its first row and column.
    let x = |i: usize| translucent[i].transform.translation[0];
    let z = |i: usize| translucent[i].transform.translation[2];
    let spacing = (x(BASE_SIDE - 1) - x(0)) / (BASE_SIDE - 1) as f32;
    let centre = [
        0.5 * (x(0) + x(BASE_SIDE - 1)),
        0.5 * (z(0) + z(BASE_SIDE * (BASE_SIDE - 1))),
    ];
    let scale = BASE_SIDE as f32 / side as f32;
    let mut objects = Vec::new();
    for row in 0..side {
        for col in 0..side {
            let i = row * side + col;
            let template = &translucent[i % translucent.len()];
            // The template's offset from its own grid cell (a ball sits on the floor).
            let cell = i % translucent.len();
            let base_x = centre[0] + ((cell % BASE_SIDE) as f32 - 1.5) * spacing;
            let mut o = template.clone();
            let t = &mut o.transform;
            let dx = t.translation[0] - base_x;
            t.translation = [
                centre[0] + ((col as f32 - 0.5 * (side - 1) as f32) * spacing + dx) * scale,
                t.translation[1] * scale,
                centre[1] + (row as f32 - 0.5 * (side - 1) as f32) * spacing * scale,
            ];
            t.scale *= scale;
            o.name = Some(format!(
                "{}_{i}",
                template.name.as_deref().unwrap_or("object")
            ));
            objects.push(o);
        }
    }
    objects.extend(rest);
    s.objects = objects;
    let file = scene::validate(&path, s)
        .with_context(|| format!("{} as a grid of {count}", path.display()))?;
    Scene::from_file(file).with_context(|| format!("loading the meshes of {}", path.display()))
}

/// Measures one count.
pub fn measure(
    ctx: &GpuContext,
    content: &Path,
    count: usize,
    plan: &Plan,
    stage: &dyn Fn(&str),
) -> anyhow::Result<Row> {
    let mut scene = scene(content, count)?;
    stage("memory at the seed's settings");
    Overrides {
        size: Some((512, 512)),
        directions: Some(16),
        radiance_size: Some(512),
        light_size: Some(512),
        samples: Some(1),
        ..Default::default()
    }
    .apply(&mut scene)?;
    let mut renderer = Renderer::new(ctx, &scene)?;
    renderer.render_frame(ctx, &extract(&scene))?;
    let memory = renderer.memory();
    let (pages, page_size) = renderer.atlas().context("a rendered frame has an atlas")?;
    drop(renderer);
    stage("frame time and image");
    Overrides {
        size: Some(plan.size),
        samples: Some(plan.samples),
        ..Default::default()
    }
    .apply(&mut scene)?;
    let frame = extract(&scene);
    let mut renderer = Renderer::new(ctx, &scene)?;
    let mut wall = Vec::new();
    headless::run(ctx, &mut renderer, &frame, plan.frames, |_, done| {
        if done.count > 1 {
            wall.push(done.wall_ms);
        }
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
    let image = renderer.read_hdr(ctx);
    stage("reference");
    let truth = reference::render(
        &frame,
        &scene.assets,
        &ReferenceOptions {
            spp: plan.reference_spp,
            seed: 1,
        },
        &|_, _| {},
    );
    let flip = flip_hdr(&truth, &image, 1.0, frame.settings.tone_map)?;
    Ok(Row {
        objects: count,
        maps: memory.maps(),
        total: memory.total(),
        pages,
        page_size,
        frame_ms: crate::bench::stats::summarise(&wall).median,
        flip_mean: flip.mean,
        brightness: brightness(&image, &truth),
    })
}

fn brightness(image: &HdrImage, truth: &HdrImage) -> [f64; 3] {
    let sum = |img: &HdrImage, c: usize| img.pixels.iter().map(|p| f64::from(p[c])).sum::<f64>();
    std::array::from_fn(|c| sum(image, c) / sum(truth, c))
}

pub fn markdown(plan: &Plan, rows: &[Row]) -> String {
    use std::fmt::Write;
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## Scaling with the object count\n\n`{BASE}`'s objects over an m x m grid of the same \
         width (each scaled by 4 / m), K = 16, default map density and budget. Memory at the \
         seed's settings (W_s = W_l = 512, 512x512); frame time (median after the first) and \
         image at {}x{}, N = {}, {} frames, against `lucent reference` at {} spp.\n",
        plan.size.0, plan.size.1, plan.samples, plan.frames, plan.reference_spp
    );
    let _ = writeln!(
        out,
        "| objects | map memory | GPU memory | atlas | frame time | FLIP mean | brightness R / G / B |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {:.1} MiB | {:.1} MiB | {} x {}^2 | {:.1} ms | {:.4} | {:.3} / {:.3} / {:.3} |",
            r.objects,
            mib(r.maps),
            mib(r.total),
            r.pages,
            r.page_size,
            r.frame_ms,
            r.flip_mean,
            r.brightness[0],
            r.brightness[1],
            r.brightness[2]
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn content() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
    }

    #[test]
    fn every_grid_has_its_count_of_translucent_objects_over_the_same_width() {
        let extent = |s: &Scene| {
            let frame = extract(s);
            let xs: Vec<f32> = frame
                .objects
                .iter()
                .filter(|o| {
                    matches!(
                        o.kind,
                        lucent_engine::extract::ObjectKind::Translucent { .. }
                    )
                })
                .map(|o| o.model.w_axis.x)
                .collect();
            (
                xs.len(),
                xs.iter().copied().fold(f32::MIN, f32::max)
                    - xs.iter().copied().fold(f32::MAX, f32::min),
            )
        };
        let (n16, w16) = extent(&scene(&content(), 16).expect("16"));
        let (n64, w64) = extent(&scene(&content(), 64).expect("64"));
        assert_eq!((n16, n64), (16, 64));
        // Centre to centre, 3 spacings of the 4 x 4 grid and 7 half spacings of the 8 x 8 one.
        assert!(w64 > w16 && w64 < 1.3 * w16, "{w16} vs {w64}");
        assert!(scene(&content(), 3).is_err());
    }
}
