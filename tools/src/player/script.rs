//! Screenshots and scripted runs: `--screenshot-at` writes one once enough frames are
//! accumulated, `--exit-after` quits after that many frames and prints the frame times and each
//! pass's mean GPU time.

use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::gpu::timing::{Pass, PassStats};
use lucent_engine::systems::FrameClock;
use lucent_engine::world::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub struct Script {
    /// Folder screenshots go into.
    screenshot_dir: PathBuf,
    /// Accumulated frames at which a screenshot is still to be written.
    screenshot_due: Option<u32>,
    exit_after: Option<u64>,
    /// When the first frame was drawn.
    first_frame: Option<Instant>,
    /// Per-pass GPU milliseconds since timings were turned on.
    pass_stats: PassStats,
}

impl Script {
    pub fn new(options: &super::Options) -> Script {
        Script {
            screenshot_dir: options.screenshot_dir.clone(),
            screenshot_due: options.screenshot_at,
            exit_after: options.exit_after,
            first_frame: None,
            pass_stats: PassStats::default(),
        }
    }

    /// Called once a frame is drawn and timed: whether a screenshot is due now.
    pub fn screenshot_due(&mut self, renderer: &Renderer) -> bool {
        if let Some(t) = renderer.last_timings() {
            self.pass_stats.add(&t);
        }
        let due = self
            .screenshot_due
            .is_some_and(|frames| renderer.accumulated_frames() >= frames);
        if due {
            self.screenshot_due = None;
        }
        due
    }

    /// Called last in a frame: whether to keep going; prints the summary on the last frame.
    pub fn keep_going(&mut self, renderer: &Renderer, clock: &FrameClock) -> bool {
        let first = *self.first_frame.get_or_insert_with(Instant::now);
        let keep_going = self.exit_after.is_none_or(|n| clock.frames < n);
        if !keep_going {
            let frames = clock.frames.saturating_sub(1).max(1);
            eprintln!(
                "{} frames in the window, {:.1} ms per frame after the first (smoothed {:.1} ms), {} accumulated",
                clock.frames,
                first.elapsed().as_secs_f64() * 1e3 / frames as f64,
                clock.smoothed * 1e3,
                renderer.accumulated_frames()
            );
            for pass in Pass::iter() {
                if let Some(mean) = self.pass_stats.mean(pass) {
                    eprintln!(
                        "  {:<18} {mean:8.1} ms mean GPU time over {} frames",
                        pass.name(),
                        self.pass_stats.times(pass).len()
                    );
                }
            }
        }
        keep_going
    }

    /// Writes the renderer's image, tone mapped, as `<dir>/<stem>-NNNN.png` with the first
    /// number not taken (atomically); returns the message to show.
    pub fn screenshot(
        &self,
        ctx: &GpuContext,
        renderer: &Renderer,
        scene: &Scene,
        stem: &str,
    ) -> String {
        let hdr = renderer.read_hdr(ctx);
        if hdr.width == 0 {
            return "no frame rendered yet: nothing to save".into();
        }
        let s = &scene.settings;
        let ldr = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
        let path = next_free_path(&self.screenshot_dir, stem);
        match lucent_formats::image::write_png(&path, &ldr) {
            Ok(()) => format!(
                "screenshot: {} ({} frames accumulated)",
                path.display(),
                renderer.accumulated_frames()
            ),
            Err(e) => format!("screenshot failed: {e}"),
        }
    }
}

/// `<dir>/<stem>-NNNN.png` with the first number not taken.
fn next_free_path(dir: &Path, stem: &str) -> PathBuf {
    (1u32..)
        .map(|i| dir.join(format!("{stem}-{i:04}.png")))
        .find(|p| !p.exists())
        .expect("some screenshot number is free")
}
