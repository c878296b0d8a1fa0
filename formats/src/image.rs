//! HDR and LDR images: EXR reading (RGB, RGBA or one channel; half, float or uint) and writing,
//! PNG reading and writing. Pixels are stored row by row from the top. Every write is atomic.

use crate::atomic::{self, Kind};
use crate::error::Result;
use crate::{files, guard, limits};
use std::path::Path;

/// A linear RGB float image.
#[derive(Debug, Clone, PartialEq)]
pub struct HdrImage {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[f32; 3]>,
    /// Text attributes stored with the image (for example the spp of a reference render).
    pub metadata: Vec<(String, String)>,
}

impl HdrImage {
    pub fn new(width: usize, height: usize) -> HdrImage {
        HdrImage {
            width,
            height,
            pixels: vec![[0.0; 3]; width * height],
            metadata: Vec::new(),
        }
    }

    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.pixels[y * self.width + x]
    }

    /// The value of a metadata key, if present.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// An 8-bit RGB image (sRGB-encoded display values).
#[derive(Debug, Clone, PartialEq)]
pub struct LdrImage {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[u8; 3]>,
}

/// Reads the first layer of an EXR file. R, G, B channels are used where present (A is
/// ignored); a file with one channel (for example Y) is read as grey.
pub fn read_exr(path: &Path) -> Result<HdrImage> {
    decode_exr(&files::read_regular(path)?, path)
}

/// Refuses DWA-compressed blocks whose header declares sections larger than any block of the
/// layer can be: the `exr` crate's DWA decoder allocates what a block's header declares before it
/// inflates, so one damaged counter would abort the process on an impossible allocation. Each
/// block starts with eleven little-endian u64 counters (OpenEXR's DwaCompressor: version, then
/// the unknown section's uncompressed and compressed sizes, the AC, DC and RLE compressed sizes,
/// the RLE uncompressed and raw sizes, the AC and DC value counts, the AC coder); a block stored
/// raw (as long as its uncompressed size) has none.
fn check_dwa_blocks(bytes: &[u8], meta: &exr::meta::MetaData, path: &Path) -> Result<()> {
    use exr::block::chunk::CompressedBlock;
    use exr::compression::Compression;
    let unreadable =
        |e: exr::error::Error| crate::Error::image(path, format!("not a readable EXR file: {e}"));
    let chunks = exr::block::read(std::io::Cursor::new(bytes), false)
        .and_then(|r| r.all_chunks(false))
        .map_err(unreadable)?;
    for chunk in chunks {
        let chunk = chunk.map_err(unreadable)?;
        let Some(header) = meta.headers.get(chunk.layer_index) else {
            continue;
        };
        if !matches!(
            header.compression,
            Compression::DWAA(_) | Compression::DWAB(_)
        ) {
            continue;
        }
        let data = match &chunk.compressed_block {
            CompressedBlock::ScanLine(b) => &b.compressed_pixels_le,
            CompressedBlock::Tile(t) => &t.compressed_pixels_le,
            _ => continue,
        };
        let block_bytes = header.max_block_byte_size();
        if data.is_empty() || data.len() == block_bytes || data.len() < 88 {
            continue;
        }
        let counter =
            |i: usize| u64::from_le_bytes(data[8 * i..8 * i + 8].try_into().expect("8 bytes"));
        // What a section can hold for a block of `block_bytes` bytes: every value count and
        // uncompressed size is at most the block's bytes (twice that for RLE tokens), with
        // room for the sections' own framing.
        let bound = 4 * block_bytes as u64 + 1024;
        for (i, what) in [
            (1, "unknown-section size"),
            (6, "RLE size"),
            (7, "RLE raw size"),
            (8, "AC count"),
            (9, "DC count"),
        ] {
            let v = counter(i);
            if v > bound {
                return Err(crate::Error::image(
                    path,
                    format!(
                        "damaged DWA block: its {what} is {v}, more than a block of {block_bytes} bytes can hold"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Decodes EXR bytes as [`read_exr`] does; `path` is only used in messages. The header is read
/// first, so a file claiming more than [`limits::MAX_IMAGE_SIDE`] pixels a side is refused
/// before anything is allocated for it.
pub fn decode_exr(bytes: &[u8], path: &Path) -> Result<HdrImage> {
    use exr::prelude::*;
    let unreadable =
        |e: exr::error::Error| crate::Error::image(path, format!("not a readable EXR file: {e}"));
    let image = guard::decode(path, "EXR", || {
        let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
            .map_err(unreadable)?;
        for h in meta.headers.iter() {
            let size = h.layer_size;
            if size.width() > limits::MAX_IMAGE_SIDE || size.height() > limits::MAX_IMAGE_SIDE {
                return Err(crate::Error::image(
                    path,
                    format!(
                        "{} x {} pixels (at most {} a side)",
                        size.width(),
                        size.height(),
                        limits::MAX_IMAGE_SIDE
                    ),
                ));
            }
        }
        if meta
            .headers
            .iter()
            .any(|h| matches!(h.compression, Compression::DWAA(_) | Compression::DWAB(_)))
        {
            check_dwa_blocks(bytes, &meta, path)?;
        }
        read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .map_err(unreadable)
    })?;
    let layer = &image.layer_data;
    let size = layer.size;
    let (width, height) = (size.width(), size.height());
    let channels = &layer.channel_data.list;
    let find = |name: &str| {
        channels.iter().position(|c| {
            let n = c.name.to_string();
            n == name || n.ends_with(&format!(".{name}"))
        })
    };
    let picks: [usize; 3] = match (find("R"), find("G"), find("B")) {
        (Some(r), Some(g), Some(b)) => [r, g, b],
        _ => {
            let colour: Vec<usize> = (0..channels.len())
                .filter(|&i| {
                    let n = channels[i].name.to_string();
                    !(n == "A" || n.ends_with(".A"))
                })
                .collect();
            if colour.len() == 1 {
                [colour[0]; 3]
            } else {
                let names: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
                return Err(crate::Error::image(
                    path,
                    format!("expected R, G, B channels or a single channel, found {names:?}"),
                ));
            }
        }
    };
    // Interleave straight from the decoded channels: no intermediate planes, so an 8k map
    // holds two copies at the peak (decoded and interleaved), not three.
    let [mut r, mut g, mut b] = picks.map(|i| channels[i].sample_data.values_as_f32());
    let pixels = (0..width * height)
        .map(|_| {
            let next = |c: &mut dyn Iterator<Item = f32>| {
                c.next().expect("an EXR channel has one sample per pixel")
            };
            [next(&mut r), next(&mut g), next(&mut b)]
        })
        .collect();
    let metadata = layer
        .attributes
        .other
        .iter()
        .chain(image.attributes.other.iter())
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((k.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    Ok(HdrImage {
        width,
        height,
        pixels,
        metadata,
    })
}

/// Writes a float RGB EXR (lossless ZIP compression) with the image's metadata, atomically.
pub fn write_exr(path: &Path, image: &HdrImage) -> Result<()> {
    use exr::prelude::*;
    let w = image.width;
    let mut attributes = LayerAttributes::default();
    for (k, v) in &image.metadata {
        attributes.other.insert(
            Text::from(k.as_str()),
            AttributeValue::Text(Text::from(v.as_str())),
        );
    }
    let layer = Layer::new(
        (image.width, image.height),
        attributes,
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgb(|pos: Vec2<usize>| {
            let p = image.pixels[pos.y() * w + pos.x()];
            (p[0], p[1], p[2])
        }),
    );
    atomic::write_with(path, Kind::Exr, |tmp| {
        Image::from_layer(layer)
            .write()
            .to_file(tmp)
            .map_err(|e| crate::Error::image(path, format!("EXR write failed: {e}")))
    })
}

/// Writes an 8-bit RGB PNG atomically.
pub fn write_png(path: &Path, image: &LdrImage) -> Result<()> {
    let bytes: Vec<u8> = image.pixels.iter().flatten().copied().collect();
    let buffer = image::RgbImage::from_raw(image.width as u32, image.height as u32, bytes)
        .expect("LdrImage pixel count matches its size");
    atomic::write_with(path, Kind::Png, |tmp| {
        buffer
            .save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| crate::Error::image(path, format!("PNG write failed: {e}")))
    })
}

/// Reads a PNG (any bit depth or colour type, converted to 8-bit RGB).
pub fn read_png(path: &Path) -> Result<LdrImage> {
    decode_png(&files::read_regular(path)?, path)
}

/// Decodes PNG bytes as [`read_png`] does; `path` is only used in messages.
pub fn decode_png(bytes: &[u8], path: &Path) -> Result<LdrImage> {
    let img = guard::decode(path, "PNG", || {
        let mut reader =
            image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
        let mut bounds = image::Limits::default();
        bounds.max_image_width = Some(limits::MAX_IMAGE_SIDE as u32);
        bounds.max_image_height = Some(limits::MAX_IMAGE_SIDE as u32);
        reader.limits(bounds);
        reader
            .decode()
            .map_err(|e| crate::Error::image(path, format!("not a readable PNG: {e}")))
    })?
    .to_rgb8();
    let (w, h) = img.dimensions();
    Ok(LdrImage {
        width: w as usize,
        height: h as usize,
        pixels: img.pixels().map(|p| p.0).collect(),
    })
}

/// Checks a map a renderer will draw (an environment background): every pixel finite and within
/// [`limits::MAX_MAP_RADIANCE`], so no NaN or infinity can reach an image. Negative values
/// (ringing of resampled maps) are left to the display's clamp.
pub fn check_map(image: &HdrImage, path: &Path) -> Result<()> {
    let max = limits::MAX_MAP_RADIANCE;
    let bad = |p: &[f32; 3]| !p.iter().all(|c| c.is_finite() && *c <= max);
    if let Some(i) = image.pixels.iter().position(bad) {
        let count = image.pixels.iter().filter(|p| bad(p)).count();
        return Err(crate::Error::image(
            path,
            format!(
                "pixel ({}, {}) is {} and {count} pixels in all are NaN, infinite or above {max:e} (a damaged file?)",
                i % image.width.max(1),
                i / image.width.max(1),
                limits::show3(&image.pixels[i])
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A DWAB map whose first block claims 2^50 AC values: refused by name instead of aborting
    /// the process on the decoder's allocation; the undamaged file still decodes.
    #[test]
    fn a_dwa_block_with_an_impossible_count_is_refused() {
        use exr::prelude::*;
        // A smooth half-float gradient, which DWA's lossy coder shrinks (a block it cannot
        // shrink would be stored raw, without the counters).
        let (w, h) = (64, 64);
        let channel = |name: &str, scale: f32| {
            let samples =
                (0..w * h).map(|i| f16::from_f32(scale * ((i % w) + i / w) as f32 / 128.0));
            AnyChannel::new(name, FlatSamples::F16(samples.collect()))
        };
        let channels = [channel("R", 1.0), channel("G", 0.5), channel("B", 0.25)];
        let encoding = Encoding {
            compression: Compression::DWAB(None),
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        };
        let layer = Layer::new(
            (w, h),
            LayerAttributes::default(),
            encoding,
            AnyChannels::sort(channels.into_iter().collect()),
        );
        let mut bytes = Vec::new();
        Image::from_layer(layer)
            .write()
            .to_buffered(std::io::Cursor::new(&mut bytes))
            .unwrap();
        let path = Path::new("dwab.exr");
        assert!(decode_exr(&bytes, path).is_ok());
        let first = exr::block::read(std::io::Cursor::new(&bytes[..]), false)
            .and_then(|r| r.all_chunks(false))
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        let exr::block::chunk::CompressedBlock::ScanLine(block) = first.compressed_block else {
            panic!("the map is a scan-line file");
        };
        let data = &block.compressed_pixels_le;
        assert!(data.len() >= 88, "the first block is DWA-compressed");
        let at = bytes
            .windows(88)
            .position(|w| w == &data[..88])
            .expect("the block's header is in the file");
        let mut damaged = bytes.clone();
        damaged[at + 64..at + 72].copy_from_slice(&(1u64 << 50).to_le_bytes());
        let e = decode_exr(&damaged, path).unwrap_err().to_string();
        assert!(
            e.contains("damaged DWA block") && e.contains("AC count"),
            "{e}"
        );
    }

    #[test]
    fn exr_write_then_read_is_exact() {
        let dir = std::env::temp_dir().join(format!("lucent-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = HdrImage::new(7, 5);
        for (i, p) in img.pixels.iter_mut().enumerate() {
            *p = [i as f32 * 0.37, -1.5 + i as f32, 1e-7 * i as f32];
        }
        img.metadata.push(("lucent.spp".into(), "64".into()));
        let path = dir.join("a.exr");
        write_exr(&path, &img).unwrap();
        let back = read_exr(&path).unwrap();
        assert_eq!(back.pixels, img.pixels);
        assert_eq!(back.meta("lucent.spp"), Some("64"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn half_rgba_and_single_channel_exr_are_read() {
        use exr::prelude::*;
        let dir = std::env::temp_dir().join(format!("lucent-exr16-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rgba = dir.join("rgba16.exr");
        let value = |x: usize, y: usize| (x + 10 * y) as f32 * 0.25;
        write_rgba_file(&rgba, 4, 3, |x, y| {
            let v = f16::from_f32(value(x, y));
            (v, v, f16::from_f32(2.0), f16::from_f32(1.0))
        })
        .unwrap();
        let img = read_exr(&rgba).unwrap();
        assert_eq!((img.width, img.height), (4, 3));
        assert_eq!(img.get(3, 2), [value(3, 2), value(3, 2), 2.0]);
        let grey = dir.join("y.exr");
        let channel = AnyChannel::new("Y", FlatSamples::F32((0..12).map(|i| i as f32).collect()));
        let layer = Layer::new(
            (4, 3),
            LayerAttributes::default(),
            Encoding::UNCOMPRESSED,
            AnyChannels::sort(std::iter::once(channel).collect()),
        );
        Image::from_layer(layer).write().to_file(&grey).unwrap();
        let img = read_exr(&grey).unwrap();
        assert_eq!(img.get(1, 2), [9.0, 9.0, 9.0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn png_write_then_read_is_exact() {
        let dir = std::env::temp_dir().join(format!("lucent-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let img = LdrImage {
            width: 3,
            height: 2,
            pixels: vec![
                [0, 1, 2],
                [255, 128, 7],
                [9, 9, 9],
                [1, 2, 3],
                [4, 5, 6],
                [7, 8, 9],
            ],
        };
        let path = dir.join("a.png");
        write_png(&path, &img).unwrap();
        assert_eq!(read_png(&path).unwrap(), img);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_exr_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("lucent-badexr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("fake.exr");
        std::fs::write(&path, b"this is not an exr").unwrap();
        let e = read_exr(&path).unwrap_err().to_string();
        assert!(
            e.contains("fake.exr") && e.contains("not a readable EXR"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
