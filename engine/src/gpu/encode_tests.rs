//! [`Renderer::encode`] into a host's targets: the image equals the one `render_frame` draws into
//! the renderer's own target, in the host's format; the stored depth holds the objects' depths
//! where the image shows them and the far plane elsewhere; wrong targets are refused with a
//! sentence naming what is wrong. [`Renderer::debug_view`] hands the presentation pass the
//! layer asked for, kept inside what the renderer holds.

use super::context::{GpuContext, GpuError};
use super::present::View;
use super::renderer::{Renderer, RendererOptions};
use super::targets::DEPTH;
use crate::world::Scene;
use std::path::Path;

const SIZE: (u32, u32) = (48, 40);

fn scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes/bunny_potato.ron");
    let mut scene = Scene::load(&path).expect("the content scene loads");
    let s = &mut scene.settings;
    s.size = SIZE;
    s.radiance_size = 32;
    s.light_size = 64;
    s.samples = 4;
    scene
}

fn target(ctx: &GpuContext, format: wgpu::TextureFormat, (w, h): (u32, u32)) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("host target"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// The texels of a one-aspect texture, rows unpadded.
fn read(ctx: &GpuContext, t: &wgpu::Texture, texel_bytes: u32) -> Vec<u8> {
    let (w, h) = (t.width(), t.height());
    let row = (w * texel_bytes).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (row * h) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        t.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        t.size(),
    );
    ctx.queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the device polls");
    let data = buffer.slice(..).get_mapped_range().expect("mapped");
    (0..h as usize)
        .flat_map(|y| {
            let start = y * row as usize;
            data[start..start + (w * texel_bytes) as usize].to_vec()
        })
        .collect()
}

/// IEEE 754 binary16 to f32 (normal and subnormal numbers, which is all a radiance can be).
fn half(bits: u16) -> f32 {
    let sign = if bits >> 15 == 1 { -1.0 } else { 1.0 };
    let exponent = ((bits >> 10) & 0x1f) as i32;
    let mantissa = (bits & 0x3ff) as f32;
    sign * match exponent {
        0 => mantissa * 2f32.powi(-24),
        _ => (1.0 + mantissa / 1024.0) * 2f32.powi(exponent - 15),
    }
}

#[test]
fn encode_draws_the_frame_into_the_hosts_targets() {
    let ctx = super::test_context();
    let scene = scene();
    let frame = crate::extract::extract(&scene);
    let mut own = Renderer::new(ctx, &scene).expect("renderer");
    let options = RendererOptions {
        target_format: wgpu::TextureFormat::Rgba16Float,
    };
    let mut host = Renderer::with_options(ctx, &scene, options).expect("renderer");
    let colour = target(ctx, options.target_format, SIZE);
    let depth = target(ctx, DEPTH, SIZE);
    let (colour_view, depth_view) = (
        colour.create_view(&Default::default()),
        depth.create_view(&Default::default()),
    );
    for _ in 0..2 {
        own.render_frame(ctx, &frame).expect("frame");
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        host.encode(ctx, &mut encoder, &frame, &colour_view, &depth_view)
            .expect("the host's targets fit");
        ctx.queue.submit([encoder.finish()]);
    }
    assert_eq!(host.accumulated_frames(), 2);
    let want = own.read_hdr(ctx);
    let got: Vec<f32> = read(ctx, &colour, 8)
        .chunks_exact(2)
        .map(|b| half(u16::from_le_bytes([b[0], b[1]])))
        .collect();
    let depths: Vec<f32> = read(ctx, &depth, 4)
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let background = scene.settings.background;
    let (mut objects, mut far) = (0, 0);
    for (i, p) in want.pixels.iter().enumerate() {
        for c in 0..3 {
            let g = got[4 * i + c];
            assert!(
                (g - p[c]).abs() <= 1e-3 * p[c].abs() + 1e-5,
                "pixel {i} channel {c}: host target {g}, own target {}",
                p[c]
            );
        }
        // The background pass writes no depth: the far plane stays where no object is seen.
        let d = depths[i];
        if d < 1.0 {
            assert!(d > 0.0, "pixel {i}: depth {d}");
            objects += 1;
        } else {
            assert_eq!(*p, background, "pixel {i} is far but not background");
            far += 1;
        }
    }
    assert!(
        objects > 100 && far > 100,
        "{objects} object and {far} far pixels"
    );
}

#[test]
fn wrong_targets_are_refused_with_a_sentence() {
    let ctx = super::test_context();
    let scene = scene();
    let frame = crate::extract::extract(&scene);
    let message = |r: Result<(), GpuError>| r.expect_err("refused").to_string();
    let mut renderer = Renderer::new(ctx, &scene).expect("renderer");
    let mut encode = |colour: &wgpu::Texture, depth: &wgpu::Texture| {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        renderer.encode(
            ctx,
            &mut encoder,
            &frame,
            &colour.create_view(&Default::default()),
            &depth.create_view(&Default::default()),
        )
    };
    let hdr = wgpu::TextureFormat::Rgba32Float;
    let m = message(encode(
        &target(ctx, hdr, (40, 48)),
        &target(ctx, DEPTH, SIZE),
    ));
    assert!(
        m.contains("target") && m.contains("40x48") && m.contains("48x40"),
        "{m}"
    );
    let rgba16 = wgpu::TextureFormat::Rgba16Float;
    let m = message(encode(
        &target(ctx, rgba16, SIZE),
        &target(ctx, DEPTH, SIZE),
    ));
    assert!(
        m.contains("Rgba16Float") && m.contains("Rgba32Float"),
        "{m}"
    );
    let m = message(encode(&target(ctx, hdr, SIZE), &target(ctx, hdr, SIZE)));
    assert!(m.contains("depth") && m.contains("Depth32Float"), "{m}");

    let options = RendererOptions {
        target_format: rgba16,
    };
    let mut host = Renderer::with_options(ctx, &scene, options).expect("renderer");
    let m = message(host.render_frame(ctx, &frame));
    assert!(m.contains("Rgba16Float") && m.contains("encode"), "{m}");
    let options = RendererOptions {
        target_format: wgpu::TextureFormat::R32Uint,
    };
    let m = Renderer::with_options(ctx, &scene, options)
        .err()
        .expect("an integer format is refused")
        .to_string();
    assert!(m.contains("R32Uint"), "{m}");
}

#[test]
fn debug_views_keep_their_layer_inside_the_renderer() {
    let ctx = super::test_context();
    let scene = scene();
    let mut renderer = Renderer::new(ctx, &scene).expect("renderer");
    assert!(renderer.debug_view(View::Final).is_none(), "no frame yet");
    renderer
        .render_frame(ctx, &crate::extract::extract(&scene))
        .expect("frame");
    let s = &scene.settings;
    let shown = |view| renderer.debug_view(view).expect("a frame was rendered");
    let fin = shown(View::Final);
    assert_eq!((fin.view, fin.source), (View::Final, SIZE));
    // The scene's one translucent object has K = 16 directions plus its camera layer, and one
    // directional light has one light map.
    let layers = fin.radiance_layers;
    assert!(layers >= 16, "{layers} radiance layers");
    assert_eq!(fin.light_maps, 1);
    let radiance = shown(View::RadianceMap(layers + 5));
    assert_eq!(radiance.view, View::RadianceMap(layers - 1));
    // The layer's tile: at most W_s a side.
    let (w, h) = radiance.source;
    assert!(
        w > 0 && h > 0 && w <= s.radiance_size && h <= s.radiance_size,
        "{w} x {h}"
    );
    let light = shown(View::LightMap(3));
    assert_eq!(light.view, View::LightMap(0));
    assert_eq!(light.source, (s.light_size, s.light_size));
    assert_eq!(shown(View::RadianceMap(2)).view, View::RadianceMap(2));
}

/// An 8-bit sRGB target (what window surfaces offer): the host's texels are the linear
/// radiance clamped to [0, 1] and sRGB-encoded on write (IEC 61966-2-1), to 8-bit rounding.
#[test]
fn encode_into_an_srgb_target_encodes_the_clamped_radiance() {
    let ctx = super::test_context();
    let scene = scene();
    let frame = crate::extract::extract(&scene);
    let mut own = Renderer::new(ctx, &scene).expect("renderer");
    let options = RendererOptions {
        target_format: wgpu::TextureFormat::Rgba8UnormSrgb,
    };
    let mut host = Renderer::with_options(ctx, &scene, options).expect("an sRGB target is taken");
    let colour = target(ctx, options.target_format, SIZE);
    let depth = target(ctx, DEPTH, SIZE);
    own.render_frame(ctx, &frame).expect("frame");
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    host.encode(
        ctx,
        &mut encoder,
        &frame,
        &colour.create_view(&Default::default()),
        &depth.create_view(&Default::default()),
    )
    .expect("the host's targets fit");
    ctx.queue.submit([encoder.finish()]);
    let srgb = |linear: f32| {
        let c = linear.clamp(0.0, 1.0);
        if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    };
    let got = read(ctx, &colour, 4);
    let want = own.read_hdr(ctx);
    let mut bright = 0;
    for (i, p) in want.pixels.iter().enumerate() {
        for c in 0..3 {
            let expected = 255.0 * srgb(p[c]);
            let g = got[4 * i + c] as f32;
            assert!(
                (g - expected).abs() <= 1.0,
                "pixel {i} channel {c}: host texel {g}, sRGB of {} is {expected}",
                p[c]
            );
            bright += (g > 30.0) as usize;
        }
    }
    assert!(
        bright > 100,
        "{bright} channels above 30: the image is dark"
    );
}
