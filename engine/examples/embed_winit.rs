//! Lucent inside a host's own renderer. The host (this program) owns the window, the wgpu
//! surface, an HDR colour target, a depth target and its passes. Each frame Lucent records its
//! passes into the host's command encoder with `Renderer::encode` and draws the scene (`demo`:
//! a marble sphere on a floor) into the host's colour and depth targets; the host's own pass then
//! draws a ring of its own around the sphere, depth-tested against the depth Lucent left (the
//! sphere hides the ring's far side), and a last pass tone maps the frame into the window with
//! Lucent's tone curve.
//!
//! ```sh
//! cargo run -p lucent-engine --example embed_winit
//! cargo run -p lucent-engine --example embed_winit -- --frames 4 --screenshot frame.png
//! ```
//!
//! `--frames N` closes the window after N frames; `--screenshot PATH` writes the last frame as
//! the window showed it (read back from the surface).

mod demo;

use lucent_engine::extract::{FrameData, extract};
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::renderer::{Renderer, RendererOptions};
use lucent_engine::gpu::targets::DEPTH;
use lucent_engine::world::Scene;
use lucent_formats::image::{LdrImage, write_png};
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

type Error = Box<dyn std::error::Error>;

/// The host's HDR colour format, which Lucent is asked to draw into.
const HOST_HDR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The host's ring around the sphere (centre (0, 1, 0), radius 1): radii and height in scene
/// units, segments, and its colour (linear HDR, as Lucent's radiance is).
const RING_RADII: (f32, f32) = (1.3, 1.5);
const RING_HEIGHT: f32 = 1.0;
const RING_SEGMENTS: u32 = 96;
const RING_COLOUR: [f32; 3] = [1.2, 0.45, 0.1];

/// The host's shaders: its ring (drawn into the HDR frame with depth testing) and its tone-map
/// pass, which calls Lucent's tone curve (`inc/tonemap.wgsl`, prepended at run time).
const HOST_WGSL: &str = r#"
struct Host {
    view_proj: mat4x4<f32>,
    colour: vec4<f32>,
    exposure: f32,
    tone_map: u32,
    gamma: f32,
    pad: f32,
}
@group(0) @binding(0) var<uniform> host: Host;
@group(1) @binding(0) var frame: texture_2d<f32>;

@vertex fn vs_ring(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return host.view_proj * vec4<f32>(p, 1.0);
}
@fragment fn fs_ring() -> @location(0) vec4<f32> {
    return host.colour;
}

@vertex fn vs_screen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}
@fragment fn fs_tonemap(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let rgb = textureLoad(frame, vec2<i32>(p.xy), 0).rgb;
    return vec4<f32>(tonemap(rgb, host.exposure, host.tone_map, host.gamma), 1.0);
}
"#;

/// The host's uniform (`Host` above).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct HostRaw {
    view_proj: [[f32; 4]; 4],
    colour: [f32; 4],
    exposure: f32,
    tone_map: u32,
    gamma: f32,
    pad: f32,
}

struct Args {
    frames: Option<u64>,
    screenshot: Option<PathBuf>,
}

fn args() -> Result<Args, Error> {
    let usage = "usage: embed_winit [--frames N] [--screenshot OUT.png]";
    let mut args = Args {
        frames: None,
        screenshot: None,
    };
    let mut it = std::env::args_os().skip(1);
    while let Some(a) = it.next() {
        let value = it.next().ok_or(usage)?;
        match a.to_str() {
            Some("--frames") => {
                let n = value.to_str().and_then(|v| v.parse().ok());
                args.frames = Some(n.ok_or("--frames takes a whole number")?);
            }
            Some("--screenshot") => args.screenshot = Some(value.into()),
            _ => return Err(usage.into()),
        }
    }
    Ok(args)
}

fn main() -> Result<(), Error> {
    let mut app = App {
        args: args()?,
        host: None,
        error: None,
    };
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(ControlFlow::Poll);
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    args: Args,
    host: Option<Host>,
    /// What stopped the program, reported after the event loop ends.
    error: Option<Error>,
}

impl App {
    fn stop(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.host.is_none() {
            match Host::new(event_loop, self.args.screenshot.is_some()) {
                Ok(h) => self.host = Some(h),
                Err(e) => self.stop(event_loop, e),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(host) = self.host.as_mut() else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => host.resize((size.width, size.height)),
            WindowEvent::RedrawRequested => {
                let last = self.args.frames.is_some_and(|n| host.frames + 1 >= n);
                let shot = self.args.screenshot.as_deref().filter(|_| last);
                match host.frame(shot) {
                    Ok(()) if last => event_loop.exit(),
                    Ok(()) => {}
                    Err(e) => self.stop(event_loop, e),
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(host) = &self.host {
            host.window.request_redraw();
        }
    }
}

/// The host application: its window and surface, its targets and pipelines, and Lucent.
struct Host {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format the host's tone-map pass writes (the surface's, without sRGB encoding on
    /// write: the tone curve encodes).
    view_format: wgpu::TextureFormat,
    ctx: GpuContext,
    scene: Scene,
    lucent: Renderer,
    targets: Targets,
    ring: wgpu::RenderPipeline,
    ring_vertices: wgpu::Buffer,
    ring_count: u32,
    tonemap: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    uniform_group: wgpu::BindGroup,
    frame_layout: wgpu::BindGroupLayout,
    frames: u64,
}

/// The host's frame: HDR colour and depth, the window's size.
struct Targets {
    hdr: wgpu::TextureView,
    depth: wgpu::TextureView,
    /// The HDR colour, read by the tone-map pass.
    frame_group: wgpu::BindGroup,
}

impl Host {
    fn new(event_loop: &ActiveEventLoop, screenshot: bool) -> Result<Host, Error> {
        let attributes = Window::default_attributes()
            .with_title("Lucent in a host window")
            .with_inner_size(winit::dpi::PhysicalSize::new(512, 384));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            event_loop.owned_display_handle(),
        ));
        // Vulkan unless WGPU_BACKEND says otherwise, as GpuContext::new_headless chooses.
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN;
        }
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window.clone())?;
        // Lucent picks the adapter and makes the device with the features and limits its passes
        // need; the host uses the same device for everything it draws.
        let ctx = GpuContext::from_instance(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&ctx.adapter);
        let format = *caps
            .formats
            .first()
            .ok_or("the window surface offers no format on this adapter")?;
        let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if screenshot {
            if !caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                return Err("--screenshot: this surface cannot be copied from".into());
            }
            usage |= wgpu::TextureUsages::COPY_SRC;
        }
        let view_format = format.remove_srgb_suffix();
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![view_format],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&ctx.device, &config);

        let scene = demo::scene((config.width, config.height), 1)?;
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        // Lucent draws linear HDR radiance into the host's HDR target.
        let lucent = Renderer::with_options(
            &ctx,
            &scene,
            RendererOptions {
                target_format: HOST_HDR,
            },
        )?;

        let device = &ctx.device;
        let tonemap_wgsl = lucent_shaders::raw("inc/tonemap.wgsl")
            .ok_or("lucent-shaders has inc/tonemap.wgsl")?
            .lines()
            .filter(|l| !l.trim_start().starts_with("#include"))
            .collect::<Vec<_>>()
            .join("\n");
        let source = format!(
            "{}{tonemap_wgsl}\n{HOST_WGSL}",
            lucent_shaders::constants::wgsl()
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("host"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let uniform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("host uniform"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("host frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("host uniform"),
            size: std::mem::size_of::<HostRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("host uniform"),
            layout: &uniform_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let ring_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("host ring"),
            bind_group_layouts: &[Some(&uniform_layout)],
            immediate_size: 0,
        });
        let tonemap_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("host tone map"),
            bind_group_layouts: &[Some(&uniform_layout), Some(&frame_layout)],
            immediate_size: 0,
        });
        let ring = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("host ring"),
            layout: Some(&ring_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_ring"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 12,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            // Lucent's depth convention: 0 near, 1 far, `Less`.
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_ring"),
                compilation_options: Default::default(),
                targets: &[Some(HOST_HDR.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let tonemap = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("host tone map"),
            layout: Some(&tonemap_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_screen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_tonemap"),
                compilation_options: Default::default(),
                targets: &[Some(view_format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let vertices = ring_vertices();
        let ring_vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("host ring"),
            size: std::mem::size_of_val(vertices.as_slice()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue
            .write_buffer(&ring_vertices, 0, bytemuck::cast_slice(&vertices));
        let targets = Targets::new(device, &frame_layout, (config.width, config.height));
        eprintln!("embed_winit: Lucent on {}", ctx.adapter_name());
        Ok(Host {
            window,
            surface,
            config,
            view_format,
            ctx,
            scene,
            lucent,
            targets,
            ring,
            ring_vertices,
            ring_count: vertices.len() as u32,
            tonemap,
            uniform,
            uniform_group,
            frame_layout,
            frames: 0,
        })
    }

    /// A new window size: the surface, the host's targets and Lucent's output follow it.
    fn resize(&mut self, (width, height): (u32, u32)) {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&self.ctx.device, &self.config);
        let size = (self.config.width, self.config.height);
        self.targets = Targets::new(&self.ctx.device, &self.frame_layout, size);
        self.scene.settings.size = size;
    }

    /// One frame: Lucent's passes, the host's ring, the tone map into the window; with `shot`,
    /// the window's frame is also written there.
    fn frame(&mut self, shot: Option<&std::path::Path>) -> Result<(), Error> {
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.ctx.device, &self.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let view = surface_texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor {
                format: Some(self.view_format),
                ..Default::default()
            });
        let frame = extract(&self.scene);
        self.write_uniform(&frame);
        let device = &self.ctx.device;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("host frame"),
        });
        // Lucent clears the host's targets and draws its scene into them.
        self.lucent.encode(
            &self.ctx,
            &mut encoder,
            &frame,
            &self.targets.hdr,
            &self.targets.depth,
        )?;
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("host ring"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.hdr,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.targets.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.ring);
            pass.set_bind_group(0, &self.uniform_group, &[]);
            pass.set_vertex_buffer(0, self.ring_vertices.slice(..));
            pass.draw(0..self.ring_count, 0..1);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("host tone map"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&self.tonemap);
            pass.set_bind_group(0, &self.uniform_group, &[]);
            pass.set_bind_group(1, &self.targets.frame_group, &[]);
            pass.draw(0..3, 0..1);
        }
        let readback = shot.map(|_| copy_to_buffer(device, &mut encoder, &surface_texture.texture));
        self.ctx.queue.submit([encoder.finish()]);
        if let (Some(path), Some(buffer)) = (shot, readback) {
            let image = read_back(&self.ctx, &buffer, &surface_texture.texture)?;
            write_png(path, &image)?;
        }
        self.window.pre_present_notify();
        self.ctx.queue.present(surface_texture);
        self.frames += 1;
        Ok(())
    }

    fn write_uniform(&self, frame: &FrameData) {
        let s = &frame.settings;
        let (tone_map, gamma) = lucent_engine::tonemap::gpu_params(s.tone_map);
        let [r, g, b] = RING_COLOUR;
        let raw = HostRaw {
            view_proj: (frame.camera.proj * frame.camera.view).to_cols_array_2d(),
            colour: [r, g, b, 1.0],
            exposure: s.exposure,
            tone_map,
            gamma,
            pad: 0.0,
        };
        self.ctx
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&raw));
    }
}

impl Targets {
    fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout, size: (u32, u32)) -> Self {
        let texture = |label, format, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0,
                        height: size.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let hdr = texture("host hdr", HOST_HDR, wgpu::TextureUsages::TEXTURE_BINDING);
        let depth = texture("host depth", DEPTH, wgpu::TextureUsages::empty());
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("host frame"),
            layout: frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&hdr),
            }],
        });
        Targets {
            hdr,
            depth,
            frame_group,
        }
    }
}

/// The host's ring: a flat annulus around the sphere, as a triangle list.
fn ring_vertices() -> Vec<[f32; 3]> {
    let (inner, outer) = RING_RADII;
    let point = |i: u32, r: f32| {
        let a = i as f32 / RING_SEGMENTS as f32 * std::f32::consts::TAU;
        [r * a.cos(), RING_HEIGHT, r * a.sin()]
    };
    (0..RING_SEGMENTS)
        .flat_map(|i| {
            let (a, b) = (point(i, inner), point(i + 1, inner));
            let (c, d) = (point(i, outer), point(i + 1, outer));
            [a, c, b, b, c, d]
        })
        .collect()
}

/// Records a copy of the window's frame into a new read-back buffer.
fn copy_to_buffer(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> wgpu::Buffer {
    let row = row_bytes(texture);
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("screenshot"),
        size: row as u64 * texture.height() as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(texture.height()),
            },
        },
        texture.size(),
    );
    buffer
}

/// Bytes per row of a copy of the 8-bit window frame, padded as copies require.
fn row_bytes(texture: &wgpu::Texture) -> u32 {
    (texture.width() * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
}

/// The window's frame from the read-back buffer, as RGB (the surface is 8-bit RGBA or BGRA).
fn read_back(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    texture: &wgpu::Texture,
) -> Result<LdrImage, Error> {
    use wgpu::TextureFormat as F;
    let bgra = match texture.format().remove_srgb_suffix() {
        F::Bgra8Unorm => true,
        F::Rgba8Unorm => false,
        other => return Err(format!("--screenshot: cannot read a {other:?} surface").into()),
    };
    let slice = buffer.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| {
        r.expect("the screenshot buffer maps")
    });
    ctx.device.poll(wgpu::PollType::wait_indefinitely())?;
    let (w, h) = (texture.width() as usize, texture.height() as usize);
    let row = row_bytes(texture) as usize;
    let data = slice.get_mapped_range()?;
    let mut pixels = Vec::with_capacity(w * h);
    for y in 0..h {
        for p in data[y * row..y * row + w * 4].chunks_exact(4) {
            pixels.push(if bgra {
                [p[2], p[1], p[0]]
            } else {
                [p[0], p[1], p[2]]
            });
        }
    }
    Ok(LdrImage {
        width: w,
        height: h,
        pixels,
    })
}
