//! View fitting: the orthographic views of the light maps and of the fixed radiance layers
//! (fitted to the scene's or the object's bounding sphere), the perspective views of point
//! lights (one, or a cube map's six from inside the scene) and each translucent object's camera
//! layer (the camera's own view cropped to the object's screen rectangle, which fills what the
//! fixed layers cannot see).

use super::raw::ViewRaw;
use crate::extract::CameraData;
use glam::{Mat4, Vec3};
use lucent_shaders::constants::{LAYER_FIXED, VIEW_ORTHOGRAPHIC, VIEW_PERSPECTIVE};

/// A bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub centre: Vec3,
    pub radius: f32,
}

impl Sphere {
    /// The sphere around an axis-aligned box transformed by `model`.
    pub fn of_box(model: Mat4, lo: Vec3, hi: Vec3) -> Sphere {
        let (mut a, mut b) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let w = model.transform_point3(c);
            a = a.min(w);
            b = b.max(w);
        }
        Sphere {
            centre: (a + b) * 0.5,
            radius: ((b - a).length() * 0.5).max(1e-6),
        }
    }

    /// The smallest sphere (of this simple kind) around both.
    pub fn union(self, o: Sphere) -> Sphere {
        let d = o.centre - self.centre;
        let dist = d.length();
        if dist + o.radius <= self.radius {
            return self;
        }
        if dist + self.radius <= o.radius {
            return o;
        }
        let radius = (dist + self.radius + o.radius) * 0.5;
        let centre = self.centre + d * ((radius - self.radius) / dist.max(1e-20));
        Sphere { centre, radius }
    }
}

fn up_for(axis: Vec3) -> Vec3 {
    if axis.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// Where a view sits and how far its depth range reaches.
pub(super) struct Frustum {
    pub(super) eye: Vec3,
    pub(super) perspective: bool,
    /// Unit viewing direction.
    pub(super) axis: Vec3,
    /// World units per texel at the view's focus.
    pub(super) texel: f32,
    /// Near and far distances along `axis` from the eye.
    pub(super) near: f32,
    pub(super) far: f32,
}

pub(super) fn view_raw(view_proj: Mat4, f: Frustum) -> ViewRaw {
    ViewRaw {
        view_proj: view_proj.to_cols_array_2d(),
        inv_view_proj: view_proj.inverse().to_cols_array_2d(),
        eye: f.eye.to_array(),
        projection: if f.perspective {
            VIEW_PERSPECTIVE
        } else {
            VIEW_ORTHOGRAPHIC
        },
        axis: f.axis.to_array(),
        texel: f.texel,
        object: 0,
        object_first_layer: 0,
        object_layers: 0,
        layer_kind: LAYER_FIXED,
        depth_range: f.far - f.near,
        near: f.near,
        page: 0,
        pad0: 0.0,
        bounds: [0.0; 4],
        tile: [0; 4],
        pad: [[0.0; 4]; 2],
    }
}

/// The screen axes (right, up) of an orthographic view looking along `-direction`: those of
/// `look_at_mat4` with [`up_for`]'s up vector.
pub fn view_axes(direction: Vec3) -> (Vec3, Vec3) {
    let forward = -direction;
    let right = forward.cross(up_for(direction)).normalize();
    (right, right.cross(forward))
}

/// An orthographic view looking along `-direction` at a sphere, covering it exactly, with the
/// sphere's depths inside (1/6, 5/6) of the depth range.
pub fn ortho_view(s: Sphere, direction: Vec3, size: u32) -> ViewRaw {
    let (right, up) = view_axes(direction);
    let (cr, cu) = (right.dot(s.centre), up.dot(s.centre));
    let r = s.radius;
    let square = [cr - r, cr + r, cu - r, cu + r];
    ortho_outline_view(s, direction, square, 2.0 * r / size as f32, (size, size))
}

/// An orthographic view looking along `-direction` at an object whose outline spans `rect`
/// along [`view_axes`] (world units, `outline::Rect`), with square texels of `texel` world
/// units over `width` x `height` texels centred on the outline, and the depth range of
/// [`ortho_view`] over the object's bounding sphere `s`.
pub fn ortho_outline_view(
    s: Sphere,
    direction: Vec3,
    rect: [f32; 4],
    texel: f32,
    (width, height): (u32, u32),
) -> ViewRaw {
    let r = s.radius;
    let eye = s.centre + direction * (2.0 * r);
    let view = glam::camera::rh::view::look_at_mat4(eye, s.centre, up_for(direction));
    let (right, up) = view_axes(direction);
    // View-space x and y are the world coordinates along the axes, less the eye's.
    let cx = 0.5 * (rect[0] + rect[1]) - right.dot(eye);
    let cy = 0.5 * (rect[2] + rect[3]) - up.dot(eye);
    let (hx, hy) = (0.5 * width as f32 * texel, 0.5 * height as f32 * texel);
    let (near, far) = (0.5 * r, 3.5 * r);
    let proj = glam::camera::rh::proj::directx::orthographic(
        cx - hx,
        cx + hx,
        cy - hy,
        cy + hy,
        near,
        far,
    );
    view_raw(
        proj * view,
        Frustum {
            eye,
            perspective: false,
            axis: -direction,
            texel,
            near,
            far,
        },
    )
}

/// The camera layer of an object (bounding sphere `s`): the camera's own perspective, with the
/// depth range fitted to the sphere and the image cropped to the sphere's screen rectangle, so
/// that its texels all fall on or near the object. Seen from the camera's eye, it holds exactly
/// the surface the camera sees, whatever the K fixed directions miss. It takes `side` x `side`
/// texels, or with a wanted `texel` size (world units at the object's far side) as few as give
/// that, within the `side` x `side` tile; returns the view and the texels it takes.
pub fn camera_layer_view(
    cam: &CameraData,
    s: Sphere,
    side: u32,
    texel: Option<f32>,
) -> (ViewRaw, (u32, u32)) {
    let forward = -cam.view.row(2).truncate();
    let dist = (s.centre - cam.eye).dot(forward);
    // A quarter of the radius to spare at both ends keeps the object's depths inside (0, 1),
    // so no covered texel reads as empty (see `pack_geometry` in `inc/frame.wgsl`). A camera
    // inside the sphere sees from just in front of the eye.
    let far = (dist + 1.25 * s.radius).max(1e-6);
    let near = (dist - 1.25 * s.radius).max(far * 1e-4);
    let proj = glam::camera::rh::proj::directx::perspective(cam.fov_y_rad, cam.aspect, near, far);
    let view_proj = proj * cam.view;
    // The screen rectangle of the sphere's bounding cube; the whole screen when a corner lies
    // behind the eye (its projection is unbounded).
    let (mut lo, mut hi) = (glam::Vec2::splat(1.0), glam::Vec2::splat(-1.0));
    for i in 0..8 {
        let sign = |bit: i32| if i & bit == 0 { -1.0 } else { 1.0 };
        let corner = s.centre + s.radius * Vec3::new(sign(1), sign(2), sign(4));
        let c = view_proj * corner.extend(1.0);
        if c.w <= near * 0.5 {
            lo = glam::Vec2::splat(-1.0);
            hi = glam::Vec2::splat(1.0);
            break;
        }
        let p = glam::Vec2::new(c.x, c.y) / c.w;
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let lo = lo.clamp(glam::Vec2::splat(-1.0), glam::Vec2::splat(1.0));
    let hi = hi.clamp(glam::Vec2::splat(-1.0), glam::Vec2::splat(1.0));
    let half = ((hi - lo) * 0.5).max(glam::Vec2::splat(1e-3));
    let centre = (hi + lo) * 0.5;
    // Maps the rectangle onto the whole layer, in clip space (x' = (x - centre w) / half).
    let crop = Mat4::from_cols(
        glam::Vec4::new(1.0 / half.x, 0.0, 0.0, 0.0),
        glam::Vec4::new(0.0, 1.0 / half.y, 0.0, 0.0),
        glam::Vec4::Z,
        glam::Vec4::new(-centre.x / half.x, -centre.y / half.y, 0.0, 1.0),
    );
    // The rectangle's width and height in world units at the far side of the object, where a
    // texel is largest over the object's depth range.
    let tan = (cam.fov_y_rad * 0.5).tan();
    let (w, h) = (
        2.0 * far * tan * half.x * cam.aspect,
        2.0 * far * tan * half.y,
    );
    let size = match texel {
        None => (side, side),
        Some(t) => {
            // Scaled as one, so that the texels stay about square.
            let scale = (side as f32 / (w.max(h) / t)).min(1.0);
            let fit = |e: f32| ((e / t * scale).ceil() as u32).clamp(1, side);
            (fit(w), fit(h))
        }
    };
    let view = view_raw(
        crop * view_proj,
        Frustum {
            eye: cam.eye,
            perspective: true,
            axis: forward,
            texel: (w / size.0 as f32).max(h / size.1 as f32),
            near,
            far,
        },
    );
    (view, size)
}

/// Axes of the six cube-map faces of a point light inside the scene, in the order the shaders'
/// `light_face` picks them: +x, -x, +y, -y, +z, -z.
pub const CUBE_FACES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// Light-map views of a point light and its distance to the scene centre: one perspective view
/// fitted to the scene sphere when the light is outside it, else the six 90 degree faces of a
/// cube map around the light (so every direction towards the scene is covered).
pub(super) fn point_views(position: Vec3, s: Sphere, size: u32) -> (Vec<ViewRaw>, f32) {
    let to = s.centre - position;
    let dist = to.length().max(1e-3 * s.radius);
    let far = dist + s.radius * 1.1;
    // A perspective view from the light along `axis`.
    let view_along = |axis: Vec3, fov: f32, near: f32, texel: f32| {
        let view = glam::camera::rh::view::look_at_mat4(position, position + axis, up_for(axis));
        let proj = glam::camera::rh::proj::directx::perspective(fov, 1.0, near, far);
        view_raw(
            proj * view,
            Frustum {
                eye: position,
                perspective: true,
                axis,
                texel,
                near,
                far,
            },
        )
    };
    if dist > s.radius * 1.01 {
        let axis = to / dist;
        let half = ((s.radius / dist).asin() * 1.05).min(80f32.to_radians());
        let near = (dist - s.radius) * 0.9;
        let texel = 2.0 * dist * half.tan() / size as f32;
        return (vec![view_along(axis, 2.0 * half, near, texel)], dist);
    }
    let near = s.radius * 1e-3;
    let texel = 2.0 * dist / size as f32;
    let views = CUBE_FACES
        .iter()
        .map(|&axis| view_along(axis, std::f32::consts::FRAC_PI_2, near, texel))
        .collect();
    (views, dist)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ortho_view_covers_the_sphere_inside_the_depth_range() {
        let s = Sphere {
            centre: Vec3::new(1.0, 2.0, 3.0),
            radius: 2.0,
        };
        let v = ortho_view(s, Vec3::new(0.3, 0.5, -0.8).normalize(), 64);
        let vp = Mat4::from_cols_array_2d(&v.view_proj);
        for p in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            let c = vp.project_point3(s.centre + p * s.radius);
            assert!(c.x.abs() <= 1.0 + 1e-5 && c.y.abs() <= 1.0 + 1e-5, "{c}");
            assert!(c.z > 1.0 / 6.0 - 1e-5 && c.z < 5.0 / 6.0 + 1e-5, "{c}");
        }
    }

    /// The camera layer must hold every point of the object's sphere the camera sees, inside
    /// its depth range (else the rasteriser clips it), and crop to the sphere (else it wastes
    /// texels); its linear layer depth must match the projection's ray.
    #[test]
    fn camera_layer_holds_the_sphere_and_crops_to_it() {
        let camera = crate::world::Camera {
            eye: Vec3::new(0.0, 1.0, 10.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 40.0,
        };
        let cam = CameraData::new(&camera, 160, 90);
        let s = Sphere {
            centre: Vec3::new(1.5, 0.5, 0.0),
            radius: 1.0,
        };
        let (v, _) = camera_layer_view(&cam, s, 64, None);
        let vp = Mat4::from_cols_array_2d(&v.view_proj);
        let axis = Vec3::from_array(v.axis);
        let eye = Vec3::from_array(v.eye);
        let mut reach = 0.0f32;
        for i in 0..400 {
            // Fibonacci points on the sphere.
            let z = 1.0 - (i as f32 + 0.5) / 200.0;
            let phi = i as f32 * 2.399_963;
            let r = (1.0 - z * z).sqrt();
            let p = s.centre + s.radius * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            let c = vp.project_point3(p);
            assert!(c.x.abs() <= 1.0 + 1e-4 && c.y.abs() <= 1.0 + 1e-4, "{c}");
            assert!(c.z > 0.0 && c.z < 1.0, "{c}");
            let depth = ((p - eye).dot(axis) - v.near) / v.depth_range;
            assert!(depth > 0.0 && depth < 1.0, "{depth}");
            // The point back from the ray through its projection at that linear depth.
            let inv = Mat4::from_cols_array_2d(&v.inv_view_proj);
            let near = inv.project_point3(Vec3::new(c.x, c.y, 0.0));
            let far = inv.project_point3(Vec3::new(c.x, c.y, 1.0));
            let back = near.lerp(far, depth);
            assert!((back - p).length() < 1e-3, "{back} vs {p}");
            reach = reach.max(c.x.abs()).max(c.y.abs());
        }
        assert!(reach > 0.8, "the sphere reaches only {reach} of the layer");
    }

    #[test]
    fn union_contains_both() {
        let a = Sphere {
            centre: Vec3::ZERO,
            radius: 1.0,
        };
        let b = Sphere {
            centre: Vec3::new(4.0, 0.0, 0.0),
            radius: 0.5,
        };
        let u = a.union(b);
        assert!((u.centre - a.centre).length() + a.radius <= u.radius + 1e-5);
        assert!((u.centre - b.centre).length() + b.radius <= u.radius + 1e-5);
    }
}
