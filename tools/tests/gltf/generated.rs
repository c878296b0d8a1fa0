//! The glTF scene the tests build by hand (three nodes under rotations and scales, a cube with
//! one normal per face, a camera, a directional and a point light, a KHR_materials_volume + ior
//! material, a preset through `extras.lucent` and an opaque floor), as `.gltf` text with a
//! `data:` buffer and as GLB bytes.

/// Standard base64 with padding (RFC 4648), for `data:` URIs.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The binary data: a unit cube (24 vertices, one normal per face, so its edges are hard) and
/// a unit floor quad, each as positions, normals and u16 indices.
struct Geometry {
    bytes: Vec<u8>,
    /// (byte offset, byte length) of each buffer view, in the order the JSON names them.
    views: Vec<(usize, usize)>,
}

pub const CUBE_FACES: [[f32; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

fn geometry() -> Geometry {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut idx: Vec<u16> = Vec::new();
    for n in CUBE_FACES {
        let n = glam::Vec3::from(n);
        // Two axes in the face with u x v = n, so the quad is counter-clockwise seen from outside.
        let u = if n.x.abs() > 0.5 {
            glam::Vec3::Y
        } else {
            glam::Vec3::X
        };
        let v = n.cross(u);
        let base = pos.len() as u16;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            pos.push(0.5 * (n + a * u + b * v));
            nrm.push(n);
        }
        idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let floor_pos = [
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [-1.0, 0.0, -1.0],
    ];
    let floor_idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes = Vec::new();
    let mut views = Vec::new();
    let mut push = |data: Vec<u8>, bytes: &mut Vec<u8>| {
        views.push((bytes.len(), data.len()));
        bytes.extend(data);
        while !bytes.len().is_multiple_of(4) {
            bytes.push(0);
        }
    };
    let f32s = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
    let vec3 = |v: &[glam::Vec3]| v.iter().map(|p| p.to_array()).collect::<Vec<_>>();
    push(f32s(&vec3(&pos)), &mut bytes);
    push(f32s(&vec3(&nrm)), &mut bytes);
    push(
        idx.iter().flat_map(|i| i.to_le_bytes()).collect(),
        &mut bytes,
    );
    push(f32s(&floor_pos), &mut bytes);
    push(f32s(&[[0.0, 1.0, 0.0]; 4]), &mut bytes);
    push(
        floor_idx.iter().flat_map(|i| i.to_le_bytes()).collect(),
        &mut bytes,
    );
    Geometry { bytes, views }
}

/// The test scene's JSON; `buffer` is the buffer object (a data URI, or the GLB chunk).
fn scene_json(g: &Geometry, buffer: &str) -> String {
    let views: Vec<String> = g
        .views
        .iter()
        .map(|(o, l)| format!(r#"{{"buffer": 0, "byteOffset": {o}, "byteLength": {l}}}"#))
        .collect();
    format!(
        r#"{{
  "asset": {{"version": "2.0", "generator": "lucent tools/tests/gltf.rs"}},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_volume", "KHR_materials_ior", "KHR_materials_transmission"],
  "scene": 0,
  "scenes": [{{"nodes": [0, 1, 3, 4, 5, 6]}}],
  "nodes": [
    {{"name": "slab", "mesh": 0, "translation": [-0.6, 0.0, 0.0], "rotation": [0.0, 0.25881905, 0.0, 0.9659258], "scale": [0.5, 0.3, 0.4]}},
    {{"name": "turntable", "rotation": [0.0, 0.70710678, 0.0, 0.70710678], "children": [2]}},
    {{"name": "gem", "mesh": 1, "translation": [1.0, 0.0, 0.0], "scale": [0.5, 0.5, 0.5]}},
    {{"name": "floor", "mesh": 2, "translation": [0.0, -0.5, 0.0], "scale": [3.0, 1.0, 3.0]}},
    {{"name": "cam", "camera": 0, "translation": [0.0, 0.5, 4.0]}},
    {{"name": "sun", "rotation": [-0.5, 0.0, 0.0, 0.8660254], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
    {{"name": "bulb", "translation": [1.0, 1.5, 1.0], "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}}
  ],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.6, "aspectRatio": 1.0, "znear": 0.01}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [
    {{"type": "directional", "color": [1.0, 0.9, 0.8], "intensity": 2.0}},
    {{"type": "point", "intensity": 5.0}}
  ]}}}},
  "materials": [
    {{"name": "jade", "pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.8, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.4}},
      "extensions": {{"KHR_materials_volume": {{"attenuationColor": [0.5, 0.8, 0.6], "attenuationDistance": 0.01}},
                     "KHR_materials_ior": {{"ior": 1.45}}, "KHR_materials_transmission": {{"transmissionFactor": 1.0}}}},
      "extras": {{"lucent": {{"sigma_s": [2.0, 2.2, 2.5], "g": 0.1}}}}}},
    {{"name": "stone", "pbrMetallicRoughness": {{"metallicFactor": 0.0, "roughnessFactor": 0.3}}, "extras": {{"lucent": {{"preset": "marble"}}}}}},
    {{"name": "ground", "pbrMetallicRoughness": {{"baseColorFactor": [0.6, 0.55, 0.5, 1.0], "metallicFactor": 0.0}}}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2, "material": 1}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 3, "NORMAL": 4}}, "indices": 5, "material": 2}}]}}
  ],
  "buffers": [{buffer}],
  "bufferViews": [{views}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
    {{"bufferView": 1, "componentType": 5126, "count": 24, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5123, "count": 36, "type": "SCALAR"}},
    {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]}},
    {{"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC3"}},
    {{"bufferView": 5, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ]
}}"#,
        views = views.join(", ")
    )
}

/// The test scene as glTF with its buffer in a data URI.
pub fn gltf_text() -> String {
    let g = geometry();
    let buffer = format!(
        r#"{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}"#,
        g.bytes.len(),
        base64(&g.bytes)
    );
    scene_json(&g, &buffer)
}

/// The test scene as GLB: the JSON chunk and the binary chunk (glTF 2.0, section 4.4).
pub fn glb_bytes() -> Vec<u8> {
    let g = geometry();
    let mut json = scene_json(&g, &format!(r#"{{"byteLength": {}}}"#, g.bytes.len())).into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + g.bytes.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(json);
    out.extend((g.bytes.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&g.bytes);
    out
}

/// The keyframe times of the animated scene's channels, and the time the tests pose it at
/// (between the second and the third keyframe).
pub const KEY_TIMES: [f32; 3] = [0.0, 1.0, 2.0];
pub const POSE_TIME: f32 = 1.4;

/// The motion of the animated scene, as closed forms of time: the slab's translation, the
/// turntable's rotation (as a quaternion before normalisation) and the gem's scale, each with
/// its derivative (the CUBICSPLINE tangents). For LINEAR and STEP the motion is linear in time
/// (the rotation turns at a constant rate about one axis), so linear interpolation of its
/// keyframes gives it back exactly; for CUBICSPLINE it is cubic, which the Hermite spline of
/// its values and derivatives gives back exactly.
struct Motion {
    cubic: bool,
}

type Curve = (glam::Vec4, glam::Vec4);

/// One channel of the animation: the property's glTF path, the node it drives, its motion and
/// the number of components of its values.
struct Track {
    path: &'static str,
    node: usize,
    curve: fn(&Motion, f32) -> Curve,
    dims: usize,
}

impl Motion {
    fn translation(&self, t: f32) -> Curve {
        if self.cubic {
            (
                glam::Vec4::new(
                    -0.6 + 0.2 * t,
                    0.05 * t * t * t - 0.1 * t,
                    0.02 * t * t,
                    0.0,
                ),
                glam::Vec4::new(0.2, 0.15 * t * t - 0.1, 0.04 * t, 0.0),
            )
        } else {
            (
                glam::Vec4::new(-0.6 + 0.3 * t, 0.1 * t, 0.0, 0.0),
                glam::Vec4::ZERO,
            )
        }
    }

    fn rotation(&self, t: f32) -> Curve {
        if self.cubic {
            (
                glam::Vec4::new(0.0, 1.0 + 0.3 * t, 0.0, 1.0 - 0.2 * t),
                glam::Vec4::new(0.0, 0.3, 0.0, -0.2),
            )
        } else {
            // 90 degrees about y, turning 30 degrees a second.
            let angle = (90.0 + 30.0 * t).to_radians();
            (
                glam::Vec4::from(glam::Quat::from_rotation_y(angle)),
                glam::Vec4::ZERO,
            )
        }
    }

    fn scale(&self, t: f32) -> Curve {
        if self.cubic {
            (
                glam::Vec4::new(
                    0.5 + 0.1 * t * t,
                    0.5,
                    0.5 - 0.05 * t + 0.01 * t * t * t,
                    0.0,
                ),
                glam::Vec4::new(0.2 * t, 0.0, -0.05 + 0.03 * t * t, 0.0),
            )
        } else {
            (
                glam::Vec4::new(0.5 + 0.1 * t, 0.5 - 0.1 * t, 0.5, 0.0),
                glam::Vec4::ZERO,
            )
        }
    }
}

/// The test scene with an animation "motion" of three channels sampled with `interpolation`
/// (`LINEAR`, `STEP` or `CUBICSPLINE`): the slab's translation, the turntable's rotation (which
/// carries the gem, its child) and the gem's non-uniform scale, keyed at [`KEY_TIMES`]; and
/// the same scene without animation, its nodes posed as the motion's closed forms give them at
/// [`POSE_TIME`] (at the keyframe before it for STEP).
pub fn animated_gltf(interpolation: &str) -> (String, String) {
    let motion = Motion {
        cubic: interpolation == "CUBICSPLINE",
    };
    let tracks = [
        Track {
            path: "translation",
            node: 0,
            curve: Motion::translation,
            dims: 3,
        },
        Track {
            path: "rotation",
            node: 1,
            curve: Motion::rotation,
            dims: 4,
        },
        Track {
            path: "scale",
            node: 2,
            curve: Motion::scale,
            dims: 3,
        },
    ];
    let mut data: Vec<u8> = KEY_TIMES.iter().flat_map(|t| t.to_le_bytes()).collect();
    let mut accessors = vec![format!(
        r#"{{"bufferView": 6, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0.0], "max": [2.0]}}"#
    )];
    let mut views = vec![(0, data.len())];
    let (mut channels, mut samplers) = (Vec::new(), Vec::new());
    for (
        k,
        Track {
            path,
            node,
            curve,
            dims,
        },
    ) in tracks.iter().enumerate()
    {
        let start = data.len();
        let mut count = 0;
        for &t in &KEY_TIMES {
            let (value, slope) = curve(&motion, t);
            let elements = if motion.cubic {
                vec![slope, value, slope]
            } else {
                vec![value]
            };
            for e in elements {
                count += 1;
                for c in &e.to_array()[..*dims] {
                    data.extend(c.to_le_bytes());
                }
            }
        }
        views.push((start, data.len() - start));
        let kind = if *dims == 4 { "VEC4" } else { "VEC3" };
        accessors.push(format!(
            r#"{{"bufferView": {}, "componentType": 5126, "count": {count}, "type": "{kind}"}}"#,
            7 + k
        ));
        channels.push(format!(
            r#"{{"sampler": {k}, "target": {{"node": {node}, "path": "{path}"}}}}"#
        ));
        samplers.push(format!(
            r#"{{"input": 6, "output": {}, "interpolation": "{interpolation}"}}"#,
            7 + k
        ));
    }
    let base = gltf_text();
    let view_list: Vec<String> = views
        .iter()
        .map(|(o, l)| format!(r#"{{"buffer": 1, "byteOffset": {o}, "byteLength": {l}}}"#))
        .collect();
    // The animation's data in a second buffer, its views after the geometry's six, its
    // accessors after the geometry's six.
    let animated = base
        .replacen(
            r#""count": 6, "type": "SCALAR"}"#,
            &format!(
                r#""count": 6, "type": "SCALAR"}}, {}"#,
                accessors.join(", ")
            ),
            1,
        )
        .replacen(
            "],\n  \"accessors\"",
            &format!(", {}],\n  \"accessors\"", view_list.join(", ")),
            1,
        )
        .replacen(
            "}],\n  \"bufferViews\"",
            &format!(
                r#"}}, {{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
  "animations": [{{"name": "motion", "channels": [{}], "samplers": [{}]}}],
  "bufferViews""#,
                data.len(),
                base64(&data),
                channels.join(", "),
                samplers.join(", ")
            ),
            1,
        );
    let at = if interpolation == "STEP" {
        KEY_TIMES[1]
    } else {
        POSE_TIME
    };
    let list = |v: glam::Vec4, n: usize| {
        v.to_array()[..n]
            .iter()
            .map(|c| format!("{c:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let rotation = glam::Vec4::from(glam::Quat::from_vec4(motion.rotation(at).0).normalize());
    let posed = base
        .replacen(
            r#""translation": [-0.6, 0.0, 0.0]"#,
            &format!(r#""translation": [{}]"#, list(motion.translation(at).0, 3)),
            1,
        )
        .replacen(
            r#""rotation": [0.0, 0.70710678, 0.0, 0.70710678]"#,
            &format!(r#""rotation": [{}]"#, list(rotation, 4)),
            1,
        )
        .replacen(
            r#""scale": [0.5, 0.5, 0.5]"#,
            &format!(r#""scale": [{}]"#, list(motion.scale(at).0, 3)),
            1,
        );
    (animated, posed)
}
