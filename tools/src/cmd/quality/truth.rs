//! The "against physical truth" section of `docs/QUALITY.md`: each BSSRDF model rendered by the
//! real-time renderer, converged, against the `lucent truth` EXR of its scene (the volumetric path
//! tracer of docs/TRUTH.md), measured by the mean ratio per channel and the block error of
//! `lucent_engine::truth::compare` and by FLIP.

use super::Args;
use crate::cmd::bssrdf::model_label;
use anyhow::Context;
use indicatif::ProgressBar;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::imagediff;
use lucent_engine::systems::Overrides;
use lucent_engine::truth::compare;
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, read_exr};
use lucent_formats::scene::BssrdfModel;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One model's real-time image against the truth.
struct Row {
    ratio: [f64; 3],
    block_error: Option<f64>,
    flip_mean: f32,
    seconds: f64,
}

/// One truth scene's rows.
pub struct Report {
    name: String,
    note: String,
    rows: Vec<Row>,
}

/// The truth EXRs of `dir`, each paired with the scene of the same stem beside it.
pub fn find_cases(dir: &Path) -> anyhow::Result<Vec<(String, PathBuf, PathBuf)>> {
    super::find_cases(dir, dir, "truth")
}

/// Renders every model of every case at the converged settings and measures it against the truth.
pub fn measure(
    args: &Args,
    ctx: &GpuContext,
    cases: &[(String, PathBuf, PathBuf)],
    bar: &ProgressBar,
) -> anyhow::Result<Vec<Report>> {
    let mut reports = Vec::new();
    for (name, scene_path, truth_path) in cases {
        let truth = read_exr(truth_path)?;
        let mut scene = Scene::load(scene_path)?;
        let converged = Overrides {
            size: Some((truth.width as u32, truth.height as u32)),
            radiance_size: Some(args.radiance_size),
            light_size: Some(args.light_size),
            samples: Some(args.converged_samples),
            frames: Some(args.converged_frames),
            ..Default::default()
        };
        converged.apply(&mut scene)?;
        let (exposure, tone_map) = (scene.settings.exposure, scene.settings.tone_map);
        let mut rows = Vec::new();
        for model in BssrdfModel::ALL {
            bar.set_message(format!("{name}: {} against the truth", model_label(model)));
            let chosen = Overrides {
                model: Some(model),
                ..Default::default()
            };
            chosen
                .apply(&mut scene)
                .with_context(|| format!("{name}: {} against the truth", model.name()))?;
            let start = Instant::now();
            let rt = lucent_engine::gpu::render_headless(
                ctx,
                &scene,
                scene.settings.frames,
                &mut |_| {},
            )
            .with_context(|| format!("rendering {} ({})", scene_path.display(), model.name()))?;
            let seconds = start.elapsed().as_secs_f64();
            let context = || format!("{name}: {} against {}", model.name(), truth_path.display());
            rows.push(Row {
                ratio: compare::mean_ratio(&rt, &truth).with_context(context)?,
                block_error: compare::block_error(&rt, &truth).with_context(context)?,
                flip_mean: imagediff::flip_hdr(&truth, &rt, exposure, tone_map)
                    .with_context(context)?
                    .mean,
                seconds,
            });
            bar.inc(1);
        }
        reports.push(Report {
            name: name.clone(),
            note: truth_note(&truth, truth_path),
            rows,
        });
    }
    Ok(reports)
}

/// How the truth was made, from its metadata.
fn truth_note(truth: &HdrImage, path: &Path) -> String {
    let get = |k: &str| truth.meta(k).unwrap_or("?").to_string();
    format!(
        "`{}`, {} spp, {} s",
        path.display(),
        get("lucent.spp"),
        get("lucent.seconds")
    )
}

/// The page's section: one row per truth scene, one column per model.
pub fn render_section(args: &Args, reports: &[Report]) -> String {
    let mut p = String::new();
    let _ = writeln!(
        p,
        "## Against physical truth\n\n\
         Each model rendered by the real-time renderer, converged (N = {} x {} frames, W_s = {},\n\
         W_l = {}), against the `lucent truth` render of the same scene in `{}` (the volumetric path\n\
         tracer of docs/TRUTH.md: every translucent object a closed homogeneous medium; the README\n\
         there says how each was made). Per model: the mean ratio per channel R / G / B (the image's\n\
         sum over the truth's; the background is black, so the ratio of the object's brightness), the\n\
         block error (median over 4 x 4-pixel blocks of the relative luminance error) and the FLIP\n\
         mean. A scene `<name>` is index-matched (eta = 1); `<name>_eta13` is the same scene behind a\n\
         rough dielectric boundary (eta = 1.3, GGX roughness 0.3), which the truth traces as such and\n\
         the models approximate by their specular reflection and smooth Fresnel transmission. The\n\
         truth's own noise adds to the block error and FLIP.\n",
        args.converged_samples,
        args.converged_frames,
        args.radiance_size,
        args.light_size,
        args.truths.display(),
    );
    let headers: Vec<String> = BssrdfModel::ALL
        .iter()
        .map(|&m| format!("{}: R / G / B, block error, FLIP", model_label(m)))
        .collect();
    let _ = writeln!(p, "| scene | truth | {} |", headers.join(" | "));
    let _ = writeln!(p, "|---|---|{}", "---|".repeat(headers.len()));
    for r in reports {
        let cells: Vec<String> = r
            .rows
            .iter()
            .map(|row| {
                let [red, green, blue] = row.ratio;
                let block = row
                    .block_error
                    .map_or_else(|| "-".into(), |b| format!("{b:.3}"));
                format!(
                    "{red:.3} / {green:.3} / {blue:.3}, {block}, {:.4}",
                    row.flip_mean
                )
            })
            .collect();
        let _ = writeln!(p, "| {} | {} | {} |", r.name, r.note, cells.join(" | "));
    }
    let seconds: Vec<String> = reports
        .iter()
        .flat_map(|r| r.rows.iter())
        .map(|row| format!("{:.0}", row.seconds))
        .collect();
    let _ = writeln!(
        p,
        "\nReal-time render times (s, set-up included; scene by scene, models in the order of the\n\
         columns): {}.\n",
        seconds.join(", ")
    );
    p
}
