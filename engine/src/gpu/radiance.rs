//! Radiance maps (METHOD.md section 5, step 2): the geometry pass renders each translucent object
//! from its K directions into depth + normal layers (only when the geometry changes), and from
//! the camera into its camera layer (also when the camera moves); the accumulation pass, a
//! compute shader over every layer texel, adds one frame of BSSRDF samples from the light maps
//! to the running mean.

use super::bind::{self, Inputs, clear_colour, clear_depth, mesh_pipeline, shader, slots, target};
use super::buffers::SceneBuffers;
use super::targets::{GEOMETRY, Targets};
use super::timing::Pass;
use lucent_shaders::constants::{EMPTY_TEXEL, OBJECT_TRANSLUCENT};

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

    /// Renders the layers in `layers` (the fixed ones, the camera ones, or all).
    /// Renders the geometry of the plan's `geometry_layers`.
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
        for (i, o) in scene.objects.iter().enumerate() {
            if o.kind != OBJECT_TRANSLUCENT {
                continue;
            }
            let fixed = o.first_layer..o.first_layer + o.layers;
            let object_layers = fixed.chain([o.camera_layer]);
            for layer in object_layers.filter(|l| layers.contains(l)) {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("radiance geometry"),
                    color_attachments: &[clear_colour(
                        &targets.geometry.layers[layer as usize],
                        EMPTY,
                    )],
                    depth_stencil_attachment: Some(clear_depth(&targets.geometry_depth)),
                    timestamp_writes: timing.and_then(|t| {
                        t.render(
                            Pass::RadianceGeometry,
                            layer == layers.start,
                            layer + 1 == layers.end,
                        )
                    }),
                    ..Default::default()
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &groups.draw, &slots(first_view + layer, i as u32));
                meshes[frame.objects[i].mesh.0].draw(&mut pass);
            }
        }
    }
}

pub struct AccumulatePass {
    pipeline: wgpu::ComputePipeline,
    pub layout: wgpu::BindGroupLayout,
}

/// Workgroup size of `accumulate.wgsl` in x and y.
const GROUP: u32 = 8;

impl AccumulatePass {
    pub fn new(device: &wgpu::Device) -> AccumulatePass {
        let c = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("accumulate"),
            entries: &[
                bind::uniform(0, c, None),
                bind::storage(1, c, true),
                bind::storage(2, c, true),
                bind::texture(3, c, bind::FLOAT, bind::PLAIN),
                bind::storage(4, c, true),
                bind::storage(5, c, true),
                bind::texture(6, c, bind::FLOAT, bind::ARRAY),
                bind::texture(7, c, bind::UINT, bind::ARRAY),
                bind::texture(8, c, bind::UINT, bind::ARRAY),
                bind::storage(9, c, false),
            ],
        });
        let pipeline = bind::compute_pipeline(device, lucent_shaders::Shader::Accumulate, &layout);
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
                bind::whole(9, &t.accum),
            ],
        })
    }

    /// Accumulates the plan's `accumulate_layers`, whose first is the dispatch base the frame's
    /// constants name (`FrameRaw::first_dispatch_layer`).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        let layers = &inputs.plan.accumulate_layers;
        if layers.is_empty() {
            return;
        }
        let timing = inputs.timing;
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("accumulate"),
            timestamp_writes: timing.map(|t| t.compute(Pass::Accumulate)),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &inputs.groups.accumulate, &[]);
        let groups = inputs.frame.settings.radiance_size.div_ceil(GROUP);
        pass.dispatch_workgroups(groups, groups, layers.len() as u32);
    }
}
