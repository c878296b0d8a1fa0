//! The player's control panel and overlay (egui): what they show and which [`Action`]s the
//! widgets ask for. They only read [`Info`] and edit their own widget values; the player
//! applies the actions.

use lucent_engine::gpu::present::View;
use lucent_engine::gpu::timing::PerPass;
use lucent_engine::systems::{LightInfo, LightKind};
use lucent_formats::scene::BssrdfModel;

/// Width of the panel in points.
pub const PANEL_WIDTH: f32 = 270.0;

/// Radiance-map sizes offered (W_s).
const RADIANCE_SIZES: [u32; 5] = [64, 128, 256, 512, 1024];

/// Something the user asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Samples(u32),
    Directions(u32),
    RadianceSize(u32),
    Exposure(f32),
    Model(BssrdfModel),
    Light(usize, bool),
    View(View),
    /// Per-pass GPU timings on or off.
    Timings(bool),
    Screenshot,
    ResetCamera,
    /// Play or pause the scene's animations.
    Play(bool),
    /// Show the animations at this time, in seconds.
    Scrub(f32),
}

/// The widgets' current values (kept between frames, so sliders can be dragged).
#[derive(Debug, Clone)]
pub struct Widgets {
    pub samples: u32,
    pub directions: u32,
    pub radiance_size: u32,
    pub exposure: f32,
    pub model: BssrdfModel,
    pub view: View,
    pub timings: bool,
    /// The animation controls, for a scene with animations.
    pub animation: Option<AnimationWidgets>,
}

/// The animation controls: playing or paused, the time shown, and the animations' length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationWidgets {
    pub playing: bool,
    pub seconds: f32,
    pub duration: f32,
}

/// What the panel displays.
pub struct Info<'a> {
    pub scene: &'a str,
    pub adapter: &'a str,
    /// Smoothed frame time in seconds.
    pub frame_time: f64,
    pub accumulated: u32,
    pub render_size: (u32, u32),
    pub lights: &'a [LightInfo],
    /// Light maps and radiance-map layers the renderer holds (0 before the first frame).
    pub light_maps: u32,
    pub radiance_layers: u32,
    pub memory_mib: f64,
    /// The last failed reload or render, shown in red.
    pub error: Option<&'a str>,
    pub warnings: &'a [String],
    /// A passing message (screenshot written, scene reloaded).
    pub status: Option<&'a str>,
    /// GPU time per pass group of the last frame, when timings are on.
    pub pass_ms: Option<PerPass<Option<f64>>>,
    /// Pixel coverage of a recent frame (holes), once counts have come back.
    pub coverage: Option<lucent_engine::gpu::coverage::Coverage>,
}

fn kind_name(kind: LightKind) -> &'static str {
    match kind {
        LightKind::Directional => "directional",
        LightKind::Point => "point",
        LightKind::Environment => "environment",
    }
}

/// Draws the panel into `ui`; returns the actions and the panel's rectangle in points.
pub fn panel(ui: &mut egui::Ui, w: &mut Widgets, info: &Info) -> (Vec<Action>, egui::Rect) {
    let mut actions = Vec::new();
    let response = egui::Panel::right("controls")
        .resizable(false)
        .exact_size(PANEL_WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                contents(ui, w, info, &mut actions);
            });
        });
    (actions, response.response.rect)
}

fn contents(ui: &mut egui::Ui, w: &mut Widgets, info: &Info, actions: &mut Vec<Action>) {
    ui.heading("Lucent");
    ui.label(info.scene);
    ui.small(info.adapter);
    ui.separator();
    let ms = info.frame_time * 1e3;
    let fps = if info.frame_time > 0.0 {
        1.0 / info.frame_time
    } else {
        0.0
    };
    ui.monospace(format!("frame    {ms:8.1} ms ({fps:.1} fps)"));
    ui.monospace(format!("frames   {:8} accumulated", info.accumulated));
    ui.monospace(format!(
        "image    {:>8} x {}",
        info.render_size.0, info.render_size.1
    ));
    ui.monospace(format!("GPU      {:8.1} MiB", info.memory_mib));
    if let Some(c) = info.coverage {
        ui.monospace(format!(
            "holes    {:8.3} % (camera layer {:.2} %)",
            100.0 * c.uncovered_fraction(),
            100.0 * c.camera_only_fraction()
        ));
    }
    if ui
        .checkbox(&mut w.timings, "GPU pass timings (waits for the GPU)")
        .changed()
    {
        actions.push(Action::Timings(w.timings));
    }
    if let Some(ms) = info.pass_ms {
        for (pass, t) in ms.iter() {
            let t = t.map_or("       -".to_string(), |t| format!("{t:8.1}"));
            ui.monospace(format!("  {:<18}{t} ms", pass.name()));
        }
    }
    if let Some(e) = info.error {
        ui.separator();
        ui.colored_label(egui::Color32::from_rgb(255, 110, 100), e);
        ui.small("(showing the last scene that loaded)");
    }
    if let Some(s) = info.status {
        ui.colored_label(egui::Color32::from_rgb(140, 220, 140), s);
    }
    ui.separator();

    let mut samples = w.samples;
    if ui
        .add(
            egui::Slider::new(&mut samples, 1..=256)
                .logarithmic(true)
                .text("N samples"),
        )
        .changed()
    {
        w.samples = samples;
        actions.push(Action::Samples(samples));
    }
    // K and W_s rebuild the radiance maps: apply when the drag ends, not on every step.
    let k = ui.add(egui::Slider::new(&mut w.directions, 1..=64).text("K directions"));
    if k.drag_stopped() || (k.changed() && !k.dragged()) {
        actions.push(Action::Directions(w.directions));
    }
    egui::ComboBox::from_label("W_s radiance map")
        .selected_text(format!("{0} x {0}", w.radiance_size))
        .show_ui(ui, |ui| {
            for s in RADIANCE_SIZES {
                if ui
                    .selectable_value(&mut w.radiance_size, s, format!("{s} x {s}"))
                    .changed()
                {
                    actions.push(Action::RadianceSize(s));
                }
            }
        });
    if ui
        .add(
            egui::Slider::new(&mut w.exposure, 0.01..=100.0)
                .logarithmic(true)
                .text("exposure"),
        )
        .changed()
    {
        actions.push(Action::Exposure(w.exposure));
    }
    ui.horizontal(|ui| {
        ui.label("BSSRDF");
        for (m, name) in [
            (BssrdfModel::Directional, "directional"),
            (BssrdfModel::Standard, "standard"),
            (BssrdfModel::Tabulated, "tabulated"),
        ] {
            if ui.selectable_value(&mut w.model, m, name).changed() {
                actions.push(Action::Model(m));
            }
        }
    });
    ui.separator();

    if let Some(a) = &mut w.animation {
        ui.label("Animation");
        ui.horizontal(|ui| {
            let label = if a.playing {
                "Pause (space)"
            } else {
                "Play (space)"
            };
            if ui.button(label).clicked() {
                a.playing = !a.playing;
                actions.push(Action::Play(a.playing));
            }
            ui.monospace(format!("{:7.3} / {:.3} s", a.seconds, a.duration));
        });
        if ui
            .add(egui::Slider::new(&mut a.seconds, 0.0..=a.duration).text("time (s)"))
            .changed()
        {
            actions.push(Action::Scrub(a.seconds));
        }
        ui.separator();
    }

    ui.label("Lights");
    for (i, l) in info.lights.iter().enumerate() {
        let mut on = l.enabled;
        let label = format!("{}: {}", i + 1, kind_name(l.kind));
        if ui.checkbox(&mut on, label).changed() {
            actions.push(Action::Light(i, on));
        }
    }
    ui.separator();

    ui.label("View");
    let before = w.view;
    ui.radio_value(&mut w.view, View::Final, "final image");
    let mut light = match w.view {
        View::LightMap(l) => Some(l),
        _ => None,
    };
    ui.add_enabled_ui(info.light_maps > 0, |ui| {
        if ui.radio(light.is_some(), "light map (normals)").clicked() {
            light = Some(0);
            w.view = View::LightMap(0);
        }
        if let Some(mut l) = light
            && info.light_maps > 1
            && ui
                .add(egui::Slider::new(&mut l, 0..=info.light_maps - 1).text("light map"))
                .changed()
        {
            w.view = View::LightMap(l);
        }
    });
    let mut layer = match w.view {
        View::RadianceMap(l) => Some(l),
        _ => None,
    };
    ui.add_enabled_ui(info.radiance_layers > 0, |ui| {
        if ui.radio(layer.is_some(), "radiance map").clicked() {
            layer = Some(0);
            w.view = View::RadianceMap(0);
        }
        if let Some(mut l) = layer
            && info.radiance_layers > 1
            && ui
                .add(egui::Slider::new(&mut l, 0..=info.radiance_layers - 1).text("layer"))
                .changed()
        {
            w.view = View::RadianceMap(l);
        }
    });
    if w.view != before {
        actions.push(Action::View(w.view));
    }
    ui.separator();

    ui.horizontal(|ui| {
        if ui.button("Screenshot (S)").clicked() {
            actions.push(Action::Screenshot);
        }
        if ui.button("Reset camera (R)").clicked() {
            actions.push(Action::ResetCamera);
        }
    });
    ui.small("Drag: orbit. Wheel: zoom. 1-9: toggle light. Space: play or pause. Esc: quit.");
    if !info.warnings.is_empty() {
        ui.separator();
        ui.collapsing(format!("{} warning(s)", info.warnings.len()), |ui| {
            for warning in info.warnings {
                ui.small(warning);
            }
        });
    }
}

/// Frame time and accumulated frames over the image's top-left corner.
pub fn overlay(ui: &mut egui::Ui, info: &Info) {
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
