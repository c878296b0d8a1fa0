//! The ECS world: loading a scene file spawns one entity per object, light and camera, with
//! plain-data components. Systems (camera control, reload, toggles) change components; the
//! renderers never see the world, only what [`crate::extract`] copies out of it.

use glam::{EulerRot, Mat4, Quat, Vec3};
use lucent_formats::material::{Medium, Resolved};
use lucent_formats::mesh::{GltfPrimitive, Mesh, Topology};
use lucent_formats::scene::{self, BssrdfModel, Light, SceneFile, Settings, TextureUse};
use lucent_formats::texture::Texture;
use std::path::Path;
use std::sync::Arc;

/// Index of a mesh in [`Assets::meshes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MeshHandle(pub usize);

/// An object of a loaded scene, as a host names it to change it ([`Scene::objects`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ObjectId(hecs::Entity);

/// Display name of an object.
#[derive(Debug, Clone)]
pub struct Name(pub String);

/// Object-to-world placement: uniform scale, rotation, translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: f32,
}

impl Transform {
    /// Whether the transform places an object: finite, a rotation that normalises (of length
    /// above 0) and a scale above 0.
    pub fn is_placement(&self) -> bool {
        self.translation.is_finite()
            && self.rotation.is_finite()
            && self.rotation.length_squared() > 0.0
            && self.scale.is_finite()
            && self.scale > 0.0
    }

    /// The placement a scene file writes: Euler angles in degrees applied x, then y, then z.
    pub fn from_file(t: &scene::Transform) -> Transform {
        let r = t.rotation_deg.map(f32::to_radians);
        Transform {
            translation: Vec3::from(t.translation),
            rotation: Quat::from_euler(EulerRot::ZYX, r[2], r[1], r[0]),
            scale: t.scale,
        }
    }

    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(
            Vec3::splat(self.scale),
            self.rotation,
            self.translation,
        )
    }
}

/// A translucent material with coefficients already converted to scene units (per unit length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Translucent {
    /// Coefficients per scene unit: per-mm values times the scene's `unit_mm`.
    pub medium: Medium,
    /// GGX roughness of the specular reflection.
    pub roughness: f32,
    /// A texture that varies the colour over the surface (one of [`Assets::textures`], at the
    /// mesh's texture coordinates): the medium's coefficients are those of the texture's mean
    /// colour, and the light entering at a point is scaled by the texture's colour there over
    /// that mean ([`EntryTint`]). Where the colour changes little over a scattering range, the
    /// object shows the texture's colour; across sharper changes the scattering blurs it, as
    /// light entering through a stained spot leaves around it.
    pub texture: Option<TextureUse>,
}

/// The scale of the light entering a translucent object through its texture: at texture
/// coordinates `uv`, the texture's colour there over its mean colour, per channel (0 in a channel
/// the texture leaves black everywhere). Its mean over the texture is 1, so the texture moves
/// light from place to place without changing the coefficients' brightness on average. The
/// real-time renderer computes the same in its light-map pass (`lightmap.wgsl`).
#[derive(Debug, Clone)]
pub struct EntryTint {
    texture: Arc<Texture>,
    transform: lucent_formats::texture::UvTransform,
    /// [`tint_scale`] of the texture, taken once.
    scale: Vec3,
}

impl EntryTint {
    pub fn new(
        texture: Arc<Texture>,
        transform: lucent_formats::texture::UvTransform,
    ) -> EntryTint {
        let scale = tint_scale(&texture);
        EntryTint {
            texture,
            transform,
            scale,
        }
    }

    /// The tint at the mesh's texture coordinates `uv`.
    pub fn at(&self, uv: [f32; 2]) -> Vec3 {
        let c = self.texture.sample(self.transform.apply(uv));
        Vec3::new(c[0], c[1], c[2]) * self.scale
    }
}

/// Per channel, one over the texture's mean colour (0 where the mean is 0): what the texture's
/// colour is multiplied by to give [`EntryTint`].
pub fn tint_scale(texture: &Texture) -> Vec3 {
    Vec3::from(texture.mean().map(|m| if m > 0.0 { 1.0 / m } else { 0.0 }))
}

/// An opaque Lambertian material: `albedo` times the colour of `texture` (one of
/// [`Assets::textures`]) at the mesh's texture coordinates, where it has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opaque {
    pub albedo: Vec3,
    pub texture: Option<TextureUse>,
}

/// Radiance-map camera directions of a translucent object (unit vectors, world space; the
/// maps look along `-direction`, i.e. the camera sits on the `direction` side).
#[derive(Debug, Clone, PartialEq)]
pub struct RadianceDirections(pub Vec<Vec3>);

/// A distant light; `direction` is the unit vector towards the light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalLight {
    pub direction: Vec3,
    /// Irradiance on a surface perpendicular to the light (linear RGB).
    pub irradiance: Vec3,
}

/// An isotropic point light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    /// Radiant intensity per steradian (linear RGB).
    pub intensity: Vec3,
}

/// An environment: its directional lights (already multiplied by the scale) and background map.
#[derive(Debug, Clone)]
pub struct EnvironmentLight {
    pub lights: Vec<DirectionalLight>,
    pub background: Option<Arc<lucent_formats::image::HdrImage>>,
}

/// Whether a light contributes (the player toggles it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Enabled(pub bool);

/// The camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
}

/// Loaded meshes, shared by entities.
#[derive(Debug, Default)]
pub struct Assets {
    pub meshes: Vec<Arc<Mesh>>,
    /// Per mesh, its edge statistics (for warnings).
    pub topology: Vec<Topology>,
    /// The decoded textures materials use.
    pub textures: Vec<Arc<Texture>>,
}

impl Assets {
    /// Adds a mesh with its edge statistics; its handle is the index it gets.
    pub(crate) fn push(&mut self, mesh: impl Into<Arc<Mesh>>) {
        let mesh = mesh.into();
        self.topology.push(mesh.topology());
        self.meshes.push(mesh);
    }
}

/// Why [`Scene::set_material`] or [`Scene::spawn_object`] changed nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjectChangeError {
    #[error("no object of this scene has that id")]
    NoObject,
    #[error(transparent)]
    Material(#[from] lucent_formats::material::MaterialError),
    #[error(
        "object \"{name}\" is {is}; a material change keeps an object's kind (expected a {is} material)"
    )]
    Kind { name: String, is: &'static str },
    #[error("{0}")]
    Model(String),
    #[error(
        "object \"{name}\": the transform is not a placement (expected finite values, a rotation \
         of length above 0 and a scale above 0)"
    )]
    Placement { name: String },
    #[error("the scene has {limit} objects, the most a scene may have")]
    TooManyObjects { limit: usize },
}

/// A loaded scene: the world plus what is global to it.
pub struct Scene {
    /// The entities; an implementation detail: the renderers read [`crate::extract::extract`],
    /// hosts change the scene through [`crate::systems`] and the methods here.
    pub(crate) world: hecs::World,
    pub assets: Assets,
    pub settings: Settings,
    pub unit_mm: f32,
    pub file: SceneFile,
    /// Human-readable warnings found while loading (open translucent meshes, ...).
    pub warnings: Vec<String>,
}

impl Scene {
    /// Loads and validates a scene file and everything it references.
    pub fn load(path: &Path) -> lucent_formats::Result<Scene> {
        Scene::from_file(scene::load(path)?)
    }

    /// Loads a scene posed by its animations at `pose` (`None`: as [`Scene::load`]); see
    /// [`scene::load_posed`].
    pub fn load_posed(
        path: &Path,
        pose: Option<lucent_formats::animation::Pose>,
    ) -> lucent_formats::Result<Scene> {
        Scene::from_file(scene::load_posed(path, pose)?)
    }

    /// Spawns the world of an already validated scene file (meshes and maps are loaded here).
    pub fn from_file(file: SceneFile) -> lucent_formats::Result<Scene> {
        let mut assets = Assets {
            textures: file.textures.clone(),
            ..Assets::default()
        };
        let mut handles = Vec::with_capacity(file.scene.objects.len());
        let mut meshes = file.mesh_loader();
        let mut loaded: std::collections::HashMap<(&Path, Option<GltfPrimitive>), usize> =
            Default::default();
        for (i, object) in file.scene.objects.iter().enumerate() {
            let key = (file.mesh_paths[i].as_path(), object.primitive);
            let handle = match loaded.get(&key) {
                Some(&h) => h,
                None => {
                    assets.push(meshes.load(key.0, object.primitive)?);
                    loaded.insert(key, assets.meshes.len() - 1);
                    assets.meshes.len() - 1
                }
            };
            file.check_placement(i, assets.meshes[handle].bounds())?;
            handles.push(handle);
        }
        Scene::spawn(file, assets, &handles)
    }

    /// Spawns the world of a validated scene whose object `i` has the mesh
    /// `assets.meshes[handles[i]]`, already checked by [`SceneFile::check_placement`]: warns
    /// about open translucent meshes, spawns the entities and loads environment backgrounds.
    pub(crate) fn spawn(
        file: SceneFile,
        assets: Assets,
        handles: &[usize],
    ) -> lucent_formats::Result<Scene> {
        let mut world = hecs::World::new();
        let mut warnings = file.warnings.clone();
        let s = &file.scene;
        for (i, object) in s.objects.iter().enumerate() {
            let path = &file.mesh_paths[i];
            let handle = handles[i];
            let transform = Transform::from_file(&object.transform);
            let name = Name(file.object_name(i));
            let entity = world.spawn((name.clone(), MeshHandle(handle), transform));
            let degenerate = assets.topology[handle].degenerate_triangles;
            if degenerate > 0 {
                let triangles = assets.meshes[handle].indices.len();
                let which = if degenerate == triangles {
                    format!(
                        "all {triangles} triangles of mesh {} have zero area, so the object covers no pixel",
                        path.display()
                    )
                } else {
                    format!(
                        "{degenerate} of the {triangles} triangles of mesh {} have zero area and cover no pixel",
                        path.display()
                    )
                };
                warnings.push(format!(
                    "object \"{}\": {which}: their vertices coincide or lie on a line (a repeated vertex, a face of fewer than three vertices, or a node scaled by 0)",
                    name.0
                ));
            }
            let mut texture = file.object_textures[i];
            if texture.is_some() && assets.meshes[handle].uvs.is_none() {
                warnings.push(format!(
                    "object \"{}\": texture ignored: mesh {} has no texture coordinates",
                    name.0,
                    path.display()
                ));
                texture = None;
            }
            match file.materials[i] {
                Resolved::Translucent { medium, roughness } => {
                    let topo = assets.topology[handle];
                    if !topo.is_closed() {
                        warnings.push(format!(
                            "object \"{}\": mesh {} is not closed ({} boundary, {} non-manifold edges); subsurface light may leak at those edges",
                            name.0,
                            path.display(),
                            topo.boundary_edges,
                            topo.non_manifold_edges
                        ));
                    }
                    let dirs = object
                        .directions
                        .vectors()
                        .into_iter()
                        .map(Vec3::from)
                        .collect();
                    world
                        .insert(
                            entity,
                            (
                                Translucent {
                                    medium: medium.scaled(s.unit_mm),
                                    roughness,
                                    texture,
                                },
                                RadianceDirections(dirs),
                            ),
                        )
                        .expect("entity was just spawned");
                }
                Resolved::Opaque { albedo } => {
                    world
                        .insert_one(
                            entity,
                            Opaque {
                                albedo: Vec3::from(albedo),
                                texture,
                            },
                        )
                        .expect("entity was just spawned");
                }
            }
        }
        for (i, light) in s.lights.iter().enumerate() {
            let enabled = Enabled(light.enabled());
            match light {
                Light::Directional {
                    direction,
                    color,
                    irradiance,
                    ..
                } => {
                    world.spawn((
                        DirectionalLight {
                            direction: Vec3::from(*direction).normalize(),
                            irradiance: Vec3::from(*color) * *irradiance,
                        },
                        enabled,
                    ));
                }
                Light::Point {
                    position,
                    color,
                    intensity,
                    ..
                } => {
                    world.spawn((
                        PointLight {
                            position: Vec3::from(*position),
                            intensity: Vec3::from(*color) * *intensity,
                        },
                        enabled,
                    ));
                }
                Light::Environment {
                    background, scale, ..
                } => {
                    let env = file.environments[i]
                        .as_ref()
                        .expect("validation loads every environment light list");
                    let background = match background {
                        Some(bg) => {
                            let path = file.resolve(bg);
                            let map = lucent_formats::image::read_exr(&path)?;
                            lucent_formats::image::check_map(&map, &path)?;
                            Some(Arc::new(map))
                        }
                        None => None,
                    };
                    let lights = env
                        .lights
                        .iter()
                        .map(|l| DirectionalLight {
                            direction: Vec3::from(l.direction).normalize(),
                            irradiance: Vec3::from(l.irradiance) * *scale,
                        })
                        .collect();
                    world.spawn((EnvironmentLight { lights, background }, enabled));
                }
            }
        }
        let c = &s.camera;
        world.spawn((Camera {
            eye: Vec3::from(c.eye),
            target: Vec3::from(c.target),
            up: Vec3::from(c.up),
            fov_y_deg: c.fov_y_deg,
        },));
        let mut scene = Scene {
            world,
            assets,
            settings: s.settings.clone(),
            unit_mm: s.unit_mm,
            file,
            warnings,
        };
        let model = match scene.settings.model {
            Some(chosen) => chosen,
            None => scene.faithful_model(),
        };
        scene
            .check_model(model)
            .map_err(|message| lucent_formats::Error::Invalid {
                path: scene.file.path.clone(),
                message,
            })?;
        scene.settings.model = Some(model);
        Ok(scene)
    }

    /// The model of a scene that chooses none: the first of [`BssrdfModel::FAITHFUL`] that
    /// renders every translucent object (the last is a dipole, which renders every medium),
    /// with a warning naming what made it pass over a more faithful one.
    fn faithful_model(&mut self) -> BssrdfModel {
        let mut passed_over = Vec::new();
        let chosen = BssrdfModel::FAITHFUL
            .into_iter()
            .find(|&model| match self.check_model(model) {
                Ok(()) => true,
                Err(why) => {
                    passed_over.push(why);
                    false
                }
            })
            .unwrap_or(BssrdfModel::FAITHFUL[BssrdfModel::FAITHFUL.len() - 1]);
        for why in passed_over {
            self.warnings.push(format!(
                "settings.model: {why}; the scene, which chooses no model, is rendered with the \
                 {} model (set settings.model to choose one)",
                chosen.name()
            ));
        }
        chosen
    }

    /// Whether `model` can render every translucent object (the tabulated model covers a range
    /// of albedos and indices): an error naming an object it cannot, and why.
    pub fn check_model(&self, model: BssrdfModel) -> Result<(), String> {
        for (name, t) in self.world.query::<(&Name, &Translucent)>().iter() {
            crate::bssrdf::check_model(model, &t.medium).map_err(|e| {
                format!(
                    "object \"{}\": material: {e}; model {} cannot render it (the dipoles \
                     can)",
                    name.0,
                    model.name()
                )
            })?;
        }
        Ok(())
    }

    /// The camera (every scene has exactly one).
    pub fn camera(&self) -> Camera {
        *self
            .world
            .query::<&Camera>()
            .iter()
            .next()
            .expect("every loaded scene spawns a camera")
    }

    /// The scene's objects with their names, in file order (the order of
    /// [`crate::extract::FrameData::objects`]); a spawned object comes after them, or where the
    /// id it was given (a removed light's or object's) falls.
    pub fn objects(&self) -> Vec<(ObjectId, String)> {
        let mut objects: Vec<(hecs::Entity, String)> = self
            .world
            .query::<(hecs::Entity, &Name, &MeshHandle)>()
            .iter()
            .map(|(e, name, _)| (e, name.0.clone()))
            .collect();
        objects.sort_by_key(|(e, _)| e.id());
        objects
            .into_iter()
            .map(|(e, name)| (ObjectId(e), name))
            .collect()
    }

    /// The first object named `name`.
    pub fn object_named(&self, name: &str) -> Option<ObjectId> {
        self.objects()
            .into_iter()
            .find(|(_, n)| n == name)
            .map(|(id, _)| id)
    }

    /// Where an object is placed; `None` for an id that is not an object of this scene.
    pub fn transform(&self, id: ObjectId) -> Option<Transform> {
        self.world
            .get::<&Transform>(id.0)
            .ok()
            .filter(|_| self.world.get::<&MeshHandle>(id.0).is_ok())
            .map(|t| *t)
    }

    /// Places an object anew; `false` (and nothing changed) for an id that is not an object of
    /// this scene or a transform that is not finite with a scale above 0. The renderers redo only
    /// what the move affects: the light maps and the object's own radiance maps; the other
    /// objects keep their maps (their accumulation restarts, since the light reaching them may
    /// have changed).
    pub fn set_transform(&mut self, id: ObjectId, transform: Transform) -> bool {
        if !transform.is_placement() || self.world.get::<&MeshHandle>(id.0).is_err() {
            return false;
        }
        match self.world.get::<&mut Transform>(id.0) {
            Ok(mut t) => {
                *t = Transform {
                    rotation: transform.rotation.normalize(),
                    ..transform
                };
                true
            }
            Err(_) => false,
        }
    }

    /// Gives an object another material of its kind, resolved as a scene file's is (presets,
    /// coefficients per mm, the look form, with the object's texture kept) and checked against
    /// the scene's BSSRDF model; nothing changes on an error. The renderers keep every map (the
    /// light maps and the radiance maps hold where light enters and leaves, not what the medium
    /// does with it) and restart the accumulation, the only pass that reads the material.
    pub fn set_material(
        &mut self,
        id: ObjectId,
        material: &lucent_formats::material::Material,
    ) -> Result<(), ObjectChangeError> {
        let name = self
            .world
            .get::<&Name>(id.0)
            .ok()
            .filter(|_| self.world.get::<&MeshHandle>(id.0).is_ok())
            .map(|n| n.0.clone())
            .ok_or(ObjectChangeError::NoObject)?;
        let translucent = self.world.get::<&Translucent>(id.0).ok().map(|t| t.texture);
        let opaque = self.world.get::<&Opaque>(id.0).ok().map(|o| o.texture);
        let texture = translucent.or(opaque).flatten();
        let resolved = self.resolve_material(&name, texture, material)?;
        let kind = |is: &'static str| ObjectChangeError::Kind {
            name: name.clone(),
            is,
        };
        match (resolved, translucent.is_some()) {
            (Resolved::Translucent { medium, roughness }, true) => {
                let mut t = self
                    .world
                    .get::<&mut Translucent>(id.0)
                    .expect("the object is translucent");
                t.medium = medium;
                t.roughness = roughness;
            }
            (Resolved::Opaque { albedo }, false) => {
                self.world
                    .get::<&mut Opaque>(id.0)
                    .expect("the object is opaque")
                    .albedo = Vec3::from(albedo);
            }
            (Resolved::Translucent { .. }, false) => return Err(kind("opaque")),
            (Resolved::Opaque { .. }, true) => return Err(kind("translucent")),
        }
        Ok(())
    }

    /// `material` resolved for object `name` with its `texture` (its mean colour), a medium
    /// scaled to scene units and checked against the scene's model.
    fn resolve_material(
        &self,
        name: &str,
        texture: Option<TextureUse>,
        material: &lucent_formats::material::Material,
    ) -> Result<Resolved, ObjectChangeError> {
        let mean = texture.map(|t| self.assets.textures[t.texture].mean());
        let resolved = material.resolve(&format!("object \"{name}\" material"), mean)?;
        let Resolved::Translucent { medium, roughness } = resolved else {
            return Ok(resolved);
        };
        let medium = medium.scaled(self.unit_mm);
        let model = self.settings.model();
        crate::bssrdf::check_model(model, &medium).map_err(|why| {
            ObjectChangeError::Model(format!(
                "object \"{name}\" material: {why}; model {} cannot render it",
                model.name()
            ))
        })?;
        Ok(Resolved::Translucent { medium, roughness })
    }

    /// Adds an object: another instance of the mesh `like` is drawn with (so no mesh is
    /// loaded or uploaded), named `name`, placed by `transform`, of `material` (resolved and
    /// checked as [`Scene::set_material`] does; no texture; a translucent one with the default
    /// radiance-map directions). Refused for an id that is not an object, a transform that is not
    /// a placement, past the scene format's limit on objects, or for a material that does not
    /// resolve; nothing changes then. The renderer renders every map again (the atlas is packed
    /// anew for the new object's maps) and restarts the accumulation.
    pub fn spawn_object(
        &mut self,
        name: &str,
        like: ObjectId,
        material: &lucent_formats::material::Material,
        transform: Transform,
    ) -> Result<ObjectId, ObjectChangeError> {
        let mesh = *self
            .world
            .get::<&MeshHandle>(like.0)
            .map_err(|_| ObjectChangeError::NoObject)?;
        if !transform.is_placement() {
            return Err(ObjectChangeError::Placement {
                name: name.to_string(),
            });
        }
        let limit = lucent_formats::limits::MAX_OBJECTS;
        if self.objects().len() >= limit {
            return Err(ObjectChangeError::TooManyObjects { limit });
        }
        let resolved = self.resolve_material(name, None, material)?;
        let transform = Transform {
            rotation: transform.rotation.normalize(),
            ..transform
        };
        let entity = self.world.spawn((Name(name.to_string()), mesh, transform));
        let inserted = match resolved {
            Resolved::Translucent { medium, roughness } => {
                let directions = scene::Directions::default()
                    .vectors()
                    .into_iter()
                    .map(Vec3::from)
                    .collect();
                self.world.insert(
                    entity,
                    (
                        Translucent {
                            medium,
                            roughness,
                            texture: None,
                        },
                        RadianceDirections(directions),
                    ),
                )
            }
            Resolved::Opaque { albedo } => self.world.insert_one(
                entity,
                Opaque {
                    albedo: Vec3::from(albedo),
                    texture: None,
                },
            ),
        };
        inserted.expect("the entity was just spawned");
        Ok(ObjectId(entity))
    }

    /// Removes an object; `false` (and nothing changed) for an id that is not an object of this
    /// scene. Its mesh stays in the assets (other objects may draw it). The renderer renders
    /// every map again (the atlas is packed anew) and restarts the accumulation.
    pub fn despawn_object(&mut self, id: ObjectId) -> bool {
        self.world.get::<&MeshHandle>(id.0).is_ok() && self.world.despawn(id.0).is_ok()
    }

    /// The camera component, to change in place (every scene has exactly one).
    pub fn camera_mut(&mut self) -> impl std::ops::DerefMut<Target = Camera> + '_ {
        let entity = self
            .world
            .query::<(hecs::Entity, &Camera)>()
            .iter()
            .map(|(e, _)| e)
            .next()
            .expect("every loaded scene spawns a camera");
        self.world
            .get::<&mut Camera>(entity)
            .expect("the entity has a camera")
    }
}
