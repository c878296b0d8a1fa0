//! The shipped content: every scene loads and round-trips, every mesh has the vertex, triangle and
//! edge counts that `content/CREDITS.md` documents (counted independently when the files were
//! collected), and the environment maps read as 2:1 float images.

use lucent_formats::{image, mesh, scene};
use lucent_tests::{content_scenes, workspace_root};

#[test]
fn every_scene_loads_spawns_and_round_trips() {
    let scenes = content_scenes();
    assert!(
        scenes.len() >= 7,
        "expected the seed's setups in content/scenes, found {scenes:?}"
    );
    for path in scenes {
        let file = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let text = scene::to_ron(&file.scene);
        let again = scene::parse(&text, &path).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(file.scene, again, "{} does not round-trip", path.display());
        let loaded = lucent_engine::world::Scene::from_file(file).unwrap_or_else(|e| panic!("{e}"));
        let frame = lucent_engine::extract::extract(&loaded);
        assert_eq!(frame.objects.len(), loaded.file.scene.objects.len());
        assert!(
            !frame.lights.is_empty(),
            "{}: no enabled light",
            path.display()
        );
    }
}

/// Counts from `content/CREDITS.md`: (file, vertices, triangles, boundary, non-manifold edges).
const MESHES: &[(&str, usize, usize, usize, usize)] = &[
    ("bunny_3k.obj", 1_839, 3_674, 0, 0),
    ("bunny_75k.obj", 37_706, 75_408, 0, 0),
    ("dragon_11k.obj", 5_205, 11_102, 0, 803),
    ("dragon_48k.obj", 22_998, 47_794, 0, 2_094),
    ("dragon_202k.obj", 100_250, 202_520, 0, 2_534),
    ("dragon_871k.obj", 437_645, 871_414, 0, 0),
    ("sphere_1848.obj", 926, 1_848, 0, 0),
];

#[test]
fn shipped_meshes_have_their_documented_counts() {
    let dir = workspace_root().join("content/meshes");
    for &(name, vertices, triangles, boundary, non_manifold) in MESHES {
        let path = dir.join(name);
        let m = mesh::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(&path).unwrap();
        let v_lines = text.lines().filter(|l| l.starts_with("v ")).count();
        assert_eq!(v_lines, vertices, "{name}: vertex lines");
        // The loader keeps only the vertices that faces reference (a few scans have strays).
        let referenced: std::collections::HashSet<&str> = text
            .lines()
            .filter(|l| l.starts_with("f "))
            .flat_map(|l| l.split_whitespace().skip(1))
            .map(|t| t.split('/').next().unwrap_or(t))
            .collect();
        assert_eq!(
            m.positions.len(),
            referenced.len(),
            "{name}: referenced vertices"
        );
        assert_eq!(m.indices.len(), triangles, "{name}: triangles");
        assert_eq!(
            m.normals.len(),
            m.positions.len(),
            "{name}: one normal per vertex"
        );
        let t = m.topology();
        assert_eq!(
            (t.boundary_edges, t.non_manifold_edges),
            (boundary, non_manifold),
            "{name}"
        );
    }
}

#[test]
fn shipped_environment_maps_read_as_float_rgb() {
    let dir = workspace_root().join("content/envmaps");
    for name in [
        "city",
        "courtyard",
        "forest",
        "interior",
        "night",
        "studio",
        "sunrise",
        "sunset",
    ] {
        let img =
            image::read_exr(&dir.join(format!("{name}.exr"))).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((img.width, img.height), (1024, 512), "{name}");
        let finite = img
            .pixels
            .iter()
            .flatten()
            .filter(|v| v.is_finite())
            .count();
        assert_eq!(finite, img.pixels.len() * 3, "{name}: non-finite pixels");
        let max = img.pixels.iter().flatten().fold(0.0f32, |a, &b| a.max(b));
        assert!(
            max > 1.0,
            "{name}: an HDR map should exceed 1 somewhere (max {max})"
        );
    }
}
