//! Reading the renderer's HDR target back to the CPU in bands of rows, each through a staging
//! buffer of bounded size, so that the largest output the limits allow reads back on a device
//! whose largest buffer is smaller than the image.

use super::context::GpuContext;
use super::targets::padded_row_bytes;
use lucent_formats::image::HdrImage;

/// The most bytes one band's staging buffer takes (the device's largest buffer where smaller).
const BAND_BYTES: u64 = 64 << 20;

/// The `Rgba32Float` texture `texture` of `width` x `height` texels as linear RGB.
pub fn read_rgba32f(ctx: &GpuContext, texture: &wgpu::Texture, size: (u32, u32)) -> HdrImage {
    read_in_bands(ctx, texture, size, BAND_BYTES)
}

/// [`read_rgba32f`] through bands of at most `band_bytes` (at least one row each).
fn read_in_bands(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    (width, height): (u32, u32),
    band_bytes: u64,
) -> HdrImage {
    let row = padded_row_bytes(width);
    let limit = band_bytes.min(ctx.device.limits().max_buffer_size);
    let band_rows = ((limit / u64::from(row)).max(1) as u32).min(height.max(1));
    // Made per call rather than kept: reading back is rare (headless renders, screenshots), and
    // a resident staging buffer would cost memory all the time.
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("hdr readback"),
        size: u64::from(row) * u64::from(band_rows),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut image = HdrImage::new(width as usize, height as usize);
    for first in (0..height).step_by(band_rows as usize) {
        let rows = band_rows.min(height - first);
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("read hdr"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: first,
                    z: 0,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(rows),
                },
            },
            wgpu::Extent3d {
                width,
                height: rows,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([encoder.finish()]);
        let slice = staging.slice(..u64::from(row) * u64::from(rows));
        slice.map_async(wgpu::MapMode::Read, |r| {
            r.expect("the HDR readback buffer maps")
        });
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the device finishes the frame");
        {
            let data = slice
                .get_mapped_range()
                .expect("the mapped HDR readback covers the band");
            for y in 0..rows as usize {
                let start = y * row as usize;
                let texels: &[[f32; 4]] =
                    bytemuck::cast_slice(&data[start..start + width as usize * 16]);
                let out = (first as usize + y) * width as usize;
                for (x, p) in texels.iter().enumerate() {
                    image.pixels[out + x] = [p[0], p[1], p[2]];
                }
            }
        }
        staging.unmap();
    }
    image
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::memory::{Category, MemoryReport};

    /// A texture read in bands of 7 rows (the last one shorter) is the texture read whole.
    #[test]
    fn bands_of_rows_read_the_whole_texture() {
        let ctx = crate::gpu::test_context();
        let (width, height) = (70u32, 30u32);
        let (texture, _) = super::super::targets::plain(
            &ctx.device,
            &mut MemoryReport::default(),
            Category::Camera,
            "readback test",
            wgpu::TextureFormat::Rgba32Float,
            (width, height),
            wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        );
        let texels: Vec<[f32; 4]> = (0..width * height)
            .map(|i| [i as f32, (i % width) as f32, (i / width) as f32, 1.0])
            .collect();
        ctx.queue.write_texture(
            texture.as_image_copy(),
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(width * 16),
                rows_per_image: Some(height),
            },
            texture.size(),
        );
        let band = 7 * u64::from(padded_row_bytes(width));
        let banded = read_in_bands(ctx, &texture, (width, height), band);
        let whole = read_rgba32f(ctx, &texture, (width, height));
        let want: Vec<[f32; 3]> = texels.iter().map(|t| [t[0], t[1], t[2]]).collect();
        assert_eq!(banded.pixels, want);
        assert_eq!(whole.pixels, want);
    }
}
