//! The extract step: copies what rendering needs out of the ECS world into plain data, once per
//! frame. The real-time renderer and the reference renderer both consume [`FrameData`], so they
//! see exactly the same camera, objects, materials and lights.

use crate::world::{
    Camera, DirectionalLight, Enabled, EnvironmentLight, MeshHandle, Name, Opaque, PointLight,
    RadianceDirections, Scene, Transform, Translucent,
};
use glam::{Mat4, Vec3};
use lucent_formats::image::HdrImage;
use lucent_formats::scene::Settings;
use std::sync::Arc;

/// The camera as matrices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraData {
    pub eye: Vec3,
    pub view: Mat4,
    /// Right-handed perspective projection with depth in [0, 1] (wgpu's convention).
    pub proj: Mat4,
    pub fov_y_rad: f32,
    pub aspect: f32,
}

impl CameraData {
    pub fn new(camera: &Camera, width: u32, height: u32) -> CameraData {
        let aspect = width as f32 / height as f32;
        let fov_y_rad = camera.fov_y_deg.to_radians();
        let distance = (camera.target - camera.eye).length();
        // Near and far planes from the framing distance keep depth precision where objects are.
        let near = distance * 1e-3;
        let far = distance * 1e3;
        CameraData {
            eye: camera.eye,
            view: glam::camera::rh::view::look_at_mat4(camera.eye, camera.target, up(camera)),
            proj: glam::camera::rh::proj::directx::perspective(fov_y_rad, aspect, near, far),
            fov_y_rad,
            aspect,
        }
    }

    /// World-space direction of the primary ray through normalised device coordinates
    /// (x, y in [-1, 1], y up).
    pub fn ray_direction(&self, ndc_x: f32, ndc_y: f32) -> Vec3 {
        let t = (self.fov_y_rad * 0.5).tan();
        let local = Vec3::new(ndc_x * t * self.aspect, ndc_y * t, -1.0);
        self.view.inverse().transform_vector3(local).normalize()
    }
}

/// The camera's up vector, or a fallback where it is (nearly) parallel to the view: looking
/// straight down with the default +y up would give a degenerate view matrix (a black image).
/// The fallback is -z when looking down and +z when looking up, so the top of the image is the
/// side the camera would face after tilting back to the horizon from a default -z view.
fn up(camera: &Camera) -> Vec3 {
    let view = (camera.target - camera.eye).normalize_or(Vec3::NEG_Z);
    let up = camera.up.normalize_or(Vec3::Y);
    if view.cross(up).length() > 1e-3 {
        return up;
    }
    let fallback = if view.dot(Vec3::Y).abs() > 0.5 {
        view.y.signum() * Vec3::Z
    } else {
        Vec3::Y
    };
    (fallback - view * view.dot(fallback)).normalize()
}

/// What an object is made of, in scene units.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectKind {
    Translucent {
        material: Translucent,
        directions: Vec<Vec3>,
    },
    Opaque(Opaque),
}

/// One object instance.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectData {
    pub name: String,
    pub mesh: MeshHandle,
    pub model: Mat4,
    pub kind: ObjectKind,
}

/// A light, with environments already expanded into their directional lights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightData {
    Directional(DirectionalLight),
    Point(PointLight),
}

/// Everything one frame renders, as plain data.
#[derive(Debug, Clone)]
pub struct FrameData {
    pub camera: CameraData,
    pub objects: Vec<ObjectData>,
    /// Enabled lights only.
    pub lights: Vec<LightData>,
    /// Per light, how many lights share its sample budget: an environment's lights split the N
    /// samples per texel among themselves, as the seed thesis does, so an environment costs
    /// what one light does; every other light has its own N (group of 1).
    pub light_groups: Vec<u32>,
    /// The first enabled environment's background map, if any.
    pub background: Option<Arc<HdrImage>>,
    pub settings: Settings,
}

/// Copies the world into frame data.
pub fn extract(scene: &Scene) -> FrameData {
    let world = &scene.world;
    let settings = scene.settings.clone();
    let (w, h) = settings.size;
    let camera = world
        .query::<&Camera>()
        .iter()
        .next()
        .map(|c| CameraData::new(c, w, h))
        .expect("every loaded scene spawns a camera");
    let mut objects: Vec<(hecs::Entity, ObjectData)> = Vec::new();
    for (e, name, mesh, transform, translucent, dirs, opaque) in world
        .query::<(
            hecs::Entity,
            &Name,
            &MeshHandle,
            &Transform,
            Option<&Translucent>,
            Option<&RadianceDirections>,
            Option<&Opaque>,
        )>()
        .iter()
    {
        let kind = match (translucent, dirs, opaque) {
            (Some(t), Some(d), _) => ObjectKind::Translucent {
                material: *t,
                directions: d.0.clone(),
            },
            (_, _, Some(o)) => ObjectKind::Opaque(*o),
            _ => continue,
        };
        objects.push((
            e,
            ObjectData {
                name: name.0.clone(),
                mesh: *mesh,
                model: transform.matrix(),
                kind,
            },
        ));
    }
    // Spawn order is file order; keep it so object ids are stable across frames and renderers.
    objects.sort_by_key(|(e, _)| e.id());
    let mut lights = Vec::new();
    let mut light_groups = Vec::new();
    let mut background = None;
    let mut light_entities: Vec<(hecs::Entity, Vec<LightData>)> = Vec::new();
    for (e, l, on) in world
        .query::<(hecs::Entity, &DirectionalLight, &Enabled)>()
        .iter()
    {
        if on.0 {
            light_entities.push((e, vec![LightData::Directional(*l)]));
        }
    }
    for (e, l, on) in world
        .query::<(hecs::Entity, &PointLight, &Enabled)>()
        .iter()
    {
        if on.0 {
            light_entities.push((e, vec![LightData::Point(*l)]));
        }
    }
    for (e, env, on) in world
        .query::<(hecs::Entity, &EnvironmentLight, &Enabled)>()
        .iter()
    {
        if on.0 {
            light_entities.push((
                e,
                env.lights
                    .iter()
                    .map(|l| LightData::Directional(*l))
                    .collect(),
            ));
        }
    }
    light_entities.sort_by_key(|(e, _)| e.id());
    for (e, ls) in light_entities {
        if background.is_none()
            && let Ok(env) = world.get::<&EnvironmentLight>(e)
        {
            background = env.background.clone();
        }
        light_groups.extend(std::iter::repeat_n(ls.len() as u32, ls.len()));
        lights.extend(ls);
    }
    FrameData {
        camera,
        objects: objects.into_iter().map(|(_, o)| o).collect(),
        lights,
        light_groups,
        background,
        settings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_looking_straight_down_or_up_falls_back_to_a_horizontal_up() {
        for (eye, top) in [
            (Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Z),
            (Vec3::new(0.0, -5.0, 0.0), Vec3::Z),
        ] {
            let camera = Camera {
                eye,
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_deg: 35.0,
            };
            let c = CameraData::new(&camera, 16, 16);
            assert!(c.view.is_finite(), "{:?}", c.view);
            // The target lies straight ahead, and a point on the `top` side above the image's centre.
            let t = c.view.transform_point3(Vec3::ZERO);
            assert!((t - Vec3::new(0.0, 0.0, -5.0)).length() < 1e-5, "{t}");
            let p = c.view.transform_point3(top);
            assert!((p.y - 1.0).abs() < 1e-5 && p.x.abs() < 1e-5, "{p}");
        }
        // An ordinary camera keeps its own up vector.
        let camera = Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 35.0,
        };
        assert_eq!(up(&camera), Vec3::Y);
    }
}
