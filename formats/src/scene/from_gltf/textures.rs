//! The textures of a glTF file: `textures[i]` decoded from its `source` image (a buffer view, a
//! `data:` URI or a file beside the glTF file; PNG or JPEG) with its sampler's wrap modes, and a
//! textureInfo's KHR_texture_transform.
//!
//! Textures, images and samplers are read from the file's JSON: the `gltf` crate's image
//! accessor unwraps a missing `mimeType` or `uri`, which a damaged file must not turn into a
//! panic. Buffer views and buffers come from the parsed file ([`GltfFile`]), whose buffers were
//! resolved and checked when the geometry was read. Filters are not read: sampling is always
//! bilinear ([`Texture::sample`]).

use super::warnings::number_field;
use crate::files;
use crate::mesh::{GltfFile, relative_file};
use crate::texture::{ColourSpace, Texture, UvTransform, Wrap, decode};
use serde_json::Value;
use std::borrow::Cow;
use std::path::Path;

/// The file's `textures[index]` decoded in `colour` with its sampler's wrap modes; `folder` is
/// the glTF file's folder, which image files are read from (none: embedded images only).
/// Errors name the texture and its image and say what is wrong.
pub(crate) fn read_texture(
    file: &GltfFile,
    json: &Value,
    folder: Option<&Path>,
    index: usize,
    colour: ColourSpace,
) -> Result<Texture, String> {
    let textures = list(json, "textures");
    let texture = textures.get(index).ok_or_else(|| {
        format!(
            "texture {index} does not exist ({})",
            available(textures.len(), "textures")
        )
    })?;
    let at = |m: String| format!("texture {index}: {m}");
    let source = texture.get("source").ok_or_else(|| {
        at(
            "has no `source` image (images of extensions such as KHR_texture_basisu are not \
            read)"
                .into(),
        )
    })?;
    let images = list(json, "images");
    let (image_index, image) = entry(images, source).ok_or_else(|| {
        at(format!(
            "source = {source} ({})",
            available(images.len(), "images")
        ))
    })?;
    let (bytes, what) =
        image_bytes(file, folder, image).map_err(|m| at(format!("image {image_index}: {m}")))?;
    let mut out =
        decode(&bytes, &what, colour).map_err(|m| at(format!("image {image_index}: {m}")))?;
    out.wrap = wrap(json, texture).map_err(at)?;
    Ok(out)
}

/// A textureInfo's `extensions.KHR_texture_transform`, the identity where it has none. Every
/// number must be finite (as 32-bit floats) and `texCoord` a TEXCOORD set; errors name the
/// field.
pub(crate) fn texture_transform(texture_info: &Value) -> Result<UvTransform, String> {
    const EXT: &str = "KHR_texture_transform";
    let Some(ext) = texture_info.get("extensions").and_then(|e| e.get(EXT)) else {
        return Ok(UvTransform::default());
    };
    if !ext.is_object() {
        return Err(format!("{EXT} = {ext} (expected an object)"));
    }
    let d = UvTransform::default();
    let finite = |key: &str, v: &[f32]| {
        if v.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            let numbers = if v.len() == 1 {
                "a finite number"
            } else {
                "finite numbers"
            };
            Err(format!(
                "{EXT}.{key} = {} (expected {numbers} within the 3.4e38 range of 32-bit floats)",
                ext[key]
            ))
        }
    };
    let pair = |key: &str, default: [f32; 2]| match ext.get(key) {
        None => Ok(default),
        Some(v) => serde_json::from_value::<[f64; 2]>(v.clone())
            .map(|p| p.map(|c| c as f32))
            .map_err(|_| format!("{EXT}.{key} = {v} (expected 2 numbers)")),
    };
    let offset = pair("offset", d.offset)?;
    finite("offset", &offset)?;
    let scale = pair("scale", d.scale)?;
    finite("scale", &scale)?;
    let rotation = number_field(ext, "rotation", d.rotation).map_err(|e| format!("{EXT}.{e}"))?;
    finite("rotation", &[rotation])?;
    let tex_coord = match ext.get("texCoord") {
        None => None,
        Some(t) => Some(
            t.as_u64()
                .and_then(|t| u32::try_from(t).ok())
                .ok_or_else(|| {
                    format!("{EXT}.texCoord = {t} (expected a TEXCOORD set: 0, 1, ...)")
                })?,
        ),
    };
    Ok(UvTransform {
        offset,
        rotation,
        scale,
        tex_coord,
    })
}

/// The array `key` of the file's JSON, empty where it has none.
fn list<'a>(json: &'a Value, key: &str) -> &'a [Value] {
    json[key].as_array().map_or(&[], Vec::as_slice)
}

/// The element of `items` that `index` (a JSON value) names, with its index.
fn entry<'a>(items: &'a [Value], index: &Value) -> Option<(usize, &'a Value)> {
    let i = usize::try_from(index.as_u64()?).ok()?;
    Some((i, items.get(i)?))
}

/// The indices that exist in a list of `count` `what`, in words.
fn available(count: usize, what: &str) -> String {
    match count {
        0 => format!("the file has no {what}"),
        n => format!(
            "expected 0 to {}, an index into the file's {n} {what}",
            n - 1
        ),
    }
}

/// The encoded bytes of an image and what to call them in messages: the slice of its buffer
/// view, its `data:` URI decoded, or the file its URI names.
fn image_bytes(
    file: &GltfFile,
    folder: Option<&Path>,
    image: &Value,
) -> Result<(Vec<u8>, String), String> {
    let expected = "(expected \"image/png\" or \"image/jpeg\")";
    let image_type = |t: &str| matches!(t, "image/png" | "image/jpeg");
    let mime = match image.get("mimeType") {
        None => None,
        Some(m) => Some(
            m.as_str()
                .filter(|t| image_type(t))
                .ok_or_else(|| format!("mimeType = {m} {expected}"))?,
        ),
    };
    match (image.get("uri"), image.get("bufferView")) {
        (Some(_), Some(_)) => Err("has both `uri` and `bufferView` (expected one)".into()),
        (None, None) => Err("has neither `uri` nor `bufferView` (expected one)".into()),
        (None, Some(view)) => {
            if mime.is_none() {
                return Err(format!(
                    "bufferView {view} without a mimeType (glTF requires one with a buffer view) {expected}"
                ));
            }
            let v = view
                .as_u64()
                .and_then(|v| usize::try_from(v).ok())
                .ok_or_else(|| format!("bufferView = {view} (expected an index)"))?;
            Ok((view_bytes(file, v)?, format!("buffer view {v}")))
        }
        (Some(uri), None) => {
            let uri = uri
                .as_str()
                .ok_or_else(|| format!("uri = {uri} (expected a string)"))?;
            if let Some(rest) = uri.strip_prefix("data:") {
                let media = rest.split_once(";base64,").map(|(m, _)| m);
                if !media.is_some_and(image_type) {
                    return Err(format!(
                        "a data: URI of type `{}` {expected}, base64-encoded",
                        media.unwrap_or(rest.split(',').next().unwrap_or_default())
                    ));
                }
                // The geometry's own data: URI reader. It pads the bytes with zeros to a
                // multiple of 4, which PNG and JPEG decoders ignore after the image's end.
                let bytes = gltf::buffer::Data::from_source(gltf::buffer::Source::Uri(uri), None)
                    .map_err(|e| format!("data: URI: {e}"))?;
                Ok((bytes.0, "data: URI".into()))
            } else {
                let path = relative_file(folder, uri, "image", "the glTF file")?;
                let bytes = files::read_regular(&path).map_err(|e| e.to_string())?;
                Ok((bytes, path.display().to_string()))
            }
        }
    }
}

/// The bytes of buffer view `v`, checked to lie inside its buffer.
fn view_bytes(file: &GltfFile, v: usize) -> Result<Vec<u8>, String> {
    let doc = &file.gltf.document;
    let view = doc.views().nth(v).ok_or_else(|| {
        format!(
            "bufferView = {v} ({})",
            available(doc.views().count(), "buffer views")
        )
    })?;
    let b = view.buffer().index();
    let data = buffer_bytes(file, view.buffer()).map_err(|m| format!("buffer {b}: {m}"))?;
    let (offset, length) = (view.offset(), view.length());
    offset
        .checked_add(length)
        .and_then(|end| data.get(offset..end))
        .map(<[u8]>::to_vec)
        .ok_or_else(|| {
            format!(
                "buffer view {v} (offset {offset}, {length} bytes) does not fit in buffer {b} ({} bytes)",
                data.len()
            )
        })
}

/// A buffer's bytes as the geometry reader resolved it: the GLB binary chunk, a `data:` URI, or
/// the external file it checked (the n-th external buffer is `file.external[n]`).
fn buffer_bytes<'a>(file: &'a GltfFile, buffer: gltf::Buffer) -> Result<Cow<'a, [u8]>, String> {
    use gltf::buffer::Source;
    let external =
        |b: &gltf::Buffer| matches!(b.source(), Source::Uri(u) if !u.starts_with("data:"));
    match buffer.source() {
        Source::Bin => file
            .gltf
            .blob
            .as_deref()
            .map(Cow::Borrowed)
            .ok_or_else(|| "refers to a binary chunk the file does not have".into()),
        Source::Uri(uri) if uri.starts_with("data:") => {
            gltf::buffer::Data::from_source(buffer.source(), None)
                .map(|d| Cow::Owned(d.0))
                .map_err(|e| e.to_string())
        }
        Source::Uri(_) => {
            let n = file
                .gltf
                .document
                .buffers()
                .take(buffer.index())
                .filter(external)
                .count();
            let path = file
                .external
                .get(n)
                .ok_or("an external file the geometry reader did not read")?;
            files::read_regular(path)
                .map(Cow::Owned)
                .map_err(|e| e.to_string())
        }
    }
}

/// The wrap modes of a texture's `sampler` (`wrapS`, `wrapT`; Repeat where absent).
fn wrap(json: &Value, texture: &Value) -> Result<[Wrap; 2], String> {
    let Some(s) = texture.get("sampler") else {
        return Ok([Wrap::Repeat; 2]);
    };
    let samplers = list(json, "samplers");
    let (i, sampler) = entry(samplers, s)
        .ok_or_else(|| format!("sampler = {s} ({})", available(samplers.len(), "samplers")))?;
    let axis = |key: &str| match sampler.get(key) {
        None => Ok(Wrap::Repeat),
        Some(code) => code.as_u64().and_then(Wrap::from_gltf).ok_or_else(|| {
            format!(
                "sampler {i}: {key} = {code} (expected 10497 REPEAT, 33071 CLAMP_TO_EDGE or \
                 33648 MIRRORED_REPEAT)"
            )
        }),
    };
    Ok([axis("wrapS")?, axis("wrapT")?])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::tests::png;
    use serde_json::json;

    /// Standard base64 with padding (RFC 4648), for data: URIs.
    fn base64(bytes: &[u8]) -> String {
        const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::new();
        for c in bytes.chunks(3) {
            let n = c
                .iter()
                .enumerate()
                .fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
            for k in 0..4 {
                out.push(if k <= c.len() {
                    ABC[(n >> (18 - 6 * k) & 63) as usize] as char
                } else {
                    '='
                });
            }
        }
        out
    }

    /// A 2 x 1 RGB PNG: red, then 50 % grey (sRGB 128).
    fn red_grey() -> Vec<u8> {
        png(&image::RgbImage::from_raw(2, 1, vec![255, 0, 0, 128, 128, 128]).unwrap())
    }

    /// A glTF document with one empty scene and `rest`'s fields.
    fn document(rest: Value) -> Value {
        let mut doc = json!({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}]});
        for (k, v) in rest.as_object().unwrap() {
            doc[k] = v.clone();
        }
        doc
    }

    fn parse(doc: &Value, folder: Option<&Path>) -> GltfFile {
        GltfFile::parse(doc.to_string().as_bytes(), folder, Path::new("t.gltf")).unwrap()
    }

    fn assert_red_grey(t: &Texture, colour: ColourSpace) {
        let grey = match colour {
            ColourSpace::Srgb => 0.2158605,
            ColourSpace::Linear => 128.0 / 255.0,
        };
        assert_eq!((t.width, t.height), (2, 1));
        assert_eq!(t.texels[0], [1.0, 0.0, 0.0, 1.0]);
        assert!(
            t.texels[1][..3].iter().all(|c| (c - grey).abs() < 1e-6),
            "{t:?}"
        );
    }

    #[test]
    fn a_data_uri_image_is_decoded_with_its_sampler() {
        let doc = document(json!({
            "textures": [{"source": 0, "sampler": 0}, {"source": 0}],
            "images": [{"uri": format!("data:image/png;base64,{}", base64(&red_grey()))}],
            "samplers": [{"wrapS": 33071, "wrapT": 33648, "magFilter": 9728}]
        }));
        let file = parse(&doc, None);
        let t = read_texture(&file, &doc, None, 0, ColourSpace::Srgb).unwrap();
        assert_red_grey(&t, ColourSpace::Srgb);
        assert_eq!(t.wrap, [Wrap::ClampToEdge, Wrap::MirroredRepeat]);
        let t = read_texture(&file, &doc, None, 1, ColourSpace::Linear).unwrap();
        assert_red_grey(&t, ColourSpace::Linear);
        assert_eq!(t.wrap, [Wrap::Repeat; 2]);
    }

    #[test]
    fn a_buffer_view_image_is_read_from_the_glb_chunk() {
        let image = red_grey();
        let mut bin = vec![7u8; 5];
        bin.extend(&image);
        let doc = document(json!({
            "textures": [{"source": 0}, {"source": 1}],
            "images": [
                {"bufferView": 0, "mimeType": "image/png"},
                {"bufferView": 1, "mimeType": "image/png"}
            ],
            "buffers": [{"byteLength": bin.len()}],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 5, "byteLength": image.len()},
                {"buffer": 0, "byteOffset": 0, "byteLength": 5}
            ]
        }));
        let bytes = crate::mesh::glb(&doc.to_string(), &bin);
        let file = GltfFile::parse(&bytes, None, Path::new("t.glb")).unwrap();
        let t = read_texture(&file, &doc, None, 0, ColourSpace::Srgb).unwrap();
        assert_red_grey(&t, ColourSpace::Srgb);
        // The five bytes before the image are no image.
        let e = read_texture(&file, &doc, None, 1, ColourSpace::Srgb).unwrap_err();
        assert!(
            e.starts_with("texture 1: image 1: buffer view 1: image: not a PNG or JPEG"),
            "{e}"
        );
    }

    #[test]
    fn an_image_file_is_read_beside_the_gltf_file_and_nowhere_else() {
        let dir = std::env::temp_dir().join(format!("lucent-gltf-textures-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("maps")).unwrap();
        std::fs::write(dir.join("maps/red grey.png"), red_grey()).unwrap();
        let doc = document(json!({
            "textures": [{"source": 0}, {"source": 1}, {"source": 2}, {"source": 3}, {"source": 4}],
            "images": [
                {"uri": "maps/red%20grey.png", "mimeType": "image/png"},
                {"uri": "../outside.png"},
                {"uri": "missing.png"},
                {"uri": "maps"},
                {"uri": "https://example.com/a.png"}
            ]
        }));
        let file = parse(&doc, Some(&dir));
        let read = |i| read_texture(&file, &doc, Some(&dir), i, ColourSpace::Srgb);
        assert_red_grey(&read(0).unwrap(), ColourSpace::Srgb);
        for (i, want) in [
            (1, "leads out of the folder through `..`"),
            (2, "missing.png: "),
            (3, "is a folder, not a regular file"),
            (4, "is not supported"),
        ] {
            let e = read(i).unwrap_err();
            assert!(
                e.starts_with(&format!("texture {i}: image {i}: ")) && e.contains(want),
                "{e}"
            );
        }
        assert!(
            read(1)
                .unwrap_err()
                .contains(crate::mesh::ALLOW_OUTSIDE_VAR)
        );
        let e = read_texture(&file, &doc, None, 0, ColourSpace::Srgb).unwrap_err();
        assert!(e.contains("only embedded images"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_textures_and_images_are_named_errors() {
        let doc = document(json!({
            "textures": [{"source": 0}],
            "images": [{"uri": format!("data:image/png;base64,{}", base64(&red_grey()))}]
        }));
        let file = parse(&doc, None);
        let err = |json: Value, index| {
            read_texture(&file, &json, None, index, ColourSpace::Srgb).unwrap_err()
        };
        assert_eq!(
            err(doc.clone(), 1),
            "texture 1 does not exist (expected 0 to 0, an index into the file's 1 textures)"
        );
        let with = |textures: Value, images: Value| {
            document(json!({"textures": textures, "images": images, "samplers": [{"wrapS": 9729}]}))
        };
        let png = json!([{"uri": format!("data:image/png;base64,{}", base64(&red_grey()))}]);
        for (textures, images, want) in [
            (json!([{}]), png.clone(), "texture 0: has no `source` image"),
            (
                json!([{"source": 1}]),
                png.clone(),
                "texture 0: source = 1 (expected 0 to 0, an index into the file's 1 images)",
            ),
            (
                json!([{"source": 0, "sampler": 0}]),
                png.clone(),
                "texture 0: sampler 0: wrapS = 9729 (expected 10497 REPEAT",
            ),
            (
                json!([{"source": 0, "sampler": 3}]),
                png.clone(),
                "texture 0: sampler = 3 (expected 0 to 0",
            ),
            (
                json!([{"source": 0}]),
                json!([{"uri": "data:image/webp;base64,AAAA"}]),
                "texture 0: image 0: a data: URI of type `image/webp` (expected \"image/png\"",
            ),
            (
                json!([{"source": 0}]),
                json!([{"uri": "x.ktx2", "mimeType": "image/ktx2"}]),
                "texture 0: image 0: mimeType = \"image/ktx2\" (expected",
            ),
            (
                json!([{"source": 0}]),
                json!([{"bufferView": 0}]),
                "texture 0: image 0: bufferView 0 without a mimeType",
            ),
            (
                json!([{"source": 0}]),
                json!([{"bufferView": 4, "mimeType": "image/png"}]),
                "texture 0: image 0: bufferView = 4 (the file has no buffer views)",
            ),
            (
                json!([{"source": 0}]),
                json!([{}]),
                "texture 0: image 0: has neither",
            ),
            (
                json!([{"source": 0}]),
                json!([{"uri": "data:image/png;base64,iVBORw0KGgo="}]),
                "texture 0: image 0: data: URI: image: not a readable PNG",
            ),
        ] {
            let e = err(with(textures, images), 0);
            assert!(e.starts_with(want), "{e}\nexpected: {want}");
        }
    }

    #[test]
    fn texture_transforms_are_read_with_defaults_and_named_errors() {
        let info = |t: Value| json!({"index": 0, "extensions": {"KHR_texture_transform": t}});
        assert_eq!(
            texture_transform(&json!({"index": 0})).unwrap(),
            UvTransform::default()
        );
        assert_eq!(
            texture_transform(&info(json!({}))).unwrap(),
            UvTransform::default()
        );
        let t = texture_transform(&info(json!({
            "offset": [0.5, 0], "rotation": 1.5, "scale": [2, -1], "texCoord": 1
        })))
        .unwrap();
        assert_eq!(
            t,
            UvTransform {
                offset: [0.5, 0.0],
                rotation: 1.5,
                scale: [2.0, -1.0],
                tex_coord: Some(1),
            }
        );
        for (ext, want) in [
            (
                json!({"offset": [1]}),
                "KHR_texture_transform.offset = [1] (expected 2 numbers)",
            ),
            (
                json!({"scale": "big"}),
                "KHR_texture_transform.scale = \"big\" (expected 2 numbers)",
            ),
            (
                json!({"scale": [1, 1e39]}),
                "KHR_texture_transform.scale = [1,1e+39] (expected finite",
            ),
            (
                json!({"rotation": "x"}),
                "KHR_texture_transform.rotation = \"x\" (expected a number)",
            ),
            (
                json!({"rotation": -1e300}),
                "KHR_texture_transform.rotation = -1e+300 (expected a finite number",
            ),
            (
                json!({"texCoord": -1}),
                "KHR_texture_transform.texCoord = -1 (expected a TEXCOORD set",
            ),
            (
                json!([1, 2]),
                "KHR_texture_transform = [1,2] (expected an object)",
            ),
        ] {
            let e = texture_transform(&info(ext)).unwrap_err();
            assert!(e.starts_with(want), "{e}\nexpected: {want}");
        }
    }
}
