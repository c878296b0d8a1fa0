//! `lucent play`: the interactive player. Opens a window on the scene with an orbit camera and a
//! control panel, refines the image progressively and reloads the scene file when it changes.
//! The window, GPU and UI code is in `crate::player`; this module parses arguments into the
//! player's [`Options`] and checks that a display exists.

use crate::player::Options;
use anyhow::{Context, Result, bail};
use lucent_engine::gpu::present::View;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (RON, glTF or GLB). It is watched: saving it reloads the scene; an edit that
    /// does not load shows its error in the panel and the last good scene stays. A glTF
    /// scene's animations play in a loop (space or the panel pauses; the panel's slider scrubs).
    pub scene: PathBuf,
    #[command(flatten)]
    pub settings: super::SettingsArgs,
    /// What the window shows first: `final`, `light:I` (light map I's normals) or `radiance:L`
    /// (radiance-map layer L); the panel switches views too.
    #[arg(long, default_value = "final", value_parser = parse_view)]
    pub view: View,
    /// Folder for screenshots (key S or F12); files are never overwritten.
    #[arg(long, default_value = ".")]
    pub screenshot_dir: PathBuf,
    /// Write a screenshot once this many frames are accumulated, then keep running (for
    /// scripted runs).
    #[arg(long, value_name = "FRAMES")]
    pub screenshot_at: Option<u32>,
    /// Start with per-pass GPU timings on (each frame then waits for the GPU); the panel has
    /// the same switch. With --exit-after, the mean time of each pass is printed at the end.
    #[arg(long)]
    pub timings: bool,
    /// Quit after this many rendered frames (for scripted runs).
    #[arg(long, value_name = "FRAMES")]
    pub exit_after: Option<u64>,
}

fn parse_view(s: &str) -> Result<View, String> {
    let layer = |v: &str| {
        v.parse::<u32>()
            .map_err(|_| format!("`{s}`: `{v}` is not a layer number"))
    };
    match s.split_once(':') {
        None if s == "final" => Ok(View::Final),
        Some(("light", l)) => Ok(View::LightMap(layer(l)?)),
        Some(("radiance", l)) => Ok(View::RadianceMap(layer(l)?)),
        _ => Err(format!(
            "`{s}`: expected `final`, `light:I` or `radiance:L`"
        )),
    }
}

const NO_DISPLAY_HINT: &str = "`lucent play` needs a display. Render without one with \
    `lucent render <scene> -o out.png`, or start a virtual display first: \
    `Xvfb :77 -screen 0 1280x800x24 & DISPLAY=:77 lucent play <scene>`";

pub fn run(args: Args) -> Result<()> {
    if !args.scene.is_file() {
        bail!("{}: scene file does not exist", args.scene.display());
    }
    if !args.screenshot_dir.is_dir() {
        bail!(
            "--screenshot-dir {}: not a directory",
            args.screenshot_dir.display()
        );
    }
    if cfg!(all(unix, not(target_os = "macos")))
        && std::env::var_os("DISPLAY").is_none()
        && std::env::var_os("WAYLAND_DISPLAY").is_none()
    {
        bail!("no display: neither DISPLAY nor WAYLAND_DISPLAY is set. {NO_DISPLAY_HINT}");
    }
    // Load and apply the flags before opening a window, so a bad scene or a flag the scene
    // refuses fails like in every other command.
    let mut scene = lucent_engine::world::Scene::load(&args.scene)?;
    let overrides = args.settings.overrides();
    overrides.apply(&mut scene)?;
    let event_loop = winit::event_loop::EventLoop::new().map_err(|e| {
        let display = std::env::var("DISPLAY")
            .or_else(|_| std::env::var("WAYLAND_DISPLAY"))
            .unwrap_or_default();
        anyhow::anyhow!("cannot open the display `{display}` ({e}). {NO_DISPLAY_HINT}")
    })?;
    let options = Options {
        scene: args.scene,
        overrides,
        view: args.view,
        screenshot_dir: args.screenshot_dir,
        screenshot_at: args.screenshot_at,
        timings: args.timings,
        exit_after: args.exit_after,
    };
    crate::player::run(event_loop, scene, options).context("the player stopped")
}
