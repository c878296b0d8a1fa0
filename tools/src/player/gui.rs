//! The player's egui side: window events in, the panel ([`super::ui`]) and the overlay laid
//! out each frame into the actions they ask for and a [`Painting`], which
//! [`super::surface::Surface::draw`] draws over the image; and the passing status message.

use super::ui::{self, Action, Info, Widgets};
use lucent_engine::gpu::context::GpuContext;
use std::time::{Duration, Instant};
use winit::event::WindowEvent;
use winit::window::Window;

/// How long a status message stays in the panel.
const STATUS_TIME: Duration = Duration::from_secs(4);

pub struct Gui {
    ctx: egui::Context,
    state: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    /// The panel's widget values, kept between frames.
    pub widgets: Widgets,
    /// A passing message (screenshot written, scene reloaded) and when it was set.
    status: Option<(String, Instant)>,
}

/// One frame's layout, to be drawn.
pub struct Painting {
    jobs: Vec<egui::ClippedPrimitive>,
    textures: egui::TexturesDelta,
    pub pixels_per_point: f32,
}

/// What the layout of one frame asks for.
pub struct Laid {
    pub actions: Vec<Action>,
    /// The left edge of the panel in physical pixels, at most the surface's width.
    pub panel_left: f32,
    pub painting: Painting,
}

impl Gui {
    pub fn new(
        window: &Window,
        ctx: &GpuContext,
        format: wgpu::TextureFormat,
        widgets: Widgets,
    ) -> Gui {
        let egui_ctx = egui::Context::default();
        let state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(ctx.device.limits().max_texture_dimension_2d as usize),
        );
        let renderer =
            egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        Gui {
            ctx: egui_ctx,
            state,
            renderer,
            widgets,
            status: None,
        }
    }

    /// Hands a window event to egui; returns whether egui used it (a key typed into a field).
    pub fn on_window_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        self.state.on_window_event(window, event).consumed
    }

    /// Shows `message` in the panel for a few seconds (and on stderr).
    pub fn set_status(&mut self, message: String) {
        eprintln!("{message}");
        self.status = Some((message, Instant::now()));
    }

    /// The status message, unless it is older than [`STATUS_TIME`] at `now`.
    pub fn status(&mut self, now: Instant) -> Option<String> {
        if self
            .status
            .as_ref()
            .is_some_and(|(_, t)| now.duration_since(*t) > STATUS_TIME)
        {
            self.status = None;
        }
        self.status.as_ref().map(|(s, _)| s.clone())
    }

    /// Lays out the panel and the overlay showing `info`, on a surface `surface_width` physical
    /// pixels wide.
    pub fn layout(&mut self, window: &Window, info: &Info, surface_width: f32) -> Laid {
        let raw_input = self.state.take_egui_input(window);
        let mut actions = Vec::new();
        let mut panel_rect = egui::Rect::NOTHING;
        let widgets = &mut self.widgets;
        let full = self.ctx.run_ui(raw_input, |ui| {
            let (a, r) = ui::panel(ui, widgets, info);
            actions = a;
            panel_rect = r;
            ui::overlay(ui, info);
        });
        self.state
            .handle_platform_output(window, full.platform_output);
        let ppp = full.pixels_per_point;
        let panel_left = if panel_rect.is_finite() {
            (panel_rect.left() * ppp).clamp(0.0, surface_width)
        } else {
            surface_width
        };
        Laid {
            actions,
            panel_left,
            painting: Painting {
                jobs: self.ctx.tessellate(full.shapes, ppp),
                textures: full.textures_delta,
                pixels_per_point: ppp,
            },
        }
    }

    /// Uploads the textures the painting adds or changes (egui insists each delta is taken).
    pub fn update_textures(&mut self, ctx: &GpuContext, painting: &mut Painting) {
        for (id, deltas) in painting.textures.set.drain() {
            for delta in deltas {
                self.renderer
                    .update_texture(&ctx.device, &ctx.queue, id, &delta);
            }
        }
    }

    /// Writes the painting's vertex buffers; returns command buffers to submit before
    /// `encoder`'s.
    pub fn update_buffers(
        &mut self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        painting: &Painting,
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Vec<wgpu::CommandBuffer> {
        self.renderer
            .update_buffers(&ctx.device, &ctx.queue, encoder, &painting.jobs, screen)
    }

    pub fn paint(
        &self,
        pass: &mut wgpu::RenderPass<'static>,
        painting: &Painting,
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        self.renderer.render(pass, &painting.jobs, screen);
    }

    /// Frees the textures the painting is done with (after its frame is submitted).
    pub fn free_textures(&mut self, mut painting: Painting) {
        for id in painting.textures.free.drain() {
            self.renderer.free_texture(&id);
        }
    }
}
