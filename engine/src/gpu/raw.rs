//! GPU layouts of the per-frame data (the Rust twin of `shaders/wgsl/inc/frame.wgsl`: same
//! names, same field order) and their construction from [`FrameData`]: the camera, one view per
//! light map (fitted to the scene bounds), one orthographic view per fixed radiance-map layer
//! (fitted to its object's bounds) and, per translucent object, one perspective layer from the
//! camera itself (fitted to the object's screen rectangle), which fills what the fixed layers
//! cannot see.

use super::mesh::MeshBounds;
use crate::bssrdf::MaterialRaw;
use crate::extract::{CameraData, FrameData, LightData, ObjectKind};
use glam::{Mat4, Vec3};
use lucent_formats::scene::BssrdfModel;
/// The kind and flag codes the structs below carry (defined with their WGSL twins).
pub use lucent_shaders::constants;
use lucent_shaders::constants::{
    LAYER_CAMERA, LAYER_FIXED, LIGHT_DIRECTIONAL, LIGHT_POINT, MODEL_DIRECTIONAL, MODEL_STANDARD,
    MODEL_TABULATED, OBJECT_OPAQUE, OBJECT_TRANSLUCENT, VIEW_ORTHOGRAPHIC, VIEW_PERSPECTIVE,
};

/// Global constants of one frame (see `FrameRaw` in `inc/frame.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameRaw {
    /// Output size in pixels.
    pub width: u32,
    pub height: u32,
    /// W_l and W_s in texels.
    pub light_size: u32,
    pub radiance_size: u32,
    pub lights: u32,
    /// N per texel per light.
    pub samples: u32,
    /// M, the points of the disk pattern.
    pub pattern_points: u32,
    /// [`model_code`] of the dipole.
    pub model: u32,
    pub seed_low: u32,
    pub seed_high: u32,
    /// Frames accumulated in the fixed layers before this one.
    pub frames_before: u32,
    /// `FRAME_BACKGROUND_MAP` where an environment map is bound.
    pub flags: u32,
    /// Depth bias in scene units.
    pub depth_bias: f32,
    /// Disk radius in units of 1 / sigma ([`DISK_RADIUS_SIGMAS`]).
    pub disk_radius: f32,
    /// The radiance maps hold radiance / scale in half floats (see [`accumulation_scale`]).
    pub accumulation_scale: f32,
    pub pad0: f32,
    /// Linear RGB, w = 1.
    pub background: [f32; 4],
    /// Index in the view table of the first radiance-layer view.
    pub first_layer_view: u32,
    pub light_layers: u32,
    /// Frames accumulated in the camera layers before this one.
    pub camera_frames_before: u32,
    /// First layer of the accumulation dispatch.
    pub first_dispatch_layer: u32,
}

/// A camera, light-map or radiance-layer view; 256 bytes so that one buffer serves as a
/// dynamic-offset uniform and as a storage array.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewRaw {
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 3],
    /// `VIEW_ORTHOGRAPHIC` or `VIEW_PERSPECTIVE`.
    pub projection: u32,
    /// Unit viewing direction.
    pub axis: [f32; 3],
    /// World units per texel at the view's focus.
    pub texel: f32,
    /// Radiance layers: the object's index, its first fixed layer and its K.
    pub object: u32,
    pub object_first_layer: u32,
    pub object_layers: u32,
    /// `LAYER_FIXED` or `LAYER_CAMERA`.
    pub layer_kind: u32,
    /// far - near and near: distances along `axis` from the eye, in world units.
    pub depth_range: f32,
    pub near: f32,
    pub pad0: [f32; 2],
    /// Radiance layers: the object's bounding sphere (centre, radius), which bounds where the
    /// accumulation pass samples its light maps (`inc/disk.wgsl`).
    pub bounds: [f32; 4],
    pub pad: [[f32; 4]; 3],
}

/// An object instance; 256 bytes like [`ViewRaw`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectRaw {
    pub model: [[f32; 4]; 4],
    /// Index + 1 (0 marks an empty light-map texel).
    pub id: u32,
    /// `OBJECT_OPAQUE` or `OBJECT_TRANSLUCENT`.
    pub kind: u32,
    /// Translucent: the first fixed radiance layer and K.
    pub first_layer: u32,
    pub layers: u32,
    /// Opaque: the albedo.
    pub albedo: [f32; 3],
    /// Translucent: the camera layer.
    pub camera_layer: u32,
    /// Translucent: relative index of refraction and GGX roughness.
    pub eta: f32,
    pub roughness: f32,
    pub pad0: [f32; 2],
    pub pad: [[f32; 4]; 9],
}

/// A light: `LIGHT_DIRECTIONAL` (`dir` towards the light, `colour` irradiance) or `LIGHT_POINT`
/// (`dir` = position, `colour` = intensity).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightRaw {
    pub kind: u32,
    /// Its first view in the view table and its first light-map layer.
    pub first_view: u32,
    pub first_layer: u32,
    /// 1, or 6 for a cube map.
    pub faces: u32,
    pub dir: [f32; 4],
    pub colour: [f32; 4],
    /// Light-map texel size in world units at the focus.
    pub texel: f32,
    /// Distance to the focus.
    pub focus_distance: f32,
    /// Samples per texel for this light: N, or its share of N for an environment's lights.
    pub samples: u32,
    pub pad0: f32,
}

/// The shaders' code of a model (`FrameRaw.model`, the BSSRDF evaluator's cases).
pub fn model_code(model: BssrdfModel) -> u32 {
    match model {
        BssrdfModel::Directional => MODEL_DIRECTIONAL,
        BssrdfModel::Standard => MODEL_STANDARD,
        BssrdfModel::Tabulated => MODEL_TABULATED,
    }
}

/// Byte stride of views and objects in their buffers (the dynamic-offset alignment).
pub const SLOT: u64 = 256;

const _: () = assert!(std::mem::size_of::<ViewRaw>() as u64 == SLOT);
const _: () = assert!(std::mem::size_of::<ObjectRaw>() as u64 == SLOT);

/// Disk radius R of the accumulation pass in units of the sampling range `1 / sigma`: the
/// radial pdf leaves e^-8 = 0.03 % of its mass beyond it.
pub const DISK_RADIUS_SIGMAS: f32 = 8.0;

/// The scale of the stored radiance: the strongest irradiance any light gives at the scene
/// centre. Dividing by it keeps the half-float radiance maps near 1 whatever the light units,
/// far from their overflow (65504) and subnormal (6e-5) ends.
pub fn accumulation_scale(scene: &SceneRaw) -> f32 {
    scene
        .lights
        .iter()
        .map(|l| {
            let c = l.colour[0].max(l.colour[1]).max(l.colour[2]);
            if l.kind == LIGHT_DIRECTIONAL {
                c
            } else {
                c / (l.focus_distance * l.focus_distance).max(1e-30)
            }
        })
        .fold(0.0f32, f32::max)
        .max(1e-30)
}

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

/// All per-scene GPU data of one frame, before upload.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRaw {
    /// Camera (index 0), then one per light, then one per radiance layer.
    pub views: Vec<ViewRaw>,
    pub objects: Vec<ObjectRaw>,
    pub lights: Vec<LightRaw>,
    /// One per object (zeroed for opaque ones), indexed like `objects`; their `slab_*` fields
    /// are zero here: the renderer fills them when it places the materials' slabs
    /// (`bssrdf::tabulated::shipped_gpu_slabs`), only when the materials change.
    pub materials: Vec<MaterialRaw>,
    /// Total radiance layers over all translucent objects: the fixed ones (the sum of K), then
    /// one camera layer per translucent object.
    pub layers: u32,
    /// The first camera layer (= the number of fixed layers).
    pub first_camera_layer: u32,
    /// Light-map layers over all lights (one per directional light, one or six per point light).
    pub light_layers: u32,
    /// Index in `views` of the first radiance layer (after the camera and the light maps).
    pub first_layer_view: u32,
}

fn up_for(axis: Vec3) -> Vec3 {
    if axis.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// Where a view sits and how far its depth range reaches.
struct Frustum {
    eye: Vec3,
    perspective: bool,
    /// Unit viewing direction.
    axis: Vec3,
    /// World units per texel at the view's focus.
    texel: f32,
    /// Near and far distances along `axis` from the eye.
    near: f32,
    far: f32,
}

fn view_raw(view_proj: Mat4, f: Frustum) -> ViewRaw {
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
        pad0: [0.0; 2],
        bounds: [0.0; 4],
        pad: [[0.0; 4]; 3],
    }
}

/// An orthographic view looking along `-direction` at a sphere, covering it exactly, with the
/// sphere's depths inside (1/6, 5/6) of the depth range.
pub fn ortho_view(s: Sphere, direction: Vec3, size: u32) -> ViewRaw {
    let r = s.radius;
    let eye = s.centre + direction * (2.0 * r);
    let view = glam::camera::rh::view::look_at_mat4(eye, s.centre, up_for(direction));
    let (near, far) = (0.5 * r, 3.5 * r);
    let proj = glam::camera::rh::proj::directx::orthographic(-r, r, -r, r, near, far);
    view_raw(
        proj * view,
        Frustum {
            eye,
            perspective: false,
            axis: -direction,
            texel: 2.0 * r / size as f32,
            near,
            far,
        },
    )
}

/// The camera layer of an object (bounding sphere `s`): the camera's own perspective, with the
/// depth range fitted to the sphere and the image cropped to the sphere's screen rectangle, so
/// that its `size` x `size` texels all fall on or near the object. Seen from the camera's eye,
/// it holds exactly the surface the camera sees, whatever the K fixed directions miss.
pub fn camera_layer_view(cam: &CameraData, s: Sphere, size: u32) -> ViewRaw {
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
    // Texel size at the far side of the object, the largest over the object's depth range.
    let tan = (cam.fov_y_rad * 0.5).tan();
    let texel = 2.0 * far * tan * (half.x * cam.aspect).max(half.y) / size as f32;
    view_raw(
        crop * view_proj,
        Frustum {
            eye: cam.eye,
            perspective: true,
            axis: forward,
            texel,
            near,
            far,
        },
    )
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
fn point_views(position: Vec3, s: Sphere, size: u32) -> (Vec<ViewRaw>, f32) {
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

/// An upper bound of how much the linear part `L` of `model` stretches a vector: the square
/// root of Gershgorin's bound on the largest eigenvalue of `L^T L` (exact for a rotation times
/// a scale, whose `L^T L` is diagonal).
fn linear_norm_bound(model: Mat4) -> f32 {
    let l = glam::Mat3::from_mat4(model);
    let g = l.transpose() * l;
    let rows = [g.row(0), g.row(1), g.row(2)];
    rows.iter()
        .map(|r| r.abs().element_sum())
        .fold(0.0, f32::max)
        .sqrt()
}

/// Object bounds are per mesh handle, in mesh coordinates.
pub fn build(frame: &FrameData, mesh_bounds: &[MeshBounds]) -> SceneRaw {
    let s = &frame.settings;
    let spheres: Vec<Sphere> = frame
        .objects
        .iter()
        .map(|o| {
            let b = mesh_bounds[o.mesh.0];
            Sphere::of_box(o.model, b.lo, b.hi)
        })
        .collect();
    // The accumulation pass's bound (`ViewRaw::bounds`): the tighter of the box's sphere and
    // the vertices' sphere around the box centre.
    let tight: Vec<[f32; 4]> = frame
        .objects
        .iter()
        .zip(&spheres)
        .map(|(o, box_sphere)| {
            let b = mesh_bounds[o.mesh.0];
            let centre = o.model.transform_point3(0.5 * (b.lo + b.hi));
            let radius = (b.reach * linear_norm_bound(o.model))
                .min(box_sphere.radius + box_sphere.centre.distance(centre));
            centre.extend(radius).to_array()
        })
        .collect();
    let scene = spheres
        .iter()
        .copied()
        .reduce(Sphere::union)
        .expect("a validated scene has at least one object");
    let cam = &frame.camera;
    let mut views = vec![view_raw(
        cam.proj * cam.view,
        Frustum {
            eye: cam.eye,
            perspective: true,
            axis: -cam.view.row(2).truncate(),
            texel: 0.0,
            near: 0.0,
            far: 0.0,
        },
    )];
    let mut lights = Vec::new();
    let mut light_layers = 0u32;
    for (l, &group) in frame.lights.iter().zip(&frame.light_groups) {
        let view_index = views.len() as u32;
        // This light's share of the N samples per texel (an environment's lights split them).
        let samples = s.samples.div_ceil(group.max(1)).max(1);
        match l {
            LightData::Directional(d) => {
                let v = ortho_view(scene, d.direction, s.light_size);
                lights.push(LightRaw {
                    kind: LIGHT_DIRECTIONAL,
                    first_view: view_index,
                    first_layer: light_layers,
                    faces: 1,
                    dir: d.direction.extend(0.0).to_array(),
                    colour: d.irradiance.extend(0.0).to_array(),
                    texel: v.texel,
                    focus_distance: 0.0,
                    samples,
                    pad0: 0.0,
                });
                views.push(v);
                light_layers += 1;
            }
            LightData::Point(p) => {
                let (faces, dist) = point_views(p.position, scene, s.light_size);
                lights.push(LightRaw {
                    kind: LIGHT_POINT,
                    first_view: view_index,
                    first_layer: light_layers,
                    faces: faces.len() as u32,
                    dir: p.position.extend(1.0).to_array(),
                    colour: p.intensity.extend(0.0).to_array(),
                    texel: faces[0].texel,
                    focus_distance: dist,
                    samples,
                    pad0: 0.0,
                });
                light_layers += faces.len() as u32;
                views.extend(faces);
            }
        }
    }
    let first_layer_view = views.len() as u32;
    let mut objects = Vec::new();
    let mut materials = Vec::new();
    let mut layers = 0u32;
    for (i, o) in frame.objects.iter().enumerate() {
        let mut raw = ObjectRaw {
            model: o.model.to_cols_array_2d(),
            id: i as u32 + 1,
            kind: OBJECT_OPAQUE,
            first_layer: 0,
            layers: 0,
            albedo: [0.0; 3],
            camera_layer: 0,
            eta: 0.0,
            roughness: 0.0,
            pad0: [0.0; 2],
            pad: [[0.0; 4]; 9],
        };
        match &o.kind {
            ObjectKind::Opaque(op) => {
                raw.albedo = op.albedo.to_array();
                materials.push(bytemuck::Zeroable::zeroed());
            }
            ObjectKind::Translucent {
                material,
                directions,
            } => {
                let k = directions.len() as u32;
                raw.kind = OBJECT_TRANSLUCENT;
                raw.first_layer = layers;
                raw.layers = k;
                raw.eta = material.medium.eta;
                raw.roughness = material.roughness;
                materials.push(MaterialRaw::new(&material.medium));
                for d in directions {
                    let mut v = ortho_view(spheres[i], *d, s.radiance_size);
                    v.object = i as u32;
                    v.bounds = tight[i];
                    v.object_first_layer = layers;
                    v.object_layers = k;
                    views.push(v);
                }
                layers += k;
            }
        }
        objects.push(raw);
    }
    // The camera layers follow every fixed layer, in object order.
    let first_camera_layer = layers;
    for (i, raw) in objects.iter_mut().enumerate() {
        if raw.kind != OBJECT_TRANSLUCENT {
            continue;
        }
        let mut v = camera_layer_view(cam, spheres[i], s.radiance_size);
        v.object = i as u32;
        v.bounds = tight[i];
        v.object_first_layer = raw.first_layer;
        v.object_layers = raw.layers;
        v.layer_kind = LAYER_CAMERA;
        views.push(v);
        raw.camera_layer = layers;
        layers += 1;
    }
    SceneRaw {
        views,
        objects,
        lights,
        materials,
        layers,
        first_camera_layer,
        light_layers,
        first_layer_view,
    }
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
        let v = camera_layer_view(&cam, s, 64);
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
