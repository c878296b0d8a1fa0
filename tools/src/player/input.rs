//! Mouse and keyboard over the image: a left drag orbits the camera, the wheel zooms, keys ask
//! for [`Command`]s. Presses right of the panel's left edge are the panel's (egui's own
//! "pointer over egui" lags a frame behind, which on a CPU driver can be seconds, so a press
//! right after moving the mouse would be misjudged).

use lucent_engine::systems;
use lucent_engine::world::Scene;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::{Key, NamedKey};

/// Orbit speed in radians per pixel dragged.
const ORBIT_PER_PIXEL: f32 = 0.006;

/// What a key asks the player for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    Quit,
    Screenshot,
    ResetCamera,
    /// Switch light `i` (counted from 0) on or off.
    ToggleLight(usize),
    /// Play or pause the animations.
    TogglePlay,
}

pub struct Input {
    dragging: bool,
    /// The pointer's last position in physical pixels.
    last: Option<(f64, f64)>,
    /// Left edge of the panel in physical pixels, from the last layout.
    pub panel_left: f32,
}

impl Default for Input {
    fn default() -> Input {
        Input {
            dragging: false,
            last: None,
            panel_left: f32::MAX,
        }
    }
}

impl Input {
    fn over_image(&self) -> bool {
        self.last.is_some_and(|(x, _)| (x as f32) < self.panel_left)
    }

    /// Moves the camera of `scene` for drags and the wheel; returns what a key press asks for
    /// (keys egui `consumed` are its own).
    pub fn event(
        &mut self,
        event: &WindowEvent,
        consumed: bool,
        scene: &mut Scene,
    ) -> Option<Command> {
        match event {
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => self.dragging = *state == ElementState::Pressed && self.over_image(),
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (self.dragging, self.last) {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    // The scene follows the pointer, as if grabbed: dragging right turns it
                    // right (the eye moves left), dragging up tilts its front up (the eye
                    // goes down).
                    systems::orbit_camera(scene, -dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL);
                }
                self.last = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } if self.over_image() => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                systems::zoom_camera(scene, systems::scroll_zoom_factor(lines));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !consumed =>
            {
                return match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) => Some(Command::Quit),
                    Key::Named(NamedKey::F12) => Some(Command::Screenshot),
                    Key::Named(NamedKey::Space) => Some(Command::TogglePlay),
                    Key::Character("s" | "S") => Some(Command::Screenshot),
                    Key::Character("r" | "R") => Some(Command::ResetCamera),
                    Key::Character("q" | "Q") => Some(Command::Quit),
                    Key::Character(digit) => digit
                        .parse::<usize>()
                        .ok()
                        .filter(|&d| d >= 1)
                        .map(|d| Command::ToggleLight(d - 1)),
                    _ => None,
                };
            }
            _ => {}
        }
        None
    }
}
