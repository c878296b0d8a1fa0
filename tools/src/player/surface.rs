//! The player's window and its wgpu surface: made with the device (the adapter must be able to
//! present to it), configured again on resize, and drawn each frame in one pass: the
//! renderer's image or debug view tone mapped into its rectangle by [`Present`], then the panel.

use super::gui::{Gui, Painting};
use anyhow::{Context, Result};
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::present::{DebugView, Params, Present};
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The colour around the image and under the panel.
const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.02,
    g: 0.02,
    b: 0.025,
    a: 1.0,
};

pub struct Surface {
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    present: Present,
}

impl Surface {
    /// Opens a window of `size` physical pixels and the device that presents to it.
    pub fn new(
        event_loop: &ActiveEventLoop,
        title: String,
        size: (u32, u32),
    ) -> Result<(Surface, GpuContext)> {
        let attributes = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::PhysicalSize::new(size.0, size.1));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .context("cannot create a window")?,
        );
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            event_loop.owned_display_handle(),
        ));
        // As in GpuContext::new_headless: Vulkan unless WGPU_BACKEND says otherwise, since
        // lavapipe (Vulkan) has the float targets the passes need and llvmpipe (GL) does not.
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN;
        }
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a GPU surface for the window")?;
        let ctx = GpuContext::from_instance(instance, Some(&surface))?;
        let inner = window.inner_size();
        let caps = surface.get_capabilities(&ctx.adapter);
        // The tone curve already encodes for the display, and egui draws in gamma space: prefer
        // a target that stores values as written. Present handles an sRGB-only surface.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the window surface offers no texture format on this adapter")?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: inner.width.max(1),
            height: inner.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&ctx.device, &config);
        let present = Present::new(&ctx.device, format);
        let surface = Surface {
            window,
            surface,
            config,
            present,
        };
        Ok((surface, ctx))
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.config.format
    }

    /// The surface's size in physical pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    pub fn resize(&mut self, ctx: &GpuContext, (width, height): (u32, u32)) {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&ctx.device, &self.config);
    }

    /// Draws one frame: `shown` (the image or a debug view, with the rectangle and tone curve
    /// in `params`), then the panel's `painting`, and presents it. egui's texture changes are
    /// applied whether or not the surface gives a frame, so none is lost.
    pub fn draw(
        &mut self,
        ctx: &GpuContext,
        shown: Option<(&DebugView, Params)>,
        gui: &mut Gui,
        mut painting: Painting,
    ) {
        gui.update_textures(ctx, &mut painting);
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&ctx.device, &self.config);
                None
            }
            _ => None,
        };
        let Some(texture) = texture else {
            gui.free_textures(painting);
            return;
        };
        let target = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("player"),
            });
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: painting.pixels_per_point,
        };
        let egui_buffers = gui.update_buffers(ctx, &mut encoder, &painting, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("player"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(CLEAR),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            if let Some((view, params)) = shown {
                self.present
                    .draw(&ctx.device, &ctx.queue, &mut pass, &view.inputs, &params);
                let (w, h) = self.size();
                pass.set_viewport(0.0, 0.0, w as f32, h as f32, 0.0, 1.0);
            }
            gui.paint(&mut pass, &painting, &screen);
        }
        ctx.queue
            .submit(egui_buffers.into_iter().chain([encoder.finish()]));
        self.window.pre_present_notify();
        ctx.queue.present(texture);
        gui.free_textures(painting);
    }
}
