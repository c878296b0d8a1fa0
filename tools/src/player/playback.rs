//! The player's clock for a scene's animations: playing or paused, the time shown (looping over
//! the longest animation), and how the scene follows it. Objects follow through their
//! transforms ([`lucent_engine::animate::pose`]), so only what moved is rendered again; a pose
//! that transforms cannot show (the camera or a light moves, an object is scaled unevenly) is
//! shown by loading the scene posed at that time, with a fresh renderer.

use super::ui::AnimationWidgets;
use anyhow::{Context, Result};
use lucent_engine::animate;
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::animation::{Playing, Pose};
use std::path::Path;
use std::time::Instant;

pub struct Playback {
    pub playing: bool,
    pub seconds: f32,
    duration: f32,
    /// The time the scene shows now (`None` before the first pose and after a reload).
    shown: Option<f32>,
    /// When the clock last advanced.
    last: Option<Instant>,
}

/// How the scene follows a new time.
pub enum Followed {
    /// Nothing changed, or the objects moved in place.
    InPlace,
    /// The scene had to be loaded posed at the time: this is it, overrides applied.
    Loaded(Box<Scene>),
}

impl Playback {
    /// The clock of `scene`'s animations, playing from 0; `None` for a scene without any.
    pub fn new(scene: &Scene) -> Option<Playback> {
        let rig = &scene.file.rig;
        (!rig.animations.is_empty()).then(|| Playback {
            playing: true,
            seconds: 0.0,
            duration: rig.duration(Playing::All),
            shown: None,
            last: None,
        })
    }

    pub fn widgets(&self) -> AnimationWidgets {
        AnimationWidgets {
            playing: self.playing,
            seconds: self.seconds,
            duration: self.duration,
        }
    }

    pub fn set_playing(&mut self, on: bool) {
        self.playing = on;
        self.last = None;
    }

    pub fn scrub(&mut self, seconds: f32) {
        self.seconds = seconds.clamp(0.0, self.duration);
    }

    /// Moves the clock on by the wall time since the last call, while playing.
    pub fn advance(&mut self, now: Instant) {
        if self.playing
            && let Some(last) = self.last
        {
            let t = self.seconds + (now - last).as_secs_f32();
            self.seconds = if self.duration > 0.0 {
                t % self.duration
            } else {
                0.0
            };
        }
        self.last = self.playing.then_some(now);
    }

    /// Poses `scene` (loaded from `path`, with `overrides`) at the clock's time if it shows
    /// another.
    pub fn follow(
        &mut self,
        scene: &mut Scene,
        path: &Path,
        overrides: &Overrides,
    ) -> Result<Followed> {
        if self.shown == Some(self.seconds) {
            return Ok(Followed::InPlace);
        }
        self.shown = Some(self.seconds);
        let why = match animate::pose(scene, Playing::All, self.seconds) {
            Ok(()) => return Ok(Followed::InPlace),
            Err(why) => why,
        };
        let pose = Pose {
            playing: Playing::All,
            seconds: self.seconds,
        };
        let mut posed = Scene::load_posed(path, Some(pose))
            .with_context(|| format!("posing {} at {} s", path.display(), self.seconds))?;
        overrides.apply(&mut posed)?;
        // The user's view stays unless the animation itself moves the camera.
        if why != animate::NotRigid::Camera {
            *posed.camera_mut() = scene.camera();
        }
        Ok(Followed::Loaded(Box::new(posed)))
    }
}
