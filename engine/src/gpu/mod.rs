//! The wgpu real-time renderer (METHOD.md section 5): light maps, radiance maps with progressive
//! accumulation in a compute pass, and the combination from the camera into linear HDR.
//!
//! - [`context`]: the device; [`renderer::Renderer`]: the passes and their state;
//! - [`render_headless`]: a whole off-screen render, for `lucent render` and the tests;
//! - [`memory`]: what the GPU allocations add up to; [`raw`]: the GPU layouts;
//! - [`coverage`]: how many visible translucent pixels no radiance layer sees.

mod bind;
mod combine;
pub mod context;
pub mod coverage;
#[cfg(test)]
mod layout_tests;
mod lightmap;
pub mod memory;
mod mesh;
pub mod present;
mod radiance;
pub mod raw;
pub mod renderer;
pub mod targets;
pub mod timing;
pub mod twin;

use context::{GpuContext, GpuError};
use lucent_formats::image::HdrImage;

/// Renders `frames` accumulated frames of the scene as it was loaded (its `settings` drive sizes
/// and sample counts) and returns the linear HDR image. `progress` is called after each frame
/// with the number of frames done.
pub fn render_headless(
    ctx: &GpuContext,
    scene: &crate::world::Scene,
    frames: u32,
    progress: &mut dyn FnMut(u32),
) -> Result<HdrImage, GpuError> {
    let mut renderer = renderer::Renderer::new(ctx, scene)?;
    let frame = crate::extract::extract(scene);
    for i in 0..frames.max(1) {
        renderer.render_frame(ctx, &frame)?;
        // Wait for each frame so that progress is real and queued work stays bounded.
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(format!("the GPU stopped while rendering: {e}")))?;
        progress(i + 1);
    }
    Ok(renderer.read_hdr(ctx))
}
