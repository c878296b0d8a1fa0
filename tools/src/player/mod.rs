//! The interactive player behind `lucent play`: a winit window with a wgpu surface
//! ([`surface`]), the real-time renderer drawing into it through the presentation pass, an egui
//! panel ([`gui`], [`ui`]), orbit and keys ([`input`]), screenshots and scripted runs
//! ([`script`]), and the clock of a glTF scene's animations ([`playback`]).
//!
//! Each frame reads top to bottom in [`Running::frame`]: run the systems (reload the scene file
//! if it changed), lay out the panel and apply what the user asked for, pose the animations at
//! the clock's time, extract the frame data,
//! render one frame of accumulation, then draw the image (or a debug view) and the panel into the
//! surface. Nothing GPU-side is created per frame; the renderer restarts accumulation by itself
//! when what changes the result changes.
//!
//! The player takes its [`Options`] from whoever starts it (`lucent play` builds them from its
//! arguments); it knows nothing of the command line.

mod gui;
mod input;
mod playback;
mod script;
mod surface;
mod ui;

use anyhow::{Context, Result};
use gui::Gui;
use input::{Command, Input};
use lucent_engine::extract::extract;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::present::{self, Params, View};
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::systems::{self, FrameClock, Overrides, Reload, SceneWatcher};
use lucent_engine::world::{Camera, Scene};
use playback::{Followed, Playback};
use script::Script;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use surface::Surface;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

/// How often the scene file's modification time is looked at.
const WATCH_INTERVAL: Duration = Duration::from_millis(500);

/// What the player shows and how a scripted run goes.
#[derive(Debug, Clone)]
pub struct Options {
    /// The scene file, watched for changes: saving it reloads the scene.
    pub scene: PathBuf,
    /// Settings over the scene file's: already applied to the scene [`run`] is given, applied
    /// again after every reload; the panel's changes join them.
    pub overrides: Overrides,
    /// What the window shows first (the panel switches views too).
    pub view: View,
    /// Folder screenshots go into; files are never overwritten.
    pub screenshot_dir: PathBuf,
    /// Write a screenshot once this many frames are accumulated.
    pub screenshot_at: Option<u32>,
    /// Start with per-pass GPU timings on (each frame then waits for the GPU).
    pub timings: bool,
    /// Quit after this many rendered frames, printing the frame and pass times.
    pub exit_after: Option<u64>,
}

/// Runs the player until the window closes on `scene`, loaded from `options.scene` with
/// `options.overrides` applied (by the caller, so that a bad scene or flag fails before a
/// window opens).
pub fn run(event_loop: EventLoop<()>, scene: Scene, options: Options) -> Result<()> {
    let mut app = App {
        options,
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
    options: Options,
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
        match Running::new(event_loop, scene, &self.options) {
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
        match r.event(&event) {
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
            r.surface.window.request_redraw();
        }
    }
}

/// The scene file: watched for changes, its name and its camera (for "reset camera").
struct SceneFile {
    watcher: SceneWatcher,
    label: String,
    camera: Camera,
}

struct Running {
    surface: Surface,
    ctx: GpuContext,
    renderer: Renderer,
    gui: Gui,
    input: Input,
    scene: Scene,
    file: SceneFile,
    overrides: Overrides,
    clock: FrameClock,
    script: Script,
    /// The clock of the scene's animations, if it has any.
    playback: Option<Playback>,
    /// The last render error (for example a map size over the adapter's limits).
    render_error: Option<String>,
}

impl Running {
    /// Opens the window on `scene`, which has `options.overrides` applied.
    fn new(event_loop: &ActiveEventLoop, scene: Scene, options: &Options) -> Result<Running> {
        let (w, h) = scene.settings.size;
        let panel_px = ui::PANEL_WIDTH as u32 + 16;
        let (surface, ctx) = Surface::new(
            event_loop,
            format!("Lucent: {}", options.scene.display()),
            ((w + panel_px).max(640), h.max(560)),
        )?;
        let renderer = Renderer::new(&ctx, &scene)?;
        let s = &scene.settings;
        let widgets = ui::Widgets {
            samples: s.samples,
            directions: options
                .overrides
                .directions
                .unwrap_or_else(|| first_direction_count(&scene)),
            radiance_size: s.radiance_size,
            exposure: s.exposure,
            model: s.model(),
            view: options.view,
            timings: options.timings,
            animation: None,
        };
        let gui = Gui::new(&surface.window, &ctx, surface.format(), widgets);
        eprintln!(
            "lucent play: {} on {}",
            options.scene.display(),
            ctx.adapter_name()
        );
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        let playback = Playback::new(&scene);
        let file = SceneFile {
            watcher: SceneWatcher::new(&options.scene, WATCH_INTERVAL),
            label: options.scene.display().to_string(),
            camera: file_camera(&scene),
        };
        let mut running = Running {
            surface,
            ctx,
            renderer,
            gui,
            input: Input::default(),
            scene,
            file,
            overrides: options.overrides.clone(),
            clock: FrameClock::default(),
            script: Script::new(options),
            playback,
            render_error: None,
        };
        if options.timings {
            running.set_timings(true);
        }
        Ok(running)
    }

    /// Handles one window event; `Ok(false)` asks to quit.
    fn event(&mut self, event: &WindowEvent) -> Result<bool> {
        let consumed = self.gui.on_window_event(&self.surface.window, event);
        match event {
            WindowEvent::CloseRequested => return Ok(false),
            WindowEvent::Resized(size) => self.surface.resize(&self.ctx, (size.width, size.height)),
            WindowEvent::RedrawRequested => return self.frame(),
            _ => match self.input.event(event, consumed, &mut self.scene) {
                Some(Command::Quit) => return Ok(false),
                Some(Command::Screenshot) => self.screenshot(),
                Some(Command::ResetCamera) => *self.scene.camera_mut() = self.file.camera,
                Some(Command::ToggleLight(i)) => self.toggle_light(i),
                Some(Command::TogglePlay) => {
                    if let Some(p) = &mut self.playback {
                        p.set_playing(!p.playing);
                    }
                }
                None => {}
            },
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
            self.gui.widgets.timings = false;
            self.gui
                .set_status("this adapter has no GPU timestamp queries".into());
        }
    }

    fn screenshot(&mut self) {
        let stem = self
            .file
            .watcher
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        let message = self
            .script
            .screenshot(&self.ctx, &self.renderer, &self.scene, &stem);
        self.gui.set_status(message);
    }

    fn apply(&mut self, action: ui::Action) {
        let changed = match action {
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
                *self.scene.camera_mut() = self.file.camera;
                return;
            }
            ui::Action::Play(on) => {
                if let Some(p) = &mut self.playback {
                    p.set_playing(on);
                }
                return;
            }
            ui::Action::Scrub(t) => {
                if let Some(p) = &mut self.playback {
                    p.scrub(t);
                }
                return;
            }
        };
        // Only the setting that changed is written: re-applying K would rebuild nothing, but
        // there is no reason to touch the world for it.
        match changed.apply(&mut self.scene) {
            Ok(()) => self.overrides.merge(changed),
            Err(e) => {
                // Only a model can be refused; the panel goes back to the one in use.
                self.gui.widgets.model = self.scene.settings.model();
                self.gui.set_status(e.to_string());
            }
        }
    }

    /// One frame, top to bottom. `Ok(false)` asks to quit.
    fn frame(&mut self) -> Result<bool> {
        self.reload()?;
        self.gui.widgets.animation = self.playback.as_ref().map(Playback::widgets);
        let laid = self.layout_panel();
        self.input.panel_left = laid.panel_left;
        for a in laid.actions {
            self.apply(a);
        }
        self.follow_animation()?;
        match self.renderer.render_frame(&self.ctx, &extract(&self.scene)) {
            Ok(()) => self.render_error = None,
            Err(e) => self.render_error = Some(e.to_string()),
        }
        let shown = self.renderer.debug_view(self.gui.widgets.view);
        let (_, height) = self.surface.size();
        let area = [0.0, 0.0, laid.panel_left, height as f32];
        let s = &self.scene.settings;
        let shown = shown.as_ref().map(|d| {
            let params = Params {
                view: d.view,
                exposure: s.exposure,
                tone_map: s.tone_map,
                rect: present::fit_rect(area, d.source),
            };
            (d, params)
        });
        self.surface
            .draw(&self.ctx, shown, &mut self.gui, laid.painting);
        self.clock.tick(Instant::now());
        if self.script.screenshot_due(&self.renderer) {
            self.screenshot();
        }
        Ok(self.script.keep_going(&self.renderer, &self.clock))
    }

    /// Moves the animation clock on and poses the scene at its time; a pose that needs the
    /// scene loaded anew gets a fresh renderer.
    fn follow_animation(&mut self) -> Result<()> {
        let Some(playback) = &mut self.playback else {
            return Ok(());
        };
        playback.advance(Instant::now());
        match playback.follow(&mut self.scene, &self.file.watcher.path, &self.overrides) {
            Ok(Followed::InPlace) => {}
            Ok(Followed::Loaded(scene)) => {
                self.scene = *scene;
                self.renderer = Renderer::new(&self.ctx, &self.scene)?;
                if self.gui.widgets.timings {
                    self.set_timings(true);
                }
            }
            Err(e) => {
                playback.set_playing(false);
                self.render_error = Some(format!("{e:#}"));
            }
        }
        Ok(())
    }

    /// Reloads the scene file if it changed; a file that does not load keeps the last good
    /// scene.
    fn reload(&mut self) -> Result<()> {
        match systems::reload_if_changed(
            &mut self.file.watcher,
            &mut self.scene,
            &self.overrides,
            Instant::now(),
        ) {
            Reload::Unchanged => {}
            Reload::Reloaded => {
                // Meshes may have changed: upload them again with a fresh renderer.
                self.renderer = Renderer::new(&self.ctx, &self.scene)?;
                if self.gui.widgets.timings {
                    self.set_timings(true);
                }
                self.file.camera = file_camera(&self.scene);
                self.playback = Playback::new(&self.scene).map(|mut fresh| {
                    if let Some(old) = &self.playback {
                        fresh.scrub(old.seconds);
                        fresh.set_playing(old.playing);
                    }
                    fresh
                });
                self.render_error = None;
                self.gui.set_status(format!("reloaded {}", self.file.label));
            }
            Reload::Failed(e) => eprintln!("reload failed, keeping the last good scene: {e}"),
        }
        Ok(())
    }

    /// Lays out the panel and overlay over what the last frame left.
    fn layout_panel(&mut self) -> gui::Laid {
        let lights = systems::lights(&self.scene);
        let shown = self.renderer.debug_view(self.gui.widgets.view);
        let error = self
            .render_error
            .clone()
            .or_else(|| self.file.watcher.error.clone());
        let status = self.gui.status(Instant::now());
        let adapter = self.ctx.adapter_name();
        let info = ui::Info {
            scene: &self.file.label,
            adapter: &adapter,
            frame_time: self.clock.smoothed,
            accumulated: self.renderer.accumulated_frames(),
            render_size: self.scene.settings.size,
            lights: &lights,
            light_maps: shown.as_ref().map_or(0, |d| d.light_maps),
            radiance_layers: shown.as_ref().map_or(0, |d| d.radiance_layers),
            memory_mib: self.renderer.memory().total() as f64 / (1024.0 * 1024.0),
            error: error.as_deref(),
            warnings: &self.scene.warnings,
            status: status.as_deref(),
            pass_ms: self.renderer.last_timings().map(|t| t.ms),
            coverage: self.renderer.coverage(&self.ctx, false),
        };
        let (width, _) = self.surface.size();
        self.gui.layout(&self.surface.window, &info, width as f32)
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

/// The K of the first translucent object (the panel's starting value).
fn first_direction_count(scene: &Scene) -> u32 {
    lucent_engine::extract::extract(scene)
        .objects
        .iter()
        .find_map(|o| match &o.kind {
            lucent_engine::extract::ObjectKind::Translucent { directions, .. } => {
                Some(directions.len() as u32)
            }
            lucent_engine::extract::ObjectKind::Opaque(_) => None,
        })
        .unwrap_or(16)
}
