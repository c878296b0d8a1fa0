//! Radiance maps (METHOD.md section 5, step 2): the geometry pass renders each translucent object
//! from its K directions into depth + normal layers (only when the geometry changes), and from
//! the camera into its camera layer (also when the camera moves); the accumulation pass adds
//! one frame of BSSRDF samples from the light maps to every layer texel's running mean.
//!
//! Every layer is a tile of the atlas pages (`super::atlas`). The geometry pass renders a tile
//! into a scratch target of the largest tile's size (the depth buffer a page-sized target would
//! need is the size of the page) and copies it into its page. The accumulation pass rasterises
//! one triangle per tile over the same scratch target (at its origin, nothing written to it);
//! each fragment reads its texel's running mean m from the accumulation array, adds this frame's
//! estimate x as m + (x - m) / (n + 1) and writes it back in the packing of `inc/frame.wgsl`
//! (`pack_radiance`), two words per texel in two layers of the array. Of the ways measured on
//! lavapipe this is the fastest that keeps the mean exact: against blending a half-float mean
//! (which drifts, `inc/frame.wgsl`) it costs 11 % more frame time (bunny, 128 x 128, N = 32), a
//! compute dispatch over the tiles 15 %, and copying each tile's means to a scratch texture so
//! that fragments can write the page as a colour target 19 %.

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
                "fs_main",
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
                wgpu::BindGroupLayoutEntry {
                    binding: 9,
                    visibility: f,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::ReadWrite,
                        format: ACCUM,
                        view_dimension: bind::ARRAY,
                    },
                    count: None,
                },
            ],
        });
        let module = shader(device, lucent_shaders::Shader::Accumulate);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("accumulate"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        // The colour target only gives the raster its extent: nothing is written to it.
        let pipeline = bind::triangle_pipeline(
            device,
            "accumulate",
            &module,
            &pipeline_layout,
            ("vs_tile", "fs_main"),
            &[Some(wgpu::ColorTargetState {
                format: GEOMETRY,
                blend: None,
                write_mask: wgpu::ColorWrites::empty(),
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
                bind::view(9, &t.accum.all),
            ],
        })
    }

    /// Accumulates the plan's `accumulate_layers`: one render pass over the geometry pass's
    /// scratch target, one draw per tile with the viewport at its origin and the tile's size.
    /// The fragments write only the accumulation array, each its own texel, so the draws need no
    /// target of their own.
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
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("accumulate"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.geometry_scratch_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Discard,
                },
            })],
            timestamp_writes: timing.and_then(|t| t.render(Pass::Accumulate, true, true)),
            ..Default::default()
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &groups.accumulate, &[]);
        for layer in layers.clone() {
            let t = used_tile(&scene.views[first_view + layer as usize]);
            pass.set_viewport(0.0, 0.0, t.width as f32, t.height as f32, 0.0, 1.0);
            pass.set_scissor_rect(0, 0, t.width, t.height);
            pass.draw(0..3, layer..layer + 1);
        }
    }
}
