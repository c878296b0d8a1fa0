//! Bounded, deterministic byte-mutation fuzzing of every loader that reads user files: scene
//! text (decoding, parsing and validation), light lists, OBJ, glTF, GLB, glTF scenes and EXR. The
//! seeds are the files of `content/` (scenes, light lists, meshes, maps, the GLB scene Blender
//! exported) plus a glTF and a GLB triangle built here, and the glTF scene `tests/gltf.rs`
//! builds (also with its buffer in a file beside it). Each iteration applies one to four mutations (bit
//! flips, byte changes, inserted tokens such as `1e39`, `NaN` or `/dev/zero`, whole numbers
//! replaced by edge values, deletions, duplications, truncation) to a seed and runs the loader: it must return `Ok` or `Err`, never
//! panic, what it accepts must hold only finite values, and an accepted glTF scene must have
//! read no file outside its folder.
//!
//! Environment variables: `LUCENT_FUZZ_ITERS` (iterations per target; the default keeps the
//! whole run to about ten seconds in the debug test profile), `LUCENT_FUZZ_SECONDS` (run each
//! target for this long instead), `LUCENT_FUZZ_SEED` (default 1) and `LUCENT_FUZZ_TARGET` (run
//! one target: scene, lights, obj, gltf, glb, gltf-scene, exr). A longer run:
//! `LUCENT_FUZZ_SECONDS=600 cargo test -p lucent-tools --test fuzz -- --nocapture`.
//! A failing input is written to the temporary folder and its path printed.

// The hand-built glTF scene of tests/gltf.rs, as seeds; its geometry constants are not used here.
#[allow(dead_code)]
#[path = "gltf/generated.rs"]
mod generated;

use lucent_engine::rng::SplitMix64;
use lucent_formats::{envlights, files, image, mesh, scene};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The glTF scene exported by Blender (content/gltf/make_translucent_scene.py).
const BLENDER_SCENE: &str = "gltf/translucent_scene.glb";

/// The mutations' deterministic random numbers.
struct Rng(SplitMix64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that have broken parsers and validators before: huge, non-finite and negative numbers,
/// structure characters, paths to devices, byte-order marks and invalid UTF-8.
const TOKENS: &[&[u8]] = &[
    b"1e39",
    b"-1e39",
    b"1e30",
    b"NaN",
    b"inf",
    b"-inf",
    b"-1",
    b"0",
    b"4294967295",
    b"18446744073709551616",
    b"(",
    b")",
    b"[",
    b"]",
    b",",
    b":",
    b"\"",
    b"\"/dev/zero\"",
    b"\"../\"",
    b"\xef\xbb\xbf",
    b"\xff\xfe",
    b"\xc3",
    b"//",
    b"/*",
    b"#![enable(implicit_some)]",
    b"Some(",
    b"mtllib /dev/zero\n",
    b"f 1 2 3\n",
    b"v 1e19 0 0\n",
    b"f -9 -9 -9\n",
    b"\"children\": [0]",
    b"\"componentType\": 5126",
    b"\"count\": 4294967295",
    b"\"byteStride\": 1",
    b"\"uri\": \"/dev/zero\"",
    b"\x00\x00\x00\x80",
    b"\xff\xff\xff\x7f",
];

/// Numbers that sit on the edges of counts, sizes, component types and indices.
const NUMBERS: &[&[u8]] = &[
    b"0",
    b"1",
    b"2",
    b"3",
    b"4",
    b"7",
    b"12",
    b"36",
    b"255",
    b"256",
    b"5120",
    b"5121",
    b"5122",
    b"5123",
    b"5125",
    b"5126",
    b"65535",
    b"65536",
    b"2147483647",
    b"4294967295",
    b"4294967296",
    b"18446744073709551615",
    b"1e30",
    b"-1",
];

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = b.len();
        let at = rng.below(len + 1);
        match rng.below(9) {
            0 if len > 0 => {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                b[i] = rng.next() as u8;
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                b.splice(at..at, t.iter().copied());
            }
            3 if len > 0 => {
                let end = (at + 1 + rng.below(16)).min(len);
                b.drain(at.min(len - 1)..end);
            }
            4 if len > 0 => {
                let start = rng.below(len);
                let end = (start + 1 + rng.below(64)).min(len);
                let chunk = b[start..end].to_vec();
                b.splice(at..at, chunk);
            }
            5 => b.truncate(at),
            6 if len > 0 => {
                // Change a digit: numbers are where validation lives.
                if let Some(i) = (0..len)
                    .map(|k| (at + k) % len)
                    .find(|&i| b[i].is_ascii_digit())
                {
                    b[i] = b'0' + rng.below(10) as u8;
                }
            }
            7 if len > 0 => {
                // Replace a whole number: counts, offsets, indices and sizes are where the
                // binary formats' and glTF's trust lives.
                if let Some(start) = (0..len)
                    .map(|k| (at + k) % len)
                    .find(|&i| b[i].is_ascii_digit())
                {
                    let end = (start..len)
                        .find(|&i| !b[i].is_ascii_digit())
                        .unwrap_or(len);
                    let n = NUMBERS[rng.below(NUMBERS.len())];
                    b.splice(start..end, n.iter().copied());
                }
            }
            _ => {
                let t = TOKENS[rng.below(TOKENS.len())];
                let end = (at + t.len()).min(len);
                b.splice(at..end, t.iter().copied());
            }
        }
    }
    b
}

fn content(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../content")
        .join(rel)
}

fn seeds(folder: &str, ext: &str, max_bytes: u64) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(content(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .filter(|p| std::fs::metadata(p).unwrap().len() <= max_bytes)
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no {ext} seeds in content/{folder}");
    files
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

/// The triangle of the mesh tests as glTF JSON with an embedded buffer, and as GLB.
fn gltf_seeds() -> (Vec<u8>, Vec<u8>) {
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "translation": [0, 0, 5], "scale": [2, 2, 2], "children": [1]}, {"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}"#;
    let mut bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2].iter().flat_map(|v| v.to_le_bytes()));
    bin.resize(44, 0);
    let glb_json = json.replace(
        r#", "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA=""#,
        "",
    );
    let mut j = glb_json.into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    // GLB 2.0: header (magic, version, length), JSON chunk, BIN chunk (glTF 2.0 section 4.4).
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((j.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&j);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&bin);
    (json.as_bytes().to_vec(), glb)
}

/// The generated scene with its buffer in a file beside it, `./translucent_scene.glb`
/// (the Blender scene's bytes: its accessors then read other data, which the loader must check
/// as any other), a URI one mutation away from leaving the folder.
fn external_buffer_seed() -> Vec<u8> {
    let text = generated::gltf_text();
    let start = text.find("data:application").unwrap();
    let end = start + text[start..].find('"').unwrap();
    format!("{}./translucent_scene.glb{}", &text[..start], &text[end..]).into_bytes()
}

fn finite3(v: &[f32; 3]) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// Whether the loader accepted the input, or why it must not have done what it did.
type Verdict = Result<bool, String>;

fn run_scene(bytes: &[u8]) -> Verdict {
    // Relative paths resolve against content/scenes, so mutated scenes reach real meshes and
    // light lists.
    let path = content("scenes/fuzz.ron");
    let Ok(text) = files::decode_text(bytes.to_vec(), &path) else {
        return Ok(false);
    };
    let Ok(parsed) = scene::parse(&text, &path) else {
        return Ok(false);
    };
    let Ok(file) = scene::validate(&path, parsed) else {
        return Ok(false);
    };
    check_accepted(&file)
}

/// A glTF or GLB file as a whole scene, then the mesh of every object. The scene's path is
/// content's Blender file, so that validation finds the file its objects name; their meshes come
/// from the parse of the mutated bytes, never from the disk. Buffer URIs that mutations lead
/// out of the scene's folder must be refused: every file an accepted scene read lies inside it.
fn run_gltf_scene(bytes: &[u8]) -> Verdict {
    let Ok(file) = scene::from_gltf::parse(bytes, &content(BLENDER_SCENE)) else {
        return Ok(false);
    };
    let folder = content("gltf").canonicalize().unwrap();
    for input in file.inputs() {
        if !input.canonicalize().is_ok_and(|p| p.starts_with(&folder)) {
            return Err(format!(
                "a file outside the scene's folder was read: {}",
                input.display()
            ));
        }
    }
    check_accepted(&file)?;
    let mut loader = file.mesh_loader();
    for (o, path) in file.scene.objects.iter().zip(&file.mesh_paths) {
        run_mesh(loader.load(path, o.primitive))?;
    }
    Ok(true)
}

/// What validation accepted must hold only finite values.
fn check_accepted(file: &scene::SceneFile) -> Verdict {
    let s = &file.scene;
    let c = &s.camera;
    if !(finite3(&c.eye) && finite3(&c.target) && finite3(&s.settings.background)) {
        return Err("validation accepted non-finite camera or background values".into());
    }
    for m in &file.materials {
        if let lucent_formats::material::Resolved::Translucent { medium, .. } = m
            && !finite3(&medium.scaled(s.unit_mm).sigma_tr())
        {
            return Err("validation accepted a material with non-finite sigma_tr".into());
        }
    }
    Ok(true)
}

fn run_lights(bytes: &[u8]) -> Verdict {
    let path = Path::new("fuzz_lights.ron");
    let Ok(text) = files::decode_text(bytes.to_vec(), path) else {
        return Ok(false);
    };
    let Ok(env) = envlights::parse(&text, path) else {
        return Ok(false);
    };
    if !env
        .lights
        .iter()
        .all(|l| finite3(&l.irradiance) && finite3(&l.direction))
    {
        return Err("accepted a light list with non-finite values".into());
    }
    Ok(true)
}

fn run_mesh(loaded: lucent_formats::Result<mesh::Mesh>) -> Verdict {
    let Ok(m) = loaded else {
        return Ok(false);
    };
    if !m.positions.iter().all(finite3) || !m.normals.iter().all(finite3) {
        return Err("accepted a mesh with non-finite positions or normals".into());
    }
    if m.indices
        .iter()
        .flatten()
        .any(|&i| i as usize >= m.positions.len())
    {
        return Err("accepted a mesh with an index out of range".into());
    }
    Ok(true)
}

fn run_obj(bytes: &[u8]) -> Verdict {
    run_mesh(mesh::parse_obj(bytes, Path::new("fuzz.obj")))
}

fn run_gltf(bytes: &[u8]) -> Verdict {
    run_mesh(mesh::parse_gltf(bytes, None, Path::new("fuzz.gltf")))
}

fn run_exr(bytes: &[u8]) -> Verdict {
    let Ok(img) = image::decode_exr(bytes, Path::new("fuzz.exr")) else {
        return Ok(false);
    };
    if img.pixels.len() != img.width * img.height {
        return Err("decoded an image whose pixel count does not match its size".into());
    }
    Ok(true)
}

struct Target {
    name: &'static str,
    seeds: Vec<(PathBuf, Vec<u8>)>,
    run: fn(&[u8]) -> Verdict,
    /// Default iterations (each target's cost differs: an EXR decode is the slowest).
    iterations: usize,
}

fn targets() -> Vec<Target> {
    let (gltf, glb) = gltf_seeds();
    // A small ZIP-compressed EXR with metadata, besides the smallest maps of content/envmaps.
    let small = std::env::temp_dir().join(format!("lucent-fuzz-seed-{}.exr", std::process::id()));
    let mut img = image::HdrImage::new(16, 8);
    for (i, p) in img.pixels.iter_mut().enumerate() {
        *p = [i as f32 * 0.1, 1.0, -0.01];
    }
    img.metadata.push(("lucent.spp".into(), "4".into()));
    image::write_exr(&small, &img).unwrap();
    let mut exr = vec![(small.clone(), std::fs::read(&small).unwrap())];
    std::fs::remove_file(&small).unwrap();
    exr.extend(seeds("envmaps", "exr", 150_000));
    vec![
        Target {
            name: "scene",
            seeds: seeds("scenes", "ron", u64::MAX),
            run: run_scene,
            iterations: 100000,
        },
        Target {
            name: "lights",
            seeds: seeds("envmaps", "ron", u64::MAX),
            run: run_lights,
            iterations: 20000,
        },
        Target {
            name: "obj",
            seeds: seeds("meshes", "obj", 60_000),
            run: run_obj,
            iterations: 3000,
        },
        Target {
            name: "gltf",
            seeds: vec![("triangle.gltf".into(), gltf)],
            run: run_gltf,
            iterations: 100000,
        },
        Target {
            name: "glb",
            seeds: vec![("triangle.glb".into(), glb)],
            run: run_gltf,
            iterations: 100000,
        },
        Target {
            name: "gltf-scene",
            seeds: vec![
                (
                    BLENDER_SCENE.into(),
                    std::fs::read(content(BLENDER_SCENE)).unwrap(),
                ),
                ("generated.gltf".into(), generated::gltf_text().into_bytes()),
                ("external.gltf".into(), external_buffer_seed()),
                ("generated.glb".into(), generated::glb_bytes()),
            ],
            run: run_gltf_scene,
            iterations: 20000,
        },
        Target {
            name: "exr",
            seeds: exr,
            run: run_exr,
            iterations: 600,
        },
    ]
}

#[test]
fn loaders_survive_mutated_content() {
    let env = |k: &str| std::env::var(k).ok();
    let iters: Option<usize> =
        env("LUCENT_FUZZ_ITERS").map(|v| v.parse().expect("LUCENT_FUZZ_ITERS"));
    let seconds: Option<f64> =
        env("LUCENT_FUZZ_SECONDS").map(|v| v.parse().expect("LUCENT_FUZZ_SECONDS"));
    let seed: u64 = env("LUCENT_FUZZ_SEED").map_or(1, |v| v.parse().expect("LUCENT_FUZZ_SEED"));
    let only = env("LUCENT_FUZZ_TARGET");
    let mut failures = Vec::new();
    for t in targets() {
        if only.as_deref().is_some_and(|o| o != t.name) {
            continue;
        }
        let mut rng = Rng(SplitMix64::new(seed ^ (t.name.len() as u64 * 0x1000_0001)));
        let start = Instant::now();
        let (mut n, mut accepted) = (0, 0);
        loop {
            let done = match seconds {
                Some(limit) => start.elapsed().as_secs_f64() >= limit,
                None => n >= iters.unwrap_or(t.iterations),
            };
            if done {
                break;
            }
            let i = n;
            n += 1;
            let (origin, bytes) = &t.seeds[rng.below(t.seeds.len())];
            let input = mutate(&mut rng, bytes);
            let outcome = catch_unwind(AssertUnwindSafe(|| (t.run)(&input)))
                .unwrap_or_else(|_| Err("panicked".into()));
            accepted += usize::from(outcome == Ok(true));
            if let Err(why) = outcome {
                let saved = std::env::temp_dir().join(format!("lucent-fuzz-{}-{i}.bin", t.name));
                std::fs::write(&saved, &input).unwrap();
                failures.push(format!(
                    "{} iteration {i} (from {}): {why}; input saved to {}",
                    t.name,
                    origin.display(),
                    saved.display()
                ));
                break;
            }
        }
        println!(
            "fuzz {}: {n} inputs from {} seeds, {accepted} accepted, in {:.1} s",
            t.name,
            t.seeds.len(),
            start.elapsed().as_secs_f64()
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
