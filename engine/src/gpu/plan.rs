//! The first of a frame's three steps (plan, upload, encode): what changed since the last frame
//! and so what this frame redoes, decided on plain data before anything is written to the GPU.
//!
//! What is redone when: light maps when a light or an object moves; a radiance layer's geometry
//! when its object or its view changes (a moved object's own layers, not the others'; every
//! layer when the atlas is packed anew); the accumulation restarts whenever anything that
//! changes its result changes (lights, their colours too, objects, materials, N, M, model,
//! seed, map sizes). The camera (but for the map density it sets), the output size, the
//! exposure and the depth bias never restart it. Where the change is a small motion of lights
//! or objects, the running mean keeps part of its history instead of restarting (`reuse`).
//! Unchanged data is never uploaded again.
//!
//! The camera layers (one per translucent object, seen from the camera: they fill what the K
//! fixed directions miss) are the exception: their geometry is made again and their
//! accumulation restarts when the camera moves, and only theirs.

use super::raw::ObjectRaw;
use super::reuse::{kept_history, motion};
use super::scene::{SceneRaw, accumulation_scale};
use crate::extract::FrameData;
use lucent_formats::scene::BssrdfModel;
use std::ops::Range;

/// Frames after which the accumulation stops (32 768 samples per texel at N = 32): the maps are
/// converged far earlier, and the stored mean (rounded to within 2^-16, `inc/frame.wgsl`) still
/// resolves a 1 / n update there.
pub const MAX_ACCUMULATED_FRAMES: u32 = 1024;

/// Settings that change what the accumulation pass computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccumKey {
    pub samples: u32,
    pub disk_points: u32,
    pub model: BssrdfModel,
    pub seed: u64,
    pub light_size: u32,
    pub radiance_size: u32,
    /// The most frames of history a motion keeps (`settings.history`).
    pub history: u32,
}

impl AccumKey {
    pub fn of(frame: &FrameData) -> AccumKey {
        let s = &frame.settings;
        AccumKey {
            samples: s.samples,
            disk_points: s.disk_points,
            model: s.model(),
            seed: s.seed,
            light_size: s.light_size,
            radiance_size: s.radiance_size,
            history: s.history,
        }
    }
}

/// What the GPU holds, to compare the next frame against: the scene tables and settings last
/// uploaded, and the frames summed so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Uploaded {
    /// The scene as built, its materials without their slab fields (which are filled only when
    /// the materials change, so that an unchanged scene costs no slab).
    pub scene: SceneRaw,
    pub accum: AccumKey,
    /// The identity of the background map (its allocation), 0 without one.
    pub background: usize,
    /// Frames summed into the fixed layers since their last restart.
    pub accumulated: u32,
    /// Frames summed into the camera layers since the camera last moved.
    pub camera_accumulated: u32,
    /// Frames rendered into the fixed and the camera layers since their last restart (more
    /// than the frames summed where a motion kept only part of the history): the index of
    /// each frame's sample rotations.
    pub sequence: u32,
    pub camera_sequence: u32,
    /// The scale the radiance maps hold their mean in ([`accumulation_scale`]), kept while the
    /// mean goes on.
    pub scale: f32,
}

/// Which of the scene's tables the upload step writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Uploads {
    /// The camera's view (view 0).
    pub camera_view: bool,
    /// The light maps' and the fixed layers' views.
    pub fixed_views: bool,
    /// The camera layers' views.
    pub camera_layer_views: bool,
    pub lights: bool,
    pub objects: bool,
    /// The materials and their slabs.
    pub materials: bool,
    /// The disk pattern (M or the seed changed).
    pub pattern: bool,
    pub background: bool,
}

/// What one frame does, in the order the encode step records it.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub uploads: Uploads,
    /// Every light map is rendered again.
    pub light_maps: bool,
    /// The radiance layers whose geometry is rendered again, in order: those whose view or
    /// object changed (a moved object's own layers, every camera layer when the camera moved,
    /// all on new targets).
    pub geometry_layers: Vec<u32>,
    /// The radiance layers that take this frame's samples: all while the fixed layers refine,
    /// then the camera layers alone, then none (both converged).
    pub accumulate_layers: Range<u32>,
    /// Frames already summed in the fixed layers (0: they restart) and in the camera layers.
    pub frames_before: u32,
    pub camera_frames_before: u32,
    /// The same counts after this frame.
    pub frames_after: u32,
    pub camera_frames_after: u32,
    /// The frames of history a motion kept (`frames_before` then, else 0).
    pub kept: u32,
    /// The index of this frame's sample rotations in the fixed and the camera layers.
    pub sequence: u32,
    pub camera_sequence: u32,
    /// The scale of the radiance maps' mean: the previous frame's while it goes on.
    pub accumulation_scale: f32,
}

impl Plan {
    /// The plan of a frame whose scene tables are `scene`, accumulation settings `accum` and
    /// background map `background` (an identity, 0 for none), after `previous` (`None`: the
    /// first frame on new targets, which does everything).
    pub fn new(
        previous: Option<&Uploaded>,
        scene: &SceneRaw,
        accum: AccumKey,
        background: usize,
    ) -> Plan {
        // Views: the camera (0), the light maps (1..nl), the fixed layers (nl..nc), the camera
        // layers (nc..).
        // A light added, removed or turned on or off moves the radiance layers' views in the
        // table, so the previous frame's are read at its own offsets.
        let offsets = |s: &SceneRaw| {
            let nl = s.first_layer_view as usize;
            (nl, nl + s.first_camera_layer as usize)
        };
        let (nl, nc) = offsets(scene);
        let changed = |f: &dyn Fn(&Uploaded) -> bool| previous.is_none_or(f);
        let moved_in_table = changed(&|o| offsets(&o.scene) != (nl, nc));
        let camera = changed(&|o| o.scene.views[0] != scene.views[0]);
        let light_views = changed(&|o| {
            let (onl, _) = offsets(&o.scene);
            o.scene.views[1..onl] != scene.views[1..nl]
        });
        let lights = changed(&|o| o.scene.lights != scene.lights);
        let objects = changed(&|o| o.scene.objects != scene.objects);
        let moved = changed(&|o| {
            !o.scene
                .objects
                .iter()
                .map(ObjectRaw::placement)
                .eq(scene.objects.iter().map(ObjectRaw::placement))
        });
        let layers = changed(&|o| {
            let (onl, onc) = offsets(&o.scene);
            o.scene.views[onl..onc] != scene.views[nl..nc]
        });
        let camera_layers = changed(&|o| {
            let (_, onc) = offsets(&o.scene);
            o.scene.views[onc..] != scene.views[nc..]
        });
        let materials = changed(&|o| o.scene.materials != scene.materials);
        let pattern =
            changed(&|o| (o.accum.disk_points, o.accum.seed) != (accum.disk_points, accum.seed));
        let settings = changed(&|o| o.accum != accum);

        // A light map holds what its view sees (positions, ids, normals), so only a moved view
        // or object renders it again; a light's colour or sample share, or an object's material,
        // changes the result, so it restarts the accumulation, but the maps stay.
        let redo_light_maps = light_views || moved;
        let redo_geometry = moved || layers;
        let restart =
            redo_light_maps || redo_geometry || objects || lights || materials || settings;
        // The camera layers hold what the fixed layers miss: they restart with them, and when
        // they move with the camera.
        let redo_camera_geometry = redo_geometry || camera_layers;
        // A layer's geometry is what its view sees of its object: only a layer whose view or
        // object changed is rendered again (with the same table shapes; else all are).
        let geometry_layers: Vec<u32> = match previous {
            Some(o)
                if o.scene.layers == scene.layers
                    && o.scene.first_camera_layer == scene.first_camera_layer
                    && o.scene.objects.len() == scene.objects.len() =>
            {
                let (onl, _) = offsets(&o.scene);
                (0..scene.layers)
                    .filter(|&l| {
                        let v = &scene.views[nl + l as usize];
                        let object = v.object as usize;
                        o.scene.views[onl + l as usize] != *v
                            || o.scene.objects[object].placement()
                                != scene.objects[object].placement()
                    })
                    .collect()
            }
            _ => (0..scene.layers).collect(),
        };
        // A motion of lights or objects keeps part of the fixed layers' history (`reuse`); the
        // camera layers keep theirs only while their views stand still.
        let kept = match previous {
            Some(o) if restart && !settings => motion(&o.scene, scene)
                .map_or(0, |rate| kept_history(rate, accum.history, o.accumulated)),
            _ => 0,
        };
        let (before, camera_before) = match previous {
            Some(o) if !restart => (
                o.accumulated,
                if redo_camera_geometry {
                    0
                } else {
                    o.camera_accumulated
                },
            ),
            Some(o) if kept > 0 => (
                kept,
                if camera || camera_layers {
                    0
                } else {
                    kept.min(o.camera_accumulated)
                },
            ),
            _ => (0, 0),
        };
        let go_on = |frames: u32, sequence: fn(&Uploaded) -> u32| match previous {
            Some(o) if frames > 0 => sequence(o),
            _ => 0,
        };
        let sequence = go_on(before, |o| o.sequence);
        let camera_sequence = go_on(camera_before, |o| o.camera_sequence);
        let scale = match previous {
            Some(o) if before > 0 || camera_before > 0 => o.scale,
            _ => accumulation_scale(scene),
        };
        let fixed_refine = before < MAX_ACCUMULATED_FRAMES;
        let camera_refine = camera_before < MAX_ACCUMULATED_FRAMES;
        let all = 0..scene.layers;
        let camera_only = scene.first_camera_layer..scene.layers;
        let has_camera_layers = !camera_only.is_empty();
        Plan {
            uploads: Uploads {
                camera_view: camera,
                fixed_views: light_views || layers || moved_in_table,
                camera_layer_views: camera_layers || moved_in_table,
                lights: lights && !scene.lights.is_empty(),
                objects,
                materials,
                pattern,
                background: changed(&|o| o.background != background),
            },
            light_maps: redo_light_maps && !scene.lights.is_empty(),
            geometry_layers,
            accumulate_layers: match (fixed_refine, camera_refine) {
                (true, _) => all,
                (false, true) => camera_only,
                (false, false) => 0..0,
            },
            frames_before: before,
            camera_frames_before: camera_before,
            frames_after: before + u32::from(fixed_refine),
            camera_frames_after: camera_before + u32::from(camera_refine && has_camera_layers),
            kept,
            sequence,
            camera_sequence,
            accumulation_scale: scale,
        }
    }

    /// What the GPU holds after this frame's upload and encode.
    pub fn uploaded(&self, scene: SceneRaw, accum: AccumKey, background: usize) -> Uploaded {
        Uploaded {
            scene,
            accum,
            background,
            accumulated: self.frames_after,
            camera_accumulated: self.camera_frames_after,
            sequence: self.sequence + (self.frames_after - self.frames_before),
            camera_sequence: self.camera_sequence
                + (self.camera_frames_after - self.camera_frames_before),
            scale: self.accumulation_scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builder::{SceneBuilder, camera, icosphere, preset};
    use crate::extract::{LightData, extract};
    use crate::gpu::atlas::PageLimits;
    use crate::gpu::mesh::MeshBounds;
    use crate::gpu::outline::Outlines;
    use crate::gpu::reuse::{REUSE_LAG, TURN_WEIGHT};
    use crate::gpu::scene::Shapes;
    use crate::gpu::targets::light_map_bytes;
    use crate::world::DirectionalLight;
    use glam::Vec3;
    use lucent_formats::scene::{Light, Transform};

    /// A marble sphere and an opaque floor under one directional light.
    fn scene() -> crate::world::Scene {
        scene_with(lucent_formats::material::Material::Opaque {
            albedo: [0.5; 3],
            texture: None,
        })
    }

    /// The marble sphere and a floor of `floor`.
    fn scene_with(floor_material: lucent_formats::material::Material) -> crate::world::Scene {
        let (positions, triangles) = icosphere(2);
        let floor = Transform {
            translation: [0.0, -1.5, 0.0],
            ..Transform::default()
        };
        SceneBuilder::new(10.0, camera([0.0, 1.0, 6.0], [0.0; 3], 35.0))
            .object_from_slices(
                "ball",
                &positions,
                &triangles,
                preset("marble"),
                Transform::default(),
            )
            .object_from_slices("floor", &positions, &triangles, floor_material, floor)
            .light(Light::Directional {
                direction: [0.3, 1.0, 0.5],
                color: [1.0; 3],
                irradiance: 2.0,
                enabled: true,
            })
            .build()
            .expect("a valid scene")
    }

    /// The tables of `frame` after those `held` (which the map sizes are kept from).
    fn tables_after(frame: &FrameData, held: Option<&Uploaded>) -> SceneRaw {
        let unit = MeshBounds {
            lo: Vec3::splat(-1.0),
            hi: Vec3::splat(1.0),
            reach: 3f32.sqrt(),
        };
        let meshes = scene().assets.meshes;
        super::super::scene::build(
            frame,
            &mut Shapes {
                bounds: &[unit; 2],
                outlines: &mut Outlines::new(meshes.iter().map(|m| m.as_ref())),
                previous: held.map(|u| &u.scene.maps),
                limits: PageLimits {
                    max_side: 8192,
                    max_pages: 256,
                },
                light_map_bytes,
                tint_scales: &[],
            },
        )
        .expect("the maps fit")
    }

    fn tables(frame: &FrameData) -> SceneRaw {
        tables_after(frame, None)
    }

    /// Plans `frames` frames of an unchanged scene, then one of `next`.
    fn after(frames: u32, first: &FrameData, next: &FrameData) -> Plan {
        let mut held: Option<Uploaded> = None;
        for _ in 0..frames {
            let t = tables_after(first, held.as_ref());
            let plan = Plan::new(held.as_ref(), &t, AccumKey::of(first), 0);
            held = Some(plan.uploaded(t, AccumKey::of(first), 0));
        }
        let t = tables_after(next, held.as_ref());
        Plan::new(held.as_ref(), &t, AccumKey::of(next), 0)
    }

    #[test]
    fn the_first_frame_does_everything() {
        let frame = extract(&scene());
        let t = tables(&frame);
        let plan = Plan::new(None, &t, AccumKey::of(&frame), 0);
        assert!(plan.light_maps);
        assert_eq!(plan.geometry_layers, (0..t.layers).collect::<Vec<_>>());
        assert_eq!(plan.accumulate_layers, 0..t.layers);
        assert_eq!((plan.frames_before, plan.frames_after), (0, 1));
        assert_eq!(plan.camera_frames_after, 1);
        let u = plan.uploads;
        assert!(u.camera_view && u.fixed_views && u.camera_layer_views && u.lights);
        assert!(u.objects && u.materials && u.pattern && u.background);
    }

    #[test]
    fn an_unchanged_frame_only_accumulates() {
        let frame = extract(&scene());
        let plan = after(3, &frame, &frame);
        assert_eq!(plan.uploads, Uploads::default());
        assert!(!plan.light_maps);
        assert!(plan.geometry_layers.is_empty());
        assert_eq!(plan.accumulate_layers, 0..tables(&frame).layers);
        assert_eq!((plan.frames_before, plan.frames_after), (3, 4));
        assert_eq!(
            (plan.camera_frames_before, plan.camera_frames_after),
            (3, 4)
        );
    }

    #[test]
    fn a_camera_move_restarts_only_the_camera_layers() {
        let mut s = scene();
        let first = extract(&s);
        s.camera_mut().eye = Vec3::new(1.0, 2.0, 6.0);
        let moved = extract(&s);
        let t = tables(&moved);
        let plan = after(5, &first, &moved);
        assert!(plan.uploads.camera_view && plan.uploads.camera_layer_views);
        assert!(!plan.uploads.fixed_views && !plan.uploads.objects && !plan.light_maps);
        assert_eq!(
            plan.geometry_layers,
            (t.first_camera_layer..t.layers).collect::<Vec<_>>()
        );
        assert_eq!(plan.frames_before, 5);
        assert_eq!(plan.camera_frames_before, 0);
    }

    #[test]
    fn a_moved_object_renders_only_its_own_layers_again() {
        let first = extract(&scene_with(preset("marble")));
        let t = tables(&first);
        assert_eq!(t.objects.iter().filter(|o| o.layers > 0).count(), 2);
        let mut moved = first.clone();
        moved.objects[1].model = glam::Mat4::from_translation(Vec3::new(0.3, -1.5, 0.0));
        let plan = after(5, &first, &moved);
        let t = tables(&moved);
        let o = &t.objects[1];
        let mut own: Vec<u32> = (o.first_layer..o.first_layer + o.layers).collect();
        own.push(o.camera_layer);
        assert_eq!(plan.geometry_layers, own);
        // Its light maps are rendered again (it casts shadows), and the light they carry
        // restarts the accumulation.
        assert!(plan.light_maps && plan.uploads.objects);
        assert_eq!(plan.frames_before, 0);
    }

    #[test]
    fn a_new_sample_count_restarts_without_new_maps() {
        let mut s = scene();
        let first = extract(&s);
        s.settings.samples += 1;
        let plan = after(5, &first, &extract(&s));
        assert!(!plan.light_maps && plan.geometry_layers.is_empty());
        assert!(!plan.uploads.pattern);
        assert_eq!((plan.frames_before, plan.camera_frames_before), (0, 0));
    }

    /// The plan after 5 frames of the scene and one with its directional light changed by
    /// `change`.
    fn after_light_change(change: impl Fn(&mut DirectionalLight)) -> Plan {
        let mut first = extract(&scene());
        first.settings.history = 16;
        let mut changed = first.clone();
        let LightData::Directional(d) = &mut changed.lights[0] else {
            panic!("the scene's light is directional");
        };
        change(d);
        after(5, &first, &changed)
    }

    #[test]
    fn a_light_colour_restarts_without_new_light_maps() {
        let plan = after_light_change(|d| d.irradiance *= 0.5);
        assert!(plan.uploads.lights && !plan.uploads.fixed_views);
        assert!(!plan.light_maps && plan.geometry_layers.is_empty());
        assert_eq!(plan.frames_before, 0);
    }

    #[test]
    fn a_moved_light_renders_its_maps_again() {
        let plan = after_light_change(|d| d.direction = Vec3::new(-0.3, 1.0, 0.2).normalize());
        assert!(plan.light_maps && plan.uploads.fixed_views && plan.uploads.lights);
        assert!(plan.geometry_layers.is_empty());
        assert_eq!(plan.frames_before, 0);
    }

    /// The direction of the scene's light turned by `degrees` about the vertical.
    fn turned(degrees: f32) -> impl Fn(&mut DirectionalLight) {
        move |d| d.direction = glam::Quat::from_rotation_y(degrees.to_radians()) * d.direction
    }

    #[test]
    fn a_small_turn_of_the_light_keeps_part_of_the_history() {
        // A twentieth of a degree a frame about the vertical turns the light's direction by
        // 0.00087 rad times its horizontal part, weighed as a turn: 5 frames trail by the lag
        // allowed, all 5 summed are kept.
        let plan = after_light_change(turned(0.05));
        assert!(plan.light_maps);
        let d = Vec3::new(0.3, 1.0, 0.5).normalize();
        let by_lag = |degrees: f32| {
            let turn = (d.x * d.x + d.z * d.z).sqrt() * degrees.to_radians();
            (REUSE_LAG / (TURN_WEIGHT * turn)).floor() as u32
        };
        assert_eq!(by_lag(0.05), 5, "the scene's geometry as the test assumes");
        assert_eq!(
            (plan.kept, plan.frames_before, plan.frames_after),
            (5, 5, 6)
        );
        // The sample rotations go on from the frames rendered, not from the history kept.
        assert_eq!((plan.sequence, plan.camera_sequence), (5, 5));
        // A tenth of a degree allows 2 frames, too few to keep; a degree none.
        assert_eq!(by_lag(0.1), 2);
        for quick in [0.1, 1.0] {
            let plan = after_light_change(turned(quick));
            assert_eq!((plan.kept, plan.frames_before, plan.sequence), (0, 0, 0));
        }
    }

    #[test]
    fn a_small_move_of_an_object_keeps_part_of_the_history() {
        let mut first = extract(&scene_with(preset("marble")));
        first.settings.history = 16;
        let mut moved = first.clone();
        let floor = moved.objects[1].model;
        moved.objects[1].model = glam::Mat4::from_translation(Vec3::new(0.01, 0.0, 0.0)) * floor;
        let plan = after(20, &first, &moved);
        let t = tables(&first);
        // The floor's sphere (the unit box's around its centre) moves by 0.01 over its radius.
        let expected = (REUSE_LAG * t.bounds[1][3] / 0.01).floor() as u32;
        assert!(expected < 20);
        assert_eq!((plan.kept, plan.frames_before), (expected, expected));
        assert_eq!(plan.sequence, 20);
        assert!(plan.light_maps && !plan.geometry_layers.is_empty());
        // A scene that keeps no history restarts.
        let mut none = moved.clone();
        none.settings.history = 0;
        let mut first_none = first.clone();
        first_none.settings.history = 0;
        let plan = after(20, &first_none, &none);
        assert_eq!((plan.kept, plan.frames_before, plan.sequence), (0, 0, 0));
    }

    #[test]
    fn a_change_of_material_is_no_motion_and_restarts() {
        let mut s = scene_with(preset("marble"));
        s.settings.history = 16;
        let first = extract(&s);
        let floor = s.object_named("floor").expect("the floor");
        s.set_material(floor, &preset("skin1"))
            .expect("a translucent material");
        let plan = after(20, &first, &extract(&s));
        assert_eq!((plan.kept, plan.frames_before), (0, 0));
    }

    #[test]
    fn a_converged_scene_stops_accumulating() {
        let frame = extract(&scene());
        let plan = after(MAX_ACCUMULATED_FRAMES, &frame, &frame);
        assert!(plan.accumulate_layers.is_empty());
        assert_eq!(plan.frames_after, MAX_ACCUMULATED_FRAMES);
        assert_eq!(plan.camera_frames_after, MAX_ACCUMULATED_FRAMES);
    }
}
