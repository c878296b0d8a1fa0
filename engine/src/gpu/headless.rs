//! The one headless frame loop, shared by `lucent render`, the benchmarks and the tests: renders
//! frames of one [`FrameData`], waits for the GPU after each (so that progress and wall times
//! are real and queued work stays bounded) and hands each finished frame to a callback, which
//! reports progress, takes timings, reads checkpoints back or stops the loop early.

use super::context::{GpuContext, GpuError};
use super::renderer::Renderer;
use crate::extract::FrameData;
use lucent_formats::image::HdrImage;
use std::ops::ControlFlow;
use std::time::Instant;

/// A frame that the loop has rendered and the GPU has finished.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameDone {
    /// Frames rendered by this loop so far, this one included (1 for the first).
    pub count: u32,
    /// Wall time of this frame, from recording to the device going idle, in ms.
    pub wall_ms: f64,
}

/// Renders up to `frames` frames (at least one) and calls `on_frame` after each; returns the
/// number rendered, fewer than `frames` where the callback broke the loop. The callback's error
/// type takes the renderer's errors too, so callers keep their own (`anyhow`, `GpuError`).
pub fn run<E: From<GpuError>>(
    ctx: &GpuContext,
    renderer: &mut Renderer,
    frame: &FrameData,
    frames: u32,
    mut on_frame: impl FnMut(&mut Renderer, FrameDone) -> Result<ControlFlow<()>, E>,
) -> Result<u32, E> {
    for count in 1..=frames.max(1) {
        let start = Instant::now();
        renderer.render_frame(ctx, frame)?;
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("the GPU stopped while rendering: {e}")))?;
        let done = FrameDone {
            count,
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
        };
        if on_frame(renderer, done)?.is_break() {
            return Ok(count);
        }
    }
    Ok(frames.max(1))
}

/// Renders `frames` accumulated frames of the scene as it was loaded (its `settings` drive sizes
/// and sample counts) and returns the linear HDR image. `progress` is called after each frame
/// with the number of frames done.
pub fn render_headless(
    ctx: &GpuContext,
    scene: &crate::world::Scene,
    frames: u32,
    progress: &mut dyn FnMut(u32),
) -> Result<HdrImage, GpuError> {
    let mut renderer = Renderer::new(ctx, scene)?;
    let frame = crate::extract::extract(scene);
    run(ctx, &mut renderer, &frame, frames, |_, done| {
        progress(done.count);
        Ok::<_, GpuError>(ControlFlow::Continue(()))
    })?;
    Ok(renderer.read_hdr(ctx))
}
