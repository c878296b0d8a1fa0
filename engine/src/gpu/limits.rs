//! What a frame needs of the device (texture sizes, array layers) and of
//! a host's targets given to `Renderer::encode`, checked before anything is recorded, so that
//! a scene or a host beyond them gets a sentence instead of a wgpu validation panic.

use super::atlas::PageLimits;
use super::context::GpuError;
use super::targets::{ACCUM_WORDS, Layout};

/// A host's colour or depth target must have the format the pipelines were made for, the
/// output size, one sample and render-attachment usage.
pub fn check_host_target(
    what: &str,
    view: &wgpu::TextureView,
    format: wgpu::TextureFormat,
    (width, height): (u32, u32),
) -> Result<(), GpuError> {
    let t = view.texture();
    let problem = if t.format() != format {
        format!("has format {:?}, expected {format:?}", t.format())
    } else if (t.width(), t.height()) != (width, height) {
        format!(
            "is {}x{}, expected the frame's output size {width}x{height}",
            t.width(),
            t.height()
        )
    } else if t.sample_count() != 1 {
        format!("has {} samples, expected 1", t.sample_count())
    } else if !t.usage().contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
        "lacks RENDER_ATTACHMENT usage".to_string()
    } else {
        return Ok(());
    };
    Err(GpuError::Unsupported(format!(
        "the {what} texture given to Renderer::encode {problem}"
    )))
}

pub fn check_limits(device: &wgpu::Device, l: &Layout) -> Result<(), GpuError> {
    let lim = device.limits();
    let too = |what: String| Err(GpuError::Unsupported(what));
    let max2d = lim.max_texture_dimension_2d;
    for (name, v) in [
        ("output width", l.size.0),
        ("output height", l.size.1),
        ("light_size", l.light_size),
        ("radiance-map atlas page side", l.page_size),
        ("background map width", l.background.0),
        ("background map height", l.background.1),
    ] {
        if v > max2d {
            return too(format!(
                "{name} = {v} exceeds this adapter's largest texture ({max2d} texels)"
            ));
        }
    }
    let max_layers = lim.max_texture_array_layers;
    if l.pages > page_limits(device).max_pages {
        return too(format!(
            "the radiance maps need {} atlas pages, more than the {} this adapter's {max_layers} texture layers hold; lower K or radiance_size",
            l.pages,
            max_layers / ACCUM_WORDS
        ));
    }
    if l.light_layers > max_layers {
        return too(format!(
            "{} lights need {} light maps (environments count 16, point lights inside the scene 6), more than this adapter's {max_layers} texture layers",
            l.lights, l.light_layers
        ));
    }
    Ok(())
}

/// The atlas's bounds on this device: its largest texture side, and the pages its largest
/// texture array holds (the accumulation takes [`ACCUM_WORDS`] layers a page).
pub fn page_limits(device: &wgpu::Device) -> PageLimits {
    let lim = device.limits();
    PageLimits {
        max_side: lim.max_texture_dimension_2d,
        max_pages: lim.max_texture_array_layers / ACCUM_WORDS,
    }
}
