//! Playing a glTF scene's animations on a loaded [`Scene`]: each object is moved by its node's
//! motion since the pose its mesh was placed in (`W_now * W_placed^-1`), through
//! [`Scene::set_transform`], so that the renderer redoes only what the motion affects.
//!
//! A transform of the world can only be a rigid motion with a uniform scale (what keeps the
//! BSSRDF's distances meaningful in every direction), so a motion that shears or scales an
//! object unevenly, or that moves the camera or a light, is reported: the scene then has to be
//! loaded posed at that time ([`Scene::load_posed`]), which places meshes, camera and lights by
//! any transform.

use crate::world::{Scene, Transform};
use glam::Mat4;
use lucent_formats::animation::{Playing, Pose};

/// Relative tolerance of a motion's scale being uniform and free of shear, and of a node having
/// not moved.
const TOLERANCE: f32 = 1e-4;

/// Why a pose cannot be shown by moving objects.
#[derive(Debug, Clone, PartialEq)]
pub enum NotRigid {
    /// An object's node is sheared or scaled unevenly relative to the pose its mesh was placed
    /// in.
    Uneven { object: String },
    /// The animation moves the camera's node.
    Camera,
    /// The animation moves the node of light `index`.
    Light { index: usize },
}

impl std::fmt::Display for NotRigid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotRigid::Uneven { object } => write!(
                f,
                "the animation shears or scales object \"{object}\" unevenly, which an object transform (rotation, uniform scale, translation) cannot show"
            ),
            NotRigid::Camera => write!(f, "the animation moves the camera"),
            NotRigid::Light { index } => write!(f, "the animation moves light {index}"),
        }
    }
}

/// Moves `scene`'s objects to where `playing` puts them at `seconds`, relative to the pose the
/// scene was loaded in. Only objects whose placement changes are touched. On `Err` nothing is
/// changed.
pub fn pose(scene: &mut Scene, playing: Playing, seconds: f32) -> Result<(), NotRigid> {
    let rig = &scene.file.rig;
    if rig.animations.is_empty() {
        return Ok(());
    }
    let placed = match scene.file.pose {
        Some(Pose { playing, seconds }) => rig.worlds(playing, seconds),
        None => rig.rest_worlds(),
    };
    let now = rig.worlds(playing, seconds);
    let moved = |node: usize| !same(now[node], placed[node]);
    if rig.camera_node.is_some_and(moved) {
        return Err(NotRigid::Camera);
    }
    if let Some(index) = rig.light_nodes.iter().position(|&n| moved(n)) {
        return Err(NotRigid::Light { index });
    }
    let mut changes = Vec::new();
    for (i, (id, name)) in scene.objects().into_iter().enumerate() {
        let Some(primitive) = scene.file.scene.objects[i].primitive else {
            continue;
        };
        let node = primitive.node;
        let file_transform = Transform::from_file(&scene.file.scene.objects[i].transform).matrix();
        let motion = now[node] * placed[node].inverse() * file_transform;
        let transform = similarity(motion).ok_or(NotRigid::Uneven { object: name })?;
        if scene
            .transform(id)
            .is_some_and(|t| !same(t.matrix(), transform.matrix()))
        {
            changes.push((id, transform));
        }
    }
    for (id, transform) in changes {
        scene.set_transform(id, transform);
    }
    Ok(())
}

/// `m` as a rotation, uniform scale and translation, if it is one.
fn similarity(m: Mat4) -> Option<Transform> {
    let (scale, rotation, translation) = m.to_scale_rotation_translation();
    let s = scale.x;
    if !s.is_finite()
        || s <= 0.0
        || (scale - glam::Vec3::splat(s)).abs().max_element() > TOLERANCE * s
    {
        return None;
    }
    let t = Transform {
        translation,
        rotation: rotation.normalize(),
        scale: s,
    };
    same(t.matrix(), m).then_some(t)
}

/// Whether two affine matrices are equal within [`TOLERANCE`] of their size.
fn same(a: Mat4, b: Mat4) -> bool {
    let size = a.abs().to_cols_array().into_iter().fold(1.0f32, f32::max);
    (a - b)
        .abs()
        .to_cols_array()
        .into_iter()
        .all(|d| d <= TOLERANCE * size)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn a_rotation_with_uniform_scale_is_a_similarity_and_a_shear_is_not() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::splat(2.0),
            Quat::from_rotation_z(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let t = similarity(m).expect("a similarity");
        assert!((t.scale - 2.0).abs() < 1e-5 && same(t.matrix(), m));
        let uneven = Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0));
        assert_eq!(similarity(uneven), None);
        // Uneven scale under a rotation: a shear, whatever the decomposition says.
        let shear = Mat4::from_quat(Quat::from_rotation_z(0.5)) * uneven;
        assert_eq!(
            similarity(shear * Mat4::from_quat(Quat::from_rotation_z(-0.5))),
            None
        );
    }
}
