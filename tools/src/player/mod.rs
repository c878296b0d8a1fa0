//! The interactive player behind `lucent play`: a winit window with a wgpu surface, the
//! real-time renderer drawing into it through the presentation pass, and an egui panel.
//!
//! Each frame reads top to bottom in [`Running::frame`]: run the systems (reload the scene file
//! if it changed), lay out the panel and apply what the user asked for, extract the frame data,
//! render one frame of accumulation, then draw the image (or a debug view) and the panel into the
//! surface. Nothing GPU-side is created per frame; the renderer restarts accumulation by itself
//! when what changes the result changes.

mod ui;

use crate::cmd::play::Args;
use anyhow::{Context, Result};
use lucent_engine::extract::extract;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::present::{self, Present, View};
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::gpu::timing::{Pass, PassStats};
use lucent_engine::systems::{self, FrameClock, Overrides, Reload, SceneWatcher};
use lucent_engine::world::{Camera, Scene};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// How often the scene file's modification time is looked at.
const WATCH_INTERVAL: Duration = Duration::from_millis(500);
/// Orbit speed in radians per pixel dragged.
const ORBIT_PER_PIXEL: f32 = 0.006;
/// How long a status message stays in the panel.
const STATUS_TIME: Duration = Duration::from_secs(4);

/// Runs the player until the window closes.
pub fn run(event_loop: EventLoop<()>, scene: Scene, args: Args) -> Result<()> {
    let mut app = App {
        args,
        scene: Some(scene),
        running: None,
        error: None,
    };
    event_loop.set_control_flow(ControlFlow::Poll);
    event_loop
        .run_app(&mut app)
        .context("the window system's event loop failed")?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    args: Args,
    /// The loaded scene until the window exists.
    scene: Option<Scene>,
    running: Option<Running>,
    /// What stopped the player, reported after the event loop ends.
    error: Option<anyhow::Error>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        let Some(scene) = self.scene.take() else {
            return;
        };
        match Running::new(event_loop, scene, &self.args) {
            Ok(r) => self.running = Some(r),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(r) = self.running.as_mut() else {
            return;
        };
        match r.event(event, &self.args) {
            Ok(true) => {}
            Ok(false) => event_loop.exit(),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        // Progressive refinement: keep drawing frames while the window is open.
        if let Some(r) = &self.running {
            r.window.request_redraw();
        }
    }
}

/// Mouse state for the orbit camera.
#[derive(Default)]
struct Mouse {
    dragging: bool,
    last: Option<(f64, f64)>,
}

struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: GpuContext,
    renderer: Renderer,
    present: Present,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    scene: Scene,
    scene_label: String,
    /// The camera as the file gives it, for "reset camera".
    file_camera: Camera,
    watcher: SceneWatcher,
    overrides: Overrides,
    widgets: ui::Widgets,
    clock: FrameClock,
    mouse: Mouse,
    /// The image rectangle in physical pixels (x, y, w, h), from the last layout.
    view_rect: [f32; 4],
    /// Left edge of the panel in physical pixels, from the last layout: presses left of it
    /// orbit. (egui's own "pointer over egui" lags a frame behind, which on a CPU driver can be
    /// seconds, so a press right after moving the mouse would be misjudged.)
    panel_left: f32,
    /// The last render error (for example a map size over the adapter's limits).
    render_error: Option<String>,
    status: Option<(String, Instant)>,
    screenshot_dir: PathBuf,
    screenshot_due: Option<u32>,
    exit_after: Option<u64>,
    /// When the first frame was drawn (for the frame-time summary of scripted runs).
    first_frame: Option<Instant>,
    /// Per-pass GPU milliseconds since timings were turned on.
    pass_stats: PassStats,
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, mut scene: Scene, args: &Args) -> Result<Running> {
        let overrides = args.settings.overrides();
        overrides.apply(&mut scene);
        let (w, h) = scene.settings.size;
        let panel_px = ui::PANEL_WIDTH as u32 + 16;
        let attributes = Window::default_attributes()
            .with_title(format!("Lucent: {}", args.scene.display()))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                (w + panel_px).max(640),
                h.max(560),
            ));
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
        let size = window.inner_size();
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
            width: size.width.max(1),
            height: size.height.max(1),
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
        let renderer = Renderer::new(&ctx, &scene)?;
        let present = Present::new(&ctx.device, format);
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(ctx.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        let s = &scene.settings;
        let widgets = ui::Widgets {
            samples: s.samples,
            directions: args
                .settings
                .directions
                .unwrap_or_else(|| first_direction_count(&scene)),
            radiance_size: s.radiance_size,
            exposure: s.exposure,
            model: s.model,
            view: args.view,
            timings: args.timings,
        };
        let file_camera = file_camera(&scene);
        eprintln!(
            "lucent play: {} on {}",
            args.scene.display(),
            ctx.adapter_name()
        );
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        let mut running = Running {
            window,
            surface,
            config,
            ctx,
            renderer,
            present,
            egui_ctx,
            egui_state,
            egui_renderer,
            scene_label: args.scene.display().to_string(),
            file_camera,
            watcher: SceneWatcher::new(&args.scene, WATCH_INTERVAL),
            scene,
            overrides,
            widgets,
            clock: FrameClock::default(),
            mouse: Mouse::default(),
            view_rect: [0.0; 4],
            panel_left: f32::MAX,
            render_error: None,
            status: None,
            screenshot_dir: args.screenshot_dir.clone(),
            screenshot_due: args.screenshot_at,
            exit_after: args.exit_after,
            first_frame: None,
            pass_stats: PassStats::default(),
        };
        if args.timings {
            running.set_timings(true);
        }
        Ok(running)
    }

    /// Handles one window event; `Ok(false)` asks to quit.
    fn event(&mut self, event: WindowEvent, args: &Args) -> Result<bool> {
        let response = self.egui_state.on_window_event(&self.window, &event);
        match event {
            WindowEvent::CloseRequested => return Ok(false),
            WindowEvent::Resized(size) => {
                self.config.width = size.width.max(1);
                self.config.height = size.height.max(1);
                self.surface.configure(&self.ctx.device, &self.config);
            }
            WindowEvent::RedrawRequested => return self.frame(args),
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                let in_image = self
                    .mouse
                    .last
                    .is_some_and(|(x, _)| (x as f32) < self.panel_left);
                self.mouse.dragging = state == ElementState::Pressed && in_image;
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (self.mouse.dragging, self.mouse.last) {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    // The scene follows the pointer, as if grabbed: dragging right turns it
                    // right (the eye moves left), dragging up tilts its front up (the eye
                    // goes down).
                    systems::orbit_camera(
                        &mut self.scene,
                        -dx * ORBIT_PER_PIXEL,
                        dy * ORBIT_PER_PIXEL,
                    );
                }
                self.mouse.last = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. }
                if self
                    .mouse
                    .last
                    .is_some_and(|(x, _)| (x as f32) < self.panel_left) =>
            {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                systems::zoom_camera(&mut self.scene, systems::scroll_zoom_factor(lines));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !response.consumed =>
            {
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) => return Ok(false),
                    Key::Named(NamedKey::F12) => self.screenshot(),
                    Key::Character(c) => match c {
                        "s" | "S" => self.screenshot(),
                        "r" | "R" => *self.scene.camera_mut() = self.file_camera,
                        "q" | "Q" => return Ok(false),
                        digit => {
                            if let Some(i) = digit.parse::<usize>().ok().filter(|&d| d >= 1) {
                                self.toggle_light(i - 1);
                            }
                        }
                    },
                    _ => {}
                }
            }
            _ => {}
        }
        Ok(true)
    }

    fn toggle_light(&mut self, index: usize) {
        if let Some(l) = systems::lights(&self.scene).get(index) {
            systems::set_light_enabled(&mut self.scene, index, !l.enabled);
        }
    }

    fn set_timings(&mut self, on: bool) {
        if !self.renderer.set_timing(&self.ctx, on) && on {
            self.widgets.timings = false;
            self.set_status("this adapter has no GPU timestamp queries".into());
        }
    }

    fn set_status(&mut self, message: String) {
        eprintln!("{message}");
        self.status = Some((message, Instant::now()));
    }

    /// Writes the current image, tone mapped, as a PNG that does not exist yet (atomically).
    fn screenshot(&mut self) {
        let hdr = self.renderer.read_hdr(&self.ctx);
        if hdr.width == 0 {
            self.set_status("no frame rendered yet: nothing to save".into());
            return;
        }
        let s = &self.scene.settings;
        let ldr = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
        let stem = self
            .watcher
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        let path = next_free_path(&self.screenshot_dir, &stem);
        let message = match lucent_formats::image::write_png(&path, &ldr) {
            Ok(()) => format!(
                "screenshot: {} ({} frames accumulated)",
                path.display(),
                self.renderer.accumulated_frames()
            ),
            Err(e) => format!("screenshot failed: {e}"),
        };
        self.set_status(message);
    }

    fn apply(&mut self, action: ui::Action) {
        let o = &mut self.overrides;
        match action {
            ui::Action::Samples(n) => o.samples = Some(n),
            ui::Action::Directions(k) => o.directions = Some(k),
            ui::Action::RadianceSize(w) => o.radiance_size = Some(w),
            ui::Action::Exposure(e) => o.exposure = Some(e),
            ui::Action::Model(m) => o.model = Some(m),
            ui::Action::Light(i, on) => {
                systems::set_light_enabled(&mut self.scene, i, on);
                return;
            }
            ui::Action::View(_) => return,
            ui::Action::Timings(on) => {
                self.set_timings(on);
                return;
            }
            ui::Action::Screenshot => {
                self.screenshot();
                return;
            }
            ui::Action::ResetCamera => {
                *self.scene.camera_mut() = self.file_camera;
                return;
            }
        }
        // Only the setting that changed is written: re-applying K would rebuild nothing, but
        // there is no reason to touch the world for it.
        let single = match action {
            ui::Action::Samples(n) => Overrides {
                samples: Some(n),
                ..Default::default()
            },
            ui::Action::Directions(k) => Overrides {
                directions: Some(k),
                ..Default::default()
            },
            ui::Action::RadianceSize(w) => Overrides {
                radiance_size: Some(w),
                ..Default::default()
            },
            ui::Action::Exposure(e) => Overrides {
                exposure: Some(e),
                ..Default::default()
            },
            ui::Action::Model(m) => Overrides {
                model: Some(m),
                ..Default::default()
            },
            _ => Overrides::default(),
        };
        single.apply(&mut self.scene);
    }

    /// One frame, top to bottom. `Ok(false)` asks to quit.
    fn frame(&mut self, args: &Args) -> Result<bool> {
        let now = Instant::now();

        // Systems.
        match systems::reload_if_changed(&mut self.watcher, &mut self.scene, &self.overrides, now) {
            Reload::Unchanged => {}
            Reload::Reloaded => {
                // Meshes may have changed: upload them again with a fresh renderer.
                self.renderer = Renderer::new(&self.ctx, &self.scene)?;
                if self.widgets.timings {
                    self.set_timings(true);
                }
                self.file_camera = file_camera(&self.scene);
                self.render_error = None;
                self.set_status(format!("reloaded {}", args.scene.display()));
            }
            Reload::Failed(e) => eprintln!("reload failed, keeping the last good scene: {e}"),
        }
        if self
            .status
            .as_ref()
            .is_some_and(|(_, t)| now.duration_since(*t) > STATUS_TIME)
        {
            self.status = None;
        }

        // UI layout and the actions it asks for.
        let raw_input = self.egui_state.take_egui_input(&self.window);
        let lights = systems::lights(&self.scene);
        let targets_layout = self.renderer.targets().map(|t| t.layout);
        let memory_mib = self.renderer.memory().total() as f64 / (1024.0 * 1024.0);
        let error = self
            .render_error
            .clone()
            .or_else(|| self.watcher.error.clone());
        let status = self.status.as_ref().map(|(s, _)| s.clone());
        let adapter = self.ctx.adapter_name();
        let coverage = self.renderer.coverage(&self.ctx, false);
        let info = ui::Info {
            scene: &self.scene_label,
            adapter: &adapter,
            frame_time: self.clock.smoothed,
            accumulated: self.renderer.accumulated_frames(),
            render_size: self.scene.settings.size,
            lights: &lights,
            light_maps: targets_layout.map_or(0, |l| l.light_layers),
            radiance_layers: targets_layout.map_or(0, |l| l.layers),
            memory_mib,
            error: error.as_deref(),
            warnings: &self.scene.warnings,
            status: status.as_deref(),
            pass_ms: self.renderer.last_timings().map(|t| t.ms),
            coverage,
        };
        let mut actions = Vec::new();
        let mut panel_rect = egui::Rect::NOTHING;
        let widgets = &mut self.widgets;
        let full = self.egui_ctx.run_ui(raw_input, |ui| {
            let (a, r) = ui::panel(ui, widgets, &info);
            actions = a;
            panel_rect = r;
            overlay(ui, &info);
        });
        self.egui_state
            .handle_platform_output(&self.window, full.platform_output);
        for a in actions {
            self.apply(a);
        }
        let ppp = full.pixels_per_point;
        let (sw, sh) = (self.config.width as f32, self.config.height as f32);
        let image_right = if panel_rect.is_finite() {
            (panel_rect.left() * ppp).clamp(0.0, sw)
        } else {
            sw
        };
        self.panel_left = image_right;

        // Render one frame of accumulation.
        let frame = extract(&self.scene);
        match self.renderer.render_frame(&self.ctx, &frame) {
            Ok(()) => self.render_error = None,
            Err(e) => self.render_error = Some(e.to_string()),
        }

        // Draw into the window. egui's texture changes are applied whether or not the surface
        // gives a frame, so none is lost.
        let mut textures = full.textures_delta;
        for (id, deltas) in textures.set.drain() {
            for delta in deltas {
                self.egui_renderer
                    .update_texture(&self.ctx.device, &self.ctx.queue, id, &delta);
            }
        }
        let freed: Vec<egui::TextureId> = textures.free.drain().collect();
        let jobs = self.egui_ctx.tessellate(full.shapes, ppp);
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.ctx.device, &self.config);
                None
            }
            _ => None,
        };
        let Some(surface_texture) = surface_texture else {
            for id in &freed {
                self.egui_renderer.free_texture(id);
            }
            return Ok(true);
        };
        let target = surface_texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: ppp,
        };
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("player"),
            });
        let egui_buffers = self.egui_renderer.update_buffers(
            &self.ctx.device,
            &self.ctx.queue,
            &mut encoder,
            &jobs,
            &screen,
        );
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("player"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 0.02,
                                g: 0.02,
                                b: 0.025,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            if let Some(t) = self.renderer.targets() {
                let l = &t.layout;
                let inputs = present::Inputs {
                    hdr: t.hdr_view.clone(),
                    hdr_size: l.size,
                    lightmap_position: t.lightmap_position.all.clone(),
                    lightmap_normal: t.lightmap_normal.all.clone(),
                    light_size: l.light_size,
                    geometry: t.geometry.all.clone(),
                    accum: t.accum.clone(),
                    radiance_size: l.radiance_size,
                };
                let view = clamp_view(self.widgets.view, l.light_layers, l.layers);
                let source = match view {
                    View::Final => l.size,
                    View::LightMap(_) => (l.light_size, l.light_size),
                    View::RadianceMap(_) => (l.radiance_size, l.radiance_size),
                };
                self.view_rect = present::fit_rect([0.0, 0.0, image_right, sh], source);
                let s = &self.scene.settings;
                let params = present::Params {
                    view,
                    exposure: s.exposure,
                    tone_map: s.tone_map,
                    rect: self.view_rect,
                };
                self.present.draw(
                    &self.ctx.device,
                    &self.ctx.queue,
                    &mut pass,
                    &inputs,
                    &params,
                );
                pass.set_viewport(0.0, 0.0, sw, sh, 0.0, 1.0);
            }
            self.egui_renderer.render(&mut pass, &jobs, &screen);
        }
        self.ctx
            .queue
            .submit(egui_buffers.into_iter().chain([encoder.finish()]));
        self.window.pre_present_notify();
        self.ctx.queue.present(surface_texture);
        for id in &freed {
            self.egui_renderer.free_texture(id);
        }

        self.clock.tick(Instant::now());
        if let Some(t) = self.renderer.last_timings() {
            self.pass_stats.add(&t);
        }
        if let Some(due) = self.screenshot_due
            && self.renderer.accumulated_frames() >= due
        {
            self.screenshot_due = None;
            self.screenshot();
        }
        let first = *self.first_frame.get_or_insert_with(Instant::now);
        let keep_going = self.exit_after.is_none_or(|n| self.clock.frames < n);
        if !keep_going {
            let frames = self.clock.frames.saturating_sub(1).max(1);
            eprintln!(
                "{} frames in the window, {:.1} ms per frame after the first (smoothed {:.1} ms), {} accumulated",
                self.clock.frames,
                first.elapsed().as_secs_f64() * 1e3 / frames as f64,
                self.clock.smoothed * 1e3,
                self.renderer.accumulated_frames()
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
        Ok(keep_going)
    }
}

/// The camera the scene file states (the world's camera may have been moved).
fn file_camera(scene: &Scene) -> Camera {
    let c = &scene.file.scene.camera;
    Camera {
        eye: c.eye.into(),
        target: c.target.into(),
        up: c.up.into(),
        fov_y_deg: c.fov_y_deg,
    }
}

/// Frame time and accumulated frames over the image's top-left corner.
fn overlay(ui: &mut egui::Ui, info: &ui::Info) {
    egui::Area::new(egui::Id::unique("lucent overlay"))
        .fixed_pos(egui::pos2(8.0, 8.0))
        .interactable(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::new()
                .fill(egui::Color32::from_black_alpha(150))
                .inner_margin(4.0)
                .show(ui, |ui| {
                    let text = egui::RichText::new(format!(
                        "{:.1} ms  {} frames",
                        info.frame_time * 1e3,
                        info.accumulated
                    ))
                    .color(egui::Color32::WHITE);
                    ui.add(egui::Label::new(text).wrap_mode(egui::TextWrapMode::Extend));
                });
        });
}

/// The view, with layer indices kept inside what the renderer holds.
fn clamp_view(view: View, light_maps: u32, layers: u32) -> View {
    match view {
        View::LightMap(l) if light_maps > 0 => View::LightMap(l.min(light_maps - 1)),
        View::RadianceMap(l) if layers > 0 => View::RadianceMap(l.min(layers - 1)),
        _ => View::Final,
    }
}

/// The K of the first translucent object (the panel's starting value).
fn first_direction_count(scene: &Scene) -> u32 {
    scene
        .world
        .query::<&lucent_engine::world::RadianceDirections>()
        .iter()
        .next()
        .map_or(16, |d| d.0.len() as u32)
}

/// `<dir>/<stem>-NNNN.png` with the first number not taken.
fn next_free_path(dir: &Path, stem: &str) -> PathBuf {
    (1u32..)
        .map(|i| dir.join(format!("{stem}-{i:04}.png")))
        .find(|p| !p.exists())
        .expect("some screenshot number is free")
}
