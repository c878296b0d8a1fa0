//! Textures as a renderer samples them: PNG or JPEG images decoded to linear-light RGBA floats,
//! with glTF's wrap modes, bilinear filtering and KHR_texture_transform's UV transform.
//!
//! glTF stores colour textures (base colour, KHR_materials_volume_scatter's multi-scatter
//! colour) sRGB-encoded and data textures (thickness, ...) linear, so [`decode`] takes the
//! [`ColourSpace`] the texture's use implies; alpha is always linear. Rows are stored from the
//! image's top row, since glTF's uv (0, 0) is the top-left corner of the image and v grows
//! downwards.
//!
//! [`Texture::sample`] is the reference a shader reproduces: it filters by hand from the texels
//! (no mipmaps, no hardware filtering, whose weights are quantised), so CPU and GPU renders of a
//! textured material agree.

use crate::error::{Error, Result};
use crate::{files, guard, limits};
use std::path::Path;

/// Most texels of one texture: 64 Mi, 1 GiB of RGBA floats.
pub const MAX_TEXELS: u64 = 64 << 20;

/// How a texture's 8- or 16-bit values encode light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourSpace {
    /// The sRGB transfer function (glTF's colour textures); alpha stays linear.
    Srgb,
    /// Values as they are (glTF's data textures).
    Linear,
}

/// What a texture coordinate outside [0, 1] reads, per axis (glTF sampler `wrapS`, `wrapT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrap {
    /// The image tiles the plane (glTF code 10497, the default).
    #[default]
    Repeat,
    /// The edge texels extend outwards (33071).
    ClampToEdge,
    /// The image tiles the plane, every other copy mirrored (33648).
    MirroredRepeat,
}

impl Wrap {
    /// The wrap mode of a glTF sampler's `wrapS` or `wrapT` code, if it is one.
    pub fn from_gltf(code: u64) -> Option<Wrap> {
        match code {
            10497 => Some(Wrap::Repeat),
            33071 => Some(Wrap::ClampToEdge),
            33648 => Some(Wrap::MirroredRepeat),
            _ => None,
        }
    }

    /// The texel index `i` reads along an axis of `n` texels (`n` at least 1, `i` within
    /// [-2^24 - 1, 2^24 + 1] as [`Texture::sample`] keeps it, so nothing overflows).
    fn index(self, i: i32, n: i32) -> i32 {
        match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::ClampToEdge => i.clamp(0, n - 1),
            Wrap::MirroredRepeat => {
                let m = i.rem_euclid(2 * n);
                if m < n { m } else { 2 * n - 1 - m }
            }
        }
    }
}

/// KHR_texture_transform: an affine map of texture coordinates, applied before sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvTransform {
    /// Translation of the UV origin, in units of the texture's size.
    pub offset: [f32; 2],
    /// Rotation of the UVs in radians, counter-clockwise as seen in UV space (u right, v down).
    pub rotation: f32,
    /// Scale of each UV component.
    pub scale: [f32; 2],
    /// The TEXCOORD set to read instead of the textureInfo's own `texCoord`, if given.
    pub tex_coord: Option<u32>,
}

impl Default for UvTransform {
    /// The identity: no offset, no rotation, unit scale.
    fn default() -> Self {
        UvTransform {
            offset: [0.0; 2],
            rotation: 0.0,
            scale: [1.0; 2],
            tex_coord: None,
        }
    }
}

impl UvTransform {
    /// `uv' = T * R * S * uv`, with R the rotation the extension's examples and its reference
    /// implementations use (Blender, Babylon.js, the Khronos sample viewer):
    ///
    /// ```text
    /// u' =  cos(r) * scale.x * u + sin(r) * scale.y * v + offset.x
    /// v' = -sin(r) * scale.x * u + cos(r) * scale.y * v + offset.y
    /// ```
    ///
    /// The GLSL listing of the extension's README, read as GLSL's column-major matrices, has
    /// the sines the other way round; its own JSON example (offset (0, 1), rotation pi/2, scale
    /// 0.5 maps the unit square onto the image's lower left quadrant) holds only for this one,
    /// which is a counter-clockwise rotation in glTF's v-down UV space.
    pub fn apply(&self, [u, v]: [f32; 2]) -> [f32; 2] {
        let (sin, cos) = self.rotation.sin_cos();
        let (x, y) = (self.scale[0] * u, self.scale[1] * v);
        [
            cos * x + sin * y + self.offset[0],
            -sin * x + cos * y + self.offset[1],
        ]
    }
}

/// A decoded texture: linear-light RGBA, row-major from the image's top row. [`decode`] makes
/// width and height at least 1 and `texels` exactly `width * height` long, which
/// [`Texture::sample`] relies on.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// `width * height` texels; texel (x, y) is `texels[y * width + x]`.
    pub texels: Vec<[f32; 4]>,
    /// Wrap along u (x) and along v (y).
    pub wrap: [Wrap; 2],
}

/// Largest texel index magnitude [`Texture::sample`] computes with: beyond 2^24 a float holds
/// no fraction of a texel, and the index arithmetic stays far from `i32` overflow.
const MAX_INDEX: f32 = 16_777_216.0;

impl Texture {
    /// The mean of the texels' RGB: the colour a translucent material's coefficients are
    /// resolved for where a texture varies its colour (the texture scales the light entering
    /// by its colour over this mean).
    pub fn mean(&self) -> [f32; 3] {
        let mut sum = [0.0f64; 3];
        for t in &self.texels {
            for c in 0..3 {
                sum[c] += t[c] as f64;
            }
        }
        let n = self.texels.len().max(1) as f64;
        sum.map(|v| (v / n) as f32)
    }

    /// The texel (x, y), indices already wrapped.
    fn texel(&self, x: i32, y: i32) -> [f32; 4] {
        self.texels[y as usize * self.width as usize + x as usize]
    }

    /// Bilinear filtering of the texels at `uv`, whose texel (i, j) has its centre at
    /// ((i + 0.5) / width, (j + 0.5) / height). Per axis, with n texels and wrap mode w:
    ///
    /// ```text
    /// x  = u * n - 0.5
    /// x0 = floor(x),  f = x - x0
    /// i0 = w(i32(clamp(x0, -2^24, 2^24))),  i1 = w(i32(clamp(x0, -2^24, 2^24)) + 1)
    /// ```
    ///
    /// where w maps an integer index into [0, n) (Repeat: `i mod n`, the remainder in [0, n);
    /// ClampToEdge: `clamp(i, 0, n - 1)`; MirroredRepeat: `m = i mod 2n`, `m` if `m < n` else
    /// `2n - 1 - m`); then, with `mix(a, b, t) = a * (1 - t) + b * t` per channel,
    ///
    /// ```text
    /// sample = mix(mix(t(i0, j0), t(i1, j0), fx), mix(t(i0, j1), t(i1, j1), fx), fy)
    /// ```
    ///
    /// Texture coordinates are finite (meshes and transforms are checked); a NaN one reads NaN.
    pub fn sample(&self, [u, v]: [f32; 2]) -> [f32; 4] {
        let axis = |c: f32, n: u32, wrap: Wrap| {
            let x = c * n as f32 - 0.5;
            let x0 = x.floor();
            let i = x0.clamp(-MAX_INDEX, MAX_INDEX) as i32;
            let n = n as i32;
            (wrap.index(i, n), wrap.index(i + 1, n), x - x0)
        };
        let (x0, x1, fx) = axis(u, self.width, self.wrap[0]);
        let (y0, y1, fy) = axis(v, self.height, self.wrap[1]);
        let mix = |a: [f32; 4], b: [f32; 4], t: f32| -> [f32; 4] {
            std::array::from_fn(|c| a[c] * (1.0 - t) + b[c] * t)
        };
        mix(
            mix(self.texel(x0, y0), self.texel(x1, y0), fx),
            mix(self.texel(x0, y1), self.texel(x1, y1), fx),
            fy,
        )
    }
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): an encoded value in [0, 1] to
/// linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Decodes a PNG (8 or 16 bits; grey, grey and alpha, RGB or RGBA; palettes expanded) or a
/// JPEG, told apart by their first bytes, into a texture with the default wrap (Repeat). Grey
/// is copied to R, G and B, and a missing alpha is 1. `what` names the image in errors (a file,
/// "glTF image 3"); every error says what was expected, and a decoder that panics on damaged
/// bytes gives an error too.
pub fn decode(
    bytes: &[u8],
    what: &str,
    colour: ColourSpace,
) -> std::result::Result<Texture, String> {
    decode_at(bytes, Path::new(what), colour).map_err(|e| e.to_string())
}

/// Reads an image file (a regular file within [`limits::MAX_FILE_BYTES`]) and decodes it as
/// [`decode`] does; errors name the path.
pub fn load(path: &Path, colour: ColourSpace) -> Result<Texture> {
    decode_at(&files::read_regular(path)?, path, colour)
}

/// [`decode`] with errors naming `path`.
fn decode_at(bytes: &[u8], path: &Path, colour: ColourSpace) -> Result<Texture> {
    let bad = |m: String| Error::image(path, m);
    let (format, name) = match image::guess_format(bytes) {
        Ok(f @ image::ImageFormat::Png) => (f, "PNG"),
        Ok(f @ image::ImageFormat::Jpeg) => (f, "JPEG"),
        Ok(other) => {
            return Err(bad(format!("a {other:?} image (expected PNG or JPEG)")));
        }
        Err(_) => {
            return Err(bad(
                "not a PNG or JPEG image (its first bytes are neither signature)".into(),
            ));
        }
    };
    let unreadable = |e: image::ImageError| {
        bad(format!(
            "not a readable {name} image: {}",
            e.to_string().trim_end()
        ))
    };
    let image = guard::decode(path, "image", || {
        use image::ImageDecoder;
        let mut reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
        // The size is checked here, from the header, before any pixel is decoded; the
        // allocation limit (MAX_TEXELS of 16-bit RGBA) guards what the decoder allocates.
        let mut bounds = image::Limits::default();
        bounds.max_alloc = Some(MAX_TEXELS * 8);
        reader.limits(bounds);
        let decoder = reader.into_decoder().map_err(unreadable)?;
        check_size(decoder.dimensions()).map_err(bad)?;
        image::DynamicImage::from_decoder(decoder).map_err(unreadable)
    })?;
    let (width, height) = (image.width(), image.height());
    let encode = match colour {
        ColourSpace::Srgb => srgb_to_linear,
        ColourSpace::Linear => |c| c,
    };
    let texels = image
        .into_rgba32f()
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            [encode(r), encode(g), encode(b), a]
        })
        .collect();
    Ok(Texture {
        width,
        height,
        texels,
        wrap: [Wrap::Repeat; 2],
    })
}

/// A texture size: 1 to [`limits::MAX_IMAGE_SIDE`] texels each side and at most
/// [`MAX_TEXELS`] in all.
fn check_size((width, height): (u32, u32)) -> std::result::Result<(), String> {
    limits::check_size((width, height)).map_err(|e| format!("{width} x {height} texels ({e})"))?;
    let texels = u64::from(width) * u64::from(height);
    if texels > MAX_TEXELS {
        return Err(format!(
            "{width} x {height} = {texels} texels (expected at most {MAX_TEXELS}, 64 Mi)"
        ));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `image` encoded as PNG.
    pub(crate) fn png<P, C>(image: &image::ImageBuffer<P, C>) -> Vec<u8>
    where
        P: image::PixelWithColorType,
        [P::Subpixel]: image::EncodableLayout,
        C: std::ops::Deref<Target = [P::Subpixel]>,
    {
        let mut out = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut out, image::ImageFormat::Png)
            .expect("PNG encodes");
        out.into_inner()
    }

    fn close(a: [f32; 4], b: [f32; 4]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
    }

    #[test]
    fn rgb_png_decodes_in_both_colour_spaces_with_rows_from_the_top() {
        let img = image::RgbImage::from_fn(2, 3, |x, y| match (x, y) {
            (0, 0) => image::Rgb([0, 128, 255]),
            (1, 2) => image::Rgb([255, 0, 0]),
            _ => image::Rgb([51, 51, 51]),
        });
        let bytes = png(&img);
        let t = decode(&bytes, "rgb.png", ColourSpace::Srgb).unwrap();
        assert_eq!((t.width, t.height, t.texels.len()), (2, 3, 6));
        assert_eq!(t.wrap, [Wrap::Repeat; 2]);
        assert!(
            close(t.texels[0], [0.0, 0.2158605, 1.0, 1.0]),
            "{:?}",
            t.texels[0]
        );
        // Texel (1, 2): the last of the bottom row.
        assert!(close(t.texels[5], [1.0, 0.0, 0.0, 1.0]));
        let l = decode(&bytes, "rgb.png", ColourSpace::Linear).unwrap();
        assert!(close(l.texels[0], [0.0, 128.0 / 255.0, 1.0, 1.0]));
        assert!(close(l.texels[1], [0.2, 0.2, 0.2, 1.0]));
    }

    #[test]
    fn grey_16_bit_and_rgba_pngs_keep_their_precision_and_linear_alpha() {
        let grey = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(2, 1, vec![0, 32768])
            .unwrap();
        let t = decode(&png(&grey), "grey16.png", ColourSpace::Linear).unwrap();
        let half = 32768.0 / 65535.0;
        assert!(
            close(t.texels[1], [half, half, half, 1.0]),
            "{:?}",
            t.texels
        );
        let rgba = image::RgbaImage::from_raw(1, 1, vec![255, 0, 128, 128]).unwrap();
        let t = decode(&png(&rgba), "rgba.png", ColourSpace::Srgb).unwrap();
        assert!(
            close(t.texels[0], [1.0, 0.0, 0.2158605, 128.0 / 255.0]),
            "{:?}",
            t.texels
        );
        let grey_alpha = image::GrayAlphaImage::from_raw(1, 1, vec![255, 0]).unwrap();
        let t = decode(&png(&grey_alpha), "la.png", ColourSpace::Srgb).unwrap();
        assert_eq!(t.texels[0], [1.0, 1.0, 1.0, 0.0]);
    }

    #[test]
    fn jpeg_decodes_to_about_its_colour() {
        let img = image::RgbImage::from_pixel(16, 8, image::Rgb([200, 100, 50]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Jpeg).unwrap();
        let t = decode(bytes.get_ref(), "flat.jpg", ColourSpace::Linear).unwrap();
        assert_eq!((t.width, t.height), (16, 8));
        let want = [200.0 / 255.0, 100.0 / 255.0, 50.0 / 255.0, 1.0];
        assert!(
            t.texels[0]
                .iter()
                .zip(want)
                .all(|(a, b)| (a - b).abs() < 0.02),
            "{:?}",
            t.texels[0]
        );
    }

    #[test]
    fn srgb_transfer_function_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert_eq!(srgb_to_linear(1.0), 1.0);
        assert!((srgb_to_linear(128.0 / 255.0) - 0.2158605).abs() < 1e-6);
        // The linear segment and the power law meet at 0.04045.
        assert!((srgb_to_linear(0.04045) - srgb_to_linear(0.040451)).abs() < 1e-6);
    }

    /// A 2 x 2 texture: (0, 0) = 0, (1, 0) = 1, (0, 1) = 2, (1, 1) = 3 in every channel.
    fn two_by_two(wrap: [Wrap; 2]) -> Texture {
        Texture {
            width: 2,
            height: 2,
            texels: (0..4).map(|i| [i as f32; 4]).collect(),
            wrap,
        }
    }

    fn red(t: &Texture, uv: [f32; 2]) -> f32 {
        t.sample(uv)[0]
    }

    #[test]
    fn samples_at_texel_centres_are_the_texels_and_between_them_the_mean() {
        let t = two_by_two([Wrap::ClampToEdge; 2]);
        for (uv, want) in [
            ([0.25, 0.25], 0.0),
            ([0.75, 0.25], 1.0),
            ([0.25, 0.75], 2.0),
            ([0.75, 0.75], 3.0),
        ] {
            assert_eq!(t.sample(uv), [want; 4], "{uv:?}");
        }
        assert_eq!(red(&t, [0.5, 0.25]), 0.5);
        assert_eq!(red(&t, [0.25, 0.5]), 1.0);
        assert_eq!(red(&t, [0.5, 0.5]), 1.5);
    }

    #[test]
    fn wrap_modes_outside_the_unit_square() {
        let repeat = two_by_two([Wrap::Repeat; 2]);
        let clamp = two_by_two([Wrap::ClampToEdge; 2]);
        let mirror = two_by_two([Wrap::MirroredRepeat; 2]);
        // u = 1.25 is the centre of texel 2 along u: texel 0 repeated, texel 1 clamped, texel
        // 1 mirrored (the sequence 0 1 | 1 0 | 0 1).
        assert_eq!(red(&repeat, [1.25, 0.25]), 0.0);
        assert_eq!(red(&clamp, [1.25, 0.25]), 1.0);
        assert_eq!(red(&mirror, [1.25, 0.25]), 1.0);
        // u = -0.25: texel -1, which is 1 repeated, 0 clamped, 0 mirrored.
        assert_eq!(red(&repeat, [-0.25, 0.25]), 1.0);
        assert_eq!(red(&clamp, [-0.25, 0.25]), 0.0);
        assert_eq!(red(&mirror, [-0.25, 0.25]), 0.0);
        // u = 0 lies halfway between texel -1 and texel 0.
        assert_eq!(red(&repeat, [0.0, 0.25]), 0.5);
        assert_eq!(red(&clamp, [0.0, 0.25]), 0.0);
        assert_eq!(red(&mirror, [0.0, 0.25]), 0.0);
        // Along v (rows 0 and 2 hold 0 and 2 at u = 0.25), and per axis.
        assert_eq!(red(&repeat, [0.25, -0.25]), 2.0);
        let mixed = two_by_two([Wrap::Repeat, Wrap::ClampToEdge]);
        assert_eq!(red(&mixed, [1.25, -0.25]), 0.0);
        assert_eq!(red(&mixed, [-0.25, 1.25]), 3.0);
        // Far-away and huge coordinates stay in range.
        assert_eq!(red(&repeat, [1000.25, 0.25]), 0.0);
        assert_eq!(red(&mirror, [-1000.75, 0.25]), 1.0);
        for t in [&repeat, &clamp, &mirror] {
            assert!(red(t, [1e30, -1e30]).is_finite());
        }
        assert_eq!(Wrap::from_gltf(10497), Some(Wrap::Repeat));
        assert_eq!(Wrap::from_gltf(33071), Some(Wrap::ClampToEdge));
        assert_eq!(Wrap::from_gltf(33648), Some(Wrap::MirroredRepeat));
        assert_eq!(Wrap::from_gltf(9729), None);
    }

    #[test]
    fn texture_transform_scales_rotates_then_offsets() {
        let t = UvTransform {
            offset: [0.5, 0.0],
            rotation: std::f32::consts::FRAC_PI_2,
            scale: [2.0, 1.0],
            tex_coord: None,
        };
        // Scaled (2u, v); rotated by pi/2 in v-down space, (x, y) -> (y, -x); offset.
        for (uv, want) in [
            ([0.0, 0.0], [0.5, 0.0]),
            ([1.0, 0.0], [0.5, -2.0]),
            ([0.0, 1.0], [1.5, 0.0]),
            ([0.25, 0.5], [1.0, -0.5]),
        ] {
            let got = t.apply(uv);
            assert!(
                (got[0] - want[0]).abs() < 1e-6 && (got[1] - want[1]).abs() < 1e-6,
                "{uv:?}: {got:?}"
            );
        }
        assert_eq!(UvTransform::default().apply([0.3, -7.0]), [0.3, -7.0]);
        // The extension's example: the unit square onto the image's lower left quadrant.
        let example = UvTransform {
            offset: [0.0, 1.0],
            rotation: std::f32::consts::FRAC_PI_2,
            scale: [0.5, 0.5],
            tex_coord: None,
        };
        for uv in [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]] {
            let [u, v] = example.apply(uv);
            assert!(
                (-1e-6..=0.5 + 1e-6).contains(&u) && (0.5 - 1e-6..=1.0 + 1e-6).contains(&v),
                "{uv:?} -> {u}, {v}"
            );
        }
    }

    /// A PNG chunk: its length, type, data and CRC.
    fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
        let mut body = kind.to_vec();
        body.extend(data);
        let mut crc = !0u32;
        for &b in &body {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        out.extend(body);
        out.extend((!crc).to_be_bytes());
        out
    }

    /// A PNG that declares `width` x `height` (8-bit RGB) and holds one empty zlib stream of
    /// pixels.
    fn png_header(width: u32, height: u32) -> Vec<u8> {
        let mut ihdr = width.to_be_bytes().to_vec();
        ihdr.extend(height.to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]);
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        out.extend(chunk(b"IHDR", &ihdr));
        out.extend(chunk(
            b"IDAT",
            &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
        ));
        out.extend(chunk(b"IEND", &[]));
        out
    }

    #[test]
    fn hostile_bytes_are_errors_naming_the_image() {
        let good = png(&image::RgbImage::from_pixel(64, 64, image::Rgb([1, 2, 3])));
        let cases: Vec<(&str, Vec<u8>, &str)> = vec![
            ("empty", Vec::new(), "not a PNG or JPEG"),
            ("text", b"hello, world".to_vec(), "not a PNG or JPEG"),
            (
                "truncated",
                good[..good.len() / 2].to_vec(),
                "not a readable PNG",
            ),
            ("signature only", good[..8].to_vec(), "not a readable PNG"),
            ("zero width", png_header(0, 4), "Invalid image dimensions"),
            (
                "huge",
                png_header(100_000, 100_000),
                "1 to 16384 pixels each",
            ),
            (
                "too many texels",
                png_header(16384, 16384),
                "expected at most 67108864",
            ),
            (
                "jpeg start only",
                vec![0xFF, 0xD8, 0xFF, 0xE0, 0, 16],
                "not a readable JPEG",
            ),
            (
                "gif",
                b"GIF89a\x01\x00\x01\x00".to_vec(),
                "expected PNG or JPEG",
            ),
        ];
        for (what, bytes, want) in cases {
            let e = decode(&bytes, what, ColourSpace::Srgb).unwrap_err();
            assert!(
                e.starts_with(&format!("{what}: ")) && e.contains(want),
                "{what}: {e}"
            );
        }
        // Within the side limit, outside the texel count: refused before any pixel is decoded.
        let e = decode(&png_header(16384, 4097), "wide", ColourSpace::Linear).unwrap_err();
        assert!(e.contains("16384 x 4097"), "{e}");
        assert!(decode(&png_header(16384, 4096), "edge", ColourSpace::Linear).is_err());
    }

    #[test]
    fn load_reads_regular_files_and_names_the_path() {
        let dir = std::env::temp_dir().join(format!("lucent-texture-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("t.png");
        std::fs::write(
            &file,
            png(&image::GrayImage::from_pixel(3, 2, image::Luma([255]))),
        )
        .unwrap();
        let t = load(&file, ColourSpace::Srgb).unwrap();
        assert_eq!((t.width, t.height), (3, 2));
        assert_eq!(t.texels[5], [1.0; 4]);
        let e = load(&dir, ColourSpace::Srgb).unwrap_err().to_string();
        assert!(
            e.contains("not a regular file") && e.contains("lucent-texture"),
            "{e}"
        );
        std::fs::write(&file, b"junk").unwrap();
        let e = load(&file, ColourSpace::Srgb).unwrap_err().to_string();
        assert!(
            e.starts_with(&file.display().to_string()) && e.contains("image: not a PNG"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
