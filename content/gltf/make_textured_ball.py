"""Writes Lucent's textured translucent glTF scene with Python's standard library alone.

Run: python3 content/gltf/make_textured_ball.py

It writes three files:

- content/textures/candy.png: 64 x 32 texels, an 8 x 4 checker of a coral red and a cream
  (sRGB), with a thin dark band along the equator;
- content/gltf/textured_ball.gltf: a UV sphere of radius 3 file units (30 mm at the scene's
  extras.lucent unit_mm of 10) whose material is a KHR_materials_volume_scatter medium with that
  image as its multiscatterColorTexture (the image and the mesh as data URIs, so the file stands
  alone), a sun (KHR_lights_punctual) and a camera;
- nothing else: content/scenes/textured_ball.ron is the same scene in RON (a `Look` material with
  the PNG as its texture), written by hand.

The sphere has 48 segments around and 24 from pole to pole, with its own vertices along the seam
(u = 0 and u = 1) and at the poles, as every textured sphere has.
"""

import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
CONTENT = os.path.dirname(HERE)

WIDTH, HEIGHT = 64, 32
CORAL = (226, 92, 70)
CREAM = (244, 226, 196)
BAND = (70, 40, 60)


def texel(x, y):
    if HEIGHT // 2 - 1 <= y <= HEIGHT // 2:
        return BAND
    return CORAL if (x // 8 + y // 8) % 2 == 0 else CREAM


def png(width, height, pixel):
    rows = b"".join(
        b"\x00" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows, 9))
        + chunk(b"IEND", b"")
    )


def sphere(radius, around, down):
    positions, normals, uvs, indices = [], [], [], []
    for i in range(down + 1):
        theta = math.pi * i / down
        for j in range(around + 1):
            phi = 2.0 * math.pi * j / around
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
            positions.append(tuple(radius * c for c in n))
            normals.append(n)
            uvs.append((j / around, i / down))
    row = around + 1
    for i in range(down):
        for j in range(around):
            a, b = i * row + j, i * row + j + 1
            c, d = (i + 1) * row + j, (i + 1) * row + j + 1
            # Counter-clockwise seen from outside; the pole rows' degenerate halves left out.
            if i != 0:
                indices += [a, c, b]
            if i != down - 1:
                indices += [b, c, d]
    return positions, normals, uvs, indices


def main():
    image = png(WIDTH, HEIGHT, texel)
    with open(os.path.join(CONTENT, "textures", "candy.png"), "wb") as f:
        f.write(image)

    positions, normals, uvs, indices = sphere(3.0, 48, 24)
    buffer = b"".join(struct.pack("<3f", *p) for p in positions)
    buffer += b"".join(struct.pack("<3f", *n) for n in normals)
    buffer += b"".join(struct.pack("<2f", *t) for t in uvs)
    buffer += b"".join(struct.pack("<I", i) for i in indices)
    n = len(positions)
    views = [(0, 12 * n), (12 * n, 12 * n), (24 * n, 8 * n), (32 * n, 4 * len(indices))]
    # The light shines down its node's -Z: this rotation turns -Z towards (0.6, -0.6, -0.5), so
    # the light comes from the upper left, in front.
    towards = (-0.6, 0.6, 0.5)
    length = math.sqrt(sum(c * c for c in towards))
    t = [c / length for c in towards]
    # The shortest arc from +Z to t.
    axis = (-t[1], t[0], 0.0)
    half = math.acos(max(-1.0, min(1.0, t[2]))) / 2.0
    s = math.sin(half) / max(1e-12, math.sqrt(axis[0] ** 2 + axis[1] ** 2))
    rotation = [axis[0] * s, axis[1] * s, 0.0, math.cos(half)]
    e = math.exp(-1.0)
    gltf = {
        "asset": {"version": "2.0", "generator": "content/gltf/make_textured_ball.py"},
        "extensionsUsed": [
            "KHR_lights_punctual",
            "KHR_materials_volume",
            "KHR_materials_volume_scatter",
            "KHR_materials_diffuse_transmission",
            "KHR_materials_ior",
        ],
        "extensions": {
            "KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 5.0}]}
        },
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2], "extras": {"lucent": {"unit_mm": 10.0}}}],
        "nodes": [
            {"name": "ball", "mesh": 0},
            {"name": "camera", "camera": 0, "translation": [0.0, 0.0, 24.0]},
            {"name": "sun", "rotation": rotation, "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "cameras": [
            {"type": "perspective", "perspective": {"yfov": math.radians(18.0), "aspectRatio": 1.0, "znear": 0.1}}
        ],
        "meshes": [
            {
                "name": "ball",
                "primitives": [
                    {
                        "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                        "indices": 3,
                        "material": 0,
                    }
                ],
            }
        ],
        # A wax-like medium: mean free path 0.4 mm (attenuationColor 1/e over 0.04 units), eta
        # 1.4; the texture is its colour.
        "materials": [
            {
                "name": "candy",
                "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 0.35},
                "extensions": {
                    "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 1.0},
                    "KHR_materials_ior": {"ior": 1.4},
                    "KHR_materials_volume": {"attenuationColor": [e, e, e], "attenuationDistance": 0.04},
                    "KHR_materials_volume_scatter": {
                        "multiscatterColor": [1.0, 1.0, 1.0],
                        "multiscatterColorTexture": {"index": 0},
                    },
                },
            }
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 10497, "wrapT": 33071}],
        "images": [{"uri": "data:image/png;base64," + base64.b64encode(image).decode()}],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": n,
                "type": "VEC3",
                "min": [min(p[k] for p in positions) for k in range(3)],
                "max": [max(p[k] for p in positions) for k in range(3)],
            },
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": l} for o, l in views],
        "buffers": [
            {
                "byteLength": len(buffer),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(buffer).decode(),
            }
        ],
    }
    with open(os.path.join(HERE, "textured_ball.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")


main()
