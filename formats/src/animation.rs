//! Node animation as glTF 2.0 defines it (section 3.11): channels that drive a node's
//! translation, rotation or scale from keyframes, sampled with STEP, LINEAR or CUBICSPLINE
//! interpolation, and the node hierarchy posed at a time.
//!
//! The sampling follows the specification's appendix C: before the first keyframe and after the
//! last the value is clamped to the nearest end; LINEAR rotations are spherical linear
//! interpolations along the shorter arc; CUBICSPLINE keyframes hold an in-tangent, a value and an
//! out-tangent, and the cubic Hermite spline scales the tangents by the keyframe interval;
//! rotations are normalised after cubic interpolation.

use glam::{Mat4, Quat, Vec3, Vec4};

/// How a channel's values between two keyframes follow from them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// The value of the earlier keyframe until the next one.
    Step,
    /// Linear for translations and scales, spherical linear for rotations.
    Linear,
    /// Cubic Hermite spline with the file's tangents.
    CubicSpline,
}

impl Interpolation {
    /// The name glTF gives it.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        }
    }
}

/// The node property a channel drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Property {
    Translation,
    /// A unit quaternion (x, y, z, w).
    Rotation,
    Scale,
}

impl Property {
    /// The name glTF gives it (a channel target's `path`).
    pub fn name(self) -> &'static str {
        match self {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
        }
    }
}

/// One animated property of one node.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The node's index in the file.
    pub node: usize,
    pub property: Property,
    pub interpolation: Interpolation,
    /// Keyframe times in seconds, finite and strictly increasing, at least one.
    pub times: Vec<f32>,
    /// The keyframes' values (x, y, z, 0 for translations and scales; x, y, z, w for
    /// rotations): one per time, or for [`Interpolation::CubicSpline`] three per time, the
    /// in-tangent, the value and the out-tangent.
    pub values: Vec<Vec4>,
}

impl Channel {
    /// The channel's value at `t` seconds.
    pub fn sample(&self, t: f32) -> Vec4 {
        let cubic = self.interpolation == Interpolation::CubicSpline;
        let value = |k: usize| {
            if cubic {
                self.values[3 * k + 1]
            } else {
                self.values[k]
            }
        };
        let last = self.times.len() - 1;
        // The keyframe interval holding t: the last keyframe at or before it.
        let k = self.times.partition_point(|&key| key <= t);
        if k == 0 {
            return self.finish(value(0));
        }
        if k > last {
            return self.finish(value(last));
        }
        let (k, t0, t1) = (k - 1, self.times[k - 1], self.times[k]);
        let dt = t1 - t0;
        let s = (t - t0) / dt;
        let v = match self.interpolation {
            Interpolation::Step => value(k),
            Interpolation::Linear if self.property == Property::Rotation => {
                let a = Quat::from_vec4(value(k)).normalize();
                let b = Quat::from_vec4(value(k + 1)).normalize();
                Vec4::from(a.slerp(b, s))
            }
            Interpolation::Linear => value(k).lerp(value(k + 1), s),
            Interpolation::CubicSpline => {
                // Appendix C: p(s) = (2s^3 - 3s^2 + 1) v_k + (s^3 - 2s^2 + s) dt b_k
                //                  + (-2s^3 + 3s^2) v_k+1 + (s^3 - s^2) dt a_k+1,
                // with b_k the out-tangent of keyframe k and a_k+1 the in-tangent of the next.
                let (s2, s3) = (s * s, s * s * s);
                let out_k = self.values[3 * k + 2];
                let in_next = self.values[3 * (k + 1)];
                (2.0 * s3 - 3.0 * s2 + 1.0) * value(k)
                    + (s3 - 2.0 * s2 + s) * dt * out_k
                    + (-2.0 * s3 + 3.0 * s2) * value(k + 1)
                    + (s3 - s2) * dt * in_next
            }
        };
        self.finish(v)
    }

    /// A rotation normalised (keyframes need not be exactly unit, and cubic interpolation
    /// leaves the unit sphere); other properties as they are.
    fn finish(&self, v: Vec4) -> Vec4 {
        if self.property == Property::Rotation {
            Vec4::from(Quat::from_vec4(v).normalize())
        } else {
            v
        }
    }

    /// The time of the last keyframe.
    pub fn end(&self) -> f32 {
        self.times[self.times.len() - 1]
    }
}

/// A named set of channels played together.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The file's name for it, else `animation N`.
    pub name: String,
    pub channels: Vec<Channel>,
}

impl Animation {
    /// Seconds from 0 to the last keyframe of any channel.
    pub fn duration(&self) -> f32 {
        self.channels.iter().map(Channel::end).fold(0.0, f32::max)
    }

    /// Sets the properties this animation drives at `t` seconds in `locals` (by node index).
    pub fn apply(&self, t: f32, locals: &mut [Trs]) {
        for c in &self.channels {
            let v = c.sample(t);
            let local = &mut locals[c.node];
            match c.property {
                Property::Translation => local.translation = v.truncate(),
                Property::Rotation => local.rotation = Quat::from_vec4(v),
                Property::Scale => local.scale = v.truncate(),
            }
        }
    }
}

/// A node's local transform as translation, rotation and (per-axis) scale: `T * R * S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trs {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Default for Trs {
    fn default() -> Self {
        Trs {
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
        }
    }
}

impl Trs {
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Which of a file's animations play: all of them together (a file often holds one per
/// object), or one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Playing {
    #[default]
    All,
    One(usize),
}

/// A time to pose a scene at: which animations play, and the seconds since they started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub playing: Playing,
    pub seconds: f32,
}

/// A file's node hierarchy with its animations: what poses the scene at a time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rig {
    pub animations: Vec<Animation>,
    /// Per node of the file: its parent, if any.
    pub parents: Vec<Option<usize>>,
    /// Per node of the file: its local transform as the file gives it (a node given by a
    /// matrix has one only if no channel drives it, and keeps its matrix in `fixed`).
    pub rest: Vec<Trs>,
    /// Per node given by a matrix (not animated): that matrix, used instead of `rest`.
    pub fixed: Vec<Option<Mat4>>,
    /// The scene's nodes, parents before children.
    pub order: Vec<usize>,
    /// The node of the scene's camera, if the file gives the camera.
    pub camera_node: Option<usize>,
    /// The nodes of the scene's lights, in the order of the scene's lights.
    pub light_nodes: Vec<usize>,
}

impl Rig {
    /// The length of what `playing` selects, in seconds: the longest of its animations.
    pub fn duration(&self, playing: Playing) -> f32 {
        match playing {
            Playing::All => self
                .animations
                .iter()
                .map(Animation::duration)
                .fold(0.0, f32::max),
            Playing::One(i) => self.animations[i].duration(),
        }
    }

    /// The world matrix of every node of the scene at `t` seconds (by node index; nodes
    /// outside the scene keep the identity). Animations played together apply in file order,
    /// so a later one wins where two drive the same property.
    pub fn worlds(&self, playing: Playing, t: f32) -> Vec<Mat4> {
        let mut locals = self.rest.clone();
        match playing {
            Playing::All => self.animations.iter().for_each(|a| a.apply(t, &mut locals)),
            Playing::One(i) => self.animations[i].apply(t, &mut locals),
        }
        self.compose(&locals)
    }

    /// The world matrix of every node of the scene in the rest pose (the nodes' own
    /// transforms, no animation applied).
    pub fn rest_worlds(&self) -> Vec<Mat4> {
        self.compose(&self.rest)
    }

    /// World matrices from local transforms, down the hierarchy.
    fn compose(&self, locals: &[Trs]) -> Vec<Mat4> {
        let mut worlds = vec![Mat4::IDENTITY; self.rest.len()];
        for &n in &self.order {
            let local = self.fixed[n].unwrap_or_else(|| locals[n].matrix());
            worlds[n] = match self.parents[n] {
                Some(p) => worlds[p] * local,
                None => local,
            };
        }
        worlds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(
        property: Property,
        interpolation: Interpolation,
        times: &[f32],
        values: &[Vec4],
    ) -> Channel {
        Channel {
            node: 0,
            property,
            interpolation,
            times: times.to_vec(),
            values: values.to_vec(),
        }
    }

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn linear_translation_is_the_weighted_mean_and_clamps_outside_the_keys() {
        let c = channel(
            Property::Translation,
            Interpolation::Linear,
            &[1.0, 3.0],
            &[Vec4::new(0.0, 2.0, 4.0, 0.0), Vec4::new(4.0, 2.0, 0.0, 0.0)],
        );
        assert!(close(c.sample(1.5), Vec4::new(1.0, 2.0, 3.0, 0.0)));
        assert!(close(c.sample(0.0), c.values[0]));
        assert!(close(c.sample(9.0), c.values[1]));
        assert!(close(c.sample(3.0), c.values[1]));
    }

    #[test]
    fn step_holds_the_earlier_keyframe_until_the_next() {
        let v = [Vec4::splat(1.0), Vec4::splat(2.0), Vec4::splat(3.0)];
        let c = channel(Property::Scale, Interpolation::Step, &[0.0, 1.0, 2.0], &v);
        assert!(close(c.sample(0.99), v[0]));
        assert!(close(c.sample(1.0), v[1]));
        assert!(close(c.sample(1.7), v[1]));
        assert!(close(c.sample(2.5), v[2]));
    }

    #[test]
    fn linear_rotation_turns_at_a_constant_rate_along_the_shorter_arc() {
        let a = Quat::IDENTITY;
        // The same 90 degree turn about y, written with the opposite sign: the shorter arc is
        // still 90 degrees, not 270.
        let b = -Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let c = channel(
            Property::Rotation,
            Interpolation::Linear,
            &[0.0, 1.0],
            &[a.into(), b.into()],
        );
        let q = Quat::from_vec4(c.sample(1.0 / 3.0));
        let expected = Quat::from_rotation_y(std::f32::consts::FRAC_PI_6);
        assert!(q.dot(expected).abs() > 1.0 - 1e-6, "{q:?} vs {expected:?}");
    }

    #[test]
    fn cubic_spline_follows_the_hermite_polynomial_of_its_tangents() {
        // One dimension: p(0) = 1, p(2) = 3, out-tangent of the first 2/s, in-tangent of the
        // second -1/s. With dt = 2 and s = t / 2 the spline is the cubic with p(0) = 1,
        // p'(0) = 2, p(2) = 3, p'(2) = -1, i.e. p(t) = 1 + 2t + c2 t^2 + c3 t^3 with
        // 4 c2 + 8 c3 = -2 and 4 c2 + 12 c3 = -3: c3 = -1/4, c2 = 0.
        let p = |t: f32| 1.0 + 2.0 * t - 0.25 * t * t * t;
        let x = |v: f32| Vec4::new(v, 0.0, 0.0, 0.0);
        let c = channel(
            Property::Translation,
            Interpolation::CubicSpline,
            &[0.0, 2.0],
            &[x(7.0), x(1.0), x(2.0), x(-1.0), x(3.0), x(5.0)],
        );
        for t in [0.0, 0.3, 1.0, 1.6, 2.0] {
            assert!(
                (c.sample(t).x - p(t)).abs() < 1e-5,
                "t = {t}: {} vs {}",
                c.sample(t).x,
                p(t)
            );
        }
        // Outside the keys: the values, not the tangents.
        assert_eq!(c.sample(-1.0).x, 1.0);
        assert_eq!(c.sample(5.0).x, 3.0);
    }

    #[test]
    fn cubic_rotations_come_out_unit() {
        let a = Vec4::from(Quat::IDENTITY);
        let b = Vec4::from(Quat::from_rotation_x(1.0));
        let c = channel(
            Property::Rotation,
            Interpolation::CubicSpline,
            &[0.0, 1.0],
            &[Vec4::ZERO, a, Vec4::ZERO, Vec4::ZERO, b, Vec4::ZERO],
        );
        assert!((c.sample(0.5).length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_child_follows_its_animated_parent() {
        let rig = Rig {
            animations: vec![Animation {
                name: "move".into(),
                channels: vec![channel(
                    Property::Translation,
                    Interpolation::Linear,
                    &[0.0, 2.0],
                    &[Vec4::ZERO, Vec4::new(2.0, 0.0, 0.0, 0.0)],
                )],
            }],
            parents: vec![None, Some(0)],
            rest: vec![
                Trs::default(),
                Trs {
                    translation: Vec3::Y,
                    ..Trs::default()
                },
            ],
            fixed: vec![None, None],
            order: vec![0, 1],
            ..Rig::default()
        };
        assert_eq!(rig.duration(Playing::All), 2.0);
        let worlds = rig.worlds(Playing::One(0), 1.0);
        let p = worlds[1].transform_point3(Vec3::ZERO);
        assert!((p - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6, "{p}");
    }
}
