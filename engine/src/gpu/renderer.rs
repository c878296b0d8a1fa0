//! The real-time renderer: owns the passes (pipelines made once), the size-dependent targets
//! and scene buffers (made again only when their layout changes) and what the GPU holds of the
//! scene, and records one frame of [`FrameData`]: into a host's command encoder and targets with
//! [`Renderer::encode`], or into its own HDR target with [`Renderer::render_frame`], a thin
//! wrapper that also submits, reads the pass timings and starts the coverage read-back.
//!
//! A frame is three steps that read top to bottom in `Renderer::record`: **plan**
//! ([`super::plan`]: what changed since the last frame and so what to redo, on plain data),
//! **upload** ([`super::upload`]: only what changed, and the frame constants) and **encode**
//! (each pass records what the plan gives it, all with the one shape
//! `encode(&self, encoder, &Inputs)`).

use super::atlas::Tile;
use super::bind::{Groups, Inputs, draw_group, draw_layout};
use super::buffers::SceneBuffers;
use super::combine::CombinePass;
use super::context::{GpuContext, GpuError};
use super::coverage::{Coverage, CoveragePass, CoverageReadback};
use super::lightmap::LightMapPass;
use super::limits::{check_host_target, check_limits, page_limits};
use super::memory::MemoryReport;
use super::mesh::{GpuMesh, MeshBounds};
use super::outline::Outlines;
use super::plan::{AccumKey, Plan, Uploaded};
use super::present::{self, DebugView, View};
use super::radiance::{AccumulatePass, GeometryPass};
use super::scene::Shapes;
use super::targets::{DEPTH, HDR, Layout, Targets, light_map_bytes};
use super::textures::GpuTextures;
use super::timing::{Pass, PassTimings, PerPass, Profiler};
use super::upload::upload;
use crate::bssrdf::tabulated::SLAB_CAPACITY;
use crate::extract::FrameData;
use crate::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::scene::BssrdfModel;
use lucent_formats::texture::Texture;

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

/// The passes, each with its pipelines.
struct Passes {
    /// Layout of group 0 of the rasterising passes ([`super::bind::draw_layout`]).
    draw: wgpu::BindGroupLayout,
    lightmap: LightMapPass,
    geometry: GeometryPass,
    accumulate: AccumulatePass,
    combine: CombinePass,
    coverage: CoveragePass,
}

impl Passes {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Passes {
        let draw = draw_layout(device);
        Passes {
            lightmap: LightMapPass::new(device, &draw),
            geometry: GeometryPass::new(device, &draw),
            accumulate: AccumulatePass::new(device),
            combine: CombinePass::new(device, &draw, format),
            coverage: CoveragePass::new(device),
            draw,
        }
    }

    fn groups(
        &self,
        device: &wgpu::Device,
        t: &Targets,
        b: &SceneBuffers,
        textures: &GpuTextures,
    ) -> Groups {
        Groups {
            draw: draw_group(device, &self.draw, &b.views, &b.objects),
            lightmap: self.lightmap.bind_group(device, textures),
            accumulate: self.accumulate.bind_group(device, t, b),
            combine: self.combine.bind_group(device, t, b, textures),
            coverage: self.coverage.bind_group(device, t, b),
        }
    }

    /// The encode step: every pass the plan asks for, in frame order; returns which ran.
    fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) -> PerPass<bool> {
        let plan = inputs.plan;
        let geometry = !plan.geometry_layers.is_empty();
        let accumulate = !plan.accumulate_layers.is_empty();
        if plan.light_maps {
            self.lightmap.encode(encoder, inputs);
        }
        if geometry {
            self.geometry.encode(encoder, inputs);
        }
        if accumulate {
            self.accumulate.encode(encoder, inputs);
        }
        self.combine.encode(encoder, inputs);
        self.coverage.encode(encoder, inputs);
        if let Some(p) = inputs.timing {
            p.resolve(encoder);
        }
        PerPass::from_fn(|pass| match pass {
            Pass::LightMaps => plan.light_maps,
            Pass::RadianceGeometry => geometry,
            Pass::Accumulate => accumulate,
            Pass::Combine => true,
        })
    }
}

/// The GPU side of one layout: targets, buffers, the bind groups over them, and what they hold.
struct State {
    targets: Targets,
    buffers: SceneBuffers,
    groups: Groups,
    uploaded: Option<Uploaded>,
}

pub struct Renderer {
    target_format: wgpu::TextureFormat,
    meshes: Vec<GpuMesh>,
    /// The scene's textures, uploaded with the meshes.
    textures: GpuTextures,
    /// Each mesh's bounds and outlines, by mesh handle, for fitting the views.
    bounds: Vec<MeshBounds>,
    outlines: Outlines,
    mesh_memory: MemoryReport,
    passes: Passes,
    coverage_readback: CoverageReadback,
    state: Option<State>,
    profiler: Option<Profiler>,
    timings: Option<PassTimings>,
    last_work: Option<FrameWork>,
}

/// What the renderer's last frame redid: whether it rendered the light maps, which objects'
/// radiance-map geometry (their indices in `FrameData::objects`, ascending) and how many of
/// their layers, and how many radiance layers took new samples.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameWork {
    pub light_maps: bool,
    pub radiance_objects: Vec<usize>,
    pub radiance_layers: usize,
    pub accumulated_layers: usize,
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
        let meshes: Vec<GpuMesh> = scene
            .assets
            .meshes
            .iter()
            .map(|m| GpuMesh::upload(device, m, &mut mesh_memory))
            .collect();
        let textures: Vec<&Texture> = scene.assets.textures.iter().map(|t| t.as_ref()).collect();
        let textures = GpuTextures::upload(device, &textures, &mut mesh_memory)?;
        Ok(Renderer {
            textures,
            target_format: format,
            bounds: meshes.iter().map(|m| m.bounds).collect(),
            outlines: Outlines::new(scene.assets.meshes.iter().map(|m| m.as_ref())),
            meshes,
            mesh_memory,
            passes: Passes::new(device, format),
            coverage_readback: CoverageReadback::new(device),
            state: None,
            profiler: None,
            timings: None,
            last_work: None,
        })
    }

    /// What the last frame rendered redid (`None` before the first).
    pub fn last_work(&self) -> Option<&FrameWork> {
        self.last_work.as_ref()
    }

    /// Frames summed into the radiance maps since the last restart (at most
    /// [`super::plan::MAX_ACCUMULATED_FRAMES`]).
    pub fn accumulated_frames(&self) -> u32 {
        self.state
            .as_ref()
            .and_then(|s| s.uploaded.as_ref())
            .map_or(0, |u| u.accumulated)
    }

    /// Pixel coverage counts (`None` before the first frame): with `wait`, those of the last
    /// frame rendered (waiting for the GPU); without, the newest that have come back, a frame
    /// or two behind (for the player, which must not stall).
    pub fn coverage(&mut self, ctx: &GpuContext, wait: bool) -> Option<Coverage> {
        let counts = &self.state.as_ref()?.buffers.coverage_counts;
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

    /// The radiance-map atlas of the last frame: its pages and their side in texels (`None`
    /// before the first frame).
    pub fn atlas(&self) -> Option<(u32, u32)> {
        let l = &self.state.as_ref()?.targets.layout;
        Some((l.pages, l.page_size))
    }

    /// Every GPU allocation of the renderer, by category.
    pub fn memory(&self) -> MemoryReport {
        let mut m = self.mesh_memory.clone();
        if let Some(s) = &self.state {
            m.merge(s.targets.memory.clone());
            m.merge(s.buffers.memory.clone());
        }
        m
    }

    /// What [`Present`](super::present::Present) draws to show `view` of the last frame
    /// rendered by [`Renderer::render_frame`] (`None` before the first): the final image or one
    /// light-map or radiance-map layer, the layer kept inside what the renderer holds (the final
    /// image where it holds none of that kind).
    pub fn debug_view(&self, view: View) -> Option<DebugView> {
        let state = self.state.as_ref()?;
        let t = &state.targets;
        let l = &t.layout;
        // The light-map array may hold more layers than the last frame used (a light turned
        // off or removed): only those it used are shown.
        let light_layers = state.uploaded.as_ref().map_or(0, |u| u.scene.light_layers);
        let radiance_tiles: Vec<Tile> = state.uploaded.as_ref().map_or(Vec::new(), |u| {
            let first = u.scene.first_layer_view as usize;
            u.scene.views[first..]
                .iter()
                .map(|v| Tile {
                    page: v.page,
                    x: v.tile[0],
                    y: v.tile[1],
                    width: v.tile[2],
                    height: v.tile[3],
                })
                .collect()
        });
        let (view, source) = match view {
            View::LightMap(i) if light_layers > 0 => (
                View::LightMap(i.min(light_layers - 1)),
                (l.light_size, l.light_size),
            ),
            View::RadianceMap(i) if !radiance_tiles.is_empty() => {
                let i = i.min(radiance_tiles.len() as u32 - 1);
                let tile = radiance_tiles[i as usize];
                (View::RadianceMap(i), (tile.width, tile.height))
            }
            _ => (View::Final, l.size),
        };
        Some(DebugView {
            view,
            source,
            light_maps: light_layers,
            radiance_layers: l.layers,
            inputs: present::Inputs {
                hdr: t.hdr_view.clone(),
                hdr_size: l.size,
                lightmap_position: t.lightmap_position.all.clone(),
                lightmap_normal: t.lightmap_normal.all.clone(),
                light_size: l.light_size,
                geometry: t.geometry.all.clone(),
                accum: t.accum.all.clone(),
                radiance_tiles,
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
            .buffers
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

    /// Records one frame in its three steps (plan, upload, encode); returns which passes ran.
    fn record(
        &mut self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        frame: &FrameData,
        output: Output<'_>,
    ) -> Result<PerPass<bool>, GpuError> {
        let previous = self
            .state
            .as_ref()
            .and_then(|s| s.uploaded.as_ref())
            .map(|u| &u.scene.maps);
        let scene = super::scene::build(
            frame,
            &mut Shapes {
                bounds: &self.bounds,
                outlines: &mut self.outlines,
                previous,
                limits: page_limits(&ctx.device),
                light_map_bytes,
                tint_scales: &self.textures.tint_scales,
            },
        )
        .map_err(GpuError::Unsupported)?;
        let layout = Layout::of(frame, &scene);
        check_limits(&ctx.device, &layout)?;
        if frame.settings.model() == BssrdfModel::Tabulated
            && layout.slab_materials as usize > SLAB_CAPACITY
        {
            return Err(GpuError::Unsupported(format!(
                "the tabulated model holds at most {SLAB_CAPACITY} distinct translucent materials, \
                 and this scene has {} (choose the directional or standard model)",
                layout.slab_materials
            )));
        }
        self.prepare(&ctx.device, layout)?;
        let state = self.state.as_mut().expect("prepared for the layout");

        let accum = AccumKey::of(frame);
        let background = frame
            .background
            .as_ref()
            .map_or(0, |b| std::sync::Arc::as_ptr(b) as usize);
        let plan = Plan::new(state.uploaded.as_ref(), &scene, accum, background);

        upload(&ctx.queue, &state.buffers, &plan, &scene, frame);

        let t = &state.targets;
        let (colour, depth) = match output {
            Output::Own => (&t.hdr_view, &t.camera_depth),
            Output::Host { target, depth } => (target, depth),
        };
        let ran = self.passes.encode(
            encoder,
            &Inputs {
                targets: t,
                buffers: &state.buffers,
                groups: &state.groups,
                meshes: &self.meshes,
                scene: &scene,
                frame,
                plan: &plan,
                colour,
                depth,
                timing: self.profiler.as_ref(),
            },
        );
        let mut redrawn: Vec<usize> = plan
            .geometry_layers
            .iter()
            .map(|&l| scene.views[(scene.first_layer_view + l) as usize].object as usize)
            .collect();
        redrawn.sort_unstable();
        redrawn.dedup();
        self.last_work = Some(FrameWork {
            light_maps: plan.light_maps,
            radiance_objects: redrawn,
            radiance_layers: plan.geometry_layers.len(),
            accumulated_layers: plan.accumulate_layers.len(),
        });
        state.uploaded = Some(plan.uploaded(scene, accum, background));
        Ok(ran)
    }

    /// Makes the targets and buffers fit `layout`: a new output size makes only the camera
    /// targets again, keeping the maps and so the accumulated radiance (a window resize must not
    /// restart the refinement); any other change makes everything again. An allocation the
    /// device cannot make is an error naming what it was for, and leaves the renderer without
    /// targets (the next frame tries again).
    fn prepare(&mut self, device: &wgpu::Device, layout: Layout) -> Result<(), GpuError> {
        let resize = match &self.state {
            Some(st) if st.targets.layout.holds(&layout) => return Ok(()),
            Some(st) => Layout {
                size: layout.size,
                ..st.targets.layout
            }
            .holds(&layout),
            None => false,
        };
        // A texture the device could not allocate is invalid, so the views made of it fail
        // validation: both scopes are needed to turn the allocation into one error. They are
        // open only while something is allocated, not every frame.
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        match &mut self.state {
            Some(st) if resize => {
                st.targets.resize(device, layout.size);
                st.groups.coverage =
                    self.passes
                        .coverage
                        .bind_group(device, &st.targets, &st.buffers);
            }
            _ => {
                let targets = Targets::new(device, layout);
                let buffers = SceneBuffers::new(device, layout);
                self.state = Some(State {
                    groups: self
                        .passes
                        .groups(device, &targets, &buffers, &self.textures),
                    targets,
                    buffers,
                    uploaded: None,
                });
            }
        }
        let out_of_memory = pollster::block_on(memory.pop());
        let invalid = pollster::block_on(validation.pop());
        let Some(error) = out_of_memory.or(invalid) else {
            return Ok(());
        };
        let needed = self.state.take().map_or(0, |s| {
            let mut m = s.targets.memory;
            m.merge(s.buffers.memory);
            m.total()
        });
        Err(GpuError::Unsupported(format!(
            "the GPU cannot allocate this frame's targets and maps ({} MiB for a {}x{} image, \
             light maps of {} texels a side and {} radiance-map atlas pages of {}): {error}; \
             lower the size, light_size, map_budget_mib or K",
            needed >> 20,
            layout.size.0,
            layout.size.1,
            layout.light_size,
            layout.pages,
            layout.page_size
        )))
    }

    /// The HDR target of the last frame (linear radiance, before tone mapping); an empty image
    /// before the first frame.
    pub fn read_hdr(&self, ctx: &GpuContext) -> HdrImage {
        let Some(state) = &self.state else {
            return HdrImage::new(0, 0);
        };
        let t = &state.targets;
        super::readback::read_rgba32f(ctx, &t.hdr, t.layout.size)
    }
}
