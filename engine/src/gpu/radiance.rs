//! Radiance maps (METHOD.md section 5, step 2): the geometry pass renders each translucent object
//! from its K directions into depth + normal layers (only when the geometry changes), and from
//! the camera into its camera layer (also when the camera moves); the accumulation pass adds
//! one frame of BSSRDF samples from the light maps to every layer texel's running mean.
//!
//! Every layer is a tile of the atlas pages (`super::atlas`). The geometry pass renders a tile
//! into a scratch target of the largest tile's size (the depth buffer a page-sized target would
//! need is the size of the page) and copies it into its page. The accumulation pass draws one
//! triangle per tile, the viewport on the tile, and keeps the running mean by blending: the
//! estimate x with the constant c = 1 / (n + 1) over the mean m gives m + (x - m) / (n + 1).

use super::atlas::Tile;
use super::bind::{self, Inputs, clear_colour, clear_depth, mesh_pipeline, shader, slots, target};
use super::buffers::SceneBuffers;
use super::raw::ViewRaw;
use super::targets::{ACCUM, GEOMETRY, Targets};
use super::timing::Pass;
use lucent_shaders::constants::EMPTY_TEXEL;

pub struct GeometryPass {
    pipeline: wgpu::RenderPipeline,
}

/// Clear value of geometry texels no surface covers.
const EMPTY: wgpu::Color = wgpu::Color {
    r: EMPTY_TEXEL as f64,
    g: 0.0,
    b: 0.0,
    a: 0.0,
};

impl GeometryPass {
    pub fn new(device: &wgpu::Device, draw: &wgpu::BindGroupLayout) -> GeometryPass {
        let module = shader(device, lucent_shaders::Shader::RadianceGeometry);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("radiance geometry"),
            bind_group_layouts: &[Some(draw)],
            immediate_size: 0,
        });
        GeometryPass {
            pipeline: mesh_pipeline(
                device,
                "radiance geometry",
                &module,
                &layout,
                &[target(GEOMETRY)],
            ),
        }
    }

    /// Renders the geometry of the plan's `geometry_layers`, each into the scratch target and
    /// from there into its tile.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        let Inputs {
            targets,
            groups,
            meshes,
            scene,
            frame,
            plan,
            timing,
            ..
        } = *inputs;
        let layers = &plan.geometry_layers;
        let first_view = scene.first_layer_view;
        for (n, &layer) in layers.iter().enumerate() {
            let view = &scene.views[(first_view + layer) as usize];
            let object = view.object;
            let tile = used_tile(view);
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("radiance geometry"),
                    color_attachments: &[clear_colour(&targets.geometry_scratch_view, EMPTY)],
                    depth_stencil_attachment: Some(clear_depth(&targets.geometry_depth)),
                    timestamp_writes: timing.and_then(|t| {
                        t.render(Pass::RadianceGeometry, n == 0, n + 1 == layers.len())
                    }),
                    ..Default::default()
                });
                pass.set_viewport(0.0, 0.0, tile.width as f32, tile.height as f32, 0.0, 1.0);
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &groups.draw, &slots(first_view + layer, object));
                meshes[frame.objects[object as usize].mesh.0].draw(&mut pass);
            }
            encoder.copy_texture_to_texture(
                targets.geometry_scratch.as_image_copy(),
                wgpu::TexelCopyTextureInfo {
                    texture: &targets.geometry.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: tile.x,
                        y: tile.y,
                        z: tile.page,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: tile.width,
                    height: tile.height,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

/// The texels of its tile a layer's view maps onto (a camera layer may use less than its tile).
fn used_tile(view: &ViewRaw) -> Tile {
    let [x, y, width, height] = view.tile;
    Tile {
        page: view.page,
        x,
        y,
        width,
        height,
    }
}

pub struct AccumulatePass {
    pipeline: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
}

impl AccumulatePass {
    pub fn new(device: &wgpu::Device) -> AccumulatePass {
        let f = wgpu::ShaderStages::FRAGMENT;
        let vf = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("accumulate"),
            entries: &[
                bind::uniform(0, vf, None),
                bind::storage(1, f, true),
                bind::storage(2, f, true),
                bind::texture(3, f, bind::FLOAT, bind::PLAIN),
                bind::storage(4, f, true),
                bind::storage(5, f, true),
                bind::texture(6, f, bind::FLOAT, bind::ARRAY),
                bind::texture(7, f, bind::UINT, bind::ARRAY),
                bind::texture(8, f, bind::UINT, bind::ARRAY),
            ],
        });
        let module = shader(device, lucent_shaders::Shader::Accumulate);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("accumulate"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let mean = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Constant,
            dst_factor: wgpu::BlendFactor::OneMinusConstant,
            operation: wgpu::BlendOperation::Add,
        };
        // Alpha is the in-use flag: written as it is.
        let flag = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::Zero,
            operation: wgpu::BlendOperation::Add,
        };
        let pipeline = bind::triangle_pipeline(
            device,
            "accumulate",
            &module,
            &pipeline_layout,
            ("vs_tile", "fs_main"),
            &[Some(wgpu::ColorTargetState {
                format: ACCUM,
                blend: Some(wgpu::BlendState {
                    color: mean,
                    alpha: flag,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            None,
        );
        AccumulatePass { pipeline, layout }
    }

    pub fn bind_group(
        &self,
        device: &wgpu::Device,
        t: &Targets,
        b: &SceneBuffers,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("accumulate"),
            layout: &self.layout,
            entries: &[
                bind::whole(0, &b.frame),
                bind::whole(1, &b.views),
                bind::whole(2, &b.lights),
                bind::view(3, &b.sd_slabs_view),
                bind::whole(4, &b.materials),
                bind::whole(5, &b.pattern),
                bind::view(6, &t.lightmap_position.all),
                bind::view(7, &t.lightmap_normal.all),
                bind::view(8, &t.geometry.all),
            ],
        })
    }

    /// Accumulates the plan's `accumulate_layers`: one render pass per atlas page that holds
    /// one of them, one draw per tile, the fixed layers' blend constant from the frames they
    /// hold and the camera layers' from theirs.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        let Inputs {
            targets,
            groups,
            scene,
            plan,
            timing,
            ..
        } = *inputs;
        let layers = &plan.accumulate_layers;
        if layers.is_empty() {
            return;
        }
        let first_view = scene.first_layer_view as usize;
        let tiles: Vec<(u32, Tile)> = layers
            .clone()
            .map(|l| (l, used_tile(&scene.views[first_view + l as usize])))
            .collect();
        let mut pages: Vec<u32> = tiles.iter().map(|(_, t)| t.page).collect();
        pages.sort_unstable();
        pages.dedup();
        let constant = |before: u32| {
            let c = 1.0 / (before as f64 + 1.0);
            wgpu::Color {
                r: c,
                g: c,
                b: c,
                a: c,
            }
        };
        for (n, &page) in pages.iter().enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("accumulate"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &targets.accum.layers[page as usize],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                timestamp_writes: timing
                    .and_then(|t| t.render(Pass::Accumulate, n == 0, n + 1 == pages.len())),
                ..Default::default()
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &groups.accumulate, &[]);
            let mut blend = None;
            for &(layer, t) in tiles.iter().filter(|(_, t)| t.page == page) {
                let before = if layer < scene.first_camera_layer {
                    plan.frames_before
                } else {
                    plan.camera_frames_before
                };
                if blend != Some(before) {
                    pass.set_blend_constant(constant(before));
                    blend = Some(before);
                }
                let (x, y) = (t.x as f32, t.y as f32);
                pass.set_viewport(x, y, t.width as f32, t.height as f32, 0.0, 1.0);
                pass.set_scissor_rect(t.x, t.y, t.width, t.height);
                pass.draw(0..3, layer..layer + 1);
            }
        }
    }
}
