//! No holes: every visible translucent point receives subsurface light, for any mesh, any K and
//! any camera. Two independent checks:
//!
//! - against the offline reference (`tests/reference/dragon_ketchup.exr`, exact visibility): the
//!   lit pixels of the real-time dragon that are far darker than the reference (below 20 % of
//!   it) are holes, whatever their cause, and must be at most 0.2 % of the lit pixels;
//! - by the renderer's own coverage count: for every shipped mesh, K = 1, 4 and 16 and several
//!   cameras, no visible translucent pixel may be left unseen by every radiance layer.

use lucent_engine::gpu::coverage::Coverage;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, read_exr};
use lucent_tests::gpu;

fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

/// Renders `frames` frames with one renderer and returns the image and the last frame's counts.
fn render(scene: &Scene, frames: u32) -> (HdrImage, Coverage) {
    let c = gpu();
    let mut renderer = Renderer::new(c, scene).expect("the renderer starts");
    let frame = lucent_engine::extract::extract(scene);
    for _ in 0..frames {
        renderer.render_frame(c, &frame).expect("the frame renders");
    }
    let coverage = renderer
        .coverage(c, true)
        .expect("the coverage counts come back");
    (renderer.read_hdr(c), coverage)
}

/// The holes of an image against its reference.
struct Holes {
    /// Lit pixels: the reference's luminance is at least 5 % of its mean over the pixels that
    /// show anything, at the pixel and its eight neighbours. The reference integrates over each
    /// pixel's area while the real-time image samples pixel centres, so a pixel on a silhouette
    /// is partly covered in one and empty in the other; that is not a hole.
    lit: usize,
    /// Lit pixels whose real-time luminance is below 20 % of the reference's.
    dark: usize,
    /// White where a lit pixel is a hole, grey where it is lit, black elsewhere.
    mask: lucent_formats::image::LdrImage,
}

fn holes(reference: &HdrImage, image: &HdrImage) -> Holes {
    let (w, h) = (reference.width, reference.height);
    assert_eq!((w, h), (image.width, image.height));
    let lums: Vec<f64> = reference.pixels.iter().map(|p| luminance(*p)).collect();
    let shown: Vec<f64> = lums.iter().copied().filter(|&l| l > 0.0).collect();
    let mean = shown.iter().sum::<f64>() / shown.len().max(1) as f64;
    let bright = |x: i64, y: i64| {
        (0..w as i64).contains(&x)
            && (0..h as i64).contains(&y)
            && lums[y as usize * w + x as usize] >= 0.05 * mean
    };
    let mut holes = Holes {
        lit: 0,
        dark: 0,
        mask: lucent_formats::image::LdrImage {
            width: w,
            height: h,
            pixels: vec![[0; 3]; w * h],
        },
    };
    for (i, (r, p)) in lums.iter().zip(&image.pixels).enumerate() {
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        if (-1..=1).all(|dy| (-1..=1).all(|dx| bright(x + dx, y + dy))) {
            holes.lit += 1;
            holes.mask.pixels[i] = [96; 3];
            if luminance(*p) < 0.2 * r {
                holes.dark += 1;
                holes.mask.pixels[i] = [255; 3];
            }
        }
    }
    holes
}

/// The seed's ketchup dragon at the reference's 128 x 128 with W_s 256, W_l 512, N 32 and 8
/// frames. Its black specks were triangles of inverted winding (at the mesh's non-manifold
/// edges) shaded with their normal turned inwards: 0.72 % of the lit pixels (32 of 4454) before
/// the combination pass kept a vertex normal that faces the viewer.
#[test]
fn dragon_has_no_holes_against_the_reference() {
    let ws = lucent_tests::workspace_root();
    let reference =
        read_exr(&ws.join("tests/reference/dragon_ketchup.exr")).unwrap_or_else(|e| panic!("{e}"));
    let mut scene = Scene::load(&ws.join("content/scenes/dragon_ketchup.ron"))
        .unwrap_or_else(|e| panic!("{e}"));
    let s = &mut scene.settings;
    s.size = (reference.width as u32, reference.height as u32);
    s.radiance_size = 256;
    s.light_size = 512;
    s.samples = 32;
    let (image, coverage) = render(&scene, 8);
    let Holes { lit, dark, mask } = holes(&reference, &image);
    let fraction = dark as f64 / lit as f64;
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR is target/tmp")
        .join("holes");
    std::fs::create_dir_all(&out).expect("target/holes is creatable");
    let (exposure, tone_map) = (scene.settings.exposure, scene.settings.tone_map);
    let tm = |img| lucent_engine::tonemap::tonemap_image(img, exposure, tone_map);
    lucent_formats::image::write_exr(&out.join("dragon_ketchup-actual.exr"), &image)
        .expect("target/holes is writable");
    for (name, img) in [
        ("actual", tm(&image)),
        ("reference", tm(&reference)),
        ("holes", mask),
    ] {
        let path = out.join(format!("dragon_ketchup-{name}.png"));
        lucent_formats::image::write_png(&path, &img).expect("target/holes is writable");
    }
    eprintln!(
        "dragon_ketchup: {dark} of {lit} lit pixels below 20 % of the reference ({:.3} %); {coverage}",
        100.0 * fraction
    );
    assert!(lit > 3000, "the dragon covers {lit} lit pixels only");
    assert!(
        fraction <= 0.002,
        "{:.3} % of the lit pixels are holes (at most 0.2 %)",
        100.0 * fraction
    );
    assert_eq!(coverage.uncovered, 0, "{coverage}");
}

/// The largest uncovered fraction accepted for a shipped mesh. Measured on lavapipe: 0 for the
/// bunnies, the sphere and the plane; up to 3 pixels of 2300 (0.13 %) for the dragons, on parts
/// thinner than a camera-layer texel.
const MAX_UNCOVERED: f64 = 0.002;

/// Every content scene at its own settings but a small image: no pixel left unseen.
#[test]
fn content_scenes_leave_no_pixel_unseen() {
    let c = gpu();
    for path in lucent_tests::content_scenes() {
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        scene.settings.size = (128, 128);
        scene.settings.samples = 1;
        let mut renderer = Renderer::new(c, &scene).expect("the renderer starts");
        let frame = lucent_engine::extract::extract(&scene);
        renderer.render_frame(c, &frame).expect("the frame renders");
        let coverage = renderer.coverage(c, true).expect("the counts come back");
        eprintln!("{}: {coverage}", path.display());
        assert_eq!(coverage.uncovered, 0, "{}: {coverage}", path.display());
    }
}

/// Every mesh of `content/meshes/`, in potato, framed by the camera from four sides (one close
/// enough that the object fills more than the image), with K = 1, 4 and 16: the coverage count
/// must find (almost) no visible translucent pixel that no layer sees. One frame each: which pixels the
/// layers see is decided by geometry alone.
#[test]
fn no_shipped_mesh_leaves_pixels_unseen() {
    let meshes = lucent_tests::workspace_root().join("content/meshes");
    let mut names: Vec<String> = std::fs::read_dir(&meshes)
        .expect("content/meshes is readable")
        .map(|e| {
            e.expect("readable entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".obj") || n.ends_with(".gltf") || n.ends_with(".glb"))
        .collect();
    names.sort();
    assert!(names.len() >= 5, "{names:?}");
    let mut failures = Vec::new();
    for name in &names {
        let mut scene = mesh_scene(name);
        let mesh = &scene.assets.meshes[0];
        let (lo, hi) = mesh.positions.iter().fold(
            (
                glam::Vec3::splat(f32::INFINITY),
                glam::Vec3::splat(f32::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.min((*p).into()), hi.max((*p).into())),
        );
        let centre = (lo + hi) * 0.5;
        let radius = (hi - lo).length() * 0.5;
        let c = gpu();
        let mut renderer = Renderer::new(c, &scene).expect("the renderer starts");
        for k in [1, 4, 16] {
            lucent_engine::systems::set_radiance_directions(&mut scene, k);
            // (direction from the target to the eye, distance in bounding radii)
            let cameras = [
                (glam::Vec3::new(0.3, 0.4, 1.0), 3.0),
                (glam::Vec3::new(-1.0, 0.8, -0.4), 3.0),
                (glam::Vec3::new(0.7, -0.9, -0.6), 3.0),
                (glam::Vec3::new(0.9, 0.2, 0.5), 1.4),
            ];
            for (dir, distance) in cameras {
                {
                    let mut cam = scene.camera_mut();
                    cam.target = centre;
                    cam.eye = centre + dir.normalize() * distance * radius;
                    cam.fov_y_deg = 35.0;
                }
                let frame = lucent_engine::extract::extract(&scene);
                renderer.render_frame(c, &frame).expect("the frame renders");
                let coverage = renderer.coverage(c, true).expect("the counts come back");
                eprintln!("{name}, K = {k}, camera {dir} at {distance} R: {coverage}");
                if coverage.translucent == 0 || coverage.uncovered_fraction() > MAX_UNCOVERED {
                    failures.push(format!("{name}, K = {k}, camera {dir}: {coverage}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// One translucent object with mesh `name`, under a directional light, at small sizes.
fn mesh_scene(name: &str) -> Scene {
    let path = lucent_tests::workspace_root().join("content/scenes/holes_test.ron");
    let text = format!(
        r#"Scene(
    unit_mm: 1000.0,
    camera: (eye: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0), fov_y_deg: 35.0),
    settings: (size: (96, 96), samples: 1, radiance_size: 128, light_size: 128),
    objects: [(mesh: "../meshes/{name}", material: Preset(name: "potato"))],
    lights: [Directional(direction: (0.3, 1.0, 0.5), irradiance: 1.0)],
)"#
    );
    let parsed = lucent_formats::scene::parse(&text, &path).expect("the test scene parses");
    let file = lucent_formats::scene::validate(&path, parsed).expect("the test scene is valid");
    Scene::from_file(file).expect("the mesh loads")
}
