//! The wgpu real-time renderer (METHOD.md section 5): light maps, radiance maps with progressive
//! accumulation (tiles of one atlas, blended in a render pass), and the combination from the
//! camera into linear HDR.
//!
//! - [`context`]: the device; [`renderer::Renderer`]: the passes and their state, and a frame
//!   in three steps: [`plan`] (what changed, what to redo, how much of the running mean a
//!   motion keeps: `reuse`), upload (the changes), encode (the
//!   passes, one module each: light maps, radiance geometry and accumulation, combination,
//!   coverage);
//! - [`headless`]: the one off-screen frame loop, with a per-frame callback (progress,
//!   timings, checkpoints), and [`render_headless`], a whole off-screen render, over it;
//! - [`memory`]: what the GPU allocations add up to; [`raw`]: the GPU layouts, filled by the
//!   scene's tables (`scene`) and the fitted views (`views`); [`targets`]: the render targets,
//!   beside the scene's buffers (`buffers`);
//! - [`atlas`]: how many texels each radiance layer gets within the map budget, and where its
//!   tile lies; `outline`: the object outlines the fixed layers are fitted to;
//! - [`coverage`]: how many visible translucent pixels no radiance layer sees.

pub mod atlas;
mod bind;
mod buffers;
mod combine;
pub mod context;
pub mod coverage;
#[cfg(test)]
mod encode_tests;
pub mod headless;
#[cfg(test)]
mod layout_tests;
mod lightmap;
mod limits;
pub mod memory;
mod mesh;
mod outline;
pub mod plan;
pub mod present;
mod radiance;
pub mod raw;
mod readback;
pub mod renderer;
mod reuse;
mod scene;
pub mod targets;
mod textures;
pub mod timing;
pub mod twin;
#[cfg(test)]
mod twin_tests;
mod upload;
mod views;

pub use headless::render_headless;

/// One device for every GPU test of the engine (creating a lavapipe device costs a second or
/// two).
#[cfg(test)]
pub(crate) fn test_context() -> &'static context::GpuContext {
    static CTX: std::sync::OnceLock<context::GpuContext> = std::sync::OnceLock::new();
    CTX.get_or_init(|| {
        context::GpuContext::new_headless()
            .expect("the test machine has a Vulkan driver (lavapipe)")
    })
}
