//! An object's outline seen along a direction: the rectangle its mesh's vertices span in a
//! view's plane, which the fixed radiance layers are fitted to (`super::views::ortho_outline_view`)
//! instead of the bounding sphere. Exact (every vertex is projected), and cached per mesh and
//! orientation, so a static scene projects each mesh once per direction, not every frame.

use glam::{Mat4, Vec3};
use lucent_formats::mesh::Mesh;
use std::collections::HashMap;

/// The extent of an outline along a view's two screen axes, in world units:
/// `[lo_right, hi_right, lo_up, hi_up]`.
pub type Rect = [f32; 4];

/// Entries kept before the cache starts afresh (a scene whose objects keep turning).
const CACHE_ENTRIES: usize = 4096;

/// The meshes' vertex positions and the projections made of them so far.
pub struct Outlines {
    positions: Vec<Vec<Vec3>>,
    /// By mesh and the bits of the two axes in mesh coordinates: the vertices' extents along
    /// them (before the translation, which only shifts them).
    cache: HashMap<(usize, [u32; 6]), Rect>,
}

impl Outlines {
    pub fn new<'a>(meshes: impl IntoIterator<Item = &'a Mesh>) -> Outlines {
        Outlines {
            positions: meshes
                .into_iter()
                .map(|m| m.positions.iter().map(|&p| Vec3::from(p)).collect())
                .collect(),
            cache: HashMap::new(),
        }
    }

    /// The rectangle that mesh `mesh`'s vertices, placed by `model`, span along the unit world
    /// axes `right` and `up`. A vertex p lands at `L p + t` (L the linear part of `model`), so
    /// its coordinate along an axis a is `(L^T a) . p + a . t`: the extents along `L^T a` in
    /// mesh coordinates are what is cached.
    pub fn rect(&mut self, mesh: usize, model: Mat4, right: Vec3, up: Vec3) -> Rect {
        let linear = glam::Mat3::from_mat4(model).transpose();
        let (r, u) = (linear * right, linear * up);
        let key = (mesh, [r.x, r.y, r.z, u.x, u.y, u.z].map(f32::to_bits));
        if self.cache.len() >= CACHE_ENTRIES {
            self.cache.clear();
        }
        let positions = &self.positions[mesh];
        let local = *self.cache.entry(key).or_insert_with(|| {
            let mut e = [
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
            ];
            for p in positions {
                let (a, b) = (r.dot(*p), u.dot(*p));
                e = [e[0].min(a), e[1].max(a), e[2].min(b), e[3].max(b)];
            }
            e
        });
        let t = model.w_axis.truncate();
        let (tr, tu) = (right.dot(t), up.dot(t));
        [local[0] + tr, local[1] + tr, local[2] + tu, local[3] + tu]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Mesh {
        let mut positions = Vec::new();
        for i in 0..8 {
            let s = |bit: i32| if i & bit == 0 { -1.0 } else { 1.0 };
            positions.push([s(1), s(2), s(4)]);
        }
        Mesh {
            normals: positions.clone(),
            positions,
            indices: vec![[0, 1, 2]],
            uvs: None,
        }
    }

    #[test]
    fn the_outline_follows_the_transform_and_is_cached() {
        let mesh = cube();
        let mut o = Outlines::new([&mesh]);
        let model = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 1.0),
            glam::Quat::IDENTITY,
            Vec3::new(10.0, 0.0, 0.0),
        );
        assert_eq!(o.rect(0, model, Vec3::X, Vec3::Y), [8.0, 12.0, -1.0, 1.0]);
        // Seen along a diagonal of the xz plane: the unit cube's outline is sqrt 2 wide.
        let r = Vec3::new(1.0, 0.0, -1.0).normalize();
        let e = o.rect(0, Mat4::IDENTITY, r, Vec3::Y);
        assert!((e[1] - e[0] - 2.0 * 2f32.sqrt()).abs() < 1e-5, "{e:?}");
        // A translated copy reuses the cached projection and only shifts it.
        let moved = o.rect(0, Mat4::from_translation(Vec3::Y), r, Vec3::Y);
        assert_eq!(o.cache.len(), 2);
        assert!((moved[2] - e[2] - 1.0).abs() < 1e-6 && (moved[0] - e[0]).abs() < 1e-6);
    }
}
