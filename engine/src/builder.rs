//! Scenes built in code: [`SceneBuilder`] gathers objects (meshes from vertex and index slices
//! or loaded meshes), materials by preset or coefficients, lights, a camera and settings, and
//! [`SceneBuilder::build`] checks all of it as a scene file is checked
//! ([`scene::validate_in_memory`]: the same limits, presets and messages, with the meshes held
//! in memory instead of named files) before spawning the engine's [`Scene`].

use crate::world::{Assets, Scene};
use lucent_formats::Result;
use lucent_formats::material::Material;
use lucent_formats::mesh::Mesh;
use lucent_formats::scene::{self, Camera, Directions, Light, Object, Settings, Transform};
use std::path::{Path, PathBuf};

/// What messages call a scene built in code unless [`SceneBuilder::name`] says otherwise.
const DEFAULT_NAME: &str = "scene built in memory";

/// A scene under construction; see the crate documentation for an example.
#[derive(Debug, Clone)]
pub struct SceneBuilder {
    name: PathBuf,
    scene: scene::Scene,
    /// Per object, its mesh as given (checked by [`SceneBuilder::build`]).
    meshes: Vec<Mesh>,
}

impl SceneBuilder {
    /// An empty scene of `unit_mm` millimetres per scene unit (material coefficients are per
    /// millimetre) seen by `camera`, with the default settings.
    pub fn new(unit_mm: f32, camera: Camera) -> SceneBuilder {
        SceneBuilder {
            name: PathBuf::from(DEFAULT_NAME),
            scene: scene::Scene {
                unit_mm,
                camera,
                settings: Settings::default(),
                objects: Vec::new(),
                lights: Vec::new(),
            },
            meshes: Vec::new(),
        }
    }

    /// The scene's name in messages; relative paths of environment light lists are resolved
    /// against its folder, as they are against a scene file's.
    pub fn name(mut self, name: impl Into<PathBuf>) -> SceneBuilder {
        self.name = name.into();
        self
    }

    /// The render settings (N, K's default, map sizes, image size, exposure, ...).
    pub fn settings(mut self, settings: Settings) -> SceneBuilder {
        self.scene.settings = settings;
        self
    }

    /// An object with a mesh (its positions, normals and triangles are checked by
    /// [`SceneBuilder::build`]), a material and a placement; translucent objects get the
    /// default radiance-map directions (see [`SceneBuilder::directions`]).
    pub fn object(
        mut self,
        name: &str,
        mesh: Mesh,
        material: Material,
        transform: Transform,
    ) -> SceneBuilder {
        self.scene.objects.push(Object {
            name: Some(name.to_string()),
            mesh: PathBuf::from(name),
            transform,
            material,
            directions: Directions::default(),
            primitive: None,
        });
        self.meshes.push(mesh);
        self
    }

    /// An object whose mesh is `positions` and counter-clockwise `triangles`, with area-weighted
    /// normals (as a mesh file without normals gets).
    pub fn object_from_slices(
        self,
        name: &str,
        positions: &[[f32; 3]],
        triangles: &[[u32; 3]],
        material: Material,
        transform: Transform,
    ) -> SceneBuilder {
        let mesh = Mesh {
            positions: positions.to_vec(),
            normals: Vec::new(),
            indices: triangles.to_vec(),
            uvs: None,
        };
        self.object(name, mesh, material, transform)
    }

    /// The radiance-map directions of the object added last.
    pub fn directions(mut self, directions: Directions) -> SceneBuilder {
        if let Some(o) = self.scene.objects.last_mut() {
            o.directions = directions;
        }
        self
    }

    /// A light.
    pub fn light(mut self, light: Light) -> SceneBuilder {
        self.scene.lights.push(light);
        self
    }

    /// Checks every value as a scene file's are checked, and every mesh as a mesh file's
    /// (finite vertices within the limits, indices in range, one normal per vertex, or none for
    /// area-weighted normals),
    /// then spawns the scene. Errors name the object and the field.
    pub fn build(self) -> Result<Scene> {
        let file = scene::validate_in_memory(&self.name, self.scene)?;
        let mut assets = Assets::default();
        let mut handles = Vec::with_capacity(self.meshes.len());
        for (i, mesh) in self.meshes.into_iter().enumerate() {
            let label = Path::new(&file.mesh_paths[i]);
            let mesh = if mesh.normals.is_empty() {
                Mesh::new(label, mesh.positions, mesh.indices)?
            } else {
                Mesh::with_normals(label, mesh.positions, mesh.normals, mesh.indices)?
            };
            file.check_placement(i, mesh.bounds())?;
            handles.push(assets.meshes.len());
            assets.push(mesh);
        }
        Scene::spawn(file, assets, &handles)
    }
}

/// A measured preset (`lucent materials` lists them) with the scene format's defaults: density
/// 1 and roughness 0.3.
pub fn preset(name: &str) -> Material {
    Material::Preset {
        name: name.to_string(),
        density: 1.0,
        roughness: 0.3,
    }
}

/// A camera at `eye` looking at `target` with +y up and a vertical field of view in degrees.
pub fn camera(eye: [f32; 3], target: [f32; 3], fov_y_deg: f32) -> Camera {
    Camera {
        eye,
        target,
        up: [0.0, 1.0, 0.0],
        fov_y_deg,
    }
}

/// A unit sphere as vertices and counter-clockwise triangles: an icosahedron whose faces are
/// split `subdivisions` times into four (20 x 4^n triangles), new vertices pushed onto the
/// sphere. Closed, with one vertex per position, so its area-weighted normals are smooth.
pub fn icosphere(subdivisions: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<[f32; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .map(unit)
    .to_vec();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        // Each edge's midpoint is made once, so neighbouring faces share it.
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (positions[a as usize], positions[b as usize]);
                positions.push(unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                positions.len() as u32 - 1
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    (positions, triangles)
}

fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extract::{ObjectKind, extract};

    const TETRA: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    const FACES: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

    fn sun() -> Light {
        Light::Directional {
            direction: [0.0, 1.0, 0.0],
            color: [1.0; 3],
            irradiance: 1.0,
            enabled: true,
        }
    }

    fn builder() -> SceneBuilder {
        SceneBuilder::new(10.0, camera([0.0, 0.0, 5.0], [0.0; 3], 40.0))
    }

    /// The message of the error `build` must give.
    fn refused(b: SceneBuilder) -> String {
        b.build().map(|_| ()).unwrap_err().to_string()
    }

    #[test]
    fn a_built_scene_matches_the_same_scene_file() {
        let scene = builder()
            .object_from_slices(
                "tetra",
                &TETRA,
                &FACES,
                preset("marble"),
                Transform::default(),
            )
            .light(sun())
            .build()
            .unwrap();
        let frame = extract(&scene);
        assert_eq!(frame.objects.len(), 1);
        assert_eq!(frame.objects[0].name, "tetra");
        let marble = lucent_formats::material::preset("marble").unwrap();
        match &frame.objects[0].kind {
            ObjectKind::Translucent {
                material,
                directions,
            } => {
                // Converted to scene units as for a file: per-mm coefficients times unit_mm.
                assert_eq!(material.medium, marble.medium.scaled(10.0));
                assert_eq!(directions.len(), Directions::default().count());
            }
            ObjectKind::Opaque(_) => panic!("marble is translucent"),
        }
        // The origin vertex's area-weighted normal points away from the tetrahedron.
        let normal = scene.assets.meshes[0].normals[0];
        assert!(normal.iter().all(|&c| c < 0.0), "{normal:?}");
        assert!(scene.file.inputs().iter().all(|p| !p.ends_with("tetra")));
    }

    #[test]
    fn the_icosphere_is_a_closed_unit_sphere_with_outward_triangles() {
        let (p, t) = icosphere(2);
        assert_eq!(t.len(), 20 * 16);
        // Euler: V - E + F = 2 with E = 3F / 2 for a closed triangle mesh.
        assert_eq!(p.len(), 2 + t.len() / 2);
        let mesh = Mesh::new(Path::new("ico"), p, t).unwrap();
        assert!(mesh.topology().is_closed());
        for (v, n) in mesh.positions.iter().zip(&mesh.normals) {
            let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((r - 1.0).abs() < 1e-6, "{v:?}");
            // On a sphere the outward normal is the position itself.
            let d = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
            assert!(d > 0.99, "normal {n:?} at {v:?}");
        }
        // The area approaches 4 pi from below as the faces shrink.
        let area = mesh.area();
        assert!(area < 4.0 * std::f64::consts::PI && area > 0.97 * 4.0 * std::f64::consts::PI);
    }

    #[test]
    fn bad_values_are_refused_with_the_object_and_field() {
        let e = refused(builder().light(sun()));
        assert_eq!(e, "scene built in memory: the scene has no objects");
        let granite = preset("granite");
        let e = refused(
            builder()
                .object_from_slices("tetra", &TETRA, &FACES, granite, Transform::default())
                .light(sun()),
        );
        assert!(e.contains("tetra") && e.contains("granite"), "{e}");
        let mut far = TETRA;
        far[3][2] = f32::NAN;
        let e = refused(
            builder()
                .object_from_slices("nan", &far, &FACES, preset("marble"), Transform::default())
                .light(sun()),
        );
        assert!(e.contains("vertex 3") && e.contains("NaN"), "{e}");
        let lopsided = Mesh {
            positions: TETRA.to_vec(),
            normals: vec![[0.0, 1.0, 0.0]],
            indices: FACES.to_vec(),
            uvs: None,
        };
        let e = refused(
            builder()
                .object("lopsided", lopsided, preset("marble"), Transform::default())
                .light(sun()),
        );
        assert!(
            e.contains("lopsided: mesh: 1 normals for 4 vertices"),
            "{e}"
        );
    }
}
