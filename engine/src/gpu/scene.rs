//! The scene's GPU tables of one frame, built from [`FrameData`] before anything is uploaded:
//! the view table (camera, light maps, fixed radiance layers, camera layers), the objects, the
//! lights with their share of the samples, the materials, the layer counts the targets are
//! sized by, and the radiance maps' atlas (`super::atlas`), whose tiles the layers' views map
//! onto.

use super::atlas::{MapLayout, MapRequest, ObjectMaps, PageLimits, Tile};
use super::mesh::MeshBounds;
use super::outline::Outlines;
use super::raw::{LightRaw, ObjectRaw, ViewRaw};
use super::views::{
    Frustum, Sphere, camera_layer_view, ortho_outline_view, ortho_view, point_views, view_axes,
    view_raw,
};
use crate::bssrdf::MaterialRaw;
use crate::extract::{FrameData, LightData, ObjectKind};
use glam::{Mat4, Vec3};
use lucent_formats::scene::MapDensity;
use lucent_formats::texture::UvTransform;
use lucent_shaders::constants::{
    LAYER_CAMERA, LIGHT_DIRECTIONAL, LIGHT_POINT, OBJECT_OPAQUE, OBJECT_TRANSLUCENT,
};

/// What building the tables needs besides the frame.
pub struct Shapes<'a> {
    /// Each mesh's bounds, by mesh handle, in mesh coordinates.
    pub bounds: &'a [MeshBounds],
    /// The meshes' outlines, which the fixed layers are fitted to.
    pub outlines: &'a mut Outlines,
    /// The last frame's radiance maps, whose sizes are kept while they still fit
    /// ([`MapLayout::new`]).
    pub previous: Option<&'a MapLayout>,
    /// The device's bounds on the atlas.
    pub limits: PageLimits,
    /// Bytes of `layers` light maps of `size` texels a side, with or without the entry tint
    /// (`super::targets::light_map_bytes`).
    pub light_map_bytes: fn(size: u32, layers: u32, entry_tint: bool) -> u64,
    /// Per texture of the scene, one over its mean colour (`crate::world::tint_scale`).
    pub tint_scales: &'a [Vec3],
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
    /// Each object's bounding sphere in world coordinates (centre, radius), indexed like
    /// `objects`: the radiance layers' `ViewRaw::bounds`, and the plan's measure of how far an
    /// object moved.
    pub bounds: Vec<[f32; 4]>,
    /// Total radiance layers over all translucent objects: the fixed ones (the sum of K), then
    /// one camera layer per translucent object.
    pub layers: u32,
    /// The first camera layer (= the number of fixed layers).
    pub first_camera_layer: u32,
    /// Light-map layers over all lights (one per directional light, one or six per point light).
    pub light_layers: u32,
    /// Index in `views` of the first radiance layer (after the camera and the light maps).
    pub first_layer_view: u32,
    /// The radiance layers' tiles and each object's texel size.
    pub maps: MapLayout,
    /// Whether a translucent object has a texture: then the light maps store the tint of the
    /// light entering at each texel ([`crate::world::EntryTint`]) beside its normal.
    pub entry_tint: bool,
}

/// The rows of the affine map a texture transform is, `uv' = (u_row . (u, v, 1), v_row . (u, v,
/// 1))`, read off the transform at the origin and the two unit points.
fn uv_rows(t: &UvTransform) -> [[f32; 4]; 2] {
    let o = t.apply([0.0, 0.0]);
    let eu = t.apply([1.0, 0.0]);
    let ev = t.apply([0.0, 1.0]);
    [
        [eu[0] - o[0], ev[0] - o[0], o[0], 0.0],
        [eu[1] - o[1], ev[1] - o[1], o[1], 0.0],
    ]
}

/// The scale of the stored radiance: the strongest irradiance any light gives at the scene
/// centre. Dividing by it keeps the radiance maps near 1 whatever the light units, far from the
/// ends of their range (2^-30 to 2^32, `inc/frame.wgsl`).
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

/// World units per screen pixel at the distance of `centre` from the camera.
fn pixel_size(frame: &FrameData, centre: Vec3) -> f32 {
    let cam = &frame.camera;
    let distance = centre.distance(cam.eye).max(1e-30);
    2.0 * distance * (cam.fov_y_rad * 0.5).tan() / frame.settings.size.1 as f32
}

/// Builds the tables; an error when the radiance maps cannot fit the budget or the device.
pub fn build(frame: &FrameData, shapes: &mut Shapes<'_>) -> Result<SceneRaw, String> {
    let s = &frame.settings;
    let mesh_bounds = shapes.bounds;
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
    let translucent: Vec<usize> = frame
        .objects
        .iter()
        .enumerate()
        .filter(|(_, o)| matches!(o.kind, ObjectKind::Translucent { .. }))
        .map(|(i, _)| i)
        .collect();
    // Each fixed layer's outline (along its view's axes) and its object's sizing.
    let mut outlines: Vec<Vec<[f32; 4]>> = Vec::new();
    let mut requests = Vec::new();
    for &i in &translucent {
        let o = &frame.objects[i];
        let ObjectKind::Translucent { directions, .. } = &o.kind else {
            unreachable!("filtered above")
        };
        let rects: Vec<[f32; 4]> = directions
            .iter()
            .map(|&d| {
                let (right, up) = view_axes(d);
                shapes.outlines.rect(o.mesh.0, o.model, right, up)
            })
            .collect();
        let centre = Vec3::new(tight[i][0], tight[i][1], tight[i][2]);
        requests.push(ObjectMaps {
            name: o.name.clone(),
            pixel: pixel_size(frame, centre),
            outlines: rects.iter().map(|r| (r[1] - r[0], r[3] - r[2])).collect(),
            diameter: 2.0 * tight[i][3],
        });
        outlines.push(rects);
    }
    let entry_tint = frame.objects.iter().any(|o| {
        matches!(&o.kind, ObjectKind::Translucent { material, .. } if material.texture.is_some())
    });
    let maps = match s.map_density {
        MapDensity::Screen => MapLayout::new(
            MapRequest {
                objects: requests,
                max_side: s.radiance_size,
                budget: u64::from(s.map_budget_mib) << 20,
                light_map_bytes: (shapes.light_map_bytes)(s.light_size, light_layers, entry_tint),
                limits: shapes.limits,
            },
            shapes.previous,
        )?,
        MapDensity::Uniform => MapLayout::uniform(
            requests.iter().map(|o| o.outlines.len() + 1).sum(),
            s.radiance_size,
            shapes.limits,
        )?,
    };
    let first_camera_layer = (maps.atlas.tiles.len() - translucent.len()) as u32;
    let with_tile = |mut v: ViewRaw, t: Tile, (width, height): (u32, u32)| {
        v.page = t.page;
        v.tile = [t.x, t.y, width, height];
        v
    };
    let mut objects = Vec::new();
    let mut materials = Vec::new();
    let mut layers = 0u32;
    let mut camera_views = Vec::new();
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
            texture: 0,
            pad0: 0.0,
            uv_u: [1.0, 0.0, 0.0, 0.0],
            uv_v: [0.0, 1.0, 0.0, 0.0],
            pad: [[0.0; 4]; 7],
        };
        match &o.kind {
            ObjectKind::Opaque(op) => {
                raw.albedo = op.albedo.to_array();
                if let Some(t) = op.texture {
                    raw.texture = t.texture as u32 + 1;
                    [raw.uv_u, raw.uv_v] = uv_rows(&t.transform);
                }
                materials.push(bytemuck::Zeroable::zeroed());
            }
            ObjectKind::Translucent {
                material,
                directions,
            } => {
                let nth = camera_views.len();
                let k = directions.len() as u32;
                raw.kind = OBJECT_TRANSLUCENT;
                raw.first_layer = layers;
                raw.layers = k;
                raw.eta = material.medium.eta;
                raw.roughness = material.roughness;
                raw.camera_layer = first_camera_layer + nth as u32;
                // The light-map pass writes the entry tint: the texture's colour times the
                // albedo field, here one over the texture's mean.
                if let Some(t) = material.texture {
                    raw.texture = t.texture as u32 + 1;
                    [raw.uv_u, raw.uv_v] = uv_rows(&t.transform);
                    raw.albedo = shapes.tint_scales[t.texture].to_array();
                }
                materials.push(MaterialRaw::new(&material.medium));
                let texel = maps.texels.get(nth).copied();
                for (j, d) in directions.iter().enumerate() {
                    let tile = maps.atlas.tiles[(layers + j as u32) as usize];
                    let size = (tile.width, tile.height);
                    let v = match texel {
                        Some(t) => ortho_outline_view(spheres[i], *d, outlines[nth][j], t, size),
                        None => ortho_view(spheres[i], *d, tile.width),
                    };
                    let mut v = with_tile(v, tile, size);
                    v.object = i as u32;
                    v.bounds = tight[i];
                    v.object_first_layer = layers;
                    v.object_layers = k;
                    views.push(v);
                }
                // The camera layers follow every fixed layer, in object order.
                let tile = maps.atlas.tiles[raw.camera_layer as usize];
                let (v, size) = camera_layer_view(cam, spheres[i], tile.width, texel);
                let mut v = with_tile(v, tile, size);
                v.object = i as u32;
                v.bounds = tight[i];
                v.object_first_layer = layers;
                v.object_layers = k;
                v.layer_kind = LAYER_CAMERA;
                camera_views.push(v);
                layers += k;
            }
        }
        objects.push(raw);
    }
    views.extend(camera_views);
    let layers = maps.atlas.tiles.len() as u32;
    Ok(SceneRaw {
        views,
        objects,
        lights,
        materials,
        bounds: tight,
        layers,
        first_camera_layer,
        light_layers,
        first_layer_view,
        maps,
        entry_tint,
    })
}
