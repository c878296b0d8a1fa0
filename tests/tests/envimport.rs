//! The environment importer (`lucent_engine::envimport`) against independent truth:
//! closed-form irradiance of a constant map, where a sun's power goes, the irradiance of the
//! shipped maps as a brute-force texel sum that shares no code with the importer, exact totals,
//! and bad maps and options (NaN pixels, wrong aspect, black maps, bad counts). Reading and
//! writing files is `lucent import-env`'s and is tested with it.

use glam::Vec3;
use lucent_engine::envimport::{self, EnvMap, ImportError, Options};
use lucent_formats::envlights::{EnvLight, Method, uv_to_direction};
use lucent_formats::image::HdrImage;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn quiet(_: &'static str, _: u64, _: u64) {}

fn maps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/envmaps")
}

/// A shipped map, read and sanitised.
fn shipped_map(name: &str) -> EnvMap {
    let path = maps_dir().join(format!("{name}.exr"));
    let image = lucent_formats::image::read_exr(&path).expect("shipped map reads");
    let map = EnvMap::new(image).expect("shipped map is valid");
    map.check_aspect().expect("shipped map is 2:1");
    map
}

fn luma(c: [f64; 3]) -> f64 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The 26 cube normals, built here rather than taken from the importer.
fn normals() -> Vec<Vec3> {
    let mut n = Vec::new();
    for x in [-1.0f32, 0.0, 1.0] {
        for y in [-1.0f32, 0.0, 1.0] {
            for z in [-1.0f32, 0.0, 1.0] {
                if x != 0.0 || y != 0.0 || z != 0.0 {
                    n.push(Vec3::new(x, y, z).normalize());
                }
            }
        }
    }
    assert_eq!(n.len(), 26);
    n
}

/// Brute-force truth: per texel, its centre direction and exact solid angle
/// `(2 pi / W) (cos theta_top - cos theta_bottom)`.
fn texels(w: usize, h: usize) -> impl Iterator<Item = (usize, Vec3, f64)> {
    (0..h).flat_map(move |y| {
        let t0 = PI * y as f64 / h as f64;
        let t1 = PI * (y + 1) as f64 / h as f64;
        let omega = 2.0 * PI / w as f64 * (t0.cos() - t1.cos());
        (0..w).map(move |x| {
            let d = uv_to_direction((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            (y * w + x, Vec3::from(d), omega)
        })
    })
}

/// E(n) luminance straight from the map (clamped-cosine integral as a texel sum).
fn map_irradiance(map: &EnvMap, n: &[Vec3]) -> Vec<f64> {
    let mut e = vec![0.0; n.len()];
    for (k, d, omega) in texels(map.width, map.height) {
        let y = luma(map.pixels[k].map(f64::from));
        for (e, n) in e.iter_mut().zip(n) {
            *e += y * omega * f64::from(n.dot(d).max(0.0));
        }
    }
    e
}

fn map_total(map: &EnvMap) -> [f64; 3] {
    let mut t = [0.0; 3];
    for (k, _, omega) in texels(map.width, map.height) {
        for (t, &l) in t.iter_mut().zip(&map.pixels[k]) {
            *t += f64::from(l) * omega;
        }
    }
    t
}

fn lights_irradiance(lights: &[EnvLight], n: Vec3) -> f64 {
    lights
        .iter()
        .map(|l| {
            luma(l.irradiance.map(f64::from)) * f64::from(n.dot(Vec3::from(l.direction)).max(0.0))
        })
        .sum()
}

fn lights_total(lights: &[EnvLight]) -> [f64; 3] {
    let mut t = [0.0; 3];
    for l in lights {
        for (t, &e) in t.iter_mut().zip(&l.irradiance) {
            *t += f64::from(e);
        }
    }
    t
}

/// RMS over the normals of (E_lights - E) / mean E.
fn rms_normalised(truth: &[f64], lights: &[EnvLight]) -> f64 {
    let n = normals();
    let mean = truth.iter().sum::<f64>() / truth.len() as f64;
    let sq: f64 = n
        .iter()
        .zip(truth)
        .map(|(n, e)| ((lights_irradiance(lights, *n) - e) / mean).powi(2))
        .sum();
    (sq / truth.len() as f64).sqrt()
}

fn constant(w: usize, h: usize, l: [f32; 3]) -> EnvMap {
    let mut img = HdrImage::new(w, h);
    img.pixels.fill(l);
    EnvMap::new(img).expect("a valid map")
}

/// A black map with a bright disc of `radius_deg` around `centre`.
fn sun_map(w: usize, h: usize, centre: Vec3, radius_deg: f32) -> EnvMap {
    let mut img = HdrImage::new(w, h);
    let cos_r = radius_deg.to_radians().cos();
    for (k, d, _) in texels(w, h) {
        if d.dot(centre) >= cos_r {
            img.pixels[k] = [3.0e4, 2.8e4, 2.5e4];
        }
    }
    EnvMap::new(img).expect("a valid map")
}

#[test]
fn constant_map_irradiance_matches_pi_l() {
    // E(n) = pi L for every normal (closed form).
    let l = 0.8f32;
    let map = constant(256, 128, [l; 3]);
    let r = envimport::import(&map, &Options::default(), &quiet).expect("import");
    let truth = PI * f64::from(l);
    let rel: Vec<f64> = normals()
        .iter()
        .map(|n| ((lights_irradiance(&r.lights, *n) - truth) / truth).abs())
        .collect();
    let mean = rel.iter().sum::<f64>() / rel.len() as f64;
    let worst = rel.iter().cloned().fold(0.0, f64::max);
    println!(
        "constant map, default method: mean {:.2} %, worst {:.2} %",
        100.0 * mean,
        100.0 * worst
    );
    assert!(mean <= 0.06, "mean relative error {mean}");
    assert!(worst <= 0.15, "worst relative error {worst}");
    // The importer's own figures agree with this independent computation.
    assert!((f64::from(r.error.mean_relative) - mean).abs() < 1e-3);
    assert!((f64::from(r.error.max_relative) - worst).abs() < 1e-3);
}

#[test]
fn a_sun_keeps_its_power_within_five_degrees() {
    let centre = Vec3::new(0.3, 0.7, -0.5).normalize();
    let map = sun_map(512, 256, centre, 1.5);
    let total = luma(map_total(&map));
    for method in [Method::Voronoi, Method::Importance] {
        let opts = Options {
            method,
            ..Options::default()
        };
        let r = envimport::import(&map, &opts, &quiet).expect("import");
        let cos5 = 5f32.to_radians().cos();
        let near: f64 = r
            .lights
            .iter()
            .filter(|l| Vec3::from(l.direction).dot(centre) >= cos5)
            .map(|l| luma(l.irradiance.map(f64::from)))
            .sum();
        println!(
            "{method:?}: {} lights, {:.3} % of the power within 5 deg",
            r.lights.len(),
            100.0 * near / total
        );
        assert!(
            near >= 0.95 * total,
            "{method:?}: only {near} of {total} within 5 degrees"
        );
        // Draws landing in the same texel are merged, never duplicated.
        for (a, la) in r.lights.iter().enumerate() {
            for lb in &r.lights[a + 1..] {
                assert_ne!(la.direction, lb.direction, "duplicate light");
            }
        }
    }
}

#[test]
fn lights_point_the_way_the_convention_says() {
    // A patch at the map's centre (u = 0.5, v = 0.5) is seen along +z, one at u = 0.25 along -x,
    // one at the top along +y (formats/src/envlights.rs).
    for (centre, expect) in [
        (Vec3::Z, Vec3::Z),
        (Vec3::NEG_X, Vec3::NEG_X),
        (Vec3::new(0.0, 0.999, 0.045).normalize(), Vec3::Y),
    ] {
        let map = sun_map(256, 128, centre, 3.0);
        let r = envimport::import(&map, &Options::default(), &quiet).expect("import");
        let brightest = r
            .lights
            .iter()
            .max_by(|a, b| a.irradiance[1].total_cmp(&b.irradiance[1]))
            .expect("lights");
        let d = Vec3::from(brightest.direction);
        assert!(
            d.dot(expect) > 0.99,
            "patch towards {centre}: brightest light {d}"
        );
    }
    let u = uv_to_direction(0.25, 0.5);
    assert!(
        (Vec3::from(u) - Vec3::X).length() < 1e-6,
        "u = 0.25 looks along +x: {u:?}"
    );
}

#[test]
fn shipped_maps_meet_the_accuracy_figures() {
    let n = normals();
    for name in ["studio", "forest", "city", "sunset"] {
        let map = shipped_map(name);
        let truth = map_irradiance(&map, &n);
        let total = map_total(&map);
        let mut rms = Vec::new();
        for method in [Method::Importance, Method::Voronoi] {
            let opts = Options {
                method,
                ..Options::default()
            };
            let r = envimport::import(&map, &opts, &quiet).expect("import");
            let e = rms_normalised(&truth, &r.lights);
            let lt = lights_total(&r.lights);
            let rgb_err: Vec<f64> = (0..3).map(|c| (lt[c] - total[c]) / total[c]).collect();
            let luma_err = (luma(lt) - luma(total)) / luma(total);
            println!(
                "{name} {method:?}: rms {:.2} %, total error luminance {:.4} %, RGB {:.3?} %",
                100.0 * e,
                100.0 * luma_err,
                rgb_err.iter().map(|v| 100.0 * v).collect::<Vec<_>>()
            );
            assert!(
                (f64::from(r.error.rms_normalised) - e).abs() < 1e-3,
                "importer's own figure"
            );
            match method {
                Method::Voronoi => {
                    for err in &rgb_err {
                        assert!(
                            err.abs() < 1e-5,
                            "{name}: voronoi total {lt:?} vs {total:?}"
                        );
                    }
                }
                // Every importance draw carries luminance S / count, so the luminance total is
                // exact up to the merge; the RGB totals depend on which texels were drawn.
                Method::Importance => assert!(
                    luma_err.abs() < 0.02,
                    "{name}: importance total {lt:?} vs {total:?}"
                ),
            }
            rms.push(e);
        }
        let default = if envimport::DEFAULT_METHOD == Method::Importance {
            rms[0]
        } else {
            rms[1]
        };
        assert!(
            default <= rms[0].min(rms[1]),
            "{name}: the default is not the more accurate method {rms:?}"
        );
        assert!(default <= 0.15, "{name}: default method rms {default}");
    }
}

#[test]
fn same_seed_same_lights_other_seed_other_lights() {
    let map = shipped_map("studio");
    let a = envimport::import(&map, &Options::default(), &quiet).expect("import");
    let b = envimport::import(&map, &Options::default(), &quiet).expect("import");
    assert_eq!(a.lights, b.lights);
    let c = envimport::import(
        &map,
        &Options {
            seed: 2,
            ..Options::default()
        },
        &quiet,
    )
    .expect("import");
    assert_ne!(a.lights, c.lights);
}

#[test]
fn shipped_light_lists_load_and_are_current() {
    // The committed *_lights.ron files must be what the importer writes today.
    for name in ["studio", "forest", "city", "sunset"] {
        let ron = maps_dir().join(format!("{name}_lights.ron"));
        let shipped = lucent_formats::envlights::load(&ron).expect("shipped light list loads");
        assert_eq!(shipped.method, envimport::DEFAULT_METHOD);
        let map = shipped_map(name);
        let opts = Options {
            seed: shipped.seed,
            ..Options::default()
        };
        let fresh = envimport::import(&map, &opts, &quiet).expect("import");
        assert_eq!(
            shipped.lights.len(),
            fresh.lights.len(),
            "{name}: regenerate with lucent import-env"
        );
        for (s, f) in shipped.lights.iter().zip(&fresh.lights) {
            let dd = (Vec3::from(s.direction) - Vec3::from(f.direction)).length();
            assert!(
                dd < 1e-5,
                "{name}: stale light list, regenerate with lucent import-env"
            );
        }
    }
}

fn sky_image(w: usize, h: usize) -> HdrImage {
    let mut img = HdrImage::new(w, h);
    for (k, d, _) in texels(w, h) {
        let s = 0.2 + d.y.max(0.0);
        img.pixels[k] = [0.5 * s, 0.7 * s, s];
    }
    img
}

#[test]
fn wrong_aspect_is_an_error_unless_allowed() {
    let map = EnvMap::new(sky_image(96, 32)).expect("a valid map");
    let e = map.check_aspect().unwrap_err();
    assert_eq!(
        e,
        ImportError::Aspect {
            width: 96,
            height: 32
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("96 x 32") && msg.contains("twice as wide"),
        "{msg}"
    );
    // The aspect check is the caller's: the import itself takes any aspect.
    let r = envimport::import(&map, &Options::default(), &quiet).expect("import");
    assert!(!r.lights.is_empty());
}

#[test]
fn invalid_pixels_read_as_zero_and_are_counted() {
    let mut img = sky_image(64, 32);
    img.pixels[10] = [f32::NAN, 1.0, 1.0];
    img.pixels[20] = [f32::INFINITY, 1.0, 1.0];
    img.pixels[30] = [-0.004, 0.2, 0.3];
    img.pixels[40] = [f32::NEG_INFINITY; 3];
    // NaN and infinite pixels read as black; the slightly negative red of pixel 30 is ringing,
    // whose signed value counts towards the red total.
    let mut clean = img.clone();
    clean.pixels[10] = [0.0; 3];
    clean.pixels[20] = [0.0; 3];
    clean.pixels[40] = [0.0; 3];
    let map = EnvMap::new(img).expect("a valid map");
    let r = envimport::import(&map, &Options::default(), &quiet).expect("import");
    let file = r.to_file(Path::new("nan.exr"), &map, &Options::default());
    assert_eq!(file.invalid_pixels, 3);
    assert_eq!(file.negative_pixels, 1);
    assert!(
        file.lights
            .iter()
            .all(|l| l.irradiance.iter().all(|v| v.is_finite()))
    );
    // The signed integral of the cleaned image, summed here texel by texel.
    let mut total = [0.0f64; 3];
    for (k, _, omega) in texels(clean.width, clean.height) {
        for (t, &v) in total.iter_mut().zip(&clean.pixels[k]) {
            *t += f64::from(v) * omega;
        }
    }
    for c in 0..3 {
        assert!(
            (f64::from(file.total[c]) - total[c]).abs() < 1e-5 * total[c],
            "{:?} vs {total:?}",
            file.total
        );
    }
}

#[test]
fn black_map_is_a_clear_error() {
    let mut img = HdrImage::new(64, 32);
    img.pixels[5] = [-1.0; 3];
    img.pixels[6] = [f32::NAN; 3];
    let map = EnvMap::new(img).expect("a valid map");
    let e = envimport::import(&map, &Options::default(), &quiet).unwrap_err();
    assert_eq!(e, ImportError::Black { invalid: 1 });
    assert!(e.to_string().contains("black everywhere"), "{e}");
}

#[test]
fn count_is_checked() {
    let map = constant(64, 32, [1.0; 3]);
    for count in [0, envimport::MAX_COUNT + 1] {
        let e = envimport::import(
            &map,
            &Options {
                count,
                ..Options::default()
            },
            &quiet,
        )
        .unwrap_err();
        assert!(e.to_string().contains("light count"), "{e}");
    }
    let r = envimport::import(
        &map,
        &Options {
            count: 64,
            ..Options::default()
        },
        &quiet,
    )
    .expect("import");
    assert!(r.lights.len() > 16 && r.lights.len() <= 64);
}

#[test]
fn large_maps_relax_on_blocks_like_the_full_map() {
    // Maps wider than 1024 run their Lloyd steps on blocks of texels. The studio map repeated
    // 2 x 2 per texel (2048 x 1024, blocks of 2 x 2) must give nearly the lights of the original
    // and the same irradiance error, with the total still exact.
    let small = shipped_map("studio");
    let (w, h) = (small.width * 2, small.height * 2);
    let mut img = HdrImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.pixels[y * w + x] = small.pixels[(y / 2) * small.width + x / 2];
        }
    }
    let big = EnvMap::new(img).expect("a valid map");
    let a = envimport::import(&small, &Options::default(), &quiet).expect("import");
    let b = envimport::import(&big, &Options::default(), &quiet).expect("import");
    assert_eq!(a.lights.len(), b.lights.len());
    let worst = a
        .lights
        .iter()
        .zip(&b.lights)
        .map(|(x, y)| {
            Vec3::from(x.direction)
                .angle_between(Vec3::from(y.direction))
                .to_degrees()
        })
        .fold(0.0, f32::max);
    let (ea, eb) = (a.error.rms_normalised, b.error.rms_normalised);
    println!("2x upscaled studio: lights moved up to {worst:.3} deg, rms {ea:.4} vs {eb:.4}");
    assert!(worst < 2.0, "lights moved {worst} degrees");
    assert!((ea - eb).abs() < 0.005, "rms {ea} vs {eb}");
    let (ta, tb) = (lights_total(&b.lights), map_total(&big));
    for (x, y) in ta.iter().zip(&tb) {
        assert!((x - y).abs() < 1e-5 * y, "{ta:?} vs {tb:?}");
    }
}
