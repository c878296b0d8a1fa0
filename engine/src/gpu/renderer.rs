//! The real-time renderer: owns the passes (pipelines made once), the size-dependent targets
//! (made again only when their layout changes) and the progressive accumulation state, and
//! records one frame of [`FrameData`] top to bottom: into a host's command encoder and targets
//! with [`Renderer::encode`], or into its own HDR target with [`Renderer::render_frame`], a thin
//! wrapper that also submits, reads the pass timings and starts the coverage read-back.
//!
//! What is re-done when: light maps when a light or an object moves; radiance geometry when an
//! object or its directions change; the accumulation restarts whenever anything that changes its
//! result changes (lights, objects, materials, N, M, model, seed, map sizes). The camera, the
//! output size (only the camera targets are remade), the exposure and the depth bias never
//! restart it. Unchanged data is never uploaded again.
//!
//! The camera layers (one per translucent object, seen from the camera: they fill what the K
//! fixed directions miss) are the exception: their geometry is made again and their
//! accumulation restarts when the camera moves, and only theirs.

use super::bind::Inputs;
use super::combine::CombinePass;
use super::context::{GpuContext, GpuError};
use super::coverage::{Coverage, CoveragePass, CoverageReadback};
use super::lightmap::LightMapPass;
use super::limits::{check_host_target, check_limits};
use super::memory::MemoryReport;
use super::mesh::{GpuMesh, MeshBounds};
use super::present::{self, DebugView, View};
use super::radiance::{AccumulatePass, GeometryPass};
use super::raw::{self, DISK_RADIUS_SIGMAS, FrameRaw, SLOT, SceneRaw};
use super::targets::{DEPTH, HDR, Layout, Targets, padded_row_bytes};
use super::timing::{Pass, PassTimings, PerPass, Profiler};
use crate::bssrdf::tabulated::SLAB_CAPACITY;
use crate::extract::FrameData;
use crate::sampling::{PatternKind, disk_pattern};
use crate::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::scene::BssrdfModel;
use lucent_shaders::constants::FRAME_BACKGROUND_MAP;

/// Frames after which the accumulation stops: the half-float running mean can no longer resolve
/// a 1 / n update much beyond a thousand frames (32 768 samples per texel at N = 32), and the
/// maps are converged far earlier.
pub const MAX_ACCUMULATED_FRAMES: u32 = 1024;

/// How a renderer is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RendererOptions {
    /// The format of the colour targets the combination draws into: the renderer's own
    /// [`HDR`] target (`Rgba32Float`, the default, which [`Renderer::render_frame`] and
    /// [`Renderer::read_hdr`] use), or the host's targets given to [`Renderer::encode`]. Any
    /// float-sampled format the device renders to: the values are linear HDR radiance, with no
    /// exposure or tone curve, so float formats (`Rgba16Float`, `Rgba32Float`) keep them and
    /// 8-bit ones clamp them to [0, 1] (`*Srgb` formats encode them on write).
    pub target_format: wgpu::TextureFormat,
}

impl Default for RendererOptions {
    fn default() -> RendererOptions {
        RendererOptions { target_format: HDR }
    }
}

/// Where the combination draws.
#[derive(Clone, Copy)]
enum Output<'a> {
    /// The renderer's HDR target and camera depth.
    Own,
    Host {
        target: &'a wgpu::TextureView,
        depth: &'a wgpu::TextureView,
    },
}

/// Settings that change what the accumulation pass computes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct AccumKey {
    samples: u32,
    disk_points: u32,
    model: BssrdfModel,
    seed: u64,
    light_size: u32,
    radiance_size: u32,
}

/// What was last uploaded, to upload only changes and to know when to restart.
struct Uploaded {
    /// The scene as built, its materials without their slab fields (which are filled only when
    /// the materials change, so that an unchanged scene costs no slab).
    scene: SceneRaw,
    accum: AccumKey,
    background: usize,
    /// Distinct translucent materials in the slab texture's terms (`GpuSlabs::materials`).
    slab_materials: usize,
}

struct State {
    targets: Targets,
    draw: wgpu::BindGroup,
    accumulate: wgpu::BindGroup,
    combine: wgpu::BindGroup,
    coverage: wgpu::BindGroup,
    uploaded: Option<Uploaded>,
}

pub struct Renderer {
    target_format: wgpu::TextureFormat,
    meshes: Vec<GpuMesh>,
    mesh_memory: MemoryReport,
    draw_layout: wgpu::BindGroupLayout,
    lightmap: LightMapPass,
    geometry: GeometryPass,
    accumulate: AccumulatePass,
    combine: CombinePass,
    coverage: CoveragePass,
    coverage_readback: CoverageReadback,
    state: Option<State>,
    accumulated: u32,
    /// Frames summed into the camera layers since the camera last moved.
    camera_accumulated: u32,
    profiler: Option<Profiler>,
    timings: Option<PassTimings>,
}

impl Renderer {
    /// Uploads the scene's meshes and builds every pipeline, drawing into [`HDR`] targets.
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<Renderer, GpuError> {
        Renderer::with_options(ctx, scene, RendererOptions::default())
    }

    /// [`Renderer::new`] with a choice of target format.
    pub fn with_options(
        ctx: &GpuContext,
        scene: &Scene,
        options: RendererOptions,
    ) -> Result<Renderer, GpuError> {
        let device = &ctx.device;
        let format = options.target_format;
        let float = matches!(
            format.sample_type(None, Some(device.features())),
            Some(wgpu::TextureSampleType::Float { .. })
        );
        let renderable = ctx
            .adapter
            .get_texture_format_features(format)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
        if !float || !renderable {
            return Err(GpuError::Unsupported(format!(
                "the renderer cannot draw into {format:?} targets (expected a colour format this adapter renders to with float values, such as Rgba16Float, Rgba32Float or Bgra8UnormSrgb)"
            )));
        }
        let mut mesh_memory = MemoryReport::default();
        let meshes = scene
            .assets
            .meshes
            .iter()
            .map(|m| GpuMesh::upload(device, m, &mut mesh_memory))
            .collect();
        let draw_layout = super::bind::draw_layout(device);
        Ok(Renderer {
            target_format: format,
            meshes,
            mesh_memory,
            lightmap: LightMapPass::new(device, &draw_layout),
            geometry: GeometryPass::new(device, &draw_layout),
            accumulate: AccumulatePass::new(device),
            combine: CombinePass::new(device, &draw_layout, format),
            coverage: CoveragePass::new(device),
            coverage_readback: CoverageReadback::new(device),
            draw_layout,
            state: None,
            accumulated: 0,
            camera_accumulated: 0,
            profiler: None,
            timings: None,
        })
    }

    /// Frames summed into the radiance maps since the last restart (at most
    /// [`MAX_ACCUMULATED_FRAMES`]).
    pub fn accumulated_frames(&self) -> u32 {
        self.accumulated
    }

    /// Pixel coverage counts (`None` before the first frame): with `wait`, those of the last
    /// frame rendered (waiting for the GPU); without, the newest that have come back, a frame
    /// or two behind (for the player, which must not stall).
    pub fn coverage(&mut self, ctx: &GpuContext, wait: bool) -> Option<Coverage> {
        let counts = &self.state.as_ref()?.targets.coverage_counts;
        if wait {
            self.coverage_readback
                .read_now(&ctx.device, &ctx.queue, counts)
        } else {
            self.coverage_readback.latest(&ctx.device)
        }
    }

    /// Turns per-pass GPU timings on or off; returns whether the device can take them. While on,
    /// every frame waits for the GPU to read its timestamps back (for benchmarks only).
    pub fn set_timing(&mut self, ctx: &GpuContext, on: bool) -> bool {
        self.profiler = if on { Profiler::new(ctx) } else { None };
        self.timings = None;
        self.profiler.is_some()
    }

    /// Per-pass GPU times of the last frame, when timing is on.
    pub fn last_timings(&self) -> Option<PassTimings> {
        self.timings
    }

    /// Every GPU allocation of the renderer, by category.
    pub fn memory(&self) -> MemoryReport {
        let mut m = self.mesh_memory.clone();
        if let Some(s) = &self.state {
            m.merge(s.targets.memory.clone());
        }
        m
    }

    /// What [`Present`](super::present::Present) draws to show `view` of the last frame
    /// rendered by [`Renderer::render_frame`] (`None` before the first): the final image or one
    /// light-map or radiance-map layer, the layer kept inside what the renderer holds (the final
    /// image where it holds none of that kind).
    pub fn debug_view(&self, view: View) -> Option<DebugView> {
        let t = &self.state.as_ref()?.targets;
        let l = &t.layout;
        let (view, source) = match view {
            View::LightMap(i) if l.light_layers > 0 => (
                View::LightMap(i.min(l.light_layers - 1)),
                (l.light_size, l.light_size),
            ),
            View::RadianceMap(i) if l.layers > 0 => (
                View::RadianceMap(i.min(l.layers - 1)),
                (l.radiance_size, l.radiance_size),
            ),
            _ => (View::Final, l.size),
        };
        Some(DebugView {
            view,
            source,
            light_maps: l.light_layers,
            radiance_layers: l.layers,
            inputs: present::Inputs {
                hdr: t.hdr_view.clone(),
                hdr_size: l.size,
                lightmap_position: t.lightmap_position.all.clone(),
                lightmap_normal: t.lightmap_normal.all.clone(),
                light_size: l.light_size,
                geometry: t.geometry.all.clone(),
                accum: t.accum.clone(),
                radiance_size: l.radiance_size,
            },
        })
    }

    /// Renders one frame into the renderer's own HDR target (for [`Renderer::read_hdr`] and the
    /// player's views) and submits it: [`Renderer::encode`] into an encoder of its own, then
    /// the coverage copy, and the pass timings read back when timing is on. Needs a renderer
    /// made for [`HDR`] targets (the default).
    pub fn render_frame(&mut self, ctx: &GpuContext, frame: &FrameData) -> Result<(), GpuError> {
        if self.target_format != HDR {
            return Err(GpuError::Unsupported(format!(
                "render_frame draws into the renderer's own {HDR:?} target, and this renderer was made for {:?} targets; draw with Renderer::encode",
                self.target_format
            )));
        }
        // The passes carry labels; encoder debug groups are left out because lavapipe crashes in
        // vkCmdBeginDebugUtilsLabelEXT when no debugging layer is present.
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        let ran = self.record(ctx, &mut encoder, frame, Output::Own)?;
        let counts = &self
            .state
            .as_ref()
            .expect("recorded")
            .targets
            .coverage_counts;
        let copied = self.coverage_readback.copy(&mut encoder, counts);
        ctx.queue.submit([encoder.finish()]);
        if copied {
            self.coverage_readback.submitted();
        }
        if let Some(p) = &self.profiler {
            self.timings = Some(p.read(ctx, ran));
        }
        Ok(())
    }

    /// Records one frame into the host's `encoder`: refreshes what changed (buffer writes go
    /// through `ctx.queue`, so they land before the host's next submit), adds one frame of
    /// samples to the radiance maps and draws the combination, in linear HDR, into `target`
    /// (of [`RendererOptions::target_format`]) and `depth` ([`DEPTH`], `Depth32Float`), both
    /// the frame's output size with one sample, cleared here. The depth is stored (the
    /// renderer's depth test is `Less`, 1 = far), so the host can draw over the image with
    /// depth testing. Submit once per call. Pass timings and [`Renderer::read_hdr`] come only
    /// from [`Renderer::render_frame`]; [`Renderer::coverage`] with `wait` reads this frame's.
    ///
    /// ```ignore
    /// let options = RendererOptions { target_format: surface_format };
    /// let mut renderer = Renderer::with_options(&ctx, &scene, options)?;
    /// // Every frame:
    /// let frame = lucent_engine::extract::extract(&scene);
    /// let mut encoder = ctx.device.create_command_encoder(&Default::default());
    /// renderer.encode(&ctx, &mut encoder, &frame, &surface_view, &depth_view)?;
    /// // ... the host's own passes, loading the colour and depth the renderer left ...
    /// ctx.queue.submit([encoder.finish()]);
    /// ```
    pub fn encode(
        &mut self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameData,
        target: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) -> Result<(), GpuError> {
        let size = frame.settings.size;
        check_host_target("target", target, self.target_format, size)?;
        check_host_target("depth", depth, DEPTH, size)?;
        self.record(ctx, encoder, frame, Output::Host { target, depth })?;
        Ok(())
    }

    /// Records one frame; returns which passes ran.
    fn record(
        &mut self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameData,
        output: Output<'_>,
    ) -> Result<PerPass<bool>, GpuError> {
        let device = &ctx.device;
        let queue = &ctx.queue;
        let bounds: Vec<MeshBounds> = self.meshes.iter().map(|m| m.bounds).collect();
        let scene = raw::build(frame, &bounds);
        let s = &frame.settings;
        let layout = Layout {
            size: s.size,
            light_size: s.light_size,
            radiance_size: s.radiance_size,
            lights: scene.lights.len() as u32,
            light_layers: scene.light_layers,
            layers: scene.layers,
            views: scene.views.len() as u32,
            objects: scene.objects.len() as u32,
            slab_materials: crate::bssrdf::tabulated::distinct_materials(&scene.materials) as u32,
            pattern_points: s.disk_points,
            background: frame
                .background
                .as_ref()
                .map(|b| (b.width as u32, b.height as u32))
                .unwrap_or((1, 1)),
        };
        check_limits(device, &layout)?;
        // A new output size only makes the camera targets again; other layout changes make
        // everything again (and restart the accumulation).
        if let Some(st) = self.state.as_mut()
            && st.targets.layout.size != layout.size
            && (Layout {
                size: layout.size,
                ..st.targets.layout
            }) == layout
        {
            st.targets.resize(device, layout.size);
            st.coverage = self.coverage.bind_group(device, &st.targets);
        }
        if self
            .state
            .as_ref()
            .is_none_or(|st| st.targets.layout != layout)
        {
            let targets = Targets::new(device, layout);
            self.state = Some(State {
                draw: super::bind::draw_group(
                    device,
                    &self.draw_layout,
                    &targets.views,
                    &targets.objects,
                ),
                accumulate: self.accumulate.bind_group(device, &targets),
                combine: self.combine.bind_group(device, &targets),
                coverage: self.coverage.bind_group(device, &targets),
                targets,
                uploaded: None,
            });
        }
        let state = self.state.as_mut().expect("state was just made");
        let t = &state.targets;
        let accum_key = AccumKey {
            samples: s.samples,
            disk_points: s.disk_points,
            model: s.model,
            seed: s.seed,
            light_size: s.light_size,
            radiance_size: s.radiance_size,
        };
        let background_key = frame
            .background
            .as_ref()
            .map(|b| std::sync::Arc::as_ptr(b) as usize)
            .unwrap_or(0);

        // What changed since the last upload (everything, the first time). Views: the camera,
        // the light maps (1..nl), the fixed layers (nl..nc), the camera layers (nc..).
        let nl = scene.first_layer_view as usize;
        let nc = nl + scene.first_camera_layer as usize;
        let old = state.uploaded.as_ref();
        let camera_changed = old.is_none_or(|o| o.scene.views[0] != scene.views[0]);
        let lights_changed = old.is_none_or(|o| {
            o.scene.lights != scene.lights || o.scene.views[1..nl] != scene.views[1..nl]
        });
        let objects_changed = old.is_none_or(|o| o.scene.objects != scene.objects);
        let layers_changed = old.is_none_or(|o| o.scene.views[nl..nc] != scene.views[nl..nc]);
        let camera_layers_changed = old.is_none_or(|o| o.scene.views[nc..] != scene.views[nc..]);
        let materials_changed = old.is_none_or(|o| o.scene.materials != scene.materials);
        let pattern_changed =
            old.is_none_or(|o| (o.accum.disk_points, o.accum.seed) != (s.disk_points, s.seed));
        let background_changed = old.is_none_or(|o| o.background != background_key);
        let key_changed = old.is_none_or(|o| o.accum != accum_key);
        let redo_light_maps = lights_changed || objects_changed;
        let redo_geometry = objects_changed || layers_changed;
        if redo_light_maps || redo_geometry || materials_changed || key_changed {
            self.accumulated = 0;
        }
        // The camera layers hold what the fixed layers miss: they restart with them, and when
        // they move with the camera.
        let redo_camera_geometry = redo_geometry || camera_layers_changed;
        if self.accumulated == 0 || redo_camera_geometry {
            self.camera_accumulated = 0;
        }

        if camera_changed {
            queue.write_buffer(&t.views, 0, bytemuck::bytes_of(&scene.views[0]));
        }
        if lights_changed || layers_changed {
            queue.write_buffer(&t.views, SLOT, bytemuck::cast_slice(&scene.views[1..nc]));
        }
        if camera_layers_changed {
            queue.write_buffer(
                &t.views,
                nc as u64 * SLOT,
                bytemuck::cast_slice(&scene.views[nc..]),
            );
        }
        if lights_changed && !scene.lights.is_empty() {
            queue.write_buffer(&t.lights, 0, bytemuck::cast_slice(&scene.lights));
        }
        if objects_changed {
            queue.write_buffer(&t.objects, 0, bytemuck::cast_slice(&scene.objects));
        }
        let slab_materials = match old {
            Some(o) if !materials_changed => o.slab_materials,
            _ => {
                let mut filled = scene.materials.clone();
                let slabs = crate::bssrdf::tabulated::shipped_gpu_slabs(&mut filled);
                queue.write_buffer(&t.materials, 0, bytemuck::cast_slice(&filled));
                super::targets::write_slabs(queue, &t.sd_slabs, &slabs);
                slabs.materials
            }
        };
        if s.model == BssrdfModel::Tabulated && slab_materials > SLAB_CAPACITY {
            return Err(GpuError::Unsupported(format!(
                "the tabulated model holds at most {SLAB_CAPACITY} distinct translucent materials, \
                 and this scene has {slab_materials} (choose the directional or standard model)"
            )));
        }
        if pattern_changed {
            let pattern = disk_pattern(PatternKind::default(), s.disk_points as usize, s.seed);
            queue.write_buffer(&t.pattern, 0, bytemuck::cast_slice(&pattern));
        }
        if let (true, Some(bg)) = (background_changed, &frame.background) {
            upload_background(queue, &t.background, bg);
        }
        // The accumulation covers every layer while the fixed ones refine, then the camera
        // layers alone.
        let fixed_refine = self.accumulated < MAX_ACCUMULATED_FRAMES;
        let camera_refine = self.camera_accumulated < MAX_ACCUMULATED_FRAMES;
        let accumulate_layers = match (fixed_refine, camera_refine) {
            (true, _) => 0..scene.layers,
            (false, true) => scene.first_camera_layer..scene.layers,
            (false, false) => 0..0,
        };
        let frame_raw = FrameRaw {
            width: s.size.0,
            height: s.size.1,
            light_size: s.light_size,
            radiance_size: s.radiance_size,
            lights: scene.lights.len() as u32,
            samples: s.samples,
            pattern_points: s.disk_points,
            model: raw::model_code(s.model),
            seed_low: s.seed as u32,
            seed_high: (s.seed >> 32) as u32,
            frames_before: self.accumulated,
            flags: if frame.background.is_some() {
                FRAME_BACKGROUND_MAP
            } else {
                0
            },
            depth_bias: s.depth_bias,
            disk_radius: DISK_RADIUS_SIGMAS,
            accumulation_scale: raw::accumulation_scale(&scene),
            pad0: 0.0,
            background: [s.background[0], s.background[1], s.background[2], 1.0],
            first_layer_view: scene.first_layer_view,
            light_layers: scene.light_layers,
            camera_frames_before: self.camera_accumulated,
            first_dispatch_layer: accumulate_layers.start,
        };
        queue.write_buffer(&t.frame, 0, bytemuck::bytes_of(&frame_raw));

        let timing = self.profiler.as_ref();
        let light_maps = redo_light_maps && !scene.lights.is_empty();
        // The layers whose geometry is made again: all, or only the camera layers.
        let geometry_layers = if redo_geometry {
            0..scene.layers
        } else if redo_camera_geometry {
            scene.first_camera_layer..scene.layers
        } else {
            0..0
        };
        let geometry = !geometry_layers.is_empty();
        let inputs = Inputs {
            targets: t,
            draw: &state.draw,
            meshes: &self.meshes,
            scene: &scene,
            frame,
            timing,
        };
        if light_maps {
            self.lightmap.encode(encoder, &inputs);
        }
        if geometry {
            self.geometry.encode(encoder, &inputs, geometry_layers);
        }
        let accumulate = !accumulate_layers.is_empty();
        if accumulate {
            self.accumulate.encode(
                encoder,
                &state.accumulate,
                s.radiance_size,
                accumulate_layers,
                timing,
            );
        }
        let (colour, depth) = match output {
            Output::Own => (&t.hdr_view, &t.camera_depth),
            Output::Host { target, depth } => (target, depth),
        };
        self.combine
            .encode(encoder, &inputs, &state.combine, colour, depth);
        self.coverage.encode(encoder, &state.coverage, t);
        if let Some(p) = timing {
            p.resolve(encoder);
        }
        let ran = PerPass::from_fn(|pass| match pass {
            Pass::LightMaps => light_maps,
            Pass::RadianceGeometry => geometry,
            Pass::Accumulate => accumulate,
            Pass::Combine => true,
        });

        if fixed_refine {
            self.accumulated += 1;
        }
        if camera_refine && scene.layers > scene.first_camera_layer {
            self.camera_accumulated += 1;
        }
        state.uploaded = Some(Uploaded {
            scene,
            slab_materials,
            accum: accum_key,
            background: background_key,
        });
        Ok(ran)
    }

    /// The HDR target of the last frame (linear radiance, before tone mapping); an empty image
    /// before the first frame.
    pub fn read_hdr(&self, ctx: &GpuContext) -> HdrImage {
        let Some(state) = &self.state else {
            return HdrImage::new(0, 0);
        };
        let t = &state.targets;
        let (w, h) = t.layout.size;
        let row = padded_row_bytes(w);
        // Made per call rather than kept: reading back is rare (headless renders, screenshots),
        // and a resident staging buffer would cost as much memory as the HDR target.
        let readback = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hdr readback"),
            size: row as u64 * h as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("read hdr"),
            });
        encoder.copy_texture_to_buffer(
            t.hdr.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        ctx.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| {
            r.expect("the HDR readback buffer maps")
        });
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the device finishes the frame");
        let mut image = HdrImage::new(w as usize, h as usize);
        {
            let data = slice
                .get_mapped_range()
                .expect("the mapped HDR readback covers the whole buffer");
            for y in 0..h as usize {
                let start = y * row as usize;
                let texels: &[[f32; 4]] =
                    bytemuck::cast_slice(&data[start..start + w as usize * 16]);
                for (x, p) in texels.iter().enumerate() {
                    image.pixels[y * w as usize + x] = [p[0], p[1], p[2]];
                }
            }
        }
        readback.unmap();
        image
    }
}

fn upload_background(queue: &wgpu::Queue, texture: &wgpu::Texture, bg: &HdrImage) {
    let texels: Vec<[f32; 4]> = bg.pixels.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect();
    queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(bg.width as u32 * 16),
            rows_per_image: Some(bg.height as u32),
        },
        wgpu::Extent3d {
            width: bg.width as u32,
            height: bg.height as u32,
            depth_or_array_layers: 1,
        },
    );
}
