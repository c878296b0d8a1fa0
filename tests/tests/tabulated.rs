//! The tabulated model against physical truth: the committed `lucent truth` renders of the
//! index-matched potato, ketchup and skin1 spheres and the back-lit potato bunny (tests/truth/,
//! docs/TRUTH.md), compared with `lucent reference` renders of each model at low spp. The
//! tabulated model must be within issue 10's bounds of the truth and closer to it than both
//! dipoles in its worst channel's mean ratio and in block error. And a scene file choosing the
//! model, refused for a medium outside the table.

use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::truth::compare;
use lucent_engine::world::Scene;
use lucent_formats::scene::BssrdfModel;

/// Samples per pixel of the model renders: each 4 x 4 block averages 512 samples. Noise only
/// adds to the block error (the bounds are of converged images), and the reference renderer's
/// 2 x 2 tiles share their entry points, so neighbouring pixels' noise is correlated: at 16 spp
/// ketchup's block error is 0.150, at 256 spp 0.146.
const SPP: u32 = 32;

/// (worst channel's |mean ratio - 1|, block error) of `model` on the scene `name`.
fn against_truth(name: &str, model: BssrdfModel) -> (f64, f64, [f64; 3]) {
    let root = lucent_tests::workspace_root().join("tests/truth");
    let mut scene = Scene::load(&root.join(format!("{name}.ron"))).expect("the scene loads");
    scene.settings.model = model;
    let truth = lucent_formats::image::read_exr(&root.join(format!("{name}.exr")))
        .expect("the truth image reads");
    let frame = lucent_engine::extract::extract(&scene);
    let opts = ReferenceOptions { spp: SPP, seed: 5 };
    let image = reference::render(&frame, &scene.assets, &opts, &|_, _| {});
    let ratio = compare::mean_ratio(&image, &truth).expect("same size");
    let block = compare::block_error(&image, &truth)
        .expect("same size")
        .expect("the truth has lit blocks");
    let worst = ratio.iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max);
    (worst, block, ratio)
}

/// Each truth scene with the tabulated model's bounds (issue 10): the largest `|mean ratio - 1|`
/// of any channel and the largest block error. The bunny is back-lit: what the camera sees has
/// crossed thin parts from the lit side (the thin-part correction of `sd_tabulated`).
const BOUNDS: [(&str, f64, f64); 4] = [
    ("sphere_potato", 0.20, 0.20),
    ("sphere_ketchup", 0.10, 0.15),
    ("sphere_skin1", 0.10, 0.15),
    ("bunny_potato", 0.30, 0.50),
];

#[test]
fn tabulated_is_within_bounds_of_truth_and_closer_than_both_dipoles() {
    for (name, mean_bound, block_bound) in BOUNDS {
        let [dd, sd, tab] = BssrdfModel::ALL.map(|m| against_truth(name, m));
        eprintln!("{name}: directional {dd:?}, standard {sd:?}, tabulated {tab:?}");
        assert!(
            tab.0 <= mean_bound && tab.1 <= block_bound,
            "{name}: tabulated {tab:?} outside ({mean_bound}, {block_bound})"
        );
        assert!(
            tab.0 < dd.0 && tab.0 < sd.0,
            "{name}: mean ratio {tab:?} vs {dd:?} {sd:?}"
        );
        assert!(
            tab.1 < dd.1 && tab.1 < sd.1,
            "{name}: block error {tab:?} vs {dd:?} {sd:?}"
        );
    }
}

/// `model: Tabulated` in a scene file: accepted for a medium inside the table, refused naming the
/// object, the field and the table's range for one outside.
#[test]
fn a_scene_file_chooses_the_model_and_out_of_range_media_are_named() {
    let root = lucent_tests::workspace_root();
    let text = std::fs::read_to_string(root.join("tests/truth/sphere_skin1.ron"))
        .expect("the scene reads");
    let mesh = root.join("content/meshes/sphere_1848.obj");
    let text = text
        .replace(
            "../../content/meshes/sphere_1848.obj",
            &mesh.display().to_string(),
        )
        .replace("settings: (", "settings: (model: Tabulated, ");
    let dir = std::env::temp_dir().join(format!("lucent-tabulated-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let good = dir.join("good.ron");
    std::fs::write(&good, &text).expect("written");
    let scene = Scene::load(&good).expect("skin1 at eta 1 is inside the table");
    assert_eq!(scene.settings.model, BssrdfModel::Tabulated);
    let bad = dir.join("bad.ron");
    std::fs::write(&bad, text.replace("eta: 1.0", "eta: 1.65")).expect("written");
    let err = Scene::load(&bad)
        .err()
        .expect("eta 1.65 is outside the table")
        .to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        err.contains("object \"sphere\"") && err.contains("eta = 1.65") && err.contains("1 to 1.6"),
        "{err}"
    );
}
