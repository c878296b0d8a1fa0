//! The GPU context: instance, adapter, device and queue, created once per program.
//!
//! Lucent prefers the Vulkan backend: on machines without a GPU, Mesa's lavapipe (Vulkan on the
//! CPU) supports the 32-bit float render targets, blending and filtering the passes need, while
//! the GL fallback (llvmpipe) does not. `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` override the choice.

use std::fmt;

/// Why no GPU context could be made. Messages name the fix.
#[derive(Debug)]
pub enum GpuError {
    /// No adapter matched.
    NoAdapter(String),
    /// `WGPU_ADAPTER_NAME` names none of the adapters there are: a driver is present, so the
    /// fix is the name, not an installation.
    NoAdapterNamed {
        /// The variable's value.
        name: String,
        /// The adapters found, as [`GpuContext::adapter_name`] names them.
        available: Vec<String>,
    },
    /// The adapter refused the device (limits or features).
    Device(String),
    /// Something else the GPU path cannot do with this input (e.g. a size over the limits).
    Unsupported(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoAdapter(why) => write!(
                f,
                "no GPU adapter found ({why}). Install a Vulkan driver; on a machine without a GPU, \
                 install Mesa's software driver: `apt-get install mesa-vulkan-drivers` (Debian/Ubuntu)"
            ),
            GpuError::NoAdapterNamed { name, available } => write!(
                f,
                "WGPU_ADAPTER_NAME={name} names none of the GPU adapters: {} (unset it, or set it \
                 to a part of one of these names)",
                available.join("; ")
            ),
            GpuError::Device(why) => write!(f, "the GPU adapter refused to create a device: {why}"),
            GpuError::Unsupported(why) => write!(f, "{why}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// Refuses an adapter that cannot run the passes (for example OpenGL's llvmpipe, which cannot
/// render to 32-bit float targets), so the user gets the fix instead of a validation panic.
fn check_capabilities(adapter: &wgpu::Adapter) -> Result<(), GpuError> {
    let info = adapter.get_info();
    let name = format!("{} / {:?}", info.name, info.backend);
    let downlevel = adapter.get_downlevel_capabilities().flags;
    let needed = wgpu::DownlevelFlags::COMPUTE_SHADERS | wgpu::DownlevelFlags::FRAGMENT_STORAGE;
    if !downlevel.contains(needed) {
        return Err(GpuError::NoAdapter(format!(
            "adapter {name} has no compute shaders or no storage buffers in fragment shaders"
        )));
    }
    for format in [
        wgpu::TextureFormat::Rgba32Float,
        wgpu::TextureFormat::R32Uint,
    ] {
        let usages = adapter.get_texture_format_features(format).allowed_usages;
        if !usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
            return Err(GpuError::NoAdapter(format!(
                "adapter {name} cannot render to {format:?} targets"
            )));
        }
    }
    Ok(())
}

/// An adapter's name and backend, as reports and messages show it.
fn describe(adapter: &wgpu::Adapter) -> String {
    let info = adapter.get_info();
    format!("{} / {:?}", info.name, info.backend)
}

/// Everything needed to create and submit GPU work.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// A context for off-screen rendering and compute.
    pub fn new_headless() -> Result<GpuContext, GpuError> {
        let explicit = std::env::var_os("WGPU_BACKEND").is_some();
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if !explicit {
            desc.backends = wgpu::Backends::VULKAN;
        }
        let instance = wgpu::Instance::new(desc);
        match Self::from_instance(instance, None) {
            Err(GpuError::NoAdapter(_)) if !explicit => {
                // No Vulkan driver: try whatever else this platform has before giving up.
                let instance =
                    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
                Self::from_instance(instance, None).map_err(|e| match e {
                    GpuError::NoAdapter(why) => {
                        GpuError::NoAdapter(format!("no Vulkan driver; the other backends: {why}"))
                    }
                    other => other,
                })
            }
            other => other,
        }
    }

    /// A context on an existing instance; pass the window's surface so the adapter can present.
    pub fn from_instance(
        instance: wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<GpuContext, GpuError> {
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(name) => {
                let wanted = name.to_lowercase();
                let adapters =
                    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
                if adapters.is_empty() {
                    // No driver on this instance's backends: the caller may try others.
                    return Err(GpuError::NoAdapter(format!(
                        "none at all, so none is named like WGPU_ADAPTER_NAME={name}"
                    )));
                }
                let available: Vec<String> = adapters.iter().map(describe).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                    .ok_or(GpuError::NoAdapterNamed { name, available })?
            }
            Err(_) => pollster::block_on(
                instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env()
                        .unwrap_or(wgpu::PowerPreference::HighPerformance),
                    compatible_surface,
                    ..Default::default()
                }),
            )
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?,
        };
        check_capabilities(&adapter)?;
        // Optional features the passes use when present: per-pass GPU timings and filtering of
        // float maps in the player's debug views.
        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_FILTERABLE;
        let required_features = adapter.features() & wanted;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("lucent device"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// The adapter's name and backend, for reports (`llvmpipe (LLVM 15.0.6, 256 bits) / Vulkan`).
    pub fn adapter_name(&self) -> String {
        describe(&self.adapter)
    }

    /// Whether GPU timestamp queries are available for per-pass timings.
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }
}

#[cfg(test)]
mod tests {
    /// The test machines have a Vulkan driver (lavapipe at least): a context must come up, with
    /// the 32-bit float render targets the passes rely on.
    #[test]
    fn headless_context_has_float_targets() {
        let ctx = crate::gpu::test_context();
        let f = ctx
            .adapter
            .get_texture_format_features(wgpu::TextureFormat::Rgba32Float);
        assert!(
            f.allowed_usages.contains(
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::STORAGE_BINDING
            ),
            "{}: Rgba32Float is not renderable and storable",
            ctx.adapter_name()
        );
    }
}
