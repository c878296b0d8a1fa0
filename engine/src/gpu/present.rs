//! The player's presentation pass: draws the renderer's final HDR image (tone mapped with the
//! same curve as every Lucent image, `inc/tonemap.wgsl`), or a debug view of one light-map or
//! radiance-map layer, into a rectangle of a window surface. Shader: `present.wgsl`.
//!
//! The pipeline is made once per target format; the bind group is made again only when the
//! renderer's resources change (they are compared by identity each frame, which costs nothing),
//! and the uniform is written only when what it holds changes.

use super::atlas::Tile;
use lucent_formats::scene::ToneMap;
use lucent_shaders::Shader;
use lucent_shaders::constants::{PRESENT_FINAL, PRESENT_LIGHT_MAP, PRESENT_RADIANCE_MAP};

/// What to show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// The final image.
    #[default]
    Final,
    /// Light-map layer: stored normals as colour.
    LightMap(u32),
    /// Radiance-map layer: accumulated radiance, tone mapped.
    RadianceMap(u32),
}

/// The renderer resources the pass reads (cheap clones of wgpu handles).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Inputs {
    /// Final linear HDR image (`Rgba32Float`, 2-D).
    pub hdr: wgpu::TextureView,
    pub hdr_size: (u32, u32),
    /// Light maps: position and object id (`Rgba32Float` array), packed normals (`R32Uint` array).
    pub lightmap_position: wgpu::TextureView,
    pub lightmap_normal: wgpu::TextureView,
    pub light_size: u32,
    /// Radiance-map geometry and accumulation (`R32Uint` arrays, `super::targets`): the
    /// atlas pages, and each radiance layer's tile in them.
    pub geometry: wgpu::TextureView,
    pub accum: wgpu::TextureView,
    pub radiance_tiles: Vec<Tile>,
}

/// One view of the renderer's last frame, ready for [`Present::draw`]
/// (`Renderer::debug_view`).
#[derive(Debug, Clone)]
pub struct DebugView {
    /// The view asked for, its layer kept inside what the renderer holds.
    pub view: View,
    /// The size in texels of the image the view shows.
    pub source: (u32, u32),
    /// The light maps and radiance-map layers there are to choose from.
    pub light_maps: u32,
    pub radiance_layers: u32,
    pub inputs: Inputs,
}

/// Tone mapping and target rectangle of one draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub view: View,
    pub exposure: f32,
    pub tone_map: ToneMap,
    /// Target rectangle in framebuffer pixels (x, y, width, height).
    pub rect: [f32; 4],
}

/// The uniform of one draw (`PresentRaw` in `present.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct PresentRaw {
    pub rect: [f32; 4],
    pub source_width: u32,
    pub source_height: u32,
    /// `PRESENT_FINAL`, `PRESENT_LIGHT_MAP` or `PRESENT_RADIANCE_MAP`, and the array layer
    /// shown (a light map, or the atlas page of a radiance layer).
    pub mode: u32,
    pub layer: u32,
    /// The first texel shown (a radiance layer's tile in its page).
    pub origin: [u32; 2],
    pub pad: [u32; 2],
    pub exposure: f32,
    pub gamma: f32,
    /// `TONE_MAP_EXPONENTIAL` or `TONE_MAP_SRGB` ([`crate::tonemap::gpu_params`]).
    pub tone_map: u32,
    /// 1 where the target re-encodes to sRGB on write.
    pub srgb_target: u32,
}

/// The presentation pass.
pub struct Present {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    srgb_target: bool,
    bound: Option<(Inputs, wgpu::BindGroup)>,
    written: Option<PresentRaw>,
}

impl Present {
    /// A pass drawing into targets of `format` (a surface format).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Present {
        let module = super::bind::shader(device, Shader::Present);
        let texture = |binding, sample_type, view_dimension| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension,
                multisampled: false,
            },
            count: None,
        };
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let uint = wgpu::TextureSampleType::Uint;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("present"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture(1, float, wgpu::TextureViewDimension::D2),
                texture(2, float, wgpu::TextureViewDimension::D2Array),
                texture(3, uint, wgpu::TextureViewDimension::D2Array),
                texture(4, uint, wgpu::TextureViewDimension::D2Array),
                texture(5, uint, wgpu::TextureViewDimension::D2Array),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("present"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = super::bind::triangle_pipeline(
            device,
            "present",
            &module,
            &pipeline_layout,
            ("vs_main", "fs_main"),
            &[super::bind::target(format)],
            None,
        );
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("present uniform"),
            size: std::mem::size_of::<PresentRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Present {
            pipeline,
            layout,
            uniform,
            srgb_target: format.is_srgb(),
            bound: None,
            written: None,
        }
    }

    /// Records the draw into `pass` (whose colour target has the format given to [`Present::new`]).
    /// Rebinds only if `inputs` differ from last time; uploads the uniform only if it changed.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pass: &mut wgpu::RenderPass<'_>,
        inputs: &Inputs,
        params: &Params,
    ) {
        let [x, y, w, h] = params.rect;
        if w < 1.0 || h < 1.0 {
            return;
        }
        if self.bound.as_ref().is_none_or(|(b, _)| b != inputs) {
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("present"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&inputs.hdr),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&inputs.lightmap_position),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&inputs.lightmap_normal),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::TextureView(&inputs.geometry),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: wgpu::BindingResource::TextureView(&inputs.accum),
                    },
                ],
            });
            self.bound = Some((inputs.clone(), group));
        }
        let ((mode, layer), (source_width, source_height), origin) = match params.view {
            View::Final => ((PRESENT_FINAL, 0), inputs.hdr_size, [0, 0]),
            View::LightMap(l) => (
                (PRESENT_LIGHT_MAP, l),
                (inputs.light_size, inputs.light_size),
                [0, 0],
            ),
            View::RadianceMap(l) => match inputs.radiance_tiles.get(l as usize) {
                Some(t) => (
                    (PRESENT_RADIANCE_MAP, t.page),
                    (t.width, t.height),
                    [t.x, t.y],
                ),
                None => ((PRESENT_FINAL, 0), inputs.hdr_size, [0, 0]),
            },
        };
        let (tone_map, gamma) = crate::tonemap::gpu_params(params.tone_map);
        let raw = PresentRaw {
            rect: params.rect,
            source_width,
            source_height,
            mode,
            layer,
            origin,
            pad: [0; 2],
            exposure: params.exposure,
            gamma,
            tone_map,
            srgb_target: self.srgb_target as u32,
        };
        if self.written != Some(raw) {
            queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&raw));
            self.written = Some(raw);
        }
        let (_, group) = self.bound.as_ref().expect("bound just above");
        pass.set_viewport(x, y, w, h, 0.0, 1.0);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The largest rectangle of aspect `width : height` centred in `area` (x, y, w, h), in whole
/// pixels: the image is shown undistorted, letterboxed.
pub fn fit_rect(area: [f32; 4], (width, height): (u32, u32)) -> [f32; 4] {
    let [ax, ay, aw, ah] = area;
    if width == 0 || height == 0 || aw <= 0.0 || ah <= 0.0 {
        return [ax, ay, 0.0, 0.0];
    }
    let aspect = width as f32 / height as f32;
    let (w, h) = if aw / ah > aspect {
        (ah * aspect, ah)
    } else {
        (aw, aw / aspect)
    };
    let (w, h) = (w.floor(), h.floor());
    [
        (ax + (aw - w) * 0.5).floor(),
        (ay + (ah - h) * 0.5).floor(),
        w,
        h,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::context::GpuContext;

    fn texture(
        ctx: &GpuContext,
        format: wgpu::TextureFormat,
        (w, h, layers): (u32, u32, u32),
        usage: wgpu::TextureUsages,
    ) -> wgpu::Texture {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    }

    fn array_view(t: &wgpu::Texture) -> wgpu::TextureView {
        t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    }

    /// The final view on the GPU equals the CPU tone curve (`tonemap::tonemap_image`) of the
    /// same HDR pixels, within one 8-bit step, and the letterbox outside the rectangle is kept.
    #[test]
    fn final_view_matches_cpu_tone_mapping() {
        let ctx = crate::gpu::test_context();
        let (w, h) = (4u32, 2u32);
        let pixels: Vec<[f32; 4]> = (0..w * h)
            .map(|i| {
                let v = i as f32 * 0.37;
                [v, 0.5 * v, 2.0 - 0.2 * v, 1.0]
            })
            .collect();
        let copy = wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST;
        let hdr = texture(ctx, wgpu::TextureFormat::Rgba32Float, (w, h, 1), copy);
        ctx.queue.write_texture(
            hdr.as_image_copy(),
            bytemuck::cast_slice(&pixels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 16),
                rows_per_image: None,
            },
            hdr.size(),
        );
        let lp = texture(ctx, wgpu::TextureFormat::Rgba32Float, (1, 1, 1), copy);
        let ln = texture(ctx, wgpu::TextureFormat::R32Uint, (1, 1, 1), copy);
        let geo = texture(ctx, wgpu::TextureFormat::R32Uint, (1, 1, 1), copy);
        let accum = texture(ctx, wgpu::TextureFormat::R32Uint, (1, 1, 2), copy);
        let inputs = Inputs {
            hdr: hdr.create_view(&Default::default()),
            hdr_size: (w, h),
            lightmap_position: array_view(&lp),
            lightmap_normal: array_view(&ln),
            light_size: 1,
            geometry: array_view(&geo),
            accum: array_view(&accum),
            radiance_tiles: Vec::new(),
        };
        let format = wgpu::TextureFormat::Rgba8Unorm;
        let (tw, th) = (64u32, 2u32);
        let target = texture(
            ctx,
            format,
            (tw, th, 1),
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let target_view = target.create_view(&Default::default());
        let mut present = Present::new(&ctx.device, format);
        let tone_map = ToneMap::Exponential { gamma: 1.8 };
        let params = Params {
            view: View::Final,
            exposure: 0.8,
            tone_map,
            rect: [8.0, 0.0, w as f32, h as f32],
        };
        let readback = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: 256 * th as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            present.draw(&ctx.device, &ctx.queue, &mut pass, &inputs, &params);
        }
        encoder.copy_texture_to_buffer(
            target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(256),
                    rows_per_image: None,
                },
            },
            target.size(),
        );
        ctx.queue.submit([encoder.finish()]);
        readback.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the device polls");
        let bytes = readback
            .slice(..)
            .get_mapped_range()
            .expect("mapped")
            .to_vec();
        let hdr_image = lucent_formats::image::HdrImage {
            width: w as usize,
            height: h as usize,
            pixels: pixels.iter().map(|p| [p[0], p[1], p[2]]).collect(),
            metadata: Vec::new(),
        };
        let cpu = crate::tonemap::tonemap_image(&hdr_image, params.exposure, tone_map);
        for y in 0..h as usize {
            for x in 0..tw as usize {
                let px = &bytes[y * 256 + x * 4..y * 256 + x * 4 + 3];
                let inside = (8..8 + w as usize).contains(&x);
                let want = if inside {
                    cpu.pixels[y * w as usize + x - 8]
                } else {
                    [0; 3]
                };
                for c in 0..3 {
                    assert!(
                        (px[c] as i32 - want[c] as i32).abs() <= 1,
                        "pixel ({x}, {y}) channel {c}: GPU {} vs CPU {}",
                        px[c],
                        want[c]
                    );
                }
            }
        }
    }

    #[test]
    fn fit_rect_letterboxes() {
        assert_eq!(
            fit_rect([0.0, 0.0, 800.0, 600.0], (512, 512)),
            [100.0, 0.0, 600.0, 600.0]
        );
        assert_eq!(
            fit_rect([10.0, 0.0, 400.0, 600.0], (800, 400)),
            [10.0, 200.0, 400.0, 200.0]
        );
        assert_eq!(fit_rect([0.0, 0.0, 0.0, 600.0], (8, 8))[2], 0.0);
    }
}
