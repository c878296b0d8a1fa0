//! The combination pass (METHOD.md section 5, step 3): background, then every object from the
//! camera into the linear HDR target (translucent: radiance maps times T(eta, w_o) plus
//! specular; opaque: Lambertian), with light-map shadows, and per pixel which radiance layers
//! gave the subsurface light into the coverage target (counted by [`super::coverage`]). The
//! colour and depth targets are the renderer's own or the host's (`Renderer::encode`); the
//! depth is kept for the host to draw into after the pass.

use super::bind::{self, Inputs, clear_colour, mesh_pipeline, shader, slots, target};
use super::buffers::SceneBuffers;
use super::targets::{COVERAGE, Targets};
use super::textures::GpuTextures;
use super::timing::Pass;

pub struct CombinePass {
    objects: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
}

impl CombinePass {
    /// A pass drawing into colour targets of `format` (linear HDR radiance).
    pub fn new(
        device: &wgpu::Device,
        draw: &wgpu::BindGroupLayout,
        format: wgpu::TextureFormat,
    ) -> CombinePass {
        let f = wgpu::ShaderStages::FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("combine"),
            entries: &[
                bind::uniform(0, f, None),
                bind::storage(1, f, true),
                bind::storage(2, f, true),
                bind::texture(3, f, bind::FLOAT, bind::ARRAY),
                bind::texture(4, f, bind::UINT, bind::ARRAY),
                bind::texture(5, f, bind::UINT, bind::ARRAY),
                bind::texture(6, f, bind::FLOAT, bind::PLAIN),
                bind::storage(7, f, true),
                bind::storage(8, f, true),
            ],
        });
        let module = shader(device, lucent_shaders::Shader::Combine);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("combine"),
            bind_group_layouts: &[Some(draw), Some(&layout)],
            immediate_size: 0,
        });
        let objects = mesh_pipeline(
            device,
            "combine objects",
            &module,
            &pipeline_layout,
            "fs_main",
            &[target(format), target(COVERAGE)],
        );
        let background = bind::triangle_pipeline(
            device,
            "combine background",
            &module,
            &pipeline_layout,
            ("vs_background", "fs_background"),
            &[target(format), target(COVERAGE)],
            Some(wgpu::DepthStencilState {
                depth_compare: Some(wgpu::CompareFunction::Always),
                ..bind::depth_state(false)
            }),
        );
        CombinePass {
            objects,
            background,
            layout,
        }
    }

    pub fn bind_group(
        &self,
        device: &wgpu::Device,
        t: &Targets,
        b: &SceneBuffers,
        textures: &GpuTextures,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("combine"),
            layout: &self.layout,
            entries: &[
                bind::whole(0, &b.frame),
                bind::whole(1, &b.views),
                bind::whole(2, &b.lights),
                bind::view(3, &t.lightmap_position.all),
                bind::view(4, &t.geometry.all),
                bind::view(5, &t.accum.all),
                bind::view(6, &b.background_view),
                bind::whole(7, &textures.table),
                bind::whole(8, &textures.texels),
            ],
        })
    }

    /// Records the pass into the inputs' `colour` (of the format given to [`CombinePass::new`])
    /// and `depth` ([`super::targets::DEPTH`]), both of the output size.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        let Inputs {
            targets,
            groups,
            meshes,
            frame,
            colour,
            depth,
            timing,
            ..
        } = *inputs;
        let draw = &groups.draw;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("combine"),
            color_attachments: &[
                clear_colour(colour, wgpu::Color::BLACK),
                clear_colour(&targets.coverage, wgpu::Color::TRANSPARENT),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timing.and_then(|t| t.render(Pass::Combine, true, true)),
            ..Default::default()
        });
        pass.set_bind_group(0, draw, &slots(0, 0));
        pass.set_bind_group(1, &groups.combine, &[]);
        pass.set_pipeline(&self.background);
        pass.draw(0..3, 0..1);
        pass.set_pipeline(&self.objects);
        for (i, o) in frame.objects.iter().enumerate() {
            pass.set_bind_group(0, draw, &slots(0, i as u32));
            meshes[o.mesh.0].draw(&mut pass);
        }
    }
}
