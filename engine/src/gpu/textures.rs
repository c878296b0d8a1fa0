//! The scene's textures on the GPU, uploaded once with the meshes: a table of
//! [`TextureRaw`] (where each texture's texels start, its size and wraps) and one buffer of
//! every texel as four half floats (`inc/texture.wgsl` samples it). Half floats keep linear
//! colours to a relative 2^-11, finer than the 8-bit sRGB steps of an albedo texture, at half the
//! bytes of f32; one buffer of every texture keeps the bindings fixed whatever their number and
//! sizes, within the device's largest storage binding.

use super::context::GpuError;
use super::memory::{Category, MemoryReport};
use super::raw::TextureRaw;
use lucent_formats::texture::{Texture, Wrap};
use lucent_shaders::constants::{TEXTURE_WRAP_CLAMP, TEXTURE_WRAP_MIRROR, TEXTURE_WRAP_REPEAT};
use wgpu::util::DeviceExt;

/// Bytes of one texel on the GPU: RGBA as four half floats.
pub const TEXEL_BYTES: u64 = 8;

pub struct GpuTextures {
    pub table: wgpu::Buffer,
    pub texels: wgpu::Buffer,
    /// Per texture, one over its mean colour ([`crate::world::tint_scale`]): what a
    /// translucent object's entry tint multiplies the texture's colour by.
    pub tint_scales: Vec<glam::Vec3>,
}

fn wrap_code(w: Wrap) -> u32 {
    match w {
        Wrap::Repeat => TEXTURE_WRAP_REPEAT,
        Wrap::ClampToEdge => TEXTURE_WRAP_CLAMP,
        Wrap::MirroredRepeat => TEXTURE_WRAP_MIRROR,
    }
}

/// The table entries of `textures`, their texels laid one after another.
pub fn table(textures: &[&Texture]) -> Vec<TextureRaw> {
    let mut first = 0u32;
    textures
        .iter()
        .map(|t| {
            let raw = TextureRaw {
                first_texel: first,
                width: t.width,
                height: t.height,
                wrap: wrap_code(t.wrap[0]) | (wrap_code(t.wrap[1]) << 8),
            };
            first += t.width * t.height;
            raw
        })
        .collect()
}

impl GpuTextures {
    /// Uploads `textures`; an error where their texels exceed the device's largest storage
    /// binding.
    pub fn upload(
        device: &wgpu::Device,
        textures: &[&Texture],
        memory: &mut MemoryReport,
    ) -> Result<GpuTextures, GpuError> {
        let texels: u64 = textures
            .iter()
            .map(|t| t.width as u64 * t.height as u64)
            .sum();
        let bytes = texels * TEXEL_BYTES;
        let max = device.limits().max_storage_buffer_binding_size;
        if bytes > max {
            return Err(GpuError::Unsupported(format!(
                "the scene's {} textures take {:.1} MiB, more than this adapter's {:.0} MiB storage buffers; use smaller images",
                textures.len(),
                bytes as f64 / 1048576.0,
                max as f64 / 1048576.0
            )));
        }
        let mut table = table(textures);
        if table.is_empty() {
            table.push(bytemuck::Zeroable::zeroed());
        }
        let mut words: Vec<[u32; 2]> = textures
            .iter()
            .flat_map(|t| t.texels.iter())
            .map(|p| [pack_half2(p[0], p[1]), pack_half2(p[2], p[3])])
            .collect();
        if words.is_empty() {
            words.push([0; 2]);
        }
        let storage = wgpu::BufferUsages::STORAGE;
        let table = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("texture table"),
            contents: bytemuck::cast_slice(&table),
            usage: storage,
        });
        let texels = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("texture texels"),
            contents: bytemuck::cast_slice(&words),
            usage: storage,
        });
        memory.add(Category::Scene, "texture table", table.size());
        memory.add(Category::Scene, "texture texels", texels.size());
        Ok(GpuTextures {
            table,
            texels,
            tint_scales: textures
                .iter()
                .map(|t| crate::world::tint_scale(t))
                .collect(),
        })
    }
}

/// Two values as WGSL's `pack2x16float` packs them: the first in the low half.
fn pack_half2(a: f32, b: f32) -> u32 {
    half_bits(a) as u32 | ((half_bits(b) as u32) << 16)
}

/// The IEEE half float nearest to `v` (ties to even), saturating at the largest finite half;
/// NaN becomes 0.
fn half_bits(v: f32) -> u16 {
    if v.is_nan() {
        return 0;
    }
    let bits = v.to_bits();
    let sign = ((bits >> 16) & 0x8000) as u16;
    let a = v.abs().min(65504.0);
    if a < 6.103_515_6e-5 {
        // Subnormal halves: multiples of 2^-24.
        return sign | (a * 16_777_216.0).round_ties_even() as u16;
    }
    let b = a.to_bits();
    let exp = ((b >> 23) as i32) - 127 + 15;
    let mant = b & 0x7f_ffff;
    // Round the 23-bit mantissa to 10 bits, ties to even; a carry moves into the exponent.
    let round = 0x0fff + ((mant >> 13) & 1);
    let m = (mant + round) >> 13;
    sign | (((exp as u32) << 10) + m) as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_round_to_nearest() {
        assert_eq!(half_bits(0.0), 0);
        assert_eq!(half_bits(1.0), 0x3c00);
        assert_eq!(half_bits(-2.0), 0xc000);
        assert_eq!(half_bits(65504.0), 0x7bff);
        assert_eq!(half_bits(1e9), 0x7bff);
        assert_eq!(half_bits(0.5), 0x3800);
        // 1 + 2^-11 is halfway between 1 and the next half: ties to even (1).
        assert_eq!(half_bits(1.0 + 2f32.powi(-11)), 0x3c00);
        assert_eq!(half_bits(1.0 + 3.0 * 2f32.powi(-11)), 0x3c02);
        assert_eq!(half_bits(2f32.powi(-24)), 1);
    }

    #[test]
    fn the_table_lays_textures_one_after_another() {
        let t = |w: u32, h: u32, wrap: [Wrap; 2]| Texture {
            width: w,
            height: h,
            texels: vec![[0.0; 4]; (w * h) as usize],
            wrap,
        };
        let a = t(4, 2, [Wrap::Repeat, Wrap::ClampToEdge]);
        let b = t(3, 3, [Wrap::MirroredRepeat, Wrap::Repeat]);
        let table = table(&[&a, &b]);
        assert_eq!((table[0].first_texel, table[1].first_texel), (0, 8));
        assert_eq!(table[0].wrap, TEXTURE_WRAP_CLAMP << 8);
        assert_eq!(table[1].wrap, TEXTURE_WRAP_MIRROR);
    }
}
